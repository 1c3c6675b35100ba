//! A member's replan in a fleet's flight (`flight::ReplanHook`): the exact space-time search
//! (`fleet::search`) from the member's commit state, at the commit time, with the other members'
//! timed routes (flown part and current plan) as reservations; bounded by the member's exact
//! cost to go, kept across the replans it stays a bound for.

use crate::error::Result;
use crate::fleet::Member;
use crate::fleet::search::{self, Budget, MemberSearch, Rules, TimedPath, ToGo};
use crate::flight::{CommitState, Hooked, ReplanHook};

/// A member's cost to go, kept between its replans: found over the world of its first replan,
/// and a bound of every later one as long as the world only gains threats (a pop-up radar, a
/// no-fly zone: they take moves away, so the costs stay admissible and consistent); a radar
/// switched off makes routes cheaper, so it is dropped then and found again
/// (`FleetFlight::take_batch`). Swept once per member per such world, shared by its replans.
#[derive(Default)]
pub(super) struct Kept {
    /// None before the sweep, or where it could not be made (too large, out of time: the
    /// search then bounds by its space's own bound).
    pub(super) to_go: Option<ToGo>,
    /// Swept for the world as it is (not swept again until a radar is switched off).
    pub(super) swept: bool,
}

impl Kept {
    /// The costs no longer bound (a radar was switched off): swept again at the next replan.
    pub(super) fn drop_costs(&mut self) {
        self.to_go = None;
        self.swept = false;
    }
}

/// The replan of one member.
pub(super) struct MemberHook<'a> {
    /// The member, its world a spare one: the flight's world is swapped in for the search and
    /// back out after it, so that its kept set-ups (over terrain, the 3D lattice's tables) serve
    /// the search instead of being found again on a copy.
    pub(super) member: &'a mut Member,
    /// Its departure from its start, s from the fleet's start.
    pub(super) departure_s: f64,
    pub(super) reservations: &'a [TimedPath],
    pub(super) separation_km: f64,
    pub(super) max_labels: u64,
    pub(super) max_to_go_bytes: u64,
    pub(super) kept: &'a mut Kept,
}

impl ReplanHook for MemberHook<'_> {
    fn replan(&mut self, state: CommitState<'_>) -> Result<Hooked> {
        // the member's clock at the commit point: its departure plus the 3D length flown to it
        self.member.departure_s =
            self.departure_s + state.commit_3d_km / self.member.speed_kmh * 3600.0;
        std::mem::swap(state.world, &mut self.member.world);
        let found = self.search(&state);
        std::mem::swap(state.world, &mut self.member.world);
        Ok(match found? {
            MemberSearch::Found(p) => Hooked::Route(p.route.waypoints, p.route.altitudes_m),
            MemberSearch::NoPath => Hooked::NoRoute,
            MemberSearch::Stopped(search::Stop::TimeLimit) => Hooked::Stopped,
            // the label limit: no separated route found within it
            MemberSearch::Stopped(_) => Hooked::NoRoute,
        })
    }
}

impl MemberHook<'_> {
    fn search(&mut self, state: &CommitState<'_>) -> Result<MemberSearch> {
        let mut go_on = || true;
        let mut budget = Budget::new(Some(state.deadline), &mut go_on);
        let refuses = self.separation_km > 0.0 && !self.reservations.is_empty();
        let to_go = if refuses {
            if !self.kept.swept {
                self.kept.to_go =
                    search::to_go(self.member, state.graph, self.max_to_go_bytes, &mut budget)?;
                // out of time: not swept, and the search below stops at once
                self.kept.swept = budget.stopped().is_none();
            }
            match &self.kept.to_go {
                Some(t) => Some(t.restarted(self.member, state.graph)?),
                None => None,
            }
        } else {
            None
        };
        if budget.stopped().is_some() {
            return Ok(MemberSearch::Stopped(search::Stop::TimeLimit));
        }
        let rules = Rules {
            reservations: self.reservations,
            separation_km: self.separation_km,
            constraints: &[],
            avoid: &[],
            max_labels: self.max_labels,
            to_go: to_go.as_ref(),
        };
        search::search(self.member, state.graph, &rules, &mut budget)
    }
}

/// The hook of a member the change does not touch: its route is kept.
pub(super) struct Keep;

impl ReplanHook for Keep {
    fn replan(&mut self, _: CommitState<'_>) -> Result<Hooked> {
        Ok(Hooked::Keep)
    }
}
