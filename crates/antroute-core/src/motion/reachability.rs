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
}
