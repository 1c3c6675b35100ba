//! The lattice motion model: the state is (cell, heading); a move goes to one of the 8 or 16 lattice
//! directions and may turn by at most the UAV's turn limit (the true angle between the two moves).
//! Which moves are possible from each cell (on the map, clear of no-fly zones, clear of radar areas)
//! is decided here once, with the exact swept-segment predicates of `geom`, for all planners.

use crate::geom::{self, Point};
use crate::scenario::{Scenario, UavSpec};
use crate::threat::ThreatField;
use std::collections::VecDeque;

/// Directions of the 8-heading lattice, counter-clockwise from east.
pub const DIRS_8: [(i32, i32); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// Directions of the 16-heading lattice (the 5 x 5 neighbourhood), counter-clockwise from east.
pub const DIRS_16: [(i32, i32); 16] = [
    (1, 0),
    (2, 1),
    (1, 1),
    (1, 2),
    (0, 1),
    (-1, 2),
    (-1, 1),
    (-2, 1),
    (-1, 0),
    (-2, -1),
    (-1, -1),
    (-1, -2),
    (0, -1),
    (1, -2),
    (1, -1),
    (2, -1),
];

/// The smallest angle between two 16-lattice directions, between (2, 1) and (1, 1): 18.43 deg.
pub const MIN_TURN_16_DEG: f64 = 18.434_948_822_922_01;

/// Slack for comparing angles computed with atan2 against a limit given in degrees.
const ANGLE_EPS_DEG: f64 = 1e-9;

/// The lattice directions of `headings` (8 or 16).
pub fn directions(headings: u32) -> &'static [(i32, i32)] {
    if headings == 8 { &DIRS_8 } else { &DIRS_16 }
}

fn dir_heading(d: (i32, i32)) -> f64 {
    geom::heading_deg(f64::from(d.0), f64::from(d.1))
}

/// Indices of the directions the first move may take: within the turn limit of a given start
/// heading, inside a given range, or any direction.
pub fn start_directions(uav: &UavSpec) -> Vec<u8> {
    let dirs = directions(uav.headings);
    (0..dirs.len() as u8)
        .filter(|&k| uav.start_heading_allowed(dir_heading(dirs[k as usize])))
        .collect()
}

/// The motion model of one scenario, shared by every lattice planner.
#[derive(Debug, Clone)]
pub struct Lattice {
    pub cols: usize,
    pub rows: usize,
    /// Cell coordinate of cell index 0 (the lower-left cell).
    pub origin: [i64; 2],
    pub dirs: &'static [(i32, i32)],
    /// Length of each direction's move, in cells.
    pub dir_len: Vec<f64>,
    pub dir_heading_deg: Vec<f64>,
    /// Change of the linear cell index for each direction.
    pub offsets: Vec<isize>,
    /// For each direction, the directions the next move may take (turn limit).
    pub turns: Vec<Vec<u8>>,
    /// Directions the first move may take.
    pub start_dirs: Vec<u8>,
    /// Per cell, bit k set if the move along direction k stays on the map and touches no no-fly zone.
    pub free: Vec<u16>,
    /// Per cell, bit k set if the move along direction k enters no radar area.
    pub radar_free: Vec<u16>,
}

impl Lattice {
    /// The scenario's lattice: its headings, turn limit and start heading rule.
    pub fn new(scenario: &Scenario, threats: &ThreatField) -> Self {
        Lattice::build(
            scenario,
            threats,
            directions(scenario.uav.headings),
            scenario.uav.turn_limit_deg,
            start_directions(&scenario.uav),
        )
    }

    /// The plain 8-connected grid with no turn limit, for the heading-free grid baselines.
    pub fn grid8(scenario: &Scenario, threats: &ThreatField) -> Self {
        Lattice::build(scenario, threats, &DIRS_8, 180.0, (0..8).collect())
    }

    fn build(
        scenario: &Scenario,
        threats: &ThreatField,
        dirs: &'static [(i32, i32)],
        turn_limit_deg: f64,
        start_dirs: Vec<u8>,
    ) -> Self {
        let [cols, rows] = [
            scenario.map.cells[0] as usize,
            scenario.map.cells[1] as usize,
        ];
        let dir_heading_deg: Vec<f64> = dirs.iter().map(|&d| dir_heading(d)).collect();
        let limit = turn_limit_deg + ANGLE_EPS_DEG;
        let turns = dir_heading_deg
            .iter()
            .map(|&h| {
                (0..dirs.len() as u8)
                    .filter(|&k| geom::turn_deg(h, dir_heading_deg[k as usize]) <= limit)
                    .collect()
            })
            .collect();
        let mut lattice = Lattice {
            cols,
            rows,
            origin: scenario.map.origin(),
            dirs,
            dir_len: dirs
                .iter()
                .map(|&(dx, dy)| f64::from(dx).hypot(f64::from(dy)))
                .collect(),
            dir_heading_deg,
            offsets: dirs
                .iter()
                .map(|&(dx, dy)| dy as isize * cols as isize + dx as isize)
                .collect(),
            turns,
            start_dirs,
            free: vec![0; cols * rows],
            radar_free: vec![0; cols * rows],
        };
        lattice.mark_moves(scenario, threats);
        lattice
    }

