"""Best-known costs (and lower bounds) of the quality benchmark's scenarios, by long searches.

    python benchmarks/best_known.py [--scenarios all|static|random|NAME,...] [--bitstar 10]

For each scenario (static-1/2/3 and the 20 random ones of benchmarks/_quality.py), 10 free
waypoints, the paper's cost, it runs

* CMA-ES from the best candidate of each of the best homotopy classes of the route seeding,
  steps 0.3 %, 1 % and 3 % of the box, two seeds each, 15,000 evaluations a run;
* CMA-ES polishing the best so far (steps 0.1 % and 0.3 %, 15,000 evaluations, 4 runs);
* CMA-ES from the centre of the box (step 30 %, 30,000 evaluations, 2 runs);
* differential evolution (``scipy.optimize.differential_evolution``, 100,000 evaluations);
* the recommended planner with 20,000 evaluations (three seeds);
* HPSOBOA and PSO on the spherical encoding (two seeds each, their paper budget) and SPSO's
  swarm (its 500 x 200 on SPSO's encoding, one seed), each result refined by CMA-ES (15,000
  evaluations): another way through the space, which finds basins the seeds miss;
* BIT* for ``--bitstar`` seconds when OMPL is installed, its path resampled to 10 waypoints,
  scored, and refined with CMA-ES (15,000 evaluations);

(every CMA-ES here is the ``cma`` package, ``swarmpath.refine.cma_refine(..., engine="cma")``:
the reference engine, independent of the planner's own CMA-ES), and stores, per scenario, the
best cost, its waypoints, the method that found it, every method's best, and the lower bound
``w1 sqrt(L2^2 + dz^2) + w3 (|z_s - mid| + |z_g - mid|)`` (``swarmpath.routes.cost_lower_bound``,
L2 = the exact shortest 2D route around the collision discs that cannot be overflown), in
benchmarks/data/best_known.json. Entries of scenarios not rerun are kept; a rerun keeps the
better of the old and the new best.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _quality as Q  # noqa: E402
from _common import machine  # noqa: E402

from swarmpath.cost import PathCost  # noqa: E402
from swarmpath.refine import cma_refine  # noqa: E402
from swarmpath.routes import cost_lower_bound, seed_routes  # noqa: E402


GROUPS = ("seeds", "polish", "centre", "de", "auto", "spherical", "bitstar")
CMA = "cma"  # the searches' CMA-ES: the cma package (the reference engine), as when the stored results were made


def search(scenario, bitstar: float, log, only=GROUPS, waypoints: int = 10, lower_bound=cost_lower_bound) -> dict:
    """The best feasible path the searches of ``only`` find, with ``waypoints`` free waypoints;
    ``lower_bound``: ``PathCost -> float`` (or None: the entry's bound is then None)."""
    cost = PathCost(scenario, waypoints=waypoints)
    best = {"cost": np.inf, "x": None, "method": None}
    methods: dict[str, float] = {}

    def offer(method, x, f):
        f = float(f)
        if not cost.breakdown(x).feasible:
            return
        methods[method] = min(methods.get(method, np.inf), f)
        if f < best["cost"]:
            best.update(cost=f, x=np.asarray(x, float).copy(), method=method)

    routes = seed_routes(cost)
    X = routes.paths[:, 1:-1].reshape(routes.paths.shape[0], -1)
    F = cost(X)
    for i in range(X.shape[0]):
        offer("seed", X[i], F[i])
    starts = []
    for c in np.unique(routes.classes):
        members = np.flatnonzero(routes.classes == c)
        i = members[np.argmin(F[members])]
        starts.append((float(F[i]), i))
    starts.sort()
    for f0, i in starts[:3] if "seeds" in only else ():
        for sigma in (0.003, 0.01, 0.03):
            for s in range(2):
                r = cma_refine(cost, X[i], cost.lb, cost.ub, 15000, np.random.default_rng(s), sigma=sigma, f0=f0,
                               engine=CMA)
                offer(f"cma from seeds (step {sigma:g})", r.x, r.cost)
    log(f"  seeds + CMA: {best['cost']:.4f}")
    import swarmpath

    for s in range(3) if "auto" in only else ():  # the recommended planner with a long budget
        r = swarmpath.plan(scenario, algorithm="auto", evaluations=20000, seed=s, waypoints=waypoints)
        offer("auto, 20,000 evaluations", r.waypoints[1:-1].reshape(-1), r.cost.total)
    for s in range(4) if "polish" in only and best["x"] is not None else ():
        sigma = (0.001, 0.003)[s % 2]
        r = cma_refine(cost, best["x"], cost.lb, cost.ub, 15000, np.random.default_rng(100 + s), sigma=sigma,
                       f0=best["cost"], engine=CMA)
        offer("cma polish", r.x, r.cost)
    for s in range(2) if "centre" in only else ():
        r = cma_refine(cost, 0.5 * (cost.lb + cost.ub), cost.lb, cost.ub, 30000, np.random.default_rng(200 + s),
                       sigma=0.3, engine=CMA)
        offer("cma from the box centre", r.x, r.cost)
    if "de" in only:
        from scipy.optimize import differential_evolution

        de = differential_evolution(lambda Xt: cost(np.ascontiguousarray(Xt.T)), list(zip(cost.lb, cost.ub)),
                                    vectorized=True, updating="deferred", popsize=15, maxiter=100000 // 450,
                                    seed=1, polish=False, tol=0.0)
        offer("differential evolution", de.x, de.fun)
    spherical = (("hpsoboa", "spherical", 2), ("pso", "spherical", 2), ("spso", None, 1)) if "spherical" in only else ()
    for algorithm, encoding, seeds in spherical:
        for s in range(seeds):
            r = swarmpath.plan(scenario, algorithm=algorithm, encoding=encoding, seed=s, waypoints=waypoints)
            x = r.waypoints[1:-1].reshape(-1)
            offer(f"{algorithm} {encoding or 'spherical-spso'}", x, r.cost.total)
            rr = cma_refine(cost, x, cost.lb, cost.ub, 15000, np.random.default_rng(400 + s), sigma=0.003,
                            engine=CMA)
            offer(f"{algorithm} {encoding or 'spherical-spso'} + CMA", rr.x, rr.cost)
    log(f"  + polish, random CMA, DE, spherical swarms: {best['cost']:.4f}")
    if bitstar > 0 and "bitstar" in only and Q.ompl_available():
        pts, _ = Q.ompl_plan(scenario, "BITstar", bitstar, seed=0)
        if pts is not None:
            x = Q.resample(pts, waypoints)[1:-1].reshape(-1)
            offer(f"BIT* {bitstar:g} s", x, cost(x[None])[0])
            r = cma_refine(cost, x, cost.lb, cost.ub, 15000, np.random.default_rng(300), sigma=0.003, engine=CMA)
            offer(f"BIT* {bitstar:g} s + CMA", r.x, r.cost)
        log(f"  + BIT*: {best['cost']:.4f}")
    b = cost.breakdown(best["x"])
    return {
        "cost": best["cost"],
        "method": best["method"],
        "length": b.length,
        "lower_bound": None if lower_bound is None else lower_bound(cost),
        "waypoints": cost.path(best["x"]).tolist(),
        "methods": {k: v for k, v in sorted(methods.items(), key=lambda kv: kv[1])},
    }


def merge_entry(old: "dict | None", entry: dict, seconds: float) -> dict:
    """A rerun's entry added to the stored one (``old``, None for none): the better of the two,
    every method's best cost, the seconds of both."""
    if old is not None:
        methods = dict(old["methods"])
        methods.update({k: min(v, methods.get(k, v)) for k, v in entry["methods"].items()})
        seconds += old.get("seconds", 0.0)
        if old["cost"] <= entry["cost"]:
            entry = old
        entry["methods"] = dict(sorted(methods.items(), key=lambda kv: kv[1]))
    entry["seconds"] = round(seconds, 1)
    return entry


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default="all", help="all, static, random, or names (comma-separated)")
    ap.add_argument("--bitstar", type=float, default=10.0, help="BIT* seconds (0: skip)")
    ap.add_argument("--only", default=",".join(GROUPS),
                    help=f"the searches to run, comma-separated (default: all of {', '.join(GROUPS)})")
    ap.add_argument("--data", default=str(Q.BEST_KNOWN),
                    help="the JSON file read and written (default: benchmarks/data/best_known.json); two searches over "
                    "disjoint scenarios can run side by side into two files, then --merge")
    ap.add_argument("--merge", metavar="FILE,...", help="merge these files into --data (the better entry of each "
                    "scenario wins) and stop")
    args = ap.parse_args(argv)
    target = Path(args.data)
    if args.merge:
        data = json.loads(target.read_text()) if target.exists() else {"scenarios": {}}
        for name in args.merge.split(","):
            other = json.loads(Path(name).read_text())
            for scen, entry in other.get("scenarios", {}).items():
                old = data["scenarios"].get(scen)
                if old is None or entry["cost"] < old["cost"]:
                    if old is not None:
                        entry["methods"] = {**old["methods"], **{k: min(v, old["methods"].get(k, v))
                                                                 for k, v in entry["methods"].items()}}
                    data["scenarios"][scen] = entry
            data["machine"] = other.get("machine")
        data["command"] = ("python benchmarks/best_known.py --scenarios all (run as two halves side by side with "
                           "--data, then merged with --merge)")
        target.write_text(json.dumps(data, indent=1) + "\n")
        return
    if args.scenarios in ("all", "static", "random"):
        scenarios = Q.benchmark_scenarios(args.scenarios)
    else:
        wanted = set(args.scenarios.split(","))
        scenarios = [(n, s) for n, s in Q.benchmark_scenarios("all") if n in wanted]
    data = json.loads(target.read_text()) if target.exists() else {}
    data.setdefault("scenarios", {})
    for name, scenario in scenarios:
        t0 = time.perf_counter()
        print(f"{name}:", file=sys.stderr, flush=True)
        entry = search(scenario, args.bitstar, lambda m: print(m, file=sys.stderr, flush=True),
                       only=tuple(g.strip() for g in args.only.split(",")))
        seconds = time.perf_counter() - t0
        data["scenarios"][name] = merge_entry(data["scenarios"].get(name), entry, seconds)
        print(f"{name}: best {entry['cost']:.4f} ({entry['method']}), lower bound {entry['lower_bound']:.4f}",
              file=sys.stderr, flush=True)
        command = "python benchmarks/best_known.py " + " ".join(argv if argv is not None else sys.argv[1:])
        if data.get("command"):  # the commands that made the stored entries, in order, each once
            command = data["command"] if command in data["command"] else data["command"] + "; then " + command
        data["command"] = command
        data["machine"] = machine()
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps(data, indent=1) + "\n")  # after every scenario: resumable


if __name__ == "__main__":
    main()
