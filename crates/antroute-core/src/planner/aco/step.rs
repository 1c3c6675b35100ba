//! The hot loop: one move of an ant (the step kernel and the roulette wheel), the proofs of its
//! unchecked accesses, and the checks of the space and its move weights those proofs rely on.

use super::hops::TurnSet;
use super::space::ColonySpace;
use super::trail::true_alpha;
use super::walk::{Lane, View};
use crate::error::{Error, Result};
use rand::RngExt;
use rand_pcg::Pcg64Mcg;

/// `slice[i]` without the bounds check, for the hot loop.
///
/// # Safety
/// `i < slice.len()`; debug builds assert it, and the property tests (`tests/properties.rs`) walk
/// colonies of every variant and pheromone layout from the corners of random maps in debug builds.
#[inline(always)]
pub(super) unsafe fn read<T: Copy>(slice: &[T], i: usize) -> T {
    debug_assert!(i < slice.len(), "index {i} of {}", slice.len());
    // SAFETY: the caller guarantees i < len
    unsafe { *slice.get_unchecked(i) }
}

/// `slice[i] = value` without the bounds check, for the hot loop.
///
/// # Safety
/// `i < slice.len()`; debug builds (every test) assert it.
#[inline(always)]
pub(super) unsafe fn write<T>(slice: &mut [T], i: usize, value: T) {
    debug_assert!(i < slice.len(), "index {i} of {}", slice.len());
    // SAFETY: the caller guarantees i < len
    unsafe { *slice.get_unchecked_mut(i) = value }
}

/// One move of the ant in `lane`: Some(arrived) when its walk ends (it reached the target,
/// dead-ended or used up its steps), None otherwise. `WANDER`: the walk may revisit nodes (the
/// visit stamps are neither read nor written), and an ant with no allowed move within the turn
/// limit turns on the spot (`turn_on_the_spot`) instead of stopping. `N` is the number of successors the
/// turn limit allows after the ant's last move, when the caller knows it (then the wheel has
/// fixed size and lives in registers), else 0.
///
/// `SPECULATE` picks the wheel's slot with an early-exit scan, whose branch the processor
/// predicts and runs ahead of; otherwise by counting, without a branch. The paper's colony
/// (no lower pheromone bound) soon makes one move per state far likelier than the others, so
/// the branch is mostly predicted and the scan wins (one lane: 3.9 ms per plan against
/// 4.2 ms with two branch-free lanes in the first session's walk; now 2.61-2.82 ms against
/// 2.91-2.98 with two to four lanes, scanning or not); MAX-MIN keeps tau_min, choices stay
/// random, a mispredicted branch costs more than the chain it saves, and branch-free lanes
/// win (3.4 ms against 4.0 ms). Both give the same pick.
#[inline(always)]
// the slot index addresses the directions, their offsets and the wheel
#[allow(clippy::needless_range_loop)]
pub(super) fn step<
    const WANDER: bool,
    const MOVE: bool,
    const SPECULATE: bool,
    const N: usize,
    const D: usize,
