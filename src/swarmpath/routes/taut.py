"""Taut routes: a sequence of contacts (circle, turning side) tightened into tangent legs and
arcs (docs/model.md §8.1, step 4).

A route of the tangent graph (:mod:`swarmpath.routes.tangents`) gives the circles it turns
around and on which side; :func:`taut_clear` makes the shortest route of that homotopy class
at a chosen inflation of the circles: exact tangents, then every obstacle a leg still cuts is
added as a contact on the side the leg passes it (a polygon: its corner the leg must turn
around), and a contact the route would turn around the wrong way is dropped, until no leg cuts
anything.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Route", "taut_clear", "contacts_of", "arc_ends"]

_TOL = 1e-9


def _cross(u, v) -> float:
    return u[0] * v[1] - u[1] * v[0]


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


def _tangent_xy(x1, y1, r1, s1, x2, y2, r2, s2):
    """:func:`_tangent` on plain floats, the same operations in the same order (so the same
    numbers): ((x, y) on circle 1, (x, y) on circle 2) or None."""
    dx, dy = x2 - x1, y2 - y1
    L = math.hypot(dx, dy)
    delta = s2 * r2 - s1 * r1
    if L <= _TOL or abs(delta) > L:
        return None
    a = math.atan2(dy, dx) - math.asin(delta / L)
    nx, ny = -math.sin(a), math.cos(a)
    k1, k2 = s1 * r1, s2 * r2
    return (x1 - k1 * nx, y1 - k1 * ny), (x2 - k2 * nx, y2 - k2 * ny)


def _taut(start, goal, contacts, centres, radii, signature=()):
    """Tighten a contact sequence into tangent legs and arcs; None if a tangent is impossible."""
    circles = ([(float(start[0]), float(start[1]), 0.0, 1)]
               + [(float(centres[k][0]), float(centres[k][1]), float(radii[k]), s) for k, s in contacts]
               + [(float(goal[0]), float(goal[1]), 0.0, 1)])
    legs = []
    for (x1, y1, r1, s1), (x2, y2, r2, s2) in zip(circles[:-1], circles[1:]):
        t = _tangent_xy(x1, y1, r1, s1, x2, y2, r2, s2)
        if t is None:
            return None
        legs.append(t)
    arcs = []
    total = sum(math.hypot(t2[0] - t1[0], t2[1] - t1[1]) for t1, t2 in legs)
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


def _wrong_way(start, goal, contacts, centres, radii) -> "int | None":
    """The first contact the tangents would wind the wrong way around (its arc sweeps more than
    1.5 pi: the route crosses itself there), or None."""
    circles = [(start, 0.0, 1)] + [(centres[k], radii[k], s) for k, s in contacts] + [(goal, 0.0, 1)]
    legs = []
    for (c1, r1, s1), (c2, r2, s2) in zip(circles[:-1], circles[1:]):
        t = _tangent(np.asarray(c1, float), r1, s1, np.asarray(c2, float), r2, s2)
        if t is None:
            return None
        legs.append(t)
    for i, (k, s) in enumerate(contacts):
        c = centres[k]
        t_in, t_out = legs[i][1], legs[i + 1][0]
        a_in = math.atan2(t_in[1] - c[1], t_in[0] - c[0])
        a_out = math.atan2(t_out[1] - c[1], t_out[0] - c[0])
        sweep = ((a_out - a_in) if s > 0 else (a_in - a_out)) % (2.0 * math.pi)
        if 1.5 * math.pi < sweep <= 2.0 * math.pi - 1e-9:
            return i
    return None


def taut_clear(start, goal, contacts, centres, radii, world, signature=(), clear=None, rounds=None,
               clear_polys=None):
    """:func:`_taut`, then every obstacle a tangent leg cuts is added as a contact, and the
    route tightened again, until no leg cuts anything (None when that fails).

    ``world``: the :class:`~swarmpath.routes.world.World` whose cylinders, radars (closer than
    ``clear``, default ``radii``, to a leg) and polygon bodies (closer than their clearance)
    the legs must keep clear of; only the obstacles that block cruise legs count. A circle is
    added on the side the leg passes its centre; a polygon by the corner the leg must turn
    around, on the side that needs the smaller detour. A contact the route would wind around
    the wrong way is dropped (a route of a sparse graph can touch a circle it need not, and one
    that meets a low obstacle only on its climb leaves it on a cruise leg that ignores it).
    ``clear_polys``: the polygons' clearances (default the world's).
    """
    clear = radii if clear is None else clear
    contacts = list(contacts)
    rounds = rounds if rounds is not None else 8 + 2 * len(contacts)
    for _ in range(rounds):
        route = _taut(start, goal, contacts, centres, radii, signature)
        if route is None:
            i = _wrong_way(start, goal, contacts, centres, radii)
            if i is None:
                return None
            del contacts[i]
            continue
        if radii.size == 0:
            return route
        pts = [tuple(route.start)] + [p for arc in route.arcs for p in arc_ends(arc)] + [tuple(route.goal)]
        a, b = np.array(pts[0::2], dtype=float), np.array(pts[1::2], dtype=float)  # the legs
        cut, circle, poly = world.worst_cuts(a, b, clear, clear_polys=clear_polys)
        leg = int(np.argmax(cut))
        if cut[leg] > 1e-9:
            k = int(circle[leg])
            if any(c == k for c, _ in contacts):
                return None  # the leg cuts a disc the route already turns around: no taut route
            s = 1 if _cross(b[leg] - a[leg], centres[k] - a[leg]) > 0.0 else -1
            contacts.insert(leg, (k, s))
            continue
        hit = np.flatnonzero(poly >= 0)
        if not hit.size:
            return route
        leg = int(hit[0])
        # a leg from or to a corner of the same polygon passes it on that contact's side
        ends = [contacts[i] for i in (leg - 1, leg) if 0 <= i < len(contacts)]
        side = next((s for k, s in ends if world.poly_of[k] == poly[leg]), None)
        corner = _corner_to_turn(world, int(poly[leg]), a[leg], b[leg], contacts, clear_polys, side)
        if corner is None:
            return None
        contacts.insert(leg, corner)
    return None


def _corner_to_turn(world, q: int, a: np.ndarray, b: np.ndarray, contacts, clear_polys=None, side=None):
    """The contact (corner circle, side) that takes the leg ``a``-``b`` around polygon ``q``:
    on ``side`` when given (+1: the polygon on the left), else on the side whose most
    intruding corner is nearer the leg's line; a corner the route already turns around is
    not taken again."""
    mine = np.flatnonzero(world.poly_of == q)
    taken = {k for k, _ in contacts}
    # a corner outside the map (a footprint cropped at the bounds' margin) is no way round
    inside = np.all((world.centres[mine] >= world.lo) & (world.centres[mine] <= world.hi), axis=1)
    mine = np.array([k for k, ok in zip(mine.tolist(), inside) if ok and k not in taken], dtype=int)
    if not mine.size:
        return None
    d = b - a
    L = float(np.hypot(*d))
    if L <= 0.0:
        return None
    v = world.centres[mine] - a
    off = (d[0] * v[:, 1] - d[1] * v[:, 0]) / L  # > 0: left of the leg
    along = (v @ d) / L
    clear = float((world.clear if clear_polys is None else clear_polys)[q])
    near = (along > -clear) & (along < L + clear)
    if not near.any():
        near = np.ones(mine.size, dtype=bool)
    need_left = clear - off[near].min()  # polygon on the left (turn around it counter-clockwise)
    need_right = clear + off[near].max()
    if side is None:
        side = 1 if need_left <= need_right else -1
    if side > 0:
        return int(mine[near][np.argmin(off[near])]), 1
    return int(mine[near][np.argmax(off[near])]), -1


def arc_ends(arc):
    c, r, s, a_in, sweep = arc
    a_out = a_in + s * sweep
    return ((c[0] + r * math.cos(a_in), c[1] + r * math.sin(a_in)),
            (c[0] + r * math.cos(a_out), c[1] + r * math.sin(a_out)))


def contacts_of(graph, path):
    """The (circle, side) sequence of a route of the tangent graph (node path).

    Consecutive tangent points of one circle are one contact; its side is +1 when the circle
    lies to the left of the route (the route turns left around it). A single tangent point
    the route passes without turning toward its circle is no contact.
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


