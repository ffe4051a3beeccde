"""swarmpath: 3D drone path planning with swarm-intelligence optimizers."""

__all__ = ["__version__", "plan", "load_scenario", "PlanResult", "Scenario"]

# The one place the version is written: pyproject.toml reads it from here at build time, so
# the installed metadata agrees, and nothing pays importlib.metadata's import (~0.1 s) for it.
__version__ = "0.1.0"


def __getattr__(name):
    # Lazy attributes keep `import swarmpath` (and `swarmpath --help`) fast.
    if name in ("plan", "PlanResult"):
        from swarmpath import planner

        return getattr(planner, name)
    if name in ("load_scenario", "Scenario"):
        from swarmpath import scenario

        return getattr(scenario, name)
    raise AttributeError(f"module 'swarmpath' has no attribute {name!r}")
