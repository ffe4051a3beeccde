"""The report without a browser: per-segment cost, readers and their errors, tables, the command."""

from __future__ import annotations

import json
import re
import sqlite3

import numpy as np
import pytest

from helpers import scenario
from report_fixtures import make_campaign, make_flight
from swarmpath.cli import main
from swarmpath.cost import PathCost
from swarmpath.report import build_report
from swarmpath.dynamic.io import load_flight
from swarmpath.errors import UserError
from swarmpath.report.data import ReportInputError, detect_kind, read_campaign
from swarmpath.viz.html import markdown_tables_html, summary_rows


# --------------------------------------------------------------------------- segment cost


def test_segment_terms_by_hand():
    # one obstacle at (50, 15), R = 5: r_in = D + R = 6, r_out = C + D + R = 16 (D = 1, C = 10)
    s = scenario('[[obstacles]]\ncenter = [50, 15]\nradius = 5\nheight = 100\n', start=(0, 0, 50),
                 goal=(100, 100, 50))
    path = np.array([[0, 0, 50], [100, 0, 50], [100, 100, 50]], dtype=float)
    seg = PathCost(s, waypoints=1).segment_terms(path)
    np.testing.assert_allclose(seg.length, [100.0, 100.0])
    # segment 0 passes 15 m from the axis: threat r_out - d = 16 - 15 = 1; segment 1 is 50 m away: 0
    np.testing.assert_allclose(seg.threat, [1.0, 0.0])
    assert seg.feasible.tolist() == [True, True]
    # moved to 4 m from the axis, segment 0 collides (d <= r_in) and segment 1 does not
    seg = PathCost(s, waypoints=1).segment_terms(path + [0, 11, 0])
    assert seg.feasible.tolist() == [False, True]


def test_segment_terms_add_up_to_the_path_length_and_threat():
    from swarmpath.planner import plan

    r = plan("static-3", algorithm="pso", seed=3, population=8, iterations=4, waypoints=5)
    seg = PathCost(r.scenario, waypoints=5).segment_terms(r.waypoints)
    assert seg.length.shape == (6,)
    assert seg.length.sum() == pytest.approx(r.cost.length, rel=1e-12)
    assert seg.threat.sum() == pytest.approx(r.cost.threat, rel=1e-12)


# --------------------------------------------------------------------------- campaign


def test_summary_rows_by_hand():
    rows = [
        {"status": "ok", "cost_total": 3.0, "path_length": 10.0, "feasible": True},
        {"status": "ok", "cost_total": 1.0, "path_length": 20.0, "feasible": False},
        {"status": "ok", "cost_total": 2.0, "path_length": 30.0, "feasible": True},
        {"status": "failed", "cost_total": None, "path_length": None, "feasible": None},
    ]
    # costs 1, 2, 3: best 1, mean 2, sample std sqrt(((1-2)^2 + 0 + (3-2)^2) / 2) = 1, worst 3
    assert summary_rows(rows) == [4, 1, 1.0, 2.0, 1.0, 3.0, "2/3", 20.0]


def test_stats_rows_by_hand():
    from swarmpath.viz.html import stats_rows

    def runs(costs):
        return [{"status": "ok", "cost_total": c} for c in costs]

    rows = stats_rows({"ipsoboa": runs([1, 2, 3, 4]), "pso": runs([5, 6, 7, 8]), "boa": runs([2.5, 3.5, 0.5, 9])})
    by = {r[0]: r for r in rows}
    assert by["ipsoboa"][1:] == [4, 2.5, None, "reference"]
    # exact two-sided U test, 4 against 4 with no overlap: 2 of C(8, 4) = 70 orderings are as extreme
    assert by["pso"][3] == pytest.approx(2 / 70) and by["pso"][4] == "worse"
    assert by["boa"][2] == 3.0 and by["boa"][4] == "no significant difference"
    # without IPSOBOA the reference is the lowest median
    assert stats_rows({"pso": runs([5, 6, 7]), "boa": runs([1, 2, 3])})[0][4] == "reference"


