"""Small, format-conformant inputs for the report tests.

- a campaign results folder: ``runs.sqlite`` with the campaign contract's schema, filled
  from real :func:`swarmpath.plan` runs (population 8, a few iterations);
- a flight JSON (``swarmpath.flight/1``) from a short made-up trajectory that is
  integrated with the kinematics of SPEC section 4, with a moving sphere taken from the
  scenario's own :class:`~swarmpath.scenario.MovingObstacle` and a collision found from
  the two tracks.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3

import numpy as np

from swarmpath.planner import plan
from swarmpath.scenario import load_scenario, parse_scenario

RUNS_SCHEMA = """
CREATE TABLE runs (
    scenario TEXT, algorithm TEXT, run INTEGER, seed TEXT, settings_hash TEXT, settings TEXT,
    status TEXT, error TEXT, cost_total REAL, cost_length REAL, cost_threat REAL, cost_altitude REAL,
    cost_smoothness REAL, path_length REAL, feasible INTEGER, min_clearance REAL, evaluations INTEGER,
    seconds REAL, curve TEXT, waypoints TEXT, finished_at TEXT,
    PRIMARY KEY (scenario, algorithm, run, settings_hash)
);
CREATE TABLE scenarios (name TEXT PRIMARY KEY, toml TEXT);
"""


def insert_row(con, **row) -> None:
    cols = ", ".join(row)
    con.execute(f"INSERT INTO runs ({cols}) VALUES ({', '.join('?' * len(row))})", list(row.values()))


def make_campaign(folder, scenarios=("static-1",), algorithms=("pso", "ipsoboa"), runs=3,
                  population=8, iterations=6, waypoints=4, failed=1):
    """A campaign folder from real plans; the last ``failed`` runs of the first algorithm fail.

    Returns ``(folder, results)`` where ``results[(scenario, algorithm)]`` lists the
    :class:`PlanResult` of the 'ok' runs in run order.
    """
    folder.mkdir(parents=True, exist_ok=True)
    con = sqlite3.connect(folder / "runs.sqlite")
    con.executescript(RUNS_SCHEMA)
    results = {}
    for name in scenarios:
        s = load_scenario(name)
        con.execute("INSERT INTO scenarios VALUES (?, ?)", (s.name, s.to_toml()))
        for a_i, algorithm in enumerate(algorithms):
            settings = {"population": population, "iterations": iterations, "waypoints": waypoints}
            h = hashlib.sha256(json.dumps([algorithm, settings], sort_keys=True).encode()).hexdigest()[:16]
            for run in range(runs):
                seed = json.dumps({"entropy": 1234, "spawn_key": [a_i, run]})
                base = dict(scenario=s.name, algorithm=algorithm, run=run, seed=seed, settings_hash=h,
                            settings=json.dumps(settings), finished_at="2026-01-01T00:00:00Z")
                if a_i == 0 and run >= runs - failed:
                    insert_row(con, **base, status="failed", error="ValueError: made up for the test")
                    continue
                r = plan(s, algorithm=algorithm, seed=100 * a_i + run, population=population,
                         iterations=iterations, waypoints=waypoints)
                c = r.cost
                insert_row(con, **base, status="ok", error=None, cost_total=c.total, cost_length=c.length,
                           cost_threat=c.threat, cost_altitude=c.altitude, cost_smoothness=c.smoothness,
                           path_length=r.path_length, feasible=int(r.feasible), min_clearance=c.min_clearance,
                           evaluations=r.evaluations, seconds=r.seconds, curve=json.dumps(r.curve.tolist()),
                           waypoints=json.dumps(r.waypoints.tolist()))
                results.setdefault((s.name, algorithm), []).append(r)
    con.commit()
    con.close()
    return folder, results


FLIGHT_SCENARIO = """
name = "two-drones"
description = "two drones, one tower, one moving sphere (test fixture)"
[bounds]
x = [0, 400]
y = [0, 400]
z = [40, 120]
[[missions]]
start = [50, 50, 80]
goal = [350, 250, 80]
[[missions]]
start = [50, 350, 80]
goal = [350, 350, 80]
[[obstacles]]
center = [200, 120]
radius = 25
height = 150
[[moving_obstacles]]
start = [200, 200, 80]
goal = [200, 400, 80]
radius = 30
speed = 10
"""


def _integrate(start, psi0, yaw_rate, v, dt, steps):
    """SPEC 4 kinematics with gamma = 0: x' = v cos(psi), y' = v sin(psi), psi' = yaw_rate."""
    psi = psi0 + yaw_rate * dt * np.arange(steps + 1)
    dx = v * np.cos(psi[:-1]) * dt
    dy = v * np.sin(psi[:-1]) * dt
    xyz = np.empty((steps + 1, 3))
    xyz[0] = start
    xyz[1:, 0] = start[0] + np.cumsum(dx)
    xyz[1:, 1] = start[1] + np.cumsum(dy)
    xyz[:, 2] = start[2]
    return xyz, psi


