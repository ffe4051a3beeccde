"""Flights in small hand-built scenarios: avoidance, path following, braking, determinism."""

import dataclasses
import math

import numpy as np
import pytest

from swarmpath.dynamic.dwa import LocalPlanner, World
from swarmpath.dynamic.metrics import flown_length, resample, smoothness
from swarmpath.dynamic.simulate import PathTracker, fly, simulate
from swarmpath.scenario import parse_scenario

BASE = """
name = "{name}"
[bounds]
x = [-50, 450]
y = [-150, 150]
z = [40, 60]
[drone]
diameter = 1.0
safety_distance = 10.0
{missions}
{extra}
[dynamics]
initial_speed = 10
time_limit = {time_limit}
"""


def scen(missions, extra="", time_limit=80, name="t"):
    m = "".join(f"[[missions]]\nstart = {[float(x) for x in s]}\ngoal = {[float(x) for x in g]}\n" for s, g in missions)
    return parse_scenario(BASE.format(name=name, missions=m, extra=extra, time_limit=time_limit), source="t.toml")


def min_distance_to_polyline(points, path):
    a, b = path[:-1], path[1:]
    ab = b - a
    t = np.clip(np.einsum("nsk,sk->ns", points[:, None] - a, ab) / np.sum(ab * ab, axis=1), 0, 1)
    q = a + t[..., None] * ab
    return np.min(np.linalg.norm(points[:, None] - q, axis=-1), axis=1)


HEAD_ON = """
[[moving_obstacles]]
start = [400, 0, 50]
goal = [-40, 0, 50]
radius = 10
speed = 6
"""


def test_head_on_sphere_is_avoided_with_clearance_and_goal_reached():
    s = scen([((0, 0, 50), (400, 0, 50))], HEAD_ON)
    path = np.array([[0, 0, 50], [400, 0, 50]], float)
    for local in ("dwa", "idwa"):
        d = fly(s, [path], local=local)["drones"][0]
        xyz = np.array(d["trajectory"]["xyz"])
        assert d["status"] == "success" and d["collision"] is None
        # Never within the safety half-distance C/2 = 5 m of the sphere's surface (drone surface to
        # sphere surface), which is what the admissibility rule keeps for the predicted motion.
        t = np.array(d["trajectory"]["t"])
        centre = s.moving_obstacles[0].position(t)
        gap = np.linalg.norm(xyz - centre, axis=1) - 10.0 - 0.5
        assert gap.min() >= 4.0, local
        assert d["min_clearance"] == pytest.approx(gap.min())
        # It went round (sideways: the 20 m altitude band cannot clear a 20 m sphere plus margin).
        assert np.abs(xyz[:, 1]).max() > 10.0 + 0.5 + 5.0
        assert np.linalg.norm(xyz[-1] - [400, 0, 50]) <= 10.0


def test_clear_path_is_followed_closely():
    # A global path with two 30-degree bends and nothing in the way.
    path = np.array([[0, 0, 50], [150, 0, 50], [150 + 100 * math.cos(math.pi / 6), 50, 50], [420, 50, 50]])
    path[2, 1] = 100 * math.sin(math.pi / 6)
    s = scen([(tuple(path[0]), tuple(path[-1]))])
    d = fly(s, [path], local="idwa")["drones"][0]
    assert d["status"] == "success"
    xyz = np.array(d["trajectory"]["xyz"])
    dev = min_distance_to_polyline(xyz, path)
    # Corner cutting (the lookahead point is 80 m ahead) is bounded by the turn radius
    # v_max / w1_max = 15 / 0.8 = 18.75 m.
    assert dev.max() < 15 / 0.8
    # On the straight parts (half of the flight or more) it sits on the path.
    assert np.percentile(dev, 25) < 0.5 and np.mean(dev) < 5.0
    glen = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
    assert abs(d["flown_length"] - glen) < 0.05 * glen


