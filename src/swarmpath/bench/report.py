"""Tables (Markdown, CSV) and figures of a static campaign, derived from its rows."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from swarmpath.bench.stats import (
    SUMMARY_COLUMNS,
    friedman_ranks,
    first_feasible,
    summarise,
    time_to_target,
    waypoint_placement,
    wilcoxon_table,
)

__all__ = ["summary_markdown", "summary_csv", "stats_markdown", "write_static_report", "ALGORITHM_ORDER"]

ALGORITHM_ORDER = ("ipsoboa", "boa", "iboa", "hpsba", "hpsoboa", "pso")  # the paper's Table 2 order


def _fmt(v, digits: int = 2) -> str:
    if isinstance(v, float):
        if math.isnan(v):
            return "-"
        return f"{v:.{digits}f}"
    return str(v)


def _protocol_line(settings: dict) -> str:
    line = (f"population {settings.get('population')}, iterations {settings.get('iterations')}, "
            f"waypoints {settings.get('waypoints')}, root seed {settings.get('seed')}")
    if "evaluations" in settings:
        line += f"; auto: {settings['evaluations']} evaluations (its curve has one entry per CMA-ES generation)"
    if "encoding" in settings:
        line += f"; encoding {settings['encoding']}"
    if settings.get("warm_start"):
        line += "; the six optimizers warm-started with the route seeds"
    return line


def summary_markdown(summary: list[dict], settings: dict, failed_total: int = 0) -> str:
    lines = [
        "# Campaign summary",
        "",
        f"Protocol: {_protocol_line(settings)}. Costs are the docs/model.md §2.6 fitness (infeasible runs "
        "carry the penalty); std is the sample standard deviation; \"length of best\" is the "
        "path length of the lowest-cost run; \"mean iter to 1%\" is the mean first iteration "
        "whose best-so-far cost is within 1% of the run's final cost.",
        "",
        f"Failed runs: {failed_total}." if failed_total else "Failed runs: none.",
        "",
        "| " + " | ".join(h for _, h in SUMMARY_COLUMNS) + " |",
        "|" + "|".join("---" for _ in SUMMARY_COLUMNS) + "|",
    ]
    for e in summary:
        cells = []
        for k, _ in SUMMARY_COLUMNS:
            v = e.get(k, "")
            cells.append(_fmt(v, 1 if k == "mean_iter_1pct" else 3 if k == "mean_seconds" else 2))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def summary_csv(summary: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([k for k, _ in SUMMARY_COLUMNS])
    for e in summary:
        w.writerow(["" if isinstance(e.get(k), float) and math.isnan(e[k]) else
                    (repr(e[k]) if isinstance(e.get(k), float) else e.get(k, "")) for k, _ in SUMMARY_COLUMNS])
    return buf.getvalue()


def stats_markdown(rows: list[dict], reference: str = "ipsoboa", scenario_order=(),
                   algorithm_order=ALGORITHM_ORDER, scenarios: "dict | None" = None) -> str:
    lines = ["# Statistics", ""]
    wil = wilcoxon_table(rows, reference=reference, scenario_order=scenario_order,
                         algorithm_order=algorithm_order)
    lines += [
        f"## Wilcoxon rank-sum test: {reference} against each algorithm",
        "",
        "Two-sided `scipy.stats.ranksums` on the final costs of the ok runs, per scenario. "
        f"`+`: {reference} significantly lower (p < 0.05), `-`: significantly higher, `=`: no "
        "significant difference.",
        "",
    ]
    scen = list(dict.fromkeys(e["scenario"] for e in wil))
    others = list(dict.fromkeys(e["algorithm"] for e in wil))
    if wil:
        lines.append("| scenario | " + " | ".join(others) + " |")
        lines.append("|---|" + "|".join("---" for _ in others) + "|")
        for s in scen:
            cells = []
            for a in others:
                e = next((x for x in wil if x["scenario"] == s and x["algorithm"] == a), None)
                cells.append("n/a" if e is None or e["mark"] == "n/a" else f"{e['p']:.2e} {e['mark']}")
            lines.append(f"| {s} | " + " | ".join(cells) + " |")
        lines.append("")
        tally = {a: [sum(1 for x in wil if x["algorithm"] == a and x["mark"] == m) for m in "+=-"]
                 for a in others}
        lines.append("+/=/- over scenarios: " + ", ".join(f"{a} {t[0]}/{t[1]}/{t[2]}" for a, t in tally.items()))
    else:
        lines.append(f"(no {reference} runs, or no other algorithm)")
    fr = friedman_ranks(rows, scenario_order=scenario_order, algorithm_order=algorithm_order)
    lines += [
        "",
        "## Friedman mean ranks across scenarios",
        "",
        "Per scenario the algorithms are ranked by mean final cost (1 = lowest; ties share the "
        "average rank); `scipy.stats.friedmanchisquare` tests the blocks (scenarios).",
        "",
        "| algorithm | " + " | ".join(fr.scenarios) + " | mean rank |",
        "|---|" + "|".join("---" for _ in fr.scenarios) + "|---|",
    ]
    for j, a in enumerate(fr.algorithms):
        cells = [f"{fr.ranks[i, j]:g}" for i in range(len(fr.scenarios))]
        lines.append(f"| {a} | " + " | ".join(cells) + f" | {fr.mean_ranks[j]:.2f} |")
    lines.append("")
    if math.isnan(fr.statistic):
        lines.append("Friedman test: needs at least 3 algorithms and 2 scenarios.")
    else:
        lines.append(f"Friedman chi-square {fr.statistic:.3f}, p = {fr.p:.3g} "
                     f"({len(fr.scenarios)} scenarios, {len(fr.algorithms)} algorithms).")
    ttt = time_to_target(rows, scenario_order=scenario_order, algorithm_order=algorithm_order)
    if ttt:
        scen = list(dict.fromkeys(e["scenario"] for e in ttt))
        algs = list(dict.fromkeys(e["algorithm"] for e in ttt))
        lines += [
            "",
            "## Convergence to a common target",
            "",
            "Target per scenario: 1.1 x the lowest final cost of any run. Cells: runs that reach it "
            "(of N), and the mean first iteration at which they do.",
            "",
            "| scenario | target | " + " | ".join(algs) + " |",
            "|---|---|" + "|".join("---" for _ in algs) + "|",
        ]
        for s in scen:
            es = {e["algorithm"]: e for e in ttt if e["scenario"] == s}
            target = next(iter(es.values()))["target"]
            cells = [_reach_cell(es.get(a), ".0f") for a in algs]
            lines.append(f"| {s} | {target:.1f} | " + " | ".join(cells) + " |")
    if scenarios:
        ff = first_feasible(rows, scenarios, scenario_order=scenario_order, algorithm_order=algorithm_order)
        if ff:
            scen = list(dict.fromkeys(e["scenario"] for e in ff))
            algs = list(dict.fromkeys(e["algorithm"] for e in ff))
            lines += [
                "",
                "## First feasible best",
                "",
                "Runs whose best-so-far cost gets below the infeasible penalty P (every infeasible path "
                "costs at least P, docs/model.md §2.6), of N, and the mean first iteration at which it does "
                "(0 = after initialisation).",
                "",
                "| scenario | " + " | ".join(algs) + " |",
                "|---|" + "|".join("---" for _ in algs) + "|",
            ]
            for s in scen:
                es = {e["algorithm"]: e for e in ff if e["scenario"] == s}
                cells = [_reach_cell(es.get(a), ".1f") for a in algs]
                lines.append(f"| {s} | " + " | ".join(cells) + " |")
        wp = waypoint_placement(rows, scenarios, scenario_order=scenario_order, algorithm_order=algorithm_order)
        if wp:
            lines += [
                "",
                "## Where the free waypoints sit",
                "",
                "Share of all free waypoints of the ok runs: on the band floor (z within 1 m of h_min), "
                "on the ceiling (within 1 m of h_max), on a vertical face of the box (x or y within 1 m "
                "of a bound), and in the corner near (x_min, y_min) (within 15% of both ranges), toward "
                "which BOA-family moves contract (docs/algorithms.md).",
                "",
                "| scenario | algorithm | floor | ceiling | x/y face | corner |",
                "|---|---|---|---|---|---|",
            ]
            lines += [f"| {e['scenario']} | {e['algorithm']} | {e['floor']:.0%} | {e['ceiling']:.0%} | "
                      f"{e['edge']:.0%} | {e['corner']:.0%} |" for e in wp]
    return "\n".join(lines) + "\n"


def write_static_report(folder, rows: list[dict], scenarios: dict, settings: dict,
                        figures: bool = True) -> list[Path]:
    """Write summary.md, summary.csv, stats.md and (optionally) the figures; return the paths."""
    from swarmpath.io import write_text

    folder = Path(folder)
    scen_order = list(scenarios)
    summary = summarise(rows, scenario_order=scen_order, algorithm_order=ALGORITHM_ORDER)
    failed = sum(1 for r in rows if r["status"] != "ok")
    written = [
        write_text(folder / "summary.md", summary_markdown(summary, settings, failed)),
        write_text(folder / "summary.csv", summary_csv(summary)),
        write_text(folder / "stats.md", stats_markdown(rows, scenario_order=scen_order, scenarios=scenarios)),
    ]
    if figures and any(r["status"] == "ok" for r in rows):
        from swarmpath.viz.bench import save_campaign_figures

        written += save_campaign_figures(folder, rows, scenarios, algorithm_order=ALGORITHM_ORDER)
    return written


def _reach_cell(entry, iteration_format: str) -> str:
    """``reached/runs, it MEAN`` for a convergence-table cell; ``-`` where the algorithm has no entry."""
    if entry is None:
        return "-"
    cell = f"{entry['reached']}/{entry['runs']}"
    if not math.isnan(entry["mean_iteration"]):
        cell += f", it {entry['mean_iteration']:{iteration_format}}"
    return cell
