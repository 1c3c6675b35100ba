//! The planners' own closest approach of timed routes (the fleet checker, `fleet::check`, has
//! its own and shares none of this): a timed route is a polyline in km with a time per vertex,
//! flown linearly in time between them and in the air from its first time to its last. Between
//! the union of two routes' vertex times both points move linearly, so on each common time piece
//! the squared distance is a quadratic in time, minimised (or solved for its first time below a
//! radius) in closed form.

/// A member's route in time: its vertices in km (x, y, z) and the time at each, s, non-decreasing.
/// The member is in the air from `times_s[0]` (its departure) to the last time (its arrival).
#[derive(Debug, Clone, PartialEq)]
pub struct TimedPath {
    pub points_km: Vec<[f64; 3]>,
    pub times_s: Vec<f64>,
}

impl TimedPath {
    /// When the member leaves its start, s.
    pub fn departure_s(&self) -> f64 {
        self.times_s[0]
    }

    /// When the member reaches its target, s.
    pub fn arrival_s(&self) -> f64 {
        *self.times_s.last().expect("a timed path has a vertex")
    }

    /// The index of the leg flown at time `t` (the last leg starting at or before it), for a
    /// time within the flight.
    fn leg_at(&self, t: f64) -> usize {
        let legs = self.times_s.len() - 1;
        self.times_s[1..legs]
            .partition_point(|&ti| ti <= t)
            .min(legs.saturating_sub(1))
    }

    /// Where the member is at `t` on leg `leg` (linear in time; the leg's start point when the
    /// leg takes no time).
    fn at(&self, leg: usize, t: f64) -> [f64; 3] {
        let (a, b) = (self.points_km[leg], self.points_km[leg + 1]);
        let (ta, tb) = (self.times_s[leg], self.times_s[leg + 1]);
        if tb <= ta {
            return a;
        }
        let u = (t - ta) / (tb - ta);
        [
            a[0] + (b[0] - a[0]) * u,
            a[1] + (b[1] - a[1]) * u,
            a[2] + (b[2] - a[2]) * u,
        ]
    }

