"""Missions a flight controller loads: checked with the clients people use (pymavlink's
waypoint loader, MAVSDK's QGroundControl importer, the geojson and fastkml packages), a
schema of QGroundControl's plan format, a round trip back to local metres, and the turn-aware
arcs' discretisation."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan import load_instance, solve
from commands import run_cli as run
from hostile import refused
from uavplan.errors import InstanceError, RouteError
from uavplan.formats import csv_text
from uavplan.formats.missions import build_mission, mission_text, read_mission_route, write_mission
from uavplan.geodesy import Origin, to_geodetic, to_local
from uavplan.route import evaluate_route

ORIGIN = Origin(30.5, 114.3, 50.0)
HERE = Path(__file__).parent


@pytest.fixture(scope="module")
def optimum1():
    field = load_instance("gmcm2019-1")
    return field, list(solve(field).route)


@pytest.fixture(scope="module")
def turning1():
    field = load_instance("gmcm2019-1").with_options(turn_radius=200.0)
    return field, list(solve(field).route)


def enu_to_geodetic_by_hand(points: np.ndarray, origin: Origin):
    """An independent east-north-up to WGS84 conversion: the rotation written out here, and
    pymap3d only for the ellipsoid's (well-known) ECEF <-> geodetic formulas."""
    import pymap3d

    phi, lam = math.radians(origin.latitude), math.radians(origin.longitude)
    rotation = np.array([[-math.sin(lam), -math.sin(phi) * math.cos(lam), math.cos(phi) * math.cos(lam)],
                         [math.cos(lam), -math.sin(phi) * math.sin(lam), math.cos(phi) * math.sin(lam)],
                         [0.0, math.cos(phi), math.sin(phi)]])
    centre = np.array(pymap3d.geodetic2ecef(origin.latitude, origin.longitude, origin.altitude))
    ecef = centre + points @ rotation.T
    return pymap3d.ecef2geodetic(ecef[:, 0], ecef[:, 1], ecef[:, 2])


def test_conversion_matches_an_independent_one(optimum1):
    field, _ = optimum1
    latitude, longitude, height = to_geodetic(field.coordinates, ORIGIN)
    other = enu_to_geodetic_by_hand(field.coordinates, ORIGIN)
    assert np.max(np.abs(latitude - other[0])) < 1e-9 and np.max(np.abs(longitude - other[1])) < 1e-9
    assert np.max(np.abs(height - other[2])) < 1e-4
    back = to_local(latitude, longitude, height, ORIGIN)
    assert np.max(np.abs(back - field.coordinates)) < 1e-6
    # the tangent plane rises above the origin's level away from it (about d^2 / 2R)
    far = np.array([[100_000.0, 0.0, 0.0]])
    assert 780 < to_geodetic(far, ORIGIN)[2][0] - ORIGIN.altitude < 790


def test_level_mode_holds_z_above_the_origin(optimum1):
    field, _ = optimum1
    level = ORIGIN.with_mode("level")
    latitude, longitude, height = to_geodetic(field.coordinates, level)
    np.testing.assert_allclose(height - level.altitude, field.coordinates[:, 2], atol=1e-9)
    np.testing.assert_allclose(to_local(latitude, longitude, height, level), field.coordinates, atol=1e-6)


