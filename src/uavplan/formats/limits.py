"""Which limits apply to a field.

In this order: limits or a preset given by the caller; limits written in the file (fields
written by uavplan carry them); the preset of an official dataset recognised by its content
(ids, kinds, coordinates), whatever the file is called; otherwise ``gmcm2019-1`` is assumed and
``Instance.limits_origin`` is ``"assumed"`` (the command line then says so in one line). A
file name never chooses limits.
"""

from __future__ import annotations

from typing import Sequence

from ..errors import InstanceError
from ..instance import Instance, Limits, preset

__all__ = ["limits_from", "resolve_limits", "ASSUMED_PRESET"]

#: The preset assumed when nothing says which limits apply.
ASSUMED_PRESET = "gmcm2019-1"


def limits_from(limits: Limits | Sequence[float] | None = None, preset_name: str | None = None) -> Limits | None:
    """The limits a caller asked for: ``limits`` (a :class:`Limits` or six numbers) or a
    preset name; None when neither is given.

    Raises
    ------
    InstanceError
        Both given, an unknown preset, a string passed as ``limits``, or bad numbers.
    """
    if limits is not None and preset_name is not None:
        raise InstanceError("give limits or a preset, not both")
    if preset_name is not None:
        return preset(preset_name)
    if limits is None or isinstance(limits, Limits):
        return limits
    if isinstance(limits, (str, bytes)):
        raise InstanceError(f"limits must be a Limits or six numbers, got the string {limits!r} "
                            f"(for a preset use preset={limits!r})")
    try:
        values = [float(value) for value in limits]
    except (TypeError, ValueError):
        raise InstanceError(f"limits must be a Limits or six numbers, got {limits!r}") from None
    if len(values) != 6:
        raise InstanceError(f"limits need six numbers alpha1, alpha2, beta1, beta2, theta, delta; got {len(values)}")
    return Limits(*values)


def resolve_limits(instance: Instance, limits: Limits | None, origin: str) -> Instance:
    """``instance`` under ``limits`` (from ``origin``), or, with None, under the preset of the
    official dataset it is, or else under the assumed preset."""
    if limits is not None:
        return instance.with_options(limits=limits, limits_origin=origin)
    from ..datasets import recognise

    official = recognise(instance.ids, instance.kinds, instance.coordinates)
    if official is not None:
        return instance.with_options(limits=preset(official.preset), limits_origin="dataset")
    return instance.with_options(limits=preset(ASSUMED_PRESET), limits_origin="assumed")
