"""IS1 by receding-horizon Gauss–Newton ("rhgn"): the suspension point's horizontal
velocity over a horizon scaled with the tow's time constant, found by damped least squares
with the sensitivity of SM2's predicted sonar positions.

Why. The seed's update u ← u + Δy/ΔT1 (seed §3.2) takes the sonar to move one for one with
the suspension point J within ΔT1 = 7 s. At low speed the tow answers more slowly (lateral
disturbances travel down a 240 m cable in about L/V, 48 s at 5 m/s; the sonar swings as a
pendulum with a period near 30 s), the true gain of Δy on u differs from ΔT1 by more than a
factor two in the turn and the fixed-point iteration diverges. Here:

* **pseudo-controls** p: J's horizontal velocity at K + 1 knots τ_k = k h over the horizon,
  piecewise linear between them and constant after the last, expressed in the frame of the
  desired sonar heading ψ_d(t + τ) (along, across): a constant p is the seed's turning
  plan, and shifting p by δt from one step to the next is exact;
* **horizon** H = max(settle_is1, is1_horizon_factor · L / V) (L cable length, V speed):
  the sonar must be able to answer J within it;
* **cost** the mean square of the sonar's horizontal error against its desired path at every
  δt over (0, H], plus regularisation: is1_smooth · Σ|p_{k+1} − p_k|² (velocity change
  along the plan) and is1_rate · |p_0 − p_0,prev|² (change of the applied velocity from the
  previous step's plan), both [s²] so that the cost is in m²;
* **solver** Levenberg–Marquardt: a step is accepted only if the cost decreases; the
  Jacobian (one SM2 prediction per column, forward differences) is kept across steps and
  Broyden-updated after each accepted step, recomputed when a step fails or every
  is1_jac_every steps. Converged when the Gauss–Newton step changes no predicted sonar
  position by more than tol_is1 (the seed's meaning of ε_r) and changes the applied
  velocity by less than tol_is1 / settle_is1 (the seed's criterion). A failure raises
  :class:`~helitow.inverse.InverseError` with the time, the cost, the worst predicted
  error and a hint;
* only the first δt of the plan is flown (SM2's state at δt is the first sample of the
  accepted prediction, so no extra integration).

The interface is functional: :func:`rhgn_step` takes the SM2 state, the point, the
maneuver and a :class:`RhgnMemo` (warm start and Jacobian, updated in place) and returns
an :class:`Is1Step`.
"""

from __future__ import annotations

import functools
import math
from concurrent.futures import Future
from dataclasses import dataclass, field

import numpy as np

import helitow._core as _core

from .config import Config
from .errors import ConfigError, HelitowError, InverseError
from .maneuvers import Maneuver
from .numerics import submit, wait
from .states import sm2_layout
from .tow import sm2_model

__all__ = ["METHODS", "Is1", "Is1Models", "Is1Rhgn", "Is1State", "Is1Step", "is1_models",
           "is1_solver", "is1_step_size", "imex_step", "RhgnMemo", "RhgnStep", "rhgn_step",
           "rhgn_horizon"]

_DIVERGED = "the SM2 step may be too large for this cable: lower simulation.dt"

#: values of ``[inverse] is1_method``
METHODS = ("seed", "rhgn")


class Is1Failure(HelitowError):
    """IS1 (rhgn) found no decreasing step or did not converge (a numerical failure, not a
    physical limit)."""


@dataclass
class RhgnStep:
    """One rhgn IS1 step from t: the applied velocity u (2,) of J at t, SM2's state at t + δt,
    J at t + δt, the tension at t + δt, the iterations (SM2 predictions), the plan
    (τ, r (m, 3), v (m, 3)) from t, and diagnostics (cost, worst predicted error)."""

    u: np.ndarray
    xs: np.ndarray
    rj_next: np.ndarray
    tension: np.ndarray
    iters: int
    plan: tuple
    cost: float
    err_max: float
    n_pred: int


@dataclass
class RhgnMemo:
    """What one step hands the next: the knot values p (K+1, 2) [m/s] (along, across the
    desired heading), the Jacobian and its age, and counters."""

    p: np.ndarray | None = None
    jac: np.ndarray | None = None
    jac_age: int = 0
    n_pred: int = 0
    n_jac: int = 0
    steps: int = 0
    history: list = field(default_factory=list)


def rhgn_horizon(opt, cable_length: float, speed: float) -> tuple[float, int, float]:
    """(H [s], knots K, knot spacing h [s]) on the δt grid: H = max(settle_is1,
    is1_horizon_factor L / V), at most is1_horizon_max; K + 1 knots spaced h = H / (K + 1)
    rounded to whole δt (at least δt)."""
    dt = opt.dt
    h_raw = max(opt.settle_is1, opt.is1_horizon_factor * cable_length / max(speed, 0.1))
    h_raw = min(h_raw, max(opt.is1_horizon_max, opt.settle_is1))
    m = max(1, int(round(h_raw / dt)))
    hor = m * dt
    k = max(1, int(opt.is1_knots))
    sp = max(1, int(round(m / (k + 1))))
    return hor, k, sp * dt


