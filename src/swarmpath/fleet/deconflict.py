"""Fleet deconfliction: every drone's path timed so that all of them stay apart (docs/fleet.md).

Method: **prioritized safe-interval scheduling along each drone's own path**.

1. Every mission gets its path alone, as ``swarmpath fly`` plans its global paths (``auto`` by
   default; the static obstacles only): the *independent* plans.
2. The drones are taken one at a time in a priority order (default: the longest flight
   first). Each one is timed against what is already reserved: the trajectories of the drones
   before it, the moving spheres' tracks and, for the drones still to come, their starts while
   they would be leaving them (``separation / speed`` from their requested departure).
3. A drone flies its path at the cruise speed and may hold (hover) at its start, which is its
   departure delay, and at any waypoint of its path. For each waypoint the times it may hold
   there are the gaps between the intervals in which something reserved is within the
   separation of it (:func:`~swarmpath.fleet.trajectories.point_conflicts`); for each leg the
   departure times that keep it clear are the gaps between the exact forbidden intervals of
   :func:`~swarmpath.fleet.trajectories.departure_conflicts`. A forward sweep over the
   waypoints (safe-interval path planning on a chain) keeps, per safe interval of each
   waypoint, the earliest time the drone can be there, and so finds the earliest arrival at
   the goal with no conflict at any instant; a drone may be later than flying its path at
   once by ``max_delay`` at most.
4. A drone that cannot be timed is moved before the drone that blocks it, and the drones
   from there on are timed again (at most ``restarts`` times); if that does not help it is
   flown untimed and reported (the plan is then not deconflicted: exit status 3).
5. The result is checked again by the exact closest approach of every pair of trajectories
   and of every drone and sphere (``min_separation``, ``sphere_margin``, ``conflicts``).

A drone is in the airspace from its requested departure time (it waits at its start until it
departs) until it reaches its goal, where it lands and leaves. Drones bound for one goal are
given arrival slots by the same rule: the next can only arrive once the previous one has
left, and it must have kept the separation from it until then.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from swarmpath.errors import UserError
from swarmpath.fleet.trajectories import (
    Trajectory,
    complement,
    departure_conflicts,
    point_conflicts,
    segment_closest_approach,
    segment_distance,
    sphere_trajectory,
    union,
)

__all__ = ["FleetInputError", "FleetSettings", "FleetDrone", "FleetPlan", "fleet_settings", "plan_fleet",
           "timed_trajectories", "check_trajectories", "ORDERS", "HOLDS"]

ORDERS = ("shortest", "longest", "depart", "given")
"""Priority orders: the shortest flight first (default), the longest first, by requested
departure (then the longest first), or the missions' own order."""
HOLDS = ("start", "waypoints")
"""Where a drone may wait: only at its start (default: a departure delay, then the path at the
cruise speed without a stop), or at its start and at any waypoint of its path."""

RAMP_ACCEL = 0.7
"""Share of ``dynamics.accel_max`` a drone is planned to speed up and slow down with. Getting
from a standstill to the cruise speed ``v`` at acceleration ``a`` puts a drone ``v / (2 a)``
seconds behind one that would start at full speed: the plan counts that as waiting (``ramp``,
the least time between being at the start and leaving it), so the drone can start speeding up
when it is there and be at the planned position at full speed."""

PLAN_MARGIN = 1e-6
"""Metres added to every radius while planning, so rounding cannot take a planned distance
below the separation the check demands."""


class FleetInputError(UserError, ValueError):
    """A fleet that cannot be planned as asked (two drones starting too close); one line, exit 2."""


@dataclass(frozen=True)
class FleetSettings:
    """The ``[fleet]`` table with its defaults resolved (docs/fleet.md)."""

    separation: float
    speed: float
    depart: tuple
    max_delay: float
    epoch: str
    holds: str = "start"
    order: str = "shortest"
    layers: int = 2
    ramp: float = 0.0  # s: a drone leaves its start this long after it is there, at the earliest

    def as_dict(self) -> dict:
        return {"separation": self.separation, "speed": self.speed, "depart": list(self.depart),
                "max_delay": self.max_delay, "epoch": self.epoch, "holds": self.holds, "order": self.order,
                "layers": self.layers, "ramp": self.ramp}


