"""The report's inputs: which kind an input is, and the campaign results folder's reader.

A campaign is read here from its ``runs.sqlite`` (every field a page uses is checked, so a
bad input stops with one line naming the file and the field). Plans and flights have one
reader each, next to their writers: :func:`swarmpath.planner.load_plan` and
:func:`swarmpath.dynamic.io.load_flight`.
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
from swarmpath.io import read_json
from swarmpath.scenario import Scenario, parse_scenario

__all__ = [
    "ReportInputError",
    "Campaign",
    "detect_kind",
    "read_campaign",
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
        p = folder / name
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
