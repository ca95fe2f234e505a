//! The joint terms (friction, armature, stops, sub-steps) checked against physics computed
//! apart from the plant: the energy friction dissipates, a free joint's deceleration, the
//! inertia the armature adds, a stop's static deflection.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)] // test fixtures

use nalgebra::{SVector, Vector2};
use sac_plant::{
    ArmParams, ArmState, ChainSpec, Dynamics, Inertia, Joint, JointPlant, JointTerms, Link, Origin,
    SerialChain, TwoLinkArm,
};

fn paper_arm() -> TwoLinkArm<f64> {
    TwoLinkArm::new(ArmParams::paper()).unwrap()
}

/// One link of inertia `izz` about the vertical z axis through its joint (its centre of mass on
/// the axis), no gravity: q̈ = τ / izz exactly.
fn wheel(izz: f64) -> SerialChain<f64, 1> {
    let link = Link {
        mass: 1.0,
        com: Origin::translation([0.0; 3]),
        inertia: Inertia::diagonal(izz, izz, izz),
    };
    let joint = Joint::revolute(Origin::translation([0.0; 3]), [0.0, 0.0, 1.0], link);
    SerialChain::new(ChainSpec::new([joint], [1.0, 0.0, 0.0])).unwrap()
}

#[test]
fn with_no_terms_the_plant_is_the_model_bit_for_bit() {
    let arm = paper_arm();
    let none = JointTerms::none();
    let s = ArmState {
        q: Vector2::new(0.3, 1.1),
        q_dot: Vector2::new(-0.4, 0.9),
    };
    let tau = Vector2::new(12.0, -3.0);
    let plant = JointPlant::new(&arm, &none, 1);
    assert_eq!(plant.rk4_step(&s, &tau, 1e-3), arm.rk4_step(&s, &tau, 1e-3));
    // Sub-steps of the model alone are RK4 steps of dt / k.
    let plant = JointPlant::new(&arm, &none, 4);
    let mut manual = s;
    for _ in 0..4 {
        manual = arm.rk4_step(&manual, &tau, 2.5e-4);
    }
    assert_eq!(plant.rk4_step(&s, &tau, 1e-3), manual);
}

#[test]
fn friction_dissipates_exactly_the_energy_the_arm_loses() {
    // The paper's arm spinning freely (no torque, no gravity): the kinetic energy it loses is the
    // work of the joint terms, ∫ Σ (b_i q̇_i² + f_i tanh(q̇_i / v_s,i) q̇_i) dt.
    let arm = paper_arm();
    let terms = JointTerms {
        damping: [0.8, 0.3],
        friction: [2.0, 1.5],
        friction_velocity: [0.05, 0.1],
        ..JointTerms::none()
    };
    let plant = JointPlant::new(&arm, &terms, 1);
    let dissipation = |s: &ArmState<f64>| -> f64 {
        (0..2)
            .map(|i| {
                let v = s.q_dot[i];
                terms.damping[i] * v * v
                    + terms.friction[i] * (v / terms.friction_velocity[i]).tanh() * v
            })
            .sum()
    };
    let mut s = ArmState {
        q: Vector2::new(0.2, 0.9),
        q_dot: Vector2::new(1.5, -2.0),
    };
    let (dt, steps) = (1e-4, 20_000);
    let e0 = arm.kinetic_energy(&s);
    let mut work = 0.0;
    for _ in 0..steps {
        let next = plant.rk4_step(&s, &Vector2::zeros(), dt);
        // Simpson's rule over the step, the midpoint from a half step.
        let mid = plant.rk4_step(&s, &Vector2::zeros(), dt / 2.0);
        work += dt / 6.0 * (dissipation(&s) + 4.0 * dissipation(&mid) + dissipation(&next));
        s = next;
    }
    let lost = e0 - arm.kinetic_energy(&s);
    assert!(lost > 0.25 * e0, "{lost} of {e0}");
    assert!(
        (lost - work).abs() < 1e-7 * e0,
        "lost {lost}, friction's work {work}"
    );
}

