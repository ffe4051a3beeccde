"""The interactive page of a rerouted mission (``swarmpath reroute --html``): the 3D scene of
viz/html_base.py with the mission before (red, dashed) and after (blue), a marker per problem
found before, the altitude profile over terrain, and both problem lists as tables. One
self-contained file (plotly.js embedded once), like the other pages."""

from __future__ import annotations

import html

import numpy as np
import plotly.graph_objects as go

from swarmpath.viz.html_base import figure_div, render_page, scene_layout, scene_traces, table_html

__all__ = ["reroute_page", "write_reroute_page"]

BEFORE_COLOR = "#d62728"
AFTER_COLOR = "#1f77b4"


def _path_trace(points, labels, name, color, dash=None) -> go.Scatter3d:
    p = np.asarray(points, dtype=float)
    return go.Scatter3d(x=p[:, 0], y=p[:, 1], z=p[:, 2], mode="lines+markers", name=name,
                        line=dict(color=color, width=5, dash=dash), marker=dict(size=3.5, color=color),
                        text=labels, hovertemplate=f"<b>{html.escape(name)}</b> %{{text}}<br>"
                        "(%{x:.1f}, %{y:.1f}, %{z:.1f}) m<extra></extra>")


def _rows(report) -> list:
    out = []
    for p, line in zip(report.problems, report.lines()):
        out.append([p.severity, p.kind, p.what, p.amount, line])
    return out


def reroute_page(scenario, mission, before, fixed, after) -> str:
    from swarmpath.viz.reroute import _display

    scene = _display(scenario, mission.xyz)
    fig = go.Figure(scene_traces(scene))
    fig.add_trace(_path_trace(mission.xyz, [p.label for p in mission.points], "before", BEFORE_COLOR, "dash"))
    fig.add_trace(_path_trace(fixed.xyz, [p.label for p in fixed.points], "after", AFTER_COLOR))
    marks = np.array([p.where for p in before.errors], dtype=float).reshape(-1, 3)
    if len(marks):
        fig.add_trace(go.Scatter3d(x=marks[:, 0], y=marks[:, 1], z=marks[:, 2], mode="markers", name="problem (before)",
                                   marker=dict(size=5, color="black", symbol="x"),
                                   text=[html.escape(line) for line in
                                         (before.line(p) for p in before.errors)],
                                   hovertemplate="%{text}<extra></extra>"))
    verdict = "flyable" if after.flyable else "NOT flyable"
    fig.update_layout(**scene_layout(scene, f"{scenario.name}: {mission.path.name}, after: {verdict}"))
    header = ["severity", "kind", "volume", "amount", "problem"]
    body = [
        f'<p class="meta">mission <b>{html.escape(str(mission.path))}</b> ({mission.format}) · scenario '
        f'<b>{html.escape(scenario.name)}</b></p>',
        figure_div(fig, "reroute-3d"),
    ]
    if scenario.terrain is not None:
        from swarmpath.viz.html import profile_figure

        body.append(figure_div(profile_figure(scenario, [("after", fixed.xyz), ("before", mission.xyz)]), "profile"))
    body += [
        "<h2>Before</h2>", f"<p>{html.escape(before.summary())}</p>",
        table_html(header, _rows(before), digits=2),
        "<h2>After</h2>", f"<p>{html.escape(after.summary())}</p>",
        table_html(header, _rows(after), digits=2),
    ]
    return render_page(f"swarmpath reroute: {mission.path.name}", "\n".join(body))


def write_reroute_page(scenario, mission, before, fixed, after, path):
    from swarmpath.io import write_text

    return write_text(path, reroute_page(scenario, mission, before, fixed, after))
