"""The obstacles and no-fly zones as drawn, for the matplotlib figures and the HTML pages alike.

* :func:`drawn_spans`: where each volume is drawn between, in ENU z: from its floor (or the
  ground it stands on) to its ceiling, cut to the drawn space (an unbounded ceiling, or a
  huge one, reaches the top of the view; a volume wholly outside it is not drawn).
* :func:`prism_faces`: a polygon volume's walls (one quad per edge of every ring), its roof and,
  when it floats above the ground, its floor, as 3D polygons with path codes (a roof with a
  hole is one polygon of several rings), for matplotlib's ``Poly3DCollection``.
* :func:`prism_mesh`: the same as one triangle mesh (plotly ``Mesh3d``): walls two triangles
  each, roof and floor the footprint's triangles (:func:`swarmpath.airspace.footprints.triangles`).
* :func:`footprint_path`: rings (every ring of some prisms) as one compound path (vertices and codes)
  for a filled top view: exteriors counter-clockwise and holes clockwise, so the nonzero fill
  rule leaves the holes empty.

numpy only at import: this module is shared by :mod:`swarmpath.viz.scene` (matplotlib) and
:mod:`swarmpath.viz.html_base` (plotly) and imports neither.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from swarmpath.airspace.volumes import Cylinder, Prism

__all__ = ["Span", "drawn_spans", "prism_faces", "prism_mesh", "footprint_path", "volume_hover",
           "MOVETO", "LINETO", "CLOSEPOLY"]

# matplotlib.path.Path's codes (stable numbers), so that the arrays are built without matplotlib
MOVETO, LINETO, CLOSEPOLY = 1, 2, 79


@dataclass(frozen=True)
class Span:
    """A volume as drawn: ``bottom`` (a number, or for a prism standing on uneven ground one
    height per vertex of :attr:`Prism.vertices`), ``top``, and whether a floor face is drawn
    (the volume floats above the bottom of the drawn space)."""

    bottom: "float | np.ndarray"
    top: float
    floor: bool


def _ground(scenario, v):
    """The ground under a volume: at a circle's axis (a number), under each vertex of a prism."""
    if scenario.terrain is None:
        return 0.0
    if isinstance(v, Cylinder):
        return float(scenario.ground(v.center[0], v.center[1]))
    xy = v.vertices
    return np.asarray(scenario.ground(xy[:, 0], xy[:, 1]), dtype=float)


def drawn_spans(scenario, volumes, *, low: float, standing_zone: float, top, cap=None) -> list:
    """A :class:`Span` per volume (``None`` for one outside the drawn space).

    ``low``: the bottom of the drawn space (a floor below it is drawn there); ``standing_zone``:
    where a no-fly zone without a floor starts (an obstacle without one stands on the ground);
    ``top``: the top of the drawn space, where an unbounded ceiling ends; ``cap(volume,
    ground)``, if given: the highest a finite ceiling is drawn (default ``top``).
    """
    out = []
    for v in volumes:
        floor, ceiling = scenario.vertical_extent(v, "enu")
        g = _ground(scenario, v)
        if math.isinf(ceiling):
            hi = float(top)
        else:
            hi = min(float(ceiling), float(top if cap is None else cap(v, g)))
        if math.isinf(floor):
            lo = g if v.kind == "obstacle" else float(standing_zone)
            face = False
        else:
            lo = max(float(floor), float(low))
            face = floor > low
        if np.max(lo) >= hi:
            out.append(None)
            continue
        out.append(Span(lo, hi, face))
    return out


def _rings(prism: Prism) -> list[np.ndarray]:
    return [np.asarray(r, dtype=float) for r in prism.rings]


def prism_faces(prism: Prism, span: Span) -> tuple[list, list]:
    """``(verts, codes)``: the walls (one closed quad per edge: bottom of its first vertex, of its
    second, top of its second, of its first), the roof at ``span.top`` (every ring of every part,
    one polygon per part, with a closing vertex per ring) and the floor when ``span.floor``, as
    lists of ``(n, 3)`` arrays and their path codes."""
    rings = _rings(prism)
    n_all = sum(len(r) for r in rings)
    bottom = np.broadcast_to(np.asarray(span.bottom, dtype=float), (n_all,))
    verts, codes = [], []
    wall_codes = np.array([MOVETO, LINETO, LINETO, LINETO, CLOSEPOLY], dtype=np.uint8)
    start = 0
    for r in rings:
        n = len(r)
        nxt = np.roll(np.arange(n), -1)
        lo = bottom[start:start + n]
        quads = np.empty((n, 5, 3))
        quads[:, 0, :2], quads[:, 0, 2] = r, lo
        quads[:, 1, :2], quads[:, 1, 2] = r[nxt], lo[nxt]
        quads[:, 2, :2], quads[:, 2, 2] = r[nxt], span.top
        quads[:, 3, :2], quads[:, 3, 2] = r, span.top
        quads[:, 4] = quads[:, 0]
        verts.extend(quads)
        codes.extend([wall_codes] * n)
        start += n
    for z, wanted in ((span.top, True), (span.bottom, span.floor)):
        if not wanted:
            continue
        for part in prism.parts:
            v, c = _ring_path([np.asarray(r, dtype=float) for r in part])
            verts.append(np.column_stack([v, np.full(len(v), float(np.max(z)))]))
            codes.append(c)
    return verts, codes


