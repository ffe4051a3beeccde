"""swarmpath: 3D drone path planning with swarm-intelligence optimizers."""

__all__ = ["__version__", "plan", "load_scenario", "PlanResult", "Scenario"]


def _package_version() -> str:
    # importlib.metadata costs ~0.1-0.2 s to import: only pay it when the version is asked for.
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("swarmpath")
    except PackageNotFoundError:  # running from a source tree without install
        return "0.0.0"


def __getattr__(name):
    # Lazy attributes keep `import swarmpath` (and `swarmpath --help`) fast.
    if name == "__version__":
        globals()["__version__"] = v = _package_version()
        return v
    if name in ("plan", "PlanResult"):
        from swarmpath import planner

        return getattr(planner, name)
    if name in ("load_scenario", "Scenario"):
        from swarmpath import scenario

        return getattr(scenario, name)
    raise AttributeError(f"module 'swarmpath' has no attribute {name!r}")
