"""Is a path flyable in a scenario? Every leg against every volume, the ground, the band and the radars.

:func:`check_path` takes a path in the scenario's ENU frame (``(M, 3)``, z above the origin) and
returns its problems, one per (leg, volume), (leg, radar), leg of ground or waypoint out of the
band. An **error** is what makes the path infeasible in the cost's sense (docs/model.md §2.3,
§2.6, §7.3), with the same numbers:

* a volume (cylinder or polygon prism) that counts for a leg (its lowest point below
  ``ceiling + D + C``, its highest above ``floor - D - C``, ENU heights of
  ``Scenario.vertical_extent``) and comes within ``D + R`` of a cylinder's axis or within ``D``
  of a polygon footprint: the exact distances of :mod:`swarmpath.geometry` and
  :class:`swarmpath.airspace.segments.PrismSet` (the compiled kernel where built);
* a waypoint outside the band ``bounds.z`` (in the scenario's altitude reference);
* over terrain, a sample of a leg less than ``D + ground_clearance`` above the ground, the samples
  of the cost (``k / n`` of the leg, ``n = ceil(horizontal length / half a cell)``).

So ``not any(p.severity == "error")`` is ``PathCost.flight_check`` of the same path, which is
``PathCost.terms(...).feasible`` under the paper's model (tests/test_check.py compares them on
random paths). **Warnings** do not make a path infeasible:
a radar the leg passes within ``r_max`` of (the detection term of the cost), a waypoint outside
the scenario's x/y bounds (its airspace is not known there) and, over terrain with the band above
the ground, a leg that leaves the band between its waypoints (the cost checks the band at the
waypoints only).

``terminal`` marks the legs of a take-off climb or a landing descent: checked against the
volumes only (a flight starts and ends on the ground, below the band). The checker is kept apart
from the planner: ``swarmpath check``, ``swarmpath reroute`` and the tests share it.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, field

import numpy as np

from swarmpath.geometry import point_segment_distance

__all__ = ["Problem", "PathChecker", "check_path", "errors", "KINDS"]

KINDS = ("obstacle", "zone", "ground", "band", "radar", "bounds")
"""The kinds of problem, in the order a leg's problems are listed at one place."""

_TOL = 1e-9


@dataclass(frozen=True)
class Problem:
    """One problem of one leg (or of the waypoint that ends it).

    ``leg``: index of the leg in the path (``points[leg] -> points[leg + 1]``), 0-based;
    ``point``: the waypoint index for a waypoint's problem (band, bounds), else None;
    ``kind``: one of :data:`KINDS`; ``severity``: ``"error"`` (infeasible, as the cost says) or
    ``"warning"``; ``what``: the volume's label (``Scenario.volume_label``) or ``radars[k]``;
    ``amount``: by how much, in metres (the cost's violation for the pair: ``D + R - d`` for a
    cylinder, ``D - d`` plus the length inside for a polygon; the shortfall under the ground
    clearance; the distance outside the band) or, for a radar, the detection term ``T P``;
    ``where``: the ENU point the problem is at; ``along``: horizontal metres from the leg's first
    waypoint to it; ``detail``: the words after ``kind what:``; ``values``: the numbers behind them.
    """

    leg: int
    kind: str
    severity: str
    what: str
    amount: float
    where: tuple
    along: float
    detail: str
    values: dict = field(default_factory=dict)
    point: "int | None" = None

    @property
    def unit(self) -> str:
        return "threat" if self.kind == "radar" else "m"

    def sort_key(self):
        return (self.leg, self.along, KINDS.index(self.kind), self.what)


def errors(problems) -> list:
    """The problems that make a path infeasible."""
    return [p for p in problems if p.severity == "error"]


def _m(v: float) -> str:
    """Metres for a message: one decimal, never ``-0.0``."""
    text = f"{v:.1f}"
    return "0.0" if text == "-0.0" else text


