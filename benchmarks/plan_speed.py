"""Time one full plan (population 30, 200 iterations, 10 waypoints) per algorithm.

    python benchmarks/plan_speed.py [--scenario static-3] [--repeats 10] [--algorithms ipsoboa,pso]

Prints median, min and max wall time of ``swarmpath.plan`` over ``--repeats`` seeds,
each algorithm measured in the same process, interleaved, so ratios are fair.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

from swarmpath import plan
from swarmpath.optimizers import available


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="static-3")
    ap.add_argument("--repeats", type=int, default=10)
    ap.add_argument("--algorithms", default="ipsoboa")
    args = ap.parse_args()
    algos = available() if args.algorithms == "all" else args.algorithms.split(",")
    plan(args.scenario, algorithm=algos[0], seed=0, iterations=5)  # warm imports
    times = {a: [] for a in algos}
    for seed in range(args.repeats):
        for a in algos:  # interleaved: machine noise hits every algorithm alike
            t0 = time.perf_counter()
            plan(args.scenario, algorithm=a, seed=seed)
            times[a].append(time.perf_counter() - t0)
    print(f"# {platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"scenario {args.scenario}, {args.repeats} seeds")
    print("| algorithm | median (ms) | min (ms) | max (ms) |")
    print("|---|---|---|---|")
    for a, ts in times.items():
        print(f"| {a} | {1e3 * statistics.median(ts):.1f} | {1e3 * min(ts):.1f} | {1e3 * max(ts):.1f} |")


if __name__ == "__main__":
    main()
