"""The five export formats and their registry.

Every writer takes a :class:`_Geo` (the path and the scenario in both ENU and geodetic
coordinates) and returns the file's text; :func:`export_path` then writes it atomically with
:mod:`swarmpath.io`, so a failed export never leaves a partial file.

Altitude reference: ENU ``z`` is height above the origin's altitude. Fields in a relative-
altitude frame (QGC / WPL frame 3, ``MAV_FRAME_GLOBAL_RELATIVE_ALT``, altitude above home)
carry ``z``; absolute fields (home position, GeoJSON / KML coordinates, CSV ``alt``) carry
``origin.alt + z``. Home is the ground point below the first waypoint at the origin's
altitude (``z = 0``), so "above home" and "above the origin" are the same number.

Over terrain (a scenario with ``[terrain]``) the autopilot formats carry absolute altitudes
instead: QGC items in ``MAV_FRAME_GLOBAL`` (frame 0, QGC altitude mode 2, AMSL) and WPL rows
in frame 0, each ``origin.alt + z``, with home on the ground under the start. The plan's
ground clearance was checked against the scenario's map, so the heights that were checked
are the ones flown; a terrain-following frame (MAV_FRAME_GLOBAL_TERRAIN_ALT, 10) would have
the vehicle add its own terrain data instead (docs/export.md says what it needs).

The mission formats (``qgc``, ``wpl``) write the path with consecutive points closer than
``ExportOptions.min_spacing`` merged where it stays feasible, and optionally a NAV_TAKEOFF
first and a NAV_LAND or NAV_RETURN_TO_LAUNCH last; the geofence leaves a volume out by one
rule for circles and polygons (:func:`swarmpath.export.flyable.fence_verdict`).
:func:`export_plan` writes only a plan that can be flown as planned, unless told otherwise.
"""

from __future__ import annotations

import csv
import io
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from swarmpath.airspace.volumes import Cylinder
from swarmpath.errors import UserError
from swarmpath.geodesy import Origin, local_to_geodetic
from swarmpath.io import dumps_strict

if TYPE_CHECKING:  # pragma: no cover
    from swarmpath.planner import PlanResult
    from swarmpath.scenario import Scenario

__all__ = [
    "FORMATS",
    "ExportError",
    "ExportOptions",
    "ExportReport",
    "Format",
    "export_path",
    "export_plan",
    "get_format",
    "render",
]

# MAVLink numbers used below (common.xml).
MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_RETURN_TO_LAUNCH = 20
MAV_CMD_NAV_LAND = 21
MAV_CMD_NAV_TAKEOFF = 22
MAV_FRAME_GLOBAL = 0
MAV_FRAME_MISSION = 2  # an item without a position (return to launch), as QGroundControl writes it
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
QGC_ALTITUDE_RELATIVE, QGC_ALTITUDE_AMSL = 1, 2  # QGC's AltitudeMode / globalPlanAltitudeMode
FIRMWARE = {"px4": 12, "ardupilot": 3}  # MAV_AUTOPILOT_PX4, MAV_AUTOPILOT_ARDUPILOTMEGA
VEHICLE = {"multirotor": 2, "fixedwing": 1}  # MAV_TYPE_QUADROTOR, MAV_TYPE_FIXED_WING
CIRCLE_VERTICES = 64  # circle approximations in GeoJSON / KML (max chord error R (1 - cos(pi/64)) ~ 0.1 % of R)
MISSION_FORMATS = ("qgc", "wpl")  # the autopilot formats: mission items, spacing, takeoff and end items
DEFAULT_MIN_SPACING = 5.0
"""Metres: consecutive mission items closer than this are merged where the path stays feasible
(docs/export.md). Well under the acceptance radius an autopilot reaches a waypoint within."""
END_ITEMS = ("none", "return", "land")


class ExportError(UserError, ValueError):
    """Bad export request (format, option, missing origin); one-line message."""


class InfeasiblePlanError(ExportError):
    """The plan cannot be flown as planned (infeasible, off the map, a takeoff or landing through
    a volume) and ``allow_infeasible`` was not given; ``problems`` says why. The commands turn it
    into exit status 3 (``swarmpath.errors.EXIT_INFEASIBLE``) with nothing written."""

    def __init__(self, problems) -> None:
        self.problems = tuple(problems)
        super().__init__("; ".join(self.problems))


def _positive(v) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v) and v > 0


