"""IPSOBOA: multi-strategy particle swarm - butterfly optimisation (the paper)."""

from __future__ import annotations

import math

import numpy as np

from swarmpath import _kernels
from swarmpath.optimizers.base import (
    Optimizer,
    Param,
    clip_to_bounds,
    evaluate_covered,
    random_partners,
    update_global_best,
    update_personal_best,
)
from swarmpath.optimizers.boa import fragrance, update_sensory_modality
from swarmpath.optimizers.chaos import improved_tent_sequence
from swarmpath.optimizers.opposition import lens_factor, lens_opposition


def power_exponent(t: float, T: float, r3, a_min: float, a_max: float):
    """``a_t = a_min + (a_max - a_min) sin(pi r3 t / (2T))``, r3 ~ U[0,1) per butterfly."""
    return a_min + (a_max - a_min) * np.sin((0.5 * math.pi * t / T) * r3)


def switch_probability(t: float, T: float, p_max: float, p_min: float) -> float:
    """``p = p_max - (p_max - p_min) (t/T)^2`` (paper: 0.9 - 0.5 (t/T)^2)."""
    return p_max - (p_max - p_min) * (t / T) ** 2


def inertia_w1(t: float, T: float, w_max: float, w_min: float) -> float:
    """Global-search inertia ``w1 = w_max - (w_max - w_min) t / T``."""
    return w_max - (w_max - w_min) * t / T


def inertia_w2(t: float, T: float) -> float:
    """Local-search inertia ``w2 = 1 + cos(pi t / (2T) + pi)``: 0 at t = 0, 1 at t = T."""
    return 1.0 + math.cos(0.5 * math.pi * t / T + math.pi)


def ipsoboa_velocity(X, V, pbest, g, w1: float, c1: float, c2: float, r1, r2) -> np.ndarray:
    """``v = w1 v + c1 r1 (pbest - x) + c2 r2 (g - x)`` (r1, r2 per dimension; no clamp)."""
    return w1 * V + c1 * r1 * (pbest - X) + c2 * r2 * (g - X)


def ipsoboa_global_move(X, pbest, g, f, w1: float, r2) -> np.ndarray:
    """``x = w1 x + [(r2 pbest - x) + (r2 g - x)] f`` (r2, f: one scalar per butterfly).

    Evaluated regrouped as ``(w1 - 2f) x + r2 f (pbest + g)``: the same
    expression in four array operations instead of eight.
    """
    return (w1 - 2.0 * f)[:, None] * X + (r2 * f)[:, None] * (pbest + g)


def ipsoboa_local_move(X, j, k, f, w2: float, r2, V) -> np.ndarray:
    """``x = w2 x + (r2 x_j - x_k) f + v`` (j != k random, r2 and f per butterfly)."""
    return w2 * X + (r2[:, None] * X.take(j, axis=0) - X.take(k, axis=0)) * f[:, None] + V


def fused_kernels():
    """The compiled extension with IPSOBOA's loops (``swarmpath._ckernel``), or None
    where it was not built."""
    return _kernels.load()


def tent_opposition_population(
    first: np.ndarray, rand: np.ndarray, n: int, lb: np.ndarray, ub: np.ndarray, k: float
) -> np.ndarray:
    """The 2n candidates of step 1: n improved-Tent positions, then their lens opposites.

    ``first`` (d,) is the Tent sequence's first row, ``rand`` (n - 1, d) its
    noise; both are U[0,1) draws. Everything is clipped to the box.
    """
    X = lb + improved_tent_sequence(first, rand, n) * (ub - lb)
    clip_to_bounds(X, lb, ub)
    Xo = clip_to_bounds(lens_opposition(X, lb, ub, k), lb, ub)
    return np.concatenate((X, Xo))


