"""``uavplan generate``, ``uavplan plot route`` and ``uavplan bench``."""

from __future__ import annotations

from pathlib import Path

from ..errors import UavplanError
from .common import add_command, field_options, load_field, parse_triple, seed_number

__all__ = ["add_commands"]


def _command_plot_route(args) -> int:
    from ..formats import parse_route
    from ..formats.safe_write import check_outputs, write_text
    from ..plots import figure_suffix, route_figure_plotly, route_plot_3d, save_figure
    from ..route import evaluate_route

    route = parse_route(args.route)
    # --html alone writes only the HTML page; neither writes the default route.png.
    out = args.out or (None if args.html else "route.png")
    check_outputs([("--out", out), ("--html", args.html)], inputs=[args.file])
    if out is not None:
        figure_suffix(out)
    instance, _ = load_field(args)
    evaluation = evaluate_route(instance, route, probability=False)  # checks the route first
    title = (f"{instance.name}: {evaluation.length:,.2f} m, {evaluation.corrections} corrections" +
             ("" if evaluation.feasible else f" (infeasible: {evaluation.violation})"))
    if out is not None:
        save_figure(route_plot_3d(instance, route, title=title), out)
        print(f"wrote {out}")
    if args.html:
        write_text(args.html, route_figure_plotly(instance, route, title=title).to_html(include_plotlyjs=True))
        print(f"wrote {args.html}")
    return 0


def _command_generate(args) -> int:
    from ..experiments.generate import generate_field
    from ..formats import write_csv
    from ..formats.safe_write import check_output
    from ..instance import preset

    out = Path(args.out)
    if out.suffix.lower() != ".csv":
        raise UavplanError(f"--out must be a .csv file, got {args.out}")
    check_output(out, "--out")
    box = parse_triple(args.box, "--box", "three positive lengths in metres LENGTH,WIDTH,HEIGHT", positive=True)
    field = generate_field(args.points, args.seed, box=box, unreliable_share=args.unreliable_share,
                           limits=preset(args.preset), layout=args.layout, v_share=args.v_share)
    write_csv(field.instance, out)
    instance = field.instance
    length = instance.coordinates[:, 0].max()
    print(f"wrote {out}: {instance.n} points ({args.layout}, {length / 1000:,.0f} km long), seed {args.seed}, "
          f"feasible under {args.preset} (draw {field.attempts})")
    return 0


def _command_bench(args) -> int:
    from ..bench.__main__ import SUITES, main

    unknown = [suite for suite in args.suites if suite not in SUITES]
    if unknown:
        raise UavplanError(f"unknown benchmark suite {unknown[0]!r} (known: {', '.join(SUITES)})")
    return main([*args.suites, "--out", args.out])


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
        ["uavplan bench core", "uavplan bench startup --out results"], _command_bench)
    bench.add_argument("suites", nargs="*", metavar="SUITE",
                       help="core, ga, scale, unreliable, startup (default: all)")
    bench.add_argument("--out", default="bench-results", help="folder for the results (default bench-results)")
    generate = add_command(
        commands, "generate", "write a generated competition-like field",
        "Write a competition-like field: A and B at the ends of a box (dense family: the competition's 100 x 100 x "
        "10 km box by default) or of a corridor as long as the point count needs at the competition's density "
        "(long family); about half V points, a share unreliable. Fields are re-drawn until a feasible straight "
        "route exists, so a seed always gives the same field. The file records its limits, so later commands "
        "apply them.",
        ["uavplan generate --points 10000 --seed 1 --out dense-10k.csv",
         "uavplan generate --points 100000 --seed 1 --layout corridor --out long-100k.csv"], _command_generate)
    generate.add_argument("--points", type=int, required=True, help="number of points, A and B included")
    generate.add_argument("--seed", type=seed_number, required=True, help="seed of the field")
    generate.add_argument("--box", metavar="L,W,H", help="box in metres (default 100000,100000,10000; corridor: the "
                                                        "length from the density)")
    generate.add_argument("--layout", choices=("box", "corridor"), default="box",
                          help="dense box (default) or long corridor")
    generate.add_argument("--unreliable-share", type=float, default=0.24,
                          help="share of unreliable points (default 0.24)")
    generate.add_argument("--v-share", type=float, default=0.5, help="share of V points (default 0.5)")
    generate.add_argument("--preset", default="gmcm2019-1", help="limits the field must be feasible under")
    generate.add_argument("--out", required=True, metavar="FILE.csv", help="output CSV")

    plot = add_command(commands, "plot", "figures", "Figures of routes.",
                       ["uavplan plot route gmcm2019-1 --route 0,503,200,80,237,170,278,369,214,397,612"])
    plot_commands = plot.add_subparsers(dest="plot_command", metavar="SUBCOMMAND")
    plot_commands.required = True
    route = add_command(
        plot_commands, "route", "draw one route in 3-D",
        "Draw a route in 3-D: start and end, V and H points in two colours, straight pieces and turning arcs in two "
        "colours, and the A-B line.",
        ["uavplan plot route gmcm2019-1 --turn-radius 200 --route 0,503,200,80,237,170,278,369,214,397,612 "
         "--out route.png --html route.html"], _command_plot_route)
    field_options(route, file_required=True)
    route.add_argument("--route", required=True, metavar="IDS", help="point ids from A to B, comma separated")
    route.add_argument("--out", metavar="PNG", help="figure file, type by extension: .png, .pdf, .svg, ... "
                       "(default route.png, unless only --html is given)")
    route.add_argument("--html", metavar="HTML", help="also write an interactive view (plotly, works offline)")
