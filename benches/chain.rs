//! Group `plant`: the generic serial chain of `sac-plant` against the closed-form two-link arm.
//!
//! * `chain_rk4_n2`, `chain_rk4_n3`, `chain_rk4_n7`: one RK4 step (four forward dynamics, each
//!   one articulated-body pass: the planar one for the paper's arm as a chain, the 3-D one in
//!   joint-aligned frames otherwise) of the paper's arm as a chain, of a spatial 3-joint arm and
//!   of a 7-joint Franka Emika Panda, f64;
//! * `chain_rnea_n7`, `chain_crba_n7`, `chain_fd_n7`: the Panda's inverse dynamics (RNEA), mass
//!   matrix (CRBA) and forward dynamics (the articulated-body algorithm) alone;
//! * `dynibo_rnea_n7`, `dynibo_crba_n7`, `dynibo_fd_n7`: the same three computations by the
//!   `dynibo` crate (its `inverse_dynamics`, `mass_matrix` and articulated-body
//!   `forward_dynamics`), on the same shipped `panda.urdf` (loaded by dynibo itself), the same
//!   states, accelerations, torques and gravity; before timing, the set-up checks that dynibo's
//!   M(q) and b(q, q̇) equal ours to 1e-9 relative, so the comparison is of one computation;
//! * `two_link_rk4`: one RK4 step of the closed-form `TwoLinkArm` on the same states as
//!   `chain_rk4_n2`.
//!
//! When `SAC_PINOCCHIO_CHECK` names the JSON of Pinocchio's timer (`cargo xtask bench --peers`
//! sets it to `<target>/peers/pinocchio.json`, benches/peers/pinocchio/README.md), the set-up
//! also checks Pinocchio's results for the ring's first state — τ by RNEA, the whole M(q) by CRBA
//! and q̈ by ABA, under the gravity it reports — against our chain to 1e-9 relative, and fails
//! when they differ or are missing: the peer columns then time the same arm.
//!
//!
//! Group `joint_terms`: one RK4 step through `JointPlant` of the closed-form arm and of the Panda
//! chain with no terms (which is the model's own step), with damping and friction, with
//! armature (J in each joint's articulated inertia: the closed form's M + diag J by Cholesky, the
//! chain's articulated-body pass), with stops, and in two sub-steps.
//!
//! Each benchmark walks a ring of 1024 deterministic states and torques (every input and output
//! `black_box`ed), so that no configuration is cached and the branch predictor sees real data.
#![allow(clippy::expect_used, clippy::indexing_slicing, clippy::panic)] // set-up on known-good fixtures; its checks fail loudly

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::SVector;
use sac_plant::{
    ArmParams, ArmState, ChainSpec, Dynamics, Inertia, Joint, JointPlant, JointTerms, Link, Origin,
    SerialChain, TwoLinkArm,
};
use sac_sim::robot::urdf::{UrdfOptions, UrdfRobot, shipped};
use std::f64::consts::FRAC_PI_2;
use std::hint::black_box;

/// Ring length: a power of two, so the index wraps with a mask.
const RING: usize = 1024;

/// Sample time of the step \[s\].
const DT: f64 = 1e-3;

/// Standard gravity along the base's −z \[m/s²\] (dynibo's fixed value, 9.80665).
const GRAVITY: [f64; 3] = [0.0, 0.0, -9.806_65];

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

/// The Franka Emika Panda (7 revolute joints, without the hand), as the harness loads it: the
/// shipped `crates/sim/robots/panda.urdf` (its kinematic and inertial sources are cited there),
/// flange as the tip, under gravity.
fn panda() -> SerialChain<f64, 7> {
    let text = shipped("panda").expect("panda.urdf is shipped");
    UrdfRobot::parse(text, &UrdfOptions::new("panda_link8"))
        .and_then(|r| r.chain::<7>(GRAVITY))
        .expect("the shipped Panda is valid")
}

