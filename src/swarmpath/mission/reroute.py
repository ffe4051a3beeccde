"""Repair a mission: keep the legs that are clear, replan only the ones that are not (docs/check.md).

1. :func:`~swarmpath.mission.check.check_path` marks the legs with an error (a waypoint out of
   the band marks both of its legs, so it is replaced too).
2. Runs of consecutive bad legs are merged; each run is widened to the nearest **anchors**: kept
   points that are clear themselves (a zero-length leg there has no error, and the scenario takes
   them as a start or goal). Only plain waypoints (``MissionPoint.movable``) are replaced; any
   other item (take-off, landing, return, loiter, a complex item's waypoints, a plan's start and
   goal) is kept and splits a run. A run whose legs are climbs or descents, or that no anchor
   closes, cannot be repaired.
3. Each run is planned with ``auto`` (:func:`swarmpath.plan`) on the scenario with the run's
   anchors as start and goal (``Scenario.replace(missions=...)``).
4. The mission's altitudes are kept where they can be: each new waypoint is moved to the
   altitude the mission would have there (interpolated between the anchors along the new path, in
   the scenario's altitude reference) when its legs stay clear and their threat (the cost's F2:
   volumes' danger bands and radars) does not grow, else as near to it as that holds (bisection
   from the planner's altitude, :data:`ALTITUDE_STEPS`); then a new waypoint is dropped when the leg
   that replaces its two legs is clear and no more threatening than they were. So the repair
   keeps the planner's margins and adds as few waypoints as it can.
5. The repaired path is checked again with the same checker.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from swarmpath.mission.check import check_path, checker_for, errors

__all__ = ["RerouteResult", "Run", "reroute", "ALTITUDE_STEPS"]

ALTITUDE_STEPS = 12
"""Bisection steps from the planner's altitude of a new waypoint toward the mission's (1/4096 of
the difference)."""


@dataclass
class Run:
    """One run of bad legs: the anchors ``s < e`` (point indices), the legs it covers, and how it
    ended: ``repaired`` (new points ``xyz``), ``no route`` (start and goal walled in),
    ``infeasible`` (the planner found no clear path), ``unrepairable`` (``reason``)."""

    s: int
    e: int
    legs: list
    status: str = "pending"
    xyz: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    reason: str = ""
    evaluations: int = 0


@dataclass
class RerouteResult:
    """The runs and the repaired path: ``points`` ENU and ``terminal`` per leg."""

    runs: list
    points: np.ndarray
    terminal: np.ndarray
    before: list
    after: list
    seconds: float

    @property
    def edits(self) -> list:
        from swarmpath.mission.write import Edit

        return [Edit(r.s, r.e, r.xyz) for r in self.runs if r.status == "repaired"]

    @property
    def status(self) -> str:
        """``clean`` (nothing to do), ``repaired``, ``no route`` or ``not flyable``."""
        if not errors(self.before):
            return "clean"
        if not errors(self.after):
            return "repaired"
        if any(r.status == "no route" for r in self.runs):
            return "no route"
        return "not flyable"

    @property
    def evaluations(self) -> int:
        return sum(r.evaluations for r in self.runs)


def _anchor_ok(scenario, p) -> bool:
    """A point the planner can start or end at: clear itself, and valid as a mission's start."""
    if errors(check_path(scenario, np.array([p, p]))):
        return False
    from swarmpath.scenario import ScenarioError

    ref = _decision(scenario, np.asarray(p, dtype=float)[None])[0]
    try:
        _with_mission(scenario, ref, ref)
    except ScenarioError:
        return False
    return True


def _decision(scenario, pts) -> np.ndarray:
    """ENU -> the scenario's altitude reference (the decision vector's z)."""
    pts = np.array(pts, dtype=float)
    if scenario.terrain is not None and scenario.altitude_reference == "ground":
        pts[..., 2] -= scenario.terrain.height(pts[..., 0], pts[..., 1])
    return pts


def _enu(scenario, pts) -> np.ndarray:
    pts = np.array(pts, dtype=float)
    if scenario.terrain is not None and scenario.altitude_reference == "ground":
        pts[..., 2] += scenario.terrain.height(pts[..., 0], pts[..., 1])
    return pts


def _with_mission(scenario, start, goal):
    from swarmpath.scenario import Mission

    return scenario.replace(missions=(Mission(tuple(float(v) for v in start), tuple(float(v) for v in goal)),))


def _runs(scenario, mission, bad) -> list:
    """Runs of bad legs widened to their anchors (module docstring, step 2)."""
    pts = mission.xyz
    M = len(pts)
    ok_cache = {}

    def anchor(i):
        if i not in ok_cache:
            ok_cache[i] = _anchor_ok(scenario, pts[i])
        return ok_cache[i]

    movable = [p.movable for p in mission.points]
    runs = []
    j = 0
    S = M - 1
    while j < S:
        if not bad[j]:
            j += 1
            continue
        k = j
        while k + 1 < S and bad[k + 1]:
            k += 1
        runs.append([j, k + 1])
        j = k + 1
    out = []
    for s, e in runs:
        # split at kept (not movable) points inside the run
        cuts = [s] + [i for i in range(s + 1, e) if not movable[i]] + [e]
        for a, b in zip(cuts[:-1], cuts[1:]):
            out.append([a, b])
    widened = []
    for s, e in out:
        reason = ""
        while not anchor(s) and s > 0 and movable[s]:
            s -= 1
        while not anchor(e) and e < M - 1 and movable[e]:
            e += 1
        if not anchor(s):
            reason = f"its first point ({mission.points[s].label}) is not clear and cannot be moved"
        elif not anchor(e):
            reason = f"its last point ({mission.points[e].label}) is not clear and cannot be moved"
        widened.append([s, e, reason])
    # merge runs that now overlap or touch through a removed point
    merged = []
    for s, e, reason in sorted(widened):
        if merged and s < merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], e)
            merged[-1][2] = merged[-1][2] or reason
        else:
            merged.append([s, e, reason])
    result = []
    for s, e, reason in merged:
        legs = list(range(s, e))
        run = Run(s, e, legs)
        if any(mission.terminal[j] for j in legs if bad[j]):
            run.status, run.reason = "unrepairable", "a climb or descent is in the way"
        elif reason:
            run.status, run.reason = "unrepairable", reason
        result.append(run)
    return result


