"""The README's inverse-simulation table: ``bench_inverse.py --json`` for the teardrop at
several cable discretisations, on one core and on two, each case in a fresh process, all
cases in one run (so their ratios are comparable on a shared machine).

"One core" pins the process to one CPU (``os.sched_setaffinity``) with one rayon worker;
"two" leaves it on every CPU with ``is1_threads`` = 2. The load average before and after
each case is recorded with it. Prints a Markdown table and, with --json, one JSON object
(the list of cases) as the last line.
Run: python benchmarks/bench_inverse_table.py [--n 6 12 24 48] [--cores 1 2] [--json]
     [--repeat R] [--set SECTION.KEY=VALUE ...]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _load() -> float:
    return os.getloadavg()[0]


def run_case(n: int, cores: int, extra: list[str]) -> dict:
    """One bench_inverse run in a child process: its JSON, with the load around it."""
    cmd = [sys.executable, str(HERE / "bench_inverse.py"), "--json", "--n-elements", str(n),
           "--threads", str(cores), *extra]
    env = dict(os.environ, RAYON_NUM_THREADS=str(cores))
    cpus = sorted(os.sched_getaffinity(0))
    if cores > len(cpus):
        raise SystemExit(f"--cores {cores}: this machine offers {len(cpus)} CPU(s)")

    def pin() -> None:
        os.sched_setaffinity(0, set(cpus[:cores]))

    before = _load()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, preexec_fn=pin,
                          check=False)
    if done.returncode != 0:
        raise SystemExit(f"bench_inverse.py (N = {n}, {cores} core(s)) failed:\n"
                         f"{done.stderr[-2000:]}")
    out = json.loads(done.stdout.strip().splitlines()[-1])
    out.update(cores=cores, load_before=before, load_after=_load())
    return out


def table(cases: list[dict]) -> str:
    """The Markdown table: × forward is the median pair's wall ratio (every pair's in
    brackets, the host's speed drifts), CPU × forward the median pair's ratio of CPU times
    (every thread: the total work, which two cores can at best halve)."""
    rows = ["| N | cores | wall | real-time factor | × forward (each pair) | CPU × forward "
            "| setup / IS1 / IS2 / coupled | sonar error RMS / max | load |",
            "|---|---|---|---|---|---|---|---|---|"]
    for c in cases:
        p = c["profile_s"]
        prof = " / ".join(f"{p[k]:.1f}" for k in ("setup_s", "is1_s", "is2_s", "coupled_s"))
        each = ", ".join(f"{w / f:.2f}" for w, f in c["pairs_wall_forward_s"])
        rows.append(f"| {c['n_elements']} | {c['cores']} | {c['wall_s']:.1f} s | "
                    f"{c['real_time_factor']:.1f} | {c['ratio_to_forward']:.2f} ({each}) | "
                    f"{c['cpu_ratio_to_forward']:.1f} | {prof} s | "
                    f"{c['sonar_error_rms_m']:.3f} / {c['sonar_error_max_m']:.3f} m | "
                    f"{c['load_before']:.1f}–{c['load_after']:.1f} |")
    return "\n".join(rows)


def main(argv=None) -> list[dict]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, nargs="+", default=[6, 12, 24, 48])
    p.add_argument("--cores", type=int, nargs="+", default=[2, 1])
    p.add_argument("--json", action="store_true")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE")
    p.add_argument("--repeat", type=int, default=1, help="bench_inverse.py --repeat")
    args = p.parse_args(argv)
    for n in args.n:
        if n < 2:
            raise SystemExit(f"--n: a cable needs at least 2 elements, got {n}")
    extra = [a for s in args.set for a in ("--set", s)] + ["--repeat", str(args.repeat)]
    cases = []
    for cores in args.cores:
        for n in args.n:
            c = run_case(n, cores, extra)
            print(f"N = {n}, {cores} core(s): wall {c['wall_s']:.1f} s, RTF "
                  f"{c['real_time_factor']:.1f}, x forward {c['ratio_to_forward']:.1f}, "
                  f"load {c['load_before']:.1f}-{c['load_after']:.1f}", flush=True)
            cases.append(c)
    by_n = {(c["n_elements"], c["cores"]): c["wall_s"] for c in cases}
    for cores in args.cores:
        if (6, cores) in by_n and (24, cores) in by_n:
            print(f"wall(24) / wall(6) on {cores} core(s): "
                  f"{by_n[(24, cores)] / by_n[(6, cores)]:.2f}")
    print(table(cases))
    if args.json:
        print(json.dumps(cases))
    return cases


if __name__ == "__main__":
    main()
