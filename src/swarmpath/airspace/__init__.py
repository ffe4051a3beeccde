"""The airspace: the volumes a path keeps clear of, and where they come from.

* :mod:`swarmpath.airspace.volumes`: :class:`Cylinder` and :class:`Prism` (polygon volumes).
* :mod:`swarmpath.airspace.sources`: importers for GeoJSON, EUROCAE ED-269 / ED-318 geozones,
  OpenStreetMap buildings and QGroundControl geofences (a scenario's ``[[sources]]``).
"""

from swarmpath.airspace.volumes import KINDS, REFERENCES, Cylinder, Prism, normalise_parts

__all__ = ["Cylinder", "Prism", "KINDS", "REFERENCES", "normalise_parts"]
