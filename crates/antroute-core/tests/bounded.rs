//! The world's set-up is bounded before it starts (issue 14): refused when its move tests are
//! estimated over the limit, given up when asked, and otherwise the world `new` makes.

use antroute_core::{Error, Scenario, World};

fn radars_in_a_band(count: usize, radius: f64) -> Scenario {
    let mut text = String::from(
        "name = \"band\"\nstart = [0, 0]\ntarget = [4095, 0]\n[map]\ncells = [4096, 4096]\ncell_km = 3.0\norigin = [0, 0]\n",
    );
    for k in 0..count {
        let x = (k * 37 % 4096) as f64;
        let y = 2000.0 + (k * 53 % 600) as f64;
        text += &format!("[[radar]]\ncenter = [{x}, {y}]\nradius = {radius}\n");
    }
    Scenario::from_toml_str(&text, "band.toml").unwrap()
}

#[test]
fn a_set_up_over_the_limit_is_refused_before_anything_is_marked() {
    let Err(Error::Limit { location, message }) =
        World::within(radars_in_a_band(3000, 600.0), &|| false)
    else {
        panic!("refused");
    };
    assert_eq!(
        (location.source.as_str(), location.field.as_str()),
        ("band", "radar")
    );
    assert!(
        message.starts_with(
            "the set-up (the move tests near 3000 radars and 0 no-fly zones on this 4096 x 4096 \
             map) would make about 5.5e9 tests (limit 4e9, about 10 s)"
        ),
        "{message}"
    );
}

#[test]
fn a_set_up_given_up_makes_no_world_and_one_within_the_limits_is_the_same_world() {
    let small = antroute_core::generate::generate(48, (6, 10), 3).unwrap();
    assert!(World::within(small.clone(), &|| true).unwrap().is_none());
    let bounded = World::within(small.clone(), &|| false).unwrap().unwrap();
    let plain = World::new(small);
    assert_eq!(bounded.lattice().free, plain.lattice().free);
    assert_eq!(bounded.lattice().radar_free, plain.lattice().radar_free);
}
