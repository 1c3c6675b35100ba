"""Issue 29, "work bounded, as promised": a time limit holds with the colony's local improvement,
Ctrl-C ends a run at once and says so, and a thread spawn the system refuses ends in a result or
one line, never a hang. The large inputs are generated here (`benches/bounded_work.py`); the
bounds on time are the limits' own, with slack a loaded machine never needs."""

from __future__ import annotations

import importlib.util
import json
import os
import re
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import antroute

_BENCH = Path(__file__).resolve().parent.parent / "benches" / "bounded_work.py"
_spec = importlib.util.spec_from_file_location("bounded_work", _BENCH)
bounded_work = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bounded_work)

CLI = Path(sys.executable).with_name("antroute")

# the reproducer: 20 radars of radius 2 on 1024 x 1024, two ants an iteration, so that
# a run of seconds restarts hundreds of times, and each restart's route is improved
RESTARTING = {"ants": 2, "iterations": 1_000_000}


def _restarting_map() -> antroute.Scenario:
    return antroute.Scenario.from_toml(bounded_work.many_radars(1024, 20, 2.0), "restarts.toml")


def test_a_time_limit_holds_with_the_local_improvement_of_hundreds_of_restarts():
    # before: each restart's route was improved after the limit (a 5 s limit took 8.2 s)
    scenario = _restarting_map()
    limit = 3.0
    started = time.monotonic()
    r = antroute.plan(scenario, seed=0, time_limit_s=limit, **RESTARTING)
    wall_ms = (time.monotonic() - started) * 1e3
    assert (r.termination, r.status, r.feasible) == ("time_limit", "found", True)
    assert r.restarts > 0
    # the routes were improved, within the limit
    assert r.refined_length_cells <= r.colony_length_cells
    assert r.elapsed_ms < limit * 1e3 + 600, r.elapsed_ms
    # the engine time is the wall time the engine ran, never more
    assert r.elapsed_ms <= wall_ms


def test_a_time_limit_holds_with_the_local_improvement_in_3d():
    # before: a 3 s limit on terrain-ridge took 35.6 s (4089 restarts improved after it)
    limit = 2.0
    r = antroute.plan("terrain-ridge", seed=0, time_limit_s=limit, **RESTARTING)
    assert (r.termination, r.status, r.feasible) == ("time_limit", "found", True)
    assert r.restarts > 0
    assert r.refined_length_cells <= r.colony_length_cells
    assert r.elapsed_ms < limit * 1e3 + 600, r.elapsed_ms


def test_a_time_limit_holds_when_one_iteration_of_many_ants_would_outlast_it():
    # an iteration of 100,000 ants on 1024 x 1024 takes tens of seconds (before: a 4 s limit
    # took 75 s): the ants that have not set out when the limit passes stay home
    scenario = _restarting_map()
    limit = 4.0
    # far more work than the limit allows on any machine, so the run must end at the limit; how
    # many iterations fit depends on the machine's speed (on a quiet one, more than one)
    r = antroute.plan(scenario, seed=0, time_limit_s=limit, ants=100_000, iterations=1000)
    assert r.termination == "time_limit" and r.iterations < 1000
    assert r.elapsed_ms < limit * 1e3 + 2000, r.elapsed_ms


def _engine_loaded(pid: int) -> bool:
    """Whether process `pid` has mapped antroute's engine module."""
    try:
        return "_core" in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


