"""How fast ``swarmpath check`` checks a long mission over the helsinki city (384 buildings).

    python benchmarks/check_speed.py [--legs 200] [--repeats 30]

Three missions of ``--legs`` legs over the city (docs/check.md):

* ``survey 40 m``: a lawnmower survey across the bounds at 40 m above the ground (the
  buildings taller than 29 m count, D + C = 11 m below the legs);
* ``survey 30 m``: the same at 30 m (every building of 19 m or more counts);
* ``random walk``: waypoints 40-120 m apart in random directions, z anywhere in the band.

Per mission, the median over ``--repeats`` (and the range) of

* ``check_path``: :func:`swarmpath.mission.check.check_path` on the ENU points (the packed
  scenario built once, as ``check`` and ``reroute`` use it);
* ``whole check``: what ``swarmpath check`` does after loading the scenario: read the mission as a
  QGroundControl ``.plan`` (lat/lon, frame 3), convert it to ENU, check it, write the lines and
  the JSON report (in memory);

and the first ``check_path`` of a fresh scenario object (the packing included). Loading the
scenario itself (the OpenStreetMap import, about a second) is not included.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import machine, table  # noqa: E402

from swarmpath.geodesy import local_to_geodetic  # noqa: E402
from swarmpath.mission.check import PathChecker, check_path  # noqa: E402
from swarmpath.mission.read import read_mission  # noqa: E402
from swarmpath.mission.report import check_mission  # noqa: E402
from swarmpath.scenario import load_scenario  # noqa: E402


def survey(scenario, legs: int, z: float) -> np.ndarray:
    """A lawnmower pattern: legs // 2 lines across x, joined at the ends."""
    b = scenario.bounds
    lines = legs // 2 + 1
    ys = np.linspace(b.y[0] + 20.0, b.y[1] - 20.0, lines)
    pts = []
    for i, y in enumerate(ys):
        x0, x1 = (b.x[0] + 20.0, b.x[1] - 20.0) if i % 2 == 0 else (b.x[1] - 20.0, b.x[0] + 20.0)
        pts += [(x0, y, z), (x1, y, z)]
    return np.array(pts[:legs + 1], dtype=float)


def random_walk(scenario, legs: int, rng) -> np.ndarray:
    b = scenario.bounds
    pts = [np.array([0.0, 0.0, 30.0])]
    while len(pts) < legs + 1:
        step = rng.uniform(40.0, 120.0)
        angle = rng.uniform(0.0, 2.0 * np.pi)
        x, y = pts[-1][:2] + step * np.array([np.cos(angle), np.sin(angle)])
        if not (b.x[0] <= x <= b.x[1] and b.y[0] <= y <= b.y[1]):
            continue
        pts.append(np.array([x, y, rng.uniform(*b.z)]))
    return np.array(pts)


def qgc_plan(scenario, points) -> dict:
    """The points as a QGroundControl plan: NAV_WAYPOINT items, frame 3 above home (home at the origin)."""
    o = scenario.origin
    lat, lon, _ = local_to_geodetic(o, points)
    items = [{"AMSLAltAboveTerrain": None, "Altitude": float(z), "AltitudeMode": 1, "autoContinue": True,
              "command": 16, "doJumpId": i + 1, "frame": 3, "params": [0, 0, 0, None, float(la), float(lo), float(z)],
              "type": "SimpleItem"} for i, (la, lo, z) in enumerate(zip(lat, lon, points[:, 2]))]
    return {"fileType": "Plan", "groundStation": "QGroundControl", "version": 1,
            "geoFence": {"circles": [], "polygons": [], "version": 2}, "rallyPoints": {"points": [], "version": 2},
            "mission": {"cruiseSpeed": 15, "firmwareType": 12, "globalPlanAltitudeMode": 1, "hoverSpeed": 5,
                        "items": items, "plannedHomePosition": [o.lat, o.lon, o.alt], "vehicleType": 2,
                        "version": 2}}


def whole_check(scenario, path: Path) -> int:
    report = check_mission(scenario, read_mission(path, scenario))
    lines = report.lines()
    json.dumps(report.to_dict())
    return len(lines)


def median_range(ts) -> str:
    return f"{1e3 * statistics.median(ts):.1f} ({1e3 * min(ts):.1f}-{1e3 * max(ts):.1f})"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--legs", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=30)
    args = ap.parse_args(argv)
    print(f"Machine: {machine()}")
    scenario = load_scenario("helsinki")
    rng = np.random.default_rng(0)
    missions = {
        "survey 40 m": survey(scenario, args.legs, 40.0),
        "survey 30 m": survey(scenario, args.legs, 30.0),
        "random walk": random_walk(scenario, args.legs, rng),
    }
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, pts in missions.items():
            file = Path(tmp) / f"{name.replace(' ', '-')}.plan"
            file.write_text(json.dumps(qgc_plan(scenario, pts)))
            fresh = load_scenario("helsinki")  # a new object: its checker is packed on the first call
            t0 = time.perf_counter()
            problems = check_path(fresh, pts)
            first = time.perf_counter() - t0
            checker = PathChecker(scenario)
            lib, whole = [], []
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                checker.check(pts)
                lib.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                whole_check(scenario, file)
                whole.append(time.perf_counter() - t0)
            errors = sum(p.severity == "error" for p in problems)
            rows.append([name, len(pts) - 1, errors, len(problems) - errors, median_range(lib), median_range(whole),
                         f"{1e3 * first:.1f}"])
    print(f"\nhelsinki ({len(scenario.prisms)} buildings), {args.repeats} repeats; times in ms, median (min-max)\n")
    print(table(["mission", "legs", "errors", "warnings", "check_path", "whole check (read .plan, check, report)",
                 "first check_path (packing)"], rows))


if __name__ == "__main__":
    main()
