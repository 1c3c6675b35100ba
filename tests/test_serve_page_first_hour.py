"""What a new user hit on the page of `antroute serve` (issue 30), each in Debian's headless
chromium as test_serve_browser.py drives it: the display speed, the preset box after opening a
file, a scenario with a bank angle, the exports after a flight, Compare's key and times, and the
layout (an invalid field, the chart's header, the right panel, the icon)."""

import itertools
import json

import test_serve_browser as browser_tests

import antroute
from antroute.io import export

# the fixtures of test_serve_browser.py (a server, browser and page of this module's own)
server, browser, page = browser_tests.server, browser_tests.browser, browser_tests.page


def set_speed(page, value):
    page.evaluate(
        "v => { const s = document.getElementById('speed'); s.value = v;"
        " s.dispatchEvent(new Event('input')); }",
        value,
    )


def test_the_display_replays_the_iterations_at_the_chosen_speed_with_pause_and_step(page):
    set_speed(page, 3)
    page.evaluate("window.clicked = performance.now()")
    page.click("#run")
    # the planner ends in well under a second: every iteration has arrived, few are shown
    page.wait_for_function("antroute.final !== null", timeout=60_000)
    shown, elapsed_s, waiting = page.evaluate(
        "[antroute.history.length, (performance.now() - window.clicked) / 1000, antroute.waiting()]"
    )
    assert page.evaluate("antroute.result") is None  # the result waits for its iterations
    assert shown + waiting == 200  # every row, shown or waiting
    assert shown <= 3 * elapsed_s + 2  # at most 3 a second (a slow machine shows fewer)
    assert page.text_content("#speed-shown") == "3 iterations/s"
    # pause: nothing more is shown, however long
    page.click("#pause")
    assert page.text_content("#pause") == "Resume" and page.is_enabled("#step")
    shown = page.evaluate("antroute.history.length")
    page.wait_for_timeout(1000)
    assert page.evaluate("antroute.history.length") == shown
    assert page.text_content("#waiting") == f"{200 - shown} iterations waiting, paused"
    # step: one iteration, its row in the statistics and the chart
    page.click("#step")
    history = page.evaluate("antroute.history")
    assert len(history) == shown + 1 and history[-1]["iteration"] == shown + 1
    assert page.text_content("#s-iteration") == f"{shown + 1} / 200"
    km = 3.0
    assert page.text_content("#s-length") == f"{history[-1]['best_so_far_cells'] * km:.2f} km"
    assert page.text_content("#s-status") == "replaying (the planner is done)"
    # the routes drawn are the latest received at or before that iteration
    live = page.evaluate("antroute.live")
    assert live is None or live["iteration"] <= shown + 1
    # live again, resumed: the rest at once, then the result (the API's route)
    set_speed(page, 60)
    page.click("#pause")
    page.wait_for_function("antroute.result !== null", timeout=30_000)
    assert page.text_content("#s-status") == "feasible, max_iterations"
    assert page.evaluate("antroute.history.length") == 200
    assert (
        page.evaluate("antroute.result.waypoints")
        == antroute.plan("paper-four-threats", seed=0).waypoints
    )
    assert page.is_disabled("#pause") and page.is_disabled("#step")


def test_opening_a_toml_file_names_the_file_in_the_preset_box(page, tmp_path):
    path = tmp_path / "my-mission.toml"
    path.write_text(antroute.preset_toml("c172x-four-threats"))
    page.set_input_files("#open", str(path))
    page.wait_for_function("antroute.scenario.name === 'c172x-four-threats'")
    chosen = "s => s.options[s.selectedIndex].textContent"
    assert page.eval_on_selector("#preset", chosen) == "file: my-mission.toml"
    # the preset it replaced loads again when chosen
    page.select_option("#preset", "paper-four-threats")
    page.wait_for_function("antroute.scenario.name === 'paper-four-threats'")
    assert page.eval_on_selector("#preset", chosen) == "paper-four-threats"


