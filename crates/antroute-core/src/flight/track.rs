//! The route a flight flies and still has to fly: lattice points, their altitudes over terrain
//! (m AMSL; none on flat scenarios) and the ground distance along it, with the UAV's state at any
//! distance. The flight's timeline (`at_km`, distance flown, the commit point) is ground-track
//! distance, so that it reads the same flat or over terrain.

use crate::geom::{self, Point};

/// A route with its altitudes and the distance along it.
#[derive(Debug, Clone)]
pub(super) struct Track {
    /// Start to target, lattice points (cells).
    pub(super) points: Vec<Point>,
    /// The altitude of each point, m AMSL (over terrain only).
    pub(super) alts: Option<Vec<f64>>,
    /// Ground distance along `points` of each of them, km.
    cum: Vec<f64>,
    cell_km: f64,
}

impl Track {
    pub(super) fn new(points: Vec<Point>, alts: Option<Vec<f64>>, cell_km: f64) -> Track {
        let mut t = Track {
            points,
            alts,
            cum: Vec::new(),
            cell_km,
        };
        t.measure();
        t
    }

    fn measure(&mut self) {
        let km = self.cell_km;
        self.cum = std::iter::once(0.0)
            .chain(self.points.windows(2).scan(0.0, |s, w| {
                *s += w[0].dist(w[1]) * km;
                Some(*s)
            }))
            .collect();
    }

    /// The points in km: `x * cell_km`, `y * cell_km`, and the altitude in km over terrain
    /// (else 0), as a fleet's clock reads them (`fleet::timing::positions_km`).
    pub(super) fn positions_km(&self) -> Vec<[f64; 3]> {
        let km = self.cell_km;
        (0..self.points.len())
            .map(|i| {
                let z = self.alts.as_ref().map_or(0.0, |a| a[i] / 1000.0);
                [self.points[i].x * km, self.points[i].y * km, z]
            })
            .collect()
    }

    /// Ground distance to point `i`, km.
    pub(super) fn cum(&self, i: usize) -> f64 {
        self.cum[i]
    }

    /// Ground length of the whole route, km.
    pub(super) fn km(&self) -> f64 {
        self.cum.last().copied().unwrap_or(0.0)
    }

    /// Index of the last point.
    pub(super) fn last(&self) -> usize {
        self.points.len() - 1
    }

    /// The first point strictly beyond ground distance `s` (the last point at most).
    pub(super) fn beyond(&self, s: f64) -> usize {
        self.cum.partition_point(|&c| c <= s).min(self.last())
    }

    /// The segment the UAV is on at distance `s` (km), and how far along it (0 to 1).
    pub(super) fn locate(&self, s: f64) -> (usize, f64) {
        let last = self.last();
        let i = self.cum.partition_point(|&c| c <= s).clamp(1, last) - 1;
        let span = self.cum[i + 1] - self.cum[i];
        let t = if span > 0.0 {
            ((s - self.cum[i]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (i, t)
    }

    /// Where the UAV is at distance `s`, cells, and its heading, deg.
    pub(super) fn state_at(&self, s: f64) -> (Point, f64) {
        let (i, t) = self.locate(s);
        let (a, b) = (self.points[i], self.points[i + 1]);
        (
            Point::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)),
            geom::heading_deg(b.x - a.x, b.y - a.y),
        )
    }

    /// The UAV's altitude at distance `s`, m AMSL (over terrain only): straight between points.
    pub(super) fn altitude_at(&self, s: f64) -> Option<f64> {
        let (i, t) = self.locate(s);
        self.alts.as_ref().map(|z| z[i] + t * (z[i + 1] - z[i]))
    }

    /// The heading of the move into point `c` (c >= 1), deg.
    pub(super) fn heading_into(&self, c: usize) -> f64 {
        let (a, b) = (self.points[c - 1], self.points[c]);
        geom::heading_deg(b.x - a.x, b.y - a.y)
    }

    /// The points from `c` on, as pairs; and their altitudes (empty on flat scenarios).
    pub(super) fn onward(&self, c: usize) -> (Vec<[f64; 2]>, Vec<f64>) {
        (
            self.points[c..].iter().map(|p| [p.x, p.y]).collect(),
            self.alts
                .as_ref()
                .map(|z| z[c..].to_vec())
                .unwrap_or_default(),
        )
    }

    /// The route up to point `c`, then `next` (which starts at point `c`).
    pub(super) fn switch(&mut self, c: usize, next: Vec<Point>, next_alts: Option<Vec<f64>>) {
        self.points.truncate(c);
        self.points.extend(next);
        if let (Some(z), Some(n)) = (self.alts.as_mut(), next_alts) {
            z.truncate(c);
            z.extend(n);
        }
        self.measure();
    }

    /// The route from distance `from` to `to` (km): its points and their altitudes, cut where
    /// the two distances fall inside a leg; and for each of its legs the index of the route's
    /// leg it lies on.
    pub(super) fn part(&self, from: f64, to: f64) -> (Vec<Point>, Vec<f64>, Vec<usize>) {
        let (i, _) = self.locate(from);
        let (j, _) = self.locate(to);
        let mut points = vec![self.state_at(from).0];
        let mut alts: Vec<f64> = self.altitude_at(from).into_iter().collect();
        let mut legs = Vec::new();
        for k in i + 1..=j {
            points.push(self.points[k]);
            if let Some(z) = &self.alts {
                alts.push(z[k]);
            }
            legs.push(k - 1);
        }
        let end = self.state_at(to).0;
        if points.last() != Some(&end) {
            points.push(end);
            alts.extend(self.altitude_at(to));
            legs.push(j);
        }
        (points, alts, legs)
    }

    /// The flown path up to distance `s`: the route's points up to the UAV's position, which
    /// ends it, and their altitudes (empty on flat scenarios).
    pub(super) fn flown(&self, s: f64) -> (Vec<Point>, Vec<f64>) {
        let (i, _) = self.locate(s);
        let (here, _) = self.state_at(s);
        let mut out: Vec<Point> = self.points[..=i].to_vec();
        let mut alts: Vec<f64> = self
            .alts
            .as_ref()
            .map(|z| z[..=i].to_vec())
            .unwrap_or_default();
        if out.last() != Some(&here) {
            out.push(here);
            alts.extend(self.altitude_at(s));
        }
        (out, alts)
    }
}