def fleet_settings(scenario, separation=None, speed=None, depart=None, max_delay=None, epoch=None,
                   holds: str = "start", order: str = "shortest", layers: int = 2) -> FleetSettings:
    """The scenario's ``[fleet]`` table, each value overridden when given, defaults resolved:
    separation 2 (D + C), speed 0.8 ``dynamics.v_max``, every departure at 0."""
    f = scenario.fleet
    D, C = scenario.drone.diameter, scenario.drone.safety_distance
    sep = f.separation if separation is None else float(separation)
    sep = 2.0 * (D + C) if sep is None else sep
    spd = f.speed if speed is None else float(speed)
    spd = 0.8 * scenario.dynamics.v_max if spd is None else spd
    dep = f.depart if depart is None else tuple(float(x) for x in depart)
    dep = tuple(dep) if dep else (0.0,) * len(scenario.missions)
    delay = f.max_delay if max_delay is None else float(max_delay)
    if not (math.isfinite(sep) and sep >= D):
        raise FleetInputError(f"fleet: separation must be at least drone.diameter ({D:g} m): two drones' centres "
                              f"closer than D touch, got {sep:g}")
    if not (math.isfinite(spd) and 0 < spd <= scenario.dynamics.v_max):
        raise FleetInputError(f"fleet: speed must be > 0 and at most dynamics.v_max "
                              f"({scenario.dynamics.v_max:g} m/s), got {spd:g}")
    if len(dep) != len(scenario.missions) or not all(math.isfinite(x) and x >= 0 for x in dep):
        raise FleetInputError(f"fleet: depart needs one time >= 0 per mission ({len(scenario.missions)}), got {list(dep)}")
    if not (math.isfinite(delay) and delay >= 0):
        raise FleetInputError(f"fleet: max_delay must be >= 0 s, got {delay:g}")
    if holds not in HOLDS:
        raise FleetInputError(f"fleet: holds must be one of {', '.join(HOLDS)}, got {holds!r}")
    if order not in ORDERS:
        raise FleetInputError(f"fleet: order must be one of {', '.join(ORDERS)}, got {order!r}")
    if isinstance(layers, bool) or int(layers) != layers or layers < 0:
        raise FleetInputError(f"fleet: layers must be an integer >= 0, got {layers!r}")
    ramp = spd / (2.0 * RAMP_ACCEL * scenario.dynamics.accel_max)
    return FleetSettings(float(sep), float(spd), tuple(float(x) for x in dep), float(delay),
                         f.epoch if epoch is None else str(epoch), holds, order, int(layers), float(ramp))


@dataclass
class FleetDrone:
    """One drone of a fleet plan: its path, and the timed trajectory along it."""

    mission: int
    path: np.ndarray  # (M, 3) ENU waypoints, start and goal included
    trajectory: Trajectory
    requested: float  # requested departure (s): in the airspace from then on, at its start
    cost: float  # the path's cost (docs/model.md §2)
    path_feasible: bool  # the path is clear of the static volumes (the cost's rule)
    deconflicted: bool = True  # timed clear of everything reserved before it
    problem: str = ""  # why not, in words
    holds: list = field(default_factory=list)  # (waypoint index, start s, end s) with end > start
    plan_seconds: float = 0.0
    ramp: float = 0.0  # s of the first hold that is the time to get up to speed (FleetSettings.ramp)
    layer: float = 0.0  # m its path was moved up (or down) to another layer; 0: its own path

    @property
    def departure(self) -> float:
        """When it leaves its start."""
        return self.holds[0][2] if self.holds and self.holds[0][0] == 0 else self.requested

    @property
    def arrival(self) -> float:
        return self.trajectory.end

    @property
    def length(self) -> float:
        return self.trajectory.length

    def nominal(self, speed: float) -> float:
        """Time from being at the start to the goal: getting up to speed (the ramp), then the path
        at the cruise speed without a hold (s)."""
        return self.ramp + self.length / speed

    def delay(self, speed: float) -> float:
        """How much later than ``requested + nominal`` it arrives (s)."""
        late = self.arrival - self.requested - self.nominal(speed)
        return 0.0 if abs(late) < 1e-9 else late

    @property
    def feasible(self) -> bool:
        return self.path_feasible and self.deconflicted


@dataclass
class FleetPlan:
    """A fleet's timed trajectories and what the exact checks found (docs/fleet.md)."""

    scenario: object
    settings: FleetSettings
    drones: list
    min_separation: "dict | None"  # {"distance", "drones": [i, j], "time", "positions"}; None for one drone
    sphere_margin: "dict | None"  # {"margin", "distance", "drone", "sphere", "time"}; None without spheres
    conflicts: list  # pairs closer than the separation, drones within r + D of a sphere
    slots: list  # per goal shared by several drones: the arrival order and times
    independent: dict  # the same paths flown at once (each at its requested time): their conflicts
    seconds: dict  # {"paths": s, "deconflict": s}
    order: list  # the priority order that was used
    restarts: int
    algorithm: str = "auto"
    seed: int = 0

    @property
    def feasible(self) -> bool:
        """Every path clear of the static volumes, every drone timed, no conflict found by the check."""
        return all(d.feasible for d in self.drones) and not self.conflicts

    @property
    def total_length(self) -> float:
        return float(sum(d.length for d in self.drones))

    @property
    def total_time(self) -> float:
        """Sum over the drones of arrival - requested departure (s): time in the airspace."""
        return float(sum(d.arrival - d.requested for d in self.drones))

    def summary(self) -> str:
        s = self.settings
        lines = [
            f"fleet        {self.scenario.name}: {len(self.drones)} drones, separation {s.separation:g} m, "
            f"speed {s.speed:g} m/s, max_delay {s.max_delay:g} s, holds at {s.holds}, order {s.order}",
            f"{'drone':>5} {'depart s':>9} {'arrive s':>9} {'delay s':>8} {'holds':>5} {'length m':>9} "
            f"{'cost':>9} {'feasible':>8}",
        ]
        for d in self.drones:
            lines.append(f"{d.mission:>5} {d.departure:>9.2f} {d.arrival:>9.2f} {d.delay(s.speed):>8.2f} "
                         f"{len(d.holds):>5} {d.length:>9.1f} {d.cost:>9.3f} {'yes' if d.feasible else 'no':>8}")
        ms = self.min_separation
        if ms is not None:
            lines.append(f"separation   min {ms['distance']:.2f} m (drones {ms['drones'][0]} and {ms['drones'][1]} "
                         f"at t = {ms['time']:.2f} s); required {s.separation:g} m")
        sm = self.sphere_margin
        if sm is not None:
            lines.append(f"spheres      min margin {sm['margin']:.2f} m beyond radius + D (drone {sm['drone']}, "
                         f"moving_obstacles[{sm['sphere']}] at t = {sm['time']:.2f} s)")
        ind = self.independent
        lines.append(f"independent  the same paths flown at once: {ind['conflicts']} conflicting pairs"
                     + (f", {ind['sphere_conflicts']} drone-sphere conflicts" if sm is not None else "")
                     + (f", min separation {ind['min_separation']:.2f} m" if ind.get("min_separation") is not None
                        else ""))
        for slot in self.slots:
            order = ", ".join(f"{a['drone']} at {a['time']:.1f} s" for a in slot["arrivals"])
            lines.append(f"slots        goal {_xyz(slot['goal'])}: {order} (gaps >= {slot['min_gap']:.2f} s)")
        lines.append(f"time         paths {self.seconds['paths']:.3f} s, deconfliction {self.seconds['deconflict']:.3f} s "
                     f"({self.restarts} reorderings)")
        lines.append(f"deconflicted {'yes' if self.feasible else 'no'}")
        return "\n".join(lines)

    def problem(self) -> str:
        """One line naming the drones and where, for a plan that is not deconflicted ('' if it is)."""
        if self.feasible:
            return ""
        parts = []
        for d in self.drones:
            if not d.path_feasible:
                parts.append(f"drone {d.mission}'s path is not clear of the static volumes")
            elif not d.deconflicted:
                parts.append(f"drone {d.mission} {d.problem}")
        for c in self.conflicts[:3]:
            parts.append(_conflict_text(c))
        if len(self.conflicts) > 3:
            parts.append(f"{len(self.conflicts) - 3} more conflicts")
        return "; ".join(dict.fromkeys(parts))


