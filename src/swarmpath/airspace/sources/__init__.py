"""Importers for a scenario's ``[[sources]]``: GeoJSON, ED-269, ED-318, OSM, QGC geofences.

:func:`load_source` is what :mod:`swarmpath.scenario` calls for each ``[[sources]]`` table:
it checks the table's keys, finds the file's format (given, or told from the content), runs
the format's importer (one module each: :mod:`.geojson`, :mod:`.ed269`, :mod:`.ed318`,
:mod:`.osm`, :mod:`.qgc`) and returns the volumes, cropped to the scenario's bounds widened
by a margin, with notes for the warnings. docs/scenario-format.md (``[[sources]]``) lists
every key and every format's defaults.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from swarmpath.errors import UserError

__all__ = ["SourceError", "load_source", "FORMATS", "detect_format"]


class SourceError(UserError, ValueError):
    """A source cannot be read: ``key`` is the scenario key path (``sources[0].file``) and
    ``problem`` one line naming the file and the feature."""

    def __init__(self, key: str, problem: str) -> None:
        self.key, self.problem = key, problem
        super().__init__(f"{key}: {problem}")


FORMATS = {
    # format: (default role, the keys it takes besides the common ones)
    "geojson": ("no_fly_zones", ("crs", "floor", "ceiling", "altitude_reference")),
    "ed269": ("no_fly_zones", ("zone_types",)),
    "ed318": ("no_fly_zones", ("zone_types",)),
    "osm": ("obstacles", ("default_height", "level_height")),
    "qgc": ("no_fly_zones", ()),
}
"""The formats, each with the default ``role`` of its volumes and its own keys."""

COMMON_KEYS = ("file", "format", "role", "invalid")

_OSM_SUFFIXES = (".pbf", ".osm", ".osm.gz", ".osm.bz2", ".o5m")


def load_source(spec: dict, key: str, *, base, origin, bounds, margin: float):
    """The volumes of one ``[[sources]]`` table and the warnings it gives: ``(volumes, notes)``.

    ``spec``: the table as TOML gave it; ``key``: ``sources[i]``; ``base``: the folder ``file``
    is relative to (None: the current one); ``origin``: the scenario's geodetic origin (or
    None); ``bounds``: the scenario's :class:`~swarmpath.scenario.Bounds`; every shape is
    cropped to the bounds widened by ``margin`` (D + C). Each volume's ``source`` is ``key``.
    """
    from swarmpath.airspace.sources.common import INVALID, ROLES, Collector, Source, SourceProblem

    if not isinstance(spec, dict):
        raise SourceError(key, "expected a table")
    if "file" not in spec:
        raise SourceError(f"{key}.file", "missing required key")
    file = spec["file"]
    if not isinstance(file, str) or not file.strip():
        raise SourceError(f"{key}.file", f"expected a file name (a string), got {file!r}")
    fmt = spec.get("format")
    if fmt is not None and fmt not in FORMATS:
        raise SourceError(f"{key}.format", f"must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if fmt is not None:
        _check_keys(spec, key, fmt)
    path = Path(base or ".") / file
    if not path.is_file():
        raise SourceError(f"{key}.file", f"{file}: no such file" if not path.exists() else f"{file}: not a file")
    document = None
    if fmt is None:
        fmt, document = detect_format(path, file, key)
        _check_keys(spec, key, fmt)
    role = spec.get("role", FORMATS[fmt][0])
    if role not in ROLES:
        raise SourceError(f"{key}.role", f"must be one of {', '.join(ROLES)}, got {role!r}")
    invalid = spec.get("invalid", "error")
    if invalid not in INVALID:
        raise SourceError(f"{key}.invalid", f"must be one of {', '.join(INVALID)}, got {invalid!r}")
    crs = _crs(spec, key) if fmt == "geojson" else "EPSG:4326"
    if fmt == "geojson" and "crs" not in spec and document is not None:
        crs = _legacy_crs(document, file, key) or crs
    if crs != "local" and origin is None:
        raise SourceError(f"{key}.file", f"{file}: longitude / latitude coordinates need the scenario's [origin] "
                          "table" + (" (or crs = \"local\" for ENU metres)" if fmt == "geojson" else ""))
    src = Source(spec=spec, key=key, path=path, label=file, format=fmt, kind=ROLES[role], origin=origin,
                 bounds=bounds, margin=float(margin), invalid=invalid, crs=crs)
    collector = Collector(src)
    module = _importer(fmt)
    try:
        if fmt in ("osm",):
            volumes = module.read(src, collector)
        else:
            if document is None:
                document = read_json(path, file, key)
            volumes = module.read(src, collector, document)
    except SourceProblem as exc:
        raise src.error(exc.where, exc.problem) from None
    return tuple(volumes), list(src.notes)


def _importer(fmt: str):
    import importlib

    return importlib.import_module(f"swarmpath.airspace.sources.{fmt}")


def _check_keys(spec: dict, key: str, fmt: str) -> None:
    allowed = set(COMMON_KEYS) | set(FORMATS[fmt][1])
    for k in spec:
        if k not in allowed:
            raise SourceError(f"{key}.{k}", f"unknown key for format {fmt!r} (allowed: {', '.join(sorted(allowed))})")
    checks = {
        "role": str, "format": str, "invalid": str, "crs": str, "altitude_reference": str,
        "zone_types": list, "floor": float, "ceiling": float, "default_height": float, "level_height": float,
    }
    for k, v in spec.items():
        want = checks.get(k)
        if want is str and not isinstance(v, str):
            raise SourceError(f"{key}.{k}", f"expected a string, got {_type(v)}")
        if want is list and not (isinstance(v, list) and v and all(isinstance(x, str) for x in v)):
            raise SourceError(f"{key}.{k}", "expected a non-empty list of strings")
        if want is float:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise SourceError(f"{key}.{k}", f"expected a number, got {_type(v)}")
            if not math.isfinite(v) or abs(v) > 1e7:
                raise SourceError(f"{key}.{k}", f"must be finite and within +-1e+07 m, got {v}")
            if k in ("default_height", "level_height") and not v > 0:
                raise SourceError(f"{key}.{k}", f"must be > 0, got {v:g}")
    if "floor" in spec and "ceiling" in spec and not spec["floor"] < spec["ceiling"]:
        raise SourceError(f"{key}.floor", f"must be below the ceiling ({spec['ceiling']:g}), got {spec['floor']:g}")
    if "altitude_reference" in spec:
        from swarmpath.airspace.volumes import REFERENCES

        if spec["altitude_reference"] not in REFERENCES:
            raise SourceError(f"{key}.altitude_reference",
                              f"must be one of {', '.join(REFERENCES)}, got {spec['altitude_reference']!r}")
    if "zone_types" in spec:
        from swarmpath.airspace.sources.geozones import zone_type_filter

        zone_type_filter(spec["zone_types"], f"{key}.zone_types")


def _crs(spec: dict, key: str) -> str:
    """The ``crs`` key: ``"local"``, or a CRS pyproj knows (``EPSG:4326``, the default, is
    longitude / latitude on WGS-84)."""
    crs = spec.get("crs", "EPSG:4326")
    if crs.strip().lower() == "local":
        return "local"
    return _pyproj_crs(crs, f"{key}.crs", None)


def _pyproj_crs(text: str, key: str, what) -> str:
    from pyproj import CRS
    from pyproj.exceptions import CRSError

    try:
        crs = CRS.from_user_input(text)
    except CRSError as exc:
        raise SourceError(key, f"{what + ': ' if what else ''}not a coordinate reference system pyproj knows: "
                          f"{text!r} ({str(exc).splitlines()[0]})") from None
    lonlat = text.upper().replace("::", ":").endswith(("CRS84", "EPSG:4326"))
    if lonlat or (crs.is_geographic and crs.to_epsg() == 4326):
        return "EPSG:4326"  # longitude, latitude on WGS-84 (GeoJSON's order, whatever the CRS's axis order)
    if crs.is_geocentric or crs.is_vertical:
        raise SourceError(key, f"{what + ': ' if what else ''}{text!r} has no horizontal coordinates")
    return text


def _legacy_crs(document, file: str, key: str):
    """The old GeoJSON ``crs`` member (``{"type": "name", "properties": {"name": ...}}``), if any."""
    member = document.get("crs") if isinstance(document, dict) else None
    if not isinstance(member, dict):
        return None
    name = (member.get("properties") or {}).get("name") if isinstance(member.get("properties"), dict) else None
    if not isinstance(name, str):
        return None
    return _pyproj_crs(name, f"{key}.file", f"{file}: crs member")


def read_json(path: Path, file: str, key: str):
    """The file's JSON document; a missing, unreadable or malformed file is a SourceError."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise SourceError(f"{key}.file", f"{file}: not a text file (not UTF-8): give format = \"osm\" "
                          "for OpenStreetMap data") from None
    except OSError as exc:
        raise SourceError(f"{key}.file", f"{file}: cannot read: {exc.strerror or exc}") from None
    try:
        return json.loads(text, parse_constant=_no_constant)
    except (json.JSONDecodeError, ValueError) as exc:
        raise SourceError(f"{key}.file", f"{file}: malformed JSON: {exc}") from None


