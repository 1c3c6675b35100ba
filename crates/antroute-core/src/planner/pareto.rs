//! Risk mode on the (cell, heading) lattice (docs/guide/risk.md): the exact front of (length,
//! detection) routes, and the route of it a budget selects. The space is `optimal`'s, turn
//! limit and start heading rule included, with the radar areas open (no-fly zones and obstacle
//! rasters stay closed); a move's second cost is its hazard (`threat::risk`), which adds along
//! a route. The front is `search::pareto`'s, with lower bounds on both costs from a backward
//! search over the moves that ignores the turn limit (consistent, so exact).

use crate::error::{Error, Result};
use crate::geom::Point;
use crate::motion::Lattice;
use crate::scenario::Budget;
use crate::search::MinScored;
use crate::search::pareto::{BiSpace, Caps, FrontRoute, FrontSearch, LABEL_BYTES, pareto_front};
use crate::threat::risk::{Risk, detection, hazard_of};
use crate::world::{Footprint, MAX_PLAN_BYTES, World};
use rayon::prelude::*;
use std::collections::BinaryHeap;

/// Most radar-move integrals the risk table may take (cells x headings x radars; 256 x 256 x 16
/// x 40 radars is 4.2e7, about 5 s).
pub const MAX_RISK_INTEGRALS: u64 = 1 << 30;

/// The resolution of the front search's move lengths, cells (2^-32: sums stay exact up to
/// 2^21 cells, and a route of a thousand moves is within 1e-7 cells of its length).
const LENGTH_QUANTUM: f64 = 1.0 / 4_294_967_296.0;

/// Each move's hazard on a world's lattice, and lower bounds on both costs to the target.
pub struct RiskTable {
    /// Per (cell, heading): the hazard of the move from the cell along the heading (0 where the
    /// move is not allowed).
    pub(crate) hazard: Vec<f64>,
    /// Per cell: the shortest length (cells) and the least hazard to the target over the
    /// allowed moves, turn limit ignored (infinite where the target cannot be reached).
    pub(crate) to_length: Vec<f64>,
    pub(crate) to_hazard: Vec<f64>,
}

impl Footprint for RiskTable {
    fn footprint(&self) -> usize {
        (self.hazard.len() + self.to_length.len() + self.to_hazard.len()) * 8
    }
}

impl RiskTable {
    /// The table of `world` (refused over `MAX_RISK_INTEGRALS`), kept in the world.
    pub fn of(world: &World) -> Result<std::sync::Arc<RiskTable>> {
        let lattice = world.lattice();
        let work = lattice.cell_count() as u64
            * lattice.dirs.len() as u64
            * world.threats().radars.len() as u64;
        if work > MAX_RISK_INTEGRALS {
            return Err(Error::limit(
                &world.scenario().name,
                "radar",
                format!(
                    "risk mode would integrate {work} radar-move pairs on this {} x {} map with {} \
                     radars (limit {MAX_RISK_INTEGRALS}); use a coarser grid or fewer radars",
                    lattice.cols,
                    lattice.rows,
                    world.threats().radars.len()
                ),
            ));
        }
        Ok(world
            .cached("risk-table", || Some(RiskTable::make(world)))
            .expect("made without a give-up"))
    }

