"""Where a page's 3D camera looks from: a side from which the paths are not hidden behind the
obstacles, the zones or the ground. numpy only (no plotly): :mod:`swarmpath.viz.html_base`
puts the result in the scene's layout.

The scene is rasterised once on a grid of about 96 x 96 cells over the bounds: per cell the
ground and the span (bottom, top) of the obstacles and of the no-fly zones drawn there, as the
page draws them (:func:`swarmpath.viz.volumes.drawn_spans`). Points sampled along the paths are
then marched towards each candidate eye, in the data's metres (the direction of the eye in the
scene's aspect-scaled box, taken as an orthographic view), and a point counts as hidden when its
line of sight enters an obstacle (weight 1), the ground (1) or a translucent no-fly zone (0.5)
before it leaves the drawn box. The default eye is kept unless it hides more than
:data:`KEEP_DEFAULT` of the points. Candidates: 16 azimuths around the
scene at the default's elevation (26 degrees above the horizon), 45, 65 and 80 degrees, all at the
default's distance (then moved back, :func:`_zoomed`, so that the box from higher up fits the
plot as it does from the default's elevation, with room for the tick labels); they are tried in order of preference
(the default's elevation first, the azimuths nearest the default's first; the first elevation
where some candidate hides at most :data:`KEEP_DEFAULT` gives the eye, :func:`choose_eye`).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["DEFAULT_EYE", "KEEP_DEFAULT", "candidates", "choose_eye", "hidden_fraction", "scene_grid"]

DEFAULT_EYE = (-1.0, -1.2, 0.75)
KEEP_DEFAULT = 0.12  # the default eye stays while it hides at most this share of the path points
_ELEVATIONS = (None, 45.0, 65.0, 80.0)  # None: the default eye's elevation
_AZIMUTHS = 16
_CELLS = 96
_SAMPLES = 96  # path points, over all the paths


def scene_grid(scenario, low: float, top: float, cells: int = _CELLS) -> dict:
    """The scene rasterised: cell centres ``x`` (nx,), ``y`` (ny,), the ``ground`` (ny, nx), and
    per kind (``"obstacle"``, ``"zone"``) the lowest bottom and highest top drawn in each cell
    (``+inf`` / ``-inf`` where there is none)."""
    from swarmpath.airspace.volumes import Cylinder
    from swarmpath.viz.volumes import drawn_spans

    b = scenario.bounds
    x = np.linspace(b.x[0], b.x[1], cells)
    y = np.linspace(b.y[0], b.y[1], cells)
    X, Y = np.meshgrid(x, y)
    ground = (np.asarray(scenario.ground(X, Y), dtype=float) if scenario.terrain is not None
              else np.full(X.shape, -np.inf))
    out = {"x": x, "y": y, "ground": ground}
    for kind, volumes in (("obstacle", scenario.obstacles), ("zone", scenario.no_fly_zones)):
        bottom = np.full(X.shape, np.inf)
        topz = np.full(X.shape, -np.inf)
        spans = drawn_spans(scenario, volumes, low=low, standing_zone=low, top=top) if volumes else []
        for v, span in zip(volumes, spans):
            if span is None:
                continue
            x0, y0, x1, y1 = v.bbox
            cols = np.flatnonzero((x >= x0) & (x <= x1))
            rows = np.flatnonzero((y >= y0) & (y <= y1))
            if not cols.size or not rows.size:
                continue
            sx, sy = X[np.ix_(rows, cols)], Y[np.ix_(rows, cols)]
            if isinstance(v, Cylinder):
                inside = (sx - v.center[0]) ** 2 + (sy - v.center[1]) ** 2 <= v.radius ** 2
            else:
                inside = v.contains(sx, sy)
            lo = float(np.min(span.bottom))
            sub_b = bottom[np.ix_(rows, cols)]
            sub_t = topz[np.ix_(rows, cols)]
            sub_b[inside] = np.minimum(sub_b[inside], lo)
            sub_t[inside] = np.maximum(sub_t[inside], float(span.top))
            bottom[np.ix_(rows, cols)] = sub_b
            topz[np.ix_(rows, cols)] = sub_t
        out[kind] = (bottom, topz)
    return out


def _samples(paths, n: int = _SAMPLES) -> np.ndarray:
    """Points along the paths, evenly by length (each path gets a share by its length, at least
    its own vertices when it has few)."""
    polylines = []
    for p in paths:
        p = np.asarray(p, dtype=float).reshape(-1, 3)
        p = p[np.all(np.isfinite(p), axis=1)]
        if len(p):
            polylines.append(p)
    if not polylines:
        return np.zeros((0, 3))
    lengths = [float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) for p in polylines]
    total = sum(lengths) or 1.0
    out = []
    for p, length in zip(polylines, lengths):
        k = max(2, int(round(n * length / total)))
        if len(p) == 1 or length == 0.0:
            out.append(p[:1])
            continue
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        t = np.linspace(0.0, s[-1], k)
        out.append(np.stack([np.interp(t, s, p[:, a]) for a in range(3)], axis=1))
    return np.concatenate(out)


def _direction(eye, spans, aspect) -> np.ndarray:
    """The eye's direction in metres: its scene-box components scaled by metres per box unit."""
    d = np.array([eye[a] * spans[a] / aspect[a] for a in range(3)], dtype=float)
    return d / np.linalg.norm(d)


