"""What every importer shares: the source's settings, coordinates, checks and cropping.

An importer reads its file and hands each shape to a :class:`Collector` in the file's own
coordinates (longitude / latitude, a projected CRS, or local ENU metres) with its vertical
extent. The collector checks it (vertex counts, coordinate ranges, floor below ceiling, a
valid footprint), converts it to ENU metres around the scenario's origin, crops it to the
scenario's bounds widened by the margin and makes the :class:`~swarmpath.airspace.volumes`
volume. Problems are :class:`~swarmpath.airspace.sources.SourceError` s naming the file and
the feature (``zones.json: features[3] (LSZB003): floor 100 m is not below ceiling 60 m``).

shapely, pyproj and pymap3d are imported inside the functions that need them.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from swarmpath.airspace.volumes import REFERENCES, Cylinder, Prism, normalise_parts

FEET = 0.3048
"""Metres in a foot (international foot)."""

MAX_COORDINATE = 1e7
"""Largest magnitude of a local coordinate or a height (m), as in the scenario reader."""

ROLES = {"obstacles": "obstacle", "no_fly_zones": "no_fly_zone"}
"""A source's ``role`` -> the ``kind`` of its volumes."""

INVALID = ("error", "repair", "skip")
"""A source's ``invalid``: what an invalid shape does (stop loading, mend it, leave it out)."""

CIRCLE_SIDES = 64
"""Sides of the polygon inscribed in a circle where a circle must become a polygon (QGC's
inclusion fences): its area is 0.16 % below the circle's, never above."""

_FLUSH_VERTICES = 50_000
"""Polygons are converted to ENU in batches of about this many vertices (one pymap3d call)."""


class SourceProblem(Exception):
    """Raised inside an importer: ``where`` (the feature) and ``problem``; the collector adds
    the file's name and the scenario key."""

    def __init__(self, where: str, problem: str) -> None:
        super().__init__(f"{where}: {problem}" if where else problem)
        self.where, self.problem = where, problem


@dataclass(frozen=True)
class Vertical:
    """A shape's vertical extent in metres: ``floor`` and ``ceiling`` (``-inf`` / ``inf``:
    unbounded) in ``reference`` (``"ground"``, ``"origin"`` or ``None``: the scenario's)."""

    floor: float = -math.inf
    ceiling: float = math.inf
    reference: "str | None" = None


