"""The teardrop with clothoid transitions (issue 12) against the paper's: the curvature jumps
of the paper's path (seed Table 1) at the two reversals (right on 300 m to left on 140 m and
back) put spikes into the cyclic pitch; 100 m clothoids (10 s at 10 m/s) make the curvature
continuous. Both are inverse-simulated; printed per reversal: the cyclic spike (the peak
deviation of A1s and B1s from their 5 s running mean, from 3 s before the curvature change
starts to 5 s after it ends) and the peak cyclic rate there, and the sonar tracking errors. Writes
teardrop_clothoid.png and exits 1 unless the spikes are at least halved and the tracking
errors no worse.

Run: python examples/teardrop_clothoid.py [--out DIR] [--full] [--clothoid L]
(quick: the first 70 s, through the first reversal, about 2-4 min; --full: the whole
teardrops, about 4-8 min)
"""

import argparse
import math
import os
import sys

import helitow
import matplotlib
import numpy as np
from helitow.maneuvers import teardrop

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

WINDOW = (-3.0, 5.0)  # s before the start and after the end of a curvature reversal


def reversals(man):
    """Start times [s] of the two curvature reversals (the entries of turns 2 and 3)."""
    return man.joints[2], man.joints[3]


def reversal_windows(man):
    """(start - 3 s, end + 5 s) of each curvature reversal: the entries of turns 2 and 3
    (the end is the start for the paper's jumps)."""
    out = []
    for i in (2, 3):
        t0 = man.joints[i]
        entry = man.segments[i].entry or 0.0
        out.append((t0 + WINDOW[0], t0 + entry / man.speed + WINDOW[1]))
    return out


def spikes(res, man):
    """Per reversal in the run: {name: (peak deviation from the 5 s mean [deg], peak rate
    [deg/s])} for the lateral (A1s) and longitudinal (B1s) cyclic."""
    t, u = res.t, res.arrays["controls"]
    n = int(round(5.0 / (t[1] - t[0])))
    out = []
    for a, b in reversal_windows(man):
        w = (t >= a) & (t <= b)
        if t[-1] < b:
            continue
        row = {}
        for name, i in (("A1s", 1), ("B1s", 2)):
            mean = np.convolve(u[i], np.ones(n) / n, mode="same")
            rate = np.abs(np.gradient(u[i], t))
            row[name] = (math.degrees(np.max(np.abs(u[i] - mean)[w])),
                         math.degrees(np.max(rate[w])))
        out.append(row)
    return out


def plot(runs, out):
    fig, ax = plt.subplots(4, 2, figsize=(12, 10), sharex=True)
    for label, man, res in runs:
        for c, (tr, (a, b)) in enumerate(zip(reversals(man), reversal_windows(man))):
            if res.t[-1] < b:
                continue
            w = (res.t > tr - 20.0) & (res.t < tr + 15.0)
            tt = res.t[w] - tr
            ax[0, c].plot(tt, 1e3 * man.curvature_at(res.t[w]), label=label)
            ax[1, c].plot(tt, np.degrees(res.arrays["controls"][1][w]), label=label)
            ax[2, c].plot(tt, np.degrees(res.arrays["controls"][2][w]), label=label)
            ax[3, c].plot(tt, res.sonar_error[w], label=label)
            for row in ax[:, c]:
                row.axvspan(a - tr, b - tr, color="C0" if label == "paper" else "C1",
                            alpha=0.08, zorder=0)
    for c in range(2):
        ax[0, c].set_title(f"curvature reversal {c + 1}")
        if not ax[0, c].lines:
            ax[0, c].text(0.5, 0.5, "not reached by the quick run (--full)", ha="center",
                          transform=ax[0, c].transAxes)
        ax[-1, c].set_xlabel("time from the start of the curvature change [s]")
        for a in ax[:, c]:
            a.grid(alpha=0.3)
    for a, lab in zip(ax[:, 0], ("path curvature [1/km]", "lateral cyclic A1s [deg]",
                                 "longitudinal cyclic B1s [deg]", "sonar error [m]")):
        a.set_ylabel(lab)
    ax[0, 0].legend()
    fig.suptitle("Teardrop: the paper's path against clothoid transitions (shaded: the windows "
                 "of the spike measure)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def main(out: str, full: bool, length: float) -> int:
    cfg = helitow.load_config()
    os.makedirs(out, exist_ok=True)
    runs = []
    for label, man in (("paper", teardrop()),
                       (f"clothoid {length:g} m", teardrop(clothoid=length))):
        res = helitow.inverse_simulate(cfg, man, duration=None if full else 70.0)
        if not res.success:
            print(f"{label}: {res.message}")
            return 1
        runs.append((label, man, res))
    plot(runs, os.path.join(out, "teardrop_clothoid.png"))
    stats = []
    for label, man, res in runs:
        e = res.sonar_error
        sp = spikes(res, man)
        stats.append((sp, float(np.sqrt(np.mean(e ** 2))), float(e.max()),
                      float(np.abs(res.sonar_depth_error).max())))
        print(f"{label:14s}: sonar error RMS {stats[-1][1]:.2f} m, max {stats[-1][2]:.2f} m, "
              f"depth max {stats[-1][3]:.2f} m; {man.duration:.1f} s")
        for k, row in enumerate(sp):
            print(f"    reversal {k + 1}: " + ", ".join(
                f"{n} spike {d:.2f} deg, rate {r:.1f} deg/s" for n, (d, r) in row.items()))
    (sp0, rms0, max0, _), (sp1, rms1, max1, _) = stats
    halved = all(r1[n][0] <= 0.5 * r0[n][0] for r0, r1 in zip(sp0, sp1) for n in r0)
    no_worse = rms1 <= rms0 * 1.05 and max1 <= max0 * 1.05
    print(f"spikes at least halved: {halved}; tracking no worse: {no_worse}")
    print(f"wrote {out}")
    return 0 if halved and no_worse else 1


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="out/examples/teardrop_clothoid")
    p.add_argument("--full", action="store_true", help="the whole teardrops")
    p.add_argument("--clothoid", type=float, default=100.0, help="transition length [m]")
    a = p.parse_args()
    sys.exit(main(a.out, a.full, a.clothoid))
