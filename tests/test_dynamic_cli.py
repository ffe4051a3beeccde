"""swarmpath fly: files, summary, one-line errors; invalid [dynamics]; flight JSON loading; bench rows."""

import json

import numpy as np
import pytest

from swarmpath.cli import main
from swarmpath.dynamic import load_flight
from swarmpath.dynamic.bench import DYNAMIC_COMBOS, ablation_table, dynamic_table, paired_tests, parse_combo, run_dynamic
from swarmpath.errors import UserError

SMALL = """
name = "small"
[bounds]
x = [-50, 350]
y = [-150, 150]
z = [40, 80]
[[missions]]
start = [0, -50, 60]
goal = [300, 50, 60]
[[missions]]
start = [0, 50, 60]
goal = [300, -50, 60]
[[obstacles]]
center = [150, 0]
radius = 20
height = 400
[[moving_obstacles]]
start = [300, 0, 60]
goal = [0, 0, 60]
radius = 8
speed = 6
[dynamics]
initial_speed = 10
time_limit = 60
"""


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_fly_writes_flight_json_png_gif_and_summary(tmp_path, capsys):
    scen = write(tmp_path, SMALL)
    out = tmp_path / "out"
    gif = out / "flight.gif"
    rc = main(["fly", scen, "--planner", "pso", "--local", "idwa", "--heading-adapt", "formula", "-N", "6",
               "-T", "4", "-n", "3", "--seed", "1", "--out", str(out), "--animate", str(gif)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "status" in text and "cyc med ms" in text
    # the summary says what the reading means, not only its name
    assert "local idwa (formula: heading weighs least in open air)" in text.splitlines()[0]
    f = load_flight(out / "flight.json")
    assert f["format"] == "swarmpath.flight/1" and f["local"] == "idwa" and f["heading_adapt"] == "formula"
    assert f["planner"] == "pso" and f["seed"] == 1 and f["dt"] == 0.1 and f["time_limit"] == 60
    assert len(f["drones"]) == 2 and len(f["moving_obstacles"]) == 1
    for d in f["drones"]:
        tr = d["trajectory"]
        assert len(tr["t"]) == len(tr["xyz"]) == len(tr["psi"]) == len(tr["gamma"]) == len(tr["v"])
        assert d["status"] in ("success", "collision", "timeout") and d["success"] == (d["status"] == "success")
        assert d["global_path"][0] == [0.0, d["global_path"][0][1], 60.0]
        assert d["cycle_ms"]["median"] > 0
        # The flown length is the trajectory's polyline length.
        assert d["flown_length"] == pytest.approx(float(np.sum(np.linalg.norm(np.diff(tr["xyz"], axis=0), axis=1))))
    # The spheres are sampled on the flight's time grid.
    # the summary's "vs dwa" column is each drone's IDWA-differs count out of its decision cycles
    assert "vs dwa" in text
    for d in f["drones"]:
        k, n = d["idwa_differs"]["cycles"], d["idwa_differs"]["decisions"]
        assert n == len(d["trajectory"]["t"]) - 1 and f" {k}/{n} " in text
    t_end = max(d["trajectory"]["t"][-1] for d in f["drones"])
    assert f["moving_obstacles"][0]["t"][-1] == pytest.approx(t_end)
    assert (out / "flight.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    assert sorted(p.name for p in out.iterdir()) == ["flight.gif", "flight.json", "flight.png"]


BAD_DYNAMICS = {
    "dt = 0": "dynamics.dt: must be > 0, got 0",
    "dt = -0.1": "dynamics.dt: must be > 0, got -0.1",
    "v_max = -3": "dynamics.v_max: must be > 0, got -3",
    "accel_max = -1": "dynamics.accel_max: must be > 0, got -1",
    "yaw_rate_max = 0": "dynamics.yaw_rate_max: must be > 0, got 0",
    "alpha = -1": "dynamics.alpha: must be >= 0, got -1",
    "window = [7, 0, 7]": "dynamics.window: every entry must be >= 1",
    "window = [7, 2.5, 7]": "dynamics.window: every entry must be an integer",
    'heading_adapt = "both"': "dynamics.heading_adapt: must be one of sentence, formula, got 'both'",
    "v_max = 5": "dynamics.initial_speed: must be within [v_min, v_max] = [0, 5], got 10",
    "horizon = 0.05": "dynamics.horizon: must be at least dt (0.1), got 0.05",
    "wind = 3": "dynamics.wind: unknown key",
}


@pytest.mark.parametrize("line", list(BAD_DYNAMICS))
def test_invalid_dynamics_one_line_error_exit_2(tmp_path, capsys, line):
    text = SMALL.replace("[dynamics]\n", f"[dynamics]\n{line}\n")
    scen = write(tmp_path, text)
    out = tmp_path / "out"
    assert main(["fly", scen, "--out", str(out), "-T", "2", "-N", "4"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and BAD_DYNAMICS[line] in err and scen in err
    assert not out.exists()


def test_sphere_starting_on_a_drone_is_an_error(tmp_path, capsys):
    text = SMALL.replace("start = [300, 0, 60]\ngoal = [0, 0, 60]", "start = [0, -45, 60]\ngoal = [0, 0, 60]")
    assert main(["fly", write(tmp_path, text), "--out", str(tmp_path / "o")]) == 2
    assert "moving_obstacles[0].start: sphere starts on the drone of missions[0]" in capsys.readouterr().err


def test_fly_argument_errors(tmp_path, capsys):
    scen = write(tmp_path, SMALL)
    assert main(["fly", scen, "--local", "dwa", "--heading-adapt", "formula", "--out", str(tmp_path / "o")]) == 2
    assert "--heading-adapt applies to --local idwa only" in capsys.readouterr().err
    assert main(["fly", scen, "--animate", str(tmp_path / "a.mp4"), "--out", str(tmp_path / "o")]) == 2
    assert "GIF" in capsys.readouterr().err
    assert main(["fly", scen, "--planner", "nope", "--out", str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()


def test_load_flight_errors_name_file_and_field(tmp_path):
    p = tmp_path / "f.json"
    p.write_text(json.dumps({"format": "swarmpath.plan/1"}))
    with pytest.raises(UserError, match=r"f\.json: format: not a swarmpath flight"):
        load_flight(p)
    p.write_text("{")
    with pytest.raises(UserError, match="not valid JSON"):
        load_flight(p)
    with pytest.raises(UserError, match="no such file"):
        load_flight(tmp_path / "missing.json")


def test_combos_and_run_dynamic_is_deterministic(tmp_path):
    assert parse_combo("ipsoboa-idwa") == ("ipsoboa", "idwa", "sentence")
    assert parse_combo("ipsoboa-idwa-formula") == ("ipsoboa", "idwa", "formula")
    assert parse_combo("boa-dwa") == ("boa", "dwa", None)
    assert {"ipsoboa-idwa", "boa-dwa", "iboa-dwa", "hpsba-dwa", "hpsoboa-dwa", "pso-dwa", "ipsoboa-dwa",
            "ipsoboa-idwa-formula"} == set(DYNAMIC_COMBOS)
    with pytest.raises(ValueError):
        parse_combo("ipsoboa-rrt")
    scen = write(tmp_path, SMALL)
    settings = {"population": 6, "iterations": 3, "waypoints": 3}
    r1 = run_dynamic(scen, "pso-dwa", np.random.SeedSequence(5, spawn_key=(2,)), settings)
    r2 = run_dynamic(scen, "pso-dwa", np.random.SeedSequence(5, spawn_key=(2,)), settings)
    timing = {"seconds", "cycle_ms_median", "cycle_ms_max"}
    assert {k: v for k, v in r1.items() if k not in timing} == {k: v for k, v in r2.items() if k not in timing}
    assert r1["drones"] == 2 and 0.0 <= r1["success"] <= 1.0 and r1["all_success"] == (r1["success"] == 1.0)


def test_dynamic_table_by_hand():
    def row(combo, length, smooth, success, collisions=0):
        return {"scenario": "s", "combo": combo, "flown_length": length, "smoothness": smooth, "success": success,
                "all_success": success == 1.0, "collisions": collisions, "min_clearance": 7.0,
                "cycle_ms_median": 2.0, "cycle_ms_max": 5.0}

    rows = [row("boa-dwa", 1000, 2.0, 1.0), row("boa-dwa", 1200, 4.0, 2 / 3, 1), row("ipsoboa-dwa", 900, 1.0, 1.0),
            row("ipsoboa-idwa", 950, 1.5, 1.0)]
    rows[-1]["idwa_differs_fraction"] = 0.125
    table = dynamic_table(rows)
    lines = [l for l in table.splitlines() if l.startswith("| ")][1:]
    assert lines[0].startswith("| ipsoboa-idwa | 1 | 950.0 | 1.50 | 100 | 100 | 0 |")
    # boa-dwa: mean length 1100, smoothness 3, one of two runs all-success (50 %), drones 5/6 (83 %).
    assert lines[1].startswith("| boa-dwa | 2 | 1100.0 | 3.00 | 50 | 83 | 1 | 7.0 | 2.00 / 5.0 |")
    assert lines[2].startswith("| ipsoboa-dwa (ablation) | 1 | 900.0 |")
    # the IDWA-differs share: 12.5 % for the IDWA row; DWA rows have none
    assert lines[0].endswith("| 12.5 |") and lines[1].endswith("| - |")


def test_paired_ablation_tests_by_hand():
    def row(combo, run, length, success=True, clearance=5.0):
        return {"scenario": "s", "algorithm": combo, "run": run, "status": "ok", "flown_length": length,
                "smoothness": 2.0, "time_to_goal": None, "min_clearance": clearance, "all_success": success}

    # ipsoboa-dwa flies 1, 2, 3, 4, 5 m longer than IDWA in runs 0-4 (and run 5 of IDWA has no
    # partner); the same smoothness in every pair; IDWA succeeds in all 5 pairs, DWA in 1.
    rows = [row("ipsoboa-idwa", k, 1000.0 + 10 * k) for k in range(6)]
    rows += [row("ipsoboa-dwa", k, 1000.0 + 10 * k + k + 1, success=(k == 0)) for k in range(5)]
    rows.append(dict(row("ipsoboa-idwa-formula", 0, 1.0), status="failed"))
    tests = {t["metric"]: t for t in paired_tests(rows) if t["other"] == "ipsoboa-dwa"}
    assert set(tests) == {"flown_length", "smoothness", "min_clearance", "all_success"}  # no time to goal
    length = tests["flown_length"]
    assert length["pairs"] == 5 and length["median_difference"] == 3.0
    assert (length["reference_median"], length["other_median"]) == (1020.0, 1023.0)
    # signed-rank, all 5 differences positive: 2 of the 2^5 sign patterns are as extreme, p = 2/32
    assert length["p"] == pytest.approx(2 / 32)
    assert tests["smoothness"]["p"] == 1.0 and tests["smoothness"]["median_difference"] == 0.0
    # McNemar: 4 pairs where only IDWA succeeded, none the other way: p = 2 * (1/2)^4
    ok = tests["all_success"]
    assert ok["discordant"] == (4, 0) and ok["p"] == pytest.approx(2 / 16)
    assert (ok["reference_median"], ok["other_median"]) == (100.0, 20.0)
    # the failed formula row leaves no pair: no test for it
    assert not [t for t in paired_tests(rows) if t["other"] == "ipsoboa-idwa-formula"]
    table = ablation_table(rows)
    assert "| ipsoboa-dwa | 5 | avg flown length (m) | 1020.00 | 1023.00 | +3.00 | Wilcoxon signed-rank | 0.0625 |" in table
    assert "| ipsoboa-dwa | 5 | avoidance success (% runs) | 100 % | 20 % | discordant 4 / 0 | exact McNemar | 0.125 |" in table
