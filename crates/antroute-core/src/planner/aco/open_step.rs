//! The step of spaces with many slots per node (the 3D lattice's 16 headings x 7 layer changes):
//! `step` weighs every slot the turn limit allows after the last move, about 35 in 3D, most of
//! weight 0 (below the clearance, above the ceiling, seen by a radar). Here the wheel holds only
//! the open moves: the node's mask of non-zero weights (`MoveTable::open`) and the turn set's
//! mask, intersected and walked from the lowest bit up.
//!
//! Why the pick is `step`'s, bit for bit: a 3D turn set lists its slots in ascending order
//! (`Colony3d::new` sorts them), so the set bits come in the order `step` adds them; the slots
//! left out (weight 0, or a node visited) add exactly 0 there (`total + 0.0 == total`, the
//! cumulative sum repeats), so the sum is the same, and the first slot whose cumulative sum
//! exceeds the spin (one draw of the same stream) is the same slot.

use super::step::{
    Spun, advance_along, normal, not_normal, read, spin_over, turn_on_the_spot, uniform_open,
};
use super::trail::true_alpha;
use super::walk::{Lane, View};
use std::mem::MaybeUninit;

/// Whether a colony of slot width `D` steps with `open_step` (and its move table and hops keep
/// the masks): more slots than the 2D lattice's 16, and at most the 128 bits of a mask.
#[inline(always)]
pub(super) const fn uses_masks(d: usize) -> bool {
    d > 16 && d <= 128
}

/// `step` over the open moves only (see the module comment), for spaces that `uses_masks`; the
/// same result, with the same fallbacks when the wheel's sum is not a normal number.
#[inline(always)]
pub(super) fn open_step<
    const WANDER: bool,
    const MOVE: bool,
    const SPECULATE: bool,
    const D: usize,
>(
    view: &View<D>,
    lane: &mut Lane,
) -> Option<bool> {
    let hops = view.hops;
    let cell = lane.cell;
    // SAFETY: `cell` is a node (as in `step`), and the move table keeps one mask per node for a
    // width that `uses_masks` (`MoveTable::checked`, whose node count `check_fits` proved is this
    // space's); `prev` is 0 or a slot, below the slot count, at most D (as in `step`)
    let bits = unsafe { read(view.open, cell) & *hops.turn_masks.get_unchecked(lane.prev) };
    // a node's moves not written since the trail's last lazy fill all hold its value (lazy
    // fills come only with a trail per move, by node: `Colony::new`)
    // SAFETY: `fresh` has one stamp per node when it is not empty
    let stale =
        MOVE && !view.fresh.is_empty() && unsafe { read(view.fresh, cell) } != view.generation;
    // the wheel's first `len` entries are written before any is read: not zeroed for each
    // step (a memset of D x 9 bytes, 5 % of a 3D plan)
    let mut cumulative = [MaybeUninit::<f64>::uninit(); D];
    let mut slots = [MaybeUninit::<u8>::uninit(); D];
    let (total, len) = if stale {
        open_wheel::<WANDER, MOVE, true, D>(view, lane, bits, &mut cumulative, &mut slots)
    } else {
        open_wheel::<WANDER, MOVE, false, D>(view, lane, bits, &mut cumulative, &mut slots)
    };
    if !normal(total) {
        // SAFETY: as above, `prev` is below D
        let turns = unsafe { hops.turns.get_unchecked(lane.prev) };
        return match not_normal(total) {
            Spun::Degenerate => uniform_open::<WANDER, D>(view, lane, turns, turns.len),
            _ if WANDER => turn_on_the_spot::<MOVE, D>(view, lane),
            _ => Some(false),
        };
    }
    // SAFETY: the loop wrote entries 0 .. len of both (len <= D, above), and a normal sum
    // has a term: len >= 1
    let (cumulative, pick) = unsafe {
        let cumulative = std::slice::from_raw_parts(cumulative.as_ptr().cast::<f64>(), len);
        (
            cumulative,
            spin_over::<SPECULATE>(cumulative, total, &mut lane.rng),
        )
    };
    debug_assert!(pick < cumulative.len());
    // SAFETY: `spin_over` draws below the length it is given, `len`
    let k = unsafe { slots.get_unchecked(pick).assume_init() };
    let end = advance_along::<WANDER, D>(view, lane, k, hops.offset_of[k as usize % D]);
    if end.is_none() {
        prefetch_node(view, lane.cell, lane.prev);
    }
    end
}

