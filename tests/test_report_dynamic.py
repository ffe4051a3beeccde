"""The campaign page of dynamic runs, folders with both kinds, and reading the database read-only."""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import sqlite3
import subprocess
import sys

import numpy as np
import pytest

from report_fixtures import make_campaign, make_dynamic_campaign
from swarmpath.cli import main
from swarmpath.report import build_report
from swarmpath.report.data import read_campaign
from swarmpath.viz.html_dynamic import dynamic_scene, dynamic_summary_rows, representative_run


@pytest.fixture(scope="module")
def dynamic_folder(tmp_path_factory):
    """A dynamic campaign of 3 runs of ipsoboa-idwa (the last one failed) and of ipsoboa-dwa."""
    return make_dynamic_campaign(tmp_path_factory.mktemp("dyn") / "dynamic", failed=1)


@pytest.fixture
def dynamic_copy(dynamic_folder, tmp_path):
    folder, rows = dynamic_folder
    shutil.copytree(folder, tmp_path / "dynamic")
    return tmp_path / "dynamic", rows


def _plot(page: str, div: str) -> list:
    """The traces of one figure of a page, from the JSON plotly's to_html writes."""
    m = re.search(r'Plotly\.newPlot\(\s*"' + re.escape(div) + r'",\s*(\[.*?\]),\s*\{', page, re.S)
    assert m, f"no figure {div}"
    return json.loads(m.group(1))


def _table(page: str, header_start: str) -> list:
    """The body rows (cell texts) of the first table whose first header cell is ``header_start``."""
    m = re.search(r"<table[^>]*><thead><tr><th>" + re.escape(header_start) + r".*?</thead><tbody>(.*?)</tbody>",
                  page, re.S)
    assert m, f"no table starting with {header_start!r}"
    return [re.findall(r"<td>(.*?)</td>", tr) for tr in re.findall(r"<tr>(.*?)</tr>", m.group(1))]


# --------------------------------------------------------------------------- reading


def test_read_campaign_reads_the_dynamic_table(dynamic_folder):
    folder, rows = dynamic_folder
    c = read_campaign(folder)
    assert c.rows == [] and len(c.dynamic_rows) == 6 and set(c.scenarios) == {"tiny-dynamic"}
    assert sum(r["status"] == "failed" for r in c.dynamic_rows) == 1
    ok = {(r["algorithm"], r["run"]): r for r in c.dynamic_rows if r["status"] == "ok"}
    for r in rows:
        if r["status"] == "ok":
            got = ok[(r["algorithm"], r["run"])]
            assert got["flown_length"] == r["flown_length"] and got["idwa_differs"] == r["idwa_differs"]
            np.testing.assert_array_equal(got["paths"][0]["flown"], r["paths"][0]["flown"])


# --------------------------------------------------------------------------- the page


def test_summary_spread_by_hand():
    def run(k, length, ok=True, success=True, differs=None):
        return {"run": k, "status": "ok" if ok else "failed", "flown_length": length, "smoothness": 1.0,
                "min_clearance": None, "time_to_goal": 20.0 + k, "idwa_differs_fraction": differs,
                "all_success": success, "success": 1.0 if success else 0.5, "collisions": 0 if success else 1}

    runs = [run(0, 100.0, differs=0.1), run(1, 300.0, success=False, differs=0.3), run(2, 200.0, differs=0.2),
            run(3, None, ok=False)]
    row = dynamic_summary_rows(runs)
    # 4 runs, 1 failed; 2 of the 3 finished ones with every drone home; drones (1 + 0.5 + 1) / 3
    assert row[:5] == [4, 1, "2/3 (67 %)", pytest.approx(250.0 / 3), 1]
    # lengths 100, 200, 300: median 200, Q1 halfway between 100 and 200, Q3 halfway between 200 and 300
    assert row[5] == "200.00 [150.00, 250.00]"
    assert row[6] == "1.00 [1.00, 1.00]" and row[7] == "-"  # no clearance stored
    assert row[8] == "21.00 [20.50, 21.50]" and row[9] == "20.00 [15.00, 25.00]"  # the IDWA share in %
    # the representative run is the median length's (run 2), and the lower middle one for an even count
    for r in runs:
        r["paths"] = [{}]
    assert representative_run(runs)["run"] == 2
    assert representative_run(runs[:2])["run"] == 0


