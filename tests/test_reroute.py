"""``swarmpath reroute``: the clear legs kept, the others replanned, the file written back in its
format and checked again (docs/check.md)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from swarmpath.cli import main
from swarmpath.geodesy import Origin, local_to_geodetic
from swarmpath.mission.check import check_path, errors
from swarmpath.mission.read import read_mission
from swarmpath.mission.reroute import reroute
from swarmpath.scenario import parse_scenario

ORIGIN = Origin(47.397742, 8.545594, 488.0)

FIELD = """
name = "field"
[origin]
lat = 47.397742
lon = 8.545594
alt = 488.0
[bounds]
x = [-100, 600]
y = [-300, 300]
z = [20, 100]
[drone]
diameter = 1.0
safety_distance = 10.0
[[missions]]
start = [0, 0, 50]
goal = [500, 0, 50]
[[no_fly_zones]]            # from the ground up, over all altitudes
polygon = [[200, -50], [300, -50], [300, 50], [200, 50]]
name = "Zone A"
[[obstacles]]
center = [400, 150]
radius = 20
height = 80
"""

EVALUATIONS = "300"


@pytest.fixture(scope="module")
def field():
    return parse_scenario(FIELD, source="field.toml")


@pytest.fixture
def field_file(tmp_path):
    f = tmp_path / "field.toml"
    f.write_text(FIELD)
    return f


def ll(x, y, z=0.0):
    lat, lon, _ = local_to_geodetic(ORIGIN, [x, y, z])
    return float(lat), float(lon)


def waypoint(x, y, alt):
    """A NAV_WAYPOINT as QGroundControl writes it (relative altitude)."""
    return {"AMSLAltAboveTerrain": None, "Altitude": alt, "AltitudeMode": 1, "autoContinue": True, "command": 16,
            "doJumpId": 0, "frame": 3, "params": [0, 0, 0, None, *ll(x, y, alt), alt], "type": "SimpleItem"}


def takeoff(alt):
    return {"AMSLAltAboveTerrain": None, "Altitude": alt, "AltitudeMode": 1, "autoContinue": True, "command": 22,
            "doJumpId": 0, "frame": 3, "params": [15, 0, 0, None, *ll(0, 0, alt), alt], "type": "SimpleItem"}


def command(number, params):
    """An item without a position (speed change, camera trigger, return): frame 2, as QGroundControl writes it."""
    return {"autoContinue": True, "command": number, "doJumpId": 0, "frame": 2, "params": params, "type": "SimpleItem"}


def qgc_plan(items):
    for i, it in enumerate(items, start=1):
        it["doJumpId"] = i
    return {
        "fileType": "Plan",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "groundStation": "QGroundControl",
        "mission": {"cruiseSpeed": 15, "firmwareType": 12, "globalPlanAltitudeMode": 1, "hoverSpeed": 5,
                    "items": items, "plannedHomePosition": [ORIGIN.lat, ORIGIN.lon, ORIGIN.alt], "vehicleType": 2,
                    "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        "version": 1,
    }


def qgc_crossing():
    """Take-off, a speed change, waypoints at 50 m with a camera trigger among them, return to launch;
    the leg wp 5 -> 6 crosses Zone A, and so does the return from wp 7 to home."""
    return qgc_plan([
        takeoff(30.0),
        command(178, [1, 8, -1, 0, 0, 0, 0]),  # DO_CHANGE_SPEED
        waypoint(0, 0, 50.0),
        command(206, [25, 0, 1, 0, 0, 0, 0]),  # DO_SET_CAM_TRIGG_DIST
        waypoint(100, 0, 50.0),
        waypoint(450, 0, 50.0),
        waypoint(500, 0, 50.0),
        command(20, [0, 0, 0, 0, 0, 0, 0]),  # RETURN_TO_LAUNCH
    ])


def run(capsys, *args):
    status = main(["reroute", *map(str, args), "--evaluations", EVALUATIONS])
    out = capsys.readouterr()
    return status, out.out.splitlines(), out.err.splitlines()


def test_qgc_plan_crossing_a_zone_is_repaired_keeping_its_items(field_file, tmp_path, capsys):
    src = tmp_path / "mission.plan"
    plan = qgc_crossing()
    src.write_text(json.dumps(plan, indent=4))
    fixed = tmp_path / "fixed.plan"
    status, out, err = run(capsys, src, "--scenario", field_file, "-o", fixed)
    assert status == 0, (out, err)
    assert out[0].endswith("2 problems (2 zones): not flyable")
    assert any(line.startswith("rerouted leg 3 (wp 5 -> 6)") for line in out)
    assert any(line.startswith("rerouted leg 5 (wp 7 -> return 8)") for line in out)
    assert any(line.startswith("after: ") and line.endswith("no problems: flyable") for line in out)
    new = json.loads(fixed.read_text())
    items = new["mission"]["items"]
    # the take-off first, the return last, every other item kept in its order, new waypoints spliced in
    kept = [it["command"] for it in items if it["command"] != 16]
    assert kept == [22, 178, 206, 20]
    assert items[0] == {**plan["mission"]["items"][0], "doJumpId": 1}
    assert items[-1]["command"] == 20
    assert [it["doJumpId"] for it in items] == list(range(1, len(items) + 1))
    old_wp = [it["params"][4:6] for it in plan["mission"]["items"] if it["command"] == 16]
    new_wp = [it["params"][4:6] for it in items if it["command"] == 16]
    assert all(p in new_wp for p in old_wp)  # every clear waypoint kept as it was
    assert len(new_wp) > len(old_wp)
    added = [it for it in items if it["command"] == 16 and it["params"][4:6] not in old_wp]
    for it in added:  # as QGroundControl writes a waypoint, at the mission's 50 m where it stays clear
        assert (it["frame"], it["AltitudeMode"], it["type"], it["autoContinue"]) == (3, 1, "SimpleItem", True)
        assert it["params"][6] == it["Altitude"] == pytest.approx(50.0)
    for key in ("geoFence", "rallyPoints", "fileType", "version", "groundStation"):
        assert new[key] == plan[key]
    assert new["mission"]["plannedHomePosition"] == plan["mission"]["plannedHomePosition"]
    # the same checker on the written file
    assert main(["check", str(fixed), "--scenario", str(field_file)]) == 0


def test_reroute_library_keeps_clear_legs_and_the_result_is_clean(field, tmp_path):
    src = tmp_path / "mission.plan"
    src.write_text(json.dumps(qgc_crossing()))
    m = read_mission(src, field)
    r = reroute(field, m, evaluations=int(EVALUATIONS))
    assert r.status == "repaired" and not errors(r.after)
    assert [run.status for run in r.runs] == ["repaired", "repaired"]
    # the points before the first run and between the runs are the mission's own
    first = r.runs[0]
    np.testing.assert_array_equal(r.points[:first.s + 1], m.xyz[:first.s + 1])
    assert not errors(check_path(field, r.points, r.terminal))


def test_wpl_is_renumbered_and_do_jump_follows_its_item(field_file, tmp_path, capsys):
    home = ll(0, 0)
    rows = ["QGC WPL 110", f"0\t1\t0\t16\t0\t0\t0\t0\t{home[0]!r}\t{home[1]!r}\t488.0\t1"]
    pts = [(0, 0), (100, 0), (450, 0), (500, 0)]
    for i, (x, y) in enumerate(pts, start=1):
        la, lo = ll(x, y, 50)
        rows.append(f"{i}\t0\t3\t16\t0\t0\t0\t0\t{la!r}\t{lo!r}\t50\t1")
    rows.append("5\t0\t2\t177\t4\t2\t0\t0\t0\t0\t0\t1")  # DO_JUMP to row 4 (wp at x = 500), twice
    src = tmp_path / "m.waypoints"
    src.write_text("\n".join(rows) + "\n")
    out = tmp_path / "fixed.waypoints"
    status, lines, err = run(capsys, src, "--scenario", field_file, "-o", out)
    assert status == 0, (lines, err)
    text = out.read_text().splitlines()
    assert text[0] == "QGC WPL 110" and text[1] == rows[1]
    fields = [line.split("\t") for line in text[1:]]
    assert [int(f[0]) for f in fields] == list(range(len(fields)))
    jump = next(f for f in fields if f[3] == "177")
    target = next(f for f in fields if f[8:10] == rows[5].split("\t")[8:10])  # the wp at x = 500
    assert jump[4] == target[0] and int(target[0]) > 4
    assert main(["check", str(out), "--scenario", str(field_file)]) == 0


def plan_json(tmp_path, field_file, waypoints):
    assert main(["plan", str(field_file), "--evaluations", "200", "--no-figure", "--out", str(tmp_path / "p")]) == 0
    f = tmp_path / "p" / "plan.json"
    data = json.loads(f.read_text())
    data["waypoints"] = waypoints
    f.write_text(json.dumps(data))
    return f


def test_plan_json_reroute_is_a_feasible_plan(field_file, tmp_path, capsys):
    from swarmpath.planner import load_plan

    src = plan_json(tmp_path, field_file, [[0, 0, 50], [100, 0, 50], [450, 0, 60], [500, 0, 50]])
    capsys.readouterr()
    out = tmp_path / "fixed.json"
    status, lines, err = run(capsys, src, "-o", out)  # a plan JSON carries its scenario
    assert status == 0, (lines, err)
    result = load_plan(out)
    assert result.feasible and result.algorithm == "reroute"
    np.testing.assert_allclose(result.waypoints[:2], [[0, 0, 50], [100, 0, 50]])
    np.testing.assert_allclose(result.waypoints[-2:], [[450, 0, 60], [500, 0, 50]])
    inner = result.waypoints[2:-2]
    assert len(inner) >= 1
    # the mission's altitudes: from 50 m at x = 100 to 60 m at x = 450, where the legs stay clear
    assert np.all((inner[:, 2] >= 50.0 - 1e-9) & (inner[:, 2] <= 60.0 + 1e-9))


@pytest.mark.parametrize("fmt,ext", [("geojson", ".geojson"), ("kml", ".kml"), ("csv", ".csv")])
def test_line_formats_are_written_back(fmt, ext, field, field_file, tmp_path, capsys):
    from swarmpath.export import export_path

    pts = np.array([[0, 0, 50], [100, 0, 50], [450, 0, 50], [500, 0, 50]], dtype=float)
    src = tmp_path / f"m{ext}"
    export_path(pts, field, fmt, src)
    out = tmp_path / f"fixed{ext}"
    status, lines, err = run(capsys, src, "--scenario", field_file, "-o", out)
    assert status == 0, (lines, err)
    m = read_mission(out, field)
    assert m.format == fmt and not errors(check_path(field, m.xyz))
    np.testing.assert_allclose(m.xyz[[0, 1, -2, -1]], pts, atol=1e-6)
    if fmt == "geojson":  # the scene's features kept, the waypoint points redone
        doc = json.loads(out.read_text())
        kinds = [f["properties"]["kind"] for f in doc["features"]]
        assert kinds.count("waypoint") == len(m.xyz) and "no_fly_zone" in kinds and "obstacle" in kinds


def test_no_route_exits_4(tmp_path, capsys):
    text = FIELD.replace("""polygon = [[200, -50], [300, -50], [300, 50], [200, 50]]""",
                         """polygon = [[[150, -100], [350, -100], [350, 100], [150, 100]],
           [[200, -50], [200, 50], [300, 50], [300, -50]]]""")
    scen = tmp_path / "ring.toml"
    scen.write_text(text)
    loiter = waypoint(250, 0, 50.0)  # in the ring's hole: clear, but walled in, and kept (a loiter)
    loiter["command"] = 17
    src = tmp_path / "m.plan"
    src.write_text(json.dumps(qgc_plan([waypoint(0, 0, 50.0), loiter, waypoint(500, 0, 50.0)])))
    status, lines, err = run(capsys, src, "--scenario", scen, "-o", tmp_path / "fixed.plan")
    assert status == 4
    assert len(err) == 1 and err[0].startswith("swarmpath reroute: no route: ")
    assert (tmp_path / "fixed.plan").exists()


def test_landing_inside_an_obstacle_is_still_not_flyable(field_file, tmp_path, capsys):
    land = waypoint(400, 150, 0.0)
    land["command"] = 21
    src = tmp_path / "m.plan"
    src.write_text(json.dumps(qgc_plan([waypoint(0, 100, 50.0), waypoint(300, 150, 50.0), land])))
    status, lines, err = run(capsys, src, "--scenario", field_file, "-o", tmp_path / "fixed.plan")
    assert status == 3
    assert any(line.startswith("not rerouted") and "land 3" in line for line in lines)
    assert err == [f"swarmpath reroute: warning: still not flyable ({err[0].split('(')[1].split()[0]} problems); "
                   f"wrote {tmp_path / 'fixed.plan'}"]


def test_clean_mission_is_written_unchanged(field_file, tmp_path, capsys):
    plan = qgc_plan([takeoff(30.0), waypoint(0, 100, 50.0), waypoint(500, 100, 50.0), waypoint(500, 150, 50.0),
                     command(20, [0] * 7)])  # the return home passes north of Zone A
    src = tmp_path / "m.plan"
    src.write_text(json.dumps(plan))
    status, lines, _ = run(capsys, src, "--scenario", field_file)
    assert status == 0
    out = tmp_path / "m-rerouted.plan"  # the default output
    assert json.loads(out.read_text()) == plan


def test_figure_and_page_and_outputs_checked_first(field_file, tmp_path, capsys):
    src = tmp_path / "mission.plan"
    src.write_text(json.dumps(qgc_crossing()))
    blocker = tmp_path / "file"
    blocker.write_text("")
    status, _, err = run(capsys, src, "--scenario", field_file, "-o", tmp_path / "fixed.plan",
                         "--html", blocker / "page.html")
    assert status == 2 and len(err) == 1 and err[0].startswith("swarmpath reroute: error: --html")
    assert not (tmp_path / "fixed.plan").exists()
    status, _, err = run(capsys, src, "--scenario", field_file, "-o", src)
    assert status == 2 and "would overwrite the mission itself" in err[0]
    status, lines, _ = run(capsys, src, "--scenario", field_file, "-o", tmp_path / "fixed.plan",
                           "--figure", tmp_path / "f.png", "--html", tmp_path / "f.html")
    assert status == 0
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    page = (tmp_path / "f.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and "Zone A" in page and "after" in page
    assert [line for line in lines if line.startswith("wrote ")] == [
        f"wrote {tmp_path / 'fixed.plan'}", f"wrote {tmp_path / 'f.png'}", f"wrote {tmp_path / 'f.html'}"]
