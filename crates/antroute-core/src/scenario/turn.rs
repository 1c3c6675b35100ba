//! The aircraft's minimum turning radius, the one place it is computed: eq. (3) of the paper,
//! R = v^2 / (n g), or the radius of a level coordinated turn, R = v^2 / (g sqrt(n^2 - 1)) =
//! v^2 / (g tan(bank)), which is what an aircraft banked to load factor n actually flies.

use super::{STANDARD_GRAVITY, UavSpec};
use crate::error::num;
use serde::{Deserialize, Serialize};

/// Which formula gives the minimum turning radius (`uav.turn_model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TurnModel {
    /// Eq. (3), R = v^2 / (n g): the paper's approximation, within 0.2 % of a level turn at its
    /// 15 g, but half the true radius at a 30 deg bank (n = 1.155).
    Paper,
    /// A level coordinated turn, R = v^2 / (g sqrt(n^2 - 1)).
    Level,
}

/// Largest `uav.max_bank_deg`, degrees (beyond it the load factor 1 / cos(bank) passes 5.8 g and
/// the radius shrinks towards zero).
pub const MAX_BANK_DEG: f64 = 80.0;

/// Load factor of eq. (3) when neither `max_load_factor` nor `max_bank_deg` is given (the paper's).
pub const DEFAULT_LOAD_FACTOR: f64 = 15.0;

/// Below this load factor eq. (3) is more than 5.7 % smaller than a level turn, and every plan
/// warns while `turn_model` is `"paper"`.
pub const PAPER_WARNING_BELOW_LOAD_FACTOR: f64 = 3.0;

/// v^2 / g in km, for v in km/h.
fn v2_over_g_km(speed_kmh: f64) -> f64 {
    let v = speed_kmh / 3.6;
    v * v / STANDARD_GRAVITY / 1000.0
}

impl UavSpec {
    /// The maximum load factor n, g: `max_load_factor`, or 1 / cos(bank) with `max_bank_deg`,
    /// or the paper's 15 g.
    pub fn load_factor(&self) -> f64 {
        match (self.max_load_factor, self.max_bank_deg) {
            (Some(n), _) => n,
            (None, Some(bank)) => 1.0 / bank.to_radians().cos(),
            (None, None) => DEFAULT_LOAD_FACTOR,
        }
    }

    /// The formula in effect: `turn_model`, or by default eq. (3) with a load factor and the
    /// level turn with a bank angle (a bank angle only has the level-turn meaning).
    pub fn turn_model(&self) -> TurnModel {
        self.turn_model.unwrap_or(if self.max_bank_deg.is_some() {
            TurnModel::Level
        } else {
            TurnModel::Paper
        })
    }

    /// Minimum turning radius in km by eq. (3), R = v^2 / (n g), whichever model is in effect.
    ///
    /// ```
    /// use antroute_core::scenario::UavSpec;
    /// let uav = UavSpec { speed_kmh: 3600.0, max_load_factor: Some(15.0), ..UavSpec::default() };
    /// assert!((uav.r_min_paper_km() - 6.798).abs() < 1e-3);
    /// ```
    pub fn r_min_paper_km(&self) -> f64 {
        v2_over_g_km(self.speed_kmh) / self.load_factor() // eq. (3)
    }

    /// Minimum turning radius in km of a level coordinated turn, R = v^2 / (g sqrt(n^2 - 1)),
    /// or v^2 / (g tan(bank)) with `max_bank_deg`, whichever model is in effect.
    ///
    /// ```
    /// use antroute_core::scenario::UavSpec;
    /// let uav = UavSpec { speed_kmh: 3600.0, max_load_factor: Some(2.0), ..UavSpec::default() };
    /// let v2_g = 1000.0_f64.powi(2) / 9.80665 / 1000.0;
    /// assert!((uav.r_min_level_km() - v2_g / 3.0_f64.sqrt()).abs() < 1e-12);
    /// ```
    pub fn r_min_level_km(&self) -> f64 {
        let v2_g = v2_over_g_km(self.speed_kmh);
        match (self.max_load_factor, self.max_bank_deg) {
            (None, Some(bank)) => v2_g / bank.to_radians().tan(),
            _ => {
                let n = self.load_factor();
                v2_g / (n * n - 1.0).sqrt()
            }
        }
    }

    /// Minimum turning radius in km, the one every planner and checker uses: eq. (3) with
    /// `turn_model = "paper"`, the level turn with `"level"` (see `turn_model`).
    pub fn r_min_km(&self) -> f64 {
        match self.turn_model() {
            TurnModel::Paper => self.r_min_paper_km(),
            TurnModel::Level => self.r_min_level_km(),
        }
    }

