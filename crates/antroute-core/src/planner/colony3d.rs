//! The 3D lattice over terrain as the colony's space (docs/guide/terrain.md): its nodes are (altitude layer,
//! cell), its move slots (layer change, heading), and a move's static weight is eta^beta
//! lambda^gamma (eqs. 4, 5 and 8, with the 3D distances and the terrain-masked threat) times the
//! height factor mu^delta, mu = 1 / (1 + km above the lowest layer allowed where it lands): the
//! paper's "the lower the flight altitude, the better the penetration ability" (section 4.8.1).
//! The moves allowed are exactly the 3D lattice's (`Space3d::allowed_move`), so that the
//! colony's routes are routes of `optimal`'s space and the local improvement searches it.
//!
//! The obstacle-aware heuristics (`geodesic`, `progress`) read the 3D distance field: the
//! shortest 3D distance from each node to the target along the colony's moves, ignoring the turn
//! limit (`Flood3d`, a backward Dijkstra over (layer, cell) nodes). Over real terrain the straight
//! 3D distance walls ants in at low layers that lead nowhere; the field gives such nodes no
//! visibility. A target it finds no node path to is unreachable; else the reachability proof
//! searches the (node, heading) states under the turn limit (`proof`). The field, the proof and
//! the live states of dead-end pruning (`prune_dead_ends`) are the set-up services the 2D lattice
//! shares (`space::moves`), over the colony's moves as a move graph (`Moves3d`).

mod flood;
mod graph;
mod proof;
mod weigh;
pub use crate::space::moves::Reach as Reach3d;
pub use flood::Flood3d;
pub(crate) use graph::estimated_bytes;

use crate::error::{Error, Result};
use crate::executor::{Budget, Waypoints};
use crate::geom::Point;
use crate::planner::aco::{AcoParams, ColonySpace, Heuristic, Powers, RadarMode};
use crate::space::moves::live_states;
use crate::space::{Refinable, StateSpace};
use crate::space3d::Space3d;
use crate::world::{Footprint, World};
use std::any::Any;
use std::sync::{Arc, OnceLock};

/// The colony's slot width over the 3D lattice: headings x layer changes must fit.
pub const SLOTS_3D: usize = 128;

/// Default of the height factor's exponent `delta`.
pub const DEFAULT_DELTA: f64 = 1.0;

/// The 3D lattice as the colony walks it.
pub struct Colony3d<'a> {
    space: &'a Space3d<'a>,
    world: &'a World,
    /// The key of the 3D set-up among the world's kept set-ups.
    key: String,
    cells: usize,
    d: usize,
    /// Layer changes per heading slot block: `2 max_climb + 1`.
    width: usize,
    max_climb: usize,
    /// Per heading: the most layers a colony move along it changes.
    climb: Vec<usize>,
    /// Per slot: its (heading, layer change), its node offset and length (cells, 3D).
    moves: Vec<(usize, isize)>,
    offsets: Vec<isize>,
    lengths: Vec<f64>,
    next: Vec<Vec<u8>>,
    start_slots: Vec<u8>,
    m_per_cell: f64,
    delta: f64,
    /// The 3D distance field, made once per plan by whichever of the move weights and the
    /// reachability proof (which run side by side) asks first; None if it was given up.
    flood: OnceLock<Option<Arc<Flood3d>>>,
}

