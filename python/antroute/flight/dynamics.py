"""Flying a planned route on a real flight-dynamics model: JSBSim (the optional extra
``pip install 'antroute[flight]'``) trims an aircraft on the start heading at the scenario's speed
and altitude, and a pure-pursuit guidance loop steers it along the planned trajectory.

Guidance runs at 10 Hz (one autopilot cycle) over JSBSim's 120 Hz model: the carrot is the point
``look_ahead_m`` along the path beyond the aircraft's nearest point on it. A model with a
heading-hold and altitude-hold autopilot (``ap/heading_hold``, as the c172x has) is commanded
the bank and the altitude through them; on one without (the f16, the T38) our own controllers
fly it. The bank is the pursuit's lateral acceleration 2 v^2 sin(eta) / L (eta: the angle from
the velocity to the carrot) as a level turn's bank, atan(a / g); our loops are PD from bank to
aileron and PI from climb rate to elevator, and a PI loop on the throttle holds the trimmed
airspeed for both kinds.

Positions: the planning grid in km is a local east-north plane; JSBSim's latitude and longitude
come from the azimuthal equidistant projection centred on ``map.geo_origin`` at cell (0, 0)
(the projection of the exports), or on :data:`DEFAULT_GEO_ORIGIN` for a scenario without one.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import sys
from typing import Any

import numpy as np

from antroute.api.track_clearance import Clearance, clearances, masked_clearances
from antroute.errors import ParameterError

#: The default look-ahead of the pure-pursuit guidance, m.
DEFAULT_LOOK_AHEAD_M = 250.0
#: Where a scenario without ``map.geo_origin`` is placed on the earth (latitude, longitude).
DEFAULT_GEO_ORIGIN = (0.0, 0.0)
#: The guidance loop's rate, Hz (one autopilot cycle of 0.1 s).
GUIDANCE_HZ = 10
#: The flown track in the result keeps one point in this many guidance cycles.
TRACK_EVERY = 5
#: A flight is cut off after this many times the planned path's flying time.
TIME_LIMIT_FACTOR = 3.0
#: The aircraft has reached the target when it passes within this many cells of it.
TARGET_TOLERANCE_CELLS = 0.5

_FT = 0.3048
_KMH_TO_KT = 1.0 / 1.852


class DynamicsError(ParameterError):
    """A bad ``--dynamics`` request: JSBSim missing, an unknown aircraft, a speed it cannot
    hold. ``field`` names what to change."""

    def __init__(self, message: str, field: str = "dynamics"):
        super().__init__(message)
        self.field = field


def _jsbsim():
    try:
        import jsbsim
    except ImportError:
        raise DynamicsError(
            "parameter `dynamics`: JSBSim is not installed; install it with "
            "pip install 'antroute[flight]'"
        ) from None
    jsbsim.FGJSBBase().debug_lvl = 0  # no banner, no trim chatter on stdout
    return jsbsim


@contextlib.contextmanager
def _quiet_stdout():
    """JSBSim's trim reports a failure on the C++ standard output whatever its debug level (the
    error raised says it all): that descriptor goes to /dev/null meanwhile."""
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def aircraft_names() -> list[str]:
    """The aircraft JSBSim ships (those with ``aircraft/NAME/NAME.xml``)."""
    jsbsim = _jsbsim()
    root = os.path.join(jsbsim.get_default_root_dir(), "aircraft")
    return sorted(
        name for name in os.listdir(root) if os.path.isfile(os.path.join(root, name, name + ".xml"))
    )


def parse_dynamics(text: str) -> str:
    """The aircraft of a ``--dynamics`` value (``jsbsim:AIRCRAFT``), checked against the aircraft
    JSBSim has.

    >>> parse_dynamics("jsbsim:c172x")
    'c172x'
    """
    kind, sep, aircraft = text.partition(":")
    if kind != "jsbsim" or not sep or not aircraft:
        raise DynamicsError(
            f"parameter `dynamics`: expected jsbsim:AIRCRAFT (e.g. jsbsim:c172x), got {text!r}"
        )
    check_aircraft(aircraft, f"parameter `dynamics` {text}")
    return aircraft


def check_aircraft(aircraft: str, what: str = "aircraft") -> None:
    """Refuse an aircraft JSBSim does not have, listing those it has."""
    names = aircraft_names()
    if aircraft not in names:
        raise DynamicsError(
            f"{what}: JSBSim has no aircraft `{aircraft}`; it has: {', '.join(names)}"
        )


def check_look_ahead(look_ahead_m: Any) -> None:
    """Refuse a look-ahead that is not a positive finite number of metres."""
    if not (isinstance(look_ahead_m, int | float) and math.isfinite(look_ahead_m)
            and look_ahead_m > 0):  # fmt: skip
        raise DynamicsError(
            f"parameter `look_ahead_m`: must be a positive number of metres, got {look_ahead_m}",
            "look_ahead_m",
        )


class _Frame:
    """Cells <-> metres east/north of cell (0, 0) <-> latitude/longitude."""

    def __init__(self, definition: dict[str, Any]):
        from antroute.api.geo import transformers

        m = definition["map"]
        self.cell_m = m["cell_km"] * 1e3
        lat0, lon0 = m.get("geo_origin") or DEFAULT_GEO_ORIGIN
        self._to_geo, self._from_geo = transformers(float(lat0), float(lon0))

    def latlon(self, east_m: float, north_m: float) -> tuple[float, float]:
        lon, lat = self._to_geo.transform(east_m, north_m)
        return lat, lon

    def local(self, lat: float, lon: float) -> tuple[float, float]:
        return self._from_geo.transform(lon, lat)


class _Path:
    """A polyline in metres with its cumulative length and an altitude profile."""

    def __init__(self, xy: np.ndarray, alt_m: np.ndarray):
        keep = np.concatenate([[True], np.hypot(*np.diff(xy, axis=0).T) > 1e-6])
        self.xy, self.alt = xy[keep], alt_m[keep]
        seg = np.diff(self.xy, axis=0)
        self.seg_len = np.hypot(seg[:, 0], seg[:, 1])
        self.cum = np.concatenate([[0.0], np.cumsum(self.seg_len)])
        self.length = float(self.cum[-1])

    def at(self, s: float) -> tuple[np.ndarray, float]:
        """The point and altitude ``s`` metres along the path (clamped to its ends)."""
        s = min(max(s, 0.0), self.length)
        x = np.interp(s, self.cum, self.xy[:, 0])
        y = np.interp(s, self.cum, self.xy[:, 1])
        return np.array([x, y]), float(np.interp(s, self.cum, self.alt))

    def nearest(self, p: np.ndarray, lo: int, hi: int) -> tuple[float, float, int]:
        """(arc length, distance, segment) of the nearest point to ``p`` on segments lo..hi."""
        a, b = self.xy[lo:hi], self.xy[lo + 1 : hi + 1]
        d = b - a
        t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.maximum(self.seg_len[lo:hi] ** 2, 1e-12),
                    0.0, 1.0)  # fmt: skip
        q = a + t[:, None] * d
        dist = np.hypot(*(p - q).T)
        k = int(np.argmin(dist))
        return float(self.cum[lo + k] + t[k] * self.seg_len[lo + k]), float(dist[k]), lo + k


def cross_track_m(path_xy: np.ndarray, track_xy: np.ndarray) -> np.ndarray:
    """The distance of each track point to the nearest point of the polyline ``path_xy``."""
    a, b = path_xy[:-1], path_xy[1:]
    d = b - a
    len2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)
    out = np.empty(len(track_xy))
    for i, p in enumerate(track_xy):
        t = np.clip(np.einsum("ij,ij->i", p - a, d) / len2, 0.0, 1.0)
        out[i] = np.min(np.hypot(*(p - a - t[:, None] * d).T))
    return out


class _Aircraft:
    """One JSBSim aircraft, trimmed, with the controls the guidance loop sets."""

    def __init__(self, aircraft: str, speed_kmh: float, alt_m: float, heading_deg: float,
                 frame: _Frame, start_m: np.ndarray, source: str):  # fmt: skip
        jsbsim = _jsbsim()
        fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
        if not fdm.load_model(aircraft):
            raise DynamicsError(f"parameter `aircraft`: JSBSim could not load `{aircraft}`")
        lat, lon = frame.latlon(*start_m)
        fdm["ic/lat-geod-deg"], fdm["ic/long-gc-deg"] = lat, lon
        fdm["ic/h-sl-ft"] = alt_m / _FT
        fdm["ic/vt-kts"] = speed_kmh * _KMH_TO_KT
        fdm["ic/psi-true-deg"] = heading_deg
        fdm["ic/gamma-deg"] = 0.0
        fdm.run_ic()
        fdm["propulsion/set-running"] = -1
        try:
            with _quiet_stdout():
                fdm["simulation/do_simple_trim"] = 1
        except jsbsim.TrimFailureError:
            raise DynamicsError(
                f"{source}: uav.speed_kmh: the {aircraft} cannot hold {speed_kmh:g} km/h in level "
                f"flight at {alt_m:g} m (JSBSim's trim failed); choose a speed it can fly",
                "uav.speed_kmh",
            ) from None
        self.fdm, self.aircraft = fdm, aircraft
        self.autopilot = fdm.get_property_manager().hasNode("ap/heading_hold")
        self.speed_fps = fdm["velocities/vt-fps"]
        self.throttle0 = fdm["fcs/throttle-cmd-norm"]
        self.elevator0 = fdm["fcs/elevator-cmd-norm"]
        self._speed_i = self._climb_i = 0.0
        if self.autopilot:
            fdm["ap/heading_setpoint"] = heading_deg
            fdm["ap/altitude_setpoint"] = alt_m / _FT
            fdm["ap/heading_hold"] = 1
            fdm["ap/altitude_hold"] = 1

    def steps_per_cycle(self) -> int:
        return max(1, round(1.0 / (self.fdm.get_delta_t() * GUIDANCE_HZ)))

    def command(self, bank_deg: float, max_bank_deg: float, alt_m: float):
        """One guidance cycle's commands: the bank (through the heading hold of an autopilot, or
        our own loop) and the altitude; the throttle holds the trimmed airspeed."""
        f, dt = self.fdm, 1.0 / GUIDANCE_HZ
        speed_err = (self.speed_fps - f["velocities/vt-fps"]) / self.speed_fps
        self._speed_i = float(np.clip(self._speed_i + speed_err * dt, -2.0, 2.0))
        f["fcs/throttle-cmd-norm"] = float(
            np.clip(self.throttle0 + 4.0 * speed_err + 0.5 * self._speed_i, 0.0, 1.0)
        )
        bank_deg = float(np.clip(bank_deg, -max_bank_deg, max_bank_deg))
        if self.autopilot:
            # the c172x's heading hold banks one degree per degree of heading error (up to its
            # 30 deg): the pursuit's bank is sent as a heading that far off the current one
            f["ap/heading_setpoint"] = (f["attitude/psi-deg"] + bank_deg) % 360.0
            f["ap/altitude_setpoint"] = alt_m / _FT
            return
        bank = math.radians(bank_deg)
        phi, p = f["attitude/phi-rad"], f["velocities/p-rad_sec"]
        f["fcs/aileron-cmd-norm"] = float(np.clip(1.5 * (bank - phi) - 0.3 * p, -1.0, 1.0))
        climb_cmd = float(np.clip(0.2 * (alt_m - f["position/h-sl-ft"] * _FT), -10.0, 10.0))
        climb_err = climb_cmd - f["velocities/h-dot-fps"] * _FT
        self._climb_i = float(np.clip(self._climb_i + climb_err * dt, -20.0, 20.0))
        # a banked turn needs more lift: the 1/cos(bank) - 1 feed-forward, then PI on climb rate
        turn = 1.0 / max(math.cos(phi), 0.3) - 1.0
        f["fcs/elevator-cmd-norm"] = float(
            np.clip(self.elevator0 - 0.4 * turn - 0.02 * climb_err - 0.004 * self._climb_i,
                    -1.0, 1.0)
        )  # fmt: skip

    def state(self, frame: _Frame) -> tuple[np.ndarray, float, float, float]:
        """Position (m east/north), altitude (m), heading (deg), bank (deg)."""
        f = self.fdm
        x, y = frame.local(f["position/lat-geod-deg"], f["position/long-gc-deg"])
        return (np.array([x, y]), f["position/h-sl-ft"] * _FT, f["attitude/psi-deg"],
                f["attitude/phi-deg"])  # fmt: skip


def fly(
    scenario: Any,
    waypoints: Any,
    aircraft: str = "c172x",
    *,
    altitudes_m: Any = None,
    look_ahead_m: float = DEFAULT_LOOK_AHEAD_M,
    events: list[dict[str, Any]] | None = None,
    flown_length_km: float | None = None,
    source: str | None = None,
) -> dict[str, Any]:
    """Fly a route of ``scenario`` on JSBSim's ``aircraft`` and measure how well it was flown.

    ``waypoints`` (cells) is flown as it is: pass the trajectory's points to fly the trajectory.
    ``altitudes_m`` gives one altitude per waypoint (terrain scenarios); without it the aircraft
    holds ``map.cruise_alt_m``. ``events`` are a flight's event records (``flight.events``):
    a pop-up radar or zone counts from the moment it was known (its share of
    ``flown_length_km``, the flight's lattice length, taken along the path), a removed radar
    until then.

    Returns the ``flight.dynamics`` object: ``aircraft``, ``guidance``, ``look_ahead_m``,
    ``max_cross_track_m``, ``p95_cross_track_m``, ``min_clearance_m`` (the least distance outside
    every radar area and no-fly zone; negative: entered), ``clearances_m`` (each radar, then
    each zone; see :mod:`antroute.api.track_clearance` for how exactly), ``feasible`` (false
    when the track entered a radar area, a zone or, over terrain, the ground), ``entries`` (one for
    each
    it entered: ``threat``, ``depth_m``, the deepest point ``at`` in cells and ``at_s``, the
    time into the flight), ``max_bank_deg``, ``reached_target``, ``flown_s``, ``track`` (cells,
    subsampled) and ``track_alt_m``; ``max_altitude_error_m`` (from the altitude profile) and,
    over terrain, ``min_agl_m`` (the track's least height above the scenario's terrain; JSBSim's
    own ground stays at sea level, so the aircraft holds altitudes above sea level).
    """
    from antroute.api import Scenario, load_scenario

    check_look_ahead(look_ahead_m)
    check_aircraft(aircraft)
    scenario = load_scenario(scenario)
    definition = scenario.to_dict()
    source = source or definition["name"]
    frame = _Frame(definition)
    cells = np.asarray(waypoints, dtype=float).reshape(-1, 2)
    uav = definition["uav"]
    cruise = float(definition["map"].get("cruise_alt_m", 100.0))
    alts = (np.full(len(cells), cruise) if altitudes_m is None
            else np.asarray(altitudes_m, dtype=float))  # fmt: skip
    path = _Path(cells * frame.cell_m, alts)
    heading0 = math.degrees(math.atan2(*(path.xy[1] - path.xy[0])))  # from north, clockwise
    plane = _Aircraft(aircraft, uav["speed_kmh"], path.alt[0], heading0, frame, path.xy[0],
                      source)  # fmt: skip
    max_bank = _max_bank_deg(uav)
    speed = uav["speed_kmh"] / 3.6
    steps = plane.steps_per_cycle()
    cycles = int(TIME_LIMIT_FACTOR * path.length / speed * GUIDANCE_HZ) + GUIDANCE_HZ
    target_tol = TARGET_TOLERANCE_CELLS * frame.cell_m
    window = max(4, int(np.searchsorted(path.cum, 4 * look_ahead_m)))
    seg, progress = 0, 0.0
    track, track_alt, errors, banks, progress_at, alt_errors = [], [], [], [], [], []
    reached = False
    for _ in range(cycles):
        pos, alt, _psi, phi = plane.state(frame)
        progress, err, seg = path.nearest(pos, seg, min(seg + window, len(path.seg_len)))
        track.append(pos)
        track_alt.append(alt)
        errors.append(err)
        banks.append(abs(phi))
        progress_at.append(progress)
        alt_errors.append(abs(alt - path.at(progress)[1]))
        if np.hypot(*(pos - path.xy[-1])) <= target_tol or progress >= path.length - 1.0:
            reached = bool(np.hypot(*(pos - path.xy[-1])) <= target_tol)
            break
        carrot, carrot_alt = path.at(progress + look_ahead_m)
        to = carrot - pos
        bearing = math.degrees(math.atan2(to[0], to[1]))
        eta = math.radians((bearing - plane.fdm["attitude/psi-deg"] + 180.0) % 360.0 - 180.0)
        # pure pursuit's lateral acceleration to the carrot, 2 v^2 sin(eta) / L, as a bank angle
        lateral = 2.0 * speed * speed * math.sin(eta) / max(np.hypot(*to), 1.0)
        bank = math.degrees(math.atan(lateral / 9.80665))
        plane.command(bank, max_bank, carrot_alt)
        for _ in range(steps):
            plane.fdm.run()
        if plane.fdm["position/h-agl-ft"] <= 0:
            break
    track_xy = np.array(track)
    total = max(path.length, 1e-9)
    last = len(track_xy) - 1
    specs = list(definition.get("radar", []))
    radars = [[np.asarray(r["center"], float) * frame.cell_m, r["radius"] * frame.cell_m, 0, last]
              for r in specs]  # fmt: skip
    zones = [(np.asarray(z["polygon"], float) * frame.cell_m, 0)
             for z in definition.get("no_fly", [])]  # fmt: skip
    radar_names = [f"radar {i}" for i in range(len(radars))]
    zone_names = [f"no-fly zone {i}" for i in range(len(zones))]
    for e in events or []:
        if e.get("known_at_km") is None:
            continue
        share = e["known_at_km"] / flown_length_km if flown_length_km else 0.0
        k = int(np.searchsorted(np.array(progress_at), share * total))
        change = e["event"]
        if change.get("radar") is not None:
            r = change["radar"]
            specs.append(r)
            radars.append([np.asarray(r["center"], float) * frame.cell_m,
                           r["radius"] * frame.cell_m, k, last])  # fmt: skip
            radar_names.append(f"event {e['index']}'s radar")
        elif change.get("no_fly") is not None:
            zones.append((np.asarray(change["no_fly"]["polygon"], float) * frame.cell_m, k))
            zone_names.append(f"event {e['index']}'s no-fly zone")
        elif change.get("remove_radar") is not None:
            radars[change["remove_radar"]][3] = k
    heights = scenario.ground_heights()
    clear = clearances(track_xy, [tuple(r) for r in radars], zones)
    if heights is not None and radars:
        # over terrain a radar's area is where it sees the point within its slant radius: the
        # 2D circle says nothing of a track that terrain hides
        masked = dict(definition, radar=specs)
        clear[: len(radars)] = masked_clearances(
            Scenario.from_json(json.dumps(masked), source), frame.cell_m,
            track_xy, np.array(track_alt), [(r[2], r[3]) for r in radars])  # fmt: skip
    err = np.array(errors)
    min_agl = None
    named = list(zip(radar_names + zone_names, clear, strict=True))
    if heights is not None:
        from antroute.api.dem import bilinear

        ox, oy = definition["map"]["origin"]
        ground = bilinear(np.asarray(heights, float), track_xy[:, 0] / frame.cell_m - ox,
                          track_xy[:, 1] / frame.cell_m - oy)  # fmt: skip
        agl = np.array(track_alt) - ground
        k = int(np.argmin(agl))
        min_agl = round(float(agl[k]), 3)
        named.append(("the ground", Clearance(float(agl[k]), tuple(track_xy[k]), float(k))))
    entries = [entry(name, c, frame.cell_m) for name, c in named if c.margin_m < 0]
    keep = list(range(0, len(track), TRACK_EVERY))
    if keep[-1] != len(track) - 1:
        keep.append(len(track) - 1)
    return {
        "aircraft": aircraft,
        "guidance": "autopilot heading and altitude hold" if plane.autopilot
        else "bank-angle controller",
        "look_ahead_m": float(look_ahead_m),
        "max_cross_track_m": round(float(err.max()), 3),
        "p95_cross_track_m": round(float(np.percentile(err, 95)), 3),
        "min_clearance_m": round(min(c.margin_m for c in clear), 3) if clear else None,
        "clearances_m": [round(c.margin_m, 3) for c in clear],
        "feasible": not entries,
        "entries": entries,
        "max_bank_deg": round(float(max(banks)), 3),
        "max_altitude_error_m": round(float(max(alt_errors)), 3),
        "min_agl_m": min_agl,
        "reached_target": reached,
        "flown_s": round(len(track) / GUIDANCE_HZ, 1),
        "track": [[round(float(track_xy[i, 0]) / frame.cell_m, 5),
                   round(float(track_xy[i, 1]) / frame.cell_m, 5)] for i in keep],
        "track_alt_m": [round(float(track_alt[i]), 2) for i in keep],
    }  # fmt: skip


def entry(threat: str, clearance: Clearance, cell_m: float) -> dict[str, Any]:
    """One record of ``flight.dynamics.entries``: what the track entered, how deep (m), where
    it went deepest (cells) and when (s into the flight)."""
    x, y = clearance.at_m
    return {
        "threat": threat,
        "depth_m": round(-clearance.margin_m, 3),
        "at": [round(x / cell_m, 5), round(y / cell_m, 5)],
        "at_s": round(clearance.at_cycle / GUIDANCE_HZ, 2),
    }


def _max_bank_deg(uav: dict[str, Any]) -> float:
    """The bank the own controller may command: the scenario's ``max_bank_deg``, else the bank
    of a level turn at its load factor (acos(1 / n))."""
    if uav.get("max_bank_deg") is not None:
        return float(uav["max_bank_deg"])
    n = float(uav.get("max_load_factor", 2.0))
    return math.degrees(math.acos(1.0 / n)) if n > 1 else 30.0


def fly_flight(
    scenario: Any,
    report: dict[str, Any],
    aircraft: str,
    *,
    look_ahead_m: float = DEFAULT_LOOK_AHEAD_M,
    source: str | None = None,
) -> dict[str, Any]:
    """Fly a flight's record (:attr:`antroute.Flight.report`) on JSBSim: the flyable trajectory of
    the route flown (the old route up to each commit point, then the replanned one), or its
    waypoints where no clear trajectory can be made, against every threat from when it was known.
    Gives :func:`fly`'s ``flight.dynamics`` object with ``followed`` (``trajectory`` or
    ``waypoints``) and ``followed_path``, the points of that path (cells), which the
    aircraft's guidance steered along."""
    from antroute import api
    from antroute.api import engine, load_scenario

    scenario = load_scenario(scenario)
    definition = scenario.to_dict()
    cell_km = definition["map"]["cell_km"]
    route = [tuple(p) for p in report["flown_waypoints"]]
    followed, points = "waypoints", route
    # over terrain the flown path is 3D: its waypoints at their altitudes (the trajectory's
    # arcs are drawn in the plane and carry no altitude)
    altitudes = report.get("flown_altitudes_m")
    try:
        if altitudes is not None:
            raise ValueError("a 3D flown path is flown by its waypoints")
        # the trajectory keeps to the flown route's way round every threat the flight met: the
        # scenario with each pop-up radar and zone added (a radar switched off is kept)
        every = {k: v for k, v in definition.items() if k != "event"}
        for e in report.get("events", []):
            change = e["event"]
            if change.get("radar") is not None:
                every.setdefault("radar", []).append(change["radar"])
            elif change.get("no_fly") is not None:
                every.setdefault("no_fly", []).append(change["no_fly"])
        world = api.Scenario.from_json(json.dumps(every), definition["name"])
        # the deviation bound only shapes the export's waypoints; the trajectory's own points
        # lie at most 0.1 cell apart on its segments and arcs
        made = engine.trajectory_waypoints(world, route, 10.0 / (cell_km * 1e3))
        # a trajectory that is not clear is no path to fly (as an export would not write it)
        if made["trajectory"]["clear"] and len(made["trajectory"]["points"]) >= 2:
            followed, points = "trajectory", made["trajectory"]["points"]
    except ValueError:
        pass  # a world the events leave invalid (a pop-up over the target): fly the waypoints
    result = fly(
        scenario,
        points,
        aircraft,
        altitudes_m=altitudes,
        look_ahead_m=look_ahead_m,
        events=report.get("events"),
        flown_length_km=report.get("flown_length_km"),
        source=source,
    )
    path = [[round(float(x), 5), round(float(y), 5)] for x, y in points]
    return {"followed": followed, "followed_path": path, **result}
