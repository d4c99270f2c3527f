"""Compiling the numba kernels ahead of a first run, in parallel, and saying so.

Only the kernels not yet in the compiled core (``uavplan._core``, built at install time) are
numba's: the GA's (construction, evaluation and mutation, and the variable neighbourhood
search).

numba compiles a kernel the first time it is called and caches the machine code on disk, so
only the first run of each kind of solve pays. The kernels fall into groups (:data:`GROUPS`);
each group is warmed by calling its kernels on a tiny field, in exactly the types the solvers
use, so the cached code is the code the real run loads. On a cold start :func:`prepare`
prints one line saying what compiles, and splits the cold groups between this process and
one helper process (``python -m uavplan.solvers.warmup GROUP ...``): two cores compile at
once.

Examples
--------
>>> from uavplan.solvers.warmup import GROUPS, groups_for
>>> groups_for("exact", "length", "straight")
()
>>> groups_for("exact", "length", "turning")
()
>>> groups_for("exact", "reliability", "straight")
()
>>> groups_for("gavns", "length", "straight")
('construction', 'evaluation', 'vns')
>>> groups_for("adaptive", "adaptive", "straight")
()
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from dataclasses import dataclass
from typing import Callable, Iterable, Sequence

import numpy as np

__all__ = ["GROUPS", "Group", "groups_for", "cold_groups", "warm", "prepare"]


@dataclass(frozen=True)
class Group:
    """Kernels compiled together: a function returning them (it imports them), a warm-up, an
    estimate of the compile time (seconds on a 2-core machine, for splitting the work)."""

    kernels: Callable[[], tuple]
    warm: Callable[[], None]
    cost: float
    summary: str


# -- a tiny field whose kernel bundle has the real types ------------------------------------------

def _tiny(radius: float = 0.0):
    """A 30-point field with unreliable points; its candidate legs come from numpy, so that
    warming a group compiles no other group's kernels."""
    from ..flight import CandidateLegs
    from ..instance import KIND_A, KIND_B, KIND_H, KIND_V, PRESETS, Instance
    from .field import _legs_cache, field_arrays

    rng = np.random.default_rng(7)
    points = rng.uniform(0, 1, size=(28, 3)) * np.array([30_000.0, 8_000.0, 2_000.0])
    coordinates = np.vstack([[0.0, 4_000.0, 1_000.0], points, [30_000.0, 4_000.0, 1_000.0]])
    kinds = np.concatenate([[KIND_A], np.where(np.arange(28) % 2 == 0, KIND_V, KIND_H), [KIND_B]])
    instance = Instance(coordinates, kinds, np.arange(30) % 3 == 1, np.arange(30), PRESETS["gmcm2019-1"],
                        name="warm-up", turn_radius=radius)
    radii = np.array([instance.limits.leg_radius(kind) for kind in range(4)])[instance.kinds]
    chords = np.sqrt(((coordinates[None, :, :] - coordinates[:, None, :]) ** 2).sum(axis=2))
    usable = (chords <= radii[None, :]) & ~np.eye(30, dtype=bool)
    usable[:, instance.kinds == KIND_A] = False
    usable[instance.kinds == KIND_B, :] = False
    rows, columns = np.nonzero(usable)
    backward = np.lexsort((rows, columns))
    indptr = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=30))]).astype(np.int64)
    reverse_indptr = np.concatenate([[0], np.cumsum(np.bincount(columns, minlength=30))]).astype(np.int64)
    legs = CandidateLegs(indptr, columns.astype(np.int64), chords[rows, columns].copy(), reverse_indptr,
                         rows[backward].astype(np.int64), chords[rows, columns][backward].copy())
    _legs_cache(instance.coordinates)[(instance.kinds.tobytes(), instance.limits.as_tuple(), 0.0, "auto")] = legs
    return instance, field_arrays(instance)


# -- warm-ups, one per group ---------------------------------------------------------------------

def _warm_construction() -> None:
    from .heuristics import construction, encoding, operators

    instance, field = _tiny()
    rng = np.random.default_rng(0)
    population = construction.initial_population(field, rng, 4, 0)
    operators.reselect_mutation(field, rng, population[0])
    route = np.empty(instance.n + 2, np.int64)
    count = encoding.decode(field, population[1], route)
    encoding.route_to_genes(field, route[:count].copy(), count, population[1])


def _warm_evaluation() -> None:
    from ..objectives import EVALUATION_DISTRIBUTION, EVALUATION_NOMINAL
    from .heuristics import encoding

    instance, field = _tiny()
    population = np.zeros((4, instance.n), dtype=np.uint8)  # the construction's dtype, without compiling it
    population[:, instance.a_index] = population[:, instance.b_index] = 1
    for mode in (EVALUATION_NOMINAL, EVALUATION_DISTRIBUTION):
        encoding.evaluate_population(field, mode, 1e7, population)


def _warm_vns() -> None:
    from ..objectives import EVALUATION_NOMINAL
    from .heuristics.neighbourhoods import PAPER, shapes
    from .heuristics.vns import vns_improve

    instance, field = _tiny()
    route = np.empty(instance.n + 2, np.int64)
    route[0], route[1] = instance.a_index, instance.b_index
    vns_improve(field, EVALUATION_NOMINAL, 1e7, route, 2, shapes(PAPER))