def hidden_fraction(grid: dict, points: np.ndarray, direction, box) -> float:
    """The weighted share of ``points`` whose line of sight along ``direction`` (unit, metres)
    enters an obstacle, the ground or a no-fly zone before leaving ``box``
    (``((x0, x1), (y0, y1), (z0, z1))``)."""
    if not len(points):
        return 0.0
    x, y = grid["x"], grid["y"]
    dx = (x[-1] - x[0]) / max(len(x) - 1, 1)
    dy = (y[-1] - y[0]) / max(len(y) - 1, 1)
    step = 0.75 * min(dx, dy)
    d = np.asarray(direction, dtype=float)
    # where each sight line leaves the box (it does not come back in): the nearest exit over the axes
    exit_ = np.full(len(points), np.inf)
    for a, (lo, hi) in enumerate(box):
        if d[a] > 1e-12:
            exit_ = np.minimum(exit_, (hi - points[:, a]) / d[a])
        elif d[a] < -1e-12:
            exit_ = np.minimum(exit_, (lo - points[:, a]) / d[a])
    exit_ = np.maximum(exit_, 0.0)
    s = np.arange(2.0, float(exit_.max()) / step + 1.0) * step  # from two steps away: not the path's own cell
    if not s.size:
        return 0.0
    q = points[:, None, :] + s[None, :, None] * d[None, None, :]
    inside = s[None, :] <= exit_[:, None]
    i = np.clip(np.rint((q[..., 1] - y[0]) / dy).astype(int), 0, len(y) - 1)
    j = np.clip(np.rint((q[..., 0] - x[0]) / dx).astype(int), 0, len(x) - 1)
    z = q[..., 2]
    weight = np.zeros(q.shape[:2])
    for kind, w in (("zone", 0.5), ("obstacle", 1.0)):
        bottom, top = grid[kind]
        hit = inside & (z >= bottom[i, j]) & (z <= top[i, j])
        weight = np.where(hit, np.maximum(weight, w), weight)
    weight = np.where(inside & (z < grid["ground"][i, j]), 1.0, weight)
    return float(weight.max(axis=1).mean())


def candidates(default=DEFAULT_EYE) -> list:
    """The candidate eyes, tier by tier: the default's elevation first (the default itself left
    out), then the higher ones; within a tier the azimuths nearest the default's first (turning
    either way). A list of tiers, each a list of ``(x, y, z)``."""
    norm = math.sqrt(sum(v * v for v in default))
    flat = math.hypot(default[0], default[1])
    az0 = math.atan2(default[1], default[0])
    el0 = math.degrees(math.atan2(default[2], flat))
    order = sorted(range(_AZIMUTHS), key=lambda k: (min(k, _AZIMUTHS - k), k))
    tiers = []
    for elevation in _ELEVATIONS:
        el = math.radians(el0 if elevation is None else elevation)
        tier = []
        for k in order:
            if elevation is None and k == 0:
                continue  # the default itself
            az = az0 + 2.0 * math.pi * k / _AZIMUTHS
            tier.append((norm * math.cos(el) * math.cos(az), norm * math.cos(el) * math.sin(az),
                         norm * math.sin(el)))
        tiers.append(tier)
    return tiers


def choose_eye(scenario, paths, box, aspect, low: float, top: float, default=DEFAULT_EYE) -> dict:
    """The camera eye (``dict(x=, y=, z=)``, plotly's scene units) for a scene with ``paths``.

    The default, unless it hides more than :data:`KEEP_DEFAULT` of the paths' points; else, from
    the first tier of :func:`candidates` whose best candidate hides at most that share, the
    candidate nearest the default's azimuth among those within 0.02 of that tier's least
    hidden share; when no tier does, the candidate that hides the fewest of all. ``box``: the
    drawn ranges in metres; ``aspect``: the scene's aspect ratio (x, y, z); ``low``, ``top``:
    the bottom and top of the drawn space."""
    eye = _zoomed(default, default, aspect)
    points = _samples(paths)
    if not len(points) or not (scenario.volumes or scenario.terrain is not None):
        return eye
    spans = [hi - lo for lo, hi in box]
    grid = scene_grid(scenario, low, top)
    first = hidden_fraction(grid, points, _direction(default, spans, aspect), box)
    if first <= KEEP_DEFAULT:
        return eye
    best, best_hidden = tuple(default), first
    for tier in candidates(default):
        hidden = [hidden_fraction(grid, points, _direction(c, spans, aspect), box) for c in tier]
        least = min(hidden)
        pick = next(c for c, h in zip(tier, hidden) if h <= least + 0.02)  # the tier is nearest-first
        if least < best_hidden - 1e-9:
            best, best_hidden = pick, least
        if least <= KEEP_DEFAULT:
            break
    return _zoomed(best, default, aspect)


ROOM = 1.08  # the eye this much further than plotly's scene fills the plot: the tick labels fit


def _zoomed(eye, default, aspect) -> dict:
    """``eye`` moved away from the centre so that the box, seen from its elevation, is no taller
    on the page than from the default's (a box seen from higher up spans more of the page's
    height), then by :data:`ROOM`."""
    def height(e):
        el = math.atan2(e[2], math.hypot(e[0], e[1]))
        return math.hypot(aspect[0], aspect[1]) * math.sin(el) + aspect[2] * math.cos(el)

    k = ROOM * math.sqrt(max(1.0, height(eye) / height(default)))
    return {"x": round(k * eye[0], 4), "y": round(k * eye[1], 4), "z": round(k * eye[2], 4)}
