"""The recommended planner: route seeding, CMA-ES refinement, encodings, warm start (issue 10)."""

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy import ndimage

import swarmpath
from swarmpath.auto import AutoPlanner
from swarmpath.cli import main
from swarmpath.cost import PathCost
from swarmpath.encoding import get_encoding
from swarmpath.optimizers import available, get_optimizer
from swarmpath.refine import cma_refine
from swarmpath.routes import cost_lower_bound, route_exists, seed_routes, shortest_route_length
from swarmpath.scenario import builtin_names, load_scenario, parse_scenario

from helpers import dense_feasible, random_scenarios


def missions():
    for name in builtin_names():
        for m in range(len(load_scenario(name).missions)):
            yield name, m


# ------------------------------------------------------------------ seeding


@pytest.mark.parametrize("name, mission", list(missions()))
def test_every_seed_is_collision_free_on_the_builtins(name, mission):
    cost = PathCost(name, mission=mission)
    routes = seed_routes(cost)
    assert routes.route_exists and routes.paths.shape[0] >= 4
    for path in routes.paths:
        ok, _ = dense_feasible(cost.scenario, path, spacing=0.25)
        assert ok
        assert np.allclose(path[0], cost.start) and np.allclose(path[-1], cost.goal)


def grid_connected(scenario, mission=0, cell=1.0, grow=0.0, below=None):
    """Independent route check: flood fill of a raster of the map without the collision discs
    (grown by ``grow``) of the cylinders that count at every altitude of the band (or, with
    ``below``, at that altitude: ``H + D + C > below``)."""
    b, D, C = scenario.bounds, scenario.drone.diameter, scenario.drone.safety_distance
    xs = np.arange(b.x[0] + cell / 2, b.x[1], cell)
    ys = np.arange(b.y[0] + cell / 2, b.y[1], cell)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    free = np.ones(gx.shape, dtype=bool)
    for c in scenario.cylinders:
        if c.height + D + C > (b.z[1] if below is None else below):
            free &= np.hypot(gx - c.center[0], gy - c.center[1]) > D + c.radius + grow
    labels, _ = ndimage.label(free)
    m = scenario.missions[mission]

    def label_at(p):
        i = min(int((p[0] - b.x[0]) / cell), xs.size - 1)
        j = min(int((p[1] - b.y[0]) / cell), ys.size - 1)
        return labels[i, j]

    a, g = label_at(m.start), label_at(m.goal)
    return a != 0 and a == g


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(random_scenarios())
def test_seeds_collision_free_where_a_route_exists(scenario):
    cost = PathCost(scenario, waypoints=10)
    routes = seed_routes(cost)
    D, C = scenario.drone.diameter, scenario.drone.safety_distance
    for p in (scenario.missions[0].start, scenario.missions[0].goal):
        boxed = [c for c in scenario.cylinders  # every segment from p collides at p itself
                 if math.hypot(p[0] - c.center[0], p[1] - c.center[1]) <= D + c.radius and c.height + D + C > p[2]]
        if boxed:
            assert not routes.route_exists and routes.paths.shape[0] == 0
            return
    low = min(scenario.missions[0].start[2], scenario.missions[0].goal[2])
    if grid_connected(scenario, grow=2.0, below=low):  # room to spare even at the lowest altitude: found
        assert routes.route_exists and routes.paths.shape[0] > 0
    if not grid_connected(scenario, grow=-2.0):  # closed even with the discs shrunk
        assert not routes.route_exists
    for path in routes.paths:
        assert dense_feasible(scenario, path, spacing=0.25)[0]


ONE_DISC = """
name = "one-disc"
[bounds]
x = [0, 1000]
y = [0, 1000]
z = [50, 250]
[[missions]]
start = [100, 500, 150]
goal = [900, 500, 150]
[[obstacles]]
center = [500, 520]
radius = 100
height = 400
{extra}
"""