>(
    view: &View<D>,
    lane: &mut Lane,
) -> Option<bool> {
    let (weights, hops) = (view.weights, view.hops);
    let cell = lane.cell;
    let base = cell * view.dirs;
    // the visit slot of `cell`; every slot's offset is at most `margin` in size
    let here = view.margin + cell;
    // SAFETY: `prev` is 0 (set by `Colony::start_lane`) or the slot of a move (`advance`), an
    // entry of a slot set, which `check_space` proved below the slot count, at most D: the table
    // has D
    let turns = unsafe { hops.turns.get_unchecked(lane.prev) };
    let len = if N > 0 { N } else { turns.len };
    // With N > 0 every set after a move holds exactly N (`Hops::uniform`), and `step` never
    // sees the start's set: `launch` makes the first move.
    debug_assert_eq!(len, turns.len);
    // SAFETY: N is 0 or the length of every set after a move (`walk_block`, `Hops::uniform`),
    // and a slot set holds at most D slots (`check_space`; `Hops::new` copies it into D
    // entries). A slot past `turns.len` would read the padding, slot 0 with offset 0, whose
    // landing is the visited node itself: it adds 0.
    unsafe { std::hint::assert_unchecked(len <= D) };
    let mut cumulative = [0f64; D];
    let mut total = 0.0;
    // Branch-free: every slot the space allows after the last is a slot of the wheel, and one
    // that leaves the allowed moves (weight 0) or re-enters a visited node adds 0 (its
    // cumulative repeats the one before). Adding 0 leaves the sum unchanged, so the wheel and
    // its pick are exactly those over the open moves alone.
    for i in 0..len {
        let k = turns.dirs[i] as usize;
        let offset = turns.offsets[i];
        // SAFETY: `cell` is a node (the walk starts on the start node, which `check_space`
        // proved a node, and makes only open moves, checked in `advance`), `k` a slot below
        // `dirs` (`check_space`), so `base + k` indexes the `nodes x dirs` weight table (its
        // length checked by `MoveTable`, which `plan` proved is this space's). Slot k is at
        // place k of its row: only the spaces that step with `open_step` (`uses_masks`) have
        // other places (`MoveTable::place`), and `walk_block_with` steps them there.
        let w = unsafe { read(weights, base + k) };
        let slot = if MOVE {
            base + k
        } else if w == 0.0 {
            // a forbidden move may point off the nodes: read the current node's pheromone
            // instead, which the weight 0 cancels
            cell
        } else {
            (cell as isize + offset) as usize
        };
        // SAFETY: per move, `slot` = `base + k` indexes the move-sized trail as above; per
        // node, `slot` is `cell` or, for a move with a non-zero weight, which lands on a node
        // (`MoveTable::checked` proved it of every such move of the table, for these offsets),
        // the node it lands on; the trail has a slot per node or per move (`Colony::new`).
        // `here + offset` lies in `margin - |offset| .. margin + nodes + |offset|`, inside the
        // visit places (`nodes + 2 margin` of them for a tabu walk, `margin` the largest
        // |offset|), even for a move off the nodes, whose weight 0 then makes the visit
        // irrelevant; a wander walk has none and reads none.
        let (x, seen) = unsafe {
            (
                f64::from(w)
                    * true_alpha(
                        read(view.stored_alpha, slot),
                        view.scale_alpha,
                        view.lo_alpha,
                    ),
                !WANDER && lane.visited_at::<D>((here as isize + offset) as usize),
            )
        };
        total += if seen { 0.0 } else { x };
        cumulative[i] = total;
    }
    // `wheel`, spelt out: its bound check is one comparison, and anything but a normal sum
    // leaves the hot path
    if !normal(total) {
        return match not_normal(total) {
            Spun::Degenerate => uniform_open::<WANDER, D>(view, lane, turns, len),
            _ if WANDER => turn_on_the_spot::<MOVE, D>(view, lane),
            _ => Some(false),
        };
    }
    let pick = spin::<SPECULATE, D>(&cumulative, len, total, &mut lane.rng);
    advance::<WANDER, D>(view, lane, turns, pick)
}

/// A wander ant with no allowed move within the turn limit (a radar area or the map edge ahead)
/// turns on the spot, as the paper's NetLogo turtles do, rather than die: its move is drawn by
/// the same roulette (eqs. 4 and 5) over every allowed move of its node whatever its heading,
/// and counts as one step. Rule chosen so that a turtle keeps walking until the target or its
/// step limit (the model whose steps Table 8 and Figure 3 count), with the ant's own weights and
/// stream (deterministic); the turn breaks the turn limit, so a walk that made one is not a
/// route by itself (`Colony::simple_route` refuses it). The walk ends only when the node has no
/// allowed move at all.
#[cold]
#[inline(never)]
// the slot index addresses the directions, their offsets and the wheel
#[allow(clippy::needless_range_loop)]
pub(super) fn turn_on_the_spot<const MOVE: bool, const D: usize>(
    view: &View<D>,
    lane: &mut Lane,
) -> Option<bool> {
    let turns = &view.hops.all;
    let base = lane.cell * view.dirs;
    let mut cumulative = [0f64; D];
    let mut total = 0.0;
    for i in 0..turns.len.min(D) {
        let k = turns.dirs[i] as usize;
        let w = view.weight(lane.cell, k);
        if w != 0.0 {
            // a node: a move of non-zero weight lands on one (`MoveTable`)
            let slot = if MOVE {
                base + k
            } else {
                (lane.cell as isize + turns.offsets[i]) as usize
            };
            total += f64::from(w)
                * true_alpha(view.stored_alpha_at(slot), view.scale_alpha, view.lo_alpha);
        }
        cumulative[i] = total;
    }
    match wheel::<false, D>(&cumulative, turns.len.min(D), total, &mut lane.rng) {
        Spun::Slot(pick) => advance::<true, D>(view, lane, turns, pick),
        Spun::Empty => Some(false),
        Spun::Degenerate => uniform_open::<true, D>(view, lane, turns, turns.len),
    }
}

