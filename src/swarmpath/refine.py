"""Local refinement of a path with CMA-ES (the ``cma`` package), inside box bounds.

CMA-ES samples around a mean with a step size sigma and adapts both (N. Hansen, "The CMA
Evolution Strategy: A Tutorial", arXiv:1604.00772). Here it works in the box normalised to
[0, 1] per coordinate, so ``sigma`` is a fraction of each coordinate's range. Every row the
cost sees is inside the box: a sample outside is clipped before it is evaluated, and CMA-ES is
told the clipped point's cost plus a quadratic penalty on the distance clipped away (so the
distribution is pushed back inside instead of piling up on the faces).

Randomness: CMA-ES draws its normal samples from the ``numpy.random.Generator`` it is given
(``cma``'s ``randn`` option), so a seed gives the same result bit for bit and numpy's global
random state is never touched.
"""

from __future__ import annotations

import sys
import warnings
from dataclasses import dataclass

import numpy as np

__all__ = ["import_cma", "RefineResult", "cma_refine"]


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


def cma_refine(cost, x0, lb, ub, budget: int, rng: np.random.Generator, sigma: float = 0.01,
               popsize: "int | None" = None, f0: "float | None" = None, diagonal: bool = False) -> RefineResult:
    """Minimise ``cost`` ``(P, d) -> (P,)`` from ``x0`` with CMA-ES, at most ``budget`` rows.

    ``sigma``: initial step as a fraction of each coordinate's range; ``f0``: ``cost(x0)``
    when the caller has it (the result is never worse than x0: x0 is the incumbent).
    """
    cma = import_cma()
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
    lam = popsize or (4 + int(3 * np.log(d)))
    if budget - used < lam:
        return RefineResult(best_x, best_f, used, np.array([best_f]))
    options = {
        "randn": lambda *shape: rng.standard_normal(shape),
        "popsize": lam,
        "maxfevals": budget - used,
        "verbose": -9,
        "verb_log": 0,
        "verb_disp": 0,
        "CMA_diagonal": diagonal,
        "tolfun": 1e-9,
        "tolfunhist": 1e-10,
        "tolx": 1e-9,
    }
    es = cma.CMAEvolutionStrategy((x0 - lb) / scale, sigma, options)
    # clipped-away distance costs this much per unit^2 of the normalised box
    penalty = 1e3 * (1.0 + abs(best_f))
    while not es.stop() and used + lam <= budget:
        Y = np.asarray(es.ask())
        Yc = np.clip(Y, 0.0, 1.0)
        X = lb + Yc * scale
        F = np.asarray(cost(X), dtype=float)
        used += X.shape[0]
        i = int(np.argmin(F))
        if F[i] < best_f:
            best_f, best_x = float(F[i]), X[i].copy()
        curve.append(best_f)
        fitness = F + penalty * np.sum((Y - Yc) ** 2, axis=1)
        es.tell(list(Y), fitness.tolist())
    return RefineResult(best_x, best_f, used, np.asarray(curve if curve else [best_f]))
