"""Elevation maps under a scenario (docs/model.md §7): loading, placement, heights.

A :class:`Terrain` is a regular grid of ground heights in the scenario's ENU frame: node
``(i, j)`` lies at ``(x0 + j dx, y0 + i dy)`` (row ``i`` northwards), its value the height
of the ground there on the scenario's z axis (metres above the ENU origin). Between nodes
the height is bilinear (:meth:`Terrain.height`); SPSO's cost model reads the nearest node
instead, with MATLAB's rounding (:meth:`Terrain.nearest`).

Where the grid comes from (the ``[terrain]`` table):

* ``file`` a GeoTIFF (read with rasterio) or a ``.npy`` array, relative to the scenario file;
* with ``cell_size`` and ``origin``: the array is placed as stored, row ``i`` at
  ``y = origin[1] + i * cell_size`` and column ``j`` at ``x = origin[0] + j * cell_size``
  (a GeoTIFF's own geo-referencing is then ignored: this is how SPSO reads its map,
  1 m cells, the first row at y = 1);
* without them, a geo-referenced GeoTIFF in a scenario with an ``[origin]``: the map is
  resampled onto an ENU grid over the scenario's bounds at the map's own resolution. Each
  ENU node ``(x, y)`` is turned into latitude and longitude with pymap3d (the frame of
  ``swarmpath.geodesy``), then into the map's CRS by rasterio (PROJ), where the height is
  bilinear between pixel centres; ``z = height - origin.alt``, so ``origin.alt`` must be
  on the map's vertical datum (usually metres above mean sea level).

rasterio is imported only here, and only when a scenario has a GeoTIFF.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from swarmpath.errors import UserError

__all__ = ["Terrain", "TerrainError", "load_terrain", "bilinear", "round_half_away"]

REFERENCES = ("ground", "origin")
"""``terrain.altitude_reference``: z above the ground, or ENU z (docs/model.md §7.2)."""


class TerrainError(UserError, ValueError):
    """A terrain map cannot be read or placed; ``key`` is the scenario key it concerns."""

    def __init__(self, key: str, problem: str) -> None:
        self.key, self.problem = key, problem
        super().__init__(f"{key}: {problem}")


def round_half_away(v):
    """MATLAB's ``round``: to the nearest integer, halves away from zero (numpy rounds half to even)."""
    v = np.asarray(v, dtype=float)
    return np.sign(v) * np.floor(np.abs(v) + 0.5)


def bilinear(grid: np.ndarray, x0: float, y0: float, dx: float, dy: float, x, y) -> np.ndarray:
    """Bilinear heights of ``grid`` (node (i, j) at (x0 + j dx, y0 + i dy)) at points ``(x, y)``.

    Points off the grid take the height of its nearest edge (coordinates clamped). The
    arithmetic (its order included) is the compiled kernel's, so the two agree to the bit.
    """
    ny, nx = grid.shape
    u = np.clip((np.asarray(x, dtype=float) - x0) / dx, 0.0, nx - 1.0)
    v = np.clip((np.asarray(y, dtype=float) - y0) / dy, 0.0, ny - 1.0)
    j = np.minimum(np.floor(u), nx - 2.0).astype(np.intp) if nx > 1 else np.zeros(np.shape(u), np.intp)
    i = np.minimum(np.floor(v), ny - 2.0).astype(np.intp) if ny > 1 else np.zeros(np.shape(v), np.intp)
    fu = u - j
    fv = v - i
    j1 = np.minimum(j + 1, nx - 1)
    i1 = np.minimum(i + 1, ny - 1)
    h00, h01 = grid[i, j], grid[i, j1]
    h10, h11 = grid[i1, j], grid[i1, j1]
    return (1.0 - fv) * ((1.0 - fu) * h00 + fu * h01) + fv * ((1.0 - fu) * h10 + fu * h11)


