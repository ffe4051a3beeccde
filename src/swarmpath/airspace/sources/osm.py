"""OpenStreetMap buildings from an ``.osm.pbf`` or ``.osm`` (XML) file, read with pyosmium.

The file is streamed (osmium's area assembler: closed ways and multipolygon relations
tagged ``building=*``, except ``building=no``; ``building:part`` outlines are not read). Each
footprint, its outer rings with their inner rings, becomes a prism standing on the ground
(reference ``"ground"``):

* ceiling: ``height`` (``12``, ``12.13 m``, ``40 ft``, ``40'``, ``12'6"``), else
  ``building:levels`` x ``level_height`` (3 m), else the source's ``default_height`` (10 m);
  an estimated ceiling (no ``height``) that is not above the floor becomes the floor plus
  ``default_height`` (a church's dome tagged with ``min_height`` only);
* floor: ``min_height``, else ``building:min_level`` x ``level_height``, else on the ground;
* identifier ``way/123`` or ``relation/45``, name from ``name``.

A building whose footprint osmium cannot assemble (a self-intersecting or unclosed ring) is
an invalid shape: an error naming it, or with the source's ``invalid = "repair"`` mended with
``shapely.make_valid``, or with ``"skip"`` left out (notes say which). A building cut at the
edge of the data (some of its nodes missing from the file) cannot be drawn and is left out,
with a note when it is near the bounds; a multipolygon relation with missing member ways is
left out silently (osmium does not say which).
"""

from __future__ import annotations

import math
import re

import numpy as np

from swarmpath.airspace.sources.common import (
    FEET, Collector, Source, SourceProblem, Vertical, first_few, footprint_problem,
)

DEFAULT_HEIGHT = 10.0
"""``default_height``: a building's height (m) when it has neither ``height`` nor
``building:levels`` (about three storeys; set it for the place, e.g. 25 m in a city centre)."""

LEVEL_HEIGHT = 3.0
"""``level_height``: metres per storey for ``building:levels`` and ``building:min_level``."""

_METRES = re.compile(r"(\d+(?:\.\d*)?|\.\d+)\s*(?:m|metres?|meters?)?")
_FEET = re.compile(r"(\d+(?:\.\d*)?|\.\d+)\s*(?:ft|feet|foot|')")
_FEET_INCHES = re.compile(r"(\d+)\s*'\s*(\d+(?:\.\d*)?)\s*(?:\"|''|in)")


def length(text: str) -> "float | None":
    """An OSM length tag in metres: ``12``, ``12.13 m``, ``12,5``, ``40 ft``, ``40'``,
    ``12'6"``; None if it is none of those."""
    s = text.strip().lower().replace(",", ".")
    m = _METRES.fullmatch(s)
    if m:
        return float(m.group(1))
    m = _FEET.fullmatch(s)
    if m:
        return float(m.group(1)) * FEET
    m = _FEET_INCHES.fullmatch(s)
    if m:
        return (float(m.group(1)) + float(m.group(2)) / 12.0) * FEET
    return None


def count(text: str) -> "float | None":
    """A storey count (``5``, ``3.5``); None otherwise."""
    s = text.strip().replace(",", ".")
    try:
        v = float(s)
    except ValueError:
        return None
    return v if math.isfinite(v) and v >= 0 else None


class _Heights:
    """Reads a building's floor and ceiling from its tags, remembering unreadable tags."""

    def __init__(self, spec: dict) -> None:
        self.default = float(spec.get("default_height", DEFAULT_HEIGHT))
        self.level = float(spec.get("level_height", LEVEL_HEIGHT))
        self.unreadable: list[str] = []

    def vertical(self, tags, label: str) -> Vertical:
        floor = self._tag(tags, "min_height", label, length)
        if floor is None:
            levels = self._tag(tags, "building:min_level", label, count)
            floor = -math.inf if levels is None else levels * self.level
        ceiling = self._tag(tags, "height", label, length)
        if ceiling is None:  # estimated: never at or below the floor (a dome on a church: min_height only)
            levels = self._tag(tags, "building:levels", label, count)
            ceiling = self.default if levels is None else levels * self.level
            if not ceiling > floor:
                ceiling = floor + self.default
        return Vertical(floor, ceiling, "ground")

    def _tag(self, tags, key: str, label: str, parse):
        text = tags.get(key)
        if text is None:
            return None
        value = parse(text)
        if value is None:
            self.unreadable.append(f"{label} {key}={text!r}")
        return value


def read(src: Source, collector: Collector) -> list:
    """The buildings of an OSM file as volumes (see the module)."""
    import osmium

    heights = _Heights(src.spec)
    window = src.window()
    cut, broken, unreadable = [], [], []
    processor = (osmium.FileProcessor(str(src.path))
                 .with_areas(osmium.filter.KeyFilter("building"))
                 .with_filter(osmium.filter.KeyFilter("building")))
    try:
        for obj in processor:
            if obj.is_area():
                if obj.tags.get("building") == "no":
                    continue
                kind = "way" if obj.from_way() else "relation"
                ident = f"{kind}/{obj.orig_id()}"
                name = obj.tags.get("name", "")
                label = f'{ident} "{name}"' if name else ident
                parts = footprint(obj)
                if not parts:
                    broken.append((kind, obj.orig_id(), label, name, dict(obj.tags)))
                    continue
                before, seen = len(heights.unreadable), collector.outside
                collector.polygon(label, parts, heights.vertical(obj.tags, label), name, ident)
                if collector.outside == seen:  # near the bounds: its unreadable tags matter
                    unreadable += heights.unreadable[before:]
            elif obj.is_way() and obj.tags.get("building") != "no":
                known = _cut_near(obj, window)
                if known is not None:
                    cut.append((f"way/{obj.id}", known))
    except RuntimeError as exc:  # osmium: not OSM data, truncated, unknown format
        raise SourceProblem("", f"cannot read as OpenStreetMap data: {_one_line(exc)}") from None
    if broken:
        _unassembled(src, collector, heights, broken)
    if unreadable:
        src.note(f"{len(unreadable)} tag(s) of buildings in {src.label} are not a length or a count, "
                 f"building:levels or default_height used instead: {first_few(unreadable)}")
    cut = _inside(src, cut)
    if cut:
        src.note(f"{len(cut)} building(s) of {src.label} near the bounds are cut at the edge of the data (nodes "
                 f"missing from the file) and left out: {', '.join(cut[:5])}{' ...' if len(cut) > 5 else ''}")
    return collector.finish("buildings")