def _basis(tau: np.ndarray, knots: np.ndarray) -> np.ndarray:
    """(len(tau), K+1) hat functions of the knots, constant after the last."""
    b = np.zeros((len(tau), len(knots)))
    for j in range(len(knots)):
        e = np.zeros(len(knots))
        e[j] = 1.0
        b[:, j] = np.interp(tau, knots, e)  # np.interp holds the end values
    return b


@functools.lru_cache(maxsize=16)
def _grid(hor: float, m: int, k: int, h: float):
    """The horizon's sample times τ (m+1), the knots (K+1), their hat functions at τ and
    the trapezoid weights, read-only (the same for every step of a run)."""
    tau = np.linspace(0.0, hor, m + 1)
    knots = h * np.arange(k + 1)
    out = (tau, knots, _basis(tau, knots), np.diff(tau))
    for a in out:
        a.flags.writeable = False
    return out


@dataclass
class Is1Models:
    """The SM2 models of one rhgn IS1: ``model`` (the full one: residuals and the flown
    state) at RK4 step ``dt``, and ``jac`` at step ``jac_dt``, the model of the
    finite-difference sensitivity: the same, or the cable with ``[inverse]
    is1_jac_elements`` elements (every ``jac_stride``-th node of the full one). The
    perturbed predictions run as one batch on ``threads`` rayon workers (0: rayon's pool).
    ``integrator``: SM2's integrator, "rk4" or "imex" (``[inverse] is1_integrator``)."""

    model: _core.Sm2Model
    dt: float
    jac: _core.Sm2Model
    jac_dt: float
    jac_stride: int
    inputs: _core.Sm2Inputs
    threads: int
    integrator: str = "rk4"

    @property
    def n_threads(self) -> int:
        """The rayon workers the batches run on."""
        return int(_core.parallel_threads(self.threads))


def is1_models(config: Config, speed: float, dt_sm2: float | None = None) -> Is1Models:
    """The :class:`Is1Models` of ``config`` at ``speed`` [m/s] (``dt_sm2``: the full model's
    step, default :func:`is1_step_size`). Raises :class:`ConfigError` if is1_jac_elements
    does not divide cable.n_elements."""
    opt, n = config.inverse, config.cable.n_elements
    dt = is1_step_size(config, speed) if dt_sm2 is None else dt_sm2
    env = config.environment
    inputs = _core.Sm2Inputs(np.asarray(env.current, float), np.asarray(env.wind, float),
                             config.sonar.wing_incidence)
    nc = opt.is1_jac_elements or n
    if nc > n or n % nc or nc < 2:
        raise ConfigError(f"inverse.is1_jac_elements = {opt.is1_jac_elements}: must be 0 or "
                          f"a divisor >= 2 of cable.n_elements = {n}")
    model, integ = sm2_model(config), opt.is1_integrator
    if integ == "imex" and dt_sm2 is None:
        dt = opt.dt / math.ceil(opt.dt / imex_step(opt, speed) - 1e-9)
    if nc == n:
        return Is1Models(model, dt, model, dt, 1, inputs, opt.is1_threads, integ)
    coarse = config.replace(cable={"n_elements": nc})
    jac_dt = dt if integ == "imex" else is1_step_size(coarse, speed)
    return Is1Models(model, dt, sm2_model(coarse), jac_dt, n // nc, inputs, opt.is1_threads,
                     integ)


def imex_step(opt, speed: float) -> float:
    """The largest IMEX step of IS1's predictions at top speed ``speed`` [m/s]:
    min(is1_imex_step, is1_imex_travel / speed) [s] (before rounding to divide δt). The
    sonar's explicit hydrodynamic damping bounds the step like 1/V: ARS(2,3,2) diverged
    at V h = 0.47 m (33.3 ms at 14 m/s) and is stable at 0.36 m (45 ms at 8 m/s)."""
    return min(opt.is1_imex_step, opt.is1_imex_travel / max(speed, 1e-3))


def _coarse_state(xs: np.ndarray, n: int, stride: int) -> np.ndarray:
    """The SM2 state of the cable with n / stride elements through every stride-th node of
    the one with n (the sonar's states unchanged)."""
    if stride == 1:
        return xs
    nodes = xs[:6 * (n - 1)].reshape(n - 1, 6)[stride - 1::stride]
    return np.concatenate([nodes.reshape(-1), xs[6 * (n - 1):]])


