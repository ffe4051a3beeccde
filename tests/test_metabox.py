"""MetaBox's UAV set (docs/metabox.md): the generator, the cost, the encoding, the scenarios, a
user's Model56.pkl, the suite and MetaBox's baselines.

The expected numbers were taken by running MetaBox's own code (MetaEvo/MetaBox v2, the files of
PyPI metaevobox 2.0.2: ``src/environment/problem/SOO/UAV/utils.py`` and ``uav_numpy.py``) on the
same inputs; MetaBox itself is not needed here.
"""

from __future__ import annotations

import hashlib
import json
import pickle

import numpy as np
import pytest

from swarmpath.cli import main
from swarmpath.metabox import generator
from swarmpath.metabox.generator import COUNT, draw_instances, generate_terrain, instance_draws

# (x_start, y_start, x_goal, y_goal) of instances 0..55, as MetaBox's custom mode draws them
STARTS_GOALS = [
    (39, 112, 855, 812), (91, 96, 847, 818), (30, 52, 855, 735), (133, 152, 794, 864), (132, 30, 777, 855),
    (27, 84, 737, 823), (136, 31, 848, 880), (110, 34, 856, 858), (22, 23, 786, 873), (124, 149, 837, 763),
    (27, 78, 790, 738), (45, 85, 824, 850), (75, 134, 870, 775), (158, 135, 839, 820), (95, 148, 837, 821),
    (163, 127, 842, 733), (69, 54, 783, 733), (23, 91, 864, 881), (88, 57, 776, 865), (162, 93, 838, 741),
    (78, 126, 871, 801), (94, 38, 809, 773), (114, 125, 734, 766), (117, 35, 843, 851), (150, 52, 806, 773),
    (51, 76, 798, 839), (37, 108, 747, 763), (102, 68, 796, 861), (27, 31, 875, 860), (79, 55, 863, 821),
    (40, 139, 756, 740), (27, 69, 830, 775), (77, 67, 864, 778), (50, 42, 733, 835), (134, 38, 733, 778),
    (44, 54, 804, 811), (34, 21, 738, 856), (21, 35, 793, 811), (58, 149, 757, 822), (29, 39, 786, 785),
    (113, 90, 739, 786), (132, 116, 867, 735), (79, 59, 878, 846), (90, 36, 828, 876), (40, 39, 811, 746),
    (19, 33, 770, 841), (157, 21, 832, 840), (54, 160, 824, 817), (38, 35, 762, 824), (98, 70, 859, 846),
    (109, 115, 771, 871), (122, 83, 792, 745), (80, 159, 760, 748), (46, 149, 840, 806), (161, 30, 730, 742),
    (30, 61, 834, 778),
]

# MetaBox's threats (x, y, height, R) of instance 0
THREATS_0 = [
    [603.0, 197.0, 83.0, 86.0], [117.0, 529.0, -5.0, 72.0], [178.0, 636.0, 27.0, 78.0], [436.0, 424.0, 170.0, 63.0],
    [95.0, 310.0, 4.0, 80.0], [637.0, 223.0, 131.0, 72.0], [242.0, 87.0, 69.0, 62.0], [337.0, 442.0, 28.0, 80.0],
    [671.0, 145.0, 207.0, 64.0], [670.0, 267.0, 156.0, 85.0], [399.0, 504.0, 103.0, 68.0], [136.0, 144.0, 25.0, 83.0],
    [398.0, 247.0, 96.0, 87.0], [371.0, 792.0, 158.0, 76.0], [362.0, 822.0, 121.0, 80.0],
]


