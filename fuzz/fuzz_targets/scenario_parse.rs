//! Arbitrary bytes into the scenario parser and validator: an error is fine, a panic is a bug.
//! The corpus starts from the shipped scenarios (`fuzz/seeds/scenario_parse/`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use sac_sim::scenario::LoadedScenario;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match LoadedScenario::parse("fuzz.toml", "fuzz", text) {
        Ok(s) => {
            let _ = s.is_paper();
            if let Err(e) = s.prepare() {
                // Every error renders as one paragraph.
                assert!(!e.to_string().contains('\n'), "{e}");
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});
