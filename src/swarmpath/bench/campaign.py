"""Benchmark campaigns: tasks, per-run seeding, runners and executors.

A campaign is a set of *tasks* ``(scenario, algorithm label, run index)``, one *runner*
that turns a task into a row (``runner.function(task, settings, seed_sequence) -> dict``)
and an *executor* that runs the tasks somewhere (in this process, a local process pool,
or a Dask cluster). Rows go to SQLite (:mod:`swarmpath.bench.storage`) as they finish.

Seeding: every run's Generator is ``default_rng(SeedSequence(root, spawn_key=key))`` with
``key`` from a SHA-256 of ``(scenario, algorithm, run)``. It depends on nothing else, so a
run's result (every field except its timings) is the same whichever executor computed it,
in whatever order, and whether or not the campaign was interrupted and resumed.

Plugging in another runner (e.g. a dynamic-simulation one): build a :class:`Runner` with
its own :class:`~swarmpath.bench.storage.TableSpec` (table name + result columns) and a
module-level function (picklable, so pool and Dask workers can import it), then
``register_runner(runner)``; :func:`run_campaign` does the rest. See ``docs/campaigns.md``.
"""

from __future__ import annotations

import datetime as _dt
import functools
import hashlib
import json
import os
import signal
import time
import traceback
from dataclasses import dataclass, field
from typing import Callable, Iterable, Iterator

import numpy as np

from swarmpath.bench.storage import RUNS_TABLE, CampaignDB, TableSpec

__all__ = [
    "Task",
    "Runner",
    "RUNNERS",
    "register_runner",
    "run_key",
    "seed_sequence",
    "settings_hash",
    "make_tasks",
    "execute_task",
    "SerialExecutor",
    "PoolExecutor",
    "DaskExecutor",
    "CampaignResult",
    "run_campaign",
    "static_runner",
]


@dataclass(frozen=True, order=True)
class Task:
    """One run of a campaign. ``scenario_toml`` travels with it so remote workers need no file."""

    scenario: str
    algorithm: str
    run: int
    scenario_toml: str = field(default="", compare=False, repr=False)

    @property
    def key(self) -> tuple[str, str, int]:
        return (self.scenario, self.algorithm, self.run)


@dataclass(frozen=True)
class Runner:
    """How a task becomes a row: ``function(task, settings, seed_sequence) -> dict``.

    The dict holds the runner's result columns (``table.columns``); the engine adds the key,
    seed, settings, status, error and ``finished_at``. ``function`` must be a module-level
    function (pickled by reference for process pools and Dask). ``report(folder, rows,
    scenarios, settings, figures=True) -> list[Path]`` optionally writes tables and figures
    after the campaign (``scenarios`` maps name -> Scenario).
    """

    name: str
    table: TableSpec
    function: Callable
    report: "Callable | None" = None


RUNNERS: dict[str, Runner] = {}


def register_runner(runner: Runner) -> Runner:
    RUNNERS[runner.name] = runner
    return runner


# ---------------------------------------------------------------------------- seeding


def run_key(scenario: str, algorithm: str, run: int) -> tuple[int, ...]:
    """A stable spawn key for a run: four 32-bit words of SHA-256(scenario, algorithm, run)."""
    digest = hashlib.sha256(f"{scenario}\x00{algorithm}\x00{int(run)}".encode()).digest()
    return tuple(int.from_bytes(digest[i : i + 4], "little") for i in range(0, 16, 4))


def seed_sequence(root: int, task: Task) -> np.random.SeedSequence:
    """The run's SeedSequence: root entropy plus the run's key as spawn key."""
    return np.random.SeedSequence(int(root), spawn_key=run_key(*task.key))


def seed_record(ss: np.random.SeedSequence) -> dict:
    """What the ``seed`` column stores: enough to rebuild the Generator."""
    return {"entropy": int(ss.entropy), "spawn_key": [int(k) for k in ss.spawn_key]}


