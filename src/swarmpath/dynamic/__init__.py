"""Dynamic environment (SPEC 4): kinematics, dynamic window, DWA / IDWA, multi-drone flights.

``simulate(scenario, planner, local, ...)`` plans a global path per drone and flies them;
``load_flight(path)`` reads a ``swarmpath.flight/1`` JSON back.
"""

from swarmpath.dynamic.io import FLIGHT_FORMAT, FlightFormatError, load_flight, write_flight

__all__ = ["FLIGHT_FORMAT", "FlightFormatError", "load_flight", "write_flight", "simulate", "fly"]


def __getattr__(name):
    if name in ("simulate", "fly", "flight_summary", "plan_global_paths"):
        from swarmpath.dynamic import simulate as _sim

        return getattr(_sim, name)
    raise AttributeError(f"module 'swarmpath.dynamic' has no attribute {name!r}")
