"""Shared pieces of the path-quality benchmarks (benchmarks/best_known.py, benchmarks/quality.py).

* :func:`random_scenarios`: the fixed-seed generator of benchmark scenarios (map sizes,
  cylinder counts and heights, no-fly zones, radars varied); every scenario it keeps has a
  route (start and goal not walled in).
* :func:`benchmark_scenarios`: static-1/2/3 and the random ones, as ``(name, Scenario)``.
* :func:`ompl_plan`: OMPL's RRT* / BIT* with the cost's collision model (from
  benchmarks/ompl_compare.py; cylinders and polygon volumes, :func:`validity_checker`), the
  path resampled to the planner's waypoint count.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from swarmpath.cost import PathCost
from swarmpath.routes import route_exists
from swarmpath.scenario import ScenarioError, load_scenario, parse_scenario

DATA = Path(__file__).parent / "data"
BEST_KNOWN = DATA / "best_known.json"
STATIC = ("static-1", "static-2", "static-3")
RANDOM_SEED = 2026
RANDOM_COUNT = 20


def _toml_random(rng: np.random.Generator, index: int) -> str:
    sx = float(rng.uniform(600, 1500))
    sy = float(rng.uniform(600, 1500))
    h_min = float(rng.uniform(30, 80))
    h_max = h_min + float(rng.uniform(150, 250))
    lines = [f'name = "random-{index:02d}"',
             f'description = "benchmarks/_quality.py random scenario {index} (seed {RANDOM_SEED})"',
             "[bounds]", f"x = [0, {sx:.1f}]", f"y = [0, {sy:.1f}]", f"z = [{h_min:.1f}, {h_max:.1f}]"]
    # start near one corner, goal near the opposite one (which one: random)
    corner = rng.integers(4)
    fx, fy = (0.08, 0.08) if corner == 0 else (0.92, 0.08) if corner == 1 else (0.08, 0.92) if corner == 2 else (0.92, 0.92)
    start = [fx * sx + rng.uniform(-0.05, 0.05) * sx, fy * sy + rng.uniform(-0.05, 0.05) * sy,
             rng.uniform(h_min + 10, h_max - 10)]
    goal = [(1 - fx) * sx + rng.uniform(-0.05, 0.05) * sx, (1 - fy) * sy + rng.uniform(-0.05, 0.05) * sy,
            rng.uniform(h_min + 10, h_max - 10)]
    lines += ["[[missions]]", f"start = [{start[0]:.1f}, {start[1]:.1f}, {start[2]:.1f}]",
              f"goal = [{goal[0]:.1f}, {goal[1]:.1f}, {goal[2]:.1f}]"]
    for _ in range(int(rng.integers(3, 15))):
        r = float(rng.uniform(30, 90))
        tall = rng.random() < 0.7
        height = float(rng.uniform(h_max + 20, h_max + 300)) if tall else float(rng.uniform(h_min, h_max - 30))
        lines += ["[[obstacles]]", f"center = [{rng.uniform(0.1, 0.9) * sx:.1f}, {rng.uniform(0.1, 0.9) * sy:.1f}]",
                  f"radius = {r:.1f}", f"height = {height:.1f}"]
    for _ in range(int(rng.integers(0, 3))):
        lines += ["[[no_fly_zones]]", f"center = [{rng.uniform(0.15, 0.85) * sx:.1f}, {rng.uniform(0.15, 0.85) * sy:.1f}]",
                  f"radius = {rng.uniform(40, 80):.1f}"]
    for _ in range(int(rng.integers(0, 3))):
        r_min = float(rng.uniform(30, 60))
        lines += ["[[radars]]",
                  f"center = [{rng.uniform(0.2, 0.8) * sx:.1f}, {rng.uniform(0.2, 0.8) * sy:.1f}, "
                  f"{rng.uniform(h_min, h_max):.1f}]",
                  f"r_min = {r_min:.1f}", f"r_max = {r_min + rng.uniform(80, 180):.1f}"]
    return "\n".join(lines) + "\n"


def random_scenarios(count: int = RANDOM_COUNT, seed: int = RANDOM_SEED) -> list:
    """``count`` valid random scenarios with a route, from one fixed seed (same list every time)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        text = _toml_random(rng, len(out))
        try:
            s = parse_scenario(text, source=f"random-{len(out):02d}")
        except ScenarioError:
            continue  # start or goal inside a cylinder: draw again
        if route_exists(PathCost(s)):
            out.append(s)
    return out


