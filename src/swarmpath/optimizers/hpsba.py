"""Hybrid PSO-BOA with a logistic sensory modality (HPSBA, a reconstruction)."""

from __future__ import annotations

import numpy as np

from swarmpath.optimizers.base import (
    Optimizer,
    Param,
    clip_to_bounds,
    evaluate_covered,
    random_partners,
    uniform_population,
    update_global_best,
    update_personal_best,
)
from swarmpath.optimizers.boa import butterfly_move, fragrance
from swarmpath.optimizers.chaos import logistic_map
from swarmpath.optimizers.pso import PSO, inertia_weight, pso_equation


class HPSBA(Optimizer):
    """Hybrid PSO and butterfly algorithm (reconstruction).

    Source: the IPSOBOA paper compares against "HPSBA" with p = 0.6, a = 0.1,
    c(0) = 0.35, mu = 0.4, c1 = c2 = 2 (Table 1) but does not identify its
    paper. This is the project's reconstruction from those settings (docs/model.md §3.6):
    BOA moves whose sensory modality follows a logistic map, each followed by
    a PSO velocity step; no greedy rejection.

    Initial positions uniform, velocities 0. Per iteration t = 1..T::

        f = c |I|^a
        r < p:  s = x + (r1 r2 g - x) f          global
        else:   s = x + (e^2 x_j - x_k) f        local, j != k random
        s = clip(s)
        w = w_max - (w_max - w_min) t / T
        v = w v + c1 q1 (pbest - s) + c2 q2 (g - s), clamped to +-v_max (ub - lb)
        x = clip(s + v); evaluate; pbest, g on strict improvement
        c = mu c (1 - c)

    r, r1, r2, e are scalars per butterfly, q1, q2 per dimension.

    Parameters (Table 1 defaults):
        switch_probability (p) = 0.6, in [0, 1].
        power_exponent (a) = 0.1, in [0, 1].
        sensory_modality (c(0)) = 0.35, in (0, 1) (the logistic map's domain).
        logistic_mu (mu) = 4, in (0, 4]. Table 1's 0.4 sends c to 0 within a
            few dozen iterations (no more BOA moves); 4 is chaotic (docs/model.md §3.6).
        c1 = c2 = 2, in [0, inf).
        w_max = 0.9, w_min = 0.4, in [0, 1] (as PSO; not in Table 1).
        v_max = 1, fraction of (ub - lb), in (0, inf) (as PSO).
    """

    name = "hpsba"
    parameters = {
        "switch_probability": Param(0.6, 0.0, 1.0, doc="p: global search where r < p"),
        "power_exponent": Param(0.1, 0.0, 1.0, doc="a in f = c |I|^a"),
        "sensory_modality": Param(0.35, 0.0, 1.0, low_open=True, high_open=True, doc="c(0)"),
        "logistic_mu": Param(4.0, 0.0, 4.0, low_open=True, doc="mu of c <- mu c (1 - c)"),
        **PSO.parameters,  # the PSO velocity step's c1, c2, w_max, w_min, v_max, as in PSO
    }

    def _check_params(self, values):
        self._require_order(values, "w_min", "w_max")

    def _run(self, evaluate, lb, ub, rng):
        N, T, d = self.population, self.iterations, lb.size
        p = self.params
        prob, a = p["switch_probability"], p["power_exponent"]
        c, mu = p["sensory_modality"], p["logistic_mu"]
        v_max = p["v_max"] * (ub - lb)

        X = self.seeded(uniform_population(rng, N, lb, ub))
        I = evaluate(X)
        V = np.zeros_like(X)
        pbest, pcost = X.copy(), I.copy()
        i = int(pcost.argmin())
        g, gcost = pbest[i].copy(), pcost[i]
        curve = np.empty(T + 1)
        curve[0] = gcost

        for t in range(1, T + 1):
            n = evaluate.allowance(N)  # N, or in a budget's last iteration the individuals it covers
            if n == 0:
                return g, gcost, curve[:t]
            u = rng.random(6 * N + 2 * N * d)
            s = u[: 6 * N].reshape(6, N)
            r, r1, r2, e = s[:4]
            j, k = random_partners(s[4:], N)
            q = u[6 * N :].reshape(2, N, d)
            S = butterfly_move(X, g, fragrance(I, c, a), prob, r, r1, r2, e, j, k)
            clip_to_bounds(S, lb, ub)
            w = inertia_weight(t, T, p["w_max"], p["w_min"])
            Xn, Vn = pso_equation(S, pbest, g, V, v_max, w, p["c1"], p["c2"], q[0], q[1])
            clip_to_bounds(Xn, lb, ub)
            I = evaluate_covered(evaluate, Xn, X, I, n, Vn, V)  # beyond the budget: neither move
            X, V = Xn, Vn
            update_personal_best(X, I, pbest, pcost)
            g, gcost = update_global_best(pbest, pcost, g, gcost)
            curve[t] = gcost
            c = logistic_map(c, mu)
        return g, gcost, curve
