"""Several drones at 10 Hz among moving spheres (docs/model.md §4.5).

Each drone gets a global path from one of the six optimizers (``swarmpath.plan``, static
obstacles only: the optimizers' cost knows nothing of the moving spheres), then tracks it
with DWA or IDWA. All drones decide from the same snapshot of the world, then all move
(synchronous, so the order of drones does not matter). Other drones are predicted like the
moving spheres: constant velocity, radius D/2.

Every flight ends: ``success`` (within ``goal_tolerance`` of the goal: the drone lands and
leaves the airspace), ``collision`` (drone surface touches a static volume, a sphere, another
drone or the terrain; the drone is removed) or ``timeout`` (still flying at ``time_limit``). The loop runs
at most ``ceil(time_limit / dt)`` cycles.

The static volumes are every obstacle and no-fly zone of the scenario, cylinders and polygon
prisms, each between its floor and ceiling (``Scenario.vertical_extent`` in ENU z): the local
planner's world, the collision check and the clearance metric all measure the distance to the
solid (docs/dynamic.md, "Static volumes").
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from swarmpath.airspace.distance import PackedPrisms
from swarmpath.airspace.volumes import Cylinder, Prism
from swarmpath.dynamic.dwa import HEADING_ADAPT, LOCAL_PLANNERS, LocalPlanner, World
from swarmpath.dynamic.kinematics import direction, step
from swarmpath.dynamic.metrics import cycle_stats, flown_length, smoothness
from swarmpath.scenario import Scenario, load_scenario

__all__ = ["PathTracker", "fly", "plan_global_paths", "simulate", "plan_seeds", "flight_summary"]


class PathTracker:
    """Progress along a global path (arc length, never decreasing) and its lookahead point."""

    def __init__(self, path, window: float = 80.0) -> None:
        pts = np.asarray(path, dtype=float)
        self.a = pts[:-1]
        self.ab = pts[1:] - pts[:-1]
        self.seg_len = np.linalg.norm(self.ab, axis=1)
        self.cum = np.concatenate([[0.0], np.cumsum(self.seg_len)])
        self.length = float(self.cum[-1])
        self.end = pts[-1]
        self.window = window
        self.s = 0.0

    def project(self, p) -> float:
        """Update and return the progress: the closest point of the path near the last progress."""
        p = np.asarray(p, dtype=float)
        l2 = self.seg_len**2
        t = np.clip(np.sum((p - self.a) * self.ab, axis=1) / np.where(l2 > 0, l2, 1.0), 0.0, 1.0)
        d = np.linalg.norm(self.a + t[:, None] * self.ab - p, axis=1)
        arc = self.cum[:-1] + t * self.seg_len
        near = (arc >= self.s - self.window) & (arc <= self.s + self.window)
        j = int(np.argmin(np.where(near, d, np.inf))) if near.any() else int(np.argmin(d))
        self.s = max(self.s, float(arc[j]))
        return self.s

    def point_at(self, s: float) -> np.ndarray:
        if s >= self.length or self.length == 0.0:
            return self.end.copy()
        s = max(s, 0.0)
        j = min(int(np.searchsorted(self.cum, s, side="right")) - 1, len(self.a) - 1)
        frac = (s - self.cum[j]) / self.seg_len[j] if self.seg_len[j] > 0 else 0.0
        return self.a[j] + frac * self.ab[j]

    def target(self, p, lookahead: float) -> np.ndarray:
        return self.point_at(self.project(p) + lookahead)


@dataclass
class _Drone:
    mission: int
    path: np.ndarray
    goal: np.ndarray
    tracker: PathTracker
    state: np.ndarray
    rates: np.ndarray = field(default_factory=lambda: np.zeros(2))
    t: list = field(default_factory=list)
    rows: list = field(default_factory=list)  # (x, y, z, psi, gamma, v)
    status: str = "flying"
    collision: "dict | None" = None
    time_to_goal: "float | None" = None
    min_clearance: float = math.inf
    min_ground_clearance: float = math.inf  # lowest height of the drone's centre above the terrain
    cycles: list = field(default_factory=list)
    events: list = field(default_factory=list)
    dwa_differs: int = 0  # IDWA cycles whose command plain DWA would not have chosen

    def record(self, t: float) -> None:
        self.t.append(t)
        self.rows.append(self.state.copy())


def _volume_labels(scenario: Scenario, shape) -> list[str]:
    """``obstacles[k]`` / ``no_fly_zones[k]`` of the scenario's volumes of type ``shape``, in
    the order of ``Scenario.cylinders`` / ``Scenario.prisms``."""
    return [f"{group}[{k}]" for group in ("obstacles", "no_fly_zones")
            for k, v in enumerate(getattr(scenario, group)) if isinstance(v, shape)]


def _surface_distances(p, scenario: Scenario, sph_c, sph_r, extents=None, prisms: "PackedPrisms | None" = None):
    """Distances (m) from point ``p`` to the static volumes and the spheres' surfaces, with labels.

    ``extents``: the cylinders' ``(floor, ceiling)`` in ENU z, in ``Scenario.cylinders`` order
    (default their own floor and height); every cylinder is listed. ``prisms``: the polygon
    volumes; of those only the ones that can be the nearest are listed (a box lower bound not
    above the smallest distance to a prism's first vertex), which is all the callers need.
    """
    out, labels = [], []
    k_all = 0
    for group, volumes in (("obstacles", scenario.obstacles), ("no_fly_zones", scenario.no_fly_zones)):
        for k, c in enumerate(volumes):
            if not isinstance(c, Cylinder):
                continue
            floor, top = (c.floor, c.height) if extents is None else extents[k_all]
            k_all += 1
            side = math.hypot(p[0] - c.center[0], p[1] - c.center[1]) - c.radius
            above = p[2] - top
            below = floor - p[2]
            if above > 0:
                out.append(math.hypot(max(side, 0.0), above))
            elif below > 0:
                out.append(math.hypot(max(side, 0.0), below))
            else:
                out.append(side)
            labels.append(f"{group}[{k}]")
    if prisms is not None and len(prisms):
        # an upper bound of the nearest prism's distance: the distance to some prism's first vertex
        first = prisms.edges[prisms.start[:-1], :2]
        gap = prisms.vertical_gap(p[2])
        upper = float(np.min(np.sqrt((first[:, 0] - p[0]) ** 2 + (first[:, 1] - p[1]) ** 2 + gap * gap)))
        cand = np.flatnonzero(prisms.box_distance(p[0], p[1], p[2]) <= upper)
        near = prisms.take(cand)
        out.extend(near.distance(p[0], p[1], p[2]).tolist())
        labels.extend(near.labels)
    if len(sph_r):
        d = np.linalg.norm(sph_c - p, axis=1) - sph_r
        out.extend(d.tolist())
        labels.extend(f"moving_obstacles[{k}]" for k in range(len(sph_r)))
    return np.asarray(out, dtype=float), labels


def fly(scenario, global_paths, local: str = "idwa", heading_adapt: "str | None" = None, schedule=None) -> dict:
    """Fly every mission of ``scenario`` along ``global_paths`` (one ``(M, 3)`` path per mission).

    ``schedule``: timed plans to keep to (``swarmpath.fleet.flight.FleetSchedule``, docs/fleet.md):
    drone i hovers at its start until ``schedule.departed(i, t)``; each cycle its planner is
    ``schedule.planner(i, t, progress, state, planner)`` (the same one with a lower speed limit
    when it is ahead of its times), ``schedule.note(...)`` sees its decision and
    ``schedule.report(i)`` goes into its record as ``schedule``.

    Returns ``{"t_end", "drones": [per-drone dict of the flight JSON], "moving_obstacles"}``.
    """
    scenario = load_scenario(scenario)
    dyn = scenario.dynamics
    if len(global_paths) != len(scenario.missions):
        raise ValueError(f"expected {len(scenario.missions)} global paths, got {len(global_paths)}")
    planner = LocalPlanner(scenario, local=local, heading_adapt=heading_adapt)
    D = scenario.drone.diameter
    cyl = scenario.cylinders
    cyl_xy = np.array([c.center for c in cyl], dtype=float).reshape(-1, 2)
    cyl_r = np.array([c.radius for c in cyl], dtype=float)
    # (floor, top) in ENU z: over terrain, heights above the ground stand on the ground at the axis
    extents = np.array([scenario.vertical_extent(c, "enu") for c in cyl], dtype=float).reshape(-1, 2)
    cyl_f, cyl_h = extents[:, 0].copy(), extents[:, 1].copy()
    prisms = PackedPrisms(scenario.prisms, [scenario.vertical_extent(v, "enu") for v in scenario.prisms],
                          _volume_labels(scenario, Prism))
    terrain = scenario.terrain
    moving = scenario.moving_obstacles
    mo_r = np.array([m.radius for m in moving], dtype=float)

    def moving_at(t):
        if not moving:
            return np.zeros((0, 3)), np.zeros((0, 3))
        return (np.array([m.position(t) for m in moving]), np.array([m.velocity(t) for m in moving]))

    drones = []
    for i, (m, path) in enumerate(zip(scenario.missions, global_paths)):
        path = np.asarray(path, dtype=float)
        tracker = PathTracker(path, window=dyn.lookahead)
        start = scenario.enu(m.start)
        first = tracker.point_at(dyn.lookahead)
        psi0 = math.atan2(first[1] - start[1], first[0] - start[0]) if np.any(first[:2] != start[:2]) else 0.0
        state = np.array([*start, psi0, 0.0, dyn.initial_speed])
        goal = scenario.enu(m.goal)
        d = _Drone(mission=i, path=path, goal=goal, tracker=tracker, state=state)
        d.record(0.0)
        drones.append(d)

    def check(t: float) -> None:
        """Clearances, contacts and arrivals of the flying drones at time t."""
        sph_c, _ = moving_at(t)
        flying = [d for d in drones if d.status == "flying"]
        hits = {}
        for d in flying:
            p = d.state[:3]
            dist, labels = _surface_distances(p, scenario, sph_c, mo_r, extents, prisms)
            if terrain is not None:  # the ground under the drone
                above = float(p[2] - terrain.height(p[0], p[1]))
                d.min_ground_clearance = min(d.min_ground_clearance, above)
                dist = np.append(dist, above)
                labels.append("terrain")
            for o in flying:
                if o is not d:
                    dist = np.append(dist, np.linalg.norm(o.state[:3] - p) - 0.5 * D)
                    labels.append(f"drone {o.mission}")
            if dist.size:
                clear = dist - 0.5 * D
                d.min_clearance = min(d.min_clearance, float(clear.min()))
                k = int(np.argmin(clear))
                if clear[k] < 0.0:
                    hits[d.mission] = labels[k]
        for d in flying:
            if d.mission in hits:
                d.status = "collision"
                d.collision = {"with": hits[d.mission], "time": t}
            elif np.linalg.norm(d.state[:3] - d.goal) <= dyn.goal_tolerance:
                d.status = "success"
                d.time_to_goal = t

    check(0.0)
    n_steps = int(math.ceil(dyn.time_limit / dyn.dt - 1e-9))
    t_end = 0.0
    for k in range(n_steps):
        flying = [d for d in drones if d.status == "flying"]
        if not flying:
            break
        t = k * dyn.dt
        sph_c, sph_v = moving_at(t)
        controls = []
        for d in flying:
            if schedule is not None and not schedule.departed(d.mission, t):
                controls.append(None)  # waits at its start: hovers, seen by the others
                continue
            started = time.perf_counter()
            others = [o for o in flying if o is not d]
            oc = np.array([o.state[:3] for o in others]).reshape(-1, 3)
            ov = np.array([o.state[5] * direction(o.state[3], o.state[4]) for o in others]).reshape(-1, 3)
            world = World(
                cyl_xy=cyl_xy, cyl_r=cyl_r, cyl_h=cyl_h,
                sph_c=np.concatenate([sph_c, oc]), sph_v=np.concatenate([sph_v, ov]),
                sph_r=np.concatenate([mo_r, np.full(len(others), 0.5 * D)]),
                cyl_f=cyl_f, prisms=prisms,
            )
            target = d.tracker.target(d.state[:3], dyn.lookahead)
            chooser = planner if schedule is None else schedule.planner(d.mission, t, d.tracker.s, d.state, planner)
            decision = chooser.choose(d.state, d.rates, target, world, goal=d.goal)
            if schedule is not None:
                schedule.note(d.mission, t, d.state, d.rates, target, decision, chooser, d.goal)
            d.cycles.append(time.perf_counter() - started)
            d.dwa_differs += bool(decision.dwa_differs)
            controls.append(decision)
            if decision.braked:
                last = d.events[-1] if d.events else None
                if last and last["kind"] == "brake" and abs(last["until"] - t) < 0.5 * dyn.dt:
                    last["cycles"] += 1
                    last["until"] = t + dyn.dt
                else:
                    d.events.append({"time": t, "kind": "brake", "cycles": 1, "until": t + dyn.dt,
                                     "v": float(decision.control[0]), "clearance": decision.clearance})
        for d, decision in zip(flying, controls):
            control = np.zeros(3) if decision is None else decision.control
            d.state = step(d.state if decision is not None else np.append(d.state[:5], 0.0), control, dyn.dt,
                           dyn.gamma_max)
            d.rates = np.asarray(control[1:], dtype=float)
            d.record((k + 1) * dyn.dt)
        t_end = (k + 1) * dyn.dt
        check(t_end)
    for d in drones:
        if d.status == "flying":
            d.status = "timeout"

    grid = dyn.dt * np.arange(int(round(t_end / dyn.dt)) + 1)
    out_drones = []
    for d in drones:
        rows = np.array(d.rows)
        t = np.array(d.t)
        out_drones.append({
            "mission": d.mission,
            "global_path": d.path.tolist(),
            "trajectory": {"t": t.tolist(), "xyz": rows[:, :3].tolist(), "psi": rows[:, 3].tolist(),
                           "gamma": rows[:, 4].tolist(), "v": rows[:, 5].tolist()},
            "status": d.status,
            "success": d.status == "success",
            "collision": d.collision,
            "flown_length": flown_length(rows[:, :3]),
            "smoothness": smoothness(scenario, t, rows[:, :3]),
            "min_clearance": d.min_clearance if math.isfinite(d.min_clearance) else None,
            **({"min_ground_clearance": d.min_ground_clearance} if terrain is not None else {}),
            "time_to_goal": d.time_to_goal,
            "cycle_ms": cycle_stats(d.cycles),
            "events": d.events,
            "idwa_differs": _differs_record(d) if local == "idwa" else None,
            **({"schedule": schedule.report(d.mission)} if schedule is not None else {}),
        })
    out_moving = [
        {"radius": m.radius, "t": grid.tolist(), "xyz": np.asarray(m.position(grid)).tolist()} for m in moving
    ]
    return {"t_end": t_end, "drones": out_drones, "moving_obstacles": out_moving}


def _differs_record(d: _Drone) -> dict:
    """How often IDWA's command differed from plain DWA's over the drone's decision cycles."""
    n = len(d.cycles)
    return {"cycles": d.dwa_differs, "decisions": n, "fraction": d.dwa_differs / n if n else None}


def plan_seeds(seed, n: int) -> list[int]:
    """One optimizer seed per drone from ``seed`` (an int or a ``numpy.random.SeedSequence``).

    Drone i uses child i of the sequence (``spawn_key + (i,)``), derived without mutating it.
    """
    ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(int(seed))
    return [
        int(np.random.SeedSequence(ss.entropy, spawn_key=tuple(ss.spawn_key) + (i,)).generate_state(1, np.uint64)[0]) >> 1
        for i in range(n)
    ]


def plan_global_paths(scenario, planner: str = "auto", seed=0, population: "int | None" = None, iterations: "int | None" = None,
                      waypoints: "int | None" = None, **params):
    """One :class:`~swarmpath.planner.PlanResult` per mission (static obstacles only)."""
    from swarmpath.planner import plan

    scenario = load_scenario(scenario)
    seeds = plan_seeds(seed, len(scenario.missions))
    return [
        plan(scenario, algorithm=planner, seed=s, population=population, iterations=iterations,
             waypoints=waypoints, mission=i, **params)
        for i, s in enumerate(seeds)
    ]


def simulate(scenario, planner: str = "auto", local: str = "idwa", heading_adapt: "str | None" = None,
             seed=0, population: "int | None" = None, iterations: "int | None" = None, waypoints: "int | None" = None, **params) -> dict:
    """Plan globally, fly, and return the flight JSON dict (``swarmpath.flight/1``)."""
    from swarmpath import __version__
    from swarmpath.dynamic.io import FLIGHT_FORMAT

    scenario = load_scenario(scenario)
    if local not in LOCAL_PLANNERS:
        raise ValueError(f"local planner must be one of {', '.join(LOCAL_PLANNERS)}, got {local!r}")
    if heading_adapt is not None and heading_adapt not in HEADING_ADAPT:
        raise ValueError(f"heading_adapt must be one of {', '.join(HEADING_ADAPT)}, got {heading_adapt!r}")
    if heading_adapt is not None and heading_adapt != scenario.dynamics.heading_adapt:
        import dataclasses

        scenario = scenario.replace(dynamics=dataclasses.replace(scenario.dynamics, heading_adapt=heading_adapt))
    plans = plan_global_paths(scenario, planner, seed, population, iterations, waypoints, **params)
    flight = fly(scenario, [p.waypoints for p in plans], local=local)
    seed_out = int(seed) if not isinstance(seed, np.random.SeedSequence) else {
        "entropy": int(seed.entropy), "spawn_key": list(seed.spawn_key)}
    return {
        "format": FLIGHT_FORMAT,
        "scenario": scenario.name,
        "scenario_definition": scenario.to_toml(),
        "planner": planner,
        "local": local,
        "heading_adapt": scenario.dynamics.heading_adapt if local == "idwa" else None,
        "seed": seed_out,
        "params": {
            "planner": dict(plans[0].params),
            "plan_seeds": [p.seed for p in plans],
            "global_plans": [{"mission": p.mission, "cost": p.cost.total, "length": p.path_length,
                              "feasible": p.feasible, "seconds": p.seconds} for p in plans],
            "dynamics": scenario.dynamics.as_dict(),
        },
        "dt": scenario.dynamics.dt,
        "time_limit": scenario.dynamics.time_limit,
        "version": __version__,
        "drones": flight["drones"],
        "moving_obstacles": flight["moving_obstacles"],
    }


def flight_summary(flight: dict) -> str:
    """A per-drone text table of a flight dict."""
    from swarmpath.words import heading_adapt_phrase

    reading = flight.get("heading_adapt")
    head = (f"scenario {flight['scenario']}  planner {flight['planner']}  local {flight['local']}"
            + (f" ({reading}: {heading_adapt_phrase(reading)})" if reading else "")
            + f"  seed {flight['seed']}")
    terrain = any("min_ground_clearance" in d for d in flight["drones"])
    lines = [head, f"{'drone':>5} {'status':>10} {'length m':>9} {'smooth':>7} {'clear m':>8} {'t goal s':>8} "
                   f"{'cyc med ms':>10} {'cyc max ms':>10} {'brakes':>6} {'vs dwa':>11}"
                   + (f" {'ground m':>8}" if terrain else "") + "  collision"]
    for d in flight["drones"]:
        col = f"{d['collision']['with']} at {d['collision']['time']:.1f} s" if d["collision"] else ""
        tg = f"{d['time_to_goal']:.1f}" if d["time_to_goal"] is not None else "-"
        mc = f"{d['min_clearance']:.2f}" if d["min_clearance"] is not None else "-"
        med = d["cycle_ms"]["median"]
        mx = d["cycle_ms"]["max"]
        diff = d.get("idwa_differs")
        vs = f"{diff['cycles']}/{diff['decisions']}" if diff else "-"
        lines.append(
            f"{d['mission']:>5} {d['status']:>10} {d['flown_length']:>9.1f} {d['smoothness']:>7.3f} {mc:>8} {tg:>8} "
            f"{(med or 0):>10.2f} {(mx or 0):>10.2f} {sum(e.get('cycles', 1) for e in d['events'] if e['kind'] == 'brake'):>6} {vs:>11}"
            + (f" {d['min_ground_clearance']:>8.2f}" if terrain else "") + f"  {col}"
        )
    return "\n".join(lines)
