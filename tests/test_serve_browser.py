"""The page of `antroute serve` in a real browser: Playwright drives Debian's headless chromium
against `antroute serve` on loopback. Drag the start, add a radar, run the colony to its result,
find the drawn route's pixels, download the QGroundControl plan and parse it; stop a long run.

`ANTROUTE_SERVE_SCREENSHOT=PATH` also saves the page after the run (docs/serve-page.png), and
`ANTROUTE_SERVE_FLY_SCREENSHOT=PATH` after a flight with a pop-up (docs/serve-fly.png)."""

import io
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

import numpy as np
import pytest

import antroute

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--no-sandbox", "--headless", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]  # fmt: skip
#: The result's colour on the map (app.js FINAL).
ROUTE_RGB = (255, 0, 200)

sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is in the test extra")
if not os.path.exists(CHROMIUM):
    pytest.skip(
        f"{CHROMIUM} is missing: `make install` installs Debian's chromium with apt-get, which "
        "could not run here",
        allow_module_level=True,
    )


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def server():
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "antroute.cli", "serve", "--port", str(port), "--max-runs", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    while True:
        try:
            urllib.request.urlopen(url + "/api/presets", timeout=1).read()
            break
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                proc.kill()
                raise RuntimeError(
                    f"antroute serve did not start: {proc.stderr.read()!r}"
                ) from None
            time.sleep(0.1)
    yield url
    proc.terminate()
    proc.wait(timeout=30)


@pytest.fixture(scope="module")
def browser():
    profile = tempfile.mkdtemp(prefix="antroute-chromium-")
    with sync_api.sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            profile,
            executable_path=CHROMIUM,
            args=ARGS,
            headless=True,
            accept_downloads=True,
            viewport={"width": 1180, "height": 900},
        )
        yield context
        context.close()
    shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture
def page(server, browser):
    page = browser.new_page()
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(server + "/")
    page.wait_for_selector("body[data-ready='1']", timeout=30_000)
    yield page
    page.close()
    assert errors == []


def at(page, x, y):
    """The page coordinates of map point (x, y) in cells."""
    box = page.locator("#map").bounding_box()
    px, py = page.evaluate("([x, y]) => antroute.toCanvas(x, y)", [x, y])
    return box["x"] + px * box["width"] / 640, box["y"] + py * box["height"] / 640


def scenario(page):
    return page.evaluate("antroute.scenario")


