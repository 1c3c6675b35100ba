"""The scenario: loading it from a file or a preset (with its DEM, obstacle rasters and GIS
layers read onto its grid), from the text of a file, the presets, and random scenarios.
Defaults and validation live in the core."""

from __future__ import annotations

import json
import os
from typing import Any

import numpy as np

from antroute import _core
from antroute._core import Scenario


def load_scenario(path_or_preset: str | os.PathLike[str] | Scenario) -> Scenario:
    """Load a scenario from a TOML file or a built-in preset.

    Parameters
    ----------
    path_or_preset : str, path or Scenario
        A path to a scenario TOML file (cells, or degrees with ``*_latlon`` keys and
        ``radius_km``), a GeoJSON file (``.geojson``), or the name of a preset (see
        :func:`list_presets`). A ``Scenario`` is returned unchanged.

    Returns
    -------
    Scenario
        The validated scenario. With ``[terrain] dem``, the elevation file is read onto the
        map's grid (:mod:`antroute.api.dem`; a relative path is relative to the scenario file) and
        its heights are attached (``Scenario.terrain_heights()``); each ``[[obstacles]]``
        raster is read onto it (:mod:`antroute.api.obstacles`) and its blocked cells attached
        (``Scenario.obstacle_cells()``).

    Raises
    ------
    ScenarioError
        If the file is malformed; the message names the file, the key and what is allowed.

    Examples
    --------
    >>> s = load_scenario("paper-four-threats")
    >>> round(s.r_min_km, 2)
    6.8
    """
    if isinstance(path_or_preset, Scenario):
        return path_or_preset
    path = os.fspath(path_or_preset)
    if not isinstance(path, str):
        raise _core.ScenarioError(f"{path!r}: a scenario is a path or a preset name")
    if not os.path.exists(path):
        # a preset (the Jacksboro one reads matplotlib's sample DEM), or the core's message
        return _with_maps(Scenario.load(path), path)
    return _with_maps(_load_file(path), path)


def _with_maps(scenario: Scenario, path: str) -> Scenario:
    """The scenario with its DEM heights and obstacle rasters read onto its grid."""
    from antroute.api import obstacles

    return obstacles.load_layers(_with_dem(scenario, path), path)


def _with_dem(scenario: Scenario, path: str) -> Scenario:
    """The scenario with the heights of its ``terrain.dem`` read onto its grid and attached
    (unchanged without one); errors are ScenarioErrors naming the file and the key."""
    definition = scenario.to_dict()
    terrain = definition.get("terrain") or {}
    if terrain.get("dem") is None:
        return scenario
    from antroute.api import dem

    origin = terrain.get("dem_origin")
    heights = dem.load(
        dem.resolve(terrain["dem"], path),
        dem.Grid.of(definition),
        source=path,
        dem_origin=tuple(origin) if origin is not None else None,
        dem_cell_km=terrain.get("dem_cell_km"),
        fill_nodata=bool(terrain.get("fill_nodata", False)),
    )
    return scenario.with_terrain_heights(heights)


def _load_file(path: str) -> Scenario:
    """The scenario of a TOML or GeoJSON file, as the core validates it."""
    text = _read(path)
    return scenario_from_text(
        text, path, "geojson" if path.endswith((".geojson", ".json")) else "toml"
    )


#: What :func:`scenario_from_text` reads.
TEXT_FORMATS = ("toml", "geojson", "json")


def scenario_from_text(text: str, source: str = "<string>", fmt: str = "toml") -> Scenario:
    """A scenario from the text of a file, read as the loader reads that file.

    Parameters
    ----------
    text : str
        The scenario: TOML (cells, or degrees with ``*_latlon`` keys), a GeoJSON
        FeatureCollection, or the JSON object of the TOML's keys (``Scenario.to_json``).
    source : str
        What messages name as the file.
    fmt : {"toml", "geojson", "json"}
        How to read ``text``.

    Raises
    ------
    ScenarioError
        Naming ``source``, the key and what is allowed.

    Examples
    --------
    >>> s = scenario_from_text(preset_toml("paper-four-threats"), "four.toml")
    >>> scenario_from_text(s.to_json(), "four.json", "json").r_min_km == s.r_min_km
    True
    """
    if fmt not in TEXT_FORMATS:
        raise _core.ParameterError(f"{source}: format: must be one of {', '.join(TEXT_FORMATS)}, "
                                   f"got {fmt!r}")  # fmt: skip
    if fmt == "geojson":
        from antroute.api.geo import scenario_from_geojson

        return scenario_from_geojson(text, source)
    from antroute.api.geo import GEO_KEYS

    in_degrees = any(key in text for key in GEO_KEYS)
    if not in_degrees and "file" not in text:
        if fmt == "json":
            return Scenario.from_json(text, source)
        return Scenario.from_toml(text, source)
    from antroute.api.geo import project_scenario, scenario_from_projected

    if fmt == "json":
        try:
            data = json.loads(text)
        except json.JSONDecodeError:
            return Scenario.from_json(text, source)  # the core reports the error with its line
        if not isinstance(data, dict):
            return Scenario.from_json(text, source)
    else:
        import tomllib

        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError:
            return Scenario.from_toml(text, source)  # the core reports the error with its line
    from antroute.api import layers

    if not in_degrees and not layers.has_layers(data):
        read = Scenario.from_json if fmt == "json" else Scenario.from_toml
        return read(text, source)
    notes: list[str] = []
    given: dict[str, str] = {}
    if layers.has_layers(data):
        data = layers.expand(data, source, notes, given)
    if in_degrees:
        data = project_scenario(data, source, notes, given)
    return scenario_from_projected(data, source, notes, given)


