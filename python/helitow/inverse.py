"""Inverse simulation of the towed system (seed §3): IS1 on the cable + sonar (SM2), IS2 on
the helicopter (SM1), the guidance term, attitude and position feedback, and each step
flown on the fully coupled model (Fig. 8b).

At each step t_k → t_k + δt:

1. **IS1** (§3.2), run ``lead`` = ΔT2/δt steps ahead of IS2 (``is1_preview``): the
   suspension point's horizontal velocity u1 (pseudo-control) such that SM2, flown with the
   point on the plan (speed |u1|, velocity turning with the desired sonar heading), puts
   the sonar on its desired horizontal positions at the look-ahead times τ_i
   (``is1_targets``, least squares; the seed: the single ΔT1): u1 ← u1 + Σ τ_i Δy_i / Σ τ_i²
   until the predicted change is below ε_r, warm-started from the previous plan; then SM2
   advances δt along the plan. This gives v_J,des, r_J,des and the tension.
2. **Guidance** (eq. 4): v_com = v_J,des(t_k + ΔT2) + K_G (r_J,des(t_k) − r_J), r_J from the
   coupled model: IS2 is asked, at the end of its settling time, for the velocity the plan
   has then (the seed's v_J,des(t_k) is reached ΔT2 late).
3. **IS2** (§3.3): the controls u_H such that SM1 (its own state, its rigid-body part pulled
   the fraction ``is2_blend`` toward the coupled model's, loaded by the IS1 tension of each
   δt of ΔT2, ``is2_tension``), flown for ΔT2, has at its end the suspension-point inertial
   velocity v_com (eq. 3) and zero sideslip: Newton–Raphson on 4 × 4, with a
   finite-difference Jacobian refreshed when Broyden updates stop converging, started by a
   Newton step on the residual predicted by the prior flown ahead in a worker thread
   (``is2_ahead``: the last accepted flight flown on by δt); then SM1 advances δt, giving
   the reference attitude Φ_ref.
4. **Feedback** (§3.4): Δu_Φ = K_Φ (Φ_ref − Φ) and Δu_r = K_r T_BI (r_J,ref − r_J),
   recomputed ``feedback_substeps`` times per step (Φ_ref along SM1, r_J,ref along the plan).
5. **Forward**: the coupled model flies δt with u_H + Δu_Φ + Δu_r (and the gusts).
"""

from __future__ import annotations

import dataclasses
import math
import queue
import threading
import time
import weakref
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass

import numpy as np

import helitow._core as _core

from .config import Config
from .coupled import (
    check_step,
    coupled_initial_state,
    coupled_model,
    coupled_step,
    simulate_coupled,
)
from .errors import ConfigError, InverseError, SimulationError
from .frames import cross3, dcm_body_to_ned, wrap_pi
from .heli import heli_model, trim_helicopter
from .is1 import Is1, Is1Rhgn, Is1State, Is1Step, is1_solver, is1_step_size
from .is1_depth import Is1Depth, embed_winch, winch_elements
from .maneuvers import Maneuver
from .numerics import interrupts_deferred, submit, wait
from .results import InverseResult
from .states import StateLayout, coupled_layout, heli_layout, sm2_layout
from .tow import trim_tow
from .uh60 import heli_params

__all__ = ["inverse_simulate", "InverseSimulator", "InverseResult", "InverseError", "Is1",
           "Is1Rhgn", "Is1State", "Is1Step", "Is2", "Is2First", "Is2Prior", "Is2State",
           "Is2Step", "is1_solver", "is1_step_size", "is2_step_size"]

_HELI = heli_layout()  # the SM1 state alone (IS2's)
_FD = 1e-4  # finite-difference step of IS2's sensitivities (rad, m/s, rad/s, m)
_FD_TENSION = 10.0  # N, the same for the tension


# ----------------------------------------------------------------------------- IS2

@dataclass
class Is2Prior:
    """IS2's next first residual, flown ahead: SM1 from ``xh`` (IS2's state at the next
    step, before the blend) with the controls ``u`` and the tension ``tension`` for ΔT2;
    ``f`` its end values (:meth:`Is2.end_of`: the residual without v_com), and for
    ``column`` ≥ 0 the end values' derivative ``col`` in that control (forward
    difference, to refresh the Jacobian). :meth:`Is2.continued_prior` makes it from the
    accepted flight, :meth:`Is2.predict` by flying it."""

    xh: np.ndarray
    u: np.ndarray
    f: np.ndarray
    tension: np.ndarray
    column: int = -1
    col: np.ndarray | None = None


@dataclass
class Is2First:
    """The first integration of a solve (:meth:`Is2.first_flight`): the controls ``u``,
    SM1's end values ``f`` (NaN if it failed) and state at δt ``x_dt``, the predicted end
    values at the prior's controls ``f_pred`` (None: no prediction), the Jacobian ``jac``
    carried to the state (None: none) and SM1's state at ΔT2 ``x_end`` (None: not kept,
    see :attr:`Is2.continues`)."""

    u: np.ndarray
    f: np.ndarray
    x_dt: np.ndarray | None
    f_pred: np.ndarray | None
    jac: np.ndarray | None
    x_end: np.ndarray | None = None


@dataclass
class Is2State:
    """IS2 at time ``t`` [s]: its SM1 state ``xh``, the controls ``uh`` [rad], the Jacobian
    ``jac`` of the last solve (None: build one) at the attitude ``jac_euler`` [rad] it was
    found at (None: this state's), and the ``prior`` flown ahead (None: none)."""

    t: float
    xh: np.ndarray
    uh: np.ndarray
    jac: np.ndarray | None = None
    jac_euler: np.ndarray | None = None
    prior: Is2Prior | None = None


@dataclass
class Is2Step:
    """One IS2 step: the controls ``u`` [rad], SM1's state ``xh`` at t + δt, the Jacobian
    ``jac`` at the attitude ``jac_euler`` [rad], the number of SM1 integrations ``evals``
    of the solve, and SM1's state ``x_end`` at t + ΔT2 of the flight that found ``u``
    (None: not kept), from which :meth:`Is2.continued_prior` continues."""

    u: np.ndarray
    xh: np.ndarray
    jac: np.ndarray
    evals: int
    jac_euler: np.ndarray | None = None
    x_end: np.ndarray | None = None

    def next_state(self, t: float) -> Is2State:
        return Is2State(t=t, xh=self.xh, uh=self.u, jac=self.jac, jac_euler=self.jac_euler)


def is2_step_size(opt, period: float) -> float:
    """IS2's SM1 RK4 step [s]: the largest that divides δt and is below
    period / is2_steps_per_passage (period: one blade passage [s])."""
    return opt.dt / math.ceil(opt.dt / (period / opt.is2_steps_per_passage) - 1e-9)


