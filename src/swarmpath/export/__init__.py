"""Export a planned path to autopilot and GIS formats (see ``docs/export.md``).

Formats, by name (the registry :data:`FORMATS`):

* ``qgc``: QGroundControl ``.plan`` JSON (mission of MAV_CMD_NAV_WAYPOINT items, geofence);
* ``wpl``: ``QGC WPL 110`` plain-text waypoint file (QGroundControl, Mission Planner, MAVProxy);
* ``geojson``: RFC 7946 FeatureCollection (path, waypoints, obstacles, zones, radar ranges);
* ``kml``: KML 2.2 document with the same content, for Google Earth and GIS tools;
* ``csv``: ``index, x, y, z, lat, lon, alt`` one row per waypoint.

:func:`export_plan` refuses a plan that cannot be flown as planned
(:class:`InfeasiblePlanError`, reasons from :func:`~swarmpath.export.flyable.flight_problems`)
unless ``allow_infeasible``; the mission formats merge waypoints closer than
``ExportOptions.min_spacing`` where the path stays feasible, and add takeoff and end items on
request.

The local ENU path is converted to WGS-84 around an :class:`~swarmpath.geodesy.Origin`;
altitudes written as absolute are ``origin.alt + z``, relative ones are ``z``.
"""

from __future__ import annotations

from swarmpath.geodesy import Origin, OriginError, parse_origin
from swarmpath.export.formats import (
    DEFAULT_MIN_SPACING,
    FORMATS,
    ExportError,
    ExportOptions,
    ExportReport,
    InfeasiblePlanError,
    export_path,
    export_plan,
    get_format,
    render,
)

__all__ = [
    "DEFAULT_MIN_SPACING",
    "FORMATS",
    "ExportError",
    "ExportOptions",
    "ExportReport",
    "InfeasiblePlanError",
    "Origin",
    "OriginError",
    "export_path",
    "export_plan",
    "get_format",
    "parse_origin",
    "render",
]
