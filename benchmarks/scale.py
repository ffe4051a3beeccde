"""Scale: the default plan on maps of 10 to 2,000 cylinders and in a city, each run in a fresh process.

    python benchmarks/scale.py [--sizes 10,100,200,500,1000,2000] [--runs 5] [--cities helsinki,helsinki-low]
                               [--paper static-1,static-2,static-3] [--baseline NAME=SRC] [--ompl-runs 3]
                               [--json FILE] [--figure FILE]
    python benchmarks/scale.py --best-known [--maps cyl-100,cyl-500,helsinki,helsinki-low] [--bitstar 10]
                               [--only seeds,auto,polish,bitstar]

The maps:

* ``cyl-K``: static-3's box, mission, drone and cost (bounds 0..1000 x 0..1000, band z 50..250,
  start (200, 100, 150), goal (800, 800, 150), D = 1, C = 10) with K cylinders of height 400
  (taller than the band: flown around, never over) and radius ``65 sqrt(10 / K)`` m, so the
  share of the map they cover stays that of static-3's ten; centres uniform at random from
  a fixed seed (``numpy.random.default_rng([2026, K])``), none within ``R + D + C + 5`` m of the
  start or the goal (so both lie outside every danger band). Cylinders may overlap.
* ``helsinki``: the built-in (384 OpenStreetMap buildings, band 15-60 m above the ground).
* ``helsinki-low``: the same text (``builtin_text("helsinki", absolute_paths=True)``) with the
  band lowered to z = [10, 45]: most buildings now stand in the band and must be flown around.
* ``static-1``, ``static-2``, ``static-3``: the paper's scenarios, to check they are no slower.

Per map and run (seed = run index), ``swarmpath.plan(map, seed=s)`` (algorithm auto, 1,000
evaluations, waypoints chosen automatically) runs in a FRESH Python process (this script
with ``--child``), so neither warm imports nor the route seeding's per-process caches
(``swarmpath.routes._LAYERS`` and the like, keyed by the scenario object) flatter it. The
child times ``import swarmpath`` and the scenario's loading apart, then the plan, and splits
the plan's wall time into phases by wrapping functions as their modules are imported (an
import hook, so nothing is imported earlier than the plan would import it): route seeding
(``swarmpath.routes.waypoints_needed``, which builds the first layer's tangent graph when
plan() picks the number of waypoints, ``seed_routes`` and ``scored_candidates`` less the
cost inside them), refinement (``swarmpath.refine.cma_refine`` less the cost inside it: the
CMA-ES generations, and the engine's import on a first plan), the cost (every
``PathCost.__call__``: the compiled kernel), ``PathCost`` set-up, the final ``breakdown``
(numpy reference), and the rest ("other": mostly the lazy imports of the planner and the
route seeding on a first plan). Each time is exclusive (a phase's clock stops while a nested
one runs). Then, in the same process, a second plan with the same seed on a freshly loaded
copy of the map ("warm": imports done, no cache of the first plan applies): the same result,
without the first call's imports. Peak memory: ``resource.getrusage(RUSAGE_SELF).ru_maxrss`` of the child after its first
plan, and of a bare ``import swarmpath`` + load process for reference.

``--baseline NAME=SRC`` times the paper's scenarios once more with ``PYTHONPATH=SRC`` (the
``src`` folder of another checkout with its extension built, e.g. main before the route
seeding rewrite), interleaved run by run with this checkout's.

OMPL (``pip install ompl``, when installed): BIT* and RRT* (benchmarks/_quality.py
``ompl_plan``, the cost's collision model, cylinders and polygons, motions checked exactly by
the cost's rule for a segment: ``exact_motions=True``) get the median wall time of auto's
first plans on that map as their time limit, ``--ompl-runs`` seeds; each path is scored with
``PathCost`` resampled by arc length to the number of free waypoints auto planned with, and
as returned (its own vertices).

Best-known costs (``--best-known``): benchmarks/best_known.py's searches that apply (CMA-ES
from the route seeds of the three best classes, auto with 20,000 evaluations and three
seeds, CMA-ES polishing, BIT* 10 s + CMA-ES) with the default plan's number of waypoints;
the best feasible path is kept in benchmarks/data/scale_best_known.json (a rerun keeps the
better entry), and the default plans' gaps to it are reported.

Prints Markdown tables (medians and min-max over the runs) and the targets met / missed;
``--json FILE`` writes the raw rows, ``--figure FILE`` the log-log figure
(swarmpath.viz.scale).
"""

from __future__ import annotations

# Only these before a child's plan is timed: every other module the plan needs (json, re,
# tempfile, ...) it must import itself, as in a user's process. The parent imports the rest.
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

