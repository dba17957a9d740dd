"""Desired sonar paths (helitow.maneuvers): continuity, constant speed, curvature, the
teardrop of seed Table 1, TOML round trip and every ConfigError."""

import dataclasses
import math
import pathlib

import numpy as np
import pytest
from helitow.errors import ConfigError
from helitow.maneuvers import (
    TABLE1_TURN_ANGLES_DEG,
    Maneuver,
    Segment,
    Straight,
    Turn,
    load_maneuver,
    teardrop,
    teardrop_angles,
    turn90,
    turn180,
)

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples" / "maneuvers"


def _all_maneuvers():
    return {
        "teardrop": teardrop(depth=20.0),
        "teardrop_table": teardrop(depth=20.0, table_angles=True),
        "turn90_right": turn90(depth=15.0),
        "turn90_left": turn90(depth=15.0, right=False, start=(30.0, -40.0), heading=1.0),
        "turn180": turn180(depth=15.0, speed=5.0, radius=120.0),
        "turn180_left": turn180(depth=15.0, right=False, heading=-2.5),
        "survey": load_maneuver(EXAMPLES / "survey_180.toml").with_depth(16.0),
        "mixed": Maneuver(speed=7.5, depth=10.0, segments=(
            Segment.straight(length=50.0), Segment.turn(80.0, angle_deg=-30.0),
            Segment.turn(150.0, angle_deg=400.0), Segment.straight(0.0),
            Segment.turn(60.0, angle_deg=0.0), Segment.turn(60.0, angle_deg=-45.0))),
    }


MANEUVERS = _all_maneuvers()


@pytest.fixture(params=sorted(MANEUVERS))
def man(request):
    return MANEUVERS[request.param]


def _turn_midpoints(m):
    j = m.joints
    return [(0.5 * (j[i] + j[i + 1]), s) for i, s in enumerate(m.segments) if j[i + 1] > j[i]]


# --------------------------------------------------------------------------- kinematics

def test_position_velocity_heading_continuous_at_joints(man):
    eps = 1e-9
    for tj in man.joints:
        (p0, v0, h0), (p1, v1, h1) = man.sample(tj - eps), man.sample(tj + eps)
        np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-7)
        np.testing.assert_allclose(v1, v0, rtol=0, atol=1e-7)
        assert h1 == pytest.approx(h0, abs=1e-9)
        p, v, h = man.sample(tj)
        np.testing.assert_allclose(p, p0, rtol=0, atol=1e-7)
        np.testing.assert_allclose(v, v0, rtol=0, atol=1e-7)


def test_speed_constant_and_depth_constant(man):
    t = np.linspace(-5.0, man.duration + 5.0, 4001)
    t = np.concatenate([t, man.joints])
    pos, vel, _ = man.sample(t)
    np.testing.assert_allclose(np.linalg.norm(vel, axis=0), man.speed, rtol=0, atol=1e-12)
    assert np.all(vel[2] == 0.0)
    assert np.all(pos[2] == man.depth)


def test_velocity_is_derivative_of_position_and_along_heading(man):
    h = 1e-4
    t = np.linspace(0.0, man.duration, 777)
    t = t[np.min(np.abs(t[:, None] - man.joints[None, :]), axis=1) > 2 * h]  # not astride a
    # joint, where the curvature jumps
    (pp, _, _), (pm, _, _) = man.sample(t + h), man.sample(t - h)
    _, vel, psi = man.sample(t)
    np.testing.assert_allclose((pp - pm) / (2 * h), vel, rtol=0, atol=1e-6)
    np.testing.assert_allclose(vel[0], man.speed * np.cos(psi), atol=1e-12)
    np.testing.assert_allclose(vel[1], man.speed * np.sin(psi), atol=1e-12)


def test_curvature_is_one_over_radius_on_turns_and_zero_on_straights(man):
    h = 1e-3
    v = man.speed
    for tm, seg in _turn_midpoints(man):
        (_, vp, hp), (_, vm, hm) = man.sample(tm + h), man.sample(tm - h)
        accel = (vp - vm) / (2 * h)
        kappa = np.linalg.norm(accel) / v**2
        rate = (hp - hm) / (2 * h)
        assert kappa == pytest.approx(abs(float(seg.curvature(0.0))), rel=1e-6, abs=1e-9)
        if seg.kind == "turn":
            assert kappa == pytest.approx(1.0 / seg.radius, rel=1e-6)
            # right turn (angle > 0): heading increases at V/R; left: decreases
            assert rate == pytest.approx(math.copysign(v / seg.radius, seg.angle), rel=1e-9)
            # the acceleration points to the turn centre: right of the velocity for a right
            # turn (NED: v x a along +z, down)
            _, vel, _ = man.sample(tm)
            cross_z = vel[0] * accel[1] - vel[1] * accel[0]
            assert math.copysign(1.0, cross_z) == math.copysign(1.0, seg.angle)
        else:
            assert kappa == pytest.approx(0.0, abs=1e-9)
            assert rate == 0.0


def test_right_turn_from_north_goes_east():
    m = turn90(depth=10.0)
    (x, y), psi = m.end
    assert psi == pytest.approx(math.pi / 2)
    assert x == pytest.approx(200.0 + 200.0) and y == pytest.approx(200.0 + 200.0)
    (x, y), psi = turn90(depth=10.0, right=False).end
    assert psi == pytest.approx(-math.pi / 2) and y == pytest.approx(-400.0)


def test_turn180_returns_on_a_line_displaced_by_two_radii():
    m = turn180(depth=10.0, radius=200.0, straight=20.0)
    (x, y), psi = m.end
    assert psi == pytest.approx(math.pi)
    assert x == pytest.approx(0.0, abs=1e-9) and y == pytest.approx(400.0)
    assert m.duration == pytest.approx(40.0 + math.pi * 200.0 / 10.0)
    assert m.length == pytest.approx(m.speed * m.duration)
    assert turn180(depth=10.0, right=False).end[0][1] == pytest.approx(-400.0)


def test_sample_scalar_and_array_shapes_agree():
    m = teardrop(depth=20.0)
    t = np.array([[0.0, 10.0, 33.3], [80.0, 150.0, 170.0]])
    pos, vel, psi = m.sample(t)
    assert pos.shape == (3, 2, 3) and vel.shape == (3, 2, 3) and psi.shape == (2, 3)
    for i in range(2):
        for k in range(3):
            p, v, h = m.sample(float(t[i, k]))
            assert p.shape == (3,) and v.shape == (3,) and isinstance(h, float)
            np.testing.assert_array_equal(p, pos[:, i, k])
            np.testing.assert_array_equal(v, vel[:, i, k])
            assert h == psi[i, k]
    pos, vel, psi = m.sample([1.0, 2.0])
    assert pos.shape == (3, 2) and psi.shape == (2,)


