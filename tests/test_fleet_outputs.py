"""A fleet's exports and plot, read back: a QGroundControl plan and a `QGC WPL 110` mission per
member in a folder, one KML with a folder per member, one GeoJSON with a route per member timed
at every vertex, one CSV with a `member` column, and the map with every member in its colour.
Each fleet comes from `fleet_fixture.fleet_result`; the tests use nothing else of it."""

import copy
import csv
import io
import itertools
import json
import math
import xml.etree.ElementTree as ET

import pytest
from cli_run import antroute
from fleet_fixture import fleet_result

from antroute.io import fleet_export
from antroute.io.export import ExportError, waypoint_indices
from antroute.io.writers import DO_CHANGE_SPEED, NAV_WAYPOINT

GEO = (47.0, 8.0)
KML = "{http://www.opengis.net/kml/2.2}"
#: A geo-referenced fleet of three through paper-four-threats' defence; two names that are one
#: file name once made safe ("wing 1" and "wing:1"), one member leaving 5 s after the others.
FLEET_TOML = """
name = "fleet-geo"
start = [-11, -14]
target = [11, 15]
[map]
cells = [32, 32]
cell_km = 3.0
origin = [-16, -16]
geo_origin = [47.0, 8.0]
[uav]
speed_kmh = 3600
max_load_factor = 15
turn_limit_deg = 30
headings = 16
start_heading_range_deg = [0, 90]
[fleet]
arrival_window_s = 10
[[member]]
name = "lead"
[[member]]
name = "wing 1"
start = [-14, -11]
target = [14, 12]
[[member]]
name = "wing:1"
start = [-8, -14]
target = [8, 15]
departure_s = 5
[[radar]]
center = [-4, 0]
radius = 3
[[radar]]
center = [7, 6]
radius = 3
[[radar]]
center = [-3, -10]
radius = 3
[[radar]]
center = [-12, -8]
radius = 3
"""
FILES = {"lead": "lead", "wing 1": "wing_1", "wing:1": "wing_1-2"}
QGC_KEYS = ["fileType", "version", "groundStation", "mission", "geoFence", "rallyPoints"]
QGC_MISSION_KEYS = ["version", "firmwareType", "vehicleType", "cruiseSpeed", "hoverSpeed",
                    "plannedHomePosition", "items"]  # fmt: skip


@pytest.fixture(scope="module")
def fleet_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("fleet") / "fleet-geo.toml"
    path.write_text(FLEET_TOML)
    return path


@pytest.fixture(scope="module")
def fleet(fleet_file):
    r = fleet_result(fleet_file)
    assert [m.name for m in r.members] == list(FILES)
    assert r.separation_violations == r.arrival_violations == 0
    return r


@pytest.fixture(scope="module")
def terrain_fleet():
    return fleet_result("fleet-terrain-ridge")


@pytest.fixture
def fleet_dict(fleet):
    return copy.deepcopy(fleet.to_dict())


def _exported_times(m):
    """The member's time at each exported waypoint (its turn points)."""
    return [m.time_s[i] for i in waypoint_indices(m.to_dict())]


def test_qgc_plan_writes_a_plan_per_member_into_the_folder_it_creates(fleet, tmp_path):
    out = tmp_path / "missions" / "today"
    missions = fleet_export.export_fleet(fleet, "qgc-plan", out)
    assert sorted(p.name for p in out.iterdir()) == sorted(f"{f}.plan" for f in FILES.values())
    assert list(missions) == list(FILES)
    for m in fleet.members:
        plan = json.loads((out / f"{FILES[m.name]}.plan").read_text())
        assert all(k in plan for k in QGC_KEYS)
        assert all(k in plan["mission"] for k in QGC_MISSION_KEYS)
        assert plan["mission"]["cruiseSpeed"] == pytest.approx(m.speed_kmh / 3.6)
        items = plan["mission"]["items"]
        # the take-off, then the member's speed, then its waypoints
        assert items[1]["command"] == DO_CHANGE_SPEED
        assert items[1]["params"][1] == pytest.approx(m.speed_kmh / 3.6)
        a = plan["antroute"]
        assert (a["member"], a["departure_s"], a["speed_kmh"]) == (m.name, m.departure_s,
                                                                   m.speed_kmh)  # fmt: skip
        times = [t for t, item in zip(a["time_s"], items, strict=True)
                 if item["command"] == NAV_WAYPOINT]  # fmt: skip
        assert times == pytest.approx(_exported_times(m))
        assert times[0] == m.departure_s
        assert f"member {m.name} of the fleet fleet-geo: leaves at {m.departure_s:g} s" in a["note"]


