"""SPSO's swarm (docs/model.md §6): the speculative block loop equals SPSO's particle-by-particle
loop bit for bit, the initial population is redrawn until a path is feasible, and one command
runs SPSO's experiment."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from swarmpath.optimizers import get_optimizer
from swarmpath.optimizers.base import uniform_population
from swarmpath.optimizers.spso import spso_move


def sequential_spso(cost, lb, ub, rng, N, T, w=1.0, w_damp=0.98, c1=1.5, c2=1.5, v_max=0.5):
    """SPSO_MAIN.m's loop as written: one particle at a time, one cost call each."""
    X = uniform_population(rng, N, lb, ub)
    F = cost(X)
    V = np.zeros_like(X)
    pbest, pcost = X.copy(), F.copy()
    i = int(pcost.argmin())
    g, gcost = pbest[i].copy(), float(pcost[i])
    vmax = v_max * (ub - lb)
    curve = [gcost]
    calls = N
    for _ in range(T):
        r = rng.random((2, N, X.shape[1]))
        for i in range(N):
            v = w * V[i] + c1 * r[0, i] * (pbest[i] - X[i]) + c2 * r[1, i] * (g - X[i])
            v = np.minimum(np.maximum(v, -vmax), vmax)
            x = X[i] + v
            out = (x < lb) | (x > ub)
            v[out] = -v[out]
            X[i], V[i] = np.minimum(np.maximum(x, lb), ub), v
            f = float(cost(X[i][None])[0])
            calls += 1
            if f < pcost[i]:
                pbest[i], pcost[i] = X[i].copy(), f
                if f < gcost:
                    g, gcost = X[i].copy(), f
        w *= w_damp
        curve.append(gcost)
    return g, gcost, np.array(curve), calls


def rastrigin(X):
    X = np.atleast_2d(X)
    return 10 * X.shape[1] + np.sum(X * X - 10 * np.cos(2 * np.pi * X), axis=1)


@pytest.mark.parametrize("seed", [0, 1])
def test_block_loop_equals_the_particle_by_particle_loop(seed):
    lb, ub = np.full(6, -5.12), np.full(6, 5.12)
    res = get_optimizer("spso", population=40, iterations=30).minimize(rastrigin, lb, ub, np.random.default_rng(seed))
    g, gcost, curve, calls = sequential_spso(rastrigin, lb, ub, np.random.default_rng(seed), 40, 30)
    assert np.array_equal(res.x, g) and res.cost == gcost
    assert np.array_equal(res.curve, curve)
    assert res.evaluations == calls == 40 + 40 * 30


def test_move_mirrors_the_velocity_of_a_coordinate_that_leaves_the_box():
    X = np.array([[0.9, 0.5]])
    V = np.array([[0.3, 0.0]])
    lb, ub = np.zeros(2), np.ones(2)
    zero = np.zeros((1, 2))
    # no attraction (r = 0): v = w v = 0.3, clamped to 0.5 x range = 0.5; x = 1.2 leaves the box
    Xn, Vn = spso_move(X, V, X, X[0], 1.0, 1.5, 1.5, zero, zero, 0.5 * (ub - lb), lb, ub)
    assert Xn.tolist() == [[1.0, 0.5]] and Vn.tolist() == [[-0.3, 0.0]]
    # the clamp: v = 2 x 0.4 = 0.8 -> 0.5
    Xn, Vn = spso_move(np.array([[0.1, 0.5]]), np.array([[0.4, 0.0]]), X, X[0], 2.0, 0, 0, zero, zero,
                       0.5 * (ub - lb), lb, ub)
    assert Vn[0, 0] == 0.5 and Xn[0, 0] == pytest.approx(0.6)


class FeasibleAfter:
    """A cost whose first ``k`` populations are all infeasible (an encoding-like ``feasible``)."""

    def __init__(self, k):
        self.k, self.calls = k, 0

    def __call__(self, X):
        return np.sum(X * X, axis=1) + 1e6

    def feasible(self, X):
        self.calls += 1
        return np.full(X.shape[0], self.calls > self.k)


def test_initial_population_redrawn_until_a_path_is_feasible():
    cost = FeasibleAfter(3)
    res = get_optimizer("spso", population=10, iterations=5).minimize(cost, [-1] * 3, [1] * 3,
                                                                     np.random.default_rng(0))
    assert cost.calls == 4  # three infeasible draws, then one with a feasible path
    # every draw's evaluations count, and come out of the run's N + N T = 60: two iterations are left
    assert res.evaluations == 4 * 10 + 2 * 10
    assert res.curve.size == 1 + 2


def test_redraws_never_overrun_the_budget():
    # No path is ever feasible (as on a map where random paths all cut the ground): SPSO redraws,
    # but only while a whole redraw fits in the budget; -T 1 used to spend 100 draws + 1 iteration.
    never = FeasibleAfter(10**9)
    res = get_optimizer("spso", population=50, iterations=1).minimize(never, [-1] * 3, [1] * 3,
                                                                     np.random.default_rng(0))
    assert res.evaluations == 100 and never.calls == 2 and res.curve.size == 1
    never = FeasibleAfter(10**9)
    res = get_optimizer("spso", population=50, evaluations=2_500).minimize(never, [-1] * 3, [1] * 3,
                                                                          np.random.default_rng(0))
    assert res.evaluations == 2_500 and res.params["evaluations"] == 2_500


def test_plan_spso_runs_spsos_experiment_from_the_command_line(tmp_path):
    r = subprocess.run([sys.executable, "-m", "swarmpath.cli", "plan", "spso", "--algorithm", "spso",
                        "--population", "60", "--iterations", "15", "--no-figure", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode in (0, 3), r.stderr
    data = json.loads((tmp_path / "plan.json").read_text())
    assert data["algorithm"] == "spso" and data["params"]["encoding"] == "spherical-spso"
    assert data["params"]["population"] == 60 and data["params"]["w_damp"] == 0.98
    assert data["altitude_reference"] == "ground" and len(data["ground"]) == 12
    # waypoints are ENU: z above ground plus the ground under each point
    wp = np.array(data["waypoints"])
    assert wp[0, 2] == pytest.approx(150 + data["ground"][0])
    assert data["evaluations"] >= 60 + 60 * 15


def test_spso_defaults_do_not_change_the_others():
    from swarmpath.planner import make_solver

    assert make_solver("spso").population == 500 and make_solver("spso").iterations == 200
    assert make_solver("pso").population == 30 and make_solver("ipsoboa").iterations == 200
    assert make_solver("spso").default_encoding == "spherical-spso"
