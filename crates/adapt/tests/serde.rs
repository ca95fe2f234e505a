//! The `serde` feature: the parameters, the step's record and the state go through JSON and come
//! back equal; a controller rebuilt from parameters read back steps bit for bit as the original.
#![cfg(feature = "serde")]
// The helper below unwraps outside a `#[test]` function.
#![allow(clippy::unwrap_used)]

use nalgebra::Vector2;
use sac_adapt::{
    Controller, DmsacParams, DsacGains, DsacParams, DsacState, Evaluation, Fault, FuzzyParams,
    Limits, StepOutput, TrackingParams, channels,
};
use sac_plant::{ArmParams, TwoLinkArm};
use serde::Serialize;
use serde::de::DeserializeOwned;

fn round_trip<V: Serialize + DeserializeOwned + PartialEq + core::fmt::Debug>(value: &V) -> String {
    let json = serde_json::to_string(value).unwrap();
    let back: V = serde_json::from_str(&json).unwrap();
    assert_eq!(&back, value, "{json}");
    json
}

#[test]
fn parameters_round_trip_under_their_field_names() {
    // Finite limits: JSON has no infinity (serde_json writes ±∞ as null); TOML has.
    let tracking = TrackingParams::<f64, 3> {
        limits: Limits {
            torque: [10.0, 20.0, 30.0],
            gain: 1e4,
        },
        gravity_feedforward: true,
        nullspace_damping: 2.0,
        ..TrackingParams::paper()
    };
    let json = round_trip(&tracking);
    assert!(
        json.contains(r#""limits":{"torque":[10.0,20.0,30.0],"gain":10000.0}"#),
        "{json}"
    );

    // N = 3 joints, P = 2 task axes: the arrays of both lengths.
    let dsac = DsacParams::<f64, 3, 2> {
        tracking,
        sigma_e: [[0.01, 0.02], [0.03, 0.04]],
        ..DsacParams::paper()
    };
    let json = round_trip(&dsac);
    assert!(
        json.contains(r#""sigma_e":[[0.01,0.02],[0.03,0.04]]"#),
        "{json}"
    );
    let dmsac = DmsacParams::<f32, 2, 2> {
        tracking: TrackingParams {
            limits: Limits {
                torque: [5.0, 6.0],
                gain: 7.0,
            },
            ..TrackingParams::paper()
        },
        ..DmsacParams::paper()
    };
    let json = round_trip(&dmsac);
    assert!(
        json.contains(r#""gamma_pe":[[120.0,120.0],[15.0,15.0]]"#),
        "{json}"
    );
    // `Limits::none()` is +∞, which JSON cannot hold: serde_json writes null, which no float
    // reads back (a format with infinities, such as TOML, keeps it).
    let none = serde_json::to_string(&Limits::<f64>::none()).unwrap();
    assert_eq!(none, r#"{"torque":[null,null],"gain":null}"#);
    assert!(serde_json::from_str::<Limits<f64>>(&none).is_err());
    let fuzzy = FuzzyParams::<f32> {
        evaluation: Evaluation::Exact,
        tracking: TrackingParams {
            limits: Limits {
                torque: [50.0, 50.0],
                gain: 1e6,
            },
            ..TrackingParams::paper()
        },
        ..FuzzyParams::paper()
    };
    let json = round_trip(&fuzzy);
    assert!(json.contains(r#""evaluation":"exact""#), "{json}");
}

#[test]
fn a_controller_rebuilt_from_its_parameters_read_back_steps_the_same() {
    let arm = TwoLinkArm::new(ArmParams::<f32>::paper()).unwrap();
    let params = DsacParams::<f32> {
        tracking: TrackingParams {
            limits: Limits {
                torque: [40.0, 40.0],
                gain: 5e3,
            },
            ..TrackingParams::paper()
        },
        ..DsacParams::paper()
    };
    let read: DsacParams<f32> =
        serde_json::from_str(&serde_json::to_string(&params).unwrap()).unwrap();
    let (a, b) = (params.build(arm).unwrap(), read.build(arm).unwrap());
    let q = Vector2::new(-1.5, 0.28);
    let (mut sa, mut sb) = (a.initial_state(&q), b.initial_state(&q));
    let u_m = channels([6.3, -6.3], [0.0, 0.84]);
    let mut last = None;
    for n in 0..200 {
        let q_dot = Vector2::new(0.001 * n as f32, -0.002);
        let (oa, ob) = (
            a.step(&mut sa, &q, &q_dot, &u_m),
            b.step(&mut sb, &q, &q_dot, &u_m),
        );
        assert_eq!(oa, ob);
        last = Some(oa);
    }
    assert_eq!(sa, sb);
    // The step's record and the state snapshot round-trip too.
    let out: StepOutput<f32, DsacGains<f32>> = last.unwrap();
    let json = round_trip(&out);
    assert!(json.contains(r#""fault":null"#), "{json}");
    let json = round_trip(&sa);
    let restored: DsacState<f32> = serde_json::from_str(&json).unwrap();
    assert_eq!(restored, sa);
}

#[test]
fn faults_read_and_write_in_kebab_case() {
    assert_eq!(round_trip(&Fault::NonFiniteInput), r#""non-finite-input""#);
    assert_eq!(
        round_trip(&Fault::NonFiniteResult),
        r#""non-finite-result""#
    );
}
