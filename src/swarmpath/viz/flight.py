"""Figures of a flight (``swarmpath.flight/1`` dict): 3D view and an animated GIF."""

from __future__ import annotations

import numpy as np

from swarmpath.viz.scene import (
    PATH_COLORS,
    draw_scene_3d,
    draw_scene_top,
    fit_z,
    plt,
    save_figure,
    scene_legend_handles,
)

__all__ = ["flight_figure", "save_flight_figure", "save_flight_animation"]

MOVING_COLOR = "#8e44ad"


def _scenario(flight):
    from swarmpath.scenario import parse_scenario

    return parse_scenario(flight["scenario_definition"], source="flight: scenario_definition")


def drone_label(d, t: "float | None" = None) -> str:
    """``drone K: STATUS``; at time ``t`` (an animation's frame) the status only once the drone's
    flight has ended (its trajectory's last time: it reached its goal, collided or ran out of
    time), ``flying`` before."""
    ended = t is None or t >= float(d["trajectory"]["t"][-1]) - 1e-6
    return f"drone {d['mission']}: {d['status'] if ended else 'flying'}"


def _legend_handles(flight, scenario, tracks: bool = True) -> list:
    """Drones (with their status), global path, moving spheres (and their tracks), the scene's colours."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Line2D([], [], color=PATH_COLORS[d["mission"] % len(PATH_COLORS)], linewidth=2,
                      label=drone_label(d)) for d in flight["drones"]]
    handles.append(Line2D([], [], color="#555555", linestyle="--", linewidth=1, label="global path"))
    if flight["moving_obstacles"]:
        handles.append(Patch(color=MOVING_COLOR, alpha=0.4, linewidth=0, label="moving sphere"))
        if tracks:
            handles.append(Line2D([], [], color=MOVING_COLOR, linestyle=":", linewidth=1.5, label="sphere's track"))
    return handles + scene_legend_handles(scenario)


def flight_figure(flight):
    """3D view (global paths dashed, flown trajectories solid, spheres' tracks) and a top view."""
    scenario = _scenario(flight)
    fig = plt.figure(figsize=(13, 6))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    draw_scene_3d(ax3, scenario)
    ax2 = fig.add_subplot(1, 2, 2)
    draw_scene_top(ax2, scenario)
    for d in flight["drones"]:
        color = PATH_COLORS[d["mission"] % len(PATH_COLORS)]
        g = np.asarray(d["global_path"])
        xyz = np.asarray(d["trajectory"]["xyz"])
        ax3.plot(g[:, 0], g[:, 1], g[:, 2], "--", color=color, linewidth=1, alpha=0.7)
        ax3.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], "-", color=color, linewidth=2)
        ax2.plot(g[:, 0], g[:, 1], "--", color=color, linewidth=1, alpha=0.7)
        ax2.plot(xyz[:, 0], xyz[:, 1], "-", color=color, linewidth=2)
        if d["collision"]:
            ax2.plot(xyz[-1, 0], xyz[-1, 1], "x", color="red", markersize=12, markeredgewidth=3)
    for k, m in enumerate(flight["moving_obstacles"]):
        xyz = np.asarray(m["xyz"])
        if len(xyz):
            ax3.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], ":", color=MOVING_COLOR, linewidth=1.5)
            ax2.plot(xyz[:, 0], xyz[:, 1], ":", color=MOVING_COLOR, linewidth=1.5)
            ax2.add_patch(plt.Circle(xyz[-1, :2], m["radius"], color=MOVING_COLOR, alpha=0.3))
    fit_z(ax3, scenario, [np.asarray(d["global_path"]) for d in flight["drones"]]
          + [np.asarray(d["trajectory"]["xyz"]) for d in flight["drones"]])
    from swarmpath.words import heading_adapt_phrase

    title = f"{flight['scenario']}: {flight['planner']}-{flight['local']}"
    if flight.get("heading_adapt"):  # IDWA: which reading, and in a second line what it means
        reading = flight["heading_adapt"]
        title += f" ({reading}), seed {flight['seed']}\nIDWA's {reading} reading: {heading_adapt_phrase(reading)}"
    else:
        title += f", seed {flight['seed']}"
    ax3.set_title(title, **({"fontsize": 11} if flight.get("heading_adapt") else {}))
    ok = sum(d["success"] for d in flight["drones"])
    n = len(flight["drones"])
    reached = f"{ok}/{n} drone reached its goal" if n == 1 else f"{ok}/{n} drones reached their goal"
    ax2.set_title(f"top view: {reached}" + (" (spheres at the end)" if flight["moving_obstacles"] else ""))
    fig.tight_layout()
    box = ax2.get_position()  # the legend right of the top view, where it covers nothing
    fig.legend(handles=_legend_handles(flight, scenario), fontsize=8, loc="upper left",
               bbox_to_anchor=(box.x1 + 0.01, box.y1), borderaxespad=0.0)
    return fig


