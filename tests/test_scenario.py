"""Scenario loading, validation messages and immutability (docs/model.md §1)."""

import dataclasses
import math

import pytest

from swarmpath.scenario import (
    ScenarioError,
    builtin_names,
    builtin_text,
    load_scenario,
    parse_scenario,
)

from helpers import BASE, scenario


def test_builtins_are_listed():
    assert builtin_names() == [
        "dynamic-crossing",
        "dynamic-multi-target",
        "dynamic-same-target",
        "geo-example",
        "helsinki",
        "spso",
        "static-1",
        "static-1-terrain",
        "static-2",
        "static-2-terrain",
        "static-3",
        "static-3-terrain",
    ]


def test_static_scenarios_exact_numbers():
    s2 = load_scenario("static-2")
    assert [(c.center, c.radius) for c in s2.obstacles] == [
        ((400, 500), 80), ((600, 200), 70), ((500, 350), 80),
        ((350, 200), 70), ((700, 550), 70), ((650, 750), 80),
    ]
    s3 = load_scenario("static-3")
    assert s3.obstacles[:6] == s2.obstacles
    assert [(c.center, c.radius) for c in s3.obstacles[6:]] == [
        ((300, 380), 50), ((560, 560), 45), ((820, 660), 50), ((450, 700), 50)]
    s1 = load_scenario("static-1")
    assert [(c.center, c.radius) for c in s1.obstacles] == [((400, 300), 60), ((550, 500), 70), ((650, 700), 60)]
    for s in (s1, s2, s3):
        assert all(c.height == 400 for c in s.obstacles)
        assert s.bounds.x == (0, 1000) and s.bounds.y == (0, 1000) and s.bounds.z == (50, 250)
        assert s.missions[0].start == (200, 100, 150) and s.missions[0].goal == (800, 800, 150)
        assert s.radars[0].center == (780, 350, 150) and (s.radars[0].r_min, s.radars[0].r_max) == (50, 200)
        assert s.no_fly_zones[0].center == (230, 570) and s.no_fly_zones[0].radius == 60
        assert s.drone.diameter == 1 and s.drone.safety_distance == 10
        assert s.cost.weights == (10, 18, 1, 5)


def test_dynamic_scenarios():
    m = load_scenario("dynamic-multi-target")
    assert [x.start for x in m.missions] == [(100, 100, 250), (100, 900, 250), (100, 500, 250)]
    assert [x.goal for x in m.missions] == [(900, 900, 250), (900, 100, 250), (900, 400, 250)]
    assert m.bounds.z == (150, 350)
    assert [(o.start, o.goal, o.radius) for o in m.moving_obstacles] == [
        ((500, 700, 250), (1000, 500, 250), 20),
        ((800, 500, 250), (200, 500, 250), 20),
        ((200, 400, 250), (600, 200, 250), 20),
    ]
    assert m.obstacles == load_scenario("static-1").obstacles
    s = load_scenario("dynamic-same-target")
    assert {x.goal for x in s.missions} == {(900, 850, 250)}
    assert [x.start for x in s.missions] == [(100, 100, 250), (100, 600, 250), (500, 100, 250)]


def test_dynamic_crossing_lanes_cross_every_route_and_fill_the_band():
    c = load_scenario("dynamic-crossing")
    m = load_scenario("dynamic-multi-target")
    assert c.missions == m.missions and c.obstacles == m.obstacles and c.bounds.z == (200, 300)
    spheres = c.moving_obstacles
    assert len(spheres) == 10 and {(o.radius, o.speed) for o in spheres} == {(45, 10)}
    # three north-south lanes; every drone flies from x = 100 to x = 900, so it crosses each
    lanes = {}
    for o in spheres:
        assert o.start[0] == o.goal[0] and o.start[2] == o.goal[2] == 250
        lanes.setdefault(o.start[0], []).append(sorted((o.start[1], o.goal[1])))
    assert sorted(lanes) == [230, 500, 780]
    assert all(100 < x < 900 for x in lanes)
    # the outer lanes are patrolled end to end, y 60 to 940, in four abutting beats
    for x in (230, 780):
        beats = sorted(lanes[x])
        assert beats[0][0] == 60 and beats[-1][1] == 940
        assert all(a[1] == b[0] for a, b in zip(beats, beats[1:]))
    # no slipping over or under a sphere on its lane: 50 m from its centre to either edge of the
    # band leaves 50 - 45 = 5 m, less than the C/2 + D/2 = 5.5 m a drone's centre must keep
    half = (c.bounds.z[1] - c.bounds.z[0]) / 2
    assert half - 45 < c.drone.safety_distance / 2 + c.drone.diameter / 2


