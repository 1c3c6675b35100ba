//! The continuation of least exposure over terrain, the 3D counterpart of `exposure`: when no
//! feasible 3D route is left from the commit state (or the world cannot take that state as its
//! start), the route of the 3D lattice from (cell, heading, altitude) that flies the least inside
//! radar areas where the radars see it, and the shortest among those.
//!
//! It is the 3D lattice (`Space3d`) of the world without its radars, so that the turn limit, the
//! map, the no-fly zones, the clearance above the ground, the climb limit and the ceiling stay
//! hard, and each move costs its 3D length times `1 + INSIDE_WEIGHT x` the share of its samples
//! (the problem's samples, `cost::sample_intervals`) inside a known radar's area where that radar
//! sees it, by the planner's exact sight (`space3d::sight`, with its margin). With no such sample
//! on it, the route is the 3D optimum of the world with its radars; the flight still measures
//! what it chose with the independent checker, which decides whether the event was avoidable.

use crate::geom::Point;
use crate::search::Searched;
use crate::space::{StateSpace, cheapest_route};
use crate::space3d::cost;
use crate::space3d::lattice3d::RADIUS_SLACK_CELLS;
use crate::space3d::sight::{SIGHT_MARGIN_M, lowest_visible_m};
use crate::space3d::{Setup3d, Space3d};
use crate::terrain::Terrain;
use std::time::Instant;

/// What a move's length inside radar areas costs beyond its length, per unit of it: far more
/// than any detour on a map of the supported sizes, so that the search first flies the least
/// inside, then the shortest.
const INSIDE_WEIGHT: f64 = 1e6;

/// A known radar as the search costs it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Seen {
    pub(super) center: Point,
    /// Antenna altitude, m AMSL.
    pub(super) z: f64,
    /// Radius kept out of (its margin included), cells.
    pub(super) area: f64,
}

/// The 3D lattice with radar sight costed instead of forbidden.
pub(super) struct ExposureSpace3d<'a> {
    inner: &'a Space3d<'a>,
    terrain: &'a Terrain,
    radars: &'a [Seen],
    near: Near,
    m_per_cell: f64,
    start: (Point, f64),
}

/// Half the longest move the buckets of `Near` cover, cells (the lattice's longest move, two
/// cells along and one across, is 2.24 long); a longer one tests every radar.
const HALF_MOVE: f64 = 2.0;

/// The radars that may see a move, by the grid point nearest its midpoint: radar k is in the
/// bucket of every grid point within its reach (area and slack) + `HALF_MOVE` + 0.75 (the
/// farthest a midpoint is from its nearest grid point, rounded up), so that a move no longer than
/// `2 HALF_MOVE` has every radar that may reach a point of it in its bucket. With 1000 pop-ups of
/// radius 1 on a 48 x 48 map, a move tests a few radars, not all 1000.
struct Near {
    x0: i64,
    y0: i64,
    w: usize,
    h: usize,
    buckets: Vec<Vec<u32>>,
}

/// Most grid points `Near` keeps buckets for (beyond, every move tests every radar).
const MAX_NEAR_POINTS: usize = 1 << 22;

impl Near {
    fn new(radars: &[Seen]) -> Option<Near> {
        let reach = |r: &Seen| r.area + RADIUS_SLACK_CELLS + HALF_MOVE + 0.75;
        let lo_x = radars
            .iter()
            .map(|r| r.center.x - reach(r))
            .fold(f64::INFINITY, f64::min);
        let hi_x = radars
            .iter()
            .map(|r| r.center.x + reach(r))
            .fold(f64::NEG_INFINITY, f64::max);
        let lo_y = radars
            .iter()
            .map(|r| r.center.y - reach(r))
            .fold(f64::INFINITY, f64::min);
        let hi_y = radars
            .iter()
            .map(|r| r.center.y + reach(r))
            .fold(f64::NEG_INFINITY, f64::max);
        if !(lo_x.is_finite() && hi_x.is_finite() && lo_y.is_finite() && hi_y.is_finite()) {
            return None;
        }
        let (x0, y0) = (lo_x.floor() as i64, lo_y.floor() as i64);
        let w = (hi_x.ceil() as i64 - x0 + 1) as usize;
        let h = (hi_y.ceil() as i64 - y0 + 1) as usize;
        if w.saturating_mul(h) > MAX_NEAR_POINTS {
            return None;
        }
        let mut buckets = vec![Vec::new(); w * h];
        for (k, r) in radars.iter().enumerate() {
            let d = reach(r);
            let (xa, xb) = (
                (r.center.x - d).floor() as i64,
                (r.center.x + d).ceil() as i64,
            );
            let (ya, yb) = (
                (r.center.y - d).floor() as i64,
                (r.center.y + d).ceil() as i64,
            );
            for y in ya..=yb {
                for x in xa..=xb {
                    if Point::new(x as f64, y as f64).dist2(r.center) <= d * d {
                        buckets[(y - y0) as usize * w + (x - x0) as usize].push(k as u32);
                    }
                }
            }
        }
        Some(Near {
            x0,
            y0,
            w,
            h,
            buckets,
        })
    }

