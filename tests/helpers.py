"""Small scenario builders shared by tests."""

from __future__ import annotations

from swarmpath.scenario import parse_scenario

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