def test_moving_obstacle_bounces_between_start_and_goal():
    o = load_scenario("dynamic-multi-target").moving_obstacles[1]  # (800,500) -> (200,500), 600 m at 6 m/s
    assert o.position(0.0) == pytest.approx([800, 500, 250])
    assert o.position(50.0) == pytest.approx([500, 500, 250])
    assert o.position(100.0) == pytest.approx([200, 500, 250])
    assert o.position(150.0) == pytest.approx([500, 500, 250])  # on its way back
    assert o.velocity(10.0) == pytest.approx([-6, 0, 0])
    assert o.velocity(110.0) == pytest.approx([6, 0, 0])


def test_scenario_is_immutable():
    s = load_scenario("static-1")
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.name = "x"
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.obstacles[0].radius = 1
    assert isinstance(s.obstacles, tuple)


@pytest.mark.parametrize("name", ["static-1", "static-3", "dynamic-same-target"])
def test_to_toml_round_trip(name):
    s = load_scenario(name)
    back = parse_scenario(s.to_toml(), source=s.source)
    assert back == s


def test_show_text_is_the_shipped_file():
    assert parse_scenario(builtin_text("static-2"), source="static-2") == load_scenario("static-2")


def _err(text):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, source="bad.toml")
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith("bad.toml")
    return msg


def base(**kw):
    return BASE.format(start=kw.get("start", [0, 0, 50]), goal=kw.get("goal", [100, 0, 50]))


def test_malformed_toml():
    assert "malformed TOML" in _err("name = [")


def test_unknown_key():
    assert "obstacles[0].colour: unknown key" in _err(base() + '[[obstacles]]\ncenter=[5,5]\nradius=1\nheight=2\ncolour="red"\n')
    assert "speling: unknown key" in _err(base() + "speling = 3\n")


def test_negative_radius():
    msg = _err(base() + "[[obstacles]]\ncenter=[50,50]\nradius=5\nheight=9\n[[obstacles]]\ncenter=[5,50]\nradius=-2\nheight=9\n")
    assert "obstacles[1].radius: must be > 0, got -2" in msg


def test_nan_and_inf_rejected():
    assert "obstacles[0].radius: must be finite" in _err(base() + "[[obstacles]]\ncenter=[50,50]\nradius=nan\nheight=9\n")
    assert "no_fly_zones[0].center[1]: must be finite" in _err(base() + "[[no_fly_zones]]\ncenter=[50,inf]\nradius=3\n")


def test_wrong_type():
    assert "obstacles[0].radius: expected a number, got a string" in _err(
        base() + '[[obstacles]]\ncenter=[50,50]\nradius="5"\nheight=9\n')


def test_radar_range_order():
    assert "radars[0].r_min: r_min (50) must be below r_max (50)" in _err(
        base() + "[[radars]]\ncenter=[0,0,0]\nr_min=50\nr_max=50\n")


def test_empty_bounds():
    assert "bounds.z: empty range" in _err(base().replace("z = [40, 60]", "z = [60, 60]"))


def test_start_outside_band_and_bounds():
    assert "missions[0].start: z = 70 is outside the altitude band" in _err(base(start=[0, 0, 70]))
    assert "missions[0].goal: x = 500 is outside the bounds.x" in _err(base(goal=[500, 0, 50]))


def test_start_inside_obstacle():
    msg = _err(base(start=[3, 0, 50]) + "[[obstacles]]\ncenter=[0,0]\nradius=2.5\nheight=100\n")
    # distance 3 <= D + R = 3.5
    assert "missions[0].start: inside obstacles[0]" in msg
    msg = _err(base(goal=[100, 0, 50]) + "[[no_fly_zones]]\ncenter=[100,5]\nradius=10\n")
    assert "missions[0].goal: inside no_fly_zones[0]" in msg


def test_start_above_a_low_obstacle_is_fine():
    s = scenario("[[obstacles]]\ncenter=[0,0]\nradius=5\nheight=10\n")
    assert s.obstacles[0].height == 10


def test_missing_file_and_unknown_builtin():
    with pytest.raises(ScenarioError, match="not a built-in scenario"):
        load_scenario("static-9")
    with pytest.raises(ScenarioError, match="no such file"):
        load_scenario("nowhere/x.toml")


def test_replace_validates():
    s = load_scenario("static-1")
    with pytest.raises(ScenarioError, match="inside obstacles"):
        s.replace(missions=(dataclasses.replace(s.missions[0], start=(400, 300, 150)),))
    assert math.isinf(s.no_fly_zones[0].height)


# The map of helpers.BASE: x, y in [-100, 200], z in [40, 60]; its diagonal is
# sqrt(300^2 + 300^2 + 20^2) = sqrt(180400) = 424.7352... m, printed as 424.735.
DIAGONAL = "the map's diagonal (424.735 m)"
FAR = "center=[600,0]"  # 400 m beyond bounds.x's top: within the diagonal of the box


