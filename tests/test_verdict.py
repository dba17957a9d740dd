"""The verdict and the limits a planner checks (helitow.verdict): each limit triggers on a
case built to exceed it, the four outcomes, the power available against temperature."""

import math

import helitow
import numpy as np
import pytest
from helitow import verdict
from helitow.maneuvers import Maneuver, Segment

#: A short turn at 10 m/s: 6 s straight, then 10 deg of a 300 m turn.
SHORT = Maneuver(speed=10.0, segments=(Segment.straight(6.0), Segment.turn(300.0, angle_deg=10.0)))


@pytest.fixture(scope="module")
def run(cfg):
    res = helitow.inverse_simulate(cfg, SHORT)
    assert res.success
    return res


def _layout(cfg):
    return helitow.coupled_layout(cfg.cable.n_elements)


def _tightened(cfg, name, q):
    """A configuration whose bound ``name`` lies inside the range the run flew, so that
    the run exceeds it (units of the configuration: rad, W, N, m)."""
    hi, mid = float(q.max()), 0.5 * (float(q.min()) + float(q.max()))
    r = math.radians
    hl = cfg.helicopter.limits
    lim = cfg.limits
    controls = {"lateral_cyclic": 1, "longitudinal_cyclic": 2, "tail_rotor": 3}
    rates = {"collective_rate": 0, "lateral_cyclic_rate": 1, "longitudinal_cyclic_rate": 2,
             "tail_rotor_rate": 3}
    angular = {"roll_rate": 0, "pitch_rate": 1, "yaw_rate": 2}
    if name == "collective":  # the bound is on the root collective; q is at 0.75 R
        twist = hl.collective_root[0] - math.radians(verdict.bounds(cfg)[0].lower)
        return cfg.replace(helicopter={"limits": {"collective_root": [
            hl.collective_root[0], r(mid) + twist]}})
    if name in controls:
        return cfg.replace(helicopter={"limits": {name: [getattr(hl, name)[0], r(mid)]}})
    if name in rates:
        v = list(lim.control_rate)
        v[rates[name]] = r(0.5 * hi)
        return cfg.replace(limits={"control_rate": v})
    if name in angular:
        v = list(lim.angular_rate_max)
        v[angular[name]] = r(0.5 * hi)
        return cfg.replace(limits={"angular_rate_max": v})
    if name == "transmission_power":
        return cfg.replace(helicopter={"limits": {"transmission_power": mid * 1e3}})
    if name == "power_available":
        return cfg.replace(environment={"isa_deviation": 60.0})
    if name == "one_engine_inoperative":
        return cfg.replace(limits={"one_engine_inoperative": True})
    if name == "bank":
        return cfg.replace(limits={"bank_max": r(mid)})
    if name == "pitch":
        return cfg.replace(limits={"pitch_range": [lim.pitch_range[0], r(mid)]})
    if name == "load_factor":
        return cfg.replace(limits={"load_factor": [lim.load_factor[0], mid]})
    if name == "cable_tension":
        return cfg.replace(cable={"breaking_strength": mid * 1e3 * lim.cable_safety_factor})
    if name == "hook_height":
        return cfg.replace(limits={"hook_height_min": mid})
    if name == "sonar_depth_min":
        return cfg.replace(limits={"sonar_depth": [mid, lim.sonar_depth[1]]})
    if name == "sonar_depth_max":
        return cfg.replace(limits={"sonar_depth": [lim.sonar_depth[0], mid]})
    if name in ("sonar_pitch", "sonar_roll"):
        return cfg.replace(limits={f"{name}_max": r(0.5 * hi)})
    if name in ("tracking_horizontal", "tracking_depth"):
        return cfg.replace(limits={name: 0.5 * hi})
    raise AssertionError(f"no case for {name}")


#: the depth actuators' limits need their means chosen: tests/test_depth_control.py
_DEPTH = {n for names in verdict.DEPTH_LIMITS.values() for n in names}


