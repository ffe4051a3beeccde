"""The dynamic part of a campaign page: the rows of table ``dynamic_runs`` (``swarmpath bench --dynamic``).

Per scenario (docs/report.md, "Campaign page"): a 3D scene with the flown paths of one
representative run per combination (the run of median flown length), the summary table
of the paper's Table 4 metrics with their spread (median and interquartile range), box
plots of every run, the success rates, and the ablation's paired tests. The figures are
built with the helpers of :mod:`swarmpath.viz.html_base` (shared with
:mod:`swarmpath.viz.html`, which puts these sections in the campaign page), so the page stays
one self-contained file.
"""

from __future__ import annotations

import html

import numpy as np
import plotly.graph_objects as go

from swarmpath.words import noun, plural

from swarmpath.viz.html_base import (
    PATH_COLORS,
    SPHERE_COLOR,
    _mesh,
    _sphere_mesh,
    campaign_groups,
    figure_div,
    markdown_tables_html,
    scene_layout,
    scene_traces,
    table_html,
)

__all__ = ["DYNAMIC_METRICS", "dynamic_sections", "dynamic_summary_rows", "representative_run",
           "dynamic_scene", "spread"]

# (row column, label, scale): the per-run metrics shown with their spread and as box plots
DYNAMIC_METRICS = (
    ("flown_length", "avg flown length (m)", 1.0),
    ("smoothness", "smoothness (rad)", 1.0),
    ("min_clearance", "min clearance (m)", 1.0),
    ("time_to_goal", "time to goal (s)", 1.0),
    ("idwa_differs_fraction", "IDWA differs from DWA (% cycles)", 100.0),
)

SUMMARY_HEADER = (["combination", "runs", "failed", "avoidance success (runs)", "drone success (%)", "collisions"]
                  + [f"{label}: median [Q1, Q3]" for _, label, _ in DYNAMIC_METRICS])

PAIRED_HEADER = ["against ipsoboa-idwa", "pairs", "metric", "ipsoboa-idwa", "other", "difference", "test", "p",
                 "at 0.05"]


def spread(values) -> "tuple[float, float, float] | None":
    """(median, 25th, 75th percentile) of the values that are not None (linear interpolation)."""
    v = np.array([x for x in values if x is not None], dtype=float)
    if v.size == 0:
        return None
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return float(med), float(q1), float(q3)


def _spread_text(values, scale: float = 1.0) -> str:
    s = spread(values)
    if s is None:
        return "-"
    med, q1, q3 = (scale * x for x in s)
    return f"{med:.2f} [{q1:.2f}, {q3:.2f}]"


def _order(labels) -> list:
    """Combinations in the comparison's order (the paper's, then the ablations), others after."""
    from swarmpath.dynamic.bench import DYNAMIC_COMBOS

    known = list(DYNAMIC_COMBOS)

    def key(label):
        base = label.split(" ")[0]
        return (known.index(base) if base in known else len(known), label)

    return sorted(labels, key=key)


def dynamic_summary_rows(runs) -> list:
    """One summary line for the runs of a combination.

    runs, failed, avoidance success ``k/N (p %)`` (runs in which every drone reached its goal
    with no contact, among the N finished ones), drone success (mean over runs, %), collisions
    (sum), then each metric of :data:`DYNAMIC_METRICS` as ``median [Q1, Q3]`` over the
    finished runs ("-" without a value: DWA has no IDWA count, no drone reached its goal).
    """
    ok = [r for r in runs if r["status"] == "ok"]
    if not ok:
        return [len(runs), len(runs), "0/0", None, None] + ["-"] * len(DYNAMIC_METRICS)
    k = sum(bool(r["all_success"]) for r in ok)
    return ([len(runs), len(runs) - len(ok), f"{k}/{len(ok)} ({100.0 * k / len(ok):.0f} %)",
             100.0 * float(np.mean([r["success"] for r in ok])), int(sum(r["collisions"] or 0 for r in ok))]
            + [_spread_text([r.get(col) for r in ok], scale) for col, _, scale in DYNAMIC_METRICS])


