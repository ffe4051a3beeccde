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