def test_wpl_writes_a_mission_per_member_that_pymavlink_loads(fleet, tmp_path):
    from pymavlink import mavwp

    fleet_export.export_fleet(fleet, "wpl", tmp_path / "wpl")
    for m in fleet.members:
        loader = mavwp.MAVWPLoader()
        n = loader.load(str(tmp_path / "wpl" / f"{FILES[m.name]}.waypoints"))
        # home, the take-off, the speed, the waypoints, the landing
        assert n == len(_exported_times(m)) + 4
        speed = loader.wp(2)
        assert (speed.command, speed.param2) == (DO_CHANGE_SPEED, pytest.approx(m.speed_kmh / 3.6))
        lat, lon = m.waypoints_latlon[0]
        first = loader.wp(3)
        assert (first.command, first.x, first.y) == (16, pytest.approx(lat, abs=1e-7),
                                                     pytest.approx(lon, abs=1e-7))  # fmt: skip


def test_member_file_names_keep_letters_digits_dashes_and_underscores_and_never_collide():
    names = ["a b", "a/b", "A_B", "ok-1_2", "é", "a_b-2"]
    assert fleet_export.member_file_names(names) == ["a_b", "a_b-2", "A_B-3", "ok-1_2", "_",
                                                      "a_b-2-2"]  # fmt: skip


@pytest.mark.parametrize("fmt", ["qgc-plan", "wpl"])
def test_a_file_in_the_way_of_the_folder_is_refused_and_kept(fleet, tmp_path, fmt):
    out = tmp_path / "missions"
    out.write_text("mine\n")
    with pytest.raises(ExportError) as e:
        fleet_export.export_fleet(fleet, fmt, out)
    assert str(e.value) == (
        f"{out}: a fleet's {fmt} export is a folder of a file per member, and this is a file; "
        "give a folder (created if missing)"
    )
    assert out.read_text() == "mine\n"


def test_the_export_command_writes_a_fleet_result_folder_and_refuses_a_file_in_its_way(
    fleet, tmp_path
):
    result = tmp_path / "fleet.json"
    result.write_text(fleet.to_json())
    done = antroute("export", result, "--format", "qgc-plan", "--out", tmp_path / "plans")
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in (tmp_path / "plans").iterdir()) == sorted(
        f"{f}.plan" for f in FILES.values()
    )
    (tmp_path / "taken").write_text("mine\n")
    done = antroute("export", result, "--format", "wpl", "--out", tmp_path / "taken")
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"antroute: error: {tmp_path / 'taken'}: a fleet's wpl export is a folder of a file per "
        "member, and this is a file; give a folder (created if missing)"
    ]
    assert (tmp_path / "taken").read_text() == "mine\n"


def test_the_export_command_refuses_a_changed_member_with_one_line_naming_it(fleet_dict, tmp_path):
    fleet_dict["members"][2]["time_s"][3] += 1.0
    result = tmp_path / "fleet.json"
    result.write_text(json.dumps(fleet_dict))
    done = antroute("export", result, "--format", "kml", "--out", tmp_path / "f.kml")
    assert done.returncode == 2
    [line] = done.stderr.strip().splitlines()
    assert line.startswith(f"antroute: error: {result}: members[2] (wing:1): time_s[3]: ")
    assert not (tmp_path / "f.kml").exists()


