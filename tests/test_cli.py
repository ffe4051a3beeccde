"""The CLI: the demo command, --help everywhere, and one-line errors with exit status 2."""

import json
import subprocess
import sys

import pytest

from swarmpath.cli import COMMANDS, main


def run_cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "swarmpath.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=300
    )


def test_plan_writes_json_and_png_and_prints_summary(tmp_path):
    out = tmp_path / "out"
    r = run_cli("plan", "static-1", "--algorithm", "pso", "--seed", "2", "--iterations", "20", "--out", str(out))
    assert r.returncode == 0, r.stderr
    for word in ("cost", "length", "threat", "altitude", "smoothness", "feasible", "evaluations", "optimizer"):
        assert word in r.stdout
    data = json.loads((out / "plan.json").read_text())
    assert data["algorithm"] == "pso" and data["seed"] == 2 and data["params"]["iterations"] == 20
    png = (out / "plan.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000
    assert sorted(p.name for p in out.iterdir()) == ["plan.json", "plan.png"]  # no temporary files left


@pytest.mark.parametrize("command", COMMANDS)
def test_help_on_every_command(command, capsys):
    with pytest.raises(SystemExit) as info:
        main([command, "--help"])
    assert info.value.code == 0
    assert "usage: swarmpath " + command in capsys.readouterr().out


def test_scenarios_list_and_show(capsys):
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    assert "static-3" in out and "dynamic-multi-target" in out
    assert main(["scenarios", "show", "static-1"]) == 0
    import tomllib

    assert len(tomllib.loads(capsys.readouterr().out)["obstacles"]) == 3


BAD = {
    "malformed": ("name = [\n", "malformed TOML"),
    "unknown_key": ('[bounds]\nx=[0,1]\ny=[0,1]\nz=[0,1]\nwings = 2\n[[missions]]\nstart=[0,0,0]\ngoal=[1,1,1]\n',
                    "wings: unknown key"),
    "negative_radius": (
        '[bounds]\nx=[0,100]\ny=[0,100]\nz=[0,100]\n[[missions]]\nstart=[0,0,50]\ngoal=[100,100,50]\n'
        '[[obstacles]]\ncenter=[50,50]\nradius=-1\nheight=5\n', "obstacles[0].radius: must be > 0"),
    "start_inside": (
        '[bounds]\nx=[0,100]\ny=[0,100]\nz=[0,100]\n[[missions]]\nstart=[50,52,50]\ngoal=[100,100,50]\n'
        '[[obstacles]]\ncenter=[50,50]\nradius=10\nheight=80\n', "missions[0].start: inside obstacles[0]"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scenario_exit_2_one_line_no_output(case, tmp_path):
    text, expected = BAD[case]
    f = tmp_path / "bad.toml"
    f.write_text(text)
    out = tmp_path / "out"
    r = run_cli("plan", str(f), "--out", str(out))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr
    assert str(f) in lines[0] and expected in lines[0]
    assert not out.exists()


@pytest.mark.parametrize(
    "args, expected",
    [
        (["--algorithm", "gwo"], "unknown algorithm 'gwo'"),
        (["--population", "0"], "population"),
        (["--population", "-4"], "population"),
        (["--iterations", "0"], "iterations"),
        (["--waypoints", "0"], "waypoints"),
        (["--seed", "abc"], "--seed"),
    ],
)
def test_bad_options_exit_2_one_line_no_output(args, expected, tmp_path, capsys):
    out = tmp_path / "out"
    code = None
    try:
        code = main(["plan", "static-1", "--out", str(out), *args])
    except SystemExit as exc:  # argparse type errors
        code = exc.code
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and expected in err[0]
    assert not out.exists()


def test_existing_output_survives_a_failed_run(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["plan", "static-1", "-a", "pso", "-T", "5", "--out", str(out), "--no-figure"]) == 0
    before = (out / "plan.json").read_text()
    assert main(["plan", "static-1", "-a", "nope", "--out", str(out)]) == 2
    assert (out / "plan.json").read_text() == before


def test_unknown_builtin_scenario(capsys):
    assert main(["plan", "static-7"]) == 2
    assert "not a built-in scenario" in capsys.readouterr().err


def test_a_closed_pipe_ends_the_command_without_a_traceback():
    # `swarmpath scenarios | head -1`: the reader has gone before the command writes; the
    # child waits for a line on stdin until the parent has closed its end of the stdout pipe
    import subprocess
    import sys

    code = "import sys; sys.stdin.readline(); from swarmpath.cli import main; raise SystemExit(main(['scenarios']))"
    proc = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()
    _, err = proc.communicate(b"go\n", timeout=60)
    assert proc.returncode == 1
    assert "Traceback" not in err.decode() and "BrokenPipeError" not in err.decode()