    /// The velocity on leg `leg`, km/s (zero on a leg that takes no time).
    fn velocity(&self, leg: usize) -> [f64; 3] {
        let (a, b) = (self.points_km[leg], self.points_km[leg + 1]);
        let dt = self.times_s[leg + 1] - self.times_s[leg];
        if dt <= 0.0 {
            return [0.0; 3];
        }
        [(b[0] - a[0]) / dt, (b[1] - a[1]) / dt, (b[2] - a[2]) / dt]
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The first time offset in `[0, span]` at which `rel + vel * s` is strictly shorter than
/// `radius` (`radius2` its square), if any: 0 when it starts inside, else the entry root of
/// the quadratic `|rel + vel s|^2 = radius2` (the distance is below the radius just after it).
fn first_inside(rel: [f64; 3], vel: [f64; 3], span: f64, radius2: f64) -> Option<f64> {
    let c = dot(rel, rel) - radius2;
    if c < 0.0 {
        return Some(0.0);
    }
    let a = dot(vel, vel);
    let b = dot(rel, vel);
    // moving apart, or not moving relative to each other: never closer than now
    if a == 0.0 || b >= 0.0 {
        return None;
    }
    // the least squared distance, at s* = -b / a, must be below radius2 within the piece
    let s_min = (-b / a).min(span);
    let d2_min = dot(rel, rel) + 2.0 * b * s_min + a * s_min * s_min;
    if d2_min >= radius2 {
        return None;
    }
    let disc = (b * b - a * c).max(0.0);
    // the smaller root, written to avoid cancellation (b < 0)
    let s = c / (-b + disc.sqrt());
    Some(s.clamp(0.0, span))
}

/// The least squared distance of `rel + vel * s` over `s` in `[0, span]`.
fn least_squared(rel: [f64; 3], vel: [f64; 3], span: f64) -> f64 {
    let a = dot(vel, vel);
    let b = dot(rel, vel);
    let s = if a > 0.0 {
        (-b / a).clamp(0.0, span)
    } else {
        0.0
    };
    let d = [
        rel[0] + vel[0] * s,
        rel[1] + vel[1] * s,
        rel[2] + vel[2] * s,
    ];
    dot(d, d)
}

/// True if the straight move from `a` at `ta` to `b` at `tb` comes strictly closer than
/// `radius_km` to `path` at some moment both are in the air (the common part of `[ta, tb]`
/// and the path's flight).
pub fn leg_conflicts(
    (a, ta): ([f64; 3], f64),
    (b, tb): ([f64; 3], f64),
    path: &TimedPath,
    radius_km: f64,
) -> bool {
    if path.times_s.len() < 2 {
        return false;
    }
    let lo = ta.max(path.departure_s());
    let hi = tb.min(path.arrival_s());
    if lo > hi {
        return false;
    }
    let radius2 = radius_km * radius_km;
    let vel = if tb > ta {
        [
            (b[0] - a[0]) / (tb - ta),
            (b[1] - a[1]) / (tb - ta),
            (b[2] - a[2]) / (tb - ta),
        ]
    } else {
        [0.0; 3]
    };
    let own = |t: f64| {
        [
            a[0] + vel[0] * (t - ta),
            a[1] + vel[1] * (t - ta),
            a[2] + vel[2] * (t - ta),
        ]
    };
    let mut leg = path.leg_at(lo);
    let mut t = lo;
    loop {
        let end = path.times_s[leg + 1].min(hi);
        let rel = sub(own(t), path.at(leg, t));
        let relv = sub(vel, path.velocity(leg));
        if least_squared(rel, relv, (end - t).max(0.0)) < radius2 {
            return true;
        }
        if end >= hi || leg + 2 >= path.times_s.len() {
            return false;
        }
        leg += 1;
        t = end;
    }
}

/// True if nothing leaving `p` at `t` at a speed up to `speed_kms` can come within `radius_km`
/// of `path` while it is in the air: at every later moment t' the path is at least
/// `radius_km + speed_kms (t' - t)` from `p`. On each leg of the path that distance less the
/// cone's radius is convex in time, so its least value is at an end of the leg or where its
/// derivative vanishes (a root of a quadratic), which are all tried; 1e-9 km to spare.
pub fn out_of_reach(p: [f64; 3], t: f64, speed_kms: f64, path: &TimedPath, radius_km: f64) -> bool {
    if path.times_s.len() < 2 || path.arrival_s() < t {
        return true;
    }
    let need = radius_km + 1e-9;
    let mut leg = path.leg_at(t.max(path.departure_s()));
    loop {
        let t0 = path.times_s[leg].max(t);
        let span = (path.times_s[leg + 1] - t0).max(0.0);
        let a = sub(path.at(leg, t0), p);
        let w = path.velocity(leg);
        // the cone's radius at t0 is speed (t0 - t); g(s) = |a + w s| - speed s
        let lead = speed_kms * (t0 - t);
        let g = |s: f64| {
            let u = [a[0] + w[0] * s, a[1] + w[1] * s, a[2] + w[2] * s];
            dot(u, u).sqrt() - speed_kms * s
        };
        let mut least = g(0.0).min(g(span));
        let big_b = dot(w, w);
        let v2 = speed_kms * speed_kms;
        if big_b > v2 {
            let aw = dot(a, w);
            let c = (aw * aw - v2 * dot(a, a)) / (big_b - v2);
            let disc = aw * aw - big_b * c;
            if disc >= 0.0 {
                for s in [(-aw - disc.sqrt()) / big_b, (-aw + disc.sqrt()) / big_b] {
                    if s > 0.0 && s < span {
                        least = least.min(g(s));
                    }
                }
            }
        }
        if least - lead < need {
            return false;
        }
        if leg + 2 >= path.times_s.len() {
            return true;
        }
        leg += 1;
    }
}

/// One straight move of a member, wherever in time it is flown: from, to (km), and how long it
/// takes, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move {
    pub from: [f64; 3],
    pub to: [f64; 3],
    pub duration_s: f64,
}

impl Move {
    /// The move of `path` along leg `leg`.
    pub fn of(path: &TimedPath, leg: usize) -> Move {
        Move {
            from: path.points_km[leg],
            to: path.points_km[leg + 1],
            duration_s: path.times_s[leg + 1] - path.times_s[leg],
        }
    }

