"""Route seeding: the shortest 2D routes around the collision discs, lifted into 3D.

The recommended planner (``algorithm="auto"``, docs/model.md §8) starts from routes found
here, without a single cost evaluation:

1. **Discs.** Every cylinder (obstacle or no-fly zone) that counts at the route's cruise
   altitude becomes a disc of radius ``D + R`` (the collision radius ``r_in``), inflated by a
   margin. Obstacles too low to count at that altitude are overflown.
2. **Visibility graph.** Each disc is replaced by the regular polygon circumscribing it
   (its edges touch the disc, so a route along the polygon never enters it); the graph's
   nodes are start, goal and the polygon corners inside the map, its edges every pair of
   nodes whose segment clears every disc (exact segment-to-centre distances).
3. **Routes of distinct homotopy class.** For every disc whose centre projects between
   start and goal, a route passes it on the left or on the right: which half of the line
   through the centre, perpendicular to start -> goal, it crosses. Lawler's partition of
   the side assignments, solved with Dijkstra on the graph with the forbidden crossings
   removed, gives the k shortest routes of distinct classes in order of length (each
   sub-problem is solved only when its lower bound comes up).
4. **Taut routes.** Each route's sequence of contacts (disc, turning side) is tightened
   into tangent segments and arcs on the discs (exact tangents; the polygons only found
   the class).
5. **Waypoints.** Each arc is replaced by pieces of its circumscribed polygon (so the
   polyline stays outside the disc); the remaining waypoints go on the arcs (shorter) or
   along the straight legs by arc length (fewer segments near an obstacle): both are
   candidates. The route is flown at a cruise altitude inside the band.

The cost decides between the candidates: the danger band and the radars are soft, so
routes are made at several inflations (just outside the collision radius, and just outside
the danger band) and every candidate is scored with the full cost by the caller.

:func:`shortest_route_length` is the exact length of the shortest 2D route around discs
(tangent graph solved with ``scipy.sparse.csgraph``): w1 times it is a lower bound on the
cost of any feasible path, used by ``benchmarks/quality.py``.
"""

from __future__ import annotations

import heapq
import itertools
import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "altitude_variants",
    "best_of_each_class",
    "scored_candidates",
    "Route",
    "RouteSet",
    "seed_routes",
    "route_exists",
    "shortest_route_length",
    "cost_lower_bound",
    "POLYGON_SIDES",
]

POLYGON_SIDES = 12
"""Corners of the polygon that stands for a disc in the visibility graph (its corners are
``1/cos(pi/12) - 1 = 3.5 %`` of the radius outside the disc)."""

_TOL = 1e-9


# --------------------------------------------------------------------------- geometry


