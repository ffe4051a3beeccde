"""Local ENU metres <-> WGS-84 geodetic coordinates around an origin, via pymap3d.

The planner works in a local East-North-Up frame: x east, y north, z up, in metres, with
its axes the tangent plane at an origin ``(lat, lon, alt)``. Two conversions are offered:

* :func:`enu_to_geodetic` / :func:`geodetic_to_enu`: the exact ENU <-> (lat, lon, h) maps of
  pymap3d on the WGS-84 ellipsoid, ``h`` being the ellipsoidal height on the same reference
  as ``origin.alt``.
* :func:`local_to_geodetic` / :func:`geodetic_to_local`: what the exporters and geodetic
  scenarios use. Latitude and longitude are those of the ENU point, but the altitude is
  *height above the origin*: ``alt = origin.alt + z``. This is what an autopilot flies in a
  relative-altitude frame (altitude above home, home at the origin's altitude), and it does
  not drop by the Earth's curvature (about r^2 / 2R: 0.08 m at 1 km, 2 m at 5 km) across the
  map. The two maps are exact inverses of each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from swarmpath.errors import UserError

__all__ = [
    "Origin",
    "OriginError",
    "parse_origin",
    "enu_to_geodetic",
    "geodetic_to_enu",
    "local_to_geodetic",
    "geodetic_to_local",
    "check_lat_lon",
]


class OriginError(UserError, ValueError):
    """An origin (or a latitude / longitude) is malformed or out of range; one-line message."""


def check_lat_lon(lat: float, lon: float, what: str = "origin") -> None:
    """Raise :class:`OriginError` unless ``-90 <= lat <= 90`` and ``-180 <= lon <= 180`` (finite)."""
    for name, value, limit in (("latitude", lat, 90.0), ("longitude", lon, 180.0)):
        if not (isinstance(value, (int, float)) and not isinstance(value, bool)) or not math.isfinite(value):
            raise OriginError(f"{what}: {name} must be a finite number, got {value!r}")
        if not -limit <= value <= limit:
            raise OriginError(f"{what}: {name} {value:g} is outside [-{limit:g}, {limit:g}]")


@dataclass(frozen=True)
class Origin:
    """Geodetic origin of the local ENU frame: degrees, degrees, metres (WGS-84)."""

    lat: float
    lon: float
    alt: float = 0.0

    def __post_init__(self) -> None:
        check_lat_lon(self.lat, self.lon)
        if isinstance(self.alt, bool) or not isinstance(self.alt, (int, float)) or not math.isfinite(self.alt):
            raise OriginError(f"origin: altitude must be a finite number, got {self.alt!r}")
        object.__setattr__(self, "lat", float(self.lat))
        object.__setattr__(self, "lon", float(self.lon))
        object.__setattr__(self, "alt", float(self.alt))

    def as_list(self) -> list[float]:
        return [self.lat, self.lon, self.alt]


def parse_origin(text: str, what: str = "--origin") -> Origin:
    """``"LAT,LON,ALT"`` (or ``"LAT,LON"``, altitude 0) -> :class:`Origin`; one-line errors."""
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) not in (2, 3) or any(not p for p in parts):
        raise OriginError(f"{what}: expected LAT,LON,ALT (degrees, degrees, metres), got {text!r}")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise OriginError(f"{what}: expected numbers LAT,LON,ALT, got {text!r}") from None
    try:
        return Origin(*values)
    except OriginError as exc:
        raise OriginError(str(exc).replace("origin:", f"{what}:", 1)) from None


def _pymap3d():
    import pymap3d

    return pymap3d


def enu_to_geodetic(origin: Origin, xyz) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ENU points ``(..., 3)`` -> ``(lat, lon, h)`` arrays (degrees, degrees, ellipsoidal metres)."""
    xyz = np.asarray(xyz, dtype=float)
    pm = _pymap3d()
    lat, lon, h = pm.enu2geodetic(
        xyz[..., 0], xyz[..., 1], xyz[..., 2], origin.lat, origin.lon, origin.alt, ell=pm.Ellipsoid.from_name("wgs84")
    )
    return np.asarray(lat, dtype=float), np.asarray(lon, dtype=float), np.asarray(h, dtype=float)


def geodetic_to_enu(origin: Origin, lat, lon, h) -> np.ndarray:
    """``(lat, lon, h)`` (degrees, degrees, ellipsoidal metres) -> ENU points ``(..., 3)``."""
    pm = _pymap3d()
    e, n, u = pm.geodetic2enu(
        np.asarray(lat, dtype=float), np.asarray(lon, dtype=float), np.asarray(h, dtype=float),
        origin.lat, origin.lon, origin.alt, ell=pm.Ellipsoid.from_name("wgs84"),
    )
    return np.stack(np.broadcast_arrays(np.asarray(e), np.asarray(n), np.asarray(u)), axis=-1).astype(float)


def local_to_geodetic(origin: Origin, xyz) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ENU points -> ``(lat, lon, alt)`` with ``alt = origin.alt + z`` (height above the origin)."""
    xyz = np.asarray(xyz, dtype=float)
    lat, lon, _ = enu_to_geodetic(origin, xyz)
    return lat, lon, origin.alt + xyz[..., 2]


def geodetic_to_local(origin: Origin, lat, lon, alt=None) -> np.ndarray:
    """Inverse of :func:`local_to_geodetic`: ``(lat, lon, alt)`` -> ENU ``(..., 3)``, ``z = alt - origin.alt``.

    ``alt`` defaults to the origin's altitude (z = 0). The ellipsoidal height of the point is
    found by a few fixed-point steps so that its ENU ``u`` equals ``z``; then ``x, y`` are those
    of that exact point, and ``local_to_geodetic`` maps the result back to the same numbers.
    """
    lat = np.asarray(lat, dtype=float)
    lon = np.asarray(lon, dtype=float)
    z = np.zeros(np.broadcast(lat, lon).shape) if alt is None else np.asarray(alt, dtype=float) - origin.alt
    lat, lon, z = np.broadcast_arrays(lat, lon, z)
    h = origin.alt + z
    for _ in range(4):  # u depends on h with slope cos(angle between the verticals) ~ 1: converges fast
        enu = geodetic_to_enu(origin, lat, lon, h)
        h = h - (enu[..., 2] - z)
    enu = geodetic_to_enu(origin, lat, lon, h)
    enu[..., 2] = z
    return enu
