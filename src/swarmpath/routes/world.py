"""The obstacles of one cruise altitude in the plane, for the route seeding (docs/model.md §8.1).

At a cruise altitude every volume that counts becomes, in the horizontal plane:

* a **circle** of radius ``rho = r_in + eps`` for a cylinder (``r_in = D + R``) or a radar's
  cross-section, and for each convex corner of a polygon footprint a circle of radius
  ``D + eps`` around it (the rounded corners of the footprint grown by D: routes bend there);
* a **polygon body**: the footprint itself, which a segment must keep ``D + eps`` from.

``eps`` (per obstacle) is a margin that keeps the routes strictly outside the collision
distance; it is never more than 45 % of the gap to the nearest other obstacle, so that every
gap stays open however narrow, and never more than half the room around the start and goal.

:class:`World` answers, for many segments at once, whether each is blocked, with the exact
segment-circle and segment-footprint distances; with many obstacles a shapely STRtree over
their bounding boxes picks the pairs to test, so the work grows with the obstacles near each
segment, not with all of them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from swarmpath.airspace.segments import PrismSet

__all__ = ["World", "DENSE_LIMIT"]

DENSE_LIMIT = 48
"""With at most this many obstacles (circles + polygons) every segment is tested against every
obstacle (numpy, no shapely); above it, a spatial index picks the pairs."""

_TOL = 1e-9


def _unit(x: np.ndarray) -> np.ndarray:
    """``np.clip(x, 0, 1)`` without its Python-level dispatch (several microseconds a call, and
    the seeding makes thousands of small ones)."""
    return np.minimum(np.maximum(x, 0.0), 1.0)


def segment_point_distance(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Distance from each point ``c`` (N, 2) to the segment ``a``-``b`` (N, 2), pairwise (N,)."""
    ab = b - a
    den = np.einsum("ij,ij->i", ab, ab)
    den = np.where(den > 0.0, den, 1.0)
    t = _unit(np.einsum("ij,ij->i", c - a, ab) / den)
    d = c - a - t[:, None] * ab
    return np.sqrt(np.einsum("ij,ij->i", d, d))


