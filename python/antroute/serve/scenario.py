"""The scenario of a request to ``antroute serve``, read as its file would be, except that the
server reads no file a request names: a key that names one is refused with one message, whatever
the file (so that no answer tells one path on the server's machine from another); the data comes
in the request instead."""

from __future__ import annotations

import json
from typing import Any

from pydantic import BaseModel, Field

from antroute import api
from antroute.api import Scenario
from antroute.errors import ScenarioError

#: What messages name as the file of a scenario sent in a request.
SCENARIO_SOURCE = "<scenario>"

#: What a request is told when its scenario names a file to read, whatever the file: the server
#: opens none (no path on this machine is told apart from another), the data comes in the request.
FILE_REFUSED = (
    "the server reads no file a request names; send the data instead: terrain.heights_m and "
    "obstacles' cells as GET /api/presets/NAME gives them, zones as polygon and radars as center "
    "and radius"
)


class ScenarioBody(BaseModel):
    scenario: str | dict[str, Any] = Field(
        description="the scenario: TOML text, GeoJSON, or the JSON object of the TOML's keys"
    )


def named_file(data: Any) -> str | None:
    """The key of the first entry of a scenario's keys that names a file to read: `terrain.dem`
    without `terrain.heights_m`, an `[[obstacles]]` `raster` without its `cells`, any
    `[[no_fly]]` or `[[radar]]` `file` (a GIS layer); None when there is none."""
    if not isinstance(data, dict):
        return None
    terrain = data.get("terrain")
    if isinstance(terrain, dict) and "dem" in terrain and "heights_m" not in terrain:
        return "terrain.dem"
    for table, key, read in (
        ("obstacles", "raster", "cells"),
        ("no_fly", "file", None),
        ("radar", "file", None),
    ):
        entries = data.get(table)
        for i, entry in enumerate(entries if isinstance(entries, list) else ()):
            if isinstance(entry, dict) and key in entry and (read is None or read not in entry):
                return f"{table}[{i}].{key}"
    return None


def _keys(value: str | dict[str, Any], fmt: str) -> Any:
    """The keys of a request's scenario as written (a GeoJSON's from its `antroute` member);
    None when they do not parse (the core then says why)."""
    import tomllib

    try:
        data = value if isinstance(value, dict) else (
            tomllib.loads(value) if fmt == "toml" else json.loads(value)
        )  # fmt: skip
    except (ValueError, RecursionError):
        return None
    return data.get("antroute") if fmt == "geojson" and isinstance(data, dict) else data


def read_scenario(value: str | dict[str, Any]) -> Scenario:
    """The scenario of a request, read as its file would be, except that no key may name a file
    (ScenarioError on bad input)."""
    if isinstance(value, dict):
        geo = value.get("type") in ("FeatureCollection", "Feature")
        text, fmt = json.dumps(value), "geojson" if geo else "json"
    else:
        text = value
        fmt = "toml"
        if text.lstrip().startswith("{"):
            try:
                kind = json.loads(text).get("type")
            except (json.JSONDecodeError, AttributeError, RecursionError):
                kind = None
            fmt = "geojson" if kind in ("FeatureCollection", "Feature") else "json"
    key = named_file(_keys(value, fmt))
    if key is not None:
        error = ScenarioError(f"{SCENARIO_SOURCE}: {key}: {FILE_REFUSED}")
        error.field = key
        raise error
    return api.scenario_from_text(text, SCENARIO_SOURCE, fmt)
