"""The paper's dynamic comparison (Table 4): one run = global plans + a flight of every drone.

``run_dynamic(scenario, combo, seed_sequence, settings)`` returns flat metrics (one row);
``dynamic_table(rows)`` turns rows into the Markdown Table 4 analogue. A campaign engine
(``swarmpath bench``) can call ``run_dynamic`` like any run function: it is deterministic
given the ``SeedSequence`` (the compute-time columns excepted).
"""

from __future__ import annotations

import math
import time

import numpy as np

__all__ = ["DYNAMIC_COMBOS", "ABLATION_COMBOS", "parse_combo", "run_dynamic", "dynamic_table",
           "PAIRED_METRICS", "paired_tests", "paired_test_cells", "ablation_table"]

# label -> (global optimizer, local planner, heading_adapt or None)
DYNAMIC_COMBOS: dict[str, tuple[str, str, "str | None"]] = {
    "ipsoboa-idwa": ("ipsoboa", "idwa", "sentence"),
    "boa-dwa": ("boa", "dwa", None),
    "iboa-dwa": ("iboa", "dwa", None),
    "hpsba-dwa": ("hpsba", "dwa", None),
    "hpsoboa-dwa": ("hpsoboa", "dwa", None),
    "pso-dwa": ("pso", "dwa", None),
    # ablations: the same global planner with the standard DWA, and IDWA with the paper's formula
    "ipsoboa-dwa": ("ipsoboa", "dwa", None),
    "ipsoboa-idwa-formula": ("ipsoboa", "idwa", "formula"),
}
ABLATION_COMBOS = ("ipsoboa-dwa", "ipsoboa-idwa-formula")

_SETTING_KEYS = {"population", "iterations", "waypoints", "dynamics", "evaluations"}


def parse_combo(combo: str) -> tuple[str, str, "str | None"]:
    """``(planner, local, heading_adapt)`` of a label such as ``"boa-dwa"`` or ``"ipsoboa-idwa-formula"``."""
    if combo in DYNAMIC_COMBOS:
        return DYNAMIC_COMBOS[combo]
    parts = combo.split("-")
    from swarmpath.optimizers import available

    if len(parts) in (2, 3) and parts[1] in ("dwa", "idwa"):
        if parts[0] in ("auto", *available()):  # auto: the recommended global planner
            if len(parts) == 2:
                return parts[0], parts[1], "sentence" if parts[1] == "idwa" else None
            if parts[1] == "idwa" and parts[2] in ("sentence", "formula"):
                return parts[0], "idwa", parts[2]
    raise ValueError(f"unknown dynamic combination {combo!r}; known: {', '.join(DYNAMIC_COMBOS)}")


def run_dynamic(scenario: str, combo: str, seed_sequence: np.random.SeedSequence, settings: dict) -> dict:
    """One run of ``combo`` on ``scenario``: flat metrics over the scenario's drones.

    ``settings``: ``population``, ``iterations``, ``waypoints`` of the global optimizer
    (defaults 30, 200, 10), ``evaluations`` (the budget of ``auto``, when it is the global
    planner) and optionally ``dynamics``, a dict of ``[dynamics]`` overrides.
    Drone i's optimizer seed is child i of ``seed_sequence`` (see
    :func:`swarmpath.dynamic.simulate.plan_seeds`).
    """
    import dataclasses

    from swarmpath.dynamic.simulate import fly, plan_global_paths
    from swarmpath.scenario import load_scenario

    unknown = set(settings) - _SETTING_KEYS
    if unknown:
        raise ValueError(f"unknown dynamic settings: {', '.join(sorted(unknown))}")
    planner, local, heading_adapt = parse_combo(combo)
    s = load_scenario(scenario)
    overrides = dict(settings.get("dynamics") or {})
    if heading_adapt:
        overrides["heading_adapt"] = heading_adapt
    if overrides:
        s = s.replace(dynamics=dataclasses.replace(s.dynamics, **overrides))
    started = time.perf_counter()
    extra = {"evaluations": int(settings["evaluations"])} if planner == "auto" and "evaluations" in settings else {}
    plans = plan_global_paths(s, planner, seed_sequence, int(settings.get("population", 30)),
                              int(settings.get("iterations", 200)), int(settings.get("waypoints", 10)), **extra)
    flight = fly(s, [p.waypoints for p in plans], local=local)
    seconds = time.perf_counter() - started
    drones = flight["drones"]
    ok = [d for d in drones if d["success"]]
    clear = [d["min_clearance"] for d in drones if d["min_clearance"] is not None]
    differs = [d["idwa_differs"] for d in drones if d.get("idwa_differs")]
    decisions = sum(x["decisions"] for x in differs)
    cycles = sum(x["cycles"] for x in differs)
    medians = [d["cycle_ms"]["median"] for d in drones if d["cycle_ms"]["median"] is not None]
    maxima = [d["cycle_ms"]["max"] for d in drones if d["cycle_ms"]["max"] is not None]
    return {
        "scenario": s.name,
        "combo": combo,
        "planner": planner,
        "local": local,
        "heading_adapt": heading_adapt,
        "drones": len(drones),
        "flown_length": float(np.mean([d["flown_length"] for d in drones])),
        "smoothness": float(np.mean([d["smoothness"] for d in drones])),
        "success": len(ok) / len(drones),
        "all_success": len(ok) == len(drones),
        "collisions": sum(d["status"] == "collision" for d in drones),
        "timeouts": sum(d["status"] == "timeout" for d in drones),
        "brakes": sum(e.get("cycles", 1) for d in drones for e in d["events"] if e["kind"] == "brake"),
        "min_clearance": float(min(clear)) if clear else None,
        "time_to_goal": float(np.mean([d["time_to_goal"] for d in ok])) if ok else None,
        "global_length": float(np.mean([p.path_length for p in plans])),
        "global_feasible": all(p.feasible for p in plans),
        "idwa_differs": cycles if local == "idwa" else None,
        "idwa_differs_fraction": (cycles / decisions
                                  if local == "idwa" and decisions else None),
        "paths": [_stored_paths(d, PATH_STEP) for d in drones],
        "cycle_ms_median": float(np.median(medians)) if medians else None,
        "cycle_ms_max": float(max(maxima)) if maxima else None,
        "seconds": seconds,
    }


