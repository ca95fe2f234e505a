//! The Rust side of `cargo xtask capi`: the runs the C, C++ and firmware programs must equal,
//! written as raw little-endian numbers to the directory given as the only argument.
//!
//! * `rust-<controller>-f64.bin`: the paper's closed loop in `f64`, 60 000 steps (60 s);
//! * `rust-<controller>-f32.bin`: the same in `f32`, 10 000 steps (the firmware's run);
//!
//!   one record per step: τ\[n\] (2), y_m\[n\] (4), then the arm's q, q̇ after the step (4);
//! * `rust-chain3-f64.bin`: DSAC on a spatial three-joint arm (`ChainTask`, P = 3) along
//!   prescribed joint and command trajectories, 5 000 steps of τ (3) and y_m (6);
//! * `rust-velocity-f32.bin`: the velocity estimator (`sac_io`, 20 Hz) over the arm's angles of
//!   the `f32` DSAC run as encoders of 2²⁰ counts report them (counts → `Encoder::angles`), NaN
//!   at three lost samples: every estimate q̇ (2), as the Rust firmware checks it;
//! * `rust-sensed-dsac-f32.bin`: the `f32` DSAC run sensing the arm through those encoders and
//!   that estimator (counts → angles → estimate → step), in the layout of the paper runs.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::fs;
use std::path::{Path, PathBuf};

use nalgebra::SVector;
use sac_adapt::{Controller, DmsacParams, DsacParams, FuzzyParams, Real};
use sac_closed_loop::{ClosedLoop, SquarePath};
use sac_io::{Axis, Encoder, VelocityEstimator};
use sac_plant::{
    ArmParams, ArmState, ChainSpec, ChainTask, Elbow, Inertia, Joint, Link, Origin, SerialChain,
    TwoLinkArm,
};

/// Steps of the `f64` runs.
const STEPS_F64: u32 = 60_000;
/// Steps of the `f32` runs (the firmware's).
const STEPS_F32: u32 = 10_000;
/// Steps of the three-joint run.
const STEPS_CHAIN: u32 = 5_000;
/// Encoder counts per revolution of the board runs: the Rust firmware's (a 2 048-line encoder in
/// ×4 quadrature behind a 128:1 gear).
const COUNTS_PER_REV: u32 = 4 * 2_048 * 128;
/// The velocity estimator's cut-off of the board runs \[Hz\] (the Rust firmware's).
const VELOCITY_CUTOFF_HZ: f32 = 20.0;
/// Samples of the velocity run whose angle is lost, `(step, joint)`: NaN (the Rust firmware's).
const DROPOUTS: [(u32, usize); 3] = [(2_500, 0), (6_000, 0), (6_000, 1)];

trait Bytes: Real {
    fn put(self, out: &mut Vec<u8>);
}
impl Bytes for f32 {
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}
impl Bytes for f64 {
    fn put(self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

fn paper_run<T: Bytes, C: Controller<T>>(c: &C, arm: &TwoLinkArm<T>, steps: u32) -> Vec<u8> {
    let path = SquarePath::paper();
    let mut sim = ClosedLoop::start(c, arm, &path, c.dt(), Elbow::Positive).unwrap();
    let mut out = Vec::new();
    for _ in 0..steps {
        let s = sim.step();
        for v in s.out.tau.iter().chain(s.out.y_m.iter()) {
            v.put(&mut out);
        }
        for v in sim.arm.q.iter().chain(sim.arm.q_dot.iter()) {
            v.put(&mut out);
        }
    }
    out
}

fn paper_runs<T: Bytes>(dir: &Path, suffix: &str, steps: u32) {
    let arm = TwoLinkArm::new(ArmParams::<T>::paper()).unwrap();
    let runs = [
        (
            "dsac",
            paper_run(&DsacParams::paper().build(arm).unwrap(), &arm, steps),
        ),
        (
            "dmsac",
            paper_run(&DmsacParams::paper().build(arm).unwrap(), &arm, steps),
        ),
        (
            "fuzzy",
            paper_run(&FuzzyParams::paper().build(arm).unwrap(), &arm, steps),
        ),
    ];
    for (name, bytes) in runs {
        fs::write(dir.join(format!("rust-{name}-{suffix}.bin")), bytes).unwrap();
    }
}

/// The spatial arm of `tests/c/callbacks.c`: a base joint about z, then two about y (0.5 m up,
/// links of 1.0 and 0.8 m), its tip measured along x, y and z.
fn spatial3() -> ChainTask<f64, 3, 3> {
    let link = |l: f64| {
        Link::new(
            1.0,
            [l / 2.0, 0.0, 0.0],
            Inertia::diagonal(0.01, 0.01, 0.01),
        )
    };
    let (z, y) = ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]);
    let spec = ChainSpec::new(
        [
            Joint::revolute(Origin::translation([0.0, 0.0, 0.0]), z, link(0.1)),
            Joint::revolute(Origin::translation([0.0, 0.0, 0.5]), y, link(1.0)),
            Joint::revolute(Origin::translation([1.0, 0.0, 0.0]), y, link(0.8)),
        ],
        [0.8, 0.0, 0.0],
    );
    ChainTask::new(SerialChain::new(spec).unwrap(), [0, 1, 2]).unwrap()
}

