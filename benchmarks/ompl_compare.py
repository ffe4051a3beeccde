"""IPSOBOA against OMPL's RRT* and BIT* on the static scenarios, judged by our full cost.

    python benchmarks/ompl_compare.py [--times 0.1,1,5] [--runs 5] [--scenarios static-1,static-2,static-3]

OMPL (``pip install ompl``, 2.x, a Python validity checker) plans in the scenario's box
(z limited to the flight band, so the band is never left) with the same collision model
as the cost: a state is invalid within ``D + R`` (+ ``--margin``) horizontally of a
cylinder that counts at its altitude (``z < H + D + C``). Motions are checked every
``--step`` metres; the margin (default 5 cm) makes a discretely valid motion exactly
valid for chords that short. Objective: path length (what RRT*/BIT* optimise).

Each OMPL path is scored twice by ``PathCost`` (numpy reference): as returned (all its
vertices) and resampled to the optimizer's encoding, ``--waypoints`` free points evenly
spaced by arc length. The swarmpath optimizers (``--algorithms``, default IPSOBOA and PSO) run with their
defaults (population 30, 200 iterations, seeds 0..runs-1).
Medians over ``--runs`` runs (OMPL seeded with ``RNG.setSeed`` once; runs then differ),
printed as a Markdown table.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import machine, optional, table  # noqa: E402

import swarmpath  # noqa: E402
from swarmpath.cost import PathCost  # noqa: E402
from swarmpath.scenario import load_scenario  # noqa: E402


def resample(path: np.ndarray, free: int) -> np.ndarray:
    """``free`` points evenly spaced by arc length between the ends (ends kept)."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate(([0.0], np.cumsum(seg)))
    targets = s[-1] * np.arange(free + 2) / (free + 1)
    return np.column_stack([np.interp(targets, s, path[:, c]) for c in range(3)])


def validity_checker(scenario, margin: float):
    D, C = scenario.drone.diameter, scenario.drone.safety_distance
    cyl = [(c.center[0], c.center[1], (D + c.radius + margin) ** 2, c.height + D + C) for c in scenario.cylinders]

    def valid(state) -> bool:
        x, y, z = state[0], state[1], state[2]
        for cx, cy, r2, h in cyl:
            if z < h and (x - cx) ** 2 + (y - cy) ** 2 <= r2:
                return False
        return True

    return valid


def ompl_plan(scenario, planner_name: str, seconds: float, margin: float, step: float):
    from ompl import base as ob
    from ompl import geometric as og

    b = scenario.bounds
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    for i, (lo, hi) in enumerate((b.x, b.y, b.z)):
        bounds.setLow(i, float(lo))
        bounds.setHigh(i, float(hi))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(validity_checker(scenario, margin))
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(step / space.getMaximumExtent())
    m = scenario.missions[0]
    start, goal = space.allocState(), space.allocState()
    for i in range(3):
        start[i] = float(m.start[i])
        goal[i] = float(m.goal[i])
    ss.setStartAndGoalStates(start, goal)
    ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    ss.setPlanner(getattr(og, planner_name)(si))
    t0 = time.perf_counter()
    ss.solve(seconds)
    wall = time.perf_counter() - t0
    if not ss.haveExactSolutionPath():
        return None, wall
    p = ss.getSolutionPath()
    pts = np.array([[p.getState(i)[j] for j in range(3)] for i in range(p.getStateCount())])
    return pts, wall


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default="static-1,static-2,static-3")
    ap.add_argument("--times", default="0.1,1,5", help="OMPL time limits (s)")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--planners", default="RRTstar,BITstar")
    ap.add_argument("--waypoints", type=int, default=10)
    ap.add_argument("--margin", type=float, default=0.05, help="radius inflation for OMPL (m)")
    ap.add_argument("--step", type=float, default=2.0, help="motion check spacing (m)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--algorithms", default="ipsoboa,pso", help="swarmpath optimizers to compare")
    args = ap.parse_args(argv)
    print(f"Machine: {machine()}\n")
    ompl = optional("ompl.util")
    if ompl is None or optional("ompl.geometric") is None:
        print("OMPL is not installed (pip install -e .[bench]); only IPSOBOA is run.\n")
        planners = []
    else:
        ompl.setLogLevel(ompl.LOG_NONE)
        ompl.RNG.setSeed(args.seed)
        planners = args.planners.split(",")
    times = [float(t) for t in args.times.split(",")]
    algorithms = args.algorithms.split(",")
    swarmpath.plan("static-1", iterations=2)  # warm: imports, the cost kernel
    rows = []
    for name in args.scenarios.split(","):
        scen = load_scenario(name)
        cost = PathCost(scen, waypoints=args.waypoints)
        results: dict[str, list] = {}
        for run in range(args.runs):  # interleaved: runs of every planner alternate
            for algorithm in algorithms:
                t0 = time.perf_counter()
                r = swarmpath.plan(scen, algorithm=algorithm, seed=run, waypoints=args.waypoints)
                wall = time.perf_counter() - t0
                results.setdefault(f"{algorithm} (30 x 200)", []).append((wall, r.cost, r.cost))
            for planner in planners:
                for t in times:
                    pts, wall = ompl_plan(scen, planner, t, args.margin, args.step)
                    key = f"{planner} {t:g} s"
                    if pts is None:
                        results.setdefault(key, []).append((wall, None, None))
                        continue
                    raw = cost.breakdown_of_path(pts)
                    res = cost.breakdown_of_path(resample(pts, args.waypoints))
                    results.setdefault(key, []).append((wall, raw, res))
        for key, runs in results.items():
            ok = [r for r in runs if r[1] is not None]
            med = lambda xs: statistics.median(xs) if xs else math.nan  # noqa: E731
            wall = med([r[0] for r in runs])
            rows.append([
                name, key, f"{len(ok)}/{len(runs)}", f"{wall:.2f}",
                f"{med([r[1].length for r in ok]):.1f}",
                f"{med([r[1].total for r in ok]):.1f}",
                f"{sum(r[1].feasible for r in ok)}/{len(ok)}",
                f"{med([r[2].length for r in ok]):.1f}",
                f"{med([r[2].total for r in ok]):.1f}",
                f"{sum(r[2].feasible for r in ok)}/{len(ok)}",
                f"{med([r[1].min_clearance for r in ok]):.1f}",
            ])
    print(f"Medians over {args.runs} runs; cost = swarmpath's full cost (docs/model.md §2); 'resampled' = "
          f"{args.waypoints} free points evenly by arc length:\n")
    print(table(["scenario", "planner", "solved", "wall (s)", "length (m)", "cost", "feasible",
                 "resampled length", "resampled cost", "resampled feasible", "min clearance (m)"], rows))


if __name__ == "__main__":
    main()