def _xyz(p) -> str:
    return "(" + ", ".join(f"{float(v):.0f}" for v in p) + ")"


def _conflict_text(c: dict) -> str:
    if "sphere" in c:
        return (f"drone {c['drone']} within {c['distance']:.1f} m of moving_obstacles[{c['sphere']}]'s centre "
                f"(radius + D = {c['limit']:g} m) near {_xyz(c['where'])} at t = {c['time']:.1f} s")
    return (f"drones {c['drones'][0]} and {c['drones'][1]} {c['distance']:.1f} m apart (separation "
            f"{c['limit']:g} m) near {_xyz(c['where'])} at t = {c['time']:.1f} s")


# --------------------------------------------------------------------------- reservations


class _Reserved:
    """Segments already in the airspace, in blocks by owner (a drone, a sphere, a waiting start),
    as flat arrays for the vectorised conflict tests."""

    def __init__(self) -> None:
        self.blocks: dict = {}
        self._arrays = None

    def put(self, owner, trajectory: Trajectory, radius: float) -> None:
        t0, t1, p0, v = trajectory.segments()
        p1 = p0 + v * (t1 - t0)[:, None]
        self.blocks[owner] = (t0, t1, p0, v, np.full(t0.shape, radius), np.minimum(p0, p1) - radius,
                              np.maximum(p0, p1) + radius)
        self._arrays = None

    def drop(self, owner) -> None:
        if self.blocks.pop(owner, None) is not None:
            self._arrays = None

    @property
    def arrays(self):
        if self._arrays is None:
            owners = list(self.blocks)
            if owners:
                cols = [np.concatenate([self.blocks[o][k] for o in owners]) for k in range(7)]
                who = np.concatenate([np.full(self.blocks[o][0].shape, i) for i, o in enumerate(owners)])
            else:
                cols = [np.zeros(0), np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0),
                        np.zeros((0, 3)), np.zeros((0, 3))]
                who = np.zeros(0, dtype=int)
            self._arrays = (*cols, who, owners)
        return self._arrays

    def near(self, lo_xyz, hi_xyz, t_lo, t_hi):
        """Indices of the segments whose grown box meets ``[lo_xyz, hi_xyz]`` while ``[t_lo, t_hi]``."""
        t0, t1, _, _, _, blo, bhi, _, _ = self.arrays
        keep = (t1 >= t_lo) & (t0 <= t_hi)
        keep &= np.all(bhi >= lo_xyz, axis=1) & np.all(blo <= hi_xyz, axis=1)
        return np.flatnonzero(keep)

    def near_many(self, lo_xyz, hi_xyz, t_lo, t_hi):
        """:meth:`near` for K boxes at once: ``(box index, segment index)`` of every pair that meets."""
        t0, t1, _, _, _, blo, bhi, _, _ = self.arrays
        lo_xyz, hi_xyz = np.atleast_2d(lo_xyz), np.atleast_2d(hi_xyz)
        keep = (t1[None, :] >= np.asarray(t_lo)[:, None]) & (t0[None, :] <= np.asarray(t_hi)[:, None])
        for a in range(3):
            keep &= (bhi[None, :, a] >= lo_xyz[:, None, a]) & (blo[None, :, a] <= hi_xyz[:, None, a])
        k, j = np.nonzero(keep)
        return k, j

    def owner(self, index: int):
        return self.arrays[8][int(self.arrays[7][index])]


def _first_owner(intervals: np.ndarray, idx: np.ndarray, reserved: _Reserved, after: float):
    """The owner of the earliest forbidden interval ending after ``after``, from when, and
    where that reserved piece is then: ``(owner, time, position)`` (Nones when there is none)."""
    ok = np.all(np.isfinite(intervals), axis=1) & (intervals[:, 1] > after)
    if not np.any(ok):
        return None, None, None
    k = int(np.argmin(np.where(ok, intervals[:, 0], np.inf)))
    when = float(max(intervals[k, 0], after))
    t0, t1, p0, v, *_ = reserved.arrays
    j = int(idx[k])
    where = p0[j] + v[j] * (min(max(when, t0[j]), t1[j]) - t0[j])
    return reserved.owner(j), when, where


