"""MetaBox's UAV instance generator, re-implemented (docs/metabox.md, docs/model.md §9).

MetaBox (MetaEvo/MetaBox v2, PyPI ``metaevobox``) builds its 56 UAV instances in
``mode="custom"`` from one ``numpy.random.RandomState(3849)`` stream, instance after
instance. For each instance ``i`` (0-based):

1. two draws set the terrain's roughness ``r0 = 600 u - 200`` and its variation
   ``rr = 800 u + 100``;
2. the terrain (a fractal of repeated Delaunay interpolation): ``n0`` in 1..4 seed points
   (``randint(1, 5)``), their x, y, height and roughness from four ``randn(n0)``; then 8
   levels, each giving every point 3 children at an angle ``2 pi u`` and a distance
   ``0.75^k (u + 1)`` from it, whose roughness and height are the parents' linear
   (Delaunay) interpolation plus noise (``rand``, ``rand``, ``randn``, ``randn`` per level);
   the points are normalised (median, standard deviation) and interpolated onto a 900 x 900
   grid over [-1, 1]^2; every interpolation adds four corners at (+-100, +-100) of value 0;
3. the threats, ``rand(K, 4)`` with K = 15 for i < 28 and 30 after: radius
   ``R = round(60 + 30 u)``, centre ``x = round(R + 630 u)``, ``y = round(R + 810 u)``, a
   height (unused: the threats are infinitely tall cylinders) from the map one cell off;
4. start and goal in opposite corners, ``round((0.02 + 0.17 u) 900)`` and
   ``round((0.98 - 0.17 u) 900)`` (x_s, x_e, y_s, y_e in that order), 150 m above the ground,
   drawn again until the *start* is more than ``R + D + C`` from every threat (the goal is
   not checked: instances 33 and 36 have theirs inside a threat).

``round`` is numpy's (halves to even), as in MetaBox. How many random numbers an instance
takes depends only on ``n0`` and the start's retries, never on the heights, so
:func:`draw_instances` replays the whole stream in well under a second and each terrain is
computed only when needed (:meth:`Instance.heights`, about a minute: the interpolation is
scipy's ``LinearNDInterpolator``, on scipy's Delaunay, as MetaBox's; the queries are visited in
a spatial order, which finds the same triangles about 100 times faster).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

__all__ = [
    "SEED", "COUNT", "MAP_SIZE", "Instance", "TerrainDraws", "draw_instances", "instance_draws",
    "threat_count", "generate_terrain",
]

SEED = 3849
"""The seed of MetaBox's ``UAV_Dataset.get_datasets`` (its default)."""
COUNT = 56
"""Instances in the set (ids 0..55)."""
MAP_SIZE = 900
"""Cells a side of every terrain (1 m cells, x and y in [1, 900])."""
LEVELS = 8
"""Refinement levels of the fractal terrain."""
CHILDREN = 3
"""New points per point and level."""
BASE_HEIGHT = 130.0
"""``h0``: the seed points' mean height (m)."""
DRONE_SIZE = 1.0
DANGER_DISTANCE = 10.0
CRUISE = 150.0
"""Start and goal height above the ground (m)."""


def threat_count(index: int, count: int = COUNT) -> int:
    """Threats of instance ``index``: 15 in the first half of the set, 30 in the second."""
    return 15 if index < 0.5 * count else 30


@dataclass(frozen=True, eq=False)
class TerrainDraws:
    """The random numbers of one terrain, in the order they were drawn."""

    roughness: float  # r0
    variation: float  # rr
    seeds: tuple  # four (n0,) arrays: x, y, height and roughness draws (standard normal)
    levels: tuple  # per level four arrays: angle (uniform), distance (uniform), roughness noise, height noise

    @property
    def seed_points(self) -> int:
        return int(self.seeds[0].size)


