"""Fleet planning (docs/fleet.md): the exact closest approach, deconfliction checked by dense
sampling, arrival slots, the output files, the flight of a timed plan and the bad inputs."""

from __future__ import annotations

import datetime
import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from swarmpath.fleet.deconflict import FleetInputError, check_trajectories, plan_fleet, timed_trajectories
from swarmpath.fleet.trajectories import (
    Trajectory,
    closest_approach,
    complement,
    departure_conflicts,
    point_conflicts,
    segment_distance,
    sphere_trajectory,
    union,
)
from swarmpath.scenario import MovingObstacle, ScenarioError, parse_scenario
from test_report_browser import browser  # noqa: F401  (the fixture: chromium, or the test skipped)

# Two drones crossing at right angles in an empty box, an origin for the geodetic outputs.
CROSSING = """
name = "crossing-pair"
[origin]
lat = 60.17
lon = 24.94
alt = 10.0
[bounds]
x = [0, 400]
y = [0, 400]
z = [50, 150]
[drone]
diameter = 1.0
safety_distance = 10.0
[[missions]]
start = [20, 200, 100]
goal = [380, 200, 100]
[[missions]]
start = [200, 20, 100]
goal = [200, 380, 100]
"""

STRAIGHT = [np.array([[20, 200, 100], [110, 200, 100], [200, 200, 100], [290, 200, 100], [380, 200, 100.0]]),
            np.array([[200, 20, 100], [200, 110, 100], [200, 200, 100], [200, 290, 100], [200, 380, 100.0]])]


def crossing(extra: str = ""):
    return parse_scenario(CROSSING + extra, source="crossing.toml")


def dense_min_distance(trajectories, dt: float = 0.01) -> float:
    """Independent check: every pair sampled every ``dt`` seconds while both are in the air."""
    t0 = min(tr.start for tr in trajectories)
    t1 = max(tr.end for tr in trajectories)
    ts = np.arange(t0, t1 + dt, dt)
    best = math.inf
    for i, a in enumerate(trajectories):
        for b in trajectories[i + 1:]:
            both = (ts >= max(a.start, b.start)) & (ts <= min(a.end, b.end))
            if both.any():
                best = min(best, float(np.min(np.linalg.norm(a.position(ts[both]) - b.position(ts[both]), axis=1))))
    return best


# --------------------------------------------------------------------------- exact geometry


def test_closest_approach_of_two_linear_motions_by_hand():
    # a: (t, 0, 0) and b: (10 - t, 1, 0) for t in [0, 10]: r = (2t - 10, -1, 0), least at t = 5: 1 m
    a = Trajectory(np.array([0.0, 10.0]), np.array([[0, 0, 0], [10, 0, 0.0]]))
    b = Trajectory(np.array([0.0, 10.0]), np.array([[10, 1, 0], [0, 1, 0.0]]))
    ap = closest_approach(a, b)
    assert ap.distance == pytest.approx(1.0) and ap.time == pytest.approx(5.0)
    assert np.allclose(ap.a, [5, 0, 0]) and np.allclose(ap.b, [5, 1, 0])
    # crossing at right angles 3 m apart in height: they meet above each other at t = 5
    c = Trajectory(np.array([0.0, 10.0]), np.array([[5, -5, 3], [5, 5, 3.0]]))
    ap = closest_approach(a, c)
    assert ap.distance == pytest.approx(3.0) and ap.time == pytest.approx(5.0)
    # b only from t = 6 on (a is at x = 6, b at x = 4 then, moving apart): least at t = 6, sqrt(2^2 + 1)
    late = Trajectory(np.array([6.0, 10.0]), np.array([[4, 1, 0], [0, 1, 0.0]]))
    ap = closest_approach(a, late)
    assert ap.time == pytest.approx(6.0) and ap.distance == pytest.approx(math.sqrt(5.0))
    # parallel at the same speed: constant distance, any time; never together: None
    par = Trajectory(np.array([0.0, 10.0]), np.array([[0, 7, 0], [10, 7, 0.0]]))
    assert closest_approach(a, par).distance == pytest.approx(7.0)
    assert closest_approach(a, Trajectory(np.array([11.0, 12.0]), np.array([[0, 0, 0], [1, 0, 0.0]]))) is None
    # a hold: c waits at (3, 0, 0) from t = 0 to 4, then leaves upwards; a passes it at t = 3
    hold = Trajectory(np.array([0.0, 4.0, 8.0]), np.array([[3, 0, 0], [3, 0, 0], [3, 0, 20.0]]))
    ap = closest_approach(a, hold)
    assert ap.distance == pytest.approx(0.0, abs=1e-12) and ap.time == pytest.approx(3.0)


