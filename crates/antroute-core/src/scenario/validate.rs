//! The allowed range of every value of a 2D scenario, as rules of the table (`rules`): one check
//! per key, in the order `Scenario::validate` runs them. The ranges keep every derived quantity
//! (R_min, the map's extent in km, C = P_r radius^4, squared distances) finite and every
//! coordinate exact.

use super::rules::{
    CELL_KM_RANGE, Check, Items, LOAD_FACTOR_RANGE, MAX_COORDINATE, MAX_HEADING_DEG,
    MIN_DETECTION_AT_RADIUS, RADIUS_RANGE, Rule, SPEED_KMH_RANGE, TYPE, in_range, range_text,
    refuse as err,
};
use super::validate_places::{
    endpoint, radar_center, radar_count, radar_radius, target, zone_count, zone_polygon,
};
use super::validate_risk::{
    BUDGET_FACTOR_RANGE, BUDGET_KM_RANGE, SCAN_S_RANGE, budget, scan_periods, threat_mode,
};
use super::{
    DEFAULT_SCAN_S, MAX_BANK_DEG, MAX_MAP_CELLS, MAX_MAP_SIDE, MAX_MARGIN_KM, MAX_NO_FLY_ZONES,
    MAX_NOTES, MAX_POLYGON_VERTICES, MAX_RADARS, MAX_TOTAL_VERTICES, Scenario, TurnModel,
};
use crate::error::{Error, Result, num, pair};

