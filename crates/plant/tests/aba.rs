//! The articulated-body forward dynamics checked against the composite-rigid-body path:
//! q̈ = (M + diag J)⁻¹ (τ − b) with M by CRBA and b by RNEA, factorised by Cholesky, on random
//! chains of 1 to 7 revolute and prismatic joints (rotated origins, axes along and off the joint
//! frame's z, full inertias, armature) at random states.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)] // test fixtures

use nalgebra::{Cholesky, SVector};
use sac_plant::{
    ArmState, ChainSpec, Dynamics, Inertia, Joint, JointKind, JointPlant, JointTerms, Link, Origin,
    RigidBody, SerialChain,
};

/// A deterministic pseudo-random value in [−1, 1) (a 64-bit LCG, top bits).
fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

fn v3(s: &mut u64, scale: f64) -> [f64; 3] {
    [scale * lcg(s), scale * lcg(s), scale * lcg(s)]
}

/// A random valid chain of N joints: `prismatic` picks which joints slide.
fn random_chain<const N: usize>(
    s: &mut u64,
    prismatic: impl Fn(usize) -> bool,
) -> SerialChain<f64, N> {
    let joints = core::array::from_fn(|i| {
        // Principal moments satisfying the triangle inequality: sums of two of three positives.
        let [a, b, c] =
            [0.5 + 0.5 * lcg(s), 0.5 + 0.5 * lcg(s), 0.5 + 0.5 * lcg(s)].map(|x| 0.02 + 0.05 * x);
        let link = Link {
            mass: 1.0 + 0.8 * lcg(s),
            com: Origin::new(v3(s, 0.2), v3(s, 3.0)),
            inertia: Inertia::diagonal(b + c, a + c, a + b),
        };
        // Every third axis along the joint frame's z exactly, the others anywhere.
        let axis = if i % 3 == 0 {
            [0.0, 0.0, 1.0 + 0.5 * lcg(s)]
        } else {
            v3(s, 1.0)
        };
        let origin = Origin::new(v3(s, 0.3), v3(s, 3.0));
        if prismatic(i) {
            Joint::prismatic(origin, axis, link)
        } else {
            Joint::revolute(origin, axis, link)
        }
    });
    let mut spec = ChainSpec::new(joints, v3(s, 0.2));
    spec.gravity = [0.0, 0.0, -9.81];
    spec.tip_payload = 0.3;
    SerialChain::new(spec).unwrap()
}

/// (M + diag J)⁻¹ (τ − b) by CRBA, RNEA and Cholesky.
fn by_cholesky<const N: usize>(
    c: &SerialChain<f64, N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    tau: &SVector<f64, N>,
    armature: &[f64; N],
) -> SVector<f64, N> {
    let mut m = c.mass_matrix(q);
    for (i, j) in armature.iter().enumerate() {
        m[(i, i)] += j;
    }
    Cholesky::new(m).unwrap().solve(&(tau - c.bias(q, qd)))
}

fn check<const N: usize>(seed: u64) {
    let mut s = seed;
    let patterns: [&dyn Fn(usize) -> bool; 3] = [&|_| false, &|i| i % 2 == 1, &|i| i % 3 != 2];
    for (p, pattern) in patterns.iter().enumerate() {
        for _ in 0..6 {
            let chain = random_chain::<N>(&mut s, pattern);
            assert!(
                p == 0
                    || chain
                        .spec()
                        .joints
                        .iter()
                        .any(|j| j.kind == JointKind::Prismatic)
                    || N == 1
            );
            for k in 0..8 {
                let q = SVector::from_fn(|_, _| 3.0 * lcg(&mut s));
                let qd = SVector::from_fn(|_, _| 2.0 * lcg(&mut s));
                let tau = SVector::from_fn(|_, _| 10.0 * lcg(&mut s));
                let armature: [f64; N] = if k % 2 == 0 {
                    [0.0; N]
                } else {
                    core::array::from_fn(|_| 0.2 * (1.0 + lcg(&mut s)))
                };
                let reference = by_cholesky(&chain, &q, &qd, &tau, &armature);
                let aba = chain.acceleration_with_armature(&q, &qd, &tau, &armature);
                let err = (aba - reference).norm() / reference.norm().max(1.0);
                assert!(
                    err < 1e-12,
                    "N = {N}, pattern {p}, armature {armature:?}: ABA {aba} vs Cholesky {reference} (relative {err:e})"
                );
                if k % 2 == 0 {
                    // Without armature the plain forward dynamics is the same algorithm.
                    assert_eq!(chain.acceleration(&q, &qd, &tau), aba);
                    assert_eq!(Dynamics::acceleration(&chain, &q, &qd, &tau), aba);
                }
            }
        }
    }
}