    fn velocity(&self) -> [f64; 3] {
        if self.duration_s <= 0.0 {
            return [0.0; 3];
        }
        sub(self.to, self.from).map(|d| d / self.duration_s)
    }
}

/// True if move `a` started `offset_s` after move `b` comes strictly closer than `radius_km` to
/// it while both are being flown.
pub fn moves_conflict(a: &Move, b: &Move, offset_s: f64, radius_km: f64) -> bool {
    // times from b's start
    let lo = offset_s.max(0.0);
    let hi = b.duration_s.min(offset_s + a.duration_s);
    if lo > hi {
        return false;
    }
    let (va, vb) = (a.velocity(), b.velocity());
    let pa = [0, 1, 2].map(|k| a.from[k] + va[k] * (lo - offset_s));
    let pb = [0, 1, 2].map(|k| b.from[k] + vb[k] * lo);
    least_squared(sub(pa, pb), sub(va, vb), hi - lo) < radius_km * radius_km
}

/// The offsets (L, U) around `offset_s` at which `moves_conflict(a, b, .)` holds, as inner
/// bounds (every offset strictly between them conflicts), when it holds at `offset_s`. The set
/// of conflicting offsets is one interval: the pairs (offset, time) at which the two are closer
/// than the radius are the inside of an ellipse (or a strip) in that plane, met with the
/// parallelogram of times both are flown; its projection on the offset is convex. So each end
/// is found by bisection between an offset that conflicts and one past the moves' durations.
pub fn conflicting_offsets(
    a: &Move,
    b: &Move,
    offset_s: f64,
    radius_km: f64,
) -> Option<(f64, f64)> {
    if !moves_conflict(a, b, offset_s, radius_km) {
        return None;
    }
    let bisect = |mut inside: f64, mut outside: f64| {
        for _ in 0..200 {
            let mid = 0.5 * (inside + outside);
            if mid == inside || mid == outside {
                break;
            }
            if moves_conflict(a, b, mid, radius_km) {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        inside
    };
    let upper = bisect(offset_s, b.duration_s + 1.0);
    let lower = bisect(offset_s, -a.duration_s - 1.0);
    Some((lower, upper))
}

/// The first moment two timed paths are strictly closer than `radius_km` while both are in the
/// air: (the time, the leg of `p` and the leg of `q` flown just after it), or None.
pub fn first_conflict(p: &TimedPath, q: &TimedPath, radius_km: f64) -> Option<(f64, usize, usize)> {
    conflicts(p, q, radius_km, 1).pop()
}

/// The moments two timed paths come strictly closer than `radius_km` while both are in the
/// air, in time order, at most `limit`: on each common time piece (a pair of legs flown
/// together) where they do, the first such moment, with the leg of `p` and of `q` flown just
/// after it. The first is `first_conflict`'s.
pub fn conflicts(
    p: &TimedPath,
    q: &TimedPath,
    radius_km: f64,
    limit: usize,
) -> Vec<(f64, usize, usize)> {
    let mut found = Vec::new();
    if p.times_s.len() < 2 || q.times_s.len() < 2 || limit == 0 {
        return found;
    }
    let lo = p.departure_s().max(q.departure_s());
    let hi = p.arrival_s().min(q.arrival_s());
    if lo > hi || radius_km <= 0.0 {
        return found;
    }
    let radius2 = radius_km * radius_km;
    let (mut i, mut j) = (p.leg_at(lo), q.leg_at(lo));
    let mut t = lo;
    loop {
        let end = p.times_s[i + 1].min(q.times_s[j + 1]).min(hi);
        let span = (end - t).max(0.0);
        let rel = sub(p.at(i, t), q.at(j, t));
        let relv = sub(p.velocity(i), q.velocity(j));
        if let Some(s) = first_inside(rel, relv, span, radius2) {
            // a conflict that starts at a piece's end belongs to the legs flown after it
            let at = t + s;
            if at < end || end >= hi {
                found.push((at, i, j));
                if found.len() >= limit {
                    return found;
                }
            }
        }
        if end >= hi {
            return found;
        }
        if p.times_s[i + 1] <= end && i + 2 < p.times_s.len() {
            i += 1;
        }
        if q.times_s[j + 1] <= end && j + 2 < q.times_s.len() {
            j += 1;
        }
        t = end;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(points: &[[f64; 3]], times: &[f64]) -> TimedPath {
        TimedPath {
            points_km: points.to_vec(),
            times_s: times.to_vec(),
        }
    }

    #[test]
    fn two_paths_crossing_at_the_same_moment_conflict_from_when_they_come_within_the_radius() {
        // p along x, q along y, both through the origin at t = 10 at 1 km/s
        let p = path(&[[-10.0, 0.0, 0.0], [10.0, 0.0, 0.0]], &[0.0, 20.0]);
        let q = path(&[[0.0, -10.0, 0.0], [0.0, 10.0, 0.0]], &[0.0, 20.0]);
        // distance sqrt(2) |t - 10|: below 1 from t = 10 - 1/sqrt(2)
        let (t, i, j) = first_conflict(&p, &q, 1.0).unwrap();
        assert!((t - (10.0 - 0.5f64.sqrt())).abs() < 1e-12, "{t}");
        assert_eq!((i, j), (0, 0));
        assert!(leg_conflicts(
            ([-10.0, 0.0, 0.0], 0.0),
            ([10.0, 0.0, 0.0], 20.0),
            &q,
            1.0
        ));
        // q an hour later: never together
        let late = path(&[[0.0, -10.0, 0.0], [0.0, 10.0, 0.0]], &[3600.0, 3620.0]);
        assert_eq!(first_conflict(&p, &late, 1.0), None);
    }

    #[test]
    fn a_point_is_out_of_reach_of_a_path_only_when_no_flight_from_it_can_meet_the_path() {
        // the path passes (0, 10) at t = 10 going east at 1 km/s
        let q = path(&[[-10.0, 10.0, 0.0], [10.0, 10.0, 0.0]], &[0.0, 20.0]);
        // from the origin at t = 0 at 1 km/s: at t' = 10 the path is 10 km off, within the
        // reach of 10 km plus the radius
        assert!(!out_of_reach([0.0; 3], 0.0, 1.0, &q, 1.0));
        // at 0.1 km/s: the path's distance sqrt((t' - 10)^2 + 100) less 0.1 t' is least at
        // t' = 20 (14.1 - 2 = 12.1), far beyond the radius
        assert!(out_of_reach([0.0; 3], 0.0, 0.1, &q, 1.0));
        // the exact least of |a + w s| - v s, against dense sampling
        let v = 0.3f64;
        let least = (0..=200_000)
            .map(|k| {
                let s = k as f64 * 1e-4;
                ((-10.0 + s).powi(2) + 100.0).sqrt() - v * s
            })
            .fold(f64::INFINITY, f64::min);
        assert!(out_of_reach([0.0; 3], 0.0, v, &q, least - 1e-6));
        assert!(!out_of_reach([0.0; 3], 0.0, v, &q, least + 1e-6));
        // after the path has arrived, everything is out of its reach
        assert!(out_of_reach([10.0, 10.0, 0.0], 20.5, 1.0, &q, 5.0));
    }

    #[test]
    fn the_offsets_at_which_two_moves_conflict_are_found_to_their_ends() {
        // a along x through the origin, b along y through it, each 20 s at 1 km/s: they meet
        // within radius 1 when a's passage (at a's s = 10) is within 1 / sqrt(2) of b's
        let a = Move {
            from: [-10.0, 0.0, 0.0],
            to: [10.0, 0.0, 0.0],
            duration_s: 20.0,
        };
        let b = Move {
            from: [0.0, -10.0, 0.0],
            to: [0.0, 10.0, 0.0],
            duration_s: 20.0,
        };
        // with offset d the distance at b's time t is sqrt((t - d - 10)^2 + (t - 10)^2), least
        // |d| / sqrt(2): conflicting for |d| < sqrt(2)
        let (lower, upper) = conflicting_offsets(&a, &b, 0.3, 1.0).unwrap();
        assert!((upper - 2f64.sqrt()).abs() < 1e-9 && (lower + 2f64.sqrt()).abs() < 1e-9);
        assert!(
            moves_conflict(&a, &b, upper - 1e-6, 1.0) && !moves_conflict(&a, &b, upper + 1e-6, 1.0)
        );
        assert_eq!(conflicting_offsets(&a, &b, 3.0, 1.0), None);
    }

    #[test]
    fn parallel_paths_at_exactly_the_radius_do_not_conflict() {
        let p = path(&[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]], &[0.0, 10.0]);
        let q = path(&[[0.0, 3.0, 0.0], [10.0, 3.0, 0.0]], &[0.0, 10.0]);
        assert_eq!(first_conflict(&p, &q, 3.0), None);
        assert!(first_conflict(&p, &q, 3.0 + 1e-9).is_some());
        assert!(!leg_conflicts(
            ([0.0, 0.0, 0.0], 0.0),
            ([10.0, 0.0, 0.0], 10.0),
            &q,
            3.0
        ));
    }

    #[test]
    fn the_conflict_is_found_on_the_legs_flown_when_it_starts() {
        // p waits nowhere: 3 legs; q passes p's second leg's midpoint at its time
        let p = path(
            &[
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [3.0, 0.0, 0.0],
            ],
            &[0.0, 1.0, 2.0, 3.0],
        );
        let q = path(&[[1.5, -5.0, 0.0], [1.5, 5.0, 0.0]], &[-3.5, 6.5]);
        let (t, i, j) = first_conflict(&p, &q, 0.1).unwrap();
        assert!((1.4..1.5).contains(&t), "{t}");
        assert_eq!((i, j), (1, 0));
    }
}
