"""The route seeding's cruise altitudes (docs/model.md §8.1, step 1): besides mid-band and just
above the lowest volumes that can be flown over, just above the count height the most volumes
share (a city's default building height), not the next-lowest one.

A hand-built block: start and goal at mid-band on either side of a row of five 25 m buildings
(their count height 25 + D + C = 36 m, inside the band z = [10, 45]) that spans most of the map's
height; two single buildings of 18 m and 21 m (count heights 29 and 32 m) stand out of the way.
Without the rule the cruise altitudes were 27.5, 30 and 33 m: at each the row counts and every
candidate goes round its end. The truth comes from the cost of two hand-made paths: over the row
(climbing to 38 m) and round its end at mid-band. Filler cylinders far from both ways make the
map dense (more than 96 circles, as a city is), where a route climbs straight up to its cruise
altitude first and then meets only the volumes that count there.
"""

import numpy as np

import swarmpath
from swarmpath.cost import PathCost
from swarmpath.routes import _cruise_altitudes
from swarmpath.scenario import parse_scenario

START, GOAL, Z = (30.0, 150.0), (370.0, 150.0), 27.5
ROW_X = (195.0, 205.0)  # the row's footprints: x 195..205, y 25..275 in five 50 m pieces
ROW_Y = (25.0, 275.0)


def _box(x0, x1, y0, y1, height):
    return ["[[obstacles]]", f"polygon = [[{x0}, {y0}], [{x1}, {y0}], [{x1}, {y1}], [{x0}, {y1}]]",
            f"height = {height}"]


def _scenario():
    lines = ['name = "row"', "[bounds]", "x = [0, 400]", "y = [0, 400]", "z = [10, 45]",
             "[drone]", "diameter = 1.0", "safety_distance = 10.0",
             "[[missions]]", f"start = [{START[0]}, {START[1]}, {Z}]", f"goal = [{GOAL[0]}, {GOAL[1]}, {Z}]"]
    for y in np.arange(ROW_Y[0], ROW_Y[1], 50.0):
        lines += _box(ROW_X[0], ROW_X[1], y, y + 50.0, 25)
    lines += _box(20, 40, 260, 280, 18) + _box(360, 380, 20, 40, 21)  # out of the way
    for x in np.arange(4.0, 400.0, 4.0):  # tall filler far from both ways: a dense map (> 96 circles)
        lines += ["[[obstacles]]", f"center = [{x}, 392]", "radius = 1", "height = 400"]
    return parse_scenario("\n".join(lines) + "\n", source="row.toml")


def _over(cost) -> np.ndarray:
    """Straight across at the waypoints' x, climbing to 38 m well before the row and back after."""
    x = np.linspace(START[0], GOAL[0], cost.n + 2)[1:-1]
    z = np.interp(x, [START[0], 150.0, 250.0, GOAL[0]], [Z, 38.0, 38.0, Z])
    return np.column_stack((x, np.full(cost.n, START[1]), z)).reshape(-1)


def _round(cost) -> np.ndarray:
    """Round the row's north end at mid-band, 12 m off its corners (out of their danger band)."""
    corners = [(ROW_X[0] - 12.0, ROW_Y[1] + 12.0), (ROW_X[1] + 12.0, ROW_Y[1] + 12.0)]
    way = np.array([START, *corners, GOAL])
    s = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(way, axis=0).T))))
    t = np.linspace(0.0, s[-1], cost.n + 2)[1:-1]
    xy = np.column_stack((np.interp(t, s, way[:, 0]), np.interp(t, s, way[:, 1])))
    xy[np.argmin(np.abs(t - s[1]))] = corners[0]  # a waypoint on each corner keeps the legs clear
    xy[np.argmin(np.abs(t - s[2]))] = corners[1]
    return np.column_stack((xy, np.full(cost.n, Z))).reshape(-1)


def test_cruise_altitude_above_the_most_shared_height():
    cost = PathCost(_scenario(), waypoints=10)
    assert _cruise_altitudes(cost, margin=1.0) == [27.5, 30.0, 37.0]


def test_plan_flies_over_the_row():
    scenario = _scenario()
    plan = swarmpath.plan(scenario, seed=0)
    cost = PathCost(scenario, waypoints=plan.waypoints.shape[0] - 2)
    over, round_ = cost.breakdown(_over(cost)), cost.breakdown(_round(cost))
    assert over.feasible and round_.feasible and over.threat == 0.0 and round_.threat == 0.0
    assert over.total < round_.total - 10.0  # the way over is much the cheaper
    assert plan.cost.feasible
    # the plan goes over (103.8; round the end, without the rule: 129.5), within 2 of the hand-made path
    assert plan.cost.total <= over.total + 2.0
    assert np.all(plan.waypoints[:, 1] < ROW_Y[1])  # not round the end
    across = (plan.waypoints[:, 0] > ROW_X[0] - 12.0) & (plan.waypoints[:, 0] < ROW_X[1] + 12.0)
    assert np.all(plan.waypoints[across, 2] > 36.0)  # above the row's count height
