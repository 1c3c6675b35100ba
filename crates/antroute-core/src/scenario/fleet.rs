//! A fleet's keys (`[fleet]` and `[[member]]`, docs/design-multi-uav.md): the data as read. A
//! scenario without `[[member]]` is a fleet of one, built from `start`, `target` and `[uav]`
//! exactly as before; with them, every member is the scenario with the member's start, target,
//! altitudes and `[uav]` keys laid over the fleet's.

use serde::{Deserialize, Serialize};

/// What the fleet's cost adds up: the sum of the members' lengths, or the longest.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    #[default]
    Sum,
    Max,
}

/// `[fleet]`: how the members cooperate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FleetSpec {
    /// The least distance between any two members in the air at the same moment, km (3D over
    /// terrain); 0: no separation asked.
    #[serde(default)]
    pub separation_km: f64,
    /// Every member at its target within this many seconds of the first; absent: arrivals are
    /// not coordinated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arrival_window_s: Option<f64>,
    #[serde(default)]
    pub objective: Objective,
    /// The slowest a member may be flown to meet the arrival window, km/h; absent: each member
    /// flies at its `speed_kmh`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_speed_kmh: Option<f64>,
}

/// `[[member]]`: one UAV of the fleet. Every key but `name` is optional; a `[uav]` key given
/// here replaces the fleet's `[uav]` value for this member only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MemberSpec {
    pub name: String,
    /// Start cell (default: the scenario's `start`).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::pair::optional_pair::<_, _, super::pair::Xy>"
    )]
    pub start: Option<[i64; 2]>,
    /// Target cell (default: the scenario's `target`).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::pair::optional_pair::<_, _, super::pair::Xy>"
    )]
    pub target: Option<[i64; 2]>,
    /// When it leaves its start, s after the fleet's start (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub departure_s: f64,
    // the `[uav]` keys a member may override, each as in `[uav]`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_kmh: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_load_factor: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_bank_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn_model: Option<super::TurnModel>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn_limit_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub headings: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_heading_deg: Option<f64>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "super::pair::optional_pair::<_, _, super::pair::FromTo>"
    )]
    pub start_heading_range_deg: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_clearance_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ceiling_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub climb_angle_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub altitude_step_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_alt_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_alt_m: Option<f64>,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}
