"""Pictures of a flight (:mod:`antroute.flight`): the still of :func:`plot_flight` and the
animation of :func:`animate`, over the scenario's map, or over terrain its relief with each
radar's area at the flight's median altitude (the 2D model's circle dashed beside it, as
:func:`antroute.viz.terrain.plot_terrain_result` draws a plan). Both say which line is what: the
route planned ahead, the route before a replan and the replanned one, each pop-up, and with
``--dynamics`` the lattice route, the path JSBSim's guidance followed and the track it flew.
matplotlib is imported only when a figure is drawn."""

from __future__ import annotations

import os
import subprocess
from typing import Any

import numpy as np

from antroute.api import load_scenario
from antroute.errors import ParameterError

#: The colours of the lines of a flight: the route flown and planned ahead, the route before a
#: replan, the replanned one, the trajectory JSBSim followed and its track.
PLANNED, BEFORE, REPLANNED = "tab:blue", "0.3", "tab:orange"
FOLLOWED, TRACK = "tab:green", "tab:purple"


def _known_events(report: dict[str, Any]) -> list[dict[str, Any]]:
    """The events the UAV learned of, in the order it did."""
    known = [e for e in report["events"] if e.get("known_at_km") is not None]
    return sorted(known, key=lambda e: e["known_at_km"])


def draw_flight_map(ax: Any, scenario: Any, report: dict[str, Any]) -> list[tuple[Any, list]]:
    """The map under a flight on axes in km: over terrain the relief (with its colour bar),
    each radar's area at the flight's median altitude and its 2D circle dashed; on flat ground
    the radar areas of :func:`antroute.viz.map.draw_map`. Then each pop-up radar or zone the UAV
    learned of, labelled with where it was known. Gives (event, artists) for each pop-up drawn,
    so that an animation shows them from when they were known."""
    from matplotlib.layout_engine import ConstrainedLayoutEngine
    from matplotlib.patches import Circle, Polygon

    from antroute.viz.map import draw_map

    definition = scenario.to_dict()
    km = definition["map"]["cell_km"]
    ground = scenario.ground_heights()
    events = [e for e in _known_events(report) if e["kind"] in ("radar", "no_fly")]
    radar_events = [e for e in events if e["kind"] == "radar"]
    level = world = None
    if ground is None:
        draw_map(ax, definition)
    else:
        from antroute.viz.terrain import draw_radar_areas, draw_terrain

        image = draw_terrain(ax, definition, ground)
        # with degree axes, beyond the latitude axis's labels (a constrained layout, as the
        # animation's, places it there itself)
        constrained = isinstance(ax.figure.get_layout_engine(), ConstrainedLayoutEngine)
        geo = definition["map"].get("geo_origin") is not None
        pad = 0.17 if geo and not constrained else 0.02
        ax.figure.colorbar(image, ax=ax, shrink=0.7, pad=pad, label="terrain (m)")
        # the radars' areas at one altitude: the flight's median (its altitudes vary)
        level = float(np.median(report.get("flown_altitudes_m") or [np.max(ground)]))
        draw_radar_areas(ax, definition, ground, scenario.masking_altitudes(), level,
                         "the flight's median altitude")  # fmt: skip
        # the pop-up radars' areas over the same ground (their antennas at their own heights)
        world = scenario
        try:
            for e in radar_events:
                r = e["event"]["radar"]
                world = world.with_radar(r["center"], r["radius"], height_m=r.get("height_m"))
        except ValueError:
            world = None  # a pop-up the loader refuses (on the target): its circle only
        draw_map(ax, definition, radars=False)
    base = len(definition.get("radar", []))
    drawn = []
    for e in events:
        what = "radar" if e["kind"] == "radar" else "no-fly zone"
        label = f"pop-up {what} (event {e['index']}), known at {e['known_at_km']:.1f} km"
        if e["kind"] == "no_fly":
            polygon = [(x * km, y * km) for x, y in e["event"]["no_fly"]["polygon"]]
            zone = Polygon(
                polygon,
                closed=True,
                facecolor="none",
                edgecolor="magenta",
                hatch="\\\\\\",
                label=label,
            )
            artists = [ax.add_patch(zone)]
        elif world is None:
            r = e["event"]["radar"]
            centre = (r["center"][0] * km, r["center"][1] * km)
            # on flat ground its circle is its area; over terrain only the 2D model's circle
            flat = ground is None
            artists = [ax.add_patch(Circle(
                centre, r["radius"] * km, facecolor="tab:red" if flat else "none",
                edgecolor="darkred", alpha=0.45 if flat else 1.0, linestyle="-" if flat else "--",
                label=label if flat else f"{label} (its 2D circle)"))]  # fmt: skip
        else:
            from antroute.viz.terrain import draw_radar_areas

            every = world.to_dict()
            k = base + radar_events.index(e)
            artists = draw_radar_areas(ax, every, ground, world.masking_altitudes(), level, "",
                                       radars=[k], label=False, colour="magenta")[0]  # fmt: skip
            artists.append(ax.fill([], [], color="magenta", alpha=0.45, label=label)[0])
        drawn.append((e, artists))
    return drawn