@dataclass(frozen=True)
class ExportOptions:
    """Settings of the autopilot formats (``qgc``, ``wpl``; the other formats use none of them):
    ``firmware``, ``vehicle`` and the speeds are QGroundControl's; ``min_spacing`` (m, 0: off),
    ``takeoff`` (``None``: no takeoff item; ``"start"``: a NAV_TAKEOFF to the start's height;
    a number: to that many metres above home) and ``end`` (``none``, ``return``, ``land``) shape
    the mission items of both."""

    firmware: str = "px4"  # px4 | ardupilot
    vehicle: str = "multirotor"  # multirotor | fixedwing
    cruise_speed: float = 15.0  # m/s, fixed-wing / forward-flight speed QGC plans with
    hover_speed: float = 5.0  # m/s, multirotor speed QGC plans with
    min_spacing: float = DEFAULT_MIN_SPACING  # m between consecutive mission items; 0: every waypoint
    takeoff: "float | str | None" = None  # None | "start" | metres above home
    end: str = "none"  # none | return | land

    def __post_init__(self) -> None:
        if self.firmware not in FIRMWARE:
            raise ExportError(f"--firmware: must be one of {', '.join(FIRMWARE)}, got {self.firmware!r}")
        if self.vehicle not in VEHICLE:
            raise ExportError(f"--vehicle: must be one of {', '.join(VEHICLE)}, got {self.vehicle!r}")
        for name in ("cruise_speed", "hover_speed"):
            v = getattr(self, name)
            if not _positive(v):
                raise ExportError(f"--{name.replace('_', '-')}: must be a positive number of m/s, got {v!r}")
        v = self.min_spacing
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
            raise ExportError(f"--min-spacing: must be a number of metres >= 0 (0: off), got {v!r}")
        if self.takeoff is not None and self.takeoff != "start" and not _positive(self.takeoff):
            raise ExportError(f"--takeoff: must be a positive number of metres above home, got {self.takeoff!r}")
        if self.end not in END_ITEMS:
            raise ExportError(f"--end: must be one of {', '.join(END_ITEMS)}, got {self.end!r}")


@dataclass(frozen=True)
class ExportReport:
    path: Path
    format: str
    notes: tuple[str, ...] = ()
    problems: tuple[str, ...] = ()  # why the plan is not flyable as planned (exported with allow_infeasible)


@dataclass
class _Geo:
    """Everything a writer needs, converted once."""

    scenario: "Scenario"
    origin: Origin
    xyz: np.ndarray  # (M, 3) ENU
    lat: np.ndarray
    lon: np.ndarray
    alt: np.ndarray  # origin.alt + z
    options: ExportOptions
    meta: dict
    notes: list[str] = field(default_factory=list)

    @property
    def absolute(self) -> bool:
        """Over terrain the autopilot formats fly absolute altitudes (AMSL, origin.alt + z)."""
        return self.scenario.terrain is not None

    def home(self) -> tuple[float, float, float]:
        """``(lat, lon, alt)`` of home: under the start, on the ground (terrain) or at the origin's altitude."""
        x, y = float(self.xyz[0, 0]), float(self.xyz[0, 1])
        ground = float(self.scenario.ground(x, y)) if self.absolute else 0.0
        return self.point([x, y, ground])

    def circle(self, cx: float, cy: float, radius: float, z: float = 0.0):
        """Closed counter-clockwise ring ``[(lon, lat, alt), ...]`` approximating a horizontal circle."""
        theta = np.linspace(0.0, 2.0 * np.pi, CIRCLE_VERTICES + 1)
        theta[-1] = 0.0  # close the ring exactly
        ring = np.stack([cx + radius * np.cos(theta), cy + radius * np.sin(theta), np.full_like(theta, z)], axis=1)
        lat, lon, alt = local_to_geodetic(self.origin, ring)
        return list(zip(lon.tolist(), lat.tolist(), alt.tolist()))

    def footprints(self, prisms) -> list:
        """Per prism, per part, per ring: the closed ring ``[(lon, lat, alt), ...]`` of its
        vertices at ENU z = 0 (``alt`` = the origin's), orientation kept (exteriors
        counter-clockwise, holes clockwise). One conversion for all of them."""
        rings = [np.asarray(r, dtype=float) for p in prisms for part in p.parts for r in part]
        if not rings:
            return []
        xy = np.concatenate([np.vstack([r, r[:1]]) for r in rings])
        lat, lon, alt = local_to_geodetic(self.origin, np.column_stack([xy, np.zeros(len(xy))]))
        ll = list(zip(lon.tolist(), lat.tolist(), alt.tolist()))
        out, at = [], 0
        for p in prisms:
            parts = []
            for part in p.parts:
                ring_list = []
                for r in part:
                    ring_list.append(ll[at:at + len(r) + 1])
                    at += len(r) + 1
                parts.append(ring_list)
            out.append(parts)
        return out

    def point(self, xyz) -> tuple[float, float, float]:
        """``(lat, lon, alt)`` of one ENU point."""
        lat, lon, alt = local_to_geodetic(self.origin, np.asarray(xyz, dtype=float))
        return float(lat), float(lon), float(alt)

    def role(self, i: int) -> str:
        return "start" if i == 0 else "goal" if i == len(self.xyz) - 1 else "waypoint"


