"""``helitow animate``: a short inverse run rendered to a GIF (frame count, timing, mode),
the cable geometry (split at the sea surface, parked nodes) and the input errors."""

import math
import os
import stat

import helitow
import helitow.animation as anim
import numpy as np
import pytest
from helitow.cli import main
from helitow.maneuvers import Maneuver, Segment
from helitow.results import InverseResult
from helitow.states import StateLayout
from PIL import Image


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A 2 s inverse run (11 samples at 0.2 s) saved as ``helitow run --out`` saves it."""
    cfg = helitow.load_config()
    res = helitow.inverse_simulate(cfg, Maneuver(speed=10.0, segments=(Segment.straight(3.0),)),
                                   duration=2.0)
    d = tmp_path_factory.mktemp("run")
    res.save(d / "result.npz")
    return d


@pytest.fixture(scope="module")
def res(run_dir):
    return helitow.load_result(run_dir / "result.npz")


def _frames(path):
    with Image.open(path) as im:
        assert im.format == "GIF"
        durations = []
        for k in range(im.n_frames):
            im.seek(k)
            durations.append(im.info["duration"])
        return im.n_frames, im.size, durations


def test_frames_follow_speedup_and_fps(res, run_dir, tmp_path):
    # step speedup / fps = 0.5 s over 2 s: t = 0, 0.5, 1, 1.5, 2 (nearest samples)
    n_t = res.t.size
    span = res.t[-1] - res.t[0]
    want = math.floor(span * 2.0 / 1.0 + 1e-9) + 1
    out = helitow.animate(run_dir, tmp_path / "a.gif", fps=2.0, speedup=1.0)
    assert out == os.fspath(tmp_path / "a.gif")
    n, size, durations = _frames(out)
    assert n == want == 5
    assert size == (800, 540)
    assert durations[0] == 500 and durations[-1] >= 500  # 1 / fps; the last one held
    idx = anim.frame_indices(res.t, 2.0, speedup=1.0)
    assert np.allclose(res.t[idx], [0.0, 0.5, 1.0, 1.5, 2.0], atol=0.5 * 0.2 + 1e-9)
    # every 4th sample, and the last one
    assert list(anim.frame_indices(res.t, 15.0, every=4)) == [0, 4, 8, n_t - 1]


def test_default_output_in_the_run_directory_and_umask_mode(run_dir):
    old = os.umask(0o027)
    try:
        out = helitow.animate(run_dir, every=5)  # default name, gif
    finally:
        os.umask(old)
    assert out == os.path.join(run_dir, "animation.gif")
    assert stat.S_IMODE(os.stat(out).st_mode) == 0o640
    assert _frames(out)[0] == 3  # samples 0, 5, 10
    assert not [p for p in os.listdir(run_dir) if p.startswith(".tmp-")]


@pytest.mark.parametrize("view", ["follow", "fixed"])
def test_views_render(res, tmp_path, view):
    out = helitow.animate(res, tmp_path / f"{view}.gif", view=view, every=10)
    assert _frames(out)[0] == 2


def test_cable_runs_from_the_hook_through_the_nodes_to_the_sonar(res):
    s = anim._scene(res)
    lay = StateLayout(res.labels["x"])
    k = res.t.size - 1
    pts = anim._cable_points(s, k)
    nodes = res.arrays["x"][lay.node_position][:, :, k]  # NED (N-1, 3)
    assert len(pts) == lay.n_elements + 1
    np.testing.assert_allclose(pts[0], anim._enu(res.hook[:, k]))
    np.testing.assert_allclose(pts[1:-1], anim._enu(nodes.T).T)
    np.testing.assert_allclose(pts[-1], anim._enu(res.sonar[:, k]))
    fr = anim._Frames(s, anim._view(s, "chase", 20.0), dpi=50, elev=22.0, azim=20.0)
    fr.update(k)
    air = np.array(fr.lines["air"].get_data_3d()).T
    water = np.array(fr.lines["water"].get_data_3d()).T
    assert res.sonar[2, k] > 0 and res.hook[2, k] < 0  # the sonar under water, hook above
    np.testing.assert_allclose(air[0], pts[0])
    np.testing.assert_allclose(water[~np.isnan(water[:, 0])][-1], pts[-1])
    assert fr.rgb().shape == (270, 400, 3)


def _length(poly):
    seg = np.diff(poly, axis=0)
    return float(np.nansum(np.linalg.norm(seg, axis=1)))


def test_split_at_the_surface_keeps_the_line_and_sides():
    rng = np.random.default_rng(1)
    pts = np.cumsum(rng.normal(size=(30, 3)) * [5.0, 5.0, 8.0], axis=0)
    pts[5] = pts[4]  # coincident points and points on the surface
    pts[9, 2] = 0.0
    air, water = anim._split_at_surface(pts)
    assert np.nanmin(air[:, 2]) >= -1e-12 and np.nanmax(water[:, 2]) <= 1e-12
    assert math.isclose(_length(air) + _length(water), _length(pts), rel_tol=1e-12)
    # all in the air: one piece, nothing in the water
    up = pts - [0.0, 0.0, pts[:, 2].min() - 1.0]
    air, water = anim._split_at_surface(up)
    assert water.shape == (0, 3) and math.isclose(_length(air), _length(up))


def test_parked_nodes_and_a_cable_length_series(res, tmp_path):
    """A winch run: inactive nodes parked on the suspension point are one point, the cable
    length is shown."""
    lay = StateLayout(res.labels["x"])
    x = res.arrays["x"].copy()
    for i in (0, 1):  # the two top inner nodes parked at the hook
        x[lay.node_position[i]] = res.hook
    arrays = {**res.arrays, "x": x, "cable_length": np.linspace(240.0, 200.0, res.t.size)}
    winch = InverseResult(res.t, arrays, {**res.labels, "cable_length": ("cable_length_m",)},
                          metadata=res.metadata)
    s = anim._scene(winch)
    pts = anim._cable_points(s, 3)
    assert len(pts) == lay.n_elements + 1 - 2
    fr = anim._Frames(s, anim._view(s, "follow", -60.0), dpi=50, elev=22.0, azim=-60.0)
    fr.update(3)
    assert "cable  228.0 m" in fr.stamp.get_text()
    assert _frames(helitow.animate(winch, tmp_path / "w.gif", every=5))[0] == 3


def test_samples_that_are_not_finite_are_left_out(res, tmp_path):
    """A run that diverged may end on a non-finite state: the frames stop before it."""
    x = res.arrays["x"].copy()
    x[:, -2:] = np.nan
    sonar = res.arrays["sonar"].copy()
    sonar[:, -2:] = np.inf
    bad = InverseResult(res.t, {**res.arrays, "x": x, "sonar": sonar}, res.labels,
                        metadata=res.metadata)
    assert anim._scene(bad).t.size == res.t.size - 2
    assert _frames(helitow.animate(bad, tmp_path / "nan.gif", view="chase", every=4))[0] == 3
    x[:] = np.nan
    with pytest.raises(anim.AnimationError, match="no sample with finite positions"):
        helitow.animate(bad, tmp_path / "nan.gif")


def test_bad_input_names_the_problem(res, run_dir, tmp_path, capsys, monkeypatch):
    def err(*argv):
        assert main(["animate", *argv]) == 2
        return capsys.readouterr().err

    assert "no such directory" in err(str(tmp_path / "missing"))
    empty = tmp_path / "empty"
    empty.mkdir()
    assert "no result.npz" in err(str(empty))
    assert "invalid choice: 'avi'" in err(str(run_dir), "--format", "avi")
    assert "--fps" in err(str(run_dir), "--fps", "0")
    assert "--every" in err(str(run_dir), "--every", "0")
    assert "not allowed with" in err(str(run_dir), "--every", "2", "--speedup", "3")
    assert "is a directory" in err(str(run_dir), "--out", str(tmp_path))
    assert "does not match" in err(str(run_dir), "--format", "gif", "--out",
                                   str(tmp_path / "a.mp4"))
    import matplotlib

    monkeypatch.setitem(matplotlib.rcParams, "animation.ffmpeg_path", str(tmp_path / "nope"))
    assert "needs ffmpeg, which is not installed" in err(str(run_dir), "--format", "mp4")
    with pytest.raises(anim.AnimationError, match="format: unknown format 'avi'"):
        helitow.animate(res, tmp_path / "x", fmt="avi")
    with pytest.raises(anim.AnimationError, match="speedup and every"):
        helitow.animate(res, tmp_path / "x.gif", speedup=2.0, every=3)
    with pytest.raises(anim.AnimationError, match="out: needed"):
        helitow.animate(res)
    tow = helitow.TowResult(res.t, {}, {}, metadata={})
    with pytest.raises(anim.AnimationError, match="inverse-simulation result is needed"):
        helitow.animate(tow, tmp_path / "x.gif")
    assert not list(tmp_path.glob("x*")) and not list(tmp_path.glob(".tmp-*"))


def test_cli_writes_the_animation(run_dir, tmp_path, capsys):
    out = tmp_path / "cli.gif"
    assert main(["animate", str(run_dir), "--out", str(out), "--every", "5",
                 "--view", "follow", "--azim", "-30"]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    assert _frames(out)[0] == 3


def test_one_frame_as_png(res, run_dir, tmp_path, capsys):
    out = helitow.animate(res, tmp_path / "f.png", at=1.05, dpi=50)
    with Image.open(out) as im:
        assert im.format == "PNG" and im.size == (400, 270)
    s = anim._scene(res)
    fr = anim._Frames(s, anim._view(s, "chase", 20.0), dpi=50, elev=22.0, azim=20.0)
    fr.update(int(np.argmin(np.abs(res.t - 1.05))))
    assert fr.stamp.get_text().startswith("t =    1.0 s")  # the nearest sample
    assert main(["animate", str(run_dir), "--format", "png", "--out",
                 str(tmp_path / "g.png")]) == 0
    capsys.readouterr()
    assert main(["animate", str(run_dir), "--at", "nan"]) == 2
    assert "--at: must be a finite number" in capsys.readouterr().err
    with pytest.raises(anim.AnimationError, match="at: the time of a single frame"):
        helitow.animate(res, tmp_path / "x.gif", at=1.0)


@pytest.mark.skipif(not anim.ffmpeg_available(), reason="ffmpeg is not installed")
def test_mp4_with_ffmpeg(res, tmp_path):
    out = helitow.animate(res, tmp_path / "a.mp4", every=5)
    with open(out, "rb") as fh:
        assert fh.read(12)[4:8] == b"ftyp"


def test_help_is_plain_text(capsys):
    with pytest.raises(SystemExit) as e:
        main(["animate", "--help"])
    assert e.value.code == 0
    text = capsys.readouterr().out
    assert text.startswith("usage: helitow animate") and "`" not in text
    for opt in ("--out", "--format", "--fps", "--speedup", "--every", "--view", "--at"):
        assert opt in text