def test_departure_conflicts_match_brute_force():
    from swarmpath.fleet.trajectories import segment_closest_approach

    rng = np.random.default_rng(7)
    for _ in range(300):
        a, p0 = rng.uniform(-40, 40, (2, 3))
        v, w = rng.uniform(-8, 8, (2, 3))
        if rng.random() < 0.15:
            w = v.copy()  # the same velocity: the gap never changes
        T, R = rng.uniform(1, 10), rng.uniform(3, 25)
        t0 = rng.uniform(0, 10)
        t1 = t0 + rng.uniform(0, 15) * (rng.random() > 0.1)  # sometimes a reserved instant
        iv = departure_conflicts(a, v, T, np.array([t0]), np.array([t1]), p0[None], w[None], R)[0]
        # brute force: every start time c of a fine grid, the two linear motions on their common time
        c = np.linspace(t0 - T - 2, t1 + 2, 4001)
        lo, hi = np.maximum(c, t0), np.minimum(c + T, t1)
        ok = lo <= hi
        r0 = (a + v * (lo - c)[:, None]) - (p0 + w * (lo - t0)[:, None])
        d, _ = segment_closest_approach(r0, np.broadcast_to(v - w, r0.shape), np.maximum(hi - lo, 0))
        hit = ok & (d < R)
        step = c[1] - c[0]
        if hit.any():
            assert iv[0] <= c[hit].min() + 1e-9 and iv[1] >= c[hit].max() - 1e-9
            assert iv[0] >= c[hit].min() - step and iv[1] <= c[hit].max() + step
            assert hit[(c >= c[hit].min()) & (c <= c[hit].max())].all()  # one interval: the set is convex
        else:
            assert not np.all(np.isfinite(iv)) or iv[1] - iv[0] <= 2 * step


def test_point_conflicts_segment_distance_and_intervals():
    iv = point_conflicts(np.zeros(3), np.array([0.0]), np.array([20.0]), np.array([[-10, 3, 0.0]]),
                         np.array([[1, 0, 0.0]]), 5.0)[0]
    assert iv == pytest.approx([6.0, 14.0])  # |(-10 + t, 3)| < 5 for t in (6, 14)
    assert segment_distance([0, 0, 0], [10, 0, 0], np.array([[5, 4, 0.0]]), np.array([[5, 9, 0.0]]))[0] == \
        pytest.approx(4.0)
    merged = union(np.array([[0, 2], [1, 3], [5, 6], [np.nan, np.nan]]))
    assert merged.tolist() == [[0, 3], [5, 6]]
    assert complement(merged, -1, 10).tolist() == [[-1, 0], [3, 5], [6, 10]]


def test_sphere_track_is_the_triangle_wave():
    m = MovingObstacle(start=(0, 0, 50), goal=(60, 0, 50), radius=10, speed=6)
    tr = sphere_trajectory(m, 35.0)
    ts = np.linspace(0, 35, 351)
    assert np.allclose(tr.position(ts), m.position(ts), atol=1e-9)


# --------------------------------------------------------------------------- deconfliction


