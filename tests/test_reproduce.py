"""`antroute reproduce`: the fine-grid experiment scales the scenario's own data (nothing is
dropped, the physical problem stays the same), and the report's words follow the numbers'
signs."""

import json
import re

import pytest

import antroute
from antroute.api.geo import GeoFrame
from antroute.experiments import sweep
from antroute.experiments.reproduce import fine_grid, reproduce
from antroute.experiments.reproduce_paper import fewer_or_more

FULL_TOML = """\
name = "full"
description = "every key that fine_grid used to drop"
start = [-10, -10]
target = [10, 12]
[map]
cells = [32, 30]
cell_km = 3.0
origin = [-16, -15]
geo_origin = [47.0, 8.0]
cruise_alt_m = 250.0
[uav]
speed_kmh = 3000.0
start_heading_deg = 45.0
[threat]
combine = "union"
detection_at_radius = 0.2
[[radar]]
center = [0.5, 3.25]
radius = 2.5
[[no_fly]]
polygon = [[4, -6], [8.5, -6], [8, -2], [4, -2.5]]
"""


def _km(points, cell_km):
    return [[c * cell_km for c in p] for p in points]


def test_fine_grid_keeps_every_setting_and_the_physical_geometry():
    coarse = antroute.Scenario.from_toml(FULL_TOML, "full.toml")
    fine = fine_grid(coarse)
    c, f = json.loads(coarse.to_json()), json.loads(fine.to_json())
    assert f["name"] == "full-fine" and fine.name == "full-fine"
    # kept as they were
    assert f["threat"] == {"combine": "union", "detection_at_radius": 0.2}
    assert f["uav"] == c["uav"] and f["uav"]["start_heading_deg"] == 45.0
    assert f["map"]["geo_origin"] == [47.0, 8.0]
    assert f["map"]["cruise_alt_m"] == 250.0
    # twice the cells of half the size
    assert f["map"]["cells"] == [64, 60] and f["map"]["cell_km"] == 1.5
    assert f["map"]["origin"] == [-32, -30]
    # the same places in km
    ck, fk = c["map"]["cell_km"], f["map"]["cell_km"]
    for key in ("start", "target"):
        assert _km([f[key]], fk) == _km([c[key]], ck)
    assert len(f["radar"]) == 1 and len(f["no_fly"]) == 1
    assert _km([f["radar"][0]["center"]], fk) == _km([c["radar"][0]["center"]], ck)
    assert f["radar"][0]["radius"] * fk == c["radar"][0]["radius"] * ck
    assert _km(f["no_fly"][0]["polygon"], fk) == _km(c["no_fly"][0]["polygon"], ck)
    # and the same places on the Earth
    cg, fg = GeoFrame(c), GeoFrame(f)
    assert fg.to_latlon(*f["radar"][0]["center"]) == pytest.approx(
        cg.to_latlon(*c["radar"][0]["center"]), abs=1e-12
    )
    assert fine.r_min_km == coarse.r_min_km


def test_fine_grid_route_avoids_the_scaled_no_fly_zone_and_keeps_the_start_heading():
    fine = fine_grid(antroute.Scenario.from_toml(FULL_TOML, "full.toml"))
    r = antroute.plan(fine, "optimal")
    assert r.status == "found" and r.feasible
    assert r.no_fly_violations == 0 and r.threat_violations == 0
    assert abs(r.headings_deg[0] - 45.0) <= 30.0 + 1e-9
    assert r.waypoints_latlon[0] == pytest.approx(
        GeoFrame(json.loads(fine.to_json())).to_latlon(-20, -20)
    )


def test_fine_grid_of_a_preset_keeps_its_start_heading_range():
    fine = json.loads(fine_grid(antroute.load_scenario("paper-four-threats")).to_json())
    assert fine["uav"]["start_heading_range_deg"] == [0.0, 90.0]
    assert fine["start"] == [-22, -28] and fine["map"]["cells"] == [64, 64]


def test_fine_grid_by_three():
    coarse = antroute.load_scenario("paper-three-threats")
    fine = json.loads(fine_grid(coarse, 3).to_json())
    assert fine["map"]["cell_km"] == 1.0
    assert fine["radar"][0]["radius"] == 3 * json.loads(coarse.to_json())["radar"][0]["radius"]


@pytest.mark.parametrize("factor", [0, -2, 1.5, True])
def test_fine_grid_refuses_a_factor_that_is_not_a_whole_number(factor):
    with pytest.raises(ValueError, match=r"fine_grid: factor must be a whole number >= 1, got"):
        fine_grid(antroute.load_scenario("paper-three-threats"), factor)


@pytest.mark.parametrize(
    ("saving", "words"),
    [
        (0.56, "56 % fewer"),
        (-0.04, "4 % more"),
        (-0.0449, "4 % more"),
        (-1.5, "150 % more"),
        (1.0, "100 % fewer"),
        (0.004, "as many"),
        (-0.004, "as many"),
        (0.0, "as many"),
    ],
)
def test_saving_in_words_for_every_sign(saving, words):
    assert fewer_or_more(saving) == words


def test_quick_report_words_and_intervals(tmp_path):
    report = reproduce(tmp_path / "rep", seeds=2, quick=True).read_text()
    # the Table 8 verdict, once per walk
    verdicts = re.findall(
        r"(?:visibility needs |; )(.+?) steps in total and (.+?) in the first iteration on "
        r"(the paper's model \(wander\)|ours \(tabu\))",
        report,
    )
    assert [v[2] for v in verdicts] == ["the paper's model (wander)", "ours (tabu)"], verdicts
    for total, first, _ in verdicts:
        for words in (total, first):
            assert re.fullmatch(r"\d+ % (fewer|more)|as many", words), words
    # and every walked claim says where it holds
    assert len(re.findall(r"holds on (both walks|neither walk|the paper's model \(wander\) "
                          r"only|ours \(tabu\) only)", report)) >= 6  # fmt: skip
    # 2 seeds: no interval anywhere, and the reason beside each figure
    assert "(n = 2: too few runs for an interval)" in report
    assert "[95 % CI" not in report
    assert not re.search(r"\[-\d", report)
    # the exact fronts' section closes it (its figures: test_reproduce_front.py)
    assert "## 13. Beyond the paper: the exact front of length against detection" in report


def test_a_pop_up_flight_is_set_against_the_optimum_known_in_hindsight():
    scenario = antroute.load_scenario("paper-four-threats")
    data = sweep.pop_up_flight(scenario, "optimal", {}, 0, 0.5)
    flight, pop_up = data["flight"], data["pop_up"]
    assert flight["events"][0]["status"] == "replanned" and flight["feasible"]
    # half way along the route planned before take-off, known 8 cells before its edge
    planned = antroute.plan(scenario, "optimal")
    assert pop_up["radar"]["radius"] == sweep.POP_UP_RADIUS_CELLS
    half = planned.length_km / 2
    assert pop_up["at_km"] == pytest.approx(half - (3 + 8) * 3.0)
    # the optimum in hindsight: the pop-up present from take-off
    known = json.loads(scenario.to_json())
    known["radar"].append(pop_up["radar"])
    hindsight = antroute.plan(antroute.Scenario.from_json(json.dumps(known)), "optimal")
    assert data["hindsight_km"] == pytest.approx(hindsight.length_km)
    # a flight that keeps out of the pop-up flies a route of that scenario: never shorter
    assert flight["flown_length_km"] >= data["hindsight_km"] - 1e-9
    assert flight["flown_length_km"] > planned.length_km
