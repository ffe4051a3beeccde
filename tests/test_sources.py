"""[[sources]]: GeoJSON, ED-269, ED-318, OpenStreetMap buildings and QGroundControl geofences
imported as volumes (swarmpath.airspace.sources, docs/scenario-format.md).

Numbers are checked against an independent computation: pymap3d's geodetic2enu called
directly, areas worked out by hand, OSM tags read back with a second pass or from the XML
the test wrote.
"""

from __future__ import annotations

import copy
import json
import math
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pymap3d
import pytest

from swarmpath.airspace.volumes import Cylinder, Prism
from swarmpath.cli import main
from swarmpath.geodesy import Origin, local_to_geodetic
from swarmpath.scenario import ScenarioError, ScenarioWarning, load_scenario, parse_scenario

DATA = Path(__file__).resolve().parent / "data" / "geozones"
ED269 = DATA / "cis_source_sample_ed269.json"
ED318 = DATA / "cis_source_sample_ed318.json"
PBF = Path(__file__).resolve().parents[1] / "src" / "swarmpath" / "scenarios" / "osm" / "helsinki.osm.pbf"
WGS84 = pymap3d.Ellipsoid.from_name("wgs84")

GENEVA = Origin(46.215, 6.1685, 400.0)  # beside the ED-269 sample zone (LSXX)
SWISS = Origin(47.2, 7.33, 500.0)  # between the three ED-318 sample zones


def toml(origin: "Origin | None", bounds, sources: str, start=None, goal=None, band=(0, 100)) -> str:
    x0, y0, x1, y1 = bounds
    start = start or [x0 + 0.05 * (x1 - x0), y0 + 0.05 * (y1 - y0), 50]
    goal = goal or [x0 + 0.1 * (x1 - x0), y0 + 0.05 * (y1 - y0), 50]
    head = f"[origin]\nlat = {origin.lat!r}\nlon = {origin.lon!r}\nalt = {origin.alt!r}\n" if origin else ""
    return (head + f"[bounds]\nx = [{x0}, {x1}]\ny = [{y0}, {y1}]\nz = [{band[0]}, {band[1]}]\n"
            f"[[missions]]\nstart = {list(start)}\ngoal = {list(goal)}\n" + sources)


