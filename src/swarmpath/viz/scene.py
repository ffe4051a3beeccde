"""Matplotlib drawing of a scenario's static scene (3D and top view)."""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")  # files only; no display needed
import numpy as np  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from swarmpath.scenario import Scenario  # noqa: E402

OBSTACLE_COLOR = "#7f8c8d"
NO_FLY_COLOR = "#e74c3c"
RADAR_COLOR = "#f39c12"
PATH_COLORS = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]


def __getattr__(name):
    # pyplot (its figure manager and state machine) only for the figures that use it:
    # `from swarmpath.viz.scene import plt` imports it then; plan.png does without.
    if name == "plt":
        import matplotlib.pyplot as plt

        return plt
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def new_figure(figsize) -> "matplotlib.figure.Figure":
    """A figure on the Agg canvas, without pyplot (nothing to close afterwards)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig


def draw_scene_3d(ax, scenario: Scenario, band: bool = True) -> None:
    """Cylinders (grey), no-fly zones (red, over the flight band), radar shells (orange)."""
    b = scenario.bounds
    theta = np.linspace(0.0, 2.0 * np.pi, 32)
    for c in scenario.cylinders:
        top = min(c.height, b.z[1]) if np.isfinite(c.height) else b.z[1]
        bottom = 0.0 if c.kind == "obstacle" else b.z[0]
        zz = np.array([bottom, top])
        T, Z = np.meshgrid(theta, zz)
        X = c.center[0] + c.radius * np.cos(T)
        Y = c.center[1] + c.radius * np.sin(T)
        color = OBSTACLE_COLOR if c.kind == "obstacle" else NO_FLY_COLOR
        ax.plot_surface(X, Y, Z, color=color, alpha=0.35 if c.kind == "obstacle" else 0.25, linewidth=0)
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
    for r in scenario.radars:
        for radius, alpha in ((r.r_max, 0.12), (r.r_min, 0.35)):
            X = r.center[0] + radius * np.cos(u) * np.sin(v)
            Y = r.center[1] + radius * np.sin(u) * np.sin(v)
            Z = np.clip(r.center[2] + radius * np.cos(v), 0.0, None)
            ax.plot_wireframe(X, Y, Z, color=RADAR_COLOR, alpha=alpha, linewidth=0.5)
    for i, m in enumerate(scenario.missions):
        ax.scatter(*m.start, color="green", s=40, marker="o", label="start" if i == 0 else None)
        ax.scatter(*m.goal, color="black", s=60, marker="*", label="goal" if i == 0 else None)
    ax.set_xlim(*b.x)
    ax.set_ylim(*b.y)
    ax.set_zlim(0.0, max(b.z[1], max((min(c.height, 2 * b.z[1]) for c in scenario.obstacles), default=0.0)))
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    ax.set_zlabel("z up (m)")


def draw_scene_top(ax, scenario: Scenario) -> None:
    """Top view: cylinders with their danger band (D + C), radar range, start and goal."""
    b = scenario.bounds
    D, C = scenario.drone.diameter, scenario.drone.safety_distance
    for c in scenario.cylinders:
        color = OBSTACLE_COLOR if c.kind == "obstacle" else NO_FLY_COLOR
        ax.add_patch(Circle(c.center, c.radius, color=color, alpha=0.5, linewidth=0))
        ax.add_patch(Circle(c.center, c.radius + D + C, fill=False, color=color, linestyle=":", linewidth=0.8))
    for r in scenario.radars:
        ax.add_patch(Circle(r.center[:2], r.r_max, fill=False, color=RADAR_COLOR, linestyle="--"))
        ax.add_patch(Circle(r.center[:2], r.r_min, color=RADAR_COLOR, alpha=0.3, linewidth=0))
    for m in scenario.missions:
        ax.plot(*m.start[:2], "o", color="green")
        ax.plot(*m.goal[:2], "*", color="black", markersize=10)
    ax.set_xlim(*b.x)
    ax.set_ylim(*b.y)
    ax.set_aspect("equal")
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")


def scene_legend_handles(scenario: Scenario) -> list:
    """Proxy artists naming the scene's colours, for the kinds of object the scenario has."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = []
    if scenario.obstacles:
        handles.append(Patch(color=OBSTACLE_COLOR, alpha=0.5, linewidth=0, label="obstacle (cylinder)"))
    if scenario.no_fly_zones:
        handles.append(Patch(color=NO_FLY_COLOR, alpha=0.5, linewidth=0, label="no-fly zone"))
    if scenario.cylinders:
        handles.append(Line2D([], [], color="#555555", linestyle=":", linewidth=0.8, label="danger band (D + C)"))
    if scenario.radars:
        handles.append(Patch(color=RADAR_COLOR, alpha=0.3, linewidth=0, label="radar, inside r_min"))
        handles.append(Line2D([], [], color=RADAR_COLOR, linestyle="--", label="radar range r_max"))
    handles.append(Line2D([], [], color="green", marker="o", linestyle="none", label="start"))
    handles.append(Line2D([], [], color="black", marker="*", markersize=10, linestyle="none", label="goal"))
    return handles


def save_figure(fig, path, crop: bool = True) -> None:
    """Save atomically (temporary file, then rename) and close the figure.

    ``crop`` trims the margins to the drawn content (``bbox_inches="tight"``), which costs
    one more layout pass of the whole figure; a figure already laid out by
    ``tight_layout`` can do without.
    """
    from swarmpath.io import atomic_path

    fmt = str(path).rsplit(".", 1)[-1] if "." in str(path) else "png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=120, bbox_inches="tight" if crop else None)
    if "matplotlib.pyplot" in sys.modules:  # a pyplot figure: release it
        sys.modules["matplotlib.pyplot"].close(fig)
