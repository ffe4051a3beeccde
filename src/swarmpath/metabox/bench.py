"""``swarmpath bench --suite metabox-uav``: MetaBox's UAV set at MetaBox's budget (docs/metabox.md).

A campaign runner (``metabox``, table ``metabox_runs`` of ``runs.sqlite``) that gives every
algorithm the same budget of cost evaluations (MetaBox's 2,500 unless ``--evaluations``): the
paper's six and ``spso`` on MetaBox's decision vector (``spherical-metabox`` unless
``--encoding``) with as many iterations as the budget pays for, ``auto`` on its own (the
waypoints), and MetaBox's baselines ``metabox-de``, ``metabox-pso``, ``metabox-cmaes``
(:mod:`swarmpath.metabox.baselines`) on MetaBox's vector. Each row has the model's cost and its
terms, J5, whether the path is flyable (``feasible``, docs/model.md §2.6) and free of every
``J_pen`` (``model_feasible``), whether its waypoints are representable in MetaBox's vector, and
for CMA-ES the value MetaBox reports (its last generation's best).

The report (``summary.md``, ``summary.csv``, ``instances.csv``) ranks the algorithms on each
instance by their mean cost and averages the ranks over the instances, beside mean costs and
feasibility counts.
"""

from __future__ import annotations

import math

import numpy as np

from swarmpath.bench.campaign import Runner, register_runner
from swarmpath.bench.storage import Column, TableSpec
from swarmpath.metabox import BUDGET

__all__ = ["SUITES", "SUITE_ALGORITHMS", "METABOX_TABLE", "metabox_runner", "configure_suite", "suite_scenarios",
           "write_suite_report", "representable"]

SUITES = ("metabox-uav", "metabox-uav-standard")
"""``--suite``: the custom-mode instances (generated) or those of a Model56.pkl (``$SWARMPATH_METABOX_MODELS``)."""
SUITE_ALGORITHMS = ("ipsoboa", "boa", "iboa", "hpsba", "hpsoboa", "pso", "spso", "auto", "metabox-de",
                    "metabox-pso", "metabox-cmaes")
"""A suite's ``--algorithms all``: the paper's six, SPSO's swarm, auto and MetaBox's three baselines."""

METABOX_TABLE = TableSpec(
    "metabox_runs",
    (
        Column("cost_total", "REAL"),
        Column("cost_length", "REAL"),
        Column("cost_threat", "REAL"),
        Column("cost_altitude", "REAL"),
        Column("cost_smoothness", "REAL"),
        Column("cost_terrain", "REAL"),  # J5
        Column("reported", "REAL"),  # what MetaBox would report for the run (CMA-ES: last generation's best)
        Column("path_length", "REAL"),
        Column("feasible", "INTEGER"),  # flyable (PathCost.flight_check)
        Column("model_feasible", "INTEGER"),  # no J_pen in the cost
        Column("representable", "INTEGER"),  # the waypoints decode from a vector in MetaBox's box
        Column("min_clearance", "REAL"),
        Column("evaluations", "INTEGER"),
        Column("seconds", "REAL", timing=True),
        Column("curve", "TEXT", json=True),
        Column("waypoints", "TEXT", json=True),
    ),
)


def representable(cost, x: np.ndarray, tol: float = 1e-6) -> bool:
    """Whether MetaBox's vector can express the waypoint vector ``x`` step for step: every step
    within ``2 |goal - start| / n`` and within 45 degrees of elevation and of azimuth around the
    start -> goal direction (measured as MetaBox measures it). Sufficient, not necessary: a vector
    whose nodes are clipped to the map's faces decodes to steps outside the cone."""
    from swarmpath.encoding import get_encoding

    enc = get_encoding("spherical-metabox", cost)
    back = enc.decode(enc.encode(np.asarray(x, dtype=float)[None]))[0]
    return bool(np.max(np.abs(back - x)) <= tol * max(1.0, float(np.max(np.abs(x)))))


