"""An adaptive policy flown: each unreliable correction's outcome drawn, a failure handed over to
its continuation in flight, and the flown route re-checked.

A policy (:mod:`uavplan.policy`) is flown as an operator flies it
(docs/missions.md, "What a failure is, in flight"): one mission at a time, the next one asked
for when a correction fails. :func:`fly_policy` flies one such flight in JSBSim:

1. The nominal mission's path from A (:func:`uavplan.formats.contingency.continuation_mission`
   with no outcome) is flown.
2. When the aircraft reaches an unreliable point of the path it flies (its progress along the
   path passes the point's waypoint), the correction's outcome is drawn: success with the
   field's probability ``p``, from the flight's generator.
3. After a failure at q, the aircraft flies on along its path for ``reaction`` seconds (the
   time to see the failure and upload the next mission); then the continuation for the
   outcomes so far replaces the path, from where the aircraft is to the continuation's first
   waypoint, and on to B. Where the policy gives up after the failure, the flight ends there
   and does not arrive.
4. At B the flown track is re-checked along the route actually flown
   (:func:`.check.check_flight`), each failed correction leaving ``min(e, r)``: the flight
   arrives when every check holds on the track.

:func:`fly_policy_flights` flies many, each with its own generator spawned from one seed
(``numpy.random.SeedSequence``), in parallel processes or on a Dask cluster; the report is the
same however they were run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ConfigError
from ..instance import Instance
from .aircraft import FlightSettings, fly_path
from .check import FlightCheck, check_flight
from .guidance import PathFollower

__all__ = ["PolicyFlight", "PolicyFlights", "fly_policy", "fly_policy_flights"]


@dataclass(frozen=True)
class PolicyFlight:
    """One flight of a policy: the outcomes drawn, the route flown, its check."""

    number: int
    outcomes: tuple[tuple[int, bool], ...]  # (point, succeeded), in flight order
    route: tuple[int, ...]  # the points flown, A to B (or to where the policy gave up)
    failures: tuple[int, ...]
    takeover_m: tuple[float, ...]  # metres flown past each failed point before its continuation took over
    gave_up: bool
    status: str  # the flight's: finished, stopped (the policy gave up), time limit, lost
    seconds: float
    check: FlightCheck | None

    @property
    def arrived(self) -> bool:
        """Whether the flight reached B with every check kept on the flown track."""
        return not self.gave_up and self.status == "finished" and self.check is not None and self.check.feasible

    @property
    def flown_length_m(self) -> float:
        return self.check.flown_length_m if self.check is not None else math.nan

    def as_dict(self) -> dict:
        from ..formats.contingency import outcomes_text

        return {"flight": self.number, "arrived": self.arrived, "outcomes": outcomes_text(self.outcomes),
                "route": list(self.route), "failures": list(self.failures), "takeover_m": list(self.takeover_m),
                "gave_up": self.gave_up, "status": self.status, "seconds": self.seconds,
                "flown_length_m": None if self.check is None else self.check.flown_length_m,
                "planned_length_m": None if self.check is None else self.check.planned_length_m,
                "violation": None if self.check is None else self.check.violation,
                "worst_pass_m": None if self.check is None else self.check.worst_pass_m}


class _Mission:
    """One mission of the flight: its path from where the aircraft takes it over, and the
    unreliable points on it with the progress at which each is reached."""

    def __init__(self, instance: Instance, root, outcomes, options, settings: FlightSettings,
                 position: np.ndarray | None):
        from ..formats.contingency import continuation_mission

        self.branch, mission = continuation_mission(instance, root, outcomes, options)
        first, b_point = mission.span
        local = np.array([point.local for point in mission.points], dtype=float)
        if mission.continuation:  # past the failed point: from where the aircraft is
            path = np.vstack([position[None, :], local[1:b_point + 1]])
        else:
            path = local[first:b_point + 1]
        self.follower = PathFollower(path, settings.law)
        self.rows = mission.evaluation.rows  # the plan's rows, from A or from the failed point
        nodes = dict(zip(self.branch.route, self.branch.nodes))
        skip = 1 if mission.continuation else 0
        ahead = [row for row in self.rows[skip:] if row.unreliable]
        coordinates = instance.coordinates[[instance.index_of(row.id) for row in ahead]]
        reached = self.follower.vertex_progress(coordinates) if ahead else np.zeros(0)
        self.targets = [(row.id, float(at), nodes[row.id].failure is not None) for row, at in zip(ahead, reached)]
        self.route_points = [(row.id, coordinates_of(instance, row.id)) for row in self.rows[skip:]]


def coordinates_of(instance: Instance, point: int) -> np.ndarray:
    return instance.coordinates[instance.index_of(point)]


def fly_policy(instance: Instance, root, settings: FlightSettings, rng: np.random.Generator, reaction: float = 0.0,
               capture_radius: float = 50.0, options=None, number: int = 0) -> PolicyFlight:
    """One flight of ``root`` (a :class:`uavplan.policy.PolicyNode` at A) in JSBSim (see the
    module): outcomes drawn from ``rng``, continuations taking over ``reaction`` seconds after
    each failure.

    Raises
    ------
    ConfigError
        A field without an origin, or a reaction time or capture radius out of range.
    """
    from ..formats.autopilots import MissionOptions

    if instance.origin is None:
        raise ConfigError("a policy's flight needs the field's place on the Earth: give --origin LAT,LON[,ALT]")
    if not (math.isfinite(reaction) and 0.0 <= reaction <= 600.0):
        raise ConfigError(f"--reaction must be 0 to 600 seconds, got {reaction!r}")
    if not (math.isfinite(capture_radius) and capture_radius > 0):
        raise ConfigError(f"--capture-radius must be a positive number of metres, got {capture_radius!r}")
    options = options or MissionOptions()
    p = float(instance.p_success)
    outcomes: list[tuple[int, bool]] = []
    current = _Mission(instance, root, [], options, settings, None)
    # The route flown so far: (point, planned leg, global progress of its waypoint).
    flown: list[tuple[int, float, float]] = []
    state = {"mission": current, "offset": 0.0, "next": 0, "failed_at": None, "gave_up": False, "takeover": []}

    def record(mission: _Mission, offset: float, upto: int | None) -> None:
        """The mission's points into the flown route, up to the ``upto``-th of them (all: None)."""
        points = mission.route_points if upto is None else mission.route_points[:upto + 1]
        reached = mission.follower.vertex_progress(np.array([xyz for _, xyz in points])) if points else []
        skip = 1 if mission.branch.continuation else 0
        for (point, _), row, at in zip(points, mission.rows[skip:], reached):
            flown.append((point, row.leg_length, offset + float(at)))

    def switch(time: float, position: np.ndarray, command):
        mission = state["mission"]
        if state["failed_at"] is None:
            while state["next"] < len(mission.targets) and command.progress_m >= mission.targets[state["next"]][1]:
                point, _, has_failure = mission.targets[state["next"]]
                state["next"] += 1
                succeeded = bool(rng.random() < p)
                outcomes.append((point, succeeded))
                if not succeeded:
                    state["failed_at"] = (time, command.progress_m, point)
                    if not has_failure:
                        state["gave_up"] = True
                        return "stop"
                    break
            if state["failed_at"] is None:
                return None
        failed_time, failed_progress, point = state["failed_at"]
        if time - failed_time < reaction:
            return None
        # The continuation takes over: the old mission's points up to the failed one are flown.
        upto = [item for item, _ in mission.route_points].index(point)
        record(mission, state["offset"], upto)
        state["takeover"].append(max(0.0, command.progress_m - failed_progress))
        state["offset"] += command.progress_m
        state["mission"] = _Mission(instance, root, outcomes, options, settings, np.asarray(position, dtype=float))
        state["next"], state["failed_at"] = 0, None
        return state["mission"].follower

    track = fly_path(current.follower.points, instance.origin, settings, switch=switch)
    mission = state["mission"]
    failures = tuple(point for point, succeeded in outcomes if not succeeded)
    if state["gave_up"]:
        upto = [item for item, _ in mission.route_points].index(failures[-1])
        record(mission, state["offset"], upto)
        route = tuple(point for point, _, _ in flown)
        return PolicyFlight(number, tuple(outcomes), route, failures, tuple(state["takeover"]), True, track.status,
                            float(track.times[-1]), None)
    record(mission, state["offset"], None)
    route = [point for point, _, _ in flown]
    positions = [k for k, point in enumerate(route) if point in failures and _failed_here(route, k, outcomes)]
    check = check_flight(instance, route, track.positions, capture_radius, [leg for _, leg, _ in flown],
                         track.progress, [at for _, _, at in flown], failures=positions)
    return PolicyFlight(number, tuple(outcomes), tuple(route), failures, tuple(state["takeover"]), False,
                        track.status, float(track.times[-1]), check)