class IPSOBOA(Optimizer):
    """Multi-strategy fusion particle swarm - butterfly optimisation (IPSOBOA).

    Source: "IPSOBOA for 3D path planning of China drone", section 3 and
    Table 1 (the paper this project implements), with the readings of docs/model.md §3.7.

    1. Initialisation: an improved Tent sequence over the population index,
       per dimension (``x <- 2x + rand/N`` for x < 0.5, ``2(1 - x) + rand/N``
       otherwise, mod 1; first row U[0,1)), scaled to the box; its lens
       opposites ``(ub + lb)/2 + (ub + lb)/(2k) - x/k`` with
       ``k = (1 + (1/T)^0.5)^10`` (the paper's garbled ``[1 + 1/Tmax]^0.5_10``
       read as ``(1 + (t/T)^0.5)^10`` at t = 1); all clipped; the best N of the
       2N (2N evaluations) start; pbest = x, v = 0.
    2. Per iteration t = 1..T, every butterfly at once::

           a_t = a_min + (a_max - a_min) sin(pi r3 t / (2T))   r3 per butterfly
           f   = c |I|^a_t                                    I = current cost
           p   = p_max - (p_max - p_min) (t/T)^2
           w1  = w_max - (w_max - w_min) t / T
           w2  = 1 + cos(pi t / (2T) + pi)
           v   = w1 v + c1 q1 (pbest - x) + c2 q2 (g - x)     q1, q2 per dimension
           r < p:  x = w1 x + [(r2 pbest - x) + (r2 g - x)] f
           else:   x = w2 x + (r2 x_j - x_k) f + v            j != k random
           c   = c + 0.025 / (c T)

       r, r2, r3 are scalars per butterfly (r2 is one draw, shared by the two
       terms of the global move; the velocity's q1, q2 are separate draws).
    3. Clip, evaluate, update pbest and g on strict improvement (no greedy
       rejection: every butterfly moves).

    The ``w x`` terms scale positions toward the coordinate origin, not
    toward the box; docs/algorithms.md measures the resulting bias.

    Parameters (Table 1 defaults):
        a_min = 0.1, a_max = 0.9: power-exponent range, in [0, 1], a_min <= a_max.
        sensory_modality (c(0)) = 0.1, in (0, inf).
        p_max = 0.9, p_min = 0.4: switch probability at t = 0 and t = T
            ("p dynamic"), in [0, 1], p_min <= p_max.
        w_max = 0.9, w_min = 0.4: w1 at t = 0 and t = T, in [0, 1], w_min <= w_max.
        c1 = c2 = 0.5: velocity coefficients, in [0, inf).
    """

    name = "ipsoboa"
    fused: "bool | None" = None
    """Run each iteration's arithmetic through the compiled loops ``ipsoboa_move`` and
    ``ipsoboa_best`` of the C extension (bit-identical results): None = when the
    extension was built, False = always the numpy expressions above."""
    parameters = {
        "a_min": Param(0.1, 0.0, 1.0, doc="power exponent a_t at r3 t = 0"),
        "a_max": Param(0.9, 0.0, 1.0, doc="power exponent a_t at r3 t = T"),
        "sensory_modality": Param(0.1, 0.0, low_open=True, doc="c(0)"),
        "p_max": Param(0.9, 0.0, 1.0, doc="switch probability at t = 0"),
        "p_min": Param(0.4, 0.0, 1.0, doc="switch probability at t = T"),
        "w_max": Param(0.9, 0.0, 1.0, doc="w1 at t = 0"),
        "w_min": Param(0.4, 0.0, 1.0, doc="w1 at t = T"),
        "c1": Param(0.5, 0.0, doc="velocity coefficient toward pbest"),
        "c2": Param(0.5, 0.0, doc="velocity coefficient toward g"),
    }

    def _check_params(self, values):
        self._require_order(values, "a_min", "a_max")
        self._require_order(values, "p_min", "p_max")
        self._require_order(values, "w_min", "w_max")

    def initial_evaluations(self, population: int) -> int:
        return 2 * population  # the Tent population and its lens opposites

    def _run(self, evaluate, lb, ub, rng):
        N, T, d = self.population, self.iterations, lb.size
        p = self.params
        a_min, a_max, c = p["a_min"], p["a_max"], p["sensory_modality"]
        c1, c2 = p["c1"], p["c2"]

        # Step 1: Tent chaos + lens opposition, best N of 2N.
        u = rng.random((N, d))
        cand = self.seeded(tent_opposition_population(u[0], u[1:], N, lb, ub, lens_factor(1, T)))
        F = evaluate(cand)
        keep = np.argsort(F, kind="stable")[:N]
        X, I = cand[keep], F[keep]
        pbest, pcost = X.copy(), I.copy()
        V = np.zeros_like(X)
        g, gcost = X[0].copy(), I[0]  # sorted: row 0 is the best
        curve = np.empty(T + 1)
        curve[0] = gcost

        nd = N * d
        kernel = fused_kernels() if self.fused is not False else None
        for t in range(1, T + 1):
            n = evaluate.allowance(N)  # N, or in a budget's last iteration the butterflies it covers
            if n == 0:
                return g, gcost, curve[:t]
            u = rng.random(5 * N + 2 * nd)
            s = u[: 5 * N].reshape(5, N)
            r, r2, r3 = s[:3]
            if kernel is not None:
                # the same arithmetic as below, in two compiled loops (bit for bit)
                f = fragrance(I, c, power_exponent(t, T, r3, a_min, a_max))
                Xn = np.empty_like(X)
                kept = None if n == N else V[n:].copy()
                kernel.ipsoboa_move(
                    X, V, pbest, g, f, u, Xn, inertia_w1(t, T, p["w_max"], p["w_min"]),
                    inertia_w2(t, T), switch_probability(t, T, p["p_max"], p["p_min"]),
                    c1, c2, lb, ub,
                )
                if n == N:
                    X = Xn
                    I = evaluate(X)
                else:  # the butterflies beyond the budget do not move
                    Xn[n:], V[n:] = X[n:], kept
                    X = Xn
                    I = np.concatenate((evaluate(X[:n]), I[n:]))
                i = kernel.ipsoboa_best(X, I, pbest, pcost)
                if pcost[i] < gcost:
                    g, gcost = pbest[i].copy(), pcost[i]
                curve[t] = gcost
                c = update_sensory_modality(c, T)
                continue
            j, k = random_partners(s[3:], N)
            q = u[5 * N :].reshape(2, N, d)
            w1 = inertia_w1(t, T, p["w_max"], p["w_min"])
            f = fragrance(I, c, power_exponent(t, T, r3, a_min, a_max))
            Vn = ipsoboa_velocity(X, V, pbest, g, w1, c1, c2, q[0], q[1])
            Xn = np.where(
                (r < switch_probability(t, T, p["p_max"], p["p_min"]))[:, None],
                ipsoboa_global_move(X, pbest, g, f, w1, r2),
                ipsoboa_local_move(X, j, k, f, inertia_w2(t, T), r2, Vn),
            )
            clip_to_bounds(Xn, lb, ub)
            I = evaluate_covered(evaluate, Xn, X, I, n, Vn, V)  # beyond the budget: no move
            X, V = Xn, Vn
            update_personal_best(X, I, pbest, pcost)
            g, gcost = update_global_best(pbest, pcost, g, gcost)
            curve[t] = gcost
            c = update_sensory_modality(c, T)
        return g, gcost, curve