@dataclass(frozen=True)
class Format:
    name: str
    extension: str
    description: str
    write: Callable[[_Geo], str]


# --------------------------------------------------------------------------- QGroundControl .plan


def _geofence(geo: _Geo) -> tuple[list[dict], list[dict]]:
    """The geofence: every volume as a QGroundControl exclusion circle (a cylinder) or
    exclusion polygons (a polygon volume), obstacles first then no-fly zones, unless
    :func:`~swarmpath.export.flyable.fence_verdict` leaves it out (one rule for both: the path
    enters its footprint and every leg within D + C of it clears its ceiling or floor by D + C).
    A part with holes becomes several polygons without holes that cover it exactly (QGC's
    polygons have none: :func:`swarmpath.airspace.footprints.hole_free_pieces`), so a hole
    stays open to fly in. Polygon vertices ``[lat, lon]``, clockwise (the winding
    QGroundControl keeps its polygons in), the first not repeated. Notes name what is left out,
    what the path crosses, and why."""
    from swarmpath.airspace.footprints import hole_free_pieces
    from swarmpath.export.flyable import fence_verdict, volume_legs

    table = volume_legs(geo.scenario, geo.xyz)
    left_out = {"over": [], "under": [], "over and under": []}
    entered, near, holed = [], [], []
    circles, rings = [], []
    for k, v in enumerate(table.volumes):
        keep, why = fence_verdict(table, k)
        label = table.labels[k]
        if not keep:
            left_out[why].append(label)
            continue
        if why == "enters":
            entered.append(label)
        elif why == "near":
            near.append(label)
        if isinstance(v, Cylinder):
            lat, lon, _ = geo.point([v.center[0], v.center[1], 0.0])
            circles.append({"circle": {"center": [lat, lon], "radius": v.radius}, "inclusion": False, "version": 1})
            continue
        if any(len(part) > 1 for part in v.parts):
            holed.append(label)
        for part in v.parts:
            rings += hole_free_pieces(part)

    def it(labels, one="it", many="them"):
        return one if len(labels) == 1 else many

    for why, labels in left_out.items():
        if labels:
            geo.notes.append(f"{_listed(labels)} left out of the geofence: the path flies {why} {it(labels)} "
                             "(at least D + C clear)")
    if entered:
        geo.notes.append(f"{_listed(entered)}: the path crosses {it(entered)} without clearing the ceiling or floor "
                         "by D + C (plan not feasible); kept in the geofence")
    if near:
        geo.notes.append(f"{_listed(near)}: kept in the geofence, though the path crosses {it(near, 'its', 'their')} "
                         f"footprint{'' if len(near) == 1 else 's'} clear of {it(near)}: another leg passes within "
                         f"D + C of {it(near)} less than D + C above or below; the drone will meet this fence")
    if holed:
        geo.notes.append(f"{_listed(holed)}: with holes, written as several fence polygons that cover "
                         f"{it(holed, 'it', 'each')} exactly (QGroundControl's polygons have no holes)")
    polygons = []
    if rings:
        xy = np.concatenate(rings)
        lat, lon, _ = local_to_geodetic(geo.origin, np.column_stack([xy, np.zeros(len(xy))]))
        at = 0
        for r in rings:
            n = len(r)
            ll = [[la, lo] for la, lo in zip(lat[at:at + n].tolist(), lon[at:at + n].tolist())]
            at += n
            polygons.append({"inclusion": False, "polygon": ll[::-1], "version": 1})  # counter-clockwise -> clockwise
    return circles, polygons


def _listed(labels, most: int = 5) -> str:
    """``a, b and c``; past ``most`` names, ``a, b, c, d, e and N more``."""
    from swarmpath.export.flyable import listed

    return listed(labels, most)


@dataclass(frozen=True)
class _Item:
    """One mission item: a MAVLink command at a position (``alt`` in the item's frame: above
    home in the relative frame, AMSL over terrain), or without one (``alt`` None: return to
    launch)."""

    command: int
    lat: float = 0.0
    lon: float = 0.0
    alt: "float | None" = None


