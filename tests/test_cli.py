"""The antroute command: exit codes, JSON output, plots and one-line errors."""

import json
import subprocess
import sys

import pytest

import antroute


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
    )


def test_scenarios_lists_one_line_per_preset():
    out = run("scenarios")
    assert out.returncode == 0
    lines = out.stdout.strip().splitlines()
    assert len(lines) == 14 and lines[5].startswith("paper-four-threats ")
    assert lines[8].startswith("terrain-jacksboro ")
    assert lines[11].startswith("f16-four-threats ")
    assert lines[-1].startswith("fleet-terrain-ridge ")


def test_scenarios_show_prints_editable_toml(tmp_path):
    out = run("scenarios", "--show", "paper-four-threats")
    assert out.returncode == 0
    copy = tmp_path / "mine.toml"
    copy.write_text(out.stdout)
    assert antroute.load_scenario(copy) == antroute.load_scenario("paper-four-threats")


def test_plan_writes_json_and_plot(tmp_path):
    out = run(
        "plan", "paper-four-threats", "--seed", 7, "--ants", 30, "--iterations", 60,
        "--alpha", 2, "--beta", 0.5, "--gamma", 5, "--rho", 0.2, "--heuristic", "improved",
        "--json", tmp_path / "route.json", "--plot", tmp_path / "route.png",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert "R_min = 6.80 km" in out.stdout
    data = json.loads((tmp_path / "route.json").read_text())
    assert data["feasible"] and data["seed"] == 7 and data["ants"] == 30
    assert data["parameters"]["heuristic"] == "improved"
    png = (tmp_path / "route.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000


def test_json_on_stdout_is_pure_json_and_same_seed_same_bytes():
    a = run("plan", "paper-two-adjusted", "--iterations", 40, "--json", "-")
    b = run("plan", "paper-two-adjusted", "--iterations", 40, "--json", "-")
    assert a.returncode == 0
    da, db = json.loads(a.stdout), json.loads(b.stdout)
    da.pop("elapsed_ms"), db.pop("elapsed_ms")
    assert da == db
    assert "R_min" in a.stderr, "the summary goes to stderr"


def test_no_route_exits_1(enclosed_toml):
    out = run("plan", enclosed_toml)
    assert out.returncode == 1
    assert "no route: the target cannot be reached (proven on the lattice)" in out.stdout


def test_infeasible_route_exits_1():
    # the paper's colony with radars weighed instead of forbidden and no threat factor: its
    # route cuts through radar areas, is reported as such and exits 1
    out = run(
        "plan", "paper-two-longitudinal", "--variant", "paper", "--radar", "weigh",
        "--gamma", 0, "--json", "-",
    )  # fmt: skip
    data = json.loads(out.stdout)
    assert data["status"] == "found" and data["feasible"] is False
    assert data["threat_violations"] > 0
    assert out.returncode == 1
    assert "route NOT feasible" in out.stderr
    assert "no feasible route: the route found breaks a constraint" in out.stderr


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            ("cell_km = 3.0", "cell_km = -3.0"),
            "map.cell_km: must be a positive finite number of km",
        ),
        (("start = [-11, -14]", "start = [-40, -14]"), "start: [-40, -14] is outside the map"),
        (("target = [11, 15]", "target = [7, 7]"), "target: [7, 7] is inside the radar area"),
        (("headings = 16", "headings = 12"), "uav.headings: must be 8 or 16, got 12"),
        (("[map]", "[mapp]"), "unknown key `mapp`; did you mean `map`?"),
        (
            ("speed_kmh = 3600", 'speed_kmh = "fast"'),
            'uav.speed_kmh: must be a number, got string "fast"',
        ),
    ],
)
def test_bad_scenario_exits_2_with_one_line(tmp_path, edit, message):
    path = tmp_path / "bad.toml"
    path.write_text(antroute.preset_toml("paper-four-threats").replace(*edit))
    out = run("plan", path)
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1, out.stderr
    assert out.stderr.startswith(f"antroute: error: {path}")
    assert message in out.stderr
    assert "Traceback" not in out.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--rho", "1.5"], "--rho: must be in (0, 1], got 1.5"),
        (["--ants", "0"], "--ants: must be a whole number from 1 to 100000, got 0"),
        (["--alpha", "-1"], "--alpha: must be in [0, 20], got -1"),
        (
            ["--iterations", "0"],
            "--iterations: must be a whole number from 1 to 1000000, got 0",
        ),
    ],
)
def test_bad_parameters_exit_2_naming_their_option(args, message):
    out = run("plan", "paper-four-threats", *args)
    assert out.returncode == 2
    assert out.stderr.strip() == f"antroute: error: {message}"


def test_unwritable_output_exits_2(tmp_path):
    out = run("plan", "paper-two-adjusted", "--iterations", 5, "--json", tmp_path / "no" / "r.json")
    assert out.returncode == 2
    assert "cannot write the result" in out.stderr
    assert "Traceback" not in out.stderr
