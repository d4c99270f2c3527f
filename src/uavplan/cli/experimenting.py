"""``uavplan compare`` and ``uavplan campaign run|report``."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import UavplanError
from .common import (add_command, field_options, load_field, metaheuristic_options, metaheuristic_settings,
                     prepare_kernels, seed_number)

__all__ = ["add_commands"]


def _command_compare(args) -> int:
    from rich.console import Console
    from rich.table import Table

    from ..experiments.campaign import seed_values
    from ..experiments.compare import SUMMARY_HEADERS, compare, summary_rows, write_comparison
    from ..experiments.tables import format_number
    from ..progress import run_progress
    from ..config import MAX_SEEDS, check_count
    from ..solvers import make_config, solver

    check_count(args.seeds, "--seeds", 1, MAX_SEEDS)
    check_count(args.seed, "--seed", 0)
    if args.workers is not None:
        check_count(args.workers, "--workers", 1, 1024)
    out = Path(args.out) if args.out else None
    _check_folder(out, "--out")
    options = metaheuristic_settings(args)
    algorithms = [a.strip() for a in args.algorithms.split(",") if a.strip()]
    if not algorithms:
        raise UavplanError(f"--algorithms names no algorithm: {args.algorithms!r} (e.g. ga,gavns)")
    for algorithm in algorithms:
        if solver(algorithm).exact:
            raise UavplanError(f"--algorithms: {algorithm} is not a metaheuristic (compare runs ga, gavns, gavns+)")
        make_config(algorithm, **options)  # settings checked before anything is loaded or run
    instance, preset_name = load_field(args)
    out = out or Path(f"compare-{instance.name}")
    _check_folder(out, "--out")
    for algorithm in algorithms:  # the exact optimum too: the label setting
        prepare_kernels(algorithm, "length", instance.turn_aware, also=("labels",))
    seeds = seed_values(args.seed, args.seeds)
    total = len(seeds) * len(algorithms)
    with run_progress(True, f"compare on {instance.name}", total) as bar:
        comparison = compare(instance, seeds, algorithms, options, workers=args.workers,
                             on_done=lambda key, result, error: bar.advance(failed=error is not None))
    if not any(result is not None for results in comparison.runs.values() for result in results):
        first = next(error for errors in comparison.errors.values() for error in errors)
        print(f"uavplan: error: every run failed, nothing written to {out}; the first failure: "
              f"{first.strip().splitlines()[-1]}", file=sys.stderr)
        return 1
    written = write_comparison(comparison, out)
    console = Console(width=max(Console().width, 132) if not Console().is_terminal else None)
    console.print(f"[bold]{instance.describe()}[/bold]")
    console.print(f"limits ({preset_name}): {instance.limits.describe()}; {len(seeds)} seeds from root seed "
                  f"{args.seed} (SeedSequence, as campaigns)")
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


def _command_campaign_run(args) -> int:
    from rich.console import Console

    from ..experiments.campaign import campaign_from_flags, load_campaign
    from ..experiments.run import run_campaign
    from ..progress import run_progress

    if args.campaign:
        if args.instance or args.algorithm:
            raise UavplanError("give a CAMPAIGN.toml or --instance/--algorithm flags, not both")
        spec = load_campaign(args.campaign)
    else:
        if not args.instance or not args.algorithm:
            raise UavplanError("give a CAMPAIGN.toml, or at least one --instance FILE[:PRESET] and one --algorithm NAME")
        spec = campaign_from_flags(args.name, args.instance, args.algorithm, args.seeds, args.root_seed,
                                   args.turn_radius, metaheuristic_settings(args))
    from ..config import check_count

    if args.workers is not None:
        check_count(args.workers, "--workers", 1, 1024)
    _check_folder(Path(args.out), "--out")
    _prepare_campaign_kernels(spec)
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
    elsewhere = f", {outcome.elsewhere} left to another runner on this folder" if outcome.elsewhere else ""
    console.print(f"{outcome.done} run(s) done, {outcome.failed} failed, {outcome.skipped} skipped (finished "
                  f"before){elsewhere}; results in {outcome.folder / 'results.sqlite'}")
    if outcome.first_error:
        console.print(f"[red]first failure:[/red]\n{outcome.first_error}")
        return 1
    return 0


def _prepare_campaign_kernels(spec) -> None:
    turn_aware = any(item.turn_radius > 0 or item.initial_heading is not None for item in spec.instances)
    generated = any(item.generate for item in spec.instances)
    for algorithm in spec.algorithms:
        objective = dict(algorithm.settings).get("objective", "length")
        prepare_kernels(algorithm.name, objective, turn_aware, generated,
                        also=("labels",) if spec.exact_reference else ())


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
    write_bytes(out, templates[args.template].read_bytes(), what=str(out))
    print(f"wrote {out} (run it: uavplan campaign run {out} --out runs/{args.template})")
    return 0


def _command_campaign_report(args) -> int:
    from ..experiments.report import write_campaign_report

    written = write_campaign_report(args.folder, args.campaign)
    print(f"wrote {written[0]} and {written[1]} ({len(written) - 2} figures in {Path(args.folder) / 'figures'})")
    return 0


def add_commands(commands) -> None:
    compare = add_command(
        commands, "compare", "GA vs GAVNS on the same seeds (the paper's experiment)",
        "Run GA and GAVNS (or other metaheuristics) side by side on the same seeds and print the paper's "
        "comparison: best / mean / worst length, gap to the exact optimum, time and the generation the best was "
        "found. Saves Figure 6 (population mean length per generation) and Figure 7 (best length per generation) "
        "as PNG with the mean and spread over seeds, and the best routes' tables in the shape of the paper's "
        "Tables 2 and 3. Run k's seed is SeedSequence(--seed).spawn(--seeds)[k], as in a campaign with that root "
        "seed.",
        ["uavplan compare gmcm2019-1 --seeds 30 --out compare-ds1"], _command_compare)
    field_options(compare)
    compare.add_argument("--seeds", type=int, default=10, help="number of seeds (default 10)")
    compare.add_argument("--algorithms", default="ga,gavns", help="comma-separated: ga, gavns, gavns+ (default ga,gavns)")
    compare.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    compare.add_argument("--out", metavar="DIR", help="output folder (default compare-<instance>)")
    metaheuristic_options(compare)

    campaign = add_command(
        commands, "campaign", "run and report campaigns of many runs",
        "Campaigns: algorithms x instances x seeds into an SQLite store, resumable, on local processes or a Dask "
        "cluster.", ["uavplan campaign init --out my-campaign.toml",
                     "uavplan campaign run paper-dataset1 --out runs/paper", "uavplan campaign report runs/paper"])
    campaign_commands = campaign.add_subparsers(dest="campaign_command", metavar="SUBCOMMAND")
    campaign_commands.required = True
    run = add_command(
        campaign_commands, "run", "run a campaign (skips runs already finished in DIR)",
        "Run every (instance, algorithm, seed) of a campaign not yet stored in DIR/results.sqlite. Each run is "
        "stored as it finishes, so an interrupted campaign resumes where it stopped. Seeds are "
        "SeedSequence(root_seed).spawn(seeds): results do not depend on workers or order.",
        ["uavplan campaign run paper-dataset1 --out runs/paper",
         "uavplan campaign run --instance gmcm2019-2 --algorithm ga --algorithm gavns --seeds 10 --out runs/ds2",
         "uavplan campaign run my-campaign.toml --out runs/mine --dask tcp://scheduler:8786"],
        _command_campaign_run)
    run.add_argument("campaign", nargs="?", metavar="CAMPAIGN",
                     help="campaign file, or a packaged example: paper-dataset1, improvements, example")
    run.add_argument("--out", required=True, metavar="DIR", help="campaign folder (results.sqlite, report)")
    run.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    run.add_argument("--dask", metavar="ADDRESS",
                     help="run on the Dask scheduler at ADDRESS (or 'local' for a LocalCluster); needs uavplan[dask]")
    flags = run.add_argument_group("a campaign from flags (instead of a file)")
    flags.add_argument("--instance", action="append", metavar="FILE[:PRESET]", help="instance (repeatable)")
    flags.add_argument("--algorithm", action="append", metavar="NAME", help="ga, gavns, gavns+ or exact (repeatable)")
    flags.add_argument("--seeds", type=int, default=10, help="seeds per instance and algorithm (default 10)")
    flags.add_argument("--root-seed", type=seed_number, default=2019, help="root of the seed sequence (default 2019)")
    flags.add_argument("--name", default="campaign", help="campaign name (default campaign)")
    flags.add_argument("--turn-radius", type=float, default=0.0, help="turning radius of every instance (m)")
    flags.add_argument("--generations", type=int, help="generations of every metaheuristic")
    flags.add_argument("--population", type=int, help="population of every metaheuristic")
    flags.add_argument("--pool-size", type=int, help="mating pool of every metaheuristic")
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
    report = add_command(
        campaign_commands, "report", "write the HTML report and Markdown summary of a campaign folder",
        "Write DIR/report.html (self-contained, works offline) and DIR/report.md: per instance and algorithm best / "
        "mean / worst / standard deviation of length, gap to the exact optimum, mean time, success rate; Wilcoxon "
        "signed-rank tests between algorithms on paired seeds; convergence and box plots; the best route in 3-D "
        "(PNG and interactive).", ["uavplan campaign report runs/paper"], _command_campaign_report)
    report.add_argument("folder", metavar="DIR", help="campaign folder given to campaign run --out")
    report.add_argument("--campaign", help="report this campaign only (a folder may hold several)")