def _ring_path(rings) -> tuple[np.ndarray, np.ndarray]:
    """Rings as one path: each ring, then its first vertex again with CLOSEPOLY."""
    verts, codes = [], []
    for r in rings:
        verts += [r, r[:1]]
        c = np.full(len(r) + 1, LINETO, dtype=np.uint8)
        c[0], c[-1] = MOVETO, CLOSEPOLY
        codes.append(c)
    return np.concatenate(verts), np.concatenate(codes)


def footprint_path(rings) -> tuple[np.ndarray, np.ndarray]:
    """Rings (e.g. every ring of some prisms) as one path ``(vertices (N, 2), codes (N,))``."""
    rings = [np.asarray(r, dtype=float) for r in rings]
    if not rings:
        return np.zeros((0, 2)), np.zeros(0, dtype=np.uint8)
    return _ring_path(rings)


def prism_mesh(prisms, spans) -> tuple:
    """Prisms as one triangle mesh ``(x, y, z, i, j, k, owner)``: ``owner[q]`` is the index in
    ``prisms`` of the prism vertex q belongs to (for per-vertex hover text).

    Per prism, its ring vertices at the bottom, then at the top (then any corner the
    triangulation added, at the top and, with a floor, at the bottom); walls two triangles per
    edge, the roof (and floor) the footprint's triangles (:func:`~swarmpath.airspace.footprints.triangles`).
    """
    from swarmpath.airspace.footprints import triangles

    prisms = list(prisms)
    tris = triangles(prisms)
    xs, ys, zs, ii, jj, kk, owner = [], [], [], [], [], [], []
    offset = 0
    for q, (p, span, tri) in enumerate(zip(prisms, spans, tris)):
        rings = _rings(p)
        xy = np.concatenate(rings)
        V = len(xy)
        bottom = np.broadcast_to(np.asarray(span.bottom, dtype=float), (V,))
        index = {(float(x), float(y)): t for t, (x, y) in enumerate(xy.tolist())}
        corners = tri.reshape(-1, 2)
        extra = []
        ids = np.empty(len(corners), dtype=np.int64)
        for t, (x, y) in enumerate(corners.tolist()):
            k = index.get((x, y))
            if k is None:  # a corner that is no ring vertex (the fallback's cuts)
                k = index[(x, y)] = V + len(extra)
                extra.append((x, y))
            ids[t] = k
        E = len(extra)
        ex = np.asarray(extra, dtype=float).reshape(E, 2)
        # vertices: bottom ring (V), top ring (V), extra at the top (E), extra at the bottom (E)
        all_xy = np.concatenate([xy, xy, ex, ex])
        z = np.concatenate([bottom, np.full(V, span.top), np.full(E, span.top),
                            np.full(E, float(np.max(bottom)))])

        def top_id(k):
            return np.where(k < V, V + k, 2 * V + (k - V))

        def bottom_id(k):
            return np.where(k < V, k, 2 * V + E + (k - V))

        faces = []
        start = 0
        for r in rings:
            n = len(r)
            a = start + np.arange(n)
            b = start + (np.arange(n) + 1) % n
            faces.append(np.stack([a, b, V + b], axis=1))
            faces.append(np.stack([a, V + b, V + a], axis=1))
            start += n
        ids = ids.reshape(-1, 3)
        faces.append(top_id(ids))
        if span.floor:
            faces.append(bottom_id(ids)[:, ::-1])
        f = np.concatenate(faces) + offset
        xs.append(all_xy[:, 0])
        ys.append(all_xy[:, 1])
        zs.append(z)
        ii.append(f[:, 0])
        jj.append(f[:, 1])
        kk.append(f[:, 2])
        owner.append(np.full(len(all_xy), q))
        offset += len(all_xy)
    if not xs:
        e = np.zeros(0)
        return e, e, e, e.astype(int), e.astype(int), e.astype(int), e.astype(int)
    return tuple(np.concatenate(a) for a in (xs, ys, zs, ii, jj, kk, owner))


def _height(v: float) -> str:
    return f"{v:g} m"


def volume_hover(scenario, v) -> str:
    """What hovering a volume says: how the scenario names it (``obstacles[3]``, or its source,
    identifier and name), its kind and its vertical extent as written."""
    import html

    ref = v.reference or scenario.altitude_reference
    above = " above the ground" if ref == "ground" else ""
    kind = "obstacle" if v.kind == "obstacle" else "no-fly zone"
    if math.isinf(v.floor) and math.isinf(v.ceiling):
        extent = "all altitudes"
    elif math.isinf(v.floor):
        extent = f"from the ground to {_height(v.ceiling)}{above}"
    elif math.isinf(v.ceiling):
        extent = f"from {_height(v.floor)}{above} up, unbounded"
    else:
        extent = f"from {_height(v.floor)} to {_height(v.ceiling)}{above}"
    shape = "cylinder" if isinstance(v, Cylinder) else "polygon"
    return f"<b>{html.escape(scenario.volume_label(v))}</b><br>{kind} ({shape}), {extent}"
