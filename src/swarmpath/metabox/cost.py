"""MetaBox's UAV cost (``[cost] model = "metabox"`` and ``"metabox-corrected"``, docs/model.md §9).

``5 J1 + J2 + 10 J3 + J4 + J5`` of full paths whose z is above the ground, with
``J_pen = [cost] infeasible_penalty`` (MetaBox's 1e4):

* the ground under a node: ``H[round(y) - 1, round(x) - 1]`` with numpy's round (halves to
  even) and the map's first node at (1, 1), every node (start and goal too); negative
  ground is used as it is;
* J1: 3D length with ``z_abs = z + H``;
* J2: per (threat, segment) pair, ``d`` the horizontal distance from the threat's axis to the
  segment: 0 beyond ``R + D + C``, ``J_pen`` within ``R + D``, else ``R + D + C - d``;
  every threat counts at every height;
* J3: ``sum |z - (z_min + z_max) / 2|`` over the free nodes, ``J_pen`` for a node below 0;
* J4: SPSO's smoothness (degrees; turns and climb changes above 45 count);
* J5: ``J_pen`` once unless every one of 12 points per leg (``linspace`` from node to node,
  both ends included, ``z_abs`` interpolated) is strictly above the ground. ``metabox``
  (MetaBox as written) reads that ground bilinearly at the node coordinates taken as
  0-based grid indices: one cell north-east of J1's node, and missing beyond the map's
  last node (x or y above 899 on a 900-cell map), where the point counts as not above it.
  ``metabox-corrected`` reads it where the point is (the same cell as J1's lookup), on the
  whole map.

The arithmetic (operation order, sums, numpy's and scipy's functions) is MetaBox's, so a
path costs here what it costs there, to the bit (tests/test_metabox.py).
"""

from __future__ import annotations

import weakref

import numpy as np

__all__ = ["MODELS", "metabox_terms", "metabox_parts", "Parts"]

MODELS = ("metabox", "metabox-corrected")
SAMPLES = 12
"""Points per leg of J5 (MetaBox's ``num_samples``)."""
TURN_MAX = 45.0
CLIMB_MAX = 45.0

_INTERPOLATORS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _interpolator(terrain):
    """scipy's RegularGridInterpolator over the grid's indices (MetaBox's), NaN off the grid."""
    f = _INTERPOLATORS.get(terrain)
    if f is None:
        from scipy.interpolate import RegularGridInterpolator

        rows, cols = terrain.heights.shape
        f = RegularGridInterpolator((np.arange(rows), np.arange(cols)), terrain.heights, bounds_error=False,
                                    fill_value=np.nan)
        _INTERPOLATORS[terrain] = f
    return f


class Parts:
    """J1..J5 of a population and what the model's verdict rests on (arrays of shape (P,))."""

    def __init__(self, j1, j2, j3, j4, j5, total, collide, below, buried, violation, clearance):
        self.j1, self.j2, self.j3, self.j4, self.j5, self.total = j1, j2, j3, j4, j5, total
        self.collide, self.below, self.buried = collide, below, buried
        self.violation, self.clearance = violation, clearance

    @property
    def feasible(self) -> np.ndarray:
        """No ``J_pen`` in the total: no collision, no node below 0, every J5 sample above the ground."""
        return ~(self.collide | self.below | self.buried)


