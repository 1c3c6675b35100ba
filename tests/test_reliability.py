"""Bad input gets the exact error it must; random valid input never breaks a guarantee; the same
inputs give byte-identical JSON; Ctrl-C stops a long plan cleanly."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import antroute

BAD = Path(__file__).parent / "scenarios" / "bad"
EXPECTED = json.loads((BAD / "expected.json").read_text())


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_bad_scenario_corpus(name):
    path = BAD / name
    want = EXPECTED[name]
    if "status" in want:
        assert antroute.plan(path, seed=1).status == want["status"]
        return
    with pytest.raises(ValueError) as e:
        antroute.load_scenario(path)
    assert type(e.value).__name__ == want["error"]
    assert str(e.value) == want["message"].replace("{file}", str(path))
    # the place is also given as attributes: `{file}:LINE: FIELD: ...`
    place = re.match(r"^\{file\}(?::(\d+))?: (?:([\w.\[\]]+): )?", want["message"])
    assert e.value.path == str(path)
    assert e.value.line == (int(place[1]) if place[1] else None)
    if place[2] and not place[2].startswith("the"):
        assert e.value.field == place[2]


def test_corpus_through_the_cli_is_one_line_and_exit_2():
    for name, want in EXPECTED.items():
        out = subprocess.run(
            [sys.executable, "-m", "antroute.cli", "plan", str(BAD / name), "--iterations", "2"],
            capture_output=True,
            text=True,
        )
        if "status" in want:
            assert out.returncode == 1, name
            continue
        assert out.returncode == 2, name
        assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr, name
        assert out.stderr.strip() == "antroute: error: " + want["message"].replace(
            "{file}", str(BAD / name)
        )


def test_limits_refuse_before_allocating():
    big = antroute.preset_toml("paper-four-threats").replace(
        "cells = [32, 32]", "cells = [4096, 4096]"
    )
    big = big.replace("origin = [-16, -16]", "origin = [-2048, -2048]")
    s = antroute.Scenario.from_toml(big, "big.toml")
    t0 = time.perf_counter()
    with pytest.raises(
        antroute.LimitError,
        # about 8 GiB: the figure counts every thread's visit stamps, so it grows with the cores
        match=r"^big\.toml: map.cells: planner `aco` would need about \d+\.\d GiB on this "
        r"4096 x 4096 map \(limit 4 GiB\); use a coarser grid or pheromone = \"cell\"$",
    ):
        antroute.plan(s, seed=1)
    assert time.perf_counter() - t0 < 30
    with pytest.raises(antroute.LimitError, match="ants x iterations"):
        antroute.plan("paper-four-threats", seed=1, ants=100_000, iterations=100_000)


def test_a_file_of_many_radars_is_refused_before_it_is_parsed(tmp_path):
    # 1.5 million compact [[radar]] tables in 48 MB, under the 64 MiB file limit: the full TOML
    # parse took 3.4 GB and 28 s before being refused; the core's pre-scan counts the headers first
    path = tmp_path / "many.toml"
    head = antroute.preset_toml("paper-four-threats").split("[[radar]]")[0]
    path.write_text(head + "[[radar]]\ncenter=[0,0]\nradius=1\n" * 1_500_000)
    line = head.count("\n") + 1
    measure = (
        "import resource, subprocess, sys\n"
        "out = subprocess.run([sys.executable, '-m', 'antroute.cli', 'plan', sys.argv[1]],"
        " capture_output=True, text=True)\n"
        "peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss\n"
        "print(out.returncode, peak, out.stderr, sep='\\n', end='')\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", measure, str(path)], capture_output=True, text=True, check=True
    )
    code, peak_kib, stderr = out.stdout.split("\n", 2)
    assert code == "2"
    assert stderr == (
        f"antroute: error: {path}:{line}: radar: at most 100000 radars are supported, got 1500000\n"
    )
    assert int(peak_kib) < 400_000, f"peak {int(peak_kib) >> 10} MiB"
    # the same radars in one inline array, through the binding
    inline = "radar = [" + "{center=[0,0],radius=1}," * 1_500_000 + "]\n" + head
    with pytest.raises(antroute.LimitError) as e:
        antroute.Scenario.from_toml(inline, "inline.toml")
    assert str(e.value) == (
        "inline.toml: the text holds 1500000 tables `{ ... }`; a scenario has at most 100000 "
        "radars, 10000 no-fly zones and 10000 peaks"
    )


def test_the_core_refuses_device_files_itself():
    # the Python loader checks too; Scenario.load is the core's own reading, for Rust users
    with pytest.raises(antroute.LimitError) as e:
        antroute.Scenario.load("/dev/zero")
    assert str(e.value) == (
        "/dev/zero: not a regular file (a device, pipe or folder); give a scenario file"
    )


def scenario_text(size, start, target, radars):
    lines = [
        'name = "h"', f"start = [{start[0]}, {start[1]}]", f"target = [{target[0]}, {target[1]}]",
        "[map]", f"cells = [{size}, {size}]", "cell_km = 3.0", "origin = [0, 0]",
    ]  # fmt: skip
    for x, y, r in radars:
        lines += ["[[radar]]", f"center = [{x}, {y}]", f"radius = {r}"]
    return "\n".join(lines) + "\n"


@st.composite
def scenarios(draw):
    size = draw(st.integers(10, 26))
    start = (draw(st.integers(0, 3)), draw(st.integers(0, 3)))
    target = (size - 1 - draw(st.integers(0, 3)), size - 1 - draw(st.integers(0, 3)))
    coord = st.floats(0, size, allow_nan=False).map(lambda v: round(v, 2))
    radius = st.floats(0.5, 3.5).map(lambda v: round(v, 2))
    radars = draw(st.lists(st.tuples(coord, coord, radius), max_size=6))
    try:
        return antroute.Scenario.from_toml(scenario_text(size, start, target, radars), "h.toml")
    except antroute.ScenarioError:
        return None


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    scenario=scenarios(),
    seed=st.integers(0, 2**32),
    ants=st.integers(2, 12),
    alpha=st.floats(0, 3),
    planner=st.sampled_from(antroute.PLANNERS),
)
def test_random_scenarios_keep_every_guarantee(scenario, seed, ants, alpha, planner):
    assume(scenario is not None)
    params = {"ants": ants, "iterations": 10, "alpha": alpha} if planner == "aco" else {}
    r = antroute.plan(scenario, planner, seed=seed, **params)
    again = antroute.plan(scenario, planner, seed=seed, **params)
    assert r.waypoints == again.waypoints
    optimum = antroute.plan(scenario, "optimal")
    if r.status == "found":
        assert r.threat_violations == 0 and r.no_fly_violations == 0
        assert r.feasible == (r.turn_violations == 0)
        if planner in ("aco", "optimal", "hybrid-astar"):
            assert r.feasible
        if planner == "aco":
            assert optimum.length_cells <= r.length_cells + 1e-9
    else:
        assert r.waypoints == []
    if planner == "aco":
        # the colony proves the target unreachable before it runs exactly when the exact search
        # finds no route: a colony that gave up on a reachable target cannot pass as a proof
        assert (r.termination == "unreachable") == (optimum.status == "no_path")
    if planner == "optimal":
        assert r.status == optimum.status and r.waypoints == optimum.waypoints
    assert antroute.Scenario.from_toml(scenario.to_toml(), "again.toml") == scenario


def without_timing(text):
    return re.sub(r'"elapsed_ms": ?[0-9.e+-]+', '"elapsed_ms": 0', text)


def test_same_inputs_give_byte_identical_json():
    outs = [
        subprocess.run(
            [sys.executable, "-m", "antroute.cli", "plan", "paper-four-threats", "--seed", "9",
             "--json", "-", "--quiet"],
            capture_output=True, text=True,
        ).stdout
        for _ in range(2)
    ]  # fmt: skip
    assert outs[0] and without_timing(outs[0]) == without_timing(outs[1])
    api = antroute.plan("paper-four-threats", seed=9).to_json(indent=None)
    assert json.loads(without_timing(api)) == json.loads(without_timing(outs[0]))


def test_ctrl_c_stops_a_long_plan_cleanly():
    proc = subprocess.Popen(
        [sys.executable, "-m", "antroute.cli", "plan", "paper-four-threats", "--iterations",
         "1000000"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130
    assert err.strip() == "antroute: interrupted"


def test_json_is_identical_for_any_number_of_threads():
    s = antroute.generate_scenario(128, (20, 20), seed=2)
    texts, ran = [], []
    for threads in (1, 2, 0):
        data = antroute.plan(s, seed=4, ants=20, iterations=15, threads=threads).to_dict()
        data.pop("elapsed_ms")
        data["parameters"].pop("threads")
        # the one field that differs says how many threads ran
        ran.append(data.pop("threads"))
        texts.append(json.dumps(data))
    assert texts[0] == texts[1] == texts[2]
    assert ran[:2] == [1, 2] and 1 <= ran[2] <= len(os.sched_getaffinity(0))
