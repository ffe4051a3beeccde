"""Readers for the three inputs of a report: plan JSON, flight JSON, campaign results folder.

They read the published formats directly (docs/plan-format.md, the flight format
``swarmpath.flight/1`` and the campaign's ``runs.sqlite``) and check every field a page
uses, so a bad input stops with one line naming the file and the field.
"""

from __future__ import annotations

import json
import math
import sqlite3
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from swarmpath.dynamic.io import FLIGHT_FORMAT
from swarmpath.errors import UserError
from swarmpath.io import pending, read_json
from swarmpath.scenario import Scenario, parse_scenario

__all__ = [
    "ReportInputError",
    "Campaign",
    "detect_kind",
    "read_campaign",
    "load_flight",
    "parse_flight",
    "RUN_COLUMNS",
    "FLIGHT_FORMAT",
]

PLAN_FORMAT = "swarmpath.plan/1"

# The columns of table `runs` (campaign contract); JSON-encoded ones are decoded on reading.
RUN_COLUMNS = (
    "scenario", "algorithm", "run", "seed", "settings_hash", "settings", "status", "error",
    "cost_total", "cost_length", "cost_threat", "cost_altitude", "cost_smoothness", "path_length",
    "feasible", "min_clearance", "evaluations", "seconds", "curve", "waypoints", "finished_at",
)
JSON_COLUMNS = ("seed", "settings", "curve", "waypoints")
STATUSES = ("success", "collision", "timeout")


class ReportInputError(UserError, ValueError):
    """An input of ``swarmpath report`` is unreadable or breaks its format (one line: file, field)."""


def _fail(source, field_: str, problem: str):
    raise ReportInputError(f"{source}: {field_}: {problem}" if field_ else f"{source}: {problem}")


# --------------------------------------------------------------------------- kind


def detect_kind(source: "str | Path") -> str:
    """``"plan"``, ``"flight"`` or ``"campaign"`` from the input itself.

    A folder (or a ``.sqlite`` / ``.db`` file) is a campaign; a JSON file is a plan or a
    flight according to its ``format`` field.
    """
    source = Path(source)
    if source.is_dir() or source.suffix in (".sqlite", ".db"):
        return "campaign"
    data = _read_json(source)
    fmt = data.get("format") if isinstance(data, dict) else None
    if fmt == PLAN_FORMAT:
        return "plan"
    if fmt == FLIGHT_FORMAT:
        return "flight"
    _fail(source, "format", f"expected {PLAN_FORMAT!r} or {FLIGHT_FORMAT!r} (or a campaign results folder), "
          f"got {fmt!r}")


def _read_json(path: Path):
    return read_json(path, ReportInputError)


# --------------------------------------------------------------------------- campaign


@dataclass
class Campaign:
    """A campaign results folder: its rows, its scenarios and the tables it already holds."""

    folder: Path
    db: Path
    rows: list[dict]
    scenarios: dict[str, Scenario]
    summary_md: "str | None" = None
    stats_md: "str | None" = None


def _campaign_db(source: Path) -> Path:
    if source.is_dir():
        db = source / "runs.sqlite"
        if not db.is_file():
            _fail(source, "runs.sqlite", "missing: not a campaign results folder")
        return db
    if not source.is_file():
        _fail(source, "", "no such file or folder")
    return source


