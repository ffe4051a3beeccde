"""DWA and IDWA local planners of docs/model.md §4.3 and §4.4, vectorised over the window's samples.

Every sample ``(v, w1, w2)`` of the dynamic window is rolled out over the horizon
(``kinematics.rollout``, exact, all samples and times at once) and scored:

* heading: ``pi`` minus the 3D angle between the rollout's final direction and the
  direction from its final point to the lookahead point on the global path;
* dist: the smallest clearance along the rollout (drone surface to the surface of a
  static volume: a cylinder or a polygon prism between its floor and ceiling; a moving
  sphere predicted with its current velocity, or another drone predicted the same way),
  capped at ``clearance_cap``;
* vel: the speed ``v``;
* change (IDWA only): ``1 / (|v - v_now| + eps)``.

A rollout whose clearance drops below ``C / 2`` (drone centre closer than ``D/2 + C/2``
to anything) or that leaves the altitude band is inadmissible. Each term is normalised
over the admissible samples to [0, 1] (``(term - min) / (max - min)``; a term that is
the same for every sample contributes nothing), and the score

    G = alpha' heading + beta dist + gamma vel [+ delta change]

is maximised (the paper's smoothing sigma is taken as the identity; it does not move the
maximum). DWA uses ``alpha' = alpha``; IDWA the adaptive weight
``alpha' = alpha (1 - a_obs / a + mu)`` (``heading_adapt = "sentence"``, default) or
``alpha (a_obs / a + mu)`` (``"formula"``, the paper's printed formula), where ``a`` is
the detection disk's area and ``a_obs`` the part of it covered by obstacle
cross-sections at the drone's altitude (exact circle-circle and polygon-disc intersections).

Vertical rule for the static volumes (cylinders and prisms alike): a volume is the solid
between its floor and ceiling, and a point's distance to it is the Euclidean distance to that
solid, ``sqrt(h^2 + g^2)`` with ``h`` the horizontal distance to the footprint and ``g`` how far
the point is below the floor or above the ceiling (0 between them). So beside a volume the
distance is horizontal, over its roof (or under its floor) a drone is clear of it by the
height gap, and a point inside is at 0 (inadmissible). For a cylinder this is the
wall-or-top-disk distance it always had (signed: negative inside its wall), with the bottom
disk under a floor added.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarmpath.airspace.distance import PackedPrisms, index_ranges
from swarmpath.dynamic.kinematics import direction, rollout
from swarmpath.dynamic.window import window_samples

__all__ = [
    "LOCAL_PLANNERS",
    "HEADING_ADAPT",
    "circle_intersection_area",
    "obstacle_area_fraction",
    "World",
    "Decision",
    "LocalPlanner",
]

LOCAL_PLANNERS = ("dwa", "idwa")
HEADING_ADAPT = ("sentence", "formula")
_PIECE = 5  # rollout steps per piece in the prism distance's pruning (LocalPlanner.prism_distance)


def circle_intersection_area(r1, r2, d):
    """Area shared by circles of radii ``r1``, ``r2`` whose centres are ``d`` apart (elementwise).

    Disjoint: 0; one inside the other: the smaller disk; otherwise the lens
    ``r1^2 acos(c1) + r2^2 acos(c2) - sqrt(...) / 2`` with
    ``c1 = (d^2 + r1^2 - r2^2) / (2 d r1)``.
    """
    r1, r2, d = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (r1, r2, d)))
    out = np.zeros(d.shape)
    small = np.minimum(r1, r2)
    inside = d <= np.abs(r1 - r2)
    out = np.where(inside, np.pi * small * small, out)
    lens = (~inside) & (d < r1 + r2)
    dd = np.where(lens, d, 1.0)
    rr1 = np.where(lens, r1, 1.0)
    rr2 = np.where(lens, r2, 1.0)
    c1 = np.clip((dd * dd + rr1 * rr1 - rr2 * rr2) / (2.0 * dd * rr1), -1.0, 1.0)
    c2 = np.clip((dd * dd + rr2 * rr2 - rr1 * rr1) / (2.0 * dd * rr2), -1.0, 1.0)
    k = (-dd + rr1 + rr2) * (dd + rr1 - rr2) * (dd - rr1 + rr2) * (dd + rr1 + rr2)
    area = rr1 * rr1 * np.arccos(c1) + rr2 * rr2 * np.arccos(c2) - 0.5 * np.sqrt(np.maximum(k, 0.0))
    return np.where(lens, area, out)


@dataclass(frozen=True)
class World:
    """What one drone sees at one instant (every array may have zero rows).

    Static cylinders: ``cyl_xy (C, 2)``, ``cyl_r (C,)``, ``cyl_h (C,)`` (top height, inf for
    no-fly zones), ``cyl_f (C,)`` (floor, default -inf: from the ground). Spheres (moving
    obstacles and other drones alike): centres ``sph_c (O, 3)``, velocities ``sph_v (O, 3)``,
    radii ``sph_r (O,)``; they are predicted at constant velocity. Static polygon volumes:
    ``prisms``, a :class:`~swarmpath.airspace.distance.PackedPrisms` (floors and ceilings in
    ENU z; default none). Heights are ENU z.
    """

    cyl_xy: np.ndarray
    cyl_r: np.ndarray
    cyl_h: np.ndarray
    sph_c: np.ndarray
    sph_v: np.ndarray
    sph_r: np.ndarray
    cyl_f: "np.ndarray | None" = None
    prisms: "PackedPrisms | None" = None

    def __post_init__(self) -> None:
        if self.cyl_f is None:
            object.__setattr__(self, "cyl_f", np.full(len(self.cyl_r), -np.inf))
        if self.prisms is None:
            object.__setattr__(self, "prisms", _NO_PRISMS)


_NO_PRISMS = PackedPrisms()


def obstacle_area_fraction(position, detection_range: float, world: World) -> float:
    """``a_obs / a``: share of the horizontal detection disk covered by obstacle cross-sections.

    At the drone's altitude z, a cylinder contributes its disk and a prism its polygon if z
    is between the volume's floor and ceiling (exact polygon-disc area,
    :meth:`PackedPrisms.disc_area`); a sphere of radius r at height h contributes a disk of
    radius ``sqrt(r^2 - (z - h)^2)`` when ``|z - h| < r``. Overlaps between obstacles are
    counted once per obstacle; the share is clipped to 1.
    """
    p = np.asarray(position, dtype=float)
    a = np.pi * detection_range**2
    covered = 0.0
    if world.cyl_r.size:
        d = np.hypot(world.cyl_xy[:, 0] - p[0], world.cyl_xy[:, 1] - p[1])
        r = np.where((p[2] <= world.cyl_h) & (p[2] >= world.cyl_f), world.cyl_r, 0.0)
        covered += float(np.sum(circle_intersection_area(detection_range, r, d)))
    if world.sph_r.size:
        dz = world.sph_c[:, 2] - p[2]
        r = np.sqrt(np.maximum(world.sph_r**2 - dz * dz, 0.0))
        d = np.hypot(world.sph_c[:, 0] - p[0], world.sph_c[:, 1] - p[1])
        covered += float(np.sum(circle_intersection_area(detection_range, r, d)))
    if len(world.prisms):
        covered += float(np.sum(world.prisms.disc_area(p[0], p[1], detection_range, z=p[2])))
    return min(covered / a, 1.0)


@dataclass(frozen=True)
class Decision:
    """One cycle's choice: the control, whether the drone had to brake, and diagnostics."""

    control: np.ndarray  # (v, w1, w2)
    braked: bool
    admissible: int  # admissible samples out of the window's
    samples: int
    heading_weight: float  # alpha' used this cycle
    clearance: float  # predicted minimum clearance of the chosen rollout (m)
    # IDWA only: whether plain DWA (alpha, no change term), scoring the same rollouts, would
    # have chosen another command this cycle; None for DWA.
    dwa_differs: "bool | None" = None