/// What `wheel` gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Spun {
    /// The slot drawn: its weight is positive.
    Slot(usize),
    /// Every weight is 0: no open move.
    Empty,
    /// The sum of the weights is not a positive normal finite number (impossible, see `wheel`):
    /// the caller draws uniformly among its open moves (`uniform_open`) instead.
    Degenerate,
}

/// Roulette wheel over `len` slots (at most `D`) with cumulative weights `cumulative` and sum
/// `total`: the first slot whose cumulative exceeds the spin, a uniform draw in [0, total).
/// `SPECULATE` finds it with an early-exit scan (a branch), otherwise by counting (none); both
/// give the same slot.
///
/// It never returns a slot of weight 0. The weights x_i are non-negative and finite, so the
/// cumulative sums c_i never decrease, and a slot of weight 0 repeats the sum before it exactly
/// (c_i = c_{i-1} + 0). When `total` is a normal positive finite number, the spin s = r total with
/// r in [0, 1 - 2^-53] (53 random bits) is below total: (1 - 2^-53) total is at least half an ulp
/// below total, and rounds below it. The pick p is the number of c_0 .. c_{len-2} at most s (the
/// scan counts the same ones, since they never decrease), so c_{p-1} <= s < c_p (with c_{-1} = 0
/// and c_{len-1} = total): c_p > c_{p-1}, so x_p > 0. Each x_i is a static weight in
/// [f32::MIN_POSITIVE, 1] (0 for a closed move; `MoveTable` checks it) times a relative tau^alpha
/// in [1e-200, 2^881] (`Trail`): a wheel with an open move sums to at least 1.2e-238 and at most
/// 2^881 D (2^889 for D up to 256, `check_space`), so
/// `Degenerate` cannot happen; it is there so that a broken bound cannot make a pick of weight 0.
/// Debug builds assert the pick's weight.
#[inline(always)]
pub(super) fn wheel<const SPECULATE: bool, const D: usize>(
    cumulative: &[f64; D],
    len: usize,
    total: f64,
    rng: &mut Pcg64Mcg,
) -> Spun {
    if normal(total) {
        Spun::Slot(spin::<SPECULATE, D>(cumulative, len, total, rng))
    } else {
        not_normal(total)
    }
}

/// Whether `total` is a positive normal finite number, in one comparison: their bit patterns
/// are those from MIN_POSITIVE's up to (not including) infinity's; zero, subnormals, negatives
/// (sign bit), infinity and NaN all fall outside.
#[inline(always)]
pub(super) fn normal(total: f64) -> bool {
    (f64::MIN_POSITIVE..=f64::MAX).contains(&total)
}

/// The spin of `wheel` once its sum is known to be `normal`: the slot drawn.
#[inline(always)]
pub(super) fn spin<const SPECULATE: bool, const D: usize>(
    cumulative: &[f64; D],
    len: usize,
    total: f64,
    rng: &mut Pcg64Mcg,
) -> usize {
    debug_assert!((1..=D).contains(&len));
    spin_over::<SPECULATE>(&cumulative[..len], total, rng)
}

