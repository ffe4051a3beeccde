"""Route seeding: the shortest 2D routes around the obstacles, lifted into 3D.

The recommended planner (``algorithm="auto"``, docs/model.md §8) starts from routes found
here, without a single cost evaluation:

1. **Obstacles in the plane.** At a cruise altitude, every volume that counts there (its
   vertical extent, grown by D + C, holds the altitude) becomes a circle of radius
   ``D + R`` for a cylinder and, for a polygon footprint, its body kept ``D`` clear with a
   circle of radius ``D`` at each convex corner; all inflated by a margin that never closes a
   gap (:mod:`swarmpath.routes.world`). Volumes below or above the cruise altitude are flown
   over or under.
2. **Tangent graph.** Start, goal and the tangent points of the free common tangents between
   the circles, joined by those tangents and by the circles' arcs
   (:mod:`swarmpath.routes.tangents`): exact, so a passage of any width is in it; with many
   obstacles only neighbouring ones (a Delaunay triangulation) get their tangents, and a
   spatial index tests each tangent against the obstacles near it.
3. **Routes of distinct homotopy class.** Lawler's partition of which side each obstacle
   between start and goal is passed on, solved with Dijkstra (:mod:`swarmpath.routes.classes`).
4. **Taut routes.** Each route's contacts (circle, turning side) are tightened into tangent
   legs and arcs at several inflations (:mod:`swarmpath.routes.taut`).
5. **Waypoints.** Each arc is replaced by pieces of its circumscribed polygon (so the
   polyline stays outside the circle); the remaining waypoints go on the arcs or along the
   legs (:mod:`swarmpath.routes.waypoints`). The route is flown at the cruise altitude.

The cost decides between the candidates: the danger band and the radars are soft, so
routes are made at several inflations (just outside the collision radius, and just outside
the danger band) and every candidate is scored with the full cost by the caller. One graph
per cruise altitude serves both the routes through the radars and around them.

:func:`route_exists` is exact: False only when the obstacles that cannot be flown over or
under separate start and goal. :func:`shortest_route_length` (:mod:`swarmpath.routes.bounds`)
is the exact length of the shortest 2D route around discs: w1 times it bounds the cost of any
feasible path from below, used by ``benchmarks/quality.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from swarmpath.routes.bounds import cost_lower_bound, segment_centre_distance, shortest_route_length
from swarmpath.routes.classes import route_classes
from swarmpath.routes.taut import Route, contacts_of, route_of_graph, taut_clear
from swarmpath.routes.waypoints import altitudes, polyline, resample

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
    "waypoints_needed",
]

_TOL = 1e-9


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



# --------------------------------------------------------------------------- the obstacles of one altitude


def _vertical_masks(h, f, z_c: float, z_s: float, z_g: float):
    """Which volumes (count heights ``h``, floors ``f``) the legs at cruise altitude ``z_c``,
    from the start (at ``z_s``) and to the goal (``z_g``) must keep clear of: a volume counts
    for a leg whose lowest point is below ``h`` and whose highest is above ``f``."""
    inner = (h > z_c) & (f < z_c)
    start = (h > min(z_c, z_s)) & (f < max(z_c, z_s))
    goal = (h > min(z_c, z_g)) & (f < max(z_c, z_g))
    return inner, start, goal


def _layer_masks(cost, z_c: float):
    """The vertical masks of :func:`_vertical_masks` at cruise altitude ``z_c``, for the
    cylinders and for the polygons of ``cost``."""
    z_s, z_g = float(cost.start[2]), float(cost.goal[2])
    cyl = _vertical_masks(cost.h_count_ref, cost.f_count_ref, z_c, z_s, z_g)
    if cost.prisms is None:
        return cyl, (np.zeros(0, bool),) * 3
    lo_q, hi_q = cost.prism_count_ref
    return cyl, _vertical_masks(hi_q, lo_q, z_c, z_s, z_g)


def _world(cost, masks, eps0: float, radars: "tuple[np.ndarray, np.ndarray]" = None, exact: bool = False,
           points=None):
    """The :class:`~swarmpath.routes.world.World` of one cruise altitude: the cylinders and
    polygon corners as circles, the polygon bodies, and the radars' discs (``radars``: centres,
    radii) as circles that block nothing until a variant asks them to. ``masks``: ((inner,
    start, goal) over the cylinders, the same over the polygons), as :func:`_layer_masks`
    gives; ``exact``: no margin (for :func:`route_exists`); ``points``: the points the margins
    keep their room to (default the mission's start and goal). Returns (world, r_in per circle,
    eps per circle, the cylinders' indices into the cost's arrays, the polygons' indices)."""
    from swarmpath.routes.world import World, margins

    (ci, cs, cg), (qi, qs, qg) = masks
    cyl = np.flatnonzero(ci | cs | cg)
    ps = cost.prisms
    poly = np.flatnonzero(qi | qs | qg) if ps is not None else np.zeros(0, int)
    D = cost.D
    sub = None
    corner_xy, corner_of, wedges = np.zeros((0, 2)), np.zeros(0, int), np.zeros((0, 2))
    corner_ring = np.zeros(0, int)
    if poly.size:
        from swarmpath.airspace.segments import PrismSet

        shapes, (qi, qs, qg) = _merged_footprints([ps.prisms[q] for q in poly], (qi[poly], qs[poly], qg[poly]))
        poly = np.arange(len(shapes))
        sub = PrismSet(shapes, np.full(len(shapes), -np.inf), np.full(len(shapes), np.inf), D, ps.r_out)
        # the corners a route can bend around: those of exterior rings, and of a hole only when
        # the start or the goal is in it (a hole of an obstacle is closed in this layer)
        reach_pts = np.vstack((cost.start[:2], cost.goal[:2])) if points is None else points
        keep = [_reachable_corners(p, reach_pts) for p in shapes]
        corner_xy = np.vstack([p.convex_vertices[k] for p, k in zip(shapes, keep)])
        corner_of = np.repeat(np.arange(poly.size), [int(k.sum()) for k in keep])
        wedges = np.vstack([p.corner_wedges[k] for p, k in zip(shapes, keep)])
        corner_ring = np.concatenate([p.corner_rings[k] for p, k in zip(shapes, keep)])
    rc, rr = radars if radars is not None else (np.zeros((0, 2)), np.zeros(0))
    centres = np.vstack((cost.cyl_xy[cyl], corner_xy, rc))
    r_in = np.concatenate((cost.r_in[cyl], np.full(corner_of.size, D), rr))
    kind = np.concatenate((np.zeros(cyl.size, int), np.ones(corner_of.size, int), np.full(rr.size, 2)))
    poly_of = np.concatenate((np.full(cyl.size, -1), corner_of, np.full(rr.size, -1)))
    if exact:
        eps_c, eps_q = np.zeros(r_in.size), np.zeros(poly.size)
    else:
        solid = kind != 2  # the radars are soft: their discs leave the gaps alone
        eps_c, eps_q = np.zeros(r_in.size), np.zeros(poly.size)
        lo, hi = _box(cost)
        pts = np.vstack((cost.start[:2], cost.goal[:2])) if points is None else points
        eps_c[solid], eps_q = margins(centres[solid], r_in[solid], kind[solid], poly_of[solid], sub,
                                      pts, eps0, lo, hi)
        if rr.size:
            room = np.min([np.hypot(*(rc - p).T) - rr for p in (cost.start[:2], cost.goal[:2])], axis=0)
            eps_c[~solid] = np.clip(0.5 * room, 0.0, eps0)
    no_radar = np.zeros(rr.size, dtype=bool)
    layer = {}
    for name, cm, qm in (("inner", ci, qi), ("start", cs, qs), ("goal", cg, qg)):
        layer[name] = (np.concatenate((cm[cyl], qm[poly][corner_of] if poly.size else np.zeros(0, bool), no_radar)),
                       qm[poly] if poly.size else np.zeros(0, bool))
    layer["both"] = (layer["start"][0] | layer["goal"][0], layer["start"][1] | layer["goal"][1])
    masks = layer
    lo, hi = _box(cost)
    # queries look as far as the widest inflation of the seeding (the danger band)
    reach = (r_in + eps_c + cost.C, D + eps_q + cost.C)
    wedge = np.zeros((centres.shape[0], 2))
    wedge[kind == 1] = wedges
    ring_of = np.full(centres.shape[0], -1)
    ring_of[kind == 1] = corner_ring
    # the graph's legs need only clear the obstacles themselves: the margins are for the taut
    # routes, which tighten each class around the inflated circles
    block = (r_in, np.full(poly.size, D))
    world = World(centres=centres, radii=r_in + eps_c, kind=kind, poly_of=poly_of, prisms=sub,
                  clear=D + eps_q, masks=masks, lo=lo, hi=hi, reach=reach, wedge=wedge, ring_of=ring_of,
                  block=block)
    return world, r_in, eps_c, cyl, poly


def _reachable_corners(prism, points) -> np.ndarray:
    """Which convex corners of a footprint a route can reach: every corner of an exterior ring,
    a hole's only when one of ``points`` (a start or a goal) lies in the hole."""
    rings = prism.corner_rings
    keep = np.ones(rings.size, dtype=bool)
    for h in prism.hole_rings:
        mine = rings == h
        if mine.any():
            ring = np.asarray(prism.rings[h])
            keep[mine] = any(_in_ring(ring, p) for p in points)
    return keep


def _in_ring(ring: np.ndarray, p) -> bool:
    """Whether a point lies inside a closed ring (even-odd)."""
    x0, y0 = ring[:, 0], ring[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    up = (y0 <= p[1]) != (y1 <= p[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = x0 + (p[1] - y0) * (x1 - x0) / (y1 - y0)
    return bool(np.sum(up & (p[0] < xc)) % 2)


MERGE_TOLERANCE = 0.01
"""Footprints closer than this (m) are one obstacle for the route seeding (buildings that share
a wall); their outline is simplified within the same tolerance."""


def _merged_footprints(prisms, masks):
    """The footprints of ``prisms`` with those that touch or overlap (within MERGE_TOLERANCE)
    joined into one, among the ones with the same masks: (Prism list, masks per shape). A city
    block of buildings sharing walls becomes its outline, whose convex corners are the ones a
    route bends around (a corner at a shared wall is inside the block)."""
    from swarmpath.airspace.volumes import Prism, normalise_parts

    masks = [np.asarray(m, dtype=bool) for m in masks]
    n = len(prisms)
    if n < 2:
        return list(prisms), tuple(masks)
    import shapely

    geoms = np.array([p.shapely() for p in prisms], dtype=object)
    tree = shapely.STRtree(geoms)
    i, j = tree.query(geoms, predicate="dwithin", distance=MERGE_TOLERANCE)
    key = np.column_stack(masks).astype(np.int8) @ np.array([1, 2, 4], dtype=np.int8)
    keep = (i < j) & (key[i] == key[j])
    i, j = i[keep], j[keep]
    if not i.size:
        return list(prisms), tuple(masks)
    # connected components of the touching pairs (union-find)
    parent = np.arange(n)

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b in zip(i.tolist(), j.tolist()):
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    roots = np.array([find(x) for x in range(n)])
    out, out_masks = [], [[], [], []]
    for r in np.unique(roots).tolist():
        members = np.flatnonzero(roots == r)
        if members.size == 1:
            shapes = [prisms[int(members[0])]]
        else:
            u = shapely.union_all(shapely.buffer(geoms[members], MERGE_TOLERANCE, join_style="mitre"))
            u = u.simplify(MERGE_TOLERANCE, preserve_topology=True)
            shapes = []
            for g in getattr(u, "geoms", [u]):
                if g.geom_type != "Polygon" or g.is_empty:
                    continue
                rings = [np.asarray(g.exterior.coords)] + [np.asarray(h.coords) for h in g.interiors]
                try:
                    shapes.append(Prism(parts=normalise_parts([rings])))
                except ValueError:
                    continue
        for shape in shapes:
            out.append(shape)
            for k in range(3):
                out_masks[k].append(bool(masks[k][members[0]]))
    return out, tuple(np.array(m, dtype=bool) for m in out_masks)


def _with_radars(world):
    """The same world with the radars' discs blocking every leg (the routes around them)."""
    from dataclasses import replace

    radar = world.kind == 2
    masks = {k: (m[0] | radar, m[1]) for k, m in world.masks.items()}
    return replace(world, masks=masks)  # the spatial indexes do not depend on the masks


def _refs(cost, world, poly) -> np.ndarray:
    """A reference point per obstacle for the homotopy signature: a cylinder's or radar's
    centre, a point inside each polygon footprint."""
    circles = world.centres[world.kind != 1]
    pts = []
    for q in poly.tolist():
        prism = world.prisms.prisms[q]
        c = prism.centroid
        if not prism.contains(c[0], c[1]):
            p = prism.shapely().representative_point()
            c = (p.x, p.y)
        pts.append(c)
    return np.vstack((circles, np.array(pts, dtype=float).reshape(-1, 2)))


def _cruise_altitudes(cost, margin: float):
    """Cruise altitudes to try: mid-band, then just above volumes that can be flown over (two
    at most: the lowest such count height, and the one the most volumes share, the lower on a
    tie), then just below one that can be flown under."""
    z_mid = float(np.clip(cost.h_mid, cost.h_min, cost.h_max))
    out = [z_mid]
    tops, floors = list(cost.h_count_ref), list(cost.f_count_ref)
    if cost.prisms is not None:
        tops += list(cost.prism_count_ref[1])
        floors += list(cost.prism_count_ref[0])
    # a dict and sorted(), not np.unique: that imports numpy.ma, ~50 ms of every plan's start-up
    share: dict = {}  # count height -> how many volumes have it
    for h in tops:
        h = float(h)
        if z_mid < h < math.inf and h + margin <= cost.h_max:
            share[h] = share.get(h, 0) + 1
    over = sorted(share)
    if over:  # the lowest; then the most shared (a city's default building height), else the next
        out.append(over[0] + margin)
        if len(over) > 1:
            out.append(max(over[1:], key=lambda h: (share[h], -h)) + margin)
    under = np.array(sorted({float(f) for f in floors if -math.inf < f < z_mid}, reverse=True)) - margin
    for z in under:
        if z >= cost.h_min:
            out.append(float(z))
            break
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


def _inflations(world, r_in, eps: np.ndarray, C: float) -> dict:
    """Margins (per circle) added to the collision radius for the candidate routes.

    ``tight``: ``eps`` everywhere (the shortest routes, in the danger band); ``clear``: up
    to the danger band ``C + eps``, but never more than half the gap to a neighbouring
    obstacle or the whole gap to the map's edge, so that narrow passages stay open; ``half``:
    half of ``clear``'s extra margin; ``outer``: ``C + eps`` everywhere (a route that then cuts
    another obstacle turns around it too). A polygon's corners take the polygon's margins.
    """
    from swarmpath.routes.world import gaps

    K = r_in.size
    room = np.full(K, C) + eps
    solid = world.kind != 2
    if K:
        g_c, g_q = gaps(world.centres[solid], r_in[solid], world.kind[solid], world.prisms)
        gap = np.full(K, np.inf)
        gap[solid] = g_c
        corner = np.flatnonzero(world.kind == 1)
        if corner.size:
            gap[corner] = g_q[world.poly_of[corner]]
        room = np.minimum(room, 0.5 * gap - eps)
        sides = np.column_stack((world.centres - world.lo, world.hi - world.centres)) - r_in[:, None]
        wall = np.where(sides > 0.0, sides, np.inf).min(axis=1)  # the nearest edge it does not cross
        room = np.minimum(room, np.where(np.isfinite(wall), wall - eps, np.inf))
        if corner.size:  # one margin per polygon: its tightest corner's
            per_q = np.full(world.Q, np.inf)
            np.minimum.at(per_q, world.poly_of[corner], room[corner])
            room[corner] = per_q[world.poly_of[corner]]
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




# --------------------------------------------------------------------------- seeding


def seed_routes(cost, classes: int = 4, slack: float = 1.5, limit: "int | None" = None) -> RouteSet:
    """Candidate paths for ``cost`` (a :class:`~swarmpath.cost.PathCost`), no cost evaluated.

    ``classes``: how many homotopy classes to keep (the shortest first); ``slack``: classes
    longer than ``slack`` times the shortest route are not searched. Each class gives
    candidates at the inflations of :func:`_inflations`, the waypoint placements of
    :func:`~swarmpath.routes.waypoints.polyline` and the altitude profiles of
    :func:`~swarmpath.routes.waypoints.altitudes`; when the scenario has radars, the routes
    around them (:func:`_radar_discs`) are candidates too, from the same graph. ``limit``:
    stop once that many candidates are found (the first ``limit`` are those of the full set:
    the candidates come in a fixed order and a later one never removes an earlier one).
    """
    from swarmpath.routes.tangents import edges_entering

    n = cost.n
    start2, goal2 = cost.start[:2], cost.goal[:2]
    eps0 = _margin(cost)
    paths, cls, labels, routes, cruise = [], [], [], [], []
    class_ids: dict = {}
    enough = False
    for z_c in _cruise_altitudes(cost, margin=1.0):
        if enough:
            break
        lay = _route_layer(cost, z_c, eps0)
        world, r_in, eps_k, refs, graph, climb = lay.world, lay.r_in, lay.eps, lay.refs, lay.graph, lay.climb
        n_route = n - climb[0] - climb[1]
        radar_idx = np.flatnonzero(world.kind == 2)
        radar_ref = np.zeros(refs.shape[0], dtype=bool)
        n_circ_refs = int((world.kind != 1).sum())
        radar_ref[n_circ_refs - radar_idx.size:n_circ_refs] = True
        inflations = None
        corner = np.flatnonzero(world.kind == 1)
        for around_radars in ((False, True) if radar_idx.size else (False,)):
            if limit is not None and len(paths) >= limit and len(_clear_distinct(cost, paths)) >= limit:
                enough = True
                break
            if around_radars:
                forbid = edges_entering(graph, radar_idx)
                w_var = _with_radars(world)
            else:
                forbid = _radar_edges(lay)
                w_var = world
            eligible = None if around_radars else ~radar_ref
            found = route_classes(graph, classes, slack, start2, goal2, forbid, eligible, key=around_radars)
            weights = _threat_weights(cost, lay) if found and lay.sparse and classes > 1 and THREAT_CLASSES else None
            if weights is not None:  # the routes the threat's estimate ranks first, when new
                # (a new route can have a length-ranked one's signature: the signature holds only
                # the MAX_BETWEEN obstacles nearest the shortest route; it is then a class of its own)
                seen = {tuple(p) for _, p, _ in found}
                by_length = len(found)
                found += [f for f in route_classes(graph, THREAT_CLASSES, slack, start2, goal2, forbid, eligible,
                                                   key=around_radars, edge_w=weights) if tuple(f[1]) not in seen]
            if found and inflations is None:
                inflations = _inflations(world, r_in, eps_k, cost.C)
            tag = " around radars" if around_radars else ""
            for rank, (length, path, sig) in enumerate(found):
                contacts = contacts_of(graph, path)
                ranked = "threat" if weights is not None and rank >= by_length else "length"
                cid = class_ids.setdefault((round(z_c, 6), around_radars, sig, ranked), len(class_ids))
                for label, margin in inflations.items():
                    margin = margin.copy()
                    margin[radar_idx] = eps_k[radar_idx]  # radars: just around
                    clear_q = None
                    if world.Q and label != "outer":
                        clear_q = np.full(world.Q, cost.D) + 0.0
                        clear_q[world.poly_of[corner]] = cost.D + margin[corner]
                    # a leg cutting another obstacle's margin turns around it too; for 'outer'
                    # only a leg cutting its collision distance does (the danger band is soft)
                    route = taut_clear(start2, goal2, contacts, world.centres, r_in + margin, w_var, sig,
                                       clear=r_in + eps_k if label == "outer" else None,
                                       clear_polys=clear_q)
                    pieces = []
                    if route is not None and n_route >= 1:
                        for strategy in ("arcs", "legs", "ends", "stack", "stack start", "stack goal"):
                            xy = polyline(route, n_route, strategy)
                            if xy is not None:
                                pieces.append((strategy, xy))
                    if not pieces and label == "tight" and n_route >= 1:
                        # the graph's route itself, not tightened (clear where the graph is)
                        route = route_of_graph(graph, path, sig)
                        for strategy in ("arcs", "legs"):
                            xy = polyline(route, n_route, strategy)
                            if xy is not None:
                                pieces.append((f"graph {strategy}", xy))
                    if not pieces and label == "tight" and n_route >= 1:  # more turns than waypoints
                        pieces.append(("graph", resample(_route_polyline(graph, path), n_route)))
                    for strategy, xy in pieces:
                        xy = np.vstack([start2[None]] * climb[0] + [xy] + [goal2[None]] * climb[1])
                        p = np.empty((n + 2, 3))
                        p[0], p[-1] = cost.start, cost.goal
                        p[1:-1, :2] = xy
                        p[1:-1, 2] = z_c
                        paths.append(_over_terrain(cost, p))
                        cls.append(cid)
                        labels.append(f"class {cid} z {z_c:g}{tag} {label} {strategy} flat")
                        routes.append(route)
                        cruise.append(z_c)
    if paths:  # a waypoint placement can cut a corner into an obstacle: keep the clear ones, once
        keep = _clear_distinct(cost, paths)[:limit]
        paths, cls, labels, routes, cruise = ([v[i] for i in keep] for v in (paths, cls, labels, routes, cruise))
    if not paths:  # no route at any cruise altitude: is there one at all?
        return RouteSet(np.zeros((0, n + 2, 3)), np.zeros(0, int), (), (), route_exists(cost))
    return RouteSet(np.stack(paths), np.asarray(cls), tuple(labels), tuple(routes), True, np.asarray(cruise))


THREAT_CLASSES = 1
"""Homotopy classes ranked by length plus the threat's estimate (:func:`_threat_weights`), seeded
beside the ``classes`` shortest ones (the same classes are not seeded twice), with many obstacles
(more than FULL_PAIRS circles: there the shortest classes are a few of very many of about the same
length, and the shortest can hug many obstacles)."""


def _threat_weights(cost, lay) -> "np.ndarray | None":
    """Per edge of the layer's graph, its length plus ``w2 / w1`` times its threat as one segment
    of a path (docs/model.md §2.3): over the cylinders that count at the cruise altitude,
    ``r_out - max(d, r_in)`` within the danger band, over the footprints ``D + C - max(d, D)``;
    ``d`` the exact distance from the axis (footprint) to the edge. A tangent's own circles are
    in its band (the graph's circles are just outside ``r_in``); an arc weighs its length (the
    tangents that touch its circle count that obstacle). So a route's weight is the cost's own
    trade-off between length and threat, for a path whose segments are the route's tangents.
    None when the cost gives the length or the threat no weight."""
    w1, w2 = float(cost.weights[0]), float(cost.weights[1])
    if not (w1 > 0.0 and w2 > 0.0):
        return None
    if lay.threat_w is not None:
        return lay.threat_w
    g, world = lay.graph, lay.world
    seg = np.flatnonzero(~g.arc)
    a, b = g.nodes[g.edge_i[seg]], g.nodes[g.edge_j[seg]]
    threat = np.zeros(seg.size)
    # every pair within the danger band: the boxes grown to reach meet the edge's box (those of
    # the polygons that the edge's line misses have d > D + C and add nothing)
    si, ci, sq, qi = world.pairs(a, b, wide=True, boxes=True)
    cmask, qmask = world.masks["inner"]
    keep = cmask[ci] & (world.kind[ci] == 0)
    si, ci = si[keep], ci[keep]
    if si.size:
        ax, ay = a[si, 0], a[si, 1]
        ex, ey = b[si, 0] - ax, b[si, 1] - ay
        px, py = world.centres[ci, 0] - ax, world.centres[ci, 1] - ay
        den = ex * ex + ey * ey
        t = np.clip((px * ex + py * ey) / np.where(den > 0.0, den, 1.0), 0.0, 1.0)
        d = np.hypot(px - t * ex, py - t * ey)
        r_in = lay.r_in[ci]
        threat += np.bincount(si, np.maximum(r_in + cost.C - np.maximum(d, r_in), 0.0), minlength=seg.size)
    if sq.size:
        keep = qmask[qi]
        sq, qi = sq[keep], qi[keep]
        d, _ = world.prisms.distance(a, b, sq, qi)
        threat += np.bincount(sq, np.maximum(cost.D + cost.C - np.maximum(d, cost.D), 0.0), minlength=seg.size)
    out = g.edge_w.copy()
    out[seg] += (w2 / w1) * threat
    lay.threat_w = out
    return out


def _margin(cost) -> float:
    """The seeding's margin outside the collision distance (m): 0.5 m plus 0.1 % of the largest
    cylinder's, never more than 45 % of a gap (:func:`~swarmpath.routes.world.margins`)."""
    return 0.5 + 1e-3 * float(np.max(cost.r_in, initial=0.0))


@dataclass
class _Layer:
    """What the seeding builds for one cruise altitude: the obstacles, the tangent graph."""

    world: object
    r_in: np.ndarray
    eps: np.ndarray
    refs: np.ndarray
    graph: object
    sparse: bool
    climb: tuple  # (1 when the route climbs straight up at the start, the same at the goal)
    threat_w: object = None  # the edges' length + threat weights (_threat_weights), once computed


_LAYERS: dict = {}  # the last few layers built: plan() may seed twice (for the number of waypoints)


def _route_layer(cost, z_c: float, eps0: float) -> _Layer:
    """The layer of cruise altitude ``z_c`` the seeding uses: :func:`_layer`, and when its
    graph has no route because the legs from the start or to the goal, which climb or descend,
    are blocked (a zone whose floor is below the start's altitude, say), the layer whose route
    climbs straight up first."""
    from swarmpath.routes.tangents import shortest_path

    lay = _layer(cost, z_c, eps0)
    off = abs(cost.start[2] - z_c) > 1e-6 or abs(cost.goal[2] - z_c) > 1e-6
    if not lay.sparse and off and shortest_path(lay.graph, 0, 1, _radar_edges(lay))[1] is None:
        lay = _layer(cost, z_c, eps0, climb=True)
    return lay


def _layer(cost, z_c: float, eps0: float, climb: bool = False) -> _Layer:
    """The :class:`_Layer` of cruise altitude ``z_c`` for ``cost``'s mission (kept for the next
    seeding of the same scenario and mission: the number of waypoints does not change it).
    ``climb``: the route climbs (descends) straight up at the start (goal) to ``z_c``, as it
    always does with many obstacles."""
    from swarmpath.routes.tangents import FULL_PAIRS, build_graph, complete_graph

    key = (id(cost.scenario), cost.start.tobytes(), cost.goal.tobytes(), float(z_c), float(eps0), climb)
    hit = _LAYERS.get(key)
    if hit is not None and hit[0] is cost.scenario:
        return hit[1]
    radar_c, radar_r = _radar_discs(cost, z_c, eps0)
    masks = _layer_masks(cost, z_c)
    sparse = _circle_count(cost, masks) + radar_r.size > FULL_PAIRS
    # With many obstacles the routes climb (descend) straight up at the start (goal) to the
    # cruise altitude: only the volumes that count there are obstacles, and the graph has no
    # circles for the low ones around the start that only a climbing leg meets.
    climb = sparse or climb
    climb = (int(climb and abs(cost.start[2] - z_c) > 1e-6), int(climb and abs(cost.goal[2] - z_c) > 1e-6))
    if any(climb):
        masks = tuple((m[0], m[0], m[0]) for m in masks)
    if sparse and not radar_r.size:
        # the obstacles of this altitude are the same for every mission of the scenario: one
        # world and one graph (without starts and goals) serve them all
        world, r_in, eps_k, refs, base = _shared_base(cost, z_c, eps0, masks)
        graph = complete_graph(base, cost.start[:2], cost.goal[:2], refs)
    else:
        world, r_in, eps_k, _, poly = _world(cost, masks, eps0, (radar_c, radar_r))
        refs = _refs(cost, world, poly)
        graph = build_graph(cost.start[:2], cost.goal[:2], world, refs)
    layer = _Layer(world, r_in, eps_k, refs, graph, sparse, climb)
    while len(_LAYERS) >= 8:
        _LAYERS.pop(next(iter(_LAYERS)))
    _LAYERS[key] = (cost.scenario, layer)
    return layer


_BASES: dict = {}  # the last few shared worlds and graphs (one per scenario and cruise altitude)


def _shared_base(cost, z_c: float, eps0: float, masks):
    """The world of cruise altitude ``z_c`` with every mission's start and goal kept clear of
    the margins, and its mission-independent graph: (world, r_in, eps, refs, base graph)."""
    from swarmpath.routes.tangents import build_base

    s = cost.scenario
    key = (id(s), float(z_c), float(eps0))
    hit = _BASES.get(key)
    if hit is not None and hit[0] is s:
        return hit[1]
    points = np.array([p[:2] for m in s.missions for p in (m.start, m.goal)], dtype=float)
    world, r_in, eps_k, _, poly = _world(cost, masks, eps0, points=points)
    refs = _refs(cost, world, poly)
    out = (world, r_in, eps_k, refs, build_base(world))
    while len(_BASES) >= 4:
        _BASES.pop(next(iter(_BASES)))
    _BASES[key] = (s, out)
    return out


def waypoints_needed(cost) -> int:
    """The fewest free waypoints that can follow the shortest route of ``cost``'s mission at the
    first cruise altitude: one per turn of the taut route (a piece of at most 180 degrees per
    arc) and one for each straight climb or descent; 0 when there is no route."""
    from swarmpath.routes.waypoints import _allocate

    z_c = _cruise_altitudes(cost, margin=1.0)[0]
    lay = _route_layer(cost, z_c, _margin(cost))
    found = route_classes(lay.graph, 1, 1.5, cost.start[:2], cost.goal[:2],
                          _radar_edges(lay), key=False)
    if not found:
        return 0
    contacts = contacts_of(lay.graph, found[0][1])
    route = taut_clear(cost.start[:2], cost.goal[:2], contacts, lay.world.centres, lay.r_in + lay.eps, lay.world)
    if route is None:  # the seeding falls back on the graph's own route
        route = route_of_graph(lay.graph, found[0][1])
    pieces = _allocate([a[4] for a in route.arcs], 10**9, math.pi - 1e-3)
    return int(sum(pieces)) + sum(lay.climb)


def _radar_edges(lay) -> np.ndarray:
    """The edges of the layer's graph that touch a radar's circle (left out of the routes
    through the radars)."""
    radar_idx = np.flatnonzero(lay.world.kind == 2)
    on_radar = np.isin(lay.graph.owner, radar_idx)
    return on_radar[lay.graph.edge_i] | on_radar[lay.graph.edge_j]


def _circle_count(cost, masks) -> int:
    """How many circles the world of these masks has: cylinders and polygon corners."""
    (ci, cs, cg), (qi, qs, qg) = masks
    n = int((ci | cs | cg).sum())
    if cost.prisms is not None:
        q = np.flatnonzero(qi | qs | qg)
        n += sum(cost.prisms.prisms[k].convex_vertices.shape[0] for k in q.tolist())
    return n


def _route_polyline(graph, path) -> np.ndarray:
    """The points of a route of the tangent graph (its arcs sampled)."""
    pts = [graph.nodes[path[0]][None]]
    for u, v in zip(path[:-1], path[1:]):
        # the edge between consecutive nodes: a segment, or an arc of their circle
        pts.append(graph.nodes[v][None])
        if graph.owner[u] >= 0 and graph.owner[u] == graph.owner[v]:
            k = graph.owner[u]
            c, r = graph.centres[k], graph.radii[k]
            a0 = math.atan2(graph.nodes[u][1] - c[1], graph.nodes[u][0] - c[0])
            a1 = math.atan2(graph.nodes[v][1] - c[1], graph.nodes[v][0] - c[0])
            sweep = (a1 - a0 + math.pi) % (2.0 * math.pi) - math.pi  # the shorter way round
            m = max(2, int(math.ceil(abs(sweep) / (math.pi / 16))) + 1)
            ang = a0 + np.linspace(0.0, sweep, m)[1:]
            pts[-1] = c + r * np.column_stack((np.cos(ang), np.sin(ang)))
    return np.vstack(pts)


def _clear_distinct(cost, paths) -> list:
    """Indices of the paths that are collision-free, inside the map and not equal to an
    earlier one."""
    P = np.stack(paths)
    lo, hi = _box(cost)
    tol = 1e-9 * max(1.0, float(np.abs(lo).max()), float(np.abs(hi).max()))
    inside = np.all((P[:, 1:-1, :2] >= lo - tol) & (P[:, 1:-1, :2] <= hi + tol), axis=(1, 2))
    clear = inside & ~_collides(cost, P)
    seen, keep = set(), []
    for i, p in enumerate(paths):
        key = np.round(p, 6).tobytes()
        if clear[i] and key not in seen:
            seen.add(key)
            keep.append(i)
    return keep


def altitude_variants(cost, routes: RouteSet, which) -> RouteSet:
    """The altitude profiles of :func:`~swarmpath.routes.waypoints.altitudes` other than
    ``flat`` for the candidates ``which`` (indices into ``routes``), collision-free ones only:
    a RouteSet of them."""
    paths, cls, labels, out_routes, cruise = [], [], [], [], []
    for i in which:
        p0, z_c = routes.paths[i], float(routes.cruise[i])
        for profile, z in altitudes(cost, p0[1:-1, :2], z_c)[1:]:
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
    """Per path (C, M, 3): does a segment come within ``r_in`` of a cylinder or within ``D`` of
    a polygon footprint that counts for it (its lowest point below the count height, its
    highest above the count floor)? Exact distances, no cost evaluated."""
    C, M = paths.shape[:2]
    out = np.zeros(C, dtype=bool)
    a, b = paths[:, :-1], paths[:, 1:]
    low = np.minimum(a[..., 2], b[..., 2])
    high = np.maximum(a[..., 2], b[..., 2])
    K = cost.r_in.size
    if K:
        step = max(1, 2_000_000 // max(1, (M - 1) * K))
        for i in range(0, C, step):
            sl = slice(i, i + step)
            d = segment_centre_distance(a[sl, :, :2].reshape(-1, 2), b[sl, :, :2].reshape(-1, 2), cost.cyl_xy)
            d = d.reshape(-1, M - 1, K)
            counts = (low[sl, :, None] < cost.h_count_ref) & (high[sl, :, None] > cost.f_count_ref)
            out[sl] |= np.any(counts & (d <= cost.r_in), axis=(1, 2))
    ps = cost.prisms
    if ps is not None:
        lo_q, hi_q = cost.prism_count_ref
        a2, b2 = a[..., :2].reshape(-1, 2), b[..., :2].reshape(-1, 2)
        seg, q = ps.pairs(a2, b2, low.reshape(-1), high.reshape(-1), reach=ps.r_in, z_lo=lo_q, z_hi=hi_q)
        d, _ = ps.distance(a2, b2, seg, q)
        out[seg[d <= ps.r_in] // (M - 1)] = True
    return out


def route_exists(cost) -> bool:
    """Whether start and goal are connected around the volumes that cannot be flown over or
    under (their count heights cover the whole band, docs/model.md §8.1); exact.

    A start (goal) within ``r_in`` of a cylinder's axis (``D`` of a footprint) that counts at
    its own altitude has no route at all: every segment from it comes that close at its lowest
    point. Otherwise the tangent graph of the blocking volumes, without margins, decides; with
    many volumes, where the graph's neighbour pairs could miss a passage, a route it does not
    find is looked for in the free space itself (the volumes as polygons at most 1 cm inside
    their outlines, so "no route" is never said of a passage wider than that).
    """
    from swarmpath.routes.tangents import FULL_PAIRS, build_graph, shortest_path

    for p in (cost.start, cost.goal):
        d = np.hypot(cost.cyl_xy[:, 0] - p[0], cost.cyl_xy[:, 1] - p[1])
        if np.any((d <= cost.r_in) & (cost.h_count_ref > p[2]) & (cost.f_count_ref < p[2])):
            return False
        if cost.prisms is not None:
            ps = cost.prisms
            lo_q, hi_q = cost.prism_count_ref
            q = np.flatnonzero((hi_q > p[2]) & (lo_q < p[2]))
            if q.size:
                pp = np.tile(p[:2], (q.size, 1))
                d, _ = ps.distance(pp, pp, np.arange(q.size), q)
                if np.any(d <= ps.r_in):
                    return False
    blocking_c = (cost.h_count_ref > cost.h_max) & (cost.f_count_ref < cost.h_min)
    if cost.prisms is not None:
        lo_q, hi_q = cost.prism_count_ref
        blocking_q = (hi_q > cost.h_max) & (lo_q < cost.h_min)
    else:
        blocking_q = np.zeros(0, bool)
    world, _, _, cyl, poly = _world(cost, ((blocking_c,) * 3, (blocking_q,) * 3), 0.0, exact=True)
    graph = build_graph(cost.start[:2], cost.goal[:2], world, np.zeros((0, 2)))
    if shortest_path(graph, 0, 1)[1] is not None:
        return True
    if world.K <= FULL_PAIRS:
        return False  # every pair of circles has its tangents: the graph is the free space's
    return _connected_free_space(cost, cyl, poly)


def _connected_free_space(cost, cyl, poly) -> bool:
    """Start and goal in one piece of the map minus the blocking volumes (shapely): each disc
    as a polygon inscribed in it within 1 cm, each footprint grown by ``D`` the same way."""
    import shapely

    lo, hi = _box(cost)
    parts = []
    tol = 0.01
    for k in cyl.tolist():
        r = float(cost.r_in[k])
        quarter = max(2, int(math.ceil((math.pi / 2) / math.acos(max(-1.0, 1.0 - tol / r)))))
        parts.append(shapely.Point(cost.cyl_xy[k]).buffer(r, quad_segs=quarter))
    for q in poly.tolist():
        D = cost.D
        quarter = max(2, int(math.ceil((math.pi / 2) / math.acos(max(-1.0, 1.0 - tol / D)))))
        parts.append(cost.prisms.prisms[q].shapely().buffer(D, quad_segs=quarter))
    free = shapely.box(lo[0], lo[1], hi[0], hi[1]).difference(shapely.union_all(parts))
    s, g = shapely.Point(cost.start[:2]), shapely.Point(cost.goal[:2])
    for piece in getattr(free, "geoms", [free]):
        if piece.distance(s) <= 1e-9 and piece.distance(g) <= 1e-9:
            return True
    return False

