"""Dynamic environment (docs/model.md §4): kinematics, dynamic window, DWA / IDWA, multi-drone flights.

``swarmpath.dynamic.simulate.simulate(scenario, planner, local, ...)`` plans a global path per
drone and flies them (``fly`` flies given paths); ``load_flight(path)`` reads a
``swarmpath.flight/1`` JSON back, checking every field (``parse_flight`` checks a dict).
"""

from swarmpath.dynamic.io import FLIGHT_FORMAT, FlightFormatError, load_flight, parse_flight, write_flight

__all__ = ["FLIGHT_FORMAT", "FlightFormatError", "load_flight", "parse_flight", "write_flight", "fly",
           "flight_summary"]


def __getattr__(name):
    # Lazy: the simulation pulls in the optimizers. (The submodule ``simulate`` shares its
    # name with the function; import the function from ``swarmpath.dynamic.simulate``.)
    if name in ("fly", "flight_summary", "plan_global_paths"):
        import importlib

        return getattr(importlib.import_module("swarmpath.dynamic.simulate"), name)
    raise AttributeError(f"module 'swarmpath.dynamic' has no attribute {name!r}")