def _turned(jac: np.ndarray, euler_to: np.ndarray, euler_from: np.ndarray) -> np.ndarray:
    """A sensitivity's velocity rows (NED, found at the attitude ``euler_from``) turned to
    the attitude ``euler_to``: T_IB(to) T_IB(from)ᵀ times them (the body-axis one kept)."""
    out = np.array(jac, float)
    out[:3] = dcm_body_to_ned(*euler_to) @ dcm_body_to_ned(*euler_from).T @ out[:3]
    return out


class Is2:
    """IS2 (seed §3.3): the controls such that SM1, loaded by the cable tension and flown
    for ΔT2, has at its end the commanded suspension-point velocity (eq. 3) and zero
    sideslip: Newton–Raphson on 4 × 4 with a finite-difference Jacobian, carried from step
    to step (turned with the attitude) and Broyden-updated, rebuilt when an update stops
    converging.

    With a :class:`Is2Prior` (the next step's residual at the last controls, flown ahead
    from the unblended state), the solve starts with a Newton step on the residual it
    predicts, and its first integration updates the Jacobian (docs/inverse.md §5). The
    convergence test is always on an integrated residual.

    Each residual integration also keeps SM1's state at δt, so the accepted controls'
    step needs no integration of its own, and its state at ΔT2, so that the next step's
    prior is that flight continued by δt (:meth:`continued_prior`)."""

    def __init__(self, config: Config, period: float):
        self.opt = config.inverse
        self.model = heli_model(config)
        self.dt_h = is2_step_size(self.opt, period)
        self.rjb = heli_params(config).suspension_point
        self.n_settle = int(round(self.opt.settle_is2 / self.dt_h))
        self.n_step = int(round(self.opt.dt / self.dt_h))
        # a residual flight sampled every δt ends on a sample: its state at ΔT2 is kept,
        # and it is loaded by IS1's tension of each δt of ΔT2 (n_seg rows)
        self.continues = self.n_settle % self.n_step == 0
        self.n_seg = self.n_settle // self.n_step if self.continues else 1
        # ∂f/∂(rigid-body state, tension) (4 × 15, body axes; see _sensitivities)
        self._sens: np.ndarray | None = None

    def hook_velocity(self, xh: np.ndarray) -> np.ndarray:
        """Inertial velocity of the suspension point (NED [m/s]) of an SM1 state."""
        t_ib = dcm_body_to_ned(*xh[6:9])
        return t_ib @ (xh[0:3] + cross3(xh[3:6], self.rjb))

    def fly(self, xh: np.ndarray, u: np.ndarray, tension, n_steps: int, every: int = 0):
        """SM1 from ``xh`` with constant controls: (final state, samples, failure).
        ``tension``: one force (NED [N]) for the whole flight, or a schedule (rows × 3),
        row i from step i·n_step on, the last row to the end (``every`` must then divide
        n_step: the samples keep one grid)."""
        tension = np.asarray(tension, float)
        if tension.ndim == 1:
            run = self.model.simulate(xh, _core.Steps(self.dt_h, n_steps, every),
                                      _core.HeliInputs(u, np.zeros(3), tension))
            return run.x_final, run.samples, run.failure
        if every and self.n_step % every:
            raise ValueError(f"Is2.fly: samples every {every} steps do not divide the "
                             f"{self.n_step} steps of a tension row")
        x, parts, done, zero = xh, [], 0, np.zeros(3)
        while done < n_steps:
            i = done // self.n_step
            row = tension[min(i, len(tension) - 1)]
            n = n_steps - done if i >= len(tension) - 1 else min(self.n_step, n_steps - done)
            run = self.model.simulate(x, _core.Steps(self.dt_h, n, every),
                                      _core.HeliInputs(u, zero, row))
            parts.append(run.samples)
            if run.failure is not None:
                return run.x_final, np.concatenate(parts), run.failure
            x, done = run.x_final, done + n
        return x, np.concatenate(parts), None

    def end_of(self, xf: np.ndarray) -> np.ndarray:
        """The residual's end values of an SM1 state: the suspension point's NED velocity
        and 10 × sideslip."""
        speed = max(np.linalg.norm(xf[0:3]), 1.0)
        return np.array([*self.hook_velocity(xf), xf[1] / speed * 10.0])

    def end_values(self, xh: np.ndarray, u: np.ndarray, tension, every: int = 0):
        """(f, samples): SM1 flown from ``xh`` for ΔT2 with the controls ``u``; ``f`` its
        :meth:`end_of` (NaN if SM1 failed)."""
        xf, smp, fail = self.fly(xh, u, tension, self.n_settle, every)
        return (np.full(4, np.nan) if fail is not None else self.end_of(xf)), smp

    def predict(self, xh: np.ndarray, u: np.ndarray, tension, column: int = -1,
                f: np.ndarray | None = None) -> Is2Prior:
        """The :class:`Is2Prior` from ``xh`` with ``u`` and ``tension`` (``column`` ≥ 0:
        with that Jacobian column; ``f``: its end values, known already). The first one
        also finds :meth:`_sensitivities`."""
        tension = np.array(tension, float)
        if f is None:
            f = self.end_values(xh, u, tension)[0]
        self._sensitivities(xh, u, tension, f)
        col = None
        if column >= 0:
            uj = u.copy()
            uj[column] += _FD
            col = (self.end_values(xh, uj, tension)[0] - f) / _FD
        return Is2Prior(xh=xh, u=u, f=f, tension=tension, column=column, col=col)

    def continued_prior(self, s2: Is2Step, tension, column: int = -1) -> Is2Prior:
        """The next step's :class:`Is2Prior` from the step ``s2``, whose accepted flight
        went from IS2's state at t through ``s2.xh`` at t + δt to ``s2.x_end`` at t + ΔT2
        with the constant controls ``s2.u``, loaded by the rows of a schedule that
        ``tension`` (rows × 3: the next step's) continues: its rows but the last are that
        schedule's from the second on. That flight flown on by δt with the last row is
        SM1 from ``s2.xh`` for ΔT2 with ``tension``, the same RK4 steps: the same bits as
        :meth:`predict` at a third of the work."""
        if s2.x_end is None:
            raise ValueError("Is2.continued_prior: the step kept no state at ΔT2")
        tension = np.atleast_2d(np.array(tension, float))
        xf, _, fail = self.fly(s2.x_end, s2.u, tension[-1], self.n_step)
        f = np.full(4, np.nan) if fail is not None else self.end_of(xf)
        return self.predict(s2.xh, s2.u, tension, column, f)

    def _sensitivities(self, xh: np.ndarray, u: np.ndarray, tension, f) -> None:
        """Once: the end values' derivatives in the 12 rigid-body states and the tension
        (forward differences; the horizontal position's columns zero, SM1 does not depend
        on it), kept in body axes, rows and tension columns, so that they turn with the
        helicopter."""
        if self._sens is not None or not np.all(np.isfinite(f)):
            return
        sens = np.zeros((4, 15))
        for j in (*range(9), 11):
            xj = xh.copy()
            xj[j] += _FD
            sens[:, j] = (self.end_values(xj, u, tension)[0] - f) / _FD
        for j in range(3):  # (a schedule's rows all changed: a uniform change)
            tj = tension.copy()
            tj[..., j] += _FD_TENSION
            sens[:, 12 + j] = (self.end_values(xh, u, tj)[0] - f) / _FD_TENSION
        t_ib = dcm_body_to_ned(*xh[6:9])
        sens[:3] = t_ib.T @ sens[:3]
        sens[:, 12:] = sens[:, 12:] @ t_ib
        self._sens = sens

    def predicted_end_values(self, st: Is2State, tension) -> np.ndarray:
        """The end values at the prior's controls from ``st`` with ``tension``, predicted:
        the prior's, plus the changes of the rigid-body states (the blend) and of the
        tension since the prior (of a schedule: its rows' mean change) times their
        sensitivities."""
        pr = st.prior
        if pr is None:
            raise ValueError("Is2.predicted_end_values: the state has no prior")
        if self._sens is None:
            return pr.f.copy()
        dx = st.xh[:12] - pr.xh[:12]
        dx[8] = wrap_pi(dx[8])
        t_ib = dcm_body_to_ned(*pr.xh[6:9])
        sens = self._sens.copy()
        sens[:3] = t_ib @ sens[:3]
        sens[:, 12:] = sens[:, 12:] @ t_ib.T
        d_t = np.asarray(tension, float) - pr.tension
        if d_t.ndim == 2:
            d_t = d_t.mean(axis=0)
        return pr.f + sens @ np.concatenate([dx, d_t])

    def _kept(self, f: np.ndarray, smp, every: int):
        """(SM1's state at δt, at ΔT2) of a residual flight sampled ``every`` steps (None
        where not sampled or the flight failed)."""
        if not every or not np.all(np.isfinite(f)):
            return None, None
        return smp[0].copy(), (smp[-1].copy() if self.continues else None)

    def _residual(self, st: Is2State, u, v_com, tension):
        """(residual, SM1's state at δt or None, at ΔT2 or None): the velocity error at
        the end of ΔT2 and the sideslip (scaled by 10) of SM1 flown from ``st`` with
        controls ``u``."""
        every = self.n_step if self.n_step <= self.n_settle else 0
        f, smp = self.end_values(st.xh, u, tension, every)
        if not np.all(np.isfinite(f)):
            return f, None, None
        x_dt, x_end = self._kept(f, smp, every)
        return f - np.array([*v_com, 0.0]), x_dt, x_end

    def _jacobian(self, st: Is2State, u, r, v_com, tension) -> np.ndarray:
        jac = np.empty((4, 4))
        for j in range(4):
            uj = u.copy()
            uj[j] += _FD
            jac[:, j] = (self._residual(st, uj, v_com, tension)[0] - r) / _FD
        return jac

    def _converged(self, r: np.ndarray) -> bool:
        return bool(np.all(np.isfinite(r)) and np.max(np.abs(r[:3])) < self.opt.tol_is2
                    and abs(r[3]) < 1e-3)

    @staticmethod
    def carried_jacobian(st: Is2State) -> np.ndarray | None:
        """The last solve's Jacobian at this state's attitude (:func:`_turned`), with the
        prior's fresh column (turned from the prior's attitude) in place of its own."""
        if st.jac is None:
            return None
        jac = (np.array(st.jac, float) if st.jac_euler is None
               else _turned(st.jac, st.xh[6:9], st.jac_euler))
        pr = st.prior
        if pr is not None and pr.col is not None and np.all(np.isfinite(pr.col)):
            jac[:, pr.column] = _turned(pr.col[:, None], st.xh[6:9], pr.xh[6:9])[:, 0]
        return jac

    @staticmethod
    def _newton_step(jac: np.ndarray, r: np.ndarray) -> np.ndarray:
        """−J⁻¹ r, its largest entry limited to 0.05 rad."""
        try:
            du = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            du = np.linalg.lstsq(jac, -r, rcond=None)[0]
        big = np.max(np.abs(du))
        if big > 0.05:
            du *= 0.05 / big
        return du

    def first_flight(self, st: Is2State, v_com, tension) -> Is2First:
        """The solve's first integration. With a prior and a Jacobian, at a Newton step from
        the prior's controls on the residual predicted with ``v_com`` (which may be a
        guess: it only chooses where to fly); else at the last controls. Pure (it may run
        in the worker thread)."""
        jac = self.carried_jacobian(st)
        pr, f_pred = st.prior, None
        if pr is None or jac is None or not np.all(np.isfinite(pr.f)):
            u = st.uh.copy()
        else:
            f_pred = self.predicted_end_values(st, tension)
            u = pr.u + self._newton_step(jac, f_pred - np.array([*v_com, 0.0]))
        every = self.n_step if self.n_step <= self.n_settle else 0
        f, smp = self.end_values(st.xh, u, tension, every)
        x_dt, x_end = self._kept(f, smp, every)
        return Is2First(u=u, f=f, x_dt=x_dt, f_pred=f_pred, jac=jac, x_end=x_end)

    def _start(self, st: Is2State, v_com, tension, first: Is2First | None):
        """(u, residual, state at δt, at ΔT2, Jacobian, evals) after the first integration
        (:meth:`first_flight`, or the one given, flown from ``st`` with ``tension``). With
        a prediction, the Jacobian is Broyden-updated on (prediction, integration); with
        no Jacobian, one is built."""
        first = first if first is not None else self.first_flight(st, v_com, tension)
        u, jac = first.u, first.jac
        r = first.f - np.array([*v_com, 0.0])
        if jac is None:
            return u, r, first.x_dt, first.x_end, self._jacobian(st, u, r, v_com, tension), 5
        if first.f_pred is not None and st.prior is not None and np.all(np.isfinite(r)):
            du = u - st.prior.u
            if du @ du > 0.0:
                jac = jac + np.outer(first.f - first.f_pred - jac @ du, du) / (du @ du)
        return u, r, first.x_dt, first.x_end, jac, 1

    def step(self, st: Is2State, v_com: np.ndarray, tension: np.ndarray,
             first: Is2First | None = None) -> Is2Step:
        """Solve for the controls from ``st``, then advance SM1 by δt (``first``: the first
        integration, flown already from ``st`` with ``tension``). Raises
        :class:`InverseError` if the Newton iteration does not converge."""
        opt = self.opt
        u, r, x_dt, x_end, jac, evals = self._start(st, v_com, tension, first)
        fresh = evals > 1
        for it in range(opt.max_iter_is2 + 1):  # (the last pass only tests the last update)
            if self._converged(r):
                break
            if it == opt.max_iter_is2:
                raise InverseError(f"IS2 did not converge at t = {st.t:.1f} s (residual "
                                   f"{np.abs(r).max():.2e} after {opt.max_iter_is2} "
                                   "iterations)", step="IS2", residual=float(np.abs(r).max()),
                                   hint="the commanded suspension-point velocity may need "
                                   "more than the controls give (check the margins), or a "
                                   "larger inverse.max_iter_is2 / settle_is2")
            du = self._newton_step(jac, r)
            rn, xn, xe = self._residual(st, u + du, v_com, tension)
            evals += 1
            if not np.all(np.isfinite(rn)) or np.linalg.norm(rn) > np.linalg.norm(r):
                if fresh:
                    du *= 0.5
                    rn, xn, xe = self._residual(st, u + du, v_com, tension)
                    evals += 1
                else:
                    jac = self._jacobian(st, u, r, v_com, tension)
                    evals += 4
                    fresh = True
                    continue
            jac = jac + np.outer(rn - r - jac @ du, du) / (du @ du)
            u, r, x_dt, x_end = u + du, rn, xn, xe
        if x_dt is None:
            x_end = None
            x_dt, _, fail = self.fly(st.xh, u, tension, self.n_step)
            if fail is not None:
                raise InverseError(f"IS2 at t = {st.t:.1f} s: SM1 diverged", step="IS2",
                                   hint="SM1 blew up with the controls found: the maneuver "
                                   "may demand more than the helicopter gives")
        return Is2Step(u=u, xh=x_dt, jac=jac, evals=evals, jac_euler=st.xh[6:9].copy(),
                       x_end=x_end)


