"""`antroute serve`'s API with a fleet (a scenario with `[[member]]`): the fleet planners in the
catalogue, the members kept by validation, a bad member refused naming its key, a fleet's plan
and run answering `FleetResult.to_dict()` (a run streams no iterations, one result), a fleet's
flight answering `antroute.flight.fly_fleet`'s record, and the comparison (one UAV's planners)
refusing a fleet with one message."""

import json

import pytest
from fastapi.testclient import TestClient

import antroute
from antroute.serve import ServeConfig, create_app

# two UAVs through the paper's defence, 3 km apart, the wing leaving 5 s after the lead
FLEET = (
    antroute.preset_toml("paper-four-threats")
    + """
[fleet]
separation_km = 3.0

[[member]]
name = "lead"

[[member]]
name = "wing"
start = [-8, -14]
target = [8, 15]
departure_s = 5
"""
)


@pytest.fixture(scope="module")
def api():
    with TestClient(create_app(ServeConfig(allow_hosts=["testserver"]))) as c:
        yield c


def read_events(response) -> list[tuple[str, dict]]:
    events, kind = [], None
    for line in response.iter_lines():
        if line.startswith("event: "):
            kind = line[len("event: ") :]
        elif line.startswith("data: "):
            events.append((kind, json.loads(line[len("data: ") :])))
    return events


def python_plan(planner: str) -> dict:
    """The fleet's result JSON from the Python API, at the server's time limit as the server
    plans it."""
    limit = {"time_limit_s": ServeConfig().time_limit_s}
    if "time_limit_s" not in antroute.api.resolve_parameters(planner):
        limit = {}
    scenario = antroute.api.scenario_from_text(FLEET)
    return antroute.plan(scenario, planner, seed=0, **limit).to_dict()


def without_times(data: dict) -> dict:
    """A fleet's result JSON without its clocks (elapsed_ms), which differ run to run."""
    fleet = {k: v for k, v in data["fleet"].items() if k != "elapsed_ms"}
    members = [{k: v for k, v in m.items() if k != "elapsed_ms"} for m in data["members"]]
    return {"fleet": fleet, "members": members}


def test_the_planner_catalogue_lists_the_fleet_planners_apart_with_their_defaults(api):
    planners = api.get("/api/planners").json()["planners"]
    fleet = [p for p in planners if p["fleet"]]
    assert [p["name"] for p in fleet] == antroute.FLEET_PLANNERS == ["prioritised", "cbs", "colony"]
    for p in fleet:
        assert p["defaults"] == antroute.api.resolve_parameters(p["name"])
        assert p["summary"]
    # the one-UAV planners before them
    assert [p["name"] for p in planners if not p["fleet"]] == antroute.PLANNERS
    assert planners[-len(fleet) :] == fleet


def test_validate_keeps_the_members_and_the_fleet_as_the_core_reads_them(api):
    body = api.post("/api/validate", json={"scenario": FLEET})
    assert body.status_code == 200, body.text
    scenario = body.json()["scenario"]
    assert scenario["member"] == [
        {"name": "lead"},
        {"name": "wing", "start": [-8, -14], "target": [8, 15], "departure_s": 5.0},
    ]
    assert scenario["fleet"]["separation_km"] == 3.0
    # the page sends the JSON back after an edit: it reads the same
    again = api.post("/api/validate", json={"scenario": scenario}).json()["scenario"]
    assert again == scenario


def test_a_member_without_a_name_is_refused_naming_its_key(api):
    bad = FLEET.replace('name = "wing"', 'name = ""')
    r = api.post("/api/validate", json={"scenario": bad})
    assert r.status_code == 400
    detail = r.json()["detail"]
    assert detail["message"].startswith("<scenario>")
    assert "member[1].name" in detail["message"]


def test_compare_refuses_a_fleet_with_one_message(api):
    r = api.post("/api/compare", json={"scenario": FLEET, "planners": ["aco", "optimal"]})
    assert r.status_code == 400
    assert r.json()["detail"]["field"] == "member"
    assert r.json()["detail"]["message"].startswith("scenario: a fleet of 2 members ([[member]])")


def without_fleet_timings(out: dict) -> dict:
    """A fleet flight's JSON without its clocks (engine and replan times), which differ run to
    run."""
    out = json.loads(json.dumps(out))
    for key in ("engine_time_s", "replan_median_ms", "replan_max_ms"):
        out["fleet"].pop(key)
    for m in out["members"]:
        m.pop("replans_ms")
        for e in m["events"]:
            e.pop("replan_ms"), e.pop("late")
    return out