def sha(a) -> str:
    return hashlib.sha256(np.ascontiguousarray(a, dtype=float).tobytes()).hexdigest()


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty cache folder and no Model56.pkl."""
    monkeypatch.setenv("SWARMPATH_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("SWARMPATH_METABOX_MODELS", raising=False)
    from swarmpath.metabox import scenarios

    scenarios._load_cached.cache_clear()
    yield tmp_path / "cache" / "metabox-uav"
    scenarios._load_cached.cache_clear()


# --------------------------------------------------------------------------- the generator


@pytest.mark.parametrize("seed, levels, size, digest, corner, inner, last", [
    (11, 6, 50, "e40f513fbc931404541d8d26fb8722166a33cc738562cf9a860621f7508f1724",
     345.3625650430014, 767.2606328340524, 57.11422231237006),
    (12, 3, 40, "eb09857de2a9d79edc50b82cd440c7dd8e1f5f67422f221e0f751bad214d3275",
     486.5094943456672, 287.458008943644, 574.8707986724958),
])
def test_terrain_is_metaboxs_to_the_bit(seed, levels, size, digest, corner, inner, last):
    # MetaBox's generate_terrain(levels, size, 130, 120.0, 300.0, RandomState(seed))
    draws = generator._draw_terrain(np.random.RandomState(seed), 120.0, 300.0, levels=levels)
    H = generate_terrain(draws, size=size)
    assert H[0, 0] == corner and H[size // 2, size // 3] == inner and H[-1, -1] == last
    assert sha(H) == digest


def test_the_stream_is_metaboxs():
    insts = draw_instances()
    assert len(insts) == COUNT
    got = [tuple(int(v) for v in (i.start[0], i.start[1], i.goal[0], i.goal[1])) for i in insts]
    assert got == STARTS_GOALS
    assert all(i.start[2] == i.goal[2] == 150.0 for i in insts)
    t = insts[0].threats()
    assert np.array_equal(t[:, [0, 1, 3]], np.asarray(THREATS_0)[:, [0, 1, 3]])
    assert [i.radius.size for i in insts] == [15] * 28 + [30] * 28


def test_instance_invariants():
    for inst in draw_instances():
        R, c = inst.radius, inst.center
        assert np.all((R >= 60) & (R <= 90) & (R == np.round(R)))
        assert np.all((c[:, 0] >= R) & (c[:, 0] <= R + 630) & (c[:, 1] >= R) & (c[:, 1] <= R + 810))
        xs, ys, _ = inst.start
        xe, ye, _ = inst.goal
        assert 18 <= xs <= 171 and 18 <= ys <= 171 and 729 <= xe <= 882 and 729 <= ye <= 882
        assert np.all(np.hypot(c[:, 0] - xs, c[:, 1] - ys) > R + 11.0)  # MetaBox checks the start only
        assert inst.terrain.seed_points in (1, 2, 3, 4)
        assert [lv[0].size for lv in inst.terrain.levels] == [3 * inst.terrain.seed_points * 4 ** k for k in range(8)]
    inside = [inst.index for inst in draw_instances()
              if np.any(np.hypot(*(inst.center - np.asarray(inst.goal[:2])).T) <= inst.radius + 1.0)]
    assert inside == [33, 36]
    with pytest.raises(IndexError):
        instance_draws(56)


@pytest.mark.slow
def test_a_full_terrain_is_metaboxs(cache):
    from swarmpath.metabox.scenarios import TERRAIN_SHA256, terrain_file

    path = terrain_file(1)  # in a child process with one BLAS thread
    H = np.load(path)
    assert H.shape == (900, 900)
    assert sha(H) == TERRAIN_SHA256[1]
    assert [float(v) for v in H.flat[[0, -1]]] == MAP_1_CORNERS
    # MetaBox's threat heights (no term uses them) read the map one cell off, at the centre as 0-based indices
    assert instance_draws(1).threat_heights(H).tolist() == THREAT_HEIGHTS_1


MAP_1_CORNERS = [418.5846738325015, 672.9798157152632]  # H[0, 0] and H[899, 899] of instance 1
THREAT_HEIGHTS_1 = [545.0, 384.0, 387.0, 302.0, 453.0, 444.0, 293.0, 509.0, 320.0, 533.0, 559.0, 480.0, 547.0, 580.0,
                    394.0]


# --------------------------------------------------------------------------- a model of MetaBox's structure


def synthetic_model(seed=7, size=120):
    """A small model dict with MetaBox's structure: a rough map with a ridge, four threats."""
    rs = np.random.RandomState(seed)
    X, Y = np.meshgrid(np.arange(1, size + 1), np.arange(1, size + 1))
    H = 60.0 * np.sin(X / 17.0) * np.cos(Y / 23.0) + 30.0 * rs.rand(size, size) - 20.0
    H[:, 60:63] += 240.0
    threats = np.array([[40.0, 20.0, 0.0, 6.0], [75.0, 95.0, 0.0, 8.0], [96.0, 60.0, 0.0, 5.0],
                        [20.0, 70.0, 0.0, 7.0]])
    return {"drone_size": 1.0, "danger_dist": 10.0, "threats": threats,
            "start": np.array([8.0, 10.0, 150.0])[:, None], "end": np.array([110.0, 104.0, 150.0])[:, None],
            "xmin": 1.0, "xmax": float(size), "ymin": 1.0, "ymax": float(size), "zmin": 100.0, "zmax": 200.0,
            "MAPSIZE_X": float(size), "MAPSIZE_Y": float(size), "X": X.astype(float), "Y": Y.astype(float), "H": H}