def _read(path: str) -> str:
    """The text of a scenario file, read by the core (regular files of at most 64 MiB)."""
    return _core.read_scenario_text(path)


def list_presets() -> list[tuple[str, str]]:
    """Return ``(name, description)`` of every built-in scenario.

    Examples
    --------
    >>> "paper-four-threats" in dict(list_presets())
    True
    """
    return _core.presets_list()


def preset_toml(name: str) -> str:
    """Return the TOML text of a preset, ready to copy and edit.

    Examples
    --------
    >>> preset_toml("paper-four-threats").splitlines()[0]
    'name = "paper-four-threats"'
    """
    return _core.preset_toml(name)


def generate_scenario(
    size: int = 32,
    threats: tuple[int, int] = (4, 8),
    seed: int = 0,
    terrain: bool = False,
    raster: str | None = None,
    raster_file: str = "raster.map",
    members: int = 0,
) -> Scenario:
    """Generate a random scenario with a feasible route.

    Radars are scattered over a ``size`` x ``size`` map of 3 km cells; start and target lie in
    opposite corners, outside every radar area, with a feasible lattice route between them.
    With ``terrain``, the map has 1 km cells under 3 to 8 peaks of eq. 9, the UAV flies low as
    on the terrain presets, the radars' antennas stand 10 to 30 m above the ground, and the
    feasible route is one of the 3D lattice (``size`` at most 256).

    With ``raster`` (``"rooms"``, ``"maze"`` or ``"blocks"``), a random obstacle map instead,
    without radars: rooms joined by doors, a perfect maze of corridors one cell wide, or random
    rectangles over 20 % of the map; its one ``[[obstacles]]`` layer names ``raster_file`` and
    carries the cells (``antroute.api.obstacles.movingai_text`` writes them as that file), the UAV
    has 8 headings and no turn limit, and start and target near the south-west and north-east
    corners are connected.

    With ``members`` (1 to 64), a fleet of that many UAVs: members ``uav-1``, ``uav-2``, ...
    start near the scenario's start and end near its target, no two within two cells of each
    other, each with a route of its own proven by the exact search; ``[fleet] separation_km`` is
    one cell.

    Examples
    --------
    >>> s = generate_scenario(32, (4, 8), seed=3)
    >>> from antroute.api import plan
    >>> plan(s, "optimal").feasible
    True
    >>> plan(generate_scenario(33, seed=1, raster="maze"), "astar").feasible
    True
    """

    def whole(name: str, value: Any, lo: int, hi: int) -> int:
        ok = isinstance(value, int | np.integer) and not isinstance(value, bool)
        if not ok or not lo <= value <= hi:
            raise _core.ParameterError(
                f"parameter `{name}`: must be a whole number from {lo:,} to {hi:,}, got {value!r}"
            )
        return int(value)

    members = whole("members", members, 0, 64)
    if raster is not None:
        if members:
            raise _core.ParameterError("parameter `members`: a raster map plans one UAV")
        if terrain:
            raise _core.ParameterError("parameter `raster`: a raster map has no terrain")
        if not isinstance(raster, str) or raster not in _core.RASTER_KINDS:
            raise _core.ParameterError(
                f"parameter `raster`: must be one of {', '.join(_core.RASTER_KINDS)}, "
                f"got {raster!r}"
            )
        size, seed = whole("size", size, 8, 4096), whole("seed", seed, 0, 2**64 - 1)
        return _core.generate_raster(size, raster, seed, os.fspath(raster_file))
    if not isinstance(threats, tuple | list) or len(threats) != 2:
        raise _core.ParameterError(
            f"parameter `threats`: must be (MIN, MAX) radars, got {threats!r}"
        )
    size = whole("size", size, 8, 4096)
    lo = whole("threats", threats[0], 0, 100_000)
    hi = whole("threats", threats[1], 0, 100_000)
    seed = whole("seed", seed, 0, 2**64 - 1)
    if not isinstance(terrain, bool):
        raise _core.ParameterError(f"parameter `terrain`: must be true or false, got {terrain!r}")
    return _core.generate(size, lo, hi, seed, terrain, members)
