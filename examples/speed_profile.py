"""A speed profile (issue 12): the sonar slows down from 10 to 5 m/s on a straight (the speed
linear in arc length), then turns 90 deg to the right, inverse-simulated on the fully
coupled model. The paper's depth control ("none": the wing fixed at its 10 m/s trim
incidence) cannot hold the depth as the tow slows: the sonar sinks toward the 5 m/s trim
depth (16 m at 10 m/s, 46 m at 5 m/s), with a lag of tens of seconds. The depth is an
outcome here, so the depth-tracking limit is switched off (``limits.disabled``); a depth
means comes with ``[inverse] depth_control``. Prints the sonar's horizontal error and the
depth it sinks to, writes the plots and exits 1 if the horizontal error exceeds 1 m.

Run: python examples/speed_profile.py [--out DIR] [--full]
(quick: the first 40 s, through most of the slow-down, about 1-3 min; --full: the whole
113.7 s with the 90 deg turn, about 3-8 min)
"""

import argparse
import os
import sys

import helitow
import matplotlib
import numpy as np
from helitow.maneuvers import Maneuver, Segment

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def maneuver() -> Maneuver:
    # the slow-down over 300 m (41.6 s): over 120 m (16.6 s) the sinking sonar pitches
    # nose-down to 11.3 deg, beyond the 10 deg limit; over 300 m to 8.6 deg
    segs = (Segment.straight(5.0),  # 5 s at 10 m/s
            Segment.straight(length=300.0, speed=5.0),  # slow down: 300 ln 2 / 5 = 41.6 s
            Segment.straight(10.0),  # settle at 5 m/s
            Segment.turn(150.0, angle_deg=90.0),  # 47.1 s at 5 m/s
            Segment.straight(10.0))
    return Maneuver(speed=10.0, segments=segs, altitude=50.0, cable_length=240.0,
                    name="slow_down_turn90")


def plot_profile(man: Maneuver, res, path: str) -> None:
    """Top view, speeds (desired, the sonar's and the suspension point's), the sonar's
    horizontal error, its depth and pitch (docs/figures/speed_profile.png)."""
    t, p, h = res.t, res.arrays["sonar"], res.arrays["hook"]
    fig, ax = plt.subplots(2, 2, figsize=(12, 7.5))
    pd = res.arrays["sonar_des"]
    ax[0, 0].plot(pd[1], pd[0], "k--", label="sonar, desired")
    ax[0, 0].plot(p[1], p[0], label="sonar, actual")
    ax[0, 0].plot(h[1], h[0], label="suspension point")
    ax[0, 0].set_aspect("equal")
    ax[0, 0].set(xlabel="east y [m]", ylabel="north x [m]", title="top view")
    ax[0, 1].plot(t, man.speed_at(t), "k--", label="desired (Maneuver.speed_at)")
    if t.size > 2:
        ax[0, 1].plot(t, np.hypot(*np.gradient(p[:2], t, axis=1)), label="sonar ground speed")
        ax[0, 1].plot(t, np.hypot(*np.gradient(h[:2], t, axis=1)),
                      label="suspension point speed")
    ax[0, 1].set_ylabel("speed [m/s]")
    ax[1, 0].plot(t, res.sonar_error)
    ax[1, 0].set(xlabel="t [s]", ylabel="sonar horizontal error [m]")
    pitch = np.degrees(res.arrays["x"][res.labels["x"].index("sonar.theta")])
    ax[1, 1].plot(t, p[2], label="sonar depth [m]")
    ax[1, 1].plot(t, pitch, label="sonar pitch [deg]")
    ax[1, 1].axhline(-10.0, color="r", ls="--", lw=0.8, label="pitch limit")
    ax[1, 1].set_xlabel("t [s]")
    for a in ax.flat:
        a.grid(alpha=0.3)
        if a is not ax[0, 0]:
            for tj in man.joints[man.joints <= t[-1]]:
                a.axvline(tj, color="0.8", lw=0.8, zorder=0)
    for a in (ax[0, 0], ax[0, 1], ax[1, 1]):
        a.legend(fontsize=8)
    fig.suptitle(f"Slow-down from {man.speeds[0]:g} to {man.end_speed:g} m/s, then a 90 deg "
                 "turn (wing fixed: the depth is an outcome)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def main(out: str, full: bool) -> int:
    cfg = helitow.load_config()
    cfg = cfg.replace(limits={"disabled": ["tracking_depth"]})  # the depth is an outcome
    man = maneuver()
    d5 = helitow.trim_tow(cfg.replace(sonar={"wing_incidence": helitow.trim_tow(
        cfg, 10.0).wing_incidence}), 5.0).sonar_depth
    print(f"{man.name}: {man.duration:.1f} s, {man.length:.0f} m, speeds "
          f"{', '.join(f'{v:g}' for v in man.speeds)} m/s at the joints")
    res = helitow.inverse_simulate(cfg, man, duration=None if full else 40.0)
    os.makedirs(out, exist_ok=True)
    res.save(os.path.join(out, "result.npz"))
    for which in ("paths", "controls", "errors"):
        res.plot(which).savefig(os.path.join(out, f"{which}.png"), dpi=110)
    plot_profile(man, res, os.path.join(out, "speed_profile.png"))
    e, z = res.sonar_error, res.sonar[2]
    print(f"{res.message}; sonar horizontal error RMS {np.sqrt(np.mean(e ** 2)):.2f} m, max "
          f"{e.max():.2f} m; verdict {res.summary()['verdict']}")
    print(f"depth (an outcome): {z[0]:.1f} m at the start, {z[-1]:.1f} m at the end (the "
          f"fixed-wing trim at 5 m/s: {d5:.1f} m)")
    print(f"wrote {out}")
    return 0 if res.success and e.max() <= 1.0 else 1


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="out/examples/speed_profile")
    p.add_argument("--full", action="store_true", help="the whole maneuver")
    a = p.parse_args()
    sys.exit(main(a.out, a.full))
