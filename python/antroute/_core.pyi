"""Type stubs of the Rust extension module."""

from collections.abc import Callable, Sequence
from typing import Any

PLANNERS: list[str]
"""Every planner's name, in the order of the core's registry."""
PLANNER_INFO: list[tuple[str, str, bool, str]]
FLEET_PLANNERS: list[str]
FLEET_PLANNER_INFO: list[tuple[str, str]]
"""Every planner as (name, summary, seeded, guarantee of its defaults), in `PLANNERS`' order;
guarantee is ``"feasible"``, ``"clear_of_threats"`` or ``"nothing"``."""
HEURISTICS: list[str]
"""Every visibility heuristic the colony accepts (`heuristic`)."""
VARIANTS: list[str]
"""Every colony variant (`variant`)."""
PHEROMONES: list[str]
PHEROMONE_STRATEGIES: list[str]
"""Every pheromone placement (`pheromone`)."""
RADAR_MODES: list[str]
"""Every radar mode (`radar`)."""
WALKS: list[str]
"""Every ant walk (`walk`): ``"tabu"`` (never revisit) or ``"wander"`` (the paper's turtles)."""
RASTER_KINDS: list[str]
"""The kinds of random obstacle map `generate_raster` makes: rooms, maze, blocks."""
HEIGHT_RANGE_M: tuple[float, float]
"""The heights a DEM may hold, metres above mean sea level (also `terrain.base_m`'s range)."""
RADAR_HEIGHT_RANGE_M: tuple[float, float]
"""The heights a radar's antenna may have above the ground (``height_m``), metres."""
MAX_DEM_POINTS: int
"""The most grid points of a map with a DEM (2048 x 2048)."""
MAX_MAP_CELLS: int
"""The most cells a map may have (columns x rows)."""
MAX_NO_FLY_ZONES: int
"""The most no-fly zones a scenario may have."""
MAX_RADARS: int
"""The most radars a scenario may have."""
MAX_WALKS: int
"""The most ant walks a colony run may make (ants x iterations)."""
RESULT_FIELDS: list[tuple[str, bool]]
"""Every field of a plan's result as ``(name, optional)``, in the order of its JSON, read off the
core's result; ``optional`` when only some results have it."""
ITERATION_FIELDS: list[tuple[str, bool]]
"""Every field of a per-iteration row (``per_iteration``, a live viewer's rows), in order."""
SCENARIO_KEYS: list[tuple[str, str, str]]
"""Every key of a scenario file as ``(key, allowed, checked_by)``, in the order of the checks
(the core's rules table); ``radar[].center`` is the ``center`` of each ``[[radar]]``."""

class _LocatedError:
    path: str | None
    """The file or preset the problem is in, or None."""
    line: int | None
    """The 1-based line of the problem, when the parser could tell."""
    field: str | None
    """The key path of the problem, e.g. ``radar[2].radius``, or None for the whole input."""

class ScenarioError(_LocatedError, ValueError): ...
class ParameterError(_LocatedError, ValueError): ...
class LimitError(_LocatedError, ValueError): ...
class InternalError(_LocatedError, RuntimeError): ...