def test_no_admissible_sample_brakes_hovers_and_records_it():
    # The drone starts 3 m from a cylinder's wall (closer than C/2 = 5 m) at rest: every rollout
    # is inadmissible, so it takes the slowest command (v = 0, hover) every cycle until the limit.
    extra = "[[obstacles]]\ncenter = [0, 14.5]\nradius = 11\nheight = 400\n"
    s = scen([((0, 0, 50), (400, 0, 50))], extra, time_limit=2)
    s = s.replace(dynamics=dataclasses.replace(s.dynamics, initial_speed=0.0))
    d = fly(s, [np.array([[0, 0, 50], [400, 0, 50]], float)], local="dwa")["drones"][0]
    assert d["status"] == "timeout" and d["success"] is False
    assert d["events"] and d["events"][0]["kind"] == "brake" and d["events"][0]["cycles"] == 20
    assert max(d["trajectory"]["v"]) == 0.0
    np.testing.assert_allclose(d["trajectory"]["xyz"][-1], [0, 0, 50])
    assert d["min_clearance"] == pytest.approx(14.5 - 11 - 0.5)


def test_drones_avoid_each_other_and_goal_means_leaving():
    # Two drones on straight paths crossing at 45 degrees; both reach (200, 0) about 13 s after start.
    s = scen([((0, 0, 50), (400, 0, 50)), ((60, -140, 50), (340, 140, 50))])
    paths = [np.array([m.start, m.goal], float) for m in s.missions]
    f = fly(s, paths, local="idwa")
    a, b = f["drones"]
    assert a["status"] == b["status"] == "success"
    ta, tb = np.array(a["trajectory"]["t"]), np.array(b["trajectory"]["t"])
    n = min(len(ta), len(tb))  # both flying up to the first arrival
    gap = np.linalg.norm(np.array(a["trajectory"]["xyz"])[:n] - np.array(b["trajectory"]["xyz"])[:n], axis=1) - 1.0
    assert gap.min() >= 4.0
    # Without the other drone each would fly straight through the crossing point at the same time:
    # the straight-line positions come within a few metres of each other.
    assert np.min(np.linalg.norm(np.array(a["trajectory"]["xyz"])[:n, :2] - [200, 0], axis=1)) < 30
    for d in (a, b):  # each lands within the goal tolerance, and its trajectory stops there
        end = np.array(d["trajectory"]["xyz"][-1])
        assert np.linalg.norm(end - s.missions[d["mission"]].goal) <= 10.0
        assert d["time_to_goal"] == pytest.approx(d["trajectory"]["t"][-1])


def test_collision_is_reported_with_what_and_when():
    # The drone starts 7 m from a wall, flying at it at 15 m/s: braking at 3 m/s^2 and turning at
    # 0.8 rad/s (radius 18.75 m) cannot avoid contact within those 7 m.
    extra = "[[obstacles]]\ncenter = [12, 0]\nradius = 5\nheight = 400\n"
    s = scen([((0, 0, 50), (400, 0, 50))], extra)
    s = s.replace(dynamics=dataclasses.replace(s.dynamics, initial_speed=15.0))
    d = fly(s, [np.array([[0, 0, 50], [400, 0, 50]], float)], local="dwa")["drones"][0]
    assert d["status"] == "collision"
    assert d["collision"]["with"] == "obstacles[0]" and 0.0 < d["collision"]["time"] < 1.0
    assert d["trajectory"]["t"][-1] == pytest.approx(d["collision"]["time"])


def test_same_seed_same_flight():
    s = scen([((0, -100, 50), (400, 100, 50)), ((0, 100, 50), (400, -100, 50))], HEAD_ON, time_limit=60)
    f1 = simulate(s, planner="pso", local="idwa", seed=3, population=6, iterations=4, waypoints=3)
    f2 = simulate(s, planner="pso", local="idwa", seed=3, population=6, iterations=4, waypoints=3)
    for d1, d2 in zip(f1["drones"], f2["drones"]):
        assert d1["global_path"] == d2["global_path"]
        assert d1["trajectory"] == d2["trajectory"]
        assert d1["status"] == d2["status"]
    f3 = simulate(s, planner="pso", local="idwa", seed=4, population=6, iterations=4, waypoints=3)
    assert f3["drones"][0]["global_path"] != f1["drones"][0]["global_path"]


