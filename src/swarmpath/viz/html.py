"""Interactive plotly figures and self-contained HTML pages (plan, flight, campaign).

Every page is one HTML file with plotly.js embedded once in its ``<head>``: it opens from
disk with no server and no network. The 3D scene is built from the same objects as the
matplotlib figures: obstacles and no-fly zones (cylinders and polygon prisms, from their
floor to their ceiling) as solid meshes, radar ``r_min`` / ``r_max`` shells, the flight band
as two translucent planes at ``h_min`` and ``h_max``, start and goal markers, and each path
as a line with its waypoints. Hovering a waypoint shows its
coordinates and the cost of the segment that ends there (from
:meth:`swarmpath.cost.PathCost.segment_terms`).

The trace order of a scene is fixed (documented in docs/report.md) so a page can be
checked by counting traces: terrain, obstacles, no-fly zones, radar r_min shells, radar
r_max shells, flight band, start, goal — each only when the scenario has it — then the
paths (the scene's traces, meshes, tables and the page around them are in
:mod:`swarmpath.viz.html_base`, shared with :mod:`swarmpath.viz.html_dynamic`). Over terrain the ground is a decimated surface, obstacles stand on it and, with
``altitude_reference = "ground"``, the flight band is drawn as its upper surface above
the ground; the pages add an altitude profile (ground, flight altitude, band) along the
path.
"""

from __future__ import annotations

import html
import json

import numpy as np
import plotly.graph_objects as go

from swarmpath.cost import PathCost
from swarmpath.scenario import Scenario
from swarmpath.words import noun
from swarmpath.viz.html_base import (  # scene_traces, render_page, markdown_tables_html: still offered here
    PATH_COLORS,
    SPHERE_COLOR,
    _mesh,
    _sphere_mesh,
    _version,
    campaign_groups,
    figure_div,
    markdown_tables_html,
    render_page,
    scene_layout,
    scene_traces,
    settings_block,
    table_html,
)
from swarmpath.viz.html_dynamic import dynamic_sections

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


# --------------------------------------------------------------------------- paths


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


BAD_SEGMENT_COLOR = "#ff1493"  # as the PNG figures' (swarmpath.viz.scene.COLLISION_COLOR)


def bad_segments_trace(scenario: Scenario, path, name: str, flags=None) -> "go.Scatter3d | None":
    """The segments of ``path`` that collide or leave the band (wide pink lines, one legend entry
    in the path's legend group), or None when every segment is clear. ``flags``:
    :func:`swarmpath.viz.paths.bad_segments`, computed when not given."""
    from swarmpath.viz.paths import bad_segments, segment_polylines

    path = np.asarray(path, dtype=float)
    flags = bad_segments(scenario, path) if flags is None else np.asarray(flags, dtype=bool)
    if not flags.any():
        return None
    pts = segment_polylines(path, flags)
    pts = np.where(np.isnan(pts), None, pts).tolist()
    n = int(flags.sum())
    which = ", ".join(f"{j}-{j + 1}" for j in np.flatnonzero(flags))
    label = f"segment {which} collides or leaves the band" if n == 1 else f"{n} segments collide or leave the band"
    return go.Scatter3d(
        x=[p[0] for p in pts], y=[p[1] for p in pts], z=[p[2] for p in pts], mode="lines", name=label,
        line=dict(color=BAD_SEGMENT_COLOR, width=14), opacity=0.6, legendgroup=name,
        hovertemplate=f"<b>{html.escape(name)}</b>: collides or leaves the band (segments {which})"
                      "<br>(%{x:.1f}, %{y:.1f}, %{z:.1f}) m<extra></extra>",
    )


def scene_figure(scenario: Scenario, paths=(), title: str = "", mark_bad: bool = False) -> go.Figure:
    """Scene plus ``paths``: an iterable of ``(name, (M, 3) array)``; with ``mark_bad``, after
    each path that has any, a trace of its segments that collide or leave the band."""
    paths = list(paths)
    fig = go.Figure(scene_traces(scenario))
    for i, (name, path) in enumerate(paths):
        fig.add_trace(path_trace(scenario, path, name, PATH_COLORS[i % len(PATH_COLORS)]))
        bad = bad_segments_trace(scenario, path, name) if mark_bad else None
        if bad is not None:
            fig.add_trace(bad)
    fig.update_layout(**scene_layout(scenario, title, paths=[p for _, p in paths]))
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


# --------------------------------------------------------------------------- plan page