def read_campaign(source: "str | Path") -> Campaign:
    """Read ``runs.sqlite`` (table ``runs`` and ``scenarios``) and the Markdown tables beside it."""
    source = Path(source)
    db = _campaign_db(source)
    folder = db.parent
    try:
        con = sqlite3.connect(f"file:{db.resolve()}?mode=ro", uri=True)
    except sqlite3.Error as exc:
        _fail(db, "", f"cannot open as SQLite ({exc})")
    try:
        try:
            tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        except sqlite3.DatabaseError as exc:
            _fail(db, "", f"not an SQLite database ({exc})")
        for table in ("runs", "scenarios"):
            if table not in tables:
                _fail(db, f"table {table}", "missing")
        columns = [r[1] for r in con.execute("PRAGMA table_info(runs)")]
        for col in RUN_COLUMNS:
            if col not in columns:
                _fail(db, f"runs.{col}", "missing column")
        cur = con.execute(f"SELECT {', '.join(RUN_COLUMNS)} FROM runs ORDER BY scenario, algorithm, settings_hash, run")
        raw_rows = cur.fetchall()
        scen_rows = con.execute("SELECT name, toml FROM scenarios ORDER BY name").fetchall()
    finally:
        con.close()

    scenarios = {}
    for name, toml in scen_rows:
        if not isinstance(toml, str):
            _fail(db, f"scenarios[{name}].toml", "expected TOML text")
        scenarios[name] = parse_scenario(toml, source=f"{db}: scenarios[{name}].toml")

    rows = []
    for raw in raw_rows:
        row = dict(zip(RUN_COLUMNS, raw))
        where = f"runs[{row['scenario']}/{row['algorithm']}/run {row['run']}]"
        for col in JSON_COLUMNS:
            value = row[col]
            if value is None:
                continue
            try:
                row[col] = json.loads(value)
            except (TypeError, json.JSONDecodeError):
                _fail(db, f"{where}.{col}", "not valid JSON")
        if row["scenario"] not in scenarios:
            _fail(db, f"{where}.scenario", f"{row['scenario']!r} is not in table scenarios")
        if row["status"] not in ("ok", "failed"):
            _fail(db, f"{where}.status", f"expected 'ok' or 'failed', got {row['status']!r}")
        if row["status"] == "ok":
            for col in ("cost_total", "path_length"):
                if not isinstance(row[col], (int, float)) or not math.isfinite(row[col]):
                    _fail(db, f"{where}.{col}", f"expected a finite number, got {row[col]!r}")
            row["waypoints"] = _points(row["waypoints"], db, f"{where}.waypoints")
            curve = row["curve"]
            if not isinstance(curve, list) or not all(isinstance(c, (int, float)) for c in curve):
                _fail(db, f"{where}.curve", "expected a list of numbers")
            row["curve"] = np.asarray(curve, dtype=float)
            row["feasible"] = bool(row["feasible"])
        rows.append(row)

    def text(name):
        p = pending(folder / name)  # inside swarmpath.io.outputs(): the tables just written
        return p.read_text(encoding="utf-8") if p.is_file() else None

    return Campaign(folder=folder, db=db, rows=rows, scenarios=scenarios,
                    summary_md=text("summary.md"), stats_md=text("stats.md"))


def _points(value, source, field_: str, minimum: int = 2) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        _fail(source, field_, "expected a list of [x, y, z]")
    if a.ndim != 2 or a.shape[1] != 3 or a.shape[0] < minimum or not np.all(np.isfinite(a)):
        _fail(source, field_, f"expected a list of at least {minimum} finite [x, y, z]")
    return a


# --------------------------------------------------------------------------- flight


def _numbers(value, source, field_: str) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        _fail(source, field_, "expected a list of numbers")
    if a.ndim != 1 or not np.all(np.isfinite(a)):
        _fail(source, field_, "expected a list of finite numbers")
    return a


def _times(value, source, field_: str) -> np.ndarray:
    t = _numbers(value, source, field_)
    if t.size < 1:
        _fail(source, field_, "empty")
    if np.any(np.diff(t) < 0):
        _fail(source, field_, "times must not decrease")
    return t


def load_flight(path: "str | Path") -> dict:
    """Read and check a flight JSON (``swarmpath.flight/1``).

    Returns the decoded dict with ``scenario`` replaced by the parsed
    :class:`~swarmpath.scenario.Scenario` (its name stays in ``scenario_name``) and the
    trajectories, global paths and sphere tracks as numpy arrays.
    """
    path = Path(path)
    return parse_flight(_read_json(path), source=path)