def test_one_algorithm_with_two_settings_is_shown_twice():
    from swarmpath.viz.html import campaign_groups

    rows = [{"scenario": "s", "algorithm": "pso", "settings_hash": h, "run": 0, "status": "ok"}
            for h in ("abcdef123", "987654zzz")]
    rows.append({"scenario": "s", "algorithm": "boa", "settings_hash": "abcdef123", "run": 0, "status": "ok"})
    groups = campaign_groups(rows)
    assert sorted(groups["s"]) == ["boa", "pso (987654)", "pso (abcdef)"]


def test_read_campaign_decodes_rows_and_scenarios(tmp_path):
    folder, results = make_campaign(tmp_path / "results", runs=2)
    c = read_campaign(folder)
    assert set(c.scenarios) == {"static-1"} and c.scenarios["static-1"].name == "static-1"
    assert len(c.rows) == 4 and sum(r["status"] == "failed" for r in c.rows) == 1
    ok = [r for r in c.rows if r["status"] == "ok" and r["algorithm"] == "ipsoboa"]
    np.testing.assert_array_equal(ok[0]["waypoints"], results[("static-1", "ipsoboa")][0].waypoints)
    np.testing.assert_array_equal(ok[1]["curve"], results[("static-1", "ipsoboa")][1].curve)
    assert c.summary_md is None and read_campaign(folder / "runs.sqlite").db == folder / "runs.sqlite"


def test_campaign_page_best_paths_and_embedded_markdown(tmp_path):
    folder, results = make_campaign(tmp_path / "results", algorithms=("pso", "ipsoboa", "boa"), runs=3)
    (folder / "summary.md").write_text("# Summary\n\n| algorithm | mean |\n|---|---:|\n| pso | 1.5 |\n")
    html = build_report(None, folder)
    for a in ("pso", "ipsoboa", "boa"):
        best = int(np.argmin([r.cost.total for r in results[("static-1", a)]]))
        assert f'"name":"{a} (run {best})"' in html
    assert "<td>pso</td><td>1.5</td>" in html
    assert html.count("plotly.js v") == 1 and not re.search(r'<script[^>]+src="(https?:)?//', html)


def test_markdown_tables_html():
    out = markdown_tables_html("## Ranks\ntext <b>\n\n| a | b |\n|:--|--:|\n| x | 1 |\n| y | 2 |\n")
    assert "<h4>Ranks</h4>" in out and "<p>text &lt;b&gt;</p>" in out
    assert "<thead><tr><th>a</th><th>b</th></tr></thead>" in out
    assert "<tr><td>x</td><td>1</td></tr><tr><td>y</td><td>2</td></tr>" in out


def _bad_db(tmp_path, sql):
    folder, _ = make_campaign(tmp_path / "results", runs=1, algorithms=("pso",), failed=0)
    con = sqlite3.connect(folder / "runs.sqlite")
    con.executescript(sql)
    con.commit()
    con.close()
    return folder