@pytest.mark.parametrize("planner", [None, "prioritised"])
def test_fly_of_a_fleet_with_a_pop_up_is_the_python_api_fleet_flight(api, planner):
    pop_up = {"at_s": 20, "center": [0, -2], "radius": 2}
    body = {"scenario": FLEET, "pop_ups": [pop_up]}
    if planner:
        body["planner"] = planner
    r = api.post("/api/fly", json=body)
    assert r.status_code == 200, r.text
    served = r.json()
    event = {"at_s": 20, "radar": {"center": [0, -2], "radius": 2}}
    scenario = antroute.api.scenario_from_text(FLEET)
    same = antroute.flight.fly_fleet(
        scenario,
        [event],
        names=["pop_ups[0]"],
        planner=planner or "prioritised",
        flight_time_limit_s=ServeConfig().time_limit_s,
    )
    assert without_fleet_timings(served) == without_fleet_timings(same)
    assert served["fleet"]["planner"] == (planner or "prioritised")
    assert [m["name"] for m in served["members"]] == ["lead", "wing"]
    assert served["fleet"]["events"][0]["known_at_s"] == 20
    assert served["fleet"]["feasible"] is True


def test_fly_of_a_fleet_refuses_a_one_uav_replanner_naming_planner(api):
    r = api.post("/api/fly", json={"scenario": FLEET, "planner": "aco"})
    assert r.status_code == 400
    assert r.json()["detail"]["message"] == (
        "parameter `planner`: `aco` plans one UAV; a fleet flies with a fleet planner: "
        + ", ".join(antroute.flight.fleet.FLEET_FLIGHT_PLANNERS)
    )


def test_a_pop_up_gives_exactly_one_of_at_km_and_at_s(api):
    both = {"at_s": 20, "at_km": 3, "center": [0, -2], "radius": 2}
    r = api.post("/api/fly", json={"scenario": FLEET, "pop_ups": [both]})
    assert r.status_code == 422
    assert "give exactly one of at_km (one UAV) and at_s (a fleet)" in r.text


def test_compare_refuses_a_fleet_planner(api):
    r = api.post(
        "/api/compare",
        json={"scenario": antroute.preset_toml("paper-four-threats"), "planners": ["cbs"]},
    )
    assert r.status_code == 400
    assert r.json()["detail"]["message"].startswith("planners: cbs: a fleet's planner")


@pytest.mark.parametrize("planner", ["prioritised", "cbs", "optimal"])
def test_plan_answers_the_fleet_result_of_the_python_api(api, planner):
    r = api.post("/api/plan", json={"scenario": FLEET, "planner": planner, "seed": 0})
    assert r.status_code == 200, r.text
    data = r.json()
    expected = python_plan(planner)
    assert without_times(data) == without_times(expected)
    assert [m["name"] for m in data["members"]] == ["lead", "wing"]
    assert data["fleet"]["planner"] == planner


@pytest.mark.parametrize("planner", ["prioritised", "aco"])
def test_a_fleet_run_streams_its_status_then_one_result_and_no_iterations(api, planner):
    run = api.post("/api/runs", json={"scenario": FLEET, "planner": planner, "seed": 0}).json()
    with api.stream("GET", f"/api/runs/{run['id']}/events") as response:
        events = read_events(response)
    kinds = [k for k, _ in events]
    assert "iteration" not in kinds
    assert kinds[-1] == "result" and set(kinds[:-1]) == {"status"}
    result = events[-1][1]
    assert set(result) == {"fleet", "members"}
    expected = python_plan(planner)
    assert [m["waypoints"] for m in result["members"]] == [
        m["waypoints"] for m in expected["members"]
    ]


def test_a_fleet_planners_unknown_parameter_is_refused_naming_it(api):
    r = api.post(
        "/api/plan", json={"scenario": FLEET, "planner": "prioritised", "parameters": {"ants": 5}}
    )
    assert r.status_code == 400
    assert "ants" in r.json()["detail"]["message"]


def test_delete_stops_a_fleets_run_in_the_engine_and_it_ends_with_one_error(api):
    # each member planned alone by a long colony: the core reports its progress, which stops it
    body = {"scenario": FLEET, "planner": "aco", "parameters": {"iterations": 1_000_000}}
    run = api.post("/api/runs", json=body).json()["id"]
    events, cancelled = [], False
    with api.stream("GET", f"/api/runs/{run}/events") as s:
        kind = None
        for line in s.iter_lines():
            if line.startswith("event: "):
                kind = line[len("event: ") :]
            elif line.startswith("data: "):
                events.append((kind, json.loads(line[len("data: ") :])))
                if kind == "status" and events[-1][1]["status"] == "running" and not cancelled:
                    assert api.delete(f"/api/runs/{run}").status_code == 202
                    cancelled = True
    assert events[-1] == (
        "error",
        {"message": "the fleet's plan was cancelled (stopped in the engine)", "field": None},
    )
    assert "iteration" not in [k for k, _ in events]


def test_a_fleets_colony_walks_for_each_member_within_the_servers_max_walks():
    config = ServeConfig(allow_hosts=["testserver"], max_walks=1_000)
    with TestClient(create_app(config)) as c:
        body = {"scenario": FLEET, "parameters": {"ants": 10, "iterations": 60}}
        r = c.post("/api/plan", json={**body, "planner": "aco"})
    assert r.status_code == 400
    assert r.json()["detail"]["message"] == (
        "parameter `ants x iterations`: 600 walks for each of 2 members, 1,200; this server "
        "runs at most 1,000 (--max-walks)"
    )