/// The wheel of `open_step` over the slots of `bits` (the node's open moves within the turn
/// limit), from the lowest: their cumulative weights and slots in the first entries of
/// `cumulative` and `slots`, and (the sum, how many). `STALE`: the node holds the trail's lazy
/// fill in every slot, whose tau^alpha is then the same for every term (found once: the same
/// value, so the same terms).
#[inline(always)]
fn open_wheel<const WANDER: bool, const MOVE: bool, const STALE: bool, const D: usize>(
    view: &View<D>,
    lane: &Lane,
    bits: u128,
    cumulative: &mut [MaybeUninit<f64>; D],
    slots: &mut [MaybeUninit<u8>; D],
) -> (f64, usize) {
    let (weights, hops) = (view.weights, view.hops);
    let cell = lane.cell;
    let base = cell * view.dirs;
    // a written node's moves lie in its row of the trail (`Trail::rows`); read only when the
    // node is not stale, and only with a trail per move
    // SAFETY: `rows` has one entry per node when it is not empty (`Trail::new`)
    let row = if MOVE && !STALE && !view.rows.is_empty() {
        unsafe { read(view.rows, cell) as usize * view.dirs }
    } else {
        base
    };
    let here = view.margin + cell;
    let fill = true_alpha(view.fill_alpha, view.scale_alpha, view.lo_alpha);
    let mut total = 0.0;
    let mut len = 0;
    // the mask's two words in turn (the slots ascending), each walked from its lowest bit
    for (word, mut bits) in [bits as u64, (bits >> 64) as u64].into_iter().enumerate() {
        while bits != 0 {
            let k = word * 64 + bits.trailing_zeros() as usize;
            bits &= bits - 1;
            // SAFETY: a bit of a node's mask is a slot of non-zero weight, below the slot count
            // (at most D, `check_space`): `place_of` and `offset_of` have D entries, and the
            // slot's place is below the slot count (`Hops::new` copies the move table's places,
            // which `MoveTable::checked` proved a permutation of the slots), so `base + place`
            // indexes the weights. Such a move lands on a node (`MoveTable::checked`), so
            // `cell + offset` indexes a per-node trail and `here + offset` the visit places, as
            // in `step`; `len` counts the open slots, at most D. Per move, a node that is not
            // stale was written since the last fill, so its row is one `Trail::write_out` made:
            // `row + k` is below the rows in use x the slot count, the length of
            // `stored_alpha` (with lazy fills a block is a node's slots, `Colony::new`), or
            // without lazy fills `row` is `base`, inside the trail of a slot per move.
            unsafe {
                let offset = *hops.offset_of.get_unchecked(k);
                if !WANDER && lane.visited_at::<D>((here as isize + offset) as usize) {
                    continue;
                }
                let w = read(weights, base + *hops.place_of.get_unchecked(k) as usize);
                let tau = if STALE {
                    fill
                } else {
                    let slot = if MOVE {
                        row + k
                    } else {
                        (cell as isize + offset) as usize
                    };
                    true_alpha(
                        read(view.stored_alpha, slot),
                        view.scale_alpha,
                        view.lo_alpha,
                    )
                };
                total += f64::from(w) * tau;
                cumulative.get_unchecked_mut(len).write(total);
                slots.get_unchecked_mut(len).write(k as u8);
            }
            len += 1;
        }
    }
    (total, len)
}

/// Asks the caches for what the next step from `node` after a move along `slot` reads first:
/// the node's open mask, its trail's fill stamp and the cache lines of its row of move weights
/// that the turn set after `slot` lies on (`Hops::fetch`), so that they arrive while the
/// walker's other lanes step.
#[inline(always)]
fn prefetch_node<const D: usize>(view: &View<D>, node: usize, slot: usize) {
    prefetch(view.open, node);
    prefetch(view.fresh, node);
    prefetch(view.rows, node);
    let row = node * view.dirs;
    let (fetch, len) = (&view.hops.fetch[slot % D], view.hops.fetch_len[slot % D]);
    for &place in &fetch[..usize::from(len).min(fetch.len())] {
        prefetch(view.weights, row + usize::from(place));
    }
}

/// A hint that `slice[i]` will be read soon (x86-64: `prefetcht0`; elsewhere nothing).
#[inline(always)]
fn prefetch<T>(slice: &[T], i: usize) {
    // the address is only computed, never read through: `wrapping_add` keeps that defined for
    // any `i` (an empty `fresh`, an index past the end)
    let at = slice.as_ptr().wrapping_add(i).cast::<i8>();
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        // SAFETY: a prefetch only hints the caches: it reads nothing the program sees and never
        // faults, whatever the address (Intel SDM, PREFETCHh); SSE is part of x86-64
        unsafe { _mm_prefetch::<_MM_HINT_T0>(at) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = at;
}
