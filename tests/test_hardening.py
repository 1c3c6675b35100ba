"""Broken and hostile input (issue 14): every case ends in one line naming the file and the
field, exit 2, never a traceback."""

import json
import os
import subprocess
import sys

import pytest


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)], capture_output=True, text=True
    )


def feature_collection(**changes):
    fc = {
        "type": "FeatureCollection",
        "antroute": {"name": "g", "map": {"cell_km": 3.0, "geo_origin": [47.0, 8.0]}},
        "features": [
            {
                "type": "Feature",
                "geometry": {"type": "Point", "coordinates": [8.0, 47.0]},
                "properties": {"role": "start"},
            },
            {
                "type": "Feature",
                "geometry": {"type": "Point", "coordinates": [8.4, 47.3]},
                "properties": {"role": "target"},
            },
            {
                "type": "Feature",
                "geometry": {"type": "Point", "coordinates": [8.2, 47.15]},
                "properties": {"radius_km": 5.0},
            },
        ],
    }
    for path, value in changes.items():
        where = fc
        keys = path.split("__")
        for k in keys[:-1]:
            where = where[int(k)] if k.isdigit() else where[k]
        last = keys[-1]
        where[int(last) if last.isdigit() else last] = value
    return fc


def test_a_good_geojson_scenario_plans(tmp_path):
    path = tmp_path / "ok.geojson"
    path.write_text(json.dumps(feature_collection()))
    out = run("plan", path, "--iterations", 5)
    assert out.returncode == 0, out.stderr


@pytest.mark.parametrize(
    ("changes", "field", "allowed"),
    [
        ({"antroute__map__cell_km": 0}, "antroute.map.cell_km", "a positive finite number of km"),
        ({"antroute__map__cell_km": "3"}, "antroute.map.cell_km", "a positive finite number"),
        ({"antroute": [1, 2]}, "antroute", "must be a table of keys, got list"),
        ({"antroute__map": "big"}, "antroute.map", "must be a table of keys, got str"),
        ({"features__1": None}, "features[1]", "must be a table of keys, got NoneType"),
        ({"features__1__geometry": [1]}, "features[1].geometry", "must be a table of keys"),
        ({"features__2__properties": "x"}, "features[2].properties", "must be a table of keys"),
        ({"features__2__properties__radius_km": 1e999}, "features[2].properties.radius_km",
         "got inf"),
        ({"features__0__geometry__coordinates": 5}, "features[0].geometry.coordinates", "a Point"),
        ({"features": {"a": 1}}, "features", "must be a list, got dict"),
    ],
)  # fmt: skip
def test_broken_geojson_gets_one_line(tmp_path, changes, field, allowed):
    path = tmp_path / "bad.geojson"
    path.write_text(json.dumps(feature_collection(**changes)))
    out = run("plan", path)
    assert out.returncode == 2, out.stderr
    assert "Traceback" not in out.stderr
    line = out.stderr.strip()
    assert "\n" not in line
    assert line.startswith(f"antroute: error: {path}: {field}: "), line
    assert allowed in line


def test_deeply_nested_geojson_is_refused(tmp_path):
    path = tmp_path / "deep.geojson"
    path.write_text('{"type": "FeatureCollection", "x": ' + "[" * 100_000 + "]" * 100_000 + "}")
    out = run("plan", path)
    assert out.returncode == 2
    assert out.stderr.strip() == (
        f"antroute: error: {path}: nested deeper than 64 levels: not a scenario"
    )


def test_sweep_into_a_corrupt_database(tmp_path):
    db = tmp_path / "corrupt.sqlite"
    db.write_bytes(b"this is not a database" * 100)
    out = run("sweep", "paper-two-adjusted", "--seeds", 1, "--out", db)
    assert out.returncode == 2
    assert out.stderr.startswith(f"antroute: error: {db}: not a sweep database")
    assert "Traceback" not in out.stderr


def test_sweep_into_an_unwritable_path(tmp_path):
    out = run("sweep", "paper-two-adjusted", "--seeds", 1, "--out", tmp_path / "no" / "s.db")
    assert out.returncode == 2
    assert out.stderr == (
        f"antroute: error: {tmp_path / 'no' / 's.db'}: the sweep database cannot be made: its "
        "folder does not exist; or give another --out\n"
    )


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="needs /proc")
def test_reproduce_into_proc():
    out = run("reproduce", "--quick", "--out", "/proc/x")
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert out.stderr.startswith("antroute: error: /proc/x")
