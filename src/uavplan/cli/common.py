"""Pieces every command shares: the flag vocabulary, loading the field, writing and reporting
outputs.

One vocabulary across commands:

- ``--algorithm NAME``: one for ``solve``; repeatable or comma-separated (``--algorithm
  ga,gavns``) where a command runs several (``compare``, ``campaign run``);
- ``--seed S``: the seed of a run (``solve``) or the root of the seed sequence
  (``compare``, ``campaign run``); ``--seeds N``: how many seeds;
- ``--out``: where a command's files go (a file or a folder, by command), always with a default
  shown in the help; ``--json`` and ``--xlsx`` name result files by their format;
- ``--quiet``: nothing but errors (and what ``--json -`` asks for);
- FILE: a CSV, an official workbook, a packaged dataset's name, or ``-`` for standard input.

Everything a command says besides its results (notes, "wrote FILE", progress) goes to stderr.
"""

from __future__ import annotations

import argparse
import math
import sys
import textwrap
from dataclasses import dataclass
from typing import Any, Sequence

from ..errors import UavplanError
from ..model import MAX_TRACKING_MARGIN, MAX_TURN_RADIUS, FlightModel, Reliability

__all__ = ["HelpFormatter", "add_command", "add_command_group", "field_options", "output_options", "metaheuristic_options",
           "metaheuristic_settings", "set_settings", "parse_triple", "seed_number", "count_number", "algorithm_list",
           "FieldRequest", "field_options_checked", "load_field",
           "check_fits", "check_output_paths", "write_outputs",
           "workbook_routes", "say", "wrote", "deprecated"]


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Descriptions wrapped to the terminal; indented lines (examples) kept as written."""

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        paragraphs, current = [], []
        for line in text.splitlines():
            if not line.strip() or line.startswith(" "):
                if current:
                    paragraphs.append(textwrap.fill(" ".join(current), width, initial_indent=indent,
                                                    subsequent_indent=indent))
                    current = []
                paragraphs.append(indent + line if line.strip() else "")
            else:
                current.append(line.strip())
        if current:
            paragraphs.append(textwrap.fill(" ".join(current), width, initial_indent=indent, subsequent_indent=indent))
        return "\n".join(paragraphs)


#: The formatter of every parser.
FORMATTER = HelpFormatter


def add_command(commands, name: str, summary: str, description: str, examples: Sequence[str] = (),
                handler=None, aliases: Sequence[str] = ()) -> argparse.ArgumentParser:
    """A command's parser: its one-line summary, its description, an examples block, and
    ``--quiet``; ``aliases`` are earlier spellings that keep working (see :data:`RENAMED_COMMANDS`)."""
    epilog = "examples:\n" + "\n".join(f"  {line}" for line in examples) if examples else None
    parser = commands.add_parser(name, help=summary, description=description, epilog=epilog,
                                 formatter_class=FORMATTER, aliases=list(aliases))
    if handler is not None:
        parser.set_defaults(handler=handler, command_parser=parser)
        parser.add_argument("-q", "--quiet", action="store_true",
                            help="print nothing but errors (and what --json - asks for)")
    return parser


def add_command_group(commands, name: str, summary: str, description: str, examples: Sequence[str] = (),
                      dest: str = "", metavar: str = "SUBCOMMAND", aliases: Sequence[str] = ()):
    """A command made of subcommands (``uavplan campaign run``): its parser as
    :func:`add_command` makes it, and the subcommands' parsers to add to (one is required)."""
    parser = add_command(commands, name, summary, description, examples, aliases=aliases)
    subcommands = parser.add_subparsers(dest=dest or f"{name}_command", metavar=metavar)
    subcommands.required = True
    return subcommands


#: Commands renamed, old spelling -> new: the old one keeps working, with a deprecation note.
RENAMED_COMMANDS = {"benchmark": "library"}


def say(args, message: str) -> None:
    """A note on stderr, unless ``--quiet``."""
    if not getattr(args, "quiet", False):
        print(f"uavplan: {message}", file=sys.stderr, flush=True)


def wrote(args, *paths, what: str = "") -> None:
    """Report written files, one line (``wrote route.json``)."""
    if paths and not getattr(args, "quiet", False):
        names = ", ".join(str(path) for path in paths)
        print(f"wrote {names}{' (' + what + ')' if what else ''}", file=sys.stderr, flush=True)


def deprecated(args, old: str, new: str) -> None:
    say(args, f"note: {old} is deprecated and will be removed in uavplan 0.3; use {new}")


