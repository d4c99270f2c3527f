"""Contingency missions: an adaptive policy flown as a set of mission files.

An autopilot flies one mission at a time; a policy (:mod:`uavplan.policy`) is a tree of
routes, one per outcome of the unreliable corrections. It is exported as

- the *nominal* mission: from A, every correction succeeding, to B;
- one *continuation* per decision after a failed correction: from the point whose correction
  failed, with the errors the failure leaves, along the policy's branch (every later
  correction succeeding) to B; a failure on a continuation leads to a continuation of its own;
- a *manifest* (``manifest.json`` and ``manifest.txt``) saying which file to fly after which
  outcome: for each file, the mission it continues, the point whose failed correction starts
  it, its errors there, the probability of starting it and the probability that the flight
  ends with it at B. Those last probabilities sum to the policy's arrival probability.

Every continuation is evaluated from its own error state (:func:`uavplan.route.evaluate_route`
with ``start``) and must be feasible; every mission meets the autopilot's limits.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace
from pathlib import Path

from ..errors import InstanceError
from ..instance import Instance
from .autopilots import MissionOptions

__all__ = ["Contingency", "MAX_CONTINUATIONS", "contingency_plan", "write_contingency_missions"]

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

    def as_dict(self) -> dict:
        return {"file": self.name, "after": None if self.parent is None else {
                    "mission": self.parent, "failed_correction_at": self.failed_point},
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
    from .missions import build_mission

    options = options or MissionOptions()
    nominal_route, _ = _chain(root)
    nominal = build_mission(instance, nominal_route, options=options)
    followers = replace(options, start="airborne", home=nominal.home_position)
    p, residual = instance.p_success, instance.fail_residual
    out: list[Contingency] = []
    pending = [(root, None, None, (0.0, 0.0), 1.0, nominal)]  # (node, parent, failed point, start, reach, mission)
    while pending:
        node, parent, failed_point, start, reach, mission = pending.pop(0)
        name = "nominal" if parent is None else f"continuation-{len(out):03d}"
        route, nodes = _chain(node if parent is None else node.failure, node.point if parent is not None else None)
        if mission is None:
            mission = build_mission(instance, route, options=followers, start=start)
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
                pending.append((policy_node, name, row.id, failed, survive * (1.0 - p), None))
                if len(out) + len(pending) > MAX_CONTINUATIONS:
                    raise InstanceError(f"the policy has more than {MAX_CONTINUATIONS:,} continuations; it is too "
                                        f"branched to fly from files")
            survive *= p
        out.append(Contingency(name, parent, failed_point, tuple(route), tuple(float(e) for e in start), reach,
                               survive, mission))
    return out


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
    from .safe_write import write_text

    mission_format(f"x{suffix}")
    folder = Path(folder)
    if folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
        raise InstanceError(f"--out {folder}: {'not a folder' if not folder.is_dir() else 'holds files already'}; "
                            f"give a new or empty folder for the policy's missions")
    texts = {f"{item.name}{suffix}": mission_text(item.mission, suffix) for item in plan}
    manifest = {"missions": [item.as_dict() | {"file": f"{item.name}{suffix}"} for item in plan],
                "arrival_probability": math.fsum(item.arrive for item in plan),
                "policy_arrival_probability": policy_probability,
                "how_to_fly": "fly the nominal mission; when the correction at a point fails, fly the file whose "
                              "'after' names the mission flown and that point, from where the vehicle is"}
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in texts.items():
        write_text(folder / name, text, what=str(folder / name))
        written.append(folder / name)
    write_text(folder / "manifest.json", dumps(manifest) + "\n", what=str(folder / "manifest.json"))
    write_text(folder / "manifest.txt", manifest_table(plan, suffix), what=str(folder / "manifest.txt"))
    return written + [folder / "manifest.json", folder / "manifest.txt"]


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
