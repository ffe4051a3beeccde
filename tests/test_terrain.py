"""Terrain (docs/model.md §7) and SPSO's cost model (§6): numbers worked out by hand.

* bilinear heights on a 3 x 3 made-up map;
* a segment through a made-up hill: the hand-computed shortfall, and feasible once raised;
* the compiled kernel agrees with the numpy reference over terrain (random populations);
* SPSO's cost on a hand-worked path, term by term: MATLAB's rounding in the nearest-cell
  lookup, the skipped zero-length projections, the 45-degree thresholds, the infinite
  cases becoming infeasible;
* a geo-referenced GeoTIFF returns the height of a known cell at its latitude/longitude;
* bad input: one line, exit status 2, nothing written.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from swarmpath.cost import VIOLATION_WEIGHT, PathCost, kernel_available
from swarmpath.scenario import ScenarioError, load_scenario, parse_scenario
from swarmpath.terrain import Terrain, bilinear, round_half_away

requires_c = pytest.mark.skipif(not kernel_available(), reason="the C extension swarmpath._ckernel was not built")


def npy_scenario(tmp_path, grid, extra="", bounds=((0, 20), (0, 20), (0, 100)), start=(0, 10, 45),
                 goal=(20, 10, 45), terrain="", cost="", cell=1.0, origin=(0.0, 0.0)):
    np.save(tmp_path / "map.npy", np.asarray(grid, dtype=float))
    (bx, by, bz) = bounds
    text = f"""
