//! A scenario whose `terrain.dem` the core cannot read itself: planning it from Rust alone is
//! refused with who reads the DEM, and planned once its heights are attached (issue 16).

use antroute_core::scenario::Heights;
use antroute_core::{Scenario, World};

const DEM: &str = r#"
name = "dem"
start = [-11, -14]
target = [11, 15]
[map]
cells = [32, 32]
cell_km = 3.0
[[radar]]
center = [-4, 0]
radius = 3
[terrain]
dem = "hills.tif"
"#;

#[test]
fn a_world_needs_the_heights_of_its_dem() {
    let s = Scenario::from_toml_str(DEM, "dem.toml").unwrap();
    let e = World::try_new(s.clone()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "dem: terrain.dem: \"hills.tif\" is read by the Python package (antroute.load_scenario), \
         not by the core alone: load the scenario there, or attach its heights \
         (Scenario.with_terrain_heights in Python, set_terrain_heights in Rust)"
    );
    assert!(World::within(s.clone(), &|| false).is_err());
    let mut loaded = s;
    loaded
        .set_terrain_heights(Heights::new(32, 32, vec![250.0; 32 * 32]).unwrap())
        .unwrap();
    assert!(World::try_new(loaded).is_ok());
}
