"""Animation of an inverse simulation: the helicopter, the cable's nodes and the sonar in
3-D, with the desired sonar path, the track flown so far and the sea surface.

``animate(result_or_dir, out)`` renders a result (an :class:`InverseResult`, a
``result.npz`` or the directory ``helitow teardrop/run --out DIR`` wrote) to a GIF (through
Pillow) or an MP4 (through ffmpeg, where it is installed). The plot axes are east, north
and up (NED with -z up), equally scaled. The cable is read through the result's own
:class:`~helitow.states.StateLayout` (inner nodes may coincide: a winch parks its
inactive nodes at the suspension point), and drawn from the suspension point through the
nodes to the sonar, its part in the air apart from its part in the water.

Frames are drawn by updating the artists' data on one figure (no re-creation), at
``speedup`` simulated seconds per animation second (or one frame per ``every`` stored
samples), ``fps`` frames per second, plus the last sample.
"""

from __future__ import annotations

import math
import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import HelitowError
from .results import InverseResult, Result, atomic_write, load_result
from .states import StateLayout

__all__ = ["animate", "AnimationError", "FORMATS", "VIEWS", "ffmpeg_available",
           "frame_indices"]

#: "png" is one frame (``at``), for a figure.
FORMATS = ("gif", "mp4", "png")
#: "follow": a box of fixed size centred between the suspension point and the sonar, the
#: camera fixed; "chase": the same box, the camera turning with the cable so that it is
#: seen from its right side (``azim`` then from the cable's right, degrees towards aft);
#: "fixed": the whole run in one box.
VIEWS = ("follow", "chase", "fixed")

#: Sizes of the helicopter glyph [m] along the body x axis: nose, tail rotor (UH-60A:
#: 19.8 m from the rotor hub to the tail rotor; a sketch, not a model).
_NOSE, _TAIL = 7.0, -12.0
#: Relative tolerance under which two consecutive cable points are one (parked nodes).
_SAME = 1e-9


class AnimationError(HelitowError, ValueError):
    """Bad input to :func:`animate`; the message names the argument."""


def ffmpeg_available() -> bool:
    """Whether matplotlib finds the ffmpeg program (``animation.ffmpeg_path``)."""
    import matplotlib as mpl

    return shutil.which(str(mpl.rcParams["animation.ffmpeg_path"])) is not None


# --------------------------------------------------------------------------- frames

def frame_indices(t: np.ndarray, fps: float, speedup: float | None = None,
                  every: int | None = None) -> np.ndarray:
    """Indices into ``t`` of the frames: the samples nearest ``t0 + k * speedup / fps``
    (k = 0, 1, ... up to the last sample), or every ``every``-th sample; the last sample
    is always the last frame."""
    t = np.asarray(t, dtype=float)
    n = t.size
    if n == 0:
        raise AnimationError("the result has no samples")
    if every is not None:
        idx = np.arange(0, n, every)
    else:
        assert speedup is not None
        step = speedup / fps
        want = t[0] + step * np.arange(int(math.floor((t[-1] - t[0]) / step + 1e-9)) + 1)
        idx = np.clip(np.searchsorted(t, want), 0, n - 1)
        prev = np.clip(idx - 1, 0, n - 1)
        idx = np.where(np.abs(t[prev] - want) <= np.abs(t[idx] - want), prev, idx)
        idx = np.unique(idx)
    if idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    return idx