/// `spin` over a wheel of `cumulative.len()` slots: the slot drawn, below that length.
#[inline(always)]
pub(super) fn spin_over<const SPECULATE: bool>(
    cumulative: &[f64],
    total: f64,
    rng: &mut Pcg64Mcg,
) -> usize {
    let len = cumulative.len();
    debug_assert!(normal(total) && len >= 1);
    let spin = rng.random::<f64>() * total;
    // a wheel with a positive sum has a slot, len >= 1 (and an empty one would only panic)
    let slots = &cumulative[..len - 1];
    let pick = if SPECULATE {
        slots.iter().take_while(|&&c| c <= spin).count()
    } else {
        let mut pick = 0;
        for &c in slots {
            pick += usize::from(c <= spin);
        }
        pick
    };
    debug_assert!(
        cumulative[pick] > if pick == 0 { 0.0 } else { cumulative[pick - 1] },
        "roulette picked slot {pick} of weight 0: {:?} total {total} spin {spin}",
        &cumulative[..len]
    );
    pick
}

/// What `wheel` gives for a sum that is not a positive normal finite number.
#[cold]
#[inline(never)]
pub(super) fn not_normal(total: f64) -> Spun {
    if total == 0.0 {
        Spun::Empty
    } else {
        Spun::Degenerate
    }
}

/// The fallback of a `Degenerate` wheel in `step`: a uniform draw among the open moves of the
/// ant in `lane` (allowed, weight > 0, into a cell not visited unless `WANDER`), made with the
/// ant's own stream (so deterministic), and the move; the walk ends when there is none.
#[cold]
#[inline(never)]
pub(super) fn uniform_open<const WANDER: bool, const D: usize>(
    view: &View<D>,
    lane: &mut Lane,
    turns: &TurnSet<D>,
    len: usize,
) -> Option<bool> {
    let here = view.margin + lane.cell;
    let open: Vec<usize> = (0..len.min(turns.len))
        .filter(|&i| {
            let k = turns.dirs[i] as usize;
            // SAFETY: a move of non-zero weight lands on a node (`MoveTable::checked`), whose
            // place is in the visit places of this tabu walk's lane (`step`)
            view.weight(lane.cell, k) != 0.0
                && (WANDER
                    || !unsafe {
                        lane.visited_at::<D>((here as isize + turns.offsets[i]) as usize)
                    })
        })
        .collect();
    if open.is_empty() {
        return Some(false);
    }
    let pick = open[lane.rng.random_range(0..open.len())];
    advance::<WANDER, D>(view, lane, turns, pick)
}

/// Moves the ant in `lane` along slot `pick` of `turns`, which must be an open move (it has
/// a positive weight on the wheel), and says whether its walk ends there, as `step` does.
///
/// The walk's unchecked accesses need the ant on a node (`lane.cell < nodes`: the weights, the
/// pheromone and the visit stamps of its moves are read next) and fewer than `max_moves` moves
/// made (its lane's `path` and `dirs` have room for `max_moves`). An open move gives both: it
/// lands on a node (`MoveTable::checked` proved it of every move of non-zero weight) and on one
/// not yet visited in a tabu walk (so it makes at most `nodes - 1` moves; a wander walk's
/// `max_moves` is its step limit; and every walk ends at the step limit),
/// and the roulette only draws open moves (`wheel`). Rather than
/// trust that proof, the two conditions themselves are checked here, as an invariant, where
/// they enter: two comparisons of values in registers and a branch that is never taken (`cell`
/// is computed anyway). A failed check ends the walk and marks the lane `broken`, which the plan
/// reports as an internal error; debug builds also assert that the move is open.
#[inline(always)]
pub(super) fn advance<const WANDER: bool, const D: usize>(
    view: &View<D>,
    lane: &mut Lane,
    turns: &TurnSet<D>,
    pick: usize,
) -> Option<bool> {
    // every pick is below D: `wheel` draws below its length (at most D), the fallbacks among a
    // slot set's entries (for D = 16 this is a mask, and no bounds check follows)
    let pick = pick % D;
    debug_assert!(pick < turns.len, "the roulette drew past its slot set");
    advance_along::<WANDER, D>(view, lane, turns.dirs[pick], turns.offsets[pick])
}

