"""Compiled (numba) kernel of the path cost: the same formulas as ``PathCost.terms_of_paths``.

One pass per path over its segments, with scalars instead of ``(P, S, K)`` temporaries;
``PathCost.terms`` (pure numpy) stays the reference, and tests compare the two on random
populations of every built-in scenario (feasible and infeasible paths). The results agree
to rounding (~1e-12 relative), not bit for bit: numpy sums with pairwise blocks, this
kernel sums left to right.

Imported only when a cost is first evaluated (``numba`` costs ~0.3 s to import); compiled
once per machine, then loaded from numba's on-disk cache (``cache=True``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["path_terms"]


@numba.njit(cache=True, nogil=True)
def path_terms(X, start, goal, cyl, radar, band, weights, radar_constant, penalty, violation_weight,
               clearance_too=True):
    """Every cost term for decision vectors ``X`` (P, 3n).

    With ``clearance_too=False`` (what optimizers need: the total) a cylinder whose
    centre lies more than ``r_out`` outside a segment's bounding box is skipped (it
    cannot touch the segment) and ``min_clearance`` is left at inf.

    ``cyl`` (K, 6): centre x, y, radius, r_in, r_out, h_count; ``radar`` (R, 5): centre
    x, y, z, r_min, r_max; ``band``: (h_min, h_max, h_mid); ``weights``: (w1..w4).
    Returns ``out`` (7, P): total, length, threat, altitude, smoothness, violation,
    min_clearance, and ``feasible`` (P,) bool.
    """
    P = X.shape[0]
    n = X.shape[1] // 3
    M = n + 2
    K = cyl.shape[0]
    R = radar.shape[0]
    h_min, h_max, h_mid = band[0], band[1], band[2]
    out = np.empty((7, P))
    feasible = np.empty(P, dtype=np.bool_)
    pts = np.empty((M, 3))
    for p in range(P):
        for c in range(3):
            pts[0, c] = start[c]
            pts[M - 1, c] = goal[c]
        for i in range(n):
            for c in range(3):
                pts[i + 1, c] = X[p, 3 * i + c]
        f1 = 0.0
        t_cyl = 0.0
        v_cyl = 0.0
        clearance = np.inf
        collide = False
        radar_sum = 0.0
        f4 = 0.0
        prev_sx = 0.0
        prev_sy = 0.0
        prev_theta = 0.0
        for j in range(M - 1):
            ax, ay, az = pts[j, 0], pts[j, 1], pts[j, 2]
            bx, by, bz = pts[j + 1, 0], pts[j + 1, 1], pts[j + 1, 2]
            sx, sy, sz = bx - ax, by - ay, bz - az
            f1 += math.sqrt(sx * sx + sy * sy + sz * sz)
            # cylinders: horizontal point-to-segment distance
            low = min(az, bz)
            denom = sx * sx + sy * sy
            if not denom > 0.0:
                denom = 1.0
            x_lo, x_hi = min(ax, bx), max(ax, bx)
            y_lo, y_hi = min(ay, by), max(ay, by)
            for k in range(K):
                if not low < cyl[k, 5]:
                    continue
                if not clearance_too:
                    r_out = cyl[k, 4]
                    if (cyl[k, 0] < x_lo - r_out or cyl[k, 0] > x_hi + r_out
                            or cyl[k, 1] < y_lo - r_out or cyl[k, 1] > y_hi + r_out):
                        continue
                px = cyl[k, 0] - ax
                py = cyl[k, 1] - ay
                t = (px * sx + py * sy) / denom
                t = min(max(t, 0.0), 1.0)
                dx = px - t * sx
                dy = py - t * sy
                d = math.sqrt(dx * dx + dy * dy)
                r_in, r_out = cyl[k, 3], cyl[k, 4]
                if d <= r_out:
                    t_cyl += r_out - max(d, r_in)
                if d <= r_in:
                    collide = True
                    v_cyl += r_in - d
                clearance = min(clearance, d - cyl[k, 2])
            # radars: 3D point-to-segment distance
            if R > 0:
                denom3 = sx * sx + sy * sy + sz * sz
                if not denom3 > 0.0:
                    denom3 = 1.0
                for r in range(R):
                    px = radar[r, 0] - ax
                    py = radar[r, 1] - ay
                    pz = radar[r, 2] - az
                    t = (px * sx + py * sy + pz * sz) / denom3
                    t = min(max(t, 0.0), 1.0)
                    dx = px - t * sx
                    dy = py - t * sy
                    dz = pz - t * sz
                    d = math.sqrt(dx * dx + dy * dy + dz * dz)
                    if d > radar[r, 4]:
                        continue
                    if d >= radar[r, 3]:
                        radar_sum += math.pow(radar[r, 3] / max(d, 1e-300), 4.0)
                    else:
                        radar_sum += 1.0
            # smoothness: turning angle with the previous segment, climb-angle change
            theta = math.atan2(sz, math.sqrt(sx * sx + sy * sy))
            if j > 0:
                cross = abs(prev_sx * sy - prev_sy * sx)
                # + 0.0 turns a -0.0 dot into +0.0: two zero-length projections give
                # phi = atan2(0, +0) = 0 (docs/model.md §2.5), not atan2(0, -0) = pi
                dot = 0.0 + prev_sx * sx + prev_sy * sy
                f4 += math.atan2(cross, dot) + abs(theta - prev_theta)
            prev_sx, prev_sy, prev_theta = sx, sy, theta
        f3 = 0.0
        v_alt = 0.0
        for i in range(M):
            z = pts[i, 2]
            f3 += abs(z - h_mid)
            v_alt += max(h_min - z, 0.0) + max(z - h_max, 0.0)
        threat = t_cyl + radar_constant * radar_sum
        violation = v_cyl + v_alt
        ok = not collide and not v_alt > 0.0
        total = weights[0] * f1 + weights[1] * threat + weights[2] * f3 + weights[3] * f4
        if not ok:
            total = penalty + total + violation_weight * violation
        out[0, p] = total
        out[1, p] = f1
        out[2, p] = threat
        out[3, p] = f3
        out[4, p] = f4
        out[5, p] = violation
        out[6, p] = clearance
        feasible[p] = ok
    return out, feasible
