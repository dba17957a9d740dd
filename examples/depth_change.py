"""A depth change followed by a 90 deg turn, with the depth tracked by the sonar's wing,
the winch or the helicopter's altitude (issue 12, ``[inverse] depth_control``),
inverse-simulated on the fully coupled model.

* ``--means wing``: 8 m deeper over 30 s at 10 m/s (the wing incidence actuated within
  [limits] wing_incidence and wing_rate_max);
* ``--means winch``: 4 m deeper over 60 s at 5 m/s (the pay-out rate within [winch]);
* ``--means altitude``: 4 m deeper over 30 s at 10 m/s (the helicopter descends, within
  [limits] climb_rate_max and the hook heights);
* ``--infeasible``: the same means asked for 30 m more than that (the wing: 38 m over
  30 s), which it cannot reach: the verdict is ``infeasible`` with the actuator's limit.

Prints the sonar's horizontal and depth errors against the path and its depth profile, the
actuator's extremes and the verdict; writes result.npz, timeseries.csv (with
``cable_length_m`` and ``wing_incidence_deg``), summary.json and the plots (profile.png
has the depth-control panel with its limits). Exits 1 if a feasible case leaves 1 m or
an infeasible one is not reported so.

Run: python examples/depth_change.py --means wing [--out DIR] [--full] [--infeasible]
(quick by default: the depth change and a 30 deg turn, 2-3 min for the wing; --full: the
90 deg turn and the exit straight, about 5 min)
"""

import argparse
import os
import sys

import helitow
import numpy as np
from helitow.cli import write_inverse
from helitow.maneuvers import Maneuver, Segment

#: means -> (speed [m/s], depth change [m], over [s], turn radius [m], start depth [m]; None:
#: the depth of the tow trimmed with the wing at its configured incidence)
CASES = {"wing": (10.0, 8.0, 30.0, 200.0, 20.0), "winch": (5.0, 4.0, 60.0, 150.0, None),
         "altitude": (10.0, 4.0, 30.0, 200.0, 20.0)}


def start_depth(means: str) -> float:
    """The sonar's depth at the start [m] (the winch: the 5 m/s trim with the wing at 0,
    46 m, so that the wing is not held at a large incidence for a shallow start)."""
    speed, depth = CASES[means][0], CASES[means][4]
    if depth is None:
        depth = round(helitow.trim_tow(helitow.load_config(), speed).sonar_depth, 1)
    return depth


def maneuver(means: str, quick: bool = False, extra: float = 0.0) -> Maneuver:
    """The depth change of ``means`` (``extra`` metres more), then a 90 deg right turn (30
    deg with ``quick``) and a straight."""
    speed, dz, over, radius, _ = CASES[means]
    z0 = start_depth(means)
    segs = [Segment.straight(5.0), Segment.straight(over, depth=z0 + dz + extra),
            Segment.straight(10.0 if quick else 20.0),
            Segment.turn(radius, angle_deg=30.0 if quick else 90.0)]
    if not quick:
        segs.append(Segment.straight(15.0))
    return Maneuver(speed=speed, segments=tuple(segs), altitude=50.0, cable_length=240.0,
                    depth=z0, name=f"depth_{means}{'_infeasible' if extra else ''}")


def run(means: str, out: str, quick: bool = False, infeasible: bool = False,
        duration: float | None = None):
    cfg = helitow.load_config().replace(inverse={"depth_control": means})
    man = maneuver(means, quick, 30.0 if infeasible else 0.0)
    res = helitow.inverse_simulate(cfg, man, duration=duration)
    os.makedirs(out, exist_ok=True)
    write_inverse(res, out)
    return res


def report(res) -> dict:
    s = res.summary()
    e, dz = res.sonar_error, np.abs(res.sonar_depth_error)
    d = s["depth_control"]
    print(f"{res.metadata['maneuver']['name']}: {res.message}; sonar horizontal error max "
          f"{e.max():.2f} m (RMS {np.sqrt(np.mean(e ** 2)):.2f}), depth error against the "
          f"profile max {dz.max():.2f} m (RMS {np.sqrt(np.mean(dz ** 2)):.2f})")
    rate = np.abs(np.gradient(np.degrees(res.wing_incidence), res.t)).max()
    lrate = np.abs(np.gradient(res.cable_length, res.t)).max()
    climb = np.abs(np.gradient(res.hook[2], res.t)).max()
    print(f"  {d['means']}: wing {d['wing_incidence_deg'][0]:.2f} .. "
          f"{d['wing_incidence_deg'][1]:.2f} deg (rate <= {rate:.2f} deg/s), cable "
          f"{d['cable_length_m'][0]:.2f} .. {d['cable_length_m'][1]:.2f} m (rate <= "
          f"{lrate:.3f} m/s), hook height {d['hook_height_m'][0]:.1f} .. "
          f"{d['hook_height_m'][1]:.1f} m (climb rate <= {climb:.2f} m/s)")
    print(f"  verdict {s['verdict']}" + "".join(f"\n    {r}" for r in s["reasons"][:4]))
    return s


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--means", choices=sorted(CASES), default="wing")
    p.add_argument("--out", default=None)
    p.add_argument("--full", action="store_true", help="the whole 90 deg turn")
    p.add_argument("--infeasible", action="store_true", help="30 m more than the means reaches")
    p.add_argument("--duration", type=float, default=None, help="cut the run short [s]")
    a = p.parse_args(argv)
    out = a.out or f"out/examples/depth_{a.means}{'_infeasible' if a.infeasible else ''}"
    res = run(a.means, out, not a.full, a.infeasible, a.duration)
    s = report(res)
    print(f"wrote {out}")
    if a.infeasible:
        return 0 if s["verdict"] == "infeasible" else 1
    ok = res.success and res.sonar_error.max() <= 1.0 and np.abs(
        res.sonar_depth_error).max() <= 1.0 and s["verdict"] == "feasible"
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