def _argument_type(name: str, convert, valid, expected: str, doc: str):
    """An argparse type: ``convert`` the text, then require ``valid(value)``; both failures say
    ``expected, got ...`` (the text as typed, or the number read from it)."""

    def parse(text: str):
        try:
            value = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{expected}, got {text!r}") from None
        if not valid(value):
            shown = text if convert is float else value
            raise argparse.ArgumentTypeError(f"{expected}, got {shown!r}")
        return value

    parse.__name__, parse.__doc__ = name, doc
    return parse


seed_number = _argument_type("seed_number", int, lambda value: value >= 0, "a seed is a non-negative integer",
                             "An argparse type: a seed, a non-negative integer (numpy's SeedSequence takes no other).")
count_number = _argument_type("count_number", int, lambda value: value >= 1, "expected a positive integer",
                              "An argparse type: a count, a positive integer (upper limits are checked with the "
                              "settings).")
probability_number = _argument_type("probability_number", float, lambda value: 0.0 <= value <= 1.0,
                                    "expected a probability between 0 and 1", "An argparse type: a probability in "
                                    "[0, 1].")


def seconds_number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text!r}")
    return value


def algorithm_list(values: Sequence[str] | None, option: str = "--algorithm") -> list[str]:
    """Names from a repeatable, comma-separated option, in order, each once."""
    names = [part.strip() for value in values or () for part in value.split(",") if part.strip()]
    if values and not names:
        raise UavplanError(f"{option} names no algorithm: {','.join(values)!r} (e.g. {option} ga,gavns)")
    return list(dict.fromkeys(names))


#: Defaults of the model options (kept None in the parser where a given value must be told from
#: a default, as when they override a saved result's or an aircraft's).
MODEL_DEFAULTS = {"turn_radius": 0.0, "p_success": 0.8, "fail_residual": 5.0, "tracking_margin": 0.0,
                  "max_climb": None, "max_descent": None}


def field_options(parser: argparse.ArgumentParser, file_required: bool = False, defaults: bool = True) -> None:
    """FILE and the field-and-model group."""
    what = ("field of points: a .csv, an official .xlsx, a packaged dataset (gmcm2019-1, gmcm2019-2), a benchmark "
            "library instance (uavplan library list), or - for standard input")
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
    group.add_argument("--turn-radius", metavar="R", type=float,
                       help="minimum turning radius in metres (at most 1,000 km); 0 (default) flies straight legs, the "
                            "paper uses 200")
    group.add_argument("--initial-heading", metavar="X,Y,Z",
                       help="heading at A for the turn-aware model (default: free, first leg straight)")
    group.add_argument("--approximate-turns", action="store_true",
                       help="use the paper's Eq. (6) leg length (turn angle taken as w), an approximation")
    group.add_argument("--tracking-margin", metavar="M", type=float,
                       help="plan so that every check still holds when each leg is flown up to M metres longer "
                            "than planned (a waypoint passed within an acceptance radius r: M >= 2 r); default 0, at most "
                            "1,000 km")
    group.add_argument("--max-climb", metavar="DEG", type=float,
                       help="steepest climb, a flight-path angle in degrees above 0 and below 90: a steeper leg is "
                            "flown with a helix at this angle and turns are level (docs/model.md); default none")
    group.add_argument("--max-descent", metavar="DEG", type=float,
                       help="steepest descent, likewise (default none)")
    group.add_argument("--aircraft", metavar="NAME",
                       help="plan for this aircraft's envelope: its turning radius, climb and descent limits and "
                            "tracking margin (uavplan aircraft lists them); flags given beside it take their place")
    group.add_argument("--p-success", metavar="P", type=float, default=0.8 if defaults else None,
                       help="success probability of an unreliable correction (default 0.8)")
    group.add_argument("--fail-residual", metavar="E", type=float, default=5.0 if defaults else None,
                       help="error left by a failed correction: min(e, E) (default 5)")


