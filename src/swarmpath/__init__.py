"""swarmpath: 3D drone path planning with swarm-intelligence optimizers."""

from importlib.metadata import PackageNotFoundError, version as _version

try:
    __version__ = _version("swarmpath")
except PackageNotFoundError:  # running from a source tree without install
    __version__ = "0.0.0"

__all__ = ["__version__", "plan", "load_scenario", "PlanResult", "Scenario"]


def __getattr__(name):
    # Lazy attributes keep `import swarmpath` (and `swarmpath --help`) fast.
    if name in ("plan", "PlanResult"):
        from swarmpath import planner

        return getattr(planner, name)
    if name in ("load_scenario", "Scenario"):
        from swarmpath import scenario

        return getattr(scenario, name)
    raise AttributeError(f"module 'swarmpath' has no attribute {name!r}")
