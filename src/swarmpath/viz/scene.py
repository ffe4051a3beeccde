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
    ax.plot_surface(X, Y, Z, cmap=TERRAIN_CMAP, norm=terrain_norm(scenario), alpha=0.55, linewidth=0,
                    antialiased=False, rstride=1, cstride=1)


def terrain_norm(scenario: Scenario):
    """One colour scale for the ground in every view: the terrain's lowest to highest ENU z
    over the bounds (so that a colour bar reads the 3D surface and the top view alike)."""
    from matplotlib.colors import Normalize

    from swarmpath.terrain import surface_grid

    _, _, Z = surface_grid(scenario.terrain, scenario.bounds)
    lo, hi = float(Z.min()), float(Z.max())
    return Normalize(lo, hi if hi > lo else lo + 1.0)


def fit_z(ax, scenario: Scenario, paths=()) -> "tuple[float, float]":
    """Widen a 3D view's z limits, where needed, to hold the flight band, the starts and goals and
    every point of ``paths`` (a path on the band's bottom or top, or outside it, is drawn inside
    the frame); a widened side gets 2 % of head room. Returns the limits."""
    from swarmpath.viz.paths import z_extent

    z0, z1 = ax.get_zlim()
    lo, hi = z_extent(scenario, paths)
    if lo >= z0 and hi <= z1:
        return z0, z1
    pad = 0.02 * (max(hi, z1) - min(lo, z0))
    new = (z0 if lo >= z0 else lo - pad, z1 if hi <= z1 else hi + pad)
    ax.set_zlim(*new)
    return new


def draw_scene_3d(ax, scenario: Scenario, band: bool = True) -> None:
    """Terrain (if any), obstacles (grey) and no-fly zones (red), cylinders and polygon prisms from
    their floor (or the ground) to their ceiling (or the top of the view), radar shells (orange)."""
    b = scenario.bounds
    _, z_low, z_high = _terrain_drawing(scenario)
    draw_terrain_3d(ax, scenario)
    theta = np.linspace(0.0, 2.0 * np.pi, 32)
    spans = _spans_3d(scenario, scenario.cylinders, z_low, z_high)
    for c, span in zip(scenario.cylinders, spans):
        if span is None:
            continue
        T, Z = np.meshgrid(theta, np.array([span.bottom, span.top]))
        X = c.center[0] + c.radius * np.cos(T)
        Y = c.center[1] + c.radius * np.sin(T)
        color = OBSTACLE_COLOR if c.kind == "obstacle" else NO_FLY_COLOR
        ax.plot_surface(X, Y, Z, color=color, alpha=0.35 if c.kind == "obstacle" else 0.25, linewidth=0)
    draw_prisms_3d(ax, scenario, z_low, z_high)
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
    fit_z(ax, scenario)
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    ax.set_zlabel("z up (m)")


def _spans_3d(scenario: Scenario, volumes, z_low: float, z_high: float) -> list:
    """Where each volume is drawn in the 3D view (:func:`swarmpath.viz.volumes.drawn_spans`).

    Flat: obstacles from the ground (z = 0), no-fly zones without a floor from the band's
    bottom; a finite ceiling up to the band's top at most, an unbounded one to it. Over terrain:
    obstacles from the ground under them, zones from the lowest ground; a finite ceiling up to
    the band's top above the volume's ground at most (``altitude_reference = "ground"``), an
    unbounded one to the top of the view.
    """
    from swarmpath.viz.volumes import drawn_spans

    b = scenario.bounds
    if scenario.terrain is None:
        return drawn_spans(scenario, volumes, low=0.0, standing_zone=b.z[0], top=b.z[1])
    above = scenario.altitude_reference == "ground"

    def cap(v, g):
        return float(np.max(g)) + b.z[1] if above else b.z[1]

    return drawn_spans(scenario, volumes, low=z_low, standing_zone=z_low, top=z_high, cap=cap)


