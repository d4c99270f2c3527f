"""Pieces every command shares: option groups, loading the field, writing outputs."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Sequence

from ..errors import UavplanError

__all__ = ["FORMATTER", "add_command", "field_options", "output_options", "metaheuristic_options",
           "metaheuristic_settings", "parse_triple", "seed_number", "field_options_checked", "load_field",
           "prepare_kernels", "check_output_paths", "write_outputs", "workbook_routes"]

#: The formatter of every parser: descriptions and epilogs keep their line breaks.
FORMATTER = argparse.RawDescriptionHelpFormatter


def add_command(commands, name: str, summary: str, description: str, examples: Sequence[str] = (),
                handler=None) -> argparse.ArgumentParser:
    """A command's parser: its one-line summary, its description, an examples block."""
    epilog = "examples:\n" + "\n".join(f"  {line}" for line in examples) if examples else None
    parser = commands.add_parser(name, help=summary, description=description, epilog=epilog,
                                 formatter_class=FORMATTER)
    if handler is not None:
        parser.set_defaults(handler=handler, command_parser=parser)
    return parser


def field_options(parser: argparse.ArgumentParser, file_required: bool = False) -> None:
    """FILE and the field-and-model group."""
    what = "field of points: a .csv, an official .xlsx, or a packaged dataset (gmcm2019-1, gmcm2019-2)"
    if file_required:
        parser.add_argument("file", metavar="FILE", help=what)
    else:
        parser.add_argument("file", metavar="FILE", nargs="?", help=what + "; default: the embedded generated field")
    group = parser.add_argument_group("field and model")
    group.add_argument("--preset", metavar="NAME",
                       help="limits preset: gmcm2019-1 or gmcm2019-2 (default: the limits written in the file, else "
                            "the official dataset's, else gmcm2019-1 with a notice)")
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


def output_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("output")
    group.add_argument("--json", metavar="PATH", help="write the result as JSON to PATH; '-' prints only JSON on stdout")
    group.add_argument("--xlsx", metavar="PATH", help="write the route table as a workbook in the competition's shape")


_METAHEURISTIC_SETTINGS = ("generations", "population", "pool_size", "crossover_probability", "mutation_probability")


def metaheuristic_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("GAVNS / GA (paper defaults)")
    group.add_argument("--seed", type=seed_number, default=0, help="seed of the run (default 0)")
    group.add_argument("--generations", type=int, help="generations (default 500)")
    group.add_argument("--population", type=int, help="population size (default 100)")
    group.add_argument("--pool-size", type=int, help="mating pool size (default 100)")
    group.add_argument("--crossover-probability", type=float, help="Pc (default 0.8)")
    group.add_argument("--mutation-probability", type=float, help="Pm (default 0.25)")


def seed_number(text: str) -> int:
    """An argparse type: a seed, a non-negative integer (numpy's SeedSequence takes no other)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a seed is a non-negative integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"a seed is a non-negative integer, got {value}")
    return value


def metaheuristic_settings(args) -> dict:
    """The GA/GAVNS settings given on the command line (the others keep their defaults)."""
    return {name: getattr(args, name) for name in _METAHEURISTIC_SETTINGS if getattr(args, name, None) is not None}


def parse_triple(text: str | None, option: str, what: str, positive: bool = False):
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


def _limits(args):
    from ..formats import parse_limits
    from ..instance import preset

    if args.limits is not None:
        return parse_limits(args.limits)
    if args.preset is not None:
        return preset(args.preset)
    return None


def field_options_checked(args):
    """The limits asked for (None: the file's) and the flight-model options, all checked: bad
    options are reported before anything is loaded or compiled."""
    limits = _limits(args)
    if not math.isfinite(args.turn_radius) or args.turn_radius < 0:
        raise UavplanError(f"--turn-radius must be a non-negative number of metres, got {args.turn_radius}")
    heading = parse_triple(args.initial_heading, "--initial-heading", "three numbers X,Y,Z")
    return limits, heading


def load_field(args) -> tuple:
    """The instance named by the arguments, and the name of its limits' preset (or custom)."""
    limits, heading = field_options_checked(args)
    if args.file:
        from ..formats import load_instance

        instance = load_instance(args.file, limits)
    else:
        from ..experiments.generate import default_instance

        instance = default_instance()
        if limits is not None:
            instance = instance.with_options(limits=limits)
    instance = instance.with_options(
        turn_radius=args.turn_radius,
        initial_heading=heading,
        approximate_turns=bool(args.approximate_turns),
        p_success=args.p_success,
        fail_residual=args.fail_residual,
        limits_origin=instance.limits_origin,
    )
    if instance.limits_origin == "assumed":
        print(f"uavplan: note: {args.file} does not say which limits apply; using {instance.preset} "
              f"(choose with --preset NAME or --limits A1,A2,B1,B2,THETA,DELTA)", file=sys.stderr)
    return instance, instance.preset


def prepare_kernels(algorithm: str, objective: str, turn_aware: bool, generated: bool = False,
                    also: Sequence[str] = ()) -> None:
    """Compile the kernels a solve needs (and the groups ``also``) if this is their first run,
    saying so in one line."""
    from ..solvers.warmup import groups_for, prepare

    groups = tuple(dict.fromkeys(groups_for(algorithm, objective, turn_aware, generated) + tuple(also)))
    prepare(groups, announce=lambda line: print(f"uavplan: {line}", file=sys.stderr, flush=True))


def check_output_paths(args, inputs: Sequence = ()) -> None:
    """Every output the arguments name can be written (before any work starts)."""
    from ..formats.safe_write import check_outputs

    outputs = []
    if getattr(args, "json", None) and args.json != "-":
        outputs.append(("--json", args.json))
    if getattr(args, "xlsx", None) == "-":
        raise UavplanError("--xlsx needs a file path")
    if getattr(args, "xlsx", None):
        outputs.append(("--xlsx", args.xlsx))
    check_outputs(outputs, inputs=[item for item in inputs if item])


def write_outputs(args, instance, data, routes) -> None:
    from ..formats import dumps, write_json, write_route_workbook

    if args.json and args.json != "-":
        write_json(args.json, data)
    if args.xlsx and routes:
        write_route_workbook(args.xlsx, instance, routes)
    if args.json == "-":
        sys.stdout.write(dumps(data) + "\n")


def workbook_routes(result) -> list[tuple[str, Sequence[int]]]:
    if not result.feasible:
        return []
    if result.front:
        return [(f"front {k} ({entry.corrections} corr)", entry.route) for k, entry in enumerate(result.front, 1)]
    return [(f"{result.algorithm} {result.objective}", result.route)]
