"""Export to QGroundControl / WPL / GeoJSON / KML / CSV, geodesy, geodetic scenarios, CLI errors."""

from __future__ import annotations

import csv
import io
import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import scenario
from swarmpath.cli import main
from swarmpath.export import ExportError, ExportOptions, Origin, OriginError, export_path, parse_origin, render
from swarmpath.geodesy import enu_to_geodetic, geodetic_to_enu, geodetic_to_local, local_to_geodetic
from swarmpath.scenario import ScenarioError, parse_scenario

A = 6378137.0  # WGS-84 semi-major axis (m)
KML = "{http://www.opengis.net/kml/2.2}"

# A hand-made two-waypoint mission: start (0, 0, 50) and goal (100, 0, 50) around an origin on
# the equator at longitude 0 and (ellipsoidal) altitude 100 m. There the origin is ECEF
# (A + 100, 0, 0), the ENU east axis is ECEF y and up is ECEF x, so the points are at ECEF
# (A + 150, 0, 0) and (A + 150, 100, 0): in the equatorial plane, latitude exactly 0, longitude
# atan2(y, x). Their altitude above the origin is z = 50 (the relative altitude); the absolute
# one is 100 + 50.
EQ = Origin(0.0, 0.0, 100.0)
TWO = np.array([[0.0, 0.0, 50.0], [100.0, 0.0, 50.0]])
GOAL_LON = math.degrees(math.atan2(100.0, A + 150.0))


def two_wp_scenario(extra: str = ""):
    return scenario(extra, start=(0, 0, 50), goal=(100, 0, 50))


# --------------------------------------------------------------------------- geodesy


@settings(max_examples=150, deadline=None)
@given(
    lat=st.floats(-85, 85), lon=st.floats(-180, 180), alt=st.floats(-400, 5000),
    r=st.floats(0, 5000), bearing=st.floats(0, 2 * math.pi), z=st.floats(-500, 500),
)
def test_enu_geodetic_enu_round_trip_within_1mm(lat, lon, alt, r, bearing, z):
    origin = Origin(lat, lon, alt)
    p = np.array([r * math.sin(bearing), r * math.cos(bearing), z])
    back = geodetic_to_enu(origin, *enu_to_geodetic(origin, p))
    assert np.max(np.abs(back - p)) < 1e-3
    back_local = geodetic_to_local(origin, *local_to_geodetic(origin, p))  # the exporters' altitude convention
    assert np.max(np.abs(back_local - p)) < 1e-3


def test_1000_m_east_of_an_origin_on_the_equator():
    # The point (1000, 0, 0) of the tangent plane at (0, 0, 0) is ECEF (A, 1000, 0): it lies in
    # the equatorial plane, so its latitude is exactly 0 and its longitude is atan2(1000, A); its
    # height is sqrt(A^2 + 1000^2) - A ~ 7.8 cm. The arc-length estimate 1000 / (A cos 0) rad =
    # 0.008983152841195 deg (worked out by hand) differs from atan2 by (1000/A)^3 / 3 ~ 1.3e-12 rad
    # = 7.3e-11 deg (8 micrometres on the ground), so it matches to 1e-10 deg.
    lat, lon, h = enu_to_geodetic(Origin(0.0, 0.0, 0.0), [1000.0, 0.0, 0.0])
    assert abs(float(lat)) < 1e-12
    assert float(lon) == pytest.approx(math.degrees(math.atan2(1000.0, A)), abs=1e-13)
    assert float(lon) == pytest.approx(0.008983152841195, abs=1e-10)
    assert 0.008983152841195 - float(lon) == pytest.approx(math.degrees((1000.0 / A) ** 3 / 3), rel=1e-3)
    assert float(h) == pytest.approx(math.hypot(A, 1000.0) - A, abs=1e-6)
    # the exporters' altitude is height above the origin: z = 0 -> origin altitude
    _, lon2, alt2 = local_to_geodetic(Origin(0.0, 30.0, 12.0), [1000.0, 0.0, 0.0])
    assert float(lon2) == pytest.approx(30.0 + math.degrees(math.atan2(1000.0, A + 12.0)), abs=1e-12)
    assert float(alt2) == 12.0


@pytest.mark.parametrize(
    "text, message",
    [
        ("91,0,0", "latitude 91 is outside [-90, 90]"),
        ("-90.5,0,0", "latitude -90.5 is outside"),
        ("0,180.1,0", "longitude 180.1 is outside [-180, 180]"),
        ("0,-181,0", "longitude -181 is outside"),
        ("47.4", "expected LAT,LON,ALT"),
        ("1,2,3,4", "expected LAT,LON,ALT"),
        ("a,b,c", "expected numbers"),
        ("nan,0,0", "latitude must be a finite number"),
        ("0,0,inf", "altitude must be a finite number"),
    ],
)
def test_parse_origin_rejects(text, message):
    with pytest.raises(OriginError) as info:
        parse_origin(text)
    assert message in str(info.value) and str(info.value).startswith("--origin:")
    assert "\n" not in str(info.value)


def test_parse_origin_accepts_edges_and_default_altitude():
    assert parse_origin("90,-180") == Origin(90.0, -180.0, 0.0)
    assert parse_origin(" -33.9, 151.2 , 12.5") == Origin(-33.9, 151.2, 12.5)


def test_scenario_loading_does_not_import_the_exporters():
    # Geodesy sits below both scenario loading and export: reading a scenario (a geodetic one
    # included) must not pull in swarmpath.export, which depends on the scenario in turn.
    import subprocess
    import sys

    probe = (
        "import sys\n"
        "from swarmpath.scenario import parse_scenario\n"
        "s = parse_scenario('[origin]\\nlat = 47.0\\nlon = 8.0\\n[bounds]\\nx = [-100, 100]\\ny = [-100, 100]\\n"
        "z = [0, 50]\\n[[missions]]\\nstart = {lat = 47.0, lon = 8.0, alt = 10.0}\\ngoal = [50, 50, 10]\\n')\n"
        "print(round(s.missions[0].start[2], 6), sorted(m for m in sys.modules if m.startswith('swarmpath.export')))\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["10.0", "[]"]


# --------------------------------------------------------------------------- WPL


def test_wpl_is_read_back_by_pymavlink(tmp_path):
    mavwp = pytest.importorskip("pymavlink.mavwp")
    path = tmp_path / "m.waypoints"
    export_path(TWO, two_wp_scenario(), "wpl", path, origin=EQ)
    assert path.read_text().splitlines()[0] == "QGC WPL 110"
    assert all(len(line.split("\t")) == 12 for line in path.read_text().splitlines()[1:])
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(path)) == 3
    home, start, goal = (loader.wp(i) for i in range(3))
    # row 0: home, current, frame 0 (global, absolute altitude = the origin's)
    assert (home.seq, home.current, home.frame, home.command, home.autocontinue) == (0, 1, 0, 16, 1)
    assert (home.x, home.y, home.z) == (0.0, 0.0, 100.0)
    for seq, wp, lon in ((1, start, 0.0), (2, goal, GOAL_LON)):
        assert (wp.seq, wp.current, wp.frame, wp.command, wp.autocontinue) == (seq, 0, 3, 16, 1)
        assert wp.x == pytest.approx(0.0, abs=1e-12)  # latitude
        assert wp.y == pytest.approx(lon, abs=1e-12)  # longitude
        assert wp.z == 50.0  # relative altitude = z
        assert (wp.param1, wp.param2, wp.param3, wp.param4) == (0, 0, 0, 0)


# --------------------------------------------------------------------------- QGroundControl .plan


