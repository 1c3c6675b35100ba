//! The exact search runs on any state space, not only the (cell, heading) lattice: a toy grid
//! space, written here against the public `StateSpace` trait, gets its known optimum.

use antroute_core::geom::Point;
use antroute_core::planner::search::Searched;
use antroute_core::space::{StateSpace, cheapest_route};

/// A 5 x 5 four-connected grid with a wall at x = 2 for y < 4; the route starts at (0, 0) and
/// ends at (4, 0), so it must go round through (2, 4): 12 moves of cost 1.
struct WalledGrid {
    /// Use the Manhattan distance as the lower bound (else 0, plain Dijkstra).
    bounded: bool,
}

const W: usize = 5;

fn blocked(x: usize, y: usize) -> bool {
    x == 2 && y < 4
}

impl WalledGrid {
    fn neighbours(&self, x: usize, y: usize, out: &mut Vec<(usize, f64)>) {
        let mut push = |nx: usize, ny: usize| {
            if !blocked(nx, ny) {
                out.push((ny * W + nx, 1.0))
            }
        };
        if x + 1 < W {
            push(x + 1, y)
        }
        if x > 0 {
            push(x - 1, y)
        }
        if y + 1 < W {
            push(x, y + 1)
        }
        if y > 0 {
            push(x, y - 1)
        }
    }
}

impl StateSpace for WalledGrid {
    fn state_count(&self) -> usize {
        W * W
    }
    fn start_states(&self, out: &mut Vec<(usize, f64)>) {
        self.neighbours(0, 0, out)
    }
    fn successors(&self, state: usize, out: &mut Vec<(usize, f64)>) {
        self.neighbours(state % W, state / W, out)
    }
    fn lower_bound(&self, state: usize) -> f64 {
        if self.bounded {
            ((4 - state % W) + state / W) as f64
        } else {
            0.0
        }
    }
    fn start_lower_bound(&self) -> f64 {
        if self.bounded { 4.0 } else { 0.0 }
    }
    fn is_goal(&self, state: usize) -> bool {
        state == 4
    }
    fn start_waypoint(&self) -> Point {
        Point::new(0.0, 0.0)
    }
    fn waypoint(&self, state: usize) -> Point {
        Point::new((state % W) as f64, (state / W) as f64)
    }
}

#[test]
fn the_exact_search_finds_the_known_optimum_of_a_toy_space() {
    let space = WalledGrid { bounded: true };
    let Searched::Found(states, cost) = cheapest_route(&space, || true) else {
        panic!("the walled grid has a route");
    };
    assert_eq!(cost, 12.0);
    assert_eq!(states.len(), 12);
    let points = space.waypoints(&states);
    assert_eq!(points.len(), 13);
    assert_eq!(points[0], Point::new(0.0, 0.0));
    assert_eq!(*points.last().unwrap(), Point::new(4.0, 0.0));
    assert!(points.contains(&Point::new(2.0, 4.0)));
    // every step is one move of the grid, and none enters the wall
    for w in points.windows(2) {
        assert_eq!((w[0].x - w[1].x).abs() + (w[0].y - w[1].y).abs(), 1.0);
        assert!(!blocked(w[1].x as usize, w[1].y as usize));
    }
}

#[test]
fn the_lower_bound_prunes_and_a_stop_is_not_a_missing_route() {
    let count = |bounded: bool| {
        let mut expansions = 0;
        let found = cheapest_route(&WalledGrid { bounded }, || {
            expansions += 1;
            true
        });
        assert!(matches!(found, Searched::Found(_, c) if c == 12.0));
        expansions
    };
    // the same optimum either way, found with fewer expansions with the bound
    assert!(
        count(true) < count(false),
        "{} vs {}",
        count(true),
        count(false)
    );
    let mut left = 3;
    let stopped = cheapest_route(&WalledGrid { bounded: true }, || {
        left -= 1;
        left > 0
    });
    assert_eq!(stopped, Searched::Stopped);
}