@dataclass
class Source:
    """One ``[[sources]]`` table, checked: where the file is, how to read its coordinates,
    the box shapes are cropped to, and the notes (warnings) gathered while reading."""

    spec: dict
    key: str  # "sources[0]"
    path: Path
    label: str  # the file as the scenario names it, for messages
    format: str
    kind: str  # "obstacle" | "no_fly_zone"
    origin: object  # swarmpath.geodesy.Origin | None
    bounds: object  # swarmpath.scenario.Bounds
    margin: float
    invalid: str = "error"
    crs: str = "EPSG:4326"  # "EPSG:4326" (lon, lat), "local" (ENU metres) or any pyproj CRS
    notes: list = field(default_factory=list)

    # -- messages
    def error(self, where: str, problem: str, key: str = "file"):
        """The :class:`SourceError` for a problem of the file (``key`` "file") or of a key."""
        from swarmpath.airspace.sources import SourceError

        if key == "file":
            text = f"{self.label}: {where}: {problem}" if where else f"{self.label}: {problem}"
            return SourceError(f"{self.key}.file", text)
        return SourceError(f"{self.key}.{key}" if key else self.key, problem)

    def note(self, text: str) -> None:
        self.notes.append(text)

    # -- the crop box and its window in the file's coordinates
    @property
    def box(self) -> tuple[float, float, float, float]:
        """The bounds widened by the margin: ``(x0, y0, x1, y1)`` in ENU metres."""
        b, m = self.bounds, self.margin
        return (b.x[0] - m, b.y[0] - m, b.x[1] + m, b.y[1] + m)

    @property
    def geodetic(self) -> bool:
        """Whether the file's coordinates are turned into longitude / latitude (then ENU)."""
        return self.crs != "local"

    def window(self):
        """``(lon0, lat0, lon1, lat1)`` holding the crop box (padded), or ``None`` where no such
        box exists (a pole or the antimeridian near the box): a quick test that a shape is
        far away, before its exact ENU crop."""
        if not self.geodetic:
            return self.box
        if getattr(self, "_window", False) is not False:
            return self._window
        from swarmpath.geodesy import local_to_geodetic

        x0, y0, x1, y1 = self.box
        t = np.linspace(0.0, 1.0, 17)
        xs = np.concatenate([x0 + (x1 - x0) * t, np.full(17, x1), x1 - (x1 - x0) * t, np.full(17, x0)])
        ys = np.concatenate([np.full(17, y0), y0 + (y1 - y0) * t, np.full(17, y1), y1 - (y1 - y0) * t])
        lat, lon, _ = local_to_geodetic(self.origin, np.stack([xs, ys, np.zeros_like(xs)], axis=-1))
        lon0, lon1, lat0, lat1 = lon.min(), lon.max(), lat.min(), lat.max()
        if lon1 - lon0 > 90.0 or lat1 > 89.0 or lat0 < -89.0:
            self._window = None
        else:
            plon, plat = 0.05 * (lon1 - lon0) + 1e-6, 0.05 * (lat1 - lat0) + 1e-6
            self._window = (lon0 - plon, lat0 - plat, lon1 + plon, lat1 + plat)
        return self._window

    # -- coordinates
    def to_lonlat(self, xy: np.ndarray) -> np.ndarray:
        """The file's coordinates ``(N, 2)`` as longitude / latitude (``local``: unchanged)."""
        if self.crs in ("EPSG:4326", "local"):
            return xy
        transformer = getattr(self, "_transformer", None)
        if transformer is None:
            from pyproj import Transformer

            transformer = self._transformer = Transformer.from_crs(self.crs, "EPSG:4326", always_xy=True)
        lon, lat = transformer.transform(xy[:, 0], xy[:, 1])
        return np.stack([np.asarray(lon, float), np.asarray(lat, float)], axis=-1)

    def to_local(self, lonlat: np.ndarray) -> np.ndarray:
        """Longitude / latitude ``(N, 2)`` -> ENU ``(N, 2)`` around the origin (heights
        above the origin: the geodetic scenario positions' convention)."""
        if not self.geodetic:
            return lonlat
        from swarmpath.geodesy import geodetic_to_local

        if len(lonlat) == 0:
            return np.zeros((0, 2))
        return geodetic_to_local(self.origin, lonlat[:, 1], lonlat[:, 0], None)[:, :2]

    def to_source(self, x: float, y: float) -> str:
        """An ENU point as the file gives it, for messages: ``lon 6.1, lat 46.2`` or ``x 1, y 2``."""
        if not self.geodetic:
            return f"({x:g}, {y:g})"
        from swarmpath.geodesy import local_to_geodetic

        lat, lon, _ = local_to_geodetic(self.origin, np.array([x, y, 0.0]))
        return f"lon {float(lon):.7f}, lat {float(lat):.7f}"


# --------------------------------------------------------------------------- numbers


def number(value, where: str, what: str) -> float:
    """A finite number (or a string holding one): a limit, a radius, a height."""
    v = value
    if isinstance(v, str):
        try:
            v = float(v.strip())
        except ValueError:
            raise SourceProblem(where, f"{what} must be a number, got {value!r}") from None
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise SourceProblem(where, f"{what} must be a number, got {value!r}")
    v = float(v)
    if not math.isfinite(v):
        raise SourceProblem(where, f"{what} must be finite, got {value!r}")
    if abs(v) > MAX_COORDINATE:
        raise SourceProblem(where, f"{what} must be within +-{MAX_COORDINATE:g} m, got {v:g}")
    return v


def fmt(v: float) -> str:
    return f"{v:g}"


# --------------------------------------------------------------------------- rings