    fn make(world: &World) -> RiskTable {
        let lattice = world.lattice();
        let risk = Risk::new(world.scenario(), &world.threats().radars);
        let d = lattice.dirs.len();
        // a move and its reverse cover one segment: the moves of the headings pointing up (or
        // east) are integrated, and a move the other way reads its reverse's where that is
        // allowed (it is, but for a zone's edge that only one end touches)
        let reverse: Vec<Option<usize>> = lattice
            .dirs
            .iter()
            .map(|&(dx, dy)| {
                lattice
                    .dirs
                    .iter()
                    .position(|&(ex, ey)| (ex, ey) == (-dx, -dy))
            })
            .collect();
        let upward = |k: usize| {
            let (dx, dy) = lattice.dirs[k];
            dy > 0 || (dy == 0 && dx > 0)
        };
        let integrate = |c: usize, k: usize| {
            risk.hazard(lattice.point(c), lattice.point(lattice.step(c, k as u8)))
        };
        let mut hazard: Vec<f64> = (0..lattice.cell_count())
            .into_par_iter()
            .flat_map_iter(|c| {
                let mask = lattice.allowed(c, false);
                (0..d).map(move |k| {
                    if mask & (1 << k) == 0 || !upward(k) {
                        0.0
                    } else {
                        integrate(c, k)
                    }
                })
            })
            .collect();
        let downward: Vec<(usize, f64)> = (0..lattice.cell_count())
            .into_par_iter()
            .flat_map_iter(|c| {
                let mask = lattice.allowed(c, false);
                let (hazard, reverse) = (&hazard, &reverse);
                (0..d)
                    .filter(move |&k| mask & (1 << k) != 0 && !upward(k))
                    .map(move |k| {
                        let v = lattice.step(c, k as u8);
                        let h = match reverse[k] {
                            Some(r) if lattice.allowed(v, false) & (1 << r) != 0 => {
                                hazard[v * d + r]
                            }
                            _ => integrate(c, k),
                        };
                        (c * d + k, h)
                    })
            })
            .collect();
        for (i, h) in downward {
            hazard[i] = h;
        }
        let target = world.target_index();
        let to_length = backward(lattice, target, |_, k| lattice.dir_len[k]);
        let to_hazard = backward(lattice, target, |c, k| hazard[c * d + k]);
        RiskTable {
            hazard,
            to_length,
            to_hazard,
        }
    }
}

/// The least cost from every cell to `target` over the allowed moves (radar areas open),
/// whatever the heading: Dijkstra backwards from the target, `cost(cell, heading)` a move's.
fn backward(lattice: &Lattice, target: usize, cost: impl Fn(usize, usize) -> f64) -> Vec<f64> {
    let n = lattice.cell_count();
    let mut dist = vec![f64::INFINITY; n];
    let mut open = BinaryHeap::new();
    dist[target] = 0.0;
    open.push(MinScored(0.0, target));
    while let Some(MinScored(g, v)) = open.pop() {
        if g > dist[v] {
            continue;
        }
        for (k, &off) in lattice.offsets.iter().enumerate() {
            let u = v as isize - off;
            if u < 0 || u as usize >= n {
                continue;
            }
            let u = u as usize;
            if lattice.allowed(u, false) & (1 << k) == 0 || lattice.step(u, k as u8) != v {
                continue;
            }
            let next = g + cost(u, k);
            if next < dist[u] {
                dist[u] = next;
                open.push(MinScored(next, u));
            }
        }
    }
    dist
}

/// The lattice of a world in risk mode as a space of two costs: state `cell * d + k` is `cell`
/// entered along heading `k`; a move costs its length (cells) and its hazard. With `swap` the
/// costs are given the other way round (hazard first), for the least-risk route.
pub struct RiskLattice<'a> {
    lattice: &'a Lattice,
    table: &'a RiskTable,
    /// Each heading's move length, cells, rounded to a multiple of `LENGTH_QUANTUM`: sums of
    /// them are exact, so two routes of the same moves in another order are exactly as long
    /// (with the lengths as they are, 1, sqrt 2 and sqrt 5 added in different orders differ in
    /// their last bits, and the longer by rounding would count as a point of the front).
    lengths: Vec<f64>,
    start: usize,
    target: usize,
    d: usize,
    swap: bool,
    /// The cells a route may use (None: all): a corridor.
    inside: Option<&'a [bool]>,
}

impl<'a> RiskLattice<'a> {
    pub fn new(world: &'a World, table: &'a RiskTable, swap: bool) -> Self {
        let lattice = world.lattice();
        RiskLattice {
            lattice,
            table,
            lengths: lattice
                .dir_len
                .iter()
                .map(|l| (l / LENGTH_QUANTUM).round() * LENGTH_QUANTUM)
                .collect(),
            start: world.start_index(),
            target: world.target_index(),
            d: lattice.dirs.len(),
            swap,
            inside: None,
        }
    }

    /// The space narrowed to the cells of `inside` (a route may use no other).
    pub fn within(mut self, inside: &'a [bool]) -> Self {
        self.inside = Some(inside);
        self
    }

