//! The `serde` feature: the path options by their kebab-case names, and a step's record.
#![cfg(feature = "serde")]

use sac_adapt::{DsacGains, DsacParams};
use sac_closed_loop::{ClosedLoop, Corner, Direction, Sample, SquarePath};
use sac_plant::{ArmParams, Elbow, TwoLinkArm};

#[test]
fn path_options_read_and_write_in_kebab_case() {
    for (direction, json) in [(Direction::Ccw, r#""ccw""#), (Direction::Cw, r#""cw""#)] {
        assert_eq!(serde_json::to_string(&direction).unwrap(), json);
        assert_eq!(serde_json::from_str::<Direction>(json).unwrap(), direction);
    }
    assert_eq!(
        serde_json::to_string(&Corner::LowerRight).unwrap(),
        r#""lower-right""#
    );
    assert_eq!(
        serde_json::from_str::<Corner>(r#""upper-left""#).unwrap(),
        Corner::UpperLeft
    );
}

#[test]
fn a_closed_loop_sample_round_trips() {
    let arm = TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap();
    let dsac = DsacParams::paper().build(arm).unwrap();
    let path = SquarePath::paper();
    let mut sim = ClosedLoop::start(&dsac, &arm, &path, 1e-3, Elbow::Positive).unwrap();
    let mut sample = sim.step();
    for _ in 0..99 {
        sample = sim.step();
    }
    let json = serde_json::to_string(&sample).unwrap();
    assert!(json.starts_with(r#"{"n":99,"#), "{json}");
    let back: Sample<f64, DsacGains<f64>> = serde_json::from_str(&json).unwrap();
    assert_eq!(back, sample);
}
