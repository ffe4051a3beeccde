"""EUROCAE ED-318 geographical zones: a GeoJSON FeatureCollection of UAS zones.

Each feature's ``properties`` give the zone: ``identifier``, ``name`` (a list of
``{text, lang}``: the English text is taken, else the first), ``type`` (USPACE, PROHIBITED,
REQ_AUTHORIZATION, CONDITIONAL, NO_RESTRICTION). Its ``geometry`` is a ``Polygon``, a
``MultiPolygon``, a ``Point`` with ``extent: {subType: "Circle", radius}`` (a cylinder), or a
``GeometryCollection`` of those; each geometry carries its vertical ``layer``: ``lower``,
``upper`` (numbers; ``null``: unbounded), ``lowerReference``, ``upperReference`` (AGL, AMSL,
WGS84: :mod:`.geozones`) and ``uom`` (``m`` or ``ft``, also the circle radius' unit). A
geometry without a layer spans every altitude.

Zones whose type is in the source's ``zone_types`` are kept, each geometry a volume with
the zone's identifier and name.
"""

from __future__ import annotations

from swarmpath.airspace.sources.common import Collector, Source, SourceProblem, Vertical, number, ring_array
from swarmpath.airspace.sources.geozones import (
    canonical_zone_type, english, limit_notes, limits, unit, wanted_types,
)


def read(src: Source, collector: Collector, document) -> list:
    """The volumes of an ED-318 document (see the module)."""
    wanted = wanted_types(src.spec, src.key)
    features = document.get("features") if isinstance(document, dict) else None
    if not isinstance(features, list):
        raise SourceProblem("", "an ED-318 document is a GeoJSON FeatureCollection: it needs a features list")
    tagged: dict = {}
    for i, feature in enumerate(features):
        where = f"features[{i}]"
        if not isinstance(feature, dict) or not isinstance(feature.get("properties"), dict):
            raise SourceProblem(where, "a zone must be a GeoJSON Feature with properties")
        props = feature["properties"]
        ident = props.get("identifier", feature.get("id"))
        ident = "" if ident is None else str(ident)
        if ident:
            where = f"{where} ({ident})"
        zone_type = props.get("type")
        if not isinstance(zone_type, str):
            raise SourceProblem(where, f"properties.type (the zone type) must be a string, got {zone_type!r}")
        if canonical_zone_type(zone_type) not in wanted:
            continue
        kept = collector.kept()
        tags = geometry(src, collector, where, feature.get("geometry"), english(props.get("name")), ident or where)
        collector.flush()
        if collector.kept() > kept:
            for tag in tags:
                tagged.setdefault(tag, []).append(ident or where)
    limit_notes(src, tagged)
    return collector.finish("zones")


def layer(src: Source, value, where: str) -> tuple[Vertical, set, float]:
    """A geometry's vertical layer: its extent, its notes' tags and its unit (m per unit)."""
    if value is None:
        return Vertical(), set(), 1.0
    if not isinstance(value, dict):
        raise SourceProblem(where, "layer must be an object")
    scale = unit(value.get("uom", "m"), where, "layer.uom")
    vertical, tags = limits(value.get("lower"), value.get("lowerReference"), value.get("upper"),
                            value.get("upperReference"), scale, src.origin, where)
    return vertical, tags, scale


def geometry(src: Source, collector: Collector, where: str, geom, name: str, ident: str) -> set:
    """One zone geometry (a collection: each member); returns the notes' tags."""
    if not isinstance(geom, dict):
        raise SourceProblem(where, "geometry must be a GeoJSON geometry object")
    kind = geom.get("type")
    if kind == "GeometryCollection":
        members = geom.get("geometries")
        if not isinstance(members, list):
            raise SourceProblem(where, "a GeometryCollection needs a list of geometries")
        tags = set()
        for k, member in enumerate(members):
            tags |= geometry(src, collector, f"{where} geometries[{k}]", member, name, ident)
        return tags
    vertical, tags, scale = layer(src, geom.get("layer"), where)
    coords = geom.get("coordinates")
    if kind == "Polygon":
        if not isinstance(coords, list) or not coords:
            raise SourceProblem(where, "a Polygon needs a list of rings")
        collector.polygon(where, [_rings(coords, where)], vertical, name, ident)
    elif kind == "MultiPolygon":
        if not isinstance(coords, list) or not coords:
            raise SourceProblem(where, "a MultiPolygon needs a list of polygons")
        parts = [_rings(p, f"{where} polygon {k}") for k, p in enumerate(coords)]
        collector.polygon(where, parts, vertical, name, ident)
    elif kind == "Point":
        extent = geom.get("extent")
        if not isinstance(extent, dict) or extent.get("subType") != "Circle" or extent.get("radius") is None:
            raise SourceProblem(where, "a Point zone needs extent {subType: \"Circle\", radius}")
        radius = number(extent["radius"], where, "extent.radius") * scale
        collector.circle(where, ring_array([coords], where)[0], radius, vertical, name, ident)
    else:
        raise SourceProblem(where, f"unsupported geometry type {kind!r} (Polygon, MultiPolygon, a circle Point, "
                            "or a GeometryCollection of them)")
    return tags


def _rings(coords, where: str) -> list:
    if not isinstance(coords, list) or not coords:
        raise SourceProblem(where, "a polygon needs a list of rings")
    return [ring_array(ring, where if len(coords) == 1 else f"{where} ring {r}") for r, ring in enumerate(coords)]
