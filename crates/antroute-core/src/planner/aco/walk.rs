//! The ants' walks: lanes, walkers, the hand-out of ants to threads, and every ant's first move.

use super::colony::Colony;
use super::hops::{Hops, TurnSet};
use super::move_table::MoveTable;
use super::open_step::{open_step, uses_masks};
use super::params::{AntWalk, PheromoneOn, Variant};
use super::space::ColonySpace;
use super::step::{Spun, advance, read, step, wheel, write};
use super::streams::{ant_rng, iteration_key};
use super::trail::place_in;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Ants one thread walks at once under MAX-MIN, interleaved step by step. Its wheel is
/// branch-free (see `Colony::step`), so a step is one chain of dependent loads and arithmetic
/// (cell, weights, sum, spin, pick, next cell) that leaves the core waiting; the steps of another
/// ant are independent and fill that time. Measured on `paper-four-threats` (2.6 GHz Xeon), the
/// paper's budget per plan: with the first session's walk one lane 4.4 ms, two 3.4 ms, four
/// 3.7 ms (more lane state than registers); with the fixed-size wheel and the step's `View`,
/// two lanes 1.98-2.02 ms, three 1.68-1.70, four 1.63-1.70, five 1.66-1.69, six 1.71-1.73. On
/// 256 x 256 (200 ants x 100 iterations, one thread) two lanes 57 ms, four 43-45, five 41-45.
pub(crate) const LANES: usize = 4;

/// Hands out the ants of an iteration to the threads in chunks, so that a thread that finishes
/// early takes more; which thread walks an ant never changes its walk (its stream is its own, and
/// routes are gathered in ant order).
pub(super) struct Dispenser<'a> {
    pub(super) next: &'a std::sync::atomic::AtomicUsize,
    pub(super) ants: usize,
    pub(super) chunk: usize,
    /// The run's budget: once it is spent (the time limit, a stop), no more ants set out.
    pub(super) budget: Option<&'a crate::executor::Budget>,
}

impl Dispenser<'_> {
    /// The next chunk of ants, None when all are taken or the budget is spent.
    pub(super) fn take(&mut self) -> Option<std::ops::Range<usize>> {
        if self.budget.is_some_and(|b| b.spent().is_some()) {
            return None;
        }
        let start = self
            .next
            .fetch_add(self.chunk, std::sync::atomic::Ordering::Relaxed);
        (start < self.ants).then(|| start..(start + self.chunk).min(self.ants))
    }
}

/// The start of an ant: its stream after the first draw, and its first move (a slot of the
/// iteration's start wheel), None when the start has no open move.
#[derive(Clone)]
pub(super) struct Start {
    pub(super) ant: usize,
    pub(super) rng: Pcg64Mcg,
    pub(super) pick: Option<u8>,
}

/// The starts of the chunk of ants a walker is walking, prepared together (`Colony::next_start`):
/// an ant's seeding and first draw are a chain of dependent multiplications, and those of
/// different ants overlap when they are found in one loop.
pub(super) struct Starts {
    pub(super) starts: Vec<Start>,
    pub(super) taken: usize,
}

/// The walk of one ant in a lane. Written on every step, so aligned to cache lines of its own:
/// the lanes of two threads' walkers sit side by side on the heap, and sharing a line between
/// them made two threads hardly faster than one.
#[repr(align(128))]
pub(super) struct Lane {
    pub(super) ant: usize,
    pub(super) rng: Pcg64Mcg,
    pub(super) cell: usize,
    pub(super) prev: usize,
    pub(super) steps: u64,
    /// The stamp of the current walk in `visited`.
    pub(super) stamp: u32,
    /// What the lane's walks visited, for a tabu walk (a wander walk has neither), over the
    /// space's nodes with `margin` unused places on each side, node c at `margin + c`, so that a
    /// move of any slot from any node has a place to look at (`step`). For the 2D lattice's 16
    /// slots, visit stamps (a node is visited by the current walk if it holds `stamp`, so no
    /// walk clears it); for the spaces of many slots (`open_step::uses_masks`), one bit per
    /// place in `seen`, which a new walk clears along the last walk's path: the 3D lattice's
    /// 46,080 nodes take 184 KB of stamps a lane, which the 20 MB move table pushes out of the
    /// caches, and 6 KB of bits (`Lane::visited_at`).
    pub(super) visited: Vec<u32>,
    pub(super) seen: Vec<u64>,
    /// The nodes of the walk, `steps + 1` of them in use; sized for the longest walk.
    pub(super) path: Vec<u32>,
    /// The slot of each move, `steps` of them in use.
    pub(super) dirs: Vec<u8>,
    /// Set when a move failed `advance`'s check: never, by proof.
    pub(super) broken: bool,
    /// The length the walk covered, in its mask's units (`mask::StepMask`): kept by the masked
    /// walk only.
    pub(super) walked: f64,
}

