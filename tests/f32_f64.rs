//! The same short closed loop in f32 (firmware) and f64 (desktop) agrees.
#![allow(clippy::unwrap_used)] // test helpers unwrap known-good fixtures

use sac_adapt::{Controller, DmsacParams, DsacParams};
use sac_plant::{ArmParams, Elbow, TwoLinkArm};
use sac_scenario::{ClosedLoop, SquarePath};

/// Runs 2 s of the paper scenario in both precisions; returns the largest torque difference
/// relative to the f64 run's peak torque, and the largest end-effector position difference [m].
fn compare<C32: Controller<f32>, C64: Controller<f64>>(c32: &C32, c64: &C64) -> (f64, f64) {
    let (a32, a64) = (
        TwoLinkArm::new(ArmParams::<f32>::paper()).unwrap(),
        TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap(),
    );
    let (p32, p64) = (SquarePath::<f32>::paper(), SquarePath::<f64>::paper());
    let mut s32 = ClosedLoop::start(c32, &a32, &p32, 1e-3, Elbow::Positive).unwrap();
    let mut s64 = ClosedLoop::start(c64, &a64, &p64, 1e-3, Elbow::Positive).unwrap();
    let (mut dtau, mut peak, mut dpos) = (0.0_f64, 0.0_f64, 0.0_f64);
    for _ in 0..2000 {
        let (o32, o64) = (s32.step(), s64.step());
        for (a, b) in o32.out.tau.iter().zip(o64.out.tau.iter()) {
            dtau = dtau.max((f64::from(*a) - b).abs());
            peak = peak.max(b.abs());
        }
        // The measured position y = y_m − e_y, column 0 of the task channels.
        let e32 = (o32.out.y_m - o32.out.e_y).column(0).map(f64::from);
        let e64 = (o64.out.y_m - o64.out.e_y).column(0).into_owned();
        dpos = dpos.max((e32 - e64).amax());
    }
    (dtau / peak, dpos)
}

/// f32 carries 24 bits: one ulp of a 6.3 m coordinate is 0.5 µm, and the plant's f32 RK4 adds a
/// rounding of that size to q every step. Over 2000 steps these stay within 0.1 mm of position
/// (measured: 2.5e-5 m) and 0.2 % of the peak torque (measured: 6.8e-4 for DSAC, whose gains of
/// 1500 amplify the position difference).
#[test]
fn f32_and_f64_closed_loops_agree() {
    let (a32, a64) = (
        TwoLinkArm::new(ArmParams::<f32>::paper()).unwrap(),
        TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap(),
    );
    let (rel, pos) = compare(
        &DsacParams::paper().build(a32).unwrap(),
        &DsacParams::paper().build(a64).unwrap(),
    );
    println!("dsac: torque {rel:e} of peak, position {pos:e} m");
    assert!(
        rel < 2e-3 && pos < 1e-4,
        "dsac: torque {rel:e} of peak, position {pos:e} m"
    );
    let (rel, pos) = compare(
        &DmsacParams::paper().build(a32).unwrap(),
        &DmsacParams::paper().build(a64).unwrap(),
    );
    println!("dmsac: torque {rel:e} of peak, position {pos:e} m");
    assert!(
        rel < 2e-3 && pos < 1e-4,
        "dmsac: torque {rel:e} of peak, position {pos:e} m"
    );
}