def test_kml_has_a_folder_per_member_in_its_colour_and_the_threats_once(fleet, tmp_path):
    out = tmp_path / "fleet.kml"
    fleet_export.export_fleet(fleet, "kml", out)
    doc = ET.parse(out).getroot().find(f"{KML}Document")
    folders = doc.findall(f"{KML}Folder")
    assert [f.find(f"{KML}name").text for f in folders] == list(FILES)
    styles = []
    for folder, m in zip(folders, fleet.members, strict=True):
        marks = folder.findall(f"{KML}Placemark")
        lines = [p for p in marks if p.find(f"{KML}LineString") is not None]
        assert len(lines) == 1
        coords = lines[0].find(f"{KML}LineString/{KML}coordinates").text.split()
        assert len(coords) == len(m.waypoints)
        styles.append(lines[0].find(f"{KML}styleUrl").text)
        assert len(marks) == 1 + len(_exported_times(m))
    colours = {s.get("id"): s.find(f"{KML}LineStyle/{KML}color").text
               for s in doc.findall(f"{KML}Style")}  # fmt: skip
    assert len({colours[s.lstrip("#")] for s in styles}) == len(FILES)
    radars = [p for p in doc.findall(f"{KML}Placemark")
              if p.find(f"{KML}name").text.startswith("radar")]  # fmt: skip
    assert len(radars) == 4


def test_geojson_has_a_route_per_member_timed_at_every_vertex_and_the_threats_once(fleet, tmp_path):
    import geojson

    out = tmp_path / "fleet.geojson"
    fleet_export.export_fleet(fleet, "geojson", out)
    fc = json.loads(out.read_text())
    assert geojson.loads(out.read_text()).is_valid
    features = fc["features"]
    routes = [f for f in features if f["properties"]["kind"] == "route"]
    assert [r["properties"]["member"] for r in routes] == list(FILES)
    for route, m in zip(routes, fleet.members, strict=True):
        times = route["properties"]["time_s"]
        assert len(times) == len(route["geometry"]["coordinates"]) == len(m.waypoints)
        assert times == pytest.approx(m.time_s)
        points = [f for f in features if f["properties"]["kind"] == "waypoint"
                  and f["properties"]["member"] == m.name]  # fmt: skip
        assert [p["properties"]["time_s"] for p in points] == pytest.approx(_exported_times(m))
    assert sum(f["properties"]["kind"] == "radar" for f in features) == 4
    assert fc["antroute"]["fleet"] == fleet.to_dict()["fleet"]


def test_csv_has_the_member_first_and_the_time_of_every_waypoint(fleet, tmp_path):
    out = tmp_path / "fleet.csv"
    fleet_export.export_fleet(fleet, "csv", out)
    text = out.read_text()
    header = text.splitlines()[0].split(",")
    assert header[:3] == ["member", "index", "time_s"]
    rows = list(csv.DictReader(io.StringIO(text)))
    for m in fleet.members:
        own = [r for r in rows if r["member"] == m.name]
        assert [float(r["time_s"]) for r in own] == pytest.approx(_exported_times(m))
        assert [int(r["index"]) for r in own] == waypoint_indices(m.to_dict())
        assert own[0]["note"].startswith(f"antroute: fleet-geo/{m.name} (")


def test_a_terrain_fleet_flies_each_member_at_its_own_speed_and_altitudes(terrain_fleet, tmp_path):
    fleet_export.export_fleet(terrain_fleet, "qgc-plan", tmp_path / "p", geo_origin=GEO)
    speeds = {}
    for m in terrain_fleet.members:
        plan = json.loads((tmp_path / "p" / f"{m.name}.plan").read_text())
        speeds[m.name] = plan["mission"]["cruiseSpeed"] * 3.6
        waypoints = [i for i in plan["mission"]["items"] if i["command"] == NAV_WAYPOINT]
        assert waypoints[0]["Altitude"] == pytest.approx(m.altitudes_m[0])
    assert speeds == pytest.approx({"jet-1": 540, "jet-2": 540, "drone": 270})
    out = tmp_path / "t.geojson"
    fleet_export.export_fleet(terrain_fleet, "geojson", out, geo_origin=GEO)
    routes = [f for f in json.loads(out.read_text())["features"]
              if f["properties"]["kind"] == "route"]  # fmt: skip
    for route, m in zip(routes, terrain_fleet.members, strict=True):
        # [longitude, latitude, altitude] at every vertex, and its time
        assert [c[2] for c in route["geometry"]["coordinates"]] == pytest.approx(m.altitudes_m)
        assert route["properties"]["time_s"] == pytest.approx(m.time_s)