def footprint(area) -> list:
    """An osmium area's parts: per outer ring, the ring and its inner rings, ``(N, 2)``
    arrays of longitude, latitude without the closing vertex."""
    parts = []
    for outer in area.outer_rings():
        rings = [_ring(outer)] + [_ring(inner) for inner in area.inner_rings(outer)]
        parts.append(rings)
    return parts


def _ring(ring) -> np.ndarray:
    a = np.array([(n.lon, n.lat) for n in ring], dtype=float).reshape(-1, 2)
    return a[:-1] if len(a) > 1 and np.array_equal(a[0], a[-1]) else a


def _cut_near(way, window) -> "np.ndarray | None":
    """A way that lacks some node locations: the longitudes, latitudes of those it has, if
    one is inside the window; None otherwise."""
    locations = [n.location for n in way.nodes]
    valid = np.array([(loc.lon, loc.lat) for loc in locations if loc.valid()], dtype=float).reshape(-1, 2)
    if len(valid) == len(locations) or len(valid) == 0:
        return None
    if window is not None and not np.any((window[0] <= valid[:, 0]) & (valid[:, 0] <= window[2])
                                         & (window[1] <= valid[:, 1]) & (valid[:, 1] <= window[3])):
        return None
    return valid


def _inside(src: Source, cut: list) -> list:
    """The cut ways with a known node inside the crop box (exactly, in ENU)."""
    x0, y0, x1, y1 = src.box
    out = []
    for ident, lonlat in cut:
        xy = src.to_local(lonlat)
        if np.any((x0 <= xy[:, 0]) & (xy[:, 0] <= x1) & (y0 <= xy[:, 1]) & (xy[:, 1] <= y1)):
            out.append(ident)
    return out


def _unassembled(src: Source, collector: Collector, heights: _Heights, broken: list) -> None:
    """Buildings osmium could not assemble (no outer ring): their ways' lines are read in a
    second pass, so they are placed (only those near the bounds count) and, for
    ``invalid = "repair"``, mended."""
    import osmium
    import shapely

    relations = {ref for kind, ref, *_ in broken if kind == "relation"}
    members: dict[int, list[int]] = {}
    if relations:
        for obj in osmium.FileProcessor(str(src.path)).with_filter(
                osmium.filter.IdFilter(relations).enable_for(osmium.osm.RELATION)):
            if obj.is_relation():
                members[obj.id] = [m.ref for m in obj.members if m.type == "w"]
    wanted = {ref for kind, ref, *_ in broken if kind == "way"} | {w for ws in members.values() for w in ws}
    lines: dict[int, np.ndarray] = {}
    for obj in osmium.FileProcessor(str(src.path)).with_locations().with_filter(
            osmium.filter.IdFilter(wanted).enable_for(osmium.osm.WAY)):
        if obj.is_way() and obj.id in wanted:
            lines[obj.id] = np.array([(n.lon, n.lat) for n in obj.nodes if n.location.valid()], dtype=float)
    for kind, ref, label, name, tags in broken:
        refs = [ref] if kind == "way" else members.get(ref, [])
        ways = [lines[w] for w in refs if w in lines]
        ways = [w for w in ways if len(w) >= 2]
        if not ways:
            continue
        pts = np.vstack(ways)
        window = src.window()
        if window is not None and (pts[:, 0].max() < window[0] or pts[:, 0].min() > window[2]
                                   or pts[:, 1].max() < window[1] or pts[:, 1].min() > window[3]):
            collector.read += 1
            collector.outside += 1
            continue
        local = [src.to_local(w) for w in ways]
        area = shapely.build_area(shapely.MultiLineString([w for w in local]))
        if kind == "way":
            ring = local[0][:-1] if np.array_equal(local[0][0], local[0][-1]) else local[0]
            geom = shapely.Polygon(ring) if len(ring) >= 3 else area
        else:
            geom = area
        problem = footprint_problem(geom, src) if not geom.is_empty else ""
        if geom.is_empty or not problem:
            problem = "osmium could not assemble its footprint (rings that are not closed, or that cross)"
        collector.read += 1
        vertical = heights.vertical(tags, label)
        if src.invalid == "repair" and not shapely.make_valid(geom).is_empty:
            if collector.check_vertical(label, vertical):
                collector.repaired.append(f"{label}: {problem}")
                collector.area(label, shapely.make_valid(geom), vertical, name, f"{kind}/{ref}", counted=True)
        else:
            collector.invalid(label, problem)


def _one_line(exc) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__
