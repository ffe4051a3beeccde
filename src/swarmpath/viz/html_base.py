"""What the HTML pages share: colours, meshes, the 3D scene's traces and layout, tables and
the page around them.

:mod:`swarmpath.viz.html` (plan, flight and campaign pages) and
:mod:`swarmpath.viz.html_dynamic` (the dynamic part of a campaign page) both build on this
module; neither imports the other's internals through it.

The scene's traces, in a fixed order (docs/report.md) so a page can be checked by counting
them: terrain, obstacles, no-fly zones, radar r_min shells, radar r_max shells, flight band,
start, goal, each only when the scenario has it. Obstacles and no-fly zones are one
``Mesh3d`` per kind, cylinders and polygon prisms together (walls, roofs, floors; hover names
each volume).
"""

from __future__ import annotations

import html
import math

import numpy as np
import plotly.graph_objects as go
import plotly.io as pio
from plotly.colors import qualitative

from swarmpath.report import PLOTLY_JS, PLOTLY_JS_FILE  # "external": plotly.js in this file beside the page
from swarmpath.scenario import Scenario

OBSTACLE_COLOR = "#7f8c8d"
NO_FLY_COLOR = "#e74c3c"
RADAR_COLOR = "#f39c12"
BAND_COLOR = "#3498db"
SPHERE_COLOR = "#8e44ad"
PATH_COLORS = qualitative.Plotly
PLOT_CONFIG = {"displaylogo": False, "responsive": True}
# plotly's toolbar (modebar) sits in the top 30 px of a plot, at the right; a figure's title goes
# below it (so that a long title, or a narrow column, puts no button over the title's text)
MODEBAR_PX = 30
TITLE_TOP = 64  # the top margin of a plot with a title: the toolbar's band, then the title


# --------------------------------------------------------------------------- meshes


def _cylinder_mesh(cylinders, bottoms, tops, n: int = 32):
    """Closed vertical cylinders as one triangle mesh: (x, y, z, i, j, k)."""
    K = len(cylinders)
    theta = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    cx = np.array([c.center[0] for c in cylinders], dtype=float)[:, None]
    cy = np.array([c.center[1] for c in cylinders], dtype=float)[:, None]
    r = np.array([c.radius for c in cylinders], dtype=float)[:, None]
    ring_x = cx + r * np.cos(theta)
    ring_y = cy + r * np.sin(theta)
    lo = np.broadcast_to(np.asarray(bottoms, dtype=float)[:, None], (K, n))
    hi = np.broadcast_to(np.asarray(tops, dtype=float)[:, None], (K, n))
    # per cylinder: n bottom-ring vertices, n top-ring vertices, bottom centre, top centre
    x = np.concatenate([ring_x, ring_x, cx, cx], axis=1)
    y = np.concatenate([ring_y, ring_y, cy, cy], axis=1)
    z = np.concatenate([lo, hi, lo[:, :1], hi[:, :1]], axis=1)
    a = np.arange(n)
    b = (a + 1) % n
    bc, tc = 2 * n, 2 * n + 1
    i = np.concatenate([a, b, np.full(n, bc), np.full(n, tc)])
    j = np.concatenate([b, n + b, b, n + a])
    k = np.concatenate([n + a, n + a, a, n + b])
    offset = (np.arange(K) * (2 * n + 2))[:, None]
    return (x.ravel(), y.ravel(), z.ravel(),
            (i + offset).ravel(), (j + offset).ravel(), (k + offset).ravel())


def _sphere_mesh(centers, radii, n_u: int = 20, n_v: int = 10, z_floor: "float | None" = None):
    """Spheres as one triangle mesh (UV grid): (x, y, z, i, j, k); z clipped at ``z_floor``."""
    centers = np.asarray(centers, dtype=float).reshape(-1, 3)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    S = centers.shape[0]
    u = np.linspace(0.0, 2.0 * np.pi, n_u, endpoint=False)
    v = np.linspace(0.0, np.pi, n_v + 1)
    U, V = np.meshgrid(u, v)  # (n_v + 1, n_u)
    unit = np.stack([np.cos(U) * np.sin(V), np.sin(U) * np.sin(V), np.cos(V)], axis=-1).reshape(-1, 3)
    pts = centers[:, None, :] + radii[:, None, None] * unit[None]  # (S, V, 3)
    if z_floor is not None:
        pts[..., 2] = np.maximum(pts[..., 2], z_floor)
    row, col = np.meshgrid(np.arange(n_v), np.arange(n_u), indexing="ij")
    p00 = (row * n_u + col).ravel()
    p01 = (row * n_u + (col + 1) % n_u).ravel()
    p10 = ((row + 1) * n_u + col).ravel()
    p11 = ((row + 1) * n_u + (col + 1) % n_u).ravel()
    i = np.concatenate([p00, p01])
    j = np.concatenate([p10, p10])
    k = np.concatenate([p01, p11])
    offset = (np.arange(S) * unit.shape[0])[:, None]
    return (pts[..., 0].ravel(), pts[..., 1].ravel(), pts[..., 2].ravel(),
            (i + offset).ravel(), (j + offset).ravel(), (k + offset).ravel())