def vectors(lb, ub):
    rs = np.random.RandomState(8)
    Y = lb + rs.rand(16, 30) * (ub - lb)
    Y[:, 0::3] *= 0.55
    return Y


# MetaBox's Terrain(model, 1).func(vectors(lb, ub)) with model['n'] = 10, model['J_pen'] = 1e4
SYNTHETIC_COSTS = [
    4941.847932448733, 11807.761425079356, 2329.105065212306, 2245.0806139135457, 12601.63469965155,
    12534.637948728849, 12722.344091819232, 6571.759732236637, 12528.969160307322, 2627.879176255411,
    2794.13508801671, 2931.7065582840096, 41823.88747779309, 2149.6770175847078, 2414.1600700972685,
    22706.365594884817,
]


@pytest.fixture
def models(cache, tmp_path, monkeypatch):
    path = tmp_path / "Model56.pkl"
    with open(path, "wb") as f:
        pickle.dump([synthetic_model(), synthetic_model(seed=9)], f)
    monkeypatch.setenv("SWARMPATH_METABOX_MODELS", str(path))
    return path


def test_cost_and_encoding_are_metaboxs_to_the_bit(models):
    from swarmpath.cost import PathCost
    from swarmpath.encoding import get_encoding

    cost = PathCost("metabox-uav-standard-0")
    assert cost.model == "metabox" and cost.n == 10
    enc = get_encoding("spherical-metabox", cost)
    # MetaBox's bounds: r in [0, 2 |end - start| / 10], psi within 45 deg, phi within 45 deg of atan2(dy, dx)
    assert np.array_equal(enc.lb[:3], [0.0, -np.pi / 4, np.arctan2(94.0, 102.0) - np.pi / 4])
    assert enc.ub[0] == 2 * np.linalg.norm([102.0, 94.0, 0.0]) / 10
    Y = vectors(enc.lb, enc.ub)
    assert enc(Y).tolist() == SYNTHETIC_COSTS
    # the same path one at a time, and through the terms
    assert [float(enc(y[None])[0]) for y in Y] == SYNTHETIC_COSTS
    t = cost.terms(enc.decode(Y))
    assert t.total.tolist() == SYNTHETIC_COSTS
    # spherical-metabox decodes what spherical-spso decodes, up to the products' order
    spso = get_encoding("spherical-spso", cost)
    assert np.allclose(spso.decode(Y), enc.decode(Y), rtol=0, atol=1e-9)


