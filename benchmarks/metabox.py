"""MetaBox's UAV set, like for like: every algorithm at MetaBox's budget (docs/metabox.md).

Runs (or resumes) the campaign ``swarmpath bench --suite metabox-uav`` (the paper's six, spso,
auto and MetaBox's DE, PSO and CMA-ES, 2,500 evaluations each) and writes docs/metabox.md's
tables: the suite over every instance and over its two halves (15 and 30 threats), the paths'
cost under the corrected reading of J5 (the final paths re-scored, not re-planned), and how
often auto's path could be expressed by MetaBox's vector.

    .venv/bin/python benchmarks/metabox.py --runs 3 --workers 2 --out results/metabox-uav/
    .venv/bin/python benchmarks/metabox.py --out results/metabox-uav/ --tables-only   # from the stored runs

``--instances 0,1,28`` runs a subset (the campaign's ``--scenarios``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import machine, table  # noqa: E402


def rescore(rows: list[dict]) -> dict:
    """Per algorithm: its final paths re-scored under both readings (from the stored ENU waypoints:
    a height's round trip through the ground can move a J4 angle that sits exactly on 45 degrees,
    so the literal column can differ from the campaign's own in a rare run), and how many of them
    change J5 between the two readings."""
    from swarmpath.bench.campaign import _scenario
    from swarmpath.cost import PathCost
    from swarmpath.metabox.cost import metabox_parts

    out: dict = {}
    costs = {}
    for r in rows:
        if r["status"] != "ok":
            continue
        key = r["scenario"]
        if key not in costs:
            from swarmpath.scenario import load_scenario

            costs[key] = PathCost(load_scenario(key), waypoints=len(r["waypoints"]) - 2)
        cost = costs[key]
        path = cost.from_enu(np.asarray(r["waypoints"], dtype=float))[None]
        lit = metabox_parts(cost, path)
        fix = metabox_parts(cost, path, corrected=True)
        e = out.setdefault(r["algorithm"], {"literal": [], "corrected": [], "changed": 0, "runs": 0,
                                            "only_literal": 0})
        e["literal"].append(float(lit.total[0]))
        e["corrected"].append(float(fix.total[0]))
        e["runs"] += 1
        e["changed"] += int(lit.buried[0] != fix.buried[0])
        e["only_literal"] += int(lit.buried[0] and not fix.buried[0])
    return out


def tables(rows: list[dict], settings: dict) -> str:
    from swarmpath.metabox.bench import suite_table

    def block(subset, title):
        if not subset:
            return f"### {title}\n\nNo runs."
        t, scen, _ = suite_table(subset)
        body = [[e["algorithm"], e["instances"], e["runs"], f"{e['mean_rank']:.2f}", e["wins"],
                 f"{e['mean_cost']:.1f}", f"{e['median_cost']:.1f}", f"{e['model_feasible']}/{e['runs']}",
                 f"{e['feasible']}/{e['runs']}", f"{e['mean_seconds']:.2f}"] for e in t]
        return (f"### {title} ({len(scen)} instances)\n\n"
                + table(["algorithm", "instances", "runs", "mean rank", "wins", "mean cost", "median cost",
                         "no J_pen", "flyable", "mean s"], body))

    def index(r):
        return int(r["scenario"].rsplit("-", 1)[1])

    parts = [block(rows, "Every instance"),
             block([r for r in rows if index(r) < 28], "Instances 0-27 (15 threats)"),
             block([r for r in rows if index(r) >= 28], "Instances 28-55 (30 threats)")]
    re = rescore(rows)
    t, _, algs = suite_table(rows)
    body = []
    for e in t:
        a = e["algorithm"]
        x = re.get(a)
        if not x:
            continue
        body.append([a, f"{np.mean(x['literal']):.1f}", f"{np.mean(x['corrected']):.1f}", f"{x['changed']}/{x['runs']}",
                     f"{x['only_literal']}/{x['runs']}", f"{e['reported']:.1f}", f"{e['representable']}/{e['runs']}"])
    parts.append("### The same paths under the corrected J5, what MetaBox reports, representability\n\n"
                 + table(["algorithm", "mean cost (metabox)", "mean cost (metabox-corrected)",
                          "J5 differs", "J5 only as written", "MetaBox reports (mean)", "representable"], body))
    return "\n\n".join(parts) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="results/metabox-uav", help="the campaign's folder (resumed)")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--instances", default=None, help="comma-separated ids (default: every plannable one)")
    ap.add_argument("--algorithms", default="all")
    ap.add_argument("--evaluations", type=int, default=None, help="default: MetaBox's 2,500")
    ap.add_argument("--tables-only", action="store_true", help="no campaign: the tables of the stored runs")
    ap.add_argument("--output", default=None, help="also write the tables to this Markdown file")
    args = ap.parse_args(argv)

    from swarmpath.bench.storage import read_runs
    from swarmpath.metabox.bench import METABOX_TABLE

    print(f"Machine: {machine()}")
    if not args.tables_only:
        from swarmpath.cli import main as cli

        cmd = ["bench", "--suite", "metabox-uav", "--algorithms", args.algorithms, "--runs", str(args.runs),
               "--seed", str(args.seed), "--out", args.out]
        if args.instances:
            cmd += ["--scenarios", ",".join(f"metabox-uav-{int(i)}" for i in args.instances.split(","))]
        if args.workers:
            cmd += ["--workers", str(args.workers)]
        if args.evaluations:
            cmd += ["--evaluations", str(args.evaluations)]
        t0 = time.perf_counter()
        code = cli(cmd)
        print(f"campaign: exit {code}, {time.perf_counter() - t0:.0f} s; swarmpath {' '.join(cmd)}")
        if code:
            return code
    rows = read_runs(args.out, METABOX_TABLE)
    if args.instances:
        keep = {f"metabox-uav-{int(i)}" for i in args.instances.split(",")}
        rows = [r for r in rows if r["scenario"] in keep]
    if not rows:
        print("no stored runs", file=sys.stderr)
        return 1
    for r in rows:  # a decoded vector is representable by construction (rows stored before the runner said so)
        if r["algorithm"] != "auto" and r["settings"].get("encoding") == "spherical-metabox":
            r["representable"] = True
    text = tables(rows, rows[0]["settings"])
    print(text)
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