@pytest.mark.parametrize("name", [n for n in verdict.LIMIT_NAMES if n not in _DEPTH])
def test_each_limit_triggers_on_a_case_built_to_exceed_it(cfg, run, name):
    base = verdict.assess(run, cfg, _layout(cfg))
    assert base["violations"] == [], base["violations"]
    q = verdict.quantities(run, cfg, _layout(cfg))[name]
    tight = _tightened(cfg, name, q)
    out = verdict.assess(run, tight, _layout(tight))
    names = [v["limit"] for v in out["violations"]]
    assert name in names, (name, out["violations"])
    v = next(v for v in out["violations"] if v["limit"] == name)
    b = next(b for b in out["limits"] if b["limit"] == name)
    assert v["bound"] in (b["lower"], b["upper"])
    # the value at the first exceedance is beyond the bound, and it is the first time
    assert (v["value"] > v["bound"]) if v["bound"] == b["upper"] else (v["value"] < v["bound"])
    k = int(np.searchsorted(run.t, v["t_s"]))
    assert np.all(verdict.Bound(name, b["lower"], b["upper"]).excess(q[:k]) <= 0)
    # switched off by name, it is gone
    off = tight.replace(limits={"disabled": [name]})
    assert name not in [v["limit"] for v in verdict.assess(run, off, _layout(off))["violations"]]


def test_an_unknown_disabled_limit_is_refused(cfg, run):
    bad = cfg.replace(limits={"disabled": ["bank_angle"]})
    with pytest.raises(helitow.ConfigError, match="limits.disabled: unknown limit 'bank_angle'"):
        verdict.bounds(bad)


def test_an_exceeded_limit_in_a_real_run_is_infeasible_and_named(cfg):
    """End to end: the helicopter banks (a trimmed UH-60A flies 2-3 deg left wing down, and
    more in the turn); with a 1 deg bank limit the run is infeasible, the violation names the
    bank, and the run itself is complete."""
    res = helitow.inverse_simulate(cfg.replace(limits={"bank_max": math.radians(1.0)}), SHORT)
    s = res.summary()
    assert s["complete"] and s["verdict"] == "infeasible" and not s["feasible"]
    assert s["limiting_factor"] == "bank" and s["violations"][0]["limit"] == "bank"
    assert s["violations"][0]["bound"] == pytest.approx(1.0)


def test_power_available_falls_with_temperature_and_altitude(cfg):
    """Rated power x delta x (1 - lapse dT): ISA sea level gives the rating; 3,000 m
    pressure altitude gives delta = 0.6920 (ISA table); the lapse is linear in dT."""
    e = cfg.helicopter.engines
    assert verdict.power_available(cfg) == pytest.approx(e.count * e.rated_power)
    assert verdict.isa_pressure_ratio(3000.0) == pytest.approx(0.6920, abs=2e-4)
    hot = cfg.replace(environment={"isa_deviation": 20.0})
    assert verdict.power_available(hot, 1) == pytest.approx(
        e.rated_power * (1.0 - 20.0 * e.temperature_lapse))


def test_verdicts_are_the_four_outcomes(run):
    assert verdict.VERDICTS == ("feasible", "infeasible", "unresolved", "incomplete")
    s = run.summary()
    assert s["verdict"] == "feasible" and s["violations"] == [] and s["failure"] is None
    assert {b["limit"] for b in s["limits"]} == set(verdict.LIMIT_NAMES) - {
        "one_engine_inoperative"} - _DEPTH  # off by default: a policy the planner switches
    # on; the depth actuators' limits only with their means
    assert s["limiting_factor"] in verdict.LIMIT_NAMES
    assert s["sonar_depth_error_max_m"] >= s["sonar_depth_error_rms_m"] >= 0.0
    c = s["controls"]
    assert c["collective_075"]["max_deg"] < c["collective_root"]["max_deg"]  # twist


def test_a_limit_exceeded_before_a_numerical_failure_is_infeasible(cfg, run):
    """The converged part of a run exceeded a limit, then the method failed: infeasible,
    with the failure in the reasons; the same failure with no limit exceeded: unresolved."""
    import copy

    failed = copy.copy(run)
    failed.success = False
    failed.message = "stopped at t = 6.0 s: IS2 did not converge at t = 6.0 s"
    failed.metadata = {**run.metadata, "status": "failed",
                       "config": cfg.replace(limits={"bank_max": math.radians(1.0)}).to_dict()}
    s = failed.summary()
    assert s["verdict"] == "infeasible" and s["violations"][0]["limit"] == "bank"
    assert any("then the method failed" in r for r in s["reasons"])
    failed.metadata["config"] = cfg.to_dict()
    assert failed.summary()["verdict"] == "unresolved"