def _show(artist: Any, on: bool) -> None:
    """Show or hide an artist, or a contour set (an artist itself from matplotlib 3.8; before,
    a group of collections)."""
    if hasattr(artist, "set_visible"):
        artist.set_visible(on)
    else:
        for part in artist.collections:
            part.set_visible(on)


def _cut(points: np.ndarray, s: float) -> tuple[np.ndarray, np.ndarray]:
    """A polyline (n, 2) cut at the distance ``s`` along it: the part before (ending at the
    cut) and the part after (starting there)."""
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    k = int(np.searchsorted(cum, s, side="right"))
    if k >= len(points):
        return points, points[-1:]
    t = (s - cum[k - 1]) / max(cum[k] - cum[k - 1], 1e-12)
    here = points[k - 1] + t * (points[k] - points[k - 1])
    return np.vstack([points[:k], here]), np.vstack([here, points[k:]])


def plans(report: dict[str, Any], planned: Any = None) -> list[tuple[float, np.ndarray]]:
    """The route the UAV meant to fly, start to target (cells), from each moment of the flight
    on: (from km, route) for the route planned before take-off (``planned``, or the flown route
    up to the first replan's commit point and the route before it), then for each replan the
    flown route to its commit point and the new route. Each shares the flown route up to where
    it takes over, so the distance flown is a distance along it."""
    flown = np.asarray(report["flown_waypoints"], dtype=float).reshape(-1, 2)

    def to_commit(e: dict[str, Any]) -> np.ndarray:
        k = int(np.argmin(np.hypot(*(flown - np.asarray(e["commit_point"], float)).T)))
        return flown[:k]

    replans = [e for e in _known_events(report) if e.get("commit_point") and e["route_after"]]
    if planned is not None:
        first = np.asarray(planned, dtype=float).reshape(-1, 2)
    elif replans and replans[0]["route_before"]:
        first = np.vstack([to_commit(replans[0]), np.asarray(replans[0]["route_before"], float)])
    else:
        first = flown
    out = [(0.0, first)]
    for e in replans:
        route = np.vstack([to_commit(e), np.asarray(e["route_after"], dtype=float)])
        out.append((float(e["known_at_km"]), route))
    return out


def lattice_label(dynamics: dict[str, Any] | None) -> str:
    """The label of the route flown on the lattice: with ``--dynamics`` it is not what the
    aircraft flew, and JSBSim followed it only where ``followed`` says ``waypoints``."""
    if dynamics is None:
        return "route flown"
    if dynamics.get("followed") == "waypoints":
        return "lattice route flown (its waypoints: the path JSBSim followed)"
    return "lattice route flown (waypoints)"


def _track_label(dynamics: dict[str, Any]) -> str:
    clearance = dynamics["min_clearance_m"]
    shown = "" if clearance is None else f", clearance {clearance:+.1f} m"
    return (f"JSBSim {dynamics['aircraft']} track (cross-track max "
            f"{dynamics['max_cross_track_m']:.1f} m{shown})")  # fmt: skip


def _followed(dynamics: dict[str, Any]) -> np.ndarray | None:
    """The flyable trajectory JSBSim's guidance followed (cells), when it followed one (not the
    lattice waypoints, which are drawn already)."""
    if dynamics.get("followed") != "trajectory" or not dynamics.get("followed_path"):
        return None
    return np.asarray(dynamics["followed_path"], dtype=float).reshape(-1, 2)


