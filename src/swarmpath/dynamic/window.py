"""The dynamic window of docs/model.md §4.2: the controls ``(v, w1, w2)`` reachable in one dt.

From the current speed ``v`` and rates ``(w1, w2)``, the accelerations bound what one
control period can reach; the hard limits bound it again:

    v  in [max(v_min, v - a dt),        min(v_max, v + a dt)]
    w1 in [max(-w1_max, w1 - b1 dt),     min(w1_max, w1 + b1 dt)]
    w2 in [max(-w2_max, w2 - b2 dt),     min(w2_max, w2 + b2 dt)]

and ``w2`` is further kept to ``|gamma + w2 dt| <= gamma_max`` where that leaves a
non-empty interval (otherwise the rate nearest to it is used and the integrator
saturates gamma). The window is sampled on a regular grid (default 7 x 11 x 7).
"""

from __future__ import annotations

import numpy as np

__all__ = ["dynamic_window", "window_samples"]


def _intersect(lo, hi, lo2, hi2):
    """[lo, hi] intersected with [lo2, hi2]; if empty, the point of [lo, hi] nearest to [lo2, hi2]."""
    a, b = max(lo, lo2), min(hi, hi2)
    if a <= b:
        return a, b
    x = lo if hi2 < lo else hi
    return x, x


def dynamic_window(v: float, w1: float, w2: float, gamma: float, dyn) -> np.ndarray:
    """``[[v_lo, v_hi], [w1_lo, w1_hi], [w2_lo, w2_hi]]`` for the current controls and gamma."""
    dt = dyn.dt
    # The current values are clamped first so that a state slightly outside the limits
    # (an initial speed, a rounding) still gives a valid window.
    v = min(max(v, dyn.v_min), dyn.v_max)
    w1 = min(max(w1, -dyn.yaw_rate_max), dyn.yaw_rate_max)
    w2 = min(max(w2, -dyn.pitch_rate_max), dyn.pitch_rate_max)
    v_lo, v_hi = max(dyn.v_min, v - dyn.accel_max * dt), min(dyn.v_max, v + dyn.accel_max * dt)
    a_lo = max(-dyn.yaw_rate_max, w1 - dyn.yaw_accel_max * dt)
    a_hi = min(dyn.yaw_rate_max, w1 + dyn.yaw_accel_max * dt)
    b_lo = max(-dyn.pitch_rate_max, w2 - dyn.pitch_accel_max * dt)
    b_hi = min(dyn.pitch_rate_max, w2 + dyn.pitch_accel_max * dt)
    b_lo, b_hi = _intersect(b_lo, b_hi, (-dyn.gamma_max - gamma) / dt, (dyn.gamma_max - gamma) / dt)
    return np.array([[v_lo, v_hi], [a_lo, a_hi], [b_lo, b_hi]], dtype=float)


def window_samples(v: float, w1: float, w2: float, gamma: float, dyn) -> np.ndarray:
    """The window's grid ``(S, 3)`` of ``(v, w1, w2)``, S = product of ``dyn.window``.

    Each axis has ``n`` evenly spaced values from its lower to its upper end (one value:
    the middle). Rows are ordered v-major, then w1, then w2.
    """
    win = dynamic_window(v, w1, w2, gamma, dyn)
    axes = [
        np.linspace(lo, hi, n) if n > 1 else np.array([0.5 * (lo + hi)])
        for (lo, hi), n in zip(win, dyn.window)
    ]
    grid = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.reshape(-1) for g in grid], axis=-1)
