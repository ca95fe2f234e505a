//! The `serde` feature: every type it derives on goes through JSON and comes back equal, under
//! the field names the docs give.
#![cfg(feature = "serde")]
// The helper below unwraps outside a `#[test]` function.
#![allow(clippy::unwrap_used)]

use nalgebra::SVector;
use sac_plant::{
    ArmParams, ArmState, ChainSpec, Elbow, IkOptions, Inertia, Joint, JointTerms, Link, Origin,
    SerialChain,
};
use serde::Serialize;
use serde::de::DeserializeOwned;

fn round_trip<V: Serialize + DeserializeOwned + PartialEq + core::fmt::Debug>(value: &V) -> String {
    let json = serde_json::to_string(value).unwrap();
    let back: V = serde_json::from_str(&json).unwrap();
    assert_eq!(&back, value, "{json}");
    json
}

#[test]
fn arm_descriptions_round_trip() {
    let arm = ArmParams {
        inertia: Some([0.25, 0.5]),
        ..ArmParams::<f64>::paper()
    };
    let json = round_trip(&arm);
    assert!(json.contains(r#""inertia":[0.25,0.5]"#), "{json}");
    assert_eq!(round_trip(&Elbow::Negative), r#""negative""#);

    // A three-joint chain (N = 3: the arrays of joints go through serde's fixed-size arrays),
    // revolute and prismatic, off-axis inertia, payload and gravity.
    let link = |m: f64| Link::new(m, [0.1, 0.0, 0.02], Inertia::diagonal(0.01, 0.02, 0.025));
    let mut spec = ChainSpec::new(
        [
            Joint::revolute(Origin::default(), [0.0, 0.0, 1.0], link(1.0)),
            Joint::prismatic(
                Origin::translation([0.3, 0.0, 0.0]),
                [1.0, 0.0, 0.0],
                link(0.5),
            ),
            Joint::revolute(
                Origin::new([0.0, 0.1, 0.0], [0.1, 0.2, 0.3]),
                [0.0, 1.0, 0.0],
                link(0.2),
            ),
        ],
        [0.2, 0.0, 0.0],
    );
    spec.joints[2].link.inertia.ixy = 1e-3;
    spec.tip_payload = 0.05;
    spec.gravity = [0.0, 0.0, -9.81];
    let json = round_trip(&spec);
    assert!(json.contains(r#""kind":"prismatic""#), "{json}");
    assert!(json.contains(r#""tip_payload":0.05"#), "{json}");
    // What comes back builds the same chain.
    let back: ChainSpec<f64, 3> = serde_json::from_str(&json).unwrap();
    assert_eq!(SerialChain::new(back), SerialChain::new(spec));
    // The paper's arm as a chain, in f32.
    let paper = SerialChain::planar_two_link(&ArmParams::<f32>::paper()).unwrap();
    round_trip(paper.spec());
}

#[test]
fn joint_terms_options_and_state_round_trip() {
    // Finite stops: JSON has no infinity (serde_json writes ±∞ as null); TOML has.
    let terms = JointTerms::<f64, 3> {
        damping: [0.1, 0.2, 0.3],
        friction: [0.5, 0.0, 0.25],
        lower: [-1.0, -2.0, -3.0],
        upper: [1.0, 2.0, 3.0],
        stop_stiffness: [1e3; 3],
        ..JointTerms::none()
    };
    let json = round_trip(&terms);
    assert!(
        json.contains(r#""friction_velocity":[1.0,1.0,1.0]"#),
        "{json}"
    );

    let options = IkOptions {
        tolerance: 1e-9,
        seed_tolerance: 1e-8,
        max_iterations: 50,
    };
    assert_eq!(
        round_trip(&options),
        r#"{"tolerance":1e-9,"seed_tolerance":1e-8,"max_iterations":50}"#
    );

    let state = ArmState {
        q: SVector::<f32, 3>::new(0.5, -1.25, 2.0),
        q_dot: SVector::<f32, 3>::new(0.0, 0.125, -3.5),
    };
    let json = round_trip(&state);
    assert!(json.contains(r#""q":[0.5,-1.25,2.0]"#), "{json}");
}
