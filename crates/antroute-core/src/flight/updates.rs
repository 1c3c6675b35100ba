//! What the UAV learns at an event and how the world takes it: the threats known from then on
//! (for the check of the flown path), and the changes the world applies or defers while they
//! cover the UAV.

use super::check::Known;
use super::replan::ChangedArea;
use super::{Deferred, Flight};
use crate::geom::Point;
use crate::scenario::{Change, Event};

impl Flight {
    /// Records what event `event` (learned of at `s`) changes in what the UAV knows, for the
    /// check of the flown path; gives the area it changed.
    pub(super) fn learn(&mut self, event: &Event, s: f64) -> ChangedArea {
        match event.change() {
            Change::Radar(r) => {
                self.radars.push(Known {
                    threat: r.clone(),
                    from_km: s,
                    until_km: f64::INFINITY,
                });
                ChangedArea {
                    center: Point::new(r.center[0], r.center[1]),
                    radius: r.radius,
                }
            }
            Change::RemoveRadar(i) => {
                // `remove_radar` names the scenario's list, whose radars come first
                self.radars[i].until_km = self.radars[i].until_km.min(s);
                let r = &self.radars[i].threat;
                ChangedArea {
                    center: Point::new(r.center[0], r.center[1]),
                    radius: r.radius,
                }
            }
            Change::NoFly(z) => {
                self.zones.push(Known {
                    threat: z.clone(),
                    from_km: s,
                    until_km: f64::INFINITY,
                });
                let pts = z.points();
                let n = pts.len() as f64;
                let center = Point::new(
                    pts.iter().map(|p| p.x).sum::<f64>() / n,
                    pts.iter().map(|p| p.y).sum::<f64>() / n,
                );
                let radius = pts.iter().map(|p| p.dist(center)).fold(0.0, f64::max);
                ChangedArea { center, radius }
            }
        }
    }

    /// Removes a switched-off radar from the world (or from the changes still deferred).
    pub(super) fn remove_from_world(&mut self, event: &Event) {
        let Change::RemoveRadar(i) = event.change() else {
            return;
        };
        if let Some(j) = self.world_radars.iter().position(|&k| k == i) {
            if self.world.remove_radar(j).is_ok() {
                self.world_radars.remove(j);
            }
        } else {
            self.deferred
                .retain(|d| !matches!(d, Deferred::Radar(_, k) if *k == i));
        }
    }

    /// Applies the deferred changes the world takes now; true if none is left.
    pub(super) fn apply_deferred(&mut self) -> bool {
        let mut left = Vec::new();
        for d in std::mem::take(&mut self.deferred) {
            let taken = match &d {
                Deferred::Radar(r, k) => {
                    let ok = self.world.add_radar(r.clone()).is_ok();
                    if ok {
                        self.world_radars.push(*k);
                    }
                    ok
                }
                Deferred::Zone(z) => self.world.add_no_fly(z.clone()).is_ok(),
            };
            if !taken {
                left.push(d);
            }
        }
        self.deferred = left;
        self.deferred.is_empty()
    }
}
