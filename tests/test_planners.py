"""Baselines, the certificate, `antroute compare` and `antroute generate`."""

import json
import subprocess
import sys

import pytest

import antroute


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)], capture_output=True, text=True
    )


@pytest.mark.parametrize("planner", antroute.PLANNERS)
def test_every_planner_gives_the_same_fields(planner):
    r = antroute.plan("paper-two-adjusted", planner, seed=1, certify=True)
    reference = antroute.plan("paper-two-adjusted", "aco", seed=1, certify=True)
    assert set(r.to_dict()) == set(reference.to_dict())
    assert r.planner == planner and r.status == "found"
    assert r.threat_violations == 0
    assert r.optimal_length_km == pytest.approx(25.9148 * 3, abs=1e-3)
    assert r.optimality_gap == pytest.approx(r.length_km / r.optimal_length_km - 1)
    # the checker's figures are numbers of the route, not placeholders
    assert r.length_km == pytest.approx(r.length_cells * 3.0)
    assert len(r.headings_deg) == len(r.waypoints) - 1
    assert 0 <= r.max_turn_deg <= 180 and r.min_clearance_km > 0 and r.exposure >= 0


def test_certify_is_absent_unless_asked():
    r = antroute.plan("paper-two-adjusted", "optimal")
    assert "optimality_gap" not in r.to_dict()


def test_plan_certify_prints_the_gap():
    out = run("plan", "paper-four-threats", "--certify", "--variant", "paper", "--json", "-")
    data = json.loads(out.stdout)
    assert data["optimal_length_km"] == pytest.approx(110.597, abs=1e-3)
    assert data["optimality_gap"] > 0
    assert "lattice optimum 110.60 km; gap +" in out.stderr


def test_compare_runs_every_planner_and_writes_json_and_plot(tmp_path):
    out = run(
        "compare", "paper-four-threats", "--planners", "aco,optimal,astar,rrt", "--seeds", 3,
        "--json", tmp_path / "c.json", "--plot", tmp_path / "c.png",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    data = json.loads((tmp_path / "c.json").read_text())
    summary = {p["planner"]: p for p in data["planners"]}
    assert [p["runs"] for p in data["planners"]] == [3, 1, 1, 3]
    assert summary["optimal"]["optimality_gap"]["median"] == 0
    assert summary["aco"]["length_km"]["min"] >= data["optimal_length_km"] - 1e-9
    assert summary["astar"]["turn_violations"]["median"] > 0
    assert len(data["runs"]) == 8
    assert (tmp_path / "c.png").read_bytes()[:4] == b"\x89PNG"
    assert "lattice optimum 110.60 km" in out.stdout


def test_compare_refuses_an_unknown_planner():
    out = run("compare", "paper-four-threats", "--planners", "aco,dstar")
    assert out.returncode == 2
    assert "unknown planner `dstar`" in out.stderr


def test_generate_writes_a_solvable_scenario(tmp_path):
    path = tmp_path / "g.toml"
    out = run("generate", "--size", 32, "--threats", "4..8", "--seed", 11, "--out", path)
    assert out.returncode == 0, out.stderr
    s = antroute.load_scenario(path)
    assert 4 <= json.loads(s.to_json())["radar"].__len__() <= 8
    assert antroute.plan(s, "optimal").feasible
    again = run("generate", "--size", 32, "--threats", "4..8", "--seed", 11)
    assert again.stdout == path.read_text()


def test_generate_rejects_a_bad_range():
    out = run("generate", "--threats", "8..4")
    assert out.returncode == 2
    assert "MIN <= MAX" in out.stderr
