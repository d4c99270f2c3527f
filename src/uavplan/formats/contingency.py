"""Contingency missions: an adaptive policy flown as a set of mission files.

An autopilot flies one mission at a time; a policy (:mod:`uavplan.policy`) is a tree of
routes, one per outcome of the unreliable corrections. It is exported as

- the *nominal* mission: from A, every correction succeeding, to B;
- one *continuation* per decision after a failed correction: from the point whose correction
  failed, with the errors the failure leaves, along the policy's branch (every later
  correction succeeding) to B; a failure on a continuation leads to a continuation of its own.
  The vehicle has passed the failed point when the failure is known, so a continuation's
  first item is the point after it: the vehicle flies there from where it is;
- a *manifest* (``manifest.json`` and ``manifest.txt``) saying which file to fly after which
  outcome: for each file, the mission it continues, the point whose failed correction starts
  it, its errors there, the probability of starting it and the probability that the flight
  ends with it at B. Those last probabilities sum to the policy's arrival probability.

Every continuation is evaluated from its own error state (:func:`uavplan.route.evaluate_route`
with ``start``) and must be feasible; every mission meets the autopilot's limits.

A tree too branched for a folder of files is flown one continuation at a time:
:func:`continuation_mission` builds the one mission to fly after the outcomes observed so far
(:func:`uavplan.policy.policy_branch`), the same mission, byte for byte, as the folder's file
for that branch. Its outcomes are spelled ``"503=fail,69=ok"`` (:func:`parse_outcomes`).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, replace
from pathlib import Path

from ..errors import InstanceError, OutputError
from ..instance import Instance
from .autopilots import MissionOptions

__all__ = ["Contingency", "MAX_CONTINUATIONS", "continuation_mission", "contingency_plan", "outcomes_text",
           "parse_outcomes", "write_contingency_missions"]

#: The most files a policy may be exported as (a policy whose tree has more failure branches
#: is refused: no operator flies from a folder of thousands of missions).
MAX_CONTINUATIONS = 999


@dataclass(frozen=True)
class Contingency:
    """One mission of a policy's set: ``name`` (the file stem), the mission it continues
    (``parent``, None for the nominal one) after the correction at ``failed_point`` fails, its
    ``route`` (ids, from the point it starts at to B), the errors it starts with, the
    probability of starting it (``reach``) and of the flight ending with it at B (``arrive``),
    and its mission."""

    name: str
    parent: str | None
    failed_point: int | None
    route: tuple[int, ...]
    start_errors: tuple[float, float]
    reach: float
    arrive: float
    mission: object
    outcomes: str = ""  # the failures that lead to it, as --outcomes spells them ("" for the nominal one)

    def as_dict(self) -> dict:
        return {"file": self.name, "after": None if self.parent is None else {
                    "mission": self.parent, "failed_correction_at": self.failed_point},
                "outcomes": self.outcomes or None,
                "route": list(self.route), "start_errors": list(self.start_errors),
                "reach_probability": self.reach, "arrive_probability": self.arrive,
                "length_m": self.mission.planned_length, "feasible": self.mission.evaluation.feasible}


def contingency_plan(instance: Instance, root, options: MissionOptions | None = None) -> list[Contingency]:
    """The policy ``root`` (a :class:`uavplan.policy.PolicyNode` at A) as its missions, the
    nominal one first, then the continuations in the order their failures come.

    Raises
    ------
    InstanceError
        A policy with more than :data:`MAX_CONTINUATIONS` continuations, a continuation that is
        not feasible from its error state (a policy that is not this field's), or a limit of
        the autopilot a mission cannot meet.
    """
    from ..policy import instance_leaving_with
    from .missions import build_mission

    options = options or MissionOptions()
    nominal_route, _ = _chain(root)
    nominal = build_mission(instance, nominal_route, options=options)
    followers = replace(options, start="airborne", home=nominal.home_position)
    p, residual = instance.p_success, instance.fail_residual
    out: list[Contingency] = []
    # (node, parent, failed point, start errors, reach, mission, failures so far, heading leaving)
    pending = [(root, None, None, (0.0, 0.0), 1.0, nominal, (), None)]
    while pending:
        node, parent, failed_point, start, reach, mission, failures, heading = pending.pop(0)
        name = "nominal" if parent is None else f"continuation-{len(out):03d}"
        route, nodes = _chain(node if parent is None else node.failure, node.point if parent is not None else None)
        if mission is None:
            mission = _continuation(instance_leaving_with(instance, heading), route, followers, start, failures)
        evaluation = mission.evaluation
        if not evaluation.feasible:
            raise InstanceError(f"the policy's {name} (after the failed correction at point {failed_point}) is not "
                                f"feasible: {evaluation.violation}; is the policy this field's?")
        survive = reach
        for position, (row, policy_node) in enumerate(zip(evaluation.rows, nodes)):
            if position == 0 and parent is not None:
                continue  # the failed point itself: its outcome is behind this mission
            if not row.unreliable or policy_node is None:
                continue
            if policy_node.failure is not None:
                failed = _after_failure(row, residual)
                passed_with = (tuple(float(value) for value in evaluation.headings[position])
                               if instance.flight.turning else None)
                pending.append((policy_node, name, row.id, failed, survive * (1.0 - p), None,
                                failures + (row.id,), passed_with))
                if len(out) + len(pending) > MAX_CONTINUATIONS:
                    raise InstanceError(f"the policy has more than {MAX_CONTINUATIONS:,} continuations; it is too "
                                        f"branched to fly from files: fly it one continuation at a time (export "
                                        f"POLICY.json --outcomes ID=fail --out NEXT.plan)")
            survive *= p
        out.append(Contingency(name, parent, failed_point, tuple(route), tuple(float(e) for e in start), reach,
                               survive, mission, outcomes_text([(point, False) for point in failures])))
    return out


def _continuation(instance: Instance, route, options: MissionOptions, start, failures):
    """The mission of a continuation: airborne, past its first point, the outcomes named."""
    from .missions import build_mission

    mission = build_mission(instance, route, options=options, start=start)
    return replace(mission, outcomes=outcomes_text([(point, False) for point in failures]))


def continuation_mission(instance: Instance, root, outcomes, options: MissionOptions | None = None):
    """The one mission to fly after ``outcomes`` (``(point, succeeded)`` pairs in flight order,
    successes optional): ``(branch, mission)``, the branch of
    :func:`uavplan.policy.policy_branch` and its mission, the nominal one when no correction
    failed, None where the policy gives up after the last failure (no flight from there
    arrives). The mission is the one :func:`contingency_plan` writes for that branch.

    Raises
    ------
    RouteError
        Outcomes that are not a branch of the policy (see :func:`uavplan.policy.policy_branch`).
    InstanceError
        A mission that is not feasible from its errors, or a limit of the autopilot it cannot
        meet.
    """
    from ..policy import policy_branch
    from .missions import build_mission

    options = options or MissionOptions()
    branch = policy_branch(instance, root, list(outcomes))
    if branch.gives_up:
        return branch, None
    if not branch.continuation:
        mission = build_mission(instance, list(branch.route), options=options)
    else:
        nominal_home = build_mission(instance, list(_chain(root)[0]), options=options).home_position \
            if options.home is None else options.home
        followers = replace(options, start="airborne", home=nominal_home)
        mission = _continuation(branch.mission_instance(instance), list(branch.route), followers,
                                branch.start_errors, branch.failures)
    if not mission.evaluation.feasible:
        raise InstanceError(f"--outcomes: the mission after them is not feasible: {mission.evaluation.violation}; is "
                            f"the policy this field's?")
    return branch, mission


def parse_outcomes(text: str) -> list[tuple[int, bool]]:
    """``"503=fail,69=ok"`` as ``[(503, False), (69, True)]``; an empty text is no outcome yet
    (the nominal mission), so that a script may pass the failures it has collected, none at
    first.

    Raises
    ------
    InstanceError
        An entry that is not ``ID=ok`` or ``ID=fail``.

    Examples
    --------
    >>> parse_outcomes("503=fail, 69=OK")
    [(503, False), (69, True)]
    >>> parse_outcomes("")
    []
    >>> outcomes_text([(503, False), (69, True)])
    '503=fail,69=ok'
    """
    if not str(text).strip():
        return []
    entries = [entry.strip() for entry in str(text).split(",")]
    out = []
    for entry in entries:
        point, equals, outcome = entry.partition("=")
        outcome = outcome.strip().lower()
        if not equals or outcome not in ("ok", "fail") or re.fullmatch(r"[0-9]{1,18}", point.strip()) is None:
            raise InstanceError(f"--outcomes: {entry!r} is not ID=ok or ID=fail")
        out.append((int(point), outcome == "ok"))
    return out


def outcomes_text(outcomes) -> str:
    """Outcomes as :func:`parse_outcomes` reads them."""
    return ",".join(f"{int(point)}={'ok' if succeeded else 'fail'}" for point, succeeded in outcomes)


def _chain(node, first: int | None = None) -> tuple[list[int], list]:
    """The route along success children from ``node`` (preceded by ``first``, a continuation's
    starting point), and the policy node of each of its points (None for ``first``)."""
    route, nodes = ([first], [None]) if first is not None else ([], [])
    seen = set(route)
    while node is not None:
        if node.point in seen:
            raise InstanceError(f"the policy revisits point {node.point} on one branch: a mission visits a point once")
        seen.add(node.point)
        route.append(int(node.point))
        nodes.append(node)
        node = node.success
    return route, nodes


def _after_failure(row, residual: float) -> tuple[float, float]:
    """The errors a failed correction at ``row``'s point leaves (its error becomes
    ``min(e, residual)``, the other is untouched)."""
    if row.kind == "V":
        return (min(row.vertical_before, residual), row.horizontal_before)
    return (row.vertical_before, min(row.horizontal_before, residual))


def write_contingency_missions(folder: str | os.PathLike, plan: list[Contingency], suffix: str = ".plan",
                               policy_probability: float | None = None) -> list[Path]:
    """Write each mission of ``plan`` into ``folder`` (which must not exist or be empty) as
    ``NAME.suffix``, with ``manifest.json`` and ``manifest.txt``; returns the paths written.

    Raises
    ------
    InstanceError
        A folder that holds files, or a path that is not a folder.
    """
    from .missions import mission_format, mission_text
    from .results import dumps
    from .safe_write import write_folder

    mission_format(f"x{suffix}")
    folder = Path(folder)
    if folder.is_symlink() and not folder.exists():
        raise OutputError(f"--out {folder}: a link to a missing path; give a new or empty folder for the policy's "
                          f"missions")
    if folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
        raise InstanceError(f"--out {folder}: {'not a folder' if not folder.is_dir() else 'holds files already'}; "
                            f"give a new or empty folder for the policy's missions")
    texts = {f"{item.name}{suffix}": mission_text(item.mission, suffix) for item in plan}
    manifest = {"missions": [item.as_dict() | {"file": f"{item.name}{suffix}"} for item in plan],
                "arrival_probability": math.fsum(item.arrive for item in plan),
                "policy_arrival_probability": policy_probability,
                "how_to_fly": "fly the nominal mission; when the correction at a point fails, fly the file whose "
                              "'after' names the mission flown and that point, from where the vehicle is"}
    texts["manifest.json"] = dumps(manifest) + "\n"
    texts["manifest.txt"] = manifest_table(plan, suffix)
    write_folder(folder, texts)
    return [folder / name for name in texts]


def manifest_table(plan: list[Contingency], suffix: str = ".plan") -> str:
    """The manifest as a readable table: which file to fly after which outcome."""
    width = max([len("fly it")] + [len(f"when the correction at {item.failed_point} fails on {item.parent}")
                                     for item in plan if item.parent is not None])
    lines = [f"{'file':<24} {'fly it':<{width}} {'starts with v, h':>18} {'P(start)':>10} {'P(end at B)':>12}"]
    for item in plan:
        when = ("first, from A" if item.parent is None
                else f"when the correction at {item.failed_point} fails on {item.parent}")
        errors = f"{item.start_errors[0]:.3f}, {item.start_errors[1]:.3f}"
        lines.append(f"{item.name + suffix:<24} {when:<{width}} {errors:>18} {item.reach:>10.6f} "
                     f"{item.arrive:>12.6f}")
    total = math.fsum(item.arrive for item in plan)
    lines.append(f"{'':<24} {'every outcome that arrives':<{width}} {'':>18} {'':>10} {total:>12.6f}")
    return "\n".join(lines) + "\n"
