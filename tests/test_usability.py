"""What a new user meets first (issue 13): compare and sweep on every kind of problem, the
summary's wording, places given in degrees, tables in a narrow terminal, and a Python API that
works in notebooks and process pools."""

import copy
import json
import os
import pickle
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import antroute
import antroute.experiments.compare
from antroute.experiments import sweep


def run(*args, env=None, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)],
        capture_output=True,
        text=True,
        env={**os.environ, **(env or {})},
        cwd=cwd,
    )


GEO_TOML = """\
name = "geo"
start_latlon = [47.01, 8.01]
target_latlon = [47.5, 8.6]
[map]
cells = [40, 40]
cell_km = 3.0
origin = [-5, -5]
geo_origin = [47.0, 8.0]
[[radar]]
center_latlon = [47.25, 8.3]
radius_km = RADIUS
"""


def test_compare_on_an_enclosed_target_prints_no_path_rows_and_exits_1(enclosed_toml):
    out = run("compare", enclosed_toml, "--planners", "aco,optimal,astar", "--seeds", 2)
    assert out.returncode == 1, out.stderr
    assert "Traceback" not in out.stderr
    assert "no route: the target cannot be reached (proven on the lattice)" in out.stdout
    table = [line for line in out.stdout.splitlines() if line.startswith("│")]
    assert [line.split("│")[1].strip() for line in table] == ["aco", "optimal", "astar"]
    assert all("no_path" in line for line in table)


def test_compare_refuses_an_empty_planner_list_and_zero_seeds():
    out = run("compare", "paper-two-adjusted", "--planners", "")
    assert out.returncode == 2
    assert "--planners: give at least one planner" in out.stderr
    out = run("compare", "paper-two-adjusted", "--seeds", 0)
    assert out.returncode == 2
    assert "--seeds: must be a whole number of at least 1, got 0" in out.stderr


def test_compare_refuses_a_huge_seed_count_at_once():
    out = run("compare", "paper-two-adjusted", "--planners", "aco", "--seeds", 100_000_000)
    assert out.returncode == 2
    assert "100,000,000 runs requested; at most 1,000,000" in out.stderr