def test_outside_the_maneuver_the_path_goes_on_straight():
    m = turn90(depth=10.0)
    p_end, v_end, h_end = m.sample(m.duration)
    p, v, h = m.sample(m.duration + 7.0)
    np.testing.assert_allclose(p, p_end + 7.0 * v_end, atol=1e-9)
    np.testing.assert_allclose(v, v_end, atol=1e-12)
    assert h == h_end
    p, v, h = m.sample(-3.0)
    np.testing.assert_allclose(p, [-30.0, 0.0, 10.0], atol=1e-12)
    assert h == 0.0


def test_sample_grid_covers_the_maneuver():
    m = teardrop(depth=20.0)
    t, pos, vel, psi = m.sample_grid(0.2)
    np.testing.assert_allclose(np.diff(t), 0.2, atol=1e-12)
    assert t[0] == 0.0 and m.duration <= t[-1] < m.duration + 0.2
    assert pos.shape == vel.shape == (3, t.size) and psi.shape == (t.size,)
    t, *_ = turn180(depth=1.0, straight=0.0, radius=100.0, speed=math.pi * 10.0).sample_grid(0.5)
    assert t[-1] == pytest.approx(10.0)  # 20 steps exactly, no extra point
    for bad in (0.0, -0.1, math.nan, math.inf, "0.2", True):
        with pytest.raises(ValueError, match="dt: must be a finite number > 0"):
            m.sample_grid(bad)


def test_sample_needs_a_depth_and_with_depth_sets_it():
    m = teardrop()
    assert m.depth is None
    with pytest.raises(ConfigError, match="depth: not set for maneuver 'teardrop'"):
        m.sample(0.0)
    d = m.with_depth(35.0)
    assert d.depth == 35.0 and d.segments == m.segments and d.duration == m.duration
    assert d.sample(0.0)[0][2] == 35.0
    with pytest.raises(ValueError, match="t: must be finite"):
        d.sample([0.0, math.nan])


# --------------------------------------------------------------------------- teardrop

def test_teardrop_matches_table1():
    m = teardrop(depth=20.0)
    assert (m.speed, m.altitude, m.cable_length) == (10.0, 50.0, 240.0)
    kinds = [s.kind for s in m.segments]
    assert kinds == ["straight", "turn", "turn", "turn", "straight"]
    s1, s2, s3 = m.segments[1:4]
    assert (s1.radius, s2.radius, s3.radius) == (300.0, 140.0, 300.0)
    assert s1.angle > 0 and s2.angle < 0 and s3.angle > 0  # right, LEFT, right
    # Table 1: angular rates 0.0333 and 0.0714 rad/s, durations 20, 24.62, 66.96 s
    assert m.speed / s1.radius == pytest.approx(0.0333, abs=5e-5)
    assert m.speed / s2.radius == pytest.approx(0.0714, abs=5e-5)
    times = [s.time(m.speed) for s in m.segments]
    assert times == pytest.approx([20.0, 24.62, 66.96, 24.62, 20.0], abs=0.005)
    assert m.duration == pytest.approx(156.2, abs=0.05)
    assert m.duration == pytest.approx(156.1908, abs=1e-4)
    # the angles: Table 1 rounded, within 0.05 deg / 0.1 deg of the printed ones
    assert math.degrees(s1.angle) == pytest.approx(TABLE1_TURN_ANGLES_DEG[0], abs=0.05)
    assert math.degrees(s2.angle) == pytest.approx(TABLE1_TURN_ANGLES_DEG[1], abs=0.1)
    assert math.degrees(m.heading_change) == pytest.approx(-180.0, abs=1e-9)


def test_teardrop_exit_runs_back_on_the_approach_line():
    m = teardrop(depth=20.0)
    j = m.joints
    t_exit = np.linspace(j[4], j[5] + 30.0, 101)
    pos, vel, psi = m.sample(t_exit)
    # approach line: through start along heading 0 (north) -> lateral offset = y
    np.testing.assert_allclose(pos[1], 0.0, atol=1e-9)
    np.testing.assert_allclose(vel[0], -10.0, atol=1e-12)
    np.testing.assert_allclose(psi, -math.pi, atol=1e-12)
    # the exit starts where the approach ended and ends at the start point
    np.testing.assert_allclose(m.sample(j[4])[0][:2], m.sample(j[1])[0][:2], atol=1e-9)
    np.testing.assert_allclose(m.end[0], m.start, atol=1e-9)


def test_teardrop_exit_line_rotated_start_and_heading():
    m = teardrop(depth=20.0, start=(100.0, -50.0), heading=math.radians(30.0))
    u = np.array([math.cos(m.heading), math.sin(m.heading)])
    n = np.array([-u[1], u[0]])
    pos, _, _ = m.sample(np.linspace(m.joints[4], m.joints[5], 11))
    offset = (pos[:2].T - np.array(m.start)) @ n
    np.testing.assert_allclose(offset, 0.0, atol=1e-9)


def test_teardrop_with_table1_printed_angles_misses_the_line_slightly():
    m = teardrop(depth=20.0, table_angles=True)
    assert math.degrees(m.heading_change) == pytest.approx(-179.99, abs=1e-9)
    times = [s.time(m.speed) for s in m.segments]
    assert times == pytest.approx([20.0, 24.5934, 66.9337, 24.5934, 20.0], abs=1e-4)
    j = m.joints
    (p0, _, _), (p1, _, _) = m.sample(j[4]), m.sample(j[5])
    assert p0[1] == pytest.approx(-0.5516, abs=1e-4)  # 0.55 m west of the approach line
    assert p1[1] == pytest.approx(-0.5865, abs=1e-4)


def test_teardrop_angles_close():
    a, b = teardrop_angles(300.0, 140.0)
    assert math.degrees(a) == pytest.approx(47.0141, abs=1e-4)
    assert math.degrees(b) == pytest.approx(-274.0282, abs=1e-4)
    assert 2 * a + b == pytest.approx(-math.pi, abs=1e-15)
    assert math.cos(a) == pytest.approx(300.0 / 440.0)


# --------------------------------------------------------------------------- TOML

def _assert_same(a: Maneuver, b: Maneuver):
    da, db = a.to_dict(), b.to_dict()
    segs_a, segs_b = da.pop("segment"), db.pop("segment")
    assert da.keys() == db.keys()
    for k in da:
        if isinstance(da[k], (int, float)):
            assert da[k] == pytest.approx(db[k], rel=1e-14, abs=1e-14)
        else:
            assert da[k] == db[k]
    assert len(segs_a) == len(segs_b)
    for sa, sb in zip(segs_a, segs_b):
        assert sa.keys() == sb.keys() and sa["kind"] == sb["kind"]
        for k in sa:
            if k != "kind":
                assert sa[k] == pytest.approx(sb[k], rel=1e-14)
    assert a.duration == pytest.approx(b.duration, rel=1e-14)


