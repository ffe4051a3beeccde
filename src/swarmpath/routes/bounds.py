"""The exact length of the shortest 2D route around discs, and the lower bound on the cost of
every feasible path built on it (used by ``benchmarks/quality.py``; docs/model.md §8.3)."""

from __future__ import annotations

import itertools
import math

import numpy as np

from swarmpath.routes.taut import _tangent

__all__ = ["shortest_route_length", "cost_lower_bound", "segment_centre_distance"]


def segment_centre_distance(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Distance from each centre ``c`` (K, 2) to each segment ``a``-``b`` (E, 2): (E, K)."""
    abx, aby = (b[:, 0] - a[:, 0])[:, None], (b[:, 1] - a[:, 1])[:, None]
    denom = abx * abx + aby * aby
    denom = np.where(denom > 0.0, denom, 1.0)
    apx = c[None, :, 0] - a[:, 0, None]
    apy = c[None, :, 1] - a[:, 1, None]
    t = np.clip((apx * abx + apy * aby) / denom, 0.0, 1.0)
    dx = apx - t * abx
    dy = apy - t * aby
    return np.sqrt(dx * dx + dy * dy)


def shortest_route_length(start, goal, centres, radii) -> float:
    """Exact length of the shortest 2D route from start to goal outside open discs.

    The tangent graph (tangent points of every bitangent and of the tangents from start and
    goal, joined by tangent segments that clear every disc and by arcs between neighbouring
    tangent points of a disc) solved with ``scipy.sparse.csgraph.dijkstra``. Arcs are not
    checked against other discs and the map's box is ignored, so the value never exceeds
    the true shortest route: a valid lower bound. ``inf`` when no route exists.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    start, goal = np.asarray(start, float), np.asarray(goal, float)
    centres = np.asarray(centres, float).reshape(-1, 2)
    radii = np.asarray(radii, float).reshape(-1)
    K = radii.size
    circles = [(start, 0.0)] + [(goal, 0.0)] + [(centres[k], radii[k]) for k in range(K)]
    points = [start, goal]
    on_disc = [-1, -1]
    edges = []  # (i, j, length)
    seg_a, seg_b, seg_ij = [], [], []
    for i, j in itertools.combinations(range(len(circles)), 2):
        (c1, r1), (c2, r2) = circles[i], circles[j]
        for s1, s2 in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
            if r1 == 0.0 and s1 < 0 or r2 == 0.0 and s2 < 0:
                continue
            t = _tangent(c1, r1, s1, c2, r2, s2)
            if t is None:
                continue
            seg_a.append(t[0])
            seg_b.append(t[1])
            ends = []
            for circle, p in ((i, t[0]), (j, t[1])):
                if circle < 2:  # start or goal itself
                    ends.append(circle)
                else:
                    points.append(p)
                    on_disc.append(circle - 2)
                    ends.append(len(points) - 1)
            seg_ij.append(tuple(ends))
    seg_a, seg_b = np.array(seg_a).reshape(-1, 2), np.array(seg_b).reshape(-1, 2)
    if K and seg_a.size:
        d = segment_centre_distance(seg_a, seg_b, centres)
        ok = ~(d < radii[None, :] * (1.0 - 1e-9)).any(axis=1)
    else:
        ok = np.ones(len(seg_ij), dtype=bool)
    for (i, j), a, b, good in zip(seg_ij, seg_a, seg_b, ok):
        if good:
            edges.append((i, j, float(np.hypot(*(b - a)))))
    points = np.array(points)
    on_disc = np.array(on_disc)
    for k in range(K):
        idx = np.flatnonzero(on_disc == k)
        if idx.size < 2:
            continue
        ang = np.arctan2(points[idx, 1] - centres[k, 1], points[idx, 0] - centres[k, 0])
        order = np.argsort(ang)
        idx, ang = idx[order], ang[order]
        gaps = np.diff(np.concatenate((ang, [ang[0] + 2.0 * math.pi])))
        for m in range(idx.size):
            edges.append((int(idx[m]), int(idx[(m + 1) % idx.size]), float(radii[k] * gaps[m])))
    if not edges:
        return math.inf
    e = np.array(edges)
    V = points.shape[0]
    graph = coo_matrix((e[:, 2], (e[:, 0].astype(int), e[:, 1].astype(int))), shape=(V, V)).tocsr()
    dist = dijkstra(graph, directed=False, indices=0)
    return float(dist[1])


def cost_lower_bound(cost) -> float:
    """A lower bound on the cost of every feasible path of ``cost``'s mission.

    Every term but length and altitude is >= 0; a feasible path avoids the collision disc
    (``r_in = D + R``) of every cylinder it cannot overfly (``H + D + C > h_max``: it counts
    at every altitude of the band), so its 3D length is at least
    ``sqrt(L2^2 + dz^2)`` with L2 the shortest 2D route around those discs; F3 includes the
    fixed start and goal. Bound = ``w1 sqrt(L2^2 + dz^2) + w3 (|z_s - mid| + |z_g - mid|)``.
    """
    sel = cost.h_count_ref > cost.h_max
    L2 = shortest_route_length(cost.start[:2], cost.goal[:2], cost.cyl_xy[sel], cost.r_in[sel])
    dz = float(cost.goal[2] - cost.start[2])
    w = cost.weights
    f3 = abs(cost.start[2] - cost.h_mid) + abs(cost.goal[2] - cost.h_mid)
    return float(w[0] * math.sqrt(L2 * L2 + dz * dz) + w[2] * f3)

