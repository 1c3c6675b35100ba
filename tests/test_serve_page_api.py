"""The API behind the page's compare, terrain and fly panels (`antroute serve`): a comparison
runs its planners at once and gives `antroute compare`'s table; a terrain scenario's hillshade
and its route's vertical profile are antroute.viz.terrain's; a flight with pop-ups is
`antroute fly`'s."""

import base64
import io
import json
import subprocess
import sys
import threading

import numpy as np
import pytest
from fastapi.testclient import TestClient
from PIL import Image

import antroute
from antroute.experiments.compare import compare, table_rows
from antroute.serve import ServeConfig, create_app
from antroute.serve import runs as serve_runs
from antroute.viz.terrain import shaded_relief

FOUR = antroute.preset_toml("paper-four-threats")
RIDGE = antroute.preset_toml("terrain-ridge")


def client(**settings) -> TestClient:
    settings.setdefault("allow_hosts", ["testserver"])
    return TestClient(create_app(ServeConfig(**settings)))


@pytest.fixture(scope="module")
def api():
    with client(max_runs=2) as c:
        yield c


# ---- compare ----------------------------------------------------------------------------------


def test_compare_runs_its_planners_at_once(monkeypatch):
    # each plan waits until the other has started: run one after another, they never meet
    both_started = threading.Barrier(2, timeout=20)
    plan = serve_runs.api.plan

    def meeting_plan(*args, **kwargs):
        both_started.wait()
        return plan(*args, **kwargs)

    monkeypatch.setattr(serve_runs.api, "plan", meeting_plan)
    with client(max_runs=2) as c:
        r = c.post("/api/compare", json={"scenario": FOUR, "planners": ["aco", "optimal"]})
    assert r.status_code == 200, r.json()
    assert [p["planner"] for p in r.json()["planners"]] == ["aco", "optimal"]


def test_compare_gives_the_table_of_antroute_compare_and_each_planners_route(api):
    body = {"scenario": FOUR, "planners": ["aco", "optimal", "theta-star"], "seeds": 2}
    r = api.post("/api/compare", json=body)
    assert r.status_code == 200, r.json()
    served = r.json()
    cli = compare(antroute.load_scenario("paper-four-threats"), body["planners"], seeds=2)
    columns, rows = table_rows(cli)
    assert served["table"]["columns"] == columns
    timing = columns.index("time ms")
    drop = lambda row: row[:timing] + row[timing + 1 :]  # noqa: E731
    assert [drop(row) for row in served["table"]["rows"]] == [drop(row) for row in rows]
    assert served["heading"] == cli.heading()
    assert served["optimal_length_km"] == pytest.approx(cli.optimal_length_km)
    # each planner's route: the run of median length, as `antroute compare --plot` draws it
    routes = {route["planner"]: route for route in served["routes"]}
    for summary in cli.summaries:
        assert routes[summary.planner]["waypoints"] == summary.representative().waypoints
    assert routes["aco"]["seed"] in (0, 1) and routes["optimal"]["seed"] == 0


def test_compare_answers_the_json_of_antroute_compare_but_for_the_times(api):
    body = {
        "scenario": FOUR,
        "planners": ["astar", "aco"],
        "seeds": 2,
        "parameters": {"aco": {"ants": 8, "iterations": 5}},
    }
    r = api.post("/api/compare", json=body)
    assert r.status_code == 200, r.json()
    served = r.json()
    cli = compare(
        antroute.load_scenario("paper-four-threats"), body["planners"], 2, body["parameters"]
    ).to_dict()

    def untimed(comparison):
        out = {k: comparison[k] for k in cli}  # the served JSON adds heading, table, routes
        out["planners"] = [{**p, "elapsed_ms": None} for p in out["planners"]]
        out["runs"] = [{**run, "elapsed_ms": None} for run in out["runs"]]
        return out

    assert untimed(served) == untimed(json.loads(json.dumps(cli)))


def test_a_compared_colonys_walks_count_against_max_walks():
    with client(max_walks=1000) as c:
        body = {
            "scenario": FOUR,
            "planners": ["optimal", "aco"],
            "parameters": {"aco": {"ants": 50}},
        }
        r = c.post("/api/compare", json=body)
    assert r.status_code == 400
    assert r.json()["detail"] == {
        "message": "parameter `ants x iterations`: 10,000 walks; this server runs at most 1,000 "
        "(--max-walks)",
        "field": "ants x iterations",
        "line": None,
    }


