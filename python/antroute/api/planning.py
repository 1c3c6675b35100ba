"""The Python API: a thin layer over the Rust core. Defaults and validation live in the core."""

from __future__ import annotations

import json
import operator
import os
import secrets
from collections.abc import Callable
from typing import Any

import numpy as np

from antroute import _core
from antroute._core import Scenario
from antroute.api import ompl_planners

ProgressCallback = Callable[[int, int, "float | None"], Any]
LiveCallback = Callable[["LiveUpdate"], "bool | None"]

#: The planners :func:`plan` accepts.
PLANNERS: list[str] = list(_core.PLANNERS)
#: OMPL's planners, offered as baselines through OMPL's Python wheel (``antroute[ompl]``); each
#: says why it cannot run where the wheel is missing
#: (:func:`antroute.api.ompl_planners.unavailable`).
OMPL_PLANNERS: list[str] = list(ompl_planners.PLANNERS)
#: Every planner's (name, summary, seeded, guarantee): the core's registry, then OMPL's.
PLANNER_INFO: list[tuple[str, str, bool, str]] = list(_core.PLANNER_INFO) + [
    (name, ompl_planners.SUMMARIES[name], True, "clear_of_threats") for name in OMPL_PLANNERS
]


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
    definition = json.loads(scenario.to_json())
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


#: Result fields that only some results have: ``None`` when absent, never ``AttributeError``.
OPTIONAL_FIELDS = (
    "waypoints_latlon",
    "optimal_length_km",
    "optimality_gap",
    "optimal_status",
    "trajectory",
    "trajectory_length_km",
    "bound_length_km",
    # 3D results (a scenario with [terrain]); absent from 2D ones
    "altitudes_m",
    "agl_m",
    "min_agl_m",
    "mean_agl_m",
    "masked_crossings",
    "clearance_violations",
    "climb_violations",
    "ceiling_violations",
)