def _interrupt_after(tmp_path: Path, seconds: float, *options: str) -> tuple[int, str, float]:
    """Runs `antroute plan` on the restarting map with `options`, sends SIGINT `seconds` after
    its engine is loaded; (exit code, stderr, seconds from SIGINT to exit)."""
    path = tmp_path / "restarts.toml"
    path.write_text(bounded_work.many_radars(1024, 20, 2.0))
    child = subprocess.Popen(
        [str(CLI), "plan", str(path), *options],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not _engine_loaded(child.pid):
        time.sleep(0.05)
    time.sleep(seconds)
    child.send_signal(signal.SIGINT)
    sent = time.monotonic()
    _, said = child.communicate(timeout=120)
    return child.returncode, said, time.monotonic() - sent


def test_ctrl_c_in_a_long_iteration_ends_the_run_at_once_and_says_interrupted(tmp_path):
    # before: SIGINT waited for the iteration of 100,000 ants (tens of seconds) to end
    code, said, took = _interrupt_after(tmp_path, 2.0, "--ants", "100000", "--iterations", "3")
    assert (code, said) == (130, "antroute: interrupted\n")
    assert took < 2.5, f"{took:.1f} s from SIGINT to exit"


def test_ctrl_c_in_a_time_limited_run_with_restarts_ends_it_at_once(tmp_path):
    # before: a stopped run still improved the route of every restart epoch (seconds)
    code, said, took = _interrupt_after(
        tmp_path, 8.0, "--ants", "2", "--iterations", "1000000", "--time-limit", "60"
    )
    assert (code, said) == (130, "antroute: interrupted\n")
    assert took < 2.5, f"{took:.1f} s from SIGINT to exit"


def _address_space(limit_bytes: int):
    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit_bytes, limit_bytes))

    return cap


def _plan_under_a_memory_cap(*arguments: str) -> subprocess.CompletedProcess:
    """`antroute plan` with `arguments` and the JSON on stdout, in 1.2 GB of address space: too
    little for 1024 threads' stacks."""
    return subprocess.run(
        [str(CLI), "plan", *arguments, "--json", "-"],
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=_address_space(1_200_000 * 1024),
    )


def _ran_on_fewer_threads(done: subprocess.CompletedProcess) -> dict:
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["feasible"]
    got = result["threads"]
    assert 1 <= got < 1024
    (warning,) = result["warnings"]
    assert re.fullmatch(
        rf"parameter `threads`: 1024 asked for, the colony ran on {got} \((at most 4 per core, "
        r"of the \d+ this process may use|the system gave no more)\); its route is the same on "
        r"any number of threads",
        warning,
    ), warning
    assert f"warning: {warning}" in done.stderr
    return result


def test_a_thread_spawn_the_system_refuses_runs_on_the_threads_it_gave_with_the_same_route():
    # before: `failed to spawn thread` and a hang (the helpers started waited for ever)
    asked = ("paper-four-threats", "--threads", "1024", "--ants", "2000", "--iterations", "5")
    result = _ran_on_fewer_threads(_plan_under_a_memory_cap(*asked))
    one = antroute.plan("paper-four-threats", seed=0, ants=2000, iterations=5, threads=1)
    assert result["waypoints"] == [list(p) for p in one.waypoints]


def test_a_thread_spawn_the_system_refuses_in_3d_runs_on_the_threads_it_gave():
    asked = ("terrain-ridge", "--threads", "1024", "--ants", "200", "--iterations", "3")
    result = _ran_on_fewer_threads(_plan_under_a_memory_cap(*asked))
    one = antroute.plan("terrain-ridge", seed=0, ants=200, iterations=3, threads=1)
    assert result["waypoints"] == [list(p) for p in one.waypoints]


def test_four_python_threads_asking_for_1024_threads_each_all_finish():
    script = """
import threading, antroute
routes = {}
def plan(i):
    r = antroute.plan("paper-four-threats", seed=0, ants=200, iterations=3, threads=1024)
    routes[i] = (r.waypoints, r.threads)
runs = [threading.Thread(target=plan, args=(i,)) for i in range(4)]
for t in runs: t.start()
for t in runs: t.join()
one = antroute.plan("paper-four-threats", seed=0, ants=200, iterations=3, threads=1)
assert len(routes) == 4 and all(w == one.waypoints for w, _ in routes.values()), routes
assert all(1 <= n < 1024 for _, n in routes.values()), routes
"""
    done = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=_address_space(1_200_000 * 1024),
        env={**os.environ},
    )
    assert done.returncode == 0, done.stderr
