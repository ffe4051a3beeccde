"""Fleet planning: several drones deconflicted in space and time before take-off (docs/fleet.md).

``plan_fleet(scenario)`` plans every ``[[missions]]`` entry, times the drones along their paths
so that no two come closer than the ``[fleet]`` separation at any instant (and none comes
within radius + D of a moving sphere), and checks the result exactly in continuous time.
Heavy modules are imported on first use only.
"""

from __future__ import annotations

__all__ = ["plan_fleet", "FleetPlan", "FleetDrone", "FleetInputError", "Trajectory", "closest_approach",
           "save_fleet", "load_fleet"]


def __getattr__(name):
    if name in ("plan_fleet", "FleetPlan", "FleetDrone", "FleetInputError", "FleetSettings", "fleet_settings"):
        from swarmpath.fleet import deconflict

        return getattr(deconflict, name)
    if name in ("Trajectory", "closest_approach"):
        from swarmpath.fleet import trajectories

        return getattr(trajectories, name)
    if name in ("save_fleet", "load_fleet"):
        from swarmpath.fleet import io

        return getattr(io, name)
    raise AttributeError(f"module 'swarmpath.fleet' has no attribute {name!r}")
