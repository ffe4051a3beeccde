"""swarmpath's own CMA-ES (swarmpath.cmaes) against the reference, the ``cma`` package, both run
through swarmpath.refine.cma_refine: the same quality on the same problems over many seeds,
every evaluated row inside the box, determinism, the budget, the stop criteria, and the
parameters of the tutorial's Table 1 (with Ros & Hansen's rescaling for the diagonal)."""

import math
import subprocess
import sys

import numpy as np
import pytest

import swarmpath
from swarmpath.auto import AutoPlanner
from swarmpath.cmaes import CMAES
from swarmpath.cost import PathCost
from swarmpath.refine import cma_refine
from swarmpath.routes import seed_routes

ENGINES = ("own", "cma")


# ------------------------------------------------------------------ test problems (box [-5, 5]^d)


def sphere(t):
    return lambda X: np.sum((X - t) ** 2, axis=1)


def ellipsoid(t):
    w = 10.0 ** (6 * np.arange(t.size) / (t.size - 1))  # axis-parallel, condition 1e6
    return lambda X: np.sum(w * (X - t) ** 2, axis=1)


def rosenbrock(X):
    return np.sum(100 * (X[:, 1:] - X[:, :-1] ** 2) ** 2 + (1 - X[:, :-1]) ** 2, axis=1)


def centre(seed, d):
    return np.random.default_rng(1000 + seed).uniform(-3, 3, d)


# name: (cost for a seed, dimension, budget, diagonal, the optimum's cost)
PROBLEMS = {
    "sphere": (lambda s: sphere(centre(s, 8)), 8, 1500, True, 0.0),
    "ellipsoid": (lambda s: ellipsoid(centre(s, 6)), 6, 4000, True, 0.0),
    "rosenbrock, full covariance": (lambda s: rosenbrock, 4, 3000, False, 0.0),
    "rosenbrock, diagonal": (lambda s: rosenbrock, 4, 1200, True, 0.0),  # slow progress for both
    # centre outside the box: the optimum is its projection on two faces, at cost 2^2 + 1^2
    "sphere beyond two faces": (lambda s: sphere(np.r_[7.0, -6.0, centre(s, 6)]), 8, 1000, True, 5.0),
}
SEEDS = 10


def run(problem, engine, seed, rows=None):
    make, d, budget, diagonal, fopt = PROBLEMS[problem]
    f = make(seed)

    def cost(X):
        if rows is not None:
            rows.append(X.copy())
        return f(X)

    r = cma_refine(cost, np.zeros(d), np.full(d, -5.0), np.full(d, 5.0), budget, np.random.default_rng(seed),
                   sigma=0.1, diagonal=diagonal, engine=engine)
    return math.log10(max(r.cost - fopt, 1e-300)), r


@pytest.mark.slow
@pytest.mark.parametrize("problem", list(PROBLEMS))
def test_same_quality_as_the_cma_package_over_many_seeds(problem):
    _, d, budget, _, _ = PROBLEMS[problem]
    logs = {e: [] for e in ENGINES}
    used = {e: [] for e in ENGINES}
    for seed in range(SEEDS):
        for engine in ENGINES:
            rows = []
            g, r = run(problem, engine, seed, rows)
            box = np.concatenate(rows)
            assert np.all(box >= -5.0) and np.all(box <= 5.0)  # every evaluated row inside the box
            assert r.evaluations == box.shape[0] <= budget
            logs[engine].append(g)
            used[engine].append(r.evaluations)
    med = {e: float(np.median(v)) for e, v in logs.items()}
    # the same median within a decade of the final error, and no worse in the bad runs either
    assert abs(med["own"] - med["cma"]) < 1.0, med
    assert np.quantile(logs["own"], 0.9) < np.quantile(logs["cma"], 0.9) + 1.0
    if med["cma"] < -8:  # both converge, and in about the same number of evaluations
        assert med["own"] < -8
        ratio = np.median(used["own"]) / np.median(used["cma"])
        assert 0.75 < ratio < 1.33, (np.median(used["own"]), np.median(used["cma"]))


