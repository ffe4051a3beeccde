"""IPSOBOA's per-iteration array arithmetic fused into two compiled (numba) loops.

Bit for bit the same results as the numpy path of :class:`~swarmpath.optimizers.ipsoboa.IPSOBOA`
(tests compare the two on many seeds): the same IEEE operations in the same order
(numba compiles without fast-math, so nothing is re-associated or fused into FMAs), the
same random numbers (drawn by numpy, passed in), and the transcendental parts
(``sin`` of the power exponent, the fragrance's power) still computed by numpy. It
replaces ~35 small numpy calls per iteration by two, which is most of the optimizer's own
time for a population of 30. Imported only when numba is installed.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def fused_move(X, V, pbest, g, f, u, w1, w2, p_switch, c1, c2, lb, ub):
    """One IPSOBOA move of the whole population; ``V`` updated in place, new ``X`` returned.

    ``u`` holds the iteration's draws as numpy's path uses them: rows r, r2, r3 and the
    partner draws (5, N) first, then q1, q2 (2, N, d), flattened.
    """
    N, d = X.shape
    nd = N * d
    Xn = np.empty_like(X)
    for i in range(N):
        r, r2 = u[i], u[N + i]
        # random_partners: j uniform, k uniform over the other N - 1 indices
        j = int(u[3 * N + i] * N)
        k = int(u[4 * N + i] * (N - 1))
        if j > N - 1:
            j = N - 1
        if k > N - 2:
            k = N - 2
        if k >= j:
            k += 1
        fi = f[i]
        a_glob = w1 - 2.0 * fi
        b_glob = r2 * fi
        glob = r < p_switch
        for c in range(d):
            x = X[i, c]
            q1 = u[5 * N + i * d + c]
            q2 = u[5 * N + nd + i * d + c]
            v = w1 * V[i, c] + c1 * q1 * (pbest[i, c] - x) + c2 * q2 * (g[c] - x)
            V[i, c] = v
            if glob:
                y = a_glob * x + b_glob * (pbest[i, c] + g[c])
            else:
                y = w2 * x + (r2 * X[j, c] - X[k, c]) * fi + v
            if y < lb[c]:
                y = lb[c]
            if y > ub[c]:
                y = ub[c]
            Xn[i, c] = y
    return Xn


@numba.njit(cache=True, nogil=True)
def fused_best(X, F, pbest, pcost):
    """Copy rows that strictly improved into ``pbest``/``pcost``; return argmin of ``pcost``."""
    N, d = X.shape
    best = 0
    for i in range(N):
        if F[i] < pcost[i]:
            pcost[i] = F[i]
            for c in range(d):
                pbest[i, c] = X[i, c]
        if pcost[i] < pcost[best]:
            best = i
    return best