def test_a_member_that_fails_the_recheck_is_refused_by_name_and_nothing_is_written(
    fleet_dict, tmp_path
):
    wing = fleet_dict["members"][1]
    wing["waypoints"][3] = [7.0, 6.0]  # into radar 1, its headings made to agree
    w = wing["waypoints"]
    wing["headings_deg"] = [math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])) % 360
                            for a, b in itertools.pairwise(w)]  # fmt: skip
    with pytest.raises(ExportError, match=r"^fleet-geo: members\[1\] \(wing 1\): the route's "):
        fleet_export.export_fleet(fleet_dict, "qgc-plan", tmp_path / "out")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda m: m["time_s"].__setitem__(3, m["time_s"][3] + 1.0),
         r"members\[2\] \(wing:1\): time_s\[3\]: [0-9.]+ s is not when the member reaches "
         r"waypoint 3 leaving at 5 s at 3600 km/h \([0-9.]+ s\); the file was changed"),
        (lambda m: m.update(speed_kmh=4000),
         r"members\[2\] \(wing:1\): speed_kmh: must be the speed the member flies, in \(0, 3600\] "
         r"km/h \(its uav.speed_kmh\); got 4000"),
        (lambda m: m.update(departure_s=-1),
         r"members\[2\] \(wing:1\): departure_s: must be the member's departure, a finite "
         r"number of seconds >= 0; got -1"),
        (lambda m: m["time_s"].pop(), r"members\[2\] \(wing:1\): time_s: must list the time"),
        (lambda m: m.update(name="lead"), r"members\[2\]\.name: 'lead' is members\[0\]'s name"),
    ],
)  # fmt: skip
def test_a_changed_member_clock_is_refused(fleet_dict, tmp_path, change, message):
    change(fleet_dict["members"][2])
    with pytest.raises(ExportError, match=message):
        fleet_export.export_fleet(fleet_dict, "csv", tmp_path / "f.csv")
    assert not (tmp_path / "f.csv").exists()


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda r: r.pop("members"), "fleet-geo: members: must be the list of the members' "
         "results; got None"),
        (lambda r: r["members"].__setitem__(1, []), "fleet-geo: members[1]: must be the "
         "member's result as a JSON object; got []"),
        (lambda r: r["members"][0].pop("name"), "fleet-geo: members[0].name: must be the "
         "member's name, a non-empty text; got None"),
        (lambda r: r["fleet"].update(separation_violations=-1), "fleet-geo: "
         "fleet.separation_violations: must be a count, got -1"),
        (lambda r: r["fleet"].update(cost_km="short"), "fleet-geo: fleet.cost_km: must be null "
         "or a number, got 'short'"),
        (lambda r: r["fleet"]["closest"].update(members=["lead", "nobody"]), "fleet-geo: "
         "fleet.closest.members: must name two of the members; got ['lead', 'nobody']"),
        (lambda r: r["fleet"].update(elapsed_ms=math.nan), "fleet-geo: fleet: must hold JSON "
         "numbers only (no NaN, no infinity)"),
    ],
)  # fmt: skip
def test_a_broken_fleet_result_gets_one_message_naming_the_field(fleet_dict, tmp_path, change,
                                                                 message):  # fmt: skip
    change(fleet_dict)
    with pytest.raises(ExportError) as e:
        fleet_export.export_fleet(fleet_dict, "geojson", tmp_path / "f.geojson")
    assert str(e.value) == message
    assert not (tmp_path / "f.geojson").exists()


def test_members_of_another_world_are_refused(fleet_dict, tmp_path):
    fleet_dict["members"][1]["scenario_definition"]["radar"][0]["radius"] = 2.5
    with pytest.raises(ExportError) as e:
        fleet_export.export_fleet(fleet_dict, "kml", tmp_path / "f.kml")
    assert str(e.value) == (
        "fleet-geo: members[1].scenario_definition: its radar differ from members[0]'s; a "
        "fleet's members share one map and one defence"
    )