def save_flight_figure(flight, path) -> None:
    save_figure(flight_figure(flight), path)


def save_flight_animation(flight, path, frames: int = 60, fps: int = 10) -> None:
    """An animated top view (GIF through Pillow), subsampled to about ``frames`` frames.

    The still scene (obstacles, global paths, legend) is drawn once; each frame redraws only
    the trails, the drones, the spheres and the time on top of it, and every frame is mapped
    to one palette taken from the last frame (which has every colour of the animation).
    """
    from matplotlib.patches import Circle
    from PIL import Image

    from swarmpath.io import atomic_path

    scenario = _scenario(flight)
    t_all = np.asarray(flight["moving_obstacles"][0]["t"]) if flight["moving_obstacles"] else np.asarray(
        max((d["trajectory"]["t"] for d in flight["drones"]), key=len))
    n = len(t_all)
    idx = np.unique(np.linspace(0, max(n - 1, 0), max(2, min(frames, n))).astype(int))
    # 7.5 in at 120 dpi: 900 px wide, with the text at a legible size
    fig, ax = plt.subplots(figsize=(7.5, 8.4), dpi=120)
    draw_scene_top(ax, scenario)
    trails, heads = [], []
    for d in flight["drones"]:
        color = PATH_COLORS[d["mission"] % len(PATH_COLORS)]
        g = np.asarray(d["global_path"])
        ax.plot(g[:, 0], g[:, 1], "--", color=color, linewidth=0.8, alpha=0.6)
        (trail,) = ax.plot([], [], "-", color=color, linewidth=1.8)
        (head,) = ax.plot([], [], "o", color=color, markersize=6)
        trails.append(trail)
        heads.append(head)
    spheres = []
    for m in flight["moving_obstacles"]:
        start = tuple(m["xyz"][0][:2]) if len(m["xyz"]) else (0.0, 0.0)  # finite, for the layout
        c = Circle(start, m["radius"], color=MOVING_COLOR, alpha=0.45)
        ax.add_patch(c)
        spheres.append(c)
    title = ax.set_title(f"{flight['scenario']}  t = {t_all[-1]:.1f} s", fontsize=13)
    handles = _legend_handles(flight, scenario, tracks=False)
    legend = fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=9, frameon=False)
    fig.tight_layout(rect=(0, 0.04 + 0.028 * ((len(handles) + 2) // 3), 1, 1))
    moving = trails + heads + spheres + [title]
    for a in moving:
        a.set_animated(True)  # left out of the full draw: the background has none of them
    # The drones' legend entries say "flying" until each drone's flight ends, then its status:
    # laid out with the final text (the widest), left out of the background (transparent while
    # it is drawn), then drawn with each frame's text.
    statuses = legend.get_texts()[:len(flight["drones"])]
    for text in statuses:
        text.set_alpha(0.0)
    trajs = [(np.asarray(d["trajectory"]["t"]), np.asarray(d["trajectory"]["xyz"])) for d in flight["drones"]]

    def update(k):
        t = t_all[k]
        for (tt, xyz), trail, head in zip(trajs, trails, heads):
            upto = int(np.searchsorted(tt, t + 1e-9))
            trail.set_data(xyz[:upto, 0], xyz[:upto, 1])
            if 0 < upto < len(tt) or (upto == len(tt) and abs(tt[-1] - t) < 1e-6):
                head.set_data([xyz[upto - 1, 0]], [xyz[upto - 1, 1]])
            else:
                head.set_data([], [])
        for c, m in zip(spheres, flight["moving_obstacles"]):
            c.center = tuple(m["xyz"][k][:2])
        title.set_text(f"{flight['scenario']}  t = {t:.1f} s")
        for text, d in zip(statuses, flight["drones"]):
            text.set_text(drone_label(d, t))

    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    for text in statuses:
        text.set_alpha(None)
    images = []
    for k in idx:
        update(k)
        canvas.restore_region(background)
        for a in moving + statuses:
            ax.draw_artist(a)
        images.append(Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy()))
    plt.close(fig)
    palette = images[-1].quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    gif = [im.quantize(palette=palette, dither=Image.Dither.NONE) for im in images]
    with atomic_path(path) as tmp:
        gif[0].save(tmp, format="GIF", save_all=True, append_images=gif[1:], duration=round(1000 / fps), loop=0)