def load(tmp_path, text: str, name: str = "s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return load_scenario(path)


def write_json(tmp_path, name, doc) -> str:
    (tmp_path / name).write_text(json.dumps(doc))
    return name


def enu(origin: Origin, lon, lat) -> np.ndarray:
    """pymap3d's geodetic2enu at the origin's height: the independent reference for x, y."""
    e, n, _ = pymap3d.geodetic2enu(np.asarray(lat), np.asarray(lon), origin.alt, origin.lat, origin.lon, origin.alt,
                                   ell=WGS84)
    return np.stack([np.asarray(e), np.asarray(n)], axis=-1)


def same_ring(ring, expected, atol=1e-3) -> bool:
    """The same vertices up to orientation and starting vertex (rings are stored CCW, open)."""
    a, b = np.asarray(ring, float), np.asarray(expected, float)
    if a.shape != b.shape:
        return False
    for cand in (b, b[::-1]):
        for k in range(len(cand)):
            if np.allclose(a, np.roll(cand, k, axis=0), atol=atol, rtol=0):
                return True
    return False


# --------------------------------------------------------------------------- ED-269


def test_ed269_sample_zone_vertices_against_pymap3d(tmp_path):
    (tmp_path / "z.json").write_bytes(ED269.read_bytes())
    s = load(tmp_path, toml(GENEVA, (-600, -600, 600, 600), '[[sources]]\nfile = "z.json"\n'))
    (zone,) = s.no_fly_zones
    assert s.obstacles == ()
    assert isinstance(zone, Prism) and zone.source == "sources[0]"
    assert (zone.identifier, zone.name, zone.kind) == ("LSXX", "LSXX City Sample", "no_fly_zone")
    # lowerLimit "0" AGL, upperLimit null: on the ground, unbounded above
    assert (zone.floor, zone.ceiling, zone.reference) == (0.0, math.inf, "ground")
    ring = json.loads(ED269.read_text())["UASZoneList"][0]["geometry"][0]["horizontalProjection"]["coordinates"][0]
    lon, lat = np.array(ring[:-1]).T  # the closing vertex repeats the first
    assert same_ring(zone.parts[0][0], enu(GENEVA, lon, lat))
    assert zone.describe() == 'sources[0] LSXX "LSXX City Sample"'


def ed269_copy(tmp_path, edit) -> str:
    doc = json.loads(ED269.read_text())
    edit(doc["UASZoneList"][0])
    return write_json(tmp_path, "z.json", doc)


def test_ed269_feet_amsl_and_a_circle(tmp_path):
    def edit(zone):
        g = zone["geometry"][0]
        g.update(uomDimensions="FT", lowerLimit="1500", lowerVerticalReference="AMSL", upperLimit=3000,
                 upperVerticalReference="AMSL")
        circle = copy.deepcopy(g)
        circle["horizontalProjection"] = {"type": "Circle", "center": [6.1700, 46.2160], "radius": 1000}
        zone["geometry"].append(circle)

    ed269_copy(tmp_path, edit)
    origin = Origin(46.215, 6.1685, 375.0)
    s = load(tmp_path, toml(origin, (-600, -600, 600, 600), '[[sources]]\nfile = "z.json"\n',
                            start=[-550, -550, 50], goal=[-500, -550, 50]))
    polygon, circle = s.no_fly_zones
    # 1500 ft AMSL = 457.2 m, 375 m above sea level at the origin: 82.2 m above it
    assert polygon.reference == circle.reference == "origin"
    assert polygon.floor == pytest.approx(1500 * 0.3048 - 375) == pytest.approx(82.2)
    assert polygon.ceiling == pytest.approx(3000 * 0.3048 - 375) == pytest.approx(539.4)
    assert isinstance(circle, Cylinder) and circle.radius == pytest.approx(304.8)  # 1000 ft
    np.testing.assert_allclose(circle.center, enu(origin, 6.1700, 46.2160), atol=1e-3)
    assert circle.identifier == "LSXX" and circle.floor == polygon.floor


def test_ed269_zone_types_filter_and_the_empty_note(tmp_path):
    (tmp_path / "z.json").write_bytes(ED269.read_bytes())
    with pytest.warns(ScenarioWarning, match=r"z\.json holds no zones to import"):
        s = load(tmp_path, toml(GENEVA, (-600, -600, 600, 600),
                                '[[sources]]\nfile = "z.json"\nzone_types = ["PROHIBITED"]\n'))
    assert s.no_fly_zones == ()
    # the sample's REQ_AUTHORISATION, also spelled the ED-318 way
    s = load(tmp_path, toml(GENEVA, (-600, -600, 600, 600),
                            '[[sources]]\nfile = "z.json"\nzone_types = ["req_authorization"]\n'))
    assert len(s.no_fly_zones) == 1


def test_a_start_inside_an_imported_zone_names_it(tmp_path):
    (tmp_path / "z.json").write_bytes(ED269.read_bytes())
    with pytest.raises(ScenarioError, match=r'missions\[0\]\.start: inside sources\[0\] LSXX "LSXX City Sample"'):
        load(tmp_path, toml(GENEVA, (-600, -600, 600, 600), '[[sources]]\nfile = "z.json"\n', start=[0, 0, 50]))


# --------------------------------------------------------------------------- ED-318


def ed318_copy(tmp_path, edit=None) -> str:
    doc = json.loads(ED318.read_text())
    if edit:
        edit(doc["features"])
    return write_json(tmp_path, "zones.json", doc)


BOX = (-40000, -40000, 40000, 40000)


def test_ed318_sample_three_zones(tmp_path):
    ed318_copy(tmp_path)
    s = load(tmp_path, toml(SWISS, BOX, '[[sources]]\nfile = "zones.json"\n'))
    assert [(v.identifier, v.name) for v in s.no_fly_zones] == [
        ("LSZB003", "LSZB Bern-Belp 2"), ("BLns058", "Protected natural object Langmatt"),
        ("LSTB002", "LSTB Bellechasse (Airport perimeter)")]
    bern = s.no_fly_zones[0]
    assert (bern.floor, bern.ceiling, bern.reference) == (60.0, 99999.0, "ground")  # layer 60-99999 m AGL
    # 30 km from the origin the vertices are on the tangent plane (z = 0), 70 m above the
    # ellipsoid there: pymap3d's enu2geodetic of (x, y, 0) gives back the file's lon, lat
    ring = json.loads(ED318.read_text())["features"][0]["geometry"]["coordinates"][0]
    x, y = np.array(bern.parts[0][0]).T
    lat, lon, _ = pymap3d.enu2geodetic(x, y, 0 * x, SWISS.lat, SWISS.lon, SWISS.alt, ell=WGS84)
    assert same_ring(np.column_stack([lon, lat]), ring[:-1], atol=1e-9)


def test_ed318_zone_types_keep_the_right_zones(tmp_path):
    def edit(features):
        features[1]["properties"]["type"] = "PROHIBITED"  # BLns058
        features[2]["properties"]["type"] = "CONDITIONAL"  # LSTB002

    ed318_copy(tmp_path, edit)
    kept = lambda extra: [v.identifier for v in load(tmp_path, toml(  # noqa: E731
        SWISS, BOX, f'[[sources]]\nfile = "zones.json"\n{extra}')).no_fly_zones]
    assert kept("") == ["LSZB003", "BLns058"]  # default: prohibited and requiring authorisation
    assert kept('zone_types = ["CONDITIONAL"]\n') == ["LSTB002"]
    assert kept('zone_types = ["REQ_AUTHORISATION", "CONDITIONAL"]\n') == ["LSZB003", "LSTB002"]
    assert kept('zone_types = ["PROHIBITED", "REQ_AUTHORIZATION", "CONDITIONAL"]\n') == ["LSZB003", "BLns058",
                                                                                         "LSTB002"]


def test_ed318_feet_amsl_and_wgs84(tmp_path):
    def edit(features):
        features[0]["geometry"]["layer"] = {"lower": 2000, "lowerReference": "AMSL", "upper": 1000,
                                            "upperReference": "AGL", "uom": "ft"}
        features[1]["geometry"]["layer"] = {"lower": 600, "lowerReference": "WGS84", "upper": None,
                                            "upperReference": "WGS84", "uom": "m"}

    ed318_copy(tmp_path, edit)
    with pytest.warns(ScenarioWarning) as record:
        s = load(tmp_path, toml(SWISS, BOX, '[[sources]]\nfile = "zones.json"\n'))
    bern, langmatt, _ = s.no_fly_zones
    # 2000 ft AMSL - 500 m = 109.6 m above the origin; 1000 ft AGL read above the origin (mixed)
    assert bern.reference == "origin"
    assert bern.floor == pytest.approx(2000 * 0.3048 - 500) and bern.ceiling == pytest.approx(304.8)
    assert (langmatt.floor, langmatt.ceiling, langmatt.reference) == (100.0, math.inf, "origin")
    text = " ".join(str(w.message) for w in record)
    assert "geoid undulation is not applied (BLns058)" in text
    assert "mix an AGL and an AMSL limit" in text and "(LSZB003)" in text


def test_ed318_cropping_drops_far_zones(tmp_path):
    ed318_copy(tmp_path)
    bern = Origin(46.9500, 7.4700, 520.0)  # inside LSZB003 (60 m AGL and up): fly below its floor
    s = load(tmp_path, toml(bern, (-2000, -2000, 2000, 2000), '[[sources]]\nfile = "zones.json"\n', band=(5, 50),
                            start=[0, 0, 20], goal=[100, 0, 20]))
    assert [v.identifier for v in s.no_fly_zones] == ["LSZB003"]
    x0, y0, x1, y1 = s.no_fly_zones[0].bbox
    assert x0 >= -2011 - 1e-9 and x1 <= 2011 + 1e-9 and y0 >= -2011 - 1e-9 and y1 <= 2011 + 1e-9


# --------------------------------------------------------------------------- GeoJSON


def feature(geometry, **props):
    return {"type": "Feature", "geometry": geometry, "properties": props}


def square(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]


LOCAL = (0, 0, 200, 200)  # bounds; D + C = 11 m: the crop box is [-11, 211]^2


def test_geojson_crop_half_outside_by_hand(tmp_path):
    doc = {"type": "FeatureCollection", "features": [
        feature({"type": "Polygon", "coordinates": [square(-50, 100, 50, 150)]}, name="half", ceiling=80, floor=10),
        feature({"type": "Polygon", "coordinates": [square(-500, -500, -400, -400)]}, id="far"),
    ]}
    write_json(tmp_path, "f.geojson", doc)
    s = load(tmp_path, toml(None, LOCAL, '[[sources]]\nfile = "f.geojson"\ncrs = "local"\n'))
    (v,) = s.no_fly_zones
    assert v.area == pytest.approx(61 * 50)  # x from -11 to 50, y from 100 to 150
    assert v.bbox == pytest.approx((-11, 100, 50, 150))
    assert (v.name, v.identifier, v.floor, v.ceiling, v.reference) == ("half", "features[0]", 10, 80, None)


def test_geojson_holes_parts_points_and_properties(tmp_path):
    doc = {"type": "FeatureCollection", "features": [
        feature({"type": "Polygon", "coordinates": [square(0, 0, 100, 100), square(20, 20, 40, 40)]}, height="30"),
        feature({"type": "MultiPolygon", "coordinates": [[square(120, 0, 140, 20)], [square(160, 0, 170, 10)]]},
                floor=None, ceiling=None),
        feature({"type": "Point", "coordinates": [150, 150]}, radius=25, name="mast", id=7),
        feature({"type": "Point", "coordinates": [300, 300]}, radius=50),  # 89 m from the crop box: dropped
        feature({"type": "Point", "coordinates": [250, 100]}, radius=40),  # 39 m from it: kept whole
        feature(None, name="unlocated"),
    ]}
    write_json(tmp_path, "f.geojson", doc)
    s = load(tmp_path, toml(None, LOCAL, '[[sources]]\nfile = "f.geojson"\ncrs = "local"\nrole = "obstacles"\n'
                            'floor = 5\n', start=[50, 150, 50], goal=[10, 190, 50]))
    assert s.no_fly_zones == ()
    holed, parts, mast, edge = s.obstacles
    assert holed.area == pytest.approx(100 * 100 - 20 * 20) and len(holed.parts[0]) == 2
    assert (holed.ceiling, holed.floor, holed.kind) == (30.0, 5.0, "obstacle")  # floor: the source's default
    assert parts.area == pytest.approx(400 + 100) and len(parts.parts) == 2 and parts.ceiling == math.inf
    assert isinstance(mast, Cylinder) and (mast.center, mast.radius, mast.name, mast.identifier) == \
        ((150, 150), 25, "mast", "7")
    assert isinstance(edge, Cylinder) and edge.center == (250, 100)


def test_geojson_lon_lat_and_a_projected_crs(tmp_path):
    from pyproj import Transformer

    origin = Origin(60.1716, 24.9410, 10.0)
    corners = np.array([[-100, -50], [120, -50], [120, 80], [-100, 80]], float)
    lat, lon, _ = local_to_geodetic(origin, np.column_stack([corners, np.zeros(4)]))
    ring = np.column_stack([lon, lat])
    write_json(tmp_path, "ll.geojson", {"type": "Polygon", "coordinates": [ring.tolist()]})
    to_tm35 = Transformer.from_crs("EPSG:4326", "EPSG:3067", always_xy=True)
    e, n = to_tm35.transform(lon, lat)
    polygon = {"type": "Polygon", "coordinates": [np.column_stack([e, n]).tolist()]}
    write_json(tmp_path, "tm.geojson", {"type": "Feature", "properties": {"id": "block"}, "geometry": polygon})
    sources = '[[sources]]\nfile = "ll.geojson"\n[[sources]]\nfile = "tm.geojson"\ncrs = "EPSG:3067"\n'
    s = load(tmp_path, toml(origin, (-300, -300, 300, 300), sources))
    a, b = s.no_fly_zones
    assert same_ring(a.parts[0][0], corners, atol=1e-6)  # ENU -> lon/lat -> ENU
    back_lon, back_lat = Transformer.from_crs("EPSG:3067", "EPSG:4326", always_xy=True).transform(e, n)
    assert same_ring(b.parts[0][0], enu(origin, back_lon, back_lat), atol=1e-3)
    assert same_ring(b.parts[0][0], corners, atol=1e-3) and b.identifier == "block" and b.source == "sources[1]"


def test_a_scenario_with_sources_writes_and_reads_back(tmp_path):
    write_json(tmp_path, "f.geojson", {"type": "Polygon", "coordinates": [square(50, 50, 80, 80)]})
    s = load(tmp_path, toml(None, LOCAL, '[[sources]]\nfile = "f.geojson"\ncrs = "local"\n'))
    again = parse_scenario(s.to_toml(), source="copy.toml")  # the file by its absolute path
    assert again == s and again.no_fly_zones[0].source == "sources[0]"


def bow_tie():
    return {"type": "Polygon", "coordinates": [[[0, 0], [100, 100], [100, 0], [0, 100], [0, 0]]]}


def test_invalid_footprint_error_repair_skip(tmp_path):
    write_json(tmp_path, "f.geojson", {"type": "FeatureCollection", "features": [
        feature({"type": "Polygon", "coordinates": [square(150, 150, 160, 160)]}), feature(bow_tie(), id="tie")]})
    base = '[[sources]]\nfile = "f.geojson"\ncrs = "local"\n'
    with pytest.raises(ScenarioError) as err:
        load(tmp_path, toml(None, LOCAL, base, start=[190, 10, 50], goal=[190, 30, 50]))
    assert str(err.value) == (f"{tmp_path / 's.toml'}: sources[0].file: f.geojson: features[1] (tie): "
                              "invalid polygon: self-intersection at (50, 50)")
    with pytest.warns(ScenarioWarning, match=r"1 invalid footprint\(s\) of f\.geojson mended"):
        s = load(tmp_path, toml(None, LOCAL, base + 'invalid = "repair"\n', start=[190, 10, 50], goal=[190, 30, 50]))
    assert s.no_fly_zones[1].area == pytest.approx(2 * 2500)  # two triangles
    with pytest.warns(ScenarioWarning, match=r"1 invalid features of f\.geojson left out"):
        s = load(tmp_path, toml(None, LOCAL, base + 'invalid = "skip"\n', start=[190, 10, 50], goal=[190, 30, 50]))
    assert len(s.no_fly_zones) == 1


# --------------------------------------------------------------------------- QGroundControl


def qgc_plan(origin, polygons=(), circles=()):
    """A .plan with fences given in ENU metres (converted to [lat, lon] as QGC writes them)."""
    def latlon(xy):
        lat, lon, _ = local_to_geodetic(origin, np.array([xy[0], xy[1], 0.0]))
        return [float(lat), float(lon)]

    return {"fileType": "Plan", "version": 1, "groundStation": "QGroundControl",
            "mission": {"items": [], "version": 2}, "rallyPoints": {"points": [], "version": 2},
            "geoFence": {"version": 2,
                         "polygons": [{"inclusion": inc, "version": 1, "polygon": [latlon(p) for p in ring]}
                                      for inc, ring in polygons],
                         "circles": [{"inclusion": inc, "version": 1, "circle": {"center": latlon(c), "radius": r}}
                                     for inc, c, r in circles]}}


ZURICH = Origin(47.397742, 8.545594, 488.0)


def test_qgc_exclusions_and_an_inclusion_fence_hole(tmp_path):
    plan = qgc_plan(ZURICH, polygons=[(True, [(200, 200), (500, 200), (500, 500), (200, 500)]),
                                      (False, [(300, 300), (350, 300), (350, 350)])],
                    circles=[(False, (420, 420), 30)])
    write_json(tmp_path, "fence.plan", plan)
    s = load(tmp_path, toml(ZURICH, (0, 0, 1000, 1000), '[[sources]]\nfile = "fence.plan"\n',
                            start=[250, 250, 50], goal=[250, 450, 50]))
    triangle, circle, outside = s.no_fly_zones  # the exclusions in the file's order, then what the inclusions leave
    assert triangle.area == pytest.approx(50 * 50 / 2, rel=1e-6) and triangle.identifier == "geoFence.polygons[1]"
    # everything outside the inclusion square, within the crop box [-11, 1011]^2: a box with one hole
    assert outside.identifier == "geoFence.inclusion" and len(outside.parts) == 1 and len(outside.parts[0]) == 2
    assert outside.area == pytest.approx(1022 ** 2 - 300 ** 2, rel=1e-6)
    assert same_ring(outside.parts[0][1], [(200, 200), (500, 200), (500, 500), (200, 500)], atol=1e-3)
    assert isinstance(circle, Cylinder) and circle.radius == 30
    np.testing.assert_allclose(circle.center, (420, 420), atol=1e-6)  # [lat, lon] read in that order
    assert (outside.floor, outside.ceiling) == (-math.inf, math.inf)


def test_qgc_inclusion_circle_is_inscribed(tmp_path):
    write_json(tmp_path, "fence.plan", qgc_plan(ZURICH, circles=[(True, (500, 500), 100)]))
    s = load(tmp_path, toml(ZURICH, (0, 0, 1000, 1000), '[[sources]]\nfile = "fence.plan"\n',
                            start=[500, 480, 50], goal=[500, 520, 50]))
    (outside,) = s.no_fly_zones
    hole = np.asarray(outside.parts[0][1])
    assert len(hole) == 64
    inscribed = 0.5 * 64 * 100 ** 2 * math.sin(2 * math.pi / 64)  # 31,365.5 m², below pi r² = 31,415.9 m²
    assert outside.area == pytest.approx(1022 ** 2 - inscribed, rel=1e-9)
    assert np.all(np.hypot(*(hole - 500).T) <= 100 + 1e-6)  # never outside the fence


def test_qgc_inclusions_covering_the_bounds_add_nothing(tmp_path):
    write_json(tmp_path, "fence.plan", qgc_plan(ZURICH, polygons=[(True, [(-50, -50), (1050, -50), (1050, 1050),
                                                                         (-50, 1050)])]))
    with pytest.warns(ScenarioWarning, match="hold all of the bounds"):
        s = load(tmp_path, toml(ZURICH, (0, 0, 1000, 1000), '[[sources]]\nfile = "fence.plan"\n'))
    assert s.no_fly_zones == ()


# --------------------------------------------------------------------------- OpenStreetMap

OSM_ORIGIN = Origin(60.0, 25.0, 5.0)


def osm_xml(tmp_path, ways, relations=(), name="city.osm"):
    """An .osm file: ``ways`` are (id, [(x, y), ...] ENU metres around OSM_ORIGIN, tags); node ids
    are made up per vertex; ``relations`` are (id, [(way id, role)], tags)."""
    nodes, way_xml, nid = [], [], 1
    for wid, ring, tags in ways:
        refs = []
        for x, y in ring:
            lat, lon, _ = local_to_geodetic(OSM_ORIGIN, np.array([x, y, 0.0]))
            nodes.append(f'<node id="{nid}" version="1" lat="{float(lat):.7f}" lon="{float(lon):.7f}"/>')
            refs.append(nid)
            nid += 1
        refs.append(refs[0])  # closed
        tag_xml = "".join(f'<tag k="{k}" v="{v}"/>' for k, v in tags.items())
        way_xml.append(f'<way id="{wid}" version="1">' + "".join(f'<nd ref="{r}"/>' for r in refs) + tag_xml + "</way>")
    rel_xml = []
    for rid, members, tags in relations:
        tag_xml = "".join(f'<tag k="{k}" v="{v}"/>' for k, v in tags.items())
        rel_xml.append(f'<relation id="{rid}" version="1">' + "".join(
            f'<member type="way" ref="{w}" role="{role}"/>' for w, role in members) + tag_xml + "</relation>")
    text = ('<?xml version="1.0" encoding="UTF-8"?>\n<osm version="0.6" generator="test">\n'
            + "\n".join(nodes + way_xml + rel_xml) + "\n</osm>\n")
    (tmp_path / name).write_text(text)
    return tmp_path / name


def rect(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def as_written(ring) -> np.ndarray:
    """An ENU ring as the .osm file holds it (1e-7 degrees, osmium's precision), back in ENU
    by pymap3d: where the imported vertices must be."""
    lat, lon, _ = local_to_geodetic(OSM_ORIGIN, np.column_stack([np.asarray(ring, float), np.zeros(len(ring))]))
    return enu(OSM_ORIGIN, np.round(lon, 7), np.round(lat, 7))


def shoelace(ring) -> float:
    x, y = np.asarray(ring, float).T
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def test_osm_heights_floors_holes_and_names(tmp_path):
    ways = [
        (1, rect(0, 0, 20, 20), {"building": "yes", "height": "12.13 m", "name": "Tower"}),
        (2, rect(30, 0, 50, 20), {"building": "house", "height": "40 ft"}),
        (3, rect(60, 0, 80, 20), {"building": "yes", "building:levels": "4"}),
        (4, rect(90, 0, 110, 20), {"building": "yes"}),
        (5, rect(120, 0, 140, 20), {"building": "yes", "height": "39", "min_height": "9"}),
        (6, rect(150, 0, 170, 20), {"building": "no", "height": "5"}),
        (7, rect(0, 40, 60, 100), {}),
        (8, rect(20, 60, 40, 80), {}),
        (9, rect(100, 40, 120, 60), {"building": "yes", "height": "tall", "building:levels": "2"}),
    ]
    path = osm_xml(tmp_path, ways, relations=[(45, [(7, "outer"), (8, "inner")],
                                               {"type": "multipolygon", "building": "apartments", "name": "Court"})])
    sources = '[[sources]]\nfile = "city.osm"\ndefault_height = 7.5\n'
    with pytest.warns(ScenarioWarning, match=r"way/9 height='tall'"):
        s = load(tmp_path, toml(OSM_ORIGIN, (-50, -50, 250, 250), sources, start=[200, 200, 50], goal=[220, 220, 50]))
    got = {v.identifier: v for v in s.obstacles}
    assert set(got) == {"way/1", "way/2", "way/3", "way/4", "way/5", "way/9", "relation/45"}  # not building=no
    # the tags, read back from the file the test wrote, and the rules by hand
    tags = {int(w.get("id")): {t.get("k"): t.get("v") for t in w.iter("tag")} for w in ET.parse(path).iter("way")}
    assert tags[1]["height"] == "12.13 m" and got["way/1"].ceiling == 12.13 and got["way/1"].name == "Tower"
    assert tags[2]["height"] == "40 ft" and got["way/2"].ceiling == pytest.approx(12.192)
    assert tags[3]["building:levels"] == "4" and got["way/3"].ceiling == 12.0
    assert got["way/4"].ceiling == 7.5  # default_height
    assert (got["way/5"].floor, got["way/5"].ceiling) == (9.0, 39.0)
    assert got["way/9"].ceiling == 6.0  # levels, the height being unreadable
    court = got["relation/45"]
    assert court.name == "Court"
    outer, inner = shoelace(as_written(rect(0, 40, 60, 100))), shoelace(as_written(rect(20, 60, 40, 80)))
    assert court.area == pytest.approx(outer - inner, rel=1e-9) == pytest.approx(60 * 60 - 20 * 20, rel=1e-3)
    assert len(court.parts) == 1 and len(court.parts[0]) == 2
    assert all(v.reference == "ground" and v.kind == "obstacle" and v.source == "sources[0]" for v in s.obstacles)
    assert all(v.floor == -math.inf for k, v in got.items() if k != "way/5")
    assert same_ring(got["way/1"].parts[0][0], as_written(rect(0, 0, 20, 20)), atol=1e-6)


def test_osm_invalid_way_error_and_repair(tmp_path):
    osm_xml(tmp_path, [(1, rect(0, 0, 20, 20), {"building": "yes"}),
                       (10, [(40, 0), (60, 20), (60, 0), (40, 20)], {"building": "yes", "name": "Tie"})])
    text = toml(OSM_ORIGIN, (-50, -50, 250, 250), '[[sources]]\nfile = "city.osm"\n', start=[200, 200, 50],
                goal=[220, 220, 50])
    with pytest.raises(ScenarioError, match=r'sources\[0\]\.file: city\.osm: way/10 "Tie": invalid polygon: '
                                            r"self-intersection at lon 25\.000\d+, lat 60\.0000\d+$"):
        load(tmp_path, text)
    with pytest.warns(ScenarioWarning, match="mended with shapely.make_valid"):
        s = load(tmp_path, text.replace('"city.osm"\n', '"city.osm"\ninvalid = "repair"\n'))
    assert [v.identifier for v in s.obstacles] == ["way/1", "way/10"]  # an unassembled way comes last
    assert s.obstacles[1].area == pytest.approx(2 * 100, rel=1e-3)  # two triangles of the bow tie


def helsinki_origin():
    return load_scenario("helsinki").origin


def test_helsinki_whole_extract_against_a_second_osmium_pass(tmp_path):
    import osmium

    (tmp_path / "h.osm.pbf").write_bytes(PBF.read_bytes())
    # bounds over the whole extract (x +-506 m, y +-833 m): every complete building is inside
    with pytest.warns(ScenarioWarning, match=r"building\(s\) of h\.osm\.pbf near the bounds are cut at the edge"):
        s = load(tmp_path, toml(helsinki_origin(), (-520, -850, 520, 850), '[[sources]]\nfile = "h.osm.pbf"\n',
                                start=[-220, -630, 30], goal=[220, 510, 30], band=(15, 60)))
    # the tags of every building way and relation, read in a plain pass (no area assembly)
    tags = {}
    for obj in osmium.FileProcessor(str(PBF)).with_filter(osmium.filter.KeyFilter("building")):
        if obj.is_way() or obj.is_relation():
            tags[f"{'way' if obj.is_way() else 'relation'}/{obj.id}"] = dict(obj.tags)
    assert len(tags) == 500
    assert len(s.obstacles) == 446  # the 54 others are cut by the extract's edge (nodes or member ways missing)
    assert all(v.identifier in tags for v in s.obstacles)
    heights = {v.identifier: v for v in s.obstacles if "height" in tags[v.identifier]}
    assert len(heights) == 16
    for ident, v in heights.items():
        text = tags[ident]["height"]
        assert v.ceiling == pytest.approx(float(text.removesuffix(" m"))), (ident, text)
    levels = [v for v in s.obstacles if "height" not in tags[v.identifier] and "building:levels" in tags[v.identifier]]
    assert len(levels) > 100
    assert all(v.ceiling == pytest.approx(3 * float(tags[v.identifier]["building:levels"])) for v in levels)
    named = [v for v in s.obstacles if v.name]
    assert named and all(v.name == tags[v.identifier]["name"] for v in named)
    # default_height (10 m) where neither height nor levels is tagged; 10 m above the floor for
    # the four parts of a church's dome (way/234871779 ...: min_height 18, no height)
    bare = [v for v in s.obstacles if not {"height", "building:levels"} & set(tags[v.identifier])]
    assert len(bare) == 292
    assert sorted(v.ceiling for v in bare if v.ceiling != 10.0) == [28.0] * 4
    assert all(v.floor == 18.0 and tags[v.identifier]["min_height"] == "18" for v in bare if v.ceiling == 28.0)


def test_helsinki_builtin(recwarn):
    import shapely

    s = load_scenario("helsinki")
    assert not [w for w in recwarn if issubclass(w.category, ScenarioWarning)]  # no building cut inside the bounds
    assert (s.origin.lat, s.origin.lon) == (60.171634, 24.944295) and s.bounds.z == (15, 60)
    assert len(s.obstacles) == 384 and s.no_fly_zones == () and len(s.missions) == 1
    assert all(v.reference == "ground" and v.identifier.startswith(("way/", "relation/")) for v in s.obstacles)
    # every footprint inside the crop box, and the start and goal in the open
    box = shapely.box(-431, -761, 431, 761)
    assert all(box.buffer(1e-6).contains(v.shapely()) for v in s.obstacles)
    union = shapely.union_all([v.shapely() for v in s.obstacles])
    for p in (s.missions[0].start, s.missions[0].goal):
        assert union.distance(shapely.Point(p[:2])) > 40
    assert max(v.ceiling for v in s.obstacles) == 70  # taller than the band: flown around
    assert sum(v.ceiling == 25 for v in s.obstacles) > 200  # default_height = 25


def test_helsinki_copy_loads_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["scenarios", "show", "helsinki", "-o", "h.toml"]) == 0
    assert len(load_scenario(tmp_path / "h.toml").obstacles) == 384


# --------------------------------------------------------------------------- format detection and keys


def test_formats_are_told_from_the_content(tmp_path):
    from swarmpath.airspace.sources import detect_format

    write_json(tmp_path, "a.json", qgc_plan(ZURICH))
    write_json(tmp_path, "b.json", {"type": "Point", "coordinates": [0, 0]})
    (tmp_path / "c.bin").write_bytes(PBF.read_bytes())
    found = {n: detect_format(tmp_path / n, n, "sources[0]")[0] for n in ("a.json", "b.json", "c.bin")}
    assert found == {"a.json": "qgc", "b.json": "geojson", "c.bin": "osm"}
    assert detect_format(ED269, "x", "k")[0] == "ed269" and detect_format(ED318, "x", "k")[0] == "ed318"


# Each bad input: the sources table (and files) and the one line it must give after "FILE: ".
def _bad_cases():
    zone = json.loads(ED318.read_text())
    zone["features"][0]["geometry"]["layer"].update(lower=100, upper=60)
    out_of_range = {"type": "Polygon", "coordinates": [[[190, 10], [191, 10], [191, 11], [190, 10]]]}
    few = {"type": "Polygon", "coordinates": [[[0, 0], [1, 1], [0, 0]]]}
    return [
        ("floor-ceiling", {"zones.json": zone}, '[[sources]]\nfile = "zones.json"\n', SWISS, BOX,
         "sources[0].file: zones.json: features[0] (LSZB003): floor 100 m is not below ceiling 60 m"),
        ("unknown-key", {}, '[[sources]]\nfile = "x.json"\nformat = "ed318"\nheight = 3\n', SWISS, BOX,
         "sources[0].height: unknown key for format 'ed318' (allowed: file, format, invalid, role, zone_types)"),
        ("missing-file", {}, '[[sources]]\nfile = "nope.json"\n', SWISS, BOX,
         "sources[0].file: nope.json: no such file"),
        ("malformed", {"bad.json": "{\"type\": "}, '[[sources]]\nfile = "bad.json"\n', SWISS, BOX,
         "sources[0].file: bad.json: malformed JSON: Expecting value: line 1 column 10 (char 9)"),
        ("no-origin", {"f.json": {"type": "Polygon", "coordinates": [square(0, 0, 1, 1)]}},
         '[[sources]]\nfile = "f.json"\n', None, LOCAL,
         "sources[0].file: f.json: longitude / latitude coordinates need the scenario's [origin] table "
         "(or crs = \"local\" for ENU metres)"),
        ("out-of-range", {"f.json": out_of_range}, '[[sources]]\nfile = "f.json"\n', SWISS, BOX,
         "sources[0].file: f.json: geometry: position 0 (lon 190, lat 10) is out of range: longitude must be within "
         "[-180, 180] and latitude within [-90, 90]"),
        ("few-vertices", {"f.json": few}, '[[sources]]\nfile = "f.json"\ncrs = "local"\n', None, LOCAL,
         "sources[0].file: f.json: geometry: exterior ring has 2 distinct vertices, a ring needs at least 3"),
        ("self-intersection", {"f.json": bow_tie()}, '[[sources]]\nfile = "f.json"\ncrs = "local"\n', None, LOCAL,
         "sources[0].file: f.json: geometry: invalid polygon: self-intersection at (50, 50)"),
        ("bad-role", {}, '[[sources]]\nfile = "x.json"\nformat = "geojson"\nrole = "buildings"\n', SWISS, BOX,
         None),
        ("bad-zone-type", {}, '[[sources]]\nfile = "x.json"\nformat = "ed269"\nzone_types = ["FORBIDDEN"]\n', SWISS,
         BOX, "sources[0].zone_types[0]: unknown zone type 'FORBIDDEN' (known: PROHIBITED, REQ_AUTHORISATION, "
         "CONDITIONAL, NO_RESTRICTION, USPACE; REQ_AUTHORIZATION is accepted too)"),
        ("bad-crs", {"f.json": few}, '[[sources]]\nfile = "f.json"\ncrs = "EPSG:99999999"\n', SWISS, BOX, None),
        ("line", {"f.json": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]}},
         '[[sources]]\nfile = "f.json"\ncrs = "local"\n', None, LOCAL,
         "sources[0].file: f.json: geometry: unsupported geometry type 'LineString' (supported: Polygon, "
         "MultiPolygon, GeometryCollection, or a Point with a radius property)"),
        ("not-osm", {"junk.osm.pbf": "not a pbf at all"}, '[[sources]]\nfile = "junk.osm.pbf"\n', SWISS, BOX, None),
        ("unknown-format", {"notes.txt": "hello"}, '[[sources]]\nfile = "notes.txt"\n', SWISS, BOX,
         "sources[0].file: notes.txt: cannot tell the format (not JSON or OpenStreetMap data): give format = one "
         "of geojson, ed269, ed318, osm, qgc"),
        ("qgc-inclusion", {"p.plan": {"fileType": "Plan", "geoFence": {"polygons": [{"polygon": [[47.4, 8.5]] * 3}]}}},
         '[[sources]]\nfile = "p.plan"\n', ZURICH, (0, 0, 1000, 1000),
         "sources[0].file: p.plan: geoFence.polygons[0]: inclusion must be true or false, got None"),
    ]


