"""Campaign statistics, checked against numbers worked out by hand."""

import csv
import io
import math

import pytest

from swarmpath.bench.report import stats_markdown, write_static_report
from swarmpath.bench.stats import (
    convergence_iteration,
    first_feasible,
    friedman_ranks,
    summarise,
    time_to_target,
    waypoint_placement,
    wilcoxon_table,
)
from swarmpath.scenario import load_scenario


def row(scenario, algorithm, run, cost, length=100.0, feasible=True, curve=None, seconds=1.0, status="ok"):
    return {
        "scenario": scenario, "algorithm": algorithm, "run": run, "status": status,
        "cost_total": cost, "path_length": length, "feasible": feasible, "seconds": seconds,
        "curve": curve if curve is not None else [cost], "error": None if status == "ok" else "X: y",
        "waypoints": [[200, 100, 150], [500, 450, 150], [800, 800, 150]],
    }


def test_convergence_iteration_on_a_made_up_curve():
    # final 10: within 1% means <= 10.1; index 3 (10.05) is the first
    assert convergence_iteration([100, 50, 20, 10.05, 10.02, 10.0]) == 3
    assert convergence_iteration([100, 50, 10.2, 10.0]) == 3  # 10.2 is 2% off
    assert convergence_iteration([7.0, 7.0, 7.0]) == 0
    assert convergence_iteration([1e4, 500.0, 400.0], tol=0.25) == 1  # 500 <= 1.25 * 400
    with pytest.raises(ValueError):
        convergence_iteration([])


def test_summary_by_hand():
    rows = [
        row("s", "a", 0, 3.0, length=30.0, curve=[9, 3, 3], seconds=1.0),
        row("s", "a", 1, 1.0, length=10.0, curve=[9, 2, 1], seconds=2.0, feasible=False),
        row("s", "a", 2, 2.0, length=20.0, curve=[9, 9, 2], seconds=3.0),
        row("s", "a", 3, math.nan, status="failed"),
        row("s", "b", 0, 5.0, length=50.0),
    ]
    a, b = summarise(rows)
    assert (a["runs"], a["failed"], a["feasible"]) == (4, 1, "2/3")
    assert (a["best"], a["mean"], a["worst"]) == (1.0, 2.0, 3.0)
    assert a["std"] == pytest.approx(1.0)  # sample std of 1, 2, 3
    assert a["best_length"] == 10.0  # the lowest-cost run's path
    assert a["mean_length"] == 20.0
    assert a["shortest_feasible"] == 20.0  # run 1 (10 m) is infeasible
    assert a["mean_seconds"] == 2.0
    assert a["mean_iter_1pct"] == pytest.approx((1 + 2 + 2) / 3)
    assert b["algorithm"] == "b" and math.isnan(b["std"])


def test_wilcoxon_rank_sum_by_hand():
    # x = 1, 2, 3 against y = 4..7: rank sum of x = 6, expected 3 * 8 / 2 = 12,
    # variance 3 * 4 * 8 / 12 = 8, z = -6 / sqrt(8), p = erfc(|z| / sqrt 2)
    rows = [row("s", "ipsoboa", i, c) for i, c in enumerate([1.0, 2.0, 3.0])]
    rows += [row("s", "boa", i, c) for i, c in enumerate([4.0, 5.0, 6.0, 7.0])]
    rows += [row("s", "pso", i, c) for i, c in enumerate([1.5, 2.5, 0.5])]
    z = -6 / math.sqrt(8)
    (boa, pso) = wilcoxon_table(rows, algorithm_order=["ipsoboa", "boa", "pso"])
    assert boa["statistic"] == pytest.approx(z)
    assert boa["p"] == pytest.approx(math.erfc(abs(z) / math.sqrt(2)))  # 0.0339
    assert boa["mark"] == "+"
    assert pso["mark"] == "="  # interleaved samples
    flipped = wilcoxon_table([dict(r, algorithm={"boa": "ipsoboa", "ipsoboa": "boa"}.get(r["algorithm"],
                                                                                      r["algorithm"]))
                              for r in rows if r["algorithm"] != "pso"])
    assert flipped[0]["mark"] == "-" and flipped[0]["p"] == pytest.approx(boa["p"])