# --------------------------------------------------------------------------- one drone


def _clean(path) -> np.ndarray:
    """Waypoints without zero-length legs."""
    p = np.asarray(path, dtype=float)
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-9
    out = p[keep]
    if len(out) == 1:  # start = goal
        out = np.vstack([out, out])
    return out


DEEPENING = (20.0, 80.0)
"""Delays (s) tried before ``max_delay``: the earliest arrival found within a smaller delay is
the earliest of all, and a small window of time leaves far fewer reservations to test."""


def schedule_drone(path, requested: float, speed: float, max_delay: float, reserved: _Reserved,
                   holds: str = "waypoints", ramp: float = 0.0):
    """Time one drone along ``path`` against ``reserved``.

    Returns ``(trajectory, holds, None)`` for the earliest arrival with no conflict at any
    instant, or ``(None, [], (owner, time, where))`` when none arrives within ``max_delay``
    (with the reservation that blocks it first, for the message and the reordering).
    """
    for window in [d for d in DEEPENING if d < max_delay] + [max_delay]:
        found = _schedule(path, requested, speed, window, reserved, holds, ramp)
        if found[0] is not None:
            return found
    return found


def _conflict_sets(w, V, T, windows, reserved: _Reserved):
    """Per waypoint k (not the goal) the raw intervals in which something reserved is within
    its radius of ``w[k]``, and per leg k the raw intervals of forbidden departure times, each
    as ``(intervals, reserved indices)``; ``windows[k]``: the times that matter at waypoint k.
    One vectorised call for all waypoints and one for all legs."""
    K = len(T)
    t0, t1, p0, v, r, *_ = reserved.arrays
    win = np.asarray(windows, dtype=float).reshape(K, 2)
    kw, kr = reserved.near_many(w[:K], w[:K], win[:, 0], win[:, 1])
    ivw = point_conflicts(w[kw], t0[kr], t1[kr], p0[kr], v[kr], r[kr] + PLAN_MARGIN)
    kl, kq = reserved.near_many(np.minimum(w[:K], w[1:]), np.maximum(w[:K], w[1:]), win[:, 0], win[:, 1] + T)
    # only a reserved piece that passes within its radius of the leg (in space) can conflict
    near = segment_distance(w[kl], w[kl + 1], p0[kq], p0[kq] + v[kq] * (t1[kq] - t0[kq])[:, None]) < \
        r[kq] + PLAN_MARGIN
    kl, kq = kl[near], kq[near]
    ivl = departure_conflicts(w[kl], V[kl], T[kl], t0[kq], t1[kq], p0[kq], v[kq], r[kq] + PLAN_MARGIN)
    cw = np.searchsorted(kw, np.arange(K + 1))
    cl = np.searchsorted(kl, np.arange(K + 1))
    hover = [(ivw[cw[k]:cw[k + 1]], kr[cw[k]:cw[k + 1]]) for k in range(K)]
    legs = [(ivl[cl[k]:cl[k + 1]], kq[cl[k]:cl[k + 1]]) for k in range(K)]
    return hover, legs


