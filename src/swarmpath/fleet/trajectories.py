"""Timed trajectories and the exact geometry of two moving points (docs/fleet.md, "Exact checks").

A :class:`Trajectory` is piecewise linear in time: times ``t_0 <= t_1 <= ... <= t_n`` and
positions ``p_0 .. p_n``; between two samples the drone moves in a straight line at constant
velocity (a hold is two samples at the same position). It exists from ``t_0`` to ``t_n``: before
``t_0`` the drone is not in the airspace yet, after ``t_n`` it has landed and left.

Two linear motions ``p(t) = a + v t`` and ``q(t) = b + w t`` have the squared distance
``|r + s t|^2`` (``r = a - b``, ``s = v - w``), a quadratic in ``t``: its minimum over an interval
``[0, T]`` is at ``t* = clip(-r.s / |s|^2, 0, T)``. Over two trajectories the common time span
is cut at every sample of either, so that both are linear on each piece, and the minimum of
the piece minima is the exact closest approach in continuous time (:func:`closest_approach`).

The planner asks the inverse questions, also in closed form and vectorised over many
reserved segments (another drone's trajectory, a moving sphere's track, a drone waiting at
its start):

* :func:`point_conflicts`: when is a reserved segment within ``radius`` of a fixed point (a
  drone holding at a waypoint)? The roots of one quadratic in ``t``.
* :func:`departure_conflicts`: for which start times ``c`` does a segment flown from ``a``
  at velocity ``v`` for ``T`` seconds come within ``radius`` of a reserved segment? With ``u``
  the time since the segment's start, the offset between the two is affine in ``(u, c)``, so
  the set of ``(u, c)`` closer than ``radius`` is the inside of an ellipse (or a strip), cut by
  the parallelogram where both segments exist. That set is convex, so its projection on ``c``
  is one interval; its ends are among the parallelogram's corners inside the ellipse, the
  ellipse's crossings with the four edges (one quadratic each) and the two points where the
  ellipse's tangent runs along ``u`` (one more quadratic).

Intervals are ``(lo, hi)`` rows of a ``(k, 2)`` array; :func:`union` merges them and
:func:`complement` gives the free time between them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Trajectory",
    "Approach",
    "closest_approach",
    "segment_closest_approach",
    "point_conflicts",
    "departure_conflicts",
    "segment_distance",
    "union",
    "complement",
    "sphere_trajectory",
]

_TINY = 1e-12


@dataclass(frozen=True)
class Trajectory:
    """Positions ``xyz`` (n, 3) at times ``t`` (n,), linear in between; present on ``[t[0], t[-1]]``."""

    t: np.ndarray
    xyz: np.ndarray

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float).reshape(-1)
        xyz = np.asarray(self.xyz, dtype=float).reshape(-1, 3)
        if t.size == 0 or t.size != xyz.shape[0]:
            raise ValueError(f"a trajectory needs as many times as positions (got {t.size} and {xyz.shape[0]})")
        if np.any(np.diff(t) < 0) or not (np.all(np.isfinite(t)) and np.all(np.isfinite(xyz))):
            raise ValueError("a trajectory's times must be finite and never decrease")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "xyz", xyz)

    @property
    def start(self) -> float:
        return float(self.t[0])

    @property
    def end(self) -> float:
        return float(self.t[-1])

    @property
    def length(self) -> float:
        """Flown length (m): holds add nothing."""
        return float(np.sum(np.linalg.norm(np.diff(self.xyz, axis=0), axis=1)))

    def position(self, times) -> np.ndarray:
        """Positions at ``times`` (clamped to the trajectory's span), shape ``(..., 3)``."""
        times = np.asarray(times, dtype=float)
        flat = times.reshape(-1)
        if self.t.size == 1:
            out = np.broadcast_to(self.xyz[0], (flat.size, 3)).copy()
        else:
            out = np.stack([np.interp(flat, self.t, self.xyz[:, a]) for a in range(3)], axis=-1)
        return out.reshape(times.shape + (3,))

    def segments(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(t0, t1, p0, v)``: every piece with ``t1 > t0`` (a zero-length piece in time is
        dropped; a trajectory of one instant gives one piece with ``t1 = t0`` and ``v = 0``)."""
        t, p = self.t, self.xyz
        if t.size == 1:
            return t[:1].copy(), t[:1].copy(), p[:1].copy(), np.zeros((1, 3))
        dt = np.diff(t)
        keep = dt > 0
        if not np.any(keep):  # every sample at one instant: the last position, for that instant
            return t[:1].copy(), t[:1].copy(), p[-1:].copy(), np.zeros((1, 3))
        v = np.diff(p, axis=0)[keep] / dt[keep][:, None]
        return t[:-1][keep], t[1:][keep], p[:-1][keep], v


@dataclass(frozen=True)
class Approach:
    """The closest approach of two trajectories over the time both exist."""

    distance: float  # m
    time: float  # s
    a: np.ndarray  # position of the first at that time
    b: np.ndarray  # position of the second


def segment_closest_approach(r0, s, T):
    """Minimum of ``|r0 + s u|`` over ``u`` in ``[0, T]`` (vectorised over rows): ``(distance, u)``."""
    r0 = np.asarray(r0, dtype=float)
    s = np.asarray(s, dtype=float)
    T = np.asarray(T, dtype=float)
    ss = np.sum(s * s, axis=-1)
    rs = np.sum(r0 * s, axis=-1)
    u = np.where(ss > _TINY, -rs / np.where(ss > _TINY, ss, 1.0), 0.0)
    u = np.clip(u, 0.0, T)
    d = np.linalg.norm(r0 + s * u[..., None], axis=-1)
    return d, u


def closest_approach(a: Trajectory, b: Trajectory) -> "Approach | None":
    """The exact minimum distance between ``a`` and ``b`` while both exist, and when; ``None``
    when their time spans do not overlap (they are never in the airspace together)."""
    lo, hi = max(a.start, b.start), min(a.end, b.end)
    if lo > hi:
        return None
    cuts = np.concatenate([[lo, hi], a.t[(a.t > lo) & (a.t < hi)], b.t[(b.t > lo) & (b.t < hi)]])
    cuts = np.unique(cuts)
    pa, pb = a.position(cuts), b.position(cuts)
    if cuts.size == 1:
        d = float(np.linalg.norm(pa[0] - pb[0]))
        return Approach(d, float(cuts[0]), pa[0], pb[0])
    T = np.diff(cuts)
    r0 = pa[:-1] - pb[:-1]
    s = ((pa[1:] - pa[:-1]) - (pb[1:] - pb[:-1])) / T[:, None]
    d, u = segment_closest_approach(r0, s, T)
    k = int(np.argmin(d))
    t = float(cuts[k] + u[k])
    return Approach(float(d[k]), t, a.position(t), b.position(t))


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def segment_distance(a0, a1, b0, b1) -> np.ndarray:
    """Least distance between the point sets of segments ``a0 a1`` and ``b0 b1`` (rows; one of
    the two may be a single segment): a lower bound of the distance between anything moving
    along them, whatever the times."""
    a0, a1, b0, b1 = (np.asarray(x, dtype=float) for x in (a0, a1, b0, b1))
    d1, d2, r = a1 - a0, b1 - b0, a0 - b0
    a, e = _dot(d1, d1), _dot(d2, d2)
    b, c, f = _dot(d1, d2), _dot(d1, r), _dot(d2, r)
    denom = a * e - b * b
    s = np.where(denom > _TINY * np.maximum(a * e, 1.0), (b * f - c * e) / np.where(denom > 0, denom, 1.0), 0.0)
    s = np.clip(np.where(a > _TINY, s, 0.0), 0.0, 1.0)
    s = np.where(e > _TINY, s, np.clip(np.where(a > _TINY, -c / np.where(a > _TINY, a, 1.0), 0.0), 0.0, 1.0))
    t = np.where(e > _TINY, (b * s + f) / np.where(e > _TINY, e, 1.0), 0.0)
    s = np.where(t < 0.0, np.clip(np.where(a > _TINY, -c / np.where(a > _TINY, a, 1.0), 0.0), 0.0, 1.0), s)
    s = np.where(t > 1.0, np.clip(np.where(a > _TINY, (b - c) / np.where(a > _TINY, a, 1.0), 0.0), 0.0, 1.0), s)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(a0 + d1 * s[..., None] - b0 - d2 * t[..., None], axis=-1)


def _roots(A, B, C):
    """Real roots of ``A x^2 + 2 B x + C = 0`` per row: ``(x1, x2)``, NaN where there is none
    (a linear equation gives its one root twice)."""
    A, B, C = (np.asarray(x, dtype=float) for x in (A, B, C))
    x1 = np.full(np.broadcast(A, B, C).shape, np.nan)
    x2 = x1.copy()
    quad = np.abs(A) > _TINY
    disc = B * B - A * C
    ok = quad & (disc >= 0.0)
    sd = np.sqrt(np.where(ok, disc, 0.0))
    Aq = np.where(ok, A, 1.0)
    x1 = np.where(ok, (-B - sd) / Aq, x1)
    x2 = np.where(ok, (-B + sd) / Aq, x2)
    lin = ~quad & (np.abs(B) > _TINY)
    xl = -C / np.where(lin, 2.0 * B, 1.0)
    x1 = np.where(lin, xl, x1)
    x2 = np.where(lin, xl, x2)
    return x1, x2


def point_conflicts(w, t0, t1, p0, v, radius) -> np.ndarray:
    """For each reserved segment (``p0 + v (t - t0)`` on ``[t0, t1]``), the time interval in
    which it is closer than ``radius`` to the fixed point ``w``: rows ``(lo, hi)``, NaN where
    it never is. Vectorised over the segments (``radius`` per segment or one number)."""
    w = np.asarray(w, dtype=float)
    e = np.asarray(p0, dtype=float) - w
    v = np.asarray(v, dtype=float)
    T = np.asarray(t1, dtype=float) - np.asarray(t0, dtype=float)
    A = np.sum(v * v, axis=-1)
    B = np.sum(e * v, axis=-1)
    C = np.sum(e * e, axis=-1) - np.asarray(radius, dtype=float) ** 2
    x1, x2 = _roots(A, B, C)
    moving = A > _TINY
    lo = np.where(moving, np.maximum(x1, 0.0), np.where(C < 0.0, 0.0, np.nan))
    hi = np.where(moving, np.minimum(x2, T), np.where(C < 0.0, T, np.nan))
    bad = ~(lo <= hi)
    t0 = np.asarray(t0, dtype=float)
    out = np.stack([t0 + lo, t0 + hi], axis=-1)
    out[bad] = np.nan
    return out


def departure_conflicts(a, v, T, t0, t1, p0, w, radius) -> np.ndarray:
    """For each reserved segment (``p0 + w (t - t0)`` on ``[t0, t1]``), the interval of start
    times ``c`` for which our segment ``a + v (t - c)``, ``t`` in ``[c, c + T]``, comes closer
    than ``radius`` to it while both exist: rows ``(lo, hi)``, NaN where no start time does.
    ``a``, ``v`` and ``T`` may be one segment or one per row.

    Exact (module docstring): with ``c' = c - t0`` and ``u = t - c``, the offset is
    ``E + (v - w) u - w c'`` (``E = a - p0``) on ``0 <= u <= T``, ``0 <= c' + u <= t1 - t0``;
    the ends of the interval are the extremes of ``c'`` over the closed set where
    ``|offset| <= radius``, taken among its 14 candidate points.
    """
    p0 = np.asarray(p0, dtype=float)
    w = np.asarray(w, dtype=float)
    t0 = np.asarray(t0, dtype=float)
    T1 = np.asarray(t1, dtype=float) - t0
    M = T1.shape[0]
    T = np.broadcast_to(np.asarray(T, dtype=float), (M,))
    R2 = np.broadcast_to(np.asarray(radius, dtype=float) ** 2, (M,))
    E = np.asarray(a, dtype=float) - p0  # (M, 3)
    vv = np.broadcast_to(np.asarray(v, dtype=float), E.shape)
    av = vv - w  # d offset / du
    b = -w  # d offset / dc'
    tol = 1e-9 * (1.0 + T + T1)
    Tc = T[:, None]

    cands = []  # c' values, NaN where the candidate does not exist
    # corners of the parallelogram (u, c'): (0, 0), (0, T1), (T, -T), (T, T1 - T)
    for off, c in ((E, np.zeros(M)), (E + b * T1[:, None], T1), (E + (av - b) * Tc, -T),
                   (E + av * Tc + b * (T1 - T)[:, None], T1 - T)):
        cands.append(np.where(_dot(off, off) <= R2, c, np.nan))

    def edge(base, d, lo, hi, shift, sign):
        """Where ``|base + d x| = radius`` for ``x`` in ``[lo, hi]``: the c' = shift + sign x there."""
        for x in _roots(_dot(d, d), _dot(base, d), _dot(base, base) - R2):
            ok = (x >= lo - tol) & (x <= hi + tol)
            cands.append(np.where(ok, shift + sign * np.clip(x, lo, hi), np.nan))

    zero = np.zeros(M)
    # u = 0, c' in [0, T1];  u = T, c' in [-T, T1 - T]
    edge(E, b, zero, T1, zero, 1.0)
    edge(E + av * Tc, b, -T, T1 - T, zero, 1.0)
    # c' = -u and c' = T1 - u, u in [0, T]: the offset is E + v u (resp. E - w T1 + v u)
    edge(E, vv, zero, T, zero, -1.0)
    edge(E - w * T1[:, None], vv, zero, T, T1, -1.0)
    # the ellipse's c'-extremes: d|offset|^2/du = 0 -> u*(c') = -(av.(E + b c')) / |av|^2
    aa = _dot(av, av)
    moving = aa > _TINY
    aq = np.where(moving, aa, 1.0)
    aE, ab = _dot(av, E), _dot(av, b)
    Ep = E - av * (aE / aq)[:, None]
    bp = b - av * (ab / aq)[:, None]
    for c in _roots(_dot(bp, bp), _dot(Ep, bp), _dot(Ep, Ep) - R2):
        u = -(aE + ab * c) / aq
        ok = moving & (u >= -tol) & (u <= T + tol) & (c + u >= -tol) & (c + u <= T1 + tol)
        cands.append(np.where(ok, c, np.nan))
    allc = np.stack(cands, axis=-1)
    found = np.any(np.isfinite(allc), axis=-1)
    safe = np.where(found[:, None], allc, 0.0)
    lo = np.where(found, np.nanmin(safe, axis=-1), np.nan)
    hi = np.where(found, np.nanmax(safe, axis=-1), np.nan)
    return np.stack([t0 + lo, t0 + hi], axis=-1)


def union(intervals) -> np.ndarray:
    """Rows ``(lo, hi)`` (NaN rows ignored) merged into sorted disjoint intervals."""
    iv = np.asarray(intervals, dtype=float).reshape(-1, 2)
    iv = iv[np.all(np.isfinite(iv), axis=1) & (iv[:, 1] >= iv[:, 0])]
    if iv.shape[0] == 0:
        return np.zeros((0, 2))
    iv = iv[np.argsort(iv[:, 0], kind="stable")]
    ends = np.maximum.accumulate(iv[:, 1])
    new = np.ones(iv.shape[0], dtype=bool)
    new[1:] = iv[1:, 0] > ends[:-1]
    starts = iv[new, 0]
    idx = np.flatnonzero(new)
    last = np.append(idx[1:] - 1, iv.shape[0] - 1)
    return np.stack([starts, ends[last]], axis=-1)


def complement(merged, lo: float = -math.inf, hi: float = math.inf) -> np.ndarray:
    """The closed gaps of ``[lo, hi]`` between sorted disjoint intervals ``merged``: a forbidden
    interval's ends are allowed (there the distance is exactly the radius)."""
    out = []
    at = lo
    for a, b in np.asarray(merged, dtype=float).reshape(-1, 2):
        if b < lo:
            continue
        if a > hi:
            break
        if a >= at:
            out.append((at, a))
        at = max(at, b)
    if at <= hi:
        out.append((at, hi))
    return np.asarray(out, dtype=float).reshape(-1, 2)


def sphere_trajectory(obstacle, until: float) -> Trajectory:
    """A moving sphere's centre (``MovingObstacle``: start -> goal -> start ... at constant
    speed, a triangle wave) as a :class:`Trajectory` on ``[0, until]``: linear between its turns."""
    a = np.asarray(obstacle.start, dtype=float)
    b = np.asarray(obstacle.goal, dtype=float)
    length = float(np.linalg.norm(b - a))
    until = max(float(until), 0.0)
    if length == 0.0 or obstacle.speed == 0.0:
        return Trajectory(np.array([0.0, until]), np.stack([a, a]))
    leg = length / obstacle.speed
    n = int(math.floor(until / leg)) + 1
    t = np.append(leg * np.arange(n + 1), until)
    t = np.unique(np.minimum(t, until))
    return Trajectory(t, obstacle.position(t))
