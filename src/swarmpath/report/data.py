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
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from swarmpath.bench.storage import DB_NAME
from swarmpath.dynamic.io import FLIGHT_FORMAT
from swarmpath.errors import UserError
from swarmpath.io import pending, read_json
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
    """A campaign results folder: its rows, its scenarios and the tables it already holds.

    ``rows`` are the static runs (table ``runs``), ``dynamic_rows`` the dynamic ones (table
    ``dynamic_runs``); a folder may hold either or both. ``parts`` are the campaigns of its
    subfolders that have their own ``runs.sqlite`` (a static folder with ``dynamic/``
    inside), each a :class:`Campaign`; ``db`` is None when only the subfolders have one.
    """

    folder: Path
    db: "Path | None"
    rows: list[dict]
    scenarios: dict[str, Scenario]
    summary_md: "str | None" = None
    stats_md: "str | None" = None
    dynamic_rows: list[dict] = field(default_factory=list)
    dynamic_summary_md: "str | None" = None
    parts: list["Campaign"] = field(default_factory=list)

    def all(self) -> list["Campaign"]:
        """This folder's campaign (when it has a database), then its subfolders'."""
        return ([self] if self.db is not None else []) + self.parts

    @property
    def finished(self) -> int:
        """Rows with status 'ok', static and dynamic, in this folder and its subfolders."""
        return sum(r["status"] == "ok" for c in self.all() for r in c.rows + c.dynamic_rows)


TABLES = ("runs", "dynamic_runs")


def read_campaign(source: "str | Path") -> Campaign:
    """Read a results folder (or one ``runs.sqlite``): tables ``runs`` and ``dynamic_runs``, the
    scenarios, the Markdown tables beside the database, and the subfolders holding their own
    ``runs.sqlite`` (one level down). The database is opened read-only
    (:func:`swarmpath.bench.storage.read_only`): no file of the folder is created or changed.
    """
    source = Path(source)
    if source.is_dir():
        db = source / DB_NAME
        parts = [_read_db(sub / DB_NAME) for sub in sorted(p for p in source.iterdir() if p.is_dir())
                 if (sub / DB_NAME).is_file()]
        if not db.is_file():
            if not parts:
                _fail(source, DB_NAME, "missing: not a campaign results folder (nor holds one)")
            return Campaign(folder=source, db=None, rows=[], scenarios={}, parts=parts)
        campaign = _read_db(db)
        campaign.parts = parts
        return campaign
    if not source.is_file():
        _fail(source, "", "no such file or folder")
    return _read_db(source)


