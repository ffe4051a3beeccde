"""`swarmpath bench` end to end: SIGKILL then resume equals an uninterrupted campaign; Ctrl-C is clean."""

import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from swarmpath.bench.campaign import STATIC, SerialExecutor, make_tasks, run_campaign
from swarmpath.bench.storage import CampaignDB, read_runs
from swarmpath.cli import main
from swarmpath.scenario import load_scenario

ARGS = ["--scenarios", "static-1,static-2", "--algorithms", "pso,boa,ipsoboa", "--runs", "4",
        "--population", "16", "--iterations", "60", "--waypoints", "6", "--seed", "5", "--no-figures"]
TOTAL = 2 * 3 * 4
TIMING = {"seconds", "finished_at"}


def start(out, *extra):
    return subprocess.Popen(
        [sys.executable, "-m", "swarmpath.cli", "bench", *ARGS, "--out", str(out), *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
        # A shell's background job starts with SIGINT ignored, and Python then keeps it ignored;
        # the campaign under test must see Ctrl-C as a user's terminal delivers it.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def stored(out) -> int:
    db = out / "runs.sqlite"
    if not db.exists():
        return 0
    try:
        conn = sqlite3.connect(db, timeout=5)
        try:
            return conn.execute("SELECT count(*) FROM runs").fetchone()[0]
        finally:
            conn.close()
    except sqlite3.OperationalError:  # table not created yet
        return 0


def wait_for_rows(proc, out, n, timeout=120):
    t0 = time.monotonic()
    while stored(out) < n:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < timeout, "no rows appeared"
        time.sleep(0.02)


def strip(rows):
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """The same campaign run in this process, serially, without interruption."""
    folder = tmp_path_factory.mktemp("whole")
    scen = {n: load_scenario(n).to_toml() for n in ("static-1", "static-2")}
    tasks = make_tasks(scen, ["pso", "boa", "ipsoboa"], 4)
    settings = {"runner": "static", "population": 16, "iterations": 60, "waypoints": 6, "seed": 5}
    with CampaignDB(folder / "runs.sqlite") as db:
        run_campaign(db, STATIC, tasks, settings, 5, executor=SerialExecutor())
    return strip(read_runs(folder))


def test_sigkill_then_resume_equals_uninterrupted(tmp_path, uninterrupted):
    out = tmp_path / "res"
    proc = start(out, "--workers", "2")
    wait_for_rows(proc, out, 3)
    os.killpg(proc.pid, signal.SIGKILL)  # main process and its workers, no chance to clean up
    proc.communicate()
    killed_at = stored(out)
    assert 3 <= killed_at < TOTAL, "the campaign finished before it could be killed"

    again = subprocess.run([sys.executable, "-m", "swarmpath.cli", "bench", *ARGS, "--out", str(out),
                            "--workers", "2"], capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert f"{killed_at} already in" in again.stderr
    assert f"{TOTAL - killed_at} runs computed" in again.stderr
    assert strip(read_runs(out)) == uninterrupted
    assert (out / "summary.md").exists() and (out / "stats.md").exists()


@pytest.mark.parametrize("workers", ["1", "2"])
def test_ctrl_c_stops_cleanly_and_says_how_to_resume(tmp_path, uninterrupted, workers):
    out = tmp_path / "res"
    proc = start(out, "--workers", workers)
    wait_for_rows(proc, out, 2)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    n = stored(out)
    assert 2 <= n < TOTAL
    assert f"interrupted; {n} of {TOTAL} runs are stored in {out / 'runs.sqlite'}" in stderr
    assert "Re-run the same command to resume" in stderr and "swarmpath bench --scenarios" in stderr
    assert not (out / "summary.md").exists()
    rows = strip(read_runs(out))
    assert rows == [r for r in uninterrupted if (r["scenario"], r["algorithm"], r["run"]) in
                    {(x["scenario"], x["algorithm"], x["run"]) for x in rows}]


def test_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "res"
    assert main(["bench", "--algorithms", "pso,nope", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown algorithm 'nope'" in err
    assert main(["bench", "--scenarios", str(tmp_path / "missing.toml"), "--out", str(out)]) == 2
    assert "missing.toml" in capsys.readouterr().err
    assert not out.exists()


def test_summaries_count_in_words(tmp_path, capsys):
    # one scenario, one algorithm, one run: "1 scenario x 1 algorithm x 1 run = 1 run"
    out = tmp_path / "res"
    assert main(["bench", "--scenarios", "static-1", "--algorithms", "pso", "--runs", "1", "-N", "6", "-T", "2",
                 "-n", "3", "--workers", "1", "--no-figures", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "campaign: 1 scenario x 1 algorithm x 1 run = 1 run, 0 already in" in err
    assert "] 1/1 run  elapsed" in err and "campaign finished: 1 run computed in" in err
    assert main(["bench", "--scenarios", "static-1,static-2", "--algorithms", "pso", "--runs", "2", "-N", "6",
                 "-T", "2", "-n", "3", "--workers", "1", "--no-figures", "--out", str(tmp_path / "two")]) == 0
    assert "campaign: 2 scenarios x 1 algorithm x 2 runs = 4 runs" in capsys.readouterr().err


def test_campaigns_md_lists_every_bench_option():
    # docs/campaigns.md's option table names every option `swarmpath bench --help` shows
    import argparse
    import re
    from pathlib import Path

    from swarmpath.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices["bench"]
    options = {s for a in sub._actions for s in a.option_strings
               if s.startswith("--") and s != "--help" and a.help != argparse.SUPPRESS}  # as --help shows them
    doc = (Path(__file__).resolve().parents[1] / "docs" / "campaigns.md").read_text(encoding="utf-8")
    table = doc[doc.index("## Options"):doc.index("## Reliability")]
    listed = set(re.findall(r"`(--[a-z-]+)", table))
    assert options - listed == set(), "options missing from docs/campaigns.md"
    assert listed - options == set(), "docs/campaigns.md lists options bench does not have"
