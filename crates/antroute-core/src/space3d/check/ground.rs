//! The ground as the checker reads it, on its own (never the terrain module's functions): the
//! heights, their bilinear interpolation, and the exact extremes of a quadratic profile against
//! the ground along a segment, from which it measures a leg's clearance and traces radar rays
//! over the 4/3 earth.

use crate::geom::Point;
use crate::terrain::{EARTH_RADIUS_KM, EFFECTIVE_EARTH_FACTOR};

/// A ray that grazes the ground within this many metres is clear (rounding).
const GRAZE_M: f64 = 1e-9;

/// The heights and their bilinear interpolation, clamped beyond the edges.
pub(super) struct Ground<'a> {
    pub(super) h: &'a [f32],
    pub(super) cols: usize,
    pub(super) rows: usize,
    pub(super) ox: f64,
    pub(super) oy: f64,
    pub(super) cell_km: f64,
}

impl Ground<'_> {
    fn at(&self, i: i64, j: i64) -> f64 {
        let i = i.clamp(0, self.cols as i64 - 1) as usize;
        let j = j.clamp(0, self.rows as i64 - 1) as usize;
        f64::from(self.h[j * self.cols + i])
    }

    /// The bilinear cell holding (x, y) and the offsets in it: (i, j, u, v) with u, v in [0, 1]
    /// (clamped to the edge beyond the grid).
    fn cell(&self, x: f64, y: f64) -> (i64, i64, f64, f64) {
        let axis = |c: f64, n: usize| {
            let last = (n as f64 - 1.0).max(0.0);
            let c = c.clamp(0.0, last);
            let i = (c.floor() as i64).min(n as i64 - 2).max(0);
            (i, (c - i as f64).clamp(0.0, 1.0))
        };
        let (i, u) = axis(x - self.ox, self.cols);
        let (j, v) = axis(y - self.oy, self.rows);
        (i, j, u, v)
    }

    pub(super) fn height(&self, x: f64, y: f64) -> f64 {
        let (i, j, u, v) = self.cell(x, y);
        let (h00, h10, h01, h11) = (
            self.at(i, j),
            self.at(i + 1, j),
            self.at(i, j + 1),
            self.at(i + 1, j + 1),
        );
        h00 * (1.0 - u) * (1.0 - v) + h10 * u * (1.0 - v) + h01 * (1.0 - u) * v + h11 * u * v
    }

    /// The earth's drop over the 4/3 earth per squared cell of horizontal distance, m.
    pub(super) fn drop_per_cell2(&self) -> f64 {
        self.cell_km * self.cell_km * 1000.0 / (2.0 * EFFECTIVE_EARTH_FACTOR * EARTH_RADIUS_KM)
    }

    /// The least over t in [0, 1] of `sign x (q(t) - ground(a + t (b - a)))`, q(t) = q0 + q1 t +
    /// q2 t^2 (m), and a t where it is: for each piece between grid lines the ground is a
    /// quadratic in t whose coefficients come from the cell's four heights, so its least is
    /// exact (at an end of the piece or its vertex).
    pub(super) fn least(&self, a: Point, b: Point, q: [f64; 3], sign: f64) -> (f64, f64) {
        let mut lowest = (f64::INFINITY, 0.0);
        self.each_piece(a, b, q, sign, |t0, t1, [c0, c1, c2]| {
            let gap = |t: f64| c0 + t * (c1 + t * c2);
            for t in [t0, t1] {
                if gap(t) < lowest.0 {
                    lowest = (gap(t), t);
                }
            }
            if c2 > 0.0 {
                let tv = -c1 / (2.0 * c2);
                if tv > t0 && tv < t1 && gap(tv) < lowest.0 {
                    lowest = (gap(tv), tv);
                }
            }
        });
        lowest
    }

    /// The least over t in (0, 1] of `(q(t) - ground(a + t (b - a))) / t` and a t where it is:
    /// on each piece c0 / t + c1 + c2 t, least at an end or at t = sqrt(c0 / c2) (exact). At t = 0
    /// its limit: +inf above the ground, c1 on it, -inf below it.
    fn least_per_t(&self, a: Point, b: Point, q: [f64; 3]) -> (f64, f64) {
        let mut lowest = (f64::INFINITY, 1.0);
        self.each_piece(a, b, q, 1.0, |t0, t1, [c0, c1, c2]| {
            let ratio = |t: f64| c0 / t + c1 + c2 * t;
            let mut keep = |v: f64, t: f64| {
                if v < lowest.0 {
                    lowest = (v, t);
                }
            };
            keep(ratio(t1), t1);
            if t0 > 0.0 {
                keep(ratio(t0), t0);
            } else if c0 < 0.0 {
                keep(f64::NEG_INFINITY, 0.0);
            } else if c0 == 0.0 {
                keep(c1, 0.0);
            }
            if c0 > 0.0 && c2 > 0.0 {
                let tv = (c0 / c2).sqrt();
                if tv > t0 && tv < t1 {
                    keep(ratio(tv), tv);
                }
            }
        });
        lowest
    }

    /// Calls `piece(t0, t1, [c0, c1, c2])` for each piece [t0, t1] of [0, 1] between the grid
    /// lines that the segment from `a` to `b` crosses, with `sign x (q(t) - ground(a + t (b -
    /// a)))` = c0 + c1 t + c2 t^2 on it, in order along the segment.
    fn each_piece(
        &self,
        a: Point,
        b: Point,
        [q0, q1, q2]: [f64; 3],
        sign: f64,
        mut piece: impl FnMut(f64, f64, [f64; 3]),
    ) {
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        let mut cuts = vec![0.0, 1.0];
        for (from, delta, origin) in [(a.x, dx, self.ox), (a.y, dy, self.oy)] {
            if delta != 0.0 {
                let (s, e) = (from - origin, from - origin + delta);
                let (lo, hi) = (s.min(e), s.max(e));
                let mut k = lo.floor() + 1.0;
                while k < hi {
                    cuts.push((k - s) / delta);
                    k += 1.0;
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        for w in cuts.windows(2) {
            let (t0, t1) = (w[0], w[1]);
            if t1 <= t0 {
                continue;
            }
            let tm = 0.5 * (t0 + t1);
            let (i, j, _, _) = self.cell(a.x + tm * dx, a.y + tm * dy);
            // u(t) = u0 + du t, v(t) = v0 + dv t, frozen at the edge beyond the grid (the pieces
            // are cut at every integer line, so a piece lies wholly on one side of an edge)
            let lin = |start: f64, delta: f64, i: i64, n: usize| {
                let mid = start + tm * delta;
                if n < 2 || mid <= 0.0 {
                    (0.0, 0.0)
                } else if mid >= (n - 1) as f64 {
                    (1.0, 0.0)
                } else {
                    (start - i as f64, delta)
                }
            };
            let (u0, du) = lin(a.x - self.ox, dx, i, self.cols);
            let (v0, dv) = lin(a.y - self.oy, dy, j, self.rows);
            let (h00, h10, h01, h11) = (
                self.at(i, j),
                self.at(i + 1, j),
                self.at(i, j + 1),
                self.at(i + 1, j + 1),
            );
            let (p, q, r, s) = (h00, h10 - h00, h01 - h00, h11 - h10 - h01 + h00);
            // ground(t) = g0 + g1 t + g2 t^2
            let g0 = p + q * u0 + r * v0 + s * u0 * v0;
            let g1 = q * du + r * dv + s * (u0 * dv + v0 * du);
            let g2 = s * du * dv;
            piece(
                t0,
                t1,
                [sign * (q0 - g0), sign * (q1 - g1), sign * (q2 - g2)],
            );
        }
    }

    /// A bound on the ground's slope anywhere (m of height per m horizontally): in each cell
    /// the bilinear ground's gradient is at most the largest height step of the cell's edges
    /// along x and along y, so the ground is Lipschitz with the largest of their norms.
    pub(super) fn slope_bound(&self) -> f64 {
        let mut most = 0.0f64;
        for j in 0..self.rows.saturating_sub(1).max(1) as i64 {
            for i in 0..self.cols.saturating_sub(1).max(1) as i64 {
                let sx = (self.at(i + 1, j) - self.at(i, j))
                    .abs()
                    .max((self.at(i + 1, j + 1) - self.at(i, j + 1)).abs());
                let sy = (self.at(i, j + 1) - self.at(i, j))
                    .abs()
                    .max((self.at(i + 1, j + 1) - self.at(i + 1, j)).abs());
                most = most.max(sx.hypot(sy));
            }
        }
        most / (self.cell_km * 1000.0)
    }

    /// The least height above the ground of the straight leg from `a` at `za` to `b` at `zb`
    /// (m AMSL), m: exact.
    pub(super) fn lowest_clearance(&self, a: Point, za: f64, b: Point, zb: f64) -> f64 {
        self.least(a, b, [za, zb - za, 0.0], 1.0).0
    }

    /// The ray from the antenna at `c`, `zc` to `p` at `z` over the 4/3 earth: its least gap
    /// above the ground (m) and the fraction of it where that is (0 at the antenna). Between
    /// grid lines the gap is a quadratic in the fraction, so the least is exact.
    pub(super) fn ray(&self, c: Point, zc: f64, p: Point, z: f64) -> (f64, f64) {
        let d_km = c.dist(p) * self.cell_km;
        let bulge = d_km * d_km * 1000.0 / (2.0 * EFFECTIVE_EARTH_FACTOR * EARTH_RADIUS_KM);
        // ray(t) = zc + (z - zc - bulge) t + bulge t^2
        self.least(c, p, [zc, z - zc - bulge, bulge], 1.0)
    }

    /// How far `p` at `z` flies above the lowest altitude at which the antenna at `c`, `zc` sees
    /// it, m (negative where it is hidden): the least over the fraction t of the ray of its gap
    /// above the ground over t, so that its gap at t is at least t times this; and that t, the
    /// ground that decides it.
    pub(super) fn headroom(&self, c: Point, zc: f64, p: Point, z: f64) -> (f64, f64) {
        let d_km = c.dist(p) * self.cell_km;
        let bulge = d_km * d_km * 1000.0 / (2.0 * EFFECTIVE_EARTH_FACTOR * EARTH_RADIUS_KM);
        self.least_per_t(c, p, [zc, z - zc - bulge, bulge])
    }

    /// Whether the antenna at `c`, `zc` sees `p` at `z` (m AMSL) over the ground.
    pub(super) fn sees(&self, c: Point, zc: f64, p: Point, z: f64) -> bool {
        self.ray(c, zc, p, z).0 >= -GRAZE_M
    }
}
