"""The route seeding's fast replacements, each against the library call it replaces."""

import numpy as np
import shapely

from swarmpath.routes.tangents import _unique_pairs, _unique_rows
from swarmpath.routes.world import _segment_meets_box


def test_segment_box_test_agrees_with_shapely():
    rng = np.random.default_rng(1)
    n = 5000
    a = rng.uniform(0, 10, (n, 2))
    b = a + rng.normal(0, 3, (n, 2))
    b[:100, 0] = a[:100, 0]  # vertical
    b[100:200, 1] = a[100:200, 1]  # horizontal
    b[200:250] = a[200:250]  # points
    x0, y0 = rng.uniform(0, 8, n), rng.uniform(0, 8, n)
    x1, y1 = x0 + rng.uniform(0, 3, n), y0 + rng.uniform(0, 3, n)
    a[250:300] = np.column_stack((x0[250:300], rng.uniform(-5, 15, 50)))  # on a box's left edge's line
    b[250:300] = a[250:300] + [0.0, 1.0]
    ref = shapely.intersects(shapely.linestrings(np.stack((a, b), axis=1)), shapely.box(x0, y0, x1, y1))
    mine = _segment_meets_box(a, b, x0, y0, x1, y1)
    assert np.array_equal(mine, ref) and 0 < mine.sum() < n


def test_unique_rows_and_pairs_agree_with_numpy():
    rng = np.random.default_rng(0)
    for _ in range(200):
        rows = np.round(rng.integers(0, 5, (int(rng.integers(1, 40)), 2)) * 0.5, 9)
        rows[0] = [-0.0, 0.0]  # -0.0 equals 0.0, as numpy's unique has it
        _, first, inv = np.unique(rows, axis=0, return_index=True, return_inverse=True)
        mine_first, mine_inv = _unique_rows(rows)
        assert np.array_equal(first, mine_first) and np.array_equal(inv.reshape(-1), mine_inv)
        pairs = rng.integers(0, 7, (int(rng.integers(0, 30)), 2))
        assert np.array_equal(np.unique(pairs, axis=0).reshape(-1, 2), _unique_pairs(pairs, 7))