def test_crossing_pair_conflicts_alone_and_not_after_deconfliction():
    s = crossing()
    plan = plan_fleet(s, paths=STRAIGHT)
    sep = plan.settings.separation
    assert sep == 22.0 and plan.settings.speed == 12.0  # 2 (D + C), 0.8 v_max
    alone = timed_trajectories(STRAIGHT, 12.0, (0, 0), plan.settings.ramp)
    assert dense_min_distance(alone) < 1.0  # they meet in the middle at the same time
    assert plan.independent["conflicts"] == 1
    assert plan.feasible and not plan.conflicts
    flown = [d.trajectory for d in plan.drones]
    dense = dense_min_distance(flown)
    assert dense >= sep - 1e-6
    assert plan.min_separation["distance"] == pytest.approx(dense, abs=0.05)  # exact minimum <= every sample
    assert plan.min_separation["distance"] <= dense + 1e-9
    assert sum(d.delay(12.0) > 0 or d.layer != 0 for d in plan.drones) >= 1  # one waits or takes another layer
    assert all(d.length == pytest.approx(360.0) or d.layer for d in plan.drones)


def test_timing_only_waits_and_the_layers_avoid_the_wait():
    s = crossing()
    timing = plan_fleet(s, paths=STRAIGHT, layers=0, holds="start")
    late = max(d.delay(12.0) for d in timing.drones)
    # the second drone must let the first get 22 m past the crossing: about 22 sqrt(2) / 12 s
    assert 2.0 < late < 4.0 and timing.feasible
    assert all(h[0] == 0 for d in timing.drones for h in d.holds)  # waits at the start only
    layered = plan_fleet(s, paths=STRAIGHT)
    assert layered.feasible
    moved = [d for d in layered.drones if d.layer]
    if moved:  # one layer up or down: a little longer, no wait
        assert abs(moved[0].layer) == 22.0 and moved[0].delay(12.0) < late


def test_same_goal_gets_arrival_slots():
    text = CROSSING.replace("""[[missions]]
start = [20, 200, 100]
goal = [380, 200, 100]
[[missions]]
start = [200, 20, 100]
goal = [200, 380, 100]""", """[[missions]]
start = [20, 200, 100]
goal = [200, 200, 100]
[[missions]]
start = [200, 20, 100]
goal = [200, 200, 100]
[[missions]]
start = [380, 200, 100]
goal = [200, 200, 100]""")
    s = parse_scenario(text, source="same-goal.toml")
    paths = [np.array([m.start, m.goal], dtype=float) for m in s.missions]
    plan = plan_fleet(s, paths=paths, layers=0)
    assert plan.feasible
    assert plan.independent["conflicts"] == 3  # all three arrive together
    (slot,) = plan.slots
    times = [a["time"] for a in slot["arrivals"]]
    assert sorted(times) == times and len(times) == 3
    gap = plan.settings.separation / plan.settings.speed
    assert slot["min_gap"] >= gap - 1e-6 and slot["slot"] == pytest.approx(gap)
    assert dense_min_distance([d.trajectory for d in plan.drones]) >= plan.settings.separation - 1e-6


def test_moving_spheres_are_kept_radius_plus_d_away():
    sphere = """
[[moving_obstacles]]
start = [100, 124, 100]
goal = [100, 340, 100]
radius = 20
speed = 8
"""
    s = crossing(sphere)
    plan = plan_fleet(s, paths=STRAIGHT, layers=0)
    assert plan.feasible
    m = s.moving_obstacles[0]
    ts = np.arange(0, max(d.arrival for d in plan.drones), 0.01)
    for d in plan.drones:
        alive = ts[(ts >= d.trajectory.start) & (ts <= d.trajectory.end)]
        gap = np.linalg.norm(d.trajectory.position(alive) - m.position(alive), axis=1)
        assert gap.min() > m.radius + s.drone.diameter - 1e-6
    assert plan.sphere_margin["margin"] >= 0 and plan.sphere_margin["sphere"] == 0
    assert plan.independent["sphere_conflicts"] >= 1  # flown at once, drone 0 meets the sphere


def test_check_trajectories_finds_the_conflicts():
    a = Trajectory(np.array([0.0, 10.0]), np.array([[0, 0, 0], [10, 0, 0.0]]))
    b = Trajectory(np.array([0.0, 10.0]), np.array([[10, 1, 0], [0, 1, 0.0]]))
    out = check_trajectories([a, b], 5.0)
    assert out["min_separation"]["distance"] == pytest.approx(1.0)
    assert out["conflicts"][0]["drones"] == [0, 1] and out["conflicts"][0]["time"] == pytest.approx(5.0)


