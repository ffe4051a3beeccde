"""MetaBox's own baselines on its UAV set, re-implemented at its settings (docs/metabox.md).

Written from MetaBox's baseline classes (``baseline/bbo/de.py``, ``pso.py``, ``cmaes.py``), not
imported (MetaBox needs torch and DEAP). Each spends ``budget`` evaluations (MetaBox's
``maxFEs``, 2,500 on the UAV set) of a vectorised cost ``(P, d) -> (P,)`` over ``[lb, ub]``:

* ``metabox-de``: DE with NP = 50, F = 0.5, Cr = 0.5; the three parents of each trial are
  each the best of a tournament of 3 drawn with replacement from the current population (DEAP's
  ``selTournament``); binomial crossover with one forced dimension, each changed coordinate
  clipped to its bounds; a trial replaces its target when strictly better, at once (one trial
  is evaluated at a time, the population updated in place).
* ``metabox-pso``: PSO with 50 particles, phi1 = phi2 = 2, no inertia weight
  (``v = v + U(0, 2) (pbest - x) + U(0, 2) (gbest - x)``, per coordinate), speeds within
  ``+-0.5 ub`` (MetaBox's smax, half the *upper bound*, not of the range), initial speeds
  uniform in it, positions clipped to the box; particle by particle, the global best updated
  after each.
* ``metabox-cmaes``: the ``cma`` package, popsize 50, on the box normalised to [0, 1]^d
  (``bounds [0, 1]``, a sample clipped before it is scaled back), mean at the upper corner
  (``x0 = ones``), sigma0 = 0.3, ``tolfun 1e-20``, ``tolfunhist 0``. MetaBox reports the best of
  the *last* generation (its ``gbest``), kept here as ``reported``; ``cost`` is the best seen.

DEAP draws its tournaments from Python's ``random`` and MetaBox seeds numpy alone (and
``cma`` from the clock), so MetaBox's runs cannot be replayed bit for bit anywhere; here every
draw comes from the run's ``numpy.random.Generator``, the same in distribution.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["BASELINES", "BaselineResult", "run_baseline", "de", "pso", "cmaes"]


@dataclass
class BaselineResult:
    x: np.ndarray
    cost: float  # the best cost evaluated
    evaluations: int
    curve: np.ndarray  # best-so-far after the initial population, then after each generation / sweep
    seconds: float
    reported: float  # what MetaBox reports at the end (CMA-ES: its last generation's best)
    params: dict = field(default_factory=dict)


def _one(cost, x):
    return float(np.asarray(cost(np.asarray(x, dtype=float)[None, :]))[0])


def de(cost, lb, ub, rng: np.random.Generator, budget: int = 2500, NP: int = 50, F: float = 0.5,
       Cr: float = 0.5) -> BaselineResult:
    """MetaBox's DE (module docstring)."""
    t0 = time.perf_counter()
    lb, ub = np.asarray(lb, dtype=float), np.asarray(ub, dtype=float)
    d = lb.size
    pop = rng.uniform(lb, ub, size=(NP, d))
    fit = np.asarray(cost(pop), dtype=float)[:NP]
    used = NP
    best = int(np.argmin(fit))
    bx, bf = pop[best].copy(), float(fit[best])
    curve = [bf]
    while used < budget:
        for k in range(NP):
            parents = []
            for _ in range(3):
                aspirants = rng.integers(0, NP, 3)
                parents.append(aspirants[int(np.argmin(fit[aspirants]))])  # the first best on a tie
            a, b, c = (pop[i] for i in parents)
            forced = rng.integers(0, d)
            mask = rng.random(d) < Cr
            mask[forced] = True
            y = pop[k].copy()
            y[mask] = np.clip(a[mask] + F * (b[mask] - c[mask]), lb[mask], ub[mask])
            fy = _one(cost, y)
            used += 1
            if fy < fit[k]:
                pop[k], fit[k] = y, fy
            if fy < bf:
                bx, bf = y.copy(), fy
            if used >= budget:
                break
        curve.append(bf)
    return BaselineResult(bx, bf, used, np.array(curve), time.perf_counter() - t0, bf,
                          {"NP": NP, "F": F, "Cr": Cr, "evaluations": budget})


