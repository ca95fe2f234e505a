//! `Controller::step_measured` is `Controller::step` plus the plant output y = [Γ(q); J(q) q̇]
//! (eq. 8) the step measured: the same output and the same next state as `step`, for the three
//! laws and the three copies of the step (no options, the extras, the limits), and a y that is
//! the arm's own `Kinematics::output` bit for bit, also at an ignored step.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use nalgebra::Vector2;
use sac_adapt::{
    Channels, Controller, DmsacParams, DsacParams, Fault, FuzzyParams, Kinematics, Limits,
    TrackingParams, channels,
};
use sac_plant::{ArmParams, TwoLinkArm};

fn arm() -> TwoLinkArm<f64> {
    TwoLinkArm::new(ArmParams::paper()).unwrap()
}

/// The tracking frames of the three copies of the step: the paper's, with gravity
/// feed-forward, and with torque and gain limits.
fn frames() -> [TrackingParams<f64>; 3] {
    [
        TrackingParams::paper(),
        TrackingParams {
            gravity_feedforward: true,
            ..TrackingParams::paper()
        },
        TrackingParams {
            limits: Limits {
                torque: [50.0, 20.0],
                gain: 1e3,
            },
            ..TrackingParams::paper()
        },
    ]
}

/// Measured states along a made-up motion, then one with a NaN angle (an ignored step).
fn inputs() -> Vec<(Vector2<f64>, Vector2<f64>, Channels<f64>)> {
    let mut v: Vec<_> = (0..200)
        .map(|n| {
            let t = f64::from(n) * 1e-3;
            let q = Vector2::new(-1.5 + 0.3 * (3.0 * t).sin(), 0.28 + 0.2 * t);
            let q_dot = Vector2::new(0.9 * (3.0 * t).cos(), 0.2);
            let u_m = channels([6.3, -6.3 + 0.84 * t], [0.0, 0.84]);
            (q, q_dot, u_m)
        })
        .collect();
    let (_, q_dot, u_m) = v[0];
    v.push((Vector2::new(f64::NAN, 0.3), q_dot, u_m));
    v
}

fn bits(c: &Channels<f64>) -> Vec<u64> {
    c.iter().map(|x| x.to_bits()).collect()
}

/// Steps `c` with `step` and with `step_measured` from the same start, comparing everything.
fn check<C: Controller<f64>>(c: &C, what: &str)
where
    C::State: PartialEq + core::fmt::Debug,
    C::Gains: PartialEq + core::fmt::Debug,
{
    let arm = arm();
    let q0 = Vector2::new(-1.5, 0.28);
    let (mut a, mut b) = (c.initial_state(&q0), c.initial_state(&q0));
    let mut ignored = 0;
    for (n, (q, q_dot, u_m)) in inputs().iter().enumerate() {
        let out = c.step(&mut a, q, q_dot, u_m);
        let (measured_out, y) = c.step_measured(&mut b, q, q_dot, u_m);
        assert_eq!(out, measured_out, "{what}, step {n}");
        assert_eq!(a, b, "{what}, step {n}");
        assert_eq!(bits(&y), bits(&arm.output(q, q_dot)), "{what}, step {n}");
        if out.fault == Some(Fault::NonFiniteInput) {
            ignored += 1;
            assert!(y[0].is_nan(), "{what}: y of a NaN angle is {y}");
        }
    }
    assert_eq!(ignored, 1, "{what}: the NaN step is ignored");
}

#[test]
fn step_measured_is_step_with_the_measured_output() {
    for (i, tracking) in frames().into_iter().enumerate() {
        let dsac = DsacParams {
            tracking,
            ..DsacParams::paper()
        };
        check(&dsac.build(arm()).unwrap(), &format!("DSAC, frame {i}"));
        let dmsac = DmsacParams {
            tracking,
            ..DmsacParams::paper()
        };
        check(&dmsac.build(arm()).unwrap(), &format!("DMSAC, frame {i}"));
        let fuzzy = FuzzyParams {
            tracking,
            ..FuzzyParams::paper()
        };
        check(&fuzzy.build(arm()).unwrap(), &format!("fuzzy, frame {i}"));
    }
}
