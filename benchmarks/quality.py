"""Path quality against the best-known costs: auto, the paper's six, warm starts, BIT*, RRT*.

    python benchmarks/quality.py [--runs 10] [--scenarios all|static|random|NAME,...] [--planners auto,...]
    python benchmarks/quality.py --anytime [--runs 10] [--figure docs/img/quality-anytime.png]
                                 [--planners auto --keep-from docs/quality.md]

The scenarios are static-1/2/3 and the 20 random ones of benchmarks/_quality.py, 10 free
waypoints, the paper's cost; best-known costs and lower bounds come from
benchmarks/data/best_known.json (benchmarks/best_known.py). A run's gap is
``100 (cost - best known) / best known`` (an infeasible run counts as an infinite gap). All
planners run in this one process, interleaved seed by seed, so the machine's noise hits them
alike; wall times are in-process (imports and the compiled kernel loaded first).

Default mode, per scenario and seed 0..runs-1:

* ``auto`` at 1,000 / 3,000 / 6,000 evaluations;
* each paper algorithm at its paper budget (population 30 x 200 iterations), with the
  ``cartesian`` and the ``spherical`` encoding;
* IPSOBOA warm-started with the route seeds (``warm_start=True``);
* OMPL's BIT* and RRT* at 0.01 / 0.1 / 1 s when OMPL is installed, each path resampled to 10
  waypoints by arc length (the planners' representation) and scored with the full cost;
* BIT* at 5 s once per random scenario: where it finds a feasible path, is auto feasible too?

It prints Markdown tables (median and max gap, feasible k/runs, median wall ms) and, with
``--json FILE``, the raw rows. A run that beats the stored best-known is reported (rerun
benchmarks/best_known.py then). ``--planners P,...`` runs only the planners whose label starts
with one of the prefixes (``auto``: auto's rows alone, e.g. after a change to auto only).

``--anytime``: median gap against median wall time of auto over a ladder of evaluation
budgets, and of BIT* and RRT* over a ladder of time limits, per static scenario and over the
random ones; ``--figure FILE`` draws it (log axes; swarmpath.viz.quality). With
``--planners``, only those planners' ladders run; ``--keep-from FILE`` (a Markdown file with
this mode's tables between ``<!-- anytime-tables -->`` markers, e.g. docs/quality.md) puts the
other planners' stored points beside them, in the tables and the figure.

``--settings [--budgets 1000,6000]``: auto's own settings measured (how its defaults were
chosen): the homotopy classes searched (1, 2 or 4), CMA-ES's initial step 0.1 %, 0.3 % and
1 % of the box, its population 14 (the tutorial's default 4 + 3 ln d) and 30, full and
diagonal covariance, two or three refined seeds, and the CMA-ES engine (swarmpath's own, the
default, or the ``cma`` package, the reference), at each budget, with the CPU time per plan
(``time.process_time``, less sensitive to other processes than wall time).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _quality as Q  # noqa: E402
from _common import machine, table  # noqa: E402

import swarmpath  # noqa: E402
from swarmpath.cost import PathCost  # noqa: E402
from swarmpath.optimizers import PAPER_ALGORITHMS  # noqa: E402

AUTO_BUDGETS = (1000, 3000, 6000)
OMPL_TIMES = (0.01, 0.1, 1.0)
ANYTIME_BUDGETS = (10, 20, 40, 100, 200, 400, 700, 1000, 2000, 4000, 8000)
ANYTIME_TIMES = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)


def gap(cost: float, feasible: bool, best: float) -> float:
    return 100.0 * (cost - best) / best if feasible else math.inf


def run_plan(scenario, **kw):
    t0 = time.perf_counter()
    r = swarmpath.plan(scenario, waypoints=10, **kw)
    return time.perf_counter() - t0, r.cost.total, r.feasible


def run_ompl(scenario, cost, planner, seconds, seed):
    pts, wall = Q.ompl_plan(scenario, planner, seconds, seed)
    if pts is None:
        return wall, math.inf, False, False
    b = cost.breakdown_of_path(Q.resample(pts, 10))
    raw_feasible = cost.breakdown_of_path(pts).feasible
    return wall, b.total, b.feasible, raw_feasible


def fmt_gap(g: float) -> str:
    return "inf" if not math.isfinite(g) else f"{g:.2f}"


def summarise(gaps: list[float], walls: list[float]) -> tuple[str, str, str, str]:
    feas = sum(math.isfinite(g) for g in gaps)
    med = statistics.median(gaps)
    return fmt_gap(med), fmt_gap(max(gaps)), f"{feas}/{len(gaps)}", f"{1e3 * statistics.median(walls):.1f}"


def wanted(label: str, planners) -> bool:
    """Whether ``label`` is run under ``--planners`` (None: every planner)."""
    return planners is None or any(label.startswith(p) for p in planners)


def methods(with_ompl: bool, planners=None):
    out = [(f"auto {b}", dict(algorithm="auto", evaluations=b)) for b in AUTO_BUDGETS]
    for a in PAPER_ALGORITHMS:
        out.append((f"{a} cartesian", dict(algorithm=a)))
        out.append((f"{a} spherical", dict(algorithm=a, encoding="spherical")))
    out.append(("ipsoboa warm start", dict(algorithm="ipsoboa", warm_start=True)))
    if with_ompl:
        out += [(f"{p} {t:g} s", (p, t)) for p in ("BITstar", "RRTstar") for t in OMPL_TIMES]
    return [(label, how) for label, how in out if wanted(label, planners)]


def quality(scenarios, runs: int, best: dict, bitstar_check: float, planners=None):
    with_ompl = Q.ompl_available()
    rows: dict[str, dict[str, list]] = {}
    beaten = []
    swarmpath.plan("static-1", evaluations=100)  # warm up: imports, the compiled kernel
    for name, scenario in scenarios:
        cost = PathCost(scenario, waypoints=10)
        ref = best[name]["cost"]
        res = rows.setdefault(name, {})
        for seed in range(runs):
            for label, how in methods(with_ompl, planners):
                if isinstance(how, tuple):
                    wall, c, feas, _ = run_ompl(scenario, cost, how[0], how[1], seed)
                else:
                    wall, c, feas = run_plan(scenario, seed=seed, **how)
                if feas and c < ref - 1e-9:
                    beaten.append((name, label, seed, c, ref))
                res.setdefault(label, []).append((gap(c, feas, ref), wall))
            print(f"{name} seed {seed} done", file=sys.stderr, flush=True)
        if bitstar_check > 0 and with_ompl and name.startswith("random") and wanted("BITstar", planners):
            _, _, _, raw = run_ompl(scenario, cost, "BITstar", bitstar_check, 0)
            res["_bitstar_check"] = raw
    return rows, beaten, with_ompl


def print_quality(rows, beaten, runs: int, with_ompl: bool, best: dict) -> None:
    print(f"Machine: {machine()}; runs per setting: {runs}; gaps in % of the best-known cost.\n")
    static = [n for n in rows if not n.startswith("random")]
    labels = [k for k in next(iter(rows.values())) if not k.startswith("_")]
    for name in static:
        print(f"### {name} (best known {best[name]['cost']:.3f}, lower bound {best[name]['lower_bound']:.3f})\n")
        body = [[label, *summarise(*zip(*rows[name][label]))] for label in labels]
        print(table(["planner", "median gap %", "max gap %", "feasible", "median wall ms"], body) + "\n")
    randoms = [n for n in rows if n.startswith("random")]
    if randoms:
        print(f"### The {len(randoms)} random scenarios\n")
        print("Per planner: the median over scenarios of the per-scenario median gap, the largest "
              "per-scenario median and max gap, feasible runs in all, median wall ms over all runs.\n")
        body = []
        for label in labels:
            meds = [statistics.median([g for g, _ in rows[n][label]]) for n in randoms]
            maxs = [max(g for g, _ in rows[n][label]) for n in randoms]
            feas = sum(math.isfinite(g) for n in randoms for g, _ in rows[n][label])
            walls = [w for n in randoms for _, w in rows[n][label]]
            body.append([label, fmt_gap(statistics.median(meds)), fmt_gap(max(meds)), fmt_gap(max(maxs)),
                         f"{feas}/{len(randoms) * runs}", f"{1e3 * statistics.median(walls):.1f}"])
        print(table(["planner", "median of medians %", "worst median %", "worst max %", "feasible",
                     "median wall ms"], body) + "\n")
        if with_ompl and any("_bitstar_check" in rows[n] for n in randoms):
            check = [(n, rows[n].get("_bitstar_check")) for n in randoms]
            missed = [n for n, ok in check if ok and not all(math.isfinite(g) for g, _ in rows[n]["auto 1000"])]
            print(f"BIT* (5 s) found a feasible path in {sum(bool(ok) for _, ok in check)} of {len(randoms)} "
                  f"random scenarios; auto at 1,000 evaluations was feasible in every run of all of them"
                  + ("." if not missed else f" except {', '.join(missed)}.") + "\n")
    if beaten:
        print("Runs below the stored best-known cost (rerun benchmarks/best_known.py):\n")
        for name, label, seed, c, ref in beaten:
            print(f"- {name} {label} seed {seed}: {c:.4f} < {ref:.4f}")


def anytime(scenarios, runs: int, best: dict, planners=None):
    with_ompl = Q.ompl_available()
    out: dict[str, dict[str, list]] = {}
    swarmpath.plan("static-1", evaluations=100)
    for name, scenario in scenarios:
        cost = PathCost(scenario, waypoints=10)
        ref = best[name]["cost"]
        res = out.setdefault(name, {})
        for seed in range(runs):
            for b in ANYTIME_BUDGETS if wanted("auto", planners) else ():
                wall, c, feas = run_plan(scenario, seed=seed, algorithm="auto", evaluations=b)
                res.setdefault(f"auto|{b}", []).append((gap(c, feas, ref), wall))
            if with_ompl:
                for planner in [p for p in ("BITstar", "RRTstar") if wanted(p, planners)]:
                    for t in ANYTIME_TIMES:
                        wall, c, feas, _ = run_ompl(scenario, cost, planner, t, seed)
                        res.setdefault(f"{planner}|{t}", []).append((gap(c, feas, ref), wall))
        print(f"{name} done", file=sys.stderr, flush=True)
    return out


def anytime_curves(data: dict, names: list[str]) -> dict:
    """Per planner: [(median wall s, median gap %)] over its ladder, pooled over ``names``."""
    curves: dict[str, list] = {}
    keys = list(next(iter(data.values())))
    for key in keys:
        planner, setting = key.split("|")
        pooled = [x for n in names for x in data[n][key]]
        g = statistics.median([x[0] for x in pooled])
        w = statistics.median([x[1] for x in pooled])
        curves.setdefault(planner, []).append((w, g, float(setting)))
    return curves


def stored_anytime(path: str) -> dict:
    """The anytime tables of a Markdown file (between ``<!-- anytime-tables -->`` markers), as
    :func:`anytime_curves` gives them: {panel title: {planner: [(wall s, gap %, setting)]}}."""
    text = open(path, encoding="utf-8").read()
    block = text.split("<!-- anytime-tables -->", 1)[1].split("<!-- /anytime-tables -->", 1)[0]
    out: dict[str, dict] = {}
    title = None
    for line in block.splitlines():
        if line.startswith("#### "):
            title = line[5:].strip()
            out[title] = {}
        elif title and line.startswith("| ") and not line.startswith("| planner"):
            planner, setting, wall, g = (c.strip() for c in line.strip("|").split("|"))
            out[title].setdefault(planner, []).append((float(wall) / 1e3, float(g), float(setting)))
    return out


def print_anytime(data: dict, kept: "dict | None" = None) -> dict:
    """Print the tables, and return the curves (with the planners of ``kept`` that this run
    did not measure, from a previous run's tables)."""
    groups = {n: [n] for n in data if not n.startswith("random")}
    randoms = [n for n in data if n.startswith("random")]
    if randoms:
        groups[f"{len(randoms)} random scenarios"] = randoms
    out = {}
    for title, names in groups.items():
        curves = anytime_curves(data, names)
        old = [p for p in (kept or {}).get(title, {}) if p not in curves]
        for planner in old:
            curves[planner] = kept[title][planner]
        out[title] = curves
        print(f"### {title}\n")
        body = [[p, f"{s:g}", f"{1e3 * w:.1f}", fmt_gap(g)] for p, pts in curves.items() for w, g, s in pts]
        print(table(["planner", "budget (evaluations or s)", "median wall ms", "median gap %"], body) + "\n")
        if old:
            print(f"({', '.join(old)}: kept from the stored tables, not rerun.)\n")
    return out


SETTINGS = {
    "defaults (step 0.1 %, population 30, diagonal, 2 seeds within 1 %, 1 class below 100 evaluations, else 2)": {},
    "1 class": {"classes": 1},
    "4 classes": {"classes": 4},
    "step 0.3 %": {"sigma": 0.003},
    "step 1 %": {"sigma": 0.01},
    "population 14 (the tutorial's default)": {"popsize": 0},
    "full covariance": {"diagonal": 0},
    "population 14, full covariance": {"popsize": 0, "diagonal": 0},
    "3 seeds within 5 %": {"seeds": 3, "seed_slack": 0.05},
    "the cma package's CMA-ES (the reference engine)": {"engine": "cma"},
}


def settings_study(scenarios, runs: int, best: dict, budgets=(1000, 6000)) -> None:
    """One table per budget: a row per setting, a column per static scenario (median gap /
    max gap / median CPU ms) and one for the random scenarios together (median over them of
    the per-scenario median gap / the worst per-scenario median / median CPU ms)."""
    swarmpath.plan("static-1", evaluations=100)
    print(f"Machine: {machine()}; runs per setting: {runs}; gaps in % of the best-known cost; "
          "CPU ms per plan (median).\n")
    static = [(n, s) for n, s in scenarios if not n.startswith("random-")]
    randoms = [(n, s) for n, s in scenarios if n.startswith("random-")]
    for budget in budgets:
        body = []
        for label, params in SETTINGS.items():
            row = [label]
            cells = {}
            for name, scenario in scenarios:
                ref = best[name]["cost"]
                gaps, cpu = [], []
                for seed in range(runs):
                    t0 = time.process_time()
                    r = swarmpath.plan(scenario, evaluations=budget, seed=seed, **params)
                    cpu.append(time.process_time() - t0)
                    gaps.append(gap(r.cost.total, r.feasible, ref))
                cells[name] = (gaps, cpu)
            for name, _ in static:
                gaps, cpu = cells[name]
                row.append(f"{fmt_gap(statistics.median(gaps))} / {fmt_gap(max(gaps))} / "
                           f"{1e3 * statistics.median(cpu):.0f}")
            if randoms:
                medians = [statistics.median(cells[n][0]) for n, _ in randoms]
                cpu = [c for n, _ in randoms for c in cells[n][1]]
                row.append(f"{fmt_gap(statistics.median(medians))} / {fmt_gap(max(medians))} / "
                           f"{1e3 * statistics.median(cpu):.0f}")
            body.append(row)
            print(f"{budget} {label} done", file=sys.stderr, flush=True)
        head = [n for n, _ in static] + ([f"{len(randoms)} random (median of medians / worst median / CPU ms)"]
                                         if randoms else [])
        print(f"#### {budget} evaluations: median gap % / max gap % / CPU ms\n")
        print(table(["auto settings", *head], body) + "\n")


def ompl_note(with_ompl: bool) -> "str | None":
    """The line that says the BIT* and RRT* rows are left out, when OMPL is not installed."""
    if with_ompl:
        return None
    return ("OMPL is not installed: the BIT* and RRT* rows (and the BIT* feasibility check) are left out; "
            '.venv/bin/pip install -e ".[bench]" installs it')


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--scenarios", default="all", help="all, static, random, or names (comma-separated)")
    ap.add_argument("--bitstar-check", type=float, default=5.0, help="BIT* seconds for the feasibility check")
    ap.add_argument("--anytime", action="store_true", help="the anytime comparison instead of the tables")
    ap.add_argument("--figure", help="with --anytime: write the figure here")
    ap.add_argument("--settings", action="store_true", help="auto's own settings compared instead")
    ap.add_argument("--budgets", default="1000,6000", help="with --settings: the evaluation budgets (comma-separated)")
    ap.add_argument("--planners", help="only the planners whose label starts with one of these (comma-separated)")
    ap.add_argument("--keep-from", help="with --anytime --planners: the other planners' points from this "
                    "Markdown file's anytime tables (e.g. docs/quality.md)")
    ap.add_argument("--json", help="also write the raw rows here")
    args = ap.parse_args(argv)
    planners = args.planners.split(",") if args.planners else None
    best = Q.load_best_known().get("scenarios", {})
    if args.scenarios in ("all", "static", "random"):
        scenarios = Q.benchmark_scenarios(args.scenarios)
    else:
        wanted = set(args.scenarios.split(","))
        scenarios = [(n, s) for n, s in Q.benchmark_scenarios("all") if n in wanted]
    missing = [n for n, _ in scenarios if n not in best]
    if missing:
        sys.exit(f"no best-known cost for {', '.join(missing)}: run benchmarks/best_known.py first")
    if args.settings:
        settings_study(scenarios, args.runs, best, tuple(int(b) for b in args.budgets.split(",")))
        return
    note = ompl_note(Q.ompl_available())
    if note:  # on stderr at once, and above the tables
        print(note, file=sys.stderr, flush=True)
        print(note + "\n")
    if args.anytime:
        data = anytime(scenarios, args.runs, best, planners)
        curves = print_anytime(data, stored_anytime(args.keep_from) if args.keep_from else None)
        if args.figure:
            from swarmpath.viz.quality import save_anytime_figure

            save_anytime_figure(curves, args.figure)
            print(f"wrote {args.figure}", file=sys.stderr)
        raw = data
    else:
        rows, beaten, with_ompl = quality(scenarios, args.runs, best, args.bitstar_check, planners)
        print_quality(rows, beaten, args.runs, with_ompl, best)
        raw = rows
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(raw, fh, default=lambda v: None if isinstance(v, float) and not math.isfinite(v) else v)


if __name__ == "__main__":
    main()
