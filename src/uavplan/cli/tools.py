"""``uavplan generate``, ``uavplan plot route|front|convergence``, ``uavplan datasets`` and ``uavplan bench``."""

from __future__ import annotations

from pathlib import Path

from ..errors import UavplanError
from .common import (add_command, add_command_group, count_number, field_options, field_options_checked, load_field,
                     parse_triple, seed_number, wrote)

__all__ = ["add_commands"]


def _given_model_options(args) -> dict:
    """The model options given on the command line (their defaults are None in plot route)."""
    names = ("turn_radius", "p_success", "fail_residual", "initial_heading", "limits", "preset", "tracking_margin",
             "max_climb", "max_descent", "aircraft")
    given = {name: getattr(args, name) for name in names if getattr(args, name, None) is not None}
    if args.approximate_turns:
        given["approximate_turns"] = True
    return given


def _route_of(args):
    """The instance and route to draw: --route on FILE, or a saved result (its field, limits and
    model; options given on the command line take their place)."""
    from ..formats import parse_route, read_json
    from ..formats.results import instance_of_result

    if (args.route is None) == (args.result is None):
        raise UavplanError("give --route IDS or --result RESULT.json (one of them)")
    if args.route is not None:
        if args.file is None:
            raise UavplanError("--route needs FILE, the field the route runs through")
        return load_field(args)[0], parse_route(args.route)
    if args.file == "-":
        raise UavplanError("with --result, FILE is the field's path (or omitted: the result's own), not -")
    data = read_json(args.result, "result file")
    given = _given_model_options(args)
    instance = instance_of_result(data, args.file, args.result)
    if given:
        request = field_options_checked(args)
        chosen = {"turn_radius": request.flight.turn_radius, "approximate_turns": request.flight.approximate_turns,
                  "p_success": request.reliability.p_success, "fail_residual": request.reliability.fail_residual,
                  "tracking_margin": request.flight.tracking_margin, "max_climb": request.flight.max_climb,
                  "max_descent": request.flight.max_descent}
        changes = {name: value for name, value in chosen.items() if name in given}
        if "aircraft" in given:  # the aircraft's envelope, with the flags given beside it
            changes.update({name: getattr(request.flight, name) for name in ("turn_radius", "tracking_margin",
                                                                             "max_climb", "max_descent")})
        if request.flight.initial_heading is not None:
            changes["initial_heading"] = request.flight.initial_heading
        if request.limits is not None:
            changes["limits"] = request.limits
        instance = instance.with_options(**changes)
    return instance, list(data["route"])


def _objective_of(args) -> str | None:
    """What a saved result's route was planned for (``algorithm``, objective), for a title."""
    if args.result is None:
        return None
    from ..formats import read_json

    data = read_json(args.result, "result file")
    if not isinstance(data, dict) or not data.get("objective"):
        return None
    return f"{data.get('algorithm') or 'route'}, objective {data['objective']}"


def _command_plot_route(args) -> int:
    from ..formats.safe_write import check_outputs, write_text
    from ..plots import figure_suffix, route_figure_plotly, route_plot_3d, save_figure
    from ..route import evaluate_route

    # --html or --map alone writes only that page; neither writes the default route.png.
    out = args.out or (None if args.html or args.map else "route.png")
    check_outputs([("--out", out), ("--html", args.html), ("--map", args.map)], inputs=[args.file, args.result])
    if args.map is not None and not str(args.map).lower().endswith((".html", ".htm")):
        raise UavplanError(f"--map {args.map}: the map is an HTML page (FILE.html)")
    if out is not None:
        figure_suffix(out)
    instance, route = _route_of(args)
    evaluation = evaluate_route(instance, route, probability=instance.has_unreliable)  # checks the route first
    length = f"{evaluation.length:,.2f} m" if evaluation.feasible or evaluation.length < float("inf") else "-"
    objective = _objective_of(args)
    probability = (f", success probability {evaluation.success_probability:.4g}"
                   if evaluation.feasible and evaluation.success_probability is not None else "")
    title = (f"{instance.name}: {length}, {evaluation.corrections} correction"
             f"{'' if evaluation.corrections == 1 else 's'}{probability}"
             + (f" ({objective})" if objective else "")
             + ("" if evaluation.feasible else f" (infeasible: {evaluation.violation})"))
    if args.map:
        from ..maps import mission_map_html
        from .common import mission_request

        if args.origin is not None:
            from ..geodesy import parse_origin

            instance = instance.with_options(origin=parse_origin(args.origin, args.altitude or "tangent"))
        if instance.origin is None:
            raise UavplanError("--map needs the field's place on the Earth: give --origin LAT,LON[,ALT] (or a "
                               "'# origin:' comment in the field file)")
        page = mission_map_html(instance, route, mission_request(args), title=title)
    if out is not None:
        save_figure(route_plot_3d(instance, route, title=title), out)
        wrote(args, out)
    if args.html:
        write_text(args.html, route_figure_plotly(instance, route, title=title).to_html(include_plotlyjs=True))
        wrote(args, args.html)
    if args.map:
        write_text(args.map, page)
        wrote(args, args.map)
    return 0