@dataclass(frozen=True, eq=False)
class Terrain:
    """Ground heights on a regular ENU grid, and how the scenario refers altitudes to it.

    ``altitude_reference``: ``"ground"`` (the band, F3's mid-band, the missions' and radars'
    z and the obstacles' heights are above the terrain under them) or ``"origin"`` (they are
    ENU z, as without terrain). ``ground_clearance``: the margin a path keeps above the
    ground besides the drone's diameter (default: the scenario's safety distance C).
    """

    file: str  # as written in the scenario
    path: str  # resolved, absolute
    heights: np.ndarray = field(repr=False)  # (ny, nx), C-contiguous float64
    x0: float = 0.0
    y0: float = 0.0
    dx: float = 1.0
    dy: float = 1.0
    altitude_reference: str = "ground"
    ground_clearance: "float | None" = None  # None: the scenario's safety distance
    cell_size: "float | None" = None  # as given in the file (placement as stored)
    origin: "tuple[float, float] | None" = None
    crs: str = ""  # the map's CRS when it was geo-referenced into the scenario's frame

    @property
    def shape(self) -> tuple[int, int]:
        return self.heights.shape

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the grid's nodes (m)."""
        ny, nx = self.heights.shape
        return (self.x0, self.x0 + (nx - 1) * self.dx, self.y0, self.y0 + (ny - 1) * self.dy)

    @property
    def cell(self) -> float:
        """The smaller grid step (m); segments are sampled at half of it."""
        return min(self.dx, self.dy)

    @property
    def sample_step(self) -> float:
        """Ground-clearance sampling step along a segment: half a cell (docs/model.md §7.3)."""
        return 0.5 * self.cell

    @functools.cached_property
    def negative_cells(self) -> int:
        """How many nodes are below 0 (SPSO's cost model reads them as 0, docs/model.md §6.2)."""
        return int(np.count_nonzero(self.heights < 0.0))

    def height(self, x, y) -> np.ndarray:
        """Bilinear ground height at ``(x, y)`` (arrays broadcast)."""
        return bilinear(self.heights, self.x0, self.y0, self.dx, self.dy, x, y)

    def nearest(self, x, y) -> np.ndarray:
        """The height of the nearest node, SPSO's lookup ``H(round(y), round(x))`` (MATLAB's
        round, half away from zero, on the node index); indices clamped to the grid."""
        ny, nx = self.heights.shape
        j = np.clip(round_half_away((np.asarray(x, dtype=float) - self.x0) / self.dx), 0, nx - 1).astype(np.intp)
        i = np.clip(round_half_away((np.asarray(y, dtype=float) - self.y0) / self.dy), 0, ny - 1).astype(np.intp)
        return self.heights[i, j]

    def max_over(self, x_lo: float, x_hi: float, y_lo: float, y_hi: float) -> float:
        """The highest node of the cells that the rectangle touches: a bound of the bilinear height."""
        return float(self._block(x_lo, x_hi, y_lo, y_hi).max())

    def min_over(self, x_lo: float, x_hi: float, y_lo: float, y_hi: float) -> float:
        """The lowest node of the cells that the rectangle touches: a bound of the bilinear height."""
        return float(self._block(x_lo, x_hi, y_lo, y_hi).min())

    def _block(self, x_lo: float, x_hi: float, y_lo: float, y_hi: float) -> np.ndarray:
        ny, nx = self.heights.shape
        j0 = int(np.clip(math.floor((x_lo - self.x0) / self.dx), 0, nx - 1))
        j1 = int(np.clip(math.floor((x_hi - self.x0) / self.dx) + 1, 0, nx - 1))
        i0 = int(np.clip(math.floor((y_lo - self.y0) / self.dy), 0, ny - 1))
        i1 = int(np.clip(math.floor((y_hi - self.y0) / self.dy) + 1, 0, ny - 1))
        return self.heights[i0:i1 + 1, j0:j1 + 1]

    @functools.cached_property
    def pyramid(self) -> "tuple[np.ndarray, np.ndarray]":
        """Max pyramid for the compiled kernel: ``(flat, table)``; level k holds the maximum of
        each 2^k x 2^k block of nodes, and ``table[k] = (offset, rows, cols)``."""
        levels = [self.heights]
        while max(levels[-1].shape) > 1:
            a = levels[-1]
            ny, nx = a.shape
            if ny % 2:
                a = np.vstack((a, a[-1:]))
            if nx % 2:
                a = np.hstack((a, a[:, -1:]))
            levels.append(np.maximum(np.maximum(a[0::2, 0::2], a[0::2, 1::2]), np.maximum(a[1::2, 0::2], a[1::2, 1::2])))
        table, offset = [], 0
        for a in levels:
            table.append((offset, a.shape[0], a.shape[1]))
            offset += a.size
        flat = np.concatenate([a.ravel() for a in levels]).astype(float)
        return np.ascontiguousarray(flat), np.array(table, dtype=float)

    # equality by what defines the map (the arrays are derived from it)
    def _key(self):
        return (self.path, self.x0, self.y0, self.dx, self.dy, self.heights.shape, self.altitude_reference,
                self.ground_clearance, self.cell_size, self.origin, self.crs)

    def __eq__(self, other) -> bool:
        return isinstance(other, Terrain) and self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())


