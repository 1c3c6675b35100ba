//! The continuation of least exposure: when no feasible route is left from the commit state (a
//! pop-up on top of or too close to the UAV), the lattice route from that state that flies the
//! least distance inside radar areas, and the shortest among those. A state space over the
//! world's lattice (turn limit, map and no-fly zones kept), whose moves inside a radar area cost
//! `INSIDE_WEIGHT` times their length there on top of their length.

use crate::geom::Point;
use crate::motion::Lattice;
use crate::search::Searched;
use crate::space::{StateSpace, cheapest_route};
use crate::threat::Radar;
use std::time::Instant;

/// What one cell flown inside a radar area costs beyond its length: far more than any detour on
/// the map, so that the search first leaves the radar areas soonest, then flies the shortest.
const INSIDE_WEIGHT: f64 = 1e4;

/// The length of the segment `a`-`b` inside the circle (`center`, `radius`), cells.
pub fn inside_length(a: Point, b: Point, center: Point, radius: f64) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let (fx, fy) = (a.x - center.x, a.y - center.y);
    let qa = dx * dx + dy * dy;
    if qa == 0.0 {
        return 0.0;
    }
    let qb = 2.0 * (fx * dx + fy * dy);
    let qc = fx * fx + fy * fy - radius * radius;
    let disc = qb * qb - 4.0 * qa * qc;
    if disc <= 0.0 {
        return 0.0;
    }
    let root = disc.sqrt();
    let t0 = ((-qb - root) / (2.0 * qa)).max(0.0);
    let t1 = ((-qb + root) / (2.0 * qa)).min(1.0);
    (t1 - t0).max(0.0) * qa.sqrt()
}

/// The lattice from `(start, heading)` to `target`, every move allowed that keeps to the map,
/// out of the no-fly zones and within the turn limit; radar areas cost (`INSIDE_WEIGHT`).
pub struct ExposureSpace<'a> {
    lattice: &'a Lattice,
    radars: &'a [Radar],
    start: usize,
    /// The direction the UAV flies at the start, as a lattice direction.
    heading: u8,
    target: usize,
    d: usize,
}

impl<'a> ExposureSpace<'a> {
    pub fn new(
        lattice: &'a Lattice,
        radars: &'a [Radar],
        start: usize,
        heading: u8,
        target: usize,
    ) -> Self {
        ExposureSpace {
            lattice,
            radars,
            start,
            heading,
            target,
            d: lattice.dirs.len(),
        }
    }

    fn moves(&self, cell: usize, prev: u8, out: &mut Vec<(usize, f64)>) {
        let l = self.lattice;
        let from = l.point(cell);
        for &k in &l.turns[prev as usize] {
            if l.free[cell] & (1 << k) == 0 {
                continue;
            }
            let next = l.step(cell, k);
            let to = l.point(next);
            let inside: f64 = self
                .radars
                .iter()
                .map(|r| inside_length(from, to, r.center, r.radius))
                .sum();
            out.push((
                next * self.d + k as usize,
                l.dir_len[k as usize] + INSIDE_WEIGHT * inside,
            ));
        }
    }

    /// The cheapest route's cells, the start first; None when the target cannot be reached
    /// even through radar areas.
    pub fn route(&self) -> Option<Vec<usize>> {
        self.route_until(None)
    }

    /// `route`, stopped (None) at `deadline` when one is given (a flight's time limit).
    pub fn route_until(&self, deadline: Option<Instant>) -> Option<Vec<usize>> {
        let mut count = 0u32;
        let go_on = || {
            count = count.wrapping_add(1);
            !count.is_multiple_of(256) || deadline.is_none_or(|d| Instant::now() < d)
        };
        match cheapest_route(self, go_on) {
            Searched::Found(states, _) => Some(
                std::iter::once(self.start)
                    .chain(states.iter().map(|s| s / self.d))
                    .collect(),
            ),
            Searched::NoPath | Searched::Stopped => None,
        }
    }
}

impl StateSpace for ExposureSpace<'_> {
    fn state_count(&self) -> usize {
        self.lattice.cell_count() * self.d
    }

    fn start_states(&self, out: &mut Vec<(usize, f64)>) {
        self.moves(self.start, self.heading, out)
    }

    fn successors(&self, state: usize, out: &mut Vec<(usize, f64)>) {
        self.moves(state / self.d, (state % self.d) as u8, out)
    }

    // a move costs at least its length, which is at least the straight line it covers
    fn lower_bound(&self, state: usize) -> f64 {
        self.lattice
            .point(state / self.d)
            .dist(self.lattice.point(self.target))
    }

    fn start_lower_bound(&self) -> f64 {
        self.lattice
            .point(self.start)
            .dist(self.lattice.point(self.target))
    }

    fn is_goal(&self, state: usize) -> bool {
        state / self.d == self.target
    }

    fn start_waypoint(&self) -> Point {
        self.lattice.point(self.start)
    }

    fn waypoint(&self, state: usize) -> Point {
        self.lattice.point(state / self.d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_length_inside_a_circle_is_its_chord() {
        let c = Point::new(0.0, 0.0);
        let d = inside_length(Point::new(-5.0, 0.0), Point::new(5.0, 0.0), c, 3.0);
        assert!((d - 6.0).abs() < 1e-12);
        // starting inside: from the start to the edge
        let d = inside_length(Point::new(1.0, 0.0), Point::new(5.0, 0.0), c, 3.0);
        assert!((d - 2.0).abs() < 1e-12);
        // a tangent or a miss is 0
        assert_eq!(
            inside_length(Point::new(-5.0, 3.0), Point::new(5.0, 3.0), c, 3.0),
            0.0
        );
        assert_eq!(
            inside_length(Point::new(4.0, 0.0), Point::new(5.0, 0.0), c, 3.0),
            0.0
        );
    }
}
