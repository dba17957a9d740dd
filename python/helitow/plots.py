"""Plots (matplotlib, imported lazily). Every function returns its figure."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = [
    "plot_cable_shapes",
    "plot_sonar_pitch",
    "plot_tension",
    "plot_tow_result",
    "plot_heli_trim",
    "hilbert_reference",
    "plot_inverse",
    "INVERSE_PLOTS",
]


INVERSE_PLOTS = ("paths", "controls", "euler", "tension", "errors", "profile")


def plot_inverse(res, which: str = "paths", fig=None):
    """Figures of an inverse simulation: "paths" (top view of the sonar and suspension
    point, desired and actual, with the start and the direction of flight, seed Fig. 10; and
    the suspension point against its IS1 path where they differ most, Fig. 11), "controls"
    (Fig. 12, with the control ranges), "euler" (Fig. 13, with the attitude limits),
    "tension" (with its limit), "errors" (horizontal and depth tracking errors with the
    mission's tolerances) and "profile" (power with the transmission limit and the power
    available, the sonar's depth and the speeds). A run that is not feasible is marked on
    every figure: its verdict in a red banner, and the time of the failure or of the first
    violation as a red line."""
    if which not in INVERSE_PLOTS:
        raise ValueError(f"which: unknown plot {which!r}; one of {', '.join(INVERSE_PLOTS)}")
    summary = res.summary()
    bounds = {b["limit"]: b for b in summary["limits"]}
    draw = {"paths": _inv_paths, "controls": _inv_controls, "euler": _inv_euler,
            "tension": _inv_tension, "errors": _inv_errors, "profile": _inv_profile}[which]
    fig = draw(res, bounds, fig)
    _mark_verdict(fig, res, summary, time_axes=which != "paths")
    return fig


def _limit_lines(ax, bound, scale: float = 1.0) -> None:
    for v in (bound["lower"], bound["upper"]):
        if v is not None:
            ax.axhline(v * scale, color="tab:red", ls="--", lw=0.9)


def _mark_verdict(fig, res, summary: dict, time_axes: bool) -> None:
    verdict = summary["verdict"]
    if verdict == "feasible":
        return
    if verdict == "infeasible":
        v = summary["violations"][0]
        text = (f"INFEASIBLE: {v['limit']} {v['value']:.3g} beyond {v['bound']:.3g} at "
                f"t = {v['t_s']:.1f} s" + (f" (+{len(summary['violations']) - 1} more)"
                                            if len(summary["violations"]) > 1 else ""))
        t_mark = v["t_s"]
    elif verdict == "unresolved":
        text = f"UNRESOLVED (numerical failure, not a verdict): {res.message}"
        t_mark = float(res.t[-1])
    else:
        text = f"INCOMPLETE: {res.message}"
        t_mark = float(res.t[-1])
    # the verdict as the figure's first title line, in red (constrained layout makes room)
    title = fig._suptitle.get_text() if fig._suptitle is not None else ""
    fig.suptitle(text[:150] + (f"\n{title}" if title else ""), color="tab:red",
                 fontweight="bold", fontsize=10)
    if time_axes:
        for ax in fig.axes:
            ax.axvline(t_mark, color="tab:red", lw=1.2, alpha=0.8)


def _inv_paths(res, bounds: dict, fig):
    fig = _figure(fig, figsize=(13, 6.5), layout="constrained")
    ax, zoom = fig.subplots(1, 2, width_ratios=[1.6, 1])
    ax.plot(res.sonar_des[1], res.sonar_des[0], "k--", lw=1.2, label="sonar, desired")
    ax.plot(res.sonar[1], res.sonar[0], "-", color="tab:blue", label="sonar, actual")
    ax.plot(res.hook_des[1], res.hook_des[0], ":", color="tab:red", lw=1.5,
            label="suspension point, from IS1")
    ax.plot(res.hook[1], res.hook[0], "-", color="tab:orange", lw=1.0,
            label="suspension point, actual")
    for path, color in ((res.sonar_des, "k"), (res.hook_des, "tab:red")):
        ax.plot(path[1, 0], path[0, 0], "o", color=color, ms=7, mfc="none")
        n = path.shape[1]
        for k in (np.linspace(0, n - 2, 7).astype(int)[1:] if n > 2 else []):
            ax.annotate("", xy=(path[1, k + 1], path[0, k + 1]), xytext=(path[1, k], path[0, k]),
                        arrowprops={"arrowstyle": "-|>", "color": color, "lw": 1.2})
    ax.plot([], [], "ko", mfc="none", label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east y [m]")
    ax.set_ylabel("north x [m]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax.set_title("Top view: sonar and suspension point (seed Fig. 10)")
    # Fig. 11: the suspension point against its IS1 path, where they differ most
    k = int(np.argmax(res.hook_error))
    c = res.hook_des[:, k]
    half = max(5.0, 4.0 * float(res.hook_error[k]))
    zoom.plot(res.hook_des[1], res.hook_des[0], ":", color="tab:red", lw=2.0,
              label="from IS1 (desired)")
    zoom.plot(res.hook[1], res.hook[0], "-", color="tab:orange", lw=1.2, label="actual")
    zoom.plot(res.hook[1, k], res.hook[0, k], "x", color="k",
              label=f"largest error {res.hook_error[k]:.2f} m, t = {res.t[k]:.1f} s")
    zoom.set_xlim(c[1] - half, c[1] + half)
    zoom.set_ylim(c[0] - half, c[0] + half)
    zoom.set_aspect("equal")
    zoom.set_xlabel("east y [m]")
    zoom.set_ylabel("north x [m]")
    zoom.legend(fontsize=8)
    zoom.grid(True, alpha=0.3)
    zoom.set_title("Suspension point, coupled model\n(seed Fig. 11)")
    return fig


def _inv_controls(res, bounds: dict, fig):
    from .uh60 import collective_at_075

    fig = _figure(fig, figsize=(10, 6.5), layout="constrained")
    axs = fig.subplots(2, 2, sharex=True).ravel()
    cfg = res._config()
    series = [(np.degrees(collective_at_075(cfg, res.controls[0])),
               "collective θ0 (0.75 R) [deg]", "collective"),
              (np.degrees(res.controls[2]), "longitudinal cyclic B1s [deg]",
               "longitudinal_cyclic"),
              (np.degrees(res.controls[3]), "tail-rotor collective [deg]", "tail_rotor"),
              (np.degrees(res.controls[1]), "lateral cyclic A1s [deg]", "lateral_cyclic")]
    for ax, (y, lab, name) in zip(axs, series):
        ax.plot(res.t, y)
        if name in bounds:
            _limit_lines(ax, bounds[name])
            lo, hi = bounds[name]["lower"], bounds[name]["upper"]
            pad = 0.15 * (hi - lo)
            ax.set_ylim(min(lo, y.min()) - pad, max(hi, y.max()) + pad)
        ax.set_ylabel(lab, fontsize=9)
        ax.grid(True, alpha=0.3)
    axs[0].plot([], [], "--", color="tab:red", lw=0.9, label="control range")
    axs[0].legend(fontsize=8, loc="lower left")
    for ax in axs[2:]:
        ax.set_xlabel("time t [s]")
    fig.suptitle("Helicopter controls with their ranges (seed Fig. 12)")
    return fig


def _inv_euler(res, bounds: dict, fig):
    fig = _figure(fig, figsize=(8, 7), layout="constrained")
    axs = fig.subplots(3, 1, sharex=True)
    for i, (ax, lab, name) in enumerate(zip(axs, ("roll φ [deg]", "pitch θ [deg]",
                                                   "yaw ψ [deg]"), ("bank", "pitch", None))):
        ax.plot(res.t, np.degrees(res.euler[i]), label="coupled model")
        ax.plot(res.t, np.degrees(res.arrays["euler_ref"][i]), "--", lw=1, label="IS2 reference")
        if name == "bank" and name in bounds:
            b = bounds[name]["upper"]
            _limit_lines(ax, {"lower": -b, "upper": b})
        elif name in bounds:
            _limit_lines(ax, bounds[name])
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
    axs[0].legend(fontsize=8)
    axs[-1].set_xlabel("time t [s]")
    fig.suptitle("Euler angles with the attitude limits (seed Fig. 13)")
    return fig


def _inv_tension(res, bounds: dict, fig):
    fig = _figure(fig, figsize=(8, 4.5), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(res.t, np.linalg.norm(res.tension, axis=0) / 1e3, label="|T|")
    ax.plot(res.t, res.tension[2] / 1e3, label="vertical T_z (down)")
    if "cable_tension" in bounds:
        _limit_lines(ax, bounds["cable_tension"])
        ax.plot([], [], "--", color="tab:red", label="breaking strength / safety factor")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("cable force on the helicopter [kN]")
    ax.legend()
    ax.grid(True, alpha=0.3)
    ax.set_title("Cable tension at the hook")
    return fig


def _inv_errors(res, bounds: dict, fig):
    fig = _figure(fig, figsize=(8, 6), layout="constrained")
    ax, az = fig.subplots(2, 1, sharex=True)
    ax.plot(res.t, res.sonar_error, label="sonar, horizontal")
    ax.plot(res.t, res.hook_error, label="suspension point vs IS1 path")
    if "tracking_horizontal" in bounds:
        _limit_lines(ax, bounds["tracking_horizontal"])
        ax.plot([], [], "--", color="tab:red", label="mission tolerance")
    ax.set_ylabel("horizontal error [m]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    az.plot(res.t, res.sonar_depth_error, color="tab:green", label="sonar depth error (+ deeper)")
    if "tracking_depth" in bounds:
        b = bounds["tracking_depth"]["upper"]
        _limit_lines(az, {"lower": -b, "upper": b})
    az.set_xlabel("time t [s]")
    az.set_ylabel("depth error [m]")
    az.legend(fontsize=8)
    az.grid(True, alpha=0.3)
    fig.suptitle("Tracking errors of the sonar")
    return fig


def _inv_profile(res, bounds: dict, fig):
    fig = _figure(fig, figsize=(8, 10), layout="constrained")
    ap, ad, aa, av = fig.subplots(4, 1, sharex=True)
    ap.plot(res.t, res.power / 1e3, label="shaft power required")
    for name, color, lab in (("transmission_power", "tab:red", "transmission limit"),
                             ("power_available", "tab:purple", "power available"),
                             ("one_engine_inoperative", "tab:brown", "one engine")):
        if name in bounds:
            ap.axhline(bounds[name]["upper"], color=color, ls="--", lw=0.9, label=lab)
    ap.set_ylabel("power [kW]")
    ap.legend(fontsize=8)
    ap.grid(True, alpha=0.3)
    ad.plot(res.t, res.sonar[2], label="sonar depth")
    ad.plot(res.t, res.sonar_des[2], "k--", lw=1, label="desired")
    ad.invert_yaxis()
    ad.set_ylabel("depth [m]")
    ad.legend(fontsize=8)
    ad.grid(True, alpha=0.3)
    _depth_actuator(aa, res, bounds)
    for path, lab in ((res.sonar, "sonar"), (res.hook, "suspension point")):
        if res.t.size > 2:
            v = np.hypot(*np.gradient(path[:2], res.t, axis=1))
            av.plot(res.t, v, label=lab)
    av.set_ylabel("ground speed [m/s]")
    av.set_xlabel("time t [s]")
    if av.lines:
        av.legend(fontsize=8)
    av.grid(True, alpha=0.3)
    mode = res.metadata.get("config", {}).get("inverse", {}).get("depth_control", "none")
    fig.suptitle(f"Power, sonar depth (depth control: {mode}) and speeds")
    return fig


def _depth_actuator(ax, res, bounds: dict) -> None:
    """The depth actuator as flown, with its limits (dashed): the wing incidence, the
    cable length or the hook height; its rate on the right axis (dotted limits)."""
    mode = res.metadata.get("config", {}).get("inverse", {}).get("depth_control", "none")
    t = res.t
    series = {"wing": (np.degrees(res.wing_incidence), "wing incidence θ_w [deg]",
                       "wing_incidence", "wing_rate", "rate [deg/s]"),
              "winch": (res.cable_length, "cable length [m]", "winch_length", "winch_rate",
                        "pay-out rate [m/s]"),
              "altitude": (-res.hook[2], "hook height [m]", "hook_height_stop", "climb_rate",
                           "climb rate [m/s]")}
    if mode not in series:
        ax.plot(t, np.degrees(res.wing_incidence), label="wing incidence (fixed at the trim)")
        ax.set_ylabel("θ_w [deg]")
        ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
        return
    v, label, lim, rate_lim, rate_label = series[mode]
    ax.plot(t, v, color="tab:blue", label=label)
    if lim in bounds:
        _limit_lines(ax, bounds[lim])
        ax.plot([], [], color="tab:red", ls="--", lw=0.9, label="its range")
    ax.legend(fontsize=8, loc="upper right")
    ax.set_ylabel(label)
    ax.grid(True, alpha=0.3)
    if t.size > 2:
        ar = ax.twinx()
        ar.plot(t, np.gradient(v, t), color="tab:green", lw=0.9, label=rate_label)
        if rate_lim in bounds:
            u = bounds[rate_lim]["upper"]
            for k, s in enumerate((-u, u)):
                ar.axhline(s, color="tab:green", ls=":", lw=1.2,
                           label="rate limit" if k else None)
        ar.set_ylabel(rate_label, color="tab:green")
        ar.legend(fontsize=8, loc="lower right")
    ax.set_title(f"depth control: {mode} (limits dashed)", fontsize=9)


def hilbert_reference():
    """Hilbert's TM-85890 trim points (its Table 4, packaged CSV) as a dict of
    arrays: speed_kt and the angles [deg]."""
    from importlib import resources

    path = resources.files("helitow").joinpath("data/reference/hilbert_tm85890_trim.csv")
    lines = [s for s in path.read_text(encoding="utf-8").splitlines()
             if s.strip() and not s.startswith("#")]
    names = lines[0].split(",")
    rows = np.array([[float(v) for v in s.split(",")] for s in lines[1:]])
    return {k: rows[:, i] for i, k in enumerate(names)}


def plot_heli_trim(trims, reference: bool = True, fig=None):
    """Trim controls, attitudes and power against airspeed, with Hilbert's points (and, for
    the longitudinal cyclic, the same points with TM-85890's series pitch-bias actuator)."""
    from .frames import KT

    fig = _figure(fig, figsize=(11, 7.5), layout="constrained")
    axs = fig.subplots(2, 4).ravel()
    v = np.array([t.speed / KT for t in trims])
    series = [
        ("theta0_75_deg", "main-rotor collective θ0 (0.75 R) [deg]",
         [np.degrees(t.theta0_75) for t in trims]),
        ("b1s_deg", "longitudinal cyclic B1s [deg] (+ disc fwd)",
         [np.degrees(t.b1s) for t in trims]),
        ("a1s_deg", "lateral cyclic A1s [deg] (+ right)", [np.degrees(t.a1s) for t in trims]),
        ("theta0_tr_75_deg", "tail-rotor collective (0.75 R) [deg]",
         [np.degrees(t.theta0_tr_75) for t in trims]),
        ("pitch_deg", "pitch attitude θ [deg]", [np.degrees(t.pitch) for t in trims]),
        ("roll_deg", "roll attitude φ [deg]", [np.degrees(t.roll) for t in trims]),
        ("power_kw", "shaft power, main + tail [kW]", [t.power / 1e3 for t in trims]),
        ("sideslip_deg", "sideslip β [deg]", [np.degrees(t.sideslip) for t in trims]),
    ]
    ref = hilbert_reference() if reference else None
    for ax, (key, label, y) in zip(axs, series):
        ax.plot(v, y, "-o", ms=4, label="helitow")
        if ref is not None and key in ref:
            ax.plot(ref["speed_kt"], ref[key], "s", ms=7, mfc="none", mec="tab:red",
                    label="Hilbert TM-85890")
        if ref is not None and key == "b1s_deg" and "b1s_spba_deg" in ref:
            ax.plot(ref["speed_kt"], ref["b1s_spba_deg"], "^", ms=7, mfc="none",
                    mec="tab:green", label="TM-85890 + pitch-bias actuator")
            ax.legend(fontsize=7)
        ax.set_xlabel("airspeed [kt]")
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
    axs[0].legend(fontsize=8)
    mass = trims[0].config.helicopter.mass if trims else 0
    fig.suptitle(f"UH-60A trim, {mass:.0f} kg ({mass / 0.45359237:.0f} lb), periodic shooting")
    return fig


def _figure(fig=None, **kw):
    if fig is not None:
        return fig
    from matplotlib.figure import Figure

    return Figure(**kw)


def plot_cable_shapes(trims: Sequence, fig=None):
    """Seed Fig. 5: cable and sonar in the vertical plane of flight for each trim.
    Horizontal axis: position along the flight direction relative to the suspension point
    [m] (negative aft); vertical axis: height above the sea surface [m]."""
    fig = _figure(fig, figsize=(8, 5.5), layout="constrained")
    ax = fig.add_subplot()
    import matplotlib as mpl

    speeds = np.array([t.speed for t in trims])
    norm = mpl.colors.Normalize(vmin=speeds.min(), vmax=max(speeds.max(), speeds.min() + 1e-9))
    cmap = mpl.colormaps["viridis"]
    for t in trims:
        rel = t.nodes - t.nodes[0]
        x = rel @ t.direction
        height = -t.nodes[:, 2]
        c = cmap(norm(t.speed))
        ax.plot(x, height, "-o", color=c, ms=3, lw=1.2)
        sx = t.sonar_x
        ax.plot([sx], [-t.sonar_depth], "s", color=c, ms=6, mec="k", mew=0.6)
    ax.axhline(0.0, color="tab:blue", lw=1.0, ls="--")
    ax.text(0.99, 0.0, " sea surface", transform=ax.get_yaxis_transform(), ha="right",
            va="bottom", color="tab:blue", fontsize=8)
    sm = mpl.cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=ax, label="speed V [m/s]")
    ax.set_xlabel("position along the flight direction from the suspension point x [m]")
    ax.set_ylabel("height above the sea surface h [m]")
    n = trims[0].config.cable.n_elements if trims else 0
    length = trims[0].config.cable.length if trims else 0
    ax.set_title(f"Trim configurations of the cable ({length:g} m, N = {n}); squares: sonar CG")
    ax.grid(True, alpha=0.3)
    return fig


