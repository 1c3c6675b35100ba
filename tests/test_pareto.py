"""Risk mode and ``antroute pareto`` as a user runs them: the front written as JSON and drawn,
each point re-checked by the independent checker from the file alone, a budget's route the front
point it selects, and the messages for what risk mode refuses."""

from __future__ import annotations

import itertools
import json

import pytest
from cli_run import antroute as cli

import antroute
from antroute.api import budget_point
from antroute.api.engine import check_route as check_route_metrics
from antroute.api.scenario import Scenario

RISK = 'detection_at_radius = 0.1\nmode = "risk"'


def risk_scenario(extra: str = "", target: str | None = None) -> Scenario:
    text = antroute.preset_toml("paper-four-threats").replace(
        "detection_at_radius = 0.1", RISK + ("\n" + extra if extra else "")
    )
    if target is not None:
        text = text.replace("target = [11, 15]", f"target = {target}")
    return Scenario.from_toml(text, "risk.toml")


def risk_file(tmp_path):
    """The paper's four-threat map in risk mode, as a file."""
    path = tmp_path / "risk.toml"
    path.write_text(
        antroute.preset_toml("paper-four-threats").replace("detection_at_radius = 0.1", RISK)
    )
    return path


def test_pareto_writes_a_front_whose_every_point_the_checker_confirms(tmp_path):
    out, png = tmp_path / "front.json", tmp_path / "front.png"
    r = cli("pareto", "paper-four-threats", "--json", out, "--plot", png)
    assert r.returncode == 0, r.stderr
    assert "routes on the exact front" in r.stdout and "<- knee" in r.stdout
    report = json.loads(out.read_text())
    front = report["front"]
    assert len(front) > 100
    assert png.stat().st_size > 10_000
    scenario = risk_scenario()
    for p in front[:: max(1, len(front) // 12)]:
        again = check_route_metrics(scenario, [tuple(w) for w in p["waypoints"]])
        assert again["feasible"]
        assert again["length_km"] == pytest.approx(p["length_km"], rel=1e-12)
        assert again["detection"] == pytest.approx(p["detection"], rel=1e-12)
        assert again["exposure"] == pytest.approx(p["exposure"], rel=1e-12)
    lengths = [p["length_km"] for p in front]
    detections = [p["detection"] for p in front]
    assert lengths == sorted(lengths) and len(set(lengths)) == len(lengths)
    assert all(a > b for a, b in itertools.pairwise(detections))
    knee = report["knee"]
    assert 0 < knee < len(front) - 1
    # the paper's route (kept out of every radar area) is dominated by the front's shortest
    forbid = report["forbid_route"]
    assert forbid["length_km"] >= front[0]["length_km"] - 1e-9
    assert forbid["detection"] > front[0]["detection"]


def test_a_budget_plans_the_front_point_it_selects():
    report = antroute.pareto("paper-four-threats")
    mid = report["front"][len(report["front"]) // 2]
    budget = mid["length_km"] + 1e-6
    chosen = budget_point(report, max_length_km=budget)
    result = antroute.plan(risk_scenario(f"max_length_km = {budget}"), "optimal")
    assert result.feasible
    assert [list(w) for w in result.waypoints] == chosen["waypoints"]
    assert result.to_dict()["detection"] == pytest.approx(chosen["detection"], rel=1e-12)


def test_a_target_inside_a_radar_area_plans_in_risk_mode_and_is_refused_in_forbid_mode(tmp_path):
    forbid = antroute.preset_toml("paper-four-threats").replace(
        "target = [11, 15]", "target = [9, 7]"
    )
    path = tmp_path / "inside.toml"
    path.write_text(forbid)
    r = cli("plan", path, "--planner", "optimal")
    assert r.returncode == 2
    assert r.stderr.strip().endswith("target: [9, 7] is inside the radar area of radar[1]")
    path.write_text(forbid.replace("detection_at_radius = 0.1", RISK))
    out = tmp_path / "r.json"
    r = cli("plan", path, "--planner", "optimal", "--json", out)
    assert r.returncode == 0, r.stderr
    d = json.loads(out.read_text())
    assert d["feasible"] and 0.1 < d["detection"] < 1.0


def test_planners_that_do_not_plan_in_risk_mode_are_refused_by_name(tmp_path):
    path = risk_file(tmp_path)
    r = cli("plan", path, "--planner", "astar")
    assert r.returncode == 2
    assert "threat.mode: planner `astar` does not plan in risk mode" in r.stderr
    assert "Traceback" not in r.stderr


def test_pareto_refuses_terrain_and_bad_options_with_one_line(tmp_path):
    r = cli("pareto", "terrain-ridge", "--planner", "aco")
    assert r.returncode == 2
    assert "terrain: the colonies' front plans on flat maps only" in r.stderr
    r = cli("pareto", "paper-four-threats", "--routes", "-1")
    assert r.returncode == 2 and "--routes: must be 0 or more, got -1" in r.stderr
    r = cli("pareto", "paper-four-threats", "--max-length-km", "0")
    assert r.returncode == 2 and "must be a positive number of km, got 0" in r.stderr


def test_a_flight_in_risk_mode_replans_with_the_colony_and_with_optimal(tmp_path):
    path = risk_file(tmp_path)
    for planner in ("aco", "optimal"):
        r = cli("fly", path, "--planner", planner, "--pop-up", "at_km=30,center=0,-5,radius=2")
        assert r.returncode in (0, 1), r.stderr
        assert "replanned" in r.stdout


def test_the_colonies_front_from_the_cli_lies_on_or_behind_the_exact_front(tmp_path):
    out, path = tmp_path / "colony.json", risk_file(tmp_path)
    r = cli("pareto", path, "--planner", "aco", "--seed", "2", "--json", out)
    assert r.returncode == 0, r.stderr
    assert "routes on the colonies' front (34 colonies, seed 2," in r.stdout
    assert "% of the exact front's" in r.stdout
    colony = json.loads(out.read_text())
    exact = antroute.pareto(path)
    assert colony["planner"] == "aco" and colony["seed"] == 2
    assert colony["exact_hypervolume"] == pytest.approx(exact["hypervolume"], rel=1e-12)
    assert 0.99 <= colony["hypervolume_ratio"] <= 1.0 + 1e-12
    for p in colony["front"]:
        assert p["feasible"]
        assert any(
            e["length_km"] <= p["length_km"] + 1e-9 and e["detection"] <= p["detection"] + 1e-12
            for e in exact["front"]
        )
    # the same seed, the same front
    again = antroute.pareto(path, planner="aco", seed=2)
    assert [p["waypoints"] for p in again["front"]] == [p["waypoints"] for p in colony["front"]]


def test_a_risk_mode_plan_with_the_colony_keeps_its_length_budget():
    exact = antroute.pareto("paper-four-threats")
    budget = exact["front"][len(exact["front"]) // 2]["length_km"] + 1e-6
    s = risk_scenario(f"max_length_km = {budget}")
    colony = antroute.plan(s, "aco", seed=0)
    best = antroute.plan(s, "optimal")
    assert colony.feasible and colony.budget_violations == 0
    assert colony.length_km <= budget
    assert colony.detection >= best.detection - 1e-12
    with pytest.raises(ValueError, match="only the colony's front"):
        antroute.pareto("paper-four-threats", ants=10)


def test_compare_in_risk_mode_runs_the_planners_that_plan_it_and_shows_the_risk_gap(tmp_path):
    path = risk_file(tmp_path)
    text = path.read_text().replace(RISK, RISK + "\nmax_length_km = 130")
    path.write_text(text)
    out = tmp_path / "cmp.json"
    r = cli("compare", path, "--seeds", "2", "--json", out)
    assert r.returncode == 0, r.stderr
    assert "detection" in r.stdout and "risk gap" in r.stdout
    d = json.loads(out.read_text())
    assert [p["planner"] for p in d["planners"]] == ["aco", "optimal"]
    best = antroute.plan(risk_scenario("max_length_km = 130"), "optimal")
    optimal = next(p for p in d["planners"] if p["planner"] == "optimal")
    assert optimal["detection"]["median"] == pytest.approx(best.detection, rel=1e-12)
    assert optimal["detection_gap"]["median"] == 0.0
    for run in d["runs"]:
        assert run["detection_gap"] >= -1e-12
        assert run["detection"] == pytest.approx(best.detection + run["detection_gap"], abs=1e-12)


TERRAIN = """name = "front3d"
start = [1, 6]
target = [18, 6]
[map]
cells = [20, 12]
cell_km = 1.0
origin = [0, 0]
[uav]
speed_kmh = 540
max_load_factor = 4
turn_limit_deg = 45
headings = 8
min_clearance_m = 100
climb_angle_deg = 10
altitude_step_m = 200
ceiling_m = 1400
[threat]
detection_at_radius = 0.1
[[radar]]
center = [13, 8]
radius = 4
height_m = 20
[terrain]
base_m = 50
[[terrain.peak]]
center = [9, 2]
height_m = 900
spread = [1.2, 3.0]
[[terrain.peak]]
center = [9, 10]
height_m = 900
spread = [1.2, 3.0]
"""


def test_the_front_over_terrain_is_measured_by_the_3d_checker(tmp_path):
    path, out = tmp_path / "ridge.toml", tmp_path / "front.json"
    path.write_text(TERRAIN)
    r = cli("pareto", path, "--json", out)
    assert r.returncode == 0, r.stderr
    report = json.loads(out.read_text())
    front = report["front"]
    assert len(front) >= 2
    s = Scenario.from_toml(TERRAIN, "ridge.toml")
    for p in front:
        assert p["feasible"] and len(p["altitudes_m"]) == len(p["waypoints"])
        m = check_route_metrics(s, [tuple(w) for w in p["waypoints"]], p["altitudes_m"])
        assert m["detection"] == pytest.approx(p["detection"], rel=1e-12, abs=1e-15)
        assert m["length_km"] == pytest.approx(p["length_km"], rel=1e-12)
    for a, b in itertools.pairwise(front):
        assert b["length_km"] > a["length_km"] and b["detection"] < a["detection"]


def test_a_time_limit_ends_the_front_over_terrain_in_its_set_up():
    s = Scenario.from_toml(TERRAIN, "ridge.toml")
    report = antroute.pareto(s, time_limit_s=1e-6)
    assert report["complete"] is False and report["front"] == []
    whole = antroute.pareto(s)
    assert whole["complete"] is True and len(whole["front"]) >= 2
    with pytest.raises(ValueError, match="parameter `time_limit_s`: must be a positive number"):
        antroute.pareto(s, time_limit_s=0.0)
