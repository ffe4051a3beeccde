"""SPSO: the particle swarm of the public SPSO code (Phung & Ha 2021), for like-for-like runs.

M. D. Phung, Q. P. Ha, "Safety-enhanced UAV path planning with spherical vector-based
particle swarm optimization", Applied Soft Computing 107 (2021) 107376; its MATLAB code
(duongpm/SPSO, SPSO_MAIN.m) is re-implemented here from its description in
docs/model.md §6, not copied. It runs on SPSO's spherical encoding by default
(``spherical-spso``, swarmpath.encoding).
"""

from __future__ import annotations

import numpy as np

from swarmpath.optimizers.base import (
    BIG_COST,
    Optimizer,
    Param,
    clip_to_bounds,
    sanitize_costs,
    uniform_population,
)

MAX_INITIAL_DRAWS = 100
"""The initial population is drawn again while none of its paths is feasible, at most this often."""


def spso_move(X, V, pbest, g, w, c1, c2, r1, r2, v_max, lb, ub):
    """SPSO's move of the particles ``X`` (rows): ``(X', V')``.

    ``V' = clip(w V + c1 r1 (pbest - X) + c2 r2 (g - X), -v_max, v_max)``, ``X' = X + V'``;
    where a coordinate of ``X'`` leaves ``[lb, ub]`` its velocity is negated (SPSO's
    "velocity mirroring"), then ``X'`` is clipped to the box.
    """
    V = w * V + c1 * r1 * (pbest - X) + c2 * r2 * (g - X)
    np.clip(V, -v_max, v_max, out=V)
    Xn = X + V
    out = (Xn < lb) | (Xn > ub)
    V = np.where(out, -V, V)
    return clip_to_bounds(Xn, lb, ub), V


class SPSO(Optimizer):
    """SPSO's particle swarm: constant-damped inertia, mirrored velocities, asynchronous updates.

    Source: M. D. Phung, Q. P. Ha, "Safety-enhanced UAV path planning with spherical
    vector-based particle swarm optimization", Applied Soft Computing 107 (2021) 107376, and
    its MATLAB code (duongpm/SPSO, SPSO_MAIN.m); docs/model.md §6.3.

    Per iteration t = 1..T, particle after particle (asynchronous, as SPSO's loop)::

        v = clip(w v + c1 r1 (pbest - x) + c2 r2 (g - x), -v_max (ub - lb), v_max (ub - lb))
        x = x + v;  v = -v where x left the box;  x = clip(x, lb, ub)
        evaluate x; pbest on strict improvement, and then g if it improves on g

    and ``w = w * w_damp`` after each iteration. Particle i moves with the global best that
    particles 1..i-1 of the same iteration left. The initial population is uniform in the
    box, velocities 0, and is drawn again (at most 100 times) until one of its paths is
    feasible (SPSO redraws until one cost is finite). Every draw's evaluations count and
    come out of the run's budget, ``evaluations`` or without it N + N T: a redraw costs
    an iteration's worth, so a run that redraws k times runs T - k iterations (its curve
    is that much shorter), and a redraw is made only while a whole one fits. When the
    budget ends inside an iteration, only the particles it covers move (the first ones,
    in SPSO's particle order), as SPSO's loop would stop there.

    The loop over particles is run speculatively in blocks: the rest of the swarm moves at
    once with the current g (the random numbers of each particle drawn up front), and from
    the first particle that improves g on, the rest is moved again with the new g. This
    gives the particle-by-particle result exactly, with vectorised moves and costs;
    ``evaluations`` counts N per iteration, as SPSO evaluates.

    Parameters (SPSO_MAIN.m's values):
        w = 1: initial inertia weight, in [0, inf).
        w_damp = 0.98: inertia multiplied by this after each iteration, in (0, 1].
        c1 = 1.5, c2 = 1.5: acceleration coefficients, in [0, inf).
        v_max = 0.5: velocity limit as a fraction of each coordinate's range, in (0, inf).

    Defaults: population 500, iterations 200 (SPSO's nPop and MaxIt).
    """

    name = "spso"
    default_encoding = "spherical-spso"
    parameters = {
        "w": Param(1.0, 0.0, doc="initial inertia weight"),
        "w_damp": Param(0.98, 0.0, 1.0, low_open=True, doc="inertia damping per iteration"),
        "c1": Param(1.5, 0.0, doc="personal learning coefficient"),
        "c2": Param(1.5, 0.0, doc="global learning coefficient"),
        "v_max": Param(0.5, 0.0, low_open=True, doc="velocity limit, fraction of (ub - lb)"),
    }

    default_population = 500

    def _run_budget(self) -> int:
        # the redraws of the initial population come out of the run's evaluations:
        # ``evaluations``, or without it N + N T
        return self.budget

    def _initial_population(self, evaluate, lb, ub, rng):
        feasible = getattr(evaluate.cost, "feasible", None)  # an Encoding says; a bare function: finite
        N = self.population
        for draw in range(MAX_INITIAL_DRAWS):
            X = uniform_population(rng, N, lb, ub)
            if draw == 0:
                X = self.seeded(X)
            F = evaluate(X)
            ok = feasible(X) if feasible is not None else F < BIG_COST
            if np.any(ok) or evaluate.allowance(N) < N:  # feasible, or no budget left for a whole redraw
                break
        return X, F

    def _run(self, evaluate, lb, ub, rng):
        N, T, d = self.population, self.iterations, lb.size
        p = self.params
        v_max = p["v_max"] * (ub - lb)
        c1, c2 = p["c1"], p["c2"]
        cost = evaluate.cost

        X, F = self._initial_population(evaluate, lb, ub, rng)
        V = np.zeros_like(X)
        pbest, pcost = X.copy(), F.copy()
        i = int(pcost.argmin())
        g, gcost = pbest[i].copy(), float(pcost[i])
        curve = np.empty(T + 1)
        curve[0] = gcost  # SPSO's BestCost(1): the best at the start of iteration 1
        w = p["w"]
        for t in range(1, T + 1):
            n = evaluate.allowance(N)  # N, or when the budget ends in this iteration the particles it covers
            if n == 0:
                return g, gcost, curve[:t]
            r = rng.random((2, N, d))
            i0 = 0
            while i0 < n:  # particles i0.. move with the current g
                Xn, Vn = spso_move(X[i0:n], V[i0:n], pbest[i0:n], g, w, c1, c2, r[0, i0:n], r[1, i0:n], v_max,
                                   lb, ub)
                Fn = np.array(cost(Xn), dtype=float)
                if not np.abs(Fn).max() <= BIG_COST:
                    Fn = sanitize_costs(Fn)
                better = np.flatnonzero(Fn < gcost)
                m = int(better[0]) + 1 if better.size else Xn.shape[0]  # valid up to the first new g
                X[i0:i0 + m], V[i0:i0 + m] = Xn[:m], Vn[:m]
                improved = Fn[:m] < pcost[i0:i0 + m]
                rows = i0 + np.flatnonzero(improved)
                pbest[rows], pcost[rows] = Xn[:m][improved], Fn[:m][improved]
                if better.size:
                    g, gcost = Xn[m - 1].copy(), float(Fn[m - 1])
                i0 += m
            evaluate.count += n
            w = w * p["w_damp"]
            curve[t] = gcost
        return g, gcost, curve
