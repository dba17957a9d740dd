"""IS1 by receding-horizon Gauss-Newton (helitow.is1, ``[inverse] is1_method = "rhgn"``):
it converges at low speed where the seed's kinematic update diverges (issue 10), and a
failure is reported as a numerical one. Short cases (the first 20 s of a 5 m/s turn)."""

import math

import helitow
import numpy as np
import pytest
from helitow import is1, maneuvers
from helitow.inverse import InverseError, Is1State, inverse_simulate, is1_solver
from helitow.tow import stable_step

SPEED, RADIUS, DURATION = 5.0, 250.0, 20.0  # the seed stops at t = 16.2 s here


def _is1_alone(cfg, man, duration, with_u=False, offset=(0.0, 0.0)):
    """IS1 alone (the method of ``[inverse] is1_method``) on SM2 from the tow trim, the
    sonar placed on the path: the sonar's horizontal error [m] at each δt (raises
    InverseError where IS1 fails)."""
    tow = helitow.trim_tow(cfg, man.speed)
    man = man.with_depth(tow.sonar_depth)
    cfg = cfg.replace(sonar={"wing_incidence": tow.wing_incidence})
    lay = helitow.sm2_layout(cfg.cable.n_elements)
    shift = np.array([*man.start]) - tow.state[lay.sonar_position][:2] + np.array(offset)
    rj = tow.nodes[0].copy()
    rj[:2] += shift
    st = Is1State(t=0.0, xs=lay.translate(tow.state, shift), rj=rj,
                  u=np.array([man.speed, 0.0]))
    solver = is1_solver(cfg, man)
    err, us = [], []
    for _ in range(int(round(duration / cfg.inverse.dt))):
        out = solver.step(st)
        st = out.next_state(cfg.inverse.dt)
        des, _, _ = man.sample(st.t)
        err.append(np.hypot(*(out.xs[lay.sonar_position][:2] - des[:2])))
        us.append(out.u)
    return (np.array(err), np.array(us)) if with_u else np.array(err)


@pytest.fixture(scope="module")
def turn():
    return maneuvers.turn90(speed=SPEED, radius=RADIUS)


def test_rhgn_is1_alone_converges_at_low_speed_where_the_seed_diverges(cfg, turn):
    with pytest.raises(InverseError, match="IS1 did not converge"):
        _is1_alone(cfg.replace(inverse={"is1_method": "seed"}), turn, DURATION)
    e = _is1_alone(cfg.replace(inverse={"is1_method": "rhgn"}), turn, DURATION)
    assert len(e) == int(round(DURATION / cfg.inverse.dt))
    assert e.max() < 0.3, e.max()


def test_rhgn_inverse_simulation_passes_the_seed_failure_point(cfg, turn):
    """The whole loop (IS1, IS2, feedback, coupled model) past the seed's stop."""
    seed = inverse_simulate(cfg.replace(inverse={"is1_method": "seed"}), turn,
                            duration=DURATION)
    assert not seed.success and "IS1 did not converge" in seed.message
    res = inverse_simulate(cfg.replace(inverse={"is1_method": "rhgn"}), turn,
                           duration=DURATION)
    assert res.success, res.message
    assert res.t[-1] == pytest.approx(DURATION)
    assert res.sonar_error.max() < 0.5, res.sonar_error.max()


def test_rhgn_failure_is_a_numerical_failure_with_a_hint(cfg, turn):
    """An unreachable tolerance in one iteration: the error names the step, the residual
    and what to try, and the run ends incomplete (not a physical verdict)."""
    bad = cfg.replace(inverse={"is1_method": "rhgn", "tol_is1": 1e-9, "max_iter_is1": 1})
    res = inverse_simulate(bad, turn, duration=1.0)
    assert not res.success
    assert "IS1 (rhgn) did not converge at t = 0.0 s" in res.message
    assert "worst predicted sonar error" in res.message
    s = res.summary()
    assert s["verdict"] == "unresolved" and s["failure"]["step"] == "IS1"
    assert s["failure"]["residual"] > 1e-9 and "is1_horizon_factor" in s["failure"]["hint"]