def test_dict_and_toml_round_trip(man, tmp_path):
    _assert_same(Maneuver.from_dict(man.to_dict()), man)
    f = tmp_path / "m.toml"
    f.write_text(man.to_toml())
    back = load_maneuver(f)
    _assert_same(back, man)
    t = np.linspace(0.0, man.duration, 50)
    np.testing.assert_allclose(back.sample(t)[0], man.sample(t)[0], rtol=0, atol=1e-9)


def test_round_trip_keeps_optional_keys_out_and_names():
    m = Maneuver(speed=3, segments=[Segment.straight(5)], name='a "quoted" näme')
    d = m.to_dict()
    assert "depth" not in d and "cable_length" not in d
    back = Maneuver.from_dict(d)
    assert back == m and back.name == 'a "quoted" näme' and back.depth is None
    assert hash(back) == hash(m)
    assert Maneuver.from_dict(dict(d, cable_length=240)).cable_length == 240.0


def test_examples_load():
    t90 = load_maneuver(EXAMPLES / "turn90.toml")
    _assert_same(t90, turn90())
    s = load_maneuver(EXAMPLES / "survey_180.toml")
    assert (s.name, s.speed, s.depth, s.altitude, s.cable_length) == (
        "survey_180", 10.0, None, 50.0, 240.0)
    assert s.heading_change == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(s.end[0], [1200.0, 800.0], atol=1e-9)
    assert s.duration == pytest.approx(3 * 120.0 + 2 * math.pi * 20.0)


def test_toml_defaults_name_start_heading_and_heading_in_radians(tmp_path):
    f = tmp_path / "my_path.toml"
    f.write_text('speed = 4\naltitude = 30\n[[segment]]\nkind = "straight"\nlength = 40\n')
    m = load_maneuver(f)
    assert (m.name, m.start, m.heading, m.depth) == ("my_path", (0.0, 0.0), 0.0, None)
    assert m.duration == 10.0
    m = Maneuver.from_dict({"speed": 4, "altitude": 30, "heading": 0.5,
                            "segment": [{"kind": "turn", "radius": 10, "angle": -1.0}]})
    assert m.heading == 0.5 and m.segments[0].angle == -1.0


# --------------------------------------------------------------------------- errors

BASE = """\
name = "p"
speed = 10.0
depth = 20.0
altitude = 50.0
start = [0.0, 0.0]
heading_deg = 0.0

[[segment]]
kind = "straight"
duration = 20.0

[[segment]]
kind = "turn"
radius = 200.0
angle_deg = 90.0
"""

STRAIGHT = '[[segment]]\nkind = "straight"\nduration = 20.0\n'
TURN = '[[segment]]\nkind = "turn"\nradius = 200.0\nangle_deg = 90.0\n'


def _edit(old, new):
    assert old in BASE
    return BASE.replace(old, new, 1)


