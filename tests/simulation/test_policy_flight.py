"""An adaptive policy flown in JSBSim: outcomes drawn, failures handed to their continuations in
flight, the flown route re-checked; the acceptance on dataset 1 for the default aircraft, the
same flights on a Dask cluster, and bad input refused before any flight."""

from __future__ import annotations

import json

import pytest
from commands import run_cli
from hostile import refused

from uavplan import load_instance
from uavplan.aircraft import default_aircraft
from uavplan.geodesy import Origin

ORIGIN = "30.5,114.3,50"

pytest.importorskip("jsbsim")


@pytest.fixture(scope="module")
def glider_policy(tmp_path_factory):
    """Dataset 1's policy planned for the default aircraft, as solve --json writes it."""
    from commands import run_cli as run

    folder = tmp_path_factory.mktemp("glider")
    path = folder / "policy.json"

    class Capture:  # run_cli reads capsys; a module fixture has none
        def readouterr(self):
            return type("Captured", (), {"out": "", "err": ""})()

    code, _, _ = run(Capture(), "solve", "gmcm2019-1", "--objective", "adaptive", "--aircraft",
                     default_aircraft().name, "--json", path, "-q")
    assert code == 0
    return path


class Scripted:
    """A generator whose draws are given: each unreliable point's outcome in flight order."""

    def __init__(self, draws):
        self.draws = list(draws)

    def random(self):
        return self.draws.pop(0) if self.draws else 0.0


def _field():
    glider = default_aircraft()
    return load_instance("gmcm2019-1").with_options(
        origin=Origin(30.5, 114.3, 50.0), turn_radius=glider.turn_radius_m, max_climb=glider.max_climb_deg,
        max_descent=glider.max_descent_deg, tracking_margin=glider.tracking_margin_m)


def _settings(**changes):
    from uavplan.simulation.aircraft import FlightSettings
    from uavplan.simulation.airframes import airframe

    glider = default_aircraft().name
    return FlightSettings(airframe(glider).law(), aircraft=glider, **changes)


@pytest.mark.slow
def test_eight_flights_of_the_dataset_1_policy_arrive_near_its_expected_length(glider_policy, capsys, here):
    code, out, err = run_cli(capsys, "simulate", "gmcm2019-1", "--policy", glider_policy, "--aircraft",
                             default_aircraft().name, "--origin", ORIGIN, "--flights", "8", "--seed", "1",
                             "--json", "report.json")
    report = json.loads((here / "report.json").read_text())
    assert code == 0, [run["violation"] for run in report["runs"]]
    assert report["flights"] == 8 and report["arrived"] == 8
    assert abs(report["mean_flown_length_m"] - report["expected_length_m"]) <= 0.03 * report["expected_length_m"]
    assert report["expected_length_m"] == pytest.approx(json.loads(glider_policy.read_text())["expected_length_m"])
    low, high = report["confidence_95_m"]
    assert low <= report["mean_flown_length_m"] <= high
    assert any(run["failures"] for run in report["runs"])  # some flight flew a continuation
    assert "8 of 8 flights arrived with every check kept" in out
    # The same first two flights on a local Dask cluster: the same report, flight for flight.
    pytest.importorskip("distributed")
    code, out, err = run_cli(capsys, "simulate", "gmcm2019-1", "--policy", glider_policy, "--aircraft",
                             default_aircraft().name, "--origin", ORIGIN, "--flights", "2", "--seed", "1",
                             "--dask", "local", "--json", "-", "-q")
    assert code == 0, err
    assert json.loads(out)["runs"] == report["runs"][:2]


def test_a_failure_hands_over_to_its_continuation_where_the_vehicle_is(glider_policy):
    from uavplan.formats.contingency import continuation_mission
    from uavplan.formats.policies import policy_from_dict
    from uavplan.simulation.policy_flight import fly_policy

    field = _field()
    root = policy_from_dict(json.loads(glider_policy.read_text())["policy"])
    # The nominal mission's first unreliable point fails, every later one succeeds.
    first = next(point for point in continuation_mission(field, root, [])[0].route[1:]
                 if field.unreliable[field.index_of(point)])
    flight = fly_policy(field, root, _settings(), Scripted([0.99]), reaction=4.0)
    assert flight.outcomes[0] == (first, False) and flight.failures == (first,)
    assert flight.arrived, flight.check.violation
    branch, mission = continuation_mission(field, root, [(first, False)])
    assert flight.route[:flight.route.index(first) + 1][-1] == first
    assert tuple(flight.route[flight.route.index(first):]) == branch.route  # then the continuation's points
    # flown on past the failed point for the reaction time before the continuation took over
    assert flight.takeover_m[0] == pytest.approx(4.0 * default_aircraft().airspeed_mps, rel=0.15)
    failed = next(item for item in flight.check.passes if item.id == first)
    assert failed.failed and not any(item.failed for item in flight.check.passes if item.id != first)


