"""The six optimizers (and mealpy's PSO) on CEC 2017 functions from ``opfunu``.

    python benchmarks/cec2017.py [--dim 10] [--seeds 10] [--functions 1,3,4,5,6,7,8,9,10] [--jobs 2]

Functions use the official CEC 2017 numbering (F2 was withdrawn from the suite):
official F1, F3, ..., F10 are opfunu's ``F12017``, ``F22017``, ..., ``F92017`` (opfunu
numbers the suite without the withdrawn F2). Shifts and rotations are opfunu's data.

opfunu evaluates one vector per call (~0.1-0.5 ms here), too slow for 10 seeds of
10000·D evaluations; each function is therefore re-expressed vectorised over a population
(``(P, D) -> (P,)``), and checked against opfunu's own ``evaluate`` on random points and
at the optimum before anything runs (relative 1e-9): the functions stay opfunu's.

Budget: ``10000 * D`` evaluations for every algorithm, population 30. Iterations per
algorithm are ``floor((budget - init) / per_iteration)``, where ``init`` and
``per_iteration`` are measured from the algorithm's own evaluation counter (IPSOBOA:
2N at start; HPSOBOA: 2N per iteration); mealpy's OriginalPSO: N at start, N per epoch.
The evaluations actually used are printed. Reported: error ``f(best) - f*``, mean ± std
error of the mean over seeds; the distance of the best point from the origin vs. that of
the optimum shows a bias toward the box centre. Two control rows (``o = 0``) put the
optimum at the origin: an algorithm much better there than shifted is biased to the centre.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import machine, optional, table  # noqa: E402

from swarmpath.optimizers import available, get_optimizer  # noqa: E402

# official number -> (opfunu class, scale applied to x - o before the rotation, kernel)
OFFICIAL = {1: 1, 3: 2, 4: 3, 5: 4, 6: 5, 7: 6, 8: 7, 9: 8, 10: 9}
SCALE = {1: 1.0, 3: 1.0, 4: 2.048 / 100, 5: 1.0, 6: 0.5 / 100, 7: 600.0 / 100, 8: 5.12 / 100,
         9: 5.12 / 100, 10: 1000.0 / 100}


def _bent_cigar(z):
    return z[:, 0] ** 2 + 1e6 * np.sum(z[:, 1:] ** 2, axis=1)


def _zakharov(z):
    s = np.sum(0.5 * z, axis=1)
    return np.sum(z ** 2, axis=1) + s ** 2 + s ** 4


def _rosenbrock(z):
    x = z + 1.0
    return np.sum(100 * (x[:, :-1] ** 2 - x[:, 1:]) ** 2 + (x[:, :-1] - 1) ** 2, axis=1)


def _rastrigin(z):
    return np.sum(z ** 2 - 10 * np.cos(2 * np.pi * z) + 10, axis=1)


def _schaffer_f7(z):
    t = z[:, :-1] ** 2 + z[:, 1:] ** 2
    return (np.sum(np.sqrt(t) * (np.sin(50.0 * t ** 0.2) + 1), axis=1) / (z.shape[1] - 1)) ** 2


def _lunacek(z, miu0=2.5, d=1.0):
    x = z + 2.5
    n = z.shape[1]
    s = 1.0 - 1.0 / (2 * np.sqrt(n + 20) - 8.2)
    miu1 = -np.sqrt((miu0 ** 2 - d) / s)
    t1 = np.sum((x - miu0) ** 2, axis=1)
    t2 = np.sum((x - miu1) ** 2, axis=1) * s + d * n
    return np.minimum(t1, t2) + 10 * (n - np.sum(np.cos(2 * np.pi * (x - miu0)), axis=1))


def _non_continuous_rastrigin(z):
    from opfunu.utils.operator import rounder  # elementwise already

    y = rounder(z, np.abs(z))
    return 2.0 * _rastrigin(y)  # opfunu sums Rastrigin over y and its roll: the same terms twice


def _levy(z):
    w = 1.0 + z / 4  # x = z + 1, w = 1 + (x - 1) / 4
    t1 = np.sin(np.pi * w[:, 0]) ** 2 + (w[:, -1] - 1) ** 2 * (1 + np.sin(2 * np.pi * w[:, -1]) ** 2)
    wi = w[:, :-1]
    return t1 + np.sum((wi - 1) ** 2 * (1 + 10 * np.sin(np.pi * wi + 1) ** 2), axis=1)


def _schwefel(z):
    z = z + 4.209687462275036e002
    n = z.shape[1]
    hi, lo = z > 500, z < -500
    m = np.fmod(np.abs(z), 500)
    fx = -z * np.sin(np.sqrt(np.abs(z)))
    fx = np.where(hi, -((500.0 - m) * np.sin(np.sqrt(500.0 - m)) - ((z - 500.0) / 100) ** 2 / n), fx)
    fx = np.where(lo, -((-500.0 + m) * np.sin(np.sqrt(500.0 - m)) - ((z + 500.0) / 100) ** 2 / n), fx)
    return np.sum(fx, axis=1) + 4.189828872724338e002 * n


KERNEL = {1: _bent_cigar, 3: _zakharov, 4: _rosenbrock, 5: _rastrigin, 6: _schaffer_f7, 7: _lunacek,
          8: _non_continuous_rastrigin, 9: _levy, 10: _schwefel}


class Problem:
    """Official CEC 2017 function ``number`` in ``dim`` dimensions, vectorised; shift optional."""

    def __init__(self, number: int, dim: int, shifted: bool = True):
        from opfunu.cec_based import cec2017

        self.number, self.dim, self.shifted = number, dim, shifted
        self.reference = getattr(cec2017, f"F{OFFICIAL[number]}2017")(ndim=dim)
        self.M = np.asarray(self.reference.f_matrix, dtype=float)
        self.o = np.asarray(self.reference.f_shift, dtype=float) if shifted else np.zeros(dim)
        self.bias = float(self.reference.f_bias)
        self.lb = np.full(dim, -100.0)
        self.ub = np.full(dim, 100.0)
        self.label = f"F{number}" + ("" if shifted else " (o = 0)")

    def __call__(self, X):
        X = np.atleast_2d(X)
        Z = (SCALE[self.number] * (X - self.o)) @ self.M.T
        return KERNEL[self.number](Z) + self.bias

    def check(self, rng: np.random.Generator, points: int = 50) -> float:
        """Largest relative difference to opfunu's ``evaluate`` (shifted problems only)."""
        X = np.vstack([rng.uniform(-100, 100, (points, self.dim)), self.o[None],
                       self.o + rng.normal(0, 1e-3, (5, self.dim))])
        mine = self(X)
        ref = np.array([self.reference.evaluate(x) for x in X])
        return float(np.max(np.abs(mine - ref) / np.maximum(np.abs(ref), 1.0)))


