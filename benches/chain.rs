//! Group `plant`: the generic serial chain of `sac-plant` against the closed-form two-link arm.
//!
//! * `chain_rk4_n2`, `chain_rk4_n3`, `chain_rk4_n7`: one RK4 step (four forward dynamics, each
//!   one pass of forward kinematics, CRBA, RNEA and a Cholesky solve) of the paper's arm as a
//!   chain, of a spatial 3-joint arm and of a 7-joint Franka Emika Panda, f64;
//! * `chain_rnea_n7`, `chain_crba_n7`: the Panda's inverse dynamics (RNEA) and mass matrix (CRBA)
//!   alone;
//! * `two_link_rk4`: one RK4 step of the closed-form `TwoLinkArm` on the same states as
//!   `chain_rk4_n2`.
//!
//! Each benchmark walks a ring of 1024 deterministic states and torques (every input and output
//! `black_box`ed), so that no configuration is cached and the branch predictor sees real data.
#![allow(clippy::expect_used, clippy::indexing_slicing)] // benchmark set-up on known-good fixtures

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::SVector;
use sac_plant::{
    ArmParams, ArmState, ChainSpec, Dynamics, Inertia, Joint, Link, Origin, SerialChain, TwoLinkArm,
};
use std::f64::consts::FRAC_PI_2;
use std::hint::black_box;

/// Ring length: a power of two, so the index wraps with a mask.
const RING: usize = 1024;

/// Sample time of the step \[s\].
const DT: f64 = 1e-3;

/// Standard gravity along the base's −z \[m/s²\].
const GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// A deterministic, well-spread pseudo-random value in [−1, 1) (a 64-bit LCG, top bits).
fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// `RING` states (q in ±π, q̇ in ±2 rad/s) and torques (±`torque`) for `N` joints.
fn ring<const N: usize>(seed: u64, torque: f64) -> Vec<(ArmState<f64, N>, SVector<f64, N>)> {
    let mut s = seed;
    (0..RING)
        .map(|_| {
            let q = SVector::from_fn(|_, _| std::f64::consts::PI * lcg(&mut s));
            let q_dot = SVector::from_fn(|_, _| 2.0 * lcg(&mut s));
            let tau = SVector::from_fn(|_, _| torque * lcg(&mut s));
            (ArmState { q, q_dot }, tau)
        })
        .collect()
}

/// The Franka Emika Panda (7 revolute joints, without the hand).
///
/// Kinematics: the joint origins of Franka's published URDF (`panda_arm.xacro` of
/// franka_description, whose link frames are those of the modified Denavit–Hartenberg table in
/// Franka's documentation): shoulder height 0.333 m, upper arm 0.316 m, elbow offsets ±0.0825 m,
/// forearm 0.384 m, wrist offset 0.088 m, flange 0.107 m; every axis the local z.
///
/// Inertial parameters: C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca, "Dynamic
/// Identification of the Franka Emika Panda Robot With Retrieval of Feasible Parameters Using
/// Penalty-Based Optimization", IEEE Robotics and Automation Letters 4(4):4147–4154, 2019,
/// supplementary material tables VIII–IX: masses, centres of mass in the link frames, and
/// inertia tensors about the centres of mass (ixx, ixy, ixz, iyy, iyz, izz) in axes parallel to
/// the link frames. The paper's identification enforces physical feasibility, and
/// `SerialChain::new` accepts them (positive definite, triangle inequality).
fn panda() -> SerialChain<f64, 7> {
    let (h, z) = (FRAC_PI_2, 0.0);
    // (origin xyz, origin rpy) of joints 1..7 in the parent link's frame.
    let origins: [([f64; 3], [f64; 3]); 7] = [
        ([z, z, 0.333], [z, z, z]),
        ([z, z, z], [-h, z, z]),
        ([z, -0.316, z], [h, z, z]),
        ([0.0825, z, z], [h, z, z]),
        ([-0.0825, 0.384, z], [-h, z, z]),
        ([z, z, z], [h, z, z]),
        ([0.088, z, z], [h, z, z]),
    ];
    let mass = [
        4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522,
    ];
    let com: [[f64; 3]; 7] = [
        [3.875e-03, 2.081e-03, 0.0],
        [-3.141e-03, -2.872e-02, 3.495e-03],
        [2.7518e-02, 3.9252e-02, -6.6502e-02],
        [-5.317e-02, 1.04419e-01, 2.7454e-02],
        [-1.1953e-02, 4.1065e-02, -3.8437e-02],
        [6.0149e-02, -1.4117e-02, -1.0517e-02],
        [1.0517e-02, -4.252e-03, 6.1597e-02],
    ];
    let inertia: [[f64; 6]; 7] = [
        [
            7.0337e-01,
            -1.3900e-04,
            6.7720e-03,
            7.0661e-01,
            1.9169e-02,
            9.1170e-03,
        ],
        [
            7.9620e-03,
            -3.9250e-03,
            1.0254e-02,
            2.8110e-02,
            7.0400e-04,
            2.5995e-02,
        ],
        [
            3.7242e-02,
            -4.7610e-03,
            -1.1396e-02,
            3.6155e-02,
            -1.2805e-02,
            1.0830e-02,
        ],
        [
            2.5853e-02,
            7.7960e-03,
            -1.3320e-03,
            1.9552e-02,
            8.6410e-03,
            2.8323e-02,
        ],
        [
            3.5549e-02,
            -2.1170e-03,
            -4.0370e-03,
            2.9474e-02,
            2.2900e-04,
            8.6270e-03,
        ],
        [
            1.9640e-03,
            1.0900e-04,
            -1.1580e-03,
            4.3540e-03,
            3.4100e-04,
            5.4330e-03,
        ],
        [
            1.2516e-02,
            -4.2800e-04,
            -1.1960e-03,
            1.0027e-02,
            -7.4100e-04,
            4.8150e-03,
        ],
    ];
    let joints = std::array::from_fn(|i| {
        let [ixx, ixy, ixz, iyy, iyz, izz] = inertia[i];
        Joint::revolute(
            Origin::new(origins[i].0, origins[i].1),
            [z, z, 1.0],
            Link::new(
                mass[i],
                com[i],
                Inertia {
                    ixx,
                    ixy,
                    ixz,
                    iyy,
                    iyz,
                    izz,
                },
            ),
        )
    });
    let mut spec = ChainSpec::new(joints, [z, z, 0.107]);
    spec.gravity = GRAVITY;
    SerialChain::new(spec).expect("the published Panda parameters are valid")
}

