"""GeoJSON (RFC 7946): a FeatureCollection, a Feature or a bare geometry.

Shapes: ``Polygon`` and ``MultiPolygon`` (prisms, holes kept), ``Point`` with a ``radius``
property in metres (a cylinder), ``GeometryCollection`` (each member on its own); a feature
without a geometry (``null``) is skipped. Coordinates are longitude, latitude on WGS-84
unless the source's ``crs`` (or the file's old-style ``crs`` member) says otherwise
(``"local"``: ENU metres).

Per feature, from its ``properties`` (a number or a numeric string; ``null`` or absent: the
source's key of the same name, else unbounded):

* ``floor``: the bottom (m), default ``-inf`` (on the ground);
* ``ceiling``, or ``height`` (the same, for buildings): the top (m), default ``inf``;
* ``altitude_reference``: ``"ground"`` or ``"origin"`` (default: the source's, else the
  scenario's);
* ``radius``: a Point's radius (m);
* ``name``, ``id`` (or the feature's own ``id``): the volume's name and identifier (default
  identifier: the feature's place in the file, ``features[3]``).
"""

from __future__ import annotations

import math

from swarmpath.airspace.sources.common import Collector, Source, SourceProblem, Vertical, number, ring_array

_UNSUPPORTED = "Polygon, MultiPolygon, GeometryCollection, or a Point with a radius property"


def read(src: Source, collector: Collector, document) -> list:
    """The volumes of a GeoJSON document (see the module)."""
    for where, geometry, props, ident in features(document):
        shape(src, collector, where, geometry, props, ident)
    return collector.finish("features")


def features(document):
    """``(where, geometry, properties, identifier)`` for each feature of the document."""
    if not isinstance(document, dict):
        raise SourceProblem("", f"expected a GeoJSON object, got a JSON {type(document).__name__}")
    kind = document.get("type")
    if kind == "FeatureCollection":
        items = document.get("features")
        if not isinstance(items, list):
            raise SourceProblem("", "a FeatureCollection needs a list of features")
        for i, feature in enumerate(items):
            yield feature_parts(feature, f"features[{i}]")
    elif kind == "Feature":
        yield feature_parts(document, "feature")
    elif isinstance(kind, str):
        yield "geometry", document, {}, "geometry"
    else:
        raise SourceProblem("", "not a GeoJSON object (no \"type\" member)")


def feature_parts(feature, where: str):
    if not isinstance(feature, dict) or feature.get("type") != "Feature":
        raise SourceProblem(where, "expected a GeoJSON Feature (an object with \"type\": \"Feature\")")
    props = feature.get("properties") or {}
    if not isinstance(props, dict):
        raise SourceProblem(where, "properties must be an object")
    ident = props.get("id", feature.get("id"))
    ident = "" if ident is None else str(ident)
    label = f"{where} ({ident})" if ident else where
    return label, feature.get("geometry"), props, ident or where


def vertical(src: Source, props: dict, where: str) -> Vertical:
    """The feature's floor, ceiling and altitude reference (see the module)."""
    spec = src.spec
    if props.get("ceiling") is not None and props.get("height") is not None:
        raise SourceProblem(where, "give the property ceiling or height, not both")
    top = "ceiling" if props.get("ceiling") is not None else "height"
    floor = _value(props.get("floor"), spec.get("floor", -math.inf), where, "property floor")
    ceiling = _value(props.get(top), spec.get("ceiling", math.inf), where, f"property {top}")
    reference = props.get("altitude_reference")
    if reference is None:
        reference = spec.get("altitude_reference")
    elif not isinstance(reference, str):
        raise SourceProblem(where, f"property altitude_reference must be a string, got {reference!r}")
    return Vertical(floor, ceiling, reference)


def _value(value, default, where, what) -> float:
    return float(default) if value is None else number(value, where, what)


def shape(src: Source, collector: Collector, where: str, geometry, props: dict, ident: str) -> None:
    """One geometry of a feature, handed to the collector."""
    if geometry is None:
        return  # an unlocated feature: nothing to avoid
    if not isinstance(geometry, dict) or not isinstance(geometry.get("type"), str):
        raise SourceProblem(where, "geometry must be a GeoJSON geometry object or null")
    kind = geometry["type"]
    name = props.get("name")
    name = "" if name is None else str(name)
    if kind == "GeometryCollection":
        members = geometry.get("geometries")
        if not isinstance(members, list):
            raise SourceProblem(where, "a GeometryCollection needs a list of geometries")
        for k, member in enumerate(members):
            shape(src, collector, f"{where} geometries[{k}]", member, props, ident)
        return
    coords = geometry.get("coordinates")
    v = vertical(src, props, where)
    if kind == "Polygon":
        collector.polygon(where, [polygon_rings(coords, where)], v, name, ident)
    elif kind == "MultiPolygon":
        if not isinstance(coords, list) or not coords:
            raise SourceProblem(where, "a MultiPolygon needs a list of polygons")
        parts = [polygon_rings(p, f"{where} polygon {k}") for k, p in enumerate(coords)]
        collector.polygon(where, parts, v, name, ident)
    elif kind == "Point":
        if props.get("radius") is None:
            raise SourceProblem(where, "a Point needs a radius property (m) to be a cylinder")
        radius = number(props["radius"], where, "property radius")
        center = ring_array([coords], where)
        collector.circle(where, center[0], radius, v, name, ident)
    else:
        raise SourceProblem(where, f"unsupported geometry type {kind!r} (supported: {_UNSUPPORTED})")


def polygon_rings(coords, where: str) -> list:
    """A GeoJSON polygon's rings (exterior, then holes) as arrays."""
    if not isinstance(coords, list) or not coords:
        raise SourceProblem(where, "a Polygon needs a list of rings")
    return [ring_array(ring, f"{where} ring {r}" if len(coords) > 1 else where) for r, ring in enumerate(coords)]