def ring_array(value, where: str, order: str = "xy") -> np.ndarray:
    """A ring (list of positions) as an ``(N, 2)`` array in ``x, y`` (longitude, latitude)
    order; ``order="yx"`` reads ``[lat, lon]`` pairs (QGroundControl). A third number (an
    altitude) is ignored. The closing vertex, if repeated, is dropped."""
    if not isinstance(value, list) or not value:
        raise SourceProblem(where, "expected a list of positions")
    pts = []
    for i, p in enumerate(value):
        if (not isinstance(p, list) or len(p) < 2
                or any(isinstance(c, bool) or not isinstance(c, (int, float)) for c in p[:2])):
            pair = "lat, lon" if order == "yx" else "x, y"
            raise SourceProblem(where, f"position {i} must be a list of numbers [{pair}], got {p!r}")
        pts.append((float(p[0]), float(p[1])) if order == "xy" else (float(p[1]), float(p[0])))
    a = np.asarray(pts, dtype=float)
    if not np.all(np.isfinite(a)):
        raise SourceProblem(where, "a position is not finite")
    if len(a) > 1 and np.array_equal(a[0], a[-1]):
        a = a[:-1]
    return a


def check_lonlat(a: np.ndarray, where: str) -> None:
    """Longitudes within [-180, 180] and latitudes within [-90, 90]."""
    bad_lon = np.flatnonzero(np.abs(a[:, 0]) > 180.0)
    bad_lat = np.flatnonzero(np.abs(a[:, 1]) > 90.0)
    if len(bad_lon) or len(bad_lat):
        i = int(min(bad_lon.tolist() + bad_lat.tolist()))
        raise SourceProblem(where, f"position {i} (lon {a[i, 0]:g}, lat {a[i, 1]:g}) is out of range: longitude "
                            "must be within [-180, 180] and latitude within [-90, 90]")


def inscribed_polygon(center, radius: float, sides: int = CIRCLE_SIDES) -> np.ndarray:
    """The regular polygon with its vertices on the circle (so inside it), ``(sides, 2)``."""
    t = 2.0 * math.pi * np.arange(sides) / sides
    return np.stack([center[0] + radius * np.cos(t), center[1] + radius * np.sin(t)], axis=-1)


def polygons_of(geom) -> list:
    """The polygons of a shapely geometry of any type (lines and points dropped)."""
    import shapely

    out = []
    for g in shapely.get_parts(geom):
        if isinstance(g, shapely.Polygon):
            if not g.is_empty and g.area > 0.0:
                out.append(g)
        elif isinstance(g, (shapely.MultiPolygon, shapely.GeometryCollection)):
            out.extend(polygons_of(g))
    return out


def footprint_problem(geom, src: Source) -> str:
    """Why a footprint is not a valid polygon, in words, with the place as the file gives it."""
    import shapely

    if shapely.is_valid(geom):
        return ""
    reason = shapely.is_valid_reason(geom)
    m = re.match(r"([A-Za-z -]+?)\s*\[\s*([-+0-9.eE]+)\s+([-+0-9.eE]+)\s*\]", reason)
    if m:
        return f"invalid polygon: {m.group(1).strip().lower()} at {src.to_source(float(m.group(2)), float(m.group(3)))}"
    return f"invalid polygon: {reason}"


# --------------------------------------------------------------------------- the collector


@dataclass
class _Pending:
    slot: int  # its place in Collector.volumes (the file's order)
    where: str
    parts: list  # of lists of (N, 2) arrays, longitude / latitude (or local)
    vertical: Vertical
    name: str
    identifier: str


