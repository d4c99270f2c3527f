"""The ``uavplan`` command line.

Every command has ``--help``. Input errors print one line ``uavplan: error: ...`` on stderr and
exit with status 2, before anything is written. The commands live in :mod:`.solving`
(solve, evaluate), :mod:`.experimenting` (compare, campaign) and :mod:`.tools` (generate,
plot, bench); each imports what it needs only when it runs, so ``--help`` is quick.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from ..errors import UavplanError
from . import experimenting, solving, tools

__all__ = ["main", "build_parser", "EXIT_INPUT_ERROR"]

EXIT_INPUT_ERROR = 2

_DESCRIPTION = """\
Plan the flight route of a UAV through a 3-D field of positioning-error correction points:
the shortest route (or fewest corrections) that keeps the accumulated vertical and horizontal
errors within the limits, proven optimal by label setting, or found by GAVNS / GA.
"""


def build_parser() -> argparse.ArgumentParser:
    from ..version import __version__

    parser = argparse.ArgumentParser(prog="uavplan", description=_DESCRIPTION,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"uavplan {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    commands.required = True
    for module in (solving, experimenting, tools):
        module.add_commands(commands)
    return parser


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