impl<'a> Colony3d<'a> {
    /// The colony's view of `space` (made from `world` under the set-up named by `key`). Its
    /// slots (headings x layer changes) fit `SLOTS_3D`: a move climbs or descends at most
    /// `(SLOTS_3D / headings - 1) / 2` layers (3 with 16 headings), fewer where the lattice
    /// allows fewer.
    pub fn new(world: &'a World, space: &'a Space3d<'a>, key: String, delta: f64) -> Self {
        let lattice = world.lattice();
        let d = lattice.dirs.len();
        // the colony's layer changes per move fit its slot width: beyond it an ant climbs in
        // more moves (the local improvement searches the lattice's every move)
        let cap = (SLOTS_3D / d).saturating_sub(1) / 2;
        let climb: Vec<usize> = (0..d).map(|k| space.climb(k).min(cap)).collect();
        let max_climb = climb.iter().copied().max().unwrap_or(0);
        let width = 2 * max_climb + 1;
        let cells = lattice.cell_count();
        let m_per_cell = space.cell_km() * 1000.0;
        let step = space.layers.step;
        let slot = |k: usize, dl: isize| (dl + max_climb as isize) as usize * d + k;
        let mut offsets = vec![0isize; d * width];
        let mut lengths = vec![1.0; d * width];
        for k in 0..d {
            for dl in -(max_climb as isize)..=max_climb as isize {
                let s = slot(k, dl);
                offsets[s] = dl * cells as isize + lattice.offsets[k];
                lengths[s] = lattice.dir_len[k].hypot(dl as f64 * step / m_per_cell);
            }
        }
        let slots_of = |dirs: &[u8]| -> Vec<u8> {
            let mut out: Vec<u8> = dirs
                .iter()
                .flat_map(|&k| {
                    let c = climb[k as usize] as isize;
                    (-c..=c).map(move |dl| slot(k as usize, dl) as u8)
                })
                .collect();
            out.sort_unstable();
            out
        };
        let next = (0..d * width)
            .map(|s| slots_of(&lattice.turns[s % d]))
            .collect();
        let start_slots = slots_of(&lattice.start_dirs);
        let moves = (0..d * width)
            .map(|s| (s % d, (s / d) as isize - max_climb as isize))
            .collect();
        Colony3d {
            space,
            world,
            key,
            cells,
            d,
            width,
            max_climb,
            climb,
            moves,
            offsets,
            lengths,
            next,
            start_slots,
            m_per_cell,
            delta,
            flood: OnceLock::new(),
        }
    }

    /// Whether the colony's moves along heading `k` include the layer change `dl`.
    #[inline]
    fn next_has(&self, k: usize, dl: isize) -> bool {
        dl.unsigned_abs() <= self.climb[k]
    }

    /// The (cell, layer) of a node.
    #[inline]
    fn cell_layer(&self, node: usize) -> (usize, usize) {
        (node % self.cells, node / self.cells)
    }

    /// The straight 3D distance from a node to the target, cells.
    fn to_target(&self, cell: usize, layer: usize) -> f64 {
        let lattice = self.world.lattice();
        let (_, target) = self.space.end_cells();
        let dz = (self.space.layers.z(layer) - self.space.layers.z(self.space.target_layer))
            / self.m_per_cell;
        lattice.point(cell).dist(lattice.point(target)).hypot(dz)
    }

    /// The lowest layer allowed above each cell (its ground plus the clearance), or the
    /// layer count where none is.
    fn floors(&self) -> Vec<usize> {
        let lattice = self.world.lattice();
        let layers = &self.space.layers;
        (0..self.cells)
            .map(|c| {
                let p = lattice.point(c);
                let ground = self.space.ground_at(p);
                layers
                    .lowest_above(ground, self.space.clearance_m())
                    .unwrap_or(layers.count)
            })
            .collect()
    }
}

impl Colony3d<'_> {
    /// The (heading, layer change) of a slot.
    #[inline]
    fn slot_move(&self, slot: usize) -> (usize, isize) {
        self.moves[slot]
    }

    /// The slot of the move along heading `k` that changes layer by `dl` (`slot_move`'s inverse).
    #[inline]
    fn slot(&self, k: usize, dl: isize) -> usize {
        (dl + self.max_climb as isize) as usize * self.d + k
    }

    /// The layer a move along `slot` from layer `la` lands on, if the colony has that move there
    /// (the tests' reference; the weights' fill reads `weigh::SlotFacts`).
    #[cfg(test)]
    fn landing_layer(&self, la: usize, slot: usize) -> Option<usize> {
        let (k, dl) = self.slot_move(slot);
        let lb = la as isize + dl;
        (lb >= 0 && lb < self.space.layer_count() as isize && self.next_has(k, dl))
            .then_some(lb as usize)
    }
}