def test_dynamic_page_numbers_scene_and_boxes(dynamic_copy):
    folder, rows = dynamic_copy
    page = build_report(None, folder)
    assert page.count("plotly.js v") == 1 and not re.search(r'<script[^>]+src="(https?:)?//', page)
    ok = [r for r in rows if r["status"] == "ok"]
    idwa = sorted((r for r in ok if r["algorithm"] == "ipsoboa-idwa"), key=lambda r: (r["flown_length"], r["run"]))
    dwa = sorted((r for r in ok if r["algorithm"] == "ipsoboa-dwa"), key=lambda r: (r["flown_length"], r["run"]))
    # ipsoboa-idwa: 2 finished runs; lower middle of the two = the shorter; ipsoboa-dwa: 3 runs, the middle one
    rep = {"ipsoboa-idwa": idwa[0], "ipsoboa-dwa": dwa[1]}
    traces = _plot(page, "dynamic-3d-0")
    names = [t["name"] for t in traces]
    # tiny-dynamic: obstacle, band, start, goal = 4 scene traces, + the sphere at t = 0 and its track,
    # then per combination (the comparison's order: ipsoboa-idwa first) the flown and the global paths
    assert names[4:] == ["moving spheres (t = 0)", "moving spheres' tracks",
                         f"ipsoboa-idwa (run {rep['ipsoboa-idwa']['run']})",
                         f"ipsoboa-idwa global paths (run {rep['ipsoboa-idwa']['run']})",
                         f"ipsoboa-dwa (run {rep['ipsoboa-dwa']['run']})",
                         f"ipsoboa-dwa global paths (run {rep['ipsoboa-dwa']['run']})"]
    assert traces[7]["visible"] == "legendonly" and traces[6].get("visible", True) is True
    flown = np.array(rep["ipsoboa-idwa"]["paths"][0]["flown"])
    np.testing.assert_allclose(traces[6]["x"][:-1], flown[:, 0])  # one drone, then the None separator
    assert traces[6]["x"][-1] is None
    # box plots: every finished run a point, its value as stored
    box = _plot(page, "dynamic-box-0-flown_length")
    assert [b["name"] for b in box] == ["ipsoboa-idwa", "ipsoboa-dwa"]
    assert sorted(box[1]["y"]) == sorted(r["flown_length"] for r in dwa)
    differs = _plot(page, "dynamic-box-0-idwa_differs_fraction")
    assert [b["name"] for b in differs] == ["ipsoboa-idwa"]  # DWA has no count
    assert sorted(differs[0]["y"]) == pytest.approx(sorted(100 * r["idwa_differs_fraction"] for r in idwa))
    # summary table: runs, failed, success; the median length of DWA's three runs
    table = {r[0]: r for r in _table(page, "combination")}
    assert table["ipsoboa-idwa"][1:3] == ["3", "1"] and table["ipsoboa-dwa"][1:3] == ["3", "0"]
    k = sum(r["all_success"] for r in dwa)
    assert table["ipsoboa-dwa"][3] == f"{k}/3 ({100 * k / 3:.0f} %)"
    assert table["ipsoboa-dwa"][6].startswith(f"{dwa[1]['flown_length']:.2f} [")
    # the ablation: IDWA's two finished runs paired with DWA's runs of the same index
    paired = _table(page, "against ipsoboa-idwa")
    assert paired and all(r[0] == "ipsoboa-dwa" and r[1] == "2" for r in paired)
    from swarmpath.dynamic.bench import paired_tests

    assert [r[7] for r in paired] == [f"{t['p']:.3g}" for t in paired_tests(rows)]
    success = _plot(page, "dynamic-success-0")
    assert success[0]["text"] == [f"{sum(r['all_success'] for r in idwa)}/2 runs", f"{k}/3 runs"]


