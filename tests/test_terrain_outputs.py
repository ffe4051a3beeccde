"""Terrain through the whole tool: plans on the terrain scenarios, their figures and pages,
the export's absolute altitudes, flights that report their ground clearance."""

from __future__ import annotations

import json

import numpy as np
import pytest

from swarmpath import plan
from swarmpath.cost import PathCost
from swarmpath.scenario import load_scenario, parse_scenario

RAMP = """
name = "ramp"
[bounds]
x = [0, 300]
y = [0, 300]
z = [30, 90]
[[missions]]
start = [20, 150, 60]
goal = [280, 150, 60]
[[obstacles]]
center = [150, 150]
radius = 20
height = 100
[terrain]
file = "ramp.npy"
cell_size = 10.0
origin = [0, 0]
"""


def ramp(tmp_path):
    # ground rising 0.3 m per metre east, plus a 40 m tent-shaped hill at (150, 100)
    x = 10.0 * np.arange(31)
    grid = np.tile(0.3 * x, (31, 1))
    grid[10, 15] += 40.0
    np.save(tmp_path / "ramp.npy", grid)
    return parse_scenario(RAMP, source="ramp.toml", base=tmp_path)


@pytest.mark.parametrize("name", ["static-1-terrain", "spso"])
def test_auto_plans_a_feasible_path_over_terrain(name):
    r = plan(name, seed=0, evaluations=400)
    cost = PathCost(r.scenario)
    assert r.feasible
    # plan.json's waypoints are ENU; back in the altitude reference they are inside the band
    ref = cost.from_enu(r.waypoints)
    lo, hi = r.scenario.bounds.z
    assert np.all(ref[:, 2] >= lo - 1e-9) and np.all(ref[:, 2] <= hi + 1e-9)
    # the lowest height above the ground, checked by an independent dense sampling (every 0.5 m)
    t = np.linspace(0.0, 1.0, 2001)[:, None]
    low = min(float(np.min((a + t * (b - a))[:, 2] - r.scenario.ground(*(a + t * (b - a))[:, :2].T)))
              for a, b in zip(r.waypoints[:-1], r.waypoints[1:]))
    assert r.cost.min_ground_clearance == pytest.approx(low, abs=0.5)
    if r.scenario.cost.model == "paper":
        assert low >= r.scenario.drone.diameter + r.scenario.ground_clearance - 1e-9


def test_plan_json_carries_the_ground_and_reads_back(tmp_path):
    r = plan("static-2-terrain", seed=1, evaluations=300)
    data = r.to_dict()
    assert data["altitude_reference"] == "ground" and len(data["ground"]) == r.waypoints.shape[0]
    assert data["waypoints"][0][2] == pytest.approx(150.0 + data["ground"][0])  # start: 150 m above the ground
    path = r.save(tmp_path / "plan.json")
    from swarmpath.planner import load_plan

    back = load_plan(path)
    assert back.cost.total == pytest.approx(r.cost.total, rel=1e-12) and back.feasible == r.feasible
    flat = plan("static-2", seed=1, evaluations=300).to_dict()
    assert "ground" not in flat and "altitude_reference" not in flat  # flat plans unchanged


def test_figures_and_pages_draw_the_terrain(tmp_path):
    from swarmpath.report import write_report
    from swarmpath.viz.plan import plan_figure

    r = plan("static-1-terrain", seed=0, evaluations=200)
    fig = plan_figure(r)
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]  # and the ground's colour bar
    titles = [ax.get_title() for ax in panels]
    assert len(panels) == 4 and len(fig.axes) == 5 and any(t.startswith("altitude profile") for t in titles)
    flat = plan_figure(plan("static-1", seed=0, evaluations=200))
    assert len(flat.axes) == 3
    page = write_report("plan", r, tmp_path / "plan.html").read_text()
    assert '"type":"surface"' in page.replace(" ", "") and "altitude profile" in page
    from swarmpath.viz.html import scene_traces

    names = [t.name for t in scene_traces(r.scenario)]
    assert names[0] == "terrain" and "flight band" in names


def test_export_over_terrain_writes_absolute_altitudes(tmp_path):
    from swarmpath.export import export_plan

    r = plan("static-1-terrain", seed=0, evaluations=200)
    s = r.scenario
    export_plan(r, "qgc", tmp_path / "p.plan")
    qgc = json.loads((tmp_path / "p.plan").read_text())
    items = qgc["mission"]["items"]
    assert {i["frame"] for i in items} == {0} and {i["AltitudeMode"] for i in items} == {2}
    assert qgc["mission"]["globalPlanAltitudeMode"] == 2
    z = r.waypoints[:, 2]
    assert [i["Altitude"] for i in items] == pytest.approx((s.origin.alt + z).tolist())
    assert [i["params"][6] for i in items] == pytest.approx((s.origin.alt + z).tolist())
    # home on the ground under the start: origin alt + ground there
    ground0 = float(s.ground(r.waypoints[0, 0], r.waypoints[0, 1]))
    assert qgc["mission"]["plannedHomePosition"][2] == pytest.approx(s.origin.alt + ground0)
    export_plan(r, "wpl", tmp_path / "p.waypoints")
    rows = [line.split("\t") for line in (tmp_path / "p.waypoints").read_text().splitlines()[1:]]
    assert {row[2] for row in rows} == {"0"}
    assert [float(row[10]) for row in rows[1:]] == pytest.approx((s.origin.alt + z).tolist())
    # the flat geo-example keeps its relative frame
    export_plan(plan("geo-example", seed=0, evaluations=200), "qgc", tmp_path / "g.plan")
    assert {i["frame"] for i in json.loads((tmp_path / "g.plan").read_text())["mission"]["items"]} == {3}


