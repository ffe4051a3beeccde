"""Evaluation budgets (docs/algorithms.md, "Budgets"): every algorithm given ``evaluations``
spends exactly that many (never more), stops mid-iteration where the budget ends, and takes
``--evaluations`` on the command line; without a budget the runs are what they were
(tests/test_golden.py pins them bit for bit)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import swarmpath
from swarmpath.optimizers import get_optimizer
from swarmpath.optimizers.base import BudgetError, Evaluator

ALL = ("pso", "boa", "iboa", "hpsoboa", "hpsba", "ipsoboa", "spso")


class Counting:
    """A sphere cost that counts the rows it is given."""

    def __init__(self):
        self.rows = 0

    def __call__(self, X):
        self.rows += X.shape[0]
        return np.sum((X - 0.3) ** 2, axis=1)


@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize("budget", [103, 250])
def test_a_budget_is_spent_exactly_and_never_overrun(name, budget):
    cost = Counting()
    opt = get_optimizer(name, population=10, evaluations=budget)
    res = opt.minimize(cost, [-1] * 4, [1] * 4, np.random.default_rng(1))
    assert res.evaluations == budget
    if name != "spso":  # SPSO's block loop also re-scores the moves it redoes (not counted, docs)
        assert cost.rows == budget
    assert res.params["evaluations"] == budget
    # the iterations are what the budget pays for, the last one partial
    first = 20 if name == "ipsoboa" else 10
    per = 20 if name == "hpsoboa" else 10
    assert res.params["iterations"] == -(-(budget - first) // per)
    assert res.curve.size == res.params["iterations"] + 1
    assert np.all(np.diff(res.curve) <= 0) and res.cost == res.curve[-1]


@pytest.mark.parametrize("name", ALL)
def test_iterations_and_a_budget_stop_at_whichever_comes_first(name):
    few = get_optimizer(name, population=10, iterations=3, evaluations=10_000)
    res = few.minimize(Counting(), [-1] * 4, [1] * 4, np.random.default_rng(0))
    assert res.evaluations == few.initial_evaluations(10) + 3 * few.iteration_evaluations(10)
    short = get_optimizer(name, population=10, iterations=50, evaluations=75)
    res = short.minimize(Counting(), [-1] * 4, [1] * 4, np.random.default_rng(0))
    assert res.evaluations == 75 and res.params["iterations"] == 50  # the schedules still run to T = 50


@pytest.mark.parametrize("name", ("pso", "ipsoboa"))
def test_a_budget_that_ends_with_a_whole_iteration_is_the_plain_run(name):
    # 10 + 10 x 5 evaluations (20 + 10 x 5 for IPSOBOA) is a run of 5 iterations, bit for bit
    first = 20 if name == "ipsoboa" else 10
    a = get_optimizer(name, population=10, iterations=5).minimize(Counting(), [-1] * 4, [1] * 4,
                                                                  np.random.default_rng(7))
    b = get_optimizer(name, population=10, evaluations=first + 50).minimize(Counting(), [-1] * 4, [1] * 4,
                                                                            np.random.default_rng(7))
    assert np.array_equal(a.x, b.x) and a.cost == b.cost and np.array_equal(a.curve, b.curve)


def test_a_partial_iteration_moves_only_the_first_individuals():
    # PSO with 10 particles and 10 + 10 + 4 evaluations: the second iteration moves particles 0-3
    seen = []

    def cost(X):
        seen.append(X.copy())
        return np.sum(X * X, axis=1)

    get_optimizer("pso", population=10, evaluations=24).minimize(cost, [-1] * 2, [1] * 2, np.random.default_rng(0))
    assert [x.shape[0] for x in seen] == [10, 10, 4]


def test_budget_below_the_initial_population_is_refused():
    with pytest.raises(ValueError, match="do not cover the initial population's 60"):
        get_optimizer("ipsoboa", population=30, evaluations=50)
    with pytest.raises(ValueError, match="evaluations"):
        get_optimizer("pso", evaluations=0)


def test_the_evaluator_refuses_rows_beyond_its_budget():
    ev = Evaluator(lambda X: np.zeros(X.shape[0]), budget=5)
    ev(np.zeros((3, 2)))
    assert ev.allowance(10) == 2
    with pytest.raises(BudgetError):
        ev(np.zeros((3, 2)))


def test_plan_with_a_budget_and_a_warm_start_counts_the_seeds():
    r = swarmpath.plan("static-1", algorithm="pso", seed=0, evaluations=400, warm_start=True)
    assert r.evaluations <= 400 and r.params["evaluations"] == 400
    r = swarmpath.plan("static-1", algorithm="boa", seed=0, evaluations=400)
    assert r.evaluations == 400 and "iterations 13  budget 400" in r.summary()


def test_plan_takes_evaluations_for_every_algorithm_on_the_command_line(tmp_path):
    out = tmp_path / "pso"
    r = subprocess.run([sys.executable, "-m", "swarmpath.cli", "plan", "static-1", "--algorithm", "hpsoboa",
                        "--evaluations", "345", "--no-figure", "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode in (0, 3), r.stderr
    data = json.loads((out / "plan.json").read_text())
    assert data["evaluations"] == 345 and data["params"]["evaluations"] == 345
    assert data["params"]["iterations"] == 6  # ceil((345 - 30) / 60)
    r = subprocess.run([sys.executable, "-m", "swarmpath.cli", "plan", "static-1", "--algorithm", "pso",
                        "-E", "10", "--no-figure", "--out", str(tmp_path / "x")],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "initial population" in r.stderr
    assert not (tmp_path / "x").exists()


def test_ipsoboa_partial_iteration_is_the_same_compiled_or_not():
    from swarmpath.optimizers.ipsoboa import fused_kernels

    if fused_kernels() is None:
        pytest.skip("the compiled extension was not built")
    runs = []
    for fused in (None, False):
        opt = get_optimizer("ipsoboa", population=10, evaluations=57)
        opt.fused = fused
        runs.append(opt.minimize(Counting(), [-1] * 4, [1] * 4, np.random.default_rng(3)))
    a, b = runs
    assert a.evaluations == b.evaluations == 57
    assert np.array_equal(a.x, b.x) and np.array_equal(a.curve, b.curve)