def _check(fmt: str, fps: float, speedup: float | None, every: int | None, view: str,
           dpi: float) -> None:
    if fmt not in FORMATS:
        raise AnimationError(f"format: unknown format {fmt!r}; one of {', '.join(FORMATS)}")
    if view not in VIEWS:
        raise AnimationError(f"view: unknown view {view!r}; one of {', '.join(VIEWS)}")
    for name, v in (("fps", fps), ("speedup", speedup), ("dpi", dpi)):
        if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise AnimationError(f"{name}: must be a finite number > 0, got {v!r}")
    if every is not None and (isinstance(every, bool) or not isinstance(every, int)
                              or every < 1):
        raise AnimationError(f"every: must be an integer >= 1, got {every!r}")
    if speedup is not None and every is not None:
        raise AnimationError("speedup and every: give one of them, not both")
    if fmt == "mp4" and not ffmpeg_available():
        raise AnimationError("format 'mp4' needs ffmpeg, which is not installed (not found "
                             "on PATH); install it or use the format 'gif'")


# --------------------------------------------------------------------------- data

def _enu(p: np.ndarray) -> np.ndarray:
    """NED (3, ...) to the plot's east, north, up."""
    return np.stack([p[1], p[0], -p[2]])


@dataclass
class _Scene:
    """What the frames show, in plot axes (east, north, up) [m], time-last."""

    t: np.ndarray
    heli: np.ndarray          # (3, n) helicopter CG
    euler: np.ndarray         # (3, n) roll, pitch, yaw [rad]
    hook: np.ndarray          # (3, n) suspension point
    nodes: np.ndarray         # (N-1, 3, n) inner cable nodes
    sonar: np.ndarray         # (3, n)
    sonar_des: np.ndarray     # (3, n)
    tension: np.ndarray       # (n,) [N]
    cable_length: np.ndarray | None
    rotor_radius: float
    title: str
    verdict: str


def _verdict_line(res: InverseResult) -> str:
    try:
        s = res.summary()
    except (KeyError, TypeError, ValueError):  # a result without its configuration
        return ""
    line = f"verdict: {s['verdict']}"
    if s["verdict"] == "feasible":
        return f"{line} (limiting factor: {s['limiting_factor']})"
    return f"{line}: {s['reasons'][0]}" if s["reasons"] else line


def _scene(res: Result) -> _Scene:
    if not isinstance(res, InverseResult):
        raise AnimationError(f"result: an inverse-simulation result is needed (helitow "
                             f"teardrop / run), got a {type(res).__name__}")
    need = ("x", "sonar", "sonar_des", "hook", "euler", "tension")
    missing = [k for k in need if k not in res.arrays]
    if missing:
        raise AnimationError(f"result: arrays {', '.join(missing)} missing")
    lay = StateLayout(res.labels["x"])
    x = res.arrays["x"]
    cfg = res.metadata.get("config", {})
    radius = float(cfg.get("helicopter", {}).get("main_rotor", {}).get("radius", 8.178))
    length = res.arrays.get("cable_length")
    if length is not None:
        length = np.asarray(length, dtype=float).reshape(-1)
    man = res.metadata.get("maneuver", {})
    name = man.get("name", "") if isinstance(man, dict) else ""
    n = cfg.get("cable", {}).get("n_elements", lay.n_elements)
    return _finite_samples(_Scene(
        t=res.t, heli=_enu(x[lay.heli_position]), euler=res.euler, hook=_enu(res.hook),
        nodes=np.stack([_enu(x[ix]) for ix in lay.node_position]) if lay.n_elements > 1
        else np.zeros((0, 3, res.t.size)),
        sonar=_enu(res.sonar), sonar_des=_enu(res.sonar_des),
        tension=np.linalg.norm(res.tension, axis=0), cable_length=length,
        rotor_radius=radius, title=f"{name or 'inverse simulation'} (N = {n})",
        verdict=_verdict_line(res)))


