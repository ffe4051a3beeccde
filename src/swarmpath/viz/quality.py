"""The anytime figure of benchmarks/quality.py: gap to the best-known cost against wall time."""

from __future__ import annotations

import math

from matplotlib.figure import Figure

__all__ = ["save_anytime_figure"]

STYLE = {"auto": ("C0", "o", "auto (evaluation budget)"), "BITstar": ("C3", "s", "BIT* (time limit)"),
         "RRTstar": ("C2", "^", "RRT* (time limit)")}


def save_anytime_figure(curves: dict, path) -> None:
    """``curves``: {panel title: {planner: [(median wall s, median gap %, setting)]}}."""
    from swarmpath.io import atomic_path

    panels = list(curves)
    fig = Figure(figsize=(4.2 * len(panels), 4.0), layout="constrained")
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    floor = 1e-3  # a gap of 0 (the best-known itself) drawn at 0.001 %
    for ax, title in zip(axes, panels):
        for planner, pts in curves[title].items():
            colour, marker, label = STYLE.get(planner, ("k", "x", planner))
            pts = sorted(pts)
            xs = [1e3 * w for w, g, _ in pts if math.isfinite(g)]
            ys = [max(g, floor) for w, g, _ in pts if math.isfinite(g)]
            ax.plot(xs, ys, marker=marker, color=colour, label=label)
            none = [1e3 * w for w, g, _ in pts if not math.isfinite(g)]
            if none:  # budgets where the median run found no feasible path
                ax.plot(none, [ax.get_ylim()[1] if ys else 100.0] * len(none), linestyle="none",
                        marker="x", color=colour)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("median wall time per plan (ms)")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("median gap to best-known cost (%)")
    axes[0].legend(loc="center right", fontsize="small")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