@dataclass(frozen=True, eq=False)
class Instance:
    """One instance of the set, its terrain not yet computed."""

    index: int
    terrain: TerrainDraws
    threat_draws: np.ndarray = None  # (K, 4) uniforms: x, y, height, radius
    start: tuple = ()  # (x, y, 150)
    goal: tuple = ()
    start_draws: int = 1  # how many times the start and goal were drawn

    @functools.cached_property
    def radius(self) -> np.ndarray:
        u = self.threat_draws[:, 3]
        return np.round(MAP_SIZE / 15 + u * MAP_SIZE / 30)

    @functools.cached_property
    def center(self) -> np.ndarray:
        """``(K, 2)`` threat centres (x, y)."""
        R, u = self.radius, self.threat_draws
        x = np.round(np.minimum(R, 0.1 * MAP_SIZE) + u[:, 0] * 0.7 * MAP_SIZE)
        y = np.round(np.minimum(R, 0.1 * MAP_SIZE) + u[:, 1] * 0.9 * MAP_SIZE)
        return np.column_stack((x, y))

    def threat_heights(self, H: np.ndarray) -> np.ndarray:
        """MetaBox's threat heights (its column 2; no term uses them): the map read at the centre's
        coordinates taken as 0-based indices, ``round(H - 10 + 40 u)``."""
        c = self.center
        rows, cols = c[:, 1].astype(int), c[:, 0].astype(int)
        if np.any(rows >= H.shape[0]) or np.any(cols >= H.shape[1]):
            raise IndexError(f"instance {self.index}: a threat's centre is off MetaBox's map index")
        return np.round(H[rows, cols] - 10 + self.threat_draws[:, 2] * 40)

    def threats(self, H: "np.ndarray | None" = None) -> np.ndarray:
        """``(K, 4)``: x, y, height, R as MetaBox stores them (height NaN without the map)."""
        h = np.full(self.radius.shape, np.nan) if H is None else self.threat_heights(H)
        return np.column_stack((self.center, h, self.radius))

    def heights(self) -> np.ndarray:
        """The ``(900, 900)`` terrain: row i at y = i + 1, column j at x = j + 1 (computed, not cached)."""
        return generate_terrain(self.terrain)


# --------------------------------------------------------------------------- the stream


def _draw_terrain(rng: np.random.RandomState, r0: float, rr: float, levels: int = LEVELS) -> TerrainDraws:
    n0 = rng.randint(low=1, high=5)
    seeds = tuple(rng.randn(n0) for _ in range(4))
    drawn = []
    count = n0
    for _ in range(levels):
        n_new = CHILDREN * count
        drawn.append(tuple(f(n_new) for f in (rng.rand, rng.rand, rng.randn, rng.randn)))
        count += n_new
    return TerrainDraws(roughness=r0, variation=rr, seeds=seeds, levels=tuple(drawn))


def _draw_one(rng: np.random.RandomState, index: int, num_threats: int) -> Instance:
    r0 = rng.rand() * 600 - 200
    rr = rng.rand() * 800 + 100
    terrain = _draw_terrain(rng, r0, rr)
    u = rng.rand(num_threats, 4)
    inst = Instance(index=index, terrain=terrain, threat_draws=u)
    R, c = inst.radius, inst.center
    reach = R + DRONE_SIZE + DANGER_DISTANCE
    draws = 0
    while True:  # MetaBox gives up after 20 tries only in words (its assert is a no-op): it loops on
        draws += 1
        xs = np.round((0.02 + rng.rand() * 0.17) * MAP_SIZE)
        xe = np.round((1 - 0.02 - rng.rand() * 0.17) * MAP_SIZE)
        ys = np.round((0.02 + rng.rand() * 0.17) * MAP_SIZE)
        ye = np.round((1 - 0.02 - rng.rand() * 0.17) * MAP_SIZE)
        dx, dy = c[:, 0] - xs, c[:, 1] - ys
        if np.all(np.sqrt(dx * dx + dy * dy) > reach):
            break
    return Instance(index=index, terrain=terrain, threat_draws=u, start=(float(xs), float(ys), CRUISE),
                    goal=(float(xe), float(ye), CRUISE), start_draws=draws)


@functools.lru_cache(maxsize=4)
def draw_instances(seed: int = SEED, count: int = COUNT) -> tuple:
    """Every instance of MetaBox's custom mode (``difficulty="all"`` or user lists: the stream
    has no other draws before the instances), terrains not computed."""
    rng = np.random.RandomState(seed)
    return tuple(_draw_one(rng, i, threat_count(i, count)) for i in range(count))


def instance_draws(index: int, seed: int = SEED, count: int = COUNT) -> Instance:
    """Instance ``index`` (0-based) of the set."""
    if not 0 <= index < count:
        raise IndexError(f"MetaBox's UAV set has instances 0..{count - 1}, got {index}")
    return draw_instances(seed, count)[index]


# --------------------------------------------------------------------------- the terrain


