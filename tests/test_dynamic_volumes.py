"""Flights honour every static volume: polygon prisms and cylinders with a floor.

The local planner's clearance kernel and the polygon-disc area (IDWA's adaptive heading weight)
against independent computations; flights past a polygon building, over a low roof and under a
floor; collisions with a prism and the clearance metric.
"""

import dataclasses
import math

import numpy as np
import pytest

from swarmpath.airspace.distance import PackedPrisms, edge_disc_areas
from swarmpath.airspace.volumes import Prism, normalise_parts
from swarmpath.dynamic.dwa import LocalPlanner, World, obstacle_area_fraction
from swarmpath.dynamic.kinematics import rollout
from swarmpath.dynamic.simulate import fly
from swarmpath.dynamic.window import window_samples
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
[[missions]]
start = [0.0, 0.0, 50.0]
goal = [400.0, 0.0, 50.0]
{extra}
[dynamics]
initial_speed = 10
time_limit = {time_limit}
"""

STRAIGHT = np.array([[0.0, 0.0, 50.0], [400.0, 0.0, 50.0]])


def scen(extra="", time_limit=80, name="t"):
    return parse_scenario(BASE.format(name=name, extra=extra, time_limit=time_limit), source="t.toml")


def prism(parts, **kw):
    return Prism(parts=normalise_parts(parts), **kw)


# An L-shaped footprint with a rectangular courtyard, a concave star, a square with two holes,
# and a two-part volume: every ring orientation and both kinds of ring.
L_HOLE = [[(0, 0), (60, 0), (60, 20), (25, 20), (25, 50), (0, 50)], [(5, 5), (15, 5), (15, 12), (5, 12)]]
STAR = [[(30 + (28 if k % 2 == 0 else 11) * math.cos(k * math.pi / 5),
          -40 + (28 if k % 2 == 0 else 11) * math.sin(k * math.pi / 5)) for k in range(10)]]
TWO_HOLES = [[(-60, -20), (-20, -20), (-20, 20), (-60, 20)], [(-55, -15), (-45, -15), (-45, -5), (-55, -5)],
             [(-35, 5), (-25, 5), (-25, 15), (-35, 15)]]
TWO_PARTS = [[[(70, 30), (90, 30), (80, 48)]], [[(70, -30), (95, -30), (95, -10), (70, -10)]]]
SHAPES = [[L_HOLE], [STAR], [TWO_HOLES], TWO_PARTS]


# --------------------------------------------------------------------------- polygon-disc area


def strip_area(rings, cx, cy, r, nodes=24):
    """Area of (polygon ∩ disc) by integrating, over x, the length of the vertical line's part
    inside both, with x = cx + r sin(theta) and Gauss-Legendre nodes between breakpoints (the
    vertices' x, where edges cross the circle, the disc's ends): there the integrand is smooth.
    Independent of the edge-sum method: no triangles, no sectors."""
    e = np.vstack([np.hstack((np.asarray(ring, float), np.roll(np.asarray(ring, float), -1, axis=0))) for ring in rings])
    x0, y0, x1, y1 = e.T
    breaks = [cx - r, cx + r, *[x for x in e[:, 0] if cx - r < x < cx + r]]
    dx, dy = x1 - x0, y1 - y0
    a, b, c = dx * dx + dy * dy, 2 * ((x0 - cx) * dx + (y0 - cy) * dy), (x0 - cx) ** 2 + (y0 - cy) ** 2 - r * r
    disc = b * b - 4 * a * c
    for sign in (-1.0, 1.0):
        t = (-b + sign * np.sqrt(np.maximum(disc, 0.0))) / (2 * a)
        ok = (disc > 0) & (t > 0) & (t < 1)
        breaks.extend((x0 + t * dx)[ok])
    theta = np.unique(np.arcsin(np.clip((np.array(breaks) - cx) / r, -1.0, 1.0)))
    g, w = np.polynomial.legendre.leggauss(nodes)
    lo, hi = theta[:-1, None], theta[1:, None]
    th = (0.5 * (hi - lo) * g + 0.5 * (hi + lo)).ravel()
    wt = (0.5 * (hi - lo) * w).ravel()
    x = cx + r * np.sin(th)
    h = r * np.cos(th)
    # crossings of the vertical line at x with every edge (even-odd intervals), sorted
    crosses = (np.minimum(x0, x1) <= x[:, None]) & (x[:, None] < np.maximum(x0, x1))
    with np.errstate(divide="ignore", invalid="ignore"):
        yc = np.where(crosses, y0 + (x[:, None] - x0) * dy / dx, np.inf)
    yc = np.sort(yc, axis=1)
    lo_y, hi_y = yc[:, 0::2], yc[:, 1::2]
    n = min(lo_y.shape[1], hi_y.shape[1])
    lo_y, hi_y = lo_y[:, :n], hi_y[:, :n]
    finite = np.isfinite(lo_y) & np.isfinite(hi_y)
    seg = np.clip(np.minimum(hi_y, cy + h[:, None]) - np.maximum(lo_y, cy - h[:, None]), 0.0, None)
    length = np.sum(np.where(finite, seg, 0.0), axis=1)
    return float(np.sum(wt * length * r * np.cos(th)))


def test_polygon_disc_area_against_numeric_integration_and_shapely():
    shapely = pytest.importorskip("shapely")
    rng = np.random.default_rng(11)
    prisms = [prism(parts, ceiling=50.0) for parts in SHAPES]
    packed = PackedPrisms(prisms)
    discs = [(10.0, 8.0, 3.0), (10.0, 8.0, 6.0), (30.0, 25.0, 12.0), (30.0, -40.0, 9.0), (-40.0, 0.0, 25.0),
             (-50.0, -10.0, 4.0), (80.0, 0.0, 35.0), (0.0, 0.0, 500.0)]
    discs += [(float(rng.uniform(-80, 110)), float(rng.uniform(-80, 70)), float(rng.uniform(2, 60))) for _ in range(40)]
    for cx, cy, r in discs:
        got = packed.disc_area(cx, cy, r)
        circle = shapely.Point(cx, cy).buffer(r, quad_segs=4096)
        for k, p in enumerate(prisms):
            ref = strip_area(p.rings, cx, cy, r)
            assert got[k] == pytest.approx(ref, rel=1e-9, abs=1e-7), (k, cx, cy, r)
            # shapely's circle is an inscribed 16384-gon: it lacks about 2.5e-8 of the disc's area
            assert got[k] == pytest.approx(p.shapely().intersection(circle).area, rel=0, abs=5e-8 * math.pi * r * r)
    # exact cases: a disc inside the courtyard covers none of the L, a huge one all of it
    assert packed.disc_area(10.0, 8.5, 3.0)[0] == pytest.approx(0.0, abs=1e-9)
    assert packed.disc_area(0.0, 0.0, 1e4)[0] == pytest.approx(prisms[0].area)
    assert prisms[0].area == pytest.approx(60 * 20 + 25 * 30 - 10 * 7)
    # a half-plane through the centre: half the disc; the per-edge terms sum to it
    half = prism([[[(-100, 0), (100, 0), (100, 100), (-100, 100)]]])
    assert float(np.sum(edge_disc_areas(half.edges, 0.0, 0.0, 10.0))) == pytest.approx(50 * math.pi)
    # only the prisms whose [floor, ceiling] holds z count at z
    low = PackedPrisms([prism([[[(0, 0), (10, 0), (10, 10), (0, 10)]]], ceiling=20.0, floor=5.0)])
    assert low.disc_area(5.0, 5.0, 100.0, z=10.0)[0] == pytest.approx(100.0)
    assert low.disc_area(5.0, 5.0, 100.0, z=25.0)[0] == 0.0 and low.disc_area(5.0, 5.0, 100.0, z=2.0)[0] == 0.0


def test_obstacle_area_fraction_counts_prisms_and_cylinder_floors():
    e3 = np.zeros((0, 3))
    # a 100 x 100 square centred on the drone inside a 100 m disc: 1e4 / (pi 1e4)
    sq = PackedPrisms([prism([[[(-50, -50), (50, -50), (50, 50), (-50, 50)]]], ceiling=300.0)])
    w = World(np.zeros((0, 2)), np.zeros(0), np.zeros(0), e3, e3, np.zeros(0), prisms=sq)
    assert obstacle_area_fraction((0, 0, 250), 100.0, w) == pytest.approx(1 / math.pi)
    assert obstacle_area_fraction((0, 0, 350), 100.0, w) == 0.0  # above its roof
    # a cylinder of radius 50 on the drone: 1/4 of the disc, unless its floor is above the drone
    for floor, share in ((-math.inf, 0.25), (100.0, 0.25), (260.0, 0.0)):
        w = World(np.array([[0.0, 0.0]]), np.array([50.0]), np.array([400.0]), e3, e3, np.zeros(0),
                  cyl_f=np.array([floor]))
        assert obstacle_area_fraction((0, 0, 250), 100.0, w) == pytest.approx(share)


# --------------------------------------------------------------------------- clearance kernel


def test_packed_distances_against_prism_footprint_distance():
    rng = np.random.default_rng(5)
    prisms = [prism(parts, ceiling=float(c), floor=float(f)) for parts, f, c in
              zip(SHAPES, (-math.inf, 10.0, 0.0, 30.0), (40.0, 60.0, math.inf, 45.0))]
    packed = PackedPrisms(prisms)
    x, y, z = rng.uniform(-90, 120, 4000), rng.uniform(-90, 80, 4000), rng.uniform(-10, 80, 4000)
    h = packed.footprint_distance(x, y)
    d = packed.distance(x, y, z)
    for k, p in enumerate(prisms):
        ref_h = p.footprint_distance(x, y)
        np.testing.assert_allclose(h[:, k], ref_h, rtol=0, atol=1e-9)
        assert np.array_equal(h[:, k] == 0.0, p.contains(x, y) | (ref_h == 0.0))
        gap = np.maximum(np.maximum(p.floor - z, z - p.ceiling), 0.0)
        np.testing.assert_allclose(d[:, k], np.hypot(ref_h, gap), rtol=0, atol=1e-9)
    # rows of points against one prism each
    X, Y, Z = x.reshape(80, 50), y.reshape(80, 50), z.reshape(80, 50)
    which = rng.integers(0, len(prisms), 80)
    np.testing.assert_allclose(packed.paired_distance(X, Y, Z, which),
                               d.reshape(80, 50, -1)[np.arange(80), :, which], rtol=0, atol=1e-9)
    # the bounding-box bound never exceeds the distance; a subset keeps its prisms' rows
    assert np.all(packed.box_distance(x, y, z) <= d + 1e-9)
    sub = packed.take([3, 1])
    np.testing.assert_allclose(sub.distance(x, y, z), d[:, [3, 1]], rtol=0, atol=0)


def random_city(rng, n=60, size=400.0):
    """Random rotated rectangles (some with a courtyard), random floors and roofs."""
    out = []
    for _ in range(n):
        cx, cy = rng.uniform(0, size, 2)
        w, d, a = rng.uniform(8, 45), rng.uniform(8, 45), rng.uniform(0, math.pi)
        R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        rect = (np.array([[-w, -d], [w, -d], [w, d], [-w, d]]) / 2) @ R.T + (cx, cy)
        rings = [rect.tolist()]
        if rng.random() < 0.3:
            rings.append(((np.array([[-w, -d], [w, -d], [w, d], [-w, d]]) / 5) @ R.T + (cx, cy)).tolist())
        floor = -math.inf if rng.random() < 0.7 else float(rng.uniform(40, 70))
        out.append(prism([rings], ceiling=float(rng.uniform(20, 120)), floor=floor))
    return out


def test_rollout_clearance_kernel_against_footprint_distance():
    """The planner's pruned prism distance equals the brute-force minimum over every rollout
    point of ``Prism.footprint_distance`` combined with the vertical gap, wherever it is within
    the pruning distance (further away it may only be larger, never smaller)."""
    rng = np.random.default_rng(3)
    s = scen()
    s = s.replace(bounds=dataclasses.replace(s.bounds, x=(-100.0, 500.0), y=(-100.0, 500.0), z=(20.0, 120.0)))
    lp = LocalPlanner(s, "idwa")
    dyn = s.dynamics
    prisms = random_city(rng)
    packed = PackedPrisms(prisms)
    e2, e3 = np.zeros((0, 2)), np.zeros((0, 3))
    far = max(dyn.clearance_cap, 0.5 * lp.C) + lp.D + 1.0
    checked = 0
    for _ in range(40):
        p = np.array([*rng.uniform(0, 400, 2), rng.uniform(30, 110)])
        psi, gamma, v = rng.uniform(-math.pi, math.pi), rng.uniform(-0.4, 0.4), rng.uniform(0, 15)
        samples = window_samples(v, rng.uniform(-0.8, 0.8), rng.uniform(-0.5, 0.5), gamma, dyn)
        nv = dyn.window[0]
        pairs = samples.shape[0] // nv
        unit, _, _ = rollout(np.zeros(3), psi, gamma, np.ones(pairs), samples[:pairs, 1], samples[:pairs, 2],
                             lp.times, dyn.gamma_max)
        vs = samples[:, 0].reshape(nv, pairs)[:, 0]
        near = lp.relevant(p, World(e2, np.zeros(0), np.zeros(0), e3, e3, np.zeros(0), prisms=packed)).prisms
        got = lp.prism_distance(p, vs, unit, near) if len(near) else np.full(len(samples), np.inf)
        xyz = (p + vs[:, None, None, None] * unit[None]).reshape(-1, len(lp.times), 3)
        ref = np.full(len(samples), np.inf)
        # (a rollout stays within v_max * horizon = 45 m of p: a footprint further than 45 m + far
        # cannot come within far of it)
        for q in (q for q in prisms if float(q.footprint_distance(p[0], p[1])) <= 45.0 + far + 1.0):
            gap = np.maximum(np.maximum(q.floor - xyz[..., 2], xyz[..., 2] - q.ceiling), 0.0)
            ref = np.minimum(ref, np.hypot(q.footprint_distance(xyz[..., 0], xyz[..., 1]), gap).min(axis=1))
        exact = ref <= far
        checked += int(exact.sum())
        np.testing.assert_allclose(got[exact], ref[exact], rtol=0, atol=1e-9)
        assert np.all(got[~exact] > far - 1e-9)
    assert checked > 4000  # most states had buildings within reach


# --------------------------------------------------------------------------- flights

BUILDING = """
[[obstacles]]
polygon = [[150, -20], [230, -20], [230, 40], [200, 40], [200, 10], [150, 10]]
height = {height}
"""


def dense(xyz, sub=20):
    """The trajectory with ``sub`` points per 10 Hz step (chords: an arc of a step of at most
    1.5 m at the 18.75 m turn radius is within 0.015 m of its chord)."""
    t = np.linspace(0.0, 1.0, sub, endpoint=False)
    pts = xyz[:-1, None] + t[None, :, None] * (xyz[1:] - xyz[:-1])[:, None]
    return np.vstack([pts.reshape(-1, 3), xyz[-1:]])


def volume_clearance(s, pts):
    """Drone surface to every volume's solid, by Prism/Cylinder.footprint_distance (m, per point)."""
    out = np.full(len(pts), np.inf)
    for v in s.volumes:
        floor, ceiling = s.vertical_extent(v, "enu")
        gap = np.maximum(np.maximum(floor - pts[:, 2], pts[:, 2] - ceiling), 0.0)
        out = np.minimum(out, np.hypot(v.footprint_distance(pts[:, 0], pts[:, 1]), gap) - 0.5 * s.drone.diameter)
    return out


