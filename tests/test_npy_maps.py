"""``.npy`` maps (docs/model.md §6.2, §7.1): SPSO's cost model reads a negative height as 0 and
says so once, with the count of cells; a file that is not an array of numbers (a text file or
a pickle renamed, an array of Python objects, an archive, a truncated file) is one line naming
the file and what it is, exit status 2."""

from __future__ import annotations

import pickle
import subprocess
import sys
import warnings

import numpy as np

import swarmpath
from swarmpath.cost import PathCost
from swarmpath.scenario import ScenarioWarning, load_scenario

from test_flyable import RIDGE, scenario_file


def test_negative_heights_under_spsos_cost_are_reported_once(tmp_path):
    h = np.zeros((201, 201))
    h[10:20, 30:33] = -4.0
    f = scenario_file(tmp_path, heights=h)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = swarmpath.plan(load_scenario(f), seed=0)  # auto builds more than one PathCost
        PathCost(load_scenario(f))
    notes = [w for w in caught if issubclass(w.category, ScenarioWarning)]
    assert len(notes) == 1
    assert "30 of 40401 cells of ridge.npy are below 0 m (lowest -4 m)" in str(notes[0].message)
    assert r.cost.min_ground_clearance is not None
    # the paper's model uses the heights as they are: nothing to say
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        PathCost(load_scenario(scenario_file(tmp_path / ".." / tmp_path.name, cost="", heights=h)))
    assert not [w for w in caught if issubclass(w.category, ScenarioWarning)]


def test_negative_heights_warning_is_one_line_on_the_command_line(tmp_path):
    h = np.zeros((201, 201))
    h[0, 0] = -1.0
    f = scenario_file(tmp_path, heights=h)
    r = subprocess.run([sys.executable, "-m", "swarmpath.cli", "plan", str(f), "--no-figure",
                        "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=300)
    lines = [x for x in r.stderr.splitlines() if "warning" in x]
    assert len(lines) == 1 and lines[0].startswith("swarmpath plan: warning: ")
    assert "1 of 40401 cells" in lines[0] and "reads them as 0 m" in lines[0]


def _bad_maps(tmp_path):
    (tmp_path / "text.npy").write_text("1 2 3\n4 5 6\n")
    np.save(tmp_path / "objects.npy", np.array([[1.0, None], [2.0, 3.0]], dtype=object), allow_pickle=True)
    (tmp_path / "pickled.npy").write_bytes(pickle.dumps({"heights": [1, 2]}))
    np.savez(tmp_path / "arch.npz", a=np.zeros((3, 3)))
    (tmp_path / "arch.npz").rename(tmp_path / "archive.npy")
    np.save(tmp_path / "whole.npy", np.zeros((50, 50)))
    (tmp_path / "cut.npy").write_bytes((tmp_path / "whole.npy").read_bytes()[:500])
    return {"text.npy": "not a .npy array (no numpy header: a text file",
            "objects.npy": "an array of Python objects",
            "pickled.npy": "not a .npy array (no numpy header: a pickled Python object)",
            "archive.npy": "a .npz archive renamed .npy",
            "cut.npy": "cannot read the array: Failed to read all data"}


def test_a_garbage_npy_is_one_line_naming_the_file(tmp_path):
    for name, says in _bad_maps(tmp_path).items():
        f = tmp_path / f"{name}.toml"
        f.write_text(RIDGE.format(file=name, cost=""))
        r = subprocess.run([sys.executable, "-m", "swarmpath.cli", "plan", str(f), "--no-figure",
                            "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=300)
        assert r.returncode == 2, (name, r.stderr)
        assert r.stderr.count("\n") == 1 and "allow_pickle" not in r.stderr
        assert f"terrain.file: {name}: {says}" in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()
