"""A fleet plan's files (docs/fleet.md, "Outputs").

* ``fleet.json`` (``swarmpath.fleet/1``): every drone's timed trajectory ``[{t, xyz}, ...]`` in
  the scenario's ENU frame, its departure, arrival, holds, length, cost and verdict, and for the
  fleet the minimum pairwise separation (which drones, when), the smallest margin to a moving
  sphere, the conflicts, the arrival slots and the independent plans' conflicts.
  :func:`load_fleet` reads it back with one-line errors naming the file and the field.
* per drone ``drone-K.plan`` (QGroundControl) and ``drone-K.waypoints`` (QGC WPL 110): the
  mission that ``swarmpath export`` writes for the path (same frames, altitudes and geofence)
  with the timing in it: ``MAV_CMD_DO_CHANGE_SPEED`` (178) to the cruise speed after the
  start, ``MAV_CMD_NAV_DELAY`` (93) for the wait before departure, and each later hold as the
  hold time (param 1) of its ``MAV_CMD_NAV_WAYPOINT``.
* ``volumes4d.json``: per drone a sequence of ASTM F3548 ``Volume4D`` objects covering its
  trajectory plus a buffer; ``volumes4d.geojson``: the same volumes as polygons, with their
  times and altitudes as properties, and the trajectories as lines.
"""

from __future__ import annotations

import datetime
import json
import math
from pathlib import Path

import numpy as np

from swarmpath.errors import UserError

__all__ = ["FLEET_FORMAT", "VOLUMES_FORMAT", "FleetFormatError", "fleet_dict", "save_fleet", "load_fleet",
           "parse_fleet", "mission_items", "render_qgc", "render_wpl", "volumes4d", "volumes_geojson",
           "rfc3339", "MAV_CMD_DO_CHANGE_SPEED", "MAV_CMD_NAV_DELAY"]

FLEET_FORMAT = "swarmpath.fleet/1"
VOLUMES_FORMAT = "swarmpath.volumes4d/1"
MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_NAV_DELAY = 93
MAV_CMD_DO_CHANGE_SPEED = 178
MAV_FRAME_MISSION = 2  # a command that is not a position (QGroundControl writes frame 2 for these)
SPEED_TYPE_GROUND = 1  # MAV_CMD_DO_CHANGE_SPEED param 1: ground speed
CIRCLE_SIDES = 16  # a volume's round ends: a 16-gon drawn round the circle (it contains the circle)
VOLUME_SECONDS = 30.0  # a leg longer than this is split into volumes of at most this duration


class FleetFormatError(UserError, ValueError):
    """A JSON file is not a swarmpath fleet plan; the message names the file and field."""


# --------------------------------------------------------------------------- fleet.json


def fleet_dict(plan) -> dict:
    """The ``swarmpath.fleet/1`` document of a :class:`~swarmpath.fleet.deconflict.FleetPlan`."""
    from swarmpath import __version__

    s = plan.settings
    drones = []
    for d in plan.drones:
        tr = d.trajectory
        drones.append({
            "mission": d.mission,
            "trajectory": [{"t": float(t), "xyz": [float(v) for v in p]} for t, p in zip(tr.t, tr.xyz)],
            "path": np.asarray(d.path, dtype=float).tolist(),
            "requested_departure": d.requested,
            "departure": d.departure,
            "arrival": d.arrival,
            "delay": d.delay(s.speed),
            "holds": [{"waypoint": int(k), "start": float(a), "end": float(b)} for k, a, b in d.holds],
            "layer": d.layer,
            "length": d.length,
            "cost": d.cost,
            "path_feasible": d.path_feasible,
            "deconflicted": d.deconflicted,
            "feasible": d.feasible,
            "problem": d.problem,
        })
    return {
        "format": FLEET_FORMAT,
        "scenario": plan.scenario.name,
        "scenario_definition": plan.scenario.to_toml(),
        "version": __version__,
        "algorithm": plan.algorithm,
        "seed": plan.seed,
        "settings": s.as_dict(),
        "drones": drones,
        "feasible": plan.feasible,
        "min_separation": plan.min_separation,
        "sphere_margin": plan.sphere_margin,
        "conflicts": plan.conflicts,
        "slots": plan.slots,
        "independent": plan.independent,
        "order": list(plan.order),
        "restarts": plan.restarts,
        "seconds": dict(plan.seconds),
    }