def test_drone_flies_round_a_polygon_building_on_its_path():
    s = scen(BUILDING.format(height=100))
    building = s.prisms[0]
    # the global path runs through the building: without the local planner seeing it, a flight
    # would pass through its walls
    line = np.linspace(STRAIGHT[0], STRAIGHT[1], 401)
    assert building.contains(line[:, 0], line[:, 1]).any()
    for local in ("dwa", "idwa"):
        d = fly(s, [STRAIGHT], local=local)["drones"][0]
        assert d["status"] == "success" and d["collision"] is None, local
        xyz = np.array(d["trajectory"]["xyz"])
        pts = dense(xyz)
        assert not building.contains(pts[:, 0], pts[:, 1]).any()
        clear = volume_clearance(s, pts)
        # admissible rollouts keep C / 2 = 5 m; the chords between steps lose at most 0.015 m
        assert clear.min() >= 0.5 * s.drone.safety_distance - 0.02, local
        # the flight's metric is the same distance at every step
        assert d["min_clearance"] == pytest.approx(volume_clearance(s, xyz).min(), abs=1e-9)
        # it went round the building: from y = -20 to 40 the wall spans the path's line
        assert np.abs(xyz[:, 1]).max() > 20.0


def test_drone_flies_over_a_low_roof():
    low = scen(BUILDING.format(height=30))  # the band is z 40-60: the roof is 10 m under it
    building = low.prisms[0]
    d = fly(low, [STRAIGHT], local="idwa")["drones"][0]
    assert d["status"] == "success"
    xyz = np.array(d["trajectory"]["xyz"])
    over = building.contains(xyz[:, 0], xyz[:, 1])
    assert over.sum() > 30  # it crossed the roof (the footprint is 50-80 m long on its line)
    on_way = xyz[:, 0] < 330  # (near the goal the drone curves in to land)
    assert np.abs(xyz[on_way, 1]).max() < 1.0  # straight on, not round
    clear = volume_clearance(low, dense(xyz))
    assert clear.min() >= 0.5 * low.drone.safety_distance
    # measured to the roof: the height above it where the drone is over the footprint
    assert d["min_clearance"] == pytest.approx(volume_clearance(low, xyz).min(), abs=1e-9)
    assert d["min_clearance"] <= float(np.min(xyz[over, 2] - 30.0 - 0.5))
    # the same building standing 100 m tall is flown round
    tall = fly(scen(BUILDING.format(height=100)), [STRAIGHT], local="idwa")["drones"][0]
    assert not building.contains(*np.array(tall["trajectory"]["xyz"])[:, :2].T).any()