def plot_sonar_pitch(speeds, pitch_deg, fig=None):
    """Seed Fig. 6: sonar pitch attitude at trim against speed."""
    fig = _figure(fig, figsize=(6.5, 4.2), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(speeds, pitch_deg, "-o", ms=4)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("speed V [m/s]")
    ax.set_ylabel("sonar pitch attitude θ_L [deg]")
    ax.set_title("Sonar attitude at trim")
    ax.grid(True, alpha=0.3)
    return fig


def plot_tension(speeds, tension_x, tension_z, tension, fig=None):
    """Seed Fig. 7: horizontal and vertical components and magnitude of the cable force at
    the suspension point against speed."""
    fig = _figure(fig, figsize=(6.5, 4.2), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(speeds, tension, "-o", ms=4, label="magnitude |T|")
    ax.plot(speeds, np.abs(tension_x), "-s", ms=4,
            label="horizontal |T_x| (pulls aft)")
    ax.plot(speeds, tension_z, "-^", ms=4, label="vertical T_z (pulls down)")
    ax.set_xlabel("speed V [m/s]")
    ax.set_ylabel("cable tension at the suspension point [N]")
    ax.set_title("Cable tension at trim")
    ax.legend()
    ax.grid(True, alpha=0.3)
    return fig


def plot_tow_result(res, fig=None):
    """Sonar depth, tension at the suspension point and sonar pitch against time."""
    fig = _figure(fig, figsize=(7, 7), layout="constrained")
    axs = fig.subplots(3, 1, sharex=True)
    axs[0].plot(res.t, res.sonar_depth)
    axs[0].set_ylabel("sonar depth [m]")
    axs[0].invert_yaxis()
    axs[1].plot(res.t, res.tension)
    axs[1].set_ylabel("tension at suspension point [N]")
    axs[2].plot(res.t, np.degrees(res.sonar_attitude[1]))
    axs[2].set_ylabel("sonar pitch [deg]")
    axs[2].set_xlabel("time t [s]")
    for a in axs:
        a.grid(True, alpha=0.3)
    if not res.success:
        fig.suptitle(f"incomplete: {res.message}", color="tab:red", fontsize=9)
    return fig