/// The shipped Panda loaded by dynibo from the same file, checked against ours: M(q) and
/// b(q, q̇) (dynibo's inverse dynamics at q̈ = 0, with its gravity 9.80665 m/s² along −z) equal to
/// 1e-9 relative on the first states of `ring`.
fn dynibo_panda(
    ours: &SerialChain<f64, 7>,
    ring: &[(ArmState<f64, 7>, SVector<f64, 7>)],
) -> dynibo::RobotModel {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/crates/sim/robots/panda.urdf");
    let model = dynibo::RobotModel::from_urdf(path).expect("dynibo loads the shipped Panda");
    let mut robot = model.robot();
    assert_eq!(
        robot.joint_count(),
        7,
        "dynibo sees the Panda's seven joints"
    );
    for (s, _) in ring.iter().take(16) {
        let (q, qd) = (s.q.as_slice(), s.q_dot.as_slice());
        let mut m = [0.0; 49];
        robot.mass_matrix(q, &mut m).expect("dynibo's mass matrix");
        let theirs = nalgebra::SMatrix::<f64, 7, 7>::from_column_slice(&m);
        let mine = ours.mass_matrix(&s.q);
        let err = (theirs - mine).norm() / mine.norm();
        assert!(
            err < 1e-9,
            "dynibo's M(q) differs from ours by {err:e} (relative)"
        );
        let mut b = [0.0; 7];
        robot
            .inverse_dynamics(q, qd, &[0.0; 7], &[], &mut b)
            .expect("dynibo's inverse dynamics");
        let theirs = SVector::<f64, 7>::from_column_slice(&b);
        let mine = ours.bias(&s.q, &s.q_dot);
        let err = (theirs - mine).norm() / mine.norm();
        assert!(
            err < 1e-9,
            "dynibo's b(q, q̇) differs from ours by {err:e} (relative)"
        );
    }
    model
}

/// The numbers after `"key": [` in the timer's JSON.
fn json_list(json: &str, key: &str) -> Option<Vec<f64>> {
    let start = json.find(&format!("\"{key}\": ["))? + key.len() + 5;
    let end = start + json.get(start..)?.find(']')?;
    json.get(start..end)?
        .split(',')
        .map(|x| x.trim().parse().ok())
        .collect()
}

/// Pinocchio's check values (benches/peers/pinocchio/timer.cpp) for the first entries of `ring`
/// and `ring_acc` against our chain on the same shipped Panda, under Pinocchio's gravity: τ by
/// RNEA, M(q) by CRBA and q̈ by ABA, each to 1e-9 relative (norm-wise). Panics, naming what
/// differs, when they do or when the file lacks them.
fn check_pinocchio(
    path: &str,
    ring: &[(ArmState<f64, 7>, SVector<f64, 7>)],
    ring_acc: &[(ArmState<f64, 7>, SVector<f64, 7>)],
) {
    let json = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("SAC_PINOCCHIO_CHECK: cannot read {path}: {e}"));
    let list = |key: &str, n: usize| {
        let v = json_list(&json, key).unwrap_or_else(|| {
            panic!(
                "{path} has no `{key}` list: rebuild the timer (benches/peers/pinocchio/timer.cpp)"
            )
        });
        assert_eq!(
            v.len(),
            n,
            "{path}: `{key}` has {} numbers, not {n}",
            v.len()
        );
        v
    };
    let g = list("check_gravity", 3);
    let ours = panda()
        .with_gravity([g[0], g[1], g[2]])
        .expect("Pinocchio's gravity is finite");
    let (s, tau) = &ring[0];
    let acc = &ring_acc[0].1;
    let compare = |what: &str, theirs: &[f64], mine: &[f64]| {
        let diff: f64 = theirs
            .iter()
            .zip(mine)
            .map(|(a, b)| (a - b) * (a - b))
            .sum();
        let norm: f64 = mine.iter().map(|b| b * b).sum();
        let err = (diff / norm).sqrt();
        assert!(
            err < 1e-9,
            "Pinocchio's {what} differs from our chain's by {err:e} (relative) at the ring's first \
             state:\n  Pinocchio {theirs:?}\n  ours      {mine:?}"
        );
        eprintln!("plant: Pinocchio's {what} equals ours to {err:.1e} (relative)");
    };
    let tau_ours = ours.inverse_dynamics(&s.q, &s.q_dot, acc);
    compare("τ (RNEA)", &list("check_rnea_tau", 7), tau_ours.as_slice());
    let m_ours = ours.mass_matrix(&s.q);
    // The timer writes M row by row.
    let m_rows: Vec<f64> = m_ours.transpose().iter().copied().collect();
    compare("M(q) (CRBA)", &list("check_crba_m", 49), &m_rows);
    let qdd_ours = ours.acceleration(&s.q, &s.q_dot, tau);
    compare("q̈ (ABA)", &list("check_fd_ddq", 7), qdd_ours.as_slice());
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

    if let Ok(path) = std::env::var("SAC_PINOCCHIO_CHECK") {
        check_pinocchio(&path, &ring7, &ring7_acc);
    }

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
    bench_ring(&mut g, "chain_fd_n7", &ring7, |(s, tau)| {
        seven.acceleration(&s.q, &s.q_dot, tau)
    });
    // dynibo writes into caller-owned buffers through `&mut self`: one robot per benchmark.
    let peer = dynibo_panda(&seven, &ring7);
    {
        let robot = std::cell::RefCell::new(peer.robot());
        bench_ring(&mut g, "dynibo_rnea_n7", &ring7_acc, |(s, acc)| {
            let mut out = [0.0; 7];
            robot
                .borrow_mut()
                .inverse_dynamics(
                    s.q.as_slice(),
                    s.q_dot.as_slice(),
                    acc.as_slice(),
                    &[],
                    &mut out,
                )
                .expect("dynibo's inverse dynamics");
            out
        });
    }
    {
        let robot = std::cell::RefCell::new(peer.robot());
        bench_ring(&mut g, "dynibo_crba_n7", &ring7, |(s, _)| {
            let mut out = [0.0; 49];
            robot
                .borrow_mut()
                .mass_matrix(s.q.as_slice(), &mut out)
                .expect("dynibo's mass matrix");
            out
        });
    }
    {
        let robot = std::cell::RefCell::new(peer.robot());
        bench_ring(&mut g, "dynibo_fd_n7", &ring7, |(s, tau)| {
            let mut out = [0.0; 7];
            robot
                .borrow_mut()
                .forward_dynamics(
                    s.q.as_slice(),
                    s.q_dot.as_slice(),
                    tau.as_slice(),
                    &[],
                    &mut out,
                )
                .expect("dynibo's forward dynamics");
            out
        });
    }
    g.finish();
}