# ----------------------------------------------------------------------- the loops

def _prepare(config: Config, maneuver: Maneuver):
    """Configuration for the maneuver, the initial trims, and the maneuver placed so that
    the sonar starts on it. Returns (config, maneuver, tow trim, helicopter trim, coupled
    state at t = 0).

    The trims are at the maneuver's start speed (``maneuver.speed``; a speed profile
    changes it later). With ``start_turn_radius`` the start is the steady turn of that
    radius (:func:`_prepare_turn`) instead of straight flight."""
    over: dict = {"flight": {"speed": maneuver.speed, "altitude": maneuver.altitude,
                             "heading": maneuver.heading}}
    if maneuver.cable_length is not None:
        over["cable"] = {"length": maneuver.cable_length}
    cfg = config.replace(**over)
    if maneuver.start_turn_radius is not None:
        cfg, tow, heli, xc = _prepare_turn(cfg, maneuver)
    else:
        tow = trim_tow(cfg, maneuver.speed, heading=maneuver.heading, depth=maneuver.depth)
        cfg = cfg.replace(sonar={"wing_incidence": tow.wing_incidence})
        heli = trim_helicopter(cfg, maneuver.speed, tow_force=tow.tension,
                               heading=maneuver.heading)
        xc = coupled_initial_state(cfg, tow, heli)
    lay = coupled_layout(cfg.cable.n_elements)
    if maneuver.depth is None:
        # the trim's depth, with the cable hung from the helicopter's suspension point
        maneuver = maneuver.with_depth(float(xc[lay.sonar_position][2]))
    # move everything horizontally so that the sonar is at the start of the path
    start = np.array([maneuver.start[0], maneuver.start[1]])
    xc = lay.translate(xc, start - xc[lay.sonar_position][:2])
    return cfg, maneuver, tow, heli, xc