def plan_page(result, plotly_js: str = "inline") -> str:
    """The page of one :class:`~swarmpath.planner.PlanResult`: scene, convergence, cost, waypoints.
    ``plotly_js``: see :func:`swarmpath.viz.html_base.render_page`."""
    s = result.scenario
    c = result.cost
    name = result.algorithm
    scene = scene_figure(s, [(name, result.waypoints)], title=f"{s.name}: {name}, seed {result.seed}",
                         mark_bad=not c.feasible)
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
        f'<b>{html.escape(name)}</b> · seed {result.seed}'
        + ("" if c.feasible else " · <b>infeasible</b>: the segments that collide or leave the band are marked "
           "in the scene (pink)")
        + f' · swarmpath {html.escape(result.version or _version())}</p>',
        settings_block(f"settings of {name}", f"<p>{html.escape(params)}</p>") if params else "",
        figure_div(scene, "plan-3d"),
        *([figure_div(profile_figure(s, [(name, result.waypoints)]), "profile")] if s.terrain is not None else []),
        '<div class="row"><div>', figure_div(curve, "convergence"), "</div><div>",
        "<h2>Cost</h2>", table_html(["term", "value"], cost_rows),
        "</div></div>",
        "<h2>Waypoints</h2>",
        table_html(["#", "x (m)", "y (m)", "z (m)", "segment length (m)", "segment threat"], wp_rows, digits=2),
    ])
    return render_page(f"swarmpath plan: {s.name}, {name}", body, plotly_js)


# --------------------------------------------------------------------------- campaign page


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


def campaign_page(campaign, plotly_js: str = "inline") -> str:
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
        kinds = [f"{len(rows)} {kind} {noun(len(rows), 'run')}"
                 for kind, rows in (("static", c.rows), ("dynamic", c.dynamic_rows)) if rows]
        meta.append(f"{' and '.join(kinds) or 'no runs'} from <code>{html.escape(where)}</code>")
    parts = [f'<p class="meta">{" · ".join(meta)} · swarmpath {html.escape(_version())}</p>']
    index = {"static": 0, "dynamic": 0}  # figure ids count on across sections
    for c in campaigns:
        prefix = "" if c is campaign else f"{c.folder.name}/ · "
        if c.rows:
            parts += _static_sections(c, prefix, index)
        if c.dynamic_rows:
            parts += dynamic_sections(c, prefix, index)
    return render_page(f"swarmpath campaign: {campaign.folder.name or campaign.folder.resolve().name}",
                       "\n".join(parts), plotly_js)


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
    tracks = [d["global_path"] for d in drones] + [d["trajectory"]["xyz"] for d in drones]
    fig.update_layout(
        **scene_layout(s, f"{flight.get('scenario_name', s.name)}: {flight.get('planner', '')} + "
                          f"{flight.get('local', '')}, seed {flight.get('seed', '')}", height=720, paths=tracks),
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


def flight_page(flight: dict, plotly_js: str = "inline") -> str:
    """The page of a flight (``swarmpath.flight/1`` layout): the animated 3D scene, speed over time
    and one line per drone; the settings (time step, limit, planners' parameters) in a collapsible
    block under the header."""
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
    settings = (f'<p>dt {flight.get("dt")} s · time limit {html.escape(str(flight.get("time_limit", "")))} s</p>'
                f"<pre>{html.escape(json.dumps(params, indent=2, sort_keys=True, default=str))}</pre>")
    body = "\n".join([
        f'<p class="meta">scenario <b>{html.escape(str(flight.get("scenario_name", s.name)))}</b> · planner '
        f'{html.escape(str(flight.get("planner", "")))} · local {_local_html(flight)} · seed '
        f'{html.escape(str(flight.get("seed", "")))} · swarmpath '
        f'{html.escape(str(flight.get("version", "")))}</p>',
        settings_block("settings of the flight", settings),
        "<p class=\"meta\">Press Play or drag the time slider; dashed lines are the global paths, solid "
        "lines the flown ones.</p>",
        figure_div(fig, "flight-3d"),
        "<h2>Drones</h2>", table_html(header, rows, digits=2),
        figure_div(speed, "speed") if speed.data else "",
    ])
    return render_page(f"swarmpath flight: {flight.get('scenario_name', s.name)}", body, plotly_js)


def _local_html(flight: dict) -> str:
    """``idwa (sentence)`` with what the reading means, as a tooltip and a short phrase; ``dwa``."""
    from swarmpath.words import heading_adapt_phrase

    local = html.escape(str(flight.get("local", "")))
    reading = flight.get("heading_adapt")
    if not reading:
        return local
    tip = html.escape(heading_adapt_phrase(reading, long=True), quote=True)
    return (f'{local} (<abbr title="{tip}">{html.escape(str(reading))}</abbr>: '
            f"{html.escape(heading_adapt_phrase(reading))})")
