"""A flight's bounds and its errors at the Python boundary: a Flight shared between threads, a
non-finite ``--pop-up`` number, a bad list index, and ``antroute fly --time-limit``."""

import threading

import numpy as np
import pytest
from cli_run import antroute as run

import antroute
from antroute.flight import parse_pop_up


def test_a_flight_shared_between_threads_runs_one_call_at_a_time():
    def flight():
        f = antroute.Flight("paper-four-threats", planner="optimal")
        f.add_radar([2, 3], 3.0)
        return f

    shared, errors = flight(), []

    def fly():
        try:
            while not shared.arrived:
                shared.advance(0.05)
        except Exception as e:  # the test reports whatever was raised
            errors.append(e)

    # two threads fly it while this one reads it: each call waits for the one under way
    fliers = [threading.Thread(target=fly) for _ in range(2)]
    for t in fliers:
        t.start()
    while any(t.is_alive() for t in fliers):
        shared.report, shared.position, shared.route, shared.flown_km  # noqa: B018
    for t in fliers:
        t.join()
    assert errors == []
    alone = flight()
    alone.advance(1e9)
    assert shared.report["flown_waypoints"] == alone.report["flown_waypoints"]
    assert shared.report["feasible"] is True


def test_a_non_finite_pop_up_number_exits_2_naming_its_key_and_what_it_takes():
    text = "at_km=4,center=2,3,radius=3,height_m=nan"
    out = run("fly", "terrain-ridge", "--pop-up", text)
    assert out.returncode == 2
    assert out.stderr.strip() == (
        f"antroute: error: --pop-up {text!r}: `height_m` must be a finite height of the antenna "
        "above the ground, from 0 to 1000 m, got nan"
    )
    with pytest.raises(ValueError) as e:
        parse_pop_up("at_km=4,center=2,inf,radius=3")
    assert str(e.value) == (
        "parameter `pop_up` 'at_km=4,center=2,inf,radius=3': `center` must be two finite numbers "
        "(the radar's place on the map, cells), got 2,inf"
    )


def test_a_non_finite_number_added_to_a_flight_is_a_scenario_error_naming_its_key():
    flight = antroute.Flight("terrain-ridge", planner="optimal")
    with pytest.raises(antroute.ScenarioError) as e:
        flight.add_radar([2, 3], 3.0, height_m=float("nan"))
    assert str(e.value) == "event.radar.height_m: must be a finite number, got nan"
    assert e.value.field == "event.radar.height_m"
    with pytest.raises(antroute.ScenarioError) as e:
        flight.add_event({"at_km": float("inf"), "remove_radar": 0})
    assert str(e.value) == "event.at_km: must be a finite number, got inf"


@pytest.mark.parametrize(
    ("call", "field", "message"),
    [
        (lambda s: s.without_radar(-1), "radar[-1]",
         "there is no radar -1: the scenario has 4, numbered 0 to 3"),
        (lambda s: s.without_radar(2**70), f"radar[{2**70}]",
         f"there is no radar {2**70}: the scenario has 4, numbered 0 to 3"),
        (lambda s: s.without_radar(1.5), "radar[1.5]",
         "there is no radar 1.5: an index is a whole number; the scenario has 4, numbered 0 to 3"),
        (lambda s: s.without_no_fly(-1), "no_fly[-1]",
         "there is no no-fly zone -1: the scenario has none"),
        (lambda s: s.with_obstacle_cells(-1, np.zeros((32, 32), bool)), "obstacles[-1]",
         "there is no obstacle layer -1: the scenario has none"),
        (lambda s: s.obstacle_cells(-1), "obstacles[-1]",
         "there is no obstacle layer -1: the scenario has none"),
    ],
)  # fmt: skip
def test_every_bad_index_is_a_scenario_error_naming_the_list_and_its_indices(call, field, message):
    s = antroute.load_scenario("paper-four-threats")
    with pytest.raises(antroute.ScenarioError) as e:
        call(s)
    assert str(e.value) == f"paper-four-threats: {field}: {message}"
    assert e.value.field == field


def test_fly_refuses_a_flight_over_its_time_limit_before_take_off(tmp_path):
    # the plan before take-off and two replans of the 3D lattice's 700,416 states: about 0.4 s
    path = tmp_path / "ridge.toml"
    events = "".join(
        f"\n[[event]]\nat_km = {k}\nradar = {{ center = [-10, {k}], radius = 1, height_m = 20 }}\n"
        for k in (2, 4)
    )
    path.write_text(antroute.load_scenario("terrain-ridge").to_toml() + events)
    out = run("fly", path, "--planner", "optimal", "--time-limit", "0.2")
    assert out.returncode == 2
    assert out.stderr.strip() == (
        f"antroute: error: {path}: event: the flight's plan before take-off and up to 2 replans "
        "(one per moment an event is known) would search about 2.10e6 lattice states, about "
        "0.4 s at 5000000 states a second, over its time limit of 0.2 s; give fewer events at "
        "distinct at_km (events at the same at_km are one replan), or a longer flight_time_limit_s"
    )


def test_fly_within_its_time_limit_says_its_limit():
    out = run(
        "fly", "paper-four-threats", "--planner", "optimal", "--time-limit", "30",
        "--pop-up", "at_km=40,center=2,3,radius=3", "--json", "-", "--quiet",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    import json

    flight = json.loads(out.stdout)["flight"]
    assert flight["flight_time_limit_s"] == 30.0
    assert flight["status"] == "arrived"
