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

ProgressCallback = Callable[[int, int, "float | None"], Any]

#: The planners :func:`plan` accepts.
PLANNERS: list[str] = list(_core.PLANNERS)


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
        The validated scenario.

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
    if path.endswith((".geojson", ".json")) and os.path.exists(path):
        from antroute.geo import scenario_from_geojson

        return scenario_from_geojson(_read(path), path)
    if os.path.exists(path):
        text = _read(path)
        from antroute.geo import GEO_KEYS

        if any(f"{key}" in text for key in GEO_KEYS):
            import tomllib

            from antroute.geo import project_scenario

            try:
                data = tomllib.loads(text)
            except tomllib.TOMLDecodeError:
                return Scenario.load(path)  # the core reports the syntax error with its line
            return Scenario.from_json(json.dumps(project_scenario(data, path)), path)
    return Scenario.load(path)


def _read(path: str) -> str:
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except (OSError, UnicodeDecodeError) as e:
        raise _core.ScenarioError(f"{path}: cannot read the file: {e}") from None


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


class PlanResult:
    """A planned route and its metrics.

    Every key of the JSON result (see the README) is an attribute: ``status``, ``feasible``,
    ``length_km``, ``waypoints``, ``per_iteration`` and so on. ``pheromone`` is the final pheromone
    map as a ``(rows, columns)`` float64 array, row 0 at the bottom of the map, or ``None``.
    """

    def __init__(self, data: dict[str, Any], pheromone: np.ndarray | None, scenario: Scenario):
        self._data = data
        self.pheromone = pheromone
        self.source_scenario = scenario

    def __getattr__(self, name: str) -> Any:
        try:
            return self.__dict__["_data"][name]
        except KeyError:
            raise AttributeError(f"PlanResult has no attribute {name!r}") from None

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self._data))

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
    text, pheromone, shape = _core.plan(
        scenario,
        planner,
        json.dumps(parameters, default=_jsonable),
        seed,
        progress,
        certify,
        trajectory,
    )
    data = json.loads(text)
    if data["scenario_definition"]["map"].get("geo_origin") is not None:
        from antroute.geo import GeoFrame

        frame = GeoFrame(data["scenario_definition"])
        data["waypoints_latlon"] = [list(frame.to_latlon(x, y)) for x, y in data["waypoints"]]
    tau = None if pheromone is None else np.frombuffer(pheromone, dtype=np.float64).reshape(shape)
    return PlanResult(data, tau, scenario)


def generate_scenario(size: int = 32, threats: tuple[int, int] = (4, 8), seed: int = 0) -> Scenario:
    """Generate a random scenario with a feasible route.

    Radars are scattered over a ``size`` x ``size`` map of 3 km cells; start and target lie in
    opposite corners, outside every radar area, with a feasible lattice route between them.

    Examples
    --------
    >>> s = generate_scenario(32, (4, 8), seed=3)
    >>> plan(s, "optimal").feasible
    True
    """
    lo, hi = threats
    return _core.generate(size, lo, hi, seed)


def resolve_parameters(planner: str = "aco", **parameters: Any) -> dict[str, Any]:
    """Return the planner's parameters with the core's defaults filled in, after validation.

    Examples
    --------
    >>> resolve_parameters(ants=10)["iterations"]
    200
    """
    return json.loads(_core.resolve_parameters(planner, json.dumps(parameters, default=_jsonable)))