/// A spatial 3-joint arm: base yaw, a shoulder rolled by π/2, an elbow, with products of
/// inertia (the shape of the plant tests' spatial fixture), under gravity.
fn spatial3() -> SerialChain<f64, 3> {
    let full = |i: [f64; 6]| Inertia {
        ixx: i[0],
        ixy: i[1],
        ixz: i[2],
        iyy: i[3],
        iyz: i[4],
        izz: i[5],
    };
    let joints = [
        Joint::revolute(
            Origin::translation([0.0, 0.0, 0.3]),
            [0.0, 0.0, 1.0],
            Link::new(
                3.0,
                [0.01, -0.02, 0.1],
                full([0.05, 0.002, -0.001, 0.04, 0.003, 0.03]),
            ),
        ),
        Joint::revolute(
            Origin::new([0.05, 0.0, 0.2], [FRAC_PI_2, 0.0, 0.0]),
            [0.0, 0.0, 1.0],
            Link::new(
                2.0,
                [0.2, 0.01, 0.0],
                full([0.01, 0.001, 0.0, 0.05, 0.0, 0.048]),
            ),
        ),
        Joint::revolute(
            Origin::translation([0.4, 0.0, 0.05]),
            [0.0, 0.0, 1.0],
            Link::new(
                1.0,
                [0.15, 0.0, 0.02],
                Inertia::diagonal(0.002, 0.02, 0.021),
            ),
        ),
    ];
    let mut spec = ChainSpec::new(joints, [0.3, 0.05, 0.0]);
    spec.gravity = GRAVITY;
    SerialChain::new(spec).expect("valid spatial arm")
}

/// Benchmarks `step` over the ring.
fn bench_ring<I, O>(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    id: &str,
    ring: &[I],
    step: impl Fn(&I) -> O,
) {
    let mut i = 0usize;
    g.bench_function(id, |b| {
        b.iter(|| {
            let input = &ring[i & (RING - 1)];
            i = i.wrapping_add(1);
            black_box(step(black_box(input)))
        })
    });
}

fn plant(c: &mut Criterion) {
    let params = ArmParams::<f64>::paper();
    let arm = TwoLinkArm::new(params).expect("the paper's arm is valid");
    let two = SerialChain::planar_two_link(&params).expect("the paper's arm is a valid chain");
    let three = spatial3();
    let seven = panda();
    let ring2 = ring::<2>(2, 20.0);
    let ring3 = ring::<3>(3, 20.0);
    let ring7 = ring::<7>(7, 20.0);
    // Accelerations for the RNEA ring: q̈ in ±5 rad/s².
    let ring7_acc: Vec<_> = {
        let mut s = 77;
        ring7
            .iter()
            .map(|(st, _)| (*st, SVector::<f64, 7>::from_fn(|_, _| 5.0 * lcg(&mut s))))
            .collect()
    };

    let mut g = c.benchmark_group("plant");
    bench_ring(&mut g, "chain_rk4_n2", &ring2, |(s, tau)| {
        two.rk4_step(s, tau, black_box(DT))
    });
    bench_ring(&mut g, "chain_rk4_n3", &ring3, |(s, tau)| {
        three.rk4_step(s, tau, black_box(DT))
    });
    bench_ring(&mut g, "chain_rk4_n7", &ring7, |(s, tau)| {
        seven.rk4_step(s, tau, black_box(DT))
    });
    bench_ring(&mut g, "chain_rnea_n7", &ring7_acc, |(s, acc)| {
        seven.inverse_dynamics(&s.q, &s.q_dot, acc)
    });
    bench_ring(&mut g, "chain_crba_n7", &ring7, |(s, _)| {
        seven.mass_matrix(&s.q)
    });
    bench_ring(&mut g, "two_link_rk4", &ring2, |(s, tau)| {
        arm.rk4_step(s, tau, black_box(DT))
    });
    g.finish();
}

criterion_group!(benches, plant);
criterion_main!(benches);