#[test]
fn articulated_bodies_agree_with_crba_and_cholesky_for_one_to_seven_joints() {
    check::<1>(1);
    check::<2>(2);
    check::<3>(3);
    check::<4>(4);
    check::<5>(5);
    check::<6>(6);
    check::<7>(7);
}

/// The joint plant with armature goes through the chain's articulated-body algorithm and agrees
/// with the trait's default (M + diag J by Cholesky) — the path of any other rigid-body model.
#[test]
fn joint_plant_armature_uses_the_chain_and_agrees_with_the_default() {
    /// The chain seen only through M and b: the trait's default armature path.
    struct Plain<'a>(&'a SerialChain<f64, 4>);
    impl Dynamics<f64, 4> for Plain<'_> {
        fn acceleration(
            &self,
            q: &SVector<f64, 4>,
            qd: &SVector<f64, 4>,
            tau: &SVector<f64, 4>,
        ) -> SVector<f64, 4> {
            self.0.acceleration(q, qd, tau)
        }
    }
    impl RigidBody<f64, 4> for Plain<'_> {
        fn mass_matrix(&self, q: &SVector<f64, 4>) -> nalgebra::SMatrix<f64, 4, 4> {
            self.0.mass_matrix(q)
        }
        fn bias(&self, q: &SVector<f64, 4>, qd: &SVector<f64, 4>) -> SVector<f64, 4> {
            self.0.bias(q, qd)
        }
    }
    let mut s = 11;
    let chain = random_chain::<4>(&mut s, |i| i == 2);
    let terms = JointTerms {
        damping: [0.5, 0.2, 1.0, 0.1],
        armature: [0.3, 0.1, 0.05, 0.2],
        ..JointTerms::none()
    };
    let plain = Plain(&chain);
    let fast = JointPlant::new(&chain, &terms, 1);
    let slow = JointPlant::new(&plain, &terms, 1);
    for _ in 0..20 {
        let st = ArmState {
            q: SVector::from_fn(|_, _| 2.0 * lcg(&mut s)),
            q_dot: SVector::from_fn(|_, _| lcg(&mut s)),
        };
        let tau = SVector::from_fn(|_, _| 5.0 * lcg(&mut s));
        let a = fast.acceleration(&st.q, &st.q_dot, &tau);
        let b = slow.acceleration(&st.q, &st.q_dot, &tau);
        assert!((a - b).norm() <= 1e-12 * b.norm().max(1.0), "{a} vs {b}");
        let direct = chain.acceleration_with_armature(
            &st.q,
            &st.q_dot,
            &(tau + terms.torque(&st.q, &st.q_dot)),
            &terms.armature,
        );
        assert_eq!(a, direct);
    }
}

