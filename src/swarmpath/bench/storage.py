"""SQLite storage of a campaign: one row per finished run, committed as it finishes.

Layout (the contract other parts of the project read, see ``docs/campaigns.md``):

* ``runs.sqlite`` in the results folder, in WAL mode;
* table ``scenarios(name TEXT PRIMARY KEY, toml TEXT)``: each scenario's full TOML, so a
  reader needs no other file;
* one table per runner (``runs`` for the static planner), with the common key and status
  columns, the runner's own result columns, and ``finished_at``; primary key
  ``(scenario, algorithm, run, settings_hash)``.

Only the campaign's main process writes; workers hand their rows back. Every row is
committed on its own, so a killed campaign loses at most the runs still in flight. Readers
(:func:`read_runs`, ``swarmpath report``) open the file through :func:`read_only`, which
leaves the folder's files as they were.
"""

from __future__ import annotations

import contextlib
import json
import shutil
import sqlite3
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Iterator

from swarmpath.errors import UserError

__all__ = [
    "DB_NAME",
    "Column",
    "TableSpec",
    "RUNS_TABLE",
    "CampaignDB",
    "db_path",
    "read_only",
    "read_runs",
    "read_scenarios",
]

DB_NAME = "runs.sqlite"


@dataclass(frozen=True)
class Column:
    """One result column: SQL type ``REAL``, ``INTEGER`` or ``TEXT``; ``json`` TEXT holds JSON."""

    name: str
    type: str
    json: bool = False
    timing: bool = False  # differs between executions of the same run (wall time)
    # Added to the table after databases with the table existed: the writer adds it to an older
    # table (its old rows hold NULL there) and readers tolerate its absence.
    optional: bool = False


KEY_COLUMNS = (
    Column("scenario", "TEXT"),
    Column("algorithm", "TEXT"),
    Column("run", "INTEGER"),
    Column("seed", "TEXT", json=True),
    Column("settings_hash", "TEXT"),
    Column("settings", "TEXT", json=True),
    Column("status", "TEXT"),
    Column("error", "TEXT"),
)
TAIL_COLUMNS = (Column("finished_at", "TEXT", timing=True),)


@dataclass(frozen=True)
class TableSpec:
    """A runner's table: its name and its result columns (between the key and ``finished_at``)."""

    name: str
    columns: tuple[Column, ...]

    @property
    def all_columns(self) -> tuple[Column, ...]:
        return KEY_COLUMNS + self.columns + TAIL_COLUMNS

    @property
    def json_columns(self) -> frozenset[str]:
        return frozenset(c.name for c in self.all_columns if c.json)

    @property
    def timing_columns(self) -> frozenset[str]:
        return frozenset(c.name for c in self.all_columns if c.timing)

    def create_sql(self) -> str:
        body = ", ".join(f"{c.name} {c.type}" for c in self.all_columns)
        return (
            f"CREATE TABLE IF NOT EXISTS {self.name} ({body}, "
            "PRIMARY KEY (scenario, algorithm, run, settings_hash))"
        )


RUNS_TABLE = TableSpec(
    "runs",
    (
        Column("cost_total", "REAL"),
        Column("cost_length", "REAL"),
        Column("cost_threat", "REAL"),
        Column("cost_altitude", "REAL"),
        Column("cost_smoothness", "REAL"),
        Column("path_length", "REAL"),
        Column("feasible", "INTEGER"),
        Column("min_clearance", "REAL"),
        Column("evaluations", "INTEGER"),
        Column("seconds", "REAL", timing=True),
        Column("curve", "TEXT", json=True),
        Column("waypoints", "TEXT", json=True),
    ),
)


def db_path(folder_or_db: "str | Path") -> Path:
    """``folder/runs.sqlite`` for a folder, the path itself for a file."""
    p = Path(folder_or_db)
    return p / DB_NAME if p.is_dir() or p.suffix == "" else p


def _encode(row: dict, table: TableSpec) -> list:
    values = []
    for c in table.all_columns:
        v = row.get(c.name)
        if c.json and v is not None:
            v = json.dumps(v, separators=(",", ":"))
        elif c.type == "INTEGER" and v is not None:
            v = int(v)
        elif c.type == "REAL" and v is not None:
            v = float(v)
        values.append(v)
    return values


def _decode(row: sqlite3.Row, json_columns: Iterable[str]) -> dict:
    d = dict(row)
    for name in json_columns:
        if d.get(name) is not None:
            d[name] = json.loads(d[name])
    return d