def metabox_runner(task, settings: dict, ss: np.random.SeedSequence) -> dict:
    """One run of a suite: ``settings`` holds ``evaluations`` (every algorithm's budget),
    ``population`` (the six and spso), ``waypoints``, ``encoding`` and optional ``params``."""
    from swarmpath.bench.campaign import _scenario
    from swarmpath.cost import PathCost
    from swarmpath.encoding import get_encoding
    from swarmpath.metabox.baselines import BASELINES, run_baseline
    from swarmpath.metabox.cost import metabox_parts
    from swarmpath.planner import make_solver, solve

    scenario = _scenario(task.scenario_toml)
    cost = PathCost(scenario, waypoints=settings["waypoints"], mission=0)
    rng = np.random.default_rng(ss)
    budget = int(settings["evaluations"])
    encoding = settings.get("encoding", "spherical-metabox")
    if task.algorithm in BASELINES:
        enc = get_encoding(encoding, cost)
        res = run_baseline(task.algorithm, enc, enc.lb, enc.ub, rng, budget)
        x = enc.decode(res.x[None])[0]
        reported, curve, used, seconds = res.reported, res.curve, res.evaluations, res.seconds
    else:
        params = dict(settings.get("params", {}).get(task.algorithm, {}))
        solver = make_solver(task.algorithm, settings["population"], None, budget, **params)
        x, res = solve(cost, solver, rng, "cartesian" if task.algorithm == "auto" else encoding)
        reported, curve, used, seconds = None, res.curve, res.evaluations, res.seconds
    b = cost.breakdown(x)
    path = cost.path(x)
    j5 = None
    if cost.model in ("metabox", "metabox-corrected"):
        parts = metabox_parts(cost, path[None], corrected=cost.model == "metabox-corrected")
        j5 = float(parts.j5[0])
    return {
        "cost_total": b.total,
        "cost_length": b.length,
        "cost_threat": b.threat,
        "cost_altitude": b.altitude,
        "cost_smoothness": b.smoothness,
        "cost_terrain": j5,
        "reported": b.total if reported is None else float(reported),
        "path_length": b.length,
        "feasible": bool(b.feasible),
        "model_feasible": bool(b.feasible if b.model_feasible is None else b.model_feasible),
        # a decoded vector is representable by construction (its clipped nodes included)
        "representable": True if task.algorithm != "auto" and encoding == "spherical-metabox" else
        representable(cost, x),
        "min_clearance": b.min_clearance,
        "evaluations": int(used),
        "seconds": float(seconds),
        "curve": [float(v) for v in curve],
        "waypoints": cost.to_enu(path).tolist(),
    }


# --------------------------------------------------------------------------- report


def _ranks(values: dict) -> dict:
    """Average ranks (1 = lowest) of ``{name: value}``, ties sharing their mean rank."""
    items = sorted(values.items(), key=lambda kv: kv[1])
    out, i = {}, 0
    while i < len(items):
        j = i
        while j + 1 < len(items) and items[j + 1][1] == items[i][1]:
            j += 1
        for k in range(i, j + 1):
            out[items[k][0]] = (i + j) / 2 + 1
        i = j + 1
    return out


