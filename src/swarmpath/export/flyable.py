"""What an exported mission needs to be flyable, and why it is not (docs/export.md).

Shared by every format and by both ``swarmpath export`` and ``swarmpath plan --export``:

* :func:`volume_legs`: per volume (obstacles then no-fly zones, circles and polygons alike) and
  per leg of a polyline, the horizontal distance from the leg's ground track to the footprint
  and whether the volume counts for the leg the way the cost counts it (docs/model.md §2.3: the
  leg's lowest point below ``ceiling + D + C`` and its highest above ``floor - D - C``);
* :func:`fence_verdict`: the one rule deciding whether a volume goes into the QGroundControl
  geofence, for circles and polygons;
* :func:`flight_problems`: why a plan cannot be flown as planned (infeasible, out of the map,
  a takeoff or landing through a volume), empty when it can;
* :func:`space_out`: consecutive mission items closer than a minimum spacing merged, only where
  the re-costed polyline stays feasible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from swarmpath.planner import PlanResult
    from swarmpath.scenario import Scenario

__all__ = ["VolumeLegs", "volume_legs", "fence_verdict", "flight_problems", "space_out", "listed", "vertical_leg"]


@dataclass(frozen=True)
class VolumeLegs:
    """Volumes against the legs of a polyline: arrays ``(V, S)`` for V volumes and S legs."""

    labels: tuple  # how messages name each volume (obstacles[3], sources[0] way/1 "Name")
    volumes: tuple  # Scenario.volumes: obstacles first, then no-fly zones
    floor: np.ndarray  # (V,) ENU z, -inf: from the ground
    ceiling: np.ndarray  # (V,) ENU z, inf: unbounded
    distance: np.ndarray  # (V, S) horizontal distance from the leg's ground track to the footprint, 0 inside
    counts: np.ndarray  # (V, S) the cost counts the volume for the leg (not cleared vertically by D + C)
    over: np.ndarray  # (V, S) the leg's lowest point is at least D + C above the ceiling
    under: np.ndarray  # (V, S) the leg's highest point is at least D + C below the floor
    D: float
    C: float

    @property
    def collides(self) -> np.ndarray:
        """(V, S): within D of a footprint that counts: the cost's collision (docs/model.md §2.3)."""
        return self.counts & (self.distance <= self.D)

    @property
    def near(self) -> np.ndarray:
        """(V, S): the ground track comes within D + C of the footprint."""
        return self.distance <= self.D + self.C

    @property
    def enters(self) -> np.ndarray:
        """(V, S): the ground track touches or enters the footprint (a fence there would be crossed)."""
        return self.distance <= 0.0


def volume_legs(scenario: "Scenario", xyz) -> VolumeLegs:
    """Every volume of ``scenario`` against every leg of the ENU polyline ``xyz`` ``(M, 3)``.

    Heights are ENU (over terrain the volumes' floors and ceilings as
    :meth:`Scenario.vertical_extent` gives them in ENU, the lowest and highest ground under a
    polygon). Circles: the exact distance from the axis to the leg's projection minus the
    radius; polygons: shapely's exact distance to the footprint (holes and parts included). A
    volume counts as the flight check counts it, in every cost model (``PathCost.flight_check``)."""
    from swarmpath.airspace.volumes import Cylinder
    from swarmpath.geometry import point_segment_distance

    xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
    a, b = xyz[:-1], xyz[1:]
    S = a.shape[0]
    volumes = tuple(scenario.volumes)
    V = len(volumes)
    D, C = scenario.drone.diameter, scenario.drone.safety_distance
    distance = np.zeros((V, S))
    extent = np.array([scenario.vertical_extent(v, "enu") for v in volumes], dtype=float).reshape(V, 2)
    circles = [k for k, v in enumerate(volumes) if isinstance(v, Cylinder)]
    polygons = [k for k, v in enumerate(volumes) if not isinstance(v, Cylinder)]
    if circles and S:
        centres = np.array([volumes[k].center for k in circles], dtype=float)
        radii = np.array([volumes[k].radius for k in circles], dtype=float)
        d = point_segment_distance(centres, a[:, :2], b[:, :2])  # (S, K)
        distance[circles] = np.maximum(d.T - radii[:, None], 0.0)
    if polygons and S:
        import shapely

        legs = shapely.linestrings(np.stack([a[:, :2], b[:, :2]], axis=1))
        shapes = np.array([volumes[k].shapely() for k in polygons], dtype=object)
        distance[polygons] = shapely.distance(shapes[:, None], legs[None, :])
    low = np.minimum(a[:, 2], b[:, 2])[None, :]
    high = np.maximum(a[:, 2], b[:, 2])[None, :]
    floor, ceiling = extent[:, :1], extent[:, 1:]
    over = low >= ceiling + D + C
    under = high <= floor - D - C
    counts = ~(over | under)
    labels = tuple(scenario.volume_label(v) for v in volumes)
    return VolumeLegs(labels=labels, volumes=volumes, floor=extent[:, 0], ceiling=extent[:, 1], distance=distance,
                      counts=counts, over=over, under=under, D=float(D), C=float(C))


