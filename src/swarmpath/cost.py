"""The path cost of docs/model.md §2, vectorised over a population of candidate paths.

A candidate is a decision vector ``x = [x1, y1, z1, ..., xn, yn, zn]`` of ``n`` free
waypoints; the full path is ``[start, w1, ..., wn, goal]`` (M = n + 2 points).

``F = w1 F1 + w2 F2 + w3 F3 + w4 F4`` with

* F1, length: sum of the 3D segment lengths;
* F2, threat: for every segment j and cylinder k, with ``r_in = D + R_k`` and
  ``r_out = C + D + R_k``, ``r_out - d_jk`` inside the danger band, plus the radar term
  ``T * sum_j P_r(d_r,j)`` with ``P_r = (r_min / d)^4`` between ``r_min`` and ``r_max``;
* F3, altitude: ``sum |z - (h_min + h_max) / 2|`` over all points;
* F4, smoothness: horizontal turning angles (atan2 form) plus climb-angle changes.

A path that enters a cylinder (``d_jk <= r_in``) or leaves the flight band is
infeasible and costs ``P + F + 100 v``, v being the total violation in metres. In F2 a
colliding pair contributes ``C`` (the band's value at ``d = r_in``), so F stays finite
and continuous in the geometry apart from the jump ``P``.

Over terrain (docs/model.md §7) the decision vector's z is in the scenario's altitude
reference (above the ground with ``altitude_reference = "ground"``): F1, F2 and F4 see
the path in ENU (z plus the ground under each point), the band and F3 see z as given,
and each segment is sampled every half cell for ground clearance; a sample less than
``D + ground_clearance`` above the ground makes the path infeasible, the largest
shortfall of each segment adding to v. ``[cost] model = "spso"`` is SPSO's cost
instead (docs/model.md §6, :func:`spso_terms`, numpy), ``"metabox"`` / ``"metabox-corrected"``
MetaBox's UAV cost (§9, :mod:`swarmpath.metabox.cost`, numpy).
"""

from __future__ import annotations

import os
import dataclasses
import warnings
import weakref
from dataclasses import dataclass

from pathlib import Path

import numpy as np

from swarmpath import _kernels
from swarmpath.errors import UserError
from swarmpath.geometry import point_segment_distance
from swarmpath.terrain import bilinear
from swarmpath.scenario import Scenario, ScenarioWarning, load_scenario

__all__ = ["PathCost", "CostTerms", "CostBreakdown", "VIOLATION_WEIGHT", "BACKENDS", "kernel_available"]

VIOLATION_WEIGHT = 100.0  # cost per metre of violation in an infeasible path (docs/model.md §2.6)

BACKENDS = ("auto", "numpy", "c")
"""How ``PathCost.__call__`` evaluates: ``c`` (the compiled kernel of the extension
``swarmpath._ckernel``, built at install), ``numpy`` (``PathCost.terms``, the reference),
or ``auto``: the C kernel when it was built, else numpy. The default is ``auto``, or the
environment variable ``SWARMPATH_COST_BACKEND`` when set."""

kernel_available = _kernels.available


_FLOAT64 = np.dtype(np.float64)


class BackendError(UserError, ValueError):
    """``SWARMPATH_COST_BACKEND`` names no backend (one-line message)."""


@dataclass(frozen=True)
class CostTerms:
    """Per-path arrays for a population, each of shape ``(P,)``."""

    total: np.ndarray
    length: np.ndarray  # F1
    threat: np.ndarray  # F2 = T(W) + F_radar
    altitude: np.ndarray  # F3
    smoothness: np.ndarray  # F4
    violation: np.ndarray  # v (m)
    # bool, the cost model's verdict (what its total penalises): under the paper's model the
    # geometry (no collision, every point in the band, every leg clear of the ground); under
    # SPSO's, its own finite cost (PathCost.flight_check says whether a path can be flown)
    feasible: np.ndarray
    min_clearance: np.ndarray  # horizontal distance to the nearest counted cylinder wall (m)
    min_ground: "np.ndarray | None" = None  # lowest height above the terrain along the path (m); None: no terrain


