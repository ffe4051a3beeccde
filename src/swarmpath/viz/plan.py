"""The picture of one plan: 3D scene with the path, top view, convergence curve; over terrain
also the altitude profile (ground, flight altitude, band) along the path."""

from __future__ import annotations

from swarmpath.viz.scene import (
    draw_altitude_profile, draw_bad_segments, draw_scene_3d, draw_scene_top, fit_z, new_figure, save_figure,
    scene_legend_handles,
)

__all__ = ["plan_figure", "save_plan_figure"]


def plan_figure(result):
    """A matplotlib figure for a :class:`~swarmpath.planner.PlanResult`."""
    terrain = result.scenario.terrain is not None
    panels = 4 if terrain else 3
    fig = new_figure((20, 6) if terrain else (15, 6))
    ax3 = fig.add_subplot(1, panels, 1, projection="3d")
    draw_scene_3d(ax3, result.scenario)
    ax3.set_box_aspect(None, zoom=0.95)  # keeps the z label inside the panel, off the top view
    w = result.waypoints
    (path,) = ax3.plot(w[:, 0], w[:, 1], w[:, 2], "-o", color="#1f77b4", markersize=3, linewidth=2,
                       label=f"path ({result.algorithm})")
    fit_z(ax3, result.scenario, [w])
    ax3.set_title(f"{result.scenario.name}: {result.algorithm}, seed {result.seed}")

    ax2 = fig.add_subplot(1, panels, 2)
    ground = draw_scene_top(ax2, result.scenario)
    ax2.plot(w[:, 0], w[:, 1], "-o", color="#1f77b4", markersize=3, linewidth=2)
    # an infeasible path: where it collides or leaves the band (a feasible one has no such segment)
    bad = None if result.cost.feasible else draw_bad_segments(ax3, ax2, result.scenario, w)
    if ground is not None:  # the ground's colours, in the 3D view and the top view alike
        bar = fig.colorbar(ground, ax=ax2, fraction=0.046, pad=0.03)
        bar.set_label("ground, z up (m)")
        bar.solids.set_alpha(1.0)
    c = result.cost
    ax2.set_title(
        f"length {c.length:.1f} m, cost {c.total:.1f}, " + ("feasible" if c.feasible else "INFEASIBLE")
    )

    if terrain:
        axp = fig.add_subplot(1, panels, 3)
        draw_altitude_profile(axp, result.scenario, w)
        low = c.min_ground_clearance
        axp.set_title("altitude profile" + ("" if low is None else f": lowest {low:.1f} m above ground"))
        axp.legend(loc="upper right", fontsize=8)
    ax = fig.add_subplot(1, panels, panels)
    ax.plot(range(len(result.curve)), result.curve, color="#1f77b4")
    ax.set_xlabel("CMA-ES generation (0: best route seed)" if result.algorithm == "auto" else "iteration")
    ax.set_ylabel("best cost so far")
    if result.curve.size and result.curve.min() > 0 and result.curve.max() / result.curve.min() > 20:
        ax.set_yscale("log")
    ax.set_title("convergence")
    ax.grid(alpha=0.3)
    handles = [*scene_legend_handles(result.scenario), path, *([bad] if bad is not None else [])]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False, fontsize=9)
    fig.tight_layout(rect=(0, 0.06, 1, 1), w_pad=3.0)
    return fig


def save_plan_figure(result, path) -> None:
    save_figure(plan_figure(result), path, crop=False)  # tight_layout has placed everything