/// `advance` along slot `k` of node index offset `offset`, which must be an open move of the
/// ant in `lane` (see there).
#[inline(always)]
pub(super) fn advance_along<const WANDER: bool, const D: usize>(
    view: &View<D>,
    lane: &mut Lane,
    k: u8,
    offset: isize,
) -> Option<bool> {
    debug_assert!(
        view.weight(lane.cell, k as usize) != 0.0
            && (WANDER
                || !unsafe {
                    // SAFETY: as in `step`
                    lane.visited_at::<D>(((view.margin + lane.cell) as isize + offset) as usize)
                }),
        "the roulette drew a closed move"
    );
    let cell = (lane.cell as isize + offset) as usize;
    // read once: the stores through the lane's buffers below could, for all the compiler
    // knows, write the lane itself, and it would read `steps` again after each
    let steps = lane.steps;
    if (cell >= view.cells) | (steps >= view.max_moves) {
        return closed_move(lane);
    }
    lane.cell = cell;
    lane.prev = k as usize;
    if !WANDER {
        // SAFETY: `cell < nodes` (checked above): `margin + cell` is a visit place (`nodes +
        // 2 margin` of them, for a tabu walk's lane).
        unsafe { lane.visit::<D>(view.margin + cell) };
    }
    // SAFETY: `steps < max_moves` (checked above), and `Colony::new` gives every lane a `path` of
    // `max_moves + 1` cells and `dirs` of `max_moves` directions.
    unsafe {
        write(&mut lane.dirs, steps as usize, k);
        write(&mut lane.path, steps as usize + 1, cell as u32);
    }
    let steps = steps + 1;
    lane.steps = steps;
    if cell == view.target {
        Some(true)
    } else if steps == view.max_steps {
        Some(false)
    } else {
        None
    }
}

/// The end of a walk whose move failed `advance`'s check: impossible, and reported.
#[cold]
#[inline(never)]
pub(super) fn closed_move(lane: &mut Lane) -> Option<bool> {
    lane.broken = true;
    Some(false)
}

