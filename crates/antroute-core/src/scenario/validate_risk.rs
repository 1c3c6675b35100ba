//! The rules of risk mode's keys (`threat.mode`, `threat.scan_s`, the budgets), which
//! `validate::RULES` lists in their place.

use super::Scenario;
use super::rules::{in_range, range_text, refuse as err};
use crate::error::{Result, num};

/// Risk mode plans on flat maps only.
pub(super) fn threat_mode(s: &Scenario, source: &str) -> Result<()> {
    if s.threat.risk() && s.terrain.is_some() {
        return err(
            source,
            "threat.mode",
            "\"risk\" plans on flat maps only for now: not with [terrain] (keep mode = \"forbid\" \
             there, or plan the flat twin)"
                .to_string(),
        );
    }
    Ok(())
}

/// Scan periods, s: from a millisecond to a day.
pub(super) const SCAN_S_RANGE: (f64, f64) = (1e-3, 86_400.0);
/// A length budget, km.
pub(super) const BUDGET_KM_RANGE: (f64, f64) = (1e-6, 1e9);
/// A length budget as a multiple of the shortest route.
pub(super) const BUDGET_FACTOR_RANGE: (f64, f64) = (1.0, 1e6);

pub(super) fn scan_periods(s: &Scenario, source: &str) -> Result<()> {
    if let Some(v) = s.threat.scan_s {
        in_range(source, "threat.scan_s", v, "period in s", SCAN_S_RANGE, "s")?;
    }
    for (i, r) in s.radars.iter().enumerate() {
        if let Some(v) = r.scan_s {
            in_range(
                source,
                &format!("radar[{i}].scan_s"),
                v,
                "period in s",
                SCAN_S_RANGE,
                "s",
            )?;
        }
    }
    Ok(())
}

pub(super) fn budget(s: &Scenario, source: &str) -> Result<()> {
    let t = &s.threat;
    let given: Vec<&str> = [
        ("max_length_km", t.max_length_km.is_some()),
        ("max_length_factor", t.max_length_factor.is_some()),
        ("max_detection", t.max_detection.is_some()),
    ]
    .iter()
    .filter(|(_, set)| *set)
    .map(|(name, _)| *name)
    .collect();
    let Some(first) = given.first() else {
        return Ok(());
    };
    let field = format!("threat.{first}");
    if !t.risk() {
        return err(
            source,
            &field,
            "is a budget of risk mode: set threat.mode = \"risk\" with it".to_string(),
        );
    }
    if given.len() > 1 {
        return err(
            source,
            &field,
            format!(
                "give one budget, not {}",
                given
                    .iter()
                    .map(|g| format!("threat.{g}"))
                    .collect::<Vec<_>>()
                    .join(" and ")
            ),
        );
    }
    if let Some(km) = t.max_length_km {
        in_range(source, &field, km, "number of km", BUDGET_KM_RANGE, "km")?;
    }
    if let Some(f) = t.max_length_factor
        && !(f.is_finite() && (BUDGET_FACTOR_RANGE.0..=BUDGET_FACTOR_RANGE.1).contains(&f))
    {
        return err(
            source,
            &field,
            format!(
                "must be {}, got {}",
                range_text(BUDGET_FACTOR_RANGE, "(times the shortest route)"),
                num(f)
            ),
        );
    }
    if let Some(p) = t.max_detection
        && !(p.is_finite() && p > 0.0 && p <= 1.0)
    {
        return err(
            source,
            &field,
            format!(
                "must be a probability more than 0 and at most 1, got {}",
                num(p)
            ),
        );
    }
    Ok(())
}
