"""Summary table and the usual statistics of a static campaign.

* :func:`summarise`: per (scenario, algorithm) best / mean / std / worst cost, feasible runs
  out of N, length of the best run's path and mean path length, mean seconds, and the mean
  iteration at which a run's best-so-far curve first comes within 1% of its final value.
* :func:`wilcoxon_table`: Wilcoxon rank-sum test (``scipy.stats.ranksums``, two-sided) of
  the reference algorithm's final costs against each other algorithm's, per scenario, with
  ``+`` (reference significantly lower), ``-`` (significantly higher), ``=`` at alpha 0.05.
* :func:`friedman_ranks`: per scenario the algorithms are ranked by mean final cost (1 =
  lowest, ties share the average rank); the mean rank over scenarios, and Friedman's test
  (``scipy.stats.friedmanchisquare``) of those blocks when there are >= 3 algorithms and
  >= 2 scenarios.

Statistics use the runs with status 'ok'; failed runs are counted, never averaged.
Infeasible runs count with their penalised cost (it is the fitness the optimizer saw).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "convergence_iteration",
    "summarise",
    "SUMMARY_COLUMNS",
    "wilcoxon_table",
    "friedman_ranks",
    "FriedmanResult",
    "ordered",
    "time_to_target",
    "first_feasible",
    "waypoint_placement",
]


def convergence_iteration(curve, tol: float = 0.01) -> int:
    """First index i with ``|curve[i] - final| <= tol * |final|`` (``final = curve[-1]``).

    For a best-so-far curve (non-increasing) that is the first iteration whose best is
    within 1% of the run's final best.
    """
    c = np.asarray(curve, dtype=float)
    if c.size == 0:
        raise ValueError("empty curve")
    final = c[-1]
    close = np.abs(c - final) <= tol * abs(final)
    return int(np.argmax(close))  # close[-1] is always True


def ordered(names, preferred) -> list:
    """``names`` in the order of ``preferred`` first, the rest sorted after."""
    names = list(dict.fromkeys(names))
    return [n for n in preferred if n in names] + sorted(n for n in names if n not in preferred)


SUMMARY_COLUMNS = [
    ("scenario", "scenario"),
    ("algorithm", "algorithm"),
    ("runs", "runs"),
    ("failed", "failed"),
    ("feasible", "feasible"),
    ("best", "best cost"),
    ("mean", "mean cost"),
    ("std", "std"),
    ("worst", "worst cost"),
    ("best_length", "length of best (m)"),
    ("mean_length", "mean length (m)"),
    ("shortest_feasible", "shortest feasible (m)"),
    ("mean_seconds", "mean s"),
    ("mean_iter_1pct", "mean iter to 1%"),
]


def summarise(rows: list[dict], scenario_order=(), algorithm_order=()) -> list[dict]:
    """One dict per (scenario, algorithm) present in ``rows``; keys as in SUMMARY_COLUMNS.

    ``std`` is the sample standard deviation (ddof = 1; NaN for one run). ``feasible`` is
    the string ``"k/N"`` over the ok runs.
    """
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        groups.setdefault((r["scenario"], r["algorithm"]), []).append(r)
    scen = ordered((s for s, _ in groups), scenario_order)
    algs = ordered((a for _, a in groups), algorithm_order)
    out = []
    for s in scen:
        for a in algs:
            if (s, a) not in groups:
                continue
            g = groups[(s, a)]
            ok = [r for r in g if r["status"] == "ok"]
            entry = {"scenario": s, "algorithm": a, "runs": len(g), "failed": len(g) - len(ok)}
            if ok:
                cost = np.array([r["cost_total"] for r in ok], dtype=float)
                length = np.array([r["path_length"] for r in ok], dtype=float)
                feas = np.array([bool(r["feasible"]) for r in ok])
                best = int(np.argmin(cost))
                entry.update(
                    feasible=f"{int(feas.sum())}/{len(ok)}",
                    best=float(cost[best]),
                    mean=float(cost.mean()),
                    std=float(cost.std(ddof=1)) if len(ok) > 1 else math.nan,
                    worst=float(cost.max()),
                    best_length=float(length[best]),
                    mean_length=float(length.mean()),
                    shortest_feasible=float(length[feas].min()) if feas.any() else math.nan,
                    mean_seconds=float(np.mean([r["seconds"] for r in ok])),
                    mean_iter_1pct=float(np.mean([convergence_iteration(r["curve"]) for r in ok])),
                )
            else:
                entry.update({k: math.nan for k, _ in SUMMARY_COLUMNS if k not in entry})
                entry["feasible"] = "0/0"
            out.append(entry)
    return out


def _final_costs(rows, scenario, algorithm) -> np.ndarray:
    return np.array(
        [r["cost_total"] for r in rows
         if r["scenario"] == scenario and r["algorithm"] == algorithm and r["status"] == "ok"],
        dtype=float,
    )


def wilcoxon_table(rows: list[dict], reference: str = "ipsoboa", alpha: float = 0.05,
                   scenario_order=(), algorithm_order=()) -> list[dict]:
    """Rank-sum test of ``reference`` against each other algorithm, per scenario.

    Each entry: scenario, algorithm, n_ref, n_other, statistic (positive: the reference's
    costs rank higher, i.e. worse), p, mark (``+`` reference better, ``-`` worse, ``=`` no
    significant difference, ``n/a`` fewer than 2 runs on a side).
    """
    from scipy.stats import ranksums

    scen = ordered({r["scenario"] for r in rows}, scenario_order)
    algs = ordered({r["algorithm"] for r in rows}, algorithm_order)
    out = []
    for s in scen:
        ref = _final_costs(rows, s, reference)
        for a in algs:
            if a == reference:
                continue
            other = _final_costs(rows, s, a)
            entry = {"scenario": s, "algorithm": a, "n_ref": ref.size, "n_other": other.size}
            if ref.size < 2 or other.size < 2:
                entry.update(statistic=math.nan, p=math.nan, mark="n/a")
            else:
                res = ranksums(ref, other)
                stat, p = float(res.statistic), float(res.pvalue)
                mark = "=" if not p < alpha else ("+" if stat < 0 else "-")
                entry.update(statistic=stat, p=p, mark=mark)
            out.append(entry)
    return out


@dataclass(frozen=True)
class FriedmanResult:
    algorithms: list[str]
    scenarios: list[str]
    ranks: np.ndarray  # (scenarios, algorithms), 1 = lowest mean cost
    mean_ranks: np.ndarray  # (algorithms,)
    statistic: float  # NaN when the test does not apply
    p: float


def friedman_ranks(rows: list[dict], scenario_order=(), algorithm_order=()) -> FriedmanResult:
    """Mean ranks of the algorithms by mean final cost across scenarios, and Friedman's test.

    Only scenarios where every algorithm has at least one ok run enter.
    """
    from scipy.stats import friedmanchisquare, rankdata

    algs = ordered({r["algorithm"] for r in rows}, algorithm_order)
    scen_all = ordered({r["scenario"] for r in rows}, scenario_order)
    table, scen = [], []
    for s in scen_all:
        means = [_final_costs(rows, s, a) for a in algs]
        if all(m.size for m in means):
            table.append([m.mean() for m in means])
            scen.append(s)
    table = np.array(table, dtype=float).reshape(len(scen), len(algs))
    ranks = np.array([rankdata(t) for t in table]).reshape(table.shape)
    mean_ranks = ranks.mean(axis=0) if len(scen) else np.full(len(algs), math.nan)
    stat = p = math.nan
    if len(algs) >= 3 and len(scen) >= 2:
        res = friedmanchisquare(*table.T)
        stat, p = float(res.statistic), float(res.pvalue)
    return FriedmanResult(algs, scen, ranks, mean_ranks, stat, p)


def time_to_target(rows: list[dict], factor: float = 1.10, scenario_order=(), algorithm_order=()) -> list[dict]:
    """Convergence against a common target: per scenario, target = ``factor`` x the lowest final
    cost of any run of any algorithm; per algorithm, how many ok runs reach it and the mean
    first iteration at which they do (NaN if none).

    Unlike the 1%-of-own-final iteration, this does not reward a run that stalls early.
    """
    ok = [r for r in rows if r["status"] == "ok"]
    scen = ordered({r["scenario"] for r in ok}, scenario_order)
    algs = ordered({r["algorithm"] for r in ok}, algorithm_order)
    out = []
    for s in scen:
        target = factor * min(r["cost_total"] for r in ok if r["scenario"] == s)
        for a in algs:
            curves = [np.asarray(r["curve"], dtype=float) for r in ok if r["scenario"] == s and r["algorithm"] == a]
            if not curves:
                continue
            hits = [int(np.argmax(c <= target)) for c in curves if c[-1] <= target]
            out.append({"scenario": s, "algorithm": a, "target": float(target), "reached": len(hits),
                        "runs": len(curves), "mean_iteration": float(np.mean(hits)) if hits else math.nan})
    return out


def waypoint_placement(rows: list[dict], scenarios: dict, corner_fraction: float = 0.15,
                       scenario_order=(), algorithm_order=()) -> list[dict]:
    """Where the free waypoints of the ok runs sit, per (scenario, algorithm).

    ``floor``/``ceiling``: share of free waypoints within 1 m of the band's h_min / h_max;
    ``edge``: share within 1 m of a vertical face of the box (x or y at a bound);
    ``corner``: share within ``corner_fraction`` of the x and y ranges of (x_min, y_min), the
    corner the BOA-family moves contract toward (docs/algorithms.md, origin bias).
    """
    ok = [r for r in rows if r["status"] == "ok" and r["scenario"] in scenarios]
    scen = ordered({r["scenario"] for r in ok}, scenario_order)
    algs = ordered({r["algorithm"] for r in ok}, algorithm_order)
    out = []
    for s in scen:
        b = scenarios[s].bounds
        for a in algs:
            W = [np.asarray(r["waypoints"], dtype=float)[1:-1] for r in ok if r["scenario"] == s and r["algorithm"] == a]
            if not W:
                continue
            P = np.concatenate(W)
            corner = ((P[:, 0] - b.x[0] <= corner_fraction * (b.x[1] - b.x[0]))
                      & (P[:, 1] - b.y[0] <= corner_fraction * (b.y[1] - b.y[0])))
            edge = ((P[:, 0] <= b.x[0] + 1.0) | (P[:, 0] >= b.x[1] - 1.0)
                    | (P[:, 1] <= b.y[0] + 1.0) | (P[:, 1] >= b.y[1] - 1.0))
            out.append({"scenario": s, "algorithm": a, "waypoints": int(P.shape[0]),
                        "edge": float(np.mean(edge)),
                        "floor": float(np.mean(P[:, 2] <= b.z[0] + 1.0)),
                        "ceiling": float(np.mean(P[:, 2] >= b.z[1] - 1.0)),
                        "corner": float(np.mean(corner))})
    return out


def first_feasible(rows: list[dict], scenarios: dict, scenario_order=(), algorithm_order=()) -> list[dict]:
    """How soon a run holds a feasible best: the first iteration whose best-so-far cost is below
    the scenario's infeasible penalty P (docs/model.md §2.6: every infeasible path costs at least P, so a
    best below P is feasible).

    Per (scenario, algorithm): runs whose curve gets below P, of the ok runs, and their mean
    first iteration (NaN if none).
    """
    ok = [r for r in rows if r["status"] == "ok" and r["scenario"] in scenarios]
    scen = ordered({r["scenario"] for r in ok}, scenario_order)
    algs = ordered({r["algorithm"] for r in ok}, algorithm_order)
    out = []
    for s in scen:
        penalty = scenarios[s].cost.infeasible_penalty
        for a in algs:
            curves = [np.asarray(r["curve"], dtype=float) for r in ok if r["scenario"] == s and r["algorithm"] == a]
            if not curves:
                continue
            hits = [int(np.argmax(c < penalty)) for c in curves if c.min() < penalty]
            out.append({"scenario": s, "algorithm": a, "penalty": float(penalty), "reached": len(hits),
                        "runs": len(curves), "mean_iteration": float(np.mean(hits)) if hits else math.nan})
    return out
