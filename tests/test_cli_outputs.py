"""Output locations, files written together, option spelling and exit statuses of every command.

An output location that cannot be written stops a command before any work (the work
functions are replaced by ones that fail the test if called): one line, exit status 2,
nothing written, an existing output intact. A command that writes several files writes all
or none. ``plan`` exits 3 when the best path is infeasible, ``fly`` when a drone fails.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys

import pytest

from swarmpath.cli import main
from swarmpath.errors import EXIT_BAD_INPUT, EXIT_INFEASIBLE, EXIT_INTERRUPTED

from helpers import TINY_DYNAMIC

TINY = ["-a", "pso", "-N", "6", "-T", "2", "-n", "3"]
HAS_PROC = os.path.isdir("/proc/self")


def snapshot(folder) -> dict:
    """Every file under ``folder`` with a digest of its content."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def plan_json(tmp_path_factory):
    folder = tmp_path_factory.mktemp("plan")
    assert main(["plan", "static-1", *TINY, "--no-figure", "--out", str(folder)]) in (0, EXIT_INFEASIBLE)
    return folder / "plan.json"


@pytest.fixture
def no_work(monkeypatch):
    """Replace the work of every command with a function that fails the test."""
    def boom(*args, **kwargs):
        raise AssertionError("the command started its work before checking its outputs")

    for target in ("swarmpath.planner.plan", "swarmpath.dynamic.simulate.simulate",
                   "swarmpath.bench.campaign.run_campaign", "swarmpath.export.export_plan",
                   "swarmpath.report.write_report"):
        monkeypatch.setattr(target, boom)


def _cases():
    f = "{tmp}/my.toml"  # an existing file
    proc = pytest.mark.skipif(not HAS_PROC, reason="needs Linux /proc")
    return [
        pytest.param(["plan", "static-3", "--out", f + "/sub"], f"--out {f}/sub: {f} is not a folder", id="plan-out-under-file"),
        pytest.param(["plan", "static-3", "--out", f], f"--out {f}: exists and is not a folder", id="plan-out-is-file"),
        pytest.param(["plan", "static-3", "--out", "/proc/forbidden"], "--out /proc/forbidden: cannot write in /proc",
                     id="plan-out-proc", marks=proc),
        pytest.param(["plan", "static-3", "--out", "{tmp}/out", "--html", "/proc/x.html"],
                     "--html /proc/x.html: cannot write in /proc", id="plan-html-proc", marks=proc),
        pytest.param(["plan", "static-3", "--out", "{tmp}/out", "--html", f + "/p.html"], f"--html {f}/p.html: ",
                     id="plan-html-under-file"),
        pytest.param(["plan", "static-3", "--out", "{tmp}/out", "--html", "{tmp}/out/plan.png"],
                     "--html {tmp}/out/plan.png: is also the plan figure", id="plan-html-is-the-figure"),
        pytest.param(["plan", "static-3", "--out", "{tmp}/taken"], "--out {tmp}/taken/plan.png: is a folder",
                     id="plan-out-holds-a-folder-named-like-an-output"),
        pytest.param(["fly", "dynamic-multi-target", "--out", f + "/sub"], f"--out {f}/sub: {f} is not a folder",
                     id="fly-out-under-file"),
        pytest.param(["fly", "dynamic-multi-target", "--out", "{tmp}/out", "--animate", f + "/a.gif"],
                     f"--animate {f}/a.gif: {f} is not a folder", id="fly-animate-under-file"),
        pytest.param(["fly", "dynamic-multi-target", "--out", "{tmp}/out", "--html", "/proc/x.html"],
                     "--html /proc/x.html: cannot write in /proc", id="fly-html-proc", marks=proc),
        pytest.param(["bench", "--runs", "1", "--out", f + "/sub"], f"--out {f}/sub: {f} is not a folder",
                     id="bench-out-under-file"),
        pytest.param(["bench", "--runs", "1", "--out", "/proc/results"], "--out /proc/results: cannot write in /proc",
                     id="bench-out-proc", marks=proc),
        pytest.param(["bench", "--runs", "1", "--out", "{tmp}/results", "--html", f + "/c.html"],
                     f"--html {f}/c.html: {f} is not a folder", id="bench-html-under-file"),
        pytest.param(["export", "{plan}", "-f", "qgc", "--origin", "0,0,0", "-o", "/proc/x.plan"],
                     "--output /proc/x.plan: cannot write in /proc", id="export-proc", marks=proc),
        pytest.param(["export", "{plan}", "-f", "qgc", "--origin", "0,0,0", "--output", f + "/x.plan"],
                     f"--output {f}/x.plan: {f} is not a folder", id="export-under-file"),
        pytest.param(["export", "{plan}", "-f", "csv", "--origin", "0,0,0", "-o", "{tmp}"],
                     "--output {tmp}: is a folder", id="export-to-a-folder"),
        pytest.param(["report", "{plan}", "-o", "/proc/x.html"], "--output /proc/x.html: cannot write in /proc",
                     id="report-proc", marks=proc),
        pytest.param(["report", "{plan}", "--output", f + "/x.html"], f"--output {f}/x.html: {f} is not a folder",
                     id="report-under-file"),
        pytest.param(["report", "{plan}", "-o", "{plan}"], "--output {plan}: would overwrite the input",
                     id="report-onto-its-input"),
        pytest.param(["scenarios", "show", "static-1", "-o", f + "/s.toml"], f"--output {f}/s.toml: {f} is not a folder",
                     id="scenarios-show-under-file"),
    ]