def _read_db(db: Path) -> Campaign:
    from swarmpath.bench.dynamic import DYNAMIC_TABLE
    from swarmpath.bench.storage import read_only

    folder = db.parent
    dynamic_columns = [c.name for c in DYNAMIC_TABLE.all_columns]
    dynamic_required = [c.name for c in DYNAMIC_TABLE.all_columns if not c.optional]
    with read_only(db) as con:
        try:
            tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        except sqlite3.DatabaseError as exc:
            _fail(db, "", f"not an SQLite database ({exc})")
        if not tables & set(TABLES):
            _fail(db, "table runs", "missing (and no table dynamic_runs: not a campaign database)")
        if "scenarios" not in tables:
            _fail(db, "table scenarios", "missing")
        raw_rows, raw_dynamic = [], []
        if "runs" in tables:
            columns = [r[1] for r in con.execute("PRAGMA table_info(runs)")]
            for col in RUN_COLUMNS:
                if col not in columns:
                    _fail(db, f"runs.{col}", "missing column")
            raw_rows = con.execute(f"SELECT {', '.join(RUN_COLUMNS)} FROM runs "
                                   "ORDER BY scenario, algorithm, settings_hash, run").fetchall()
        if "dynamic_runs" in tables:
            have = {r[1] for r in con.execute("PRAGMA table_info(dynamic_runs)")}
            for col in dynamic_required:
                if col not in have:
                    _fail(db, f"dynamic_runs.{col}", "missing column")
            present = [c for c in dynamic_columns if c in have]  # older tables lack the optional ones
            raw_dynamic = [dict(zip(present, r)) for r in con.execute(
                f"SELECT {', '.join(present)} FROM dynamic_runs ORDER BY scenario, algorithm, settings_hash, run")]
        scen_rows = con.execute("SELECT name, toml FROM scenarios ORDER BY name").fetchall()

    scenarios = {}
    for name, toml in scen_rows:
        if not isinstance(toml, str):
            _fail(db, f"scenarios[{name}].toml", "expected TOML text")
        scenarios[name] = parse_scenario(toml, source=f"{db}: scenarios[{name}].toml")

    rows = []
    for raw in raw_rows:
        row = dict(zip(RUN_COLUMNS, raw))
        where = f"runs[{row['scenario']}/{row['algorithm']}/run {row['run']}]"
        _decode_json(row, JSON_COLUMNS, db, where)
        _check_key(row, scenarios, db, where)
        if row["status"] == "ok":
            for col in ("cost_total", "path_length"):
                _finite(row[col], db, f"{where}.{col}")
            row["waypoints"] = _points(row["waypoints"], db, f"{where}.waypoints")
            curve = row["curve"]
            if not isinstance(curve, list) or not all(isinstance(c, (int, float)) for c in curve):
                _fail(db, f"{where}.curve", "expected a list of numbers")
            row["curve"] = np.asarray(curve, dtype=float)
            row["feasible"] = bool(row["feasible"])
        rows.append(row)

    dynamic_rows = []
    for raw in raw_dynamic:
        row = {c: raw.get(c) for c in dynamic_columns}
        where = f"dynamic_runs[{row['scenario']}/{row['algorithm']}/run {row['run']}]"
        _decode_json(row, DYNAMIC_TABLE.json_columns, db, where)
        _check_key(row, scenarios, db, where)
        if row["status"] == "ok":
            for col in ("flown_length", "smoothness", "success"):
                _finite(row[col], db, f"{where}.{col}")
            for col in ("min_clearance", "time_to_goal", "idwa_differs_fraction"):
                if row[col] is not None:
                    _finite(row[col], db, f"{where}.{col}")
            row["all_success"] = bool(row["all_success"])
            row["paths"] = _flown_paths(row["paths"], db, f"{where}.paths")
        dynamic_rows.append(row)

    def text(name):
        p = pending(folder / name)  # inside swarmpath.io.outputs(): the tables just written
        return p.read_text(encoding="utf-8") if p.is_file() else None

    return Campaign(folder=folder, db=db, rows=rows, scenarios=scenarios,
                    summary_md=text("summary.md"), stats_md=text("stats.md"),
                    dynamic_rows=dynamic_rows, dynamic_summary_md=text("dynamic_summary.md"))


def _decode_json(row: dict, columns, db, where: str) -> None:
    for col in columns:
        value = row.get(col)
        if value is None:
            continue
        try:
            row[col] = json.loads(value)
        except (TypeError, json.JSONDecodeError):
            _fail(db, f"{where}.{col}", "not valid JSON")


def _check_key(row: dict, scenarios: dict, db, where: str) -> None:
    if row["scenario"] not in scenarios:
        _fail(db, f"{where}.scenario", f"{row['scenario']!r} is not in table scenarios")
    if row["status"] not in ("ok", "failed"):
        _fail(db, f"{where}.status", f"expected 'ok' or 'failed', got {row['status']!r}")


def _finite(value, db, field_: str) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        _fail(db, field_, f"expected a finite number, got {value!r}")


def _flown_paths(value, db, field_: str):
    """The stored drones of a dynamic run (None in rows stored before the column existed)."""
    if value is None:
        return None
    if not isinstance(value, list) or not value:
        _fail(db, field_, "expected a list of drones")
    out = []
    for i, d in enumerate(value):
        if not isinstance(d, dict) or any(k not in d for k in ("mission", "status", "global_path", "flown")):
            _fail(db, f"{field_}[{i}]", "expected {\"mission\", \"status\", \"global_path\", \"flown\"}")
        out.append(dict(d, global_path=_points(d["global_path"], db, f"{field_}[{i}].global_path"),
                        flown=_points(d["flown"], db, f"{field_}[{i}].flown", minimum=1)))
    return out


def _points(value, source, field_: str, minimum: int = 2) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        _fail(source, field_, "expected a list of [x, y, z]")
    if a.ndim != 2 or a.shape[1] != 3 or a.shape[0] < minimum or not np.all(np.isfinite(a)):
        _fail(source, field_, f"expected a list of at least {minimum} finite [x, y, z]")
    return a