# --------------------------------------------------------------------------- the [fleet] table


def test_fleet_table_reads_writes_and_refuses():
    s = crossing("[fleet]\nseparation = 30\nspeed = 10\ndepart = [0, 5]\nmax_delay = 60\n"
                 "epoch = \"2031-05-01T06:00:00Z\"\n")
    assert (s.fleet.separation, s.fleet.speed, s.fleet.depart, s.fleet.max_delay) == (30, 10, (0, 5), 60)
    assert parse_scenario(s.to_toml()) == s
    for bad, msg in (("separation = 0.5", "fleet.separation: must be at least drone.diameter"),
                     ("speed = 16", "fleet.speed: must be at most dynamics.v_max"),
                     ("depart = [0]", "fleet.depart: expected one departure time per mission (2), got 1"),
                     ("max_delay = -1", "fleet.max_delay: must be within"),
                     ("epoch = \"2031-05-01 06:00\"", "fleet.epoch: expected an RFC 3339 time"),
                     ("layers = 2", "fleet.layers: unknown key")):
        with pytest.raises(ScenarioError, match=re.escape(msg)):
            crossing(f"[fleet]\n{bad}\n")


def test_starts_closer_than_the_separation_are_refused():
    s = parse_scenario(CROSSING.replace("start = [200, 20, 100]", "start = [30, 210, 100]"), source="close.toml")
    with pytest.raises(FleetInputError, match=r"missions\[0\] and missions\[1\] start 14.14 m apart"):
        plan_fleet(s, paths=[STRAIGHT[0], np.array([[30, 210, 100], [200, 380, 100.0]])])
    # leaving 10 s apart, the first is long gone: fine
    later = parse_scenario(s.to_toml() + "\n[fleet]\ndepart = [0, 10]\n")
    assert plan_fleet(later, paths=[STRAIGHT[0], np.array([[30, 210, 100], [200, 380, 100.0]])]).feasible


# --------------------------------------------------------------------------- outputs


@pytest.fixture(scope="module")
def pair_plan():
    return plan_fleet(crossing("[fleet]\nepoch = \"2031-05-01T06:00:00Z\"\n"), paths=STRAIGHT, layers=0)


def test_fleet_json_round_trip(tmp_path, pair_plan):
    from swarmpath.fleet.io import FleetFormatError, load_fleet, save_fleet

    path = save_fleet(pair_plan, tmp_path / "fleet.json")
    data = json.loads(path.read_text())
    assert data["format"] == "swarmpath.fleet/1"
    d0 = data["drones"][0]
    assert {"mission", "trajectory", "departure", "arrival", "length", "cost", "feasible"} <= set(d0)
    assert set(d0["trajectory"][0]) == {"t", "xyz"} and len(d0["trajectory"][0]["xyz"]) == 3
    ms = data["min_separation"]
    assert set(ms) >= {"distance", "drones", "time"} and ms["distance"] >= 22.0 - 1e-6
    back = load_fleet(path)
    assert [d.arrival for d in back.drones] == pytest.approx([d.arrival for d in pair_plan.drones])
    assert back.settings == pair_plan.settings
    data["drones"][1]["trajectory"][2]["t"] = -5
    (tmp_path / "bad.json").write_text(json.dumps(data))
    with pytest.raises(FleetFormatError, match=r"bad.json: drones\[1\].trajectory: times must never decrease"):
        load_fleet(tmp_path / "bad.json")


