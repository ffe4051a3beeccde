"""Per-flight metrics (docs/model.md §4.7): flown length, smoothness, clearance, compute time."""

from __future__ import annotations

import numpy as np

__all__ = ["flown_length", "resample", "smoothness", "cycle_stats"]


def flown_length(xyz) -> float:
    """Sum of the 3D step lengths of a trajectory ``(N, 3)``."""
    xyz = np.asarray(xyz, dtype=float)
    if len(xyz) < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(xyz, axis=0), axis=1)))


def resample(t, xyz, every: float = 1.0) -> np.ndarray:
    """The trajectory at ``t0, t0 + every, ...`` (linear interpolation), its last point appended."""
    t = np.asarray(t, dtype=float)
    xyz = np.asarray(xyz, dtype=float)
    if len(t) < 2:
        return xyz.copy()
    grid = np.arange(t[0], t[-1], every)
    if t[-1] - grid[-1] > 1e-9:
        grid = np.append(grid, t[-1])
    return np.stack([np.interp(grid, t, xyz[:, k]) for k in range(3)], axis=-1)


def smoothness(scenario, t, xyz, every: float = 1.0) -> float:
    """F4 (docs/model.md §2.5) of the trajectory resampled every ``every`` seconds.

    Uses :class:`swarmpath.cost.PathCost`'s arithmetic, so the number means the same as the
    smoothness of a global plan (turning angles plus climb-angle changes, radians).
    """
    from swarmpath.cost import PathCost

    pts = resample(t, xyz, every)
    if len(pts) < 3:
        return 0.0
    cost = PathCost(scenario, waypoints=len(pts) - 2)
    return float(cost.terms_of_paths(cost.from_enu(pts[None])).smoothness[0])


def cycle_stats(seconds) -> dict:
    """Median and maximum of per-cycle compute times, in milliseconds."""
    s = np.asarray(seconds, dtype=float)
    if s.size == 0:
        return {"median": None, "max": None}
    return {"median": float(np.median(s) * 1e3), "max": float(s.max() * 1e3)}
