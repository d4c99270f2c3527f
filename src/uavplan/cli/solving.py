"""``uavplan solve``, ``uavplan evaluate`` and ``uavplan export``."""

from __future__ import annotations

import math

from ..errors import RouteError, UavplanError
from .common import (FieldRequest, add_command, build_exports, check_envelope, check_exports, check_fits,
                    check_output_paths, count_number, deprecated, endurance_exceeded, envelope_notes, field_options,
                    field_options_checked, geodetic_options, load_field, metaheuristic_options,
                    metaheuristic_settings, mission_airspeed, mission_options, nearness_option, output_options,
                    route_too_unlikely, say, workbook_routes, write_exports, write_outputs, wrote)

__all__ = ["add_commands"]


def _solve_request(args) -> tuple[str, str, FieldRequest]:
    """The algorithm and objective the flags ask for (``--objective adaptive`` is the adaptive
    solver and its objective; ``--policy adaptive``, its earlier spelling, still works with a
    deprecation note) and the field, checked against the registry before anything is loaded."""
    from ..solvers.registry import solver

    algorithm, objective = args.algorithm, args.objective
    if args.policy is not None:  # --policy names a policy FILE (evaluate); as a choice here it is deprecated
        deprecated(args, f"solve --policy {args.policy}",
                   "--objective adaptive" if args.policy == "adaptive" else "no flag (one fixed route is the default)")
    if args.policy == "adaptive":
        if objective not in ("length", "adaptive"):
            raise UavplanError("--policy adaptive has its own objective (the highest arrival probability, then the "
                               f"least expected length): drop --objective {objective}")
        objective = "adaptive"
    if objective == "adaptive":
        if algorithm not in ("exact", "adaptive"):
            raise UavplanError(f"--objective adaptive is solved exactly; --algorithm {algorithm} does not apply")
        algorithm = "adaptive"
    request = field_options_checked(args)
    solver(algorithm).method_for(objective, request.flight.name)
    return algorithm, objective, request


def _command_solve(args) -> int:
    from ..output import print_result, result_to_dict
    from ..progress import generation_progress
    from ..solvers import make_config, solve
    from ..solvers.registry import solver

    algorithm, objective, request = _solve_request(args)
    spec = solver(algorithm)
    if spec.result_type(objective) == "policy":
        from .policies import solve_policy

        return solve_policy(args, algorithm)
    if args.allow_revisits:
        raise UavplanError("--allow-revisits applies to --objective adaptive (a fixed route never revisits a point)")
    if args.max_labels is not None:
        raise UavplanError("--max-labels applies to --objective adaptive (the route solvers size their own searches)")
    check_output_paths(args, [args.file])
    check_exports(args, None)
    config = make_config(algorithm, objective=objective, **metaheuristic_settings(args))
    quiet = args.quiet or args.json == "-"
    instance, preset_name = load_field(args, request)
    check_exports(args, instance)
    check_fits(config, instance)  # refused in one line before any work
    with generation_progress(not quiet and spec.builtin and not spec.exact, f"{algorithm} seed {args.seed}") as bar:
        result = solve(algorithm, instance, config, seed=None if spec.exact else args.seed, progress=bar)
    route, probability = (result.route, result.success_probability) if result.feasible else (None, None)
    if route_too_unlikely(args, instance, route, probability):
        return 1
    data = result_to_dict(instance, result, preset_name)
    mission = build_exports(args, instance, route)  # refused before anything is written
    if endurance_exceeded(args, mission):
        return 1
    write_outputs(args, instance, data, workbook_routes(result))
    write_exports(args, instance, route, probability, mission)
    envelope_notes(args, instance, route)
    if not quiet:
        print_result(instance, result, preset_name, verbose=args.verbose, airspeed=mission_airspeed(args))
    if args.xlsx and not result.feasible:
        say(args, f"no feasible route, so {args.xlsx} was not written")
    return 0 if result.feasible else 1