@pytest.mark.slow
def test_same_quality_on_autos_own_problem():
    """Auto's refinement of the route seeds on static-1/2/3: the two engines improve on the
    best seed by as much (mean over seeds, within a factor 1.5) at 1,000 evaluations."""
    for name in ("static-1", "static-2", "static-3"):
        cost = PathCost(name)
        routes = seed_routes(cost, classes=2)
        best_seed = float(np.min(cost(routes.paths[:, 1:-1].reshape(-1, 3 * cost.n))))
        gain = {}
        for engine in ENGINES:
            costs = [AutoPlanner(1000, engine=engine).run(cost, np.random.default_rng(s)).cost for s in range(SEEDS)]
            assert max(costs) <= best_seed
            gain[engine] = best_seed - float(np.mean(costs))
        assert gain["own"] > 0 and gain["cma"] > 0
        assert 1 / 1.5 < gain["own"] / gain["cma"] < 1.5, (name, gain)


# ------------------------------------------------------------------ box, determinism, budget


@pytest.mark.parametrize("engine", ENGINES)
def test_every_row_inside_the_box_with_a_wide_step(engine):
    rows = []
    t = np.array([1.4, -0.3, 2.0, 0.5, -1.2])  # three coordinates beyond the box [-1, 1]

    def cost(X):
        rows.append(X.copy())
        return np.sum((X - t) ** 2, axis=1)

    lb, ub = np.full(5, -1.0), np.full(5, 1.0)
    r = cma_refine(cost, np.zeros(5), lb, ub, 3000, np.random.default_rng(0), sigma=0.5, popsize=12, engine=engine)
    X = np.concatenate(rows)
    assert np.all(X >= lb) and np.all(X <= ub)
    assert np.mean(np.any((X == lb) | (X == ub), axis=1)) > 0.5  # most samples were clipped
    assert np.allclose(r.x, np.clip(t, lb, ub), atol=1e-4)  # the projection of the centre on the box


def test_same_seed_same_result_bit_for_bit_and_no_global_state():
    np.random.seed(7)
    before = np.random.get_state()[1].copy()
    f = ellipsoid(centre(0, 6))
    args = (np.zeros(6), np.full(6, -5.0), np.full(6, 5.0), 1500)
    for diagonal in (True, False):
        a = cma_refine(f, *args, np.random.default_rng(3), sigma=0.1, diagonal=diagonal)
        b = cma_refine(f, *args, np.random.default_rng(3), sigma=0.1, diagonal=diagonal)
        c = cma_refine(f, *args, np.random.default_rng(4), sigma=0.1, diagonal=diagonal)
        assert a.x.tobytes() == b.x.tobytes() and a.cost == b.cost and a.curve.tobytes() == b.curve.tobytes()
        assert a.cost != c.cost and not np.array_equal(a.x, c.x)
    assert np.array_equal(np.random.get_state()[1], before)
    p, q = swarmpath.plan("static-3", evaluations=1500, seed=5), swarmpath.plan("static-3", evaluations=1500, seed=5)
    assert p.waypoints.tobytes() == q.waypoints.tobytes() and p.cost.total == q.cost.total
    assert not np.array_equal(p.waypoints, swarmpath.plan("static-3", evaluations=1500, seed=6).waypoints)
    assert np.array_equal(np.random.get_state()[1], before)


@pytest.mark.parametrize("engine", ENGINES)
def test_the_budget_is_spent_exactly(engine):
    rng = np.random.default_rng(0)
    noise = lambda X: np.sum(X ** 2, axis=1) + rng.random(X.shape[0])  # never converges: no stop criterion fires
    for budget in (1, 2, 7, 29, 30, 31, 95, 400):
        for f0 in (None, 3.0):
            rows, values = [], [] if f0 is None else [f0]

            def cost(X):
                rows.append(X.shape[0])
                values.extend(F := noise(X))
                return F

            r = cma_refine(cost, np.zeros(10), np.full(10, -1.0), np.full(10, 1.0), budget,
                           np.random.default_rng(budget), sigma=0.2, popsize=30, f0=f0, engine=engine)
            assert r.evaluations == sum(rows) == budget and r.stop == "budget"
            assert rows[0] == (1 if f0 is None else min(30, budget))  # x0 first when its cost is not given
            assert all(k == 30 for k in rows[1 if f0 is None else 0:-1])  # full generations, the last one cut
            assert r.cost == min(values)  # the best row evaluated, or x0


