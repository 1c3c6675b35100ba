//! The fleet checker (`fleet::check`) on hand-made timed routes with known least distances, and
//! against a brute-force dense sampling and a fine numerical minimisation of its own over random
//! piecewise-linear pairs.

use antroute_core::Error;
use antroute_core::fleet::check::{FleetCheck, TimedRoute, check};
use antroute_core::fleet::timing::times_s;
use proptest::prelude::*;

/// A member flying `points` (km) at `speed_kmh` from `departure_s`.
struct Flown {
    name: String,
    points: Vec<[f64; 3]>,
    times: Vec<f64>,
}

fn flown(name: &str, points: &[[f64; 3]], speed_kmh: f64, departure_s: f64) -> Flown {
    Flown {
        name: name.to_string(),
        points: points.to_vec(),
        times: times_s(points, speed_kmh, departure_s),
    }
}

fn routes(fleet: &[Flown]) -> Vec<TimedRoute<'_>> {
    fleet
        .iter()
        .map(|f| TimedRoute {
            name: &f.name,
            points_km: &f.points,
            times_s: &f.times,
        })
        .collect()
}

fn checked(fleet: &[Flown], separation_km: f64, window_s: Option<f64>) -> FleetCheck {
    check(&routes(fleet), separation_km, window_s).unwrap()
}

// 3600 km/h is 1 km/s: a route's times are its distances flown
const KM_PER_S: f64 = 3600.0;

#[test]
fn crossing_routes_at_the_same_time_meet_at_distance_zero() {
    let fleet = [
        flown("a", &[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]], KM_PER_S, 0.0),
        flown("b", &[[5.0, -5.0, 0.0], [5.0, 5.0, 0.0]], KM_PER_S, 0.0),
    ];
    let c = checked(&fleet, 1.0, None);
    assert_eq!(c.min_separation_km, Some(0.0));
    let at = c.at.unwrap();
    assert_eq!((at.members, at.time_s), ([0, 1], 5.0));
    assert_eq!(at.points_km, [[5.0, 0.0, 0.0], [5.0, 0.0, 0.0]]);
    assert_eq!(c.separation_violations, 1);
    // without separation asked nothing is a violation
    assert_eq!(checked(&fleet, 0.0, None).separation_violations, 0);
}

#[test]
fn parallel_routes_3_km_apart_are_3_km_apart_throughout() {
    let a = flown("a", &[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]], KM_PER_S, 0.0);
    let b = flown("b", &[[0.0, 3.0, 0.0], [10.0, 3.0, 0.0]], KM_PER_S, 0.0);
    let fleet = [a, b];
    let c = checked(&fleet, 3.0, None);
    assert_eq!(c.min_separation_km, Some(3.0));
    assert_eq!(c.at.as_ref().unwrap().time_s, 0.0);
    assert_eq!(c.separation_violations, 0);
    assert_eq!(checked(&fleet, 3.5, None).separation_violations, 1);
    // a slower member along the same line falls behind: still 3 km at the start, and more after
    let slow = [
        flown("a", &[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]], KM_PER_S, 0.0),
        flown(
            "b",
            &[[0.0, 3.0, 0.0], [10.0, 3.0, 0.0]],
            KM_PER_S / 2.0,
            0.0,
        ),
    ];
    assert_eq!(checked(&slow, 3.0, None).min_separation_km, Some(3.0));
}

#[test]
fn a_member_departing_after_the_other_passed_is_not_in_conflict_with_it() {
    // b crosses a's route at (5, 0) at 15 s, when a is at (15, 0): the two are closest at b's
    // departure, 10 s, a at (10, 0) and b at (5, -5), sqrt(50) km apart
    let a = flown("a", &[[0.0, 0.0, 0.0], [20.0, 0.0, 0.0]], KM_PER_S, 0.0);
    let late = flown("b", &[[5.0, -5.0, 0.0], [5.0, 5.0, 0.0]], KM_PER_S, 10.0);
    let fleet = [a, late];
    let c = checked(&fleet, 2.0, None);
    assert!((c.min_separation_km.unwrap() - 50f64.sqrt()).abs() < 1e-12);
    let at = c.at.unwrap();
    assert_eq!(at.time_s, 10.0);
    assert_eq!(at.points_km, [[10.0, 0.0, 0.0], [5.0, -5.0, 0.0]]);
    assert_eq!(c.separation_violations, 0);
    // leaving at 0 s it meets a at the crossing
    let a = flown("a", &[[0.0, 0.0, 0.0], [20.0, 0.0, 0.0]], KM_PER_S, 0.0);
    let early = flown("b", &[[5.0, -5.0, 0.0], [5.0, 5.0, 0.0]], KM_PER_S, 0.0);
    assert_eq!(checked(&[a, early], 2.0, None).separation_violations, 1);
}