class Collector:
    """Takes the shapes an importer reads and makes the cropped volumes (see the module)."""

    def __init__(self, src: Source) -> None:
        self.src = src
        self.volumes: list = []
        self.read = 0  # shapes handed in
        self.outside = 0  # of which wholly outside the crop box
        self.left_out: list[str] = []  # invalid shapes left out (invalid = "repair" / "skip")
        self.repaired: list[str] = []
        self._pending: list[_Pending] = []
        self._pending_vertices = 0
        self.quiet = False  # no "nothing within the bounds" note (the importer said why)
        self._kept = 0

    # -- checks shared by polygons and circles
    def check_vertical(self, where: str, v: Vertical) -> bool:
        if v.reference is not None and v.reference not in REFERENCES:
            raise SourceProblem(where, f"altitude reference must be one of {', '.join(REFERENCES)}, "
                                f"got {v.reference!r}")
        if not v.floor < v.ceiling:
            return self.invalid(where, f"floor {fmt(v.floor)} m is not below ceiling {fmt(v.ceiling)} m")
        return True

    def invalid(self, where: str, problem: str) -> bool:
        """An invalid shape: an error, or (``invalid = "repair"`` / ``"skip"``) left out."""
        if self.src.invalid == "error":
            raise SourceProblem(where, problem)
        self.left_out.append(f"{where}: {problem}")
        return False

    # -- polygons
    def polygon(self, where: str, parts: list, vertical: Vertical, name: str = "", identifier: str = "") -> None:
        """A footprint: ``parts``, each a list of rings (exterior first, then holes), each an
        ``(N, 2)`` array in the file's coordinates (already without the closing vertex)."""
        self.read += 1
        src = self.src
        for p, rings in enumerate(parts):
            for r, ring in enumerate(rings):
                distinct = len({(float(x), float(y)) for x, y in ring})
                if distinct < 3:
                    ring_name = ("exterior ring" if r == 0 else f"hole {r - 1}") if len(parts) == 1 else \
                        f"part {p} {'exterior ring' if r == 0 else f'hole {r - 1}'}"
                    problem = f"{ring_name} has {distinct} distinct vertices, a ring needs at least 3"
                    if not self.invalid(where, problem):
                        return
        if src.geodetic and src.crs != "EPSG:4326":
            parts = [[src.to_lonlat(ring) for ring in rings] for rings in parts]
            for rings in parts:
                for ring in rings:
                    if not np.all(np.isfinite(ring)):
                        raise SourceProblem(where, f"coordinates outside the domain of crs {src.crs}")
        if src.geodetic:
            for rings in parts:
                for ring in rings:
                    check_lonlat(ring, where)
        else:
            for rings in parts:
                for ring in rings:
                    if np.any(np.abs(ring) > MAX_COORDINATE):
                        raise SourceProblem(where, f"a coordinate is beyond +-{MAX_COORDINATE:g} m")
        if not self.check_vertical(where, vertical):
            return
        window = src.window()
        if window is not None:
            allv = np.vstack([ring for rings in parts for ring in rings])
            lo, hi = allv.min(axis=0), allv.max(axis=0)
            if hi[0] < window[0] or lo[0] > window[2] or hi[1] < window[1] or lo[1] > window[3]:
                self.outside += 1
                return
        self._pending.append(_Pending(len(self.volumes), where, parts, vertical, name, identifier))
        self.volumes.append(None)  # filled in by flush(), or left empty if cropped away
        self._pending_vertices += sum(len(ring) for rings in parts for ring in rings)
        if self._pending_vertices >= _FLUSH_VERTICES:
            self.flush()

    def flush(self) -> None:
        """Convert the pending polygons to ENU (one conversion for all), check and crop them."""
        pending, self._pending, self._pending_vertices = self._pending, [], 0
        if not pending:
            return
        rings = [ring for item in pending for rings in item.parts for ring in rings]
        local = self.src.to_local(np.vstack(rings))
        cuts = np.cumsum([len(r) for r in rings])[:-1]
        local_rings = iter(np.split(local, cuts))
        for item in pending:
            parts = [[next(local_rings) for _ in rings] for rings in item.parts]
            self._local_polygon(item, parts)

    def _local_polygon(self, item: _Pending, parts: list) -> None:
        import shapely

        polys = [shapely.Polygon(rings[0], rings[1:]) for rings in parts]
        geom = polys[0] if len(polys) == 1 else shapely.MultiPolygon(polys)
        problem = footprint_problem(geom, self.src)
        if problem:
            if self.src.invalid == "repair":
                geom = shapely.make_valid(geom)
                self.repaired.append(f"{item.where}: {problem}")
            elif not self.invalid(item.where, problem):
                return
        self.area(item.where, geom, item.vertical, item.name, item.identifier, counted=True, slot=item.slot)

    def area(self, where: str, geom, vertical: Vertical, name: str = "", identifier: str = "",
             counted: bool = False, slot: "int | None" = None) -> None:
        """A valid footprint already in ENU metres (a shapely geometry): cropped and kept (at
        ``slot`` of :attr:`volumes`, else at the end)."""
        import shapely

        if not counted:
            self.read += 1
            if not self.check_vertical(where, vertical):
                return
        x0, y0, x1, y1 = self.src.box
        kept = polygons_of(shapely.clip_by_rect(geom, x0, y0, x1, y1))
        if not kept:
            self.outside += 1
            return
        parts = [[list(p.exterior.coords)] + [list(h.coords) for h in p.interiors] for p in kept]
        try:
            parts = normalise_parts(parts)
        except ValueError as exc:  # a sliver the crop left with no area
            raise SourceProblem(where, f"after cropping to the bounds: {exc}") from None
        prism = Prism(parts=parts, ceiling=vertical.ceiling, floor=vertical.floor, reference=vertical.reference,
                      kind=self.src.kind, name=name, identifier=identifier, source=self.src.key)
        if slot is None:
            self.volumes.append(prism)
        else:
            self.volumes[slot] = prism
        self._kept += 1

    def kept(self) -> int:
        """How many volumes are kept so far (after :meth:`flush`)."""
        return self._kept

    # -- circles
    def circle(self, where: str, center, radius: float, vertical: Vertical, name: str = "",
               identifier: str = "") -> None:
        """A disc footprint: ``center`` in the file's coordinates, ``radius`` in metres. Kept
        whole if it meets the crop box, dropped if not."""
        self.read += 1
        src = self.src
        if not (math.isfinite(radius) and radius > 0):
            if not self.invalid(where, f"radius must be > 0, got {fmt(radius)}"):
                return
        c = np.asarray([center], dtype=float)
        if src.geodetic:
            c = src.to_lonlat(c)
            if not np.all(np.isfinite(c)):
                raise SourceProblem(where, f"the centre is outside the domain of crs {src.crs}")
            check_lonlat(c, where)
        if not self.check_vertical(where, vertical):
            return
        window = src.window()
        if window is not None:
            lon, lat = c[0]
            if src.geodetic:  # the radius in degrees, generously
                dlat = radius / 110_000.0
                dlon = radius / (110_000.0 * max(math.cos(math.radians(min(abs(lat), 89.9))), 1e-6))
            else:
                dlat = dlon = radius
            if lon + dlon < window[0] or lon - dlon > window[2] or lat + dlat < window[1] or lat - dlat > window[3]:
                self.outside += 1
                return
        x, y = (float(v) for v in src.to_local(c)[0])
        x0, y0, x1, y1 = src.box
        if math.hypot(x - min(max(x, x0), x1), y - min(max(y, y0), y1)) > radius:
            self.outside += 1
            return
        self.volumes.append(Cylinder(center=(x, y), radius=float(radius), height=vertical.ceiling,
                                     floor=vertical.floor, reference=vertical.reference, kind=src.kind,
                                     name=name, identifier=identifier, source=src.key))
        self._kept += 1

    # -- the end
    def finish(self, what: str = "shapes") -> list:
        """The volumes; the notes for what was left out or mended, or for an empty result."""
        self.flush()
        self.volumes = [v for v in self.volumes if v is not None]
        src = self.src
        if self.repaired:
            src.note(f"{len(self.repaired)} invalid footprint(s) of {src.label} mended with shapely.make_valid "
                     f"(invalid = \"repair\"): {first_few(self.repaired)}")
        if self.left_out:
            src.note(f"{len(self.left_out)} invalid {what} of {src.label} left out (invalid = \"{src.invalid}\"): "
                     f"{first_few(self.left_out)}")
        if not self.volumes and not self.quiet:
            b = src.bounds
            where = (f"the bounds x [{fmt(b.x[0])}, {fmt(b.x[1])}], y [{fmt(b.y[0])}, {fmt(b.y[1])}] "
                     f"widened by {fmt(src.margin)} m")
            if self.read == 0:
                src.note(f"{src.label} holds no {what} to import")
            else:
                read = what[:-1] if self.read == 1 and what.endswith("s") else what
                src.note(f"nothing of {src.label} lies within {where} ({self.read} {read} read, "
                         f"{self.outside} outside)")
        return self.volumes


def first_few(items: list, n: int = 3) -> str:
    more = f"; and {len(items) - n} more" if len(items) > n else ""
    return "; ".join(items[:n]) + more