def test_compare_refuses_an_unknown_planner_and_more_runs_than_the_server_takes():
    with client(max_runs=1, max_queued=2) as c:
        r = c.post("/api/compare", json={"scenario": FOUR, "planners": ["aco", "nope"]})
        assert r.status_code == 400
        assert r.json()["detail"]["message"] == (
            "parameter `planner`: unknown planner `nope`; choose one of aco, optimal, astar, "
            "theta-star, hybrid-astar, rrt, rrt-star"
        )
        r = c.post("/api/compare", json={"scenario": FOUR, "planners": ["aco", "aco"]})
        assert r.status_code == 400
        assert r.json()["detail"]["message"] == "planners: aco: given twice"
        body = {"scenario": FOUR, "planners": ["aco"], "parameters": {"rrt": {"iterations": 9}}}
        r = c.post("/api/compare", json=body)
        assert r.status_code == 400
        assert r.json()["detail"]["message"] == (
            "parameters: rrt: not among the planners compared (aco)"
        )
        r = c.post("/api/compare", json={"scenario": FOUR, "planners": ["aco"], "seeds": 4})
        assert r.status_code == 400
        assert r.json()["detail"]["message"] == (
            "seeds: 4 runs compared; this server takes at most 3 at once "
            "(--max-runs + --max-queued)"
        )


# ---- terrain ----------------------------------------------------------------------------------


def png_pixels(data_url: str) -> np.ndarray:
    head, _, data = data_url.partition(",")
    assert head == "data:image/png;base64"
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(data))).convert("RGB"))


def test_the_hillshade_is_plot_terrains_north_up(api):
    r = api.post("/api/terrain", json={"scenario": RIDGE})
    assert r.status_code == 200, r.json()
    shade = r.json()["hillshade"]
    pixels = png_pixels(shade["png"])
    scenario = antroute.load_scenario("terrain-ridge")
    ground = scenario.ground_heights()
    rgb, _, _ = shaded_relief(ground, 1.0)
    assert pixels.shape == (48, 48, 3) and (shade["width"], shade["height"]) == (48, 48)
    expected = np.rint(rgb[::-1, :, :3] * 255).astype(int)
    assert np.abs(pixels.astype(int) - expected).max() <= 1
    assert shade["min_m"] == pytest.approx(ground.min())
    assert shade["max_m"] == pytest.approx(ground.max())
    assert r.json()["profile"] is None


def test_a_large_maps_hillshade_is_at_most_512_pixels_a_side(api):
    definition = api.get("/api/presets/terrain-ridge").json()["scenario"]
    definition["map"]["cells"] = [1200, 600]
    definition["map"]["origin"] = [-600, -300]
    r = api.post("/api/terrain", json={"scenario": definition})
    assert r.status_code == 200, r.json()
    shade = r.json()["hillshade"]
    assert (shade["width"], shade["height"]) == (512, 256)
    assert len(shade["png"]) < 1_000_000


def test_a_scenario_without_terrain_has_no_hillshade(api):
    r = api.post("/api/terrain", json={"scenario": FOUR})
    assert r.status_code == 400
    assert r.json()["detail"]["message"] == (
        "<scenario>: terrain: the scenario has no [terrain] (the presets terrain-valley-radar, "
        "terrain-ridge, terrain-jacksboro have)"
    )


def test_the_profile_follows_the_route_over_the_ground(api):
    result = api.post("/api/plan", json={"scenario": RIDGE, "planner": "optimal"}).json()
    assert result["status"] == "found" and len(result["altitudes_m"]) == len(result["waypoints"])
    r = api.post("/api/terrain", json={"scenario": RIDGE, "hillshade": False, "result": result})
    assert r.status_code == 200, r.json()
    assert r.json()["hillshade"] is None
    p = r.json()["profile"]
    assert p["route_altitude_m"] == pytest.approx(result["altitudes_m"])
    # distance flown over the ground (the 3D length also counts the climbs)
    w = np.asarray(result["waypoints"])
    track_km = float(np.hypot(*np.diff(w, axis=0).T).sum()) * 1.0
    assert p["route_distance_km"][-1] == pytest.approx(track_km)
    assert p["distance_km"][-1] == pytest.approx(track_km)
    assert track_km < result["length_km"]
    ground = antroute.load_scenario("terrain-ridge").ground_heights()
    # the first sample is the start's cell (-22, 0): grid point (2, 24)
    assert p["terrain_m"][0] == pytest.approx(ground[24, 2])
    # the route clears the terrain at its waypoints by the UAV's min_clearance_m (100 m)
    at = np.interp(p["route_distance_km"], p["distance_km"], p["terrain_m"])
    assert np.all(np.asarray(p["route_altitude_m"]) - at >= 100 - 1e-6)
    assert all(len(m["altitude_m"]) == len(p["distance_km"]) for m in p["masks_m"])
    assert len(p["distance_km"]) <= 2000


