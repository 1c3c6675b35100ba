"""A fleet on the page of `antroute serve`, in Debian's headless chromium as test_serve_browser.py
drives it: members added with two clicks (the scenario's UAV becoming the first), renamed,
retyped, dragged and removed, each one step of the history; the core's message for a bad
member; the fleet planners offered apart; a fleet's run drawing each member's route in its
colour with the fleet's figures under the map."""

import io
import itertools
import json
import math

import pytest
import test_serve_browser as browser_tests

import antroute

# the fixtures of test_serve_browser.py (a server, browser and page of this module's own)
server, browser, page = browser_tests.server, browser_tests.browser, browser_tests.page
at, scenario = browser_tests.at, browser_tests.scenario
colour_near, hex_rgb = browser_tests.colour_near, browser_tests.hex_rgb


WING_START, WING_TARGET = [-8, -14], [8, 15]


def near_route(point, route):
    """The distance from a point to a polyline, cells."""
    best = float("inf")
    for (ax, ay), (bx, by) in itertools.pairwise(route):
        dx, dy = bx - ax, by - ay
        k = max(0.0, min(1.0, ((point[0] - ax) * dx + (point[1] - ay) * dy) / (dx * dx + dy * dy)))
        best = min(best, math.hypot(point[0] - ax - k * dx, point[1] - ay - k * dy))
    return best


def add_member(page, start, target):
    page.click("[data-mode=member]")
    page.mouse.click(*at(page, *start))
    page.mouse.click(*at(page, *target))
    page.click("[data-mode=move]")
    page.wait_for_function("antroute.valid")


def set_field(page, key, value):
    selector = f"[data-key='{key}']"
    page.fill(selector, value)
    page.dispatch_event(selector, "change")


# a fleet file of three: the lead (the scenario's start and target), a faster wing of its own,
# a third leaving 5 s later
FLEET = (
    antroute.preset_toml("paper-four-threats").replace(
        'name = "paper-four-threats"', 'name = "three"'
    )
    + """
[fleet]
separation_km = 3.0
arrival_window_s = 20

[[member]]
name = "lead"

[[member]]
name = "wing"
start = [-8, -14]
target = [8, 15]
speed_kmh = 3000

[[member]]
name = "third"
start = [-14, -11]
target = [14, 12]
departure_s = 5
"""
)


def test_a_fleet_file_opened_shows_its_members_on_the_map_and_in_the_panel(page, tmp_path):
    from PIL import Image

    path = tmp_path / "three.toml"
    path.write_text(FLEET)
    page.set_input_files("#open", str(path))
    page.wait_for_function("antroute.scenario.name === 'three' && antroute.valid")
    assert [m["name"] for m in scenario(page)["member"]] == ["lead", "wing", "third"]
    names = page.eval_on_selector_all(
        "#members [data-key$='.name']", "xs => xs.map((x) => x.value)"
    )
    assert names == ["lead", "wing", "third"]
    assert page.input_value("[data-key='member.1.speed_kmh']") == "3000"
    assert page.input_value("[data-key='member.2.departure_s']") == "5"
    assert page.input_value("[data-key='member.0.speed_kmh']") == ""  # the scenario's
    assert page.input_value("[data-key='fleet.arrival_window_s']") == "20"
    # each member's own start and target in its colour; the lead's ring around the scenario's
    image = Image.open(io.BytesIO(page.locator("#map").screenshot())).convert("RGB")
    scale = image.width / 640
    colours = page.evaluate("[0, 1, 2].map((i) => antroute.memberColour(i))")
    for i, point in [(1, [-8, -14]), (1, [8, 15]), (2, [-14, -11]), (2, [14, 12])]:
        px, py = page.evaluate("([x, y]) => antroute.toCanvas(x, y)", point)
        assert colour_near(image, scale, px - 4, py, hex_rgb(colours[i]), reach=1)
    for point in (scenario(page)["start"], scenario(page)["target"]):
        px, py = page.evaluate("([x, y]) => antroute.toCanvas(x, y)", point)
        assert colour_near(image, scale, px + 10, py, hex_rgb(colours[0]))


