"""The towed sub-model SM2 (cable + sonar): trim (seed §2.5) and forward simulation.

Frames: NED (z down, the sea surface is z = 0, depth = +z). The suspension point flies at
``flight.altitude`` above the surface, i.e. z = -altitude.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

import helitow._core as _core

from .config import Config
from .errors import ConfigError, SimulationError, TrimError
from .frames import dcm_body_to_ned
from .numerics import newton
from .results import TowResult
from .states import SONAR_STATE_NAMES, pack_sm2, sm2_layout, sm2_state_names

__all__ = [
    "TowTrim",
    "trim_tow",
    "simulate_tow",
    "WINCH_OUTPUTS",
    "stable_step",
    "sm2_model",
    "sm2_input",
    "dcm_body_to_ned",
]

_I_SONAR = {n: i for i, n in enumerate(SONAR_STATE_NAMES)}


@functools.lru_cache(maxsize=32)
def sm2_model(config: Config) -> _core.Sm2Model:
    """The Rust SM2 model for a configuration (cached: configurations are frozen)."""
    return _core.Sm2Model(config.core_json())


def stable_step(config: Config, speed: float | None = None) -> float:
    """A safe RK4 step for SM2 [s]: 2.0/omega_n for the taut cable (omega_n = 2 (N/L0)
    sqrt(EA/m')), 1.3/(zeta omega_n) for a slack element (the damper alone), and the drag
    limit of a node moving at ``speed`` [m/s] through the water (default: the flight speed
    plus the current). Computed by the Rust core."""
    if speed is None:
        speed = config.flight.speed + float(np.linalg.norm(config.environment.current))
    return sm2_model(config).stable_step(float(speed))


def sm2_input(config: Config, r0, v0, theta_w: float | None = None) -> np.ndarray:
    """The 13 SM2 inputs: suspension point position r0 [m] and velocity v0 [m/s] (NED),
    the configuration's current and wind [m/s], wing incidence [rad]."""
    env = config.environment
    tw = config.sonar.wing_incidence if theta_w is None else theta_w
    return np.concatenate([np.asarray(r0, float), np.asarray(v0, float), env.current,
                           env.wind, [tw]])


@dataclass
class TowTrim:
    """A steady, straight tow of SM2 (seed §2.5): an equilibrium of the dynamic model.

    Attributes
    ----------
    speed : float  [m/s], heading : float [rad]
    tension : (3,) force the cable exerts on the helicopter at the suspension point, NED [N]
    sonar_position : (3,) sonar CG relative to the suspension point, NED [m]
    sonar_depth : float  CG below the sea surface [m]
    sonar_pitch : float  [rad];  wing_incidence : float [rad]
    nodes : (N+1, 3) node positions NED [m]: 0 the suspension point, N the sonar joint
    state : SM2 state vector (labels ``state_names``); inputs : the 13 SM2 inputs
    residual_norm, iterations, history (residual norm per Newton iteration over the final
    solve), residuals (equation -> residual [m/s^2 or rad/s^2])
    """

    speed: float
    heading: float
    tension: np.ndarray
    sonar_position: np.ndarray
    sonar_depth: float
    sonar_pitch: float
    wing_incidence: float
    nodes: np.ndarray
    state: np.ndarray
    inputs: np.ndarray
    residual_norm: float
    iterations: int
    history: list[float]
    residuals: dict[str, float]
    config: Config = field(repr=False)

    @property
    def state_names(self) -> tuple[str, ...]:
        return sm2_state_names(self.config.cable.n_elements)

    @property
    def direction(self) -> np.ndarray:
        """Unit vector of the direction of flight (NED)."""
        return np.array([math.cos(self.heading), math.sin(self.heading), 0.0])

    @property
    def sonar_x(self) -> float:
        """Sonar CG relative to the suspension point along the flight direction [m] (< 0 aft)."""
        return float(self.sonar_position @ self.direction)

    @property
    def tension_magnitude(self) -> float:
        return float(np.linalg.norm(self.tension))

    @property
    def tension_x(self) -> float:
        """Component of ``tension`` along the flight direction [N] (< 0: pulls aft)."""
        return float(self.tension @ self.direction)

    @property
    def tension_z(self) -> float:
        """Vertical (NED, down positive) component of ``tension`` [N]."""
        return float(self.tension[2])

    def simulate(self, duration: float, *, dt: float | None = None,
                 sample_dt: float = 0.1, callback=None) -> TowResult:
        """Integrate SM2 from this trim with the suspension point flying on at ``speed``."""
        return simulate_tow(self.config, self.state, duration, start=self.inputs[:3],
                            velocity=self.inputs[3:6], theta_w=self.wing_incidence, dt=dt,
                            sample_dt=sample_dt, callback=callback)


def _equation_names(n: int, depth_mode: bool) -> list[str]:
    names = []
    for i in range(1, n):
        names += [f"node {i} along-track force", f"node {i} vertical force"]
    names += ["sonar surge force (u_dot)", "sonar heave force (w_dot)",
              "sonar pitch moment (q_dot)"]
    if depth_mode:
        names.append("sonar depth - requested depth [m]")
    return names


class _TrimProblem:
    """The planar SM2 trim in the vertical plane of the flight direction.

    The seed's unknowns are the nodes' (dx_i, z_i) and the sonar's (dx_L, z_L, theta_L).
    Newton–Raphson is run on an equivalent set that describes the same configurations:
    the angle gamma_k of each element from the downward vertical (positive trailing aft)
    and its strain eps_k, k = 1 … N (the last element ends at the sonar joint, which with
    theta_L gives the CG), plus theta_L: 2N + 1 = 3 + 2(N-1) unknowns. In these coordinates
    a rotating element is not spuriously stretched, so Newton converges in a few
    iterations (in Cartesian node coordinates the axial stiffness EA/l0, ~1000x the
    pendulum stiffness, makes every step overshoot). With ``depth``, the wing incidence is
    one more unknown and the sonar depth one more equation.
    """

    def __init__(self, config: Config, speed: float, heading: float, depth: float | None):
        self.cfg = config
        self.model = sm2_model(config)
        self.n = config.cable.n_elements
        self.speed = speed
        self.heading = heading
        self.h = np.array([math.cos(heading), math.sin(heading), 0.0])
        self.r0 = np.array([0.0, 0.0, -config.flight.altitude])
        self.depth = depth
        self.theta_w = config.sonar.wing_incidence
        self.joint = np.asarray(config.sonar.joint, dtype=float)
        self.names = _equation_names(self.n, depth is not None)

    def state(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = self.n
        gam, eps = z[0:2 * n:2], z[1:2 * n:2]
        theta = z[2 * n]
        tw = self.theta_w if self.depth is None else z[2 * n + 1]
        seg = self.cfg.cable.l0 * (1.0 + eps)
        d = -np.sin(gam)[:, None] * self.h + np.cos(gam)[:, None] * np.array([0.0, 0.0, 1.0])
        nodes = self.r0 + np.cumsum(seg[:, None] * d, axis=0)  # nodes 1 … N
        vel = self.speed * self.h
        t_il = dcm_body_to_ned(0.0, theta, self.heading)
        rl = nodes[-1] - t_il @ self.joint
        sonar = np.concatenate([t_il.T @ vel, [0.0, 0.0, 0.0], [0.0, theta, self.heading], rl])
        x = pack_sm2(np.tile(vel, (n - 1, 1)), nodes[:-1], sonar)
        return x, sm2_input(self.cfg, self.r0, vel, tw)

    def residual(self, z: np.ndarray) -> np.ndarray:
        x, u = self.state(z)
        dx, _, _ = self.model.rhs(x, u)
        n = self.n
        lay = sm2_layout(n)
        acc = dx[lay.node_velocity]
        r = np.empty(len(self.names))
        r[0: 2 * (n - 1): 2] = acc @ self.h
        r[1: 2 * (n - 1): 2] = acc[:, 2]
        s = dx[lay.sonar]
        r[2 * (n - 1): 2 * (n - 1) + 3] = s[_I_SONAR["u_b"]], s[_I_SONAR["w_b"]], s[_I_SONAR["q_b"]]
        if self.depth is not None:
            r[-1] = x[-1] - self.depth
        return r

    def unknowns_from_state(self, x: np.ndarray, theta_w: float) -> np.ndarray:
        lay = sm2_layout(self.n)
        theta = x[lay.index("sonar.theta")]
        t_il = dcm_body_to_ned(0.0, theta, self.heading)
        joint = x[lay.sonar_position] + t_il @ self.joint
        nodes = np.vstack([self.r0, x[lay.node_position], joint])
        d = np.diff(nodes, axis=0)
        gam = np.arctan2(-(d @ self.h), d[:, 2])
        eps = np.linalg.norm(d, axis=1) / self.cfg.cable.l0 - 1.0
        z = np.column_stack([gam, eps]).ravel()
        extra = [theta] if self.depth is None else [theta, theta_w]
        return np.concatenate([z, extra])


def _hover_guess(cfg: Config) -> np.ndarray:
    """Plumb line (all gamma = 0), each element stretched by the tension it carries, the
    sonar pitched so that the joint is straight above its CG."""
    c, s, e = cfg.cable, cfg.sonar, cfg.environment
    n = c.n_elements
    g = e.gravity
    z0 = -cfg.flight.altitude
    m_n = c.mass_per_length * c.length / (n - 1)
    v_n = math.pi * c.diameter ** 2 / 4 * c.length / (n - 1)
    w_sonar = (s.mass - e.water_density * s.volume) * g
    jx, _, jz = s.joint
    theta = math.atan2(jx, -jz) if (jx or jz) else 0.0
    z = z0 + c.l0 * np.arange(0, n + 1)  # nodes 0 … N
    eps = np.zeros(n)
    for _ in range(3):
        mid = 0.5 * (z[:-1] + z[1:])
        rho_el = np.where(mid > 0, e.water_density, e.air_density)
        w_nodes = (m_n - 0.5 * (rho_el[:-1] + rho_el[1:]) * v_n) * g
        tension = w_sonar + np.concatenate([np.cumsum(w_nodes[::-1])[::-1], [0.0]])
        eps = np.maximum(tension, 0.0) / c.axial_stiffness
        z = z0 + np.concatenate([[0.0], np.cumsum(c.l0 * (1 + eps))])
    return np.concatenate([np.column_stack([np.zeros(n), eps]).ravel(), [theta]])


def _newton(fun: Callable[[np.ndarray], np.ndarray], z0: np.ndarray, names: list[str], *,
            tol: float = 1e-6, max_iter: int = 40) -> tuple[np.ndarray, list[float], np.ndarray]:
    """The tow trim's Newton–Raphson: a forward-difference Jacobian rebuilt at every
    iteration, backtracking (:func:`helitow.numerics.newton`).

    ``tol`` [m/s^2, rad/s^2] on the residual norm: 1e-6 is ~100x the rounding floor of
    the node accelerations at N = 50 (EA/l0 times 1e-14 m of coordinate rounding, over a
    node mass of ~1 kg) and a micro-newton on a kilogram."""
    z, r, _, hist = newton(lambda z: (fun(z), None), z0, names, tol=tol, max_iter=max_iter,
                           fd_step=lambda z, j: 1e-7 * max(1.0, abs(z[j])))
    return z, hist, r


def _check_finite(name: str, value: float, *, positive: bool = False, nonneg: bool = False):
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise ConfigError(f"{name}: must be a finite number, got {value!r}")
    if positive and not value > 0:
        raise ConfigError(f"{name}: must be > 0, got {value!r}")
    if nonneg and not value >= 0:
        raise ConfigError(f"{name}: must be >= 0, got {value!r}")


def trim_tow(config: Config, speed: float, *, heading: float = 0.0,
             depth: float | None = None, guess: TowTrim | None = None,
             max_iter: int = 40) -> TowTrim:
    """Planar SM2 trim (seed §2.5) by Newton–Raphson.

    Unknowns: the along-track offset and depth of the N-1 inner nodes and the sonar's
    along-track offset, depth and pitch (3 + 2(N-1)); equations: zero acceleration of every
    node and zero surge, heave and pitch acceleration of the sonar. All bodies move at
    ``speed`` [m/s] along ``heading`` [rad]; the suspension point is at ``flight.altitude``.
    With ``depth`` [m] the sonar depth is held and the wing incidence is solved for instead.
    The solution is continued in speed from the plumb hover line (or from ``guess``).

    Raises :class:`TrimError` (with a table of the residual of each equation) when it does
    not converge.
    """
    _check_finite("speed", speed, nonneg=True)
    _check_finite("heading", heading)
    if depth is not None:
        _check_finite("depth", depth, positive=True)
        if speed < 0.5:
            raise TrimError(f"depth {depth} m cannot be held by the wing at speed {speed} m/s: "
                            "below 0.5 m/s the wing gives no usable lift and the depth is set "
                            "by the cable length alone")
    # continuation in speed, from the plumb hover line or from the guess
    if guess is not None and guess.config.cable.n_elements == config.cable.n_elements:
        v = guess.speed
        z = _TrimProblem(config, v, heading, None).unknowns_from_state(guess.state, 0.0)
    else:
        v, z = 0.0, _hover_guess(config)
    prob = _TrimProblem(config, v, heading, None)
    z, hist, r = _newton(prob.residual, z, prob.names, max_iter=max_iter)
    step = 2.0
    while v != speed:
        v_next = speed if abs(speed - v) <= step else v + math.copysign(step, speed - v)
        trial = _TrimProblem(config, v_next, heading, None)
        try:
            z_next, hist, r = _newton(trial.residual, z, trial.names, max_iter=max_iter)
        except TrimError as err:
            if step > 0.05:
                step /= 2
                continue
            raise TrimError(f"tow trim at {speed} m/s failed during continuation at "
                            f"{v_next:.3f} m/s: {err.reason}", err.residuals, err.iterations,
                            err.history) from None
        prob, z, v = trial, z_next, v_next
        step = min(2 * step, 4.0)
    if depth is not None:
        # continuation in depth from the natural trim; the wing incidence is now unknown
        x, _ = prob.state(z)
        d, tw = float(x[-1]), config.sonar.wing_incidence
        dstep = 10.0
        while d != depth:
            d_next = depth if abs(depth - d) <= dstep else d + math.copysign(dstep, depth - d)
            trial = _TrimProblem(config, speed, heading, d_next)
            try:
                z_next, hist, r = _newton(trial.residual, trial.unknowns_from_state(x, tw),
                                          trial.names, max_iter=max_iter)
            except TrimError as err:
                if dstep > 0.2:
                    dstep /= 2
                    continue
                raise TrimError(f"sonar depth {depth} m at {speed} m/s is not reachable "
                                f"(failed at {d_next:.2f} m): {err.reason}", err.residuals,
                                err.iterations, err.history) from None
            tw = float(z_next[-1])
            if abs(tw) > config.sonar.stall_angle:
                raise TrimError(f"sonar depth {depth} m at {speed} m/s is not reachable: it "
                                "needs a wing incidence beyond the stall angle "
                                f"({math.degrees(config.sonar.stall_angle):.1f} deg; "
                                f"{math.degrees(tw):.1f} deg already at {d_next:.2f} m)",
                                dict(zip(trial.names, map(float, r))), len(hist) - 1, hist)
            prob, z, d = trial, z_next, d_next
            x, _ = prob.state(z)
            dstep = min(2 * dstep, 40.0)
    x, u = prob.state(z)
    return _make_trim(prob, x, u, z, hist, r)


def _make_trim(prob: _TrimProblem, x, u, z, hist, r) -> TowTrim:
    cfg, n = prob.cfg, prob.n
    _, f_top, _ = prob.model.rhs(x, u)
    lay = sm2_layout(n)
    pos = x[lay.sonar_position]
    t_il = dcm_body_to_ned(*x[lay.sonar_attitude])
    joint = pos + t_il @ np.asarray(cfg.sonar.joint)
    nodes = np.vstack([prob.r0, x[lay.node_position], joint])
    return TowTrim(
        speed=prob.speed,
        heading=prob.heading,
        tension=np.asarray(f_top),
        sonar_position=pos - prob.r0,
        sonar_depth=float(pos[2]),
        sonar_pitch=float(x[lay.index("sonar.theta")]),
        wing_incidence=float(u[12]),
        nodes=nodes,
        state=x,
        inputs=u,
        residual_norm=float(np.linalg.norm(r)),
        iterations=len(hist) - 1,
        history=list(hist),
        residuals=dict(zip(prob.names, map(float, r))),
        config=cfg,
    )


#: A time schedule: a number (held) or (t [s], values) knots, piecewise linear.
ScheduleLike = float | tuple[Sequence[float] | np.ndarray, Sequence[float] | np.ndarray]

#: Labels of the ``winch`` array of a :func:`simulate_tow` result with a winch or a
#: wing-incidence schedule: unstretched length [m], active elements, theta_w [rad], pay-out
#: rate [m/s].
WINCH_OUTPUTS = ("cable_length", "active_elements", "wing_incidence", "length_rate")


def _schedule(name: str, value: ScheduleLike) -> _core.Schedule:
    """A :class:`helitow._core.Schedule` from a number or (t, values) knots."""
    if isinstance(value, tuple):
        if len(value) != 2:
            raise ConfigError(f"{name}: expected a number or a pair (t, values)")
        t, v = (np.ascontiguousarray(np.atleast_1d(a), dtype=float) for a in value)
        try:
            return _core.Schedule(t, v, name)
        except ValueError as e:
            raise ConfigError(str(e)) from None
    _check_finite(name, value)
    return _core.Schedule.constant(float(value))


def simulate_tow(config: Config, x0, duration: float, *, velocity=None, start=None,
                 path: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
                 theta_w: ScheduleLike | None = None, dt: float | None = None,
                 sample_dt: float = 0.1, t0: float = 0.0,
                 callback: Callable[[float, float], None] | None = None,
                 length_rate: ScheduleLike | None = None) -> TowResult:
    """Forward simulation of SM2, entirely in Rust, with the suspension point prescribed.

    Either ``velocity`` (NED [m/s], constant, from ``start`` [m], default the point at
    ``flight.altitude`` above the origin) or ``path`` = (t [s], r (k, 3) [m], v (k, 3) [m/s])
    interpolated by cubic Hermite. ``dt`` defaults to ``simulation.dt``; the state is sampled
    every ``sample_dt`` [s] (rounded to whole steps). ``callback(t_done, t_total)`` is
    called between chunks of steps.

    ``theta_w`` [rad] is the wing incidence: a number, or (t [s], theta_w [rad]) knots of a
    piecewise-linear schedule. ``length_rate`` [m/s] is the winch's pay-out rate (> 0 pays
    out, < 0 hauls in; a number or (t, rate) knots), from the unstretched ``cable.length``
    at ``t0``; the rate, its slope and the length are checked against ``[winch]``
    (:class:`ValueError` naming the limit). With either schedule the state has the winch's
    N_max = ``sm2_model(config).winch_elements`` elements (``x0`` may be a state of the
    configured cable; the nodes not yet paid out are parked at the suspension point),
    ``metadata["n_elements"]`` is N_max, ``dt`` defaults to at most the winch's stable
    step, and ``result.get("winch", name)`` gives per sample each of
    :data:`WINCH_OUTPUTS`.

    Raises :class:`SimulationError` naming the time, block and state that went non-finite;
    its ``result`` holds the samples computed until then.
    """
    model = sm2_model(config)
    n = config.cable.n_elements
    _check_finite("duration", duration, nonneg=True)
    scheduled = length_rate is not None or isinstance(theta_w, tuple)
    sched: dict[str, _core.Schedule] = {}
    if length_rate is not None:
        sched["length_rate"] = _schedule("length_rate", length_rate)
    if isinstance(theta_w, tuple):
        sched["theta_w"] = _schedule("theta_w", theta_w)
    if dt is None:
        dt = config.simulation.dt
        if length_rate is not None:
            speed = config.flight.speed + float(np.linalg.norm(config.environment.current))
            dt = min(dt, model.winch_stable_step(speed))
    _check_finite("dt", dt, positive=True)
    _check_finite("sample_dt", sample_dt, positive=True)
    x0 = np.ascontiguousarray(x0, dtype=float)
    n_out = model.winch_elements if length_rate is not None else n
    allowed = {model.n_states, 6 * (n_out - 1) + 12}
    if x0.shape not in {(k,) for k in allowed}:
        raise ValueError(f"x0 must have {model.n_states} SM2 states for N = {n}"
                         + (f" or {6 * (n_out - 1) + 12} for the winch's N_max = {n_out}"
                            if n_out != n else ""))
    n_steps = int(round(duration / dt))
    every = max(1, int(round(sample_dt / dt)))
    env = config.environment
    cur = np.asarray(env.current, float)
    wind = np.asarray(env.wind, float)
    tw = (config.sonar.wing_incidence if theta_w is None or isinstance(theta_w, tuple)
          else float(theta_w))
    if path is not None:
        pt, pr, pv = (np.ascontiguousarray(a, dtype=float) for a in path)
        point = _core.Path.hermite(pt, pr, pv)
    else:
        v = np.zeros(3) if velocity is None else np.asarray(velocity, float)
        r0 = (np.array([0.0, 0.0, -config.flight.altitude]) if start is None
              else np.asarray(start, float))
        point = _core.Path.linear(r0, v, t0)
    run = model.simulate(x0, _core.Steps(dt, n_steps, every, t0), point,
                         _core.Sm2Inputs(cur, wind, tw), callback,
                         length_rate=sched.get("length_rate"), theta_w=sched.get("theta_w"))
    samples, aux, fail = run.samples, run.outputs, run.failure
    t = t0 + dt * every * np.arange(1, samples.shape[0] + 1)
    names = sm2_state_names(n_out)
    meta = {
        "version": _core.__version__,
        "config": config.to_dict(),
        "dt": dt,
        "n_elements": n_out,
        "t0": t0,
        "seed": None,
        "wing_incidence": tw,
    }
    ok = fail is None
    msg = ""
    if fail is not None:
        tf_, idx, block, state = fail.t, fail.index, fail.block, fail.state
        msg = (f"SM2 simulation diverged at t = {tf_:.4f} s: {block} state '{state}' "
               f"(index {idx}) became non-finite (dt = {dt} s; stable step for "
               f"N = {n} is about {stable_step(config):.4g} s)")
    arrays = {"x": samples.T, "suspension_force": aux[:, :3].T,
              "suspension_position": aux[:, 3:6].T}
    labels = {"x": names, "suspension_force": ("fx_e", "fy_e", "fz_e"),
              "suspension_position": ("x_e", "y_e", "z_e")}
    if scheduled:
        arrays["winch"], labels["winch"] = aux[:, 6:10].T, WINCH_OUTPUTS
        meta["winch"] = {"length_rate": length_rate is not None,
                         "configured_elements": n}
    res = TowResult(t, arrays, labels, success=ok, message=msg or "completed", metadata=meta)
    if not ok:
        raise SimulationError(msg, t=tf_, block=block, state=state, index=idx, result=res)
    return res