def test_j5_as_written_and_corrected(models):
    from swarmpath.cost import PathCost
    from swarmpath.encoding import get_encoding
    from swarmpath.metabox.cost import SAMPLES, metabox_parts

    cost = PathCost("metabox-uav-standard-0")
    enc = get_encoding("spherical-metabox", cost)
    paths = cost.paths(enc.decode(vectors(enc.lb, enc.ub)))
    literal = metabox_parts(cost, paths)
    fixed = metabox_parts(cost, paths, corrected=True)
    H = cost.terrain.heights
    rows, cols = H.shape
    # independently: the samples of each leg against the bilinear ground where they are (corrected)
    # and one cell north-east of it (as written), nothing beyond the map's last node counting as clear
    t = np.linspace(0.0, 1.0, SAMPLES)
    for p, lit, cor, j5l, j5c in zip(paths, literal.buried, fixed.buried, literal.j5, fixed.j5):
        z_abs = p[:, 2] + H[np.round(p[:, 1]).astype(int) - 1, np.round(p[:, 0]).astype(int) - 1]
        a, b = p[:-1], p[1:]
        x = a[:, 0, None] + t * (b[:, 0] - a[:, 0])[:, None]
        y = a[:, 1, None] + t * (b[:, 1] - a[:, 1])[:, None]
        z = z_abs[:-1, None] + t * (z_abs[1:] - z_abs[:-1])[:, None]
        here = cost.terrain.height(x, y)
        ahead = cost.terrain.height(x + 1, y + 1)
        off = (x > cols - 1) | (y > rows - 1)
        assert cor == (not np.all(z > here))
        assert lit == (not np.all((z > ahead) & ~off))
        assert j5l == (1e4 if lit else 0.0) and j5c == (1e4 if cor else 0.0)
    assert np.any(literal.buried != fixed.buried)
    # the other terms do not depend on the reading
    for k in ("j1", "j2", "j3", "j4"):
        assert np.array_equal(getattr(literal, k), getattr(fixed, k))


def test_corrected_model_through_a_scenario(models, tmp_path):
    from swarmpath.cost import PathCost
    from swarmpath.scenario import load_scenario, parse_scenario

    s = load_scenario("metabox-uav-standard-0")
    text = s.to_toml().replace('model = "metabox"', 'model = "metabox-corrected"')
    corrected = parse_scenario(text)
    assert corrected.cost.model == "metabox-corrected" and corrected.cost.effective_weights.tolist() == [5, 1, 10, 1]
    a, b = PathCost(s), PathCost(corrected)
    X = np.random.default_rng(0).uniform(a.lb, a.ub, (50, a.dimension))
    ta, tb = a.terms(X), b.terms(X)
    assert np.array_equal(ta.length, tb.length) and np.array_equal(ta.threat, tb.threat)
    assert np.all(np.isin(ta.total - tb.total, [-1e4, 0.0, 1e4]))