def _saved_result(path: str) -> dict:
    from ..formats import read_json

    data = read_json(path, "result file")
    if not isinstance(data, dict) or "route" not in data:
        raise UavplanError(f"{path}: not a uavplan result (write one with uavplan solve --json FILE)")
    return data


def _command_plot_front(args) -> int:
    from ..formats.safe_write import check_output
    from ..plots import figure_suffix, front_plot, save_figure

    check_output(args.out, "--out", inputs=[args.result])
    figure_suffix(args.out)
    data = _saved_result(args.result)
    front = data.get("front") or []
    if not front:
        raise UavplanError(f"{args.result}: the result has no front (solve with --objective pareto or reliability)")
    reliability = data.get("objective") == "reliability"
    lengths = [entry["length_m"] for entry in front]
    values = [entry["success_probability"] if reliability else entry["corrections"] for entry in front]
    kind = "reliability" if reliability else "pareto"
    title = f"{data.get('instance', '')}: {kind} front, {len(front)} routes"
    save_figure(front_plot(lengths, values, kind, title=title), args.out)
    wrote(args, args.out)
    return 0


def _command_plot_convergence(args) -> int:
    from ..formats.safe_write import check_output
    from ..plots import figure_suffix, run_convergence_plot, save_figure

    check_output(args.out, "--out", inputs=[args.result])
    figure_suffix(args.out)
    data = _saved_result(args.result)
    history = data.get("history") or {}
    if not history.get("best_length_m"):
        raise UavplanError(f"{args.result}: the result has no history (only GA, GAVNS and gavns+ runs have one)")
    title = f"{data.get('instance', '')}: {data.get('algorithm', '')} seed {data.get('seed')}"
    save_figure(run_convergence_plot(history["best_length_m"], history.get("mean_length_m"), title=title), args.out)
    wrote(args, args.out)
    return 0


def _command_generate(args) -> int:
    import sys

    from ..experiments.generate import generate_field
    from ..formats import csv_text, write_csv
    from ..formats.safe_write import check_output
    from ..instance import preset

    out = args.out or f"generated-{args.points}-{args.seed}.csv"
    if out != "-":
        if Path(out).suffix.lower() != ".csv" and not Path(out).exists():
            raise UavplanError(f"--out must be a .csv file (or - for standard output), got {out}")
        check_output(out, "--out")
    box = parse_triple(args.box, "--box", "three positive lengths in metres LENGTH,WIDTH,HEIGHT", positive=True)
    field = generate_field(args.points, args.seed, box=box, unreliable_share=args.unreliable_share,
                           limits=preset(args.preset), layout=args.layout, v_share=args.v_share)
    instance = field.instance
    if out == "-":
        sys.stdout.write(csv_text(instance))
    else:
        write_csv(instance, out)
    length = instance.coordinates[:, 0].max()
    wrote(args, "standard output" if out == "-" else out,
          what=f"{instance.n} points, {args.layout}, {length / 1000:,.0f} km long, seed {args.seed}, feasible under "
               f"{args.preset}, draw {field.attempts}")
    return 0


def _command_bench(args) -> int:
    from ..bench.__main__ import SUITES, main

    if not args.suites:  # a suite runs for minutes: the runner names them, runs none
        return main([])
    unknown = [suite for suite in args.suites if suite not in SUITES and suite != "all"]
    if unknown:
        raise UavplanError(f"unknown benchmark suite {unknown[0]!r} (known: {', '.join(SUITES)}, or all)")
    suites = list(SUITES) if "all" in args.suites else list(dict.fromkeys(args.suites))
    _check_bench_folder(args.out)  # before minutes of work, not after
    return main([*suites, "--out", args.out])