/// Non-finite input gives every element NaN, as the Cholesky path does; f32 agrees with f64.
#[test]
fn non_finite_input_is_nan_everywhere_and_f32_works() {
    let mut s = 5;
    let chain = random_chain::<3>(&mut s, |i| i == 1);
    let ok = SVector::from([0.1, 0.2, 0.3]);
    for bad in [f64::NAN, f64::INFINITY] {
        let b = SVector::from([0.1, bad, 0.3]);
        for a in [
            chain.acceleration(&b, &ok, &ok),
            chain.acceleration(&ok, &b, &ok),
            chain.acceleration(&ok, &ok, &b),
        ] {
            assert!(a.iter().all(|x| x.is_nan()), "{a}");
        }
    }
    let armature = |j: f64| chain.acceleration_with_armature(&ok, &ok, &ok, &[0.1, j, 0.0]);
    assert!(armature(f64::NAN).iter().all(|x| x.is_nan()));
    // An infinite armature locks its joint, as (M + diag J) by Cholesky says too.
    let locked = armature(f64::INFINITY);
    let reference = by_cholesky(&chain, &ok, &ok, &ok, &[0.1, f64::INFINITY, 0.0]);
    assert_eq!(locked[1], 0.0);
    assert!(
        (locked - reference).norm() <= 1e-12 * reference.norm(),
        "{locked} vs {reference}"
    );
    // A negative armature that cancels a joint's inertia: D ≤ 0, reported as NaN.
    let a = chain.acceleration_with_armature(&ok, &ok, &ok, &[-1e6, 0.0, 0.0]);
    assert!(a.iter().all(|x| x.is_nan()), "{a}");

    let spec32 = {
        let s64 = chain.spec();
        let f = |v: [f64; 3]| v.map(|x| x as f32);
        let joints = s64.joints.map(|j| Joint {
            kind: j.kind,
            origin: Origin::new(f(j.origin.xyz), f(j.origin.rpy)),
            axis: f(j.axis),
            link: Link {
                mass: j.link.mass as f32,
                com: Origin::new(f(j.link.com.xyz), f(j.link.com.rpy)),
                inertia: Inertia {
                    ixx: j.link.inertia.ixx as f32,
                    ixy: j.link.inertia.ixy as f32,
                    ixz: j.link.inertia.ixz as f32,
                    iyy: j.link.inertia.iyy as f32,
                    iyz: j.link.inertia.iyz as f32,
                    izz: j.link.inertia.izz as f32,
                },
            },
        });
        let mut sp = ChainSpec::new(joints, f(s64.tip));
        sp.gravity = f(s64.gravity);
        sp.tip_payload = s64.tip_payload as f32;
        sp
    };
    let c32 = SerialChain::new(spec32).unwrap();
    let q = SVector::from([0.4, -0.1, 0.9]);
    let qd = SVector::from([0.3, 0.5, -0.2]);
    let tau = SVector::from([1.0, -2.0, 0.5]);
    let a64 = chain.acceleration(&q, &qd, &tau);
    let a32 = c32.acceleration(
        &q.map(|x| x as f32),
        &qd.map(|x| x as f32),
        &tau.map(|x| x as f32),
    );
    let err = (a32.map(f64::from) - a64).norm() / a64.norm();
    assert!(err < 1e-4, "f32 {a32} vs f64 {a64}");
}

/// A random planar chain: N revolute joints about z, origins turned about z alone (so every
/// constant rotation is a turn about z, exactly), links with full inertias (products of inertia
/// out of the plane too), gravity with an in-plane and an out-of-plane part, a tip payload: the
/// chains the planar articulated-body algorithm takes.
fn random_planar_chain<const N: usize>(s: &mut u64) -> SerialChain<f64, N> {
    let joints = core::array::from_fn(|_| {
        let [a, b, c] =
            [0.5 + 0.5 * lcg(s), 0.5 + 0.5 * lcg(s), 0.5 + 0.5 * lcg(s)].map(|x| 0.02 + 0.05 * x);
        let link = Link {
            mass: 1.0 + 0.8 * lcg(s),
            com: Origin::new(v3(s, 0.2), v3(s, 3.0)),
            inertia: Inertia::diagonal(b + c, a + c, a + b),
        };
        let origin = Origin::new(v3(s, 0.3), [0.0, 0.0, 3.0 * lcg(s)]);
        Joint::revolute(origin, [0.0, 0.0, 1.0], link)
    });
    let mut spec = ChainSpec::new(joints, v3(s, 0.2));
    spec.gravity = [2.0 * lcg(s), 2.0 * lcg(s), -9.81];
    spec.tip_payload = 0.3;
    SerialChain::new(spec).unwrap()
}

fn check_planar<const N: usize>(seed: u64) {
    let mut s = seed;
    for _ in 0..6 {
        let chain = random_planar_chain::<N>(&mut s);
        for k in 0..8 {
            let q = SVector::from_fn(|_, _| 3.0 * lcg(&mut s));
            let qd = SVector::from_fn(|_, _| 2.0 * lcg(&mut s));
            let tau = SVector::from_fn(|_, _| 10.0 * lcg(&mut s));
            let armature: [f64; N] = if k % 2 == 0 {
                [0.0; N]
            } else {
                core::array::from_fn(|_| 0.2 * (1.0 + lcg(&mut s)))
            };
            let reference = by_cholesky(&chain, &q, &qd, &tau, &armature);
            let aba = chain.acceleration_with_armature(&q, &qd, &tau, &armature);
            let err = (aba - reference).norm() / reference.norm().max(1.0);
            assert!(
                err < 1e-12,
                "planar N = {N}, armature {armature:?}: ABA {aba} vs Cholesky {reference} (relative {err:e})"
            );
        }
    }
}

/// The planar articulated-body algorithm (every joint about z) against CRBA + RNEA + Cholesky,
/// which treat the chain in 3-D: the out-of-plane inertias and gravity must not matter.
#[test]
fn planar_chains_agree_with_crba_and_cholesky() {
    check_planar::<1>(11);
    check_planar::<2>(12);
    check_planar::<3>(13);
    check_planar::<5>(15);
    check_planar::<7>(17);
}
