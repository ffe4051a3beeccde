"""Polygon volumes and vertical extents in the path cost (docs/model.md §2.3).

Hand-computed terms for a path through, past and over a box building; the segment-footprint
kernel against shapely (GEOS) on random polygons with holes and parts; the compiled kernel
against the numpy reference on scenes with polygons, holes, floors and terrain.
"""

import math

import numpy as np
import pytest
import shapely

from swarmpath.airspace.segments import PrismSet
from swarmpath.airspace.volumes import Prism, normalise_parts
from swarmpath.cost import PathCost, kernel_available

from helpers import scenario
from test_cost_kernel import assert_agree, populations

requires_c = pytest.mark.skipif(not kernel_available(), reason="the C extension swarmpath._ckernel was not built")

BOX = """
[[obstacles]]
polygon = [[40, -10], [60, -10], [60, 10], [40, 10]]
height = {height}
"""


@pytest.mark.parametrize("backend", ["numpy", "c"])
def test_segment_through_a_box_building(backend):
    if backend == "c" and not kernel_available():
        pytest.skip("no C extension")
    # start (0, 0, 50), goal (100, 0, 50), one waypoint (50, 0, 50): both segments cross the
    # 20 m box; D = 1, C = 10. Each: d = 0, threat C + D - max(0, D) = 10, violation D + 10 m inside.
    cost = PathCost(scenario(BOX.format(height=45)), waypoints=1, backend=backend)
    t = cost.fast_terms(np.array([[50.0, 0.0, 50.0]]))
    assert not t.feasible[0]
    assert t.threat[0] == pytest.approx(20.0)
    assert t.violation[0] == pytest.approx(2 * (1.0 + 10.0))
    assert t.min_clearance[0] == 0.0
    # through (50, 15, 50): each segment passes a corner of the roof, (40, 10) and (60, 10)
    t = cost.fast_terms(np.array([[50.0, 15.0, 50.0]]))
    # the segment (0,0)-(50,15) passes the corner (40, 10): distance |15*40 - 50*10| / |(50, 15)|
    d_corner = abs(15.0 * 40.0 - 50.0 * 10.0) / math.hypot(50.0, 15.0)
    assert t.feasible[0]
    assert t.min_clearance[0] == pytest.approx(d_corner)
    assert t.threat[0] == pytest.approx(2 * (11.0 - d_corner))


def test_a_building_below_the_path_does_not_count():
    # ceiling 30: counts for a segment whose lowest point is below 30 + D + C = 41 m
    cost = PathCost(scenario(BOX.format(height=30)), waypoints=1)
    t = cost.terms(np.array([[50.0, 0.0, 50.0]]))
    assert t.feasible[0] and t.threat[0] == 0.0 and t.min_clearance[0] == math.inf
    t = cost.terms(np.array([[50.0, 0.0, 40.5]]))  # both segments dip to 40.5 m < 41 m
    assert not t.feasible[0]


def test_a_zone_floor():
    zone = """
[[no_fly_zones]]
polygon = [[40, -10], [60, -10], [60, 10], [40, 10]]
floor = {floor}
"""
    # a segment counts when its highest point is above floor - D - C
    low = PathCost(scenario(zone.format(floor=70)), waypoints=1)  # 50 < 59: under the zone
    assert low.terms(np.array([[50.0, 0.0, 50.0]])).feasible[0]
    high = PathCost(scenario(zone.format(floor=60)), waypoints=1)  # 50 > 49: in its band
    assert not high.terms(np.array([[50.0, 0.0, 50.0]])).feasible[0]
    # circles too: the same rule
    circle = PathCost(scenario("[[no_fly_zones]]\ncenter = [50, 0]\nradius = 5\nfloor = 70\n"), waypoints=1)
    assert circle.terms(np.array([[50.0, 0.0, 50.0]])).feasible[0]
    assert circle.f_count[0] == 70 - 11


def test_a_hole_is_open():
    # a zone with a 30 m hole around the path's waypoint: the segments cross the ring only
    zone = """
[[no_fly_zones]]
polygon = [[[20, -40], [80, -40], [80, 40], [20, 40]], [[35, -15], [65, -15], [65, 15], [35, 15]]]
"""
    cost = PathCost(scenario(zone), waypoints=1)
    t = cost.terms(np.array([[50.0, 0.0, 50.0]]))
    # each segment is inside the zone from x = 20 to 35 (or 65 to 80): 15 m
    assert t.violation[0] == pytest.approx(2 * (1.0 + 15.0))