def save_fleet(plan, path: "str | Path") -> Path:
    """Write ``fleet.json`` atomically."""
    from swarmpath.io import write_json

    return write_json(path, fleet_dict(plan))


def load_fleet(path: "str | Path"):
    """Read a ``fleet.json`` back into a :class:`~swarmpath.fleet.deconflict.FleetPlan`."""
    from swarmpath.io import read_json

    path = Path(path)
    return parse_fleet(read_json(path, FleetFormatError), source=path)


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def parse_fleet(data, source="<fleet>"):
    """A ``swarmpath.fleet/1`` dict as a FleetPlan; every field this reader uses is checked."""
    from swarmpath.fleet.deconflict import FleetDrone, FleetPlan, FleetSettings
    from swarmpath.fleet.trajectories import Trajectory
    from swarmpath.scenario import parse_scenario

    def fail(field, problem):
        raise FleetFormatError(f"{source}: {field}: {problem}" if field else f"{source}: {problem}")

    if not isinstance(data, dict) or data.get("format") != FLEET_FORMAT:
        fail("format", f"not a swarmpath fleet plan (expected format {FLEET_FORMAT!r})")
    for key in ("scenario_definition", "settings", "drones"):
        if key not in data:
            fail(key, "missing")
    if not isinstance(data["scenario_definition"], str):
        fail("scenario_definition", "expected the scenario's TOML text")
    scenario = parse_scenario(data["scenario_definition"], source=f"{source}: scenario_definition")
    st = data["settings"]
    if not isinstance(st, dict):
        fail("settings", "expected an object")
    for key in ("separation", "speed"):
        if not _number(st.get(key)) or st[key] <= 0:
            fail(f"settings.{key}", f"expected a positive number, got {st.get(key)!r}")
    if not _number(st.get("max_delay")) or st["max_delay"] < 0:
        fail("settings.max_delay", f"expected a number >= 0, got {st.get('max_delay')!r}")
    depart = st.get("depart", [])
    if not isinstance(depart, list) or len(depart) != len(scenario.missions) or not all(_number(x) for x in depart):
        fail("settings.depart", f"expected one number per mission ({len(scenario.missions)})")
    settings = FleetSettings(float(st["separation"]), float(st["speed"]), tuple(float(x) for x in depart),
                             float(st["max_delay"]), str(st.get("epoch", scenario.fleet.epoch)),
                             str(st.get("holds", "waypoints")), str(st.get("order", "shortest")),
                             int(st.get("layers", 0)), float(st.get("ramp", 0.0)))
    rows = data["drones"]
    if not isinstance(rows, list) or len(rows) != len(scenario.missions):
        fail("drones", f"expected one entry per mission ({len(scenario.missions)})")
    drones = []
    for i, d in enumerate(rows):
        where = f"drones[{i}]"
        if not isinstance(d, dict):
            fail(where, "expected an object")
        tr = d.get("trajectory")
        if not isinstance(tr, list) or not tr:
            fail(f"{where}.trajectory", "expected a list of {t, xyz}")
        t, xyz = [], []
        for k, sample in enumerate(tr):
            if not (isinstance(sample, dict) and _number(sample.get("t")) and isinstance(sample.get("xyz"), list)
                    and len(sample["xyz"]) == 3 and all(_number(v) for v in sample["xyz"])):
                fail(f"{where}.trajectory[{k}]", "expected {t: number, xyz: [x, y, z]}")
            t.append(float(sample["t"]))
            xyz.append([float(v) for v in sample["xyz"]])
        if any(b < a for a, b in zip(t, t[1:])):
            fail(f"{where}.trajectory", "times must never decrease")
        path = d.get("path", xyz)
        try:
            path = np.asarray(path, dtype=float).reshape(-1, 3)
        except (TypeError, ValueError):
            fail(f"{where}.path", "expected a list of [x, y, z]")
        holds = []
        for k, h in enumerate(d.get("holds", [])):
            if not (isinstance(h, dict) and isinstance(h.get("waypoint"), int) and _number(h.get("start"))
                    and _number(h.get("end"))):
                fail(f"{where}.holds[{k}]", "expected {waypoint: integer, start: s, end: s}")
            holds.append((h["waypoint"], float(h["start"]), float(h["end"])))
        mission = d.get("mission", i)
        if mission != i:
            fail(f"{where}.mission", f"expected {i} (the drones in mission order), got {mission!r}")
        drones.append(FleetDrone(
            mission=i, path=path, trajectory=Trajectory(np.array(t), np.array(xyz)),
            requested=float(d.get("requested_departure", settings.depart[i])), cost=float(d.get("cost", 0.0)),
            path_feasible=bool(d.get("path_feasible", True)), deconflicted=bool(d.get("deconflicted", True)),
            problem=str(d.get("problem", "")), holds=holds, ramp=settings.ramp, layer=float(d.get("layer", 0.0))))
    return FleetPlan(scenario=scenario, settings=settings, drones=drones,
                     min_separation=data.get("min_separation"), sphere_margin=data.get("sphere_margin"),
                     conflicts=list(data.get("conflicts") or []), slots=list(data.get("slots") or []),
                     independent=dict(data.get("independent") or {}), seconds=dict(data.get("seconds") or
                                                                                   {"paths": 0.0, "deconflict": 0.0}),
                     order=list(data.get("order") or range(len(drones))), restarts=int(data.get("restarts", 0)),
                     algorithm=str(data.get("algorithm", "")), seed=int(data.get("seed", 0) or 0))


