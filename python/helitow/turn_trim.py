"""Steady-turn trims (issue 12; seed §2.5 mentions them without giving them): SM2 at rest in
the frame turning with the helicopter, SM1 with a turn rate among its constraints, and the
two in the paper's order with the tension passed on (:func:`trim_turn`).

Frames: NED (z down, sea surface z = 0). A turn of the sonar's path at speed V [m/s] and
radius R [m], ``direction`` +1 right (clockwise seen from above, heading increasing), -1
left, turns the whole towed system about a vertical axis at Ω = direction·V/R [rad/s]
(NED z component). The SM2 turn trim is gauged with the sonar CG at horizontal (0, 0),
flying north (heading 0), so the turn centre is at (0, direction·R): every point p moves
at v = Ω ẑ × (p − c) and accelerates at Ω ẑ × v, both smooth at R = ∞ (the planar trim).
"""

from __future__ import annotations

import argparse
import math
import os
from dataclasses import dataclass, field

import numpy as np

from .config import Config
from .errors import ConfigError, TrimError
from .frames import cross3, dcm_body_to_ned
from .heli import HeliTrim, trim_helicopter
from .numerics import newton
from .results import csv_text
from .states import SONAR_STATE_NAMES, pack_sm2, sm2_layout, sm2_state_names
from .tow import TowTrim, sm2_input, sm2_model, trim_tow

__all__ = [
    "TurnTowTrim",
    "TurnTrim",
    "trim_tow_turn",
    "trim_turn",
    "TURN_TRIM_COLUMNS",
    "add_trim_turn_parser",
    "cmd_trim_turn",
]

_I_SONAR = {n: i for i, n in enumerate(SONAR_STATE_NAMES)}
_SONAR_ACC = ("u_b", "v_b", "w_b", "p_b", "q_b", "r_b")


def _rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rigid_motion(p: np.ndarray, speed: float, kappa: float, direction: int):
    """Velocity and acceleration (NED) of points ``p`` (..., 3) of the turning frame: the
    rotation Ω = direction·V·κ about the vertical through c = (0, direction/κ), with the
    origin moving north at V."""
    px, py = p[..., 0], p[..., 1]
    v = np.zeros_like(p)
    a = np.zeros_like(p)
    v[..., 0] = speed * (1.0 - direction * kappa * py)
    v[..., 1] = direction * speed * kappa * px
    a[..., 0] = -(speed * kappa) ** 2 * px
    a[..., 1] = direction * speed ** 2 * kappa * (1.0 - direction * kappa * py)
    return v, a


