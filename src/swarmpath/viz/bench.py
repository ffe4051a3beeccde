"""Figures of a static campaign: convergence curves, best paths per scenario, cost box plots."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from swarmpath.bench.stats import ordered  # noqa: E402
from swarmpath.viz.scene import (  # noqa: E402
    PATH_COLORS,
    draw_scene_3d,
    draw_scene_top,
    fit_z,
    save_figure,
    scene_legend_handles,
)

__all__ = ["convergence_figure", "paths_figure", "boxplot_figure", "save_campaign_figures"]


def _ok(rows):
    return [r for r in rows if r["status"] == "ok"]


def _colors(algorithms):
    return {a: PATH_COLORS[i % len(PATH_COLORS)] for i, a in enumerate(algorithms)}


def convergence_figure(rows, scenarios, algorithm_order=()):
    """One panel per scenario: mean best-so-far cost per algorithm, shaded 10th-90th percentile."""
    rows = _ok(rows)
    scen = ordered({r["scenario"] for r in rows}, list(scenarios))
    algs = ordered({r["algorithm"] for r in rows}, algorithm_order)
    colors = _colors(algs)
    fig, axes = plt.subplots(1, len(scen), figsize=(5.2 * len(scen), 4.2), squeeze=False)
    for ax, s in zip(axes[0], scen):
        for a in algs:
            curves = [r["curve"] for r in rows if r["scenario"] == s and r["algorithm"] == a]
            if not curves:
                continue
            n = min(len(c) for c in curves)
            C = np.array([c[:n] for c in curves], dtype=float)
            it = np.arange(n)
            ax.plot(it, C.mean(axis=0), color=colors[a], label=f"{a} ({len(curves)})", linewidth=1.6)
            lo, hi = np.percentile(C, [10, 90], axis=0)
            ax.fill_between(it, lo, hi, color=colors[a], alpha=0.15, linewidth=0)
        ax.set_yscale("log")
        ax.set_xlabel("iteration")
        ax.set_ylabel("best cost so far")
        ax.set_title(f"{s}: mean, 10-90% band")
        ax.grid(alpha=0.3, which="both")
        # below the panel, where it hides no curve (run counts can differ between scenarios)
        ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, frameon=False)
    fig.tight_layout()
    return fig


def paths_figure(rows, scenario, name, algorithm_order=()):
    """The lowest-cost path of every algorithm on one scenario: 3D scene and top view."""
    rows = [r for r in _ok(rows) if r["scenario"] == name]
    algs = ordered({r["algorithm"] for r in rows}, algorithm_order)
    colors = _colors(algs)
    fig = plt.figure(figsize=(13, 5.8))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    draw_scene_3d(ax3, scenario)
    ax2 = fig.add_subplot(1, 2, 2)
    draw_scene_top(ax2, scenario)
    drawn = []
    for a in algs:
        best = min((r for r in rows if r["algorithm"] == a), key=lambda r: r["cost_total"])
        w = np.asarray(best["waypoints"], dtype=float)
        drawn.append(w)
        label = (f"{a}: cost {best['cost_total']:.0f}, {best['path_length']:.0f} m"
                 + ("" if best["feasible"] else ", infeasible"))
        ax3.plot(w[:, 0], w[:, 1], w[:, 2], "-o", color=colors[a], markersize=2, linewidth=1.5, label=a)
        ax2.plot(w[:, 0], w[:, 1], marker="o", color=colors[a], markersize=2, linewidth=1.5, label=label,
                 linestyle="-" if best["feasible"] else "--")
    fit_z(ax3, scenario, drawn)
    ax3.set_title(f"{name}: best path of each algorithm")
    ax2.set_title("top view")
    fig.tight_layout()
    # Both legends sit right of the top view, outside it, so that they cover no path.
    box = ax2.get_position()
    fig.legend(*ax2.get_legend_handles_labels(), fontsize=8, loc="upper left",
               bbox_to_anchor=(box.x1 + 0.01, box.y1), borderaxespad=0.0,
               title="best run (dashed: infeasible)", title_fontsize=8)
    fig.legend(handles=scene_legend_handles(scenario), fontsize=8, loc="lower left",
               bbox_to_anchor=(box.x1 + 0.01, box.y0), borderaxespad=0.0)
    return fig


def boxplot_figure(rows, scenarios, algorithm_order=()):
    """One panel per scenario: final costs of every algorithm's runs (log scale)."""
    rows = _ok(rows)
    scen = ordered({r["scenario"] for r in rows}, list(scenarios))
    algs = ordered({r["algorithm"] for r in rows}, algorithm_order)
    fig, axes = plt.subplots(1, len(scen), figsize=(5.2 * len(scen), 4.2), squeeze=False)
    for ax, s in zip(axes[0], scen):
        present = [a for a in algs if any(r["scenario"] == s and r["algorithm"] == a for r in rows)]
        data = [[r["cost_total"] for r in rows if r["scenario"] == s and r["algorithm"] == a] for a in present]
        ax.boxplot(data)
        ax.set_xticks(range(1, len(present) + 1), present, rotation=30)
        for i, d in enumerate(data, start=1):
            ax.scatter(np.full(len(d), i), d, s=8, color="#1f77b4", alpha=0.6, zorder=3)
        ax.set_yscale("log")
        ax.set_ylabel("final cost")
        ax.set_title(f"{s}: final cost per run")
        ax.grid(alpha=0.3, axis="y", which="both")
    fig.tight_layout()
    return fig


def save_campaign_figures(folder, rows, scenarios: dict, algorithm_order=()) -> list[Path]:
    """convergence.png, costs.png and paths-<scenario>.png in ``folder``."""
    folder = Path(folder)
    out = []
    path = folder / "convergence.png"
    save_figure(convergence_figure(rows, scenarios, algorithm_order), path)
    out.append(path)
    path = folder / "costs.png"
    save_figure(boxplot_figure(rows, scenarios, algorithm_order), path)
    out.append(path)
    present = {r["scenario"] for r in _ok(rows)}
    for name, scenario in scenarios.items():
        if name in present:
            path = folder / f"paths-{name}.png"
            save_figure(paths_figure(rows, scenario, name, algorithm_order), path)
            out.append(path)
    return out
