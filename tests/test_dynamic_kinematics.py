"""Kinematics, window and circle-intersection area against closed forms and independent estimates."""

import math

import numpy as np
import pytest

from swarmpath.dynamic.dwa import circle_intersection_area, obstacle_area_fraction, World
from swarmpath.dynamic.kinematics import rollout, step
from swarmpath.dynamic.window import dynamic_window, window_samples
from swarmpath.scenario import Dynamics


def test_one_step_straight_line_matches_closed_form():
    # psi = 30 deg, gamma = 0.2 rad, v = 10, no rates: x += v dt cos g cos p, ...
    s = np.array([1.0, 2.0, 50.0, math.radians(30), 0.2, 5.0])
    new = step(s, (10.0, 0.0, 0.0), 0.1)
    expect = np.array([1 + 1.0 * math.cos(0.2) * math.cos(math.radians(30)),
                       2 + 1.0 * math.cos(0.2) * math.sin(math.radians(30)),
                       50 + 1.0 * math.sin(0.2)])
    np.testing.assert_allclose(new[:3], expect, atol=1e-12)
    assert new[3] == pytest.approx(math.radians(30)) and new[4] == pytest.approx(0.2) and new[5] == 10.0


def test_many_steps_straight_line():
    s = np.array([0.0, 0.0, 100.0, -1.0, 0.0, 0.0])
    for _ in range(250):
        s = step(s, (8.0, 0.0, 0.0), 0.1)
    # 25 s at 8 m/s along psi = -1 rad: 200 m.
    np.testing.assert_allclose(s[:3], [200 * math.cos(-1), 200 * math.sin(-1), 100.0], atol=1e-9)


def test_constant_turn_is_a_circle_of_radius_v_over_w1():
    v, w1, psi0 = 12.0, 0.4, 0.3
    R = v / w1  # 30 m
    s = np.array([10.0, -5.0, 80.0, psi0, 0.0, v])
    centre = np.array([10.0 - R * math.sin(psi0), -5.0 + R * math.cos(psi0)])  # left of the heading
    pts = []
    period = 2 * math.pi / w1
    n = int(round(period / 0.1))
    for _ in range(n):
        s = step(s, (v, w1, 0.0), 0.1)
        pts.append(s[:3].copy())
    pts = np.array(pts)
    np.testing.assert_allclose(np.hypot(*(pts[:, :2] - centre).T), R, atol=1e-9)
    np.testing.assert_allclose(pts[:, 2], 80.0, atol=1e-12)
    # After (almost) one period the drone is back near the start: arc of n * dt vs the period.
    angle = w1 * (n * 0.1 - period)
    assert np.linalg.norm(pts[-1, :2] - [10.0, -5.0]) == pytest.approx(abs(2 * R * math.sin(angle / 2)), abs=1e-9)


def _quadrature(p0, psi0, g0, v, w1, w2, T, gmax, n=200_000):
    """Midpoint-rule integral of the kinematics: an independent check of the closed form."""
    t = (np.arange(n) + 0.5) * (T / n)
    psi = psi0 + w1 * t
    gam = np.clip(g0 + w2 * t, -gmax, gmax)
    d = np.stack([np.cos(gam) * np.cos(psi), np.cos(gam) * np.sin(psi), np.sin(gam)], -1)
    return np.asarray(p0) + v * (T / n) * d.sum(0)


@pytest.mark.parametrize("psi0,g0,w1,w2", [(0.3, 0.1, 0.4, 0.3), (2.0, -0.4, -0.7, -0.5), (0.0, 0.0, 0.0, 0.5),
                                           (1.0, 0.45, 0.2, 0.5), (-2.5, 0.0, 0.8, -0.2)])
def test_rollout_matches_quadrature_including_pitch_saturation(psi0, g0, w1, w2):
    times = np.array([0.1, 0.7, 1.5, 3.0])
    xyz, psi, gam = rollout([1.0, 2.0, 3.0], psi0, g0, [11.0], [w1], [w2], times, 0.5)
    for k, T in enumerate(times):
        np.testing.assert_allclose(xyz[0, k], _quadrature([1.0, 2.0, 3.0], psi0, g0, 11.0, w1, w2, T, 0.5), atol=1e-6)
    np.testing.assert_allclose(gam[0], np.clip(g0 + w2 * times, -0.5, 0.5))
    np.testing.assert_allclose(psi[0], psi0 + w1 * times)


def test_rollout_equals_repeated_steps():
    s = np.array([0.0, 0.0, 200.0, 0.5, 0.0, 9.0])
    times = 0.1 * np.arange(1, 31)
    xyz, _, _ = rollout(s[:3], s[3], s[4], [9.0], [0.3], [0.2], times, 0.5)
    for k in range(30):
        s = step(s, (9.0, 0.3, 0.2), 0.1, 0.5)
        np.testing.assert_allclose(s[:3], xyz[0, k], atol=1e-9)


