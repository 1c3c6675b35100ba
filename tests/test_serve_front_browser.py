"""The exact front on the page of `antroute serve`, in Debian's headless chromium as
test_serve_browser.py drives it: the Front button draws the server's front as a chart, the
budget slider selects the route the budget selects (antroute.budget_point's rule) and draws it
on the map with its figures; in risk mode the front follows every edit."""

import io
import itertools
import json
import math

import test_serve_browser as browser_tests

import antroute

# the fixtures of test_serve_browser.py (a server, browser and page of this module's own)
server, browser, page = browser_tests.server, browser_tests.browser, browser_tests.page
at, scenario = browser_tests.at, browser_tests.scenario
colour_near, hex_rgb = browser_tests.colour_near, browser_tests.hex_rgb

#: The selected route's colour on the map (front.js FRONT_ROUTE).
FRONT_RGB = hex_rgb("#6a1b9a")


def map_image(page):
    from PIL import Image

    png = page.locator("#map").screenshot()
    return Image.open(io.BytesIO(png)).convert("RGB")


def drawn_legs(page, route, start, target):
    """How many of the route's legs (those not under the start's or target's marker) show the
    selected route's colour at their midpoint, and how many were looked at."""
    image = map_image(page)
    scale = image.width / 640
    hits = looked = 0
    for (x0, y0), (x1, y1) in itertools.pairwise(route):
        mid = ((x0 + x1) / 2, (y0 + y1) / 2)
        if min(math.dist(mid, start), math.dist(mid, target)) < 1.0:
            continue
        px, py = page.evaluate("([x, y]) => antroute.toCanvas(x, y)", list(mid))
        looked += 1
        hits += colour_near(image, scale, px, py, FRONT_RGB)
    return hits, looked


def selected(page):
    return page.evaluate("antroute.front.report.front[antroute.front.index]")


def shown_figures(p):
    return f"{p['length_km']:.2f} km, detection {p['detection']:.4f}"


def test_the_front_is_charted_and_the_budget_slider_draws_the_route_it_selects(page):
    page.click("#front")
    page.wait_for_function("antroute.front !== null && antroute.front.index !== null")
    report = page.evaluate("antroute.front.report")
    # the server's front: the one antroute.pareto computes for the scenario on the page
    s = scenario(page)
    direct = antroute.pareto(antroute.Scenario.from_json(json.dumps(s), "<page>"))
    assert [p["waypoints"] for p in report["front"]] == [p["waypoints"] for p in direct["front"]]
    front, knee = report["front"], report["knee"]
    # the chart is drawn, and the slider starts at the knee
    assert page.is_visible("#front-chart")
    from PIL import Image

    chart = page.locator("#front-chart").screenshot()
    pixels = Image.open(io.BytesIO(chart)).convert("RGB").getcolors(1 << 20)
    assert len(pixels) > 10  # more than a blank canvas
    assert page.evaluate("antroute.front.index") == knee
    assert shown_figures(front[knee]) in page.text_content("#front-point")
    assert "(the knee)" in page.text_content("#front-point")

    # the slider's left end is the shortest route's length: it selects the shortest route
    page.focus("#front-budget")
    page.keyboard.press("Home")
    assert page.evaluate("antroute.front.index") == 0
    assert selected(page)["waypoints"] == front[0]["waypoints"]
    assert shown_figures(front[0]) in page.text_content("#front-point")
    hits, looked = drawn_legs(page, front[0]["waypoints"], s["start"], s["target"])
    assert looked > 5 and hits == looked
    # its right end the longest: the least-detected route
    page.keyboard.press("End")
    last = len(front) - 1
    assert page.evaluate("antroute.front.index") == last
    assert shown_figures(front[last]) in page.text_content("#front-point")
    hits, looked = drawn_legs(page, front[last]["waypoints"], s["start"], s["target"])
    assert looked > 5 and hits == looked

    # a detection budget: its least is the least-detected route's, its most the shortest's
    page.select_option("#front-by", "detection")
    page.focus("#front-budget")
    page.keyboard.press("End")
    assert page.evaluate("antroute.front.index") == 0
    page.keyboard.press("Home")
    assert page.evaluate("antroute.front.index") == last
    # and a budget between: the shortest route detected at most that likely
    for _ in range(3):
        page.keyboard.press("PageUp")
    budget = page.evaluate("antroute.front.budget")
    assert page.evaluate("antroute.front.by") == "detection"
    assert front[last]["detection"] < budget < front[0]["detection"]
    chosen = antroute.budget_point(report, max_detection=budget)
    assert selected(page)["waypoints"] == chosen["waypoints"]
    assert shown_figures(chosen) in page.text_content("#front-point")
    # as a length budget: the least-detected route at most that long
    page.select_option("#front-by", "length")
    page.focus("#front-budget")
    page.keyboard.press("PageDown")
    budget = page.evaluate("antroute.front.budget")
    chosen = antroute.budget_point(report, max_length_km=budget)
    assert selected(page)["waypoints"] == chosen["waypoints"]
    assert shown_figures(chosen) in page.text_content("#front-point")


