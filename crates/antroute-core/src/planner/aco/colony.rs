//! The colony solver: its state, one iteration, restarts, and reading the route off the pheromone.

use super::PARALLEL_MIN_CELLS;
use super::hops::Hops;
use super::move_table::MoveTable;
use super::params::{AcoParams, AntWalk, PheromoneOn, Variant};
use super::refine::{refine, refine_each};
use super::space::ColonySpace;
use super::trail::Trail;
use super::walk::{Dispenser, LANES, StartWheel, Tour, Walk, Walker};
use crate::executor::team::Team;
use crate::executor::{
    Budget, IterationStats, IterativeSolver, Observer, RouteView, Termination, beside,
};
use crate::geom::Point;
use crate::planner::{ColonyReport, Outcome, PathSource};
use std::time::{Duration, Instant};

/// The colony's state between iterations, over the space `S` of slot width `D`.
pub struct Colony<'w, S: ColonySpace<D>, const D: usize> {
    pub(super) space: &'w S,
    pub(super) params: AcoParams,
    /// What the walks read, on cache lines of its own.
    pub(super) walk: Walk<D>,
    /// The wheel of this iteration's first moves.
    pub(super) start_wheel: StartWheel<D>,
    /// Pheromone per cell or per move (`PheromoneOn`).
    pub(super) trail: Trail,
    pub(super) decay_alpha: f64,
    pub(super) delta: Vec<f64>,
    pub(super) touched: Vec<u32>,
    /// The ants that arrived in the current iteration, in ant order: (walker, index) of each
    /// one's route in its walker's log, where the routes stay (gathering them is not copying).
    pub(super) arrived: Vec<(u32, u32)>,
    /// The place among `arrived` of the iteration's shortest route, for the observer.
    pub(super) iteration_best: Option<usize>,
    pub(super) iteration: usize,
    pub(super) best: Option<Tour>,
    pub(super) improved_at: usize,
    /// The shortest route of the current restart epoch, and those of the epochs before (each
    /// improved when its epoch ended): the candidates of the local improvement, which may lie
    /// round different radars.
    pub(super) epoch_best: Option<Tour>,
    pub(super) archive: Vec<Archived>,
    /// The (route, length) pairs whose improvement round found nothing shorter (`refine`).
    pub(super) settled: Vec<(Vec<usize>, u64)>,
    /// The longest improvement of one epoch's route so far: what the final improvement of two
    /// routes is expected to take (`reserve`).
    pub(super) longest_refine: Option<Duration>,
    /// The run's time limit and stop flag, which the local improvement heeds: None improves
    /// every route to the end.
    pub(super) budget: Option<&'w Budget>,
    pub(super) steps_total: u64,
    pub(super) restarts: usize,
    pub(super) per_iteration: Vec<IterationStats>,
    /// The helpers that walk ants beside this thread; None walks them all on this thread.
    pub(super) team: Option<std::sync::Arc<Team>>,
    /// One scratch per thread.
    pub(super) walkers: Vec<Walker>,
    /// Whether a walk failed `advance`'s check (impossible, by proof): the plan fails.
    pub(super) broken: bool,
    /// `wander`: the shortest route (`simple_route`) of every walk that arrived so far, with its
    /// length: the best ant's route, where the best walk (which ranks walks, loops included, as
    /// eq. 7 does) may have none.
    pub(super) best_route: Option<(Vec<u32>, f64)>,
    /// Whether the trail was handed in (`warm_start`): the first best route then sets the
    /// MAX-MIN bounds without filling the trail with tau_max.
    pub(super) warm: bool,
    /// What the walks must keep clear of besides the move weights (a fleet member's colony:
    /// the other members' timed routes); None walks today's walk (`mask`).
    pub(super) mask: Option<Box<dyn super::mask::StepMask + 'w>>,
}

