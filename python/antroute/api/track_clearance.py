"""How far a flown track (a polyline in metres, as ``antroute fly --dynamics`` records it) keeps
out of each radar area and no-fly zone, and where it went deepest into one it entered.

Against a circle the track is measured exactly: the least distance of each straight leg from the
centre. Against a polygon too, to a stated tolerance: the clearance is the least leg-to-edge
distance, and the depth of an entry is the largest distance to the boundary of a point of a leg
inside the polygon, found per leg by branch and bound (the distance to each edge is convex along a
leg, so on a piece of a leg it is at most the larger of its ends': the least such bound over the
edges bounds the depth there); the reported point is a real point of the track, and no point of
the track lies deeper by more than :data:`DEPTH_TOLERANCE_M`. Over terrain a radar's area is its
3D one, read at the track's points (:func:`masked_clearances`).
"""

from __future__ import annotations

import itertools
import math
from typing import Any, NamedTuple

import numpy as np

#: No point of a track lies deeper inside a zone than the reported entry by more than this, m.
DEPTH_TOLERANCE_M = 1e-6
#: Leg-edge pairs measured at once (bounds the memory of a long track against a large zone).
_PAIRS_PER_BLOCK = 1 << 20


class Clearance(NamedTuple):
    """The track's least margin outside one radar area or zone, m (negative: it entered that
    deep), the point where the margin is least (metres east and north of cell (0, 0)) and the
    track's time there in guidance cycles (point index, fractional); ``at_m`` and ``at_cycle``
    are ``None`` when the threat did not count on any leg of the track."""

    margin_m: float
    at_m: tuple[float, float] | None = None
    at_cycle: float | None = None


_NOWHERE = Clearance(math.inf)


def _nearest_on_segments(a: np.ndarray, b: np.ndarray, c: np.ndarray):
    """For each segment a[i]..b[i]: the parameter (0..1) of its nearest point to ``c`` and the
    distance."""
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", c - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300),
                0.0, 1.0)  # fmt: skip
    return t, np.hypot(*(a + t[:, None] * d - c).T)


def radar_clearance(track: np.ndarray, center: np.ndarray, radius: float, first: int,
                    last: int) -> Clearance:  # fmt: skip
    """The track's points ``first..last`` (a polyline) against the circle: the least distance of
    its legs from the centre, less the radius (exact); its place is the nearest point."""
    seg = track[first : last + 1]
    if len(seg) < 2:
        return _NOWHERE
    t, dist = _nearest_on_segments(seg[:-1], seg[1:], center)
    k = int(np.argmin(dist))
    at = seg[k] + t[k] * (seg[k + 1] - seg[k])
    return Clearance(float(dist[k] - radius), (float(at[0]), float(at[1])), first + k + float(t[k]))