def geodetic_options(parser: argparse.ArgumentParser, export: bool = True, success: bool = True):
    """The field's place on the Earth, and mission exports (``export``) and the success floor
    (``success``) where the command writes routes."""
    group = parser.add_argument_group("on the Earth (mission exports; see docs/missions.md)")
    group.add_argument("--origin", metavar="LAT,LON[,ALT]",
                       help="WGS84 latitude, longitude (degrees) and ellipsoidal height (m, default 0) of the "
                            "field's local (0, 0, 0); default the field file's '# origin:' comment, and for a "
                            "lat,lon,alt field its point A")
    group.add_argument("--altitude", choices=("tangent", "level"),
                       help="tangent (default): the field is the east-north-up plane at the origin, lengths exact; "
                            "level: z is held above the origin's level, as relative-altitude autopilots fly")
    if success:
        group.add_argument("--min-success", metavar="P", type=probability_number,
                           help="write no mission (nor any other output) for a route whose success probability is below "
                                "P (exit 1); a route below 1 is exported with a warning naming the safer commands")
    if export:
        group.add_argument("--export", metavar="FILE", action="append", default=[],
                           help="write the route as a mission: .plan (QGroundControl), .waypoints (QGC WPL 110), "
                                ".geojson or .kml, by extension; repeat for several")
        group.add_argument("--arc-tolerance", metavar="M", type=float, default=1.0,
                           help="turn-aware arcs become waypoints no chord of which strays more than M metres from "
                                "the arc, and whose path is at most M metres shorter than the plan (default 1, at most "
                                "100 km)")
        mission_options(group)
    return group


def mission_options(group) -> None:
    """The options that complete a mission for an autopilot (docs/missions.md)."""
    from ..formats.autopilots import AUTOPILOTS, END_ACTIONS, START_MODES

    group.add_argument("--autopilot", choices=tuple(AUTOPILOTS), default="generic",
                       help="meet this autopilot's mission limits and shape (docs/missions.md): px4 and ardupilot "
                            "missions are fixed-wing ones (take-off and climb-out, a speed item, a landing "
                            "sequence); what cannot be met is refused; generic (default) applies none; dji is "
                            "deprecated")
    group.add_argument("--home", metavar="LAT,LON[,ALT]",
                       help="home (launch) position, ellipsoidal height in metres; default: on the ground below A, at "
                            "the origin's height")
    group.add_argument("--start", choices=START_MODES, default="takeoff",
                       help="takeoff (default): a takeoff item (px4, ardupilot: to --takeoff-height near home, then a "
                            "climb-out to A within the climb limit; else at A to A's altitude); airborne: already "
                            "flying at A")
    group.add_argument("--at-b", choices=END_ACTIONS,
                       help="at B: land, loiter (unlimited) or rtl (return to launch); default land for px4 and "
                            "ardupilot (a landing sequence within the descent limit), else loiter")
    group.add_argument("--acceptance-radius", metavar="M", type=float, default=5.0,
                       help="every waypoint is flown through and reached within M metres (default 5, at most 100 km; "
                            "ArduPlane takes at most 255; PX4 fixed-wing ignores it)")
    group.add_argument("--airspeed", metavar="V", type=float,
                       help="the mission's true airspeed, m/s: its speed item, cruise speed and flight time (default: "
                            "the --aircraft's, else 45)")
    group.add_argument("--takeoff-height", metavar="M", type=float, default=50.0,
                       help="a fixed-wing take-off's height above home before the climb-out (default 50)")
    group.add_argument("--max-leg", metavar="M", type=float,
                       help="split legs longer than M metres along the same line (older firmware, e.g. PX4 before "
                            "1.14 and its MIS_DIST_WPS of 900 m); default: no split")
    group.add_argument("--endurance", metavar="MIN", type=float,
                       help="refuse (exit 1, nothing written) a mission whose flight time at the airspeed, in --wind "
                            "where given, is longer than MIN minutes")
    group.add_argument("--wind", metavar="SPEED,FROM", dest="mission_wind", type=wind_vector,
                       help="a steady wind for the flight time: m/s and degrees from north it blows from")


#: The largest --capture-radius and --match-tolerance (m): a point "passed" or "matched" a
#: kilometre away is not that point.
MAX_NEARNESS = 1_000.0


def nearness_option(value: float, option: str) -> float:
    """A positive distance in metres of at most :data:`MAX_NEARNESS`, or the option named."""
    if not (math.isfinite(value) and 0 < value <= MAX_NEARNESS):
        raise UavplanError(f"{option} must be a positive number of metres (at most {MAX_NEARNESS:,.0f}), got {value:g}")
    return value


