"""Cost per path with and without terrain (the compiled kernel), side by side in one process.

    python benchmarks/terrain_speed.py [--rounds 30] [--calls 200]

For each pair (a flat scenario and its terrain version: static-N and static-N-terrain, the
same layout over SPSO's map, 5 m cells) and two kinds of population, the C kernel's time
per path is measured in the same process, the entries interleaved round by round so machine
noise hits them alike; the table gives the median over rounds, the range, and the ratio
terrain / flat of the medians. Populations (the same random numbers for both scenarios):

* ``random``: 30 paths uniform in the box (most cross cylinders; z anywhere in the band);
* ``near a plan``: 30 perturbations (2 % of the box) of the scenario's auto plan (seed 0):
  what an optimizer evaluates late in a run, feasible or nearly so.

A third pair runs the paper's cost over SPSO's own map read as SPSO does (1 m cells, so
a segment has ~4x the ground samples): ``spso-paper`` is the ``spso`` scenario with
``[cost] model = "paper"``, against the same scenario without its ``[terrain]``.
Target (issue 11): terrain adds at most 2x to the cost of a path.

``--baseline SO`` (a build of ``swarmpath/_ckernel`` from before terrain, e.g. the ``startup``
branch's) adds a second table: the flat scenarios' cost per path through that kernel and
through this one, interleaved in the same process (the flat path of the kernel must stay as
fast).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import machine, table  # noqa: E402

from swarmpath import plan  # noqa: E402
from swarmpath.cost import PathCost, kernel_available  # noqa: E402
from swarmpath.scenario import _BUILTIN_DIR, builtin_text, load_scenario, parse_scenario  # noqa: E402


def spso_paper_pair():
    text = builtin_text("spso").replace('model = "spso"', 'model = "paper"').replace("weights = [5, 1, 10, 1]", "")
    terrain = parse_scenario(text, source="spso-paper", base=_BUILTIN_DIR)
    return terrain.replace(terrain=None), terrain


def populations(flat, rng, P: int = 30):
    cost = PathCost(flat)
    span = cost.ub - cost.lb
    out = {"random": cost.lb + rng.random((P, cost.dimension)) * span}
    x = plan(flat, seed=0).waypoints[1:-1].reshape(-1)
    x = cost.from_enu(x.reshape(-1, 3)).reshape(-1) if cost.terrain is not None else x
    out["near a plan"] = np.clip(x + 0.02 * span * rng.standard_normal((P, cost.dimension)), cost.lb, cost.ub)
    return out


def load_kernel(path: str):
    """Another build of the extension, imported under another package name (its init function
    is ``PyInit__ckernel`` whatever the package)."""
    import importlib.machinery
    import importlib.util

    loader = importlib.machinery.ExtensionFileLoader("baseline._ckernel", path)
    spec = importlib.util.spec_from_file_location("baseline._ckernel", path, loader=loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def baseline_table(path: str, rounds: int, calls: int) -> str:
    base = load_kernel(path)
    entries = []
    for n in (1, 2, 3):
        rng = np.random.default_rng(0)
        s = load_scenario(f"static-{n}")
        X = populations(s, rng)["near a plan"]
        c = PathCost(s, backend="c")
        c(X)
        args = c._kernel_args
        out = np.empty((8, X.shape[0]))
        for which, kern in (("before", base.path_terms), ("after", c._kernel)):
            entries.append((f"static-{n}", which, kern, args, X, out))
    times = {i: [] for i in range(len(entries))}
    for _ in range(rounds):
        for i, (_, _, kern, args, X, out) in enumerate(entries):
            t0 = time.perf_counter()
            for _ in range(calls):
                kern(X, *args, out, False)
            times[i].append((time.perf_counter() - t0) / (calls * X.shape[0]))
    rows = []
    for i in range(0, len(entries), 2):
        b, a = statistics.median(times[i]), statistics.median(times[i + 1])
        rows.append([entries[i][0], f"{1e6 * b:.3f}", f"{1e6 * a:.3f}", f"{a / b:.3f}"])
    return table(["flat scenario (near a plan)", "before µs/path", "after µs/path", "after / before"], rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--calls", type=int, default=200, help="cost calls per entry and round")
    ap.add_argument("--baseline", metavar="SO", help="another build of swarmpath._ckernel to compare the flat cost with")
    args = ap.parse_args()
    if not kernel_available():
        sys.exit("the C extension swarmpath._ckernel is not built: pip install -e . first")
    pairs = [(f"static-{n}", load_scenario(f"static-{n}"), load_scenario(f"static-{n}-terrain")) for n in (1, 2, 3)]
    pairs.append(("spso map (1 m), paper cost", *spso_paper_pair()))
    entries = []  # (pair, population, which, cost, X)
    for label, flat, terrain in pairs:
        rng = np.random.default_rng(0)
        pops = populations(terrain, rng)  # near the terrain plan; the same decision vectors for both
        for pop, X in pops.items():
            for which, s in (("flat", flat), ("terrain", terrain)):
                c = PathCost(s, backend="c")
                c(X)  # warm
                entries.append((label, pop, which, c, np.ascontiguousarray(X)))
    times = {i: [] for i in range(len(entries))}
    for _ in range(args.rounds):
        for i, (_, _, _, c, X) in enumerate(entries):
            t0 = time.perf_counter()
            for _ in range(args.calls):
                c(X)
            times[i].append((time.perf_counter() - t0) / (args.calls * X.shape[0]))
    rows = []
    for i in range(0, len(entries), 2):
        label, pop, _, c_flat, X = entries[i]
        _, _, _, c_terr, _ = entries[i + 1]
        f, t = statistics.median(times[i]), statistics.median(times[i + 1])
        feas = c_terr.fast_terms(X).feasible.mean()
        rows.append([label, pop, f"{feas:.0%}", f"{1e6 * f:.2f} ({1e6 * min(times[i]):.2f}-{1e6 * max(times[i]):.2f})",
                     f"{1e6 * t:.2f} ({1e6 * min(times[i + 1]):.2f}-{1e6 * max(times[i + 1]):.2f})", f"{t / f:.2f}"])
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# {machine()}; load average {load:.2f}; {args.rounds} rounds x {args.calls} calls of 30 paths")
    print(table(["scenario", "population", "feasible over terrain", "flat µs/path (min-max)",
                 "terrain µs/path (min-max)", "terrain / flat"], rows))
    if args.baseline:
        print()
        print(baseline_table(args.baseline, args.rounds, args.calls))


if __name__ == "__main__":
    main()
