"""``uavplan library`` (was ``uavplan benchmark``: the benchmark library with certificates) and ``uavplan verify``."""

from __future__ import annotations

import json
import sys

from ..errors import UavplanError
from .common import add_command, add_command_group, field_options, say, wrote

__all__ = ["add_commands"]


def _models(args, item) -> list[str]:
    if args.model:
        if args.model not in item.models:
            raise UavplanError(f"{item.name} has no {args.model} certificate (its models: {', '.join(item.models)})")
        return [args.model]
    return list(item.models)


def _selected(args) -> list:
    from ..library import library_instance, library_instances

    if args.names:
        return [library_instance(name) for name in args.names]
    return library_instances(args.family)


def _command_list(args) -> int:
    from ..library import FAMILIES, library_instances, read_certificate
    from ..output import make_console, print_table

    rows = []
    for item in library_instances(args.family):
        lengths = []
        for model in item.models:
            data = read_certificate(item.name, model)
            entries = data.get("front")
            lengths.append(f"{model} {data['length_m']:,.3f}" if entries is None else
                           f"{model} {len(entries)} point{'s' if len(entries) != 1 else ''}")
        points = item.recipe.get("points") or {"gmcm2019-1": 613, "gmcm2019-2": 327}.get(item.dataset)
        rows.append([item.name, item.family, str(points), "; ".join(lengths)])
    if args.json == "-":
        sys.stdout.write(json.dumps([item.as_dict() for item in library_instances(args.family)], indent=2) + "\n")
        return 0
    print_table(make_console(), ("instance", "family", "points", "certified (m)"), rows)
    if not args.quiet:
        families = "; ".join(f"{name}: {what}" for name, what in FAMILIES.items())
        say(args, f"families: {families}")
    return 0


def _command_show(args) -> int:
    from ..library import library_instance, read_certificate

    item = library_instance(args.name)
    certificates = {model: read_certificate(item.name, model) for model in _models(args, item)}
    if args.json:
        sys.stdout.write(json.dumps({"instance": item.as_dict(), "certificates": certificates}, indent=2) + "\n")
        return 0
    source = f"dataset {item.dataset}" if item.dataset else "recipe " + ", ".join(
        f"{key} {value}" for key, value in item.recipe.items())
    print(f"{item.name} ({item.family}): {source}")
    for model, certificate in certificates.items():
        proof = certificate.get("proof") or {}
        if "front" in certificate:
            entries = certificate["front"]
            print(f"  {model}: a front of {len(entries)} point{'s' if len(entries) != 1 else ''} "
                  f"({proof.get('status', 'unknown')})")
            for entry in entries:
                print(f"    {entry.get('length_m', 0):,.3f} m, probability {entry.get('success_probability')}")
            continue
        route = certificate.get("route") or []
        print(f"  {model}: {certificate.get('length_m', 0):,.3f} m, {certificate.get('corrections')} corrections, "
              f"{proof.get('status', 'unknown')}; route {' '.join(map(str, route))}")
    print("  (--json prints the recipe and certificates in full)")
    return 0


def _command_solve(args) -> int:
    from ..library import MODELS, library_instance, read_certificate
    from ..output import print_result
    from ..solvers import make_config, solve
    from ..solvers.registry import solver

    item = library_instance(args.name)
    model = _models(args, item)[0] if args.model else "straight"
    objective, _ = MODELS[model]
    from .common import metaheuristic_settings

    spec = solver(args.algorithm)
    config = make_config(args.algorithm, objective=objective, **metaheuristic_settings(args))
    instance = item.load(model)
    if args.json and args.json != "-":
        from ..formats.safe_write import check_output

        check_output(args.json, "--json")
    result = solve(args.algorithm, instance, config, seed=None if spec.exact else args.seed)
    certified = read_certificate(item.name, model)
    if args.json:
        from ..formats import dumps, write_json

        data = result.to_dict(instance)
        data["certified_length_m"] = certified.get("length_m")
        if args.json == "-":
            sys.stdout.write(dumps(data) + "\n")
            return 0 if result.feasible else 1
        write_json(args.json, data)
        wrote(args, args.json)
    if not args.quiet:
        print_result(instance, result, instance.preset)
    if result.feasible and "length_m" in certified:
        gap = (result.length / certified["length_m"] - 1.0) * 100.0
        print(f"certified {model} optimum: {certified['length_m']:,.3f} m ({certified['proof']['status']}); "
              f"gap {max(gap, 0.0) if gap > -1e-9 else gap:.4f} %")
    return 0 if result.feasible else 1