def suite_table(rows: list[dict], algorithm_order=SUITE_ALGORITHMS) -> "tuple[list[dict], list[str], list[str]]":
    """Per algorithm, over the instances: mean rank of its mean cost, mean of its per-instance mean
    cost, median, runs free of J_pen and flyable, representable, mean seconds; and the instances."""
    ok = [r for r in rows if r["status"] == "ok"]
    scenarios = list(dict.fromkeys(r["scenario"] for r in ok))
    present = list(dict.fromkeys(r["algorithm"] for r in ok))
    algorithms = [a for a in algorithm_order if a in present] + [a for a in present if a not in algorithm_order]
    mean = {}
    for s in scenarios:
        for a in algorithms:
            costs = [r["cost_total"] for r in ok if r["scenario"] == s and r["algorithm"] == a]
            if costs:
                mean[(s, a)] = float(np.mean(costs))
    full = [s for s in scenarios if all((s, a) in mean for a in algorithms)]  # ranked where every one ran
    ranks = {a: [] for a in algorithms}
    for s in full:
        for a, rk in _ranks({a: mean[(s, a)] for a in algorithms}).items():
            ranks[a].append(rk)
    table = []
    for a in algorithms:
        mine = [r for r in ok if r["algorithm"] == a]
        per = [mean[(s, a)] for s in scenarios if (s, a) in mean]
        table.append({
            "algorithm": a,
            "instances": len(per),
            "runs": len(mine),
            "mean_rank": float(np.mean(ranks[a])) if ranks[a] else math.nan,
            "wins": sum(1 for s in full if _ranks({b: mean[(s, b)] for b in algorithms})[a] == 1.0),
            "mean_cost": float(np.mean(per)),
            "median_cost": float(np.median(per)),
            "model_feasible": sum(bool(r["model_feasible"]) for r in mine),
            "feasible": sum(bool(r["feasible"]) for r in mine),
            "representable": sum(bool(r["representable"]) for r in mine),
            "reported": float(np.mean([r["reported"] for r in mine])),
            "mean_seconds": float(np.mean([r["seconds"] for r in mine])),
        })
    return table, scenarios, algorithms


def suite_markdown(rows: list[dict], settings: dict, failed: int = 0) -> str:
    table, scenarios, algorithms = suite_table(rows)
    lines = [
        "# MetaBox UAV suite",
        "",
        f"Budget {settings.get('evaluations')} cost evaluations per run for every algorithm; population "
        f"{settings.get('population')} for the six and spso (iterations: what the budget pays for); MetaBox's "
        f"baselines at MetaBox's settings; waypoints {settings.get('waypoints')}; encoding "
        f"{settings.get('encoding')} (auto: its own waypoints); root seed {settings.get('seed')}. "
        f"{len(scenarios)} instances. Cost: the scenarios' model (MetaBox's: 5 J1 + J2 + 10 J3 + J4 + J5, "
        "J_pen = 1e4 per violation). Rank: of the algorithm's mean cost on each instance (1 = best), averaged "
        "over the instances where every algorithm ran; wins: instances where it ranks first. No J_pen: runs "
        "whose cost holds no penalty; flyable: runs whose path clears every threat and the ground (docs/model.md "
        "§2.6); representable: runs whose waypoints MetaBox's vector can express; MetaBox reports: the mean of "
        "what MetaBox's logger would report (CMA-ES: its last generation's best, not the best seen).",
        "",
        f"Failed runs: {failed}." if failed else "Failed runs: none.",
        "",
        "| algorithm | instances | runs | mean rank | wins | mean cost | median cost | no J_pen | flyable "
        "| representable | MetaBox reports | mean s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for e in table:
        lines.append(
            f"| {e['algorithm']} | {e['instances']} | {e['runs']} | {e['mean_rank']:.2f} | {e['wins']} | "
            f"{e['mean_cost']:.1f} | {e['median_cost']:.1f} | {e['model_feasible']}/{e['runs']} | "
            f"{e['feasible']}/{e['runs']} | {e['representable']}/{e['runs']} | {e['reported']:.1f} | "
            f"{e['mean_seconds']:.2f} |")
    return "\n".join(lines) + "\n"


def instances_csv(rows: list[dict]) -> str:
    """Mean cost per instance (rows) and algorithm (columns)."""
    import csv
    import io

    _, scenarios, algorithms = suite_table(rows)
    ok = [r for r in rows if r["status"] == "ok"]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["scenario", *algorithms])
    for s in scenarios:
        cells = []
        for a in algorithms:
            costs = [r["cost_total"] for r in ok if r["scenario"] == s and r["algorithm"] == a]
            cells.append(repr(float(np.mean(costs))) if costs else "")
        w.writerow([s, *cells])
    return buf.getvalue()