def test_in_risk_mode_the_front_follows_every_edit(page):
    page.select_option("#threat-mode", "risk")
    page.wait_for_function("antroute.scenario.threat.mode === 'risk' && antroute.valid")
    page.wait_for_function("antroute.front !== null && antroute.front.index !== null")
    radars = len(page.evaluate("antroute.front.report.scenario_definition.radar"))
    page.click("[data-mode=radar]")
    page.mouse.click(*at(page, 9, -9))
    page.click("[data-mode=move]")
    page.wait_for_function(
        f"antroute.front && antroute.front.report.scenario_definition.radar.length === {radars + 1}"
    )
    assert page.is_visible("#front-chart")
    assert page.text_content("#front-error") == ""


def test_the_budget_chosen_planned_by_optimal_is_the_route_the_slider_shows(page):
    page.click("#front")
    page.wait_for_function("antroute.front !== null && antroute.front.index !== null")
    page.focus("#front-budget")
    page.keyboard.press("PageDown")
    budget, shown = page.evaluate("antroute.front.budget"), selected(page)
    page.click("#front-use")
    threat = scenario(page)["threat"]
    assert threat["mode"] == "risk" and threat["max_length_km"] == budget
    assert page.input_value("#planner") == "optimal"
    # the edit asks for the front again: the budget chosen stays
    page.wait_for_function(
        "antroute.front && antroute.front.report.scenario_definition.threat.mode === 'risk'"
    )
    assert page.evaluate("antroute.front.budget") == budget
    page.click("#run")
    page.wait_for_function("antroute.result !== null", timeout=60_000)
    result = page.evaluate("antroute.result")
    assert result["feasible"] and result["waypoints"] == shown["waypoints"]
    assert result["detection"] == shown["detection"]


def test_a_front_the_server_refuses_shows_its_message(page):
    page.select_option("#preset", "terrain-ridge")
    page.wait_for_function("antroute.scenario.name === 'terrain-ridge' && antroute.valid")
    page.select_option("#front-planner", "aco")
    page.click("#front")
    page.wait_for_function("document.getElementById('front-error').textContent !== ''")
    assert "the colonies' front plans on flat maps only" in page.text_content("#front-error")
    assert not page.is_visible("#front-chart")
    assert page.evaluate("antroute.front") is None


def test_the_colony_front_is_asked_for_by_the_front_select_and_charted(page):
    page.select_option("#front-planner", "aco")
    page.click("#front")
    page.wait_for_function(
        "antroute.front !== null && antroute.front.report.planner === 'aco'", timeout=60_000
    )
    report = page.evaluate("antroute.front.report")
    s = scenario(page)
    direct = antroute.pareto(
        antroute.Scenario.from_json(json.dumps(s), "<page>"), planner="aco", seed=0
    )
    assert [p["waypoints"] for p in report["front"]] == [p["waypoints"] for p in direct["front"]]
    status = page.text_content("#front-status")
    assert f"{len(direct['front'])} routes on the colonies' front (34 colonies)" in status
    assert f"hypervolume {100 * direct['hypervolume_ratio']:.2f} %" in status
    assert page.is_visible("#front-chart")