def _draw_entries(ax: Any, dynamics: dict[str, Any], km: float) -> list[tuple[float, Any]]:
    """A red cross where the track went deepest into each threat it entered; gives (share of
    the flight's time, cross) for each."""
    out = []
    for e in dynamics.get("entries", []):
        (mark,) = ax.plot(e["at"][0] * km, e["at"][1] * km, "X", color="red", markersize=9,
                          markeredgecolor="black", markeredgewidth=0.6, zorder=6,
                          label=f"entered {e['threat']} by {e['depth_m']:.1f} m")  # fmt: skip
        out.append((e["at_s"] / max(dynamics["flown_s"], 1e-9), mark))
    return out


def flight_animation(
    report: dict[str, Any], scenario: Any, frames: int = 60, planned: Any = None
) -> tuple[Any, Any]:
    """The figure of :func:`animate` and the function that draws its frame ``i`` (of
    ``frames``): the map with the legend beside it (on the figure's canvas), and in each frame
    the route flown so far, the route planned ahead of the UAV, each pop-up and the route
    before and after its replan from when the UAV learned of it, and with ``--dynamics`` the
    trajectory JSBSim followed and its track as far as the aircraft got."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from antroute.viz.common import map_extent

    scenario = load_scenario(scenario)
    definition = scenario.to_dict()
    km = definition["map"]["cell_km"]
    # constrained layout fits the degree axes, the colour bar and the legend in the canvas; the
    # canvas is as wide as the map (of equal aspect), its axes and the legend need
    (x0, x1, y0, y1), _, _ = map_extent(definition)
    width = 5.4 * (x1 - x0) / (y1 - y0) + 3.4
    width += 0.9 * (definition["map"].get("geo_origin") is not None)
    width += 1.1 * (definition.get("terrain") is not None)
    fig, ax = plt.subplots(figsize=(min(max(width, 7.0), 16.0), 6.4), layout="constrained")
    pops = draw_flight_map(ax, scenario, report)
    flown = np.asarray(report["flown_waypoints"], dtype=float).reshape(-1, 2) * km
    total = float(np.sum(np.hypot(*np.diff(flown, axis=0).T)))
    meant = [(at, route * km) for at, route in plans(report, planned)]
    dynamics = report.get("dynamics")
    (ahead,) = ax.plot([], [], ":", color=PLANNED, lw=2.0, zorder=3, label="route planned ahead")
    routes = []
    for n, (e, _) in enumerate(pops):
        if not e.get("route_after"):
            continue
        before = np.asarray(e["route_before"], dtype=float).reshape(-1, 2) * km
        after = np.asarray(e["route_after"], dtype=float).reshape(-1, 2) * km
        first = n == 0
        (old,) = ax.plot(before[:, 0], before[:, 1], "--", color=BEFORE, lw=1.2, zorder=3,
                         label="route before the replan" if first else None)  # fmt: skip
        (new,) = ax.plot(after[:, 0], after[:, 1], color=REPLANNED, lw=1.5, zorder=3,
                         label="replanned route" if first else None)  # fmt: skip
        routes.append((e["known_at_km"], old, new))
    (trail,) = ax.plot([], [], color=PLANNED, lw=2, zorder=4, label=lattice_label(dynamics))
    (uav,) = ax.plot([], [], "o", color=PLANNED, markersize=7, zorder=7, label="UAV")
    followed = jsb = flown_by = along = None
    entries: list[tuple[float, Any]] = []
    if dynamics:
        jsb = np.asarray(dynamics["track"], dtype=float).reshape(-1, 2) * km
        path = _followed(dynamics)
        if path is not None:
            followed = path * km
            # a band under the track, which keeps within metres of it
            (along,) = ax.plot([], [], color=FOLLOWED, lw=3.5, alpha=0.5, zorder=5,
                               label="trajectory JSBSim followed")  # fmt: skip
        (flown_by,) = ax.plot([], [], color=TRACK, lw=1.2, zorder=5.5,
                              label=_track_label(dynamics))  # fmt: skip
        entries = _draw_entries(ax, dynamics, km)
    title = ax.set_title(report.get("scenario", ""))
    legend = fig.legend(loc="outside right upper", fontsize=7, framealpha=0.85)
    # every entry is in the key from the first frame, though its line appears later
    for handle in legend.legend_handles:
        handle.set_visible(True)
    hidden = [a for _, artists in pops for a in artists] + [a for r in routes for a in r[1:]]
    for artist in hidden + [mark for _, mark in entries]:
        _show(artist, False)
    fig.canvas.draw()
    # laid out once: the frames do not move
    fig.set_layout_engine("none")

    def frame(i: int) -> list[Any]:
        s = total * i / max(frames - 1, 1)
        done, _ = _cut(flown, s)
        trail.set_data(done[:, 0], done[:, 1])
        uav.set_data([done[-1, 0]], [done[-1, 1]])
        plan = [route for at, route in meant if at <= s + 1e-9][-1]
        _, rest = _cut(plan, s)
        ahead.set_data(rest[:, 0], rest[:, 1])
        share = s / max(total, 1e-12)
        if followed is not None:
            n = max(1, round(len(followed) * share))
            along.set_data(followed[:n, 0], followed[:n, 1])
        if flown_by is not None:
            n = max(1, round(len(jsb) * share))
            flown_by.set_data(jsb[:n, 0], jsb[:n, 1])
        for at, mark in entries:
            mark.set_visible(share >= at)
        for e, artists in pops:
            for a in artists:
                _show(a, s >= e["known_at_km"])
        for known, old, new in routes:
            old.set_visible(s >= known)
            new.set_visible(s >= known)
        title.set_text(f"{report.get('scenario', '')}: {s:.1f} of {total:.1f} km flown")
        return [trail, uav, ahead, title]

    return fig, frame


def animate(
    report: dict[str, Any],
    scenario: Any,
    path: str | os.PathLike[str],
    frames: int = 60,
    planned: Any = None,
) -> int:
    """Draw the flight of ``report`` over the map of ``scenario`` as an animation
    (:func:`flight_animation`): the UAV flying along the route planned ahead, each pop-up
    appearing when it is known, the route before the replan (dashed) and the replanned one.
    ``planned`` is the route planned before take-off (default: read from the report).
    ``.gif`` is written through Pillow, ``.mp4`` through imageio-ffmpeg's ffmpeg (installed
    with ``pip install imageio-ffmpeg``). Gives the number of frames written."""
    import matplotlib

    matplotlib.use("Agg")
    _check_suffix(path)
    fig, frame = flight_animation(report, scenario, frames, planned)
    return write_animation(fig, frame, frames, path)


def _check_suffix(path: str | os.PathLike[str]) -> None:
    """Refuses an animation file that is neither a .gif nor an .mp4, before anything is drawn."""
    if os.path.splitext(os.fspath(path))[1].lower() not in (".gif", ".mp4"):
        raise ParameterError(f"{os.fspath(path)}: the animation must be a .gif or an .mp4 file")


def write_animation(fig: Any, frame: Any, frames: int, path: str | os.PathLike[str]) -> int:
    """Write the animation of ``frame(i)`` for ``i`` in ``range(frames)`` on ``fig`` to ``path``:
    ``.gif`` through Pillow, ``.mp4`` through imageio-ffmpeg's ffmpeg, whole or not at all.
    Gives the number of frames written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    path = os.fspath(path)
    suffix = os.path.splitext(path)[1].lower()
    if suffix == ".gif":
        writer = PillowWriter(fps=12)
    elif suffix == ".mp4":
        try:
            import imageio_ffmpeg
        except ImportError:
            plt.close(fig)
            raise ParameterError(
                f"{path}: an MP4 needs imageio-ffmpeg (pip install imageio-ffmpeg); or write a .gif"
            ) from None
        matplotlib.rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
        writer = FFMpegWriter(fps=12)
    else:
        plt.close(fig)
        raise ParameterError(f"{path}: the animation must be a .gif or an .mp4 file")
    from antroute.io import atomic

    try:
        # whole or not at all: the writer (Pillow, ffmpeg) writes a temporary file of the same
        # extension, which then replaces `path`
        with atomic.replacing(path) as tmp:
            try:
                FuncAnimation(fig, frame, frames=frames, blit=False).save(tmp, writer=writer)
            except subprocess.CalledProcessError as e:  # ffmpeg failed (a full disk, a limit)
                raise OSError(None, f"ffmpeg could not write the animation ({e})", tmp) from e
    finally:
        plt.close(fig)
    return frames


