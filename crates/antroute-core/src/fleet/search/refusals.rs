//! The moves a member's rules refuse (`Refusals`): its reservations within the separation, its
//! constraints, and when no move from a place and time can be refused any more.

use super::{Place, Rules, SEPARATION_SLACK_KM, TimedPath, approach, distance_km};
use std::collections::HashMap;

/// A reservation with the box it and its tube take, to pass over the far ones at once.
struct Reserved<'a> {
    path: &'a TimedPath,
    lo: [f64; 3],
    hi: [f64; 3],
}

/// The moves the rules refuse.
pub(super) struct Refusals<'a> {
    reserved: Vec<Reserved<'a>>,
    pub(super) radius_km: f64,
    /// Per (from, to) move, the start-time windows forbidden.
    constraints: HashMap<(Place, Place), Vec<(f64, f64)>, Fx>,
    /// Per place, the time windows the member may not be there.
    vertices: HashMap<Place, Vec<(f64, f64)>, Fx>,
    /// Where each constrained move starts, km, and the end of its window, s.
    constrained_at: Vec<([f64; 3], f64)>,
    /// The member's speed, km/s.
    speed_kms: f64,
    /// The latest time any reservation or constraint covers, s: a move starting after it is
    /// refused by nothing.
    pub(super) horizon_s: f64,
}

impl<'a> Refusals<'a> {
    pub(super) fn of(
        rules: &Rules<'a>,
        speed_kms: f64,
        at: impl Fn(Place) -> [f64; 3],
    ) -> Refusals<'a> {
        let radius_km = rules.separation_km + SEPARATION_SLACK_KM;
        let mut horizon_s = f64::NEG_INFINITY;
        let mut reserved = Vec::new();
        if rules.separation_km > 0.0 {
            for path in rules.reservations.iter().filter(|p| p.times_s.len() >= 2) {
                horizon_s = horizon_s.max(path.arrival_s());
                let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
                for p in &path.points_km {
                    for k in 0..3 {
                        lo[k] = lo[k].min(p[k] - radius_km);
                        hi[k] = hi[k].max(p[k] + radius_km);
                    }
                }
                reserved.push(Reserved { path, lo, hi });
            }
        }
        let mut constraints: HashMap<(Place, Place), Vec<(f64, f64)>, Fx> = HashMap::default();
        let mut constrained_at = Vec::new();
        let mut vertices: HashMap<Place, Vec<(f64, f64)>, Fx> = HashMap::default();
        for c in rules.constraints {
            horizon_s = horizon_s.max(c.t1_s);
            constrained_at.push((at(c.from.unwrap_or(c.to)), c.t1_s));
            match c.from {
                Some(from) => constraints.entry((from, c.to)).or_default(),
                None => vertices.entry(c.to).or_default(),
            }
            .push((c.t0_s, c.t1_s));
        }
        Refusals {
            reserved,
            radius_km,
            constraints,
            vertices,
            constrained_at,
            speed_kms,
            horizon_s,
        }
    }

    /// True if no move from `p` at `t` or after can be refused: `t` is past the horizon, or every
    /// reservation is out of the member's reach from there (`approach::out_of_reach`) and no
    /// constrained move's start can be reached within its window.
    pub(super) fn free(&self, p: [f64; 3], t: f64) -> bool {
        t > self.horizon_s
            || (self
                .reserved
                .iter()
                .all(|r| approach::out_of_reach(p, t, self.speed_kms, r.path, self.radius_km))
                && self.constrained_at.iter().all(|&(q, t1)| {
                    let d = distance_km(p, q);
                    t1 < t || d > self.speed_kms * (t1 - t) + 1e-9
                }))
    }

    /// True if a constraint forbids the member to be at `place` at `t`.
    pub(super) fn forbids_at(&self, place: Place, t: f64) -> bool {
        self.vertices
            .get(&place)
            .is_some_and(|w| w.iter().any(|&(t0, t1)| t0 <= t && t <= t1))
    }

    /// True if the move from `a` (at `ta`, place `pa`) to `b` (at `tb`, place `pb`) is refused.
    pub(super) fn refuses(
        &self,
        (a, ta, pa): ([f64; 3], f64, Place),
        (b, tb, pb): ([f64; 3], f64, Place),
    ) -> bool {
        if let Some(windows) = self.constraints.get(&(pa, pb))
            && windows.iter().any(|&(t0, t1)| t0 <= ta && ta < t1)
        {
            return true;
        }
        if self.forbids_at(pb, tb) {
            return true;
        }
        self.reserved.iter().any(|r| {
            let apart = (0..3).any(|k| a[k].max(b[k]) < r.lo[k] || a[k].min(b[k]) > r.hi[k]);
            !apart
                && tb >= r.path.departure_s()
                && ta <= r.path.arrival_s()
                && approach::leg_conflicts((a, ta), (b, tb), r.path, self.radius_km)
        })
    }
}

/// The quantum two labels' cost and km flown are equal within to be one label (their sums of the
/// same legs in another order differ by rounding only).
pub(super) const SAME: f64 = 1e-9;

pub(super) use crate::search::Fx;