class Scenario:
    @staticmethod
    def load(path_or_preset: str) -> Scenario: ...
    @staticmethod
    def from_toml(text: str, source: str = "<string>") -> Scenario: ...
    @staticmethod
    def from_json(text: str, source: str = "<string>") -> Scenario: ...
    def to_toml(self) -> str: ...
    def to_json(self) -> str: ...
    def to_dict(self) -> dict[str, Any]:
        """The scenario as ``json.loads(to_json())`` gives it, with no JSON text in between."""
    @property
    def name(self) -> str: ...
    @property
    def r_min_km(self) -> float: ...
    @property
    def r_min_paper_km(self) -> float: ...
    @property
    def r_min_level_km(self) -> float: ...
    @property
    def turn_model(self) -> str:
        """The turn-radius formula in effect: ``"paper"`` (eq. 3) or ``"level"``."""
    @property
    def warnings(self) -> list[str]: ...
    @property
    def source(self) -> str:
        """What it was read from: a file path, a preset name, ``<string>`` or ``<generated>``."""
    def __reduce__(self) -> tuple[Any, tuple[str, str]]:
        """Pickling and copying: the scenario as JSON with its source, read back by from_json."""
    def flat_twin(self) -> Scenario:
        """The same scenario on flat ground, named ``NAME (flat)``: without ``[terrain]`` and
        the keys that only mean something over it (the ``[uav]`` altitude keys, each radar's
        ``height_m``)."""
    def with_radar(
        self,
        center: Sequence[float],
        radius: float,
        name: str | None = None,
        height_m: float | None = None,
        margin_km: float | None = None,
    ) -> Scenario:
        """A new scenario with a radar added (as the last), validated as the loader does
        (ScenarioError naming ``radar[i]``); it shares this scenario's world, changed in the
        radar's region only, so its first plan skips the set-up. ``height_m`` (the antenna
        above the ground) needs ``[terrain]``; ``margin_km`` is its own safety margin (default
        ``threat.margin_km``)."""
    def without_radar(self, index: int) -> Scenario:
        """A new scenario without radar ``index`` (the others keep their order)."""
    def with_no_fly(
        self,
        polygon: Sequence[Sequence[float]],
        name: str | None = None,
        margin_km: float | None = None,
    ) -> Scenario:
        """A new scenario with a no-fly zone added (as the last), validated as the loader does
        (ScenarioError naming ``no_fly[i]``); it shares this scenario's world. ``margin_km`` is
        its own safety margin (default ``threat.margin_km``)."""
    def without_no_fly(self, index: int) -> Scenario:
        """A new scenario without no-fly zone ``index`` (the others keep their order)."""
    def with_terrain_heights(self, heights: Any) -> Scenario:
        """A new scenario with the heights read from ``terrain.dem`` attached: an array of
        numbers of shape ``(rows, columns)``, metres at the map's grid points, row 0 at the south
        edge (stored as float32). ScenarioError naming ``terrain.heights_m`` when the shape is not
        the map's, a height is not finite or outside :data:`HEIGHT_RANGE_M`, or the scenario has
        no ``terrain.dem``. ``antroute.load_scenario`` does this for a file with ``dem``."""
    def with_obstacle_cells(self, index: int, cells: Any) -> Scenario:
        """A new scenario with the blocked cells read from ``obstacles[index].raster`` attached:
        booleans of shape ``(rows, columns)``, True where the map's grid point is blocked, row 0
        at the south edge. ScenarioError naming ``obstacles[index].cells`` (or the start or
        target it blocks). ``antroute.load_scenario`` does this for every ``[[obstacles]]``."""
    def obstacle_cells(self, index: int | None = None) -> Any:
        """The blocked cells of ``obstacles[index]`` (every layer together by default) as a
        boolean array of shape ``(rows, columns)``, row 0 at the south edge, or None."""
    def terrain_heights(self) -> Any:
        """The attached DEM heights as a float32 array of shape ``(rows, columns)``, row 0 at the
        south edge, or None."""
    def ground_heights(self) -> Any:
        """The full ground (base_m + DEM + eq. 9 peaks) as a float64 array of shape
        ``(rows, columns)``, row 0 at the south edge, or None without [terrain]."""
    def masking_altitudes(self) -> Any:
        """For drawing: each radar's lowest visible altitude (m AMSL, +inf beyond its radius)
        above every grid point, float64 of shape ``(radars, rows, columns)``, or None."""
    def antenna_altitudes_m(self) -> list[float] | None:
        """Each radar's antenna altitude, m AMSL (the ground at its centre plus its
        ``height_m``), or None without [terrain]."""
    @property
    def world_ready(self) -> bool:
        """True once the world is made (by a plan, or derived by an update); plans reuse it."""
    @property
    def member_names(self) -> list[str]:
        """The names of the fleet's members (its ``[[member]]`` tables), in order; empty for one
        UAV."""

def presets_list() -> list[tuple[str, str]]: ...
def preset_toml(name: str) -> str: ...
def generate(
    size: int,
    min_threats: int,
    max_threats: int,
    seed: int,
    terrain: bool = False,
    members: int = 0,
) -> Scenario: ...
def generate_raster(size: int, kind: str, seed: int, raster: str) -> Scenario:
    """A random obstacle map of ``kind`` (one of ``RASTER_KINDS``), its layer naming ``raster``."""

