//! A fleet: several UAVs through one defence, separated in flight and arriving together
//! (docs/design-multi-uav.md). Every member is a one-UAV scenario of its own (`Member`), planned
//! over its own world's graph (`planner::graph`); what the fleet adds is time along a route
//! (`timing`), the space-time search that keeps a member clear of the others' timed routes
//! (`search`), the fleet planners over it (`planners`: prioritised planning and conflict-based
//! search), and the fleet checker (`check`), which reads only the members' routes and times and
//! shares no code with the planners.

pub mod check;
pub mod flight;
pub mod generate;
pub mod loiter;
pub mod plan;
pub mod planners;
pub mod result;
pub mod run;
pub mod search;
pub mod timing;

use crate::world::World;

/// One member as the planners see it: its name, the world of its own scenario (the fleet's,
/// with its start, target and `[uav]` keys), when it leaves, and the speed it is timed at
/// (its `uav.speed_kmh`, or less where the fleet slowed it to meet the arrival window).
pub struct Member {
    pub name: String,
    pub world: World,
    pub departure_s: f64,
    pub speed_kmh: f64,
}
