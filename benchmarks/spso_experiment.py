"""SPSO's experiment like for like (docs/terrain.md): every planner on the ``spso`` scenario.

    python benchmarks/spso_experiment.py [--runs 10] [--results results/spso-experiment.json]
                                         [--only NAME,...] [--table]

The ``spso`` scenario is SPSO's problem (its terrain map, six threats, start and goal, band
100-200 m above ground, 10 nodes) with SPSO's cost (``[cost] model = "spso"``). Each row
of the table is one planner at one budget, ``--runs`` seeds (0, 1, ...):

* ``spso``: SPSO's swarm, N 500 x T 200 on SPSO's spherical encoding (100,000 evaluations
  plus its initial population: 100,500);
* the paper's six at the same budget, population 500 x 200 iterations, on both encodings
  (``cartesian`` and ``spherical-spso``); IPSOBOA evaluates 2N = 1,000 initial candidates
  (101,000 in all); HPSOBOA evaluates twice per butterfly and iteration, so it runs 500 x 100
  for the budget (and, as a reference row, 500 x 200: 200,500 evaluations);
* ``auto`` (the recommended planner) at 1,000 and at 100,000 evaluations, both encodings.

Runs are written to ``--results`` (JSON) as they finish, and a re-started experiment skips
the runs it has; ``--table`` prints the Markdown table from that file only. Costs are SPSO's
(5 J1 + J2 + 10 J3 + J4; an infeasible path costs P + that + 100 x violation with
P = 1e5); ``model_feasible`` is SPSO's finite cost, ``feasible`` whether the path can be flown
(every leg clear of the ground and the threats, docs/model.md §6.2). Results stored before
``model_feasible`` existed hold SPSO's verdict under ``feasible``; the table reads them so.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine, table  # noqa: E402

PAPER = ("pso", "boa", "iboa", "hpsoboa", "hpsba", "ipsoboa")


def configurations():
    """(label, plan keyword arguments), in the table's order."""
    out = [("spso", dict(algorithm="spso"))]  # 500 x 200 on spherical-spso: its defaults
    for enc in ("cartesian", "spherical-spso"):
        for a in PAPER:
            # HPSOBOA evaluates twice per butterfly and iteration: 100 iterations for the same budget
            out.append((f"{a} {enc}", dict(algorithm=a, population=500, iterations=100 if a == "hpsoboa" else 200,
                                           encoding=enc)))
        out.append((f"hpsoboa {enc} 500x200", dict(algorithm="hpsoboa", population=500, iterations=200,
                                                   encoding=enc)))  # twice the budget, for reference
    for budget in (1_000, 100_000):
        for enc in ("cartesian", "spherical-spso"):
            out.append((f"auto {budget} {enc}", dict(algorithm="auto", evaluations=budget, encoding=enc)))
    return out


def run_one(kwargs: dict, seed: int) -> dict:
    from swarmpath import plan

    t0 = time.perf_counter()
    r = plan("spso", seed=seed, **kwargs)
    return {
        "cost": r.cost.total, "feasible": bool(r.feasible), "model_feasible": bool(r.model_feasible),
        "length": r.cost.length,
        "evaluations": int(r.evaluations), "seconds": time.perf_counter() - t0,
        "min_ground_clearance": r.cost.min_ground_clearance,
    }


def load(path: Path) -> dict:
    return json.loads(path.read_text()) if path.exists() else {}


def save(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1, sort_keys=True))
    os.replace(tmp, path)


def markdown(data: dict, runs: int) -> str:
    rows = []
    for label, _ in configurations():
        got = [data[label][str(s)] for s in range(runs) if str(s) in data.get(label, {})]
        if not got:
            continue
        costs = [g["cost"] for g in got]
        ok = sum(g.get("model_feasible", g["feasible"]) for g in got)  # SPSO's verdict (older files: "feasible")
        fly = [g["feasible"] for g in got if "model_feasible" in g]
        evals = sorted({g["evaluations"] for g in got})
        rows.append([
            label, f"{min(costs):.1f}", f"{statistics.fmean(costs):.1f}", f"{max(costs):.1f}", f"{ok}/{len(got)}",
            f"{evals[0]:,}" if len(evals) == 1 else f"{evals[0]:,}-{evals[-1]:,}",
            f"{statistics.median(g['seconds'] for g in got):.1f}",
            f"{min(g['min_ground_clearance'] for g in got):.1f}",
            f"{sum(fly)}/{len(fly)}" if fly else "-",
        ])
    return table(["planner", "best", "mean", "worst", "feasible (SPSO's cost)", "evaluations", "median s",
                  "lowest leg above ground (m)", "flyable"], rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--results", default="results/spso-experiment.json",
                    help="the JSON file of runs (several, comma-separated, are merged for --table)")
    ap.add_argument("--only", default="", help="comma-separated labels (default: every configuration)")
    ap.add_argument("--table", action="store_true", help="print the table from --results and stop")
    args = ap.parse_args()
    paths = [Path(p) for p in args.results.split(",")]
    path = paths[0]
    data = {}
    for p in paths:  # --table may merge the files of experiments run side by side (--only)
        for label, runs in load(p).items():
            data.setdefault(label, {}).update(runs)
    if not args.table:
        only = {s.strip() for s in args.only.split(",") if s.strip()}
        for seed in range(args.runs):  # seed-major: a partial experiment has every planner
            for label, kwargs in configurations():
                if only and label not in only:
                    continue
                if str(seed) in data.get(label, {}):
                    continue
                data.setdefault(label, {})[str(seed)] = run_one(kwargs, seed)
                save(path, data)
                g = data[label][str(seed)]
                print(f"{label} seed {seed}: cost {g['cost']:.1f} feasible {g['feasible']} {g['seconds']:.1f} s",
                      flush=True)
    print(f"# {machine()}; scenario spso, {args.runs} runs per planner (seeds 0..{args.runs - 1})")
    print(markdown(data, args.runs))


if __name__ == "__main__":
    main()