/// The 2D rules, in the order they are checked; `validate_3d::RULES` follow.
pub(super) static RULES: &[Rule] = &[
    Rule::new(
        "name",
        || "any text (default \"unnamed\")".to_string(),
        Check::With(TYPE),
    ),
    Rule::new(
        "description",
        || "one line of text".to_string(),
        Check::With(TYPE),
    ),
    Rule::new(
        "notes",
        || format!("at most {MAX_NOTES} remarks of at most 500 characters each"),
        Check::Whole(notes),
    ),
    Rule::new(
        "map.cells",
        || {
            format!(
                "[columns, rows]: whole numbers from 2 to {MAX_MAP_SIDE} each, at most \
                 {MAX_MAP_CELLS} cells"
            )
        },
        Check::Whole(map_cells),
    ),
    Rule::new(
        "map.origin",
        || {
            format!(
                "[x, y] cells: every cell of the map within [-{MAX_COORDINATE}, {MAX_COORDINATE}]"
            )
        },
        Check::Whole(map_origin),
    ),
    Rule::new(
        "map.cell_km",
        || range_text(CELL_KM_RANGE, "km"),
        Check::Whole(|s, source| {
            in_range(
                source,
                "map.cell_km",
                s.map.cell_km,
                "number of km",
                CELL_KM_RANGE,
                "km",
            )
        }),
    ),
    Rule::new(
        "map.geo_origin",
        || {
            "[lat, lon]: latitude in [-90, 90], longitude in [-180, 180] degrees; the map within \
             2000 km of it and below latitude 85"
                .to_string()
        },
        Check::Whole(geo_origin),
    ),
    Rule::new(
        "map.cruise_alt_m",
        || "in [-500, 100000] metres".to_string(),
        Check::Whole(cruise_alt),
    ),
    Rule::new(
        "map.alt_reference",
        || "\"relative\", \"amsl\" or \"terrain\"".to_string(),
        Check::With(TYPE),
    ),
    Rule::new(
        "uav.speed_kmh",
        || range_text(SPEED_KMH_RANGE, "km/h"),
        Check::Whole(|s, source| {
            in_range(
                source,
                "uav.speed_kmh",
                s.uav.speed_kmh,
                "speed in km/h",
                SPEED_KMH_RANGE,
                "km/h",
            )
        }),
    ),
    Rule::new(
        "uav.max_load_factor",
        || {
            let (lo, hi) = LOAD_FACTOR_RANGE;
            format!(
                "more than {} and at most {} g; not with max_bank_deg",
                num(lo),
                num(hi)
            )
        },
        Check::Whole(load_factor),
    ),
    Rule::new(
        "uav.max_bank_deg",
        || format!("more than 0 and at most {} degrees", num(MAX_BANK_DEG)),
        Check::Whole(bank),
    ),
    Rule::new(
        "uav.turn_model",
        || "\"paper\" (needs max_load_factor) or \"level\"".to_string(),
        Check::Whole(turn_model),
    ),
    Rule::new(
        "uav.turn_limit_deg",
        || "in (0, 180] degrees".to_string(),
        Check::Whole(turn_limit),
    ),
    Rule::new(
        "uav.headings",
        || {
            format!(
                "8 (with turn_limit_deg at least 45) or 16 (with turn_limit_deg at least {:.2})",
                super::headings::MIN_TURN_16_DEG
            )
        },
        Check::Whole(headings),
    ),
    Rule::new(
        "uav.start_heading_deg",
        || {
            "an angle from -360 to 360 degrees, not with start_heading_range_deg; a lattice \
             heading within the turn limit of it"
                .to_string()
        },
        Check::Whole(start_heading),
    ),
    Rule::new(
        "uav.start_heading_range_deg",
        || "[from, to]: two angles from -360 to 360 degrees holding a lattice heading".to_string(),
        Check::Whole(start_heading_range),
    ),
    Rule::new(
        "threat.detection_at_radius",
        || {
            format!(
                "a probability from {} to below 1",
                num(MIN_DETECTION_AT_RADIUS)
            )
        },
        Check::Whole(detection_at_radius),
    ),
    Rule::new(
        "threat.combine",
        || "\"sum\" or \"union\"".to_string(),
        Check::With(TYPE),
    ),
    Rule::new(
        "threat.mode",
        || {
            "\"forbid\" (the default: no route enters a radar area) or \"risk\" (routes, starts \
             and targets may lie inside radar areas; the least detection probability is planned; \
             flat maps only)"
                .to_string()
        },
        Check::Whole(threat_mode),
    ),
    Rule::new(
        "threat.scan_s",
        || {
            format!(
                "{} (default {})",
                range_text(SCAN_S_RANGE, "s"),
                num(DEFAULT_SCAN_S)
            )
        },
        Check::Whole(scan_periods),
    ),
    Rule::new(
        "radar[].scan_s",
        || range_text(SCAN_S_RANGE, "s"),
        Check::With("threat.scan_s"),
    ),
    Rule::new(
        "threat.max_length_km",
        || {
            format!(
                "{}; with mode = \"risk\" only, and at most one of max_length_km, \
                 max_length_factor and max_detection",
                range_text(BUDGET_KM_RANGE, "km")
            )
        },
        Check::Whole(budget),
    ),
    Rule::new(
        "threat.max_length_factor",
        || {
            range_text(
                BUDGET_FACTOR_RANGE,
                "times the shortest route ignoring radars",
            )
        },
        Check::With("threat.max_length_km"),
    ),
    Rule::new(
        "threat.max_detection",
        || "a probability more than 0 and at most 1".to_string(),
        Check::With("threat.max_length_km"),
    ),
    Rule::new(
        "radar",
        || format!("at most {MAX_RADARS} radars"),
        Check::Whole(radar_count),
    ),
    Rule::new(
        "radar[].center",
        || format!("[x, y] cells from -{MAX_COORDINATE} to {MAX_COORDINATE}"),
        Check::Each(Items::Radars, radar_center),
    ),
    Rule::new(
        "radar[].radius",
        || range_text(RADIUS_RANGE, "cells"),
        Check::Each(Items::Radars, radar_radius),
    ),
    Rule::new("radar[].name", || "any text".to_string(), Check::With(TYPE)),
    Rule::new(
        "no_fly",
        || {
            format!(
                "at most {MAX_NO_FLY_ZONES} zones of at most {MAX_TOTAL_VERTICES} vertices in all"
            )
        },
        Check::Whole(zone_count),
    ),
    Rule::new(
        "no_fly[].polygon",
        || {
            format!(
                "a simple ring of 3 to {MAX_POLYGON_VERTICES} [x, y] vertices from \
                 -{MAX_COORDINATE} to {MAX_COORDINATE}, of non-zero area"
            )
        },
        Check::Each(Items::Zones, zone_polygon),
    ),
    Rule::new(
        "no_fly[].name",
        || "any text".to_string(),
        Check::With(TYPE),
    ),
    Rule::new(
        "start",
        || {
            "[x, y] cells on the map, outside every radar area (but with mode = \"risk\") and \
             no-fly zone"
                .to_string()
        },
        Check::Whole(|s, source| endpoint(s, "start", s.start, source)),
    ),
    Rule::new(
        "target",
        || {
            "[x, y] cells on the map, outside every radar area (but with mode = \"risk\") and \
             no-fly zone, not the start"
                .to_string()
        },
        Check::Whole(target),
    ),
    Rule::new(
        "threat.margin_km",
        || {
            format!(
                "a distance from 0 to {} km; the start and the target outside every margin",
                num(MAX_MARGIN_KM)
            )
        },
        Check::Whole(|s, source| s.validate_margins(source)),
    ),
    Rule::new(
        "radar[].margin_km",
        || format!("a distance from 0 to {} km", num(MAX_MARGIN_KM)),
        Check::With("threat.margin_km"),
    ),
    Rule::new(
        "no_fly[].margin_km",
        || format!("a distance from 0 to {} km", num(MAX_MARGIN_KM)),
        Check::With("threat.margin_km"),
    ),
];

