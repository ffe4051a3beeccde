"""``swarmpath check`` and :func:`swarmpath.mission.check.check_path` (docs/check.md).

Hand-made missions through each kind of problem, each checked against numbers worked out by
hand (how deep inside, how far short); every input format read back from ``swarmpath export``
with the same verdict as the plan JSON; bad input as one line and exit 2; and the checker's
verdict equal to ``PathCost.terms(...).feasible`` on random paths in scenes with cylinders,
polygons, floors and terrain.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from swarmpath.cli import main
from swarmpath.cost import PathCost
from swarmpath.geodesy import Origin, local_to_geodetic
from swarmpath.mission.check import check_path, checker_for, errors
from swarmpath.mission.read import MissionError, read_mission
from swarmpath.scenario import builtin_text, load_scenario, parse_scenario

ORIGIN = Origin(47.397742, 8.545594, 488.0)

HAND = """
name = "check-hand"
[origin]
lat = 47.397742
lon = 8.545594
alt = 488.0
[bounds]
x = [-100, 500]
y = [-200, 200]
z = [20, 70]
[drone]
diameter = 1.0
safety_distance = 10.0
[[missions]]
start = [0, 0, 30]
goal = [400, 0, 30]
[[obstacles]]              # a building 40 x 40, its roof at 30 m
polygon = [[40, -20], [80, -20], [80, 20], [40, 20]]
height = 30
name = "Block"
[[obstacles]]              # a cylinder of radius 15, 80 m tall
center = [200, 60]
radius = 15
height = 80
[[no_fly_zones]]           # a zone from 60 m up, 60 x 100
polygon = [[300, -50], [360, -50], [360, 50], [300, 50]]
floor = 60
name = "Zone A"
[[radars]]
center = [450, -190, 40]
r_min = 20
r_max = 60
"""


@pytest.fixture(scope="module")
def hand():
    return parse_scenario(HAND, source="check-hand.toml")


@pytest.fixture
def hand_file(tmp_path):
    f = tmp_path / "hand.toml"
    f.write_text(HAND)
    return f


def csv_mission(path, points):
    lines = ["index,x,y,z"] + [f"{i},{x},{y},{z}" for i, (x, y, z) in enumerate(points)]
    path.write_text("\n".join(lines) + "\n")
    return path


def run_check(capsys, *args):
    status = main(["check", *map(str, args)])
    out = capsys.readouterr()
    return status, out.out.splitlines(), out.err.splitlines()


def only(problems, kind=None):
    chosen = [p for p in problems if kind is None or p.kind == kind]
    assert len(chosen) == 1, problems
    return chosen[0]


# --------------------------------------------------------------------------- each kind of problem


def test_through_a_building_depth_and_length_inside(hand, hand_file, tmp_path, capsys):
    p = only(check_path(hand, [[0, 0, 25], [120, 0, 25]]))
    assert (p.kind, p.severity, p.what) == ("obstacle", "error", 'obstacles[0] "Block"')
    assert p.values["enters_at_m"] == pytest.approx(40.0)  # the west wall at x = 40
    assert p.values["depth_m"] == pytest.approx(20.0, abs=0.01)  # half of the 40 m width
    assert p.values["inside_m"] == pytest.approx(40.0)
    assert p.amount == pytest.approx(1.0 + 40.0)  # the cost's violation: D - 0 + the length inside
    assert p.where == pytest.approx((40.0, 0.0, 25.0))
    status, out, err = run_check(capsys, csv_mission(tmp_path / "m.csv", [[0, 0, 25], [120, 0, 25]]),
                                 "--scenario", hand_file)
    assert status == 3 and err == []
    assert out[0] == ('leg 1 (wp 0 -> 1): obstacle obstacles[0] "Block": enters it 40.0 m from wp 0, '
                      "20.0 m deep inside (40.0 m of the leg inside)")
    assert out[-1].endswith("1 problem (1 obstacle): not flyable")


def test_over_a_roof_within_d_plus_c_and_clear_above_it(hand):
    # 5 m above the roof: less than D + C = 11 m, so the building counts and the leg collides
    p = only(check_path(hand, [[0, 0, 35], [120, 0, 35]]))
    assert p.detail.endswith("; 5.0 m above its ceiling (z 30.0 m), less than D + C = 11.0 m")
    assert not check_path(hand, [[0, 0, 42], [120, 0, 42]])  # 12 m above: clear


def test_under_a_zone_floor_within_d_plus_c_and_clear_below_it(hand):
    p = only(check_path(hand, [[280, 0, 55], [380, 0, 55]]))
    assert (p.kind, p.what) == ("zone", 'no_fly_zones[0] "Zone A"')
    assert p.values["enters_at_m"] == pytest.approx(20.0)
    assert p.values["depth_m"] == pytest.approx(30.0, abs=0.01)  # the middle of the 60 m width
    assert p.values["inside_m"] == pytest.approx(60.0)
    assert p.detail.endswith("; 5.0 m below its floor (z 60.0 m), less than D + C = 11.0 m")
    assert not check_path(hand, [[280, 0, 48], [380, 0, 48]])  # 12 m below the floor: clear
    # starting inside, from above the floor
    p = only(check_path(hand, [[330, 0, 65], [330, 100, 65]]))
    assert p.detail.startswith("starts inside it, 30.0 m deep inside (50.0 m of the leg inside)")


def test_cylinder_chord_depth_and_a_graze_within_d(hand):
    p = only(check_path(hand, [[120, 50, 50], [280, 50, 50]]))  # 10 m from the axis, R = 15
    half = math.sqrt(15 ** 2 - 10 ** 2)
    assert p.values["enters_at_m"] == pytest.approx(80.0 - half)
    assert p.values["depth_m"] == pytest.approx(5.0)
    assert p.values["inside_m"] == pytest.approx(2 * half)
    assert p.amount == pytest.approx(1.0 + 15.0 - 10.0)  # D + R - d
    g = only(check_path(hand, [[120, 44.5, 50], [280, 44.5, 50]]))  # 15.5 m from the axis: within D + R
    assert g.detail == "passes 0.5 m from it, closer than D = 1.0 m"
    assert g.amount == pytest.approx(0.5) and g.where == pytest.approx((200.0, 44.5, 50.0))
    assert not check_path(hand, [[120, 43.9, 50], [280, 43.9, 50]])  # 16.1 m: clear


def test_out_of_the_band_marks_the_waypoint_and_both_legs(hand, hand_file, tmp_path, capsys):
    pts = [[0, 150, 30], [100, 150, 75], [200, 150, 30]]
    p = only(check_path(hand, pts))
    assert (p.kind, p.point, p.leg, p.amount) == ("band", 1, 0, pytest.approx(5.0))
    assert checker_for(hand).bad_legs(pts).tolist() == [True, True]
    status, out, _ = run_check(capsys, csv_mission(tmp_path / "m.csv", pts), "--scenario", hand_file)
    assert status == 3
    assert out[0] == "leg 1 (wp 0 -> 1): band: wp 1 at z 75.0 m, 5.0 m above the top of the band (20.0-70.0 m)"


def test_near_a_radar_is_a_warning_with_the_detection_term(hand, hand_file, tmp_path, capsys):
    pts = [[300, -150, 40], [500, -150, 40]]  # 40 m from the radar at its closest
    p = only(check_path(hand, pts))
    assert (p.kind, p.severity, p.what) == ("radar", "warning", "radars[0]")
    assert p.values["detection"] == pytest.approx((20 / 40) ** 4)
    assert p.where == pytest.approx((450.0, -150.0, 40.0))
    assert p.amount == pytest.approx(100 * 0.0625)
    status, out, _ = run_check(capsys, csv_mission(tmp_path / "m.csv", pts), "--scenario", hand_file)
    assert status == 0  # a warning does not make the mission unflyable
    assert out[0] == ("leg 1 (wp 0 -> 1): warning: radar radars[0]: passes 40.0 m from it (r_min 20.0 m, "
                      "r_max 60.0 m): detection P = 0.0625, threat T P = 6.25")
    assert out[-1].endswith("no problems, 1 warning (1 radar): flyable")


def test_clean_mission_exits_0(hand_file, tmp_path, capsys):
    status, out, err = run_check(capsys, csv_mission(tmp_path / "m.csv", [[0, 0, 30], [0, 100, 30], [-50, 150, 50]]),
                                 "--scenario", hand_file)
    assert status == 0 and err == [] and len(out) == 1
    assert out[0].endswith("2 legs checked against 3 volumes, the band 20-70 m, 1 radar: no problems: flyable")


def test_into_the_ground_over_static_1_terrain():
    s = load_scenario("static-1-terrain")
    need = s.drone.diameter + s.ground_clearance
    # a 2 m leg: shorter than the half-cell step, so its samples are its two ends, each 3 m above the ground
    p, q = (500.0, 300.0), (502.0, 300.0)
    pts = [[*p, float(s.ground(*p)) + 3.0], [*q, float(s.ground(*q)) + 3.0]]
    ground = only(check_path(s, pts), "ground")
    assert ground.amount == pytest.approx(need - 3.0)
    assert ground.values["above_ground_m"] == pytest.approx(3.0)
    band = [x for x in check_path(s, pts) if x.kind == "band"]  # 3 m above the ground: below the band's 50 m
    assert [b.amount for b in band] == [pytest.approx(47.0), pytest.approx(47.0)]


def test_into_a_ridge_by_the_hand_shortfall(tmp_path):
    grid = np.zeros((21, 21))
    grid[10, 10] = 50.0  # one node 50 m up at (100, 100), 10 m cells
    np.save(tmp_path / "map.npy", grid)
    (tmp_path / "t.toml").write_text("""