def _mesh(mesh, name, color, opacity, hover, legendgroup=None, showlegend=True):
    x, y, z, i, j, k = mesh
    i, j, k = (np.asarray(a, dtype=np.int32) for a in (i, j, k))  # half the bytes of int64 in the page
    return go.Mesh3d(x=x, y=y, z=z, i=i, j=j, k=k, name=name, color=color, opacity=opacity,
                     flatshading=True, hoverinfo="text", hovertext=hover, showlegend=showlegend,
                     legendgroup=legendgroup or name, showscale=False)


def _plain_cylinder(c) -> bool:
    """A cylinder as the paper has them (no name, the default extent): hovered with its kind only."""
    default = math.isinf(c.floor) and (c.kind == "obstacle" or math.isinf(c.ceiling))
    return default and not (c.name or c.identifier or c.source)


def _volumes_trace(scenario: Scenario, volumes, name: str, color: str, opacity: float, plain: str,
                   low: float, top: float):
    """One kind of volume as one mesh: its cylinders (closed, 32-gon) then its prisms (walls, roof,
    and a floor when it floats), each from its floor to its ceiling cut to ``[low, top]``;
    without a floor an obstacle stands on the ground under it and a zone starts at ``low``.

    Hover: ``plain`` for the whole trace when every volume is a plain cylinder (the paper's
    scenarios), else per vertex the volume's name (:func:`swarmpath.viz.volumes.volume_hover`).
    ``None`` when nothing is inside the drawn space.
    """
    from swarmpath.airspace.volumes import Cylinder
    from swarmpath.viz.volumes import drawn_spans, prism_mesh, volume_hover

    spans = drawn_spans(scenario, volumes, low=low, standing_zone=low, top=top)
    drawn = [(v, s) for v, s in zip(volumes, spans) if s is not None]
    cylinders = [(v, s) for v, s in drawn if isinstance(v, Cylinder)]
    prisms = [(v, s) for v, s in drawn if not isinstance(v, Cylinder)]
    if not drawn:
        return None
    parts, hover = [], []
    if cylinders:
        mesh = _cylinder_mesh([v for v, _ in cylinders], [s.bottom for _, s in cylinders],
                              [s.top for _, s in cylinders])
        parts.append(mesh)
        per = len(mesh[0]) // len(cylinders)
        hover += [plain if _plain_cylinder(v) else volume_hover(scenario, v) for v, _ in cylinders for _ in range(per)]
    if prisms:
        *mesh, owner = prism_mesh([v for v, _ in prisms], [s for _, s in prisms])
        parts.append(mesh)
        texts = [volume_hover(scenario, v) for v, _ in prisms]
        hover += [texts[q] for q in owner.tolist()]
    if len(parts) == 1 and not prisms and all(_plain_cylinder(v) for v, _ in cylinders):
        return _mesh(parts[0], name, color, opacity, plain)
    offset = 0
    x, y, z, i, j, k = [], [], [], [], [], []
    for px, py, pz, pi, pj, pk in parts:
        x.append(px)
        y.append(py)
        z.append(pz)
        i.append(np.asarray(pi) + offset)
        j.append(np.asarray(pj) + offset)
        k.append(np.asarray(pk) + offset)
        offset += len(px)
    mesh = tuple(np.concatenate(a) for a in (x, y, z, i, j, k))
    return _mesh(mesh, name, color, opacity, hover)


def _z_top(scenario: Scenario) -> float:
    """Top of the drawn space: the band's upper edge with a little head room."""
    if scenario.terrain is not None:
        return _z_range(scenario)[1]
    return float(scenario.bounds.z[1]) * 1.1


