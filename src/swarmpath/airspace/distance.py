"""Distances from points to polygon volumes, and polygon-disc areas, vectorised over many prisms.

:class:`PackedPrisms` holds the footprints of some :class:`~swarmpath.airspace.volumes.Prism`
volumes as one array of edges (the edges of prism ``n`` are rows ``start[n]:start[n + 1]``),
with each prism's bounding box and its vertical extent ``[floor, ceiling]`` in one frame (the
caller's: the flight simulation uses ENU z, :meth:`Scenario.vertical_extent`). Every query is
one array expression over points and edges (no loop over points or prisms):

* :meth:`PackedPrisms.footprint_distance`: horizontal distance from points to each footprint,
  0 inside (even-odd over every ring, as :meth:`Prism.contains`);
* :meth:`PackedPrisms.distance`: the Euclidean distance from points to each prism as a solid,
  ``sqrt(h^2 + g^2)`` with ``h`` the footprint distance and ``g`` the vertical gap to
  ``[floor, ceiling]`` (0 within it): inside the solid 0, beside it ``h``, above its roof or
  under its floor the distance to the roof's or floor's polygon;
* :meth:`PackedPrisms.paired_distance`: the same for rows of points, each row against one
  prism of its own (what a local planner needs after pairing rollouts with nearby prisms);
* :meth:`PackedPrisms.disc_area`: the exact area of each footprint inside a disc.

The disc area is the classic exact method: the signed area of ``disc ∩ triangle(centre, a, b)``
summed over every edge ``ab``. Each edge is cut where it crosses the circle; a piece inside the
circle adds its triangle with the centre, ``cross(P, Q) / 2``, a piece outside adds the circular
sector it subtends, ``r^2 angle(P, Q) / 2`` (angle signed, ``atan2(cross, dot)``). Exteriors are
counter-clockwise and holes clockwise (as :class:`Prism` stores them), so a hole's edges
subtract its part of the disc.

numpy only (no shapely): the flight simulation imports this module.
"""

from __future__ import annotations

import numpy as np

__all__ = ["PackedPrisms", "edge_disc_areas", "index_ranges"]


def edge_disc_areas(edges, cx: float, cy: float, r: float) -> np.ndarray:
    """Signed area of ``disc(centre, r) ∩ triangle(centre, a, b)`` for every edge ``ab`` (E,).

    ``edges (E, 4)``: x0, y0, x1, y1. Positive for an edge seen counter-clockwise from the
    centre. Summed over the closed rings of a polygon whose exteriors are counter-clockwise and
    holes clockwise, it is the area of the polygon inside the disc.
    """
    e = np.asarray(edges, dtype=float).reshape(-1, 4)
    ax, ay = e[:, 0] - cx, e[:, 1] - cy
    bx, by = e[:, 2] - cx, e[:, 3] - cy
    dx, dy = bx - ax, by - ay
    # |A + t d|^2 = r^2: a t^2 + 2 b t + c = 0 (b halved)
    a = dx * dx + dy * dy
    b = ax * dx + ay * dy
    c = ax * ax + ay * ay - r * r
    disc = b * b - a * c
    hit = (disc > 0.0) & (a > 0.0)
    sq = np.sqrt(np.where(hit, disc, 0.0))
    aa = np.where(hit, a, 1.0)
    # no crossing: t1 = t2 = 1, so the whole edge is the first (outside) piece
    t1 = np.where(hit, np.clip((-b - sq) / aa, 0.0, 1.0), 1.0)
    t2 = np.where(hit, np.clip((-b + sq) / aa, 0.0, 1.0), 1.0)
    p1x, p1y = ax + t1 * dx, ay + t1 * dy
    p2x, p2y = ax + t2 * dx, ay + t2 * dy

    def sector(px, py, qx, qy):  # outside the circle: the sector the piece subtends
        return 0.5 * r * r * np.arctan2(px * qy - py * qx, px * qx + py * qy)

    inner = 0.5 * (p1x * p2y - p1y * p2x)  # inside the circle: the triangle with the centre
    return sector(ax, ay, p1x, p1y) + inner + sector(p2x, p2y, bx, by)


