"""Footprints cut for drawing and export: triangles, and pieces without holes.

* :func:`triangles`: a polygon footprint (its holes and parts respected) as triangles, for
  the roofs and floors of the HTML pages' meshes. shapely 2.1's
  ``constrained_delaunay_triangles`` (GEOS >= 3.10) when it is there, else the footprint cut
  into pieces without holes (:func:`hole_free_pieces`) and each piece cut by ear clipping.
* :func:`hole_free_pieces`: a part (exterior ring and holes) as polygons without holes whose
  union is the part and whose interiors do not overlap: for formats whose polygons have no
  holes (QGroundControl's geofence). Each hole is opened by cutting the polygon along the
  vertical line through a point inside it.

Rings in and out are open (the first vertex not repeated); out, counter-clockwise. shapely is
imported inside the functions.
"""

from __future__ import annotations

import numpy as np

__all__ = ["triangles", "hole_free_pieces"]


def _ccw(tri: np.ndarray) -> np.ndarray:
    """Triangles ``(T, 3, 2)`` turned counter-clockwise where they are not."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    out = tri.copy()
    out[cross < 0] = tri[cross < 0][:, ::-1]
    return out


def triangles(prisms) -> list[np.ndarray]:
    """For each prism, its footprint as counter-clockwise triangles ``(T, 3, 2)`` covering the
    footprint exactly (holes left out), with the footprint's own vertices as corners (the
    fallback adds vertices where it cuts a hole open)."""
    import shapely

    prisms = list(prisms)
    if not prisms:
        return []
    cdt = getattr(shapely, "constrained_delaunay_triangles", None)
    if cdt is None:
        return [_ccw(np.concatenate([_ear_clip(piece) for part in p.parts for piece in hole_free_pieces(part)]))
                for p in prisms]
    out = []
    for tri in cdt(np.array([p.shapely() for p in prisms], dtype=object)):
        xy = shapely.get_coordinates(tri).reshape(-1, 4, 2)[:, :3]  # each triangle a closed ring of 4
        out.append(_ccw(xy))
    return out


def hole_free_pieces(part) -> list[np.ndarray]:
    """A part ``(exterior, hole, ...)`` as open counter-clockwise rings ``(n, 2)`` of polygons
    without holes: the part itself when it has none, else the pieces left by cutting it along
    a vertical line through each hole (the pieces share the cut edges; their areas add up to
    the part's)."""
    import shapely

    rings = [np.asarray(r, dtype=float) for r in part]
    if len(rings) == 1:
        return [rings[0]]
    out = []
    stack = [shapely.Polygon(rings[0], rings[1:])]
    while stack:
        poly = stack.pop()
        if not poly.interiors:
            ring = shapely.get_coordinates(poly.exterior)[:-1]
            out.append(ring if _area(ring) > 0 else ring[::-1])
            continue
        x = shapely.Polygon(poly.interiors[0]).point_on_surface().x  # strictly inside the first hole
        x0, y0, x1, y1 = poly.bounds
        for box in (shapely.box(x0 - 1.0, y0 - 1.0, x, y1 + 1.0), shapely.box(x, y0 - 1.0, x1 + 1.0, y1 + 1.0)):
            for piece in shapely.get_parts(shapely.intersection(poly, box)):
                if piece.geom_type == "Polygon" and piece.area > 0.0:
                    stack.append(shapely.normalize(piece))
    return out


def _area(ring: np.ndarray) -> float:
    b = np.roll(ring, -1, axis=0)
    return 0.5 * float(np.sum(ring[:, 0] * b[:, 1] - b[:, 0] * ring[:, 1]))


def _ear_clip(ring) -> np.ndarray:
    """A simple polygon (open ring, either orientation) as triangles ``(T, 3, 2)``: cut off, one
    at a time, a convex corner whose triangle holds no other vertex. O(n^2) per ring."""
    pts = np.asarray(ring, dtype=float)
    if _area(pts) < 0:
        pts = pts[::-1]
    idx = list(range(len(pts)))
    tris = []

    def cross(i, j, k):
        a, b, c = pts[i], pts[j], pts[k]
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    scale = float(np.ptp(pts, axis=0).max()) ** 2 or 1.0
    while len(idx) > 3:
        n = len(idx)
        flat = [k for k in range(n) if abs(cross(idx[k - 1], idx[k], idx[(k + 1) % n])) <= 1e-12 * scale]
        if flat:  # a vertex on the line of its neighbours adds no area
            del idx[flat[0]]
            continue
        for k in range(n):
            i, j, m = idx[k - 1], idx[k], idx[(k + 1) % n]
            if cross(i, j, m) <= 0:
                continue  # reflex corner
            others = [q for q in idx if q not in (i, j, m)]
            if others:
                p = pts[others]
                a, b, c = pts[i], pts[j], pts[m]
                d1 = (b[0] - a[0]) * (p[:, 1] - a[1]) - (b[1] - a[1]) * (p[:, 0] - a[0])
                d2 = (c[0] - b[0]) * (p[:, 1] - b[1]) - (c[1] - b[1]) * (p[:, 0] - b[0])
                d3 = (a[0] - c[0]) * (p[:, 1] - c[1]) - (a[1] - c[1]) * (p[:, 0] - c[0])
                if np.any((d1 >= 0) & (d2 >= 0) & (d3 >= 0)):
                    continue  # another vertex inside or on this corner's triangle
            tris.append(pts[[i, j, m]])
            del idx[k]
            break
        else:  # no ear found (a degenerate ring): fan the rest, better than nothing
            tris += [pts[[idx[0], idx[q], idx[q + 1]]] for q in range(1, len(idx) - 1)]
            idx = []
    if len(idx) == 3:
        tris.append(pts[idx])
    return np.array(tris, dtype=float).reshape(-1, 3, 2)
