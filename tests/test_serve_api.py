"""`antroute serve`'s JSON API through the ASGI test client: every endpoint, the core's messages
on bad input, the safety rules (Host, size, runs at once), live streams that end in the same
route as `antroute plan`, and cancellation that stops the engine."""

import json
import math
import subprocess
import sys
import time

import pytest
from fastapi.testclient import TestClient

import antroute
from antroute.serve import ServeConfig, create_app

FOUR = antroute.preset_toml("paper-four-threats")


def client(**settings) -> TestClient:
    settings.setdefault("allow_hosts", ["testserver"])
    return TestClient(create_app(ServeConfig(**settings)))


@pytest.fixture(scope="module")
def api():
    with client() as c:
        yield c


def read_events(response) -> list[tuple[str, dict]]:
    events, kind = [], None
    for line in response.iter_lines():
        if line.startswith("event: "):
            kind = line[len("event: ") :]
        elif line.startswith("data: "):
            events.append((kind, json.loads(line[len("data: ") :])))
    return events


def cli_plan(*args: str) -> dict:
    out = subprocess.run(
        [sys.executable, "-m", "antroute.cli", "plan", *args, "--json", "-", "--quiet"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_presets_list_and_one_preset_as_json_and_toml(api):
    names = [p["name"] for p in api.get("/api/presets").json()]
    assert names == [n for n, _ in antroute.list_presets()]
    body = api.get("/api/presets/paper-four-threats").json()
    assert body["toml"] == FOUR
    assert body["scenario"]["radar"][0] == {"center": [-4.0, 0.0], "radius": 3.0}


def test_an_unknown_preset_is_404_with_the_cores_message_and_never_reads_a_path(api, tmp_path):
    r = api.get("/api/presets/nope")
    assert r.status_code == 404
    assert r.json()["detail"]["message"].startswith(
        "nope: no such scenario file or preset; the presets are: paper-threat-free, "
    )
    scenario = tmp_path / "secret.toml"
    scenario.write_text(FOUR)
    r = api.get(f"/api/presets/{scenario}")
    assert r.status_code == 404


def test_validate_gives_r_min_and_warnings(api):
    r = api.post("/api/validate", json={"scenario": FOUR})
    assert r.status_code == 200
    assert r.json()["r_min_km"] == pytest.approx(6.798108086519521)
    # both turn models' radii: eq. 3 (used) and a level turn at 15 g
    assert r.json()["r_min_paper_km"] == pytest.approx(6.798108086519521)
    assert r.json()["r_min_level_km"] == pytest.approx(6.798108086519521 * 15 / (224**0.5))
    assert r.json()["warnings"] == []


def test_a_bad_scenario_is_400_with_the_cores_message_field_and_line(api):
    bad = FOUR.replace("turn_limit_deg = 30", "turn_limit_deg = 200")
    for path in ("/api/validate", "/api/plan", "/api/runs"):
        r = api.post(path, json={"scenario": bad})
        assert r.status_code == 400, path
        assert r.json()["detail"] == {
            "message": "<scenario>:14: uav.turn_limit_deg: must be in (0, 180] degrees, got 200",
            "field": "uav.turn_limit_deg",
            "line": 14,
        }


def test_a_bad_parameter_is_400_with_the_cores_message(api):
    r = api.post("/api/plan", json={"scenario": FOUR, "parameters": {"rho": 2}})
    assert r.status_code == 400
    with pytest.raises(antroute.ParameterError) as core:
        antroute.plan("paper-four-threats", rho=2)
    assert r.json()["detail"]["message"] == str(core.value)


def test_a_scenario_naming_a_dem_file_is_refused_without_reading_it(api):
    definition = api.get("/api/presets/terrain-jacksboro").json()["scenario"]
    definition["terrain"]["dem"] = "/etc/passwd"
    del definition["terrain"]["heights_m"]
    r = api.post("/api/validate", json={"scenario": definition})
    assert r.status_code == 400
    assert r.json()["detail"]["message"].startswith(
        "<scenario>: terrain.dem: the server reads no file a request names"
    )


def test_a_zone_with_a_vertex_added_mid_edge_keeps_its_order_and_the_route_avoids_it(api):
    # the page's mid-edge handle puts the new vertex between its edge's ends: here the south
    # edge of a square on the straight line from start to target, its new vertex dragged south
    definition = api.get("/api/presets/paper-threat-free").json()["scenario"]
    square = [[-4.0, -4.0], [4.0, -4.0], [4.0, 4.0], [-4.0, 4.0]]
    edited = [square[0], [0.0, -9.0], *square[1:]]
    plans = {}
    for name, polygon in (("square", square), ("edited", edited)):
        definition["no_fly"] = [{"polygon": polygon}]
        r = api.post("/api/validate", json={"scenario": definition})
        assert r.status_code == 200, r.json()
        assert r.json()["scenario"]["no_fly"][0]["polygon"] == polygon
        r = api.post("/api/plan", json={"scenario": definition, "planner": "optimal"})
        plans[name] = r.json()
        assert plans[name]["feasible"] is True and plans[name]["no_fly_violations"] == 0
    assert plans["edited"]["waypoints"] != plans["square"]["waypoints"]
    # a vertex too many is the core's message, naming the zone's polygon
    n = 10_001
    definition["no_fly"] = [
        {"polygon": [[round(3 * math.cos(2 * math.pi * k / n), 3),
                      round(3 * math.sin(2 * math.pi * k / n), 3)] for k in range(n)]}
    ]  # fmt: skip
    r = api.post("/api/validate", json={"scenario": definition})
    assert r.status_code == 400
    assert r.json()["detail"] == {
        "message": "<scenario>: no_fly[0].polygon: at most 10000 vertices are supported, got 10001",
        "field": "no_fly[0].polygon",
        "line": None,
    }


def test_plan_answers_the_result_json_of_antroute_plan_for_the_same_seed(api):
    r = api.post("/api/plan", json={"scenario": FOUR, "seed": 3})
    assert r.status_code == 200
    served, cli = r.json(), cli_plan("paper-four-threats", "--seed", "3")
    assert served.keys() == cli.keys()
    for key in ("waypoints", "length_km", "per_iteration", "seed", "termination"):
        assert served[key] == cli[key], key


def test_the_scenario_as_a_json_object_and_as_geojson_plans_too(api):
    definition = api.get("/api/presets/paper-four-threats").json()["scenario"]
    r = api.post("/api/plan", json={"scenario": definition, "planner": "optimal"})
    assert r.status_code == 200 and r.json()["feasible"] is True
    geojson = {
        "type": "FeatureCollection",
        "antroute": {"name": "two-points", "map": {"geo_origin": [47.0, 8.0], "cell_km": 3.0}},
        "features": [
            {"type": "Feature", "geometry": {"type": "Point", "coordinates": [8.0, 47.0]},
             "properties": {"role": "start"}},
            {"type": "Feature", "geometry": {"type": "Point", "coordinates": [8.5, 47.3]},
             "properties": {"role": "target"}},
        ],
    }  # fmt: skip
    r = api.post("/api/validate", json={"scenario": geojson})
    assert r.status_code == 200, r.json()
    assert r.json()["name"] == "two-points"


def test_a_run_streams_iterations_then_the_same_result_as_the_cli(api):
    start = api.post("/api/runs", json={"scenario": FOUR, "seed": 3})
    assert start.status_code == 202
    run = start.json()["id"]
    with api.stream("GET", f"/api/runs/{run}/events") as s:
        assert s.headers["content-type"].startswith("text/event-stream")
        events = read_events(s)
    kinds = [k for k, _ in events]
    assert kinds[0] == "status" and kinds[-1] == "result"
    assert "iteration" in kinds and kinds.count("result") == 1
    iterations = [d for k, d in events if k == "iteration"]
    # no iteration is lost: the histories together are the result's per-iteration table
    result = events[-1][1]
    assert [row for d in iterations for row in d["history"]] == result["per_iteration"]
    assert iterations[0]["pheromone"]["rows"] == 32
    assert len(iterations[0]["pheromone"]["levels"]) == 32 * 32
    assert iterations[-1]["best_route"][0] == [-11.0, -14.0]
    assert result["waypoints"] == cli_plan("paper-four-threats", "--seed", "3")["waypoints"]
    # read, the run is gone
    assert api.get(f"/api/runs/{run}").status_code == 404


def test_a_run_with_trajectory_streams_the_flyable_trajectory_of_antroute_plan(api):
    start = api.post("/api/runs", json={"scenario": FOUR, "trajectory": True})
    with api.stream("GET", f"/api/runs/{start.json()['id']}/events") as s:
        kind, result = read_events(s)[-1]
    assert kind == "result"
    cli = cli_plan("paper-four-threats", "--trajectory")
    for key in ("trajectory", "trajectory_length_km", "bound_length_km"):
        assert result[key] == cli[key], key
    assert result["trajectory"]["source"] == "tangent"


def test_delete_stops_the_colony_in_the_engine_and_the_result_says_interrupted(api):
    body = {"scenario": FOUR, "seed": 1, "parameters": {"iterations": 1_000_000}}
    run = api.post("/api/runs", json=body).json()["id"]
    with api.stream("GET", f"/api/runs/{run}/events") as s:
        events = []
        started = time.monotonic()
        kind = None
        for line in s.iter_lines():
            if line.startswith("event: "):
                kind = line[len("event: ") :]
            elif line.startswith("data: "):
                events.append((kind, json.loads(line[6:])))
                if kind == "iteration" and len(events) == 3:
                    assert api.delete(f"/api/runs/{run}").status_code == 202
                if kind in ("result", "error"):
                    break
    assert time.monotonic() - started < 30
    kind, result = events[-1]
    assert kind == "result"
    assert result["termination"] == "interrupted"
    assert 0 < result["iterations"] < 1_000_000
    assert result["feasible"] is True


def test_a_client_that_goes_away_stops_its_run_in_the_engine():
    with client(max_runs=1) as c:
        body = {"scenario": FOUR, "parameters": {"iterations": 1_000_000}}
        run = c.post("/api/runs", json=body).json()["id"]
        with c.stream("GET", f"/api/runs/{run}/events") as s:
            for line in s.iter_lines():
                if line.startswith("event: iteration"):
                    break  # and hang up
        # the one slot is free again: the next run starts and ends at once
        deadline = time.monotonic() + 20
        while c.app.app.state.runs.running and time.monotonic() < deadline:
            time.sleep(0.05)
        assert c.app.app.state.runs.running == 0
        quick = c.post("/api/plan", json={"scenario": FOUR, "parameters": {"iterations": 5}})
        assert quick.status_code == 200


def test_a_run_nobody_reads_is_cancelled():
    with client(max_runs=1, attach_timeout_s=0.2) as c:
        body = {"scenario": FOUR, "parameters": {"iterations": 1_000_000}}
        run = c.post("/api/runs", json=body).json()["id"]
        deadline = time.monotonic() + 20
        while c.get(f"/api/runs/{run}").status_code == 200 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert c.get(f"/api/runs/{run}").status_code == 404


def test_too_many_runs_is_429_naming_the_options():
    with client(max_runs=1, max_queued=0) as c:
        body = {"scenario": FOUR, "parameters": {"iterations": 1_000_000}}
        first = c.post("/api/runs", json=body)
        assert first.status_code == 202
        second = c.post("/api/runs", json=body)
        assert second.status_code == 429
        assert second.json()["detail"]["message"] == (
            "this server runs 1 plans at once and queues 0; all are taken, try again shortly "
            "(--max-runs, --max-queued)"
        )
        assert c.delete(f"/api/runs/{first.json()['id']}").status_code == 202


def test_a_queued_run_says_how_many_are_ahead():
    with client(max_runs=1, max_queued=2) as c:
        body = {"scenario": FOUR, "parameters": {"iterations": 1_000_000}}
        first = c.post("/api/runs", json=body).json()
        deadline = time.monotonic() + 10
        while c.get(f"/api/runs/{first['id']}").json()["status"] != "running":
            assert time.monotonic() < deadline
            time.sleep(0.02)
        second = c.post("/api/runs", json=body).json()
        assert (second["status"], second["ahead"]) == ("queued", 0)
        third = c.post("/api/runs", json=body).json()
        assert (third["status"], third["ahead"]) == ("queued", 1)
        for r in (first, second, third):
            c.delete(f"/api/runs/{r['id']}")


def test_the_servers_wall_clock_limit_ends_a_run_as_time_limit():
    with client(time_limit_s=0.3) as c:
        body = {"scenario": FOUR, "parameters": {"iterations": 1_000_000}}
        r = c.post("/api/plan", json=body)
        assert r.status_code == 200
        assert r.json()["termination"] == "time_limit"
        assert r.json()["parameters"]["time_limit_s"] == 0.3


def test_the_servers_wall_clock_limit_ends_a_run_of_every_planner_as_time_limit():
    # before, only the colony was given the limit: RRT* was stopped as `interrupted`
    with client(time_limit_s=0.3) as c:
        body = {"scenario": FOUR, "planner": "rrt-star", "parameters": {"iterations": 1_000_000}}
        r = c.post("/api/plan", json=body)
        assert r.status_code == 200
        assert r.json()["termination"] == "time_limit"
        assert r.json()["parameters"]["time_limit_s"] == 0.3
        # a planner's own shorter limit stands
        body = {"scenario": FOUR, "planner": "astar", "parameters": {"time_limit_s": 0.1}}
        assert c.post("/api/plan", json=body).json()["parameters"]["time_limit_s"] == 0.1


def test_max_cells_and_max_walks_lower_the_cores_limits():
    with client(max_cells=100, max_walks=1000) as c:
        r = c.post("/api/plan", json={"scenario": FOUR})
        assert r.status_code == 400
        assert r.json()["detail"]["message"] == (
            "<scenario>: map.cells: 32 x 32 = 1,024 cells; this server plans at most 100 "
            "(--max-cells)"
        )
    with client(max_walks=1000) as c:
        r = c.post("/api/plan", json={"scenario": FOUR, "parameters": {"ants": 50}})
        assert r.status_code == 400
        assert r.json()["detail"]["message"] == (
            "parameter `ants x iterations`: 10,000 walks; this server runs at most 1,000 "
            "(--max-walks)"
        )


def test_a_body_over_1_mib_is_413(api):
    r = api.post("/api/validate", json={"scenario": "#" * (1 << 20)})
    assert r.status_code == 413
    assert r.json()["detail"]["message"].endswith("at most 1,048,576 bytes are accepted")


def test_a_foreign_host_header_is_400_and_a_cross_site_origin_403(api):
    r = api.get("/api/presets", headers={"host": "attacker.example"})
    assert r.status_code == 400
    assert r.json()["detail"]["message"].startswith("Host header 'attacker.example'")
    r = api.post("/api/plan", json={"scenario": FOUR}, headers={"origin": "http://evil.example"})
    assert r.status_code == 403
    r = api.post("/api/plan", content=json.dumps({"scenario": FOUR}),
                 headers={"content-type": "text/plain"})  # fmt: skip
    assert r.status_code == 415
    # no CORS: nothing allows another origin to read an answer
    assert "access-control-allow-origin" not in api.get("/api/presets").headers


def test_loopback_names_are_allowed_by_default_and_nothing_else():
    with TestClient(create_app(ServeConfig())) as c:
        for host in ("127.0.0.1:8765", "localhost:8765", "[::1]:8765"):
            assert c.get("/api/presets", headers={"host": host}).status_code == 200, host
        assert c.get("/api/presets").status_code == 400  # "testserver"


def test_export_writes_what_antroute_export_writes(api, tmp_path):
    toml = FOUR.replace("[map]", "[map]\ngeo_origin = [47.0, 8.0]")
    result = api.post("/api/plan", json={"scenario": toml, "seed": 3}).json()
    (tmp_path / "r.json").write_text(json.dumps(result))
    for fmt, suffix in [("qgc-plan", "plan"), ("wpl", "waypoints"), ("kml", "kml"),
                        ("geojson", "geojson"), ("csv", "csv")]:  # fmt: skip
        r = api.post(f"/api/export?format={fmt}", json=result)
        assert r.status_code == 200, r.json()
        assert r.headers["content-disposition"].endswith(f'.{suffix}"')
        out = tmp_path / f"cli.{suffix}"
        subprocess.run([sys.executable, "-m", "antroute.cli", "export", str(tmp_path / "r.json"),
                        "--format", fmt, "--out", str(out)], check=True)  # fmt: skip
        assert r.text == out.read_text(), fmt
    plan = json.loads(api.post("/api/export?format=qgc-plan", json=result).text)
    items = plan["mission"]["items"]
    assert items[0]["params"][4:6] == pytest.approx(list(result["waypoints_latlon"][0]), abs=1e-9)
    again = api.post("/api/export?format=json", json=result)
    assert json.loads(again.text) == result


def test_export_of_a_result_without_a_geo_origin_says_so(api):
    result = api.post("/api/plan", json={"scenario": FOUR, "seed": 3}).json()
    r = api.post("/api/export?format=kml", json=result)
    assert r.status_code == 400
    assert "geo_origin" in r.json()["detail"]["message"]
    r = api.post("/api/export?format=shp", json=result)
    assert r.status_code == 422


def test_planners_lists_the_clis_names_and_defaults(api):
    body = api.get("/api/planners").json()
    # the one-UAV planners, then the fleet's (tests/test_serve_fleet_api.py)
    assert [p["name"] for p in body["planners"] if not p["fleet"]] == antroute.PLANNERS
    aco = body["planners"][0]
    assert aco["defaults"] == antroute.api.resolve_parameters("aco")
    assert body["limits"]["max_cells"] == antroute._core.MAX_MAP_CELLS
    # every parameter that takes a name has its choices (the page makes a list of them)
    named = {k for p in body["planners"] for k, v in p["defaults"].items() if isinstance(v, str)}
    assert named == set(body["choices"])
    assert body["choices"]["walk"] == antroute._core.WALKS


def test_the_page_and_its_script_are_served_from_the_package(api):
    page = api.get("/")
    assert page.status_code == 200 and "<canvas" in page.text
    assert api.get("/static/app.js").status_code == 200
    assert "cdn" not in page.text.lower() and "https://" not in page.text
    assert api.get("/docs").status_code == 200


def test_serve_refuses_bad_options_with_exit_2():
    out = subprocess.run(
        [sys.executable, "-m", "antroute.cli", "serve", "--port", "0"],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )
    assert out.returncode == 2
    assert out.stderr.strip() == "antroute: error: --port: must be from 1 to 65535, got 0"
