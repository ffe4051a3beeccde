"""Particle swarm optimisation with linearly decreasing inertia."""

from __future__ import annotations

import numpy as np

from swarmpath.optimizers.base import (
    Optimizer,
    Param,
    clip_to_bounds,
    uniform_population,
    update_global_best,
    update_personal_best,
)


def inertia_weight(t: float, T: float, w_max: float, w_min: float) -> float:
    """Linearly decreasing inertia ``w = w_max - (w_max - w_min) t / T``."""
    return w_max - (w_max - w_min) * t / T


def pso_equation(
    X: np.ndarray,
    pbest: np.ndarray,
    g: np.ndarray,
    V: np.ndarray,
    v_max,
    w: float,
    c1: float,
    c2: float,
    r1: np.ndarray,
    r2: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """One PSO move; returns the new ``(X, V)`` (positions not clipped).

    ``V' = w V + c1 r1 (pbest - X) + c2 r2 (g - X)``, clamped to ``[-v_max, v_max]``
    (skipped when ``v_max`` is None); ``X' = X + V'``. ``r1``, ``r2`` have X's
    shape (one number per particle and dimension); ``v_max`` is absolute
    (broadcasts against X).
    """
    V = w * V + c1 * r1 * (pbest - X) + c2 * r2 * (g - X)
    if v_max is not None:
        np.clip(V, -v_max, v_max, out=V)
    return X + V, V


class PSO(Optimizer):
    """Particle swarm optimisation, linearly decreasing inertia weight.

    Source: Y. Shi and R. Eberhart, "A modified particle swarm optimizer",
    IEEE ICEC 1998 (inertia weight); the decreasing schedule of Shi & Eberhart,
    CEC 1999. Settings from the IPSOBOA paper's Table 1.

    Per iteration t = 1..T (synchronous, whole swarm)::

        w = w_max - (w_max - w_min) t / T
        v = w v + c1 r1 (pbest - x) + c2 r2 (g - x)     r1, r2 ~ U[0,1) per dimension
        v = clip(v, -v_max (ub - lb), v_max (ub - lb))
        x = clip(x + v, lb, ub)

    then pbest and g are updated on strict improvement. Initial positions are
    uniform in the box, initial velocities 0.

    Parameters (Table 1 defaults):
        c1 = 2, c2 = 2: acceleration coefficients, in [0, inf).
        w_max = 0.9, w_min = 0.4: inertia at t = 0 and t = T, in [0, 1],
            w_min <= w_max.
        v_max = 1: velocity limit as a fraction of each coordinate's range, in
            (0, inf). Table 1's "vmax = 1, vmin = -1" read as +-1 range (docs/model.md §3.2),
            since a limit of 1 m would freeze a 1000 m search.
    """

    name = "pso"
    parameters = {
        "c1": Param(2.0, 0.0, doc="cognitive acceleration coefficient"),
        "c2": Param(2.0, 0.0, doc="social acceleration coefficient"),
        "w_max": Param(0.9, 0.0, 1.0, doc="inertia weight at t = 0"),
        "w_min": Param(0.4, 0.0, 1.0, doc="inertia weight at t = T"),
        "v_max": Param(1.0, 0.0, low_open=True, doc="velocity limit, fraction of (ub - lb)"),
    }

    def _check_params(self, values):
        self._require_order(values, "w_min", "w_max")

    def _run(self, evaluate, lb, ub, rng):
        N, T, d = self.population, self.iterations, lb.size
        p = self.params
        v_max = p["v_max"] * (ub - lb)

        X = self.seeded(uniform_population(rng, N, lb, ub))
        F = evaluate(X)
        V = np.zeros_like(X)
        pbest, pcost = X.copy(), F.copy()
        i = int(pcost.argmin())
        g, gcost = pbest[i].copy(), pcost[i]
        curve = np.empty(T + 1)
        curve[0] = gcost

        for t in range(1, T + 1):
            k = evaluate.allowance(N)  # N, or in a budget's last iteration the particles it covers
            if k == 0:
                return g, gcost, curve[:t]
            w = inertia_weight(t, T, p["w_max"], p["w_min"])
            r = rng.random((2, N, d))
            Xn, Vn = pso_equation(X, pbest, g, V, v_max, w, p["c1"], p["c2"], r[0], r[1])
            clip_to_bounds(Xn, lb, ub)
            if k < N:  # the particles beyond the budget do not move
                Xn[k:], Vn[k:] = X[k:], V[k:]
            X, V = Xn, Vn
            F = evaluate(X if k == N else X[:k])
            update_personal_best(X[:k], F, pbest[:k], pcost[:k])
            g, gcost = update_global_best(pbest, pcost, g, gcost)
            curve[t] = gcost
        return g, gcost, curve