    #[inline]
    fn moves(&self, cell: usize, prev: Option<u8>, out: &mut Vec<(usize, f64, f64)>) {
        let mask = self.lattice.allowed(cell, false);
        for &k in self.lattice.next_dirs(prev) {
            if mask & (1 << k) != 0 {
                let to = self.lattice.step(cell, k);
                if self.inside.is_some_and(|inside| !inside[to]) {
                    continue;
                }
                let next = to * self.d + k as usize;
                let (len, h) = (
                    self.lengths[k as usize],
                    self.table.hazard[cell * self.d + k as usize],
                );
                out.push(if self.swap {
                    (next, h, len)
                } else {
                    (next, len, h)
                });
            }
        }
    }

    /// The waypoints of a route through `states`, the start first.
    pub fn waypoints(&self, states: &[usize]) -> Vec<Point> {
        std::iter::once(self.start)
            .chain(states.iter().map(|s| s / self.d))
            .map(|c| self.lattice.point(c))
            .collect()
    }
}

impl BiSpace for RiskLattice<'_> {
    fn state_count(&self) -> usize {
        self.lattice.cell_count() * self.d
    }

    fn start_states(&self, out: &mut Vec<(usize, f64, f64)>) {
        self.moves(self.start, None, out)
    }

    fn successors(&self, state: usize, out: &mut Vec<(usize, f64, f64)>) {
        self.moves(state / self.d, Some((state % self.d) as u8), out)
    }

    fn bounds(&self, state: usize) -> (f64, f64) {
        let c = state / self.d;
        let (len, h) = (self.table.to_length[c], self.table.to_hazard[c]);
        if self.swap { (h, len) } else { (len, h) }
    }

    fn is_goal(&self, state: usize) -> bool {
        state / self.d == self.target
    }
}

/// One route of the front: its waypoints and what the search measured (the checker measures
/// it again).
#[derive(Debug, Clone, PartialEq)]
pub struct FrontPoint {
    pub waypoints: Vec<Point>,
    /// Length, cells.
    pub length_cells: f64,
    /// Hazard (`threat::risk`); the detection probability is 1 - exp(-hazard).
    pub hazard: f64,
}

impl FrontPoint {
    pub fn detection(&self) -> f64 {
        detection(self.hazard)
    }
}

/// The front of a world in risk mode, or how its search ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Front {
    /// The front, in increasing length and strictly decreasing hazard (empty: no route), and
    /// the labels the search made.
    Found(Vec<FrontPoint>, usize),
    /// `expanded` said stop.
    Stopped,
}

/// Labels a front search may make: what fits `MAX_PLAN_BYTES`.
fn max_labels() -> usize {
    (MAX_PLAN_BYTES as usize) / LABEL_BYTES
}

fn search(
    world: &World,
    table: &RiskTable,
    swap: bool,
    caps: Caps,
    expanded: impl FnMut() -> bool,
) -> Result<Front> {
    search_within(world, table, swap, None, caps, expanded)
}

/// `search`, over the cells of `inside` only when given.
fn search_within(
    world: &World,
    table: &RiskTable,
    swap: bool,
    inside: Option<&[bool]>,
    caps: Caps,
    expanded: impl FnMut() -> bool,
) -> Result<Front> {
    let space = RiskLattice::new(world, table, swap);
    let space = match inside {
        Some(inside) => space.within(inside),
        None => space,
    };
    match pareto_front(&space, caps, expanded) {
        FrontSearch::Found(routes, labels) => Ok(Front::Found(
            routes
                .into_iter()
                .map(|FrontRoute { states, costs }| {
                    let (length_cells, hazard) = if swap { (costs.1, costs.0) } else { costs };
                    FrontPoint {
                        waypoints: space.waypoints(&states),
                        length_cells,
                        hazard,
                    }
                })
                .collect(),
            labels,
        )),
        FrontSearch::TooLarge(labels) => Err(Error::limit(
            &world.scenario().name,
            "map.cells",
            format!(
                "the front needs more than {labels} labels (about {:.1} GiB, the limit); use a \
                 coarser grid, fewer headings, or a budget",
                (labels * LABEL_BYTES) as f64 / f64::from(1u32 << 30)
            ),
        )),
        FrontSearch::Stopped => Ok(Front::Stopped),
    }
}

/// The exact front of `world` (in risk mode or not: the radar areas are open either way),
/// routes at most `max_length_cells` long.
pub fn front(
    world: &World,
    max_length_cells: f64,
    expanded: impl FnMut() -> bool,
) -> Result<Front> {
    front_within(world, None, max_length_cells, expanded)
}

