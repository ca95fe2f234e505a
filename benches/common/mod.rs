//! What the benches share: the paper's objects and a ring of realistic inputs recorded from a
//! real closed-loop run.

use nalgebra::Vector2;
use sac_adapt::{Channels, Controller};
use sac_closed_loop::{ClosedLoop, SquarePath};
use sac_plant::{ArmParams, Elbow, TwoLinkArm};

/// Samples per ring: a power of two, so the index wraps with a mask. 1024 inputs of 80 bytes
/// (f64) fit in L2 and are read in order, so the benches measure the step, not memory.
pub const RING: usize = 1024;

/// Steps of the paper simulation: 60 s at 1 ms, both ends included.
pub const PAPER_STEPS: u32 = 60_001;

/// Sample time of the paper simulation \[s\].
pub const DT: f64 = 1e-3;

/// One recorded step of a closed-loop run: what the controller read and the torque it gave.
#[derive(Clone, Copy, Debug)]
pub struct Input {
    pub q: Vector2<f64>,
    pub q_dot: Vector2<f64>,
    pub u_m: Channels<f64>,
    pub tau: Vector2<f64>,
}

/// The paper's arm in f64.
pub fn arm_f64() -> TwoLinkArm<f64> {
    TwoLinkArm::new(ArmParams::paper()).expect("the paper's arm is valid")
}

/// The paper's arm in f32.
#[allow(dead_code)]
pub fn arm_f32() -> TwoLinkArm<f32> {
    TwoLinkArm::new(ArmParams::paper()).expect("the paper's arm is valid")
}

/// Runs the whole paper simulation with `ctrl` and keeps [`RING`] samples evenly spread over it
/// (every 58th step: the whole square, corners included).
#[allow(dead_code)]
pub fn record<C: Controller<f64>>(ctrl: &C) -> Vec<Input> {
    let arm = arm_f64();
    let path = SquarePath::paper();
    let mut sim = ClosedLoop::start(ctrl, &arm, &path, DT, Elbow::Positive)
        .expect("the paper's start corner is reachable");
    let stride = PAPER_STEPS as usize / RING;
    let mut ring = Vec::with_capacity(RING);
    for n in 0..PAPER_STEPS as usize {
        let s = sim.step();
        if n % stride == 0 && ring.len() < RING {
            ring.push(Input {
                q: s.arm.q,
                q_dot: s.arm.q_dot,
                u_m: s.u_m,
                tau: s.out.tau,
            });
        }
    }
    assert_eq!(ring.len(), RING);
    assert!(
        ring.iter().all(|i| i.tau.iter().all(|t| t.is_finite())),
        "the recorded run diverged"
    );
    ring
}
