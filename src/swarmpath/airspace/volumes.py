"""The volumes a path must keep clear of: vertical cylinders and polygon prisms.

A volume is a footprint in the horizontal plane (ENU metres) extruded between a ``floor`` and a
``ceiling``. Both are heights in an altitude reference: ``"ground"`` (above the terrain) or
``"origin"`` (ENU z, above the origin's altitude); ``reference=None`` takes the scenario's
(docs/model.md §1.3). The default floor, ``-inf``, is the ground: the volume stands on it (the
same as a floor of 0 above the ground for every flyable point); the default ceiling, ``inf``,
is unbounded (a no-fly zone over all altitudes).

* :class:`Cylinder`: a disc footprint (``center``, ``radius``); the paper's obstacles
  (``height`` is the ceiling) and no-fly zones.
* :class:`Prism`: a polygon footprint with holes and several parts (``parts``: per part its
  exterior ring, then its holes). Rings are stored open (the first vertex is not repeated),
  exteriors counter-clockwise and holes clockwise, so the volume's material is always on the
  left of its boundary.

Both are immutable and hashable. A new shape (a corridor, a moving zone) is a new class here
with the same attributes (``kind``, ``floor``, ``ceiling``, ``reference``, ``name``,
``identifier``, ``source``, ``bbox``) and its distance kernel in :mod:`swarmpath.cost`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Cylinder", "Prism", "Volume", "KINDS", "REFERENCES", "ring_area", "normalise_parts"]

KINDS = ("obstacle", "no_fly_zone")
REFERENCES = ("ground", "origin")


class _Labelled:
    """What every volume has for messages: its name, identifier and where it came from."""

    kind: str
    name: str
    identifier: str
    source: str

    def describe(self, index_label: str = "") -> str:
        """``obstacles[3]``, or for an imported shape ``sources[0] way/123 "Name"``: the
        words a message uses for this volume."""
        words = [self.source or index_label]
        if self.identifier:
            words.append(self.identifier)
        if self.name:
            words.append(f'"{self.name}"')
        return " ".join(w for w in words if w)


@dataclass(frozen=True)
class Cylinder(_Labelled):
    """A vertical cylinder: an obstacle (``height`` finite: its top) or a no-fly zone (``inf``)."""

    center: tuple[float, float]
    radius: float
    height: float = math.inf  # the ceiling
    kind: str = "obstacle"  # "obstacle" | "no_fly_zone"
    floor: float = -math.inf
    reference: "str | None" = None  # "ground" | "origin" | None: the scenario's
    name: str = ""
    identifier: str = ""
    source: str = ""  # "" for a volume written in the scenario, else e.g. "sources[0]"

    @property
    def ceiling(self) -> float:
        return self.height

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        (x, y), r = self.center, self.radius
        return (x - r, y - r, x + r, y + r)

    @property
    def area(self) -> float:
        return math.pi * self.radius * self.radius

    def footprint_distance(self, x, y) -> np.ndarray:
        """Horizontal distance from points to the footprint (0 inside)."""
        d = np.hypot(np.asarray(x, float) - self.center[0], np.asarray(y, float) - self.center[1])
        return np.maximum(d - self.radius, 0.0)


@dataclass(frozen=True)
class Prism(_Labelled):
    """A polygon footprint extruded between ``floor`` and ``ceiling``.

    ``parts``: a tuple of parts, each a tuple of rings (exterior first, then holes), each ring
    a tuple of ``(x, y)`` vertices, open, at least 3 distinct vertices. Build one with
    :func:`normalise_parts` to get the orientations right.
    """

    parts: tuple
    ceiling: float = math.inf
    kind: str = "obstacle"
    floor: float = -math.inf
    reference: "str | None" = None
    name: str = ""
    identifier: str = ""
    source: str = ""

    @property
    def height(self) -> float:
        return self.ceiling

    @property
    def rings(self) -> tuple:
        """Every ring of every part, in order."""
        return tuple(r for part in self.parts for r in part)

    @functools.cached_property
    def vertices(self) -> np.ndarray:
        """All ring vertices (V, 2)."""
        return np.array([v for r in self.rings for v in r], dtype=float).reshape(-1, 2)

    @functools.cached_property
    def edges(self) -> np.ndarray:
        """Every boundary edge (E, 4): x0, y0, x1, y1 (each ring closed)."""
        out = []
        for r in self.rings:
            a = np.asarray(r, dtype=float)
            out.append(np.hstack((a, np.roll(a, -1, axis=0))))
        return np.vstack(out)

    @functools.cached_property
    def _corners(self) -> "tuple[np.ndarray, np.ndarray, np.ndarray]":
        out, wedges, ring_of = [], [], []
        for k, r in enumerate(self.rings):
            a = np.asarray(r, dtype=float)
            e_in = a - np.roll(a, 1, axis=0)
            e_out = np.roll(a, -1, axis=0) - a
            cross = e_in[:, 0] * e_out[:, 1] - e_in[:, 1] * e_out[:, 0]
            scale = np.hypot(*e_in.T) * np.hypot(*e_out.T)
            convex = cross > 1e-12 * scale
            out.append(a[convex])
            # the outward normal of the edge in (material on the left: the normal to its right)
            start = np.arctan2(-e_in[convex, 0], e_in[convex, 1])
            turn = np.arctan2(cross[convex], np.einsum("ij,ij->i", e_in[convex], e_out[convex]))
            wedges.append(np.column_stack((start, turn)))
            ring_of.append(np.full(int(convex.sum()), k))
        if not out:
            return np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0, int)
        return np.vstack(out), np.vstack(wedges), np.concatenate(ring_of)

    @property
    def corner_rings(self) -> np.ndarray:
        """Per convex vertex, the index of its ring in :attr:`rings`."""
        return self._corners[2]

    @functools.cached_property
    def hole_rings(self) -> frozenset:
        """The indices (into :attr:`rings`) of the rings that are holes."""
        out, k = set(), 0
        for part in self.parts:
            out.update(range(k + 1, k + len(part)))
            k += len(part)
        return frozenset(out)

    @property
    def convex_vertices(self) -> np.ndarray:
        """The vertices where the boundary turns left, material on the left: the corners a
        route bends around (V', 2). A hole's corners that point into the hole count too."""
        return self._corners[0]

    @property
    def corner_wedges(self) -> np.ndarray:
        """Per convex vertex, the directions from it that leave the footprint: the angle of the
        outward normal of the edge into the vertex and the counter-clockwise turn to the next
        edge's (V', 2), radians. Within that wedge the vertex is the footprint's nearest point."""
        return self._corners[1]

    @functools.cached_property
    def bbox(self) -> tuple[float, float, float, float]:
        v = self.vertices
        return (float(v[:, 0].min()), float(v[:, 1].min()), float(v[:, 0].max()), float(v[:, 1].max()))

    @property
    def area(self) -> float:
        return float(sum(ring_area(r) for r in self.rings))

    @functools.cached_property
    def centroid(self) -> tuple[float, float]:
        """The area centroid of the footprint (a point for labels and placement)."""
        ax = ay = A = 0.0
        for r in self.rings:
            a = np.asarray(r, dtype=float)
            b = np.roll(a, -1, axis=0)
            cr = a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]
            A += 0.5 * cr.sum()
            ax += ((a[:, 0] + b[:, 0]) * cr).sum() / 6.0
            ay += ((a[:, 1] + b[:, 1]) * cr).sum() / 6.0
        return (ax / A, ay / A) if A else tuple(self.vertices.mean(axis=0))

    def shapely(self):
        """The footprint as a shapely (Multi)Polygon (imports shapely)."""
        import shapely

        polys = [shapely.Polygon(part[0], part[1:]) for part in self.parts]
        return polys[0] if len(polys) == 1 else shapely.MultiPolygon(polys)

    def contains(self, x, y) -> np.ndarray:
        """Whether points lie inside the footprint (even-odd over every ring; boundary: either)."""
        x = np.asarray(x, dtype=float)[..., None]
        y = np.asarray(y, dtype=float)[..., None]
        e = self.edges
        x0, y0, x1, y1 = e[:, 0], e[:, 1], e[:, 2], e[:, 3]
        up = (y0 <= y) != (y1 <= y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
        return (np.sum(up & (x < xc), axis=-1) % 2) == 1

    def footprint_distance(self, x, y) -> np.ndarray:
        """Horizontal distance from points to the footprint (0 inside)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        e = self.edges
        px, py = x[..., None] - e[:, 0], y[..., None] - e[:, 1]
        ex, ey = e[:, 2] - e[:, 0], e[:, 3] - e[:, 1]
        den = ex * ex + ey * ey
        t = np.clip((px * ex + py * ey) / np.where(den > 0, den, 1.0), 0.0, 1.0)
        d = np.hypot(px - t * ex, py - t * ey).min(axis=-1)
        return np.where(self.contains(x, y), 0.0, d)


Volume = "Cylinder | Prism"


def ring_area(ring) -> float:
    """Signed area of a ring (shoelace): positive counter-clockwise."""
    a = np.asarray(ring, dtype=float)
    b = np.roll(a, -1, axis=0)
    return 0.5 * float(np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]))


def _open_ring(ring) -> list:
    pts = [(float(x), float(y)) for x, y in ring]
    while len(pts) > 1 and pts[0] == pts[-1]:
        pts.pop()
    # consecutive duplicates carry no edge
    out = [p for i, p in enumerate(pts) if i == 0 or p != pts[i - 1]]
    return out


def normalise_parts(parts) -> tuple:
    """Parts as :class:`Prism` stores them: rings open, without repeated vertices, exteriors
    counter-clockwise and holes clockwise. ``parts``: a list of parts, each a list of rings
    (exterior first), each a list of (x, y). Raises ``ValueError`` with a message for a ring of
    fewer than 3 distinct vertices or of zero area."""
    out = []
    for p, part in enumerate(parts):
        rings = []
        for r, ring in enumerate(part):
            pts = _open_ring(ring)
            where = f"part {p} ring {r}" if len(parts) > 1 else (f"hole {r - 1}" if r else "exterior ring")
            if len(set(pts)) < 3:
                raise ValueError(f"{where}: a ring needs at least 3 distinct vertices, got {len(set(pts))}")
            area = ring_area(pts)
            if area == 0.0:
                raise ValueError(f"{where}: the ring has zero area")
            want_ccw = r == 0
            if (area > 0) != want_ccw:
                pts = pts[::-1]
            rings.append(tuple(pts))
        out.append(tuple(rings))
    return tuple(out)