CASES = {
    "unknown_top_key": (_edit("speed = 10.0", "speed = 10.0\nsped = 3"),
                        "unknown key 'sped' (did you mean 'speed'?)"),
    "unknown_top_key_no_match": (_edit("speed = 10.0", "speed = 10.0\nzzz = 3"),
                                 "unknown key 'zzz'"),
    "unknown_segment_key": (_edit("radius = 200.0", "radious = 200.0"),
                            "unknown key 'segment[1].radious' (did you mean 'radius'?)"),
    "unknown_segment_key_angle": (_edit("angle_deg = 90.0", "angle_degs = 90.0"),
                                  "unknown key 'segment[1].angle_degs' (did you mean "
                                  "'angle_deg'?)"),
    "missing_speed": (_edit("speed = 10.0\n", ""), "speed: missing"),
    "missing_altitude": (_edit("altitude = 50.0\n", ""), "altitude: missing"),
    "missing_segments": (BASE.split("[[segment]]")[0], "segment: missing"),
    "missing_kind": (_edit('kind = "turn"\n', ""),
                     'segment[1].kind: missing ("straight" or "turn")'),
    "missing_radius": (_edit("radius = 200.0\n", ""),
                       "segment[1].radius: missing (a turn needs radius [m] and angle)"),
    "missing_angle": (_edit("angle_deg = 90.0\n", ""),
                      "segment[1].angle_deg: missing (a turn needs radius [m] and angle_deg "
                      "[deg])"),
    "missing_duration": (_edit("duration = 20.0\n", ""),
                         "segment[0].duration: a straight needs exactly one of duration [s] "
                         "and length [m] (missing)"),
    "duration_and_length": (_edit("duration = 20.0", "duration = 20.0\nlength = 3.0"),
                            "segment[0].duration: a straight needs exactly one of duration "
                            "[s] and length [m], not both"),
    "angle_and_angle_deg": (_edit("angle_deg = 90.0", "angle_deg = 90.0\nangle = 1.0"),
                            "segment[1].angle_deg: give angle_deg [deg] or angle [rad], "
                            "not both"),
    "heading_twice": (_edit("heading_deg = 0.0", "heading_deg = 0.0\nheading = 0.0"),
                      "heading_deg: give heading_deg [deg] or heading [rad], not both"),
    "radius_on_straight": (_edit("duration = 20.0", "duration = 20.0\nradius = 5.0"),
                           "segment[0].radius: not a key of a straight segment"),
    "duration_on_turn": (_edit("radius = 200.0", "radius = 200.0\nduration = 5.0"),
                         "segment[1].duration: not a key of a turn (give radius and angle)"),
    "wrong_type_speed": (_edit("speed = 10.0", 'speed = "fast"'),
                         "speed: expected a number, got str 'fast'"),
    "wrong_type_bool": (_edit("altitude = 50.0", "altitude = true"),
                        "altitude: expected a number, got bool True"),
    "wrong_type_radius": (_edit("radius = 200.0", "radius = [200.0]"),
                          "segment[1].radius: expected a number, got list [200.0]"),
    "wrong_type_kind": (_edit('kind = "turn"', "kind = 3"),
                        "segment[1].kind: expected a string, got int 3"),
    "wrong_type_name": (_edit('name = "p"', "name = 3"),
                        "name: expected a non-empty string, got 3"),
    "wrong_type_start": (_edit("start = [0.0, 0.0]", "start = [0.0, 0.0, 0.0]"),
                         "start: expected a list of 2 numbers [x, y] (m), got [0.0, 0.0, 0.0]"),
    "wrong_type_start_item": (_edit("start = [0.0, 0.0]", 'start = [0.0, "a"]'),
                              "start[1]: expected a number, got str 'a'"),
    "wrong_type_segment": (BASE.split("[[segment]]")[0] + "segment = 3\n",
                           "segment: expected a non-empty array of [[segment]] tables, got 3"),
    "segment_not_table": (BASE.split("[[segment]]")[0] + "segment = [3]\n",
                          "segment[0]: expected a table, got 3"),
    "empty_segments": (BASE.split("[[segment]]")[0] + "segment = []\n",
                       "segment: expected a non-empty array of [[segment]] tables, got []"),
    "nan_speed": (_edit("speed = 10.0", "speed = nan"), "speed: must be finite, got nan"),
    "inf_depth": (_edit("depth = 20.0", "depth = inf"), "depth: must be finite, got inf"),
    "inf_heading": (_edit("heading_deg = 0.0", "heading_deg = -inf"),
                    "heading_deg: must be finite, got -inf"),
    "nan_angle": (_edit("angle_deg = 90.0", "angle_deg = nan"),
                  "segment[1].angle_deg: must be finite, got nan"),
    "inf_duration": (_edit("duration = 20.0", "duration = inf"),
                     "segment[0].duration: must be finite, got inf"),
    "negative_duration": (_edit("duration = 20.0", "duration = -1.0"),
                          "segment[0].duration: must be >= 0, got -1.0"),
    "negative_length": (_edit("duration = 20.0", "length = -5"),
                        "segment[0].length: must be >= 0, got -5.0"),
    "negative_radius": (_edit("radius = 200.0", "radius = -200.0"),
                        "segment[1].radius: must be > 0, got -200.0; turn left with a "
                        "negative angle"),
    "zero_radius": (_edit("radius = 200.0", "radius = 0.0"),
                    "segment[1].radius: a turn of zero radius is not flyable at constant "
                    "speed; got 0"),
    "negative_depth": (_edit("depth = 20.0", "depth = -3.0"), "depth: must be >= 0, got -3.0"),
    "negative_altitude": (_edit("altitude = 50.0", "altitude = -1"),
                          "altitude: must be >= 0, got -1.0"),
    "zero_speed": (_edit("speed = 10.0", "speed = 0"), "speed: must be > 0, got 0.0"),
    "negative_speed": (_edit("speed = 10.0", "speed = -10.0"), "speed: must be > 0, got -10.0"),
    "zero_cable": (_edit("depth = 20.0", "depth = 20.0\ncable_length = 0.0"),
                   "cable_length: must be > 0, got 0.0"),
    "unknown_kind": (_edit('kind = "turn"', 'kind = "trun"'),
                     "segment[1].kind: unknown kind 'trun', must be one of straight, turn "
                     "(did you mean 'turn'?)"),
    "zero_length_path": (BASE.split("[[segment]]")[0]
                         + '[[segment]]\nkind = "straight"\nlength = 0\n'
                         + '[[segment]]\nkind = "turn"\nradius = 5.0\nangle_deg = 0.0\n',
                         "segment: zero-length path: every segment has zero length at "
                         "speed = 10 m/s (segment[0].length = 0, segment[1].radius = 5, "
                         "segment[1].angle_deg = 0)"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_config_errors(case, tmp_path):
    text, message = CASES[case]
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_maneuver(f)
    assert str(err.value) == f"{f}: {message}"


def test_base_case_is_valid(tmp_path):
    f = tmp_path / "ok.toml"
    f.write_text(BASE + STRAIGHT + TURN)
    m = load_maneuver(f)
    assert len(m.segments) == 4 and m.name == "p"


def test_missing_file(tmp_path):
    f = tmp_path / "nope.toml"
    with pytest.raises(ConfigError, match=r"cannot read maneuver file .*nope\.toml: No such "
                                          "file or directory"):
        load_maneuver(f)
    with pytest.raises(ConfigError, match="cannot read maneuver file"):
        load_maneuver(tmp_path)  # a directory


@pytest.mark.parametrize("blob", [b"speed = = 3\n", b"[[segment]\n", b"speed = 10\xff\n"])
def test_not_toml(blob, tmp_path):
    f = tmp_path / "bad.toml"
    f.write_bytes(blob)
    with pytest.raises(ConfigError, match=r"bad\.toml: invalid TOML: "):
        load_maneuver(f)


def test_from_dict_not_a_table():
    with pytest.raises(ConfigError, match="maneuver: expected a table of keys, got list"):
        Maneuver.from_dict([1, 2])


@pytest.mark.parametrize("make, message", [
    (lambda: Segment("arc", radius=1.0, angle=1.0),
     "kind: must be one of straight, turn; got 'arc'"),
    (lambda: Segment.turn(10.0), "angle: give exactly one of angle [rad] and angle_deg [deg]"),
    (lambda: Segment.turn(10.0, 1.0, angle_deg=5.0),
     "angle: give exactly one of angle [rad] and angle_deg [deg]"),
    (lambda: Segment("turn", radius=10.0), "angle: missing (a turn needs radius [m] and angle)"),
    (lambda: Segment.straight(), "duration: a straight needs exactly one of duration"),
    (lambda: Maneuver(speed=1.0, segments=()), "segment: zero-length path: no segments"),
    (lambda: Maneuver(speed=1.0, segments=("straight",)),
     "segment[0]: expected a Segment, got str"),
    (lambda: Maneuver(speed=1.0, segments=(Segment.straight(1.0),), start=(0.0,)),
     "start: expected a list of 2 numbers [x, y] (m), got (0.0,)"),
    (lambda: Maneuver(speed=1.0, segments=(Segment.straight(1.0),), name=""),
     "name: expected a non-empty string, got ''"),
    (lambda: Maneuver(speed=math.nan, segments=(Segment.straight(1.0),)),
     "speed: must be finite, got nan"),
])
def test_constructor_errors(make, message):
    with pytest.raises(ConfigError) as err:
        make()
    assert str(err.value).startswith(message)


def test_single_segment_accepted_and_frozen():
    m = Maneuver(speed=2.0, segments=Segment.straight(length=10.0), depth=1.0)
    assert m.segments == (Segment.straight(length=10.0),) and m.duration == 5.0
    with pytest.raises(AttributeError):
        m.speed = 3.0  # type: ignore[misc]
    with pytest.raises(AttributeError):
        m.segments[0].radius = 3.0  # type: ignore[misc]


# --------------------------------------------------------------------------- segment classes

def test_segments_are_classes_with_the_old_constructors():
    s, t = Segment.straight(20.0), Segment.turn(200.0, angle_deg=-90.0)
    assert type(s) is Straight and type(t) is Turn
    assert isinstance(s, Segment) and isinstance(t, Segment)
    assert (s.kind, t.kind) == ("straight", "turn")
    assert Segment("straight", duration=20.0) == s == Straight(duration=20.0)
    assert Segment("turn", radius=200.0, angle=-math.pi / 2) == t
    assert Segment("straight", length=5.0, radius=None, angle=None) == Straight(length=5.0)
    # the keys of the other kind read None, as with the single class
    assert (s.radius, s.angle, s.length, t.duration, t.length) == (None,) * 5
    assert hash(s) == hash(Straight(duration=20.0))
    assert s.to_dict() == {"kind": "straight", "duration": 20.0}
    assert t.to_dict() == {"kind": "turn", "radius": 200.0, "angle_deg": -90.0}
    with pytest.raises(ConfigError, match="radius: not a key of a straight segment"):
        Segment("straight", duration=1.0, radius=3.0)
    with pytest.raises(ConfigError, match=r"length: not a key of a turn \(give radius"):
        Segment("turn", radius=3.0, angle=1.0, length=2.0)
    with pytest.raises(ConfigError, match="kind: must be one of straight, turn; got 3"):
        Segment(3, duration=1.0)


def test_one_interface_pose_curvature_distance_time_heading_change():
    v = 8.0
    for seg in (Straight(duration=5.0), Straight(length=30.0), Turn(50.0, 1.2),
                Turn(80.0, -2.0)):
        d, T = seg.distance(v), seg.time(v)
        assert d == pytest.approx(v * T)
        s = np.linspace(0.0, d, 101)
        x, y, psi = seg.pose(s, 1.0, -2.0, 0.3)
        assert (x[0], y[0], psi[0]) == pytest.approx((1.0, -2.0, 0.3))
        assert psi[-1] - psi[0] == pytest.approx(seg.heading_change)
        # arc length: the steps along the path add up to the distance
        assert np.sum(np.hypot(np.diff(x), np.diff(y))) == pytest.approx(d, rel=1e-4)
        # curvature: d psi / d s
        np.testing.assert_allclose(np.gradient(psi, s), seg.curvature(s), atol=1e-12)


def test_a_new_segment_kind_is_one_subclass(tmp_path):
    """A full circle ("loop", radius only): one subclass, and the TOML loader, the
    Maneuver and the serialisation take it."""

    class Loop(Turn):
        kind = "loop"
        toml_keys = ("radius",)
        init_keys = ("radius",)

        def __init__(self, radius=None, angle=None):
            super().__init__(radius, 2.0 * math.pi)

        def to_dict(self):
            return {"kind": "loop", "radius": self.radius}

        @classmethod
        def from_table(cls, vals):
            return cls(radius=vals.get("radius"))

    try:
        f = tmp_path / "loop.toml"
        f.write_text('speed = 10\naltitude = 50\ndepth = 5\n[[segment]]\nkind = "straight"\n'
                     'duration = 10\n[[segment]]\nkind = "loop"\nradius = 100\n')
        m = load_maneuver(f)
        assert type(m.segments[1]) is Loop and Segment("loop", radius=100.0) == m.segments[1]
        assert m.duration == pytest.approx(10.0 + 2.0 * math.pi * 100.0 / 10.0)
        np.testing.assert_allclose(m.end[0], [100.0, 0.0], atol=1e-9)
        assert m.heading_change == pytest.approx(2.0 * math.pi)
        assert load_maneuver_text(tmp_path, m.to_toml()) == m
    finally:
        del Segment._registry["loop"]


def load_maneuver_text(tmp_path, text):
    f = tmp_path / "again.toml"
    f.write_text(text)
    return load_maneuver(f)


@pytest.mark.parametrize("make, message", [
    (lambda: Maneuver(speed=10.0, segments=[Segment.straight(1e308)]),
     r"segment\[0\].duration = 1e\+308 \(start = \[0, 0\]\): the path is not finite"),
    (lambda: Maneuver(speed=10.0, segments=[Segment.straight(length=1.7e308),
                                            Segment.straight(length=1.7e308)]),
     r"segment\[1\].length = 1.7e\+308 \(start = \[0, 0\]\): the path is not finite"),
    (lambda: Maneuver(speed=10.0, segments=[Segment.turn(1e308, 1e10)]),
     r"segment\[0\].radius = 1e\+308, segment\[0\].angle_deg = 5.72958e\+11"),
    (lambda: Maneuver(speed=10.0, segments=[Segment.straight(1.0), Segment.turn(5e-324, 1.0)]),
     r"segment\[1\].radius = 4.94066e-324.*too small to compute its heading"),
    (lambda: Maneuver(speed=10.0, segments=[Segment.turn(5e-324, 1.0)]),
     r"segment: zero-length path: .* \(segment\[0\].radius = 4.94066e-324"),
    (lambda: Maneuver(speed=6.7, segments=[Segment.straight(length=5e-324)] * 2),
     r"segment: zero-length path: every segment has zero length at speed = 6.7 m/s"),
    (lambda: Maneuver(speed=1e308, segments=[Segment.straight(1.0)]),
     r"speed: must be <= 1000 m/s, got 1e\+308"),
])
def test_overflowing_paths_are_refused(make, message):
    """Found by benchmarks/fuzz_inputs.py: finite but huge or tiny values whose path
    overflows (or whose turn underflows to no time) are refused, naming the segment."""
    with pytest.raises(ConfigError, match=message):
        make()


def test_tiny_but_computable_segments_are_accepted():
    m = Maneuver(speed=20.0, depth=1.0, segments=[
        Segment.turn(500.0, 1e-310), Segment.straight(2e-313), Segment.turn(1e-300, 1.0)])
    assert m.heading_change == pytest.approx(1.0)
    assert np.all(np.isfinite(m.sample(np.linspace(-1.0, m.duration + 10.0, 5))[0]))


def test_to_toml_round_trips_any_name(tmp_path):
    """An astral character or DEL in the name: to_toml used to write JSON's ASCII escapes
    (surrogate pairs), which TOML refuses (found by the fuzz)."""
    m = Maneuver(speed=3.0, segments=[Segment.straight(5.0)], name="a\U0001f600\x7f\u0085z")
    f = tmp_path / "n.toml"
    f.write_text(m.to_toml(), encoding="utf-8")
    assert load_maneuver(f) == m


# ------------------------------------------------------------- issue 12: clothoid turns

def _numeric_path(seg, n=400_001):
    """An independent oracle: heading by the trapezoid rule on the curvature, then the
    position by the trapezoid rule on (cos, sin) of the heading, on a fine grid."""
    d = seg.distance(1.0)
    s = np.linspace(0.0, d, n)
    k = seg.curvature(s)
    psi = np.concatenate([[0.0], np.cumsum(0.5 * (k[1:] + k[:-1]) * np.diff(s))])
    c, sn = np.cos(psi), np.sin(psi)
    x = np.concatenate([[0.0], np.cumsum(0.5 * (c[1:] + c[:-1]) * np.diff(s))])
    y = np.concatenate([[0.0], np.cumsum(0.5 * (sn[1:] + sn[:-1]) * np.diff(s))])
    return s, x, y, psi


@pytest.mark.parametrize("seg", [
    Turn(140.0, -2.5, entry=60.0, exit=35.0),
    Turn(300.0, 0.8, entry=80.0),
    Turn(50.0, 3.0, exit=40.0),
    Turn(100.0, 1.0, entry=100.0, exit=100.0),  # no arc left: all clothoid
    Turn(120.0, -1.5, entry=50.0).after(1.0 / 300.0),  # a curvature reversal
], ids=["both", "entry", "exit", "no-arc", "reversal"])
def test_clothoid_pose_matches_an_independent_quadrature(seg):
    s, x, y, psi = _numeric_path(seg)
    pick = np.linspace(0, s.size - 1, 57).astype(int)
    px, py, ppsi = seg.pose(s[pick], 0.0, 0.0, 0.0)
    # the trapezoid rule's error is ~ h^2 d^2/12 |kappa|^2 ~ 1e-8 m here
    np.testing.assert_allclose(px, x[pick], rtol=0, atol=2e-7)
    np.testing.assert_allclose(py, y[pick], rtol=0, atol=2e-7)
    np.testing.assert_allclose(ppsi, psi[pick], rtol=0, atol=1e-9)
    # the end heading law: the transitions do not change the heading change
    assert ppsi[-1] == pytest.approx(seg.heading_change, abs=1e-12)
    # a unit-speed curve: the chord steps add up to the arc length (less ~ kappa^2 h^2/24)
    fx, fy, _ = seg.pose(s[::100], 0.0, 0.0, 0.0)
    assert np.sum(np.hypot(np.diff(fx), np.diff(fy))) == pytest.approx(s[-1], rel=1e-7)


def test_clothoid_entry_follows_the_series_of_the_euler_spiral():
    """From straight flight, kappa = s / A^2 with A^2 = R L_e, heading theta = s^2/(2 A^2):
    x = s sum (-1)^n theta^2n / ((4n+1)(2n)!), y = s sum (-1)^n theta^(2n+1) /
    ((4n+3)(2n+1)!) (the Fresnel integrals' power series: s - s^5/(40 A^4) + ...)."""
    r, le = 150.0, 90.0
    seg = Turn(r, 2.0, entry=le)
    a2 = r * le
    s = np.linspace(0.0, le, 31)
    x, y, psi = seg.pose(s, 0.0, 0.0, 0.0)
    th = s**2 / (2 * a2)
    xs = s * sum((-1) ** n * th ** (2 * n) / ((4 * n + 1) * math.factorial(2 * n))
                 for n in range(10))
    ys = s * sum((-1) ** n * th ** (2 * n + 1) / ((4 * n + 3) * math.factorial(2 * n + 1))
                 for n in range(10))
    np.testing.assert_allclose(x, xs, rtol=0, atol=1e-11)
    np.testing.assert_allclose(y, ys, rtol=0, atol=1e-11)
    np.testing.assert_allclose(psi, th, rtol=1e-13)
    # the arc after it: a circle of radius r about a centre fixed in the plane
    sa = np.linspace(le, le + 0.5 * r, 9)
    xa, ya, pa = seg.pose(sa, 0.0, 0.0, 0.0)
    cx, cy = xa - r * np.sin(pa), ya + r * np.cos(pa)
    np.testing.assert_allclose(cx, cx[0], atol=1e-9)
    np.testing.assert_allclose(cy, cy[0], atol=1e-9)


def test_clothoid_turn_lengths_and_curvature():
    seg = Turn(200.0, math.radians(90.0), entry=50.0, exit=30.0)
    k = 1.0 / 200.0
    arc = (math.radians(90.0) - 0.5 * k * 50.0 - 0.5 * k * 30.0) * 200.0
    assert seg.distance(10.0) == pytest.approx(50.0 + arc + 30.0)
    assert seg.time(10.0) == pytest.approx(seg.distance(10.0) / 10.0)
    np.testing.assert_allclose(seg.curvature(np.array([0.0, 25.0, 50.0, 60.0])),
                               [0.0, 0.5 * k, k, k])
    assert seg.curvature(np.array([seg.distance(1.0)]))[0] == pytest.approx(0.0, abs=1e-15)
    assert seg.end_curvature == 0.0 and Turn(200.0, 1.0).end_curvature == k
    s = np.linspace(0.0, seg.distance(1.0), 20001)
    _, _, psi = seg.pose(s, 0.0, 0.0, 0.0)
    # (at the kinks of kappa(s) the central difference is off by ~ slope * step / 4)
    np.testing.assert_allclose(np.gradient(psi, s)[1:-1], seg.curvature(s)[1:-1], atol=2e-6)
    # left: the mirror image
    left = Turn(200.0, -math.radians(90.0), entry=50.0, exit=30.0)
    xl, yl, pl = left.pose(s, 0.0, 0.0, 0.0)
    xr, yr, pr = seg.pose(s, 0.0, 0.0, 0.0)
    np.testing.assert_allclose((xl, yl, pl), (xr, -yr, -pr), atol=1e-12)


def test_transitions_longer_than_the_angle_are_refused():
    with pytest.raises(ConfigError, match="entry: the clothoid entry .* more than the turn's "
                       "angle_deg = 10"):
        Segment.turn(100.0, angle_deg=10.0, entry=20.0, exit=20.0)
    Segment.turn(100.0, angle_deg=math.degrees(0.4), entry=40.0, exit=40.0)  # just fits
    with pytest.raises(ConfigError, match=r"segment\[1\]\.entry: the clothoid entry"):
        Maneuver(speed=10.0, depth=5.0, segments=(
            Segment.turn(100.0, angle_deg=90.0), Segment.turn(100.0, angle_deg=10.0,
                                                              entry=30.0)))
    with pytest.raises(ConfigError, match="entry: must be >= 0"):
        Segment.turn(100.0, angle_deg=10.0, entry=-1.0)


def test_clothoid_maneuver_curvature_is_continuous():
    for m in (teardrop(depth=20.0, clothoid=50.0), turn90(depth=10.0, clothoid=40.0)):
        t = np.linspace(-3.0, m.duration + 3.0, 200_001)
        k = m.curvature_at(t)
        # continuous: no jump bigger than the largest slope times the step
        assert np.max(np.abs(np.diff(k))) < 1e-5
        # and the curvature is that of the sampled path: |dpsi/dt| / v
        _, vel, psi = m.sample(t)
        np.testing.assert_allclose(np.gradient(psi, t)[1:-1] / m.speed, k[1:-1], atol=1e-6)
    paper = teardrop(depth=20.0)
    assert np.max(np.abs(np.diff(paper.curvature_at(np.linspace(0, 150, 20001))))) > 0.01


def test_clothoid_teardrop_closes_and_tends_to_the_papers():
    for length in (20.0, 50.0, 100.0):
        m = teardrop(depth=20.0, clothoid=length)
        assert m.heading_change == pytest.approx(-math.pi, abs=1e-12)
        np.testing.assert_allclose(m.end[0], [0.0, 0.0], atol=1e-6)
        # symmetric curvature along the path
        s = np.linspace(0.0, m.length, 2001)
        t = np.interp(s, np.cumsum(np.r_[0, np.full(2000, m.length / 2000)]),
                      np.linspace(0.0, m.duration, 2001))
        k = m.curvature_at(t)
        np.testing.assert_allclose(k, k[::-1], atol=1e-9)
    # short transitions: the paper's path
    paper, near = teardrop(depth=20.0), teardrop(depth=20.0, clothoid=0.01)
    t = np.linspace(0.0, paper.duration, 501)
    np.testing.assert_allclose(near.sample(t)[0], paper.sample(t)[0], atol=0.02)
    assert teardrop(clothoid=None) == paper.with_depth(None)  # the paper's by default
    with pytest.raises(ConfigError, match="clothoid: .*table_angles"):
        teardrop(clothoid=10.0, table_angles=True)


# ---------------------------------------------------------- issue 12: speed and depth

def _profile_maneuver():
    return Maneuver(speed=10.0, depth=15.0, segments=(
        Segment.straight(10.0),
        Segment.straight(length=150.0, speed=5.0, depth=20.0),   # slow down and dip
        Segment.turn(120.0, angle_deg=90.0, entry=30.0, exit=30.0),  # carry on at 5 m/s
        Segment.straight(12.0, speed=8.0),                       # speed up, by duration
        Segment.turn(200.0, angle_deg=-45.0, depth=12.0, speed=8.0),  # climb
        Segment.straight(length=20.0)), name="profiles")


def test_speed_profile_time_is_the_integral_of_ds_over_v():
    m = _profile_maneuver()
    v = m.speeds
    np.testing.assert_allclose(v, [10.0, 10.0, 5.0, 5.0, 8.0, 8.0, 8.0])
    # an independent quadrature of t = int ds / v(s), v linear in s
    s = np.linspace(0.0, 150.0, 200_001)
    inv_v = 1.0 / (10.0 + (5.0 - 10.0) * s / 150.0)
    t_num = np.sum(0.5 * (inv_v[1:] + inv_v[:-1]) * np.diff(s))
    j = m.joints
    assert j[2] - j[1] == pytest.approx(t_num, rel=1e-9)
    # a straight of a duration ends where the mean of the speed over time puts it
    assert j[4] - j[3] == pytest.approx(12.0, abs=1e-12)
    tt = np.linspace(j[3], j[4], 100_001)
    vt = m.speed_at(tt)
    length = np.sum(0.5 * (vt[1:] + vt[:-1]) * np.diff(tt))
    seg_len = m.segments[3].distance(5.0, 8.0)
    assert length == pytest.approx(seg_len, rel=1e-9)
    assert m.length == pytest.approx(100.0 + 150.0 + m.segments[2].distance(5.0) + seg_len
                                     + 200.0 * math.pi / 4 + 20.0)


def test_speed_and_depth_are_linear_in_arc_length_and_the_velocity_is_their_rate():
    m = _profile_maneuver()
    t = np.linspace(0.0, m.duration, 60_001)
    pos, vel, psi = m.sample(t)
    speed = m.speed_at(t)
    np.testing.assert_allclose(np.hypot(vel[0], vel[1]), speed, rtol=1e-12)
    np.testing.assert_allclose(vel[0], speed * np.cos(psi), atol=1e-12)
    # the velocity is the derivative of the position (z too: dz/dt, which jumps at joints)
    dp = np.gradient(pos, t, axis=1)
    away = np.min(np.abs(t[:, None] - m.joints[None, :]), axis=1) > 2 * (t[1] - t[0])
    np.testing.assert_allclose(dp[:, away], vel[:, away], atol=2e-6)
    # arc length from the sampled path; speed and depth are linear in it on each segment
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(pos[0]), np.diff(pos[1])))])
    j = m.joints
    on = (t > j[1] + 1e-6) & (t < j[2] - 1e-6)
    s1 = s - np.interp(j[1], t, s)
    np.testing.assert_allclose(speed[on], 10.0 - 5.0 * s1[on] / 150.0, atol=1e-4)
    np.testing.assert_allclose(pos[2][on], 15.0 + 5.0 * s1[on] / 150.0, atol=1e-5)
    on = (t > j[4] + 1e-6) & (t < j[5] - 1e-6)
    s4 = s - np.interp(j[4], t, s)
    np.testing.assert_allclose(pos[2][on], 20.0 - 8.0 * s4[on] / (200.0 * math.pi / 4),
                               atol=1e-5)
    # carried on: 20 m and 5 m/s on the turn, 12 m and 8 m/s after the end
    on = (t > j[2]) & (t < j[3])
    assert np.all(pos[2][on] == 20.0) and np.allclose(speed[on], 5.0)
    p_end, v_end, _ = m.sample(m.duration + 5.0)
    assert p_end[2] == 12.0 and np.hypot(*v_end[:2]) == pytest.approx(8.0) and v_end[2] == 0
    assert m.max_speed == 10.0 and m.min_speed == 5.0 and m.end_speed == 8.0
    assert m.speed_at(-1.0) == 10.0 and isinstance(m.speed_at(3.0), float)