def _schedule(path, requested: float, speed: float, max_delay: float, reserved: _Reserved, holds: str,
              ramp: float = 0.0):
    w = _clean(path)
    K = len(w) - 1
    legs = np.diff(w, axis=0)
    L = np.linalg.norm(legs, axis=1)
    T = L / speed
    V = np.where(L[:, None] > 0, legs / np.where(L > 0, T, 1.0)[:, None], 0.0)
    tau = ramp + np.concatenate([[0.0], np.cumsum(T)])  # nominal time to each waypoint (after the start: + ramp)
    tau[0] = 0.0
    deadline = requested + tau + max_delay  # latest time to leave waypoint k (and to reach the goal)
    deadline[0] += ramp
    deadline += 1e-9 * (1.0 + np.abs(deadline))  # the sums to a waypoint round differently
    blocker = None
    hover, leg_sets = _conflict_sets(w, V, T, [(requested + tau[k], deadline[k]) for k in range(K)], reserved)

    def hover_free(k):
        iv, idx = hover[k]
        if idx.size == 0:
            return np.array([[-math.inf, math.inf]]), idx, iv
        return complement(union(iv)), idx, iv

    def leg_forbidden(k):
        iv, idx = leg_sets[k]
        return union(iv), idx, iv

    free0, idx0, iv0 = hover_free(0)
    inside = free0[(free0[:, 0] <= requested) & (free0[:, 1] >= requested)]
    if inside.shape[0] == 0:
        owner, when, _ = _first_owner(iv0, idx0, reserved, requested - 1e-9)
        return None, [], (owner, requested if when is None else when, w[0])
    # a state: (window lo, window hi, parent state index, waypoint); lo is the earliest arrival
    states = [(requested, float(inside[0, 1]), -1, 0)]
    frontier = [0]
    best = None  # (arrival at the goal, parent state)
    for k in range(K):
        forb, idxk, ivk = leg_forbidden(k)
        free_next = hover_free(k + 1)[0] if k + 1 < K else None
        nxt: dict = {}
        for s in frontier:
            lo, hi, _, _ = states[s]
            if k == 0:
                lo = max(lo, requested + ramp)  # up to speed
            hi = min(hi, deadline[k])
            if lo > hi:
                continue
            for a, b in complement(forb, lo, hi):
                if k + 1 == K:
                    if best is None or a + T[k] < best[0]:
                        best = (a + T[k], s)
                    break  # the earliest window of this state is its best
                for j0, j1 in free_next:
                    p0_, p1_ = max(a + T[k], j0), min(b + T[k], j1)
                    if p0_ > p1_:
                        continue
                    hold_hi = j1 if holds == "waypoints" else p1_
                    key = (float(j0), float(j1)) if holds == "waypoints" else (float(p0_), float(p1_), s)
                    if key not in nxt or p0_ < states[nxt[key]][0]:
                        states.append((float(p0_), float(hold_hi), s, k + 1))
                        nxt[key] = len(states) - 1
        if k + 1 < K:
            frontier = sorted(set(nxt.values()), key=lambda i: states[i][0])
            if not frontier:
                blocker = _blocker(forb, idxk, ivk, reserved, states, k)
                break
    if best is None:
        if blocker is None:
            forb, idxk, ivk = leg_forbidden(K - 1) if K else (None, None, None)
            blocker = _blocker(forb, idxk, ivk, reserved, states, K - 1) if K else (None, requested, w[0])
        return None, [], blocker
    # back from the goal: a state's arrival is its lo (where it may hold), else its departure;
    # the departure from the waypoint before is that arrival - T
    arrive_goal, s = best
    times, points, holds_out = [arrive_goal], [w[K]], []
    depart = arrive_goal - T[K - 1]
    while s >= 0:
        lo, _, parent, k = states[s]
        arrive = lo if (holds == "waypoints" or k == 0) else depart
        times.append(depart)
        points.append(w[k])
        if depart > arrive + 1e-9:
            holds_out.append((k, arrive, depart))
            times.append(arrive)
            points.append(w[k])
        depart = arrive - T[k - 1] if k > 0 else None
        s = parent
    t = np.array(times[::-1])
    p = np.array(points[::-1])
    keep = np.ones(len(t), dtype=bool)  # a departure equal to the arrival: one sample
    keep[1:] = ~((np.abs(np.diff(t)) <= 1e-12) & np.all(np.abs(np.diff(p, axis=0)) <= 1e-12, axis=1))
    return Trajectory(t[keep], p[keep]), sorted(holds_out), None


def _blocker(forb, idx, iv, reserved: _Reserved, states, k):
    """The reservation that ends the search at leg ``k``: the first forbidden interval after the
    earliest time the drone could leave."""
    lo = min((states[s][0] for s in range(len(states)) if states[s][3] == k), default=-math.inf)
    if iv is None or idx is None or not len(idx):
        return (None, lo, None)
    owner, when, where = _first_owner(iv, idx, reserved, lo)
    return (owner, lo if when is None else when, where)


# --------------------------------------------------------------------------- the fleet


LAYER_CLIMB = 0.6
"""Climbs and descents to another layer at this share of ``dynamics.gamma_max``."""
LAYER_TRY = 0.02
"""A drone tries the other layers when timing its own path delays it by more than this share
of its flight time (and by more than a second)."""


def layer_variants(scenario, mission: int, path, step: float, layers: int):
    """The path moved up or down by ``k * step`` (k = 1, -1, 2, -2, ... up to ``layers``):
    from the start it climbs along its own ground track at ``LAYER_CLIMB * gamma_max`` to the
    layer, follows the path there and comes down the same way before the goal. Only the
    variants the cost finds clear of every static volume and inside the band: ``[(k, (path,
    cost))]``."""
    from swarmpath.cost import PathCost

    w = _clean(path)
    if len(w) < 3 or layers < 1:
        return []
    legs = np.linalg.norm(np.diff(w[:, :2], axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(legs)])  # ground distance along the path
    total = s[-1]
    slope = math.tan(LAYER_CLIMB * scenario.dynamics.gamma_max)

    def at(x):  # the path's point at ground distance x
        return np.array([np.interp(x, s, w[:, a]) for a in range(3)])

    out = []
    steps = []
    for k in [j * sgn for j in range(1, layers + 1) for sgn in (1, -1)]:
        dz = k * step
        run = abs(dz) / slope
        if 2 * run >= total:
            continue
        inner = [at(run)] + [w[m] for m in range(1, len(w) - 1) if run < s[m] < total - run] + [at(total - run)]
        inner = np.array(inner)
        inner[:, 2] += dz
        out.append(np.vstack([w[:1], inner, w[-1:]]))
        steps.append(k)
    good = []
    for k, v in zip(steps, out):  # the variants differ in their number of points: one cost each
        c = PathCost(scenario, waypoints=len(v) - 2, mission=mission)
        b = c.breakdown_of_path(c.from_enu(v))
        if b.feasible:
            good.append((k, (_clean(v), float(b.total))))
    return good


def timed_trajectories(paths, speed: float, depart, ramp: float = 0.0) -> list:
    """Each path flown at ``speed`` from its requested departure (after the ``ramp``), without
    a hold: the independent plans' timing."""
    out = []
    for path, d in zip(paths, depart):
        w = _clean(path)
        L = np.linalg.norm(np.diff(w, axis=0), axis=1)
        t = d + ramp + np.concatenate([[0.0], np.cumsum(L / speed)])
        if ramp > 0:
            t, w = np.concatenate([[d], t]), np.vstack([w[:1], w])
        out.append(Trajectory(t, w))
    return out


