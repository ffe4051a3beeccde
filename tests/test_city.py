"""A real city: central Helsinki's OpenStreetMap buildings (the built-in ``helsinki``).

The default plan is feasible, and an independent dense sampling of the path against every
building's footprint (``Prism.footprint_distance``, the count rule of docs/model.md §2.3)
agrees; in a lower band, where most buildings stand in the way, ``auto`` takes the waypoints
its route needs and flies around them.
"""

import numpy as np
import pytest

import swarmpath
from swarmpath.geometry import segment_points
from swarmpath.scenario import builtin_text, load_scenario, parse_scenario


def clear_of_every_volume(scenario, path, spacing=0.5):
    """Each segment sampled every ``spacing`` m; a sample within D of a footprint that counts
    for its segment (lowest point below ceiling + D + C, highest above floor - D - C) collides.
    Returns the smallest horizontal distance to a counted footprint."""
    D, C = scenario.drone.diameter, scenario.drone.safety_distance
    worst = np.inf
    boxes = np.array([v.bbox for v in scenario.volumes])
    for p, q in zip(path[:-1], path[1:]):
        pts = segment_points(np.array([p, q]), spacing)
        lo, hi = min(p[2], q[2]), max(p[2], q[2])
        x0, x1 = pts[:, 0].min() - D - C, pts[:, 0].max() + D + C
        y0, y1 = pts[:, 1].min() - D - C, pts[:, 1].max() + D + C
        near = np.flatnonzero((boxes[:, 0] <= x1) & (boxes[:, 2] >= x0) & (boxes[:, 1] <= y1) & (boxes[:, 3] >= y0))
        for k in near.tolist():
            v = scenario.volumes[k]
            f, c = scenario.vertical_extent(v, "enu")
            if lo < c + D + C and hi > f - D - C:
                worst = min(worst, float(np.min(v.footprint_distance(pts[:, 0], pts[:, 1]))))
    return worst


def test_helsinki_default_plan_is_feasible_and_clear():
    s = load_scenario("helsinki")
    assert len(s.prisms) == 384
    r = swarmpath.plan(s, seed=0)
    assert r.feasible and r.route_exists
    assert clear_of_every_volume(s, r.waypoints) > s.drone.diameter
    # it flies over the low roofs and around the tall blocks: shorter than 1.1 x the straight line
    straight = float(np.linalg.norm(np.subtract(s.missions[0].goal, s.missions[0].start)))
    assert r.path_length < 1.1 * straight


@pytest.mark.slow
def test_helsinki_low_band_flies_around_the_buildings():
    text = builtin_text("helsinki", absolute_paths=True).replace("z = [15, 60]", "z = [10, 45]")
    s = parse_scenario(text, source="helsinki-low.toml")
    r = swarmpath.plan(s, seed=0)
    assert r.feasible
    assert r.waypoints.shape[0] - 2 > 10  # the route turns more often than the paper's 10 waypoints allow
    assert clear_of_every_volume(s, r.waypoints) > s.drone.diameter


@pytest.mark.slow
def test_helsinki_low_band_missions_from_the_edge_and_courtyards():
    # missions drawn at random in the low band (10-45 m) that once failed: a start in a notch
    # at the map's west edge whose route the taut step could not tighten (now the graph's own
    # route is flown), and a start above a low roof, walled in by the count rule (no route)
    text = builtin_text("helsinki", absolute_paths=True).replace("z = [15, 60]", "z = [10, 45]").replace(
        "[[missions]]", "[[missions]]\nstart = [-377.3, -526.0, 30]\ngoal = [136.5, 206.1, 30]\n"
        "[[missions]]\nstart = [109.6, -322.3, 30]\ngoal = [-367.2, -676.9, 30]\n[[missions]]", 1)
    s = parse_scenario(text, source="helsinki-low.toml")
    r = swarmpath.plan(s, mission=0, seed=0)
    assert r.feasible and clear_of_every_volume(s, r.waypoints) > s.drone.diameter
    r = swarmpath.plan(s, mission=1, seed=0)
    assert r.route_exists is False and not r.feasible
    # the start is above a roof but within its D + C: every segment from it counts the building
    v = next(v for v in s.prisms if float(v.footprint_distance(109.6, -322.3)) <= s.drone.diameter)
    assert 30 < v.ceiling + s.drone.diameter + s.drone.safety_distance
