"""The figure of benchmarks/scale.py: the default plan's time (and its split) against the number
of cylinders, log-log, with K^1 and K^1.3 guides; the cities and OMPL's runs beside them."""

from __future__ import annotations

import math

from matplotlib.figure import Figure

__all__ = ["save_scale_figure"]

PARTS = (("plan_s", "plan (first of a fresh process)", "C0", "o", "-"),
         ("warm_plan_s", "plan (warm, same process)", "C0", "o", ":"),
         ("seeding_s", "route seeding", "C1", "s", "-"),
         ("refinement_s", "refinement (CMA-ES, less the cost)", "C2", "^", "-"),
         ("cost_s", "cost evaluations", "C4", "v", "-"))
OMPL = {"BITstar": ("C3", "D", "BIT*"), "RRTstar": ("C5", "P", "RRT*")}
CITY = {"helsinki": ("*", "helsinki (buildings)"), "helsinki-low": ("X", "helsinki, band 10-45 m")}


def save_scale_figure(summary: dict, path) -> None:
    """``summary``: benchmarks/scale.py's ``{"sizes": [...], "cities": [...], "ompl": {...}}``, each
    point a dict with ``k`` (or ``volumes``), the median times in seconds and the median ``cost``."""
    from swarmpath.io import atomic_path

    sizes = sorted(summary.get("sizes", []), key=lambda p: p["k"])
    cities = summary.get("cities", [])
    ompl = summary.get("ompl", {})
    fig = Figure(figsize=(11.0, 4.4), layout="constrained")
    ax, bx = fig.subplots(1, 2)
    ks = [p["k"] for p in sizes]
    for key, label, colour, marker, style in PARTS:
        pts = [(p["k"], p[key]) for p in sizes if p.get(key) and p[key] > 0 and math.isfinite(p[key])]
        if pts:
            ax.plot(*zip(*pts), marker=marker, color=colour, linestyle=style, label=label)
    anchor = [p for p in sizes if p["k"] >= 100] or sizes
    if anchor:  # guides through the first plan's time at the smallest K >= 100
        k0, t0 = anchor[0]["k"], anchor[0]["plan_s"]
        kk = [k for k in ks if k >= k0]
        for power, style in ((1.0, (0, (4, 3))), (1.3, (0, (1, 2)))):
            ax.plot(kk, [t0 * (k / k0) ** power for k in kk], color="0.5", linestyle=style, linewidth=1.0,
                    label=f"K^{power:g} guide")
    for name, (colour, marker, label) in OMPL.items():
        pts = [(p["k"], p["wall_s"]) for p in ompl.get(name, []) if p.get("k")]
        if pts:
            ax.plot(*zip(*pts), linestyle="none", marker=marker, color=colour, markerfacecolor="none",
                    label=f"{label} wall (given auto's time)")
    for p in cities:
        marker, label = CITY.get(p["map"], ("x", p["map"]))
        ax.plot([p["volumes"]], [p["plan_s"]], linestyle="none", marker=marker, color="k", markersize=9,
                label=f"{label}, {p['volumes']} volumes")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("cylinders K (cities: buildings)")
    ax.set_ylabel("median wall time (s)")
    ax.set_title("default plan: time and where it goes")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small", loc="upper left")

    pts = [(p["k"], p["cost"]) for p in sizes]
    if pts:
        bx.plot(*zip(*pts), marker="o", color="C0", label="auto (default plan)")
    finite = [c for _, c in pts] + [p[key] for rows in ompl.values() for p in rows for key in ("cost", "raw_cost")
                                    if p.get("k") and math.isfinite(p.get(key, math.inf))]
    top = max(finite or [1.0]) * 1.04  # where a median run without a feasible path is marked
    for name, (colour, marker, label) in OMPL.items():
        rows = [p for p in ompl.get(name, []) if p.get("k")]
        for key, style, fill, what in (("cost", "-", None, "resampled to auto's waypoints"),
                                       ("raw_cost", "--", "none", "its own vertices")):
            good = [(p["k"], p[key]) for p in rows if math.isfinite(p.get(key, math.inf))]
            bad = [p["k"] for p in rows if not math.isfinite(p.get(key, math.inf))]
            if good:
                bx.plot(*zip(*good), marker=marker, color=colour, linestyle=style, markerfacecolor=fill,
                        label=f"{label}, {what}")
            if bad:
                bx.plot(bad, [top] * len(bad), linestyle="none", marker="x", color=colour,
                        label=f"{label}, {what}: median run infeasible")
    bx.set_xscale("log")
    bx.set_xlabel("cylinders K")
    bx.set_ylabel("median path cost")
    bx.set_title("median cost at equal wall time (x: no feasible median)")
    bx.grid(True, which="both", alpha=0.3)
    bx.legend(fontsize="x-small")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
