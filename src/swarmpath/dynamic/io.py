"""The flight JSON (``swarmpath.flight/1``, docs/dynamic.md): write atomically, read with checks.

:func:`load_flight` / :func:`parse_flight` are the one reader of the format (``swarmpath
report`` uses them too): every field the format documents is checked, so a bad file stops
with one line naming the file and the field, and the dict comes back as the file has it
(lists, numbers, ``scenario`` the scenario's name).
"""

from __future__ import annotations

import math
from pathlib import Path

from swarmpath.errors import UserError
from swarmpath.io import read_json

__all__ = ["FLIGHT_FORMAT", "FlightFormatError", "write_flight", "load_flight", "parse_flight"]

FLIGHT_FORMAT = "swarmpath.flight/1"
STATUSES = ("success", "collision", "timeout")

_TOP = ("scenario", "scenario_definition", "planner", "local", "heading_adapt", "seed", "params", "dt",
        "time_limit", "version", "drones", "moving_obstacles")
_DRONE = ("mission", "global_path", "trajectory", "status", "success", "collision", "flown_length",
          "smoothness", "min_clearance", "time_to_goal", "cycle_ms", "events")
# ``idwa_differs`` came later: a flight written before it has none (read as null).


class FlightFormatError(UserError, ValueError):
    """A JSON file is not a swarmpath flight; the message names the file and field."""


def write_flight(path: "str | Path", flight: dict) -> Path:
    """Write a flight dict as JSON (temporary file, then rename)."""
    from swarmpath.io import write_json

    return write_json(path, flight)


def load_flight(path: "str | Path") -> dict:
    """Read a flight JSON, check its format and every field, and return the dict."""
    path = Path(path)
    return parse_flight(read_json(path, FlightFormatError), source=path)


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


class _Checker:
    def __init__(self, source) -> None:
        self.source = source

    def fail(self, field: str, problem: str):
        raise FlightFormatError(f"{self.source}: {field}: {problem}" if field else f"{self.source}: {problem}")

    def obj(self, value, field: str, keys=()) -> dict:
        if not isinstance(value, dict):
            self.fail(field, "expected an object")
        for k in keys:
            if k not in value:
                self.fail(f"{field}.{k}" if field else k, "missing")
        return value

    def number(self, value, field: str, null: bool = False) -> None:
        if value is None and null:
            return
        if not _is_number(value):
            self.fail(field, f"expected a finite number{' or null' if null else ''}, got {value!r}")

    def numbers(self, value, field: str) -> int:
        if not isinstance(value, list) or not all(_is_number(x) for x in value):
            self.fail(field, "expected a list of finite numbers")
        return len(value)

    def times(self, value, field: str) -> int:
        n = self.numbers(value, field)
        if n < 1:
            self.fail(field, "empty")
        if any(b < a for a, b in zip(value, value[1:])):
            self.fail(field, "times must not decrease")
        return n

    def points(self, value, field: str, minimum: int = 2) -> int:
        if (not isinstance(value, list) or len(value) < minimum
                or not all(isinstance(p, list) and len(p) == 3 and all(_is_number(c) for c in p) for p in value)):
            self.fail(field, f"expected a list of at least {minimum} finite [x, y, z]")
        return len(value)


def parse_flight(data, source="<flight>") -> dict:
    """Check a decoded flight (as :func:`load_flight`) and return it; errors name ``source`` and the field."""
    from swarmpath.scenario import parse_scenario

    c = _Checker(source)
    if not isinstance(data, dict) or data.get("format") != FLIGHT_FORMAT:
        c.fail("format", f"not a swarmpath flight (expected format {FLIGHT_FORMAT!r})")
    c.obj(data, "", _TOP)
    if not isinstance(data["scenario_definition"], str):
        c.fail("scenario_definition", "expected TOML text")
    parse_scenario(data["scenario_definition"], source=f"{source}: scenario_definition")
    c.number(data["dt"], "dt")
    if not data["dt"] > 0:
        c.fail("dt", f"expected a positive number, got {data['dt']!r}")
    drones = data["drones"]
    if not isinstance(drones, list) or not drones:
        c.fail("drones", "expected a non-empty list")
    for i, d in enumerate(drones):
        key = f"drones[{i}]"
        c.obj(d, key, _DRONE)
        c.points(d["global_path"], f"{key}.global_path")
        tr = c.obj(d["trajectory"], f"{key}.trajectory", ("t", "xyz", "psi", "gamma", "v"))
        n = c.times(tr["t"], f"{key}.trajectory.t")
        m = c.points(tr["xyz"], f"{key}.trajectory.xyz", minimum=1)
        if m != n:
            c.fail(f"{key}.trajectory.xyz", f"{m} points for {n} times")
        for k in ("psi", "gamma", "v"):
            if c.numbers(tr[k], f"{key}.trajectory.{k}") != n:
                c.fail(f"{key}.trajectory.{k}", f"{len(tr[k])} values for {n} times")
        if d["status"] not in STATUSES:
            c.fail(f"{key}.status", f"expected one of {', '.join(STATUSES)}, got {d['status']!r}")
        if d["success"] is not (d["status"] == "success"):
            c.fail(f"{key}.success", f"expected {str(d['status'] == 'success').lower()} for status {d['status']!r}")
        col = d["collision"]
        if col is not None and (not isinstance(col, dict) or not _is_number(col.get("time"))):
            c.fail(f"{key}.collision", "expected null or {\"with\": ..., \"time\": s}")
        for k, null in (("flown_length", False), ("smoothness", False), ("min_clearance", True),
                        ("time_to_goal", True)):
            c.number(d[k], f"{key}.{k}", null=null)
        cyc = c.obj(d["cycle_ms"], f"{key}.cycle_ms", ("median", "max"))
        for k in ("median", "max"):
            c.number(cyc[k], f"{key}.cycle_ms.{k}", null=True)
        if not isinstance(d["events"], list) or not all(isinstance(e, dict) and "kind" in e for e in d["events"]):
            c.fail(f"{key}.events", "expected a list of objects with a \"kind\"")
        differs = d.get("idwa_differs")
        if differs is not None:
            c.obj(differs, f"{key}.idwa_differs", ("cycles", "decisions", "fraction"))
            for k in ("cycles", "decisions"):
                if not isinstance(differs[k], int) or isinstance(differs[k], bool) or differs[k] < 0:
                    c.fail(f"{key}.idwa_differs.{k}", f"expected a count, got {differs[k]!r}")
            c.number(differs["fraction"], f"{key}.idwa_differs.fraction", null=True)

    moving = data["moving_obstacles"]
    if not isinstance(moving, list):
        c.fail("moving_obstacles", "expected a list")
    for i, mo in enumerate(moving):
        key = f"moving_obstacles[{i}]"
        c.obj(mo, key, ("radius", "t", "xyz"))
        if not _is_number(mo["radius"]) or not mo["radius"] > 0:
            c.fail(f"{key}.radius", f"expected a positive number, got {mo['radius']!r}")
        n = c.times(mo["t"], f"{key}.t")
        m = c.points(mo["xyz"], f"{key}.xyz", minimum=1)
        if m != n:
            c.fail(f"{key}.xyz", f"{m} points for {n} times")
    return data