SIZES = (10, 100, 200, 500, 1000, 2000)
CITIES = ("helsinki", "helsinki-low")
PAPER = ("static-1", "static-2", "static-3")
BEST_KNOWN = os.path.join(HERE, "data", "scale_best_known.json")
BEST_KNOWN_MAPS = ("cyl-100", "cyl-500", "helsinki", "helsinki-low")
BEST_KNOWN_GROUPS = ("seeds", "auto", "polish", "bitstar")  # benchmarks/best_known.py's searches that apply
SEED = 2026
LOW_BAND = (10, 45)
# what docs/quality.md reports for auto at 1,000 evaluations (median wall ms, in-process, warm)
DOCUMENTED_WARM_MS = {"static-1": 76.8, "static-2": 70.1, "static-3": 70.9}
SLOWER = 1.10  # "no slower than before": a median at most 10 % above the baseline's (the noise here)


# --------------------------------------------------------------------------- the maps


def cylinder_toml(k: int, seed: int = SEED) -> str:
    """The TOML text of ``cyl-K`` (module docstring)."""
    import numpy as np

    rng = np.random.default_rng([seed, k])
    r = 65.0 * math.sqrt(10.0 / k)
    ends = np.array([[200.0, 100.0], [800.0, 800.0]])
    keep = r + 1.0 + 10.0 + 5.0  # R + D + C + 5 m
    centres = []
    while len(centres) < k:
        p = rng.uniform(0.0, 1000.0, 2)
        if np.min(np.hypot(*(ends - p).T)) > keep:
            centres.append(p)
    lines = [f'name = "cyl-{k}"',
             f'description = "benchmarks/scale.py: {k} cylinders of radius {r:.2f} m, seed [{seed}, {k}]"',
             "[bounds]", "x = [0, 1000]", "y = [0, 1000]", "z = [50, 250]",
             "[drone]", "diameter = 1.0", "safety_distance = 10.0",
             "[[missions]]", "start = [200, 100, 150]", "goal = [800, 800, 150]"]
    for x, y in centres:
        lines += ["[[obstacles]]", f"center = [{x:.3f}, {y:.3f}]", f"radius = {r:.4f}", "height = 400"]
    lines += ["[cost]", "weights = [10, 18, 1, 5]", "radar_constant = 100", "infeasible_penalty = 1e4"]
    return "\n".join(lines) + "\n"


def helsinki_low_toml() -> str:
    import re

    from swarmpath.scenario import builtin_text

    text = builtin_text("helsinki", absolute_paths=True)
    out, n = re.subn(r"(?m)^z = \[15, 60\]", f"z = [{LOW_BAND[0]}, {LOW_BAND[1]}]", text)
    if n != 1:
        raise SystemExit("helsinki-low: the built-in helsinki's band line 'z = [15, 60]' was not found")
    out = out.replace('name = "helsinki"', 'name = "helsinki-low"', 1)
    return out.replace("15-60 m above the ground", f"{LOW_BAND[0]}-{LOW_BAND[1]} m above the ground", 1)


def load_map(name: str, fresh: bool = False):
    """The Scenario of a map name (module docstring); ``fresh``: a new object even for a built-in
    (``load_scenario`` keeps one per process), so no per-scenario cache of an earlier plan
    applies to it."""
    import swarmpath
    from swarmpath.scenario import builtin_text, parse_scenario

    if name.startswith("cyl-"):
        return parse_scenario(cylinder_toml(int(name[4:])), source=name)
    if name == "helsinki-low":
        return parse_scenario(helsinki_low_toml(), source=name)
    if fresh:
        return parse_scenario(builtin_text(name, absolute_paths=True), source=name)
    return swarmpath.load_scenario(name)


def map_size(name: str) -> "int | None":
    return int(name[4:]) if name.startswith("cyl-") else None


# --------------------------------------------------------------------------- the child process


class _Clock:
    """Exclusive wall time per phase: a phase's clock stops while a nested phase runs."""

    def __init__(self) -> None:
        self.excl: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self.cost_in: dict[str, float] = {}  # inclusive cost time by the phase that called it
        self.rows = 0
        self.stack: list = []

    def reset(self) -> None:
        self.__init__()

    def wrap(self, name: str, fn):
        def timed(*args, **kwargs):
            now = time.perf_counter()
            if self.stack:
                parent = self.stack[-1]
                self.excl[parent[0]] = self.excl.get(parent[0], 0.0) + now - parent[1]
            self.stack.append([name, now])
            start = now
            try:
                return fn(*args, **kwargs)
            finally:
                end = time.perf_counter()
                _, t = self.stack.pop()
                self.excl[name] = self.excl.get(name, 0.0) + end - t
                self.calls[name] = self.calls.get(name, 0) + 1
                if name == "cost":
                    where = self.stack[-1][0] if self.stack else "plan"
                    self.cost_in[where] = self.cost_in.get(where, 0.0) + end - start
                    self.rows += len(args[1]) if len(args) > 1 else 0
                if self.stack:
                    self.stack[-1][1] = end

        timed.__name__, timed.__doc__, timed.__wrapped__ = fn.__name__, fn.__doc__, fn
        return timed


CLOCK = _Clock()


def _patch_routes(m) -> None:
    for fn, phase in (("waypoints_needed", "waypoints_needed"), ("seed_routes", "seed_routes"),
                      ("scored_candidates", "scoring")):
        if hasattr(m, fn):  # an older checkout may lack one
            setattr(m, fn, CLOCK.wrap(phase, getattr(m, fn)))


