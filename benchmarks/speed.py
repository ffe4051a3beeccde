"""Speed, side by side in one process: path-cost throughput, one full run of each optimizer,
and the same PSO budget through mealpy and pyswarms.

    python benchmarks/speed.py [--repeats 10] [--iterations 200] [--population 30]

Sections (each a Markdown table; all timings interleaved over repeats, so machine noise
hits every entry alike; medians, min-max, and ratios taken within this one run):

1. cost evaluations per second for a population of ``--population`` on each static
   scenario, numpy reference vs. the C kernel (``swarmpath._ckernel``);
2. start-up: ``swarmpath --help`` and the first cost call with each backend, imports
   included (subprocesses; ``benchmarks/startup.py`` times whole ``swarmpath plan`` runs);
3. one full run (``swarmpath.plan``) of each of the six optimizers on ``--scenario``, plus
   IPSOBOA with the numpy cost, with its numpy loop (``IPSOBOA.fused = False``) and with
   a trivial cost (the optimizer loop alone), plus
   ``mealpy.PSO.OriginalPSO`` on the same cost wrapped per individual and
   ``pyswarms.single.GlobalBestPSO`` on the vectorised cost, same population and iterations.

Peers that are not installed (``pip install -e .[bench]``) are reported as missing.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import machine, optional, stats_ms, table  # noqa: E402

import swarmpath  # noqa: E402
from swarmpath.cost import PathCost, kernel_available  # noqa: E402
from swarmpath.optimizers import available, get_optimizer  # noqa: E402

STATIC = ("static-1", "static-2", "static-3")


def cost_throughput(population: int, waypoints: int, calls: int, rounds: int) -> str:
    backends = ["numpy"] + (["c"] if kernel_available() else [])
    rng = np.random.default_rng(0)
    rows = []
    for name in STATIC:
        costs = {b: PathCost(name, waypoints=waypoints, backend=b) for b in backends}
        ref = costs["numpy"]
        # a population like one in mid-run: an IPSOBOA plan's path, perturbed
        base = ref.encode(swarmpath.plan(name, seed=0, iterations=20, waypoints=waypoints).waypoints)
        X = np.clip(base + rng.normal(0.0, 0.02, (population, base.size)) * (ref.ub - ref.lb), ref.lb, ref.ub)
        per_call = {b: [] for b in backends}
        for b in backends:
            costs[b](X)  # warm (compiles or loads the kernel once)
        for _ in range(rounds):
            for b in backends:
                t0 = time.perf_counter()
                for _ in range(calls):
                    costs[b](X)
                per_call[b].append((time.perf_counter() - t0) / calls)
        med = {b: statistics.median(v) for b, v in per_call.items()}
        row = [name]
        for b in backends:
            row += [f"{1e6 * med[b]:.0f} ({1e6 * min(per_call[b]):.0f}-{1e6 * max(per_call[b]):.0f})",
                    f"{population / med[b]:,.0f}"]
        if "c" in med:
            row.append(f"{med['numpy'] / med['c']:.1f}x")
        rows.append(row)
    header = ["scenario"]
    for b in backends:
        header += [f"{b} µs/call (min-max)", f"{b} paths/s"]
    if "c" in backends:
        header.append("C speed-up")
    return (f"Cost of a population of {population} ({waypoints} waypoints), median of {rounds} "
            f"rounds of {calls} calls:\n\n" + table(header, rows))


def _subprocess_seconds(code: list[str], runs: int) -> list[float]:
    ts = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(code, check=True, capture_output=True)
        ts.append(time.perf_counter() - t0)
    return ts


def startup(runs: int) -> str:
    rows = []
    cli = [sys.executable, "-c", "import sys; from swarmpath.cli import main; sys.argv=['swarmpath','--help']; main()"]
    bare = [sys.executable, "-c", "pass"]
    entries = [("python -c pass (interpreter alone)", bare), ("swarmpath --help", cli)]
    first = ("import numpy as np; from swarmpath.cost import PathCost; c = PathCost('static-3', backend=%r); "
             "c(np.tile(c.lb, (30, 1)))")
    entries.append(("first cost call, numpy (imports included)", [sys.executable, "-c", first % "numpy"]))
    if kernel_available():
        entries.append(("first cost call, C (imports included)", [sys.executable, "-c", first % "c"]))
    times = {label: [] for label, _ in entries}
    for _ in range(runs):  # interleaved
        for label, code in entries:
            times[label] += _subprocess_seconds(code, 1)
    rows = [[label, *(f"{v:.0f}" for v in stats_ms(ts))] for label, ts in times.items()]
    return f"Fresh processes, {runs} runs each:\n\n" + table(["what", "median (ms)", "min (ms)", "max (ms)"], rows)


def full_runs(scenario: str, population: int, iterations: int, waypoints: int, repeats: int,
              peers: bool = True) -> str:
    cost = PathCost(scenario, waypoints=waypoints)
    backend = cost.backend
    lb, ub = cost.lb, cost.ub
    entries: dict[str, callable] = {}

    def plan_entry(algorithm, cost_backend=None):
        def run(seed):
            old = os.environ.get("SWARMPATH_COST_BACKEND")
            if cost_backend:
                os.environ["SWARMPATH_COST_BACKEND"] = cost_backend
            try:
                r = swarmpath.plan(scenario, algorithm=algorithm, seed=seed, population=population,
                                   iterations=iterations, waypoints=waypoints)
            finally:
                if cost_backend:
                    if old is None:
                        del os.environ["SWARMPATH_COST_BACKEND"]
                    else:
                        os.environ["SWARMPATH_COST_BACKEND"] = old
            return r.cost.total, r.evaluations
        return run

    for a in available():
        entries[f"{a} ({backend} cost)"] = plan_entry(a)
    if backend != "numpy":
        entries["ipsoboa (numpy cost)"] = plan_entry("ipsoboa", "numpy")

    from swarmpath.optimizers.ipsoboa import IPSOBOA, fused_kernels

    def numpy_loop(run):
        def wrapped(seed):
            IPSOBOA.fused = False
            try:
                return run(seed)
            finally:
                IPSOBOA.fused = None
        return wrapped

    trivial_opt = get_optimizer("ipsoboa", population=population, iterations=iterations)

    def trivial(seed):
        r = trivial_opt.minimize(lambda X: ((X - 3.0) ** 2).sum(axis=1), lb, ub, np.random.default_rng(seed))
        return float("nan"), r.evaluations

    fused = fused_kernels() is not None
    if fused:
        entries[f"ipsoboa ({backend} cost, numpy loop)"] = numpy_loop(plan_entry("ipsoboa"))
    entries[f"ipsoboa loop alone ({'compiled' if fused else 'numpy'} loop, trivial cost)"] = trivial
    if fused:
        entries["ipsoboa loop alone (numpy loop, trivial cost)"] = numpy_loop(trivial)

    mealpy = optional("mealpy") if peers else None
    if mealpy is not None:
        from mealpy import PSO, FloatVar

        def per_individual(x):  # what mealpy requires: one solution -> one float
            return float(cost(x[None, :])[0])

        def mealpy_run(seed):
            model = PSO.OriginalPSO(epoch=iterations, pop_size=population)
            problem = {"obj_func": per_individual, "bounds": FloatVar(lb=lb, ub=ub), "minmax": "min",
                       "log_to": None}
            best = model.solve(problem, seed=seed)
            return float(best.target.fitness), population * (iterations + 1)

        entries[f"mealpy OriginalPSO (per-individual {backend} cost)"] = mealpy_run
    pyswarms = optional("pyswarms.single") if peers else None
    if pyswarms is not None:
        def pyswarms_run(seed):
            np.random.seed(seed)  # pyswarms draws from numpy's global generator
            opt = pyswarms.GlobalBestPSO(n_particles=population, dimensions=lb.size,
                                         options={"c1": 0.5, "c2": 0.3, "w": 0.9}, bounds=(lb, ub))
            best, _ = opt.optimize(cost, iters=iterations, verbose=False)
            return float(best), population * iterations

        entries[f"pyswarms GlobalBestPSO (vectorised {backend} cost)"] = pyswarms_run
        import logging

        logging.getLogger("pyswarms").setLevel(logging.ERROR)

    for run in entries.values():  # warm: imports, kernel, caches
        run(10_000)
    times = {k: [] for k in entries}
    best = {k: [] for k in entries}
    evals = {}
    for seed in range(repeats):
        for k, run in entries.items():  # interleaved
            t0 = time.perf_counter()
            f, n = run(seed)
            times[k].append(time.perf_counter() - t0)
            best[k].append(f)
            evals[k] = n
    ref = statistics.median(times[f"ipsoboa ({backend} cost)"])
    rows = []
    for k, ts in times.items():
        med, lo, hi = stats_ms(ts)
        fb = statistics.median(best[k])
        rows.append([k, f"{med:.1f}", f"{lo:.1f}-{hi:.1f}", f"{statistics.median(ts) / ref:.2f}",
                     evals[k], "-" if np.isnan(fb) else f"{fb:.1f}"])
    return (f"One full run on {scenario} (population {population}, {iterations} iterations, "
            f"{waypoints} waypoints), {repeats} seeds, interleaved; ratio = median time / IPSOBOA's median:\n\n"
            + table(["run", "median (ms)", "min-max (ms)", "time ratio vs ipsoboa", "evaluations",
                     "median best cost"], rows))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="static-3")
    ap.add_argument("--repeats", type=int, default=10)
    ap.add_argument("--population", type=int, default=30)
    ap.add_argument("--iterations", type=int, default=200)
    ap.add_argument("--waypoints", type=int, default=10)
    ap.add_argument("--cost-calls", type=int, default=200, help="cost calls per timing round")
    ap.add_argument("--startup-runs", type=int, default=5)
    ap.add_argument("--no-peers", action="store_true", help="leave mealpy and pyswarms out")
    args = ap.parse_args(argv)
    print(f"Machine: {machine()}\n")
    print(cost_throughput(args.population, args.waypoints, args.cost_calls, max(3, args.repeats)), "\n")
    if args.startup_runs > 0:
        print(startup(args.startup_runs), "\n")
    print(full_runs(args.scenario, args.population, args.iterations, args.waypoints, args.repeats,
                    peers=not args.no_peers))


if __name__ == "__main__":
    main()