    /// The radars that may reach a point of the move from `a` to `b`: None when it is too long
    /// for the buckets (every radar may).
    fn of(&self, a: Point, b: Point) -> Option<&[u32]> {
        if a.dist(b) > 2.0 * HALF_MOVE {
            return None;
        }
        let x = ((a.x + b.x) / 2.0).round() as i64 - self.x0;
        let y = ((a.y + b.y) / 2.0).round() as i64 - self.y0;
        if x < 0 || y < 0 || x as usize >= self.w || y as usize >= self.h {
            return Some(&[]);
        }
        Some(&self.buckets[y as usize * self.w + x as usize])
    }
}

impl<'a> ExposureSpace3d<'a> {
    /// `inner` is the 3D lattice of the world without radars, from the commit state; `setup`
    /// its set-up (its ground).
    pub(super) fn new(inner: &'a Space3d<'a>, setup: &'a Setup3d, radars: &'a [Seen]) -> Self {
        ExposureSpace3d {
            inner,
            terrain: &setup.terrain,
            radars,
            near: Near::new(radars).unwrap_or(Near {
                x0: 0,
                y0: 0,
                w: 0,
                h: 0,
                buckets: Vec::new(),
            }),
            m_per_cell: inner.cell_km() * 1000.0,
            start: (inner.start_waypoint(), inner.start_altitude_m()),
        }
    }

    /// The share of the move's samples from `a` (altitude `za`) to `b` (`zb`) that a radar
    /// sees inside its area.
    fn inside_share(&self, a: Point, za: f64, b: Point, zb: f64) -> f64 {
        let n = cost::sample_intervals(a.dist(b));
        let mut buf = Vec::new();
        let every: Vec<u32>;
        let near = match (self.near.buckets.is_empty(), self.near.of(a, b)) {
            (false, Some(near)) => near,
            _ => {
                every = (0..self.radars.len() as u32).collect();
                &every
            }
        };
        if near.is_empty() {
            return 0.0;
        }
        let inside = (0..=n)
            .filter(|&i| {
                let f = i as f64 / n as f64;
                let p = Point::new(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y));
                let z = za + f * (zb - za);
                near.iter().map(|&k| &self.radars[k as usize]).any(|r| {
                    let dz = (z - r.z) / self.m_per_cell;
                    let reach = (r.area + RADIUS_SLACK_CELLS).powi(2);
                    p.dist2(r.center) + dz * dz < reach
                        && z >= lowest_visible_m(self.terrain, r.center, r.z, p, &mut buf)
                            - SIGHT_MARGIN_M
                })
            })
            .count();
        inside as f64 / (n + 1) as f64
    }

    fn costed(&self, from: (Point, f64), out: &mut [(usize, f64)]) {
        for entry in out {
            let to = (
                StateSpace::waypoint(self.inner, entry.0),
                self.inner.altitude_m(entry.0),
            );
            let share = self.inside_share(from.0, from.1, to.0, to.1);
            entry.1 *= 1.0 + INSIDE_WEIGHT * share;
        }
    }

    /// The cheapest route's waypoints and altitudes, the commit state first; None when the
    /// target cannot be reached even through radar areas, or at `deadline` (the flight's time
    /// limit).
    pub(super) fn route(&self, deadline: Instant) -> Option<(Vec<Point>, Vec<f64>)> {
        let mut count = 0u32;
        let go_on = || {
            count = count.wrapping_add(1);
            !count.is_multiple_of(64) || Instant::now() < deadline
        };
        match cheapest_route(self, go_on) {
            Searched::Found(states, _) => Some(self.inner.route(&states)),
            Searched::NoPath | Searched::Stopped => None,
        }
    }
}

impl StateSpace for ExposureSpace3d<'_> {
    fn state_count(&self) -> usize {
        self.inner.state_count()
    }

    fn start_states(&self, out: &mut Vec<(usize, f64)>) {
        let first = out.len();
        self.inner.start_states(out);
        self.costed(self.start, &mut out[first..]);
    }

    fn successors(&self, state: usize, out: &mut Vec<(usize, f64)>) {
        let first = out.len();
        self.inner.successors(state, out);
        let from = (
            StateSpace::waypoint(self.inner, state),
            self.inner.altitude_m(state),
        );
        self.costed(from, &mut out[first..]);
    }

    // every move costs at least what the lattice without radars charges for it
    fn lower_bound(&self, state: usize) -> f64 {
        self.inner.lower_bound(state)
    }

    fn start_lower_bound(&self) -> f64 {
        self.inner.start_lower_bound()
    }

    fn is_goal(&self, state: usize) -> bool {
        self.inner.is_goal(state)
    }

    fn start_waypoint(&self) -> Point {
        self.inner.start_waypoint()
    }

    fn waypoint(&self, state: usize) -> Point {
        StateSpace::waypoint(self.inner, state)
    }
}
