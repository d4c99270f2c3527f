"""The mission on a map (uavplan plot route --map): written by folium with Leaflet in the page, so
that in Chromium with every network request refused the route layer, its points and the take-off
and landing still draw; only the tiles are missing."""

from __future__ import annotations

import os
import re
import shutil

import pytest

from commands import run_cli
from hostile import refused

ORIGIN = "30.5,114.3,50"


def _rendered(path):
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        pytest.skip("Chromium is not installed (apt-get install chromium; .ci/run installs it where it may)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("playwright is not installed (pip install '.[test]')")
    home = path.parent / "browser-home"  # Chromium's crash reports and dconf go under $HOME: the test's folder
    home.mkdir(exist_ok=True)
    environment = dict(os.environ, HOME=str(home), XDG_CONFIG_HOME=str(home / "config"),
                       XDG_CACHE_HOME=str(home / "cache"))
    errors, refused_requests = [], []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium, env=environment, args=[
            "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
            "--disable-sync", "--no-first-run"])
        try:
            page = browser.new_page()

            def refuse(route):  # no network: only the page itself loads
                refused_requests.append(route.request.url)
                route.abort()

            page.route(re.compile(r"^https?://"), refuse)
            page.on("pageerror", lambda error: errors.append(str(error)))
            page.goto(path.as_uri())
            page.wait_for_selector(".leaflet-overlay-pane path", state="attached", timeout=60_000)
            drawn = page.evaluate("() => ({paths: document.querySelectorAll('.leaflet-overlay-pane path').length,"
                                  " interactive: document.querySelectorAll('.leaflet-interactive').length,"
                                  " leaflet: typeof L !== 'undefined' && !!L.version,"
                                  " mission: window.uavplanMission})")
        finally:
            browser.close()
    return drawn, errors, refused_requests


def test_the_route_layer_draws_with_no_network(capsys, here):
    code, _, err = run_cli(capsys, "solve", "gmcm2019-1", "--turn-radius", "200", "--max-climb", "8",
                           "--max-descent", "8", "--json", "run.json", "-q")
    assert code == 0, err
    code, _, err = run_cli(capsys, "plot", "route", "--result", "run.json", "--origin", ORIGIN, "--autopilot", "px4",
                           "--map", "map.html")
    assert code == 0 and "wrote map.html" in err and not (here / "route.png").exists()
    html = (here / "map.html").read_text()
    assert "cdn.jsdelivr.net" not in html and "<script src=" not in html  # Leaflet is in the page
    drawn, errors, requests = _rendered(here / "map.html")
    assert errors == []
    assert drawn["leaflet"] and drawn["mission"]["waypoints"] > 100
    # route legs, turns, helices, climb-out and landing as lines; the points, home, take-off, touchdown as circles
    assert drawn["paths"] >= 5 + 13 and drawn["interactive"] >= drawn["paths"]
    assert requests and all("tile.openstreetmap.org" in url for url in requests)  # only the tiles were asked for


def test_a_map_needs_a_place_on_the_earth_and_an_html_name(capsys, here):
    refused(capsys, here, "plot", "route", "gmcm2019-1", "--route", "0,503,69,506,28,183,194,450,594,397,612",
            "--map", "map.html", message="--map needs the field's place on the Earth")
    refused(capsys, here, "plot", "route", "gmcm2019-1", "--route", "0,503,69,506,28,183,194,450,594,397,612",
            "--origin", ORIGIN, "--map", "map.png", message="--map map.png: the map is an HTML page")