    fn mark_moves(&mut self, scenario: &Scenario, threats: &ThreatField) {
        for y in 0..self.rows {
            for x in 0..self.cols {
                let mut mask = 0u16;
                for (k, &(dx, dy)) in self.dirs.iter().enumerate() {
                    let (nx, ny) = (x as i64 + i64::from(dx), y as i64 + i64::from(dy));
                    if nx >= 0 && ny >= 0 && (nx as usize) < self.cols && (ny as usize) < self.rows
                    {
                        mask |= 1 << k;
                    }
                }
                self.free[y * self.cols + x] = mask;
                self.radar_free[y * self.cols + x] = mask;
            }
        }
        // Only cells near a zone or radar can have a move touching it: a move spans at most 2 cells.
        for zone in &scenario.no_fly {
            let poly = zone.points();
            let (x0, y0, x1, y1) = geom::bounds(&poly);
            self.clear_moves_near(
                x0,
                y0,
                x1,
                y1,
                |a, b| geom::segment_touches_polygon(a, b, &poly),
                false,
            );
        }
        for r in &threats.radars {
            let (c, rad) = (r.center, r.radius);
            self.clear_moves_near(
                c.x - rad,
                c.y - rad,
                c.x + rad,
                c.y + rad,
                |a, b| geom::segment_enters_circle(a, b, c, rad),
                true,
            );
        }
    }

    fn clear_moves_near(
        &mut self,
        x0: f64,
        y0: f64,
        x1: f64,
        y1: f64,
        blocks: impl Fn(Point, Point) -> bool,
        radar: bool,
    ) {
        let reach = 2.0;
        let to_col = |x: f64| (x - self.origin[0] as f64).clamp(0.0, (self.cols - 1) as f64);
        let to_row = |y: f64| (y - self.origin[1] as f64).clamp(0.0, (self.rows - 1) as f64);
        let (c0, c1) = (
            to_col(x0 - reach).floor() as usize,
            to_col(x1 + reach).ceil() as usize,
        );
        let (r0, r1) = (
            to_row(y0 - reach).floor() as usize,
            to_row(y1 + reach).ceil() as usize,
        );
        for row in r0..=r1 {
            for col in c0..=c1 {
                let idx = row * self.cols + col;
                let a = self.point(idx);
                for (k, &(dx, dy)) in self.dirs.iter().enumerate() {
                    let b = Point::new(a.x + f64::from(dx), a.y + f64::from(dy));
                    if blocks(a, b) {
                        let mask = if radar {
                            &mut self.radar_free
                        } else {
                            &mut self.free
                        };
                        mask[idx] &= !(1u16 << k);
                    }
                }
            }
        }
    }

    pub fn cell_count(&self) -> usize {
        self.cols * self.rows
    }

    /// Linear index of a cell coordinate that lies on the map.
    pub fn index(&self, cell: [i64; 2]) -> usize {
        ((cell[1] - self.origin[1]) as usize) * self.cols + (cell[0] - self.origin[0]) as usize
    }

    /// Cell coordinate of a linear index.
    pub fn cell(&self, idx: usize) -> [i64; 2] {
        [
            self.origin[0] + (idx % self.cols) as i64,
            self.origin[1] + (idx / self.cols) as i64,
        ]
    }

    /// Centre of a cell in cell units.
    pub fn point(&self, idx: usize) -> Point {
        let c = self.cell(idx);
        Point::new(c[0] as f64, c[1] as f64)
    }

    /// Moves allowed from a cell: on the map and clear of no-fly zones, and clear of radar areas
    /// when `avoid_radar`.
    #[inline]
    pub fn allowed(&self, idx: usize, avoid_radar: bool) -> u16 {
        if avoid_radar {
            self.free[idx] & self.radar_free[idx]
        } else {
            self.free[idx]
        }
    }

    /// The cell reached from `idx` along direction `dir` (the move must be allowed).
    #[inline]
    pub fn step(&self, idx: usize, dir: u8) -> usize {
        (idx as isize + self.offsets[dir as usize]) as usize
    }

    /// The directions a move may take after a move along `prev` (`None`: the first move).
    #[inline]
    pub fn next_dirs(&self, prev: Option<u8>) -> &[u8] {
        match prev {
            Some(d) => &self.turns[d as usize],
            None => &self.start_dirs,
        }
    }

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn scenario(extra: &str) -> Scenario {
        let text = format!(
            "start = [0, 0]\ntarget = [9, 9]\n[map]\ncells = [10, 10]\ncell_km = 3.0\norigin = [0, 0]\n{extra}"
        );
        Scenario::from_toml_str(&text, "t.toml").unwrap()
    }