name = "ridge"
[bounds]
x = [0, 200]
y = [0, 200]
z = [20, 100]
[[missions]]
start = [0, 100, 45]
goal = [200, 100, 45]
[terrain]
file = "map.npy"
cell_size = 10.0
origin = [0, 0]
altitude_reference = "origin"
""")
    s = load_scenario(tmp_path / "t.toml")
    g = only(check_path(s, [[0, 100, 45], [200, 100, 45]]), "ground")
    # samples every 5 m hit the node: 45 - 50 = -5 m above the ground, D + C = 11 needed
    assert g.amount == pytest.approx(16.0)
    assert g.where == pytest.approx((100.0, 100.0, 45.0)) and g.along == pytest.approx(100.0)


def test_band_above_the_ground_left_between_waypoints_is_a_warning(tmp_path):
    grid = np.zeros((21, 21))
    grid[:, 10] = -60.0  # a trench along x = 100
    np.save(tmp_path / "map.npy", grid)
    (tmp_path / "t.toml").write_text("""
name = "trench"
[bounds]
x = [0, 200]
y = [0, 200]
z = [20, 60]
[[missions]]
start = [0, 100, 40]
goal = [200, 100, 40]
[terrain]
file = "map.npy"
cell_size = 10.0
origin = [0, 0]
""")
    s = load_scenario(tmp_path / "t.toml")
    p = only(check_path(s, [[0, 100, 40], [200, 100, 40]]))  # ENU z 40: 100 m above the trench's floor
    assert (p.kind, p.severity, p.amount) == ("band", "warning", pytest.approx(40.0))


# --------------------------------------------------------------------------- the cost's feasible


def polygons_over_terrain():
    text = builtin_text("static-1-terrain", absolute_paths=True) + """