class PathChecker:
    """The scenario's volumes, radars, band and ground packed once, for many checks.

    :func:`check_path` keeps one per scenario object; build one yourself to hold it.
    """

    def __init__(self, scenario) -> None:
        self.scenario = s = scenario
        self.D, self.C = s.drone.diameter, s.drone.safety_distance
        D, C = self.D, self.C
        labels = {id(v): s.volume_label(v) for v in s.volumes}
        self.cylinders = s.cylinders
        self.cyl_labels = [labels[id(c)] for c in self.cylinders]
        self.cyl_xy = np.array([c.center for c in self.cylinders], dtype=float).reshape(-1, 2)
        self.cyl_r = np.array([c.radius for c in self.cylinders], dtype=float)
        ext = np.array([s.vertical_extent(c, "enu") for c in self.cylinders], dtype=float).reshape(-1, 2)
        self.cyl_ext = ext
        self.cyl_lo, self.cyl_hi = ext[:, 0] - D - C, ext[:, 1] + D + C
        self.prisms = None
        if s.prisms:
            from swarmpath.airspace.segments import PrismSet

            ext = np.array([s.vertical_extent(v, "enu") for v in s.prisms], dtype=float).reshape(-1, 2)
            self.prism_ext = ext
            self.prisms = PrismSet(s.prisms, ext[:, 0] - D - C, ext[:, 1] + D + C, D, D + C)
            self.prism_labels = [labels[id(p)] for p in s.prisms]
        self.radars = s.radars
        self.radar_xyz = np.array([s.enu(r.center) for r in s.radars], dtype=float).reshape(-1, 3)
        self.radar_rmin = np.array([r.r_min for r in s.radars], dtype=float)
        self.radar_rmax = np.array([r.r_max for r in s.radars], dtype=float)
        self.T = s.cost.radar_constant
        self.terrain = s.terrain
        self.above_ground = s.altitude_reference == "ground"
        self.need = D + s.ground_clearance
        self.h_min, self.h_max = s.bounds.z

    # ------------------------------------------------------------------ entry points

    def check(self, points, terminal=None) -> "list[Problem]":
        """Every problem of the path ``points`` (``(M, 3)`` ENU, M >= 2), sorted by leg and
        position along it; ``terminal``: per leg, a climb or descent (volumes only)."""
        pts, terminal = self._inputs(points, terminal)
        out = self._volumes(pts, details=True)
        out += self._band_and_bounds(pts, terminal)
        if self.terrain is not None:
            out += self._ground(pts, terminal)
        if self.radars:
            out += self._radars(pts)
        return sorted(out, key=Problem.sort_key)

    def bad_legs(self, points, terminal=None) -> np.ndarray:
        """Per leg, whether it has an error (a cheaper :meth:`check` without the messages):
        a waypoint out of the band marks the legs on both sides of it."""
        pts, terminal = self._inputs(points, terminal)
        bad = np.zeros(pts.shape[0] - 1, dtype=bool)
        for p in self._volumes(pts, details=False):
            bad[p] = True
        excess = self._band_excess(pts)
        touched = self._band_checked(terminal)
        for j in np.flatnonzero((excess > 0.0) & touched).tolist():
            bad[max(j - 1, 0)] = True
            if j < bad.size:
                bad[j] = True
        if self.terrain is not None:
            worst, _, _ = self._ground_worst(pts)
            bad |= (worst > 0.0) & ~terminal
        return bad

    def _inputs(self, points, terminal):
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 2 or not np.all(np.isfinite(pts)):
            raise ValueError(f"expected a path of at least two finite [x, y, z] points, got shape {pts.shape}")
        S = pts.shape[0] - 1
        terminal = np.zeros(S, dtype=bool) if terminal is None else np.asarray(terminal, dtype=bool).reshape(S)
        return pts, terminal

    # ------------------------------------------------------------------ volumes

    def _volumes(self, pts, details: bool):
        """Collisions with the volumes: Problems (``details``) or the legs that collide."""
        a, b = pts[:-1], pts[1:]
        low = np.minimum(a[:, 2], b[:, 2])
        high = np.maximum(a[:, 2], b[:, 2])
        D = self.D
        out = []
        if self.cyl_r.size:
            d = point_segment_distance(self.cyl_xy, a[:, :2], b[:, :2])  # (S, K)
            counts = (low[:, None] < self.cyl_hi) & (high[:, None] > self.cyl_lo)
            hit = counts & (d <= D + self.cyl_r)
            legs, ks = np.nonzero(hit)
            if not details:
                out += legs.tolist()
            else:
                for j, k in zip(legs.tolist(), ks.tolist()):
                    out.append(self._cylinder_problem(j, k, a[j], b[j], float(d[j, k])))
        if self.prisms is not None:
            ps = self.prisms
            a2, b2 = np.ascontiguousarray(a[:, :2]), np.ascontiguousarray(b[:, :2])
            seg, q = ps.pairs(a2, b2, low, high, reach=D)
            if seg.size:
                d, inside = ps.distance(a2, b2, seg, q)
                hit = d <= ps.r_in
                if not details:
                    out += seg[hit].tolist()
                elif hit.any():
                    seg, q, d, inside = seg[hit], q[hit], d[hit], inside[hit]
                    enter, depth, closest = _prism_details(ps, a2[seg], b2[seg], q)
                    for i in range(seg.size):
                        j = int(seg[i])
                        out.append(self._prism_problem(j, int(q[i]), a[j], b[j], float(d[i]), float(inside[i]),
                                                       float(enter[i]), float(depth[i]), float(closest[i])))
        return out

    def _kind(self, volume) -> str:
        return "obstacle" if volume.kind == "obstacle" else "zone"

    def _vertical(self, floor: float, ceiling: float, lo: float, hi: float) -> str:
        """What a leg at heights ``[lo, hi]`` is to a volume's floor and ceiling, when it is not
        between them: within D + C above the ceiling or below the floor."""
        margin = self.D + self.C
        if lo >= ceiling:
            return (f"; {_m(lo - ceiling)} m above its ceiling (z {_m(ceiling)} m), less than D + C = "
                    f"{_m(margin)} m")
        if hi <= floor:
            return f"; {_m(floor - hi)} m below its floor (z {_m(floor)} m), less than D + C = {_m(margin)} m"
        return ""

    def _cylinder_problem(self, j, k, a, b, d) -> Problem:
        c = self.cylinders[k]
        R, D = c.radius, self.D
        s = b[:2] - a[:2]
        f = a[:2] - np.asarray(c.center, dtype=float)
        ss = float(s @ s)
        hlen = math.sqrt(ss)
        fs, ff = float(f @ s), float(f @ f)
        enter = leave = None
        if ff <= R * R:
            enter = 0.0
        if ss > 0.0:
            disc = fs * fs - ss * (ff - R * R)
            if disc >= 0.0:
                r = math.sqrt(disc)
                t0, t1 = (-fs - r) / ss, (-fs + r) / ss
                if t1 >= 0.0 and t0 <= 1.0:
                    enter, leave = max(t0, 0.0), min(t1, 1.0)
        if enter is not None and leave is None:
            leave = 1.0  # a zero-length leg inside
        t_close = min(max(-fs / ss, 0.0), 1.0) if ss > 0.0 else 0.0
        floor, ceiling = self.cyl_ext[k]
        lo, hi = min(a[2], b[2]), max(a[2], b[2])
        values = {"distance_m": d, "radius_m": R, "collision_distance_m": D + R}
        if enter is not None:
            depth = max(R - d, 0.0)
            inside = (leave - enter) * hlen
            t = enter
            values.update(depth_m=depth, inside_m=inside, enters_at_m=enter * hlen)
            where_words = "starts inside it" if enter == 0.0 else f"enters it {_m(enter * hlen)} m from {{start}}"
            detail = f"{where_words}, {_m(depth)} m deep inside ({_m(inside)} m of the leg inside)"
        else:
            t = t_close
            values.update(clearance_m=d - R)
            detail = f"passes {_m(d - R)} m from it, closer than D = {_m(D)} m"
        detail += self._vertical(floor, ceiling, lo, hi)
        where = a + t * (b - a)
        return Problem(j, self._kind(c), "error", self.cyl_labels[k], D + R - d, tuple(where.tolist()),
                       t * hlen, detail, values)

    def _prism_problem(self, j, k, a, b, d, inside_share, enter, depth, closest) -> Problem:
        D = self.D
        ax, ay, az = a.tolist()
        bx, by, bz = b.tolist()
        hlen = math.hypot(bx - ax, by - ay)
        inside = inside_share * hlen
        floor, ceiling = self.prism_ext[k].tolist()
        values = {"distance_m": d, "collision_distance_m": D}
        if math.isfinite(enter):
            t = enter
            values.update(depth_m=depth, inside_m=inside, enters_at_m=t * hlen)
            where_words = "starts inside it" if t == 0.0 else f"enters it {_m(t * hlen)} m from {{start}}"
            detail = f"{where_words}, {_m(depth)} m deep inside ({_m(inside)} m of the leg inside)"
        else:
            t = closest
            values.update(clearance_m=d)
            detail = f"passes {_m(d)} m from it, closer than D = {_m(D)} m"
        detail += self._vertical(floor, ceiling, min(az, bz), max(az, bz))
        where = (ax + t * (bx - ax), ay + t * (by - ay), az + t * (bz - az))
        kind = "obstacle" if self.prisms.prisms[k].kind == "obstacle" else "zone"
        return Problem(j, kind, "error", self.prism_labels[k], D - d + inside, where, t * hlen, detail, values)

    # ------------------------------------------------------------------ band, bounds

    def _decision_z(self, x, y, z):
        """z in the scenario's altitude reference (above the ground with ``"ground"``)."""
        if self.terrain is not None and self.above_ground:
            return z - self.terrain.height(x, y)
        return z

    def _band_excess(self, pts) -> np.ndarray:
        z = self._decision_z(pts[:, 0], pts[:, 1], pts[:, 2])
        return np.maximum(self.h_min - z, 0.0) + np.maximum(z - self.h_max, 0.0)

    @staticmethod
    def _band_checked(terminal) -> np.ndarray:
        """Per waypoint, whether a leg that is not a climb or descent touches it."""
        M = terminal.size + 1
        flown = ~terminal
        out = np.zeros(M, dtype=bool)
        out[:-1] |= flown
        out[1:] |= flown
        return out

    def _band_and_bounds(self, pts, terminal) -> list:
        out = []
        z = self._decision_z(pts[:, 0], pts[:, 1], pts[:, 2])
        excess = self._band_excess(pts)
        checked = self._band_checked(terminal)
        ref = "above the ground" if self.terrain is not None and self.above_ground else ""
        b = self.scenario.bounds
        S = pts.shape[0] - 1
        for i in range(pts.shape[0]):
            leg = max(i - 1, 0)
            along = float(np.hypot(*(pts[i, :2] - pts[leg, :2]))) if i else 0.0
            where = tuple(pts[i].tolist())
            if checked[i] and excess[i] > 0.0:
                over = z[i] > self.h_max
                edge = self.h_max if over else self.h_min
                detail = (f"{{point}} at z {_m(z[i])} m{' ' + ref if ref else ''}, {_m(excess[i])} m "
                          f"{'above the top' if over else 'below the bottom'} of the band "
                          f"({_m(self.h_min)}-{_m(self.h_max)} m)")
                out.append(Problem(leg, "band", "error", "", float(excess[i]), where, along, detail,
                                   {"z_m": float(z[i]), "band_m": [self.h_min, self.h_max], "limit_m": edge}, i))
            if not (b.x[0] <= pts[i, 0] <= b.x[1] and b.y[0] <= pts[i, 1] <= b.y[1]):
                dx = max(b.x[0] - pts[i, 0], pts[i, 0] - b.x[1], 0.0)
                dy = max(b.y[0] - pts[i, 1], pts[i, 1] - b.y[1], 0.0)
                out_by = float(math.hypot(dx, dy))
                detail = (f"{{point}} is {_m(out_by)} m outside the scenario's bounds (x {_m(b.x[0])} to "
                          f"{_m(b.x[1])}, y {_m(b.y[0])} to {_m(b.y[1])}): its airspace is not known there")
                out.append(Problem(min(leg, S - 1), "bounds", "warning", "", out_by, where, along, detail,
                                   {"outside_m": out_by}, i))
        return out

    # ------------------------------------------------------------------ ground

    def _samples(self, pts):
        """The cost's ground samples of every leg (:func:`swarmpath.cost.leg_samples`): (leg, t,
        x, y, z, ground) and the first index and count of each leg's samples."""
        from swarmpath.cost import leg_samples

        return leg_samples(self.terrain, pts[:-1], pts[1:] - pts[:-1])

    def _ground_worst(self, pts):
        seg, t, x, y, z, ground, first, counts = self._samples(pts)
        short = self.need - (z - ground)
        worst = np.maximum(np.maximum.reduceat(short, first), 0.0)
        return worst, (seg, t, x, y, z, ground, first, counts), short

    def _ground(self, pts, terminal) -> list:
        worst, (seg, t, x, y, z, ground, first, counts), short = self._ground_worst(pts)
        out = []
        hlen = np.hypot(*(pts[1:, :2] - pts[:-1, :2]).T)
        for j in np.flatnonzero((worst > 0.0) & ~terminal).tolist():
            lo, n = first[j], counts[j]
            i = lo + int(np.argmax(short[lo:lo + n]))
            above = float(z[i] - ground[i])
            detail = (f"{_m(worst[j])} m below the required clearance (D + ground_clearance = {_m(self.need)} m) "
                      f"at {{latlon}}: {_m(above)} m above the ground (z {_m(ground[i])} m)")
            out.append(Problem(j, "ground", "error", "", float(worst[j]), (float(x[i]), float(y[i]), float(z[i])),
                               float(t[i] * hlen[j]), detail,
                               {"shortfall_m": float(worst[j]), "above_ground_m": above, "ground_z_m": float(ground[i]),
                                "required_m": self.need}))
        if self.above_ground:  # the band follows the ground: a leg can leave it between its waypoints
            band = np.maximum(self.h_min - (z - ground), 0.0) + np.maximum((z - ground) - self.h_max, 0.0)
            interior = (t > 0.0) & (t < 1.0)
            ends = self._band_excess(pts)
            for j in np.flatnonzero(~terminal).tolist():
                lo, n = first[j], counts[j]
                mid = np.where(interior[lo:lo + n], band[lo:lo + n], 0.0)
                i = int(np.argmax(mid))
                if mid[i] <= max(ends[j], ends[j + 1]) + _TOL:
                    continue
                i += lo
                over = (z[i] - ground[i]) > self.h_max
                detail = (f"{_m(mid[i - lo])} m {'above the top' if over else 'below the bottom'} of the band "
                          f"({_m(self.h_min)}-{_m(self.h_max)} m above the ground) between its waypoints, at "
                          f"{{latlon}} (the cost checks the band at the waypoints)")
                out.append(Problem(j, "band", "warning", "", float(mid[i - lo]),
                                   (float(x[i]), float(y[i]), float(z[i])), float(t[i] * hlen[j]), detail,
                                   {"above_ground_m": float(z[i] - ground[i]), "band_m": [self.h_min, self.h_max]}))
        return out

    # ------------------------------------------------------------------ radars

    def _radars(self, pts) -> list:
        a, b = pts[:-1], pts[1:]
        d = point_segment_distance(self.radar_xyz, a, b)  # (S, R)
        out = []
        for j, r in zip(*np.nonzero(d <= self.radar_rmax)):
            j, r = int(j), int(r)
            dist, rmin, rmax = float(d[j, r]), float(self.radar_rmin[r]), float(self.radar_rmax[r])
            P = 1.0 if dist < rmin else (rmin / dist) ** 4
            ab = b[j] - a[j]
            den = float(ab @ ab)
            t = min(max(float((self.radar_xyz[r] - a[j]) @ ab) / den, 0.0), 1.0) if den > 0.0 else 0.0
            where = a[j] + t * ab
            hlen = float(np.hypot(*ab[:2]))
            inner = "inside r_min" if dist < rmin else f"r_min {_m(rmin)} m, r_max {_m(rmax)} m"
            detail = (f"passes {_m(dist)} m from it ({inner}): detection P = {P:.3g}, threat T P = "
                      f"{self.T * P:.3g}")
            out.append(Problem(j, "radar", "warning", f"radars[{r}]", self.T * P, tuple(where.tolist()), t * hlen,
                               detail, {"distance_m": dist, "r_min_m": rmin, "r_max_m": rmax, "detection": P}))
        return out


