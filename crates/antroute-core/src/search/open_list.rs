//! The open list of the exact search (`search::astar_observed`): a radix heap (Ahuja, Mehlhorn,
//! Orlin and Tarjan, 1990) over the bits of the f-value, for keys that mostly never fall below
//! the last one taken (A* with a consistent bound). It pops exactly what a binary heap of the
//! same entries pops, in the same order: the smallest f, among equal f the larger g, then the
//! smaller state. A binary heap over 25 M entries (the 3D lattice's 33.5 M states, docs/performance.md)
//! spends its time in cache misses while sifting; here an entry moves down a few buckets, each a
//! vector appended to, and only the entries of exactly the smallest f sit in a (small) heap.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// One entry of the open list: a state reached at cost `g`, with `f` = g + its lower bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Entry {
    pub f: f64,
    pub g: f64,
    pub state: usize,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // smallest f first; among equal f the deeper state (larger g), then the smaller index
        other
            .f
            .total_cmp(&self.f)
            .then(self.g.total_cmp(&other.g))
            .then(other.state.cmp(&self.state))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The radix key of an f-value: unsigned integers in `f64::total_cmp`'s order (the sign bit set
/// on non-negative values, every bit flipped on negative ones).
#[inline]
fn key(f: f64) -> u64 {
    let bits = f.to_bits();
    if bits >> 63 == 0 {
        bits | 1 << 63
    } else {
        !bits
    }
}

/// The open list. Invariant: every entry in `buckets` has a key above `last`, in bucket
/// b - 1 where b - 1 is the highest bit in which its key differs from `last`; the entries of key
/// `last` are in `current`, those below it (a bound consistent only up to rounding puts a
/// successor an ulp below its parent) in `below`. So the smallest entry is `below`'s top if
/// there is one, else `current`'s, else in the first non-empty bucket, which is then spread over
/// the lower buckets by its smallest key.
pub(crate) struct OpenList {
    last: u64,
    below: BinaryHeap<Entry>,
    current: BinaryHeap<Entry>,
    buckets: [Vec<Entry>; 64],
}

impl OpenList {
    pub(crate) fn new() -> Self {
        OpenList {
            last: 0,
            below: BinaryHeap::new(),
            current: BinaryHeap::new(),
            buckets: std::array::from_fn(|_| Vec::new()),
        }
    }

    #[inline]
    pub(crate) fn push(&mut self, entry: Entry) {
        let k = key(entry.f);
        match k.cmp(&self.last) {
            Ordering::Less => self.below.push(entry),
            Ordering::Equal => self.current.push(entry),
            Ordering::Greater => {
                let b = 63 - (k ^ self.last).leading_zeros() as usize;
                self.buckets[b].push(entry);
            }
        }
    }

    /// The smallest entry (in `Entry`'s order), taken out.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<Entry> {
        if let Some(e) = self.below.pop() {
            return Some(e);
        }
        if self.current.is_empty() {
            let b = self.buckets.iter().position(|b| !b.is_empty())?;
            let mut spread = std::mem::take(&mut self.buckets[b]);
            self.last = spread.iter().map(|e| key(e.f)).min()?;
            // each goes to a lower bucket (or `current`): it shares with the new `last` every
            // bit from b up
            for e in spread.drain(..) {
                self.push(e);
            }
            // the emptied vector keeps its capacity for the next entries of this bucket
            self.buckets[b] = spread;
        }
        self.current.pop()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64Mcg;

    #[test]
    fn the_keys_follow_total_cmp() {
        let values = [
            f64::NEG_INFINITY,
            -1e300,
            -1.0,
            -f64::MIN_POSITIVE,
            -0.0,
            0.0,
            5e-324,
            1.0,
            1.0 + f64::EPSILON,
            321.656,
            f64::MAX,
            f64::INFINITY,
        ];
        for a in values {
            for b in values {
                assert_eq!(key(a).cmp(&key(b)), a.total_cmp(&b), "{a} {b}");
            }
        }
    }

    #[test]
    fn it_pops_what_a_binary_heap_pops_in_the_same_order() {
        // a search's pattern: pops interleaved with pushes of keys mostly at or above the last
        // popped, with exact ties of f (and of g), and some keys below (an inconsistent bound)
        let mut rng = Pcg64Mcg::seed_from_u64(16);
        for case in 0..200 {
            let mut open = OpenList::new();
            let mut heap = BinaryHeap::new();
            let mut state = 0usize;
            let mut last_f = 0.0f64;
            for round in 0..2000 {
                let pushes = rng.random_range(0..6);
                for _ in 0..pushes {
                    let r: f64 = rng.random();
                    let f = match case % 4 {
                        // coarse values: many exact ties
                        0 => last_f + (r * 8.0).floor() * 0.25,
                        // a little below the last one now and then
                        1 if r < 0.1 => last_f - r,
                        _ => last_f + r * 3.0,
                    };
                    let g = (rng.random::<f64>() * 4.0).floor();
                    state += 1;
                    let e = Entry {
                        f,
                        g,
                        state: state % 997,
                    };
                    open.push(e);
                    heap.push(e);
                }
                if round % 3 != 0 {
                    let (a, b) = (open.pop(), heap.pop());
                    assert_eq!(a, b, "case {case} round {round}");
                    if let Some(e) = a {
                        last_f = e.f;
                    }
                }
            }
            while let Some(e) = heap.pop() {
                assert_eq!(open.pop(), Some(e), "case {case} draining");
            }
            assert_eq!(open.pop(), None);
        }
    }
}
