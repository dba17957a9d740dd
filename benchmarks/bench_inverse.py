"""Benchmark of the inverse simulation of the seed's teardrop (156 s, N = 6, no turbulence),
measured in one run against a plain forward simulation of the coupled model over the same
maneuver (the applied controls replayed step by step, the same Rust calls without IS1 and
IS2).

Prints the wall time, the real-time factor (simulated maneuver seconds per wall second),
the ratio to the forward simulation, and where the time goes (setup = trims; IS1 = SM2
predictions; IS2 = SM1 Newton integrations; coupled = the forward steps). With --json the
last line is one JSON object with at least wall_s, real_time_factor, ratio_to_forward,
threads (rayon's workers for IS1's batched predictions) and profile_s, and the CPU times
cpu_s, forward_cpu_s and their cpu_ratio_to_forward (all threads: the total work).
Run: python benchmarks/bench_inverse.py [--json] [--maneuver teardrop|turn90]
     [--n-elements N] [--threads T] [--repeat R] [--set inverse.is1_jac_elements=6 ...]
(--repeat R: R inverse + forward pairs, each back to back; the median pair by ratio is
reported and every pair's times are listed.)
(--threads sets [inverse] is1_threads; RAYON_NUM_THREADS sets rayon's default pool.)
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import helitow
import helitow._core as _core
import numpy as np
from helitow import inverse, maneuvers
from helitow.coupled import coupled_step, simulate_coupled


def _pair(cfg, man, duration):
    """(result, inverse wall [s], forward wall [s], inverse CPU [s], forward CPU [s]): the
    inverse simulation, then the forward replay of its applied controls on the coupled
    model, 0.2 s at a time (CPU: the process's, every thread's)."""
    t0, c0 = time.perf_counter(), time.process_time()
    res = inverse.inverse_simulate(cfg, man, duration=duration)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    x = res.arrays["x"][:, 0].copy()
    dt_is = cfg.inverse.dt
    dt_c = coupled_step(cfg.replace(flight={"speed": man.speed}), dt_is, man.speed)
    t1, c1 = time.perf_counter(), time.process_time()
    for k in range(res.t.size - 1):
        x, _, _ = simulate_coupled(cfg, x, res.controls[:, k + 1], dt_is, t0=k * dt_is, dt=dt_c)
    return res, wall, time.perf_counter() - t1, cpu, time.process_time() - c1


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true")
    p.add_argument("--maneuver", default="teardrop", choices=("teardrop", "turn90"))
    p.add_argument("--n-elements", type=int, default=None, help="cable.n_elements")
    p.add_argument("--threads", type=int, default=None, help="[inverse] is1_threads")
    p.add_argument("--duration", type=float, default=None, help="simulate only this long [s]")
    p.add_argument("--repeat", type=int, default=1,
                   help="inverse + forward pairs; the median pair by ratio is reported")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override a setting (value parsed as JSON, else a string)")
    args = p.parse_args(argv)
    cfg = helitow.load_config()
    over: dict = {}
    if args.n_elements is not None:
        over.setdefault("cable", {})["n_elements"] = args.n_elements
    if args.threads is not None:
        over.setdefault("inverse", {})["is1_threads"] = args.threads
    for item in args.set:
        key, _, val = item.partition("=")
        sec, _, name = key.partition(".")
        try:
            v = json.loads(val)
        except json.JSONDecodeError:
            v = val
        over.setdefault(sec, {})[name] = v
    if over:
        cfg = cfg.replace(**over)
    man = getattr(maneuvers, args.maneuver)()
    if args.repeat < 1:
        raise SystemExit(f"--repeat: at least 1, got {args.repeat}")
    pairs = [_pair(cfg, man, args.duration) for _ in range(args.repeat)]
    # the median pair by ratio (each pair measured back to back: the host's speed drifts)
    res, wall, fwd, cpu, fwd_cpu = sorted(pairs, key=lambda p: p[1] / p[2])[len(pairs) // 2]
    sim_t = float(res.t[-1])
    prof = res.metadata["profile"]
    out = {
        "maneuver": man.name,
        "maneuver_duration_s": man.duration,
        "simulated_s": sim_t,
        "complete": res.success,
        "message": res.message,
        "wall_s": wall,
        "real_time_factor": sim_t / wall,
        "forward_wall_s": fwd,
        "ratio_to_forward": wall / fwd,
        "pairs_wall_forward_s": [[w, f] for _, w, f, _, _ in pairs],
        # CPU time of every thread: the inverse's total work against the forward's (wall
        # ratio >= this / the cores the inverse keeps busy)
        "cpu_s": cpu,
        "forward_cpu_s": fwd_cpu,
        "cpu_ratio_to_forward": cpu / fwd_cpu,
        "pairs_cpu_ratio": [c / fc for _, _, _, c, fc in pairs],
        "profile_s": prof,
        "n_elements": cfg.cable.n_elements,
        "threads": int(_core.parallel_threads(cfg.inverse.is1_threads)),
        "settings": over,
        "sonar_error_rms_m": float(np.sqrt(np.mean(res.sonar_error ** 2))),
        "sonar_error_max_m": float(res.sonar_error.max()),
        "machine": platform.machine(),
        "build_profile": helitow.build_profile,
    }
    print(f"{man.name}: {sim_t:.1f} of {man.duration:.1f} s simulated at N = "
          f"{cfg.cable.n_elements}, {out['threads']} thread(s) "
          f"({'complete' if res.success else res.message})")
    print(f"inverse simulation wall {wall:.1f} s, real-time factor {sim_t / wall:.2f}; "
          f"plain coupled forward run {fwd:.2f} s; ratio {wall / fwd:.1f} (CPU time "
          f"{cpu:.1f} s against {fwd_cpu:.2f} s: {cpu / fwd_cpu:.1f})")
    tot = sum(prof.values())
    print("where the time goes: " + ", ".join(f"{k[:-2]} {v:.1f} s ({100 * v / tot:.0f} %)"
                                             for k, v in prof.items()))
    if args.json:
        print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
