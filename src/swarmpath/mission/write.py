"""Writing a mission back in its own format with some runs of waypoints replaced (``reroute``).

An edit replaces the points strictly between two kept points ``s < e`` of
:attr:`Mission.points` (all of them plain waypoints: :attr:`MissionPoint.movable`) by new ENU
points. Everything else of the file stays as it was:

* ``qgc``: the other items (take-off, camera, speed, loiter, landing, return, complex items) in
  their order; the new waypoints are ``SimpleItem`` NAV_WAYPOINT items (the fields QGroundControl
  writes, ``swarmpath export``'s) in the frame of the item before them (frame 0 AMSL, 3 above home
  or 10 above the terrain), put where the first replaced waypoint was (before the item of ``e``
  when none was replaced); ``doJumpId`` renumbered 1, 2, ... over every simple item (complex
  items' included) and each DO_JUMP's target (param 1) moved with its item; geofence, rally
  points and home untouched;
* ``wpl``: the same with rows; the index column renumbered (home stays row 0), DO_JUMP targets
  moved;
* ``plan``: the plan JSON with the new waypoints and their cost (``algorithm`` ``reroute``);
* ``geojson`` / ``kml``: the path's coordinates (absolute altitudes, ``origin alt + z``); the
  waypoint points ``swarmpath export`` adds (``kind`` ``waypoint``) redone for the new path;
* ``csv``: the rows redone, in the file's columns.
"""

from __future__ import annotations

import copy
import csv
import io
import json

import numpy as np

from swarmpath.mission.read import FRAME_AMSL, FRAME_RELATIVE, FRAME_TERRAIN, MAV_CMD_NAV_WAYPOINT

__all__ = ["render_mission", "Edit"]

MAV_CMD_DO_JUMP = 177
QGC_ALTITUDE_MODE = {0: 2, 3: 1, 10: 4}  # frame -> QGC AltitudeMode (AMSL, relative, terrain frame)


class Edit:
    """Replace the points strictly between ``s`` and ``e`` by ``xyz`` (ENU, ``(n, 3)``)."""

    def __init__(self, s: int, e: int, xyz) -> None:
        self.s, self.e = int(s), int(e)
        self.xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)

    def __repr__(self) -> str:
        return f"Edit({self.s}, {self.e}, {len(self.xyz)} points)"


def render_mission(mission, scenario, edits, new_points=None, plan_fields=None) -> str:
    """The text of ``mission`` with ``edits`` applied, in its own format. ``new_points``: the
    whole new ENU path (for the line formats; computed from the edits when None);
    ``plan_fields``: for ``plan``, the fields to put into the plan JSON (waypoints, cost...)."""
    edits = sorted(edits, key=lambda e: e.s)
    if new_points is None:
        new_points = apply_edits(mission.xyz, edits)
    writer = {"qgc": _qgc, "wpl": _wpl, "plan": _plan, "geojson": _geojson, "kml": _kml, "csv": _csv}[mission.format]
    return writer(mission, scenario, edits, np.asarray(new_points, dtype=float), plan_fields)


def apply_edits(xyz, edits) -> np.ndarray:
    """The points with the runs replaced."""
    xyz = np.asarray(xyz, dtype=float)
    out, at = [], 0
    for e in sorted(edits, key=lambda e: e.s):
        out.append(xyz[at:e.s + 1])
        out.append(e.xyz)
        at = e.e
    out.append(xyz[at:])
    return np.concatenate(out) if out else xyz


# --------------------------------------------------------------------------- MAVLink formats


def _frame_of(mission, point_index: int, default: int) -> int:
    """The altitude frame new waypoints after a point take: its item's when that is global."""
    p = mission.points[point_index]
    if p.item is not None and p.role not in ("return", "ground"):
        frame = mission.items[p.item][2] if mission.format == "qgc" else mission.items[p.item]["frame"]
        for group, base in ((FRAME_AMSL, 0), (FRAME_RELATIVE, 3), (FRAME_TERRAIN, 10)):
            if frame in group:
                return base
    return default


