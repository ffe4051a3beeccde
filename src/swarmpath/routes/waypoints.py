"""Waypoints for a taut route: ``n`` free 2D points whose polyline stays outside every circle
of the route (docs/model.md §8.1, step 5), and the altitude profiles they are flown at."""

from __future__ import annotations

import heapq
import math

import numpy as np

from swarmpath.routes.taut import Route

__all__ = ["polyline", "altitudes", "resample"]

_TOL = 1e-9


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


def polyline(route: Route, n: int, strategy: str) -> "np.ndarray | None":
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


def resample(poly: np.ndarray, n: int) -> np.ndarray:
    """``n`` points by arc length along a polyline (its end points excluded): (n, 2)."""
    seg = np.diff(poly, axis=0)
    cum = np.concatenate(([0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))))
    s = cum[-1] * np.arange(1, n + 1) / (n + 1)
    return np.column_stack([np.interp(s, cum, poly[:, i]) for i in range(2)])


def altitudes(cost, xy: np.ndarray, z_c: float) -> list:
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