def _check_bench_folder(folder: str) -> None:
    """``--out`` of bench: a folder, or a new one (made by the run); a file or a dangling link
    is refused in one line, naming it."""
    import os

    if os.path.islink(folder) and not os.path.exists(folder):
        raise UavplanError(f"--out: {folder} is a link to a missing path; give a folder")
    if os.path.exists(folder) and not os.path.isdir(folder):
        raise UavplanError(f"--out: {folder} is not a folder (bench writes its CSV, JSON and plots into one)")
    parent = os.path.dirname(os.path.abspath(folder))
    if not os.path.exists(folder) and not os.path.isdir(parent):
        raise UavplanError(f"--out: folder {parent} does not exist")
    if not os.access(folder if os.path.exists(folder) else parent, os.W_OK | os.X_OK):
        raise UavplanError(f"--out: {folder if os.path.exists(folder) else parent} is not writable")


def _command_datasets(args) -> int:
    from ..datasets import DATASETS, SOURCE
    from ..formats import dumps
    from ..instance import PRESETS

    rows = [{"name": item.name, "points": item.points, "preset": item.preset,
             "limits": PRESETS[item.preset].as_dict(), "csv": str(item.path("csv")), "xlsx": str(item.path("xlsx")),
             "contest_file": item.attachment} for item in DATASETS.values()]
    if args.json:
        print(dumps({"source": SOURCE, "datasets": rows}))
        return 0
    print(f"official datasets ({SOURCE}); use a name wherever a FILE is asked for:")
    for row in rows:
        print(f"  {row['name']}  {row['points']} points, limits {PRESETS[row['preset']].describe()}")
        print(f"    {row['csv']}")
        print(f"    {row['xlsx']}  (the contest's {row['contest_file']})")
    return 0


