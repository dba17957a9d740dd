"""The winch in SM2 (``simulate_tow(..., length_rate=...)``): a cable of varying length."""

import helitow
import numpy as np
import pytest
from helitow import ConfigError
from helitow.tow import WINCH_OUTPUTS


@pytest.fixture(scope="module")
def cfg12(cfg):
    """N = 12 elements of 20 m: 20 m of pay-out is one element, so that the paid-out
    cable and the trim on 260 m have the same 20 m elements."""
    return cfg.replace(cable={"n_elements": 12}, flight={"speed": 5.0})


def _trapezoid(dl: float, rate: float, ramp: float, t0: float = 0.0):
    """Knots of a pay-out rate: up to ``rate`` in ``ramp`` s, held, down: ``dl`` [m] in all."""
    hold = abs(dl) / rate - ramp
    r = np.copysign(rate, dl)
    return np.array([t0, t0 + ramp, t0 + ramp + hold, t0 + 2 * ramp + hold]), np.array(
        [0.0, r, r, 0.0])


def test_twenty_metres_more_cable_sinks_the_sonar_as_the_trim_on_the_longer_cable(cfg12):
    """The issue's figure: at 5 m/s, 20 m more cable sinks the trimmed sonar only about
    2 m. Paid out by the winch from the trim on 240 m (0.5 m/s) and left to settle, the
    sonar sinks by what the independent Newton trims on 240 m and on 260 m give (the same
    20 m elements; the winch's lumping carries the seed's 240 m linear density, 0.7 % above
    the 260 m trim's), within 3 %, and that is about 2 m (1.5 to 3 m)."""
    t240 = helitow.trim_tow(cfg12, 5.0)
    t260 = helitow.trim_tow(cfg12.replace(cable={"length": 260.0, "n_elements": 13}), 5.0)
    res = helitow.simulate_tow(cfg12, t240.state, 250.0, velocity=[5.0, 0.0, 0.0],
                               length_rate=_trapezoid(20.0, 0.5, 1.0), sample_dt=1.0)
    assert res.success
    length = res.get("winch", "cable_length")
    np.testing.assert_allclose(length[-1], 260.0, atol=1e-9)
    assert res.get("winch", "active_elements")[-1] == 13
    sink_trim = t260.sonar_depth - t240.sonar_depth
    sink_winch = res.sonar_depth[-1] - t240.sonar_depth
    assert 1.5 < sink_trim < 3.0, sink_trim
    assert sink_winch == pytest.approx(sink_trim, rel=0.03)
    # and the tow has settled: the last 50 s move the sonar by less than a centimetre
    assert abs(res.sonar_depth[-1] - res.sonar_depth[-51]) < 0.01


def test_the_length_is_the_integral_of_the_pay_out_rate_and_the_incidence_follows_its_schedule(
        cfg12):
    """Per sample, the cable length is 240 m plus the integral of the piecewise-linear rate
    (exact: trapezoids), and the wing incidence the schedule's linear interpolation."""
    t240 = helitow.trim_tow(cfg12, 5.0)
    tk, rk = _trapezoid(6.0, 1.0, 2.0)
    th_t, th_v = np.array([0.0, 10.0]), np.radians([0.0, 4.0])
    res = helitow.simulate_tow(cfg12, t240.state, 12.0, velocity=[5.0, 0.0, 0.0],
                               length_rate=(tk, rk), theta_w=(th_t, th_v), sample_dt=0.5)
    w = {k: res.get("winch", k) for k in WINCH_OUTPUTS}
    # the length by an independent quadrature of the rate (fine trapezoids of np.interp)
    for t, length in zip(res.t, w["cable_length"]):
        s = np.linspace(0.0, t, 4001)
        expected = 240.0 + np.trapezoid(np.interp(s, tk, rk), s)
        assert length == pytest.approx(expected, abs=1e-6)
    np.testing.assert_allclose(w["length_rate"], np.interp(res.t, tk, rk), atol=1e-12)
    np.testing.assert_allclose(w["wing_incidence"], np.interp(res.t, th_t, th_v), atol=1e-12)
    assert res.n_elements == helitow.tow.sm2_model(cfg12).winch_elements
    assert res.x.shape[0] == 6 * (res.n_elements - 1) + 12


