"""IS2's step: the state it advances to is SM1 flown over dt with the controls it found
(taken from the last residual integration, not integrated again); the prior flown ahead
(its prediction exact on a linear residual, never accepted without an integration, the
same answers with or without the background thread); the carried Jacobian turning with
the heading as SM1 does; IS2 loaded by IS1's tension of each δt of ΔT2, its prior the
accepted flight flown on by δt (the same bits as flying it in full)."""

import threading

import helitow
import numpy as np
from helitow import inverse, maneuvers
from helitow.inverse import Is2, Is2Prior, Is2State


def test_is2_step_state_is_sm1_flown_over_dt_with_its_controls():
    cfg = helitow.load_config()
    tow, tr = helitow.trim(cfg, 10.0)
    is2 = Is2(cfg, tr.period)
    st = Is2State(t=0.0, xh=tr.state.copy(), uh=tr.controls.copy())
    for v in (10.5, 11.0):
        s2 = is2.step(st, np.array([v, 0.0, 0.0]), tow.tension)
        x_dt, _, fail = is2.fly(st.xh, s2.u, tow.tension, is2.n_step)
        assert fail is None
        np.testing.assert_array_equal(s2.xh, x_dt)
        assert not np.array_equal(s2.u, st.uh)  # a new velocity needs new controls
        st = s2.next_state(st.t + cfg.inverse.dt)


class _LinearIs2(Is2):
    """IS2 on end values exactly linear in the controls, the rigid-body state (not the
    horizontal position) and the tension: f = A u + B x + C T + d."""

    def __init__(self, cfg, period, rng):
        super().__init__(cfg, period)
        self.a = np.eye(4) * 5.0 + rng.normal(size=(4, 4))
        self.b = rng.normal(size=(4, 12)) * 0.1
        self.b[:, 9:11] = 0.0
        self.c = rng.normal(size=(4, 3)) * 1e-4
        self.d = np.zeros(4)

    def end_values(self, xh, u, tension, every=0):
        f = self.a @ u + self.b @ xh[:12] + self.c @ np.asarray(tension) + self.d
        return f, xh[None, :]


def test_on_an_exactly_linear_residual_the_prior_step_converges_at_the_first_integration():
    """R linear in u, with the state blended and the tension changed since the prior was
    flown: the prior's prediction (end values + sensitivities × the changes) is exact, so
    the Newton step on it lands on the root and the first integration is converged; from
    the last controls without a prior the first integration is not."""
    cfg = helitow.load_config()
    tow, tr = helitow.trim(cfg, 10.0)
    is2 = _LinearIs2(cfg, tr.period, np.random.default_rng(1))
    x_prior, u_prior = tr.state.copy(), tr.controls.copy()
    t_prior = np.asarray(tow.tension, float)
    xh = x_prior.copy()
    xh[:12] += np.r_[0.3, -0.2, 0.1, 0.01, -0.02, 0.015, 0.01, -0.01, 0.02, 5.0, -3.0, 0.4]
    tension = t_prior + np.array([200.0, -150.0, 300.0])
    v_com = np.array([10.4, 0.3, -0.1])
    root = u_prior + np.array([0.01, -0.02, 0.015, 0.01])  # within the 0.05 rad step limit
    is2.d = np.r_[v_com, 0.0] - (is2.a @ root + is2.b @ xh[:12] + is2.c @ tension)
    prior = is2.predict(x_prior, u_prior, t_prior)
    st = Is2State(t=0.0, xh=xh, uh=u_prior, jac=is2.a.copy(), prior=prior)
    s2 = is2.step(st, v_com, tension)
    assert s2.evals == 1
    r_true = is2.end_values(xh, s2.u, tension)[0] - np.r_[v_com, 0.0]
    assert np.abs(r_true).max() < 1e-9
    np.testing.assert_allclose(s2.u, root, atol=1e-9)
    np.testing.assert_allclose(s2.jac, is2.a, atol=1e-6)  # nothing for Broyden to correct
    no_prior = is2.step(Is2State(t=0.0, xh=xh, uh=u_prior, jac=is2.a.copy()), v_com, tension)
    assert no_prior.evals == 2


