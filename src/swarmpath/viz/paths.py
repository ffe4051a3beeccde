"""What the figures and the pages both draw about paths, numpy only (shared by
:mod:`swarmpath.viz.scene` and :mod:`swarmpath.viz.html_base`, importing neither).

* :func:`bad_segments`: which segments of a path collide or leave the band, from
  :meth:`swarmpath.cost.PathCost.segment_terms` (the same test as the whole path's
  ``feasible``);
* :func:`band_z`: the flight band's extent in ENU z (over terrain with
  ``altitude_reference = "ground"``, from the band's bottom above the lowest ground to its top
  above the highest);
* :func:`z_extent`: the lowest and highest z of some paths and of the band, which a 3D view's
  z axis must hold.
"""

from __future__ import annotations

import numpy as np

__all__ = ["bad_segments", "band_z", "z_extent", "segment_polylines"]


def bad_segments(scenario, path) -> np.ndarray:
    """``(M - 1,)`` bools: segment j (waypoint j to j + 1) collides or leaves the band."""
    from swarmpath.cost import PathCost

    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[0] < 2:
        return np.zeros(0, dtype=bool)
    cost = PathCost(scenario, waypoints=max(1, path.shape[0] - 2))
    seg = cost.segment_terms(cost.from_enu(path))
    return ~np.asarray(seg.feasible, dtype=bool)


def segment_polylines(path, flags) -> np.ndarray:
    """The flagged segments of ``path`` as one ``(K, 3)`` array of points with a row of NaN
    between runs of consecutive segments (one line per run)."""
    path = np.asarray(path, dtype=float)
    flags = np.asarray(flags, dtype=bool)
    rows = []
    j = 0
    while j < flags.size:
        if not flags[j]:
            j += 1
            continue
        k = j
        while k + 1 < flags.size and flags[k + 1]:
            k += 1
        if rows:
            rows.append(np.full((1, path.shape[1]), np.nan))
        rows.append(path[j:k + 2])
        j = k + 1
    return np.concatenate(rows) if rows else np.zeros((0, path.shape[1]))


def band_z(scenario) -> "tuple[float, float]":
    """The flight band's lowest and highest ENU z."""
    lo, hi = (float(v) for v in scenario.bounds.z)
    if scenario.terrain is not None and scenario.altitude_reference == "ground":
        from swarmpath.terrain import surface_grid

        _, _, Z = surface_grid(scenario.terrain, scenario.bounds)
        return float(Z.min()) + lo, float(Z.max()) + hi
    return lo, hi


def z_extent(scenario, paths=()) -> "tuple[float, float]":
    """The lowest and highest z of the band, the missions' starts and goals and every point of ``paths``."""
    lo, hi = band_z(scenario)
    for m in scenario.missions:
        for p in (scenario.enu(m.start), scenario.enu(m.goal)):
            lo, hi = min(lo, float(p[2])), max(hi, float(p[2]))
    for p in paths:
        z = np.asarray(p, dtype=float).reshape(-1, 3)[:, 2]
        z = z[np.isfinite(z)]
        if z.size:
            lo, hi = min(lo, float(z.min())), max(hi, float(z.max()))
    return lo, hi