impl Lane {
    /// A lane of a colony of slot width `D` for walks of at most `max_moves` moves on `cells`
    /// nodes, which remembers the nodes visited when `tabu` (a wander walk never reads them).
    pub(super) fn new<const D: usize>(
        cells: usize,
        margin: usize,
        max_moves: usize,
        tabu: bool,
    ) -> Self {
        let places = if tabu { cells + 2 * margin } else { 0 };
        let bits = uses_masks(D);
        Lane {
            ant: 0,
            rng: Pcg64Mcg::seed_from_u64(0),
            cell: 0,
            prev: 0,
            steps: 0,
            stamp: 0,
            visited: vec![0; if bits { 0 } else { places }],
            seen: vec![0; if bits { places.div_ceil(64) } else { 0 }],
            path: vec![0; max_moves + 1],
            dirs: vec![0; max_moves],
            broken: false,
            walked: 0.0,
        }
    }

    /// Whether the current walk visited place `i` (`margin` + a node, or that plus a slot's
    /// offset: see `visited`).
    ///
    /// # Safety
    /// A tabu walk's lane (made with `tabu` for the same `D`), and `i < cells + 2 margin`.
    #[inline(always)]
    pub(super) unsafe fn visited_at<const D: usize>(&self, i: usize) -> bool {
        // SAFETY: the lane has `cells + 2 margin` places (`new`), stamps for this `D` or bits
        // (64 to a word of `seen`), and the caller gives a place
        unsafe {
            if uses_masks(D) {
                read(&self.seen, i / 64) >> (i % 64) & 1 != 0
            } else {
                read(&self.visited, i) == self.stamp
            }
        }
    }

    /// Marks place `i` visited by the current walk.
    ///
    /// # Safety
    /// As `visited_at`.
    #[inline(always)]
    pub(super) unsafe fn visit<const D: usize>(&mut self, i: usize) {
        // SAFETY: as in `visited_at`
        unsafe {
            if uses_masks(D) {
                let word = read(&self.seen, i / 64) | 1 << (i % 64);
                write(&mut self.seen, i / 64, word);
            } else {
                write(&mut self.visited, i, self.stamp);
            }
        }
    }

    /// Forgets the visits of the lane's last walk (a tabu walk's lane, whose nodes are 'margin'
    /// places in): a new stamp, or the bits of the last walk's path cleared (its `steps + 1`
    /// nodes, the only ones it set: `Colony::start_lane`, `advance_along`).
    pub(super) fn forget_walk<const D: usize>(&mut self, margin: usize) {
        if uses_masks(D) {
            for &node in &self.path[..=self.steps as usize] {
                let i = margin + node as usize;
                self.seen[i / 64] &= !(1 << (i % 64));
            }
        } else {
            self.next_stamp();
        }
    }

    /// Takes a stamp the visit stamps do not hold yet for a new walk.
    pub(super) fn next_stamp(&mut self) {
        if self.stamp == u32::MAX {
            self.clear_stamps();
        }
        self.stamp += 1;
    }

    /// Clears the visit stamps, once in 4 billion walks.
    #[cold]
    #[inline(never)]
    pub(super) fn clear_stamps(&mut self) {
        self.visited.fill(0);
        self.stamp = 0;
    }
}

/// What the walks of one thread leave: the routes of the ants that arrived and the moves made.
pub(super) struct WalkLog {
    /// Routes of the arrived ants of the last block, the first `n_tours` (the colony puts all
    /// threads' routes in ant order).
    pub(super) tours: Vec<Tour>,
    pub(super) n_tours: usize,
    /// Moves made by the ants of the last block.
    pub(super) steps: u64,
}