def _edge(color: str):
    """A volume's edge colour: its fill, darker."""
    from matplotlib.colors import to_rgb

    return tuple(0.55 * c for c in to_rgb(color))


def draw_prisms_3d(ax, scenario: Scenario, z_low: float, z_high: float) -> list:
    """The polygon volumes in a 3D view: per kind one ``Poly3DCollection`` of every prism's walls,
    roof and (when it floats) floor, in the cylinders' colours; returns the collections added
    (``gid`` ``"prisms-obstacle"`` / ``"prisms-no_fly_zone"``)."""
    from matplotlib.colors import to_rgba
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from swarmpath.viz.volumes import prism_faces

    prisms = scenario.prisms
    if not prisms:
        return []
    added = []
    spans = _spans_3d(scenario, prisms, z_low, z_high)
    for kind, color, alpha in (("obstacle", OBSTACLE_COLOR, 0.35), ("no_fly_zone", NO_FLY_COLOR, 0.25)):
        verts, codes = [], []
        for p, span in zip(prisms, spans):
            if p.kind == kind and span is not None:
                v, c = prism_faces(p, span)
                verts += v
                codes += c
        if not verts:
            continue
        col = Poly3DCollection(verts, facecolors=to_rgba(color, alpha), edgecolors=to_rgba(_edge(color), 0.3),
                               linewidths=0.2, shade=True)
        col.set_verts_and_codes(verts, codes)
        col.set_gid(f"prisms-{kind}")
        ax.add_collection3d(col)
        added.append(col)
    return added


