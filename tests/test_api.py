"""The Python API as a user relies on it: feasible routes, reproducibility, clear errors."""

import concurrent.futures
import copy
import json
import math
import pickle
import re
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import antroute
from antroute import _core
from antroute.api import resolve_parameters


def test_presets_are_listed_and_loadable():
    names = [name for name, _ in antroute.list_presets()]
    assert names == [
        "paper-threat-free",
        "paper-two-transverse",
        "paper-two-longitudinal",
        "paper-two-adjusted",
        "paper-three-threats",
        "paper-four-threats",
        "terrain-valley-radar",
        "terrain-ridge",
        "terrain-jacksboro",
        "c172x-four-threats",
        "c172x-slalom",
        "f16-four-threats",
        "fleet-four-threats",
        "fleet-terrain-ridge",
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
    # Two plans of 0.4 s each on two threads. The progress callback runs inside a plan (every
    # 50 ms); were the GIL held while the engine runs, the other thread could not run any Python
    # until that plan returned, so the spans of the two plans' callbacks could not overlap.
    spans = {}

    def worker(seed):
        seen = []
        antroute.plan(
            "paper-four-threats",
            seed=seed,
            ants=20,
            iterations=1_000_000,
            time_limit_s=0.4,
            progress=lambda *_: seen.append(time.perf_counter()),
        )
        spans[seed] = (seen[0], seen[-1])

    threads = [threading.Thread(target=worker, args=(s,)) for s in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    (a0, a1), (b0, b1) = spans[0], spans[1]
    assert max(a0, b0) < min(a1, b1), f"the plans ran one after the other: {spans}"

    results = {}

    def same(seed):
        results[seed] = antroute.plan("paper-four-threats", seed=seed, ants=20, iterations=50)

    threads = [threading.Thread(target=same, args=(s,)) for s in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for seed, r in results.items():
        alone = antroute.plan("paper-four-threats", seed=seed, ants=20, iterations=50)
        assert r.waypoints == alone.waypoints


def test_exceptions_carry_path_line_and_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        antroute.preset_toml("paper-four-threats").replace("radius = 3", "radius = 0", 1)
    )
    with pytest.raises(antroute.ScenarioError) as e:
        antroute.load_scenario(bad)
    assert (e.value.path, e.value.line, e.value.field) == (str(bad), 24, "radar[0].radius")
    with pytest.raises(antroute.ParameterError) as e:
        antroute.plan("paper-four-threats", seed=1, rho=2)
    assert (e.value.path, e.value.line, e.value.field) == (None, None, "rho")
    with pytest.raises(antroute.LimitError) as e:
        antroute.plan("paper-four-threats", seed=1, ants=10**6)
    assert (e.value.path, e.value.line, e.value.field) == (None, None, "ants")
    text = (
        '{\n "start": [-11, -14],\n "target": [11, 15],\n'
        ' "map": {"cells": [32, 32], "cell_km": "3"}\n}'
    )
    with pytest.raises(antroute.ScenarioError) as e:
        antroute.Scenario.from_json(text, "s.json")
    assert str(e.value) == 's.json:4: map.cell_km: must be a number, got string "3"'
    assert (e.value.path, e.value.line, e.value.field) == ("s.json", 4, "map.cell_km")


def _plan_in_a_worker(scenario):
    return antroute.plan(scenario, seed=2, ants=5, iterations=5).length_km


def test_scenarios_pickle_copy_and_travel_to_process_pools():
    s = antroute.load_scenario("paper-four-threats")
    for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
        back = pickle.loads(pickle.dumps(s, protocol))
        assert back == s and back.source == "paper-four-threats"
    assert copy.copy(s) == s and copy.deepcopy(s) == s
    from_text = antroute.Scenario.from_toml(s.to_toml(), "mine.toml")
    assert pickle.loads(pickle.dumps(from_text)).source == "mine.toml"
    with concurrent.futures.ProcessPoolExecutor(max_workers=1) as pool:
        length = pool.submit(_plan_in_a_worker, s).result()
    assert length == _plan_in_a_worker(s)


def test_whole_number_parameters_get_one_message():
    rule = "parameter `ants`: must be a whole number from 1 to 100000, got"
    with pytest.raises(antroute.ParameterError, match=f"^{re.escape(rule)} 50.0$"):
        antroute.plan("paper-four-threats", seed=1, ants=50.0)
    with pytest.raises(antroute.ParameterError, match=f"^{re.escape(rule)} 0$"):
        antroute.plan("paper-four-threats", seed=1, ants=0)
    with pytest.raises(
        antroute.ParameterError,
        match=r"^parameter `threads`: must be a whole number from 0 to 1024 \(0 = the engine's "
        r"choice\), got 1.5$",
    ):
        antroute.plan("paper-four-threats", seed=1, threads=1.5)


@pytest.mark.parametrize(
    ("value", "shown"), [(math.nan, "NaN"), (math.inf, "inf"), (-math.inf, "-inf")]
)
def test_non_finite_parameters_are_refused_by_name(value, shown):
    with pytest.raises(
        antroute.ParameterError, match=rf"^parameter `alpha`: must be in \[0, 20\], got {shown}$"
    ):
        antroute.plan("paper-four-threats", seed=1, alpha=value)
    with pytest.raises(antroute.ParameterError, match=r"^parameter `time_limit_s`: must be a "):
        resolve_parameters("aco", time_limit_s=value)
    with pytest.raises(
        antroute.ParameterError,
        match=r"^parameter `time_limit_s`: must be a positive number of seconds up to 1e6, "
        r"got 1e20$",
    ):
        antroute.plan("paper-four-threats", seed=1, time_limit_s=1e20)


def test_the_core_lists_every_choice():
    assert _core.HEURISTICS == ["original", "improved", "geodesic", "progress"]
    assert _core.VARIANTS == ["paper", "mmas"]
    assert _core.PHEROMONES == ["cell", "move"]
    assert _core.RADAR_MODES == ["forbid", "weigh"]
    for h in _core.HEURISTICS:
        assert resolve_parameters("aco", heuristic=h)["heuristic"] == h
    out = subprocess.run(
        [sys.executable, "-m", "antroute.cli", "plan", "paper-two-adjusted", "--iterations", "3",
         "--heuristic", "progress"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr


def test_unreachable_target_says_so_and_certify_proves_it(enclosed_toml):
    r = antroute.plan(enclosed_toml, seed=1, certify=True)
    data = json.loads(r.to_json())
    assert data["termination"] == "unreachable" and data["iterations"] == 0
    assert data["path_source"] is None
    assert data["optimal_status"] == "no_path" and "optimal_length_km" not in data
    found = json.loads(
        antroute.plan("paper-two-adjusted", seed=1, iterations=5, certify=True).to_json()
    )
    assert found["optimal_status"] == "found" and found["optimal_length_km"] > 0


def test_results_fill_in_the_step_limit_and_say_how_many_threads_ran():
    r = antroute.plan("paper-four-threats", seed=1, ants=5, iterations=3)
    assert r.parameters["max_steps"] == 4 * (32 + 32)
    assert json.loads(r.to_json())["threads"] == 1
    two = antroute.plan("paper-four-threats", seed=1, ants=5, iterations=3, threads=2)
    assert json.loads(two.to_json())["threads"] == 2
    assert resolve_parameters("aco")["max_steps"] is None


def test_a_time_limit_bounds_the_set_up_too():
    s = antroute.generate_scenario(size=256, seed=3)
    r = antroute.plan(s, seed=1, time_limit_s=0.001)
    data = json.loads(r.to_json())
    assert data["termination"] == "time_limit" and data["iterations"] == 0
    assert data["status"] == "no_path"


def test_scenario_toml_round_trip():
    s = antroute.load_scenario("paper-four-threats")
    again = antroute.Scenario.from_toml(s.to_toml(), "again.toml")
    assert again == s


def test_a_live_observer_sees_every_iteration_and_changes_nothing_of_the_route():
    updates = []
    r = antroute.plan(
        "paper-four-threats",
        seed=3,
        iterations=40,
        live=updates.append,
        live_every_s=0,
        live_pheromone=True,
    )
    plain = antroute.plan("paper-four-threats", seed=3, iterations=40)
    assert r.waypoints == plain.waypoints
    seen = [row for u in updates for row in u.iterations]
    assert seen == r.per_iteration
    assert updates[-1].pheromone.shape == (32, 32)
    np.testing.assert_array_equal(updates[-1].pheromone, r.pheromone)
    lengths = [row["best_length_cells"] for row in seen if row["best_length_cells"]]
    best = updates[-1].best_route
    assert best[0] == [-11.0, -14.0] and best[-1] == [11.0, 15.0]
    assert sum(np.hypot(*np.diff(np.asarray(best), axis=0).T)) == pytest.approx(min(lengths))


def test_a_live_observer_returning_false_stops_the_colony_as_interrupted():
    calls = []

    def stop_at_third(update):
        calls.append(update)
        return len(calls) < 3

    r = antroute.plan(
        "paper-four-threats", seed=3, iterations=500, live=stop_at_third, live_every_s=0
    )
    assert (r.termination, r.iterations, r.feasible) == ("interrupted", 3, True)


def test_live_every_s_out_of_range_names_the_parameter():
    with pytest.raises(antroute.ParameterError, match=r"live_every_s.*from 0 to 3600 seconds"):
        antroute.plan("paper-threat-free", live=print, live_every_s=-1)
