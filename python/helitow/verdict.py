"""The limits a planner checks and the verdict of an inverse simulation.

Four verdicts (``VERDICTS``):

* ``feasible``: the run completed and no limit was exceeded;
* ``infeasible``: a physical or mission limit was exceeded (``violations`` names each);
* ``unresolved``: the numerical method failed (which step, which residual, what to try)
  before any limit was exceeded; never reported as infeasibility, even where the method
  fails near a limit (the message then says which limits were close). A run whose
  converged part already exceeded a limit, and whose method failed later, is
  ``infeasible`` (the failure is in its reasons);
* ``incomplete``: the run was interrupted.

Every bound comes from the configuration (``[limits]``, ``[helicopter.limits]``,
``[helicopter.engines]``, ``cable.breaking_strength``); :func:`bounds` lists those in
force, :func:`quantities` gives each limited quantity's time history from a result's
arrays, and :func:`assess` the violations, margins and the limiting factor.

Floor: above the configuration and the state layouts, below the results.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .config import Config
from .errors import ConfigError
from .frames import dcm_body_to_ned
from .states import StateLayout
from .uh60 import collective_at_075

__all__ = ["VERDICTS", "LIMIT_NAMES", "STOP_LIMITS", "DEPTH_LIMITS", "Bound", "bounds",
           "quantities", "assess", "power_available", "isa_pressure_ratio"]

VERDICTS = ("feasible", "infeasible", "unresolved", "incomplete")

#: Every limit by name, with what it bounds (the names of ``violations`` and ``limits``).
LIMIT_NAMES = {
    "collective": "main-rotor collective at 0.75 R [deg]",
    "lateral_cyclic": "lateral cyclic A1s [deg]",
    "longitudinal_cyclic": "longitudinal cyclic B1s [deg]",
    "tail_rotor": "tail-rotor collective [deg]",
    "collective_rate": "rate of the collective [deg/s]",
    "lateral_cyclic_rate": "rate of the lateral cyclic [deg/s]",
    "longitudinal_cyclic_rate": "rate of the longitudinal cyclic [deg/s]",
    "tail_rotor_rate": "rate of the tail-rotor collective [deg/s]",
    "transmission_power": "shaft power against the transmission limit [kW]",
    "power_available": "shaft power against the engines' power available [kW]",
    "one_engine_inoperative": "shaft power against one engine's power available [kW]",
    "bank": "helicopter bank |phi| [deg]",
    "pitch": "helicopter pitch theta [deg]",
    "load_factor": "helicopter load factor n_z [g]",
    "roll_rate": "helicopter roll rate |p| [deg/s]",
    "pitch_rate": "helicopter pitch rate |q| [deg/s]",
    "yaw_rate": "helicopter yaw rate |r| [deg/s]",
    "cable_tension": "cable tension at the hook [kN]",
    "hook_height": "hook height above the sea [m]",
    "sonar_depth_min": "sonar depth, against broaching [m]",
    "sonar_depth_max": "sonar depth, against its maximum [m]",
    "sonar_pitch": "sonar pitch |theta| [deg]",
    "sonar_roll": "sonar roll |phi| [deg]",
    "tracking_horizontal": "sonar horizontal tracking error [m]",
    "tracking_depth": "sonar depth tracking error |dz| [m]",
    # the depth actuators of [inverse] depth_control (only with that means chosen)
    "wing_incidence": "sonar wing incidence, at its stop with the depth error above "
                      "tracking_depth [deg]",
    "wing_rate": "rate of the sonar wing incidence, beyond its limit or at it with the depth "
                 "error above tracking_depth [deg/s]",
    "winch_length": "cable length, at the winch's stop with the depth error above "
                    "tracking_depth [m]",
    "winch_rate": "winch pay-out rate |dL/dt|, beyond its limit or at it with the depth error "
                  "above tracking_depth [m/s]",
    "winch_acceleration": "winch line acceleration |d2L/dt2| [m/s^2]",
    "climb_rate": "helicopter climb rate of the hook |dh/dt|, beyond its limit or at it with "
                  "the depth error above tracking_depth [m/s]",
    "hook_height_max": "hook height above the sea, against its maximum [m]",
    "hook_height_stop": "hook height, at its limit with the depth error above "
                        "tracking_depth [m]",
}

#: limits of an actuator that may sit at them (its range, or its rate): violated beyond
#: the bound, or at it where the depth error also exceeds ``limits.tracking_depth`` (the
#: depth the means cannot reach), judged with this slack of the bound's size
STOP_LIMITS = ("wing_incidence", "wing_rate", "winch_length", "winch_rate", "climb_rate",
               "hook_height_stop")
_STOP_SLACK = 1e-3

#: the actuator limits of each depth-control means
DEPTH_LIMITS = {"none": (), "wing": ("wing_incidence", "wing_rate"),
                "winch": ("winch_length", "winch_rate", "winch_acceleration"),
                "altitude": ("climb_rate", "hook_height_max", "hook_height_stop")}


@dataclass(frozen=True)
class Bound:
    """One limit: ``limit`` (a name of :data:`LIMIT_NAMES`), ``lower``/``upper`` in the
    display units of that quantity (None: unbounded that side)."""

    limit: str
    lower: float | None
    upper: float | None

    @property
    def quantity(self) -> str:
        return LIMIT_NAMES[self.limit]

    def to_dict(self) -> dict[str, Any]:
        return {"limit": self.limit, "quantity": self.quantity, "lower": self.lower,
                "upper": self.upper}

    def excess(self, v: np.ndarray) -> np.ndarray:
        """How far each value is beyond the bound (<= 0 inside)."""
        e = np.full(v.shape, -np.inf)
        if self.upper is not None:
            e = np.maximum(e, v - self.upper)
        if self.lower is not None:
            e = np.maximum(e, self.lower - v)
        return e

    def scale(self) -> float:
        """The size the margin is judged against: the width of a two-sided bound, or the
        size of a one-sided one."""
        if self.lower is not None and self.upper is not None:
            return max(self.upper - self.lower, 1e-12)
        b = self.upper if self.upper is not None else self.lower
        return max(abs(b or 0.0), 1e-12)


def isa_pressure_ratio(pressure_altitude: float) -> float:
    """delta = p/p0 of the ISA troposphere at a pressure altitude [m]."""
    return (1.0 - 2.25577e-5 * pressure_altitude) ** 5.25588


def power_available(config: Config, engines: int | None = None) -> float:
    """Shaft power available [W] from ``engines`` (default: all) at the configuration's
    pressure altitude and ISA deviation: rated power x delta x (1 - lapse x dT)."""
    e, env = config.helicopter.engines, config.environment
    n = e.count if engines is None else engines
    f = isa_pressure_ratio(env.pressure_altitude) * (1.0 - e.temperature_lapse
                                                     * env.isa_deviation)
    return n * e.rated_power * max(f, 0.0)


def bounds(config: Config) -> list[Bound]:
    """Every bound in force for the configuration (those named in ``limits.disabled`` left
    out), in display units."""
    lim, hl = config.limits, config.helicopter.limits
    unknown = [n for n in lim.disabled if n not in LIMIT_NAMES]
    if unknown:
        raise ConfigError(f"limits.disabled: unknown limit {unknown[0]!r}; the limits are "
                          f"{', '.join(LIMIT_NAMES)}")
    d = math.degrees
    c75 = [d(collective_at_075(config, x)) for x in hl.collective_root]
    out = [Bound("collective", c75[0], c75[1]),
           Bound("lateral_cyclic", d(hl.lateral_cyclic[0]), d(hl.lateral_cyclic[1])),
           Bound("longitudinal_cyclic", d(hl.longitudinal_cyclic[0]),
                 d(hl.longitudinal_cyclic[1])),
           Bound("tail_rotor", d(hl.tail_rotor[0]), d(hl.tail_rotor[1]))]
    for name, rate in zip(("collective", "lateral_cyclic", "longitudinal_cyclic", "tail_rotor"),
                          lim.control_rate):
        out.append(Bound(f"{name}_rate", None, d(rate)))
    out += [Bound("transmission_power", None, hl.transmission_power / 1e3),
            Bound("power_available", None, power_available(config) / 1e3)]
    if lim.one_engine_inoperative:
        out.append(Bound("one_engine_inoperative", None, power_available(config, 1) / 1e3))
    out += [Bound("bank", None, d(lim.bank_max)),
            Bound("pitch", d(lim.pitch_range[0]), d(lim.pitch_range[1])),
            Bound("load_factor", lim.load_factor[0], lim.load_factor[1])]
    for name, r in zip(("roll_rate", "pitch_rate", "yaw_rate"), lim.angular_rate_max):
        out.append(Bound(name, None, d(r)))
    out += [Bound("cable_tension", None,
                  config.cable.breaking_strength / lim.cable_safety_factor / 1e3),
            Bound("hook_height", lim.hook_height_min, None),
            Bound("sonar_depth_min", lim.sonar_depth[0], None),
            Bound("sonar_depth_max", None, lim.sonar_depth[1]),
            Bound("sonar_pitch", None, d(lim.sonar_pitch_max)),
            Bound("sonar_roll", None, d(lim.sonar_roll_max)),
            Bound("tracking_horizontal", None, lim.tracking_horizontal),
            Bound("tracking_depth", None, lim.tracking_depth)]
    out += _depth_bounds(config)
    return [b for b in out if b.limit not in lim.disabled]


def _depth_bounds(config: Config) -> list[Bound]:
    """The bounds of the depth actuator of ``[inverse] depth_control`` (display units)."""
    lim, d = config.limits, math.degrees
    mode = config.inverse.depth_control
    if mode == "wing":
        return [Bound("wing_incidence", d(lim.wing_incidence[0]), d(lim.wing_incidence[1])),
                Bound("wing_rate", None, d(lim.wing_rate_max))]
    if mode == "winch":
        w = config.winch
        return [Bound("winch_length", w.min_length, w.max_length),
                Bound("winch_rate", None, w.max_rate),
                Bound("winch_acceleration", None, w.max_acceleration * (1 + _STOP_SLACK))]
    if mode == "altitude":
        return [Bound("climb_rate", None, lim.climb_rate_max),
                Bound("hook_height_max", None, lim.hook_height_max),
                Bound("hook_height_stop", lim.hook_height_min, lim.hook_height_max)]
    return []


def _depth_quantities(res: Any, config: Config) -> dict[str, np.ndarray]:
    """The depth actuators' histories: wing incidence [deg] and its rate, cable length [m],
    its rate and acceleration, the hook's height and climb rate (results saved before the
    depth control have the configured constant wing and length)."""
    t, n = res.t, res.t.size
    arr = res.arrays
    wing = (arr["wing_incidence"][0] if "wing_incidence" in arr
            else np.full(n, config.sonar.wing_incidence))
    length = (arr["cable_length"][0] if "cable_length" in arr
              else np.full(n, config.cable.length))

    def rate(v):
        out = np.zeros(n)
        if n > 1:
            out[1:] = np.abs(np.diff(v)) / np.diff(t)
        return out

    dl = np.gradient(length, t) if n > 2 else np.zeros(n)
    h = -res.hook[2]
    return {"wing_incidence": np.degrees(wing), "wing_rate": np.degrees(rate(wing)),
            "winch_length": length, "winch_rate": np.abs(dl),
            "winch_acceleration": np.abs(np.gradient(dl, t)) if n > 2 else np.zeros(n),
            "climb_rate": np.abs(np.gradient(h, t)) if n > 2 else np.zeros(n),
            "hook_height_max": h, "hook_height_stop": h}


def _stop_excess(b: Bound, v: np.ndarray, dz: np.ndarray, tol: float) -> np.ndarray:
    """A stop limit's excess: > 0 beyond the bound by more than the slack, or at it (within
    the slack) where the depth error is above ``tol``; <= 0 elsewhere (the distance to the
    bound, at most minus the slack)."""
    slack = _STOP_SLACK * b.scale()
    e = b.excess(v)
    at = (e + slack >= 0) & (dz > tol)
    return np.where(e > slack, e - slack,
                    np.where(at, slack + (dz - tol), np.minimum(e, -slack)))


def _depth_note(violations: list[dict[str, Any]], margins: dict[str, dict[str, float]],
                config: Config) -> None:
    """With depth control, the depth-tracking violation says which of the means' limits
    came closest (the one a planner would relax)."""
    means = config.inverse.depth_control
    near = [n for n in DEPTH_LIMITS.get(means, ()) if n in margins]
    v = next((v for v in violations if v["limit"] == "tracking_depth"), None)
    if v is None or not near:
        return
    n = min(near, key=lambda k: margins[k]["relative"])
    v["reason"] = (f"sonar depth error {v['value']:.3g} m beyond {v['bound']:.3g} m with "
                   f"{means} control; its closest limit: {n} "
                   f"(within {100 * max(margins[n]['relative'], 0.0):.1f} % of it)")


def _stop_reason(b: Bound, v: float, dz: float, tol: float, means: str) -> dict[str, Any]:
    """The bound an actuator sat at and the reason it counts (a violation at the bound)."""
    ends = [x for x in (b.lower, b.upper) if x is not None]
    bound = min(ends, key=lambda x: abs(v - x))
    what = "limit" if b.lower is None else "stop"
    return {"bound": bound,
            "reason": f"{LIMIT_NAMES[b.limit].split(',')[0]} at its {what} {bound:.4g} with "
                      f"the depth error {dz:.2f} m above {tol:g} m: the depth is beyond what "
                      f"{means} control reaches"}


def _load_factor(t: np.ndarray, x: np.ndarray, lay: StateLayout, g: float) -> np.ndarray:
    """n_z [g]: minus the body-z specific force over g, from the NED velocity history."""
    if t.size < 3:
        return np.ones(t.size)
    vb = x[lay.span("heli.u_b", 3)]
    att = x[lay.heli_attitude]
    v_ned = np.stack([dcm_body_to_ned(*att[:, k]) @ vb[:, k] for k in range(t.size)], axis=1)
    a = np.gradient(v_ned, t, axis=1)
    a[2] -= g  # specific force = a - g (NED, g down)
    return np.array([-(dcm_body_to_ned(*att[:, k]).T @ a[:, k])[2] / g for k in range(t.size)])


def quantities(res: Any, config: Config, layout: StateLayout) -> dict[str, np.ndarray]:
    """The time history of every limited quantity of an inverse result, in display units."""
    t, x, u = res.t, res.arrays["x"], res.controls
    d = np.degrees
    rate = np.zeros_like(u)
    if t.size > 1:
        rate[:, 1:] = np.abs(np.diff(u, axis=1)) / np.diff(t)
    p_kw = res.power / 1e3
    out = {"collective": d(collective_at_075(config, u[0])), "lateral_cyclic": d(u[1]),
           "longitudinal_cyclic": d(u[2]), "tail_rotor": d(u[3]),
           "collective_rate": d(rate[0]), "lateral_cyclic_rate": d(rate[1]),
           "longitudinal_cyclic_rate": d(rate[2]), "tail_rotor_rate": d(rate[3]),
           "transmission_power": p_kw, "power_available": p_kw, "one_engine_inoperative": p_kw,
           "bank": d(np.abs(res.euler[0])), "pitch": d(res.euler[1]),
           "load_factor": _load_factor(t, x, layout, config.environment.gravity),
           "roll_rate": d(np.abs(x[layout.index("heli.p_b")])),
           "pitch_rate": d(np.abs(x[layout.index("heli.q_b")])),
           "yaw_rate": d(np.abs(x[layout.index("heli.r_b")])),
           "cable_tension": np.linalg.norm(res.tension, axis=0) / 1e3,
           "hook_height": -res.hook[2], "sonar_depth_min": res.sonar[2],
           "sonar_depth_max": res.sonar[2],
           "sonar_pitch": d(np.abs(x[layout.index("sonar.theta")])),
           "sonar_roll": d(np.abs(x[layout.index("sonar.phi")])),
           "tracking_horizontal": res.sonar_error,
           "tracking_depth": np.abs(res.sonar_depth_error)}
    out.update(_depth_quantities(res, config))
    return out


def assess(res: Any, config: Config, layout: StateLayout) -> dict[str, Any]:
    """Violations, margins and the limiting factor of a result.

    Returns ``violations`` (each exceeded bound once: ``{limit, t_s, value, bound}`` at its
    first exceedance, ``worst`` the value furthest out), ``limits`` (every bound used),
    ``margins`` (limit -> the smallest distance to its bound, display units, and relative to
    the bound's size) and ``limiting_factor`` (the first violation, or the limit with the
    smallest relative margin)."""
    q = quantities(res, config, layout)
    violations: list[dict[str, Any]] = []
    margins: dict[str, dict[str, float]] = {}
    dz, tol = q["tracking_depth"], config.limits.tracking_depth
    for b in bounds(config):
        v = q[b.limit]
        e = _stop_excess(b, v, dz, tol) if b.limit in STOP_LIMITS else b.excess(v)
        k = int(np.argmax(e))
        margins[b.limit] = {"margin": float(-e[k]), "relative": float(-e[k] / b.scale())}
        over = np.nonzero(e > 0)[0]
        if over.size:
            i = int(over[0])
            bound = b.upper if (b.upper is not None and v[i] > b.upper) else b.lower
            viol = {"limit": b.limit, "t_s": float(res.t[i]), "value": float(v[i]),
                    "bound": bound, "worst": float(v[k])}
            if b.limit in STOP_LIMITS and b.excess(v[i : i + 1])[0] <= _STOP_SLACK * b.scale():
                viol.update(_stop_reason(b, float(v[i]), float(dz[i]), tol,
                                         config.inverse.depth_control))
            violations.append(viol)
    violations.sort(key=lambda w: w["t_s"])
    _depth_note(violations, margins, config)
    if violations:
        limiting = violations[0]["limit"]
    else:
        limiting = min(margins, key=lambda n: margins[n]["relative"]) if margins else None
    return {"violations": violations, "limits": [b.to_dict() for b in bounds(config)],
            "margins": margins, "limiting_factor": limiting}
