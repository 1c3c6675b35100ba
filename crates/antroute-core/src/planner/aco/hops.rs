//! A space's moves as the hot loop's fixed-size tables: the slots allowed after each slot, their
//! offsets, masks and lengths, where the move table keeps each slot, and what a step prefetches.

use super::space::ColonySpace;

/// A space's moves as fixed-size tables of width `D` for the hot loop: the slots allowed after
/// each slot with their node index offsets, those of the first move, and the length of each slot.
pub(super) struct Hops<const D: usize> {
    /// The slots allowed after a move along each slot (entries past `slot_count` are empty).
    pub(super) turns: [TurnSet<D>; D],
    /// The slots of the first move.
    pub(super) first: TurnSet<D>,
    pub(super) len: [f64; D],
    /// The number of slots allowed after every move when it is the same for all, else 0.
    pub(super) uniform: usize,
    /// Every slot, whatever the heading: the moves of a wander ant that turns on the spot.
    pub(super) all: TurnSet<D>,
    /// Per slot, the slots allowed after it as a mask (bit k: slot k; for `open_step`, whose
    /// spaces have at most 128 slots), and each slot's node index offset.
    pub(super) turn_masks: [u128; D],
    pub(super) offset_of: [isize; D],
    /// Per slot, its place in a node's row of the move table (`MoveTable::place`, below the
    /// slot count), and for `open_step` the places of a row to prefetch for the turn set after
    /// it (`FETCH` at most, `fetch_len` of them): one in each cache line its slots' weights
    /// lie on.
    pub(super) place_of: [u8; D],
    pub(super) fetch: [[u8; FETCH]; D],
    pub(super) fetch_len: [u8; D],
}

/// The most places of a row `open_step` prefetches for a turn set (the 3D lattice's take 4 or
/// 5: 35 weights in one or two runs); a set spread wider is prefetched in part (a prefetch
/// is only a hint).
pub(super) const FETCH: usize = 8;

/// Places of a row that fall in every cache line the weights at `places` (sorted) lie on,
/// wherever the row starts: in each run of consecutive places its first, every 16th (64 bytes
/// of f32) after it and its last; `FETCH` at most.
fn fetch_places(places: &[u8]) -> ([u8; FETCH], u8) {
    let per_line = (64 / std::mem::size_of::<f32>()) as u8;
    let mut out = Vec::new();
    let mut i = 0;
    while i < places.len() {
        let mut j = i;
        while j + 1 < places.len() && places[j + 1] == places[j] + 1 {
            j += 1;
        }
        let (a, b) = (places[i], places[j]);
        out.extend((a..b).step_by(per_line as usize));
        out.push(b);
        i = j + 1;
    }
    out.truncate(FETCH);
    let mut fetch = [0u8; FETCH];
    fetch[..out.len()].copy_from_slice(&out);
    (fetch, out.len() as u8)
}

/// The slots allowed after one slot, padded to a multiple of 256 bytes so that a step finds its
/// set with a shift rather than a multiplication (1.5-2 % of a MAX-MIN plan on the paper's map,
/// where `D` = 16 makes it 256 bytes).
#[derive(Clone, Copy)]
#[repr(align(256))]
pub(super) struct TurnSet<const D: usize> {
    pub(super) dirs: [u8; D],
    /// The node index offset of each of `dirs`.
    pub(super) offsets: [isize; D],
    pub(super) len: usize,
}

impl<const D: usize> TurnSet<D> {
    /// No slot.
    const EMPTY: Self = TurnSet {
        dirs: [0; D],
        offsets: [0; D],
        len: 0,
    };
}

impl<const D: usize> Hops<D> {
    /// The tables of `space`, whose slot tables `step::check_space` proved to fit them, and of
    /// its move table's places `place` (one per slot, below the slot count: `MoveTable`).
    pub(super) fn new<S: ColonySpace<D>>(space: &S, place: &[u8]) -> Self {
        let set = |ks: &[u8]| {
            let mut t = TurnSet::EMPTY;
            t.dirs[..ks.len()].copy_from_slice(ks);
            for (o, &k) in t.offsets.iter_mut().zip(ks) {
                *o = space.slot_offset(k as usize);
            }
            t.len = ks.len();
            t
        };
        let slots = space.slot_count();
        let mut turns = [TurnSet::EMPTY; D];
        for (k, turn) in turns.iter_mut().enumerate().take(slots) {
            *turn = set(space.next_slots(k));
        }
        let mut len = [0f64; D];
        for (k, l) in len.iter_mut().enumerate().take(slots) {
            *l = space.slot_length(k);
        }
        let first = space.next_slots(0).len();
        let uniform = if (0..slots).all(|k| space.next_slots(k).len() == first) {
            first
        } else {
            0
        };
        let every: Vec<u8> = (0..slots as u8).collect();
        let mut turn_masks = [0u128; D];
        let mut offset_of = [0isize; D];
        let mut place_of = [0u8; D];
        place_of[..slots].copy_from_slice(&place[..slots]);
        let mut fetch = [[0u8; FETCH]; D];
        let mut fetch_len = [0u8; D];
        if super::open_step::uses_masks(D) {
            for k in 0..slots {
                turn_masks[k] = space.next_slots(k).iter().fold(0, |mask, &s| mask | 1 << s);
                offset_of[k] = space.slot_offset(k);
                let mut places: Vec<u8> = space
                    .next_slots(k)
                    .iter()
                    .map(|&s| place[s as usize])
                    .collect();
                places.sort_unstable();
                (fetch[k], fetch_len[k]) = fetch_places(&places);
            }
        }
        Hops {
            turns,
            first: set(space.start_slots()),
            len,
            uniform,
            all: set(&every),
            turn_masks,
            offset_of,
            place_of,
            fetch,
            fetch_len,
        }
    }

    /// The mean number of slots allowed after a move, over the `slots` slots.
    pub(super) fn mean_choices(&self, slots: usize) -> f64 {
        self.turns[..slots].iter().map(|t| t.len).sum::<usize>() as f64 / slots as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prefetched_places_fall_in_every_cache_line_a_turn_set_lies_on() {
        // the 3D lattice's turn sets in its heading-major rows (16 headings x 7 layer changes):
        // 5 neighbouring headings, wrapping round, and sets of other shapes; for every start of
        // the row within a cache line (4-byte weights)
        let sets: Vec<Vec<u8>> = (0..16u8)
            .map(|h| {
                let mut s: Vec<u8> = (0..5u8)
                    .flat_map(|i| {
                        let k = (h + 14 + i) % 16;
                        (0..7u8).map(move |dl| k * 7 + dl)
                    })
                    .collect();
                s.sort_unstable();
                s
            })
            .chain([
                vec![0],
                vec![3, 5, 9],
                (0..40).collect(),
                (60..112).step_by(3).collect(),
            ])
            .collect();
        for set in &sets {
            let (fetch, len) = fetch_places(set);
            let fetched = &fetch[..len as usize];
            assert!(
                fetched.iter().all(|p| set.contains(p)),
                "{set:?}: {fetched:?}"
            );
            if (len as usize) == FETCH {
                // a set spread wider than FETCH lines is prefetched in part
                continue;
            }
            for start in 0..16usize {
                let line = |p: u8| (start + p as usize) / 16;
                for &p in set {
                    assert!(
                        fetched.iter().any(|&q| line(q) == line(p)),
                        "set {set:?} from offset {start}: the line of place {p} is not fetched"
                    );
                }
            }
        }
        // the 3D lattice's sets take 4 or 5 lines
        for set in &sets[..16] {
            assert!((4..=5).contains(&fetch_places(set).1), "{set:?}");
        }
    }
}