def test_edit_run_see_the_route_and_download_the_plan(page, tmp_path):
    from PIL import Image

    # drag the start from (-11, -14) to (-12, -14)
    page.mouse.move(*at(page, -11, -14))
    page.mouse.down()
    page.mouse.move(*at(page, -11.6, -14), steps=4)
    page.mouse.move(*at(page, -12, -14), steps=4)
    page.mouse.up()
    assert scenario(page)["start"] == [-12, -14]
    # add a radar with a click
    page.click("[data-mode=radar]")
    page.mouse.click(*at(page, 9, -9))
    radars = scenario(page)["radar"]
    assert len(radars) == 5 and radars[-1]["radius"] == 3
    assert radars[-1]["center"] == pytest.approx([9, -9], abs=0.15)
    page.click("[data-mode=move]")
    # undo and redo the radar
    page.keyboard.press("Control+z")
    assert len(scenario(page)["radar"]) == 4
    page.keyboard.press("Control+Shift+z")
    assert len(scenario(page)["radar"]) == 5
    # a geo origin, so that the route can be exported for ground control
    page.fill("[data-key='map.geo_origin.0']", "47.0")
    page.dispatch_event("[data-key='map.geo_origin.0']", "change")
    page.fill("[data-key='map.geo_origin.1']", "8.0")
    page.dispatch_event("[data-key='map.geo_origin.1']", "change")
    page.wait_for_function("antroute.valid && antroute.scenario.map.geo_origin[1] === 8")
    assert page.text_content("#rmin") == "6.80"

    page.click("#run")
    page.wait_for_function("antroute.result !== null", timeout=60_000)
    assert page.text_content("#s-status") == "feasible, max_iterations"
    result = page.evaluate("antroute.result")
    # the same route as the Python API (and so `antroute plan`) for the same scenario and seed
    edited = antroute.Scenario.from_json(json.dumps(scenario(page)), "<page>")
    assert result["waypoints"] == antroute.plan(edited, seed=0).waypoints
    assert result["length_km"] == pytest.approx(
        float(page.text_content("#s-length")[:-3]), abs=0.01
    )

    # the route is drawn: the result's colour lies on the midpoint of its legs
    png = page.locator("#map").screenshot()
    image = Image.open(io.BytesIO(png)).convert("RGB")
    scale = image.width / 640
    hits = 0
    legs = list(zip(result["waypoints"], result["waypoints"][1:], strict=False))
    for (x0, y0), (x1, y1) in legs:
        px, py = page.evaluate(
            "([x, y]) => antroute.toCanvas(x, y)", [(x0 + x1) / 2, (y0 + y1) / 2]
        )
        window = [image.getpixel((round(px * scale) + dx, round(py * scale) + dy))
                  for dx in range(-2, 3) for dy in range(-2, 3)]  # fmt: skip
        hits += any(sum(abs(a - b) for a, b in zip(c, ROUTE_RGB, strict=True)) < 60 for c in window)
    assert hits == len(legs)
    # and not elsewhere: a corner of the map is free of it
    corner = [image.getpixel((x, y)) for x in range(40, 60) for y in range(40, 60)]
    assert not any(sum(abs(a - b) for a, b in zip(c, ROUTE_RGB, strict=True)) < 60 for c in corner)
    shot = os.environ.get("ANTROUTE_SERVE_SCREENSHOT")
    if shot:
        page.evaluate("window.scrollTo(0, 0)")
        page.screenshot(path=shot)

    # download the QGroundControl plan and parse it
    with page.expect_download() as download:
        page.click("[data-export=qgc-plan]")
    path = tmp_path / download.value.suggested_filename
    download.value.save_as(path)
    assert path.name == "paper-four-threats.plan"
    plan = json.loads(path.read_text())
    items = plan["mission"]["items"]
    # a whole mission: the take-off, the route's waypoints, the landing at the target
    assert [i["command"] for i in items] == [22] + [16] * (len(items) - 2) + [21]
    latlon = result["waypoints_latlon"]
    assert items[0]["params"][4:6] == pytest.approx(latlon[0], abs=1e-9)
    assert items[-1]["params"][4:6] == pytest.approx(latlon[-1], abs=1e-9)
    assert len(plan["geoFence"]["circles"]) == 5


def test_a_long_run_streams_live_and_stop_ends_it_in_the_engine(page):
    page.fill("[data-param=iterations]", "1000000")
    page.click("#run")
    # the colony streams: iterations, a pheromone heat map, the convergence chart
    page.wait_for_function(
        "antroute.live && antroute.live.pheromone && antroute.history.length > 3", timeout=60_000
    )
    assert page.text_content("#s-status") == "running"
    page.click("#stop")
    page.wait_for_function("antroute.result !== null", timeout=60_000)
    assert page.text_content("#s-status") == "feasible, interrupted"
    assert 0 < page.evaluate("antroute.result.iterations") < 1_000_000


def test_an_invalid_edit_shows_the_cores_message_beside_the_field(page):
    page.fill("[data-key='uav.turn_limit_deg']", "200")
    page.dispatch_event("[data-key='uav.turn_limit_deg']", "change")
    page.wait_for_function("document.getElementById('scenario-error').textContent !== ''")
    assert page.text_content("#scenario-error") == (
        "<scenario>: uav.turn_limit_deg: must be in (0, 180] degrees, got 200"
    )
    assert "bad" in page.get_attribute("[data-key='uav.turn_limit_deg']", "class")
    assert page.text_content("#rmin") == "-"


def test_the_convergence_chart_draws_a_run_of_hundreds_of_thousands_of_iterations(page):
    # Math.min(...rows) and push(...rows) overflow the call stack on long runs; the page loops
    drawn = page.evaluate(
        """() => {
            antroute.history = Array.from({length: 300000}, (_, i) => (
                {best_length_cells: 40 - i * 1e-5, mean_length_cells: 50, steps: 1}));
            chart();
            return true;
        }"""
    )
    assert drawn is True


def draw_zone(page, vertices):
    page.click("[data-mode=zone]")
    for x, y in vertices:
        page.mouse.click(*at(page, x, y))
    page.keyboard.press("Enter")
    page.click("[data-mode=move]")