impl Waypoints for Colony3d<'_> {
    fn waypoint(&self, node: usize) -> Point {
        self.world.lattice().point(node % self.cells)
    }
}

/// The 3D lattice narrowed to the states over a corridor of cells, for the local improvement.
/// Its states are numbered compactly (the corridor's cells in ascending order, each with the
/// lattice's (layer, heading) states in their order), so that the search's arrays span the
/// corridor rather than the whole lattice (a 64 x 64 x 32-layer lattice has 2.1 M states, a
/// corridor a few per cent of them) while its ties, broken by the smaller state, fall as over
/// the whole lattice: the numbering keeps the lattice's order.
pub struct Corridor3d<'a> {
    colony: &'a Colony3d<'a>,
    /// Per map cell, its rank among the corridor's cells, or `u32::MAX` outside it.
    rank: Vec<u32>,
    /// The corridor's cells, ascending.
    cells: Vec<u32>,
    /// The lattice's layers and headings.
    nl: usize,
    d: usize,
    /// Per (rank, layer): the lattice's lower bound there (`Space3d::bound`), found once.
    bounds: Vec<f64>,
}

impl Corridor3d<'_> {
    /// The (cell, layer, heading) of a corridor state.
    #[inline]
    fn decode(&self, state: usize) -> (usize, usize, usize) {
        // states fit u32 (the lattice's do: `Space3d`'s limits), whose division is the faster
        let (s, d, nl) = (state as u32, self.d as u32, self.nl as u32);
        let (rest, k) = (s / d, s % d);
        let (rank, layer) = (rest / nl, rest % nl);
        (
            self.cells[rank as usize] as usize,
            layer as usize,
            k as usize,
        )
    }

    /// The corridor state at (cell, layer, heading); the cell is the corridor's.
    #[inline]
    fn encode(&self, cell: usize, layer: usize, k: usize) -> usize {
        (self.rank[cell] as usize * self.nl + layer) * self.d + k
    }

    /// Whether a map cell is the corridor's.
    #[inline]
    fn inside(&self, cell: usize) -> bool {
        self.rank[cell] != u32::MAX
    }

    /// The lattice's state of a corridor state.
    fn full(&self, state: usize) -> usize {
        let (cell, layer, k) = self.decode(state);
        (cell * self.nl + layer) * self.d + k
    }
}

impl StateSpace for Corridor3d<'_> {
    fn state_count(&self) -> usize {
        self.cells.len() * self.nl * self.d
    }
    fn start_states(&self, out: &mut Vec<(usize, f64)>) {
        let space = self.colony.space;
        space.start_moves(
            |c| self.inside(c),
            |c, l, k, cost| out.push((self.encode(c, l, k), cost)),
        );
    }
    #[inline]
    fn successors(&self, state: usize, out: &mut Vec<(usize, f64)>) {
        let space = self.colony.space;
        space.moves_from(
            self.decode(state),
            |c| self.inside(c),
            |c, l, k, cost| out.push((self.encode(c, l, k), cost)),
        );
    }
    #[inline]
    fn lower_bound(&self, state: usize) -> f64 {
        self.bounds[(state as u32 / self.d as u32) as usize]
    }
    fn start_lower_bound(&self) -> f64 {
        self.colony.space.start_lower_bound()
    }
    fn is_goal(&self, state: usize) -> bool {
        self.colony.space.is_goal(self.full(state))
    }
    fn start_waypoint(&self) -> Point {
        self.colony.space.start_waypoint()
    }
    fn waypoint(&self, state: usize) -> Point {
        StateSpace::waypoint(self.colony.space, self.full(state))
    }
}