def test_friedman_ranks_by_hand():
    # mean costs per scenario (a, b, c): s1 (1, 2, 3), s2 (1, 3, 2), s3 (2, 3, 1)
    table = {"s1": (1, 2, 3), "s2": (1, 3, 2), "s3": (2, 3, 1)}
    rows = []
    for s, costs in table.items():
        for alg, c in zip("abc", costs):
            rows += [row(s, alg, 0, c - 0.5), row(s, alg, 1, c + 0.5)]  # mean c
    fr = friedman_ranks(rows)
    assert fr.algorithms == ["a", "b", "c"] and fr.scenarios == ["s1", "s2", "s3"]
    assert fr.ranks.tolist() == [[1, 2, 3], [1, 3, 2], [2, 3, 1]]
    assert fr.mean_ranks.tolist() == pytest.approx([4 / 3, 8 / 3, 2])
    # chi2 = 12 / (n k (k + 1)) sum R_j^2 - 3 n (k + 1), rank sums 4, 8, 6, n = k = 3
    chi2 = 12 / (3 * 3 * 4) * (16 + 64 + 36) - 3 * 3 * 4
    assert fr.statistic == pytest.approx(chi2)  # 2.667
    assert fr.p == pytest.approx(math.exp(-chi2 / 2))  # chi-square, 2 degrees of freedom


def test_friedman_ties_share_the_average_rank():
    rows = [row("s1", a, 0, c) for a, c in zip("abc", (5.0, 5.0, 1.0))]
    fr = friedman_ranks(rows)
    assert fr.ranks.tolist() == [[2.5, 2.5, 1.0]]
    assert math.isnan(fr.statistic)  # one scenario: no test


def test_report_files(tmp_path):
    rows = [row("static-1", "ipsoboa", i, c, curve=[50.0, c]) for i, c in enumerate([1.0, 2.0, 3.0])]
    rows += [row("static-1", "boa", i, c, curve=[50.0, c]) for i, c in enumerate([4.0, 5.0, 6.0, 7.0])]
    rows.append(row("static-1", "boa", 4, math.nan, status="failed"))
    written = write_static_report(tmp_path, rows, {"static-1": load_scenario("static-1")},
                                  {"population": 8, "iterations": 1, "waypoints": 1, "seed": 0})
    names = sorted(p.name for p in written)
    assert names == ["convergence.png", "costs.png", "paths-static-1.png", "stats.md", "summary.csv",
                     "summary.md"]
    for p in written:
        if p.suffix == ".png":
            assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    parsed = list(csv.DictReader(io.StringIO((tmp_path / "summary.csv").read_text())))
    assert [(r["algorithm"], float(r["mean"]), r["feasible"], r["failed"]) for r in parsed] == [
        ("ipsoboa", 2.0, "3/3", "0"), ("boa", 5.5, "4/4", "1")]
    assert "Failed runs: 1." in (tmp_path / "summary.md").read_text()
    assert "3.39e-02 +" in (tmp_path / "stats.md").read_text()


def test_stats_markdown_without_reference():
    text = stats_markdown([row("s", "boa", 0, 1.0), row("s", "pso", 0, 2.0)])
    assert "| s | n/a | n/a |" in text  # no ipsoboa runs to compare
    assert "needs at least 3 algorithms" in text


def test_time_to_target_by_hand():
    # lowest final cost 10 -> target 11; a reaches it at iterations 2 and 1, b never
    rows = [row("s", "a", 0, 10.0, curve=[50, 20, 10.5, 10.0]), row("s", "a", 1, 10.8, curve=[50, 10.9, 10.8]),
            row("s", "b", 0, 12.0, curve=[50, 12.0])]
    a, b = time_to_target(rows)
    assert a["target"] == pytest.approx(11.0)
    assert (a["reached"], a["runs"], a["mean_iteration"]) == (2, 2, 1.5)
    assert (b["reached"], b["runs"]) == (0, 1) and math.isnan(b["mean_iteration"])


def test_waypoint_placement_by_hand():
    sc = load_scenario("static-1")  # x, y in [0, 1000], z band [50, 250]
    r = row("static-1", "a", 0, 1.0)
    r["waypoints"] = [[200, 100, 150], [10, 20, 50.5], [140, 100, 249.5], [500, 999.5, 150], [160, 0.5, 50],
                      [800, 800, 150]]
    (e,) = waypoint_placement([r], {"static-1": sc})
    assert e["waypoints"] == 4
    assert (e["floor"], e["ceiling"], e["corner"]) == (0.5, 0.25, 0.5)  # (160, 0.5) is outside 150 m
    assert e["edge"] == 0.5  # y = 999.5 and y = 0.5


def test_first_feasible_by_hand():
    sc = load_scenario("static-1")  # infeasible penalty 1e4
    rows = [row("static-1", "a", 0, 500.0, curve=[2e4, 1.5e4, 9999.0, 500.0]),
            row("static-1", "a", 1, 600.0, curve=[800.0, 600.0]),
            row("static-1", "b", 0, 1.2e4, curve=[3e4, 1.2e4], feasible=False)]
    a, b = first_feasible(rows, {"static-1": sc})
    assert (a["reached"], a["runs"], a["mean_iteration"]) == (2, 2, 1.0)  # iterations 2 and 0
    assert b["reached"] == 0 and math.isnan(b["mean_iteration"])