def _mission_items(geo: _Geo) -> list[_Item]:
    """The mission: optionally a NAV_TAKEOFF at home (to the start's height, which it then
    replaces, or to ``takeoff`` metres above home, the start following straight above it),
    a NAV_WAYPOINT per point of the (spaced) path, then optionally NAV_RETURN_TO_LAUNCH or a
    NAV_LAND at the goal (on the ground under it: 0 above home without terrain, origin alt +
    ground over terrain). A takeoff has the start's latitude and longitude and a landing the
    goal's, so the climb and the descent are vertical."""
    heights = geo.alt if geo.absolute else geo.xyz[:, 2]  # AMSL over terrain, else above home
    points = list(zip(geo.lat.tolist(), geo.lon.tolist(), heights.tolist()))
    items = []
    opts = geo.options
    if opts.takeoff is not None:
        x0, y0, z0 = (float(v) for v in geo.xyz[0])
        ground = float(geo.scenario.ground(x0, y0)) if geo.absolute else 0.0
        above = z0 - ground  # the start's height above home
        target = above if opts.takeoff == "start" else float(opts.takeoff)  # check_takeoff: not above the start
        if above - target < max(opts.min_spacing, 1e-9):  # to the start itself: the takeoff replaces its item
            lat, lon, alt = points.pop(0)
            items.append(_Item(MAV_CMD_NAV_TAKEOFF, lat, lon, alt))
            merged = "" if opts.takeoff == "start" else \
                f"; {target:g} m is within the minimum spacing {opts.min_spacing:g} m of it"
            geo.notes.append(f"takeoff: NAV_TAKEOFF at home, straight up to the start ({above:g} m above home{merged})")
        else:
            lat, lon, _ = points[0]  # straight under the start (the drone climbs vertically)
            items.append(_Item(MAV_CMD_NAV_TAKEOFF, lat, lon, geo.origin.alt + ground + target if geo.absolute else target))
            geo.notes.append(f"takeoff: NAV_TAKEOFF at home to {target:g} m above home, then straight up to the start "
                             f"({above:g} m above home)")
    items += [_Item(MAV_CMD_NAV_WAYPOINT, lat, lon, alt) for lat, lon, alt in points]
    if opts.end == "land":
        xg, yg, zg = (float(v) for v in geo.xyz[-1])
        ground = float(geo.scenario.ground(xg, yg)) if geo.absolute else 0.0
        lat, lon, _ = points[-1]  # straight under the goal (the drone descends vertically)
        items.append(_Item(MAV_CMD_NAV_LAND, lat, lon, geo.origin.alt + ground if geo.absolute else 0.0))
        geo.notes.append(f"end: NAV_LAND at the goal, straight down from {zg - ground:g} m above the ground")
    elif opts.end == "return":
        items.append(_Item(MAV_CMD_NAV_RETURN_TO_LAUNCH))
        geo.notes.append(_return_note(geo))
    return items


def _return_note(geo: _Geo) -> str:
    """What a return to launch flies: the autopilot's own leg home, which the plan did not check."""
    from swarmpath.export.flyable import volume_legs

    (xg, yg), (x0, y0) = geo.xyz[-1, :2], geo.xyz[0, :2]
    table = volume_legs(geo.scenario, np.array([[xg, yg, 0.0], [x0, y0, 0.0]]))
    near = np.flatnonzero(table.near[:, 0])
    head = ("end: NAV_RETURN_TO_LAUNCH: the autopilot flies home by itself, at its own return altitude (PX4 "
            "RTL_RETURN_ALT, ArduPilot RTL_ALT) and by its return settings, a leg this plan did not check")
    if not near.size:
        return head + ": the straight ground track from the goal home keeps D + C clear of every obstacle and zone"
    ground = float(geo.scenario.ground(x0, y0)) if geo.absolute else 0.0
    tops = table.ceiling[near] - ground
    top = "unbounded" if np.isinf(tops).any() else f"up to {float(tops.max()):g} m above home"
    return (head + f": the straight ground track from the goal home passes within D + C of "
            f"{_listed([table.labels[k] for k in near])} ({top}); set the return altitude above "
            f"{'it' if near.size == 1 else 'them'} or end with --end land")