@dataclass
class World:
    """Circles and polygon bodies that block segments, with the edge masks of the seeding.

    ``centres`` (K, 2), ``radii`` (K,): the circles (inflated: ``r_in + eps``); ``kind`` (K,):
    0 a cylinder, 1 a polygon corner, 2 a radar; ``poly_of`` (K,): the polygon a corner belongs
    to (-1 otherwise); ``prisms``: the polygon volumes (one PrismSet, r_in = their clearance
    is per polygon in ``clear``); ``masks``: for ``"inner"``, ``"start"`` and ``"goal"`` edges,
    which circles and which polygons block them (a low obstacle blocks the legs from a low
    start but not the cruise legs above it); ``lo``, ``hi``: the map's box.
    """

    centres: np.ndarray
    radii: np.ndarray
    kind: np.ndarray
    poly_of: np.ndarray
    prisms: "PrismSet | None"
    clear: np.ndarray
    masks: dict
    lo: np.ndarray
    hi: np.ndarray
    reach: "tuple[np.ndarray, np.ndarray] | None" = None  # the farthest any query looks: per circle, per polygon
    wedge: "np.ndarray | None" = None  # (K, 2) a corner circle's free directions: from angle, ccw span
    ring_of: "np.ndarray | None" = None  # (K,) a corner's ring in its polygon (-1: not a corner)
    block: "tuple[np.ndarray, np.ndarray] | None" = None  # the distances that block (default, and at most: radii, clear)
    _tree: object = field(default=None, repr=False)
    _reach_tree: object = field(default=None, repr=False)

    @property
    def K(self) -> int:
        return self.radii.size

    @property
    def Q(self) -> int:
        return 0 if self.prisms is None else len(self.prisms)

    @property
    def _solid(self) -> np.ndarray:
        return np.flatnonzero(self.kind != 1)

    @cached_property
    def dense(self) -> bool:
        return bool((self.kind != 1).sum() + self.Q <= DENSE_LIMIT)

    @cached_property
    def _solid_circles(self) -> dict:
        """Per edge class (``which``), the circles that are not polygon corners and block it."""
        return {k: np.flatnonzero(m[0] & (self.kind != 1)) for k, m in self.masks.items()}

    def _index(self, wide: bool = False):
        """An STRtree over the blocking obstacles' boxes: the circles that are not polygon
        corners (a corner's circle lies within its polygon's grown body), then the polygons;
        ``wide``: the boxes grown to ``reach`` (for the taut routes' wider inflations)."""
        if (self._reach_tree if wide else self._tree) is None:
            import shapely

            reach_c, reach_q = self.reach if (wide and self.reach is not None) else (self.radii, self.clear)
            c, r = self.centres[self._solid], np.maximum(reach_c, self.radii)[self._solid]
            boxes = [shapely.box(c[:, 0] - r, c[:, 1] - r, c[:, 0] + r, c[:, 1] + r)]
            if self.Q:
                bb, g = self.prisms.bbox, np.maximum(reach_q, self.clear)
                boxes.append(shapely.box(bb[:, 0] - g, bb[:, 1] - g, bb[:, 2] + g, bb[:, 3] + g))
            tree = shapely.STRtree(np.concatenate(boxes))
            if wide:
                self._reach_tree = tree
            else:
                self._tree = tree
        return self._reach_tree if wide else self._tree

    def pairs(self, a: np.ndarray, b: np.ndarray, wide: bool = False, boxes: bool = False
              ) -> "tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]":
        """Candidate (segment, circle) and (segment, polygon) pairs: every pair that can block
        (``wide``: every pair within ``reach``): those whose boxes the segment meets, or with
        ``boxes`` those whose boxes meet the segment's box (a superset, about a third more pairs
        on the dense maps, found about ten times faster: for callers that test each pair
        exactly and keep only the pairs within the boxes' reach)."""
        n = a.shape[0]
        if self.dense:
            solid = np.flatnonzero(self.kind != 1)
            si = np.repeat(np.arange(n), solid.size)
            ci = np.tile(solid, n)
            sq = np.repeat(np.arange(n), self.Q)
            qi = np.tile(np.arange(self.Q), n)
            return si, ci, sq, qi
        import shapely

        tree = self._index(wide)
        if boxes:
            seg, geom = tree.query(shapely.box(np.minimum(a[:, 0], b[:, 0]), np.minimum(a[:, 1], b[:, 1]),
                                               np.maximum(a[:, 0], b[:, 0]), np.maximum(a[:, 1], b[:, 1])))
        else:
            lines = shapely.linestrings(np.stack((a, b), axis=1))
            seg, geom = tree.query(lines, predicate="intersects")
        ns = self._solid.size
        circ = geom < ns
        sq, qi = seg[~circ], geom[~circ] - ns
        if boxes and sq.size:
            # a polygon's exact distance costs more than a circle's: keep the polygons whose box
            # the segment meets (a slab test, as the tree's predicate would)
            g = np.maximum(self.reach[1], self.clear) if (wide and self.reach is not None) else self.clear
            bb = self.prisms.bbox[qi]
            keep = _segment_meets_box(a[sq], b[sq], bb[:, 0] - g[qi], bb[:, 1] - g[qi], bb[:, 2] + g[qi], bb[:, 3] + g[qi])
            sq, qi = sq[keep], qi[keep]
        return seg[circ], self._solid[geom[circ]], sq, qi

    def blocked(self, a: np.ndarray, b: np.ndarray, which) -> np.ndarray:
        """Whether each segment ``a``-``b`` (N, 2) comes closer than a circle's radius to its
        centre or closer than ``clear`` to a polygon footprint, among the obstacles that block
        edges of class ``which`` (per segment: an array of ``"inner"`` / ``"start"`` /
        ``"goal"`` / ``"both"``, or one of them for all)."""
        n = a.shape[0]
        out = np.zeros(n, dtype=bool)
        if n == 0:
            return out
        if not isinstance(which, str):
            which = np.asarray(which)
            for k in ("inner", "start", "goal", "both"):
                sel = np.flatnonzero(which == k)
                if sel.size:
                    out[sel] = self.blocked(a[sel], b[sel], k)
            return out
        cmask, qmask = self.masks[which]
        r_block, q_block = self.block if self.block is not None else (self.radii, self.clear)
        # the blocking distances are at most the tree's boxes' (radii, clear): every hit is a
        # pair whose box the segment meets, so the cheaper superset (the boxes that meet the
        # segment's own box) finds the same hits
        si, ci, sq, qi = self.pairs(a, b, boxes=True)
        keep = cmask[ci]
        si, ci = si[keep], ci[keep]
        if si.size:
            d = segment_point_distance(a[si], b[si], self.centres[ci])
            hit = d < r_block[ci] * (1.0 - _TOL)
            out[si[hit]] = True
        if sq.size:
            keep = qmask[qi] & ~out[sq]
            sq, qi = sq[keep], qi[keep]
            if sq.size:
                d, _ = self.prisms.distance(a, b, sq, qi)
                hit = d < q_block[qi] * (1.0 - _TOL)
                out[sq[hit]] = True
        return out

    def worst_cuts(self, a: np.ndarray, b: np.ndarray, clear_circles: np.ndarray, which: str = "inner",
                   clear_polys: "np.ndarray | None" = None):
        """For each segment, the circle it cuts deepest, relative to ``clear_circles`` (its
        required distance), among the cylinders and radars; and for each segment, a polygon it
        comes closer to than ``clear``. Returns (cut (N,) relative depth, circle (N,) index,
        polygon (N,) index or -1)."""
        n = a.shape[0]
        cut = np.full(n, -np.inf)
        circle = np.full(n, -1)
        poly = np.full(n, -1)
        cmask, qmask = self.masks[which]
        if self.dense:
            # every segment against every circle: one (segments, circles) matrix, the deepest
            # cut per row (the first of equal ones, as the pairs' stable sort below has it)
            cs = self._solid_circles[which]
            if n and cs.size:
                ab = b - a
                den = ab[:, 0] * ab[:, 0] + ab[:, 1] * ab[:, 1]
                den = np.where(den > 0.0, den, 1.0)
                cx = self.centres[cs, 0][None, :] - a[:, 0][:, None]
                cy = self.centres[cs, 1][None, :] - a[:, 1][:, None]
                t = _unit((cx * ab[:, 0][:, None] + cy * ab[:, 1][:, None]) / den[:, None])
                dx = cx - t * ab[:, 0][:, None]
                dy = cy - t * ab[:, 1][:, None]
                d = np.sqrt(dx * dx + dy * dy)
                rel = (clear_circles[cs][None, :] - d) / clear_circles[cs][None, :]
                best = np.argmax(rel, axis=1)
                rows = np.arange(n)
                cut[:] = rel[rows, best]
                circle[:] = cs[best]
            if not self.Q:
                return cut, circle, poly
            sq = np.repeat(np.arange(n), self.Q)
            qi = np.tile(np.arange(self.Q), n)
        else:
            si, ci, sq, qi = self.pairs(a, b, wide=True)
            keep = cmask[ci]
            si, ci = si[keep], ci[keep]
            if si.size:
                d = segment_point_distance(a[si], b[si], self.centres[ci])
                rel = (clear_circles[ci] - d) / clear_circles[ci]
                order = np.lexsort((-rel, si))
                first = np.r_[True, si[order][1:] != si[order][:-1]]
                idx = order[first]
                cut[si[idx]] = rel[idx]
                circle[si[idx]] = ci[idx]
        keep = qmask[qi]
        sq, qi = sq[keep], qi[keep]
        if sq.size:
            g = self.clear if clear_polys is None else clear_polys
            d, _ = self.prisms.distance(a, b, sq, qi)
            hit = d < g[qi] * (1.0 - 1e-6)
            rel = np.where(hit, (g[qi] - d) / g[qi], -np.inf)
            order = np.lexsort((-rel, sq))
            first = np.r_[True, sq[order][1:] != sq[order][:-1]]
            idx = order[first]
            good = rel[idx] > -np.inf
            poly[sq[idx][good]] = qi[idx][good]
        return cut, circle, poly


