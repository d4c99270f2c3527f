"""``uavplan compare`` and ``uavplan campaign run|report|export|init``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

from ..errors import UavplanError
from ..seeds import ROOT_SEED

from .common import (add_command, add_command_group, algorithm_list, check_fits, count_number, deprecated, field_options,
                     load_field, metaheuristic_options, metaheuristic_settings, seed_number, wrote)

__all__ = ["add_commands"]


def _algorithms(args, default: Sequence[str] = ()) -> list[str]:
    names = algorithm_list(args.algorithm)
    if getattr(args, "algorithms", None) is not None:
        deprecated(args, "--algorithms", "--algorithm (repeatable, or comma-separated: --algorithm ga,gavns)")
        names += [name for name in algorithm_list([args.algorithms], "--algorithms") if name not in names]
    return names or list(default)


def _command_compare(args) -> int:
    from ..config import MAX_SEEDS, check_count
    from ..experiments.campaign import seed_values
    from ..experiments.compare import (CONSOLE_HEADERS, PAPER_HEADERS, PAPER_NOTE, SUMMARY_HEADERS, claim_checks,
                                       compare, paper_rows, summary_rows, write_comparison)
    from ..experiments.tables import format_number
    from ..output import make_console, print_table
    from ..progress import run_progress
    from ..solvers import make_config, solver

    check_count(args.seeds, "--seeds", 1, MAX_SEEDS)
    if args.workers is not None:
        check_count(args.workers, "--workers", 1, 1024)
    out = Path(args.out) if args.out else None
    _check_folder(out, "--out")
    options = metaheuristic_settings(args)
    algorithms = _algorithms(args, ("ga", "gavns"))
    from ..experiments.compare import settings_per_algorithm

    for algorithm in algorithms:
        if solver(algorithm).exact:
            raise UavplanError(f"--algorithm: {algorithm} is not a metaheuristic (compare runs ga, gavns, gavns+ "
                               f"and plug-ins)")
    configs = [make_config(algorithm, **settings)  # settings checked before anything is loaded or run
               for algorithm, settings in settings_per_algorithm(algorithms, options).items()]
    instance, preset_name = load_field(args)
    for config in configs:
        check_fits(config, instance)
    out = out or Path(f"compare-{instance.name}")
    _check_folder(out, "--out")
    seeds = seed_values(args.seed, args.seeds)
    total = len(seeds) * len(algorithms)
    with run_progress(not args.quiet, f"compare on {instance.name}", total) as bar:
        comparison = compare(instance, seeds, algorithms, options, workers=args.workers,
                             on_done=lambda key, result, error: bar.advance(failed=error is not None))
    if not any(result is not None for results in comparison.runs.values() for result in results):
        first = next(error for errors in comparison.errors.values() for error in errors)
        print(f"uavplan: error: every run failed, nothing written to {out}; the first failure: "
              f"{first.strip().splitlines()[-1]}", file=sys.stderr)
        return 1
    written = write_comparison(comparison, out)
    if not args.quiet:
        console = make_console()
        console.print(f"[bold]{instance.describe()}[/bold]")
        console.print(f"limits ({preset_name}): {instance.limits.describe()}; {len(seeds)} seeds from root seed "
                      f"{args.seed} (SeedSequence, as campaigns)")
        if comparison.optimum.feasible:
            console.print(f"exact optimum: {comparison.optimum.length:,.2f} m "
                          f"({comparison.optimum.corrections} corrections)")
        rows = [[format_number(cell, 3 if "%" in header else 2) for cell, header in zip(row, SUMMARY_HEADERS)]
                for row in summary_rows(comparison)]
        paper = paper_rows(comparison)
        print_table(console, SUMMARY_HEADERS, rows, "the paper's comparison (section 4)" if paper
                    else f"comparison on {instance.name}", ["left"] + ["right"] * (len(SUMMARY_HEADERS) - 1),
                    CONSOLE_HEADERS)
        if paper:
            cells = [[format_number(cell) if isinstance(cell, float) else str(cell) for cell in row] for row in paper]
            print_table(console, PAPER_HEADERS, cells, "the paper's numbers beside ours (dataset 1, section 4)",
                        ["left"] + ["right"] * 4 + ["left", "right", "right"])
            console.print(PAPER_NOTE, markup=False)
        for algorithm, errors in comparison.errors.items():
            if errors:
                console.print(f"[red]{algorithm}: {len(errors)} run(s) failed[/red]; first error:")
                console.print(errors[0], markup=False)
    for algorithm, seed, what in claim_checks(comparison):  # a claim that did not hold, whatever -q says
        print(f"uavplan: warning: {algorithm} seed {seed}: checked by uavplan: {what}", file=sys.stderr)
    wrote(args, *written)
    return 1 if any(comparison.errors.values()) else 0


def _check_folder(folder: Path | None, what: str) -> None:
    """An output folder: a writable folder, or a new one (made with its parents) under one."""
    import os

    if folder is None:
        return
    if folder.exists() and not folder.is_dir():
        raise UavplanError(f"{what}: {folder} is a file, not a folder")
    existing = folder.resolve()
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise UavplanError(f"{what}: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise UavplanError(f"{what}: folder {existing} is not writable")


def _campaign_spec(args):
    """The campaign to run: the file's, with the flags given beside it in place of its values;
    or one made from flags."""
    from ..experiments.campaign import campaign_from_flags, load_campaign

    if args.root_seed is not None:
        deprecated(args, "--root-seed", "--seed")
    root_seed = args.seed if args.seed is not None else args.root_seed
    settings = metaheuristic_settings(args)
    if args.campaign:
        if args.instance or args.algorithm:
            raise UavplanError("give a CAMPAIGN.toml or --instance/--algorithm flags, not both (the file lists its "
                               "instances and algorithms)")
        spec = load_campaign(args.campaign)
        return spec.with_overrides(seeds=args.seeds, root_seed=root_seed, name=args.name,
                                   turn_radius=args.turn_radius, settings=settings, max_climb=args.max_climb,
                                   max_descent=args.max_descent)
    if not args.instance or not args.algorithm:
        raise UavplanError("give a CAMPAIGN.toml, or at least one --instance FILE[:PRESET] and one --algorithm NAME")
    return campaign_from_flags(args.name or "campaign", args.instance, algorithm_list(args.algorithm),
                               10 if args.seeds is None else args.seeds, ROOT_SEED if root_seed is None else root_seed,
                               args.turn_radius or 0.0, settings, args.max_climb, args.max_descent)


def _override_text(spec) -> str:
    parts = []
    for key, value in spec.overrides:
        if key == "settings":  # each setting with the algorithms that take it
            taken_by = value.get("taken_by") or {}
            parts += [f"{name.replace('_', '-')} {setting} ({', '.join(taken_by.get(name, value['applies_to']))})"
                      for name, setting in value.items() if name not in ("applies_to", "taken_by")]
        else:
            parts.append(f"{key.replace('_', '-')} {value}")
    return "; from the command line: " + ", ".join(parts) if parts else ""


def _command_campaign_run(args) -> int:
    from ..config import check_count
    from ..experiments.run import run_campaign
    from ..output import make_console
    from ..progress import run_progress

    spec = _campaign_spec(args)
    if args.workers is not None:
        check_count(args.workers, "--workers", 1, 1024)
    out = Path(args.out) if args.out else Path("runs") / spec.name
    _check_folder(out, "--out")
    console = make_console(stderr=True)
    state = {}

    def started(total: int, done: int) -> None:
        if not args.quiet:  # before the bar, so that the bar does not draw over it
            named = "campaign" if spec.name == "campaign" else f"campaign {spec.name}"  # not "campaign campaign"
            console.print(f"{named}: {total} runs, {done} already finished in {out}, "
                          f"{total - done} to run on " + (f"Dask at {args.dask}" if args.dask else
                                                           f"{args.workers or 'all'} local worker(s)")
                          + _override_text(spec), markup=False)
        state["bar"] = bar_context = run_progress(not args.quiet, f"campaign {spec.name}", total, done)
        state["bar_object"] = bar_context.__enter__()

    def finished(failed: bool) -> None:
        state["bar_object"].advance(failed=failed)

    try:
        outcome = run_campaign(spec, out, workers=args.workers, dask=args.dask, on_start=started,
                               on_done=finished)
    finally:
        if "bar" in state:
            state["bar"].__exit__(None, None, None)
    elsewhere = f", {outcome.elsewhere} left to another runner on this folder" if outcome.elsewhere else ""
    if not args.quiet:
        console.print(f"{outcome.done} run(s) done, {outcome.failed} failed, {outcome.skipped} skipped (finished "
                      f"before){elsewhere}; results in {outcome.folder / 'results.sqlite'}", markup=False)
    if outcome.first_error:
        print(f"uavplan: error: {outcome.failed} run(s) failed; the first failure:\n{outcome.first_error}",
              file=sys.stderr)
        return 1
    return 0


def _command_campaign_init(args) -> int:
    from ..experiments.campaign import packaged_campaigns
    from ..formats.safe_write import check_output, write_bytes

    templates = packaged_campaigns()
    if args.template not in templates:
        raise UavplanError(f"unknown example campaign {args.template!r} (known: {', '.join(templates)})")
    out = Path(args.out or f"{args.template}.toml")
    check_output(out, "--out")
    if out.exists() and not args.force:
        raise UavplanError(f"{out} exists; give another --out or --force to replace it")
    text = templates[args.template].read_text(encoding="utf-8")
    if args.out:  # the campaign is named after its file, as the store and report will show it
        import re

        text = re.sub(r'^name = "[^"]*"', f'name = "{out.stem}"', text, count=1, flags=re.MULTILINE)
    write_bytes(out, text.encode("utf-8"), what=str(out))
    wrote(args, out, what=f"run it: uavplan campaign run {out}")
    return 0


def _command_campaign_report(args) -> int:
    from ..experiments.report import write_campaign_report

    written = write_campaign_report(args.folder, args.campaign)
    wrote(args, written[0], written[1], what=f"{len(written) - 2} figures in {Path(args.folder) / 'figures'}")
    return 0


def _command_campaign_export(args) -> int:
    from ..experiments.export import export_runs

    if args.format == "ioh":
        from ..experiments.ioh import write_ioh

        if args.traces or args.all:
            raise UavplanError("--format ioh writes the runs' traces of the campaign as last run: drop --traces "
                               "and --all")
        out = Path(args.out) if args.out else Path(args.folder) / "ioh"
        count = write_ioh(args.folder, out, args.campaign)
        wrote(args, out, what=f"{count} runs in IOHprofiler's format (iohinspector, IOHanalyzer)")
        return 0
    out = Path(args.out) if args.out else Path(args.folder) / ("traces.csv" if args.traces else "runs.csv")
    count = export_runs(args.folder, out, args.format, args.campaign, args.all, traces=args.traces)
    wrote(args, out, what=f"{count} {'generations of the runs' if args.traces else 'runs'}")
    return 0


def _campaign_folder(parser, campaign_help: str) -> None:
    """DIR, a campaign folder, and --campaign NAME, one campaign of it."""
    parser.add_argument("folder", metavar="DIR", help="campaign folder given to campaign run --out")
    parser.add_argument("--campaign", metavar="NAME", help=campaign_help)


def add_commands(commands) -> None:
    from ..solvers.registry import algorithm_help

    compare = add_command(
        commands, "compare", "GA vs GAVNS on the same seeds (the paper's experiment)",
        "Run GA and GAVNS (or other metaheuristics) side by side on the same seeds and print the paper's "
        "comparison: best / mean / worst length, gap to the exact optimum, time and the generation the best was "
        "found. Saves Figure 6 (population mean length per generation) and Figure 7 (best length per generation) "
        "as PNG with the mean and spread over seeds, and the best routes' tables in the shape of the paper's "
        "Tables 2 and 3. Run k's seed is SeedSequence(--seed).spawn(--seeds)[k], as in a campaign with that root "
        "seed.",
        ["uavplan compare gmcm2019-1 --seeds 30 --out compare-ds1",
         "uavplan compare gmcm2019-2 --algorithm ga,gavns,gavns+ --seeds 10 --generations 200"], _command_compare)
    field_options(compare)
    runs = compare.add_argument_group("runs")
    runs.add_argument("--algorithm", action="append", metavar="NAME",
                      help=f"repeatable or comma-separated (default ga,gavns): "
                           f"{algorithm_help(('ga', 'gavns', 'gavns+'))}")
    runs.add_argument("--algorithms", metavar="NAMES", help=argparse.SUPPRESS)  # deprecated spelling
    runs.add_argument("--seeds", metavar="N", type=count_number, default=10, help="number of seeds (default 10)")
    runs.add_argument("--workers", metavar="N", type=int, help="local worker processes (default: one per core)")
    runs.add_argument("--out", metavar="DIR", help="output folder (default compare-INSTANCE)")
    metaheuristic_options(compare, seed_help="root of the seed sequence (default 2019, as campaigns; before uavplan "
                                             "0.3 it was 0)", seed_default=ROOT_SEED)

    campaign_commands = add_command_group(
        commands, "campaign", "run, report and export campaigns of many runs",
        "Campaigns: algorithms x instances x seeds into an SQLite store, resumable, on local processes or a Dask "
        "cluster.", ["uavplan campaign init --out my-campaign.toml",
                     "uavplan campaign run paper-dataset1 --out runs/paper", "uavplan campaign report runs/paper",
                     "uavplan campaign export runs/paper --out runs.csv"])
    run = add_command(
        campaign_commands, "run", "run a campaign (skips runs already finished in DIR)",
        "Run every (instance, algorithm, seed) of a campaign not yet stored in DIR/results.sqlite. Each run is "
        "stored as it finishes, so an interrupted campaign resumes where it stopped. Seeds are "
        "SeedSequence(root seed).spawn(seeds): results do not depend on workers or order.\n\n"
        "Flags given beside a campaign file take the place of its values (seeds, seed, name, turn radius; the "
        "GA/GAVNS settings for its metaheuristics only); the start message lists them and the store records them.",
        ["uavplan campaign run paper-dataset1 --out runs/paper",
         "uavplan campaign run paper-dataset1 --seeds 3 --generations 100 --out runs/quick",
         "uavplan campaign run --instance gmcm2019-2 --algorithm ga,gavns --seeds 10 --out runs/ds2",
         "uavplan campaign run my-campaign.toml --out runs/mine --dask tcp://scheduler:8786"],
        _command_campaign_run)
    run.add_argument("campaign", nargs="?", metavar="CAMPAIGN",
                     help="campaign file, or a packaged example: paper-dataset1, improvements, example")
    run.add_argument("--out", metavar="DIR", help="campaign folder (results.sqlite, report; default runs/NAME)")
    run.add_argument("--workers", metavar="N", type=int, help="local worker processes (default: one per core)")
    run.add_argument("--dask", metavar="ADDRESS",
                     help="run on the Dask scheduler at ADDRESS (or 'local' for a LocalCluster); needs uavplan[dask]")
    flags = run.add_argument_group("a campaign from flags, or values in place of the file's")
    flags.add_argument("--instance", action="append", metavar="FILE[:PRESET]",
                       help="instance (repeatable; not with a campaign file)")
    flags.add_argument("--algorithm", action="append", metavar="NAME",
                       help=f"repeatable or comma-separated (not with a campaign file): "
                            f"{algorithm_help(('ga', 'gavns', 'gavns+', 'exact'))}")
    flags.add_argument("--seeds", metavar="N", type=count_number, help="seeds per instance and algorithm (default 10)")
    flags.add_argument("--root-seed", type=seed_number, help=argparse.SUPPRESS)  # deprecated: --seed
    flags.add_argument("--name", metavar="NAME", help="campaign name (default: the file's, or campaign)")
    flags.add_argument("--turn-radius", metavar="R", type=float, help="turning radius of every instance (m)")
    flags.add_argument("--max-climb", metavar="DEG", type=float,
                       help="climb limit of every instance, a flight-path angle in degrees (docs/model.md)")
    flags.add_argument("--max-descent", metavar="DEG", type=float, help="descent limit of every instance (degrees)")
    metaheuristic_options(run, seed_help="root of the seed sequence (default: the file's, or 2019)", seed_default=None)
    init = add_command(
        campaign_commands, "init", "write an example campaign file to start from",
        "Write a commented campaign file: 'example' (every option explained), 'paper-dataset1' (the paper's GA vs "
        "GAVNS experiment) or 'improvements' (GAVNS vs gavns+ on both datasets). Those names also work directly: "
        "uavplan campaign run paper-dataset1 --out runs/paper.",
        ["uavplan campaign init --out my-campaign.toml", "uavplan campaign init paper-dataset1"],
        _command_campaign_init)
    init.add_argument("template", nargs="?", default="example", metavar="NAME",
                      help="example (default), paper-dataset1 or improvements")
    init.add_argument("--out", metavar="FILE", help="the file to write (default NAME.toml)")
    init.add_argument("--force", action="store_true", help="replace --out if it exists")
    # A command's arguments, then the next command: the shape of every parser declaration here
    # and in research.py (uavplan verify, then uavplan library); tables of flags, no logic to share.
    report = add_command(
        campaign_commands, "report", "write the HTML report and Markdown summary of a campaign folder",
        "Write DIR/report.html (self-contained, works offline) and DIR/report.md: per instance and algorithm best / "
        "mean / worst / standard deviation of length, gap to the exact optimum, mean time, success rate; Wilcoxon "
        "signed-rank tests between algorithms on paired seeds; convergence and box plots; the best route in 3-D "
        "(PNG and interactive).", ["uavplan campaign report runs/paper"], _command_campaign_report)
    _campaign_folder(report, "report this campaign only (a folder may hold several)")
    export = add_command(
        campaign_commands, "export", "write a campaign's runs as CSV or Parquet (one row per run)",
        "Write the runs of a campaign folder as a table for pandas, R or a spreadsheet: one row per run with its "
        "campaign, instance (label and digest), algorithm (label, name, settings), seed, status, length, "
        "corrections, time, evaluations, route, the instance's exact optimum and the gap to it. By default the runs "
        "the report counts (each campaign as last run); --all adds the older rows the store keeps. Columns: see "
        "docs/json.md.",
        ["uavplan campaign export runs/paper --out runs.csv",
         "uavplan campaign export runs/paper --out runs.parquet    # needs pyarrow (pip install 'uavplan[parquet]')",
         "uavplan campaign export runs/paper --traces --out traces.csv   # best so far per generation, every run",
         "uavplan campaign export runs/paper --format ioh --out ioh-data   # for iohinspector or IOHanalyzer",
         "python -c \"import pandas; print(pandas.read_csv('runs.csv').groupby('algorithm').length_m.mean())\""],
        _command_campaign_export)
    _campaign_folder(export, "this campaign only")
    export.add_argument("--out", metavar="FILE", help="runs.csv or runs.parquet (default DIR/runs.csv)")
    export.add_argument("--format", choices=("csv", "parquet", "ioh"),
                        help="default: by the extension of --out, else csv; ioh: the runs' traces in IOHprofiler's "
                             "format, a folder (default DIR/ioh) that iohinspector and IOHanalyzer read")
    export.add_argument("--all", action="store_true", help="every stored run, also those of older specs")
    export.add_argument("--traces", action="store_true",
                        help="the runs' anytime data: one row per generation (best so far, population mean, "
                             "evaluations, seconds); default file DIR/traces.csv")