def _segment_centre_distance(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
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


def _cross(u, v) -> float:
    return u[0] * v[1] - u[1] * v[0]


# --------------------------------------------------------------------------- the graph


@dataclass
class _Graph:
    """A visibility graph: nodes (V, 2), their discs (-1: start/goal), undirected edges."""

    nodes: np.ndarray
    owner: np.ndarray
    edge_i: np.ndarray  # (E,) end points of each edge
    edge_j: np.ndarray
    edge_w: np.ndarray  # (E,) lengths
    side: np.ndarray  # (E, B) int8: +1 / -1 = the edge crosses disc b's left / right half-line
    between: np.ndarray  # (B,) indices (into the discs) of the discs between start and goal
    centres: np.ndarray
    radii: np.ndarray
    adjacency: list  # per node: [(neighbour, length, edge index)]

    START, GOAL = 0, 1


def _build_graph(start, goal, centres, radii, box_lo, box_hi, edge_masks=None, sides=POLYGON_SIDES):
    """The visibility graph of start, goal and the polygons circumscribing the discs.

    ``edge_masks``: optional (inner, start, goal) boolean masks over the discs: which discs
    an inner edge, an edge from the start and an edge to the goal must clear (all by default).
    """
    K = radii.size
    ang = 2.0 * math.pi * np.arange(sides) / sides
    ring = np.column_stack((np.cos(ang), np.sin(ang)))
    corner_r = radii / math.cos(math.pi / sides)
    corners = centres[:, None, :] + corner_r[:, None, None] * ring[None]  # (K, m, 2)
    verts = corners.reshape(-1, 2)
    before = np.roll(corners, 1, axis=1).reshape(-1, 2)  # each corner's polygon neighbours
    after = np.roll(corners, -1, axis=1).reshape(-1, 2)
    owner = np.repeat(np.arange(K), sides)
    if K:
        dist = np.sqrt(((verts[:, None, :] - centres[None, :, :]) ** 2).sum(-1))
        inside = (dist < radii[None, :] * (1.0 + 1e-12)) & (owner[:, None] != np.arange(K)[None, :])
        keep = ~inside.any(axis=1)
        keep &= np.all((verts >= box_lo - _TOL) & (verts <= box_hi + _TOL), axis=1)
        verts, owner, before, after = verts[keep], owner[keep], before[keep], after[keep]
    nodes = np.vstack((start[None], goal[None], verts))
    owner = np.concatenate(([-1, -1], owner))
    before = np.vstack((nodes[:2], before))
    after = np.vstack((nodes[:2], after))
    V = nodes.shape[0]
    iu, ju = np.triu_indices(V, 1)
    # Reduced visibility graph: a shortest route (also one with forbidden crossings) bends
    # only around corners, so an edge must leave each corner end with both of that corner's
    # polygon neighbours on one side (a chord through a polygon never qualifies).
    e = nodes[ju] - nodes[iu]
    support = np.ones(iu.size, dtype=bool)
    for end, sign in ((iu, 1.0), (ju, -1.0)):
        p = nodes[end]
        c1 = e[:, 0] * (before[end, 1] - p[:, 1]) - e[:, 1] * (before[end, 0] - p[:, 0])
        c2 = e[:, 0] * (after[end, 1] - p[:, 1]) - e[:, 1] * (after[end, 0] - p[:, 0])
        support &= (owner[end] < 0) | (c1 * c2 >= -1e-9 * np.einsum("ij,ij->i", e, e) * corner_r.max(initial=1.0))
    iu, ju = iu[support], ju[support]
    length = np.sqrt(((nodes[ju] - nodes[iu]) ** 2).sum(-1))
    if K:
        d = _segment_centre_distance(nodes[iu], nodes[ju], centres)  # (E, K)
        blocked = d < radii[None, :] * (1.0 - _TOL)
        if edge_masks is not None:
            inner, from_start, to_goal = edge_masks
            mask = np.where((iu == 0)[:, None], from_start[None, :], inner[None, :])
            mask = np.where((ju == 1)[:, None] | ((iu == 1)[:, None]), mask | to_goal[None, :], mask)
            blocked &= mask
        visible = ~blocked.any(axis=1)
        iu, ju, length = iu[visible], ju[visible], length[visible]

    # Which half-line (left / right of the centre, across start -> goal) each edge crosses.
    axis = goal - start
    L = float(np.hypot(*axis))
    u = axis / L if L > 0 else np.array([1.0, 0.0])
    n = np.array([-u[1], u[0]])
    proj = (centres - start) @ u if K else np.zeros(0)
    between = np.flatnonzero((proj > _TOL) & (proj < L - _TOL))
    side = np.zeros((iu.size, between.size), dtype=np.int8)
    if between.size:
        rel = nodes[:, None, :] - centres[between][None, :, :]  # (V, B, 2)
        pu, pn = rel @ u, rel @ n  # (V, B)
        a_u, b_u = pu[iu], pu[ju]
        crosses = (a_u < 0.0) != (b_u < 0.0)
        denom = np.where(crosses, a_u - b_u, 1.0)
        n_cross = pn[iu] + (pn[ju] - pn[iu]) * (a_u / denom)
        side = np.where(crosses, np.where(n_cross > 0.0, 1, -1), 0).astype(np.int8)
    adjacency = [[] for _ in range(V)]
    for e, (i, j, w) in enumerate(zip(iu.tolist(), ju.tolist(), length.tolist())):
        adjacency[i].append((j, w, e))
        adjacency[j].append((i, w, e))
    return _Graph(nodes, owner, iu, ju, length, side, between, centres, radii, adjacency)


def _shortest_path(graph: _Graph, source: int, target: "int | None", forbidden=None):
    """Dijkstra: (length, node path, edge path) or (inf, None, None); with ``target=None``
    the distances from ``source`` to every node. ``forbidden``: boolean mask over edges."""
    V = len(graph.adjacency)
    if forbidden is not None:
        forbidden = forbidden.tolist()
    dist = [math.inf] * V
    prev = [(-1, -1)] * V
    dist[source] = 0.0
    heap = [(0.0, source)]
    done = [False] * V
    while heap:
        d, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        if u == target:
            break
        for v, w, e in graph.adjacency[u]:
            nd = d + w
            if nd < dist[v] and not done[v] and (forbidden is None or not forbidden[e]):
                dist[v] = nd
                prev[v] = (u, e)
                heapq.heappush(heap, (nd, v))
    if target is None:
        return np.array(dist)
    if not math.isfinite(dist[target]):
        return math.inf, None, None
    nodes, edges = [target], []
    while nodes[-1] != source:
        u, e = prev[nodes[-1]]
        nodes.append(u)
        edges.append(e)
    return dist[target], nodes[::-1], edges[::-1]


def _signature(graph: _Graph, edges) -> np.ndarray:
    """Per between-disc, the sign of the route's crossings: +1 left half-line, -1 right."""
    return np.sign(graph.side[edges].sum(axis=0)).astype(np.int8)


def _route_classes(graph: _Graph, k: int, slack: float):
    """Up to k shortest routes of distinct homotopy class: [(length, node path, signature)].

    Lawler's partition over the side assignments of the between-discs: the children of a
    route fix the sides of the discs it crosses before disc b as it does and flip disc b.
    A child is solved (Dijkstra without the forbidden crossings) only when its lower bound
    is the smallest in the queue; the bound is the shortest route, unconstrained otherwise,
    that crosses disc b's line on the flipped side: ``min over crossing edges (p, q) of
    d_start(p) + w(p, q) + d_goal(q)``.
    """
    length, path, edges = _shortest_path(graph, _Graph.START, _Graph.GOAL)
    if path is None:
        return []
    if k == 1:  # the shortest route is the first found: no bounds needed
        return [(length, path, _signature(graph, edges))]
    d_start = _shortest_path(graph, _Graph.START, None)
    d_goal = _shortest_path(graph, _Graph.GOAL, None)
    i, j, w = graph.edge_i, graph.edge_j, graph.edge_w
    through = np.minimum(d_start[i] + w + d_goal[j], d_start[j] + w + d_goal[i])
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
            forbidden = np.zeros(w.size, dtype=bool)
            for b, s in cons.items():
                forbidden |= graph.side[:, b] == -s
            length, path, edges = _shortest_path(graph, _Graph.START, _Graph.GOAL, forbidden)
            if path is not None and length <= cutoff:
                heapq.heappush(heap, (length, next(counter), cons, (path, edges)))
            continue
        path, edges = solved
        sig = _signature(graph, edges)
        found.append((key, path, sig))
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


def _crossing_order(graph: _Graph, edges):
    """Between-discs in the order the route crosses their lines (then the rest)."""
    if graph.between.size == 0:
        return []
    seg_side = graph.side[edges]  # (S, B)
    first = np.where(seg_side.any(axis=0), np.argmax(seg_side != 0, axis=0), len(edges))
    return [int(b) for b in np.argsort(first, kind="stable")]


# --------------------------------------------------------------------------- taut routes


@dataclass(frozen=True)
class Route:
    """A 2D route: tangent legs and arcs on discs, from start to goal.

    ``contacts``: (disc index, turning side: +1 disc on the left (counter-clockwise), -1 on
    the right); ``arcs``: per contact (centre, radius, side, entry angle, swept angle);
    ``length``: legs plus arcs.
    """

    start: np.ndarray
    goal: np.ndarray
    contacts: tuple
    arcs: tuple
    length: float
    signature: tuple


def _tangent(c1, r1, s1, c2, r2, s2):
    """The directed tangent from circle 1 (side s1) to circle 2 (side s2): (t1, t2) or None."""
    D = c2 - c1
    L = math.hypot(D[0], D[1])
    delta = s2 * r2 - s1 * r1
    if L <= _TOL or abs(delta) > L:
        return None
    a = math.atan2(D[1], D[0]) - math.asin(delta / L)
    n = np.array([-math.sin(a), math.cos(a)])
    return c1 - s1 * r1 * n, c2 - s2 * r2 * n


def _taut(start, goal, contacts, centres, radii, signature=()):
    """Tighten a contact sequence into tangent legs and arcs; None if a tangent is impossible."""
    circles = [(start, 0.0, 1)] + [(centres[k], radii[k], s) for k, s in contacts] + [(goal, 0.0, 1)]
    legs = []
    for (c1, r1, s1), (c2, r2, s2) in zip(circles[:-1], circles[1:]):
        t = _tangent(np.asarray(c1, float), r1, s1, np.asarray(c2, float), r2, s2)
        if t is None:
            return None
        legs.append(t)
    arcs = []
    total = sum(math.hypot(*(t2 - t1)) for t1, t2 in legs)
    for i, (k, s) in enumerate(contacts):
        c, r = centres[k], radii[k]
        t_in, t_out = legs[i][1], legs[i + 1][0]
        a_in = math.atan2(t_in[1] - c[1], t_in[0] - c[0])
        a_out = math.atan2(t_out[1] - c[1], t_out[0] - c[0])
        sweep = ((a_out - a_in) if s > 0 else (a_in - a_out)) % (2.0 * math.pi)
        if sweep > 2.0 * math.pi - 1e-9:
            sweep = 0.0
        if sweep > 1.5 * math.pi:  # the tangents cross: not a taut route of this class
            return None
        arcs.append((np.asarray(c, float), float(r), int(s), a_in, sweep))
        total += r * sweep
    return Route(np.asarray(start, float), np.asarray(goal, float), tuple(contacts), tuple(arcs),
                 float(total), tuple(int(v) for v in signature))


def _taut_clear(start, goal, contacts, centres, radii, signature=(), inner=None, clear=None, rounds: int = 8):
    """:func:`_taut`, then every disc a tangent leg cuts (closer than ``clear``, default
    ``radii``; ``inner``: which discs count) is added as a contact on the side the leg passes
    it, and the route tightened again."""
    clear = radii if clear is None else clear
    contacts = list(contacts)
    for _ in range(rounds):
        route = _taut(start, goal, contacts, centres, radii, signature)
        if route is None or radii.size == 0:
            return route
        pts = [tuple(route.start)] + [p for arc in route.arcs for p in _arc_ends(arc)] + [tuple(route.goal)]
        a, b = np.array(pts[0::2], dtype=float), np.array(pts[1::2], dtype=float)  # the legs
        d = _segment_centre_distance(a, b, centres)
        cut = (clear[None, :] - d) / clear[None, :]
        if inner is not None:
            cut[:, ~inner] = -1.0
        leg, k = np.unravel_index(int(np.argmax(cut)), cut.shape)
        if cut[leg, k] <= 1e-9:
            return route
        if any(c == k for c, _ in contacts):
            return None  # the leg cuts a disc the route already turns around: no taut route
        s = 1 if _cross(b[leg] - a[leg], centres[k] - a[leg]) > 0.0 else -1
        contacts.insert(int(leg), (int(k), s))
    return None


def _arc_ends(arc):
    c, r, s, a_in, sweep = arc
    a_out = a_in + s * sweep
    return ((c[0] + r * math.cos(a_in), c[1] + r * math.sin(a_in)),
            (c[0] + r * math.cos(a_out), c[1] + r * math.sin(a_out)))


def _contacts(graph: _Graph, path):
    """The (disc, side) sequence of a polygon route.

    Consecutive corners of one disc are one contact; its side is +1 when the disc lies to
    the left of the route (the route turns left around it). A single corner the route
    passes without turning toward its disc is no contact.
    """
    out = []
    nodes, owner = graph.nodes, graph.owner
    i = 1
    while i < len(path) - 1:
        k = int(owner[path[i]])
        j = i
        while j + 1 < len(path) - 1 and int(owner[path[j + 1]]) == k:
            j += 1
        first, last = nodes[path[i]], nodes[path[j]]
        d_in = first - nodes[path[i - 1]]
        d_out = nodes[path[j + 1]] - last
        s = 1 if _cross(d_in, graph.centres[k] - first) > 0.0 else -1
        turn = _cross(d_in, d_out) * s
        if j > i or turn > 1e-9 * np.hypot(*d_in) * np.hypot(*d_out):
            out.append((k, s))
        i = j + 1
    return out


# --------------------------------------------------------------------------- waypoints


def _arc_vertices(arc, pieces: int, at_ends: bool = False) -> list:
    """Corners of a polygon circumscribing an arc in ``pieces`` pieces: [(x, y)].

    Its pieces touch the circle at their middles. By default the corners are at the middle
    of each of ``pieces`` equal sub-arcs (the legs stay tangent, ``pieces`` corners); with
    ``at_ends`` they are at the sub-arcs' ends (``pieces + 1`` corners, the first and last on
    the rays through the arc's end points, so the legs meet the polygon outside the circle).
    """
    c, r, s, a_in, sweep = arc
    step = sweep / pieces
    rad = r / math.cos(0.5 * step)
    offsets = range(pieces + 1) if at_ends else [i + 0.5 for i in range(pieces)]
    cx, cy = float(c[0]), float(c[1])
    return [(cx + rad * math.cos(a_in + s * o * step), cy + rad * math.sin(a_in + s * o * step)) for o in offsets]


def _allocate(sweeps, n: int, max_piece: float) -> "list[int] | None":
    """Pieces per arc: at least one, and enough that no piece turns more than ``max_piece``."""
    k = [max(1, math.ceil(a / max_piece - 1e-12)) for a in sweeps]
    if sum(k) > n:
        return None
    return k


def _polyline(route: Route, n: int, strategy: str) -> "np.ndarray | None":
    """The route as ``n`` free 2D waypoints (n, 2), or None when it does not fit in n.

    ``arcs``: each arc's circumscribed polygon gets the spare waypoints (shorter);
    ``legs``: they go on the straight pieces by arc length; ``ends``: like ``legs``, but each
    arc's polygon has its corners at the arc's ends and only its pieces touch the disc, not
    the legs (one segment per contact in the danger band instead of two); ``stack``: the
    fewest corners, the spare waypoints on top of the middle one (zero-length segments cost
    nothing, and a path whose start or goal is off the cruise altitude then needs no
    intermediate altitudes: every waypoint can sit at the cruise altitude); a straight route
    gets its waypoints at its middle. ``stack start`` / ``stack goal`` (straight routes):
    the waypoints on the start (the goal) instead, so the path is the single segment from
    start to goal.
    """
    if strategy in ("stack start", "stack goal") and route.arcs:
        return None
    if strategy.startswith("stack"):
        pieces = _allocate([a[4] for a in route.arcs], n, math.pi - 1e-3)
        if pieces is None:
            return None
        corners = [v for arc, k in zip(route.arcs, pieces) for v in _arc_vertices(arc, k)]
        spare = n - len(corners)
        if strategy == "stack start":
            corners = [tuple(route.start)] * spare + corners
        elif strategy == "stack goal":
            corners = corners + [tuple(route.goal)] * spare
        else:
            if not corners:
                corners, spare = [tuple(0.5 * (route.start + route.goal))], n - 1
            middle = len(corners) // 2
            corners[middle:middle + 1] = [corners[middle]] * (spare + 1)
        return np.array(corners, dtype=float)
    sweeps = [a[4] for a in route.arcs]
    ends = strategy == "ends"
    pieces = None
    for max_piece in (0.5 * math.pi, 2.0 * math.pi / 3.0, math.pi - 1e-3):
        pieces = _allocate(sweeps, n - (len(sweeps) if ends else 0), max_piece)
        if pieces is not None:
            break
    if pieces is None:
        return None
    spare = n - sum(pieces) - (len(pieces) if ends else 0)
    if strategy == "arcs" and route.arcs:
        # each spare waypoint to the arc whose circumscribed polygon it shortens most
        def gain(a, k):
            return -2.0 * a[1] * (k * math.tan(0.5 * a[4] / k) - (k + 1) * math.tan(0.5 * a[4] / (k + 1)))

        heap = [(gain(a, k), m) for m, (a, k) in enumerate(zip(route.arcs, pieces))]
        heapq.heapify(heap)
        for _ in range(spare):
            _, m = heapq.heappop(heap)
            pieces[m] += 1
            heapq.heappush(heap, (gain(route.arcs[m], pieces[m]), m))
        spare = 0
    corners = [(float(route.start[0]), float(route.start[1]))]
    for arc, k in zip(route.arcs, pieces):
        corners.extend(_arc_vertices(arc, k, at_ends=ends))
    corners.append((float(route.goal[0]), float(route.goal[1])))
    if spare:
        # spare waypoints along the straight pieces, by arc length (largest remainder)
        lengths = [math.hypot(q[0] - p[0], q[1] - p[1]) for p, q in zip(corners[:-1], corners[1:])]
        total = max(sum(lengths), _TOL)
        quota = [spare * x / total for x in lengths]
        extra = [int(q) for q in quota]
        order = sorted(range(len(quota)), key=lambda i: extra[i] - quota[i])  # largest remainder first
        for i in order[: spare - sum(extra)]:
            extra[i] += 1
        pts = [corners[0]]
        for (p, q), e in zip(zip(corners[:-1], corners[1:]), extra):
            pts.extend((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]))
                       for t in ((j + 1) / (e + 1) for j in range(e + 1)))
        corners = pts
    corners = np.array(corners)
    return corners[1:-1]


