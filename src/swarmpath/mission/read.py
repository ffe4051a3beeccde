"""Reading a mission file into the scenario's ENU frame (docs/check.md).

Formats, told apart by their content (or named with ``format=``):

* ``qgc``: a QGroundControl ``.plan`` (JSON, ``"fileType": "Plan"``): every mission item with a
  position, in order; complex items (survey, corridor scan, structure scan) by the simple items
  QGroundControl generated for them (``TransectStyleComplexItem.Items``);
* ``wpl``: ``QGC WPL 110`` text (row 0 is home, not flown);
* ``plan``: a swarmpath plan JSON (``swarmpath.plan/1``): its ENU waypoints as they are;
* ``geojson``: a LineString, or a Feature / FeatureCollection with one (``properties.kind ==
  "path"`` when there are several, as ``swarmpath export`` writes them); ``[lon, lat, alt]``,
  alt absolute (``origin alt + z``);
* ``kml``: a Placemark's LineString, ``altitudeMode`` absolute (or relativeToGround over
  terrain);
* ``csv``: ``x, y, z`` columns (ENU) or ``lat, lon, alt`` (absolute), as ``swarmpath export``
  writes them.

Altitudes (MAVLink frames of the QGC and WPL items):

* frame 0 / 5 (``MAV_FRAME_GLOBAL``, AMSL): ``z = alt - origin.alt``;
* frame 3 / 6 (``GLOBAL_RELATIVE_ALT``, above home): ``z = z_home + alt``, ``z_home`` the ENU
  height of the plan's home (``plannedHomePosition`` / WPL row 0, AMSL altitudes); without a
  home, refused;
* frame 10 / 11 (``GLOBAL_TERRAIN_ALT``, above the terrain): ``z = ground(x, y) + alt`` with the
  scenario's terrain under the waypoint (refused without a ``[terrain]``); the legs between are
  checked straight, as the scenario's planner flies them;
* any other frame (local frames, ``MAV_FRAME_MISSION`` on an item that needs a position) is
  refused, naming the item.

Take-off, landing and return: a take-off item (22, 84) is a point at its position (home's when
it has none) and altitude, reached by a vertical **climb** from the ground; a landing (21, 85)
is flown to its position at the altitude of the point before it, then a vertical **descent**
to the ground; a return to launch (20) flies to above home at the altitude of the point before
it, then descends. Climbs and descents are checked against the volumes only (a flight leaves
the band to start and end). Loiter items are checked at their centre; the circle is not.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from swarmpath.errors import UserError

__all__ = ["MissionError", "MissionPoint", "Mission", "read_mission", "read_mission_text", "detect_format", "FORMATS",
           "NAV_POSITION", "TAKEOFF", "LAND", "RETURN"]

FORMATS = ("qgc", "wpl", "plan", "geojson", "kml", "csv")

MAV_CMD_NAV_WAYPOINT = 16
RETURN = {20}  # MAV_CMD_NAV_RETURN_TO_LAUNCH
LAND = {21, 85}  # NAV_LAND, NAV_VTOL_LAND
TAKEOFF = {22, 84}  # NAV_TAKEOFF, NAV_VTOL_TAKEOFF
LOITER = {17, 18, 19, 31}  # LOITER_UNLIM, LOITER_TURNS, LOITER_TIME, LOITER_TO_ALT
NAV_POSITION = {MAV_CMD_NAV_WAYPOINT, 82, 94} | LOITER | TAKEOFF | LAND  # + SPLINE_WAYPOINT, PAYLOAD_PLACE
LOCAL_NAV = {23, 24}  # LAND_LOCAL, TAKEOFF_LOCAL: local frames
FRAME_AMSL, FRAME_RELATIVE, FRAME_TERRAIN = {0, 5}, {3, 6}, {10, 11}
ROLE_WORDS = {"waypoint": "wp", "takeoff": "takeoff", "land": "land", "return": "return", "loiter": "loiter",
              "ground": "ground"}
COMMAND_ROLE = {**{c: "takeoff" for c in TAKEOFF}, **{c: "land" for c in LAND}, **{c: "loiter" for c in LOITER}}


class MissionError(UserError, ValueError):
    """A mission file cannot be read: one line naming the file and the field."""


@dataclass
class MissionPoint:
    """One point of the flown path: ENU ``xyz``; ``number`` the item's number in the file (QGC's
    sequence number, WPL's index, the position in the others), ``role`` waypoint / takeoff /
    land / return / loiter / ground (where a climb starts or a descent ends); ``item``: index
    into :attr:`Mission.items` of the item it comes from; ``movable``: a plain waypoint that
    ``reroute`` may replace."""

    xyz: np.ndarray
    number: int
    role: str = "waypoint"
    item: "int | None" = None
    movable: bool = False

    @property
    def label(self) -> str:
        return f"{ROLE_WORDS.get(self.role, self.role)} {self.number}"


@dataclass
class Mission:
    """A mission read into the scenario's frame: its points, which legs are climbs or
    descents, and what is needed to write it back (:mod:`swarmpath.mission.write`)."""

    path: Path
    format: str
    points: list
    terminal: np.ndarray  # per leg: a take-off climb or a landing descent
    origin: object = None  # swarmpath.geodesy.Origin, or None (ENU formats)
    home: "np.ndarray | None" = None  # ENU home (qgc, wpl)
    doc: object = None  # the parsed document (dict, list of rows, ElementTree, csv rows)
    items: list = field(default_factory=list)  # per format: what each point's ``item`` indexes
    notes: list = field(default_factory=list)

    @property
    def xyz(self) -> np.ndarray:
        return np.array([p.xyz for p in self.points], dtype=float).reshape(-1, 3)

    @property
    def legs(self) -> int:
        return len(self.points) - 1

    def leg_numbers(self) -> list:
        """Per leg, its number as shown (1, 2, ...; None for a climb or descent)."""
        out, n = [], 0
        for t in self.terminal.tolist():
            if t:
                out.append(None)
            else:
                n += 1
                out.append(n)
        return out

    def leg_label(self, j: int, numbers=None) -> str:
        """``leg 3 (wp 3 -> 4)``, ``climb to takeoff 1``, ``descent at land 9``."""
        a, b = self.points[j], self.points[j + 1]
        if self.terminal[j]:
            if a.role == "ground":
                return f"climb to {b.label}"
            return f"descent at {a.label}"
        n = (numbers or self.leg_numbers())[j]
        return f"leg {n} ({self.span(j, j + 1)})"

    def span(self, i: int, k: int) -> str:
        """``wp 3 -> 4``, ``wp 7 -> return 8``: from point i to point k."""
        a, b = self.points[i], self.points[k]
        if a.role == "waypoint" and b.role == "waypoint":
            return f"wp {a.number} -> {b.number}"
        return f"{a.label} -> {b.label}"


# --------------------------------------------------------------------------- detection


def detect_format(path: Path, text: str) -> str:
    """The format of a mission file from its content; one-line error when it is none of them."""
    head = text.lstrip("\ufeff \t\r\n")
    if head.startswith("QGC WPL"):
        return "wpl"
    if head.startswith("{") or head.startswith("["):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise MissionError(f"{path}: not valid JSON ({exc})") from None
        if isinstance(data, dict):
            if data.get("fileType") == "Plan":
                return "qgc"
            if str(data.get("format", "")).startswith("swarmpath.plan/"):
                return "plan"
            if data.get("type") in ("FeatureCollection", "Feature", "LineString", "MultiLineString"):
                return "geojson"
        raise MissionError(f"{path}: a JSON file that is none of a QGroundControl plan (fileType \"Plan\"), a "
                           "swarmpath plan (format swarmpath.plan/1) or GeoJSON (type); give --format")
    if head.startswith("<"):
        if "<kml" in head[:2000] or "opengis.net/kml" in head[:2000]:
            return "kml"
        raise MissionError(f"{path}: an XML file that is not KML (no <kml> element); give --format")
    first = head.splitlines()[0] if head else ""
    columns = {c.strip().lower() for c in first.split(",")}
    if {"x", "y", "z"} <= columns or {"lat", "lon", "alt"} <= columns:
        return "csv"
    raise MissionError(f"{path}: cannot tell the format (QGroundControl .plan, QGC WPL 110, swarmpath plan JSON, "
                       "GeoJSON, KML or CSV); give --format")


# --------------------------------------------------------------------------- entry point


def read_mission(path, scenario, format: "str | None" = None, origin=None) -> Mission:
    """Read a mission file and convert it to ``scenario``'s ENU frame.

    ``format``: one of :data:`FORMATS`, or None to detect it; ``origin``: the geodetic origin of
    the ENU frame (:class:`swarmpath.geodesy.Origin`), by default the scenario's ``[origin]``
    (needed by every format with latitudes and longitudes). Errors are one line naming the file
    and the field (:class:`MissionError`).
    """
    path = Path(path)
    return read_mission_text(mission_file_text(path), path, scenario, format, origin)


def mission_file_text(path) -> str:
    """A mission file's text; a missing, unreadable or non-UTF-8 file is one line
    (:class:`MissionError`)."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise MissionError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise MissionError(f"{path}: is a folder, expected a mission file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise MissionError(f"{path}: cannot be read ({exc})") from None