impl<'w, S: ColonySpace<D>, const D: usize> Colony<'w, S, D> {
    /// A colony of `threads` walkers over `space` (which `check_space` passed) and its move
    /// weights `weights` (checked for it: `MoveTable::check_fits`), whose helper threads (with
    /// `threads` > 1) are `team`.
    pub(super) fn new(
        space: &'w S,
        params: AcoParams,
        seed: u64,
        threads: usize,
        weights: std::sync::Arc<MoveTable>,
        team: Option<std::sync::Arc<Team>>,
    ) -> Self {
        let cells = space.node_count();
        let dirs = space.slot_count();
        let max_steps = params.max_steps_on(space.default_max_steps());
        let slots = match params.pheromone {
            PheromoneOn::Cell => cells,
            PheromoneOn::Move => cells * dirs,
        };
        let lanes = match params.variant {
            Variant::Paper => 1,
            Variant::Mmas => LANES,
        }
        .min(params.ants.div_ceil(threads));
        // a walk ends at the step limit; a tabu walk never revisits a node, and only it needs
        // the visit stamps
        let wander = params.walk == AntWalk::Wander;
        let max_moves = if wander {
            max_steps
        } else {
            max_steps.min(cells - 1)
        };
        let margin = (0..dirs)
            .map(|k| space.slot_offset(k).unsigned_abs())
            .max()
            .unwrap_or(0);
        let walkers = (0..threads)
            .map(|_| Walker::new::<D>(cells, margin, lanes, max_moves, !wander))
            .collect();
        // the 3D lattice's trail of a slot per move is nodes x 112 slots (41 MB twice on
        // terrain-ridge), filled twice a plan (tau0, then tau_max at the first best route), while
        // the ants' deposits reach a few thousand nodes: its fills are lazy, by node, and it
        // keeps rows only for the nodes written (`Trail::rows`)
        let block = match params.pheromone {
            PheromoneOn::Move if super::open_step::uses_masks(D) => dirs,
            _ => 0,
        };
        let trail = Trail::new(slots, block, params.tau0, params.alpha, team.as_deref());
        let hops = Hops::new(space, &weights.place);
        Colony {
            walk: Walk {
                seed,
                start: space.start_node(),
                target: space.target_node(),
                max_steps,
                dirs,
                margin,
                cells,
                max_moves,
                weights,
                hops,
            },
            start_wheel: StartWheel {
                cumulative: [0.0; D],
                total: 0.0,
                key: 0,
            },
            team,
            walkers,
            space,
            decay_alpha: (1.0 - params.rho).powf(params.alpha),
            trail,
            // only the paper's rule sums deposits per slot
            delta: match params.variant {
                Variant::Paper => vec![0.0; slots],
                Variant::Mmas => Vec::new(),
            },
            touched: Vec::new(),
            arrived: Vec::new(),
            iteration_best: None,
            iteration: 0,
            best: None,
            improved_at: 0,
            epoch_best: None,
            archive: Vec::new(),
            settled: Vec::new(),
            longest_refine: None,
            budget: None,
            steps_total: 0,
            restarts: 0,
            per_iteration: Vec::new(),
            broken: false,
            best_route: None,
            warm: false,
            mask: None,
            params,
        }
    }

    /// Starts from the pheromone `values` (one true value per slot, as `trail_values` gave
    /// them), instead of tau0.
    pub(super) fn warm_start(&mut self, values: &[f64]) -> crate::error::Result<()> {
        if values.len() != self.trail.slots {
            return Err(crate::error::Error::Internal(format!(
                "a warm trail of {} slots for a colony of {}",
                values.len(),
                self.trail.slots
            )));
        }
        self.trail.load(values);
        self.warm = true;
        Ok(())
    }

    /// The true pheromone of every slot.
    pub(super) fn trail_values(&self) -> Vec<f64> {
        (0..self.trail.slots).map(|i| self.trail.value(i)).collect()
    }

    /// Index of the pheromone a move from node `cell` along slot `k` to `next` reads and
    /// reinforces.
    #[inline]
    pub(super) fn slot(&self, cell: usize, k: u8, next: usize) -> usize {
        match self.params.pheromone {
            PheromoneOn::Cell => next,
            PheromoneOn::Move => cell * self.walk.dirs + k as usize,
        }
    }