#[test]
fn members_never_in_the_air_together_have_no_least_separation() {
    // b takes off where a landed, 10 s after a landed: on the ground they are not counted
    let fleet = [
        flown("a", &[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]], KM_PER_S, 0.0),
        flown("b", &[[10.0, 0.0, 0.0], [20.0, 0.0, 0.0]], KM_PER_S, 20.0),
    ];
    let c = checked(&fleet, 5.0, None);
    assert_eq!(
        (c.min_separation_km, c.at, c.separation_violations),
        (None, None, 0)
    );
    // taking off the moment a lands, where a lands: together for that instant, at distance 0
    let fleet = [
        flown("a", &[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]], KM_PER_S, 0.0),
        flown("b", &[[10.0, 0.0, 0.0], [20.0, 0.0, 0.0]], KM_PER_S, 10.0),
    ];
    let c = checked(&fleet, 5.0, None);
    assert_eq!(c.min_separation_km, Some(0.0));
    assert_eq!(c.at.unwrap().time_s, 10.0);
}

#[test]
fn grazing_at_exactly_the_separation_is_not_a_violation() {
    // head-on on parallel lines 2 km apart: closest at 5 s, exactly 2 km, mid-leg
    let fleet = [
        flown("a", &[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]], KM_PER_S, 0.0),
        flown("b", &[[10.0, 2.0, 0.0], [0.0, 2.0, 0.0]], KM_PER_S, 0.0),
    ];
    let c = checked(&fleet, 2.0, None);
    assert_eq!(c.min_separation_km, Some(2.0));
    let at = c.at.unwrap();
    assert_eq!(at.time_s, 5.0);
    assert_eq!(at.points_km, [[5.0, 0.0, 0.0], [5.0, 2.0, 0.0]]);
    assert_eq!(c.separation_violations, 0);
    assert_eq!(checked(&fleet, 2.001, None).separation_violations, 1);
}

#[test]
fn members_crossing_at_different_altitudes_are_separated_vertically() {
    // over terrain: the routes cross in plan at 5 s, 300 m apart in altitude
    let fleet = [
        flown("a", &[[0.0, 0.0, 0.1], [10.0, 0.0, 0.1]], KM_PER_S, 0.0),
        flown("b", &[[5.0, -5.0, 0.4], [5.0, 5.0, 0.4]], KM_PER_S, 0.0),
    ];
    let c = checked(&fleet, 0.25, None);
    assert!((c.min_separation_km.unwrap() - 0.3).abs() < 1e-12);
    assert_eq!(c.at.unwrap().time_s, 5.0);
    assert_eq!(c.separation_violations, 0);
    assert_eq!(checked(&fleet, 0.5, None).separation_violations, 1);
    // a member climbing straight up through the other's altitude at the moment it passes: b
    // climbs 0.8 km at (5, 0) in 10 s (288 km/h), a flies over at 0.4 km and is there at 5 s
    let fleet = [
        flown("a", &[[0.0, 0.0, 0.4], [10.0, 0.0, 0.4]], KM_PER_S, 0.0),
        flown("b", &[[5.0, 0.0, 0.0], [5.0, 0.0, 0.8]], 288.0, 0.0),
    ];
    let c = checked(&fleet, 0.1, None);
    assert!(c.min_separation_km.unwrap() < 1e-12);
    let at = c.at.unwrap();
    assert!((at.time_s - 5.0).abs() < 1e-12);
    assert!((at.points_km[1][2] - 0.4).abs() < 1e-12);
    assert_eq!(c.separation_violations, 1);
}

#[test]
fn the_arrival_spread_counts_the_members_after_the_window() {
    // arrivals at 10 s, 15 s and 30 s: a 5 s window holds the second, exactly on its edge
    let fleet = [
        flown("a", &[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]], KM_PER_S, 0.0),
        flown("b", &[[5.0, 50.0, 0.0], [15.0, 50.0, 0.0]], KM_PER_S, 5.0),
        flown("c", &[[0.0, 200.0, 0.0], [30.0, 200.0, 0.0]], KM_PER_S, 0.0),
    ];
    let c = checked(&fleet, 1.0, Some(5.0));
    assert_eq!((c.arrival_spread_s, c.arrival_violations), (20.0, 1));
    assert_eq!(checked(&fleet, 1.0, Some(20.0)).arrival_violations, 0);
    assert_eq!(checked(&fleet, 1.0, None).arrival_violations, 0);
    // the least distance of the three pairs is a's and b's 50 km
    assert_eq!(c.min_separation_km, Some(50.0));
    assert_eq!(c.at.unwrap().members, [0, 1]);
}

#[test]
fn a_fleet_of_one_has_no_separation_and_no_spread() {
    let fleet = [flown(
        "a",
        &[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]],
        KM_PER_S,
        3.0,
    )];
    let c = checked(&fleet, 1.0, Some(0.0));
    assert_eq!(
        c,
        FleetCheck {
            min_separation_km: None,
            at: None,
            separation_violations: 0,
            arrival_spread_s: 0.0,
            arrival_violations: 0,
        }
    );
    assert_eq!(check(&[], 1.0, Some(0.0)).unwrap(), c);
}