def test_seeding_finds_both_sides_of_a_single_obstacle_and_the_shorter_first():
    # one disc above the straight line: passing below is shorter (hand geometry)
    s = parse_scenario(ONE_DISC.format(extra=""), source="one.toml")
    cost = PathCost(s)
    routes = seed_routes(cost)
    assert len(set(routes.classes)) == 2
    best = {c: min(r.length for r, k in zip(routes.routes, routes.classes) if k == c and r is not None)
            for c in set(routes.classes)}
    # The two taut routes: each is 2 tangents + an arc; the class passing below is shorter.
    lengths = sorted(best.values())
    assert lengths[0] < lengths[1]
    first = [r for r, k in zip(routes.routes, routes.classes) if k == 0 and r is not None][0]
    assert first.contacts[0][1] == 1  # the disc on the left: the route passes below it
    exact = shortest_route_length(cost.start[:2], cost.goal[:2], cost.cyl_xy, cost.r_in + (0.5 + 1e-3 * 101))
    assert lengths[0] == pytest.approx(exact, rel=1e-9)


def test_shortest_route_length_by_hand():
    # start and goal on a line through the centre of one disc of radius r at distance L/2 each:
    # the shortest route is tangent, arc, tangent: 2 sqrt((L/2)^2 - r^2) + r (pi - 2 acos(r / (L/2)))
    r, h = 100.0, 400.0
    exact = 2 * math.sqrt(h * h - r * r) + r * (math.pi - 2 * math.acos(r / h))
    got = shortest_route_length([100, 500], [900, 500], [[500, 500]], [r])
    assert got == pytest.approx(exact, rel=1e-12)
    assert shortest_route_length([0, 0], [10, 0], [[500, 500]], [r]) == pytest.approx(10.0)


def test_lower_bound_below_every_feasible_path_found():
    for name in ("static-1", "static-2", "static-3"):
        cost = PathCost(name)
        lb = cost_lower_bound(cost)
        r = swarmpath.plan(name, evaluations=800, seed=0)
        assert r.feasible and lb < r.cost.total
        # w1 x the straight line is weaker than the bound around the discs
        assert lb > cost.weights[0] * np.linalg.norm(cost.goal - cost.start)


# ------------------------------------------------------------------ refinement


@pytest.mark.parametrize("engine", ["own", "cma"])
def test_cma_refine_improves_a_shifted_sphere_and_stays_inside_the_box(engine):
    rows = []
    target = np.array([0.3, -0.2, 0.9, 0.95])

    def cost(X):
        rows.append(X.copy())
        return np.sum((X - target) ** 2, axis=1)

    lb, ub = np.full(4, -1.0), np.full(4, 1.0)
    x0 = np.zeros(4)
    r = cma_refine(cost, x0, lb, ub, 2000, np.random.default_rng(3), sigma=0.2, engine=engine)
    assert r.evaluations <= 2000 and r.evaluations == sum(len(x) for x in rows)  # x0 included
    assert np.all(np.concatenate(rows) >= lb) and np.all(np.concatenate(rows) <= ub)
    assert r.cost < 1e-6 and np.allclose(r.x, target, atol=1e-3)
    assert r.cost == float(cost(r.x[None])[0])


@pytest.mark.parametrize("engine", ["own", "cma"])
def test_cma_refine_never_worse_than_its_start(engine):
    cost = PathCost("static-3")
    routes = seed_routes(cost)
    X = routes.paths[:, 1:-1].reshape(routes.paths.shape[0], -1)
    F = cost(X)
    for i in np.argsort(F)[:3]:
        for budget in (1, 20, 300):
            r = cma_refine(cost, X[i], cost.lb, cost.ub, budget, np.random.default_rng(int(i)), f0=float(F[i]),
                           engine=engine)
            assert r.cost <= F[i] and r.evaluations <= budget
            assert float(cost(r.x[None])[0]) == r.cost


@pytest.mark.parametrize("budget", [50, 1000])
def test_auto_is_never_worse_than_its_best_seed(budget):
    for name in ("static-1", "static-2", "static-3"):
        cost = PathCost(name)
        planner = AutoPlanner(budget)
        routes = seed_routes(cost, classes=planner.classes)
        best_seed = float(np.min(cost(routes.paths[:budget, 1:-1].reshape(-1, 3 * cost.n))))
        r = planner.run(cost, np.random.default_rng(0))
        assert r.cost <= best_seed and r.evaluations <= budget
        assert all(refined <= seed for _, seed, refined in r.seeds)
        assert cost.breakdown(r.x).total == pytest.approx(r.cost, rel=1e-9)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(random_scenarios(), st.integers(1, 60), st.integers(1, 3))