    /// Follows the highest pheromone from the start over the allowed moves; None where the
    /// trail dead-ends or runs past the step limit (it cannot revisit a node, so a loop ends so).
    pub(super) fn pheromone_route(&self) -> Option<Vec<u32>> {
        let hops = &self.walk.hops;
        let weights = &self.walk.weights;
        let mut visited = vec![false; self.walk.cells];
        let (mut cell, mut turns) = (self.walk.start, &hops.first);
        visited[cell] = true;
        let mut path = vec![cell as u32];
        for _ in 0..self.walk.max_steps {
            let mut best: Option<(u8, usize, f64)> = None;
            for (&k, &offset) in turns.dirs[..turns.len].iter().zip(&turns.offsets) {
                if weights.weight(cell, k as usize) == 0.0 {
                    continue;
                }
                // a node: a move of non-zero weight lands on one (`MoveTable`)
                let next = (cell as isize + offset) as usize;
                if visited[next] {
                    continue;
                }
                let t = self.trail.value(self.slot(cell, k, next));
                if best.is_none_or(|(_, _, b)| t > b) {
                    best = Some((k, next, t));
                }
            }
            let (k, next, _) = best?;
            visited[next] = true;
            path.push(next as u32);
            (cell, turns) = (next, &hops.turns[k as usize]);
            if cell == self.walk.target {
                return Some(path);
            }
        }
        None
    }

    /// The route an ant's walk gives: a tabu walk's nodes as walked; a wander walk's with every
    /// loop cut out (each node, from the start on, is followed by what followed its last visit),
    /// None when the cut walk turns beyond the turn limit somewhere (where a loop was cut, or
    /// where the ant turned on the spot): a route never revisits a node and keeps the turn limit.
    /// With its length (the sum of its moves'; a space that `costs_by_node` gives its cost).
    pub(super) fn simple_route(&self, tour: &Tour) -> Option<(Vec<u32>, f64)> {
        if self.params.walk == AntWalk::Tabu {
            return Some((tour.cells.clone(), tour.length));
        }
        let mut last = std::collections::HashMap::with_capacity(tour.cells.len());
        for (i, &c) in tour.cells.iter().enumerate() {
            last.insert(c, i);
        }
        let hops = &self.walk.hops;
        let (mut cells, mut i) = (vec![tour.cells[0]], last[&tour.cells[0]]);
        let (mut allowed, mut length) = (&hops.first, 0.0);
        let mut dirs = Vec::new();
        while i + 1 < tour.cells.len() {
            let k = tour.dirs[i];
            if !allowed.dirs[..allowed.len].contains(&k) {
                return None;
            }
            allowed = &hops.turns[k as usize];
            length += hops.len[k as usize];
            dirs.push(k);
            i = last[&tour.cells[i + 1]];
            cells.push(tour.cells[i]);
        }
        if self.space.costs_by_node() {
            length = self.space.tour_cost(&cells, &dirs);
        }
        Some((cells, length))
    }

    /// Pheromone for the map: per node, its value or the sum over its outgoing moves, made the
    /// map's by the space (`ColonySpace::pheromone_map`).
    pub(super) fn pheromone_map(&self) -> Vec<f64> {
        let cells = self.walk.cells;
        let mut map = vec![0.0; cells];
        // a node not written since the last lazy fill: all its moves hold the fill's value,
        // summed once here in the same order
        let fill = self.trail.fill_value();
        let stale_sum: f64 = (0..self.walk.dirs).map(|_| fill).sum();
        // the cells from `first` on
        let fill = |part: &mut [f64], first: usize| {
            for (c, v) in (first..).zip(part.iter_mut()) {
                *v = match self.params.pheromone {
                    PheromoneOn::Cell => self.trail.value(c),
                    // summed in direction order, as over the values of the cell's moves
                    PheromoneOn::Move if self.trail.stale_block(c) => stale_sum,
                    PheromoneOn::Move => (c * self.walk.dirs..(c + 1) * self.walk.dirs)
                        .map(|i| self.trail.value(i))
                        .sum(),
                };
            }
        };
        match &self.team {
            Some(team) if cells >= PARALLEL_MIN_CELLS => {
                let (chunk, mut parts) = team.shares(&mut map);
                team.run(&fill, &mut parts, |fill, part, i| fill(part, i * chunk));
            }
            _ => fill(&mut map, 0),
        }
        self.space.pheromone_map(map)
    }