def _segment_table(trajectories):
    """Every piece of every trajectory: ``(t0, t1, p0, v, owner)``."""
    parts = [tr.segments() for tr in trajectories]
    owner = np.concatenate([np.full(p[0].shape, i) for i, p in enumerate(parts)]) if parts else np.zeros(0, int)
    cols = [np.concatenate([p[k] for p in parts]) if parts else np.zeros((0, 3) if k >= 2 else 0) for k in range(4)]
    return (*cols, owner)


def _pair_minima(A, B, same: bool):
    """Exact closest approach of every (owner of A, owner of B) pair that exist at once:
    ``{(i, j): (distance, time, position in A, position in B)}``; with ``same``, only i < j."""
    at0, at1, ap0, av, aw = A
    bt0, bt1, bp0, bv, bw = B
    rows = []
    for k in range(at0.shape[0]):
        keep = (bt1 >= at0[k]) & (bt0 <= at1[k])
        if same:
            keep &= bw > aw[k]
        idx = np.flatnonzero(keep)
        if idx.size:
            rows.append((np.full(idx.size, k), idx))
    if not rows:
        return {}
    ka = np.concatenate([r[0] for r in rows])
    kb = np.concatenate([r[1] for r in rows])
    lo = np.maximum(at0[ka], bt0[kb])
    hi = np.minimum(at1[ka], bt1[kb])
    pa = ap0[ka] + av[ka] * (lo - at0[ka])[:, None]
    pb = bp0[kb] + bv[kb] * (lo - bt0[kb])[:, None]
    d, u = segment_closest_approach(pa - pb, av[ka] - bv[kb], hi - lo)
    wi, wj = aw[ka], bw[kb]
    order = np.lexsort((d, wj, wi))  # per pair, the smallest distance first
    first = np.ones(order.size, dtype=bool)
    first[1:] = (wi[order][1:] != wi[order][:-1]) | (wj[order][1:] != wj[order][:-1])
    out = {}
    for m in order[first]:
        out[(int(wi[m]), int(wj[m]))] = (float(d[m]), float(lo[m] + u[m]), pa[m] + av[ka[m]] * u[m],
                                         pb[m] + bv[kb[m]] * u[m])
    return out


def check_trajectories(trajectories, separation: float, spheres=(), sphere_radii=(), D: float = 1.0) -> dict:
    """The exact closest approach of every pair (and of every drone and sphere): the minimum
    separation, the smallest sphere margin and every conflict (a pair closer than
    ``separation``; a drone whose centre comes within radius + D of a sphere's centre).
    Piece by piece: two pieces are both linear on their common time, where the minimum of
    ``|r + s u|`` is closed form (:func:`~swarmpath.fleet.trajectories.segment_closest_approach`)."""
    trajs = list(trajectories)
    table = _segment_table(trajs)
    best, conflicts = None, []
    for (i, j), (d, t, pa, pb) in sorted(_pair_minima(table, table, True).items()):
        if best is None or d < best["distance"]:
            best = {"distance": d, "drones": [i, j], "time": t, "positions": [pa.tolist(), pb.tolist()]}
        if d < separation:
            conflicts.append({"drones": [i, j], "distance": d, "time": t, "where": (0.5 * (pa + pb)).tolist(),
                              "limit": separation})
    margin = None
    if len(spheres):
        radii = np.asarray(sphere_radii, dtype=float)
        for (i, k), (d, t, pa, _) in sorted(_pair_minima(table, _segment_table(spheres), False).items()):
            m = d - (radii[k] + D)
            if margin is None or m < margin["margin"]:
                margin = {"margin": m, "distance": d, "drone": i, "sphere": k, "time": t}
            if m <= 0.0:
                conflicts.append({"drone": i, "sphere": k, "distance": d, "time": t, "where": pa.tolist(),
                                  "limit": float(radii[k] + D)})
    return {"min_separation": best, "sphere_margin": margin, "conflicts": conflicts}


def _check_starts(scenario, starts, settings: FleetSettings) -> None:
    """Two drones in the air at once closer than the separation from the start: no plan can
    separate them (exit status 2)."""
    S, v = settings.separation, settings.speed
    dep = settings.depart
    for i in range(len(starts)):
        for j in range(i + 1, len(starts)):
            gap = float(np.linalg.norm(starts[i] - starts[j]))
            first, later = (i, j) if dep[i] <= dep[j] else (j, i)
            # by the later one's departure the first one can be at most speed x the time between away
            if gap + v * max(0.0, dep[later] - dep[first] - settings.ramp) < S:
                raise FleetInputError(
                    f"fleet: missions[{i}] and missions[{j}] start {gap:.2f} m apart at {_xyz(starts[i])} and "
                    f"{_xyz(starts[j])}, closer than the separation {S:g} m while both are in the air "
                    f"(t = {dep[later]:g} s): no timing can separate them")


