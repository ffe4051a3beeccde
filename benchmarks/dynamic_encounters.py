"""How often the drones of a dynamic campaign meet a moving sphere, from its results database.

    python benchmarks/dynamic_encounters.py results/dynamic/ [more results folders ...]

For every finished run with stored flown paths (table ``dynamic_runs``, column ``paths``: each
drone's trajectory every 0.5 s) and every drone, the gap from the drone's surface to the
nearest moving sphere's surface at each sample (the sphere where the scenario puts it at that
time). Per scenario and combination:

* near a sphere: the share of samples with a gap under the clearance cap of ``[dynamics]``
  (30 m by default): only then can a sphere change a rollout's ``dist`` score, so only then can
  the local planner avoid it;
* closest approach: the median over drones of each drone's smallest gap;
* altitude: the median height of the flown samples, and of the global paths' waypoints;
* IDWA differs: the mean over runs of ``idwa_differs_fraction`` (IDWA rows only).

The 0.5 s sampling (7.5 m at 15 m/s) makes the gaps approximate to a few metres; the last
point of a path (the end of the flight, between two samples) is left out.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

STEP = 0.5  # s: the sampling of the stored flown paths (swarmpath.dynamic.bench.PATH_STEP)


def sphere_gaps(scenario, flown, step: float = STEP) -> np.ndarray:
    """Drone-surface to nearest-sphere-surface gap (m) at each sample but the last of ``flown``
    ``(K, 3)``, sample k being at time ``k * step``; inf without moving spheres."""
    pts = np.asarray(flown, dtype=float)[:-1]
    t = step * np.arange(len(pts))
    gaps = np.full(len(pts), np.inf)
    for m in scenario.moving_obstacles:
        centre = np.asarray(m.position(t), dtype=float).reshape(len(pts), 3)
        gaps = np.minimum(gaps, np.linalg.norm(pts - centre, axis=1) - m.radius - 0.5 * scenario.drone.diameter)
    return gaps


def encounters(rows, scenarios) -> list[list]:
    """One table row per (scenario, combination): runs, near-a-sphere %, closest approach,
    flown and global altitude, IDWA differs %."""
    from swarmpath.dynamic.bench import DYNAMIC_COMBOS

    by = {}
    for r in rows:
        if r["status"] == "ok" and r.get("paths"):
            by.setdefault((r["scenario"], r["algorithm"]), []).append(r)
    order = list(DYNAMIC_COMBOS)
    out = []
    for (scen, combo), runs in sorted(by.items(), key=lambda kv: (kv[0][0], order.index(kv[0][1])
                                                                  if kv[0][1] in order else len(order), kv[0][1])):
        s = scenarios[scen]
        cap = s.dynamics.clearance_cap
        near, samples, closest, z_flown, z_global = 0, 0, [], [], []
        for r in runs:
            for d in r["paths"]:
                g = sphere_gaps(s, d["flown"])
                near += int(np.sum(g < cap))
                samples += g.size
                if g.size:
                    closest.append(float(g.min()))
                z_flown += [p[2] for p in d["flown"][:-1]]
                z_global += [p[2] for p in d["global_path"][1:-1]]
        differs = [r["idwa_differs_fraction"] for r in runs if r.get("idwa_differs_fraction") is not None]
        out.append([scen, combo, len(runs), 100.0 * near / samples if samples else None,
                    float(np.median(closest)) if closest else None,
                    float(np.median(z_flown)) if z_flown else None, float(np.median(z_global)) if z_global else None,
                    100.0 * float(np.mean(differs)) if differs else None])
    return out


HEADER = ["scenario", "combination", "runs", "near a sphere (% of samples)", "closest approach (m, median)",
          "flown altitude (m, median)", "global waypoints altitude (m, median)", "IDWA differs (% cycles)"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", help="results folders (or runs.sqlite files) of swarmpath bench --dynamic")
    args = ap.parse_args(argv)

    from swarmpath.bench.dynamic import DYNAMIC_TABLE
    from swarmpath.bench.storage import read_runs, read_scenarios

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from _common import machine, table as markdown_table

    rows = []
    for folder in args.folders:
        rows += encounters(read_runs(folder, DYNAMIC_TABLE), read_scenarios(folder))

    def cell(v):
        return "-" if v is None else (f"{v:.1f}" if isinstance(v, float) else str(v))

    print(f"Machine: {machine()}\n")
    print(markdown_table(HEADER, [[cell(v) for v in row] for row in rows]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