def test_adding_a_member_by_two_clicks_makes_the_uav_the_first_member_and_undoes_in_one_step(page):
    assert "member" not in scenario(page)
    assert page.is_visible("#fleet-one") and not page.is_visible("#members")
    page.click("[data-mode=member]")
    page.mouse.click(*at(page, *WING_START))
    # the start is kept until the target is clicked: no edit yet
    assert "member" not in scenario(page)
    assert page.evaluate("antroute.memberDraft") == WING_START
    page.mouse.click(*at(page, *WING_TARGET))
    assert scenario(page)["member"] == [
        {"name": "uav"},
        {"name": "uav-2", "start": WING_START, "target": WING_TARGET},
    ]
    page.wait_for_function("antroute.valid")
    assert page.locator("#members tbody tr").count() == 2
    assert page.input_value("[data-key='member.1.name']") == "uav-2"
    # the blank fields show the scenario's values, which the member flies with
    speed = scenario(page)["uav"]["speed_kmh"]
    assert page.get_attribute("[data-key='member.1.speed_kmh']", "placeholder") == f"{speed:g}"
    page.keyboard.press("Control+z")
    assert "member" not in scenario(page)
    assert page.locator("#members tbody tr").count() == 0
    page.keyboard.press("Control+Shift+z")
    assert [m["name"] for m in scenario(page)["member"]] == ["uav", "uav-2"]


def test_a_member_is_renamed_retyped_dragged_and_removed_each_one_step_of_the_history(page):
    add_member(page, WING_START, WING_TARGET)
    before = scenario(page)
    set_field(page, "member.1.name", "wing")
    set_field(page, "member.1.speed_kmh", "3000")
    set_field(page, "member.1.max_load_factor", "9")
    set_field(page, "member.1.departure_s", "5")
    set_field(page, "fleet.separation_km", "3")
    set_field(page, "fleet.arrival_window_s", "10")
    page.wait_for_function("antroute.valid && antroute.scenario.fleet.arrival_window_s === 10")
    s = scenario(page)
    assert s["member"][1] == {
        "name": "wing", "start": WING_START, "target": WING_TARGET,
        "speed_kmh": 3000, "max_load_factor": 9, "departure_s": 5,
    }  # fmt: skip
    assert s["fleet"] == {"separation_km": 3, "arrival_window_s": 10}
    # drag the member's own start one cell west: it, not the scenario's start, moves
    page.mouse.move(*at(page, *WING_START))
    page.mouse.down()
    page.mouse.move(*at(page, -8.5, -14), steps=4)
    page.mouse.move(*at(page, -9, -14), steps=4)
    page.mouse.up()
    assert scenario(page)["member"][1]["start"] == [-9, -14]
    assert scenario(page)["start"] == before["start"]
    assert page.evaluate("antroute.selected") == {"kind": "member", "index": 1}
    # a blank field is the scenario's value again: the key goes
    set_field(page, "member.1.max_load_factor", "")
    page.wait_for_function("antroute.valid && !('max_load_factor' in antroute.scenario.member[1])")
    # remove it with its row's button; the first member stays, a fleet of one
    page.click("[data-remove='1']")
    assert scenario(page)["member"] == [{"name": "uav"}]
    # every edit above is one step back
    page.keyboard.press("Control+z")
    assert scenario(page)["member"][1]["name"] == "wing"
    page.keyboard.press("Control+z")
    assert scenario(page)["member"][1]["max_load_factor"] == 9
    page.keyboard.press("Control+z")
    assert scenario(page)["member"][1]["start"] == WING_START
    for _ in range(6):
        page.keyboard.press("Control+z")
    assert scenario(page) == before
    # the selected member goes with the Delete key too
    page.mouse.click(*at(page, *WING_TARGET))
    page.keyboard.press("Delete")
    assert scenario(page)["member"] == [{"name": "uav"}]


def test_a_bad_member_shows_the_cores_message_in_the_fleets_panel_and_marks_its_row(page):
    add_member(page, WING_START, WING_TARGET)
    set_field(page, "member.1.name", "")
    page.wait_for_function("antroute.valid === false")
    message = page.text_content("#scenario-error")
    assert "member[1]" in message and "name" in message
    # the message is in the fleet's panel, its member's row marked
    assert page.locator("#fleet-fields #scenario-error").count() == 1
    marked = "[...document.querySelectorAll('#members tr.bad')].map((r) => r.dataset.member)"
    assert page.evaluate(marked) == ["1"]
    page.click("#undo")
    page.wait_for_function("antroute.valid")
    assert page.text_content("#scenario-error") == ""
    assert page.evaluate(marked) == []


