"""Defaults the library and the command line share, importable without numpy (``--help``)."""

AUTO_EVALUATIONS = 1000
"""The evaluation budget of the recommended planner ``auto`` (``--evaluations``)."""

ENCODINGS = ("cartesian", "spherical", "spherical-spso", "spherical-metabox")
"""The optimizers' decision vectors (``--encoding``, swarmpath.encoding, docs/model.md §2.1.2)."""