def margins(centres, r_in, kind, poly_of, prisms, points, eps0: float, lo=None, hi=None
            ) -> "tuple[np.ndarray, np.ndarray]":
    """The margin ``eps`` of each circle and each polygon: at most ``eps0``, 45 % of the gap to
    the nearest other obstacle (circles and polygon bodies) and to the map's edge (``lo``,
    ``hi``), and half the room between the obstacle and each of ``points`` (N, 2: the start and
    the goal, or every mission's). Returns (eps per circle, eps per polygon)."""
    K = r_in.size
    Q = 0 if prisms is None else len(prisms)
    eps_c = np.full(K, float(eps0))
    eps_q = np.full(Q, float(eps0))
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if K:
        room = np.min(np.hypot(centres[:, None, 0] - pts[None, :, 0], centres[:, None, 1] - pts[None, :, 1]),
                      axis=1) - r_in
        eps_c = np.minimum(eps_c, np.maximum(0.5 * room, 0.0))
    if Q:
        q = np.tile(np.arange(Q), pts.shape[0])
        p = np.repeat(pts, Q, axis=0)
        room = prisms.distance(p, p, np.arange(q.size), q)[0].reshape(pts.shape[0], Q).min(axis=0)
        eps_q = np.minimum(eps_q, np.maximum(0.5 * (room - prisms.r_in), 0.0))
    gap_c, gap_q = gaps(centres, r_in, kind, prisms)
    if lo is not None:  # the passages between an obstacle and each edge of the map it does not cross
        if K:
            gap_c = np.minimum(gap_c, _edge_gaps(np.column_stack((centres - lo, hi - centres)) - r_in[:, None]))
        if Q:
            bb = prisms.bbox
            sides = np.column_stack((bb[:, 0] - lo[0], bb[:, 1] - lo[1], hi[0] - bb[:, 2], hi[1] - bb[:, 3]))
            gap_q = np.minimum(gap_q, _edge_gaps(sides - prisms.r_in))
    eps_c = np.minimum(eps_c, 0.45 * gap_c)
    eps_q = np.minimum(eps_q, 0.45 * gap_q)
    corner = np.flatnonzero(poly_of >= 0)
    if corner.size:  # a polygon's corners take its margin
        eps_c[corner] = eps_q[poly_of[corner]]
    return np.maximum(eps_c, 0.0), np.maximum(eps_q, 0.0)