# --------------------------------------------------------------------------- QGroundControl and WPL


def mission_items(drone, speed: float) -> list:
    """The timing of one drone as mission items, in flying order: ``("waypoint", k, hold s)``
    per waypoint of its path, ``("speed", m/s)`` after the start and ``("delay", s)`` after it
    when the drone waits before departing. Each hold's length comes from the trajectory; the
    delay is the wait at the start less the ramp (docs/fleet.md): the drone starts speeding up
    then, and is where the plan has it once it is at the cruise speed."""
    path = np.asarray(drone.path, dtype=float)
    holds = {int(k): float(b - a) for k, a, b in drone.holds}
    items = [("waypoint", 0, 0.0), ("speed", float(speed))]
    wait = holds.get(0, 0.0) - drone.ramp
    if wait > 1e-9:
        items.append(("delay", wait))
    for k in range(1, len(path)):
        items.append(("waypoint", k, holds.get(k, 0.0) if k < len(path) - 1 else 0.0))
    return items


def _render(drone, scenario, fmt: str, origin, speed: float):
    from swarmpath.export import ExportOptions, render

    return render(drone.path, scenario, fmt, origin=origin,
                  options=ExportOptions(cruise_speed=speed, hover_speed=speed))


def _waypoints(drone, scenario, origin):
    """Per point of the path: ``(lat, lon, height, frame, altitude mode)``, with the export's
    altitude rule (docs/export.md): above home in frame 3, or over terrain absolute in frame 0."""
    from swarmpath.geodesy import local_to_geodetic

    origin = origin if origin is not None else scenario.origin
    xyz = np.asarray(drone.path, dtype=float)
    lat, lon, alt = (np.atleast_1d(a) for a in local_to_geodetic(origin, xyz))
    absolute = scenario.terrain is not None
    heights = alt if absolute else xyz[:, 2]
    frame, mode = (0, 2) if absolute else (3, 1)  # MAV_FRAME_GLOBAL / _RELATIVE_ALT; QGC AMSL / relative
    return [(float(a), float(b), float(h), frame, mode) for a, b, h in zip(lat, lon, heights)]


def render_qgc(drone, scenario, speed: float, origin=None) -> "tuple[str, list]":
    """One drone's QGroundControl ``.plan``: the export's plan (``swarmpath export --format
    qgc``: home, geofence, firmware and vehicle) with the mission replaced by every point of
    the path, the speed after the start, the delay before departure and the holds;
    ``(text, notes)``."""
    text, notes = _render(drone, scenario, "qgc", origin, speed)
    plan = json.loads(text)
    points = _waypoints(drone, scenario, origin)
    items = []
    for item in mission_items(drone, speed):
        if item[0] == "waypoint":
            lat, lon, h, frame, mode = points[item[1]]
            items.append({"AMSLAltAboveTerrain": None, "Altitude": h, "AltitudeMode": mode, "autoContinue": True,
                          "command": MAV_CMD_NAV_WAYPOINT, "doJumpId": 0, "frame": frame,
                          # hold (s), acceptance and pass radii, yaw (null: keep the heading mode)
                          "params": [item[2], 0, 0, None, lat, lon, h], "type": "SimpleItem"})
        else:
            command = MAV_CMD_DO_CHANGE_SPEED if item[0] == "speed" else MAV_CMD_NAV_DELAY
            params = ([SPEED_TYPE_GROUND, item[1], -1, 0, 0, 0, 0] if item[0] == "speed"
                      else [item[1], -1, -1, -1, 0, 0, 0])  # NAV_DELAY: seconds; hour, minute, second unused
            items.append({"autoContinue": True, "command": command, "doJumpId": 0, "frame": MAV_FRAME_MISSION,
                          "params": params, "type": "SimpleItem"})
    for k, it in enumerate(items, start=1):
        it["doJumpId"] = k
    plan["mission"]["items"] = items
    from swarmpath.io import dumps_strict

    return dumps_strict(plan, "qgc", indent=4) + "\n", notes