def test_a_zones_mid_edge_handle_adds_a_vertex_that_drags_and_undoes(page):
    square = [[4, -14], [10, -14], [10, -8], [4, -8]]
    draw_zone(page, square)
    assert scenario(page)["no_fly"] == [{"polygon": square}]
    # press the handle in the middle of the south edge and drag it 2 cells south
    page.mouse.move(*at(page, 7, -14))
    page.mouse.down()
    page.mouse.move(*at(page, 7, -15), steps=4)
    page.mouse.move(*at(page, 7, -16), steps=4)
    page.mouse.up()
    polygon = scenario(page)["no_fly"][0]["polygon"]
    assert len(polygon) == 5
    assert polygon[0] == [4, -14] and polygon[2:] == [[10, -14], [10, -8], [4, -8]]
    assert polygon[1] == pytest.approx([7, -16], abs=0.15)
    page.wait_for_function("antroute.valid")
    # a click alone on the handle of the new vertex's east edge adds its midpoint
    mid = page.evaluate("antroute.midpoints(antroute.scenario.no_fly[0].polygon)[1]")
    page.mouse.click(*at(page, *mid))
    polygon = scenario(page)["no_fly"][0]["polygon"]
    assert len(polygon) == 6 and polygon[2] == pytest.approx(mid, abs=0.05)
    # each insertion is one step of the history
    page.keyboard.press("Control+z")
    assert len(scenario(page)["no_fly"][0]["polygon"]) == 5
    page.keyboard.press("Control+z")
    assert scenario(page)["no_fly"][0]["polygon"] == square
    page.keyboard.press("Control+Shift+z")
    assert len(scenario(page)["no_fly"][0]["polygon"]) == 5


def colour_near(image, scale, px, py, rgb, tolerance=60, reach=2):
    window = [image.getpixel((round(px * scale) + dx, round(py * scale) + dy))
              for dx in range(-reach, reach + 1) for dy in range(-reach, reach + 1)]  # fmt: skip
    return any(sum(abs(a - b) for a, b in zip(c, rgb, strict=True)) < tolerance for c in window)


def hex_rgb(colour):
    return tuple(int(colour[i : i + 2], 16) for i in (1, 3, 5))


def test_compare_runs_the_planners_at_once_and_draws_their_routes_and_table(page):
    from PIL import Image

    posts = []
    page.on("request", lambda r: r.method == "POST" and posts.append(r.url.split("/api/")[-1]))
    page.fill("#compare-seeds", "2")
    page.click("#compare")
    page.wait_for_function("antroute.comparison !== null && antroute.comparison !== undefined")
    # one request: the server runs the planners at once (not one plan after another)
    assert [p for p in posts if p != "validate"] == ["compare"]
    c = page.evaluate("antroute.comparison")
    assert [p["planner"] for p in c["planners"]] == ["aco", "optimal", "theta-star"]
    assert page.text_content("#compare-heading") == c["heading"]
    header = page.eval_on_selector_all("#compare-table thead th", "e => e.map(x => x.textContent)")
    assert header == ["planner", "found", "length km", "gap %", "max turn deg", "turn viol.",
                      "threat viol.", "time ms"]  # fmt: skip
    cells = page.eval_on_selector_all(
        "#compare-table tbody tr", "rows => rows.map(r => [...r.cells].map(c => c.textContent))"
    )
    keep = [c["table"]["columns"].index(name) for name in header]
    assert cells == [[row[k] for k in keep] for row in c["table"]["rows"]]
    assert cells[1][2] == f"{c['optimal_length_km']:.2f}" and cells[1][3] == "0.00"
    # each planner's route is drawn in its row's colour
    png = page.locator("#map").screenshot()
    image = Image.open(io.BytesIO(png)).convert("RGB")
    scale = image.width / 640
    colours = page.evaluate("COLOURS")
    for i, route in enumerate(c["routes"]):
        rgb = hex_rgb(colours[i])
        legs = list(zip(route["waypoints"], route["waypoints"][1:], strict=False))
        seen = 0
        for (x0, y0), (x1, y1) in legs:
            px, py = page.evaluate(
                "([x, y]) => antroute.toCanvas(x, y)", [(x0 + x1) / 2, (y0 + y1) / 2]
            )
            seen += colour_near(image, scale, px, py, rgb)
        assert seen >= 1, route["planner"]