@pytest.mark.parametrize("argv, expected", _cases())
def test_unwritable_output_stops_before_work_in_one_line(argv, expected, tmp_path, plan_json, no_work, capsys):
    (tmp_path / "my.toml").write_text("name = 'mine'\n")
    out = tmp_path / "out"
    out.mkdir()
    (out / "plan.json").write_text("an earlier plan")  # must survive
    (tmp_path / "taken" / "plan.png").mkdir(parents=True)
    fill = {"tmp": str(tmp_path), "plan": str(plan_json)}
    argv = [a.format(**fill) for a in argv]
    before, plan_before = snapshot(tmp_path), plan_json.read_bytes()
    assert main(argv) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith(f"swarmpath {argv[0]}: error: ") and expected.format(**fill) in err
    assert snapshot(tmp_path) == before and plan_json.read_bytes() == plan_before


@pytest.mark.skipif(not HAS_PROC, reason="needs Linux /proc")
def test_issue_case_in_a_fresh_process(tmp_path):
    r = subprocess.run([sys.executable, "-m", "swarmpath.cli", "plan", "static-3", "--out", "/proc/forbidden"],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr == "swarmpath plan: error: --out /proc/forbidden: cannot write in /proc (No such file or directory)\n"


def test_plan_writes_all_files_or_none(tmp_path, monkeypatch):
    out = tmp_path / "out"
    assert main(["plan", "static-1", *TINY, "--out", str(out)]) in (0, EXIT_INFEASIBLE)
    before = snapshot(tmp_path)

    def broken_page(*args, **kwargs):  # the last output fails after the others were rendered
        from swarmpath.io import write_text

        write_text(tmp_path / "page.html", "<html>half")
        raise RuntimeError("the page failed")

    monkeypatch.setattr("swarmpath.report.write_report", broken_page)
    with pytest.raises(RuntimeError, match="the page failed"):
        main(["plan", "static-1", *TINY, "--seed", "5", "--out", str(out), "--html", str(tmp_path / "page.html"),
              "--export", "csv", "--origin", "0,0,0"])
    assert snapshot(tmp_path) == before  # the old plan.json and plan.png, no plan.csv, no temporaries


def test_ctrl_c_while_writing_leaves_the_old_outputs(tmp_path, monkeypatch, capsys):
    out = tmp_path / "new" / "out"

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("swarmpath.viz.plan.save_plan_figure", interrupted)
    assert main(["plan", "static-1", *TINY, "--out", str(out)]) == EXIT_INTERRUPTED
    assert list(tmp_path.iterdir()) == []  # plan.json was staged, then removed with the folders made for it


def test_fly_writes_every_file_once_at_the_end(tmp_path, capsys):
    scen = tmp_path / "tiny.toml"
    scen.write_text(TINY_DYNAMIC)
    out = tmp_path / "out"
    code = main(["fly", str(scen), *TINY, "--out", str(out), "--html", str(tmp_path / "f.html")])
    assert code in (0, EXIT_INFEASIBLE)
    printed = [line for line in capsys.readouterr().out.splitlines() if line.startswith("wrote ")]
    assert printed == [f"wrote {out / 'flight.json'}", f"wrote {out / 'flight.png'}", f"wrote {tmp_path / 'f.html'}"]
    assert sorted(snapshot(tmp_path)) == ["f.html", "out/flight.json", "out/flight.png", "tiny.toml"]


# --------------------------------------------------------------------------- option spelling


@pytest.mark.parametrize("command", [["plan", "static-1"], ["fly", "dynamic-multi-target"], ["bench"]])
@pytest.mark.parametrize("option", ["-o", "--output"])
def test_a_file_option_on_a_folder_command_says_which_to_use(command, option, tmp_path, no_work, capsys):
    with pytest.raises(SystemExit) as info:
        main([*command, option, str(tmp_path / "x")])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{option}: swarmpath {command[0]} writes into a folder: give it with --out DIR (-d)" in err
    assert list(tmp_path.iterdir()) == []


def test_scenarios_show_writes_the_copy_to_edit(tmp_path, capsys):
    from swarmpath.scenario import builtin_text

    assert main(["scenarios", "show", "static-3", "-o", str(tmp_path / "out" / "my.toml")]) == 0
    assert (tmp_path / "out" / "my.toml").read_text() == builtin_text("static-3")
    assert capsys.readouterr().out == f"wrote {tmp_path / 'out' / 'my.toml'}\n"
    assert main(["scenarios", "show", "static-9", "-o", str(tmp_path / "x.toml")]) == 2
    assert main(["scenarios", "-o", str(tmp_path / "x.toml")]) == 2
    assert "only `scenarios show NAME` writes a file" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_short_folder_option_is_d(tmp_path, capsys):
    assert main(["plan", "static-1", *TINY, "--no-figure", "-d", str(tmp_path / "o")]) in (0, EXIT_INFEASIBLE)
    assert (tmp_path / "o" / "plan.json").is_file()
    assert main(["report", str(tmp_path / "o" / "plan.json"), "--output", str(tmp_path / "p.html")]) == 0
    assert (tmp_path / "p.html").read_text().startswith("<!DOCTYPE html>")


# --------------------------------------------------------------------------- exit statuses


def test_infeasible_plan_exits_3_with_one_warning_line(tmp_path):
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "swarmpath.cli", "plan", "static-3", "-a", "pso", "-N", "6", "-T", "1",
                        "-n", "3", "--seed", "0", "--no-figure", "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    data = json.loads((out / "plan.json").read_text())
    assert data["feasible"] is False and data["violation"] > 0  # one iteration of 6 particles: not there yet
    assert r.returncode == EXIT_INFEASIBLE == 3
    assert r.stderr == (f"swarmpath plan: warning: no feasible path found (violation {data['violation']:.2f} m); "
                        f"wrote {out / 'plan.json'}\n")
    assert "feasible     no" in r.stdout


def test_feasible_plan_exits_0(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["plan", "static-1", "-a", "pso", "--seed", "2", "-T", "30", "--no-figure", "--out", str(out)]) == 0
    assert json.loads((out / "plan.json").read_text())["feasible"] is True
    assert capsys.readouterr().err == ""


def test_fly_exits_3_when_a_drone_does_not_arrive(tmp_path, capsys):
    # One second of flight at v_max = 15 m/s covers at most 15 m; the goal is
    # sqrt(240^2 + 220^2) = 325.6 m away (tolerance 10 m): the drone must time out.
    scen = tmp_path / "short.toml"
    scen.write_text(TINY_DYNAMIC + "[dynamics]\ntime_limit = 1\n")
    out = tmp_path / "out"
    assert main(["fly", str(scen), *TINY, "--no-figure", "--out", str(out)]) == EXIT_INFEASIBLE
    err = capsys.readouterr().err
    assert err == (f"swarmpath fly: warning: 1 of 1 drone did not reach the goal (1 timeout); "
                   f"wrote {out / 'flight.json'}\n")
    assert json.loads((out / "flight.json").read_text())["drones"][0]["status"] == "timeout"


def test_bench_page_shows_the_tables_written_beside_it(tmp_path, capsys):
    # The tables and the page are written together at the end: the page is built from the
    # tables staged in the same block, not from older ones (there are none here).
    out = tmp_path / "results"
    assert main(["bench", "--scenarios", "static-1", "--algorithms", "pso", "--runs", "1", "-N", "4", "-T", "2",
                 "-n", "2", "-j", "1", "--no-figures", "--out", str(out), "--html", str(tmp_path / "c.html")]) == 0
    page = (tmp_path / "c.html").read_text()
    assert "<h2>summary.md</h2>" in page and "<h2>stats.md</h2>" in page
    assert {"summary.md", "summary.csv", "stats.md", "runs.sqlite"} <= {p.name for p in out.iterdir()}
