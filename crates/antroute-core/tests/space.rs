//! The exact search runs on any state space, not only the (cell, heading) lattice: a toy grid
//! space, written here against the public `StateSpace` trait, gets its known optimum.

use antroute_core::geom::Point;
use antroute_core::search::Searched;
use antroute_core::space::{Refinable, StateSpace, cheapest_route};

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

/// The walled grid as a space the local improvement shortens: a route is a sequence of cells,
/// and its corridor keeps the cells within `radius` (Chebyshev) of one of them, so the wall can
/// only be passed where the route already passes it.
struct Corridor {
    keep: Vec<bool>,
}

impl StateSpace for Corridor {
    fn state_count(&self) -> usize {
        W * W
    }
    fn start_states(&self, out: &mut Vec<(usize, f64)>) {
        WalledGrid { bounded: true }.start_states(out);
        out.retain(|&(s, _)| self.keep[s]);
    }
    fn successors(&self, state: usize, out: &mut Vec<(usize, f64)>) {
        WalledGrid { bounded: true }.successors(state, out);
        out.retain(|&(s, _)| self.keep[s]);
    }
    fn lower_bound(&self, state: usize) -> f64 {
        WalledGrid { bounded: true }.lower_bound(state)
    }
    fn start_lower_bound(&self) -> f64 {
        4.0
    }
    fn is_goal(&self, state: usize) -> bool {
        state == 4
    }
    fn start_waypoint(&self) -> Point {
        Point::new(0.0, 0.0)
    }
    fn waypoint(&self, state: usize) -> Point {
        WalledGrid { bounded: true }.waypoint(state)
    }
}

impl Refinable for WalledGrid {
    type Narrow<'a> = Corridor;

    fn route_length(&self, route: &[usize]) -> f64 {
        (route.len() - 1) as f64
    }

    fn around(&self, route: &[usize], radius: f64) -> Option<Corridor> {
        let r = radius as i64;
        let keep = (0..W * W)
            .map(|s| {
                route.iter().any(|&c| {
                    let (dx, dy) = (
                        (s % W) as i64 - (c % W) as i64,
                        (s / W) as i64 - (c / W) as i64,
                    );
                    dx.abs() <= r && dy.abs() <= r
                })
            })
            .collect();
        Some(Corridor { keep })
    }

    fn route_of(_: &Corridor, states: &[usize]) -> (Vec<usize>, f64) {
        (
            std::iter::once(0).chain(states.iter().copied()).collect(),
            states.len() as f64,
        )
    }
}

#[test]
fn a_corridor_search_shortens_a_detour_of_a_toy_space() {
    // round the wall through its far side: along y = 0 up to x = 1, up to y = 4, a loop out to
    // x = 4 and back, then down to the target; 2 cells of corridor cannot reach past the wall
    // except at y = 4, where the route passes it
    let detour: Vec<usize> = [
        (0, 0),
        (1, 0),
        (1, 1),
        (1, 2),
        (1, 3),
        (1, 4),
        (2, 4),
        (3, 4),
        (4, 4),
        (4, 3),
        (3, 3),
        (3, 2),
        (4, 2),
        (4, 1),
        (4, 0),
    ]
    .iter()
    .map(|&(x, y)| y * W + x)
    .collect();
    let space = WalledGrid { bounded: true };
    assert_eq!(space.route_length(&detour), 14.0);
    let (route, length) = space.shortest_near(&detour, 1.0, &|| false).unwrap();
    assert_eq!(length, 12.0);
    assert_eq!((route[0], *route.last().unwrap(), route.len()), (0, 4, 13));
    assert!(route.contains(&(4 * W + 2)));
    // the improved route keeps to the grid's moves
    for w in route.windows(2) {
        let (a, b) = (space.waypoint(w[0]), space.waypoint(w[1]));
        assert_eq!((a.x - b.x).abs() + (a.y - b.y).abs(), 1.0);
    }
}
