//! The walk of a colony whose moves may also be refused in time (`StepMask`): a fleet member's
//! colony, kept clear of the other members' timed routes (`fleet::colony`). A move's weight on
//! the wheel is today's (the static weight times tau^alpha), or 0 where the mask refuses the
//! move at the ant's time: the length it walked so far over its speed, which only the mask
//! knows. A colony without a mask never comes here: it walks `walk::walk_block_with` (and
//! `step` or `open_step`), today's walk bit for bit.
//!
//! This walk is plain and checked (one lane, the checked reads of the weights and trail): the
//! masked colonies are the fleet's, whose step also asks the mask, and their speed is measured
//! apart (docs/benchmarks.md, "A fleet").

use super::colony::Colony;
use super::hops::TurnSet;
use super::space::ColonySpace;
use super::step::{Spun, advance, wheel};
use super::walk::{Dispenser, Lane, Starts, View, Walker};
use crate::geom::{Point, distance_3d};
use rand::RngExt;
use std::collections::HashMap;

/// The mask's answers within one block of walks, by (node, next node, length walked): the mask
/// does not change during an iteration, and the ants of a converging colony walk the same
/// moves at the same lengths again and again (each answer is the mask's own, so the walks are
/// the same with or without this memory).
type Answers = HashMap<(u32, u32, u64), bool, crate::search::Fx>;

/// What a colony's moves must keep clear of besides its move weights: moves refused at a time.
/// Positions are the mask's own (a fleet's: km, x and y on the map, z the altitude), and the
/// length walked is their 3D distance summed along the walk.
pub trait StepMask: Send + Sync {
    /// The position of a node whose waypoint is `at` (map units) at `altitude_m` (None: 2D).
    fn position(&self, at: Point, altitude_m: Option<f64>) -> [f64; 3];

    /// True if the straight move from `from` to `to`, begun after `walked` of the walk, is
    /// refused.
    fn refuses(&self, from: [f64; 3], to: [f64; 3], walked: f64) -> bool;
}

impl<S: ColonySpace<D>, const D: usize> Colony<'_, S, D> {
    /// The mask's position of node `node`.
    pub(super) fn node_position(&self, mask: &dyn StepMask, node: usize) -> [f64; 3] {
        mask.position(self.space.waypoint(node), self.space.altitude_m(node))
    }

    /// True if the colony's mask (if any) refuses the move from `node` to `next` begun after
    /// `walked`.
    pub(super) fn masked(&self, node: usize, next: usize, walked: f64) -> bool {
        self.mask.as_deref().is_some_and(|mask| {
            let (a, b) = (
                self.node_position(mask, node),
                self.node_position(mask, next),
            );
            mask.refuses(a, b, walked)
        })
    }

    /// `walk_block` of a colony with a mask: each ant of the block in turn on the walker's
    /// first lane, stepping with `masked_step`. A tabu walk only (`fleet::colony` refuses the
    /// wander walk).
    pub(super) fn walk_block_masked(
        &self,
        mask: &dyn StepMask,
        walker: &mut Walker,
        ants: &mut Dispenser,
    ) {
        let view = self.view();
        let Walker { lanes, log, starts } = walker;
        starts.starts.clear();
        starts.taken = 0;
        log.steps = 0;
        log.n_tours = 0;
        let lane = &mut lanes[0];
        // room for a block's answers from the start (growing the map was 5 % of a 3D fleet's
        // walk)
        let mut answers = Answers::with_capacity_and_hasher(1 << 14, Default::default());
        while let Some(arrived) = self.launch_masked(mask, &view, lane, starts, ants) {
            let arrived = match arrived {
                Some(end) => end,
                None => loop {
                    if let Some(end) = self.masked_step(mask, &view, lane, &mut answers) {
                        break end;
                    }
                },
            };
            log.end_walk(lane, arrived, &self.walk.hops.len);
        }
    }

    /// Starts the next ant of the block in `lane` with its first move (drawn from the start
    /// wheel, which the mask weighed: `Colony::start_wheel`): None when the block has no ant
    /// left, Some(Some(arrived)) when the walk ended on its first move, Some(None) when it goes
    /// on.
    fn launch_masked(
        &self,
        mask: &dyn StepMask,
        view: &View<'_, D>,
        lane: &mut Lane,
        starts: &mut Starts,
        ants: &mut Dispenser,
    ) -> Option<Option<bool>> {
        let turns = &self.walk.hops.first;
        let start = self.next_start(starts, ants)?;
        self.start_lane::<false>(lane, start);
        lane.walked = 0.0;
        Some(match start.pick {
            Some(pick) => self.masked_advance(mask, view, lane, turns, pick as usize),
            None => Some(false),
        })
    }

    /// Moves the ant along slot `pick` of `turns` (an open move the mask allows), adding the
    /// move's length to what it walked.
    fn masked_advance(
        &self,
        mask: &dyn StepMask,
        view: &View<'_, D>,
        lane: &mut Lane,
        turns: &TurnSet<D>,
        pick: usize,
    ) -> Option<bool> {
        let from = self.node_position(mask, lane.cell);
        let end = advance::<false, D>(view, lane, turns, pick);
        lane.walked += distance_3d(from, self.node_position(mask, lane.cell));
        end
    }

    /// One move of the ant in `lane`, as `step` makes it (the same wheel over the same slots in
    /// the same order, with the same stream), but where `mask` refuses a move at the ant's
    /// time it weighs 0.
    fn masked_step(
        &self,
        mask: &dyn StepMask,
        view: &View<'_, D>,
        lane: &mut Lane,
        answers: &mut Answers,
    ) -> Option<bool> {
        let turns = &self.walk.hops.turns[lane.prev];
        let cell = lane.cell;
        let here = view.margin + cell;
        let from = self.node_position(mask, cell);
        let mut cumulative = [0f64; D];
        let mut open = [false; D];
        let mut total = 0.0;
        let len = turns.len.min(D);
        for i in 0..len {
            let k = turns.dirs[i];
            let w = self.walk.weights.weight(cell, k as usize);
            if w != 0.0 {
                let offset = turns.offsets[i];
                // a move of non-zero weight lands on a node (`MoveTable::checked`)
                let next = (cell as isize + offset) as usize;
                // SAFETY: a tabu walk's lane of this colony (only `plan_coupled` gives a colony a
                // mask, and it refuses the wander walk), and the move has a non-zero weight, so
                // it lands on a node, whose visit place `here + offset` is (`step`)
                let seen = unsafe { lane.visited_at::<D>((here as isize + offset) as usize) };
                let refused = |answers: &mut Answers| {
                    let key = (cell as u32, next as u32, lane.walked.to_bits());
                    *answers.entry(key).or_insert_with(|| {
                        mask.refuses(from, self.node_position(mask, next), lane.walked)
                    })
                };
                if !seen && !refused(answers) {
                    total += f64::from(w) * self.trail.weight(self.slot(cell, k, next));
                    open[i] = true;
                }
            }
            cumulative[i] = total;
        }
        let pick = match wheel::<false, D>(&cumulative, len, total, &mut lane.rng) {
            Spun::Slot(pick) => pick,
            Spun::Empty => return Some(false),
            // impossible (`wheel`): a uniform draw among the open moves instead
            Spun::Degenerate => {
                let open: Vec<usize> = (0..len).filter(|&i| open[i]).collect();
                if open.is_empty() {
                    return Some(false);
                }
                open[lane.rng.random_range(0..open.len())]
            }
        };
        self.masked_advance(mask, view, lane, turns, pick)
    }
}