def _failed_here(route: list[int], position: int, outcomes) -> bool:
    """Whether the visit of ``route[position]`` is one whose correction failed (a point is
    visited once on an elementary branch; a revisit policy's visits are matched in order)."""
    point = route[position]
    visit = route[:position + 1].count(point)
    results = [succeeded for item, succeeded in outcomes if item == point]
    return visit <= len(results) and not results[visit - 1]


@dataclass(frozen=True)
class PolicyFlights:
    """The report of many flights of a policy."""

    flights: tuple[PolicyFlight, ...]
    expected_length_m: float  # the policy's, given arrival (uavplan.policy.evaluate_policy)
    probability: float  # the policy's arrival probability
    seed: int
    reaction_s: float

    @property
    def arrived(self) -> int:
        return sum(flight.arrived for flight in self.flights)

    def mean_and_interval(self) -> tuple[float, float, float]:
        """The mean flown length of the arrived flights and its 95 % confidence interval
        (Student's t; the interval is the mean alone for a single flight)."""
        lengths = np.array([flight.flown_length_m for flight in self.flights if flight.arrived])
        if lengths.size == 0:
            return math.nan, math.nan, math.nan
        mean = float(lengths.mean())
        if lengths.size == 1:
            return mean, mean, mean
        from scipy.stats import t

        half = float(t.ppf(0.975, lengths.size - 1) * lengths.std(ddof=1) / math.sqrt(lengths.size))
        return mean, mean - half, mean + half

    @property
    def worst(self) -> PolicyFlight:
        """The flight that did not arrive (the first), else the longest."""
        failing = [flight for flight in self.flights if not flight.arrived]
        if failing:
            return failing[0]
        return max(self.flights, key=lambda flight: flight.flown_length_m)

    def as_dict(self) -> dict:
        mean, low, high = self.mean_and_interval()
        finite = (lambda value: value if math.isfinite(value) else None)  # noqa: E731
        return {"flights": len(self.flights), "arrived": self.arrived, "seed": self.seed, "reaction_s": self.reaction_s,
                "mean_flown_length_m": finite(mean), "confidence_95_m": [finite(low), finite(high)],
                "expected_length_m": self.expected_length_m, "policy_arrival_probability": self.probability,
                "relative_difference": finite((mean - self.expected_length_m) / self.expected_length_m),
                "worst_flight": self.worst.number, "runs": [flight.as_dict() for flight in self.flights]}


