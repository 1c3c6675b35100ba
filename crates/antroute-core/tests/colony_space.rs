//! The ant colony runs on any space, not only the 2D (cell, heading) lattice: a toy space of two
//! stacked grids ("layers") with climb slots, written here against the public `ColonySpace`
//! trait at a slot width of 32, gets feasible routes that cross a wall only by climbing over it,
//! and with local improvement the exact optimum of the same space.

use antroute_core::executor::{Budget, NoObserver, Waypoints};
use antroute_core::geom::Point;
use antroute_core::planner::aco::{AcoParams, ColonySpace, Powers, plan_over};
use antroute_core::search::Searched;
use antroute_core::space::{Refinable, StateSpace, cheapest_route};
use antroute_core::world::Footprint;
use std::any::Any;
use std::sync::{Arc, Mutex};
use std::time::Instant;

const W: usize = 12;
const H: usize = 8;
const CELLS: usize = W * H;
const LAYERS: usize = 2;
/// 8 headings x 3 climbs (level, up, down).
const SLOTS: usize = 24;
/// The slot width the colony is built for: wider than the slots, and not the lattice's 16.
const WIDTH: usize = 32;
/// The compass headings, counter-clockwise from east.
const HEADINGS: [(i64, i64); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];
const CLIMBS: [i64; 3] = [0, 1, -1];

/// (x, y, layer) of a node.
fn xyl(node: usize) -> (i64, i64, i64) {
    let (l, c) = (node / CELLS, node % CELLS);
    ((c % W) as i64, (c / W) as i64, l as i64)
}

fn node_of(x: i64, y: i64, l: i64) -> usize {
    l as usize * CELLS + y as usize * W + x as usize
}

/// (dx, dy, dl) of a slot.
fn delta(slot: usize) -> (i64, i64, i64) {
    let (dx, dy) = HEADINGS[slot % 8];
    (dx, dy, CLIMBS[slot / 8])
}

/// The lower layer has a wall across the whole map at x = 6; the upper one has none.
fn open(x: i64, y: i64, l: i64) -> bool {
    (0..W as i64).contains(&x)
        && (0..H as i64).contains(&y)
        && (0..LAYERS as i64).contains(&l)
        && !(l == 0 && x == 6)
}

fn dist(a: usize, b: usize) -> f64 {
    let ((ax, ay, al), (bx, by, bl)) = (xyl(a), xyl(b));
    (((ax - bx).pow(2) + (ay - by).pow(2) + (al - bl).pow(2)) as f64).sqrt()
}

/// Two stacked grids: node = layer x cells + row x W + column; a move is a compass step that may
/// also climb or descend one layer; a heading may turn by at most 45 degrees per move.
struct Layers {
    start: usize,
    target: usize,
    /// `next[k]`: the slots after slot k (heading within one of k's, any climb).
    next: Vec<Vec<u8>>,
    all: Vec<u8>,
    kept: Mutex<Vec<(String, Arc<dyn Any + Send + Sync>)>>,
}

impl Layers {
    fn new() -> Self {
        let next = (0..SLOTS)
            .map(|k| {
                let h = k % 8;
                let mut s: Vec<u8> = [7, 0, 1]
                    .iter()
                    .flat_map(|t| (0..3).map(move |c| (c * 8 + (h + t) % 8) as u8))
                    .collect();
                s.sort_unstable();
                s
            })
            .collect();
        Layers {
            start: node_of(1, 4, 0),
            target: node_of(10, 4, 0),
            next,
            all: (0..SLOTS as u8).collect(),
            kept: Mutex::new(Vec::new()),
        }
    }

    /// Where a move along `slot` from `node` lands, if it is allowed.
    fn landing(&self, node: usize, slot: usize) -> Option<usize> {
        let ((x, y, l), (dx, dy, dl)) = (xyl(node), delta(slot));
        open(x + dx, y + dy, l + dl).then(|| node_of(x + dx, y + dy, l + dl))
    }