def write_qgc(geo: _Geo) -> str:
    """QGroundControl plan file: fileType "Plan", version 1, mission version 2 (SimpleItems)."""
    mode = QGC_ALTITUDE_AMSL if geo.absolute else QGC_ALTITUDE_RELATIVE
    frame = MAV_FRAME_GLOBAL if geo.absolute else MAV_FRAME_GLOBAL_RELATIVE_ALT
    items = []
    for i, item in enumerate(_mission_items(geo)):
        if item.alt is None:  # no position: QGroundControl's shape for such an item (frame MAV_FRAME_MISSION)
            items.append({"autoContinue": True, "command": item.command, "doJumpId": i + 1, "frame": MAV_FRAME_MISSION,
                          "params": [0, 0, 0, 0, 0, 0, 0], "type": "SimpleItem"})
            continue
        items.append({
            "AMSLAltAboveTerrain": None,
            "Altitude": item.alt,
            "AltitudeMode": mode,
            "autoContinue": True,
            "command": item.command,
            "doJumpId": i + 1,
            "frame": frame,
            # waypoint: hold time, acceptance radius, pass radius, yaw (NaN -> null: keep the heading
            # mode); takeoff: pitch, -, -, yaw; land: abort altitude, precision landing, -, yaw
            "params": [0, 0, 0, None, item.lat, item.lon, item.alt],
            "type": "SimpleItem",
        })
    home_lat, home_lon, home_alt = geo.home()
    circles, polygons = _geofence(geo)
    plan = {
        "fileType": "Plan",
        "geoFence": {"circles": circles, "polygons": polygons, "version": 2},
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": geo.options.cruise_speed,
            "firmwareType": FIRMWARE[geo.options.firmware],
            "globalPlanAltitudeMode": mode,
            "hoverSpeed": geo.options.hover_speed,
            "items": items,
            "plannedHomePosition": [home_lat, home_lon, home_alt],
            "vehicleType": VEHICLE[geo.options.vehicle],
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1,
    }
    return dumps_strict(plan, "qgc", indent=4) + "\n"


# --------------------------------------------------------------------------- QGC WPL 110


def write_wpl(geo: _Geo) -> str:
    """Plain-text mission: ``QGC WPL 110``, then one tab-separated row per item, row 0 = home."""

    def row(index, current, frame, command, lat, lon, alt):
        fields = [index, current, frame, command, 0, 0, 0, 0, repr(lat), repr(lon), repr(alt), 1]
        return "\t".join(str(f) for f in fields)

    home_lat, home_lon, home_alt = geo.home()
    lines = ["QGC WPL 110", row(0, 1, MAV_FRAME_GLOBAL, MAV_CMD_NAV_WAYPOINT, home_lat, home_lon, home_alt)]
    frame = MAV_FRAME_GLOBAL if geo.absolute else MAV_FRAME_GLOBAL_RELATIVE_ALT
    for i, item in enumerate(_mission_items(geo), start=1):
        if item.alt is None:
            lines.append(row(i, 0, MAV_FRAME_MISSION, item.command, 0.0, 0.0, 0.0))
        else:
            lines.append(row(i, 0, frame, item.command, item.lat, item.lon, float(item.alt)))
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- GeoJSON


def _features(geo: _Geo) -> list[dict]:
    """Shared content of GeoJSON and KML: (kind, name, geometry type, coordinates, properties)."""
    s = geo.scenario
    coords = list(zip(geo.lon.tolist(), geo.lat.tolist(), geo.alt.tolist()))
    out = [{"kind": "path", "name": f"{s.name} path", "type": "LineString", "coords": coords,
            "props": dict(geo.meta, waypoints=len(coords))}]
    for i, (c, (x, y, z)) in enumerate(zip(coords, geo.xyz.tolist())):
        out.append({"kind": "waypoint", "name": f"{geo.role(i)} {i}", "type": "Point", "coords": c,
                    "props": {"index": i, "role": geo.role(i), "x": x, "y": y, "z": z}})
    footprints = iter(geo.footprints(s.prisms))
    for group, volumes in (("obstacles", s.obstacles), ("no_fly_zones", s.no_fly_zones)):
        for k, c in enumerate(volumes):
            if not isinstance(c, Cylinder):
                out.append(_prism_feature(geo, c, next(footprints)))
                continue
            height = None if math.isinf(c.height) else c.height
            props = {"radius_m": c.radius, "height_m": height}
            if not math.isinf(c.floor):
                props["floor_m"] = c.floor
            out.append({"kind": c.kind, "name": f"{group}[{k}]", "type": "Polygon",
                        "coords": geo.circle(c.center[0], c.center[1], c.radius), "props": props})
    for k, r in enumerate(s.radars):
        for which in ("r_max", "r_min"):
            out.append({"kind": "radar_range", "name": f"radars[{k}] {which}", "type": "Polygon",
                        "coords": geo.circle(r.center[0], r.center[1], getattr(r, which), r.center[2]),
                        "props": {"range": which, "radius_m": getattr(r, which), "center_z": r.center[2]}})
    for k, m in enumerate(s.moving_obstacles):
        ends = [geo.point(m.start), geo.point(m.goal)]
        out.append({"kind": "moving_obstacle_track", "name": f"moving_obstacles[{k}]", "type": "LineString",
                    "coords": [(lon, lat, alt) for lat, lon, alt in ends],
                    "props": {"radius_m": m.radius, "speed_mps": m.speed}})
    return out


def _finite(v: float):
    return None if math.isinf(v) else float(v)