def budget_iterations(algorithm: str, population: int, budget: int) -> tuple[int, int]:
    """Iterations that fit ``budget`` evaluations and the evaluations they use."""
    lb, ub = np.zeros(2), np.ones(2)
    count = []
    for T in (1, 2):
        opt = get_optimizer(algorithm, population=population, iterations=T)
        count.append(opt.minimize(lambda X: X.sum(axis=1), lb, ub, np.random.default_rng(0)).evaluations)
    per_iteration = count[1] - count[0]
    init = count[0] - per_iteration
    T = (budget - init) // per_iteration
    return T, init + T * per_iteration


def run_one(task):
    algorithm, number, dim, shifted, seed, population, budget = task
    prob = Problem(number, dim, shifted)
    t0 = time.perf_counter()
    if algorithm == "mealpy-pso":
        from mealpy import PSO, FloatVar

        epochs = (budget - population) // population
        model = PSO.OriginalPSO(epoch=epochs, pop_size=population)
        best = model.solve({"obj_func": lambda x: float(prob(x[None])[0]),
                            "bounds": FloatVar(lb=prob.lb, ub=prob.ub), "minmax": "min", "log_to": None},
                           seed=seed)
        x, f, evals = np.asarray(best.solution), float(best.target.fitness), population * (epochs + 1)
    else:
        T, evals = budget_iterations(algorithm, population, budget)
        opt = get_optimizer(algorithm, population=population, iterations=T)
        r = opt.minimize(prob, prob.lb, prob.ub, np.random.default_rng(seed))
        x, f, evals = r.x, r.cost, r.evaluations
    return (algorithm, prob.label, seed, f - prob.bias, float(np.linalg.norm(x)),
            float(np.linalg.norm(prob.o)), evals, time.perf_counter() - t0)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, default=10)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--functions", default="1,3,4,5,6,7,8,9,10", help="official CEC 2017 numbers")
    ap.add_argument("--controls", default="1,5", help="functions also run with the optimum at the origin")
    ap.add_argument("--population", type=int, default=30)
    ap.add_argument("--budget-per-dim", type=int, default=10000)
    ap.add_argument("--algorithms", default="all")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--mealpy-seeds", type=int, default=3,
                    help="seeds for mealpy's PSO (~50x slower per evaluation than the others)")
    args = ap.parse_args(argv)
    if optional("opfunu") is None:
        print("opfunu is not installed (pip install -e .[bench]); nothing to run.")
        return
    print(f"Machine: {machine()}\n")
    numbers = [int(s) for s in args.functions.split(",") if s]
    controls = [int(s) for s in args.controls.split(",") if s]
    rng = np.random.default_rng(0)
    for n in numbers:
        err = Problem(n, args.dim).check(rng)
        if not err < 1e-9:
            raise SystemExit(f"vectorised F{n} differs from opfunu's evaluate by {err:.3g} (relative)")
    print(f"Vectorised F{', F'.join(map(str, numbers))} match opfunu's evaluate (relative error < 1e-9).\n")
    algorithms = available() if args.algorithms == "all" else args.algorithms.split(",")
    if optional("mealpy") is not None and args.algorithms == "all":
        algorithms.append("mealpy-pso")
    budget = args.budget_per_dim * args.dim
    problems = [(n, True) for n in numbers] + [(n, False) for n in controls if n in numbers]
    tasks = [(a, n, args.dim, sh, seed, args.population, budget)
             for seed in range(args.seeds) for (n, sh) in problems for a in algorithms
             if a != "mealpy-pso" or seed < args.mealpy_seeds]
    tasks.sort(key=lambda t: t[0] != "mealpy-pso")  # the long ones first, so both workers stay busy
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(run_one, tasks, chunksize=4))
    wall = time.perf_counter() - t0
    by = {}
    evals = {}
    for a, label, seed, err, xnorm, onorm, ev, secs in results:
        by.setdefault((label, a), []).append((err, xnorm, onorm, secs))
        evals[a] = ev
    labels = [Problem(n, args.dim, sh).label for (n, sh) in problems]
    seeds = {a: len(by[(Problem(*problems[0][:1], args.dim, problems[0][1]).label, a)]) for a in algorithms}
    header = ["function"] + [f"{a} ({seeds[a]} seeds)" for a in algorithms]
    rows = []
    for label in labels:
        row = [label]
        for a in algorithms:
            errs = [r[0] for r in by[(label, a)]]
            mean = statistics.fmean(errs)
            sem = statistics.stdev(errs) / math.sqrt(len(errs)) if len(errs) > 1 else 0.0
            row.append(f"{mean:.3g} ± {sem:.2g}")
        rows.append(row)
    print(f"D = {args.dim}, budget {budget} evaluations, population {args.population}; "
          f"error f(best) - f*, mean ± std error:\n")
    print(table(header, rows), "\n")
    rows = []
    for label in labels:
        onorm = by[(label, algorithms[0])][0][2]
        rows.append([label, f"{onorm:.1f}"] + [f"{statistics.median(r[1] for r in by[(label, a)]):.1f}"
                                                for a in algorithms])
    print("Distance from the origin (box centre): of the optimum, and median of each algorithm's best point:\n")
    print(table(["function", "optimum |o|"] + algorithms, rows), "\n")
    print(table(["algorithm", "evaluations per run", "median seconds per run"],
                [[a, evals[a], f"{statistics.median(r[3] for k, v in by.items() if k[1] == a for r in v):.2f}"]
                 for a in algorithms]))
    print(f"\nwall {wall:.0f} s with {args.jobs} processes")


if __name__ == "__main__":
    main()
