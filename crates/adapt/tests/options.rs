//! The two options of the tracking frame a real arm needs (docs/model.md §8.8): gravity
//! feed-forward adds the model's g(q) to τ and nothing else; null-space damping adds
//! −k (I − Jᵀ(J Jᵀ)⁻¹ J) q̇, which the task never sees (J Δτ = 0), which only dissipates
//! (q̇ · Δτ ≤ 0), and which vanishes for joint velocities the task does see (q̇ = Jᵀ w).
#![allow(clippy::unwrap_used)]

use nalgebra::{SMatrix, SVector, Vector2, Vector3};
use proptest::prelude::*;
use sac_adapt::{
    Channels, Controller, DmsacParams, DsacParams, FuzzyParams, Kinematics, TrackingParams,
    channels,
};

/// A redundant planar arm of three links (lengths 1.0, 0.8, 0.6 m) with a gravity model of its
/// own: g(q) = (3, 2, 1)·cos(q₁), an arbitrary but known torque.
#[derive(Clone, Copy)]
struct Planar3;

const L: [f64; 3] = [1.0, 0.8, 0.6];

impl Kinematics<f64, 3, 2> for Planar3 {
    fn position_jacobian(&self, q: &Vector3<f64>) -> (Vector2<f64>, SMatrix<f64, 2, 3>) {
        let a = [q.x, q.x + q.y, q.x + q.y + q.z];
        let (s, c) = (a.map(f64::sin), a.map(f64::cos));
        let (x, y) = (
            L[0] * c[0] + L[1] * c[1] + L[2] * c[2],
            L[0] * s[0] + L[1] * s[1] + L[2] * s[2],
        );
        let j = SMatrix::<f64, 2, 3>::new(
            -y,
            -(L[1] * s[1] + L[2] * s[2]),
            -L[2] * s[2],
            x,
            L[1] * c[1] + L[2] * c[2],
            L[2] * c[2],
        );
        (Vector2::new(x, y), j)
    }

    fn gravity_torque(&self, q: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(3.0, 2.0, 1.0) * q.x.cos()
    }
}

fn tracking(gravity_feedforward: bool, nullspace_damping: f64) -> TrackingParams<f64, 3> {
    TrackingParams {
        gravity_feedforward,
        nullspace_damping,
        ..TrackingParams::paper()
    }
}

/// τ of one DSAC step from the same state, with the given options.
fn dsac_tau(
    options: TrackingParams<f64, 3>,
    q: &Vector3<f64>,
    q_dot: &Vector3<f64>,
    u_m: &Channels<f64>,
) -> Vector3<f64> {
    let c = DsacParams::<f64, 3, 2> {
        tracking: options,
        ..DsacParams::paper()
    }
    .build(Planar3)
    .unwrap();
    let mut s = c.initial_state(&SVector::zeros());
    s.x_m = channels([1.9, 0.7], [0.1, -0.2]);
    c.step(&mut s, q, q_dot, u_m).tau
}

fn vec3() -> impl Strategy<Value = Vector3<f64>> {
    [-2.0..2.0, -2.0..2.0, -2.0..2.0].prop_map(|[a, b, c]: [f64; 3]| Vector3::new(a, b, c))
}

