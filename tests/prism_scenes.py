"""A small scenario with polygon volumes for the figure, page and export tests.

helpers.BASE's map (x, y in [-100, 200], band z in [40, 60], D = 1, C = 10, start (0, 0, 50),
goal (100, 0, 50)) with, worked out by hand:

* obstacles[0] "Courtyard" (way/1): a 60 x 60 square with a 20 x 20 hole, ceiling 30, on the
  ground: area 3600 - 400 = 3200, perimeter 240 + 80 = 320, walls 4 + 4;
* obstacles[1]: two parts floating from 5 to 25: a right triangle with legs 40 and 30 (area
  600, perimeter 120) and a 20 x 20 square (area 400, perimeter 80);
* obstacles[2]: a cylinder of radius 10 from 20 to 35;
* no_fly_zones[0] "Zone A": a 60 x 40 rectangle (area 2400) from 45 to 55;
* no_fly_zones[1]: an 80 x 60 rectangle (area 4800) up to 99999 m, from the ground.
"""

from helpers import scenario

PRISMS = """
[[obstacles]]
polygon = [[[20, 20], [80, 20], [80, 80], [20, 80]], [[40, 40], [40, 60], [60, 60], [60, 40]]]
height = 30
name = "Courtyard"
id = "way/1"
[[obstacles]]
polygon = [[[[120, 20], [160, 20], [160, 50]]], [[[170, 20], [190, 20], [190, 40], [170, 40]]]]
height = 25
floor = 5
[[obstacles]]
center = [-50, 150]
radius = 10
height = 35
floor = 20
[[no_fly_zones]]
polygon = [[-80, -80], [-20, -80], [-20, -40], [-80, -40]]
floor = 45
ceiling = 55
name = "Zone A"
[[no_fly_zones]]
polygon = [[100, 120], [180, 120], [180, 180], [100, 180]]
ceiling = 99999
"""

AREAS = {0: 3200.0, 1: 1000.0, 3: 2400.0, 4: 4800.0}  # volume index in Scenario.volumes -> footprint area


def prism_scenario():
    return scenario(PRISMS)