name = "t"
[bounds]
x = {list(bx)}
y = {list(by)}
z = {list(bz)}
[[missions]]
start = {list(start)}
goal = {list(goal)}
{extra}
[terrain]
file = "map.npy"
cell_size = {cell}
origin = {list(origin)}
{terrain}
[cost]
{cost}
"""
    f = tmp_path / "t.toml"
    f.write_text(text)
    return load_scenario(f)


# --------------------------------------------------------------------------- bilinear


def test_bilinear_heights_hand_values():
    grid = np.array([[0.0, 10.0, 20.0],
                     [30.0, 40.0, 80.0],
                     [60.0, 70.0, 100.0]])  # row i at y = 5 + 2 i, column j at x = 1 + 2 j
    t = Terrain(file="m", path="m", heights=grid, x0=1.0, y0=5.0, dx=2.0, dy=2.0)
    # a node itself
    assert t.height(3.0, 7.0) == 40.0
    # halfway along x between (1,5)=0 and (3,5)=10
    assert t.height(2.0, 5.0) == 5.0
    # the centre of the upper-right cell: mean of 40, 80, 70, 100
    assert t.height(4.0, 8.0) == pytest.approx((40 + 80 + 70 + 100) / 4)
    # a quarter into the lower-left cell: (1-.25)(1-.75)*0 + .25(1-.75)*10 + (1-.25).75*30 + .25*.75*40
    assert t.height(1.5, 6.5) == pytest.approx(0.25 * 0.25 * 10 + 0.75 * 0.75 * 30 + 0.25 * 0.75 * 40)
    # the far corner, and beyond it (clamped to the edge)
    assert t.height(5.0, 9.0) == 100.0 and t.height(50.0, 90.0) == 100.0
    # nearest node with MATLAB's rounding: index (x - 1)/2 = 0.5 rounds to 1 (numpy's round gives 0)
    assert t.nearest(2.0, 5.0) == 10.0
    assert float(round_half_away(2.5)) == 3.0 and float(round_half_away(-2.5)) == -3.0 and np.round(2.5) == 2.0
    assert bilinear(grid, 1.0, 5.0, 2.0, 2.0, np.array([2.0, 3.0]), np.array([5.0, 7.0])).tolist() == [5.0, 40.0]


# --------------------------------------------------------------------------- ground clearance


def hill(height=50.0, size=21, at=10):
    grid = np.zeros((size, size))
    grid[at, at] = height  # one raised node: a bilinear tent of base 2 m x 2 m
    return grid


@pytest.mark.parametrize("backend", ["numpy", pytest.param("c", marks=requires_c)])
def test_segment_through_a_hill_is_infeasible_by_the_hand_shortfall(tmp_path, backend):
    s = npy_scenario(tmp_path, hill(), terrain='altitude_reference = "origin"')
    cost = PathCost(s, waypoints=1, backend=backend)
    assert cost.terrain.sample_step == 0.5 and cost.ground_need == 11.0  # D + ground clearance (C)
    # start (0,10,45) -> (5,10,45) -> goal (20,10,45): the second segment's samples every 0.5 m
    # include x = 10, the hill's top (50 m): 45 - 50 = -5 m above the ground, 11 needed.
    t = cost.fast_terms(np.array([[5.0, 10.0, 45.0]]))
    assert not t.feasible[0]
    assert t.violation[0] == pytest.approx(16.0)
    finite = (10 * 20.0 + 1 * 3 * 5.0) / 34  # length 20, F3 = 3 points x |45 - 50|
    assert t.total[0] == pytest.approx(1e4 + finite + VIOLATION_WEIGHT * 16.0)
    # raised so the top is cleared by exactly D + C = 11 m: feasible, no violation
    path = np.array([[0.0, 10.0, 61.0], [5.0, 10.0, 61.0], [20.0, 10.0, 61.0]])
    raised = cost.terms_of_paths(path[None])
    assert raised.feasible[0] and raised.violation[0] == 0.0
    assert raised.min_ground[0] == pytest.approx(11.0)
    # and a little lower fails by the hand difference
    low = cost.terms_of_paths((path - [0, 0, 0.25])[None])
    assert not low.feasible[0] and low.violation[0] == pytest.approx(0.25)


def test_ground_reference_lifts_the_path_over_the_terrain(tmp_path):
    # a ramp: ground = 2 x (metres east); z above the ground; the band is above the ground
    grid = np.tile(2.0 * np.arange(21.0), (21, 1))
    s = npy_scenario(tmp_path, grid, bounds=((0, 20), (0, 20), (0, 100)), start=(0, 10, 50), goal=(20, 10, 50))
    cost = PathCost(s, waypoints=1)
    x = np.array([[10.0, 10.0, 50.0]])
    t = cost.terms(x)
    # ENU: (0,10,50) -> (10,10,70) -> (20,10,90): two legs of sqrt(10^2 + 20^2)
    assert t.length[0] == pytest.approx(2 * math.hypot(10, 20))
    assert t.altitude[0] == pytest.approx(0.0)  # every point at mid-band above the ground
    assert t.feasible[0] and t.min_ground[0] == pytest.approx(50.0)
    enu = cost.to_enu(cost.path(x[0]))
    assert enu[:, 2].tolist() == pytest.approx([50.0, 70.0, 90.0])
    assert cost.from_enu(enu) == pytest.approx(cost.path(x[0]))


@requires_c
@pytest.mark.parametrize("name", ["static-2-terrain", "spso-paper"])
def test_compiled_kernel_equals_numpy_over_terrain(name):
    if name == "spso-paper":  # SPSO's map with the paper's cost model (z above ground, 1 m cells)
        from swarmpath.scenario import _BUILTIN_DIR, builtin_text

        text = builtin_text("spso").replace('model = "spso"', 'model = "paper"').replace("weights = [5, 1, 10, 1]", "")
        scenario = parse_scenario(text, base=_BUILTIN_DIR)
    else:
        scenario = load_scenario(name)
    import dataclasses

    rng = np.random.default_rng(7)
    for reference in ("ground", "origin"):
        s = scenario
        if reference == "origin":  # z in ENU: a band from below the lowest ground to above the highest
            lo, hi = float(s.terrain.heights.min()) - 50, float(s.terrain.heights.max()) + 100
            m = s.missions[0]
            s = dataclasses.replace(
                s, terrain=dataclasses.replace(s.terrain, altitude_reference="origin"), obstacles=(),
                no_fly_zones=(), bounds=dataclasses.replace(s.bounds, z=(lo, hi)),
                missions=(dataclasses.replace(m, start=(*m.start[:2], hi - 1), goal=(*m.goal[:2], hi - 1)),),
            ).replace()  # validated
        numpy_cost, c_cost = PathCost(s, backend="numpy"), PathCost(s, backend="c")
        X = numpy_cost.lb + rng.random((150, numpy_cost.dimension)) * (numpy_cost.ub - numpy_cost.lb)
        if reference == "origin":  # half of them high above the terrain, the others through it
            X[:75, 2::3] = hi - 1 - 30 * rng.random((75, numpy_cost.n))
        ref, fast = numpy_cost.terms(X), c_cost.fast_terms(X)
        if reference == "origin":
            assert 0 < ref.feasible.sum() < X.shape[0] and (ref.violation > 0).sum() >= 75
        np.testing.assert_array_equal(ref.feasible, fast.feasible)
        for term in ("total", "length", "threat", "altitude", "smoothness", "violation", "min_clearance", "min_ground"):
            np.testing.assert_allclose(getattr(fast, term), getattr(ref, term), rtol=1e-12, atol=1e-9, err_msg=term)
        # what optimizers call (the pyramid skips clear samples) gives the same totals
        np.testing.assert_allclose(c_cost(X), ref.total, rtol=1e-12)


# --------------------------------------------------------------------------- SPSO's cost


def spso_hand_scenario(tmp_path, extra=""):
    # H = 10 i + j at node (i, j), nodes at x = 1 + j, y = 1 + i (SPSO's layout)
    grid = 10.0 * np.arange(20.0)[:, None] + np.arange(20.0)[None, :]
    return npy_scenario(tmp_path, grid, bounds=((1, 20), (1, 20), (100, 200)), start=(2, 2, 150),
                        goal=(10, 10, 110), origin=(1.0, 1.0), cost='model = "spso"\ninfeasible_penalty = 1e5',
                        extra=extra)


def atan2d(y, x):
    return math.degrees(math.atan2(y, x))


def test_spso_cost_on_a_hand_worked_path(tmp_path):
    cost = PathCost(spso_hand_scenario(tmp_path), waypoints=3)
    # A (2,2,150) -> B (6,2,110) -> B' (6,2,190), straight above B -> C (6.5,6,150) -> D (10,10,110)
    pts = np.array([[2, 2, 150], [6, 2, 110], [6, 2, 190], [6.5, 6, 150], [10, 10, 110]], dtype=float)
    # ground H(round(y), round(x)), 1-based: H = 10 (round(y) - 1) + (round(x) - 1); round(6.5) = 7
    H = [10 * 1 + 1, 10 * 1 + 5, 10 * 1 + 5, 10 * 5 + 6, 10 * 9 + 9]
    za = [p[2] + h for p, h in zip(pts, H)]  # 161, 125, 205, 206, 209
    assert za == [161, 125, 205, 206, 209]
    t = cost.terms_of_paths(pts[None])
    j1 = (math.dist((2, 2, 161), (6, 2, 125)) + math.dist((6, 2, 125), (6, 2, 205))
          + math.dist((6, 2, 205), (6.5, 6, 206)) + math.dist((6.5, 6, 206), (10, 10, 209)))
    assert t.length[0] == pytest.approx(j1)
    # J3 over the three free nodes: |110 - 150| + |190 - 150| + |150 - 150|; start and goal left out
    assert t.altitude[0] == pytest.approx(80.0)
    # J4: AB = (4, 0), BB' = (0, 0) skipped, B'C = (0.5, 4), CD = (3.5, 4)
    ab, bc, cd = (4.0, 0.0), (0.5, 4.0), (3.5, 4.0)

    def turn(u, v):
        return atan2d(abs(u[0] * v[1] - u[1] * v[0]), u[0] * v[0] + u[1] * v[1])

    j4 = 0.0
    # i = 1: segment AB, and for segment 2 (zero) the next non-zero one, B'C
    c1, c2 = atan2d(125 - 161, 4.0), atan2d(205 - 125, math.hypot(*bc))
    assert turn(ab, bc) > 45 and abs(c2 - c1) > 45
    j4 += turn(ab, bc) + abs(c2 - c1)
    # i = 2: segment 2 is zero: the nearest earlier non-zero one, AB; its rise is its own (80 m)
    c1, c2 = atan2d(205 - 125, 4.0), atan2d(206 - 205, math.hypot(*bc))
    assert abs(c2 - c1) > 45
    j4 += turn(ab, bc) + abs(c2 - c1)
    # i = 3: B'C then CD: a turn below 45 and a climb change below 45 add nothing
    c1, c2 = atan2d(206 - 205, math.hypot(*bc)), atan2d(209 - 206, math.hypot(*cd))
    assert turn(bc, cd) < 45 and abs(c2 - c1) < 45
    assert t.smoothness[0] == pytest.approx(j4)
    assert t.threat[0] == 0.0 and t.feasible[0]
    assert t.total[0] == pytest.approx(5 * j1 + 0 + 10 * 80 + j4)
    # the vectorised call agrees with the breakdown
    assert cost(pts[1:-1].reshape(1, -1))[0] == pytest.approx(t.total[0])


def test_spso_turn_of_exactly_45_degrees_adds_nothing(tmp_path):
    cost = PathCost(spso_hand_scenario(tmp_path), waypoints=1)
    # (2,2) -> (6,2) -> (10,6): a turn of exactly 45 degrees; z chosen so the climbs are equal
    pts = np.array([[2, 2, 150], [6, 2, 150], [10, 6, 150]], dtype=float)
    H = [11, 15, 59]
    c1 = atan2d(150 + H[1] - (150 + H[0]), 4.0)
    c2 = atan2d(150 + H[2] - (150 + H[1]), math.hypot(4, 4))
    t = cost.terms_of_paths(pts[None])
    assert abs(c2 - c1) < 45
    assert t.smoothness[0] == 0.0  # 45 is not above 45


def test_spso_threats_and_infinite_cases(tmp_path):
    # one threat at (4, 4), R = 1: r_in = R + D = 2, r_out = R + D + C = 12
    cost = PathCost(spso_hand_scenario(tmp_path, '[[no_fly_zones]]\ncenter = [4, 4]\nradius = 1\n'), waypoints=1)
    # A (2,2) -> B (6,2): the projection passes 2 m from the centre (not < r_in): danger 12 - 2 = 10;
    # B (6,2) -> D (10,10), direction (4, 8): the foot of (4,4) is at t = ((-2,2).(4,8)) / 80 = 0.1,
    # (6.4, 2.8), so d = sqrt(2.4^2 + 1.2^2) = sqrt(7.2): 12 - sqrt(7.2)
    pts = np.array([[2, 2, 150], [6, 2, 150], [10, 10, 110]], dtype=float)
    t = cost.terms_of_paths(pts[None])
    assert t.threat[0] == pytest.approx(10 + 12 - math.sqrt(7.2))
    assert t.feasible[0]
    # through the threat: (2,2) -> (4,4.5): d = 0.5 < r_in: infinite in SPSO -> infeasible,
    # C counted in J2, the violation r_in - d
    bad = np.array([[2, 2, 150], [4, 4.5, 150], [10, 10, 110]], dtype=float)
    tb = cost.terms_of_paths(bad[None])
    assert not tb.feasible[0]
    # segment 1, direction (2, 2.5): d = |cross((2,2.5), (2,2))| / |(2,2.5)| = 1 / sqrt(10.25); segment 2
    # from (4,4.5) to (10,10) heads away from (4,4): d = 0.5, to its first end
    assert tb.violation[0] == pytest.approx((2 - 1 / math.sqrt(10.25)) + (2 - 0.5))
    finite = tb.length[0] * 5 + tb.threat[0] + 10 * tb.altitude[0] + tb.smoothness[0]
    assert tb.threat[0] == pytest.approx(2 * 10.0)  # each colliding pair counts C
    assert tb.total[0] == pytest.approx(1e5 + finite + VIOLATION_WEIGHT * tb.violation[0])
    # a free node below the ground (z < 0): infinite J3 in SPSO -> infeasible by |z|
    under = np.array([[2, 2, 150], [6, 2, -5], [10, 10, 110]], dtype=float)
    tu = cost.terms_of_paths(under[None])
    assert not tu.feasible[0] and tu.violation[0] == pytest.approx(5.0)  # no threat is entered
    assert tu.altitude[0] == pytest.approx(155.0)
    assert tu.total[0] == pytest.approx(1e5 + 5 * tu.length[0] + tu.threat[0] + 10 * 155.0 + tu.smoothness[0]
                                        + VIOLATION_WEIGHT * 5.0)


# --------------------------------------------------------------------------- geo-referencing


def test_georeferenced_map_returns_the_height_of_a_known_cell(tmp_path):
    rasterio = pytest.importorskip("rasterio")
    from rasterio.transform import from_origin
    from rasterio.warp import transform as crs_transform

    from swarmpath.geodesy import geodetic_to_local

    # UTM 32N, 10 m pixels, heights a plane in the pixel indices: 400 + 3 col + 7 row
    rows, cols = 300, 320
    west, north = 464_000.0, 5_252_000.0
    rr, cc = np.mgrid[0:rows, 0:cols]
    heights = (400.0 + 3.0 * cc + 7.0 * rr).astype("float32")
    path = tmp_path / "dem.tif"
    with rasterio.open(path, "w", driver="GTiff", height=rows, width=cols, count=1, dtype="float32",
                       crs="EPSG:32632", transform=from_origin(west, north, 10.0, 10.0)) as ds:
        ds.write(heights, 1)
    # the origin at the centre of pixel (row 250, col 40), 500 m above the ellipsoid-free datum
    e0, n0 = west + 10 * 40.5, north - 10 * 250.5
    (lon0,), (lat0,) = crs_transform("EPSG:32632", "EPSG:4326", [e0], [n0])
    text = f"""