# --------------------------------------------------------------------------- public API


@dataclass(frozen=True)
class RouteSet:
    """What :func:`seed_routes` found for one mission.

    ``paths``: candidate full paths (C, n + 2, 3), start and goal included; ``classes``:
    the homotopy class index of each candidate (0 = the shortest route's class);
    ``routes``: the taut route behind each class; ``route_exists``: False when start and
    goal are separated by obstacles that cannot be overflown (then ``paths`` is empty).
    """

    paths: np.ndarray
    classes: np.ndarray
    labels: tuple
    routes: tuple
    route_exists: bool
    cruise: "np.ndarray | None" = None  # the cruise altitude of each candidate


def _box(cost):
    b = cost.scenario.bounds
    return np.array([b.x[0], b.y[0]], float), np.array([b.x[1], b.y[1]], float)


def route_exists(cost, sides: int = POLYGON_SIDES) -> bool:
    """Whether start and goal are connected around the cylinders that cannot be overflown.

    A cylinder counts everywhere in the band when ``H + D + C > h_max`` (no-fly zones
    always); lower ones can be overflown (a drone can climb straight up first). Narrow
    gaps, below ``1/cos(pi/sides) - 1`` of a radius, count as closed. A start (goal) within
    ``r_in`` of the axis of a cylinder that counts at its own altitude has no route at all:
    every segment from it comes that close at its lowest point.
    """
    for p in (cost.start, cost.goal):
        d = np.hypot(cost.cyl_xy[:, 0] - p[0], cost.cyl_xy[:, 1] - p[1])
        if np.any((d <= cost.r_in) & (cost.h_count_ref > p[2])):
            return False
    lo, hi = _box(cost)
    sel = cost.h_count_ref > cost.h_max
    graph = _build_graph(cost.start[:2], cost.goal[:2], cost.cyl_xy[sel], cost.r_in[sel], lo, hi, sides=sides)
    return _shortest_path(graph, _Graph.START, _Graph.GOAL)[1] is not None


