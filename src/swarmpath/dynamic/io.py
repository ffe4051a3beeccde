"""The flight JSON (``swarmpath.flight/1``, docs/dynamic.md): write atomically, load with checks."""

from __future__ import annotations

from pathlib import Path

from swarmpath.errors import UserError
from swarmpath.io import read_json

__all__ = ["FLIGHT_FORMAT", "FlightFormatError", "write_flight", "load_flight"]

FLIGHT_FORMAT = "swarmpath.flight/1"

_TOP = ("scenario", "scenario_definition", "planner", "local", "heading_adapt", "seed", "params", "dt",
        "time_limit", "version", "drones", "moving_obstacles")
_DRONE = ("mission", "global_path", "trajectory", "status", "success", "collision", "flown_length",
          "smoothness", "min_clearance", "time_to_goal", "cycle_ms", "events")


class FlightFormatError(UserError, ValueError):
    """A JSON file is not a swarmpath flight; the message names the file and field."""


def write_flight(path: "str | Path", flight: dict) -> Path:
    """Write a flight dict as JSON (temporary file, then rename)."""
    from swarmpath.io import write_json

    return write_json(path, flight)


def load_flight(path: "str | Path") -> dict:
    """Read a flight JSON, check its format and fields, and return the dict."""
    path = Path(path)

    def fail(field: str, problem: str):
        raise FlightFormatError(f"{path}: {field}: {problem}" if field else f"{path}: {problem}")

    data = read_json(path, FlightFormatError)
    if not isinstance(data, dict) or data.get("format") != FLIGHT_FORMAT:
        fail("format", f"not a swarmpath flight (expected format {FLIGHT_FORMAT!r})")
    for key in _TOP:
        if key not in data:
            fail(key, "missing")
    if not isinstance(data["drones"], list) or not data["drones"]:
        fail("drones", "expected a non-empty list")
    for i, d in enumerate(data["drones"]):
        if not isinstance(d, dict):
            fail(f"drones[{i}]", "expected an object")
        for key in _DRONE:
            if key not in d:
                fail(f"drones[{i}].{key}", "missing")
        traj = d["trajectory"]
        if not isinstance(traj, dict) or any(k not in traj for k in ("t", "xyz", "psi", "gamma", "v")):
            fail(f"drones[{i}].trajectory", "expected an object with t, xyz, psi, gamma, v")
        if len(traj["t"]) != len(traj["xyz"]):
            fail(f"drones[{i}].trajectory", "t and xyz differ in length")
        if d["status"] not in ("success", "collision", "timeout"):
            fail(f"drones[{i}].status", f"expected success, collision or timeout, got {d['status']!r}")
    if not isinstance(data["moving_obstacles"], list):
        fail("moving_obstacles", "expected a list")
    return data