class PlanResult:
    """A planned route and its metrics.

    Every key of the JSON result (see the README) is an attribute: ``status``, ``feasible``,
    ``length_km``, ``waypoints``, ``per_iteration`` and so on; the optional ones
    (:data:`OPTIONAL_FIELDS`, e.g. ``trajectory`` or ``optimal_length_km``) are ``None`` when the
    result does not have them. ``pheromone`` is the final pheromone map as a ``(rows, columns)``
    float64 array, row 0 at the bottom of the map, or ``None``. Results pickle and deep-copy, so
    they travel through process pools.

    Examples
    --------
    >>> r = plan("paper-threat-free", seed=1, ants=10, iterations=10)
    >>> r.trajectory is None, r.waypoints_array.shape[1]
    (True, 2)
    """

    def __init__(self, data: dict[str, Any], pheromone: np.ndarray | None, scenario: Scenario):
        self._data = data
        self.pheromone = pheromone
        self.source_scenario = scenario

    def __getattr__(self, name: str) -> Any:
        data = self.__dict__.get("_data")
        if data is None:  # during unpickling, before __setstate__
            raise AttributeError(name)
        if name in data:
            return data[name]
        if name in OPTIONAL_FIELDS:
            return None
        raise AttributeError(f"PlanResult has no attribute {name!r}")

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self._data) | set(OPTIONAL_FIELDS))

    def __getstate__(self) -> dict[str, Any]:
        return {
            "data": self._data,
            "pheromone": self.pheromone,
            "scenario": self.source_scenario,
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        self._data = state["data"]
        self.pheromone = state["pheromone"]
        self.source_scenario = state["scenario"]

    @property
    def unreachable(self) -> bool:
        """True only when the plan proved that no route to the target exists on the lattice: the
        engine's reachability proof (``termination == "unreachable"``), the exact search run to
        its end without a route (``optimal``, or the certificate's ``optimal_status``). A planner
        that stopped at its limits (steps, iterations, time) proved nothing."""
        d = self._data
        if d.get("status") == "found":
            return False
        if d.get("termination") == "unreachable" or d.get("optimal_status") == "no_path":
            return True
        stopped = d.get("termination") in ("time_limit", "interrupted")
        return d.get("planner") == "optimal" and not stopped

    @property
    def waypoints_array(self) -> np.ndarray:
        """The waypoints in cell units as an ``(n, 2)`` float64 array (``(0, 2)`` for no route)."""
        return np.asarray(self._data["waypoints"], dtype=np.float64).reshape(-1, 2)

    @property
    def waypoints_km_array(self) -> np.ndarray:
        """The waypoints in km from cell (0, 0) as an ``(n, 2)`` float64 array."""
        return np.asarray(self._data["waypoints_km"], dtype=np.float64).reshape(-1, 2)

    @property
    def headings_array(self) -> np.ndarray:
        """The heading of every segment, degrees, as an ``(n - 1,)`` float64 array."""
        return np.asarray(self._data["headings_deg"], dtype=np.float64)

    @property
    def per_iteration_array(self) -> np.ndarray:
        """The per-iteration table as a numpy structured array, one record per iteration
        (missing lengths are NaN)."""
        fields = [
            ("iteration", np.int64),
            ("steps", np.int64),
            ("arrived", np.int64),
            ("best_length_cells", np.float64),
            ("mean_length_cells", np.float64),
            ("best_so_far_cells", np.float64),
        ]
        rows = self._data.get("per_iteration") or []
        out = np.empty(len(rows), dtype=fields)
        for name, _ in fields:
            out[name] = [np.nan if row[name] is None else row[name] for row in rows]
        return out

    def per_iteration_frame(self) -> Any:
        """The per-iteration table as a pandas ``DataFrame`` (needs pandas installed)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError(
                "per_iteration_frame() needs pandas (pip install pandas); "
                "per_iteration_array gives the same table as a numpy array"
            ) from None
        return pd.DataFrame(self.per_iteration_array)

    def to_dict(self) -> dict[str, Any]:
        """The result as the JSON object ``antroute plan --json`` writes."""
        return dict(self._data)

    def to_json(self, indent: int | None = 2) -> str:
        """The result as JSON text."""
        return json.dumps(self._data, indent=indent)

    def __repr__(self) -> str:
        length = self._data.get("length_km")
        shown = "none" if length is None else f"{length:.2f} km"
        return (
            f"PlanResult(scenario={self._data['scenario']!r}, planner={self._data['planner']!r}, "
            f"status={self._data['status']!r}, feasible={self._data['feasible']}, length={shown})"
        )


#: The figures of one iteration as a live observer sees them (the rows of ``per_iteration``).
ITERATION_FIELDS = (
    "iteration",
    "steps",
    "arrived",
    "best_length_cells",
    "mean_length_cells",
    "best_so_far_cells",
)


class LiveUpdate:
    """What a live observer of :func:`plan` is shown (at most every ``live_every_s``).

    Attributes
    ----------
    iterations : list of dict
        The figures of every iteration since the last update (keys :data:`ITERATION_FIELDS`),
        so that no iteration is missed; empty while the world is being set up.
    route : list of [x, y] or None
        The best route of the last of them, cells (the colony's shortest ant route).
    best_route : list of [x, y] or None
        The shortest of those routes seen so far.
    pheromone : numpy.ndarray or None
        The pheromone map now, ``(rows, columns)``, when ``live_pheromone=True`` (the colony).
    """

    __slots__ = ("best_route", "iterations", "pheromone", "route")

    def __init__(self, rows, route, best_route, pheromone, shape):
        self.iterations = [dict(zip(ITERATION_FIELDS, row, strict=True)) for row in rows]
        self.route = None if route is None else [list(p) for p in route]
        self.best_route = None if best_route is None else [list(p) for p in best_route]
        self.pheromone = (
            None if pheromone is None else np.frombuffer(pheromone, dtype=np.float64).reshape(shape)
        )


def _jsonable(value: Any) -> Any:
    if hasattr(value, "item"):  # numpy scalars
        return value.item()
    raise TypeError(f"parameter value {value!r} is not a number, string or boolean")


def plan(
    scenario: str | os.PathLike[str] | Scenario,
    planner: str = "aco",
    *,
    seed: int | None = None,
    progress: ProgressCallback | None = None,
    certify: bool = False,
    trajectory: bool = False,
    live: LiveCallback | None = None,
    live_every_s: float = 0.05,
    live_pheromone: bool = False,
    **parameters: Any,
) -> PlanResult:
    """Plan a threat-avoiding route.

    Parameters
    ----------
    scenario : str, path or Scenario
        A scenario, a path to a scenario TOML file, or a preset name.
    planner : str, default "aco"
        One of :data:`PLANNERS`: ``"aco"`` (the ant colony), ``"optimal"`` (the exact lattice
        optimum), ``"astar"``, ``"theta-star"``, ``"hybrid-astar"``, ``"rrt"``, ``"rrt-star"``.
    seed : int or None
        Seed of the random streams; ``None`` draws one (recorded in ``result.seed``). The same
        scenario, parameters and seed give the identical route.
    progress : callable, optional
        Called as ``progress(iteration, total, best_length_cells)`` about every 50 ms.
    certify : bool, default False
        Also solve ``optimal`` and add ``optimal_length_km`` and ``optimality_gap``
        (length / optimum - 1) to the result.
    live : callable, optional
        A live viewer: called as ``live(update)`` with a :class:`LiveUpdate` at most every
        ``live_every_s`` seconds and after the last iteration. Returning ``False`` stops the
        planner in the engine: the result then says ``termination == "interrupted"`` and holds
        the best route found until then. It never changes the route a seed gives.
    live_every_s : float, default 0.05
        The least time between two live updates, seconds (0 to 3600).
    live_pheromone : bool, default False
        Also show the live viewer the pheromone map (the colony only).
    trajectory : bool, default False
        Also add the flyable ``trajectory`` (straight segments and arcs of at least R_min),
        ``trajectory_length_km`` and the continuous lower bound ``bound_length_km``.
    **parameters
        Planner parameters, e.g. ``ants=50, iterations=200, alpha=2, beta=0.5, gamma=5, rho=0.2,
        heuristic="improved"``. Unknown names raise ``ParameterError``.

    Returns
    -------
    PlanResult

    Raises
    ------
    ScenarioError, ParameterError, LimitError
        On bad input; each names the field and what is allowed.

    Examples
    --------
    >>> r = plan("paper-threat-free", seed=1, ants=20, iterations=50)
    >>> r.status, r.feasible
    ('found', True)
    """
    scenario = load_scenario(scenario)
    if seed is None:
        seed = secrets.randbits(63)
    given = seed
    try:
        seed = None if isinstance(seed, bool) else operator.index(seed)  # int or numpy integer
    except TypeError:
        seed = None
    if seed is None or not 0 <= seed < 2**64:
        raise _core.ParameterError(
            f"parameter `seed`: must be an integer in [0, 2^64), got {given!r}"
        )
    if planner in ompl_planners.PLANNERS:
        if trajectory:
            raise _core.ParameterError(
                f"parameter `trajectory`: {planner}'s path is a Dubins path of R_min, flyable "
                "as it is; a trajectory does not apply"
            )
        data = ompl_planners.plan(scenario, planner, seed, parameters, certify)
        return _result(data, None, scenario)
    watch = None
    if live is not None:
        columns, rows = json.loads(scenario.to_json())["map"]["cells"]
        shape = (rows, columns)

        def watch(rows, route, best_route, tau):
            return live(LiveUpdate(rows, route, best_route, tau, shape))

    text, pheromone, shape = _core.plan(
        scenario,
        planner,
        json.dumps(parameters, default=_jsonable),
        seed,
        progress,
        certify,
        trajectory,
        watch,
        live_every_s,
        live_pheromone,
    )
    tau = None if pheromone is None else np.frombuffer(pheromone, dtype=np.float64).reshape(shape)
    return _result(json.loads(text), tau, scenario)


def _result(data: dict[str, Any], tau: np.ndarray | None, scenario: Scenario) -> PlanResult:
    """A result dict as a PlanResult, with the waypoints' latitudes and longitudes where the
    scenario is geo-referenced."""
    if data["scenario_definition"]["map"].get("geo_origin") is not None:
        from antroute.api.geo import GeoFrame

        frame = GeoFrame(data["scenario_definition"])
        data["waypoints_latlon"] = [list(frame.to_latlon(x, y)) for x, y in data["waypoints"]]
    return PlanResult(data, tau, scenario)


def generate_scenario(
    size: int = 32,
    threats: tuple[int, int] = (4, 8),
    seed: int = 0,
    terrain: bool = False,
    raster: str | None = None,
    raster_file: str = "raster.map",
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

    Examples
    --------
    >>> s = generate_scenario(32, (4, 8), seed=3)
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

    if raster is not None:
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
    return _core.generate(size, lo, hi, seed, terrain)


def resolve_parameters(planner: str = "aco", **parameters: Any) -> dict[str, Any]:
    """Return the planner's parameters with the core's defaults filled in, after validation.

    Examples
    --------
    >>> resolve_parameters(ants=10)["iterations"]
    200
    """
    if planner in ompl_planners.PLANNERS:
        return ompl_planners.resolve_parameters(planner, parameters)
    return json.loads(_core.resolve_parameters(planner, json.dumps(parameters, default=_jsonable)))