def fence_verdict(table: VolumeLegs, k: int) -> tuple[bool, str]:
    """Whether volume ``k`` goes into the geofence (a fence circle or polygon holds at every
    altitude), and why, by one rule for circles and polygons alike:

    * ``(True, "")``: no leg's ground track enters the footprint (the fence is never crossed);
    * ``(False, "over" | "under" | "over and under")``: the track enters it, and every leg whose
      track comes within D + C of the footprint stays at least D + C above its ceiling (or below
      its floor) along its whole length: the path passes it, and a fence would stop the drone;
    * ``(True, "enters")``: a leg entering the footprint is not that clear (the plan collides);
    * ``(True, "near")``: every leg entering the footprint clears it, but another leg within
      D + C of it does not: in doubt, kept (the drone will meet this fence where it flies over).
    """
    enters = table.enters[k]
    if not enters.any():
        return True, ""
    close = table.near[k] & table.counts[k]
    if close.any():
        return True, "enters" if (enters & table.counts[k]).any() else "near"
    over, under = (table.over[k] & enters).any(), (table.under[k] & enters).any()
    return False, "over and under" if over and under else "over" if over else "under"


def listed(labels, most: int = 5) -> str:
    """``a, b and c``; past ``most`` names, ``a, b, c, d, e and N more``."""
    labels = list(labels)
    if len(labels) > most:
        return ", ".join(labels[:most]) + f" and {len(labels) - most} more"
    return labels[0] if len(labels) == 1 else ", ".join(labels[:-1]) + " and " + labels[-1]


def _legs(indices) -> str:
    """``legs 9-10 and 10-11``: legs named by the waypoints (plan indices) at their ends."""
    names = [f"{i}-{i + 1}" for i in indices]
    return ("leg " if len(names) == 1 else "legs ") + listed(names, most=4)


def _indices(indices) -> str:
    """``3-9``, ``4, 5 and 7``: waypoint indices, runs of three or more as ranges."""
    runs, out = [], []
    for i in indices:
        if runs and i == runs[-1][-1] + 1:
            runs[-1].append(i)
        else:
            runs.append([i])
    for r in runs:
        out += [f"{r[0]}-{r[-1]}"] if len(r) >= 3 else [str(i) for i in r]
    return listed(out, most=6)


def _number(v: float) -> str:
    return f"{v:.6g}"


def vertical_leg(scenario: "Scenario", x: float, y: float, top: float) -> "tuple[np.ndarray, VolumeLegs]":
    """The vertical leg from the ground at ``(x, y)`` up to ENU height ``top`` (a takeoff at
    home, a landing at the goal), and its table against every volume."""
    ground = float(scenario.ground(x, y))
    leg = np.array([[x, y, ground], [x, y, max(top, ground)]], dtype=float)
    return leg, volume_legs(scenario, leg)