def _edge_gaps(sides: np.ndarray) -> np.ndarray:
    """Per obstacle, the narrowest positive of its gaps to the map's edges (inf if none)."""
    return np.where(sides > 0.0, sides, np.inf).min(axis=1)


def gaps(centres, r_in, kind, prisms) -> "tuple[np.ndarray, np.ndarray]":
    """For each circle and each polygon, the free width between it and the nearest other
    obstacle it leaves a passage to (m; inf when none): between circles ``|c_i - c_j| - r_in_i
    - r_in_j``, between a circle and a footprint ``dist(c, footprint) - r_in - D``, between
    footprints ``dist - 2 D``; obstacles that overlap leave no passage and are not counted.
    Polygon corners' own circles are left out (the polygon stands for them)."""
    K = r_in.size
    Q = 0 if prisms is None else len(prisms)
    gap_c = np.full(K, np.inf)
    gap_q = np.full(Q, np.inf)
    solid = np.flatnonzero(kind != 1)
    c, r = centres[solid], r_in[solid]
    if solid.size > 1:
        if solid.size <= 400:
            g = np.hypot(c[:, None, 0] - c[None, :, 0], c[:, None, 1] - c[None, :, 1]) - r[:, None] - r[None, :]
            np.fill_diagonal(g, np.inf)
            gap_c[solid] = np.where(g > 0.0, g, np.inf).min(axis=1)
        else:
            import shapely

            pts = shapely.points(c)
            tree = shapely.STRtree(pts)
            _, dist = tree.query_nearest(pts, exclusive=True, return_distance=True, all_matches=False)
            # the nearest centre bounds the gap from above; every circle that can beat it is
            # within that distance plus twice the largest radius
            qi, qj = tree.query(pts, predicate="dwithin", distance=dist + 2.0 * r.max())
            keep = qi != qj
            qi, qj = qi[keep], qj[keep]
            g = np.hypot(*(c[qi] - c[qj]).T) - r[qi] - r[qj]
            best = np.full(solid.size, np.inf)
            np.minimum.at(best, qi, np.where(g > 0.0, g, np.inf))
            gap_c[solid] = best
    if Q:
        import shapely

        D = prisms.r_in
        geoms = np.array([p.shapely() for p in prisms.prisms], dtype=object)
        if Q > 1:
            tree = shapely.STRtree(geoms)
            (qi, qj), dist = tree.query_nearest(geoms, exclusive=True, return_distance=True, all_matches=False)
            g = dist - 2.0 * D
            np.minimum.at(gap_q, qi, np.where(g > 0.0, g, np.inf))
        if solid.size:
            pts = shapely.points(c)
            ptree = shapely.STRtree(pts)
            # each circle against the footprints near it: exact point-footprint distances
            reach = np.where(np.isfinite(gap_q), gap_q, 0.0) + 2.0 * D + r.max() + 2.0 + 1e-3 * r.max()
            gq, gc = ptree.query(geoms, predicate="dwithin", distance=np.maximum(reach, 1e-9))
            if gq.size:
                d, _ = prisms.distance(c[gc], c[gc], np.arange(gc.size), gq)
                g = d - r[gc] - D
                g = np.where(g > 0.0, g, np.inf)
                np.minimum.at(gap_q, gq, g)
                sub = np.full(solid.size, np.inf)
                np.minimum.at(sub, gc, g)
                gap_c[solid] = np.minimum(gap_c[solid], sub)
    return gap_c, gap_q


def _segment_meets_box(a, b, x0, y0, x1, y1) -> np.ndarray:
    """Whether each segment ``a``-``b`` (N, 2) meets the box ``[x0, x1] x [y0, y1]`` (N,),
    boundary included (Liang-Barsky's slabs)."""
    d = b - a
    lo = np.zeros(a.shape[0])
    hi = np.ones(a.shape[0])
    ok = np.ones(a.shape[0], dtype=bool)
    for k, (p0, p1) in enumerate(((x0, x1), (y0, y1))):
        dk, ak = d[:, k], a[:, k]
        flat = np.abs(dk) < 1e-300
        ok &= ~flat | ((ak >= p0) & (ak <= p1))
        with np.errstate(divide="ignore", invalid="ignore"):
            t0, t1 = (p0 - ak) / dk, (p1 - ak) / dk
        t_in = np.where(flat, -np.inf, np.minimum(t0, t1))
        t_out = np.where(flat, np.inf, np.maximum(t0, t1))
        lo = np.maximum(lo, t_in)
        hi = np.minimum(hi, t_out)
    return ok & (lo <= hi)