def _z_range(scenario: Scenario) -> "tuple[float, float]":
    """ENU z from the bottom of the drawn space to its top (flat: 0 to 1.1 h_max)."""
    if scenario.terrain is None:
        return 0.0, _z_top(scenario)
    from swarmpath.terrain import surface_grid

    _, _, Z = surface_grid(scenario.terrain, scenario.bounds)
    top = float(Z.max()) + scenario.bounds.z[1] if scenario.altitude_reference == "ground" else scenario.bounds.z[1]
    low = float(Z.min())
    return low - 0.02 * (top - low), top + 0.05 * (top - low)


# --------------------------------------------------------------------------- scene


def scene_traces(scenario: Scenario) -> list:
    """The static scene's traces in the documented order (only the parts the scenario has)."""
    b = scenario.bounds
    top = _z_top(scenario)
    floor, _ = _z_range(scenario)
    terrain = scenario.terrain
    above = scenario.altitude_reference == "ground"
    traces = []
    grid = None
    if terrain is not None:
        from swarmpath.terrain import surface_grid

        grid = surface_grid(terrain, b)
        X, Y, Z = grid
        traces.append(go.Surface(
            x=X[0], y=Y[:, 0], z=Z, name="terrain", colorscale="Earth", showscale=False, opacity=0.95,
            showlegend=True, hovertemplate="ground at (%{x:.0f}, %{y:.0f}): z %{z:.1f} m<extra></extra>",
        ))

    low = floor if terrain is not None else 0.0
    if scenario.obstacles:
        trace = _volumes_trace(scenario, scenario.obstacles, "obstacles", OBSTACLE_COLOR, 1.0,
                               "obstacle (cylinder on the ground)", low, top)
        traces += [trace] if trace is not None else []
    if scenario.no_fly_zones:
        trace = _volumes_trace(scenario, scenario.no_fly_zones, "no-fly zones", NO_FLY_COLOR, 0.55,
                               "no-fly zone (all altitudes)", low, top)
        traces += [trace] if trace is not None else []
    if scenario.radars:
        centers = [scenario.enu(r.center).tolist() for r in scenario.radars]
        z_floor = floor if terrain is not None else 0.0
        traces.append(_mesh(_sphere_mesh(centers, [r.r_min for r in scenario.radars], 28, 14, z_floor),
                            "radar r_min", RADAR_COLOR, 0.35, "radar: inside r_min, P_r = 1"))
        traces.append(_mesh(_sphere_mesh(centers, [r.r_max for r in scenario.radars], 28, 14, z_floor),
                            "radar r_max", RADAR_COLOR, 0.1, "radar: inside r_max, P_r = (r_min/d)^4"))
    x0, x1 = b.x
    y0, y1 = b.y
    zl, zh = b.z
    if grid is not None and above:  # the band follows the ground: its upper surface
        X, Y, Z = grid
        traces.append(go.Surface(
            x=X[0], y=Y[:, 0], z=Z + zh, name="flight band", colorscale=[[0, BAND_COLOR], [1, BAND_COLOR]],
            showscale=False, opacity=0.12, showlegend=True,
            hovertemplate=f"top of the flight band: {zh:g} m above the ground<extra></extra>",
        ))
    else:
        traces.append(go.Mesh3d(
            x=[x0, x1, x1, x0] * 2, y=[y0, y0, y1, y1] * 2, z=[zl] * 4 + [zh] * 4,
            i=[0, 0, 4, 4], j=[1, 2, 5, 6], k=[2, 3, 6, 7], name="flight band", color=BAND_COLOR, opacity=0.08,
            hoverinfo="text", hovertext=f"flight band: z in [{zl:g}, {zh:g}] m", showlegend=True, showscale=False,
        ))
    starts = np.array([scenario.enu(m.start) for m in scenario.missions], dtype=float)
    goals = np.array([scenario.enu(m.goal) for m in scenario.missions], dtype=float)
    idx = [str(i) for i in range(len(scenario.missions))]
    traces.append(go.Scatter3d(
        x=starts[:, 0], y=starts[:, 1], z=starts[:, 2], mode="markers", name="start",
        marker=dict(size=6, color="green", symbol="circle"), text=idx,
        hovertemplate="start of mission %{text}<br>(%{x:.1f}, %{y:.1f}, %{z:.1f}) m<extra></extra>",
    ))
    traces.append(go.Scatter3d(
        x=goals[:, 0], y=goals[:, 1], z=goals[:, 2], mode="markers", name="goal",
        marker=dict(size=6, color="black", symbol="diamond"), text=idx,
        hovertemplate="goal of mission %{text}<br>(%{x:.1f}, %{y:.1f}, %{z:.1f}) m<extra></extra>",
    ))
    return traces


