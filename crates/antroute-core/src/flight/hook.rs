//! Planning a flight's replans from outside (a fleet's member, `fleet::flight`): the seam is a
//! hook the flight's replan calls with its commit state, in place of its own replanner. Without
//! a hook (every one-UAV flight) nothing here runs.
//!
//! The hook is handed the world as the UAV knows it after the update (its start the commit
//! cell and heading), the graph (over terrain, its set-up from the commit altitude), how far the
//! route is flown to the commit point (ground and 3D, km) and the deadline of the flight's time
//! limit. It gives a route from the commit state, or keeps the route the flight has (the change
//! does not touch it), or says it found none (then the flight's own replanner decides, and the
//! record says `unseparated`).

use crate::error::Result;
use crate::geom::Point;
use crate::planner::graph::Graph;
use crate::world::World;
use std::time::Instant;

/// The state a replan starts from, as a flight hands it to its hook.
pub struct CommitState<'a> {
    /// The world after the update, its start the commit cell and heading. The hook may take it
    /// for its search (`std::mem::swap` with one of its own) but must give it back unchanged.
    pub world: &'a mut World,
    /// The flight's graph (over terrain, its set-up from the commit altitude).
    pub graph: &'a Graph,
    /// The route flown to the commit point, km: along the ground, and in 3D (the length a
    /// fleet's clock reads; equal on the flat map).
    pub commit_km: f64,
    pub commit_3d_km: f64,
    /// When the flight's time limit ends.
    pub deadline: Instant,
}

/// What a hook's replan gives.
#[derive(Debug, Clone, PartialEq)]
pub enum Hooked {
    /// A route from the commit point (its points, cells, and over terrain their altitudes).
    Route(Vec<Point>, Option<Vec<f64>>),
    /// Keep the route the flight has: the change does not touch it (the record says `kept`).
    Keep,
    /// No route that keeps what the hook asks for (a fleet: the separation); the flight's own
    /// replanner plans, and the record says `unseparated`.
    NoRoute,
    /// The deadline passed before the hook's search ended: the flight flies on (`time_limit`).
    Stopped,
}

/// A replan from outside the flight.
pub trait ReplanHook {
    fn replan(&mut self, state: CommitState<'_>) -> Result<Hooked>;
}
