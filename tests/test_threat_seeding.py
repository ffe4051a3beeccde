"""The route seeding weighs the danger band (docs/model.md §8.1, step 3): with many obstacles
the homotopy classes are ranked by length and also by length + the threat's estimate.

A hand-built field: start and goal on either side of a big cylinder that sits below their line,
so the way over it is the shorter; a chain of small cylinders lines that way on its outer side,
inside the danger band, with narrow gaps between them (many classes over the top, all of about
the same length, every one hugging the chain); the way under is longer and clear. Filler
cylinders far from both ways make the field dense (more than 96 circles). The truth comes from
the cost of two hand-made paths: over the top (the shortest way, in the chain's band) and under
(longer, out of every band but the big cylinder's).
"""

import math

import numpy as np

import swarmpath
from swarmpath.cost import PathCost
from swarmpath.scenario import parse_scenario

START, GOAL = (100.0, 500.0), (900.0, 500.0)
BIG, R_BIG = (500.0, 470.0), 100.0
R_SMALL, GAP_FROM_ROUTE = 2.0, 4.0  # a chain cylinder's radius; its wall's distance from the way over


def _way(sign: float, clear: float) -> np.ndarray:
    """The taut way around the big cylinder (over: sign +1, under: -1) at ``clear`` from its
    axis: tangent, arc, tangent, sampled every few metres (2D)."""
    c = np.array(BIG)
    pts = []
    angles = []
    for p in (START, GOAL):
        v = np.array(p) - c
        L = math.hypot(*v)
        a = math.atan2(v[1], v[0])
        off = math.acos(clear / L)
        angles.append(a - sign * off if p is START else a + sign * off)
    a0, a1 = angles
    a0 = a0 % (2 * math.pi)
    a1 = a1 % (2 * math.pi)
    if sign > 0 and a1 > a0:
        a1 -= 2 * math.pi
    if sign < 0 and a1 < a0:
        a1 += 2 * math.pi
    t0 = c + clear * np.array([math.cos(a0), math.sin(a0)])
    t1 = c + clear * np.array([math.cos(a1), math.sin(a1)])
    arc = c + clear * np.column_stack([np.cos(np.linspace(a0, a1, 40)), np.sin(np.linspace(a0, a1, 40))])
    for a, b in ((np.array(START), t0),):
        pts += list(a + np.linspace(0, 1, 40, endpoint=False)[:, None] * (b - a))
    pts += list(arc)
    pts += list(t1 + np.linspace(0, 1, 41)[1:, None] * (np.array(GOAL) - t1))
    return np.array(pts)


def _chain() -> np.ndarray:
    """The small cylinders' centres: every 9 m along the way over, on its outer side, their
    walls GAP_FROM_ROUTE from it (so the way over is in their band), none near start or goal."""
    way = _way(1.0, R_BIG + 1.0)
    seg = np.diff(way, axis=0)
    s = np.concatenate(([0.0], np.cumsum(np.hypot(*seg.T))))
    out = []
    for t in np.arange(30.0, s[-1] - 30.0, 9.0):
        k = min(np.searchsorted(s, t, side="right") - 1, seg.shape[0] - 1)
        d = seg[k] / np.hypot(*seg[k])
        p = way[k] + (t - s[k]) * d
        out.append(p + (1.0 + R_SMALL + GAP_FROM_ROUTE) * np.array([-d[1], d[0]]))
    return np.array(out)


def _scenario():
    lines = ['name = "chain"', "[bounds]", "x = [0, 1000]", "y = [0, 1000]", "z = [50, 250]",
             "[drone]", "diameter = 1.0", "safety_distance = 10.0",
             "[[missions]]", f"start = [{START[0]}, {START[1]}, 150]", f"goal = [{GOAL[0]}, {GOAL[1]}, 150]",
             "[[obstacles]]", f"center = [{BIG[0]}, {BIG[1]}]", f"radius = {R_BIG}", "height = 400"]
    filler = [(x, 950.0) for x in np.arange(100.0, 1000.0, 30.0)]
    for x, y in list(_chain()) + filler:
        lines += ["[[obstacles]]", f"center = [{x:.4f}, {y:.4f}]", f"radius = {R_SMALL}", "height = 400"]
    return parse_scenario("\n".join(lines) + "\n", source="chain.toml")


def _hand_path(cost, sign: float, clear: float) -> np.ndarray:
    """A hand-made path along the way over (+1) or under (-1) at ``clear`` from the big
    cylinder's axis, ``cost.n`` waypoints at the cruise altitude: the way's two tangent points
    (the chord between them stays out of the cylinder: its arc is short), the others evenly on
    its two straight legs."""
    way = _way(sign, clear)
    t0, t1 = way[40], way[79]  # the arc's ends
    legs = [(np.array(START), t0), (t1, np.array(GOAL))]
    L = [math.hypot(*(b - a)) for a, b in legs]
    k0 = round((cost.n - 2) * L[0] / sum(L))
    pts = [a + f * (b - a) for (a, b), k in zip(legs, (k0, cost.n - 2 - k0)) for f in np.arange(1, k + 1) / (k + 1)]
    pts = pts[:k0] + [t0, t1] + pts[k0:]
    return np.column_stack((np.array(pts), np.full(cost.n, 150.0))).reshape(-1)


def test_dense_field_seeds_the_clear_longer_way():
    scenario = _scenario()
    assert len(scenario.cylinders) > 96  # the dense (Delaunay) graph, where the rule applies
    plan = swarmpath.plan(scenario, seed=0)
    cost = PathCost(scenario, waypoints=plan.waypoints.shape[0] - 2)
    # the truth, independently: the hand-made ways' costs (over: between the big cylinder and
    # the chain, in the chain's band whatever it does; under: just outside the big one's band)
    over = cost.breakdown(_hand_path(cost, 1.0, R_BIG + 3.5))
    under = cost.breakdown(_hand_path(cost, -1.0, R_BIG + 1.0 + 10.5))
    assert over.feasible and under.feasible
    assert over.length < under.length - 20.0  # over is the shorter way ...
    assert under.total < over.total - 20.0  # ... and under the much cheaper one
    assert plan.cost.feasible
    assert plan.cost.total <= under.total + 0.5  # the plan takes the way under, as good as the hand-made one
    assert np.all(plan.waypoints[1:-1, 1] < 500.0)