def _no_constant(token):
    raise ValueError(f"non-standard constant {token}")


def detect_format(path: Path, file: str, key: str):
    """``(format, document)``: the format told from the file's content (and name), with the
    JSON document when it is JSON (read once)."""
    name = path.name.lower()
    try:
        with open(path, "rb") as fh:
            head = fh.read(512)
    except OSError as exc:
        raise SourceError(f"{key}.file", f"{file}: cannot read: {exc.strerror or exc}") from None
    stripped = head.lstrip(b"\xef\xbb\xbf \t\r\n")
    if b"OSMHeader" in head[:64] or name.endswith(_OSM_SUFFIXES):
        return "osm", None
    if stripped.startswith(b"<"):
        if b"<osm" in head:
            return "osm", None
        raise SourceError(f"{key}.file", f"{file}: an XML file that is not OpenStreetMap data (<osm>)")
    if not stripped.startswith((b"{", b"[")):
        raise SourceError(f"{key}.file", f"{file}: cannot tell the format (not JSON or OpenStreetMap data): "
                          f"give format = one of {', '.join(FORMATS)}")
    document = read_json(path, file, key)
    fmt = json_format(document)
    if fmt is None:
        raise SourceError(f"{key}.file", f"{file}: cannot tell the format of this JSON (not GeoJSON, ED-269, "
                          "ED-318 or a QGroundControl plan): give format = ...")
    return fmt, document


