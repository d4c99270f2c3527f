"""``uavplan simulate``: fly an exported mission in JSBSim and re-check the route on the flown track;
``uavplan aircraft``: the aircraft it flies, their envelopes, and measuring them."""

from __future__ import annotations

import argparse
import math

from ..errors import UavplanError
from .common import (add_command, count_number, field_options, geodetic_options, load_field, nearness_option, say,
                     seed_number, wrote)

__all__ = ["add_commands", "mission_route"]

EXAMPLES = ("uavplan solve gmcm2019-1 --aircraft motorglider --origin 30.5,114.3,50 --export d1.plan",
            "uavplan simulate gmcm2019-1 d1.plan --aircraft motorglider --origin 30.5,114.3,50 --plot flight.png",
            "uavplan simulate gmcm2019-1 d1.plan --aircraft motorglider --origin 30.5,114.3,50 --wind 8,270 "
            "--turbulence light --seed 3",
            "uavplan solve gmcm2019-1 --objective adaptive --aircraft motorglider --json policy.json",
            "uavplan simulate gmcm2019-1 --policy policy.json --aircraft motorglider --origin 30.5,114.3,50 "
            "--flights 8 --seed 1   # outcomes drawn, continuations flown")
AIRCRAFT_EXAMPLES = ("uavplan aircraft", "uavplan aircraft --json -",
                     "uavplan aircraft measure motorglider --out envelopes.json")