def test_rhgn_horizon_scales_with_the_tow_time_constant(cfg):
    opt = cfg.inverse
    h10, _, _ = is1.rhgn_horizon(opt, 240.0, 10.0)
    h5, _, _ = is1.rhgn_horizon(opt, 240.0, 5.0)
    h1, _, _ = is1.rhgn_horizon(opt, 240.0, 1.0)
    assert h10 >= opt.settle_is1 and h5 > h10
    assert h1 == pytest.approx(opt.is1_horizon_max)


# ------------------------------------------------ the batched predictions (issue 11)

def _tow_start(cfg, speed=10.0):
    tow = helitow.trim_tow(cfg, speed)
    return tow.state.copy(), tow.nodes[0].copy()


def test_a_batch_is_bit_identical_to_separate_predictions(cfg):
    """Sm2Model.simulate_batch: the same trajectories as simulate, run by run, whatever the
    number of rayon workers (the finite-difference sensitivity must not depend on them)."""
    import helitow._core as _core
    from helitow.tow import sm2_model

    model = sm2_model(cfg)
    x0, r0 = _tow_start(cfg)
    t = np.linspace(0.0, 3.0, 16)
    paths = []
    for k in range(5):
        v = np.tile([10.0, 0.4 * k - 0.8, 0.0], (t.size, 1))
        v[:, 1] += 0.3 * np.sin(t + k)
        pos = r0 + np.vstack([np.zeros(3), np.cumsum(0.5 * (v[1:] + v[:-1]) * 0.2, axis=0)])
        paths.append(_core.Path.hermite(t, pos, v))
    steps = _core.Steps(0.005, 600, 40, 0.0)
    inp = _core.Sm2Inputs(np.zeros(3), np.zeros(3), cfg.sonar.wing_incidence)
    alone = [model.simulate(x0, steps, p, inp) for p in paths]
    for threads in (0, 1, 2, 3):
        runs = model.simulate_batch(x0[None, :], steps, paths, inp, threads)
        assert len(runs) == len(paths)
        for a, b in zip(alone, runs, strict=True):
            assert np.array_equal(a.samples, b.samples) and np.array_equal(a.outputs, b.outputs)
            assert np.array_equal(a.x_final, b.x_final) and b.failure is None
    two = model.simulate_batch(np.vstack([x0, x0]), steps, paths[:2], inp)
    assert np.array_equal(two[1].samples, alone[1].samples)
    with pytest.raises(ValueError, match="x0 must have 1 or 5 rows"):
        model.simulate_batch(np.vstack([x0, x0]), steps, paths, inp)
    assert _core.parallel_threads(3) == 3 and _core.parallel_threads() >= 1


