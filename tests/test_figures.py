"""Figures: nothing overlaps what it should not, the legends name the scene's colours, the GIF
is large enough to read. Checked on the drawn figures' geometry (pixel boxes), not by eye."""

from __future__ import annotations

import numpy as np
import pytest

import swarmpath
from report_fixtures import make_flight
from swarmpath.scenario import load_scenario
from swarmpath.viz.bench import convergence_figure, paths_figure
from swarmpath.viz.plan import plan_figure
from swarmpath.viz.scene import plt, scene_legend_handles


def _boxes(fig):
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def _overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_scene_legend_names_only_what_the_scenario_has():
    static = [h.get_label() for h in scene_legend_handles(load_scenario("static-3"))]
    assert static == ["obstacle (cylinder)", "no-fly zone", "danger band (D + C)", "radar, inside r_min",
                      "radar range r_max", "start", "goal"]
    dynamic = [h.get_label() for h in scene_legend_handles(load_scenario("dynamic-multi-target"))]
    assert dynamic == ["obstacle (cylinder)", "danger band (D + C)", "start", "goal"]


def test_plan_figure_labels_do_not_overlap_and_the_legend_names_the_colours():
    result = swarmpath.plan("static-3", algorithm="pso", population=6, iterations=3, waypoints=4, seed=0)
    fig = plan_figure(result)
    try:
        r = _boxes(fig)
        ax3, ax2, ax1 = fig.axes
        # the 3D panel's z label (part of its tight box) ends left of the top view's y label
        assert ax3.zaxis.label.get_text() == "z up (m)" and ax2.yaxis.label.get_text() == "y north (m)"
        assert ax3.get_tightbbox(r).x1 < ax2.get_tightbbox(r).x0
        assert ax2.get_tightbbox(r).x1 < ax1.get_tightbbox(r).x0
        (legend,) = fig.legends
        labels = [t.get_text() for t in legend.get_texts()]
        assert labels == ["obstacle (cylinder)", "no-fly zone", "danger band (D + C)", "radar, inside r_min",
                          "radar range r_max", "start", "goal", "path (pso)"]
        box = legend.get_window_extent(r)
        assert not any(_overlap(box, ax.get_tightbbox(r)) for ax in fig.axes)
    finally:
        plt.close(fig)


def _rows(scenario_name):
    # One best path per algorithm; "pso" runs through the top-left corner of the map, where a
    # legend inside the axes used to sit.
    corner = [[200, 100, 150], [20, 980, 150], [800, 800, 150]]
    middle = [[200, 100, 150], [500, 600, 150], [800, 800, 150]]
    rows = []
    for k, (alg, path) in enumerate((("ipsoboa", middle), ("pso", corner))):
        rows.append({"status": "ok", "scenario": scenario_name, "algorithm": alg, "run": 0,
                     "cost_total": 500.0 + k, "path_length": 1000.0, "feasible": True, "waypoints": path,
                     "curve": list(np.linspace(2000, 500 + k, 11))})
    return rows


def test_bench_paths_legends_sit_outside_the_top_view():
    sc = load_scenario("static-3")
    fig = paths_figure(_rows("static-3"), sc, "static-3", ("ipsoboa", "pso"))
    try:
        r = _boxes(fig)
        top = fig.axes[1].get_window_extent(r)  # the top view's plotting area
        assert len(fig.legends) == 2
        for legend in fig.legends:
            assert legend.get_window_extent(r).x0 >= top.x1
        texts = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
        assert "pso: cost 501, 1000 m" in texts and "no-fly zone" in texts and "radar range r_max" in texts
    finally:
        plt.close(fig)


def test_bench_convergence_legends_sit_below_their_panels():
    fig = convergence_figure(_rows("static-1") + _rows("static-2"), ["static-1", "static-2"], ("ipsoboa", "pso"))
    try:
        r = _boxes(fig)
        for ax in fig.axes:
            legend = ax.get_legend()
            assert [t.get_text() for t in legend.get_texts()] == ["ipsoboa (1)", "pso (1)"]
            assert legend.get_window_extent(r).y1 <= ax.get_window_extent(r).y0
    finally:
        plt.close(fig)


def test_flight_gif_is_900_px_wide_and_only_the_moving_parts_change(tmp_path):
    from PIL import Image

    from swarmpath.viz.flight import save_flight_animation

    flight = make_flight(tmp_path / "flight.json")
    out = tmp_path / "flight.gif"
    save_flight_animation(flight, out, frames=12, fps=10)
    with Image.open(out) as im:
        assert im.size[0] >= 900 and im.n_frames == 12
        frames = []
        for i in range(im.n_frames):
            im.seek(i)
            assert im.info["duration"] == 100
            frames.append(np.asarray(im.convert("RGB"), dtype=int))
    first, last = frames[0], frames[-1]
    changed = np.any(first != last, axis=-1)
    assert changed.sum() > 500  # trails drawn, spheres and drones moved
    rows = np.flatnonzero(changed.any(axis=1))
    # the legend band at the bottom (drawn once, with the background) is the same in every frame
    assert rows.max() < 0.85 * first.shape[0]
    assert not np.any(changed[int(0.9 * first.shape[0]):])
    # drone 0's trail colour (matplotlib's C0, #1f77b4) appears only once the drone has flown
    c0 = np.array([0x1F, 0x77, 0xB4])
    near = lambda f: int((np.abs(f - c0).sum(axis=-1) < 30).sum())  # noqa: E731
    assert near(last) > near(first) + 200


@pytest.mark.parametrize("name", ["static-1", "dynamic-multi-target"])
def test_scene_legend_handles_draw(name):
    # every proxy artist renders in a legend (a wrong keyword would fail only when drawn)
    fig, ax = plt.subplots()
    try:
        ax.legend(handles=scene_legend_handles(load_scenario(name)))
        fig.canvas.draw()
    finally:
        plt.close(fig)


def test_plan_png_is_saved_uncropped_with_everything_inside_the_canvas(tmp_path):
    # save_plan_figure skips bbox_inches="tight" (a second layout pass): the PNG is the whole
    # canvas, so every panel, label and the legend must lie inside it, none cut off.
    from PIL import Image

    from swarmpath.viz.plan import save_plan_figure

    result = swarmpath.plan("static-3", algorithm="pso", population=6, iterations=3, waypoints=4, seed=0)
    fig = plan_figure(result)
    r = _boxes(fig)
    canvas = fig.bbox
    boxes = [ax.get_tightbbox(r) for ax in fig.axes] + [fig.legends[0].get_window_extent(r)]
    assert all(canvas.x0 <= b.x0 and b.x1 <= canvas.x1 and canvas.y0 <= b.y0 and b.y1 <= canvas.y1 for b in boxes)
    save_plan_figure(result, tmp_path / "plan.png")
    with Image.open(tmp_path / "plan.png") as im:
        assert im.size == (round(fig.get_figwidth() * 120), round(fig.get_figheight() * 120))  # dpi 120, not cropped