def test_a_solve_converged_by_its_last_allowed_iteration_is_accepted():
    """On an exactly linear residual with the exact Jacobian, one Newton update from the
    last controls lands on the root: with max_iter_is2 = 1 that update's residual is
    tested and accepted (it used to be refused unseen: 'did not converge' with a residual
    below the tolerance)."""
    cfg = helitow.load_config().replace(inverse={"max_iter_is2": 1})
    tow, tr = helitow.trim(cfg, 10.0)
    is2 = _LinearIs2(cfg, tr.period, np.random.default_rng(2))
    tension = np.asarray(tow.tension, float)
    v_com = np.array([10.3, -0.2, 0.1])
    root = tr.controls + np.array([-0.01, 0.02, 0.01, -0.015])
    is2.d = np.r_[v_com, 0.0] - (is2.a @ root + is2.b @ tr.state[:12] + is2.c @ tension)
    st = Is2State(t=0.0, xh=tr.state.copy(), uh=tr.controls.copy(), jac=is2.a.copy())
    s2 = is2.step(st, v_com, tension)
    assert s2.evals == 2
    np.testing.assert_allclose(s2.u, root, atol=1e-9)


def test_a_predicted_converged_residual_is_not_accepted_without_integration():
    """A prior that predicts zero residual at its controls (a wrong one: SM1 is asked for a
    new velocity): the solve starts there, integrates, and goes on until the integrated
    residual of SM1 flown independently with the controls found is within tol_is2."""
    cfg = helitow.load_config()
    tow, tr = helitow.trim(cfg, 10.0)
    is2 = Is2(cfg, tr.period)
    st0 = Is2State(t=0.0, xh=tr.state.copy(), uh=tr.controls.copy())
    jac = is2.step(st0, np.array([10.0, 0.0, 0.0]), tow.tension).jac
    v_com = np.array([10.6, 0.2, 0.0])
    liar = Is2Prior(xh=tr.state.copy(), u=tr.controls.copy(), f=np.r_[v_com, 0.0],
                    tension=np.asarray(tow.tension, float))
    st = Is2State(t=0.0, xh=tr.state.copy(), uh=tr.controls.copy(), jac=jac, prior=liar)
    is2._sens = None  # the liar's prediction alone
    s2 = is2.step(st, v_com, tow.tension)
    assert s2.evals >= 2
    xf, _, fail = is2.fly(tr.state, s2.u, tow.tension, is2.n_settle)
    assert fail is None
    r = np.r_[is2.hook_velocity(xf) - v_com, xf[1] / np.linalg.norm(xf[:3]) * 10.0]
    assert np.abs(r[:3]).max() < cfg.inverse.tol_is2 and abs(r[3]) < 1e-3


def _turned_about_the_vertical(xh, alpha):
    x = xh.copy()
    x[8] += alpha
    c, s = np.cos(alpha), np.sin(alpha)
    x[9:11] = [c * xh[9] - s * xh[10], s * xh[9] + c * xh[10]]
    return x


def test_the_carried_jacobian_turns_with_the_heading_as_sm1_does():
    """SM1 in still air does not depend on its heading: turned by α about the vertical
    (with its tension), the Jacobian's velocity rows turn by α and the sideslip row stays.
    The carried Jacobian of the unturned state, turned to the new attitude, is the
    finite-difference one of the turned state."""
    cfg = helitow.load_config()
    tow, tr = helitow.trim(cfg, 10.0)
    is2 = Is2(cfg, tr.period)
    alpha = 0.7
    rz = np.array([[np.cos(alpha), -np.sin(alpha), 0.0], [np.sin(alpha), np.cos(alpha), 0.0],
                   [0.0, 0.0, 1.0]])
    v_com = np.array([10.0, 0.0, 0.0])
    t0 = np.asarray(tow.tension, float)
    st0 = Is2State(t=0.0, xh=tr.state.copy(), uh=tr.controls.copy())
    r0 = is2._residual(st0, st0.uh, v_com, t0)[0]
    jac0 = is2._jacobian(st0, st0.uh, r0, v_com, t0)
    st1 = Is2State(t=0.0, xh=_turned_about_the_vertical(tr.state, alpha), uh=st0.uh,
                   jac=jac0, jac_euler=tr.state[6:9].copy())
    r1 = is2._residual(st1, st1.uh, rz @ v_com, rz @ t0)[0]
    jac1 = is2._jacobian(st1, st1.uh, r1, rz @ v_com, rz @ t0)
    scale = np.abs(jac0).max()
    assert np.abs(jac1[:3] - rz @ jac0[:3]).max() < 1e-7 * scale  # the law itself
    assert np.abs(jac1 - Is2.carried_jacobian(st1)).max() < 1e-7 * scale


