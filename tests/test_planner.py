"""swarmpath.plan end to end: feasibility, reproducibility, the JSON, and robustness."""

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import swarmpath
from swarmpath.cost import PathCost
from swarmpath.optimizers import available
from swarmpath.planner import load_plan
from helpers import dense_feasible, random_scenarios


@pytest.mark.parametrize("algorithm", available())
def test_static1_feasible_for_most_seeds(algorithm):
    feasible = [
        swarmpath.plan("static-1", algorithm=algorithm, seed=s, iterations=100).feasible for s in range(5)
    ]
    assert sum(feasible) >= 4, feasible


def test_plan_result_fields_and_reproducible():
    a = swarmpath.plan("static-2", algorithm="ipsoboa", seed=3, iterations=30)
    b = swarmpath.plan("static-2", algorithm="ipsoboa", seed=3, iterations=30)
    assert np.array_equal(a.waypoints, b.waypoints) and np.array_equal(a.curve, b.curve)
    assert a.waypoints.shape == (12, 3)
    assert np.allclose(a.waypoints[0], (200, 100, 150)) and np.allclose(a.waypoints[-1], (800, 800, 150))
    assert a.curve.shape == (31,) and a.curve[-1] == pytest.approx(a.cost.total)
    assert a.evaluations == 2 * 30 + 30 * 30  # IPSOBOA: 2N at init, N per iteration
    # the reported terms are those of the reported path, recomputed independently
    c = PathCost("static-2")
    assert c.breakdown_of_path(a.waypoints) == a.cost
    assert a.path_length == pytest.approx(np.sum(np.linalg.norm(np.diff(a.waypoints, axis=0), axis=1)))


def test_plan_accepts_name_path_and_object(tmp_path):
    from swarmpath.scenario import builtin_text, load_scenario

    p = tmp_path / "mine.toml"
    p.write_text(builtin_text("static-1"))
    r1 = swarmpath.plan("static-1", algorithm="pso", seed=1, iterations=10)
    r2 = swarmpath.plan(p, algorithm="pso", seed=1, iterations=10)
    r3 = swarmpath.plan(load_scenario("static-1"), algorithm="pso", seed=1, iterations=10)
    assert np.array_equal(r1.waypoints, r2.waypoints) and np.array_equal(r1.waypoints, r3.waypoints)


def test_json_round_trip(tmp_path):
    r = swarmpath.plan("static-1", algorithm="boa", seed=0, iterations=20, waypoints=5)
    path = r.save(tmp_path / "plan.json")
    data = json.loads(path.read_text())
    for key in ("scenario", "algorithm", "params", "seed", "waypoints", "cost", "path_length", "feasible",
                "min_clearance", "curve", "evaluations", "seconds", "version"):
        assert key in data
    assert set(data["cost"]) == {"total", "length", "threat", "altitude", "smoothness"}
    assert len(data["waypoints"]) == 7
    back = load_plan(path)
    assert back.cost == r.cost and back.scenario == r.scenario
    assert np.array_equal(back.waypoints, r.waypoints)


def test_no_cylinder_min_clearance_is_null_in_strict_json_and_inf_after_loading(tmp_path):
    from helpers import scenario

    def no_constants(token):
        raise AssertionError(f"{token} in the plan JSON")

    r = swarmpath.plan(scenario(), algorithm="pso", seed=0, population=6, iterations=3, waypoints=2)
    assert r.min_clearance == np.inf  # no cylinder: the distance to the nearest wall is infinite
    data = json.loads(r.save(tmp_path / "plan.json").read_text(), parse_constant=no_constants)
    assert data["min_clearance"] is None
    back = load_plan(tmp_path / "plan.json")
    assert back.min_clearance == np.inf and back.cost == r.cost
    # With a cylinder the number is written: static-1's clearance is finite.
    s1 = swarmpath.plan("static-1", algorithm="pso", seed=0, population=6, iterations=3, waypoints=2)
    assert json.loads(s1.save(tmp_path / "s1.json").read_text())["min_clearance"] == s1.min_clearance


def test_unknown_algorithm_and_bad_population():
    with pytest.raises(ValueError, match="unknown algorithm"):
        swarmpath.plan("static-1", algorithm="gwo")
    with pytest.raises(ValueError, match="population"):
        swarmpath.plan("static-1", population=0)


# ------------------------------------------------------------------ robustness with random scenarios


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(random_scenarios(), st.sampled_from(available()), st.integers(0, 2**32 - 1))
def test_random_scenarios_never_crash_and_feasible_agrees_with_dense_check(scenario, algorithm, seed):
    r = swarmpath.plan(scenario, algorithm=algorithm, seed=seed, population=10, iterations=8, waypoints=4)
    assert np.all(np.isfinite(r.waypoints)) and np.isfinite(r.cost.total)
    ok, margin = dense_feasible(scenario, r.waypoints)
    if margin > 0.01:  # sampling resolves the geometry unambiguously
        assert r.feasible == ok
    if r.feasible:
        assert r.cost.violation == 0.0 and r.cost.total < scenario.cost.infeasible_penalty
    else:
        assert r.cost.violation > 0.0 or r.cost.min_clearance <= scenario.drone.diameter
        assert r.cost.total >= scenario.cost.infeasible_penalty