def test_each_member_is_drawn_in_its_colour_with_its_name(page):
    from PIL import Image

    add_member(page, WING_START, WING_TARGET)
    add_member(page, [-14, -14], [14, 9])
    colours = page.evaluate("[0, 1, 2].map((i) => antroute.memberColour(i))")
    assert len(set(colours)) == 3
    image = Image.open(io.BytesIO(page.locator("#map").screenshot())).convert("RGB")
    scale = image.width / 640
    for i, (start, target) in enumerate([(WING_START, WING_TARGET), ([-14, -14], [14, 9])], 1):
        for point in (start, target):
            px, py = page.evaluate("([x, y]) => antroute.toCanvas(x, y)", point)
            assert colour_near(image, scale, px - 4, py, hex_rgb(colours[i]), reach=1)
    # the first member is the scenario's start: a ring of its colour around it
    px, py = page.evaluate("([x, y]) => antroute.toCanvas(x, y)", scenario(page)["start"])
    assert colour_near(image, scale, px + 10, py, hex_rgb(colours[0]))


def test_the_fleet_planners_are_offered_apart_and_not_compared(page):
    fleet = page.eval_on_selector_all(
        "#planner optgroup[label='fleet planners'] option", "os => os.map((o) => o.value)"
    )
    assert fleet == antroute.FLEET_PLANNERS
    compared = page.eval_on_selector_all("#compare-planners input", "xs => xs.map((x) => x.value)")
    assert not set(compared) & set(fleet)


def test_running_a_fleet_draws_each_members_route_and_the_fleets_figures(page):
    from PIL import Image

    add_member(page, WING_START, WING_TARGET)
    set_field(page, "member.1.departure_s", "5")
    set_field(page, "fleet.separation_km", "3")
    page.wait_for_function("antroute.valid && antroute.scenario.fleet")
    page.select_option("#planner", "prioritised")
    page.click("#run")
    page.wait_for_function("antroute.result !== null && antroute.result.fleet", timeout=60_000)
    result = page.evaluate("antroute.result")
    # the same fleet as the Python API for the same scenario and seed
    edited = antroute.Scenario.from_json(json.dumps(scenario(page)), "<page>")
    expected = antroute.plan(edited, "prioritised", seed=0).to_dict()
    assert [m["waypoints"] for m in result["members"]] == [
        m["waypoints"] for m in expected["members"]
    ]
    fleet = result["fleet"]
    assert fleet["cost_km"] == expected["fleet"]["cost_km"]
    assert page.text_content("#f-cost") == f"{fleet['cost_km']:.2f} km"
    least = fleet["min_separation_km"]
    assert page.text_content("#f-separation") == ("-" if least is None else f"{least:.2f} km")
    assert page.locator("#fleet-members tbody tr").count() == 2
    assert page.text_content("#s-status").startswith("feasible" if fleet["feasible"] else "NOT")
    # the key names the members in their colours
    keys = page.eval_on_selector_all("#key .entry", "es => es.map((e) => e.textContent)")
    assert keys[:2] == ["uav", "uav-2"]
    # each member's route is drawn in its colour: on the midpoint of each of its legs
    image = Image.open(io.BytesIO(page.locator("#map").screenshot())).convert("RGB")
    scale = image.width / 640
    routes = [m["waypoints"] for m in result["members"]]
    for i, route in enumerate(routes):
        rgb = hex_rgb(page.evaluate(f"antroute.memberColour({i})"))
        # where a later member's route (drawn over it) passes, it may be hidden
        mids = [((a[0] + b[0]) / 2, (a[1] + b[1]) / 2) for a, b in itertools.pairwise(route)]
        shown = [p for p in mids if all(near_route(p, later) > 0.5 for later in routes[i + 1 :])]
        assert shown
        for point in shown:
            px, py = page.evaluate("([x, y]) => antroute.toCanvas(x, y)", point)
            assert colour_near(image, scale, px, py, rgb), (result["members"][i]["name"], point)
    # the exports say what they cannot do for a fleet
    assert "fleet" in page.text_content("#export-what")
    assert page.locator("#exports button:not([disabled])").count() == 0
    # a one-UAV planner plans each member alone: a fleet's result too
    page.select_option("#planner", "optimal")
    page.click("#run")
    page.wait_for_function("antroute.result !== null && antroute.result.fleet", timeout=60_000)
    assert page.evaluate("antroute.result.fleet.planner") == "optimal"


