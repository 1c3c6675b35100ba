//! The fleet checker: separation and arrivals read off the members' timed routes alone, apart
//! from the planners and sharing no code with them (it imports only `error`), so that a planner's
//! promise of separation is checked by code that did not make it.
//!
//! Exact, not sampled: between the union of two members' waypoint times both move linearly in
//! time, so on each common time piece their difference is `r0 + (r1 - r0) u` for `u` in [0, 1]
//! and its squared length a quadratic in `u`, minimised in closed form. A member is in the air
//! from its first waypoint's time (its departure) to its last (its arrival); outside that it is
//! on the ground and not counted for separation.

use crate::error::{Error, Result};
use serde::Serialize;

/// Slack on the separation, km (a micrometre): a pair is a violation when its least distance is
/// below `separation_km - SEPARATION_SLACK_KM`, so a pair planned to keep exactly the separation
/// is not refused for the rounding of a distance computed in floating point.
pub const SEPARATION_SLACK_KM: f64 = 1e-9;
/// Slack on the arrival window, s (a microsecond), for the same reason: retimed arrivals land
/// on the window's edge up to rounding.
pub const ARRIVAL_SLACK_S: f64 = 1e-6;

/// One member's timed route, as the checker reads it: its points (km, see `fleet::timing`) and
/// the time at each (s, non-decreasing; equal only where the member stays put).
#[derive(Debug, Clone, Copy)]
pub struct TimedRoute<'a> {
    pub name: &'a str,
    pub points_km: &'a [[f64; 3]],
    pub times_s: &'a [f64],
}

/// Where and when two members came closest.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Closest {
    /// The two members, by index, the lower first.
    pub members: [usize; 2],
    pub time_s: f64,
    /// Where each of the two was then, km.
    pub points_km: [[f64; 3]; 2],
    pub distance_km: f64,
}

/// What the fleet checker found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FleetCheck {
    /// The least distance between two members in the air at the same moment, km; `None` with
    /// fewer than two members, or when no two are ever in the air together.
    pub min_separation_km: Option<f64>,
    /// Where and when that least distance is (the earliest such moment of the first such pair).
    pub at: Option<Closest>,
    /// The pairs of members closer than `separation_km` at some moment.
    pub separation_violations: usize,
    /// The last arrival minus the first, s (0 with fewer than two members).
    pub arrival_spread_s: f64,
    /// The members arriving more than `arrival_window_s` after the first (0 without a window).
    pub arrival_violations: usize,
}

/// Checks a fleet's timed routes: the least distance of every pair of members at equal times
/// while both are in the air, against `separation_km` (0: none asked; exactly the separation
/// is allowed), and the arrivals against `arrival_window_s` (`None`: not coordinated). An
/// error names the member and the field when a route is not a timed route (lengths differ,
/// no point, a number not finite, times going back, a jump in no time).
///
/// ```
/// use antroute_core::fleet::check::{TimedRoute, check};
/// // two members crossing at (5, 0) at 5 s, one along x, one along y
/// let a = TimedRoute { name: "a", points_km: &[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]], times_s: &[0.0, 10.0] };
/// let b = TimedRoute { name: "b", points_km: &[[5.0, -5.0, 0.0], [5.0, 5.0, 0.0]], times_s: &[0.0, 10.0] };
/// let c = check(&[a, b], 1.0, Some(5.0)).unwrap();
/// assert_eq!(c.min_separation_km, Some(0.0));
/// assert_eq!(c.at.unwrap().time_s, 5.0);
/// assert_eq!((c.separation_violations, c.arrival_spread_s, c.arrival_violations), (1, 0.0, 0));
/// ```
pub fn check(
    members: &[TimedRoute],
    separation_km: f64,
    arrival_window_s: Option<f64>,
) -> Result<FleetCheck> {
    for (i, m) in members.iter().enumerate() {
        timed_route(i, m)?;
    }
    let mut best: Option<Closest> = None;
    let mut separation_violations = 0;
    for i in 0..members.len() {
        for j in i + 1..members.len() {
            let Some(c) = closest(&members[i], &members[j]) else {
                continue;
            };
            if c.distance_km < separation_km - SEPARATION_SLACK_KM {
                separation_violations += 1;
            }
            if best.as_ref().is_none_or(|b| c.distance_km < b.distance_km) {
                best = Some(Closest {
                    members: [i, j],
                    ..c
                });
            }
        }
    }
    let arrivals: Vec<f64> = members
        .iter()
        .map(|m| m.times_s[m.times_s.len() - 1])
        .collect();
    let first = arrivals.iter().copied().fold(f64::INFINITY, f64::min);
    let last = arrivals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let arrival_violations = arrival_window_s.map_or(0, |w| {
        arrivals
            .iter()
            .filter(|&&a| a - first > w + ARRIVAL_SLACK_S)
            .count()
    });
    Ok(FleetCheck {
        min_separation_km: best.as_ref().map(|b| b.distance_km),
        at: best,
        separation_violations,
        arrival_spread_s: if members.len() < 2 { 0.0 } else { last - first },
        arrival_violations,
    })
}

