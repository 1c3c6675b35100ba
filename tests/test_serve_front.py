"""`POST /api/pareto` of `antroute serve` through the ASGI test client: the exact front as
`antroute.pareto` computes it, in risk mode and on any flat scenario; the core's messages for
what the front refuses; a search stopped at the server's wall-clock limit."""

import pytest
from fastapi.testclient import TestClient

import antroute
from antroute.serve import ServeConfig, create_app

FOUR = antroute.preset_toml("paper-four-threats")
RISK = FOUR.replace("detection_at_radius = 0.1", 'detection_at_radius = 0.1\nmode = "risk"')


def client(**settings) -> TestClient:
    settings.setdefault("allow_hosts", ["testserver"])
    return TestClient(create_app(ServeConfig(**settings)))


@pytest.fixture(scope="module")
def api():
    with client() as c:
        yield c


def test_the_served_front_is_the_one_antroute_pareto_computes(api):
    r = api.post("/api/pareto", json={"scenario": FOUR})
    assert r.status_code == 200, r.text
    served = r.json()
    direct = antroute.pareto(antroute.Scenario.from_toml(FOUR, "<scenario>"))
    for key in ("front", "knee", "labels", "forbid_route", "complete", "max_length_km"):
        assert served[key] == direct[key], key
    assert len(served["front"]) == 169 and served["knee"] == 90
    assert served["scenario_definition"]["name"] == "paper-four-threats"


def test_the_served_colony_front_is_the_one_antroute_pareto_computes_for_its_seed(api):
    r = api.post("/api/pareto", json={"scenario": RISK, "planner": "aco", "seed": 3})
    assert r.status_code == 200, r.text
    served = r.json()
    direct = antroute.pareto(antroute.Scenario.from_toml(RISK, "<scenario>"), planner="aco", seed=3)
    for key in ("front", "knee", "hypervolume", "hypervolume_ratio", "colonies", "seed"):
        assert served[key] == direct[key], key
    assert served["planner"] == "aco" and 0.99 <= served["hypervolume_ratio"] <= 1.0 + 1e-12
    r = api.post("/api/pareto", json={"scenario": RISK, "planner": "rrt"})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "planner"]


def test_a_risk_mode_scenario_has_the_same_front(api):
    risk = api.post("/api/pareto", json={"scenario": RISK}).json()
    forbid = api.post("/api/pareto", json={"scenario": FOUR}).json()
    # the front opens the radar areas whatever the mode: it is the risk-mode problem's
    assert risk["front"] == forbid["front"] and risk["knee"] == forbid["knee"]


def test_a_length_bound_keeps_the_front_within_it(api):
    r = api.post("/api/pareto", json={"scenario": FOUR, "max_length_km": 120})
    assert r.status_code == 200, r.text
    front = r.json()["front"]
    full = api.post("/api/pareto", json={"scenario": FOUR}).json()["front"]
    assert front == [p for p in full if p["length_km"] <= 120]
    assert r.json()["max_length_km"] == 120


def test_the_front_refuses_terrain_a_fleet_and_a_bad_bound_naming_the_field(api):
    ridge = antroute.preset_toml("terrain-ridge")
    r = api.post("/api/pareto", json={"scenario": ridge, "planner": "aco"})
    assert r.status_code == 400
    detail = r.json()["detail"]
    assert "the colonies' front plans on flat maps only" in detail["message"]
    assert detail["field"] == "terrain"
    r = api.post("/api/pareto", json={"scenario": antroute.preset_toml("fleet-four-threats")})
    assert r.status_code == 400
    assert r.json()["detail"]["field"] == "member"
    assert "has no one front; the front is one UAV's" in r.json()["detail"]["message"]
    r = api.post("/api/pareto", json={"scenario": FOUR, "max_length_km": 0})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "max_length_km"]
    r = api.post("/api/pareto", json={"scenario": FOUR.replace("cell_km = 3.0", "cell_km = -3")})
    assert r.status_code == 400 and r.json()["detail"]["field"] == "map.cell_km"


def test_a_front_search_over_the_servers_time_limit_is_stopped_in_the_engine():
    # 96 x 96 with 8 to 12 radars: about 2.5 million labels, far more than the limit allows
    big = antroute.generate_scenario(size=96, threats=(8, 12), seed=1).to_toml()
    with client(time_limit_s=0.001) as c:
        r = c.post("/api/pareto", json={"scenario": big})
    assert r.status_code == 400
    assert r.json()["detail"]["message"] == (
        "the front's search was stopped at the server's limit of 0.001 s (--time-limit)"
    )


def test_a_front_over_terrain_is_stopped_at_the_servers_time_limit():
    # the hazard table of a front over terrain calls no progress: the engine stops itself
    ridge = antroute.preset_toml("terrain-ridge")
    with client(time_limit_s=0.001) as c:
        r = c.post("/api/pareto", json={"scenario": ridge})
    assert r.status_code == 400
    assert r.json()["detail"]["message"] == (
        "the front's search was stopped at the server's limit of 0.001 s (--time-limit)"
    )