# ---- fly --------------------------------------------------------------------------------------


def cli_fly(*args: str) -> dict:
    out = subprocess.run(
        [sys.executable, "-m", "antroute.cli", "fly", *args, "--json", "-", "--quiet"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def without_timings(out: dict) -> dict:
    out = json.loads(json.dumps(out))
    for e in out["flight"]["events"]:
        e.pop("replan_ms"), e.pop("late")
    return out


def test_fly_with_a_pop_up_is_antroute_fly(api):
    body = {
        "scenario": FOUR,
        "planner": "aco",
        "seed": 2,
        "pop_ups": [{"at_km": 40, "center": [2, 3], "radius": 3}],
    }
    r = api.post("/api/fly", json=body)
    assert r.status_code == 200, r.json()
    served = r.json()
    cli = cli_fly("paper-four-threats", "--seed", "2", "--pop-up", "at_km=40,center=2,3,radius=3")
    assert without_timings(served) == without_timings(cli)
    event = served["flight"]["events"][0]
    assert event["status"] == "replanned"
    assert event["route_before"] != event["route_after"]
    assert served["flight"]["feasible"] is True


def test_fly_without_pop_ups_flies_the_planned_route(api):
    r = api.post("/api/fly", json={"scenario": FOUR, "planner": "optimal"})
    assert r.status_code == 200
    out = r.json()
    assert out["flight"]["flown_waypoints"] == out["planned_waypoints"]
    assert out["flight"]["status"] == "arrived" and out["flight"]["events"] == []


def test_fly_names_the_bad_pop_up_and_its_field(api):
    bad = {"at_km": 40, "center": [99, 3], "radius": 3}
    body = {"scenario": FOUR, "planner": "optimal", "pop_ups": [bad]}
    r = api.post("/api/fly", json=body)
    assert r.status_code == 400
    assert r.json()["detail"]["message"] == (
        "pop_ups[0]: radar.center: must lie on the map (x from -16 to 15, y from -16 to 15), "
        "got [99, 3]"
    )
    body["pop_ups"] = [{"at_km": 400, "center": [2, 3], "radius": 3}]
    r = api.post("/api/fly", json=body)
    assert r.status_code == 400
    assert r.json()["detail"]["message"] == (
        "pop_ups[0]: at_km must be within the route planned before take-off "
        "(0 to 110.597 km), got 400"
    )
    r = api.post("/api/fly", json={"scenario": FOUR, "planner": "rrt"})
    assert r.status_code == 422
    r = api.post("/api/fly", json={"scenario": FOUR, "pheromone_strategy": "nope"})
    assert r.status_code == 400
    assert r.json()["detail"]["message"] == (
        "parameter `pheromone_strategy`: unknown strategy `nope`; choose one of keep, restart, "
        "eta, cold"
    )


def test_fly_keeps_the_servers_limits():
    with client(max_walks=1000) as c:
        r = c.post("/api/fly", json={"scenario": FOUR, "parameters": {"ants": 50}})
    assert r.status_code == 400
    assert r.json()["detail"]["message"] == (
        "parameter `ants x iterations`: 10,000 walks; this server runs at most 1,000 (--max-walks)"
    )


def test_a_flight_ends_where_the_uav_is_at_the_servers_time_limit():
    # the colony's plan before take-off alone takes longer than a millisecond
    with client(time_limit_s=0.001) as c:
        r = c.post("/api/fly", json={"scenario": FOUR, "planner": "aco"})
    assert r.status_code == 200, r.json()
    flight = r.json()["flight"]
    assert flight["status"] == "in_flight"
    assert flight["flown_length_km"] < flight["planned_length_km"]


def test_a_flights_replans_count_against_max_walks():
    with client(max_walks=20_000) as c:
        body = {"scenario": FOUR, "parameters": {"ants": 50}, "replan_iterations": 1000}
        r = c.post("/api/fly", json=body)
    assert r.status_code == 400
    assert r.json()["detail"]["message"] == (
        "parameter `ants x iterations`: 50,000 walks; this server runs at most 20,000 (--max-walks)"
    )