def test_flight_over_terrain_checks_and_reports_ground_clearance(tmp_path):
    from swarmpath.dynamic.simulate import fly

    s = ramp(tmp_path)
    r = plan(s, seed=0, evaluations=300)
    assert r.feasible
    flight = fly(s, [r.waypoints])
    d = flight["drones"][0]
    xyz = np.array(d["trajectory"]["xyz"])
    above = xyz[:, 2] - s.ground(xyz[:, 0], xyz[:, 1])
    assert d["min_ground_clearance"] == pytest.approx(float(above.min()))
    assert d["status"] == "success" and d["min_ground_clearance"] > 0.5 * s.drone.diameter
    # the drone starts at its ENU start: 60 m above the ground there
    assert xyz[0, 2] == pytest.approx(60.0 + float(s.ground(20, 150)))
    # a global path through the hill, with no room to climb (origin reference, a band that ends
    # below the hill's top): the drone cannot pass; it never goes below the ground
    text = (RAMP.replace("z = [30, 90]", "z = [5, 130]").replace("start = [20, 150, 60]", "start = [20, 100, 20]")
            .replace("goal = [280, 150, 60]", "goal = [280, 100, 100]").replace("height = 100", "height = 1")
            .replace("center = [150, 150]", "center = [150, 250]") + 'altitude_reference = "origin"\n')
    low = parse_scenario(text, source="low.toml", base=tmp_path)
    straight = np.linspace([20, 100, 20], [280, 100, 100], 12)
    f2 = fly(low, [straight])["drones"][0]
    xyz = np.array(f2["trajectory"]["xyz"])
    assert f2["min_ground_clearance"] == pytest.approx(float(np.min(xyz[:, 2] - low.ground(xyz[:, 0], xyz[:, 1]))))
    if f2["status"] == "collision":
        assert f2["collision"]["with"] == "terrain" and f2["min_ground_clearance"] < 0.5 * low.drone.diameter
    else:
        assert f2["min_ground_clearance"] >= 0.5 * low.drone.diameter


def test_route_seeds_follow_the_terrain():
    from swarmpath.routes import seed_routes

    cost = PathCost("static-2-terrain")
    routes = seed_routes(cost)
    assert routes.paths.shape[0] > 0
    z = routes.paths[:, 1:-1, 2]  # above the ground: the cruise altitudes, one per flat route
    flat_profile = np.array(["flat" in label for label in routes.labels])
    assert flat_profile.any()
    assert set(np.unique(np.round(z[flat_profile], 6))) <= {150.0, 249.0}
    # the others ramp from the start's and to the goal's height above ground, inside the band
    assert np.all((z >= cost.h_min) & (z <= cost.h_max))
    flat = seed_routes(PathCost("static-2"))
    assert set(np.unique(np.round(flat.paths[:, 1:-1, 2], 6))) == {150.0}  # unchanged without terrain
    # over terrain in ENU z ("origin"), each waypoint is lifted above the ground of its legs
    s = load_scenario("static-2-terrain")
    import dataclasses

    top = float(s.terrain.heights.max())
    o = dataclasses.replace(
        s, terrain=dataclasses.replace(s.terrain, altitude_reference="origin"),
        bounds=dataclasses.replace(s.bounds, z=(100.0, top + 150.0)),
        missions=(dataclasses.replace(s.missions[0], start=(200, 100, top + 60), goal=(800, 800, top + 60)),),
    ).replace()
    c = PathCost(o)
    for p in seed_routes(c).paths:
        ground = o.ground(p[:, 0], p[:, 1])
        assert np.all(p[1:-1, 2] - ground[1:-1] >= c.ground_need)


def test_campaign_over_terrain_and_its_page(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "results"
    r = subprocess.run([sys.executable, "-m", "swarmpath.cli", "bench", "--scenarios", "spso,static-1-terrain",
                        "--algorithms", "spso,pso", "--runs", "1", "--population", "6", "--iterations", "2",
                        "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    summary = (out / "summary.md").read_text()
    assert "| spso | spso |" in summary and "| static-1-terrain | pso |" in summary
    from swarmpath.report import write_report

    page = write_report("campaign", out, tmp_path / "campaign.html").read_text()
    assert page.count("altitude profile of each best path") == 2  # one per scenario over terrain


def test_a_copy_of_a_terrain_builtin_finds_its_map_from_anywhere(tmp_path, monkeypatch, capsys):
    from swarmpath.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["scenarios", "show", "static-2-terrain", "-o", "copy.toml"]) == 0
    text = (tmp_path / "copy.toml").read_text()
    assert "# vertical cylinder" in text  # the built-in's own text, comments kept
    copy = load_scenario(tmp_path / "copy.toml")
    assert copy.terrain == load_scenario("static-2-terrain").terrain