def test_never_worse_than_the_start_and_the_result_is_an_evaluated_row():
    cost = PathCost("static-2")
    routes = seed_routes(cost)
    X = routes.paths[:, 1:-1].reshape(routes.paths.shape[0], -1)
    F = cost(X)
    for i in np.argsort(F)[:2]:
        for budget in (1, 29, 31, 300):
            r = cma_refine(cost, X[i], cost.lb, cost.ub, budget, np.random.default_rng(int(i)), sigma=0.001,
                           popsize=30, f0=float(F[i]), diagonal=True)
            assert r.cost <= F[i] and r.evaluations == budget
            assert float(cost(r.x[None])[0]) == r.cost


def test_unknown_engine_is_an_error():
    with pytest.raises(ValueError, match="unknown CMA-ES engine"):
        cma_refine(lambda X: X[:, 0], np.zeros(2), -np.ones(2), np.ones(2), 10, np.random.default_rng(0),
                   engine="cmaes")
    with pytest.raises(ValueError, match="engine"):
        AutoPlanner(100, engine="fast")
    assert AutoPlanner(100).settings["engine"] == "own"
    assert AutoPlanner(100, engine="cma").settings["engine"] == "cma"


def test_a_default_plan_does_not_import_cma():
    code = ("import sys, swarmpath; swarmpath.plan('static-3', evaluations=600, seed=0); "
            "print('cma' in sys.modules, 'swarmpath.cmaes' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "True"]


# ------------------------------------------------------------------ stop criteria


def test_stops_on_tolfun_on_a_converging_sphere_as_cma_does():
    f = sphere(np.full(6, 0.3))
    args = (np.zeros(6), np.full(6, -1.0), np.full(6, 1.0), 20000)
    for engine in ENGINES:
        r = cma_refine(f, *args, np.random.default_rng(1), sigma=0.2, engine=engine)
        assert r.stop == "tolfun" and r.evaluations < 2000 and r.cost < 1e-9


def test_stops_on_tolx_when_the_values_never_flatten():
    f = lambda X: np.sum((X - 0.1) ** 2, axis=1) ** 0.05  # a cusp: f's range stays far above 1e-9
    r = cma_refine(f, np.zeros(4), np.full(4, -1.0), np.full(4, 1.0), 50000, np.random.default_rng(0), sigma=0.1)
    assert r.stop == "tolx" and r.evaluations < 50000


def test_stops_on_tolfun_on_a_flat_cost_and_on_tolfunhist_on_a_plateau():
    es = CMAES(np.full(5, 0.5), 0.1, 10, np.random.default_rng(0))
    es.ask()
    es.tell(np.zeros(10))
    assert es.stop == "tolfun"  # a flat generation and a flat (one-entry) history
    es = CMAES(np.full(5, 0.5), 0.1, 10, np.random.default_rng(0), tolfun=0)
    for g in range(1, 20):
        es.ask()
        es.tell(np.r_[0.0, np.ones(9)])  # the best stuck at 0, the generation's range 1
        if es.stop:
            break
    assert es.stop == "tolfunhist" and g == 10  # the history holds at least 10 generations


def test_stops_when_the_step_diverges():
    es = CMAES(np.zeros(3), 1e-3, 8, np.random.default_rng(0))
    for _ in range(500):
        X = es.ask()
        es.tell(-np.sum(X ** 2, axis=1))  # maximise ||x||: sigma grows without end
        if es.stop:
            break
    assert es.stop == "tolfacupx" and es.std().max() > 1.0


# ------------------------------------------------------------------ the algorithm's parameters


@pytest.mark.parametrize("n, lam", [(2, 6), (10, 10), (30, 30), (30, 14), (100, 17)])
def test_parameters_are_the_tutorials(n, lam):
    full = CMAES(np.zeros(n), 0.3, lam, np.random.default_rng(0), diagonal=False)
    sep = CMAES(np.zeros(n), 0.3, lam, np.random.default_rng(0), diagonal=True)
    mu = lam // 2
    raw = np.array([math.log((lam + 1) / 2) - math.log(i) for i in range(1, lam + 1)])
    mueff = raw[:mu].sum() ** 2 / (raw[:mu] ** 2).sum()
    assert full.mu == mu and full.mueff == pytest.approx(mueff, rel=1e-12)
    assert np.allclose(full.weights[:mu], raw[:mu] / raw[:mu].sum()) and full.weights[:mu].sum() == pytest.approx(1)
    assert np.all(np.diff(full.weights) < 0)
    assert full.cs == pytest.approx((mueff + 2) / (n + mueff + 5))
    assert full.ds == pytest.approx(1 + 2 * max(0, math.sqrt((mueff - 1) / (n + 1)) - 1) + full.cs)
    assert full.cc == pytest.approx((4 + mueff / n) / (n + 4 + 2 * mueff / n))
    c1 = 2 / ((n + 1.3) ** 2 + mueff)
    cmu = min(1 - c1, 2 * (mueff - 2 + 1 / mueff) / ((n + 2) ** 2 + mueff))
    assert full.c1 == pytest.approx(c1) and full.cmu == pytest.approx(cmu)
    # Ros & Hansen: the diagonal's learning rates are (n + 2) / 3 times larger (while they fit in 1)
    assert sep.c1 == pytest.approx(c1 * (n + 2) / 3)
    assert sep.cmu == pytest.approx(min(1 - sep.c1, cmu * (n + 2) / 3))
    # negative weights: their sum is -min(alpha_mu^-, alpha_mueff^-, alpha_posdef^-)
    neg = raw[mu:]
    mueff_neg = neg.sum() ** 2 / (neg ** 2).sum()
    for es in (full, sep):
        alpha = min(1 + es.c1 / es.cmu, 1 + 2 * mueff_neg / (mueff + 2), (1 - es.c1 - es.cmu) / (n * es.cmu))
        assert es.weights[mu:].sum() == pytest.approx(-alpha)
    assert full.chi == pytest.approx(math.sqrt(2) * math.gamma((n + 1) / 2) / math.gamma(n / 2), rel=2e-3)


@pytest.mark.parametrize("diagonal", [True, False])
def test_step_path_is_standard_normal_under_random_selection(diagonal):
    """With fitness independent of the samples, p_sigma is N(0, I) in the stationary state,
    so ||p_sigma|| averages E||N(0, I)|| and log sigma has no drift (CSA is unbiased);
    the covariance stays positive definite with the negative weights."""
    n, lam = 12, 12
    es = CMAES(np.zeros(n), 1.0, lam, np.random.default_rng(0), diagonal=diagonal, tolconditioncov=0,
               tolfacupx=0)
    fit = np.random.default_rng(1)
    ratios = []
    for g in range(3000):
        es.ask()
        es.tell(fit.random(lam))
        if g >= 100:
            ratios.append(math.sqrt(es.ps @ es.ps) / es.chi)
        assert es.stop is None
        c = es.c if diagonal else np.linalg.eigvalsh(es.C)
        assert np.all(c > 0)
    assert abs(np.mean(ratios) - 1) < 0.05  # so the mean change of log sigma is within 0.05 cs / ds of 0


def test_full_covariance_learns_a_rotated_ellipsoid():
    n = 6
    Q, _ = np.linalg.qr(np.random.default_rng(5).standard_normal((n, n)))
    w = 10.0 ** (4 * np.arange(n) / (n - 1))
    f = lambda X: np.sum(w * ((X - 0.1) @ Q) ** 2, axis=1)
    r = {d: cma_refine(f, np.zeros(n), np.full(n, -1.0), np.full(n, 1.0), 6000, np.random.default_rng(0),
                       sigma=0.2, diagonal=d) for d in (True, False)}
    assert r[False].cost < 1e-9 and r[False].stop == "tolfun"
    assert r[False].evaluations < r[True].evaluations  # the diagonal cannot learn the rotation


def test_refine_speed_script_tiny(capsys):
    import importlib.util
    from pathlib import Path

    bench = Path(__file__).resolve().parents[1] / "benchmarks"
    sys.path.insert(0, str(bench))
    spec = importlib.util.spec_from_file_location("bench_refine_speed", bench / "refine_speed.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.main(["--runs", "1", "--budgets", "100", "--scenarios", "static-1", "--generations", "3"])
    out = capsys.readouterr().out
    assert out.startswith("Machine: ") and "| own |" in out and "| cma |" in out
    rows = [line for line in out.splitlines() if line.startswith("| static-1 | 100 |")]
    assert [r.split("|")[3].strip() for r in rows] == ["own", "cma"]
    assert swarmpath.refine.cma_refine is cma_refine  # the script's clock is taken off again
