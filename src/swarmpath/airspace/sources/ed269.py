"""EUROCAE ED-269 geographical zones (UAS geozones), JSON.

The document holds ``UASZoneList`` (the standard's JSON; InterUSS's tools also write it as
``features``): zones with ``identifier``, ``name``, ``restriction`` (PROHIBITED,
REQ_AUTHORISATION, CONDITIONAL, NO_RESTRICTION) and ``geometry``, a list of airspace volumes,
each with:

* ``uomDimensions``: ``M`` or ``FT`` (the unit of the limits and of a circle's radius);
* ``lowerLimit`` / ``upperLimit``: numbers or numeric strings; ``null`` is unbounded;
* ``lowerVerticalReference`` / ``upperVerticalReference``: AGL, AMSL (or WGS84), see
  :mod:`.geozones`;
* ``horizontalProjection``: a GeoJSON ``Polygon`` (``coordinates``: rings of ``[lon, lat]``)
  or a ``Circle`` (``center``: ``[lon, lat]``, in GeoJSON's order as InterUSS reads it, and
  ``radius``).

Each volume of a zone whose restriction is in the source's ``zone_types`` becomes a volume
with the zone's identifier and name.
"""

from __future__ import annotations

from swarmpath.airspace.sources.common import Collector, Source, SourceProblem, number, ring_array
from swarmpath.airspace.sources.geozones import canonical_zone_type, limit_notes, limits, unit, wanted_types


def read(src: Source, collector: Collector, document) -> list:
    """The volumes of an ED-269 document (see the module)."""
    wanted = wanted_types(src.spec, src.key)
    member = "UASZoneList" if isinstance(document, dict) and "UASZoneList" in document else "features"
    zones = document.get(member) if isinstance(document, dict) else None
    if not isinstance(zones, list):
        raise SourceProblem("", "an ED-269 document needs a UASZoneList list of zones")
    tagged: dict = {}
    for i, zone in enumerate(zones):
        where = f"{member}[{i}]"
        if not isinstance(zone, dict):
            raise SourceProblem(where, "a zone must be an object")
        ident = zone.get("identifier")
        ident = "" if ident is None else str(ident)
        if ident:
            where = f"{where} ({ident})"
        restriction = zone.get("restriction")
        if not isinstance(restriction, str):
            raise SourceProblem(where, f"restriction must be a string, got {restriction!r}")
        name = zone.get("name")
        name = name if isinstance(name, str) else ""
        if canonical_zone_type(restriction) not in wanted:
            continue
        volumes = zone.get("geometry")
        if not isinstance(volumes, list) or not volumes:
            raise SourceProblem(where, "geometry must be a non-empty list of airspace volumes")
        for j, volume in enumerate(volumes):
            kept = collector.kept()
            tags = airspace_volume(src, collector, f"{where} geometry[{j}]", volume, name, ident or where)
            collector.flush()
            if collector.kept() > kept:
                for tag in tags:
                    tagged.setdefault(tag, []).append(ident or where)
    limit_notes(src, tagged)
    return collector.finish("zones")


def airspace_volume(src: Source, collector: Collector, where: str, volume, name: str, ident: str) -> set:
    """One of a zone's airspace volumes; returns its notes' tags (:func:`.geozones.limits`)."""
    if not isinstance(volume, dict):
        raise SourceProblem(where, "an airspace volume must be an object")
    for k in ("uomDimensions", "horizontalProjection"):
        if k not in volume:
            raise SourceProblem(where, f"missing {k}")
    scale = unit(volume["uomDimensions"], where, "uomDimensions")
    vertical, tags = limits(volume.get("lowerLimit"), volume.get("lowerVerticalReference"),
                            volume.get("upperLimit"), volume.get("upperVerticalReference"),
                            scale, src.origin, where)
    projection = volume["horizontalProjection"]
    if not isinstance(projection, dict):
        raise SourceProblem(where, "horizontalProjection must be an object")
    kind = projection.get("type")
    if kind == "Polygon":
        coords = projection.get("coordinates")
        if not isinstance(coords, list) or not coords:
            raise SourceProblem(where, "a Polygon needs coordinates: a list of rings of [lon, lat]")
        rings = [ring_array(ring, where if len(coords) == 1 else f"{where} ring {r}") for r, ring in enumerate(coords)]
        collector.polygon(where, [rings], vertical, name, ident)
    elif kind == "Circle":
        center = projection.get("center")
        if projection.get("radius") is None:
            raise SourceProblem(where, "a Circle needs a radius")
        radius = number(projection["radius"], where, "radius") * scale
        collector.circle(where, ring_array([center], where)[0], radius, vertical, name, ident)
    else:
        raise SourceProblem(where, f"horizontalProjection type must be Polygon or Circle, got {kind!r}")
    return tags