def _cruise_altitudes(cost, margin: float):
    """Cruise altitudes to try: mid-band, then just above obstacles that can be overflown."""
    z_mid = float(np.clip(cost.h_mid, cost.h_min, cost.h_max))
    out = [z_mid]
    # sorted(set()), not np.unique: that imports numpy.ma, ~50 ms of every plan's start-up
    over = np.array(sorted({float(h) for h in cost.h_count_ref if z_mid < h < math.inf})) + margin
    for z in over:
        if z <= cost.h_max and len(out) < 3:
            out.append(float(z))
    if cost.terrain is not None and cost.h_max - margin > out[-1]:
        out.append(float(cost.h_max - margin))  # over terrain: the top of the band clears ridges best
    return out


def _over_terrain(cost, p: np.ndarray) -> np.ndarray:
    """Route ``p`` (decision frame) lifted over the terrain where z is ENU (``altitude_reference
    = "origin"``): each free waypoint at least ``D + ground_clearance`` (and half a metre) above
    the highest ground of its two legs' boxes, within the band. Above the ground (``"ground"``)
    the cruise altitude already follows the terrain."""
    if cost.terrain is None or cost.above_ground:
        return p
    t, need = cost.terrain, cost.ground_need + 0.5
    for i in range(1, p.shape[0] - 1):
        legs = p[i - 1:i + 2, :2]
        top = t.max_over(legs[:, 0].min(), legs[:, 0].max(), legs[:, 1].min(), legs[:, 1].max())
        p[i, 2] = min(max(p[i, 2], top + need), cost.h_max)
    return p