def inside(poly: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Even-odd rule: which of ``pts`` lie inside the polygon ``poly`` (closed implicitly)."""
    inside = np.zeros(len(pts), dtype=bool)
    x, y = pts[:, 0], pts[:, 1]
    for (x1, y1), (x2, y2) in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        crosses = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        inside ^= crosses & (x < xc)
    return inside


def point_edge_distances(pts: np.ndarray, ea: np.ndarray, eb: np.ndarray) -> np.ndarray:
    """(points, edges): the distance of each point to each edge ea[j]..eb[j]."""
    d = eb - ea
    rel = pts[:, None, :] - ea[None, :, :]
    t = np.clip(np.einsum("pej,ej->pe", rel, d) / np.maximum(np.einsum("ej,ej->e", d, d), 1e-300),
                0.0, 1.0)  # fmt: skip
    return np.hypot(*(rel - t[..., None] * d[None, :, :]).transpose(2, 0, 1))


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _legs_cross_edges(a, b, ea, eb) -> np.ndarray:
    """(legs, edges): whether leg a[i]..b[i] and edge ea[j]..eb[j] share a point."""
    p, r = a[:, None, :], (b - a)[:, None, :]
    q, s = ea[None, :, :], (eb - ea)[None, :, :]
    o1, o2 = _cross(r, q - p), _cross(r, q + s - p)
    o3, o4 = _cross(s, p - q), _cross(s, p + r - q)
    proper = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    # collinear pieces meet only where their boxes overlap
    collinear = (o1 == 0) & (o2 == 0)
    plo, phi = np.minimum(p, p + r), np.maximum(p, p + r)
    qlo, qhi = np.minimum(q, q + s), np.maximum(q, q + s)
    boxes = np.all((plo <= qhi) & (qlo <= phi), axis=-1)
    return np.where(collinear, boxes, proper)


def _leg_edge_distance(a, b, ea, eb) -> np.ndarray:
    """(legs, edges): the least distance between leg i and edge j (0 where they meet)."""
    d = np.minimum(
        np.minimum(point_edge_distances(a, ea, eb), point_edge_distances(b, ea, eb)),
        np.minimum(point_edge_distances(ea, a, b), point_edge_distances(eb, a, b)).T,
    )
    return np.where(_legs_cross_edges(a, b, ea, eb), 0.0, d)


def _crossings(a, b, ea, eb) -> np.ndarray:
    """The parameters (0..1, sorted) at which the leg a..b crosses an edge ea[j]..eb[j]."""
    r, s = b - a, eb - ea
    den = _cross(np.broadcast_to(r, s.shape), s)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = _cross(ea - a, s) / den
        u = _cross(ea - a, np.broadcast_to(r, s.shape)) / den
    hit = (den != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    return np.sort(t[hit])


def _deepest_on_leg(a, b, poly, ea, eb, best: float):
    """The deepest point inside ``poly`` of the leg a..b, if deeper than ``best``: (depth, t) or
    None. The leg is cut where it crosses the boundary into pieces wholly inside or outside; on
    each inside piece, branch and bound on the distance to the boundary."""
    cuts = np.concatenate([[0.0], _crossings(a, b, ea, eb), [1.0]])
    found = None
    for t0, t1 in itertools.pairwise(cuts):
        if t1 - t0 <= 1e-15 or not inside(poly, (a + 0.5 * (t0 + t1) * (b - a))[None, :])[0]:
            continue
        ends = point_edge_distances(np.array([a + t0 * (b - a), a + t1 * (b - a)]), ea, eb)
        pending = [(t0, t1, ends[0], ends[1])]
        for t, d in ((t0, ends[0]), (t1, ends[1])):
            if float(d.min()) > best:
                best, found = float(d.min()), (float(d.min()), float(t))
        while pending:
            lo, hi, d0, d1 = pending.pop()
            # each edge's distance is convex along the leg: at most its larger end's on [lo, hi]
            if float(np.min(np.maximum(d0, d1))) <= best + DEPTH_TOLERANCE_M or hi - lo < 1e-12:
                continue
            tm = 0.5 * (lo + hi)
            dm = point_edge_distances((a + tm * (b - a))[None, :], ea, eb)[0]
            if float(dm.min()) > best:
                best, found = float(dm.min()), (float(dm.min()), tm)
            pending.extend([(lo, tm, d0, dm), (tm, hi, dm, d1)])
    return found


def zone_clearance(track: np.ndarray, poly: np.ndarray, first: int) -> Clearance:
    """The track's points from ``first`` (a polyline) against the polygon: outside, the least
    leg-to-edge distance (exact); entered, minus the depth of the deepest point inside (the
    largest distance to the boundary, to :data:`DEPTH_TOLERANCE_M`) and that point."""
    pts = track[first:]
    if len(pts) == 0:
        return _NOWHERE
    ea, eb = poly, np.roll(poly, -1, axis=0)
    if len(pts) == 1:
        d = float(point_edge_distances(pts, ea, eb).min())
        within = bool(inside(poly, pts)[0])
        return Clearance(-d if within else d, (float(pts[0, 0]), float(pts[0, 1])), float(first))
    a, b = pts[:-1], pts[1:]
    within = inside(poly, pts)
    block = max(1, _PAIRS_PER_BLOCK // len(ea))
    least, where = math.inf, None
    candidates = []  # legs with a point inside or on the boundary
    for lo in range(0, len(a), block):
        dist = _leg_edge_distance(a[lo : lo + block], b[lo : lo + block], ea, eb)
        k = np.unravel_index(int(np.argmin(dist)), dist.shape)
        if dist[k] < least:
            least, where = float(dist[k]), lo + int(k[0])
        n = len(dist)
        touch = (dist.min(axis=1) == 0) | within[lo : lo + n] | within[lo + 1 : lo + n + 1]
        candidates.extend((lo + np.flatnonzero(touch)).tolist())
    deepest = None
    if candidates:
        legs = np.array(candidates)
        # the distances of the candidate legs' ends to every edge; the legs whose bound is
        # largest first: most others are then cut off at once
        bound = np.min(np.maximum(point_edge_distances(a[legs], ea, eb),
                                  point_edge_distances(b[legs], ea, eb)), axis=1)  # fmt: skip
        best = 0.0
        for j in np.argsort(-bound):
            if bound[j] <= best + DEPTH_TOLERANCE_M:
                break  # no leg left can hold a deeper point
            i = int(legs[j])
            found = _deepest_on_leg(a[i], b[i], poly, ea, eb, best)
            if found is not None:
                best, deepest = found[0], (found[0], i, found[1])
    if deepest is not None:
        depth, i, t = deepest
        at = a[i] + t * (b[i] - a[i])
        return Clearance(-depth, (float(at[0]), float(at[1])), float(first + i + t))
    # outside (or touching): the point of the nearest leg nearest to the boundary
    where = int(where)
    t = _nearest_on_leg(a[where], b[where], ea, eb)
    at = a[where] + t * (b[where] - a[where])
    return Clearance(least, (float(at[0]), float(at[1])), first + where + t)


def _nearest_on_leg(a, b, ea, eb) -> float:
    """The parameter on the leg a..b of its point nearest to the edges ea..eb (outside them):
    one of the leg's ends, or the foot of the nearest vertex."""
    ends = point_edge_distances(np.array([a, b]), ea, eb).min(axis=1)
    t, d = _nearest_on_segments(np.broadcast_to(a, ea.shape), np.broadcast_to(b, ea.shape), ea)
    k = int(np.argmin(d))
    return min((float(ends[0]), 0.0), (float(ends[1]), 1.0), (float(d[k]), float(t[k])))[1]


def clearances(
    track_xy: np.ndarray,
    radars: list[tuple[np.ndarray, float, int, int]],
    zones: list[tuple[np.ndarray, int]],
) -> list[Clearance]:
    """The flown track (metres, a polyline) against each radar area and each no-fly zone, in
    that order. A radar is (centre, radius, first and last track index it counts on: a pop-up
    counts once it is known, a removed radar until it is switched off), a zone (polygon, first
    track index)."""
    out = [radar_clearance(track_xy, np.asarray(c, float), float(r), first, last)
           for c, r, first, last in radars]  # fmt: skip
    out += [zone_clearance(track_xy, np.asarray(poly, float), first) for poly, first in zones]
    return out


def masked_clearances(
    scenario: Any,
    cell_m: float,
    track_xy: np.ndarray,
    track_alt: np.ndarray,
    spans: list[tuple[int, int]],
) -> list[Clearance]:
    """Over terrain, the least margin of the flown track (metres, a polyline with its
    altitudes, m AMSL) outside each radar area of ``scenario`` in 3D: the slant distance from
    the antenna less the radius, over the track points (from and to the track indices of
    ``spans``) that the radar sees; negative: the track entered the part of the area the radar
    sees, that deep. Sight is read off each radar's masking-altitude surface
    (``Scenario.masking_altitudes``, bilinear between grid points): a measure at the flown
    track's points (0.1 s apart), not the checker's exact rays. Points beyond the radius count
    as seen: they are outside the area whatever the terrain."""
    from antroute.api.dem import bilinear

    definition = scenario.to_dict()
    ox, oy = definition["map"]["origin"]
    masks = scenario.masking_altitudes()
    antennas = scenario.antenna_altitudes_m()
    out = []
    for i, (r, (first, last)) in enumerate(zip(definition["radar"], spans, strict=True)):
        pts, alt = track_xy[first : last + 1], track_alt[first : last + 1]
        if len(pts) == 0:
            out.append(_NOWHERE)
            continue
        radius = r["radius"] * cell_m
        horizontal = np.hypot(*(pts - np.asarray(r["center"], float) * cell_m).T)
        lowest = bilinear(masks[i], pts[:, 0] / cell_m - ox, pts[:, 1] / cell_m - oy)
        seen = np.flatnonzero((alt >= lowest) | (horizontal > radius))
        if len(seen) == 0:
            out.append(_NOWHERE)
            continue
        slant = np.hypot(horizontal[seen], alt[seen] - antennas[i])
        k = int(seen[np.argmin(slant)])
        out.append(Clearance(float(slant.min() - radius), (float(pts[k, 0]), float(pts[k, 1])),
                             float(first + k)))  # fmt: skip
    return out