/// `front`, over the cells of `inside` only when given (a corridor: the colony's local
/// improvement in risk mode).
pub fn front_within(
    world: &World,
    inside: Option<&[bool]>,
    max_length_cells: f64,
    expanded: impl FnMut() -> bool,
) -> Result<Front> {
    refuse_terrain(world)?;
    let table = RiskTable::of(world)?;
    let caps = Caps {
        max_first: max_length_cells,
        max_labels: max_labels(),
        ..Caps::default()
    };
    search_within(world, &table, false, inside, caps, expanded)
}

/// The route of the front the budget of `world`'s risk mode selects (`Budget`): the least
/// hazard within the length budget (ties: the shortest), or the shortest within the detection
/// budget (ties: the least hazard); None when no route keeps the budget.
pub fn budget_route(
    world: &World,
    mut expanded: impl FnMut() -> bool,
) -> Result<Option<Option<FrontPoint>>> {
    let table = RiskTable::of(world)?;
    let km = world.scenario().map.cell_km;
    let first_of = |front: Front| match front {
        Front::Found(points, _) => Some(points.into_iter().next()),
        Front::Stopped => None,
    };
    let last_of = |front: Front| match front {
        Front::Found(points, _) => Some(points.into_iter().next_back()),
        Front::Stopped => None,
    };
    let capped = |max_first: f64, stop_at_second: f64| Caps {
        max_first,
        stop_at_second,
        max_labels: max_labels(),
    };
    Ok(match world.scenario().threat.budget() {
        // hazard first, stopping at the first route: the least hazard, then the shortest
        Budget::LeastRisk => first_of(search(
            world,
            &table,
            true,
            capped(f64::INFINITY, f64::INFINITY),
            &mut expanded,
        )?),
        Budget::Length(max_km) => last_of(search(
            world,
            &table,
            false,
            capped(max_km / km, f64::NEG_INFINITY),
            &mut expanded,
        )?),
        Budget::LengthFactor(factor) => match shortest_of(world, &table, &mut expanded)? {
            Some(Some(length_cells)) => last_of(search(
                world,
                &table,
                false,
                capped(factor * length_cells, f64::NEG_INFINITY),
                &mut expanded,
            )?),
            Some(None) => Some(None),
            None => None,
        },
        Budget::Detection(max) => {
            let limit = hazard_of(max);
            match search(
                world,
                &table,
                false,
                capped(f64::INFINITY, limit),
                &mut expanded,
            )? {
                Front::Found(points, _) => {
                    Some(points.into_iter().last().filter(|p| p.hazard <= limit))
                }
                Front::Stopped => None,
            }
        }
    })
}

/// The length (cells) of the shortest route of `world`'s lattice with the radar areas open
/// (the turn limit kept): what `max_length_factor` multiplies. `Some(None)`: no route; None:
/// `expanded` said stop.
fn shortest_of(
    world: &World,
    table: &RiskTable,
    expanded: impl FnMut() -> bool,
) -> Result<Option<Option<f64>>> {
    let caps = Caps {
        max_first: f64::INFINITY,
        stop_at_second: f64::INFINITY,
        max_labels: max_labels(),
    };
    Ok(match search(world, table, false, caps, expanded)? {
        Front::Found(points, _) => Some(points.first().map(|p| p.length_cells)),
        Front::Stopped => None,
    })
}

/// `shortest_of` `world` (None: no route, or `expanded` said stop).
pub fn shortest_cells(world: &World, expanded: impl FnMut() -> bool) -> Result<Option<f64>> {
    let table = RiskTable::of(world)?;
    Ok(shortest_of(world, &table, expanded)?.flatten())
}

/// The front is the flat lattice's, for now: over `[terrain]` it is refused (and risk mode
/// with it, by the scenario's rule `threat.mode`).
fn refuse_terrain(world: &World) -> Result<()> {
    if world.scenario().terrain.is_some() {
        return Err(Error::scenario(
            &world.scenario().name,
            "threat.mode",
            "risk mode and the front plan on flat maps only: over [terrain] keep mode = \"forbid\"",
        ));
    }
    Ok(())
}