def scene_z_range(scenario: Scenario, paths=()) -> "tuple[float, float]":
    """The scene's z axis: the drawn space (:func:`_z_range`), widened where needed to hold the
    flight band and every point of ``paths`` (a path on the band's bottom or top, or outside it,
    is drawn inside the box), a widened side with 2 % of head room."""
    from swarmpath.viz.paths import z_extent

    z0, z1 = _z_range(scenario)
    lo, hi = z_extent(scenario, paths)
    if lo >= z0 and hi <= z1:
        return z0, z1
    pad = 0.02 * (max(hi, z1) - min(lo, z0))
    return (z0 if lo >= z0 else lo - pad), (z1 if hi <= z1 else hi + pad)


def scene_layout(scenario: Scenario, title: str = "", height: int = 640, paths=()) -> dict:
    """A 3D scene's layout: the bounds and the z range (holding ``paths``), the aspect ratio, the
    legend at the top left, and the camera's eye chosen so that ``paths`` (arrays of points, e.g.
    the plan's waypoints or a drone's flown trajectory) are not hidden behind the volumes or the
    ground (:func:`swarmpath.viz.camera.choose_eye`)."""
    from swarmpath.viz.camera import choose_eye

    b = scenario.bounds
    dx, dy = b.x[1] - b.x[0], b.y[1] - b.y[0]
    top = _z_top(scenario)
    big = max(dx, dy)
    zr = scene_z_range(scenario, paths)
    aspect = (dx / big, dy / big, max(0.35, top / big))
    low = _z_range(scenario)[0] if scenario.terrain is not None else 0.0
    eye = choose_eye(scenario, paths, (tuple(b.x), tuple(b.y), zr), aspect, low, top)
    return dict(
        title=title, height=height, margin=dict(l=0, r=0, t=40 if title else 10, b=0),
        legend=dict(itemsizing="constant", x=0.0, y=1.0, bgcolor="rgba(255,255,255,0.7)"),
        scene=dict(
            xaxis=dict(title="x east (m)", range=list(b.x)),
            yaxis=dict(title="y north (m)", range=list(b.y)),
            zaxis=dict(title="z up (m)", range=list(zr)),
            aspectmode="manual",
            aspectratio=dict(x=aspect[0], y=aspect[1], z=aspect[2]),
            camera=dict(eye=eye),
        ),
    )


# --------------------------------------------------------------------------- page


def _fmt(v, digits: int = 3) -> str:
    if v is None:
        return ""
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.{digits}f}" if np.isfinite(v) else str(float(v))
    return str(v)


def table_html(header, rows, digits: int = 3, cls: str = "") -> str:
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(_fmt(c, digits))}</td>" for c in r) + "</tr>" for r in rows
    )
    return f'<table class="{cls}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def markdown_tables_html(text: str) -> str:
    """Markdown as written by the campaign (pipe tables, headings, text) to HTML; tables kept as tables."""
    out = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        if line.startswith("|"):
            block = []
            while i < len(lines) and lines[i].strip().startswith("|"):
                block.append(lines[i].strip())
                i += 1
            cells = [[c.strip() for c in row.strip("|").split("|")] for row in block]
            cells = [r for r in cells if not all(set(c) <= set(":- ") and c for c in r)]  # drop |---| rows
            if cells:
                out.append(table_html(cells[0], cells[1:]))
            continue
        if line.startswith("#"):
            level = min(6, len(line) - len(line.lstrip("#")) + 2)
            out.append(f"<h{level}>{html.escape(line.lstrip('#').strip())}</h{level}>")
        elif line:
            out.append(f"<p>{html.escape(line)}</p>")
        i += 1
    return "\n".join(out)


