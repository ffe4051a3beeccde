"""Routes of distinct homotopy class on a tangent graph (docs/model.md §8.1, step 3).

For every obstacle whose reference point (a cylinder's axis, a point inside a polygon) projects
between start and goal, a route passes it on the left or on the right: which half of the line
through the point, perpendicular to start -> goal, it crosses. Lawler's partition of these side
assignments, each sub-problem solved by Dijkstra on the graph with the forbidden crossings
removed, gives the k shortest routes of distinct classes in order of length; a sub-problem is
solved only when its lower bound comes up. With many obstacles the sides are those of the
``MAX_BETWEEN`` obstacles nearest the shortest route (the classes a few kilometres away from it
are not worth a seed).
"""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np

from swarmpath.routes.tangents import Graph, shortest_path, side_matrix

__all__ = ["route_classes", "MAX_BETWEEN"]

MAX_BETWEEN = 64
"""The most obstacles whose sides distinguish the homotopy classes."""

_TOL = 1e-9


def _signature(graph: Graph, edges) -> np.ndarray:
    """Per between-obstacle, the sign of the route's crossings: +1 left half-line, -1 right."""
    return np.sign(graph.side[edges].sum(axis=0)).astype(np.int8)


def _crossing_order(graph: Graph, edges):
    """Between-obstacles in the order the route crosses their lines (then the rest)."""
    if graph.between.size == 0:
        return []
    seg_side = graph.side[edges]  # (S, B)
    first = np.where(seg_side.any(axis=0), np.argmax(seg_side != 0, axis=0), len(edges))
    return [int(b) for b in np.argsort(first, kind="stable")]


def _choose_between(graph: Graph, start, goal, path, eligible) -> np.ndarray:
    """The obstacles (``eligible`` ones) whose reference points project strictly between start
    and goal; with more than MAX_BETWEEN, those nearest the route ``path`` (its nodes' polyline)."""
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    axis = goal - start
    L = float(np.hypot(*axis))
    u = axis / L if L > 0 else np.array([1.0, 0.0])
    proj = (graph.refs - start) @ u if graph.refs.size else np.zeros(0)
    between = np.flatnonzero((proj > _TOL) & (proj < L - _TOL) & eligible)
    if between.size <= MAX_BETWEEN:
        return between
    pts = graph.nodes[path]
    a, b = pts[:-1], pts[1:]
    ab = b - a
    den = np.where((ab * ab).sum(1) > 0, (ab * ab).sum(1), 1.0)
    r = graph.refs[between]
    t = np.clip(((r[:, None, :] - a[None]) * ab[None]).sum(-1) / den[None], 0.0, 1.0)
    d = np.hypot(*(r[:, None, :] - a[None] - t[..., None] * ab[None]).transpose(2, 0, 1)).min(axis=1)
    return np.sort(between[np.argsort(d, kind="stable")[:MAX_BETWEEN]])


def route_classes(graph: Graph, k: int, slack: float, start, goal, base_forbidden=None, eligible=None,
                  key=None, edge_w=None):
    """Up to k shortest routes of distinct homotopy class: [(length, node path, signature)].

    Lawler's partition over the side assignments of the between-obstacles: the children of a
    route fix the sides of the obstacles it crosses before obstacle b as it does and flip b.
    A child is solved (Dijkstra without the forbidden crossings) only when its lower bound
    is the smallest in the queue; the bound is the shortest route, unconstrained otherwise,
    that crosses b's line on the flipped side: ``min over crossing edges (p, q) of
    d_start(p) + w(p, q) + d_goal(q)``. ``base_forbidden``: edges never used (a variant of
    the graph, e.g. without the routes around the radars); ``eligible``: which obstacles'
    sides count (default all); ``key``: names the variant, whose sides are kept on the graph;
    ``edge_w``: rank by these edge weights (>= 0) instead of the lengths, and "length" is the
    weight (the obstacles whose sides count are chosen once per ``key``, by the first search).
    With k = 1 the signature is () unless the sides of ``key`` are kept already.
    """
    E = graph.edge_i.size
    base = np.zeros(E, dtype=bool) if base_forbidden is None else np.asarray(base_forbidden, dtype=bool)
    length, path, edges = shortest_path(graph, Graph.START, Graph.GOAL, base, edge_w)
    if path is None:
        return []
    cache = graph.__dict__.setdefault("_sides", {})
    if k == 1:  # the shortest route is the first found: no bounds needed
        sig = () if key not in cache else tuple(int(v) for v in np.sign(cache[key][1][edges].sum(axis=0)))
        return [(length, path, sig)]
    if key not in cache:
        ok = np.ones(graph.refs.shape[0], dtype=bool) if eligible is None else np.asarray(eligible, dtype=bool)
        between = _choose_between(graph, start, goal, path, ok)
        cache[key] = (between, side_matrix(graph, start, goal, between))
    graph.between, graph.side = cache[key]
    d_start = shortest_path(graph, Graph.START, None, base, edge_w)
    d_goal = shortest_path(graph, Graph.GOAL, None, base, edge_w)
    i, j = graph.edge_i, graph.edge_j
    w = graph.edge_w if edge_w is None else np.asarray(edge_w, dtype=float)
    through = np.minimum(d_start[i] + w + d_goal[j], d_start[j] + w + d_goal[i])
    through[base] = math.inf
    flip_bound = {}
    for b in range(graph.between.size):
        for s in (1, -1):
            sel = graph.side[:, b] == s
            flip_bound[b, s] = float(through[sel].min()) if sel.any() else math.inf

    counter = itertools.count()
    heap = [(length, next(counter), {}, (path, edges))]
    found = []
    cutoff = slack * length
    while heap and len(found) < k:
        key, _, cons, solved = heapq.heappop(heap)
        if solved is None:  # solve the sub-problem now that its bound comes up
            forbidden = base.copy()
            for b, s in cons.items():
                forbidden |= graph.side[:, b] == -s
            length, path, edges = shortest_path(graph, Graph.START, Graph.GOAL, forbidden, edge_w)
            if path is not None and length <= cutoff:
                heapq.heappush(heap, (length, next(counter), cons, (path, edges)))
            continue
        path, edges = solved
        sig = _signature(graph, edges)
        found.append((key, path, tuple(int(v) for v in sig)))
        fixed = dict(cons)
        for b in _crossing_order(graph, edges):
            if b in cons or sig[b] == 0:
                continue
            child = dict(fixed)
            child[b] = -int(sig[b])
            bound = max(key, flip_bound[b, child[b]])
            if bound <= cutoff:
                heapq.heappush(heap, (bound, next(counter), child, None))
            fixed[b] = int(sig[b])
    return found