def _patch_refine(m) -> None:
    m.cma_refine = CLOCK.wrap("refinement", m.cma_refine)


def _patch_cost(m) -> None:
    pc = m.PathCost
    pc.__call__ = CLOCK.wrap("cost", pc.__call__)
    pc.__init__ = CLOCK.wrap("cost_setup", pc.__init__)
    pc.breakdown = CLOCK.wrap("breakdown", pc.breakdown)


PATCHES = {"swarmpath.routes": _patch_routes, "swarmpath.refine": _patch_refine, "swarmpath.cost": _patch_cost}


class _PatchOnImport:
    """A meta path finder that wraps a module's functions right after the module is executed,
    when the plan imports it (the other finders find it)."""

    def __init__(self, patches: dict) -> None:
        self.patches = dict(patches)

    def find_spec(self, name, path, target=None):
        if name not in self.patches:
            return None
        for finder in sys.meta_path:
            if finder is self or not hasattr(finder, "find_spec"):
                continue
            spec = finder.find_spec(name, path, target)
            if spec is not None:
                break
        else:
            return None
        patch = self.patches.pop(name)
        real = spec.loader.exec_module

        def exec_module(module):
            real(module)
            patch(module)

        spec.loader.exec_module = exec_module
        return spec


def _phases(plan_s: float) -> dict:
    e = CLOCK.excl
    seeding = e.get("waypoints_needed", 0.0) + e.get("seed_routes", 0.0) + e.get("scoring", 0.0)
    named = seeding + sum(e.get(k, 0.0) for k in ("refinement", "cost", "cost_setup", "breakdown"))
    return {
        "seeding_s": seeding,
        "waypoints_needed_s": e.get("waypoints_needed", 0.0),
        "seed_routes_s": e.get("seed_routes", 0.0),
        "scoring_s": e.get("scoring", 0.0),  # scored_candidates less its cost calls
        "refinement_s": e.get("refinement", 0.0),
        "cost_s": e.get("cost", 0.0),
        "cost_in_scoring_s": CLOCK.cost_in.get("scoring", 0.0),
        "cost_in_refinement_s": CLOCK.cost_in.get("refinement", 0.0),
        "cost_calls": CLOCK.calls.get("cost", 0),
        "cost_rows": CLOCK.rows,
        "setup_s": e.get("cost_setup", 0.0),
        "breakdown_s": e.get("breakdown", 0.0),
        "other_s": plan_s - named,
    }


def child(name: str, seed: int, bare: bool, warm: bool) -> dict:
    """One fresh process: import, load, (plan, warm plan); the row as a dict."""
    import resource

    def rss_mib() -> float:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux

    sys.meta_path.insert(0, _PatchOnImport(PATCHES))
    t0 = time.perf_counter()
    import swarmpath

    t1 = time.perf_counter()
    scenario = load_map(name)
    t2 = time.perf_counter()
    for mod, patch in PATCHES.items():  # already imported by the loading: patched now
        if mod in sys.modules:
            patch(sys.modules[mod])
    row = {"map": name, "seed": seed, "source": os.path.dirname(os.path.dirname(swarmpath.__file__)),
           "import_s": t1 - t0, "load_s": t2 - t1, "rss_loaded_mib": rss_mib(),
           "volumes": len(scenario.volumes)}
    if bare:
        return row
    before = set(sys.modules)
    CLOCK.reset()
    c3, t3 = time.process_time(), time.perf_counter()
    result = swarmpath.plan(scenario, seed=seed)
    t4, c4 = time.perf_counter(), time.process_time()
    row.update(plan_s=t4 - t3, plan_cpu_s=c4 - c3, optimizer_s=float(result.seconds), **_phases(t4 - t3))
    row.update(rss_peak_mib=rss_mib(), feasible=bool(result.feasible), cost=float(result.cost.total),
               free_waypoints=int(result.waypoints.shape[0] - 2), evaluations=int(result.evaluations),
               route_exists=result.route_exists, length=float(result.cost.length),
               imported=len(set(sys.modules) - before))
    if warm:  # a fresh copy of the map: the route seeding's per-scenario caches (layers, graphs) miss
        copy = load_map(name, fresh=True)
        CLOCK.reset()
        c5, t5 = time.process_time(), time.perf_counter()
        again = swarmpath.plan(copy, seed=seed)
        t6, c6 = time.perf_counter(), time.process_time()
        row["warm"] = {"plan_s": t6 - t5, "plan_cpu_s": c6 - c5, **_phases(t6 - t5),
                       "same_cost": float(again.cost.total) == row["cost"]}
    return row


# --------------------------------------------------------------------------- the parent


ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def spawn(name: str, seed: int, bare: bool = False, src: "str | None" = None) -> dict:
    import json
    import subprocess

    cmd = [sys.executable, os.path.abspath(__file__), "--child", name, "--seed", str(seed)]
    cmd += ["--bare"] if bare else ["--warm"]
    env = dict(ENV, PYTHONPATH=src) if src else ENV
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr}")
    row = json.loads(proc.stdout.strip().splitlines()[-1])
    expected = os.path.realpath(src) if src else None
    source = os.path.realpath(row.pop("source"))
    if src and source != expected:  # the baseline's swarmpath must be the one planning
        raise SystemExit(f"--baseline: the child imported swarmpath from {source}, not {expected}")
    row["process_s"] = wall
    return row


