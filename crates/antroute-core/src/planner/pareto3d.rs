//! The exact front over `[terrain]` (docs/guide/risk.md): the 3D lattice of `optimal` ((cell,
//! layer, heading), its moves, turn and climb limits, clearance and ceiling) with the radar
//! areas open, as a space of two costs: a move's cost as `optimal` has it (its 3D length, km,
//! with the objective's weights; the exposure weight reads no radar, the hazard being the other
//! cost) and its masked hazard (`space3d::masked`: each radar's hazard over the parts of the
//! move it sees, at the slant distance). Lower bounds on both from a backward Dijkstra over the
//! (cell, layer) nodes and every move, turn limit ignored: consistent, so the front is exact.

use crate::error::{Error, Result};
use crate::geom::Point;
use crate::search::MinScored;
use crate::search::pareto::{BiSpace, Caps, FrontRoute, FrontSearch, LABEL_BYTES, pareto_front};
use crate::space::StateSpace;
use crate::space3d::masked::{masked_hazard, slope_bound};
use crate::space3d::{Setup3d, Space3d};
use crate::terrain::Terrain;
use crate::threat::risk::{Risk, RiskRadar};
use crate::world::{MAX_PLAN_BYTES, World};
use rayon::prelude::*;
use std::collections::BinaryHeap;

/// The resolution of the search's move costs, km (2^-32), so that two routes of the same moves
/// in another order cost exactly the same (`planner::pareto` for why).
const COST_QUANTUM: f64 = 1.0 / 4_294_967_296.0;

/// Most radar-move integrals the 3D risk table may take (moves x radars).
pub const MAX_RISK_INTEGRALS_3D: u64 = 1 << 27;

/// One route of the 3D front, as the search measured it (the checker measures it again).
#[derive(Debug, Clone, PartialEq)]
pub struct Front3dPoint {
    pub waypoints: Vec<Point>,
    pub altitudes_m: Vec<f64>,
    /// The search's first cost: `optimal`'s objective, km (the 3D length without weights).
    pub cost: f64,
    pub hazard: f64,
}

/// The 3D front, in increasing cost and strictly decreasing hazard, and the labels made; None
/// when `expanded` said stop.
pub type Front3d = Option<(Vec<Front3dPoint>, usize)>;

/// A move of a (cell, layer) node: its heading, the layer and the cell it lands on, its cost
/// (quantized) and its masked hazard.
type NodeMove = (usize, usize, usize, f64, f64);

/// The radar-free 3D lattice with its masked hazards and bounds.
struct RiskSpace3d<'a> {
    space: Space3d<'a>,
    d: usize,
    nl: usize,
    width: usize,
    max_climb: usize,
    /// Per (cell, layer, heading, layer change): the move's masked hazard (NaN: no such move).
    hazard: Vec<f64>,
    /// Per (cell, layer): the least cost and the least hazard to the goal, turn limit ignored.
    to_cost: Vec<f64>,
    to_hazard: Vec<f64>,
    swap: bool,
}

impl RiskSpace3d<'_> {
    #[inline]
    fn index(&self, cell: usize, la: usize, k: usize, lb: usize) -> usize {
        ((cell * self.nl + la) * self.d + k) * self.width + lb + self.max_climb - la
    }

    fn costs(
        &self,
        from: (usize, usize),
        moves: &[(usize, f64)],
        out: &mut Vec<(usize, f64, f64)>,
    ) {
        for &(s, cost) in moves {
            let k = s % self.d;
            let h = self.hazard[self.index(from.0, from.1, k, self.space.layer(s))];
            let c = quantized(cost);
            out.push(if self.swap { (s, h, c) } else { (s, c, h) });
        }
    }
}

fn quantized(cost: f64) -> f64 {
    (cost / COST_QUANTUM).round() * COST_QUANTUM
}

