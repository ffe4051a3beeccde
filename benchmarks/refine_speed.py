"""auto's speed with its two CMA-ES engines, in-process: swarmpath's own and the ``cma`` package.

    python benchmarks/refine_speed.py [--runs 7] [--budgets 1000,6000] [--scenarios static-1,static-2,static-3]
                                      [--generations 300] [--engines own,cma] [--json FILE]

Everything runs in this one process after a warm-up plan (imports done, the compiled kernel
loaded, ``cma`` imported), the two engines interleaved run by run so the machine's noise hits
them alike; every number is a median over ``--runs`` runs.

1. One CMA-ES generation alone (``ask`` + ``tell``, d = 30, lambda = 30, diagonal covariance,
   random fitness values: no cost function): :class:`swarmpath.cmaes.CMAES` against
   ``cma.CMAEvolutionStrategy`` with ``CMA_diagonal``, microseconds per generation over
   ``--generations`` generations.
2. ``swarmpath.plan(scenario, evaluations=B, seed=s, engine=E)`` (auto's defaults otherwise),
   per scenario, budget and engine, seeds 0..runs-1: the wall time of the whole call
   (``time.perf_counter``; the target is a median <= 20 ms at 1,000 evaluations and <= 100 ms
   at 6,000) and its CPU time (``time.process_time``, less sensitive to other processes), each
   split into the refinement (inside ``swarmpath.refine.cma_refine``: the CMA-ES and the cost
   evaluations it asks for, whose CPU time, ``PathCost.__call__``, is given apart) and the rest (route seeding and scoring its candidates, PathCost
   set-up, the final breakdown), and the gap to the best-known cost
   (benchmarks/data/best_known.json), median and max.

``--engines own`` times one engine alone (the other's allocations, e.g. the ``cma`` package's
archive, then trigger no garbage collection inside its plans). Prints Markdown tables, the
machine and the load average; ``--json FILE`` keeps the raw runs.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _quality as Q  # noqa: E402
from _common import machine, table  # noqa: E402

import swarmpath  # noqa: E402
import swarmpath.refine as refine  # noqa: E402
from swarmpath.cmaes import CMAES  # noqa: E402
from swarmpath.cost import PathCost  # noqa: E402

ENGINES = ("own", "cma")
TARGET_MS = {1000: 20.0, 6000: 100.0}


def generation_times(generations: int, runs: int, engines=ENGINES) -> dict:
    """Microseconds per ask + tell of each engine (median over ``runs`` rounds)."""
    cma = refine.import_cma() if "cma" in engines else None
    d, lam = 30, 30
    fit = np.random.default_rng(1)
    out = {e: [] for e in engines}
    for r in range(runs):
        for engine in engines:
            rng = np.random.default_rng(r)
            F = fit.random((generations, lam))
            if engine == "own":
                es = CMAES(np.full(d, 0.5), 1e-3, lam, rng, diagonal=True, tolfun=0, tolfunhist=0, tolx=0)
                t0 = time.perf_counter()
                for g in range(generations):
                    es.ask()
                    es.tell(F[g])
            else:
                es = cma.CMAEvolutionStrategy(np.full(d, 0.5), 1e-3, {
                    "randn": lambda *shape: rng.standard_normal(shape), "popsize": lam, "CMA_diagonal": True,
                    "verbose": -9, "verb_log": 0, "verb_disp": 0, "tolfun": 0, "tolfunhist": 0, "tolx": 0})
                t0 = time.perf_counter()
                for g in range(generations):
                    X = es.ask()
                    es.tell(X, F[g].tolist())
            out[engine].append((time.perf_counter() - t0) / generations)
    return {e: 1e6 * statistics.median(v) for e, v in out.items()}


class _RefineClock:
    """Wraps ``swarmpath.refine.cma_refine`` (auto looks it up at every run) to time it, and
    ``PathCost.__call__`` to time the cost evaluations made inside it."""

    def __init__(self) -> None:
        self.seconds = self.cpu = self.cost_cpu = 0.0
        self.inside = False
        self.inner = refine.cma_refine
        self.cost_call = PathCost.__call__
        clock = self

        def timed_cost(path_cost, X):
            if not clock.inside:
                return clock.cost_call(path_cost, X)
            c0 = time.process_time()
            try:
                return clock.cost_call(path_cost, X)
            finally:
                clock.cost_cpu += time.process_time() - c0

        self.timed_cost = timed_cost

    def __call__(self, *args, **kwargs):
        t0, c0 = time.perf_counter(), time.process_time()
        self.inside = True
        try:
            return self.inner(*args, **kwargs)
        finally:
            self.inside = False
            self.seconds += time.perf_counter() - t0
            self.cpu += time.process_time() - c0


def plans(scenarios, budgets, runs: int, best: dict, engines=ENGINES) -> dict:
    clock = _RefineClock()
    refine.cma_refine = clock
    PathCost.__call__ = clock.timed_cost
    try:
        for engine in engines:  # warm-up: imports, the compiled kernel, cma
            swarmpath.plan("static-1", evaluations=200, seed=0, engine=engine)
        rows = {}
        for name, scenario in scenarios:
            ref = best[name]["cost"]
            for budget in budgets:
                for seed in range(runs):
                    for engine in engines:
                        clock.seconds = clock.cpu = clock.cost_cpu = 0.0
                        c0, t0 = time.process_time(), time.perf_counter()
                        r = swarmpath.plan(scenario, evaluations=budget, seed=seed, engine=engine)
                        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
                        gap = 100 * (r.cost.total - ref) / ref if r.feasible else math.inf
                        rows.setdefault(f"{name}|{budget}|{engine}", []).append(
                            {"wall": wall, "cpu": cpu, "refine": clock.seconds, "refine_cpu": clock.cpu,
                             "refine_cost_cpu": clock.cost_cpu, "gap": gap,
                             "evaluations": r.evaluations})
                print(f"{name} {budget} done", file=sys.stderr, flush=True)
    finally:
        refine.cma_refine = clock.inner
        PathCost.__call__ = clock.cost_call
    return rows


def med(rows, key) -> float:
    return statistics.median(r[key] for r in rows)


def report(gen: dict, rows: dict, runs: int, generations: int, load, engines=ENGINES) -> None:
    print(f"Machine: {machine()}; load average {load[0]:.2f} before, {os.getloadavg()[0]:.2f} after; "
          f"{runs} runs per row, medians.\n")
    print(f"#### One generation (ask + tell), d = 30, lambda = 30, diagonal; {generations} generations a run\n")
    print(table(["engine", "us per generation", f"x {engines[0]}"],
                [[e, f"{gen[e]:.0f}", f"{gen[e] / gen[engines[0]]:.1f}"] for e in engines]) + "\n")
    print("#### auto plans in-process: swarmpath.plan(..., evaluations=B, engine=E)\n")
    body = []
    for key, rs in rows.items():
        name, budget, engine = key.split("|")
        other = rows.get(f"{name}|{budget}|{'cma' if engine == 'own' else 'own'}", rs)
        target = TARGET_MS.get(int(budget))
        wall = 1e3 * med(rs, "wall")
        met = "-" if target is None else ("yes" if wall <= target else "no")
        gaps = [r["gap"] for r in rs]
        rest = 1e3 * statistics.median(r["wall"] - r["refine"] for r in rs)
        rest_cpu = 1e3 * statistics.median(r["cpu"] - r["refine_cpu"] for r in rs)
        body.append([name, budget, engine, f"{wall:.1f}", f"{1e3 * med(rs, 'cpu'):.1f}",
                     f"{1e3 * med(rs, 'refine'):.1f} / {1e3 * med(rs, 'refine_cpu'):.1f}",
                     f"{1e3 * med(rs, 'refine_cost_cpu'):.1f}", f"{rest:.1f} / {rest_cpu:.1f}",
                     f"{med(rs, 'wall') / med(other, 'wall'):.2f}", f"{statistics.median(gaps):.3f}",
                     f"{max(gaps):.3f}", f"{sum(math.isfinite(g) for g in gaps)}/{len(gaps)}",
                     f"{target:g}: {met}" if target else met])
    print(table(["scenario", "evaluations", "engine", "wall ms", "CPU ms", "refinement wall / CPU ms",
                 "its cost CPU ms", "rest wall / CPU ms",
                 "wall / other engine's", "median gap %", "max gap %", "feasible", "target ms: met?"], body))
    print("\n(refinement: inside swarmpath.refine.cma_refine, its cost evaluations included; rest: the "
          "plan's time less that: route seeding and scoring, PathCost set-up, the final breakdown.)")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--budgets", default="1000,6000")
    ap.add_argument("--scenarios", default="static-1,static-2,static-3")
    ap.add_argument("--generations", type=int, default=300, help="generations a run in the engine-only timing")
    ap.add_argument("--engines", default=",".join(ENGINES), help="the engines timed (default: %(default)s)")
    ap.add_argument("--json", help="also write the raw runs here")
    args = ap.parse_args(argv)
    best = Q.load_best_known().get("scenarios", {})
    wanted = args.scenarios.split(",")
    pool = Q.benchmark_scenarios("all" if any(n.startswith("random") for n in wanted) else "static")
    scenarios = [(n, s) for n, s in pool if n in wanted]
    engines = tuple(args.engines.split(","))
    if not engines or any(e not in ENGINES for e in engines):
        ap.error(f"--engines: choose from {', '.join(ENGINES)}")
    load = os.getloadavg()
    gen = generation_times(args.generations, args.runs, engines)
    rows = plans(scenarios, [int(b) for b in args.budgets.split(",")], args.runs, best, engines)
    report(gen, rows, args.runs, args.generations, load, engines)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            clean = {k: [{f: (v if math.isfinite(v) else None) for f, v in r.items()} for r in rs]
                     for k, rs in rows.items()}
            json.dump({"machine": machine(), "generation_us": gen, "plans": clean}, fh, indent=1)


if __name__ == "__main__":
    main()
