"""IS1 with depth control (``[inverse] depth_control`` = "wing", "winch" or "altitude";
docs/depth-control.md): the receding-horizon Gauss–Newton IS1 of :mod:`helitow.is1` with a
third knot channel, the depth actuator, and depth rows in its cost.

* **pseudo-controls**: J's horizontal velocity (along, across the desired heading) at the
  K + 1 knots, as in :func:`helitow.is1.rhgn_step`, and a third value per knot:
  the wing incidence θ_w / ``WING_SCALE`` ("wing"), the winch's pay-out rate [m/s]
  ("winch"), or J's vertical velocity (NED, down positive) [m/s] ("altitude");
* **realised actuator**: the knot command, piecewise linear in τ, is passed through the
  actuator's limits step by step over the horizon (:meth:`DepthActuator.realise`): the
  range (clipped), the rate (the wing's change per δt at most wing_rate_max δt; the
  winch's pay-out rate at most max_rate, its change per δt at most max_acceleration δt;
  the climb rate at most climb_rate_max) and the travel (the cable length in
  [min_length, max_length], the hook height in [hook_height_min, hook_height_max]). The
  prediction flies what the actuator can do, so a depth beyond it shows as a residual,
  not as a command the coupled model could not follow;
* **cost**: the mean square of the sonar's horizontal error and of is1_depth_weight times
  its depth error against the maneuver's depth profile, plus the regularisation of
  :mod:`helitow.is1` on all three channels, plus a unit penalty on knot commands beyond
  the actuator's range (the knots stay at the stop instead of drifting where the cost is
  flat);
* **the wing in SM2**: θ_w is an input held over each δt (the coupled model applies the
  same value over the same step), so the prediction is flown δt by δt;
* **solver**: Levenberg–Marquardt as in :func:`helitow.is1.rhgn_step`; where no step
  decreases the cost even with a fresh sensitivity and the largest damping, the plan is a
  minimum within the actuator's limits (the clipped range and rate give the cost kinks,
  where the Gauss–Newton test of convergence never passes) and is flown: the depth error
  left is what the means can do, for the verdict to judge (``RhgnMemo.history`` records
  each such step); so is a plan still iterating after max_iter_is1 whose actuator reaches
  a stop or its rate limit over the horizon.

``depth_control = "none"`` never comes here: the two-channel :class:`~helitow.is1.Is1Rhgn`
is unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import helitow._core as _core

from .config import Config
from .errors import ConfigError, InverseError
from .is1 import Is1State, Is1Step, RhgnMemo, _basis, is1_step_size, regularisation, rhgn_horizon
from .maneuvers import Maneuver
from .states import sm2_layout
from .tow import sm2_model

__all__ = ["DEPTH_CONTROLS", "WING_SCALE", "DepthActuator", "Is1Depth", "embed_winch",
           "winch_elements"]

#: values of ``[inverse] depth_control``
DEPTH_CONTROLS = ("none", "wing", "winch", "altitude")

#: rad of wing incidence per unit of its knot value (E: so that the finite-difference step
#: is1_fd_step = 0.05 is 0.29 deg, and the regularisation weighs 1 deg of incidence about
#: as 0.17 m/s of velocity)
WING_SCALE = 0.1

_DIVERGED = "the SM2 step may be too large for this cable: lower simulation.dt"


@dataclass(frozen=True)
class DepthActuator:
    """The depth actuator's limits: ``lo``/``hi`` its range (wing: incidence [rad]; winch:
    unstretched cable length [m]; altitude: J's NED z [m], i.e. minus the heights),
    ``rate`` (wing [rad/s]; winch: pay-out rate [m/s]; altitude: climb rate [m/s]) and
    ``acc`` (winch: line acceleration [m/s²]; inf otherwise)."""

    mode: str
    lo: float
    hi: float
    rate: float
    acc: float = math.inf

    @classmethod
    def of(cls, config: Config) -> DepthActuator:
        """The actuator of ``[inverse] depth_control`` (ConfigError for "none")."""
        mode, lim = config.inverse.depth_control, config.limits
        if mode == "wing":
            return cls(mode, lim.wing_incidence[0], lim.wing_incidence[1], lim.wing_rate_max)
        if mode == "altitude":
            return cls(mode, -lim.hook_height_max, -lim.hook_height_min, lim.climb_rate_max)
        if mode == "winch":
            w = config.winch
            # a hair inside the core's own checks of the schedule (rounding of the knots)
            return cls(mode, w.min_length + 0.01, w.max_length - 0.01, w.max_rate * (1 - 1e-6),
                       w.max_acceleration * (1 - 1e-6))
        raise ConfigError(f"inverse.depth_control = {mode!r}: no depth actuator")

    @property
    def scale(self) -> float:
        """Physical units per unit of the knot value."""
        return WING_SCALE if self.mode == "wing" else 1.0

    def initial(self, config: Config, rj: np.ndarray) -> np.ndarray:
        """The actuator state at the trim: wing [θ_w]; winch [L, pay-out rate 0]; altitude
        [J's vertical velocity 0]."""
        if self.mode == "wing":
            th = config.sonar.wing_incidence
            if not self.lo <= th <= self.hi:
                raise ConfigError(f"limits.wing_incidence = [{self.lo:.4g}, {self.hi:.4g}] rad: "
                                  f"the trim incidence {th:.4g} rad at the start depth is outside")
            return np.array([th])
        if self.mode == "winch":
            length = config.cable.length
            if not self.lo <= length <= self.hi:
                raise ConfigError(f"winch.min_length/max_length = [{self.lo:g}, {self.hi:g}] m: "
                                  f"the cable length {length:g} m is outside")
            return np.array([length, 0.0, float(config.cable.n_elements)])
        if not self.lo <= rj[2] <= self.hi:
            raise ConfigError(f"limits.hook_height_min/max = [{-self.hi:g}, {-self.lo:g}] m: "
                              f"the start height {-rj[2]:g} m is outside")
        return np.array([0.0])

    def command_bounds(self) -> tuple[float, float]:
        """The range of the knot command in knot units (rates for winch and altitude)."""
        if self.mode == "wing":
            return self.lo / self.scale, self.hi / self.scale
        return -self.rate, self.rate

    def realise(self, cmd: np.ndarray, act: np.ndarray, z0: float, dt: float):
        """The actuator's values over the horizon from the command ``cmd`` (knot units):
        wing: the incidence held over each δt, cmd at the steps' middles (m,); winch and
        altitude: the rate at the m + 1 nodes τ_j, with the travel (the cable length, J's
        z from ``z0``) at the nodes. Returns (values, travel) (travel None for the wing)."""
        if self.mode == "wing":
            th = np.clip(cmd * self.scale, self.lo, self.hi)
            out, prev, d = np.empty_like(th), float(act[0]), self.rate * dt
            for i, v in enumerate(th):
                prev = min(max(v, prev - d), prev + d)
                out[i] = prev
            return out, None
        r = np.clip(cmd, -self.rate, self.rate)
        pos = np.empty_like(r)
        if self.mode == "winch":
            r[0], pos[0] = act[1], act[0]
        else:
            pos[0] = z0
        d = self.acc * dt
        for j in range(1, len(r)):
            if math.isfinite(d):
                up, down = self._braking(pos[j - 1], r[j - 1], dt)
                r[j] = min(max(r[j], r[j - 1] - d, down), r[j - 1] + d, up)
            p = pos[j - 1] + 0.5 * (r[j] + r[j - 1]) * dt
            if p > self.hi or p < self.lo:  # at the stop: no further travel
                p, r[j] = min(max(p, self.lo), self.hi), 0.0
            pos[j] = p
        return r, pos

    def at_limit(self, vals: np.ndarray, travel: np.ndarray | None) -> bool:
        """Whether the realised actuator reaches a stop (or, for winch and altitude, its
        rate limit) somewhere over the horizon."""
        tol = 1e-6 * max(abs(self.hi - self.lo), 1.0)
        pos = vals if travel is None else travel
        at = bool(np.any(pos <= self.lo + tol) or np.any(pos >= self.hi - tol))
        if travel is not None:
            at = at or bool(np.any(np.abs(vals) >= self.rate * (1 - 1e-6)))
        return at

    def _braking(self, pos: float, r_prev: float, dt: float) -> tuple[float, float]:
        """The largest rates towards the stops from which the actuator still stops before
        them at its acceleration: the step at r travels (r_prev + r) δt / 2, the stop from
        r then takes r² / (2a) + r δt / 2 (δt-steps of a δt each)."""
        a = self.acc
        out = []
        for dist, v in ((self.hi - pos, r_prev), (pos - self.lo, -r_prev)):
            disc = (a * dt) ** 2 + 2.0 * a * (max(dist, 0.0) - 0.5 * v * dt)
            out.append(-a * dt + math.sqrt(disc) if disc > 0 else v - a * dt)
        return out[0], -out[1]


def winch_elements(config: Config) -> int:
    """Elements allocated with the winch, N_max (the state's size; the core's
    ``winch_elements``)."""
    return int(sm2_model(config).winch_elements)


def embed_winch(x: np.ndarray, n_from: int, n_to: int, r0, v0, front: int = 0) -> np.ndarray:
    """A state of ``n_from`` elements (``front`` states before the cable: 25 for the coupled
    model) in the winch's layout of ``n_to``: the active nodes last, next to the sonar, the
    others parked at the suspension point r0 moving with v0 (6 per node: velocity then
    position)."""
    k = 6 * (n_to - n_from)
    parked = np.tile(np.concatenate([np.asarray(v0, float), np.asarray(r0, float)]),
                     n_to - n_from)
    return np.concatenate([x[:front], parked, x[front:]]) if k else np.array(x, copy=True)


class _Problem:
    """The least-squares problem of one depth-controlled rhgn step from t."""

    def __init__(self, s: Is1Depth, st: Is1State, act: np.ndarray, sonar_error):
        opt, cfg, man = s.opt, s.config, s.maneuver
        self.s, self.st, self.opt, self.act0 = s, st, opt, act
        self.t = t = st.t
        self.hor, self.k, h = rhgn_horizon(opt, cfg.cable.length, man.speed)
        self.m = m = int(round(self.hor / opt.dt))
        self.ns = int(round(opt.dt / s.dt_sm2))
        self.tau = np.linspace(0.0, self.hor, m + 1)
        self.knots = h * np.arange(self.k + 1)
        self.npar = 3 * (self.k + 1)
        tgt, _, psi_d = man.sample(t + self.tau)
        self.tgt = tgt[:, 1:].T.copy()  # (m, 3)
        if sonar_error is not None and opt.sonar_guidance_on:
            self.tgt[:, :2] += (opt.sonar_guidance_gain * self.tau[1:, None]
                                * np.asarray(sonar_error)[None, :2])
        self.w = np.array([1.0, 1.0, opt.is1_depth_weight])
        self.c, self.s_ = np.cos(psi_d), np.sin(psi_d)
        self.basis = _basis(self.tau, self.knots)
        self.basis_mid = _basis(self.tau[:-1] + 0.5 * opt.dt, self.knots)
        self.sq = 1.0 / math.sqrt(m)

    def plan(self, p):
        """(J's positions (m+1, 3), velocities (m+1, 3), actuator values, travel) of the
        knot values p (K+1, 3)."""
        act, m = self.s.act, self.m
        a = self.basis @ p
        c, s = self.c, self.s_
        vz = np.zeros(m + 1)
        dep = self.basis_mid @ p[:, 2] if act.mode == "wing" else a[:, 2]
        vals, travel = act.realise(dep, self.act0, float(self.st.rj[2]), self.opt.dt)
        if act.mode == "altitude":
            vz = vals
        vel = np.column_stack([c * a[:, 0] - s * a[:, 1], s * a[:, 0] + c * a[:, 1], vz])
        seg = 0.5 * (vel[1:] + vel[:-1]) * np.diff(self.tau)[:, None]
        pos = self.st.rj + np.vstack([np.zeros(3), np.cumsum(seg, axis=0)])
        if act.mode == "altitude":
            pos[:, 2] = travel
        return pos, vel, vals, travel

    def predict(self, pf):
        """(weighted sonar xyz (m, 3), samples, outputs, plan) along the flat knot values,
        or Nones if SM2 diverged."""
        s = self.s
        pl = self.plan(pf.reshape(self.k + 1, 3))
        pos, vel, vals, _ = pl
        path = _core.Path.hermite(self.t + self.tau, pos, vel)
        s.memo.n_pred += 1
        if s.act.mode == "wing":
            smp, aux = s.fly_wing(self.st.xs, self.t, path, vals, self.m, self.ns)
        elif s.act.mode == "winch":
            smp, aux = s.fly_winch(self.st.xs, self.t, self.tau, path, vals, self.act0,
                                   self.m * self.ns, self.ns)
        else:
            run = s.model.simulate(self.st.xs, _core.Steps(s.dt_sm2, self.m * self.ns, self.ns,
                                                           self.t),
                                   path, s.inputs(s.config.sonar.wing_incidence))
            smp, aux = (None, None) if run.failure is not None else (run.samples, run.outputs)
        if smp is None:
            return None, None, None, None
        return smp[:, s.sonar_xyz] * self.w, smp, aux, pl

    def extra(self, pf):
        """The penalty rows on knot commands beyond the actuator's range and their
        Jacobian."""
        lo, hi = self.s.act.command_bounds()
        q = pf[2::3]
        r = np.maximum(q - hi, 0.0) - np.maximum(lo - q, 0.0)
        jac = np.zeros((len(q), len(pf)))
        idx = np.nonzero(r)[0]
        jac[idx, 3 * idx + 2] = 1.0
        return r, jac


class Is1Depth:
    """IS1 (rhgn) with the depth actuator of ``[inverse] depth_control`` as a third knot
    channel: ``step(Is1State, sonar_error) -> Is1Step`` with the actuator state in
    ``Is1State.act`` / ``Is1Step.act`` and the command over the step in
    ``Is1Step.depth_command``."""

    def __init__(self, config: Config, maneuver: Maneuver, dt_sm2: float | None = None):
        opt = config.inverse
        if opt.is1_method != "rhgn":
            raise ConfigError(f"inverse.depth_control = {opt.depth_control!r} needs "
                              f"is1_method = 'rhgn', got {opt.is1_method!r}")
        self.config, self.maneuver, self.opt = config, maneuver, opt
        self.act = DepthActuator.of(config)
        self.model = sm2_model(config)
        self.dt_sm2 = is1_step_size(config, maneuver.speed) if dt_sm2 is None else dt_sm2
        n = config.cable.n_elements
        if self.act.mode == "winch":
            n = winch_elements(config)
            if dt_sm2 is None:
                dt, stable = opt.dt, self.model.winch_stable_step(maneuver.speed)
                self.dt_sm2 = dt / math.ceil(dt / min(config.simulation.dt, stable * 0.999))
        self.sonar_xyz = sm2_layout(n).sonar_position
        env = config.environment
        self._env = (np.asarray(env.current, float), np.asarray(env.wind, float))
        self.memo = RhgnMemo()

    def inputs(self, wing: float) -> _core.Sm2Inputs:
        return _core.Sm2Inputs(self._env[0], self._env[1], float(wing))

    def fly_wing(self, xs, t, path, theta, m: int, ns: int):
        """SM2 along ``path`` with the wing incidence theta[i] over step i: (samples (m, n),
        outputs (m, k)) at the steps' ends, or (None, None)."""
        smp, aux, x = [], [], xs
        for i in range(m):
            run = self.model.simulate(x, _core.Steps(self.dt_sm2, ns, ns, t + i * self.opt.dt),
                                      path, self.inputs(theta[i]))
            if run.failure is not None:
                return None, None
            x = run.x_final
            smp.append(run.samples[-1])
            aux.append(run.outputs[-1])
        return np.asarray(smp), np.asarray(aux)

    def fly_winch(self, xs, t, tau, path, rate, act, n: int, ns: int):
        """SM2 along ``path`` with the winch paying out at ``rate`` (at t + tau, linear in
        between) from the length act[0] with act[2] active elements: (samples, outputs
        (with the winch's length, active elements, θ_w, rate from column 6)) every ``ns``
        steps, or (None, None)."""
        run = self.model.simulate(
            xs, _core.Steps(self.dt_sm2, n, ns, t), path,
            self.inputs(self.config.sonar.wing_incidence),
            length_rate=_core.Schedule(t + tau, np.asarray(rate, float), "winch pay-out rate"),
            length_start=float(act[0]), n_active=int(round(act[2])))
        if run.failure is not None:
            return None, None
        return run.samples, run.outputs

    def initial_act(self, rj: np.ndarray) -> np.ndarray:
        return self.act.initial(self.config, rj)

    def step(self, st: Is1State, sonar_error: np.ndarray | None = None) -> Is1Step:
        act = self.initial_act(st.rj) if st.act is None else st.act
        pb = _Problem(self, st, act, sonar_error)
        p0 = self._warm_start(pb, st.u, act)
        pf, pred, it, cost = _solve(pb, p0)
        y, smp, aux, (pos, vel, vals, travel) = pred
        memo = self.memo
        memo.p = pf.reshape(pb.k + 1, 3).copy()
        memo.jac_age += 1
        memo.steps += 1
        act, cmd = self._advance_act(vals, travel, aux)
        return Is1Step(t=st.t, u=vel[0, :2].copy(), xs=smp[0].copy(), rj=pos[1].copy(),
                       tension=aux[0, :3].copy(), iterations=it, plan=(pb.tau, pos, vel),
                       act=act, depth_command=cmd)

    def _warm_start(self, pb: _Problem, u: np.ndarray, act: np.ndarray) -> np.ndarray:
        k, knots, dt = pb.k, pb.knots, self.opt.dt
        if self.memo.p is None:
            c, s = pb.c[0], pb.s_[0]
            third = {"wing": act[0] / WING_SCALE, "winch": 0.0, "altitude": 0.0}
            return np.tile([c * u[0] + s * u[1], -s * u[0] + c * u[1], third[self.act.mode]],
                           (k + 1, 1))
        old = self.memo.p
        return np.column_stack([np.interp(knots + dt, knots, old[:, j]) for j in range(3)])

    def _advance_act(self, vals, travel, aux):
        """(actuator state at t + δt, the command over [t, t + δt])."""
        mode = self.act.mode
        if mode == "wing":
            return np.array([vals[0]]), np.array([vals[0]])
        if mode == "winch":  # the core's length and active elements at t + δt
            return (np.array([aux[0, 6], vals[1], aux[0, 7]]),
                    np.array([vals[0], vals[1], travel[0], travel[1]]))
        return np.array([vals[1]]), np.array([vals[0], vals[1]])


def _solve(pb: _Problem, p0: np.ndarray):
    """Levenberg–Marquardt on the knot values from p0 (as in :func:`helitow.is1.rhgn_step`,
    with the penalty rows). Returns (pf, prediction, iterations, cost)."""
    opt, memo, sq, npar, tgt = pb.opt, pb.s.memo, pb.sq, pb.npar, pb.tgt * pb.w
    reg, reg_res = regularisation(opt, pb.k, p0[0].copy(), channels=3)

    def cost_of(e, pf):
        rr, rx = reg_res(pf), pb.extra(pf)[0]
        return float(sq * sq * np.sum(e * e) + rr @ rr + rx @ rx)

    pf = p0.reshape(-1).copy()
    pred = pb.predict(pf)
    if pred[0] is None:
        raise InverseError(f"IS1 (rhgn, depth) at t = {pb.t:.1f} s: the SM2 prediction of the "
                           "warm start diverged", step="IS1", hint=_DIVERGED)
    e = (pred[0] - tgt).reshape(-1)
    cost = cost_of(e, pf)
    jac = memo.jac
    fresh = False
    if jac is None or jac.shape != (3 * pb.m, npar) or memo.jac_age >= opt.is1_jac_every:
        jac, fresh, memo.jac_age = _jacobian(pb, pf, pred[0]), True, 0
    mu, it, step_change = opt.is1_lm_damping, 0, math.inf
    for it in range(1, opt.max_iter_is1 + 1):  # noqa: B007
        rx, jx = pb.extra(pf)
        a_mat = sq * sq * (jac.T @ jac) + reg.T @ reg + jx.T @ jx
        g = sq * sq * (jac.T @ e) + reg.T @ reg_res(pf) + jx.T @ rx
        try:
            dp_gn = np.linalg.solve(a_mat + 1e-12 * np.eye(npar), -g)
        except np.linalg.LinAlgError:
            dp_gn = np.linalg.lstsq(a_mat, -g, rcond=None)[0]
        step_change = max(float(np.max(np.abs(jac @ dp_gn))),
                          float(np.hypot(dp_gn[0], dp_gn[1])) * opt.settle_is1)
        if step_change < opt.tol_is1:
            memo.jac = jac
            return pf, pred, it, cost
        accepted = False
        while True:
            dp = np.linalg.solve(a_mat + mu * np.diag(np.diag(a_mat) + 1e-9), -g)
            pred_dec = -(g @ dp) - 0.5 * dp @ a_mat @ dp
            q = pf + dp
            pred2 = pb.predict(q)
            if pred2[0] is not None:
                e2 = (pred2[0] - tgt).reshape(-1)
                c2 = cost_of(e2, q)
                if c2 < cost and (cost - c2) >= 1e-4 * max(pred_dec, 0.0):
                    dy = (pred2[0] - pred[0]).reshape(-1)
                    jac = jac + np.outer(dy - jac @ dp, dp) / (dp @ dp)
                    pf, pred, e, cost = q, pred2, e2, c2
                    mu, accepted = max(mu / 3.0, 1e-6), True
                    if (float(np.max(np.abs(dy))) < 0.5 * opt.tol_is1
                            and float(np.hypot(dp[0], dp[1])) * opt.settle_is1 < opt.tol_is1):
                        # the step taken moved no predicted sonar position by half the
                        # tolerance: stagnation at the actuator's stop, where the
                        # Broyden sensitivity still credits the clipped knots
                        memo.jac = jac
                        return pf, pred, it, cost
                    break
            if not fresh:
                jac, fresh, memo.jac_age = _jacobian(pb, pf, pred[0]), True, 0
                break
            mu *= 4.0
            if mu > 1e6:
                break
        if accepted:
            fresh = False
        elif fresh and mu > 1e6:
            # no decreasing step even along the gradient with a fresh sensitivity: a
            # minimum of the cost within the actuator's limits (the clipped range and rate
            # make it a kinked one; the residual depth error is then what the means can do,
            # judged by the verdict, not a numerical failure)
            memo.history.append((pb.t, "stalled", step_change))
            memo.jac = jac
            return pf, pred, it, cost
    if pb.s.act.at_limit(*pred[3][2:]):
        # out of iterations with the actuator at a stop or its rate over the horizon: the
        # plan is flown (what the means can do; the verdict judges the depth error left)
        memo.history.append((pb.t, "at its limit", step_change))
        memo.jac = jac
        return pf, pred, it, cost
    worst = float(np.max(np.linalg.norm((pred[0] - tgt) / pb.w, axis=1)))
    raise InverseError(
        f"IS1 (rhgn, depth) did not converge at t = {pb.t:.1f} s: after {it} iterations the "
        f"Gauss-Newton step still changes the predicted sonar by {step_change:.2f} m "
        f"(tolerance {opt.tol_is1} m), cost {cost:.3g} m², worst predicted sonar error "
        f"{worst:.2f} m over the {pb.hor:.1f} s horizon", step="IS1", residual=step_change,
        hint="a longer horizon ([inverse] is1_horizon_factor), more regularisation "
        "(is1_smooth, is1_rate) or more iterations (max_iter_is1)")


def _jacobian(pb: _Problem, pf, y) -> np.ndarray:
    """Forward differences of the weighted predicted sonar xyz in each knot value (backward
    where the forward prediction diverged)."""
    fd = pb.opt.is1_fd_step
    jac = np.empty((3 * pb.m, pb.npar))
    for j in range(pb.npar):
        for h in (fd, -fd):
            q = pf.copy()
            q[j] += h
            yj = pb.predict(q)[0]
            if yj is not None:
                jac[:, j] = (yj - y).reshape(-1) / h
                break
        else:
            raise InverseError(f"IS1 (rhgn, depth) at t = {pb.t:.1f} s: the SM2 prediction "
                               "diverged in the sensitivity", step="IS1", hint=_DIVERGED)
    pb.s.memo.n_jac += 1
    return jac
