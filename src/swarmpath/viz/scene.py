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


TERRAIN_CMAP = "terrain"


def _terrain_drawing(scenario: Scenario):
    """``(ground(x, y), z_low, z_high)`` of the drawn space: flat ground at 0 without terrain;
    over terrain, ENU z from the lowest ground to the band's top above the highest."""
    b = scenario.bounds
    if scenario.terrain is None:
        return (lambda x, y: 0.0), b.z[0], b.z[1]
    from swarmpath.terrain import surface_grid

    _, _, Z = surface_grid(scenario.terrain, b)
    above = scenario.altitude_reference == "ground"
    return (lambda x, y: float(scenario.ground(x, y))), float(Z.min()), float(Z.max() + b.z[1] if above else b.z[1])


def draw_terrain_3d(ax, scenario: Scenario) -> None:
    """The terrain as a decimated surface (nothing without terrain)."""
    if scenario.terrain is None:
        return
    from swarmpath.terrain import surface_grid

    X, Y, Z = surface_grid(scenario.terrain, scenario.bounds, max_nodes=60)
    ax.plot_surface(X, Y, Z, cmap=TERRAIN_CMAP, alpha=0.55, linewidth=0, antialiased=False, rstride=1, cstride=1)


def draw_scene_3d(ax, scenario: Scenario, band: bool = True) -> None:
    """Terrain (if any), cylinders (grey), no-fly zones (red, over the flight band), radar shells (orange)."""
    b = scenario.bounds
    ground, z_low, z_high = _terrain_drawing(scenario)
    above = scenario.altitude_reference == "ground"
    draw_terrain_3d(ax, scenario)
    theta = np.linspace(0.0, 2.0 * np.pi, 32)
    for c in scenario.cylinders:
        g = ground(*c.center)
        top = min(c.height, b.z[1]) if np.isfinite(c.height) else b.z[1]
        bottom = 0.0 if c.kind == "obstacle" else b.z[0]
        if scenario.terrain is not None:  # standing on the ground under the axis
            top = (g if above else 0.0) + top if np.isfinite(c.height) else z_high
            bottom = g if c.kind == "obstacle" else z_low
        zz = np.array([bottom, top])
        T, Z = np.meshgrid(theta, zz)
        X = c.center[0] + c.radius * np.cos(T)
        Y = c.center[1] + c.radius * np.sin(T)
        color = OBSTACLE_COLOR if c.kind == "obstacle" else NO_FLY_COLOR
        ax.plot_surface(X, Y, Z, color=color, alpha=0.35 if c.kind == "obstacle" else 0.25, linewidth=0)
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
    for r in scenario.radars:
        cz = float(scenario.enu(r.center)[2])
        for radius, alpha in ((r.r_max, 0.12), (r.r_min, 0.35)):
            X = r.center[0] + radius * np.cos(u) * np.sin(v)
            Y = r.center[1] + radius * np.sin(u) * np.sin(v)
            Z = np.clip(cz + radius * np.cos(v), z_low if scenario.terrain is not None else 0.0, None)
            ax.plot_wireframe(X, Y, Z, color=RADAR_COLOR, alpha=alpha, linewidth=0.5)
    for i, m in enumerate(scenario.missions):
        s, g = scenario.enu(m.start), scenario.enu(m.goal)
        ax.scatter(*s, color="green", s=40, marker="o", label="start" if i == 0 else None)
        ax.scatter(*g, color="black", s=60, marker="*", label="goal" if i == 0 else None)
    ax.set_xlim(*b.x)
    ax.set_ylim(*b.y)
    if scenario.terrain is not None:
        ax.set_zlim(z_low, z_high)
    else:
        ax.set_zlim(0.0, max(b.z[1], max((min(c.height, 2 * b.z[1]) for c in scenario.obstacles), default=0.0)))
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    ax.set_zlabel("z up (m)")


def draw_scene_top(ax, scenario: Scenario) -> None:
    """Top view: terrain contours (if any), cylinders with their danger band (D + C), radar range,
    start and goal."""
    b = scenario.bounds
    D, C = scenario.drone.diameter, scenario.drone.safety_distance
    if scenario.terrain is not None:
        from swarmpath.terrain import surface_grid

        X, Y, Z = surface_grid(scenario.terrain, b, max_nodes=120)
        ax.contourf(X, Y, Z, levels=14, cmap=TERRAIN_CMAP, alpha=0.45)
        ax.contour(X, Y, Z, levels=14, colors="#6d5b45", linewidths=0.3, alpha=0.6)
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
    if scenario.terrain is not None:
        handles.append(Patch(color="#8c6d46", alpha=0.55, linewidth=0, label="terrain"))
    handles.append(Line2D([], [], color="green", marker="o", linestyle="none", label="start"))
    handles.append(Line2D([], [], color="black", marker="*", markersize=10, linestyle="none", label="goal"))
    return handles


def draw_altitude_profile(ax, scenario: Scenario, waypoints, color="#1f77b4", label="flight altitude") -> None:
    """Ground, flight altitude and the flight band along the path's horizontal distance."""
    from swarmpath.terrain import altitude_profile

    p = altitude_profile(scenario, waypoints)
    d = p["distance"]
    ax.fill_between(d, p["band_low"], p["band_high"], color="#2ca02c", alpha=0.12, linewidth=0, label="flight band")
    ax.fill_between(d, min(p["ground"].min(), p["altitude"].min()) - 10.0, p["ground"], color="#8c6d46",
                    alpha=0.55, linewidth=0, label="ground")
    ax.plot(d, p["altitude"], color=color, linewidth=2, label=label)
    w = np.asarray(waypoints, dtype=float)
    ax.plot(p["waypoint_distance"], w[:, 2], "o", color=color, markersize=3)
    ax.set_xlim(0.0, float(d[-1]) if d[-1] > 0 else 1.0)
    ax.set_xlabel("horizontal distance along the path (m)")
    ax.set_ylabel("z up (m)")
    ax.grid(alpha=0.3)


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
