"""Route seeding is exact: a passage of any width is found and flown, "no route" only when none.

Walls across the whole map with one gap (docs/model.md §8.1): of cylinders and of polygons,
facing the gap with a corner or with an edge, rotated, with the gap along the map's edge.
The truth is decided independently of the planner: the wall's gap is built to a known width,
shapely's exact distance between the grown footprints confirms it, and a hand-made path
through the middle of the gap is feasible by the cost. Then ``auto`` must plan a feasible path
(and ``route_exists`` be true); a wall whose gap is closed gives ``route_exists`` false and
exit status 4.
"""

import math

import numpy as np
import pytest
import shapely

import swarmpath
from swarmpath.cost import PathCost
from swarmpath.routes import route_exists
from swarmpath.scenario import parse_scenario

D = 1.0
HEAD = """
name = "wall"
[bounds]
x = [0, 1000]
y = [0, 1000]
z = [50, 250]
[drone]
diameter = 1.0
safety_distance = 10.0
[[missions]]
start = [{sx}, 100, 150]
goal = [{gx}, 900, 150]
"""


def _rotate(p, angle, about=(500.0, 500.0)):
    c, s = math.cos(angle), math.sin(angle)
    x, y = p[0] - about[0], p[1] - about[1]
    return (about[0] + c * x - s * y, about[1] + s * x + c * y)


def wall(shape: str, R: float, gap: float, rotate: float = 0.0, edge: bool = False, sx=300.0, gx=700.0):
    """A wall along y = 500 across the map of cylinders (``shape`` "circle"), axis-aligned
    squares facing each other with an edge ("square") or squares turned 45 degrees facing
    each other with a corner ("diamond"), of half-size R, whose collision regions (grown by D)
    leave one gap of ``gap`` metres: at x = 500, or with ``edge`` between the map's left edge
    and the first obstacle. Returns (scenario, the gap's middle point, the obstacles as
    shapely footprints)."""
    half = {"circle": R, "square": R, "diamond": R * math.sqrt(2.0)}[shape]  # half-width along the wall
    step = 1.5 * (half + D)
    if edge:
        xs = [half + D + gap]
        while xs[-1] < 1000 + half:
            xs.append(xs[-1] + step)
        middle = (0.5 * gap, 500.0)
    else:
        xs = [500 - gap / 2 - half - D]
        while xs[-1] > -half:
            xs.append(xs[-1] - step)
        xs.append(500 + gap / 2 + half + D)
        while xs[-1] < 1000 + half:
            xs.append(xs[-1] + step)
        middle = (500.0, 500.0)
    lines, shapes = [], []
    for x in xs:
        cx, cy = _rotate((x, 500.0), rotate)
        if shape == "circle":
            lines.append(f"[[obstacles]]\ncenter = [{cx!r}, {cy!r}]\nradius = {R}\nheight = 400\n")
            shapes.append(shapely.Point(cx, cy).buffer(R, quad_segs=256))
        else:
            corners = ([(-R, -R), (R, -R), (R, R), (-R, R)] if shape == "square"
                       else [(0, -half), (half, 0), (0, half), (-half, 0)])
            pts = [_rotate((x + a, 500.0 + b), rotate) for a, b in corners]
            lines.append(f"[[obstacles]]\npolygon = {[list(p) for p in pts]!r}\nheight = 400\n")
            shapes.append(shapely.Polygon(pts))
    text = HEAD.format(sx=sx, gx=gx) + "\n".join(lines)
    return parse_scenario(text, source="wall.toml"), _rotate(middle, rotate), shapes


def _gap_width(shapes, middle, edge: bool) -> float:
    """The gap between the collision regions at the wall's opening, from shapely (exact for
    polygons, 1e-5 relative for the circles' 1024-gons): the smallest distance between
    neighbouring footprints (or the first one and the map's edge) less 2 D (D)."""
    if edge:
        first = min(shapes, key=lambda g: g.distance(shapely.Point(middle)))
        return first.distance(shapely.LineString([(0, -1e4), (0, 1e4)])) - D
    near = sorted(shapes, key=lambda g: g.distance(shapely.Point(middle)))[:2]
    return near[0].distance(near[1]) - 2.0 * D


def _through_the_gap(cost, middle, rotate):
    """A hand-made path: start, two points on the gap's centre line 60 m either side of the
    wall (across it), goal; feasible by the cost when the gap is open."""
    n = np.array([-math.sin(rotate), math.cos(rotate)])
    p1 = np.array(middle) - 60.0 * n
    p2 = np.array(middle) + 60.0 * n
    return np.array([[*p1, 150.0], [*p2, 150.0]]).reshape(-1)