    /// `refine_each` of `routes` under the run's budget: on a large map beside this thread,
    /// which keeps asking `observer` whether to stop (Ctrl-C), as the set-up does.
    fn improve(&self, routes: Vec<Vec<usize>>, observer: &mut dyn Observer) -> Vec<Vec<usize>> {
        let (space, team, budget) = (self.space, self.team.as_deref(), self.budget);
        let work = move || refine_each(space, routes, team, &|| spent(budget));
        match budget {
            Some(budget) if self.walk.cells >= PARALLEL_MIN_CELLS => beside(work, observer, budget),
            _ => work(),
        }
    }

    /// Keeps the shortest route of the restart epoch that just ended, improved now (with
    /// `refine`), so that the improvements of a long run fall within its time limit instead
    /// of all after it, and the final one has two routes left.
    fn archive_epoch(&mut self) {
        let Some(tour) = self.epoch_best.take() else {
            return;
        };
        if !self.params.refine || self.archive.iter().any(|a| a.cells == tour.cells) {
            return;
        }
        let started = Instant::now();
        let budget = self.budget;
        let improved = self.simple_route(&tour).map(|(simple, _)| {
            let mut route: Vec<usize> = simple.iter().map(|&c| c as usize).collect();
            refine(self.space, &mut route, &mut self.settled, &|| spent(budget));
            route
        });
        let took = started.elapsed();
        self.longest_refine = Some(self.longest_refine.map_or(took, |l| l.max(took)));
        self.archive.push(Archived {
            cells: tour.cells,
            improved,
        });
    }

    /// Ends the run: the route (improved, with `refine`, within the budget; `observer` is asked
    /// whether to stop meanwhile), its figures and the pheromone map.
    pub(super) fn finish(
        self,
        termination: Termination,
        threads: usize,
        observer: &mut dyn Observer,
    ) -> Outcome {
        let space = self.space;
        let length_of = |nodes: &[u32]| -> f64 {
            space.route_length(&nodes.iter().map(|&c| c as usize).collect::<Vec<_>>())
        };
        let best_route = match self.params.walk {
            AntWalk::Tabu => self.best.as_ref().map(|b| b.cells.clone()),
            AntWalk::Wander => self.best_route.as_ref().map(|(r, _)| r.clone()),
        };
        let (colony_route, source) = match (self.pheromone_route(), best_route) {
            (Some(p), _) => (Some(p), Some(PathSource::Pheromone)),
            (None, Some(best)) => (Some(best), Some(PathSource::BestAnt)),
            (None, None) => (None, None),
        };
        let colony_length = colony_route.as_deref().map(length_of);
        let to_cells = |r: &[u32]| -> Vec<usize> { r.iter().map(|&c| c as usize).collect() };
        let mut route: Option<Vec<usize>> = colony_route.as_deref().map(to_cells);
        if self.params.refine
            && let Some(r) = route.as_mut()
        {
            // improve the colony's route and the best route of the last restart epoch (those of
            // the epochs before were improved when their epoch ended: `archive_epoch`); keep the
            // shortest result (the colony's own on a tie, then the epochs' in order). A route
            // refined before would give the same result again, which only a shorter one
            // replaces: it is skipped. Each route's improvement is a function of the route
            // alone, so the team shares them out (`refine_each`) and the choice below is the
            // same on any number of threads.
            let colony_cells = colony_route.as_deref().unwrap_or_default();
            let mut routes = vec![r.clone()];
            if let Some(tour) = &self.epoch_best
                && tour.cells != colony_cells
                && !self.archive.iter().any(|a| a.cells == tour.cells)
                && let Some((simple, _)) = self.simple_route(tour)
            {
                routes.push(to_cells(&simple));
            }
            let mut improved = self.improve(routes, observer).into_iter();
            *r = improved.next().expect("the colony's own route");
            let last_epoch = improved.next();
            let epochs = self
                .archive
                .iter()
                .filter(|a| a.cells != colony_cells)
                .filter_map(|a| a.improved.clone());
            let mut best_len = length_of(&r.iter().map(|&c| c as u32).collect::<Vec<_>>());
            for candidate in epochs.chain(last_epoch) {
                let l = length_of(&candidate.iter().map(|&c| c as u32).collect::<Vec<_>>());
                if l < best_len - 1e-9 {
                    (*r, best_len) = (candidate, l);
                }
            }
        }
        let refined_length = route
            .as_ref()
            .map(|r| r.iter().map(|&c| c as u32).collect::<Vec<_>>())
            .map(|r| length_of(&r));
        let points: Option<Vec<Point>> = route
            .as_ref()
            .map(|nodes| nodes.iter().map(|&c| space.waypoint(c)).collect());
        let altitudes_m: Option<Vec<f64>> = route
            .as_ref()
            .and_then(|nodes| nodes.iter().map(|&c| space.altitude_m(c)).collect());
        let steps_first_iteration = self.per_iteration.first().map_or(0, |s| s.steps);
        Outcome {
            route: points,
            termination: None,
            parameters: serde_json::to_value(&self.params).expect("parameters serialise"),
            colony: Some(ColonyReport {
                path_source: source,
                colony_length_cells: colony_length,
                refined_length_cells: refined_length.filter(|_| self.params.refine),
                restarts: self.restarts,
                steps_total: self.steps_total,
                steps_first_iteration,
                iterations: self.iteration,
                ants: self.params.ants,
                termination,
                threads,
                per_iteration: self.per_iteration.clone(),
                warnings: Vec::new(),
            }),
            pheromone: Some(self.pheromone_map()),
            altitudes_m,
        }
    }
}

