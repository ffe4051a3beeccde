"""Butterfly optimisation algorithm (Arora & Singh 2019) and its shared moves."""

from __future__ import annotations

import numpy as np

from swarmpath.optimizers.base import (
    Optimizer,
    Param,
    clip_to_bounds,
    evaluate_covered,
    random_partners,
    uniform_population,
)


def fragrance(cost: np.ndarray, c: float, a) -> np.ndarray:
    """Fragrance ``f = c |I|^a`` of each butterfly, with I its current cost.

    For the positive costs of the path problem this is Arora's ``c I^a``; the
    absolute value keeps it real (and a step size, >= 0) for user problems
    with negative costs. ``a`` may be a scalar or one exponent per butterfly.
    """
    return c * np.abs(cost) ** a


def update_sensory_modality(c: float, T: int) -> float:
    """Arora's sensory-modality update after each iteration: ``c + 0.025 / (c T)``."""
    return c + 0.025 / (c * T)


def boa_global_move(X, g, f, r1, r2, w: float = 1.0) -> np.ndarray:
    """Global search toward the best: ``w x + (r1 r2 g - w x) f``.

    ``r1``, ``r2``, ``f``: one scalar per butterfly, shape ``(N,)``. With w = 1
    this is BOA's ``x + (r1 r2 g - x) f``; HPSOBOA uses its inertia w.
    """
    wX = X if w == 1.0 else w * X
    return wX + ((r1 * r2)[:, None] * g - wX) * f[:, None]


def boa_local_move(X, j, k, f, e, w: float = 1.0) -> np.ndarray:
    """Local search between two random butterflies: ``w x + (e^2 x_j - w x_k) f``.

    ``j``, ``k``: index arrays ``(N,)`` with j != k; ``e``, ``f``: ``(N,)``.
    With w = 1 this is BOA's ``x + (e^2 x_j - x_k) f``.
    """
    wX = X if w == 1.0 else w * X
    return wX + ((e * e)[:, None] * X.take(j, axis=0) - wX.take(k, axis=0)) * f[:, None]


def butterfly_move(X, g, f, p, r, r1, r2, e, j, k, w: float = 1.0) -> np.ndarray:
    """Global move where ``r < p``, local move elsewhere (positions not clipped)."""
    return np.where(
        (r < p)[:, None],
        boa_global_move(X, g, f, r1, r2, w),
        boa_local_move(X, j, k, f, e, w),
    )


class BOA(Optimizer):
    """Butterfly optimisation algorithm.

    Source: S. Arora and S. Singh, "Butterfly optimization algorithm: a novel
    approach for global optimization", Soft Computing 23:715-734 (2019), and
    the authors' reference MATLAB code. Settings from the IPSOBOA paper's
    Table 1.

    Per iteration t = 1..T, for every butterfly at once::

        f = c |I|^a                           I = the butterfly's current cost
        r < p:  s = x + (r1 r2 g - x) f       global search
        else:   s = x + (e^2 x_j - x_k) f     local search, j != k random
        s = clip(s, lb, ub); keep s only if cost(s) <= I   (greedy)
        c = c + 0.025 / (c T)

    r, r1, r2, e ~ U[0,1) are scalars per butterfly. Differences from the
    reference code: the whole population moves from iteration t's positions
    (the MATLAB loop is asynchronous: later butterflies see the updated best);
    the fragrance uses the kept cost I, where the reference re-evaluates the
    last trial position (one extra evaluation per butterfly, ``Fnew=fobj(S(i,:))``).

    Parameters (Table 1 defaults):
        switch_probability (p) = 0.6, in [0, 1].
        power_exponent (a) = 0.1, in [0, 1].
        sensory_modality (c at t = 0) = 0.01, in (0, inf).
    """

    name = "boa"
    parameters = {
        "switch_probability": Param(0.6, 0.0, 1.0, doc="p: global search where r < p"),
        "power_exponent": Param(0.1, 0.0, 1.0, doc="a in f = c |I|^a"),
        "sensory_modality": Param(0.01, 0.0, low_open=True, doc="c at t = 0"),
    }

    def _chaotic_scalars(self, N: int, T: int):
        """(T, 3, N) values for (r1, r2, e), or None to draw them from the rng."""
        return None

    def _run(self, evaluate, lb, ub, rng):
        N, T = self.population, self.iterations
        p = self.params
        prob, a, c = p["switch_probability"], p["power_exponent"], p["sensory_modality"]
        chaos = self._chaotic_scalars(N, T)

        X = self.seeded(uniform_population(rng, N, lb, ub))
        I = evaluate(X)
        i = int(I.argmin())
        g, gcost = X[i].copy(), I[i]
        curve = np.empty(T + 1)
        curve[0] = gcost

        for t in range(1, T + 1):
            n = evaluate.allowance(N)  # N, or in a budget's last iteration the butterflies it covers
            if n == 0:
                return g, gcost, curve[:t]
            if chaos is None:
                u = rng.random((6, N))
                r, r1, r2, e = u[:4]
            else:
                u = rng.random((3, N))
                r = u[0]
                r1, r2, e = chaos[t - 1]
            j, k = random_partners(u[-2:], N)
            S = butterfly_move(X, g, fragrance(I, c, a), prob, r, r1, r2, e, j, k)
            clip_to_bounds(S, lb, ub)
            FS = evaluate_covered(evaluate, S, X, I, n)  # beyond the budget: the trial is not evaluated
            accept = FS <= I
            X = np.where(accept[:, None], S, X)
            I = np.where(accept, FS, I)
            i = int(FS.argmin())
            if FS[i] <= gcost:
                g, gcost = S[i].copy(), FS[i]
            curve[t] = gcost
            c = update_sensory_modality(c, T)
        return g, gcost, curve