class LocalPlanner:
    """DWA (``local="dwa"``) or IDWA (``local="idwa"``) for one drone of a scenario."""

    def __init__(self, scenario, local: str = "idwa", heading_adapt: "str | None" = None, dynamics=None) -> None:
        if local not in LOCAL_PLANNERS:
            raise ValueError(f"local planner must be one of {', '.join(LOCAL_PLANNERS)}, got {local!r}")
        self.dyn = dyn = dynamics if dynamics is not None else scenario.dynamics
        heading_adapt = heading_adapt or dyn.heading_adapt
        if heading_adapt not in HEADING_ADAPT:
            raise ValueError(f"heading_adapt must be one of {', '.join(HEADING_ADAPT)}, got {heading_adapt!r}")
        self.local = local
        self.heading_adapt = heading_adapt if local == "idwa" else None
        self.D = scenario.drone.diameter
        self.C = scenario.drone.safety_distance
        self.z_band = scenario.bounds.z
        # over terrain: rollouts keep the band in the scenario's altitude reference and stay
        # C / 2 clear of the ground like any obstacle; cylinder tops are ENU (World.cyl_h)
        self.terrain = scenario.terrain
        self.above_ground = scenario.altitude_reference == "ground"
        self.ceiling = self.z_band[1]  # below it a cylinder can be flown over (ENU z)
        if self.terrain is not None and self.above_ground:
            self.ceiling = float(self.terrain.heights.max()) + self.z_band[1]
        # above it a volume's floor can be flown under (ENU z); a floor at or below it is the
        # ground's for every point of the band
        self.lowest = self.z_band[0]
        if self.terrain is not None and self.above_ground:
            self.lowest = float(self.terrain.heights.min()) + self.z_band[0]
        k = max(1, int(round(dyn.horizon / dyn.dt)))
        self.times = dyn.dt * np.arange(1, k + 1)

    def heading_weight(self, position, world: World) -> float:
        """alpha' of this cycle (alpha itself for DWA)."""
        alpha = self.dyn.alpha
        if self.local == "dwa":
            return alpha
        share = obstacle_area_fraction(position, self.dyn.detection_range, world)
        if self.heading_adapt == "sentence":
            return alpha * (1.0 - share + self.dyn.mu)
        return alpha * (share + self.dyn.mu)

    def relevant(self, position, world: World) -> World:
        """The obstacles that can matter this cycle.

        A rollout stays within ``v_max * horizon`` of the drone; an obstacle whose surface
        (after its own predicted motion) stays further than that plus the larger of the
        clearance cap and ``C / 2`` cannot change any score or admissibility, so it is
        dropped. This keeps the cost of a cycle to the few obstacles nearby. A prism is kept
        when its bounding box, extruded over its floor and ceiling, is within that reach.
        """
        p = np.asarray(position, dtype=float)
        reach = self.dyn.v_max * self.dyn.horizon + max(self.dyn.clearance_cap, 0.5 * self.C) + self.D + 1.0
        keep_c = np.hypot(world.cyl_xy[:, 0] - p[0], world.cyl_xy[:, 1] - p[1]) - world.cyl_r <= reach
        speed = np.sqrt(np.sum(world.sph_v * world.sph_v, axis=-1))
        keep_s = (np.sqrt(np.sum((world.sph_c - p) ** 2, axis=-1)) - world.sph_r
                  - speed * self.dyn.horizon <= reach)
        prisms = world.prisms
        if len(prisms):
            prisms = prisms.take(prisms.box_distance(p[0], p[1], p[2]) <= reach)
        return World(world.cyl_xy[keep_c], world.cyl_r[keep_c], world.cyl_h[keep_c],
                     world.sph_c[keep_s], world.sph_v[keep_s], world.sph_r[keep_s],
                     cyl_f=world.cyl_f[keep_c], prisms=prisms)

    def _solid(self, world: World) -> np.ndarray:
        """The cylinders whose top or floor a rollout in the band can pass (measured to the
        solid at every step; the others are walls, measured horizontally)."""
        return (world.cyl_h < self.ceiling) | (world.cyl_f > self.lowest)

    def rollout_clearance(self, p, vs, unit, world: World, xyz=None) -> np.ndarray:
        """Minimum clearance (m, drone surface to obstacle surface) of every rollout.

        Rollout j of speed v is ``p + v u_j(t)``, so with ``A = p - c`` the squared distance
        to a centre c is ``|A|^2 + 2 v u.A + v^2 |u|^2``: the products are formed once per
        (w1, w2) pair and combined for every speed. ``vs (nv,)``, ``unit (P, K, 3)``; returns
        ``(nv * P,)`` in the window's v-major order. ``xyz`` (the full rollouts) is needed only
        for cylinders that can be flown over or under.
        """
        nv, P = len(vs), unit.shape[0]
        best = np.full((nv, P), np.inf)
        v = vs[:, None, None, None]
        if world.cyl_r.size:
            over = self._solid(world)
            wall = ~over
            if wall.any():
                A = p[:2] - world.cyl_xy[wall]  # (C, 2)
                ua = unit[..., 0, None] * A[:, 0] + unit[..., 1, None] * A[:, 1]  # (P, K, C)
                uu = unit[..., 0] ** 2 + unit[..., 1] ** 2  # (P, K)
                d2 = np.sum(A * A, axis=1) + 2.0 * v * ua + (v * v) * uu[..., None]
                side = np.sqrt(np.maximum(np.min(d2, axis=2), 0.0)) - world.cyl_r[wall]  # (nv, P, C)
                best = np.minimum(best, side.min(axis=2))
            if over.any():
                # A cylinder whose top is below the band's ceiling can be flown over: measure to
                # the solid (wall or top disk) at every step.
                X, Y, Z = xyz[..., 0, None], xyz[..., 1, None], xyz[..., 2, None]
                dx = X - world.cyl_xy[over, 0]
                dy = Y - world.cyl_xy[over, 1]
                side_k = np.sqrt(dx * dx + dy * dy) - world.cyl_r[over]
                above = Z - world.cyl_h[over]
                surf = np.where(above > 0.0, np.sqrt(np.maximum(side_k, 0.0) ** 2 + np.maximum(above, 0.0) ** 2),
                                side_k)
                floor = world.cyl_f[over]
                if np.any(floor > -np.inf):  # under a floor: measure to the bottom disk
                    below = floor - Z
                    surf = np.where(below > 0.0, np.sqrt(np.maximum(side_k, 0.0) ** 2 + below * below), surf)
                best = np.minimum(best, surf.min(axis=(1, 2)).reshape(nv, P))
        if len(world.prisms):
            best = np.minimum(best, self.prism_distance(p, vs, unit, world.prisms).reshape(nv, P))
        if world.sph_r.size:
            A = p - (world.sph_c + self.times[:, None, None] * world.sph_v)  # (K, O, 3)
            ua = np.einsum("pkd,kod->pko", unit, A)
            uu = np.sum(unit * unit, axis=-1)
            d2 = np.sum(A * A, axis=-1) + 2.0 * v * ua + (v * v) * uu[..., None]  # (nv, P, K, O)
            surf = np.sqrt(np.maximum(np.min(d2, axis=2), 0.0)) - world.sph_r
            best = np.minimum(best, surf.min(axis=2))
        return best.reshape(-1) - 0.5 * self.D

    def prism_distance(self, p, vs, unit, prisms: PackedPrisms) -> np.ndarray:
        """Smallest distance (m, drone centre to the solid) of every rollout to the prisms,
        ``(nv * P,)`` in the window's v-major order; inf where none is near.

        Exact where it matters: a rollout whose true distance is at most ``far = max(
        clearance_cap, C / 2) + D + 1`` gets it exactly; one further from every prism gets a
        value above ``far`` (or inf), which scores and is admitted the same (the rule of
        :meth:`relevant`, per rollout). Pruning, all in array expressions:

        1. Each (w1, w2) pair's rollouts are cut into pieces of ``_PIECE`` steps; a piece, over
           every speed of the window, stays in the box ``p + [min, max](v u)`` (v >= 0). A
           (piece, prism) pair whose boxes (the prism's over its floor and ceiling) are
           further apart than ``far`` is dropped; so is a (piece, edge) pair.
        2. An upper bound ``U`` of each pair's rollout distance: the distance from each
           piece's middle point at the middle speed to the kept edges (a footprint distance
           is at most any edge's distance), plus how far the other speeds' points are from it
           (a distance is 1-Lipschitz). An edge or prism further than ``U`` from a piece
           cannot hold the rollout's nearest point and is dropped.
        3. The kept (piece, edge) pairs are measured at every step and speed; containment
           (even-odd) is counted where a piece's box overlaps a footprint's, with the edges
           a ray from the piece towards +x can cross; the vertical gap to ``[floor, ceiling]``
           gives the distance to the solid.
        """
        nv, P, K = len(vs), unit.shape[0], unit.shape[1]
        out = np.full((nv, P), np.inf)
        far = max(self.dyn.clearance_cap, 0.5 * self.C) + self.D + 1.0
        kc = min(_PIECE, K)
        C = -(-K // kc)
        u = unit
        if C * kc > K:  # pad the last piece with copies of the last step (same minimum)
            u = np.concatenate([unit, np.repeat(unit[:, -1:], C * kc - K, axis=1)], axis=1)
        u = u.reshape(P * C, kc, 3)  # piece s = j * C + c of pair j
        v_lo, v_hi = float(vs.min()), float(vs.max())
        steps = np.ascontiguousarray(u.transpose(1, 0, 2))  # (kc, S, 3): reduced over its first axis
        umin, umax = steps.min(axis=0), steps.max(axis=0)  # (S, 3)
        lo = p + np.minimum(v_lo * umin, v_hi * umin)
        hi = p + np.maximum(v_lo * umax, v_hi * umax)
        # 1. (piece, prism) and (piece, edge) pairs within far
        b = prisms.bbox
        gx = np.maximum(np.maximum(b[:, 0] - hi[:, 0, None], lo[:, 0, None] - b[:, 2]), 0.0)  # (S, N)
        gy = np.maximum(np.maximum(b[:, 1] - hi[:, 1, None], lo[:, 1, None] - b[:, 3]), 0.0)
        gz = np.maximum(np.maximum(prisms.floor - hi[:, 2, None], lo[:, 2, None] - prisms.ceiling), 0.0)
        gap2 = gx * gx + gy * gy + gz * gz
        ps, pn = np.nonzero(gap2 <= far * far)  # pairs, sorted by piece
        if ps.size == 0:
            return out.reshape(-1)
        pgap2 = gap2[ps, pn]
        pgz = gz[ps, pn]
        overlap = (gx[ps, pn] == 0.0) & (gy[ps, pn] == 0.0)
        counts = prisms.counts[pn]
        ipair = np.repeat(np.arange(ps.size), counts)  # item = (pair, edge), grouped by pair
        iedge = index_ranges(prisms.start[pn], counts)
        eb = prisms.edge_box[iedge]
        si = ps[ipair]
        ex = np.maximum(np.maximum(eb[:, 0] - hi[si, 0], lo[si, 0] - eb[:, 2]), 0.0)
        ey = np.maximum(np.maximum(eb[:, 1] - hi[si, 1], lo[si, 1] - eb[:, 3]), 0.0)
        lb2 = ex * ex + ey * ey + pgz[ipair] ** 2
        # 2. the upper bound U per (w1, w2) pair from each piece's middle point, middle speed
        v_mid = 0.5 * (v_lo + v_hi)
        mid = u[:, kc // 2]  # (S, 3)
        rep = p + v_mid * mid
        spread = 0.5 * (v_hi - v_lo) * np.sqrt(np.sum(mid * mid, axis=-1))  # (S,)
        it = np.flatnonzero(lb2 <= far * far)
        d2 = prisms.edge_d2(rep[si[it], 0], rep[si[it], 1], iedge[it])
        h2 = np.full(ps.size, np.inf)
        np.minimum.at(h2, ipair[it], d2)
        zr = rep[ps, 2]
        g = np.maximum(np.maximum(prisms.floor[pn] - zr, zr - prisms.ceiling[pn]), 0.0)
        bound = np.full(P * C, np.inf)
        np.minimum.at(bound, ps, np.sqrt(h2 + g * g) + spread[ps])
        lim = np.minimum(bound.reshape(P, C).min(axis=1), far)  # (P,)
        lim2 = (lim * lim)[ps // C]  # per pair
        keep_pair = pgap2 <= lim2
        act = np.flatnonzero(keep_pair)
        if act.size == 0:
            return out.reshape(-1)
        row = np.full(ps.size, -1)
        row[act] = np.arange(act.size)
        # 3. exact distances of the kept pieces' points: (pair, speed, step)
        H2 = np.full((act.size, nv, kc), np.inf)
        it = np.flatnonzero(keep_pair[ipair] & (lb2 <= lim2[ipair]))
        if it.size:
            uu = u[si[it]]  # (Q, kc, 3)
            X = p[0] + vs[:, None] * uu[:, None, :, 0]  # (Q, nv, kc)
            Y = p[1] + vs[:, None] * uu[:, None, :, 1]
            d2 = prisms.edge_d2(X, Y, iedge[it][:, None, None])
            first = np.flatnonzero(np.r_[True, ipair[it][1:] != ipair[it][:-1]])
            H2[row[ipair[it][first]]] = np.minimum.reduceat(d2, first, axis=0)
        inside = keep_pair & overlap
        if inside.any():
            # the edges a ray towards +x from a point of the piece can cross: y-ranges that
            # overlap the piece's, not wholly left of it
            cand = (inside[ipair] & (eb[:, 1] <= hi[si, 1]) & (eb[:, 3] > lo[si, 1]) & (eb[:, 2] >= lo[si, 0]))
            it = np.flatnonzero(cand)
            if it.size:
                uu = u[si[it]]
                X = p[0] + vs[:, None] * uu[:, None, :, 0]
                Y = p[1] + vs[:, None] * uu[:, None, :, 1]
                cross = prisms.edge_cross(X, Y, iedge[it][:, None, None]).astype(np.intp)
                first = np.flatnonzero(np.r_[True, ipair[it][1:] != ipair[it][:-1]])
                odd = (np.add.reduceat(cross, first, axis=0) % 2) == 1
                rows = row[ipair[it][first]]
                H2[rows] = np.where(odd, 0.0, H2[rows])
        Z = p[2] + vs[:, None] * u[ps[act], None, :, 2]  # (A, nv, kc)
        n = pn[act, None, None]
        g = np.maximum(np.maximum(prisms.floor[n] - Z, Z - prisms.ceiling[n]), 0.0)
        dist = np.sqrt(H2 + g * g).min(axis=2)  # (A, nv)
        j = ps[act] // C
        np.minimum.at(out, (np.arange(nv)[None, :], j[:, None]), dist)
        return out.reshape(-1)

    def choose(self, state, rates, target, world: World, goal=None) -> Decision:
        """The control for the next dt from ``state`` (x, y, z, psi, gamma, v), the current
        rates ``(w1, w2)`` and the lookahead point ``target``.

        With ``goal`` given, a rollout that passes within ``goal_tolerance`` of it gets the
        best heading score (the drone lands there), so a drone does not circle a goal it
        would overshoot at speed.
        """
        dyn = self.dyn
        x, y, z, psi, gamma, v_now = (float(s) for s in state)
        p = np.array([x, y, z])
        samples = window_samples(v_now, float(rates[0]), float(rates[1]), gamma, dyn)
        v, w1, w2 = samples[:, 0], samples[:, 1], samples[:, 2]
        # The grid is v-major and a rollout is linear in v (x = p + v * u(w1, w2, t)), so the
        # trigonometry is done once per (w1, w2) pair and scaled by every speed.
        nv = dyn.window[0]
        pairs = samples.shape[0] // nv
        unit, psi_t, gamma_t = rollout(np.zeros(3), psi, gamma, np.ones(pairs), w1[:pairs], w2[:pairs],
                                       self.times, dyn.gamma_max)
        vs = v.reshape(nv, pairs)[:, 0]
        psi_end = np.tile(psi_t[:, -1], nv)
        gamma_end = np.tile(gamma_t[:, -1], nv)
        near = self.relevant(p, world)
        # The band check and the end points need no full rollout array (v >= 0 scales u).
        uz = unit[..., 2]
        zlo = z + np.outer(vs, uz.min(axis=1)).reshape(-1)
        zhi = z + np.outer(vs, uz.max(axis=1)).reshape(-1)
        in_band = (zlo >= self.z_band[0]) & (zhi <= self.z_band[1])
        end = (p + vs[:, None, None] * unit[None, :, -1]).reshape(-1, 3)
        goal_near = goal is not None and float(np.linalg.norm(np.asarray(goal, dtype=float) - p)) <= (
            dyn.v_max * dyn.horizon + dyn.goal_tolerance)
        xyz = None
        if goal_near or np.any(self._solid(near)) or self.terrain is not None:
            xyz = (p + vs[:, None, None, None] * unit[None]).reshape(-1, len(self.times), 3)
        if near.cyl_r.size or near.sph_r.size or len(near.prisms):
            clearance = self.rollout_clearance(p, vs, unit, near, xyz)
        else:
            clearance = np.full(len(samples), np.inf)
        if self.terrain is not None:
            above = xyz[..., 2] - self.terrain.height(xyz[..., 0], xyz[..., 1])  # (samples, K)
            clearance = np.minimum(clearance, above.min(axis=1) - 0.5 * self.D)
            if self.above_ground:
                in_band = (above.min(axis=1) >= self.z_band[0]) & (above.max(axis=1) <= self.z_band[1])
        admissible = in_band & (clearance >= 0.5 * self.C)
        n_adm = int(admissible.sum())
        alpha1 = self.heading_weight(p, world)  # the whole detection disk, not only what is in reach
        if n_adm == 0:
            # Brake: the slowest command of the window (hover when v_min = 0 is reachable),
            # steering to the rollout that keeps the most clearance.
            slow = v == v.min()
            i = int(np.argmax(np.where(slow, np.where(in_band, clearance, clearance - 1e6), -np.inf)))
            # DWA brakes the same way: the terms play no part here.
            return Decision(samples[i].copy(), True, 0, len(samples), alpha1, float(min(clearance[i], 1e9)),
                            False if self.local == "idwa" else None)

        u = direction(psi_end, gamma_end)
        to_target = np.asarray(target, dtype=float) - end
        norm = np.sqrt(np.sum(to_target * to_target, axis=-1))
        cos = np.sum(u * to_target, axis=-1) / np.where(norm > 0.0, norm, 1.0)
        heading = np.pi - np.arccos(np.clip(np.where(norm > 0.0, cos, 1.0), -1.0, 1.0))
        if goal_near:
            g = np.asarray(goal, dtype=float)
            reach2 = np.min(np.sum((xyz - g) ** 2, axis=-1), axis=1)
            heading = np.where(reach2 <= dyn.goal_tolerance**2, np.pi, heading)
        dist = np.minimum(clearance, dyn.clearance_cap)
        # dist: differences of less than C (the danger band's width) count in proportion to C (_best)
        terms = [(alpha1, heading), (dyn.beta, dist, self.C), (dyn.gamma, v)]
        if self.local == "idwa":
            terms.append((dyn.delta, 1.0 / (np.abs(v - v_now) + dyn.change_eps)))
        i = _best(terms, admissible)
        differs = None
        if self.local == "idwa":
            # What plain DWA would choose from the same rollouts: alpha instead of alpha', no
            # change term (the same arithmetic as a DWA planner's own cycle).
            j = _best([(dyn.alpha, heading), (dyn.beta, dist, self.C), (dyn.gamma, v)], admissible)
            differs = not np.array_equal(samples[i], samples[j])
        return Decision(samples[i].copy(), False, n_adm, len(samples), alpha1, float(clearance[i]), differs)


def _best(terms, admissible) -> int:
    """Index of the admissible sample with the highest ``sum(weight * normalised term)``.

    ``terms``: ``(weight, values)`` or ``(weight, values, resolution)``. Each term is
    normalised over the admissible samples, ``(x - min) / (max - min)``; with a
    ``resolution``, ``(x - min) / max(max - min, resolution)``: a spread smaller than the
    resolution counts in proportion to it, not as a whole unit. (dist: its spread across the
    window can be centimetres, when every rollout's nearest point is near where the drone is
    now; min-max weighed those centimetres like the heading's whole range, docs/dynamic.md.)
    A term equal for all of them (or weighted 0) adds nothing. Ties go to the first sample.
    """
    score = np.zeros(admissible.shape[0])
    for weight, term, *resolution in terms:  # a handful of terms, each a vector over all samples
        lo = float(np.min(term, where=admissible, initial=np.inf))
        hi = float(np.max(term, where=admissible, initial=-np.inf))
        if weight and hi > lo:
            span = max(hi - lo, resolution[0]) if resolution else hi - lo
            score += (weight / span) * (term - lo)
    return int(np.argmax(np.where(admissible, score, -np.inf)))