def test_terrain_is_shaded_under_the_map_and_a_plan_shows_its_vertical_profile(page, server):
    import base64

    from PIL import Image

    page.select_option("#preset", "terrain-ridge")
    page.wait_for_function("antroute.terrain && antroute.terrain.loaded", timeout=30_000)
    # the map shows the server's hillshade: a cell far from the radars has its colour
    body = json.dumps({"scenario": antroute.preset_toml("terrain-ridge")}).encode()
    request = urllib.request.Request(
        server + "/api/terrain", body, {"Content-Type": "application/json"}
    )
    shade = json.loads(urllib.request.urlopen(request, timeout=30).read())["hillshade"]
    relief = Image.open(io.BytesIO(base64.b64decode(shade["png"].split(",", 1)[1])))
    relief = relief.convert("RGB")
    png = page.locator("#map").screenshot()
    image = Image.open(io.BytesIO(png)).convert("RGB")
    scale = image.width / 640
    for x, y in [(-20, 20), (-20, -20), (-6, -20), (-1, 18)]:  # flat corners, the ridge
        px, py = page.evaluate("([x, y]) => antroute.toCanvas(x, y)", [x, y])
        want = relief.getpixel((x + 24, 47 - (y + 24)))  # the image is north up
        got = image.getpixel((round(px * scale), round(py * scale)))
        assert sum(abs(a - b) for a, b in zip(got, want, strict=True)) < 30, (x, y, got, want)
    assert page.is_hidden("#profile")
    # plan: the profile of the route appears below the chart
    page.select_option("#planner", "optimal")
    page.click("#run")
    page.wait_for_function("antroute.profile !== null", timeout=60_000)
    assert page.is_visible("#profile")
    profile = page.evaluate("antroute.profile")
    altitudes = page.evaluate("antroute.result.altitudes_m")
    assert profile["route_altitude_m"] == pytest.approx(altitudes)
    shot = Image.open(io.BytesIO(page.locator("#profile").screenshot())).convert("RGB")
    colours = {tuple(c) for c in np.asarray(shot).reshape(-1, 3).tolist()}
    for rgb, what in (((21, 101, 192), "the route's altitude"), ((210, 180, 140), "the terrain")):
        assert any(sum(abs(a - b) for a, b in zip(c, rgb, strict=True)) < 40 for c in colours), what
    # a flat scenario again: no hillshade, no profile
    page.select_option("#preset", "paper-four-threats")
    page.wait_for_function("antroute.terrain === null")
    assert page.is_hidden("#profile")


def click_map(page, x, y):
    """Click map point (x, y) in cells, scrolling the map into view first."""
    px, py = page.evaluate("([x, y]) => antroute.toCanvas(x, y)", [x, y])
    width = page.locator("#map").bounding_box()["width"]
    page.locator("#map").click(position={"x": px * width / 640, "y": py * width / 640})