    /// The slot of a move from `a` to `b` and whether the toy allows it after `prev`.
    fn move_between(&self, a: usize, b: usize, prev: Option<usize>) -> Option<usize> {
        let k = (0..SLOTS).find(|&k| self.landing(a, k) == Some(b))?;
        let allowed = match prev {
            Some(p) => self.next[p].contains(&(k as u8)),
            None => true,
        };
        allowed.then_some(k)
    }
}

impl Waypoints for Layers {
    /// The upper layer is drawn above the lower one, `H` rows up, so that a waypoint names its
    /// node.
    fn waypoint(&self, node: usize) -> Point {
        let (x, y, l) = xyl(node);
        Point::new(x as f64, (y + l * H as i64) as f64)
    }
}

/// The toy's (node, last slot) states within a corridor of nodes.
struct Corridor<'a> {
    space: &'a Layers,
    inside: Vec<bool>,
}

impl Corridor<'_> {
    fn moves(&self, node: usize, slots: &[u8], out: &mut Vec<(usize, f64)>) {
        for &k in slots {
            if let Some(next) = self.space.landing(node, k as usize)
                && self.inside[next]
            {
                out.push((next * SLOTS + k as usize, dist(node, next)));
            }
        }
    }
}

impl StateSpace for Corridor<'_> {
    fn state_count(&self) -> usize {
        CELLS * LAYERS * SLOTS
    }
    fn start_states(&self, out: &mut Vec<(usize, f64)>) {
        self.moves(self.space.start, &self.space.all, out)
    }
    fn successors(&self, state: usize, out: &mut Vec<(usize, f64)>) {
        self.moves(state / SLOTS, &self.space.next[state % SLOTS], out)
    }
    fn lower_bound(&self, state: usize) -> f64 {
        dist(state / SLOTS, self.space.target)
    }
    fn start_lower_bound(&self) -> f64 {
        dist(self.space.start, self.space.target)
    }
    fn is_goal(&self, state: usize) -> bool {
        state / SLOTS == self.space.target
    }
    fn start_waypoint(&self) -> Point {
        self.space.waypoint(self.space.start)
    }
    fn waypoint(&self, state: usize) -> Point {
        self.space.waypoint(state / SLOTS)
    }
}

impl Layers {
    fn everywhere(&self) -> Corridor<'_> {
        Corridor {
            space: self,
            inside: vec![true; CELLS * LAYERS],
        }
    }
}

impl Refinable for Layers {
    type Narrow<'a> = Corridor<'a>;

    fn route_length(&self, route: &[usize]) -> f64 {
        route.windows(2).map(|w| dist(w[0], w[1])).sum()
    }

    /// The nodes of both layers within `radius` columns and rows of a node of the route.
    fn around(&self, route: &[usize], radius: f64) -> Option<Corridor<'_>> {
        let inside = (0..CELLS * LAYERS)
            .map(|n| {
                let (x, y, _) = xyl(n);
                route.iter().any(|&r| {
                    let (rx, ry, _) = xyl(r);
                    (((x - rx).pow(2) + (y - ry).pow(2)) as f64).sqrt() <= radius
                })
            })
            .collect();
        Some(Corridor {
            space: self,
            inside,
        })
    }

    fn route_of(narrow: &Corridor<'_>, states: &[usize]) -> (Vec<usize>, f64) {
        let nodes: Vec<usize> = std::iter::once(narrow.space.start)
            .chain(states.iter().map(|s| s / SLOTS))
            .collect();
        let length = narrow.space.route_length(&nodes);
        (nodes, length)
    }
}

