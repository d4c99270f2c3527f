"""Running the command line in-process, as the tests do."""

from __future__ import annotations

from uavplan.cli import main


def run_cli(capsys, *arguments) -> tuple[int, str, str]:
    """``uavplan ARGUMENTS`` in this process: its exit status (argparse's own exits included),
    standard output and standard error."""
    try:
        code = main([str(argument) for argument in arguments])
    except SystemExit as exit_:  # argparse's own exits (--help, usage errors)
        code = exit_.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err
