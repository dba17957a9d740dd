"""Depth control in the inverse simulation (issue 12, ``[inverse] depth_control``): the
actuators' limits hold by construction, the wing and the helicopter's altitude track a depth
change within 1 m, a depth the wing cannot reach is infeasible with its limit named, and
the outputs carry the cable length and the wing incidence."""

import importlib.util
import math
import os

import helitow
import numpy as np
import pytest
from helitow.errors import ConfigError
from helitow.is1_depth import WING_SCALE, DepthActuator

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _example():
    spec = importlib.util.spec_from_file_location(
        "depth_change", os.path.join(ROOT, "examples", "depth_change.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_depth_control_is_a_checked_choice():
    cfg = helitow.load_config()
    assert cfg.inverse.depth_control == "none"
    with pytest.raises(ConfigError, match="depth_control"):
        cfg.replace(inverse={"depth_control": "ballast"})
    with pytest.raises(ConfigError, match="is1_method"):
        from helitow.is1_depth import Is1Depth
        Is1Depth(cfg.replace(inverse={"depth_control": "wing", "is1_method": "seed"}),
                 _example().maneuver("wing", True).with_depth(20.0))


@pytest.mark.parametrize("mode", ["wing", "winch", "altitude"])
def test_realised_actuator_respects_its_limits(mode):
    """Whatever IS1 commands, the realised actuator stays in its range, moves no faster
    than its rate (and, for the winch, accelerates no faster than its limit), and its
    travel is the trapezoidal integral of its rate between the stops."""
    act = DepthActuator(mode, *{"wing": (-0.2, 0.25, 0.05), "winch": (230.0, 250.0, 0.5, 0.1),
                                "altitude": (-150.0, -10.0, 2.0)}[mode])
    rng = np.random.default_rng(3)
    dt = 0.2
    for _ in range(20):
        cmd = rng.normal(0.0, 3.0, 80) * (10.0 if mode == "wing" else 1.0)
        start = {"wing": np.array([0.1]), "winch": np.array([240.0, 0.2]),
                 "altitude": np.array([0.0])}[mode]
        vals, travel = act.realise(cmd, start, -50.0, dt)
        if mode == "wing":
            assert np.all(vals >= act.lo - 1e-12) and np.all(vals <= act.hi + 1e-12)
            steps = np.diff(np.concatenate([[start[0]], vals]))
            assert np.all(np.abs(steps) <= act.rate * dt + 1e-12)
            continue
        assert np.all(np.abs(vals) <= act.rate + 1e-12)
        assert np.all(travel >= act.lo - 1e-12) and np.all(travel <= act.hi + 1e-12)
        if mode == "winch":
            assert vals[0] == start[1] and travel[0] == start[0]
            assert np.all(np.abs(np.diff(vals)) <= act.acc * dt + 1e-12)
        inner = (travel[1:] > act.lo) & (travel[1:] < act.hi)
        trap = travel[:-1] + 0.5 * (vals[1:] + vals[:-1]) * dt
        np.testing.assert_allclose(travel[1:][inner], trap[inner], atol=1e-12)


def test_wing_scale_is_the_command_unit():
    act = DepthActuator("wing", -0.26, 0.26, 0.087)
    lo, hi = act.command_bounds()
    assert lo * WING_SCALE == pytest.approx(-0.26) and hi * WING_SCALE == pytest.approx(0.26)


def _check_tracked(res, means, tmp_path):
    s = res.summary()
    assert res.success, res.message
    assert res.sonar_error.max() <= 1.0
    assert np.abs(res.sonar_depth_error).max() <= 1.0
    assert s["verdict"] == "feasible", s["reasons"]
    assert s["depth_control"]["means"] == means
    header = res.timeseries_csv().splitlines()[0].split(",")
    assert "cable_length_m" in header and "wing_incidence_deg" in header
    assert os.path.exists(tmp_path / "profile.png")
    return s


def test_wing_tracks_a_depth_change(tmp_path):
    """The wing takes the sonar 8 m deeper over 30 s at 10 m/s (into the turn, cut short)
    within 1 m horizontally and in depth; the incidence moves (it is the actuator), within
    its range and rate."""
    ex = _example()
    res = ex.run("wing", str(tmp_path), quick=True, duration=50.0)
    s = _check_tracked(res, "wing", tmp_path)
    cfg = helitow.load_config()
    th = res.wing_incidence
    lo, hi = cfg.limits.wing_incidence
    assert np.all(th >= lo - 1e-12) and np.all(th <= hi + 1e-12)
    assert np.all(np.abs(np.diff(th)) <= cfg.limits.wing_rate_max * cfg.inverse.dt + 1e-12)
    assert math.degrees(th.max() - th.min()) > 0.5  # the wing did the work
    assert np.all(res.cable_length == res.cable_length[0])
    # the profile: the desired depth went down by the 8 m the maneuver asks
    assert s["depth_control"]["depth_profile_m"][1] - s["depth_control"]["depth_profile_m"][0] \
        == pytest.approx(8.0, abs=0.05)


def test_wing_cannot_reach_30_m_more(tmp_path):
    """38 m deeper over 30 s at 10 m/s is beyond the wing: it sits at its stop, the depth
    error grows past tracking_depth and the verdict is infeasible, naming the wing."""
    ex = _example()
    res = ex.run("wing", str(tmp_path), quick=True, infeasible=True, duration=40.0)
    s = res.summary()
    assert s["verdict"] == "infeasible", s["reasons"]
    names = [v["limit"] for v in s["violations"]]
    assert "wing_incidence" in names
    v = s["violations"][names.index("wing_incidence")]
    assert "stop" in v["reason"] and "wing" in v["reason"]
    assert any("wing_incidence" in r for r in s["reasons"])
    lo, hi = helitow.load_config().limits.wing_incidence
    assert math.isclose(res.wing_incidence.max(), hi, abs_tol=1e-9) or math.isclose(
        res.wing_incidence.min(), lo, abs_tol=1e-9)


def test_altitude_tracks_a_depth_change(tmp_path):
    """The helicopter descends to take the sonar 4 m deeper over 30 s at 10 m/s, within
    1 m; the wing and cable stay as trimmed; the climb rate stays inside its limit."""
    ex = _example()
    res = ex.run("altitude", str(tmp_path), quick=True, duration=45.0)
    _check_tracked(res, "altitude", tmp_path)
    assert np.all(res.wing_incidence == res.wing_incidence[0])
    h = -res.hook[2]
    assert h[0] - h.min() > 1.0  # the helicopter came down
    cfg = helitow.load_config()
    assert np.abs(np.gradient(h, res.t)).max() <= cfg.limits.climb_rate_max