@dataclass
class TurnTowTrim:
    """A steady turn of SM2: the cable and sonar at rest in the frame turning with the
    helicopter about a vertical axis.

    Frame of the numbers (see the module docstring): the sonar CG at horizontal (0, 0)
    flying north, the turn centre ``center`` = (0, direction·R, 0).

    Attributes
    ----------
    speed, radius : the sonar CG's path [m/s, m]; direction +1 right, -1 left;
    turn_rate : Ω = direction·V/R [rad/s] (NED z, positive right)
    tension : (3,) force of the cable on the helicopter at the suspension point, NED [N]
    tension_track : the same in the hook's track axes (along its velocity, right, down) [N]
    hook_position, hook_velocity : NED [m, m/s]; hook_radius [m], hook_speed [m/s],
    hook_track : direction of the hook's velocity [rad] (0 north, the sonar's is 0)
    sonar_position : (3,) CG [m]; sonar_radius [m] (= radius by the gauge);
    sonar_depth [m]; sonar_attitude (phi, theta, psi) [rad]; wing_incidence [rad]
    nodes : (N+1, 3) node positions NED [m]: 0 the suspension point, N the sonar joint
    state (SM2, ``state_names``) and inputs (13) of the trim; residual_norm, iterations,
    history (|R| over the last solve), residuals (equation -> residual)
    """

    speed: float
    radius: float
    direction: int
    turn_rate: float
    tension: np.ndarray
    tension_track: np.ndarray
    hook_position: np.ndarray
    hook_velocity: np.ndarray
    sonar_position: np.ndarray
    sonar_attitude: np.ndarray
    wing_incidence: float
    nodes: np.ndarray
    state: np.ndarray
    inputs: np.ndarray
    residual_norm: float
    iterations: int
    history: list[float]
    residuals: dict[str, float]
    unknowns: np.ndarray = field(repr=False)
    config: Config = field(repr=False)

    @property
    def state_names(self) -> tuple[str, ...]:
        return sm2_state_names(self.config.cable.n_elements)

    @property
    def center(self) -> np.ndarray:
        """The turn centre (NED, at the sea surface) [m]; infinitely far for a straight tow."""
        if not math.isfinite(self.radius):
            return np.array([0.0, math.copysign(math.inf, self.direction), 0.0])
        return np.array([0.0, self.direction * self.radius, 0.0])

    def radius_of(self, p: np.ndarray) -> np.ndarray:
        """Horizontal distance of points ``p`` (..., 3) from the turn axis [m]."""
        p = np.asarray(p, float)
        return np.hypot(p[..., 0], p[..., 1] - self.center[1])

    @property
    def hook_radius(self) -> float:
        return float(self.radius_of(self.hook_position))

    @property
    def sonar_radius(self) -> float:
        return float(self.radius_of(self.sonar_position))

    @property
    def hook_speed(self) -> float:
        return float(np.linalg.norm(self.hook_velocity))

    @property
    def hook_track(self) -> float:
        return float(math.atan2(self.hook_velocity[1], self.hook_velocity[0]))

    @property
    def sonar_depth(self) -> float:
        return float(self.sonar_position[2])

    @property
    def tension_magnitude(self) -> float:
        return float(np.linalg.norm(self.tension))

    @property
    def layback(self) -> float:
        """Horizontal distance from the suspension point to the sonar CG [m]."""
        return float(np.hypot(*(self.hook_position - self.sonar_position)[:2]))

    @property
    def hook_phase_lead(self) -> float:
        """Angle about the turn axis by which the hook leads the sonar [rad] (> 0 ahead)."""
        if not math.isfinite(self.radius):
            return 0.0
        c = self.center
        a = self.sonar_position - c
        b = self.hook_position - c
        ang = math.atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1])
        return self.direction * ang