fn notes(s: &Scenario, source: &str) -> Result<()> {
    if s.notes.len() > MAX_NOTES || s.notes.iter().any(|n| n.chars().count() > 500) {
        return err(
            source,
            "notes",
            format!("at most {MAX_NOTES} remarks of at most 500 characters each"),
        );
    }
    Ok(())
}

fn map_cells(s: &Scenario, source: &str) -> Result<()> {
    let m = &s.map;
    for (k, axis) in ["columns", "rows"].iter().enumerate() {
        if m.cells[k] < 2 {
            return err(
                source,
                &format!("map.cells[{k}]"),
                format!("the map needs at least 2 {axis}, got {}", m.cells[k]),
            );
        }
        if m.cells[k] > MAX_MAP_SIDE {
            return Err(Error::limit(
                source,
                format!("map.cells[{k}]"),
                format!(
                    "at most {MAX_MAP_SIDE} {axis} are supported, got {}",
                    m.cells[k]
                ),
            ));
        }
    }
    let total = u64::from(m.cells[0]) * u64::from(m.cells[1]);
    if total > MAX_MAP_CELLS {
        return Err(Error::limit(
            source,
            "map.cells",
            format!("at most {MAX_MAP_CELLS} cells are supported, got {total}"),
        ));
    }
    Ok(())
}

/// Checked before anything adds the cells to the origin, which could overflow.
fn map_origin(s: &Scenario, source: &str) -> Result<()> {
    let (m, max) = (&s.map, MAX_COORDINATE);
    if let Some(o) = m.origin
        && (0..2).any(|k| o[k] < -max || o[k].saturating_add(i64::from(m.cells[k]) - 1) > max)
    {
        return err(
            source,
            "map.origin",
            format!(
                "the map's cells must lie within [-{max}, {max}] on each axis, got an origin of \
                 [{}, {}] with {} x {} cells",
                o[0], o[1], m.cells[0], m.cells[1]
            ),
        );
    }
    Ok(())
}

