//! Searches over the (cell, heading) states of a lattice: which states can still reach the target,
//! and whether the target is reachable from a start at all.

use super::Lattice;
use std::collections::VecDeque;

impl Lattice {
    /// Which (cell, heading) states can still reach `target` by allowed moves obeying the turn
    /// limit: index `cell * headings + k` is the state after a move along direction k into `cell`.
    /// A backward breadth-first search from the target; moves into other states lead only to dead
    /// ends (a radar wall or map edge the UAV can no longer turn away from).
    pub fn live_states(&self, target: usize, avoid_radar: bool) -> Vec<bool> {
        let d = self.dirs.len();
        let mut reverse_turns: Vec<Vec<u8>> = vec![Vec::new(); d];
        for (k1, next) in self.turns.iter().enumerate() {
            for &k2 in next {
                reverse_turns[k2 as usize].push(k1 as u8);
            }
        }
        let mut live = vec![false; self.cell_count() * d];
        let mut queue: VecDeque<usize> = (0..d).map(|k| target * d + k).collect();
        for &s in &queue {
            live[s] = true;
        }
        while let Some(s) = queue.pop_front() {
            let (cell, k2) = (s / d, s % d);
            let (dx, dy) = self.dirs[k2];
            let (px, py) = (
                (cell % self.cols) as i64 - i64::from(dx),
                (cell / self.cols) as i64 - i64::from(dy),
            );
            if px < 0 || py < 0 || px as usize >= self.cols || py as usize >= self.rows {
                continue;
            }
            let prev = py as usize * self.cols + px as usize;
            if self.allowed(prev, avoid_radar) & (1 << k2) == 0 {
                continue;
            }
            for &k1 in &reverse_turns[k2] {
                let ps = prev * d + k1 as usize;
                if !live[ps] {
                    live[ps] = true;
                    queue.push_back(ps);
                }
            }
        }
        live
    }

    /// True if some sequence of allowed moves obeying the turn limit leads from `start` to `target`
    /// (breadth-first over the (cell, heading) states; cells may repeat, so this is a necessary
    /// condition for a route and a proof of `no_path` when false).
    pub fn reachable(&self, start: usize, target: usize, avoid_radar: bool) -> bool {
        self.reachable_within(start, target, avoid_radar, &|| false)
            .unwrap_or(false)
    }

    /// `reachable`, giving up (None) when `give_up` says so; it is asked every 4096 states.
    pub fn reachable_within(
        &self,
        start: usize,
        target: usize,
        avoid_radar: bool,
        give_up: &dyn Fn() -> bool,
    ) -> Option<bool> {
        let d = self.dirs.len();
        let mut seen = vec![false; self.cell_count() * d];
        let mut queue = VecDeque::new();
        let push = |idx: usize,
                    prev: Option<u8>,
                    seen: &mut Vec<bool>,
                    queue: &mut VecDeque<(usize, u8)>| {
            let mask = self.allowed(idx, avoid_radar);
            for &k in self.next_dirs(prev) {
                if mask & (1 << k) != 0 {
                    let next = self.step(idx, k);
                    let s = next * d + k as usize;
                    if !seen[s] {
                        seen[s] = true;
                        queue.push_back((next, k));
                    }
                }
            }
        };
        push(start, None, &mut seen, &mut queue);
        let mut popped = 0u32;
        while let Some((idx, k)) = queue.pop_front() {
            if idx == target {
                return Some(true);
            }
            popped = popped.wrapping_add(1);
            if popped.is_multiple_of(4096) && give_up() {
                return None;
            }
            push(idx, Some(k), &mut seen, &mut queue);
        }
        Some(false)
    }

    /// `reachable_within` (the same answer: whether some state at the target can be reached),
    /// searched depth first with the moves towards the smaller `guide` first, `guide` being the
    /// distance from every cell to the target keeping out of radar areas and ignoring the turn
    /// limit (`reach::distances_to`). Where a route exists the search follows it down the
    /// distance field and stops after about as many states as the route has moves, rather than
    /// after most of the lattice, breadth first. Keeping out of radar areas (`avoid_radar`), a
    /// cell of infinite distance cannot lead to the target with the turn limit either, and is
    /// never entered. Where the target cannot be reached, every state that can is visited, as
    /// breadth first.
    ///
    /// # Panics
    ///
    /// If `guide` does not hold one distance per cell (the world passes its own distance field).
    pub fn reachable_guided(
        &self,
        start: usize,
        target: usize,
        avoid_radar: bool,
        guide: &[f64],
        give_up: &dyn Fn() -> bool,
    ) -> Option<bool> {
        assert_eq!(guide.len(), self.cell_count(), "one distance per cell");
        let d = self.dirs.len();
        let hopeless = |cell: usize| avoid_radar && guide[cell].is_infinite();
        if hopeless(start) {
            return Some(false);
        }
        let mut seen = vec![false; self.cell_count() * d];
        let mut stack: Vec<(usize, u8)> = Vec::new();
        // a state's successors, pushed farthest first so that the nearest is taken next
        let push =
            |idx: usize, prev: Option<u8>, seen: &mut [bool], stack: &mut Vec<(usize, u8)>| {
                let mask = self.allowed(idx, avoid_radar);
                let from = stack.len();
                for &k in self.next_dirs(prev) {
                    if mask & (1 << k) != 0 {
                        let next = self.step(idx, k);
                        let s = next * d + k as usize;
                        if !seen[s] && !hopeless(next) {
                            seen[s] = true;
                            stack.push((next, k));
                        }
                    }
                }
                stack[from..].sort_by(|a, b| guide[b.0].total_cmp(&guide[a.0]));
            };
        push(start, None, &mut seen, &mut stack);
        let mut popped = 0u32;
        while let Some((idx, k)) = stack.pop() {
            if idx == target {
                return Some(true);
            }
            popped = popped.wrapping_add(1);
            if popped.is_multiple_of(4096) && give_up() {
                return None;
            }
            push(idx, Some(k), &mut seen, &mut stack);
        }
        Some(false)
    }
}