    fn lattice(s: &Scenario) -> Lattice {
        Lattice::new(s, &ThreatField::new(s))
    }

    #[test]
    fn sixteen_headings_with_thirty_degrees_turn_one_step_either_way() {
        let l = lattice(&scenario(""));
        for (k, t) in l.turns.iter().enumerate() {
            let k = k as u8;
            let mut expected = vec![(k + 15) % 16, k, (k + 1) % 16];
            expected.sort();
            assert_eq!(t, &expected);
        }
        assert!((l.dir_heading_deg[1] - 26.565_051).abs() < 1e-6);
    }

    #[test]
    fn wider_limit_allows_more_turns() {
        let l = lattice(&scenario("[uav]\nturn_limit_deg = 45\n"));
        assert_eq!(l.turns[0], vec![0, 1, 2, 14, 15]);
        let l8 = lattice(&scenario("[uav]\nheadings = 8\nturn_limit_deg = 45\n"));
        assert_eq!(l8.turns[0], vec![0, 1, 7]);
    }

    #[test]
    fn start_heading_range_restricts_first_move() {
        let l = lattice(&scenario("[uav]\nstart_heading_range_deg = [0, 90]\n"));
        assert_eq!(l.start_dirs, vec![0, 1, 2, 3, 4]);
        let l = lattice(&scenario("[uav]\nstart_heading_deg = 45\n"));
        assert_eq!(l.start_dirs, vec![1, 2, 3]);
        let l = lattice(&scenario("[uav]\nstart_heading_range_deg = [350, 10]\n"));
        assert_eq!(l.start_dirs, vec![0]);
    }

    #[test]
    fn moves_off_the_map_are_not_allowed() {
        let l = lattice(&scenario(""));
        let corner = l.index([0, 0]);
        let mask = l.allowed(corner, true);
        assert_eq!(
            mask, 0b11111,
            "only the five directions from east to north stay on the map"
        );
    }

    #[test]
    fn swept_segment_through_a_radar_is_blocked_even_when_both_cells_are_outside() {
        // radar at (5, 4.5) radius 0.6: cells (4, 4) and (6, 5) are both outside, the move (2, 1) between them crosses it
        let s = scenario("[[radar]]\ncenter = [5, 4.5]\nradius = 0.6\n");
        let l = lattice(&s);
        let from = l.index([4, 4]);
        assert_eq!(l.free[from] & (1 << 1), 1 << 1);
        assert_eq!(l.radar_free[from] & (1 << 1), 0);
        assert_eq!(l.allowed(from, false) & (1 << 1), 1 << 1);
        assert_eq!(l.allowed(from, true) & (1 << 1), 0);
    }

    #[test]
    fn no_fly_zone_blocks_moves_that_touch_it() {
        let s = scenario("[[no_fly]]\npolygon = [[4.5, 3], [5.5, 3], [5.5, 8], [4.5, 8]]\n");
        let l = lattice(&s);
        let from = l.index([4, 5]);
        assert_eq!(l.free[from] & 1, 0, "east from (4, 5) crosses the zone");
        assert_eq!(l.free[from] & (1 << 8), 1 << 8, "west is clear");
    }

    #[test]
    fn enclosed_target_is_unreachable() {
        let ring: String = (0..12)
            .map(|k| {
                let a = f64::from(k) * std::f64::consts::TAU / 12.0;
                format!(
                    "[[radar]]\ncenter = [{}, {}]\nradius = 1.2\n",
                    9.0 + 3.0 * a.cos(),
                    9.0 + 3.0 * a.sin()
                )
            })
            .collect();
        let s = scenario(&ring);
        let l = lattice(&s);
        assert!(!l.reachable(l.index(s.start), l.index(s.target), true));
        assert!(l.reachable(l.index(s.start), l.index(s.target), false));
        let live = l.live_states(l.index(s.target), true);
        let start = l.index(s.start);
        assert!(l.start_dirs.iter().all(|&k| {
            let next = l.step(start, k);
            l.allowed(start, true) & (1 << k) == 0 || !live[next * 16 + k as usize]
        }));
    }

    #[test]
    fn states_facing_a_wall_too_closely_are_dead() {
        // heading east one cell from the east edge, with at most one 22-27 deg turn per move,
        // the UAV cannot turn back to a target behind it; heading west it can
        let s = scenario("");
        let l = lattice(&s);
        let live = l.live_states(l.index([0, 5]), true);
        let near_edge = l.index([8, 5]);
        assert!(
            !live[near_edge * 16],
            "east-bound at x = 8 hits the edge at x = 9"
        );
        assert!(live[near_edge * 16 + 8], "west-bound is fine");
        // the forward check agrees: from a live state the target is reachable
        assert!(l.reachable(l.index([8, 5]), l.index([0, 5]), true));
    }
}