fn geo_origin(s: &Scenario, source: &str) -> Result<()> {
    let m = &s.map;
    let Some([lat, lon]) = m.geo_origin else {
        return Ok(());
    };
    if !(lat.is_finite() && (-90.0..=90.0).contains(&lat)) {
        return err(
            source,
            "map.geo_origin",
            format!(
                "the latitude must be in [-90, 90] degrees, got {}",
                num(lat)
            ),
        );
    }
    if !(lon.is_finite() && (-180.0..=180.0).contains(&lon)) {
        return err(
            source,
            "map.geo_origin",
            format!(
                "the longitude must be in [-180, 180] degrees, got {}",
                num(lon)
            ),
        );
    }
    // a local east-north projection is only faithful well away from the poles
    let o = m.origin();
    let reach_km = (0..2)
        .map(|k| {
            let lo = o[k] as f64;
            let hi = (o[k] + i64::from(m.cells[k]) - 1) as f64;
            lo.abs().max(hi.abs()) * m.cell_km
        })
        .fold(0.0, f64::max);
    const KM_PER_DEGREE_LATITUDE: f64 = 111.32;
    let farthest = lat.abs() + reach_km / KM_PER_DEGREE_LATITUDE;
    if farthest > 85.0 || reach_km > 2000.0 {
        return err(
            source,
            "map.geo_origin",
            format!(
                "the map reaches {reach_km:.0} km from its origin at latitude {}, up to \
                 latitude {farthest:.1}: keep it within 2000 km of the origin and below \
                 latitude 85",
                num(lat)
            ),
        );
    }
    Ok(())
}

fn cruise_alt(s: &Scenario, source: &str) -> Result<()> {
    let alt = s.map.cruise_alt_m;
    if !(alt.is_finite() && (-500.0..=100_000.0).contains(&alt)) {
        return err(
            source,
            "map.cruise_alt_m",
            format!("must be in [-500, 100000] metres, got {}", num(alt)),
        );
    }
    Ok(())
}

/// `max_load_factor` (not with `max_bank_deg`), in range.
fn load_factor(s: &Scenario, source: &str) -> Result<()> {
    let u = &s.uav;
    let Some(n) = u.max_load_factor else {
        return Ok(());
    };
    if u.max_bank_deg.is_some() {
        return err(
            source,
            "uav.max_bank_deg",
            "give either max_load_factor or max_bank_deg, not both".to_string(),
        );
    }
    if !(n.is_finite() && n > 0.0) {
        return err(
            source,
            "uav.max_load_factor",
            format!("must be a positive finite load factor, got {}", num(n)),
        );
    }
    let (n_lo, n_hi) = LOAD_FACTOR_RANGE;
    if !(n > n_lo && n <= n_hi) {
        let why = if u.turn_model == Some(TurnModel::Level) {
            "with turn_model = \"level\" the radius v^2 / (g sqrt(n^2 - 1)) needs n > 1"
        } else {
            "at 1 g a level turn is impossible"
        };
        return err(
            source,
            "uav.max_load_factor",
            format!(
                "must be more than {} and at most {} g ({why}), got {}",
                num(n_lo),
                num(n_hi),
                num(n)
            ),
        );
    }
    Ok(())
}

fn bank(s: &Scenario, source: &str) -> Result<()> {
    match s.uav.max_bank_deg {
        Some(bank) if !(bank.is_finite() && bank > 0.0 && bank <= MAX_BANK_DEG) => err(
            source,
            "uav.max_bank_deg",
            format!(
                "must be more than 0 and at most {} degrees, got {}",
                num(MAX_BANK_DEG),
                num(bank)
            ),
        ),
        _ => Ok(()),
    }
}

/// A bank angle gives the level turn's radius: eq. 3 needs a load factor.
fn turn_model(s: &Scenario, source: &str) -> Result<()> {
    let u = &s.uav;
    if u.max_bank_deg.is_some() && u.turn_model == Some(TurnModel::Paper) {
        return err(
            source,
            "uav.turn_model",
            "\"paper\" (eq. 3) needs max_load_factor; a bank angle gives the level turn's \
             radius v^2 / (g tan(bank)): drop turn_model or set it to \"level\""
                .to_string(),
        );
    }
    Ok(())
}