def representative_run(runs) -> "dict | None":
    """The finished run with stored paths whose flown length is the median (the lower of the two
    middle ones for an even count; ties to the lower run index), or None."""
    ok = sorted((r for r in runs if r["status"] == "ok" and r.get("paths")),
                key=lambda r: (r["flown_length"], r["run"]))
    return ok[(len(ok) - 1) // 2] if ok else None


def _sphere_tracks(scenario) -> list:
    """The moving spheres at t = 0 (a mesh) and their back-and-forth tracks (dotted lines)."""
    moving = scenario.moving_obstacles
    if not moving:
        return []
    xs, ys, zs, text = [], [], [], []
    for k, m in enumerate(moving):
        label = f"sphere {k}: radius {m.radius:g} m, {m.speed:g} m/s between its two ends"
        for p in (m.start, m.goal):
            xs.append(p[0])
            ys.append(p[1])
            zs.append(p[2])
            text.append(label)
        xs.append(None)
        ys.append(None)
        zs.append(None)
        text.append("")
    centres = [m.start for m in moving]
    return [
        _mesh(_sphere_mesh(centres, [m.radius for m in moving], 16, 8), "moving spheres (t = 0)", SPHERE_COLOR,
              0.35, "moving sphere at t = 0"),
        go.Scatter3d(x=xs, y=ys, z=zs, mode="lines", name="moving spheres' tracks", text=text,
                     line=dict(color=SPHERE_COLOR, width=3, dash="dot"),
                     hovertemplate="%{text}<extra></extra>"),
    ]


def _drones_trace(paths, key: str, name: str, color: str, dash=None, visible=True, legendgroup=None):
    """Every drone's path of one run as one trace (None between drones): one legend entry."""
    xs, ys, zs, text = [], [], [], []
    for d in paths:
        pts = np.asarray(d[key], dtype=float)
        label = f"drone {d['mission']} ({d['status']})"
        xs += pts[:, 0].tolist() + [None]
        ys += pts[:, 1].tolist() + [None]
        zs += pts[:, 2].tolist() + [None]
        text += [label] * len(pts) + [""]
    return go.Scatter3d(x=xs, y=ys, z=zs, mode="lines", name=name, text=text, visible=visible,
                        legendgroup=legendgroup or name, line=dict(color=color, width=5 if dash is None else 3,
                                                                    dash=dash),
                        hovertemplate=(f"<b>{html.escape(name)}</b><br>%{{text}}<br>"
                                       "(%{x:.1f}, %{y:.1f}, %{z:.1f}) m<extra></extra>"))


def dynamic_scene(scenario, representatives, title: str = "") -> go.Figure:
    """The scene, the spheres and, per combination, its representative run's flown paths.

    ``representatives``: ``(label, row)`` pairs. Trace order: the static scene
    (:func:`swarmpath.viz.html_base.scene_traces`), the spheres at t = 0 and their tracks (when
    the scenario has moving obstacles), then per combination its flown paths (one trace for
    all drones, named ``LABEL (run K)``) and its global paths (dashed, hidden until clicked
    in the legend).
    """
    fig = go.Figure(scene_traces(scenario) + _sphere_tracks(scenario))
    for i, (label, row) in enumerate(representatives):
        color = PATH_COLORS[i % len(PATH_COLORS)]
        name = f"{label} (run {row['run']})"
        fig.add_trace(_drones_trace(row["paths"], "flown", name, color))
        fig.add_trace(_drones_trace(row["paths"], "global_path", f"{label} global paths (run {row['run']})", color,
                                    dash="dash", visible="legendonly"))
    fig.update_layout(**scene_layout(scenario, title, paths=[np.asarray(d["flown"], dtype=float)
                                                             for _, row in representatives for d in row["paths"]]))
    return fig


def _box(by_label, labels, col: str, title: str, scale: float) -> go.Figure:
    fig = go.Figure()
    for i, label in enumerate(labels):
        ok = [r for r in by_label[label] if r["status"] == "ok" and r.get(col) is not None]
        if not ok:
            continue
        fig.add_trace(go.Box(y=[scale * r[col] for r in ok], name=label, boxpoints="all", jitter=0.4, pointpos=0,
                             marker_color=PATH_COLORS[i % len(PATH_COLORS)], text=[f"run {r['run']}" for r in ok],
                             hovertemplate="%{text}: %{y:.4g}<extra></extra>"))
    fig.update_layout(title=title, height=340, margin=dict(l=60, r=10, t=40, b=40), showlegend=False,
                      yaxis_title=title)
    return fig


def _success(by_label, labels) -> go.Figure:
    """Avoidance success (% of runs) and drone success (% of drones) per combination."""
    runs_pct, drones_pct, runs_text = [], [], []
    for label in labels:
        ok = [r for r in by_label[label] if r["status"] == "ok"]
        k = sum(bool(r["all_success"]) for r in ok)
        runs_pct.append(100.0 * k / len(ok) if ok else 0.0)
        runs_text.append(f"{k}/{len(ok)} {noun(len(ok), 'run')}")
        drones_pct.append(100.0 * float(np.mean([r["success"] for r in ok])) if ok else 0.0)
    fig = go.Figure([
        go.Bar(x=labels, y=runs_pct, name="avoidance success (% runs)", text=runs_text,
               hovertemplate="%{x}: %{y:.0f} % of runs (%{text})<extra></extra>"),
        go.Bar(x=labels, y=drones_pct, name="drone success (% drones)",
               hovertemplate="%{x}: %{y:.0f} % of drones<extra></extra>"),
    ])
    fig.update_layout(title="success rates", barmode="group", height=340, margin=dict(l=60, r=10, t=40, b=40),
                      yaxis=dict(title="%", range=[0, 105]), legend=dict(orientation="h", y=-0.25))
    return fig


def _paired_rows(runs_of_scenario) -> list:
    """The ablation's paired tests per settings hash (labelled by the hash when there are several)."""
    from swarmpath.dynamic.bench import paired_test_cells, paired_tests

    hashes = sorted({r["settings_hash"] for r in runs_of_scenario})
    rows = []
    for h in hashes:
        tests = paired_tests([r for r in runs_of_scenario if r["settings_hash"] == h])
        for t in tests:
            other = t["other"] if len(hashes) == 1 else f"{t['other']} ({str(h)[:6]})"
            ref, oth, diff, verdict = paired_test_cells(t)
            rows.append([other, t["pairs"], t["label"], ref, oth, diff, t["test"], f"{t['p']:.3g}", verdict])
    return rows


def dynamic_sections(campaign, prefix: str, index: dict) -> list[str]:
    """The HTML of a campaign's dynamic runs, one section per scenario, then its dynamic_summary.md.

    Figure ids: ``dynamic-3d-K`` (scene), ``dynamic-box-K-METRIC`` (one per metric of
    :data:`DYNAMIC_METRICS`) and ``dynamic-success-K``, K counting the dynamic sections of the
    page from 0 (``index["dynamic"]``).
    """
    groups = campaign_groups(campaign.dynamic_rows)
    parts = []
    for scen_name, by_label in sorted(groups.items()):
        k = index["dynamic"]
        index["dynamic"] += 1
        scenario = campaign.scenarios[scen_name]
        labels = _order(by_label)
        chosen = {label: representative_run(by_label[label]) for label in labels}
        reps = [(label, chosen[label]) for label in labels if chosen[label] is not None]
        missing = [label for label in labels
                   if chosen[label] is None and any(r["status"] == "ok" for r in by_label[label])]
        scene = dynamic_scene(scenario, reps, title=f"{scen_name}: flown paths of each combination's median run")
        rows = [r for label in labels for r in by_label[label]]
        settings = next((r["settings"] for r in rows if isinstance(r.get("settings"), dict)), {})
        shown = ", ".join(f"{key} {settings[key]}" for key in ("population", "iterations", "waypoints")
                          if key in settings)
        parts += [
            f'<h2 id="dynamic-{k}">{html.escape(prefix + scen_name)} (dynamic)</h2>',
            f'<p class="meta">{html.escape(scenario.description)} · {plural(len(rows), "run")}'
            + (f" · global planners: {html.escape(shown)}" if shown else "") + "</p>",
            '<p class="meta">Each combination\'s run of median flown length; click a legend entry to hide '
            "or show it, the dashed global paths are hidden until clicked.</p>",
            figure_div(scene, f"dynamic-3d-{k}"),
        ]
        if missing:
            parts.append(f'<p class="meta">No flown paths stored for {html.escape(", ".join(missing))} '
                         "(rows written before the campaign kept them): not in the scene.</p>")
        figs = [figure_div(_box(by_label, labels, col, label, scale), f"dynamic-box-{k}-{col}")
                for col, label, scale in DYNAMIC_METRICS]
        figs.append(figure_div(_success(by_label, labels), f"dynamic-success-{k}"))
        for a, b in zip(figs[::2], figs[1::2] + [""]):
            parts += ['<div class="row"><div>', a, "</div><div>", b, "</div></div>"]
        parts += ["<h3>Summary</h3>",
                  table_html(SUMMARY_HEADER, [[label] + dynamic_summary_rows(by_label[label]) for label in labels],
                             digits=1)]
        paired = _paired_rows(rows)
        if paired:
            parts += ["<h3>Ablation: paired by run (the same global paths)</h3>",
                      '<p class="meta">Metrics: medians and the median paired difference (other - ipsoboa-idwa), '
                      "two-sided Wilcoxon signed-rank test; avoidance success: rates and discordant pairs "
                      "(ipsoboa-idwa only / other only), exact McNemar test.</p>",
                      table_html(PAIRED_HEADER, paired)]
    if campaign.dynamic_summary_md:
        parts += [f"<h2>{html.escape(prefix)}dynamic_summary.md</h2>",
                  markdown_tables_html(campaign.dynamic_summary_md)]
    return parts