def _finite_samples(s: _Scene) -> _Scene:
    """The scene without the samples whose positions or attitude are not finite (the last
    step of a run that diverged)."""
    arrays = [s.heli, s.euler, s.hook, s.sonar, s.sonar_des, s.nodes.reshape(-1, s.t.size)]
    ok = np.all([np.isfinite(a).all(axis=0) for a in arrays], axis=0) & np.isfinite(s.t)
    if ok.all():
        return s
    if not ok.any():
        raise AnimationError("result: no sample with finite positions to draw")
    return _Scene(t=s.t[ok], heli=s.heli[:, ok], euler=s.euler[:, ok], hook=s.hook[:, ok],
                  nodes=s.nodes[:, :, ok], sonar=s.sonar[:, ok], sonar_des=s.sonar_des[:, ok],
                  tension=s.tension[ok],
                  cable_length=None if s.cable_length is None else s.cable_length[ok],
                  rotor_radius=s.rotor_radius, title=s.title, verdict=s.verdict)


def _cable_points(s: _Scene, k: int) -> np.ndarray:
    """(m, 3) the suspension point, the inner nodes and the sonar at sample k, without
    points that coincide with the one before (parked nodes)."""
    pts = np.vstack([s.hook[:, k], s.nodes[:, :, k], s.sonar[:, k]])
    scale = 1.0 + float(np.abs(pts).max())
    keep = np.ones(len(pts), dtype=bool)
    last = pts[0]
    for i in range(1, len(pts)):
        if np.abs(pts[i] - last).max() <= _SAME * scale:
            keep[i] = False
        else:
            last = pts[i]
    keep[-1] = True  # the sonar ends the line even on top of the last node
    return pts[keep]


