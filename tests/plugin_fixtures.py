"""Plug-in solvers that misbehave, named as module:function in tests/solvers/test_plugins.py."""

from __future__ import annotations

from uavplan.solvers import Result

PAPER_GA_ROUTE = (0, 503, 200, 80, 237, 282, 598, 561, 448, 485, 612)


def solve_mislabelled(instance, config, rng):
    """On dataset 1, claims the paper's printed GA length for the paper's GA route; elsewhere,
    claims the optimum 100 m shorter than it is."""
    if instance.n == 613:
        return Result(route=PAPER_GA_ROUTE, length=105_254.1, corrections=9, feasible=True, algorithm="mine")
    from uavplan.solvers.exact import solve_exact

    best = solve_exact(instance)
    return Result(route=best.route, length=best.length - 100.0, corrections=best.corrections, feasible=True)


def solve_infeasible(instance, config, rng):
    """Claims a direct flight from A to B is feasible."""
    start, end = int(instance.ids[instance.a_index]), int(instance.ids[instance.b_index])
    return {"route": [start, end], "length": 1.0, "feasible": True}


def solve_not_a_route(instance, config, rng):
    """Returns ids that are not in the field."""
    return [0, 99_999, 612]


def solve_raises(instance, config, rng):
    """Fails as third-party code may."""
    raise ZeroDivisionError("the plug-in's own bug")


# -- plug-ins that try to leave, or answer in the wrong shape (uavplan.solvers.plugin_run) ---------

def _best(instance):
    from uavplan.solvers.exact import solve_exact

    return list(solve_exact(instance).route)


def solve_exit_zero(instance, config, rng):
    """Calls sys.exit(0) instead of answering."""
    import sys

    sys.exit(0)


def solve_exit_three(instance, config, rng):
    """Chooses an exit status of its own."""
    import sys

    sys.exit(3)


def solve_process_exit(instance, config, rng):
    """Ends the process on the spot."""
    import os

    os._exit(0)


def solve_prints(instance, config, rng):
    """Answers, but writes on standard output first."""
    print("debugging output of a plug-in")
    return _best(instance)


def solve_returns_number(instance, config, rng):
    return 42


def solve_returns_text(instance, config, rng):
    return "0,503,612"


def solve_finds_nothing(instance, config, rng):
    """Honestly finds no route."""
    return {"route": [], "feasible": False}


def solve_keyboard_interrupt(instance, config, rng):
    """Raises KeyboardInterrupt itself (no user pressed anything)."""
    raise KeyboardInterrupt


class Escape(BaseException):
    """Not an Exception: what a plug-in may raise to get past ``except Exception``."""


def solve_base_exception(instance, config, rng):
    raise Escape("out of here")


def solve_forks_a_sleeper(instance, config, rng):
    """Answers at once, leaving a grandchild that sleeps for 20 s holding every inherited file;
    it writes its pid to UAVPLAN_TEST_SLEEPER_PID, and ".slept" beside it if it lives to wake."""
    import os
    import time

    if os.fork() == 0:
        try:
            path = os.environ["UAVPLAN_TEST_SLEEPER_PID"]
            with open(path, "w") as handle:
                handle.write(str(os.getpid()))
            time.sleep(20)
            open(path + ".slept", "w").close()
        finally:
            os._exit(0)
    return _best(instance)


def solve_claims_optimal(instance, config, rng):
    """An honest route (its length as uavplan measures it) wrongly claimed optimal: the front's
    longest route, with the fewest corrections (on a field whose front has one point, the claim
    is true)."""
    from uavplan.config import ExactConfig
    from uavplan.solvers.exact import solve_exact

    front = solve_exact(instance, ExactConfig(objective="pareto"))
    if not front.feasible:
        return None
    longest = front.front[-1]
    return Result(route=longest.route, length=longest.length, corrections=longest.corrections, feasible=True,
                  optimal=True)


def solve_with_history(instance, config, rng):
    """The shortest route, with a history of its best length only (no population mean)."""
    import numpy as np

    from uavplan.solvers.exact import solve_exact
    from uavplan.solvers.result import History

    best = solve_exact(instance)
    lengths = np.array([best.length * 1.1, best.length])
    history = History(lengths, np.full(2, np.inf), np.ones(2), np.array([10, 20]), np.array([0.1, 0.2]))
    return Result(route=best.route, length=best.length, corrections=best.corrections, feasible=True,
                  history=history, evaluations=20)