def draw_prisms_top(ax, scenario: Scenario) -> list:
    """The polygon volumes in the top view: per kind one filled compound path of every footprint
    (holes left empty), and the outline of the footprints grown by D + C (dotted, as the
    cylinders' danger band). Returns the patches added (``gid`` ``"footprints-KIND"`` and
    ``"danger-band-KIND"``)."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    from swarmpath.viz.volumes import footprint_path

    prisms = scenario.prisms
    if not prisms:
        return []
    margin = scenario.drone.diameter + scenario.drone.safety_distance
    added = []
    for kind, color in (("obstacle", OBSTACLE_COLOR), ("no_fly_zone", NO_FLY_COLOR)):
        these = [p for p in prisms if p.kind == kind]
        if not these:
            continue
        fill = PathPatch(Path(*footprint_path(r for p in these for r in p.rings)), facecolor=color, alpha=0.5,
                         edgecolor=_edge(color), linewidth=0.3, gid=f"footprints-{kind}")
        band = PathPatch(Path(*footprint_path(_grown(these, margin))), fill=False, color=color, linestyle=":",
                         linewidth=0.8, gid=f"danger-band-{kind}")
        for patch in (fill, band):  # add_artist: the limits are set, and add_patch's bounds of
            ax.add_artist(patch)  # thousands of edges would cost more than the drawing
        added += [fill, band]
    return added


def _grown(prisms, margin: float) -> list:
    """The rings of the union of the footprints grown by ``margin`` (exteriors counter-clockwise,
    holes clockwise)."""
    import shapely

    from swarmpath.airspace.volumes import ring_area

    grown = shapely.union_all(shapely.buffer(np.array([p.shapely() for p in prisms], dtype=object), margin,
                                             quad_segs=4))
    out = []
    for poly in shapely.get_parts(grown):
        if poly.geom_type != "Polygon":
            continue
        for k, ring in enumerate((poly.exterior, *poly.interiors)):
            xy = shapely.get_coordinates(ring)[:-1]
            out.append(xy if (ring_area(xy) > 0) == (k == 0) else xy[::-1])
    return out


def draw_scene_top(ax, scenario: Scenario):
    """Top view: terrain contours (if any), cylinders and polygon footprints (holes empty) with
    their danger band (D + C), radar range, start and goal. Returns the terrain's filled
    contours (for a colour bar), or None without terrain."""
    b = scenario.bounds
    D, C = scenario.drone.diameter, scenario.drone.safety_distance
    ground = None
    if scenario.terrain is not None:
        from swarmpath.terrain import surface_grid

        X, Y, Z = surface_grid(scenario.terrain, b, max_nodes=120)
        ground = ax.contourf(X, Y, Z, levels=14, cmap=TERRAIN_CMAP, norm=terrain_norm(scenario), alpha=0.45)
        ax.contour(X, Y, Z, levels=14, colors="#6d5b45", linewidths=0.3, alpha=0.6)
    for c in scenario.cylinders:
        color = OBSTACLE_COLOR if c.kind == "obstacle" else NO_FLY_COLOR
        ax.add_patch(Circle(c.center, c.radius, color=color, alpha=0.5, linewidth=0))
        ax.add_patch(Circle(c.center, c.radius + D + C, fill=False, color=color, linestyle=":", linewidth=0.8))
    draw_prisms_top(ax, scenario)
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
    return ground


def scene_legend_handles(scenario: Scenario) -> list:
    """Proxy artists naming the scene's colours, for the kinds of object the scenario has."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = []
    if scenario.obstacles:
        shapes = {type(v).__name__ for v in scenario.obstacles}
        label = {frozenset({"Cylinder"}): "obstacle (cylinder)", frozenset({"Prism"}): "obstacle (polygon)"}.get(
            frozenset(shapes), "obstacle")
        handles.append(Patch(color=OBSTACLE_COLOR, alpha=0.5, linewidth=0, label=label))
    if scenario.no_fly_zones:
        handles.append(Patch(color=NO_FLY_COLOR, alpha=0.5, linewidth=0, label="no-fly zone"))
    if scenario.volumes:
        handles.append(Line2D([], [], color="#555555", linestyle=":", linewidth=0.8, label="danger band (D + C)"))
    if scenario.radars:
        handles.append(Patch(color=RADAR_COLOR, alpha=0.3, linewidth=0, label="radar, inside r_min"))
        handles.append(Line2D([], [], color=RADAR_COLOR, linestyle="--", label="radar range r_max"))
    if scenario.terrain is not None:
        handles.append(Patch(color="#8c6d46", alpha=0.55, linewidth=0, label="terrain"))
    handles.append(Line2D([], [], color="green", marker="o", linestyle="none", label="start"))
    handles.append(Line2D([], [], color="black", marker="*", markersize=10, linestyle="none", label="goal"))
    return handles


COLLISION_COLOR = "#ff1493"  # deep pink: apart from the no-fly zones' red and the radars' orange


def draw_bad_segments(ax3, ax2, scenario: Scenario, path, flags=None):
    """Highlight the segments of ``path`` that collide or leave the band (a wide pink line under
    the path, in the 3D view ``ax3`` and the top view ``ax2``, either may be None). ``flags``:
    :func:`swarmpath.viz.paths.bad_segments`, computed when not given. Returns the legend's proxy
    artist, or None when every segment is clear."""
    from matplotlib.lines import Line2D

    from swarmpath.viz.paths import bad_segments, segment_polylines

    flags = bad_segments(scenario, path) if flags is None else np.asarray(flags, dtype=bool)
    if not flags.any():
        return None
    pts = segment_polylines(path, flags)
    style = dict(color=COLLISION_COLOR, linewidth=6, alpha=0.55, solid_capstyle="round", gid="bad-segments")
    if ax3 is not None:
        ax3.plot(pts[:, 0], pts[:, 1], pts[:, 2], **style)
    if ax2 is not None:
        ax2.plot(pts[:, 0], pts[:, 1], zorder=1.9, **style)
    n = int(flags.sum())
    return Line2D([], [], color=COLLISION_COLOR, linewidth=6, alpha=0.55,
                  label=f"{'segment' if n == 1 else 'segments'} that collide{'s' if n == 1 else ''} or leave"
                        f"{'s' if n == 1 else ''} the band")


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