def checkout() -> str:
    """This checkout's commit, and whether src/ has uncommitted changes (the numbers are theirs too)."""
    import subprocess

    root = os.path.dirname(HERE)
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True, text=True,
                              check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "src"], cwd=root, capture_output=True,
                               text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "not a git checkout"
    return head + (" with uncommitted changes in src/" if dirty else "")


def med(xs):
    import statistics

    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else math.nan


def span(xs, fmt="{:.3f}") -> str:
    import statistics

    xs = [x for x in xs if x is not None and math.isfinite(x)]
    if not xs:
        return "-"
    return f"{fmt.format(statistics.median(xs))} ({fmt.format(min(xs))}-{fmt.format(max(xs))})"


def slope(points) -> "float | None":
    """Least-squares slope of log t against log K."""
    pts = [(math.log(k), math.log(t)) for k, t in points if t > 0]
    if len(pts) < 2:
        return None
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    return sum((x - mx) * (y - my) for x, y in pts) / sxx if sxx > 0 else None


def gap(cost: float, feasible: bool, best: "float | None") -> "float | None":
    if best is None:
        return None
    return 100.0 * (cost - best) / best if feasible else math.inf


def fmt_gap(g) -> str:
    return "-" if g is None else ("inf" if not math.isfinite(g) else f"{g:.2f}")


def load_best() -> dict:
    import json

    if not os.path.exists(BEST_KNOWN):
        return {}
    with open(BEST_KNOWN, encoding="utf-8") as fh:
        return json.load(fh).get("scenarios", {})


def scenario_hash(scenario) -> str:
    """SHA-1 of the map's TOML, with the built-ins' folder (where a city's OpenStreetMap file
    lies) written as ``<builtin>``: the same digest from any checkout or install."""
    import hashlib

    from swarmpath.scenario import _BUILTIN_DIR

    text = scenario.to_toml().replace(_BUILTIN_DIR.resolve().as_posix(), "<builtin>")
    return hashlib.sha1(text.encode()).hexdigest()


def run_ompl(names, rows_by_map, runs: int, best: dict, log):
    """BIT* and RRT* at auto's median first-plan wall time per map."""
    import numpy as np

    import _quality as Q
    from swarmpath.cost import PathCost

    out = []
    rng = np.random.default_rng(0)
    for name in names:
        rows = rows_by_map[name]
        seconds = med([r["plan_s"] for r in rows])
        n = rows[0]["free_waypoints"]
        scenario = load_map(name)
        cost = PathCost(scenario, waypoints=n)
        valid = Q.validity_checker(scenario, 0.05)
        b = scenario.bounds
        states = np.column_stack([rng.uniform(*b.x, 5000), rng.uniform(*b.y, 5000), rng.uniform(*b.z, 5000)])
        t0 = time.perf_counter()
        for s in states:
            valid(s)
        check_us = 1e6 * (time.perf_counter() - t0) / len(states)
        clear = Q.motion_checker(scenario, 0.05)
        heading = rng.uniform(0, 2 * math.pi, len(states))
        ends = states + 100.0 * np.column_stack([np.cos(heading), np.sin(heading), np.zeros(len(states))])
        t0 = time.perf_counter()
        for a, e in zip(states[:1000], ends[:1000]):
            clear(a, e)
        motion_us = 1e6 * (time.perf_counter() - t0) / 1000
        for planner in ("BITstar", "RRTstar"):
            for seed in range(runs):
                pts, wall = Q.ompl_plan(scenario, planner, seconds, seed, exact_motions=True)
                row = {"map": name, "planner": planner, "seed": seed, "time_limit_s": seconds, "wall_s": wall,
                       "free_waypoints": n, "check_us": check_us, "motion_us": motion_us, "solved": pts is not None}
                if pts is not None:
                    res = cost.breakdown_of_path(Q.resample(pts, n))
                    raw = cost.breakdown_of_path(pts)
                    row.update(cost=float(res.total), feasible=bool(res.feasible), length=float(res.length),
                               raw_cost=float(raw.total), raw_feasible=bool(raw.feasible), vertices=len(pts))
                out.append(row)
            log(f"{name} {planner} done")
    return out