def _command_evaluate(args) -> int:
    from ..formats import parse_route
    from ..output import evaluation_to_dict, print_evaluation
    from ..route import evaluate_route

    if args.policy is not None:
        if args.route is not None or args.route_file is not None:
            raise UavplanError("give one of --route IDS, --route-file MISSION or --policy FILE")
        from .policies import evaluate_policy_file

        return evaluate_policy_file(args)
    check_output_paths(args, [args.file, args.route_file])
    check_exports(args, None)
    if (args.route is None) == (args.route_file is None):
        raise UavplanError("give --route IDS, --route-file MISSION or --policy FILE (one of them)")
    route = parse_route(args.route) if args.route is not None else None
    instance, preset_name = load_field(args)
    check_exports(args, instance)
    if route is None:
        from ..formats.missions import read_mission_route

        tolerance = nearness_option(args.match_tolerance, "--match-tolerance")
        route, notes = read_mission_route(args.route_file, instance, instance.origin, tolerance)
    else:
        notes = []
    start_after, start, heading = _continuation_start(args)
    if heading is not None and args.initial_heading is None:  # the heading the continuation leaves with
        from ..policy import instance_leaving_with

        instance = instance_leaving_with(instance, heading)
    if start is not None:
        if args.export:
            raise UavplanError("--export writes missions from A; a continuation is written by export POLICY.json "
                               "--outcomes ...")
        route = route if route and route[0] == start_after else [start_after, *route]
    try:
        evaluation = evaluate_route(instance, route, start=start)
    except RouteError as error:
        hint = ("; a continuation? give --start-after ID --start-errors V,H"
                if start is None and "must start at A" in str(error) else "")
        raise RouteError(f"{error}{hint}") from None
    for note in notes:  # once the route is known to be one: a refusal is its one line
        say(args, f"{args.route_file}: {note}")
    data = evaluation_to_dict(instance, evaluation, preset_name, continuation=_continuation_data(
        instance, evaluation, start) if start is not None else None)
    route = list(evaluation.route) if evaluation.feasible else None
    if route_too_unlikely(args, instance, route, evaluation.success_probability):
        return 1
    mission = build_exports(args, instance, route)  # refused before anything is written
    if endurance_exceeded(args, mission):
        return 1
    write_outputs(args, instance, data, [("evaluated route", evaluation.route)])
    write_exports(args, instance, route, evaluation.success_probability, mission)
    envelope_notes(args, instance, evaluation.route)
    if args.json != "-" and not args.quiet:
        print_evaluation(instance, evaluation, preset_name)
        if start is not None:
            entry = data["continuation"]
            print(f"continuation: after the failed correction at {start_after}, errors {start[0]:.3f}, {start[1]:.3f}; "
                  f"every check kept with up to {entry['extra_length_margin_m']:,.1f} m more flown before the first "
                  f"correction: take over within {entry['takeover_distance_m']:,.1f} m past point {start_after}")
    return 0 if evaluation.feasible else 1


def _continuation_start(args):
    """The failed point, errors and heading (None: none recorded) a continuation starts with:
    --start-after and --start-errors (a turning radius's heading from --initial-heading), else
    the mission file's own entry, else (None, None, None): a route from A."""
    from ..formats.missions import read_mission_continuation

    given = (args.start_after is not None, args.start_errors is not None)
    if given[0] != given[1]:
        raise UavplanError("give --start-after ID and --start-errors V,H together (where a continuation starts)")
    if given[0]:
        try:
            values = [float(value) for value in args.start_errors.split(",")]
        except ValueError:
            values = []
        if len(values) != 2 or not all(math.isfinite(value) and value >= 0 for value in values):
            raise UavplanError(f"--start-errors {args.start_errors!r}: give two errors V,H, each 0 or more")
        return args.start_after, (values[0], values[1]), None
    if args.route_file is not None:
        found = read_mission_continuation(args.route_file)
        if found is not None:
            return found
    return None, None, None


def _continuation_data(instance, evaluation, start) -> dict:
    """The ``continuation`` entry of an evaluation's JSON (see docs/json.md)."""
    from ..route import extra_length_margin

    margin = extra_length_margin(instance, evaluation)
    return {"starts_after": int(evaluation.route[0]), "start_errors": [float(start[0]), float(start[1])],
            "extra_length_margin_m": margin, "takeover_distance_m": margin / 2}


