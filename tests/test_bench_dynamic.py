"""`swarmpath bench --dynamic`: the dynamic runner in the campaign engine (paired ablations, resume)."""

import numpy as np
import pytest

from swarmpath.bench.campaign import run_key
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
    rows = read_runs(folder / "results", "dynamic_runs")
    assert sorted(r["algorithm"] for r in rows) == ["ipsoboa-dwa", "ipsoboa-idwa"]
    assert all(r["status"] == "ok" for r in rows)
    a, b = sorted(rows, key=lambda r: r["algorithm"])
    # the same global planner and run index give the same global paths whatever the local planner
    assert a["global_length"] == b["global_length"] and (a["local"], b["local"]) == ("dwa", "idwa")


def test_row_equals_a_direct_run_with_the_paired_seed(campaign):
    folder, _ = campaign
    row = [r for r in read_runs(folder / "results", "dynamic_runs") if r["algorithm"] == "ipsoboa-idwa"][0]
    ss = np.random.SeedSequence(7, spawn_key=run_key("tiny-dynamic", "ipsoboa", 0))
    direct = run_dynamic(parse_scenario(SCENARIO), "ipsoboa-idwa", ss,
                         {"population": 8, "iterations": 5, "waypoints": 4})
    for key in ("flown_length", "smoothness", "success", "collisions", "min_clearance", "global_length"):
        assert row[key] == pytest.approx(direct[key], rel=1e-12), key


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