# --------------------------------------------------------------------------- loading


def load_terrain(file: str, base: "Path | None", *, cell_size=None, origin=None, scenario_origin=None,
                 bounds=None, altitude_reference: str = "ground", ground_clearance=None) -> Terrain:
    """Read and place the map ``file`` (relative to ``base``); errors are :class:`TerrainError`.

    ``bounds`` (the scenario's :class:`~swarmpath.scenario.Bounds`) sets the ENU grid of a
    geo-referenced map; ``scenario_origin`` is the scenario's :class:`~swarmpath.geodesy.Origin`.
    """
    path = Path(file).expanduser()
    if not path.is_absolute() and base is not None:
        path = base / path
    path = path.resolve()
    if not path.is_file():
        raise TerrainError("terrain.file", f"no such file: {file}")
    stat = path.stat()
    so = None if scenario_origin is None else (scenario_origin.lat, scenario_origin.lon, scenario_origin.alt)
    bxy = None if bounds is None else (tuple(bounds.x), tuple(bounds.y))
    grid, x0, y0, dx, dy, crs = _load_grid(
        str(path), stat.st_mtime_ns, stat.st_size, cell_size,
        None if origin is None else tuple(origin), so, bxy,
    )
    return Terrain(file=str(file), path=str(path), heights=grid, x0=x0, y0=y0, dx=dx, dy=dy,
                   altitude_reference=altitude_reference, ground_clearance=ground_clearance,
                   cell_size=cell_size, origin=None if origin is None else tuple(origin), crs=crs)


@functools.lru_cache(maxsize=8)
def _load_grid(path: str, mtime_ns: int, size: int, cell_size, origin, scenario_origin, bounds_xy):
    """The placed grid (read-only array) and its geometry; cached per file version and placement."""
    suffix = Path(path).suffix.lower()
    if suffix == ".npy":
        if cell_size is None or origin is None:
            raise TerrainError("terrain.cell_size", "a .npy map needs terrain.cell_size and terrain.origin "
                               "(the ENU position of its element [0, 0])")
        arr = _read_npy(path, Path(path).name)
        grid = _check_grid(arr, Path(path).name)
        return _frozen(grid), float(origin[0]), float(origin[1]), float(cell_size), float(cell_size), ""
    if suffix not in (".tif", ".tiff"):
        raise TerrainError("terrain.file", f"expected a GeoTIFF (.tif, .tiff) or a .npy array, got {Path(path).name}")
    try:
        import rasterio
    except ImportError:  # pragma: no cover - rasterio is a dependency
        raise TerrainError("terrain.file", "reading a GeoTIFF needs rasterio (pip install rasterio)") from None
    import warnings

    try:
        with warnings.catch_warnings():  # a map without geo-referencing is handled below
            warnings.simplefilter("ignore", rasterio.errors.NotGeoreferencedWarning)
            ds = rasterio.open(path)
        with ds:
            band = ds.read(1, masked=True)
            crs, transform = ds.crs, ds.transform
    except rasterio.errors.RasterioError as exc:
        raise TerrainError("terrain.file", f"cannot read {Path(path).name} as a GeoTIFF: {exc}") from None
    arr = np.ma.filled(band.astype(float), np.nan)
    name = Path(path).name
    if cell_size is not None or origin is not None:
        if cell_size is None or origin is None:
            raise TerrainError("terrain.origin" if origin is None else "terrain.cell_size",
                               "placing a map as stored needs both terrain.cell_size and terrain.origin")
        grid = _check_grid(arr, name)
        return _frozen(grid), float(origin[0]), float(origin[1]), float(cell_size), float(cell_size), ""
    if crs is None:
        raise TerrainError("terrain.file", f"{name} has no coordinate reference system: give terrain.cell_size "
                           "and terrain.origin to place it in the scenario's frame")
    if scenario_origin is None:
        raise TerrainError("terrain.file", f"{name} is geo-referenced ({crs.to_string()}): the scenario needs an "
                           "[origin] to place it, or terrain.cell_size and terrain.origin to place it as stored")
    return _georeference(arr, crs, transform, scenario_origin, bounds_xy, name)


