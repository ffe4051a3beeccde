"""The page of a fleet plan (``plan --fleet``'s DIR/fleet.html; docs/fleet.md).

One self-contained HTML file (plotly.js embedded by :func:`swarmpath.viz.html_base.render_page`):

* the 3D scene (:func:`~swarmpath.viz.html_base.scene_traces`) with every drone's path, then
  the drones (and the moving spheres) animated with Play / Pause and a time slider; a drone
  is drawn from its requested departure (waiting at its start) until it arrives;
* the separation over time: the smallest distance between two drones in the air, for the
  fleet plan and for the same paths flown at once (the independent plans), with the
  required separation and the exact minimum of the plan marked;
* one row per drone (departure, arrival, delay, holds, length, cost, verdict), the arrival
  slots at shared goals and the conflicts the exact check found, if any.

Trace order of the 3D figure: the scene, one path per drone, then the drone markers and, if
any, one mesh of spheres (the animation frames update those last traces).
"""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np
import plotly.graph_objects as go

from swarmpath.viz.html_base import (
    PATH_COLORS,
    SPHERE_COLOR,
    _mesh,
    _sphere_mesh,
    figure_div,
    render_page,
    scene_layout,
    scene_traces,
    table_html,
)

__all__ = ["fleet_figure", "separation_figure", "separation_over_time", "fleet_page", "write_fleet_page"]

MAX_FRAMES = 150


def _times(plan, frames: int) -> np.ndarray:
    t0 = min(d.trajectory.start for d in plan.drones)
    t1 = max(d.trajectory.end for d in plan.drones)
    return np.linspace(t0, t1, max(2, frames))


def _positions(trajectories, times) -> np.ndarray:
    """(F, N, 3) positions; NaN where a drone is not in the air."""
    out = np.full((len(times), len(trajectories), 3), np.nan)
    for i, tr in enumerate(trajectories):
        alive = (times >= tr.start - 1e-9) & (times <= tr.end + 1e-9)
        out[alive, i] = tr.position(times[alive])
    return out


def separation_over_time(trajectories, times) -> np.ndarray:
    """The smallest distance between two drones in the air at each time (NaN with fewer than two)."""
    P = _positions(trajectories, times)
    n = P.shape[1]
    best = np.full(len(times), np.inf)
    for i in range(n):
        for j in range(i + 1, n):
            d = np.linalg.norm(P[:, i] - P[:, j], axis=1)
            best = np.fmin(best, d)
    best[~np.isfinite(best)] = np.nan
    return best


def fleet_figure(plan, max_frames: int = MAX_FRAMES) -> go.Figure:
    s = plan.scenario
    fig = go.Figure(scene_traces(s))
    colors = [PATH_COLORS[i % len(PATH_COLORS)] for i in range(len(plan.drones))]
    for i, d in enumerate(plan.drones):
        p = np.asarray(d.path, dtype=float)
        fig.add_trace(go.Scatter3d(
            x=p[:, 0], y=p[:, 1], z=p[:, 2], mode="lines", name=f"drone {i} path", legendgroup=f"drone {i}",
            line=dict(color=colors[i], width=4),
            hovertemplate=(f"drone {i}: departs {d.departure:.1f} s, arrives {d.arrival:.1f} s"
                           "<br>(%{x:.1f}, %{y:.1f}, %{z:.1f}) m<extra></extra>")))
    times = _times(plan, max_frames)
    P = _positions([d.trajectory for d in plan.drones], times)
    labels = [f"drone {i}" for i in range(len(plan.drones))]

    def markers(f):
        p = P[f]
        return dict(x=[None if np.isnan(v) else v for v in p[:, 0]], y=[None if np.isnan(v) else v for v in p[:, 1]],
                    z=[None if np.isnan(v) else v for v in p[:, 2]])

    fig.add_trace(go.Scatter3d(**markers(0), mode="markers", name="drones", text=labels,
                               marker=dict(size=6, color=colors, line=dict(color="black", width=1)),
                               hovertemplate="%{text}<br>(%{x:.1f}, %{y:.1f}, %{z:.1f}) m<extra></extra>"))
    animated = [len(fig.data) - 1]
    moving = s.moving_obstacles
    radii = np.array([m.radius for m in moving])
    if moving:
        centres = np.stack([np.asarray(m.position(times)) for m in moving], axis=1)
        fig.add_trace(_mesh(_sphere_mesh(centres[0], radii, 16, 8), "moving spheres", SPHERE_COLOR, 0.5,
                            "moving obstacle"))
        animated.append(len(fig.data) - 1)
    frames = []
    for f, t in enumerate(times):
        data = [go.Scatter3d(**markers(f))]
        if moving:
            x, y, z, *_ = _sphere_mesh(centres[f], radii, 16, 8)
            data.append(go.Mesh3d(x=x, y=y, z=z))
        frames.append(go.Frame(data=data, traces=animated, name=f"{t:.1f}"))
    fig.frames = frames
    anim = dict(frame=dict(duration=80, redraw=True), transition=dict(duration=0), mode="immediate")
    fig.update_layout(
        **scene_layout(s, f"{s.name}: {len(plan.drones)} drones, separation {plan.settings.separation:g} m", 720),
        updatemenus=[dict(type="buttons", direction="left", x=0.0, y=0.0, xanchor="left", yanchor="top",
                          pad=dict(t=30, r=10),
                          buttons=[dict(label="Play", method="animate", args=[None, dict(anim, fromcurrent=True)]),
                                   dict(label="Pause", method="animate",
                                        args=[[None], dict(frame=dict(duration=0, redraw=False),
                                                           mode="immediate")])])],
        sliders=[dict(active=0, x=0.12, y=0.0, len=0.86, xanchor="left", yanchor="top", pad=dict(t=20),
                      currentvalue=dict(prefix="t = ", suffix=" s"),
                      steps=[dict(label=fr.name, method="animate",
                                  args=[[fr.name], dict(frame=dict(duration=0, redraw=True), mode="immediate",
                                                        transition=dict(duration=0))]) for fr in frames])],
    )
    return fig