def test_qgc_plan_field_by_field():
    # one obstacle beside the path, one no-fly zone: both become exclusion circles
    extra = ("[[obstacles]]\ncenter = [50, 60]\nradius = 10\nheight = 100\n"
             "[[no_fly_zones]]\ncenter = [50, -60]\nradius = 20\n")
    text, notes = render(TWO, two_wp_scenario(extra), "qgc", origin=EQ)
    plan = json.loads(text)
    assert notes == []
    assert set(plan) == {"fileType", "geoFence", "groundStation", "mission", "rallyPoints", "version"}
    assert (plan["fileType"], plan["version"], plan["groundStation"]) == ("Plan", 1, "QGroundControl")
    assert plan["rallyPoints"] == {"points": [], "version": 2}
    m = plan["mission"]
    assert m["version"] == 2 and m["firmwareType"] == 12 and m["vehicleType"] == 2  # PX4, multirotor
    assert m["cruiseSpeed"] == 15 and m["hoverSpeed"] == 5 and m["globalPlanAltitudeMode"] == 1
    assert m["plannedHomePosition"] == [0.0, 0.0, 100.0]  # below the start, at the origin's altitude
    assert len(m["items"]) == 2
    for i, (item, lon) in enumerate(zip(m["items"], (0.0, GOAL_LON))):
        assert set(item) == {"AMSLAltAboveTerrain", "Altitude", "AltitudeMode", "autoContinue", "command",
                             "doJumpId", "frame", "params", "type"}
        assert item["type"] == "SimpleItem" and item["command"] == 16 and item["frame"] == 3
        assert item["doJumpId"] == i + 1 and item["autoContinue"] is True
        assert item["AMSLAltAboveTerrain"] is None and item["Altitude"] == 50 and item["AltitudeMode"] == 1
        p = item["params"]
        assert p[:4] == [0, 0, 0, None] and p[6] == 50
        assert p[4] == pytest.approx(0.0, abs=1e-12) and p[5] == pytest.approx(lon, abs=1e-12)
    fence = plan["geoFence"]
    assert fence["version"] == 2 and fence["polygons"] == []
    assert [c["circle"]["radius"] for c in fence["circles"]] == [10, 20]
    for c, (x, y) in zip(fence["circles"], ((50, 60), (50, -60))):
        assert c["inclusion"] is False and c["version"] == 1
        back = geodetic_to_local(EQ, *c["circle"]["center"])
        assert back[:2] == pytest.approx([x, y], abs=1e-6)


def test_qgc_options_and_overflown_obstacle():
    # the path at z = 50 flies over a 30 m obstacle on its line: no fence circle for it (it would
    # trip the geofence), and a note says so
    extra = "[[obstacles]]\ncenter = [50, 0]\nradius = 10\nheight = 30\n"
    opts = ExportOptions(firmware="ardupilot", vehicle="fixedwing", cruise_speed=22.5)
    text, notes = render(TWO, two_wp_scenario(extra), "qgc", origin=EQ, options=opts)
    plan = json.loads(text)
    assert plan["mission"]["firmwareType"] == 3 and plan["mission"]["vehicleType"] == 1
    assert plan["mission"]["cruiseSpeed"] == 22.5
    assert plan["geoFence"]["circles"] == []
    assert notes == ["obstacles[0] left out of the geofence: the path flies over it (at least D + C clear)"]


@pytest.mark.parametrize(
    "kwargs, message",
    [({"firmware": "betaflight"}, "--firmware"), ({"vehicle": "rover"}, "--vehicle"),
     ({"cruise_speed": 0}, "--cruise-speed"), ({"hover_speed": float("nan")}, "--hover-speed")],
)
def test_export_options_rejected(kwargs, message):
    with pytest.raises(ExportError, match=message):
        ExportOptions(**kwargs)


def test_unknown_format_and_missing_origin():
    with pytest.raises(ExportError, match="unknown format 'gpx'; choose from qgc, wpl, geojson, kml, csv"):
        render(TWO, two_wp_scenario(), "gpx", origin=EQ)
    with pytest.raises(ExportError, match=r"test.toml: the scenario has no \[origin\]"):
        render(TWO, two_wp_scenario(), "csv")


# --------------------------------------------------------------------------- GeoJSON, KML, CSV

GIS_EXTRA = ("[[obstacles]]\ncenter = [50, 60]\nradius = 10\nheight = 100\n"
             "[[no_fly_zones]]\ncenter = [50, -60]\nradius = 20\n"
             "[[radars]]\ncenter = [150, 150, 50]\nr_min = 10\nr_max = 40\n")


def _ring_area(ring) -> float:
    """Shoelace area in (lon, lat): > 0 for a counter-clockwise ring."""
    x, y = np.asarray(ring)[:, 0], np.asarray(ring)[:, 1]
    return 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))


def test_geojson_validates_and_has_the_scene():
    geojson = pytest.importorskip("geojson")
    text, _ = render(TWO, two_wp_scenario(GIS_EXTRA), "geojson", origin=EQ)
    obj = geojson.loads(text)
    assert obj.is_valid, obj.errors()
    feats = json.loads(text)["features"]  # (geojson.loads rounds coordinates to 6 decimals)
    kinds = [f["properties"]["kind"] for f in feats]
    assert kinds == ["path", "waypoint", "waypoint", "obstacle", "no_fly_zone", "radar_range", "radar_range"]
    line = feats[0]["geometry"]["coordinates"]
    assert line[0] == [0.0, 0.0, 150.0]  # [lon, lat, alt]: absolute alt = origin alt + z
    assert line[1][0] == pytest.approx(GOAL_LON, abs=1e-12) and line[1][2] == 150.0
    assert feats[2]["properties"]["role"] == "goal" and feats[2]["properties"]["x"] == 100.0
    for f, (cx, cy, radius) in zip(feats[3:], ((50, 60, 10), (50, -60, 20), (150, 150, 40), (150, 150, 10))):
        ring = f["geometry"]["coordinates"][0]
        assert ring[0] == ring[-1] and len(ring) == 65
        assert _ring_area(ring) > 0  # RFC 7946: exterior rings counter-clockwise
        local = geodetic_to_local(EQ, [c[1] for c in ring], [c[0] for c in ring], [c[2] for c in ring])
        assert np.hypot(local[:, 0] - cx, local[:, 1] - cy) == pytest.approx(radius, abs=1e-6)
    # the validator is not a rubber stamp: an open ring is refused
    broken = json.loads(text)
    broken["features"][3]["geometry"]["coordinates"][0].pop()
    assert not geojson.loads(json.dumps(broken)).is_valid


def test_kml_parses_with_the_right_coordinate_counts():
    waypoints = np.array([[0.0, 0.0, 50.0], [40.0, 20.0, 55.0], [100.0, 0.0, 50.0]])
    text, _ = render(waypoints, two_wp_scenario(GIS_EXTRA), "kml", origin=EQ)
    root = ET.fromstring(text.encode())
    placemarks = root.findall(f"./{KML}Document/{KML}Placemark")
    assert len(placemarks) == 1 + 3 + 1 + 1 + 2
    coords = [pm.find(f".//{KML}coordinates").text.split() for pm in placemarks]
    assert [len(c) for c in coords] == [3, 1, 1, 1, 65, 65, 65, 65]
    lon, lat, alt = (float(v) for v in coords[0][1].split(","))
    back = geodetic_to_local(EQ, lat, lon, alt)
    assert back == pytest.approx(waypoints[1], abs=1e-6)
    assert placemarks[0].find(f".//{KML}altitudeMode").text == "absolute"


def test_csv_columns_and_values():
    waypoints = np.array([[0.0, 0.0, 50.0], [40.0, 20.0, 55.0], [100.0, 0.0, 50.0]])
    text, _ = render(waypoints, two_wp_scenario(), "csv", origin=EQ)
    rows = list(csv.DictReader(io.StringIO(text)))
    assert list(rows[0]) == ["index", "x", "y", "z", "lat", "lon", "alt"]
    assert [int(r["index"]) for r in rows] == [0, 1, 2]
    got = np.array([[float(r[k]) for k in ("x", "y", "z")] for r in rows])
    assert np.array_equal(got, waypoints)
    assert [float(r["alt"]) for r in rows] == [150.0, 155.0, 150.0]
    assert float(rows[2]["lon"]) == pytest.approx(GOAL_LON, abs=1e-12) and float(rows[2]["lat"]) == 0.0


# --------------------------------------------------------------------------- geodetic scenarios

GEO = """
name = "geo"
[origin]
lat = 0.0
lon = 0.0
alt = 100.0
[bounds]
x = [-100, 2000]
y = [-100, 2000]
z = [40, 200]
[[missions]]
start = {{lat = 0.0, lon = 0.0, alt = 150.0}}
goal = {goal}
{extra}
"""


def geo_text(goal="[1500, 0, 50]", extra=""):
    return GEO.format(goal=goal, extra=extra)