def main(argv=None) -> None:
    import argparse
    import json
    from pathlib import Path

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default=",".join(map(str, SIZES)), help="cylinder counts K (comma-separated; '' none)")
    ap.add_argument("--cities", default=",".join(CITIES), help="helsinki, helsinki-low (comma-separated; '' none)")
    ap.add_argument("--paper", default=",".join(PAPER), help="the paper's scenarios to check ('' none)")
    ap.add_argument("--runs", type=int, default=5, help="fresh processes per map (seeds 0..runs-1)")
    ap.add_argument("--baseline", metavar="NAME=SRC", help="also time the paper's scenarios with PYTHONPATH=SRC")
    ap.add_argument("--ompl-runs", type=int, default=3, help="BIT* and RRT* runs per map (0: none)")
    ap.add_argument("--json", help="write the raw rows here")
    ap.add_argument("--figure", help="write the log-log figure here (PNG)")
    ap.add_argument("--best-known", action="store_true", help="search the best-known costs of --maps instead")
    ap.add_argument("--maps", default=",".join(BEST_KNOWN_MAPS), help="with --best-known: the maps")
    ap.add_argument("--bitstar", type=float, default=10.0, help="with --best-known: BIT* seconds (0: skip)")
    ap.add_argument("--only", default=",".join(BEST_KNOWN_GROUPS),
                    help="with --best-known: benchmarks/best_known.py's searches to run (default: %(default)s)")
    args = ap.parse_args(argv)
    if args.best_known:
        best_known_search([m for m in args.maps.split(",") if m], args.bitstar, argv,
                          tuple(g for g in args.only.split(",") if g))
        return
    if args.runs < 1:
        ap.error("--runs must be at least 1")
    baseline = None
    if args.baseline:
        label, sep, src = args.baseline.partition("=")
        if not sep or not Path(src, "swarmpath", "__init__.py").is_file():
            ap.error(f"--baseline {args.baseline}: expected NAME=SRC, SRC a folder holding swarmpath/")
        baseline = (label, str(Path(src).resolve()))
    sizes = [int(k) for k in args.sizes.split(",") if k]
    cities = [c for c in args.cities.split(",") if c]
    paper = [p for p in args.paper.split(",") if p]
    for c in cities:
        if c not in CITIES:
            ap.error(f"--cities: unknown city {c!r}; choose from {', '.join(CITIES)}")
    maps = [f"cyl-{k}" for k in sizes] + cities + paper
    versions = [("this", None)] + ([baseline] if baseline else [])
    log = lambda m: print(m, file=sys.stderr, flush=True)  # noqa: E731
    from _common import machine

    # untimed: Python's bytecode cache written for what the maps import
    for name in dict.fromkeys([maps[0]] + cities + paper[:1]):
        for label, src in versions if name in paper else versions[:1]:
            spawn(name, 0, src=src)
    load_before = os.getloadavg()
    t_start = time.perf_counter()
    rows: dict = {}
    bare: dict = {}
    for run in range(args.runs):  # interleaved: every map (and version) once per round
        for name in maps:
            for label, src in versions if name in paper else versions[:1]:
                rows.setdefault((name, label), []).append(spawn(name, run, src=src))
            bare.setdefault(name, []).append(spawn(name, run, bare=True))
        log(f"round {run + 1}/{args.runs} done ({time.perf_counter() - t_start:.0f} s)")
    load_after = os.getloadavg()
    best = load_best()
    this = {name: rows[(name, "this")] for name in maps}
    ompl = []
    from _quality import ompl_available

    with_ompl = args.ompl_runs > 0 and ompl_available()
    if with_ompl:
        ompl = run_ompl([m for m in maps if m not in paper], this, args.ompl_runs, best, log)
    report = build_report(maps, sizes, cities, paper, rows, bare, ompl, best, versions, args)
    header = (f"Machine: {machine()}; commit {checkout()}; load average {load_before[0]:.2f} before the timed rounds, "
              f"{load_after[0]:.2f} after; {args.runs} fresh processes per map; OMPL "
              + ("not installed (pip install ompl): its part is skipped" if args.ompl_runs > 0 and not with_ompl
                 else f"{args.ompl_runs} runs per planner and map" if with_ompl else "not run (--ompl-runs 0)"))
    print(header + "\n")
    print(report["text"])
    if args.json:
        raw = {"machine": machine(), "commit": checkout(), "load": [load_before[0], load_after[0]],
               "command": "python benchmarks/scale.py " + " ".join(argv if argv is not None else sys.argv[1:]),
               "rows": [r | {"version": label} for (n, label), rs in rows.items() for r in rs],
               "bare": [r for rs in bare.values() for r in rs], "ompl": ompl, "targets": report["targets"],
               "summary": report["summary"]}
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(raw, fh, indent=1, default=lambda v: None)
    if args.figure:
        from swarmpath.viz.scale import save_scale_figure

        save_scale_figure(report["summary"], args.figure)
        log(f"wrote {args.figure}")