def test_compare_table_fits_an_80_column_terminal():
    out = run(
        "compare", "paper-two-adjusted", "--planners", "aco,optimal,rrt", "--seeds", 2,
        env={"COLUMNS": "80"},
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert max(len(line) for line in lines) <= 80
    assert "left out to fit 80 columns" in out.stdout
    wide = run("compare", "paper-two-adjusted", "--planners", "optimal", env={"COLUMNS": "200"})
    assert "left out" not in wide.stdout and "time ms" in wide.stdout


def test_sweep_takes_the_planner_as_a_grid_dimension(tmp_path):
    db = tmp_path / "p.sqlite"
    out = run(
        "sweep", "paper-two-adjusted", "--grid", "planner=aco,optimal", "alpha=1,2",
        "--set", "iterations=10", "--seeds", 2, "--out", db, "--workers", 1,
        env={"COLUMNS": "200"},
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    rows = sweep.load_rows(db)
    # aco: 2 alphas x 2 seeds; optimal takes neither alpha nor iterations: its 2 seeds once
    assert sorted((r["planner"], json.dumps(r["parameters"])) for r in rows) == sorted(
        [("aco", json.dumps({"alpha": a, "iterations": 10})) for a in (1, 2) for _ in range(2)]
        + [("optimal", "{}")] * 2
    )
    header = next(line for line in out.stdout.splitlines() if "parameters" in line)
    assert [c.strip() for c in header.strip("┃ ").split("┃")][-2:] == ["aco", "optimal"]
    # aco for both alphas; optimal, which takes no alpha, once and then "as above"
    assert out.stdout.count("2/2 feasible") == 3
    assert out.stdout.count("as above (optimal takes no alpha)") == 1


def test_sweep_with_a_fixed_planner(tmp_path):
    db = tmp_path / "o.sqlite"
    out = run("sweep", "paper-two-adjusted", "--set", "planner=optimal", "--seeds", 1, "--out", db)
    assert out.returncode == 0, out.stderr
    assert [r["planner"] for r in sweep.load_rows(db)] == ["optimal"]
    assert "planner optimal" in out.stdout


def test_sweep_refuses_a_parameter_no_planner_of_it_takes(tmp_path):
    out = run(
        "sweep", "paper-two-adjusted", "--grid", "planner=optimal,astar", "alpha=1,2",
        "--out", tmp_path / "x.db",
    )  # fmt: skip
    assert out.returncode == 2
    assert "parameter `alpha`: no planner of this sweep (optimal, astar) takes it" in out.stderr


def test_sweep_runs_each_colony_on_one_thread(tmp_path):
    spec = sweep.RunSpec(
        antroute.load_scenario("paper-two-adjusted").to_toml(), "x", "aco", {"iterations": 5}
    )
    row = sweep.run_spec(spec)
    result = json.loads(row["result"])
    assert result["parameters"]["threads"] == 1
    assert result["threads"] == 1
    assert json.loads(row["parameters"]) == {"iterations": 5}, "the key keeps the user's grid"


def test_plan_on_an_enclosed_target_says_why_without_leaking_none(enclosed_toml, tmp_path):
    out = run("plan", enclosed_toml, "--certify", "--json", tmp_path / "r.json")
    assert out.returncode == 1
    assert "no route: the target cannot be reached (proven on the lattice)" in out.stdout
    assert "None" not in out.stdout
    data = json.loads((tmp_path / "r.json").read_text())
    assert data["termination"] == "unreachable"
    assert data.get("optimal_length_km") is None and data["optimal_status"] == "no_path"


def test_the_time_limit_is_said_in_the_summary():
    scenario = antroute.generate_scenario(256, (40, 40), seed=1)
    r = antroute.plan(scenario, seed=0, iterations=1_000_000, time_limit_s=0.5)
    # how many iterations fit depends on the machine's load; that the run stopped does not
    assert r.termination == "time_limit" and r.iterations < 1_000_000
    from antroute.cli.plan import _summary

    assert f"stopped at the time limit after {r.iterations} iterations" in _summary(r)


def test_threads_option_and_the_threads_that_ran():
    out = run("plan", "paper-two-adjusted", "--threads", 2, "--iterations", 20, "--json", "-")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["parameters"]["threads"] == 2
    assert "engine time" in out.stderr and " thread" in out.stderr
    help_text = run("plan", "--help").stdout
    assert "--threads" in help_text


def test_every_heuristic_of_the_core_is_offered():
    out = run("plan", "paper-two-adjusted", "--heuristic", "progress", "--iterations", 5)
    assert out.returncode == 0, out.stderr
    from antroute import _core

    help_text = run("plan", "--help").stdout.replace("\n", " ")
    for h in _core.HEURISTICS:
        assert h in help_text


def test_version():
    out = run("--version")
    assert out.returncode == 0 and out.stdout.strip() == f"antroute {antroute.__version__}"


def test_places_in_degrees_report_the_users_key_and_value(tmp_path):
    path = tmp_path / "geo.toml"
    path.write_text(GEO_TOML.replace("RADIUS", "-1"))
    out = run("plan", path)
    assert out.returncode == 2
    assert out.stderr.strip() == (
        f"antroute: error: {path}: radar[0].radius_km: must be a positive finite number of km, "
        "got -1"
    )


def test_snapped_places_are_warned_of_with_the_distance(tmp_path):
    path = tmp_path / "geo.toml"
    path.write_text(GEO_TOML.replace("RADIUS", "6"))
    r = antroute.plan(antroute.load_scenario(path), seed=0, iterations=10)
    assert r.warnings[:2] == [
        "start_latlon [47.010000, 8.010000] snapped to cell [0, 0], 1.35 km away",
        "target_latlon [47.500000, 8.600000] snapped to cell [15, 19], 1.26 km away",
    ]
    out = run("plan", path, "--iterations", 10)
    assert "warning: start_latlon [47.010000, 8.010000] snapped to cell [0, 0]" in out.stdout


def test_generate_refuses_negative_size_and_seed():
    out = run("generate", "--size", -3)
    assert out.returncode == 2
    assert "--size: must be a whole number from 8 to 4,096, got -3" in out.stderr
    out = run("generate", "--seed", -1)
    assert out.returncode == 2 and "antroute: error: --seed: " in out.stderr


def test_reproduce_refuses_zero_and_huge_seed_counts(tmp_path):
    for n in (0, 1_000_000_000):
        out = run("reproduce", "--seeds", n, "--out", tmp_path / "r")
        assert out.returncode == 2
        assert f"--seeds: must be a whole number from 1 to 10,000, got {n}" in out.stderr
    assert not (tmp_path / "r").exists()


def test_scenario_files_are_size_checked_before_reading(tmp_path):
    out = run("plan", "/dev/zero")
    assert out.returncode == 2
    assert "/dev/zero: not a regular file" in out.stderr
    big = tmp_path / "big.toml"
    with open(big, "wb") as f:
        f.truncate(65 << 20)
    out = run("plan", big)
    assert out.returncode == 2
    assert "scenario files of at most 64 MiB (67108864 bytes) are read" in out.stderr


# --- the Python API in notebooks and pools ---


def _plan_in_worker(scenario):
    return antroute.plan(scenario, seed=3, ants=10, iterations=10)


def test_results_and_scenarios_pickle_through_a_process_pool():
    scenario = antroute.load_scenario("paper-two-adjusted")
    assert pickle.loads(pickle.dumps(scenario)) == scenario
    assert copy.deepcopy(scenario) == scenario
    with ProcessPoolExecutor(max_workers=1) as pool:
        remote = pool.submit(_plan_in_worker, scenario).result()
    local = _plan_in_worker(scenario)
    a, b = remote.to_dict(), local.to_dict()
    a.pop("elapsed_ms"), b.pop("elapsed_ms")
    assert a == b
    assert np.array_equal(remote.pheromone, local.pheromone)
    again = pickle.loads(pickle.dumps(local))
    assert again.waypoints == local.waypoints and again.source_scenario == scenario
    assert copy.deepcopy(local).length_km == local.length_km


def test_optional_fields_are_none_and_unknown_ones_raise():
    r = antroute.plan("paper-two-adjusted", seed=1, iterations=10)
    for name in antroute.api.OPTIONAL_FIELDS:
        assert getattr(r, name) is None
    with pytest.raises(AttributeError, match="PlanResult has no attribute 'lenght_km'"):
        _ = r.lenght_km


def test_results_as_numpy_arrays_and_a_data_frame():
    r = antroute.plan("paper-two-adjusted", seed=1, iterations=12)
    w = r.waypoints_array
    assert w.shape == (len(r.waypoints), 2) and w.dtype == np.float64
    assert np.allclose(r.waypoints_km_array, w * r.cell_km)
    assert r.headings_array.shape == (len(r.waypoints) - 1,)
    table = r.per_iteration_array
    assert table.shape == (12,) and list(table["iteration"]) == list(range(1, 13))
    assert table["best_so_far_cells"][-1] == pytest.approx(r.per_iteration[-1]["best_so_far_cells"])
    pd = pytest.importorskip("pandas")
    frame = r.per_iteration_frame()
    assert isinstance(frame, pd.DataFrame) and len(frame) == 12
    assert list(frame.columns) == list(table.dtype.names)


def test_no_route_gives_empty_arrays(enclosed_toml):
    r = antroute.plan(antroute.load_scenario(enclosed_toml), seed=0)
    assert r.waypoints_array.shape == (0, 2) and r.headings_array.shape == (0,)
    assert r.per_iteration_array.shape == (0,)


def test_a_radius_in_km_too_small_for_the_grid_names_the_users_key(tmp_path):
    path = tmp_path / "geo.toml"
    path.write_text(GEO_TOML.replace("RADIUS", "1e-6"))
    with pytest.raises(antroute.ScenarioError) as e:
        antroute.load_scenario(path)
    assert str(e.value).startswith(
        f"{path}: radar[0].radius_km = 1e-06: projected onto the grid, radar[0].radius: must be"
    )
    assert e.value.field == "radar[0].radius_km" and e.value.path == str(path)


def test_errors_raised_in_python_have_the_place_attributes(tmp_path):
    path = tmp_path / "geo.toml"
    path.write_text(GEO_TOML.replace("RADIUS", "-1"))
    with pytest.raises(antroute.ScenarioError) as e:
        antroute.load_scenario(path)
    assert (e.value.path, e.value.line, e.value.field) == (str(path), None, "radar[0].radius_km")
    with pytest.raises(antroute.ParameterError) as e:
        antroute.experiments.compare.compare("paper-two-adjusted", [], seeds=1)
    assert (e.value.path, e.value.line, e.value.field) == (None, None, None)


def test_an_unknown_export_format_names_the_export_option_before_planning(tmp_path):
    out = run("plan", "paper-two-adjusted", "--export", f"kmz:{tmp_path / 'x.kmz'}")
    assert out.returncode == 2
    assert out.stderr.startswith("antroute: error: --export: unknown format `kmz` in 'kmz:")
    assert "R_min" not in out.stdout, "refused before planning"


def test_a_closed_pipe_ends_quietly():
    proc = subprocess.Popen(
        [sys.executable, "-m", "antroute.cli", "scenarios"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    proc.stdout.close()  # the reader goes away before antroute writes
    err = proc.stderr.read()
    assert proc.wait() == 141
    assert err == ""