def test_profiles_continuous_at_joints():
    m = _profile_maneuver()
    for tj in m.joints:
        (p0, v0, h0), (p1, v1, h1) = m.sample(tj - 1e-9), m.sample(tj + 1e-9)
        np.testing.assert_allclose(p1, p0, atol=1e-7)
        np.testing.assert_allclose(v1[:2], v0[:2], atol=1e-7)  # dz/dt may jump
        assert h1 == pytest.approx(h0, abs=1e-9)


def test_profiles_round_trip_toml(tmp_path):
    m = dataclasses.replace(_profile_maneuver(), start_turn_radius=-250.0)
    again = load_maneuver_text(tmp_path, m.to_toml())
    assert again == m
    t = np.linspace(-2.0, m.duration + 2.0, 301)
    np.testing.assert_allclose(again.sample(t)[0], m.sample(t)[0], atol=1e-9)
    d = m.to_dict()
    assert d["segment"][1] == {"kind": "straight", "length": 150.0, "depth": 20.0,
                               "speed": 5.0}
    assert d["segment"][2]["entry"] == 30.0 and d["start_turn_radius"] == -250.0
    assert "entry" not in teardrop().to_dict()["segment"][1]


def test_the_papers_maneuvers_are_unchanged_by_the_profiles():
    """No profile given: the same floats as constant speed and depth."""
    m = teardrop(depth=20.0)
    t = np.linspace(-5.0, m.duration + 5.0, 3001)
    pos, vel, psi = m.sample(t)
    assert np.all(pos[2] == 20.0) and np.all(vel[2] == 0.0)
    np.testing.assert_array_equal(m.speed_at(t), np.full_like(t, 10.0))
    times = [s.time(10.0) for s in m.segments]
    np.testing.assert_array_equal(np.diff(m.joints), np.diff(np.cumsum([0.0, *times])))