# --------------------------------------------------------------------------- polygon details

DEPTH_TOLERANCE = 0.01
"""Metres: the depth a leg reaches inside a polygon footprint is found to within this."""
_DEPTH_GRID = 9  # first samples over each part of a leg inside a footprint
_SPLIT = 4  # a piece that may hold a deeper point is cut into this many
_MAX_ROUNDS = 60
_CHUNK = 1 << 20  # (sample, edge) pairs evaluated at once


def _group_argmax(values: np.ndarray, groups: np.ndarray, n: int) -> np.ndarray:
    """Per group 0..n-1, the index of its largest value (-1 for an empty group)."""
    out = np.full(n, -1, dtype=np.intp)
    if not values.size:
        return out
    order = np.lexsort((values, groups))
    last = np.r_[groups[order][1:] != groups[order][:-1], True]
    out[groups[order][last]] = order[last]
    return out


def _edge_rows(ps, prism: np.ndarray):
    """Every edge of each listed prism: (row of the listing, edge index into ``ps.edges``)."""
    counts = ps.count[prism]
    row = np.repeat(np.arange(prism.size), counts)
    first = np.cumsum(counts) - counts
    return row, np.repeat(ps.start[prism] - first, counts) + np.arange(row.size)


def _expand(ps, prism: np.ndarray):
    """Every edge of each listed prism: (row of the listing, edge rows (E, 4))."""
    row, idx = _edge_rows(ps, prism)
    return row, ps.edges[idx]


