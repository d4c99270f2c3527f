"""Competition-like fields of correction points, seeded and guaranteed feasible.

Two layouts:

- ``box`` (dense family): A and B on opposite faces of a box (default the competition's
  100 x 100 x 10 km), 100 km apart at mid-height, correction points uniform in the box.
- ``corridor`` (long family): the competition's density of points in a corridor of the
  competition's cross-section (100 km wide, 10 km high) as long as the point count needs,
  A and B at its ends.

About half the correction points are V, a share of them unreliable. A draw without a feasible
straight route is discarded and the next child seed is drawn, so a given seed always yields the
same field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..instance import KIND_A, KIND_B, KIND_H, KIND_V, PRESETS, Instance, Limits

__all__ = [
    "COMPETITION_BOX",
    "COMPETITION_DENSITY",
    "DEFAULT_POINTS",
    "DEFAULT_SEED",
    "GeneratedField",
    "generate_field",
    "default_instance",
]

#: The competition's box (m): x from A to B, y across, z up.
COMPETITION_BOX = (100_000.0, 100_000.0, 10_000.0)
#: Correction points per cubic metre in the competition's dataset 1 (611 in the box).
COMPETITION_DENSITY = 611 / (COMPETITION_BOX[0] * COMPETITION_BOX[1] * COMPETITION_BOX[2])
#: The embedded default field: as many points as dataset 1, a fixed seed.
DEFAULT_POINTS = 613
DEFAULT_SEED = 2019


@dataclass(frozen=True)
class GeneratedField:
    instance: Instance
    attempts: int
    seed: int


def _draw(rng: np.random.Generator, corrections: int, box: tuple[float, float, float], unreliable_share: float,
          v_share: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    length, width, height = box
    a = np.array([0.0, width / 2, height / 2])
    b = np.array([length, width / 2, height / 2])
    points = rng.uniform(0.0, 1.0, size=(corrections, 3)) * np.array(box)
    kinds = np.where(rng.uniform(size=corrections) < v_share, KIND_V, KIND_H).astype(np.int8)
    unreliable = rng.uniform(size=corrections) < unreliable_share
    coordinates = np.vstack([a, points, b])
    all_kinds = np.concatenate([[KIND_A], kinds, [KIND_B]]).astype(np.int8)
    flags = np.concatenate([[False], unreliable, [False]])
    return coordinates, all_kinds, flags


def corridor_box(points: int) -> tuple[float, float, float]:
    """The corridor holding ``points`` points at the competition's density."""
    width, height = COMPETITION_BOX[1], COMPETITION_BOX[2]
    length = max(points - 2, 1) / (COMPETITION_DENSITY * width * height)
    return (length, width, height)


def generate_field(
    points: int = DEFAULT_POINTS,
    seed: int = DEFAULT_SEED,
    box: tuple[float, float, float] | None = None,
    unreliable_share: float = 0.24,
    limits: Limits | None = None,
    layout: str = "box",
    v_share: float = 0.5,
    ensure_feasible: bool = True,
    max_attempts: int = 100,
) -> GeneratedField:
    """Draw a competition-like field.

    Parameters
    ----------
    points : int
        Number of points, A and B included (at least 3).
    seed : int
        Root seed; attempt k draws from the k-th child of ``SeedSequence(seed)``.
    box : (length, width, height) in metres, optional
        The box (``layout="box"``, default the competition's) or the corridor's cross-section
        and length (``layout="corridor"``, default from the competition's density).
    unreliable_share : float
        Share of correction points flagged unreliable (dataset 1 has 24 %).
    limits : Limits, optional
        Default: the ``gmcm2019-1`` preset.
    layout : {"box", "corridor"}
    v_share : float
        Share of V points.
    ensure_feasible : bool
        Redraw until the straight model has a feasible route.
    max_attempts : int
        Give up (ConfigError) after this many infeasible draws.
    """
    from ..config import MAX_POINTS, check_count

    if isinstance(points, int) and not isinstance(points, bool) and points < 3:
        raise ConfigError(f"a field needs at least 3 points (A, B and one correction point), got {points}")
    check_count(points, "points", 3, MAX_POINTS)
    check_count(seed, "seed", 0)
    if not 0.0 <= unreliable_share <= 1.0:
        raise ConfigError(f"unreliable share must lie in [0, 1], got {unreliable_share}")
    if not 0.0 <= v_share <= 1.0:
        raise ConfigError(f"V share must lie in [0, 1], got {v_share}")
    if layout not in ("box", "corridor"):
        raise ConfigError(f"layout must be box or corridor, got {layout!r}")
    limits = limits or PRESETS["gmcm2019-1"]
    if box is None:
        box = COMPETITION_BOX if layout == "box" else corridor_box(points)
    box = tuple(float(side) for side in box)
    if len(box) != 3 or not all(math.isfinite(side) and side > 0 for side in box):
        raise ConfigError(f"box must be three positive lengths in metres, got {box}")
    children = np.random.SeedSequence(seed).spawn(max_attempts)
    name = f"{layout}-{points}-seed{seed}"
    for attempt, child in enumerate(children, start=1):
        rng = np.random.default_rng(child)
        coordinates, kinds, flags = _draw(rng, points - 2, box, unreliable_share, v_share)
        instance = Instance(
            coordinates=coordinates, kinds=kinds, unreliable=flags, ids=np.arange(points), limits=limits, name=name,
        )
        if not ensure_feasible or _feasible(instance):
            return GeneratedField(instance, attempts=attempt, seed=seed)
    raise ConfigError(f"no feasible field in {max_attempts} draws of {points} points in {box}; "
                      f"use more points or looser limits")


def _feasible(instance: Instance) -> bool:
    from ..solvers.exact import solve_exact

    return solve_exact(instance).feasible


def default_instance() -> Instance:
    """The embedded default field (``uavplan solve`` with no file)."""
    field = generate_field(DEFAULT_POINTS, DEFAULT_SEED)
    return field.instance.with_options(name=f"default (generated: {DEFAULT_POINTS} points, seed {DEFAULT_SEED})")