def _random_prism(rng):
    n = int(rng.integers(3, 12))
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = rng.uniform(5, 20, n)
    c = rng.uniform(-20, 20, 2)
    rings = [[(c[0] + ri * np.cos(a), c[1] + ri * np.sin(a)) for ri, a in zip(r, ang)]]
    if rng.random() < 0.5:
        rings.append([(c[0] + 1.5 * np.cos(a), c[1] + 1.5 * np.sin(a)) for a in np.linspace(0, 2 * np.pi, 5)[:-1]])
    parts = [rings]
    if rng.random() < 0.3:
        parts.append([[(60, 60), (70, 60), (70, 70), (60, 70)]])
    return Prism(parts=normalise_parts(parts))


@pytest.mark.parametrize("backend", ["numpy", "c"])
def test_segment_footprint_kernel_against_shapely(backend):
    if backend == "c" and not kernel_available():
        pytest.skip("no C extension")
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(150):
        p = _random_prism(rng)
        g = p.shapely()
        if not g.is_valid:
            continue
        ps = PrismSet([p], [-np.inf], [np.inf], 1.0, 11.0)
        a = rng.uniform(-40, 80, (40, 2))
        b = a + rng.normal(0, 20, (40, 2))
        b[:3] = a[:3]  # zero-length segments: a point
        d, inside = ps.distance(a, b, np.arange(40), np.zeros(40, int), backend=backend)
        for i in range(40):
            length = math.hypot(*(b[i] - a[i]))
            line = shapely.LineString([a[i], b[i]]) if length else shapely.Point(a[i])
            assert d[i] == pytest.approx(g.distance(line), abs=1e-9)
            if length:
                assert inside[i] * length == pytest.approx(g.intersection(line).length, abs=1e-9)
            else:
                assert inside[i] == (1.0 if g.covers(line) else 0.0)
            checked += 1
    assert checked > 3000


POLYGONS = """
[[obstacles]]
polygon = [[[10, -30], [45, -30], [45, 20], [10, 20]], [[20, -10], [30, -10], [30, 5], [20, 5]]]
height = 55
[[obstacles]]
polygon = [[[[60, 10], [75, 10], [70, 30]]], [[[60, -40], [80, -40], [80, -20], [60, -20]]]]
height = 45
floor = 5
[[no_fly_zones]]
polygon = [[50, 40], [90, 35], [95, 60], [55, 70]]
floor = 52
[[obstacles]]
center = [85, 0]
radius = 6
height = 100
floor = 47
"""


@requires_c
@pytest.mark.parametrize("n", [2, 4, 10])
def test_c_equals_numpy_with_polygons(n):
    rng = np.random.default_rng(5)
    cost = PathCost(scenario(POLYGONS), waypoints=n, backend="c")
    detour = np.column_stack((np.linspace(5, 95, n), np.full(n, -60.0), np.full(n, 50.0))).reshape(-1)
    X = np.vstack((populations(cost, rng), populations(cost, rng, detour)))
    ref = cost.terms(X)
    assert ref.feasible.any() and not ref.feasible.all()
    assert_agree(cost, X)


@requires_c
def test_c_equals_numpy_with_polygons_over_terrain():
    # static-1's layout over SPSO's map (heights above the ground) plus polygon volumes, one
    # with its heights above the ground (the highest ground under it for the roof), one above
    # the origin (sea level)
    from swarmpath.scenario import builtin_text, parse_scenario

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
    s = parse_scenario(text, source="polygons-over-terrain.toml")
    cost = PathCost(s, waypoints=6, backend="c")
    rng = np.random.default_rng(8)
    X = populations(cost, rng)
    ref = cost.terms(X)
    assert not ref.feasible.all()
    assert_agree(cost, X)
    # the building's count height: its roof above the highest ground under it, + D + C
    b = s.prisms[0]
    top = 120 + s.terrain.max_over(300, 380, 150, 230)
    assert cost.prisms.z_hi[0] == pytest.approx(top + 11.0)
    assert s.vertical_extent(s.prisms[1], "enu") == (300.0, 420.0)
