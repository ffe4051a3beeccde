"""Per-cycle compute time of the local planner for one drone, DWA and IDWA side by side.

    python benchmarks/idwa_cycle.py [--repeats 3] [--cycles 500]

Two measurements, each interleaving DWA and IDWA so both see the same machine load:

1. Flight: both dynamic scenarios flown with straight-line global paths (start -> goal; no
   optimizer, so only the local planner is timed); every cycle of every drone is timed
   (lookahead + window + rollouts + scores). Median and maximum over all cycles.
2. Crowded cycle: one drone with every obstacle of dynamic-multi-target in reach (3 cylinders,
   3 spheres, 2 other drones, placed within 40 m), ``--cycles`` calls; median and maximum.
   (No command of its window is admissible: it is the braking path, with every distance array
   at its largest.)

In the flight's IDWA cycles, the part that works out which command plain DWA would have
chosen (the IDWA-differs count: a second scoring of the same rollouts) is timed on its own.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np


def flight_cycles(local: str, counterfactual: "list | None" = None) -> list[float]:
    """Every cycle's time; with ``counterfactual`` (a list), IDWA's second scoring of each scored
    cycle (``dwa._best``'s second call: plain DWA's choice) is timed into it."""
    from swarmpath.dynamic import dwa
    from swarmpath.dynamic import simulate as sim
    from swarmpath.scenario import load_scenario

    times, calls = [], []
    original = sim.LocalPlanner.choose
    best = dwa._best

    def timed(self, *a, **k):
        calls.clear()
        t0 = time.perf_counter()
        out = original(self, *a, **k)
        times.append(time.perf_counter() - t0)
        if counterfactual is not None and len(calls) == 2:
            counterfactual.append(calls[1])
        return out

    def timed_best(terms, admissible):
        t0 = time.perf_counter()
        out = best(terms, admissible)
        calls.append(time.perf_counter() - t0)
        return out

    sim.LocalPlanner.choose = timed
    dwa._best = timed_best
    try:
        for name in ("dynamic-multi-target", "dynamic-same-target"):
            s = load_scenario(name)
            sim.fly(s, [np.array([m.start, m.goal], float) for m in s.missions], local=local)
    finally:
        sim.LocalPlanner.choose = original
        dwa._best = best
    return times


def crowded_cycles(local: str, n: int) -> list[float]:
    from swarmpath.dynamic.dwa import LocalPlanner, World
    from swarmpath.scenario import load_scenario

    s = load_scenario("dynamic-multi-target")
    lp = LocalPlanner(s, local)
    p = np.array([400.0, 380.0, 250.0])  # 20 m from obstacles[0]'s wall
    world = World(
        cyl_xy=np.array([[400.0, 300.0], [440.0, 430.0], [330.0, 420.0]]), cyl_r=np.array([60.0, 10.0, 10.0]),
        cyl_h=np.array([400.0, 400.0, 400.0]),
        sph_c=np.array([[430.0, 380.0, 250.0], [400.0, 420.0, 255.0], [370.0, 360.0, 250.0],
                        [420.0, 395.0, 250.0], [380.0, 395.0, 250.0]]),
        sph_v=np.array([[-6.0, 0.0, 0.0], [0.0, -6.0, 0.0], [4.0, 4.0, 0.0], [-10.0, 0.0, 0.0], [10.0, 0.0, 0.0]]),
        sph_r=np.array([20.0, 20.0, 20.0, 0.5, 0.5]),
    )
    state = np.array([*p, 0.0, 0.0, 12.0])
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        lp.choose(state, (0.0, 0.0), p + [80.0, 0.0, 0.0], world, goal=(900.0, 400.0, 250.0))
        times.append(time.perf_counter() - t0)
    return times


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cycles", type=int, default=500)
    args = ap.parse_args()
    flight = {"dwa": [], "idwa": []}
    crowd = {"dwa": [], "idwa": []}
    counterfactual: list[float] = []
    for _ in range(args.repeats):
        for local in ("dwa", "idwa"):
            flight[local] += flight_cycles(local, counterfactual)
            crowd[local] += crowded_cycles(local, args.cycles)
    print(f"python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} CPUs, "
          f"load average {os.getloadavg()[0]:.1f}")
    print("| measurement | planner | cycles | median ms | max ms | IDWA / DWA (median) |")
    print("|---|---|---:|---:|---:|---:|")
    for label, data in (("flight (both scenarios, straight global paths)", flight), ("crowded cycle", crowd)):
        med = {k: 1e3 * float(np.median(v)) for k, v in data.items()}
        for local in ("dwa", "idwa"):
            ratio = f"{med['idwa'] / med['dwa']:.2f}" if local == "idwa" else ""
            print(f"| {label} | {local} | {len(data[local])} | {med[local]:.2f} | {1e3 * max(data[local]):.2f} | {ratio} |")
    med = 1e3 * float(np.median(counterfactual))
    print(f"| flight: plain DWA's choice inside an IDWA cycle (the IDWA-differs count) | idwa | {len(counterfactual)} "
          f"| {med:.3f} | {1e3 * max(counterfactual):.2f} | {med / (1e3 * float(np.median(flight['idwa']))):.1%} "
          "of IDWA's median cycle |")


if __name__ == "__main__":
    main()
