//! The built-in scenarios: the paper's experiments with exactly its start, target, threat centres
//! and radii (Tables 2 to 6 and the threat-free case of section 4.1), and the terrain scenarios of
//! its section 4.8.1 (flat ground is its first deficiency): two of eq. 9 peaks and one on a real
//! DEM; and the paper's scenarios scaled to aircraft that JSBSim models (`antroute fly --dynamics`).

use crate::error::{Error, Result};
use crate::scenario::Scenario;
use std::path::Path;

/// (name, TOML text) of every preset.
pub const PRESETS: &[(&str, &str)] = &[
    (
        "paper-threat-free",
        include_str!("../presets/paper-threat-free.toml"),
    ),
    (
        "paper-two-transverse",
        include_str!("../presets/paper-two-transverse.toml"),
    ),
    (
        "paper-two-longitudinal",
        include_str!("../presets/paper-two-longitudinal.toml"),
    ),
    (
        "paper-two-adjusted",
        include_str!("../presets/paper-two-adjusted.toml"),
    ),
    (
        "paper-three-threats",
        include_str!("../presets/paper-three-threats.toml"),
    ),
    (
        "paper-four-threats",
        include_str!("../presets/paper-four-threats.toml"),
    ),
];

/// (name, TOML text) of every terrain preset. `terrain-jacksboro` reads its DEM
/// (`sample:jacksboro_fault_dem.npz`, matplotlib's sample data) through the Python package.
pub const TERRAIN_PRESETS: &[(&str, &str)] = &[
    (
        "terrain-valley-radar",
        include_str!("../presets/terrain-valley-radar.toml"),
    ),
    (
        "terrain-ridge",
        include_str!("../presets/terrain-ridge.toml"),
    ),
    (
        "terrain-jacksboro",
        include_str!("../presets/terrain-jacksboro.toml"),
    ),
];

/// (name, TOML text) of every aircraft preset: the paper's scenarios scaled to an aircraft that
/// JSBSim models (its speed, a level bank's load factor, cells its turns fit), flown with
/// `antroute fly --dynamics jsbsim:AIRCRAFT`.
pub const AIRCRAFT_PRESETS: &[(&str, &str)] = &[
    (
        "c172x-four-threats",
        include_str!("../presets/c172x-four-threats.toml"),
    ),
    ("c172x-slalom", include_str!("../presets/c172x-slalom.toml")),
    (
        "f16-four-threats",
        include_str!("../presets/f16-four-threats.toml"),
    ),
];

/// The fleets (`[[member]]`, see `fleet`): several UAVs through the defence of a preset above.
pub const FLEET_PRESETS: &[(&str, &str)] = &[
    (
        "fleet-four-threats",
        include_str!("../presets/fleet-four-threats.toml"),
    ),
    (
        "fleet-terrain-ridge",
        include_str!("../presets/fleet-terrain-ridge.toml"),
    ),
];

/// Names of the fleet presets.
pub fn fleet_names() -> Vec<&'static str> {
    FLEET_PRESETS.iter().map(|(n, _)| *n).collect()
}

/// Names of the paper's (flat) presets, in the paper's order.
pub fn names() -> Vec<&'static str> {
    PRESETS.iter().map(|(n, _)| *n).collect()
}

/// Names of the terrain presets.
pub fn terrain_names() -> Vec<&'static str> {
    TERRAIN_PRESETS.iter().map(|(n, _)| *n).collect()
}

/// Names of the aircraft presets.
pub fn aircraft_names() -> Vec<&'static str> {
    AIRCRAFT_PRESETS.iter().map(|(n, _)| *n).collect()
}

/// Names of every preset: the paper's, the terrain ones, the aircraft ones, then the fleets.
pub fn all_names() -> Vec<&'static str> {
    PRESETS
        .iter()
        .chain(TERRAIN_PRESETS)
        .chain(AIRCRAFT_PRESETS)
        .chain(FLEET_PRESETS)
        .map(|(n, _)| *n)
        .collect()
}

/// The TOML text of a preset.
pub fn toml_text(name: &str) -> Option<&'static str> {
    PRESETS
        .iter()
        .chain(TERRAIN_PRESETS)
        .chain(AIRCRAFT_PRESETS)
        .chain(FLEET_PRESETS)
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
}