class CampaignDB:
    """The writer side: create tables, record scenarios, find finished keys, insert rows."""

    def __init__(self, path: "str | Path", table: TableSpec = RUNS_TABLE) -> None:
        self.path = Path(path)
        self.table = table
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self.conn = sqlite3.connect(self.path, timeout=30.0)
            self.conn.execute("PRAGMA journal_mode=WAL")
            self.conn.execute("PRAGMA synchronous=FULL")
            self.conn.execute("CREATE TABLE IF NOT EXISTS scenarios (name TEXT PRIMARY KEY, toml TEXT)")
            self.conn.execute(table.create_sql())
            self.conn.commit()
        except sqlite3.DatabaseError as exc:
            raise UserError(f"{self.path}: not a usable campaign database ({exc})") from None
        have = {r[1] for r in self.conn.execute(f"PRAGMA table_info({table.name})")}
        missing = [c for c in table.all_columns if c.name not in have]
        required = [c.name for c in missing if not c.optional]
        if required:
            raise UserError(f"{self.path}: table {table.name} lacks column {required[0]!r} (another format?)")
        for c in missing:  # a table written by an older version: add the newer columns (NULL in old rows)
            self.conn.execute(f"ALTER TABLE {table.name} ADD COLUMN {c.name} {c.type}")
        self.conn.commit()

    def commit(self) -> None:
        """Commit what is inserted and not yet committed (after an interrupted insert)."""
        self.conn.commit()

    def close(self) -> None:
        self.conn.close()

    def __enter__(self) -> "CampaignDB":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def add_scenario(self, name: str, toml: str) -> None:
        """Record a scenario; a different definition under a stored name is an error."""
        old = self.conn.execute("SELECT toml FROM scenarios WHERE name = ?", (name,)).fetchone()
        if old is None:
            self.conn.execute("INSERT INTO scenarios (name, toml) VALUES (?, ?)", (name, toml))
            self.conn.commit()
        elif old[0] != toml:
            raise UserError(
                f"{self.path}: scenarios[{name!r}]: the stored definition differs from the one given; "
                "rename the scenario or use another --out folder"
            )

    def finished(self, settings_hash: str, include_failed: bool = True) -> set[tuple[str, str, int]]:
        """Keys (scenario, algorithm, run) already stored under ``settings_hash``."""
        sql = f"SELECT scenario, algorithm, run FROM {self.table.name} WHERE settings_hash = ?"
        if not include_failed:
            sql += " AND status = 'ok'"
        return {(s, a, int(r)) for s, a, r in self.conn.execute(sql, (settings_hash,))}

    def insert(self, row: dict) -> None:
        """Write one row and commit it (a re-computed run replaces its old row)."""
        names = [c.name for c in self.table.all_columns]
        sql = (
            f"INSERT OR REPLACE INTO {self.table.name} ({', '.join(names)}) "
            f"VALUES ({', '.join('?' * len(names))})"
        )
        self.conn.execute(sql, _encode(row, self.table))
        self.conn.commit()


@contextlib.contextmanager
def read_only(path: "str | Path") -> Iterator[sqlite3.Connection]:
    """A connection that reads the database ``path`` and leaves its folder exactly as it was.

    SQLite's ``mode=ro`` still creates ``-wal`` and ``-shm`` files beside a WAL database (and
    cannot remove them afterwards), so the way in depends on what is there:

    * no ``-wal`` (a campaign that closed its database: everything is in the main file):
      ``immutable=1``, which reads the file alone and creates nothing;
    * ``-wal`` and ``-shm`` (a campaign running, or one that was killed): ``mode=ro``, which
      uses both as they are and so also sees the rows still in the WAL;
    * a ``-wal`` without its ``-shm``, or a rollback ``-journal`` (a copied or damaged folder):
      the files are copied to a temporary folder and read there, where SQLite may recover them.
    """
    path = Path(path)
    wal, shm, journal = (path.with_name(path.name + suffix) for suffix in ("-wal", "-shm", "-journal"))
    tmp = None
    try:
        if wal.exists() and shm.exists():
            conn = sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro", uri=True, timeout=30.0)
        elif wal.exists() or journal.exists():
            tmp = tempfile.TemporaryDirectory(prefix="swarmpath-db-")
            copy = Path(tmp.name) / path.name
            for src in (path, wal, journal):
                if src.exists():
                    shutil.copyfile(src, copy.with_name(src.name))
            conn = sqlite3.connect(copy, timeout=30.0)
        else:
            conn = sqlite3.connect(f"{path.resolve().as_uri()}?immutable=1", uri=True)
    except sqlite3.Error as exc:
        if tmp is not None:
            tmp.cleanup()
        raise UserError(f"{path}: cannot open as SQLite ({exc})") from None
    try:
        yield conn
    finally:
        conn.close()
        if tmp is not None:
            tmp.cleanup()


@contextlib.contextmanager
def _connect_existing(folder_or_db) -> Iterator[tuple[Path, sqlite3.Connection]]:
    path = db_path(folder_or_db)
    if not path.is_file():
        raise UserError(f"{path}: no such campaign database")
    with read_only(path) as conn:
        conn.row_factory = sqlite3.Row
        yield path, conn


def read_runs(folder_or_db: "str | Path", table: "TableSpec | str" = RUNS_TABLE,
              settings_hash: "str | None" = None) -> list[dict]:
    """Every row of ``table`` (all of them, or one settings hash), JSON columns decoded.

    Rows come ordered by scenario, algorithm, run. ``table`` is the runner's
    :class:`TableSpec` (its JSON columns are decoded), or a table name: then only the key
    columns ``seed`` and ``settings`` are decoded (pass the spec, e.g.
    ``swarmpath.bench.dynamic.DYNAMIC_TABLE``, for the others).
    """
    if isinstance(table, str):
        table = TableSpec(table, ())
    with _connect_existing(folder_or_db) as (path, conn):
        sql = f"SELECT * FROM {table.name}"
        args: tuple = ()
        if settings_hash is not None:
            sql += " WHERE settings_hash = ?"
            args = (settings_hash,)
        sql += " ORDER BY scenario, algorithm, run, settings_hash"
        try:
            rows = conn.execute(sql, args).fetchall()
        except sqlite3.DatabaseError as exc:
            raise UserError(f"{path}: cannot read table {table.name} ({exc})") from None
    return [_decode(r, table.json_columns) for r in rows]


def read_scenarios(folder_or_db: "str | Path") -> dict:
    """``{name: Scenario}`` from the ``scenarios`` table."""
    from swarmpath.scenario import parse_scenario

    with _connect_existing(folder_or_db) as (path, conn):
        try:
            rows = conn.execute("SELECT name, toml FROM scenarios ORDER BY name").fetchall()
        except sqlite3.DatabaseError as exc:
            raise UserError(f"{path}: cannot read table scenarios ({exc})") from None
    return {r["name"]: parse_scenario(r["toml"], source=f"{path}: scenarios[{r['name']!r}]") for r in rows}