[[obstacles]]
polygon = [[300, 150], [380, 150], [380, 230], [300, 230]]
height = 120
[[no_fly_zones]]
polygon = [[[450, 600], [600, 600], [600, 760], [450, 760]], [[500, 650], [540, 650], [540, 700], [500, 700]]]
floor = 300
ceiling = 420
altitude_reference = "origin"
"""
    return parse_scenario(text, source="polygons-over-terrain.toml")


def prism_scene():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from prism_scenes import prism_scenario

    return prism_scenario()


@pytest.mark.parametrize("make", [prism_scene, polygons_over_terrain, lambda: load_scenario("static-3"),
                                  lambda: load_scenario("spso")],
                         ids=["cylinders-polygons-floors", "polygons-over-terrain", "static-3", "spso"])
def test_checker_agrees_with_the_cost_on_random_paths(make):
    s = make()
    rng = np.random.default_rng(3)
    cost = PathCost(s, waypoints=4)
    span = cost.ub - cost.lb
    X = cost.lb + rng.random((150, cost.dimension)) * span
    X[:, 2::3] += rng.normal(0.0, 0.05 * span[2], X[:, 2::3].shape)  # now and then out of the band
    # and paths near a plan, feasible about as often as not
    import swarmpath

    planned = swarmpath.plan(s, waypoints=cost.n, evaluations=300, seed=0).waypoints
    near = cost.from_enu(planned)[1:-1].reshape(-1) + rng.normal(0.0, 0.02, (150, cost.dimension)) * span
    X = np.vstack([X, np.clip(near, cost.lb, cost.ub)])
    feasible = cost.terms(X).feasible if s.cost.model == "paper" else cost.flight_check(cost.paths(X))[0]
    paths = cost.to_enu(cost.paths(X))
    mine = np.array([not errors(check_path(s, p)) for p in paths])
    assert (mine == feasible).all(), np.flatnonzero(mine != feasible)
    fast = np.array([not checker_for(s).bad_legs(p).any() for p in paths])
    assert (fast == feasible).all()
    assert feasible.any() and not feasible.all()


# --------------------------------------------------------------------------- formats and frames


def write_plan(tmp_path, scenario_name_or_file, evaluations=300):
    out = tmp_path / "out"
    assert main(["plan", str(scenario_name_or_file), "--evaluations", str(evaluations), "--no-figure",
                 "--out", str(out)]) in (0, 3)
    return out / "plan.json"


@pytest.mark.parametrize("scenario", ["geo-example", "static-1-terrain"])
def test_every_export_format_reads_back_with_the_plans_verdict(scenario, tmp_path, capsys):
    plan = write_plan(tmp_path, scenario)
    capsys.readouterr()
    status, out, _ = run_check(capsys, plan)  # a plan JSON: its own scenario
    assert status == 0, out
    for fmt, ext in (("qgc", ".plan"), ("wpl", ".waypoints"), ("geojson", ".geojson"), ("kml", ".kml"),
                     ("csv", ".csv")):
        f = tmp_path / f"mission{ext}"
        assert main(["export", str(plan), "--format", fmt, "-o", str(f)]) == 0
        capsys.readouterr()
        got, lines, err = run_check(capsys, f, "--scenario", scenario)
        assert (got, err) == (status, []), (fmt, lines)
        assert lines[-1].endswith(": flyable")


def test_an_infeasible_path_reads_back_with_the_same_problems_in_every_format(hand, hand_file, tmp_path):
    from swarmpath.export import export_path

    pts = np.array([[0, 0, 25], [120, 0, 25], [280, 0, 55], [380, 0, 55], [380, 150, 75]], dtype=float)
    want = sorted((p.leg, p.kind, p.what) for p in errors(check_path(hand, pts)))
    assert [k for _, k, _ in want] == ["obstacle", "zone", "band"]
    for fmt, ext in (("qgc", ".plan"), ("wpl", ".waypoints"), ("geojson", ".geojson"), ("kml", ".kml"),
                     ("csv", ".csv")):
        f = tmp_path / f"m{ext}"
        export_path(pts, hand, fmt, f)
        m = read_mission(f, hand)
        np.testing.assert_allclose(m.xyz, pts, atol=1e-6, err_msg=fmt)
        got = sorted((p.leg, p.kind, p.what) for p in errors(check_path(hand, m.xyz, m.terminal)))
        assert got == want, fmt


def qgc_item(command, frame, lat=None, lon=None, alt=None, params=None, number=1):
    item = {"autoContinue": True, "command": command, "doJumpId": number, "frame": frame,
            "params": params or [0, 0, 0, None, lat, lon, alt], "type": "SimpleItem"}
    if alt is not None:
        item.update({"AMSLAltAboveTerrain": None, "Altitude": alt, "AltitudeMode": {0: 2, 5: 2, 3: 1, 6: 1, 10: 4}.get(frame, 1)})
    return item


def qgc_plan(items, home=(47.397742, 8.545594, 488.0)):
    for i, it in enumerate(items, start=1):
        it["doJumpId"] = i
    return {"fileType": "Plan", "geoFence": {"circles": [], "polygons": [], "version": 2},
            "groundStation": "QGroundControl",
            "mission": {"cruiseSpeed": 15, "firmwareType": 12, "globalPlanAltitudeMode": 1, "hoverSpeed": 5,
                        "items": items, **({"plannedHomePosition": list(home)} if home else {}),
                        "vehicleType": 2, "version": 2},
            "rallyPoints": {"points": [], "version": 2}, "version": 1}


def ll(x, y, z=0.0):
    lat, lon, _ = local_to_geodetic(ORIGIN, [x, y, z])
    return float(lat), float(lon)


def test_qgc_frames_map_to_enu_z(hand, tmp_path):
    home = (*ll(0, 0), 490.0)  # home 2 m above the origin's altitude
    items = [qgc_item(16, 3, *ll(0, 10, 52), 50.0), qgc_item(16, 6, *ll(0, 20, 52), 50.0),
             qgc_item(16, 0, *ll(0, 30, 52), 540.0), qgc_item(16, 5, *ll(0, 40, 52), 540.0)]
    f = tmp_path / "m.plan"
    f.write_text(json.dumps(qgc_plan(items, home)))
    m = read_mission(f, hand)
    assert m.xyz[:, 2] == pytest.approx([52.0, 52.0, 52.0, 52.0])  # home's 2 m + 50 above it; 540 - 488
    np.testing.assert_allclose(m.xyz[:, :2], [[0, 10], [0, 20], [0, 30], [0, 40]], atol=1e-6)
    assert [p.label for p in m.points] == ["wp 1", "wp 2", "wp 3", "wp 4"]


def test_qgc_terrain_frame_over_static_1_terrain(tmp_path):
    s = load_scenario("static-1-terrain")
    o = s.origin
    lat, lon, _ = local_to_geodetic(o, [[200, 100, 0], [300, 100, 0]])
    items = [qgc_item(16, 10, float(lat[0]), float(lon[0]), 100.0), qgc_item(16, 10, float(lat[1]), float(lon[1]), 80.0)]
    f = tmp_path / "m.plan"
    f.write_text(json.dumps(qgc_plan(items, (o.lat, o.lon, o.alt))))
    m = read_mission(f, s)
    ground = s.ground(m.xyz[:, 0], m.xyz[:, 1])
    assert m.xyz[:, 2] - ground == pytest.approx([100.0, 80.0])
    assert any("frame 10" in n for n in m.notes)


def test_takeoff_land_and_return_climb_and_descend(hand, tmp_path, capsys, hand_file):
    home = (*ll(0, 0), 488.0)
    items = [qgc_item(22, 3, None, None, 30.0, params=[15, 0, 0, None, None, None, 30.0]),  # at home
             qgc_item(178, 2, params=[1, 8, -1, 0, 0, 0, 0]),  # a speed change: no position
             qgc_item(16, 3, *ll(0, 100), 30.0),
             qgc_item(21, 3, *ll(60, 0), 0.0),  # a landing on Block's roof: the descent goes through it
             qgc_item(22, 3, *ll(60, 0), 30.0),
             qgc_item(16, 3, *ll(0, 100), 30.0),
             qgc_item(20, 2, params=[0, 0, 0, 0, 0, 0, 0])]
    f = tmp_path / "m.plan"
    f.write_text(json.dumps(qgc_plan(items, home)))
    m = read_mission(f, hand)
    assert [p.role for p in m.points] == ["ground", "takeoff", "waypoint", "land", "ground", "takeoff",
                                          "waypoint", "return", "ground"]
    assert m.terminal.tolist() == [True, False, False, True, True, False, False, True]
    np.testing.assert_allclose(m.xyz[1], [0, 0, 30], atol=1e-6)
    np.testing.assert_allclose(m.xyz[3], [60, 0, 30], atol=1e-6)  # flown to at the altitude before it
    np.testing.assert_allclose(m.xyz[4], [60, 0, 0], atol=1e-6)
    status, out, _ = run_check(capsys, f, "--scenario", hand_file)
    assert status == 3
    descents = [line for line in out if line.startswith("descent at land 4")]
    assert descents and 'obstacle obstacles[0] "Block": starts inside it' in descents[0]
    assert any(line.startswith("climb to takeoff 5: obstacle") for line in out)
    assert not any(": band:" in line for line in out)  # climbs and descents leave the band by design
    assert out[-1].startswith(f"{f}: 4 legs (and 4 climb/descent) checked")


def test_complex_item_waypoints_are_read_in_order_and_kept(hand, tmp_path):
    inner = [qgc_item(16, 3, *ll(0, 50, 30), 30.0), qgc_item(206, 2, params=[25, 0, 1, 0, 0, 0, 0]),
             qgc_item(16, 3, *ll(-50, 50, 30), 30.0)]
    survey = {"type": "ComplexItem", "complexItemType": "survey", "version": 5,
              "TransectStyleComplexItem": {"Items": inner, "version": 1}, "polygon": []}
    items = [qgc_item(16, 3, *ll(0, 0, 30), 30.0), survey, qgc_item(16, 3, *ll(-50, 100, 30), 30.0)]
    plan = qgc_plan([items[0], items[2]])
    plan["mission"]["items"] = items
    f = tmp_path / "m.plan"
    f.write_text(json.dumps(plan))
    m = read_mission(f, hand)
    # QGroundControl's numbering counts the survey's generated items (the camera trigger too)
    assert [p.label for p in m.points] == ["wp 1", "wp 2", "wp 4", "wp 5"]
    assert [p.movable for p in m.points] == [True, False, False, True]
    np.testing.assert_allclose(m.xyz[:, :2], [[0, 0], [0, 50], [-50, 50], [-50, 100]], atol=1e-6)


def test_wpl_home_row_and_relative_frame(hand, tmp_path):
    lat0, lon0 = ll(0, 0)
    rows = ["QGC WPL 110", f"0\t1\t0\t16\t0\t0\t0\t0\t{lat0!r}\t{lon0!r}\t498.0\t1"]
    for i, (x, y) in enumerate([(0, 50), (100, 50)], start=1):
        la, lo = ll(x, y)
        rows.append(f"{i}\t0\t3\t16\t0\t0\t0\t0\t{la!r}\t{lo!r}\t40\t1")
    f = tmp_path / "m.waypoints"
    f.write_text("\n".join(rows) + "\n")
    m = read_mission(f, hand)
    assert m.xyz[:, 2] == pytest.approx([50.0, 50.0])  # home 10 m above the origin + 40
    assert [p.label for p in m.points] == ["wp 1", "wp 2"]


def test_geojson_feature_collection_picks_the_path(hand, tmp_path):
    coords = [[*ll(x, y, 30)[::-1], 488.0 + 30.0] for x, y in ((0, 0), (0, 100))]
    doc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[0, 0, 0], [1, 1, 1]]},
         "properties": {"kind": "moving_obstacle_track"}},
        {"type": "Feature", "geometry": {"type": "LineString", "coordinates": coords}, "properties": {"kind": "path"}}]}
    f = tmp_path / "m.geojson"
    f.write_text(json.dumps(doc))
    np.testing.assert_allclose(read_mission(f, hand).xyz, [[0, 0, 30], [0, 100, 30]], atol=1e-6)


def test_report_json_fields(hand_file, tmp_path, capsys):
    report = tmp_path / "r.json"
    status, _, _ = run_check(capsys, csv_mission(tmp_path / "m.csv", [[0, 0, 25], [120, 0, 25]]),
                             "--scenario", hand_file, "--output", report)
    assert status == 3
    data = json.loads(report.read_text())
    assert data["format"] == "swarmpath.check/1" and data["flyable"] is False and data["errors"] == 1
    p = data["problems"][0]
    assert (p["leg"], p["stage"], p["from"], p["to"], p["kind"], p["severity"]) == (1, "leg", "wp 0", "wp 1",
                                                                                     "obstacle", "error")
    assert p["volume"] == 'obstacles[0] "Block"' and p["amount"] == pytest.approx(41.0) and p["unit"] == "m"
    assert p["where"]["x"] == pytest.approx(40.0)
    lat, lon = ll(40, 0, 25)
    assert (p["where"]["lat"], p["where"]["lon"]) == (pytest.approx(lat), pytest.approx(lon))
    assert p["values"]["depth_m"] == pytest.approx(20.0, abs=0.01)
    assert p["message"].startswith("leg 1 (wp 0 -> 1): obstacle")


# --------------------------------------------------------------------------- bad input


def bad_cases(tmp_path):
    """(mission file, extra args, words the one line must hold)."""
    cases = []

    def plan_file(name, items, home=(47.397742, 8.545594, 488.0)):
        f = tmp_path / name
        f.write_text(json.dumps(qgc_plan(items, home)))
        return f

    cases.append((tmp_path / "nowhere.plan", [], "nowhere.plan: no such file"))
    cases.append((plan_file("local.plan", [qgc_item(16, 1, *ll(0, 0), 30.0)]), [],
                  "mission.items[0].frame: 1 is not a global frame"))
    bad = qgc_item(16, 3, *ll(0, 0), 30.0)
    bad["params"][4] = "north"
    cases.append((plan_file("param.plan", [bad]), [], "mission.items[0].params[4]: expected a number or null"))
    cases.append((plan_file("nohome.plan", [qgc_item(16, 3, *ll(0, 0), 30.0), qgc_item(16, 3, *ll(0, 9), 30.0)],
                            home=None), [], "mission.items[0].frame: 3 (altitude above home), and the plan has no home"))
    cases.append((plan_file("terrain.plan", [qgc_item(16, 10, *ll(0, 0), 30.0), qgc_item(16, 10, *ll(9, 0), 30.0)]),
                  [], "frame: 10 (altitude above the terrain), and the scenario has no [terrain]"))
    wpl = tmp_path / "short.waypoints"
    wpl.write_text("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47.3\t8.5\t488\n")
    cases.append((wpl, [], "line 2: expected 12 tab-separated fields, got 11"))
    gj = tmp_path / "flat.geojson"
    gj.write_text(json.dumps({"type": "LineString", "coordinates": [[8.5, 47.3], [8.6, 47.3]]}))
    cases.append((gj, [], "coordinates[0]: no altitude"))
    kml = tmp_path / "ground.kml"
    kml.write_text('<kml xmlns="http://www.opengis.net/kml/2.2"><Placemark><LineString>'
                   "<coordinates>8.5,47.3,500 8.6,47.3,500</coordinates></LineString></Placemark></kml>")
    cases.append((kml, [], "LineString.altitudeMode: clampToGround: the path has no flight altitude"))
    csvf = tmp_path / "bad.csv"
    csvf.write_text("index,x,y,z\n0,0,0,30\n1,zero,0,30\n")
    cases.append((csvf, [], "line 3: expected numbers"))
    txt = tmp_path / "notes.txt"
    txt.write_text("hello\n")
    cases.append((txt, [], "cannot tell the format"))
    ok = plan_file("ok.plan", [qgc_item(16, 3, *ll(0, 0), 30.0), qgc_item(16, 3, *ll(0, 9), 30.0)])
    cases.append((ok, ["--output", str(tmp_path)], "--output"))
    cases.append((ok, ["--origin", "91,0,0"], "--origin: latitude 91 is outside"))
    cases.append((ok, ["--format", "geojson"], "ok.plan: type: expected LineString, Feature or FeatureCollection"))
    return cases


def test_bad_input_is_one_line_and_exit_2(hand_file, tmp_path, capsys):
    for mission, extra, words in bad_cases(tmp_path):
        status, out, err = run_check(capsys, mission, "--scenario", hand_file, *extra)
        assert status == 2, (mission, out, err)
        assert len(err) == 1 and err[0].startswith("swarmpath check: error: "), err
        assert words in err[0], (words, err[0])
        assert "Traceback" not in err[0]


def test_without_an_origin_or_a_scenario(tmp_path, capsys):
    f = tmp_path / "m.plan"
    f.write_text(json.dumps(qgc_plan([qgc_item(16, 3, *ll(0, 0), 60.0), qgc_item(16, 3, *ll(0, 9), 60.0)])))
    status, _, err = run_check(capsys, f, "--scenario", "static-1")
    assert status == 2 and "has no [origin] to place them on; give --origin LAT,LON,ALT" in err[0]
    status, _, err = run_check(capsys, f)
    assert status == 2 and err[0].startswith("swarmpath check: error: --scenario: a qgc mission needs the scenario")
    # with an explicit origin the same file is placed on static-1's frame
    status, out, _ = run_check(capsys, f, "--scenario", "static-1", "--origin", "47.397742,8.545594,488")
    assert status == 0 and out[-1].endswith(": flyable")


def test_read_mission_errors_are_mission_errors(hand, tmp_path):
    f = tmp_path / "m.json"
    f.write_text('{"type": "Polygon"}')
    with pytest.raises(MissionError, match="none of a QGroundControl plan"):
        read_mission(f, hand)


def test_check_speed_script_tiny(capsys):
    import importlib.util
    import sys
    from pathlib import Path

    bench = Path(__file__).resolve().parents[1] / "benchmarks"
    sys.path.insert(0, str(bench))
    spec = importlib.util.spec_from_file_location("bench_check_speed", bench / "check_speed.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.main(["--legs", "6", "--repeats", "1"])
    out = capsys.readouterr().out
    assert out.startswith("Machine: ")
    for name in ("survey 40 m", "survey 30 m", "random walk"):
        assert f"| {name} | 6 |" in out