def test_waypoints_load_in_pymavlink(tmp_path, turning1):
    from pymavlink import mavwp

    field, route = turning1
    mission = build_mission(field, route, ORIGIN)
    path = tmp_path / "route.waypoints"
    write_mission(path, mission)
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(path)) == len(mission.points) + 3  # home, takeoff, every waypoint, loiter at B
    home = loader.wp(0)
    # Home: on the ground below A, at the origin's height (not on the tangent plane, 197 m above
    # the ground 50 km out); found here by bisection on the independent conversion.
    low, high = -1_000.0, 1_000.0
    for _ in range(80):
        middle = (low + high) / 2
        height = enu_to_geodetic_by_hand(np.array([[*mission.points[0].local[:2], middle]]), ORIGIN)[2][0]
        low, high = (middle, high) if height < ORIGIN.altitude else (low, middle)
    below_a = enu_to_geodetic_by_hand(np.array([[*mission.points[0].local[:2], low]]), ORIGIN)
    assert home.frame == 0 and abs(home.x - below_a[0][0]) < 1e-9 and abs(home.y - below_a[1][0]) < 1e-9
    assert home.z == ORIGIN.altitude and -200 < low < -190
    expected = enu_to_geodetic_by_hand(np.array([point.local for point in mission.points]), ORIGIN)
    takeoff, loiter = loader.wp(1), loader.wp(loader.count() - 1)
    assert (takeoff.command, takeoff.x, takeoff.y) == (22, loader.wp(2).x, loader.wp(2).y)
    b = loader.wp(loader.count() - 2)
    assert (loiter.command, loiter.x, loiter.y, loiter.z) == (17, b.x, b.y, b.z)
    for number in range(2, loader.count() - 1):
        waypoint = loader.wp(number)
        assert waypoint.command == 16 and waypoint.frame == 3 and waypoint.seq == number
        assert (waypoint.param1, waypoint.param2, waypoint.param3) == (0, 5, 0)  # fly through, reached within 5 m
        assert abs(waypoint.x - expected[0][number - 2]) < 1e-7
        assert abs(waypoint.y - expected[1][number - 2]) < 1e-7
        assert abs(waypoint.z - (expected[2][number - 2] - home.z)) < 0.01


def test_plan_matches_qgroundcontrols_format(tmp_path, turning1):
    import jsonschema

    field, route = turning1
    mission = build_mission(field, route, ORIGIN)
    plan = json.loads(mission_text(mission, ".plan"))
    schema = json.loads((HERE / "qgc_plan.schema.json").read_text())
    jsonschema.validate(plan, schema)
    items = plan["mission"]["items"]
    assert [item["uavplan"].get("id") for item in items if "id" in item["uavplan"]] == route
    assert [item["uavplan"]["role"] for item in items[:2]] == ["takeoff", "A"]
    assert [item["uavplan"]["role"] for item in items[-2:]] == ["B", "loiter"]
    assert [item["command"] for item in items[:2]] + [items[-1]["command"]] == [22, 16, 17]
    items = items[1:-1]
    kinds = {item["uavplan"]["id"]: item["uavplan"]["kind"] for item in items if "id" in item["uavplan"]}
    assert all(kinds[point] == field.kind_name(field.index_of(point)) for point in route)
    assert {item["uavplan"]["role"] for item in items} == {"A", "B", "correction", "arc", "tangent"}
    assert all(item["params"][:3] == [0, 5.0, 0] for item in items)
    broken = json.loads(json.dumps(plan))
    broken["mission"]["items"][3]["params"] = [0, 0, 0]
    with pytest.raises(jsonschema.ValidationError):  # the schema can fail
        jsonschema.validate(broken, schema)


MAVSDK_IMPORT = textwrap.dedent("""
    import json, sys, time
    from mavsdk import ComponentType, Configuration, Mavsdk
    from mavsdk.plugins.mission_raw import MissionRaw
    port = int(sys.argv[2])
    autopilot = Mavsdk(Configuration.create_with_component_type(ComponentType.AUTOPILOT))
    autopilot.add_any_connection(f"udpout://127.0.0.1:{port}")
    station = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    station.add_any_connection(f"udpin://127.0.0.1:{port}")
    deadline = time.time() + 20
    while not station.get_systems() and time.time() < deadline:
        time.sleep(0.05)
    imported = MissionRaw(station.get_systems()[0]).import_qgroundcontrol_mission(sys.argv[1])
    print(json.dumps([[item.command, item.frame, item.x, item.y, item.z] for item in imported.mission_items]))
""")


