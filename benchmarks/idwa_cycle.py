"""Per-cycle compute time of the local planner for one drone, DWA and IDWA side by side.

    python benchmarks/idwa_cycle.py [--repeats 3] [--cycles 500]
    python benchmarks/idwa_cycle.py --city 450 [--repeats 1] [--city-seed 0] [--city-time 400]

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

``--city N`` times a city instead: N polygon buildings (random rectangles, slightly rotated,
two to a block of a street grid, 80 m blocks and 30 m streets, roofs 10-150 m high, some below
the drones' 60 m: flown over), three drones flying hand-made global paths along the streets
(turns included) in a band of z 20-120 m. Every cycle of every drone is timed, DWA and IDWA
interleaved, with the number of buildings in the planner's reach per cycle.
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


def city_scenario(n: int, seed: int = 0, pitch: float = 110.0, street: float = 30.0, time_limit: float = 400.0):
    """A street grid with ``n`` rectangular buildings (two per block) and three drones'
    global paths along the streets: ``(scenario, paths)``."""
    import math

    from swarmpath.scenario import parse_scenario

    rng = np.random.default_rng(seed)
    nb = max(2, int(math.ceil(math.sqrt(n / 2))))
    block = pitch - street
    lines = [f'name = "city-{n}"', f'description = "{n} random rectangular buildings on a street grid"',
             "[bounds]", f"x = [0, {nb * pitch:g}]", f"y = [0, {nb * pitch:g}]", "z = [20, 120]",
             "[drone]", "diameter = 1.0", "safety_distance = 10.0"]
    # street centre lines at multiples of the pitch; every path turns at least once
    a, b, c = 1, max(1, nb // 2), nb - 1
    routes = [((0, a), (c, a), (c, nb)), ((0, c), (b, c), (b, a + 1), (nb, a + 1)), ((a, 0), (a, nb))]
    paths = []
    for r in routes:
        pts = np.array([[i * pitch, j * pitch, 60.0] for i, j in r])
        pts = pts[np.r_[True, np.any(np.diff(pts, axis=0) != 0, axis=1)]]
        paths.append(pts)
        lines += ["[[missions]]", f"start = {pts[0].tolist()}", f"goal = {pts[-1].tolist()}"]
    count = 0
    for i in range(nb):
        for j in range(nb):
            for half in range(2):
                if count == n:
                    break
                count += 1
                # a rectangle in half a block, turned by up to 0.25 rad, shrunk until it fits
                x0, y0 = street / 2 + i * pitch, street / 2 + j * pitch + half * block / 2
                w, d = rng.uniform(0.4, 0.95) * block, rng.uniform(0.4, 0.9) * block / 2
                ang = rng.uniform(-0.25, 0.25)
                centre = np.array([x0 + block / 2, y0 + block / 4])
                rot = np.array([[math.cos(ang), -math.sin(ang)], [math.sin(ang), math.cos(ang)]])
                corners = (np.array([[-w, -d], [w, -d], [w, d], [-w, d]]) / 2) @ rot.T
                half_size = np.abs(corners).max(axis=0)
                k = min(1.0, (block / 2 - 1) / half_size[0], (block / 4 - 1) / half_size[1])
                pts = centre + k * corners
                lines += ["[[obstacles]]", "polygon = [" + ", ".join(f"[{x:.2f}, {y:.2f}]" for x, y in pts) + "]",
                          f"height = {rng.uniform(10, 150):.1f}"]
    lines += ["[dynamics]", f"time_limit = {time_limit:g}"]
    return parse_scenario("\n".join(lines) + "\n", source=f"city-{n}.toml"), paths


def city_cycles(local: str, scenario, paths) -> "tuple[list[float], list[int], list[str]]":
    """Every cycle's time, the buildings in reach at every cycle, and each drone's status."""
    from swarmpath.dynamic import simulate as sim

    times, near = [], []
    choose, relevant = sim.LocalPlanner.choose, sim.LocalPlanner.relevant

    def timed(self, *a, **k):
        t0 = time.perf_counter()
        out = choose(self, *a, **k)
        times.append(time.perf_counter() - t0)
        return out

    def counted(self, *a, **k):
        out = relevant(self, *a, **k)
        near.append(len(out.prisms))
        return out

    sim.LocalPlanner.choose, sim.LocalPlanner.relevant = timed, counted
    try:
        flight = sim.fly(scenario, paths, local=local)
    finally:
        sim.LocalPlanner.choose, sim.LocalPlanner.relevant = choose, relevant
    return times, near, [d["status"] for d in flight["drones"]]


def city_main(args) -> None:
    scenario, paths = city_scenario(args.city, args.city_seed, time_limit=args.city_time)
    times = {"dwa": [], "idwa": []}
    near = {"dwa": [], "idwa": []}
    status = {"dwa": [], "idwa": []}
    for _ in range(args.repeats):
        for local in ("dwa", "idwa"):
            t, n, st = city_cycles(local, scenario, paths)
            times[local] += t
            near[local] += n
            status[local] += st
    print(f"python {platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} CPUs, "
          f"load average {os.getloadavg()[0]:.1f}")
    print(f"city: {len(scenario.prisms)} buildings, {sum(len(p.edges) for p in scenario.prisms)} edges, "
          f"{len(paths)} drones, seed {args.city_seed}")
    print("| measurement | planner | cycles | buildings in reach (median, max) | median ms | p95 ms | max ms "
          "| flights |")
    print("|---|---|---:|---:|---:|---:|---:|---|")
    for local in ("dwa", "idwa"):
        t = 1e3 * np.array(times[local])
        flights = ", ".join(f"{k} {status[local].count(k)}" for k in ("success", "collision", "timeout")
                            if status[local].count(k))
        print(f"| city flight | {local} | {len(t)} | {np.median(near[local]):.0f}, {max(near[local])} "
              f"| {np.median(t):.2f} | {np.percentile(t, 95):.2f} | {t.max():.2f} | {flights} |")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cycles", type=int, default=500)
    ap.add_argument("--city", type=int, default=0, metavar="N",
                    help="time flights through a city of N polygon buildings instead")
    ap.add_argument("--city-seed", type=int, default=0)
    ap.add_argument("--city-time", type=float, default=400.0, help="the city flights' time limit (s)")
    args = ap.parse_args(argv)
    if args.city:
        return city_main(args)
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