def _threats(cost, pts) -> np.ndarray:
    """Per leg of the ENU path ``pts``: the cost's threat F2 of the leg alone."""
    return cost.segment_terms(cost.from_enu(pts)).threat


def _polish(scenario, cost, path, z_target) -> np.ndarray:
    """Step 4 of the module docstring on one planned run ``path`` (ENU, anchors at both ends)."""
    checker = checker_for(scenario)
    path = np.array(path, dtype=float)

    def clear(p):
        return not checker.bad_legs(p).any()

    n = len(path)
    # altitudes: the mission's where the legs stay clear and no more threatened, else the nearest to
    # it found by bisection from the planner's (which is both)
    for i in range(1, n - 1):
        limit = _threats(cost, path[i - 1:i + 2]).sum() + 1e-9

        def fits(z):
            window = path[i - 1:i + 2].copy()
            window[1, 2] = z
            return clear(window) and _threats(cost, window).sum() <= limit

        target = _enu(scenario, np.array([[path[i, 0], path[i, 1], z_target[i]]]))[0, 2]
        if fits(target):
            path[i, 2] = target
            continue
        planned = good = path[i, 2]
        bad = target
        for _ in range(ALTITUDE_STEPS):
            mid = 0.5 * (good + bad)
            if fits(mid):
                good = mid
            else:
                bad = mid
        # to a tenth of a metre in the altitude reference, away from the mission's when that still fits
        ground = path[i, 2] - _decision(scenario, path[i:i + 1])[0, 2]
        step = 0.1 if planned > target else -0.1
        rounded = ground + step * np.ceil((good - ground) / step - 1e-9)
        path[i, 2] = rounded if fits(rounded) else good
    # fewer waypoints: drop one when the straight leg is clear and no more threatened
    keep = list(range(n))
    changed = True
    while changed:
        changed = False
        for k in range(1, len(keep) - 1):
            a, m, b = path[keep[k - 1]], path[keep[k]], path[keep[k + 1]]
            straight = np.array([a, b])
            if clear(straight) and _threats(cost, straight)[0] <= _threats(cost, np.array([a, m, b])).sum() + 1e-9:
                del keep[k]
                changed = True
                break
    return path[keep]


def _mission_altitudes(scenario, path, za, zb) -> np.ndarray:
    """The mission's altitude along ``path`` (ENU): linear from the first anchor's to the last's,
    by horizontal distance, in the scenario's altitude reference."""
    d = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path[:, :2], axis=0).T))])
    f = d / d[-1] if d[-1] > 0 else np.linspace(0.0, 1.0, len(path))
    return za + f * (zb - za)


def reroute(scenario, mission, seed: int = 0, evaluations: "int | None" = None) -> RerouteResult:
    """Replan the legs of ``mission`` (:class:`~swarmpath.mission.read.Mission`) that are not clear
    in ``scenario``, keep the others (module docstring). ``seed`` and ``evaluations``: the ``auto``
    planner's, for each run."""
    import swarmpath
    from swarmpath.cost import PathCost

    t0 = time.perf_counter()
    pts = mission.xyz
    before = check_path(scenario, pts, mission.terminal)
    checker = checker_for(scenario)
    bad = checker.bad_legs(pts, mission.terminal)
    runs = _runs(scenario, mission, bad) if bad.any() else []
    cost = PathCost(scenario)
    for run in runs:
        if run.status != "pending":
            continue
        a, b = pts[run.s], pts[run.e]
        ref = _decision(scenario, np.array([a, b]))
        sub = _with_mission(scenario, ref[0], ref[1])
        result = swarmpath.plan(sub, seed=seed, evaluations=evaluations)
        run.evaluations = int(result.evaluations)
        if result.route_exists is False:
            run.status, run.reason = "no route", (f"{mission.points[run.s].label} and {mission.points[run.e].label} "
                                                  "are separated by volumes that cannot be flown over or under")
            continue
        path = np.array(result.waypoints, dtype=float)
        path[0], path[-1] = a, b  # the anchors exactly as the mission has them
        if checker.bad_legs(path).any():
            run.status, run.reason = "infeasible", "the planner found no clear path between its anchors"
            continue
        path = _polish(scenario, cost, path, _mission_altitudes(scenario, path, ref[0, 2], ref[1, 2]))
        run.status, run.xyz = "repaired", path[1:-1]
    from swarmpath.mission.write import Edit, apply_edits

    edits = [Edit(r.s, r.e, r.xyz) for r in runs if r.status == "repaired"]
    new_pts = apply_edits(pts, edits)
    new_terminal = _apply_terminal(mission.terminal, edits)
    after = check_path(scenario, new_pts, new_terminal)
    return RerouteResult(runs, new_pts, new_terminal, before, after, time.perf_counter() - t0)


def _apply_terminal(terminal, edits) -> np.ndarray:
    """Per leg of the edited path, whether it is a climb or descent (new legs are not)."""
    out, at = [], 0
    for e in sorted(edits, key=lambda e: e.s):
        out.extend(terminal[at:e.s].tolist())
        out.extend([False] * (len(e.xyz) + 1))
        at = e.e
    out.extend(terminal[at:].tolist())
    return np.array(out, dtype=bool)
