//! Taking in the events learned of at one moment: one commit point, one world update and one
//! replan for them all (300 pop-ups at `at_km = 0` are one replan, not 300), and a record for
//! each; and whether the old route crosses what an event adds.

use super::hook::{CommitState, Hooked, ReplanHook};
use super::record::{self, EventRecord, EventStatus};
use super::replan::Planned;
use super::{Flight, check, terrain, xy};
use crate::error::{Error, Result};
use crate::geom::{self, Point};
use crate::scenario::{Change, Event};
use std::time::Instant;

impl Flight {
    /// Takes in the events `batch` (indices into `events`, in increasing order), all learned of
    /// at distance `s`.
    pub(super) fn take(
        &mut self,
        batch: &[usize],
        s: f64,
        hook: Option<&mut dyn ReplanHook>,
    ) -> Result<()> {
        let started = Instant::now();
        // when the flight's engine time reaches its limit
        let deadline = self.budget.deadline(started);
        let out = self.take_all(batch, s, deadline, hook);
        self.updates += 1;
        self.budget.charge(started);
        out
    }

    /// Takes in `events` now (at the distance flown), all at once, the replan planned by `hook`
    /// (a fleet's member, `fleet::flight`): a record each, its `at_km` the distance flown.
    pub fn take_now(&mut self, events: Vec<Event>, hook: &mut dyn ReplanHook) -> Result<()> {
        let first = self.events.len();
        self.events.extend(events);
        let batch: Vec<usize> = (first..self.events.len()).collect();
        let s = self.flown_km;
        let before = self.records.len();
        self.take(&batch, s, Some(hook))?;
        for r in &mut self.records[before..] {
            r.at_km = s;
        }
        Ok(())
    }