def _one(arguments) -> PolicyFlight:
    """A flight in a worker: the policy travels as its node table (a deep tree pickles badly)."""
    from ..formats.policies import policy_from_dict

    instance, table, settings, sequence, reaction, capture_radius, options, number = arguments
    outcomes, turbulence = sequence.spawn(2)
    turbulence_seed = int(turbulence.generate_state(1)[0] % (2**31))
    return fly_policy(instance, policy_from_dict(table), replace(settings, seed=turbulence_seed),
                      np.random.default_rng(outcomes), reaction, capture_radius, options, number)


def fly_policy_flights(instance: Instance, root, settings: FlightSettings, flights: int, seed: int,
                       reaction: float = 0.0, capture_radius: float = 50.0, options=None,
                       workers: int | None = None, dask: str | None = None, on_done=None) -> PolicyFlights:
    """``flights`` flights of ``root`` (see :func:`fly_policy`), flight k drawing from the k-th
    child of ``SeedSequence(seed)`` (its outcomes and its turbulence), run in ``workers`` local
    processes or on the Dask cluster ``dask``; the same report for the same seed however run.

    Raises
    ------
    ConfigError
        A number of flights outside 1 to 10,000, or a setting :func:`fly_policy` refuses.
    """
    from ..formats.policies import policy_to_dict
    from ..policy import evaluate_policy
    from ..processes import parallel_map

    if isinstance(flights, bool) or not isinstance(flights, int) or not 1 <= flights <= 10_000:
        raise ConfigError(f"--flights must be an integer from 1 to 10,000, got {flights!r}")
    if instance.origin is None:
        raise ConfigError("a policy's flight needs the field's place on the Earth: give --origin LAT,LON[,ALT]")
    evaluation = evaluate_policy(instance, root)
    table = policy_to_dict(root)
    children = np.random.SeedSequence(seed).spawn(flights)
    tasks = [(instance, table, settings, child, float(reaction), float(capture_radius), options, number + 1)
             for number, child in enumerate(children)]
    done = parallel_map(_one, tasks, workers=workers, dask=dask, on_done=on_done)
    return PolicyFlights(tuple(done), float(evaluation.expected_length), float(evaluation.probability), int(seed),
                         float(reaction))
