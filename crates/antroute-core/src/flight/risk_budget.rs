//! Risk mode in flight: a replan keeps the budget the mission took off with. At each commit
//! point the budget left is the take-off budget less what the route up to it spent: its length,
//! and its detection (`1 - (1 - b) / (1 - p_flown)`, so that the whole route's detection is at
//! most `b`). The flown part's detection counts every radar known by then over the whole of it,
//! as the checker of the flown path does (`check::check_flown`): a pop-up cannot say when it was
//! switched on, so the account is the conservative one. A budget already spent leaves the
//! least one the scenario's rules allow, which no route keeps: the replan then finds none.

use super::Flight;
use crate::error::Result;
use crate::scenario::{Budget, Scenario};
use crate::threat::ThreatField;
use crate::threat::risk::{Risk, detection};
use crate::world::World;

/// The smallest budgets the scenario's rules allow (`validate_risk`): what a spent one becomes.
const LEAST_KM: f64 = 1e-6;
const LEAST_DETECTION: f64 = f64::MIN_POSITIVE;

/// The take-off length budget of `world` in km, in risk mode: `max_length_km`, or
/// `max_length_factor` times the shortest route's length (radar areas open, from the start
/// before take-off); None without a length budget.
pub(super) fn length_budget_km(world: &World) -> Result<Option<f64>> {
    let s = world.scenario();
    if !s.threat.risk() {
        return Ok(None);
    }
    Ok(match s.threat.budget() {
        Budget::Length(km) => Some(km),
        Budget::LengthFactor(factor) => crate::planner::pareto::shortest_cells(world, || true)?
            .map(|cells| factor * cells * s.map.cell_km),
        Budget::LeastRisk | Budget::Detection(_) => None,
    })
}

impl Flight {
    /// Sets the world's budget (its start the commit point `c` of the track) to what is left
    /// of the take-off budget after the track's route up to `c`. Nothing outside risk mode.
    pub(super) fn keep_risk_budget(&mut self, c: usize) -> Result<()> {
        if !self.base.threat.risk() {
            return Ok(());
        }
        let flown = &self.track.points[..=c];
        let length_km = self.length_budget_km.map(|b| {
            let spent: f64 =
                flown.windows(2).map(|w| w[0].dist(w[1])).sum::<f64>() * self.base.map.cell_km;
            (b - spent).max(LEAST_KM)
        });
        let detection_left = self.base.threat.max_detection.map(|b| {
            let p = flown_detection(&self.base, &self.radars_known(), flown);
            if p >= 1.0 {
                LEAST_DETECTION
            } else {
                (1.0 - (1.0 - b) / (1.0 - p)).max(LEAST_DETECTION)
            }
        });
        self.world.set_risk_budget(length_km, detection_left)
    }

    /// Every radar known so far, switched off or not.
    fn radars_known(&self) -> Vec<crate::scenario::RadarSpec> {
        self.radars.iter().map(|k| k.threat.clone()).collect()
    }
}

/// The detection probability of the path `points` (cells) against `radars`.
fn flown_detection(
    base: &Scenario,
    radars: &[crate::scenario::RadarSpec],
    points: &[crate::geom::Point],
) -> f64 {
    let mut all = base.clone();
    all.events.clear();
    all.radars = radars.to_vec();
    let threats = ThreatField::new(&all);
    let risk = Risk::new(&all, &threats.radars);
    detection(points.windows(2).map(|w| risk.hazard(w[0], w[1])).sum())
}