def _wind(text: str) -> tuple[float, float]:
    try:
        speed, direction = (float(value) for value in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected SPEED,FROM (m/s, degrees from north), got {text!r}") from None
    return speed, direction


def route_part(local, tags, instance, tolerance: float):
    """The waypoints from A to B (a fixed-wing mission's take-off climb-out and landing come
    before and after them, and are not flown: the flight check starts airborne at A): by the
    waypoints' tags where they have them, else the first waypoint on A and the last on B."""
    import numpy as np

    roles = [tag.get("role") if isinstance(tag, dict) else None for tag in tags]
    if "A" in roles and "B" in roles:
        first, last = roles.index("A"), len(roles) - 1 - roles[::-1].index("B")
    else:
        near_a = np.flatnonzero(np.linalg.norm(local - instance.coordinates[instance.a_index], axis=1) <= tolerance)
        near_b = np.flatnonzero(np.linalg.norm(local - instance.coordinates[instance.b_index], axis=1) <= tolerance)
        first = int(near_a[0]) if near_a.size else 0
        last = int(near_b[-1]) if near_b.size else len(local) - 1
    if last <= first:
        return local, tags
    return local[first:last + 1], tags[first:last + 1]


def mission_route(path, instance, local, tags, tolerance: float) -> list[int]:
    """The field points a mission is meant to pass, in order: its uavplan tags where it has them
    (a waypoint may have been moved: the flight check measures how far it passes the point),
    else the waypoints matched to field points within ``tolerance``.

    Raises
    ------
    InstanceError
        The mission is for another field (its tags name points this field lacks, or its first
        and last waypoints are not this field's A and B).
    """
    import numpy as np

    from ..errors import InstanceError
    from ..formats.missions import read_mission_route

    tagged = [tag for tag in tags if isinstance(tag, dict) and tag.get("role") in ("A", "B", "correction")]
    if tagged:
        route = []
        for tag in tagged:
            point = tag.get("id")
            if not isinstance(point, int) or isinstance(point, bool) or point not in instance.ids:
                raise InstanceError(f"{path}: waypoint tagged as point {point!r}, which this field lacks: a mission "
                                    f"for another field?")
            if not route or route[-1] != point:
                route.append(point)
    else:
        route, _ = read_mission_route(path, instance, None, tolerance)
    for end, where, point in (("A", local[0], instance.a_index), ("B", local[-1], instance.b_index)):
        miss = float(np.linalg.norm(where - instance.coordinates[point]))
        if miss > tolerance:
            raise InstanceError(f"{path}: its {'first' if end == 'A' else 'last'} waypoint is {miss:,.1f} m from the "
                                f"field's {end}: a mission for another field (or another --origin)?")
    if route[0] != int(instance.ids[instance.a_index]) or route[-1] != int(instance.ids[instance.b_index]):
        raise InstanceError(f"{path}: the mission does not fly from A to B of this field")
    return route


def _flight_settings(args):
    """The aircraft, guidance law and weather of the flags (FlightSettings)."""
    from ..simulation import FlightSettings
    from ..simulation.airframes import airframe

    nearness_option(args.capture_radius, "--capture-radius")
    nearness_option(args.match_tolerance, "--match-tolerance")
    wind_speed, wind_from = args.wind or (0.0, 0.0)
    name = args.aircraft or _default_aircraft()
    frame = airframe(name)
    try:
        law = frame.law(l1_distance=args.l1, max_bank_deg=args.max_bank, airspeed=args.airspeed)
    except UavplanError as error:  # the guidance names its setting; the command line names the option
        message = str(error)
        for setting, option in (("l1_distance", "--l1"), ("max_bank_deg", "--max-bank"), ("airspeed", "--airspeed")):
            message = message.replace(f"guidance {setting}", option)
        raise UavplanError(message) from None
    return FlightSettings(law, aircraft=name, wind_speed=wind_speed, wind_from_deg=wind_from,
                          turbulence=args.turbulence, seed=args.seed)


def _simulate_policy(args) -> int:
    """``simulate FIELD --policy POLICY.json``: the policy flown --flights times, each with its
    outcomes drawn and its continuations taking over in flight (simulation.policy_flight)."""
    from ..formats import read_json
    from ..formats.policies import policy_from_dict
    from ..formats.results import instance_of_result
    from ..formats.safe_write import check_outputs
    from ..geodesy import parse_origin
    from ..simulation import require_jsbsim
    from ..simulation.policy_flight import fly_policy_flights
    from .common import check_envelope

    if args.route is not None or args.plot is not None:
        raise UavplanError(f"{'--route' if args.route is not None else '--plot'} applies to one mission; a policy's "
                           f"flights are reported with --json")
    if not (args.reaction >= 0 and args.reaction <= 600):
        raise UavplanError(f"--reaction must be 0 to 600 seconds, got {args.reaction:g}")
    if args.dask is not None and args.workers is not None:
        raise UavplanError("give --workers (local processes) or --dask (a cluster), not both")
    settings = _flight_settings(args)
    outputs = [("--json", args.json)] if args.json and args.json != "-" else []
    check_outputs(outputs, inputs=[args.policy] + ([args.file] if args.file != "-" else []))
    data = read_json(args.policy, "policy file")
    if not isinstance(data, dict) or "policy" not in data:
        raise UavplanError(f"{args.policy}: not a policy (write one with uavplan solve --objective adaptive --json)")
    instance = instance_of_result(data, args.file, args.policy)
    check_envelope(args, instance)
    if args.origin is not None:
        instance = instance.with_options(origin=parse_origin(args.origin, args.altitude or "tangent"))
    elif args.altitude is not None and instance.origin is not None:
        instance = instance.with_options(origin=instance.origin.with_mode(args.altitude))
    if instance.origin is None:
        raise UavplanError("a policy's flights need the field's place on the Earth: give --origin LAT,LON[,ALT]")
    root = policy_from_dict(data["policy"], str(args.policy))
    require_jsbsim()
    say(args, f"flying {args.policy} {args.flights} time{'s' if args.flights != 1 else ''} in JSBSim: the "
              f"{settings.aircraft} at {settings.law.airspeed:g} m/s, outcomes drawn with p {instance.p_success:g} "
              f"(seed {args.seed}), a continuation taking over {args.reaction:g} s after each failure ...")
    from ..progress import run_progress

    with run_progress(not args.quiet, "flights", args.flights) as bar:
        report = fly_policy_flights(instance, root, settings, args.flights, args.seed, args.reaction,
                                    args.capture_radius, workers=args.workers, dask=args.dask,
                                    on_done=(lambda count: bar.advance()) if bar is not None else None)
    payload = {"policy": str(args.policy), "field": instance.name, "aircraft": settings.aircraft,
               "airspeed_m_s": settings.law.airspeed, "wind": {"speed_m_s": settings.wind_speed,
                                                                "from_deg": settings.wind_from_deg},
               "turbulence": settings.turbulence, "capture_radius_m": args.capture_radius, **report.as_dict()}
    _report_json(args, payload)
    if not args.quiet and args.json != "-":
        _print_policy_report(report)
    return 0 if report.arrived == len(report.flights) else 1


def _report_json(args, data) -> None:
    """``--json``: the report on standard output (``-``) or into the file."""
    from ..formats import dumps, write_json

    if args.json == "-":
        print(dumps(data))
    elif args.json:
        write_json(args.json, data)
        wrote(args, args.json)


def _print_policy_report(report) -> None:
    from ..formats.contingency import outcomes_text

    print(f"{'flight':>6} {'failures':<28} {'planned':>12} {'flown':>12} {'worst pass':>10}  arrived")
    for flight in report.flights:
        failures = outcomes_text([(point, False) for point in flight.failures]) or "-"
        if flight.check is None:
            print(f"{flight.number:>6} {failures:<28} {'':>12} {'':>12} {'':>10}  no: the policy gives up after "
                  f"{flight.failures[-1]}")
            continue
        verdict = "yes" if flight.arrived else f"NO: {flight.check.violation or flight.status}"
        print(f"{flight.number:>6} {failures:<28} {flight.check.planned_length_m:>12,.1f} "
              f"{flight.check.flown_length_m:>12,.1f} {flight.check.worst_pass_m:>8,.1f} m  {verdict}")
    mean, low, high = report.mean_and_interval()
    line = f"{report.arrived} of {len(report.flights)} flights arrived with every check kept"
    if math.isfinite(mean):
        difference = (mean - report.expected_length_m) / report.expected_length_m
        line += (f"; mean flown length {mean:,.1f} m (95 % confidence {low:,.1f} to {high:,.1f} m) against the "
                 f"policy's expected {report.expected_length_m:,.2f} m ({difference:+.2%})")
    worst = report.worst
    print(line + f"; worst flight: {worst.number}")


def _command_simulate(args) -> int:
    if args.policy is not None:
        if args.mission is not None:
            raise UavplanError("give a MISSION or --policy POLICY.json, not both")
        return _simulate_policy(args)
    if args.mission is None:
        raise UavplanError("give the MISSION to fly (a .plan or .waypoints file), or --policy POLICY.json")
    return _simulate_mission(args)


def _simulate_mission(args) -> int:
    from ..formats import parse_route
    from ..formats.missions import read_mission_waypoints
    from ..formats.safe_write import check_outputs
    from ..route import evaluate_route
    from ..simulation import PathFollower, check_flight, fly_path, require_jsbsim

    if args.flights != 1 or args.workers is not None or args.dask is not None or args.reaction != 0.0:
        raise UavplanError("--flights, --workers, --dask and --reaction fly a policy: give --policy POLICY.json")
    settings = _flight_settings(args)
    wind_speed, wind_from = settings.wind_speed, settings.wind_from_deg
    outputs = [(option, path) for option, path in (("--json", args.json), ("--plot", args.plot))
               if path and path != "-"]
    check_outputs(outputs, inputs=[args.mission] + ([args.file] if args.file != "-" else []))
    if args.plot:
        from ..plots import figure_suffix

        figure_suffix(args.plot, "--plot")  # refused before the flight, not after it
    require_jsbsim()
    instance, _ = load_field(args)
    local, tags, origin = read_mission_waypoints(args.mission, instance)
    local, tags = route_part(local, tags, instance, args.match_tolerance)
    route = (parse_route(args.route) if args.route else
             mission_route(args.mission, instance, local, tags, args.match_tolerance))
    planned = evaluate_route(instance, route)
    from ..progress import distance_progress

    say(args, f"flying {args.mission} ({len(local):,} waypoints, {planned.length:,.1f} m planned) in JSBSim: the "
              f"{settings.aircraft} at {settings.law.airspeed:g} m/s ...")
    with distance_progress(not args.quiet, f"flying {args.mission}") as bar:
        track = fly_path(local, origin, settings, progress=bar)
    # each route point's distance along the mission's path, for the search of its pass
    point_progress = PathFollower(local, settings.law).vertex_progress(
        instance.coordinates[[instance.index_of(point) for point in route]])
    check = check_flight(instance, route, track.positions, args.capture_radius,
                         [row.leg_length for row in planned.rows], track.progress, point_progress)
    data = {"mission": str(args.mission), "field": instance.name, "route": route, "aircraft": settings.aircraft,
            "guidance": {"law": "L1 (Park, Deyst and How 2004)", "l1_distance_m": settings.law.l1_distance,
                         "max_bank_deg": settings.law.max_bank_deg, "airspeed_m_s": settings.law.airspeed},
            "wind": {"speed_m_s": wind_speed, "from_deg": wind_from}, "turbulence": settings.turbulence,
            "seed": settings.seed, "planned_feasible": planned.feasible, "flight": track.as_dict(),
            "check": check.as_dict()}
    if args.plot:
        from ..plots import flight_plot, save_figure

        save_figure(flight_plot(instance, route, local, track.positions, title=f"{args.mission}: planned and flown"),
                    args.plot, "--plot")
        wrote(args, args.plot)
    _report_json(args, data)
    if not args.quiet and args.json != "-":
        _print_report(check, track)
    return 0 if check.feasible and track.status == "finished" else 1


def _default_aircraft() -> str:
    from ..aircraft import default_aircraft

    return default_aircraft().name


def _command_aircraft(args) -> int:
    from ..aircraft import aircraft_table
    from ..formats import dumps, write_json
    from ..formats.safe_write import check_output

    if getattr(args, "aircraft_command", None) == "measure":
        return _command_measure(args)
    if args.json and args.json != "-":
        check_output(args.json, "--json")
    table = aircraft_table()
    if args.json == "-":
        print(dumps([item.as_dict() for item in table]))
        return 0
    if args.json:
        write_json(args.json, [item.as_dict() for item in table])
        wrote(args, args.json)
    if args.quiet:
        return 0
    from ..output import make_console, print_table

    rows = [(item.name + (" (default)" if item.default else ""), f"{item.airspeed_mps:g}",
             f"{item.turn_radius_m:g}", f"{item.max_climb_deg:g}", f"{item.max_descent_deg:g}",
             f"{item.tracking_margin_m:g}", f"{item.altitude_band_m[0]:,.0f} to {item.altitude_band_m[1]:,.0f}",
             item.description) for item in table]
    print_table(make_console(), ("aircraft", "airspeed (m/s)", "turn radius (m)", "climb (deg)", "descent (deg)",
                                 "tracking margin (m)", "altitude band (m)", "what it is"), rows)
    return 0


def _command_measure(args) -> int:
    from ..aircraft import Aircraft
    from ..formats import write_json
    from ..formats.safe_write import check_output
    from ..simulation import require_jsbsim
    from ..simulation.airframes import airframe
    from ..simulation.envelope import measure_envelope

    names = list(dict.fromkeys(args.names))
    for name in names:
        airframe(name)  # an unknown airframe is refused before any flight
    default = args.default or names[0]
    if default not in names:
        raise UavplanError(f"--default {default}: not among the aircraft measured ({', '.join(names)})")
    check_output(args.out, "--out", packaged=True)  # the packaged table is this command's product
    require_jsbsim()
    import jsbsim

    from ..bench.common import machine

    entries = []
    started = machine()
    for name in names:
        envelope = measure_envelope(name, progress=lambda message: say(args, message))
        flights = envelope.pop("flights")
        envelope.update(default=name == default, measured={
            "command": "uavplan aircraft measure " + " ".join(names) + (f" --default {default}" if args.default else "")
                       + f" --out {args.out}",
            "flights": flights, "jsbsim": jsbsim.__version__, "machine": started})
        Aircraft.from_dict(envelope)  # the table reads it back
        entries.append(envelope)
        say(args, f"{name}: turn radius {envelope['turn_radius_m']:g} m, climb {envelope['max_climb_deg']:g} and "
                  f"descent {envelope['max_descent_deg']:g} degrees, tracking margin {envelope['tracking_margin_m']:g} "
                  f"m ({flights} test flights)")
    import os

    after = [round(value, 2) for value in os.getloadavg()] if hasattr(os, "getloadavg") else []
    for entry in entries:
        entry["measured"]["load_average_after"] = after
    write_json(args.out, {"format": "uavplan aircraft table 1", "aircraft": entries}, packaged=True)
    wrote(args, args.out)
    return 0


def _print_report(check, track) -> None:
    print(f"{'point':>7} {'kind':>4} {'planned leg':>12} {'flown leg':>11} {'extra':>8} {'passed at':>10} "
          f"{'vertical':>9} {'horizontal':>10}  check")
    for item in check.passes:
        print(f"{item.id:>7} {item.kind:>4} {item.planned_leg_m:>12,.1f} {item.flown_leg_m:>11,.1f} "
              f"{item.flown_leg_m - item.planned_leg_m:>+8,.1f} {item.pass_distance_m:>8,.1f} m "
              f"{item.vertical_before:>9.2f} {item.horizontal_before:>10.2f}  {'ok' if item.passed_check else 'FAILS'}")
    print(f"flown {check.flown_length_m:,.1f} m against {check.planned_length_m:,.1f} m planned "
          f"({check.flown_length_m - check.planned_length_m:+,.1f} m); worst pass {check.worst_pass_m:,.1f} m "
          f"(capture radius {check.capture_radius_m:g} m); worst cross-track "
          f"{float(track.cross_track.max()):,.1f} m, worst height error {float(abs(track.height_error).max()):,.1f} m")
    if track.status != "finished":
        print(f"the flight did not finish: {track.status}")
    print("flown route: feasible" if check.feasible else f"flown route: FAILS its check: {check.violation}")


def add_commands(commands) -> None:
    simulate = add_command(
        commands, "simulate", "fly a mission in JSBSim and re-check the route on the flown track",
        "Fly an exported mission (.plan or .waypoints) in a six-degree-of-freedom flight-dynamics model "
        "(JSBSim, flying --aircraft: uavplan's motorglider by default, or JSBSim's c172x; uavplan aircraft lists "
        "them; pip install \"uavplan[sim]\") with L1 path following, altitude and airspeed hold, "
        "and re-evaluate the route's checks on the flown track: the errors grow along the length flown, and a "
        "correction point counts only if passed within --capture-radius. Reports each leg's flown length "
        "against the plan and the distance at which each point was passed. Exit 0 when the flown route keeps "
        "every check, 1 when it does not. Deterministic for a mission, settings and seed. See docs/missions.md.",
        EXAMPLES, _command_simulate)
    field_options(simulate, file_required=True)
    simulate.add_argument("mission", metavar="MISSION", nargs="?",
                          help="the mission to fly: a .plan or .waypoints file (or give --policy)")
    policy = simulate.add_argument_group("an adaptive policy's flights (instead of a MISSION)")
    policy.add_argument("--policy", metavar="POLICY.json",
                        help="fly an adaptive policy (solve --objective adaptive --json): each unreliable correction's "
                             "outcome drawn with the field's probability, a failure switching to its continuation in "
                             "flight as the ground station would (docs/missions.md)")
    policy.add_argument("--flights", metavar="N", type=count_number, default=1,
                        help="how many flights (default 1), each with its own outcomes and turbulence drawn from --seed")
    policy.add_argument("--reaction", metavar="S", type=float, default=0.0,
                        help="seconds flown on past a failed point before its continuation takes over (default 0)")
    policy.add_argument("--workers", metavar="N", type=count_number,
                        help="local processes flying the flights (default one per core)")
    policy.add_argument("--dask", metavar="ADDRESS|local",
                        help="fly them on a Dask cluster (a scheduler's address, or local), as campaigns run")
    group = simulate.add_argument_group("the flight")
    group.add_argument("--route", metavar="IDS",
                       help="the field points the mission is meant to pass (default: the mission's own tags, else "
                            "its waypoints matched to field points)")
    group.add_argument("--match-tolerance", metavar="M", type=float, default=1.0,
                       help="how near (m) an untagged waypoint must be to a point to be that point (default 1, at most "
                            "1,000)")
    group.add_argument("--capture-radius", metavar="M", type=float, default=50.0,
                       help="a correction point corrects only if passed within M metres (default 50, at most 1,000)")
    group.add_argument("--airspeed", metavar="V", type=float,
                       help="true airspeed held, m/s (default: the aircraft's, 45 for both)")
    group.add_argument("--l1", metavar="M", type=float,
                       help="L1 distance of the path following, m, 10 to 10,000 (default: the aircraft's; motorglider "
                            "250, c172x 150)")
    group.add_argument("--max-bank", metavar="DEG", type=float, default=45.0, help="bank limit (default 45)")
    group.add_argument("--wind", metavar="SPEED,FROM", type=_wind,
                       help="a constant wind: m/s, and degrees from north it blows from (default none)")
    group.add_argument("--turbulence", choices=("none", "light", "moderate", "severe"), default="none",
                       help="MIL-F-8785C turbulence, drawn from --seed (default none)")
    group.add_argument("--seed", metavar="S", type=seed_number, default=0, help="seed of the turbulence (default 0)")
    group.add_argument("--json", metavar="FILE", help="write the report as JSON ('-' for standard output)")
    group.add_argument("--plot", metavar="FILE", help="planned against flown, top view and height (.png, .svg, .pdf)")
    geodetic_options(simulate, export=False, success=False)
    listing = add_command(
        commands, "aircraft", "the aircraft the flight check flies, and their envelopes",
        "List the aircraft uavplan's flight check flies with the envelope measured for each: the airspeed it is "
        "flown at, the turning radius it holds, the steepest climb and descent it keeps, the tracking margin its "
        "flights need, and the heights these hold over. --aircraft NAME (solve, evaluate, export, simulate ...) "
        "plans with them. 'uavplan aircraft measure NAME' flies the test flights in JSBSim and writes a table "
        "(docs/missions.md, \"The aircraft\").", AIRCRAFT_EXAMPLES, _command_aircraft)
    listing.add_argument("--json", metavar="FILE", help="write the table as JSON ('-': only JSON on stdout)")
    measures = listing.add_subparsers(dest="aircraft_command", metavar="SUBCOMMAND")
    measure = add_command(
        measures, "measure", "fly the envelope's test flights and write a table",
        "Fly each NAME's test flights in JSBSim (turns of growing radius in calm air and in a 10 m/s wind; "
        "straight and helical climbs and descents bisected at each height of its band) and write the table of "
        "their envelopes, with the command, the machine and JSBSim's version, to --out. A few minutes an aircraft. "
        "uavplan's own table is src/uavplan/data/aircraft.json, written so.",
        ["uavplan aircraft measure motorglider c172x --out src/uavplan/data/aircraft.json"], _command_aircraft)
    measure.add_argument("names", nargs="+", metavar="NAME", help="the airframes to measure: motorglider, c172x")
    measure.add_argument("--default", metavar="NAME", help="the default aircraft of the table (default: the first)")
    measure.add_argument("--out", metavar="FILE", required=True, help="the table to write (JSON)")