def test_a_scenario_with_a_bank_shows_the_bank_and_the_level_turn(page):
    page.select_option("#preset", "c172x-four-threats")
    page.wait_for_function("document.getElementById('rmin').textContent === '0.47'")
    bank = "[data-key='uav.max_bank_deg']"
    load = "[data-key='uav.max_load_factor']"
    model = "[data-key='uav.turn_model']"
    assert page.input_value(bank) == "30"
    assert page.input_value(load) == "" and page.get_attribute(load, "placeholder") == (
        "1.155 (the bank's)"
    )
    assert page.text_content("#rmin-model") == "(a level turn at 30 deg bank)"
    assert page.input_value(model) == "level" and page.is_disabled(model)
    # a load factor instead of the bank: the bank goes, eq. 3 (the paper's) is the model
    page.fill(load, "2")
    page.press(load, "Tab")
    page.wait_for_function("document.getElementById('rmin-model').textContent === '(eq. 3)'")
    uav = page.evaluate("antroute.scenario.uav")
    assert uav["max_load_factor"] == 2 and "max_bank_deg" not in uav
    edited = antroute.Scenario.from_json(json.dumps(page.evaluate("antroute.scenario")), "<p>")
    assert page.text_content("#rmin") == f"{edited.r_min_paper_km:.2f}"
    assert page.input_value(bank) == "" and page.is_enabled(model)
    # the level turn's radius at that load factor
    page.select_option(model, "level")
    page.wait_for_function("document.getElementById('rmin-model').textContent === '(a level turn)'")
    assert page.text_content("#rmin") == f"{edited.r_min_level_km:.2f}"


def test_after_a_flight_the_exports_export_the_flown_mission(page, tmp_path):
    from antroute.flight import fly

    assert page.text_content("#export-what") == "nothing yet: Run a plan or Fly it"
    page.select_option("#fly-planner", "optimal")
    page.click("#fly")
    page.wait_for_function("antroute.flight !== null", timeout=30_000)
    out = fly("paper-four-threats", [], planner="optimal")
    flown = out["flight"]["flown_length_km"]
    assert page.text_content("#export-what") == (
        f"the flight: the path flown, {flown:.2f} km (as antroute fly --export)"
    )
    assert page.is_enabled("[data-export=csv]")
    # the key under the map is the flight's, not the plan's
    assert page.is_hidden("#legend")
    assert page.eval_on_selector_all("#key .entry", "e => e.map(x => x.textContent)") == [
        "flown", "planned before take-off", "pop-up radar", "route before a replan (dashed)",
        "replanned",
    ]  # fmt: skip
    with page.expect_download() as download:
        page.click("[data-export=csv]")
    path = tmp_path / download.value.suggested_filename
    download.value.save_as(path)
    assert path.read_text() == export.WRITERS["csv"](export.prepare(out, source="<result>"))
    # a plan run afterwards is what the buttons export
    page.click("#run")
    page.wait_for_function("antroute.result !== null", timeout=60_000)
    length = page.evaluate("antroute.result.length_km")
    assert page.text_content("#export-what") == f"the plan: aco, {length:.2f} km"


def test_compare_keys_its_planners_under_the_map_and_times_with_two_significant_digits(page):
    page.click("#compare")
    page.wait_for_function("antroute.comparison", timeout=60_000)
    c = page.evaluate("antroute.comparison")
    # the plan's key gives way to the planners' colours, right under the map
    assert page.is_hidden("#legend") and page.is_visible("#key")
    entries = page.eval_on_selector_all(
        "#key .entry", "e => e.map(x => [x.textContent, x.style.color])"
    )
    colours = page.evaluate("COLOURS")
    assert [name for name, _ in entries] == ["aco", "optimal", "theta-star"]
    for (_, colour), want in zip(entries, colours, strict=False):
        r, g, b = (int(want[i : i + 2], 16) for i in (1, 3, 5))
        assert colour == f"rgb({r}, {g}, {b})"
    gap = page.locator("#key").bounding_box()["y"] - (
        page.locator("#map").bounding_box()["y"] + page.locator("#map").bounding_box()["height"]
    )
    assert 0 <= gap < 20
    # each time: two significant digits of the real time, never 0.0
    from antroute.experiments.compare import time_format

    cells = page.eval_on_selector_all(
        "#compare-table tbody tr", "rows => rows.map(r => r.cells[r.cells.length - 1].textContent)"
    )
    for cell, planner in zip(cells, c["planners"], strict=True):
        stats = planner["elapsed_ms"]
        assert cell == format(stats["median"], time_format(stats)), planner["planner"]
        assert float(cell) > 0
    # a run afterwards brings the plan's key back
    page.click("#run")
    page.wait_for_function("antroute.result !== null", timeout=60_000)
    assert page.is_visible("#legend") and page.is_hidden("#key")


