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
