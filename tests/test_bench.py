"""Campaign engine: seeding, executors give identical rows, resume, failures, pluggable tables."""

import sqlite3

import numpy as np
import pytest

from swarmpath.bench.campaign import (
    DaskExecutor,
    PoolExecutor,
    Runner,
    SerialExecutor,
    STATIC,
    execute_task,
    make_tasks,
    run_campaign,
    run_key,
    settings_hash,
)
from swarmpath.bench.storage import Column, CampaignDB, TableSpec, read_runs, read_scenarios
from swarmpath.cost import PathCost
from swarmpath.errors import UserError
from swarmpath.optimizers import get_optimizer
from swarmpath.scenario import load_scenario

SETTINGS = {"runner": "static", "population": 8, "iterations": 5, "waypoints": 4, "seed": 7}
TIMING = {"seconds", "finished_at"}


def scenario_texts(*names):
    return {n: load_scenario(n).to_toml() for n in names}


def tiny_tasks():
    return make_tasks(scenario_texts("static-1", "static-3"), ["ipsoboa", "pso"], 2)


def campaign(tmp_path, name, executor, tasks=None, settings=SETTINGS):
    with CampaignDB(tmp_path / name / "runs.sqlite") as db:
        res = run_campaign(db, STATIC, tasks or tiny_tasks(), settings, settings["seed"], executor=executor)
    return res, read_runs(tmp_path / name)


def strip(rows):
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows]


def test_seed_column_rebuilds_the_run(tmp_path):
    """The stored seed alone reproduces the run: plan it again by hand from SeedSequence(entropy, spawn_key)."""
    _, rows = campaign(tmp_path, "a", SerialExecutor(), tiny_tasks()[:1])
    (row,) = rows
    assert row["status"] == "ok" and row["error"] is None
    assert row["seed"] == {"entropy": 7, "spawn_key": list(run_key("static-1", "ipsoboa", 0))}
    ss = np.random.SeedSequence(row["seed"]["entropy"], spawn_key=tuple(row["seed"]["spawn_key"]))
    cost = PathCost(load_scenario("static-1"), waypoints=4)
    res = get_optimizer("ipsoboa", population=8, iterations=5).minimize(cost, cost.lb, cost.ub,
                                                                         np.random.default_rng(ss))
    assert row["cost_total"] == res.cost
    assert row["curve"] == res.curve.tolist()
    assert row["waypoints"] == cost.path(res.x).tolist()
    assert row["evaluations"] == 2 * 8 + 8 * 5  # ipsoboa: 2N + N T
    assert row["settings"] == SETTINGS and row["settings_hash"] == settings_hash(SETTINGS)
    assert len(row["waypoints"]) == 6 and len(row["curve"]) == 6


def test_run_keys_differ_and_runs_differ():
    keys = {run_key(s, a, r) for s in ("static-1", "static-2") for a in ("pso", "boa") for r in range(5)}
    assert len(keys) == 20
    t = tiny_tasks()
    a, b = (execute_task(STATIC, x, SETTINGS, 7) for x in (t[0], t[1]))  # runs 0 and 1 of one pair
    assert (a["run"], b["run"]) == (0, 1) and a["cost_total"] != b["cost_total"]


def test_serial_pool_and_dask_give_identical_rows(tmp_path):
    tasks = tiny_tasks()
    _, serial = campaign(tmp_path, "serial", SerialExecutor(), tasks)
    _, reverse = campaign(tmp_path, "reverse", SerialExecutor(), tasks[::-1])
    _, pool = campaign(tmp_path, "pool", PoolExecutor(2), tasks)
    _, dask = campaign(tmp_path, "dask", DaskExecutor(local_workers=2, processes=False, dashboard=None), tasks)
    assert len(serial) == 8 and all(r["status"] == "ok" for r in serial)
    assert strip(reverse) == strip(serial)
    assert strip(pool) == strip(serial)
    assert strip(dask) == strip(serial)
    assert len({r["cost_total"] for r in serial}) == 8  # every run different


def test_resume_computes_only_missing_rows(tmp_path):
    tasks = tiny_tasks()
    with CampaignDB(tmp_path / "r" / "runs.sqlite") as db:
        first = run_campaign(db, STATIC, tasks[:3], SETTINGS, 7)
        again = run_campaign(db, STATIC, tasks, SETTINGS, 7)
        third = run_campaign(db, STATIC, tasks, SETTINGS, 7)
    assert (first.done, again.skipped, again.done, third.done, third.skipped) == (3, 3, 5, 0, 8)
    _, whole = campaign(tmp_path, "whole", SerialExecutor(), tasks)
    assert strip(read_runs(tmp_path / "r")) == strip(whole)


def test_settings_hash_keeps_protocols_apart(tmp_path):
    tasks = tiny_tasks()[:2]
    other = dict(SETTINGS, iterations=6)
    with CampaignDB(tmp_path / "runs.sqlite") as db:
        run_campaign(db, STATIC, tasks, SETTINGS, 7)
        res = run_campaign(db, STATIC, tasks, other, 7)
    assert res.done == 2 and settings_hash(other) != settings_hash(SETTINGS)
    rows = read_runs(tmp_path)
    assert len(rows) == 4
    assert sorted(len(r["curve"]) for r in rows) == [6, 6, 7, 7]
    assert len(read_runs(tmp_path, settings_hash=settings_hash(other))) == 2


