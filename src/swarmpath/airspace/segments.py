"""Exact distances between path segments and polygon footprints, vectorised (docs/model.md §2.3).

For a segment ``AB`` (its horizontal projection) and a polygon footprint (every ring of every
part), two numbers:

* ``d``, the distance from the segment to the footprint: 0 when the segment touches or enters
  it, else the smallest of the distances from A and B to each edge and from each edge's ends to
  the segment (the segment-to-segment distance of two segments that do not cross);
* ``inside``, the share of the segment inside the footprint, in [0, 1]: the line through A and
  B crosses the boundary at parameters t (an edge crosses it when its ends lie strictly on
  opposite sides, a vertex on the line counting as below it, so every crossing of the boundary
  counts once); from far behind A the line is outside, so the parity of the crossings before
  ``t = 0`` says whether A is inside, and between crossings the inside and outside alternate.

These are the formulas of the compiled kernel (``_ckernel.c``, ``segment_polygon``); this is
the reference it is tested against, and both against shapely (GEOS) in the tests.
"""

from __future__ import annotations

import numpy as np

__all__ = ["PrismSet"]


def _point_segment(px, py, x0, y0, x1, y1) -> np.ndarray:
    """Distance from points to segments, elementwise."""
    ex, ey = x1 - x0, y1 - y0
    den = ex * ex + ey * ey
    den = np.where(den > 0.0, den, 1.0)
    t = np.clip(((px - x0) * ex + (py - y0) * ey) / den, 0.0, 1.0)
    dx, dy = px - x0 - t * ex, py - y0 - t * ey
    return np.sqrt(dx * dx + dy * dy)