impl BiSpace for RiskSpace3d<'_> {
    fn state_count(&self) -> usize {
        self.space.state_count()
    }

    fn start_states(&self, out: &mut Vec<(usize, f64, f64)>) {
        let mut moves = Vec::new();
        self.space.start_states(&mut moves);
        let (start, _) = self.space.end_cells();
        self.costs((start, self.space.start_layer), &moves, out);
    }

    fn successors(&self, state: usize, out: &mut Vec<(usize, f64, f64)>) {
        let mut moves = Vec::new();
        StateSpace::successors(&self.space, state, &mut moves);
        self.costs(
            (self.space.cell(state), self.space.layer(state)),
            &moves,
            out,
        );
    }

    fn bounds(&self, state: usize) -> (f64, f64) {
        let node = self.space.cell(state) * self.nl + self.space.layer(state);
        let (c, h) = (self.to_cost[node], self.to_hazard[node]);
        if self.swap { (h, c) } else { (c, h) }
    }

    fn is_goal(&self, state: usize) -> bool {
        StateSpace::is_goal(&self.space, state)
    }
}

/// The exact front of `world` over its terrain (`setup`), routes of at most `max_cost` (km of
/// `optimal`'s objective); with `swap` the costs the other way round (the least hazard first).
pub fn front3d(
    world: &World,
    setup: &Setup3d,
    max_cost: f64,
    swap: bool,
    expanded: impl FnMut() -> bool,
    give_up: &(dyn Fn() -> bool + Sync),
) -> Result<Front3d> {
    let scenario = world.scenario();
    let risk = Risk::new(scenario, &world.threats().radars);
    let antennas: Vec<(RiskRadar, f64)> = risk
        .radars
        .iter()
        .copied()
        .zip(setup.antennas(scenario).map(|(_, _, z)| z))
        .collect();
    // the lattice with the radar areas open: the same world without its radars
    let mut open = scenario.clone();
    open.radars.clear();
    open.events.clear();
    let open_world = World::new(open);
    let mut open_setup = setup.clone();
    open_setup.antenna_m.clear();
    let space = Space3d::new(&open_world, &open_setup)?;
    let Some(rs) = tables(world, &setup.terrain, space, &antennas, swap, give_up)? else {
        return Ok(None);
    };
    let caps = Caps {
        max_first: if swap { f64::INFINITY } else { max_cost },
        stop_at_second: if swap {
            f64::INFINITY
        } else {
            f64::NEG_INFINITY
        },
        max_labels: MAX_PLAN_BYTES as usize / LABEL_BYTES,
    };
    Ok(match pareto_front(&rs, caps, expanded) {
        FrontSearch::Found(routes, labels) => Some((
            routes
                .into_iter()
                .map(|FrontRoute { states, costs }| {
                    let (waypoints, altitudes_m) = rs.space.route(&states);
                    let (cost, hazard) = if swap { (costs.1, costs.0) } else { costs };
                    Front3dPoint {
                        waypoints,
                        altitudes_m,
                        cost,
                        hazard,
                    }
                })
                .collect(),
            labels,
        )),
        FrontSearch::TooLarge(labels) => {
            return Err(Error::limit(
                &scenario.name,
                "uav.altitude_step_m",
                format!(
                    "the 3D front needs more than {labels} labels (about {:.1} GiB, the limit); \
                     use a larger altitude_step_m, a coarser grid, fewer headings, or a budget",
                    (labels * LABEL_BYTES) as f64 / f64::from(1u32 << 30)
                ),
            ));
        }
        FrontSearch::Stopped => None,
    })
}