def _inflations(centres, r_in, lo, hi, C: float, eps: np.ndarray) -> dict:
    """Margins (per disc) added to the collision radius for the candidate routes.

    ``tight``: ``eps`` everywhere (the shortest routes, in the danger band); ``clear``: up
    to the danger band ``C + eps``, but never more than half the gap to a neighbouring disc
    or the whole gap to the map's edge, so that narrow passages stay open; ``half``: half
    of ``clear``'s extra margin; ``outer``: ``C + eps`` everywhere (a route that then cuts
    another disc turns around it too).
    """
    K = r_in.size
    room = np.full(K, C + eps)
    if K > 1:
        gap = np.hypot(*(centres[:, None, :] - centres[None, :, :]).transpose(2, 0, 1)) - r_in[:, None] - r_in[None, :]
        np.fill_diagonal(gap, np.inf)
        room = np.minimum(room, 0.5 * gap.min(axis=1) - eps)
    if K:
        wall = np.minimum((centres - lo).min(axis=1), (hi - centres).min(axis=1)) - r_in
        room = np.minimum(room, np.where(wall > 0, wall - eps, np.inf))
    clear = np.maximum(room, eps)
    return {"tight": eps.copy(), "half": 0.5 * (eps + clear), "clear": clear, "outer": C + eps}


