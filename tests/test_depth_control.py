"""Depth control in the inverse simulation (issue 12, ``[inverse] depth_control``): the
actuators' limits hold by construction, the wing and the helicopter's altitude track a depth
change within 1 m, a depth the wing cannot reach is infeasible with its limit named, and
the outputs carry the cable length and the wing incidence."""

import importlib.util
import math
import os

import helitow
import helitow.is1_depth
import numpy as np
import pytest
from helitow import verdict
from helitow.errors import ConfigError
from helitow.is1_depth import WING_SCALE, DepthActuator
from helitow.maneuvers import Maneuver, Segment
from helitow.results import InverseResult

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
    res = ex.run("wing", str(tmp_path), quick=True, duration=40.0)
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
    res = ex.run("wing", str(tmp_path), quick=True, infeasible=True, duration=28.0)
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
    res = ex.run("altitude", str(tmp_path), quick=True, duration=40.0)
    _check_tracked(res, "altitude", tmp_path)
    assert np.all(res.wing_incidence == res.wing_incidence[0])
    h = -res.hook[2]
    assert h[0] - h.min() > 1.0  # the helicopter came down
    cfg = helitow.load_config()
    assert np.abs(np.gradient(h, res.t)).max() <= cfg.limits.climb_rate_max


def _winch_checks(res, cfg):
    """The winch inside its limits (the flown length, its rate and acceleration from the
    recorded length), and the cable's state sized for N_max with the parked nodes at the
    hook."""
    w = cfg.winch
    length = res.cable_length
    assert np.all(length >= w.min_length - 1e-9) and np.all(length <= w.max_length + 1e-9)
    rate = np.diff(length) / np.diff(res.t)
    assert np.all(np.abs(rate) <= w.max_rate * (1 + 1e-6))
    # the rate is linear over each δt: its change per step is bounded by the acceleration
    assert np.all(np.abs(np.diff(rate)) <= w.max_acceleration * cfg.inverse.dt * 2 + 1e-9)
    lay = res.layout
    assert lay.n_elements == helitow.is1_depth.winch_elements(cfg)
    return rate


def test_winch_tracks_a_depth_change(tmp_path):
    """At 5 m/s the winch pays out to take the sonar 4 m deeper over 60 s (cut short at
    30 s): the sonar within 1 m horizontally and in depth, the winch inside its limits,
    the length paid out (the means does the work) and the state has the winch's nodes."""
    ex = _example()
    res = ex.run("winch", str(tmp_path), quick=True, duration=30.0)
    _check_tracked(res, "winch", tmp_path)
    cfg = helitow.load_config()
    rate = _winch_checks(res, cfg)
    assert res.cable_length[-1] - res.cable_length[0] > 5.0 and rate.max() > 0.1
    assert np.all(res.wing_incidence == res.wing_incidence[0])


def test_winch_at_its_maximum_length_is_infeasible(tmp_path):
    """With a drum of 245 m the winch cannot take the sonar 34 m deeper: it stops at its
    maximum length, the depth error grows past tracking_depth, and the verdict names the
    winch's length."""
    ex = _example()
    # a short drum: its end comes at about 7 s, the depth error passes 2 m at about 9 s
    # (IS1 iterates hard at a stop: this run is slow)
    cfg = helitow.load_config().replace(inverse={"depth_control": "winch"},
                                        winch={"max_length": 245.0})
    res = helitow.inverse_simulate(cfg, ex.maneuver("winch", True, extra=30.0), duration=12.0)
    s = res.summary()
    assert s["verdict"] == "infeasible", s["reasons"]
    names = [v["limit"] for v in s["violations"]]
    assert "winch_length" in names, s["reasons"]
    v = s["violations"][names.index("winch_length")]
    assert v["bound"] == 245.0 and "stop" in v["reason"] and "winch" in v["reason"]
    _winch_checks(res, cfg)
    assert res.cable_length.max() == pytest.approx(245.0, abs=0.05)


SHORT = Maneuver(speed=10.0, segments=(Segment.straight(6.0),))
#: the stop limits that are ranges (the others are rates, built beyond their limit)
_RANGE_STOPS = ("wing_incidence", "winch_length", "hook_height_stop")


@pytest.fixture(scope="module")
def level_run():
    res = helitow.inverse_simulate(helitow.load_config(), SHORT)
    assert res.success
    return res


def _with(res, **arrays):
    """A copy of the result with some arrays replaced (one row each)."""
    out = dict(res.arrays)
    out.update({k: np.asarray(v, float)[None, :] for k, v in arrays.items()})
    return InverseResult(res.t, out, res.labels, success=res.success, message=res.message,
                         metadata=res.metadata)


