"""A speed profile (issue 12): the sonar slows down from 10 to 5 m/s on a straight (the speed
linear in arc length), then turns 90 deg to the right, inverse-simulated on the fully
coupled model. The paper's depth control ("none": the wing fixed at its 10 m/s trim
incidence) cannot hold the depth as the tow slows: the sonar sinks toward the 5 m/s trim
depth (16 m at 10 m/s, 46 m at 5 m/s), with a lag of tens of seconds. The depth is an
outcome here, so the depth-tracking limit is switched off (``limits.disabled``); a depth
means comes with ``[inverse] depth_control``. Prints the sonar's horizontal error and the
depth it sinks to, writes the plots and exits 1 if the horizontal error exceeds 1 m.

Run: python examples/speed_profile.py [--out DIR] [--full]
(quick: a 60 deg turn, about 1-2 min; --full: the whole 90 deg turn and the exit straight)
"""

import argparse
import os
import sys

import helitow
import numpy as np
from helitow.maneuvers import Maneuver, Segment


def maneuver(full: bool) -> Maneuver:
    segs = [Segment.straight(5.0),  # 5 s at 10 m/s
            Segment.straight(length=120.0, speed=5.0),  # slow down: 120 ln 2 / 5 = 16.6 s
            Segment.straight(10.0),  # settle at 5 m/s
            Segment.turn(150.0, angle_deg=90.0 if full else 60.0)]
    if full:
        segs.append(Segment.straight(10.0))
    return Maneuver(speed=10.0, segments=tuple(segs), altitude=50.0, cable_length=240.0,
                    name="slow_down_turn90")


def main(out: str, full: bool) -> int:
    cfg = helitow.load_config()
    cfg = cfg.replace(limits={"disabled": ["tracking_depth"]})  # the depth is an outcome
    man = maneuver(full)
    d5 = helitow.trim_tow(cfg.replace(sonar={"wing_incidence": helitow.trim_tow(
        cfg, 10.0).wing_incidence}), 5.0).sonar_depth
    print(f"{man.name}: {man.duration:.1f} s, {man.length:.0f} m, speeds "
          f"{', '.join(f'{v:g}' for v in man.speeds)} m/s at the joints")
    res = helitow.inverse_simulate(cfg, man)
    os.makedirs(out, exist_ok=True)
    res.save(os.path.join(out, "result.npz"))
    for which in ("paths", "controls", "errors"):
        res.plot(which).savefig(os.path.join(out, f"{which}.png"), dpi=110)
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
    p.add_argument("--full", action="store_true", help="the whole 90 deg turn")
    a = p.parse_args()
    sys.exit(main(a.out, a.full))