def _radar_discs(cost, z_c: float, eps: float):
    """Each radar as a disc to route around at altitude ``z_c`` (centres (R, 2), radii (R,)).

    The radar term falls as ``(r_min / d)^4``; within ``2 r_min`` (at most ``r_max``) of the
    centre a segment pays at least 1/16 of the full term, so that sphere's cross-section at
    ``z_c`` is the disc. A radar whose disc holds the start or the goal is left out.
    """
    out_c, out_r = [], []
    for (x, y, z), r_min, r_max in zip(cost.radar_xyz, cost.radar_rmin, cost.radar_rmax):
        reach = min(r_max, 2.0 * r_min)
        if abs(z_c - z) >= reach:
            continue
        rho = math.sqrt(reach * reach - (z_c - z) ** 2)
        if min(math.hypot(p[0] - x, p[1] - y) for p in (cost.start, cost.goal)) <= rho + eps:
            continue
        out_c.append((x, y))
        out_r.append(rho)
    return np.array(out_c, dtype=float).reshape(-1, 2), np.array(out_r, dtype=float)


def _altitudes(cost, xy: np.ndarray, z_c: float) -> list:
    """Altitude profiles of a 2D polyline (its free points ``xy``): [(label, z (n,))].

    ``flat``: every waypoint at the cruise altitude ``z_c``. When start or goal is off
    ``z_c``: ``ramp``, from the start's altitude to ``z_c`` linearly along the first leg (up
    to the first waypoint where the route turns), and to the goal's along the last; ``ramp
    25 %`` and ``ramp 50 %``: the same over at least that share of the route at each end (a
    gentler climb, further from the band's middle).
    """
    n = xy.shape[0]
    out = [("flat", np.full(n, z_c))]
    z_s, z_g = float(cost.start[2]), float(cost.goal[2])
    if abs(z_s - z_c) <= 1.0 and abs(z_g - z_c) <= 1.0:
        return out
    pts = np.vstack((cost.start[:2], xy, cost.goal[:2]))
    seg = np.diff(pts, axis=0)
    s = np.concatenate(([0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))))
    L = s[-1]
    turn = np.abs(seg[:-1, 0] * seg[1:, 1] - seg[:-1, 1] * seg[1:, 0]) > 1e-9 * (1.0 + L * L)
    corners = np.flatnonzero(turn) + 1  # indices into pts of the waypoints where it turns
    leg_a = s[corners[0]] if corners.size else 0.5 * L
    leg_b = L - s[corners[-1]] if corners.size else 0.5 * L
    si = s[1:-1]
    for label, share in (("ramp", 0.0), ("ramp 25 %", 0.25), ("ramp 50 %", 0.5)):
        s_a = min(max(leg_a, share * L), 0.5 * L) if share else leg_a
        s_b = min(max(leg_b, share * L), 0.5 * L) if share else leg_b
        z = (z_c + (z_s - z_c) * np.clip(1.0 - si / max(s_a, _TOL), 0.0, 1.0)
             + (z_g - z_c) * np.clip(1.0 - (L - si) / max(s_b, _TOL), 0.0, 1.0))
        out.append((label, np.clip(z, cost.h_min, cost.h_max)))
    return out


