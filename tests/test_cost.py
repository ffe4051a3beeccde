"""Every cost term on small paths worked out by hand (docs/model.md §2)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmpath.cost import VIOLATION_WEIGHT, PathCost
from swarmpath.geometry import point_segment_distance

from helpers import scenario

W = np.array([10, 18, 1, 5]) / 34.0


def cost_of(scen, *waypoints):
    c = PathCost(scen, waypoints=len(waypoints))
    return c, c.breakdown(np.asarray(waypoints, dtype=float).reshape(-1))


def test_straight_path_is_length_only():
    # 3-4-5 triangle: start (0,0,50) -> (15,20,50) -> (30,40,50); band mid = 50
    s = scenario(goal=(30, 40, 50))
    c, b = cost_of(s, (15, 20, 50))
    assert b.length == pytest.approx(50.0)
    assert b.threat == 0.0 and b.altitude == 0.0 and b.smoothness == pytest.approx(0.0, abs=1e-12)
    assert b.total == pytest.approx(W[0] * 50.0)
    assert b.feasible and b.violation == 0.0


def test_cylinder_danger_band_exact_intrusion():
    # R = 5, D = 1, C = 10: r_in = 6, r_out = 16. Axis at (50, 10): both segments of the
    # path along y = 0 pass at exactly 10 m (the shared waypoint (50, 0)), intrusion 16 - 10 = 6 each.
    s = scenario('[[obstacles]]\ncenter = [50, 10]\nradius = 5\nheight = 45\n')
    c, b = cost_of(s, (50, 0, 50))
    assert b.threat == pytest.approx(12.0)
    assert b.feasible
    assert b.min_clearance == pytest.approx(10.0 - 5.0)
    assert b.total == pytest.approx(W[0] * 100 + W[1] * 12.0)


def test_cylinder_axis_off_centre_of_segment():
    # Axis (20, 12) against segment (0,0)-(50,0): foot of perpendicular inside the segment, d = 12.
    # Against segment (50,0)-(100,0): closest point is (50,0), d = hypot(30, 12).
    s = scenario('[[obstacles]]\ncenter = [20, 12]\nradius = 5\nheight = 400\n')
    c, b = cost_of(s, (50, 0, 50))
    expected = (16 - 12) + max(0.0, 16 - math.hypot(30, 12))
    assert b.threat == pytest.approx(expected)


def test_low_obstacle_does_not_count():
    # height 30: the path's lowest point 50 is not below 30 + D + C = 41.
    s = scenario('[[obstacles]]\ncenter = [50, 10]\nradius = 5\nheight = 30\n')
    _, b = cost_of(s, (50, 0, 50))
    assert b.threat == 0.0 and b.feasible


def test_collision_is_infeasible_with_violation_in_metres():
    # Axis at (50, 3): d = 3 <= r_in = 6 for both segments -> violation 3 + 3 = 6 m;
    # each colliding pair contributes C = 10 to the threat term.
    s = scenario('[[no_fly_zones]]\ncenter = [50, 3]\nradius = 5\n')
    _, b = cost_of(s, (50, 0, 50))
    assert not b.feasible
    assert b.violation == pytest.approx(6.0)
    assert b.threat == pytest.approx(20.0)
    F = W[0] * 100 + W[1] * 20.0
    assert b.total == pytest.approx(1e4 + F + VIOLATION_WEIGHT * 6.0)
    assert b.min_clearance == pytest.approx(3.0 - 5.0)


@pytest.mark.parametrize(
    "radar_z, per_segment",
    [
        (80.0, (20 / 30) ** 4),  # d = 30 in [r_min, r_max]: (r_min / d)^4
        (60.0, 1.0),  # d = 10 < r_min
        (110.0, 0.0),  # d = 60 > r_max
        (70.0, 1.0),  # d = 20 = r_min: continuous, (20/20)^4 = 1
    ],
)
def test_radar_at_known_distances(radar_z, per_segment):
    # Radar above the shared waypoint (50, 0, 50); both segments are closest there.
    s = scenario(f'[[radars]]\ncenter = [50, 0, {radar_z}]\nr_min = 20\nr_max = 50\n')
    _, b = cost_of(s, (50, 0, 50))
    assert b.threat == pytest.approx(100 * 2 * per_segment)


def test_radar_3d_distance_inside_segment():
    # Radar at (25, 0, 80): segment 1 (0..50 on x) passes at 30 m; segment 2 closest at (50,0,50): hypot(25, 30).
    s = scenario('[[radars]]\ncenter = [25, 0, 80]\nr_min = 20\nr_max = 50\n')
    _, b = cost_of(s, (50, 0, 50))
    d2 = math.hypot(25, 30)
    assert b.threat == pytest.approx(100 * ((20 / 30) ** 4 + (20 / d2) ** 4))


def test_turning_angle_right_angle():
    s = scenario(goal=(10, 10, 50))
    _, b = cost_of(s, (10, 0, 50))
    assert b.smoothness == pytest.approx(math.pi / 2)


def test_turning_angle_reversal_is_pi():
    # The paper's arctan(cross/dot) would give 0 for a U-turn; atan2 gives pi.
    s = scenario(goal=(0, 0, 50))  # out to (10, 0) and straight back
    _, b = cost_of(s, (10, 0, 50))
    assert b.smoothness == pytest.approx(math.pi)


def test_climb_angle_change():
    # (0,0,50) -> (10,0,60) -> (20,0,60): theta 45 deg then 0; no turn.
    s = scenario(goal=(20, 0, 60))
    _, b = cost_of(s, (10, 0, 60))
    assert b.smoothness == pytest.approx(math.pi / 4)
    # altitude: |50-50| + |60-50| + |60-50| = 20
    assert b.altitude == pytest.approx(20.0)


def test_vertical_segment_has_zero_turn_and_right_climb():
    # zero-length horizontal projection: phi = 0 by definition; theta = +pi/2 then 0.
    s = scenario(goal=(10, 0, 55))
    _, b = cost_of(s, (0, 0, 55))
    assert b.smoothness == pytest.approx(math.pi / 2)


def test_altitude_violation():
    # Band [40, 60]: a waypoint at z = 70 is 10 m above; F3 counts |70 - 50| = 20.
    s = scenario()
    _, b = cost_of(s, (50, 0, 70))
    assert not b.feasible
    assert b.violation == pytest.approx(10.0)
    assert b.altitude == pytest.approx(20.0)
    F = W[0] * 2 * math.hypot(50, 20) + W[2] * 20 + W[3] * (2 * math.atan2(20, 50))
    assert b.total == pytest.approx(1e4 + F + 100 * 10.0)


def test_population_matches_single_breakdowns():
    c = PathCost("static-3")
    X = np.random.default_rng(1).uniform(c.lb, c.ub, size=(17, c.dimension))
    totals = c(X)
    assert totals.shape == (17,)
    for i in range(17):
        assert totals[i] == pytest.approx(c.breakdown(X[i]).total, rel=1e-12)


def test_no_nan_or_inf_in_costs_of_random_paths():
    c = PathCost("static-2")
    X = np.random.default_rng(2).uniform(c.lb, c.ub, size=(200, c.dimension))
    t = c.terms(X)
    assert np.all(np.isfinite(t.total))


# -------------------------------------------------------------- exact distances vs dense sampling

coord = st.floats(-100, 100, allow_nan=False)


def _exact_vs_dense(p, seg, dim):
    """The exact distance is never above the dense-sampling minimum, and at most one sampling step below it."""
    a, b = np.array(seg[:dim]), np.array(seg[dim:])
    exact = point_segment_distance(np.array([p]), a[None], b[None])[0, 0]
    t = np.linspace(0, 1, 20001)[:, None]
    sampled = np.min(np.linalg.norm(a + t * (b - a) - p, axis=1))
    step = np.linalg.norm(b - a) / 20000
    assert exact <= sampled + 1e-9
    assert sampled - exact <= step + 1e-9


@settings(max_examples=200, deadline=None)
@given(st.lists(coord, min_size=2, max_size=2), st.lists(coord, min_size=4, max_size=4))
def test_2d_distance_matches_dense_sampling(p, seg):
    _exact_vs_dense(p, seg, 2)


@settings(max_examples=200, deadline=None)
@given(st.lists(coord, min_size=3, max_size=3), st.lists(coord, min_size=6, max_size=6))
def test_3d_distance_matches_dense_sampling(p, seg):
    _exact_vs_dense(p, seg, 3)