    fn take_all(
        &mut self,
        batch: &[usize],
        s: f64,
        deadline: Instant,
        hook: Option<&mut dyn ReplanHook>,
    ) -> Result<()> {
        let (position, heading) = self.state_at(s);
        let last = self.track.last();
        let reaction_km = self.base.uav.speed_kmh * self.options.reaction_s / 3600.0;
        let c = (self.track.beyond(s + reaction_km) + 1).min(last);
        let commit = self.track.points[c];
        let commit_heading = self.track.heading_into(c);
        let commit_alt = self.track.alts.as_ref().map(|z| z[c]);
        let (route_before, before_alts) = self.track.onward(c);
        let before_km = self.remaining_km(c);
        let events: Vec<Event> = batch.iter().map(|&e| self.events[e].clone()).collect();
        let mut records: Vec<EventRecord> = batch
            .iter()
            .zip(&events)
            .map(|(&e, event)| EventRecord {
                index: e,
                kind: record::kind_of(event),
                at_km: self.event_km(event),
                known_at_km: Some(s),
                status: EventStatus::Replanned,
                position: Some(xy(position)),
                heading_deg: Some(heading),
                altitude_m: self.track.altitude_at(s),
                replan_ms: None,
                late: false,
                commit_at_km: Some(self.track.cum(c)),
                commit_point: Some(xy(commit)),
                commit_heading_deg: Some(commit_heading),
                commit_altitude_m: commit_alt,
                route_before: route_before.clone(),
                route_before_altitudes_m: before_alts.clone(),
                route_after: Vec::new(),
                route_after_altitudes_m: Vec::new(),
                before_km: Some(before_km),
                after_km: None,
                iterations: None,
                optimal_km: None,
                gap_to_optimal: None,
                convergence: Vec::new(),
                unseparated: false,
                update: Some(self.updates),
                event: event.clone(),
            })
            .collect();
        // what the UAV knows from now on, and whether the old route flown from here to the
        // commit point crosses each change
        let mut areas = Vec::with_capacity(events.len());
        let mut crossed = Vec::with_capacity(events.len());
        // for a pop-up radar, its place in `radars`
        let mut known = Vec::with_capacity(events.len());
        for event in &events {
            areas.push(self.learn(event, s));
            crossed.push(self.crosses(event, s, c));
            known.push(self.radars.len().saturating_sub(1));
        }
        let started = Instant::now();
        if c == last {
            for ((record, event), crossed) in records.iter_mut().zip(&events).zip(&crossed) {
                record.status = if *crossed || self.remaining_crosses(event, s) {
                    EventStatus::Unavoidable
                } else {
                    EventStatus::AtTarget
                };
                record.route_after = record.route_before.clone();
                record.route_after_altitudes_m = record.route_before_altitudes_m.clone();
                record.after_km = record.before_km;
            }
            self.records.extend(records);
            return Ok(());
        }
        // one world update for them all
        for (event, &k) in events.iter().zip(&known) {
            match event.change() {
                Change::Radar(r) => self.deferred.push(super::Deferred::Radar(r.clone(), k)),
                Change::NoFly(z) => self.deferred.push(super::Deferred::Zone(z.clone())),
                Change::RemoveRadar(_) => self.remove_from_world(event),
            }
        }
        let cell = [commit.x.round() as i64, commit.y.round() as i64];
        // the start first: the changes may cover the start before
        let updated = self.world.set_start(cell, commit_heading).is_ok()
            && self.apply_deferred()
            && self.keep_risk_budget(c).is_ok();
        if let Some(setup) = self.graph.setup_mut() {
            // the set-up of the world's radars now, from the commit altitude (what the world's
            // kept 3D set-ups are keyed by leaves the start out: `Setup3d::key`)
            setup.antenna_m = crate::space3d::Setup3d::antenna_heights(self.world.scenario());
            setup.params.start_alt_m = commit_alt;
        }
        // past the flight's time limit (or stopped there with nothing found): no replan, the
        // UAV flies on along the route it has
        let left = deadline
            .saturating_duration_since(Instant::now())
            .as_secs_f64();
        let mut timed_out = self.budget.spent_out() || left <= 0.0;
        // a hook plans the replan (a fleet's member), or keeps the route; where it finds no
        // route, the flight's own replanner does (`unseparated`)
        let (mut kept, mut unseparated) = (false, false);
        let mut planned = if updated && !timed_out {
            let hooked = match hook {
                Some(hook) => {
                    let commit_3d_km = crate::geom::flown_3d(&self.track.positions_km()[..=c])
                        .last()
                        .copied()
                        .unwrap_or(0.0);
                    Some(hook.replan(CommitState {
                        world: &mut self.world,
                        graph: &self.graph,
                        commit_km: self.track.cum(c),
                        commit_3d_km,
                        deadline,
                    })?)
                }
                None => None,
            };
            match hooked {
                Some(Hooked::Route(route, altitudes)) => Some(Planned {
                    route: Some(route),
                    altitudes,
                    iterations: None,
                    convergence: Vec::new(),
                    stopped: false,
                }),
                Some(Hooked::Keep) => {
                    kept = true;
                    None
                }
                Some(Hooked::Stopped) => Some(Planned {
                    route: None,
                    altitudes: None,
                    iterations: None,
                    convergence: Vec::new(),
                    stopped: true,
                }),
                Some(Hooked::NoRoute) | None => {
                    unseparated = hooked.is_some();
                    self.engine.changed(&self.world, &areas);
                    // after a hook's search, what is left of the time limit then
                    let left = if unseparated {
                        deadline
                            .saturating_duration_since(Instant::now())
                            .as_secs_f64()
                    } else {
                        left
                    };
                    Some(self.engine.plan(
                        &self.world,
                        &self.graph,
                        self.options.seed,
                        false,
                        left,
                    )?)
                }
            }
        } else {
            None
        };
        if let Some(p) = &planned
            && p.stopped
            && p.route.is_none()
        {
            timed_out = true;
        }
        let iterations = planned.as_ref().and_then(|p| p.iterations);
        let convergence = planned
            .as_mut()
            .map(|p| std::mem::take(&mut p.convergence))
            .unwrap_or_default();
        let feasible = planned.and_then(|p| p.route.map(|r| (r, p.altitudes)));
        let replanned = feasible.is_some();
        let (continuation, exposed) = match feasible {
            Some((route, alts)) => (Some((route, alts)), false),
            None if timed_out || kept => (None, false),
            None => match self.least_exposure(c, deadline)? {
                Some((route, alts, exposed)) => (Some((route, alts)), exposed),
                None if Instant::now() >= deadline => {
                    timed_out = true;
                    (None, false)
                }
                None => (None, true),
            },
        };
        // from the events to the committed route, the search of least exposure included
        let replan_ms = started.elapsed().as_secs_f64() * 1e3;
        if replanned && let (Some((route, alts)), Some(setup)) = (&continuation, self.graph.setup())
        {
            // every route called feasible is the independent checkers' to judge
            let z = alts.as_deref().unwrap_or_default();
            terrain::verified(&self.world, setup, self.engine.replanner.name(), route, z)?;
        }
        if let Some((next, alts)) = continuation {
            if next.first() != Some(&commit)
                || alts.as_ref().and_then(|z| z.first()) != commit_alt.as_ref()
            {
                return Err(Error::Internal(format!(
                    "a replan started at {:?} (altitude {:?}), not at the commit point {commit:?} \
                     ({commit_alt:?})",
                    next.first(),
                    alts.as_ref().and_then(|z| z.first()),
                )));
            }
            self.track.switch(c, next, alts);
        }
        let (route_after, after_alts) = self.track.onward(c);
        let after_km = self.remaining_km(c);
        let optimal_km = if self.options.certify && updated && !timed_out {
            self.optimum_km()?
        } else {
            None
        };
        for (record, crossed) in records.iter_mut().zip(crossed) {
            record.replan_ms = Some(replan_ms);
            record.late = replan_ms > self.options.reaction_s * 1e3;
            record.iterations = iterations;
            record.convergence = convergence.clone();
            record.unseparated = unseparated;
            if timed_out {
                record.status = EventStatus::TimeLimit;
            } else if crossed || exposed {
                record.status = EventStatus::Unavoidable;
            } else if kept {
                record.status = EventStatus::Kept;
            }
            record.route_after = route_after.clone();
            record.route_after_altitudes_m = after_alts.clone();
            record.after_km = Some(after_km);
            record.optimal_km = optimal_km;
            record.gap_to_optimal = optimal_km.map(|o| after_km / o - 1.0);
        }
        self.records.extend(records);
        Ok(())
    }

