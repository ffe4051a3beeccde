"""Flying a fleet plan with the local planner (docs/fleet.md, "Flying a fleet plan").

Each drone tracks its path with DWA / IDWA as ``swarmpath fly`` does (``swarmpath.dynamic``),
and keeps to its planned times:

* it waits at its start (hovering) until its departure, less ``tau / 2``;
* its speed limit each cycle is the speed of its *kinematic reference* plus a correction for
  how far ahead or behind of it the drone is. The reference is the planned arc length along
  the path averaged over a window of ``tau = speed / (0.7 accel_max)`` seconds: the plan's
  instantaneous starts and stops become ramps the drone can fly (at 70 % of its acceleration),
  never more than ``speed tau / 8`` metres from the plan;
* the local planner still sees everything (other drones, spheres, volumes) and may deviate.

What the local planner did is measured, per drone: the cycles in which its command differs
from the command it would have chosen with nothing around (the *interventions*: plain path
following at the same speed limit, an empty world), the brakes, and the deviation of the
flown position from the planned one at the same instant. The flight's minimum separation is
the exact closest approach of the flown trajectories (linear between the 10 Hz samples).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

__all__ = ["FleetSchedule", "fly_fleet", "fly_independent", "flight_separation", "fleet_flight_summary"]

ACCEL_SHARE = 0.7  # of dynamics.accel_max: the reference's ramps leave the rest to the tracker
GAIN = 0.8  # 1/s: speed limit correction per metre ahead or behind of the reference


class FleetSchedule:
    """The hook ``swarmpath.dynamic.simulate.fly`` takes to keep each drone to its timed plan."""

    def __init__(self, plan, scenario) -> None:
        from swarmpath.dynamic.dwa import LocalPlanner, World

        self.plan = plan
        self.scenario = scenario
        dyn = scenario.dynamics
        self.dyn = dyn
        v = plan.settings.speed
        self.tau = max(v / (ACCEL_SHARE * dyn.accel_max), dyn.dt)
        self._LocalPlanner = LocalPlanner
        self._empty = World(cyl_xy=np.zeros((0, 2)), cyl_r=np.zeros(0), cyl_h=np.zeros(0), sph_c=np.zeros((0, 3)),
                            sph_v=np.zeros((0, 3)), sph_r=np.zeros(0))
        self.ref = []
        self.records = []
        for d in plan.drones:
            tr = d.trajectory
            s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(tr.xyz, axis=0), axis=1))])
            # past the arrival the reference goes on at the last leg's speed: the drone reaches its
            # goal at speed and lands there (it leaves the airspace), it does not slow down for it
            last = (s[-1] - s[-2]) / (tr.t[-1] - tr.t[-2]) if len(s) > 1 and tr.t[-1] > tr.t[-2] else 0.0
            t_ref = np.append(tr.t, tr.t[-1] + self.tau)
            self.ref.append((t_ref, np.append(s, s[-1] + last * self.tau)))
            self.records.append({"interventions": 0, "decisions": 0, "brakes": 0, "capped": 0,
                                 "departure": float(d.departure), "planned_arrival": float(d.arrival)})
        self._planners: dict = {}

    def _s(self, i: int, t: float) -> float:
        """The kinematic reference's arc length at ``t`` (the plan's, averaged over tau)."""
        times, s = self.ref[i]
        h = 0.5 * self.tau
        grid = np.linspace(t - h, t + h, 41)
        return float(np.mean(np.interp(grid, times, s)))

    def _v(self, i: int, t: float) -> float:
        times, s = self.ref[i]
        h = 0.5 * self.tau
        return float((np.interp(t + h, times, s) - np.interp(t - h, times, s)) / self.tau)

    def departed(self, i: int, t: float) -> bool:
        return t >= self.records[i]["departure"] - 0.5 * self.tau

    def planner(self, i: int, t: float, progress: float, state, default):
        """The planner of this cycle: ``default`` with its speed limit lowered to the reference's
        speed plus ``GAIN`` x the metres the drone is behind (never below what one period of
        braking reaches)."""
        dyn = self.dyn
        t_next = t + dyn.dt
        cap = self._v(i, t_next) + GAIN * (self._s(i, t_next) - progress)
        cap = min(dyn.v_max, max(cap, float(state[5]) - dyn.accel_max * dyn.dt, 0.0))
        if cap >= dyn.v_max - 1e-9:
            return default
        self.records[i]["capped"] += 1
        key = round(cap, 2)
        pl = self._planners.get(key)
        if pl is None:
            pl = self._LocalPlanner(self.scenario, local=default.local, heading_adapt=default.heading_adapt,
                                    dynamics=dataclasses.replace(dyn, v_max=max(key, 1e-3), v_min=0.0))
            if len(self._planners) > 400:
                self._planners.clear()
            self._planners[key] = pl
        return pl

    def note(self, i: int, t: float, state, rates, target, decision, chooser, goal) -> None:
        """Count the decision, and whether the world changed it (an intervention)."""
        rec = self.records[i]
        rec["decisions"] += 1
        rec["brakes"] += bool(decision.braked)
        free = chooser.choose(state, rates, target, self._empty, goal=goal)
        if decision.braked or not np.allclose(free.control, decision.control, atol=1e-9):
            rec["interventions"] += 1

    def report(self, i: int) -> dict:
        rec = dict(self.records[i])
        n = rec["decisions"]
        rec["fraction"] = rec["interventions"] / n if n else None
        return rec


def _trajectories(flight):
    """The flown trajectories (10 Hz samples, linear in between) as fleet Trajectories."""
    from swarmpath.fleet.trajectories import Trajectory

    return [Trajectory(np.asarray(d["trajectory"]["t"]), np.asarray(d["trajectory"]["xyz"])) for d in flight["drones"]]


def flight_separation(flight, scenario, separation: float) -> dict:
    """The exact closest approach of the flown trajectories: minimum separation (which drones,
    when), pairs that came closer than ``separation``, and the smallest sphere margin."""
    from swarmpath.fleet.deconflict import check_trajectories
    from swarmpath.fleet.trajectories import sphere_trajectory

    trajs = _trajectories(flight)
    until = max(tr.end for tr in trajs) + 1.0
    spheres = [sphere_trajectory(m, until) for m in scenario.moving_obstacles]
    check = check_trajectories(trajs, separation, spheres, [m.radius for m in scenario.moving_obstacles],
                               scenario.drone.diameter)
    return {"min_separation": check["min_separation"], "sphere_margin": check["sphere_margin"],
            "pairs_closer": sum("drones" in c for c in check["conflicts"]),
            "sphere_conflicts": sum("sphere" in c for c in check["conflicts"])}


def _deviation(flight, plan) -> None:
    """Per drone: how far the flown position was from the planned one at the same instant."""
    for d, pd in zip(flight["drones"], plan.drones):
        t = np.asarray(d["trajectory"]["t"])
        xyz = np.asarray(d["trajectory"]["xyz"])
        planned = pd.trajectory.position(t)
        dev = np.linalg.norm(xyz - planned, axis=1)
        d.setdefault("schedule", {})
        d["schedule"]["max_deviation"] = float(dev.max())
        d["schedule"]["median_deviation"] = float(np.median(dev))


def _long_enough(scenario, plan):
    """The scenario with a time limit covering the latest planned arrival (plus a minute)."""
    dyn = scenario.dynamics
    need = max(d.arrival for d in plan.drones) + 60.0
    if dyn.time_limit >= need:
        return scenario
    return scenario.replace(dynamics=dataclasses.replace(dyn, time_limit=float(math.ceil(need))))


def fly_fleet(scenario, plan, local: str = "idwa", heading_adapt: "str | None" = None) -> dict:
    """Fly a fleet plan (every drone on its timed trajectory, the local planner on guard): a
    ``swarmpath.flight/1`` dict with, per drone, ``schedule`` (interventions, brakes, deviation
    from the plan) and, for the flight, ``fleet`` (the flown minimum separation)."""
    from swarmpath.dynamic.simulate import fly

    scenario = _long_enough(scenario, plan)
    schedule = FleetSchedule(plan, scenario)
    flight = fly(scenario, [d.path for d in plan.drones], local=local, heading_adapt=heading_adapt,
                 schedule=schedule)
    _deviation(flight, plan)
    flight["fleet"] = dict(flight_separation(flight, scenario, plan.settings.separation), planned=True,
                           separation=plan.settings.separation)
    flight["time_limit"] = scenario.dynamics.time_limit
    flight["scenario_definition"] = scenario.to_toml()
    return flight


def fly_independent(scenario, paths, separation: float, local: str = "idwa", heading_adapt=None) -> dict:
    """The independent plans flown at once (``swarmpath fly`` as it is), with the same measures:
    interventions against plain path following, and the flown minimum separation."""
    from swarmpath.dynamic.simulate import fly

    counter = _Counter(scenario)
    flight = fly(scenario, list(paths), local=local, heading_adapt=heading_adapt, schedule=counter)
    flight["fleet"] = dict(flight_separation(flight, scenario, separation), planned=False, separation=separation)
    return flight


class _Counter(FleetSchedule):
    """A schedule that keeps no times (every drone leaves at once, at full speed) and only counts."""

    def __init__(self, scenario) -> None:  # noqa: D107 - no plan
        from swarmpath.dynamic.dwa import World

        self.scenario = scenario
        self.dyn = scenario.dynamics
        self._empty = World(cyl_xy=np.zeros((0, 2)), cyl_r=np.zeros(0), cyl_h=np.zeros(0), sph_c=np.zeros((0, 3)),
                            sph_v=np.zeros((0, 3)), sph_r=np.zeros(0))
        self.records = [{"interventions": 0, "decisions": 0, "brakes": 0, "capped": 0}
                        for _ in scenario.missions]

    def departed(self, i, t) -> bool:
        return True

    def planner(self, i, t, progress, state, default):
        return default


def fleet_flight_summary(flight) -> str:
    """Per drone: status, interventions, brakes, deviation; then the flown minimum separation."""
    lines = [f"{'drone':>5} {'status':>10} {'t goal s':>8} {'planned s':>9} {'interventions':>13} {'brakes':>6} "
             f"{'max dev m':>9} {'clear m':>8}"]
    for d in flight["drones"]:
        sc = d.get("schedule", {})
        tg = f"{d['time_to_goal']:.1f}" if d["time_to_goal"] is not None else "-"
        pa = f"{sc['planned_arrival']:.1f}" if "planned_arrival" in sc else "-"
        dev = f"{sc['max_deviation']:.1f}" if "max_deviation" in sc else "-"
        mc = f"{d['min_clearance']:.2f}" if d["min_clearance"] is not None else "-"
        lines.append(f"{d['mission']:>5} {d['status']:>10} {tg:>8} {pa:>9} "
                     f"{sc.get('interventions', 0):>6}/{sc.get('decisions', 0):<6} {sc.get('brakes', 0):>6} "
                     f"{dev:>9} {mc:>8}")
    f = flight.get("fleet", {})
    ms = f.get("min_separation")
    if ms:
        lines.append(f"flown minimum separation {ms['distance']:.2f} m (drones {ms['drones'][0]} and "
                     f"{ms['drones'][1]} at t = {ms['time']:.1f} s); {f['pairs_closer']} pairs closer than "
                     f"{f['separation']:g} m")
    sm = f.get("sphere_margin")
    if sm:
        lines.append(f"flown sphere margin {sm['margin']:.2f} m beyond radius + D (drone {sm['drone']}, "
                     f"moving_obstacles[{sm['sphere']}])")
    return "\n".join(lines)