fn turn_limit(s: &Scenario, source: &str) -> Result<()> {
    let limit = s.uav.turn_limit_deg;
    if !(limit.is_finite() && limit > 0.0 && limit <= 180.0) {
        return err(
            source,
            "uav.turn_limit_deg",
            format!("must be in (0, 180] degrees, got {}", num(limit)),
        );
    }
    Ok(())
}

/// 8 or 16 headings, and a turn limit that allows a turn between them.
fn headings(s: &Scenario, source: &str) -> Result<()> {
    let u = &s.uav;
    match u.headings {
        8 if u.turn_limit_deg < 45.0 => err(
            source,
            "uav.turn_limit_deg",
            format!(
                "with 8 headings the moves are 45 deg apart, so a {} deg limit allows no turn at all; use headings = 16 or a limit of at least 45 deg",
                num(u.turn_limit_deg)
            ),
        ),
        16 if u.turn_limit_deg < super::headings::MIN_TURN_16_DEG => err(
            source,
            "uav.turn_limit_deg",
            format!(
                "with 16 headings the closest moves are {:.2} deg apart, so a {} deg limit allows no turn at all",
                super::headings::MIN_TURN_16_DEG,
                num(u.turn_limit_deg)
            ),
        ),
        8 | 16 => Ok(()),
        h => err(source, "uav.headings", format!("must be 8 or 16, got {h}")),
    }
}

/// A heading the user gives: at most [`MAX_HEADING_DEG`] in magnitude (false for NaN).
fn heading(h: f64) -> bool {
    h.abs() <= MAX_HEADING_DEG
}

fn start_heading(s: &Scenario, source: &str) -> Result<()> {
    let u = &s.uav;
    if u.start_heading_deg.is_some() && u.start_heading_range_deg.is_some() {
        return err(
            source,
            "uav.start_heading_deg",
            "give either start_heading_deg or start_heading_range_deg, not both".to_string(),
        );
    }
    if let Some(h) = u.start_heading_deg
        && !heading(h)
    {
        return err(
            source,
            "uav.start_heading_deg",
            format!("must be an angle from -360 to 360 degrees, got {}", num(h)),
        );
    }
    Ok(())
}

/// The range in bounds, then some lattice heading allowed first (by the start heading or the range).
fn start_heading_range(s: &Scenario, source: &str) -> Result<()> {
    let u = &s.uav;
    if let Some(r) = u.start_heading_range_deg
        && !(heading(r[0]) && heading(r[1]))
    {
        return err(
            source,
            "uav.start_heading_range_deg",
            format!(
                "must be two angles from -360 to 360 degrees, got {}",
                pair(r)
            ),
        );
    }
    if super::headings::start_directions(u).is_empty() {
        return match u.start_heading_deg {
            Some(_) => err(
                source,
                "uav.start_heading_deg",
                "no lattice heading lies within the turn limit of it".to_string(),
            ),
            None => err(
                source,
                "uav.start_heading_range_deg",
                "contains no lattice heading: widen the range".to_string(),
            ),
        };
    }
    Ok(())
}

fn detection_at_radius(s: &Scenario, source: &str) -> Result<()> {
    let p = s.threat.detection_at_radius;
    if !(p.is_finite() && p > 0.0 && p < 1.0) {
        return err(
            source,
            "threat.detection_at_radius",
            format!("must be a probability in (0, 1), got {}", num(p)),
        );
    }
    if p < MIN_DETECTION_AT_RADIUS {
        return err(
            source,
            "threat.detection_at_radius",
            format!(
                "must be at least {}, got {}",
                num(MIN_DETECTION_AT_RADIUS),
                num(p)
            ),
        );
    }
    Ok(())
}
