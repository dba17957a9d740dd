"""The UH-60A helicopter (SM1, seed §2.1): trim by periodic shooting (seed §2.5) and
forward simulation with piecewise-constant controls, all integrated by the Rust RK4.

State order: ``helitow.HELI_STATE_NAMES`` (25); controls ``HELI_CONTROL_NAMES``:
θ0 (main-rotor collective at the blade root), A1s (lateral cyclic, positive right), B1s
(longitudinal cyclic, positive tilts the disc forward), θ0TR (tail-rotor collective at the
0.75 R, before the δ3 coupling), all [rad]. Reported collectives are also given at 0.75 R.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import helitow._core as _core

from .config import Config
from .errors import ConfigError, SimulationError
from .frames import KT, dcm_body_to_ned
from .numerics import newton

__all__ = [
    "HELI_STATE_NAMES",
    "HELI_CONTROL_NAMES",
    "HeliTrim",
    "HeliResult",
    "heli_model",
    "trim_helicopter",
    "simulate_helicopter",
    "KT",
    "shift_blades",
]

HELI_STATE_NAMES: tuple[str, ...] = tuple(_core.heli_state_names())
HELI_CONTROL_NAMES: tuple[str, ...] = tuple(_core.heli_control_names())
_I = {n: i for i, n in enumerate(HELI_STATE_NAMES)}
N_BLADES: int = _core.N_BLADES  # fixed by the 25-state layout of the core
_DEBUG = False


@functools.lru_cache(maxsize=16)
def heli_model(config: Config) -> _core.HeliModel:
    """The Rust SM1 model for a configuration (cached: configurations are frozen)."""
    from .uh60 import heli_params

    return _core.HeliModel(heli_params(config))


@dataclass
class HeliTrim:
    """A periodic trim of SM1 (seed §2.5): x(T) = x(0) over one blade passage
    T = 2π/(N_b Ω) (flap states shifted by one blade), with constant controls.

    Attributes: ``speed`` [m/s] (airspeed), ``controls`` (θ0 root, A1s, B1s, θ0TR) [rad],
    ``state`` (25 states at t = 0), ``theta0_75``/``theta0_tr_75`` [rad] (collectives at
    0.75 R), ``pitch``/``roll``/``sideslip`` [rad] (period means), ``power_mr``/``power_tr``
    [W] (period-mean shaft powers), ``tow_force`` (NED [N], as applied: in a turn at its
    mid-period direction), ``turn_rate`` [rad/s], ``residual_norm``,
    ``iterations``, ``history``, ``residuals`` (equation -> scaled residual)."""

    speed: float
    controls: np.ndarray
    state: np.ndarray
    theta0_75: float
    theta0_tr_75: float
    pitch: float
    roll: float
    sideslip: float
    power_mr: float
    power_tr: float
    tow_force: np.ndarray
    climb_rate: float
    residual_norm: float
    iterations: int
    history: list[float]
    residuals: dict[str, float]
    period: float
    config: Config = field(repr=False)
    turn_rate: float = 0.0

    @property
    def theta0(self) -> float:
        return float(self.controls[0])

    @property
    def a1s(self) -> float:
        return float(self.controls[1])

    @property
    def b1s(self) -> float:
        return float(self.controls[2])

    @property
    def theta0_tr(self) -> float:
        return float(self.controls[3])

    @property
    def power(self) -> float:
        """Total shaft power, main + tail rotor [W]."""
        return self.power_mr + self.power_tr

    def simulate(self, duration: float, **kw) -> HeliResult:
        """Fly on from this trim with its controls held (SM1 forward simulation)."""
        kw.setdefault("tow_force", self.tow_force)
        return simulate_helicopter(self.config, self.state, self.controls, duration, **kw)


class HeliResult:
    """Forward simulation of SM1: ``t`` (n_t,) [s], ``x`` (25, n_t) labelled by
    ``state_names``, ``controls`` (4, n_t), ``power_mr``/``power_tr`` (n_t,) [W]."""

    def __init__(self, t, x, controls, power_mr, power_tr, success, message, metadata):
        self.t, self.x, self.controls = t, x, controls
        self.power_mr, self.power_tr = power_mr, power_tr
        self.success, self.message, self.metadata = success, message, metadata
        self.state_names = HELI_STATE_NAMES

    def get(self, name: str) -> np.ndarray:
        return self.x[_I[name]]


def _period(config: Config) -> float:
    return 2.0 * math.pi / (N_BLADES * config.helicopter.main_rotor.omega)


def _shoot(model, x0, u, wind, ext, dt, n):
    """Integrate one blade passage; returns the final state and the samples (incl. x0)."""
    run = model.simulate(x0, _core.Steps(dt, n, 1), _core.HeliInputs(u, wind, ext))
    xf, samples, diag, fail = run.x_final, run.samples, run.outputs, run.failure
    if fail is not None:
        return None, None, None
    return xf, np.vstack([x0, samples]), diag


# unknowns: the 25 states at t = 0 without the gauges x, y, z, psi, Psi (20) + 4 controls
_GAUGES = ("x_e", "y_e", "z_e", "psi", "Psi")
_FREE = tuple(n for n in HELI_STATE_NAMES if n not in _GAUGES)
_FREE_IDX = np.array([_I[n] for n in _FREE])
_PERIODIC = tuple(n for n in _FREE)  # 20 rows: body states, flaps (shifted), inflow


def _equation_names(bank: float | None, hover: bool = False, turning: bool = False) -> list[str]:
    names = [f"periodicity {n}" for n in _PERIODIC]
    names += ["turn rate ((psi(T) - psi(0))/T = turn_rate)" if turning
              else "zero turn rate (psi(T) = psi(0))", "climb rate"]
    if hover:  # the bank then follows from the tail rotor's side force
        return names + ["hover: zero mean u", "hover: zero mean v"]
    return names + ["mean airspeed",
                    "bank angle" if bank is not None else "zero sideslip (mean v)"]


def shift_blades(x: np.ndarray) -> np.ndarray:
    """The state at t = 0 with the blades renumbered by one: what x(T) must equal."""
    y = x.copy()
    for k in range(N_BLADES):
        j = (k + 1) % N_BLADES
        y[_I[f"beta_dot_{k + 1}"]] = x[_I[f"beta_dot_{j + 1}"]]
        y[_I[f"beta_{k + 1}"]] = x[_I[f"beta_{j + 1}"]]
    return y


def _state_scale(config: Config) -> np.ndarray:
    """Typical magnitude of each free state and control, to scale the Newton problem."""
    s = np.ones(len(_FREE) + 4)
    for k, n in enumerate(_FREE):
        if n in ("u_b", "v_b", "w_b"):
            s[k] = 10.0
        elif n.startswith(("p_b", "q_b", "r_b")):
            s[k] = 0.1
        elif n.startswith("beta_dot"):
            s[k] = 1.0
        elif n.startswith(("beta_", "phi", "theta")):
            s[k] = 0.1
        elif n.startswith("nu"):
            s[k] = 0.05
    s[-4:] = 0.1
    return s


def _check_trim_inputs(speed, climb_rate, sideslip, bank, tow_force) -> np.ndarray:
    """ConfigError naming the argument for a bad trim input; returns the tow force."""
    for name, val in (("speed", speed), ("climb_rate", climb_rate), ("sideslip", sideslip)):
        if not isinstance(val, (int, float)) or not math.isfinite(val):
            raise ConfigError(f"{name}: must be a finite number, got {val!r}")
    if speed < 0:
        raise ConfigError(f"speed: must be >= 0, got {speed!r}")
    if bank is not None and not (math.isfinite(bank) and abs(bank) < math.radians(60)):
        raise ConfigError(f"bank: must be a finite angle within +-60 deg, got {bank!r}")
    tow = np.zeros(3) if tow_force is None else np.asarray(tow_force, dtype=float)
    if tow.shape != (3,) or not np.all(np.isfinite(tow)):
        raise ConfigError(f"tow_force: must be 3 finite numbers (NED, N), got {tow_force!r}")
    return tow


def trim_helicopter(config: Config, speed: float, *, tow_force=None, climb_rate: float = 0.0,
                    sideslip: float = 0.0, bank: float | None = None, heading: float = 0.0,
                    guess: HeliTrim | None = None, steps_per_period: int = 36,
                    tol: float = 1e-8, max_iter: int = 30, turn_rate: float = 0.0) -> HeliTrim:
    """Periodic-shooting trim of SM1 (seed §2.5).

    Unknowns: the 25 states at t = 0 (less five gauges: x, y, z, heading ψ and the rotor
    azimuth Ψ, which are set) and the 4 controls; equations: periodicity of the 20 other
    states over one blade passage (flap states shifted by one blade), zero turn rate, the
    climb rate, the period-mean airspeed ``speed`` [m/s] and zero mean sideslip (or, with
    ``bank`` [rad], that bank angle). A constant ``tow_force`` (NED [N]) acts at the
    suspension point. Newton–Raphson with a finite-difference Jacobian (one shooting per
    column) and Broyden rank-one updates between Jacobians; backtracking line search.

    At low speed a zero-bank trim is a sideslipping one (the fuselage and fin must carry the
    tail rotor's side force): about 14 deg at 40 kt and 59 deg at 20 kt for the default
    UH-60A. Hilbert's table, like ``helitow trim-heli``, trims at zero sideslip below 60 kt.

    With ``turn_rate`` [rad/s] (positive right, heading increasing) the trim is a steady
    level turn: the heading gains ``turn_rate`` T over the period instead of nothing (the
    body velocities, rates and attitude stay periodic) and the body rates of the initial
    guess are those of the turn. ``tow_force`` is then the force at t = 0 (heading
    ``heading``), turning with the helicopter: it is held over the period at its direction
    at mid-period, rotated by ``turn_rate`` T/2 about the vertical (T = one blade passage,
    ~0.058 s: at 0.067 rad/s the true force turns by ±0.11 deg about that mean, a periodic
    ±2e-3 |T_h| side force with no mean; the period mean is right to (ΩT)²/24 ~ 1e-6 |T|).

    Raises :class:`TrimError` with each equation's residual when it does not converge.
    """
    tow = _check_trim_inputs(speed, climb_rate, sideslip, bank, tow_force)
    model = heli_model(config)
    wind = np.zeros(3)
    period = _period(config)
    # --- steady turn (turn_rate != 0): the tow force at its mid-period direction
    turning = _check_turn_rate(turn_rate) != 0.0
    if turning:
        tow = _rz(turn_rate * period / 2.0) @ tow
    # --- end of the steady-turn block
    n = int(steps_per_period)
    dt = period / n
    h = config.flight.altitude
    hover = speed == 0.0
    names = _equation_names(bank, hover, turning)
    scale = _state_scale(config)

    def assemble(z):
        x0 = np.zeros(25)
        x0[_FREE_IDX] = z[:20]
        x0[_I["z_e"]] = -h
        x0[_I["psi"]] = heading
        return x0, z[20:]

    def residual(z):
        x0, u = assemble(z)
        xf, traj, diag = _shoot(model, x0, u, wind, tow, dt, n)
        if xf is None:
            return np.full(len(names), np.nan), None
        per = (xf - shift_blades(x0))[_FREE_IDX] / period
        # trapezoidal period means
        w = np.full(n + 1, 1.0 / n)
        w[0] = w[-1] = 0.5 / n
        mean = w @ traj
        vel = mean[[_I["u_b"], _I["v_b"], _I["w_b"]]]
        r_turn = (xf[_I["psi"]] - x0[_I["psi"]]) / period
        if turning:
            r_turn -= turn_rate
        # climb rate: -(z(T) - z(0))/T
        climb = -(xf[_I["z_e"]] - x0[_I["z_e"]]) / period - climb_rate
        r_speed = (np.linalg.norm(vel) - speed) / 10.0
        if hover:  # |v| has a kink at 0: hold the mean body velocity's u and v at zero
            r_speed, r_lat = vel[0] / 10.0, vel[1] / 10.0
        elif bank is not None:
            r_lat = (mean[_I["phi"]] - bank) * 10.0
        else:  # mean sideslip: v = tan(beta) * sqrt(u^2 + w^2)
            r_lat = (vel[1] - math.tan(sideslip) * math.hypot(vel[0], vel[2])) / 10.0
        res = np.concatenate([per / (scale[:20] * 10.0), [r_turn * 10.0, climb, r_speed,
                                                           r_lat]])
        return res, (mean, diag, traj)

    z = _initial_guess(config, speed, guess, heading, tow, bank, sideslip)
    if turning:
        _turn_rates_guess(z, turn_rate)
    z, r, aux, hist = newton(residual, z, names, tol=tol, max_iter=max_iter,
                             fd_step=lambda z, j: 1e-6 * scale[j], jacobian_every=4,
                             scale=scale, max_scaled_step=2.0,
                             what=f"helicopter trim at {speed / KT:.1f} kt")
    x0, u = assemble(z)
    mean, diag, traj = aux
    trim = _make_trim(config, speed, x0, u, mean, diag, tow, climb_rate, hist, r, names,
                      period)
    trim.turn_rate = float(turn_rate)
    return trim


def _check_turn_rate(turn_rate) -> float:
    if isinstance(turn_rate, bool) or not isinstance(turn_rate, (int, float)) \
            or not math.isfinite(turn_rate):
        raise ConfigError(f"turn_rate: must be a finite number [rad/s], got {turn_rate!r}")
    if abs(turn_rate) > 1.0:
        raise ConfigError(f"turn_rate: must be within +-1 rad/s, got {turn_rate!r}")
    return float(turn_rate)


def _rz(angle: float) -> np.ndarray:
    """Rotation about the NED vertical (positive: clockwise seen from above)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _turn_rates_guess(z: np.ndarray, turn_rate: float) -> None:
    """Set the body rates of the unknowns ``z`` to those of a level turn at its attitude:
    (p, q, r) = turn_rate (-sin θ, sin φ cos θ, cos φ cos θ)."""
    k = {n: i for i, n in enumerate(_FREE)}
    phi, theta = z[k["phi"]], z[k["theta"]]
    z[k["p_b"]] = -turn_rate * math.sin(theta)
    z[k["q_b"]] = turn_rate * math.sin(phi) * math.cos(theta)
    z[k["r_b"]] = turn_rate * math.cos(phi) * math.cos(theta)


def _make_trim(config, speed, x0, u, mean, diag, tow, climb_rate, hist, r, names, period):
    from .uh60 import collective_at_075, tail_collective_at_075

    vel = mean[[_I["u_b"], _I["v_b"], _I["w_b"]]]
    sideslip = math.atan2(vel[1], max(math.hypot(vel[0], vel[2]), 1e-9))
    w = np.full(diag.shape[0], 1.0 / (diag.shape[0] - 1))
    w[0] = w[-1] = 0.5 / (diag.shape[0] - 1)
    return HeliTrim(
        speed=speed,
        controls=np.asarray(u, float),
        state=x0,
        theta0_75=collective_at_075(config, u[0]),
        theta0_tr_75=tail_collective_at_075(config, u[3]),
        pitch=float(mean[_I["theta"]]),
        roll=float(mean[_I["phi"]]),
        sideslip=sideslip,
        power_mr=float(w @ diag[:, 0]),
        power_tr=float(w @ diag[:, 1]),
        tow_force=tow,
        climb_rate=climb_rate,
        residual_norm=float(np.linalg.norm(r)),
        iterations=len(hist) - 1,
        history=hist,
        residuals=dict(zip(names, map(float, r))),
        period=period,
        config=config,
    )


def _body_velocity(speed: float, phi: float, theta: float, heading: float,
                   sideslip: float) -> np.ndarray:
    """Body velocity for straight level flight at ``speed`` along ``heading``, attitude
    (phi, theta, heading + sideslip-induced yaw)."""
    t_ib = dcm_body_to_ned(phi, theta, heading + sideslip)
    return t_ib.T @ np.array([speed * math.cos(heading), speed * math.sin(heading), 0.0])


def quasi_trim(config: Config, speed: float, *, tow_force=None, bank: float | None = None,
               sideslip: float = 0.0, heading: float = 0.0, controls=None,
               attitude=(0.0, 0.0), tol: float = 1e-4, max_iter: int = 30):
    """Azimuth-averaged trim: the fuselage held still at the flight condition while the
    rotor, the inflow and the tail rotor run to their periodic state; Newton (a
    finite-difference Jacobian updated by Broyden, rebuilt after a step that did not lower
    the residual) on the four controls and two attitude unknowns (phi and theta, or with
    ``bank`` the sideslip and theta) until the fuselage's period-mean accelerations
    vanish. The starting point of the periodic shooting. Returns (state at t = 0, controls)."""
    model = heli_model(config)
    period = _period(config)
    n = 36
    dt = period / n
    tow = np.zeros(3) if tow_force is None else np.asarray(tow_force, float)
    wind = np.zeros(3)
    from .uh60 import hover_inflow_guess

    rotor = np.zeros(25)
    rotor[[_I[f"beta_{k + 1}"] for k in range(N_BLADES)]] = math.radians(3.0)
    rotor[_I["nu_0"]] = hover_inflow_guess(config, speed)
    rotor[_I["nu_0_tr"]] = 0.05
    u0 = (np.array([math.radians(18.0), 0.0, math.radians(1.0), math.radians(10.0)])
          if controls is None else np.asarray(controls, float))
    q = np.concatenate([u0, [0.0 if bank is None else sideslip, attitude[1]]])
    if bank is None:
        q[4] = attitude[0]
    cache = {"x": rotor}

    def state(q):
        x = cache["x"].copy()
        if bank is None:
            phi, beta, theta = q[4], sideslip, q[5]
        else:
            phi, beta, theta = bank, q[4], q[5]
        x[[_I["u_b"], _I["v_b"], _I["w_b"]]] = _body_velocity(speed, phi, theta, heading, beta)
        x[[_I["p_b"], _I["q_b"], _I["r_b"]]] = 0.0
        x[_I["phi"]], x[_I["theta"]], x[_I["psi"]] = phi, theta, heading + beta
        x[_I["z_e"]] = -config.flight.altitude
        x[_I["Psi"]] = 0.0
        return x

    def residual(q, settle=8):
        x = state(q)
        u = q[:4]
        inputs = _core.HeliInputs(u, wind, tow, True)
        run = model.simulate(x, _core.Steps(dt, settle * n), inputs)
        xf, fail = run.x_final, run.failure
        if fail is not None:
            return np.full(6, np.nan), x
        # back to Psi = 0 with the blades renumbered (8 passages = 2 revolutions)
        xf[_I["Psi"]] = 0.0
        run = model.simulate(xf, _core.Steps(dt, n, 1), inputs)
        diag, fail = run.outputs, run.failure
        if fail is not None:
            return np.full(6, np.nan), x
        acc = diag[:, 3:9].mean(axis=0)
        scale = np.array([1.0, 1.0, 1.0, 0.1, 0.1, 0.1])
        return acc / scale, xf

    r, xr = residual(q, settle=40)
    cache["x"] = xr
    jac: np.ndarray | None = None
    for _ in range(max_iter):
        if not np.all(np.isfinite(r)):
            break
        if np.linalg.norm(r) < tol:
            break
        if jac is None:
            jac = np.empty((6, 6))
            for j in range(6):
                qj = q.copy()
                qj[j] += 1e-4
                rj, _ = residual(qj, settle=12)
                jac[:, j] = (rj - r) / 1e-4
        dq = np.linalg.lstsq(jac, -r, rcond=None)[0]
        big = np.max(np.abs(dq))
        if big > 0.05:
            dq *= 0.05 / big
        rn, xr = residual(q + dq, settle=12)
        if not np.all(np.isfinite(rn)) or np.linalg.norm(rn) > np.linalg.norm(r):
            jac = None  # Broyden's update stopped converging: a fresh Jacobian next
        else:
            jac = jac + np.outer(rn - r - jac @ dq, dq) / (dq @ dq)
        q, r = q + dq, rn
        cache["x"] = xr
        if _DEBUG:
            print("quasi-trim", np.linalg.norm(r), r.round(4), np.degrees(q).round(3))
    return state(q), q[:4], float(np.linalg.norm(r))


def _initial_guess(config: Config, speed: float, guess: HeliTrim | None, heading: float,
                   tow, bank, sideslip):
    """The azimuth-averaged quasi-trim, started from ``guess`` (controls and attitude of a
    neighbouring trim) when given."""
    kw: dict[str, Any] = {}
    if guess is not None:
        kw = {"controls": guess.controls, "attitude": (guess.roll, guess.pitch)}
    x0, u, _ = quasi_trim(config, speed, tow_force=tow, bank=bank, sideslip=sideslip,
                          heading=heading, **kw)
    return np.concatenate([x0[_FREE_IDX], u])


def simulate_helicopter(config: Config, x0, controls, duration: float, *, dt: float | None = None,
                        sample_dt: float | None = None, wind=None, tow_force=None) -> HeliResult:
    """SM1 forward simulation, all in Rust, with constant controls and inputs."""
    model = heli_model(config)
    period = _period(config)
    dt = period / 36 if dt is None else dt
    sample_dt = dt if sample_dt is None else sample_dt
    every = max(1, int(round(sample_dt / dt)))
    n = int(round(duration / dt))
    x0 = np.ascontiguousarray(x0, dtype=float)
    u = np.ascontiguousarray(controls, dtype=float)
    wind = np.zeros(3) if wind is None else np.asarray(wind, float)
    ext = np.zeros(3) if tow_force is None else np.asarray(tow_force, float)
    run = model.simulate(x0, _core.Steps(dt, n, every), _core.HeliInputs(u, wind, ext))
    samples, diag, fail = run.samples, run.outputs, run.failure
    t = dt * every * np.arange(1, samples.shape[0] + 1)
    ok = fail is None
    msg = "completed"
    if fail is not None:
        tf_, idx = fail.t, fail.index
        msg = (f"SM1 simulation diverged at t = {tf_:.4f} s: helicopter state "
               f"'{HELI_STATE_NAMES[idx]}' (index {idx}) became non-finite")
    res = HeliResult(t, samples.T, np.tile(u[:, None], (1, t.size)), diag[:, 0], diag[:, 1],
                     ok, msg, {"version": _core.__version__, "dt": dt,
                               "config": config.to_dict()})
    if not ok:
        raise SimulationError(msg, t=tf_, block="helicopter", state=HELI_STATE_NAMES[idx],
                              index=idx, result=res)
    return res