/// Checks what the walk's unchecked reads and writes rely on of `space`'s shape, for any space,
/// before anything is built from it: fewer than 2^32 - 1 nodes (a route keeps them as `u32`),
/// 1 to `D` slots (and at most 256: a move keeps its slot as a byte), each with an offset below
/// the node count and a length of at least 1, slot sets that name existing slots and fit the
/// tables' `D` entries, start and target nodes. What it relies on of the move weights,
/// `MoveTable` checks once per table. Every other precondition of `step` and `advance` follows
/// from these (see their comments).
pub(super) fn check_space<S: ColonySpace<D>, const D: usize>(space: &S) -> Result<()> {
    let broken = |what: &str| Err(Error::Internal(format!("the colony's space: {what}")));
    let (nodes, slots) = (space.node_count(), space.slot_count());
    if nodes == 0 || nodes >= u32::MAX as usize {
        return broken("no nodes, or not fewer than 2^32 - 1 of them");
    }
    if slots == 0 || slots > D.min(256) {
        return broken(&format!(
            "{slots} move slots per node (1 to {} allowed)",
            D.min(256)
        ));
    }
    for k in 0..slots {
        let (offset, len) = (space.slot_offset(k), space.slot_length(k));
        if offset.unsigned_abs() >= nodes || !(len.is_finite() && len >= 1.0) {
            return broken("a slot's offset is not below the node count or its length under 1");
        }
    }
    let sets_ok = (0..slots)
        .map(|k| space.next_slots(k))
        .chain(std::iter::once(space.start_slots()))
        .all(|set| set.len() <= D && set.iter().all(|&k| (k as usize) < slots));
    if !sets_ok {
        return broken("a slot set names a slot that does not exist");
    }
    if space.start_node() >= nodes || space.target_node() >= nodes {
        return broken("start or target is not a node");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::{Budget, Waypoints};
    use crate::geom::Point;
    use crate::planner::aco::move_table::MoveTable;
    use crate::planner::aco::walk::{Start, Walker};
    use crate::planner::aco::{AcoParams, Colony, Variant};
    use crate::planner::lattice_search::LatticeSpace;
    use crate::space::Refinable;
    use crate::world::Footprint;
    use crate::world::World;
    use rand::SeedableRng;
    use std::any::Any;
    use std::sync::Arc;
    use std::time::Instant;

    #[test]
    fn the_wheel_never_draws_a_slot_of_weight_zero() {
        let mut rng = Pcg64Mcg::seed_from_u64(14);
        // weights with zeros among them, sums from the smallest normal number to 2^1000
        for case in 0..20_000u32 {
            let len = 1 + (case as usize % 16);
            let scale = [f64::MIN_POSITIVE, 1e-238, 1.0, 1e300, 2f64.powi(1000)][case as usize % 5];
            let mut weights = [0f64; 16];
            for w in weights.iter_mut().take(len) {
                let r: f64 = rng.random();
                *w = if r < 0.5 { 0.0 } else { scale * (1.0 + r) };
            }
            let mut cumulative = [0f64; 16];
            let mut total = 0.0;
            for i in 0..len {
                total += weights[i];
                cumulative[i] = total;
            }
            for spun in [
                wheel::<true, 16>(&cumulative, len, total, &mut rng),
                wheel::<false, 16>(&cumulative, len, total, &mut rng),
            ] {
                match spun {
                    Spun::Slot(p) => assert!(weights[p] > 0.0, "slot {p} of {weights:?}"),
                    Spun::Empty => assert!(weights.iter().all(|&w| w == 0.0)),
                    Spun::Degenerate => panic!("{weights:?}"),
                }
            }
        }
        // a sum that is not a positive normal finite number is refused, not spun
        let cumulative = [1.0; 16];
        for total in [f64::NAN, f64::INFINITY, 1e-310, -1.0] {
            assert_eq!(
                wheel::<false, 16>(&cumulative, 4, total, &mut rng),
                Spun::Degenerate
            );
        }
        assert_eq!(wheel::<true, 16>(&[0.0; 16], 4, 0.0, &mut rng), Spun::Empty);
    }

    #[test]
    fn the_fallback_draws_an_open_move_and_the_same_one_for_the_same_stream() {
        let world = World::new(crate::presets::preset("paper-four-threats").unwrap());
        let params = AcoParams::defaults(Variant::Paper);
        let weights = world
            .move_weights(&params, false, &Budget::default())
            .unwrap();
        let table = Arc::new(MoveTable::checked(&world, weights, false));
        let colony = Colony::new(&world, params, 0, 1, table, None);
        let view = colony.view();
        let mut walker = Walker::new::<16>(world.lattice.cell_count(), view.margin, 1, 200, true);
        let turns = &colony.walk.hops.first;
        let mut cells = Vec::new();
        for _ in 0..2 {
            let lane = &mut walker.lanes[0];
            let start = Start {
                ant: 0,
                rng: Pcg64Mcg::seed_from_u64(5),
                pick: None,
            };
            colony.start_lane::<false>(lane, &start);
            let from = lane.cell;
            assert_eq!(
                uniform_open::<false, 16>(&view, lane, turns, turns.len),
                None
            );
            // an open move of the start: allowed, onto the map
            let k = lane.prev;
            assert_ne!(view.weights[from * view.dirs + k], 0.0);
            assert_eq!(lane.cell, world.lattice.step(from, k as u8));
            assert!(!lane.broken);
            cells.push(lane.cell);
            // the start wheel's fallback draws an open first move too
            let mut rng = Pcg64Mcg::seed_from_u64(5);
            let pick = colony.uniform_start(turns, &mut rng).unwrap() as usize;
            assert_ne!(
                view.weights[from * view.dirs + turns.dirs[pick] as usize],
                0.0
            );
        }
        assert_eq!(cells[0], cells[1]);
    }

    /// How `Lying` breaks the world's lattice as a colony space.
    #[derive(Clone, Copy, PartialEq)]
    enum Lie {
        /// A move from cell 0 that leaves the map gets a weight.
        OffTheNodes,
        /// A move gets weight 2, above the roulette's bound.
        HeavyMove,
        /// Slot 0's successors name slot 16, which does not exist.
        NoSuchSlot,
        /// 17 slots per node, more than the tables' 16.
        TooManySlots,
        /// Slot 3's offset differs from the one its kept table was checked with.
        MovedOffset,
    }

    /// The world's lattice as a colony space, with one lie.
    struct Lying<'w>(&'w World, Lie);

    impl Waypoints for Lying<'_> {
        fn waypoint(&self, id: usize) -> Point {
            self.0.waypoint(id)
        }
    }

    impl Refinable for Lying<'_> {
        type Narrow<'a>
            = LatticeSpace<'a>
        where
            Self: 'a;
        fn route_length(&self, route: &[usize]) -> f64 {
            self.0.route_length(route)
        }
        fn around(&self, route: &[usize], radius: f64) -> Option<LatticeSpace<'_>> {
            self.0.around(route, radius)
        }
        fn route_of(narrow: &LatticeSpace<'_>, states: &[usize]) -> (Vec<usize>, f64) {
            World::route_of(narrow, states)
        }
    }

    impl ColonySpace<16> for Lying<'_> {
        fn node_count(&self) -> usize {
            self.0.node_count()
        }
        fn slot_count(&self) -> usize {
            self.0.slot_count() + usize::from(self.1 == Lie::TooManySlots)
        }
        fn slot_offset(&self, slot: usize) -> isize {
            let moved = self.1 == Lie::MovedOffset && slot == 3;
            self.0.slot_offset(slot.min(15)) + isize::from(moved)
        }
        fn slot_length(&self, slot: usize) -> f64 {
            self.0.slot_length(slot.min(15))
        }
        fn next_slots(&self, slot: usize) -> &[u8] {
            match (self.1, slot) {
                (Lie::NoSuchSlot, 0) => &[0, 16],
                _ => self.0.next_slots(slot.min(15)),
            }
        }
        fn start_slots(&self) -> &[u8] {
            self.0.start_slots()
        }
        fn start_node(&self) -> usize {
            self.0.start_node()
        }
        fn target_node(&self) -> usize {
            self.0.target_node()
        }
        fn default_max_steps(&self) -> usize {
            self.0.default_max_steps()
        }
        fn move_weights(&self, p: &AcoParams, parallel: bool, b: &Budget) -> Option<Vec<f32>> {
            let mut weights = self.0.move_weights(p, parallel, b)?;
            let down = (0..16).find(|&k| self.slot_offset(k) < 0).unwrap();
            match self.1 {
                Lie::OffTheNodes => weights[down] = 0.5,
                Lie::HeavyMove => weights[100] = 2.0,
                _ => {}
            }
            Some(weights)
        }
        fn reachable(&self, p: &AcoParams, give_up: &dyn Fn() -> bool) -> Option<bool> {
            ColonySpace::reachable(self.0, p, give_up)
        }
        fn cached<T: Any + Send + Sync + Footprint>(
            &self,
            key: &str,
            make: impl FnOnce() -> Option<T>,
        ) -> Option<Arc<T>> {
            // the world's keeper, under the world's own key: a lie that keeps the weights made
            // for the true lattice finds them
            World::cached(self.0, key, make)
        }
    }

    #[test]
    fn a_broken_space_is_refused_where_it_enters_the_colony() {
        let params = || AcoParams {
            ants: 3,
            iterations: 3,
            ..AcoParams::default()
        };
        let plan = |space: &Lying| {
            let observer = &mut crate::executor::NoObserver;
            crate::planner::aco::plan_over(space, params(), 0, observer, Instant::now())
        };
        for (lie, what) in [
            (
                Lie::OffTheNodes,
                "a move of non-zero weight leaves the nodes",
            ),
            (
                Lie::HeavyMove,
                "a move weight is neither 0 nor in [f32::MIN_POSITIVE, 1]",
            ),
            (
                Lie::NoSuchSlot,
                "a slot set names a slot that does not exist",
            ),
            (
                Lie::TooManySlots,
                "17 move slots per node (1 to 16 allowed)",
            ),
            (
                Lie::MovedOffset,
                "the move weights were checked for another shape",
            ),
        ] {
            let world = World::new(crate::presets::preset("paper-four-threats").unwrap());
            if lie == Lie::MovedOffset {
                // the true lattice plans first, and keeps its checked weights
                let observer = &mut crate::executor::NoObserver;
                let started = Instant::now();
                assert!(
                    crate::planner::colony_planner::plan(&world, params(), 0, observer, started)
                        .is_ok()
                );
            }
            match plan(&Lying(&world, lie)) {
                Err(Error::Internal(m)) => assert_eq!(m, format!("the colony's space: {what}")),
                other => panic!("{what}: {:?}", other.map(|o| o.route)),
            }
        }
    }
}