def _split_at_surface(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The polyline ``pts`` (m, 3; up = column 2) cut at the sea surface: (air, water),
    each a polyline with NaN rows between its pieces."""
    air: list[np.ndarray] = []
    water: list[np.ndarray] = []
    gap = np.full((1, 3), np.nan)
    for a, b in zip(pts[:-1], pts[1:]):
        za, zb = a[2], b[2]
        if (za > 0.0) == (zb > 0.0):  # one side (coincident points included)
            (air if za > 0.0 else water).append(np.vstack([a, b, gap]))
            continue
        c = a + (b - a) * (za / (za - zb))  # the crossing, z = 0 (za != zb: opposite sides)
        (air if za > 0.0 else water).append(np.vstack([a, c, gap]))
        (water if za > 0.0 else air).append(np.vstack([c, b, gap]))
    empty = np.zeros((0, 3))
    return (np.vstack(air) if air else empty), (np.vstack(water) if water else empty)


def _rotation(phi: float, theta: float, psi: float) -> np.ndarray:
    """Body to NED (3-2-1 Euler angles)."""
    cf, sf, ct, st, cp, sp = (math.cos(phi), math.sin(phi), math.cos(theta),
                              math.sin(theta), math.cos(psi), math.sin(psi))
    return np.array([[ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
                     [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
                     [-st, sf * ct, cf * ct]])


_DISC = np.stack([np.cos(np.linspace(0, 2 * np.pi, 25)), np.sin(np.linspace(0, 2 * np.pi, 25)),
                  np.zeros(25)])


def _heli_glyph(s: _Scene, k: int, scale: float = 1.0
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(fuselage (2, 3), nose (1, 3), rotor disc (25, 3)) in plot axes at sample k, drawn
    ``scale`` times the helicopter's size."""
    r = scale * _rotation(*s.euler[:, k])
    body = np.array([[_TAIL, 0.0, 0.0], [_NOSE, 0.0, 0.0]]).T
    disc = s.rotor_radius * _DISC + np.array([[0.0], [0.0], [-2.0]])  # hub above the CG
    fus = _enu(r @ body).T + s.heli[:, k]
    return fus, fus[1:], _enu(r @ disc).T + s.heli[:, k]


# --------------------------------------------------------------------------- view

@dataclass
class _View:
    """Axis limits of every frame: fixed, or a box of side ``side`` centred each frame."""

    kind: str
    side: float
    z: tuple[float, float]
    xy: tuple[float, float, float, float]  # the fixed box: x0, x1, y0, y1
    glyph: float = 1.0  # the helicopter drawn this many times its size
    azim: np.ndarray | None = None  # the camera's azimuth of each sample [deg] (chase)

    def box(self, s: _Scene, k: int) -> tuple[float, float, float, float]:
        if self.kind == "fixed":
            return self.xy  # "follow" and "chase"
        c = 0.5 * (s.hook[:2, k] + s.sonar[:2, k])
        h = 0.5 * self.side
        return c[0] - h, c[0] + h, c[1] - h, c[1] + h


def _view(s: _Scene, kind: str, azim: float) -> _View:
    ups = np.concatenate([s.heli[2], s.sonar[2], s.sonar_des[2], s.nodes[:, 2].ravel()])
    z = (min(float(ups.min()), 0.0) - 8.0, max(float(ups.max()), 0.0) + 12.0)
    if kind == "fixed":
        xs = np.concatenate([s.heli[:2].T, s.sonar[:2].T, s.sonar_des[:2].T,
                             s.nodes[:, :2].transpose(0, 2, 1).reshape(-1, 2)])
        lo, hi = xs.min(axis=0) - 20.0, xs.max(axis=0) + 20.0
        side = float((hi - lo).max())
        return _View("fixed", side, z, (lo[0], hi[0], lo[1], hi[1]), _glyph(side))
    span = float(np.hypot(*(s.hook[:2] - s.sonar[:2])).max())
    side = 1.15 * span + 60.0
    cam = None
    if kind == "chase":  # the cable's bearing (unwrapped: no jump at +-180 deg) + azim
        d = s.hook[:2] - s.sonar[:2]
        cam = np.degrees(np.unwrap(np.arctan2(d[1], d[0]))) - 90.0 - azim
    return _View(kind, side, z, (0.0, 0.0, 0.0, 0.0), _glyph(side), cam)


def _glyph(side: float) -> float:
    """How much to enlarge the helicopter so that it spans about 6 % of the box (1: to
    scale), in steps of 0.5."""
    need = 0.06 * side / (_NOSE - _TAIL)
    return 1.0 if need <= 1.0 else math.ceil(2.0 * need) / 2.0


def _clip(p: np.ndarray, box: tuple[float, float, float, float]) -> np.ndarray:
    """(3, m) with the points outside the horizontal ``box`` replaced by NaN."""
    x0, x1, y0, y1 = box
    out = (p[0] < x0) | (p[0] > x1) | (p[1] < y0) | (p[1] > y1)
    if not out.any():
        return p
    q = p.copy()
    q[:, out] = np.nan
    return q


# --------------------------------------------------------------------------- figure

class _Frames:
    """One figure whose artists are updated in place for each frame."""

    def __init__(self, s: _Scene, view: _View, *, dpi: float, elev: float, azim: float,
                 size: tuple[float, float] = (8.0, 5.4)):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.ticker import MaxNLocator
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        self.s, self.view, self.elev = s, view, elev
        self.fig = Figure(figsize=size, dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        ax: Any = self.fig.add_axes((0.0, 0.06, 1.0, 0.78), projection="3d",
                                    computed_zorder=False)  # an Axes3D
        ax.patch.set_visible(False)  # the titles above stay visible
        self.ax = ax
        ax.view_init(elev=elev, azim=azim)
        ax.set_xlabel("east [m]")
        ax.set_ylabel("north [m]")
        ax.set_zlabel("up [m]")
        nz = 5 if view.kind != "fixed" else 2  # the fixed box of a long run is flat
        for axis, n in ((ax.xaxis, 4), (ax.yaxis, 4), (ax.zaxis, nz)):  # few ticks: text
            axis.set_major_locator(MaxNLocator(nbins=n, steps=[1, 2, 5, 10]))  # is slow
        # under the water (zorder 1), the translucent sea surface (2), in the air (3)
        self.sea = Poly3DCollection([np.zeros((4, 3))], facecolor="tab:cyan", alpha=0.18,
                                    edgecolor="tab:cyan", linewidths=0.6, zorder=2)
        ax.add_collection3d(self.sea)
        lines: dict[str, Any] = {}

        def line(name, **kw):
            lines[name] = ax.plot([], [], [], **kw)[0]

        line("des", color="k", ls="--", lw=1.0, zorder=1, label="sonar path, desired")
        line("track", color="tab:orange", lw=1.6, zorder=1, label="sonar track")
        line("water", color="tab:blue", lw=1.8, zorder=1, label="cable in the water, nodes")
        line("wnodes", color="tab:blue", ls="none", marker="o", ms=3, zorder=1)
        line("sonar", color="tab:orange", ls="none", marker="o", ms=7, mec="k", zorder=1,
             label="sonar")
        line("drop_s", color="tab:orange", ls=":", lw=1.0, zorder=1)
        line("htrack", color="lightcoral", lw=0.9, zorder=3, label="helicopter track")
        line("air", color="0.2", lw=1.4, zorder=3, label="cable in the air, nodes")
        line("anodes", color="0.2", ls="none", marker="o", ms=3, zorder=3)
        line("drop_h", color="tab:red", ls=":", lw=1.0, zorder=3)
        scaled = "" if view.glyph == 1.0 else f", drawn x{view.glyph:.1f}"
        line("fus", color="tab:red", lw=3.0, zorder=3, solid_capstyle="round",
             label=f"helicopter: nose dot, rotor disc{scaled}")
        line("nose", color="tab:red", ls="none", marker="o", ms=4, zorder=3)
        line("disc", color="tab:red", lw=0.8, zorder=3)
        self.lines = lines
        h = [lines[n] for n in ("des", "track", "sonar", "water", "air", "fus", "htrack")]
        self.fig.legend(handles=h, loc="lower center", fontsize=7, ncols=4,
                        bbox_to_anchor=(0.5, 0.0), frameon=False)
        self._background: Any = None
        self.fig.text(0.02, 0.975, s.title, fontsize=11, fontweight="bold", va="top")
        self.stamp = self.fig.text(0.02, 0.93, "", fontsize=10, va="top", family="monospace")
        ok = s.verdict.startswith("verdict: feasible")
        self.fig.text(0.02, 0.885, s.verdict[:110], fontsize=9, va="top",
                      color="tab:green" if ok else "tab:red", fontweight="bold")
        if view.kind == "fixed":
            self._limits(view.xy)

    def _limits(self, box: tuple[float, float, float, float]) -> None:
        x0, x1, y0, y1 = box
        z0, z1 = self.view.z
        self.ax.set_xlim(x0, x1)
        self.ax.set_ylim(y0, y1)
        self.ax.set_zlim(z0, z1)
        self.ax.set_box_aspect((x1 - x0, y1 - y0, z1 - z0), zoom=1.2)  # equal scaling
        self.sea.set_verts([np.array([[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0],
                                      [x0, y1, 0.0]])])

    def update(self, k: int) -> None:
        s, ln = self.s, self.lines
        box = self.view.box(s, k)
        if self.view.kind != "fixed":
            self._limits(box)
        if self.view.azim is not None:
            self.ax.view_init(elev=self.elev, azim=float(self.view.azim[k]))

        def put(name: str, p: np.ndarray) -> None:  # p: (3, m)
            ln[name].set_data_3d(p[0], p[1], p[2])

        put("des", _clip(s.sonar_des, box))
        put("track", _clip(s.sonar[:, : k + 1], box))
        put("htrack", _clip(s.heli[:, : k + 1], box))
        pts = _cable_points(s, k)
        air, water = _split_at_surface(pts)
        put("air", air.T)
        put("water", water.T)
        inner = pts[1:-1].T
        put("anodes", inner[:, inner[2] > 0.0])
        put("wnodes", inner[:, inner[2] <= 0.0])
        put("sonar", s.sonar[:, k: k + 1])
        for name, p in (("drop_s", s.sonar[:, k]), ("drop_h", s.heli[:, k])):
            put(name, np.array([[p[0], p[0]], [p[1], p[1]], [p[2], 0.0]]))
        fus, nose, disc = _heli_glyph(s, k, self.view.glyph)
        put("fus", fus.T)
        put("nose", nose.T)
        put("disc", disc.T)
        extra = ("" if s.cable_length is None
                 else f"  cable {s.cable_length[k]:6.1f} m")
        self.stamp.set_text(f"t = {s.t[k]:6.1f} s  sonar depth {-s.sonar[2, k]:5.1f} m  "
                            f"tension {s.tension[k] / 1e3:5.1f} kN  bank "
                            f"{math.degrees(s.euler[0, k]):5.1f} deg{extra}")

    def rgb(self) -> np.ndarray:
        """The current frame as an (h, w, 3) uint8 array: the static parts (titles, legend,
        verdict) are drawn once, then only the 3-D axes and the time stamp on top."""
        if self._background is None:
            self.ax.set_visible(False)
            self.stamp.set_visible(False)
            self.canvas.draw()
            self._background = self.canvas.copy_from_bbox(self.fig.bbox)
            self.ax.set_visible(True)
            self.stamp.set_visible(True)
        self.canvas.restore_region(self._background)
        self.fig.draw_artist(self.ax)
        self.fig.draw_artist(self.stamp)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


# --------------------------------------------------------------------------- writers

def _write_gif(frames: _Frames, idx: np.ndarray, fps: float, path: str,
               progress: Callable[[float, float], None] | None) -> None:
    from PIL import Image

    images = []
    palette = None
    for j, k in enumerate(idx):
        frames.update(int(k))
        im = Image.fromarray(frames.rgb())
        if palette is None:  # one palette for all frames: no flicker, fast
            palette = im.quantize(colors=255, method=Image.Quantize.MEDIANCUT)
        images.append(im.quantize(palette=palette, dither=Image.Dither.NONE))
        if progress is not None:
            progress(j + 1, len(idx))
    ms = max(10, int(round(1000.0 / fps)))
    durations = [ms] * len(images)
    durations[-1] = max(ms, 1500)  # hold the last frame (the verdict) a moment
    images[0].save(path, format="GIF", save_all=True, append_images=images[1:],
                   duration=durations, loop=0, optimize=False, disposal=1)


def _write_png(frames: _Frames, idx: np.ndarray, fps: float, path: str,
               progress: Callable[[float, float], None] | None) -> None:
    from PIL import Image

    frames.update(int(idx[0]))
    Image.fromarray(frames.rgb()).save(path, format="PNG")


def _write_mp4(frames: _Frames, idx: np.ndarray, fps: float, path: str,
               progress: Callable[[float, float], None] | None) -> None:
    from matplotlib.animation import FFMpegWriter

    writer = FFMpegWriter(fps=fps, codec="libx264",  # type: ignore[arg-type]  # (float)
                          extra_args=["-pix_fmt", "yuv420p"])
    with writer.saving(frames.fig, path, dpi=frames.fig.dpi):
        for j, k in enumerate(idx):
            frames.update(int(k))
            writer.grab_frame()
            if progress is not None:
                progress(j + 1, len(idx))


# --------------------------------------------------------------------------- API

def _load(result_or_dir: Any) -> tuple[Result, str | None]:
    """The result and the directory it came from (None for an object)."""
    if isinstance(result_or_dir, Result):
        return result_or_dir, None
    path = os.fspath(result_or_dir)
    if os.path.isdir(path):
        directory, npz = path, os.path.join(path, "result.npz")
        if not os.path.isfile(npz):
            raise AnimationError(f"{path}: no result.npz in this directory (write one with "
                                 f"'helitow teardrop --out DIR' or 'helitow run ... --out "
                                 f"DIR')")
    elif os.path.isfile(path):
        directory, npz = os.path.dirname(path) or ".", path
    else:
        raise AnimationError(f"{path}: no such directory or file")
    try:
        return load_result(npz), directory
    except (OSError, ValueError, KeyError) as e:
        raise AnimationError(f"{npz}: not a helitow result ({e})") from None


def _format_of(out: str | None, fmt: str | None) -> str:
    ext = os.path.splitext(out)[1].lower().lstrip(".") if out else ""
    if fmt is None:
        return ext if ext in FORMATS else "gif"
    if ext in FORMATS and ext != fmt:
        raise AnimationError(f"format: {fmt!r} does not match the output file {out} "
                             f"(.{ext})")
    return fmt


def animate(result_or_dir: Any, out: str | os.PathLike[str] | None = None, *,
            fmt: str | None = None, fps: float = 15.0, speedup: float | None = None,
            every: int | None = None, view: str = "chase", dpi: float = 100.0,
            elev: float = 22.0, azim: float | None = None, at: float | None = None,
            progress: Callable[[float, float], None] | None = None) -> str:
    """Render an inverse simulation to an animation; returns the path written.

    ``result_or_dir``: an :class:`~helitow.results.InverseResult`, a ``result.npz`` or the
    directory holding one. ``out``: the file to write (atomically, mode ``0o666 &
    ~umask``); None: ``animation.<fmt>`` in the result's directory. ``fmt``: "gif"
    (Pillow), "mp4" (ffmpeg) or "png" (the one frame nearest the time ``at`` [s], default
    the last sample); None: from ``out``'s extension, else "gif". ``fps``:
    frames per animation second; ``speedup``: simulated seconds per animation second
    (default 10), or ``every``: one frame per ``every`` stored samples (the playback then
    runs at ``every * dt * fps`` simulated seconds per second); the last sample is always
    the last frame. ``view``: "follow" (a box of fixed size centred between the suspension
    point and the sonar, the camera fixed), "chase" (the same box, the camera turning with
    the cable to see it from its right side) or "fixed" (the whole run). ``elev``/``azim``:
    the camera [deg] (matplotlib's; default -60; for "chase", ``azim`` is measured from the
    cable's right side towards aft, default 20).
    ``progress(done, total)`` is called after each frame."""
    outs = None if out is None else os.fspath(out)
    fmt = _format_of(outs, fmt)
    if speedup is None and every is None:
        speedup = 10.0
    _check(fmt, fps, speedup, every, view, dpi)
    if azim is None:
        azim = 20.0 if view == "chase" else -60.0
    for name, v in (("elev", elev), ("azim", azim)):
        if not (isinstance(v, (int, float)) and math.isfinite(v)):
            raise AnimationError(f"{name}: must be a finite angle in degrees, got {v!r}")
    res, directory = _load(result_or_dir)
    if outs is None:
        if directory is None:
            raise AnimationError("out: needed when animating a result object")
        outs = os.path.join(directory, f"animation.{fmt}")
    if os.path.isdir(outs):
        raise AnimationError(f"out: {outs} is a directory; give a file name")
    scene = _scene(res)
    if at is not None and not (isinstance(at, (int, float)) and math.isfinite(at)):
        raise AnimationError(f"at: must be a finite time in seconds, got {at!r}")
    if at is not None and fmt != "png":
        raise AnimationError(f"at: the time of a single frame, for the format 'png' only "
                             f"(not {fmt!r})")
    if fmt == "png":
        idx = np.array([scene.t.size - 1 if at is None
                        else int(np.argmin(np.abs(scene.t - at)))])
    else:
        idx = frame_indices(scene.t, fps, speedup, every)
    frames = _Frames(scene, _view(scene, view, azim), dpi=dpi, elev=elev, azim=azim)
    write = {"gif": _write_gif, "mp4": _write_mp4, "png": _write_png}[fmt]
    atomic_write(outs, lambda tmp: write(frames, idx, fps, tmp, progress))
    return outs