/// Refuses what is not a timed route: the error names `member[i] (NAME)` and the field.
fn timed_route(i: usize, m: &TimedRoute) -> Result<()> {
    let refuse = |field: &str, message: String| {
        Err(Error::parameter(
            format!("member[{i}].{field}"),
            format!("member {}: {message}", m.name),
        ))
    };
    let (n, times) = (m.points_km.len(), m.times_s);
    if n == 0 {
        return refuse("points_km", "has no point".to_string());
    }
    if times.len() != n {
        return refuse(
            "times_s",
            format!("has {} times for {n} points", times.len()),
        );
    }
    if let Some(k) = m
        .points_km
        .iter()
        .position(|p| !p.iter().all(|v| v.is_finite()))
    {
        return refuse(
            "points_km",
            format!("point {k} is not finite: {:?}", m.points_km[k]),
        );
    }
    if let Some(k) = times.iter().position(|t| !t.is_finite()) {
        return refuse("times_s", format!("time {k} is not finite: {}", times[k]));
    }
    for k in 1..n {
        if times[k] < times[k - 1] {
            return refuse(
                "times_s",
                format!(
                    "time {k} ({} s) is before time {} ({} s)",
                    times[k],
                    k - 1,
                    times[k - 1]
                ),
            );
        }
        if times[k] == times[k - 1] && m.points_km[k] != m.points_km[k - 1] {
            return refuse(
                "times_s",
                format!(
                    "points {} and {k} are apart but reached at the same time",
                    k - 1
                ),
            );
        }
    }
    Ok(())
}

/// Where a member is at time `t` within its flight: linear between the waypoints around `t`.
fn position_at(m: &TimedRoute, t: f64) -> [f64; 3] {
    let times = m.times_s;
    // the first leg ending at or after t
    let k = times.partition_point(|&tk| tk < t);
    if k == 0 {
        return m.points_km[0];
    }
    if k == times.len() {
        return m.points_km[times.len() - 1];
    }
    if times[k] == t {
        return m.points_km[k];
    }
    let u = (t - times[k - 1]) / (times[k] - times[k - 1]);
    lerp(m.points_km[k - 1], m.points_km[k], u)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn lerp(a: [f64; 3], b: [f64; 3], u: f64) -> [f64; 3] {
    [0, 1, 2].map(|c| a[c] + (b[c] - a[c]) * u)
}

/// The least distance of two members while both are in the air, and where and when (the
/// earliest such moment); `None` when they are never in the air together. `members` is left
/// for the caller.
fn closest(a: &TimedRoute, b: &TimedRoute) -> Option<Closest> {
    let lo = a.times_s[0].max(b.times_s[0]);
    let hi = a.times_s[a.times_s.len() - 1].min(b.times_s[b.times_s.len() - 1]);
    if lo > hi {
        return None;
    }
    // the pieces: both members' waypoint times within [lo, hi], merged
    let mut cuts: Vec<f64> = a
        .times_s
        .iter()
        .chain(b.times_s)
        .copied()
        .filter(|&t| t > lo && t < hi)
        .collect();
    cuts.push(lo);
    cuts.push(hi);
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let mut best: Option<Closest> = None;
    let mut consider = |time_s: f64, pa: [f64; 3], pb: [f64; 3]| {
        let distance_km = dot(sub(pa, pb), sub(pa, pb)).sqrt();
        if best.as_ref().is_none_or(|c| distance_km < c.distance_km) {
            best = Some(Closest {
                members: [0, 1],
                time_s,
                points_km: [pa, pb],
                distance_km,
            });
        }
    };
    if cuts.len() == 1 {
        // together for one instant only
        consider(lo, position_at(a, lo), position_at(b, lo));
        return best;
    }
    for w in cuts.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        let (a0, a1) = (position_at(a, t0), position_at(a, t1));
        let (b0, b1) = (position_at(b, t0), position_at(b, t1));
        // the difference r(u) = r0 + d u, |r(u)|^2 least at u = -r0.d / d.d, within [0, 1]
        let r0 = sub(a0, b0);
        let d = sub(sub(a1, b1), r0);
        let dd = dot(d, d);
        let u = if dd > 0.0 {
            (-dot(r0, d) / dd).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let time_s = if u == 1.0 { t1 } else { t0 + (t1 - t0) * u };
        let (pa, pb) = if u == 0.0 {
            (a0, b0)
        } else if u == 1.0 {
            (a1, b1)
        } else {
            (lerp(a0, a1, u), lerp(b0, b1, u))
        };
        consider(time_s, pa, pb);
    }
    best
}