@pytest.mark.parametrize("sql, expected", [
    ("ALTER TABLE runs DROP COLUMN curve;", "runs.curve: missing column"),
    ("UPDATE runs SET curve = '[1, 2';", "runs[static-1/pso/run 0].curve: not valid JSON"),
    ("UPDATE runs SET waypoints = '[[1, 2]]';", "runs[static-1/pso/run 0].waypoints: expected a list"),
    ("UPDATE runs SET status = 'done';", "runs[static-1/pso/run 0].status: expected 'ok' or 'failed'"),
    ("DELETE FROM scenarios;", "runs[static-1/pso/run 0].scenario: 'static-1' is not in table scenarios"),
    ("UPDATE scenarios SET toml = 'name = [';", "scenarios[static-1].toml: malformed TOML"),
    ("DROP TABLE scenarios;", "table scenarios: missing"),
    ("UPDATE runs SET status = 'failed';", "no finished run"),
])
def test_bad_campaign_exit_2_one_line_no_file(tmp_path, capsys, sql, expected):
    folder = _bad_db(tmp_path, sql)
    out = tmp_path / "campaign.html"
    assert main(["report", str(folder), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0] and "runs.sqlite" in err[0], err
    assert not out.exists() and [p.name for p in tmp_path.iterdir()] == ["results"]


def test_folder_without_runs_sqlite(tmp_path, capsys):
    assert main(["report", str(tmp_path), "-o", str(tmp_path / "x.html")]) == 2
    assert "runs.sqlite: missing" in capsys.readouterr().err
    assert not (tmp_path / "x.html").exists()


# --------------------------------------------------------------------------- flight


def test_load_flight_returns_the_file_as_written(tmp_path):
    data = make_flight(tmp_path / "flight.json")
    f = load_flight(tmp_path / "flight.json")
    assert f == json.loads(json.dumps(data))
    # the fixture is physically consistent: speed 10 m/s between samples, contact at the collision time
    xyz, t = np.array(f["drones"][1]["trajectory"]["xyz"]), np.array(f["drones"][1]["trajectory"]["t"])
    np.testing.assert_allclose(np.linalg.norm(np.diff(xyz, axis=0), axis=1) / np.diff(t), 10.0, rtol=1e-9)
    sphere = f["moving_obstacles"][0]
    k = int(np.searchsorted(sphere["t"], t[-1]))
    assert np.linalg.norm(xyz[-1] - np.array(sphere["xyz"][k])) <= sphere["radius"] + 0.5


def _edit(obj, dotted, value):
    keys = dotted.split(".")
    for k in keys[:-1]:
        obj = obj[int(k)] if k.isdigit() else obj[k]
    last = keys[-1]
    if value is KeyError:
        del obj[last]
    else:
        obj[int(last) if last.isdigit() else last] = value


@pytest.mark.parametrize("field, value, expected", [
    ("format", "swarmpath.flight/9", "format: "),
    ("drones", [], "drones: expected a non-empty list"),
    ("drones.0.trajectory.xyz", [[0, 0, 0]], "drones[0].trajectory.xyz: 1 points for"),
    ("drones.1.trajectory.t", [0.0, 0.2, 0.1], "drones[1].trajectory.t: times must not decrease"),
    ("drones.0.status", "landed", "drones[0].status: expected one of success, collision, timeout"),
    ("drones.0.global_path", KeyError, "drones[0].global_path: missing"),
    ("moving_obstacles.0.radius", -1, "moving_obstacles[0].radius: expected a positive number"),
    ("scenario_definition", "name = [", "scenario_definition: malformed TOML"),
    ("drones.0.success", False, "drones[0].success: expected true for status 'success'"),
    ("drones.0.trajectory.v", [10.0], "drones[0].trajectory.v: 1 values for"),
    ("drones.1.collision", {"with": "x"}, "drones[1].collision: expected null or"),
    ("drones.0.cycle_ms", KeyError, "drones[0].cycle_ms: missing"),
    ("drones.0.flown_length", "far", "drones[0].flown_length: expected a finite number"),
    ("drones.0.idwa_differs", {"cycles": -1, "decisions": 3, "fraction": 0.0}, "drones[0].idwa_differs.cycles"),
    ("time_limit", KeyError, "time_limit: missing"),
    ("moving_obstacles.0.t", [0.0, 0.1], "moving_obstacles[0].xyz: "),
])
def test_bad_flight_exit_2_one_line_no_file(tmp_path, capsys, field, value, expected):
    data = make_flight(tmp_path / "flight.json")
    _edit(data, field, value)
    src = tmp_path / "flight.json"
    src.write_text(json.dumps(data))
    out = tmp_path / "flight.html"
    assert main(["report", str(src), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0] and str(src) in err[0], err
    assert not out.exists()


def test_flight_page_frames_follow_the_sphere(tmp_path):
    from swarmpath.viz.html import flight_figure

    data = make_flight(tmp_path / "flight.json")
    fig = flight_figure(load_flight(tmp_path / "flight.json"), max_frames=50)
    # 36.1 s at dt = 0.1: a stride of ceil(361 / 49) = 8 samples, frames at 0, 0.8, ..., 36.8 s
    times = [float(fr.name) for fr in fig.frames]
    assert len(times) == 47 and times[1] == pytest.approx(0.8) and times[-1] == pytest.approx(36.8)
    assert [s.label for s in fig.layout.sliders[0].steps][:2] == ["0", "0.8"]
    # the sphere (radius 30) goes from (200, 200) northwards at 10 m/s: at 8 s its centre is y = 280,
    # so its mesh spans y in [250, 310]
    sphere = fig.frames[10].data[1]
    assert min(sphere.y) == pytest.approx(250.0) and max(sphere.y) == pytest.approx(310.0)
    assert max(sphere.x) - min(sphere.x) == pytest.approx(60.0, rel=0.02)


def test_flight_page_table_has_the_idwa_count(tmp_path):
    data = make_flight(tmp_path / "flight.json")
    page = build_report(None, tmp_path / "flight.json")
    n = len(data["drones"][0]["trajectory"]["t"]) - 1
    assert "<th>IDWA differs from DWA (cycles)</th>" in page
    assert f"<td>3 / {n} ({300 / n:.1f} %)</td>" in page
    # a flight dict in memory is checked like a file
    data["drones"][0]["status"] = "landed"
    with pytest.raises(UserError, match=r"<flight>: drones\[0\]\.status"):
        build_report("flight", data)


# --------------------------------------------------------------------------- command


def test_detect_kind(tmp_path):
    from swarmpath.planner import plan

    plan("static-1", algorithm="pso", population=8, iterations=2, waypoints=3).save(tmp_path / "p.json")
    make_flight(tmp_path / "f.json")
    folder, _ = make_campaign(tmp_path / "results", runs=1, algorithms=("pso",), failed=0)
    assert [detect_kind(tmp_path / n) for n in ("p.json", "f.json", "results")] == ["plan", "flight", "campaign"]
    (tmp_path / "x.json").write_text('{"format": "other"}')
    with pytest.raises(ReportInputError, match=r"x\.json: format: expected"):
        detect_kind(tmp_path / "x.json")


def test_report_command_plan_default_output_and_overwrite(tmp_path, capsys):
    assert main(["plan", "static-1", "-a", "pso", "-N", "8", "-T", "3", "-n", "3", "--out", str(tmp_path),
                 "--no-figure"]) == 0
    assert main(["report", str(tmp_path / "plan.json")]) == 0
    html = (tmp_path / "plan.html").read_text()
    assert html.startswith("<!DOCTYPE html>") and html.count("Plotly.newPlot") == 2
    assert '"name":"pso"' in html and "segment 0-1: length" in html
    # a later failure leaves the page as it was, and no temporary file behind
    (tmp_path / "plan.json").write_text("{")
    assert main(["report", str(tmp_path / "plan.json")]) == 2
    assert (tmp_path / "plan.html").read_text() == html
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.html", "plan.json"]


def test_plan_html_option(tmp_path, capsys):
    html = tmp_path / "page.html"
    assert main(["plan", "static-1", "-a", "pso", "-N", "8", "-T", "3", "-n", "3", "--out", str(tmp_path / "o"),
                 "--no-figure", "--html", str(html)]) == 0
    assert html.read_text().count("Plotly.newPlot") == 2
    capsys.readouterr()
    (tmp_path / "dir").mkdir()
    assert main(["plan", "static-1", "--out", str(tmp_path / "o2"), "--html", str(tmp_path / "dir")]) == 2
    assert "--html" in capsys.readouterr().err and not (tmp_path / "o2").exists()


def test_report_missing_input(tmp_path, capsys):
    assert main(["report", str(tmp_path / "nope.json"), "-o", str(tmp_path / "a.html")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nope.json: no such file" in err[0]


# --------------------------------------------------------------------------- polygon volumes


def _triangles(trace):
    """A Mesh3d's triangles as (T, 3, 3) corner coordinates and the hover text of each vertex."""
    P = np.stack([np.asarray(trace.x, float), np.asarray(trace.y, float), np.asarray(trace.z, float)], axis=1)
    ijk = np.stack([np.asarray(trace.i), np.asarray(trace.j), np.asarray(trace.k)], axis=1)
    return P[ijk], ijk, np.asarray(trace.hovertext, dtype=object)


def _area3(t):
    return 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)


def test_prism_meshes_cover_the_footprints_and_hover_names_each_volume():
    # per volume (its vertices found by its hover text): the flat triangles at the roof add up
    # to the footprint's area (shapely's, holes subtracted), those at the floor too when it
    # floats, and the walls to perimeter x height (hand-counted in prism_scenes)
    from html import escape as html_escape

    from prism_scenes import AREAS, prism_scenario
    from swarmpath.viz.html_base import scene_traces

    s = prism_scenario()
    traces = scene_traces(s)
    assert [t.name for t in traces] == ["obstacles", "no-fly zones", "flight band", "start", "goal"]
    # band 40-60: the drawn space is 0 to 66 (1.1 h_max); a zone without a floor starts at 0
    expected = {  # label -> (bottom, top, floor drawn, perimeter)
        'obstacles[0] way/1 "Courtyard"': (0.0, 30.0, False, 320.0),
        "obstacles[1]": (5.0, 25.0, True, 200.0),
        'no_fly_zones[0] "Zone A"': (45.0, 55.0, True, 200.0),
        "no_fly_zones[1]": (0.0, 66.0, False, 280.0),
    }
    prisms = {s.volume_label(v): i for i, v in enumerate(s.volumes) if i in AREAS}
    checked = []
    for trace in traces[:2]:
        tri, ijk, hover = _triangles(trace)
        for label, (lo, hi, floor, perimeter) in expected.items():
            mine = np.array([f"<b>{html_escape(label)}</b>" in str(h) for h in hover])
            if not mine.any():
                continue
            assert "polygon" in next(str(h) for h in hover[mine])
            own = mine[ijk].all(axis=1)
            assert own.sum() == mine[ijk].any(axis=1).sum()  # no triangle joins two volumes
            t = tri[own]
            z = t[..., 2]
            flat = (z.max(axis=1) == z.min(axis=1))
            roof = flat & (z[:, 0] == hi)
            bottom = flat & (z[:, 0] == lo)
            area = s.volumes[prisms[label]].shapely().area
            assert area == AREAS[prisms[label]]
            assert _area3(t[roof]).sum() == pytest.approx(area, rel=1e-12)
            assert _area3(t[bottom]).sum() == (pytest.approx(area, rel=1e-12) if floor else 0.0)
            walls = ~flat
            assert _area3(t[walls]).sum() == pytest.approx(perimeter * (hi - lo), rel=1e-12)
            assert walls.sum() == 2 * len(s.volumes[prisms[label]].edges)
            checked.append(label)
    assert sorted(checked) == sorted(expected)
    # the cylinder with a floor is hovered with its extent; the courtyard's name is on its vertices
    hover = [str(h) for h in traces[0].hovertext]
    assert any("obstacles[2]</b><br>obstacle (cylinder), from 20 m to 35 m" in h for h in hover)
    assert any("&quot;Courtyard&quot;</b><br>obstacle (polygon), from the ground to 30 m" in h for h in hover)


def test_footprint_triangles_without_constrained_delaunay(monkeypatch):
    # the fallback (shapely < 2.1): pieces without holes, each cut by ear clipping; the triangles
    # cover the footprint exactly (their union is the footprint, their areas add up to it)
    import shapely

    from prism_scenes import prism_scenario
    from swarmpath.airspace.footprints import triangles

    s = prism_scenario()
    with_cdt = triangles(s.prisms)
    monkeypatch.delattr(shapely, "constrained_delaunay_triangles", raising=False)
    for p, tri, ref in zip(s.prisms, triangles(s.prisms), with_cdt):
        polys = shapely.polygons(np.concatenate([tri, tri[:, :1]], axis=1))
        assert np.all(shapely.area(polys) > 0)
        assert shapely.area(polys).sum() == pytest.approx(p.shapely().area, rel=1e-12)
        assert shapely.union_all(polys).symmetric_difference(p.shapely()).area < 1e-9
        assert shapely.area(shapely.polygons(np.concatenate([ref, ref[:, :1]], axis=1))).sum() == \
            pytest.approx(p.shapely().area, rel=1e-12)


def test_plan_page_with_prisms(tmp_path):
    from prism_scenes import prism_scenario
    from swarmpath.planner import PlanResult

    s = prism_scenario()
    w = np.array([[0.0, 0.0, 50.0], [50.0, -10.0, 50.0], [100.0, 0.0, 50.0]])
    cost = PathCost(s, waypoints=1)
    result = PlanResult(scenario=s, algorithm="hand", params={}, seed=0, waypoints=w,
                        cost=cost.breakdown_of_path(cost.from_enu(w)), curve=np.array([1.0]), evaluations=0,
                        seconds=0.0)
    page = build_report("plan", result)
    assert page.count('"type":"mesh3d"') >= 3  # obstacles, zones, band
    assert "&quot;Courtyard&quot;" in page and "Zone A" in page


# --------------------------------------------------------------------------- what the new user saw


def _hand_plan(name, waypoints):
    from swarmpath.planner import PlanResult
    from swarmpath.scenario import load_scenario

    s = load_scenario(name)
    w = np.asarray(waypoints, dtype=float)
    cost = PathCost(s, waypoints=len(w) - 2)
    return PlanResult(scenario=s, algorithm="hand", params={"population": 30, "iterations": 200}, seed=0,
                      waypoints=w, cost=cost.breakdown_of_path(cost.from_enu(w)), curve=np.array([2.0, 1.0]),
                      evaluations=0, seconds=0.0)


def _figures(page: str) -> dict:
    """The page's figures as plotly JSON: {div id: {"data": [...], "layout": {...}}}."""
    figs = {}
    for m in re.finditer(r'Plotly\.newPlot\(\s*"([^"]+)",\s*(\[.*?\]),\s*(\{.*?\}),\s*\{"displaylogo"', page, re.S):
        figs[m.group(1)] = {"data": json.loads(m.group(2)), "layout": json.loads(m.group(3))}
    return figs


def test_page_camera_looks_from_where_the_path_is_not_hidden():
    from swarmpath.viz.camera import DEFAULT_EYE, KEEP_DEFAULT, _direction, _samples, hidden_fraction, scene_grid
    from swarmpath.viz.html_base import _z_range, _z_top

    # static-3's auto path threads between cylinders taller than the band: from the default eye it is
    # mostly hidden; the page's eye hides at most KEEP_DEFAULT of it, measured the same way
    result = swarmpath_plan("static-3")
    scene = _figures(build_report("plan", result))["plan-3d"]["layout"]["scene"]
    eye = scene["camera"]["eye"]
    s = result.scenario
    box = (tuple(scene["xaxis"]["range"]), tuple(scene["yaxis"]["range"]), tuple(scene["zaxis"]["range"]))
    aspect = tuple(scene["aspectratio"][k] for k in "xyz")
    spans = [hi - lo for lo, hi in box]
    grid = scene_grid(s, 0.0, _z_top(s))
    points = _samples([result.waypoints])
    hidden = hidden_fraction(grid, points, _direction((eye["x"], eye["y"], eye["z"]), spans, aspect), box)
    default = hidden_fraction(grid, points, _direction(DEFAULT_EYE, spans, aspect), box)
    assert default > KEEP_DEFAULT and hidden <= KEEP_DEFAULT
    assert _z_range(s) == tuple(box[2])
    # a path in the open, in front of the obstacles, keeps the default eye (moved back a little)
    open_path = _hand_plan("static-3", [[200, 100, 150], [150, 50, 150], [100, 20, 150], [60, 10, 150]])
    eye = _figures(build_report("plan", open_path))["plan-3d"]["layout"]["scene"]["camera"]["eye"]
    ratio = np.array([eye["x"], eye["y"], eye["z"]]) / np.array(DEFAULT_EYE)
    assert np.allclose(ratio, ratio[0]) and 1.0 <= ratio[0] < 1.2


def swarmpath_plan(name, **kw):
    import swarmpath

    return swarmpath.plan(name, seed=0, **kw)


def test_page_z_axis_holds_the_band_and_every_path_point():
    # a hand path that dips below the scene's drawn floor (0) and climbs over its top (1.1 h_max)
    result = _hand_plan("static-3", [[200, 100, 150], [300, 50, -40], [700, 900, 400], [800, 800, 150]])
    z0, z1 = _figures(build_report("plan", result))["plan-3d"]["layout"]["scene"]["zaxis"]["range"]
    assert z0 < -40 and z1 > 400
    b = result.scenario.bounds
    inside = _hand_plan("static-3", [[200, 100, 150], [300, 50, b.z[0]], [700, 900, b.z[1]], [800, 800, 150]])
    z0, z1 = _figures(build_report("plan", inside))["plan-3d"]["layout"]["scene"]["zaxis"]["range"]
    assert (z0, z1) == (0.0, pytest.approx(1.1 * b.z[1]))  # as before: the band is inside the drawn space


def test_infeasible_plan_page_marks_the_segments_that_collide():
    from swarmpath.viz.paths import bad_segments

    result = swarmpath_plan("static-3", algorithm="pso", population=4, iterations=2, waypoints=4)
    assert not result.feasible
    flags = bad_segments(result.scenario, result.waypoints)
    page = build_report("plan", result)
    data = _figures(page)["plan-3d"]["data"]
    # the scene's 7 traces, the path, then its segments that collide or leave the band
    assert len(data) == 9 and data[7]["name"] == "pso"
    bad = data[8]
    assert bad["name"] == (f"{int(flags.sum())} segments collide or leave the band" if flags.sum() > 1
                           else f"segment {int(np.flatnonzero(flags)[0])}-{int(np.flatnonzero(flags)[0]) + 1} "
                                "collides or leaves the band")
    assert bad["legendgroup"] == "pso"
    pts = {(x, y, z) for x, y, z in zip(bad["x"], bad["y"], bad["z"]) if x is not None}
    w = result.waypoints
    assert pts == {tuple(w[k]) for j in np.flatnonzero(flags) for k in (j, j + 1)}
    assert "<b>infeasible</b>" in page
    feasible = build_report("plan", swarmpath_plan("static-3"))
    assert len(_figures(feasible)["plan-3d"]["data"]) == 8 and "<b>infeasible</b>" not in feasible


def test_titles_sit_below_the_toolbar_and_axes_make_room_for_their_labels(tmp_path):
    from swarmpath.viz.html_base import MODEBAR_PX, TITLE_TOP

    folder, _ = make_campaign(tmp_path / "results", runs=2, algorithms=("pso",), failed=0)
    pages = [build_report("plan", swarmpath_plan("static-1")), build_report("campaign", folder)]
    make_flight(tmp_path / "flight.json")
    pages.append(build_report(None, tmp_path / "flight.json"))
    seen = 0
    for page in pages:
        for div, fig in _figures(page).items():
            layout = fig["layout"]
            title = layout.get("title", {})
            if not title.get("text"):
                continue
            seen += 1
            assert title["yref"] == "container" and title["y"] == 1 and title["yanchor"] == "top", div
            assert title["pad"]["t"] >= MODEBAR_PX and layout["margin"]["t"] >= TITLE_TOP, div
            if "scene" not in layout:
                assert layout["xaxis"]["automargin"] and layout["yaxis"]["automargin"], div
    assert seen >= 6


def test_header_settings_are_in_a_collapsible_block(tmp_path):
    page = build_report("plan", swarmpath_plan("static-1"))
    header = page[page.index("<h1>"):page.index('<div id="plan-3d"')]
    assert '<details class="meta settings"><summary>settings of auto</summary>' in header
    assert "evaluations = 1000" in header[header.index("<details"):]  # inside the block
    assert "evaluations = 1000" not in header[:header.index("<details")]
    make_flight(tmp_path / "flight.json")
    page = build_report(None, tmp_path / "flight.json")
    assert "<h2>Settings</h2>" not in page
    block = page[page.index("<details"):page.index("</details>")]
    assert "settings of the flight" in block and "dt 0.1 s" in block and "&quot;population&quot;: 8" in block


def test_flight_page_explains_the_idwa_reading(tmp_path):
    from swarmpath.words import HEADING_ADAPT_WORDS

    data = make_flight(tmp_path / "flight.json")
    for reading in ("sentence", "formula"):
        page = build_report("flight", dict(data, local="idwa", heading_adapt=reading))
        m = re.search(r'local idwa \(<abbr title="([^"]+)">' + reading + r"</abbr>: ([^)]+)\)", page)
        assert m, reading
        assert "docs/model.md §4.4" in m.group(1) and reading in m.group(1)
        assert m.group(2) == HEADING_ADAPT_WORDS[reading]
    page = build_report("flight", dict(data, local="dwa", heading_adapt=None))
    assert "local dwa ·" in page and "<abbr" not in page


def test_pages_count_in_words(tmp_path):
    folder, _ = make_campaign(tmp_path / "results", runs=1, algorithms=("pso",), failed=0)
    page = build_report("campaign", folder)
    assert "1 static run from" in page and "1 static runs" not in page
    folder, _ = make_campaign(tmp_path / "more", runs=2, algorithms=("pso",), failed=0)
    assert "2 static runs from" in build_report("campaign", folder)


def test_plotly_js_external_writes_it_once_beside_the_pages(tmp_path, capsys):
    from swarmpath.viz.html_base import plotly_js_source

    assert main(["plan", "static-1", "-a", "pso", "-N", "8", "-T", "3", "-n", "3", "--out", str(tmp_path),
                 "--no-figure"]) == 0
    capsys.readouterr()
    inline = tmp_path / "inline.html"
    assert main(["report", str(tmp_path / "plan.json"), "-o", str(inline)]) == 0  # the default: self-contained
    assert plotly_js_source() in inline.read_text() and not (tmp_path / "plotly.min.js").exists()
    capsys.readouterr()
    page = tmp_path / "pages" / "plan.html"
    assert main(["report", str(tmp_path / "plan.json"), "-o", str(page), "--plotly-js", "external"]) == 0
    assert capsys.readouterr().out.splitlines() == [f"wrote {tmp_path / 'pages' / 'plotly.min.js'}", f"wrote {page}"]
    text = page.read_text()
    assert '<script type="text/javascript" src="plotly.min.js" charset="utf-8"></script>' in text
    assert plotly_js_source()[:2000] not in text and len(text) < len(inline.read_text()) / 10
    assert (tmp_path / "pages" / "plotly.min.js").read_text() == plotly_js_source()
    # a folder where plotly.min.js would go: refused before anything is written
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "plotly.min.js").mkdir()
    assert main(["report", str(tmp_path / "plan.json"), "-o", str(tmp_path / "bad" / "p.html"),
                 "--plotly-js", "external"]) == 2
    assert "--plotly-js external" in capsys.readouterr().err and not (tmp_path / "bad" / "p.html").exists()
    assert main(["report", str(tmp_path / "plan.json"), "-o", str(tmp_path / "plotly.min.js"),
                 "--plotly-js", "external"]) == 2