#[test]
fn a_route_that_is_not_timed_is_refused_naming_the_member_and_field() {
    let points = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]];
    let bad = |times: &[f64]| {
        let r = TimedRoute {
            name: "b",
            points_km: &points,
            times_s: times,
        };
        let ok = TimedRoute {
            name: "a",
            points_km: &points,
            times_s: &[0.0, 10.0],
        };
        match check(&[ok, r], 1.0, None).unwrap_err() {
            e @ Error::Parameter { .. } => e.to_string(),
            e => panic!("{e:?}"),
        }
    };
    assert_eq!(
        bad(&[0.0]),
        "parameter `member[1].times_s`: member b: has 1 times for 2 points"
    );
    assert_eq!(
        bad(&[5.0, 1.0]),
        "parameter `member[1].times_s`: member b: time 1 (1 s) is before time 0 (5 s)"
    );
    assert_eq!(
        bad(&[1.0, 1.0]),
        "parameter `member[1].times_s`: member b: points 0 and 1 are apart but reached at the \
         same time"
    );
    assert_eq!(
        bad(&[0.0, f64::NAN]),
        "parameter `member[1].times_s`: member b: time 1 is not finite: NaN"
    );
}

/// Where a member is at `t` (its first or last point outside its flight): the test's own
/// interpolation, a linear search over the legs.
fn at(f: &Flown, t: f64) -> [f64; 3] {
    let (p, ts) = (&f.points, &f.times);
    if t <= ts[0] {
        return p[0];
    }
    for k in 1..ts.len() {
        if t <= ts[k] {
            let u = if ts[k] > ts[k - 1] {
                (t - ts[k - 1]) / (ts[k] - ts[k - 1])
            } else {
                1.0
            };
            return [0, 1, 2].map(|c| p[k - 1][c] + (p[k][c] - p[k - 1][c]) * u);
        }
    }
    p[p.len() - 1]
}

fn distance(a: &Flown, b: &Flown, t: f64) -> f64 {
    let (pa, pb) = (at(a, t), at(b, t));
    (0..3).map(|c| (pa[c] - pb[c]).powi(2)).sum::<f64>().sqrt()
}

/// The least distance of `a` and `b` found numerically: on every piece between their waypoint
/// times the distance is convex (the norm of an affine function), so a golden-section search
/// per piece finds its minimum.
fn minimised(a: &Flown, b: &Flown, lo: f64, hi: f64) -> f64 {
    let mut cuts: Vec<f64> = a
        .times
        .iter()
        .chain(&b.times)
        .copied()
        .filter(|&t| t > lo && t < hi)
        .collect();
    cuts.extend([lo, hi]);
    cuts.sort_by(f64::total_cmp);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let mut best = distance(a, b, lo);
    for w in cuts.windows(2) {
        let (mut x0, mut x1) = (w[0], w[1]);
        for _ in 0..200 {
            let (m0, m1) = (x1 - g * (x1 - x0), x0 + g * (x1 - x0));
            if distance(a, b, m0) <= distance(a, b, m1) {
                x1 = m1;
            } else {
                x0 = m0;
            }
        }
        best = best
            .min(distance(a, b, (x0 + x1) / 2.0))
            .min(distance(a, b, w[0]))
            .min(distance(a, b, w[1]));
    }
    best
}

fn polyline() -> impl Strategy<Value = Vec<[f64; 3]>> {
    prop::collection::vec(
        (-10.0..10.0f64, -10.0..10.0f64, 0.0..1.0f64).prop_map(|(x, y, z)| [x, y, z]),
        2..7,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn the_exact_least_distance_is_below_every_sample_and_is_the_numerical_minimum(
        pa in polyline(),
        pb in polyline(),
        speeds in (100.0..3600.0f64, 100.0..3600.0f64),
        departures in (0.0..60.0f64, 0.0..60.0f64),
    ) {
        let fleet = [
            flown("a", &pa, speeds.0, departures.0),
            flown("b", &pb, speeds.1, departures.1),
        ];
        let c = checked(&fleet, 0.0, None);
        let [a, b] = &fleet;
        let lo = a.times[0].max(b.times[0]);
        let hi = a.times[a.times.len() - 1].min(b.times[b.times.len() - 1]);
        if lo > hi {
            prop_assert_eq!(c.min_separation_km, None);
            return Ok(());
        }
        let exact = c.min_separation_km.unwrap();
        // the closest place it names is where both members are at that time
        let place = c.at.unwrap();
        prop_assert!((distance(a, b, place.time_s) - exact).abs() < 1e-9);
        for (member, point) in fleet.iter().zip(place.points_km) {
            let want = at(member, place.time_s);
            prop_assert!(point.iter().zip(want).all(|(p, w)| (p - w).abs() < 1e-9));
        }
        // below every sample of a dense sampling
        let n = 4000;
        for i in 0..=n {
            let t = lo + (hi - lo) * i as f64 / n as f64;
            prop_assert!(exact <= distance(a, b, t) + 1e-12, "{} above the sample at {}", exact, t);
        }
        // and the minimum a fine numerical minimisation finds
        let fine = minimised(a, b, lo, hi);
        prop_assert!((exact - fine).abs() < 1e-9, "exact {} vs minimised {}", exact, fine);
    }
}