def render_wpl(drone, scenario, speed: float, origin=None) -> "tuple[str, list]":
    """One drone's ``QGC WPL 110`` mission: the export's home row, then the items of
    :func:`render_qgc`, one tab-separated row each."""
    text, notes = _render(drone, scenario, "wpl", origin, speed)
    lines = text.strip("\n").split("\n")
    points = _waypoints(drone, scenario, origin)
    rows = []
    for item in mission_items(drone, speed):
        if item[0] == "waypoint":
            lat, lon, h, frame, _ = points[item[1]]
            rows.append([frame, MAV_CMD_NAV_WAYPOINT, item[2], 0, 0, 0, repr(lat), repr(lon), repr(h)])
        elif item[0] == "speed":
            rows.append([MAV_FRAME_MISSION, MAV_CMD_DO_CHANGE_SPEED, SPEED_TYPE_GROUND, item[1], -1, 0, 0, 0, 0])
        else:
            rows.append([MAV_FRAME_MISSION, MAV_CMD_NAV_DELAY, item[1], -1, -1, -1, 0, 0, 0])
    out = lines[:2]  # the header and home (row 0)
    for k, r in enumerate(rows, start=1):
        out.append("\t".join(str(x) for x in [k, 0, *r, 1]))
    return "\n".join(out) + "\n", notes


# --------------------------------------------------------------------------- 4D volumes


def rfc3339(epoch: str, seconds: float) -> str:
    """``epoch`` + ``seconds`` as an RFC 3339 UTC time with milliseconds (``...T00:01:02.345Z``)."""
    from swarmpath.scenario import parse_epoch

    base = parse_epoch(epoch)
    if base is None:
        raise FleetFormatError(f"epoch: not an RFC 3339 time: {epoch!r}")
    when = (base + datetime.timedelta(seconds=float(seconds))).astimezone(datetime.timezone.utc)
    return when.strftime("%Y-%m-%dT%H:%M:%S.") + f"{when.microsecond // 1000:03d}Z"


def _pieces(tr, longest: float):
    """A trajectory's pieces ``(t0, t1, p0, p1)``, long ones cut into parts of at most ``longest`` s."""
    out = []
    t, p = tr.t, tr.xyz
    if len(t) == 1:
        return [(t[0], t[0], p[0], p[0])]
    for k in range(len(t) - 1):
        n = max(1, int(math.ceil((t[k + 1] - t[k]) / longest - 1e-9)))
        for j in range(n):
            a, b = j / n, (j + 1) / n
            out.append((t[k] + a * (t[k + 1] - t[k]), t[k] + b * (t[k + 1] - t[k]),
                        p[k] + a * (p[k + 1] - p[k]), p[k] + b * (p[k + 1] - p[k])))
    return out


def _outline(p0, p1, radius: float) -> np.ndarray:
    """A convex polygon (counter-clockwise, ENU x y) containing every point within ``radius``
    of the ground track p0 -> p1: round ends as 16-gons drawn round the circles."""
    import shapely

    r = radius / math.cos(math.pi / CIRCLE_SIDES)
    ang = 2 * math.pi * np.arange(CIRCLE_SIDES) / CIRCLE_SIDES
    ring = np.stack([np.cos(ang), np.sin(ang)], axis=-1) * r
    pts = np.vstack([ring + p0[:2], ring + p1[:2]])
    hull = shapely.convex_hull(shapely.multipoints(pts))
    xy = np.asarray(hull.exterior.coords)[:-1]
    if shapely.LinearRing(xy).is_ccw is False:
        xy = xy[::-1]
    return xy