impl<S: ColonySpace<D>, const D: usize> IterativeSolver for Colony<'_, S, D> {
    fn next_iter(&mut self) -> IterationStats {
        let ants = self.params.ants;
        self.start_wheel = self.start_wheel();
        let mut walkers = std::mem::take(&mut self.walkers);
        let next = std::sync::atomic::AtomicUsize::new(0);
        match self.team.clone() {
            // the threads take ants in chunks, each walker with its own scratch; every ant has its
            // own random stream and the routes are gathered in ant order: the same result for any
            // number of threads
            Some(team) => {
                let chunk = (ants / (8 * walkers.len())).clamp(1, 16);
                team.run(&*self, &mut walkers, |this, walker, _| {
                    let mut dispenser = Dispenser {
                        next: &next,
                        ants,
                        chunk,
                        budget: this.budget,
                    };
                    this.walk_block(walker, &mut dispenser)
                });
                // the pace of the team's walks against that of this thread's alone, in ant
                // steps: while the helpers lag, the next rounds run alone
                let all = walkers.iter().map(|w| w.log.steps).sum();
                team.judge(all, walkers[0].log.steps);
            }
            None => {
                let mut dispenser = Dispenser {
                    next: &next,
                    ants,
                    chunk: ants.min(64),
                    budget: self.budget,
                };
                self.walk_block(&mut walkers[0], &mut dispenser)
            }
        }
        let mut steps = 0u64;
        self.arrived.clear();
        for (w, walker) in walkers.iter().enumerate() {
            self.broken |= walker.lanes.iter().any(|l| l.broken);
            steps += walker.log.steps;
            self.arrived
                .extend((0..walker.log.n_tours as u32).map(|t| (w as u32, t)));
        }
        if self.space.costs_by_node() {
            // a space whose moves cost more than their length (risk mode) ranks its walks by
            // that cost, and the deposit follows it
            for walker in &mut walkers {
                let log = &mut walker.log;
                for tour in &mut log.tours[..log.n_tours] {
                    tour.length = self.space.tour_cost(&tour.cells, &tour.dirs);
                }
            }
        }
        self.arrived
            .sort_unstable_by_key(|&(w, t)| walkers[w as usize].log.tours[t as usize].ant);
        let this_iteration = || arrived_tours(&walkers, &self.arrived);
        if self.params.walk == AntWalk::Wander {
            for tour in this_iteration() {
                if let Some((route, length)) = self.simple_route(tour)
                    && self.best_route.as_ref().is_none_or(|(_, l)| length < *l)
                {
                    self.best_route = Some((route, length));
                }
            }
        }
        // the first shortest route (in ant order), by its place among the arrived
        let iter_best_at = this_iteration()
            .enumerate()
            .min_by(|(_, a), (_, b)| a.length.total_cmp(&b.length))
            .map(|(i, _)| i);
        let iter_best = iter_best_at.and_then(|i| this_iteration().nth(i));
        let iter_best_len = iter_best.map(|t| t.length);
        let sum_len: f64 = this_iteration().map(|t| t.length).sum();
        let n_arrived = self.arrived.len();
        if let Some(b) = iter_best
            && self.epoch_best.as_ref().is_none_or(|e| b.length < e.length)
        {
            match &mut self.epoch_best {
                Some(e) => e.clone_from(b),
                None => self.epoch_best = Some(b.clone()),
            }
        }
        let improved = iter_best
            .filter(|b| self.best.as_ref().is_none_or(|best| b.length < best.length))
            .cloned();
        self.walkers = walkers;
        if let Some(b) = improved {
            let first = self.best.is_none();
            self.improved_at = self.iteration;
            if self.params.variant == Variant::Mmas {
                let (lo, hi) = self.mmas_bounds(&b);
                self.trail.set_bounds(lo, hi);
                if first && !self.warm {
                    self.trail.fill(hi, self.team.as_deref());
                }
            }
            self.best = Some(b);
        }
        self.update_pheromone(iter_best_at);
        self.iteration_best = iter_best_at;
        if self.params.variant == Variant::Mmas
            && self.params.restart_after > 0
            && self.iteration - self.improved_at >= self.params.restart_after
            && let Some(hi) = self.trail.upper_bound()
        {
            self.trail.fill(hi, self.team.as_deref());
            self.improved_at = self.iteration;
            self.restarts += 1;
            self.archive_epoch();
        }
        // the unit of tau^alpha follows a peak that fell (a grown one moved it where it grew)
        self.trail.settle();
        self.iteration += 1;
        self.steps_total += steps;
        let stats = IterationStats {
            iteration: self.iteration,
            steps,
            arrived: n_arrived,
            best_length_cells: iter_best_len,
            mean_length_cells: (n_arrived > 0).then(|| sum_len / n_arrived as f64),
            best_so_far_cells: self.best.as_ref().map(|b| b.length),
        };
        self.per_iteration.push(stats.clone());
        stats
    }

    /// The iteration's shortest ant route, read where its walker left it.
    fn best_route(&self) -> Option<RouteView<'_>> {
        let (w, k) = self.arrived[self.iteration_best?];
        let tour = &self.walkers[w as usize].log.tours[k as usize];
        Some(RouteView::ids(&tour.cells, self.space))
    }

    fn pheromone(&self) -> Option<Vec<f64>> {
        Some(self.pheromone_map())
    }

    /// On a large space an iteration of many ants takes seconds.
    fn long_iterations(&self) -> bool {
        self.walk.cells >= PARALLEL_MIN_CELLS
    }

    /// With a time limit and `refine`: the time the final improvement of two routes is expected
    /// to take, twice the longest of an epoch's so far (a tenth of the limit until one ran,
    /// half of it at most).
    fn reserve(&self) -> Duration {
        let Some(limit) = self
            .params
            .time_limit_s
            .filter(|_| self.params.refine)
            .and_then(|t| Duration::try_from_secs_f64(t).ok())
        else {
            return Duration::ZERO;
        };
        self.longest_refine
            .map_or(limit / 10, |l| (l * 2).min(limit / 2))
    }
}

/// A restart epoch's shortest route (its nodes as walked) and, where it has a simple route, that
/// route improved (`Colony::archive_epoch`).
pub(super) struct Archived {
    cells: Vec<u32>,
    improved: Option<Vec<usize>>,
}

/// Whether `budget` (None: no budget) says the work must end.
fn spent(budget: Option<&Budget>) -> bool {
    budget.is_some_and(|b| b.spent().is_some())
}

/// The routes of the ants that arrived, in the order of `arrived` (`Colony::arrived`).
pub(super) fn arrived_tours<'a>(
    walkers: &'a [Walker],
    arrived: &'a [(u32, u32)],
) -> impl Iterator<Item = &'a Tour> + 'a {
    arrived
        .iter()
        .map(|&(w, t)| &walkers[w as usize].log.tours[t as usize])
}