impl Refinable for Colony3d<'_> {
    type Narrow<'b>
        = Corridor3d<'b>
    where
        Self: 'b;

    /// The route's 3D length in cells, as its slots' lengths add up.
    fn route_length(&self, route: &[usize]) -> f64 {
        let lattice = self.world.lattice();
        route
            .windows(2)
            .map(|w| {
                let ((a, la), (b, lb)) = (self.cell_layer(w[0]), self.cell_layer(w[1]));
                let dz = (lb as f64 - la as f64) * self.space.layers.step / self.m_per_cell;
                lattice.point(a).dist(lattice.point(b)).hypot(dz)
            })
            .sum()
    }

    fn around(&self, route: &[usize], radius: f64) -> Option<Corridor3d<'_>> {
        let cells: Vec<usize> = route.iter().map(|&n| n % self.cells).collect();
        let mut inside = vec![false; self.cells];
        for c in self.world.lattice.corridor(&cells, radius) {
            inside[c] = true;
        }
        let (start, target) = self.space.end_cells();
        if !(inside[start] && inside[target]) {
            return None;
        }
        let mut rank = vec![u32::MAX; self.cells];
        let mut kept = Vec::new();
        for (c, _) in inside.iter().enumerate().filter(|(_, i)| **i) {
            rank[c] = kept.len() as u32;
            kept.push(c as u32);
        }
        let nl = self.space.layer_count();
        let bounds = kept
            .iter()
            .flat_map(|&c| (0..nl).map(move |l| self.space.bound(c as usize, l)))
            .collect();
        Some(Corridor3d {
            colony: self,
            rank,
            cells: kept,
            nl,
            d: self.d,
            bounds,
        })
    }

    fn route_of(narrow: &Corridor3d<'_>, states: &[usize]) -> (Vec<usize>, f64) {
        let c = narrow.colony;
        let (start, _) = c.space.end_cells();
        let nodes: Vec<usize> = std::iter::once(c.space.start_layer * c.cells + start)
            .chain(states.iter().map(|&s| {
                let (cell, layer, _) = narrow.decode(s);
                layer * c.cells + cell
            }))
            .collect();
        let length = c.route_length(&nodes);
        (nodes, length)
    }
}

