"""Longitude / latitude picture of an exported GeoJSON file (``swarmpath export -f geojson``).

It draws the file as written — read back with ``json``, not from the plan — so the figure shows
what a GIS tool would load: path, waypoints, obstacle and no-fly polygons (a polygon volume's
holes left empty, its parts all drawn), radar range rings.

    python -m swarmpath.viz.geo out/plan.geojson docs/img/export-geojson.png
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from swarmpath.errors import UserError
from swarmpath.viz.scene import NO_FLY_COLOR, OBSTACLE_COLOR, RADAR_COLOR, plt, save_figure

__all__ = ["geojson_figure", "save_geojson_figure"]

_FILL = {"obstacle": (OBSTACLE_COLOR, 0.5), "no_fly_zone": (NO_FLY_COLOR, 0.35)}


def _oriented(rings) -> list:
    """A polygon's rings as (lon, lat) arrays, open, the exterior counter-clockwise and the holes
    clockwise (so that the nonzero fill rule leaves the holes empty)."""
    from swarmpath.airspace.volumes import ring_area

    out = []
    for k, ring in enumerate(rings):
        xy = np.asarray(ring, dtype=float)[:, :2]
        if len(xy) > 1 and np.array_equal(xy[0], xy[-1]):
            xy = xy[:-1]
        out.append(xy if (ring_area(xy) > 0) == (k == 0) else xy[::-1])
    return out


def geojson_figure(doc: dict, title: str = ""):
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    from swarmpath.viz.volumes import footprint_path

    fig, ax = plt.subplots(figsize=(6.5, 6.5))
    lats = []
    filled = {kind: [] for kind in _FILL}  # every obstacle / zone ring, drawn as one path per kind
    for f in doc.get("features", []):
        kind = f.get("properties", {}).get("kind")
        g = f["geometry"]
        if g["type"] in ("Polygon", "MultiPolygon"):
            polygons = [g["coordinates"]] if g["type"] == "Polygon" else g["coordinates"]
            if kind in _FILL:
                for rings in polygons:
                    filled[kind] += _oriented(rings)
            else:
                for rings in polygons:
                    ring = rings[0]
                    ax.plot([c[0] for c in ring], [c[1] for c in ring], color=RADAR_COLOR, linestyle="--",
                            linewidth=0.9)
        elif g["type"] == "LineString":
            lon, lat = [c[0] for c in g["coordinates"]], [c[1] for c in g["coordinates"]]
            if kind == "path":
                ax.plot(lon, lat, color="tab:blue", linewidth=2, label="path")
                lats += lat
            else:
                ax.plot(lon, lat, color="m", linestyle=":", linewidth=1)
        elif g["type"] == "Point":
            role = f["properties"].get("role")
            marker, color, size = {"start": ("o", "green", 40), "goal": ("*", "black", 80)}.get(role, (".", "tab:blue", 30))
            ax.scatter(g["coordinates"][0], g["coordinates"][1], marker=marker, color=color, s=size, zorder=3)
    for kind, rings in filled.items():
        if rings:
            color, alpha = _FILL[kind]
            vertices, codes = footprint_path(rings)
            ax.add_artist(PathPatch(MplPath(vertices, codes), color=color, alpha=alpha, linewidth=0, gid=kind))
            ax.update_datalim(vertices)
    ax.autoscale_view()
    if lats:  # metres are equal on both axes: one degree of longitude is cos(lat) of one of latitude
        ax.set_aspect(1.0 / math.cos(math.radians(sum(lats) / len(lats))))
    ax.set_xlabel("longitude (deg)")
    ax.set_ylabel("latitude (deg)")
    ax.ticklabel_format(useOffset=False)
    ax.grid(True, linewidth=0.3)
    ax.set_title(title)
    return fig


def save_geojson_figure(geojson_path, out_path) -> Path:
    path = Path(geojson_path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise UserError(f"{path}: cannot read GeoJSON ({exc})") from None
    if not isinstance(doc, dict) or doc.get("type") != "FeatureCollection":
        raise UserError(f"{path}: type: expected a GeoJSON FeatureCollection")
    save_figure(geojson_figure(doc, title=path.name), out_path)
    return Path(out_path)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print("usage: python -m swarmpath.viz.geo FILE.geojson OUT.png", file=sys.stderr)
        return 2
    try:
        print(f"wrote {save_geojson_figure(*argv)}")
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