def test_fly_drops_a_pop_up_where_clicked_and_the_uav_flies_the_replanned_route(page):
    from PIL import Image

    from antroute.flight import fly

    # fly mode before a flight: a click drops nothing and says why
    page.click("[data-mode=fly]")
    click_map(page, 0, 0)
    assert page.text_content("#message") == "press Fly first: a pop-up appears while the UAV flies"
    assert len(scenario(page)["radar"]) == 4 and page.evaluate("antroute.flight") is None
    page.select_option("#fly-planner", "optimal")
    page.click("#fly")
    page.wait_for_function("antroute.flight && antroute.flight.km > 25", timeout=30_000)
    assert page.evaluate("antroute.mode") == "fly"
    planned = page.evaluate("antroute.flight.out.planned_waypoints")
    # a point of the planned route about 75 km along, well ahead of the UAV
    cum = np.concatenate([[0], np.cumsum(np.hypot(*np.diff(np.array(planned), axis=0).T)) * 3])
    k = int(np.searchsorted(cum, 75))
    ahead = planned[k]
    before_km = page.evaluate("antroute.flight.km")
    click_map(page, *ahead)
    page.wait_for_function(
        "antroute.flight.popUps.length === 1 && !antroute.flight.waiting", timeout=30_000
    )
    pop_up = page.evaluate("antroute.flight.popUps[0]")
    assert pop_up["center"] == pytest.approx(ahead, abs=0.15) and pop_up["radius"] == 3
    assert before_km <= pop_up["at_km"] < 75
    event = page.evaluate("antroute.flight.out.flight.events[0]")
    assert event["status"] == "replanned" and event["at_km"] == pop_up["at_km"]
    row = page.eval_on_selector_all("#fly-events tbody td", "e => e.map(x => x.textContent)")
    assert row[:4] == ["0", f"{event['at_km']:.1f}", "replanned", f"{event['replan_ms']:.2f}"]
    # the page's flight is `antroute fly`'s with that pop-up
    same = fly(
        antroute.Scenario.from_json(json.dumps(scenario(page)), "<page>"),
        [{"at_km": pop_up["at_km"], "radar": {"center": pop_up["center"], "radius": 3}}],
        planner="optimal",
    )
    flown = page.evaluate("antroute.flight.out.flight.flown_waypoints")
    assert flown == same["flight"]["flown_waypoints"]
    # the UAV flies on to the target along the new route
    page.wait_for_function(
        "antroute.flight.km >= antroute.flight.cum[antroute.flight.cum.length - 1]",
        timeout=30_000,
    )
    assert page.evaluate("antroute.uavAt()") == pytest.approx(flown[-1])
    assert page.text_content("#fly-status").endswith("arrived, feasible")
    shot = os.environ.get("ANTROUTE_SERVE_FLY_SCREENSHOT")
    if shot:
        page.evaluate("window.scrollTo(0, 0)")
        page.screenshot(path=shot)
    png = page.locator("#map").screenshot()
    image = Image.open(io.BytesIO(png)).convert("RGB")
    scale = image.width / 640
    # the pop-up's area is drawn red (but where the old route crosses it)
    cx, cy = pop_up["center"]
    red = 0
    for angle in np.linspace(0, 2 * np.pi, 8, endpoint=False):
        x, y = cx + 1.5 * np.cos(angle), cy + 1.5 * np.sin(angle)
        px, py = page.evaluate("([x, y]) => antroute.toCanvas(x, y)", [x, y])
        r, g, b = image.getpixel((round(px * scale), round(py * scale)))
        red += r > g + 40 and r > b + 40
    assert red >= 6
    after = event["route_after"]
    x, y = after[len(after) // 2]
    px, py = page.evaluate("([x, y]) => antroute.toCanvas(x, y)", [x, y])
    hits = colour_near(image, scale, px, py, (13, 71, 161)) or colour_near(
        image, scale, px, py, (255, 111, 0)
    )
    assert hits  # flown (blue) over the new route (orange)
    # a click after landing drops nothing
    click_map(page, 0, 0)
    assert page.evaluate("antroute.flight.popUps.length") == 1
    assert page.text_content("#message") == "the UAV has landed: press Fly to fly again"


def test_the_flyable_trajectory_is_drawn_and_exported(page, tmp_path):
    from PIL import Image

    page.check("#trajectory")
    page.click("#run")
    page.wait_for_function("antroute.result !== null", timeout=60_000)
    result = page.evaluate("antroute.result")
    same = antroute.plan("paper-four-threats", seed=0, trajectory=True)
    assert result["trajectory"] == same.trajectory
    assert page.text_content("#s-trajectory") == (
        f"{same.trajectory_length_km:.2f} km (tangent), bound {same.bound_length_km:.2f} km"
    )
    # drawn in green along its arcs, where it leaves the lattice route
    png = page.locator("#map").screenshot()
    image = Image.open(io.BytesIO(png)).convert("RGB")
    scale = image.width / 640
    points = result["trajectory"]["points"]
    samples = points[:: max(1, len(points) // 40)]
    seen = 0
    for x, y in samples:
        px, py = page.evaluate("([x, y]) => antroute.toCanvas(x, y)", [x, y])
        seen += colour_near(image, scale, px, py, (0, 200, 83), reach=1)
    assert seen >= 0.9 * len(samples)
    # the CSV export is of the trajectory (antroute export's default when the result has one)
    with page.expect_download() as download:
        page.click("[data-export=csv]")
    path = tmp_path / download.value.suggested_filename
    download.value.save_as(path)
    from antroute.io import export

    def csv(which):
        return export.WRITERS["csv"](export.prepare(result, source="<result>", path=which))

    assert path.read_text() == csv("trajectory") != csv("lattice")