def _setting_rows(config) -> list[list[str]]:
    """Each setting of a config class: name, default, range or choices, meaning."""
    from dataclasses import MISSING, fields

    rows = []
    for item in fields(config):
        rule = item.metadata or {}
        default = item.default if item.default is not MISSING else None
        if rule.get("choices") is not None:
            allowed = " | ".join(str(choice).lower() if isinstance(choice, bool) else str(choice)
                                 for choice in rule["choices"])
        elif rule.get("names"):
            allowed = "names, comma-separated"
        elif rule.get("low") is not None or rule.get("high") is not None:
            def number(value) -> str:
                return f"{int(value):,}" if float(value).is_integer() and abs(value) < 1e15 else f"{value:g}"

            low = "-inf" if rule.get("low") is None else number(rule["low"])
            high = "inf" if rule.get("high") is None else number(rule["high"])
            allowed = f"{'(' if rule.get('low_open') else '['}{low}, {high}]" + (" integer" if rule.get("integer")
                                                                                 else "")
        else:
            allowed = ""
        rows.append([item.name, _shown(default), allowed, rule.get("help", "")])
    return rows


def _shown(value) -> str:
    """A setting's value as --set takes it (true, not True; N1,N4 for a list; none)."""
    if isinstance(value, bool):
        return str(value).lower()
    if value is None:
        return "none"
    if isinstance(value, (list, tuple)):
        return ",".join(map(str, value))
    return str(value)


def _command_solvers(args) -> int:
    from ..output import make_console, print_table
    from ..solvers.registry import PLUGIN_ERRORS, solver, solvers

    console = make_console()
    if args.name:
        spec = solver(args.name)
        console.print(f"{spec.name} ({'built-in' if spec.builtin else 'plug-in'}): {spec.summary}", markup=False,
                      highlight=False)
        print_table(console, ("method", "objectives", "flight models", "result", "kernels"),
                    [[method.name, ", ".join(method.objectives), ", ".join(method.flight_models), method.result,
                      ", ".join(method.kernels) or "-"] for method in spec.all_methods()])
        config = spec.config_class()
        defaults = dict(spec.defaults)
        rows = [row if row[0] not in defaults else [row[0], _shown(defaults[row[0]]), *row[2:]]
                for row in _setting_rows(config)]
        print_table(console, ("setting", "default", "range", "meaning"), rows,
                    f"settings ({config.__name__})")
        return 0
    rows, settings = [], []
    for spec in solvers(plugins=True).values():
        rows.append([spec.name, "built-in" if spec.builtin else "plug-in", ", ".join(spec.objectives()),
                     ", ".join(spec.flight_models()), spec.summary])
        config = spec.config_class()
        names = [name for name in config.settings() if name != "objective"] if hasattr(config, "settings") else []
        settings.append(f"{spec.name} settings: {', '.join(names) or '(none)'}")
    print_table(console, ("name", "kind", "objectives", "flight models", "summary"), rows)
    for line in settings:
        print(line)
    print("uavplan solvers NAME shows a solver's methods and each setting with its default, range and meaning")
    for name, error in PLUGIN_ERRORS.items():
        say(args, f"plug-in {name} could not be loaded: {error}")
    return 0


def _command_export(args) -> int:
    from ..formats import read_json
    from ..formats.missions import mission_format
    from ..formats.results import instance_of_result

    outputs = args.out
    data = read_json(args.result, "result file")
    if isinstance(data, dict) and (data.get("policy_model") == "adaptive" or "policy" in data):
        return _export_policy(args, data)
    for path in outputs:
        if path == "-":
            raise UavplanError("--out needs a file path (its extension names the format)")
        mission_format(path)
    args.export, args.export_option = outputs, "--out"
    check_output_paths(args, [args.result, args.field])
    instance = _placed(args, instance_of_result(data, args.field, args.result))
    check_envelope(args, instance)
    check_exports(args, instance)
    route = data.get("route") or None
    if route is not None and not (isinstance(route, list) and all(isinstance(i, int) and not isinstance(i, bool)
                                                                  for i in route)):
        raise UavplanError(f"{args.result}: its route is not a list of point ids")
    if route is None:
        raise UavplanError(f"{args.result}: the result has no route (it found no feasible one)")
    if route_too_unlikely(args, instance, route):
        return 1
    mission = build_exports(args, instance, route)
    if endurance_exceeded(args, mission):
        return 1
    write_exports(args, instance, route, mission=mission)
    return 0