/// The prescribed inputs at step n (the C program computes the same, operation for operation).
fn chain_inputs(n: u32) -> ([f64; 3], [f64; 3], [f64; 6]) {
    let t = f64::from(n) * 1e-3;
    (
        [0.3 + 0.05 * t, 0.6 - 0.03 * t, 0.4 + 0.02 * t],
        [0.05, -0.03, 0.02],
        [
            1.0 + 0.02 * t,
            0.3 + 0.01 * t,
            0.8 - 0.01 * t,
            0.02,
            0.01,
            -0.01,
        ],
    )
}

fn chain_run(dir: &Path) {
    let c = DsacParams::<f64, 3, 3>::paper().build(spatial3()).unwrap();
    let mut state = c.initial_state(&SVector::from(chain_inputs(0).0));
    let mut out = Vec::new();
    for n in 0..STEPS_CHAIN {
        let (q, q_dot, u_m) = chain_inputs(n);
        let u_m = nalgebra::SMatrix::<f64, 3, 2>::from_column_slice(&u_m);
        let o = c.step(&mut state, &SVector::from(q), &SVector::from(q_dot), &u_m);
        for v in o.tau.iter().chain(o.y_m.iter()) {
            v.put(&mut out);
        }
    }
    fs::write(dir.join("rust-chain3-f64.bin"), out).unwrap();
}

/// The board of the `f32` runs: the encoders and the velocity estimator at sample time `dt`.
fn board(dt: f32) -> (Encoder<f32, 2>, VelocityEstimator<f32, 2>) {
    (
        Encoder::new([COUNTS_PER_REV; 2], [Axis::Revolute; 2]).unwrap(),
        VelocityEstimator::new([f64::from(VELOCITY_CUTOFF_HZ); 2], f64::from(dt)).unwrap(),
    )
}

/// The encoders' angles of the arm at `q`: its counters `round(q/Δ)` (what a quadrature counter
/// holds, counted from q = 0) turned into angles, as a firmware does.
fn encoder_angles(e: &Encoder<f32, 2>, q: &SVector<f32, 2>) -> SVector<f32, 2> {
    let counts = [0, 1].map(|i| (q[i] / e.step()[i]).round() as i32);
    e.angles(&counts)
}

/// `rust-velocity-f32.bin` and `rust-sensed-dsac-f32.bin`.
fn board_runs(dir: &Path) {
    let arm = TwoLinkArm::new(ArmParams::<f32>::paper()).unwrap();
    let c = DsacParams::paper().build(arm).unwrap();
    let (encoder, estimator) = board(c.dt());
    let path = SquarePath::paper();

    let mut sim = ClosedLoop::start(&c, &arm, &path, c.dt(), Elbow::Positive).unwrap();
    let mut state = estimator.at_rest();
    let mut out = Vec::new();
    for n in 0..STEPS_F32 {
        sim.step();
        let mut q = encoder_angles(&encoder, &sim.arm.q);
        for (i, a) in q.iter_mut().enumerate() {
            if DROPOUTS.contains(&(n, i)) {
                *a = f32::NAN;
            }
        }
        for v in estimator.update(&mut state, &q).iter() {
            v.put(&mut out);
        }
    }
    fs::write(dir.join("rust-velocity-f32.bin"), out).unwrap();

    let mut sim = ClosedLoop::start(&c, &arm, &path, c.dt(), Elbow::Positive).unwrap();
    let mut state = estimator.at_rest();
    let mut out = Vec::new();
    for _ in 0..STEPS_F32 {
        let sense = |arm: &ArmState<f32>| {
            let q = encoder_angles(&encoder, &arm.q);
            ArmState {
                q,
                q_dot: estimator.update(&mut state, &q),
            }
        };
        let s = sim.step_with(sense, |tau| *tau);
        for v in s.out.tau.iter().chain(s.out.y_m.iter()) {
            v.put(&mut out);
        }
        for v in sim.arm.q.iter().chain(sim.arm.q_dot.iter()) {
            v.put(&mut out);
        }
    }
    fs::write(dir.join("rust-sensed-dsac-f32.bin"), out).unwrap();
}

fn main() {
    let dir = PathBuf::from(std::env::args().nth(1).expect("usage: reference OUT_DIR"));
    fs::create_dir_all(&dir).unwrap();
    paper_runs::<f64>(&dir, "f64", STEPS_F64);
    paper_runs::<f32>(&dir, "f32", STEPS_F32);
    chain_run(&dir);
    board_runs(&dir);
}