def write_suite_report(folder, rows, scenarios, settings, figures: bool = True):
    """summary.md (the suite table), summary.csv (per instance and algorithm), instances.csv."""
    from pathlib import Path

    from swarmpath.bench.report import summary_csv
    from swarmpath.bench.stats import summarise
    from swarmpath.io import write_text

    folder = Path(folder)
    failed = sum(1 for r in rows if r["status"] != "ok")
    summary = summarise(rows, scenario_order=list(scenarios), algorithm_order=SUITE_ALGORITHMS)
    return [
        write_text(folder / "summary.md", suite_markdown(rows, settings, failed)),
        write_text(folder / "summary.csv", summary_csv(summary)),
        write_text(folder / "instances.csv", instances_csv(rows)),
    ]


METABOX = register_runner(Runner("metabox", METABOX_TABLE, metabox_runner, write_suite_report))


# --------------------------------------------------------------------------- the command line


def suite_scenarios(suite: str) -> list[str]:
    """The instances a suite plans: every custom-mode one whose goal is clear of the threats (all but
    metabox-uav-33 and -36), or every instance of the Model56.pkl."""
    from swarmpath.metabox.scenarios import PREFIX, STANDARD_PREFIX, plannable

    if suite == "metabox-uav":
        return [f"{PREFIX}{i}" for i in plannable()]
    import os

    from swarmpath.errors import UserError
    from swarmpath.metabox.models import _cached
    from swarmpath.metabox.scenarios import MODELS_ENV

    models = os.environ.get(MODELS_ENV, "")
    if not models:
        raise UserError(f"--suite {suite}: MetaBox's standard instances come from its Model56.pkl (a download "
                        f"from its data hub, not shipped): set {MODELS_ENV}=FILE")
    from pathlib import Path

    from swarmpath.metabox.models import ModelsError

    try:
        _, data = _cached(Path(models).expanduser())
    except ModelsError as exc:
        raise UserError(f"{MODELS_ENV}: {exc}") from None
    return [f"{STANDARD_PREFIX}{i}" for i in range(len(data["models"]))]


def configure_suite(args) -> "tuple[Runner, str, list[str]]":
    """A ``--suite`` campaign's runner, default scenarios and algorithms, validated; fills in
    ``args.evaluations`` (MetaBox's budget) and ``args.encoding`` (MetaBox's vector) when not given."""
    import argparse

    from swarmpath.commands.common import make_solver
    from swarmpath.errors import UserError
    from swarmpath.metabox.baselines import BASELINES

    if args.dynamic:
        raise UserError("--suite: a static campaign; it does not combine with --dynamic")
    if args.warm_start or args.decision_frame != "absolute":
        raise UserError("--suite: runs at MetaBox's settings; --warm-start and --decision-frame do not apply")
    if args.html:
        raise UserError("--html: a --suite campaign's tables are summary.md, summary.csv and instances.csv")
    if args.evaluations is None:
        args.evaluations = BUDGET
    if args.encoding == "cartesian":  # the default: MetaBox's own vector instead
        args.encoding = "spherical-metabox"
    if args.algorithms.strip() == "all":
        algorithms = list(SUITE_ALGORITHMS)
    else:
        algorithms = list(dict.fromkeys(a.strip() for a in args.algorithms.split(",") if a.strip()))
        if not algorithms:
            raise UserError("--algorithms: give at least one algorithm, or 'all'")
    for a in algorithms:
        if a in BASELINES:
            continue
        make_solver(argparse.Namespace(**{**vars(args), "warm_start": False, "iterations": None}), a)
    default = None if args.scenarios else ",".join(suite_scenarios(args.suite))
    if default and args.suite == "metabox-uav":  # the maps first, in parallel, once (cached)
        import sys

        from swarmpath.metabox.scenarios import PREFIX, prepare

        prepare([int(n[len(PREFIX):]) for n in default.split(",")], args.workers,
                progress=lambda m: print(f"swarmpath bench: {m}", file=sys.stderr, flush=True))
    return METABOX, default, algorithms
