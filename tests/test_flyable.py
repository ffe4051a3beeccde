"""``feasible`` means flyable in every cost model (docs/model.md §2.6, §6.2): under SPSO's cost,
which sees the ground only at its nodes, a path whose leg cuts through a ridge is infeasible
(exit 3), its model's verdict kept apart as ``model_feasible``."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import swarmpath
from swarmpath.cost import PathCost
from swarmpath.planner import load_plan
from swarmpath.scenario import load_scenario

RIDGE = """
name = "ridge"
[bounds]
x = [0, 200]
y = [0, 200]
z = [100, 200]
[[missions]]
start = [10, 100, 150]
goal = [190, 100, 150]
[terrain]
file = "{file}"
cell_size = 1
origin = [0, 0]
altitude_reference = "ground"
{cost}
"""
SPSO_COST = '[cost]\nmodel = "spso"\nweights = [5, 1, 10, 1]\ninfeasible_penalty = 1e5\n'


def ridge_map(tmp_path, heights=None, name="ridge.npy"):
    """A 201 x 201 m map (1 m cells), flat at 0 but for a 500 m wall along x = 100."""
    if heights is None:
        heights = np.zeros((201, 201))
        heights[:, 100] = 500.0
    np.save(tmp_path / name, heights)
    return name


def scenario_file(tmp_path, cost=SPSO_COST, heights=None):
    f = tmp_path / "ridge.toml"
    f.write_text(RIDGE.format(file=ridge_map(tmp_path, heights), cost=cost))
    return f


@pytest.mark.parametrize("cost", [SPSO_COST, ""], ids=["spso", "paper"])
def test_a_leg_through_the_ridge_is_not_feasible_in_any_cost_model(tmp_path, cost):
    pc = PathCost(load_scenario(scenario_file(tmp_path, cost)), waypoints=1)
    path = np.array([[10, 100, 150], [60, 120, 150], [190, 100, 150]], float)  # no node on the wall
    b = pc.breakdown_of_path(path)
    assert not b.feasible and b.min_ground_clearance < -250 and b.violation > 250
    assert b.model_feasible is (cost == SPSO_COST)  # SPSO's nodes are all 150 m above their cells
    seg = pc.segment_terms(path)
    assert seg.feasible.tolist() == [True, False]  # the leg that crosses the wall
    # a node on the wall's top (150 m above it): the legs climb over it, and the path can be flown
    over = pc.breakdown_of_path(np.array([[10, 100, 150], [100, 100, 150], [190, 100, 150]], float))
    assert over.feasible and over.model_feasible and over.min_ground_clearance == pytest.approx(150)


def test_plan_under_spsos_cost_exits_3_for_a_path_underground(tmp_path):
    f = scenario_file(tmp_path)
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "swarmpath.cli", "plan", str(f), "--algorithm", "pso", "-N", "4",
                        "-T", "2", "-n", "2", "--no-figure", "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 3, r.stdout + r.stderr
    assert "feasible     no (violation" in r.stdout
    assert "model        spso cost: feasible (it sees the ground only at the nodes" in r.stdout
    assert "no feasible path found" in r.stderr
    data = json.loads((out / "plan.json").read_text())
    assert data["feasible"] is False and data["model_feasible"] is True
    assert data["min_ground_clearance"] < 0 and data["violation"] > 0
    again = load_plan(out / "plan.json")  # recomputed from the geometry: the same verdicts
    assert again.feasible is False and again.model_feasible is True


def test_the_paper_model_keeps_one_verdict():
    r = swarmpath.plan("static-1", algorithm="pso", seed=0, population=10, iterations=5)
    d = r.to_dict()
    assert d["model_feasible"] == d["feasible"] == r.feasible == r.model_feasible
    assert "model " not in r.summary()
