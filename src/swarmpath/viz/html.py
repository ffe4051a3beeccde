"""Interactive plotly figures and self-contained HTML pages (plan, flight, campaign).

Every page is one HTML file with plotly.js embedded once in its ``<head>``: it opens from
disk with no server and no network. The 3D scene is built from the same objects as the
matplotlib figures: cylinders and no-fly zones as solid meshes, radar ``r_min`` / ``r_max``
shells, the flight band as two translucent planes at ``h_min`` and ``h_max``, start and
goal markers, and each path as a line with its waypoints. Hovering a waypoint shows its
coordinates and the cost of the segment that ends there (from
:meth:`swarmpath.cost.PathCost.segment_terms`).

The trace order of a scene is fixed (documented in docs/report.md) so a page can be
checked by counting traces: terrain, obstacles, no-fly zones, radar r_min shells, radar
r_max shells, flight band, start, goal — each only when the scenario has it — then the
paths. Over terrain the ground is a decimated surface, obstacles stand on it and, with
``altitude_reference = "ground"``, the flight band is drawn as its upper surface above
the ground; the pages add an altitude profile (ground, flight altitude, band) along the
path.
"""

from __future__ import annotations

import html
import json

import numpy as np
import plotly.graph_objects as go
import plotly.io as pio
from plotly.colors import qualitative

from swarmpath.cost import PathCost
from swarmpath.scenario import Scenario

__all__ = [
    "scene_traces",
    "path_trace",
    "scene_layout",
    "scene_figure",
    "curve_figure",
    "profile_figure",
    "plan_page",
    "campaign_page",
    "flight_page",
    "render_page",
    "markdown_tables_html",
]

OBSTACLE_COLOR = "#7f8c8d"
NO_FLY_COLOR = "#e74c3c"
RADAR_COLOR = "#f39c12"
BAND_COLOR = "#3498db"
SPHERE_COLOR = "#8e44ad"
PATH_COLORS = qualitative.Plotly
PLOT_CONFIG = {"displaylogo": False, "responsive": True}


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

    def ground(c):
        return float(scenario.ground(c.center[0], c.center[1])) if terrain is not None else 0.0

    if scenario.obstacles:
        obs = scenario.obstacles
        bottoms = [ground(c) for c in obs]
        tops = [min(c.height + (g if above else 0.0), top) for c, g in zip(obs, bottoms)]
        traces.append(_mesh(_cylinder_mesh(obs, bottoms, tops), "obstacles", OBSTACLE_COLOR, 1.0,
                            "obstacle (cylinder on the ground)"))
    if scenario.no_fly_zones:
        nfz = scenario.no_fly_zones
        traces.append(_mesh(_cylinder_mesh(nfz, [floor if terrain is not None else 0.0] * len(nfz),
                                           [top] * len(nfz)), "no-fly zones",
                            NO_FLY_COLOR, 0.55, "no-fly zone (all altitudes)"))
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


def segment_hover(scenario: Scenario, path: np.ndarray) -> list[str]:
    """Hover text per waypoint: the segment that ends there, its length, threat and weighted cost."""
    path = np.asarray(path, dtype=float)
    cost = PathCost(scenario, waypoints=max(1, path.shape[0] - 2))
    seg = cost.segment_terms(cost.from_enu(path))
    w = cost.weights
    texts = ["start of the path"]
    for j in range(path.shape[0] - 1):
        weighted = w[0] * seg.length[j] + w[1] * seg.threat[j]
        flag = "" if seg.feasible[j] else "<br><b>segment collides or leaves the band</b>"
        texts.append(
            f"segment {j}-{j + 1}: length {seg.length[j]:.1f} m, threat {seg.threat[j]:.3f}"
            f"<br>w1·length + w2·threat = {weighted:.2f}{flag}"
        )
    return texts