@functools.lru_cache(maxsize=16)
def _reg_rows(smooth: float, rate: float, k: int, c: int) -> np.ndarray:
    """The rows R of :func:`regularisation` (read-only, the same for every step)."""
    npar = c * (k + 1)
    rows = []
    if smooth > 0 and k >= 1:
        d = np.zeros((c * k, npar))
        for j in range(k):
            for q in range(c):
                d[c * j + q, c * j + q] = -1.0
                d[c * j + q, c * (j + 1) + q] = 1.0
        rows.append(math.sqrt(smooth) * d)
    if rate > 0:
        rows.append(math.sqrt(rate) * np.eye(c, npar))
    reg = np.vstack(rows) if rows else np.zeros((0, npar))
    reg.flags.writeable = False
    return reg


def regularisation(opt, k: int, p_ref0: np.ndarray, channels: int = 2):
    """The rows R and the residual function pf -> R pf - d of the regularisation: the
    smoothing (knot to knot) and the rate (the first knot against ``p_ref0``, the previous
    plan's) terms on ``channels`` values per knot (flattened p: [p0a, p0c, p1a, p1c, ...];
    a third channel: depth control's actuator)."""
    c = channels
    reg = _reg_rows(float(opt.is1_smooth), float(opt.is1_rate), k, c)
    n_smooth = c * k if (opt.is1_smooth > 0 and k >= 1) else 0

    def reg_res(pf):
        r = reg @ pf
        if opt.is1_rate > 0:
            r[n_smooth:n_smooth + c] -= math.sqrt(opt.is1_rate) * p_ref0
        return r

    return reg, reg_res


