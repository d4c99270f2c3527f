"""``uavplan solve --objective adaptive`` and ``uavplan evaluate --policy FILE``: adaptive
policies from the command line (the JSON and console faces of :mod:`uavplan.policy`)."""

from __future__ import annotations

import math

from ..errors import ConfigError, UavplanError
from .common import check_output_paths, load_field, say, write_outputs

from ..config import MAX_POLICY_LABELS as MAX_LABELS  # all relaxations together; memory follows the largest one

__all__ = ["solve_policy", "evaluate_policy_file"]


def _refuse_route_outputs(args) -> None:
    if getattr(args, "export", None):
        raise ConfigError("--export writes one route; a policy is a tree of them (its JSON holds it)")
    if getattr(args, "xlsx", None):
        raise ConfigError("--xlsx writes route tables; a policy is a tree of routes (write it with --json)")


def _fixed_route_comparison(instance, probability: float) -> dict:
    """The shortest fixed route reaching at least ``probability`` (the reliability front's
    point there; at probability 1 the robust route)."""
    from ..config import ExactConfig
    from ..solvers.exact import solve_exact

    if probability >= 1.0:
        robust = solve_exact(instance, ExactConfig(objective="robust"))
        entries = [robust] if robust.feasible else []
    else:
        front = solve_exact(instance, ExactConfig(objective="reliability"))
        entries = [entry for entry in front.front if (entry.success_probability or 0.0) >= probability - 1e-12]
    nominal = solve_exact(instance)
    out = {"shortest_route_m": nominal.length if nominal.feasible else None}
    if entries:
        best = min(entries, key=lambda entry: entry.length)
        out.update({"fixed_route": list(best.route), "fixed_route_m": best.length,
                    "fixed_route_probability": best.success_probability if best.success_probability is not None
                    else 1.0})
    else:
        out.update({"fixed_route": None, "fixed_route_m": None, "fixed_route_probability": None})
    return out


def _policy_data(instance, preset_name, root, evaluation, header: dict) -> dict:
    from ..formats.policies import policy_to_dict
    from ..formats.results import finite_or_none, instance_header

    data = instance_header(instance, preset_name)
    data.update(header)
    data.update({
        "success_probability": evaluation.probability,
        "expected_length_m": finite_or_none(evaluation.expected_length),
        "worst_case_length_m": finite_or_none(evaluation.worst_case_length),
        "route": list(evaluation.nominal_route),
        "length_m": evaluation.nominal_length,
        "feasible": evaluation.probability > 0,
        "revisits_used": evaluation.revisits,
        "policy_nodes": evaluation.nodes,
        "policy_branches": evaluation.branches,
        "violation": evaluation.violation,
        "policy": policy_to_dict(root),
    })
    return data


def _print(args, instance, preset_name, data: dict) -> None:
    from ..output import make_console, model_line

    if args.quiet or args.json == "-":
        return
    console = make_console()
    limits = instance.limits
    lines = [
        f"field {instance.name}: {instance.n} points; limits {limits.as_tuple()}; preset {preset_name or instance.preset}",
        f"policy: adaptive, {data['revisits']}; {model_line(instance)}; p_success {instance.p_success:g}, "
        f"fail residual {instance.fail_residual:g}",
    ]
    if data.get("optimal") is not None:
        lines.append("proven optimal" if data["optimal"] else f"not proven optimal ({data.get('message')})")
    lines += [
        f"probability of arriving: {data['success_probability']:.6f}",
        f"expected length (given arrival): {_metres(data['expected_length_m'])}",
        f"worst-case length: {_metres(data['worst_case_length_m'])}",
        f"route when every correction succeeds: {','.join(map(str, data['route']))} ({_metres(data['length_m'])})",
        f"tree: {data['policy_nodes']:,} nodes, {data['policy_branches']:,} branches"
        + ("; some branch revisits a point" if data["revisits_used"] else ""),
    ]
    compared = data.get("compared_with")
    if compared:
        if compared.get("fixed_route_m") is not None:
            lines.append(f"best fixed route at that probability: {_metres(compared['fixed_route_m'])} "
                         f"(probability {compared['fixed_route_probability']:.6f})")
        if compared.get("shortest_route_m") is not None:
            lines.append(f"shortest route (every correction succeeding): {_metres(compared['shortest_route_m'])}")
    if data.get("violation"):
        lines.append(f"a branch fails: {data['violation']}")
    if "seconds" in data:
        lines.append(f"time: {data['seconds']:.2f} s")
    for line in lines:
        console.print(line, highlight=False, markup=False)


