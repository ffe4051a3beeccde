"""What the two geozone formats share (EUROCAE ED-269 and ED-318): zone types, vertical
limits and their references, units, names.

Vertical references: ``AGL`` (above the ground) -> the volume's reference ``"ground"``;
``AMSL`` -> ``"origin"``, the limit minus ``origin.alt`` (the scenario's ``origin.alt`` is read
as metres above mean sea level); ``WGS84`` (height above the WGS-84 ellipsoid) -> read as AMSL
with a note: the geoid undulation (the ellipsoid's height above mean sea level, about 20 to
50 m in Europe) is not applied, as that needs a geoid model that is not shipped. A limit of
``null`` is unbounded. Feet are 0.3048 m.
"""

from __future__ import annotations

import math

from swarmpath.airspace.sources.common import FEET, SourceProblem, Vertical, number

ZONE_TYPES = ("PROHIBITED", "REQ_AUTHORISATION", "CONDITIONAL", "NO_RESTRICTION", "USPACE")
"""The zone types (ED-269's ``restriction``, ED-318's ``type``), ED-269's spelling."""

DEFAULT_ZONE_TYPES = ("PROHIBITED", "REQ_AUTHORISATION")
"""The zones that count by default: those a drone may not enter, or not without a permit."""

REFERENCES = {"AGL": "ground", "AMSL": "origin", "WGS84": "origin"}


def canonical_zone_type(value: str) -> str:
    """``REQ_AUTHORIZATION`` (ED-318) and ``REQ_AUTHORISATION`` (ED-269) alike, upper case."""
    return value.strip().upper().replace("AUTHORIZATION", "AUTHORISATION")


def zone_type_filter(values, key: str) -> frozenset:
    """The ``zone_types`` key as a set of canonical names; an unknown name is an error."""
    from swarmpath.airspace.sources import SourceError

    out = set()
    for i, v in enumerate(values):
        c = canonical_zone_type(v)
        if c not in ZONE_TYPES:
            raise SourceError(f"{key}[{i}]", f"unknown zone type {v!r} (known: {', '.join(ZONE_TYPES)}; "
                              "REQ_AUTHORIZATION is accepted too)")
        out.add(c)
    return frozenset(out)


def wanted_types(spec: dict, key: str) -> frozenset:
    return zone_type_filter(spec.get("zone_types", DEFAULT_ZONE_TYPES), f"{key}.zone_types")


def unit(value, where: str, what: str) -> float:
    """Metres per unit of ``M`` / ``FT`` (any case)."""
    u = value.strip().upper() if isinstance(value, str) else value
    if u == "M":
        return 1.0
    if u == "FT":
        return FEET
    raise SourceProblem(where, f"{what} must be M or FT (m or ft), got {value!r}")


def limits(lower, lower_ref, upper, upper_ref, scale: float, origin, where: str) -> tuple[Vertical, set]:
    """A zone's vertical extent from its limits, references and unit; and the notes it needs
    (``"wgs84"``: ellipsoidal heights read as AMSL; ``"mixed"``: an AGL and an AMSL limit).

    ``lower``/``upper``: numbers, numeric strings or None (unbounded); ``scale``: metres per
    unit."""
    tags = set()
    values, refs = [], []
    for value, ref, what, unbounded in ((lower, lower_ref, "lower limit", -math.inf),
                                        (upper, upper_ref, "upper limit", math.inf)):
        if value is None:
            values.append(unbounded)
            refs.append(None)
            continue
        v = number(value, where, what) * scale
        name = ref.strip().upper() if isinstance(ref, str) else ref
        if name not in REFERENCES:
            raise SourceProblem(where, f"the {what}'s vertical reference must be AGL, AMSL or WGS84, got {ref!r}")
        if name == "WGS84":
            tags.add("wgs84")
        reference = REFERENCES[name]
        if reference == "origin":
            v -= origin.alt
        values.append(v)
        refs.append(reference)
    known = {r for r in refs if r is not None}
    if len(known) == 2:  # the AGL limit read above the origin's altitude (the ground at origin.alt)
        tags.add("mixed")
        reference = "origin"
    else:
        reference = known.pop() if known else None
    return Vertical(values[0], values[1], reference), tags


def english(texts) -> str:
    """ED-318's ``[{text, lang}, ...]``: the English text, else the first; a string as it is."""
    if isinstance(texts, str):
        return texts
    if not isinstance(texts, list):
        return ""
    items = [t for t in texts if isinstance(t, dict) and isinstance(t.get("text"), str)]
    for t in items:
        if str(t.get("lang", "")).lower().startswith("en"):
            return t["text"]
    return items[0]["text"] if items else ""


def limit_notes(src, tagged: dict) -> None:
    """One note per kind of approximation, naming the zones kept that needed it."""
    if tagged.get("wgs84"):
        src.note(f"{len(tagged['wgs84'])} zone(s) of {src.label} give limits as WGS-84 ellipsoidal heights, read "
                 f"as AMSL: the geoid undulation is not applied ({_names(tagged['wgs84'])})")
    if tagged.get("mixed"):
        src.note(f"{len(tagged['mixed'])} zone(s) of {src.label} mix an AGL and an AMSL limit: the AGL limit is "
                 f"read as a height above the origin's altitude ({_names(tagged['mixed'])})")


def _names(items) -> str:
    items = list(dict.fromkeys(items))
    return ", ".join(items[:5]) + (f" and {len(items) - 5} more" if len(items) > 5 else "")