def _prism_feature(geo: _Geo, prism, parts) -> dict:
    """A polygon volume: a Polygon (one part) or MultiPolygon, its rings at the origin's altitude;
    floor and ceiling as written (``null``: from the ground / unbounded) in their altitude
    reference, and as absolute altitudes (origin alt + ENU z); ``extent`` for KML's solids."""
    s = geo.scenario
    floor, ceiling = s.vertical_extent(prism, "enu")
    props = {
        "floor_m": _finite(prism.floor), "ceiling_m": _finite(prism.ceiling),
        "altitude_reference": prism.reference or s.altitude_reference,
        "floor_alt_m": _finite(geo.origin.alt + floor), "ceiling_alt_m": _finite(geo.origin.alt + ceiling),
        "area_m2": prism.area,
    }
    for key, value in (("id", prism.identifier), ("volume_name", prism.name), ("source", prism.source)):
        if value:
            props[key] = value
    return {"kind": prism.kind, "name": s.volume_label(prism), "type": "Polygon" if len(parts) == 1 else "MultiPolygon",
            "parts": parts, "props": props,
            "extent": (props["floor_alt_m"], props["ceiling_alt_m"])}


def write_geojson(geo: _Geo) -> str:
    """RFC 7946 FeatureCollection: [lon, lat, alt] positions, counter-clockwise polygon rings."""
    features = []
    for f in _features(geo):
        if "parts" in f:  # a polygon volume: rings as they are, one list of rings per part
            parts = [[[list(c) for c in ring] for ring in part] for part in f["parts"]]
            features.append({"type": "Feature",
                             "geometry": {"type": f["type"], "coordinates": parts[0] if len(parts) == 1 else parts},
                             "properties": dict(f["props"], kind=f["kind"], name=f["name"])})
            continue
        coords = [list(f["coords"])] if f["type"] == "Polygon" else f["coords"]
        if f["type"] == "LineString":
            coords = [list(c) for c in coords]
        elif f["type"] == "Point":
            coords = list(coords)
        else:
            coords = [[list(c) for c in ring] for ring in coords]
        features.append({"type": "Feature", "geometry": {"type": f["type"], "coordinates": coords},
                         "properties": dict(f["props"], kind=f["kind"], name=f["name"])})
    doc = {"type": "FeatureCollection", "features": features,
           "properties": {"origin": geo.origin.as_list(), "altitude": "origin alt + z (m)"}}
    return dumps_strict(doc, "geojson", indent=1) + "\n"


# --------------------------------------------------------------------------- KML


KML_NS = "http://www.opengis.net/kml/2.2"
_STYLES = {  # kind -> (line colour aabbggrr, width, fill colour)
    "path": ("ff0000ff", 3, None),
    "obstacle": ("ff404040", 1, "80808080"),
    "no_fly_zone": ("ff0000c0", 2, "400000ff"),
    "radar_range": ("ff00a5ff", 1, "2000a5ff"),
    "moving_obstacle_track": ("ffff00ff", 2, None),
}