def _prepare_turn(cfg: Config, maneuver: Maneuver):
    """The start in the steady turn of ``maneuver.start_turn_radius`` (signed: positive
    right) at the start speed: :func:`helitow.turn_trim.trim_turn` (SM2, then SM1 with the
    tension, the wing incidence holding the maneuver's depth if it gives one) and its
    coupled state with the sonar at the start on the start heading. Returns (config with
    the trim's wing incidence, the SM2 turn trim, the SM1 turn trim, coupled state)."""
    from .turn_trim import trim_turn

    r = float(maneuver.start_turn_radius)  # type: ignore[arg-type]
    trim = trim_turn(cfg, maneuver.speed, abs(r), direction=1 if r > 0 else -1,
                     depth=maneuver.depth)
    cfg = cfg.replace(sonar={"wing_incidence": trim.tow.wing_incidence})
    xc = trim.coupled_state(maneuver.start, maneuver.heading)
    return cfg, trim.tow, trim.heli, xc


def _initial_hook_velocity(maneuver: Maneuver, tow) -> np.ndarray:
    """IS1's warm start (the suspension point's horizontal velocity at t = 0 [m/s]): the
    start speed along the start heading, or in a start turn the turn trim's hook velocity
    (gauged flying north) turned to the heading."""
    c, s = math.cos(maneuver.heading), math.sin(maneuver.heading)
    if maneuver.start_turn_radius is None:
        return np.array([c, s]) * maneuver.speed
    vx, vy = tow.hook_velocity[:2]
    return np.array([c * vx - s * vy, s * vx + c * vy])


@dataclass
class _Gains:
    """The loop gains in force (zero where a loop is switched off)."""

    guidance: float
    attitude: np.ndarray
    position: np.ndarray

    @classmethod
    def of(cls, opt) -> _Gains:
        return cls(guidance=opt.guidance_gain if opt.guidance else 0.0,
                   attitude=np.asarray(opt.attitude_gains) if opt.attitude_feedback
                   else np.zeros(3),
                   position=np.asarray(opt.position_gains) if opt.position_feedback
                   else np.zeros(3))


_RECORDED = ("t", "sonar", "sonar_des", "hook", "hook_des", "controls", "controls_is2", "euler",
             "euler_ref", "tension", "power", "x", "gust", "is1_iter", "is2_evals", "sonar_is1",
             "cable_length", "wing_incidence")


