//! What a fleet's plan gives back: every member's result (today's `PlanResult`, with the
//! member's name, departure and the speed it is timed at) and the fleet's figures, measured by
//! the fleet checker (`fleet::check`) from the members' routes and times alone.

use crate::planner::{PlanResult, Status};
use crate::scenario::fleet::Objective;
use serde::Serialize;

/// One member's part of a fleet's result.
#[derive(Debug, Clone, Serialize)]
pub struct MemberResult {
    pub name: String,
    /// When it leaves its start, s after the fleet's start.
    pub departure_s: f64,
    /// The speed its `time_s` is flown at, km/h: its `uav.speed_kmh`, or less where the fleet
    /// slowed it to arrive within the window.
    pub speed_kmh: f64,
    /// Whole turns of its tightest circle it flies to arrive within the window where slowing it
    /// to `fleet.min_speed_kmh` cannot (0: none; `fleet::loiter`), and where: the cell (x, y)
    /// it turns from, a point of its route (null without turns).
    pub loiter_turns: usize,
    pub loiter_at: Option<[f64; 2]>,
    /// Today's result of its route (its `time_s` from the fleet's start at `speed_kmh`).
    #[serde(flatten)]
    pub result: PlanResult,
}

/// The place and time where two members come closest.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Closest {
    /// The two members' names.
    pub members: [String; 2],
    pub time_s: f64,
    /// Where each of them is then, cell units (x, y) and, over terrain, m AMSL.
    pub points: [[f64; 2]; 2],
    #[serde(skip_serializing_if = "Option::is_none")]
    pub altitudes_m: Option<[f64; 2]>,
    pub distance_km: f64,
}

/// A fleet's plan: the fleet's figures, then each member's result.
#[derive(Debug, Clone, Serialize)]
pub struct FleetResult {
    pub scenario: String,
    /// `prioritised`, `cbs`, or a one-UAV planner (each member planned alone, uncoordinated).
    pub planner: String,
    pub seed: u64,
    pub parameters: serde_json::Value,
    /// `found` when every member has a route.
    pub status: Status,
    /// Every member's route feasible, no two members closer than `separation_km`, every arrival
    /// within the window.
    pub feasible: bool,
    pub objective: Objective,
    /// The fleet's cost: the sum or the largest of the members' lengths, km (null without a
    /// route for every member).
    pub cost_km: Option<f64>,
    pub separation_km: f64,
    pub arrival_window_s: Option<f64>,
    /// The least distance between two members in the air at one moment, km (null with fewer
    /// than two members in the air together).
    pub min_separation_km: Option<f64>,
    pub closest: Option<Closest>,
    /// Pairs of members closer than `separation_km` at some moment.
    pub separation_violations: usize,
    /// The last arrival's time after the first, s.
    pub arrival_spread_s: Option<f64>,
    /// Members arriving more than `arrival_window_s` after the first.
    pub arrival_violations: usize,
    /// Why a fleet planner ended early (its node or label limit, the time limit, a stop); null
    /// when it ran to its end.
    pub termination: Option<String>,
    /// With `cbs` stopped at its limit: the best lower bound on the fleet's cost it proved, km.
    pub lower_bound_km: Option<f64>,
    /// The fleet planner's work: `cbs`'s high-level nodes, labels the space-time searches
    /// expanded.
    pub nodes: Option<usize>,
    pub labels: Option<u64>,
    /// With `--certify`: the cost `cbs` proves optimal, its status (`found`, `no_path`, or
    /// `stopped (why)` at its limits, with the lower bound it proved), and cost / optimum - 1.
    pub optimal_cost_km: Option<f64>,
    pub optimal_status: Option<String>,
    pub optimality_gap: Option<f64>,
    pub optimal_lower_bound_km: Option<f64>,
    pub elapsed_ms: f64,
    /// The fleet's remarks (a window missed by how much, a member slowed); each member's own are
    /// in its result.
    pub warnings: Vec<String>,
    pub members: Vec<MemberResult>,
}