def route_of_graph(graph, path, signature=()) -> Route:
    """A route of the tangent graph (node path) as it is, not tightened: its tangent segments
    as the legs and, per circle it goes round, the arcs it follows (entry angle, the sweep in
    its direction of travel). Clear of every obstacle where the graph is (a fallback for a
    contact sequence that cannot be tightened)."""
    nodes, owner, centres, radii = graph.nodes, graph.owner, graph.centres, graph.radii
    arc_ids = np.flatnonzero(graph.arc)
    lookup = {}
    for e in arc_ids.tolist():
        lookup[(int(graph.edge_i[e]), int(graph.edge_j[e]))] = float(graph.arc_sweep[e])
    contacts, arcs = [], []
    total = 0.0
    i = 1
    while i < len(path) - 1:
        k = int(owner[path[i]])
        j = i
        signed = 0.0
        while j + 1 < len(path) - 1 and int(owner[path[j + 1]]) == k:
            u, v = int(path[j]), int(path[j + 1])
            signed += lookup.get((u, v), 0.0) - lookup.get((v, u), 0.0)  # counter-clockwise positive
            j += 1
        c, r = centres[k], float(radii[k])
        first = nodes[path[i]]
        if signed != 0.0:
            s = 1 if signed > 0.0 else -1
        else:
            d_in = first - nodes[path[i - 1]]
            s = 1 if _cross(d_in, c - first) > 0.0 else -1
        a_in = math.atan2(first[1] - c[1], first[0] - c[0])
        contacts.append((k, s))
        arcs.append((np.asarray(c, float), r, s, a_in, abs(signed)))
        total += r * abs(signed)
        i = j + 1
    pts = nodes[path]
    total += sum(float(np.hypot(*(q - p))) for p, q, u, v in zip(pts[:-1], pts[1:], path[:-1], path[1:])
                 if not (owner[u] >= 0 and owner[u] == owner[v]))
    return Route(np.asarray(nodes[path[0]], float), np.asarray(nodes[path[-1]], float), tuple(contacts), tuple(arcs),
                 float(total), tuple(int(v) for v in signature))
