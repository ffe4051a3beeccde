"""`swarmpath bench --dynamic`: the dynamic runner in the campaign engine (paired ablations, resume)."""

import numpy as np
import pytest

from swarmpath.bench.campaign import run_key
from swarmpath.bench.dynamic import DYNAMIC_TABLE
from swarmpath.bench.storage import read_runs
from swarmpath.cli import main
from swarmpath.dynamic.bench import run_dynamic
from swarmpath.scenario import parse_scenario

from helpers import TINY_DYNAMIC

SCENARIO = TINY_DYNAMIC

ARGS = ["--dynamic", "--algorithms", "ipsoboa-idwa,ipsoboa-dwa", "--runs", "1", "-N", "8", "-T", "5",
        "--waypoints", "4", "--workers", "1", "--seed", "7"]


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    folder = tmp_path_factory.mktemp("dyn")
    scen = folder / "tiny.toml"
    scen.write_text(SCENARIO)
    assert main(["bench", *ARGS, "--scenarios", str(scen), "--out", str(folder / "results")]) == 0
    return folder, scen


def test_rows_are_stored_and_ablations_share_global_paths(campaign):
    folder, _ = campaign
    rows = read_runs(folder / "results", DYNAMIC_TABLE)
    assert sorted(r["algorithm"] for r in rows) == ["ipsoboa-dwa", "ipsoboa-idwa"]
    assert all(r["status"] == "ok" for r in rows)
    a, b = sorted(rows, key=lambda r: r["algorithm"])
    # the same global planner and run index give the same global paths whatever the local planner
    assert a["global_length"] == b["global_length"] and (a["local"], b["local"]) == ("dwa", "idwa")


def test_row_equals_a_direct_run_with_the_paired_seed(campaign):
    folder, _ = campaign
    row = [r for r in read_runs(folder / "results", DYNAMIC_TABLE) if r["algorithm"] == "ipsoboa-idwa"][0]
    ss = np.random.SeedSequence(7, spawn_key=run_key("tiny-dynamic", "ipsoboa", 0))
    direct = run_dynamic(parse_scenario(SCENARIO), "ipsoboa-idwa", ss,
                         {"population": 8, "iterations": 5, "waypoints": 4})
    for key in ("flown_length", "smoothness", "success", "collisions", "min_clearance", "global_length",
                "idwa_differs", "idwa_differs_fraction"):
        assert row[key] == pytest.approx(direct[key], rel=1e-12), key
    assert row["paths"] == direct["paths"] and row["idwa_differs"] >= 0


def test_rows_keep_the_idwa_count_and_the_flown_paths(campaign):
    folder, _ = campaign
    rows = {r["algorithm"]: r for r in read_runs(folder / "results", DYNAMIC_TABLE)}
    assert rows["ipsoboa-dwa"]["idwa_differs"] is None and rows["ipsoboa-dwa"]["idwa_differs_fraction"] is None
    idwa = rows["ipsoboa-idwa"]
    assert 0 <= idwa["idwa_differs"] and 0.0 <= idwa["idwa_differs_fraction"] <= 1.0
    # the stored flown path is the trajectory every 0.5 s: its length is the flown length up to the
    # corners cut by resampling, and it ends where the drone's flight ended (within 10 m of the goal)
    (path,) = idwa["paths"]
    flown = np.array(path["flown"])
    length = float(np.sum(np.linalg.norm(np.diff(flown, axis=0), axis=1)))
    assert idwa["flown_length"] * 0.99 <= length <= idwa["flown_length"] + 1e-6
    goal = parse_scenario(SCENARIO).missions[0].goal
    # (stored to 0.01 m: up to 0.009 m further than the drone, which landed within the 10 m)
    assert path["status"] == "success" and np.linalg.norm(flown[-1] - goal) <= 10.0 + 0.01
    assert path["global_path"][0] == list(parse_scenario(SCENARIO).missions[0].start)


def test_table_written_and_rerun_resumes(campaign, capsys):
    folder, scen = campaign
    text = (folder / "results" / "dynamic_summary.md").read_text()
    assert "| ipsoboa-idwa | 1 |" in text and "ipsoboa-dwa (ablation)" in text
    capsys.readouterr()
    assert main(["bench", *ARGS, "--scenarios", str(scen), "--out", str(folder / "results")]) == 0
    assert "0 runs computed" in capsys.readouterr().err


@pytest.mark.parametrize("extra, expected", [
    (["--algorithms", "ipsoboa-xwa"], "unknown dynamic combination"),
    (["--decision-frame", "centred"], "only the static campaign"),
])
def test_bad_dynamic_options(extra, expected, tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["bench", "--dynamic", "--runs", "1", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0]
    assert not out.exists()


def test_a_database_from_before_the_new_columns_is_migrated_and_resumed(campaign, tmp_path, capsys):
    import shutil
    import sqlite3

    folder, scen = campaign
    old = tmp_path / "old"
    shutil.copytree(folder / "results", old)
    con = sqlite3.connect(old / "runs.sqlite")
    for col in ("idwa_differs", "idwa_differs_fraction", "paths"):  # the table as first released
        con.execute(f"ALTER TABLE dynamic_runs DROP COLUMN {col}")
    con.commit()
    con.close()
    capsys.readouterr()
    assert main(["bench", *ARGS, "--scenarios", str(scen), "--out", str(old)]) == 0
    assert "0 runs computed" in capsys.readouterr().err
    rows = read_runs(old, DYNAMIC_TABLE)
    assert len(rows) == 2 and all(r["idwa_differs"] is None and r["paths"] is None for r in rows)
    line = [l for l in (old / "dynamic_summary.md").read_text().splitlines() if l.startswith("| ipsoboa-idwa |")]
    assert line[0].endswith("| - |")  # no count stored for that run