def test_heading_weights_by_hand():
    s = scen([((0, 0, 50), (400, 0, 50))], "[[obstacles]]\ncenter = [0, 60]\nradius = 50\nheight = 400\n")
    from swarmpath.dynamic.dwa import World, circle_intersection_area

    w = World(np.array([[0.0, 60.0]]), np.array([50.0]), np.array([400.0]), np.zeros((0, 3)), np.zeros((0, 3)),
              np.zeros(0))
    share = circle_intersection_area(100.0, 50.0, 60.0) / (math.pi * 100.0**2)
    assert 0 < share < 1
    assert LocalPlanner(s, "dwa").heading_weight((0, 0, 50), w) == 1.0
    assert LocalPlanner(s, "idwa", "sentence").heading_weight((0, 0, 50), w) == pytest.approx(1 - share + 0.1)
    assert LocalPlanner(s, "idwa", "formula").heading_weight((0, 0, 50), w) == pytest.approx(share + 0.1)


def test_metrics_by_hand():
    xyz = np.array([[0, 0, 0], [3, 4, 0], [3, 4, 12]], float)
    assert flown_length(xyz) == 17.0
    s = scen([((0, 0, 50), (400, 0, 50))])
    # Straight, 1 s resampling: no turning at all.
    t = np.arange(0, 5.01, 0.1)
    line = np.stack([10 * t, 0 * t, 50 + 0 * t], -1)
    assert smoothness(s, t, line) == pytest.approx(0.0, abs=1e-12)
    assert len(resample(t, line)) == 6
    # Right-angle corner at t = 2 s, horizontal: one turn of pi / 2.
    t = np.arange(0, 4.01, 0.1)
    corner = np.where(t[:, None] <= 2, np.stack([10 * t, 0 * t, 50 + 0 * t], -1),
                      np.stack([20 + 0 * t, 10 * (t - 2), 50 + 0 * t], -1))
    assert smoothness(s, t, corner) == pytest.approx(math.pi / 2)


def test_tracker_progress_never_goes_back():
    tr = PathTracker(np.array([[0, 0, 0], [100, 0, 0], [100, 100, 0]], float), window=50)
    assert tr.project([50, 5, 0]) == pytest.approx(50)
    assert tr.project([20, 0, 0]) == pytest.approx(50)  # behind: progress kept
    np.testing.assert_allclose(tr.target([100, 0, 0], 30), [100, 30, 0])
    np.testing.assert_allclose(tr.point_at(1e9), [100, 100, 0])


# --------------------------------------------------------------------------- IDWA against DWA


def _open_world():
    e2, e3 = np.zeros((0, 2)), np.zeros((0, 3))
    return World(e2, np.zeros(0), np.zeros(0), e3, e3, np.zeros(0))