def test_the_truncated_sensitivity_is_the_full_finite_difference_one(cfg):
    """The perturbed predictions of the rhgn sensitivity start where their knot first moves
    the path (``simulate_batch(start_steps=...)``, the state from the unperturbed
    prediction): the Jacobian is that of full forward differences (every prediction from
    t), to rounding, its rows before each knot's support exactly zero; and a batch started
    at a sample of a run continues that run bit for bit."""
    import helitow._core as _core

    man = maneuvers.turn90(speed=8.0, radius=200.0, straight=2.0)
    tow = helitow.trim_tow(cfg, man.speed)
    man = man.with_depth(tow.sonar_depth)
    c = cfg.replace(sonar={"wing_incidence": tow.wing_incidence})
    mods = is1.is1_models(c, man.max_speed)
    hz = is1._Horizon(mods, 0.0, tow.state.copy(), tow.nodes[0].copy(), c, man, c.inverse,
                      is1.RhgnMemo(), None)
    rng = np.random.default_rng(3)
    pf = np.tile([man.speed, 0.0], hz.k + 1) + 0.3 * rng.standard_normal(hz.npar)
    y, smp, _ = hz.predict(pf)
    full = hz.jacobian(pf, y, hz.batch(hz.perturbed(pf), False))
    cut = hz.jacobian(pf, y, smp=smp)
    assert np.abs(full).max() > 0.1
    np.testing.assert_allclose(cut, full, rtol=0, atol=1e-9 * np.abs(full).max())
    for j in range(hz.npar):
        i0 = hz._first_change(j)
        assert i0 == (0 if j < 4 else (j // 2 - 1) * int(round(hz.knots[1] / c.inverse.dt)))
        assert not np.any(cut[:2 * i0, j]) and np.any(cut[2 * i0:, j])
    # the primitive: a run continued from sample i of another is its tail, bit for bit
    i = 17
    spd = int(round(c.inverse.dt / mods.dt))
    runs = mods.model.simulate_batch(np.vstack([hz.xs, smp[i - 1]]), hz.steps,
                                     [hz._path(pf)] * 2, mods.inputs, 2, mods.integrator,
                                     [0, i * spd])
    assert np.array_equal(runs[0].samples, smp)
    assert np.array_equal(runs[1].samples, smp[i:])
    assert np.array_equal(runs[1].x_final, runs[0].x_final)
    with pytest.raises(ValueError, match="start step"):
        mods.model.simulate_batch(hz.xs[None, :], hz.steps, [hz._path(pf)], mods.inputs, 1,
                                  mods.integrator, [10 ** 6])
    assert isinstance(runs[0], _core.Trajectory)


def test_the_imex_step_falls_with_speed_and_divides_dt(cfg):
    """IS1's IMEX step: the largest dividing δt below is1_imex_step and is1_imex_travel / V
    (the explicit part's stability limit falls like 1/V)."""
    opt = cfg.inverse
    steps = []
    for v in (3.0, 5.0, 8.0, 10.0, 14.0, 15.0, 20.0):
        h = is1.is1_models(cfg, v).dt
        k = opt.dt / h
        assert abs(k - round(k)) < 1e-9 and h <= opt.is1_imex_step + 1e-12
        assert v * h <= opt.is1_imex_travel + 1e-12
        # the largest such: one step fewer per δt would break a bound
        h_up = opt.dt / (round(k) - 1) if round(k) > 1 else math.inf
        assert h_up > min(opt.is1_imex_step, opt.is1_imex_travel / v)
        steps.append(h)
    assert steps == sorted(steps, reverse=True) and steps[0] > steps[-1]


def test_is1_sm2_step_is_below_the_stable_step_and_divides_dt(cfg):
    for n, top in ((6, 0.0), (6, 0.01), (24, 0.01), (6, 0.001)):
        c = cfg.replace(cable={"n_elements": n}, inverse={"is1_max_step": top})
        h = is1.is1_step_size(c, 10.0)
        stable = stable_step(c, 10.0)
        assert h < stable and h <= (top or c.simulation.dt) + 1e-15
        ratio = c.inverse.dt / h
        assert abs(ratio - round(ratio)) < 1e-9
        # the largest such step: one more step per δt would go below both limits
        assert c.inverse.dt / (round(ratio) - 1) > min(0.999 * stable, top or c.simulation.dt) \
            if ratio > 1.5 else True


def test_is1_jac_elements_must_divide_the_cable(cfg):
    from helitow.errors import ConfigError

    man = maneuvers.turn90(speed=10.0, radius=250.0)
    with pytest.raises(ConfigError, match="is1_jac_elements = 4"):
        is1_solver(cfg.replace(inverse={"is1_jac_elements": 4}), man)
    s = is1_solver(cfg.replace(cable={"n_elements": 12}, inverse={"is1_jac_elements": 6}), man)
    assert s.models.jac_stride == 2 and s.models.jac.n_states == 6 * 5 + 12


def test_is1_at_the_stable_step_agrees_with_a_fine_step(cfg):
    """RK4 convergence as the oracle: IS1's predictions at the largest stable step
    ([inverse] is1_max_step 0.01 s, bound by the stable step 8.8 ms at N = 6) fly the same
    suspension-point velocities and sonar as at 2 ms, far inside the IS1 tolerance."""
    man = maneuvers.turn90(speed=10.0, radius=150.0)
    fine = cfg.replace(inverse={"is1_max_step": 0.002})
    coarse = cfg.replace(inverse={"is1_max_step": 0.01})
    assert is1.is1_step_size(coarse, 10.0) > 4 * is1.is1_step_size(fine, 10.0)
    e_f, u_f = _is1_alone(fine, man, 3.0, with_u=True)
    e_c, u_c = _is1_alone(coarse, man, 3.0, with_u=True)
    assert np.max(np.abs(u_f - u_c)) * cfg.inverse.settle_is1 < 1e-3 * cfg.inverse.tol_is1
    assert np.max(np.abs(e_f - e_c)) < 1e-4


def test_a_coarse_sensitivity_converges_to_the_full_answer_within_tolerance(cfg):
    """Gauss-Newton with the sensitivity of a 6-element cable (is1_jac_elements) on the
    12-element model: the residual is the full model's, so the flown sonar agrees with the
    full-sensitivity one within a fraction of the IS1 tolerance (the predicted sonar change
    it converges on). The applied velocities differ more (up to 0.1 m/s in this transient:
    the iterations stop on different sides of the tolerance). The tow starts 1 m beside
    the path, so that IS1 has to iterate."""
    man = maneuvers.turn90(speed=10.0, radius=150.0)
    full = cfg.replace(cable={"n_elements": 12}, inverse={"is1_max_step": 0.01})
    coarse = full.replace(inverse={"is1_jac_elements": 6})
    e_f, u_f = _is1_alone(full, man, 3.0, with_u=True, offset=(0.0, 1.0))
    e_c, u_c = _is1_alone(coarse, man, 3.0, with_u=True, offset=(0.0, 1.0))
    assert np.max(np.abs(u_f[:, 1])) > 0.05  # IS1 steers J across toward the path
    assert np.max(np.abs(e_f - e_c)) < 0.25 * cfg.inverse.tol_is1, np.abs(e_f - e_c).max()
    assert not np.array_equal(u_f, u_c)  # the sensitivity did change


def test_is1_flown_ahead_gives_the_same_steps_to_the_bit(cfg, turn):
    """is1_ahead only moves the next step's warm-start prediction to the worker thread:
    the steps (controls, states, iterations) are identical to the bit with and without it,
    and a prediction flown from another state is not handed over."""
    runs = {a: _is1_alone(cfg.replace(inverse={"is1_ahead": a}), turn, 4.0, with_u=True)
            for a in (True, False)}
    assert np.array_equal(runs[True][0], runs[False][0])
    assert np.array_equal(runs[True][1], runs[False][1])
    tow = helitow.trim_tow(cfg, turn.speed)
    lay = helitow.sm2_layout(cfg.cable.n_elements)
    st = Is1State(t=0.0, xs=tow.state.copy(), rj=tow.nodes[0].copy(),
                  u=np.array([turn.speed, 0.0]))
    solver = is1_solver(cfg, turn)
    ahead = is1.Is1Ahead(solver.models, st, cfg, turn.with_depth(tow.sonar_depth),
                         cfg.inverse, None, st.u)
    pf = ahead._future.result()[0]
    assert ahead.take(0.0, st.xs, st.rj, pf) is not None  # its own start: handed over
    moved = lay.translate(st.xs, np.array([0.01, 0.0]))
    assert ahead.take(0.0, moved, st.rj, pf) is None
    assert ahead.take(0.1, st.xs, st.rj, pf) is None
    assert ahead.take(0.0, st.xs, st.rj, pf + 1e-9) is None
