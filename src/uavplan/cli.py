"""The ``uavplan`` command line.

Every command has ``--help``. Input errors print one line ``uavplan: error: ...`` on stderr and
exit with status 2, before anything is written.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Sequence

from .errors import UavplanError

__all__ = ["main", "build_parser"]

EXIT_INPUT_ERROR = 2

_DESCRIPTION = """\
Plan the flight route of a UAV through a 3-D field of positioning-error correction points:
the shortest route (or fewest corrections) that keeps the accumulated vertical and horizontal
errors within the limits, proven optimal by label setting, or found by GAVNS / GA.
"""


# -- shared option groups -----------------------------------------------------------------------

def _field_options(parser: argparse.ArgumentParser, file_required: bool = False) -> None:
    if file_required:
        parser.add_argument("file", metavar="FILE", help="field of points (.csv or official .xlsx)")
    else:
        parser.add_argument("file", metavar="FILE", nargs="?",
                            help="field of points (.csv or official .xlsx); default: the embedded generated field")
    group = parser.add_argument_group("field and model")
    group.add_argument("--preset", metavar="NAME",
                       help="limits preset: gmcm2019-1 or gmcm2019-2 (default: from the file name, else gmcm2019-1)")
    group.add_argument("--limits", metavar="A1,A2,B1,B2,THETA,DELTA",
                       help="explicit limits alpha1,alpha2,beta1,beta2,theta,delta (overrides --preset)")
    group.add_argument("--turn-radius", metavar="R", type=float, default=0.0,
                       help="minimum turning radius in metres; 0 (default) flies straight legs, the paper uses 200")
    group.add_argument("--initial-heading", metavar="X,Y,Z",
                       help="heading at A for the turn-aware model (default: free, first leg straight)")
    group.add_argument("--approximate-turns", action="store_true",
                       help="use the paper's Eq. (6) leg length (turn angle taken as w), an approximation")
    group.add_argument("--p-success", metavar="P", type=float, default=0.8,
                       help="success probability of an unreliable correction (default 0.8)")
    group.add_argument("--fail-residual", metavar="E", type=float, default=5.0,
                       help="error left by a failed correction: min(e, E) (default 5)")


def _output_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("output")
    group.add_argument("--json", metavar="PATH", help="write the result as JSON to PATH; '-' prints only JSON on stdout")
    group.add_argument("--xlsx", metavar="PATH", help="write the route table as a workbook in the competition's shape")


def _metaheuristic_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("GAVNS / GA (paper defaults)")
    group.add_argument("--seed", type=int, default=0, help="seed of the run (default 0)")
    group.add_argument("--generations", type=int, help="generations (default 500)")
    group.add_argument("--population", type=int, help="population size (default 100)")
    group.add_argument("--pool-size", type=int, help="mating pool size (default 100)")
    group.add_argument("--crossover-probability", type=float, help="Pc (default 0.8)")
    group.add_argument("--mutation-probability", type=float, help="Pm (default 0.25)")


_METAHEURISTIC_SETTINGS = ("generations", "population", "pool_size", "crossover_probability", "mutation_probability")


def _metaheuristic_settings(args) -> dict:
    """The GA/GAVNS settings given on the command line (the others keep their defaults)."""
    return {name: getattr(args, name) for name in _METAHEURISTIC_SETTINGS if getattr(args, name, None) is not None}


def _parse_triple(text: str | None, option: str, what: str, positive: bool = False):
    """Three comma-separated numbers (positive ones if asked), or None for no text."""
    if text is None:
        return None
    try:
        values = tuple(float(part) for part in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 3 or (positive and not all(math.isfinite(v) and v > 0 for v in values)):
        raise UavplanError(f"{option} needs {what}, got {text!r}")
    return values


def _load_field(args) -> tuple:
    """The instance named by the arguments, and the name of the preset its limits come from."""
    from .instance import infer_preset_name, load_instance, parse_limits, preset

    limits = None
    preset_name = None
    if args.limits:
        limits = parse_limits(args.limits)
        preset_name = "custom"
    elif args.preset:
        limits = preset(args.preset)
        preset_name = args.preset
    if args.file:
        if preset_name is None:
            preset_name = infer_preset_name(args.file) or "gmcm2019-1"
            limits = preset(preset_name)
        instance = load_instance(args.file, limits)
    else:
        from .generate import default_instance

        instance = default_instance()
        if limits is not None:
            instance = instance.with_options(limits=limits)
        else:
            preset_name = "gmcm2019-1"
    if not math.isfinite(args.turn_radius) or args.turn_radius < 0:
        raise UavplanError(f"--turn-radius must be a non-negative number of metres, got {args.turn_radius}")
    instance = instance.with_options(
        turn_radius=args.turn_radius,
        initial_heading=_parse_triple(args.initial_heading, "--initial-heading", "three numbers X,Y,Z"),
        approximate_turns=bool(args.approximate_turns),
        p_success=args.p_success,
        fail_residual=args.fail_residual,
    )
    return instance, preset_name


def _check_output_paths(args) -> None:
    for option in ("json", "xlsx"):
        path = getattr(args, option, None)
        if path and path != "-":
            parent = Path(path).resolve().parent
            if not parent.is_dir():
                raise UavplanError(f"--{option}: folder {parent} does not exist")
    if getattr(args, "xlsx", None) == "-":
        raise UavplanError("--xlsx needs a file path")


def _write_outputs(args, instance, data, routes) -> None:
    from .output import dumps, write_json, write_route_workbook

    if args.json and args.json != "-":
        write_json(args.json, data)
    if args.xlsx and routes:
        write_route_workbook(args.xlsx, instance, routes)
    if args.json == "-":
        sys.stdout.write(dumps(data) + "\n")


def _workbook_routes(result) -> list[tuple[str, Sequence[int]]]:
    if not result.feasible:
        return []
    if result.front:
        return [(f"front {k} ({entry.corrections} corr)", entry.route) for k, entry in enumerate(result.front, 1)]
    return [(f"{result.algorithm} {result.objective}", result.route)]


# -- commands --------------------------------------------------------------------------------------

def _command_solve(args) -> int:
    from .output import print_result, result_to_dict
    from .solvers import make_config, solve

    _check_output_paths(args)
    instance, preset_name = _load_field(args)
    options = _metaheuristic_settings(args)
    from .progress import generation_progress

    config = make_config(args.algorithm, objective=args.objective, **options)
    quiet = args.json == "-"
    with generation_progress(not quiet and args.algorithm != "exact", f"{args.algorithm} seed {args.seed}") as bar:
        result = solve(args.algorithm, instance, config, seed=None if args.algorithm == "exact" else args.seed,
                       progress=bar)
    data = result_to_dict(instance, result, preset_name)
    _write_outputs(args, instance, data, _workbook_routes(result))
    if not quiet:
        print_result(instance, result, preset_name)
    return 0


def _command_evaluate(args) -> int:
    from .output import evaluation_to_dict, print_evaluation
    from .route import evaluate_route, parse_route

    _check_output_paths(args)
    route = parse_route(args.route)
    instance, preset_name = _load_field(args)
    evaluation = evaluate_route(instance, route)
    data = evaluation_to_dict(instance, evaluation, preset_name)
    _write_outputs(args, instance, data, [("evaluated route", evaluation.route)])
    if args.json != "-":
        print_evaluation(instance, evaluation, preset_name)
    return 0


def build_parser() -> argparse.ArgumentParser:
    from .solvers import ALGORITHMS
    from .config import OBJECTIVES

    parser = argparse.ArgumentParser(prog="uavplan", description=_DESCRIPTION,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    from . import __version__

    parser.add_argument("--version", action="version", version=f"uavplan {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    commands.required = True

    solve = commands.add_parser(
        "solve", help="plan a route (exact by default)",
        description="Plan a route through a field: exact label setting (proven optimal) or GAVNS / GA. "
                    "Prints the limits used, the route, its length, corrections, optimality, the time and the "
                    "per-point error table.",
        epilog="examples:\n"
               "  uavplan solve                                   # the embedded default field\n"
               "  uavplan solve ../shared/data/gmcm2019-f-dataset1.csv --objective pareto\n"
               "  uavplan solve data2.xlsx --preset gmcm2019-2 --turn-radius 200 --json -\n"
               "  uavplan solve data1.csv --algorithm gavns --seed 3",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    _field_options(solve)
    solve.add_argument("--objective", choices=OBJECTIVES, default="length",
                       help="length (default), corrections (fewest, then shortest), pareto (both), robust "
                            "(success probability 1), robust-corrections, reliability (probability/length front)")
    solve.add_argument("--algorithm", choices=ALGORITHMS, default="exact",
                       help="exact (default), gavns, ga, or gavns+ (the improved variant)")
    _metaheuristic_options(solve)
    _output_options(solve)
    solve.set_defaults(handler=_command_solve)

    evaluate = commands.add_parser(
        "evaluate", help="evaluate a given route",
        description="Evaluate a route: each point's errors before and after correction, the length, and the "
                    "first violated check if it is infeasible.",
        epilog="example:\n  uavplan evaluate ../shared/data/gmcm2019-f-dataset1.csv "
               "--route 0,503,69,506,28,183,194,450,594,397,612",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    _field_options(evaluate, file_required=True)
    evaluate.add_argument("--route", required=True, metavar="IDS", help="point ids from A to B, comma separated")
    _output_options(evaluate)
    evaluate.set_defaults(handler=_command_evaluate)

    _add_more_commands(commands)
    return parser


def _command_compare(args) -> int:
    from rich.console import Console
    from rich.table import Table

    from .experiments.compare import SUMMARY_HEADERS, compare, summary_rows, write_comparison
    from .progress import run_progress
    from .report import format_number

    if args.seeds < 1:
        raise UavplanError(f"--seeds must be at least 1, got {args.seeds}")
    instance, preset_name = _load_field(args)
    options = _metaheuristic_settings(args)
    algorithms = [a.strip() for a in args.algorithms.split(",") if a.strip()]
    from .solvers import ALGORITHMS, make_config

    for algorithm in algorithms:
        if algorithm not in ALGORITHMS or algorithm == "exact":
            raise UavplanError(f"--algorithms: unknown metaheuristic {algorithm!r} (known: ga, gavns, gavns+)")
        make_config(algorithm, **options)  # settings checked before any run starts
    out = Path(args.out or f"compare-{instance.name}")
    seeds = list(range(args.seed, args.seed + args.seeds))
    total = len(seeds) * len(algorithms)
    with run_progress(True, f"compare on {instance.name}", total) as bar:
        comparison = compare(instance, seeds, algorithms, options, workers=args.workers,
                             on_done=lambda key, result, error: bar.advance(failed=error is not None))
    written = write_comparison(comparison, out)
    console = Console(width=max(Console().width, 132) if not Console().is_terminal else None)
    console.print(f"[bold]{instance.describe()}[/bold]")
    console.print(f"limits ({preset_name}): {instance.limits.describe()}; seeds {seeds[0]}..{seeds[-1]}")
    if comparison.optimum.feasible:
        console.print(f"exact optimum: {comparison.optimum.length:,.2f} m ({comparison.optimum.corrections} corrections)")
    table = Table(title="paper's comparison (section 4)", title_justify="left")
    for header in SUMMARY_HEADERS:
        table.add_column(header, justify="right")
    for row in summary_rows(comparison):
        table.add_row(*[format_number(cell, 3 if "%" in header else 2) for cell, header in zip(row, SUMMARY_HEADERS)])
    console.print(table)
    for algorithm, errors in comparison.errors.items():
        if errors:
            console.print(f"[red]{algorithm}: {len(errors)} run(s) failed[/red]; first error:\n{errors[0]}")
    console.print("wrote " + ", ".join(str(path) for path in written))
    return 1 if any(comparison.errors.values()) else 0


def _command_campaign_run(args) -> int:
    from rich.console import Console

    from .experiments.campaign import campaign_from_flags, load_campaign
    from .experiments.run import run_campaign
    from .progress import run_progress

    if args.campaign:
        if args.instance or args.algorithm:
            raise UavplanError("give a CAMPAIGN.toml or --instance/--algorithm flags, not both")
        spec = load_campaign(args.campaign)
    else:
        if not args.instance or not args.algorithm:
            raise UavplanError("give a CAMPAIGN.toml, or at least one --instance FILE[:PRESET] and one --algorithm NAME")
        settings = _metaheuristic_settings(args)
        spec = campaign_from_flags(args.name, args.instance, args.algorithm, args.seeds, args.root_seed,
                                   args.turn_radius, settings)
    if args.workers is not None and args.workers < 1:
        raise UavplanError(f"--workers must be at least 1, got {args.workers}")
    console = Console(stderr=True)
    state = {}

    def started(total: int, done: int) -> None:
        state["bar"] = bar_context = run_progress(True, f"campaign {spec.name}", total, done)
        state["bar_object"] = bar_context.__enter__()
        console.print(f"campaign {spec.name}: {total} runs, {done} already finished in {args.out}, "
                      f"{total - done} to run on " + (f"Dask at {args.dask}" if args.dask else
                                                       f"{args.workers or 'all'} local worker(s)"))

    def finished(failed: bool) -> None:
        state["bar_object"].advance(failed=failed)

    try:
        outcome = run_campaign(spec, args.out, workers=args.workers, dask=args.dask, on_start=started,
                               on_done=finished)
    finally:
        if "bar" in state:
            state["bar"].__exit__(None, None, None)
    console.print(f"{outcome.done} run(s) done, {outcome.failed} failed, {outcome.skipped} skipped (finished before); "
                  f"results in {outcome.folder / 'results.sqlite'}")
    if outcome.first_error:
        console.print(f"[red]first failure:[/red]\n{outcome.first_error}")
        return 1
    return 0


def _command_campaign_report(args) -> int:
    from .report import write_campaign_report

    written = write_campaign_report(args.folder, args.campaign)
    print(f"wrote {written[0]} and {written[1]} ({len(written) - 2} figures in {Path(args.folder) / 'figures'})")
    return 0


def _command_plot_route(args) -> int:
    from .io import atomic_write_text
    from .plots import route_figure_plotly, route_plot_3d, save_figure
    from .route import evaluate_route, parse_route

    route = parse_route(args.route)
    instance, _ = _load_field(args)
    evaluation = evaluate_route(instance, route, probability=False)  # checks the route first
    out = args.out or "route.png"
    for path in (out, args.html):
        if path and not Path(path).resolve().parent.is_dir():
            raise UavplanError(f"folder {Path(path).resolve().parent} does not exist")
    title = (f"{instance.name}: {evaluation.length:,.2f} m, {evaluation.corrections} corrections" +
             ("" if evaluation.feasible else f" (infeasible: {evaluation.violation})"))
    save_figure(route_plot_3d(instance, route, title=title), out)
    print(f"wrote {out}")
    if args.html:
        atomic_write_text(args.html, route_figure_plotly(instance, route, title=title).to_html(include_plotlyjs=True))
        print(f"wrote {args.html}")
    return 0


def _command_generate(args) -> int:
    from .generate import generate_field
    from .instance import preset, write_csv

    out = Path(args.out)
    if out.suffix.lower() != ".csv":
        raise UavplanError(f"--out must be a .csv file, got {args.out}")
    if not out.resolve().parent.is_dir():
        raise UavplanError(f"--out: folder {out.resolve().parent} does not exist")
    box = _parse_triple(args.box, "--box", "three positive lengths in metres LENGTH,WIDTH,HEIGHT", positive=True)
    field = generate_field(args.points, args.seed, box=box, unreliable_share=args.unreliable_share,
                           limits=preset(args.preset), layout=args.layout, v_share=args.v_share)
    write_csv(field.instance, out)
    instance = field.instance
    length = instance.coordinates[:, 0].max()
    print(f"wrote {out}: {instance.n} points ({args.layout}, {length / 1000:,.0f} km long), seed {args.seed}, "
          f"feasible under {args.preset} (draw {field.attempts})")
    return 0


def _command_bench(args) -> int:
    import subprocess

    root = Path.cwd()
    if not (root / "benchmarks" / "__main__.py").is_file():
        raise UavplanError("uavplan bench runs the benchmarks of a uavplan checkout: run it from the repository root "
                           "(where benchmarks/ is), or use python -m benchmarks there")
    return subprocess.call([sys.executable, "-m", "benchmarks", *args.suites, "--out", args.out], cwd=root)


def _add_more_commands(commands) -> None:
    """Commands of the experiment, scale and plotting layers."""
    bench = commands.add_parser(
        "bench", help="run the benchmarks (from a checkout)",
        description="Run uavplan's benchmarks (python -m benchmarks): core exact-solver speed, GA/GAVNS quality "
                    "over 30 seeds, scale from 1k to 100k points, unreliable-point planning. They report times "
                    "and ratios into CSV/JSON (and a log-log plot for scale); they assert nothing.")
    bench.add_argument("suites", nargs="*", metavar="SUITE", help="core, ga, scale, unreliable (default: all)")
    bench.add_argument("--out", default="bench-results", help="folder for the results (default bench-results)")
    bench.set_defaults(handler=_command_bench)
    generate = commands.add_parser(
        "generate", help="write a generated competition-like field",
        description="Write a competition-like field: A and B at the ends of a box (dense family: the competition's "
                    "100 x 100 x 10 km box by default) or of a corridor as long as the point count needs at the "
                    "competition's density (long family); about half V points, a share unreliable. Fields are "
                    "re-drawn until a feasible straight route exists, so a seed always gives the same field.",
        epilog="examples:\n  uavplan generate --points 10000 --seed 1 --out dense-10k.csv\n"
               "  uavplan generate --points 100000 --seed 1 --layout corridor --out long-100k.csv",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    generate.add_argument("--points", type=int, required=True, help="number of points, A and B included")
    generate.add_argument("--seed", type=int, required=True, help="seed of the field")
    generate.add_argument("--box", metavar="L,W,H", help="box in metres (default 100000,100000,10000; corridor: the "
                                                        "length from the density)")
    generate.add_argument("--layout", choices=("box", "corridor"), default="box", help="dense box (default) or long corridor")
    generate.add_argument("--unreliable-share", type=float, default=0.24, help="share of unreliable points (default 0.24)")
    generate.add_argument("--v-share", type=float, default=0.5, help="share of V points (default 0.5)")
    generate.add_argument("--preset", default="gmcm2019-1", help="limits the field must be feasible under")
    generate.add_argument("--out", required=True, metavar="FILE.csv", help="output CSV")
    generate.set_defaults(handler=_command_generate)
    compare = commands.add_parser(
        "compare", help="GA vs GAVNS on the same seeds (the paper's experiment)",
        description="Run GA and GAVNS (or other metaheuristics) side by side on the same seeds and print the "
                    "paper's comparison: best / mean / worst length, gap to the exact optimum, time and the "
                    "generation the best was found. Saves Figure 6 (population mean length per generation) and "
                    "Figure 7 (best length per generation) as PNG with the mean and spread over seeds, and the best "
                    "routes' tables in the shape of the paper's Tables 2 and 3.",
        epilog="example:\n  uavplan compare ../shared/data/gmcm2019-f-dataset1.csv --seeds 30 --out compare-ds1",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    _field_options(compare)
    compare.add_argument("--seeds", type=int, default=10, help="number of seeds, from --seed upwards (default 10)")
    compare.add_argument("--algorithms", default="ga,gavns", help="comma-separated: ga, gavns, gavns+ (default ga,gavns)")
    compare.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    compare.add_argument("--out", metavar="DIR", help="output folder (default compare-<instance>)")
    _metaheuristic_options(compare)
    compare.set_defaults(handler=_command_compare)

    campaign = commands.add_parser("campaign", help="run and report campaigns of many runs",
                                   description="Campaigns: algorithms x instances x seeds into an SQLite store, "
                                               "resumable, on local processes or a Dask cluster.")
    campaign_commands = campaign.add_subparsers(dest="campaign_command", metavar="SUBCOMMAND")
    campaign_commands.required = True
    run = campaign_commands.add_parser(
        "run", help="run a campaign (skips runs already finished in DIR)",
        description="Run every (instance, algorithm, seed) of a campaign not yet stored in DIR/results.sqlite. "
                    "Each run is stored as it finishes, so an interrupted campaign resumes where it stopped. "
                    "Seeds are SeedSequence(root_seed).spawn(seeds): results do not depend on workers or order.",
        epilog="examples:\n  uavplan campaign run examples/paper-dataset1.toml --out runs/paper\n"
               "  uavplan campaign run --instance ../shared/data/gmcm2019-f-dataset2.csv --algorithm ga "
               "--algorithm gavns --seeds 10 --out runs/ds2\n"
               "  uavplan campaign run examples/paper-dataset1.toml --out runs/paper --dask tcp://scheduler:8786",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    run.add_argument("campaign", nargs="?", metavar="CAMPAIGN.toml", help="campaign file (see examples/)")
    run.add_argument("--out", required=True, metavar="DIR", help="campaign folder (results.sqlite, report)")
    run.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    run.add_argument("--dask", metavar="ADDRESS",
                     help="run on the Dask scheduler at ADDRESS (or 'local' for a LocalCluster); needs uavplan[dask]")
    flags = run.add_argument_group("a campaign from flags (instead of a file)")
    flags.add_argument("--instance", action="append", metavar="FILE[:PRESET]", help="instance (repeatable)")
    flags.add_argument("--algorithm", action="append", metavar="NAME", help="ga, gavns, gavns+ or exact (repeatable)")
    flags.add_argument("--seeds", type=int, default=10, help="seeds per instance and algorithm (default 10)")
    flags.add_argument("--root-seed", type=int, default=2019, help="root of the seed sequence (default 2019)")
    flags.add_argument("--name", default="campaign", help="campaign name (default campaign)")
    flags.add_argument("--turn-radius", type=float, default=0.0, help="turning radius of every instance (m)")
    flags.add_argument("--generations", type=int, help="generations of every metaheuristic")
    flags.add_argument("--population", type=int, help="population of every metaheuristic")
    flags.add_argument("--pool-size", type=int, help="mating pool of every metaheuristic")
    run.set_defaults(handler=_command_campaign_run)
    report = campaign_commands.add_parser(
        "report", help="write the HTML report and Markdown summary of a campaign folder",
        description="Write DIR/report.html (self-contained, works offline) and DIR/report.md: per instance and "
                    "algorithm best / mean / worst / standard deviation of length, gap to the exact optimum, mean "
                    "time, success rate; Wilcoxon signed-rank tests between algorithms on paired seeds; convergence "
                    "and box plots; the best route in 3-D (PNG and interactive).")
    report.add_argument("folder", metavar="DIR", help="campaign folder given to campaign run --out")
    report.add_argument("--campaign", help="report this campaign only (a folder may hold several)")
    report.set_defaults(handler=_command_campaign_report)

    plot = commands.add_parser("plot", help="figures", description="Figures of routes.")
    plot_commands = plot.add_subparsers(dest="plot_command", metavar="SUBCOMMAND")
    plot_commands.required = True
    route = plot_commands.add_parser(
        "route", help="draw one route in 3-D",
        description="Draw a route in 3-D: start and end, V and H points in two colours, straight pieces and turning "
                    "arcs in two colours, and the A-B line.",
        epilog="example:\n  uavplan plot route ../shared/data/gmcm2019-f-dataset1.csv --turn-radius 200 "
               "--route 0,503,200,80,237,170,278,369,214,397,612 --out route.png --html route.html",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    _field_options(route, file_required=True)
    route.add_argument("--route", required=True, metavar="IDS", help="point ids from A to B, comma separated")
    route.add_argument("--out", metavar="PNG", help="PNG file (default route.png)")
    route.add_argument("--html", metavar="HTML", help="also write an interactive view (plotly, works offline)")
    route.set_defaults(handler=_command_plot_route)


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args) or 0)
    except UavplanError as error:
        print(f"uavplan: error: {error}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    except KeyboardInterrupt:
        print("uavplan: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