def test_a_fleet_over_terrain_shows_each_members_vertical_profile(page):
    page.select_option("#preset", "fleet-terrain-ridge")
    page.wait_for_function("antroute.terrain && antroute.terrain.loaded", timeout=30_000)
    names = [m["name"] for m in scenario(page)["member"]]
    page.select_option("#planner", "prioritised")
    page.click("#run")
    page.wait_for_function(
        f"Object.keys(antroute.fleetProfiles).length === {len(names)}", timeout=60_000
    )
    result = page.evaluate("antroute.result")
    profiles = page.evaluate("antroute.fleetProfiles")
    for m in result["members"]:
        assert profiles[m["name"]]["route_altitude_m"] == pytest.approx(m["altitudes_m"])
    shown = page.eval_on_selector_all(
        "#fleet-profiles .member-profile", "ps => ps.map((p) => p.dataset.member)"
    )
    assert shown == names
    # a flat scenario again: no profile
    page.select_option("#preset", "paper-four-threats")
    page.wait_for_function("antroute.terrain === null")
    assert page.locator("#fleet-profiles .member-profile").count() == 0


def test_flying_a_fleet_animates_each_member_in_time_and_a_click_replans_the_members_touched(
    page, tmp_path
):
    from antroute.serve import ServeConfig

    path = tmp_path / "three.toml"
    path.write_text(FLEET)
    page.set_input_files("#open", str(path))
    page.wait_for_function("antroute.scenario.name === 'three' && antroute.valid")
    # a fleet flies with the fleet planners
    options = page.eval_on_selector_all("#fly-planner option", "xs => xs.map((x) => x.value)")
    assert options == list(antroute.flight.fleet.FLEET_FLIGHT_PLANNERS)
    assert page.text_content("#fly-at") == "at s"
    page.select_option("#fly-planner", "prioritised")
    page.click("#fly")
    page.wait_for_function("antroute.flight && antroute.flight.fleet && antroute.flight.t > 3")
    assert page.evaluate("antroute.mode") == "fly"
    names = page.evaluate("antroute.flight.out.members.map((m) => m.name)")
    assert names == ["lead", "wing", "third"]
    # a radar pops up ahead of the members, at the moment shown
    t = page.evaluate("antroute.flight.t")
    browser_tests.click_map(page, 2, 3)
    page.wait_for_function(
        "antroute.flight.popUps.length === 1 && !antroute.flight.waiting", timeout=30_000
    )
    pop_up = page.evaluate("antroute.flight.popUps[0]")
    assert pop_up["center"] == pytest.approx([2, 3], abs=0.15) and pop_up["radius"] == 3
    assert pop_up["at_s"] >= t
    event = page.evaluate("antroute.flight.out.fleet.events[0]")
    assert event["known_at_s"] == pop_up["at_s"] and event["replanned"]
    row = page.eval_on_selector_all("#fly-events tbody td", "e => e.map(x => x.textContent)")
    assert row[:3] == ["0", f"{pop_up['at_s']:.1f}", "replanned " + ", ".join(event["replanned"])]
    # the page's flight is the Python API's with that pop-up
    same = antroute.flight.fly_fleet(
        antroute.Scenario.from_json(json.dumps(scenario(page)), "<page>"),
        [{"at_s": pop_up["at_s"], "radar": {"center": pop_up["center"], "radius": 3}}],
        planner="prioritised",
        flight_time_limit_s=ServeConfig().time_limit_s,
    )
    flown = page.evaluate("antroute.flight.out.members.map((m) => m.flown_waypoints)")
    assert flown == [m["flown_waypoints"] for m in same["members"]]
    # every member flies on to its target, and the status says how the fleet ended
    page.wait_for_function("antroute.flight.t >= antroute.flight.end", timeout=30_000)
    for name, path_flown in zip(names, flown, strict=True):
        assert page.evaluate(f"antroute.memberAt({json.dumps(name)})") == pytest.approx(
            path_flown[-1]
        )
    least = same["fleet"]["min_separation_km"]
    status = page.text_content("#fly-status")
    assert status.endswith(f"arrived, feasible, least separation {least:.2f} km"), status