def make_flight(path, dt=0.1):
    """Write a flight JSON: drone 0 flies straight to its goal, drone 1 hits the moving sphere.

    Returns the dict written (with the collision time found on the time grid).
    """
    s = parse_scenario(FLIGHT_SCENARIO, source="two-drones")
    D = s.drone.diameter
    sphere = s.moving_obstacles[0]
    v = 10.0
    drones = []
    # drone 0: straight line start -> goal at v (constant heading)
    a, b = np.array(s.missions[0].start), np.array(s.missions[0].goal)
    dist = float(np.linalg.norm(b - a))
    steps = int(np.ceil(dist / (v * dt)))
    psi0 = float(np.arctan2(b[1] - a[1], b[0] - a[0]))
    xyz0, psi_0 = _integrate(a, psi0, 0.0, v, dt, steps)
    # drone 1: eastwards with a slight left turn until it meets the sphere
    a1 = np.array(s.missions[1].start)
    xyz1, psi_1 = _integrate(a1, 0.0, 0.002, v, dt, 400)
    t1 = dt * np.arange(xyz1.shape[0])
    gap = np.linalg.norm(xyz1 - sphere.position(t1), axis=1) - sphere.radius - D / 2
    hit = int(np.argmax(gap <= 0.0))
    assert gap[hit] <= 0.0, "fixture: drone 1 should meet the sphere"
    xyz1, psi_1, t1 = xyz1[: hit + 1], psi_1[: hit + 1], t1[: hit + 1]
    t0 = dt * np.arange(xyz0.shape[0])
    t_end = max(t0[-1], t1[-1])
    t_grid = dt * np.arange(int(round(t_end / dt)) + 1)

    def drone(i, xyz, psi, t, status, collision):
        seg = np.diff(xyz, axis=0)
        return {
            "mission": i,
            "global_path": [list(s.missions[i].start), ((np.array(s.missions[i].start)
                                                         + np.array(s.missions[i].goal)) / 2).tolist(),
                            list(s.missions[i].goal)],
            "trajectory": {"t": t.tolist(), "xyz": xyz.tolist(), "psi": psi.tolist(),
                           "gamma": [0.0] * t.size, "v": [v] * t.size},
            "status": status, "success": status == "success", "collision": collision,
            "flown_length": float(np.linalg.norm(seg, axis=1).sum()),
            "smoothness": float(np.abs(np.diff(psi)).sum()),
            "min_clearance": 10.0,
            "time_to_goal": float(t[-1]) if status == "success" else None,
            "cycle_ms": {"median": 4.2, "max": 9.1},
            "events": [{"time": 1.0, "kind": "brake"}],
        }

    data = {
        "format": "swarmpath.flight/1", "scenario": s.name, "scenario_definition": s.to_toml(),
        "planner": "ipsoboa", "local": "idwa", "heading_adapt": "sentence", "seed": 0,
        "params": {"population": 8, "iterations": 5}, "dt": dt, "time_limit": 60.0, "version": "test",
        "drones": [
            drone(0, xyz0, psi_0, t0, "success", None),
            drone(1, xyz1, psi_1, t1, "collision", {"with": "moving_obstacles[0]", "time": float(t1[-1])}),
        ],
        "moving_obstacles": [{"radius": sphere.radius, "t": t_grid.tolist(),
                              "xyz": sphere.position(t_grid).tolist()}],
    }
    path.write_text(json.dumps(data))
    return data