def _command_verify_library(args) -> int:
    from ..library.certify import verify_certificate

    failed = 0
    items = _selected(args)
    for item in items:
        for model in _models(args, item):
            check = verify_certificate(item, model, prove=args.prove)
            failed += not check.ok
            if not args.quiet or not check.ok:
                print(f"{'ok  ' if check.ok else 'FAIL'} {item.name} {model}: {check.detail} ({check.seconds:.2f} s)")
    if not args.quiet:
        what = "re-proved" if args.prove else "re-checked"
        say(args, f"{sum(len(_models(args, item)) for item in items) - failed} certificates {what}, {failed} failed")
    return 1 if failed else 0


def _command_certify(args) -> int:
    from pathlib import Path

    from ..formats.safe_write import check_output, write_text
    from ..library import certificate_path
    from ..library.certify import make_certificate

    import os

    selected = _selected(args)  # unknown names first: they are what is wrong
    folder = Path(args.out)
    new = not folder.exists()
    if folder.exists() and not folder.is_dir():
        raise UavplanError(f"--out: {folder} is not a folder")
    if new and not (folder.absolute().parent.is_dir() and os.access(folder.absolute().parent, os.W_OK | os.X_OK)):
        raise UavplanError(f"--out: {folder} does not exist, and cannot be made in {folder.absolute().parent}")
    made = []
    for item in selected:
        for model in _models(args, item):
            path = certificate_path(item.name, model, folder)
            if not new:
                check_output(path, "certificate", packaged=True)  # regenerating the packaged ones is this command's job
            made.append((path, make_certificate(item, model)))
    if new:
        folder.mkdir()  # a new folder, made once every certificate is made
    for path, data in made:
        write_text(path, json.dumps(data, indent=1) + "\n", what=str(path), packaged=True)
    wrote(args, *[path for path, _ in made])
    return 0


def _command_export(args) -> int:
    """``benchmark export NAME``: the field with its limits and its certificate's reference."""
    from ..formats import csv_text
    from ..formats.results import dumps
    from ..formats.safe_write import check_output, write_text
    from ..library import library_instance, read_certificate

    item = library_instance(args.name)
    model = args.model or "straight"
    if model not in item.models:
        raise UavplanError(f"{item.name} has no {model} certificate (models: {', '.join(item.models)})")
    out = args.out or f"{item.name}.{args.format}"
    if out != "-":
        check_output(out, "--out")
    instance = item.load(model)
    certificate = read_certificate(item.name, model)
    reference = {key: certificate[key] for key in ("model", "length_m", "length_mm", "corrections", "route",
                                                  "success_probability", "proof", "field") if key in certificate}
    if args.format == "csv":  # the certificate in one comment line before the header (the reader skips it)
        note = f"# certificate: {json.dumps(reference, separators=(',', ':'))}\n"
        text = csv_text(instance).replace("id,x,y,z,kind,unreliable", note + "id,x,y,z,kind,unreliable", 1)
    else:
        flight = ({"max_climb_deg": instance.max_climb, "max_descent_deg": instance.max_descent}
                  if instance.flight.limited else {})
        text = dumps({"name": item.name, "model": model, "turn_radius_m": instance.turn_radius, **flight,
                      "limits": instance.limits.as_dict(), "unreliable_model": {
                          "p_success": instance.p_success, "fail_residual": instance.fail_residual},
                      "points": [{"id": int(instance.ids[k]), "x": float(instance.coordinates[k, 0]),
                                  "y": float(instance.coordinates[k, 1]), "z": float(instance.coordinates[k, 2]),
                                  "kind": instance.kind_name(k), "unreliable": bool(instance.unreliable[k])}
                                 for k in range(instance.n)],
                      "certificate": reference}) + "\n"
    if out == "-":
        sys.stdout.write(text)
    else:
        write_text(out, text, what="--out")
        wrote(args, out, what=f"{item.name}, {model}; certified {reference.get('length_m')} m")
    return 0


