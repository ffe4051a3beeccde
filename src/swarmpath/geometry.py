"""Exact, vectorised distances between points and segments (no sampling)."""

from __future__ import annotations

import numpy as np

__all__ = ["point_segment_distance", "segment_points"]


def point_segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Minimum Euclidean distance from each point to each segment ``[a, b]``.

    ``points``: ``(K, d)``; ``a``, ``b``: ``(..., d)`` segment end points.
    Returns ``(..., K)``. A zero-length segment is treated as the point ``a``.
    The closest point is ``a + t (b - a)`` with ``t = clip((p - a).(b - a) / |b - a|^2, 0, 1)``.
    """
    points = np.asarray(points, dtype=float)
    a = np.asarray(a, dtype=float)[..., None, :]
    ab = np.asarray(b, dtype=float)[..., None, :] - a
    ap = points - a
    denom = np.sum(ab * ab, axis=-1)
    t = np.sum(ap * ab, axis=-1) / np.where(denom > 0.0, denom, 1.0)
    t = np.clip(t, 0.0, 1.0)
    diff = ap - t[..., None] * ab
    return np.sqrt(np.sum(diff * diff, axis=-1))


def segment_points(path: np.ndarray, spacing: float) -> np.ndarray:
    """Points along a polyline ``(M, d)`` no further than ``spacing`` apart, end points included."""
    path = np.asarray(path, dtype=float)
    out = [path[:1]]
    for p, q in zip(path[:-1], path[1:]):
        n = max(1, int(np.ceil(np.linalg.norm(q - p) / spacing)))
        t = np.linspace(0.0, 1.0, n + 1)[1:, None]
        out.append(p + t * (q - p))
    return np.concatenate(out)
