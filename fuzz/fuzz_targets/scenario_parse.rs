//! Arbitrary bytes into the scenario parser, the validator and the run: an error is fine, a
//! panic is a bug, and so is a metric that is not finite in a run that did not diverge. An
//! accepted scenario is simulated for at most 2 000 steps of every controller it configures.
//! The corpus starts from the shipped scenarios (`fuzz/seeds/scenario_parse/`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use sac_sim::run::{ControllerName, run_all};
use sac_sim::scenario::LoadedScenario;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match LoadedScenario::parse("fuzz.toml", "fuzz", text) {
        Ok(s) => {
            let _ = s.is_paper();
            match s.prepare() {
                // Every error renders as one paragraph.
                Err(e) => assert!(!e.to_string().contains('\n'), "{e}"),
                Ok(mut p) => {
                    p.steps = p.steps.min(2_000);
                    let runs = run_all(&p, &ControllerName::ALL).unwrap_or_default();
                    for r in runs {
                        let m = &r.metrics;
                        if m.diverged_at_s.is_none() {
                            assert!(
                                m.rms_error_m.is_finite() && m.max_error_m.is_finite(),
                                "{}: {m:?}",
                                r.controller
                            );
                        }
                    }
                }
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});
