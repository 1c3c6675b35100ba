"""The result's schema comes from the core: ``_core.RESULT_FIELDS`` and ``_core.ITERATION_FIELDS``
are read off its result structs, the Python result's attributes and the results page follow them,
and a scenario's definition crosses the binding as a dict (``Scenario.to_dict``) equal to its
JSON parsed."""

from __future__ import annotations

import json
import pickle
import re
from pathlib import Path

import numpy as np
import pytest

import antroute
from antroute import _core, api

PAGE = Path(__file__).resolve().parent.parent / "docs" / "guide" / "results.md"


def _page_rows() -> dict[str, str]:
    """Each field the results page's table names in its first column, with its row's meaning."""
    rows = {}
    for line in PAGE.read_text().splitlines():
        cells = line.split(" | ")
        if not line.startswith("| `") or len(cells) < 2:
            continue
        for name in re.findall(r"`([a-z_]+)`", cells[0]):
            rows[name] = cells[1]
    return rows


def test_the_results_page_documents_exactly_the_core_result_fields():
    assert set(_page_rows()) == set(api.RESULT_FIELDS)


def test_the_results_page_names_every_per_iteration_field():
    named = re.findall(r"`([a-z_]+)`", _page_rows()["per_iteration"])
    assert named == list(api.ITERATION_FIELDS)


def test_a_bare_results_keys_are_the_core_fields_every_result_has():
    r = antroute.plan("paper-two-adjusted", seed=1, iterations=5)
    always = [name for name, optional in _core.RESULT_FIELDS if not optional]
    assert list(r.to_dict()) == always
    assert set(api.OPTIONAL_FIELDS) == {"waypoints_latlon"} | {
        name for name, optional in _core.RESULT_FIELDS if optional
    }


def test_a_certified_trajectory_result_has_its_optional_fields_in_the_core_order():
    r = antroute.plan("paper-two-adjusted", seed=1, iterations=5, certify=True, trajectory=True)
    order = [name for name, _ in _core.RESULT_FIELDS]
    keys = list(r.to_dict())
    assert {"optimal_length_km", "trajectory", "bound_length_km"} <= set(keys)
    assert keys == sorted(keys, key=order.index)


def test_a_terrain_results_3d_fields_are_core_fields():
    r = antroute.plan("terrain-valley-radar", planner="optimal")
    extra = set(r.to_dict()) - {name for name, optional in _core.RESULT_FIELDS if not optional}
    assert {"altitudes_m", "agl_m", "ceiling_violations"} <= extra <= set(api.OPTIONAL_FIELDS)


def test_per_iteration_rows_and_their_array_have_the_core_iteration_fields():
    r = antroute.plan("paper-two-adjusted", seed=1, iterations=4)
    assert tuple(name for name, _ in _core.ITERATION_FIELDS) == api.ITERATION_FIELDS
    assert all(list(row) == list(api.ITERATION_FIELDS) for row in r.per_iteration)
    table = r.per_iteration_array
    assert table.dtype.names == api.ITERATION_FIELDS
    assert table["steps"].dtype == np.int64 and table["best_so_far_cells"].dtype == np.float64


def test_live_rows_are_the_results_rows():
    shown = []
    r = antroute.plan(
        "paper-two-adjusted",
        seed=1,
        iterations=6,
        live=lambda update: shown.extend(update.iterations),
        live_every_s=0.0,
    )
    assert shown == r.per_iteration
    assert all(list(row) == list(api.ITERATION_FIELDS) for row in shown)


@pytest.mark.parametrize("name", [name for name, _ in _core.presets_list()])
def test_scenario_to_dict_is_its_json_parsed_keys_in_order(name):
    s = api.load_scenario(name)
    d = s.to_dict()
    # the same keys in the same order, the same values and types
    assert json.dumps(d) == json.dumps(json.loads(s.to_json()))
    assert d == json.loads(s.to_json())


def test_scenario_to_dict_of_a_dem_gives_the_heights_json_gives():
    # the DEM's heights are f32: each is the float of the decimal JSON writes for it
    s = api.load_scenario("terrain-jacksboro")
    heights = s.to_dict()["terrain"]["heights_m"]
    assert sum(len(row) for row in heights) > 1000
    assert heights == json.loads(s.to_json())["terrain"]["heights_m"]


def test_scenario_to_dict_gives_a_new_dict_each_call_and_survives_pickling():
    s = api.load_scenario("paper-four-threats")
    d = s.to_dict()
    d["map"]["cell_km"] = -1.0
    assert s.to_dict()["map"]["cell_km"] != -1.0
    again = pickle.loads(pickle.dumps(s))
    assert again.to_dict() == s.to_dict() and again == s