def _read_npy(path: str, name: str) -> np.ndarray:
    """The array in a ``.npy`` file; a file that is not one is a one-line TerrainError saying what
    it is instead (numpy's own messages advise ``allow_pickle``, which no map needs)."""
    fmt = np.lib.format

    def fail(problem: str):
        raise TerrainError("terrain.file", f"{name}: {problem}")

    try:
        with open(path, "rb") as f:
            head = f.read(len(fmt.MAGIC_PREFIX))
            if head[:4] == b"PK\x03\x04":
                fail("a .npz archive renamed .npy, not one array: save the heights with numpy.save")
            if head != fmt.MAGIC_PREFIX:
                what = ("an empty file" if not head else "a pickled Python object" if head[:1] == b"\x80"
                        else "a text file or another format")
                fail(f"not a .npy array (no numpy header: {what}); save the heights with numpy.save")
            f.seek(0)
            try:
                version = fmt.read_magic(f)
                read = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
                shape, _, dtype = read(f)
            except (ValueError, EOFError, OSError) as exc:
                fail(f"a damaged .npy header ({exc})")
            if dtype.hasobject:
                fail(f"an array of Python objects (dtype {dtype}, shape {shape}) stored with pickle, not of "
                     "numbers: save the heights as floats (numpy.save(path, heights.astype(float)))")
        return np.load(path, allow_pickle=False)
    except TerrainError:
        raise
    except (OSError, ValueError, EOFError) as exc:
        fail(f"cannot read the array: {exc}")


def _frozen(grid: np.ndarray) -> np.ndarray:
    grid = np.ascontiguousarray(grid, dtype=float)
    grid.flags.writeable = False
    return grid


def _check_grid(arr, name: str) -> np.ndarray:
    arr = np.asarray(arr)
    if arr.ndim != 2 or not np.issubdtype(arr.dtype, np.number) or min(arr.shape) < 2:
        raise TerrainError("terrain.file", f"{name}: expected a 2-D array of heights of at least 2 x 2, "
                           f"got shape {arr.shape} ({arr.dtype})")
    arr = arr.astype(float)
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise TerrainError("terrain.file", f"{name}: {int(bad.sum())} cells have no height (nodata or not "
                           f"finite), the first at row {i}, column {j}")
    return arr