def settings_hash(settings: dict) -> str:
    """First 16 hex digits of SHA-256 of the settings' canonical JSON."""
    text = json.dumps(settings, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def make_tasks(scenarios: dict[str, str], algorithms: Iterable[str], runs: int) -> list[Task]:
    """Every (scenario, algorithm, run) in a fixed order; ``scenarios`` maps name -> TOML."""
    algorithms = list(algorithms)
    return [
        Task(name, alg, r, toml)
        for name, toml in scenarios.items()
        for alg in algorithms
        for r in range(runs)
    ]


# ---------------------------------------------------------------------------- one run


def execute_task(runner: Runner, task: Task, settings: dict, root: int) -> dict:
    """Run one task and return its full row; an exception becomes a row with status 'failed'.

    This is what every executor calls, in whichever process or machine runs the task.
    """
    ss = seed_sequence(root, task)
    row = {
        "scenario": task.scenario,
        "algorithm": task.algorithm,
        "run": task.run,
        "seed": seed_record(ss),
        "settings_hash": settings_hash(settings),
        "settings": settings,
    }
    try:
        result = runner.function(task, settings, ss)
    except Exception as exc:  # a failed run is data, not the end of the campaign
        last = traceback.extract_tb(exc.__traceback__)[-1:] or [None]
        where = f" (at {last[0].filename.rsplit('/', 1)[-1]}:{last[0].lineno})" if last[0] else ""
        row.update(status="failed", error=f"{type(exc).__name__}: {exc}{where}")
    else:
        row.update(result)
        row.update(status="ok", error=None)
    row["finished_at"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    return row


# ---------------------------------------------------------------------------- static runner


@functools.lru_cache(maxsize=32)
def _scenario(toml: str):
    from swarmpath.scenario import parse_scenario

    return parse_scenario(toml, source="<campaign scenario>")


def static_runner(task: Task, settings: dict, ss: np.random.SeedSequence) -> dict:
    """Plan one path with ``task.algorithm`` on ``task``'s scenario (mission 0).

    ``settings``: population, iterations, waypoints; optional ``params`` ({algorithm:
    {name: value}}), ``frame`` ("absolute", the decision vector of docs/model.md §2.1.1, or
    "centred"), ``evaluations`` (the budget of ``auto``), ``encoding`` (docs/model.md §2.1.2)
    and ``warm_start`` (docs/model.md §8.3); the optional keys are absent at their defaults,
    so the settings hash of a campaign of the paper's protocol stays what it was.
    """
    from swarmpath.cost import PathCost
    from swarmpath.planner import make_solver, solve

    scenario = _scenario(task.scenario_toml)
    params = dict(settings.get("params", {}).get(task.algorithm, {}))
    evaluations = settings.get("evaluations") if task.algorithm == "auto" else None
    optimizer = make_solver(task.algorithm, settings["population"], settings["iterations"], evaluations, **params)
    cost = PathCost(scenario, waypoints=settings["waypoints"], mission=0)
    rng = np.random.default_rng(ss)
    frame = settings.get("frame", "absolute")
    if frame == "absolute":
        x, res = solve(cost, optimizer, rng, settings.get("encoding", "cartesian"),
                       bool(settings.get("warm_start", False)) and task.algorithm != "auto")
    elif frame == "centred":
        # Named reading (docs/reproduction.md): the optimizer sees coordinates measured from
        # the centre of the search box, so moves that contract toward 0 contract toward the
        # box centre instead of the corner (0, 0, z_min).
        centre = (cost.lb + cost.ub) / 2.0
        res = optimizer.minimize(lambda X: cost(np.clip(X + centre, cost.lb, cost.ub)),
                                 cost.lb - centre, cost.ub - centre, rng)
        x = np.clip(res.x + centre, cost.lb, cost.ub)
    else:
        raise ValueError(f"unknown decision frame {frame!r} (absolute or centred)")
    b = cost.breakdown(x)
    return {
        "cost_total": b.total,
        "cost_length": b.length,
        "cost_threat": b.threat,
        "cost_altitude": b.altitude,
        "cost_smoothness": b.smoothness,
        "path_length": b.length,
        "feasible": bool(b.feasible),
        "min_clearance": b.min_clearance,
        "evaluations": int(res.evaluations),
        "seconds": float(res.seconds),
        "curve": [float(v) for v in res.curve],
        "waypoints": cost.to_enu(cost.path(x)).tolist(),
    }


def _static_report(folder, rows, scenarios, settings, figures: bool = True):
    from swarmpath.bench.report import write_static_report

    return write_static_report(folder, rows, scenarios, settings, figures=figures)


STATIC = register_runner(Runner("static", RUNS_TABLE, static_runner, _static_report))


# ---------------------------------------------------------------------------- executors


def _ignore_sigint() -> None:
    # Ctrl-C reaches the whole process group; only the main process handles it. A forked
    # worker also inherits the main process's SIGTERM handler (bench turns SIGTERM into
    # KeyboardInterrupt), so ending a worker would print its traceback: SIGTERM ends a
    # worker silently instead.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


class SerialExecutor:
    """Runs the tasks one after another in this process."""

    description = "serial"

    def map_unordered(self, runner, tasks, settings, root) -> Iterator[dict]:
        for t in tasks:
            yield execute_task(runner, t, settings, root)

    def close(self, cancel: bool = False) -> None:
        pass


class PoolExecutor:
    """A local process pool (``concurrent.futures.ProcessPoolExecutor``)."""

    def __init__(self, workers: "int | None" = None) -> None:
        self.workers = workers or os.cpu_count() or 1
        self.description = f"local process pool, {self.workers} workers"
        self._pool = None

    def map_unordered(self, runner, tasks, settings, root) -> Iterator[dict]:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        self._pool = ProcessPoolExecutor(max_workers=self.workers, initializer=_ignore_sigint)
        futures = [self._pool.submit(execute_task, runner, t, settings, root) for t in tasks]
        for fut in as_completed(futures):
            yield fut.result()

    def close(self, cancel: bool = False) -> None:
        pool, self._pool = self._pool, None
        if pool is None:
            return
        if cancel:
            # Stop at once: end the workers (their runs are not stored), then drop the queued
            # runs. Ending them first: a worker still reading the task queue when the pool
            # closes it would fail on a cut-off message and print that.
            procs = list(getattr(pool, "_processes", {}).values())
            for p in procs:
                if p.is_alive():
                    p.terminate()
            for p in procs:
                p.join(timeout=5)
            pool.shutdown(wait=False, cancel_futures=True)
        else:
            pool.shutdown(wait=True)


class DaskExecutor:
    """A Dask distributed cluster: an existing scheduler address, or a LocalCluster of N workers.

    Every worker must have swarmpath (the same version) installed; tasks carry their
    scenario's TOML, so workers need no files.
    """

    def __init__(self, address: "str | None" = None, local_workers: "int | None" = None,
                 processes: bool = True, dashboard: "str | None" = ":8787") -> None:
        self.address = address
        self.local_workers = local_workers
        self.processes = processes
        self.dashboard = dashboard
        self._client = None
        self._cluster = None
        self._futures = []
        where = address if address else f"LocalCluster, {local_workers} workers"
        self.description = f"Dask ({where})"

    def start(self):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            from swarmpath.errors import UserError

            raise UserError("Dask executors need the 'distributed' package: pip install 'swarmpath[dask]'") from None
        if self.address:
            try:
                self._client = Client(self.address, timeout="20s")
            except (OSError, TimeoutError) as exc:
                from swarmpath.errors import UserError

                raise UserError(f"--scheduler {self.address}: cannot connect ({exc})") from None
        else:
            self._cluster = LocalCluster(n_workers=self.local_workers, threads_per_worker=1,
                                         processes=self.processes, dashboard_address=self.dashboard)
            self._client = Client(self._cluster)
        return self._client

    @property
    def dashboard_link(self) -> "str | None":
        return getattr(self._client, "dashboard_link", None) if self._client else None

    def map_unordered(self, runner, tasks, settings, root) -> Iterator[dict]:
        from distributed import as_completed

        client = self._client or self.start()
        self._futures = [
            client.submit(execute_task, runner, t, settings, root, pure=False) for t in tasks
        ]
        for fut in as_completed(self._futures):
            yield fut.result()

    def close(self, cancel: bool = False) -> None:
        if self._client is not None:
            if cancel and self._futures:
                try:
                    self._client.cancel(self._futures)
                except Exception:  # noqa: BLE001 - best effort while shutting down
                    pass
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None
        self._futures = []


# ---------------------------------------------------------------------------- the campaign


@dataclass
class CampaignResult:
    total: int  # tasks in the campaign
    skipped: int  # found in the database
    done: int  # computed now
    failed: int  # of those computed now
    interrupted: bool = False
    seconds: float = 0.0


def run_campaign(
    db: CampaignDB,
    runner: Runner,
    tasks: list[Task],
    settings: dict,
    root: int,
    executor=None,
    retry_failed: bool = False,
    progress: "Callable[[int, int, int], None] | None" = None,
) -> CampaignResult:
    """Run the tasks not yet stored under this settings hash, storing each row as it finishes.

    ``progress(done, todo, failed)`` is called after each stored row. A KeyboardInterrupt
    (Ctrl-C) cancels the runs in flight, keeps the stored rows and returns with
    ``result.interrupted`` set.
    """
    executor = executor or SerialExecutor()
    h = settings_hash(settings)
    for t in tasks:
        db.add_scenario(t.scenario, t.scenario_toml)
    have = db.finished(h, include_failed=not retry_failed)
    todo = [t for t in tasks if t.key not in have]
    result = CampaignResult(total=len(tasks), skipped=len(tasks) - len(todo), done=0, failed=0)
    start = time.perf_counter()
    if progress:
        progress(0, len(todo), 0)
    if not todo:
        return result
    try:
        for row in executor.map_unordered(runner, todo, settings, root):
            db.insert(row)
            result.done += 1
            result.failed += row["status"] != "ok"
            if progress:
                progress(result.done, len(todo), result.failed)
    except KeyboardInterrupt:
        result.interrupted = True
        # Ctrl-C can land anywhere between an insert and the counts, also between an insert
        # and its commit: commit what was inserted, then count what is stored
        db.commit()
        keys = {t.key for t in todo}
        stored = keys & db.finished(h)
        result.done = len(stored)
        result.failed = len(stored - db.finished(h, include_failed=False))
        executor.close(cancel=True)
    except BaseException:
        executor.close(cancel=True)
        raise
    else:
        executor.close()
    finally:
        result.seconds = time.perf_counter() - start
    return result
