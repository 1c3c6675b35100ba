//! The hot loop: one move of an ant (the step kernel and the roulette wheel), the proofs of its
//! unchecked accesses, and the check of the lattice those proofs rely on.

use super::trail::true_alpha;
use super::walk::{Lane, TurnSet, View};
use crate::error::{Error, Result};
use crate::world::World;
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
/// dead-ended or used up its steps), None otherwise. `N` is the number of successors the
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
pub(super) fn step<const MOVE: bool, const SPECULATE: bool, const N: usize>(
    view: &View,
    lane: &mut Lane,
) -> Option<bool> {
    let (weights, hops) = (view.weights, view.hops);
    let (cell, stamp) = (lane.cell, lane.stamp);
    let base = cell * view.dirs;
    // the visit slot of `cell`; every direction's offset is at most `margin` in size
    let here = view.margin + cell;
    // SAFETY: `prev` is the start (16, set by `Colony::start_lane`) or the direction of a move
    // (`advance`), an entry of a turn set, which `check_walk` proved below 16: the table has 17
    let turns = unsafe { hops.turns.get_unchecked(lane.prev) };
    let len = if N > 0 { N } else { turns.len };
    // With N > 0 every set after a move holds exactly N (`Hops::uniform`), and `step` never
    // sees the start's set: `launch` makes the first move.
    debug_assert_eq!(len, turns.len);
    // SAFETY: N is 0, 3 or 5 (`walk_block`), and a turn set holds at most 16 directions
    // (`Hops::new` copies it into 16 entries). A slot past `turns.len` would read the padding,
    // direction 0 with offset 0, whose landing is the visited cell itself: it adds 0.
    unsafe { std::hint::assert_unchecked(len <= 16) };
    let mut cumulative = [0f64; 16];
    let mut total = 0.0;
    // Branch-free: every direction the turn limit allows is a slot of the wheel, and one
    // that leaves the allowed moves (weight 0) or re-enters a visited cell adds 0 (its
    // cumulative repeats the one before). Adding 0 leaves the sum unchanged, so the wheel and
    // its pick are exactly those over the open moves alone.
    for i in 0..len {
        let k = turns.dirs[i] as usize;
        let offset = turns.offsets[i];
        // SAFETY: `cell` is a cell of the map (the walk starts on the start cell, which
        // `check_walk` proved on the map, and makes only open moves, checked in `advance`), `k`
        // a direction (`check_walk`), so `base + k` indexes the `cells x dirs` weight table
        // (its length checked in `plan`).
        let w = unsafe { read(weights, base + k) };
        let slot = if MOVE {
            base + k
        } else if w == 0.0 {
            // a forbidden move may point off the map: read the current cell's pheromone
            // instead, which the weight 0 cancels
            cell
        } else {
            (cell as isize + offset) as usize
        };
        // SAFETY: per move, `slot` = `base + k` indexes the move-sized trail as above; per
        // cell, `slot` is `cell` or, for a move with a non-zero weight, which lands on the map
        // (`check_walk` proved every move off the map forbidden by its mask, and `move_weights`
        // gives a forbidden move weight 0), the cell it lands on; the
        // trail has a slot per cell or per move (`Colony::new`). `here + offset`
        // lies in `margin - |offset| .. margin + cells + |offset|`, inside the visit stamps
        // (`cells + 2 margin` of them, `margin` >= |offset|), even for a move off the map,
        // whose weight 0 then makes the stamp irrelevant.
        let (x, seen) = unsafe {
            (
                f64::from(w)
                    * true_alpha(
                        read(view.stored_alpha, slot),
                        view.scale_alpha,
                        view.lo_alpha,
                    ),
                read(&lane.visited, (here as isize + offset) as usize) == stamp,
            )
        };
        total += if seen { 0.0 } else { x };
        cumulative[i] = total;
    }
    // `wheel`, spelt out: its bound check is one comparison, and anything but a normal sum
    // leaves the hot path
    if !normal(total) {
        return match not_normal(total) {
            Spun::Degenerate => uniform_open(view, lane, turns, len),
            _ => Some(false),
        };
    }
    let pick = spin::<SPECULATE>(&cumulative, len, total, &mut lane.rng);
    advance(view, lane, turns, pick)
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

/// Roulette wheel over `len` slots (at most 16) with cumulative weights `cumulative` and sum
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
/// [f32::MIN_POSITIVE, 1] (0 for a closed move) times a relative tau^alpha in [1e-200, 2^881]
/// (`Trail`): a wheel with an open move sums to at least 1.2e-238 and at most 2^885, so
/// `Degenerate` cannot happen; it is there so that a broken bound cannot make a pick of weight 0.
/// Debug builds assert the pick's weight.
#[inline(always)]
pub(super) fn wheel<const SPECULATE: bool>(
    cumulative: &[f64; 16],
    len: usize,
    total: f64,
    rng: &mut Pcg64Mcg,
) -> Spun {
    if normal(total) {
        Spun::Slot(spin::<SPECULATE>(cumulative, len, total, rng))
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
pub(super) fn spin<const SPECULATE: bool>(
    cumulative: &[f64; 16],
    len: usize,
    total: f64,
    rng: &mut Pcg64Mcg,
) -> usize {
    debug_assert!(normal(total) && (1..=16).contains(&len));
    let spin = rng.random::<f64>() * total;
    // a wheel with a positive sum has a slot, len >= 1 (and a length past 16 would only panic)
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
/// ant in `lane` (allowed, weight > 0, into a cell not visited), made with the ant's own stream
/// (so deterministic), and the move; the walk ends when there is none.
#[cold]
#[inline(never)]
pub(super) fn uniform_open(
    view: &View,
    lane: &mut Lane,
    turns: &TurnSet,
    len: usize,
) -> Option<bool> {
    let base = lane.cell * view.dirs;
    let here = view.margin + lane.cell;
    let open: Vec<usize> = (0..len.min(turns.len))
        .filter(|&i| {
            let k = turns.dirs[i] as usize;
            view.weights[base + k] != 0.0
                && lane.visited[(here as isize + turns.offsets[i]) as usize] != lane.stamp
        })
        .collect();
    if open.is_empty() {
        return Some(false);
    }
    let pick = open[lane.rng.random_range(0..open.len())];
    advance(view, lane, turns, pick)
}

/// Moves the ant in `lane` along slot `pick` of `turns`, which must be an open move (it has
/// a positive weight on the wheel), and says whether its walk ends there, as `step` does.
///
/// The walk's unchecked accesses need the ant on the map (`lane.cell < cells`: the weights, the
/// pheromone and the visit stamps of its moves are read next) and fewer than `max_moves` moves
/// made (its lane's `path` and `dirs` have room for `max_moves`). An open move gives both: it
/// lands on the map (`check_walk` proved every move that leaves it forbidden, and a forbidden
/// move weighs 0) and on a cell not yet visited (so a walk makes at most `cells - 1` moves; and
/// it ends at the step limit), and the roulette only draws open moves (`wheel`). Rather than
/// trust that proof, the two conditions themselves are checked here, as an invariant, where
/// they enter: two comparisons of values in registers and a branch that is never taken (`cell`
/// is computed anyway). A failed check ends the walk and marks the lane `broken`, which the plan
/// reports as an internal error; debug builds also assert that the move is open.
#[inline(always)]
pub(super) fn advance(view: &View, lane: &mut Lane, turns: &TurnSet, pick: usize) -> Option<bool> {
    // every pick is below 16: `wheel` draws below its length (at most 16), the fallbacks among
    // a turn set's entries
    let pick = pick & 15;
    let (k, offset) = (turns.dirs[pick], turns.offsets[pick]);
    debug_assert!(
        pick < turns.len
            && view.weights[lane.cell * view.dirs + k as usize] != 0.0
            && lane.visited[((view.margin + lane.cell) as isize + offset) as usize] != lane.stamp,
        "the roulette drew a closed move"
    );
    let cell = (lane.cell as isize + offset) as usize;
    if (cell >= view.cells) | (lane.steps >= view.max_moves) {
        return closed_move(lane);
    }
    lane.cell = cell;
    lane.prev = k as usize;
    // SAFETY: `cell < cells` (checked above): `margin + cell` indexes the visit stamps
    // (`cells + 2 margin` of them).
    unsafe { write(&mut lane.visited, view.margin + cell, lane.stamp) };
    // SAFETY: `steps < max_moves` (checked above), and `Colony::new` gives every lane a `path` of
    // `max_moves + 1` cells and `dirs` of `max_moves` directions.
    unsafe {
        write(&mut lane.dirs, lane.steps as usize, k);
        write(&mut lane.path, lane.steps as usize + 1, cell as u32);
    }
    lane.steps += 1;
    if cell == view.target {
        Some(true)
    } else if lane.steps == view.max_steps {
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

/// Checks what the walk's unchecked reads and writes rely on and the lattice of `world` (whose
/// fields are public) might not give: at most 16 directions, each move's index offset the one of
/// its (dx, dy), directions in every turn set and the start's that exist, start and target on
/// the map, a move mask per cell, and no move that leaves the map allowed (only cells near the
/// edges can make one: about 64 (columns + rows) moves are looked at). The move weights are 0
/// wherever the mask forbids a move (`move_weights`), and one per move (checked in `plan`).
/// Every other precondition of `step` and `advance` follows from these (see their comments).
pub(super) fn check_walk(world: &World) -> Result<()> {
    let lattice = &world.lattice;
    let (cols, rows) = (lattice.cols, lattice.rows);
    let cells = lattice.cell_count();
    let dirs = lattice.dirs.len();
    let broken = |what: &str| Err(Error::Internal(format!("the colony's lattice: {what}")));
    if cells == 0
        || Some(cells) != cols.checked_mul(rows)
        || cells >= u32::MAX as usize
        || lattice.free.len() != cells
        || lattice.radar_free.len() != cells
    {
        return broken("no cells, or not columns x rows of them with a move mask each");
    }
    if dirs == 0 || dirs > 16 || lattice.offsets.len() != dirs || lattice.dir_len.len() != dirs {
        return broken("1 to 16 directions with an offset and a length each");
    }
    for (&(dx, dy), (&offset, &len)) in lattice
        .dirs
        .iter()
        .zip(lattice.offsets.iter().zip(&lattice.dir_len))
    {
        if offset != dy as isize * cols as isize + dx as isize || len.is_nan() || len < 1.0 {
            return broken("a direction's offset or length does not match its move");
        }
    }
    let sets_ok = lattice.turns.len() == dirs
        && lattice
            .turns
            .iter()
            .chain(std::iter::once(&lattice.start_dirs))
            .all(|t| t.len() <= 16 && t.iter().all(|&k| (k as usize) < dirs));
    if !sets_ok {
        return broken("a turn set names a direction that does not exist");
    }
    if world.start_index() >= cells || world.target_index() >= cells {
        return broken("start or target off the map");
    }
    let reach_x = lattice
        .dirs
        .iter()
        .map(|d| d.0.unsigned_abs())
        .max()
        .unwrap_or(0) as usize;
    let reach_y = lattice
        .dirs
        .iter()
        .map(|d| d.1.unsigned_abs())
        .max()
        .unwrap_or(0) as usize;
    let near_edge = |x: usize, y: usize| {
        x < reach_x || x + reach_x >= cols || y < reach_y || y + reach_y >= rows
    };
    for y in 0..rows {
        // the cells of a row near its ends, or all of a row near the bottom or top
        let xs: Box<dyn Iterator<Item = usize>> = if near_edge(reach_x, y) {
            Box::new(0..cols)
        } else {
            Box::new((0..reach_x.min(cols)).chain(cols.saturating_sub(reach_x)..cols))
        };
        for x in xs {
            let mask = lattice.free[y * cols + x];
            for (k, &(dx, dy)) in lattice.dirs.iter().enumerate() {
                let (nx, ny) = (x as i64 + i64::from(dx), y as i64 + i64::from(dy));
                let off = nx < 0 || ny < 0 || nx >= cols as i64 || ny >= rows as i64;
                if off && mask & (1 << k) != 0 {
                    return broken("a move that leaves the map is allowed");
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::Budget;
    use crate::planner::aco::walk::{Start, Walker};
    use crate::planner::aco::weights::move_weights;
    use crate::planner::aco::{AcoParams, Colony, Variant};
    use rand::SeedableRng;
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
                wheel::<true>(&cumulative, len, total, &mut rng),
                wheel::<false>(&cumulative, len, total, &mut rng),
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
                wheel::<false>(&cumulative, 4, total, &mut rng),
                Spun::Degenerate
            );
        }
        assert_eq!(wheel::<true>(&[0.0; 16], 4, 0.0, &mut rng), Spun::Empty);
    }

    #[test]
    fn the_fallback_draws_an_open_move_and_the_same_one_for_the_same_stream() {
        let world = World::new(crate::presets::preset("paper-four-threats").unwrap());
        let params = AcoParams::defaults(Variant::Paper);
        let weights = move_weights(&world, &params, false, &Budget::default()).unwrap();
        let colony = Colony::new(&world, params, 0, 1, std::sync::Arc::new(weights), None);
        let view = colony.view();
        let mut walker = Walker::new(world.lattice.cell_count(), view.margin, 1, 200);
        let turns = &colony.walk.hops.turns[colony.walk.hops.start];
        let mut cells = Vec::new();
        for _ in 0..2 {
            let lane = &mut walker.lanes[0];
            let start = Start {
                ant: 0,
                rng: Pcg64Mcg::seed_from_u64(5),
                pick: None,
            };
            colony.start_lane(lane, &start);
            let from = lane.cell;
            assert_eq!(uniform_open(&view, lane, turns, turns.len), None);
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

    #[test]
    fn a_broken_lattice_is_refused_where_it_enters_the_colony() {
        let plan = |world: &World| {
            let params = AcoParams {
                ants: 3,
                iterations: 3,
                ..AcoParams::default()
            };
            let started = Instant::now();
            crate::planner::aco::plan(world, params, 0, &mut crate::executor::NoObserver, started)
        };
        let fresh = || World::new(crate::presets::preset("paper-four-threats").unwrap());
        // the world's fields are public: a move off the map made allowed, a direction whose
        // offset is not its move's, a turn set naming a direction that does not exist
        let mut off_map = fresh();
        off_map.lattice.free[0] = u16::MAX;
        off_map.lattice.radar_free[0] = u16::MAX;
        let mut offset = fresh();
        offset.lattice.offsets[3] += 1;
        let mut turn = fresh();
        turn.lattice.turns[0].push(16);
        for (world, what) in [
            (off_map, "a move that leaves the map is allowed"),
            (
                offset,
                "a direction's offset or length does not match its move",
            ),
            (turn, "a turn set names a direction that does not exist"),
        ] {
            match plan(&world) {
                Err(Error::Internal(m)) => assert_eq!(m, format!("the colony's lattice: {what}")),
                other => panic!("{what}: {:?}", other.map(|o| o.route)),
            }
        }
        assert!(plan(&fresh()).is_ok());
    }
}
