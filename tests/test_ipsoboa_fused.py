"""IPSOBOA's compiled loops (C, ``swarmpath._ckernel``) give the numpy path's results bit
for bit (same seed, same random draws, same IEEE operations in the same order)."""

import numpy as np
import pytest

from swarmpath.cost import PathCost, kernel_available
from swarmpath.optimizers import get_optimizer
from swarmpath.optimizers.ipsoboa import IPSOBOA, fused_kernels

pytestmark = pytest.mark.skipif(not kernel_available(), reason="the C extension swarmpath._ckernel was not built")


def run(monkeypatch, fused, cost, lb, ub, N, T, seed):
    monkeypatch.setattr(IPSOBOA, "fused", fused)
    return get_optimizer("ipsoboa", population=N, iterations=T).minimize(cost, lb, ub, np.random.default_rng(seed))


@pytest.mark.parametrize("N,T", [(30, 60), (7, 40), (2, 10)])
def test_fused_equals_numpy_bit_for_bit(monkeypatch, N, T):
    assert fused_kernels() is not None
    path = PathCost("static-3", waypoints=4)
    costs = [
        (path, path.lb, path.ub),  # mostly infeasible at first: penalties, clipping at the box
        (lambda X: ((X - 3.0) ** 2).sum(axis=1), np.full(5, -5.0), np.full(5, 10.0)),
        (lambda X: np.abs(X).sum(axis=1) - 50.0, np.full(3, -1.0), np.full(3, 1.0)),  # negative costs
    ]
    for cost, lb, ub in costs:
        for seed in range(3):
            a = run(monkeypatch, False, cost, lb, ub, N, T, seed)
            b = run(monkeypatch, None, cost, lb, ub, N, T, seed)
            assert np.array_equal(a.x, b.x) and np.array_equal(a.curve, b.curve)
            assert a.cost == b.cost and a.evaluations == b.evaluations
