"""``uavplan solve`` and ``uavplan evaluate``."""

from __future__ import annotations

from .common import (add_command, check_output_paths, field_options, field_options_checked, load_field,
                     metaheuristic_options, metaheuristic_settings, output_options, prepare_kernels, say,
                     workbook_routes, write_outputs)

__all__ = ["add_commands"]


def _command_solve(args) -> int:
    from ..output import print_result, result_to_dict
    from ..progress import generation_progress
    from ..solvers import make_config, solve

    check_output_paths(args, [args.file])
    config = make_config(args.algorithm, objective=args.objective, **metaheuristic_settings(args))
    quiet = args.quiet or args.json == "-"
    if args.file is None:  # the default field is generated, which runs the label setting
        field_options_checked(args)
        turn_aware = args.turn_radius > 0 or args.initial_heading is not None
        prepare_kernels(args.algorithm, args.objective, turn_aware, generated=True, quiet=args.quiet)
    instance, preset_name = load_field(args)
    prepare_kernels(args.algorithm, args.objective, instance.turn_aware, quiet=args.quiet)
    with generation_progress(not quiet and args.algorithm != "exact", f"{args.algorithm} seed {args.seed}") as bar:
        result = solve(args.algorithm, instance, config, seed=None if args.algorithm == "exact" else args.seed,
                       progress=bar)
    data = result_to_dict(instance, result, preset_name)
    write_outputs(args, instance, data, workbook_routes(result))
    if not quiet:
        print_result(instance, result, preset_name, verbose=args.verbose)
    if args.xlsx and not result.feasible:
        say(args, f"no feasible route, so {args.xlsx} was not written")
    return 0 if result.feasible else 1


def _command_evaluate(args) -> int:
    from ..formats import parse_route
    from ..output import evaluation_to_dict, print_evaluation
    from ..route import evaluate_route

    check_output_paths(args, [args.file])
    route = parse_route(args.route)
    instance, preset_name = load_field(args)
    evaluation = evaluate_route(instance, route)
    data = evaluation_to_dict(instance, evaluation, preset_name)
    write_outputs(args, instance, data, [("evaluated route", evaluation.route)])
    if args.json != "-" and not args.quiet:
        print_evaluation(instance, evaluation, preset_name)
    return 0 if evaluation.feasible else 1


def add_commands(commands) -> None:
    from ..objectives import OBJECTIVES
    from ..solvers.registry import solver_names

    solve = add_command(
        commands, "solve", "plan a route (exact by default)",
        "Plan a route through a field: exact label setting (proven optimal) or GAVNS / GA. Prints the limits used, "
        "the route, its length, corrections, optimality, the time and the per-point error table.",
        ["uavplan solve                                   # the embedded default field",
         "uavplan solve gmcm2019-1 --objective pareto",
         "uavplan solve gmcm2019-2 --turn-radius 200 --json route.json",
         "uavplan solve gmcm2019-1 --algorithm gavns --seed 3 --time-limit 60",
         "uavplan generate --points 500 --seed 1 --out - | uavplan solve -"], _command_solve)
    field_options(solve)
    solve.add_argument("--objective", choices=tuple(OBJECTIVES), default="length",
                       help="length (default), corrections (fewest, then shortest), pareto (both), robust "
                            "(success probability 1), robust-corrections, reliability (probability/length front)")
    solve.add_argument("--algorithm", choices=solver_names(), default="exact",
                       help="exact (default), gavns, ga, or gavns+ (the improved variant)")
    metaheuristic_options(solve)
    output_options(solve)
    solve.add_argument("--verbose", action="store_true", help="a front prints every point's route table too")

    evaluate = add_command(
        commands, "evaluate", "evaluate a given route",
        "Evaluate a route: each point's errors before and after correction, the length, and the first violated "
        "check if it is infeasible.",
        ["uavplan evaluate gmcm2019-1 --route 0,503,69,506,28,183,194,450,594,397,612"], _command_evaluate)
    field_options(evaluate, file_required=True)
    evaluate.add_argument("--route", required=True, metavar="IDS", help="point ids from A to B, comma separated")
    output_options(evaluate)
