"""The field as kernels see it: one :class:`FieldArrays` bundle of arrays, and the compiled
core's checked view of it (:func:`compiled_field`), which every kernel takes.

The bundle holds the points, their kinds and flags, the limits, the flight model and the
candidate legs (both directions), plus the projection order the metaheuristics decode routes
by. It is built once per instance; candidate legs are built once per field and limits
(``with_options`` copies that change only the flight model share them).
"""

from __future__ import annotations

import weakref
from collections import namedtuple

import numpy as np

from ..flight import CandidateLegs, candidate_legs
from ..instance import Instance

__all__ = ["FieldArrays", "field_arrays", "legs_for", "compiled_field"]

FieldArrays = namedtuple("FieldArrays", [
    "coords", "kinds", "unreliable", "lim", "a", "b",
    "radius", "approximate", "heading0", "has_heading0", "fail_residual", "p_success",
    "indptr", "indices", "chords", "reverse_indptr", "reverse_indices", "reverse_chords",
    "projection", "order", "climb_limit_deg", "descent_limit_deg",
])
FieldArrays.__doc__ = """Arrays and scalars of one field, in the types every kernel expects.

``lim`` is ``[alpha1, alpha2, beta1, beta2, theta, delta, margin]`` (the tracking margin, m
added to every leg's length in the errors it makes); ``a`` and ``b`` are row indices;
``radius`` 0 flies straight; ``indptr/indices/chords`` are the candidate legs by start point,
``reverse_*`` by end point (with flight-path limits, ``chords`` are the legs flown straight
within them: the chord, or longer where a leg is steeper); ``projection`` is each point's
projection on AB and ``order`` the points sorted by it; ``climb_limit_deg`` and
``descent_limit_deg`` the flight-path limits, 90 where there is none."""

# Legs depend on the points, their kinds, the limits and the flight-path limits only: keyed by the (immutable)
# coordinate array, so copies of an instance with another flight model share them. Arrays
# are not hashable: the key is the array's id, dropped when the array is collected.
_LEGS: dict[int, dict] = {}
_BUNDLES: "weakref.WeakKeyDictionary[Instance, FieldArrays]" = weakref.WeakKeyDictionary()
_COMPILED: "weakref.WeakKeyDictionary[Instance, dict]" = weakref.WeakKeyDictionary()


def _legs_cache(coordinates: np.ndarray) -> dict:
    key = id(coordinates)
    if key not in _LEGS:
        _LEGS[key] = {}
        weakref.finalize(coordinates, _LEGS.pop, key, None)
    return _LEGS[key]


def legs_for(instance: Instance, method: str = "auto") -> CandidateLegs:
    """Candidate legs of ``instance``, built once per field, limits and method."""
    cache = _legs_cache(instance.coordinates)
    key = (instance.kinds.tobytes(), instance.limits.as_tuple(), instance.tracking_margin,
           instance.flight.limit_degrees, method)
    if key not in cache:
        cache[key] = candidate_legs(instance, method)
    return cache[key]


def field_arrays(instance: Instance, method: str = "auto") -> FieldArrays:
    """The kernel bundle of ``instance`` (cached per instance)."""
    if method == "auto" and instance in _BUNDLES:
        return _BUNDLES[instance]
    coordinates = instance.coordinates
    a, b = instance.a_index, instance.b_index
    axis = coordinates[b] - coordinates[a]
    axis = axis / np.linalg.norm(axis)
    projection = (coordinates - coordinates[a]) @ axis
    order = np.argsort(projection, kind="stable").astype(np.int64)
    legs = legs_for(instance, method)
    heading = np.asarray(instance.initial_heading if instance.initial_heading is not None else (0.0, 0.0, 0.0),
                         dtype=np.float64)
    bundle = FieldArrays(
        # Kinds as int64, like every other index or code the kernels pass around (the core's
        # Field takes exactly these types, never converting).
        coordinates, instance.kinds.astype(np.int64), instance.unreliable,
        np.array(instance.limits.as_tuple() + (instance.tracking_margin,)), np.int64(a), np.int64(b),
        float(instance.turn_radius), bool(instance.approximate_turns), heading,
        instance.initial_heading is not None, float(instance.fail_residual), float(instance.p_success),
        legs.indptr, legs.indices, legs.lengths, legs.reverse_indptr, legs.reverse_indices, legs.reverse_lengths,
        projection, order, *instance.flight.limit_degrees,
    )
    if method == "auto":
        _BUNDLES[instance] = bundle
    return bundle


def compiled_field(instance: Instance, method: str = "auto"):
    """The compiled core's view of :func:`field_arrays` (``uavplan._core.Field``): the same
    arrays (the projection order the GA decodes by included), checked once at the core's
    boundary and held without copies (cached per instance and leg method)."""
    from .. import _core

    cache = _COMPILED.setdefault(instance, {})
    if method not in cache:
        f = field_arrays(instance, method)
        cache[method] = _core.Field(
            f.coords, f.kinds, f.unreliable, f.lim, int(f.a), int(f.b), f.radius, f.approximate, f.heading0,
            f.has_heading0, f.fail_residual, f.p_success, f.indptr, f.indices, f.chords, f.reverse_indptr,
            f.reverse_indices, f.reverse_chords, f.projection, f.order, climb_limit_deg=f.climb_limit_deg,
            descent_limit_deg=f.descent_limit_deg)
    return cache[method]
