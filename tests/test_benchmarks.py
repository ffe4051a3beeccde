"""Smoke runs of the benchmark scripts with tiny budgets, plus their hand-checkable helpers.

The peers (mealpy, pyswarms, OMPL, opfunu: the ``bench`` extra) are optional; the scripts
report them as missing, and the checks that need one skip without it.
"""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"


def load(name):
    sys.path.insert(0, str(BENCH))
    spec = importlib.util.spec_from_file_location(f"bench_{name}", BENCH / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_speed_script_tiny(capsys):
    load("speed").main(["--repeats", "1", "--iterations", "2", "--cost-calls", "1", "--startup-runs", "0",
                         "--no-peers"])
    out = capsys.readouterr().out
    assert out.startswith("Machine: ") and "cores" in out.splitlines()[0]
    for name in ("static-1", "static-2", "static-3"):
        assert f"| {name} |" in out
    for algorithm in ("pso", "boa", "iboa", "hpsoboa", "hpsba", "ipsoboa"):
        assert f"| {algorithm} (" in out
    # IPSOBOA: 2N at init plus N per iteration = 60 + 2 * 30
    row = next(line for line in out.splitlines() if line.startswith("| ipsoboa (") and "loop" not in line)
    assert row.split("|")[5].strip() == "120"


def test_idwa_cycle_city_tiny(capsys):
    mod = load("idwa_cycle")
    scenario, paths = mod.city_scenario(18, seed=1)
    assert len(scenario.prisms) == 18 and len(paths) == len(scenario.missions) == 3
    for path in paths:  # along the streets: every point of the global paths is clear of the buildings
        pts = np.linspace(path[:-1], path[1:], 50).reshape(-1, 3)
        assert min(float(p.footprint_distance(pts[:, 0], pts[:, 1]).min()) for p in scenario.prisms) >= 10.0
    mod.main(["--city", "18", "--repeats", "1", "--city-time", "3"])
    out = capsys.readouterr().out
    assert "city: 18 buildings, 72 edges, 3 drones" in out
    rows = [line for line in out.splitlines() if line.startswith("| city flight |")]
    assert [r.split("|")[2].strip() for r in rows] == ["dwa", "idwa"]
    assert all(r.split("|")[3].strip() == "90" for r in rows)  # 3 drones x 30 cycles


def test_resample_by_arc_length():
    resample = load("ompl_compare").resample
    path = np.array([[0, 0, 0], [10, 0, 0], [10, 10, 0]], dtype=float)  # length 20
    np.testing.assert_allclose(resample(path, 1), [[0, 0, 0], [10, 0, 0], [10, 10, 0]])
    np.testing.assert_allclose(
        resample(path, 3), [[0, 0, 0], [5, 0, 0], [10, 0, 0], [10, 5, 0], [10, 10, 0]]
    )


def test_ompl_validity_matches_the_cost_model():
    from swarmpath.scenario import load_scenario

    scen = load_scenario("static-3")  # cylinder 0: centre (400, 500), radius 80, height 400; D = 1
    valid = load("ompl_compare").validity_checker(scen, margin=0.0)
    assert not valid([400 + 81, 500, 150])  # d = D + R: on the collision radius
    assert valid([400 + 81.01, 500, 150])
    assert valid([0, 0, 150])


def test_ompl_script_tiny(capsys):
    load("ompl_compare").main(["--runs", "1", "--times", "0.05", "--scenarios", "static-1"])
    out = capsys.readouterr().out
    assert "| static-1 | ipsoboa (30 x 200) | 1/1 |" in out
    if importlib.util.find_spec("ompl") is not None:
        assert "| static-1 | RRTstar 0.05 s |" in out and "| static-1 | BITstar 0.05 s |" in out


def test_cec_functions_equal_opfunu():
    pytest.importorskip("opfunu")
    cec = load("cec2017")
    rng = np.random.default_rng(1)
    for number in cec.OFFICIAL:
        p = cec.Problem(number, 10)
        assert p.check(rng, points=20) < 1e-9, number
        assert p(p.o[None])[0] == pytest.approx(p.bias)  # f(o) = f*


def test_cec_budget_counts_every_evaluation():
    cec = load("cec2017")
    # IPSOBOA: 2N at init + N per iteration; 1000 evaluations with N = 30 -> 31 iterations, 990 used
    assert cec.budget_iterations("ipsoboa", 30, 1000) == (31, 990)
    # PSO: N at init + N per iteration -> 32 iterations, 990 used
    assert cec.budget_iterations("pso", 30, 1000) == (32, 990)


def test_quality_scenarios_are_fixed_and_connected():
    q = load("_quality")
    a, b = q.random_scenarios(3), q.random_scenarios(3)
    assert [s.to_toml() for s in a] == [s.to_toml() for s in b]  # one fixed seed, the same list
    from swarmpath.cost import PathCost
    from swarmpath.routes import route_exists

    assert all(route_exists(PathCost(s)) for s in a)
    assert len({s.name for s in q.random_scenarios()}) == q.RANDOM_COUNT


def test_quality_script_tiny(capsys):
    from swarmpath.cost import PathCost

    q = load("_quality")
    best = q.load_best_known()["scenarios"]
    assert {"static-1", "static-2", "static-3"} <= set(best)
    scenarios = dict(q.benchmark_scenarios("all"))
    for name, entry in best.items():  # the stored best path is feasible, has the stored cost, is above the bound
        b = PathCost(scenarios[name]).breakdown_of_path(np.array(entry["waypoints"]))
        assert b.feasible and b.total == pytest.approx(entry["cost"], rel=1e-9)
        assert entry["lower_bound"] <= entry["cost"]
    load("quality").main(["--runs", "1", "--scenarios", "static-1", "--bitstar-check", "0"])
    out = capsys.readouterr().out
    assert "### static-1 (best known" in out
    row = next(line for line in out.splitlines() if line.startswith("| auto 1000 |"))
    gap = float(row.split("|")[2])
    assert 0.0 <= gap < 1.0  # within 1 % of the best known, never below it


def test_quality_settings_study_tiny(capsys):
    # one static and one random scenario: a column each kind, a row per setting, the seeds'
    # gap at 40 evaluations (the scored seeds of one class: no refinement) the same for every
    # setting that does not change the seeding
    load("quality").main(["--settings", "--runs", "1", "--scenarios", "static-1,random-00", "--budgets", "40"])
    out = capsys.readouterr().out
    assert "#### 40 evaluations" in out and "1 random (median of medians" in out
    rows = [line for line in out.splitlines() if line.startswith("| ") and "/" in line and "settings" not in line]
    assert len(rows) == len(load("quality").SETTINGS)
    cells = {r.split("|")[1].strip(): r.split("|")[2].split("/")[0].strip() for r in rows}
    assert cells["1 class"] == cells["step 1 %"] == cells["full covariance"]


def test_sphere_gaps_by_hand():
    from helpers import scenario

    gaps = load("dynamic_encounters").sphere_gaps
    s = scenario("[[moving_obstacles]]\nstart = [0, 0, 50]\ngoal = [100, 0, 50]\nradius = 5\nspeed = 10\n",
                 start=(0, -50, 50), goal=(100, -50, 50))
    # sample k at t = 0.5 k: the sphere is at x = 5 k; a drone 20 m to its side at every sample is
    # 20 - 5 - D/2 = 14.5 m from its surface; the last sample (the flight's end) is left out
    flown = [[5.0 * k, 20.0, 50.0] for k in range(6)] + [[999.0, 999.0, 50.0]]
    np.testing.assert_allclose(gaps(s, flown), [14.5] * 6)
    # a drone that stays at x = 25: the sphere passes it at t = 2.5 s (k = 5)
    still = [[25.0, 20.0, 50.0]] * 8
    np.testing.assert_allclose(gaps(s, still), [np.hypot(25 - 5 * k, 20) - 5.5 for k in range(7)])


def test_dynamic_encounters_script_on_a_campaign(tmp_path, capsys):
    from report_fixtures import make_dynamic_campaign

    folder, rows = make_dynamic_campaign(tmp_path / "dyn", runs=1)
    assert load("dynamic_encounters").main([str(folder)]) == 0
    out = capsys.readouterr().out
    idwa = next(r for r in rows if r["algorithm"] == "ipsoboa-idwa")
    line = next(l for l in out.splitlines() if l.startswith("| tiny-dynamic | ipsoboa-idwa | 1 |"))
    assert line.endswith(f"| {100 * idwa['idwa_differs_fraction']:.1f} |")
    assert next(l for l in out.splitlines() if "| ipsoboa-dwa |" in l).endswith("| - |")
