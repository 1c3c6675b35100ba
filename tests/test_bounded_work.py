"""Issue 14, "work bounded before it starts": each row of the issue's table, on the large input
that `benches/bounded_work.py` generates, is refused at once with a message naming the stage and
what to change, or now runs bounded. No test here measures a time."""

from __future__ import annotations

import importlib.util
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import antroute

_BENCH = Path(__file__).resolve().parent.parent / "benches" / "bounded_work.py"
_spec = importlib.util.spec_from_file_location("bounded_work", _BENCH)
bounded_work = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bounded_work)


def _scenario(text: str) -> antroute.Scenario:
    return antroute.Scenario.from_toml(text, "generated.toml")


def test_a_certify_run_that_optimal_would_refuse_is_refused_before_the_colony_runs():
    wall = _scenario(bounded_work.wall_map(4096))
    calls = []
    with pytest.raises(antroute.LimitError) as refused:
        antroute.plan(
            wall,
            certify=True,
            pheromone="cell",
            ants=1,
            iterations=1,
            seed=0,
            progress=lambda *a: calls.append(a),
        )
    assert str(refused.value) == (
        "generated.toml: map.cells: planner `optimal` (the certificate, parameter `certify`) "
        "would need about 5.4 GiB on this 4096 x 4096 map (limit 4 GiB); use a coarser grid"
    )
    assert calls == [], "the colony did not run (its one iteration would have reported)"
    # the same plan without the certificate runs (the limit is the certificate's alone)
    r = antroute.plan(wall, pheromone="cell", ants=1, iterations=1, seed=0)
    assert r.iterations == 1


def test_a_long_run_keeps_at_most_ten_thousand_rows_of_its_per_iteration_table():
    small = _scenario(bounded_work.small_map(32))
    r = antroute.plan(small, ants=1, iterations=30_001, refine=False, seed=0)
    rows = r.per_iteration
    # the first iteration, every 4th (stride ceil(30001 / 10000)) and the last
    assert r.to_dict()["per_iteration_every"] == 4
    assert len(rows) <= 10_000
    assert [row["iteration"] for row in rows[:3]] == [1, 4, 8]
    assert rows[-1]["iteration"] == 30_001
    assert rows[-1]["best_so_far_cells"] == r.colony_length_cells
    # up to the limit every row is kept and the key is absent
    r = antroute.plan(small, ants=1, iterations=10_000, refine=False, seed=0)
    assert len(r.per_iteration) == 10_000
    assert "per_iteration_every" not in r.to_dict()


def test_hybrid_astar_counts_heading_bins_times_position_bins_and_bounds_expansions():
    open_map = _scenario(bounded_work.open_map(64))
    with pytest.raises(antroute.LimitError) as refused:
        antroute.plan(
            open_map,
            "hybrid-astar",
            heading_bins=720,
            position_bin_cells=0.05,
            max_expansions=100_000_000,
        )
    message = str(refused.value)
    assert message.startswith(
        "generated.toml: max_expansions: planner `hybrid-astar` would need about 70.8 GiB on this "
        "64 x 64 map (limit 4 GiB); its closed set has 720 heading bins x 1640961 position bins"
    )
    assert message.endswith("use max_expansions of at most 5651272 or fewer steer_levels")
    # under the bound it runs, to its expansions
    r = antroute.plan(
        open_map, "hybrid-astar", heading_bins=720, position_bin_cells=0.05, max_expansions=10_000
    )
    assert r.status in ("found", "no_path")


def test_a_set_up_of_trillions_of_move_tests_is_refused_at_once():
    # 100,000 radars of radius 1000 on 4096 x 4096: killed at 120 s before
    huge = _scenario(bounded_work.many_radars(4096, 100_000, 1000.0))
    with pytest.raises(antroute.LimitError) as refused:
        antroute.plan(huge, "astar")
    assert str(refused.value).startswith(
        "generated.toml: radar: the set-up (the move tests near 100000 radars and 0 no-fly "
        "zones on this 4096 x 4096 map) would make about 4.0e11 tests (limit 4e9, about 10 s); "
        "use fewer or smaller radars and zones, or a coarser grid"
    )


def test_the_time_limit_reaches_the_set_up_of_ten_thousand_radars():
    many = _scenario(bounded_work.many_radars(1024, 10_000, 2.5))
    # the set-up takes some 0.3 s of CPU since the threat field's cut-off (13 s before): a limit
    # well inside it
    r = antroute.plan(many, time_limit_s=0.02, seed=0)
    assert (r.termination, r.iterations, r.status) == ("time_limit", 0, "no_path")


def test_a_time_limit_passing_in_the_world_set_up_gives_a_result_not_an_error():
    many = _scenario(bounded_work.many_radars(2048, 400, 20.0))
    r = antroute.plan(many, time_limit_s=1e-6, seed=0)
    assert (r.termination, r.iterations, r.status, r.waypoints) == ("time_limit", 0, "no_path", [])
    # nothing was kept: the next plan makes the world and runs
    r = antroute.plan(many, "astar")
    assert r.status == "found"