#[test]
fn coulomb_friction_decelerates_a_free_joint_at_f_over_i() {
    // Well above v_s the smoothed Coulomb term is f: ω(t) = ω0 − (f / I) t until near rest.
    let (izz, f, vs, w0) = (0.5, 2.0, 1e-3, 4.0);
    let wheel = wheel(izz);
    let terms = JointTerms {
        friction: [f],
        friction_velocity: [vs],
        ..JointTerms::none()
    };
    // f / v_s / I = 4000 /s: a stiff damper near rest, which 10 sub-steps of 1 ms resolve.
    let plant = JointPlant::new(&wheel, &terms, 10);
    let mut s = ArmState::<f64, 1> {
        q: SVector::zeros(),
        q_dot: SVector::from([w0]),
    };
    let dt = 1e-3;
    for _ in 0..500 {
        s = plant.rk4_step(&s, &SVector::zeros(), dt);
    }
    let expected = w0 - f / izz * 0.5;
    assert!(
        (s.q_dot[0] - expected).abs() < 1e-9,
        "{} vs {expected}",
        s.q_dot[0]
    );
    // It stops at ω0 I / f = 1 s and stays stopped (the smooth term does not reverse it).
    for _ in 0..1000 {
        s = plant.rk4_step(&s, &SVector::zeros(), dt);
    }
    assert!(s.q_dot[0].abs() < 1e-6, "{}", s.q_dot[0]);
    // The angle travelled: ω0² I / (2 f) = 2 rad, less what the smoothing near rest saves.
    assert!(
        (s.q[0] - w0 * w0 * izz / (2.0 * f)).abs() < 1e-2,
        "{}",
        s.q[0]
    );
}

#[test]
fn armature_adds_to_the_inertia_each_joint_sees() {
    let (izz, j, tau) = (0.5, 0.25, 3.0);
    let wheel = wheel(izz);
    let terms = JointTerms {
        armature: [j],
        ..JointTerms::none()
    };
    let plant = JointPlant::new(&wheel, &terms, 1);
    let a = plant.acceleration(&SVector::zeros(), &SVector::zeros(), &SVector::from([tau]));
    assert!((a[0] - tau / (izz + j)).abs() < 1e-15, "{}", a[0]);
    // On the paper's arm: M + diag(J) against M alone, at any state.
    let arm = paper_arm();
    let terms = JointTerms {
        armature: [0.4, 0.1],
        ..JointTerms::none()
    };
    let plant = JointPlant::new(&arm, &terms, 1);
    let (q, qd, tau) = (
        Vector2::new(0.7, -1.3),
        Vector2::new(0.5, 2.0),
        Vector2::new(10.0, -4.0),
    );
    let a = plant.acceleration(&q, &qd, &tau);
    let m = arm.mass_matrix(&q) + nalgebra::Matrix2::from_diagonal(&Vector2::new(0.4, 0.1));
    let residual = m * a + arm.coriolis(&q, &qd) * qd - tau;
    assert!(residual.norm() < 1e-12, "{residual}");
}

#[test]
fn a_stop_holds_a_pushed_joint_at_its_static_deflection_and_never_pulls() {
    let (izz, k, upper, tau) = (0.5, 2_000.0, 0.3, 10.0);
    let wheel = wheel(izz);
    // Critically damped: c = 2 √(k I).
    let terms = JointTerms {
        upper: [upper],
        stop_stiffness: [k],
        stop_damping: [2.0 * (k * izz).sqrt()],
        ..JointTerms::none()
    };
    let plant = JointPlant::new(&wheel, &terms, 1);
    let mut s = ArmState::<f64, 1>::at_rest(SVector::zeros());
    for _ in 0..5_000 {
        s = plant.rk4_step(&s, &SVector::from([tau]), 1e-3);
    }
    assert!((s.q[0] - (upper + tau / k)).abs() < 1e-9, "{}", s.q[0]);
    assert!(terms.beyond_stop(0, s.q[0]));
    // Leaving the stop fast, inside it: the damper would pull, the stop only lets go.
    let leaving = terms.torque(&SVector::from([upper + 1e-4]), &SVector::from([-10.0]));
    assert_eq!(leaving[0], 0.0);
    let entering = terms.torque(&SVector::from([upper + 1e-4]), &SVector::from([1.0]));
    assert!(entering[0] < -(k * 1e-4), "{}", entering[0]);
    // Below the lower stop the push is upward.
    let below = JointTerms {
        lower: [-0.3],
        stop_stiffness: [k],
        ..JointTerms::none()
    };
    let push = below.torque(&SVector::from([-0.31]), &SVector::zeros());
    assert!((push[0] - k * 0.01).abs() < 1e-9, "{}", push[0]);
}