impl ColonySpace<SLOTS_3D> for Colony3d<'_> {
    fn node_count(&self) -> usize {
        self.cells * self.space.layer_count()
    }

    fn slot_count(&self) -> usize {
        self.d * self.width
    }

    fn slot_offset(&self, slot: usize) -> isize {
        self.offsets[slot]
    }

    fn slot_length(&self, slot: usize) -> f64 {
        self.lengths[slot]
    }

    fn next_slots(&self, slot: usize) -> &[u8] {
        &self.next[slot]
    }

    fn start_slots(&self) -> &[u8] {
        &self.start_slots
    }

    /// Heading-major: a slot's layer changes side by side, so that the turn set after a move
    /// (a few neighbouring headings, each with every layer change: 35 slots of 112) is one or
    /// two runs of the row, 3 or 4 cache lines of move weights rather than 7 or 8.
    fn slot_place(&self, slot: usize) -> usize {
        let (k, dl) = self.slot_move(slot);
        k * self.width + (dl + self.max_climb as isize) as usize
    }

    fn start_node(&self) -> usize {
        self.space.start_layer * self.cells + self.space.end_cells().0
    }

    fn target_node(&self) -> usize {
        self.space.target_layer * self.cells + self.space.end_cells().1
    }

    /// `check_params`: radar areas are always forbidden in 3D.
    fn check_params(&self, params: &AcoParams) -> Result<()> {
        check_params(params)
    }

    fn default_max_steps(&self) -> usize {
        let l = self.world.lattice();
        4 * (l.cols + l.rows)
    }

    /// The 3D distance field at the start node (`Flood3d`, made with the move weights).
    fn distance_to_go(&self, give_up: &dyn Fn() -> bool) -> Option<f64> {
        self.flood_kept(give_up, false)
            .map(|field| field.distances[self.start_node()])
    }

    fn move_weights(
        &self,
        params: &AcoParams,
        parallel: bool,
        budget: &Budget,
    ) -> Option<Vec<f32>> {
        let powers = Powers::of(params);
        let p_r = self.world.scenario().threat.detection_at_radius;
        let floors = self.floors();
        let step = self.space.layers.step;
        // the obstacle-aware heuristics read the 3D distance field, the others the straight line,
        // found once per node (not per move: its square root and `hypot` were most of the
        // weights' time)
        let field = self.flood_kept(&|| budget.spent().is_some(), parallel)?;
        let obstacle_aware = matches!(params.heuristic, Heuristic::Geodesic | Heuristic::Progress);
        let straight: Vec<f64> = if obstacle_aware {
            Vec::new()
        } else {
            (0..self.node_count())
                .map(|n| {
                    let (c, l) = self.cell_layer(n);
                    self.to_target(c, l)
                })
                .collect()
        };
        // the farthest node's straight distance, for the original heuristic only
        let d_max = if params.heuristic == Heuristic::Original {
            straight.iter().copied().fold(0.0, f64::max)
        } else {
            f64::NAN
        };
        // the height factor mu^delta by how many layers above the lowest allowed a move lands
        let height_factor: Vec<f64> = (0..self.space.layer_count())
            .map(|above| {
                let above_km = above as f64 * step / 1000.0;
                let mu = 1.0 / (1.0 + above_km);
                mu.powf(self.delta)
            })
            .collect();
        // the (node, heading) states from which the target can still be reached under the turn
        // limit, when dead ends are pruned (`space::moves::live_states`, as in 2D)
        let live = params
            .prune_dead_ends
            .then(|| live_states(&self.moves_over(&field.allowed), self.target_node()));
        let fill = weigh::Fill {
            field: &field,
            to_target: if obstacle_aware {
                &field.distances
            } else {
                &straight
            },
            live: live.as_deref(),
            floors: &floors,
            height_factor: &height_factor,
            powers,
            // lambda's term of a move no radar sees: lambda = 1 / (1 + 0) = 1
            unseen: powers.lambda_term(1.0),
            p_r,
            d_max,
        };
        let weights = self.fill_weights(params, &fill, parallel);
        (budget.spent().is_none()).then_some(weights)
    }

    /// Whether a sequence of the colony's moves under the turn limit leads from the start to
    /// the target (`proof`: the distance field first, then the (node, heading) search): false
    /// is a proof that no route exists.
    fn reachable(&self, _params: &AcoParams, give_up: &dyn Fn() -> bool) -> Option<bool> {
        self.reachable_with_turns(give_up)
    }

    /// The proof reads the distance field that the weights make first: beside them it would only
    /// wait, holding a thread of the pool that the field's masks can use.
    fn proof_beside_weights(&self) -> bool {
        false
    }

    fn cached<T: Any + Send + Sync + Footprint>(
        &self,
        key: &str,
        make: impl FnOnce() -> Option<T>,
    ) -> Option<Arc<T>> {
        World::cached(
            self.world,
            &format!("3D {} delta {:?}: {key}", self.key, self.delta),
            make,
        )
    }

    /// The layers folded: a cell's value is the sum over its layers'.
    fn pheromone_map(&self, per_node: Vec<f64>) -> Vec<f64> {
        let mut map = vec![0.0; self.cells];
        for (n, v) in per_node.iter().enumerate() {
            map[n % self.cells] += v;
        }
        map
    }

    fn altitude_m(&self, node: usize) -> Option<f64> {
        Some(self.space.layers.z(node / self.cells))
    }
}

/// The colony over the 3D lattice of a terrain scenario: refused in `weigh` radar mode (the 3D
/// lattice has no moves into a radar's sight to weigh).
pub fn check_params(params: &AcoParams) -> Result<()> {
    if params.radar == RadarMode::Weigh {
        return Err(Error::parameter(
            "radar",
            "over [terrain] the colony plans in 3D, where radar areas are where the radar sees \
             the route and are always forbidden: use radar = \"forbid\"",
        ));
    }
    Ok(())
}