@pytest.mark.parametrize("edit, message", [
    (("safety_distance = 10.0", "safety_distance = 425"), f"drone.safety_distance: must be at most {DIAGONAL}, got 425"),
    (("safety_distance = 10.0", "safety_distance = 1e308"), f"drone.safety_distance: must be at most {DIAGONAL}, got 1e+308"),
    (("diameter = 1.0", "diameter = 425"), f"drone.diameter: must be at most {DIAGONAL}"),
    ("[[obstacles]]\n" + FAR + "\nradius=425\nheight=9\n", f"obstacles[0].radius: must be at most {DIAGONAL}, got 425"),
    ("[[no_fly_zones]]\n" + FAR + "\nradius=1e300\n", f"no_fly_zones[0].radius: must be at most {DIAGONAL}"),
    ("[[obstacles]]\ncenter=[625,0]\nradius=1\nheight=9\n",
     f"obstacles[0].center: x = 625 is farther than {DIAGONAL} from bounds.x [-100, 200]"),
    ("[[obstacles]]\n" + FAR + "\nradius=1\nheight=485\n",
     f"obstacles[0].height: must be at most {DIAGONAL} above bounds.z's top (484.735 m), got 485"),
    ("[[radars]]\ncenter=[0,0,50]\nr_min=1\nr_max=425\n", f"radars[0].r_max: must be at most {DIAGONAL}"),
    ("[[radars]]\ncenter=[0,0,-400]\nr_min=1\nr_max=2\n",
     f"radars[0].center: z = -400 is farther than {DIAGONAL} from bounds.z [40, 60]"),
    ("[[moving_obstacles]]\nstart=[150,150,50]\ngoal=[0,150,50]\nradius=425\n",
     f"moving_obstacles[0].radius: must be at most {DIAGONAL}"),
    # dt = 0.1 s: a speed covers at most the diagonal in one period, 4247.35 m/s.
    ("[[moving_obstacles]]\nstart=[150,150,50]\ngoal=[0,150,50]\nspeed=4248\n",
     f"moving_obstacles[0].speed: must cover at most {DIAGONAL} in one dynamics.dt (0.1 s), got 4248 m/s"),
    ("[dynamics]\nv_max=4248\n", "dynamics.v_max: must cover at most"),
    ("[dynamics]\nlookahead=425\n", f"dynamics.lookahead: must be at most {DIAGONAL}"),
    ("[dynamics]\ndetection_range=1e15\n", "dynamics.detection_range: must be at most"),
    ("[dynamics]\ntime_limit=100001\n",
     "dynamics.time_limit: must be at most 1,000,000 control periods of dt = 0.1 s (100000 s), got 100001"),
    (("x = [-100, 200]", "x = [-2e7, 200]"), "bounds.x[0]: must be within +-1e+07 m, got -2e+07"),
    (("radar_constant = 100", "radar_constant = 1e16"), "cost.radar_constant: must be at most 1e+15, got 1e+16"),
    (("infeasible_penalty = 1e4", "infeasible_penalty = 1e308"), "cost.infeasible_penalty: must be at most 1e+15"),
])
def test_lengths_are_bounded_by_the_map(edit, message):
    text = base()
    if isinstance(edit, tuple):
        assert edit[0] in text
        text = text.replace(*edit)
    else:
        text += edit
    assert message in _err(text)


def test_lengths_at_their_bounds_load():
    # Just inside every bound of the test above.
    s = scenario("[[obstacles]]\n" + FAR + "\nradius=424\nheight=484\n"
                 "[[obstacles]]\ncenter=[-524,-524]\nradius=1\nheight=9\n"
                 "[[radars]]\ncenter=[0,0,-364]\nr_min=1\nr_max=424\n"
                 "[[moving_obstacles]]\nstart=[600,600,50]\ngoal=[600,0,50]\nradius=424\nspeed=4247\n"
                 "[dynamics]\nv_max=4247\nlookahead=424\ntime_limit=100000\n")
    assert s.obstacles[0].radius == 424 and s.dynamics.time_limit == 100000
    text = base().replace("radar_constant = 100", "radar_constant = 1e15")
    assert parse_scenario(text, source="t.toml").cost.radar_constant == 1e15


def test_huge_weights_are_normalised_without_overflow():
    s = parse_scenario(base().replace("weights = [10, 18, 1, 5]", "weights = [1e308, 1e308, 1e308, 1e308]"))
    assert s.cost.normalised_weights.tolist() == [0.25, 0.25, 0.25, 0.25]
    assert scenario().cost.normalised_weights.tolist() == [10 / 34, 18 / 34, 1 / 34, 5 / 34]


def test_geodetic_altitudes_are_bounded():
    text = base() + "[origin]\nlat = 47.0\nlon = 8.0\nalt = 1e8\n"
    assert "origin.alt: must be within +-1e+07 m, got 1e+08" in _err(text)
    text = base(start="{lat = 47.0, lon = 8.0, alt = -1e308}") + "[origin]\nlat = 47.0\nlon = 8.0\n"
    assert "missions[0].start.alt: must be within +-1e+07 m" in _err(text)
