//! A fleet's keys (`[fleet]` and `[[member]]`, docs/design-multi-uav.md): the data as read, and
//! each member's own scenario (`Scenario::member_scenarios`). A scenario without `[[member]]` is
//! a fleet of one, built from `start`, `target` and `[uav]` exactly as before; with them, every
//! member is the scenario with the member's start, target, altitudes and `[uav]` keys laid over
//! the fleet's. Their rules are in `validate_fleet`.

use super::{Scenario, UavSpec};
use serde::{Deserialize, Serialize};

/// Most members a fleet may have.
pub const MAX_MEMBERS: usize = 64;
/// Longest member name, in characters.
pub const MAX_MEMBER_NAME_CHARS: usize = 64;
/// Latest departure, s after the fleet's start (about 11.6 days).
pub const MAX_DEPARTURE_S: f64 = 1e6;
/// Largest separation asked between two members, km.
pub const MAX_SEPARATION_KM: f64 = 1e4;
/// Widest arrival window, s.
pub const MAX_ARRIVAL_WINDOW_S: f64 = 1e6;
/// The name of the one member of a scenario without `[[member]]`.
pub const SOLE_MEMBER_NAME: &str = "uav";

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

impl MemberSpec {
    /// A member called `name` that gives nothing else: the fleet's start, target and `[uav]`.
    pub fn named(name: impl Into<String>) -> Self {
        MemberSpec {
            name: name.into(),
            start: None,
            target: None,
            departure_s: 0.0,
            speed_kmh: None,
            max_load_factor: None,
            max_bank_deg: None,
            turn_model: None,
            turn_limit_deg: None,
            headings: None,
            start_heading_deg: None,
            start_heading_range_deg: None,
            min_clearance_m: None,
            ceiling_m: None,
            climb_angle_deg: None,
            altitude_step_m: None,
            start_alt_m: None,
            target_alt_m: None,
        }
    }

    /// Lays this member's `[uav]` keys over `uav` and returns the keys it gave, as `[uav]` names
    /// them. `max_load_factor` and `max_bank_deg` are two ways of giving one quantity, as are
    /// `start_heading_deg` and `start_heading_range_deg`: a member giving one of a pair replaces
    /// the fleet's other (a member of another type with a bank limit, not both).
    fn lay_over(&self, uav: &mut UavSpec) -> Vec<&'static str> {
        let mut given = Vec::new();
        macro_rules! required {
            ($($key:ident),*) => {$(
                if let Some(v) = self.$key {
                    uav.$key = v;
                    given.push(stringify!($key));
                }
            )*};
        }
        macro_rules! optional {
            ($($key:ident),*) => {$(
                if self.$key.is_some() {
                    uav.$key = self.$key;
                    given.push(stringify!($key));
                }
            )*};
        }
        required!(speed_kmh, turn_limit_deg, headings);
        if self.max_load_factor.is_some() || self.max_bank_deg.is_some() {
            uav.max_load_factor = None;
            uav.max_bank_deg = None;
        }
        if self.start_heading_deg.is_some() || self.start_heading_range_deg.is_some() {
            uav.start_heading_deg = None;
            uav.start_heading_range_deg = None;
        }
        optional!(
            max_load_factor,
            max_bank_deg,
            turn_model,
            start_heading_deg,
            start_heading_range_deg,
            min_clearance_m,
            ceiling_m,
            climb_angle_deg,
            altitude_step_m,
            start_alt_m,
            target_alt_m
        );
        given
    }
}

/// One member's own scenario, and which of its keys the member gave (`start`, `target`, and the
/// `[uav]` keys by their `[uav]` names), so that a refusal of it names the member's key.
pub(super) struct MemberScenario {
    pub scenario: Scenario,
    pub given: Vec<&'static str>,
}

impl Scenario {
    /// How the members cooperate: `[fleet]`, or without it no separation, no arrival window,
    /// the sum of the members' costs and no member slowed.
    pub fn fleet_spec(&self) -> FleetSpec {
        self.fleet.clone().unwrap_or_default()
    }

    /// The fleet's members, each as a one-UAV scenario of its own: `(name, scenario,
    /// departure_s)`. A member's scenario is this one with `[fleet]` and `[[member]]` removed,
    /// named `SCENARIO/MEMBER`, and the member's `start`, `target` and `[uav]` keys laid over
    /// the fleet's. Without `[[member]]` the fleet is one member, [`SOLE_MEMBER_NAME`], leaving
    /// at 0 s, whose scenario is this one unchanged but for `[fleet]`: today's scenario, planned
    /// to today's route.
    ///
    /// Each holds a copy of the scenario's radars and zones; the planners' memory check (the
    /// members times the per-member estimate) bounds what the fleet's worlds allocate from them.
    ///
    /// ```
    /// use antroute_core::Scenario;
    /// let text = r#"
    ///     name = "f"
    ///     start = [-5, 0]
    ///     target = [5, 0]
    ///     [map]
    ///     cells = [12, 12]
    ///     cell_km = 1.0
    ///     [[member]]
    ///     name = "a"
    ///     [[member]]
    ///     name = "b"
    ///     start = [-5, 4]
    ///     departure_s = 30
    ///     speed_kmh = 300
    /// "#;
    /// let s = Scenario::from_toml_str(text, "f.toml").unwrap();
    /// let members = s.member_scenarios();
    /// let (name, b, departure_s) = &members[1];
    /// assert_eq!((name.as_str(), b.name.as_str(), *departure_s), ("b", "f/b", 30.0));
    /// assert_eq!((b.start, b.target, b.uav.speed_kmh), ([-5, 4], [5, 0], 300.0));
    /// assert!(b.members.is_empty() && b.fleet.is_none());
    /// ```
    pub fn member_scenarios(&self) -> Vec<(String, Scenario, f64)> {
        if self.members.is_empty() {
            let mut one = self.clone();
            one.fleet = None;
            return vec![(SOLE_MEMBER_NAME.to_string(), one, 0.0)];
        }
        (0..self.members.len())
            .map(|i| {
                let m = &self.members[i];
                (
                    m.name.clone(),
                    self.member_scenario(i).scenario,
                    m.departure_s,
                )
            })
            .collect()
    }

    /// Member `i`'s own scenario (see [`Scenario::member_scenarios`]) and the keys it gave.
    pub(super) fn member_scenario(&self, i: usize) -> MemberScenario {
        let m = &self.members[i];
        let mut s = self.clone();
        s.fleet = None;
        s.members = Vec::new();
        s.name = format!("{}/{}", self.name, m.name);
        let mut given = Vec::new();
        if let Some(start) = m.start {
            s.start = start;
            given.push("start");
        }
        if let Some(target) = m.target {
            s.target = target;
            given.push("target");
        }
        given.extend(m.lay_over(&mut s.uav));
        MemberScenario { scenario: s, given }
    }
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}