def path_trace(scenario: Scenario, path, name: str, color: str, dash: "str | None" = None,
               visible=True, legendgroup: "str | None" = None, width: float = 5) -> go.Scatter3d:
    """A path as a line with waypoint markers; hover: coordinates and the segment's cost."""
    path = np.asarray(path, dtype=float)
    return go.Scatter3d(
        x=path[:, 0], y=path[:, 1], z=path[:, 2], mode="lines+markers", name=name,
        line=dict(color=color, width=width, dash=dash), marker=dict(size=3.5, color=color),
        customdata=np.arange(path.shape[0]), text=segment_hover(scenario, path), visible=visible,
        legendgroup=legendgroup or name,
        hovertemplate=(f"<b>{html.escape(name)}</b> waypoint %{{customdata}}<br>"
                       "(%{x:.1f}, %{y:.1f}, %{z:.1f}) m<br>%{text}<extra></extra>"),
    )


def scene_layout(scenario: Scenario, title: str = "", height: int = 640) -> dict:
    b = scenario.bounds
    dx, dy = b.x[1] - b.x[0], b.y[1] - b.y[0]
    top = _z_top(scenario)
    big = max(dx, dy)
    return dict(
        title=title, height=height, margin=dict(l=0, r=0, t=40 if title else 10, b=0),
        legend=dict(itemsizing="constant", x=0.0, y=1.0, bgcolor="rgba(255,255,255,0.7)"),
        scene=dict(
            xaxis=dict(title="x east (m)", range=list(b.x)),
            yaxis=dict(title="y north (m)", range=list(b.y)),
            zaxis=dict(title="z up (m)", range=list(_z_range(scenario))),
            aspectmode="manual",
            aspectratio=dict(x=dx / big, y=dy / big, z=max(0.35, top / big)),
            camera=dict(eye=dict(x=-1.0, y=-1.2, z=0.75)),
        ),
    )


def scene_figure(scenario: Scenario, paths=(), title: str = "") -> go.Figure:
    """Scene plus ``paths``: an iterable of ``(name, (M, 3) array)``."""
    fig = go.Figure(scene_traces(scenario))
    for i, (name, path) in enumerate(paths):
        fig.add_trace(path_trace(scenario, path, name, PATH_COLORS[i % len(PATH_COLORS)]))
    fig.update_layout(**scene_layout(scenario, title))
    return fig


def profile_figure(scenario: Scenario, paths, title: str = "altitude profile") -> go.Figure:
    """Ground, flight band and each path's altitude along its horizontal distance (terrain)."""
    from swarmpath.terrain import altitude_profile

    fig = go.Figure()
    for i, (name, path) in enumerate(paths):
        p = altitude_profile(scenario, path)
        d = p["distance"]
        if i == 0:  # the ground and band under the first path
            fig.add_trace(go.Scatter(x=d, y=p["band_low"], mode="lines", line=dict(width=0), showlegend=False,
                                     hoverinfo="skip"))
            fig.add_trace(go.Scatter(x=d, y=p["band_high"], mode="lines", line=dict(width=0), fill="tonexty",
                                     fillcolor="rgba(44,160,44,0.15)", name="flight band", hoverinfo="skip"))
            fig.add_trace(go.Scatter(x=d, y=p["ground"], mode="lines", line=dict(color="#8c6d46"), fill="tozeroy",
                                     fillcolor="rgba(140,109,70,0.45)", name=f"ground under {name}",
                                     hovertemplate="%{x:.0f} m: ground %{y:.1f} m<extra></extra>"))
        fig.add_trace(go.Scatter(x=d, y=p["altitude"], mode="lines", name=name,
                                 line=dict(color=PATH_COLORS[i % len(PATH_COLORS)], width=2),
                                 hovertemplate="%{x:.0f} m: z %{y:.1f} m<extra></extra>"))
    profiles = [altitude_profile(scenario, p) for _, p in paths]
    low = min((float(min(q["ground"].min(), q["altitude"].min())) for q in profiles), default=0.0)
    high = max((float(max(q["band_high"].max(), q["altitude"].max())) for q in profiles), default=1.0)
    fig.update_layout(title=title, height=360, margin=dict(l=60, r=10, t=40, b=40),
                      xaxis_title="horizontal distance along the path (m)", yaxis_title="z up (m)",
                      yaxis_range=[low - 0.05 * (high - low) - 1.0, high + 0.05 * (high - low) + 1.0])
    return fig