def mission_request(args):
    """The mission options the arguments ask for (:class:`~uavplan.formats.autopilots.MissionOptions`),
    checked once at the edge."""
    from ..formats.autopilots import MissionOptions

    home = getattr(args, "home", None)
    if home is not None:
        from ..geodesy import parse_origin

        parsed = parse_origin(home, what="--home")
        home = (parsed.latitude, parsed.longitude, parsed.altitude)
    airspeed = mission_airspeed(args)
    endurance = getattr(args, "endurance", None)
    if endurance is not None and not (math.isfinite(endurance) and 0 < endurance <= 100_000):
        raise UavplanError(f"--endurance must be a positive number of minutes, got {endurance:g}")
    try:
        return MissionOptions(autopilot=getattr(args, "autopilot", "generic"), start=getattr(args, "start", "takeoff"),
                              at_b=getattr(args, "at_b", None),
                              acceptance_radius=getattr(args, "acceptance_radius", 5.0),
                              arc_tolerance=args.arc_tolerance, home=home, airspeed=airspeed,
                              takeoff_height=getattr(args, "takeoff_height", 50.0), max_leg=getattr(args, "max_leg", None))
    except UavplanError as error:
        message = str(error)
        for words, option in (("acceptance radius", "--acceptance-radius"), ("airspeed", "--airspeed"),
                              ("take-off height", "--takeoff-height"), ("max leg", "--max-leg")):
            message = message.replace(words, option, 1) if message.startswith(words) else message
        raise UavplanError(message) from None