def _altitudes(mission, scenario, xyz, frame: int) -> np.ndarray:
    """The item altitude of ENU points in ``frame``."""
    if frame == 0:
        return mission.origin.alt + xyz[:, 2]
    if frame == 3:
        return xyz[:, 2] - (mission.home[2] if mission.home is not None else 0.0)
    return xyz[:, 2] - np.asarray(scenario.ground(xyz[:, 0], xyz[:, 1]), dtype=float)


def _new_items(mission, scenario, edit, default_frame):
    """(frame, lat, lon, alt) per new point of an edit."""
    from swarmpath.geodesy import local_to_geodetic

    frame = _frame_of(mission, edit.s, _frame_of(mission, edit.e, default_frame))
    if not len(edit.xyz):
        return []
    lat, lon, _ = local_to_geodetic(mission.origin, edit.xyz)
    alt = _altitudes(mission, scenario, edit.xyz, frame)
    return [(frame, float(a), float(b), float(c)) for a, b, c in zip(np.atleast_1d(lat), np.atleast_1d(lon), alt)]


def _plan_edits(mission, edits):
    """Per edit: the item indices (into mission.items) it removes, and the item index before
    which its new items go (after removal: where the first removed one was)."""
    out = []
    for e in edits:
        removed = [mission.points[i].item for i in range(e.s + 1, e.e)]
        if removed:
            at = removed[0]
        else:
            at = mission.points[e.e].item
        out.append((set(removed), at))
    return out


def _qgc(mission, scenario, edits, new_points, _fields) -> str:
    data = copy.deepcopy(mission.doc)
    items = data["mission"]["items"]
    mode = data["mission"].get("globalPlanAltitudeMode", 1)
    default_frame = {1: 3, 2: 0}.get(mode, 3)
    # mission.items: (number, command, frame, params, where, (top index, inner index)) per flattened item
    flat_at = [it[5] for it in mission.items]
    plans = _plan_edits(mission, edits)
    removed_top = {flat_at[k][0] for rem, _ in plans for k in rem}
    inserts = {}  # top index -> list of new item dicts (before it)
    old_numbers = {}  # id of an item dict -> its old sequence number
    for it in mission.items:
        top, inner = it[5]
        obj = items[top] if inner is None else _complex_items(items[top])[inner]
        old_numbers[id(obj)] = it[0]
    replaced_by = {}  # old sequence number of a removed item -> the first new item (dict)
    for e, (rem, at) in zip(edits, plans):
        new = [_qgc_waypoint(f, la, lo, al) for f, la, lo, al in _new_items(mission, scenario, e, default_frame)]
        top = flat_at[at][0]
        inserts.setdefault(top, []).extend(new)
        for k in rem:
            replaced_by[mission.items[k][0]] = new[0] if new else None
    out = []
    for i, item in enumerate(items):
        out.extend(inserts.get(i, []))
        if i not in removed_top:
            out.append(item)
    data["mission"]["items"] = out
    # renumber doJumpId over every simple item, complex items' generated ones included
    new_number = {}
    n = 0
    for item in out:
        for obj in ([item] if item.get("type") == "SimpleItem" else _complex_items(item)):
            n += 1
            if id(obj) in old_numbers:
                new_number[old_numbers[id(obj)]] = n
            obj["doJumpId"] = n
    for old, first in replaced_by.items():
        if first is not None:
            new_number.setdefault(old, first["doJumpId"])
    for item in out:
        for obj in ([item] if item.get("type") == "SimpleItem" else _complex_items(item)):
            if obj.get("command") == MAV_CMD_DO_JUMP and obj.get("params"):
                target = obj["params"][0]
                if isinstance(target, (int, float)) and int(target) in new_number:
                    obj["params"][0] = new_number[int(target)]
    from swarmpath.io import dumps_strict

    return dumps_strict(data, "qgc", indent=4) + "\n"


def _complex_items(item) -> list:
    inner = (item.get("TransectStyleComplexItem") or {}).get("Items")
    if inner is None:
        inner = item.get("Items")
    return inner if isinstance(inner, list) else []