@pytest.mark.parametrize("case", _bad_cases(), ids=lambda c: c[0])
def test_bad_inputs_exit_2_with_one_line(case, tmp_path, capsys):
    _, files, sources, origin, bounds, expected = case
    for name, content in files.items():
        (tmp_path / name).write_text(content if isinstance(content, str) else json.dumps(content))
    path = tmp_path / "s.toml"
    path.write_text(toml(origin, bounds, sources))
    code = main(["plan", str(path), "--no-figure", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and not (tmp_path / "out").exists()
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"swarmpath plan: error: {path}: sources[0]"), lines[0]
    if expected is not None:
        assert lines[0] == f"swarmpath plan: error: {path}: {expected}"


def test_a_bad_source_through_the_installed_command(tmp_path):
    (tmp_path / "zones.json").write_text(json.dumps({"type": "FeatureCollection", "features": [
        feature({"type": "Polygon", "coordinates": [square(0, 0, 10, 10)]}, id="Z1", floor=100, ceiling=60)]}))
    path = tmp_path / "s.toml"
    path.write_text(toml(None, LOCAL, '[[sources]]\nfile = "zones.json"\ncrs = "local"\n'))
    run = subprocess.run([sys.executable, "-m", "swarmpath.cli", "plan", str(path), "--no-figure", "--out",
                          str(tmp_path / "out")], capture_output=True, text=True)
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr == (f"swarmpath plan: error: {path}: sources[0].file: zones.json: features[0] (Z1): "
                          "floor 100 m is not below ceiling 60 m\n")


def test_ed318_circle_and_collection_and_legacy_geojson_crs(tmp_path):
    from pyproj import Transformer

    def edit(features):
        bern = features[0]["geometry"]
        circle = {"type": "Point", "coordinates": [7.3400, 47.2050], "extent": {"subType": "Circle", "radius": 500},
                  "layer": {"lower": 0, "lowerReference": "AGL", "upper": 400, "upperReference": "AGL", "uom": "ft"}}
        features[0]["geometry"] = {"type": "GeometryCollection", "geometries": [bern, circle]}

    ed318_copy(tmp_path, edit)
    s = load(tmp_path, toml(SWISS, BOX, '[[sources]]\nfile = "zones.json"\n'))
    bern, circle = s.no_fly_zones[:2]
    assert bern.identifier == circle.identifier == "LSZB003" and isinstance(circle, Cylinder)
    assert circle.radius == pytest.approx(152.4) and circle.ceiling == pytest.approx(121.92)  # 500 ft, 400 ft
    np.testing.assert_allclose(circle.center, enu(SWISS, 7.3400, 47.2050), atol=1e-2)
    # an old-style GeoJSON crs member (before RFC 7946) is honoured: ETRS-TM35FIN metres
    origin = Origin(60.1716, 24.9410, 10.0)
    e, n = Transformer.from_crs("EPSG:4326", "EPSG:3067", always_xy=True).transform(24.9410, 60.1716)
    doc = {"type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::3067"}},
           "features": [feature({"type": "Polygon", "coordinates": [square(e - 10, n - 10, e + 10, n + 10)]})]}
    write_json(tmp_path, "tm.json", doc)
    s = load(tmp_path, toml(origin, (-300, -300, 300, 300), '[[sources]]\nfile = "tm.json"\n',
                            start=[100, 100, 50], goal=[150, 100, 50]))
    assert s.no_fly_zones[0].area == pytest.approx(400, rel=2e-3)  # the projection's scale factor near 1
    np.testing.assert_allclose(s.no_fly_zones[0].centroid, (0, 0), atol=0.05)


def test_ed269_interuss_features_spelling(tmp_path):
    doc = json.loads(ED269.read_text())
    write_json(tmp_path, "z.json", {"title": "t", "features": doc["UASZoneList"]})
    s = load(tmp_path, toml(GENEVA, (-600, -600, 600, 600), '[[sources]]\nfile = "z.json"\n'))
    assert [v.identifier for v in s.no_fly_zones] == ["LSXX"]