/// A preset by name.
pub fn preset(name: &str) -> Result<Scenario> {
    let text = toml_text(name).ok_or_else(|| {
        let nearest = all_names()
            .into_iter()
            .map(|n| (strsim::normalized_damerau_levenshtein(name, n), n))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .filter(|(similarity, _)| *similarity >= 0.5)
            .map(|(_, n)| format!("did you mean `{n}`? "))
            .unwrap_or_default();
        Error::scenario(
            name,
            "",
            format!(
                "no such scenario file or preset; {nearest}the presets are: {}",
                all_names().join(", ")
            ),
        )
    })?;
    Scenario::from_toml_str(text, name)
}

/// A scenario from a file path or, when no such file exists, a preset name.
pub fn load(path_or_preset: &str) -> Result<Scenario> {
    let path = Path::new(path_or_preset);
    if path.exists() {
        Scenario::from_file(path)
    } else {
        preset(path_or_preset)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_is_valid_and_keeps_the_paper_values() {
        for name in names() {
            let s = preset(name).unwrap();
            assert_eq!(s.name, name);
            assert_eq!(s.map.cells, [32, 32]);
            assert_eq!(s.map.cell_km, 3.0);
        }
        let s = preset("paper-four-threats").unwrap();
        assert_eq!((s.start, s.target), ([-11, -14], [11, 15]));
        let centres: Vec<[f64; 2]> = s.radars.iter().map(|r| r.center).collect();
        assert_eq!(
            centres,
            vec![[-4.0, 0.0], [7.0, 6.0], [-3.0, -10.0], [-12.0, -8.0]]
        );
        assert!(s.radars.iter().all(|r| r.radius == 3.0));
    }

    #[test]
    fn every_terrain_preset_is_valid_and_has_terrain() {
        for name in terrain_names() {
            let s = preset(name).unwrap();
            assert_eq!(s.name, name);
            let terrain = s.terrain.as_ref().expect("a terrain preset has [terrain]");
            assert!(terrain.dem.is_some() || !terrain.peaks.is_empty(), "{name}");
            assert!(s.radars.iter().all(|r| r.height_m.is_some()), "{name}");
        }
        assert_eq!(
            all_names().len(),
            names().len() + terrain_names().len() + aircraft_names().len() + fleet_names().len()
        );
    }

    #[test]
    fn every_fleet_preset_is_a_valid_fleet_of_members_each_with_a_route() {
        for name in fleet_names() {
            let s = preset(name).unwrap();
            assert_eq!(s.name, name);
            assert!(s.members.len() >= 3, "{name}");
            for (member, own, _) in s.member_scenarios() {
                let world = crate::world::World::new(own);
                let graph = crate::planner::graph::Graph::of(world.scenario()).unwrap();
                let found = crate::planner::graph::optimum(&world, &graph, || true).unwrap();
                assert!(found.route().is_some(), "{name}: {member}");
            }
        }
    }

    #[test]
    fn every_aircraft_preset_keeps_the_paper_cells_scaled() {
        let paper = preset("paper-four-threats").unwrap();
        for name in aircraft_names() {
            let s = preset(name).unwrap();
            assert_eq!(s.name, name);
            assert!(s.terrain.is_none(), "{name}");
            // a turn of R_min fits within a few cells, as the paper's 6.8 km on 3 km cells
            let ratio = s.uav.r_min_km() / s.map.cell_km;
            assert!(
                (0.2..=3.0).contains(&ratio),
                "{name}: R_min / cell = {ratio}"
            );
        }
        for name in ["c172x-four-threats", "f16-four-threats"] {
            let s = preset(name).unwrap();
            assert_eq!((s.start, s.target), (paper.start, paper.target), "{name}");
            let centres: Vec<[f64; 2]> = s.radars.iter().map(|r| r.center).collect();
            let paper_centres: Vec<[f64; 2]> = paper.radars.iter().map(|r| r.center).collect();
            assert_eq!(centres, paper_centres, "{name}");
        }
    }

    #[test]
    fn unknown_name_lists_the_presets() {
        let e = load("no-such").unwrap_err().to_string();
        assert!(
            e.starts_with(
                "no-such: no such scenario file or preset; the presets are: paper-threat-free"
            ),
            "{e}"
        );
        let e = load("paper-four-threat").unwrap_err().to_string();
        assert!(
            e.starts_with(
                "paper-four-threat: no such scenario file or preset; did you mean `paper-four-threats`? the presets are: paper-threat-free"
            ),
            "{e}"
        );
    }
}