@pytest.mark.parametrize("text, message", [
    ('kind = "straight"\nduration = 5\nspeed = 0', r"segment\[0\]\.speed: must be > 0"),
    ('kind = "straight"\nduration = 5\nspeed = 2000', r"segment\[0\]\.speed: must be <= 1000"),
    ('kind = "straight"\nduration = 5\ndepth = -1', r"segment\[0\]\.depth: must be >= 0"),
    ('kind = "turn"\nradius = 100\nangle_deg = 90\nexit = -3', r"segment\[0\]\.exit: must be"),
    ('kind = "straight"\nduration = 5\nentry = 3', r"segment\[0\]\.entry: not a key of a "
     "straight"),
    ('kind = "turn"\nradius = 100\nangle_deg = 90\nspeeed = 3', "did you mean 'speed'"),
    ('kind = "turn"\nradius = 100\nangle_deg = 90\nentry = "long"', r"segment\[0\]\.entry: "
     "expected a number"),
])
def test_profile_key_errors(text, message, tmp_path):
    f = tmp_path / "m.toml"
    f.write_text(f"speed = 10\naltitude = 50\n[[segment]]\n{text}\n")
    with pytest.raises(ConfigError, match=message):
        load_maneuver(f)


def test_start_turn_radius():
    m = Maneuver(speed=10.0, depth=10.0, start_turn_radius=200.0,
                 segments=(Segment.turn(200.0, angle_deg=45.0),))
    assert m.start_curvature == 1.0 / 200.0
    # before t = 0 the path is the start circle, continuing smoothly backwards
    t = np.linspace(-20.0, m.duration, 2001)
    pos, _, psi = m.sample(t)
    centre = np.array([0.0, 200.0])
    np.testing.assert_allclose(np.hypot(pos[0] - centre[0], pos[1] - centre[1]), 200.0,
                               atol=1e-9)
    assert m.curvature_at(-5.0) == 1.0 / 200.0
    # a clothoid entry starts from the start turn's curvature
    e = Maneuver(speed=10.0, depth=10.0, start_turn_radius=-150.0,
                 segments=(Segment.turn(300.0, angle_deg=30.0, entry=40.0),))
    assert e.curvature_at(0.0) == pytest.approx(-1.0 / 150.0)
    assert e.curvature_at(4.0) == pytest.approx(1.0 / 300.0)
    for bad, msg in ((0.0, "start_turn_radius: must be nonzero"),
                     (math.inf, "start_turn_radius: must be finite"),
                     ("big", "start_turn_radius: expected a number")):
        with pytest.raises(ConfigError, match=msg):
            Maneuver(speed=10.0, segments=(Segment.straight(1.0),), start_turn_radius=bad)