def resolve_parameters(planner: str, parameters_json: str) -> str:
    """The planner's parameters with every default filled in, as JSON. A default that depends on
    the scenario stays null here (the colony's ``max_steps``: 4 x (columns + rows)); a plan's
    result has its value. Non-finite numbers may come bare (``NaN``), as ``json.dumps`` writes
    them, and are refused naming the parameter."""

def plan_fleet(
    scenario: Scenario,
    planner: str,
    parameters_json: str,
    seed: int,
    progress: Callable[[int, int, float | None], Any] | None = None,
    certify: bool = False,
) -> dict[str, Any]: ...
def check_fleet(
    routes: Sequence[tuple[str, Sequence[tuple[float, float, float]], Sequence[float]]],
    separation_km: float,
    arrival_window_s: float | None = None,
) -> dict[str, Any]: ...
def plan(
    scenario: Scenario,
    planner: str,
    parameters_json: str,
    seed: int,
    progress: Callable[[int, int, float | None], Any] | None = None,
    certify: bool = False,
    trajectory: bool = False,
    live: Callable[[list[tuple], Any, Any, bytes | None], Any] | None = None,
    live_every_s: float = 0.05,
    live_pheromone: bool = False,
) -> tuple[dict[str, Any], bytes | None, tuple[int, int]]:
    """Plans a route: the result as a dict (made from the core's struct, as ``json.loads`` of its
    JSON would give it), the pheromone as float64 bytes or None, and its (rows, columns).
    ``live(iterations, route, best_route, pheromone)`` is called at most every ``live_every_s``
    and after the last iteration; returning False stops the run (termination ``interrupted``)."""

def read_scenario_text(path: str) -> str:
    """The text of a scenario file; refused before reading when it is not a regular file or
    larger than 64 MiB, and when it is not UTF-8 (``LimitError`` / ``ScenarioError``)."""

def check_route(
    scenario: Scenario,
    waypoints: list[tuple[float, float]],
    altitudes_m: list[float] | None = None,
) -> dict[str, Any]: ...
def trajectory_waypoints(
    scenario: Scenario, waypoints: list[tuple[float, float]], max_deviation_cells: float
) -> dict[str, Any]: ...
def pareto(
    scenario: Scenario,
    max_length_km: float | None = None,
    progress: Callable[[int, int, float | None], Any] | None = None,
    planner: str = "optimal",
    parameters_json: str = "{}",
    seed: int = 0,
    exact: bool = True,
    time_limit_s: float | None = None,
) -> dict[str, Any]: ...
def polygon_fault(
    shell: list[tuple[float, float]], holes: list[list[tuple[float, float]]] = ...
) -> str | None: ...

class Flight:
    def __init__(
        self,
        scenario: Scenario,
        planner: str,
        parameters_json: str,
        seed: int,
        replan_iterations: int,
        pheromone_strategy: str,
        sensor_range_km: float | None,
        reaction_s: float,
        certify: bool,
        flight_time_limit_s: float = 600.0,
    ) -> None:
        """A flight; shared between threads, one call runs at a time (the others wait)."""
    def advance(self, km: float) -> None: ...
    def add_event(self, event_json: str) -> int: ...
    def route(self) -> list[tuple[float, float]]: ...
    def position(self) -> tuple[tuple[float, float], float]: ...
    def route_altitudes(self) -> list[float] | None: ...
    def altitude(self) -> float | None: ...
    def flown_km(self) -> float: ...
    def arrived(self) -> bool: ...
    def report(self) -> dict[str, Any]: ...

class FleetFlight:
    def __init__(
        self,
        scenario: Scenario,
        planner: str,
        parameters_json: str,
        seed: int,
        sensor_range_km: float | None,
        reaction_s: float,
        certify: bool,
        flight_time_limit_s: float = 600.0,
    ) -> None:
        """A fleet's flight; shared between threads, one call runs at a time (the others wait)."""
    def advance_to(self, t_s: float) -> None: ...
    def add_event(self, event_json: str) -> int: ...
    def names(self) -> list[str]: ...
    def now_s(self) -> float: ...
    def end_s(self) -> float: ...
    def arrived(self) -> bool: ...
    def report(self) -> dict[str, Any]: ...