def test_geodetic_positions_convert_to_enu():
    # With the origin at ECEF (A + 100, 0, 0), the ENU point (1000, 0, z) is ECEF
    # (A + 100 + z, 1000, 0): latitude 0, longitude atan2(1000, A + 100 + z). A position's alt is
    # absolute, so z = alt - origin alt; a 2-D centre sits at z = 0.
    lon_1000 = math.degrees(math.atan2(1000.0, A + 160.0))
    extra = (f"[[obstacles]]\ncenter = {{lat = 0.0, lon = {math.degrees(math.atan2(1000.0, A + 100.0))!r}}}\n"
             "radius = 30\nheight = 20\n"
             "[[radars]]\ncenter = {lat = 0.0, lon = 0.0, alt = 160.0}\nr_min = 10\nr_max = 50\n"
             f"[[moving_obstacles]]\nstart = {{lat = 0.0, lon = {lon_1000!r}, alt = 160}}\ngoal = [1000, 500, 60]\n")
    s = parse_scenario(geo_text(extra=extra), source="geo.toml")
    assert s.origin == Origin(0.0, 0.0, 100.0)
    assert s.missions[0].start == pytest.approx((0.0, 0.0, 50.0), abs=1e-9)
    assert s.obstacles[0].center == pytest.approx((1000.0, 0.0), abs=1e-6)
    assert s.radars[0].center == pytest.approx((0.0, 0.0, 60.0), abs=1e-9)
    assert s.moving_obstacles[0].start == pytest.approx((1000.0, 0.0, 60.0), abs=1e-6)
    # to_toml writes ENU numbers and the [origin]; reading it back gives an equal scenario
    again = parse_scenario(s.to_toml(), source="again.toml")
    assert again == s and again.origin == s.origin


@pytest.mark.parametrize(
    "goal, extra, message",
    [
        ("{lat = 91, lon = 0, alt = 150}", "", "geo.toml: missions[0].goal.lat: must be within [-90, 90], got 91"),
        ("{lat = 0, lon = -180.5, alt = 150}", "", "missions[0].goal.lon: must be within [-180, 180]"),
        ("{lat = 0, lon = 0.01}", "", "missions[0].goal.alt: missing required key"),
        ("{lat = 0, lon = 0.01, alt = 150, z = 3}", "", "missions[0].goal.z: unknown key"),
        ("[1500, 0, 50]", "[[no_fly_zones]]\ncenter = {lat = 0, lon = 0.01, alt = 5}\nradius = 5\n",
         "no_fly_zones[0].center.alt: unknown key"),
    ],
)
def test_geodetic_scenario_errors_name_the_key(goal, extra, message):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(geo_text(goal, extra), source="geo.toml")
    assert message in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize(
    "origin, message",
    [("lat = 95\nlon = 0", "origin.lat: must be within [-90, 90], got 95"),
     ("lat = 0\nlon = 360", "origin.lon: must be within [-180, 180], got 360"),
     ("lon = 0", "origin.lat: missing required key"),
     ("lat = 0\nlon = 0\nalt = 'high'", "origin.alt: expected a number")],
)
def test_bad_origin_table(origin, message):
    text = geo_text().replace("lat = 0.0\nlon = 0.0\nalt = 100.0", origin, 1)
    with pytest.raises(ScenarioError, match=message.replace("[", r"\[").replace("]", r"\]")):
        parse_scenario(text, source="geo.toml")


def test_geodetic_position_without_origin():
    text = geo_text().replace("[origin]\nlat = 0.0\nlon = 0.0\nalt = 100.0\n", "", 1)
    with pytest.raises(ScenarioError, match=r"missions\[0\].start: a geodetic position \(lat, lon\) needs an "
                                            r"\[origin\] table"):
        parse_scenario(text, source="geo.toml")


def test_builtin_geo_example_matches_static_1():
    # geo-example is static-1's layout written in lat/lon (rounded to 1e-6 deg, ~0.1 m)
    from swarmpath.scenario import load_scenario

    geo, s1 = load_scenario("geo-example"), load_scenario("static-1")
    assert geo.origin is not None and s1.origin is None
    for a, b in zip(geo.obstacles + geo.no_fly_zones, s1.obstacles + s1.no_fly_zones):
        assert a.center == pytest.approx(b.center, abs=0.15) and a.radius == b.radius
    assert geo.missions[0].start == pytest.approx(s1.missions[0].start, abs=0.15)
    assert geo.radars[0].center == pytest.approx(s1.radars[0].center, abs=0.15)


# --------------------------------------------------------------------------- CLI


@pytest.fixture(scope="module")
def plan_files(tmp_path_factory):
    from swarmpath.planner import plan

    root = tmp_path_factory.mktemp("plans")
    enu = plan("static-1", algorithm="pso", seed=1, population=8, iterations=3, waypoints=3)
    geo = plan("geo-example", algorithm="pso", seed=1, population=8, iterations=3, waypoints=3)
    return enu.save(root / "enu" / "plan.json"), geo.save(root / "geo" / "plan.json")


@pytest.mark.parametrize("fmt, ext", [("qgc", ".plan"), ("wpl", ".waypoints"), ("geojson", ".geojson"),
                                      ("kml", ".kml"), ("csv", ".csv")])
