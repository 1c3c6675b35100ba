//! antroute-core: threat-avoiding ("penetration") route planning for a UAV across a defended area,
//! after the improved ant colony algorithm of the paper in `shared/paper`, and beyond it.
//!
//! The engine is pure Rust with no Python in it: scenario parsing and validation ([`scenario`]),
//! the radar threat field ([`threat`]), the turn-limited lattice ([`motion`]), the state space seam
//! and the exact search over any state space ([`space`]), the terrain and radar line of sight
//! ([`terrain`]), route metrics and the independent feasibility checker ([`path`]), the planners
//! ([`planner`]) and the iteration loop that observers watch ([`executor`]).
//!
//! ```
//! use antroute_core::{executor::NoObserver, planner, presets, world::World};
//! let world = World::new(presets::preset("paper-four-threats").unwrap());
//! let params = serde_json::json!({"ants": 20, "iterations": 30});
//! let result = planner::plan(&world, "aco", &params, 7, &mut NoObserver).unwrap();
//! assert!(result.feasible);
//! ```

pub mod clearance;
pub mod continuous;
pub mod distance_field;
pub mod error;
pub mod executor;
pub mod fleet;
pub mod flight;
pub mod generate;
pub mod geom;
pub mod motion;
pub mod path;
pub mod planner;
pub mod presets;
pub mod ring;
pub mod scenario;
pub mod search;
pub mod space;
pub mod space3d;
pub mod terrain;
pub mod threat;
pub mod world;

pub use error::{Error, Result};
pub use scenario::Scenario;
pub use world::World;