/// Scratch of one thread: its lanes and what their walks left. Aligned to its own cache lines:
/// walkers of different threads sit side by side in one vector and are written on every walk
/// (without the alignment two threads shared a line and parallel walking ran 25 % slower).
#[repr(align(128))]
pub(super) struct Walker {
    pub(super) lanes: Vec<Lane>,
    pub(super) log: WalkLog,
    pub(super) starts: Starts,
}

impl Walker {
    /// A walker of `lanes` lanes (`Lane::new`).
    pub(super) fn new<const D: usize>(
        cells: usize,
        margin: usize,
        lanes: usize,
        max_moves: usize,
        tabu: bool,
    ) -> Self {
        Walker {
            lanes: (0..lanes)
                .map(|_| Lane::new::<D>(cells, margin, max_moves, tabu))
                .collect(),
            log: WalkLog {
                tours: Vec::new(),
                n_tours: 0,
                steps: 0,
            },
            starts: Starts {
                starts: Vec::new(),
                taken: 0,
            },
        }
    }
}

impl WalkLog {
    /// Records the end of `lane`'s walk: its moves, and its route if it `arrived`, whose length
    /// is the sum of its moves' lengths `len` in the order walked.
    pub(super) fn end_walk<const D: usize>(&mut self, lane: &Lane, arrived: bool, len: &[f64; D]) {
        self.steps += lane.steps;
        if !arrived {
            return;
        }
        if self.n_tours == self.tours.len() {
            self.tours.push(Tour {
                ant: 0,
                cells: Vec::new(),
                dirs: Vec::new(),
                length: 0.0,
            });
        }
        let tour = &mut self.tours[self.n_tours];
        tour.ant = lane.ant;
        let moves = lane.steps as usize;
        tour.cells.clear();
        tour.cells.extend_from_slice(&lane.path[..=moves]);
        tour.dirs.clear();
        tour.dirs.extend_from_slice(&lane.dirs[..moves]);
        tour.length = tour.dirs.iter().map(|&k| len[k as usize]).sum();
        self.n_tours += 1;
    }
}

impl<const D: usize> View<'_, D> {
    /// The weight of the move along `slot` from `node` (`MoveTable::weight`), checked: for the
    /// cold paths of the walk.
    pub(super) fn weight(&self, node: usize, slot: usize) -> f32 {
        self.weights[node * self.dirs + self.hops.place_of[slot] as usize]
    }

    /// The stored tau^alpha of trail slot `slot` (lazy fills included), checked: for the cold
    /// paths of the walk.
    pub(super) fn stored_alpha_at(&self, slot: usize) -> f64 {
        // lazy fills come in blocks of a node's slots (`Colony::new`)
        let block = if self.fresh.is_empty() { 0 } else { self.dirs };
        if block > 0 && self.fresh[slot / block] != self.generation {
            self.fill_alpha
        } else {
            self.stored_alpha[place_in(self.rows, block, slot)]
        }
    }
}

/// The roulette wheel of the first move of an iteration's ants (`Colony::start_wheel`) and the
/// key of their random streams: written once per iteration, read by every thread's walks, on
/// cache lines of its own.
#[derive(Clone, Copy)]
#[repr(align(128))]
pub(super) struct StartWheel<const D: usize> {
    pub(super) cumulative: [f64; D],
    pub(super) total: f64,
    pub(super) key: u64,
}

/// What a step reads, taken out of the colony once per block of walks, so that the loop holds
/// plain slices and numbers instead of following the colony's pointers on every step.
#[derive(Clone, Copy)]
pub(super) struct View<'a, const D: usize> {
    pub(super) weights: &'a [f32],
    /// The trail's stored tau^alpha, with its scale and floor (`Trail`).
    pub(super) stored_alpha: &'a [f64],
    pub(super) scale_alpha: f64,
    pub(super) lo_alpha: f64,
    /// The trail's lazy fills (`Trail::block`; per move, by node): a node whose stamp in `fresh`
    /// is not `generation` holds `fill_alpha` in every slot; `fresh` is empty without them.
    pub(super) fresh: &'a [u32],
    /// A written node's row in `stored_alpha` (`Trail::rows`): its slot k at row x dirs + k.
    pub(super) rows: &'a [u32],
    pub(super) generation: u32,
    pub(super) fill_alpha: f64,
    pub(super) hops: &'a Hops<D>,
    /// The move table's open masks (`MoveTable::open`).
    pub(super) open: &'a [u128],
    pub(super) dirs: usize,
    pub(super) margin: usize,
    pub(super) target: usize,
    pub(super) max_steps: u64,
    /// The space's nodes, and the most moves a lane has room for (`advance`).
    pub(super) cells: usize,
    pub(super) max_moves: u64,
}