def _command_campaign(args) -> int:
    from ..formats.safe_write import write_text
    from ..library import MODELS, library_instances

    if args.model not in ("straight", "turn200"):
        raise UavplanError(f"--model {args.model}: campaigns compare lengths (straight or turn200)")
    from ..formats.safe_write import check_output
    from .common import algorithm_list

    check_output(args.out, "--out")
    if not 1 <= args.seeds <= 100_000:
        raise UavplanError(f"--seeds must lie in [1, 100000], got {args.seeds}")

    algorithms = algorithm_list(args.algorithm) or ["ga", "gavns"]
    from ..solvers.registry import solver

    for name in algorithms:
        solver(name)  # an unknown name is refused now, not when the campaign runs
    lines = [f"# uavplan library campaign: family {args.family}, model {args.model}",
             f'name = "{args.family}-{args.model}"', f"seeds = {args.seeds}", ""]
    radius = MODELS[args.model][1]
    from ..experiments.generate import COMPETITION_BOX

    for item in library_instances(args.family):
        lines.append("[[instances]]")
        lines.append(f'label = "{item.name}.{args.model}"')
        if item.dataset:
            lines.append(f'file = "{item.dataset}"')
        else:
            recipe = dict(item.recipe)
            scale = recipe.pop("box_scale", None)
            parts = [f"{key} = {json.dumps(value)}" for key, value in recipe.items()]
            if scale is not None:
                parts.append("box = [" + ", ".join(repr(side * scale) for side in COMPETITION_BOX) + "]")
            lines.append("generate = { " + ", ".join(parts) + " }")
        if radius:
            lines.append(f"turn_radius = {radius!r}")
        lines.append("")
    for name in algorithms:
        lines += ["[[algorithms]]", f'name = "{name}"', ""]
    write_text(args.out, "\n".join(lines), what=args.out)
    wrote(args, args.out)
    say(args, f"run it with: uavplan campaign run {args.out} --out runs/{args.family}-{args.model}; then "
              f"uavplan library leaderboard runs/{args.family}-{args.model}")
    return 0


def _command_leaderboard(args) -> int:
    from ..experiments.leaderboard import leaderboard
    from ..formats.safe_write import check_output, write_text

    from ..experiments.store import require_store, store_files

    require_store(args.folder)  # a missing folder is named as such, not as an --out the user did not give
    out = args.out or f"{args.folder.rstrip('/')}/leaderboard.md"
    check_output(out, "--out", inputs=store_files(args.folder))
    headers, rows, text = leaderboard(args.folder, html=out.endswith(".html"))
    write_text(out, text, what=out)
    if not args.quiet:
        from ..output import make_console, print_table

        print_table(make_console(), headers, rows)
    wrote(args, out)
    return 0


def _command_verify(args) -> int:
    from ..formats.solutions import read_solution
    from ..verification import verify_solution

    from ..formats.safe_write import check_output

    if args.json and args.json != "-":
        check_output(args.json, "--json", inputs=[args.solution, args.file])
    solution = read_solution(args.solution)
    instance = _verify_instance(args, solution)
    if args.one_based:
        from dataclasses import replace

        solution = replace(solution, base=1)
    verdict = verify_solution(instance, solution)
    if args.json == "-":
        sys.stdout.write(json.dumps(verdict.as_dict(), indent=2) + "\n")
    elif args.json:
        from ..formats import write_json

        write_json(args.json, verdict.as_dict())
        wrote(args, args.json)
    if args.json != "-":
        print(("ok: " if verdict.ok else "") + verdict.line)
    return 0 if verdict.ok else 1