def test_seeding_with_a_limit_gives_the_first_candidates_of_the_full_set(scenario, limit, classes):
    cost = PathCost(scenario, waypoints=8)
    full, cut = seed_routes(cost, classes=classes), seed_routes(cost, classes=classes, limit=limit)
    assert np.array_equal(cut.paths, full.paths[:limit]) and cut.labels == full.labels[:limit]
    assert np.array_equal(cut.classes, full.classes[:limit]) and cut.route_exists == full.route_exists


def test_seeding_limit_on_the_built_ins():
    for name in builtin_names():
        cost = PathCost(name)
        full = seed_routes(cost, classes=2)
        for limit in (1, 10, 40):
            cut = seed_routes(cost, classes=2, limit=limit)
            assert np.array_equal(cut.paths, full.paths[:limit]) and cut.labels == full.labels[:limit]


def test_auto_searches_one_class_below_100_evaluations_and_two_from_100():
    assert [AutoPlanner(e).classes for e in (1, 99, 100, 6000)] == [1, 1, 2, 2]
    assert AutoPlanner(40, classes=3).classes == 3
    cost = PathCost("static-2")
    for budget, k in ((40, 1), (400, 2)):
        a = AutoPlanner(budget).run(cost, np.random.default_rng(1))
        b = AutoPlanner(budget, classes=k).run(cost, np.random.default_rng(1))
        assert np.array_equal(a.x, b.x) and a.cost == b.cost
        assert len(set(seed_routes(cost, classes=k).classes)) == k < len(set(seed_routes(cost, classes=k + 2).classes))


def test_auto_same_seed_same_path_and_no_global_random_state():
    np.random.seed(12345)
    before = np.random.get_state()[1].copy()
    a = swarmpath.plan("static-3", evaluations=1500, seed=7)
    b = swarmpath.plan("static-3", evaluations=1500, seed=7)
    assert np.array_equal(a.waypoints, b.waypoints) and a.cost == b.cost
    assert np.array_equal(np.random.get_state()[1], before)  # CMA-ES drew from our Generator only
    c = swarmpath.plan("static-3", evaluations=1500, seed=8)
    assert not np.array_equal(a.waypoints, c.waypoints)




def test_auto_takes_the_slightly_longer_route_around_a_radar():
    # Without the radar the route below the disc is shorter (the disc sits 20 m above the
    # line); a radar on that route makes the route above it cheaper.
    plain = parse_scenario(ONE_DISC.format(extra=""), source="plain.toml")
    below = swarmpath.plan(plain, evaluations=400, seed=0)
    assert np.median(below.waypoints[1:-1, 1]) < 500  # passes below
    radar = "[[radars]]\ncenter = [500, 380, 150]\nr_min = 30\nr_max = 120\n"
    s = parse_scenario(ONE_DISC.format(extra=radar), source="radar.toml")
    r = swarmpath.plan(s, evaluations=1500, seed=0)
    assert r.feasible and np.median(r.waypoints[1:-1, 1]) > 500  # passes above
    cost = PathCost(s)
    assert cost.breakdown_of_path(below.waypoints).total > r.cost.total  # the short way costs more here
    assert r.path_length > below.path_length


WALLED = """
name = "walled-in"
[bounds]
x = [0, 1000]
y = [0, 1000]
z = [50, 250]
[[missions]]
start = [100, 500, 150]
goal = [700, 500, 150]
{ring}
"""


def walled_scenario():
    ring = "".join(
        f"[[no_fly_zones]]\ncenter = [{700 + 90 * math.cos(a):.3f}, {500 + 90 * math.sin(a):.3f}]\nradius = 45\n"
        for a in np.linspace(0, 2 * math.pi, 9)[:-1]
    )
    return WALLED.format(ring=ring)