CASES = [
    ("circle", 50, gap, kw) for gap in (0.5, 2.0, 20.0) for kw in ({}, {"rotate": 0.3}, {"edge": True})
] + [
    ("circle", 150, 0.5, {}),
    ("circle", 150, 5.0, {"edge": True}),
] + [
    (shape, 40, gap, kw) for shape in ("square", "diamond") for gap in (0.5, 20.0)
    for kw in ({}, {"rotate": 0.3}, {"edge": True})
]


@pytest.mark.parametrize("shape, R, gap, kw", CASES, ids=lambda v: str(v))
def test_auto_flies_through_any_open_gap(shape, R, gap, kw):
    s, middle, shapes = wall(shape, R, gap, **kw)
    assert _gap_width(shapes, middle, kw.get("edge", False)) == pytest.approx(gap, abs=1e-3)
    cost = PathCost(s, waypoints=2)
    if not kw.get("edge"):  # the independent witness: a path through the middle of the gap
        assert cost.terms(_through_the_gap(cost, middle, kw.get("rotate", 0.0))[None]).feasible[0]
    assert route_exists(PathCost(s))
    r = swarmpath.plan(s, seed=0)
    assert r.feasible and r.route_exists
    # and it really passes the wall: it crosses y = 500 (rotated) within the gap
    pts = np.asarray(r.waypoints)
    n = np.array([-math.sin(kw.get("rotate", 0.0)), math.cos(kw.get("rotate", 0.0))])
    side = (pts[:, :2] - np.array([500.0, 500.0])) @ n
    assert side[0] < 0 < side[-1]


@pytest.mark.parametrize("shape", ["circle", "square", "diamond"])
def test_a_closed_wall_has_no_route(shape, tmp_path):
    s, middle, shapes = wall(shape, 40, -0.5)  # the collision regions overlap by 0.5 m
    assert _gap_width(shapes, middle, False) == pytest.approx(-0.5, abs=1e-3)
    assert not route_exists(PathCost(s))
    r = swarmpath.plan(s, seed=0)
    assert r.route_exists is False and not r.feasible


def test_a_closed_wall_exits_4_from_the_command_line(tmp_path):
    from swarmpath.cli import main

    s, _, _ = wall("square", 40, -0.2)
    path = tmp_path / "wall.toml"
    path.write_text(s.to_toml())
    assert main(["plan", str(path), "--no-figure", "--out", str(tmp_path / "out")]) == 4
    assert (tmp_path / "out" / "plan.json").exists()


def test_a_gap_just_open_is_a_route():
    # 1 cm between the collision regions: route_exists says so (the plan may or may not fly it:
    # the tolerance is of the order of centimetres)
    s, middle, shapes = wall("circle", 50, 0.01)
    assert route_exists(PathCost(s))


def test_buildings_sharing_walls_are_one_block():
    # a row of three boxes touching each other: the route goes around the row, not between
    boxes = "".join(
        f"[[obstacles]]\npolygon = [[{x}, 400], [{x + 100}, 400], [{x + 100}, 600], [{x}, 600]]\nheight = 400\n"
        for x in (300, 400, 500))
    s = parse_scenario(HEAD.format(sx=500, gx=500) + boxes)
    r = swarmpath.plan(s, seed=0)
    assert r.feasible
    # around the block's end: every waypoint that is level with the block is beyond its ends
    level = (r.waypoints[:, 1] > 400) & (r.waypoints[:, 1] < 600)
    assert np.all((r.waypoints[level, 0] < 300) | (r.waypoints[level, 0] > 600))


# --------------------------------------------------------------------------- random polygon maps

from hypothesis import HealthCheck, assume, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from scipy import ndimage  # noqa: E402

from swarmpath.geometry import segment_points  # noqa: E402
from swarmpath.routes import seed_routes, waypoints_needed  # noqa: E402
from swarmpath.scenario import ScenarioError  # noqa: E402


