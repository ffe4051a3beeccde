"""Fleet planning: fleets of 2 to 50 drones, independent plans against the fleet plan (docs/fleet.md).

    python benchmarks/fleet.py [--maps static-3,helsinki] [--kinds crossing,merging,same-goal]
                               [--sizes 2,5,10,20,50] [--runs 3] [--json FILE] [--figure FILE]
    python benchmarks/fleet.py --methods [--maps ...] [--sizes 20,50]   # the method's variants
    python benchmarks/fleet.py --fly [--scenarios dynamic-multi-target,dynamic-same-target,dynamic-crossing]

The missions (:func:`missions`), on a map's bounds (x0..x1, y0..y1), at the middle of the band:

* ``crossing``: two perpendicular streams, half the drones west to east (starts on the west
  edge, goals on the east edge, spread over the middle 70 % of the height), half south to north;
* ``merging``: starts along the west and south edges, goals on a grid 25 m apart near the
  north-east (at 80 % of the width and height): the streams converge;
* ``same-goal``: the same starts, one goal near the north-east: the drones need arrival slots.

Each point is moved to the nearest spot (rings of 5 m, up to 120 m) that is clear of every
volume by D + C + 1 m (at the mission's height), inside the bounds by 5 m and at least the
separation + 1 m from the points of its kind already placed (starts, goals), so every fleet is
valid input. Per map, kind and size: every mission's path is planned alone (``auto``, drone
i's seed child i of 0, as ``swarmpath fly`` does; timed: "paths", each of the ``--runs`` on a
fresh copy of the fleet's scenario, so the route seeding's per-scenario caches of the run
before do not apply; within a run the missions share one tangent graph, as in ``plan --fleet``), then

* independent: the paths flown at once (each leaves at its requested time, 0, after the ramp)
  at the fleet speed; pairwise conflicts (pairs closer than the separation at some instant,
  exact closest approach), minimum separation, total length, total time in the air;
* fleet: ``plan_fleet`` on the same paths (``--runs`` times: the median of its time, the
  "deconfliction"); the same measures, and the overheads against the independent plans:
  total length, total time in the air (waiting included).

For ``same-goal`` the table also gives the least time overhead any timing of these paths can
have: the arrivals, in the order of the independent ones, at least separation / speed apart.

``--methods``: the variants of the method on the same paths (timing only with holds at the
start or at every waypoint, each priority order, with and without the altitude layers).
``--fly``: the built-in dynamic scenarios flown by IDWA, the fleet plan's timed trajectories
against the independent plans flown at once: interventions of the local planner (cycles in
which the command differs from plain path following), brakes, deviation from the plan, and
the flown minimum separation (exact closest approach of the 10 Hz tracks).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import machine, table  # noqa: E402

KINDS = ("crossing", "merging", "same-goal")


# --------------------------------------------------------------------------- missions


def _clear(scenario, p, margin: float) -> bool:
    from swarmpath.airspace.volumes import Cylinder

    D = scenario.drone.diameter
    b = scenario.bounds
    if not (b.x[0] + 5 <= p[0] <= b.x[1] - 5 and b.y[0] + 5 <= p[1] <= b.y[1] - 5):
        return False
    for v in scenario.volumes:
        x0, y0, x1, y1 = v.bbox
        if not (x0 - margin - D <= p[0] <= x1 + margin + D and y0 - margin - D <= p[1] <= y1 + margin + D):
            continue
        floor, ceiling = scenario.vertical_extent(v, "decision")
        if not floor - margin <= p[2] <= ceiling + margin:
            continue
        if isinstance(v, Cylinder):
            if math.hypot(p[0] - v.center[0], p[1] - v.center[1]) <= v.radius + D + margin:
                return False
        elif float(v.footprint_distance(p[0], p[1])) <= D + margin:
            return False
    return True


def _place(scenario, wanted, taken, spacing: float):
    """The nearest point to ``wanted`` that is clear and ``spacing`` from every point ``taken``."""
    margin = scenario.drone.diameter + scenario.drone.safety_distance + 1.0
    for r in np.arange(0.0, 121.0, 5.0):
        n = 1 if r == 0 else int(max(8, 2 * math.pi * r / 5))
        for a in np.linspace(0, 2 * math.pi, n, endpoint=False):
            p = (wanted[0] + r * math.cos(a), wanted[1] + r * math.sin(a), wanted[2])
            if _clear(scenario, p, margin) and all(math.dist(p, q) >= spacing for q in taken):
                return p
    raise ValueError(f"no clear point near {wanted}")


def _spread(n: int, lo: float, hi: float):
    return np.linspace(lo, hi, n) if n > 1 else np.array([(lo + hi) / 2])


def missions(scenario, n: int, kind: str, separation: float):
    """``n`` valid missions of ``kind`` on ``scenario``'s map (module docstring)."""
    from swarmpath.scenario import Mission

    b = scenario.bounds
    z = 0.5 * (b.z[0] + b.z[1])
    x0, x1 = b.x
    y0, y1 = b.y
    W, H = x1 - x0, y1 - y0
    mx, my = 0.05 * W, 0.05 * H
    if kind == "crossing":
        na = (n + 1) // 2
        starts = [(x0 + mx, y, z) for y in _spread(na, y0 + 0.15 * H, y1 - 0.15 * H)]
        goals = [(x1 - mx, y, z) for y in _spread(na, y0 + 0.15 * H, y1 - 0.15 * H)]
        starts += [(x, y0 + my, z) for x in _spread(n - na, x0 + 0.15 * W, x1 - 0.15 * W)]
        goals += [(x, y1 - my, z) for x in _spread(n - na, x0 + 0.15 * W, x1 - 0.15 * W)]
    else:
        na = (n + 1) // 2
        starts = [(x0 + mx, y, z) for y in _spread(na, y0 + 0.1 * H, y1 - 0.3 * H)]
        starts += [(x, y0 + my, z) for x in _spread(n - na, x0 + 0.15 * W, x1 - 0.3 * W)]
        gx, gy = x0 + 0.8 * W, y0 + 0.8 * H
        if kind == "merging":
            k = int(math.ceil(math.sqrt(n)))
            goals = [(gx + 25 * (i % k) - 12.5 * (k - 1), gy + 25 * (i // k) - 12.5 * (k - 1), z) for i in range(n)]
        else:
            goals = [(gx, gy, z)] * n
    spacing = separation + 1.0
    placed_s, placed_g, out = [], [], []
    for s_, g_ in zip(starts, goals):
        s = _place(scenario, s_, placed_s + placed_g, spacing)
        placed_s.append(s)
        if kind == "same-goal":
            g = placed_g[0] if placed_g else _place(scenario, g_, placed_s, spacing)
            if not placed_g:
                placed_g.append(g)
        else:
            g = _place(scenario, g_, placed_g + placed_s, spacing)
            placed_g.append(g)
        out.append(Mission(tuple(float(v) for v in s), tuple(float(v) for v in g)))
    return scenario.replace(missions=tuple(out), moving_obstacles=())


# --------------------------------------------------------------------------- measures


def slot_bound(plan) -> float:
    """Least total waiting (s) of one goal's arrivals: in the order of the independent
    arrivals, each at least separation / speed after the one before."""
    s = plan.settings
    a = sorted(d.requested + s.ramp + d0 / s.speed for d, d0 in zip(plan.drones, _base_lengths(plan)))
    gap = s.separation / s.speed
    t, extra = -math.inf, 0.0
    for x in a:
        t = max(x, t + gap)
        extra += t - x
    return extra


def _base_lengths(plan):
    return plan._base_lengths


def measure(scenario, plans, runs: int, **fleet_kw) -> dict:
    from swarmpath.fleet.deconflict import plan_fleet

    times, plan = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        plan = plan_fleet(scenario, plans=plans, **fleet_kw)
        times.append(time.perf_counter() - t0)
    plan._base_lengths = [float(np.sum(np.linalg.norm(np.diff(p.waypoints, axis=0), axis=1))) for p in plans]
    ind = plan.independent
    s = plan.settings
    row = {
        "drones": len(plan.drones),
        "independent_conflicts": ind["conflicts"],
        "independent_min_separation": ind["min_separation"],
        "fleet_conflicts": sum("drones" in c for c in plan.conflicts),
        "fleet_min_separation": None if plan.min_separation is None else plan.min_separation["distance"],
        "deconflicted": plan.feasible,
        "independent_length": ind["total_length"],
        "fleet_length": plan.total_length,
        "length_overhead": plan.total_length / ind["total_length"] - 1.0,
        "independent_time": ind["total_time"],
        "fleet_time": plan.total_time,
        "time_overhead": plan.total_time / ind["total_time"] - 1.0,
        "max_delay": max(d.delay(s.speed) for d in plan.drones),
        "layers_used": sum(d.layer != 0 for d in plan.drones),
        "waypoint_holds": sum(sum(1 for h in d.holds if h[0] > 0) for d in plan.drones),
        "deconflict_s": statistics.median(times),
        "deconflict_runs": times,
        "reorderings": plan.restarts,
        "problem": plan.problem(),
    }
    if len(plan.slots) == 1 and len(plan.slots[0]["arrivals"]) == len(plan.drones):
        row["slot_bound_overhead"] = slot_bound(plan) / ind["total_time"]
    return row


def run_cases(maps, kinds, sizes, runs: int, methods: bool = False) -> list:
    from swarmpath.dynamic.simulate import plan_global_paths
    from swarmpath.fleet.deconflict import fleet_settings
    from swarmpath.scenario import load_scenario

    rows = []
    for name in maps:
        base = load_scenario(name)
        sep = fleet_settings(base.replace(missions=base.missions[:1])).separation
        for kind in kinds:
            for n in sizes:
                sc = missions(base, n, kind, sep)
                path_times = []
                for _ in range(runs if not methods else 1):
                    fresh = sc.replace()  # a new object: no per-scenario cache of the run before applies
                    t0 = time.perf_counter()
                    plans = plan_global_paths(fresh, "auto", 0)
                    path_times.append(time.perf_counter() - t0)
                variants = [("fleet", {})]
                if methods:
                    variants = [("timing only, waits at the start", dict(layers=0)),
                                ("timing only, holds at waypoints too", dict(layers=0, holds="waypoints")),
                                ("timing only, longest first", dict(layers=0, order="longest")),
                                ("timing + layers (default)", {}),
                                ("timing + layers, holds at waypoints too", dict(holds="waypoints")),
                                ("timing + layers, longest first", dict(order="longest"))]
                for label, kw in variants:
                    row = measure(sc, plans, 1 if methods else runs, **kw)
                    row.update(map=name, kind=kind, size=n, method=label, paths_s=statistics.median(path_times),
                               paths_runs=path_times, infeasible_paths=sum(not p.feasible for p in plans))
                    row["total_s"] = row["paths_s"] + row["deconflict_s"]
                    rows.append(row)
                    print(f"{name} {kind} {n} {label}: conflicts {row['independent_conflicts']} -> "
                          f"{row['fleet_conflicts']}, time overhead {100 * row['time_overhead']:.1f} %, "
                          f"length {100 * row['length_overhead']:.1f} %, paths {row['paths_s']:.2f} s, "
                          f"deconfliction {row['deconflict_s']:.2f} s", file=sys.stderr, flush=True)
    return rows


def _pct(x):
    return "-" if x is None else f"{100 * x:.1f}".replace("-0.0", "0.0")


def _m(x):
    return "-" if x is None else f"{x:.2f}"


def case_table(rows) -> str:
    header = ["map", "missions", "drones", "conflicts (independent)", "conflicts (fleet)", "min sep. independent (m)",
              "min sep. fleet (m)", "length overhead %", "time overhead %", "least possible %", "max delay (s)",
              "layer changes", "paths (s)", "deconfliction (s)", "total (s)"]
    body = [[r["map"], r["kind"], r["drones"], r["independent_conflicts"], r["fleet_conflicts"],
             _m(r["independent_min_separation"]), _m(r["fleet_min_separation"]), _pct(r["length_overhead"]),
             _pct(r["time_overhead"]), _pct(r.get("slot_bound_overhead")), f"{r['max_delay']:.1f}", r["layers_used"],
             f"{r['paths_s']:.2f}", f"{r['deconflict_s']:.2f}", f"{r['total_s']:.2f}"] for r in rows]
    return table(header, body)


def method_table(rows) -> str:
    header = ["map", "missions", "drones", "method", "conflicts", "length overhead %", "time overhead %",
              "max delay (s)", "waypoint holds", "layer changes", "deconfliction (s)"]
    body = [[r["map"], r["kind"], r["drones"], r["method"], r["fleet_conflicts"], _pct(r["length_overhead"]),
             _pct(r["time_overhead"]), f"{r['max_delay']:.1f}", r["waypoint_holds"], r["layers_used"],
             f"{r['deconflict_s']:.2f}"] for r in rows]
    return table(header, body)


def method_summary(rows) -> str:
    """One row per fleet, one column per variant: time overhead % (length overhead %)."""
    methods = list(dict.fromkeys(r["method"] for r in rows))
    keys = list(dict.fromkeys((r["map"], r["kind"], r["drones"]) for r in rows))
    body = []
    for key in keys:
        row = list(key)
        for m in methods:
            r = next(x for x in rows if (x["map"], x["kind"], x["drones"]) == key and x["method"] == m)
            row.append(f"{_pct(r['time_overhead'])} ({_pct(r['length_overhead'])})")
        body.append(row)
    body.append(["median", "", ""] + [
        f"{_pct(statistics.median(x['time_overhead'] for x in rows if x['method'] == m))} "
        f"({_pct(statistics.median(x['length_overhead'] for x in rows if x['method'] == m))})" for m in methods])
    return table(["map", "missions", "drones"] + [f"{m}: time % (length %)" for m in methods], body)


def targets(rows) -> str:
    fleet = [r for r in rows if r["method"] == "fleet"]
    lines = []
    bad = [r for r in fleet if r["fleet_conflicts"] or not r["deconflicted"]]
    lines.append(f"- zero conflicts in every fleet: {'met' if not bad else 'missed'} "
                 f"({len(fleet) - len(bad)} of {len(fleet)} fleets deconflicted)")
    med_len = statistics.median(r["length_overhead"] for r in fleet)
    med_time = statistics.median(r["time_overhead"] for r in fleet)
    lines.append(f"- median overhead <= 5 %: length {100 * med_len:.1f} % ({'met' if med_len <= 0.05 else 'missed'}), "
                 f"time in the air {100 * med_time:.1f} % ({'met' if med_time <= 0.05 else 'missed'}) over the "
                 f"{len(fleet)} fleets")
    for n, limit in ((20, 2.0), (50, 10.0)):
        sel = [r for r in fleet if r["drones"] == n]
        if sel:
            worst_total = max(r["total_s"] for r in sel)
            worst_dec = max(r["deconflict_s"] for r in sel)
            lines.append(f"- {n} drones <= {limit:g} s: paths + deconfliction at most {worst_total:.2f} s "
                         f"({'met' if worst_total <= limit else 'missed'}); deconfliction alone at most "
                         f"{worst_dec:.2f} s ({'met' if worst_dec <= limit else 'missed'})")
    return "\n".join(lines)


def figure(rows, path) -> None:
    """Three panels against the number of drones: conflicting pairs (independent solid, fleet
    dotted), the fleet's extra time in the air, and the time taken (deconfliction solid, with
    the paths dashed)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fleet = [r for r in rows if r["method"] == "fleet"]
    fig = Figure(figsize=(13, 4.4))
    axes = fig.subplots(1, 3)
    markers = {"crossing": "o", "merging": "s", "same-goal": "^"}
    colors = {"static-3": "tab:blue", "helsinki": "tab:orange"}
    sizes = sorted({r["drones"] for r in fleet})
    for (m, k) in sorted({(r["map"], r["kind"]) for r in fleet}):
        sel = sorted((r for r in fleet if r["map"] == m and r["kind"] == k), key=lambda r: r["drones"])
        n = [r["drones"] for r in sel]
        style = dict(marker=markers[k], color=colors.get(m))
        axes[0].plot(n, [r["independent_conflicts"] for r in sel], linestyle="-", label=f"{m} {k}", **style)
        axes[0].plot(n, [r["fleet_conflicts"] for r in sel], linestyle=":", alpha=0.5, **style)
        axes[1].plot(n, [100 * r["time_overhead"] for r in sel], linestyle="-", label=f"{m} {k}", **style)
        axes[2].plot(n, [r["deconflict_s"] for r in sel], linestyle="-", **style)
        axes[2].plot(n, [r["total_s"] for r in sel], linestyle="--", alpha=0.45, **style)
    axes[0].set_yscale("symlog", linthresh=1)
    axes[0].set_ylim(bottom=0)
    axes[0].set(ylabel="conflicting pairs", title="conflicts: independent (solid), fleet (dotted)")
    axes[1].axhline(5, color="grey", linewidth=0.8)
    axes[1].set(ylabel="%", title="fleet's time in the air over the independent plans")
    axes[2].set_yscale("log")
    axes[2].set(ylabel="s", title="deconfliction (solid); with the paths (dashed)")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xticks(sizes)
        ax.set_xticklabels([str(x) for x in sizes])
        ax.minorticks_off() if ax is not axes[2] else None
        ax.set_xlabel("drones")
        ax.grid(True, alpha=0.3)
    axes[2].xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


# --------------------------------------------------------------------------- flights


def fly_rows(names) -> list:
    from swarmpath.dynamic.simulate import plan_global_paths
    from swarmpath.fleet.deconflict import plan_fleet
    from swarmpath.fleet.flight import fly_fleet, fly_independent
    from swarmpath.scenario import load_scenario

    rows = []
    for name in names:
        sc = load_scenario(name)
        plans = plan_global_paths(sc, "auto", 0)
        plan = plan_fleet(sc, plans=plans)
        for label, flight in (("independent", fly_independent(sc, [p.waypoints for p in plans], plan.settings.separation)),
                              ("fleet", fly_fleet(sc, plan))):
            ds = flight["drones"]
            sch = [d["schedule"] for d in ds]
            f = flight["fleet"]
            rows.append({
                "scenario": name, "plans": label,
                "planned_conflicts": plan.independent["conflicts"] if label == "independent" else
                sum("drones" in c for c in plan.conflicts),
                "planned_sphere_conflicts": plan.independent["sphere_conflicts"] if label == "independent" else
                sum("sphere" in c for c in plan.conflicts),
                "success": sum(d["status"] == "success" for d in ds), "drones": len(ds),
                "interventions": sum(s["interventions"] for s in sch), "decisions": sum(s["decisions"] for s in sch),
                "brakes": sum(s["brakes"] for s in sch),
                "max_deviation": max((s.get("max_deviation") for s in sch if s.get("max_deviation") is not None),
                                     default=None),
                "median_deviation": statistics.median(s["median_deviation"] for s in sch)
                if all("median_deviation" in s for s in sch) else None,
                "min_separation": f["min_separation"]["distance"] if f["min_separation"] else None,
                "pairs_closer": f["pairs_closer"],
                "sphere_margin": f["sphere_margin"]["margin"] if f["sphere_margin"] else None,
                "min_clearance": min(d["min_clearance"] for d in ds if d["min_clearance"] is not None),
                "mean_time_to_goal": statistics.mean(d["time_to_goal"] for d in ds if d["time_to_goal"] is not None),
            })
            print(f"{name} {label}: {rows[-1]}", file=sys.stderr, flush=True)
    return rows


def fly_table(rows) -> str:
    header = ["scenario", "plans", "planned conflicts (pairs, spheres)", "reached goal", "interventions (% cycles)",
              "brakes", "deviation from plan: median, max (m)", "flown min separation (m)", "pairs closer than 22 m",
              "flown sphere margin (m)", "mean time to goal (s)"]
    body = []
    for r in rows:
        dev = "-" if r["max_deviation"] is None else f"{r['median_deviation']:.1f}, {r['max_deviation']:.1f}"
        body.append([r["scenario"], r["plans"], f"{r['planned_conflicts']}, {r['planned_sphere_conflicts']}",
                     f"{r['success']}/{r['drones']}",
                     f"{r['interventions']}/{r['decisions']} ({100 * r['interventions'] / r['decisions']:.1f})",
                     r["brakes"], dev, _m(r["min_separation"]), r["pairs_closer"], _m(r["sphere_margin"]),
                     f"{r['mean_time_to_goal']:.1f}"])
    return table(header, body)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--maps", default="static-3,helsinki")
    ap.add_argument("--kinds", default=",".join(KINDS))
    ap.add_argument("--sizes", default=None, help="default 2,5,10,20,50 (--methods: 20,50)")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--methods", action="store_true")
    ap.add_argument("--fly", action="store_true")
    ap.add_argument("--scenarios", default="dynamic-multi-target,dynamic-same-target,dynamic-crossing")
    ap.add_argument("--json", metavar="FILE")
    ap.add_argument("--figure", metavar="FILE")
    args = ap.parse_args(argv)
    import subprocess

    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                            cwd=Path(__file__).parent).stdout.strip()
    print(f"machine: {machine()}; commit {commit}; load average {', '.join(f'{x:.1f}' for x in _load())}")
    out: dict = {}
    if args.fly:
        rows = fly_rows(args.scenarios.split(","))
        print(fly_table(rows))
        out["fly"] = rows
    else:
        sizes = [int(x) for x in (args.sizes or ("20,50" if args.methods else "2,5,10,20,50")).split(",")]
        rows = run_cases(args.maps.split(","), args.kinds.split(","), sizes, args.runs, methods=args.methods)
        print(method_table(rows) if args.methods else case_table(rows))
        if args.methods:
            print()
            print(method_summary(rows))
        if not args.methods:
            print()
            print(targets(rows))
            if args.figure:
                figure(rows, args.figure)
                print(f"wrote {args.figure}")
        out["rows"] = rows
    print(f"load average after: {', '.join(f'{x:.1f}' for x in _load())}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1, default=float) + "\n", encoding="utf-8")
    return 0


def _load():
    import os

    try:
        return os.getloadavg()
    except OSError:
        return (float("nan"),) * 3


if __name__ == "__main__":
    sys.exit(main())
