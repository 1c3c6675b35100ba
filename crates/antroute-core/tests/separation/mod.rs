//! The fleet tests' own exact least separation of timed paths, independent of the fleet
//! checker: between two breakpoints of either path both members fly straight at constant
//! speed, so the vector between them is linear in time and its least length on that stretch is
//! found in closed form (the vertex of a quadratic, clamped to the stretch).

use antroute_core::fleet::search::TimedPath;

/// Where a timed path is at `t`, `t` within its flight: linear between its points.
fn at(points: &[[f64; 3]], times: &[f64], t: f64) -> [f64; 3] {
    let k = times.partition_point(|&x| x <= t).clamp(1, times.len() - 1);
    let (t0, t1) = (times[k - 1], times[k]);
    let u = if t1 > t0 {
        ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let (a, b) = (points[k - 1], points[k]);
    [0, 1, 2].map(|i| a[i] + u * (b[i] - a[i]))
}

/// The least distance, km, between two members while both are in the air (+inf when their
/// flights do not overlap in time).
fn pair(p: (&[[f64; 3]], &[f64]), q: (&[[f64; 3]], &[f64])) -> f64 {
    let lo = p.1[0].max(q.1[0]);
    let hi = p.1.last().unwrap().min(*q.1.last().unwrap());
    if lo > hi {
        return f64::INFINITY;
    }
    let mut cuts: Vec<f64> =
        p.1.iter()
            .chain(q.1)
            .copied()
            .filter(|&t| t > lo && t < hi)
            .collect();
    cuts.push(lo);
    cuts.push(hi);
    cuts.sort_by(f64::total_cmp);
    let gap = |t: f64| {
        let (a, b) = (at(p.0, p.1, t), at(q.0, q.1, t));
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    };
    let mut least = f64::INFINITY;
    for w in cuts.windows(2) {
        // on (w[0], w[1]) neither path turns: the gap is r0 + u (r1 - r0), u in [0, 1]
        let r0 = gap(w[0]);
        let r1 = gap(w[1]);
        let dr = [r1[0] - r0[0], r1[1] - r0[1], r1[2] - r0[2]];
        let dd = dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2];
        let u = if dd > 0.0 {
            (-(r0[0] * dr[0] + r0[1] * dr[1] + r0[2] * dr[2]) / dd).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = [0, 1, 2].map(|i| r0[i] + u * dr[i]);
        least = least.min((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt());
    }
    least
}

/// The exact least distance, km, between any two of `paths` at the same moment while both are
/// in the air.
pub fn least_separation_km(paths: &[&TimedPath]) -> f64 {
    let mut least = f64::INFINITY;
    for i in 0..paths.len() {
        for j in i + 1..paths.len() {
            let (p, q) = (paths[i], paths[j]);
            least = least.min(pair((&p.points_km, &p.times_s), (&q.points_km, &q.times_s)));
        }
    }
    least
}