@st.composite
def polygon_maps(draw):
    """Up to 8 random rectangles and triangles (rotated, some low enough to fly over) and a
    cylinder or two, on a 500 m map."""
    xy = st.floats(0, 500, allow_nan=False)
    start = [draw(xy), draw(xy), draw(st.floats(20, 80))]
    goal = [draw(xy), draw(xy), draw(st.floats(20, 80))]
    text = [f'name = "random-polygons"\n[bounds]\nx = [0, 500]\ny = [0, 500]\nz = [20, 80]\n'
            f"[[missions]]\nstart = {start}\ngoal = {goal}\n"]
    for _ in range(draw(st.integers(1, 8))):
        cx, cy = draw(xy), draw(xy)
        a, b = draw(st.floats(5, 120)), draw(st.floats(5, 120))
        t = draw(st.floats(0, math.pi))
        corners = [(-a, -b), (a, -b), (a, b), (-a, b)] if draw(st.booleans()) else [(-a, -b), (a, -b), (0, b)]
        pts = [[cx + math.cos(t) * x - math.sin(t) * y, cy + math.sin(t) * x + math.cos(t) * y] for x, y in corners]
        text.append(f"[[obstacles]]\npolygon = {pts}\nheight = {draw(st.floats(5, 200))}\n")
    for _ in range(draw(st.integers(0, 2))):
        text.append(f"[[obstacles]]\ncenter = [{draw(xy)}, {draw(xy)}]\nradius = {draw(st.floats(2, 60))}\n"
                    f"height = {draw(st.floats(5, 200))}\n")
    try:
        return parse_scenario("".join(text), source="random-polygons.toml")
    except ScenarioError:
        assume(False)


def _counts(scenario, v, low, high):
    f, c = scenario.vertical_extent(v, "enu")
    return low < c + D + 10.0 and high > f - D - 10.0


def dense_clear(scenario, path, spacing=0.25) -> bool:
    """Independent check of a path against every volume: samples every ``spacing`` metres, a
    sample within D of a footprint (D + R of an axis) that counts for its segment collides."""
    for p, q in zip(path[:-1], path[1:]):
        pts = segment_points(np.array([p, q]), spacing)
        for v in scenario.volumes:
            if not _counts(scenario, v, min(p[2], q[2]), max(p[2], q[2])):
                continue
            if np.min(v.footprint_distance(pts[:, 0], pts[:, 1])) <= D:
                return False
    return True


def grid_connected(scenario, cell=1.0, grow=0.0, altitude=None) -> bool:
    """Flood fill of a raster of the map without the volumes grown by D (+ ``grow``) that count
    at every altitude of the band (at ``altitude`` when given)."""
    b = scenario.bounds
    xs = np.arange(b.x[0] + cell / 2, b.x[1], cell)
    ys = np.arange(b.y[0] + cell / 2, b.y[1], cell)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    free = np.ones(gx.shape, dtype=bool)
    for v in scenario.volumes:
        lo, hi = (b.z[0], b.z[1]) if altitude is None else (altitude, altitude)
        f, c = scenario.vertical_extent(v, "enu")
        if c + D + 10.0 > hi and f - D - 10.0 < lo:
            free &= v.footprint_distance(gx, gy) > D + grow
    labels, _ = ndimage.label(free)
    m = scenario.missions[0]

    def at(p):
        return labels[min(int(p[0] / cell), xs.size - 1), min(int(p[1] / cell), ys.size - 1)]

    return at(m.start) != 0 and at(m.start) == at(m.goal)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(polygon_maps())
def test_polygon_seeds_collision_free_and_no_route_only_when_closed(scenario):
    cost = PathCost(scenario, waypoints=10)
    routes = seed_routes(cost)
    low = min(scenario.missions[0].start[2], scenario.missions[0].goal[2])
    walled = any(v.footprint_distance(*p[:2]) <= D and _counts(scenario, v, p[2], p[2])
                 for p in (scenario.missions[0].start, scenario.missions[0].goal) for v in scenario.volumes)
    if walled:
        assert not routes.route_exists
        return
    if not grid_connected(scenario, grow=-2.0):  # closed even with every volume shrunk by 2 m
        assert not routes.route_exists
    if grid_connected(scenario, grow=2.0, altitude=low):  # open with room to spare, even low down
        assert routes.route_exists
        if waypoints_needed(cost) <= cost.n:
            assert routes.paths.shape[0] > 0
    for path in routes.paths:
        assert dense_clear(scenario, path)


def test_under_a_zone_and_over_a_building_across_the_map():
    # a no-fly zone from 120 m up and a 60 m building, each across the whole map between start
    # and goal: the only way is under the zone and over the building (60 + D + C < z < 120 - D - C)
    text = HEAD.format(sx=500, gx=500) + """
[[no_fly_zones]]
polygon = [[-10, 300], [1010, 300], [1010, 400], [-10, 400]]
floor = 120
[[obstacles]]
polygon = [[-10, 600], [1010, 600], [1010, 700], [-10, 700]]
height = 60
"""
    s = parse_scenario(text)
    assert route_exists(PathCost(s))
    r = swarmpath.plan(s, seed=0)
    assert r.feasible
    assert dense_clear(s, r.waypoints)