STATES = [(0.0, 0.0, 0.0, 0.0), (15.0, 0.8, -0.5, 0.0), (7.3, -0.75, 0.45, 0.48), (0.1, 0.05, 0.5, 0.5),
          (14.9, -0.1, -0.3, -0.49), (3.0, 0.0, 0.5, 0.46)]


@pytest.mark.parametrize("v,w1,w2,gamma", STATES)
def test_window_respects_every_limit(v, w1, w2, gamma):
    d = Dynamics()
    S = window_samples(v, w1, w2, gamma, d)
    assert S.shape == (7 * 11 * 7, 3)
    eps = 1e-12
    assert np.all(S[:, 0] >= d.v_min - eps) and np.all(S[:, 0] <= d.v_max + eps)
    assert np.all(np.abs(S[:, 0] - v) <= d.accel_max * d.dt + eps)
    assert np.all(np.abs(S[:, 1]) <= d.yaw_rate_max + eps)
    assert np.all(np.abs(S[:, 1] - w1) <= d.yaw_accel_max * d.dt + eps)
    assert np.all(np.abs(S[:, 2]) <= d.pitch_rate_max + eps)
    assert np.all(np.abs(S[:, 2] - w2) <= d.pitch_accel_max * d.dt + eps)
    lo, hi = (-d.gamma_max - gamma) / d.dt, (d.gamma_max - gamma) / d.dt
    if max(lo, w2 - d.pitch_accel_max * d.dt) <= min(hi, w2 + d.pitch_accel_max * d.dt):
        assert np.all(np.abs(gamma + S[:, 2] * d.dt) <= d.gamma_max + eps)
    # Window ends by hand for the first state: v in [0, 0.3], w1 in [-0.15, 0.15], w2 in [-0.1, 0.1].
    if (v, w1, w2, gamma) == STATES[0]:
        np.testing.assert_allclose(dynamic_window(v, w1, w2, gamma, d), [[0, 0.3], [-0.15, 0.15], [-0.1, 0.1]])


def test_circle_intersection_area_against_monte_carlo():
    rng = np.random.default_rng(7)
    cases = [(1.0, 1.0, 1.0), (2.0, 0.5, 1.8), (1.0, 3.0, 1.5), (5.0, 4.0, 8.5), (1.0, 1.0, 2.5)]
    n = 400_000
    for r1, r2, d in cases:
        p = rng.uniform(-r1, r1, (n, 2))
        inside = (np.sum(p * p, axis=1) <= r1 * r1) & (np.sum((p - [d, 0.0]) ** 2, axis=1) <= r2 * r2)
        mc = inside.mean() * 4 * r1 * r1
        se = 4 * r1 * r1 * math.sqrt(max(inside.mean() * (1 - inside.mean()), 1e-12) / n)
        assert abs(circle_intersection_area(r1, r2, d) - mc) <= 5 * se + 1e-9
    # Exact cases: equal circles at d = r (lens = (2 pi / 3 - sqrt(3) / 2) r^2), contained, disjoint.
    assert circle_intersection_area(2.0, 2.0, 2.0) == pytest.approx((2 * math.pi / 3 - math.sqrt(3) / 2) * 4)
    assert circle_intersection_area(3.0, 1.0, 0.5) == pytest.approx(math.pi)
    assert circle_intersection_area(1.0, 1.0, 2.0) == 0.0


def test_obstacle_area_fraction_by_hand():
    empty = np.zeros((0, 3))
    # A cylinder of radius 50 centred on the drone inside a 100 m disk covers 1/4 of it;
    # a sphere of radius 20 whose centre is 12 m above the drone cuts a disk of radius 16.
    w = World(np.array([[0.0, 0.0]]), np.array([50.0]), np.array([400.0]),
              np.array([[300.0, 0.0, 262.0]]), np.zeros((1, 3)), np.array([20.0]))
    assert obstacle_area_fraction((0, 0, 250), 100.0, w) == pytest.approx(0.25)
    w2 = World(np.zeros((0, 2)), np.zeros(0), np.zeros(0), np.array([[30.0, 0.0, 262.0]]), np.zeros((1, 3)),
               np.array([20.0]))
    assert obstacle_area_fraction((0, 0, 250), 100.0, w2) == pytest.approx(16.0**2 / 100.0**2)
    # Above a cylinder's top it does not count.
    w3 = World(np.array([[0.0, 0.0]]), np.array([50.0]), np.array([200.0]), empty, empty, np.zeros(0))
    assert obstacle_area_fraction((0, 0, 250), 100.0, w3) == 0.0
