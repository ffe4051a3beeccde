"""Importers for a scenario's ``[[sources]]``: GeoJSON, ED-269, ED-318, OSM, QGC geofences.

:func:`load_source` is what :mod:`swarmpath.scenario` calls for each ``[[sources]]`` table.
"""

from __future__ import annotations

from swarmpath.errors import UserError

__all__ = ["SourceError", "load_source"]


class SourceError(UserError, ValueError):
    """A source cannot be read: ``key`` is the scenario key path (``sources[0].file``) and
    ``problem`` one line naming the file and the feature."""

    def __init__(self, key: str, problem: str) -> None:
        self.key, self.problem = key, problem
        super().__init__(f"{key}: {problem}")


def load_source(spec: dict, key: str, *, base, origin, bounds, margin: float):
    """The volumes of one ``[[sources]]`` table and the warnings it gives: ``(volumes, notes)``.

    ``spec``: the table as TOML gave it; ``key``: ``sources[i]``; ``base``: the folder ``file``
    is relative to (None: the current one); ``origin``: the scenario's geodetic origin (or
    None); ``bounds``: the scenario's :class:`~swarmpath.scenario.Bounds`; every shape is
    cropped to the bounds widened by ``margin`` (D + C). Each volume's ``source`` is ``key``.
    """
    raise SourceError(key, "[[sources]] is not supported yet")