def _placed(args, instance):
    """The instance placed where --origin and --altitude say (else where its result says)."""
    from ..geodesy import parse_origin

    if args.origin is not None:
        return instance.with_options(origin=parse_origin(args.origin, args.altitude or "tangent"))
    if args.altitude is not None and instance.origin is not None:
        return instance.with_options(origin=instance.origin.with_mode(args.altitude))
    return instance


def _export_policy(args, data) -> int:
    """An adaptive policy as contingency missions: the nominal one, a continuation per decision
    after a failed correction, and the manifest, in the folder --out names."""
    from pathlib import Path

    from ..formats.contingency import contingency_plan, manifest_table, write_contingency_missions
    from ..formats.policies import policy_from_dict
    from ..formats.results import instance_of_result
    from ..policy import evaluate_policy
    from .common import mission_request

    if args.outcomes is not None:
        return _export_continuation(args, data)
    if len(args.out) != 1 or args.out[0] == "-":
        raise UavplanError("--out: a policy is exported as a folder of missions; give one folder path")
    folder = Path(args.out[0])
    if folder.suffix.lower() in (".plan", ".waypoints", ".geojson", ".kml"):
        raise UavplanError(f"--out {folder}: an adaptive policy is a set of missions (the nominal one and a "
                           f"continuation per failed correction), written into a folder; give a folder path")
    if Path(args.result).resolve() == folder.resolve() or (args.field and Path(args.field).resolve() == folder.resolve()):
        raise UavplanError(f"--out: {folder} is also an input; give another path")
    instance = _placed(args, instance_of_result(data, args.field, args.result))
    if instance.origin is None:
        raise UavplanError("--out needs the field's place on the Earth: give --origin LAT,LON[,ALT] (or a '# origin:' "
                           "comment in the field file)")
    root = policy_from_dict(data.get("policy"), args.result)
    outcome = evaluate_policy(instance, root)
    plan = contingency_plan(instance, root, mission_request(args))
    suffix = "." + args.mission_format
    written = write_contingency_missions(folder, plan, suffix, outcome.probability)
    wrote(args, folder, what=f"{len(plan)} missions: the nominal one and {len(plan) - 1} continuations, and the "
                             f"manifest")
    if not args.quiet:
        print(manifest_table(plan, suffix), end="")
    del written
    return 0


def _export_continuation(args, data) -> int:
    """``export POLICY --outcomes ...``: the one mission to fly after the outcomes seen so far."""
    from ..formats.contingency import continuation_mission, parse_outcomes
    from ..formats.missions import mission_format
    from ..formats.policies import policy_from_dict
    from ..formats.results import instance_of_result
    from .common import mission_request

    outcomes = parse_outcomes(args.outcomes)
    for path in args.out:
        if path == "-":
            raise UavplanError("--out needs a file path (its extension names the format)")
        mission_format(path)
    args.export, args.export_option = args.out, "--out"
    check_output_paths(args, [args.result, args.field])
    instance = _placed(args, instance_of_result(data, args.field, args.result))
    if instance.origin is None:
        raise UavplanError("--out needs the field's place on the Earth: give --origin LAT,LON[,ALT] (or a '# origin:' "
                           "comment in the field file)")
    root = policy_from_dict(data.get("policy"), args.result)
    branch, mission = continuation_mission(instance, root, outcomes, mission_request(args))
    if mission is None:
        say(args, f"no mission to fly on: after the failed correction at {branch.start} the policy gives up (no flight "
                  f"from there arrives with every check kept); bring the vehicle home. Nothing written")
        return 1
    from ..formats.missions import write_mission

    for path in args.out:
        write_mission(path, mission)
    after = ("the nominal mission (no correction failed)" if not branch.continuation
             else f"the continuation after the failed correction at {branch.start} (errors {branch.start_errors[0]:.3f}, "
                  f"{branch.start_errors[1]:.3f}), first waypoint point {branch.route[1]}; take over within "
                  f"{mission.extra_length_margin / 2:,.1f} m past point {branch.start}")
    wrote(args, *args.out, what=f"{after}; {mission.planned_length:,.2f} m to B; probability of these outcomes "
                                f"{branch.probability:.6g}")
    return 0