/// Each move's masked hazard and the bounds, over the radar-free `space`.
fn tables<'a>(
    world: &World,
    terrain: &Terrain,
    space: Space3d<'a>,
    antennas: &[(RiskRadar, f64)],
    swap: bool,
    give_up: &(dyn Fn() -> bool + Sync),
) -> Result<Option<RiskSpace3d<'a>>> {
    let lattice = world.lattice();
    let (cells, d, nl) = (
        lattice.cell_count(),
        lattice.dirs.len(),
        space.layer_count(),
    );
    let max_climb = (0..d).map(|k| space.climb(k)).max().unwrap_or(0);
    let width = 2 * max_climb + 1;
    let moves = cells as u64 * nl as u64 * d as u64 * width as u64;
    if moves * antennas.len() as u64 > MAX_RISK_INTEGRALS_3D {
        return Err(Error::limit(
            &world.scenario().name,
            "radar",
            format!(
                "risk mode over terrain would integrate {} radar-move pairs (limit \
                 {MAX_RISK_INTEGRALS_3D}); use a larger altitude_step_m, a coarser grid or fewer \
                 radars",
                moves * antennas.len() as u64
            ),
        ));
    }
    let slope = slope_bound(terrain);
    // per (cell, layer): its moves (heading, layer landed on, cell landed on, cost) over every
    // heading entered, each once, with their hazards
    let per_node: Vec<Vec<NodeMove>> = (0..cells * nl)
        .into_par_iter()
        .map(|node| {
            let (cell, la) = (node / nl, node % nl);
            if give_up() {
                return Vec::new();
            }
            let mut seen = vec![false; d * width];
            let mut out = Vec::new();
            let mut moves = Vec::new();
            for k_in in 0..d {
                moves.clear();
                // the state (cell, layer, heading) as `Space3d` numbers it
                let state = (cell * nl + la) * d + k_in;
                debug_assert!(space.cell(state) == cell && space.layer(state) == la);
                StateSpace::successors(&space, state, &mut moves);
                for &(s, cost) in &moves {
                    let (k, lb, next) = (s % d, space.layer(s), space.cell(s));
                    let slot = k * width + lb + max_climb - la;
                    if std::mem::replace(&mut seen[slot], true) {
                        continue;
                    }
                    let a = (lattice.point(cell), space.layers.z(la));
                    let b = (lattice.point(next), space.layers.z(lb));
                    let h: f64 = antennas
                        .iter()
                        .map(|(r, zc)| masked_hazard(terrain, slope, r, *zc, a, b))
                        .sum();
                    out.push((k, lb, next, quantized(cost), h));
                }
            }
            out
        })
        .collect();
    // a node skipped above is caught here: the stop, once said, stays said
    if give_up() {
        return Ok(None);
    }
    let mut hazard = vec![f64::NAN; cells * nl * d * width];
    let mut into: Vec<Vec<(usize, f64, f64)>> = vec![Vec::new(); cells * nl];
    for (node, list) in per_node.iter().enumerate() {
        let (cell, la) = (node / nl, node % nl);
        for &(k, lb, next, cost, h) in list {
            hazard[((cell * nl + la) * d + k) * width + lb + max_climb - la] = h;
            into[next * nl + lb].push((node, cost, h));
        }
    }
    let (_, target) = space.end_cells();
    let goal = target * nl + space.target_layer;
    let to_cost = backward(&into, goal, |e| e.1);
    let to_hazard = backward(&into, goal, |e| e.2);
    Ok(Some(RiskSpace3d {
        space,
        d,
        nl,
        width,
        max_climb,
        hazard,
        to_cost,
        to_hazard,
        swap,
    }))
}

/// The least cost from every node to `goal` over the reversed edges `into` (per node: the
/// nodes that reach it, with the edge), Dijkstra.
fn backward(
    into: &[Vec<(usize, f64, f64)>],
    goal: usize,
    cost: impl Fn(&(usize, f64, f64)) -> f64,
) -> Vec<f64> {
    let mut dist = vec![f64::INFINITY; into.len()];
    let mut open = BinaryHeap::new();
    dist[goal] = 0.0;
    open.push(MinScored(0.0, goal));
    while let Some(MinScored(g, v)) = open.pop() {
        if g > dist[v] {
            continue;
        }
        for e in &into[v] {
            let next = g + cost(e);
            if next < dist[e.0] {
                dist[e.0] = next;
                open.push(MinScored(next, e.0));
            }
        }
    }
    dist
}