def flight_problems(result: "PlanResult", options=None, fmt: "str | None" = None) -> list[str]:
    """Why ``result`` cannot be flown as planned, one phrase each; empty when it can.

    * the plan's cost says infeasible (load_plan re-costs it: a collision, a waypoint outside
      the flight band, too little ground clearance), with the volumes it collides with and the
      waypoints outside the band named;
    * a waypoint outside the scenario's x / y bounds (the cost looks only at the band);
    * no route at all (``route_exists`` false: start or goal walled in);
    * for the mission formats (``qgc``, ``wpl``) with ``options.takeoff`` / ``options.end ==
      "land"``: the vertical climb from home to the takeoff altitude, or the descent at the
      goal, within D of a volume that counts for it.
    """
    from swarmpath.cost import PathCost

    s = result.scenario
    xyz = np.asarray(result.waypoints, dtype=float)
    problems: list[str] = []
    details: list[str] = []
    cost = result.cost
    if not cost.feasible or result.route_exists is False:
        table = volume_legs(s, xyz)
        hits = table.collides
        by_legs: dict = {}  # the volumes hit, grouped by the legs that hit them
        for k in np.flatnonzero(hits.any(axis=1)):
            by_legs.setdefault(tuple(np.flatnonzero(hits[k]).tolist()), []).append(table.labels[k])
        if by_legs:
            groups = [f"{listed(labels)} ({_legs(legs)})" for legs, labels in by_legs.items()]
            more = sum(len(labels) for labels in list(by_legs.values())[3:])
            if more:
                groups = groups[:3] + [f"{more} more volume{'s' if more > 1 else ''}"]
            details.append("it collides with " + "; ".join(groups))
        path_cost = PathCost(s, waypoints=max(1, xyz.shape[0] - 2), mission=result.mission)
        z = path_cost.from_enu(xyz)[:, 2]  # in the band's altitude reference
        lo, hi = s.bounds.z
        outside = np.flatnonzero((z < lo) | (z > hi))
        if outside.size:
            which = listed([str(i) for i in outside], most=4)
            details.append(f"waypoint{'s' if outside.size > 1 else ''} {which} outside the flight band "
                           f"[{_number(lo)}, {_number(hi)}] (z {listed([_number(z[i]) for i in outside], most=4)})")
        if cost.min_ground_clearance is not None and cost.min_ground_clearance < path_cost.ground_need:
            details.append(f"it passes {cost.min_ground_clearance:.2f} m above the ground (needs "
                           f"{path_cost.ground_need:g} m: D + ground clearance)")
        head = "no route exists (start or goal walled in by obstacles and zones that cannot be flown over or under)" \
            if result.route_exists is False else f"the plan is infeasible (violation {cost.violation:.2f} m)"
        problems.append(head + (": " + "; ".join(details) if details else ""))
    (x0, x1), (y0, y1) = s.bounds.x, s.bounds.y
    off = np.flatnonzero((xyz[:, 0] < x0) | (xyz[:, 0] > x1) | (xyz[:, 1] < y0) | (xyz[:, 1] > y1))
    if off.size:
        problems.append(f"waypoint{'s' if off.size > 1 else ''} {listed([str(i) for i in off], most=4)} outside the "
                        f"map's bounds x [{_number(x0)}, {_number(x1)}], y [{_number(y0)}, {_number(y1)}]")
    if options is not None and fmt in ("qgc", "wpl"):
        vertical = []
        if options.takeoff is not None:
            vertical.append(("the takeoff climb at home", xyz[0]))
        if options.end == "land":
            vertical.append(("the landing at the goal", xyz[-1]))
        for what, (x, y, z) in vertical:
            _, table = vertical_leg(s, float(x), float(y), float(z))
            hit = np.flatnonzero(table.collides[:, 0])
            if hit.size:
                problems.append(f"{what} passes within D of {listed([table.labels[k] for k in hit])} "
                                "(under its ceiling)")
    return problems


def space_out(scenario: "Scenario", xyz, spacing: float) -> "tuple[np.ndarray, list[str]]":
    """The ENU polyline ``xyz`` with consecutive points closer than ``spacing`` (3D) merged, and
    notes saying what was merged and what was kept.

    Forward, greedily: an intermediate waypoint closer than ``spacing`` to the last point kept
    (or, for the last one, to the goal) is dropped, so the path goes straight from the point
    kept to the next one, when that new leg can be flown (re-costed with
    :class:`~swarmpath.cost.PathCost` on the scenario, its ``flight_check``: no collision, in the
    band, clear of the ground along the leg); otherwise the waypoint is kept and the note says so. Start and goal are never
    dropped, and every point written is one of the plan's. A feasible path stays feasible (its
    feasibility is that of its legs, and every new leg is checked)."""
    from swarmpath.cost import PathCost

    xyz = np.asarray(xyz, dtype=float)
    M = xyz.shape[0]
    if spacing <= 0 or M < 3:
        return xyz, []
    cost = PathCost(scenario, waypoints=max(1, M - 2))

    def feasible(p, q) -> bool:  # can the leg be flown, in every cost model (PathCost.flight_check)
        return bool(cost.flight_check(cost.from_enu(np.stack([p, q]))[None])[0][0])

    kept, merged, blocked, gaps = [0], {}, [], []
    for i in range(1, M - 1):
        last = kept[-1]
        gap = float(np.linalg.norm(xyz[i] - xyz[last]))
        to_goal = float(np.linalg.norm(xyz[-1] - xyz[i])) if i == M - 2 else math.inf
        if gap >= spacing and to_goal >= spacing:
            kept.append(i)
            continue
        if feasible(xyz[last], xyz[i + 1]):
            merged.setdefault(last if gap < spacing else M - 1, []).append(i)
            gaps.append(min(gap, to_goal))
        else:
            kept.append(i)
            blocked.append((i, min(gap, to_goal)))
    kept.append(M - 1)
    notes = []
    if merged:
        parts = [f"{'waypoint' if len(group) == 1 else 'waypoints'} {_indices(group)} into "
                 f"{'the goal' if into == M - 1 else into}" for into, group in sorted(merged.items())]
        notes.append(f"minimum spacing {spacing:g} m: merged {listed(parts, most=8)} ({min(gaps):.2f}-{max(gaps):.2f} "
                     f"m apart); {len(kept)} of the plan's {M} points written")
    if blocked:
        notes.append(f"minimum spacing {spacing:g} m: kept {'waypoint' if len(blocked) == 1 else 'waypoints'} "
                     f"{listed([f'{i} ({g:.2f} m from its neighbour)' for i, g in blocked], most=4)}: merging "
                     f"{'it' if len(blocked) == 1 else 'them'} would make the path infeasible")
    return xyz[kept], notes