def test_astar_around_a_two_thousand_vertex_zone_finds_a_route_clear_of_it():
    zone = _scenario(bounded_work.big_zone(1024, 2000))
    r = antroute.plan(zone, "astar")
    assert r.status == "found"
    assert (r.no_fly_violations, r.bounds_violations, r.threat_violations) == (0, 0, 0)


def test_rrt_star_samples_are_bounded_and_a_hundred_thousand_run():
    open_map = _scenario(bounded_work.open_map(64))
    with pytest.raises(antroute.LimitError) as refused:
        antroute.plan(open_map, "rrt-star", iterations=1_000_001)
    assert str(refused.value) == "iterations: must be a whole number from 1 to 1000000, got 1000001"
    r = antroute.plan(open_map, "rrt-star", iterations=100_000, seed=0)
    assert r.status == "found" and r.threat_violations == 0


def _engine_loaded(time_pid: int) -> bool:
    """Whether the process GNU time `time_pid` runs has mapped antroute's engine module."""
    try:
        children = Path(f"/proc/{time_pid}/task/{time_pid}/children").read_text().split()
        return any("_core" in Path(f"/proc/{c}/maps").read_text() for c in children)
    except OSError:
        return False


@pytest.mark.skipif(not Path("/usr/bin/time").exists(), reason="needs GNU time for the peak")
def test_ctrl_c_reaches_the_world_set_up(tmp_path):
    # A set-up of seconds (3000 radars of radius 150 on 4096 x 4096), then astar, which has no
    # iterations to check Ctrl-C between. Before, SIGINT waited for the set-up and astar's own
    # arrays (the whole run peaks at about 360 MiB) and was raised only after the plan; now it
    # ends the set-up, before astar allocates anything. GNU time measures the plan's own peak
    # (a child forked from this process would count this process's pages) and ignores SIGINT.
    path = tmp_path / "radars.toml"
    path.write_text(bounded_work.many_radars(4096, 3_000, 150.0))
    cli = Path(sys.executable).with_name("antroute")
    timed = ["/usr/bin/time", "-f", "exit %x peak %M"]
    child = subprocess.Popen(
        [*timed, str(cli), "plan", str(path), "--planner", "astar"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    # SIGINT once the CLI has its engine loaded (past Python's imports, which a loaded machine
    # may take seconds over) and has had a moment to enter the set-up
    time.sleep(0.5)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not _engine_loaded(child.pid):
        time.sleep(0.05)
    time.sleep(1.0)
    os.killpg(child.pid, signal.SIGINT)
    _, said = child.communicate(timeout=120)
    report = re.search(r"exit (\d+) peak (\d+)", said)
    assert report, said
    assert int(report.group(1)) == 130, said
    assert "antroute: interrupted" in said
    assert int(report.group(2)) < 250 * 1024, f"peak {report.group(2)} KiB: astar ran"


def _many_small_radars(n: int) -> str:
    import math
    import random

    rng = random.Random(3)
    lines = [
        'name = "small-radars"', "start = [2, 2]", "target = [509, 509]", "[map]",
        "cells = [512, 512]", "cell_km = 3.0", "origin = [0, 0]",
    ]  # fmt: skip
    placed = 0
    while placed < n:
        x, y, r = rng.uniform(1, 510), rng.uniform(1, 510), 0.3
        if min(math.dist((x, y), (2, 2)), math.dist((x, y), (509, 509))) > 2:
            lines += ["[[radar]]", f"center = [{x:.3f}, {y:.3f}]", f"radius = {r}"]
            placed += 1
    return "\n".join(lines) + "\n"


def test_a_trajectory_too_large_is_refused_naming_its_tangent_graph():
    scenario = antroute.Scenario.from_toml(_many_small_radars(15_000), "small-radars.toml")
    with pytest.raises(antroute.LimitError) as refused:
        antroute.plan(scenario, "astar", trajectory=True)
    assert "the trajectory's tangent graph would test" in str(refused.value)
    assert "between 15000 circles" in str(refused.value)
    # the same problem without the trajectory plans
    assert antroute.plan(scenario, "astar").status == "found"


def test_a_time_limit_that_passes_in_the_trajectory_keeps_the_route():
    scenario = antroute.Scenario.from_toml(_many_small_radars(6_000), "small-radars.toml")
    r = antroute.plan(scenario, seed=0, ants=2, iterations=1, trajectory=True, time_limit_s=0.5)
    # whatever the machine's speed: either the trajectory was made within the limit, or the
    # route stands without it and the result says why
    if r.trajectory is None:
        assert any(
            w.startswith("no trajectory: ") and "the time limit passed" in w for w in r.warnings
        ), r.warnings
    else:
        assert r.trajectory_length_km > 0