name = "geo"
[origin]
lat = {lat0!r}
lon = {lon0!r}
alt = 500.0
[bounds]
x = [0, 1500]
y = [0, 1500]
z = [30, 200]
[[missions]]
start = [100, 100, 100]
goal = [1400, 1400, 100]
[terrain]
file = "dem.tif"
"""
    (tmp_path / "geo.toml").write_text(text)
    s = load_scenario(tmp_path / "geo.toml")
    assert s.terrain.dx == 10.0 and s.terrain.crs == "EPSG:32632"
    for row, col in ((250, 40), (120, 150), (150, 180)):
        e, n = west + 10 * (col + 0.5), north - 10 * (row + 0.5)
        (lon,), (lat,) = crs_transform("EPSG:32632", "EPSG:4326", [e], [n])
        x, y, _ = geodetic_to_local(s.origin, lat, lon)
        expected = 400 + 3 * col + 7 * row - 500.0  # ENU z: height minus the origin's altitude
        assert float(s.terrain.height(x, y)) == pytest.approx(expected, abs=1e-3)
    # east is +x (columns), north is +y (rows decrease northwards)
    assert float(s.terrain.height(100, 0)) > float(s.terrain.height(0, 0))
    assert float(s.terrain.height(0, 100)) < float(s.terrain.height(0, 0))


# --------------------------------------------------------------------------- bad input


def run_plan(path, out):
    return subprocess.run([sys.executable, "-m", "swarmpath.cli", "plan", str(path), "--out", str(out),
                           "--evaluations", "50"], capture_output=True, text=True, timeout=300)


def bad_case(tmp_path, case):
    grid = np.zeros((21, 21))
    np.save(tmp_path / "map.npy", grid)
    terrain = '[terrain]\nfile = "map.npy"\ncell_size = 1.0\norigin = [0, 0]\n'
    bounds = "[bounds]\nx = [0, 20]\ny = [0, 20]\nz = [20, 120]\n"
    missions = "[[missions]]\nstart = [1, 1, 40]\ngoal = [19, 19, 40]\n"
    if case == "missing map":
        terrain = terrain.replace("map.npy", "nowhere.npy")
        return bounds + missions + terrain, "terrain.file: no such file"
    if case == "map smaller than bounds":
        return bounds.replace("x = [0, 20]", "x = [0, 30]") + missions + terrain, "terrain.file: the map covers"
    if case == "geodetic scenario, un-referenced map":
        import rasterio

        with rasterio.open(tmp_path / "plain.tif", "w", driver="GTiff", height=21, width=21, count=1,
                           dtype="float32") as ds:
            ds.write(grid.astype("float32"), 1)
        return ("[origin]\nlat = 47.4\nlon = 8.5\n" + bounds + missions + '[terrain]\nfile = "plain.tif"\n',
                "terrain.file: plain.tif has no coordinate reference system")
    if case == "start below ground":
        raised = grid.copy()
        raised[:3, :3] = 100.0  # a block around the start
        np.save(tmp_path / "map.npy", raised)
        return (bounds.replace("z = [20, 120]", "z = [20, 160]") + missions
                + terrain + 'altitude_reference = "origin"\n', "missions[0].start: below the ground")
    raise AssertionError(case)


@pytest.mark.parametrize("case", ["missing map", "map smaller than bounds", "geodetic scenario, un-referenced map",
                                  "start below ground"])
def test_bad_terrain_input_one_line_exit_2_nothing_written(tmp_path, case):
    text, expected = bad_case(tmp_path, case)
    f = tmp_path / "bad.toml"
    f.write_text('name = "bad"\n' + text)
    out = tmp_path / "out"
    r = run_plan(f, out)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert lines[0].startswith(f"swarmpath plan: error: {f}: "), lines[0]  # the file, then the key
    assert expected in lines[0], lines[0]
    assert not out.exists()


def test_scenario_errors_name_the_terrain_keys(tmp_path):
    with pytest.raises(ScenarioError, match="terrain.altitude_reference: must be one of ground, origin"):
        npy_scenario(tmp_path, np.zeros((21, 21)), terrain='altitude_reference = "sea"')
    with pytest.raises(ScenarioError, match="cost.model: must be one of paper, spso"):
        npy_scenario(tmp_path, np.zeros((21, 21)), cost='model = "matlab"')
    with pytest.raises(ScenarioError, match="a .npy map needs terrain.cell_size and terrain.origin"):
        np.save(tmp_path / "m.npy", np.zeros((5, 5)))
        parse_scenario('[bounds]\nx=[0,4]\ny=[0,4]\nz=[20,40]\n[[missions]]\nstart=[1,1,30]\ngoal=[3,3,30]\n'
                       '[terrain]\nfile="m.npy"\n', source="x.toml", base=tmp_path)


def test_builtin_terrain_scenarios_round_trip_and_ship_the_licence():
    from swarmpath.scenario import _BUILTIN_DIR

    for name in ("spso", "static-1-terrain", "static-2-terrain", "static-3-terrain"):
        s = load_scenario(name)
        assert s.terrain is not None and s.altitude_reference == "ground"
        assert parse_scenario(s.to_toml()) == s
    assert (_BUILTIN_DIR / "terrain" / "LICENSE.txt").read_text().startswith("This program is developed by Manh Duong Phung")
    spso = load_scenario("spso")
    assert spso.terrain.shape == (879, 1045) and spso.terrain.extent == (1.0, 1045.0, 1.0, 879.0)
    assert spso.cost.model == "spso" and tuple(spso.cost.effective_weights) == (5, 1, 10, 1)


# --------------------------------------------------------------------------- start-up

PROBE = """
import json, sys
from swarmpath.cli import main
status = main(json.loads(sys.argv[1]))
print(json.dumps({"status": status, "rasterio": "rasterio" in sys.modules}))
"""


@pytest.mark.parametrize("name, imported", [("static-3", False), ("static-3-terrain", True)])
def test_rasterio_is_imported_only_for_a_scenario_with_terrain(tmp_path, name, imported):
    import json

    out = subprocess.run([sys.executable, "-c", PROBE, json.dumps(["plan", name, "--evaluations", "50",
                                                                   "--no-figure", "--out", str(tmp_path)])],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    result = json.loads(out.strip().splitlines()[-1])
    assert result["status"] in (0, 3) and result["rasterio"] is imported