class PackedPrisms:
    """Prism footprints packed for vectorised queries (see the module's docstring).

    ``prisms``: Prism volumes; ``extents``: per prism ``(floor, ceiling)`` in the frame the
    queries' z uses (default each prism's own ``floor`` and ``ceiling``); ``labels``: a name per
    prism for messages (default ``""``).
    """

    def __init__(self, prisms=(), extents=None, labels=None) -> None:
        prisms = tuple(prisms)
        n = len(prisms)
        if extents is None:
            extents = [(p.floor, p.ceiling) for p in prisms]
        ext = np.asarray(extents, dtype=float).reshape(n, 2)
        edges = [p.edges for p in prisms]
        counts = np.array([len(e) for e in edges], dtype=np.intp)
        self._set(
            np.vstack(edges) if n else np.zeros((0, 4)),
            np.concatenate([[0], np.cumsum(counts)]).astype(np.intp),
            np.array([p.bbox for p in prisms], dtype=float).reshape(n, 4),
            ext[:, 0].copy(), ext[:, 1].copy(),
            np.array([p.area for p in prisms], dtype=float),
            tuple(labels) if labels is not None else ("",) * n,
        )

    def _set(self, edges, start, bbox, floor, ceiling, area, labels) -> None:
        self.edges = edges  # (E, 4)
        self.start = start  # (N + 1,)
        self.bbox = bbox  # (N, 4): x0, y0, x1, y1
        self.floor = floor  # (N,)
        self.ceiling = ceiling  # (N,)
        self.area = area  # (N,): footprint areas
        self.labels = labels
        x0, y0, x1, y1 = (edges[:, k] for k in range(4))
        self._x0, self._y0, self._y1 = x0, y0, y1
        self._ex, self._ey = x1 - x0, y1 - y0
        den = self._ex * self._ex + self._ey * self._ey
        self._inv = np.where(den > 0.0, 1.0 / np.where(den > 0.0, den, 1.0), 0.0)
        dy = y1 - y0
        self._slope = np.where(dy != 0.0, self._ex / np.where(dy != 0.0, dy, 1.0), 0.0)  # dx / dy
        # each edge's bounding box (x_lo, y_lo, x_hi, y_hi)
        self.edge_box = np.stack([np.minimum(x0, x1), np.minimum(y0, y1), np.maximum(x0, x1),
                                  np.maximum(y0, y1)], axis=-1).reshape(-1, 4)

    def __len__(self) -> int:
        return len(self.floor)

    @property
    def counts(self) -> np.ndarray:
        """Edges per prism (N,)."""
        return np.diff(self.start)

    def take(self, keep) -> "PackedPrisms":
        """The prisms selected by ``keep`` (a boolean mask or indices), in order."""
        idx = np.flatnonzero(keep) if np.asarray(keep).dtype == bool else np.asarray(keep, dtype=np.intp)
        counts = self.counts[idx]
        rows = index_ranges(self.start[idx], counts)
        out = PackedPrisms.__new__(PackedPrisms)
        out._set(self.edges[rows], np.concatenate([[0], np.cumsum(counts)]).astype(np.intp), self.bbox[idx],
                 self.floor[idx], self.ceiling[idx], self.area[idx], tuple(self.labels[i] for i in idx))
        return out

    # ------------------------------------------------------------------ lower bounds

    def box_distance(self, x, y, z=None) -> np.ndarray:
        """Distance from points to each prism's bounding box (extruded over ``[floor,
        ceiling]`` when ``z`` is given): a lower bound of :meth:`distance` (..., N)."""
        x = np.asarray(x, dtype=float)[..., None]
        y = np.asarray(y, dtype=float)[..., None]
        b = self.bbox
        gx = np.maximum(np.maximum(b[:, 0] - x, x - b[:, 2]), 0.0)
        gy = np.maximum(np.maximum(b[:, 1] - y, y - b[:, 3]), 0.0)
        if z is None:
            return np.sqrt(gx * gx + gy * gy)
        gz = self.vertical_gap(z)
        return np.sqrt(gx * gx + gy * gy + gz * gz)

    def vertical_gap(self, z) -> np.ndarray:
        """How far heights ``z`` are outside each prism's ``[floor, ceiling]`` (0 within) (..., N)."""
        z = np.asarray(z, dtype=float)[..., None]
        return np.maximum(np.maximum(self.floor - z, z - self.ceiling), 0.0)

    # ------------------------------------------------------------------ distances

    def footprint_distance(self, x, y) -> np.ndarray:
        """Horizontal distance from points ``(...)`` to each footprint, 0 inside (..., N)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        shape = np.broadcast(x, y).shape
        n = len(self)
        if n == 0:
            return np.zeros(shape + (0,))
        X = np.broadcast_to(x, shape).reshape(-1, 1)
        Y = np.broadcast_to(y, shape).reshape(-1, 1)
        every = slice(None)
        d2 = np.minimum.reduceat(self.edge_d2(X, Y, every), self.start[:-1], axis=1)  # (n_points, N)
        odd = (np.add.reduceat(self.edge_cross(X, Y, every).astype(np.intp), self.start[:-1], axis=1) % 2) == 1
        return np.where(odd, 0.0, np.sqrt(d2)).reshape(shape + (n,))

    def distance(self, x, y, z) -> np.ndarray:
        """Distance from points to each prism as a solid (0 inside) (..., N)."""
        h = self.footprint_distance(x, y)
        g = self.vertical_gap(np.broadcast_to(np.asarray(z, dtype=float), h.shape[:-1]))
        return np.sqrt(h * h + g * g)

    def paired_distance(self, x, y, z, which) -> np.ndarray:
        """Distance from rows of points to one prism per row: ``x, y, z (M, K)``, ``which (M,)``
        prism indices; returns ``(M, K)``, the distance of point ``[m, k]`` to the solid of
        prism ``which[m]`` (0 inside)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        z = np.asarray(z, dtype=float)
        which = np.asarray(which, dtype=np.intp)
        M = len(which)
        if M == 0:
            return np.zeros(x.shape)
        counts = self.counts[which]
        first = np.concatenate([[0], np.cumsum(counts)[:-1]])  # each row's first edge, in the expansion
        row = np.repeat(np.arange(M), counts)  # (Q,): the row of every (row, edge) pair
        edge = index_ranges(self.start[which], counts)  # (Q,): the edge of every pair
        X, Y, E = x[row], y[row], edge[:, None]  # (Q, K), (Q, K), (Q, 1)
        d2 = np.minimum.reduceat(self.edge_d2(X, Y, E), first, axis=0)
        odd = (np.add.reduceat(self.edge_cross(X, Y, E).astype(np.intp), first, axis=0) % 2) == 1
        h2 = np.where(odd, 0.0, d2)
        g = np.maximum(np.maximum(self.floor[which, None] - z, z - self.ceiling[which, None]), 0.0)
        return np.sqrt(h2 + g * g)

    def edge_d2(self, X, Y, edge) -> np.ndarray:
        """Squared distance from points ``X, Y`` to the edges ``edge`` (indices, or a slice for
        every edge), broadcast against each other."""
        x0, y0, ex, ey, inv = self._x0[edge], self._y0[edge], self._ex[edge], self._ey[edge], self._inv[edge]
        # in place where it can be: fewer temporaries of the points' size
        px = np.subtract(X, x0)
        py = np.subtract(Y, y0)
        t = px * ex
        t += py * ey
        t *= inv
        np.clip(t, 0.0, 1.0, out=t)  # the nearest point's parameter along the edge
        px -= t * ex
        py -= t * ey
        px *= px
        py *= py
        px += py
        return px

    def edge_cross(self, X, Y, edge) -> np.ndarray:
        """Whether the ray from each point towards +x crosses the edge (even-odd containment:
        a point is inside a footprint when it crosses an odd number of the footprint's edges)."""
        x0, y0, y1, slope = self._x0[edge], self._y0[edge], self._y1[edge], self._slope[edge]
        return ((y0 <= Y) != (y1 <= Y)) & (X - x0 < (Y - y0) * slope)  # X < x0 + (Y - y0) dx / dy

    # ------------------------------------------------------------------ areas

    def disc_area(self, cx: float, cy: float, r: float, z: "float | None" = None) -> np.ndarray:
        """Exact area of each footprint inside the disc of radius ``r`` around ``(cx, cy)`` (N,);
        with ``z``, 0 for the prisms whose ``[floor, ceiling]`` does not hold z (a horizontal
        cross-section at height z)."""
        n = len(self)
        out = np.zeros(n)
        if n == 0 or r <= 0.0:
            return out
        near = self.box_distance(cx, cy) < r
        if z is not None:
            near &= (self.floor <= z) & (z <= self.ceiling)
        if not near.any():
            return out
        idx = np.flatnonzero(near)
        b = self.bbox[idx]
        # a box inside the disc (its farthest corner within r): the whole footprint
        fx = np.maximum(np.abs(b[:, 0] - cx), np.abs(b[:, 2] - cx))
        fy = np.maximum(np.abs(b[:, 1] - cy), np.abs(b[:, 3] - cy))
        whole = fx * fx + fy * fy <= r * r
        out[idx[whole]] = self.area[idx[whole]]
        cut = idx[~whole]
        if cut.size:
            counts = self.counts[cut]
            rows = index_ranges(self.start[cut], counts)
            a = edge_disc_areas(self.edges[rows], cx, cy, r)
            first = np.concatenate([[0], np.cumsum(counts)[:-1]])
            out[cut] = np.maximum(np.add.reduceat(a, first), 0.0)
        return out


def index_ranges(starts, counts) -> np.ndarray:
    """``concatenate([arange(s, s + c) for s, c in zip(starts, counts)])``, without the loop."""
    starts = np.asarray(starts, dtype=np.intp)
    counts = np.asarray(counts, dtype=np.intp)
    total = int(counts.sum())
    if total == 0:
        return np.zeros(0, dtype=np.intp)
    first = np.cumsum(counts) - counts
    return np.repeat(starts - first, counts) + np.arange(total)