def curve_figure(curves, title: str = "convergence", band=None) -> go.Figure:
    """Best-so-far cost against iteration: ``curves`` is an iterable of ``(name, 1-D array)``.

    ``band``, if given, maps a name to ``(low, high)`` arrays drawn as a shaded range.
    """
    fig = go.Figure()
    values = []
    for i, (name, y) in enumerate(curves):
        y = np.asarray(y, dtype=float)
        color = PATH_COLORS[i % len(PATH_COLORS)]
        if band and name in band:
            lo, hi = band[name]
            fig.add_trace(go.Scatter(
                x=np.concatenate([np.arange(lo.size), np.arange(hi.size)[::-1]]),
                y=np.concatenate([lo, hi[::-1]]), fill="toself", fillcolor=color, opacity=0.15,
                line=dict(width=0), hoverinfo="skip", showlegend=False, legendgroup=name, name=f"{name} range",
            ))
        fig.add_trace(go.Scatter(x=np.arange(y.size), y=y, mode="lines", name=name, legendgroup=name,
                                 line=dict(color=color),
                                 hovertemplate=f"{html.escape(name)}: iteration %{{x}}, cost %{{y:.4g}}<extra></extra>"))
        values.append(y)
    log = False
    if values:
        allv = np.concatenate(values)
        log = bool(allv.size and allv.min() > 0 and allv.max() / allv.min() > 20)
    fig.update_layout(title=title, height=380, margin=dict(l=60, r=10, t=40, b=40),
                      xaxis_title="iteration", yaxis_title="best cost so far",
                      yaxis_type="log" if log else "linear")
    return fig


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
"""


# plotly.js rejects the promise of an animation that Pause or the slider interrupts, with no
# reason and nobody listening; that is how Pause works, not an error, so it is not reported.
_QUIET_INTERRUPT = (
    "window.addEventListener('unhandledrejection', function (e) {"
    " if (e.reason === undefined) { e.preventDefault(); } });"
)


def figure_div(fig: go.Figure, div_id: str) -> str:
    return pio.to_html(fig, full_html=False, include_plotlyjs=False, div_id=div_id, config=PLOT_CONFIG,
                       auto_play=False, default_width="100%")


def render_page(title: str, body: str) -> str:
    """A complete HTML document with plotly.js embedded once (no network needed)."""
    from plotly.offline import get_plotlyjs

    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        f"<title>{html.escape(title)}</title>\n<style>{_CSS}</style>\n"
        "<script type=\"text/javascript\">window.PlotlyConfig = {MathJaxConfig: 'local'};\n"
        f"{_QUIET_INTERRUPT}</script>\n"
        f"<script type=\"text/javascript\">{get_plotlyjs()}</script>\n</head>\n<body>\n"
        f"<h1>{html.escape(title)}</h1>\n{body}\n</body>\n</html>\n"
    )


def _version() -> str:
    from swarmpath import __version__

    return __version__


# --------------------------------------------------------------------------- plan page


def plan_page(result) -> str:
    """The page of one :class:`~swarmpath.planner.PlanResult`: scene, convergence, cost, waypoints."""
    s = result.scenario
    c = result.cost
    name = result.algorithm
    scene = scene_figure(s, [(name, result.waypoints)], title=f"{s.name}: {name}, seed {result.seed}")
    curve = curve_figure([(name, result.curve)])
    cost_rows = [
        ["total F", c.total], ["length F1 (m)", c.length], ["threat F2", c.threat],
        ["altitude F3 (m)", c.altitude], ["smoothness F4 (rad)", c.smoothness],
        ["feasible", c.feasible], ["violation (m)", c.violation], ["min clearance (m)", c.min_clearance],
        *([["lowest height above ground (m)", c.min_ground_clearance]] if c.min_ground_clearance is not None else []),
        ["evaluations", result.evaluations], ["seconds", result.seconds],
    ]
    seg_cost = PathCost(s, waypoints=max(1, result.waypoints.shape[0] - 2))
    seg = seg_cost.segment_terms(seg_cost.from_enu(result.waypoints))
    wp_rows = []
    for i, p in enumerate(result.waypoints):
        j = i - 1
        wp_rows.append([i, p[0], p[1], p[2],
                        seg.length[j] if j >= 0 else None, seg.threat[j] if j >= 0 else None])
    params = ", ".join(f"{k} = {v}" for k, v in result.params.items())
    body = "\n".join([
        f'<p class="meta">scenario <b>{html.escape(s.name)}</b> (mission {result.mission}) · algorithm '
        f'<b>{html.escape(name)}</b> · seed {result.seed} · {html.escape(params)} · swarmpath '
        f'{html.escape(result.version or _version())}</p>',
        figure_div(scene, "plan-3d"),
        *([figure_div(profile_figure(s, [(name, result.waypoints)]), "profile")] if s.terrain is not None else []),
        '<div class="row"><div>', figure_div(curve, "convergence"), "</div><div>",
        "<h2>Cost</h2>", table_html(["term", "value"], cost_rows),
        "</div></div>",
        "<h2>Waypoints</h2>",
        table_html(["#", "x (m)", "y (m)", "z (m)", "segment length (m)", "segment threat"], wp_rows, digits=2),
    ])
    return render_page(f"swarmpath plan: {s.name}, {name}", body)


# --------------------------------------------------------------------------- campaign page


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


def summary_rows(runs) -> list:
    """One summary line for a group of runs: N, failed, best/mean/std/worst cost, feasible k/N, mean length.

    ``std`` is the sample standard deviation (n - 1 in the denominator); NaN for one run.
    """
    ok = [r for r in runs if r["status"] == "ok"]
    failed = len(runs) - len(ok)
    if not ok:
        return [len(runs), failed, None, None, None, None, "0/0", None]
    cost = np.array([r["cost_total"] for r in ok], dtype=float)
    length = np.array([r["path_length"] for r in ok], dtype=float)
    k = sum(bool(r["feasible"]) for r in ok)
    std = float(np.std(cost, ddof=1)) if cost.size > 1 else float("nan")
    return [len(runs), failed, float(cost.min()), float(cost.mean()), std, float(cost.max()),
            f"{k}/{len(ok)}", float(length.mean())]


def stats_rows(by_label: dict, alpha: float = 0.05) -> list:
    """Each algorithm's final costs against a reference's: two-sided Mann-Whitney U test.

    The reference is IPSOBOA when it ran, else the label with the lowest median cost. A row:
    label, finished runs, median cost, p-value (exact for small samples without ties,
    scipy's default) and the verdict at ``alpha`` (better / worse by the medians, or no
    significant difference).
    """
    from scipy.stats import mannwhitneyu

    costs = {label: np.array([r["cost_total"] for r in runs if r["status"] == "ok"], dtype=float)
             for label, runs in sorted(by_label.items())}
    costs = {k: v for k, v in costs.items() if v.size}
    if not costs:
        return []
    reference = "ipsoboa" if "ipsoboa" in costs else min(costs, key=lambda k: float(np.median(costs[k])))
    ref = costs[reference]
    rows = []
    for label, c in costs.items():
        if label == reference:
            rows.append([label, c.size, float(np.median(c)), None, "reference"])
            continue
        p = float(mannwhitneyu(c, ref, alternative="two-sided").pvalue)
        if p < alpha:
            verdict = "better" if np.median(c) < np.median(ref) else "worse"
        else:
            verdict = "no significant difference"
        rows.append([label, c.size, float(np.median(c)), p, verdict])
    return rows


STATS_HEADER = ["algorithm", "finished runs", "median cost", "p (Mann-Whitney U vs reference)",
                "at 0.05"]

SUMMARY_HEADER = ["algorithm", "runs", "failed", "best cost", "mean cost", "std cost", "worst cost",
                  "feasible k/N", "mean path length (m)"]


def campaign_page(campaign) -> str:
    """The page of a campaign results folder: its static and dynamic runs, and those of its
    subfolders with their own database, one section each (static first).

    Static, per scenario: a scene with each algorithm's best path, the convergence curves
    (median and range over runs), box plots of the final cost and the summary table computed
    from the rows; then the folder's own summary.md / stats.md. Dynamic: see
    :func:`swarmpath.viz.html_dynamic.dynamic_sections`.
    """
    campaigns = campaign.all()
    meta = []
    for c in campaigns:
        where = _relative(c, campaign)
        kinds = [f"{len(rows)} {kind} runs" for kind, rows in (("static", c.rows), ("dynamic", c.dynamic_rows))
                 if rows]
        meta.append(f"{' and '.join(kinds) or 'no runs'} from <code>{html.escape(where)}</code>")
    parts = [f'<p class="meta">{" · ".join(meta)} · swarmpath {html.escape(_version())}</p>']
    index = {"static": 0, "dynamic": 0}  # figure ids count on across sections
    for c in campaigns:
        prefix = "" if c is campaign else f"{c.folder.name}/ · "
        if c.rows:
            parts += _static_sections(c, prefix, index)
        if c.dynamic_rows:
            from swarmpath.viz.html_dynamic import dynamic_sections

            parts += dynamic_sections(c, prefix, index)
    return render_page(f"swarmpath campaign: {campaign.folder.name or campaign.folder.resolve().name}",
                       "\n".join(parts))


def _relative(c, top) -> str:
    if c.db is None:
        return str(c.folder)
    return c.db.name if c is top else f"{c.folder.name}/{c.db.name}"


def _static_sections(campaign, prefix: str, index: dict) -> list[str]:
    groups = campaign_groups(campaign.rows)
    parts = []
    for scen_name, by_label in sorted(groups.items()):
        si = index["static"]
        index["static"] += 1
        scenario = campaign.scenarios[scen_name]
        best_paths, curves, band = [], [], {}
        box = go.Figure()
        table = []
        for li, (label, runs) in enumerate(sorted(by_label.items())):
            table.append([label] + summary_rows(runs))
            ok = [r for r in runs if r["status"] == "ok"]
            if not ok:
                continue
            best = min(ok, key=lambda r: r["cost_total"])
            best_paths.append((f"{label} (run {best['run']})", best["waypoints"]))
            n = min(r["curve"].size for r in ok)
            if n:
                C = np.stack([r["curve"][:n] for r in ok])
                curves.append((label, np.median(C, axis=0)))
                band[label] = (C.min(axis=0), C.max(axis=0))
            costs = [r["cost_total"] for r in ok]
            box.add_trace(go.Box(y=costs, name=label, boxpoints="all", jitter=0.4, pointpos=0,
                                 marker_color=PATH_COLORS[li % len(PATH_COLORS)],
                                 text=[f"run {r['run']}" for r in ok],
                                 hovertemplate="%{text}: cost %{y:.4g}<extra></extra>"))
        allc = [r["cost_total"] for rs in by_label.values() for r in rs if r["status"] == "ok"]
        log = bool(allc and min(allc) > 0 and max(allc) / min(allc) > 20)
        box.update_layout(title="final cost per run", height=380, margin=dict(l=60, r=10, t=40, b=40),
                          yaxis_title="cost", yaxis_type="log" if log else "linear", showlegend=False)
        scene = scene_figure(scenario, best_paths, title=f"{scen_name}: best path of each algorithm")
        curve = curve_figure(curves, title="convergence (median over runs, shaded: min to max)", band=band)
        parts += [
            f'<h2 id="scenario-{si}">{html.escape(prefix + scen_name)}</h2>',
            f'<p class="meta">{html.escape(scenario.description)}</p>',
            figure_div(scene, f"campaign-3d-{si}"),
            *([figure_div(profile_figure(scenario, best_paths, title="altitude profile of each best path"),
                          f"profile-{si}")] if scenario.terrain is not None and best_paths else []),
            '<div class="row"><div>', figure_div(curve, f"convergence-{si}"), "</div><div>",
            figure_div(box, f"box-{si}"), "</div></div>",
            "<h3>Summary</h3>", table_html(SUMMARY_HEADER, table),
            "<h3>Statistics: final cost against the reference</h3>",
            table_html(STATS_HEADER, stats_rows(by_label), digits=4),
        ]
    if campaign.summary_md:
        parts += [f"<h2>{html.escape(prefix)}summary.md</h2>", markdown_tables_html(campaign.summary_md)]
    if campaign.stats_md:
        parts += [f"<h2>{html.escape(prefix)}stats.md</h2>", markdown_tables_html(campaign.stats_md)]
    return parts


# --------------------------------------------------------------------------- flight page


def _sample_times(t_end: float, dt: float, max_frames: int) -> np.ndarray:
    """Frame times: a whole number of control periods apart (so frames fall on samples), at most
    ``max_frames`` of them, the last one at or just after ``t_end``."""
    stride = max(1, int(np.ceil(t_end / dt / max(1, max_frames - 1))))
    n = int(np.ceil(t_end / (stride * dt) - 1e-9)) + 1
    return np.round(np.arange(n) * stride * dt, 9)


def _position_at(t_grid: np.ndarray, xyz: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Linear interpolation of a track at ``times``; held at its last point afterwards."""
    return np.stack([np.interp(times, t_grid, xyz[:, a]) for a in range(3)], axis=-1)