@dataclass(frozen=True)
class CostBreakdown:
    """One path's cost and its terms, as plain floats (the plan's ``cost`` object, docs/model.md §5)."""

    total: float
    length: float
    threat: float
    altitude: float
    smoothness: float
    violation: float  # metres by which the path fails to be flyable (0 when feasible)
    feasible: bool  # flyable: clear of obstacles, zones and the ground along every leg, in the band (every model)
    min_clearance: float
    min_ground_clearance: "float | None" = None  # lowest height above the terrain (m); None: no terrain
    model_feasible: "bool | None" = None  # the cost model's own verdict; None: the same as feasible

    def as_dict(self) -> dict:
        return {
            "total": self.total,
            "length": self.length,
            "threat": self.threat,
            "altitude": self.altitude,
            "smoothness": self.smoothness,
        }


class PathCost:
    """Vectorised cost of paths for one mission of a scenario: ``(P, 3n) -> (P,)``.

    Parameters
    ----------
    scenario:
        A :class:`~swarmpath.scenario.Scenario`, a built-in name or a TOML path.
    waypoints:
        ``n``, the number of free waypoints between start and goal (default 10).
    mission:
        Index of the mission (drone) whose start and goal are used.
    backend:
        How ``__call__`` (what optimizers see) evaluates: one of :data:`BACKENDS`.
        ``terms`` and ``breakdown`` always use numpy, the reference; the C kernel
        agrees with it to rounding (~1e-12 relative), so a seeded run can differ in the
        last bits between an install with the extension and one without.
    """

    def __init__(self, scenario, waypoints: int = 10, mission: int = 0, backend: "str | None" = None) -> None:
        if backend is None:
            backend = os.environ.get("SWARMPATH_COST_BACKEND", "auto") or "auto"
            if backend not in BACKENDS:
                raise BackendError(f"SWARMPATH_COST_BACKEND={backend}: choose one of {', '.join(BACKENDS)}")
        if backend not in BACKENDS:
            raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
        self._backend = backend
        self._kernel_args = None
        scenario = load_scenario(scenario)
        if int(waypoints) != waypoints or waypoints < 1:
            raise ValueError(f"waypoints must be a positive integer, got {waypoints!r}")
        if not 0 <= mission < len(scenario.missions):
            raise ValueError(f"mission index {mission} out of range (scenario has {len(scenario.missions)})")
        self.scenario = scenario
        self.n = int(waypoints)
        self.dimension = 3 * self.n
        m = scenario.missions[mission]
        # start, goal and the decision vector in the scenario's altitude reference
        self.start = np.asarray(m.start, dtype=float)
        self.goal = np.asarray(m.goal, dtype=float)
        self.terrain = scenario.terrain
        self.model = scenario.cost.model
        self.above_ground = scenario.altitude_reference == "ground"
        self.lb = np.tile(scenario.bounds.lower, self.n)
        self.ub = np.tile(scenario.bounds.upper, self.n)
        self.h_min, self.h_max = scenario.bounds.z
        self.h_mid = 0.5 * (self.h_min + self.h_max)

        D, C = scenario.drone.diameter, scenario.drone.safety_distance
        self.D, self.C = D, C
        cyl = scenario.cylinders
        self.cyl_xy = np.array([c.center for c in cyl], dtype=float).reshape(-1, 2)
        self.cyl_r = np.array([c.radius for c in cyl], dtype=float)
        self.cyl_h = np.array([c.height for c in cyl], dtype=float)
        self.r_in = D + self.cyl_r
        self.r_out = C + D + self.cyl_r
        # A volume counts for a segment whose lowest point is below its ceiling + D + C and whose
        # highest point is above its floor - D - C (docs/model.md §2.3); ENU z for the cost, the
        # decision vector's z (the scenario's altitude reference) for the route seeding.
        enu = np.array([scenario.vertical_extent(c, "enu") for c in cyl], dtype=float).reshape(-1, 2)
        ref = np.array([scenario.vertical_extent(c, "decision") for c in cyl], dtype=float).reshape(-1, 2)
        self.h_count = enu[:, 1] + D + C
        self.h_count_ref = ref[:, 1] + D + C
        self.f_count = enu[:, 0] - D - C
        self.f_count_ref = ref[:, 0] - D - C
        self.prisms = None  # the polygon volumes (swarmpath.airspace.segments.PrismSet), if any
        if scenario.prisms:
            from swarmpath.airspace.segments import PrismSet

            enu = np.array([scenario.vertical_extent(v, "enu") for v in scenario.prisms], dtype=float)
            ref = np.array([scenario.vertical_extent(v, "decision") for v in scenario.prisms], dtype=float)
            self.prisms = PrismSet(scenario.prisms, enu[:, 0] - D - C, enu[:, 1] + D + C, D, D + C)
            self.prism_count_ref = (ref[:, 0] - D - C, ref[:, 1] + D + C)
        self.ground_need = D + scenario.ground_clearance  # lowest allowed height above the terrain

        rad = scenario.radars
        self.radar_xyz = np.array([r.center for r in rad], dtype=float).reshape(-1, 3)
        self.radar_rmin = np.array([r.r_min for r in rad], dtype=float)
        self.radar_rmax = np.array([r.r_max for r in rad], dtype=float)
        if self.terrain is not None and self.above_ground and rad:
            self.radar_xyz[:, 2] += self.terrain.height(self.radar_xyz[:, 0], self.radar_xyz[:, 1])

        self.weights = scenario.cost.effective_weights
        self.radar_constant = scenario.cost.radar_constant
        self.penalty = scenario.cost.infeasible_penalty
        if self.model == "spso" and self.terrain is not None:
            _warn_negative_heights(scenario)

    # ------------------------------------------------------------------ paths

    def paths(self, X: np.ndarray) -> np.ndarray:
        """Full paths ``(P, M, 3)`` (start and goal included) from decision vectors ``(P, 3n)``."""
        X = np.asarray(X, dtype=float)
        P = X.shape[0]
        pts = np.empty((P, self.n + 2, 3))
        pts[:, 0] = self.start
        pts[:, -1] = self.goal
        pts[:, 1:-1] = X.reshape(P, self.n, 3)
        return pts

    def path(self, x: np.ndarray) -> np.ndarray:
        """The full path ``(M, 3)`` of one decision vector."""
        return self.paths(np.asarray(x, dtype=float)[None, :])[0]

    def to_enu(self, pts: np.ndarray) -> np.ndarray:
        """Points ``(..., 3)`` in the decision vector's z -> ENU (z plus the ground under them
        when z is above the ground); a copy."""
        pts = np.array(pts, dtype=float)
        if self.terrain is not None and self.above_ground:
            pts[..., 2] += self.terrain.height(pts[..., 0], pts[..., 1])
        return pts

    def from_enu(self, pts: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`to_enu`."""
        pts = np.array(pts, dtype=float)
        if self.terrain is not None and self.above_ground:
            pts[..., 2] -= self.terrain.height(pts[..., 0], pts[..., 1])
        return pts

    def encode(self, path: np.ndarray) -> np.ndarray:
        """The decision vector of a full path with this mission's start and goal."""
        path = np.asarray(path, dtype=float)
        if path.shape != (self.n + 2, 3):
            raise ValueError(f"expected a path of {self.n + 2} points, got shape {path.shape}")
        return path[1:-1].reshape(-1).copy()

    # ------------------------------------------------------------------ cost

    @property
    def backend(self) -> str:
        """The backend ``__call__`` uses: ``numpy`` or ``c`` (``auto`` resolved)."""
        if self._backend == "auto":
            self._backend = "c" if kernel_available() else "numpy"
        elif self._backend == "c" and not kernel_available():
            raise ImportError(
                "PathCost(backend='c') needs the compiled extension swarmpath._ckernel, which was not "
                "built at install (no C compiler?); reinstall with one, or use backend='numpy'"
            )
        return self._backend

    def __call__(self, X: np.ndarray) -> np.ndarray:
        if self.model != "paper":  # spso, metabox: numpy only
            return self.terms(X).total
        if self.backend == "c":
            return self._compiled(X, clearance_too=False)[0]
        return self.terms(X).total

    def fast_terms(self, X: np.ndarray) -> CostTerms:
        """Like :meth:`terms`, through the backend ``__call__`` uses."""
        if self.backend == "numpy" or self.model != "paper":
            return self.terms(X)
        out = self._compiled(X)
        total, length, threat, altitude, smoothness, violation, clearance, feasible = out[:8]
        return CostTerms(
            total=total,
            length=length,
            threat=threat,
            altitude=altitude,
            smoothness=smoothness,
            violation=violation,
            feasible=feasible > 0.0,
            min_clearance=clearance,
            min_ground=out[8] if self.terrain is not None else None,
        )

    def _compiled(self, X: np.ndarray, clearance_too: bool = True) -> np.ndarray:
        """``(8, P)`` from the C kernel: total, length, threat, altitude, smoothness,
        violation, min_clearance, feasible (1.0 or 0.0)."""
        if not (type(X) is np.ndarray and X.dtype is _FLOAT64 and X.ndim == 2):
            X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.ndim != 2 or X.shape[1] != self.dimension:
            raise ValueError(f"expected decision vectors of dimension {self.dimension}, got {X.shape[-1]}")
        if not X.flags.c_contiguous:
            X = np.ascontiguousarray(X)
        if self._kernel_args is None:
            # the scene as the kernel reads it (layout in _ckernel.c)
            cyl = np.column_stack((self.cyl_xy, self.cyl_r, self.r_in, self.r_out, self.h_count,
                                   self.f_count)).reshape(-1, 7)
            radar = np.column_stack((self.radar_xyz, self.radar_rmin, self.radar_rmax)).reshape(-1, 5)
            params = [self.h_min, self.h_max, self.h_mid, *self.weights, self.radar_constant, self.penalty,
                      VIOLATION_WEIGHT]
            prisms, edges = (np.zeros((0, 10)), np.zeros((0, 4))) if self.prisms is None else self.prisms.packed()
            self._kernel = _kernels.load().path_terms
            self._kernel_args = (
                np.array([self.start, self.goal], dtype=float),
                np.ascontiguousarray(cyl, dtype=float),
                np.ascontiguousarray(radar, dtype=float),
                np.array(params, dtype=float),
            )
            self._shape_args = (prisms, edges)
            self._ground_args = ()
            if self.terrain is not None:
                t = self.terrain
                pyramid, levels = t.pyramid
                ground = [t.x0, t.y0, t.dx, t.dy, t.sample_step, self.ground_need, float(self.above_ground),
                          t.shape[0], t.shape[1], levels.shape[0]]
                self._ground_args = (np.array(ground, dtype=float), t.heights, pyramid, levels)
        out = np.empty((8 + (self.terrain is not None), X.shape[0]))
        self._kernel(X, *self._kernel_args, out, clearance_too, *self._shape_args, *self._ground_args)
        return out

    def terms(self, X: np.ndarray) -> CostTerms:
        """Every term for a population ``X`` of shape ``(P, 3n)``."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != self.dimension:
            raise ValueError(f"expected decision vectors of dimension {self.dimension}, got {X.shape[1]}")
        return self.terms_of_paths(self.paths(X))

    def terms_of_paths(self, pts: np.ndarray) -> CostTerms:
        """Every term for full paths ``(P, M, 3)`` (any M >= 2), z in the decision vector's
        altitude reference."""
        if self.model == "spso":
            return spso_terms(self, pts)
        if self.model in ("metabox", "metabox-corrected"):  # docs/model.md §9
            from swarmpath.metabox.cost import metabox_terms

            return metabox_terms(self, pts, corrected=self.model == "metabox-corrected")
        if self.terrain is not None:
            return self._terrain_terms(pts)
        return self._terms(pts, pts)

    def _terrain_terms(self, ref: np.ndarray) -> CostTerms:
        pts = self.to_enu(ref)
        t = self._terms(pts, ref)
        shortfall, lowest = ground_samples(self.terrain, pts, self.ground_need)
        violation = t.violation + shortfall
        feasible = t.feasible & ~(shortfall > 0.0)
        total = self._total(t.length, t.threat, t.altitude, t.smoothness, feasible, violation)
        return dataclasses.replace(t, total=total, violation=violation, feasible=feasible, min_ground=lowest)

    def _total(self, length, threat, altitude, smoothness, feasible, violation) -> np.ndarray:
        """The weighted sum of the terms; an infeasible path costs ``P + sum + 100 v`` instead."""
        w = self.weights
        total = w[0] * length + w[1] * threat + w[2] * altitude + w[3] * smoothness
        return np.where(feasible, total, self.penalty + total + VIOLATION_WEIGHT * violation)

    def _terms(self, pts: np.ndarray, ref: np.ndarray) -> CostTerms:
        """The terms of the ENU paths ``pts``; ``ref``: the same points in the altitude reference
        (the band and F3), ``pts`` itself without terrain."""
        P = pts.shape[0]
        a, b = pts[:, :-1], pts[:, 1:]  # (P, S, 3)
        seg = b - a
        seg_len = np.sqrt(np.sum(seg * seg, axis=-1))
        f1 = seg_len.sum(axis=1)

        # -- threat from cylinders: exact horizontal point-to-segment distances (P, S, K)
        violation = np.zeros(P)
        threat = np.zeros(P)
        clearance = np.full(P, np.inf)
        collide_any = np.zeros(P, dtype=bool)
        if self.cyl_r.size:
            d = point_segment_distance(self.cyl_xy, a[..., :2], b[..., :2])
            low = np.minimum(a[..., 2], b[..., 2])[..., None]
            counts = (low < self.h_count) & (np.maximum(a[..., 2], b[..., 2])[..., None] > self.f_count)
            in_band = counts & (d <= self.r_out)
            threat = np.sum(np.where(in_band, self.r_out - np.maximum(d, self.r_in), 0.0), axis=(1, 2))
            collide = counts & (d <= self.r_in)
            collide_any = collide.any(axis=(1, 2))
            violation = violation + np.sum(np.where(collide, self.r_in - d, 0.0), axis=(1, 2))
            clearance = np.min(np.where(counts, d - self.cyl_r, np.inf), axis=(1, 2))

        # -- radar: exact 3D point-to-segment distance
        if self.radar_rmin.size:
            dr = point_segment_distance(self.radar_xyz, a, b)  # (P, S, R)
            pr = np.where(
                dr > self.radar_rmax,
                0.0,
                np.where(dr >= self.radar_rmin, (self.radar_rmin / np.maximum(dr, self.radar_rmin)) ** 4, 1.0),
            )
            threat = threat + self.radar_constant * pr.sum(axis=(1, 2))

        # -- altitude
        z = ref[..., 2]
        f3 = np.abs(z - self.h_mid).sum(axis=1)
        excess = np.maximum(self.h_min - z, 0.0) + np.maximum(z - self.h_max, 0.0)
        alt_violation = excess.sum(axis=1)
        violation = violation + alt_violation

        # -- threat from polygon volumes: exact horizontal segment-to-footprint distances
        if self.prisms is not None:  # added last, in the compiled kernel's order
            t_pol, v_pol, hit, c_pol = self._prism_terms(a, b)
            threat = threat + t_pol
            violation = violation + v_pol
            collide_any = collide_any | hit
            clearance = np.minimum(clearance, c_pol)

        # -- smoothness: horizontal turning angle and climb-angle change
        s = seg[..., :2]
        s0, s1 = s[:, :-1], s[:, 1:]
        cross = np.abs(s0[..., 0] * s1[..., 1] - s0[..., 1] * s1[..., 0])
        dot = np.sum(s0 * s1, axis=-1) + 0.0  # -0.0 -> +0.0, so atan2(0, dot) = 0, never pi
        phi = np.arctan2(cross, dot)  # atan2(0, 0) = 0 for zero-length projections
        hlen = np.sqrt(np.sum(s * s, axis=-1))
        theta = np.arctan2(seg[..., 2], hlen)
        f4 = np.sum(phi + np.abs(np.diff(theta, axis=1)), axis=1)

        feasible = ~collide_any & ~(np.any(excess > 0.0, axis=1))
        total = self._total(f1, threat, f3, f4, feasible, violation)
        return CostTerms(
            total=total,
            length=f1,
            threat=threat,
            altitude=f3,
            smoothness=f4,
            violation=violation,
            feasible=feasible,
            min_clearance=clearance,
        )

    def _prism_terms(self, a: np.ndarray, b: np.ndarray):
        """Per path, the polygon volumes' share of the threat and the violation, whether a
        segment collides, and the clearance (docs/model.md §2.3): for a segment and a volume
        that counts for it at distance ``d`` from the footprint, ``D + C - max(d, D)`` in the
        danger band, and within ``D`` a collision of ``D - d`` metres plus the length of the
        segment inside the footprint."""
        P, S = a.shape[:2]
        ps = self.prisms
        a2, b2 = a[..., :2].reshape(-1, 2), b[..., :2].reshape(-1, 2)
        low = np.minimum(a[..., 2], b[..., 2]).reshape(-1)
        high = np.maximum(a[..., 2], b[..., 2]).reshape(-1)
        seg, q = ps.pairs(a2, b2, low, high, reach=ps.r_out)
        d, inside = ps.distance(a2, b2, seg, q)
        path = seg // S
        seg_len = np.hypot(*(b2 - a2).T)[seg]
        threat = np.bincount(path, np.where(d <= ps.r_out, ps.r_out - np.maximum(d, ps.r_in), 0.0), minlength=P)
        collide = d <= ps.r_in
        violation = np.bincount(path, np.where(collide, ps.r_in - d + inside * seg_len, 0.0), minlength=P)
        hit = np.bincount(path, collide, minlength=P) > 0
        clearance = np.full(P, np.inf)
        np.minimum.at(clearance, path, d)
        # a path with nothing within r_out: its clearance from every volume that counts
        far = np.flatnonzero(~(clearance <= ps.r_out))
        if far.size:
            rows = (far[:, None] * S + np.arange(S)[None, :]).reshape(-1)
            seg2, q2 = ps.pairs(a2[rows], b2[rows], low[rows], high[rows], reach=None)
            d2, _ = ps.distance(a2[rows], b2[rows], seg2, q2)
            np.minimum.at(clearance, far[seg2 // S], d2)
        return threat, violation, hit, clearance

    def breakdown(self, x: np.ndarray) -> CostBreakdown:
        """The cost terms of one decision vector as floats."""
        return self.breakdown_of_path(self.path(x))

    def breakdown_of_path(self, path: np.ndarray) -> CostBreakdown:
        """The cost terms of one full path ``(M, 3)`` (any number of points).

        ``feasible`` and ``violation`` say whether the path can be flown, in every cost model
        (:meth:`flight_check`); ``model_feasible`` is the cost model's own verdict, the same
        under the paper's model.
        """
        path = np.asarray(path, dtype=float)
        t = self.terms_of_paths(path[None])
        feasible, violation, lowest = self.flight_check(path[None], t)
        return CostBreakdown(
            total=float(t.total[0]),
            length=float(t.length[0]),
            threat=float(t.threat[0]),
            altitude=float(t.altitude[0]),
            smoothness=float(t.smoothness[0]),
            violation=float(violation[0]),
            feasible=bool(feasible[0]),
            min_clearance=float(t.min_clearance[0]),
            min_ground_clearance=None if lowest is None else float(lowest[0]),
            model_feasible=bool(t.feasible[0]),
        )

    def flight_check(self, pts: np.ndarray, terms: "CostTerms | None" = None):
        """Whether full paths ``(P, M, 3)`` (z in the decision vector's reference) can be flown,
        whatever the cost model: ``(feasible, violation, lowest)``.

        The geometry of the paper's model (docs/model.md §2.3, §2.6, §7.3): no leg within
        ``D + R`` of a counted cylinder's axis or ``D`` of a polygon volume, every point in the
        band, every leg sampled every half cell and at least ``D + ground_clearance`` above the
        (bilinear) ground; ``violation`` the metres by which it fails, ``lowest`` the lowest
        height above the ground along the legs (None without terrain). Under the paper's model
        these are its own terms (``terms``, when given, are reused); under SPSO's, which sees the
        ground only at its nodes and no polygon volume, they are computed apart (numpy).
        """
        if self.model == "paper":
            t = terms if terms is not None else self.terms_of_paths(pts)
        elif self.terrain is not None:
            t = self._terrain_terms(pts)
        else:
            t = self._terms(pts, pts)
        return t.feasible, t.violation, t.min_ground

    def segment_terms(self, path: np.ndarray) -> CostTerms:
        """Per-segment terms of one full path ``(M, 3)``: arrays of shape ``(M - 1,)``.

        Segment j is scored as the two-point path ``[p_j, p_{j+1}]`` through
        :meth:`terms_of_paths`, so ``length`` and ``threat`` are exactly that segment's
        share of F1 and F2 (both are sums over segments) and ``feasible`` says whether the
        segment can be flown (no collision, in the band, clear of the ground: :meth:`flight_check`,
        in every cost model); ``altitude`` counts both end points and ``smoothness`` is 0
        (turning needs two segments), so those two do not add up to the path's F3 and F4.
        """
        path = np.asarray(path, dtype=float)
        if path.ndim != 2 or path.shape[1] != 3 or path.shape[0] < 2:
            raise ValueError(f"expected a path of at least two [x, y, z] points, got shape {path.shape}")
        pairs = np.stack([path[:-1], path[1:]], axis=1)
        t = self.terms_of_paths(pairs)
        if self.model == "paper":
            return t
        feasible, violation, _ = self.flight_check(pairs)
        return dataclasses.replace(t, feasible=feasible, violation=violation)


# --------------------------------------------------------------------------- terrain


def leg_samples(terrain, a: np.ndarray, s: np.ndarray):
    """The ground samples of legs from ``a`` (N, 3) by ``s`` (N, 3) (docs/model.md §7.3): each
    leg at ``k / n`` of its length, ``k = 0..n``, ``n = ceil(horizontal length / step)`` (at
    least 1), ``step`` half a cell. Returns (leg, t, x, y, z, ground, first, counts) per sample,
    ``first`` and ``counts`` each leg's first sample and number of them."""
    cells = np.ceil(np.sqrt(s[:, 0] * s[:, 0] + s[:, 1] * s[:, 1]) / terrain.sample_step)
    n = np.where(cells >= 1.0, cells, 1.0).astype(np.intp)
    counts = n + 1
    seg = np.repeat(np.arange(a.shape[0]), counts)
    first = np.cumsum(counts) - counts
    k = np.arange(seg.size) - np.repeat(first, counts)
    t = k / np.repeat(n, counts).astype(float)
    x = a[seg, 0] + t * s[seg, 0]
    y = a[seg, 1] + t * s[seg, 1]
    z = a[seg, 2] + t * s[seg, 2]
    ground = bilinear(terrain.heights, terrain.x0, terrain.y0, terrain.dx, terrain.dy, x, y)
    return seg, t, x, y, z, ground, first, counts


def ground_samples(terrain, pts: np.ndarray, need: float) -> "tuple[np.ndarray, np.ndarray]":
    """Ground clearance of ENU paths ``(P, M, 3)`` (docs/model.md §7.3): per path, the sum over
    segments of each one's largest shortfall ``need - (z - H)`` (0 where it is clear), and the
    lowest height above the ground, over the samples of :func:`leg_samples`: the compiled
    kernel's samples, all of them (the kernel skips the ones it proves clear)."""
    P, M, _ = pts.shape
    a = pts[:, :-1].reshape(-1, 3)
    s = (pts[:, 1:] - pts[:, :-1]).reshape(-1, 3)
    _, _, _, _, z, ground, first, _ = leg_samples(terrain, a, s)
    above = z - ground
    worst = np.maximum(np.maximum.reduceat(need - above, first), 0.0).reshape(P, M - 1)
    lowest = np.minimum.reduceat(above, first).reshape(P, M - 1).min(axis=1)
    return worst.sum(axis=1), lowest


# --------------------------------------------------------------------------- SPSO's cost


_NEGATIVE_REPORTED: "weakref.WeakSet" = weakref.WeakSet()  # maps whose negative cells were reported


def _warn_negative_heights(scenario: Scenario) -> None:
    """SPSO's cost reads a negative height as 0 (as SPSO sets them): say so once per map."""
    t = scenario.terrain
    if t in _NEGATIVE_REPORTED:
        return
    _NEGATIVE_REPORTED.add(t)
    n = t.negative_cells
    if n:
        warnings.warn(ScenarioWarning(
            f"{scenario.source}: terrain.file: {n} of {t.heights.size} cells of {Path(t.file).name} are below 0 m "
            f"(lowest {float(t.heights.min()):.6g} m); SPSO's cost model reads them as 0 m (docs/model.md §6.2), "
            "the flight check (feasible) uses the map's own heights"), stacklevel=3)


def spso_terms(cost: PathCost, ref: np.ndarray) -> CostTerms:
    """SPSO's cost (docs/model.md §6; duongpm/SPSO's MyCost.m re-implemented) of paths
    ``(P, M, 3)`` whose z is above the ground.

    * ground: the nearest node, ``H(round(y), round(x))`` with MATLAB's round (half away
      from zero) on the node index, for every point (start and goal too); negative heights
      read as 0, as SPSO sets them;
    * J1: 3D length with ``z_abs = z + H``;
    * J2: per segment and cylinder (every cylinder counts at every height), 0 beyond
      ``R + D + C``, ``(R + D + C) - d`` in the danger band, infinite within ``R + D``;
    * J3: ``sum |z_i - (zmin + zmax) / 2|`` over the free nodes, infinite for ``z_i < 0``;
    * J4 (degrees): turning angles above 45 and climb-angle changes above 45, a zero-length
      horizontal projection replaced by the nearest non-zero one before (segment i) or
      after (segment i + 1) it;
    * total ``b1 J1 + b2 J2 + b3 J3 + b4 J4`` (5, 1, 10, 1). An infinite term makes the path
      infeasible: its colliding pairs count ``C`` in J2 (the band's value at ``R + D``), its
      negative z count ``|z - mid|`` in J3, and it costs ``P + total + 100 v``.
    """
    P, M, _ = ref.shape
    t = cost.terrain
    if t is not None:
        H = np.maximum(t.nearest(ref[..., 0], ref[..., 1]), 0.0)
    else:
        H = np.zeros(ref.shape[:2])
    x, y = ref[..., 0], ref[..., 1]
    z_abs = ref[..., 2] + H
    dx, dy, dz = np.diff(x, axis=1), np.diff(y, axis=1), np.diff(z_abs, axis=1)
    j1 = np.sqrt(dx * dx + dy * dy + dz * dz).sum(axis=1)

    violation = np.zeros(P)
    j2 = np.zeros(P)
    collide_any = np.zeros(P, dtype=bool)
    clearance = np.full(P, np.inf)
    if cost.cyl_r.size:
        a, b = ref[:, :-1, :2], ref[:, 1:, :2]
        d = point_segment_distance(cost.cyl_xy, a, b)  # (P, S, K)
        r_in, r_out = cost.r_in, cost.r_out
        collide = d < r_in
        band = np.where(d > r_out, 0.0, np.where(collide, cost.C, r_out - d))
        j2 = band.sum(axis=(1, 2))
        collide_any = collide.any(axis=(1, 2))
        violation = violation + np.where(collide, r_in - d, 0.0).sum(axis=(1, 2))
        clearance = (d - cost.cyl_r).min(axis=(1, 2))

    z_free = ref[:, 1:-1, 2]
    j3 = np.abs(z_free - cost.h_mid).sum(axis=1)
    below = z_free < 0.0
    violation = violation + np.where(below, -z_free, 0.0).sum(axis=1)

    # J4: horizontal projections, a zero one replaced by its nearest non-zero neighbour
    S = M - 1
    nonzero = (dx != 0.0) | (dy != 0.0)  # (P, S)
    idx = np.broadcast_to(np.arange(S), (P, S))
    back = np.maximum.accumulate(np.where(nonzero, idx, -1), axis=1)  # nearest non-zero at or before
    fwd = np.flip(np.minimum.accumulate(np.flip(np.where(nonzero, idx, S), axis=1), axis=1), axis=1)
    i = np.arange(S - 1)
    b1 = np.where(back[:, i] >= 0, back[:, i], 0)  # none before: segment 0 (zero), as SPSO's loop ends
    f2 = np.where(fwd[:, i + 1] < S, fwd[:, i + 1], S - 1)  # none after: the last segment (zero)
    rows = np.arange(P)[:, None]
    s1x, s1y = dx[rows, b1], dy[rows, b1]
    s2x, s2y = dx[rows, f2], dy[rows, f2]
    climb1 = np.degrees(np.arctan2(dz[:, i], np.hypot(s1x, s1y)))
    climb2 = np.degrees(np.arctan2(dz[:, i + 1], np.hypot(s2x, s2y)))
    turn = np.degrees(np.arctan2(np.abs(s1x * s2y - s1y * s2x), s1x * s2x + s1y * s2y + 0.0))
    dclimb = np.abs(climb2 - climb1)
    j4 = np.where(np.abs(turn) > 45.0, np.abs(turn), 0.0).sum(axis=1) + np.where(dclimb > 45.0, dclimb, 0.0).sum(axis=1)

    feasible = ~collide_any & ~below.any(axis=1)
    total = cost._total(j1, j2, j3, j4, feasible, violation)
    return CostTerms(total=total, length=j1, threat=j2, altitude=j3, smoothness=j4, violation=violation,
                     feasible=feasible, min_clearance=clearance)