    /// The warning of a plan whose eq. (3) radius is well below the level turn's (load factor
    /// under 3 with `turn_model = "paper"`), naming the key that fixes it; None otherwise.
    pub fn turn_model_warning(&self) -> Option<String> {
        let n = self.load_factor();
        if self.turn_model() != TurnModel::Paper || n >= PAPER_WARNING_BELOW_LOAD_FACTOR {
            return None;
        }
        let (paper, level) = (self.r_min_paper_km(), self.r_min_level_km());
        Some(format!(
            "uav.max_load_factor = {} is under 3: eq. 3 (R = v^2 / (n g)) gives R_min = {paper:.3} km, \
             {:.1} % smaller than the {level:.3} km of a level coordinated turn (v^2 / (g sqrt(n^2 - 1))), \
             so the route may ask for turns the aircraft cannot fly; set uav.turn_model = \"level\"",
            num(n),
            100.0 * (1.0 - paper / level)
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    const BASE: &str = "name = \"t\"\nstart = [0, 0]\ntarget = [9, 9]\n[map]\ncells = [10, 10]\n\
                        cell_km = 20.0\norigin = [0, 0]\n[uav]\nspeed_kmh = 3600\n";

    fn scenario(uav: &str) -> Scenario {
        Scenario::from_toml_str(&format!("{BASE}{uav}\n"), "s.toml").unwrap()
    }

    fn message(uav: &str) -> String {
        Scenario::from_toml_str(&format!("{BASE}{uav}\n"), "s.toml")
            .unwrap_err()
            .to_string()
    }

    // v^2 / g at 3600 km/h, km
    const V2_G: f64 = 1000.0 * 1000.0 / 9.80665 / 1000.0;

    #[test]
    fn the_two_models_agree_at_15_g_and_part_at_low_load_factors() {
        for (n, paper_short_by) in [(15.0, 0.0022), (2.0, 0.134), (1.155, 0.4995)] {
            let paper = scenario(&format!("max_load_factor = {n}"));
            let level = scenario(&format!("max_load_factor = {n}\nturn_model = \"level\""));
            let want_paper = V2_G / n;
            let want_level = V2_G / (n * n - 1.0_f64).sqrt();
            assert!((paper.uav.r_min_km() - want_paper).abs() < 1e-12, "{n}");
            assert!((level.uav.r_min_km() - want_level).abs() < 1e-12, "{n}");
            for s in [&paper, &level] {
                assert!((s.uav.r_min_paper_km() - want_paper).abs() < 1e-12);
                assert!((s.uav.r_min_level_km() - want_level).abs() < 1e-12);
            }
            let short = 1.0 - want_paper / want_level;
            assert!((short - paper_short_by).abs() < 5e-4, "{n}: {short}");
        }
        // the paper's 15 g: 6.798 km by eq. 3, 6.813 km level
        let s = scenario("max_load_factor = 15");
        assert!((s.uav.r_min_km() - 6.798).abs() < 1e-3);
        assert!((s.uav.r_min_level_km() - 6.813).abs() < 1e-3);
    }

    #[test]
    fn a_bank_angle_gives_the_level_turn_radius() {
        let s = scenario("max_bank_deg = 30");
        let want = V2_G / 30.0_f64.to_radians().tan();
        assert!((s.uav.r_min_km() - want).abs() < 1e-12);
        assert_eq!(s.uav.turn_model(), TurnModel::Level);
        assert!((s.uav.load_factor() - 1.1547).abs() < 1e-4);
        assert_eq!(s.uav.turn_model_warning(), None);
        // the same as the load factor of a 30 deg bank, level
        let n = scenario("max_load_factor = 1.1547005383792517\nturn_model = \"level\"");
        assert!((n.uav.r_min_km() - want).abs() < 1e-9);
    }

    #[test]
    fn a_low_load_factor_with_eq_3_is_warned_about_naming_the_fix() {
        assert_eq!(
            scenario("max_load_factor = 2").warnings(),
            [
                "uav.max_load_factor = 2 is under 3: eq. 3 (R = v^2 / (n g)) gives R_min = 50.986 km, \
              13.4 % smaller than the 58.873 km of a level coordinated turn (v^2 / (g sqrt(n^2 - 1))), \
              so the route may ask for turns the aircraft cannot fly; set uav.turn_model = \"level\""
            ]
        );
        assert!(
            scenario("max_load_factor = 2\nturn_model = \"level\"")
                .warnings()
                .is_empty()
        );
        assert!(scenario("max_load_factor = 3").warnings().is_empty());
        assert!(scenario("").warnings().is_empty());
    }

    #[test]
    fn bad_turn_keys_are_refused_naming_the_field() {
        assert_eq!(
            message("max_load_factor = 2\nmax_bank_deg = 30"),
            "s.toml:11: uav.max_bank_deg: give either max_load_factor or max_bank_deg, not both"
        );
        assert_eq!(
            message("max_bank_deg = 85"),
            "s.toml:10: uav.max_bank_deg: must be more than 0 and at most 80 degrees, got 85"
        );
        assert_eq!(
            message("max_bank_deg = 0"),
            "s.toml:10: uav.max_bank_deg: must be more than 0 and at most 80 degrees, got 0"
        );
        assert_eq!(
            message("max_load_factor = 1\nturn_model = \"level\""),
            "s.toml:10: uav.max_load_factor: must be more than 1 and at most 100 g (with \
             turn_model = \"level\" the radius v^2 / (g sqrt(n^2 - 1)) needs n > 1), got 1"
        );
        assert_eq!(
            message("max_load_factor = 0.5\nturn_model = \"level\""),
            "s.toml:10: uav.max_load_factor: must be more than 1 and at most 100 g (with \
             turn_model = \"level\" the radius v^2 / (g sqrt(n^2 - 1)) needs n > 1), got 0.5"
        );
        assert_eq!(
            message("max_bank_deg = 30\nturn_model = \"paper\""),
            "s.toml:11: uav.turn_model: \"paper\" (eq. 3) needs max_load_factor; a bank angle \
             gives the level turn's radius v^2 / (g tan(bank)): drop turn_model or set it to \
             \"level\""
        );
        assert!(message("turn_model = \"dubins\"").starts_with("s.toml:10: uav.turn_model: "));
    }

    #[test]
    fn the_turn_keys_survive_a_round_trip() {
        let s = scenario("max_bank_deg = 25\nturn_model = \"level\"");
        assert_eq!(Scenario::from_toml_str(&s.to_toml(), "a.toml").unwrap(), s);
        assert_eq!(Scenario::from_json_str(&s.to_json(), "a.json").unwrap(), s);
    }
}