def add_commands(commands) -> None:
    datasets = add_command(
        commands, "datasets", "list the official datasets shipped with uavplan",
        "List the two official datasets of the 2019 China Postgraduate Mathematical Contest in Modeling, problem F, "
        "with their limits and the paths of their CSV and workbook. Their names (gmcm2019-1, gmcm2019-2) work "
        "wherever a command takes a FILE.", ["uavplan datasets", "uavplan datasets --json", "uavplan solve gmcm2019-2"],
        _command_datasets)
    datasets.add_argument("--json", action="store_true", help="print the list as JSON")
    bench = add_command(
        commands, "bench", "run the benchmarks",
        "Run uavplan's benchmarks: core exact-solver speed, GA/GAVNS quality over 30 seeds, scale from 1k to 100k "
        "points, unreliable-point planning, start-up (cold and warm command-line runs). They report times and "
        "ratios into CSV/JSON in --out (and a log-log plot for scale); they assert nothing.",
        ["uavplan bench                      # lists the suites", "uavplan bench core",
         "uavplan bench startup --out results", "uavplan bench all"], _command_bench)
    from ..bench import SUITES

    bench.add_argument("suites", nargs="*", metavar="SUITE",
                       help=f"{', '.join(SUITES)}, or all (none: list them)")
    bench.add_argument("--out", metavar="DIR", default="bench-results",
                       help="folder for the results (default bench-results)")
    generate = add_command(
        commands, "generate", "write a generated competition-like field",
        "Write a competition-like field: A and B at the ends of a box (dense family: the competition's 100 x 100 x "
        "10 km box by default) or of a corridor as long as the point count needs at the competition's density "
        "(long family); about half V points, a share unreliable. Fields are re-drawn until a feasible straight "
        "route exists, so a seed always gives the same field. The file records its limits, so later commands "
        "apply them.",
        ["uavplan generate --points 10000 --seed 1 --out dense-10k.csv",
         "uavplan generate --points 100000 --seed 1 --layout corridor --out long-100k.csv"], _command_generate)
    generate.add_argument("--points", metavar="N", type=count_number, required=True,
                          help="number of points, A and B included")
    generate.add_argument("--seed", metavar="S", type=seed_number, required=True, help="seed of the field")
    generate.add_argument("--box", metavar="L,W,H", help="box in metres (default 100000,100000,10000; corridor: the "
                                                        "length from the density)")
    generate.add_argument("--layout", choices=("box", "corridor"), default="box",
                          help="dense box (default) or long corridor")
    generate.add_argument("--unreliable-share", metavar="SHARE", type=float, default=0.24,
                          help="share of unreliable points (default 0.24)")
    generate.add_argument("--v-share", metavar="SHARE", type=float, default=0.5, help="share of V points (default 0.5)")
    generate.add_argument("--preset", metavar="NAME", default="gmcm2019-1",
                          help="limits the field must be feasible under, recorded in the file (default gmcm2019-1)")
    generate.add_argument("--out", metavar="FILE.csv",
                          help="output CSV, or - for standard output (default generated-N-S.csv)")

    plot_commands = add_command_group(
        commands, "plot", "figures of routes, fronts and runs",
        "Figures of routes (from a route or a saved result), of Pareto and reliability fronts, and of one run's "
        "convergence.",
        ["uavplan plot route gmcm2019-1 --route 0,503,200,80,237,170,278,369,214,397,612",
         "uavplan solve gmcm2019-1 --objective pareto --json front.json && uavplan plot front front.json",
         "uavplan solve gmcm2019-1 --algorithm gavns --json run.json && uavplan plot convergence run.json"])
    route = add_command(
        plot_commands, "route", "draw one route in 3-D",
        "Draw a route in 3-D: start and end, V and H points in two colours, straight pieces and turning arcs in two "
        "colours, and the A-B line; a PNG (or PDF, SVG), with --html an interactive view, and with --map its "
        "mission on a map. The route is --route on FILE, or a saved result (--result): its field, limits and flight "
        "model, which options given here replace.",
        ["uavplan plot route gmcm2019-1 --turn-radius 200 --route 0,503,200,80,237,170,278,369,214,397,612 "
         "--out route.png --html route.html",
         "uavplan solve gmcm2019-1 --aircraft motorglider --json run.json && uavplan plot route --result run.json "
         "--origin 30.5,114.3,50 --autopilot px4 --map route-map.html",
         "uavplan solve gmcm2019-2 --turn-radius 200 --json run.json && uavplan plot route --result run.json"],
        _command_plot_route)
    field_options(route, defaults=False)
    route.add_argument("--route", metavar="IDS", help="point ids from A to B, comma separated")
    route.add_argument("--result", metavar="RESULT.json", help="draw the route of a saved result (solve --json)")
    route.add_argument("--out", metavar="FILE.png", help="figure file, type by extension: .png, .pdf, .svg, ... "
                       "(default route.png, unless only --html is given)")
    route.add_argument("--html", metavar="FILE.html", help="also write an interactive view (plotly, works offline)")
    route.add_argument("--map", metavar="FILE.html",
                       help="also write the route's mission on a map (Leaflet, by folium): legs, turns and helices, "
                            "correction points by kind (unreliable ones ringed), home, take-off and landing; "
                            "everything but the tiles draws offline (docs/missions.md)")
    from .common import geodetic_options

    places = geodetic_options(route, export=False, success=False)
    from ..formats.autopilots import AUTOPILOTS, END_ACTIONS, START_MODES

    places.add_argument("--autopilot", choices=tuple(AUTOPILOTS), default="generic",
                        help="the mission --map draws: px4 and ardupilot add the take-off climb-out and the landing")
    places.add_argument("--home", metavar="LAT,LON[,ALT]", help="home on the map (default: on the ground below A)")
    places.add_argument("--start", choices=START_MODES, default="takeoff", help="as for an export (default takeoff)")
    places.add_argument("--at-b", choices=END_ACTIONS, help="as for an export (default land for px4 and ardupilot)")
    places.add_argument("--takeoff-height", metavar="M", type=float, default=50.0,
                        help="a fixed-wing take-off's height above home (default 50)")
    places.add_argument("--arc-tolerance", metavar="M", type=float, default=1.0,
                        help="the most (m) a drawn turn or helix strays from the flown one (default 1)")
    front = add_command(
        plot_commands, "front", "draw a Pareto or reliability front from a saved result",
        "Draw the front of a saved result: length against corrections (--objective pareto) or against the "
        "probability of arriving (--objective reliability), each route numbered as in the result.",
        ["uavplan solve gmcm2019-1 --objective reliability --json front.json",
         "uavplan plot front front.json --out front.png"], _command_plot_front)
    front.add_argument("result", metavar="RESULT.json", help="a result written by solve --json")
    front.add_argument("--out", metavar="FILE.png", default="front.png", help="figure file (default front.png)")
    convergence = add_command(
        plot_commands, "convergence", "draw one run's convergence from a saved result",
        "Draw a metaheuristic run's best and population mean length per generation (its history).",
        ["uavplan solve gmcm2019-1 --algorithm ga --seed 3 --json run.json",
         "uavplan plot convergence run.json --out convergence.png"], _command_plot_convergence)
    convergence.add_argument("result", metavar="RESULT.json", help="a GA, GAVNS or gavns+ result written by solve --json")
    convergence.add_argument("--out", metavar="FILE.png", default="convergence.png",
                             help="figure file (default convergence.png)")