impl ColonySpace<WIDTH> for Layers {
    fn node_count(&self) -> usize {
        CELLS * LAYERS
    }
    fn slot_count(&self) -> usize {
        SLOTS
    }
    fn slot_offset(&self, slot: usize) -> isize {
        let (dx, dy, dl) = delta(slot);
        (dx + dy * W as i64 + dl * CELLS as i64) as isize
    }
    fn slot_length(&self, slot: usize) -> f64 {
        let (dx, dy, dl) = delta(slot);
        ((dx * dx + dy * dy + dl * dl) as f64).sqrt()
    }
    fn next_slots(&self, slot: usize) -> &[u8] {
        &self.next[slot]
    }
    fn start_slots(&self) -> &[u8] {
        &self.all
    }
    fn start_node(&self) -> usize {
        self.start
    }
    fn target_node(&self) -> usize {
        self.target
    }
    fn default_max_steps(&self) -> usize {
        4 * (W + H)
    }
    /// eta = 1 / (d_ij + d_jT) as in eq. (8), over the 3D distance; no threat (lambda = 1).
    fn move_weights(&self, params: &AcoParams, _: bool, _: &Budget) -> Option<Vec<f32>> {
        let powers = Powers::of(params);
        let lambda_term = powers.lambda_term(1.0);
        let mut weights = vec![0f32; CELLS * LAYERS * SLOTS];
        for node in 0..CELLS * LAYERS {
            for k in 0..SLOTS {
                if let Some(next) = self.landing(node, k) {
                    let eta = 1.0 / (self.slot_length(k) + dist(next, self.target));
                    weights[node * SLOTS + k] = powers.weight(eta, lambda_term);
                }
            }
        }
        Some(weights)
    }
    fn reachable(&self, _: &AcoParams, give_up: &dyn Fn() -> bool) -> Option<bool> {
        match cheapest_route(&self.everywhere(), || !give_up()) {
            Searched::Found(..) => Some(true),
            Searched::NoPath => Some(false),
            Searched::Stopped => None,
        }
    }
    fn cached<T: Any + Send + Sync + Footprint>(
        &self,
        key: &str,
        make: impl FnOnce() -> Option<T>,
    ) -> Option<Arc<T>> {
        let mut kept = self.kept.lock().unwrap();
        if let Some((_, v)) = kept.iter().find(|(k, _)| k == key) {
            return v.clone().downcast::<T>().ok();
        }
        let value = Arc::new(make()?);
        kept.push((key.to_string(), value.clone()));
        Some(value)
    }
    /// One value per map cell: the layers' summed.
    fn pheromone_map(&self, per_node: Vec<f64>) -> Vec<f64> {
        (0..CELLS)
            .map(|c| per_node[c] + per_node[CELLS + c])
            .collect()
    }
}

/// The nodes of a route of the toy's waypoints.
fn nodes_of(route: &[Point]) -> Vec<usize> {
    route
        .iter()
        .map(|p| {
            let (x, y) = (p.x as i64, p.y as i64);
            node_of(x, y % H as i64, y / H as i64)
        })
        .collect()
}

#[test]
fn the_colony_walks_a_space_that_is_not_the_lattice() {
    let space = Layers::new();
    let Searched::Found(_, optimum) = cheapest_route(&space.everywhere(), || true) else {
        panic!("the toy has a route")
    };
    for refine in [false, true] {
        for seed in 0..5 {
            let params = AcoParams {
                ants: 20,
                iterations: 40,
                refine,
                ..AcoParams::default()
            };
            let outcome = plan_over(&space, params, seed, &mut NoObserver, Instant::now()).unwrap();
            let route = outcome.route.expect("a route");
            let nodes = nodes_of(&route);
            assert_eq!(nodes[0], space.start);
            assert_eq!(*nodes.last().unwrap(), space.target);
            // every move is one the toy allows after the one before
            let mut prev = None;
            for w in nodes.windows(2) {
                prev =
                    Some(space.move_between(w[0], w[1], prev).unwrap_or_else(|| {
                        panic!("seed {seed}: {:?} -> {:?}", xyl(w[0]), xyl(w[1]))
                    }));
            }
            // the wall of the lower layer is crossed only over it
            assert!(nodes.iter().any(|&n| xyl(n).2 == 1), "seed {seed}");
            let report = outcome.colony.unwrap();
            let length = space.route_length(&nodes);
            let reported = if refine {
                report.refined_length_cells
            } else {
                report.colony_length_cells
            };
            assert!((reported.unwrap() - length).abs() < 1e-9);
            assert!(
                length >= optimum - 1e-9,
                "seed {seed}: {length} < {optimum}"
            );
            if refine {
                assert!(
                    (length - optimum).abs() < 1e-9,
                    "seed {seed}: {length} vs {optimum}"
                );
            }
            assert_eq!(outcome.pheromone.unwrap().len(), CELLS);
        }
    }
}
