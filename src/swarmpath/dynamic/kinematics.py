"""Drone kinematics of docs/model.md §4.1, integrated exactly for constant controls.

State ``(x, y, z, psi, gamma, v)``: position (m), yaw psi, flight-path angle gamma (rad),
speed v (m/s). Controls ``(v, w1, w2)``: speed, yaw rate, pitch rate. With the controls
held constant,

    x' = v cos(gamma) cos(psi),  y' = v cos(gamma) sin(psi),  z' = v sin(gamma),
    psi' = w1,  gamma' = w2,

and gamma saturates at ``+-gamma_max`` (the pitch rate then stops acting). Because psi
and gamma are linear in time until saturation, every position integral is a sum of
``int_0^T cos(a + b s) ds = T cos(a + b T / 2) sinc(b T / 2)`` terms (and the same with
sin), so the rollouts are exact and need no time stepping: one call gives every sample
at every rollout time (no Python loop over samples or steps).
"""

from __future__ import annotations

import numpy as np

__all__ = ["rollout", "step", "direction"]


def _sinc(u):
    """sin(u) / u, with the value 1 at u = 0."""
    u = np.asarray(u, dtype=float)
    small = np.abs(u) < 1e-8
    return np.where(small, 1.0 - u * u / 6.0, np.sin(u) / np.where(small, 1.0, u))


def _int_cos(a, b, T):
    """int_0^T cos(a + b s) ds, elementwise."""
    h = 0.5 * b * T
    return T * np.cos(a + h) * _sinc(h)


def _int_sin(a, b, T):
    """int_0^T sin(a + b s) ds, elementwise."""
    h = 0.5 * b * T
    return T * np.sin(a + h) * _sinc(h)


def rollout(position, psi, gamma, v, w1, w2, times, gamma_max=np.inf):
    """Exact positions and angles at ``times`` for constant controls.

    ``position`` ``(3,)`` (or broadcastable ``(..., 3)``), ``psi``, ``gamma`` scalars or
    arrays broadcastable with the controls ``v, w1, w2`` of shape ``(S,)``; ``times``
    ``(K,)`` seconds from now. Returns ``xyz (S, K, 3)``, ``psi (S, K)``, ``gamma (S, K)``.
    gamma follows ``gamma + w2 t`` until it reaches ``+-gamma_max``, then stays there.
    """
    v = np.asarray(v, dtype=float)[..., None]
    w1 = np.asarray(w1, dtype=float)[..., None]
    w2 = np.asarray(w2, dtype=float)[..., None]
    p0 = np.asarray(psi, dtype=float)[..., None] if np.ndim(psi) else float(psi)
    g0 = np.asarray(gamma, dtype=float)[..., None] if np.ndim(gamma) else float(gamma)
    t = np.asarray(times, dtype=float)
    tmax = float(t.max()) if t.size else 0.0

    # Time until gamma saturates (inf when it never does within the horizon).
    with np.errstate(divide="ignore", invalid="ignore"):
        ts = np.where(w2 > 0, (gamma_max - g0) / w2, np.where(w2 < 0, (-gamma_max - g0) / w2, np.inf))
    ts = np.clip(ts, 0.0, tmax)  # only the part before tmax matters
    t1 = np.minimum(t, ts)  # time spent turning in pitch
    t2 = t - t1  # time at the saturated angle

    # Phase 1: psi = p0 + w1 s, gamma = g0 + w2 s. With
    # cos g cos p = (cos(p + g) + cos(p - g)) / 2 and cos g sin p = (sin(p + g) + sin(p - g)) / 2,
    # the x and y integrals share their angles and sinc factors.
    h1 = 0.5 * (w1 + w2) * t1
    h2 = 0.5 * (w1 - w2) * t1
    th1 = (p0 + g0) + h1
    th2 = (p0 - g0) + h2
    s1 = 0.5 * t1 * _sinc(h1)
    s2 = 0.5 * t1 * _sinc(h2)
    dx = np.cos(th1) * s1 + np.cos(th2) * s2
    dy = np.sin(th1) * s1 + np.sin(th2) * s2
    hz = 0.5 * w2 * t1
    dz = t1 * np.sin(g0 + hz) * _sinc(hz)
    # Phase 2: gamma fixed at gs, psi = p1 + w1 s.
    gs = g0 + w2 * ts
    p1 = p0 + w1 * ts
    if np.any(t2 > 0.0):
        h3 = 0.5 * w1 * t2
        s3 = np.cos(gs) * t2 * _sinc(h3)
        dx = dx + np.cos(p1 + h3) * s3
        dy = dy + np.sin(p1 + h3) * s3
        dz = dz + np.sin(gs) * t2

    xyz = np.asarray(position, dtype=float)[..., None, :] + v[..., None] * np.stack([dx, dy, dz], axis=-1)
    psi_t = p0 + w1 * t
    gamma_t = np.clip(g0 + w2 * t, -gamma_max, gamma_max)
    return xyz, psi_t, gamma_t


def step(state, control, dt: float, gamma_max: float = np.inf) -> np.ndarray:
    """The state ``(x, y, z, psi, gamma, v)`` after ``dt`` seconds of the constant ``control``."""
    state = np.asarray(state, dtype=float)
    v, w1, w2 = (float(c) for c in control)
    xyz, psi, gamma = rollout(state[:3], state[3], state[4], [v], [w1], [w2], [dt], gamma_max)
    psi_new = (float(psi[0, 0]) + np.pi) % (2.0 * np.pi) - np.pi
    return np.array([*xyz[0, 0], psi_new, float(gamma[0, 0]), v])


def direction(psi, gamma) -> np.ndarray:
    """Unit velocity direction ``(..., 3)`` for yaw ``psi`` and flight-path angle ``gamma``."""
    psi = np.asarray(psi, dtype=float)
    gamma = np.asarray(gamma, dtype=float)
    cg = np.cos(gamma)
    return np.stack([cg * np.cos(psi), cg * np.sin(psi), np.sin(gamma)], axis=-1)
