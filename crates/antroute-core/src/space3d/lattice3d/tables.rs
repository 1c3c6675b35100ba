//! The tables of the 3D lattice that take its set-up's time: the clearance tables, which no
//! radar changes, and the radar tables with the exact sight at the samples of every move near a
//! radar.

use super::{Antenna, NONE, Near, RADIUS_SLACK_CELLS, Sample, Space3d};
use crate::geom::{self, Point};
use crate::search::Fx;
use crate::space3d::cost::EXPOSURE_REACH_RADII;
use crate::space3d::shadow::{Floor, floor_between};
use crate::space3d::sight::{SIGHT_MARGIN_M, Sighting, lowest_visible};
use crate::world::Footprint;
use rayon::prelude::*;
use std::collections::HashMap;

/// One radar's exact sightings by sample point (its coordinates' bits): a cell's centre is the
/// first or last sample of each of the 32 moves from and into it, and `lowest_visible` (a trace
/// of the ray's every grid piece) was the larger part of a cold 3D plan's instructions; a point
/// met again reads the sighting made for it, the same value the trace would give.
type Sightings = HashMap<(u64, u64), Sighting, Fx>;

/// The tables of a 3D lattice that take its set-up's time (the bilinear ground at every move's
/// samples, and the exact radar sight at them, `RadarTables3d`): made once per world and set-up
/// (`Space3d::new` keeps them with the world), since they depend on neither the start nor the
/// planner. These depend on no radar either: a replan after a pop-up reads them again
/// (`World::cached_across_radars`).
#[derive(Default)]
pub(super) struct GroundTables3d {
    /// Per (cell, direction, layer), index `(cell * d + k) * nl + la`: the lowest layer a move
    /// from there may end on that keeps the clearance and the climb limit (every layer from it
    /// up to `la + climb[k]` keeps them: the clearance only grows with either end's altitude);
    /// `NONE` where no move along k is allowed or `la` is no state.
    pub(super) low: Vec<u8>,
    /// Per (cell, direction): the mean ground height over the move's samples, m (only with an
    /// altitude weight).
    pub(super) mean_ground: Vec<f64>,
}

/// A stretch's floor this close below the exact sight at both its ends is kept without trying
/// the other walls, m: a move closer to it than the margin and this is tested exactly
/// (`shadow::seen_on`) at its query.
const CLOSE_ENOUGH_M: f64 = 0.25;

impl Footprint for GroundTables3d {
    fn footprint(&self) -> usize {
        self.low.footprint() + self.mean_ground.footprint()
    }
}

/// The radar tables of a 3D lattice (`Space3d::radar_tables`), kept with the world under the
/// antennas they were made for, across radar updates: a table for other antennas is made from
/// them, each radar's part read again where its antenna is among them.
#[derive(Default)]
pub(super) struct RadarTables3d {
    /// The antennas they were made for, in order (`Near::radar` indexes them).
    pub(super) antennas: Vec<Antenna>,
    /// CSR over (cell, direction): `near[near_start[i]..near_start[i + 1]]`.
    pub(super) near_start: Vec<u32>,
    pub(super) near: Vec<Near>,
    pub(super) samples: Vec<Sample>,
}

/// One radar's part of the radar tables: each move near it (its index, cell * d + k) and its
/// samples, in move order.
type RadarPart = Vec<(u32, Vec<Sample>)>;

impl RadarTables3d {
    /// Each radar's part, by its index in `antennas`, read back from the CSR (`d` directions,
    /// `intervals` per direction: a move along k has intervals[k] + 1 samples).
    fn parts(&self, d: usize, intervals: &[usize]) -> Vec<RadarPart> {
        let mut parts: Vec<RadarPart> = vec![Vec::new(); self.antennas.len()];
        for m in 0..self.near_start.len().saturating_sub(1) {
            let n = intervals[m % d] + 1;
            let entries = self.near_start[m] as usize..self.near_start[m + 1] as usize;
            for e in &self.near[entries] {
                let first = e.first as usize;
                parts[e.radar as usize].push((m as u32, self.samples[first..first + n].to_vec()));
            }
        }
        parts
    }
}

impl Footprint for RadarTables3d {
    fn footprint(&self) -> usize {
        self.near_start.footprint() + self.near.footprint() + self.samples.footprint()
    }
}