/// What the walks of a colony read and nothing writes while it runs, on cache lines of its
/// own: the helper threads keep it in their caches while the colony's bookkeeping, which changes
/// every iteration, sits beside it (sharing lines with it made every iteration of a helper start
/// with cache misses).
#[repr(align(128))]
pub(super) struct Walk<const D: usize> {
    pub(super) seed: u64,
    pub(super) start: usize,
    pub(super) target: usize,
    pub(super) max_steps: usize,
    pub(super) dirs: usize,
    /// Unused visit slots on each side of a lane's nodes: the largest index offset of a move.
    pub(super) margin: usize,
    /// The space's nodes, and the moves a lane has room for: min(max_steps, nodes - 1).
    pub(super) cells: usize,
    pub(super) max_moves: usize,
    /// eta^beta * lambda^gamma of each (node, slot) move; 0 where the move is not allowed.
    pub(super) weights: std::sync::Arc<MoveTable>,
    pub(super) hops: Hops<D>,
}

/// A route an ant walked: its nodes and the slot of each move.
pub(super) struct Tour {
    pub(super) ant: usize,
    pub(super) cells: Vec<u32>,
    pub(super) dirs: Vec<u8>,
    pub(super) length: f64,
}

impl Clone for Tour {
    fn clone(&self) -> Self {
        Tour {
            ant: self.ant,
            cells: self.cells.clone(),
            dirs: self.dirs.clone(),
            length: self.length,
        }
    }

    /// Copies into the buffers already held (the colony gathers its routes into reused tours).
    fn clone_from(&mut self, source: &Self) {
        self.ant = source.ant;
        self.cells.clone_from(&source.cells);
        self.dirs.clone_from(&source.dirs);
        self.length = source.length;
    }
}