def _point_edge(px, py, e) -> np.ndarray:
    ex, ey = e[:, 2] - e[:, 0], e[:, 3] - e[:, 1]
    den = ex * ex + ey * ey
    qx, qy = px - e[:, 0], py - e[:, 1]
    u = np.clip((qx * ex + qy * ey) / np.where(den > 0.0, den, 1.0), 0.0, 1.0)
    return np.hypot(qx - u * ex, qy - u * ey)


def _edge_table(ps):
    """Per edge of a PrismSet: x0, y0, ex, ey, 1 / |e|^2 (0 for a zero-length edge), kept on it."""
    table = getattr(ps, "_check_edge_table", None)
    if table is None:
        e = ps.edges
        ex, ey = e[:, 2] - e[:, 0], e[:, 3] - e[:, 1]
        den = ex * ex + ey * ey
        inv = np.divide(1.0, den, out=np.zeros_like(den), where=den > 0.0)
        table = (np.ascontiguousarray(e[:, 0]), np.ascontiguousarray(e[:, 1]), ex, ey, inv)
        ps._check_edge_table = table
    return table


def _boundary_distance(ps, prism: np.ndarray, px: np.ndarray, py: np.ndarray):
    """Distance from each point to the boundary of its prism's footprint, and the nearest edge
    (its row in ``ps.edges``); in chunks."""
    x0, y0, ex, ey, inv = _edge_table(ps)
    out = np.empty(px.size)
    nearest = np.empty(px.size, dtype=np.intp)
    counts = ps.count[prism]
    at = 0
    while at < px.size:
        total = np.cumsum(counts[at:])
        stop = at + max(1, int(np.searchsorted(total, _CHUNK, side="right")))
        row, idx = _edge_rows(ps, prism[at:stop])
        qx = px[at:stop][row] - x0[idx]
        qy = py[at:stop][row] - y0[idx]
        eX, eY = ex[idx], ey[idx]
        u = (qx * eX + qy * eY) * inv[idx]
        np.minimum(np.maximum(u, 0.0, out=u), 1.0, out=u)
        qx -= u * eX
        qy -= u * eY
        d2 = qx * qx + qy * qy
        first = np.cumsum(counts[at:stop]) - counts[at:stop]
        low = np.minimum.reduceat(d2, first)
        out[at:stop] = np.sqrt(low)
        hit = np.flatnonzero(d2 == low[row])  # the first nearest edge of each point
        keep = np.r_[True, row[hit][1:] != row[hit][:-1]]
        nearest[at:stop][row[hit][keep]] = idx[hit][keep]
        at = stop
    return out, nearest