def test_idwa_records_whether_plain_dwa_would_choose_otherwise():
    s = scen([((0, 0, 50), (400, 0, 50))])
    state = np.array([0.0, 0.0, 50.0, 0.0, 0.0, 5.0])  # level, heading east at 5 m/s
    target = np.array([80.0, 0.0, 50.0])  # straight ahead: heading is best at w1 = w2 = 0 for any v
    # Nothing in reach, so dist is the same for every sample and adds nothing. DWA: vel alone
    # ranks the speeds, so it takes the top of the window, 5 + 3 * 0.1 = 5.3 m/s. With delta = 10
    # the change term (1 at v = 5, 0 at 5 +- 0.3) outweighs vel (weight 1), so IDWA holds 5 m/s.
    strong = s.replace(dynamics=dataclasses.replace(s.dynamics, delta=10.0))
    dwa = LocalPlanner(strong, "dwa").choose(state, (0.0, 0.0), target, _open_world())
    idwa = LocalPlanner(strong, "idwa").choose(state, (0.0, 0.0), target, _open_world())
    np.testing.assert_allclose(dwa.control, [5.3, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(idwa.control, [5.0, 0.0, 0.0], atol=1e-12)
    assert dwa.dwa_differs is None and idwa.dwa_differs is True
    # With the default delta = 0.1, vel (1 at 5.3 m/s) beats change (0.1 at 5 m/s): both take 5.3 m/s.
    same = LocalPlanner(s, "idwa").choose(state, (0.0, 0.0), target, _open_world())
    np.testing.assert_allclose(same.control, [5.3, 0.0, 0.0], atol=1e-12)
    assert same.dwa_differs is False


def test_flight_counts_the_cycles_where_dwa_would_differ(monkeypatch):
    """The count in the flight equals a recount with a separate DWA planner given, at every cycle,
    the inputs IDWA was given."""
    from swarmpath.dynamic import dwa as dwa_module

    s = scen([((0, 0, 50), (400, 0, 50))], HEAD_ON)
    s = s.replace(dynamics=dataclasses.replace(s.dynamics, delta=0.5))
    calls = []
    choose = dwa_module.LocalPlanner.choose

    def recording(self, state, rates, target, world, goal=None):
        decision = choose(self, state, rates, target, world, goal=goal)
        calls.append((np.array(state), np.array(rates), np.array(target), world, goal, decision.control))
        return decision

    monkeypatch.setattr(dwa_module.LocalPlanner, "choose", recording)
    d = fly(s, [np.array([[0, 0, 50], [400, 0, 50]], float)], local="idwa")["drones"][0]
    monkeypatch.undo()
    plain = LocalPlanner(s, "dwa")
    recount = sum(not np.array_equal(plain.choose(st, r, tg, w, goal=g).control, c)
                  for st, r, tg, w, g, c in calls)
    n = len(d["trajectory"]["t"]) - 1  # one decision per step
    assert len(calls) == n
    assert d["idwa_differs"] == {"cycles": recount, "decisions": n, "fraction": recount / n}
    assert 0 < recount < n  # the sphere makes them part ways for a while, not for the whole flight
    assert fly(s, [np.array([[0, 0, 50], [400, 0, 50]], float)], local="dwa")["drones"][0]["idwa_differs"] is None


def test_centimetres_of_clearance_do_not_turn_the_drone_away_from_its_path():
    # Drone 0 of the README's `swarmpath fly dynamic-multi-target --seed 0` 40.3 s into the
    # flight (rounded): 22 m from the central cylinder's wall, heading 73 deg, its lookahead
    # point at 40 deg, turning left (away) at 0.15 rad/s after it had made room for drone 1.
    # Every rollout's nearest point to the cylinder is near where the drone is now, so their
    # clearances differ by centimetres; normalised min-max, those centimetres weighed like the
    # heading's whole range and the drone turned harder away (0.30 rad/s), into the full loop
    # the flight made (docs/dynamic.md, "The loop"). A spread of dist below C now counts in
    # proportion to C: the drone turns back toward its path.
    from swarmpath.dynamic.kinematics import rollout
    from swarmpath.dynamic.window import window_samples
    from swarmpath.scenario import load_scenario

    s = load_scenario("dynamic-multi-target")
    planner = LocalPlanner(s, "idwa")
    state = np.array([461.2065, 525.9381, 260.9911, 1.2705, -0.1236, 15.0])
    rates = np.array([0.15, -0.0667])
    target = np.array([522.1179, 576.6584, 250.0])
    cyl = s.cylinders
    world = World(np.array([c.center for c in cyl], float), np.array([c.radius for c in cyl], float),
                  np.array([c.height for c in cyl], float),
                  sph_c=np.array([[724.5057, 610.1977, 250.0], [558.2, 500.0, 250.0], [416.2725, 291.8638, 250.0],
                                  [467.4365, 468.5784, 244.1763], [656.5545, 408.9187, 250.0]]),
                  sph_v=np.array([[5.5709, -2.2283, 0.0], [-6.0, 0.0, 0.0], [5.3666, -2.6833, 0.0],
                                  [8.317, -12.4687, 0.5998], [14.9942, 0.4158, 0.0]]),
                  sph_r=np.array([20.0, 20.0, 20.0, 0.5, 0.5]))
    # the situation: every command of the window is admissible, their clearances within 10 cm
    samples = window_samples(state[5], rates[0], rates[1], state[4], s.dynamics)
    nv = s.dynamics.window[0]
    pairs = samples.shape[0] // nv
    unit, _, _ = rollout(np.zeros(3), state[3], state[4], np.ones(pairs), samples[:pairs, 1], samples[:pairs, 2],
                         planner.times, s.dynamics.gamma_max)
    vs = samples[::pairs, 0]
    xyz = (state[:3] + vs[:, None, None, None] * unit[None]).reshape(-1, len(planner.times), 3)
    clearance = planner.rollout_clearance(state[:3], vs, unit, planner.relevant(state[:3], world), xyz)
    assert clearance.min() > 20 and clearance.max() - clearance.min() < 0.1
    d = planner.choose(state, rates, target, world, goal=np.array([900.0, 900.0, 250.0]))
    assert not d.braked and d.admissible == d.samples
    assert d.control[1] < rates[0]  # it eases the turn away, toward its lookahead point (min-max: 0.30)
