"""The inverse simulation's answers under two settings, case by case (a benchmark, ~25 min
for all cases and both settings, not an example): verdict, the limits exceeded, where a
run stops, the sonar's horizontal error RMS / max, IS2's integrations.

    python benchmarks/compare_settings.py --a inverse.is2_tension=held \\
        --b inverse.is2_tension=preview [--only teardrop,turn90] [--out FILE.jsonl]

Cases: 90-deg turns at 3-15 m/s on R 150-400 m; the teardrop at N = 6, 12, 24, 48; the
teardrop in turbulence (light, moderate, severe; seeds 0-5); a 180-deg turn; the
lawnmower; depth control by wing, winch and altitude (examples/depth_change.py) and their
infeasible variants. One JSON line per case and setting, then a line per case comparing
them: the same verdict, limits exceeded and end (time, completed or stopped), and the RMS /
max differences in mm, b - a.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import helitow
import numpy as np
from helitow import maneuvers
from helitow.inverse import inverse_simulate

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "examples"))
import depth_change  # noqa: E402

TURNS = [(3.0, 150.0), (5.0, 250.0), (5.0, 400.0), (8.0, 150.0), (12.0, 250.0),
         (15.0, 400.0), (5.0, 150.0), (8.0, 400.0), (15.0, 150.0), (14.0, 400.0)]


def _overrides(items: list[str]) -> dict:
    over: dict = {}
    for item in items:
        key, _, val = item.partition("=")
        sec, _, name = key.partition(".")
        try:
            v = json.loads(val)
        except json.JSONDecodeError:
            v = val
        over.setdefault(sec, {})[name] = v
    return over


def cases():
    """(label, section overrides of the case, maneuver, keyword arguments)."""
    for v, r in TURNS:
        yield f"turn90 v{v:g} R{r:g}", {}, maneuvers.turn90(speed=v, radius=r), {}
    for n in (6, 12, 24, 48):
        yield f"teardrop N{n}", {"cable": {"n_elements": n}}, maneuvers.teardrop(), {}
    for level in ("light", "moderate", "severe"):
        for seed in range(6):
            yield (f"teardrop {level} seed {seed}", {}, maneuvers.teardrop(),
                   {"turbulence": level, "seed": seed})
    yield "turn180 v6 R150", {}, maneuvers.turn180(speed=6.0, radius=150.0), {}
    yield "lawnmower v8", {}, maneuvers.lawnmower(speed=8.0), {}
    for means in ("wing", "winch", "altitude"):
        over = {"inverse": {"depth_control": means}}
        yield f"depth {means}", over, depth_change.maneuver(means), {}
        yield f"depth {means} infeasible", over, depth_change.maneuver(means, False, 30.0), {}


def run(cfg, man, kw) -> dict:
    t0 = time.perf_counter()
    res = inverse_simulate(cfg, man, **kw)
    e = res.sonar_error
    viol = sorted({v["limit"] for v in res.summary().get("violations", [])})
    return {"completed": bool(res.success), "message": res.message, "verdict": res.verdict,
            "violations": viol, "t_end": float(res.t[-1]),
            "rms": float(np.sqrt(np.mean(e ** 2))), "max": float(e.max()),
            "is2_evals": int(res.arrays["is2_evals"][0, 1:].sum()),
            "wall_s": round(time.perf_counter() - t0, 1)}


def _merged(base: dict, over: dict) -> dict:
    out = {k: dict(v) for k, v in base.items()}
    for sec, vals in over.items():
        out.setdefault(sec, {}).update(vals)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--a", action="append", default=[], metavar="SECTION.KEY=VALUE")
    ap.add_argument("--b", action="append", default=[], metavar="SECTION.KEY=VALUE")
    ap.add_argument("--only", default=None, help="comma list of label substrings")
    ap.add_argument("--out", default=None, help="append the JSON lines to this file")
    args = ap.parse_args(argv)
    only = args.only.split(",") if args.only else None
    settings = {"a": _overrides(args.a), "b": _overrides(args.b)}
    base = helitow.load_config()
    lines = []
    for label, over, man, kw in cases():
        if only and not any(o in label for o in only):
            continue
        rows = {}
        for name, s in settings.items():
            rows[name] = run(base.replace(**_merged(over, s)), man, kw)
            lines.append({"case": label, "setting": name, **rows[name]})
            print(json.dumps(lines[-1]), flush=True)
        a, b = rows["a"], rows["b"]
        lines.append({"case": label, "same_verdict": a["verdict"] == b["verdict"],
                      "same_violations": a["violations"] == b["violations"],
                      "same_end": (a["t_end"], a["completed"]) == (b["t_end"], b["completed"]),
                      "rms_mm": 1000 * (b["rms"] - a["rms"]),
                      "max_mm": 1000 * (b["max"] - a["max"])})
        print(json.dumps(lines[-1]), flush=True)
    if args.out:
        with open(args.out, "a") as f:
            f.writelines(json.dumps(x) + "\n" for x in lines)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