def fleet_position_km(member: Any, t: float) -> tuple[float, float] | None:
    """Where a fleet member is at time ``t`` (km, east and north), or None when it is not in
    the air (before its departure, after its arrival): along its route at its constant speed."""
    times = np.asarray(member.time_s, dtype=float)
    if len(times) < 2 or not times[0] <= t <= times[-1]:
        return None
    points = np.asarray(member.waypoints, dtype=float) * member.cell_km
    return (float(np.interp(t, times, points[:, 0])), float(np.interp(t, times, points[:, 1])))


def animate_fleet(result: Any, path: str | os.PathLike[str], frames: int = 60) -> int:
    """Draw a fleet's flight in time as an animation: the fleet's map as
    :func:`antroute.viz.map.plot_fleet` draws it, each member a marker of its colour flying its
    route from its departure to its arrival, and the clock. Gives the number of frames written."""
    import matplotlib

    matplotlib.use("Agg")
    from antroute.viz.map import member_style, plot_fleet

    _check_suffix(path)
    fig = plot_fleet(result)
    ax = fig.axes[0]
    # the still's key stands outside the map, where a frame of fixed size would cut it: inside
    key = ax.get_legend() or next((leg for leg in fig.legends), None)
    if key is not None:
        handles, labels = key.legend_handles, [t.get_text() for t in key.get_texts()]
        key.remove()
        ax.legend(handles, labels, loc="lower right", fontsize=6.5, framealpha=0.85)
    fig.tight_layout()
    flown = [m for m in result.members if m.time_s]
    end = max((m.time_s[-1] for m in flown), default=0.0)
    markers = []
    for k, m in enumerate(result.members):
        (dot,) = ax.plot([], [], "o", color=member_style(k)[0], markersize=8, zorder=9,
                         markeredgecolor="black")  # fmt: skip
        markers.append((m, dot))
    clock = ax.text(0.02, 0.02, "", transform=ax.transAxes, fontsize=9,
                    bbox={"boxstyle": "round", "fc": "white", "alpha": 0.8})  # fmt: skip

    def frame(i: int) -> list[Any]:
        t = end * i / max(frames - 1, 1)
        for m, dot in markers:
            at = fleet_position_km(m, t) if m.time_s else None
            dot.set_data([] if at is None else [at[0]], [] if at is None else [at[1]])
        clock.set_text(f"t = {t:.1f} s")
        return [dot for _, dot in markers] + [clock]

    return write_animation(fig, frame, frames, path)


