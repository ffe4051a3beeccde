"""Small, format-conformant inputs for the report tests.

- a campaign results folder written by the real campaign engine (population 8, a few
  iterations), with a failed run raised by the runner;
- a flight JSON (``swarmpath.flight/1``) from a short made-up trajectory that is
  integrated with the kinematics of docs/model.md §4.1, with a moving sphere taken from the
  scenario's own :class:`~swarmpath.scenario.MovingObstacle` and a collision found from
  the two tracks.
"""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np

from swarmpath.bench.campaign import Runner, SerialExecutor, make_tasks, run_campaign, static_runner
from swarmpath.bench.dynamic import DYNAMIC_TABLE, dynamic_runner
from swarmpath.bench.storage import DB_NAME, RUNS_TABLE, CampaignDB, read_runs
from swarmpath.scenario import load_scenario, parse_scenario

from helpers import TINY_DYNAMIC

def _failing_static_runner(task, settings, ss):
    """The campaign's own static runner, except that the runs named in settings["fail"] raise."""
    if [task.algorithm, task.run] in settings["fail"]:
        raise ValueError("made up for the test")
    return static_runner(task, settings, ss)


def make_campaign(folder, scenarios=("static-1",), algorithms=("pso", "ipsoboa"), runs=3,
                  population=8, iterations=6, waypoints=4, failed=1):
    """A real campaign (``swarmpath.bench`` engine, static runner) written to ``folder``;
    the last ``failed`` runs of the first algorithm raise and are stored as failed.

    Returns ``(folder, results)`` where ``results[(scenario, algorithm)]`` lists the 'ok' runs
    in run order, each with ``cost.total``, ``waypoints``, ``curve`` and ``feasible`` read back
    with the campaign's own reader (``swarmpath.bench.storage.read_runs``).
    """
    folder.mkdir(parents=True, exist_ok=True)
    fail = [[algorithms[0], r] for r in range(runs - failed, runs)]
    runner = Runner("static", RUNS_TABLE, _failing_static_runner)
    tasks = make_tasks({n: load_scenario(n).to_toml() for n in scenarios}, algorithms, runs)
    settings = {"runner": "static", "population": population, "iterations": iterations,
                "waypoints": waypoints, "seed": 0, "fail": fail}
    with CampaignDB(folder / DB_NAME, RUNS_TABLE) as db:
        run_campaign(db, runner, tasks, settings, 0, executor=SerialExecutor())
    results = {}
    for row in sorted(read_runs(folder), key=lambda r: (r["scenario"], r["algorithm"], r["run"])):
        if row["status"] != "ok":
            continue
        results.setdefault((row["scenario"], row["algorithm"]), []).append(SimpleNamespace(
            cost=SimpleNamespace(total=row["cost_total"]), waypoints=np.asarray(row["waypoints"]),
            curve=np.asarray(row["curve"]), feasible=bool(row["feasible"])))
    return folder, results


def _failing_dynamic_runner(task, settings, ss):
    """The campaign's own dynamic runner, except that the runs named in settings["fail"] raise."""
    if [task.algorithm, task.run] in settings["fail"]:
        raise ValueError("made up for the test")
    return dynamic_runner(task, settings, ss)


def make_dynamic_campaign(folder, combos=("ipsoboa-idwa", "ipsoboa-dwa"), runs=3, failed=0):
    """A real dynamic campaign (``swarmpath bench --dynamic``'s runner, tiny global planners) on the
    one-drone scenario ``tiny-dynamic`` written to ``folder`` (created if needed, added to an
    existing ``runs.sqlite``); the last ``failed`` runs of the first combination raise.

    Returns ``(folder, rows)``, the rows read back with the campaign's own reader.
    """
    folder.mkdir(parents=True, exist_ok=True)
    fail = [[combos[0], r] for r in range(runs - failed, runs)]
    runner = Runner("dynamic", DYNAMIC_TABLE, _failing_dynamic_runner)
    tasks = make_tasks({"tiny-dynamic": parse_scenario(TINY_DYNAMIC).to_toml()}, combos, runs)
    settings = {"runner": "dynamic", "population": 6, "iterations": 3, "waypoints": 3, "seed": 0, "fail": fail}
    with CampaignDB(folder / DB_NAME, DYNAMIC_TABLE) as db:
        run_campaign(db, runner, tasks, settings, 0, executor=SerialExecutor())
    return folder, read_runs(folder, DYNAMIC_TABLE)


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
    """docs/model.md §4.1 kinematics with gamma = 0: x' = v cos(psi), y' = v sin(psi), psi' = yaw_rate."""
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
            # one decision per step; drone 0 says IDWA parted from DWA in 3 of them, drone 1 flew DWA
            "idwa_differs": {"cycles": 3, "decisions": t.size - 1, "fraction": 3 / (t.size - 1)} if i == 0 else None,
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