_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 1.2em 2em; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.25em; margin-top: 1.6em; border-bottom: 1px solid #ddd; }
table { border-collapse: collapse; margin: 0.6em 0 1.2em; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: right; }
th { background: #f4f4f4; } td:first-child, th:first-child { text-align: left; }
.meta { color: #555; font-size: 0.9em; } .plot { width: 100%; }
/* fixed grid columns: plotly sizes a plot when its script runs, before the next column exists */
.row { display: grid; grid-template-columns: 1fr 1fr; gap: 1em; }
@media (max-width: 1000px) { .row { grid-template-columns: 1fr; } }
.row > div { min-width: 0; }
details.settings { margin: 0.3em 0 0.8em; } details.settings summary { cursor: pointer; }
details.settings pre { font-size: 0.95em; }
abbr[title] { cursor: help; }
"""


# plotly.js rejects the promise of an animation that Pause or the slider interrupts, with no
# reason and nobody listening; that is how Pause works, not an error, so it is not reported.
_QUIET_INTERRUPT = (
    "window.addEventListener('unhandledrejection', function (e) {"
    " if (e.reason === undefined) { e.preventDefault(); } });"
)


def place_title(fig: go.Figure) -> go.Figure:
    """The figure's title (if any) under the toolbar's band, its top margin large enough for
    both; the axes of a 2D figure grow their margins to hold their tick labels and titles."""
    if fig.layout.title.text:
        t = fig.layout.margin.t or 0
        grow = max(0, TITLE_TOP - t)  # a fixed height grows as much: the plot keeps its size
        fig.update_layout(title=dict(yref="container", y=1.0, yanchor="top", pad=dict(t=MODEBAR_PX)),
                          margin=dict(t=t + grow))
        if fig.layout.height:
            fig.update_layout(height=fig.layout.height + grow)
    if not fig.layout.scene.xaxis.range:  # not a 3D scene
        fig.update_xaxes(automargin=True)
        fig.update_yaxes(automargin=True)
    return fig


def figure_div(fig: go.Figure, div_id: str) -> str:
    place_title(fig)
    return pio.to_html(fig, full_html=False, include_plotlyjs=False, div_id=div_id, config=PLOT_CONFIG,
                       auto_play=False, default_width="100%")




def plotly_js_source() -> str:
    """plotly.js as the installed plotly ships it (minified, about 4.7 MB)."""
    from plotly.offline import get_plotlyjs

    return get_plotlyjs()


def render_page(title: str, body: str, plotly_js: str = "inline") -> str:
    """A complete HTML document. ``plotly_js="inline"`` (the default): plotly.js embedded once, the
    page is one file that needs no network; ``"external"``: a relative ``<script src>`` to
    :data:`PLOTLY_JS_FILE` in the page's folder (:func:`swarmpath.report.write_report` writes it
    there), still offline, and a few hundred kB a page instead of 5 MB."""
    if plotly_js not in PLOTLY_JS:
        raise ValueError(f"plotly_js must be one of {', '.join(PLOTLY_JS)}, got {plotly_js!r}")
    if plotly_js == "inline":
        script = f"<script type=\"text/javascript\">{plotly_js_source()}</script>"
    else:
        script = f"<script type=\"text/javascript\" src=\"{PLOTLY_JS_FILE}\" charset=\"utf-8\"></script>"
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        f"<title>{html.escape(title)}</title>\n<style>{_CSS}</style>\n"
        "<script type=\"text/javascript\">window.PlotlyConfig = {MathJaxConfig: 'local'};\n"
        f"{_QUIET_INTERRUPT}</script>\n"
        f"{script}\n</head>\n<body>\n"
        f"<h1>{html.escape(title)}</h1>\n{body}\n</body>\n</html>\n"
    )


def settings_block(summary: str, inner_html: str, open_: bool = False) -> str:
    """A collapsible block (``<details>``) of settings under the page's header line."""
    return (f'<details class="meta settings"{" open" if open_ else ""}><summary>{html.escape(summary)}</summary>'
            f"{inner_html}</details>")


def _version() -> str:
    from swarmpath import __version__

    return __version__



# --------------------------------------------------------------------------- campaign


def campaign_groups(rows) -> dict:
    """Rows (any status) by scenario, then by label: the algorithm, or the algorithm and the first
    6 characters of the settings hash when it ran with several settings on that scenario."""
    hashes: dict = {}
    for r in rows:
        hashes.setdefault((r["scenario"], r["algorithm"]), set()).add(r["settings_hash"])
    groups: dict = {}
    for r in rows:
        label = r["algorithm"]
        if len(hashes[(r["scenario"], r["algorithm"])]) > 1:
            label = f"{r['algorithm']} ({str(r['settings_hash'])[:6]})"
        groups.setdefault(r["scenario"], {}).setdefault(label, []).append(r)
    return groups