PATH_STEP = 0.5  # s: the flown paths a campaign stores are sampled this often (and at the end)


def _stored_paths(drone: dict, every: float) -> dict:
    """What a campaign row keeps of a drone's flight for the report's 3D scene: the global path
    and the flown trajectory every ``every`` seconds (and its last point), to 0.01 m."""
    from swarmpath.dynamic.metrics import resample

    tr = drone["trajectory"]
    flown = resample(tr["t"], tr["xyz"], every)
    return {"mission": drone["mission"], "status": drone["status"],
            "global_path": np.round(np.asarray(drone["global_path"], dtype=float), 2).tolist(),
            "flown": np.round(flown, 2).tolist()}


def _mean(values):
    vals = [v for v in values if v is not None and not (isinstance(v, float) and math.isnan(v))]
    return sum(vals) / len(vals) if vals else None


def dynamic_table(rows) -> str:
    """Markdown Table 4 analogue: per scenario and combination, means over runs.

    Columns: runs, average flown length per drone (m), smoothness (F4 on the 1 s resampled
    trajectory, rad), avoidance success (% of runs in which every drone reached its goal
    without contact), drone success %, collisions, minimum clearance (m), cycle time, and for
    IDWA the share of decision cycles in which plain DWA would have chosen another command
    (mean over runs; "-" for DWA, or for rows stored before the count existed).
    Ablation rows (``ABLATION_COMBOS``) follow the main comparison, marked as such.
    """
    rows = [r for r in rows if r.get("status", "ok") == "ok"]
    by = {}
    for r in rows:
        by.setdefault(r["scenario"], {}).setdefault(r.get("combo") or r.get("algorithm"), []).append(r)
    order = list(DYNAMIC_COMBOS)
    out = []
    for scenario in sorted(by):
        combos = sorted(by[scenario], key=lambda c: (order.index(c) if c in order else len(order), c))
        out += [f"### {scenario}", "",
                "| combination | runs | avg flown length (m) | smoothness (rad) | avoidance success (% runs) "
                "| drone success (%) | collisions | min clearance (m) | cycle ms (median / max) "
                "| IDWA differs from DWA (% cycles) |",
                "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for c in combos:
            rs = by[scenario][c]
            label = f"{c} (ablation)" if c in ABLATION_COMBOS else c
            clear = [r["min_clearance"] for r in rs if r.get("min_clearance") is not None]
            med = _mean([r.get("cycle_ms_median") for r in rs])
            differs = _mean([r.get("idwa_differs_fraction") for r in rs])
            mx = max((r["cycle_ms_max"] for r in rs if r.get("cycle_ms_max") is not None), default=None)
            out.append(
                "| " + " | ".join([
                    label, str(len(rs)),
                    f"{_mean([r['flown_length'] for r in rs]):.1f}",
                    f"{_mean([r['smoothness'] for r in rs]):.2f}",
                    f"{100.0 * _mean([float(bool(r['all_success'])) for r in rs]):.0f}",
                    f"{100.0 * _mean([r['success'] for r in rs]):.0f}",
                    str(sum(int(r["collisions"]) for r in rs)),
                    f"{min(clear):.1f}" if clear else "-",
                    (f"{med:.2f} / {mx:.1f}" if med is not None and mx is not None else "-"),
                    f"{100.0 * differs:.1f}" if differs is not None else "-",
                ]) + " |"
            )
        out.append("")
    return "\n".join(out).rstrip() + "\n"


# ---------------------------------------------------------------------------- paired ablation tests

# (column, label): the per-run metrics compared pair by pair (lower is better for the first three)
PAIRED_METRICS = (
    ("flown_length", "avg flown length (m)"),
    ("smoothness", "smoothness (rad)"),
    ("time_to_goal", "time to goal (s)"),
    ("min_clearance", "min clearance (m)"),
)


def _wilcoxon(diff) -> float:
    """Two-sided Wilcoxon signed-rank p of paired differences (1.0 when every difference is 0)."""
    from scipy.stats import wilcoxon

    diff = np.asarray(diff, dtype=float)
    if not np.any(diff != 0.0):
        return 1.0
    return float(wilcoxon(diff, zero_method="wilcox", alternative="two-sided").pvalue)


def _mcnemar(b: int, c: int) -> float:
    """Exact McNemar p: the b + c discordant pairs against a fair coin (two-sided binomial test)."""
    from scipy.stats import binomtest

    return 1.0 if b + c == 0 else float(binomtest(b, b + c, 0.5).pvalue)


def paired_tests(rows, reference: str = "ipsoboa-idwa", others=ABLATION_COMBOS) -> list[dict]:
    """Each combination of ``others`` against ``reference``, paired by (scenario, run).

    The ablation combinations fly the same global paths as the reference in run r (the
    campaign keys global plans by planner), so run r of both is a pair. Only pairs where
    both rows are 'ok' (and, per metric, both values are defined) count. Per metric of
    :data:`PAIRED_METRICS`: the medians, the median of (other - reference) and a two-sided
    Wilcoxon signed-rank test (``scipy.stats.wilcoxon``, zero differences dropped). For
    avoidance success (every drone at its goal, no contact): both rates and an exact
    McNemar test on the discordant pairs. One dict per (scenario, other, metric).
    """
    ok = [r for r in rows if r.get("status", "ok") == "ok"]
    by = {}
    for r in ok:
        by.setdefault((r["scenario"], r.get("combo") or r.get("algorithm")), {})[int(r["run"])] = r
    out = []
    for scenario in sorted({s for s, _ in by}):
        ref = by.get((scenario, reference))
        if not ref:
            continue
        for other in others:
            oth = by.get((scenario, other))
            if not oth:
                continue
            runs = sorted(set(ref) & set(oth))
            for col, label in PAIRED_METRICS:
                pairs = [(ref[k][col], oth[k][col]) for k in runs
                         if ref[k].get(col) is not None and oth[k].get(col) is not None]
                if not pairs:
                    continue
                a, b = np.array(pairs, dtype=float).T
                out.append({"scenario": scenario, "reference": reference, "other": other, "metric": col,
                            "label": label, "pairs": len(pairs), "reference_median": float(np.median(a)),
                            "other_median": float(np.median(b)), "median_difference": float(np.median(b - a)),
                            "test": "Wilcoxon signed-rank", "p": _wilcoxon(b - a)})
            if runs:
                sa = [bool(ref[k]["all_success"]) for k in runs]
                sb = [bool(oth[k]["all_success"]) for k in runs]
                only_ref = sum(x and not y for x, y in zip(sa, sb))
                only_other = sum(y and not x for x, y in zip(sa, sb))
                out.append({"scenario": scenario, "reference": reference, "other": other,
                            "metric": "all_success", "label": "avoidance success (% runs)", "pairs": len(runs),
                            "reference_median": 100.0 * sum(sa) / len(runs),
                            "other_median": 100.0 * sum(sb) / len(runs),
                            "median_difference": None, "discordant": (only_ref, only_other),
                            "test": "exact McNemar", "p": _mcnemar(only_ref, only_other)})
    return out


def paired_test_cells(t: dict, alpha: float = 0.05) -> tuple[str, str, str, str]:
    """A paired test's cells for a table: reference, other, difference, verdict."""
    if t["metric"] == "all_success":
        ref, oth = f"{t['reference_median']:.0f} %", f"{t['other_median']:.0f} %"
        diff = "discordant {} / {}".format(*t["discordant"])
    else:
        ref, oth = f"{t['reference_median']:.2f}", f"{t['other_median']:.2f}"
        diff = f"{t['median_difference']:+.2f}"
    return ref, oth, diff, "differ" if t["p"] < alpha else "no significant difference"


def ablation_table(rows, reference: str = "ipsoboa-idwa", others=ABLATION_COMBOS, alpha: float = 0.05) -> str:
    """Markdown: :func:`paired_tests`, one table per scenario ("" when no pair exists).

    A metric's row shows both medians and the median paired difference (other - reference);
    the success row shows both rates and the discordant pairs (reference only / other only).
    """
    tests = paired_tests(rows, reference, others)
    out = []
    for scenario in sorted({t["scenario"] for t in tests}):
        out += [f"### {scenario}: ablation, paired by run", "",
                f"| {reference} against | pairs | metric | {reference} | other | difference | test | p "
                f"| at {alpha:g} |",
                "|---|---:|---|---:|---:|---:|---|---:|---|"]
        for t in (t for t in tests if t["scenario"] == scenario):
            ref, oth, diff, verdict = paired_test_cells(t, alpha)
            out.append(f"| {t['other']} | {t['pairs']} | {t['label']} | {ref} | {oth} | {diff} "
                       f"| {t['test']} | {t['p']:.3g} | {verdict} |")
        out.append("")
    return "\n".join(out).rstrip() + "\n" if out else ""

