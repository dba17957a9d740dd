"""Benchmark of the SM2 (cable + sonar) integration, measured side by side in one run:

* helitow's Rust core (``Sm2Model.simulate``, RK4, all steps in one call);
* a straightforward NumPy implementation of the same right-hand side with the same RK4
  (``tests/oracles/numpy_sm2.py``);
* MoorDyn v2 (PyPI ``moordyn``, RK4, same line, N and step; its end body is a point mass
  with the sonar's mass, volume and frontal drag area), via ``benchmarks/moordyn_peer.py``.

For the comparison both sides use cross-flow drag only and no air drag (MoorDyn has none).
Printed per N: simulated seconds per wall second and nanoseconds per segment per
right-hand-side evaluation (wall / (steps x 4 x N)), and the ratios. A physics cross-check
tows the cable alone between two prescribed ends in both codes and compares the steady
force on the top end.

Also the cost of one SM2 right-hand side (cable + sonar, the default model: Ablow-Schechter
loading, air drag) inside RK4 at N = 6, 24, 48 (``sm2_rhs_ns``), the kernel of IS1's
predictions; with ``--baseline PYTHONPATH`` the same figures of another build of helitow
(e.g. a copy of the package before a change) are measured in a subprocess in the same run,
alternating with this build's, and reported as ``sm2_rhs_ns_baseline``.

Run: python benchmarks/bench_tow.py [--json] [--quick] [--baseline PYTHONPATH]
(``pip install '.[bench]'`` installs MoorDyn.) With --json the last line is one JSON object
with at least ratio_vs_numpy, ratio_vs_moordyn, tension_rel_diff_vs_moordyn, sm2_rhs_ns and
the load average.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import platform
import subprocess
import sys
import time

import helitow
import numpy as np
from helitow import _core
from helitow.tow import sm2_model

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))  # the NumPy oracles
import moordyn_peer  # noqa: E402
from oracles import numpy_sm2  # noqa: E402

SPEED = 5.0  # m/s


def comparison_config(n: int):
    base = helitow.load_config()
    return base.replace(cable={"n_elements": n, "drag_model": "normal", "air_drag": False})


def best_of(fn, repeat: int, clock=time.perf_counter) -> float:
    best = math.inf
    for _ in range(repeat):
        t0 = clock()
        fn()
        best = min(best, clock() - t0)
    return best


def bench_rust(cfg, x0, dt, sim_s, repeat):
    model = sm2_model(cfg)
    n_steps = int(round(sim_s / dt))
    r0 = np.array([0.0, 0.0, -cfg.flight.altitude])
    v = np.array([SPEED, 0.0, 0.0])
    z3 = np.zeros(3)

    def run():
        run = model.simulate(x0, _core.Steps(dt, n_steps), _core.Path.linear(r0, v),
                             _core.Sm2Inputs(z3, z3, 0.0))
        assert run.failure is None
        return run.x_final

    wall = best_of(run, repeat)
    cpu = best_of(run, repeat, clock=time.thread_time)
    return wall, n_steps, run(), cpu


def bench_numpy(cfg, x0, dt, n_steps):
    P = numpy_sm2.params_from_dict(cfg.to_dict())
    r0 = np.array([0.0, 0.0, -cfg.flight.altitude])
    t0 = time.perf_counter()
    xf = numpy_sm2.rk4_tow(x0, r0, np.array([SPEED, 0.0, 0.0]), dt, n_steps, P)
    return time.perf_counter() - t0, xf


def per_segment_ns(wall, n_steps, n):
    return wall * 1e9 / (n_steps * 4 * n)


def cross_check(n: int, dt: float, t_end: float):
    """Cable alone, both ends towed at SPEED in deep water on a chord 10 deg below the
    horizontal, shorter than the cable so that it bows: steady force on the top end."""
    cfg = comparison_config(n)
    top = np.array([0.0, 0.0, 1.0])
    ang = math.radians(10.0)
    chord = 0.99 * cfg.cable.length
    bot = top + chord * np.array([-math.cos(ang), 0.0, math.sin(ang)])
    v = np.array([SPEED, 0.0, 0.0])
    model = sm2_model(cfg)
    x0 = model.straight_cable(top, bot, v)
    n_steps = int(round(t_end / dt))
    ends = _core.CableEnds(_core.Path.linear(top, v), _core.Path.linear(bot, v), np.zeros(3))
    f_top = model.simulate_cable(x0, _core.Steps(dt, n_steps, n_steps), ends).outputs[-1, :3]
    md = moordyn_peer.run_tow(n, dt, t_end, SPEED, top=tuple(top), bottom_mode="fixed_tow",
                              bottom_start=tuple(bot), ic="none")
    ours = float(np.linalg.norm(f_top))
    theirs = float(np.linalg.norm(md["top_force"]))
    return {
        "n_elements": n,
        "top_force_helitow_n": ours,
        "top_force_moordyn_n": theirs,
        "top_force_std_moordyn_n": float(np.linalg.norm(md.get("top_force_std", 0.0))),
        "rel_diff": abs(ours - theirs) / theirs,
    }


SM2_RHS_CASES = {6: 0.005, 24: 0.002, 48: 0.001}  # N: RK4 step [s]


def sm2_rhs_ns(quick: bool) -> dict:
    """Nanoseconds per SM2 right-hand side inside RK4 (CPU time of this thread / (4 x
    steps), so that time the loaded machine gives to other processes does not count; best
    of 7) in a steady tow with the default model, per N."""
    out = {}
    for n, dt in SM2_RHS_CASES.items():
        cfg = helitow.load_config().replace(cable={"n_elements": n})
        x0 = helitow.trim_tow(cfg, SPEED).state
        model = sm2_model(cfg)
        n_steps = (1000 if quick else 5000) * 6 // n
        path = _core.Path.linear(np.array([0.0, 0.0, -cfg.flight.altitude]),
                                 np.array([SPEED, 0.0, 0.0]))
        inputs = _core.Sm2Inputs(np.zeros(3), np.zeros(3), 0.0)
        best = math.inf
        for _ in range(8):  # the first is a warm-up
            t0 = time.thread_time()
            run = model.simulate(x0, _core.Steps(dt, n_steps), path, inputs)
            best = min(best, time.thread_time() - t0)
            assert run.failure is None
        out[str(n)] = best * 1e9 / (4 * n_steps)
    return out


def sm2_rhs_side_by_side(baseline: str | None, quick: bool, rounds: int = 2) -> dict:
    """sm2_rhs_ns of this build and (if given) of the build on PYTHONPATH `baseline`,
    alternating `rounds` times; the minimum of each."""
    def best(runs):
        return {k: min(r[k] for r in runs) for k in runs[0]}
    ours, theirs = [], []
    for _ in range(rounds):
        if baseline:
            env = dict(os.environ, PYTHONPATH=baseline)
            cmd = [sys.executable, __file__, "--sm2-only"] + (["--quick"] if quick else [])
            res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
            theirs.append(json.loads(res.stdout.strip().splitlines()[-1]))
        ours.append(sm2_rhs_ns(quick))
    out = {"sm2_rhs_ns": best(ours)}
    if baseline:
        out["sm2_rhs_ns_baseline"] = best(theirs)
        out["sm2_rhs_speedup_vs_baseline"] = {
            k: out["sm2_rhs_ns_baseline"][k] / out["sm2_rhs_ns"][k] for k in out["sm2_rhs_ns"]}
    return out


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="last line: one JSON object")
    p.add_argument("--quick", action="store_true", help="shorter runs (noisier)")
    p.add_argument("--baseline", metavar="PYTHONPATH",
                   help="also time sm2_rhs_ns of the helitow found on this PYTHONPATH")
    p.add_argument("--sm2-only", action="store_true",
                   help="print only sm2_rhs_ns as one JSON line (used by --baseline)")
    args = p.parse_args(argv)
    if args.sm2_only:
        res = sm2_rhs_ns(args.quick)
        print(json.dumps(res))
        return res
    if helitow.build_profile != "release":
        print("warning: helitow core is a debug build; figures are not representative")
    cases = {6: 0.005, 50: 0.001}
    sim = {6: 60.0, 50: 10.0} if not args.quick else {6: 10.0, 50: 2.0}
    np_steps = {6: 400, 50: 200} if not args.quick else {6: 100, 50: 50}
    have_md = moordyn_peer.available()
    out: dict = {"machine": platform.processor() or platform.machine(),
                 "helitow_version": helitow.__version__, "speed_mps": SPEED, "cases": {}}
    print(f"SM2 integration, RK4, steady tow at {SPEED} m/s, normal drag, no air drag")
    print(f"{'N':>3} {'dt [ms]':>8} {'code':>18} {'sim s/wall s':>13} {'ns/seg/eval':>12}")
    for n, dt in cases.items():
        cfg = comparison_config(n)
        trim = helitow.trim_tow(cfg, SPEED)
        x0 = trim.state
        w_r, steps_r, xf_r, cpu_r = bench_rust(cfg, x0, dt, sim[n], repeat=3)
        w_n, xf_n = bench_numpy(cfg, x0, dt, np_steps[n])
        # same physics: the NumPy run ends where the Rust run of the same length ends
        model = sm2_model(cfg)
        path = _core.Path.linear(np.array([0, 0, -cfg.flight.altitude], float),
                                 np.array([SPEED, 0, 0], float))
        xr = model.simulate(x0, _core.Steps(dt, np_steps[n]), path,
                            _core.Sm2Inputs(np.zeros(3), np.zeros(3), 0.0)).x_final
        agree = float(np.abs(xr - xf_n).max())
        case = {
            "dt_s": dt,
            "rust": {"sim_s_per_wall_s": steps_r * dt / w_r,
                     "ns_per_segment_eval": per_segment_ns(w_r, steps_r, n),
                     "ns_per_segment_eval_cpu": per_segment_ns(cpu_r, steps_r, n)},
            "numpy": {"sim_s_per_wall_s": np_steps[n] * dt / w_n,
                      "ns_per_segment_eval": per_segment_ns(w_n, np_steps[n], n),
                      "max_state_diff_vs_rust": agree},
        }
        if have_md:
            md = moordyn_peer.run_tow(n, dt, sim[n], SPEED, bottom_mode="point", ic="none")
            case["moordyn"] = {"sim_s_per_wall_s": md["sim_s_per_wall_s"],
                               "ns_per_segment_eval": md["ns_per_segment_eval"],
                               "ns_per_segment_eval_cpu": md["ns_per_segment_eval_cpu"]}
        case["ratio_vs_numpy"] = (case["numpy"]["ns_per_segment_eval"]
                                  / case["rust"]["ns_per_segment_eval"])
        if have_md:
            case["ratio_vs_moordyn"] = (case["moordyn"]["ns_per_segment_eval"]
                                        / case["rust"]["ns_per_segment_eval"])
            case["ratio_vs_moordyn_cpu"] = (case["moordyn"]["ns_per_segment_eval_cpu"]
                                            / case["rust"]["ns_per_segment_eval_cpu"])
        # for information: the default model (Ablow-Schechter loading, air drag)
        cfg_d = helitow.load_config().replace(cable={"n_elements": n})
        w_d, steps_d, _, _ = bench_rust(cfg_d, helitow.trim_tow(cfg_d, SPEED).state, dt, sim[n], 3)
        case["rust_default_model"] = {"sim_s_per_wall_s": steps_d * dt / w_d,
                                      "ns_per_segment_eval": per_segment_ns(w_d, steps_d, n)}
        out["cases"][str(n)] = case
        for code in ("rust", "numpy", "moordyn", "rust_default_model"):
            if code in case:
                c = case[code]
                print(f"{n:>3} {1e3 * dt:>8.1f} {code:>18} {c['sim_s_per_wall_s']:>13.1f} "
                      f"{c['ns_per_segment_eval']:>12.1f}")
        line = f"    N = {n}: Rust is {case['ratio_vs_numpy']:.0f}x NumPy"
        if have_md:
            line += (f", {case['ratio_vs_moordyn']:.2f}x MoorDyn (CPU time: "
                     f"{case['ratio_vs_moordyn_cpu']:.2f}x)")
        print(line + f" (NumPy and Rust states agree to {agree:.1e})")
    if have_md:
        xc = cross_check(50, 0.001, 60.0 if args.quick else 150.0)
        out["cross_check"] = xc
        print(f"cross-check, cable towed between two ends at {SPEED} m/s, N = 50: top force "
              f"helitow {xc['top_force_helitow_n']:.1f} N, MoorDyn "
              f"{xc['top_force_moordyn_n']:.1f} N, rel. diff {100 * xc['rel_diff']:.2f} %")
    big = out["cases"]["50"]
    out["ratio_vs_numpy"] = big["ratio_vs_numpy"]
    out["ratio_vs_numpy_n6"] = out["cases"]["6"]["ratio_vs_numpy"]
    out["ratio_vs_moordyn"] = big.get("ratio_vs_moordyn")
    out["ratio_vs_moordyn_n6"] = out["cases"]["6"].get("ratio_vs_moordyn")
    out["ratio_vs_moordyn_cpu"] = big.get("ratio_vs_moordyn_cpu")
    out["ns_per_segment_eval_n50"] = big["rust"]["ns_per_segment_eval"]
    out["tension_rel_diff_vs_moordyn"] = out.get("cross_check", {}).get("rel_diff")
    out.update(sm2_rhs_side_by_side(args.baseline, args.quick))
    print("SM2 right-hand side (cable + sonar, default model) inside RK4 [ns]:")
    for n in out["sm2_rhs_ns"]:
        line = f"    N = {n:>2}: {out['sm2_rhs_ns'][n]:8.0f}"
        if args.baseline:
            line += (f"   baseline {out['sm2_rhs_ns_baseline'][n]:8.0f}"
                     f"   speed-up {out['sm2_rhs_speedup_vs_baseline'][n]:.2f}")
        print(line)
    out["load_average"] = os.getloadavg()
    print(f"load average {out['load_average'][0]:.2f} (on {os.cpu_count()} cores)")
    if args.json:
        print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
