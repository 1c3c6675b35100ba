"""The Python API as a user relies on it: feasible routes, reproducibility, clear errors."""

import json
import threading

import numpy as np
import pytest

import antroute


def test_presets_are_listed_and_loadable():
    names = [name for name, _ in antroute.list_presets()]
    assert names == [
        "paper-threat-free",
        "paper-two-transverse",
        "paper-two-longitudinal",
        "paper-two-adjusted",
        "paper-three-threats",
        "paper-four-threats",
    ]
    for name in names:
        assert antroute.load_scenario(name).name == name


def test_plan_returns_a_feasible_route_with_every_field():
    r = antroute.plan("paper-four-threats", seed=3, ants=30, iterations=80)
    assert r.status == "found" and r.feasible
    assert r.turn_violations == 0 and r.threat_violations == 0
    assert r.waypoints[0] == [-11, -14] and r.waypoints[-1] == [11, 15]
    assert r.waypoints_km[0] == [-33, -42]
    assert r.length_km == pytest.approx(3 * r.length_cells)
    assert r.max_turn_deg <= 30
    assert r.min_clearance_km >= 0
    assert r.path_source in ("pheromone", "best_ant")
    assert r.steps_total == sum(it["steps"] for it in r.per_iteration)
    assert r.steps_first_iteration == r.per_iteration[0]["steps"]
    assert (r.iterations, r.ants, r.seed) == (80, 30, 3)
    assert r.parameters["variant"] == "mmas" and r.parameters["ants"] == 30
    assert r.colony_length_cells >= r.refined_length_cells == r.length_cells
    assert r.r_min_km == pytest.approx(6.798, abs=1e-3)
    assert isinstance(r.pheromone, np.ndarray) and r.pheromone.shape == (32, 32)
    assert r.pheromone.min() > 0
    data = json.loads(r.to_json())
    for key in [
        "scenario", "planner", "status", "feasible", "length_km", "length_cells", "waypoints",
        "headings_deg", "max_turn_deg", "turn_violations", "threat_violations",
        "min_clearance_km", "exposure", "path_source", "steps_total", "steps_first_iteration",
        "iterations", "ants", "seed", "parameters", "elapsed_ms", "per_iteration",
    ]:  # fmt: skip
        assert key in data, key


def test_same_seed_same_route_other_seed_other_walks():
    a = antroute.plan("paper-three-threats", seed=5, ants=20, iterations=40)
    b = antroute.plan("paper-three-threats", seed=5, ants=20, iterations=40)
    c = antroute.plan("paper-three-threats", seed=6, ants=20, iterations=40)
    assert a.waypoints == b.waypoints and a.per_iteration == b.per_iteration
    assert np.array_equal(a.pheromone, b.pheromone)
    assert a.per_iteration != c.per_iteration


def test_seed_none_is_drawn_and_recorded():
    r = antroute.plan("paper-two-adjusted", ants=5, iterations=5)
    again = antroute.plan("paper-two-adjusted", seed=r.seed, ants=5, iterations=5)
    assert again.waypoints == r.waypoints


def test_enclosed_target_is_no_path(enclosed_toml):
    r = antroute.plan(enclosed_toml, seed=1)
    assert r.status == "no_path" and not r.feasible and r.waypoints == []
    assert r.length_km is None


def test_scenario_errors_name_file_and_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        antroute.preset_toml("paper-four-threats").replace("radius = 3", "radius = 0", 1)
    )
    with pytest.raises(antroute.ScenarioError) as e:
        antroute.load_scenario(bad)
    rule = "must be a positive finite number of cells, got 0"
    assert str(e.value) == f"{bad}:24: radar[0].radius: {rule}"
    assert isinstance(e.value, ValueError)
    with pytest.raises(antroute.ScenarioError, match="no such scenario file or preset"):
        antroute.load_scenario("paper-five-threats")


def test_parameter_errors_name_the_parameter():
    with pytest.raises(
        antroute.ParameterError, match=r"^parameter `rho`: must be in \(0, 1\], got 0"
    ):
        antroute.plan("paper-four-threats", seed=1, rho=0)
    with pytest.raises(antroute.ParameterError, match="did you mean `iterations`"):
        antroute.plan("paper-four-threats", seed=1, iteration=10)
    with pytest.raises(antroute.ParameterError, match="unknown planner `dijkstra`"):
        antroute.plan("paper-four-threats", "dijkstra", seed=1)
    with pytest.raises(antroute.LimitError, match="ants"):
        antroute.plan("paper-four-threats", seed=1, ants=10**9)
    with pytest.raises(antroute.ParameterError, match="seed"):
        antroute.plan("paper-four-threats", seed=-1)


def test_numpy_parameters_are_accepted():
    r = antroute.plan("paper-two-adjusted", seed=np.int64(2), ants=np.int64(5), alpha=np.float64(2))
    assert r.ants == 5


def test_progress_callback_sees_the_last_iteration():
    calls = []
    antroute.plan(
        "paper-two-adjusted", seed=1, ants=5, iterations=30, progress=lambda *a: calls.append(a)
    )
    assert calls and calls[-1][:2] == (30, 30)


def test_an_exception_in_the_progress_callback_stops_the_plan():
    def boom(*_):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        antroute.plan("paper-four-threats", seed=1, iterations=100000, progress=boom)


def test_gil_is_released_so_threads_plan_in_parallel():
    results = {}

    def worker(seed):
        results[seed] = antroute.plan("paper-four-threats", seed=seed, ants=20, iterations=50)

    threads = [threading.Thread(target=worker, args=(s,)) for s in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for seed, r in results.items():
        alone = antroute.plan("paper-four-threats", seed=seed, ants=20, iterations=50)
        assert r.waypoints == alone.waypoints


def test_scenario_toml_round_trip():
    s = antroute.load_scenario("paper-four-threats")
    again = antroute.Scenario.from_toml(s.to_toml(), "again.toml")
    assert again == s