@pytest.mark.parametrize("autopilot", ["generic", "px4", "ardupilot"])
def test_plan_loads_in_mavsdk(tmp_path, turning1, autopilot):
    from uavplan.formats.autopilots import MissionOptions

    try:
        import mavsdk  # noqa: F401
    except Exception as error:  # pragma: no cover - depends on the platform's wheels
        pytest.skip(f"MAVSDK does not install here ({type(error).__name__}: {error})")
    import socket

    field, route = turning1
    mission = build_mission(field, route, ORIGIN, options=MissionOptions(autopilot=autopilot))
    path = tmp_path / "mission.plan"
    write_mission(path, mission)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    script = tmp_path / "import.py"
    script.write_text(MAVSDK_IMPORT)
    done = subprocess.run([sys.executable, str(script), str(path), str(port)], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    items = json.loads(done.stdout.strip().splitlines()[-1])
    written = mission.items()
    assert len(items) == len(written) and [item[0] for item in items] == [command for command, _ in written]
    relative = mission.relative_altitude
    if mission.options.profile.fixed_wing:
        # take-off near home, the speed item, ..., DO_LAND_START, NAV_LAND on the ground
        assert (items[0][0], items[1][0], items[-1][0]) == (22, 178, 21) and 189 in [item[0] for item in items]
        assert abs(items[-1][4]) < 0.01  # NAV_LAND at 0 m above home
    else:
        assert (items[0][0], items[-1][0]) == (22, 17)
    for (command, frame, x, y, z), (_, number) in zip(items, written):
        if command != 16:
            continue
        assert frame == 3
        assert abs(x / 1e7 - mission.latitude[number]) <= 1e-7 and abs(y / 1e7 - mission.longitude[number]) <= 1e-7
        assert abs(z - relative[number]) < 0.01


def test_geojson_is_valid(turning1):
    import geojson

    field, route = turning1
    mission = build_mission(field, route, ORIGIN)
    collection = geojson.loads(mission_text(mission, ".geojson"))
    assert collection.is_valid, collection.errors()
    line, *points = collection["features"]
    assert line["geometry"]["type"] == "LineString" and len(line["geometry"]["coordinates"]) == len(mission.points)
    assert all(len(position) == 3 for position in line["geometry"]["coordinates"])
    assert [feature["properties"]["id"] for feature in points] == route
    evaluation = evaluate_route(field, route, probability=False)
    for feature, row in zip(points, evaluation.rows):
        assert feature["properties"]["kind"] == row.kind
        assert feature["properties"]["vertical_before"] == pytest.approx(row.vertical_before)
        assert feature["properties"]["leg_length_m"] == pytest.approx(row.leg_length)
    assert not geojson.loads('{"type": "LineString", "coordinates": [[1, 2, 3]]}').is_valid  # validation can fail


def test_kml_parses_in_fastkml(turning1):
    from fastkml import kml

    field, route = turning1
    mission = build_mission(field, route, ORIGIN)
    document = kml.KML.from_string(mission_text(mission, ".kml").encode("utf-8"))
    marks = list(document.features[0].features)
    assert len(marks) == len(route) + 1
    path = marks[0].kml_geometry.geometry
    assert len(path.coords) == len(mission.points) and path.has_z
    assert marks[1].name == "A 0" and marks[-1].name.startswith("B ")
    assert "absolute" in mission_text(mission, ".kml")


def test_round_trip_keeps_the_length_and_feasibility(tmp_path, optimum1, capsys):
    from pymavlink import mavwp

    field, route = optimum1
    placed = field.with_options(origin=ORIGIN)
    path = tmp_path / "optimum.waypoints"
    write_mission(path, build_mission(placed, route, ORIGIN))
    loader = mavwp.MAVWPLoader()
    loader.load(str(path))
    home = loader.wp(0)
    waypoints = [loader.wp(number) for number in range(1, loader.count()) if loader.wp(number).command == 16]
    local = to_local([w.x for w in waypoints], [w.y for w in waypoints], [home.z + w.z for w in waypoints], ORIGIN)
    coordinates = field.coordinates.copy()
    for point, position in zip(route, local):
        coordinates[field.index_of(point)] = position
    moved = field.with_options(coordinates=coordinates)
    before, after = evaluate_route(field, route), evaluate_route(moved, route)
    assert abs(after.length - before.length) < 1e-3 and after.feasible == before.feasible is True
    assert read_mission_route(path, placed)[0] == route
    # and through the command line, with the origin taken from the file's home position
    code, out, err = run(capsys, "evaluate", "gmcm2019-1", "--route-file", path, "--json", "-")
    assert code == 0 and json.loads(out)["route"] == route
    assert abs(json.loads(out)["length_m"] - before.length) < 1e-3


def test_turn_aware_arcs_within_tolerance(turning1):
    field, route = turning1
    solved = solve(field).length
    for tolerance in (0.05, 1.0, 10.0):
        mission = build_mission(field, route, ORIGIN, arc_tolerance=tolerance)
        assert mission.planned_length == pytest.approx(solved, abs=1e-9)
        assert -1e-6 <= solved - mission.path_length <= tolerance
        assert mission.earth_length == pytest.approx(mission.path_length, abs=1e-4)
        from uavplan.flight import leg_geometries

        legs = iter(leg for leg in leg_geometries(field, field.route_indices(route)) if leg.has_arc)
        run_of_arc, worst = [], 0.0
        for point in mission.points:
            if point.role == "correction" or point.role == "A":
                run_of_arc = [point]
            elif point.role == "tangent":
                leg = next(legs)
                chain = np.array([p.local for p in run_of_arc + [point]])
                centre = leg.turn_centre
                middles = (chain[1:] + chain[:-1]) / 2
                worst = max(worst, float(np.max(leg.radius - np.linalg.norm(middles - centre, axis=1))))
                assert np.allclose(np.linalg.norm(chain - centre, axis=1), leg.radius, atol=1e-6)
            else:
                run_of_arc.append(point)
        assert 0 < worst <= tolerance
    fine = build_mission(field, route, ORIGIN, arc_tolerance=0.05)
    assert sum(p.role == "arc" for p in fine.points) > sum(p.role == "arc" for p in mission.points)


def test_level_mode_reports_the_curvature(optimum1):
    field, route = optimum1
    tangent = build_mission(field, route, ORIGIN)
    level = build_mission(field, route, ORIGIN.with_mode("level"))
    assert abs(tangent.earth_length - tangent.planned_length) < 1e-4
    assert 10 < level.earth_length - level.planned_length < 200  # curvature over a 100 km field
    assert "level" in level.summary() and f"{level.earth_length - level.planned_length:+,.3f}" in level.summary()


def test_latitude_longitude_fields(tmp_path, dataset2):
    latitude, longitude, height = (values.tolist() for values in to_geodetic(dataset2.coordinates, ORIGIN))
    lines = ["id,latitude,longitude,altitude,kind,unreliable"]
    for k in range(dataset2.n):
        lines.append(f"{dataset2.ids[k]},{latitude[k]!r},{longitude[k]!r},{height[k]!r},{dataset2.kind_name(k)},"
                     f"{int(dataset2.unreliable[k])}")
    path = tmp_path / "geodetic.csv"
    path.write_text("\n".join(lines) + "\n")
    around = load_instance(path, preset="gmcm2019-2", origin=ORIGIN)
    assert np.max(np.abs(around.coordinates - dataset2.coordinates)) < 1e-6 and around.origin == ORIGIN
    assert solve(around).length == pytest.approx(solve(dataset2).length, abs=1e-3)
    derived = load_instance(path, preset="gmcm2019-2")  # around A
    np.testing.assert_allclose(derived.coordinates[derived.a_index], 0.0, atol=1e-9)
    assert derived.origin.latitude == pytest.approx(latitude[dataset2.a_index])
    # a written field keeps its origin in a comment
    again = tmp_path / "local.csv"
    again.write_text(csv_text(around))
    assert load_instance(again).origin == ORIGIN
    lines[3] = lines[3].replace(f"{latitude[2]!r}", "95.5", 1)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InstanceError, match=r"geodetic.csv: row 4: lat must lie in \[-90, 90\] degrees, got 95.5"):
        load_instance(path, preset="gmcm2019-2")


