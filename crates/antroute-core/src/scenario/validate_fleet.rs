//! The rules of a fleet's keys (`[fleet]`, `[[member]]`), checked after every other rule: the
//! fleet's own ranges, the members' names and departures, and each member's own scenario (the
//! scenario with the member's keys laid over it, `Scenario::member_scenarios`) through today's
//! rules, its refusals relocated to the member: a key the member gave is named as
//! `member[i].KEY`, a key of the fleet's keeps its name with `member[i] (NAME): ` before the
//! message.

use super::fleet::{
    MAX_ARRIVAL_WINDOW_S, MAX_DEPARTURE_S, MAX_MEMBER_NAME_CHARS, MAX_MEMBERS, MAX_SEPARATION_KM,
    MemberScenario,
};
use super::rules::{Check, Items, Rule, SPEED_KMH_RANGE, TYPE, in_range, range_text, within};
use super::{Scenario, rules::refuse as err};
use crate::error::{Error, Result, num};

/// The rule of a member's `[uav]` key: checked by the `[uav]` key's own rule on the member's
/// scenario.
macro_rules! member_uav_key {
    ($key:ident) => {
        Rule::new(
            concat!("member[].", stringify!($key)),
            || {
                concat!(
                    "as uav.",
                    stringify!($key),
                    ", for this member (default: the fleet's [uav] value)"
                )
                .to_string()
            },
            Check::With(concat!("uav.", stringify!($key))),
        )
    };
}

/// The fleet's rules, in the order they are checked, after `rules::LATER`.
pub(super) static RULES: &[Rule] = &[
    Rule::new(
        "fleet",
        || {
            "how the members cooperate: separation_km, arrival_window_s, objective, \
             min_speed_kmh; without [[member]] the fleet is the one UAV of start, target and [uav]"
                .to_string()
        },
        Check::With(TYPE),
    ),
    Rule::new(
        "fleet.separation_km",
        || {
            format!(
                "{}; 0 (the default): no separation",
                range_text((0.0, MAX_SEPARATION_KM), "km")
            )
        },
        Check::Whole(separation),
    ),
    Rule::new(
        "fleet.arrival_window_s",
        || {
            format!(
                "{}; absent: arrivals not coordinated",
                range_text((0.0, MAX_ARRIVAL_WINDOW_S), "s")
            )
        },
        Check::Whole(arrival_window),
    ),
    Rule::new(
        "fleet.objective",
        || "\"sum\" (the default) or \"max\" of the members' costs".to_string(),
        Check::With(TYPE),
    ),
    Rule::new(
        "member",
        || format!("at most {MAX_MEMBERS} members"),
        Check::Whole(member_count),
    ),
    Rule::new(
        "member[].name",
        || {
            format!(
                "text of 1 to {MAX_MEMBER_NAME_CHARS} characters, without / or \\ or control \
                 characters (it names the member's files); no two members with the same name"
            )
        },
        Check::Each(Items::Members, name),
    ),
    Rule::new(
        "member[].departure_s",
        || {
            format!(
                "{} after the fleet's start (default 0)",
                range_text((0.0, MAX_DEPARTURE_S), "s")
            )
        },
        Check::Each(Items::Members, departure),
    ),
    Rule::new(
        "member[].start",
        || {
            "[x, y] cells as start (default: the scenario's start); the member's scenario, the \
             scenario with the member's keys, valid as one UAV's"
                .to_string()
        },
        Check::Each(Items::Members, member_scenario),
    ),
    Rule::new(
        "member[].target",
        || "[x, y] cells as target (default: the scenario's target)".to_string(),
        Check::With("target"),
    ),
    member_uav_key!(speed_kmh),
    member_uav_key!(max_load_factor),
    member_uav_key!(max_bank_deg),
    member_uav_key!(turn_model),
    member_uav_key!(turn_limit_deg),
    member_uav_key!(headings),
    member_uav_key!(start_heading_deg),
    member_uav_key!(start_heading_range_deg),
    member_uav_key!(min_clearance_m),
    member_uav_key!(ceiling_m),
    member_uav_key!(climb_angle_deg),
    member_uav_key!(altitude_step_m),
    member_uav_key!(start_alt_m),
    member_uav_key!(target_alt_m),
    Rule::new(
        "fleet.min_speed_kmh",
        || {
            format!(
                "{}, at most every member's speed_kmh; absent: no member is slowed",
                range_text(SPEED_KMH_RANGE, "km/h")
            )
        },
        Check::Whole(min_speed),
    ),
];

fn separation(s: &Scenario, source: &str) -> Result<()> {
    match &s.fleet {
        Some(f) => within(
            source,
            "fleet.separation_km",
            f.separation_km,
            (0.0, MAX_SEPARATION_KM),
            "km",
        ),
        None => Ok(()),
    }
}