def test_volume4d_shape_and_cover(pair_plan):
    from swarmpath.fleet.io import volumes4d, volumes_geojson
    from swarmpath.geodesy import geodetic_to_local

    vols = volumes4d(pair_plan)
    assert vols["format"] == "swarmpath.volumes4d/1" and len(vols["drones"]) == 2
    epoch = datetime.datetime(2031, 5, 1, 6, tzinfo=datetime.timezone.utc)
    origin = pair_plan.scenario.origin
    for d, drone in zip(vols["drones"], pair_plan.drones):
        spans = []
        for v in d["volumes"]:
            assert set(v) == {"volume", "time_start", "time_end"}
            assert set(v["volume"]) == {"outline_polygon", "altitude_lower", "altitude_upper"}
            verts = v["volume"]["outline_polygon"]["vertices"]
            assert all(set(p) == {"lat", "lng"} for p in verts) and verts[0] != verts[-1] and len(verts) >= 3
            for key in ("altitude_lower", "altitude_upper"):
                assert v["volume"][key]["reference"] == "W84" and v["volume"][key]["units"] == "M"
            assert v["volume"]["altitude_lower"]["value"] < v["volume"]["altitude_upper"]["value"]
            for key in ("time_start", "time_end"):
                assert v[key]["format"] == "RFC3339" and v[key]["value"].endswith("Z")
            a, b = (datetime.datetime.fromisoformat(v[k]["value"]) for k in ("time_start", "time_end"))
            spans.append(((a - epoch).total_seconds(), (b - epoch).total_seconds()))
            assert a < b
        # every sampled point of the trajectory lies in a volume whose time covers it
        import shapely

        polys = [shapely.Polygon(geodetic_to_local(origin, np.array([p["lat"] for p in v["volume"]["outline_polygon"]
                                                                    ["vertices"]]),
                                                   np.array([p["lng"] for p in v["volume"]["outline_polygon"]
                                                             ["vertices"]]), None)[:, :2])
                 for v in d["volumes"]]
        for t in np.linspace(drone.trajectory.start, drone.trajectory.end, 97):
            p = drone.trajectory.position(t)
            assert any(lo <= t <= hi and poly.buffer(1e-6).contains(shapely.Point(p[0], p[1]))
                       for (lo, hi), poly in zip(spans, polys))
    gj = volumes_geojson(vols, pair_plan)
    assert gj["type"] == "FeatureCollection"
    kinds = {f["properties"]["kind"] for f in gj["features"]}
    assert kinds == {"volume", "trajectory"}
    for f in gj["features"]:
        if f["geometry"]["type"] == "Polygon":
            ring = f["geometry"]["coordinates"][0]
            assert ring[0] == ring[-1]
            area = sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(ring, ring[1:]))
            assert area > 0  # counter-clockwise, as RFC 7946 asks
    geojson = pytest.importorskip("geojson")
    assert geojson.loads(json.dumps(gj)).is_valid


def _item_times(items, plan, drone):
    """The times a drone flying the QGC items would be at each waypoint: after NAV_DELAY plus the
    ramp it leaves, then every leg at the DO_CHANGE_SPEED speed, holding param 1 at a waypoint."""
    path = np.asarray(drone.path)
    t, speed, k, out = drone.requested, None, 0, []
    for it in items:
        if it["command"] == 178:
            speed = it["params"][1]
        elif it["command"] == 93:
            t += it["params"][0]
        elif it["command"] == 16:
            if k == 0:
                out.append(t)
            else:
                if k == 1:  # the drone starts speeding up when the delay ends: at full speed a ramp later
                    t += plan.settings.ramp
                t += float(np.linalg.norm(path[k] - path[k - 1])) / speed
                out.append(t)
                t += it["params"][0]
            k += 1
    return np.array(out), speed


def test_qgc_and_wpl_items_fly_the_planned_times(tmp_path, pair_plan):
    from swarmpath.fleet.io import render_qgc, render_wpl

    late = max(pair_plan.drones, key=lambda d: d.departure)
    text, _ = render_qgc(late, pair_plan.scenario, pair_plan.settings.speed)
    plan = json.loads(text)
    items = plan["mission"]["items"]
    assert [it["command"] for it in items[:3]] == [16, 178, 93]
    assert items[1]["params"][:3] == [1, 12.0, -1]  # ground speed, 12 m/s, throttle unchanged
    assert items[2]["params"][0] == pytest.approx(late.departure - late.requested - pair_plan.settings.ramp)
    assert [it["doJumpId"] for it in items] == list(range(1, len(items) + 1))
    assert plan["mission"]["cruiseSpeed"] == 12.0 and plan["geoFence"]["version"] == 2
    times, speed = _item_times(items, pair_plan, late)
    tr = late.trajectory
    arrive = [tr.t[np.flatnonzero(np.all(np.isclose(tr.xyz, p), axis=1))[0]] for p in late.path]
    assert speed == 12.0 and times[1:] == pytest.approx(arrive[1:], abs=1e-6)
    wpl, _ = render_wpl(late, pair_plan.scenario, pair_plan.settings.speed)
    rows = [line.split("\t") for line in wpl.splitlines()[1:]]
    assert [int(r[3]) for r in rows[:4]] == [16, 16, 178, 93]
    assert [int(r[0]) for r in rows] == list(range(len(rows)))
    mavwp = pytest.importorskip("pymavlink.mavwp")
    (tmp_path / "m.waypoints").write_text(wpl)
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(tmp_path / "m.waypoints")) == len(rows)
    assert loader.wp(3).command == 93 and loader.wp(3).param1 == pytest.approx(items[2]["params"][0])