def _order(settings: FleetSettings, lengths, paths, starts) -> list:
    """The priority order: the rule of ``settings.order``, then every drone whose start lies
    within the separation of another's path before that other (a drone waiting at its start
    is in the way of a path past it, so its real waiting time must be known when that path is
    timed). A cycle of such drones is broken in favour of the higher priority."""
    import heapq

    n = len(paths)
    idx = list(range(n))
    if settings.order == "longest":
        rank = sorted(idx, key=lambda i: (-lengths[i], i))
    elif settings.order == "shortest":
        rank = sorted(idx, key=lambda i: (lengths[i], i))
    elif settings.order == "depart":
        rank = sorted(idx, key=lambda i: (settings.depart[i], -lengths[i], i))
    else:
        rank = idx
    pos = {i: r for r, i in enumerate(rank)}
    before = [set() for _ in range(n)]  # before[i]: drones to time before i
    S = np.asarray(starts, dtype=float)
    for i in range(n):
        near = np.zeros(n, dtype=bool)
        for a, b in zip(paths[i][:-1], paths[i][1:]):
            near |= segment_distance(a, b, S, S) < settings.separation
        before[i] = set(np.flatnonzero(near).tolist()) - {i}
    waiting = [set(x) for x in before]
    heap = [(pos[i], i) for i in range(n) if not waiting[i]]
    heapq.heapify(heap)
    out, left = [], set(range(n))
    while left:
        if not heap:  # a cycle: the highest priority left goes next
            i = min(left, key=lambda x: pos[x])
            waiting[i].clear()
            heap = [(pos[i], i)]
        _, i = heapq.heappop(heap)
        if i not in left or waiting[i]:
            continue
        out.append(i)
        left.discard(i)
        for j in left:
            if i in waiting[j]:
                waiting[j].discard(i)
                if not waiting[j]:
                    heapq.heappush(heap, (pos[j], j))
    return out


def _slots(scenario, drones, settings: FleetSettings) -> list:
    """Arrival order and times at every goal shared by several drones (within the separation)."""
    goals = [np.asarray(scenario.enu(m.goal), dtype=float) for m in scenario.missions]
    groups, seen = [], set()
    for i, g in enumerate(goals):
        if i in seen:
            continue
        members = [j for j in range(len(goals)) if j not in seen and np.linalg.norm(goals[j] - g) < settings.separation]
        seen.update(members)
        if len(members) > 1:
            groups.append((g, members))
    out = []
    for g, members in groups:
        arrivals = sorted(({"drone": drones[j].mission, "time": drones[j].arrival} for j in members),
                          key=lambda a: a["time"])
        gaps = [b["time"] - a["time"] for a, b in zip(arrivals, arrivals[1:])]
        out.append({"goal": g.tolist(), "arrivals": arrivals, "min_gap": min(gaps),
                    "slot": settings.separation / settings.speed})
    return out