def test_model_refusals_are_one_line(models, tmp_path, capsys):
    s = load_text("metabox-uav-standard-0")
    bad = tmp_path / "radar.toml"
    bad.write_text(s + "\n[[radars]]\ncenter = [50, 50, 150]\nr_min = 5\nr_max = 30\n", encoding="utf-8")
    assert main(["plan", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cost.model 'metabox' has no radar term (MetaBox's model, docs/model.md §9)" in err[0]


def load_text(name):
    from swarmpath.scenario import load_scenario

    return load_scenario(name).to_toml()


# --------------------------------------------------------------------------- scenarios and a user's pickle


def test_standard_scenarios_from_a_users_pickle(models, cache):
    from swarmpath.scenario import load_scenario

    s = load_scenario("metabox-uav-standard-1")
    assert s.name == "metabox-uav-standard-1" and s.cost.model == "metabox" and s.cost.infeasible_penalty == 1e4
    assert s.missions[0].start == (8.0, 10.0, 150.0) and s.missions[0].goal == (110.0, 104.0, 150.0)
    assert [(c.center, c.radius) for c in s.no_fly_zones] == [((40.0, 20.0), 6.0), ((75.0, 95.0), 8.0),
                                                              ((96.0, 60.0), 5.0), ((20.0, 70.0), 7.0)]
    assert all(c.height == float("inf") for c in s.no_fly_zones)
    assert np.array_equal(s.terrain.heights, synthetic_model(seed=9)["H"])
    assert (s.bounds.x, s.bounds.y, s.bounds.z) == ((1.0, 120.0), (1.0, 120.0), (100.0, 200.0))
    assert s.terrain.x0 == 1.0 and s.terrain.dx == 1.0 and s.altitude_reference == "ground"
    # written once to the cache, read from there afterwards
    assert len(list(cache.glob("standard-*/uav-*.npy"))) == 2


def test_plan_and_show_a_standard_instance(models, tmp_path, capsys):
    out = tmp_path / "plan"
    code = main(["plan", "metabox-uav-standard-0", "-a", "pso", "-E", "300", "--encoding", "spherical-metabox",
                 "--no-figure", "--out", str(out)])
    assert code in (0, 3)
    data = json.loads((out / "plan.json").read_text())
    assert data["evaluations"] == 300 and data["params"]["encoding"] == "spherical-metabox"
    capsys.readouterr()
    assert main(["scenarios", "show", "metabox-uav-standard-0"]) == 0
    shown = capsys.readouterr().out
    assert 'model = "metabox"' in shown and "uav-00.npy" in shown


@pytest.mark.parametrize("content, expected", [
    (b"not a pickle at all", "not a readable pickle"),
    (pickle.dumps(42), "expected a list of model dicts, got int"),
    (pickle.dumps([{"H": np.zeros((3, 3))}]), "missing threats, start, end"),
    (pickle.dumps([{**synthetic_model(), "H": np.zeros((10, 10))}]), "off the 10 x 10 map H"),
    (pickle.dumps([{**synthetic_model(), "threats": np.zeros((2, 3))}]), "threats: expected rows"),
    (pickle.dumps([{**synthetic_model(), "start": [1.0, 2.0]}]), "start: expected 3 finite numbers"),
])
def test_a_pickle_that_is_not_metaboxs_is_one_line(cache, tmp_path, monkeypatch, capsys, content, expected):
    path = tmp_path / "Model56.pkl"
    path.write_bytes(content)
    monkeypatch.setenv("SWARMPATH_METABOX_MODELS", str(path))
    assert main(["plan", "metabox-uav-standard-0", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0] and "Model56.pkl" in err[0]
    assert not (tmp_path / "o").exists()


class Sneaky:
    def __reduce__(self):
        import os

        return (os.getcwd, ())


def test_a_pickle_that_would_run_code_is_refused(cache, tmp_path, monkeypatch, capsys):
    path = tmp_path / "Model56.pkl"
    path.write_bytes(pickle.dumps([{"H": Sneaky()}]))
    monkeypatch.setenv("SWARMPATH_METABOX_MODELS", str(path))
    assert main(["plan", "metabox-uav-standard-0", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not MetaBox's UAV models: it pickles posix.getcwd" in err[0]


@pytest.mark.parametrize("name, expected", [
    ("metabox-uav-56", "MetaBox's UAV set has 56 instances: metabox-uav-0 .. metabox-uav-55"),
    ("metabox-uav-x", "not one of MetaBox's UAV instances"),
    ("metabox-uav-standard-0", "set SWARMPATH_METABOX_MODELS=FILE"),
    ("metabox-uav-33", "missions[0].goal: inside no_fly_zones[6]"),
    ("metabox-uav-36", "missions[0].goal: inside no_fly_zones[11]"),
])
def test_bad_instances_are_one_line_and_compute_no_map(cache, tmp_path, capsys, name, expected):
    assert main(["plan", name, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0], err
    assert not cache.exists() or not list(cache.rglob("*.npy"))


def test_standard_index_out_of_range(models, tmp_path, capsys):
    assert main(["plan", "metabox-uav-standard-2", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "has 2 instances: metabox-uav-standard-0 .. metabox-uav-standard-1" in err[0]


def test_custom_scenario_from_a_cached_map(cache):
    # a map already in the cache is used as it is (here a flat stand-in: nothing computed)
    from swarmpath.metabox.scenarios import plannable
    from swarmpath.scenario import load_scenario

    cache.mkdir(parents=True)
    np.save(cache / "uav-05.npy", np.zeros((900, 900)))
    s = load_scenario("metabox-uav-5")
    inst = instance_draws(5)
    assert s.missions[0].start == inst.start and s.missions[0].goal == inst.goal
    assert len(s.no_fly_zones) == 15 and s.cost.model == "metabox"
    assert (s.bounds.x, s.bounds.y, s.bounds.z) == ((1.0, 900.0), (1.0, 900.0), (100.0, 200.0))
    assert s.terrain.ground_clearance == 0.0
    assert plannable() == [i for i in range(56) if i not in (33, 36)]


# --------------------------------------------------------------------------- the suite and the baselines


@pytest.mark.parametrize("name", ["metabox-de", "metabox-pso", "metabox-cmaes"])
def test_baselines_spend_the_budget(name):
    from swarmpath.metabox.baselines import run_baseline

    calls = []

    def sphere(X):
        calls.append(len(X))
        return np.sum((X - 0.3) ** 2, axis=1)

    lb, ub = np.full(6, -1.0), np.full(6, 1.0)
    res = run_baseline(name, sphere, lb, ub, np.random.default_rng(0), budget=600)
    assert res.evaluations == sum(calls) == 600
    assert res.cost <= np.min(res.curve) + 1e-12 and np.all(np.diff(res.curve) <= 0)
    assert np.all(res.x >= lb) and np.all(res.x <= ub) and res.cost < 0.5
    again = run_baseline(name, sphere, lb, ub, np.random.default_rng(0), budget=600)
    assert again.cost == res.cost


def test_suite_campaign(models, tmp_path, capsys):
    out = tmp_path / "suite"
    code = main(["bench", "--suite", "metabox-uav-standard", "--algorithms", "pso,auto,metabox-cmaes",
                 "--evaluations", "200", "--runs", "1", "--workers", "1", "--out", str(out)])
    assert code == 0
    from swarmpath.bench.storage import read_runs
    from swarmpath.metabox.bench import METABOX_TABLE

    rows = read_runs(out, METABOX_TABLE)
    assert {(r["scenario"], r["algorithm"]) for r in rows} == {
        (f"metabox-uav-standard-{i}", a) for i in (0, 1) for a in ("pso", "auto", "metabox-cmaes")}
    assert all(r["status"] == "ok" and r["evaluations"] == 200 for r in rows)
    assert all(r["settings"]["evaluations"] == 200 and r["settings"]["encoding"] == "spherical-metabox" for r in rows)
    assert all(r["representable"] for r in rows if r["algorithm"] != "auto")
    summary = (out / "summary.md").read_text()
    assert "| pso | 2 | 2 |" in summary and "| metabox-cmaes | 2 | 2 |" in summary
    assert (out / "instances.csv").read_text().splitlines()[0] == "scenario,pso,auto,metabox-cmaes"
    # benchmarks/metabox.py's tables from the stored runs
    import importlib.util
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "benchmarks" / "metabox.py"
    spec = importlib.util.spec_from_file_location("bench_metabox", script)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    capsys.readouterr()
    assert mod.main(["--out", str(out), "--tables-only"]) == 0
    text = capsys.readouterr().out
    assert "### Every instance (2 instances)" in text and "| metabox-cmaes |" in text
    assert "mean cost (metabox-corrected)" in text


def test_suite_refusals(models, tmp_path, capsys, monkeypatch):
    for args, expected in [
        (["--dynamic"], "--suite: a static campaign"),
        (["--warm-start"], "--warm-start and --decision-frame do not apply"),
        (["--algorithms", "nope"], "unknown algorithm"),
    ]:
        assert main(["bench", "--suite", "metabox-uav-standard", *args, "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and expected in err[0], err
    monkeypatch.delenv("SWARMPATH_METABOX_MODELS")
    assert main(["bench", "--suite", "metabox-uav-standard", "--out", str(tmp_path / "o")]) == 2
    assert "set SWARMPATH_METABOX_MODELS=FILE" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