def _flight_arrays(flight: dict) -> dict:
    """A flight as read (``swarmpath.flight/1`` layout) with its scenario parsed and its tracks as arrays."""
    from swarmpath.scenario import Scenario, parse_scenario

    out = dict(flight)
    if not isinstance(flight.get("scenario"), Scenario):
        out["scenario_name"] = flight.get("scenario")
        out["scenario"] = parse_scenario(flight["scenario_definition"], source="flight: scenario_definition")
    out["drones"] = []
    for d in flight["drones"]:
        tr = {k: np.asarray(v, dtype=float) for k, v in d["trajectory"].items()}
        out["drones"].append(dict(d, trajectory=tr, global_path=np.asarray(d["global_path"], dtype=float)))
    out["moving_obstacles"] = [dict(m, t=np.asarray(m["t"], dtype=float), xyz=np.asarray(m["xyz"], dtype=float))
                               for m in flight["moving_obstacles"]]
    return out


def flight_figure(flight: dict, max_frames: int = 120) -> go.Figure:
    """Scene, global paths (dashed) and flown paths, then the animated drones and spheres.

    ``flight`` is in the ``swarmpath.flight/1`` layout (as :func:`swarmpath.dynamic.io.load_flight`
    returns it). Trace order: the scene (see :func:`scene_traces`), per drone its global path
    then its flown path, one trace of collision points if a drone collided (where its
    trajectory ends), then one trace of drone markers and, if any, one mesh of moving
    spheres; the animation frames update those last two traces.
    """
    flight = _flight_arrays(flight)
    s = flight["scenario"]
    drones = flight["drones"]
    fig = go.Figure(scene_traces(s))
    for i, d in enumerate(drones):
        color = PATH_COLORS[i % len(PATH_COLORS)]
        group = f"drone {i}"
        fig.add_trace(path_trace(s, d["global_path"], f"drone {i} global path", color, dash="dash",
                                 legendgroup=group, width=3))
        xyz = d["trajectory"]["xyz"]
        t = d["trajectory"]["t"]
        fig.add_trace(go.Scatter3d(
            x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], mode="lines", name=f"drone {i} flown ({d['status']})",
            line=dict(color=color, width=6), legendgroup=group, customdata=t,
            hovertemplate=(f"drone {i} at t = %{{customdata:.1f}} s<br>(%{{x:.1f}}, %{{y:.1f}}, %{{z:.1f}}) m"
                           "<extra></extra>"),
        ))
    hits = [(i, d) for i, d in enumerate(drones) if d.get("collision")]
    if hits:
        where = np.array([d["trajectory"]["xyz"][-1] for _, d in hits])
        fig.add_trace(go.Scatter3d(
            x=where[:, 0], y=where[:, 1], z=where[:, 2], mode="markers", name="collisions",
            marker=dict(size=9, color="red", symbol="x"),
            text=[f"drone {i} hit {html.escape(str(d['collision'].get('with', '?')))} at "
                  f"t = {float(d['collision']['time']):.1f} s" for i, d in hits],
            hovertemplate="%{text}<br>(%{x:.1f}, %{y:.1f}, %{z:.1f}) m<extra></extra>",
        ))
    t_end = max(float(d["trajectory"]["t"][-1]) for d in drones)
    moving = flight["moving_obstacles"]
    if moving:
        t_end = max(t_end, max(float(m["t"][-1]) for m in moving))
    times = _sample_times(t_end, float(flight.get("dt") or 0.1), max_frames)
    drone_pos = np.stack([_position_at(d["trajectory"]["t"], d["trajectory"]["xyz"], times) for d in drones],
                         axis=1)  # (F, drones, 3)
    colors = [PATH_COLORS[i % len(PATH_COLORS)] for i in range(len(drones))]
    labels = [f"drone {i}" for i in range(len(drones))]

    def drone_trace(f):
        p = drone_pos[f]
        return go.Scatter3d(x=p[:, 0], y=p[:, 1], z=p[:, 2], mode="markers", name="drones",
                            marker=dict(size=7, color=colors, symbol="circle", line=dict(color="black", width=1)),
                            text=labels, hovertemplate="%{text}<br>(%{x:.1f}, %{y:.1f}, %{z:.1f}) m<extra></extra>")

    radii = np.array([m["radius"] for m in moving])
    if moving:
        sphere_pos = np.stack([_position_at(m["t"], m["xyz"], times) for m in moving], axis=1)

    def sphere_trace(f):
        return _mesh(_sphere_mesh(sphere_pos[f], radii, 16, 8), "moving spheres", SPHERE_COLOR, 0.6,
                     "moving obstacle")

    fig.add_trace(drone_trace(0))
    animated = [len(fig.data) - 1]
    if moving:
        fig.add_trace(sphere_trace(0))
        animated.append(len(fig.data) - 1)
    # A frame carries only the moved vertices: plotly.js merges it into the trace, so the
    # markers' style and the spheres' triangles (i, j, k) stay from the first frame.
    frames = []
    for f, t in enumerate(times):
        p = drone_pos[f]
        data = [go.Scatter3d(x=p[:, 0], y=p[:, 1], z=p[:, 2])]
        if moving:
            x, y, z, *_ = _sphere_mesh(sphere_pos[f], radii, 16, 8)
            data.append(go.Mesh3d(x=x, y=y, z=z))
        frames.append(go.Frame(data=data, traces=animated, name=f"{t:g}"))
    fig.frames = frames
    anim = dict(frame=dict(duration=60, redraw=True), transition=dict(duration=0), mode="immediate")
    fig.update_layout(
        **scene_layout(s, f"{flight.get('scenario_name', s.name)}: {flight.get('planner', '')} + "
                          f"{flight.get('local', '')}, seed {flight.get('seed', '')}", height=720),
        updatemenus=[dict(
            type="buttons", direction="left", x=0.0, y=0.0, xanchor="left", yanchor="top", pad=dict(t=30, r=10),
            buttons=[
                dict(label="Play", method="animate", args=[None, dict(anim, fromcurrent=True)]),
                dict(label="Pause", method="animate",
                     args=[[None], dict(frame=dict(duration=0, redraw=False), mode="immediate")]),
            ],
        )],
        sliders=[dict(
            active=0, x=0.12, y=0.0, len=0.86, xanchor="left", yanchor="top", pad=dict(t=20),
            currentvalue=dict(prefix="t = ", suffix=" s"),
            steps=[dict(label=fr.name, method="animate",
                        args=[[fr.name], dict(frame=dict(duration=0, redraw=True), mode="immediate",
                                              transition=dict(duration=0))])
                   for fr in frames],
        )],
    )
    return fig