# -- the kernels of each group (imported when asked) -------------------------------------------------

def _construction_kernels() -> tuple:
    from .heuristics.construction import construct_individual
    from .heuristics.operators import reselect_mutation

    return (construct_individual, reselect_mutation)


def _evaluation_kernels() -> tuple:
    from .heuristics.encoding import evaluate_population

    return (evaluate_population,)


def _vns_kernels() -> tuple:
    from .heuristics.vns import vns_improve

    return (vns_improve,)


#: The kernel groups, each with what it compiles.
GROUPS: dict[str, Group] = {
    # costs: seconds measured alone in a fresh process with an empty cache (each includes the
    # shared primitives, which whichever group comes first compiles)
    # the GA's kernels in two groups that two processes can compile at once: construction and
    # mutation, and evaluation (which vns compiles too when it comes first); the costs above
    # only split the work between the two processes
    "construction": Group(_construction_kernels, _warm_construction, 7.0, "GA construction and mutation"),
    "evaluation": Group(_evaluation_kernels, _warm_evaluation, 2.5, "GA evaluation"),
    "vns": Group(_vns_kernels, _warm_vns, 5.0, "variable neighbourhood search"),
}


def groups_for(algorithm: str, objective: str, flight_model: str, generated: bool = False) -> tuple[str, ...]:
    """The numba kernel groups a solve of ``algorithm`` for ``objective`` in ``flight_model``
    needs, as the registry declares them (the compiled core's groups, and ``generated``'s
    feasibility check, which runs the compiled label setting, need none). A solve the registry
    refuses needs none."""
    from ..errors import ConfigError
    from .registry import solver

    names = []
    try:
        names += solver(algorithm).method_for(objective, flight_model).kernels
    except ConfigError:
        pass  # the solve itself says why
    # The compiled core's kernels (legs, labels, bound, branch, turns, front, turnfront,
    # adaptive) need no warming: only numba's groups.
    return tuple(name for name in dict.fromkeys(names) if name in GROUPS)


def _cached(dispatcher) -> bool:
    try:
        return bool(dispatcher._cache._cache_file._load_index())
    except Exception:  # a numba without this layout: assume compiled (no announcement, no helper)
        return True


def cold_groups(groups: Iterable[str]) -> list[str]:
    """The groups whose kernels are not in numba's cache yet (or whose cache is stale)."""
    return [name for name in groups if not all(_cached(kernel) for kernel in GROUPS[name].kernels())]


def warm(groups: Iterable[str]) -> None:
    """Compile ``groups`` in this process (loads them from the cache when compiled)."""
    for name in groups:
        GROUPS[name].warm()


def _split(cold: Sequence[str]) -> tuple[list[str], list[str]]:
    """Greedy halves of equal estimated cost: (this process, the helper)."""
    mine, theirs, mine_cost, their_cost = [], [], 0.0, 0.0
    for name in sorted(cold, key=lambda item: -GROUPS[item].cost):
        if mine_cost <= their_cost:
            mine.append(name)
            mine_cost += GROUPS[name].cost
        else:
            theirs.append(name)
            their_cost += GROUPS[name].cost
    return mine, theirs


def _cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def prepare(groups: Iterable[str], announce: Callable[[str], None] | None = None) -> float:
    """Compile the cold ones of ``groups`` before the real work, two processes at once where
    two cores are free; ``announce`` gets one line first. Returns the seconds spent."""
    cold = cold_groups(groups)
    if not cold:
        return 0.0
    start = time.perf_counter()
    estimate = sum(GROUPS[name].cost for name in cold)
    parallel = len(cold) > 1 and _cores() > 1
    if announce is not None:
        what = ", ".join(GROUPS[name].summary for name in cold)
        seconds = max(GROUPS[name].cost for name in cold) if parallel else estimate
        announce(f"first run: compiling the numba kernels for {what} (about {seconds:.0f} s; cached for later runs)")
    mine, theirs = _split(cold) if parallel else (list(cold), [])
    helper = None
    if theirs:
        try:
            helper = subprocess.Popen([sys.executable, "-m", "uavplan.solvers.warmup", f"--parent={os.getpid()}",
                                       *theirs],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        except OSError:
            mine += theirs  # no helper: compile everything here
    try:
        warm(mine)
        if helper is not None:
            helper.wait()
    finally:
        if helper is not None and helper.poll() is None:  # interrupted: the helper goes too
            helper.kill()
            helper.wait()
    return time.perf_counter() - start


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m uavplan.solvers.warmup [--parent=PID] [GROUP...]``: compile kernel groups
    (all by default); with ``--parent``, end when that process does."""
    names = list(sys.argv[1:] if argv is None else argv)
    parents = [name for name in names if name.startswith("--parent=")]
    if parents:
        from ..processes import die_with_parent

        die_with_parent(int(parents[-1].partition("=")[2]))
        names = [name for name in names if name not in parents]
    unknown = [name for name in names if name not in GROUPS]
    if unknown:
        print(f"unknown kernel group {unknown[0]!r} (known: {', '.join(GROUPS)})", file=sys.stderr)
        return 2
    warm(names or list(GROUPS))
    return 0


if __name__ == "__main__":
    sys.exit(main())