def seed_routes(cost, classes: int = 4, slack: float = 1.5, limit: "int | None" = None) -> RouteSet:
    """Candidate paths for ``cost`` (a :class:`~swarmpath.cost.PathCost`), no cost evaluated.

    ``classes``: how many homotopy classes to keep (the shortest first); ``slack``: classes
    longer than ``slack`` times the shortest route are not searched. Each class gives
    candidates at the inflations of :func:`_inflations`, the waypoint placements of
    :func:`_polyline` and the altitude profiles of :func:`_altitudes`; when the scenario has
    radars, the routes around them (:func:`_radar_discs`) are candidates too. ``limit``: stop
    once that many candidates are found (the first ``limit`` are those of the full set: the
    candidates come in a fixed order and a later one never removes an earlier one).
    """
    n = cost.n
    lo, hi = _box(cost)
    start2, goal2 = cost.start[:2], cost.goal[:2]
    eps = 0.5 + 1e-3 * float(np.max(cost.r_in, initial=0.0))
    paths, cls, labels, routes, cruise = [], [], [], [], []
    class_ids: dict = {}
    enough = False
    for z_c in _cruise_altitudes(cost, margin=1.0):
        if enough:
            break
        z_low_s, z_low_g = min(z_c, cost.start[2]), min(z_c, cost.goal[2])
        counts = cost.h_count_ref > min(z_c, z_low_s, z_low_g)
        idx = np.flatnonzero(counts)
        K = idx.size
        h = cost.h_count_ref[idx]
        radar_c, radar_r = _radar_discs(cost, z_c, eps)
        for around_radars in ((False, True) if radar_r.size else (False,)):
            if limit is not None and len(paths) >= limit and len(_clear_distinct(cost, paths)) >= limit:
                enough = True
                break
            R = radar_r.size if around_radars else 0
            centres = np.vstack((cost.cyl_xy[idx], radar_c[:R]))
            r_in = np.concatenate((cost.r_in[idx], radar_r[:R]))
            masks = tuple(np.concatenate((m, np.ones(R, dtype=bool))) for m in (h > z_c, h > z_low_s, h > z_low_g))
            # the margin never swallows the start or the goal (either may lie just outside r_in)
            room = np.min([np.hypot(*(centres - p).T) - r_in for p in (start2, goal2)], axis=0)
            eps_k = np.clip(0.5 * room, 0.0, eps)
            graph = _build_graph(start2, goal2, centres, r_in + eps_k, lo, hi, edge_masks=masks)
            found = _route_classes(graph, classes, slack)
            inflations = _inflations(centres[:K], r_in[:K], lo, hi, cost.C, eps_k[:K])
            tag = " around radars" if around_radars else ""
            for length, path, sig in found:
                contacts = _contacts(graph, path)
                cid = class_ids.setdefault((round(z_c, 6), around_radars, tuple(int(v) for v in sig)),
                                           len(class_ids))
                for label, margin in inflations.items():
                    margin = np.concatenate((margin, eps_k[K:]))  # radars: just around
                    # a leg cutting another disc's margin turns around it too; for 'outer' only
                    # a leg cutting its collision disc does (the danger band is soft)
                    route = _taut_clear(start2, goal2, contacts, centres, r_in + margin, sig, inner=masks[0],
                                        clear=r_in + eps_k if label == "outer" else None)
                    pieces = []
                    if route is not None:
                        for strategy in ("arcs", "legs", "ends", "stack", "stack start", "stack goal"):
                            xy = _polyline(route, n, strategy)
                            if xy is not None:
                                pieces.append((strategy, xy))
                    if not pieces and label == "tight":
                        # the polygon route itself (always clear of the discs), resampled
                        pieces.append(("polygon", _resample(graph.nodes[path], n)))
                    for strategy, xy in pieces:
                        p = np.empty((n + 2, 3))
                        p[0], p[-1] = cost.start, cost.goal
                        p[1:-1, :2] = xy
                        p[1:-1, 2] = z_c
                        paths.append(_over_terrain(cost, p))
                        cls.append(cid)
                        labels.append(f"class {cid} z {z_c:g}{tag} {label} {strategy} flat")
                        routes.append(route)
                        cruise.append(z_c)
    if paths:  # a waypoint placement can cut a corner into a disc: keep the clear ones, once
        keep = _clear_distinct(cost, paths)[:limit]
        paths, cls, labels, routes, cruise = ([v[i] for i in keep] for v in (paths, cls, labels, routes, cruise))
    if not paths:  # no route at any cruise altitude: is there one at all?
        return RouteSet(np.zeros((0, n + 2, 3)), np.zeros(0, int), (), (), route_exists(cost))
    return RouteSet(np.stack(paths), np.asarray(cls), tuple(labels), tuple(routes), True, np.asarray(cruise))


