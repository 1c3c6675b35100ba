//! Helpers shared by the integration tests of flights.

use antroute_core::geom::{self, Point};

/// How many legs of `route` (waypoints in cells) enter the circle of radius `r` round `c`.
pub fn legs_entering(route: &[[f64; 2]], c: Point, r: f64) -> usize {
    route
        .windows(2)
        .filter(|w| {
            geom::segment_enters_circle(
                Point::new(w[0][0], w[0][1]),
                Point::new(w[1][0], w[1][1]),
                c,
                r,
            )
        })
        .count()
}

/// Largest heading change along a path, deg.
pub fn max_turn(path: &[[f64; 2]]) -> f64 {
    let h: Vec<f64> = path
        .windows(2)
        .map(|w| geom::heading_deg(w[1][0] - w[0][0], w[1][1] - w[0][1]))
        .collect();
    h.windows(2)
        .map(|w| geom::turn_deg(w[0], w[1]))
        .fold(0.0, f64::max)
}