def test_cli_solve_to_plan_and_export(tmp_path, capsys):
    plan, run_json = tmp_path / "mission.plan", tmp_path / "run.json"
    code, out, err = run(capsys, "solve", "gmcm2019-2", "--turn-radius", "200", "--origin", "30.5,114.3,50",
                         "--export", plan, "--json", run_json)
    assert code == 0 and plan.is_file() and f"wrote {plan}" in err and "mission:" in err
    assert json.loads(run_json.read_text())["origin"]["latitude"] == 30.5
    kml = tmp_path / "route.kml"
    code, out, err = run(capsys, "export", run_json, "--out", kml, "--altitude", "level")
    assert code == 0 and kml.read_text().startswith("<?xml") and "altitude level" in err
    code, out, err = run(capsys, "evaluate", "gmcm2019-2", "--turn-radius", "200", "--route-file", plan, "-q",
                         "--json", "-")
    assert code == 0 and json.loads(out)["route"] == json.loads(run_json.read_text())["route"]


def test_an_edited_mission_is_checked(tmp_path, optimum1, capsys):
    field, route = optimum1
    placed = field.with_options(origin=ORIGIN)
    path = tmp_path / "edited.plan"
    write_mission(path, build_mission(placed, route, ORIGIN))
    plan = json.loads(path.read_text())
    # drop a correction point: the errors run over before the next one
    plan["mission"]["items"] = [item for item in plan["mission"]["items"] if item["uavplan"].get("id") != route[3]]
    path.write_text(json.dumps(plan))
    code, out, err = run(capsys, "evaluate", "gmcm2019-1", "--route-file", path, "-q", "--json", "-")
    assert code == 1 and json.loads(out)["feasible"] is False and json.loads(out)["violation"]
    # move a correction point by 30 m: named, not silently dropped
    plan = json.loads(path.read_text())
    item = plan["mission"]["items"][3]  # after the takeoff: A, the first correction point, this one
    item["params"][4] += 30 / 111_000
    path.write_text(json.dumps(plan))
    with pytest.raises(RouteError, match=r"waypoint 3 was point \d+, now [\d.]+ m from it"):
        read_mission_route(path, placed)


