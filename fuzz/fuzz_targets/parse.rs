//! Any bytes as a scenario file: parsing and validation must return a scenario or an error,
//! never panic; an accepted scenario must survive a TOML round trip.
#![no_main]

use antroute_core::Scenario;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(s) = Scenario::from_toml_str(&text, "fuzz.toml") {
        let again = Scenario::from_toml_str(&s.to_toml(), "again.toml").expect("round trip parses");
        assert_eq!(s, again);
    }
});