def _spatial_order(q: np.ndarray) -> np.ndarray:
    """A Z-order (Morton) permutation of points ``(N, 2)``: neighbours in the plane come
    close in it, so the triangle search walks a few steps from one query to the next."""
    lo, hi = q.min(axis=0), q.max(axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    g = ((q - lo) / span * 65535.0).astype(np.uint64)

    def spread(v):
        v = (v | (v << np.uint64(16))) & np.uint64(0x0000FFFF0000FFFF)
        v = (v | (v << np.uint64(8))) & np.uint64(0x00FF00FF00FF00FF)
        v = (v | (v << np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
        v = (v | (v << np.uint64(2))) & np.uint64(0x3333333333333333)
        v = (v | (v << np.uint64(1))) & np.uint64(0x5555555555555555)
        return v

    return np.argsort(spread(g[:, 0]) | (spread(g[:, 1]) << np.uint64(1)), kind="stable")


_CORNERS_X = np.array([-100.0, -100.0, 100.0, 100.0])
_CORNERS_Y = np.array([-100.0, 100.0, -100.0, 100.0])


def interpolate(x0: np.ndarray, y0: np.ndarray, values: np.ndarray, xn: np.ndarray, yn: np.ndarray) -> np.ndarray:
    """Linear interpolation on the Delaunay triangulation of the points plus four corners at
    (+-100, +-100) of value 0 (MetaBox's ``interpolate``); ``values`` ``(N,)`` or ``(N, k)``
    (several value columns share one triangulation, each as if alone)."""
    from scipy.interpolate import LinearNDInterpolator
    from scipy.spatial import Delaunay

    values = np.asarray(values, dtype=float)
    pts = np.column_stack((np.concatenate((_CORNERS_X, x0)), np.concatenate((_CORNERS_Y, y0))))
    ext = np.concatenate((np.zeros((4,) + values.shape[1:]), values))
    q = np.column_stack((xn, yn))
    order = _spatial_order(q)
    out = np.empty((q.shape[0],) + values.shape[1:])
    out[order] = LinearNDInterpolator(Delaunay(pts), ext)(q[order])
    return out


class _OneBlasThread:
    """OpenBLAS on one thread while the block runs (best effort, Linux; nothing else changes).

    scipy's Delaunay computes each triangle's barycentric transform with its own small LAPACK
    calls; a multi-threaded OpenBLAS wakes its threads for every one of them, which on a busy
    machine makes a terrain tens of times slower. The numbers are the same either way."""

    _symbols = ("scipy_openblas_set_num_threads", "openblas_set_num_threads", "scipy_openblas_set_num_threads64_",
                "openblas_set_num_threads64_")

    def __enter__(self):
        self.restore = []
        try:
            import ctypes

            with open("/proc/self/maps", encoding="utf-8") as f:
                libs = sorted({line.split()[-1] for line in f if "openblas" in line.lower() and "/" in line})
            for lib in libs:
                handle = ctypes.CDLL(lib)
                for name in self._symbols:
                    setter = getattr(handle, name, None)
                    getter = getattr(handle, name.replace("set_", "get_"), None)
                    if setter is not None and getter is not None:
                        getter.restype = ctypes.c_int
                        before = int(getter())
                        setter(1)
                        self.restore.append((setter, before))
                        break
        except Exception:  # no /proc, no such library: run as it is
            pass
        return self

    def __exit__(self, *exc):
        for setter, before in self.restore:
            try:
                setter(before)
            except Exception:  # pragma: no cover
                pass
        return False


def generate_terrain(draws: TerrainDraws, size: int = MAP_SIZE, levels: "int | None" = None) -> np.ndarray:
    """The ``(size, size)`` heights of a terrain from its draws (MetaBox's ``generate_terrain``
    with ``h0 = 130``); ``levels``: stop after that many refinements (tests), default all."""
    import scipy.spatial  # noqa: F401  (loads scipy's OpenBLAS, so it can be set to one thread)

    with _OneBlasThread():
        return _terrain(draws, size, levels)


def _terrain(draws: TerrainDraws, size: int, levels: "int | None") -> np.ndarray:
    r0, rr = draws.roughness, draws.variation
    n0 = draws.seed_points
    used = draws.levels if levels is None else draws.levels[:levels]
    total = n0 * (CHILDREN + 1) ** len(used)
    x, y, h, r = (np.zeros(total) for _ in range(4))
    x[:n0], y[:n0] = draws.seeds[0], draws.seeds[1]
    h[:n0] = r0 * draws.seeds[2] + BASE_HEIGHT
    r[:n0] = rr * draws.seeds[3] + r0
    count = n0
    for k, (u_angle, u_dist, noise_r, noise_h) in enumerate(used, start=1):
        dxy = 0.75 ** k
        dh = 0.5 ** k
        n_new = CHILDREN * count
        new = slice(count, count + n_new)
        parents = np.repeat(np.arange(count), CHILDREN)
        theta = 2 * np.pi * u_angle
        radius = dxy * (u_dist + 1)
        x[new] = x[parents] + radius * np.cos(theta)
        y[new] = y[parents] + radius * np.sin(theta)
        both = interpolate(x[:count], y[:count], np.column_stack((r[:count], h[:count])), x[new], y[new])
        r[new] = both[:, 0] + (dh * rr) * noise_r
        h[new] = both[:, 1] + (((dh / dxy) * radius) * r[new]) * noise_h
        count += n_new
    x = (x - np.median(x)) / np.std(x)
    y = (y - np.median(y)) / np.std(y)
    xm, ym = np.meshgrid(np.linspace(-1, 1, size), np.linspace(-1, 1, size))
    return interpolate(x, y, h, xm.ravel(), ym.ravel()).reshape(size, size)