def _distance(tx, ty, ax, ay, bx, by):
    """MetaBox's point-to-segment distance (its DistP2S), element-wise over segments."""
    abx, aby = ax - bx, ay - by
    d_ab = np.sqrt(abx * abx + aby * aby)
    axx, axy = ax - tx, ay - ty
    d_ax = np.sqrt(axx * axx + axy * axy)
    bxx, bxy = bx - tx, by - ty
    d_bx = np.sqrt(bxx * bxx + bxy * bxy)
    dist = np.where(d_ab == 0, d_ax, np.minimum(d_ax, d_bx))
    ux, uy = bx - ax, by - ay  # b - a
    vx, vy = tx - ax, ty - ay  # x - a
    along_a = ux * vx + uy * vy
    wx, wy = tx - bx, ty - by  # x - b
    along_b = abx * wx + aby * wy
    inside = (d_ab != 0) & (along_a >= 0) & (along_b >= 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        perpendicular = np.abs(ux * vy - uy * vx) / d_ab
    return np.where(inside, perpendicular, dist)


def metabox_parts(cost, ref: np.ndarray, corrected: bool = False) -> Parts:
    """J1..J5 of full paths ``(P, M, 3)`` (z above the ground) for a :class:`~swarmpath.cost.PathCost`."""
    ref = np.asarray(ref, dtype=float)
    P, M, _ = ref.shape
    pen = float(cost.penalty)
    x_all = np.ascontiguousarray(ref[..., 0])
    y_all = np.ascontiguousarray(ref[..., 1])
    z_all = np.ascontiguousarray(ref[..., 2])
    t = cost.terrain
    if t is not None:
        rows, cols = t.heights.shape
        j = np.clip(np.round((x_all - t.x0) / t.dx + 1).astype(int) - 1, 0, cols - 1)
        i = np.clip(np.round((y_all - t.y0) / t.dy + 1).astype(int) - 1, 0, rows - 1)
        z_abs = z_all + t.heights[i, j]
    else:
        z_abs = z_all + 0.0

    # J1: 3D length
    diff = np.stack((x_all[:, 1:] - x_all[:, :-1], y_all[:, 1:] - y_all[:, :-1], z_abs[:, 1:] - z_abs[:, :-1]),
                    axis=-1)
    j1 = np.sum(np.sqrt(np.add.reduce(diff * diff, axis=2)), axis=1)

    # J2: every (threat, segment) pair, threat after threat, summed in that order
    K, S = cost.cyl_r.size, M - 1
    collide = np.zeros(P, dtype=bool)
    violation = np.zeros(P)
    clearance = np.full(P, np.inf)
    if K:  # (P, K, S): every operation element-wise, as MetaBox's loop over threats and segments
        ax, ay = x_all[:, None, :-1], y_all[:, None, :-1]
        bx, by = x_all[:, None, 1:], y_all[:, None, 1:]
        tx, ty = cost.cyl_xy[:, 0][None, :, None], cost.cyl_xy[:, 1][None, :, None]
        R = cost.cyl_r[None, :, None]
        d = _distance(tx, ty, ax, ay, bx, by)
        reach = R + cost.D + cost.C
        pair = reach - d
        pair = np.where(d > reach, 0, pair)
        hit = d < R + cost.D
        pair = np.where(hit, pen, pair)
        collide = hit.any(axis=(1, 2))
        violation = violation + np.where(hit, R + cost.D - d, 0.0).sum(axis=(1, 2))
        clearance = (d - R).min(axis=(1, 2))
        j2 = np.cumsum(np.ascontiguousarray(pair).reshape(P, K * S), axis=1)[:, -1]
    else:
        j2 = np.zeros(P)

    # J3: free nodes against mid-band
    z = z_all[:, 1:-1]
    z_max, z_min = cost.h_max, cost.h_min
    below_nodes = z < 0
    j3 = np.sum(np.where(below_nodes, pen, np.abs(z - (z_max + z_min) / 2)), axis=1)
    below = below_nodes.any(axis=1)
    violation = violation + np.where(below_nodes, -z, 0.0).sum(axis=1)

    # J4: SPSO's smoothness; a zero horizontal projection takes the nearest non-zero one before
    # (segment i) or after (segment i + 1) it, or stays zero
    hx, hy = diff[..., 0], diff[..., 1]
    zero = (hx == 0) & (hy == 0)
    idx = np.broadcast_to(np.arange(S), (P, S))
    back = np.maximum.accumulate(np.where(zero, -1, idx), axis=1)
    fwd = np.flip(np.minimum.accumulate(np.flip(np.where(zero, S, idx), axis=1), axis=1), axis=1)
    rows_ = np.arange(P)[:, None]
    i1 = back[:, :-1]
    i2 = fwd[:, 1:]
    have1, have2 = i1 >= 0, i2 < S
    s1x = np.where(have1, hx[rows_, np.maximum(i1, 0)], 0.0)
    s1y = np.where(have1, hy[rows_, np.maximum(i1, 0)], 0.0)
    s2x = np.where(have2, hx[rows_, np.minimum(i2, S - 1)], 0.0)
    s2y = np.where(have2, hy[rows_, np.minimum(i2, S - 1)], 0.0)
    rise1 = z_abs[:, 1:-1] - z_abs[:, :-2]
    rise2 = z_abs[:, 2:] - z_abs[:, 1:-1]
    climb1 = np.degrees(np.arctan2(rise1, np.sqrt(s1x * s1x + s1y * s1y)))
    climb2 = np.degrees(np.arctan2(rise2, np.sqrt(s2x * s2x + s2y * s2y)))
    cz = s1x * s2y - s1y * s2x
    turn = np.degrees(np.arctan2(np.sqrt(cz * cz), (s1x * s2x + s1y * s2y) + 0.0))
    add_turn = np.where(np.abs(turn) > TURN_MAX, np.abs(turn), 0)
    dclimb = np.abs(climb2 - climb1)
    add_climb = np.where(dclimb > CLIMB_MAX, dclimb, 0)
    j4 = np.cumsum(add_turn + add_climb, axis=1)[:, -1] if M > 2 else np.zeros(P)

    # J5: 12 points a leg strictly above the (bilinear) ground
    xs = np.linspace(x_all[:, :-1], x_all[:, 1:], SAMPLES, axis=2)
    ys = np.linspace(y_all[:, :-1], y_all[:, 1:], SAMPLES, axis=2)
    zs = np.linspace(z_abs[:, :-1], z_abs[:, 1:], SAMPLES, axis=2)
    if t is not None:
        shift = 0 if corrected else 1
        u = (xs - t.x0) / t.dx + shift
        v = (ys - t.y0) / t.dy + shift
        ground = _interpolator(t)(np.stack([v, u], axis=-1))
    else:
        ground = np.zeros_like(zs)
    with np.errstate(invalid="ignore"):
        clear = zs > ground
    buried = ~np.all(clear, axis=(1, 2))
    short = np.where(clear | np.isnan(ground), 0.0, ground - zs).max(axis=2)
    violation = violation + short.sum(axis=1)
    j5 = np.where(buried, pen, 0.0)

    b = cost.weights
    total = b[0] * j1 + b[1] * j2 + b[2] * j3 + b[3] * j4 + 1 * j5
    return Parts(j1, j2, j3, j4, j5, total, collide, below, buried, violation, clearance)


def metabox_terms(cost, ref: np.ndarray, corrected: bool = False):
    """MetaBox's cost as :class:`~swarmpath.cost.CostTerms` (``threat`` = J2, J5 only in ``total``)."""
    from swarmpath.cost import CostTerms

    p = metabox_parts(cost, ref, corrected)
    return CostTerms(total=p.total, length=p.j1, threat=p.j2, altitude=p.j3, smoothness=p.j4,
                     violation=p.violation, feasible=p.feasible, min_clearance=p.clearance)