def test_a_policy_that_gives_up_ends_the_flight_there(glider_policy):
    from uavplan.formats.policies import policy_from_dict, policy_to_dict
    from uavplan.simulation.policy_flight import fly_policy

    field = _field()
    table = policy_to_dict(policy_from_dict(json.loads(glider_policy.read_text())["policy"]))
    root_row = table["nodes"][0]
    first = next(row for row in table["nodes"] if row["node"] == root_row["success"])
    assert first["failure"] is not None
    first["failure"] = None  # the first correction failing: give up
    flight = fly_policy(field, policy_from_dict(table), _settings(), Scripted([0.99]))
    assert flight.gave_up and not flight.arrived and flight.status == "stopped" and flight.check is None
    assert flight.route == (0, first["point"]) and flight.failures == (first["point"],)


def test_the_flights_are_deterministic_for_a_seed(glider_policy, monkeypatch):
    # Each flight draws from its own stream of SeedSequence(seed): the same streams again for
    # the same seed, the first flights' the same whatever the number of flights.
    import uavplan.simulation.policy_flight as module
    from uavplan.formats.policies import policy_from_dict

    field = _field()
    root = policy_from_dict(json.loads(glider_policy.read_text())["policy"])
    draws = []

    def draws_only(instance, policy, settings, rng, *arguments):  # what a flight would draw, without flying
        draws.append((settings.seed, tuple(round(float(rng.random()), 12) for _ in range(5))))

    monkeypatch.setattr(module, "fly_policy", draws_only)
    module.fly_policy_flights(field, root, _settings(), 3, seed=7, workers=1)
    first = list(draws)
    draws.clear()
    module.fly_policy_flights(field, root, _settings(), 5, seed=7, workers=1)
    assert draws[:3] == first and len(set(first)) == 3
    draws.clear()
    module.fly_policy_flights(field, root, _settings(), 3, seed=8, workers=1)
    assert not set(draws) & set(first)


@pytest.mark.parametrize("arguments, message", [
    (("--policy", "route.json"), "not a policy"),
    (("--policy", "policy.json", "--flights", "0"), "--flights"),
    (("--policy", "policy.json", "--reaction", "-1"), "--reaction must be 0 to 600 seconds"),
    (("--policy", "policy.json", "--workers", "2", "--dask", "local"), "not both"),
    (("--policy", "policy.json", "--plot", "p.png"), "--plot applies to one mission"),
    (("m.plan", "--policy", "policy.json"), "not both"),
    (("--flights", "3",), "give the MISSION to fly"),
    (("m.plan", "--flights", "3"), "fly a policy: give --policy"),
    (("--policy", "straight.json", "--aircraft", "motorglider"), "--aircraft motorglider: the result was planned"),
])
def test_bad_policy_flights_are_refused_before_any_flight(glider_policy, capsys, here, arguments, message):
    (here / "policy.json").write_bytes(glider_policy.read_bytes())
    (here / "route.json").write_text(json.dumps({"route": [0, 612], "limits": {}}))
    (here / "m.plan").write_text("{}")
    code, _, err = run_cli(capsys, "solve", "gmcm2019-1", "--objective", "adaptive", "--json", "straight.json", "-q")
    assert code == 0, err
    refused(capsys, here, "simulate", "gmcm2019-1", *arguments, "--origin", ORIGIN, message=message)


def test_a_policy_flight_needs_the_field_on_the_earth(glider_policy, capsys, here):
    (here / "policy.json").write_bytes(glider_policy.read_bytes())
    refused(capsys, here, "simulate", "gmcm2019-1", "--policy", "policy.json", message="give --origin")