def add_commands(commands) -> None:
    from ..objectives import OBJECTIVES
    from ..solvers.registry import algorithm_help

    solve = add_command(
        commands, "solve", "plan a route (exact by default)",
        "Plan a route through a field: exact label setting (proven optimal) or GAVNS / GA. Prints the limits used, "
        "the route, its length, corrections, optimality, the time and the per-point error table.",
        ["uavplan solve                                   # the embedded default field",
         "uavplan solve gmcm2019-1 --objective pareto",
         "uavplan solve gmcm2019-2 --turn-radius 200 --json route.json",
         "uavplan solve gmcm2019-1 --algorithm gavns --seed 3 --time-limit 60",
         "uavplan generate --points 500 --seed 1 --out - | uavplan solve -",
         "uavplan solve gmcm2019-1 --origin 30.5,114.3,50 --export mission.plan --export route.geojson",
         "uavplan solve gmcm2019-2 --objective adaptive --json policy.json   # replan after each outcome"],
        _command_solve)
    field_options(solve)
    solve.add_argument("--objective", choices=tuple(OBJECTIVES), default="length",
                       help="length (default), corrections (fewest, then shortest), pareto (both), robust "
                            "(success probability 1), robust-corrections, reliability (probability/length front), "
                            "adaptive (the optimal adaptive policy: the next point chosen after each outcome, "
                            "highest probability of arriving, then least expected length; with a turning radius "
                            "among the policies that always arrive)")
    solve.add_argument("--algorithm", metavar="NAME", default="exact",
                       help=f"exact is the default; gavns+ the improved GAVNS. {algorithm_help()} "
                            f"(uavplan solvers lists them)")
    metaheuristic_options(solve)
    output_options(solve)
    geodetic_options(solve)
    solve.add_argument("--verbose", action="store_true", help="a front prints every point's route table too")
    policy = solve.add_argument_group("adaptive policy (replanning after each correction's outcome)")
    policy.add_argument("--policy", choices=("fixed", "adaptive"), default=None,
                        help="deprecated: use --objective adaptive (--policy names a policy file, as in evaluate)")
    policy.add_argument("--allow-revisits", action="store_true",
                        help="let a branch of the policy visit a point again (a failed point retried, each "
                             "visit's outcome independent); by default every branch visits a point once")
    policy.add_argument("--max-labels", type=count_number, default=None, metavar="N",
                        help="label limit of the policy search over all its relaxations (default 4,000,000, at "
                             "most 50,000,000; the tree search that closes them may use five states per label, "
                             "at most 60,000,000): a search that reaches it says what it proved and exits 1")

    evaluate = add_command(
        commands, "evaluate", "evaluate a given route",
        "Evaluate a route: each point's errors before and after correction, the length, and the first violated "
        "check if it is infeasible.",
        ["uavplan evaluate gmcm2019-1 --route 0,503,69,506,28,183,194,450,594,397,612",
         "uavplan evaluate gmcm2019-1 --route-file mission.plan     # an edited mission, before flight",
         "uavplan evaluate gmcm2019-2 --policy policy.json          # a saved adaptive policy",
         "uavplan evaluate gmcm2019-2 --route-file next.plan        # a continuation (export --outcomes)"],
        _command_evaluate)
    field_options(evaluate, file_required=True)
    evaluate.add_argument("--route", metavar="IDS", help="point ids from A to B, comma separated")
    evaluate.add_argument("--route-file", metavar="MISSION",
                          help="a .plan or .waypoints mission: its waypoints matched to the field's points by "
                               "position (arc and hand-added waypoints are skipped and counted)")
    evaluate.add_argument("--policy", metavar="FILE",
                          help="an adaptive policy (solve --objective adaptive --json): every outcome flown exactly")
    evaluate.add_argument("--match-tolerance", metavar="M", type=float, default=1.0,
                          help="how near (m) a waypoint must be to a point to be that point (default 1, at most 1,000)")
    evaluate.add_argument("--start-after", metavar="ID", type=int,
                          help="a continuation: the failed point it starts after (a .plan continuation says so "
                               "itself); give --start-errors too")
    evaluate.add_argument("--start-errors", metavar="V,H",
                          help="a continuation: the vertical and horizontal errors leaving the failed point")
    output_options(evaluate)
    geodetic_options(evaluate)

    solvers_command = add_command(
        commands, "solvers", "list the solvers: built-in and plug-ins",
        "List every solver --algorithm accepts: the built-in ones and those third-party packages register in the "
        "'uavplan.solvers' entry-point group (see docs/plugins.md), with the objectives and flight models each "
        "declares. A solver can also be named as module:function. With NAME: its methods (which objective in which "
        "flight model, what it returns, which kernels) and every setting with its default, range and meaning.",
        ["uavplan solvers", "uavplan solvers gavns", "uavplan solve gmcm2019-1 --algorithm greedy --seed 1"],
        _command_solvers)
    solvers_command.add_argument("name", metavar="NAME", nargs="?", help="a solver to show in full")

    export = add_command(
        commands, "export", "write a saved result as a mission (.plan, .waypoints, .geojson, .kml)",
        "Write the route of a saved result (solve --json) as a mission for a flight controller or a map: "
        "QGroundControl .plan, MAVLink .waypoints (QGC WPL 110), GeoJSON or KML, by the extension of --out. "
        "Turn-aware arcs become waypoints within --arc-tolerance. Heights: .plan and .waypoints above the "
        "origin (MAVLink frame 3), GeoJSON and KML above the WGS84 ellipsoid.",
        ["uavplan solve gmcm2019-1 --json run.json && uavplan export run.json --origin 30.5,114.3,50 --out m.plan",
         "uavplan export run.json --origin 30.5,114.3 --altitude level --out route.kml --out route.waypoints",
         "uavplan export policy.json --origin 30.5,114.3,50 --out policy/      # every mission of a policy",
         "uavplan export policy.json --origin 30.5,114.3,50 --outcomes 503=fail --out next.plan   # the one to fly "
         "now"],
        _command_export)
    export.add_argument("result", metavar="RESULT.json", help="a result written by solve --json")
    export.add_argument("--field", metavar="FILE", help="the result's field (default: the file or dataset it names)")
    export.add_argument("--aircraft", metavar="NAME",
                        help="the aircraft to fly it (uavplan aircraft): refuse a result planned with tighter turns, "
                             "steeper climbs or a smaller tracking margin than its envelope")
    export.add_argument("--out", metavar="FILE", action="append", required=True,
                        help="the mission file; its extension names the format; repeat for several. For an "
                             "adaptive policy: the folder of its contingency missions and manifest (or, with "
                             "--outcomes, the one mission file to fly next)")
    export.add_argument("--outcomes", metavar="ID=ok|fail,...",
                        help="an adaptive policy in flight: the corrections' outcomes seen so far, in flight order "
                             "(successes may be left out); writes the one mission to fly now, from where the "
                             "vehicle is (after the last failed point) to B"),
    group = geodetic_options(export, export=False)
    group.add_argument("--arc-tolerance", metavar="M", type=float, default=1.0,
                       help="the most (m) a chord may stray from its arc, and the path be shorter (default 1)")
    mission_options(group)
    group.add_argument("--mission-format", choices=("plan", "waypoints", "geojson", "kml"), default="plan",
                       help="an adaptive policy's missions are written as .plan (default), .waypoints, .geojson "
                            "or .kml files"),