def plan_fleet(scenario, paths=None, algorithm: str = "auto", seed=0, evaluations: "int | None" = None,
               waypoints: "int | None" = None, separation=None, speed=None, depart=None, max_delay=None,
               epoch=None, holds: str = "start", order: str = "shortest", layers: int = 2,
               restarts: "int | None" = None, plans=None, **params) -> FleetPlan:
    """Plan every mission of ``scenario`` together: timed trajectories with no two drones closer
    than the separation at any instant, clear of the moving spheres (docs/fleet.md).

    ``paths``: one ``(M, 3)`` ENU path per mission to time (default: each mission planned alone
    with ``algorithm``, as ``swarmpath fly`` does: drone i's seed is child i of ``seed``).
    ``separation``, ``speed``, ``depart``, ``max_delay``, ``epoch`` override the scenario's
    ``[fleet]`` table; ``holds`` (``waypoints`` or ``start``) and ``order`` (:data:`ORDERS`) choose
    the method's variant; ``restarts`` bounds the reorderings (default: twice the drones).
    Raises :class:`FleetInputError` for a fleet no timing can separate (two starts too close).
    """
    from swarmpath.scenario import load_scenario

    scenario = load_scenario(scenario)
    settings = fleet_settings(scenario, separation, speed, depart, max_delay, epoch, holds, order, layers)
    n = len(scenario.missions)
    starts = np.array([scenario.enu(m.start) for m in scenario.missions], dtype=float)
    _check_starts(scenario, starts, settings)
    started = time.perf_counter()
    costs, feasible, per_seconds = [0.0] * n, [True] * n, [0.0] * n
    if paths is None and plans is None:
        from swarmpath.dynamic.simulate import plan_global_paths

        plans = plan_global_paths(scenario, algorithm, seed, waypoints=waypoints,
                                  **({"evaluations": evaluations} if evaluations is not None else {}), **params)
    if plans is not None:
        paths = [p.waypoints for p in plans]
        costs = [float(p.cost.total) for p in plans]
        feasible = [bool(p.feasible) for p in plans]
        per_seconds = [float(p.seconds) for p in plans]
    else:
        paths = [np.asarray(p, dtype=float) for p in paths]
        if len(paths) != n:
            raise ValueError(f"expected {n} paths (one per mission), got {len(paths)}")
        from swarmpath.cost import PathCost

        for i, p in enumerate(paths):
            c = PathCost(scenario, waypoints=max(1, len(p) - 2), mission=i)
            b = c.breakdown_of_path(c.from_enu(p))
            costs[i], feasible[i] = float(b.total), bool(b.feasible)
    path_seconds = time.perf_counter() - started

    started = time.perf_counter()
    S, v = settings.separation, settings.speed
    D = scenario.drone.diameter
    paths = [_clean(p) for p in paths]
    lengths = [float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))) for p in paths]
    horizon = max(d + settings.ramp + L / v for d, L in zip(settings.depart, lengths)) + settings.max_delay + 1.0
    spheres = [sphere_trajectory(m, horizon) for m in scenario.moving_obstacles]
    radii = [m.radius for m in scenario.moving_obstacles]
    limit = 2 * n if restarts is None else int(restarts)
    queue = _order(settings, lengths, paths, starts)
    goals = np.array([p[-1] for p in paths])
    # a drone bound for a goal it shares waits for its arrival slot: another layer does not help it
    shared_goal = [bool(np.sum(np.linalg.norm(goals - g, axis=1) < S) > 1) for g in goals]
    done: dict = {}  # drone -> (trajectory, holds, problem, path, cost, layer step)
    variants: dict = {}  # drone -> its paths in the other layers, with their costs
    used_restarts = 0
    pos = 0
    while pos < n:
        reserved = _Reserved()
        for k, sph in enumerate(spheres):
            reserved.put(("sphere", k), sph, radii[k] + D)
        for i in queue[:pos]:
            reserved.put(("drone", i), done[i][0], S)
        for i in queue[pos:]:  # the longest a drone still to come can wait at its start, and then leave
            wait = settings.depart[i] + settings.ramp + settings.max_delay + S / v
            reserved.put(("waiting", i), Trajectory(np.array([settings.depart[i], wait]), np.stack([starts[i]] * 2)), S)
        for p in range(pos, n):
            i = queue[p]
            reserved.drop(("waiting", i))
            traj, hl, block = schedule_drone(paths[i], settings.depart[i], v, settings.max_delay, reserved,
                                             settings.holds, settings.ramp)
            chosen = (paths[i], costs[i], 0)
            nominal = settings.ramp + lengths[i] / v
            if settings.layers and not shared_goal[i] and (traj is None or traj.end - settings.depart[i] - nominal >
                                                           max(1.0, LAYER_TRY * nominal)):
                if i not in variants:
                    variants[i] = layer_variants(scenario, i, paths[i], S, settings.layers) if feasible[i] else []
                for step, (vpath, vcost) in variants[i]:
                    if abs(step) > 1 and chosen[0] is paths[i] and traj is not None:
                        break  # one layer up or down did not help: further ones hardly will
                    t2, h2, _ = schedule_drone(vpath, settings.depart[i], v, settings.max_delay, reserved,
                                               settings.holds, settings.ramp)
                    if t2 is not None and (traj is None or t2.end < traj.end - 0.5):
                        traj, hl, block, chosen = t2, h2, None, (vpath, vcost, step)
            if traj is None:
                owner = block[0]
                moved = None  # (drone to move, where to): the blocker's turn before this drone's
                if owner is not None and used_restarts < limit:
                    if owner[0] == "drone" and queue.index(owner[1]) < p:
                        moved = (p, queue.index(owner[1]))  # this drone goes before the one that blocks it
                    elif owner[0] == "waiting" and queue.index(owner[1]) > p:
                        moved = (queue.index(owner[1]), p)  # the drone waiting at its start goes first
                if moved is not None:
                    used_restarts += 1
                    queue.insert(moved[1], queue.pop(moved[0]))
                    pos = moved[1]
                    for q in queue[pos:]:
                        done.pop(q, None)
                    break
                traj = timed_trajectories([paths[i]], v, [settings.depart[i]], settings.ramp)[0]
                done[i] = (traj, [], _blocked_text(block, settings), paths[i], costs[i], 0)
            else:
                done[i] = (traj, hl, "", *chosen)
            reserved.put(("drone", i), done[i][0], S)
        else:
            pos = n
    deconflict_seconds = time.perf_counter() - started

    drones = [FleetDrone(mission=i, path=done[i][3], trajectory=done[i][0], requested=settings.depart[i],
                         cost=done[i][4], path_feasible=feasible[i], deconflicted=not done[i][2],
                         problem=done[i][2], holds=[tuple(h) for h in done[i][1]], plan_seconds=per_seconds[i],
                         ramp=settings.ramp, layer=done[i][5] * S)
              for i in range(n)]
    check = check_trajectories([d.trajectory for d in drones], S, spheres, radii, D)
    plain = check_trajectories(timed_trajectories(paths, v, settings.depart, settings.ramp), S, spheres, radii, D)
    independent = {
        "conflicts": sum("drones" in c for c in plain["conflicts"]),
        "sphere_conflicts": sum("sphere" in c for c in plain["conflicts"]),
        "min_separation": None if plain["min_separation"] is None else plain["min_separation"]["distance"],
        "sphere_margin": None if plain["sphere_margin"] is None else plain["sphere_margin"]["margin"],
        "total_time": float(sum(settings.ramp + L / v for L in lengths)),
        "total_length": float(sum(lengths)),
    }
    return FleetPlan(scenario=scenario, settings=settings, drones=drones,
                     min_separation=check["min_separation"], sphere_margin=check["sphere_margin"],
                     conflicts=check["conflicts"], slots=_slots(scenario, drones, settings), independent=independent,
                     seconds={"paths": path_seconds, "deconflict": deconflict_seconds}, order=list(queue),
                     restarts=used_restarts, algorithm=algorithm if plans is not None else "given",
                     seed=int(seed) if isinstance(seed, (int, np.integer)) else 0)


def _blocked_text(block, settings: FleetSettings) -> str:
    owner, when, where = block if block is not None else (None, None, None)
    what = {"drone": "drone {}", "waiting": "drone {} (waiting at its start)",
            "sphere": "moving_obstacles[{}]"}
    who = what[owner[0]].format(owner[1]) if owner is not None else "the reserved airspace"
    at = f" at t = {when:.1f} s" if when is not None and math.isfinite(when) else ""
    near = f" near {_xyz(where)}" if where is not None else ""
    return f"cannot be deconflicted within max_delay {settings.max_delay:g} s: blocked by {who}{near}{at}"