    /// True if the old route from distance `s` to its point `c` enters what `event` adds: over
    /// terrain, a pop-up radar's area where it sees the route (the 3D checker's sight).
    pub(super) fn crosses(&self, event: &Event, s: f64, c: usize) -> bool {
        let (points, alts, _) = self.track.part(s, self.track.cum(c));
        let legs = || points.windows(2).map(|w| (w[0], w[1]));
        match event.change() {
            // in risk mode a radar's area is no constraint: what a pop-up adds is risk, which
            // the replan's budget counts (`risk_budget`)
            Change::Radar(_) if self.base.threat.risk() => false,
            Change::Radar(r) => match self.graph.setup() {
                Some(setup) => check::seen_by(&self.base, setup, r, &points, &alts) > 0,
                None => {
                    let center = Point::new(r.center[0], r.center[1]);
                    let radius = self.base.radar_area_radius(r);
                    legs().any(|(a, b)| geom::segment_enters_circle(a, b, center, radius))
                }
            },
            Change::NoFly(z) => {
                let pts = z.points();
                let m = self.base.zone_margin_cells(z);
                legs().any(|(a, b)| {
                    geom::segment_touches_polygon(a, b, &pts)
                        || (m > 0.0 && geom::segment_polygon_dist(a, b, &pts) < m)
                })
            }
            Change::RemoveRadar(_) => false,
        }
    }

    /// True if the old route from distance `s` to the target enters what `event` adds.
    fn remaining_crosses(&self, event: &Event, s: f64) -> bool {
        self.crosses(event, s, self.track.last())
    }
}
