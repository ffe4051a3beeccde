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


def test_quality_says_when_it_leaves_ompl_out(capsys, monkeypatch):
    quality = load("quality")
    assert quality.ompl_note(True) is None
    assert "OMPL is not installed" in quality.ompl_note(False) and "[bench]" in quality.ompl_note(False)
    monkeypatch.setattr(quality.Q, "ompl_available", lambda: False)

    class Stop(Exception):
        pass

    def stop(*args):  # the runs themselves are not what this test is about
        raise Stop

    monkeypatch.setattr(quality, "quality", stop)
    with pytest.raises(Stop):
        quality.main(["--runs", "1", "--scenarios", "static-1"])
    captured = capsys.readouterr()
    assert "OMPL is not installed" in captured.err and "OMPL is not installed" in captured.out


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


def test_ompl_validity_grid_and_polygons_match_brute_force():
    # the bucketed checker gives what testing every volume gives: many small cylinders (some off
    # the map's edge), and the polygons of a city with their vertical extents
    from swarmpath.scenario import load_scenario, parse_scenario

    q, scale = load("_quality"), load("scale")
    rng = np.random.default_rng(3)
    for scen in (parse_scenario(scale.cylinder_toml(300)), load_scenario("helsinki")):
        D, C = scen.drone.diameter, scen.drone.safety_distance
        valid = q.validity_checker(scen, margin=0.05)
        b = scen.bounds
        n = 3000
        pts = np.column_stack([rng.uniform(b.x[0] - 20, b.x[1] + 20, n), rng.uniform(b.y[0] - 20, b.y[1] + 20, n),
                               rng.uniform(*b.z, n)])
        bad = np.zeros(n, bool)
        for v in scen.volumes:
            lo, hi = scen.vertical_extent(v, "decision")
            reach = D + 0.05 + (v.radius if hasattr(v, "radius") else 0.0)
            d = v.footprint_distance(pts[:, 0], pts[:, 1]) + (v.radius if hasattr(v, "radius") else 0.0)
            bad |= (pts[:, 2] > lo - D - C) & (pts[:, 2] < hi + D + C) & (d <= reach)
        assert bad.any() and not bad.all()
        assert [valid(p) for p in pts] == (~bad).tolist()


def test_scale_maps_are_fixed():
    scale = load("scale")
    from swarmpath.scenario import parse_scenario

    assert scale.cylinder_toml(50) == scale.cylinder_toml(50)  # one fixed seed
    s = parse_scenario(scale.cylinder_toml(50))
    assert len(s.cylinders) == 50 and {c.radius for c in s.cylinders} == {round(65 * (10 / 50) ** 0.5, 4)}
    for m in (s.missions[0].start, s.missions[0].goal):  # none within R + D + C + 5 of start or goal
        assert min(np.hypot(c.center[0] - m[0], c.center[1] - m[1]) - c.radius for c in s.cylinders) > 16
    low = scale.load_map("helsinki-low")
    assert low.bounds.z == (10.0, 45.0) and len(low.prisms) == 384


def test_scale_best_known_entries_are_feasible():
    # each stored best path is feasible on its map (the generator is unchanged) and has its cost
    from swarmpath.cost import PathCost

    scale = load("scale")
    best = scale.load_best()
    for name, entry in best.items():
        scen = scale.load_map(name)
        assert scale.scenario_hash(scen) == entry["scenario_sha1"]
        wp = np.array(entry["waypoints"])
        b = PathCost(scen, waypoints=wp.shape[0] - 2).breakdown_of_path(wp)
        assert b.feasible and b.total == pytest.approx(entry["cost"], rel=1e-9)
        assert entry["lower_bound"] <= entry["cost"]


def test_scale_script_tiny(tmp_path, capsys):
    # two tiny maps, one fresh process each (and a bare one), OMPL when installed: the tables,
    # the targets, the JSON rows and the figure; no timing is checked
    scale = load("scale")
    out_json, out_png = tmp_path / "scale.json", tmp_path / "scale.png"
    scale.main(["--sizes", "10,20", "--cities", "", "--paper", "", "--runs", "1", "--ompl-runs", "1",
                "--json", str(out_json), "--figure", str(out_png)])
    out = capsys.readouterr().out
    assert out.startswith("Machine: ")
    for title in ("### The default plan", "### Memory and result", "### Targets"):
        assert title in out
    assert "| cyl-10 | 10 |" in out and "| cyl-20 | 20 |" in out
    assert "| 2,000 cylinders: <= 2 s per default plan | not measured (--sizes) | not measured |" in out
    import json

    raw = json.loads(out_json.read_text())
    assert [r["map"] for r in raw["rows"]] == ["cyl-10", "cyl-20"]
    for r in raw["rows"]:
        assert r["feasible"] and r["free_waypoints"] == 10 and r["evaluations"] <= 1000
        assert r["warm"]["same_cost"]  # the second plan (a fresh copy of the map) finds the same path
        parts = r["seeding_s"] + r["refinement_s"] + r["cost_s"] + r["setup_s"] + r["breakdown_s"] + r["other_s"]
        assert parts == pytest.approx(r["plan_s"], rel=1e-6) and r["cost_rows"] == r["evaluations"]
        assert r["rss_peak_mib"] >= r["rss_loaded_mib"] > 0
    assert [r["map"] for r in raw["bare"]] == ["cyl-10", "cyl-20"] and "plan_s" not in raw["bare"][0]
    if importlib.util.find_spec("ompl") is not None:
        assert {(o["map"], o["planner"]) for o in raw["ompl"]} == {
            (m, p) for m in ("cyl-10", "cyl-20") for p in ("BITstar", "RRTstar")}
        assert "### Against OMPL at equal wall time" in out
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_ompl_exact_motions_follow_the_cost_rule():
    # a motion is clear exactly when the cost calls that one segment feasible (margin 0): the
    # segment's lowest point decides which volumes count, over a city's roofs too
    from swarmpath.cost import PathCost
    from swarmpath.scenario import load_scenario, parse_scenario

    q, scale = load("_quality"), load("scale")
    rng = np.random.default_rng(5)
    for scen in (parse_scenario(scale.cylinder_toml(300)), load_scenario("helsinki")):
        clear = q.motion_checker(scen, margin=0.0)
        cost = PathCost(scen, waypoints=1)
        b = scen.bounds
        a = np.column_stack([rng.uniform(*b.x, 400), rng.uniform(*b.y, 400), rng.uniform(*b.z, 400)])
        step = rng.normal(0.0, 40.0, (400, 3))
        e = np.clip(a + step, [b.x[0], b.y[0], b.z[0]], [b.x[1], b.y[1], b.z[1]])
        got = [clear(p, r) for p, r in zip(a, e)]
        want = [cost.breakdown_of_path(np.array([p, r])).feasible for p, r in zip(a, e)]
        assert got == want and 0 < sum(got) < len(got)
