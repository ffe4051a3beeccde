"""A QGroundControl ``.plan`` file's geofence (``geoFence``).

``geoFence.polygons[]``: ``{inclusion, polygon: [[lat, lon], ...]}``; ``geoFence.circles[]``:
``{inclusion, circle: {center: [lat, lon], radius}}`` (metres). QGroundControl writes
latitude first.

* An exclusion fence (``inclusion: false``) is a no-fly volume: a prism, or a cylinder for a
  circle.
* Inclusion fences (``inclusion: true``) say where the drone may fly: everything outside
  their union is no-fly, so they give one prism, the crop box (the bounds widened by the
  margin) minus the union, over every altitude. A circle is approximated there by the
  regular 64-gon inscribed in it, so the allowed area is never larger than the fence.

The plan's mission and rally points are not read; the fences have no altitudes (the volumes
span the whole band).
"""

from __future__ import annotations

from swarmpath.airspace.sources.common import (
    Collector, Source, SourceProblem, Vertical, check_lonlat, footprint_problem, inscribed_polygon, number,
    ring_array,
)


def read(src: Source, collector: Collector, document) -> list:
    """The volumes of a plan's geofence (see the module)."""
    import shapely

    fence = document.get("geoFence") if isinstance(document, dict) else None
    if not isinstance(fence, dict):
        raise SourceProblem("", "a QGroundControl plan needs a geoFence object")
    polygons, circles = fence.get("polygons", []), fence.get("circles", [])
    for what, items in (("polygons", polygons), ("circles", circles)):
        if not isinstance(items, list):
            raise SourceProblem(f"geoFence.{what}", "must be a list")
    inclusions = []  # ENU shapely polygons
    whole = Vertical()
    for i, item in enumerate(polygons):
        where = f"geoFence.polygons[{i}]"
        inclusion = _inclusion(item, where)
        ring = ring_array(item.get("polygon"), where, order="yx")
        if inclusion:
            inclusions.append((where, _local_polygon(src, collector, where, ring)))
        else:
            collector.polygon(where, [[ring]], whole, identifier=where)
    for i, item in enumerate(circles):
        where = f"geoFence.circles[{i}]"
        inclusion = _inclusion(item, where)
        circle = item.get("circle")
        if not isinstance(circle, dict):
            raise SourceProblem(where, "needs a circle object {center: [lat, lon], radius}")
        center = ring_array([circle.get("center")], where, order="yx")
        radius = number(circle.get("radius"), where, "radius") if circle.get("radius") is not None else None
        if radius is None or not radius > 0:
            raise SourceProblem(where, f"radius must be > 0 (m), got {circle.get('radius')!r}")
        if inclusion:
            check_lonlat(center, where)
            c = src.to_local(center)[0]
            inclusions.append((where, shapely.Polygon(inscribed_polygon(c, radius))))
        else:
            collector.circle(where, center[0], radius, whole, identifier=where)
    if inclusions:
        outside(src, collector, [g for _, g in inclusions])
    return collector.finish("fences")


def _inclusion(item, where: str) -> bool:
    if not isinstance(item, dict):
        raise SourceProblem(where, "must be an object")
    value = item.get("inclusion")
    if not isinstance(value, bool):
        raise SourceProblem(where, f"inclusion must be true or false, got {value!r}")
    return value


def _local_polygon(src: Source, collector: Collector, where: str, ring):
    """An inclusion polygon in ENU, checked like any footprint (an invalid one is an error:
    the allowed area must be what the fence says)."""
    import shapely

    distinct = len({(float(x), float(y)) for x, y in ring})
    if distinct < 3:
        raise SourceProblem(where, f"the polygon has {distinct} distinct vertices, a fence needs at least 3")
    check_lonlat(ring, where)
    geom = shapely.Polygon(src.to_local(ring))
    problem = footprint_problem(geom, src)
    if problem:
        raise SourceProblem(where, problem)
    return geom


def outside(src: Source, collector: Collector, inclusions: list) -> None:
    """The no-fly prism outside the inclusion fences: the crop box minus their union."""
    import shapely

    x0, y0, x1, y1 = src.box
    rest = shapely.box(x0, y0, x1, y1).difference(shapely.union_all(inclusions))
    if rest.is_empty or rest.area == 0.0:
        src.note(f"the inclusion fences of {src.label} hold all of the bounds: they add no volume")
        collector.quiet = True
        return
    collector.area("geoFence inclusion", rest, Vertical(), name="outside the inclusion fences",
                   identifier="geoFence.inclusion")
