"""Longitude / latitude picture of an exported GeoJSON file (``swarmpath export -f geojson``).

It draws the file as written — read back with ``json``, not from the plan — so the figure shows
what a GIS tool would load: path, waypoints, obstacle and no-fly polygons, radar range rings.

    python -m swarmpath.viz.geo out/plan.geojson docs/img/export-geojson.png
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from swarmpath.errors import UserError
from swarmpath.viz.scene import NO_FLY_COLOR, OBSTACLE_COLOR, RADAR_COLOR, plt, save_figure

__all__ = ["geojson_figure", "save_geojson_figure"]

_FILL = {"obstacle": (OBSTACLE_COLOR, 0.5), "no_fly_zone": (NO_FLY_COLOR, 0.35)}


def geojson_figure(doc: dict, title: str = ""):
    fig, ax = plt.subplots(figsize=(6.5, 6.5))
    lats = []
    for f in doc.get("features", []):
        kind = f.get("properties", {}).get("kind")
        g = f["geometry"]
        if g["type"] == "Polygon":
            ring = g["coordinates"][0]
            lon, lat = [c[0] for c in ring], [c[1] for c in ring]
            if kind in _FILL:
                color, alpha = _FILL[kind]
                ax.fill(lon, lat, color=color, alpha=alpha, linewidth=0)
            else:
                ax.plot(lon, lat, color=RADAR_COLOR, linestyle="--", linewidth=0.9)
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