@pytest.mark.parametrize("name", sorted({n for v in verdict.DEPTH_LIMITS.values() for n in v}))
def test_each_depth_limit_triggers_on_a_case_built_to_exceed_it(level_run, name):
    """Each actuator limit of each means: a history built beyond it is a violation named
    so (a stop limit only where the depth error also exceeds tracking_depth), within it
    none; the other means' limits are not checked."""
    mode = next(m for m, v in verdict.DEPTH_LIMITS.items() if name in v)
    cfg = helitow.load_config().replace(inverse={"depth_control": mode})
    res, t = level_run, level_run.t
    ramp = t / t[-1]
    lim, w = cfg.limits, cfg.winch
    dz_big = np.where(t > 0.5 * t[-1], 3.0 * lim.tracking_depth, 0.0)
    wing = lim.wing_incidence[1] * ramp  # reaches its stop at the end
    length = w.min_length + (w.max_length - w.min_length) * ramp ** 2
    hook = res.hook.copy()
    sonar = res.sonar.copy()
    cases = {
        "wing_incidence": dict(wing_incidence=wing),
        "wing_rate": dict(wing_incidence=lim.wing_rate_max * 2.0 * t),
        "winch_length": dict(cable_length=length),
        "winch_rate": dict(cable_length=240.0 + 2.0 * w.max_rate * t),
        "winch_acceleration": dict(cable_length=240.0 + w.max_acceleration * 2.0 * t ** 2),
        "climb_rate": {}, "hook_height_max": {}, "hook_height_stop": {},
    }
    if name == "climb_rate":
        hook[2] = hook[2] - 2.0 * lim.climb_rate_max * t
    if name in ("hook_height_max", "hook_height_stop"):
        hook[2] = -(50.0 + (lim.hook_height_max - 50.0) * ramp ** 2
                    + (5.0 if name == "hook_height_max" else 0.0) * ramp)
    out = dict(res.arrays, hook=hook, sonar=sonar)
    built = InverseResult(t, out, res.labels, success=True, message=res.message,
                          metadata=res.metadata)
    built = _with(built, **cases[name]) if cases[name] else built
    names = [v["limit"] for v in verdict.assess(built, cfg, built.layout)["violations"]]
    if name in _RANGE_STOPS:
        assert name not in names  # at the stop, but the depth is tracked
        sonar[2] = res.sonar_des[2] + dz_big
        deep = InverseResult(t, dict(built.arrays, sonar=sonar), res.labels, success=True,
                             message=res.message, metadata=res.metadata)
        found = verdict.assess(deep, cfg, deep.layout)["violations"]
        v = next(v for v in found if v["limit"] == name)
        assert v["t_s"] > 0.5 * t[-1] and "stop" in v["reason"]
    else:
        assert name in names
    # none of these limits is checked for another means
    other = cfg.replace(inverse={"depth_control": "none"})
    assert name not in [v["limit"] for v in verdict.assess(built, other, built.layout)[
        "violations"]]


@pytest.mark.parametrize("name", ["wing_rate", "winch_rate", "climb_rate"])
def test_an_actuator_at_its_rate_limit_counts_only_with_the_depth_error(level_run, name):
    """A rate held exactly at its limit is allowed while the depth is tracked, and names
    the limit (at it, with the reason) once the depth error exceeds tracking_depth."""
    mode = {"wing_rate": "wing", "winch_rate": "winch", "climb_rate": "altitude"}[name]
    cfg = helitow.load_config().replace(inverse={"depth_control": mode})
    res, t, lim = level_run, level_run.t, cfg.limits
    arrays = dict(res.arrays)
    if name == "wing_rate":
        arrays["wing_incidence"] = (lim.wing_rate_max * t)[None, :]
    elif name == "winch_rate":
        arrays["cable_length"] = (240.0 + cfg.winch.max_rate * t)[None, :]
    else:
        hook = res.hook.copy()
        hook[2] = -50.0 + lim.climb_rate_max * t
        arrays["hook"] = hook

    def violations(dz):
        sonar = res.sonar.copy()
        sonar[2] = res.sonar_des[2] + dz
        built = InverseResult(t, dict(arrays, sonar=sonar), res.labels, success=True,
                              message=res.message, metadata=res.metadata)
        return verdict.assess(built, cfg, built.layout)["violations"]

    assert name not in [v["limit"] for v in violations(0.0)]
    found = violations(np.where(t > 3.0, 3.0 * lim.tracking_depth, 0.0))
    v = next(v for v in found if v["limit"] == name)
    assert v["t_s"] > 3.0 and "at its limit" in v["reason"]
