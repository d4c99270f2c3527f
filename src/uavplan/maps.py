"""A mission on a map: the route, its points and its take-off and landing on a Leaflet map
(folium), for ``uavplan plot route ... --map FILE.html``.

The page draws the mission's waypoints as built for export (:func:`uavplan.formats.missions.build_mission`):
the route's legs, its level or competition turns and its helices in their own colours, the
take-off's climb-out and the landing's descent, every correction point by kind (V, H) with the
unreliable ones ringed, and A, B, home, the take-off point and the touchdown. Leaflet itself
(``assets/leaflet``) is written into the page, so everything but the map tiles draws with no
network; the tiles (OpenStreetMap's) are loaded when the page is viewed.

Examples
--------
>>> from uavplan import load_instance
>>> from uavplan.geodesy import Origin
>>> field = load_instance("gmcm2019-1").with_options(origin=Origin(30.5, 114.3, 50.0))
>>> html = mission_map_html(field, [0, 503, 69, 506, 28, 183, 194, 450, 594, 397, 612])
>>> "L.polyline" in html and "unpkg" not in html and "cdn.jsdelivr" not in html
True
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

import numpy as np

__all__ = ["mission_map_html", "ROLE_COLOURS", "KIND_COLOURS"]

#: The colour of each kind of piece of the path, by the waypoint role it ends at.
ROLE_COLOURS = {"route": "#1f77b4", "arc": "#ff7f0e", "tangent": "#ff7f0e", "helix": "#d62728",
                "climb-out": "#2ca02c", "landing": "#9467bd"}
#: Colours of the field's points by kind.
KIND_COLOURS = {"V": "#2ca02c", "H": "#9467bd", "A": "#000000", "B": "#000000"}
LEAFLET = Path(__file__).parent / "assets" / "leaflet"


def _kind(previous: str, role: str) -> str:
    """What the segment ending at a waypoint of ``role`` (after one of ``previous``) is part of."""
    if role in ("takeoff", "climb-out") or previous in ("takeoff", "climb-out"):
        return "climb-out"
    if role in ("landing", "touchdown"):
        return "landing"
    if role in ("arc", "tangent"):
        return "arc"
    return "helix" if role == "helix" else "route"


def _pieces(mission) -> list[tuple[str, list[list[float]]]]:
    """Runs of the path of one kind, each ``(kind, [[lat, lon], ...])``, joined end to end."""
    points = mission.points
    out: list[tuple[str, list[list[float]]]] = []
    for number in range(1, len(points)):
        kind = _kind(points[number - 1].role, points[number].role)
        end = [float(mission.latitude[number]), float(mission.longitude[number])]
        if out and out[-1][0] == kind:
            out[-1][1].append(end)
        else:
            out.append((kind, [[float(mission.latitude[number - 1]), float(mission.longitude[number - 1])], end]))
    return out


def _inline_leaflet(html: str) -> str:
    """The page with Leaflet's script and style written in, in place of folium's links to them."""
    script = (LEAFLET / "leaflet.js").read_text(encoding="utf-8")
    style = (LEAFLET / "leaflet.css").read_text(encoding="utf-8")
    import re

    html, scripts = re.subn(r'<script src="[^"]*leaflet\.js"></script>', lambda _: f"<script>{script}</script>", html)
    html, styles = re.subn(r'<link rel="stylesheet" href="[^"]*leaflet\.css"\s*/?>', lambda _: f"<style>{style}</style>",
                           html)
    if scripts != 1 or styles != 1:
        raise RuntimeError("folium's page did not link Leaflet as expected; uavplan cannot write it in")
    # folium's icon font for its markers: the map uses circles, and its font links are not loaded
    return re.sub(r"<style>/\*\s*\n \* Glyphicons Halflings.*?</style>", "", html, flags=re.DOTALL)


def mission_map_html(instance, route: Sequence[int], options=None, title: str = "") -> str:
    """The HTML page of ``route``'s mission on a map (see the module). ``options``: the
    mission's :class:`~uavplan.formats.autopilots.MissionOptions` (a fixed-wing profile adds
    the take-off and landing).

    Raises
    ------
    InstanceError
        A field without an origin, or a route that cannot be exported.
    """
    import folium

    from .formats.missions import build_mission

    mission = build_mission(instance, route, instance.origin, options=options)
    latitudes, longitudes = mission.latitude, mission.longitude
    figure = folium.Map(location=[float(np.mean(latitudes)), float(np.mean(longitudes))], zoom_start=10,
                        tiles="OpenStreetMap", control_scale=True)
    figure.default_js = [item for item in figure.default_js if item[0] == "leaflet"]
    figure.default_css = [item for item in figure.default_css if item[0] == "leaflet_css"]
    names = {"route": "route legs", "arc": "turns", "helix": "helices (steep legs)", "climb-out": "take-off climb-out",
             "landing": "landing descent"}
    for kind, positions in _pieces(mission):
        folium.PolyLine(positions, color=ROLE_COLOURS[kind], weight=4 if kind == "route" else 3, opacity=0.9,
                        tooltip=names[kind]).add_to(figure)
    rows = iter(mission.evaluation.rows)
    for number, point in enumerate(mission.points):
        position = [float(latitudes[number]), float(longitudes[number])]
        if point.point_id is not None:
            row = next(rows)
            label = (f"{point.kind} {point.point_id}{' (unreliable)' if point.unreliable else ''}: arrives with "
                     f"vertical {row.vertical_before:.2f}, horizontal {row.horizontal_before:.2f}")
            folium.CircleMarker(position, radius=7 if point.kind in ("A", "B") else 5,
                                color="#d62728" if point.unreliable else KIND_COLOURS[point.kind],
                                weight=3 if point.unreliable else 1, dash_array="3" if point.unreliable else None,
                                fill=True, fill_color=KIND_COLOURS[point.kind], fill_opacity=0.9,
                                tooltip=label).add_to(figure)
        elif point.role in ("takeoff", "touchdown"):
            folium.CircleMarker(position, radius=6, color="#000000", fill=True, fill_color="#ffffff",
                                tooltip="take-off" if point.role == "takeoff" else "touchdown (NAV_LAND)").add_to(figure)
    home = mission.home_position
    folium.CircleMarker([home[0], home[1]], radius=8, color="#000000", weight=2, fill=True, fill_color="#ffd700",
                        tooltip=f"home, {home[2]:,.1f} m (ellipsoidal)").add_to(figure)
    figure.fit_bounds([[float(latitudes.min()), float(longitudes.min())], [float(latitudes.max()), float(longitudes.max())]])
    if title:
        figure.get_root().html.add_child(folium.Element(
            f'<div style="position:fixed;top:8px;left:50px;z-index:9999;background:white;padding:4px 8px;'
            f'font:13px sans-serif;border-radius:4px">{_escape(title)}</div>'))
    figure.get_root().html.add_child(folium.Element(
        f'<script>window.uavplanMission = {json.dumps({"waypoints": len(mission.points), "name": mission.name})};'
        f'</script>'))
    return _inline_leaflet(figure.get_root().render())


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