def parse_flight(data, source="<flight>") -> dict:
    """Check a decoded flight dict (as :func:`load_flight`); errors name ``source`` and the field."""
    path = source
    if not isinstance(data, dict) or data.get("format") != FLIGHT_FORMAT:
        _fail(path, "format", f"not a swarmpath flight (expected format {FLIGHT_FORMAT!r})")
    for key in ("scenario_definition", "drones", "moving_obstacles", "dt"):
        if key not in data:
            _fail(path, key, "missing")
    if not isinstance(data["scenario_definition"], str):
        _fail(path, "scenario_definition", "expected TOML text")
    scenario = parse_scenario(data["scenario_definition"], source=f"{path}: scenario_definition")
    out = dict(data)
    out["scenario_name"] = data.get("scenario", scenario.name)
    out["scenario"] = scenario

    drones = data["drones"]
    if not isinstance(drones, list) or not drones:
        _fail(path, "drones", "expected a non-empty list")
    out["drones"] = []
    for i, d in enumerate(drones):
        key = f"drones[{i}]"
        if not isinstance(d, dict):
            _fail(path, key, "expected an object")
        for k in ("global_path", "trajectory", "status"):
            if k not in d:
                _fail(path, f"{key}.{k}", "missing")
        dd = dict(d)
        dd["global_path"] = _points(d["global_path"], path, f"{key}.global_path")
        tr = d["trajectory"]
        if not isinstance(tr, dict):
            _fail(path, f"{key}.trajectory", "expected an object")
        for k in ("t", "xyz"):
            if k not in tr:
                _fail(path, f"{key}.trajectory.{k}", "missing")
        t = _times(tr["t"], path, f"{key}.trajectory.t")
        xyz = _points(tr["xyz"], path, f"{key}.trajectory.xyz", minimum=1)
        if xyz.shape[0] != t.size:
            _fail(path, f"{key}.trajectory.xyz", f"{xyz.shape[0]} points for {t.size} times")
        traj = {"t": t, "xyz": xyz}
        for k in ("psi", "gamma", "v"):
            if k in tr:
                traj[k] = _numbers(tr[k], path, f"{key}.trajectory.{k}")
                if traj[k].size != t.size:
                    _fail(path, f"{key}.trajectory.{k}", f"{traj[k].size} values for {t.size} times")
        dd["trajectory"] = traj
        if d["status"] not in STATUSES:
            _fail(path, f"{key}.status", f"expected one of {', '.join(STATUSES)}, got {d['status']!r}")
        col = d.get("collision")
        if col is not None:
            if not isinstance(col, dict) or not isinstance(col.get("time"), (int, float)):
                _fail(path, f"{key}.collision", "expected null or {\"with\": ..., \"time\": s}")
        dd.setdefault("mission", i)
        out["drones"].append(dd)

    moving = data["moving_obstacles"]
    if not isinstance(moving, list):
        _fail(path, "moving_obstacles", "expected a list")
    out["moving_obstacles"] = []
    for i, m in enumerate(moving):
        key = f"moving_obstacles[{i}]"
        if not isinstance(m, dict):
            _fail(path, key, "expected an object")
        for k in ("radius", "t", "xyz"):
            if k not in m:
                _fail(path, f"{key}.{k}", "missing")
        r = m["radius"]
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not r > 0:
            _fail(path, f"{key}.radius", f"expected a positive number, got {r!r}")
        t = _times(m["t"], path, f"{key}.t")
        xyz = _points(m["xyz"], path, f"{key}.xyz", minimum=1)
        if xyz.shape[0] != t.size:
            _fail(path, f"{key}.xyz", f"{xyz.shape[0]} points for {t.size} times")
        out["moving_obstacles"].append({"radius": float(r), "t": t, "xyz": xyz})
    return out