def json_format(doc) -> "str | None":
    """``ed269``, ``ed318``, ``qgc``, ``geojson`` or None, from a JSON document's members."""
    if not isinstance(doc, dict):
        return None
    if "UASZoneList" in doc:
        return "ed269"
    if doc.get("fileType") == "Plan" or "geoFence" in doc:
        return "qgc"
    features = doc.get("features")
    if isinstance(features, list):
        first = [f for f in features[:20] if isinstance(f, dict)]
        if first and all(isinstance(f.get("geometry"), list) and "restriction" in f for f in first):
            return "ed269"  # InterUSS's spelling of ED-269: features[] with geometry[] lists
        for f in first:
            geometry = f.get("geometry")
            props = f.get("properties")
            if isinstance(geometry, dict) and ("layer" in geometry or _layered_collection(geometry)):
                return "ed318"
            if isinstance(props, dict) and "zoneAuthority" in props:
                return "ed318"
    if doc.get("type") in ("FeatureCollection", "Feature", "Polygon", "MultiPolygon", "Point",
                           "GeometryCollection", "LineString", "MultiLineString", "MultiPoint"):
        return "geojson"
    return None


def _layered_collection(geometry: dict) -> bool:
    return geometry.get("type") == "GeometryCollection" and any(
        isinstance(g, dict) and "layer" in g for g in geometry.get("geometries") or [])


def _type(v) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "a list", dict: "a table"}.get(type(v), type(v).__name__)
