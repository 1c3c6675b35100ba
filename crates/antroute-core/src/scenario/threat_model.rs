//! The `[threat]` table: how radars' probabilities combine, P on the radius (eq. 1), the
//! safety margin, and risk mode with its scan period and budgets.

use super::{RadarSpec, is_zero};
use serde::{Deserialize, Serialize};

/// How the detection probabilities of several radars add up to the threat degree of a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Combine {
    /// The paper's accumulation: sum of P_i, capped at 1.
    #[default]
    Sum,
    /// Probabilistic union of independent radars: 1 - prod(1 - P_i).
    Union,
}

/// What a route may do about radar areas (`[threat] mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ThreatMode {
    /// The paper's: no route enters a radar area (P above `detection_at_radius`).
    #[default]
    Forbid,
    /// Routes, starts and targets may lie inside radar areas; the objective is the least
    /// detection probability (`threat::risk`) within a length budget, or the shortest route
    /// within a detection budget. No-fly zones stay forbidden.
    Risk,
}

impl ThreatMode {
    fn is_forbid(&self) -> bool {
        *self == ThreatMode::Forbid
    }
}

/// The threat model (eq. 1): `detection_at_radius` fixes C = P_r * radius^4 for every radar.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThreatModel {
    #[serde(default)]
    pub combine: Combine,
    #[serde(default = "default_detection_at_radius")]
    pub detection_at_radius: f64,
    /// The safety margin kept outside every radar area and no-fly zone, km (default 0, the
    /// paper's); a radar's or zone's own `margin_km` replaces it (see `margin`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub margin_km: f64,
    /// Whether routes keep out of radar areas (`forbid`, the default) or may enter them
    /// (`risk`).
    #[serde(default, skip_serializing_if = "ThreatMode::is_forbid")]
    pub mode: ThreatMode,
    /// How often every radar scans, s (a radar's own `scan_s` replaces it): a scan at distance
    /// d detects the UAV with eq. (1)'s P = C / d^4 (`threat::risk`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scan_s: Option<f64>,
    /// Risk mode: the longest route allowed, km; the least-risk route within it is planned.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_length_km: Option<f64>,
    /// Risk mode: the longest route allowed as a multiple of the shortest route that ignores
    /// the radars.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_length_factor: Option<f64>,
    /// Risk mode: the largest detection probability allowed; the shortest route within it is
    /// planned.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_detection: Option<f64>,
}

/// Default of a radar's scan period, s: a search radar turning at 6 rpm.
pub const DEFAULT_SCAN_S: f64 = 10.0;

/// What a risk-mode plan minimises, under which budget (`ThreatModel::budget`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Budget {
    /// The least-risk route of any length (no budget given).
    LeastRisk,
    /// The least-risk route no longer than this, km.
    Length(f64),
    /// The least-risk route no longer than this multiple of the shortest route ignoring
    /// radars.
    LengthFactor(f64),
    /// The shortest route whose detection probability is at most this.
    Detection(f64),
}

impl ThreatModel {
    /// The budget of a risk-mode plan (validation allows at most one of the three keys).
    pub fn budget(&self) -> Budget {
        match (
            self.max_length_km,
            self.max_length_factor,
            self.max_detection,
        ) {
            (Some(km), _, _) => Budget::Length(km),
            (_, Some(f), _) => Budget::LengthFactor(f),
            (_, _, Some(p)) => Budget::Detection(p),
            _ => Budget::LeastRisk,
        }
    }

    /// The scan period of `radar`, s: its own `scan_s`, else the model's, else the default.
    pub fn scan_s(&self, radar: &RadarSpec) -> f64 {
        radar.scan_s.or(self.scan_s).unwrap_or(DEFAULT_SCAN_S)
    }

    /// True in risk mode (`mode = "risk"`).
    pub fn risk(&self) -> bool {
        self.mode == ThreatMode::Risk
    }
}

fn default_detection_at_radius() -> f64 {
    0.1
}

impl Default for ThreatModel {
    fn default() -> Self {
        ThreatModel {
            combine: Combine::Sum,
            detection_at_radius: default_detection_at_radius(),
            margin_km: 0.0,
            mode: ThreatMode::Forbid,
            scan_s: None,
            max_length_km: None,
            max_length_factor: None,
            max_detection: None,
        }
    }
}
