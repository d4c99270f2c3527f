"""The concerns of an instance, each in its home (uavplan.model): the flight model and the
reliability model validate themselves, and an instance hands them out and changes one alone."""

from __future__ import annotations

import re

import numpy as np
import pytest

from oracle import small_instance
from uavplan.errors import InstanceError
from uavplan.flight import flown_legs
from uavplan.model import FlightModel, Reliability


@pytest.mark.parametrize("radius", [-1.0, float("nan"), float("inf"), "wide", True])
def test_a_flight_model_refuses_a_bad_radius(radius):
    with pytest.raises(InstanceError, match="turn radius must be a non-negative number"):
        FlightModel(radius)


@pytest.mark.parametrize("heading", [(0, 0, 0), (1, 2), "north", (1, float("nan"), 0)])
def test_a_flight_model_refuses_a_bad_heading(heading):
    with pytest.raises(InstanceError, match="initial heading must be a non-zero 3-vector"):
        FlightModel(200, heading)


def test_a_flight_model_normalises_its_heading_and_names_its_model():
    flight = FlightModel(200, (3, 4, 0))
    assert flight.initial_heading == pytest.approx((0.6, 0.8, 0.0)) and flight.turning and flight.name == "turning"
    # A heading without a radius flies straight legs: one predicate says so.
    assert not FlightModel(0, (1, 0, 0)).turning and FlightModel(0, (1, 0, 0)).name == "straight"
    assert FlightModel(200, approximate_turns=True).describe() == "turn radius 200 m (Eq. 6 approximation)"


@pytest.mark.parametrize("p_success, fail_residual, message", [
    (1.5, 5.0, "success probability must lie in [0, 1]"), (-0.1, 5.0, "success probability"),
    (0.8, -1.0, "fail residual must be a non-negative number"), (0.8, float("nan"), "fail residual"),
])
def test_a_reliability_model_refuses_nonsense(p_success, fail_residual, message):
    with pytest.raises(InstanceError, match=re.escape(message)):
        Reliability(p_success, fail_residual)


def test_an_instance_hands_out_its_models_and_changes_one_alone():
    instance = small_instance(3).with_options(p_success=0.7, limits_origin="dataset")
    turned = instance.with_flight(FlightModel(200, (1, 0, 0)))
    assert turned.flight == FlightModel(200, (1, 0, 0)) and turned.flight_model == "turning"
    assert turned.reliability == instance.reliability == Reliability(0.7, 5.0)
    assert turned.limits_origin == "dataset"  # nothing about the limits changed
    changed = instance.with_reliability(Reliability(0.5, 2.0))
    assert (changed.p_success, changed.fail_residual) == (0.5, 2.0) and changed.flight == instance.flight


def test_a_subset_keeps_every_model_and_the_ids():
    instance = small_instance(5, radius=200).with_options(p_success=0.6, limits_origin="file")
    rows = [instance.a_index, 2, 4, instance.b_index]
    part = instance.subset(rows, name="part")
    assert part.name == "part" and part.ids.tolist() == instance.ids[rows].tolist()
    assert (part.flight, part.reliability, part.limits, part.limits_origin) == (
        instance.flight, instance.reliability, instance.limits, "file")
    assert part.index_of(int(instance.ids[4])) == 2
    renumbered = instance.subset(rows, ids=np.arange(4))
    assert renumbered.ids.tolist() == [0, 1, 2, 3]


def test_a_heading_without_a_radius_flies_the_straight_chords():
    instance = small_instance(8)
    route = np.array([instance.a_index, 1, 2, instance.b_index])
    straight = flown_legs(instance, route)
    headed = flown_legs(instance.with_flight(FlightModel(0, (0, 1, 0))), route)
    assert np.array_equal(straight.lengths, headed.lengths)