class _TurnProblem:
    """SM2 in a steady turn of curvature ``kappa`` = 1/R [1/m] of the sonar's path.

    Unknowns: per element k = 1 … N (hook to joint) its angle gamma_k from the downward
    vertical in the vertical plane of the sonar's heading (positive trailing aft, as the
    planar trim), its angle lambda_k out of that plane (positive to the right, east) and its
    strain eps_k; then the sonar's phi, theta, psi; with ``depth`` the wing incidence:
    3N + 3 (+1). The element direction is (-sin γ cos λ, sin λ, cos γ cos λ): at λ = 0 the
    planar trim's. The chain is built from the hook, then moved horizontally so that the
    sonar CG is at (0, 0) (the gauge): the hook's radius and phase are outcomes.

    Equations: the 3(N-1) inner-node accelerations of the Rust SM2 right-hand side minus
    the centripetal acceleration Ω ẑ × v of the node; the sonar's six body-axis
    derivatives u̇, v̇, ẇ, ṗ, q̇, ṙ (zero in steady circular motion: body velocity and body
    rates constant); with ``depth`` the sonar depth minus the requested one.
    """

    def __init__(self, config: Config, speed: float, kappa: float, direction: int,
                 depth: float | None):
        self.cfg = config
        self.model = sm2_model(config)
        self.n = config.cable.n_elements
        self.lay = sm2_layout(self.n)
        self.speed, self.kappa, self.direction = speed, kappa, direction
        self.omega = direction * speed * kappa
        self.h = config.flight.altitude
        self.depth = depth
        self.theta_w = config.sonar.wing_incidence
        self.joint = np.asarray(config.sonar.joint, dtype=float)
        names = []
        for i in range(1, self.n):
            names += [f"node {i} along-track force", f"node {i} lateral force",
                      f"node {i} vertical force"]
        names += ["sonar surge force (u_dot)", "sonar sway force (v_dot)",
                  "sonar heave force (w_dot)", "sonar roll moment (p_dot)",
                  "sonar pitch moment (q_dot)", "sonar yaw moment (r_dot)"]
        if depth is not None:
            names.append("sonar depth - requested depth [m]")
        self.names = names

    def geometry(self, z: np.ndarray):
        """(hook position, nodes 1 … N (joint last), sonar CG, T_IL, theta_w)."""
        n = self.n
        gam, lam, eps = z[0:3 * n:3], z[1:3 * n:3], z[2:3 * n:3]
        phi, theta, psi = z[3 * n:3 * n + 3]
        tw = self.theta_w if self.depth is None else z[3 * n + 3]
        seg = self.cfg.cable.l0 * (1.0 + eps)
        d = np.column_stack([-np.sin(gam) * np.cos(lam), np.sin(lam),
                             np.cos(gam) * np.cos(lam)])
        rel = np.cumsum(seg[:, None] * d, axis=0)  # nodes 1 … N relative to the hook
        t_il = dcm_body_to_ned(phi, theta, psi)
        cg_rel = rel[-1] - t_il @ self.joint
        hook = np.array([-cg_rel[0], -cg_rel[1], -self.h])
        return hook, hook + rel, hook + cg_rel, t_il, tw

    def state(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        hook, nodes, cg, t_il, tw = self.geometry(z)
        v_nodes, _ = _rigid_motion(nodes[:-1], self.speed, self.kappa, self.direction)
        v_cg, _ = _rigid_motion(cg, self.speed, self.kappa, self.direction)
        w_b = t_il.T @ np.array([0.0, 0.0, self.omega])
        n = self.n
        sonar = np.concatenate([t_il.T @ v_cg, w_b, z[3 * n:3 * n + 3], cg])
        x = pack_sm2(v_nodes, nodes[:-1], sonar)
        v_hook, _ = _rigid_motion(hook, self.speed, self.kappa, self.direction)
        return x, sm2_input(self.cfg, hook, v_hook, tw)

    def residual(self, z: np.ndarray) -> np.ndarray:
        x, u = self.state(z)
        dx, _, _ = self.model.rhs(x, u)
        lay = self.lay
        _, a_c = _rigid_motion(x[lay.node_position], self.speed, self.kappa, self.direction)
        s = dx[lay.sonar]
        r = np.concatenate([(dx[lay.node_velocity] - a_c).ravel(),
                            [s[_I_SONAR[k]] for k in _SONAR_ACC]])
        if self.depth is not None:
            r = np.append(r, x[lay.index("sonar.z_e")] - self.depth)
        return r


def _unknowns_from_planar(trim: TowTrim, with_wing: bool) -> np.ndarray:
    """The turn trim's unknowns of a planar trim (heading 0): λ = 0, phi = psi = 0."""
    d = np.diff(trim.nodes, axis=0)
    ell = np.linalg.norm(d, axis=1)
    gam = np.arctan2(-d[:, 0], d[:, 2])
    lam = np.arcsin(np.clip(d[:, 1] / ell, -1.0, 1.0))
    eps = ell / trim.config.cable.l0 - 1.0
    z = np.column_stack([gam, lam, eps]).ravel()
    extra = [0.0, trim.sonar_pitch, 0.0] + ([trim.wing_incidence] if with_wing else [])
    return np.concatenate([z, extra])


def _solve(prob: _TurnProblem, z0: np.ndarray, max_iter: int):
    z, r, _, hist = newton(lambda z: (prob.residual(z), None), z0, prob.names, tol=1e-6,
                           max_iter=max_iter, fd_step=lambda z, j: 1e-7 * max(1.0, abs(z[j])),
                           what="SM2 turn trim")
    return z, r, hist


def _check_number(name: str, value, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{name}: must be a finite number, got {value!r}")
    if positive and not value > 0:
        raise ConfigError(f"{name}: must be > 0, got {value!r}")
    return float(value)


def _check_direction(direction) -> int:
    if direction not in (1, -1) or isinstance(direction, bool):
        raise ConfigError(f"direction: must be +1 (right) or -1 (left), got {direction!r}")
    return int(direction)


def trim_tow_turn(config: Config, speed: float, radius: float, *, direction: int = 1,
                  depth: float | None = None, guess: TurnTowTrim | None = None,
                  max_iter: int = 40) -> TurnTowTrim:
    """SM2 in a steady turn: the sonar CG on a circle of ``radius`` [m] at ``speed`` [m/s]
    (``direction`` +1 right, -1 left), the suspension point at ``flight.altitude`` at a
    radius and phase that are outcomes, every node and the sonar at rest in the turning
    frame (see :class:`_TurnProblem` for the unknowns and equations). ``radius`` may be
    ``math.inf`` (the planar trim, in this parametrisation). With ``depth`` [m] the sonar
    depth is held by the wing incidence (continued from the planar trim at that depth).

    Newton–Raphson (:func:`helitow.numerics.newton`) continued in curvature 1/R from the
    planar trim (or from ``guess``, a turn trim of the same N, speed and direction).
    Raises :class:`TrimError` (residual table) when the continuation cannot reach the
    radius, :class:`ConfigError` on bad input."""
    speed = _check_number("speed", speed, positive=True)
    if isinstance(radius, bool) or not isinstance(radius, (int, float)) or math.isnan(radius):
        raise ConfigError(f"radius: must be a number of metres, got {radius!r}")
    if not radius > 0:
        raise ConfigError(f"radius: must be > 0 (the turn direction is given by direction), "
                          f"got {radius!r}")
    direction = _check_direction(direction)
    if depth is not None:
        depth = _check_number("depth", depth, positive=True)
    kappa_t = 0.0 if math.isinf(radius) else 1.0 / radius
    with_wing = depth is not None
    n = config.cable.n_elements
    if (guess is not None and guess.config.cable.n_elements == n and guess.speed == speed
            and guess.direction == direction and (guess.unknowns.size == 3 * n + 4) == with_wing):
        kappa = 0.0 if math.isinf(guess.radius) else 1.0 / guess.radius
        z = guess.unknowns.copy()
    else:
        planar = trim_tow(config, speed, depth=depth)
        kappa, z = 0.0, _unknowns_from_planar(planar, with_wing)
    prob = _TurnProblem(config, speed, kappa, direction, depth)
    z, r, hist = _solve(prob, z, max_iter)
    # continuation in curvature: steps in the lateral acceleration V^2 kappa of 0.05 m/s^2
    # to start, doubled on success and halved on failure
    step = 0.05 / speed ** 2
    while kappa != kappa_t:
        k_next = (kappa_t if abs(kappa_t - kappa) <= step
                  else kappa + math.copysign(step, kappa_t - kappa))
        trial = _TurnProblem(config, speed, k_next, direction, depth)
        try:
            z_next, r, hist = _solve(trial, z, max_iter)
        except TrimError as err:
            if step > 1e-3 * max(kappa_t, 1e-9):
                step /= 2
                continue
            reached = math.inf if kappa == 0 else 1.0 / kappa
            raise TrimError(f"radius: no steady turn of the sonar at R = {radius:g} m and "
                            f"{speed:g} m/s (the continuation in curvature stopped at "
                            f"R = {reached:.1f} m: {err.reason})", err.residuals,
                            err.iterations, err.history) from None
        if depth is not None and abs(z_next[-1]) > config.sonar.stall_angle:
            raise TrimError(f"radius: the depth {depth} m needs a wing incidence beyond the "
                            f"stall angle at R = {1 / k_next:.1f} m",
                            dict(zip(trial.names, map(float, r))), len(hist) - 1, hist)
        prob, z, kappa = trial, z_next, k_next
        step = min(2 * step, 4.0 / speed ** 2)
    return _make_turn_trim(prob, z, r, hist, radius)


def _make_turn_trim(prob: _TurnProblem, z, r, hist, radius: float) -> TurnTowTrim:
    x, u = prob.state(z)
    _, f_top, _ = prob.model.rhs(x, u)
    hook, nodes, cg, _, tw = prob.geometry(z)
    v_hook = u[3:6].copy()
    track = math.atan2(v_hook[1], v_hook[0])
    f_top = np.asarray(f_top, float)
    return TurnTowTrim(
        speed=prob.speed, radius=float(radius), direction=prob.direction,
        turn_rate=prob.omega, tension=f_top, tension_track=_rz(-track) @ f_top,
        hook_position=hook, hook_velocity=v_hook, sonar_position=cg,
        sonar_attitude=np.asarray(z[3 * prob.n:3 * prob.n + 3], float).copy(),
        wing_incidence=float(tw), nodes=np.vstack([hook, nodes]), state=x, inputs=u,
        residual_norm=float(np.linalg.norm(r)), iterations=len(hist) - 1,
        history=list(hist), residuals=dict(zip(prob.names, map(float, r))),
        unknowns=np.asarray(z, float).copy(), config=prob.cfg)


# --------------------------------------------------------------- the paper's order

@dataclass
class TurnTrim:
    """The steady turn of the towed system in the paper's order (seed §2.5): the SM2 turn
    trim ``tow`` first, then the SM1 turn trim ``heli`` at the same turn rate with that
    tension at the suspension point.

    ``heli`` is trimmed at heading 0 at t = 0 with zero mean sideslip (a coordinated turn),
    at the airspeed ``heli_speed`` of its own CG (the hook's speed scaled by the ratio of
    the CG's and the hook's radii: a rigid body turning about a vertical axis), with the
    tension turned so that its angle to the hook's velocity is the SM2 trim's
    (``track_offset`` [rad]: the hook's track at t = 0 less the heading). Both are fixed
    points of two SM1 trims; ``mismatch`` gives what is left of them after the second
    (airspeed [m/s], track offset [rad]).

    Properties: bank, pitch [rad] (period means), theta0_75, a1s, b1s, theta0_tr_75 [rad],
    power [W], tension [N] (magnitude), hook_radius, sonar_radius [m], sonar_depth [m],
    hook_speed [m/s]; :meth:`row` the ``turn_trim.csv`` row."""

    speed: float
    radius: float
    direction: int
    turn_rate: float
    tow: TurnTowTrim
    heli: HeliTrim
    heli_speed: float
    track_offset: float
    mismatch: dict[str, float]

    @property
    def bank(self) -> float:
        return self.heli.roll

    @property
    def pitch(self) -> float:
        return self.heli.pitch

    @property
    def theta0_75(self) -> float:
        return self.heli.theta0_75

    @property
    def a1s(self) -> float:
        return self.heli.a1s

    @property
    def b1s(self) -> float:
        return self.heli.b1s

    @property
    def theta0_tr_75(self) -> float:
        return self.heli.theta0_tr_75

    @property
    def power(self) -> float:
        return self.heli.power

    @property
    def tension(self) -> float:
        return self.tow.tension_magnitude

    @property
    def hook_radius(self) -> float:
        return self.tow.hook_radius

    @property
    def sonar_radius(self) -> float:
        return self.tow.sonar_radius

    @property
    def sonar_depth(self) -> float:
        return self.tow.sonar_depth

    @property
    def hook_speed(self) -> float:
        return self.tow.hook_speed

    def coupled_state(self, start=(0.0, 0.0), heading: float = 0.0) -> np.ndarray:
        """The fully coupled state (``helitow.coupled``) of this steady turn, with the sonar
        CG at horizontal ``start`` (x north, y east) [m] flying along ``heading`` [rad]: the
        SM2 turn trim turned and moved there, and the SM1 turn trim at the heading that
        gives its hook the SM2 hook's track (less ``track_offset``), moved so that its
        suspension point is the SM2 hook. The start of a maneuver that begins in this turn
        (its first segment a turn of ``radius`` in ``direction``)."""
        from .coupled import coupled_model
        from .states import heli_layout

        cfg = self.tow.config
        rot = _rz(heading)
        lay = sm2_layout(cfg.cable.n_elements)
        xs = self.tow.state.copy()
        shift = np.array([start[0], start[1], 0.0])
        xs[lay.node_position] = xs[lay.node_position] @ rot.T + shift
        xs[lay.node_velocity] = xs[lay.node_velocity] @ rot.T
        xs[lay.sonar_position] = rot @ xs[lay.sonar_position] + shift
        xs[lay.index("sonar.psi")] += heading
        hook = rot @ self.tow.hook_position + shift
        hl = heli_layout()
        xh = self.heli.state.copy()
        xh[hl.index("heli.psi")] = self.tow.hook_track - self.track_offset + heading
        rj, _ = coupled_model(cfg).suspension_point(np.ascontiguousarray(xh))
        xh = hl.translate(xh, hook - rj)
        return np.concatenate([xh, xs])

    def row(self) -> dict[str, float]:
        """The ``turn_trim.csv`` row (degrees, kW, N, m)."""
        deg = math.degrees
        return {"radius_m": self.radius, "bank_deg": deg(self.bank),
                "pitch_deg": deg(self.pitch), "theta0_75_deg": deg(self.theta0_75),
                "a1s_deg": deg(self.a1s), "b1s_deg": deg(self.b1s),
                "theta0_tr_75_deg": deg(self.theta0_tr_75), "power_kw": self.power / 1e3,
                "tension_n": self.tension, "hook_radius_m": self.hook_radius,
                "sonar_radius_m": self.sonar_radius, "sonar_depth_m": self.sonar_depth}


#: The largest bank [rad] of a steady turn trim_turn attempts (trim_helicopter's bound).
_BANK_REACH = math.radians(60.0)


def _coordinated_bank(config: Config, tow: TurnTowTrim) -> float:
    """The helicopter's bank change from straight flight in the turn, by the
    coordinated-turn relation corrected for the tow: tan φ = (m V_h Ω - T_y) / (m g + T_z)
    with T in the hook's track axes (a point mass, the hook's speed for the CG's)."""
    m, g = config.helicopter.mass, config.environment.gravity
    t = tow.tension_track
    return math.atan2(m * tow.hook_speed * tow.turn_rate - t[1], m * g + t[2])


def _hook_kinematics(config: Config, heli: HeliTrim) -> tuple[float, float]:
    """(|v_CG| / |v_hook|, track angle of the hook's velocity) of SM1's state at t = 0."""
    from .uh60 import heli_params

    x = heli.state
    rjb = heli_params(config).suspension_point
    t_ib = dcm_body_to_ned(*x[6:9])
    v_hook = t_ib @ (x[0:3] + cross3(x[3:6], rjb))
    return (float(np.linalg.norm(x[0:3]) / np.linalg.norm(v_hook)),
            float(math.atan2(v_hook[1], v_hook[0])))


def trim_turn(config: Config, speed: float, radius: float, *, direction: int = 1,
              depth: float | None = None, tow_guess: TurnTowTrim | None = None,
              heli_guess: HeliTrim | None = None) -> TurnTrim:
    """The steady turn of the towed system in the paper's order: SM2 first
    (:func:`trim_tow_turn`: the sonar CG on a circle of ``radius`` [m] at ``speed`` [m/s],
    ``direction`` +1 right, -1 left, as in a maneuver's turn), then SM1
    (:func:`helitow.trim_helicopter` with ``turn_rate`` = direction·speed/radius, zero mean
    sideslip) with the SM2 tension at the suspension point, constant in the helicopter's
    track axes. With ``depth`` [m] the sonar's depth is held by the wing incidence.
    ``tow_guess``/``heli_guess``: neighbouring trims to start from.

    Raises :class:`ConfigError` on bad input and :class:`TrimError` when either trim
    cannot be reached."""
    tow = trim_tow_turn(config, speed, radius, direction=direction, depth=depth,
                        guess=tow_guess)
    omega = tow.turn_rate
    bank = _coordinated_bank(config, tow)
    if abs(bank) >= _BANK_REACH:
        raise TrimError(f"radius: R = {radius:g} m is below the reach of the towed system at "
                        f"{speed:g} m/s: the hook would fly at {tow.hook_speed:.1f} m/s on a "
                        f"{tow.hook_radius:.1f} m circle, a coordinated turn banked about "
                        f"{math.degrees(bank):.0f} deg (the SM1 trim's bound is "
                        f"{math.degrees(_BANK_REACH):.0f} deg)")
    v_heli, offset = tow.hook_speed, 0.0
    heli = heli_guess
    mismatch: dict[str, float] = {}
    for _ in range(2):  # fixed point on the CG's airspeed and the hook's track offset
        try:
            heli = trim_helicopter(config, v_heli, tow_force=_rz(offset) @ tow.tension_track,
                                   turn_rate=omega, guess=heli)
        except TrimError as err:
            raise TrimError(f"radius: no helicopter trim in the steady turn at R = {radius:g} "
                            f"m (the hook at {tow.hook_speed:.1f} m/s on a "
                            f"{tow.hook_radius:.1f} m circle, bank about "
                            f"{math.degrees(bank):.0f} deg): {err.reason}", err.residuals,
                            err.iterations, err.history) from None
        ratio, track = _hook_kinematics(config, heli)
        mismatch = {"airspeed_mps": tow.hook_speed * ratio - v_heli,
                    "track_offset_rad": track - offset}
        if _ == 0:
            v_heli, offset = tow.hook_speed * ratio, track
    assert heli is not None
    return TurnTrim(speed=float(speed), radius=float(radius), direction=tow.direction,
                    turn_rate=omega, tow=tow, heli=heli, heli_speed=heli.speed,
                    track_offset=offset, mismatch=mismatch)


# ---------------------------------------------------------------------- the command

#: Columns of ``turn_trim.csv``: the sonar path's radius; the helicopter's period-mean bank
#: (positive right wing down) and pitch, its controls (collectives at 0.75 R; A1s positive
#: right, B1s positive disc forward) and shaft power (main + tail rotor); the cable tension
#: at the suspension point; the radii of the suspension point's and the sonar CG's circles;
#: the sonar CG's depth.
TURN_TRIM_COLUMNS = ("radius_m", "bank_deg", "pitch_deg", "theta0_75_deg", "a1s_deg",
                     "b1s_deg", "theta0_tr_75_deg", "power_kw", "tension_n", "hook_radius_m",
                     "sonar_radius_m", "sonar_depth_m")


def run_turn_sweep(config: Config, speed: float, radii: list[float], *, direction: int = 1,
                   depth: float | None = None, progress=None) -> list[TurnTrim]:
    """Turn trims at ``speed`` on each radius, from the widest (each continued from the
    one before); returned in the order of ``radii``."""
    out: dict[float, TurnTrim] = {}
    tg: TurnTowTrim | None = None
    hg: HeliTrim | None = None
    order = sorted(set(radii), reverse=True)
    for k, r in enumerate(order):
        try:
            t = trim_turn(config, speed, r, direction=direction, depth=depth, tow_guess=tg,
                          heli_guess=hg)
        except TrimError as err:
            if tg is None or "below the reach" in err.reason:
                raise
            t = trim_turn(config, speed, r, direction=direction, depth=depth)
        out[r] = t
        tg, hg = t.tow, t.heli
        if progress is not None:
            progress(k + 1, len(order))
    return [out[r] for r in radii]


def turn_trim_csv(trims: list[TurnTrim]) -> str:
    rows = (t.row() for t in trims)
    return csv_text(TURN_TRIM_COLUMNS, ([f"{r[c]:.6f}" for c in TURN_TRIM_COLUMNS] for r in rows))


def plot_turn_trims(trims: list[TurnTrim], fig=None):
    """``turn_trim.png``: plan view of the cable and the two circles at each radius (the
    turning frame, the sonar at the origin flying up the page), and against the radius the
    helicopter's attitude, its controls, the power and tension, and the radii and depth."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    trims = sorted(trims, key=lambda t: t.radius)
    if fig is None:
        fig = plt.figure(figsize=(14, 8.5))
    axs = fig.subplots(2, 3)
    r = np.array([t.radius for t in trims])
    deg = np.degrees
    ax = axs[0, 0]
    th = np.linspace(0, 2 * np.pi, 361)
    for t in trims:
        c = t.tow.center
        east, north = t.tow.nodes[:, 1] - c[1], t.tow.nodes[:, 0] - c[0]
        line, = ax.plot(east, north, ".-", ms=4, label=f"R = {t.radius:g} m")
        col = line.get_color()
        for rr, ls in ((t.hook_radius, ":"), (t.radius, "--")):
            ax.plot(rr * np.cos(th), rr * np.sin(th), ls, color=col, lw=0.8)
        ax.plot(east[0], north[0], "^", color=col, ms=8)
        sp = t.tow.sonar_position - c
        ax.plot(sp[1], sp[0], "s", color=col, ms=6)
    span = 1.08 * max(t.hook_radius for t in trims)
    ax.plot(0, 0, "k+", ms=8)
    ax.set_xlim(-span, span)
    ax.set_ylim(-span, span)
    ax.set_aspect("equal")
    ax.set_xlabel("east of the turn centre [m]")
    ax.set_ylabel("north of the turn centre [m]")
    turn = "right" if trims[0].direction > 0 else "left"
    ax.set_title(f"plan view, {turn} turn: cable, hook ▲ on its circle (···),\n"
                 "sonar ■ on its circle (- -), flying north", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)

    ax = axs[0, 1]
    ax.plot(r, deg([t.bank for t in trims]), "o-", label="bank φ")
    ax.plot(r, deg([t.pitch for t in trims]), "s-", label="pitch θ")
    ax.set_ylabel("helicopter attitude [deg]")
    ax.set_title(f"helicopter (coordinated turn), sonar at {trims[0].speed:g} m/s")
    ax.legend()
    ax = axs[0, 2]
    for name, key in (("θ0 at 0.75R", "theta0_75"), ("A1s", "a1s"), ("B1s", "b1s"),
                      ("θTR at 0.75R", "theta0_tr_75")):
        ax.plot(r, deg([getattr(t, key) for t in trims]), "o-", label=name)
    ax.set_ylabel("controls [deg]")
    ax.set_title("controls")
    ax.legend(fontsize=8)
    ax = axs[1, 0]
    ax.plot(r, [t.power / 1e3 for t in trims], "o-", color="tab:red")
    ax.set_ylabel("shaft power [kW]", color="tab:red")
    ax2 = ax.twinx()
    ax2.plot(r, [t.tension / 1e3 for t in trims], "s-", color="tab:blue")
    ax2.set_ylabel("cable tension at the hook [kN]", color="tab:blue")
    ax.set_title("power and tension")
    ax = axs[1, 1]
    ax.plot(r, [t.hook_radius for t in trims], "^-", label="hook")
    ax.plot(r, [t.sonar_radius for t in trims], "o-", label="sonar CG")
    ax.set_ylabel("radius of the circle [m]")
    ax2 = ax.twinx()
    ax2.plot(r, [t.hook_speed for t in trims], "--", color="tab:gray", label="hook speed")
    ax2.set_ylabel("hook speed [m/s]", color="tab:gray")
    ax.set_title("radii of the hook and sonar circles")
    ax.legend(loc="upper left")
    ax = axs[1, 2]
    ax.plot(r, [t.sonar_depth for t in trims], "o-", color="tab:green")
    ax.invert_yaxis()
    ax.set_ylabel("sonar depth [m]")
    ax.set_title("sonar depth")
    for ax in axs.ravel()[1:]:
        ax.set_xlabel("sonar path radius [m]")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _cli_number(text: str, what: str, *, positive: bool = True) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ConfigError(f"{what}: expected a number, got {text!r}") from None
    if not math.isfinite(v) or (positive and not v > 0):
        raise ConfigError(f"{what}: must be a finite number > 0, got {text!r}")
    return v


def add_trim_turn_parser(subparsers, parents=()) -> argparse.ArgumentParser:
    """The ``trim-turn`` subcommand (``parents``: the common options)."""
    p = subparsers.add_parser("trim-turn", parents=list(parents), help="steady-turn trims of "
                              "the towed system (SM2 then SM1) on a sweep of radii")
    p.add_argument("--speed", required=True, metavar="V", help="sonar speed [m/s]")
    p.add_argument("--radii", required=True, metavar="R1,R2,...",
                   help="comma-separated radii of the sonar's path [m], e.g. 150,200,300,400")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--direction", choices=("right", "left"), default="right",
                   help="turn direction (default right)")
    p.add_argument("--depth", default=None, metavar="M",
                   help="hold this sonar depth [m] with the wing incidence")
    p.add_argument("--n-elements", type=int, default=None, metavar="N",
                   help="number of cable elements (overrides cable.n_elements)")
    p.set_defaults(func=cmd_trim_turn)
    return p


def cmd_trim_turn(args) -> int:
    """``helitow trim-turn``: every input checked before any trim, every output written
    atomically after all of them."""
    from .config import load_config
    from .results import atomic_write

    cfg = load_config(args.config)
    if args.n_elements is not None:
        cfg = cfg.replace(cable={"n_elements": args.n_elements})
    speed = _cli_number(args.speed, "--speed")
    radii = [_cli_number(s, "--radii") for s in args.radii.split(",") if s.strip()]
    if not radii:
        raise ConfigError("--radii: no values given")
    depth = None if args.depth is None else _cli_number(args.depth, "--depth")
    direction = 1 if args.direction == "right" else -1
    try:
        trims = run_turn_sweep(cfg, speed, radii, direction=direction, depth=depth)
    except TrimError as e:
        msg = e.reason
        if not msg.startswith("radius"):
            msg = "--radii: " + msg
        raise TrimError(msg.replace("radius:", "--radii:", 1), e.residuals, e.iterations,
                        e.history) from None
    fig = plot_turn_trims(trims)
    os.makedirs(args.out, exist_ok=True)
    text = turn_trim_csv(trims)

    def write(tmp):
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)

    atomic_write(os.path.join(args.out, "turn_trim.csv"), write)
    atomic_write(os.path.join(args.out, "turn_trim.png"),
                 lambda tmp: fig.savefig(tmp, dpi=130, format="png"))
    print(f"wrote {os.path.join(args.out, 'turn_trim.csv')} and turn_trim.png "
          f"({len(trims)} turns at {speed:g} m/s, N = {cfg.cable.n_elements})")
    return 0