def _qgc_waypoint(frame, lat, lon, alt) -> dict:
    return {
        "AMSLAltAboveTerrain": None,
        "Altitude": alt,
        "AltitudeMode": QGC_ALTITUDE_MODE[frame],
        "autoContinue": True,
        "command": MAV_CMD_NAV_WAYPOINT,
        "doJumpId": 0,  # renumbered
        "frame": frame,
        "params": [0, 0, 0, None, lat, lon, alt],
        "type": "SimpleItem",
    }


def _wpl(mission, scenario, edits, new_points, _fields) -> str:
    rows = mission.doc
    home = rows[:len(rows) - len(mission.items)]  # row 0 when it is home
    flown = [dict(r) for r in mission.items]
    plans = _plan_edits(mission, edits)
    removed = {k for rem, _ in plans for k in rem}
    inserts, replaced_by = {}, {}
    for e, (rem, at) in zip(edits, plans):
        new = [{"new": True, "frame": f, "command": MAV_CMD_NAV_WAYPOINT, "current": 0,
                "params": [0.0, 0.0, 0.0, 0.0, la, lo, al]}
               for f, la, lo, al in _new_items(mission, scenario, e, 3)]
        inserts.setdefault(at, []).extend(new)
        for k in rem:
            replaced_by[flown[k]["index"]] = new[0] if new else None
    out = []
    for k, r in enumerate(flown):
        out.extend(inserts.get(k, []))
        if k not in removed:
            out.append(r)
    start = 1 if home else 0
    new_index = {}
    for n, r in enumerate(out, start=start):
        r["_new_index"] = n
        if not r.get("new"):
            new_index[r["index"]] = n
    for old, first in replaced_by.items():
        if first is not None:
            new_index.setdefault(old, first["_new_index"])
    lines = ["QGC WPL 110"]
    for r in home:
        lines.append("\t".join(r["fields"]))
    for r in out:
        if r.get("new"):
            p = r["params"]
            fields = [str(r["_new_index"]), "0", str(r["frame"]), str(MAV_CMD_NAV_WAYPOINT),
                      *("0" for _ in range(4)), repr(p[4]), repr(p[5]), repr(float(p[6])), "1"]
        else:
            fields = list(r["fields"])
            fields[0] = str(r["_new_index"])
            if r["command"] == MAV_CMD_DO_JUMP and int(r["params"][0]) in new_index:
                fields[4] = str(new_index[int(r["params"][0])])
        lines.append("\t".join(fields))
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- ENU and line formats


def _plan(mission, scenario, edits, new_points, fields) -> str:
    from swarmpath.io import dumps_strict

    data = copy.deepcopy(mission.doc)
    data.update(fields or {"waypoints": new_points.tolist()})
    return dumps_strict(data, "plan", indent=2) + "\n"


def _geodetic(mission, xyz):
    from swarmpath.geodesy import local_to_geodetic

    lat, lon, alt = local_to_geodetic(mission.origin, xyz)
    return np.atleast_1d(lat), np.atleast_1d(lon), np.atleast_1d(alt)


def _role(i: int, n: int) -> str:
    return "start" if i == 0 else "goal" if i == n - 1 else "waypoint"


def _geojson(mission, scenario, edits, new_points, _fields) -> str:
    from swarmpath.io import dumps_strict

    doc = copy.deepcopy(mission.doc)
    lat, lon, alt = _geodetic(mission, new_points)
    coords = [[a, b, c] for a, b, c in zip(lon.tolist(), lat.tolist(), alt.tolist())]
    if isinstance(doc, tuple):  # a FeatureCollection and the path feature's index
        data, i = doc
        feats = data["features"]
        path = feats[i]
        path["geometry"]["coordinates"] = coords
        if isinstance(path.get("properties"), dict) and "waypoints" in path["properties"]:
            path["properties"]["waypoints"] = len(coords)
        had = [f for f in feats if (f.get("properties") or {}).get("kind") == "waypoint"]
        if had:
            kept = [f for f in feats if (f.get("properties") or {}).get("kind") != "waypoint"]
            at = kept.index(path) + 1
            new = [{"type": "Feature", "geometry": {"type": "Point", "coordinates": c},
                    "properties": {"index": k, "role": _role(k, len(coords)), "x": float(p[0]), "y": float(p[1]),
                                   "z": float(p[2]), "kind": "waypoint", "name": f"{_role(k, len(coords))} {k}"}}
                   for k, (c, p) in enumerate(zip(coords, new_points))]
            kept[at:at] = new
            data["features"] = kept
        out = data
    elif doc.get("type") == "Feature":
        doc["geometry"]["coordinates"] = coords
        out = doc
    else:
        doc["coordinates"] = coords
        out = doc
    return dumps_strict(out, "geojson", indent=1) + "\n"