fn arrival_window(s: &Scenario, source: &str) -> Result<()> {
    match s.fleet.as_ref().and_then(|f| f.arrival_window_s) {
        Some(w) => within(
            source,
            "fleet.arrival_window_s",
            w,
            (0.0, MAX_ARRIVAL_WINDOW_S),
            "s",
        ),
        None => Ok(()),
    }
}

fn member_count(s: &Scenario, source: &str) -> Result<()> {
    if s.members.len() > MAX_MEMBERS {
        return Err(Error::limit(
            source,
            "member",
            format!(
                "at most {MAX_MEMBERS} members are supported, got {}",
                s.members.len()
            ),
        ));
    }
    Ok(())
}

fn name(s: &Scenario, i: usize, source: &str) -> Result<()> {
    let name = &s.members[i].name;
    let field = format!("member[{i}].name");
    let chars = name.chars().count();
    if name.trim().is_empty() || chars > MAX_MEMBER_NAME_CHARS {
        return err(
            source,
            &field,
            format!(
                "must be text of 1 to {MAX_MEMBER_NAME_CHARS} characters, not all blank, got \
                 {chars} characters"
            ),
        );
    }
    // a member's scenario is named SCENARIO/MEMBER, and its exports are files named by it
    if let Some(c) = name
        .chars()
        .find(|&c| c == '/' || c == '\\' || c.is_control())
    {
        return err(
            source,
            &field,
            format!("{name:?} holds {c:?}: a name may not hold / or \\ or control characters"),
        );
    }
    if let Some(j) = s.members[..i].iter().position(|m| m.name == *name) {
        return err(
            source,
            &field,
            format!("{name:?} is the name of member[{j}] already; each member needs its own"),
        );
    }
    Ok(())
}

fn departure(s: &Scenario, i: usize, source: &str) -> Result<()> {
    within(
        source,
        &format!("member[{i}].departure_s"),
        s.members[i].departure_s,
        (0.0, MAX_DEPARTURE_S),
        "s",
    )
}

/// Member `i`'s scenario through today's rules, a refusal relocated to the member.
fn member_scenario(s: &Scenario, i: usize, source: &str) -> Result<()> {
    let MemberScenario { scenario, given } = s.member_scenario(i);
    if given.is_empty() {
        // the fleet's scenario under another name, whose rules passed already
        return Ok(());
    }
    scenario
        .validate(source)
        .map_err(|e| relocate(e, i, &s.members[i].name, &given))
}

/// A refusal of member `i`'s scenario as a refusal of the member: a key the member gave (in
/// `given`, as `[uav]` names it, or `start`, `target`) is named as `member[i].KEY`, with the
/// member's name after the message; a key of the fleet's is left as it is, with the member
/// before the message.
fn relocate(mut e: Error, i: usize, name: &str, given: &[&str]) -> Error {
    let field = match e.location_mut() {
        Some(location) => &mut location.field,
        None => return e,
    };
    let own = given.iter().find_map(|key| {
        let path = match *key {
            "start" | "target" => key.to_string(),
            _ => format!("uav.{key}"),
        };
        let rest = field.strip_prefix(path.as_str())?;
        (rest.is_empty() || rest.starts_with(['[', '.']))
            .then(|| format!("member[{i}].{key}{rest}"))
    });
    let own_key = own.is_some();
    if let Some(relocated) = own {
        *field = relocated;
    }
    match &mut e {
        Error::Scenario { message, .. } | Error::Limit { message, .. } => {
            *message = if own_key {
                format!("{message} (member {name})")
            } else {
                format!("member[{i}] ({name}): {message}")
            };
        }
        Error::Parameter { .. } | Error::Internal(_) => {}
    }
    e
}

fn min_speed(s: &Scenario, source: &str) -> Result<()> {
    let Some(min) = s.fleet.as_ref().and_then(|f| f.min_speed_kmh) else {
        return Ok(());
    };
    let field = "fleet.min_speed_kmh";
    in_range(source, field, min, "speed in km/h", SPEED_KMH_RANGE, "km/h")?;
    if s.members.is_empty() && min > s.uav.speed_kmh {
        return err(
            source,
            field,
            format!(
                "must be at most uav.speed_kmh = {} km/h, got {}",
                num(s.uav.speed_kmh),
                num(min)
            ),
        );
    }
    for (i, m) in s.members.iter().enumerate() {
        let speed = m.speed_kmh.unwrap_or(s.uav.speed_kmh);
        if min > speed {
            return err(
                source,
                field,
                format!(
                    "must be at most every member's speed_kmh; member[{i}] ({}) flies at {} \
                     km/h, got {}",
                    m.name,
                    num(speed),
                    num(min)
                ),
            );
        }
    }
    Ok(())
}