def test_cli_export_every_format(plan_files, tmp_path, fmt, ext, capsys):
    enu, _ = plan_files
    out = tmp_path / f"x{ext}"
    assert main(["export", str(enu), "--format", fmt, "--origin", "47.397742,8.545594,488", "-o", str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    assert out.stat().st_size > 100
    assert sorted(p.name for p in tmp_path.iterdir()) == [out.name]  # no temporary file left


def test_cli_export_uses_the_scenarios_origin(plan_files, tmp_path, capsys):
    _, geo = plan_files
    out = tmp_path / "geo.csv"
    assert main(["export", str(geo), "-f", "csv", "-o", str(out)]) == 0
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    start = rows[0]
    # the start was written as lat 47.398641, lon 8.548243, alt 638 in the scenario
    assert float(start["lat"]) == pytest.approx(47.398641, abs=1e-9)
    assert float(start["lon"]) == pytest.approx(8.548243, abs=1e-9)
    assert float(start["alt"]) == pytest.approx(638.0, abs=1e-9)


def test_plan_with_export_writes_both(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["plan", "static-1", "-a", "pso", "-N", "8", "-T", "3", "-n", "3", "--no-figure",
                 "--export", "qgc", "--origin=-35.363261,149.165230,584", "--firmware", "ardupilot",
                 "-d", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["plan.json", "plan.plan"]
    plan = json.loads((out / "plan.plan").read_text())
    wps = json.loads((out / "plan.json").read_text())["waypoints"]
    assert plan["mission"]["firmwareType"] == 3 and len(plan["mission"]["items"]) == len(wps) == 5
    assert [it["params"][6] for it in plan["mission"]["items"]] == [p[2] for p in wps]


def _one_line_error(capsys, argv, expected):
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2
    assert expected in err and err.count("\n") == 1 and "Traceback" not in err
    return err


@pytest.mark.parametrize(
    "args, expected",
    [
        (["--origin", "91,8,400"], "--origin: latitude 91 is outside [-90, 90]"),
        (["--origin", "47,181,400"], "--origin: longitude 181 is outside [-180, 180]"),
        (["--origin", "47;8;400"], "--origin: expected LAT,LON,ALT"),
        ([], "has no [origin]; give the ENU frame's origin with --origin LAT,LON,ALT"),
        (["--origin", "47,8,400", "--cruise-speed", "-3"], "--cruise-speed: must be a positive number"),
    ],
)
def test_cli_export_bad_input(plan_files, tmp_path, capsys, args, expected):
    enu, _ = plan_files
    out = tmp_path / "x.plan"
    _one_line_error(capsys, ["export", str(enu), "-f", "qgc", "-o", str(out), *args], expected)
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_cli_export_rejects_a_json_that_is_not_a_plan(tmp_path, capsys):
    bad = tmp_path / "flight.json"
    bad.write_text(json.dumps({"format": "swarmpath.flight/1", "drones": []}))
    out = tmp_path / "x.kml"
    _one_line_error(capsys, ["export", str(bad), "-f", "kml", "--origin", "0,0,0", "-o", str(out)],
                    "flight.json: format: not a swarmpath plan")
    (tmp_path / "junk.json").write_text("{not json")
    _one_line_error(capsys, ["export", str(tmp_path / "junk.json"), "-f", "kml", "--origin", "0,0,0",
                             "-o", str(out)], "not valid JSON")
    assert not out.exists()


def test_cli_export_unknown_format(plan_files, tmp_path, capsys):
    enu, _ = plan_files
    with pytest.raises(SystemExit) as info:
        main(["export", str(enu), "-f", "gpx", "--origin", "0,0,0", "-o", str(tmp_path / "x.gpx")])
    err = capsys.readouterr().err
    assert info.value.code == 2 and "invalid choice: 'gpx'" in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_plan_export_without_origin_fails_before_planning(tmp_path, capsys):
    out = tmp_path / "out"
    _one_line_error(capsys, ["plan", "static-1", "--export", "wpl", "-d", str(out)],
                    "--export wpl: static-1 has no [origin]; give --origin LAT,LON,ALT")
    assert not out.exists()


def test_export_default_output_path_and_geojson_figure(plan_files, tmp_path, capsys):
    import shutil

    _, geo = plan_files
    plan_json = tmp_path / "plan.json"
    shutil.copy(geo, plan_json)
    assert main(["export", str(plan_json), "-f", "geojson"]) == 0  # -o defaults to plan.geojson beside it
    assert (tmp_path / "plan.geojson").exists()
    from swarmpath.viz.geo import main as geo_main

    png = tmp_path / "map.png"
    assert geo_main([str(tmp_path / "plan.geojson"), str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert geo_main([str(plan_json), str(tmp_path / "no.png")]) == 2  # a plan JSON is not GeoJSON
    assert "expected a GeoJSON FeatureCollection" in capsys.readouterr().err
    assert not (tmp_path / "no.png").exists()


# --------------------------------------------------------------------------- polygon volumes


def _prisms():
    from prism_scenes import prism_scenario

    return prism_scenario()


def _signed(ring) -> float:
    """Shoelace area of a ring of [x, y, ...] (closed or open): > 0 counter-clockwise."""
    a = np.asarray(ring, dtype=float)[:, :2]
    b = np.roll(a, -1, axis=0)
    return 0.5 * float(np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]))


def test_geojson_polygon_volumes_round_trip_to_the_enu_vertices():
    import pymap3d

    geojson = pytest.importorskip("geojson")
    s = _prisms()
    text, _ = render(TWO, s, "geojson", origin=EQ)
    assert geojson.loads(text).is_valid
    feats = [f for f in json.loads(text)["features"] if f["properties"]["kind"] in ("obstacle", "no_fly_zone")]
    assert [(f["properties"]["name"], f["geometry"]["type"]) for f in feats] == [
        ('obstacles[0] way/1 "Courtyard"', "Polygon"), ("obstacles[1]", "MultiPolygon"), ("obstacles[2]", "Polygon"),
        ('no_fly_zones[0] "Zone A"', "Polygon"), ("no_fly_zones[1]", "Polygon")]
    for f, v in zip(feats, s.volumes):
        if not hasattr(v, "parts"):
            assert f["properties"]["floor_m"] == 20 and len(f["geometry"]["coordinates"][0]) == 65  # the cylinder
            continue
        g = f["geometry"]["coordinates"]
        parts = [g] if f["geometry"]["type"] == "Polygon" else g
        assert len(parts) == len(v.parts)
        for part, rings in zip(parts, v.parts):
            assert len(part) == len(rings)
            for k, (ring, enu) in enumerate(zip(part, rings)):
                assert ring[0] == ring[-1] and len(ring) == len(enu) + 1  # closed
                assert (_signed(ring) > 0) == (k == 0)  # RFC 7946: exterior counter-clockwise, holes clockwise
                lon, lat, alt = np.asarray(ring[:-1]).T
                assert np.all(alt == 100.0)  # the footprint at the origin's altitude (z = 0)
                back = geodetic_to_local(EQ, lat, lon)  # pymap3d's exact maps, z = 0
                np.testing.assert_allclose(back[:, :2], enu, rtol=0, atol=1e-6)
                # and the positions are pymap3d's own for the ENU points (x, y, 0)
                plat, plon, _ = pymap3d.enu2geodetic(np.asarray(enu)[:, 0], np.asarray(enu)[:, 1], 0.0, 0.0, 0.0,
                                                     100.0, ell=pymap3d.Ellipsoid.from_name("wgs84"))
                np.testing.assert_allclose(lat, plat, rtol=0, atol=1e-12)
                np.testing.assert_allclose(lon, plon, rtol=0, atol=1e-12)
    court, parts, _, zone_a, zone_b = (f["properties"] for f in feats)
    assert (court["floor_m"], court["ceiling_m"], court["ceiling_alt_m"], court["area_m2"]) == (None, 30.0, 130.0, 3200.0)
    assert (court["id"], court["volume_name"], court["altitude_reference"]) == ("way/1", "Courtyard", "origin")
    assert (parts["floor_m"], parts["ceiling_m"], parts["floor_alt_m"], parts["area_m2"]) == (5.0, 25.0, 105.0, 1000.0)
    assert (zone_a["floor_alt_m"], zone_a["ceiling_alt_m"]) == (145.0, 155.0)
    assert (zone_b["floor_m"], zone_b["ceiling_m"]) == (None, 99999.0)


def test_kml_polygon_volumes_extruded_or_closed():
    text, _ = render(TWO, _prisms(), "kml", origin=EQ)
    root = ET.fromstring(text.encode())
    pms = {pm.find(f"{KML}name").text: pm for pm in root.findall(f"./{KML}Document/{KML}Placemark")}

    def polygons(name):
        return pms[name].findall(f".//{KML}Polygon")

    def alts(poly):
        return {float(c.split(",")[2]) for c in poly.find(f".//{KML}outerBoundaryIs//{KML}coordinates").text.split()}

    # on the ground, finite ceiling: one Polygon at the ceiling (origin alt 100 + 30), extruded, its hole inside
    (court,) = polygons('obstacles[0] way/1 "Courtyard"')
    assert court.find(f"{KML}extrude").text == "1" and court.find(f"{KML}altitudeMode").text == "absolute"
    assert alts(court) == {130.0} and len(court.findall(f"{KML}innerBoundaryIs")) == 1
    assert len(court.find(f".//{KML}outerBoundaryIs//{KML}coordinates").text.split()) == 5
    # floating from 5 to 25, two parts: per part a roof, a floor and a wall per edge (3 + 4)
    solid = polygons("obstacles[1]")
    assert pms["obstacles[1]"].find(f"{KML}MultiGeometry") is not None
    assert len(solid) == (2 + 3) + (2 + 4)
    assert [alts(p) for p in solid[:2]] == [{125.0}, {105.0}] and alts(solid[2]) == {105.0, 125.0}
    assert not any(p.find(f"{KML}extrude") is not None for p in solid)
    (zone_a_roof, *_), n_a = polygons('no_fly_zones[0] "Zone A"'), len(polygons('no_fly_zones[0] "Zone A"'))
    assert n_a == 2 + 4 and alts(zone_a_roof) == {155.0}
    # a ceiling of 99999 m is finite: extruded from there; the cylinder stays as the cylinders are
    (zone_b,) = polygons("no_fly_zones[1]")
    assert alts(zone_b) == {100.0 + 99999.0} and zone_b.find(f"{KML}extrude").text == "1"
    (cyl,) = polygons("obstacles[2]")
    assert cyl.find(f"{KML}altitudeMode").text == "clampToGround"
    desc = json.loads(pms['obstacles[0] way/1 "Courtyard"'].find(f"{KML}description").text)
    assert desc["ceiling_m"] == 30.0 and desc["kind"] == "obstacle"


def _fence(waypoints):
    text, notes = render(np.asarray(waypoints, dtype=float), _prisms(), "qgc", origin=EQ)
    return json.loads(text)["geoFence"], notes


def test_qgc_fence_polygons_cover_each_volume_clockwise_and_holes_stay_open():
    import shapely

    s = _prisms()
    fence, notes = _fence(TWO)  # along y = 0: beside every volume
    assert len(fence["circles"]) == 1  # the cylinder
    polys = fence["polygons"]
    # the courtyard in 2 pieces (its hole cut open), the two parts 1 each, each zone 1
    assert len(polys) == 2 + 2 + 1 + 1
    assert notes == ['obstacles[0] way/1 "Courtyard": with holes, written as several fence polygons that cover it '
                     "exactly (QGroundControl's polygons have no holes)"]
    enu = []
    for p in polys:
        assert set(p) == {"inclusion", "polygon", "version"} and p["inclusion"] is False and p["version"] == 1
        ring = p["polygon"]
        assert ring[0] != ring[-1] and len(ring) >= 3  # open, as QGC stores them
        assert _signed([[lon, lat] for lat, lon in ring]) < 0  # clockwise on the map (QGC's winding)
        enu.append(shapely.Polygon(geodetic_to_local(EQ, *np.asarray(ring).T)[:, :2]))
    court = enu[:2]
    assert sum(g.area for g in court) == pytest.approx(3200.0, abs=1e-4)  # pieces do not overlap ...
    assert shapely.union_all(court).symmetric_difference(s.obstacles[0].shapely()).area < 1e-3  # ... and cover it
    assert not any(g.contains(shapely.Point(50, 50)) for g in court)  # the hole stays open
    for g, v in zip(enu[2:], (s.obstacles[1].parts[0], s.obstacles[1].parts[1], *s.no_fly_zones)):
        ref = shapely.Polygon(v[0]) if isinstance(v, tuple) else v.shapely()
        assert g.symmetric_difference(ref).area < 1e-3


def test_qgc_fence_leaves_out_a_volume_the_path_clears_by_d_plus_c():
    # over the courtyard (ceiling 30) at z = 50 >= 30 + D + C = 41: left out, noted
    fence, notes = _fence([[0, 0, 50], [50, 30, 50], [100, 0, 50]])
    assert len(fence["polygons"]) == 2 + 1 + 1
    assert notes[0] == 'obstacles[0] way/1 "Courtyard" left out of the geofence: the path flies over it (at least D + C clear)'
    # at z = 40 the courtyard is not cleared (40 < 41): kept, and the plan collides
    fence, notes = _fence([[0, 0, 40], [50, 30, 40], [100, 0, 40]])
    assert len(fence["polygons"]) == 6
    assert notes[0].startswith('obstacles[0] way/1 "Courtyard": the path crosses it without clearing the ceiling')
    # through Zone A (45 to 55) at 50: kept; under it at 30 (<= 45 - 11 = 34): left out
    fence, notes = _fence([[0, 0, 50], [-50, -60, 50], [100, 0, 50]])
    assert len(fence["polygons"]) == 6 and 'no_fly_zones[0] "Zone A": the path crosses it' in notes[0]
    fence, notes = _fence([[0, 0, 30], [-50, -60, 30], [100, 0, 30]])
    assert len(fence["polygons"]) == 5
    assert notes[0] == 'no_fly_zones[0] "Zone A" left out of the geofence: the path flies under it (at least D + C clear)'
    # a leg that climbs through the ceiling's margin over the footprint is not clear, though its
    # end is high: 35 -> 50 across the courtyard
    fence, _ = _fence([[0, 0, 35], [50, 30, 50], [100, 0, 50]])
    assert len(fence["polygons"]) == 6


def test_qgc_fence_notes_list_many_volumes_at_once():
    from helpers import scenario

    blocks = "".join(f"[[obstacles]]\npolygon = [[{x}, 10], [{x + 5}, 10], [{x + 5}, 20], [{x}, 20]]\nheight = 10\n"
                     for x in range(10, 80, 10))
    text, notes = render(np.array([[0.0, 15.0, 50.0], [100.0, 15.0, 50.0]]), scenario(blocks, start=(0, 15, 50),
                                                                                     goal=(100, 15, 50)), "qgc", origin=EQ)
    assert json.loads(text)["geoFence"]["polygons"] == []
    assert notes == ["obstacles[0], obstacles[1], obstacles[2], obstacles[3], obstacles[4] and 2 more left out of "
                     "the geofence: the path flies over them (at least D + C clear)"]


def test_geojson_figure_draws_holes_and_parts():
    from swarmpath.viz.geo import geojson_figure
    from swarmpath.viz.scene import plt

    text, _ = render(TWO, _prisms(), "geojson", origin=EQ)
    fig = geojson_figure(json.loads(text))
    try:
        (ax,) = fig.axes
        paths = {p.get_gid(): p.get_path() for p in ax.patches}
        # obstacles: the courtyard's exterior and hole, the two parts, the cylinder's 64-gon
        assert list(paths["obstacle"].codes).count(1) == 5 and list(paths["no_fly_zone"].codes).count(1) == 2
        hole = paths["obstacle"].vertices[6:10]  # the courtyard's second ring: clockwise (left empty)
        assert _signed(hole) < 0
    finally:
        plt.close(fig)


# --------------------------------------------------------------------------- a mission you can fly


def _plan_file(path, s, waypoints, route_exists=None):
    """A plan JSON of ``waypoints`` (ENU) on scenario ``s``, as `swarmpath plan` writes one."""
    from swarmpath.cost import PathCost
    from swarmpath.planner import PlanResult

    w = np.asarray(waypoints, dtype=float)
    pc = PathCost(s, waypoints=max(1, len(w) - 2))
    r = PlanResult(scenario=s, algorithm="hand", params={}, seed=0, waypoints=w,
                   cost=pc.breakdown_of_path(pc.from_enu(w)), curve=np.zeros(1), evaluations=0, seconds=0.0,
                   route_exists=route_exists)
    return r.save(path)


# `swarmpath plan static-3 --algorithm hpsoboa --seed 0` (rounded to 1 mm): infeasible, its last
# leg (708.676, 0, 50) -> (800, 800, 150) passes 35.7 m from obstacles[8]'s axis (820, 660),
# inside its radius of 50, at about 135 m, far below its top at 400 m.
HPSOBOA = [[200.0, 100.0, 150.0], [138.009, 162.749, 82.426], [0.0, 0.0, 50.0], [118.226, 0.0, 50.0],
           [72.51, 68.601, 50.0], [0.0, 106.025, 109.031], [91.54, 158.894, 168.316], [35.574, 50.843, 101.313],
           [46.249, 0.0, 50.0], [0.0, 86.358, 50.0], [708.676, 0.0, 50.0], [800.0, 800.0, 150.0]]
# `swarmpath plan static-3 --seed 0` (the demo, rounded to 1 mm): feasible; waypoints 3-8 lie
# within 11 m of each other, consecutive ones 1.6-4.2 m apart.
DEMO = [[200.0, 100.0, 150.0], [284.512, 248.614, 150.834], [438.73, 417.566, 150.554], [606.128, 521.908, 149.964],
        [607.514, 522.749, 149.808], [608.903, 523.548, 149.812], [609.947, 525.052, 149.808],
        [610.36, 526.914, 149.861], [611.553, 530.907, 149.538], [626.405, 589.887, 150.584],
        [724.109, 693.689, 150.099], [800.0, 800.0, 150.0]]
ZURICH = ["--origin", "47.397742,8.545594,488"]


def _circles_enu(plan, origin):
    return [(*geodetic_to_local(origin, *c["circle"]["center"])[:2], c["circle"]["radius"])
            for c in plan["geoFence"]["circles"]]


def test_fence_keeps_the_cylinder_the_hpsoboa_path_crashes_into():
    from swarmpath.geometry import point_segment_distance
    from swarmpath.scenario import load_scenario

    s = load_scenario("static-3")
    c = s.obstacles[8]
    assert (c.center, c.radius, c.height) == ((820.0, 660.0), 50.0, 400.0)
    a, b = np.array(HPSOBOA[-2]), np.array(HPSOBOA[-1])
    d = float(point_segment_distance(np.array([c.center]), a[:2], b[:2])[0])
    assert d == pytest.approx(35.7, abs=0.1) and b[2] < c.height  # through it, below its top
    origin = Origin(47.397742, 8.545594, 488.0)
    text, notes = render(np.array(HPSOBOA), s, "qgc", origin=origin)
    circles = _circles_enu(json.loads(text), origin)
    assert len(circles) == 11  # all ten obstacles and the no-fly zone
    assert any(abs(x - 820) < 1e-6 and abs(y - 660) < 1e-6 and r == 50 for x, y, r in circles)
    assert not any("left out of the geofence" in n for n in notes)
    assert notes == ["obstacles[8]: the path crosses it without clearing the ceiling or floor by D + C (plan not "
                     "feasible); kept in the geofence"]


def test_fence_keeps_the_wall_of_a_walled_in_plan():
    # a wall of 100 m cylinders across the map (radius 25 every 40 m): no route; the path at
    # z = 50 goes through obstacles[2] and [3] (centres (50, -20) and (50, 20), 20 m off its line)
    wall = "".join(f"[[obstacles]]\ncenter = [50, {y}]\nradius = 25\nheight = 100\n" for y in range(-100, 201, 40))
    text, notes = render(np.array([[0, 0, 50], [50, 0, 50], [100, 0, 50]], dtype=float), two_wp_scenario(wall), "qgc",
                         origin=EQ)
    assert len(json.loads(text)["geoFence"]["circles"]) == 8  # every cylinder of the wall
    assert notes == ["obstacles[2] and obstacles[3]: the path crosses them without clearing the ceiling or floor by "
                     "D + C (plan not feasible); kept in the geofence"]


def test_fence_one_rule_for_circles_and_polygons_over_and_near():
    # one leg flies over a 30 m volume at 50 (>= 30 + D + C = 41: clear); a second leg passes
    # 5 m beside it at 40 (< 41, within D + C = 11, but more than D: feasible): in doubt, kept
    path = [[0, 0, 50], [100, 0, 50], [100, 15, 40], [0, 15, 40]]
    for extra in ("[[obstacles]]\ncenter = [50, 0]\nradius = 10\nheight = 30\n",
                  "[[obstacles]]\npolygon = [[40, -10], [60, -10], [60, 10], [40, 10]]\nheight = 30\n"):
        s = scenario(extra, start=(0, 0, 50), goal=(0, 15, 40))
        text, notes = render(np.array(path, dtype=float), s, "qgc", origin=EQ)
        fence = json.loads(text)["geoFence"]
        assert len(fence["circles"]) + len(fence["polygons"]) == 1
        assert notes == ["obstacles[0]: kept in the geofence, though the path crosses its footprint clear of it: "
                         "another leg passes within D + C of it less than D + C above or below; the drone will "
                         "meet this fence"]
        # without the low leg nearby (it passes 12 m away), left out
        far = [[0, 0, 50], [100, 0, 50], [100, 22, 40], [0, 22, 40]]
        s = scenario(extra, start=(0, 0, 50), goal=(0, 22, 40))
        text, notes = render(np.array(far, dtype=float), s, "qgc", origin=EQ)
        fence = json.loads(text)["geoFence"]
        assert fence["circles"] == [] and fence["polygons"] == []
        assert notes == ["obstacles[0] left out of the geofence: the path flies over it (at least D + C clear)"]


def _static3_plan(tmp_path, waypoints, name="plan.json"):
    from swarmpath.scenario import load_scenario

    return _plan_file(tmp_path / name, load_scenario("static-3"), waypoints)


def _refused(capsys, argv, *expected):
    """`argv` exits 3 with one line on stderr holding every `expected` phrase."""
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 3, err
    assert err.count("\n") == 1 and "Traceback" not in err
    for phrase in expected:
        assert phrase in err, err
    return err


@pytest.mark.parametrize("fmt", ["qgc", "wpl", "csv"])
def test_export_refuses_an_infeasible_plan_and_writes_nothing(tmp_path, capsys, fmt):
    plan_json = _static3_plan(tmp_path, HPSOBOA)
    out = tmp_path / f"p.{fmt}"
    err = _refused(capsys, ["export", str(plan_json), "-f", fmt, *ZURICH, "-o", str(out)],
                   "the plan is infeasible (violation 15.25 m)", "obstacles[8]", "leg 10-11", "nothing written",
                   "--allow-infeasible")
    assert err.startswith(f"swarmpath export: {plan_json}: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]  # nothing else, no temporary file


def test_export_refuses_a_waypoint_far_above_the_band(tmp_path, capsys):
    from swarmpath.planner import load_plan

    edited = [list(p) for p in DEMO]
    edited[5][2] = 1e6  # a hand edit: 1000 km up
    plan_json = _static3_plan(tmp_path, edited)
    r = load_plan(plan_json)  # re-costed on load: the band [50, 250] is left by 1e6 - 250 m
    assert r.feasible is False and r.cost.violation == pytest.approx(1e6 - 250.0)
    out = tmp_path / "p.waypoints"
    _refused(capsys, ["export", str(plan_json), "-f", "wpl", *ZURICH, "-o", str(out)],
             "waypoint 5 outside the flight band [50, 250] (z 1e+06)")
    assert not out.exists()
    # --allow-infeasible writes it as asked, with a note, and still exits 3
    assert main(["export", str(plan_json), "-f", "wpl", *ZURICH, "-o", str(out), "--allow-infeasible",
                 "--min-spacing", "0"]) == 3
    captured = capsys.readouterr()
    assert captured.out.startswith("note: exported although it cannot be flown as planned (allow infeasible): "
                                   "the plan is infeasible")
    assert "exported anyway (--allow-infeasible)" in captured.err and captured.err.count("\n") == 1
    rows = [line.split("\t") for line in out.read_text().splitlines()[1:]]
    assert float(rows[1 + 5][10]) == 1e6


def test_export_refuses_a_waypoint_off_the_map(tmp_path, capsys):
    edited = [list(p) for p in DEMO]
    edited[1][:2] = [-20.0, 150.0]  # west of x = 0, the map's edge; nothing in the way there
    plan_json = _static3_plan(tmp_path, edited)
    out = tmp_path / "p.plan"
    _refused(capsys, ["export", str(plan_json), "-f", "qgc", *ZURICH, "-o", str(out)],
             "waypoint 1 outside the map's bounds x [0, 1000], y [0, 1000]")
    assert not out.exists()


def test_export_refuses_a_plan_cut_to_two_points(tmp_path, capsys):
    # start -> goal straight: through obstacles[2], [3] and [7] of static-3
    plan_json = _static3_plan(tmp_path, [DEMO[0], DEMO[-1]])
    _refused(capsys, ["export", str(plan_json), "-f", "qgc", *ZURICH, "-o", str(tmp_path / "p.plan")],
             "the plan is infeasible", "it collides with obstacles[2], obstacles[3] and obstacles[7] (leg 0-1)")
    assert not (tmp_path / "p.plan").exists()


def test_export_plan_raises_and_allow_infeasible_reports(tmp_path):
    from swarmpath.export import InfeasiblePlanError, export_plan
    from swarmpath.planner import load_plan

    r = load_plan(_static3_plan(tmp_path, HPSOBOA))
    with pytest.raises(InfeasiblePlanError) as info:
        export_plan(r, "geojson", tmp_path / "p.geojson", origin=EQ)
    assert "obstacles[8]" in str(info.value) and len(info.value.problems) == 1
    assert not (tmp_path / "p.geojson").exists()
    report = export_plan(r, "geojson", tmp_path / "p.geojson", origin=EQ, allow_infeasible=True)
    assert report.problems == info.value.problems and report.notes[0].startswith("exported although")
    assert json.loads((tmp_path / "p.geojson").read_text())["features"][0]["properties"]["feasible"] is False
    # a feasible plan: nothing to say
    ok = export_plan(load_plan(_static3_plan(tmp_path, DEMO, "demo.json")), "csv", tmp_path / "d.csv", origin=EQ)
    assert ok.problems == () and ok.notes == ()


WALL = "".join(f"[[obstacles]]\ncenter = [50, {y}]\nradius = 25\nheight = 100\n" for y in range(-100, 201, 40))


def test_plan_export_of_an_infeasible_plan_writes_nothing(tmp_path, capsys):
    # static-3 with 2 particles x 1 iteration: infeasible (exit 3); with --export nothing is written
    out = tmp_path / "out"
    argv = ["plan", "static-3", "-a", "pso", "-N", "2", "-T", "1", "-n", "10", "--seed", "0", "--no-figure",
            "--export", "qgc", *ZURICH, "-d", str(out)]
    err = _refused(capsys, argv, "swarmpath plan: not exported: the plan is infeasible", "nothing written",
                   "--allow-infeasible")
    assert not out.exists()
    assert main([*argv, "--allow-infeasible"]) == 3
    captured = capsys.readouterr()
    assert sorted(p.name for p in out.iterdir()) == ["plan.json", "plan.plan"]
    assert "note: exported although it cannot be flown as planned" in captured.out
    assert "no feasible path found" in captured.err and err.count("\n") == 1


def test_plan_export_of_a_walled_in_plan_writes_nothing(tmp_path, capsys):
    toml = tmp_path / "wall.toml"
    toml.write_text(two_wp_scenario().to_toml() + WALL)
    out = tmp_path / "out"
    argv = ["plan", str(toml), "--no-figure", "--export", "wpl", "--origin", "0,0,0", "-d", str(out)]
    assert main(argv) == 4
    err = capsys.readouterr().err
    assert err.startswith("swarmpath plan: not exported: no route exists") and err.count("\n") == 1
    assert not out.exists()


def _wpl_enu(text, origin):
    """The ENU points of a WPL file's mission rows (row 0, home, left out; relative altitudes: z)."""
    rows = [line.split("\t") for line in text.splitlines()[1:]]
    return np.array([geodetic_to_local(origin, float(r[8]), float(r[9]), origin.alt + float(r[10])) for r in rows[1:]])


def test_min_spacing_merges_stacked_waypoints():
    # 40, 41, 42.5 and 44 m east: 41, 42.5 and 44 are within 5 m of 40 and merge into it
    w = np.array([[0, 0, 50], [40, 0, 50], [41, 0, 50], [42.5, 0, 50], [44, 0, 50], [70, 0, 50], [100, 0, 50]],
                 dtype=float)
    s = two_wp_scenario()
    text, notes = render(w, s, "wpl", origin=EQ)
    np.testing.assert_allclose(_wpl_enu(text, EQ), w[[0, 1, 5, 6]], atol=1e-6)
    assert notes == ["minimum spacing 5 m: merged waypoints 2-4 into 1 (1.00-4.00 m apart); 4 of the plan's 7 points "
                     "written"]
    # 0 keeps every waypoint; the spacing is a threshold, 1 m merges nothing here but 2 -> 1
    text, notes = render(w, s, "wpl", origin=EQ, options=ExportOptions(min_spacing=0))
    assert len(_wpl_enu(text, EQ)) == 7 and notes == []
    text, _ = render(w, s, "wpl", origin=EQ, options=ExportOptions(min_spacing=1.5))
    np.testing.assert_allclose(_wpl_enu(text, EQ)[:, 0], [0, 40, 42.5, 44, 70, 100], atol=1e-6)
    # QGC the same; the other formats carry every waypoint of the plan
    plan = json.loads(render(w, s, "qgc", origin=EQ)[0])
    assert len(plan["mission"]["items"]) == 4 and [i["doJumpId"] for i in plan["mission"]["items"]] == [1, 2, 3, 4]
    assert len(list(csv.DictReader(io.StringIO(render(w, s, "csv", origin=EQ)[0])))) == 7


def test_min_spacing_never_makes_the_path_infeasible():
    from swarmpath.cost import PathCost

    # a 4 m jog north at x = 50 around a cylinder at (75, -9), radius 11 (r_in = D + R = 12): the
    # path after the jog (y = 4) passes 13 m from its axis; merging the jog, straight from (50, 0)
    # to (130, 4), it would pass |(25, -9) x (80, 4)| / |(80, 4)| = 820 / 80.1 = 10.2 m from it
    # (the closest point at t = 1964 / 6416 = 0.31, inside the leg): a collision
    extra = "[[obstacles]]\ncenter = [75, -9]\nradius = 11\nheight = 100\n"
    s = scenario(extra, start=(0, 0, 50), goal=(130, 4, 50))
    w = np.array([[0, 0, 50], [50, 0, 50], [50, 4, 50], [130, 4, 50]], dtype=float)
    pc = PathCost(s, waypoints=2)
    assert pc.breakdown_of_path(w).feasible
    assert 820 / math.hypot(80, 4) < 12 and not pc.breakdown_of_path(w[[0, 1, 3]]).feasible
    text, notes = render(w, s, "wpl", origin=EQ)
    np.testing.assert_allclose(_wpl_enu(text, EQ), w, atol=1e-6)  # nothing merged
    assert notes == ["minimum spacing 5 m: kept waypoint 2 (4.00 m from its neighbour): merging it would make the "
                     "path infeasible"]


def test_min_spacing_on_the_static_3_demo(tmp_path, capsys):
    from helpers import dense_feasible
    from swarmpath.scenario import load_scenario

    s = load_scenario("static-3")
    gaps = np.linalg.norm(np.diff(np.array(DEMO), axis=0), axis=1)
    assert np.all(gaps[3:8] < 4.2) and np.all(np.delete(gaps, range(3, 8)) > 50)  # waypoints 3-8 stacked
    plan_json = _static3_plan(tmp_path, DEMO)
    out = tmp_path / "p.waypoints"
    assert main(["export", str(plan_json), "-f", "wpl", *ZURICH, "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert ("note: minimum spacing 5 m: merged waypoints 4-6 into 3 and waypoint 8 into 7 (1.63-4.95 m apart); "
            "8 of the plan's 12 points written") in printed
    enu = _wpl_enu(out.read_text(), Origin(47.397742, 8.545594, 488.0))
    np.testing.assert_allclose(enu, np.array(DEMO)[[0, 1, 2, 3, 7, 9, 10, 11]], atol=1e-6)
    assert np.linalg.norm(np.diff(enu, axis=0), axis=1).min() >= 5.0
    ok, margin = dense_feasible(s, enu)  # checked independently of the cost: dense samples
    assert ok and margin > 0.5
    # --min-spacing 0: all twelve; a negative spacing is bad input
    assert main(["export", str(plan_json), "-f", "wpl", *ZURICH, "-o", str(out), "--min-spacing", "0"]) == 0
    assert len(_wpl_enu(out.read_text(), Origin(47.397742, 8.545594, 488.0))) == 12
    capsys.readouterr()
    _one_line_error(capsys, ["export", str(plan_json), "-f", "wpl", *ZURICH, "-o", str(tmp_path / "n.waypoints"),
                             "--min-spacing", "-1"], "--min-spacing: must be a number of metres >= 0")


# Today's output of a 4-point path in every format (sha256), pinned: the options of the mission
# items (takeoff, end) are opt-in, and nothing here is closer than the minimum spacing.
PINNED = {
    "qgc": "e64fc08c46313b7b7ed24f128580d11e44f02bf4eb9bd239c8358d61007cb304",
    "wpl": "aaa05fadaa45dfcbf6974cea61e941d38504425247e259ef91f8a25d47719fc2",
    "geojson": "02bb5cdb01f328212707454505cd45876a3e514133edc6f99fc2f8b65b0a20ee",
    "kml": "d6be16eb49c8be0ec9d356425cc4db7d44a9060b44d0003c7f65c325cbb896f4",
    "csv": "07fc3e71a13bc9ecb28cdbcec7aabfec425e8a975ff9675d4c175972f97c2a37",
}
FOUR = np.array([[0.0, 0.0, 50.0], [40.0, 20.0, 55.0], [70.0, 30.0, 45.0], [100.0, 0.0, 50.0]])


@pytest.mark.parametrize("fmt", sorted(PINNED))
def test_default_output_is_unchanged_byte_for_byte(fmt):
    import hashlib

    text, notes = render(FOUR, two_wp_scenario(GIS_EXTRA), fmt, origin=EQ)
    assert hashlib.sha256(text.encode()).hexdigest() == PINNED[fmt] and notes == []


def _items(options, waypoints=FOUR, extra=GIS_EXTRA):
    text, notes = render(waypoints, two_wp_scenario(extra), "qgc", origin=EQ, options=options)
    return json.loads(text)["mission"]["items"], notes


def test_qgc_takeoff_and_end_items():
    # --takeoff without ALT: NAV_TAKEOFF (22) straight up to the start, which it replaces
    items, notes = _items(ExportOptions(takeoff="start"))
    assert [i["command"] for i in items] == [22, 16, 16, 16] and [i["doJumpId"] for i in items] == [1, 2, 3, 4]
    t = items[0]
    assert set(t) == {"AMSLAltAboveTerrain", "Altitude", "AltitudeMode", "autoContinue", "command", "doJumpId",
                      "frame", "params", "type"}
    assert (t["type"], t["frame"], t["Altitude"], t["AltitudeMode"], t["autoContinue"]) == ("SimpleItem", 3, 50, 1, True)
    assert t["params"][:4] == [0, 0, 0, None] and t["params"][6] == 50
    assert geodetic_to_local(EQ, t["params"][4], t["params"][5], 150.0) == pytest.approx([0, 0, 50], abs=1e-6)
    assert notes == ["takeoff: NAV_TAKEOFF at home, straight up to the start (50 m above home)"]
    # --takeoff 20: to 20 m above home at the start's position, then the start's own waypoint
    items, notes = _items(ExportOptions(takeoff=20.0))
    assert [i["command"] for i in items] == [22, 16, 16, 16, 16]
    assert (items[0]["Altitude"], items[0]["params"][6], items[1]["Altitude"]) == (20, 20, 50)
    assert items[0]["params"][4:6] == items[1]["params"][4:6]  # straight under the start
    # --takeoff 47: within the minimum spacing (5 m) of the start: straight to the start
    items, notes = _items(ExportOptions(takeoff=47.0))
    assert [i["command"] for i in items] == [22, 16, 16, 16] and items[0]["Altitude"] == 50
    assert "47 m is within the minimum spacing 5 m of it" in notes[0]
    with pytest.raises(ExportError, match=r"--takeoff 60: above the start, which is 50 m above home"):
        _items(ExportOptions(takeoff=60.0))
    # --end land: NAV_LAND (21) on the ground under the goal (relative altitude 0)
    items, notes = _items(ExportOptions(end="land"))
    land = items[-1]
    assert [i["command"] for i in items] == [16, 16, 16, 16, 21]
    assert (land["frame"], land["Altitude"], land["AltitudeMode"], land["params"][:4], land["params"][6]) == \
        (3, 0, 1, [0, 0, 0, None], 0)
    assert land["params"][4:6] == items[-2]["params"][4:6]  # straight under the goal
    assert notes == ["end: NAV_LAND at the goal, straight down from 50 m above the ground"]
    # --end return: NAV_RETURN_TO_LAUNCH (20) without a position, as QGroundControl writes it
    items, notes = _items(ExportOptions(takeoff="start", end="return"))
    assert items[-1] == {"autoContinue": True, "command": 20, "doJumpId": 5, "frame": 2,
                         "params": [0, 0, 0, 0, 0, 0, 0], "type": "SimpleItem"}
    assert notes[1].startswith("end: NAV_RETURN_TO_LAUNCH: the autopilot flies home by itself")
    assert notes[1].endswith("keeps D + C clear of every obstacle and zone")  # (100, 0) -> (0, 0) on y = 0
    # a cylinder on the way home (a 40 m obstacle at (50, 5)): named, with its height
    _, notes = _items(ExportOptions(end="return"), extra="[[obstacles]]\ncenter = [50, 5]\nradius = 3\nheight = 40\n"
                      "[[obstacles]]\ncenter = [50, 90]\nradius = 3\nheight = 80\n",
                      waypoints=np.array([[0, 0, 50], [50, 40, 50], [100, 0, 50]], dtype=float))
    assert notes == ["end: NAV_RETURN_TO_LAUNCH: the autopilot flies home by itself, at its own return altitude "
                     "(PX4 RTL_RETURN_ALT, ArduPilot RTL_ALT) and by its return settings, a leg this plan did not "
                     "check: the straight ground track from the goal home passes within D + C of obstacles[0] (up "
                     "to 40 m above home); set the return altitude above it or end with --end land"]


def test_wpl_takeoff_and_end_rows_read_back_by_pymavlink(tmp_path):
    mavwp = pytest.importorskip("pymavlink.mavwp")
    for end, last in (("return", (2, 20, 0.0, 0.0, 0.0)), ("land", (3, 21, 0.0, GOAL_LON, 0.0))):
        # the landing straight under the goal (its latitude and longitude), on the ground (0)
        path = tmp_path / f"{end}.waypoints"
        export_path(TWO, two_wp_scenario(), "wpl", path, origin=EQ, options=ExportOptions(takeoff=30.0, end=end))
        loader = mavwp.MAVWPLoader()
        assert loader.load(str(path)) == 5  # home, takeoff, start, goal, end
        home, takeoff, start, goal, tail = (loader.wp(i) for i in range(5))
        assert (takeoff.command, takeoff.frame, takeoff.z, takeoff.x, takeoff.y) == (22, 3, 30.0, 0.0, 0.0)
        assert (start.command, start.z, goal.command, goal.z) == (16, 50.0, 16, 50.0)
        assert (tail.frame, tail.command, tail.x, tail.y, tail.z) == last
        assert [w.seq for w in (home, takeoff, start, goal, tail)] == [0, 1, 2, 3, 4]


def test_takeoff_and_landing_over_terrain_are_absolute(tmp_path):
    from swarmpath.export import export_plan
    from swarmpath.planner import plan

    r = plan("static-1-terrain", seed=0, evaluations=200)
    s = r.scenario
    assert r.feasible
    export_plan(r, "qgc", tmp_path / "p.plan", options=ExportOptions(takeoff=25.0, end="land", min_spacing=0))
    items = json.loads((tmp_path / "p.plan").read_text())["mission"]["items"]
    (x0, y0, z0), (xg, yg, _) = r.waypoints[0], r.waypoints[-1]
    g0, gg = float(s.ground(x0, y0)), float(s.ground(xg, yg))
    assert [i["command"] for i in items] == [22] + [16] * len(r.waypoints) + [21]
    assert {i["frame"] for i in items} == {0} and {i["AltitudeMode"] for i in items} == {2}
    assert items[0]["Altitude"] == pytest.approx(s.origin.alt + g0 + 25.0)  # AMSL: 25 m above home
    assert items[1]["Altitude"] == pytest.approx(s.origin.alt + z0)
    assert items[-1]["Altitude"] == pytest.approx(s.origin.alt + gg) == items[-1]["params"][6]  # on the ground


def test_a_takeoff_through_a_roof_is_not_flyable(tmp_path):
    from swarmpath.export import InfeasiblePlanError, export_plan
    from swarmpath.planner import load_plan

    # the start (30, 30, 50) is over the courtyard's roof (ceiling 30): the path is feasible
    # (50 >= 30 + D + C), but a takeoff from the ground under it climbs through the building
    s = _prisms()
    r = load_plan(_plan_file(tmp_path / "plan.json", s, [[30, 30, 50], [100, 0, 50]]))
    assert r.feasible
    export_plan(r, "qgc", tmp_path / "ok.plan", origin=EQ)
    with pytest.raises(InfeasiblePlanError, match=r'the takeoff climb at home passes within D of obstacles\[0\] '
                                                  r'way/1 "Courtyard"'):
        export_plan(r, "qgc", tmp_path / "p.plan", origin=EQ, options=ExportOptions(takeoff="start"))
    assert not (tmp_path / "p.plan").exists()
    export_plan(r, "csv", tmp_path / "p.csv", origin=EQ, options=ExportOptions(takeoff="start"))  # no takeoff in CSV


def test_plan_takeoff_above_the_start_fails_before_planning(tmp_path, capsys):
    out = tmp_path / "out"
    _one_line_error(capsys, ["plan", "static-1", "--export", "qgc", "--origin", "0,0,0", "--takeoff", "500",
                             "-d", str(out)], "--takeoff 500: above the start, which is 150 m above home")
    assert not out.exists()
    _one_line_error(capsys, ["plan", "static-1", "--export", "qgc", "--origin", "0,0,0", "--takeoff", "-5",
                             "-d", str(out)], "--takeoff: must be a positive number of metres above home")
    with pytest.raises(SystemExit):
        main(["plan", "static-1", "--export", "qgc", "--origin", "0,0,0", "--end", "loiter", "-d", str(out)])
    assert "invalid choice: 'loiter'" in capsys.readouterr().err and not out.exists()


def test_cli_takeoff_and_end(tmp_path, capsys):
    from swarmpath.planner import load_plan

    plan_json = _static3_plan(tmp_path, DEMO)
    out = tmp_path / "p.plan"
    # --takeoff without a value (here before another option) is a takeoff to the start
    assert main(["export", str(plan_json), "-f", "qgc", *ZURICH, "--takeoff", "--end", "land", "-o", str(out)]) == 0
    items = json.loads(out.read_text())["mission"]["items"]
    assert [i["command"] for i in items] == [22] + [16] * 7 + [21]  # the demo's 8 spaced items, the start's a takeoff
    assert items[0]["Altitude"] == load_plan(plan_json).waypoints[0][2] == 150.0
    assert "note: takeoff: NAV_TAKEOFF at home, straight up to the start (150 m above home)" in capsys.readouterr().out
    assert main(["export", str(plan_json), "-f", "wpl", *ZURICH, "--takeoff", "start", "-o",
                 str(tmp_path / "p.waypoints")]) == 0
    assert main(["export", str(plan_json), "-f", "wpl", *ZURICH, "--takeoff", "40", "--end", "return", "-o",
                 str(tmp_path / "p.waypoints")]) == 0
    rows = [r.split("\t") for r in (tmp_path / "p.waypoints").read_text().splitlines()[1:]]
    assert [(r[2], r[3], r[10]) for r in (rows[1], rows[2], rows[-1])] == [("3", "22", "40.0"), ("3", "16", "150.0"),
                                                                          ("2", "20", "0.0")]
    out = capsys.readouterr().out
    assert "the straight ground track from the goal home passes within D + C of" in out
    with pytest.raises(SystemExit) as info:
        main(["export", str(plan_json), "-f", "qgc", *ZURICH, "--takeoff", "high", "-o", str(tmp_path / "q.plan")])
    err = capsys.readouterr().err
    assert info.value.code == 2 and "argument --takeoff: expected a number of metres, got 'high'" in err
    assert err.count("\n") == 1 and not (tmp_path / "q.plan").exists()

