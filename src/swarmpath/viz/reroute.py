"""The picture of a rerouted mission: before (red, dashed) and after (blue) in the 3D scene, the
top view and the altitude profile, with a cross where each problem of the mission was
(``swarmpath reroute --figure``). The scene is viz/scene.py's."""

from __future__ import annotations

import dataclasses

import numpy as np

from swarmpath.viz.scene import (
    draw_altitude_profile, draw_scene_3d, draw_scene_top, new_figure, save_figure, scene_legend_handles,
)

__all__ = ["reroute_figure", "save_reroute_figure", "BEFORE_COLOR", "AFTER_COLOR"]

BEFORE_COLOR = "#d62728"
AFTER_COLOR = "#1f77b4"


def _display(scenario, points):
    """The scenario with the mission's first and last points as its start and goal (for the
    markers only; not validated)."""
    from swarmpath.scenario import Mission

    ends = np.array([points[0], points[-1]], dtype=float)
    if scenario.terrain is not None and scenario.altitude_reference == "ground":
        ends[:, 2] -= scenario.terrain.height(ends[:, 0], ends[:, 1])
    return dataclasses.replace(scenario, missions=(Mission(tuple(ends[0].tolist()), tuple(ends[1].tolist())),))


def reroute_figure(scenario, mission, before, fixed, after):
    """A matplotlib figure: ``mission`` and ``before`` (its CheckReport), ``fixed`` and ``after``
    (the rerouted mission and its report)."""
    old, new = mission.xyz, fixed.xyz
    scene = _display(scenario, old)
    fig = new_figure((20, 6))
    ax3 = fig.add_subplot(1, 3, 1, projection="3d")
    draw_scene_3d(ax3, scene)
    ax3.set_box_aspect(None, zoom=0.95)
    (l_old,) = ax3.plot(old[:, 0], old[:, 1], old[:, 2], "--o", color=BEFORE_COLOR, markersize=3, linewidth=1.5,
                        label=f"before: {len(before.errors)} problem(s)")
    (l_new,) = ax3.plot(new[:, 0], new[:, 1], new[:, 2], "-o", color=AFTER_COLOR, markersize=3, linewidth=2,
                        label=f"after: {len(after.errors)} problem(s)")
    marks = np.array([p.where for p in before.errors], dtype=float).reshape(-1, 3)
    if len(marks):
        ax3.scatter(marks[:, 0], marks[:, 1], marks[:, 2], marker="x", color="black", s=40)
    ax3.set_title(f"{scenario.name}: {mission.path.name}")

    ax2 = fig.add_subplot(1, 3, 2)
    draw_scene_top(ax2, scene)
    ax2.plot(old[:, 0], old[:, 1], "--o", color=BEFORE_COLOR, markersize=3, linewidth=1.5)
    ax2.plot(new[:, 0], new[:, 1], "-o", color=AFTER_COLOR, markersize=3, linewidth=2)
    if len(marks):
        (l_marks,) = ax2.plot(marks[:, 0], marks[:, 1], "x", color="black", markersize=7, label="problem (before)")
    ax2.set_title("after: flyable" if after.flyable else f"after: NOT flyable ({len(after.errors)} problems)")

    axp = fig.add_subplot(1, 3, 3)
    draw_altitude_profile(axp, scenario, new, color=AFTER_COLOR, label="after")
    from swarmpath.terrain import altitude_profile

    p = altitude_profile(scenario, old)
    axp.plot(p["distance"], p["altitude"], "--", color=BEFORE_COLOR, linewidth=1.5, label="before")
    axp.set_title("altitude profile (each along its own path)")
    axp.legend(loc="upper right", fontsize=8)
    handles = [*scene_legend_handles(scene), l_old, l_new] + ([l_marks] if len(marks) else [])
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 8), frameon=False, fontsize=9)
    fig.tight_layout(rect=(0, 0.07, 1, 1), w_pad=3.0)
    return fig


def save_reroute_figure(scenario, mission, before, fixed, after, path) -> None:
    save_figure(reroute_figure(scenario, mission, before, fixed, after), path, crop=False)
