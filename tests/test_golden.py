"""The paper optimizers' seeded runs are unchanged bit for bit since swarmpath 0.1.0.

tests/data/golden_paper_runs.json was written by the code before the `auto` planner, the
encodings and the warm start existed (tests/data/make_golden.py); unseeded Cartesian runs
must give the same cost and waypoints exactly, so every stored campaign row is reproduced.
The compiled cost and the numpy cost differ in the last bits (another summation order), so
each has its own reference.
"""

import json
from pathlib import Path

import pytest

import swarmpath
from swarmpath.cost import PathCost

GOLDEN = json.loads((Path(__file__).parent / "data" / "golden_paper_runs.json").read_text())
BACKEND = "numpy" if PathCost("static-1").backend == "numpy" else "compiled"


@pytest.mark.parametrize("row", GOLDEN[BACKEND], ids=lambda r: f"{r['scenario']}-{r['algorithm']}-{r['seed']}")
def test_paper_run_unchanged(row):
    r = swarmpath.plan(row["scenario"], algorithm=row["algorithm"], seed=row["seed"],
                       population=row["population"], iterations=row["iterations"], waypoints=row["waypoints"])
    assert r.cost.total.hex() == row["cost"]
    assert [float(v).hex() for v in r.waypoints[1:-1].reshape(-1)] == row["x"]


def test_references_differ_between_backends_only_by_rounding():
    # the two references are real, independent runs: equal where the sums agree, never far apart
    pairs = list(zip(GOLDEN["compiled"], GOLDEN["numpy"]))
    assert all(a["scenario"] == b["scenario"] and a["algorithm"] == b["algorithm"] for a, b in pairs)
    rel = [abs(float.fromhex(a["cost"]) - float.fromhex(b["cost"])) / float.fromhex(a["cost"]) for a, b in pairs]
    assert max(rel) < 1e-6