impl Space3d<'_> {
    /// The clearance tables (`GroundTables3d`).
    pub(super) fn make_ground_tables(&self) -> GroundTables3d {
        GroundTables3d {
            low: self.clearance_table(self.clearance_m),
            mean_ground: if self.weights.altitude > 0.0 {
                self.mean_ground_table()
            } else {
                Vec::new()
            },
        }
    }

    /// The radar tables (`RadarTables3d`), the part of each radar whose antenna `before` has
    /// read from it rather than made again (a radar's part depends on its antenna, the ground,
    /// the layers and the allowed moves alone: `before` is kept under the same set-up and
    /// ground, so the part is the one that would be made).
    pub(super) fn make_radar_tables(&self, before: Option<&RadarTables3d>) -> RadarTables3d {
        let mut kept: Vec<Option<RadarPart>> = vec![None; self.antennas.len()];
        if let Some(before) = before {
            let mut parts = before.parts(self.d, &self.intervals);
            for (i, a) in self.antennas.iter().enumerate() {
                if let Some(j) = before.antennas.iter().position(|b| b == a) {
                    kept[i] = Some(std::mem::take(&mut parts[j]));
                }
            }
        }
        let (near_start, near, samples) = self.radar_tables(kept);
        RadarTables3d {
            antennas: self.antennas.clone(),
            near_start,
            near,
            samples,
        }
    }

    /// The sample point `i` of `n` on the move from `a` to `b`.
    #[inline]
    fn sample(a: Point, b: Point, i: usize, n: usize) -> Point {
        let f = i as f64 / n as f64;
        Point::new(a.x + f * (b.x - a.x), a.y + f * (b.y - a.y))
    }

    /// The end of the move along `k` from `cell`, in cell units (it may lie off the map).
    pub(super) fn end_point(&self, cell: usize, k: usize) -> Point {
        let p = self.lattice.point(cell);
        let (dx, dy) = self.lattice.dirs[k];
        Point::new(p.x + f64::from(dx), p.y + f64::from(dy))
    }

    /// The `low` table (see the field), one map row per task.
    fn clearance_table(&self, clearance: f64) -> Vec<u8> {
        let (d, nl, cols) = (self.d, self.nl, self.lattice.cols);
        let mut low = vec![NONE; self.lattice.cell_count() * d * nl];
        low.par_chunks_mut(cols * d * nl)
            .enumerate()
            .for_each(|(row, chunk)| {
                for x in 0..cols {
                    let cell = row * cols + x;
                    for k in 0..d {
                        let at = (x * d + k) * nl;
                        self.clearance_moves(cell, k, clearance, &mut chunk[at..at + nl]);
                    }
                }
            });
        low
    }

    /// One (cell, direction)'s entries of the `low` table into `out` (one per layer).
    fn clearance_moves(&self, cell: usize, k: usize, clearance: f64, out: &mut [u8]) {
        if self.lattice.free[cell] & (1 << k) == 0 {
            return;
        }
        let t = self.terrain;
        let (a, b) = (self.lattice.point(cell), self.end_point(cell, k));
        let layers = &self.layers;
        let (Some(floor_a), Some(floor_b)) = (
            layers.lowest_above(t.height_at(a.x, a.y), clearance),
            layers.lowest_above(t.height_at(b.x, b.y), clearance),
        ) else {
            return;
        };
        let high = t.max_on_segment(a, b) + clearance;
        let climb = self.climb[k];
        for (la, entry) in out.iter_mut().enumerate().skip(floor_a) {
            let za = layers.z(la);
            let lo = floor_b.max(la.saturating_sub(climb));
            let hi = (la + climb).min(self.nl - 1);
            // the clearance grows with the far end's altitude: the first layer that keeps it
            let first = (lo..=hi).find(|&lb| {
                let zb = layers.z(lb);
                za.min(zb) >= high || t.lowest_clearance(a, za, b, zb) >= clearance
            });
            if let Some(lb) = first {
                *entry = lb as u8;
            }
        }
    }

    /// The mean ground height over each move's samples, per (cell, direction).
    fn mean_ground_table(&self) -> Vec<f64> {
        let d = self.d;
        (0..self.lattice.cell_count() * d)
            .into_par_iter()
            .map(|i| {
                let (cell, k) = (i / d, i % d);
                let (a, b) = (self.lattice.point(cell), self.end_point(cell, k));
                let n = self.intervals[k];
                let sum: f64 = (0..=n)
                    .map(|s| {
                        let p = Self::sample(a, b, s, n);
                        self.terrain.height_at(p.x, p.y)
                    })
                    .sum();
                sum / (n + 1) as f64
            })
            .collect()
    }

    /// The samples of the move from `a` to `b` (`n` intervals) near the radar `r` (`Sample`):
    /// the exact sight at each within `reach2` (cells^2) of the antenna, and the floor of each
    /// stretch between samples that comes within the radar's area.
    fn move_samples(
        &self,
        r: &Antenna,
        (a, b): (Point, Point),
        n: usize,
        reach2: f64,
        (buf, seen): (&mut Vec<f64>, &mut Sightings),
    ) -> Vec<Sample> {
        // a stretch that comes this close needs its floor
        let area2 = (r.radius + 2.0 * RADIUS_SLACK_CELLS).powi(2);
        // a floor at or above this hides the stretch from every layer
        let hides_all = self.layers.z(self.nl - 1) + SIGHT_MARGIN_M + 1e-6;
        let lowest = self.layers.z(0);
        let point = |i: usize| Self::sample(a, b, i, n);
        let near_move = geom::segment_point_dist2(a, b, r.center) < area2;
        let stretch = |i: usize| {
            i < n
                && near_move
                && geom::segment_point_dist2(point(i), point(i + 1), r.center) < area2
        };
        let sights: Vec<Option<Sighting>> = (0..=n)
            .map(|i| {
                let wanted =
                    point(i).dist2(r.center) < reach2 || stretch(i) || (i > 0 && stretch(i - 1));
                wanted.then(|| {
                    let p = point(i);
                    *seen
                        .entry((p.x.to_bits(), p.y.to_bits()))
                        .or_insert_with(|| lowest_visible(self.terrain, r.center, r.z, p, buf))
                })
            })
            .collect();
        (0..=n)
            .map(|i| {
                let p = point(i);
                let h2 = p.dist2(r.center);
                let seen_from = match sights[i] {
                    Some(w) if h2 < reach2 => w.lowest_m - SIGHT_MARGIN_M,
                    _ => f64::INFINITY,
                };
                let floor = match (stretch(i), sights[i], sights.get(i + 1)) {
                    (true, Some(w0), Some(&Some(w1))) => {
                        // no floor exceeds an end's sight: if one is within the margin of the
                        // lowest layer, the floor hides nothing there
                        if w0.lowest_m.min(w1.lowest_m) - SIGHT_MARGIN_M <= lowest {
                            Floor::NONE
                        } else {
                            let enough = Floor {
                                from: (w0.lowest_m - CLOSE_ENOUGH_M).min(hides_all),
                                to: (w1.lowest_m - CLOSE_ENOUGH_M).min(hides_all),
                            };
                            let ends = ((p, w0), (point(i + 1), w1));
                            floor_between(self.terrain, (r.center, r.z), ends.0, ends.1, enough)
                        }
                    }
                    _ => Floor {
                        from: f64::INFINITY,
                        to: f64::INFINITY,
                    },
                };
                Sample {
                    seen_from,
                    h2,
                    floor,
                }
            })
            .collect()
    }

    /// The radar tables: every allowed move that comes within a radar's reach (its radius, or
    /// `EXPOSURE_REACH_RADII` radii with an exposure weight) and the sight at its samples.
    /// They are the CSR `near_start`, `near` and `samples` of `RadarTables3d`. A radar whose
    /// part is in `kept` (by its index) takes it as it is.
    fn radar_tables(&self, kept: Vec<Option<RadarPart>>) -> (Vec<u32>, Vec<Near>, Vec<Sample>) {
        let reach_radii = if self.weights.exposure > 0.0 {
            EXPOSURE_REACH_RADII
        } else {
            1.0
        };
        let (d, cols, rows) = (self.d, self.lattice.cols, self.lattice.rows);
        let origin = self.lattice.origin;
        // per radar: (move index, its samples), in move order
        let per_radar: Vec<RadarPart> = self
            .antennas
            .par_iter()
            .zip(kept)
            .map(|(r, kept)| {
                if let Some(part) = kept {
                    return part;
                }
                let reach = r.radius * reach_radii;
                let reach2 = reach * reach;
                let box_of = |c: f64, o: i64, n: usize| {
                    let lo = ((c - reach - 3.0).floor() as i64 - o).clamp(0, n as i64) as usize;
                    let hi = ((c + reach + 3.0).ceil() as i64 - o + 1).clamp(0, n as i64) as usize;
                    lo..hi
                };
                let area = r.radius + 2.0 * RADIUS_SLACK_CELLS;
                let mut buf = Vec::new();
                let mut seen = Sightings::default();
                let mut out = Vec::new();
                for y in box_of(r.center.y, origin[1], rows) {
                    for x in box_of(r.center.x, origin[0], cols) {
                        let cell = y * cols + x;
                        for k in 0..d {
                            if self.lattice.free[cell] & (1 << k) == 0 {
                                continue;
                            }
                            let (a, b) = (self.lattice.point(cell), self.end_point(cell, k));
                            let closest2 = geom::segment_point_dist2(a, b, r.center);
                            if closest2 >= reach2 && closest2 >= area * area {
                                continue;
                            }
                            let n = self.intervals[k];
                            let samples =
                                self.move_samples(r, (a, b), n, reach2, (&mut buf, &mut seen));
                            out.push(((cell * d + k) as u32, samples));
                        }
                    }
                }
                out
            })
            .collect();
        let moves = self.lattice.cell_count() * d;
        let mut count = vec![0u32; moves + 1];
        for list in &per_radar {
            for (m, _) in list {
                count[*m as usize + 1] += 1;
            }
        }
        for i in 0..moves {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let none = Near {
            radar: 0,
            first: 0,
            hidden_below: f64::NEG_INFINITY,
        };
        let mut near = vec![none; count[moves] as usize];
        let mut samples = Vec::new();
        for (r, list) in per_radar.into_iter().enumerate() {
            for (m, s) in list {
                let slot = &mut fill[m as usize];
                let lowest = s[..s.len() - 1]
                    .iter()
                    .fold(f64::INFINITY, |m, x| m.min(x.floor.from).min(x.floor.to));
                near[*slot as usize] = Near {
                    radar: r as u32,
                    first: samples.len() as u32,
                    hidden_below: lowest - SIGHT_MARGIN_M,
                };
                *slot += 1;
                samples.extend(s);
            }
        }
        (count, near, samples)
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::{Combine, RadarSpec};
    use crate::space3d::{Setup3d, Space3d};
    use crate::world::World;

    /// The radar tables of `world`'s 3D lattice, as text (exact: Debug prints each f64 so that
    /// it reads back to the same bits).
    fn tables(world: &World) -> String {
        let setup = Setup3d::from_scenario(world.scenario()).unwrap().unwrap();
        let space = Space3d::new(world, &setup).unwrap();
        let t = &space.tables;
        format!(
            "{:?} {:?} {:?} {:?}",
            t.antennas, t.near_start, t.near, t.samples
        )
    }

    /// The radar tables read a sample point's sighting from the radar's kept ones
    /// (`Sightings`): they are the tables traced afresh for every sample of every move.
    #[test]
    fn radar_tables_with_sightings_kept_by_point_are_those_traced_for_every_sample() {
        let scenarios = [
            crate::presets::preset("terrain-ridge").unwrap(),
            crate::presets::preset("terrain-valley-radar").unwrap(),
            crate::generate::generate_terrain(32, (4, 8), 5).unwrap(),
        ];
        for s in scenarios {
            let world = World::new(s);
            let setup = Setup3d::from_scenario(world.scenario()).unwrap().unwrap();
            let space = Space3d::new(&world, &setup).unwrap();
            let t = &space.tables;
            let reach_radii = if space.weights.exposure > 0.0 {
                crate::space3d::cost::EXPOSURE_REACH_RADII
            } else {
                1.0
            };
            let mut buf = Vec::new();
            let mut moves = 0;
            for m in 0..t.near_start.len() - 1 {
                let (cell, k) = (m / space.d, m % space.d);
                let n = space.intervals[k];
                let ends = (space.lattice.point(cell), space.end_point(cell, k));
                for e in &t.near[t.near_start[m] as usize..t.near_start[m + 1] as usize] {
                    let r = &space.antennas[e.radar as usize];
                    let reach2 = (r.radius * reach_radii).powi(2);
                    // a fresh store of sightings: every sample traced
                    let fresh = &mut super::Sightings::default();
                    let traced = space.move_samples(r, ends, n, reach2, (&mut buf, fresh));
                    let kept = &t.samples[e.first as usize..e.first as usize + n + 1];
                    assert_eq!(format!("{kept:?}"), format!("{traced:?}"), "move {m}");
                    moves += 1;
                }
            }
            assert!(moves > 100, "{moves} moves near a radar");
        }
    }

    /// `Space3d::any_sample_seen_inside` as it was written before (its array of samples zeroed
    /// for every move), for the test that both give the same answers and exposures.
    fn any_sample_seen_inside_zeroed(
        space: &Space3d,
        near: &[super::Near],
        k: usize,
        (za, zb): (f64, f64),
        exposure: &mut f64,
    ) -> bool {
        let n = space.intervals[k];
        let mut per_sample = [0.0f64; 64];
        let per_sample = &mut per_sample[..(n + 1).min(64)];
        for e in near {
            let r = &space.antennas[e.radar as usize];
            let inside2 = (r.radius + super::RADIUS_SLACK_CELLS).powi(2);
            let samples = &space.tables.samples[e.first as usize..e.first as usize + n + 1];
            for (i, s) in samples.iter().enumerate() {
                let z = za + (i as f64 / n as f64) * (zb - za);
                if z < s.seen_from {
                    continue;
                }
                let dz = (z - r.z) / space.m_per_cell;
                let d2 = s.h2 + dz * dz;
                if d2 < inside2 {
                    return true;
                }
                if i < per_sample.len() {
                    let p = if d2 * d2 <= r.c { 1.0 } else { r.c / (d2 * d2) };
                    per_sample[i] = match space.combine {
                        Combine::Sum => (per_sample[i] + p).min(1.0),
                        Combine::Union => 1.0 - (1.0 - per_sample[i]) * (1.0 - p),
                    };
                }
            }
        }
        *exposure = per_sample.iter().sum::<f64>() / per_sample.len() as f64;
        false
    }

    /// The samples' test with its array zeroed only when a radar sees a sample gives the
    /// answers and exposures (bit for bit) of the test zeroing it for every move, at every
    /// move near a radar from every layer to every layer it may land on: with the set-up's exposure weight and
    /// with one (the radars' reach then wider), summed and combined as a union.
    #[test]
    fn the_samples_test_zeroing_on_the_first_sighting_is_the_one_zeroing_every_move() {
        let scenarios = [
            crate::presets::preset("terrain-ridge").unwrap(),
            crate::presets::preset("terrain-valley-radar").unwrap(),
            crate::generate::generate_terrain(32, (4, 8), 5).unwrap(),
        ];
        let (mut tested, mut exposed) = (0, 0);
        for s in &scenarios {
            for (exposure_weight, combine) in [
                (0.0, Combine::Sum),
                (2.0, Combine::Sum),
                (2.0, Combine::Union),
            ] {
                let mut s = s.clone();
                s.threat.combine = combine;
                let world = World::new(s);
                let mut setup = Setup3d::from_scenario(world.scenario()).unwrap().unwrap();
                setup.params.exposure_weight = exposure_weight;
                let space = Space3d::new(&world, &setup).unwrap();
                for m in 0..space.tables.near_start.len() - 1 {
                    let (cell, k) = (m / space.d, m % space.d);
                    let near = space.near(m);
                    if near.is_empty() {
                        continue;
                    }
                    for la in 0..space.nl {
                        let Some((landings, _)) = space.landings(cell, la, k) else {
                            continue;
                        };
                        for lb in landings {
                            let (za, zb) = (space.layers.z(la), space.layers.z(lb));
                            let (mut now, mut before) = (f64::NAN, f64::NAN);
                            let a = space.any_sample_seen_inside(near, k, za, zb, true, &mut now);
                            let b = any_sample_seen_inside_zeroed(
                                &space,
                                near,
                                k,
                                (za, zb),
                                &mut before,
                            );
                            assert_eq!(a, b, "{cell} {k} {la} {lb}");
                            if !a {
                                assert_eq!(now.to_bits(), before.to_bits(), "{cell} {k} {la}");
                                exposed += usize::from(now > 0.0);
                            }
                            tested += 1;
                        }
                    }
                }
            }
        }
        assert!(
            tested > 100_000 && exposed > 1000,
            "{tested} tested, {exposed} exposed"
        );
    }

    #[test]
    fn radar_tables_made_from_the_kept_ones_after_an_update_are_those_made_anew() {
        let scenario = crate::presets::preset("terrain-ridge").unwrap();
        let mut world = World::new(scenario);
        let first = tables(&world);
        // a pop-up: the kept tables (kept across it) give every radar's part but the new one's
        let setup = Setup3d::from_scenario(world.scenario()).unwrap().unwrap();
        let base = format!(
            "3D lattice radar tables: {} antennas ",
            setup.key_but_radars()
        );
        world.add_radar(RadarSpec::new([2.0, 3.0], 3.0)).unwrap();
        let kept = world.kept_across_radars_like::<super::RadarTables3d>(&base);
        assert_eq!(
            kept.unwrap().antennas.len(),
            world.scenario().radars.len() - 1
        );
        let added = tables(&world);
        assert_eq!(added, tables(&World::new(world.scenario().clone())));
        assert_ne!(added, first);
        // a radar removed: every part read from the tables before
        world.remove_radar(0).unwrap();
        let removed = tables(&world);
        assert_eq!(removed, tables(&World::new(world.scenario().clone())));
        // and added again as it was: the first radars' tables, in the new order
        world
            .add_radar(crate::presets::preset("terrain-ridge").unwrap().radars[0].clone())
            .unwrap();
        assert_eq!(
            tables(&world),
            tables(&World::new(world.scenario().clone()))
        );
    }
}