def _kml(mission, scenario, edits, new_points, _fields) -> str:
    import xml.etree.ElementTree as ET

    root, line, coords_el = mission.doc
    root = copy.deepcopy(root)
    # find the same elements in the copy by position in the tree
    order = list(mission.doc[0].iter())
    copied = list(root.iter())
    line = copied[order.index(line)]
    coords_el = copied[order.index(coords_el)]
    lat, lon, alt = _geodetic(mission, new_points)
    mode = next(((c.text or "").strip() for c in line if c.tag.rsplit("}", 1)[-1] == "altitudeMode"), "absolute")
    if mode == "relativeToGround":
        alt = new_points[:, 2] - np.asarray(scenario.ground(new_points[:, 0], new_points[:, 1]), dtype=float)
    coords_el.text = " ".join(f"{a!r},{b!r},{float(c)!r}" for a, b, c in zip(lon.tolist(), lat.tolist(), alt.tolist()))
    ns = root.tag[:root.tag.index("}") + 1] if root.tag.startswith("{") else ""
    parent = {c: p for p in root.iter() for c in p}
    waypoint_marks = [pm for pm in root.iter(f"{ns}Placemark") if _kml_kind(pm, ns) == "waypoint"]
    if waypoint_marks:
        container = parent[waypoint_marks[0]]
        for pm in waypoint_marks:
            parent[pm].remove(pm)
        path_pm = line
        while path_pm is not None and path_pm.tag != f"{ns}Placemark":
            path_pm = parent.get(path_pm)
        at = list(container).index(path_pm) + 1 if path_pm in list(container) else len(container)
        from swarmpath.io import dumps_strict

        for k, p in enumerate(new_points):
            pm = ET.Element(f"{ns}Placemark")
            role = _role(k, len(new_points))
            ET.SubElement(pm, f"{ns}name").text = f"{role} {k}"
            ET.SubElement(pm, f"{ns}description").text = dumps_strict(
                {"index": k, "role": role, "x": float(p[0]), "y": float(p[1]), "z": float(p[2]), "kind": "waypoint"},
                "kml")
            g = ET.SubElement(pm, f"{ns}Point")
            ET.SubElement(g, f"{ns}altitudeMode").text = "absolute"
            ET.SubElement(g, f"{ns}coordinates").text = f"{lon[k]!r},{lat[k]!r},{float(alt[k])!r}"
            container.insert(at + k, pm)
    if ns:
        ET.register_namespace("", ns[1:-1])
    ET.indent(root, space=" ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _kml_kind(pm, ns) -> "str | None":
    d = pm.find(f"{ns}description")
    if d is None or not d.text:
        return None
    try:
        value = json.loads(d.text)
    except json.JSONDecodeError:
        return None
    return value.get("kind") if isinstance(value, dict) else None


def _csv(mission, scenario, edits, new_points, _fields) -> str:
    header, _body = mission.doc
    lat, lon, alt = (None, None, None)
    if mission.origin is not None:
        lat, lon, alt = _geodetic(mission, new_points)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for k, p in enumerate(new_points):
        values = {"index": k, "x": repr(float(p[0])), "y": repr(float(p[1])), "z": repr(float(p[2]))}
        if lat is not None:
            values.update(lat=repr(float(lat[k])), lon=repr(float(lon[k])), alt=repr(float(alt[k])))
        w.writerow([values.get(h, "") for h in header])
    return buf.getvalue()