impl<S: ColonySpace<D>, const D: usize> Colony<'_, S, D> {
    /// Walks the ants of `ants` on one walker, leaving the moves made and the routes of the
    /// ants that arrived in it.
    pub(super) fn walk_block(&self, walker: &mut Walker, ants: &mut Dispenser) {
        if let Some(mask) = self.mask.as_deref() {
            return self.walk_block_masked(mask, walker, ants);
        }
        match self.params.walk {
            AntWalk::Tabu => self.walk_block_as::<false>(walker, ants),
            AntWalk::Wander => self.walk_block_as::<true>(walker, ants),
        }
    }

    /// `walk_block` for one walk (`WANDER`: revisits allowed, see `AntWalk`).
    fn walk_block_as<const WANDER: bool>(&self, walker: &mut Walker, ants: &mut Dispenser) {
        macro_rules! widths {
            ($m:literal, $s:literal, $l:expr) => {
                match self.walk.hops.uniform {
                    3 => self.walk_block_with::<WANDER, $m, $s, 3, $l>(walker, ants),
                    5 => self.walk_block_with::<WANDER, $m, $s, 5, $l>(walker, ants),
                    _ => self.walk_block_with::<WANDER, $m, $s, 0, $l>(walker, ants),
                }
            };
        }
        match (
            self.params.pheromone,
            self.params.variant,
            walker.lanes.len(),
        ) {
            (PheromoneOn::Cell, Variant::Paper, _) => widths!(false, true, 1),
            (PheromoneOn::Move, Variant::Paper, _) => widths!(true, true, 1),
            (PheromoneOn::Cell, Variant::Mmas, LANES) => widths!(false, false, LANES),
            (PheromoneOn::Move, Variant::Mmas, LANES) => widths!(true, false, LANES),
            (PheromoneOn::Cell, Variant::Mmas, _) => widths!(false, false, 1),
            (PheromoneOn::Move, Variant::Mmas, _) => widths!(true, false, 1),
        }
    }

    /// The walks for one walk (`WANDER`), pheromone layout (`MOVE`: per move, else per cell), wheel
    /// (`SPECULATE`, see `step`), number of successors after the first move (`N`, 0: any) and
    /// number of lanes (`L`, at most the walker's), so that the hot loop has no branch on them.
    /// The lanes take a step each in turn; a lane whose ant stops takes the next ant of the block.
    pub(super) fn walk_block_with<
        const WANDER: bool,
        const MOVE: bool,
        const SPECULATE: bool,
        const N: usize,
        const L: usize,
    >(
        &self,
        walker: &mut Walker,
        ants: &mut Dispenser,
    ) {
        let view = self.view();
        let Walker { lanes, log, starts } = walker;
        starts.starts.clear();
        starts.taken = 0;
        log.steps = 0;
        log.n_tours = 0;
        let lanes: &mut [Lane; L] = (&mut lanes[..L]).try_into().expect("L lanes");
        // the lanes that hold a walk
        let mut live = [false; L];
        let mut active = 0;
        for (lane, live) in lanes.iter_mut().zip(&mut live) {
            if self.launch::<WANDER>(lane, log, starts, ants) {
                *live = true;
                active += 1;
            }
        }
        // D is a constant: one of the two is compiled in
        let step_lane = |lane: &mut Lane| {
            if uses_masks(D) {
                open_step::<WANDER, MOVE, SPECULATE, D>(&view, lane)
            } else {
                step::<WANDER, MOVE, SPECULATE, N, D>(&view, lane)
            }
        };
        // While every lane holds a walk (all but the block's last few walks), the lanes step
        // without asking whether they do; the first lane whose block has no ant left ends the
        // round, and the rest step as below. Which lane walks an ant, and in what order the
        // lanes step, changes nothing: an ant's walk depends on its stream and the trail alone,
        // and its route is gathered by its ant number (`Colony::next_iter`).
        'all: while active == L {
            for (lane, live) in lanes.iter_mut().zip(&mut live) {
                let Some(arrived) = step_lane(lane) else {
                    continue;
                };
                log.end_walk(lane, arrived, &self.walk.hops.len);
                if !self.launch::<WANDER>(lane, log, starts, ants) {
                    *live = false;
                    active -= 1;
                    break 'all;
                }
            }
        }
        while active > 0 {
            for (lane, live) in lanes.iter_mut().zip(&mut live) {
                if !*live {
                    continue;
                }
                let Some(arrived) = step_lane(lane) else {
                    continue;
                };
                log.end_walk(lane, arrived, &self.walk.hops.len);
                if !self.launch::<WANDER>(lane, log, starts, ants) {
                    *live = false;
                    active -= 1;
                }
            }
        }
    }

    /// Starts the next ant of the block in `lane` and makes its first move (from the start's
    /// set of headings); an ant whose walk ends on that move is recorded and the next one taken.
    /// False when the block has no ant left.
    pub(super) fn launch<const WANDER: bool>(
        &self,
        lane: &mut Lane,
        log: &mut WalkLog,
        starts: &mut Starts,
        ants: &mut Dispenser,
    ) -> bool {
        let turns = &self.walk.hops.first;
        while let Some(start) = self.next_start(starts, ants) {
            self.start_lane::<WANDER>(lane, start);
            let end = match start.pick {
                // a View of its own: taking the walk's by reference (its address passed out of
                // the walk loop) made the paper variant 7 % slower
                Some(pick) => advance::<WANDER, D>(&self.view(), lane, turns, pick as usize),
                None => Some(false),
            };
            match end {
                None => return true,
                Some(arrived) => log.end_walk(lane, arrived, &self.walk.hops.len),
            }
        }
        false
    }

    /// The start of the next ant of the block: the next of `starts`, or of the next chunk of
    /// ants, whose streams and first moves are found here in one loop. The pick is that of `step`
    /// over the start wheel (its cumulative sums never decrease: the first above the spin,
    /// bisected).
    #[inline]
    pub(super) fn next_start<'s>(
        &self,
        starts: &'s mut Starts,
        ants: &mut Dispenser,
    ) -> Option<&'s Start> {
        if starts.taken == starts.starts.len() && !self.next_chunk(starts, ants) {
            return None;
        }
        starts.taken += 1;
        starts.starts.get(starts.taken - 1)
    }

    /// Prepares the starts of the next chunk of ants (`next_start`); false when the block has
    /// none left. Once per chunk, so kept out of the start of every ant.
    #[inline(never)]
    pub(super) fn next_chunk(&self, starts: &mut Starts, ants: &mut Dispenser) -> bool {
        let Some(chunk) = ants.take() else {
            return false;
        };
        let start_wheel = &self.start_wheel;
        let turns = &self.walk.hops.first;
        starts.starts.clear();
        starts.starts.extend(chunk.map(|ant| {
            let mut rng = ant_rng(start_wheel.key, ant);
            // counting the cumulative sums at most the spin finds the slot bisection found
            let pick = match wheel::<false, D>(
                &start_wheel.cumulative,
                turns.len,
                start_wheel.total,
                &mut rng,
            ) {
                Spun::Slot(pick) => Some(pick as u8),
                Spun::Empty => None,
                Spun::Degenerate => self.uniform_start(turns, &mut rng),
            };
            Start { ant, rng, pick }
        }));
        starts.taken = 0;
        true
    }

    /// The fallback of a `Degenerate` start wheel (see `wheel`): a uniform draw among the
    /// start's open moves (only the start is visited, and no move lands on it).
    #[cold]
    #[inline(never)]
    pub(super) fn uniform_start(&self, turns: &TurnSet<D>, rng: &mut Pcg64Mcg) -> Option<u8> {
        let open: Vec<usize> = (0..turns.len)
            .filter(|&i| {
                let start = self.walk.start;
                self.walk.weights.weight(start, turns.dirs[i] as usize) != 0.0
                    && !self.masked(start, (start as isize + turns.offsets[i]) as usize, 0.0)
            })
            .collect();
        (!open.is_empty()).then(|| open[rng.random_range(0..open.len())] as u8)
    }

    /// Puts the ant of `start` at the start in `lane` (marked visited, for a tabu walk).
    pub(super) fn start_lane<const WANDER: bool>(&self, lane: &mut Lane, start: &Start) {
        if !WANDER {
            lane.forget_walk::<D>(self.walk.margin);
        }
        lane.ant = start.ant;
        lane.rng = start.rng.clone();
        lane.cell = self.walk.start;
        // no move yet: `launch` makes the first from the start's slots before any `step` reads
        // `prev` (a slot, below `D`)
        lane.prev = 0;
        lane.steps = 0;
        lane.path[0] = self.walk.start as u32;
        if !WANDER {
            // SAFETY: a tabu walk's lane of this colony (`Colony::new`), and the start is a node
            // (`check_space`)
            unsafe { lane.visit::<D>(self.walk.margin + self.walk.start) };
        }
    }

    /// What a step reads (`View`).
    pub(super) fn view(&self) -> View<'_, D> {
        View {
            weights: &self.walk.weights.weights,
            stored_alpha: &self.trail.stored_alpha,
            scale_alpha: self.trail.scale_alpha,
            lo_alpha: self.trail.lo_alpha,
            fresh: &self.trail.fresh,
            rows: &self.trail.rows,
            generation: self.trail.generation,
            fill_alpha: self.trail.fill_alpha,
            hops: &self.walk.hops,
            open: &self.walk.weights.open,
            dirs: self.walk.dirs,
            margin: self.walk.margin,
            target: self.walk.target,
            max_steps: self.walk.max_steps as u64,
            cells: self.walk.cells,
            max_moves: self.walk.max_moves as u64,
        }
    }

    /// The wheel of every ant's first move in this iteration (and the key of their streams): all
    /// start on the start node with the start's slots, and only the start is visited, which
    /// no move lands on. Its slots and sums are those `step` would build, in the same order, so
    /// the pick is the same.
    pub(super) fn start_wheel(&self) -> StartWheel<D> {
        let turns = &self.walk.hops.first;
        let mut wheel = StartWheel {
            cumulative: [0.0; D],
            total: 0.0,
            key: iteration_key(self.walk.seed, self.iteration),
        };
        for i in 0..turns.len {
            let k = turns.dirs[i] as usize;
            let w = self.walk.weights.weight(self.walk.start, k);
            // on the nodes: a move of non-zero weight lands on them (`MoveTable`); a mask
            // (`mask`) may refuse it at the departure
            let next = (self.walk.start as isize + turns.offsets[i]) as usize;
            if w != 0.0 && !self.masked(self.walk.start, next, 0.0) {
                let slot = self.slot(self.walk.start, k as u8, next);
                wheel.total += f64::from(w) * self.trail.weight(slot);
            }
            wheel.cumulative[i] = wheel.total;
        }
        wheel
    }
}