def wind_vector(text: str) -> tuple[float, float]:
    """An argparse type: ``SPEED,FROM`` (m/s, degrees from north the wind blows from)."""
    try:
        speed, direction = (float(value) for value in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected SPEED,FROM (m/s, degrees from north), got {text!r}") from None
    if not (math.isfinite(speed) and 0 <= speed <= 100 and math.isfinite(direction) and -360 <= direction <= 360):
        raise argparse.ArgumentTypeError(f"expected a speed in [0, 100] m/s and a direction in [-360, 360] degrees, "
                                         f"got {text!r}")
    return speed, direction


def flight_time_text(seconds: float) -> str:
    """``1 h 05 min 12 s`` or ``38 min 07 s``."""
    seconds = int(round(seconds))
    hours, rest = divmod(seconds, 3600)
    minutes, seconds = divmod(rest, 60)
    return (f"{hours} h {minutes:02d} min {seconds:02d} s" if hours else f"{minutes} min {seconds:02d} s")


def mission_airspeed(args) -> float:
    """The airspeed a command's missions and flight times take: --airspeed, else the
    --aircraft's, else the default."""
    from ..formats.autopilots import DEFAULT_AIRSPEED

    airspeed = getattr(args, "airspeed", None)
    if airspeed is not None:
        return float(airspeed)
    envelope = _envelope(args)
    return envelope.airspeed_mps if envelope is not None else DEFAULT_AIRSPEED


def endurance_exceeded(args, mission) -> bool:
    """Whether the mission's flight time (in --wind where given) is longer than --endurance; says
    so in one line (the caller writes nothing and exits 1)."""
    endurance = getattr(args, "endurance", None)
    if endurance is None or mission is None:
        return False
    wind = getattr(args, "mission_wind", None)
    seconds = mission.flight_time(wind)
    if seconds <= endurance * 60.0:
        return False
    print(f"uavplan: the mission flies {flight_time_text(seconds)} at {mission.options.airspeed:g} m/s"
          f"{_wind_words(wind)}, longer than --endurance {endurance:g} min: nothing written", file=sys.stderr,
          flush=True)
    return True


def _wind_words(wind) -> str:
    return f" in a {wind[0]:g} m/s wind from {wind[1]:g} degrees" if wind and wind[0] else ""


def check_exports(args, instance) -> None:
    """The exports asked for can be made: known types, an origin, a sensible tolerance."""
    from ..formats.missions import mission_format

    exports = getattr(args, "export", None) or []
    if not exports:
        return

    option = getattr(args, "export_option", "--export")  # uavplan export names its missions --out
    for path in exports:
        if path == "-":
            raise UavplanError(f"{option} needs a file path (its extension names the format)")
        mission_format(path)
    from ..formats.autopilots import MAX_ARC_TOLERANCE

    tolerance = args.arc_tolerance
    if not (math.isfinite(tolerance) and 0 < tolerance <= MAX_ARC_TOLERANCE):
        raise UavplanError(f"--arc-tolerance must be a positive number of metres (at most "
                           f"{MAX_ARC_TOLERANCE / 1000:,.0f} km), got {tolerance:g}")
    mission_request(args)
    if instance is not None and instance.origin is None:
        raise UavplanError(f"{option} needs the field's place on the Earth: give --origin LAT,LON[,ALT] "
                           "(or a '# origin:' comment in the field file)")


def route_too_unlikely(args, instance, route, probability: float | None = None) -> bool:
    """Whether ``route`` (None: no feasible route) falls below ``--min-success``; says so in one
    line. The caller then writes nothing and exits 1. ``probability``: the route's, where the
    caller knows it (else it is evaluated)."""
    floor = getattr(args, "min_success", None)
    if floor is None:
        return False
    probability = _success_probability(instance, route, probability)
    if probability is not None and probability >= floor:
        return False
    reached = "no feasible route" if probability is None else f"the route's success probability is {probability:.6f}"
    print(f"uavplan: {reached}, below --min-success {floor:g}: nothing written ({_safer_commands(args)})",
          file=sys.stderr, flush=True)
    return True


def _success_probability(instance, route, known: float | None = None) -> float | None:
    """The success probability of a feasible ``route`` (None for no route): ``known`` where the
    caller has it from its solve or evaluation, else evaluated here."""
    if not route:
        return None
    if known is not None:
        return float(known)
    if not instance.has_unreliable:
        return 1.0
    from ..route import evaluate_route

    evaluation = evaluate_route(instance, route)
    return float(evaluation.success_probability) if evaluation.feasible else None


def _safer_commands(args) -> str:
    field = getattr(args, "file", None) or "FIELD"
    return (f"uavplan solve {field} --objective robust gives a route that arrives whatever the unreliable points do; "
            f"uavplan solve {field} --objective adaptive the best recourse, straight legs")


def build_exports(args, instance, route):
    """The mission of ``route`` the --export files will hold, built (and checked against the
    autopilot's limits) before any output is written; None when nothing is to be exported."""
    exports = getattr(args, "export", None) or []
    if not exports or not route:
        return None
    from ..formats.missions import build_mission

    return build_mission(instance, route, instance.origin, options=mission_request(args))


def write_exports(args, instance, route, probability: float | None = None, mission=None) -> None:
    """Write each --export mission of ``route`` (``mission``: built by :func:`build_exports`)
    and say what its heights are and what completing it changed; a route that may not arrive
    (unreliable corrections failing) is written with one warning line (``probability``: the
    route's, where the caller knows it)."""
    exports = getattr(args, "export", None) or []
    if not exports:
        return
    if not route:
        say(args, f"the route is not feasible, so {', '.join(exports)} {'was' if len(exports) == 1 else 'were'} "
                  f"not written (a mission is only written for a route that keeps the errors within bounds)")
        return
    from ..formats.missions import write_mission

    mission = mission if mission is not None else build_exports(args, instance, route)
    for path in exports:
        write_mission(path, mission)
        wrote(args, path)
    from ..formats.autopilots import DEPRECATED_AUTOPILOTS

    if mission.options.autopilot in DEPRECATED_AUTOPILOTS:
        say(args, f"note: {DEPRECATED_AUTOPILOTS[mission.options.autopilot]}")
    say(args, f"mission: {mission.summary()}")
    for change in mission.changes:
        say(args, f"mission ({mission.options.autopilot}): {change}")
    wind = getattr(args, "mission_wind", None)
    timing = f"flight time {flight_time_text(mission.flight_time())} at {mission.options.airspeed:g} m/s"
    if wind and wind[0]:
        timing += f", {flight_time_text(mission.flight_time(wind))}{_wind_words(wind)}"
    say(args, f"mission: {timing} ({mission.flown_length / 1000:,.1f} km, take-off and landing included)")
    radius = mission.options.acceptance_radius
    if mission.options.profile.honours_acceptance_radius and instance.tracking_margin < 2.0 * radius:
        say(args, f"warning: the tracking margin ({instance.tracking_margin:g} m) is less than twice the acceptance "
                  f"radius ({radius:g} m): a waypoint passed {radius:g} m off makes its legs up to {2 * radius:g} m "
                  f"longer than planned (--tracking-margin {2 * radius:g}; docs/missions.md)")
    probability = _success_probability(instance, route, probability)
    if probability is not None and probability < 1.0:
        say(args, f"warning: this mission arrives with probability {probability:.6f} (unreliable corrections may "
                  f"fail); {_safer_commands(args)}")


def output_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("output")
    group.add_argument("--json", metavar="FILE", help="write the result as JSON to FILE; '-' prints only JSON on stdout")
    group.add_argument("--xlsx", metavar="FILE", help="write the route table as a workbook in the competition's shape")


_METAHEURISTIC_SETTINGS = ("generations", "population", "pool_size", "crossover_probability", "mutation_probability",
                           "time_limit")


def metaheuristic_options(parser: argparse.ArgumentParser, seed_help: str = "seed of the run (default 0)",
                          seed_default: int | None = 0, seed: bool = True) -> None:
    group = parser.add_argument_group("solver settings (GAVNS / GA flags with the paper's defaults; --set for any "
                                      "setting of any solver)")
    if seed:
        group.add_argument("--seed", metavar="S", type=seed_number, default=seed_default, help=seed_help)
    group.add_argument("--generations", metavar="N", type=int, help="generations (default 500)")
    group.add_argument("--population", metavar="N", type=int, help="population size (default 100)")
    group.add_argument("--pool-size", metavar="N", type=int, help="mating pool size (default 100)")
    group.add_argument("--crossover-probability", metavar="P", type=float, help="Pc (default 0.8)")
    group.add_argument("--mutation-probability", metavar="P", type=float, help="Pm (default 0.25)")
    group.add_argument("--time-limit", metavar="SECONDS", type=seconds_number,
                       help="stop each run after the generation that passes SECONDS (the result says so; a run "
                            "stopped on time is not reproducible from its seed)")
    group.add_argument("--set", metavar="NAME=VALUE", action="append", default=[], dest="set_settings",
                       help="any setting of the solver's config (uavplan solvers NAME lists them with defaults, "
                            "ranges and meaning), e.g. --set vns_moves=best-block --set elitism=4; repeatable; "
                            "values are read as JSON (numbers, true/false, lists), else as text")


def _setting_value(text: str):
    import json

    try:
        return json.loads(text)
    except ValueError:
        return text


def set_settings(values: Sequence[str]) -> dict:
    """``NAME=VALUE`` settings of ``--set`` (checked against each solver's config later).

    Raises
    ------
    UavplanError
        A value without ``=`` or a name given twice.
    """
    settings: dict = {}
    for item in values or ():
        name, equals, value = item.partition("=")
        name = name.strip().replace("-", "_")
        if not equals or not name:
            raise UavplanError(f"--set needs NAME=VALUE, got {item!r} (e.g. --set vns_moves=best-block)")
        if name in settings:
            raise UavplanError(f"--set gives {name} twice")
        settings[name] = _setting_value(value.strip())
    return settings


def metaheuristic_settings(args) -> dict:
    """The solver settings given on the command line: the GA/GAVNS flags and every ``--set``
    (the others keep their defaults).

    Raises
    ------
    UavplanError
        A setting given both as a flag and with ``--set``, or a malformed ``--set``.
    """
    flags = {name: getattr(args, name) for name in _METAHEURISTIC_SETTINGS if getattr(args, name, None) is not None}
    extra = set_settings(getattr(args, "set_settings", None) or ())
    for name in extra:
        if name in flags:
            raise UavplanError(f"{name} is given twice: as --{name.replace('_', '-')} and as --set {name}=...")
    if "objective" in extra:
        raise UavplanError("--set objective=... : give --objective instead")
    return {**flags, **extra}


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


@dataclass(frozen=True)
class FieldRequest:
    """The field a command works on, as its arguments ask for it: parsed and checked once, at
    the edge (nothing after reads the argparse namespace for it).

    ``file`` None is the embedded generated field; ``limits`` None the file's own; ``origin``
    None the file's (or none); ``altitude`` None the default frame.
    """

    file: str | None
    limits: Any
    flight: FlightModel
    reliability: Reliability
    origin: Any = None
    altitude: str | None = None

    @classmethod
    def from_args(cls, args) -> "FieldRequest":
        """The request of a command's arguments."""
        from ..errors import InstanceError

        limits = _limits(args)
        envelope = _envelope(args)
        radius = _given(args, "turn_radius", envelope)
        if not (math.isfinite(radius) and 0 <= radius <= MAX_TURN_RADIUS):
            raise UavplanError(f"--turn-radius must be a non-negative number of metres (at most "
                               f"{MAX_TURN_RADIUS / 1000:,.0f} km), got {radius:g}")
        margin = _given(args, "tracking_margin", envelope)
        if not (math.isfinite(margin) and 0 <= margin <= MAX_TRACKING_MARGIN):
            raise UavplanError(f"--tracking-margin must be a non-negative number of metres (at most "
                               f"{MAX_TRACKING_MARGIN / 1000:,.0f} km), got {margin:g}")
        climb, descent = _given(args, "max_climb", envelope), _given(args, "max_descent", envelope)
        for option, value in (("--max-climb", climb), ("--max-descent", descent)):
            if value is not None and not (math.isfinite(value) and 0 < value < 90):
                raise UavplanError(f"{option} must be a flight-path angle in degrees above 0 and below 90, got "
                                   f"{value:g}")
        if envelope is not None:
            problem = envelope_problem(envelope, radius, climb, descent, given=True)
            if problem:
                raise UavplanError(problem)
        heading = parse_triple(getattr(args, "initial_heading", None), "--initial-heading", "three numbers X,Y,Z")
        try:
            flight = FlightModel(radius, heading, bool(getattr(args, "approximate_turns", False)), margin, climb,
                                 descent)
            reliability = Reliability(_given(args, "p_success"), _given(args, "fail_residual"))
        except InstanceError as error:
            raise UavplanError(str(error)) from None
        origin, altitude = getattr(args, "origin", None), getattr(args, "altitude", None)
        if origin is not None:
            from ..geodesy import parse_origin

            origin = parse_origin(origin, altitude or "tangent")
        return cls(getattr(args, "file", None), limits, flight, reliability, origin, altitude)

    def with_flight(self, flight: FlightModel) -> "FieldRequest":
        """The same request flown in ``flight``."""
        from dataclasses import replace

        return replace(self, flight=flight)


def envelope_problem(envelope, radius: float, climb, descent, given: bool = False) -> str | None:
    """Why an aircraft cannot fly a flight model of ``radius`` and these climb and descent
    limits (None: it can): a tighter turn or a steeper climb than its envelope. ``given``: the
    values are flags given beside --aircraft (the message names them)."""
    name = f"the {envelope.name}"
    if radius < envelope.turn_radius_m:
        what = f"--turn-radius {radius:g}" if given else f"a turning radius of {radius:g} m"
        return f"{what} is below {name}'s turning radius {envelope.turn_radius_m:g} m: it cannot fly such turns"
    for option, value, limit, verb in (("--max-climb", climb, envelope.max_climb_deg, "climb"),
                                       ("--max-descent", descent, envelope.max_descent_deg, "descend")):
        if value is None or value > limit:
            what = (f"{option} {value:g}" if given else f"a {verb} limit of {value:g} degrees") if value is not None \
                else f"no {verb} limit"
            return f"{what}: {name} cannot {verb} more steeply than {limit:g} degrees"
    return None


def envelope_notes(args, instance, route) -> None:
    """With --aircraft: a warning when ``route`` flies outside the aircraft's altitude band."""
    envelope = _envelope(args)
    if envelope is None or not route:
        return
    heights = instance.coordinates[[instance.index_of(point) for point in route], 2]
    outside = envelope.heights_outside(heights)
    if outside:
        low, high = envelope.altitude_band_m
        say(args, f"warning: the route flies at {min(outside):,.0f} to {max(outside):,.0f} m, outside the "
                  f"{envelope.name}'s measured band of {low:,.0f} to {high:,.0f} m (uavplan aircraft)")


def check_envelope(args, instance) -> None:
    """With --aircraft on a command that reads a saved result: the result's flight model is one
    the aircraft can fly (its turns no tighter, its climbs no steeper, its margin no smaller).

    Raises
    ------
    UavplanError
        One line saying what the aircraft cannot fly, and how to plan for it.
    """
    envelope = _envelope(args)
    if envelope is None:
        return
    flight = instance.flight
    problem = envelope_problem(envelope, flight.turn_radius, flight.max_climb, flight.max_descent)
    if problem is None and flight.tracking_margin < envelope.tracking_margin_m:
        problem = (f"a tracking margin of {flight.tracking_margin:g} m is less than the {envelope.tracking_margin_m:g} "
                   f"m the {envelope.name}'s flights need")
    if problem:
        raise UavplanError(f"--aircraft {envelope.name}: the result was planned with {problem}; plan for it with "
                           f"uavplan solve ... --aircraft {envelope.name}")


def _envelope(args):
    """The aircraft ``--aircraft`` names (:mod:`uavplan.aircraft`), or None."""
    name = getattr(args, "aircraft", None)
    if name is None:
        return None
    from ..aircraft import aircraft

    try:
        return aircraft(name)
    except UavplanError as error:
        raise UavplanError(f"--aircraft: {error}") from None


def _given(args, name: str, envelope=None):
    """A model option as given, else the aircraft's (``envelope``), else its default
    (:data:`MODEL_DEFAULTS`)."""
    value = getattr(args, name, None)
    if value is not None:
        return value
    if envelope is not None and name in envelope.flight_options():
        return envelope.flight_options()[name]
    return MODEL_DEFAULTS[name]


def field_options_checked(args) -> FieldRequest:
    """The field the arguments ask for, every option checked: bad options are reported before
    anything is loaded or compiled."""
    return FieldRequest.from_args(args)


def _read_standard_input(limits, origin=None, altitude=None):
    from ..formats import load_instance_bytes
    from ..formats.files import MAX_FILE_BYTES

    if sys.stdin is None or sys.stdin.isatty():
        raise UavplanError("FILE is -, but standard input is a terminal; pipe a field into it (< field.csv)")
    data = sys.stdin.buffer.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise UavplanError(f"<stdin>: larger than {MAX_FILE_BYTES:,} bytes, the most a field file may hold")
    instance = load_instance_bytes(data, limits, source="<stdin>", origin=origin, altitude=altitude)
    return instance.with_options(name="stdin")


def load_field(args, request: FieldRequest | None = None) -> tuple:
    """The instance the arguments (or ``request``) name, and the name of its limits' preset
    (or custom)."""
    request = request or FieldRequest.from_args(args)
    limits, origin, altitude = request.limits, request.origin, request.altitude
    if request.file == "-":
        instance = _read_standard_input(limits, origin, altitude)
    elif request.file:
        from ..formats import load_instance
        from ..library import library_field

        instance = library_field(request.file)  # a benchmark library name (small-box100-u24-s1 ...)
        if instance is None:
            instance = load_instance(request.file, limits, origin=origin, altitude=altitude)
        else:
            if limits is not None:
                instance = instance.with_options(limits=limits)
            if origin is not None:
                instance = instance.with_options(origin=origin)
    else:
        from ..experiments.generate import default_instance

        instance = default_instance()
        if limits is not None:
            instance = instance.with_options(limits=limits)
        if origin is not None:
            instance = instance.with_options(origin=origin)
    instance = instance.with_flight(request.flight).with_reliability(request.reliability)
    if instance.limits_origin == "assumed":
        say(args, f"note: {request.file if request.file != '-' else 'standard input'} does not say which limits apply; "
                  f"using {instance.preset} (choose with --preset NAME or --limits A1,A2,B1,B2,THETA,DELTA)")
    return instance, instance.preset


def check_fits(config, instance) -> None:
    """Refuse settings too large for this field (a GA population beyond the memory limit) before
    any work, so the refusal is the only line printed."""
    from ..config import GAConfig

    if isinstance(config, GAConfig):  # the GA's module is imported only for a GA
        from ..solvers.heuristics.ga import check_memory

        check_memory(config, instance.n)


def check_output_paths(args, inputs: Sequence = ()) -> None:
    """Every output the arguments name can be written (before any work starts)."""
    from ..formats.safe_write import check_outputs

    option = getattr(args, "export_option", "--export")
    outputs = [(option, path) for path in getattr(args, "export", None) or [] if path != "-"]
    if getattr(args, "json", None) and args.json != "-":
        outputs.append(("--json", args.json))
    if getattr(args, "xlsx", None) == "-":
        raise UavplanError("--xlsx needs a file path")
    if getattr(args, "xlsx", None):
        outputs.append(("--xlsx", args.xlsx))
    check_outputs(outputs, inputs=[item for item in inputs if item and item != "-"])


def write_outputs(args, instance, data, routes) -> None:
    from ..formats import dumps, write_json, write_route_workbook

    if args.json and args.json != "-":
        write_json(args.json, data)
        wrote(args, args.json)
    if args.xlsx and routes:
        write_route_workbook(args.xlsx, instance, routes)
        wrote(args, args.xlsx)
    if args.json == "-":
        sys.stdout.write(dumps(data) + "\n")


def workbook_routes(result) -> list[tuple[str, Sequence[int]]]:
    if not result.feasible:
        return []
    if result.front:
        return [(f"front {k} ({entry.corrections} corr)", entry.route) for k, entry in enumerate(result.front, 1)]
    return [(f"{result.algorithm} {result.objective}", result.route)]