def test_fleet_page_has_the_slider_and_the_separation(pair_plan):
    from swarmpath.viz.html_fleet import fleet_figure, separation_figure

    fig = fleet_figure(pair_plan, max_frames=20)
    assert len(fig.frames) == 20 and fig.layout.sliders[0].steps[0].label == fig.frames[0].name
    sep = separation_figure(pair_plan, samples=200)
    names = [t.name for t in sep.data]
    assert names[:2] == ["fleet plan", "independent plans"] and "minimum (exact)" in names
    fleet_line = np.array(sep.data[0].y, dtype=float)
    assert np.nanmin(fleet_line) >= pair_plan.settings.separation - 1e-6
    assert np.nanmin(np.array(sep.data[1].y, dtype=float)) < pair_plan.settings.separation


# --------------------------------------------------------------------------- flight


def test_a_fleet_plan_is_flown_on_time():
    from swarmpath.fleet.flight import fly_fleet

    small = CROSSING.replace("x = [0, 400]", "x = [0, 180]").replace("y = [0, 400]", "y = [0, 180]")
    small = small.replace("[20, 200, 100]", "[10, 90, 100]").replace("[380, 200, 100]", "[170, 90, 100]")
    small = small.replace("[200, 20, 100]", "[90, 10, 100]").replace("[200, 380, 100]", "[90, 170, 100]")
    s = parse_scenario(small, source="small.toml")
    paths = [np.array([m.start, m.goal], dtype=float) for m in s.missions]
    plan = plan_fleet(s, paths=paths, layers=0)
    flight = fly_fleet(s, plan)
    assert all(d["status"] == "success" for d in flight["drones"])
    for d, pd in zip(flight["drones"], plan.drones):
        sched = d["schedule"]
        assert sched["decisions"] > 0 and 0 <= sched["interventions"] <= sched["decisions"]
        assert sched["max_deviation"] < 15.0 and sched["median_deviation"] < 3.0
        assert d["time_to_goal"] == pytest.approx(pd.arrival, abs=2.0)
    assert flight["fleet"]["min_separation"]["distance"] > 15.0


# --------------------------------------------------------------------------- the command line


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "swarmpath.cli", *args], capture_output=True, text=True, cwd=cwd)


def test_cli_plan_fleet_writes_everything(tmp_path):
    (tmp_path / "pair.toml").write_text(CROSSING)
    out = tmp_path / "out"
    r = _cli("plan", str(tmp_path / "pair.toml"), "--fleet", "--evaluations", "200", "--out", str(out))
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in out.iterdir())
    assert names == ["drone-0.plan", "drone-0.waypoints", "drone-1.plan", "drone-1.waypoints", "fleet.html",
                     "fleet.json", "volumes4d.geojson", "volumes4d.json"]
    assert "deconflicted yes" in r.stdout


@pytest.mark.parametrize("extra, status, message", [
    ("[fleet]\nseparation = 0.5\n", 2, "fleet.separation: must be at least drone.diameter (1 m)"),
    ("[fleet]\nmax_delay = 0\nseparation = 60\n", 3, "fleet not deconflicted: drone"),
])
def test_cli_bad_fleets(tmp_path, extra, status, message):
    (tmp_path / "f.toml").write_text(CROSSING + extra)
    out = tmp_path / "out"
    r = _cli("plan", str(tmp_path / "f.toml"), "--fleet", "--evaluations", "200", "--no-figure", "--out", str(out))
    assert r.returncode == status
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0]
    if status == 2:
        assert not out.exists()
    else:
        assert (out / "fleet.json").exists() and "near (" in lines[0]