def volumes4d(plan, origin=None, horizontal: "float | None" = None, vertical: "float | None" = None,
              seconds: "float | None" = None) -> dict:
    """Every drone's trajectory as ASTM F3548 ``Volume4D`` objects (docs/fleet.md): one per piece
    of the trajectory (a leg, a hold; a leg longer than 30 s in parts), its outline containing
    the ground track grown by ``horizontal`` m (default half the separation), between its
    lowest and highest point -/+ ``vertical`` m (default half the separation) and from its
    start - ``seconds`` to its end + ``seconds`` (default separation / speed). Altitudes are
    ``origin alt + z`` with reference ``W84``: right when the origin's altitude is its height
    above the WGS-84 ellipsoid (docs/fleet.md says what to do with an AMSL origin)."""
    from swarmpath.geodesy import local_to_geodetic

    s = plan.settings
    origin = origin if origin is not None else plan.scenario.origin
    if origin is None:
        raise FleetFormatError(f"{plan.scenario.source}: the scenario has no [origin]; give --origin LAT,LON,ALT")
    h = s.separation / 2 if horizontal is None else float(horizontal)
    vz = s.separation / 2 if vertical is None else float(vertical)
    dt = s.separation / s.speed if seconds is None else float(seconds)
    out = []
    for d in plan.drones:
        vols = []
        for t0, t1, p0, p1 in _pieces(d.trajectory, VOLUME_SECONDS):
            xy = _outline(p0, p1, h)
            lat, lon, _ = local_to_geodetic(origin, np.column_stack([xy, np.zeros(len(xy))]))
            lo = origin.alt + min(p0[2], p1[2]) - vz
            hi = origin.alt + max(p0[2], p1[2]) + vz
            vols.append({
                "volume": {
                    "outline_polygon": {"vertices": [{"lat": float(a), "lng": float(b)} for a, b in zip(lat, lon)]},
                    "altitude_lower": {"value": float(lo), "reference": "W84", "units": "M"},
                    "altitude_upper": {"value": float(hi), "reference": "W84", "units": "M"},
                },
                "time_start": {"value": rfc3339(s.epoch, t0 - dt), "format": "RFC3339"},
                "time_end": {"value": rfc3339(s.epoch, t1 + dt), "format": "RFC3339"},
            })
        out.append({"mission": d.mission, "volumes": vols})
    return {"format": VOLUMES_FORMAT, "scenario": plan.scenario.name, "epoch": s.epoch,
            "origin": origin.as_list(), "buffer": {"horizontal_m": h, "vertical_m": vz, "time_s": dt},
            "altitude": "origin alt + z (m), as a WGS-84 height", "drones": out}


def volumes_geojson(volumes: dict, plan=None, origin=None) -> dict:
    """The 4D volumes as an RFC 7946 FeatureCollection: one Polygon per volume (kind ``volume``,
    with drone, index, time_start, time_end, altitude_lower_m, altitude_upper_m) and, with
    ``plan``, each drone's trajectory as a LineString (kind ``trajectory``, its times in
    ``times``)."""
    feats = []
    for d in volumes["drones"]:
        for k, v in enumerate(d["volumes"]):
            ring = [[p["lng"], p["lat"]] for p in v["volume"]["outline_polygon"]["vertices"]]
            ring.append(ring[0])
            feats.append({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [ring]},
                          "properties": {"kind": "volume", "drone": d["mission"], "index": k,
                                         "time_start": v["time_start"]["value"], "time_end": v["time_end"]["value"],
                                         "altitude_lower_m": v["volume"]["altitude_lower"]["value"],
                                         "altitude_upper_m": v["volume"]["altitude_upper"]["value"]}})
    if plan is not None:
        from swarmpath.geodesy import local_to_geodetic

        origin = origin if origin is not None else plan.scenario.origin
        for d in plan.drones:
            lat, lon, alt = local_to_geodetic(origin, d.trajectory.xyz)
            lat, lon, alt = np.atleast_1d(lat), np.atleast_1d(lon), np.atleast_1d(alt)
            feats.append({"type": "Feature",
                          "geometry": {"type": "LineString",
                                       "coordinates": [[float(a), float(b), float(c)] for a, b, c in zip(lon, lat, alt)]},
                          "properties": {"kind": "trajectory", "drone": d.mission,
                                         "times": [float(t) for t in d.trajectory.t]}})
    return {"type": "FeatureCollection", "features": feats,
            "properties": {"epoch": volumes["epoch"], "origin": volumes["origin"], "altitude": volumes["altitude"]}}