def benchmark_scenarios(which: str = "all") -> list:
    """``[(name, Scenario)]``: ``static`` (static-1/2/3), ``random`` (the 20), or ``all``."""
    out = []
    if which in ("all", "static"):
        out += [(n, load_scenario(n)) for n in STATIC]
    if which in ("all", "random"):
        out += [(s.name, s) for s in random_scenarios()]
    return out


def load_best_known() -> dict:
    return json.loads(BEST_KNOWN.read_text()) if BEST_KNOWN.exists() else {}


def resample(path: np.ndarray, free: int) -> np.ndarray:
    """``free`` points evenly spaced by arc length between the ends (ends kept)."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate(([0.0], np.cumsum(seg)))
    targets = s[-1] * np.arange(free + 2) / (free + 1)
    return np.column_stack([np.interp(targets, s, path[:, c]) for c in range(3)])


def ompl_available() -> bool:
    try:
        from ompl import base, geometric  # noqa: F401
    except Exception:  # noqa: BLE001 - a broken install counts as missing
        return False
    return True


def validity_checker(scenario, margin: float):
    """OMPL's state validity with the cost's collision model: invalid within ``D + R + margin``
    (horizontally) of a cylinder, or within ``D + margin`` of a polygon footprint
    (``Prism.footprint_distance``: 0 inside, holes excepted), that counts at the state's
    altitude (``floor - D - C < z < ceiling + D + C``, the scenario's ``vertical_extent`` in
    the decision vector's frame; a cylinder on the ground has no floor).

    The volumes are bucketed on a grid over the map (each in the cells its bounding box, grown
    by that reach, covers), so a state is tested against the few volumes of its cell: the
    same answer as testing every volume, at a cost that does not grow with their number.
    """
    D, C = scenario.drone.diameter, scenario.drone.safety_distance
    b = scenario.bounds
    volumes = []  # (kind, data, floor, ceiling, bbox grown by the reach)
    for c in scenario.cylinders:
        lo, hi = scenario.vertical_extent(c, "decision")
        r = D + c.radius + margin
        x, y = float(c.center[0]), float(c.center[1])
        volumes.append((0, (x, y, r * r), lo - D - C, hi + D + C, (x - r, y - r, x + r, y + r)))
    if scenario.prisms:
        import shapely

        point, dwithin = shapely.Point, shapely.dwithin
        reach = D + margin
        for p in scenario.prisms:
            lo, hi = scenario.vertical_extent(p, "decision")
            geom = p.shapely()
            shapely.prepare(geom)
            x0, y0, x1, y1 = p.bbox
            box = (x0 - reach, y0 - reach, x1 + reach, y1 + reach)
            volumes.append((1, (geom, box), lo - D - C, hi + D + C, box))
    x0, y0 = float(b.x[0]), float(b.y[0])
    # cells about the size of a volume's grown box (at most 512 x 512)
    w, h = float(b.x[1] - b.x[0]), float(b.y[1] - b.y[0])
    size = sorted(max(v[4][2] - v[4][0], v[4][3] - v[4][1]) for v in volumes)[len(volumes) // 2] if volumes else w
    nx = max(1, min(512, int(w / max(size, 1e-9))))
    ny = max(1, min(512, int(h / max(size, 1e-9))))
    sx, sy = max(w / nx, 1e-9), max(h / ny, 1e-9)

    def cell(x, y):  # clamped: a point off the grid, and a volume reaching off it, meet in the border cells
        return min(nx - 1, max(0, int((x - x0) // sx))), min(ny - 1, max(0, int((y - y0) // sy)))

    grid = [[[] for _ in range(ny)] for _ in range(nx)]
    for v in volumes:
        (i0, j0), (i1, j1) = cell(v[4][0], v[4][1]), cell(v[4][2], v[4][3])
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                grid[i][j].append(v[:4])

    def valid(state) -> bool:
        x, y, z = state[0], state[1], state[2]
        i, j = cell(x, y)
        for kind, data, lo, hi in grid[i][j]:
            if not lo < z < hi:
                continue
            if kind == 0:
                cx, cy, r2 = data
                if (x - cx) ** 2 + (y - cy) ** 2 <= r2:
                    return False
            else:
                geom, (bx0, by0, bx1, by1) = data
                if bx0 <= x <= bx1 and by0 <= y <= by1 and dwithin(geom, point(x, y), reach):
                    return False
        return True

    return valid


def motion_checker(scenario, margin: float):
    """Whether the straight motion ``a -> b`` ((x, y, z) each) is clear by the cost's own rule for
    a segment (docs/model.md §2.3): a volume counts for it when the segment's lowest point is
    below the volume's ceiling + D + C and its highest above its floor - D - C, and then the
    whole segment must keep ``D + R + margin`` horizontally from a cylinder's axis, ``D +
    margin`` from a polygon footprint (shapely's exact distance, through an STRtree). Exact: no
    sampling along the motion. Stricter than the states' check where a climbing motion passes
    over a roof: the cost counts that roof for the whole segment."""
    D, C = scenario.drone.diameter, scenario.drone.safety_distance
    cyl = scenario.cylinders
    ext = np.array([scenario.vertical_extent(c, "decision") for c in cyl], dtype=float).reshape(-1, 2)
    cxy = np.array([c.center for c in cyl], dtype=float).reshape(-1, 2)
    reach_c = D + np.array([c.radius for c in cyl], dtype=float) + margin
    lo_c, hi_c = ext[:, 0] - D - C, ext[:, 1] + D + C
    tree = None
    if scenario.prisms:
        import shapely

        geoms = [p.shapely() for p in scenario.prisms]
        tree = shapely.STRtree(geoms)
        ext_p = np.array([scenario.vertical_extent(p, "decision") for p in scenario.prisms], dtype=float)
        lo_p, hi_p = ext_p[:, 0] - D - C, ext_p[:, 1] + D + C
        reach_p = D + margin

    def clear(a, b) -> bool:
        low, high = min(a[2], b[2]), max(a[2], b[2])
        if cxy.shape[0]:
            ex, ey = b[0] - a[0], b[1] - a[1]
            px, py = cxy[:, 0] - a[0], cxy[:, 1] - a[1]
            den = ex * ex + ey * ey
            t = np.clip((px * ex + py * ey) / den, 0.0, 1.0) if den > 0 else 0.0
            d = np.hypot(px - t * ex, py - t * ey)
            if np.any((d <= reach_c) & (low < hi_c) & (high > lo_c)):
                return False
        if tree is not None:
            import shapely

            g = shapely.LineString([a[:2], b[:2]]) if (a[0], a[1]) != (b[0], b[1]) else shapely.Point(a[:2])
            idx = tree.query(g, predicate="dwithin", distance=reach_p)
            if idx.size and np.any((low < hi_p[idx]) & (high > lo_p[idx])):
                return False
        return True

    return clear


def ompl_plan(scenario, planner: str, seconds: float, seed: int, margin: float = 0.05, step: float = 2.0,
              exact_motions: bool = False):
    """One OMPL run (``RRTstar`` or ``BITstar``): (vertices (k, 3) or None, wall seconds).

    The state space is the scenario's box with z limited to the band; a state is invalid
    within ``D + R + margin`` of a cylinder, or ``D + margin`` of a polygon footprint, that
    counts at its altitude (:func:`validity_checker`), motions checked every ``step`` metres;
    objective: path length. ``exact_motions``: motions checked instead by
    :func:`motion_checker` (the cost's rule for a segment, exactly; an OMPL
    ``MotionValidator`` written in Python).
    """
    import time

    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(int(seed) + 1)
    valid = validity_checker(scenario, margin)

    b = scenario.bounds
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for i, (lo, hi) in enumerate((b.x, b.y, b.z)):
        bounds.setLow(i, float(lo))
        bounds.setHigh(i, float(hi))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(step / space.getMaximumExtent())
    if exact_motions:
        clear = motion_checker(scenario, margin)

        class Motions(ob.MotionValidator):
            def checkMotion(self, s1, s2, *rest):  # BIT* and RRT* call the two-state form
                return clear((s1[0], s1[1], s1[2]), (s2[0], s2[1], s2[2]))

        motions = Motions(si)
        si.setMotionValidator(motions)
    m = scenario.missions[0]
    start, goal = space.allocState(), space.allocState()
    for i in range(3):
        start[i] = float(m.start[i])
        goal[i] = float(m.goal[i])
    ss.setStartAndGoalStates(start, goal)
    ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    ss.setPlanner(getattr(og, planner)(si))
    t0 = time.perf_counter()
    ss.solve(seconds)
    wall = time.perf_counter() - t0
    if not ss.haveExactSolutionPath():
        return None, wall
    p = ss.getSolutionPath()
    return np.array([[p.getState(i)[j] for j in range(3)] for i in range(p.getStateCount())]), wall


def scenario_toml_files(folder: "str | os.PathLike") -> None:
    """Write the random scenarios as TOML files (so they can be planned from the CLI)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for s in random_scenarios():
        (folder / f"{s.name}.toml").write_text(s.to_toml())