def _differs_text(differs) -> str:
    """``k / n (p %)``: IDWA cycles whose command plain DWA would not have chosen; "" for DWA."""
    if not differs or not differs.get("decisions"):
        return ""
    return f"{differs['cycles']} / {differs['decisions']} ({100.0 * differs['cycles'] / differs['decisions']:.1f} %)"


def flight_page(flight: dict) -> str:
    """The page of a flight (``swarmpath.flight/1`` layout): the animated 3D scene, speed over time
    and one line per drone."""
    flight = _flight_arrays(flight)
    s = flight["scenario"]
    fig = flight_figure(flight)
    speed = go.Figure()
    for i, d in enumerate(flight["drones"]):
        tr = d["trajectory"]
        if "v" in tr:
            speed.add_trace(go.Scatter(x=tr["t"], y=tr["v"], mode="lines", name=f"drone {i}",
                                       line=dict(color=PATH_COLORS[i % len(PATH_COLORS)])))
    speed.update_layout(title="speed", height=320, margin=dict(l=60, r=10, t=40, b=40),
                        xaxis_title="t (s)", yaxis_title="v (m/s)")
    rows = []
    for i, d in enumerate(flight["drones"]):
        col = d.get("collision")
        rows.append([
            f"drone {i} (mission {d.get('mission', i)})", d["status"],
            f"{col.get('with', '?')} at {col['time']:.1f} s" if col else "",
            d.get("flown_length"), d.get("smoothness"), d.get("min_clearance"), d.get("time_to_goal"),
            (d.get("cycle_ms") or {}).get("median"), (d.get("cycle_ms") or {}).get("max"),
            len(d.get("events") or []), _differs_text(d.get("idwa_differs")),
        ])
    header = ["drone", "status", "collision", "flown length (m)", "smoothness (rad)", "min clearance (m)",
              "time to goal (s)", "cycle median (ms)", "cycle max (ms)", "events",
              "IDWA differs from DWA (cycles)"]
    params = flight.get("params") or {}
    body = "\n".join([
        f'<p class="meta">scenario <b>{html.escape(str(flight.get("scenario_name", s.name)))}</b> · planner '
        f'{html.escape(str(flight.get("planner", "")))} · local {html.escape(str(flight.get("local", "")))} '
        f'(heading_adapt {html.escape(str(flight.get("heading_adapt")))}) · seed '
        f'{html.escape(str(flight.get("seed", "")))} · dt {flight.get("dt")} s · time limit '
        f'{html.escape(str(flight.get("time_limit", "")))} s · swarmpath '
        f'{html.escape(str(flight.get("version", "")))}</p>',
        "<p class=\"meta\">Press Play or drag the time slider; dashed lines are the global paths, solid "
        "lines the flown ones.</p>",
        figure_div(fig, "flight-3d"),
        "<h2>Drones</h2>", table_html(header, rows, digits=2),
        figure_div(speed, "speed") if speed.data else "",
        "<h2>Settings</h2>",
        f"<pre>{html.escape(json.dumps(params, indent=2, sort_keys=True, default=str))}</pre>",
    ])
    return render_page(f"swarmpath flight: {flight.get('scenario_name', s.name)}", body)
