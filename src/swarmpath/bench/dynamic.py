"""The dynamic campaign runner: ``swarmpath bench --dynamic`` (the paper's Table 4).

A task is ``(scenario, combination, run)``, the combination a label of
:data:`swarmpath.dynamic.bench.DYNAMIC_COMBOS` (``"ipsoboa-idwa"``, ``"boa-dwa"``, ...).
One run plans every drone's global path and flies them all
(:func:`swarmpath.dynamic.bench.run_dynamic`); its flat metrics go to the table
``dynamic_runs`` of the same ``runs.sqlite`` as the static campaign.

Seeding: a run's global plans come from ``SeedSequence(root, spawn_key=key)`` with ``key``
from (scenario, *global planner*, run) rather than the combination, so the combinations
that share a global planner (``ipsoboa-idwa``, ``ipsoboa-dwa``, ``ipsoboa-idwa-formula``)
fly the same global paths in run r: the ablation compares local planners alone, paired.
"""

from __future__ import annotations

import numpy as np

from swarmpath.bench.campaign import Runner, Task, _scenario, register_runner, seed_sequence
from swarmpath.bench.storage import Column, TableSpec

__all__ = ["DYNAMIC_TABLE", "DYNAMIC", "dynamic_runner", "DEFAULT_SCENARIOS"]

DEFAULT_SCENARIOS = ("dynamic-multi-target", "dynamic-same-target")

DYNAMIC_TABLE = TableSpec(
    "dynamic_runs",
    (
        Column("planner", "TEXT"),
        Column("local", "TEXT"),
        Column("heading_adapt", "TEXT"),
        Column("drones", "INTEGER"),
        Column("flown_length", "REAL"),
        Column("smoothness", "REAL"),
        Column("success", "REAL"),
        Column("all_success", "INTEGER"),
        Column("collisions", "INTEGER"),
        Column("timeouts", "INTEGER"),
        Column("brakes", "INTEGER"),
        Column("min_clearance", "REAL"),
        Column("time_to_goal", "REAL"),
        Column("global_length", "REAL"),
        Column("global_feasible", "INTEGER"),
        # added after the first release of the table; older databases get them (NULL) on opening
        Column("idwa_differs", "INTEGER", optional=True),
        Column("idwa_differs_fraction", "REAL", optional=True),
        Column("paths", "TEXT", json=True, optional=True),
        Column("cycle_ms_median", "REAL", timing=True),
        Column("cycle_ms_max", "REAL", timing=True),
        Column("seconds", "REAL", timing=True),
    ),
)

_RUN_SETTINGS = ("population", "iterations", "waypoints", "dynamics", "evaluations")


def paired_seed_sequence(root: int, task: Task) -> np.random.SeedSequence:
    """The run's SeedSequence, keyed by its global planner so ablations share global paths."""
    from swarmpath.dynamic.bench import parse_combo

    planner = parse_combo(task.algorithm)[0]
    return seed_sequence(root, Task(task.scenario, planner, task.run))


def dynamic_runner(task: Task, settings: dict, ss: np.random.SeedSequence) -> dict:
    """One dynamic run: global plans for every drone, then the flight (metrics only)."""
    from swarmpath.dynamic.bench import run_dynamic

    row = run_dynamic(
        _scenario(task.scenario_toml),
        task.algorithm,
        paired_seed_sequence(ss.entropy, task),
        {k: settings[k] for k in _RUN_SETTINGS if k in settings},
    )
    return {c.name: row.get(c.name) for c in DYNAMIC_TABLE.columns}


def _dynamic_report(folder, rows, scenarios, settings, figures: bool = True):
    """``dynamic_summary.md``: the Table 4 analogue (with the ablation rows) and failures."""
    from pathlib import Path

    from swarmpath.dynamic.bench import ablation_table, dynamic_table
    from swarmpath.io import write_text
    from swarmpath.words import plural

    failed = [r for r in rows if r["status"] != "ok"]
    text = ("# Dynamic campaign (Table 4 analogue)\n\n"
            f"Settings: {', '.join(f'{k} {v}' for k, v in settings.items())}. "
            f"{plural(len(rows), 'run')}, {len(failed)} failed.\n\n" + dynamic_table(rows))
    ablation = ablation_table(rows)
    if ablation:
        text += ("\n## Ablation: IDWA against its variants, paired by run (same global paths)\n\n"
                 "Metrics: medians and the median paired difference, two-sided Wilcoxon signed-rank test; "
                 "avoidance success: rates, discordant pairs (ipsoboa-idwa only / other only), exact "
                 "McNemar test.\n\n" + ablation)
    for r in failed:
        text += f"\nfailed: {r['scenario']} / {r['algorithm']} / run {r['run']}: {r['error']}"
    return [write_text(Path(folder) / "dynamic_summary.md", text.rstrip() + "\n")]


DYNAMIC = register_runner(Runner("dynamic", DYNAMIC_TABLE, dynamic_runner, _dynamic_report))