def _georeference(arr, crs, transform, scenario_origin, bounds_xy, name):
    """Resample a geo-referenced map onto an ENU grid over the bounds at the map's resolution."""
    from rasterio.warp import transform as crs_transform

    from swarmpath.geodesy import Origin, local_to_geodetic

    origin = Origin(*scenario_origin)
    (bx0, bx1), (by0, by1) = bounds_xy
    rx, ry = abs(transform.a), abs(transform.e)
    if crs.is_geographic:  # degrees -> metres at the origin's latitude
        rx *= 111_320.0 * math.cos(math.radians(origin.lat))
        ry *= 110_574.0
    else:
        unit = (crs.linear_units or "").lower()
        factor = {"metre": 1.0, "meter": 1.0, "m": 1.0, "foot": 0.3048, "us survey foot": 1200 / 3937}.get(unit)
        if factor is None:
            raise TerrainError("terrain.file", f"{name}: unsupported CRS unit {crs.linear_units!r}")
        rx, ry = rx * factor, ry * factor
    cell = max(min(rx, ry), 1e-3)
    nx = int(math.ceil((bx1 - bx0) / cell)) + 1
    ny = int(math.ceil((by1 - by0) / cell)) + 1
    xs = bx0 + cell * np.arange(nx)
    ys = by0 + cell * np.arange(ny)
    X, Y = np.meshgrid(xs, ys)
    lat, lon, _ = local_to_geodetic(origin, np.stack((X, Y, np.zeros_like(X)), axis=-1))
    ex, ey = crs_transform("EPSG:4326", crs, lon.ravel().tolist(), lat.ravel().tolist())
    inv = ~transform
    ex, ey = np.asarray(ex), np.asarray(ey)
    col = inv.a * ex + inv.b * ey + inv.c
    row = inv.d * ex + inv.e * ey + inv.f
    # pixel centres at (col + 0.5, row + 0.5): bilinear between them
    u = np.asarray(col) - 0.5
    v = np.asarray(row) - 0.5
    rows, cols = arr.shape
    tol = 1e-6
    outside = (u < -tol) | (u > cols - 1 + tol) | (v < -tol) | (v > rows - 1 + tol)
    if outside.any():
        raise TerrainError("terrain.file", f"{name} does not cover the scenario's bounds x [{bx0:g}, {bx1:g}], "
                           f"y [{by0:g}, {by1:g}] around the origin ({int(outside.sum())} of {outside.size} "
                           "grid points fall off the map)")
    h = bilinear(arr, 0.0, 0.0, 1.0, 1.0, u, v)  # row index as 'y': the raster's own layout
    if not np.all(np.isfinite(h)):
        raise TerrainError("terrain.file", f"{name}: the map has no height (nodata) inside the scenario's bounds")
    grid = h.reshape(ny, nx) - origin.alt
    return _frozen(grid), float(bx0), float(by0), cell, cell, crs.to_string()


# --------------------------------------------------------------------------- drawing helpers


def altitude_profile(scenario, waypoints, samples: int = 400) -> dict:
    """The altitude profile of an ENU path over the scenario's terrain, for the figures.

    Returns arrays along the path's horizontal distance ``distance`` (m, ``samples`` points,
    the waypoints included): ``ground`` (terrain height, ENU z), ``altitude`` (the path's
    ENU z), ``band_low`` / ``band_high`` (the flight band in ENU z: above the ground with
    ``altitude_reference = "ground"``), and ``waypoint_distance`` (where the waypoints are).
    """
    w = np.asarray(waypoints, dtype=float)
    seg = np.hypot(np.diff(w[:, 0]), np.diff(w[:, 1]))
    at = np.concatenate(([0.0], np.cumsum(seg)))
    dist = np.unique(np.concatenate((np.linspace(0.0, at[-1], samples), at)))
    x, y, z = (np.interp(dist, at, w[:, k]) for k in range(3))
    ground = scenario.ground(x, y)
    lo, hi = scenario.bounds.z
    if scenario.altitude_reference == "ground":
        band_low, band_high = ground + lo, ground + hi
    else:
        band_low, band_high = np.full_like(dist, lo), np.full_like(dist, hi)
    return {"distance": dist, "ground": ground, "altitude": z, "band_low": band_low, "band_high": band_high,
            "waypoint_distance": at}


def surface_grid(terrain: Terrain, bounds, max_nodes: int = 80) -> "tuple[np.ndarray, np.ndarray, np.ndarray]":
    """A decimated ``(X, Y, Z)`` grid of the terrain over the bounds (at most ``max_nodes`` a side)."""
    nx = int(min(max_nodes, max(2, round((bounds.x[1] - bounds.x[0]) / terrain.dx) + 1)))
    ny = int(min(max_nodes, max(2, round((bounds.y[1] - bounds.y[0]) / terrain.dy) + 1)))
    X, Y = np.meshgrid(np.linspace(*bounds.x, nx), np.linspace(*bounds.y, ny))
    return X, Y, terrain.height(X, Y)