def test_cli_starts_too_close(tmp_path):
    (tmp_path / "f.toml").write_text(CROSSING.replace("start = [200, 20, 100]", "start = [30, 210, 100]"))
    r = _cli("plan", str(tmp_path / "f.toml"), "--fleet", "--no-figure", "--out", str(tmp_path / "out"))
    assert r.returncode == 2
    (line,) = r.stderr.strip().splitlines()
    assert "missions[0] and missions[1] start 14.14 m apart" in line and "(20, 200, 100)" in line
    assert not (tmp_path / "out").exists()


def test_cli_fly_a_saved_fleet_plan(tmp_path):
    from swarmpath.fleet.io import save_fleet

    small = CROSSING.replace("x = [0, 400]", "x = [0, 180]").replace("y = [0, 400]", "y = [0, 180]")
    small = small.replace("[20, 200, 100]", "[10, 90, 100]").replace("[380, 200, 100]", "[170, 90, 100]")
    small = small.replace("[200, 20, 100]", "[90, 10, 100]").replace("[200, 380, 100]", "[90, 170, 100]")
    (tmp_path / "small.toml").write_text(small)
    s = parse_scenario(small, source=str(tmp_path / "small.toml"))
    plan = plan_fleet(s, paths=[np.array([m.start, m.goal], dtype=float) for m in s.missions], layers=0)
    save_fleet(plan, tmp_path / "fleet.json")
    r = _cli("fly", str(tmp_path / "small.toml"), "--fleet-plan", str(tmp_path / "fleet.json"), "--no-figure",
             "--out", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    assert "flown minimum separation" in r.stdout and "interventions" in r.stdout
    flight = json.loads((tmp_path / "out" / "flight.json").read_text())
    assert flight["fleet"]["pairs_closer"] == 0 and all("schedule" in d for d in flight["drones"])
    other = tmp_path / "other.toml"
    other.write_text(small.replace("z = [50, 150]", "z = [40, 150]"))
    r = _cli("fly", str(other), "--fleet-plan", str(tmp_path / "fleet.json"), "--no-figure",
             "--out", str(tmp_path / "out2"))
    assert r.returncode == 2 and "planned for another scenario" in r.stderr.strip().splitlines()[-1]


def test_fleet_page_in_browser(browser, tmp_path, pair_plan):
    """The page in a real browser (skipped without chromium, as the report pages' test): no
    error, the markers at a slider step where the plan has the drones, Play moves the slider."""
    from test_report_browser import Page

    from swarmpath.viz.html_fleet import MAX_FRAMES, _times, write_fleet_page

    html = write_fleet_page(pair_plan, tmp_path / "fleet.html")
    p = Page(browser, html)
    try:
        gd = "document.getElementById('fleet-3d')"
        counts = p.trace_counts()
        assert counts["fleet-3d"] == 3 + 2 + 1 and counts["fleet-separation"] == 4  # band, start, goal; paths; markers
        times = _times(pair_plan, MAX_FRAMES)
        k = 60
        step = p.js(f"{gd}.layout.sliders[0].steps[{k}].args[0][0]")
        p.js(f"Plotly.animate({gd}, ['{step}'], {{frame: {{duration: 0, redraw: true}}, mode: 'immediate'}})")
        got = np.array(p.js(f"[0, 1].map(i => [{gd}._fullData[5].x[i], {gd}._fullData[5].y[i], "
                            f"{gd}._fullData[5].z[i]])"), dtype=float)
        want = np.array([d.trajectory.position(times[k]) for d in pair_plan.drones])
        np.testing.assert_allclose(got, want, atol=1e-6)
        p.page.locator("#fleet-3d .updatemenu-button").filter(has_text="Play").click()
        p.page.wait_for_function(f"{gd}._fullLayout.sliders[0].active >= {k + 2}", timeout=60_000)
        assert not p.errors and not p.requests
    finally:
        p.close()
