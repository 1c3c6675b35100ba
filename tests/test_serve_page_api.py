"""The API behind the page's compare panel (`antroute serve`): a comparison runs its planners at
once and gives `antroute compare`'s table."""

import threading

import pytest
from fastapi.testclient import TestClient

import antroute
from antroute.compare import compare, table_rows
from antroute.serve import ServeConfig, create_app
from antroute.serve import runs as serve_runs

FOUR = antroute.preset_toml("paper-four-threats")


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


def test_compare_refuses_an_unknown_planner_and_more_runs_than_the_server_takes():
    with client(max_runs=1, max_queued=2) as c:
        r = c.post("/api/compare", json={"scenario": FOUR, "planners": ["aco", "nope"]})
        assert r.status_code == 400
        assert r.json()["detail"]["message"] == (
            "parameter `planner`: unknown planner `nope`; choose one of aco, optimal, astar, "
            "theta-star, hybrid-astar, rrt, rrt-star"
        )
        r = c.post("/api/compare", json={"scenario": FOUR, "planners": ["aco"], "seeds": 4})
        assert r.status_code == 400
        assert r.json()["detail"]["message"] == (
            "seeds: 4 runs compared; this server takes at most 3 at once "
            "(--max-runs + --max-queued)"
        )
