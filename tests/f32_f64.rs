//! The same short closed loop in f32 (firmware) and f64 (desktop) agrees.
#![allow(clippy::unwrap_used)] // test helpers unwrap known-good fixtures

use sac_adapt::{Controller, DmsacParams, DsacParams};
use sac_closed_loop::{ClosedLoop, SquarePath};
use sac_plant::{ArmParams, Elbow, TwoLinkArm};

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

/// The planar3 robot (three 3 m rods of 1.005 kg, the shipped `planar3.urdf`) as a chain of `T`.
fn planar3<T: sac_adapt::Real>() -> sac_plant::ChainTask<T, 3, 2> {
    use sac_plant::{ChainSpec, ChainTask, Inertia, Joint, Link, Origin, SerialChain};
    let (l, m) = (T::of(3.0), T::of(1.005));
    let izz = m * l * l / T::of(12.0);
    let link = Link::new(
        m,
        [l / T::of(2.0), T::zero(), T::zero()],
        Inertia::diagonal(izz / T::of(1000.0), izz, izz),
    );
    let z = [T::zero(), T::zero(), T::one()];
    let joint = |x: T| Joint::revolute(Origin::translation([x, T::zero(), T::zero()]), z, link);
    let spec = ChainSpec::new(
        [joint(T::zero()), joint(l), joint(l)],
        [l, T::zero(), T::zero()],
    );
    ChainTask::new(SerialChain::new(spec).unwrap(), [0, 1]).unwrap()
}

/// DSAC with the paper's gains and null-space damping 5 N·m·s for three joints, two axes.
fn damped<T: sac_adapt::Real>() -> DsacParams<T, 3, 2> {
    DsacParams {
        tracking: sac_adapt::TrackingParams {
            nullspace_damping: T::of(5.0),
            ..sac_adapt::TrackingParams::paper()
        },
        ..DsacParams::paper()
    }
}

/// The planar3 scenario's square: 6 m about (4, 1) m, one lap of 60 s.
fn square<T: sac_adapt::Real>() -> SquarePath<T> {
    use sac_closed_loop::{Corner, Direction};
    SquarePath::new(
        [T::of(4.0), T::of(1.0)],
        T::of(6.0),
        T::of(60.0),
        Direction::Ccw,
        Corner::LowerRight,
        1,
    )
    .unwrap()
}

/// The same 2 s of a redundant three-link arm (N = 3) in both precisions, DSAC with null-space
/// damping on the generic chain: the plant's f32 RK4 rounds q at ~1e-7 relative each step, so
/// positions stay within 0.1 mm and torques within 0.2 % of their peak, as for the paper's arm.
#[test]
fn f32_and_f64_agree_for_three_joints() {
    use nalgebra::SVector;
    use sac_plant::Kinematics;
    let (a32, a64) = (planar3::<f32>(), planar3::<f64>());
    let (c32, c64) = (
        damped::<f32>().build(a32).unwrap(),
        damped::<f64>().build(a64).unwrap(),
    );
    let (s32, s64) = (square::<f32>(), square::<f64>());
    let q0 = sac_plant::inverse_kinematics(&a64, &s64.corner(0), &SVector::from([-0.9, 1.2, 0.8]))
        .unwrap();
    let mut l32 = ClosedLoop::at_rest(&c32, &a32, &s32, 1e-3, q0.map(|v| v as f32));
    let mut l64 = ClosedLoop::at_rest(&c64, &a64, &s64, 1e-3, q0);
    let (mut dtau, mut peak, mut dpos) = (0.0_f64, 0.0_f64, 0.0_f64);
    for _ in 0..2000 {
        let (o32, o64) = (l32.step(), l64.step());
        for (a, b) in o32.out.tau.iter().zip(o64.out.tau.iter()) {
            dtau = dtau.max((f64::from(*a) - b).abs());
            peak = peak.max(b.abs());
        }
        let p32 = a32.position(&o32.arm.q).map(f64::from);
        let p64 = a64.position(&o64.arm.q);
        dpos = dpos.max((p32 - p64).amax());
    }
    let rel = dtau / peak;
    println!("dsac n3: torque {rel:e} of peak, position {dpos:e} m");
    assert!(
        rel < 2e-3 && dpos < 1e-4,
        "dsac n3: torque {rel:e} of peak, position {dpos:e} m"
    );
}