def separation_figure(plan, samples: int = 600) -> go.Figure:
    """The smallest distance between two drones in the air over time: the fleet plan and the
    independent plans (the same paths flown at once)."""
    from swarmpath.fleet.deconflict import timed_trajectories

    s = plan.settings
    fleet = [d.trajectory for d in plan.drones]
    alone = timed_trajectories([d.path for d in plan.drones], s.speed, s.depart, s.ramp)
    t0 = min(tr.start for tr in fleet + alone)
    t1 = max(tr.end for tr in fleet + alone)
    times = np.linspace(t0, t1, samples)
    fig = go.Figure()
    for name, trajs, dash in (("fleet plan", fleet, None), ("independent plans", alone, "dash")):
        sep = separation_over_time(trajs, times)
        fig.add_trace(go.Scatter(x=times, y=sep, mode="lines", name=name, line=dict(dash=dash),
                                 hovertemplate=f"{name}: %{{y:.1f}} m at t = %{{x:.1f}} s<extra></extra>"))
    fig.add_trace(go.Scatter(x=[t0, t1], y=[s.separation] * 2, mode="lines", name=f"separation {s.separation:g} m",
                             line=dict(color="red", width=1)))
    ms = plan.min_separation
    if ms is not None:
        fig.add_trace(go.Scatter(x=[ms["time"]], y=[ms["distance"]], mode="markers", name="minimum (exact)",
                                 marker=dict(size=10, symbol="x", color="black"),
                                 text=[f"drones {ms['drones'][0]} and {ms['drones'][1]}"],
                                 hovertemplate="%{text}: %{y:.2f} m at t = %{x:.2f} s<extra></extra>"))
    fig.update_layout(title="separation over time: the closest two drones in the air", height=360,
                      margin=dict(l=60, r=10, t=40, b=40), xaxis_title="t (s)", yaxis_title="distance (m)",
                      yaxis=dict(rangemode="tozero"))
    return fig


def fleet_page(plan) -> str:
    s = plan.scenario
    st = plan.settings
    ms = plan.min_separation
    sm = plan.sphere_margin
    ind = plan.independent
    meta = (f'<p class="meta">scenario <b>{html.escape(s.name)}</b> · {len(plan.drones)} drones · separation '
            f"{st.separation:g} m · speed {st.speed:g} m/s · max_delay {st.max_delay:g} s · deconflicted "
            f"<b>{'yes' if plan.feasible else 'no'}</b>"
            + (f" · minimum separation {ms['distance']:.2f} m (drones {ms['drones'][0]} and {ms['drones'][1]} at "
               f"t = {ms['time']:.1f} s)" if ms else "")
            + (f" · sphere margin {sm['margin']:.2f} m beyond radius + D" if sm else "")
            + f" · independent plans: {ind.get('conflicts', 0)} conflicting pairs</p>")
    rows = [[f"drone {d.mission}", d.requested, d.departure, d.arrival, d.delay(st.speed), len(d.holds), d.length,
             d.cost, d.feasible, html.escape(d.problem)] for d in plan.drones]
    header = ["drone", "requested departure (s)", "departure (s)", "arrival (s)", "delay (s)", "holds",
              "length (m)", "cost", "feasible", "problem"]
    parts = [meta,
             '<p class="meta">Press Play or drag the time slider: each drone is drawn from its requested '
             "departure (waiting at its start) until it arrives.</p>",
             figure_div(fleet_figure(plan), "fleet-3d"),
             figure_div(separation_figure(plan), "fleet-separation"),
             "<h2>Drones</h2>", table_html(header, rows, digits=2)]
    if plan.slots:
        srows = [[f"({', '.join(f'{v:.0f}' for v in sl['goal'])})",
                  ", ".join(f"{a['drone']} at {a['time']:.1f} s" for a in sl["arrivals"]), sl["min_gap"],
                  sl["slot"]] for sl in plan.slots]
        parts += ["<h2>Arrival slots</h2>",
                  table_html(["goal", "arrivals", "smallest gap (s)", "separation / speed (s)"], srows, digits=2)]
    if plan.conflicts:
        from swarmpath.fleet.deconflict import _conflict_text

        parts += ["<h2>Conflicts</h2>", "<ul>" + "".join(f"<li>{html.escape(_conflict_text(c))}</li>"
                                                         for c in plan.conflicts) + "</ul>"]
    return render_page(f"swarmpath fleet: {s.name}", "\n".join(parts))


def write_fleet_page(plan, path: "str | Path") -> Path:
    from swarmpath.io import write_text

    return write_text(path, fleet_page(plan))