def test_an_invalid_cell_size_keeps_its_input_and_the_message_goes_below(page):
    field = "[data-key='map.cell_km']"
    before = page.locator(field).bounding_box()
    page.fill(field, "-1")
    page.press(field, "Tab")
    page.wait_for_function("document.getElementById('scenario-error').textContent !== ''")
    assert page.text_content("#scenario-error") == (
        "<scenario>: map.cell_km: must be a positive finite number of km, got -1"
    )
    after = page.locator(field).bounding_box()
    assert (after["width"], after["height"]) == (before["width"], before["height"])
    # below the field's label, not inside it
    assert page.evaluate(
        "document.getElementById('scenario-error').previousElementSibling"
        ".contains(document.querySelector(\"[data-key='map.cell_km']\"))"
    )
    assert page.evaluate("document.getElementById('scenario-error').parentElement.tagName") == (
        "FIELDSET"
    )


def where(page, selector):
    """An element's place in the document (not the viewport, which scrolls): left, top, width."""
    return page.eval_on_selector(
        selector,
        "e => { const b = e.getBoundingClientRect();"
        " return [b.left + scrollX, b.top + scrollY, b.width]; }",
    )


def test_a_run_moves_nothing_and_the_charts_header_does_not_overlap(page):
    right = where(page, "#right")
    page.check("#trajectory")  # the longest statistics: the trajectory and its bound
    page.click("#run")
    page.wait_for_function("antroute.result !== null", timeout=60_000)
    assert where(page, "#right") == right
    header = page.evaluate("antroute.chartHeader")
    assert [h["text"] for h in header] == ["136 km", "best", "mean", "best so far"]
    for a, b in itertools.pairwise(header):
        assert a["x"] + a["width"] < b["x"], (a, b)
    assert header[-1]["x"] + header[-1]["width"] < page.evaluate(
        "document.getElementById('chart').width"
    )


def test_the_page_has_an_icon_and_asks_for_nothing_missing(page, server):
    failed = []
    page.on("response", lambda r: r.status >= 400 and failed.append((r.status, r.url)))
    page.reload()
    page.wait_for_selector("body[data-ready='1']", timeout=30_000)
    assert failed == []
    icon = page.get_attribute("link[rel=icon]", "href")
    for url in (server + icon, server + "/favicon.ico"):
        r = page.request.get(url)
        assert r.status == 200 and r.headers["content-type"].startswith("image/svg+xml"), url
        assert r.body().startswith(b"<svg")


def test_a_long_run_at_a_slow_speed_keeps_at_most_20000_iterations_waiting(page):
    # 30,000 rows in one event (a reader the server coalesced for): the oldest 10,000 are shown
    # at once, the rest wait for the display; the event's route goes with its last row
    shown = page.evaluate(
        """() => {
            document.getElementById('speed').value = 1;
            receive({iteration: 30000, total: 1000000, route: [[0, 0], [1, 1]], best_route: null,
                     history: Array.from({length: 30000}, (_, i) => ({iteration: i + 1, steps: 2,
                       arrived: 1, best_length_cells: 40, mean_length_cells: 50,
                       best_so_far_cells: 40}))});
            return [antroute.waiting(), antroute.history.length, antroute.steps,
                    antroute.history[antroute.history.length - 1].iteration, antroute.live];
        }"""
    )
    assert shown == [20000, 10000, 20000, 10000, None]
    # shown one at a time from there, in order (Step's function: no run is streaming)
    page.evaluate("step()")
    assert page.evaluate("[antroute.waiting(), antroute.shown.iteration]") == [19999, 10001]