# --------------------------------------------- issue 12: the inverse simulation's start

def _in_turn(start_turn_radius, radius=200.0, depth=None):
    return Maneuver(speed=10.0, segments=(Segment.turn(radius, 2.0),), depth=depth,
                    start_turn_radius=start_turn_radius, cable_length=240.0, name="in_turn")


def test_a_start_in_a_steady_turn_has_no_transient(cfg):
    """Started from the steady-turn trim (trim_turn and its coupled state, IS1 warm-started
    with the turn's hook velocity), the inverse simulation of a 200 m turn stays in that
    turn: the sonar on its path from t = 0 and the helicopter at the trim's bank and turn
    rate. From the straight-flight trims the same path cannot even be started."""
    import helitow

    res = helitow.inverse_simulate(cfg, _in_turn(200.0), duration=8.0)
    assert res.success, res.message
    assert res.sonar_error.max() < 0.02  # measured 0.001 m
    trim = helitow.trim_turn(cfg.replace(cable={"length": 240.0}), 10.0, 200.0)
    np.testing.assert_allclose(res.euler[0], trim.bank, atol=math.radians(0.1))
    lay = res.labels["x"]
    r_b = res.arrays["x"][lay.index("heli.r_b")]
    np.testing.assert_allclose(r_b, r_b[0], atol=math.radians(0.05))
    np.testing.assert_allclose(res.controls[:, -1], trim.heli.controls, atol=math.radians(0.1))
    # the desired depth of a start in a turn is the turn trim's
    assert res.sonar_des[2][0] == pytest.approx(trim.sonar_depth, abs=0.01)
    straight = helitow.inverse_simulate(cfg, _in_turn(None), duration=8.0)
    assert not straight.success or straight.sonar_error.max() > 10 * res.sonar_error.max()