def pso(cost, lb, ub, rng: np.random.Generator, budget: int = 2500, population: int = 50, phi1: float = 2.0,
        phi2: float = 2.0) -> BaselineResult:
    """MetaBox's PSO (module docstring)."""
    t0 = time.perf_counter()
    lb, ub = np.asarray(lb, dtype=float), np.asarray(ub, dtype=float)
    d = lb.size
    smax = 0.5 * ub
    smin = -smax
    x = rng.uniform(lb, ub, size=(population, d))
    v = rng.uniform(smin, smax, size=(population, d))
    f = np.asarray(cost(x), dtype=float)[:population]
    used = population
    pb, pf = x.copy(), f.copy()
    g = int(np.argmin(f))
    gx, gf = x[g].copy(), float(f[g])
    curve = [gf]
    while used < budget:
        for i in range(population):
            u1 = rng.uniform(0.0, phi1, d)
            u2 = rng.uniform(0.0, phi2, d)
            v[i] += u1 * (pb[i] - x[i]) + u2 * (gx - x[i])
            v[i] = np.where(v[i] < smin, smin, np.where(v[i] > smax, smax, v[i]))
            x[i] += v[i]
            x[i] = np.where(x[i] < lb, lb, np.where(x[i] > ub, ub, x[i]))
            fi = _one(cost, x[i])
            used += 1
            if fi < pf[i]:
                pb[i], pf[i] = x[i].copy(), fi
            if fi < gf:
                gx, gf = x[i].copy(), fi
            if used >= budget:
                break
        curve.append(gf)
    return BaselineResult(gx, gf, used, np.array(curve), time.perf_counter() - t0, gf,
                          {"population": population, "phi1": phi1, "phi2": phi2, "evaluations": budget})


def cmaes(cost, lb, ub, rng: np.random.Generator, budget: int = 2500, popsize: int = 50,
          sigma0: float = 0.3) -> BaselineResult:
    """MetaBox's CMA-ES through the ``cma`` package (module docstring)."""
    import warnings

    import cma

    t0 = time.perf_counter()
    lb, ub = np.asarray(lb, dtype=float), np.asarray(ub, dtype=float)
    d = lb.size

    def scaled(X):
        return np.clip(np.asarray(X, dtype=float), 0.0, 1.0) * (ub - lb) + lb

    seed = int(rng.integers(1, 2**31 - 1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        es = cma.CMAEvolutionStrategy(np.ones(d), sigma0, {
            "popsize": popsize, "bounds": [0, 1], "maxfevals": budget, "tolfun": 1e-20, "tolfunhist": 0,
            "seed": seed, "verbose": -9})
        used = 0
        bx, bf = None, np.inf
        curve = []
        last = np.inf
        X = es.ask()
        while True:
            Z = scaled(X)
            y = np.asarray(cost(Z), dtype=float)
            used += len(X)
            i = int(np.argmin(y))
            last = float(y[i])
            if last < bf:
                bx, bf = Z[i].copy(), last
            curve.append(bf)
            if used >= budget:
                break
            es.tell(X, list(y))
            X = es.ask()
    return BaselineResult(bx, bf, used, np.array(curve), time.perf_counter() - t0, last,
                          {"popsize": popsize, "sigma0": sigma0, "x0": "ones (normalised)", "evaluations": budget})


BASELINES = {"metabox-de": de, "metabox-pso": pso, "metabox-cmaes": cmaes}
"""MetaBox's baselines by the names a campaign gives them."""


def run_baseline(name: str, cost, lb, ub, rng: np.random.Generator, budget: int = 2500) -> BaselineResult:
    if name not in BASELINES:
        raise ValueError(f"unknown MetaBox baseline {name!r}; choose from {', '.join(BASELINES)}")
    return BASELINES[name](cost, lb, ub, rng, budget=budget)