def _metres(value) -> str:
    return "none" if value is None else f"{value:,.2f} m"


def _bounds(instance, found) -> str:
    """What is proven when the search stops: a relaxation's or the tree search's bound below,
    a repaired policy or the robust route above."""
    from ..config import ExactConfig
    from ..solvers.exact import solve_exact

    if found.lower_bound <= 0:
        return ""
    robust = solve_exact(instance, ExactConfig(objective="robust"))
    above = f" and {robust.length:,.2f} m (the robust route)" if robust.feasible else ""
    if found.upper_bound < (robust.length if robust.feasible else math.inf):
        above = f" and {found.upper_bound:,.2f} m (an elementary policy built from its labels)"
    return f"; the expected length lies between {found.lower_bound:,.2f} m (a proven lower bound){above}"


def _policy_config(args):
    """The adaptive solver's settings: --allow-revisits, --max-labels and every --set, each
    checked by AdaptiveConfig (an unknown name or a value out of range is refused, named)."""
    from ..config import AdaptiveConfig
    from .common import metaheuristic_settings

    settings = metaheuristic_settings(args)
    for name, flag in (("max_labels", args.max_labels), ("allow_revisits", args.allow_revisits or None)):
        if flag is None:
            continue
        if name in settings:
            raise UavplanError(f"{name} is given twice: as --{name.replace('_', '-')} and as --set {name}=...")
        settings[name] = flag
    try:
        return AdaptiveConfig.from_dict(settings)
    except ConfigError as error:
        raise ConfigError(f"--objective adaptive: {error}") from None


def solve_policy(args, algorithm: str = "adaptive") -> int:
    """``solve --objective adaptive``: the registry's policy solver, and the policy's faces."""
    from ..solvers import solve

    if args.max_labels is not None and args.max_labels > MAX_LABELS:
        raise ConfigError(f"--max-labels is at most {MAX_LABELS:,}, got {args.max_labels:,}")
    _refuse_route_outputs(args)
    check_output_paths(args, [args.file])
    config = _policy_config(args)
    instance, preset_name = load_field(args)
    if not instance.has_unreliable:
        say(args, "no unreliable points: the policy is the shortest route")
    found = solve(algorithm, instance, config)
    if found.root is None:
        if not found.optimal:
            hint = ("" if found.allow_revisits or instance.flight.turning
                    else " (--allow-revisits is the relaxation, often exact much sooner)")
            say(args, f"no policy proven: {found.message}{_bounds(instance, found)}{hint}")
            return 1
        say(args, f"no policy arrives: {found.message}" if found.message and (
            "probability 1" in found.message or "reaches B" in found.message)
            else "no policy arrives: no route reaches B even when every correction succeeds")
        return 1
    header = {"algorithm": "exact", "objective": "adaptive", "policy_model": "adaptive",
              "revisits": "revisits allowed" if found.allow_revisits else "no revisits",
              "optimal": found.optimal, "message": found.message or None, "seconds": found.seconds,
              "stats": {"labels_created": found.labels, "label_runs": found.runs, "critical_points": found.critical,
                        "tree_states": found.tree_states}}
    data = _policy_data(instance, preset_name, found.root, found.evaluation, header)
    data["compared_with"] = _fixed_route_comparison(instance, found.evaluation.probability)
    write_outputs(args, instance, data, [])
    _print(args, instance, preset_name, data)
    return 0


def evaluate_policy_file(args) -> int:
    """``evaluate --policy FILE``."""
    from ..formats.policies import policy_from_dict
    from ..formats.results import read_json
    from ..policy import evaluate_policy

    _refuse_route_outputs(args)
    check_output_paths(args, [args.file, args.policy])
    saved = read_json(args.policy, "policy file")
    root = policy_from_dict(saved.get("policy") if isinstance(saved, dict) and "policy" in saved else saved,
                            f"{args.policy}")
    instance, preset_name = load_field(args)
    try:
        evaluation = evaluate_policy(instance, root)
    except UavplanError as error:
        raise type(error)(f"{args.policy}: {error}") from None
    header = {"algorithm": "evaluate", "objective": "adaptive", "policy_model": "adaptive",
              "revisits": "revisits used" if evaluation.revisits else "no revisits", "optimal": None}
    data = _policy_data(instance, preset_name, root, evaluation, header)
    write_outputs(args, instance, data, [])
    _print(args, instance, preset_name, data)
    return 0 if evaluation.probability > 0 else 1