def test_drone_flies_under_a_floor():
    # a polygon no-fly zone from 58 m up and a cylinder one from 57 m up, both across the path:
    # the drone passes under them (C / 2 = 5 m under 57 m: below 51.5 m)
    extra = """
[[no_fly_zones]]
polygon = [[100, -60], [140, -60], [140, 60], [100, 60]]
floor = 58
[[no_fly_zones]]
center = [260, 0]
radius = 40
floor = 57
"""
    s = scen(extra)
    for local in ("dwa", "idwa"):
        d = fly(s, [STRAIGHT], local=local)["drones"][0]
        assert d["status"] == "success", local
        xyz = np.array(d["trajectory"]["xyz"])
        assert s.prisms[0].contains(xyz[:, 0], xyz[:, 1]).any()
        assert (s.cylinders[0].footprint_distance(xyz[:, 0], xyz[:, 1]) == 0.0).any()
        assert np.abs(xyz[xyz[:, 0] < 330, 1]).max() < 1.0  # straight on (it curves in to land)
        assert volume_clearance(s, dense(xyz)).min() >= 0.5 * s.drone.safety_distance - 0.02
        assert d["min_clearance"] == pytest.approx(volume_clearance(s, xyz).min(), abs=1e-9)


def test_collision_with_a_prism_is_reported_with_its_label():
    # as tests/test_dynamic_flight.py's cylinder case: 7 m from a wall at 15 m/s cannot be avoided;
    # the wall is obstacles[1] (obstacles[0] is a cylinder far away)
    extra = """
[[obstacles]]
center = [300, 100]
radius = 10
height = 400
[[obstacles]]
polygon = [[7, -40], [12, -40], [12, 40], [7, 40]]
height = 400
"""
    s = scen(extra)
    s = s.replace(dynamics=dataclasses.replace(s.dynamics, initial_speed=15.0))
    d = fly(s, [STRAIGHT], local="dwa")["drones"][0]
    assert d["status"] == "collision"
    assert d["collision"]["with"] == "obstacles[1]" and 0.0 < d["collision"]["time"] < 1.0
    assert d["min_clearance"] < 0.0
