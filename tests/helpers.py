"""Small scenario builders shared by tests."""

from __future__ import annotations

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

from swarmpath.geometry import segment_points
from swarmpath.scenario import ScenarioError, parse_scenario

BASE = """
name = "t"
[bounds]
x = [-100, 200]
y = [-100, 200]
z = [40, 60]
[drone]
diameter = 1.0
safety_distance = 10.0
[[missions]]
start = {start}
goal = {goal}
[cost]
weights = [10, 18, 1, 5]
radar_constant = 100
infeasible_penalty = 1e4
"""


def scenario(extra: str = "", start=(0, 0, 50), goal=(100, 0, 50)):
    text = BASE.format(start=list(start), goal=list(goal)) + extra
    return parse_scenario(text, source="test.toml")


# One drone, one cylinder, one moving sphere crossing its way: a dynamic scenario that flies in ~1 s.
TINY_DYNAMIC = """
name = "tiny-dynamic"
[bounds]
x = [0, 300]
y = [0, 300]
z = [30, 70]
[[missions]]
start = [20, 20, 50]
goal = [260, 240, 50]
[[obstacles]]
center = [150, 120]
radius = 25
height = 200
[[moving_obstacles]]
start = [260, 20, 50]
goal = [20, 260, 50]
radius = 10
speed = 5
"""


def dense_feasible(scenario, path, spacing=0.05):
    """Independent check: sample the path densely; a sample within D + R of an axis collides
    when the cylinder counts for its segment (segment's lowest point below H + D + C, docs/model.md §2.3)."""
    D, C = scenario.drone.diameter, scenario.drone.safety_distance
    lo, hi = scenario.bounds.z
    if np.any(path[:, 2] < lo) or np.any(path[:, 2] > hi):
        return False, np.inf
    margin = np.inf
    for p, q in zip(path[:-1], path[1:]):
        pts = segment_points(np.array([p, q]), spacing)
        for c in scenario.cylinders:
            if min(p[2], q[2]) >= c.height + D + C:
                continue
            d = np.min(np.hypot(pts[:, 0] - c.center[0], pts[:, 1] - c.center[1]))
            margin = min(margin, abs(d - (D + c.radius)))
            if d <= D + c.radius:
                return False, margin
    return True, margin


@st.composite
def random_scenarios(draw):
    n_obs = draw(st.integers(0, 6))
    n_zones = draw(st.integers(0, 2))
    xy = st.floats(0, 500, allow_nan=False)
    start = [draw(xy), draw(xy), draw(st.floats(20, 80))]
    goal = [draw(xy), draw(xy), draw(st.floats(20, 80))]
    parts = [
        f'name = "random"\n[bounds]\nx = [0, 500]\ny = [0, 500]\nz = [20, 80]\n'
        f"[[missions]]\nstart = {start}\ngoal = {goal}\n"
    ]
    for _ in range(n_obs):
        parts.append(f"[[obstacles]]\ncenter = [{draw(xy)}, {draw(xy)}]\nradius = {draw(st.floats(1, 80))}\n"
                     f"height = {draw(st.floats(5, 200))}\n")
    for _ in range(n_zones):
        parts.append(f"[[no_fly_zones]]\ncenter = [{draw(xy)}, {draw(xy)}]\nradius = {draw(st.floats(1, 60))}\n")
    if draw(st.booleans()):
        r_min = draw(st.floats(1, 50))
        parts.append(f"[[radars]]\ncenter = [{draw(xy)}, {draw(xy)}, {draw(st.floats(0, 100))}]\n"
                     f"r_min = {r_min}\nr_max = {r_min + draw(st.floats(1, 150))}\n")
    try:
        return parse_scenario("".join(parts), source="random.toml")
    except ScenarioError:
        assume(False)