def read_mission_text(text: str, path, scenario, format: "str | None" = None, origin=None) -> Mission:
    """:func:`read_mission` of a file's text (``path`` names it in messages)."""
    path = Path(path)
    fmt = format or detect_format(path, text)
    if fmt not in FORMATS:
        raise MissionError(f"--format: must be one of {', '.join(FORMATS)}, got {fmt!r}")
    origin = origin if origin is not None else getattr(scenario, "origin", None)
    reader = _Reader(path, scenario, origin)
    mission = getattr(reader, fmt)(text)
    if len(mission.points) < 2:
        raise MissionError(f"{path}: the mission has {len(mission.points)} point(s) with a position; "
                           "a path needs at least two")
    return mission


class _Reader:
    def __init__(self, path: Path, scenario, origin) -> None:
        self.path, self.scenario, self.origin = path, scenario, origin

    def fail(self, where: str, problem: str):
        raise MissionError(f"{self.path}: {where}: {problem}" if where else f"{self.path}: {problem}")

    def need_origin(self, what: str):
        if self.origin is None:
            src = getattr(self.scenario, "source", "the scenario")
            self.fail("", f"{what} are latitudes and longitudes, and {src} has no [origin] to place them on; "
                          "give --origin LAT,LON,ALT")
        return self.origin

    def json(self, text: str):
        try:
            return json.loads(text)
        except json.JSONDecodeError as exc:
            self.fail("", f"not valid JSON ({exc})")

    def number(self, value, where: str, allow_none: bool = False):
        if value is None and allow_none:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(where, f"expected a finite number, got {value!r}")
        return float(value)

    # ------------------------------------------------------------------ geodetic helpers

    def enu(self, lat, lon, z) -> np.ndarray:
        """ENU points for (lat, lon) at ENU heights z (arrays)."""
        from swarmpath.geodesy import geodetic_to_local

        o = self.origin
        return np.atleast_2d(geodetic_to_local(o, np.asarray(lat, float), np.asarray(lon, float),
                                               o.alt + np.asarray(z, float)))

    def ground(self, x, y):
        return np.asarray(self.scenario.ground(x, y), dtype=float)

    def check_lat_lon(self, lat, lon, where):
        if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
            self.fail(where, f"latitude {lat:g}, longitude {lon:g} out of range")

    # ------------------------------------------------------------------ MAVLink items (qgc, wpl)

    def _mavlink(self, items, home_llh, fmt: str, doc) -> Mission:
        """``items``: per item (number, command, frame, params[7], where) in flight order;
        ``home_llh``: (lat, lon, alt AMSL) or None."""
        self.need_origin("the mission's positions")
        home = None
        if home_llh is not None:
            lat, lon, alt = home_llh
            home = self.enu(lat, lon, alt - self.origin.alt)[0]
        # pass 1: what each item is, its position and altitude as written
        records = []  # (idx, number, command, kind, lat, lon, alt, frame)
        for idx, (number, command, frame, params, where) in enumerate(items):
            if command in LOCAL_NAV:
                self.fail(where, f"command {command} uses a local frame; only global frames (0, 3, 10) are read")
            if command in RETURN:
                if home is None:
                    self.fail(where, "a return to launch, and the plan has no home position")
                records.append((idx, number, command, "return", None, None, None, frame))
                continue
            if command not in NAV_POSITION:
                continue
            lat, lon, alt = params[4], params[5], params[6]
            no_position = lat is None or lon is None or (isinstance(lat, float) and math.isnan(lat)) or (
                isinstance(lon, float) and math.isnan(lon)) or (lat == 0 and lon == 0)
            if not no_position:
                lat = self.number(lat, f"{where}.params[4] (latitude)")
                lon = self.number(lon, f"{where}.params[5] (longitude)")
                self.check_lat_lon(lat, lon, where)
            else:
                lat = lon = None
            if command in LAND:
                if no_position and not records:
                    self.fail(where, "a landing without a position, and nothing flown before it")
                records.append((idx, number, command, "land", lat, lon, None, frame))
                continue
            alt = self.number(alt, f"{where}.params[6] (altitude)")
            if no_position:
                if command not in TAKEOFF:
                    self.fail(where, "no position (latitude and longitude null, NaN or both 0)")
                if home is None:
                    self.fail(where, "a take-off without a position, and the plan has no home position")
            if frame in FRAME_RELATIVE and home is None:
                self.fail(f"{where}.frame", f"{frame} (altitude above home), and the plan has no home position")
            if frame in FRAME_TERRAIN and self.scenario.terrain is None:
                self.fail(f"{where}.frame", f"{frame} (altitude above the terrain), and the scenario has no "
                                            "[terrain] to put it on")
            if not (frame in FRAME_AMSL or frame in FRAME_RELATIVE or frame in FRAME_TERRAIN):
                self.fail(f"{where}.frame", f"{frame} is not a global frame (0 AMSL, 3 above home, 10 above "
                                            "the terrain)")
            records.append((idx, number, command, "position", lat, lon, alt, frame))
        # one conversion for all positions: xy at the origin's height, then z, then xy at z
        located = [r for r in records if r[4] is not None]
        xy_of, z_of = {}, {}
        if located:
            lat = np.array([r[4] for r in located])
            lon = np.array([r[5] for r in located])
            xy = self.enu(lat, lon, np.zeros(lat.size))[:, :2]
            z = np.zeros(lat.size)
            above_terrain = np.zeros(lat.size, dtype=bool)
            for i, r in enumerate(located):
                if r[3] != "position":
                    continue
                frame, alt = r[7], r[6]
                if frame in FRAME_AMSL:
                    z[i] = alt - self.origin.alt
                elif frame in FRAME_RELATIVE:
                    z[i] = home[2] + alt
                else:
                    above_terrain[i] = True
            alt_t = np.array([r[6] if above_terrain[i] else 0.0 for i, r in enumerate(located)])
            # x, y depend a little on z (the ENU plane is not the local horizontal away from the
            # origin), and z above the terrain on x, y: three rounds settle both
            for _ in range(3 if above_terrain.any() else 1):
                z = np.where(above_terrain, self.ground(xy[:, 0], xy[:, 1]) + alt_t, z)
                xy = self.enu(lat, lon, z)[:, :2]
            for i, r in enumerate(located):
                xy_of[r[0]], z_of[r[0]] = xy[i], z[i]
        # pass 2: the points, climbs and descents
        points: list[MissionPoint] = []
        terminal: list[bool] = []
        notes: list[str] = []

        def add(xyz, number, role, item, movable=False, climb_or_descent=False):
            if points:
                terminal.append(climb_or_descent)
            points.append(MissionPoint(np.asarray(xyz, dtype=float), number, role, item, movable))

        def ground_at(xy) -> float:
            # without terrain the ground is home's height (the scenario's ground without a home)
            return float(self.ground(*xy)) if home is None or self.scenario.terrain is not None else float(home[2])

        for idx, number, command, kind, lat, lon, alt, frame in records:
            if kind == "return":
                z = points[-1].xyz[2] if points else home[2]
                add([home[0], home[1], z], number, "return", idx)
                add([home[0], home[1], home[2]], number, "ground", idx, climb_or_descent=True)
                continue
            if kind == "land":
                if not points:
                    self.fail(items[idx][4], "a landing before anything is flown")
                xy = xy_of[idx] if idx in xy_of else points[-1].xyz[:2]
                z = points[-1].xyz[2]
                add([xy[0], xy[1], z], number, "land", idx)
                add([xy[0], xy[1], ground_at(xy)], number, "ground", idx, climb_or_descent=True)
                continue
            if idx in xy_of:
                xy, z = xy_of[idx], z_of[idx]
            else:  # a take-off without a position: at home
                xy = home[:2]
                z = home[2] + alt if frame in FRAME_RELATIVE else alt - self.origin.alt if frame in FRAME_AMSL \
                    else ground_at(xy) + alt
            if command in TAKEOFF:
                if points and points[-1].role != "ground":  # already in the air: flown to like a waypoint
                    add([xy[0], xy[1], z], number, "takeoff", idx)
                    continue
                same_spot = bool(points) and np.allclose(points[-1].xyz[:2], xy, rtol=0.0, atol=0.01)
                if not same_spot:  # after a landing, the move on the ground to the take-off spot is not flown
                    add([xy[0], xy[1], ground_at(xy)], number, "ground", idx, climb_or_descent=True)
                add([xy[0], xy[1], z], number, "takeoff", idx, climb_or_descent=True)
                continue
            if command in LOITER:
                notes.append(f"{ROLE_WORDS['loiter']} {number}: checked at its centre, not along its circle")
            if command == 82:
                notes.append(f"wp {number}: a spline waypoint, checked as straight legs")
            add([xy[0], xy[1], z], number, COMMAND_ROLE.get(command, "waypoint"), idx,
                movable=command == MAV_CMD_NAV_WAYPOINT)
        if any(r[7] in FRAME_TERRAIN for r in records if r[3] == "position"):
            notes.append("altitudes above the terrain (frame 10) are placed on the scenario's map; the legs "
                         "between waypoints are checked straight")
        return Mission(self.path, fmt, points, np.array(terminal, dtype=bool), self.origin, home, doc,
                       list(items), notes)

    def qgc(self, text: str) -> Mission:
        data = self.json(text)
        if not isinstance(data, dict) or data.get("fileType") != "Plan":
            self.fail("fileType", "not a QGroundControl plan (expected \"Plan\")")
        mission = data.get("mission")
        if not isinstance(mission, dict):
            self.fail("mission", "missing or not an object")
        raw = mission.get("items")
        if not isinstance(raw, list) or not raw:
            self.fail("mission.items", "missing or empty")
        home = mission.get("plannedHomePosition")
        if home is not None:
            if not isinstance(home, list) or len(home) < 3:
                self.fail("mission.plannedHomePosition", "expected [lat, lon, alt]")
            home = tuple(self.number(v, f"mission.plannedHomePosition[{i}]") for i, v in enumerate(home[:3]))
            self.check_lat_lon(home[0], home[1], "mission.plannedHomePosition")
        items, number = [], 0
        for i, item in enumerate(raw):
            where = f"mission.items[{i}]"
            if not isinstance(item, dict):
                self.fail(where, "not an object")
            kind = item.get("type")
            if kind == "SimpleItem":
                number += 1
                items.append(self._qgc_simple(item, where, number, (i, None)))
            elif kind == "ComplexItem":
                inner = (item.get("TransectStyleComplexItem") or {}).get("Items")
                if inner is None:
                    inner = item.get("Items")
                if not isinstance(inner, list):
                    self.fail(where, f"a {item.get('complexItemType', 'complex')} item without the items "
                                     "QGroundControl generates for it (open and save the plan in QGroundControl)")
                sub = "TransectStyleComplexItem.Items" if "TransectStyleComplexItem" in item else "Items"
                for k, it in enumerate(inner):
                    w = f"{where}.{sub}[{k}]"
                    if not isinstance(it, dict) or it.get("type") != "SimpleItem":
                        self.fail(w, "expected a SimpleItem")
                    number += 1
                    items.append(self._qgc_simple(it, w, number, (i, k)))
            else:
                self.fail(f"{where}.type", f"expected SimpleItem or ComplexItem, got {kind!r}")
        flat = [(n, c, f, p, w) for n, c, f, p, w, _ in items]
        m = self._mavlink(flat, home, "qgc", data)
        m.items = items  # (number, command, frame, params, where, (top index, inner index))
        for p in m.points:  # a complex item's generated waypoints stay as they are
            if p.item is not None and items[p.item][5][1] is not None:
                p.movable = False
        return m

    def _qgc_simple(self, item, where, number, at):
        command = item.get("command")
        frame = item.get("frame", 2)
        if isinstance(command, bool) or not isinstance(command, int):
            self.fail(f"{where}.command", f"expected an integer MAV_CMD, got {command!r}")
        if isinstance(frame, bool) or not isinstance(frame, int):
            self.fail(f"{where}.frame", f"expected an integer MAV_FRAME, got {frame!r}")
        params = item.get("params")
        if not isinstance(params, list) or len(params) != 7:
            self.fail(f"{where}.params", "expected a list of 7 parameters")
        for k, v in enumerate(params):
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))):
                self.fail(f"{where}.params[{k}]", f"expected a number or null, got {v!r}")
        return (number, command, frame, params, where, at)

    def wpl(self, text: str) -> Mission:
        lines = text.splitlines()
        head = lines[0].strip().lstrip("\ufeff") if lines else ""
        parts = head.split()
        if len(parts) != 3 or parts[:2] != ["QGC", "WPL"] or parts[2] not in ("110", "120"):
            self.fail("line 1", f"expected 'QGC WPL 110', got {head[:40]!r}")
        rows = []
        for n, line in enumerate(lines[1:], start=2):
            if not line.strip():
                continue
            fields = line.split("\t") if "\t" in line else line.split()
            fields = [f.strip() for f in fields]
            if len(fields) != 12:
                self.fail(f"line {n}", f"expected 12 tab-separated fields, got {len(fields)}")
            try:
                index, current, frame, command = (int(f) for f in fields[:4])
                params = [float(f) for f in fields[4:11]]
                int(float(fields[11]))
            except ValueError:
                self.fail(f"line {n}", "expected integers (index, current, frame, command, autocontinue) and numbers")
            rows.append({"line": n, "index": index, "current": current, "frame": frame, "command": command,
                         "params": params, "fields": fields})
        if not rows:
            self.fail("", "no mission rows after the header")
        home = None
        flown = rows
        if rows[0]["index"] == 0:  # home: not flown
            r = rows[0]
            home = (r["params"][4], r["params"][5], r["params"][6])
            self.check_lat_lon(home[0], home[1], f"line {r['line']} (home)")
            if r["frame"] not in FRAME_AMSL:
                self.fail(f"line {r['line']} (home)", f"frame {r['frame']}: home must be in frame 0 (AMSL)")
            flown = rows[1:]
        items = [(r["index"], r["command"], r["frame"],
                  [None if (k == 3 and math.isnan(v)) else v for k, v in enumerate(r["params"])],
                  f"line {r['line']}") for r in flown]
        m = self._mavlink(items, home, "wpl", rows)
        m.items = flown
        return m

    # ------------------------------------------------------------------ ENU and line formats

    def plan(self, text: str) -> Mission:
        data = self.json(text)
        wp = data.get("waypoints") if isinstance(data, dict) else None
        try:
            xyz = np.asarray(wp, dtype=float)
        except (TypeError, ValueError):
            self.fail("waypoints", "expected a list of [x, y, z]")
        if xyz.ndim != 2 or xyz.shape[1] != 3 or not np.all(np.isfinite(xyz)):
            self.fail("waypoints", "expected a list of finite [x, y, z]")
        return self._line(xyz, "plan", data, [], list(range(len(xyz))))

    def _line(self, xyz, fmt, doc, notes, numbers, origin=None) -> Mission:
        points = [MissionPoint(p, n, "waypoint", i, True) for i, (p, n) in enumerate(zip(xyz, numbers))]
        if points:
            points[0].movable = points[-1].movable = False
        return Mission(self.path, fmt, points, np.zeros(max(len(points) - 1, 0), dtype=bool),
                       origin if origin is not None else self.origin, None, doc, [], notes)

    def _absolute(self, coords, where: str) -> np.ndarray:
        """``[(lon, lat, alt), ...]`` (alt absolute) -> ENU."""
        self.need_origin("its coordinates")
        out = []
        for i, c in enumerate(coords):
            if not isinstance(c, (list, tuple)) or len(c) < 2:
                self.fail(f"{where}[{i}]", "expected [lon, lat, alt]")
            if len(c) < 3:
                self.fail(f"{where}[{i}]", "no altitude: a flight path needs [lon, lat, alt] (alt = origin alt + z)")
            lon, lat, alt = (self.number(v, f"{where}[{i}]") for v in c[:3])
            self.check_lat_lon(lat, lon, f"{where}[{i}]")
            out.append((lat, lon, alt))
        if not out:
            return np.zeros((0, 3))
        a = np.array(out, dtype=float)
        return self.enu(a[:, 0], a[:, 1], a[:, 2] - self.origin.alt)

    def geojson(self, text: str) -> Mission:
        data = self.json(text)
        if not isinstance(data, dict):
            self.fail("", "GeoJSON must be an object")
        t = data.get("type")
        if t == "LineString":
            geom, where = data, "coordinates"
        elif t == "Feature":
            geom, where = data.get("geometry"), "geometry.coordinates"
        elif t == "FeatureCollection":
            feats = data.get("features")
            if not isinstance(feats, list):
                self.fail("features", "missing or not a list")
            lines = [(i, f) for i, f in enumerate(feats) if isinstance(f, dict)
                     and isinstance(f.get("geometry"), dict) and f["geometry"].get("type") == "LineString"]
            paths = [(i, f) for i, f in lines if (f.get("properties") or {}).get("kind") == "path"]
            chosen = paths if paths else lines
            if not chosen:
                self.fail("features", "no LineString feature (the flight path)")
            if len(chosen) > 1:
                self.fail("features", f"{len(chosen)} LineString features and none (or several) with properties.kind "
                                      "\"path\": which one is the flight path?")
            i, f = chosen[0]
            geom, where = f["geometry"], f"features[{i}].geometry.coordinates"
            data = (data, i)
        else:
            self.fail("type", f"expected LineString, Feature or FeatureCollection, got {t!r}")
        if not isinstance(geom, dict) or geom.get("type") != "LineString":
            self.fail(where.rsplit(".", 1)[0] + ".type", "expected a LineString")
        coords = geom.get("coordinates")
        if not isinstance(coords, list):
            self.fail(where, "missing or not a list")
        xyz = self._absolute(coords, where)
        return self._line(xyz, "geojson", data, [], list(range(len(xyz))), self.origin)

    def kml(self, text: str) -> Mission:
        import xml.etree.ElementTree as ET

        try:
            root = ET.fromstring(text)
        except ET.ParseError as exc:
            self.fail("", f"not valid XML ({exc})")
        lines = [el for el in root.iter() if _local(el.tag) == "LineString"]
        parent = {c: p for p in root.iter() for c in p}

        def placemark(el):
            while el is not None and _local(el.tag) != "Placemark":
                el = parent.get(el)
            return el

        def is_path(el):
            pm = placemark(el)
            if pm is None:
                return False
            for c in pm:
                if _local(c.tag) == "styleUrl" and (c.text or "").strip() == "#path":
                    return True
                if _local(c.tag) == "description":
                    try:
                        if json.loads(c.text or "").get("kind") == "path":
                            return True
                    except (json.JSONDecodeError, AttributeError):
                        pass
            return False

        paths = [el for el in lines if is_path(el)]
        chosen = paths if paths else lines
        if not chosen:
            self.fail("", "no LineString (the flight path)")
        if len(chosen) > 1:
            self.fail("", f"{len(chosen)} LineStrings and none (or several) marked as the path (styleUrl #path): "
                          "which one is the flight path?")
        el = chosen[0]
        mode = next(((c.text or "").strip() for c in el if _local(c.tag) == "altitudeMode"), "clampToGround")
        coords_el = next((c for c in el if _local(c.tag) == "coordinates"), None)
        if coords_el is None or not (coords_el.text or "").strip():
            self.fail("LineString.coordinates", "missing or empty")
        coords = []
        for k, tup in enumerate((coords_el.text or "").split()):
            try:
                coords.append([float(v) for v in tup.split(",")])
            except ValueError:
                self.fail(f"LineString.coordinates[{k}]", f"expected lon,lat,alt, got {tup!r}")
        if mode == "absolute":
            xyz = self._absolute(coords, "LineString.coordinates")
        elif mode == "relativeToGround":
            if self.scenario.terrain is None:
                self.fail("LineString.altitudeMode", "relativeToGround, and the scenario has no [terrain] to put "
                                                     "the heights on")
            self.need_origin("its coordinates")
            flat = self._absolute([c[:2] + [self.origin.alt] if len(c) >= 2 else c for c in coords],
                                  "LineString.coordinates")
            alt = np.array([c[2] if len(c) > 2 else 0.0 for c in coords], dtype=float)
            z = self.ground(flat[:, 0], flat[:, 1]) + alt
            lon_lat = np.array([c[:2] for c in coords], dtype=float)
            xyz = self.enu(lon_lat[:, 1], lon_lat[:, 0], z)
        else:
            self.fail("LineString.altitudeMode", f"{mode}: the path has no flight altitude (write absolute altitudes)")
        return self._line(xyz, "kml", (root, el, coords_el), [], list(range(len(xyz))), self.origin)

    def csv(self, text: str) -> Mission:
        rows = list(csv.reader(io.StringIO(text)))
        if not rows:
            self.fail("", "empty")
        header = [h.strip().lower() for h in rows[0]]
        col = {h: i for i, h in enumerate(header)}
        body = [r for r in rows[1:] if any(c.strip() for c in r)]
        use_enu = all(k in col for k in ("x", "y", "z"))
        if not use_enu and not all(k in col for k in ("lat", "lon", "alt")):
            self.fail("header", "expected columns x, y, z (ENU) or lat, lon, alt")
        values, numbers = [], []
        for n, r in enumerate(body, start=2):
            try:
                if use_enu:
                    values.append([float(r[col[k]]) for k in ("x", "y", "z")])
                else:
                    values.append([float(r[col[k]]) for k in ("lat", "lon", "alt")])
                numbers.append(int(r[col["index"]]) if "index" in col else n - 2)
            except (ValueError, IndexError):
                self.fail(f"line {n}", "expected numbers in the columns " + (
                    "x, y, z" if use_enu else "lat, lon, alt") + (", index" if "index" in col else ""))
        a = np.array(values, dtype=float).reshape(-1, 3)
        if not np.all(np.isfinite(a)):
            self.fail("", "non-finite coordinates")
        if use_enu:
            xyz, origin = a, self.origin
        else:
            self.need_origin("its lat, lon columns")
            for i, (la, lo, _) in enumerate(a.tolist()):
                self.check_lat_lon(la, lo, f"line {i + 2}")
            xyz, origin = self.enu(a[:, 0], a[:, 1], a[:, 2] - self.origin.alt), self.origin
        return self._line(xyz, "csv", (header, body), [], numbers, origin)


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""