def _clear_distinct(cost, paths) -> list:
    """Indices of the paths that are collision-free and not equal to an earlier one."""
    clear = ~_collides(cost, np.stack(paths))
    seen, keep = set(), []
    for i, p in enumerate(paths):
        key = np.round(p, 6).tobytes()
        if clear[i] and key not in seen:
            seen.add(key)
            keep.append(i)
    return keep


def altitude_variants(cost, routes: RouteSet, which) -> RouteSet:
    """The altitude profiles of :func:`_altitudes` other than ``flat`` for the candidates
    ``which`` (indices into ``routes``), collision-free ones only: a RouteSet of them."""
    paths, cls, labels, out_routes, cruise = [], [], [], [], []
    for i in which:
        p0, z_c = routes.paths[i], float(routes.cruise[i])
        for profile, z in _altitudes(cost, p0[1:-1, :2], z_c)[1:]:
            p = p0.copy()
            p[1:-1, 2] = z
            paths.append(_over_terrain(cost, p))
            cls.append(routes.classes[i])
            labels.append(routes.labels[i].rsplit(" ", 1)[0] + " " + profile)
            out_routes.append(routes.routes[i])
            cruise.append(z_c)
    if paths:  # the collision-free ones
        keep = np.flatnonzero(~_collides(cost, np.stack(paths)))
        paths, cls, labels, out_routes, cruise = ([v[j] for j in keep] for v in (paths, cls, labels, out_routes, cruise))
    n = routes.paths.shape[1]
    return RouteSet(np.stack(paths) if paths else np.zeros((0, n, 3)), np.asarray(cls, dtype=int),
                    tuple(labels), tuple(out_routes), routes.route_exists, np.asarray(cruise))


def scored_candidates(cost, routes: RouteSet, score, budget: int, top: int = 8):
    """Score the candidates of ``routes`` with ``score`` (``(P, 3n) -> (P,)``, counting
    evaluations): every one at its cruise altitude, then the altitude profiles of the
    ``top`` best (distinct paths). At most ``budget`` rows. Returns (X, F, labels, classes)."""
    X = routes.paths[:, 1:-1].reshape(routes.paths.shape[0], -1)[:budget]
    labels, classes = list(routes.labels[:budget]), np.asarray(routes.classes[:budget])
    F = np.asarray(score(X), dtype=float)
    room = budget - X.shape[0]
    if room > 0 and routes.cruise is not None:
        order = [int(i) for i in np.argsort(F, kind="stable")[:top]]
        var = altitude_variants(cost, routes, order)
        if var.paths.shape[0]:
            Xv = var.paths[:room, 1:-1].reshape(min(room, var.paths.shape[0]), -1)
            X = np.vstack((X, Xv))
            F = np.concatenate((F, np.asarray(score(Xv), dtype=float)))
            labels += list(var.labels[: Xv.shape[0]])
            classes = np.concatenate((classes, var.classes[: Xv.shape[0]]))
    return X, F, labels, classes


def best_of_each_class(costs: np.ndarray, classes: np.ndarray) -> list[int]:
    """Indices of the cheapest candidate of each class, cheapest class first."""
    picked, seen = [], set()
    for i in np.argsort(costs, kind="stable"):
        if classes[i] not in seen:
            seen.add(classes[i])
            picked.append(int(i))
    return picked


def _collides(cost, paths: np.ndarray) -> np.ndarray:
    """Per path (C, M, 3): does a segment come within ``r_in`` of a cylinder that counts for it
    (the segment's lowest point below ``H + D + C``)? Exact distances, no cost evaluated."""
    a, b = paths[:, :-1], paths[:, 1:]
    if cost.r_in.size == 0:
        return np.zeros(paths.shape[0], dtype=bool)
    d = _segment_centre_distance(a[..., :2].reshape(-1, 2), b[..., :2].reshape(-1, 2), cost.cyl_xy)
    d = d.reshape(paths.shape[0], -1, cost.r_in.size)
    low = np.minimum(a[..., 2], b[..., 2])[..., None]
    return np.any((low < cost.h_count_ref) & (d <= cost.r_in), axis=(1, 2))


def _resample(poly: np.ndarray, n: int) -> np.ndarray:
    """``n`` points by arc length along a polyline (its end points excluded): (n, 2)."""
    seg = np.diff(poly, axis=0)
    cum = np.concatenate(([0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))))
    s = cum[-1] * np.arange(1, n + 1) / (n + 1)
    return np.column_stack([np.interp(s, cum, poly[:, i]) for i in range(2)])


# --------------------------------------------------------------------------- lower bound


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
        d = _segment_centre_distance(seg_a, seg_b, centres)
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