/// What each joint term costs on top of the rigid-body step: the paper's arm and the Panda,
/// through `JointPlant`, with no terms (the model's own step), damping and friction, armature,
/// stops (every joint inside them, so the check and not the spring is timed), and two sub-steps.
fn joint_terms(c: &mut Criterion) {
    let arm = TwoLinkArm::new(ArmParams::<f64>::paper()).expect("the paper's arm is valid");
    let seven = panda();
    let ring2 = ring::<2>(2, 20.0);
    let ring7 = ring::<7>(7, 20.0);
    fn variants<const N: usize>() -> [(&'static str, JointTerms<f64, N>, u32); 5] {
        let none = JointTerms::none();
        [
            ("none", none, 1),
            (
                "friction",
                JointTerms {
                    damping: [0.5; N],
                    friction: [1.0; N],
                    ..none
                },
                1,
            ),
            (
                "armature",
                JointTerms {
                    armature: [0.1; N],
                    ..none
                },
                1,
            ),
            (
                "stops",
                JointTerms {
                    lower: [-1e3; N],
                    upper: [1e3; N],
                    stop_stiffness: [1e4; N],
                    stop_damping: [10.0; N],
                    ..none
                },
                1,
            ),
            ("substeps2", none, 2),
        ]
    }
    let mut g = c.benchmark_group("joint_terms");
    for (name, terms, k) in variants::<2>() {
        let plant = JointPlant::new(&arm, &terms, k);
        bench_ring(&mut g, &format!("two_link_{name}"), &ring2, |(s, tau)| {
            plant.rk4_step(s, tau, black_box(DT))
        });
    }
    for (name, terms, k) in variants::<7>() {
        let plant = JointPlant::new(&seven, &terms, k);
        bench_ring(&mut g, &format!("chain_n7_{name}"), &ring7, |(s, tau)| {
            plant.rk4_step(s, tau, black_box(DT))
        });
    }
    g.finish();
}

criterion_group!(benches, plant, joint_terms);
criterion_main!(benches);