def test_a_folder_with_both_kinds_gives_one_page(dynamic_folder, tmp_path):
    """A static results folder with the dynamic campaign in dynamic/, and one database with both tables."""
    static, _ = make_campaign(tmp_path / "results", runs=2, algorithms=("pso",), failed=0)
    shutil.copytree(dynamic_folder[0], static / "dynamic")
    (static / "dynamic" / "dynamic_summary.md").write_text("# Dynamic\n\n| a | b |\n|---|---|\n| x | 7 |\n")
    page = build_report(None, static)
    assert 'id="campaign-3d-0"' in page and 'id="dynamic-3d-0"' in page
    assert "2 static runs from <code>runs.sqlite</code>" in page
    assert "6 dynamic runs from <code>dynamic/runs.sqlite</code>" in page
    assert "dynamic/ · tiny-dynamic (dynamic)</h2>" in page and "<td>x</td><td>7</td>" in page
    assert page.index('id="campaign-3d-0"') < page.index('id="dynamic-3d-0"')
    # the same runs in one runs.sqlite (tables runs and dynamic_runs side by side)
    both, _ = make_campaign(tmp_path / "both", runs=2, algorithms=("pso",), failed=0)
    make_dynamic_campaign(both, runs=1)
    c = read_campaign(both)
    assert len(c.rows) == 2 and len(c.dynamic_rows) == 2 and set(c.scenarios) == {"static-1", "tiny-dynamic"}
    page = build_report(None, both)
    assert "2 static runs and 2 dynamic runs from <code>runs.sqlite</code>" in page
    assert 'id="campaign-3d-0"' in page and 'id="dynamic-3d-0"' in page
    # a folder that only holds campaigns in subfolders
    holder = tmp_path / "holder"
    holder.mkdir()
    shutil.copytree(static, holder / "static")
    page = build_report(None, holder)
    assert "static/ · static-1</h2>" in page and "static/ · tiny-dynamic" not in page
    assert "dynamic/" not in page  # one level down only: static/dynamic/ is not read from here


def test_a_table_from_before_the_new_columns_is_shown(dynamic_copy):
    folder, _ = dynamic_copy
    con = sqlite3.connect(folder / "runs.sqlite")
    for col in ("idwa_differs", "idwa_differs_fraction", "paths"):
        con.execute(f"ALTER TABLE dynamic_runs DROP COLUMN {col}")
    con.commit()
    con.close()
    page = build_report(None, folder)
    assert "No flown paths stored for ipsoboa-idwa, ipsoboa-dwa" in page
    assert [t["name"] for t in _plot(page, "dynamic-3d-0")][-1] == "moving spheres' tracks"
    assert _plot(page, "dynamic-box-0-idwa_differs_fraction") == []


@pytest.mark.parametrize("sql, expected", [
    ("ALTER TABLE dynamic_runs DROP COLUMN flown_length;", "dynamic_runs.flown_length: missing column"),
    ("UPDATE dynamic_runs SET paths = '[{\"mission\": 0}]' WHERE status = 'ok';",
     "dynamic_runs[tiny-dynamic/ipsoboa-dwa/run 0].paths[0]: expected"),
    ("UPDATE dynamic_runs SET smoothness = NULL WHERE status = 'ok';",
     "dynamic_runs[tiny-dynamic/ipsoboa-dwa/run 0].smoothness: expected a finite number"),
    ("ALTER TABLE dynamic_runs RENAME TO other;", "table runs: missing (and no table dynamic_runs"),
])
def test_bad_dynamic_table_exit_2_one_line_no_file(dynamic_copy, tmp_path, capsys, sql, expected):
    folder, _ = dynamic_copy
    con = sqlite3.connect(folder / "runs.sqlite")
    con.executescript(sql)
    con.commit()
    con.close()
    out = tmp_path / "page.html"
    assert main(["report", str(folder), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0] and "runs.sqlite" in err[0], err
    assert not out.exists()


def test_bench_dynamic_html_writes_the_page(tmp_path, capsys):
    from helpers import TINY_DYNAMIC

    scen = tmp_path / "tiny.toml"
    scen.write_text(TINY_DYNAMIC)
    html = tmp_path / "dyn.html"
    assert main(["bench", "--dynamic", "--scenarios", str(scen), "--algorithms", "ipsoboa-idwa", "--runs", "1",
                 "-N", "6", "-T", "3", "-n", "3", "--workers", "1", "--out", str(tmp_path / "r"),
                 "--html", str(html)]) == 0
    page = html.read_text()
    assert 'id="dynamic-3d-0"' in page and "ipsoboa-idwa (run 0)" in page


# --------------------------------------------------------------------------- read-only


def _files(folder) -> dict:
    """Every file of the folder with a digest of its bytes; the -shm only by name: it is SQLite's
    shared-memory index of the WAL, which every reader of a WAL database updates (its read marks),
    not data."""
    return {p.name: None if p.name.endswith("-shm") else hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.iterdir())}