class InverseSimulator:
    """The inverse simulation of ``maneuver`` (the desired sonar path), one step δt at a
    time, the way SciPy's ``OdeSolver`` is built: :meth:`step` advances, ``status`` is
    ``"running"``, ``"finished"``, ``"failed"`` or ``"interrupted"``, ``message`` says why,
    :meth:`result` gives the :class:`InverseResult` so far.

    ``turbulence``: None/"none", "light", "moderate" or "severe" (Dryden, acting on the
    helicopter in the coupled forward simulation only); ``seed`` its random seed;
    ``duration`` [s] cuts the maneuver short. Construction trims the system (the tow, then
    the helicopter with its tension) and places it on the path; it raises
    :class:`TrimError` or :class:`ConfigError` if that cannot be done."""

    def __init__(self, config: Config, maneuver: Maneuver, *, turbulence: str | None = None,
                 seed: int = 0, duration: float | None = None):
        self._t_wall = time.perf_counter()
        self.opt = opt = config.inverse
        cfg, man, tow, heli, xc = _prepare(config, maneuver)
        self.config, self.maneuver, self.tow, self.heli = cfg, man, tow, heli
        self.t_end = man.duration if duration is None else min(duration, man.duration)
        self.n_steps = int(round(self.t_end / opt.dt))
        self.depth_control = opt.depth_control
        self.winch = opt.depth_control == "winch"
        n_el = winch_elements(cfg) if self.winch else cfg.cable.n_elements
        self.layout: StateLayout = coupled_layout(n_el)
        self.model = coupled_model(cfg)
        # the step stable at the largest speed of the maneuver's speed profile
        self.dt_coupled = (coupled_step(cfg, opt.dt, man.max_speed, winch=True) if self.winch
                           else coupled_step(cfg, opt.dt, man.max_speed))
        if self.winch:  # the parked nodes at the suspension point, moving with it
            v0 = man.speed * np.array([math.cos(man.heading), math.sin(man.heading), 0.0])
            xc = embed_winch(xc, cfg.cable.n_elements, n_el, self._hook_of(xc), v0,
                             front=len(_HELI))
        check_step(cfg, self.dt_coupled, man.max_speed)
        self.is1: Is1 | Is1Rhgn | Is1Depth = (is1_solver(cfg, man) if opt.depth_control == "none"
                                              else Is1Depth(cfg, man))
        self.is2 = Is2(cfg, heli.period)
        self.gains = _Gains.of(opt)
        self.steps_coupled = int(round(opt.dt / self.dt_coupled))
        if self.steps_coupled % opt.feedback_substeps:
            raise ConfigError(f"inverse.feedback_substeps = {opt.feedback_substeps} must divide "
                              f"the {self.steps_coupled} coupled steps of an inverse step")
        self.turbulence, self.seed = turbulence, seed
        self._gusts = self._gust_series(turbulence, seed)
        self._init_states(xc)
        # the desired sonar position at each step's time t_k = k δt (sampled once)
        self._sonar_des = man.sample(np.arange(self.n_steps + 1) * opt.dt)[0]
        self.failure: dict | None = None
        self.status = "running" if self.n_steps > 0 else "finished"
        self.message = "" if self.n_steps > 0 else "completed"
        self.profile = {"setup_s": time.perf_counter() - self._t_wall, "is1_s": 0.0,
                        "is2_s": 0.0, "coupled_s": 0.0}
        # IS1 in its own thread when nothing of the coupled model enters it (no sonar
        # guidance): the same steps from the same states, so the same answers to the bit
        self._is1_feed: _Is1Feed | None = None
        if (opt.is1_thread and self.n_steps > 0
                and not opt.sonar_guidance_on):
            self.profile["is1_wait_s"] = 0.0
            self._is1_feed = _Is1Feed(self.is1, self.is1_state, self.n_steps + self.lead,
                                      opt.dt, opt.is1_queue, self.profile)
            weakref.finalize(self, self._is1_feed.stop)
        self._rec: dict[str, list] = {k: [] for k in _RECORDED}
        self._record(self.is2_state.uh.copy(), np.zeros(3), 0, 0)

    def _gust_series(self, turbulence: str | None, seed: int) -> np.ndarray | None:
        if turbulence in (None, "none"):
            return None
        from .turbulence import Dryden

        man = self.maneuver
        dry = Dryden(turbulence, altitude=man.altitude, airspeed=man.speed, dt=self.dt_coupled,
                     seed=seed, heading=man.heading)
        return dry.series(int(math.ceil(self.t_end / self.dt_coupled)) + self.steps_coupled)

    def _init_states(self, xc: np.ndarray) -> None:
        man, lay, opt = self.maneuver, self.layout, self.opt
        h0 = _initial_hook_velocity(man, self.tow)
        rj0 = self.hook(xc)
        self.t, self.k = 0.0, 0
        self.x = xc.copy()  # the coupled model's state
        # IS1 runs ahead of IS2 by the IS2 settling time (is1_preview)
        self.lead = int(round(opt.settle_is2 / opt.dt)) if opt.is1_preview else 0
        self.is1_state = Is1State(t=0.0, xs=xc[lay.sm2].copy(), rj=rj0.copy(), u=h0.copy())
        # the depth actuators as flown: the wing incidence [rad] and the cable length [m]
        self._wing, self._length = self.config.sonar.wing_incidence, self.config.cable.length
        self._n_active = self.config.cable.n_elements
        if isinstance(self.is1, Is1Depth):
            self.is1_state.act = self.is1.initial_act(rj0)
        self._queue: list[Is1Step] = []
        self._ahead: Future | None = None  # the next step's Is2Prior, being flown
        self._ahead_column = 0  # the Jacobian column the next fresh one is
        self.is2_state = Is2State(t=0.0, xh=xc[lay.heli].copy(), uh=self.heli.controls.copy())
        self._hook_des = rj0.copy()  # r_J,des(t) from IS1
        self._xs_is1 = xc[lay.sm2].copy()  # IS1's SM2 state at t
        self._euler_ref = xc[lay.heli_attitude].copy()
        self._tension = np.asarray(self.tow.tension, float)
        self._power = np.array([self.heli.power_mr, self.heli.power_tr])

    def hook(self, x: np.ndarray) -> np.ndarray:
        """The suspension point (NED [m]) of a coupled state."""
        return self.model.suspension_point(np.ascontiguousarray(x[self.layout.heli]))[0]

    def _hook_of(self, x: np.ndarray) -> np.ndarray:
        return self.model.suspension_point(np.ascontiguousarray(x[:len(_HELI)]))[0]

    # ------------------------------------------------------------------- one step
    def step(self) -> None:
        """Advance one inverse step δt: IS1 (ahead), guidance, IS2, feedback and the
        coupled model. A numerical failure sets ``status = "failed"`` with the message."""
        if self.status != "running":
            raise RuntimeError(f"InverseSimulator.step: the run is {self.status}")
        try:
            self._advance()
        except InverseError as e:
            self._fail(str(e), e.step, e.residual, e.hint)
            return
        except SimulationError as e:
            self._fail(str(e), "coupled", None, "the coupled model diverged: a smaller "
                       "inverse.dt, or the maneuver is beyond what the loops can fly")
            return
        if self.k >= self.n_steps:
            self.status, self.message = "finished", "completed"
        if self.status != "running" and self._is1_feed is not None:
            self._is1_feed.stop()

    def _advance(self) -> None:
        opt, lay = self.opt, self.layout
        # 0. IS2's first integration, in the worker while IS1 runs (with the preview)
        # (queued after the prior, which the worker may still be flying: no wait for it)
        tick = time.perf_counter()
        st2 = self._blended_is2_state()
        first = self._first_flight(st2, self._ahead)
        self.profile["is2_s"] += time.perf_counter() - tick
        # 1. IS1, up to t_k + ΔT2 (with the sonar guidance on the coupled sonar at t_k;
        #    without it, from IS1's own thread, which runs ahead)
        tick = time.perf_counter()
        if self._is1_feed is not None:
            while len(self._queue) <= self.lead:
                s1, self.is1_state = self._is1_feed.take()
                self._queue.append(s1)
            self.profile["is1_wait_s"] += time.perf_counter() - tick
        else:
            e_son = self._sonar_des[:2, self.k] - self.x[lay.sonar_position][:2]
            while len(self._queue) <= self.lead:
                s1 = self.is1.step(self.is1_state, e_son)
                self._queue.append(s1)
                self.is1_state = s1.next_state(opt.dt)
            self.profile["is1_s"] += time.perf_counter() - tick
        now, ahead = self._queue[0], self._queue[self.lead]
        tension = self._tensions(0)  # (the first flight's: the refill only appended)
        # 2. guidance: the velocity J must have at t_k + ΔT2, corrected by the position error
        #    of the coupled model's J at t_k
        v_com = self._v_com(ahead.u, now.plan[1][0], ahead.plan[2][0][2])
        # 3. IS2 with the IS1 tensions over ΔT2, from its own state pulled toward the
        #    coupled model's
        tick = time.perf_counter()
        if self._ahead is not None:
            st2.prior = wait(self._ahead)  # (the worker flew it before the first flight)
        s2 = self.is2.step(st2, v_com, tension, None if first is None else wait(first))
        refs = self._attitude_references(st2.xh, s2.u, tension)
        self._ahead = self._fly_ahead(s2, tension)
        self.profile["is2_s"] += time.perf_counter() - tick
        # 4.-5. feedback on the coupled state, and the coupled model flies the step
        tick = time.perf_counter()
        u_rec, x, aux = self._fly(s2.u, refs, now.plan)
        self.profile["coupled_s"] += time.perf_counter() - tick
        self._queue.pop(0)
        self.k += 1
        self.t = self.k * opt.dt
        self.x = x
        self._tension, self._power = aux[-1, :3], aux[-1, 6:8]
        self._euler_ref = s2.xh[_HELI.heli_attitude].copy()
        self._hook_des, self._xs_is1 = now.rj, now.xs
        if self.depth_control == "wing":
            self._wing = _wing_of(now)
        self.is2_state = s2.next_state(self.t)
        gust = (np.zeros(3) if self._gusts is None
                else self._gusts[:, self.k * self.steps_coupled - 1])
        self._record(u_rec, gust, now.iterations, s2.evals)

    def _v_com(self, u_ahead, rj_des: np.ndarray, vz_plan: float) -> np.ndarray:
        """v_com (eq. 4): IS1's velocity of J at t_k + ΔT2 (``u_ahead``, the plan's vertical
        one ``vz_plan`` with depth control by altitude), plus K_G (r_J,des(t_k) − r_J)."""
        vz = float(vz_plan) if self.depth_control == "altitude" else 0.0
        return np.array([*u_ahead, vz]) + self.gains.guidance * (rj_des - self.hook(self.x))

    def _tensions(self, offset: int) -> np.ndarray:
        """IS2's load over ΔT2 from t_{k+offset}, one row per δt (:attr:`Is2.n_seg`): the
        IS1 tension of each of its δt (``is2_tension = "preview"``: the queued steps'; past
        the queue's end, its last one's) or of its first throughout ("held")."""
        q, n = self._queue, self.is2.n_seg
        if self.opt.is2_tension == "held":
            return np.array([q[min(offset, len(q) - 1)].tension] * n, float)
        return np.array([q[min(offset + i, len(q) - 1)].tension for i in range(n)], float)

    def _first_flight(self, st2: Is2State, prior: Future | None) -> Future | None:
        """IS2's first integration (:meth:`Is2.first_flight`) submitted to the worker
        before IS1 runs, when the step's tensions are queued already (by the preview: the
        queue's first n_seg steps, which IS1's refill leaves as they are) and a prior is
        being flown: v_com guessed with IS1's warm
        start (J's planned velocity at t_k + ΔT2, which IS1 mostly keeps) in place of its
        answer. The worker takes the prior when it comes to it: it flies its tasks in
        turn, the prior first, so the main thread need not wait for the prior before
        IS1."""
        if prior is None or len(self._queue) < self.is2.n_seg or self.lead < 1:
            return None
        now, last = self._queue[0], self._queue[-1]
        v_guess = self._v_com(self.is1_state.u, now.plan[1][0], last.plan[2][1][2])
        return submit(_first_after, self.is2, st2, prior, v_guess, self._tensions(0))

    def _fly_ahead(self, s2: Is2Step, tension: np.ndarray) -> Future | None:
        """The next step's :class:`Is2Prior`, made in the background while the coupled
        model and IS1 run, loaded by the next step's tensions (queued by the preview;
        without it, this step's): the flight that found ``s2.u`` (with this step's
        ``tension``) continued by δt (:meth:`Is2.continued_prior`) where it kept its state
        at ΔT2 and the two schedules overlap, else flown from ``s2.xh``. After a step that
        needed a Newton iteration, the prior also brings a fresh Jacobian column, the
        columns taken in turn."""
        if not self.opt.is2_ahead:
            return None
        column = -1
        if s2.evals > 1:
            column, self._ahead_column = self._ahead_column, (self._ahead_column + 1) % 4
        nxt = self._tensions(1)
        if s2.x_end is not None and np.array_equal(nxt[:-1], tension[1:]):
            return submit(self.is2.continued_prior, s2, nxt, column)
        return submit(self.is2.predict, s2.xh, s2.u, nxt, column)

    def _fail(self, detail: str, step: str, residual: float | None, hint: str) -> None:
        self.status, self.message = "failed", f"stopped at t = {self.t:.1f} s: {detail}"
        self.failure = {"t_s": self.t, "step": step, "residual": residual, "hint": hint,
                        "detail": detail}

    def _blended_is2_state(self) -> Is2State:
        """IS2's state with its rigid-body part pulled ``is2_blend`` toward the coupled
        model's (0: the seed's open-loop SM1)."""
        st, b = self.is2_state, self.opt.is2_blend
        if b <= 0.0:
            return st
        rigid, psi = _HELI.span("heli.u_b", 12), _HELI.index("heli.psi")
        xh = st.xh.copy()
        xc = self.x[self.layout.heli]
        xh[rigid] += b * (xc[rigid] - xh[rigid])
        xh[psi] = st.xh[psi] + b * wrap_pi(xc[psi] - st.xh[psi])
        self.is2_state = dataclasses.replace(st, xh=xh)
        return self.is2_state

    def _attitude_references(self, xh0: np.ndarray, u: np.ndarray, tension) -> np.ndarray:
        """SM1's states along the step at each feedback sub-step (the attitude references),
        loaded by the first δt's tension (``tension``'s first row)."""
        nsub = self.opt.feedback_substeps
        if nsub == 1:
            return xh0[None, :]
        n = self.is2.n_step
        _, smp, _ = self.is2.fly(xh0, u, np.atleast_2d(tension)[0], n, n // nsub)
        refs = np.vstack([xh0[None, :], smp])
        psi = _HELI.index("heli.psi")
        refs[:, psi] = np.unwrap(refs[:, psi])
        return refs

    def _feedback(self, x: np.ndarray, ref: np.ndarray, r_ref: np.ndarray) -> np.ndarray:
        """Δu_Φ + Δu_r (seed §3.4) on the coupled state ``x``."""
        att = self.layout.heli_attitude
        d_att = ref[_HELI.heli_attitude] - x[att]
        d_att[2] = wrap_pi(d_att[2])
        kphi, kpos = self.gains.attitude, self.gains.position
        du = np.zeros(4)
        du[1] += kphi[0] * d_att[0]  # roll error -> lateral cyclic (right)
        du[2] += -kphi[1] * d_att[1]  # nose-up error -> aft cyclic
        du[3] += -kphi[2] * d_att[2]  # nose-right error -> less tail-rotor thrust
        e_b = dcm_body_to_ned(*x[att]).T @ (r_ref - self.hook(x))
        du[2] += kpos[0] * e_b[0]  # desired ahead -> disc forward
        du[1] += kpos[1] * e_b[1]  # desired right -> disc right
        du[0] += -kpos[2] * e_b[2]  # desired below (z down) -> less collective
        return du

    def _fly(self, uh: np.ndarray, refs: np.ndarray, plan):
        """The coupled model over δt in ``feedback_substeps`` pieces, the feedback
        recomputed at each. Returns (controls applied first, state, aux of the last)."""
        opt, nsub = self.opt, self.opt.feedback_substeps
        spc = self.steps_coupled // nsub
        tau, pos_plan = plan[0], plan[1]
        x, u_first, aux = self.x, uh, None
        now = self._queue[0]
        wing = _wing_of(now) if self.depth_control == "wing" else None
        for j in range(nsub):
            tj = j * opt.dt / nsub
            r_ref = np.array([np.interp(tj, tau, pos_plan[:, i]) for i in range(3)])
            u_app = uh + self._feedback(x, refs[j], r_ref)
            if j == 0:
                u_first = u_app
            g = None
            if self._gusts is not None:
                k0 = self.k * self.steps_coupled + j * spc
                g = self._gusts[:, k0:k0 + spc].T
            if self.winch:
                x, aux = self._fly_winch(x, u_app, self.t + tj, spc, g)
                continue
            kw = {} if wing is None else {"wing_incidence": wing}
            x, _, aux = simulate_coupled(self.config, x, u_app, opt.dt / nsub, t0=self.t + tj,
                                         dt=self.dt_coupled, gusts=g, sample_every=spc, **kw)
        return u_first, x, aux

    def _fly_winch(self, x: np.ndarray, u: np.ndarray, t0: float, n: int, gusts):
        """The coupled model with the winch over n RK4 steps from t0, paying out at the
        rate IS1 planned for this step (linear over δt), from the length and active
        elements the last run ended with. Returns (state, outputs)."""
        cfg, now = self.config, self._queue[0]
        if now.depth_command is None:
            raise InverseError(f"IS1 at t = {now.t:.1f} s gave no pay-out rate", step="IS1")
        sched = _core.Schedule(np.array([now.t, now.t + self.opt.dt]),
                               np.asarray(now.depth_command[:2], float), "winch pay-out rate")
        env = cfg.environment
        g = np.zeros((1, 3)) if gusts is None else np.ascontiguousarray(gusts, dtype=float)
        inputs = _core.CoupledInputs(np.ascontiguousarray(u, dtype=float), g,
                                     np.asarray(env.current, float), np.asarray(env.wind, float),
                                     cfg.sonar.wing_incidence)
        run = self.model.simulate(np.ascontiguousarray(x), _core.Steps(self.dt_coupled, n, n, t0),
                                  inputs, length_rate=sched, length_start=self._length,
                                  n_active=self._n_active)
        if run.failure is not None:
            f = run.failure
            raise SimulationError(f"coupled simulation (winch) diverged at t = {f.t:.3f} s: "
                                  f"{f.block} state '{f.state}' (index {f.index}) became "
                                  "non-finite", t=f.t, block=f.block, state=f.state,
                                  index=f.index)
        aux = run.outputs
        self._length, self._n_active = float(aux[-1, 8]), int(round(aux[-1, 9]))
        return run.x_final, aux

    # ------------------------------------------------------------------ outputs
    def _record(self, u_applied, gust, is1_iter: int, is2_evals: int) -> None:
        lay, x = self.layout, self.x
        row = {"t": self.t, "sonar": x[lay.sonar_position].copy(),
               "sonar_des": self._sonar_des[:, self.k].copy(), "hook": self.hook(x),
               "hook_des": self._hook_des.copy(), "controls": np.array(u_applied, copy=True),
               "controls_is2": self.is2_state.uh.copy(), "euler": x[lay.heli_attitude].copy(),
               "euler_ref": self._euler_ref.copy(), "tension": self._tension.copy(),
               "power": self._power.copy(), "x": x.copy(), "gust": gust,
               "is1_iter": is1_iter, "is2_evals": is2_evals,
               "sonar_is1": self._xs_is1[sm2_layout(lay.n_elements).sonar_position].copy(),
               "cable_length": self._length, "wing_incidence": self._wing}
        for k, v in row.items():
            self._rec[k].append(v)

    def interrupt(self) -> None:
        """Mark the run interrupted (Ctrl-C); :meth:`result` then gives what was done."""
        self.status, self.message = "interrupted", f"interrupted at t = {self.t:.1f} s (Ctrl-C)"
        if self._is1_feed is not None:
            self._is1_feed.stop()

    def run(self, callback: Callable[[float, float], None] | None = None) -> InverseResult:
        """Step until the run finishes or fails; ``callback(t, t_end)`` after each step.
        Ctrl-C marks the run interrupted and re-raises :class:`KeyboardInterrupt` with the
        partial result as ``.result``."""
        try:
            while self.status == "running":
                self.step()
                if callback is not None and self.status != "failed":
                    callback(self.t, self.t_end)
        except KeyboardInterrupt:
            self.interrupt()
            err = KeyboardInterrupt(self.message)
            err.result = self.result()  # type: ignore[attr-defined]
            raise err from None
        return self.result()

    def result(self) -> InverseResult:
        """The result so far (``success`` only once the run has finished)."""
        rec = self._rec
        arrays = {k: np.asarray(v, dtype=float).T for k, v in rec.items() if k != "t"}
        for k in ("is1_iter", "is2_evals", "cable_length", "wing_incidence"):
            arrays[k] = arrays[k][None, :]
        cfg, man, tow, heli = self.config, self.maneuver, self.tow, self.heli
        xyz = ("x_e", "y_e", "z_e")
        ctl = ("theta0_mr", "a1s", "b1s", "theta0_tr")
        labels = {
            "sonar": xyz, "sonar_des": xyz, "hook": xyz, "hook_des": xyz, "sonar_is1": xyz,
            "controls": ctl, "controls_is2": ctl,
            "euler": ("phi", "theta", "psi"), "euler_ref": ("phi", "theta", "psi"),
            "tension": ("fx_e", "fy_e", "fz_e"), "power": ("main_rotor", "tail_rotor"),
            "x": self.layout.names, "gust": ("u_e", "v_e", "w_e"),
            "is1_iter": ("is1_iterations",), "is2_evals": ("is2_integrations",),
            "cable_length": ("cable_length_m",), "wing_incidence": ("wing_incidence_rad",),
        }
        meta = {
            "version": _core.__version__, "config": cfg.to_dict(), "maneuver": man.to_dict(),
            "seed": self.seed, "turbulence": self.turbulence or "none",
            "wall_s": time.perf_counter() - self._t_wall, "maneuver_duration": man.duration,
            "dt_coupled": self.dt_coupled,
            "trim": {"tow_tension": list(map(float, tow.tension)),
                     "sonar_depth": tow.sonar_depth,
                     "controls": list(map(float, heli.controls))},
            "profile": dict(self.profile),
            "status": self.status,
            "failure": self.failure,
        }
        done = self.status == "finished"
        return InverseResult(np.asarray(rec["t"], float), arrays, labels, success=done,
                             message=self.message or "running", metadata=meta)


class _Is1Feed:
    """IS1's steps made in a thread of their own, up to ``ahead`` steps before the inverse
    step that takes them: IS1 is a chain of its own (each step from the last one's state
    alone, without the sonar guidance), so it can run ahead while the main thread and
    the worker fly IS2 and the coupled model, the operating system giving each thread the
    cores in turn. ``n`` steps in all; a step's failure is raised when its step is taken,
    as it would have been in the loop. The thread ends after the last step, when
    :meth:`stop` is called (the run ended, or the simulator was collected), or when the
    main thread has ended (interpreter exit)."""

    def __init__(self, is1, state: Is1State, n: int, dt: float, ahead: int, profile: dict):
        self._queue: queue.Queue = queue.Queue(maxsize=ahead)
        self._stop = threading.Event()
        self._thread = threading.Thread(
            target=_is1_producer, args=(is1, state, n, dt, self._queue, self._stop, profile),
            name="helitow-is1", daemon=False)
        self._thread.start()

    def take(self) -> tuple[Is1Step, Is1State]:
        """The next (step, state after it), waiting for it (Ctrl-C held back meanwhile, as
        for the worker: at most one IS1 step); the step's failure raised."""
        with interrupts_deferred():
            item = self._queue.get()
        if isinstance(item, BaseException):
            raise item
        return item

    def stop(self) -> None:
        self._stop.set()


def _is1_producer(is1, st: Is1State, n: int, dt: float, out: queue.Queue,
                  stop: threading.Event, profile: dict) -> None:
    """:class:`_Is1Feed`'s thread: n IS1 steps from ``st`` into ``out``, their time in
    ``profile["is1_s"]``; the first failure put in place of its step, then the end."""
    main = threading.main_thread()

    def running() -> bool:
        return not stop.is_set() and main.is_alive()

    def put(item) -> bool:
        while running():
            try:
                out.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    for _ in range(n):
        if not running():
            return
        tick = time.perf_counter()
        try:
            s1 = is1.step(st, None)
            st = s1.next_state(dt)
        except BaseException as e:  # (raised in the main thread when its step is taken)
            put(e)
            return
        profile["is1_s"] += time.perf_counter() - tick
        if not put((s1, st)):
            return


def _first_after(is2: Is2, st2: Is2State, prior: Future, v_guess, tension) -> Is2First:
    """:meth:`Is2.first_flight` from ``st2`` with the prior of ``prior``: run in the worker
    after the task that flies that prior (one thread, its tasks in turn), so it is done."""
    return is2.first_flight(dataclasses.replace(st2, prior=prior.result()), v_guess, tension)


def _wing_of(step: Is1Step) -> float:
    """The wing incidence [rad] an IS1 step with depth control by wing holds over δt."""
    if step.depth_command is None:
        raise InverseError(f"IS1 at t = {step.t:.1f} s gave no wing incidence", step="IS1")
    return float(step.depth_command[0])


def inverse_simulate(config: Config, maneuver: Maneuver, *, turbulence: str | None = None,
                     seed: int = 0, callback: Callable[[float, float], None] | None = None,
                     duration: float | None = None) -> InverseResult:
    """Inverse simulation of ``maneuver`` (the desired sonar path) for the configuration:
    an :class:`InverseSimulator` run to its end.

    ``turbulence``: None/"none", "light", "moderate" or "severe"; ``seed`` its random seed;
    ``callback(t, t_end)`` after each step. ``duration`` [s] cuts the maneuver short.

    Returns an :class:`InverseResult` (``success``/``message`` say how it ended). A step
    that does not converge, a coupled run that diverges, or Ctrl-C end the run early with
    ``success = False`` and the partial result (Ctrl-C re-raises after it is built, as
    :class:`KeyboardInterrupt` with ``.result``).
    """
    sim = InverseSimulator(config, maneuver, turbulence=turbulence, seed=seed,
                           duration=duration)
    return sim.run(callback)

