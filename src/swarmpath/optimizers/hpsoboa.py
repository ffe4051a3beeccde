"""Hybrid PSO-BOA with cubic-map initialisation (HPSOBOA, Zhang et al. 2020)."""

from __future__ import annotations

import math

import numpy as np

from swarmpath.optimizers.base import Optimizer, Param, clip_to_bounds, evaluate_covered, random_partners
from swarmpath.optimizers.boa import butterfly_move, fragrance, update_sensory_modality
from swarmpath.optimizers.chaos import CUBIC_RHO_MAX, cubic_sequence
from swarmpath.optimizers.pso import pso_equation


def power_exponent_schedule(t: float, T: float, a_first: float, a_final: float) -> float:
    """``a(t) = a_first - (a_first - a_final) sin((pi/2) (t/T)^2)``: a_first -> a_final."""
    return a_first - (a_first - a_final) * math.sin(0.5 * math.pi * (t / T) ** 2)


def cubic_population(z0: float, rho: float, n: int, lb: np.ndarray, ub: np.ndarray) -> np.ndarray:
    """``n`` positions from one cubic orbit started at z0, filled row by row.

    Row i, coordinate j is ``lb_j + z_{i d + j + 1} (ub_j - lb_j)``. The
    population does not depend on the seed (the map is deterministic).
    """
    z = cubic_sequence(z0, rho, n * lb.size).reshape(n, lb.size)
    return clip_to_bounds(lb + z * (ub - lb), lb, ub)


class HPSOBOA(Optimizer):
    """Hybrid particle swarm - butterfly optimisation algorithm.

    Source: M. Zhang, D. Long, T. Qin, J. Yang, "A chaotic hybrid butterfly
    optimization algorithm with particle swarm optimization for
    high-dimensional optimization problems", Symmetry 12(11):1800 (2020).
    Settings from the IPSOBOA paper's Table 1, readings from docs/model.md §3.5.

    Initial population: the cubic map ``z <- rho z (1 - z^2)`` from z0, one
    orbit of N d values filled row by row, scaled to the box (the same for
    every seed). Initial velocity 0. Per iteration t = 1..T::

        a = a_first - (a_first - a_final) sin((pi/2) (t/T)^2)
        f = c |I|^a
        r < p:  s = w x + (r1 r2 g - w x) f          global
        else:   s = w x + (r1^2 x_j - w x_k) f       local, j != k random
        s = clip(s); keep s where cost(s) <= I        (greedy)
        V = w V + c1 q1 (g - x) + c2 q2 (g - x)       q1, q2 per dimension
        x = clip(x + V); evaluate x                   (unconditional)
        c = c + 0.025 / (c T)

    r, r1, r2 are scalars per butterfly. Both velocity terms pull toward g, as
    docs/model.md §3.5 writes it (following the HPSOBOA paper's equation); there is no
    velocity clamp. Each iteration evaluates 2N rows (the BOA trial for the
    greedy test, then the PSO step), so a run costs N + 2 N T evaluations,
    twice the other algorithms' budget at equal T.

    Parameters (Table 1 defaults):
        switch_probability (p) = 0.6, in [0, 1].
        a_first = 0.1, a_final = 0.3: power exponent at t = 0 and t = T, in [0, 1].
        sensory_modality (c at t = 0) = 0.01, in (0, inf).
        cubic_z0 (x(0)) = 0.315, in (0, 1).
        cubic_rho (rho) = 2.595, in (0, 2.598]. Table 1 prints 0.295, for which
            the orbit decays to 0 and the whole population would sit on lb;
            2.595 is the HPSOBOA paper's chaotic value (docs/model.md §3.5).
        inertia (w) = 0.7, in [0, 1] (not in Table 1; the HPSOBOA paper's value).
        c1 = c2 = 0.5: velocity coefficients, in [0, inf).
    """

    name = "hpsoboa"
    parameters = {
        "switch_probability": Param(0.6, 0.0, 1.0, doc="p: global search where r < p"),
        "a_first": Param(0.1, 0.0, 1.0, doc="power exponent at t = 0"),
        "a_final": Param(0.3, 0.0, 1.0, doc="power exponent at t = T"),
        "sensory_modality": Param(0.01, 0.0, low_open=True, doc="c at t = 0"),
        "cubic_z0": Param(0.315, 0.0, 1.0, low_open=True, high_open=True, doc="x(0), cubic map"),
        "cubic_rho": Param(2.595, 0.0, CUBIC_RHO_MAX, low_open=True, doc="rho of the cubic map"),
        "inertia": Param(0.7, 0.0, 1.0, doc="w in the moves and the velocity"),
        "c1": Param(0.5, 0.0, doc="velocity coefficient"),
        "c2": Param(0.5, 0.0, doc="velocity coefficient"),
    }

    def iteration_evaluations(self, population: int) -> int:
        return 2 * population  # the BOA trials, then the PSO steps

    def _run(self, evaluate, lb, ub, rng):
        N, T, d = self.population, self.iterations, lb.size
        p = self.params
        prob, c, w = p["switch_probability"], p["sensory_modality"], p["inertia"]
        c1, c2 = p["c1"], p["c2"]

        X = self.seeded(cubic_population(p["cubic_z0"], p["cubic_rho"], N, lb, ub))
        I = evaluate(X)
        V = np.zeros_like(X)
        i = int(I.argmin())
        g, gcost = X[i].copy(), I[i]
        curve = np.empty(T + 1)
        curve[0] = gcost

        for t in range(1, T + 1):
            n = evaluate.allowance(N)  # N, or in a budget's last iteration the BOA trials it covers
            if n == 0:
                return g, gcost, curve[:t]
            a = power_exponent_schedule(t, T, p["a_first"], p["a_final"])
            u = rng.random(5 * N + 2 * N * d)
            s = u[: 5 * N].reshape(5, N)
            r, r1, r2 = s[:3]
            j, k = random_partners(s[3:], N)
            q = u[5 * N :].reshape(2, N, d)
            # BOA move with inertia, greedy acceptance.
            S = butterfly_move(X, g, fragrance(I, c, a), prob, r, r1, r2, r1, j, k, w)
            clip_to_bounds(S, lb, ub)
            FS = evaluate_covered(evaluate, S, X, I, n)  # beyond the budget: the position kept
            accept = FS <= I
            X = np.where(accept[:, None], S, X)
            I = np.where(accept, FS, I)
            i = int(FS.argmin())
            if FS[i] <= gcost:
                g, gcost = S[i].copy(), FS[i]
            # PSO step from the kept positions (both terms toward g).
            m = evaluate.allowance(N)  # the PSO steps the budget still covers
            if m == 0:
                curve[t] = gcost
                return g, gcost, curve[:t + 1]
            Xn, Vn = pso_equation(X, g, g, V, None, w, c1, c2, q[0], q[1])
            clip_to_bounds(Xn, lb, ub)
            I = evaluate_covered(evaluate, Xn, X, I, m, Vn, V)  # beyond the budget: no PSO step
            X, V = Xn, Vn
            i = int(I.argmin())
            if I[i] < gcost:
                g, gcost = X[i].copy(), I[i]
            curve[t] = gcost
            c = update_sensory_modality(c, T)
        return g, gcost, curve