HOSTILE = [
    (["solve", "gmcm2019-1", "--origin", "95,0", "--export", "m.plan"], "--origin: latitude must lie in [-90, 90]"),
    (["solve", "gmcm2019-1", "--origin", "30,abc", "--export", "m.plan"], "--origin needs numbers"),
    (["solve", "gmcm2019-1", "--export", "m.plan"], "--export needs the field's place on the Earth"),
    (["solve", "gmcm2019-1", "--origin", "30,110", "--export", "m.txt"], "unknown mission type '.txt'"),
    (["solve", "gmcm2019-1", "--origin", "30,110", "--export", "m.plan", "--arc-tolerance", "0"],
     "--arc-tolerance must be a positive number"),
    (["solve", "gmcm2019-1", "--origin", "30,110", "--export", "m.plan", "--export", "m.plan"], "same file"),
    (["evaluate", "gmcm2019-1", "--route-file", "bad.waypoints"], "expected 'QGC WPL 110'"),
    (["evaluate", "gmcm2019-1", "--route-file", "bad.plan"], "not a QGroundControl plan"),
    (["evaluate", "gmcm2019-1"], "give --route IDS, --route-file MISSION or --policy FILE"),
    (["export", "empty.json", "--origin", "30,110", "--out", "m.plan"], "not a uavplan result"),
]


@pytest.mark.parametrize("arguments, message", HOSTILE)
def test_bad_geodetic_input_is_one_line(tmp_path, capsys, monkeypatch, arguments, message):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.waypoints").write_text("QGC WPL 100\n")
    (tmp_path / "bad.plan").write_text('{"fileType": "Plan", "mission": {"items": [{"type": "SimpleItem", '
                                       '"command": 16, "params": [1]}]}}')
    (tmp_path / "empty.json").write_text("{}")
    before = sorted(path.name for path in tmp_path.iterdir())
    code, out, err = run(capsys, *arguments)
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1 and lines[0].startswith("uavplan: error:") and message in lines[0], err
    assert sorted(path.name for path in tmp_path.iterdir()) == before


def test_library_errors():
    field = load_instance("gmcm2019-2")
    with pytest.raises(InstanceError, match="needs the field's place"):
        build_mission(field, [0, 326])
    with pytest.raises(InstanceError, match="arc tolerance"):
        build_mission(field, [0, 326], ORIGIN, arc_tolerance=-1)
    with pytest.raises(InstanceError, match="longitude"):
        Origin(0.0, 181.0)


def test_a_moved_point_of_a_waypoints_file_is_named(tmp_path, optimum1, capsys):
    # .waypoints carries no ids, but straight legs have no arc points: a waypoint 22 m from a
    # field point is that point moved, named as the .plan reader names it.
    field, route = optimum1
    placed = field.with_options(origin=ORIGIN)
    path = tmp_path / "moved.waypoints"
    write_mission(path, build_mission(placed, route, ORIGIN))
    lines = path.read_text().splitlines()
    cells = lines[4].split()  # waypoint 2, the first correction point (after the header, home, takeoff and A)
    cells[8] = f"{float(cells[8]) + 20 / 111_000:.8f}"
    lines[4] = "\t".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(RouteError, match=rf"waypoint 2 is 19\.9\d\d m from point {route[1]}, the nearest field point"):
        read_mission_route(path, placed)
    code, _, err = run(capsys, "evaluate", "gmcm2019-1", "--origin", "30.5,114.3,50", "--route-file", path)
    assert code == 2 and f"from point {route[1]}" in err and len(err.strip().splitlines()) == 1