def write_kml(geo: _Geo) -> str:
    """KML 2.2: path and waypoints at absolute altitude; cylinders on the ground; radar rings."""
    ET.register_namespace("", KML_NS)

    def sub(parent, tag, text=None, **attrib):
        el = ET.SubElement(parent, f"{{{KML_NS}}}{tag}", attrib)
        if text is not None:
            el.text = str(text)
        return el

    def coord_text(coords):
        return " ".join(f"{lon!r},{lat!r},{alt!r}" for lon, lat, alt in coords)

    root = ET.Element(f"{{{KML_NS}}}kml")
    doc = sub(root, "Document")
    sub(doc, "name", f"swarmpath {geo.scenario.name}")
    sub(doc, "description", f"origin {geo.origin.lat!r}, {geo.origin.lon!r}, {geo.origin.alt!r}; "
                            "altitude = origin alt + z (m)")
    for kind, (line, width, fill) in _STYLES.items():
        st = sub(doc, "Style", id=kind)
        ls = sub(st, "LineStyle")
        sub(ls, "color", line)
        sub(ls, "width", width)
        ps = sub(st, "PolyStyle")
        sub(ps, "color", fill or "00000000")
        sub(ps, "fill", 0 if fill is None else 1)
    for f in _features(geo):
        pm = sub(doc, "Placemark")
        sub(pm, "name", f["name"])
        sub(pm, "description", dumps_strict(dict(f["props"], kind=f["kind"]), "kml"))
        if f["kind"] in _STYLES:
            sub(pm, "styleUrl", "#" + f["kind"])
        if "parts" in f:
            _kml_volume(sub, pm, f, coord_text)
        elif f["type"] == "Point":
            g = sub(pm, "Point")
            sub(g, "altitudeMode", "absolute")
            sub(g, "coordinates", coord_text([f["coords"]]))
        elif f["type"] == "LineString":
            g = sub(pm, "LineString")
            sub(g, "altitudeMode", "absolute")
            sub(g, "coordinates", coord_text(f["coords"]))
        else:
            g = sub(pm, "Polygon")
            mode = "absolute" if f["kind"] == "radar_range" else "clampToGround"
            sub(g, "altitudeMode", mode)
            ring = sub(sub(g, "outerBoundaryIs"), "LinearRing")
            sub(ring, "coordinates", coord_text(f["coords"]))
    ET.indent(root, space=" ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _kml_volume(sub, pm, f, coord_text) -> None:
    """A polygon volume in KML (absolute altitudes, origin alt + ENU z):

    * finite ceiling, standing on the ground: each part a Polygon at the ceiling, extruded
      (its walls reach down to the ground);
    * finite ceiling and floor: a closed solid per part, the roof at the ceiling, the floor at
      the floor and one wall per edge of every ring;
    * unbounded, standing on the ground: each part on the ground (``clampToGround``), as the
      cylinders; unbounded with a floor: each part at the floor.

    Holes are ``innerBoundaryIs`` rings; several polygons go in a MultiGeometry."""
    low, high = f["extent"]
    polygons = []  # (rings [(lon, lat, alt)], altitude mode, extrude)

    def at(ring, alt):
        return [(lon, lat, alt) for lon, lat, _ in ring]

    for part in f["parts"]:
        if high is not None and low is None:
            polygons.append(([at(r, high) for r in part], "absolute", True))
        elif high is not None:
            polygons.append(([at(r, high) for r in part], "absolute", False))
            polygons.append(([at(r, low)[::-1] for r in part], "absolute", False))
            for r in part:
                for (x0, y0, _), (x1, y1, _) in zip(r[:-1], r[1:]):
                    wall = [(x0, y0, low), (x1, y1, low), (x1, y1, high), (x0, y0, high), (x0, y0, low)]
                    polygons.append(([wall], "absolute", False))
        elif low is None:
            polygons.append((part, "clampToGround", False))
        else:
            polygons.append(([at(r, low) for r in part], "absolute", False))
    parent = sub(pm, "MultiGeometry") if len(polygons) > 1 else pm
    for rings, mode, extrude in polygons:
        g = sub(parent, "Polygon")
        if extrude:
            sub(g, "extrude", 1)
        sub(g, "altitudeMode", mode)
        sub(sub(sub(g, "outerBoundaryIs"), "LinearRing"), "coordinates", coord_text(rings[0]))
        for hole in rings[1:]:
            sub(sub(sub(g, "innerBoundaryIs"), "LinearRing"), "coordinates", coord_text(hole))


# --------------------------------------------------------------------------- CSV

CSV_COLUMNS = ("index", "x", "y", "z", "lat", "lon", "alt")


def write_csv(geo: _Geo) -> str:
    """One row per waypoint: ENU metres, then latitude, longitude (degrees) and origin alt + z."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for i, ((x, y, z), lat, lon, alt) in enumerate(zip(geo.xyz.tolist(), geo.lat.tolist(), geo.lon.tolist(),
                                                        geo.alt.tolist())):
        w.writerow([i, repr(x), repr(y), repr(z), repr(lat), repr(lon), repr(alt)])
    return buf.getvalue()


# --------------------------------------------------------------------------- registry and entry points

FORMATS: dict[str, Format] = {
    f.name: f
    for f in (
        Format("qgc", ".plan", "QGroundControl plan (JSON)", write_qgc),
        Format("wpl", ".waypoints", "QGC WPL 110 plain-text mission", write_wpl),
        Format("geojson", ".geojson", "GeoJSON FeatureCollection", write_geojson),
        Format("kml", ".kml", "KML 2.2 document", write_kml),
        Format("csv", ".csv", "CSV: index, x, y, z, lat, lon, alt", write_csv),
    )
}


def get_format(name: str) -> Format:
    try:
        return FORMATS[name]
    except KeyError:
        raise ExportError(f"unknown format {name!r}; choose from {', '.join(FORMATS)}") from None


def _origin(scenario: "Scenario", origin: "Origin | None") -> Origin:
    origin = origin if origin is not None else scenario.origin
    if origin is None:
        raise ExportError(
            f"{scenario.source}: the scenario has no [origin]; give the ENU frame's origin with --origin LAT,LON,ALT"
        )
    return origin


def check_takeoff(options: "ExportOptions | None", scenario: "Scenario", start) -> None:
    """A numeric ``takeoff`` must not be above the start (ENU ``start``) as seen from home (the
    ground under it over terrain, z = 0 without): the takeoff climbs at most to the start."""
    if options is None or options.takeoff is None or options.takeoff == "start":
        return
    x0, y0, z0 = (float(v) for v in start)
    above = z0 - (float(scenario.ground(x0, y0)) if scenario.terrain is not None else 0.0)
    if float(options.takeoff) > above + 1e-9:
        raise ExportError(f"--takeoff {float(options.takeoff):g}: above the start, which is {above:g} m above home; "
                          "the takeoff climbs at most to the start")


def render(
    waypoints,
    scenario: "Scenario",
    fmt: str,
    origin: "Origin | None" = None,
    options: "ExportOptions | None" = None,
    meta: "dict | None" = None,
) -> tuple[str, list[str]]:
    """The text of ``waypoints`` (ENU, ``(M, 3)``) in format ``fmt``, and notes for the user.

    ``origin`` defaults to the scenario's ``[origin]``; one of the two is required. For the
    mission formats (``qgc``, ``wpl``) consecutive points closer than ``options.min_spacing``
    are merged where the path stays feasible (:func:`~swarmpath.export.flyable.space_out`), and
    the takeoff and end items are added as ``options`` asks; the other formats carry every
    waypoint as given.
    """
    f = get_format(fmt)
    origin = _origin(scenario, origin)
    options = options or ExportOptions()
    xyz = np.asarray(waypoints, dtype=float)
    if xyz.ndim != 2 or xyz.shape[1] != 3 or xyz.shape[0] < 1 or not np.all(np.isfinite(xyz)):
        raise ExportError("waypoints: expected a list of finite [x, y, z]")
    notes = []
    if fmt in MISSION_FORMATS:
        check_takeoff(options, scenario, xyz[0])
        if scenario.terrain is not None:
            notes.append("over terrain the altitudes are absolute (AMSL: origin alt + z, frame 0, on the map's "
                         "vertical datum); home is on the ground under the start")
        if options.min_spacing > 0:
            from swarmpath.export.flyable import space_out

            xyz, spaced = space_out(scenario, xyz, float(options.min_spacing))
            notes += spaced
    lat, lon, alt = local_to_geodetic(origin, xyz)
    geo = _Geo(scenario=scenario, origin=origin, xyz=xyz, lat=np.atleast_1d(lat), lon=np.atleast_1d(lon),
               alt=np.atleast_1d(alt), options=options, meta=dict(meta or {}), notes=notes)
    return f.write(geo), geo.notes


def export_path(
    waypoints,
    scenario: "Scenario",
    fmt: str,
    path: "str | Path",
    origin: "Origin | None" = None,
    options: "ExportOptions | None" = None,
    meta: "dict | None" = None,
) -> ExportReport:
    """Write ``waypoints`` in format ``fmt`` to ``path`` atomically (nothing is written on error).

    No flyability check here (:func:`export_plan` makes it): the path is written as given."""
    from swarmpath.io import write_text

    text, notes = render(waypoints, scenario, fmt, origin=origin, options=options, meta=meta)
    return ExportReport(path=write_text(path, text), format=fmt, notes=tuple(notes))


def export_plan(
    result: "PlanResult",
    fmt: str,
    path: "str | Path",
    origin: "Origin | None" = None,
    options: "ExportOptions | None" = None,
    allow_infeasible: bool = False,
) -> ExportReport:
    """Export a :class:`~swarmpath.planner.PlanResult` (e.g. from ``load_plan``, which re-costs
    the waypoints it reads).

    A plan that cannot be flown as planned (:func:`~swarmpath.export.flyable.flight_problems`:
    infeasible by its cost, a waypoint off the map's bounds, no route, a takeoff or landing
    through a volume) raises :class:`InfeasiblePlanError` before anything is written, unless
    ``allow_infeasible``: then it is written, ``report.problems`` says why it is not flyable and
    the first note says it was exported anyway."""
    from swarmpath.export.flyable import flight_problems

    get_format(fmt)
    _origin(result.scenario, origin)
    options = options or ExportOptions()
    if fmt in MISSION_FORMATS:
        check_takeoff(options, result.scenario, result.waypoints[0])
    problems = flight_problems(result, options, fmt)
    if problems and not allow_infeasible:
        raise InfeasiblePlanError(problems)
    meta = {
        "kind": "path",
        "scenario": result.scenario.name,
        "mission": result.mission,
        "algorithm": result.algorithm,
        "seed": result.seed,
        "path_length_m": result.path_length,
        "feasible": result.feasible,
        "cost_total": result.cost.total,
    }
    report = export_path(result.waypoints, result.scenario, fmt, path, origin=origin, options=options, meta=meta)
    if problems:
        first = f"exported although it cannot be flown as planned (allow infeasible): {'; '.join(problems)}"
        report = ExportReport(path=report.path, format=fmt, notes=(first, *report.notes), problems=tuple(problems))
    return report
