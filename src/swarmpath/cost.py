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
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from swarmpath import _kernels
from swarmpath.errors import UserError
from swarmpath.geometry import point_segment_distance
from swarmpath.scenario import Scenario, load_scenario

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
    feasible: np.ndarray  # bool, from the geometry: no collision, every point in the band
    min_clearance: np.ndarray  # horizontal distance to the nearest counted cylinder wall (m)


@dataclass(frozen=True)
class CostBreakdown:
    """One path's cost and its terms, as plain floats (the plan's ``cost`` object, docs/model.md §5)."""

    total: float
    length: float
    threat: float
    altitude: float
    smoothness: float
    violation: float
    feasible: bool
    min_clearance: float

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
        self.start = np.asarray(m.start, dtype=float)
        self.goal = np.asarray(m.goal, dtype=float)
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
        # A cylinder counts for a segment whose lowest point is below H + D + C.
        self.h_count = self.cyl_h + D + C

        rad = scenario.radars
        self.radar_xyz = np.array([r.center for r in rad], dtype=float).reshape(-1, 3)
        self.radar_rmin = np.array([r.r_min for r in rad], dtype=float)
        self.radar_rmax = np.array([r.r_max for r in rad], dtype=float)

        self.weights = scenario.cost.normalised_weights
        self.radar_constant = scenario.cost.radar_constant
        self.penalty = scenario.cost.infeasible_penalty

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
        if self.backend == "c":
            return self._compiled(X, clearance_too=False)[0]
        return self.terms(X).total

    def fast_terms(self, X: np.ndarray) -> CostTerms:
        """Like :meth:`terms`, through the backend ``__call__`` uses."""
        if self.backend == "numpy":
            return self.terms(X)
        total, length, threat, altitude, smoothness, violation, clearance, feasible = self._compiled(X)
        return CostTerms(
            total=total,
            length=length,
            threat=threat,
            altitude=altitude,
            smoothness=smoothness,
            violation=violation,
            feasible=feasible > 0.0,
            min_clearance=clearance,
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
            cyl = np.column_stack((self.cyl_xy, self.cyl_r, self.r_in, self.r_out, self.h_count)).reshape(-1, 6)
            radar = np.column_stack((self.radar_xyz, self.radar_rmin, self.radar_rmax)).reshape(-1, 5)
            params = [self.h_min, self.h_max, self.h_mid, *self.weights, self.radar_constant, self.penalty,
                      VIOLATION_WEIGHT]
            self._kernel = _kernels.load().path_terms
            self._kernel_args = (
                np.array([self.start, self.goal], dtype=float),
                np.ascontiguousarray(cyl, dtype=float),
                np.ascontiguousarray(radar, dtype=float),
                np.array(params, dtype=float),
            )
        out = np.empty((8, X.shape[0]))
        self._kernel(X, *self._kernel_args, out, clearance_too)
        return out

    def terms(self, X: np.ndarray) -> CostTerms:
        """Every term for a population ``X`` of shape ``(P, 3n)``."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != self.dimension:
            raise ValueError(f"expected decision vectors of dimension {self.dimension}, got {X.shape[1]}")
        return self.terms_of_paths(self.paths(X))

    def terms_of_paths(self, pts: np.ndarray) -> CostTerms:
        """Every term for full paths ``(P, M, 3)`` (any M >= 2)."""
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
            counts = low < self.h_count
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
        z = pts[..., 2]
        f3 = np.abs(z - self.h_mid).sum(axis=1)
        excess = np.maximum(self.h_min - z, 0.0) + np.maximum(z - self.h_max, 0.0)
        alt_violation = excess.sum(axis=1)
        violation = violation + alt_violation

        # -- smoothness: horizontal turning angle and climb-angle change
        s = seg[..., :2]
        s0, s1 = s[:, :-1], s[:, 1:]
        cross = np.abs(s0[..., 0] * s1[..., 1] - s0[..., 1] * s1[..., 0])
        dot = np.sum(s0 * s1, axis=-1) + 0.0  # -0.0 -> +0.0, so atan2(0, dot) = 0, never pi
        phi = np.arctan2(cross, dot)  # atan2(0, 0) = 0 for zero-length projections
        hlen = np.sqrt(np.sum(s * s, axis=-1))
        theta = np.arctan2(seg[..., 2], hlen)
        f4 = np.sum(phi + np.abs(np.diff(theta, axis=1)), axis=1)

        w = self.weights
        total = w[0] * f1 + w[1] * threat + w[2] * f3 + w[3] * f4
        feasible = ~collide_any & ~(np.any(excess > 0.0, axis=1))
        total = np.where(feasible, total, self.penalty + total + VIOLATION_WEIGHT * violation)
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

    def breakdown(self, x: np.ndarray) -> CostBreakdown:
        """The cost terms of one decision vector as floats."""
        return self.breakdown_of_path(self.path(x))

    def breakdown_of_path(self, path: np.ndarray) -> CostBreakdown:
        """The cost terms of one full path ``(M, 3)`` (any number of points)."""
        t = self.terms_of_paths(np.asarray(path, dtype=float)[None])
        return CostBreakdown(
            total=float(t.total[0]),
            length=float(t.length[0]),
            threat=float(t.threat[0]),
            altitude=float(t.altitude[0]),
            smoothness=float(t.smoothness[0]),
            violation=float(t.violation[0]),
            feasible=bool(t.feasible[0]),
            min_clearance=float(t.min_clearance[0]),
        )

    def segment_terms(self, path: np.ndarray) -> CostTerms:
        """Per-segment terms of one full path ``(M, 3)``: arrays of shape ``(M - 1,)``.

        Segment j is scored as the two-point path ``[p_j, p_{j+1}]`` through
        :meth:`terms_of_paths`, so ``length`` and ``threat`` are exactly that segment's
        share of F1 and F2 (both are sums over segments) and ``feasible`` says whether the
        segment collides or leaves the band; ``altitude`` counts both end points and
        ``smoothness`` is 0 (turning needs two segments), so those two do not add up to
        the path's F3 and F4.
        """
        path = np.asarray(path, dtype=float)
        if path.ndim != 2 or path.shape[1] != 3 or path.shape[0] < 2:
            raise ValueError(f"expected a path of at least two [x, y, z] points, got shape {path.shape}")
        return self.terms_of_paths(np.stack([path[:-1], path[1:]], axis=1))
