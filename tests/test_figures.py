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
        # this tiny run's path is infeasible: its colliding segments have the last entry
        assert not result.feasible
        assert labels == ["obstacle (cylinder)", "no-fly zone", "danger band (D + C)", "radar, inside r_min",
                          "radar range r_max", "start", "goal", "path (pso)", "segments that collide or leave the band"]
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
    h, w = first.shape[:2]
    # the legend band at the bottom is drawn once, with the background, except the drones' entries,
    # whose status ("flying" until the drone's flight ends) is in the first of the legend's columns
    band = changed[int(0.85 * h):]
    assert band.any()  # "drone 0: flying" became "drone 0: success"
    assert not band[:, w // 2:].any()
    # drone 0's trail colour (matplotlib's C0, #1f77b4) appears only once the drone has flown
    c0 = np.array([0x1F, 0x77, 0xB4])
    near = lambda f: int((np.abs(f - c0).sum(axis=-1) < 30).sum())  # noqa: E731
    assert near(last) > near(first) + 200


def test_flight_legend_says_a_drones_status_only_once_its_flight_has_ended(tmp_path):
    from swarmpath.viz.flight import drone_label, flight_figure

    flight = make_flight(tmp_path / "flight.json")
    d0, d1 = flight["drones"]
    end = d1["trajectory"]["t"][-1]
    assert d1["status"] == "collision"
    assert drone_label(d1, 0.0) == "drone 1: flying" and drone_label(d1, end - 0.1) == "drone 1: flying"
    assert drone_label(d1, end) == "drone 1: collision" and drone_label(d1) == "drone 1: collision"
    # the still figure shows the flight's end: every status; the spheres' positions "at the end"
    fig = flight_figure(flight)
    try:
        texts = [t.get_text() for t in fig.legends[0].get_texts()]
        assert texts[:2] == [f"drone 0: {d0['status']}", "drone 1: collision"]
        assert fig.axes[1].get_title().endswith("(spheres at the end)")
    finally:
        plt.close(fig)
    still = dict(flight, moving_obstacles=[], drones=[d0])
    fig = flight_figure(still)
    try:
        assert fig.axes[1].get_title() == f"top view: {int(d0['success'])}/1 drone reached its goal"
    finally:
        plt.close(fig)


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


# --------------------------------------------------------------------------- polygon volumes


def test_prism_spans_follow_floor_and_ceiling_cut_to_the_view():
    # band z in [40, 60]: a ceiling above 60 (99999) is drawn to 60, a zone without a floor from
    # the band's bottom (40), an obstacle without one from the ground (0)
    from prism_scenes import prism_scenario
    from swarmpath.viz.scene import _spans_3d

    s = prism_scenario()
    spans = _spans_3d(s, s.volumes, 0.0, 60.0)
    assert [(float(np.max(sp.bottom)), sp.top, sp.floor) for sp in spans] == [
        (0.0, 30.0, False), (5.0, 25.0, True), (20.0, 35.0, True), (45.0, 55.0, True), (40.0, 60.0, False)]


def test_prism_faces_walls_roof_and_floor():
    from prism_scenes import prism_scenario
    from swarmpath.viz.volumes import CLOSEPOLY, LINETO, MOVETO, Span, prism_faces

    s = prism_scenario()
    court, parts = s.obstacles[0], s.obstacles[1]
    verts, codes = prism_faces(court, Span(0.0, 30.0, False))
    assert len(verts) == 8 + 1  # a wall per edge (4 outside, 4 around the hole), one roof, no floor
    rings = [np.asarray(r) for r in court.rings]
    edges = [(r[q], r[(q + 1) % len(r)]) for r in rings for q in range(len(r))]
    for wall, c, (a, b) in zip(verts[:8], codes[:8], edges):
        assert c.tolist() == [MOVETO, LINETO, LINETO, LINETO, CLOSEPOLY]
        np.testing.assert_array_equal(wall[:4], [[*a, 0], [*b, 0], [*b, 30], [*a, 30]])
    roof, roof_codes = verts[8], codes[8]
    assert list(roof_codes).count(MOVETO) == 2  # exterior and hole: one polygon with a hole
    kept = roof_codes != CLOSEPOLY
    np.testing.assert_array_equal(roof[kept][:, :2], np.concatenate(rings))  # the footprint's own vertices
    assert np.all(roof[:, 2] == 30.0)
    # the hole runs clockwise inside a counter-clockwise exterior: the nonzero rule leaves it empty
    from swarmpath.airspace.volumes import ring_area

    assert ring_area(rings[0]) == 3600.0 and ring_area(rings[1]) == -400.0
    # two parts floating from 5 to 25: 3 + 4 walls, a roof and a floor per part
    verts, codes = prism_faces(parts, Span(5.0, 25.0, True))
    assert len(verts) == 7 + 2 + 2
    assert [v[0, 2] for v in verts[7:]] == [25.0, 25.0, 5.0, 5.0]


def test_prisms_drawn_as_collections_in_their_colours_and_holes_left_empty():
    from matplotlib.colors import to_rgb

    from prism_scenes import prism_scenario
    from swarmpath.viz.scene import NO_FLY_COLOR, OBSTACLE_COLOR, draw_scene_3d, draw_scene_top, new_figure

    s = prism_scenario()
    fig = new_figure((10, 5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)
    draw_scene_3d(ax3, s)
    draw_scene_top(ax2, s)
    ax2.set_facecolor("white")
    fig.canvas.draw()
    cols = {c.get_gid(): c for c in ax3.collections if c.get_gid()}
    # obstacles: the courtyard 8 walls + roof; the two parts 7 walls + 2 roofs + 2 floors
    assert len(cols["prisms-obstacle"].get_paths()) == 9 + 11
    # zones: Zone A 4 walls + roof + floor; the other 4 walls + roof
    assert len(cols["prisms-no_fly_zone"].get_paths()) == 6 + 5
    for gid, color, alpha in (("prisms-obstacle", OBSTACLE_COLOR, 0.35), ("prisms-no_fly_zone", NO_FLY_COLOR, 0.25)):
        rgba = cols[gid].get_facecolor()
        assert np.allclose(rgba[:, 3], alpha)
        ratio = rgba[:, :3] / np.array(to_rgb(color))  # shaded: each face a multiple of the colour
        assert np.allclose(ratio, ratio[:, :1], atol=0.02)
    roofs = [p for p in cols["prisms-obstacle"].get_paths() if list(p.codes).count(1) == 2]
    assert len(roofs) == 1  # the courtyard's roof, its hole a second ring of the same polygon
    # top view: one filled path per kind, every ring of the kind's prisms
    patches = {p.get_gid(): p for p in ax2.patches if p.get_gid()}
    path = patches["footprints-obstacle"].get_path()
    rings = [np.asarray(r) for p in s.obstacles[:2] for r in p.rings]
    assert list(path.codes).count(1) == len(rings) == 4
    np.testing.assert_array_equal(path.vertices[path.codes != 79], np.concatenate(rings))
    # the pixels: grey inside the courtyard's building, white in its hole and in the triangle's
    # missing half, grey in both parts of the other obstacle
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(int)

    def pixel(x, y):
        px, py = ax2.transData.transform((x, y))
        return rgb[rgb.shape[0] - 1 - int(round(py)), int(round(px))]

    white = np.array([255, 255, 255])
    for inside in ((30, 30), (70, 50), (150, 25), (180, 30)):
        assert np.abs(pixel(*inside) - white).sum() > 60, inside
    for empty in ((50, 50), (125, 45)):
        assert np.abs(pixel(*empty) - white).sum() < 10, empty
    # the danger band: its outline D + C = 11 m from the obstacles' footprints; a vertex where two
    # grown shapes meet lies on a chord of a rounded corner (4 segments a quarter circle: at most
    # 11 (1 - cos(pi/16)) = 0.21 m closer)
    import shapely

    band = patches["danger-band-obstacle"].get_path()
    pts = shapely.points(band.vertices[band.codes != 79])
    footprint = shapely.union_all([p.shapely() for p in s.obstacles[:2]])
    d = shapely.distance(pts, footprint)
    assert np.all(d <= 11.0 + 1e-9) and np.all(d >= 11.0 * np.cos(np.pi / 16)) and np.median(d) == pytest.approx(11.0)


def test_prism_legend_names_the_shapes():
    from prism_scenes import prism_scenario

    labels = [h.get_label() for h in scene_legend_handles(prism_scenario())]
    assert labels == ["obstacle", "no-fly zone", "danger band (D + C)", "start", "goal"]
    only = prism_scenario().replace(obstacles=prism_scenario().obstacles[:2], no_fly_zones=())
    assert [h.get_label() for h in scene_legend_handles(only)][0] == "obstacle (polygon)"


def test_hundreds_of_buildings_are_one_collection_per_kind():
    # 300 rectangles: one Poly3DCollection in the 3D view, one filled path and one band in the
    # top view, whatever the count (matplotlib's cost is per artist)
    from helpers import scenario
    from swarmpath.viz.scene import draw_scene_3d, draw_scene_top, new_figure

    blocks = "".join(f"[[obstacles]]\npolygon = [[{x}, {y}], [{x + 6}, {y}], [{x + 6}, {y + 4}], [{x}, {y + 4}]]\n"
                     f"height = {10 + (x + y) % 40}\n"
                     for x in range(-90, 190, 14) for y in range(60, 200, 9))
    s = scenario(blocks)
    assert len(s.prisms) == 20 * 16
    fig = new_figure((10, 5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)
    draw_scene_3d(ax3, s)
    draw_scene_top(ax2, s)
    (col,) = [c for c in ax3.collections if c.get_gid()]
    assert col.get_gid() == "prisms-obstacle"
    assert [p.get_gid() for p in ax2.patches if p.get_gid()] == ["footprints-obstacle", "danger-band-obstacle"]
    fig.canvas.draw()
    assert len(col.get_paths()) == 320 * 5  # 4 walls and a roof each


# --------------------------------------------------------------------------- what the new user saw


def test_a_path_on_the_band_faces_is_inside_the_3d_frame():
    # the paper's IPSOBOA drives waypoints to the box's faces (the band's bottom, x = 0, y = 1000)
    result = swarmpath.plan("static-3", algorithm="ipsoboa", seed=0)
    w = result.waypoints
    b = result.scenario.bounds
    assert np.isclose(w[:, 2].min(), b.z[0])  # on the band's bottom
    fig = plan_figure(result)
    try:
        z0, z1 = fig.axes[0].get_zlim()
        assert z0 <= b.z[0] and z1 >= b.z[1]
        assert z0 <= w[:, 2].min() and w[:, 2].max() <= z1
    finally:
        plt.close(fig)


def test_the_3d_z_limits_widen_to_hold_every_path_point_and_the_band():
    from swarmpath.viz.scene import draw_scene_3d, fit_z, new_figure

    s = load_scenario("static-3")
    fig = new_figure((5, 5))
    ax = fig.add_subplot(projection="3d")
    draw_scene_3d(ax, s)
    before = ax.get_zlim()
    assert before[0] <= s.bounds.z[0] and before[1] >= s.bounds.z[1]
    assert fit_z(ax, s, [np.array([[0.0, 0.0, 100.0], [500.0, 500.0, 120.0]])]) == before  # inside: unchanged
    low, high = fit_z(ax, s, [np.array([[0.0, 0.0, -30.0], [500.0, 500.0, 700.0]])])
    assert low < -30.0 and high > 700.0 and (low, high) == ax.get_zlim()
    assert ax.get_zlim()[0] >= -30.0 - 0.05 * 730 and ax.get_zlim()[1] <= 700.0 + 0.05 * 730  # a little room


def test_terrain_plan_figure_has_a_colour_bar_of_the_ground_heights():
    from swarmpath.terrain import surface_grid

    result = swarmpath.plan("static-3-terrain", seed=0)
    fig = plan_figure(result)
    try:
        r = _boxes(fig)
        bars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
        assert len(bars) == 1
        bar = bars[0]
        assert bar.get_ylabel() == "ground, z up (m)"
        _, _, Z = surface_grid(result.scenario.terrain, result.scenario.bounds)
        lo, hi = bar.get_ylim()
        assert lo <= Z.min() + 1e-6 and hi >= Z.max() - 1e-6  # the contour levels' range spans the ground
        # the top view and the 3D surface share the colour scale the bar shows
        top = fig.axes[1]
        contours = [c for c in top.collections if hasattr(c, "levels")]
        surface = [c for c in fig.axes[0].collections if c.get_cmap() is not None and c.get_array() is not None]
        assert contours and surface
        assert contours[0].norm.vmin == surface[0].norm.vmin and contours[0].norm.vmax == surface[0].norm.vmax
        assert (contours[0].norm.vmin, contours[0].norm.vmax) == (float(Z.min()), float(Z.max()))
        # the bar sits right of the top view and covers no other panel
        others = [ax for ax in fig.axes if ax is not bar]
        assert not any(_overlap(bar.get_tightbbox(r), ax.get_tightbbox(r)) for ax in others if ax is not top)
        assert bar.get_window_extent(r).x0 >= top.get_window_extent(r).x1
    finally:
        plt.close(fig)


def test_infeasible_plan_figure_marks_the_segments_that_collide():
    from swarmpath.viz.paths import bad_segments

    result = swarmpath.plan("static-3", algorithm="pso", population=4, iterations=2, waypoints=4, seed=1)
    assert not result.feasible
    flags = bad_segments(result.scenario, result.waypoints)
    assert flags.any() and not flags.all()
    w = result.waypoints
    fig = plan_figure(result)
    try:
        for ax in fig.axes[:2]:  # the 3D view and the top view
            (line,) = [ln for ln in ax.get_lines() if ln.get_gid() == "bad-segments"]
            xy = np.column_stack(line.get_data_3d()[:2] if hasattr(line, "get_data_3d") else line.get_data())
            drawn = {tuple(np.round(p, 6)) for p in xy if np.all(np.isfinite(p))}
            ends = {tuple(np.round(w[k, :2], 6)) for j in np.flatnonzero(flags) for k in (j, j + 1)}
            assert drawn == ends  # the flagged segments' ends, nothing else
        labels = [t.get_text() for t in fig.legends[0].get_texts()]
        n = int(flags.sum())
        assert labels[-1] == ("segment that collides or leaves the band" if n == 1
                              else "segments that collide or leave the band")
    finally:
        plt.close(fig)
    feasible = swarmpath.plan("static-3", seed=0)
    fig = plan_figure(feasible)
    try:
        assert not [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid() == "bad-segments"]
        assert "collide" not in " ".join(t.get_text() for t in fig.legends[0].get_texts())
    finally:
        plt.close(fig)


def test_segment_polylines_break_between_runs():
    from swarmpath.viz.paths import segment_polylines

    path = np.arange(18, dtype=float).reshape(6, 3)
    pts = segment_polylines(path, [True, True, False, False, True])
    assert np.array_equal(pts[:3], path[:3]) and np.isnan(pts[3]).all() and np.array_equal(pts[4:], path[4:6])
    assert segment_polylines(path, [False] * 5).shape == (0, 3)


def test_flight_figure_explains_the_idwa_reading(tmp_path):
    from swarmpath.viz.flight import flight_figure
    from swarmpath.words import HEADING_ADAPT_WORDS

    flight = make_flight(tmp_path / "flight.json")
    for reading in ("sentence", "formula"):
        fig = flight_figure(dict(flight, local="idwa", heading_adapt=reading))
        try:
            title = fig.axes[0].get_title()
            assert f"idwa ({reading})" in title and HEADING_ADAPT_WORDS[reading] in title
        finally:
            plt.close(fig)
    fig = flight_figure(dict(flight, local="dwa", heading_adapt=None))
    try:
        assert "\n" not in fig.axes[0].get_title()
    finally:
        plt.close(fig)