def build_report(maps, sizes, cities, paper, rows, bare, ompl, best, versions, args) -> dict:
    import statistics

    from _common import table

    text = []
    summary = {"sizes": [], "cities": [], "ompl": {}}
    this = {name: rows[(name, "this")] for name in maps}
    timing_rows, result_rows = [], []
    for name in maps:
        rs = this[name]
        warm = [r.get("warm", {}) for r in rs]
        timing_rows.append([
            name, rs[0]["volumes"], span([r["plan_s"] for r in rs]), span([r["plan_cpu_s"] for r in rs]),
            span([w.get("plan_s") for w in warm]),
            span([r["seeding_s"] for r in rs]), span([r["waypoints_needed_s"] for r in rs]),
            span([r["refinement_s"] for r in rs]), span([r["cost_s"] for r in rs]),
            f"{med([r['cost_rows'] for r in rs]):.0f}", span([r["setup_s"] + r["breakdown_s"] for r in rs]),
            span([r["other_s"] for r in rs]), span([r["process_s"] for r in rs], "{:.2f}"),
        ])
        entry = best.get(name)
        ref = entry["cost"] if entry else None
        gaps = [gap(r["cost"], r["feasible"], ref) for r in rs]
        result_rows.append([
            name, span([r["rss_peak_mib"] for r in rs], "{:.0f}"),
            span([r["rss_loaded_mib"] for r in bare[name]], "{:.0f}"),
            f"{med([r['free_waypoints'] for r in rs]):.0f}", f"{sum(r['feasible'] for r in rs)}/{len(rs)}",
            span([r["cost"] for r in rs], "{:.2f}"), "-" if ref is None else f"{ref:.2f}",
            fmt_gap(med(gaps)) if ref is not None else "-", fmt_gap(max(gaps)) if ref is not None else "-",
        ])
        point = {"map": name, "k": map_size(name), "volumes": rs[0]["volumes"],
                 **{key: med([r[key] for r in rs]) for key in
                    ("plan_s", "plan_cpu_s", "seeding_s", "refinement_s", "cost_s", "other_s", "setup_s",
                     "rss_peak_mib", "cost")},
                 "warm_plan_s": med([w.get("plan_s") for w in warm]),
                 "feasible": sum(r["feasible"] for r in rs), "runs": len(rs)}
        if name.startswith("cyl-"):
            summary["sizes"].append(point)
        elif name in cities:
            summary["cities"].append(point)
    text.append("### The default plan, first plan of a fresh process (seconds)\n")
    text.append("Median (min-max) over the runs. 'plan CPU': the plan's process_time (less sensitive to other "
                "processes than its wall time). 'warm': a second plan in the same process, same seed, on a "
                "freshly loaded copy of the map (imports done, no per-scenario cache). Seeding = "
                "waypoints_needed + seed_routes + scoring, each less the cost inside; refinement = CMA-ES "
                "less the cost; cost = every PathCost call (rows = paths evaluated); set-up = "
                "PathCost construction and the final breakdown; other = the rest of plan() (mostly lazy imports "
                "on a first plan). Process = the whole child process seen from outside.\n")
    text.append(table(["map", "volumes", "plan", "plan CPU", "warm plan", "seeding", "of which waypoints_needed",
                       "refinement", "cost", "cost rows", "set-up", "other", "process"], timing_rows) + "\n")
    beaten = [(n, r["seed"], r["cost"], best[n]["cost"]) for n in maps if n in best for r in this[n]
              if r["feasible"] and r["cost"] < best[n]["cost"] - 1e-9]
    text.append("### Memory and result\n")
    text.append(table(["map", "peak RSS (MiB)", "bare import + load (MiB)", "free waypoints", "feasible",
                       "cost", "best known", "median gap %", "max gap %"], result_rows) + "\n")
    if beaten:
        text.append("Plans below the stored best-known cost (rerun `python benchmarks/scale.py --best-known`): "
                    + "; ".join(f"{n} seed {sd}: {c:.4f} < {ref:.4f}" for n, sd, c, ref in beaten) + "\n")

    # -- the paper's scenarios, before and after
    if paper:
        body = []
        for name in paper:
            for label, _ in versions:
                rs = rows[(name, label)]
                body.append([name, label, span([1e3 * r["plan_s"] for r in rs], "{:.1f}"),
                             span([1e3 * r["warm"]["plan_s"] for r in rs], "{:.1f}"),
                             span([1e3 * r["optimizer_s"] for r in rs], "{:.1f}"),
                             span([1e3 * r["seeding_s"] for r in rs], "{:.1f}"),
                             span([r["cost"] for r in rs], "{:.3f}"),
                             f"{DOCUMENTED_WARM_MS.get(name, math.nan):.1f}" if label == "this" else ""])
        text.append("### The paper's scenarios (ms)\n")
        text.append("First plan of a fresh process and the warm second plan (as docs/quality.md's in-process "
                    "'auto 1000' wall times, given in the last column); optimizer = the plan's own `seconds` "
                    "(AutoPlanner.run). Versions interleaved run by run.\n")
        text.append(table(["scenario", "version", "first plan", "warm plan", "optimizer", "seeding", "cost",
                           "docs/quality.md warm"], body) + "\n")

    # -- OMPL
    if ompl:
        body = []

        def cells(costs, feasible, ref):
            """feasible k/n, median cost (an infeasible or unsolved run counts as inf), median gap"""
            c = [x if ok else math.inf for x, ok in zip(costs, feasible)]
            mc = statistics.median(c) if c else math.nan
            g = [gap(x, ok, ref) for x, ok in zip(costs, feasible)] if ref else []
            return [f"{sum(feasible)}/{len(feasible)}", "-" if not c else ("inf" if mc == math.inf else f"{mc:.2f}"),
                    fmt_gap(statistics.median(g)) if g else "-"], mc

        for name in [m for m in maps if m not in paper]:
            rs = this[name]
            entry = best.get(name)
            ref = entry["cost"] if entry else None
            auto_cells, _ = cells([r["cost"] for r in rs], [r["feasible"] for r in rs], ref)
            body.append([name, "auto (default plan)", f"{med([r['plan_s'] for r in rs]):.3f}",
                         f"{len(rs)}/{len(rs)}", *auto_cells, *auto_cells, f"{rs[0]['free_waypoints'] + 2}", "-"])
            for planner in ("BITstar", "RRTstar"):
                os_ = [o for o in ompl if o["map"] == name and o["planner"] == planner]
                ok = [o for o in os_ if o["solved"]]
                res, mc = cells([o.get("cost", math.inf) for o in os_], [o.get("feasible", False) for o in os_], ref)
                raw, mraw = cells([o.get("raw_cost", math.inf) for o in os_],
                                  [o.get("raw_feasible", False) for o in os_], ref)
                body.append([name, planner, f"{med([o['wall_s'] for o in os_]):.3f}", f"{len(ok)}/{len(os_)}",
                             *res, *raw, f"{med([o['vertices'] for o in ok]):.0f}" if ok else "-",
                             f"{os_[0]['check_us']:.1f} / {os_[0]['motion_us']:.0f}"])
                summary["ompl"].setdefault(planner, []).append(
                    {"map": name, "k": map_size(name), "volumes": rs[0]["volumes"],
                     "wall_s": med([o["wall_s"] for o in os_]), "cost": mc, "raw_cost": mraw,
                     "solved": len(ok), "feasible": sum(o["feasible"] for o in ok), "runs": len(os_)})
        text.append("### Against OMPL at equal wall time\n")
        text.append("BIT* and RRT* get auto's median first-plan time on the map as their time limit; motions "
                    "checked exactly by the cost's rule for a segment (benchmarks/_quality.py motion_checker). "
                    "Each path scored with PathCost twice: resampled by arc length to auto's number of free "
                    "waypoints, and as returned (its own vertices). Cost: median over the runs, an infeasible or "
                    "unsolved run counting as inf. Points: the path's points, start and goal included. The "
                    "checks are Python: µs per state / per motion (random 100 m motions).\n")
        text.append(table(["map", "planner", "wall (s)", "solved", "resampled feasible", "resampled cost",
                           "resampled gap %", "own vertices feasible", "own vertices cost", "own vertices gap %",
                           "points", "µs per check"], body) + "\n")

    # -- targets
    targets = []

    def target(what, value, ok, note=""):
        targets.append({"target": what, "measured": value, "met": ok, "note": note})

    by = {p["k"]: p for p in summary["sizes"]}
    if 500 in by:
        t = by[500]["plan_s"]
        target("500 cylinders: <= 0.5 s per default plan", f"{t:.3f} s (CPU {by[500]['plan_cpu_s']:.3f} s)", t <= 0.5)
        m = by[500]["rss_peak_mib"]
        target("500 cylinders: <= 300 MB peak", f"{m:.0f} MiB", m <= 300.0 / 1.048576)
    else:
        target("500 cylinders: <= 0.5 s per default plan, <= 300 MB peak", "not measured (--sizes)", None)
    if 2000 in by:
        t = by[2000]["plan_s"]
        target("2,000 cylinders: <= 2 s per default plan", f"{t:.3f} s (CPU {by[2000]['plan_cpu_s']:.3f} s)",
               t <= 2.0)
    else:
        target("2,000 cylinders: <= 2 s per default plan", "not measured (--sizes)", None)
    fit = [(k, p["plan_s"]) for k, p in by.items() if k >= 100]
    s_cold = slope(fit)
    s_warm = slope([(k, p["warm_plan_s"]) for k, p in by.items() if k >= 100])
    if s_cold is None:
        target("time grows no faster than about K^1.3 (K >= 100)", "not measured (needs two sizes >= 100)", None)
    else:
        pairs = sorted(fit)
        local = ", ".join(f"{k0}-{k1}: {math.log(t1 / t0) / math.log(k1 / k0):.2f}"
                          for (k0, t0), (k1, t1) in zip(pairs[:-1], pairs[1:]))
        target("time grows no faster than about K^1.3 (K >= 100)",
               f"slope {s_cold:.2f} (warm plans: {s_warm:.2f}) fitted over K = {', '.join(str(k) for k, _ in pairs)}; "
               f"between neighbours {local}", s_cold <= 1.3)
    summary["slope"] = {"first": s_cold, "warm": s_warm}
    city = {p["map"]: p for p in summary["cities"]}
    if "helsinki" in city:
        t = city["helsinki"]["plan_s"]
        target("helsinki: <= 1 s per default plan", f"{t:.3f} s (CPU {city['helsinki']['plan_cpu_s']:.3f} s)",
               t <= 1.0)
    else:
        target("helsinki: <= 1 s per default plan", "not measured (--cities)", None)
    if paper:
        cells, oks = [], []
        for name in paper:
            cur = med([r["warm"]["plan_s"] for r in rows[(name, "this")]])
            cur_first = med([r["plan_s"] for r in rows[(name, "this")]])
            if len(versions) > 1:
                old = med([r["warm"]["plan_s"] for r in rows[(name, versions[1][0])]])
                old_first = med([r["plan_s"] for r in rows[(name, versions[1][0])]])
                ratio, ratio_first = cur / old, cur_first / old_first
                cells.append(f"{name} warm {1e3 * cur:.1f} / {1e3 * old:.1f} ms ({ratio:.2f}x), "
                             f"first {1e3 * cur_first:.0f} / {1e3 * old_first:.0f} ms ({ratio_first:.2f}x)")
                oks.append(ratio <= SLOWER and ratio_first <= SLOWER)
            else:
                doc = DOCUMENTED_WARM_MS.get(name)
                ratio = 1e3 * cur / doc if doc else math.nan
                cells.append(f"{name} warm {1e3 * cur:.1f} ms against {doc} ms in docs/quality.md ({ratio:.2f}x)")
                oks.append(ratio <= SLOWER)
        note = (f"this / {versions[1][0]}, side by side" if len(versions) > 1 else
                "against the documented numbers (another run, another load: rerun with --baseline)")
        target(f"the paper's scenarios no slower than before (median <= {SLOWER:.2f}x)", "; ".join(cells),
               all(oks), note)
    text.append("### Targets\n")
    text.append(table(["target", "measured", "met?"],
                      [[t["target"], t["measured"] + (f" ({t['note']})" if t["note"] else ""),
                        "not measured" if t["met"] is None else ("met" if t["met"] else "**missed**")]
                       for t in targets]) + "\n")
    return {"text": "\n".join(text), "targets": targets, "summary": summary}