def test_report_leaves_a_closed_database_folder_as_it_was(dynamic_copy, tmp_path):
    folder, _ = dynamic_copy
    before = _files(folder)
    assert sorted(before) == ["runs.sqlite"]  # the campaign closed its database: no -wal, no -shm
    assert main(["report", str(folder), "-o", str(tmp_path / "page.html")]) == 0
    assert _files(folder) == before
    assert main(["report", str(folder / "runs.sqlite"), "-o", str(tmp_path / "page.html")]) == 0
    assert _files(folder) == before


_KILLED = """
import os, signal, sys
from swarmpath.bench.campaign import STATIC, make_tasks, run_campaign
from swarmpath.bench.storage import CampaignDB
from swarmpath.scenario import load_scenario

def progress(done, todo, failed):
    if done == 2:  # two rows committed: the campaign dies without closing its database
        os.kill(os.getpid(), signal.SIGKILL)

tasks = make_tasks({"static-1": load_scenario("static-1").to_toml()}, ["pso"], 3)
settings = {"runner": "static", "population": 6, "iterations": 3, "waypoints": 3, "seed": 0}
db = CampaignDB(sys.argv[1], STATIC.table)
run_campaign(db, STATIC, tasks, settings, 0, progress=progress)
"""


def test_report_reads_an_interrupted_campaign_from_its_wal_and_changes_nothing(tmp_path):
    folder = tmp_path / "results"
    folder.mkdir()
    proc = subprocess.run([sys.executable, "-c", _KILLED, str(folder / "runs.sqlite")], capture_output=True)
    assert proc.returncode == -9, proc.stderr
    before = _files(folder)
    assert sorted(before) == ["runs.sqlite", "runs.sqlite-shm", "runs.sqlite-wal"]
    # the two rows are in the WAL only: the main file alone has none
    alone = tmp_path / "alone.sqlite"
    shutil.copyfile(folder / "runs.sqlite", alone)
    con = sqlite3.connect(f"{alone.as_uri()}?immutable=1", uri=True)
    assert con.execute("SELECT name FROM sqlite_master WHERE name = 'runs'").fetchall() == []
    con.close()
    assert main(["report", str(folder), "-o", str(tmp_path / "page.html")]) == 0
    page = (tmp_path / "page.html").read_text()
    assert "2 static runs from <code>runs.sqlite</code>" in page
    assert _files(folder) == before
    # the same folder copied without its -shm (no writer can be attached then): read from a copy
    os.remove(folder / "runs.sqlite-shm")
    before = _files(folder)
    assert main(["report", str(folder), "-o", str(tmp_path / "page2.html")]) == 0
    assert "2 static runs from <code>runs.sqlite</code>" in (tmp_path / "page2.html").read_text()
    assert _files(folder) == before


def test_report_reads_a_campaign_while_it_runs(tmp_path):
    """A writer with its connection open (-wal and -shm in use): the reader sees its committed rows."""
    from swarmpath.bench.storage import CampaignDB

    folder, _ = make_campaign(tmp_path / "results", runs=2, algorithms=("pso",), failed=0)
    with CampaignDB(folder / "runs.sqlite") as db:
        db.conn.execute("UPDATE runs SET cost_total = 12345.5 WHERE run = 0")
        db.conn.commit()
        before = sorted(p.name for p in folder.iterdir())
        assert before == ["runs.sqlite", "runs.sqlite-shm", "runs.sqlite-wal"]
        page = build_report(None, folder)
        assert sorted(p.name for p in folder.iterdir()) == before
    assert "12345.500" in page