class _Horizon:
    """The least-squares problem of one rhgn step from t: the plan of knot values p, SM2's
    predictions along it (the full model) and their finite-difference sensitivity (one
    batch of perturbed predictions, on the sensitivity model)."""

    def __init__(self, mods: Is1Models, t, xs, rj, cfg, man, opt, memo, sonar_error):
        self.mods, self.t, self.xs, self.rj, self.opt, self.memo = mods, t, xs, rj, opt, memo
        dt = opt.dt
        hor, k, h = rhgn_horizon(opt, cfg.cable.length, man.speed)
        self.hor, self.k, self.m = hor, k, int(round(hor / dt))
        self.npar = 2 * (k + 1)
        m = self.m
        self.tau, self.knots, self.basis, self.w_trap = _grid(hor, m, k, h)
        n = cfg.cable.n_elements
        self.sonar_xy = sm2_layout(n).span("sonar.x_e", 2)
        self.sonar_xy_jac = sm2_layout(n // mods.jac_stride).span("sonar.x_e", 2)
        self.steps = _core.Steps(mods.dt, m * int(round(dt / mods.dt)),
                                 int(round(dt / mods.dt)), t)
        self.steps_jac = _core.Steps(mods.jac_dt, m * int(round(dt / mods.jac_dt)),
                                     int(round(dt / mods.jac_dt)), t)
        self.xs_jac = _coarse_state(xs, n, mods.jac_stride)
        tgt_all, _, psi_d = man.sample(t + self.tau)
        self.tgt = tgt_all[:2, 1:].T.copy()  # (m, 2), at τ = δt, ..., H
        if sonar_error is not None and opt.sonar_guidance_on:
            self.tgt += (opt.sonar_guidance_gain * self.tau[1:, None]
                         * np.asarray(sonar_error)[None, :])
        self.c, self.s = np.cos(psi_d), np.sin(psi_d)
        self.sq = 1.0 / math.sqrt(m)
        self._w_half = 0.5 * self.w_trap[:, None]
        self._times = t + self.tau
        self._last_plan: tuple | None = None  # (flat knot values, (positions, velocities))

    def plan(self, p):
        """(positions (m+1, 3), velocities (m+1, 3)) of J along the knot values p (the
        last plan's arrays again if p is its knot values)."""
        pf = np.ravel(p)
        last = self._last_plan
        if last is not None and np.array_equal(last[0], pf):
            return last[1]
        m, c, s = self.m, self.c, self.s
        a = self.basis @ pf.reshape(self.k + 1, 2)  # (m+1, 2): along, across
        vel = np.zeros((m + 1, 3))
        vel[:, 0] = c * a[:, 0] - s * a[:, 1]
        vel[:, 1] = s * a[:, 0] + c * a[:, 1]
        seg = (vel[1:] + vel[:-1]) * self._w_half
        pos = np.empty((m + 1, 3))
        pos[0] = self.rj
        pos[1:] = self.rj + np.cumsum(seg, axis=0)
        self._last_plan = (pf.copy(), (pos, vel))
        return pos, vel

    def _path(self, pf):
        pos, vel = self.plan(pf)
        return _core.Path.hermite(self._times, pos, vel)

    def predict(self, pf):
        """(sonar xy (m, 2), samples, outputs) of the full model along the flat knot
        values pf, or Nones if the prediction diverged."""
        mods = self.mods
        run = mods.model.simulate(self.xs, self.steps, self._path(pf), mods.inputs,
                                  integrator=mods.integrator)
        self.memo.n_pred += 1
        if run.failure is not None:
            return None, None, None
        return run.samples[:, self.sonar_xy], run.samples, run.outputs

    def batch(self, pfs, sensitivity: bool, starts=None):
        """The trajectories along each flat knot vector of pfs, in one parallel batch on the
        full model or (``sensitivity``) the sensitivity model. ``starts``: (sample index,
        state) per run, each run continuing from that sample of the full model's prediction
        (the state after it; index 0: the initial state), its samples from the next."""
        mods = self.mods
        model, x0, steps = ((mods.jac, self.xs_jac, self.steps_jac) if sensitivity
                            else (mods.model, self.xs, self.steps))
        self.memo.n_pred += len(pfs)
        paths = [self._path(q) for q in pfs]
        if starts is None:
            return model.simulate_batch(x0[None, :], steps, paths, mods.inputs, mods.threads,
                                        mods.integrator)
        spd = int(round(self.opt.dt / mods.dt))
        x0s = np.array([x for _, x in starts])
        return model.simulate_batch(x0s, steps, paths, mods.inputs, mods.threads,
                                    mods.integrator, [i * spd for i, _ in starts])

    def _first_change(self, j: int) -> int:
        """The samples (at δt, 2δt, ...) that knot value j of the flat vector cannot move:
        its hat function is zero up to the knot before (the path, built from the sampled
        velocities, is the same there bit for bit)."""
        kk = j // 2
        if kk == 0:
            return 0
        return min(self.m, int(round(self.knots[kk - 1] / self.opt.dt)))

    def _truncated(self, pf, smp):
        """The forward-perturbed predictions of every knot value, each started where its
        path leaves the prediction ``smp`` along pf (full model only): (runs, first
        sample index of each)."""
        starts = []
        for j in range(self.npar):
            i0 = self._first_change(j)
            starts.append((i0, self.xs if i0 == 0 else smp[i0 - 1]))
        runs = self.batch(self.perturbed(pf), False, starts)
        return runs, [i for i, _ in starts]

    def perturbed(self, pf, sign=1.0, cols=None):
        fd = self.opt.is1_fd_step
        out = []
        for j in range(self.npar) if cols is None else cols:
            q = pf.copy()
            q[j] += sign * fd
            out.append(q)
        return out

    def jacobian(self, pf, y, runs=None, smp=None):
        """Forward differences of the predicted sonar xy in each knot value (backward where
        the forward prediction diverged). ``runs``: the forward predictions if already
        made (on the full model). ``smp``: the full model's samples along pf; with them
        each forward prediction starts where its knot can first move the path (the samples
        before are those of pf, the differences zero). On a coarse sensitivity model the
        differences are taken against its own prediction along pf."""
        xy, fd = self.sonar_xy, self.opt.is1_fd_step
        first = [0] * self.npar
        if runs is None and smp is not None and self.mods.jac_stride == 1:
            runs, first = self._truncated(pf, smp)
        if runs is None:
            if self.mods.jac_stride == 1:
                runs = self.batch(self.perturbed(pf), False)
            else:
                xy = self.sonar_xy_jac
                runs = self.batch([pf, *self.perturbed(pf)], True)
                if runs[0].failure is not None:
                    raise InverseError(f"IS1 (rhgn) at t = {self.t:.1f} s: the SM2 prediction "
                                       f"diverged in the sensitivity", step="IS1",
                                       hint=_DIVERGED)
                y, runs = runs[0].samples[:, xy], runs[1:]
        cols = [j for j, r in enumerate(runs) if r.failure is not None]
        back = dict(zip(cols, self.batch(self.perturbed(pf, -1.0, cols),
                                         self.mods.jac_stride > 1))) if cols else {}
        jac = np.zeros((2 * self.m, self.npar))
        for j in range(self.npar):
            r, h = (back[j], -fd) if j in back else (runs[j], fd)
            i0 = 0 if j in back else first[j]
            if r.failure is not None:
                raise InverseError(f"IS1 (rhgn) at t = {self.t:.1f} s: the SM2 prediction "
                                   f"diverged in the sensitivity", step="IS1", hint=_DIVERGED)
            jac[2 * i0:, j] = (r.samples[:, xy] - y[i0:]).reshape(-1) / h
        self.memo.n_jac += 1
        return jac

    def start(self, pf, need_jac: bool):
        """The prediction along the warm start pf, and the sensitivity there if
        ``need_jac`` (on the full model its perturbed predictions start from this one's
        samples, :meth:`jacobian`)."""
        y, smp, aux = self.predict(pf)
        if y is None or not need_jac:
            return y, smp, aux, None
        return y, smp, aux, self.jacobian(pf, y, smp=smp)


def _warm_start(hz: _Horizon, p_old: np.ndarray | None, u_prev: np.ndarray,
                dt: float) -> np.ndarray:
    """The knot values (K+1, 2) a step starts from: the previous plan shifted by δt (the
    knots are fixed relative to t), or J's current velocity ``u_prev`` at every knot."""
    k, knots, c, s = hz.k, hz.knots, hz.c, hz.s
    if p_old is None:
        along = c[0] * u_prev[0] + s[0] * u_prev[1]
        across = -s[0] * u_prev[0] + c[0] * u_prev[1]
        return np.tile([along, across], (k + 1, 1))
    return np.column_stack([np.interp(knots + dt, knots, p_old[:, 0]),
                            np.interp(knots + dt, knots, p_old[:, 1])])


class Is1Ahead:
    """The next rhgn step's warm-start prediction, flown in the worker thread
    (:func:`helitow.numerics.background`) while the main thread runs IS2 and the coupled
    model. It is the same Rust call with the same inputs as the step's own, so the answers
    are the same to the bit; :meth:`take` hands it over only when the step starts from
    that very state, point and plan."""

    def __init__(self, models: Is1Models, st: Is1State, cfg, man, opt, p_old, u_prev):
        self.key = (st.t, st.xs.copy(), st.rj.copy())
        self._future: Future = submit(
            self._fly, models, st.t, self.key[1], self.key[2], cfg, man, opt,
            None if p_old is None else p_old.copy(), u_prev.copy())

    @staticmethod
    def _fly(models, t, xs, rj, cfg, man, opt, p_old, u_prev):
        hz = _Horizon(models, t, xs, rj, cfg, man, opt, RhgnMemo(), None)
        pf = _warm_start(hz, p_old, u_prev, opt.dt).reshape(-1).copy()
        return pf, hz.predict(pf)

    def take(self, t: float, xs: np.ndarray, rj: np.ndarray, pf: np.ndarray):
        """(sonar xy, samples, outputs) of the prediction along ``pf`` from (t, xs, rj), or
        None if it was flown from another start."""
        t0, xs0, rj0 = self.key
        pf0, pred = wait(self._future)
        if (t0 == t and np.array_equal(xs0, xs) and np.array_equal(rj0, rj)
                and np.array_equal(pf0, pf)):
            return pred
        return None


def rhgn_step(model, t: float, xs: np.ndarray, rj: np.ndarray, cfg, man, opt, dt_sm2: float,
              memo: RhgnMemo, u_prev: np.ndarray, sonar_error=None,
              models: Is1Models | None = None, ahead: Is1Ahead | None = None) -> RhgnStep:
    """One receding-horizon Gauss–Newton IS1 step from time ``t``: SM2 state ``xs``, J at
    ``rj`` (3,), ``u_prev`` (2,) J's current planned velocity (the warm start of the first
    step). ``memo`` is updated in place. ``models``: the SM2 models (default: ``model`` at
    step ``dt_sm2`` for everything); ``ahead``: the warm start's prediction flown ahead
    (:class:`Is1Ahead`), used when it was flown from this very state and plan. Raises
    :class:`Is1Failure`."""
    if models is None:
        env = cfg.environment
        inputs = _core.Sm2Inputs(np.asarray(env.current, float), np.asarray(env.wind, float),
                                 cfg.sonar.wing_incidence)
        models = Is1Models(model, dt_sm2, model, dt_sm2, 1, inputs, opt.is1_threads)
    hz = _Horizon(models, t, xs, rj, cfg, man, opt, memo, sonar_error)
    p0 = _warm_start(hz, memo.p, u_prev, opt.dt)
    reg, reg_res = regularisation(opt, hz.k, p0[0].copy())
    pf = p0.reshape(-1).copy()
    jac = memo.jac
    need = jac is None or jac.shape != (2 * hz.m, hz.npar) or memo.jac_age >= opt.is1_jac_every
    pred = None if ahead is None else ahead.take(t, xs, rj, pf)
    if pred is None:
        y, smp, aux, jac_new = hz.start(pf, need)
    else:  # the warm start's prediction, flown ahead in the worker (the same call)
        memo.n_pred += 1
        y, smp, aux = pred
        jac_new = hz.jacobian(pf, y, smp=smp) if need and y is not None else None
    if y is None:
        raise InverseError(f"IS1 (rhgn) at t = {t:.1f} s: the SM2 prediction of the warm "
                           f"start diverged", step="IS1", hint=_DIVERGED)
    if need:
        jac, memo.jac_age = jac_new, 0
    return _lm_solve(hz, reg, reg_res, pf, (y, smp, aux), jac, need)


def _lm_solve(hz: _Horizon, reg, reg_res, pf, pred, jac, fresh: bool) -> RhgnStep:
    """Levenberg–Marquardt from the flat knot values pf with prediction pred = (sonar xy,
    samples, outputs) and sensitivity jac (``fresh``: just computed)."""
    opt, memo, sq, npar, tgt = hz.opt, hz.memo, hz.sq, hz.npar, hz.tgt
    y, smp, aux = pred

    def cost_of(e, pf):
        rr = reg_res(pf)
        return float(sq * sq * np.sum(e * e) + rr @ rr)

    e = (y - tgt).reshape(-1)
    cost = cost_of(e, pf)
    mu = opt.is1_lm_damping
    it = 0
    converged = False
    step_change = math.inf
    for it in range(1, opt.max_iter_is1 + 1):  # noqa: B007
        a_mat = sq * sq * (jac.T @ jac) + reg.T @ reg
        g = sq * sq * (jac.T @ e) + reg.T @ reg_res(pf)
        # the undamped Gauss-Newton step decides convergence
        try:
            dp_gn = np.linalg.solve(a_mat + 1e-12 * np.eye(npar), -g)
        except np.linalg.LinAlgError:
            dp_gn = np.linalg.lstsq(a_mat, -g, rcond=None)[0]
        # ... both on the predicted sonar (ε_r) and on the applied velocity (the seed's
        # measure: its change times ΔT1 below ε_r), so the first δt does not jump
        step_change = max(float(np.max(np.abs(jac @ dp_gn))),
                          float(np.hypot(dp_gn[0], dp_gn[1])) * opt.settle_is1)
        if step_change < opt.tol_is1:
            converged = True
            break
        accepted = False
        while True:
            dp = np.linalg.solve(a_mat + mu * np.diag(np.diag(a_mat) + 1e-9), -g)
            pred_dec = -(g @ dp) - 0.5 * dp @ a_mat @ dp
            q = pf + dp
            y2, smp2, aux2 = hz.predict(q)
            if y2 is not None:
                e2 = (y2 - tgt).reshape(-1)
                c2 = cost_of(e2, q)
                if c2 < cost and (cost - c2) >= 1e-4 * max(pred_dec, 0.0):
                    # accepted: Broyden's update of the sensitivity, then less damping
                    dy = (y2 - y).reshape(-1)
                    jac = jac + np.outer(dy - jac @ dp, dp) / (dp @ dp)
                    pf, y, e, cost, smp, aux = q, y2, e2, c2, smp2, aux2
                    mu = max(mu / 3.0, 1e-6)
                    accepted = True
                    break
            if not fresh:
                jac = hz.jacobian(pf, y, smp=smp)
                fresh, memo.jac_age = True, 0
                break  # re-form the normal equations with the fresh sensitivity
            mu *= 4.0
            if mu > 1e6:
                break
        if accepted:
            fresh = False
        elif fresh and mu > 1e6:
            break  # no decreasing step even with a fresh sensitivity
    if not converged:
        _no_convergence(hz, it, step_change, cost, y)
    return _finish(hz, pf, jac, it, cost, y, smp, aux)


def _no_convergence(hz: _Horizon, it: int, step_change: float, cost: float, y) -> None:
    worst = float(np.max(np.hypot(*(y - hz.tgt).T)))
    raise InverseError(
        f"IS1 (rhgn) did not converge at t = {hz.t:.1f} s: after {it} iterations the "
        f"Gauss-Newton step still changes the predicted sonar by {step_change:.2f} m "
        f"(tolerance {hz.opt.tol_is1} m), cost {cost:.3g} m², worst predicted sonar error "
        f"{worst:.2f} m over the {hz.hor:.1f} s horizon", step="IS1", residual=step_change,
        hint="a longer horizon ([inverse] is1_horizon_factor), more regularisation "
        "(is1_smooth, is1_rate) or more iterations (max_iter_is1); if the predicted error "
        "stays large the maneuver may be beyond what the tow can follow (a larger radius "
        "or another speed)")


def _finish(hz: _Horizon, pf, jac, it, cost, y, smp, aux) -> RhgnStep:
    memo = hz.memo
    memo.p = pf.reshape(hz.k + 1, 2).copy()
    memo.jac = jac
    memo.jac_age += 1
    memo.steps += 1
    pos, vel = hz.plan(memo.p)
    err = np.hypot(*(y - hz.tgt).T)
    return RhgnStep(u=vel[0, :2].copy(), xs=smp[0].copy(), rj_next=pos[1].copy(),
                    tension=aux[0, :3].copy(), iters=it, plan=(hz.tau, pos, vel), cost=cost,
                    err_max=float(err.max()), n_pred=memo.n_pred)


# ------------------------------------------------------------ the seed's IS1 (§3.2)

@dataclass
class Is1State:
    """IS1 at time ``t`` [s]: the SM2 state ``xs``, the suspension point ``rj`` = r_J,des(t)
    (NED [m]) and the warm start of the pseudo-control ``u`` (horizontal velocity [m/s])."""

    t: float
    xs: np.ndarray
    rj: np.ndarray
    u: np.ndarray
    act: np.ndarray | None = None  # the depth actuator's state (helitow.is1_depth), or None


@dataclass
class Is1Step:
    """One IS1 step from ``t``: the converged pseudo-control ``u`` (2) [m/s], the SM2 state
    ``xs``, the suspension point ``rj`` and the cable ``tension`` on it (NED [N]) at t + δt,
    the ``iterations``, and the ``plan`` (τ, r (n, 3), v (n, 3)) over the look-ahead."""

    t: float
    u: np.ndarray
    xs: np.ndarray
    rj: np.ndarray
    tension: np.ndarray
    iterations: int
    plan: tuple[np.ndarray, np.ndarray, np.ndarray]
    act: np.ndarray | None = None  # depth control: the actuator's state at t + δt
    depth_command: np.ndarray | None = None  # and its command over [t, t + δt]

    def next_state(self, dt: float) -> Is1State:
        """The warm start of the next step: the plan's point and velocity at t + δt (the
        plan turns with the path)."""
        return Is1State(t=self.t + dt, xs=self.xs, rj=self.plan[1][1].copy(),
                        u=self.plan[2][1][:2].copy(), act=self.act)


def is1_step_size(config: Config, speed: float) -> float:
    """SM2's RK4 step inside IS1 [s]: the largest that divides δt and is below both the
    configured step (``[inverse] is1_max_step``, 0: ``simulation.dt``) and the cable's stable
    step at ``speed``."""
    dt = config.inverse.dt
    top = config.inverse.is1_max_step or config.simulation.dt
    return dt / math.ceil(dt / min(top, sm2_model(config).stable_step(speed) * 0.999))


class Is1:
    """IS1 (seed §3.2) on SM2: the suspension point's horizontal velocity such that the
    sonar follows ``maneuver`` over the look-ahead ΔT1.

    The plan over the look-ahead is the suspension point at speed |u| with its velocity
    turning with the desired sonar heading (``turning_plan``; constant in straight flight,
    the seed's plan). The sonar's desired horizontal positions at the look-ahead times
    τ_i (``is1_targets``; the seed: the single ΔT1) are matched in the least-squares sense
    with the seed's kinematic update u ← u + Σ τ_i Δy_i / Σ τ_i² (for one target the seed's
    u ← u + Δy/ΔT1), until the predicted change max τ_i |Δu| < ε_r (that last correction is
    applied). SM2 then flies δt along the plan (the arc, not its tangent), so the plan and
    the flown path agree."""

    def __init__(self, config: Config, maneuver: Maneuver, dt_sm2: float | None = None):
        opt = config.inverse
        self.config, self.maneuver, self.opt = config, maneuver, opt
        self.model = sm2_model(config)
        self.dt_sm2 = is1_step_size(config, maneuver.max_speed) if dt_sm2 is None else dt_sm2
        self.taus = np.asarray(opt.is1_targets, float)
        if (np.any(np.abs(self.taus / opt.dt - np.round(self.taus / opt.dt)) > 1e-9)
                or abs(self.taus.max() - opt.settle_is1) > 1e-9):
            raise ConfigError(f"inverse.is1_targets = {list(opt.is1_targets)}: every entry must "
                              f"be a multiple of dt = {opt.dt} s and the largest must be "
                              f"settle_is1 = {opt.settle_is1} s")
        self.horizon = float(self.taus.max())
        self.tau = np.linspace(0.0, self.horizon, int(round(self.horizon / opt.dt)) + 1)
        # samples every δt; target τ_i is sample round(τ_i/δt) - 1
        self.idx = np.round(self.taus / opt.dt).astype(int) - 1
        self.sonar_xy = sm2_layout(config.cable.n_elements).span("sonar.x_e", 2)
        env = config.environment
        self.inputs = (np.asarray(env.current, float), np.asarray(env.wind, float),
                       config.sonar.wing_incidence)

    def _predict(self, st: Is1State, pos, vel, n_steps: int, every: int):
        cur, wind, tw = self.inputs
        run = self.model.simulate(st.xs, _core.Steps(self.dt_sm2, n_steps, every, st.t),
                                  _core.Path.hermite(st.t + self.tau, pos, vel),
                                  _core.Sm2Inputs(cur, wind, tw))
        xs, smp, aux, fail = run.x_final, run.samples, run.outputs, run.failure
        if fail is not None:
            raise InverseError(f"IS1 at t = {st.t:.1f} s: the SM2 prediction diverged",
                               step="IS1", hint="the SM2 step may be too large for this "
                               "cable: lower simulation.dt")
        return xs, smp, aux

    def step(self, st: Is1State, sonar_error: np.ndarray | None = None) -> Is1Step:
        """Converge the pseudo-control from ``st``, then advance SM2 by δt along the plan.
        With ``sonar_error`` (desired minus actual horizontal sonar position of the coupled
        model [m]) the targets are corrected by the sonar guidance term K_S τ_i e (seed §1).
        Raises :class:`InverseError` if the update does not contract."""
        opt, man, taus, tau = self.opt, self.maneuver, self.taus, self.tau
        ns = int(round(opt.dt / self.dt_sm2))
        n_hor = int(round(self.horizon / self.dt_sm2))
        tgt = man.sample(st.t + taus)[0][:2].T.copy()  # (m, 2)
        if sonar_error is not None and opt.sonar_guidance_on:
            tgt += opt.sonar_guidance_gain * taus[:, None] * sonar_error[None, :]
        psi_d = man.sample(st.t + tau)[2]
        dpsi = psi_d - psi_d[0] if opt.turning_plan else np.zeros_like(tau)
        c, s_ = np.cos(dpsi), np.sin(dpsi)
        den = float(np.sum(taus ** 2))

        def plan(u):
            vel = np.column_stack([c * u[0] - s_ * u[1], s_ * u[0] + c * u[1], 0.0 * c])
            seg = 0.5 * (vel[1:] + vel[:-1]) * np.diff(tau)[:, None]
            pos = st.rj + np.vstack([np.zeros(3), np.cumsum(seg, axis=0)])
            return pos, vel

        u = st.u.copy()
        iters = 0
        du0 = 0.0  # the first correction, against which contraction is judged
        for iters in range(1, opt.max_iter_is1 + 1):  # noqa: B007 (used after the loop)
            pos, vel = plan(u)
            _, smp, _ = self._predict(st, pos, vel, n_hor, ns)
            dy = tgt - smp[self.idx, self.sonar_xy]
            du = (taus[:, None] * dy).sum(axis=0) / den
            if iters == 1:
                du0 = float(np.hypot(*du))
            u = u + du
            if np.hypot(*du) * self.horizon < opt.tol_is1:
                break
        else:
            # the kinematic update is slow where the sonar responds weakly (a lateral step of
            # J from a cold start): a contracting iteration goes on at the next step
            if not np.hypot(*du) < 0.5 * du0:
                raise InverseError(f"IS1 did not converge at t = {st.t:.1f} s (|Δy| = "
                                   f"{np.abs(dy).max():.2f} m after {opt.max_iter_is1} "
                                   "iterations)", step="IS1", residual=float(np.abs(dy).max()),
                                   hint="the seed's kinematic update diverges where the tow "
                                   "answers slowly (low speed, long cable): a longer "
                                   "inverse.settle_is1 or a smoother path")
        pos, vel = plan(u)
        xs, _, aux = self._predict(st, pos, vel, ns, ns)
        return Is1Step(t=st.t, u=u, xs=xs, rj=pos[1].copy(), tension=aux[-1, :3],
                       iterations=iters, plan=(tau, pos, vel))


class Is1Rhgn:
    """IS1 by receding-horizon Gauss–Newton (:func:`rhgn_step`) with the interface of
    :class:`Is1`: ``step(Is1State, sonar_error) -> Is1Step``; the warm start and the
    Jacobian pass from step to step in its :class:`RhgnMemo`."""

    def __init__(self, config: Config, maneuver: Maneuver, dt_sm2: float | None = None):
        self.config, self.maneuver, self.opt = config, maneuver, config.inverse
        self.models = is1_models(config, maneuver.max_speed, dt_sm2)
        self.model, self.dt_sm2 = self.models.model, self.models.dt
        self.memo = RhgnMemo()
        self._ahead: Is1Ahead | None = None

    def step(self, st: Is1State, sonar_error: np.ndarray | None = None) -> Is1Step:
        """One rhgn step; then the next step's warm-start prediction is flown ahead in the
        worker thread (with ``[inverse] is1_ahead``)."""
        ahead, self._ahead = self._ahead, None
        r = rhgn_step(self.model, st.t, st.xs, st.rj, self.config, self.maneuver, self.opt,
                      self.dt_sm2, self.memo, st.u, sonar_error, self.models, ahead)
        s1 = Is1Step(t=st.t, u=r.u, xs=r.xs, rj=r.rj_next, tension=r.tension,
                     iterations=r.iters, plan=r.plan)
        if self.opt.is1_ahead:
            nxt = s1.next_state(self.opt.dt)
            self._ahead = Is1Ahead(self.models, nxt, self.config, self.maneuver, self.opt,
                                   self.memo.p, nxt.u)
        return s1


def is1_solver(config: Config, maneuver: Maneuver, dt_sm2: float | None = None) -> Is1 | Is1Rhgn:
    """The IS1 of ``[inverse] is1_method``: "seed" (:class:`Is1`) or "rhgn"
    (:class:`Is1Rhgn`)."""
    if config.inverse.is1_method == "seed":
        return Is1(config, maneuver, dt_sm2)
    return Is1Rhgn(config, maneuver, dt_sm2)