def test_without_a_schedule_the_run_is_unchanged(cfg12):
    """A wing-incidence schedule that is constant gives today's run exactly (no winch:
    the same states, the same layout)."""
    t240 = helitow.trim_tow(cfg12, 5.0)
    a = helitow.simulate_tow(cfg12, t240.state, 5.0, velocity=[5.0, 0.0, 0.0], theta_w=0.02)
    b = helitow.simulate_tow(cfg12, t240.state, 5.0, velocity=[5.0, 0.0, 0.0],
                             theta_w=(np.array([0.0]), np.array([0.02])))
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.suspension_force, b.suspension_force)
    assert "winch" not in a.arrays and b.get("winch", "cable_length")[0] == 240.0


@pytest.mark.parametrize("rate, match", [
    (3.0, "winch.max_rate"),
    ((np.array([0.0, 0.5]), np.array([0.0, 1.0])), "winch.max_acceleration"),
    (-1.9, "winch.min_length"),
    ((np.array([0.0, 1.0, 0.5]), np.array([0.0, 1.0, 0.0])), "strictly increasing"),
])
def test_a_schedule_outside_the_winch_limits_is_refused_naming_the_limit(cfg12, rate, match):
    t240 = helitow.trim_tow(cfg12, 5.0)
    with pytest.raises(ValueError, match=match):
        helitow.simulate_tow(cfg12, t240.state, 100.0, velocity=[5.0, 0.0, 0.0],
                             length_rate=rate)


def test_a_winch_table_that_is_inverted_is_refused(cfg):
    with pytest.raises(ConfigError, match="winch.min_length"):
        cfg.replace(winch={"min_length": 500.0})


def test_the_coupled_model_takes_the_schedules_and_a_node_added_does_not_jerk_the_hook(cfg):
    """The coupled model (helicopter + cable + sonar) from its trim at 10 m/s: a constant
    wing-incidence schedule is today's run bit for bit; paying out 25 m (N = 6: a node
    added at 260 m), the length is the rate's integral and the cable's force on the
    helicopter changes across the node's insertion (16 ms between samples) by no more than its
    largest change over the second either side (and by under 0.5 %)."""
    import helitow._core as _core
    from helitow.coupled import coupled_initial_state, coupled_model, coupled_step

    tow, tr = helitow.trim(cfg, 10.0)
    x0 = coupled_initial_state(cfg, tow, tr)
    model, dt = coupled_model(cfg), coupled_step(cfg)
    env = cfg.environment
    inp = _core.CoupledInputs(np.ascontiguousarray(tr.controls, dtype=float), np.zeros((1, 3)),
                              np.asarray(env.current, float), np.asarray(env.wind, float),
                              cfg.sonar.wing_incidence)
    steps = _core.Steps(dt, int(round(2.0 / dt)), 10)
    a = model.simulate(x0, steps, inp)
    b = model.simulate(x0, steps, inp,
                       theta_w=_core.Schedule.constant(cfg.sonar.wing_incidence))
    np.testing.assert_array_equal(a.samples, b.samples)
    np.testing.assert_array_equal(a.outputs, b.outputs[:, :8])
    tk, rk = _trapezoid(25.0, 2.0, 4.0)
    steps = _core.Steps(dt, int(round(tk[-1] / dt)), 10)
    c = model.simulate(x0, steps, inp, length_rate=_core.Schedule(tk, rk))
    assert c.failure is None
    assert c.samples.shape[1] == 25 + 6 * (model.winch_elements - 1) + 12
    length, n_active = c.outputs[:, 8], c.outputs[:, 9]
    assert length[-1] == pytest.approx(265.0, abs=1e-9)
    k = int(np.argmax(n_active == 7))
    assert n_active[k - 1] == 6 and length[k - 1] <= 260.0 < length[k]
    jumps = np.linalg.norm(np.diff(c.outputs[:, :3], axis=0), axis=1)
    around = np.concatenate([jumps[k - 60:k - 2], jumps[k + 1:k + 60]])  # ~1 s either side
    print(f"force change at the insertion {jumps[k - 1]:.3g} N; either side: median "
          f"{np.median(around):.3g} N, max {around.max():.3g} N")
    assert jumps[k - 1] <= around.max()
    assert jumps[k - 1] < 0.005 * np.linalg.norm(c.outputs[k, :3])
