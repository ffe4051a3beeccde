"""The paper's dynamic comparison (Table 4 analogue): every combination on both dynamic scenarios.

    python benchmarks/dynamic_table.py --runs 10 --workers 2 --out results/dynamic.jsonl

Each finished run is appended to the JSON-lines file at once; a re-started command skips the
(scenario, combo, run) rows it already has (same settings), so an interrupted campaign goes
on where it stopped. Run r of every combination uses the SeedSequence (root, spawn_key=(r,)),
so the ablations (ipsoboa-dwa vs ipsoboa-idwa) fly the same global paths. At the end the
Markdown table is printed (and written next to the JSON-lines file as .md).
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np


def _one(job):
    from swarmpath.dynamic.bench import run_dynamic

    scenario, combo, run, root, settings = job
    row = run_dynamic(scenario, combo, np.random.SeedSequence(root, spawn_key=(run,)), settings)
    row.update(run=run, root_seed=root, settings=settings)
    return row


def main(argv=None) -> int:
    from swarmpath.dynamic.bench import DYNAMIC_COMBOS, dynamic_table

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--workers", type=int, default=1, help="processes (1: serial)")
    p.add_argument("--scenarios", nargs="+", default=["dynamic-multi-target", "dynamic-same-target"])
    p.add_argument("--combos", nargs="+", default=list(DYNAMIC_COMBOS))
    p.add_argument("--population", type=int, default=30)
    p.add_argument("--iterations", type=int, default=200)
    p.add_argument("--waypoints", type=int, default=10)
    p.add_argument("--seed", type=int, default=0, help="root of the runs' SeedSequences")
    p.add_argument("--out", default="results/dynamic.jsonl")
    args = p.parse_args(argv)

    settings = {"population": args.population, "iterations": args.iterations, "waypoints": args.waypoints}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    rows = []
    if out.exists():
        for line in out.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                if r.get("settings") == settings and r.get("root_seed") == args.seed:
                    rows.append(r)
    done = {(r["scenario"], r["combo"], r["run"]) for r in rows}
    # Run-major order: a campaign stopped early still has every (scenario, combo) with fewer runs.
    jobs = [(s, c, r, args.seed, settings) for r in range(args.runs) for s in args.scenarios for c in args.combos
            if (s, c, r) not in done]
    print(f"{len(done)} runs already in {out}, {len(jobs)} to do", file=sys.stderr)

    def keep(row):
        rows.append(row)
        with out.open("a") as fh:  # one complete line per finished run
            fh.write(json.dumps(row) + "\n")
        print(f"{row['scenario']} {row['combo']} run {row['run']}: length {row['flown_length']:.1f} "
              f"smooth {row['smoothness']:.2f} success {row['success']:.2f} ({row['seconds']:.1f} s)",
              file=sys.stderr, flush=True)

    if args.workers <= 1:
        for job in jobs:
            keep(_one(job))
    else:
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            for fut in as_completed([pool.submit(_one, j) for j in jobs]):
                keep(fut.result())
    wanted = [r for r in rows if r["scenario"] in args.scenarios and r["combo"] in args.combos and r["run"] < args.runs]
    table = dynamic_table(wanted)
    out.with_suffix(".md").write_text(table)
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