def test_database_is_wal_and_stores_scenarios(tmp_path):
    tasks = tiny_tasks()
    campaign(tmp_path, "w", SerialExecutor(), [tasks[0], tasks[-1]])
    conn = sqlite3.connect(tmp_path / "w" / "runs.sqlite")
    assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    conn.close()
    sc = read_scenarios(tmp_path / "w")
    assert set(sc) == {"static-1", "static-3"}
    assert sc["static-3"] == load_scenario("static-3")


def test_changed_scenario_under_stored_name_is_refused(tmp_path):
    campaign(tmp_path, "c", SerialExecutor(), tiny_tasks()[:1])
    tasks = make_tasks({"static-1": load_scenario("static-2").replace(name="static-1").to_toml()}, ["pso"], 1)
    with CampaignDB(tmp_path / "c" / "runs.sqlite") as db, pytest.raises(UserError, match="static-1"):
        run_campaign(db, STATIC, tasks, SETTINGS, 7)


def raise_on_run_one(task, settings, ss):
    if task.run == 1:
        raise RuntimeError("boom in run 1")
    return {"value": float(np.random.default_rng(ss).random()), "metrics": {"run": task.run, "ok": True}}


TOY = Runner("toy", TableSpec("toy_runs", (Column("value", "REAL"), Column("metrics", "TEXT", json=True))),
             raise_on_run_one)


@pytest.mark.parametrize("executor", [SerialExecutor, lambda: PoolExecutor(2)], ids=["serial", "pool"])
def test_failed_run_is_recorded_and_campaign_goes_on_in_its_own_table(tmp_path, executor):
    tasks = make_tasks(scenario_texts("static-1"), ["a", "b"], 3)
    with CampaignDB(tmp_path / "runs.sqlite", TOY.table) as db:
        res = run_campaign(db, TOY, tasks, {"runner": "toy"}, 3, executor=executor())
    assert (res.done, res.failed) == (6, 2)
    rows = read_runs(tmp_path, TOY.table)
    failed = [r for r in rows if r["status"] == "failed"]
    assert [(r["algorithm"], r["run"]) for r in failed] == [("a", 1), ("b", 1)]
    assert all("RuntimeError: boom in run 1" in r["error"] and r["value"] is None for r in failed)
    ok = [r for r in rows if r["status"] == "ok"]
    assert all(r["metrics"] == {"run": r["run"], "ok": True} for r in ok)
    for r in ok:  # the value drawn in the worker, redrawn here from the stored seed
        ss = np.random.SeedSequence(3, spawn_key=run_key("static-1", r["algorithm"], r["run"]))
        assert r["value"] == np.random.default_rng(ss).random()
    # the static table was not created; resume skips failed rows unless asked
    conn = sqlite3.connect(tmp_path / "runs.sqlite")
    assert {n for (n,) in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")} == {
        "scenarios", "toy_runs"}
    conn.close()
    with CampaignDB(tmp_path / "runs.sqlite", TOY.table) as db:
        assert run_campaign(db, TOY, tasks, {"runner": "toy"}, 3).done == 0
        again = run_campaign(db, TOY, tasks, {"runner": "toy"}, 3, retry_failed=True)
    assert (again.done, again.failed) == (2, 2)
    assert len(read_runs(tmp_path, "toy_runs")) == 6


def test_read_runs_errors_name_the_file(tmp_path):
    with pytest.raises(UserError, match="no such campaign database"):
        read_runs(tmp_path / "nothing")
    bad = tmp_path / "bad.sqlite"
    bad.write_text("not a database")
    with pytest.raises(UserError, match="bad.sqlite"):
        CampaignDB(bad)


def test_centred_frame_is_a_separate_protocol_with_consistent_rows(tmp_path):
    tasks = tiny_tasks()
    centred = dict(SETTINGS, frame="centred")
    _, absolute = campaign(tmp_path, "abs", SerialExecutor(), tasks)
    _, rows = campaign(tmp_path, "cen", SerialExecutor(), tasks, settings=centred)
    assert settings_hash(centred) != settings_hash(SETTINGS)
    assert [r["cost_total"] for r in rows] != [r["cost_total"] for r in absolute]
    for r in rows:  # the stored path, re-costed from scratch, gives the stored cost
        sc = load_scenario(r["scenario"])
        b = PathCost(sc, waypoints=4).breakdown_of_path(np.asarray(r["waypoints"]))
        assert b.total == pytest.approx(r["cost_total"], rel=1e-12) and bool(b.feasible) == r["feasible"]
        w = np.asarray(r["waypoints"])
        assert (w[:, 2] >= 50).all() and (w[:, 2] <= 250).all()
        assert r["curve"][-1] == pytest.approx(r["cost_total"], rel=1e-12)


def test_storage_needs_nothing_from_the_campaign_engine(tmp_path):
    """The storage module stands alone (the engine imports it, not the other way round): reading a
    table by name imports nothing more and decodes the key columns only; its spec decodes the rest."""
    import subprocess
    import sys

    tasks = make_tasks(scenario_texts("static-1"), ["a"], 1)
    with CampaignDB(tmp_path / "runs.sqlite", TOY.table) as db:
        run_campaign(db, TOY, tasks, {"runner": "toy"}, 3)
    code = ("import sys; from swarmpath.bench.storage import read_runs; "
            f"(row,) = read_runs({str(tmp_path)!r}, 'toy_runs'); "
            "print(sorted(m for m in sys.modules if m.startswith('swarmpath.bench')), "
            "type(row['settings']).__name__, type(row['metrics']).__name__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "['swarmpath.bench', 'swarmpath.bench.storage'] dict str"
    assert read_runs(tmp_path, TOY.table)[0]["metrics"] == {"run": 0, "ok": True}