def test_flying_ahead_changes_the_work_not_the_answers():
    """The priors flown in the background thread: two runs are identical to the bit (the
    thread's timing cannot reach a number), fewer integrations are on IS2's critical path
    than without them (is2_ahead = false), and the sonar flies the same path to well within
    what the tolerance allows."""
    cfg = helitow.load_config()
    man = maneuvers.turn90(straight=6.0)
    a = inverse.inverse_simulate(cfg, man, duration=9.0)
    b = inverse.inverse_simulate(cfg, man, duration=9.0)
    c = inverse.inverse_simulate(cfg.replace(inverse={"is2_ahead": False}), man, duration=9.0)
    assert a.success and c.success
    np.testing.assert_array_equal(a.arrays["x"], b.arrays["x"])
    assert a.arrays["is2_evals"][0, 1:].sum() < c.arrays["is2_evals"][0, 1:].sum()
    assert np.abs(a.arrays["sonar"] - c.arrays["sonar"]).max() < 0.01


def test_a_first_flight_on_a_guessed_v_com_gives_the_same_solve_or_a_converged_one():
    """The first integration flown before v_com is known (with a guess): with the right
    guess the solve is the one without it, bit for bit; with a wrong one (0.05 m/s off)
    it still ends within tol_is2 of the true v_com, on SM1 flown independently."""
    cfg = helitow.load_config()
    tow, tr = helitow.trim(cfg, 10.0)
    is2 = Is2(cfg, tr.period)
    t0 = np.asarray(tow.tension, float)
    s1 = is2.step(Is2State(t=0.0, xh=tr.state.copy(), uh=tr.controls.copy()),
                  np.array([10.2, 0.0, 0.0]), t0)
    st = s1.next_state(0.2)
    st.prior = is2.predict(st.xh, st.uh, t0)
    v_com = np.array([10.4, 0.05, 0.0])
    plain = is2.step(st, v_com, t0)
    same = is2.step(st, v_com, t0, is2.first_flight(st, v_com, t0))
    np.testing.assert_array_equal(plain.u, same.u)
    assert plain.evals == same.evals
    off = is2.step(st, v_com, t0, is2.first_flight(st, v_com + [0.05, -0.05, 0.0], t0))
    xf, _, fail = is2.fly(st.xh, off.u, t0, is2.n_settle)
    assert fail is None
    assert np.abs(is2.hook_velocity(xf) - v_com).max() < cfg.inverse.tol_is2
    assert abs(xf[1] / np.linalg.norm(xf[:3]) * 10.0) < 1e-3


def _schedule(t0, n):
    """A tension schedule of ``n`` rows (one per δt) growing from ``t0``."""
    return np.array([t0 + i * np.array([120.0, -80.0, 40.0]) for i in range(n)])


def test_a_schedule_of_equal_rows_is_the_held_tension_flight_to_the_bit():
    """SM1 with constant inputs is autonomous: flown row by row (one Rust call per δt) with
    one tension repeated, it is the single flight with that tension, samples and all."""
    cfg = helitow.load_config()
    tow, tr = helitow.trim(cfg, 10.0)
    is2 = Is2(cfg, tr.period)
    t0 = np.asarray(tow.tension, float)
    held = np.array([t0] * is2.n_seg)
    for every in (0, is2.n_step):
        a = is2.fly(tr.state, tr.controls, t0, is2.n_settle, every)
        b = is2.fly(tr.state, tr.controls, held, is2.n_settle, every)
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])
    # and each row acts on its own δt: the first δt does not see the later rows
    sched = _schedule(t0, is2.n_seg)
    x_dt = is2.fly(tr.state, tr.controls, sched, is2.n_step)[0]
    np.testing.assert_array_equal(x_dt, is2.fly(tr.state, tr.controls, t0, is2.n_step)[0])
    assert not np.array_equal(is2.fly(tr.state, tr.controls, sched, is2.n_settle)[0],
                              is2.fly(tr.state, tr.controls, t0, is2.n_settle)[0])