def test_walled_in_goal_no_route_and_its_exit_status(tmp_path, capsys):
    s = parse_scenario(walled_scenario(), source="walled.toml")
    assert not route_exists(PathCost(s))
    r = swarmpath.plan(s, evaluations=200, seed=0)
    assert r.route_exists is False and not r.feasible
    f = tmp_path / "walled.toml"
    f.write_text(walled_scenario())
    out = tmp_path / "out"
    code = main(["plan", str(f), "--out", str(out), "--evaluations", "200", "--no-figure"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 4
    assert len(err) == 1 and "no route" in err[0]
    data = json.loads((out / "plan.json").read_text())
    assert data["feasible"] is False and data["route_exists"] is False


def test_opening_the_wall_gives_a_route():
    text = walled_scenario().replace("radius = 45", "radius = 30")  # gaps of 2 (90 sin(22.5)) - 62 = 7 m
    s = parse_scenario(text, source="open.toml")
    assert route_exists(PathCost(s))
    r = swarmpath.plan(s, evaluations=300, seed=0)
    assert r.route_exists is True


# ------------------------------------------------------------------ encodings and warm start


def test_spherical_decode_by_hand():
    cost = PathCost("static-1", waypoints=2)
    enc = get_encoding("spherical", cost)
    phi0 = math.atan2(700, 600)
    assert enc.phi0 == pytest.approx(phi0)
    Y = np.array([[100.0, 0.0, phi0, 50.0, math.pi / 6, phi0 + 0.1]])
    X = enc.decode(Y).reshape(2, 3)
    p1 = np.array([200 + 100 * math.cos(phi0), 100 + 100 * math.sin(phi0), 150])
    assert np.allclose(X[0], p1)
    p2 = p1 + 50 * np.array([math.cos(math.pi / 6) * math.cos(phi0 + 0.1),
                             math.cos(math.pi / 6) * math.sin(phi0 + 0.1), math.sin(math.pi / 6)])
    assert np.allclose(X[1], p2)
    # SPSO's form measures the azimuth from the y axis: the same numbers point elsewhere
    spso = get_encoding("spherical-spso", cost).decode(Y).reshape(2, 3)
    assert np.allclose(spso[0], [200 + 100 * math.sin(phi0), 100 + 100 * math.cos(phi0), 150])
    # its cone is rotated by 90 deg - 2 phi0 from the start -> goal direction (about -8.8 deg here)
    heading = math.atan2(spso[0][1] - 100, spso[0][0] - 200)
    assert math.degrees(heading - phi0) == pytest.approx(90 - 2 * math.degrees(phi0))


@pytest.mark.parametrize("name", ["spherical", "spherical-spso"])
def test_spherical_round_trip_and_clipping(name):
    cost = PathCost("static-3", waypoints=10)
    enc = get_encoding(name, cost)
    routes = seed_routes(cost)
    X = routes.paths[:, 1:-1].reshape(routes.paths.shape[0], -1)
    Y = enc.encode(X)
    assert np.all(Y >= enc.lb) and np.all(Y <= enc.ub)
    inside = np.all((Y > enc.lb + 1e-9) & (Y < enc.ub - 1e-9), axis=1)
    assert inside.any()
    assert np.allclose(enc.decode(Y[inside]), X[inside], atol=1e-9)
    # a step that would leave the box is clipped there, point by point
    far = np.tile([enc.ub[0], 0.0, enc.phi0], 10)[None]
    D = enc.decode(far).reshape(10, 3)
    assert np.all(D >= cost.lb[:3] - 1e-12) and np.all(D <= cost.ub[:3] + 1e-12)


@pytest.mark.parametrize("algorithm", available())
@pytest.mark.parametrize("mode", ["spherical", "spherical-spso", "warm"])
def test_every_evaluated_row_inside_the_bounds(algorithm, mode):
    cost = PathCost("static-2", waypoints=6)
    enc = get_encoding("cartesian" if mode == "warm" else mode, cost)
    rows = []

    def recording(Y):
        rows.append(np.array(Y))
        return enc(Y)

    initial = None
    if mode == "warm":
        from swarmpath.planner import route_seeds

        initial, _ = route_seeds(cost, 10)
        assert initial.shape[0] >= 2
    opt = get_optimizer(algorithm, population=12, iterations=15)
    res = opt.minimize(recording, enc.lb, enc.ub, np.random.default_rng(1), initial=initial)
    Y = np.concatenate(rows)
    assert np.all(Y >= enc.lb) and np.all(Y <= enc.ub)
    X = enc.decode(Y).reshape(-1, 3)
    assert np.all(X >= cost.lb[:3]) and np.all(X <= cost.ub[:3])
    if mode == "warm":
        # the seeds are evaluated first (row block 0) and the result is at least as good as they are
        seed_cost = float(np.min(cost(initial)))
        assert res.cost <= seed_cost
        if algorithm != "ipsoboa":  # its 2N candidates: seeds replace the first Tent rows
            assert np.array_equal(rows[0][: initial.shape[0]], initial)


def test_warm_start_plan_records_its_settings_and_beats_cold():
    cold = swarmpath.plan("static-3", algorithm="ipsoboa", seed=0, population=20, iterations=30)
    warm = swarmpath.plan("static-3", algorithm="ipsoboa", seed=0, population=20, iterations=30, warm_start=True)
    assert warm.params["warm_start"] is True and "warm_start" not in cold.params
    assert warm.cost.total < cold.cost.total
    assert warm.evaluations > cold.evaluations  # the seed scoring is counted
    sph = swarmpath.plan("static-3", algorithm="pso", seed=0, population=20, iterations=30, encoding="spherical")
    assert sph.params["encoding"] == "spherical"


def test_bad_combinations_are_one_line_errors(tmp_path, capsys):
    cases = [
        (["-a", "pso", "--evaluations", "10"], "evaluations"),  # fewer than the initial population's 30
        (["--warm-start"], "--warm-start"),
        (["--evaluations", "0"], "--evaluations"),
    ]
    for args, expected in cases:
        out = tmp_path / "o"
        try:
            code = main(["plan", "static-1", "--out", str(out), *args])
        except SystemExit as exc:
            code = exc.code
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and expected in err[0]
        assert not out.exists()
    with pytest.raises(ValueError, match="evaluations"):
        swarmpath.plan("static-1", algorithm="pso", evaluations=10)
    # a budget that covers the initial population is honoured exactly by every algorithm
    for algorithm in ("pso", "spso"):
        r = swarmpath.plan("static-1", algorithm=algorithm, population=20, evaluations=100, seed=0)
        assert r.evaluations <= 100 and r.params["evaluations"] == 100
    with pytest.raises(ValueError, match="unknown encoding"):
        swarmpath.plan("static-1", encoding="polar")


# ------------------------------------------------------------------ campaigns


def test_bench_runs_auto_beside_the_paper_algorithms(tmp_path, capsys):
    from swarmpath.bench.storage import read_runs

    out = tmp_path / "r"
    code = main(["bench", "--scenarios", "static-1", "--algorithms", "auto,pso", "--runs", "2", "--population", "6",
                 "--iterations", "3", "--evaluations", "150", "--out", str(out), "--workers", "1", "--no-figures"])
    assert code == 0
    rows = read_runs(out)
    auto = [r for r in rows if r["algorithm"] == "auto"]
    assert len(auto) == 2 and all(r["status"] == "ok" and 0 < r["evaluations"] <= 150 for r in auto)
    cost = PathCost("static-1")
    for r in rows:  # every stored cost is its stored path's cost
        assert cost.breakdown_of_path(np.array(r["waypoints"])).total == pytest.approx(r["cost_total"], rel=1e-9)
    assert auto[0]["settings"]["evaluations"] == 150 and "encoding" not in auto[0]["settings"]
    assert "auto: 150 evaluations" in (out / "summary.md").read_text()
    # the paper's protocol keeps its settings (and so its hash): no new keys
    out2 = tmp_path / "p"
    assert main(["bench", "--scenarios", "static-1", "--algorithms", "pso", "--runs", "1", "--population", "6",
                 "--iterations", "3", "--out", str(out2), "--workers", "1", "--no-figures"]) == 0
    assert set(read_runs(out2)[0]["settings"]) == {"runner", "population", "iterations", "waypoints", "seed"}
    capsys.readouterr()
    assert main(["bench", "--scenarios", "static-1", "--algorithms", "pso", "--evaluations", "100",
                 "--out", str(tmp_path / "x")]) == 2
    assert "--evaluations" in capsys.readouterr().err


def test_dynamic_campaigns_take_auto_as_the_global_planner():
    from swarmpath.dynamic.bench import parse_combo

    assert parse_combo("auto-idwa") == ("auto", "idwa", "sentence")
    assert parse_combo("auto-dwa") == ("auto", "dwa", None)
    assert parse_combo("auto-idwa-formula") == ("auto", "idwa", "formula")
    with pytest.raises(ValueError, match="unknown dynamic combination"):
        parse_combo("gwo-idwa")