def _verify_instance(args, solution):
    from ..model import FlightModel
    from .common import FieldRequest, load_field

    request = FieldRequest.from_args(args)
    flight = request.flight
    stated = solution.model
    if stated is not None:
        given = {"--turn-radius": (args.turn_radius, stated.turn_radius),
                 "--max-climb": (args.max_climb, stated.max_climb), "--max-descent": (args.max_descent, stated.max_descent)}
        for option, (value, theirs) in given.items():
            if value is not None and value != theirs:
                raise UavplanError(f"{args.solution}: its MODEL ({stated.describe()}) differs from {option} "
                                   f"{value:g}; give one")
        if args.approximate_turns and not stated.approximate_turns:
            raise UavplanError(f"{args.solution}: its MODEL ({stated.describe()}) differs from --approximate-turns; "
                               f"give one")
        flight = FlightModel(stated.turn_radius, flight.initial_heading, stated.approximate_turns,
                             flight.tracking_margin, stated.max_climb, stated.max_descent)
    request = request.with_flight(flight)
    instance, _ = load_field(args, request)  # a library name loads its field there too
    return instance


def _instance_arguments(parser, models) -> None:
    """NAME, a library instance, and --model, one of its certified models."""
    parser.add_argument("name", metavar="NAME")
    parser.add_argument("--model", choices=models)