def test_the_continued_prior_is_the_prior_flown_in_full_to_the_bit():
    """The accepted flight, loaded by IS1's tension of each δt of ΔT2, went through the next
    state at δt; flown on by one δt with the next schedule's last row, it is SM1 flown from
    that state for ΔT2 with the next schedule (whose rows but the last are this one's from
    the second on): the same RK4 steps, so the same prior at a third of the integration."""
    cfg = helitow.load_config()
    tow, tr = helitow.trim(cfg, 10.0)
    is2 = Is2(cfg, tr.period)
    assert is2.continues and is2.n_seg == 3
    sched = _schedule(np.asarray(tow.tension, float), is2.n_seg + 1)
    st = Is2State(t=0.0, xh=tr.state.copy(), uh=tr.controls.copy())
    s2 = is2.step(st, np.array([10.3, 0.1, 0.0]), sched[:-1])
    assert s2.x_end is not None
    for column in (-1, 2):
        cont = is2.continued_prior(s2, sched[1:], column)
        full = is2.predict(s2.xh, s2.u, sched[1:], column)
        np.testing.assert_array_equal(cont.f, full.f)
        if column >= 0:
            np.testing.assert_array_equal(cont.col, full.col)
    # the solve's tolerance holds on SM1 flown independently with the schedule
    xf, _, fail = is2.fly(tr.state, s2.u, sched[:-1], is2.n_settle)
    assert fail is None
    assert np.abs(is2.hook_velocity(xf) - [10.3, 0.1, 0.0]).max() < cfg.inverse.tol_is2


def test_the_preview_load_saves_two_thirds_of_a_flight_per_step():
    """Over 8 s of the teardrop, with IS2 loaded by IS1's tension of each δt ("preview")
    each prior is the last flight flown on by δt; with the tension of t_k held ("held")
    it is flown in full: the RK4 steps of SM1 per inverse step fall by about the two
    thirds of a flight that the continuation saves, with the solve's integrations per step
    about the same (the prediction as good)."""
    steps = {}
    evals = {}
    orig = Is2.fly
    lock = threading.Lock()  # (the worker flies too)

    def counting(self, xh, u, tension, n_steps, every=0):
        with lock:
            counting.n += n_steps
        return orig(self, xh, u, tension, n_steps, every)

    cfg = helitow.load_config()
    man = maneuvers.teardrop()
    try:
        Is2.fly = counting
        for mode in ("preview", "held"):
            counting.n = 0
            res = inverse.inverse_simulate(cfg.replace(inverse={"is2_tension": mode}), man,
                                           duration=8.0)
            assert res.success
            steps[mode] = counting.n
            evals[mode] = res.arrays["is2_evals"][0, 1:].sum()
    finally:
        Is2.fly = orig
    n_settle = Is2(cfg, helitow.trim(cfg, 10.0)[1].period).n_settle
    saved = (steps["held"] - steps["preview"]) / n_settle / 40  # flights per step
    assert abs(evals["preview"] - evals["held"]) <= 4
    assert 0.5 < saved < 0.75, saved


def test_the_attitude_references_are_sm1_over_the_first_dt_of_the_schedule():
    """With feedback sub-steps, the attitude references are SM1 flown from the blended state
    over δt with the controls found, loaded by the first δt's tension (the schedule's first
    row), sampled at each sub-step: the accepted flight's own states there."""
    cfg = helitow.load_config().replace(inverse={"feedback_substeps": 4})
    sim = inverse.InverseSimulator(cfg, maneuvers.teardrop(), duration=1.0)
    while sim.status == "running":
        sim.step()
    assert sim.status == "finished"
    is2 = sim.is2
    tension = np.array([sim._queue[0].tension] * is2.n_seg)
    tension[1:] += 500.0  # (the later rows must not matter)
    xh, u = sim.is2_state.xh, sim.is2_state.uh
    refs = sim._attitude_references(xh, u, tension)
    n = is2.n_step
    _, smp, fail = is2.fly(xh, u, tension[0], n, n // 4)
    assert fail is None and refs.shape == (5, xh.size)
    np.testing.assert_array_equal(refs[1:, :8], smp[:, :8])