# --------------------------------------------------------------------------- best-known costs


def best_known_search(maps, bitstar: float, argv, only=None) -> None:
    import best_known as BK
    from _common import machine

    from swarmpath.cost import PathCost
    from swarmpath.planner import auto_waypoints
    from swarmpath.routes import cost_lower_bound

    import json

    data = {}
    if os.path.exists(BEST_KNOWN):
        with open(BEST_KNOWN, encoding="utf-8") as fh:
            data = json.load(fh)
    data.setdefault("scenarios", {})
    for name in maps:
        scenario = load_map(name)
        n = auto_waypoints(PathCost(scenario))
        t0 = time.perf_counter()
        print(f"{name} ({n} free waypoints):", file=sys.stderr, flush=True)

        def bound(cost):
            # the exact tangent-graph bound is quadratic in the discs (memory too): a straight line beyond 300
            blocking = int((cost.h_count_ref > cost.h_max).sum())
            if blocking <= 300:
                return cost_lower_bound(cost)
            w = cost.weights
            f3 = abs(cost.start[2] - cost.h_mid) + abs(cost.goal[2] - cost.h_mid)
            return float(w[0] * math.dist(cost.start, cost.goal) + w[2] * f3)

        entry = BK.search(scenario, bitstar, lambda m: print(m, file=sys.stderr, flush=True),
                          only=only or BEST_KNOWN_GROUPS, waypoints=n, lower_bound=bound)
        entry["free_waypoints"] = n
        entry["scenario_sha1"] = scenario_hash(scenario)
        seconds = time.perf_counter() - t0
        old = data["scenarios"].get(name)
        if old is not None and old.get("scenario_sha1") != entry["scenario_sha1"]:
            old = None  # another map under that name: the new entry replaces it
        data["scenarios"][name] = BK.merge_entry(old, entry, seconds)
        print(f"{name}: best {entry['cost']:.4f} ({entry['method']}), lower bound {entry['lower_bound']:.4f}",
              file=sys.stderr, flush=True)
        command = "python benchmarks/scale.py " + " ".join(argv if argv is not None else sys.argv[1:])
        if data.get("command") and command not in data["command"]:
            command = data["command"] + "; then " + command
        data["command"] = command
        data["machine"] = machine()
        data["lower_bound"] = ("swarmpath.routes.cost_lower_bound where at most 300 cylinders block the band, "
                               "else w1 |goal - start| + w3 (|z_s - mid| + |z_g - mid|) (polygons are not in "
                               "either bound)")
        os.makedirs(os.path.dirname(BEST_KNOWN), exist_ok=True)
        with open(BEST_KNOWN, "w", encoding="utf-8") as fh:
            fh.write(json.dumps(data, indent=1) + "\n")


def child_main(argv) -> None:
    """``--child NAME --seed S (--bare | --warm)``, parsed by hand (argparse imports modules the
    plan would import itself)."""
    name, seed = argv[argv.index("--child") + 1], int(argv[argv.index("--seed") + 1])
    row = child(name, seed, "--bare" in argv, "--warm" in argv)
    import json

    print(json.dumps(row))


if __name__ == "__main__":
    if "--child" in sys.argv[1:]:
        child_main(sys.argv[1:])
    else:
        main()