def test_the_arc_waypoints_are_bounded(tmp_path, turning1, capsys, monkeypatch):
    field, route = turning1
    with pytest.raises(InstanceError, match="would need about [\\d,]+ arc waypoints, more than the 100,000"):
        build_mission(field.with_options(origin=ORIGIN), route, ORIGIN, arc_tolerance=1e-12)
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "solve", "gmcm2019-1", "--turn-radius", "200", "--origin", "30.5,114.3",
                       "--export", "m.plan", "--arc-tolerance", "1e-12")
    assert code == 2 and "--arc-tolerance 1e-12 m would need" in err and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("origin", ["30.5,114.3,-1e9", "30.5,114.3,1e7"])
def test_heights_out_of_any_flight_are_refused(tmp_path, capsys, monkeypatch, origin):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "solve", "gmcm2019-1", "--origin", origin, "--export", "m.plan")
    assert code == 2 and "--origin: height must lie in [-1,000, 50,000] m" in err and list(tmp_path.iterdir()) == []


def test_a_placed_field_whose_points_leave_the_atmosphere_is_refused(optimum1):
    field, route = optimum1
    high = field.with_options(coordinates=field.coordinates + np.array([0.0, 0.0, 60_000.0]))
    with pytest.raises(InstanceError, match="would be [\\d,.]+ m above the WGS84 ellipsoid"):
        build_mission(high, route, ORIGIN)


def test_an_adaptive_policy_is_exported_as_a_folder_not_one_file(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run(capsys, "solve", "gmcm2019-1", "--objective", "adaptive", "--json", "policy.json", "-q")[0] == 0
    code, _, err = run(capsys, "export", "policy.json", "--origin", "30.5,114.3", "--out", "m.plan")
    assert code == 2 and "an adaptive policy" in err and len(err.strip().splitlines()) == 1
    assert sorted(path.name for path in tmp_path.iterdir()) == ["policy.json"]


def test_an_unlikely_route_is_exported_with_a_warning_or_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "solve", "gmcm2019-2", "--turn-radius", "200", "--origin", "30.5,114.3", "--export",
                       "m.plan")
    warning = [line for line in err.splitlines() if "warning: this mission arrives with probability 0.107374" in line]
    assert code == 0 and len(warning) == 1 and "--objective robust" in warning[0] and "--objective adaptive" in warning[0]
    (tmp_path / "m.plan").unlink()
    code, _, err = run(capsys, "solve", "gmcm2019-2", "--turn-radius", "200", "--origin", "30.5,114.3", "--export",
                       "m.plan", "--json", "r.json", "--min-success", "0.9")
    assert code == 1 and "below --min-success 0.9: nothing written" in err and list(tmp_path.iterdir()) == []
    code, _, err = run(capsys, "solve", "gmcm2019-2", "--objective", "robust", "--origin", "30.5,114.3", "--export",
                       "m.plan", "--min-success", "0.9")
    assert code == 0 and "warning: this mission arrives" not in err and (tmp_path / "m.plan").exists()  # probability 1
    code, _, err = run(capsys, "solve", "gmcm2019-1", "--min-success", "1.5")
    assert code == 2 and "expected a probability between 0 and 1" in err


def test_a_mission_for_another_field_is_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "solve", "gmcm2019-1", "--origin", "30.5,114.3,50", "--export", "d1.plan", "-q")
    assert code == 0, err
    refused(capsys, tmp_path, "evaluate", "gmcm2019-2", "--route-file", "d1.plan", "--json", "x.json",
            message="a mission for another field?")


@settings(max_examples=200, deadline=None)
@given(st.text())
def test_kml_escaping_is_the_standard_librarys(text):
    from xml.sax.saxutils import escape as standard

    from uavplan.formats.missions import escape

    assert escape(text) == standard(text)
