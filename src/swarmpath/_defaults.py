"""Defaults the library and the command line share, importable without numpy (``--help``)."""

AUTO_EVALUATIONS = 1000
"""The evaluation budget of the recommended planner ``auto`` (``--evaluations``)."""
