"""Local refinement of a path with CMA-ES, inside box bounds.

CMA-ES samples around a mean with a step size sigma and adapts both (N. Hansen, "The CMA
Evolution Strategy: A Tutorial", arXiv:1604.00772). Two engines run the same protocol:

* ``engine="own"`` (the default): :class:`swarmpath.cmaes.CMAES`, swarmpath's vectorised
  numpy CMA-ES (sep-CMA-ES with ``diagonal=True``: R. Ros and N. Hansen, PPSN 2008), a
  generation in tens of microseconds;
* ``engine="cma"``: the ``cma`` package (``CMA_diagonal`` for ``diagonal=True``), the
  reference the own engine is tested against (tests/test_refine.py), about 1.5 ms of Python
  per generation. It is imported only when asked for.

Both work in the box normalised to [0, 1] per coordinate, so ``sigma`` is a fraction of each
coordinate's range. Every row the cost sees is inside the box: a sample outside is clipped
before it is evaluated, and CMA-ES is told the clipped point's cost plus a quadratic penalty
on the distance clipped away (so the distribution is pushed back inside instead of piling up
on the faces). Both stop on ``tolfun`` 1e-9, ``tolfunhist`` 1e-10 and ``tolx`` 1e-9 (in the
normalised box; ``swarmpath.cmaes`` says what each means) or when the budget is spent: a last
generation the budget cannot pay in full is evaluated in part (its first rows, the best kept,
nothing learnt from it), so the budget is used exactly unless a criterion stops the search
first.

Randomness: both draw their normal samples from the ``numpy.random.Generator`` they are given
(``cma``'s ``randn`` option), so a seed gives the same result bit for bit and numpy's global
random state is never touched.
"""

from __future__ import annotations

import sys
import warnings
from dataclasses import dataclass

import numpy as np

__all__ = ["ENGINES", "import_cma", "RefineResult", "cma_refine"]

ENGINES = ("own", "cma")
TOLFUN, TOLFUNHIST, TOLX = 1e-9, 1e-10, 1e-9


def import_cma():
    """The ``cma`` module, imported without the modules it would load for plotting.

    ``import cma`` imports ``matplotlib.pyplot`` and ``scipy.stats`` when they are installed
    (about 2 s of start-up here); neither is needed to optimise. While ``cma`` is imported
    they are marked unavailable, so ``cma`` takes its own fallbacks (no plotting from
    ``cma.plot``, its own rank correlation), and then unmarked, so they import normally later.
    """
    if "cma" in sys.modules:
        return sys.modules["cma"]
    blocked = [m for m in ("matplotlib", "matplotlib.pyplot", "scipy.stats") if m not in sys.modules]
    for m in blocked:
        sys.modules[m] = None  # makes "import m" raise ImportError
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import cma
    finally:
        for m in blocked:
            if sys.modules.get(m, 0) is None:
                del sys.modules[m]
    return cma


@dataclass(frozen=True)
class RefineResult:
    """What one :func:`cma_refine` call found: the best evaluated point (never the mean)."""

    x: np.ndarray
    cost: float
    evaluations: int
    curve: np.ndarray  # best-so-far after each generation
    stop: str = ""  # the stop criterion that ended the search, or "budget"


class _CmaPackage:
    """The ``cma`` package behind the ask / tell / stop of :class:`swarmpath.cmaes.CMAES`."""

    def __init__(self, y0, sigma, lam, rng, diagonal, budget):
        cma = import_cma()
        options = {
            "randn": lambda *shape: rng.standard_normal(shape),
            "popsize": lam,
            "maxfevals": budget,
            "verbose": -9,
            "verb_log": 0,
            "verb_disp": 0,
            "CMA_diagonal": diagonal,
            "tolfun": TOLFUN,
            "tolfunhist": TOLFUNHIST,
            "tolx": TOLX,
        }
        self.es = cma.CMAEvolutionStrategy(y0, sigma, options)
        self._Y = None
        self.stop = None

    def ask(self):
        self._Y = np.asarray(self.es.ask())
        return self._Y

    def tell(self, fitness):
        self.es.tell(list(self._Y), np.asarray(fitness, dtype=float).tolist())
        reasons = [k for k in self.es.stop() if k != "maxfevals"]  # the budget is ours to count
        self.stop = reasons[0] if reasons else None


def cma_refine(cost, x0, lb, ub, budget: int, rng: np.random.Generator, sigma: float = 0.01,
               popsize: "int | None" = None, f0: "float | None" = None, diagonal: bool = False,
               engine: str = "own") -> RefineResult:
    """Minimise ``cost`` ``(P, d) -> (P,)`` from ``x0`` with CMA-ES, at most ``budget`` rows.

    ``sigma``: initial step as a fraction of each coordinate's range; ``popsize``: lambda
    (default 4 + 3 ln d); ``f0``: ``cost(x0)`` when the caller has it (the result is never
    worse than x0: x0 is the incumbent; without it x0 is evaluated, one row of the budget);
    ``diagonal``: sep-CMA-ES; ``engine``: ``"own"`` or ``"cma"`` (the module's docstring).
    """
    if engine not in ENGINES:
        raise ValueError(f"unknown CMA-ES engine {engine!r}; choose from {', '.join(ENGINES)}")
    lb, ub = np.asarray(lb, float), np.asarray(ub, float)
    scale = np.where(ub > lb, ub - lb, 1.0)
    x0 = np.clip(np.asarray(x0, float), lb, ub)
    used = 0
    if f0 is None:
        f0 = float(cost(x0[None])[0])
        used = 1
    best_x, best_f = x0.copy(), float(f0)
    curve = []
    d = x0.size
    lam = int(popsize or (4 + int(3 * np.log(d))))
    if budget - used < 1:
        return RefineResult(best_x, best_f, used, np.array([best_f]), "budget")
    y0 = (x0 - lb) / scale
    if engine == "own":
        from swarmpath.cmaes import CMAES

        es = CMAES(y0, sigma, lam, rng, diagonal=diagonal, tolfun=TOLFUN, tolfunhist=TOLFUNHIST, tolx=TOLX)
    else:
        es = _CmaPackage(y0, sigma, lam, rng, diagonal, budget - used)
    # clipped-away distance costs this much per unit^2 of the normalised box
    penalty = 1e3 * (1.0 + abs(best_f))
    while es.stop is None and used < budget:
        Y = es.ask()
        k = min(lam, budget - used)
        if k < lam:  # the budget's last rows: evaluated, kept if better, not told
            Y = Y[:k]
        outside = Y.min() < 0.0 or Y.max() > 1.0
        Yc = Y.clip(0.0, 1.0) if outside else Y
        X = lb + Yc * scale
        F = np.asarray(cost(X), dtype=float)
        used += k
        i = int(F.argmin())
        if F[i] < best_f:
            best_f, best_x = float(F[i]), X[i].copy()
        curve.append(best_f)
        if k == lam:
            if outside:
                d2 = Y - Yc
                F = F + penalty * np.einsum("ij,ij->i", d2, d2)
            es.tell(F)
    return RefineResult(best_x, best_f, used, np.asarray(curve if curve else [best_f]), es.stop or "budget")