def _edge_distance(ps, edge: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Distance from each point to one edge each (rows of ``ps.edges``)."""
    x0, y0, ex, ey, inv = _edge_table(ps)
    qx, qy = px - x0[edge], py - y0[edge]
    u = np.clip((qx * ex[edge] + qy * ey[edge]) * inv[edge], 0.0, 1.0)
    return np.hypot(qx - u * ex[edge], qy - u * ey[edge])


def _prism_details(ps, a: np.ndarray, b: np.ndarray, prism: np.ndarray):
    """For legs ``a``-``b`` (n, 2) each within D of the footprint of ``prism`` (n,): the parameter
    where the leg enters the footprint (0 when it starts inside, NaN when it does not enter), the
    depth it reaches inside (the largest distance from a point of it inside to the boundary), and
    the parameter of its point nearest to the footprint (for a leg that does not enter).

    The inside parts are found by the rule of swarmpath.airspace.segments (an edge crosses the
    line when its ends lie strictly on opposite sides; the parity of the crossings before the
    leg's start says whether it starts inside). The depth, to within :data:`DEPTH_TOLERANCE`: the
    distance to the boundary changes by at most the distance moved along the leg, so between two
    samples ``L`` apart with values ``fa`` and ``fb`` it is at most ``(fa + fb + L) / 2``; 9 samples
    over each inside part, then every piece whose bound exceeds the best sample by more than the
    tolerance is cut in four, until none does (branch and bound, all legs at once). A second bound
    prunes flat stretches (a leg along a wall): each edge's distance is convex along the leg, so on
    a piece the depth is at most the larger of the end values of the edge nearest to either end."""
    n = prism.size
    row, e = _expand(ps, prism)
    A, B = a[row], b[row]
    sx, sy = B[:, 0] - A[:, 0], B[:, 1] - A[:, 1]
    degenerate = ~(sx * sx + sy * sy > 0.0)
    lx, ly = np.where(degenerate, 1.0, sx), np.where(degenerate, 0.0, sy)
    x0, y0, x1, y1 = e[:, 0], e[:, 1], e[:, 2], e[:, 3]
    s0 = lx * (y0 - A[:, 1]) - ly * (x0 - A[:, 0])
    s1 = lx * (y1 - A[:, 1]) - ly * (x1 - A[:, 0])
    cross = (s0 > 0.0) != (s1 > 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((x0 - A[:, 0]) * (y1 - y0) - (y0 - A[:, 1]) * (x1 - x0)) / (s1 - s0)
    before = np.bincount(row[cross & (t < 0.0)], minlength=n) % 2 == 1  # starts inside
    within = cross & (t >= 0.0) & (t < 1.0) & ~degenerate[row] if n else cross
    p_w, t_w = row[within], t[within]
    order = np.lexsort((t_w, p_w))
    p_w, t_w = p_w[order], t_w[order]
    rank = np.arange(p_w.size) - np.searchsorted(p_w, p_w, side="left")
    inside_before = before[p_w] ^ (rank % 2 == 1)  # inside just before each crossing
    # the inside parts: (pair, t0, t1)
    starts_p = [np.flatnonzero(before)]
    starts_t = [np.zeros(int(before.sum()))]
    enter_p, enter_t = p_w[~inside_before], t_w[~inside_before]
    starts_p.append(enter_p)
    starts_t.append(enter_t)
    sp, st = np.concatenate(starts_p), np.concatenate(starts_t)
    ends_p = [p_w[inside_before]]
    ends_t = [t_w[inside_before]]
    has = np.zeros(n, dtype=bool)
    has[p_w] = True
    last = np.r_[p_w[1:] != p_w[:-1], True] if p_w.size else np.zeros(0, dtype=bool)
    open_end = np.zeros(n, dtype=bool)
    open_end[p_w[last]] = ~inside_before[last]  # inside after the last crossing
    open_end |= before & ~has
    ends_p.append(np.flatnonzero(open_end))
    ends_t.append(np.ones(int(open_end.sum())))
    ep, et = np.concatenate(ends_p), np.concatenate(ends_t)
    o1, o2 = np.lexsort((st, sp)), np.lexsort((et, ep))
    sp, st, et = sp[o1], st[o1], et[o2]
    enter = np.full(n, np.nan)
    first_start = np.r_[True, sp[1:] != sp[:-1]] if sp.size else np.zeros(0, dtype=bool)
    enter[sp[first_start]] = st[first_start]
    # depth: branch and bound on the inside parts (the distance to the boundary is 1-Lipschitz)
    depth = np.zeros(n)
    if sp.size:
        hl = np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])

        def at(pair, t):
            aa, bb = a[pair], b[pair]
            return aa[:, 0] + t * (bb[:, 0] - aa[:, 0]), aa[:, 1] + t * (bb[:, 1] - aa[:, 1])

        def f(pair, t):
            return _boundary_distance(ps, prism[pair], *at(pair, t))

        k = _DEPTH_GRID
        T = st[:, None] + np.linspace(0.0, 1.0, k)[None, :] * (et - st)[:, None]
        F, N = f(np.repeat(sp, k), T.reshape(-1))
        F, N = F.reshape(-1, k), N.reshape(-1, k)
        np.maximum.at(depth, sp, F.max(axis=1))
        ip = np.repeat(sp, k - 1)
        ta, tb = T[:, :-1].reshape(-1), T[:, 1:].reshape(-1)
        fa, fb = F[:, :-1].reshape(-1), F[:, 1:].reshape(-1)
        na, nb = N[:, :-1].reshape(-1), N[:, 1:].reshape(-1)
        m = _SPLIT
        inner = np.arange(1, m) / m
        for _ in range(_MAX_ROUNDS):
            # two bounds of the depth on a piece: the Lipschitz one, and (each edge's distance
            # being convex along the leg) the larger end value of the edge nearest to either end
            bound = 0.5 * (fa + fb + hl[ip] * (tb - ta))
            da_b = _edge_distance(ps, na, *at(ip, tb))  # the edge nearest at ta, seen from tb
            db_a = _edge_distance(ps, nb, *at(ip, ta))
            bound = np.minimum(bound, np.minimum(np.maximum(fa, da_b), np.maximum(db_a, fb)))
            keep = bound > depth[ip] + DEPTH_TOLERANCE
            if not keep.any():
                break
            ip, ta, tb, fa, fb, na, nb = (v[keep] for v in (ip, ta, tb, fa, fb, na, nb))
            tm = ta[:, None] + (tb - ta)[:, None] * inner[None, :]
            fm, nm = f(np.repeat(ip, m - 1), tm.reshape(-1))
            fm, nm = fm.reshape(-1, m - 1), nm.reshape(-1, m - 1)
            np.maximum.at(depth, ip, fm.max(axis=1))
            tt = np.hstack([ta[:, None], tm, tb[:, None]])
            ff = np.hstack([fa[:, None], fm, fb[:, None]])
            nn = np.hstack([na[:, None], nm, nb[:, None]])
            ip = np.repeat(ip, m)
            ta, tb = tt[:, :-1].reshape(-1), tt[:, 1:].reshape(-1)
            fa, fb = ff[:, :-1].reshape(-1), ff[:, 1:].reshape(-1)
            na, nb = nn[:, :-1].reshape(-1), nn[:, 1:].reshape(-1)
    # the nearest point of a leg that does not enter: over the edges, the four end-to-segment candidates
    closest = np.zeros(n)
    far = ~np.isfinite(enter)
    if far.any():
        sel = far[row]
        r, ee = row[sel], e[sel]
        Ar, Br = A[sel], B[sel]
        d_s = Br - Ar
        ss = np.sum(d_s * d_s, axis=1)
        ss1 = np.where(ss > 0.0, ss, 1.0)
        cand_t, cand_d = [], []
        for px, py in ((ee[:, 0], ee[:, 1]), (ee[:, 2], ee[:, 3])):
            tt = np.clip(((px - Ar[:, 0]) * d_s[:, 0] + (py - Ar[:, 1]) * d_s[:, 1]) / ss1, 0.0, 1.0)
            cand_t.append(tt)
            cand_d.append(np.hypot(Ar[:, 0] + tt * d_s[:, 0] - px, Ar[:, 1] + tt * d_s[:, 1] - py))
        for t_end, P in ((0.0, Ar), (1.0, Br)):
            cand_t.append(np.full(r.size, t_end))
            cand_d.append(_point_edge(P[:, 0], P[:, 1], ee))
        groups = np.tile(r, 4)
        tt, dd = np.concatenate(cand_t), np.concatenate(cand_d)
        pick = _group_argmax(-dd, groups, n)
        closest[far] = tt[pick[far]]
    return enter, depth, closest


# --------------------------------------------------------------------------- one checker per scenario

_CHECKERS: "dict[int, tuple[weakref.ref, PathChecker]]" = {}


def checker_for(scenario) -> PathChecker:
    """The :class:`PathChecker` of ``scenario`` (built once per scenario object)."""
    key = id(scenario)
    held = _CHECKERS.get(key)
    if held is not None and held[0]() is scenario:
        return held[1]
    checker = PathChecker(scenario)
    _CHECKERS[key] = (weakref.ref(scenario, lambda _, key=key: _forget(key)), checker)
    return checker


def _forget(key: int) -> None:
    held = _CHECKERS
    if held is not None:  # None while the interpreter shuts down
        held.pop(key, None)


def check_path(scenario, points, terminal=None) -> "list[Problem]":
    """Every problem of the ENU path ``points`` (``(M, 3)``, z above the origin) in ``scenario``:
    a list of :class:`Problem`, sorted by leg and position along it; no error means the cost's
    ``feasible`` (module docstring). ``terminal``: per leg, a take-off climb or a landing descent
    (checked against the volumes only)."""
    return checker_for(scenario).check(points, terminal)
