"""The tangent graph of a cruise altitude: exact shortest routes around circles and polygons.

Nodes are the start, the goal and tangent points on the circles of a
:class:`~swarmpath.routes.world.World` (cylinders and radars grown by ``D``, polygon corners);
edges are the free tangent segments between them (start and goal to each circle, and the four
common tangents of a pair of circles) and the arcs of each circle between its neighbouring
tangent points. The shortest route of the plane around the obstacles, and the shortest of any
homotopy class, is a path of this graph: taut string bends only around the obstacles'
boundaries, and a polygon's boundary grown by ``D`` is its edges moved out and its convex
corners rounded (docs/model.md §8.1).

Which pairs of circles get their tangents: every pair when there are few circles; otherwise
the pairs that are neighbours in a Delaunay triangulation of points on the obstacles'
boundaries (GEOS, through shapely), which contains every narrow passage (the triangulation of
boundary samples follows the free space's medial axis), and the taut-route step of the seeding
removes the detours a missing long edge can leave.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field

import numpy as np

from swarmpath import _kernels

__all__ = ["Graph", "BaseGraph", "build_base", "build_graph", "complete_graph", "shortest_path", "tangent_lines",
           "edges_entering", "side_matrix", "FULL_PAIRS"]

FULL_PAIRS = 96
"""With at most this many circles every pair gets its tangents; above, Delaunay neighbours."""

_TOL = 1e-9


def tangent_lines(c1, r1, s1, c2, r2, s2):
    """The directed common tangents from circle 1 (turning side s1) to circle 2 (side s2),
    vectorised: ``(t1, t2, valid)``; a radius of 0 is a point. ``s = +1``: the circle on the
    left of the route (turning counter-clockwise around it)."""
    c1, c2 = np.asarray(c1, float), np.asarray(c2, float)
    d = c2 - c1
    L = np.hypot(d[..., 0], d[..., 1])
    delta = s2 * r2 - s1 * r1
    valid = (L > _TOL) & (np.abs(delta) <= L)
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.arctan2(d[..., 1], d[..., 0]) - np.arcsin(np.clip(delta / np.where(L > 0, L, 1.0), -1.0, 1.0))
    n = np.stack((-np.sin(a), np.cos(a)), axis=-1)
    t1 = c1 - (s1 * r1)[..., None] * n
    t2 = c2 - (s2 * r2)[..., None] * n
    return t1, t2, valid


@dataclass
class Graph:
    """A tangent graph. Node 0 is the start, node 1 the goal."""

    nodes: np.ndarray  # (V, 2)
    owner: np.ndarray  # (V,) circle of a tangent point, -1 for start and goal
    edge_i: np.ndarray  # (E,)
    edge_j: np.ndarray
    edge_w: np.ndarray  # lengths
    arc: np.ndarray  # (E,) bool: an arc of circle owner[edge_i] from edge_i counter-clockwise to edge_j
    arc_from: np.ndarray  # (E,) start angle of an arc (rad)
    arc_sweep: np.ndarray  # (E,) its counter-clockwise sweep (rad)
    centres: np.ndarray
    radii: np.ndarray
    refs: np.ndarray  # (B_all, 2): each obstacle's reference point for the homotopy signature
    indptr: np.ndarray = field(repr=False, default=None)
    nbr: np.ndarray = field(repr=False, default=None)
    weight: np.ndarray = field(repr=False, default=None)
    eid: np.ndarray = field(repr=False, default=None)
    between: np.ndarray = field(default=None)  # (B,) indices into refs
    side: np.ndarray = field(default=None)  # (E, B) int8

    START, GOAL = 0, 1

    def __post_init__(self):
        V = self.nodes.shape[0]
        i = np.concatenate((self.edge_i, self.edge_j))
        j = np.concatenate((self.edge_j, self.edge_i))
        e = np.concatenate((np.arange(self.edge_i.size), np.arange(self.edge_i.size)))
        order = np.lexsort((j, i))
        self.nbr = j[order].astype(np.int64)
        self.eid = e[order].astype(np.int64)
        self.weight = np.concatenate((self.edge_w, self.edge_w))[order].astype(float)
        self.indptr = np.concatenate(([0], np.cumsum(np.bincount(i, minlength=V)))).astype(np.int64)

    @property
    def V(self) -> int:
        return self.nodes.shape[0]


START_HOPS = 3
"""With many circles, the start and the goal get tangents to the circles this many Delaunay
neighbours away (the route's first leg ends at one of them; longer legs are blocked)."""


def candidate_pairs(world, start, goal) -> "tuple[np.ndarray, np.ndarray, np.ndarray]":
    """Pairs of circles (P, 2), i < j, that get their four common tangents, and the circles the
    start and the goal get their tangents to."""
    K = world.K
    if K <= FULL_PAIRS:
        i, j = np.triu_indices(K, 1)
        every = np.arange(K)
        return np.column_stack((i, j)), every, every
    import shapely

    # sites on every circle (corner circles: the corner itself) and along every polygon edge
    box_diag = float(np.hypot(*(world.hi - world.lo)))
    spacing = max(box_diag / 250.0, 1e-6)
    m = np.where(world.kind == 1, 1, np.clip(np.ceil(2.0 * np.pi * world.radii / spacing), 4, 32)).astype(int)
    owner = np.repeat(np.arange(K), m)
    k = np.arange(owner.size) - np.repeat(np.cumsum(m) - m, m)
    ang = 2.0 * np.pi * k / np.repeat(m, m)
    rad = np.where(world.kind[owner] == 1, 0.0, world.radii[owner])
    sites = world.centres[owner] + rad[:, None] * np.column_stack((np.cos(ang), np.sin(ang)))
    if world.Q:
        corner = np.flatnonzero(world.kind == 1)
        extra, extra_owner = [], []
        for q, prism in enumerate(world.prisms.prisms):
            mine = corner[world.poly_of[corner] == q]
            if not mine.size:
                continue
            e = prism.edges
            length = np.hypot(e[:, 2] - e[:, 0], e[:, 3] - e[:, 1])
            cnt = np.floor(length / spacing).astype(int)
            if not cnt.sum():
                continue
            ei = np.repeat(np.arange(e.shape[0]), cnt)
            t = (np.arange(ei.size) - np.repeat(np.cumsum(cnt) - cnt, cnt) + 1) / np.repeat(cnt + 1, cnt)
            p = e[ei, :2] + t[:, None] * (e[ei, 2:] - e[ei, :2])
            # each edge sample stands for the polygon's nearest corner
            dd = np.hypot(p[:, None, 0] - world.centres[mine][None, :, 0], p[:, None, 1] - world.centres[mine][None, :, 1])
            extra.append(p)
            extra_owner.append(mine[np.argmin(dd, axis=1)])
        if extra:
            sites = np.vstack([sites, *extra])
            owner = np.concatenate([owner, *extra_owner])
    sites = np.vstack((sites, start[None], goal[None]))
    owner = np.concatenate((owner, [-1, -2]))
    first, _ = _unique_rows(np.round(sites, 9))
    sites, owner = sites[first], owner[first]
    tri = shapely.delaunay_triangles(shapely.multipoints(sites), only_edges=True)
    coords = shapely.get_coordinates(tri)
    # the triangulation's vertices are the sites' coordinates: find each by sorting
    both = np.vstack((sites, coords))
    _, inv = _unique_rows(both)
    site_of = np.full(inv.max() + 1, -1)
    site_of[inv[:sites.shape[0]]] = np.arange(sites.shape[0])
    ends = site_of[inv[sites.shape[0]:]].reshape(-1, 2)
    a, b = owner[ends[:, 0]], owner[ends[:, 1]]
    near_start = _hops(a, b, -1, K)
    near_goal = _hops(a, b, -2, K)
    ok = (a >= 0) & (b >= 0) & (a != b)
    a, b = a[ok], b[ok]
    same = (world.poly_of[a] >= 0) & (world.poly_of[a] == world.poly_of[b])
    pairs = np.column_stack((np.minimum(a[~same], b[~same]), np.maximum(a[~same], b[~same])))
    pairs = _unique_pairs(pairs, K)
    solid = world.kind != 1
    # and the neighbours' neighbours around a small circle (a route bends around a second
    # neighbour past it); a polygon's corners get their own pairs below
    pairs_s = pairs[solid[pairs[:, 0]] & solid[pairs[:, 1]]] if pairs.size else pairs
    if pairs_s.size:
        pairs = np.vstack((pairs, _second_neighbours(pairs_s, K)))
    if world.Q:
        pairs = np.vstack((pairs, _polygon_pairs(world)))
    return _unique_pairs(pairs, K), near_start, near_goal


def _unique_rows(rows: np.ndarray) -> "tuple[np.ndarray, np.ndarray]":
    """``np.unique(rows, axis=0, return_index=True, return_inverse=True)``'s index and inverse for
    rows of two floats, in the same order (lexicographic, the first of equal rows), without
    numpy's structured-dtype sort (ten times slower on the 10^5 sites of a dense map)."""
    order = np.lexsort((rows[:, 1], rows[:, 0]))  # stable: equal rows keep their order
    r = rows[order]
    new = np.ones(r.shape[0], dtype=bool)
    new[1:] = (r[1:, 0] != r[:-1, 0]) | (r[1:, 1] != r[:-1, 1])
    inv = np.empty(r.shape[0], dtype=np.intp)
    inv[order] = np.cumsum(new) - 1
    return order[new], inv


def _unique_pairs(pairs: np.ndarray, K: int) -> np.ndarray:
    """``np.unique(pairs, axis=0)`` for pairs of circle indices in ``[0, K)``: (P, 2), sorted."""
    if not pairs.size:
        return pairs.reshape(-1, 2)
    code = np.unique(pairs[:, 0].astype(np.int64) * K + pairs[:, 1])
    return np.column_stack((code // K, code % K)).astype(pairs.dtype)


def _hops(a: np.ndarray, b: np.ndarray, source: int, K: int) -> np.ndarray:
    """The circles at most START_HOPS Delaunay edges (``a``-``b``, circle indices, negative for
    start and goal) away from ``source``."""
    reached = {source}
    frontier = {source}
    for _ in range(START_HOPS):
        sel = np.isin(a, list(frontier)) | np.isin(b, list(frontier))
        nxt = set(np.concatenate((a[sel], b[sel])).tolist()) - reached
        reached |= nxt
        frontier = nxt
        if not frontier:
            break
    return np.array(sorted(x for x in reached if 0 <= x < K), dtype=int)


RING_NEIGHBOURS = 4
"""A polygon corner gets tangents to the next this many corners of its ring (a route hugging a
curved wall touches some of them and skips others)."""


def _polygon_pairs(world) -> np.ndarray:
    """Each polygon's corners joined to their next corners along each ring and across its
    convex hull (the tangents that hug it or bridge a concave part)."""
    out = []
    for q in range(world.Q):
        mine = np.flatnonzero(world.poly_of == q)
        if mine.size < 2:
            continue
        rings = world.ring_of[mine] if world.ring_of is not None else np.zeros(mine.size, int)
        for r in np.unique(rings).tolist():
            ring = mine[rings == r]
            for step in range(1, min(RING_NEIGHBOURS, ring.size - 1) + 1):
                out.append(np.column_stack((ring, np.roll(ring, -step))))
        p = world.centres[mine]
        hull = _hull(p)
        if hull.size > 1:
            out.append(np.column_stack((mine[hull], mine[np.roll(hull, -1)])))
    if not out:
        return np.zeros((0, 2), int)
    pairs = np.vstack(out)
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    return np.column_stack((pairs.min(axis=1), pairs.max(axis=1)))


def _hull(p: np.ndarray) -> np.ndarray:
    """Indices of the convex hull of points (monotone chain), counter-clockwise."""
    order = np.lexsort((p[:, 1], p[:, 0]))
    pts = p[order].tolist()

    def half(idx):
        h = []
        for i in idx:
            while len(h) >= 2:
                (x1, y1), (x2, y2), (x3, y3) = pts[h[-2]], pts[h[-1]], pts[i]
                if (x2 - x1) * (y3 - y1) - (y2 - y1) * (x3 - x1) > 0:
                    break
                h.pop()
            h.append(i)
        return h

    n = len(pts)
    lower, upper = half(range(n)), half(range(n - 1, -1, -1))
    return order[np.array(lower[:-1] + upper[:-1], dtype=int)]


def _second_neighbours(pairs: np.ndarray, K: int) -> np.ndarray:
    """Pairs (x, z) with a common neighbour y among ``pairs``."""
    if pairs.size:
        sym = np.vstack((pairs, pairs[:, ::-1]))
        sym = sym[np.argsort(sym[:, 0], kind="stable")]
        deg = np.bincount(sym[:, 0], minlength=K)
        ptr = np.concatenate(([0], np.cumsum(deg)))
        x, y = sym[:, 0], sym[:, 1]
        cnt = deg[y]
        xr = np.repeat(x, cnt)
        zr = sym[np.repeat(ptr[y], cnt) + np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt), 1]
        keep = zr != xr
        return np.column_stack((np.minimum(xr[keep], zr[keep]), np.maximum(xr[keep], zr[keep])))
    return np.zeros((0, 2), int)


NEAR_CIRCLES = 64
"""Without the start and goal among the Delaunay sites (a graph shared by several missions),
the start and the goal get tangents to their this many nearest circles."""


@dataclass
class BaseGraph:
    """The part of a tangent graph that does not depend on the mission: the free common tangents
    between circles and the circles' free arcs between their tangent points."""

    world: object
    pts: np.ndarray  # (Vb, 2) tangent points
    owner: np.ndarray  # (Vb,) their circles
    seg_i: np.ndarray  # (Eb,) free tangent segments, ends into pts
    seg_j: np.ndarray
    arc_i: np.ndarray  # (Ab,) free arcs: from point, to point (counter-clockwise), start angle, sweep
    arc_j: np.ndarray
    arc_from: np.ndarray
    arc_sweep: np.ndarray
    near: "tuple[np.ndarray, np.ndarray] | None" = None  # the circles the start and the goal reach (None: nearest)


def _segments(world, a, b, oa, ob, kinds):
    """The free ones among candidate segments, inside the map: (a, b, oa, ob)."""
    tol = _TOL * max(1.0, float(np.abs(world.hi).max()), float(np.abs(world.lo).max()))
    inside = np.all((a >= world.lo - tol) & (a <= world.hi + tol) & (b >= world.lo - tol) & (b <= world.hi + tol), axis=1)
    a, b, oa, ob, kinds = a[inside], b[inside], oa[inside], ob[inside], kinds[inside]
    free = ~world.blocked(a, b, kinds)
    return a[free], b[free], oa[free], ob[free]


def _arcs(world, pts, owner, circles=None):
    """The free arcs between neighbouring tangent points of each circle (of ``circles`` only
    when given): (from, to, start angle, sweep), indices into ``pts``."""
    c = world.centres
    idx = np.arange(pts.shape[0]) if circles is None else np.flatnonzero(np.isin(owner, circles))
    if not idx.size:
        return np.zeros(0, int), np.zeros(0, int), np.zeros(0), np.zeros(0)
    ang = np.arctan2(pts[idx, 1] - c[owner[idx], 1], pts[idx, 0] - c[owner[idx], 0])
    order = np.lexsort((ang, owner[idx]))
    idx, ang = idx[order], ang[order]
    circ = owner[idx]
    first = np.r_[True, circ[1:] != circ[:-1]]
    grp = np.cumsum(first) - 1
    starts = np.flatnonzero(first)
    counts = np.diff(np.r_[starts, idx.size])
    nxt = np.arange(idx.size) + 1
    last = np.r_[starts[1:] - 1, idx.size - 1]
    nxt[last] = starts
    many = counts[grp] > 1
    from_n, to_n = idx[many], idx[nxt[many]]
    a0 = ang[many]
    sweep = np.mod(ang[nxt[many]] - a0, 2.0 * np.pi)
    ok = _arcs_free(world, circ[many], a0, sweep)
    return from_n[ok], to_n[ok], a0[ok], sweep[ok]


def build_base(world, start=None, goal=None) -> BaseGraph:
    """The mission-independent part of the tangent graph of ``world``. ``start``, ``goal``: the
    mission's, when the graph is for that mission alone (they then take part in choosing the
    neighbour pairs and the circles they reach); None for a graph several missions share."""
    c, r = world.centres, world.radii
    K = world.K
    near = None
    pairs = np.zeros((0, 2), int)
    if K:
        if start is not None:
            pairs, near_s, near_g = candidate_pairs(world, np.asarray(start, float), np.asarray(goal, float))
            near = (near_s, near_g)
        else:
            far = np.array([1e30 + 1.0, 2e30])  # start and goal far away: not among the sites' neighbours
            pairs, _, _ = candidate_pairs(world, far[[0, 0]] * [1, -1], far[[1, 1]] * [-1, 1])
    a_l, b_l, i_l, j_l = [], [], [], []
    if pairs.size:
        i, j = pairs[:, 0], pairs[:, 1]
        for s1 in (1.0, -1.0):
            for s2 in (1.0, -1.0):
                t1, t2, ok = tangent_lines(c[i], r[i], s1, c[j], r[j], s2)
                a_l.append(t1[ok]), b_l.append(t2[ok]), i_l.append(i[ok]), j_l.append(j[ok])
    if a_l:
        a, b, oa, ob = _segments(world, np.vstack(a_l), np.vstack(b_l), np.concatenate(i_l), np.concatenate(j_l),
                                 np.full(sum(x.shape[0] for x in a_l), "inner", dtype=object))
    else:
        a = b = np.zeros((0, 2))
        oa = ob = np.zeros(0, int)
    n = a.shape[0]
    pts = np.vstack((a, b))
    owner = np.concatenate((oa, ob)).astype(int)
    arc_i, arc_j, arc_from, arc_sweep = _arcs(world, pts, owner)
    return BaseGraph(world, pts, owner, np.arange(n), n + np.arange(n), arc_i, arc_j, arc_from, arc_sweep, near)


def _nearest_circles(world, p, k: int = NEAR_CIRCLES) -> np.ndarray:
    """The ``k`` circles whose edge is nearest to the point ``p``."""
    d = np.hypot(world.centres[:, 0] - p[0], world.centres[:, 1] - p[1]) - world.radii
    if d.size <= k:
        return np.arange(d.size)
    return np.sort(np.argpartition(d, k)[:k])


def complete_graph(base: BaseGraph, start, goal, refs) -> Graph:
    """The tangent graph of ``base`` with the mission's start and goal: their tangents to the
    circles they reach and the direct segment, and the arcs of the circles they touch redone."""
    world = base.world
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    c, r = world.centres, world.radii
    K = world.K
    near_s, near_g = base.near if base.near is not None else (
        (_nearest_circles(world, start), _nearest_circles(world, goal)) if K else (np.zeros(0, int),) * 2)
    a_l, b_l, oa_l, ob_l, kinds = [start[None]], [goal[None]], [np.array([-1])], [np.array([-2])], ["both"]
    if K:
        for s in (1.0, -1.0):
            ks = near_s
            _, t2, ok = tangent_lines(np.broadcast_to(start, (ks.size, 2)), np.zeros(ks.size), 1.0, c[ks], r[ks], s)
            a_l.append(np.broadcast_to(start, (ok.sum(), 2))), b_l.append(t2[ok])
            oa_l.append(np.full(ok.sum(), -1)), ob_l.append(ks[ok]), kinds.append("start")
            ks = near_g
            t1, _, ok = tangent_lines(c[ks], r[ks], s, np.broadcast_to(goal, (ks.size, 2)), np.zeros(ks.size), 1.0)
            a_l.append(t1[ok]), b_l.append(np.broadcast_to(goal, (ok.sum(), 2)))
            oa_l.append(ks[ok]), ob_l.append(np.full(ok.sum(), -2)), kinds.append("goal")
    which = np.concatenate([np.full(x.shape[0], k, dtype=object) for x, k in zip(a_l, kinds)])
    a, b, oa, ob = _segments(world, np.vstack(a_l), np.vstack(b_l), np.concatenate(oa_l), np.concatenate(ob_l), which)
    # nodes: 0 start, 1 goal, the base's tangent points, then the mission's
    Vb = base.pts.shape[0]
    ends = np.concatenate((oa, ob))
    mine = ends >= 0
    node = np.where(ends == -1, 0, 1)
    node[mine] = 2 + Vb + np.arange(mine.sum())
    new_pts = np.vstack((a, b))[mine]
    nodes = np.vstack((start, goal, base.pts, new_pts))
    owner = np.concatenate(([-1, -1], base.owner, ends[mine])).astype(int)
    n_seg = a.shape[0]
    # arcs: the base's, but the touched circles' redone with their new points
    touched = np.unique(ends[mine])
    keep = ~np.isin(base.owner[base.arc_i], touched) if base.arc_i.size else np.zeros(0, bool)
    circ_pts = np.vstack((base.pts, new_pts))
    circ_owner = np.concatenate((base.owner, ends[mine])).astype(int)
    ti, tj, ta, tw = _arcs(world, circ_pts, circ_owner, touched) if touched.size else (
        np.zeros(0, int), np.zeros(0, int), np.zeros(0), np.zeros(0))
    arc_i = np.concatenate((base.arc_i[keep], ti)) + 2
    arc_j = np.concatenate((base.arc_j[keep], tj)) + 2
    arc_from = np.concatenate((base.arc_from[keep], ta))
    arc_sweep = np.concatenate((base.arc_sweep[keep], tw))
    seg_i = np.concatenate((base.seg_i + 2, node[:n_seg]))
    seg_j = np.concatenate((base.seg_j + 2, node[n_seg:]))
    seg_w = np.hypot(*(nodes[seg_j] - nodes[seg_i]).T)
    n_all = seg_i.size
    return Graph(
        nodes=nodes, owner=owner,
        edge_i=np.concatenate((seg_i, arc_i)).astype(np.int64), edge_j=np.concatenate((seg_j, arc_j)).astype(np.int64),
        edge_w=np.concatenate((seg_w, r[owner[arc_i]] * arc_sweep)),
        arc=np.concatenate((np.zeros(n_all, bool), np.ones(arc_i.size, bool))),
        arc_from=np.concatenate((np.zeros(n_all), arc_from)), arc_sweep=np.concatenate((np.zeros(n_all), arc_sweep)),
        centres=c, radii=r, refs=np.asarray(refs, float).reshape(-1, 2),
    )


def build_graph(start, goal, world, refs) -> Graph:
    """The tangent graph of ``world`` (a :class:`~swarmpath.routes.world.World`) between the
    2D points ``start`` and ``goal``; ``refs``: reference points of the obstacles for the
    homotopy signature."""
    return complete_graph(build_base(world, start, goal), start, goal, refs)


def _arcs_free(world, k, a0, sweep) -> np.ndarray:
    """Which arcs (circle k, from angle a0, counter-clockwise sweep) stay inside the box and
    out of the other obstacles: a polygon corner's arc must stay in the corner's free wedge
    (its own polygon), other polygons are tested at samples of the arcs near them, circles
    exactly (where the two circles cross)."""
    M = k.size
    ok = np.ones(M, dtype=bool)
    if not M:
        return ok
    c, r = world.centres, world.radii
    corner = world.kind[k] == 1
    if corner.any() and world.wedge is not None:
        # beyond the corner's wedge by an angle x, a point of its circle (radius rho) is
        # rho cos(x) from the next edge's line: it still clears the blocking distance while
        # cos(x) >= block / rho
        kc = k[corner]
        block = (world.block[0] if world.block is not None else world.radii)[kc]
        widen = np.arccos(np.clip(block / r[kc], -1.0, 1.0)) * (1.0 - 1e-9)
        w0, span = world.wedge[kc, 0] - widen, world.wedge[kc, 1] + 2.0 * widen
        rel = np.mod(a0[corner] - w0 + 1e-9, 2.0 * np.pi) - 1e-9
        ok[corner] = (rel >= -1e-9) & (rel + sweep[corner] <= span + 1e-9)
    # samples: the box, and the polygons near each arc's circle
    near = np.zeros(M, dtype=bool)
    if world.Q:
        bb = world.prisms.bbox
        g = world.clear
        lo_c, hi_c = c[k] - r[k][:, None], c[k] + r[k][:, None]
        # the circle's box against every polygon's grown box (a few hundred polygons: dense)
        qs = np.arange(world.Q)
        for q0 in range(0, world.Q, 256):
            sl = qs[q0:q0 + 256]
            hit = ((bb[None, sl, 0] - g[None, sl] <= hi_c[:, None, 0]) & (bb[None, sl, 2] + g[None, sl] >= lo_c[:, None, 0])
                   & (bb[None, sl, 1] - g[None, sl] <= hi_c[:, None, 1]) & (bb[None, sl, 3] + g[None, sl] >= lo_c[:, None, 1]))
            own = np.where(corner, world.poly_of[k], -1)
            hit &= own[:, None] != sl[None, :]
            near |= hit.any(axis=1)
    boxed = ~np.all((c[k] - r[k][:, None] >= world.lo) & (c[k] + r[k][:, None] <= world.hi), axis=1)
    test = np.flatnonzero(ok & (near | boxed))
    if test.size:
        m = np.maximum(2, np.ceil(sweep[test] / (np.pi / 32)).astype(int) + 1)
        rows = np.repeat(test, m)
        t = (np.arange(rows.size) - np.repeat(np.cumsum(m) - m, m)) / np.repeat(m - 1, m)
        th = a0[rows] + t * sweep[rows]
        p = c[k[rows]] + r[k[rows]][:, None] * np.column_stack((np.cos(th), np.sin(th)))
        tol = _TOL * max(1.0, float(np.abs(world.hi).max()), float(np.abs(world.lo).max()))
        out = ~np.all((p >= world.lo - tol) & (p <= world.hi + tol), axis=1)
        ok[rows[out]] = False
        if world.Q:
            pn = np.flatnonzero(near[rows] & ~out)
            if pn.size:
                hit = _points_in_polygons(world, p[pn], exclude=np.where(corner[rows[pn]], world.poly_of[k[rows[pn]]], -1))
                ok[rows[pn][hit]] = False
    # every other circle that overlaps circle k: an arc enters it where the circles cross
    ki, kj = _overlapping(world, np.unique(k))
    if ki.size:
        order = np.argsort(k, kind="stable")
        ks = k[order]
        first = np.searchsorted(ks, ki, side="left")
        cnt = np.searchsorted(ks, ki, side="right") - first
        rows = order[np.repeat(first, cnt) + np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)]
        kc, j = np.repeat(ki, cnt), np.repeat(kj, cnt)
        dj = np.hypot(c[j, 0] - c[kc, 0], c[j, 1] - c[kc, 1])
        inside = dj + r[kc] <= r[j] * (1.0 - _TOL)  # circle k inside circle j: no arc is free
        around = dj + r[j] <= r[kc]  # j inside k: k's boundary never enters it
        phi = np.arctan2(c[j, 1] - c[kc, 1], c[j, 0] - c[kc, 0])
        with np.errstate(invalid="ignore", divide="ignore"):
            half = np.arccos(np.clip((dj * dj + r[kc] ** 2 - r[j] ** 2) / (2.0 * dj * r[kc]), -1.0, 1.0))
        # the part of circle k inside j: angles phi - half .. phi + half; does the arc [0, sweep]
        # overlap the interval [lo, lo + 2 half] (mod 2 pi)?
        lo = np.mod(phi - half - a0[rows], 2.0 * np.pi)
        overlap = (lo < sweep[rows]) | (lo + 2.0 * half > 2.0 * np.pi)
        bad = inside | (~around & overlap)
        ok[rows[bad]] = False
    return ok


def _overlapping(world, circles: np.ndarray) -> "tuple[np.ndarray, np.ndarray]":
    """Pairs (k, j): k among ``circles``, j a cylinder or radar circle that blocks cruise legs
    and overlaps circle k (their discs meet)."""
    c, r = world.centres, world.radii
    solid = np.flatnonzero((world.kind != 1) & world.masks["inner"][0])
    if not solid.size or not circles.size:
        return np.zeros(0, int), np.zeros(0, int)
    if solid.size * circles.size <= 250_000:
        d = np.hypot(c[circles, None, 0] - c[None, solid, 0], c[circles, None, 1] - c[None, solid, 1])
        hit = (d < r[circles, None] + r[None, solid]) & (circles[:, None] != solid[None, :])
        a, b = np.nonzero(hit)
        return circles[a], solid[b]
    import shapely

    tree = shapely.STRtree(shapely.points(c[solid]))
    a, b = tree.query(shapely.points(c[circles]), predicate="dwithin", distance=r[circles] + r[solid].max())
    ki, kj = circles[a], solid[b]
    d = np.hypot(c[kj, 0] - c[ki, 0], c[kj, 1] - c[ki, 1])
    keep = (d < r[ki] + r[kj]) & (ki != kj)
    return ki[keep], kj[keep]


def edges_entering(graph: Graph, circles: np.ndarray) -> np.ndarray:
    """Which edges of the graph come closer than the radius to the centre of one of the
    ``circles`` (indices into the graph's circles): segments exactly, arcs where their circle
    crosses the other."""
    E = graph.edge_i.size
    out = np.zeros(E, dtype=bool)
    circles = np.asarray(circles, dtype=int)
    if not circles.size or not E:
        return out
    c, r = graph.centres, graph.radii
    seg = np.flatnonzero(~graph.arc)
    a, b = graph.nodes[graph.edge_i[seg]], graph.nodes[graph.edge_j[seg]]
    for j in circles.tolist():
        ab = b - a
        den = np.where((ab * ab).sum(1) > 0, (ab * ab).sum(1), 1.0)
        t = np.clip(((c[j] - a) * ab).sum(1) / den, 0.0, 1.0)
        d = np.hypot(*(c[j] - a - t[:, None] * ab).T)
        out[seg[d < r[j] * (1.0 - _TOL)]] = True
    arcs = np.flatnonzero(graph.arc)
    if arcs.size:
        k = graph.owner[graph.edge_i[arcs]]
        for j in circles.tolist():
            dj = np.hypot(c[j, 0] - c[k, 0], c[j, 1] - c[k, 1])
            meet = (dj < r[j] + r[k]) & (k != j) & (dj + r[j] > r[k])
            inside = (dj + r[k] <= r[j]) & (k != j)
            out[arcs[inside]] = True
            if not meet.any():
                continue
            m = np.flatnonzero(meet)
            phi = np.arctan2(c[j, 1] - c[k[m], 1], c[j, 0] - c[k[m], 0])
            cosh = (dj[m] ** 2 + r[k[m]] ** 2 - r[j] ** 2) / (2.0 * dj[m] * r[k[m]])
            half = np.arccos(np.clip(cosh, -1.0, 1.0))
            lo = np.mod(phi - half - graph.arc_from[arcs[m]], 2.0 * np.pi)
            overlap = (lo < graph.arc_sweep[arcs[m]]) | (lo + 2.0 * half > 2.0 * np.pi)
            out[arcs[m][overlap]] = True
    return out


def _points_in_polygons(world, p: np.ndarray, exclude=None) -> np.ndarray:
    """Whether each point is closer than its clearance to a polygon footprint that blocks
    cruise legs (``exclude``: per point, a polygon not to test, -1 none)."""
    out = np.zeros(p.shape[0], bool)
    if not world.Q or not p.shape[0]:
        return out
    _, _, sq, qi = world.pairs(p, p)
    keep = world.masks["inner"][1][qi]
    if exclude is not None:
        keep &= qi != exclude[sq]
    sq, qi = sq[keep], qi[keep]
    if sq.size:
        d, _ = world.prisms.distance(p, p, sq, qi)
        out[sq[d < world.clear[qi] * (1.0 - _TOL)]] = True
    return out


# --------------------------------------------------------------------------- shortest paths


def shortest_path(graph: Graph, source: int, target: "int | None", forbidden=None, edge_w=None):
    """Dijkstra: (length, node path, edge path) or (inf, None, None); with ``target=None`` the
    distances from ``source`` to every node. ``forbidden``: boolean mask over the edges;
    ``edge_w``: other weights than the lengths (per edge, >= 0; the "length" is then theirs)."""
    V = graph.V
    E = graph.edge_i.size
    forb = np.zeros(E, dtype=np.uint8) if forbidden is None else np.ascontiguousarray(forbidden, dtype=np.uint8)
    weight = graph.weight if edge_w is None else np.ascontiguousarray(np.asarray(edge_w, dtype=float)[graph.eid])
    kernel = _kernels.load()
    if kernel is not None and hasattr(kernel, "dijkstra"):
        dist = np.empty(V)
        pnode = np.empty(V, dtype=np.int64)
        pedge = np.empty(V, dtype=np.int64)
        kernel.dijkstra(graph.indptr, graph.nbr, weight, graph.eid, forb, int(source),
                        -1 if target is None else int(target), dist, pnode, pedge)
    else:
        dist, pnode, pedge = _dijkstra_py(graph, source, target, forb, weight)
    if target is None:
        return dist
    if not math.isfinite(dist[target]):
        return math.inf, None, None
    nodes, edges = [int(target)], []
    while nodes[-1] != source:
        edges.append(int(pedge[nodes[-1]]))
        nodes.append(int(pnode[nodes[-1]]))
    return float(dist[target]), nodes[::-1], edges[::-1]


def _dijkstra_py(graph: Graph, source: int, target, forbidden, weight=None):
    """The compiled ``dijkstra`` in Python (heapq), for an install without the extension."""
    V = graph.V
    weight = (graph.weight if weight is None else weight).tolist()
    indptr, nbr, eid = graph.indptr.tolist(), graph.nbr.tolist(), graph.eid.tolist()
    forb = forbidden.tolist()
    dist = [math.inf] * V
    pnode = [-1] * V
    pedge = [-1] * V
    done = [False] * V
    dist[source] = 0.0
    heap = [(0.0, source)]
    while heap:
        d, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        if u == target:
            break
        for k in range(indptr[u], indptr[u + 1]):
            v = nbr[k]
            if done[v] or forb[eid[k]]:
                continue
            nd = d + weight[k]
            if nd < dist[v]:
                dist[v] = nd
                pnode[v] = u
                pedge[v] = eid[k]
                heapq.heappush(heap, (nd, v))
    return np.array(dist), np.array(pnode), np.array(pedge)


# --------------------------------------------------------------------------- homotopy signature


def side_matrix(graph: Graph, start, goal, between: np.ndarray) -> np.ndarray:
    """Per edge and per obstacle of ``between`` (indices into ``graph.refs``): +1 when the edge
    crosses the obstacle's left half-line, -1 its right one, 0 neither (the sign of the sum
    over the crossings of an arc). The half-lines: the line through the obstacle's reference
    point perpendicular to start -> goal, left and right of the point. An edge crosses the
    lines of the obstacles whose reference points project within its own projection's range,
    found by sorting the points along start -> goal."""
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    axis = goal - start
    L = float(np.hypot(*axis))
    u = axis / L if L > 0 else np.array([1.0, 0.0])
    n = np.array([-u[1], u[0]])
    E = graph.edge_i.size
    B = between.size
    side = np.zeros((E, B), dtype=np.int8)
    if not B or not E:
        return side
    ref = graph.refs[between]
    r_u, r_n = (ref - start) @ u, (ref - start) @ n
    order = np.argsort(r_u, kind="stable")
    su = r_u[order]

    def ranges(lo, hi):
        """For edges with projections [lo, hi]: (edge, b) pairs with lo <= u_b <= hi."""
        i0 = np.searchsorted(su, lo, side="left")
        i1 = np.searchsorted(su, hi, side="right")
        cnt = i1 - i0
        e = np.repeat(np.arange(lo.size), cnt)
        k = order[np.repeat(i0, cnt) + np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)]
        return e, k

    seg = np.flatnonzero(~graph.arc)
    P = graph.nodes[graph.edge_i[seg]] - start
    Qp = graph.nodes[graph.edge_j[seg]] - start
    pu, qu, pn, qn = P @ u, Qp @ u, P @ n, Qp @ n
    e, k = ranges(np.minimum(pu, qu), np.maximum(pu, qu))
    au, bu = pu[e] - r_u[k], qu[e] - r_u[k]
    crosses = (au < 0.0) != (bu < 0.0)
    e, k, au, bu = e[crosses], k[crosses], au[crosses], bu[crosses]
    n_cross = (pn[e] - r_n[k]) + ((qn[e] - r_n[k]) - (pn[e] - r_n[k])) * (au / (au - bu))
    side[seg[e], k] = np.where(n_cross > 0.0, 1, -1).astype(np.int8)
    ai = np.flatnonzero(graph.arc)
    if ai.size:
        kc = graph.owner[graph.edge_i[ai]]
        cc, rr = graph.centres[kc] - start, graph.radii[kc]
        cu, cn = cc @ u, cc @ n
        e, k = ranges(cu - rr, cu + rr)  # the circle's projection holds the arc's
        alpha = math.atan2(u[1], u[0])
        q = (r_u[k] - cu[e]) / rr[e]
        acq = np.arccos(np.clip(q, -1.0, 1.0))
        total = np.zeros(e.size, dtype=np.int16)
        a0, sw = graph.arc_from[ai][e], graph.arc_sweep[ai][e]
        for sgn in (1.0, -1.0):
            th = alpha + sgn * acq
            rel = np.mod(th - a0, 2.0 * np.pi)
            within = (np.abs(q) <= 1.0) & (rel > 0.0) & (rel < sw)
            n_at = (cn[e] - r_n[k]) + rr[e] * np.sin(th - alpha)
            total += np.where(within, np.where(n_at > 0.0, 1, -1), 0).astype(np.int16)
        hit = total != 0
        side[ai[e[hit]], k[hit]] = np.clip(total[hit], -1, 1).astype(np.int8)
    return side