def plot_flight(
    report: dict[str, Any],
    scenario: Any,
    path: str | os.PathLike[str] | None = None,
    planned: Any = None,
):
    """Draw a flight of ``report`` over the map of ``scenario`` (:func:`draw_flight_map`): the
    route ``planned`` before take-off (dashed, when given and not the one flown), the route
    flown, every pop-up the UAV learned of, and with ``--dynamics`` the trajectory JSBSim's
    aircraft followed, the track it flew and a red cross where it went deepest into each radar
    area, zone or ground it entered. Saved to ``path`` when given; gives the figure."""
    from antroute.viz.common import finish_figure, new_figure

    scenario = load_scenario(scenario)
    km = scenario.to_dict()["map"]["cell_km"]
    fig, ax = new_figure(path, (6.4, 6.4))
    draw_flight_map(ax, scenario, report)
    flown = np.array(report["flown_waypoints"], dtype=float).reshape(-1, 2) * km
    if planned is not None:
        before = np.asarray(planned, dtype=float).reshape(-1, 2) * km
        if before.shape != flown.shape or not np.allclose(before, flown):
            ax.plot(before[:, 0], before[:, 1], "--", color=BEFORE, lw=1.2,
                    label="planned before take-off")  # fmt: skip
    dynamics = report.get("dynamics")
    ax.plot(flown[:, 0], flown[:, 1], color=PLANNED, lw=2, label=lattice_label(dynamics))
    if dynamics:
        path_followed = _followed(dynamics)
        if path_followed is not None:
            # a band under the track, which keeps within metres of it
            ax.plot(path_followed[:, 0] * km, path_followed[:, 1] * km, color=FOLLOWED, lw=3.5,
                    alpha=0.5, label="trajectory JSBSim followed")  # fmt: skip
        jsb = np.array(dynamics["track"], dtype=float).reshape(-1, 2) * km
        ax.plot(jsb[:, 0], jsb[:, 1], color=TRACK, lw=1.2, label=_track_label(dynamics))
        # where the track went deepest into each threat it entered (it is not feasible)
        _draw_entries(ax, dynamics, km)
    ax.set_title(report.get("scenario", ""))
    return finish_figure(fig, ax, path)
