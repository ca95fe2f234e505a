//! Arbitrary bytes as a robot file: the URDF reader (its bounded scan, `urdf-rs`, the chain's
//! merge and validation) and the scenario's prepare step for that robot (task axes, the reach
//! of the whole path, the controllers). An error is fine, a panic, a crash or a runaway
//! allocation is a bug; every error is one line and names no more than a few hundred bytes of
//! the input. The corpus starts from the shipped robots (`fuzz/seeds/urdf_parse/`).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use sac_sim::robot::urdf::{UrdfOptions, UrdfRobot};
use sac_sim::scenario::{LoadedScenario, Source};

/// A scenario around the fuzzed robot: its tip is whatever the URDF's last link is called
/// `tool`, `link6` or `panda_link8` as in the seeds; one scenario per seed shape.
const SCENARIOS: [(&str, &str); 3] = [
    ("tool", "task_axes = [\"x\", \"y\"]\n[trajectory]\nshape = \"square\"\nside = 6.0\ncenter = [4.0, 1.0]\nperiod = 60.0\ndirection = \"ccw\"\nstart_corner = \"lower-right\"\n"),
    ("link6", "task_axes = [\"x\", \"y\", \"z\"]\ngravity = [0.0, 0.0, -9.81]\n[trajectory]\nshape = \"circle\"\nradius = 0.1\ncenter = [0.45, 0.15, 0.25]\nperiod = 10.0\ndirection = \"ccw\"\n"),
    ("panda_link8", "task_axes = [\"x\", \"y\", \"z\"]\n[trajectory]\nshape = \"square\"\nside = 0.2\ncenter = [0.4, 0.0, 0.5]\nperiod = 10.0\ndirection = \"cw\"\nstart_corner = \"upper-left\"\n"),
];

fn check(e: &dyn std::fmt::Display) {
    let text = e.to_string();
    assert!(!text.contains('\n'), "{text}");
    assert!(text.len() < 2_000, "a message of {} bytes", text.len());
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for (tip, rest) in SCENARIOS {
        match UrdfRobot::parse(text, &UrdfOptions::new(tip)) {
            Err(e) => check(&e),
            Ok(robot) => assert!(robot.dof() >= 1 && robot.dof() <= 7),
        }
        let toml = format!(
            "[sim]\ndt = 0.01\nduration = 0.1\n[plant]\nurdf = \"fuzz.urdf\"\ntip_link = \"{tip}\"\n{rest}[reference_model]\nomega_n = 10.0\nzeta = 0.9\n[dmsac]\ngamma_pe = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\ngamma_ie = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\nsigma_e = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1]\n"
        );
        let Ok(scenario) = LoadedScenario::parse("fuzz.toml", "fuzz", &toml) else {
            continue;
        };
        let read = |_: &Path| {
            Ok(Source {
                file: "fuzz.urdf".into(),
                text: text.into(),
            })
        };
        if let Err(e) = scenario.prepare_any_with(&read) {
            check(&e);
        }
    }
});