def test_a_fleet_in_conflict_is_refused_unless_allowed_and_then_marked(tmp_path):
    # the members planned alone, 3 km apart asked: the fleet checker finds 3 pairs closer
    text = FLEET_TOML.replace("[fleet]\n", "[fleet]\nseparation_km = 3.0\n")
    from antroute.api import Scenario, plan

    alone = plan(Scenario.from_toml(text, "fleet-geo.toml"), "optimal")
    fleet_dict = alone.to_dict()
    with pytest.raises(ExportError) as e:
        fleet_export.export_fleet(fleet_dict, "qgc-plan", tmp_path / "p")
    assert str(e.value) == (
        "fleet-geo: fleet: 3 pairs of members closer than the separation; refusing to export a "
        "fleet in conflict (parameter `allow_infeasible` exports it, marked as infeasible in "
        "every member's mission)"
    )
    missions = fleet_export.export_fleet(
        fleet_dict, "qgc-plan", tmp_path / "p", allow_infeasible=True
    )
    assert not any(m.feasible for m in missions.values())
    plan = json.loads((tmp_path / "p" / "lead.plan").read_text())
    assert plan["antroute"]["feasible"] is False
    assert plan["antroute"]["note"].endswith(
        "; FLEET NOT FEASIBLE, exported with --allow-infeasible: 3 pairs of members closer than "
        "the separation"
    )


def test_figures_changed_in_the_file_are_refused_by_the_fleet_checker(fleet_dict, tmp_path):
    fleet_dict["fleet"]["separation_violations"] = 1
    with pytest.raises(ExportError) as e:
        fleet_export.export_fleet(fleet_dict, "qgc-plan", tmp_path / "p")
    assert str(e.value) == (
        "fleet-geo: fleet.separation_violations: the file says 1, the fleet checker finds 0 in "
        "its members' routes and times: the file was changed"
    )
    assert not (tmp_path / "p").exists()


def test_a_fleet_exports_its_lattice_routes_only(fleet, tmp_path):
    with pytest.raises(ExportError) as e:
        fleet_export.export_fleet(fleet, "kml", tmp_path / "f.kml", path="trajectory")
    assert str(e.value) == (
        "fleet-geo: parameter `path`: a fleet exports its lattice routes, along which its "
        "separation was checked in time; choose lattice, not 'trajectory'"
    )


@pytest.mark.parametrize("which", ["flat", "terrain"])
def test_the_plot_is_a_png_with_one_legend_entry_per_member(fleet, terrain_fleet, tmp_path, which):
    from antroute.viz.map import plot_fleet

    result = fleet if which == "flat" else terrain_fleet
    out = tmp_path / "fleet.png"
    fig = plot_fleet(result, out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    for m in result.members:
        assert sum(label.startswith(f"{m.name}: ") for label in labels) == 1, labels
    c = result.closest
    a, b = c["members"]
    assert f"least separation: {a} and {b}, {c['distance_km']:.2f} km at {c['time_s']:.1f} s" in (
        labels
    )
    if which == "terrain":  # the map and a profile per member
        assert len([ax for ax in fig.axes if ax.get_xlabel().startswith("distance flown")]) == 3


def test_plan_exports_a_fleet_into_a_folder_and_refuses_a_file_in_its_way(fleet_file, tmp_path):
    plans, plot = tmp_path / "p", tmp_path / "f.png"
    done = antroute("plan", fleet_file, "--planner", "prioritised", "--quiet",
                    "--export", f"qgc-plan:{plans}", "--plot", plot)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in plans.iterdir()) == sorted(f"{f}.plan" for f in FILES.values())
    assert plot.read_bytes()[:4] == b"\x89PNG"
    (tmp_path / "taken").write_text("mine\n")
    done = antroute("plan", fleet_file, "--planner", "prioritised", "--quiet",
                    "--export", f"wpl:{tmp_path / 'taken'}")  # fmt: skip
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1
    assert "a fleet's wpl export is a folder of a file per member" in done.stderr