def test_the_inverse_desired_depth_is_the_profile(cfg):
    """The result's desired sonar (what the depth error and the verdict's tracking_depth
    are measured against) is the maneuver's sample, z on the depth profile."""
    import helitow

    man = Maneuver(speed=10.0, depth=18.0, segments=(
        Segment.straight(length=10.0, depth=19.0), Segment.straight(length=100.0, depth=25.0)))
    res = helitow.inverse_simulate(cfg, man, duration=1.0)
    assert res.success, res.message
    np.testing.assert_array_equal(res.sonar_des, man.sample(res.t)[0])
    np.testing.assert_allclose(res.sonar_des[2], 18.0 + res.t)  # 1 m over 10 m at 10 m/s
    np.testing.assert_allclose(res.sonar_depth_error, res.sonar[2] - res.sonar_des[2])


def test_issue12_examples_load():
    m = load_maneuver(EXAMPLES / "slow_down_turn.toml")
    np.testing.assert_allclose(m.speeds, [10.0, 10.0, 5.0, 5.0, 5.0, 5.0])
    assert m.joints[2] - m.joints[1] == pytest.approx(300.0 * math.log(2.0) / 5.0)
    assert m.heading_change == pytest.approx(math.pi / 2)
    t = load_maneuver(EXAMPLES / "in_turn.toml")
    assert t.start_turn_radius == 200.0 and t.curvature_at(0.0) == 1.0 / 200.0
    assert t.curvature_at(t.duration) == 0.0


def test_campaign_turn_override_keeps_clothoids_and_profiles():
    from helitow.campaign import _with_turns

    m = turn90(clothoid=50.0)
    m2 = _with_turns(m, 300.0, 60.0)
    turns = [s for s in m2.segments if s.kind == "turn"]
    assert [(s.radius, s.entry, s.exit) for s in turns] == [(300.0, 50.0, 50.0)]
    assert math.isclose(abs(turns[0].angle), math.radians(60.0))


@pytest.mark.parametrize("bad", ["-3", "nan", "0"])
def test_teardrop_clothoid_flag_rejects_bad_lengths(bad, tmp_path, capsys):
    from helitow.cli import main

    assert main(["teardrop", "--clothoid", bad, "--out", str(tmp_path / "o")]) == 2
    assert "--clothoid" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_no_times_give_empty_samples():
    """An empty array of times gives empty arrays of the same layout (no reduction over
    nothing)."""
    m = teardrop().with_depth(30.0)
    pos, vel, psi = m.sample(np.array([]))
    assert pos.shape == vel.shape == (3, 0) and psi.shape == (0,)
    assert m.speed_at(np.array([])).shape == m.curvature_at(np.array([])).shape == (0,)