class PrismSet:
    """The polygon footprints of some volumes packed as arrays, with the vertical extent in
    which each counts for a segment.

    ``prisms``: :class:`~swarmpath.airspace.volumes.Prism` objects; ``z_lo``, ``z_hi``: per
    prism, a segment counts when its lowest point is below ``z_hi`` and its highest above
    ``z_lo``; ``r_in``, ``r_out``: the collision and danger distances from the footprint (D and
    D + C).
    """

    def __init__(self, prisms, z_lo, z_hi, r_in: float, r_out: float) -> None:
        self.prisms = tuple(prisms)
        Q = len(self.prisms)
        self.z_lo = np.asarray(z_lo, dtype=float).reshape(Q)
        self.z_hi = np.asarray(z_hi, dtype=float).reshape(Q)
        self.r_in, self.r_out = float(r_in), float(r_out)
        edges = [p.edges for p in self.prisms]
        self.count = np.array([e.shape[0] for e in edges], dtype=np.intp)
        self.start = np.concatenate(([0], np.cumsum(self.count)[:-1])).astype(np.intp) if Q else np.zeros(0, np.intp)
        self.edges = np.vstack(edges) if Q else np.zeros((0, 4))
        self.bbox = np.array([p.bbox for p in self.prisms], dtype=float).reshape(Q, 4)
        self._packed = None

    def __len__(self) -> int:
        return len(self.prisms)

    def packed(self) -> "tuple[np.ndarray, np.ndarray]":
        """What the compiled kernel reads: rows (Q, 10) = bbox x0, y0, x1, y1, z_lo, z_hi,
        r_in, r_out, first edge, edge count; and the edges (E, 4)."""
        Q = len(self)
        rows = np.column_stack((self.bbox, self.z_lo, self.z_hi, np.full(Q, self.r_in), np.full(Q, self.r_out),
                                self.start.astype(float), self.count.astype(float))).reshape(Q, 10)
        return np.ascontiguousarray(rows), np.ascontiguousarray(self.edges, dtype=float)

    def pairs(self, a: np.ndarray, b: np.ndarray, low: np.ndarray, high: np.ndarray,
              reach: "float | None", z_lo=None, z_hi=None) -> "tuple[np.ndarray, np.ndarray]":
        """Candidate (segment, prism) pairs: the prism counts at the segment's heights and, with
        ``reach``, its bounding box comes within ``reach`` of the segment's (no pair left out
        can be within ``reach``). ``a``, ``b``: (N, 2) ends; ``low``, ``high``: (N,) heights;
        ``z_lo``, ``z_hi``: other count heights than the set's (another altitude frame)."""
        if not len(self) or not a.shape[0]:
            return np.zeros(0, np.intp), np.zeros(0, np.intp)
        z_lo = self.z_lo if z_lo is None else z_lo
        z_hi = self.z_hi if z_hi is None else z_hi
        counts = (low[:, None] < z_hi[None, :]) & (high[:, None] > z_lo[None, :])
        if reach is not None:
            lo = np.minimum(a, b) - reach
            hi = np.maximum(a, b) + reach
            bb = self.bbox
            counts &= ((bb[None, :, 0] <= hi[:, None, 0]) & (bb[None, :, 2] >= lo[:, None, 0])
                       & (bb[None, :, 1] <= hi[:, None, 1]) & (bb[None, :, 3] >= lo[:, None, 1]))
        return np.nonzero(counts)

    def distance(self, a: np.ndarray, b: np.ndarray, seg: np.ndarray, prism: np.ndarray, backend: str = "auto"
                 ) -> "tuple[np.ndarray, np.ndarray]":
        """``(d, inside)`` for the pairs ``(seg[i], prism[i])`` of the segments ``a``-``b``;
        ``backend``: ``auto`` (the compiled kernel where it was built), ``numpy`` or ``c``."""
        n = seg.size
        if n == 0:
            return np.zeros(0), np.zeros(0)
        if backend != "numpy":
            from swarmpath import _kernels

            kernel = _kernels.load()
            if kernel is not None and hasattr(kernel, "segment_polygons"):
                if self._packed is None:
                    self._packed = self.packed()
                d, inside = np.empty(n), np.empty(n)
                kernel.segment_polygons(np.ascontiguousarray(a, dtype=float), np.ascontiguousarray(b, dtype=float),
                                        np.ascontiguousarray(seg, dtype=np.int64),
                                        np.ascontiguousarray(prism, dtype=np.int64), *self._packed, d, inside)
                return d, inside
            if backend == "c":
                raise ImportError("PrismSet.distance(backend='c') needs the compiled extension swarmpath._ckernel")
        return self._distance_numpy(a, b, seg, prism)

    def _distance_numpy(self, a, b, seg, prism):
        n = seg.size
        counts = self.count[prism]
        pair = np.repeat(np.arange(n), counts)
        first = np.cumsum(counts) - counts
        e = self.edges[np.repeat(self.start[prism] - first, counts) + np.arange(pair.size)]
        x0, y0, x1, y1 = e[:, 0], e[:, 1], e[:, 2], e[:, 3]
        A, B = a[seg][pair], b[seg][pair]
        ax, ay, bx, by = A[:, 0], A[:, 1], B[:, 0], B[:, 1]
        d = np.minimum(np.minimum(_point_segment(ax, ay, x0, y0, x1, y1), _point_segment(bx, by, x0, y0, x1, y1)),
                       np.minimum(_point_segment(x0, y0, ax, ay, bx, by), _point_segment(x1, y1, ax, ay, bx, by)))
        d = np.minimum.reduceat(d, first)
        # crossings of the line through A and B (direction (1, 0) for a zero-length segment)
        sx, sy = bx - ax, by - ay
        degenerate = ~(sx * sx + sy * sy > 0.0)
        lx, ly = np.where(degenerate, 1.0, sx), np.where(degenerate, 0.0, sy)
        s0 = lx * (y0 - ay) - ly * (x0 - ax)
        s1 = lx * (y1 - ay) - ly * (x1 - ax)
        cross = (s0 > 0.0) != (s1 > 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((x0 - ax) * (y1 - y0) - (y0 - ay) * (x1 - x0)) / (s1 - s0)
        before = np.bincount(pair[cross & (t < 0.0)], minlength=n) % 2 == 1
        within = cross & (t >= 0.0) & (t < 1.0) & ~degenerate
        inside = np.zeros(n)
        if within.any():
            p_w, t_w = pair[within], t[within]
            order = np.lexsort((t_w, p_w))
            p_w, t_w = p_w[order], t_w[order]
            # walk each pair's crossings from t = 0: the status flips at each one
            grp_first = np.searchsorted(p_w, p_w, side="left")
            k = np.arange(p_w.size) - grp_first  # rank within the pair's crossings
            status_before = before[p_w] ^ (k % 2 == 1)  # inside just before crossing k
            prev_t = np.where(k == 0, 0.0, np.concatenate(([0.0], t_w[:-1])))
            inside += np.bincount(p_w, np.where(status_before, t_w - prev_t, 0.0), minlength=n)
            last = np.r_[p_w[1:] != p_w[:-1], True]  # the pair's last crossing: status after it to t = 1
            after = status_before[last] ^ True
            inside += np.bincount(p_w[last], np.where(after, 1.0 - t_w[last], 0.0), minlength=n)
            has = np.zeros(n, dtype=bool)
            has[p_w] = True
            start_inside = before & ~has
        else:
            start_inside = before
        inside = np.where(start_inside, 1.0, inside)
        touching = before | (np.bincount(pair[within], minlength=n) > 0)
        d = np.where(touching, 0.0, d)
        return d, inside