proptest! {
    #[test]
    fn gravity_feedforward_adds_g_of_q(q in vec3(), q_dot in vec3()) {
        let u_m = channels([1.5, 0.5], [0.3, 0.0]);
        let plain = dsac_tau(tracking(false, 0.0), &q, &q_dot, &u_m);
        let fed = dsac_tau(tracking(true, 0.0), &q, &q_dot, &u_m);
        let g = Vector3::new(3.0, 2.0, 1.0) * q.x.cos();
        prop_assert!((fed - plain - g).amax() <= 1e-12 * (1.0 + plain.amax()));
    }

    #[test]
    fn nullspace_damping_is_invisible_to_the_task_and_dissipative(
        q in vec3(),
        q_dot in vec3(),
        k in 0.1..50.0_f64,
    ) {
        let j = Planar3.jacobian(&q);
        // Away from singularities only: there the projector is defined.
        prop_assume!((j * j.transpose()).determinant() > 1e-3);
        let u_m = channels([1.5, 0.5], [0.3, 0.0]);
        let plain = dsac_tau(tracking(false, 0.0), &q, &q_dot, &u_m);
        let damped = dsac_tau(tracking(false, k), &q, &q_dot, &u_m);
        let delta = damped - plain;
        let scale = k * q_dot.norm() + 1e-300;
        // The task does not see it: J Δτ = 0 …
        prop_assert!((j * delta).norm() <= 1e-9 * scale, "J Δτ = {}", j * delta);
        // … and it only takes energy out: q̇ · Δτ = −k |P q̇|² ≤ 0.
        prop_assert!(q_dot.dot(&delta) <= 1e-9 * scale * q_dot.norm());
        // Joint velocities the task sees (q̇ = Jᵀ w) are not damped at all.
        let seen = j.transpose() * Vector2::new(q_dot.x, q_dot.y);
        let plain = dsac_tau(tracking(false, 0.0), &q, &seen, &u_m);
        let damped = dsac_tau(tracking(false, k), &q, &seen, &u_m);
        prop_assert!((damped - plain).norm() <= 1e-9 * k * seen.norm());
    }
}

/// The self-motion is damped by exactly k: for a q̇ in the null space of J (found by hand as the
/// cross product of J's two rows), Δτ = −k q̇.
#[test]
fn pure_self_motion_is_damped_by_k() {
    let q = Vector3::new(0.3, 0.9, -0.4);
    let j = Planar3.jacobian(&q);
    let (r1, r2) = (j.row(0).transpose(), j.row(1).transpose());
    let null = r1.cross(&r2).normalize() * 0.7;
    assert!((j * null).norm() < 1e-12);
    let u_m = channels([1.5, 0.5], [0.3, 0.0]);
    let k = 4.0;
    let delta = dsac_tau(tracking(false, k), &q, &null, &u_m)
        - dsac_tau(tracking(false, 0.0), &q, &null, &u_m);
    assert!((delta + null * k).norm() < 1e-12, "Δτ = {delta}");
}

/// Without the options nothing is added, bit for bit, and a negative damping is refused for
/// every controller, naming the field.
#[test]
fn defaults_add_nothing_and_bad_damping_is_named() {
    let q = Vector3::new(0.3, 0.9, -0.4);
    let q_dot = Vector3::new(0.2, -0.1, 0.5);
    let u_m = channels([1.5, 0.5], [0.3, 0.0]);
    let default = dsac_tau(TrackingParams::paper(), &q, &q_dot, &u_m);
    let explicit = dsac_tau(tracking(false, 0.0), &q, &q_dot, &u_m);
    assert_eq!(default.map(f64::to_bits), explicit.map(f64::to_bits));
    let bad = tracking(false, -1.0);
    let e = Some(sac_adapt::ParamError::Negative(
        "tracking.nullspace_damping",
    ));
    assert_eq!(
        DsacParams::<f64, 3, 2> {
            tracking: bad,
            ..DsacParams::paper()
        }
        .build(Planar3)
        .err(),
        e
    );
    assert_eq!(
        DmsacParams::<f64, 3, 2> {
            tracking: bad,
            ..DmsacParams::paper()
        }
        .build(Planar3)
        .err(),
        e
    );
    assert_eq!(
        FuzzyParams::<f64, 3, 2> {
            tracking: bad,
            ..FuzzyParams::paper()
        }
        .build(Planar3)
        .err(),
        e
    );
}

/// A step ignored for a non-finite input adds no feed-forward either: τ = 0.
#[test]
fn an_ignored_step_applies_no_gravity_torque() {
    let c = DsacParams::<f64, 3, 2> {
        tracking: tracking(true, 2.0),
        ..DsacParams::paper()
    }
    .build(Planar3)
    .unwrap();
    let q = Vector3::new(0.3, 0.9, -0.4);
    let mut s = c.initial_state(&q);
    let out = c.step(
        &mut s,
        &q,
        &Vector3::new(f64::NAN, 0.0, 0.0),
        &channels([1.5, 0.5], [0.0, 0.0]),
    );
    assert!(out.fault.is_some());
    assert_eq!(out.tau, Vector3::zeros());
}