def add_commands(commands) -> None:
    from ..solvers.registry import algorithm_help
    from ..library import FAMILIES, MODELS  # small tables; no solver is imported

    families, models = tuple(FAMILIES), tuple(MODELS)
    verify = add_command(
        commands, "verify", "verify a published route: feasibility, claimed length, model reading",
        "Verify a solution file (a route; optionally its claimed LENGTH and MODEL) on a field: exit 0 when the "
        "route is feasible and the claimed length matches within half a unit of its last printed digit plus "
        "1 mm; otherwise exit 1 and one line naming the first violated check or the length difference, with the "
        "model reading (integer-rounded distances, the chord-angle turn approximation ...) that explains it where "
        "one does. 1-based ids, as the paper prints them, are recognised. Solution format: docs/benchmark-library.md.",
        ["uavplan verify gmcm2019-1 paper-gavns.sol",
         "printf 'LENGTH: 105254.1\\nROUTE: 1,504,201,81,238,283,599,562,449,486,613\\n' > ga.sol && "
         "uavplan verify gmcm2019-1 ga.sol",
         "uavplan verify small-box100-u24-s1 mine.sol --turn-radius 200"], _command_verify)
    field_options(verify, file_required=True, defaults=False)
    verify.add_argument("solution", metavar="SOLUTION", help="the solution file (.sol text or JSON)")
    verify.add_argument("--one-based", action="store_true", help="read the ids as counted from 1 (default: recognised)")
    verify.add_argument("--json", metavar="FILE", help="write the verdict as JSON ('-': only JSON on stdout)")
    # Same shape as the campaign parsers' declarations (experimenting.py): flags, no logic to share.
    actions = add_command_group(
        commands, "library", "the benchmark library: instances with certified optima (was: benchmark)",
        "A library of named instances in families (official, small, medium, large), each with a certificate per "
        "model (straight, turn200, robust, reliability): the proven route, its length to the millimetre, how it "
        "was proven, and the field's digest. Generated fields are shipped as seeds and regenerated "
        "bit-identically. See docs/benchmark-library.md.",
        ["uavplan library list", "uavplan library show gmcm2019-1 --model turn200",
         "uavplan library verify --family small --prove",
         "uavplan library campaign small --algorithm ga,gavns --seeds 10 --out small.toml"], dest="action",
        metavar="ACTION", aliases=("benchmark",))
    listing = add_command(actions, "list", "the instances, by family", "List the library's instances.",
                          ["uavplan library list --family medium"], _command_list)
    listing.add_argument("--family", choices=families)
    listing.add_argument("--json", metavar="-", choices=("-",), help="'-': the list as JSON on stdout")
    show = add_command(actions, "show", "one instance's recipe and certificates",
                       "Print an instance's recipe and its certificates: each model's certified length, corrections, "
                       "proof status and route (a front point by point); --json prints them in full.",
                       ["uavplan library show gmcm2019-2 --model reliability"], _command_show)
    _instance_arguments(show, models)
    show.add_argument("--json", action="store_true", help="the recipe and certificates in full, as JSON")
    solve = add_command(actions, "solve", "solve a library instance and compare with its certificate",
                        "Solve a library instance under a model with an algorithm (a built-in or a plug-in) and "
                        "print the gap to the certified optimum.",
                        ["uavplan library solve medium-box1000-u24-s1 --algorithm gavns --seed 1"], _command_solve)
    _instance_arguments(solve, models)
    solve.add_argument("--algorithm", metavar="NAME", default="exact", help=f"exact (default): {algorithm_help()}")
    solve.add_argument("--seed", type=int, default=0, metavar="S", help="seed of a metaheuristic run (default 0)")
    solve.add_argument("--json", metavar="FILE", help="write the result as JSON to FILE; '-' prints only JSON on stdout")
    from .common import metaheuristic_options

    metaheuristic_options(solve, seed=False)
    verify_library = add_command(
        actions, "verify", "re-check (or re-prove) the certificates",
        "Regenerate each instance, compare the field's SHA-256 with the certificate's, re-evaluate the certified "
        "routes (feasible, length within 1 mm, corrections, probability within 1e-12) and, with --prove, solve "
        "again and compare the optimum.",
        ["uavplan library verify", "uavplan library verify gmcm2019-1 --prove"], _command_verify_library)
    verify_library.add_argument("names", metavar="NAME", nargs="*", help="instances (default: all, or --family)")
    verify_library.add_argument("--family", choices=families)
    verify_library.add_argument("--model", choices=models)
    verify_library.add_argument("--prove", action="store_true", help="solve again with the exact solver")
    export = add_command(actions, "export", "write a library field for an outside solver (CSV or JSON)",
                         "Write a library instance's field with its limits and its certificate's reference (the "
                         "certified length, corrections and route) for a solver outside uavplan: CSV (the limits and "
                         "the certificate in comment lines; uavplan solve reads it back) or JSON.",
                         ["uavplan library export small-box100-u24-s1 --format csv --out small.csv",
                          "uavplan library export medium-corridor1000-u0-s2 --model turn200 --format json --out -"],
                         _command_export)
    export.add_argument("name", metavar="NAME")
    export.add_argument("--model", choices=models, help="the certificate to name (default straight)")
    export.add_argument("--format", choices=("csv", "json"), default="csv", help="csv (default) or json")
    export.add_argument("--out", metavar="FILE", help="the file to write (default NAME.FORMAT; '-' standard output)")
    certify = add_command(actions, "certify", "write certificates (for maintainers)",
                          "Solve instances exactly and write their certificates into a folder.",
                          ["uavplan library certify --family small --out certificates"], _command_certify)
    certify.add_argument("names", metavar="NAME", nargs="*")
    certify.add_argument("--family", choices=families)
    certify.add_argument("--model", choices=models)
    certify.add_argument("--out", metavar="DIR", required=True, help="folder for the certificate files")
    campaign = add_command(actions, "campaign", "write a campaign over a family",
                           "Write a campaign file running algorithms on every instance of a family (labels "
                           "NAME.MODEL, so the leaderboard finds each certificate).",
                           ["uavplan library campaign small --algorithm ga,gavns,greedy --seeds 10 --out small.toml"],
                           _command_campaign)
    campaign.add_argument("family", choices=families)
    campaign.add_argument("--model", choices=("straight", "turn200"), default="straight")
    campaign.add_argument("--algorithm", action="append", metavar="NAME",
                          help=f"repeatable or comma-separated (default ga,gavns): {algorithm_help()}")
    campaign.add_argument("--seeds", type=int, default=10, metavar="N")
    campaign.add_argument("--out", metavar="FILE", required=True, help="the campaign file to write (.toml)")
    board = add_command(actions, "leaderboard", "algorithms x instances from a campaign, gaps to the certificates",
                        "A table of algorithms x instances from a campaign folder: best and mean gap to the "
                        "certified optimum (else the store's exact optimum), success rate and mean time; "
                        "Markdown, or HTML with --out FILE.html, to paste into a paper.",
                        ["uavplan library leaderboard runs/small-straight --out leaderboard.md"],
                        _command_leaderboard)
    board.add_argument("folder", metavar="FOLDER", help="a campaign folder (results.sqlite)")
    board.add_argument("--out", metavar="FILE", help="the table (.md or .html; default FOLDER/leaderboard.md)")
