"""Missions: read a flight plan, check that it can be flown, repair it (docs/check.md).

* :func:`~swarmpath.mission.check.check_path`: every problem of an ENU path in a scenario
  (volumes, ground, band, radars); no error is the cost's ``feasible``;
* :func:`~swarmpath.mission.read.read_mission`: a QGroundControl plan, QGC WPL 110, a swarmpath
  plan JSON, GeoJSON, KML or CSV into the scenario's ENU frame;
* :func:`~swarmpath.mission.reroute.reroute`: replan only the legs that are not clear;
  :func:`~swarmpath.mission.write.render_mission` writes the result in the mission's format.

Kept apart from the planner: ``swarmpath check``, ``swarmpath reroute`` and the tests share it.
"""

from swarmpath.mission.check import Problem, check_path, errors

__all__ = ["Problem", "check_path", "errors"]
