//! The lattice of one scenario: its directions and headings, the turns each move allows, the first
//! moves, the per-cell move marks, and the indexing of cells; built here, marked by `marking`.

use crate::geom::{self, Point};
use crate::scenario::Scenario;
use crate::scenario::headings::{DIRS_8, dir_heading, directions, start_directions};
use crate::threat::ThreatField;

/// Slack for comparing angles computed with atan2 against a limit given in degrees.
const ANGLE_EPS_DEG: f64 = 1e-9;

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
    /// Cells within `radius` cells of any cell of `route`, in increasing order: the corridor a local
    /// improvement searches.
    pub fn corridor(&self, route: &[usize], radius: f64) -> Vec<usize> {
        let lattice = self;
        let r = radius.ceil() as i64;
        let r2 = radius * radius;
        let mut cells = Vec::with_capacity(route.len() * (2 * r as usize + 1).pow(2));
        for &c in route {
            let (cx, cy) = ((c % lattice.cols) as i64, (c / lattice.cols) as i64);
            for dy in -r..=r {
                for dx in -r..=r {
                    let (x, y) = (cx + dx, cy + dy);
                    if x >= 0
                        && y >= 0
                        && (x as usize) < lattice.cols
                        && (y as usize) < lattice.rows
                        && ((dx * dx + dy * dy) as f64) <= r2
                    {
                        cells.push(y as usize * lattice.cols + x as usize);
                    }
                }
            }
        }
        cells.sort_unstable();
        cells.dedup();
        cells
    }

    /// The scenario's lattice: its headings, turn limit and start heading rule.
    pub fn new(scenario: &Scenario, threats: &ThreatField) -> Self {
        Lattice::new_within(scenario, threats, &|| false).expect("never given up")
    }

    /// `new`, giving up (None) when `give_up` says so; it is asked once per map row of every
    /// zone and radar.
    pub fn new_within(
        scenario: &Scenario,
        threats: &ThreatField,
        give_up: &dyn Fn() -> bool,
    ) -> Option<Self> {
        Lattice::build(
            scenario,
            threats,
            directions(scenario.uav.headings),
            scenario.uav.turn_limit_deg,
            start_directions(&scenario.uav),
            give_up,
        )
    }

    /// The plain 8-connected grid with no turn limit, for the heading-free grid baselines.
    pub fn grid8(scenario: &Scenario, threats: &ThreatField) -> Self {
        Lattice::build(scenario, threats, &DIRS_8, 180.0, (0..8).collect(), &|| {
            false
        })
        .expect("never given up")
    }

    fn build(
        scenario: &Scenario,
        threats: &ThreatField,
        dirs: &'static [(i32, i32)],
        turn_limit_deg: f64,
        start_dirs: Vec<u8>,
        give_up: &dyn Fn() -> bool,
    ) -> Option<Self> {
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
        lattice.mark_moves(scenario, threats, give_up)?;
        Some(lattice)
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
}
