"""Are two campaigns' results identical, bit for bit? (every column but the timings)

    python benchmarks/same_rows.py RESULTS_A RESULTS_B [--table runs]

Reads ``runs.sqlite`` of both results folders (``swarmpath bench --out``) and compares
every row of the table, keyed by scenario, algorithm, run and settings hash, in every
column except the timing ones (``seconds``, ``finished_at``). Floats are compared by
their bits (``float.hex``: -0.0 differs from 0.0, NaN equals NaN), in the scalar columns
and inside the JSON ones (waypoints, curve). Exit status 0 when identical, 1 otherwise
(the first differences are printed).

docs/performance.md uses it to show that the compiled C kernels give today's stored
campaign rows unchanged.
"""

from __future__ import annotations

import argparse
import sys

from swarmpath.bench.storage import read_runs

KEY = ("scenario", "algorithm", "run", "settings_hash")
TIMING = {"seconds", "finished_at"}


def bits(value):
    """``value`` with every float replaced by its exact hex form (recursively)."""
    if isinstance(value, float):
        return value.hex()
    if isinstance(value, (list, tuple)):
        return [bits(v) for v in value]
    if isinstance(value, dict):
        return {k: bits(v) for k, v in value.items()}
    return value


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--table", default="runs")
    args = ap.parse_args()
    rows = [{tuple(r[k] for k in KEY): r for r in read_runs(folder, args.table)} for folder in (args.a, args.b)]
    problems = []
    for key in sorted(set(rows[0]) ^ set(rows[1])):
        problems.append(f"{key}: only in {args.a if key in rows[0] else args.b}")
    columns = 0
    for key in sorted(set(rows[0]) & set(rows[1])):
        ra, rb = rows[0][key], rows[1][key]
        for col in sorted((set(ra) | set(rb)) - TIMING):
            columns += 1
            if bits(ra.get(col)) != bits(rb.get(col)):
                problems.append(f"{key}: {col} differs: {ra.get(col)!r:.80} vs {rb.get(col)!r:.80}")
    n = len(set(rows[0]) & set(rows[1]))
    if problems:
        print(f"{len(problems)} differences ({n} common rows):")
        print("\n".join(problems[:20]))
        return 1
    print(f"identical: {n} rows, {columns} values compared bit for bit (timings excluded)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
