//! The arm's dynamics and kinematics checked against physics, not against themselves.
#![allow(clippy::unwrap_used)] // test helpers unwrap known-good fixtures

use approx::assert_relative_eq;
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;
use sac_plant::{ArmParams, ArmState, Elbow, Kinematics, ParamError, TwoLinkArm};

fn paper_arm() -> TwoLinkArm<f64> {
    TwoLinkArm::new(ArmParams::paper()).unwrap()
}

/// An arm with unequal links and explicit inertias, so that no symmetry hides a mistake.
fn odd_arm() -> TwoLinkArm<f64> {
    TwoLinkArm::new(ArmParams {
        mass: [2.0, 0.7],
        length: [1.3, 0.9],
        com: [0.5, 0.6],
        inertia: Some([0.3, 0.05]),
    })
    .unwrap()
}

/// The kinetic energy of the arm from first principles: link i's centre of mass, at lc_i along
/// it, moves with velocity v_ci, and the link spins at the absolute angle rate ω_i about it.
fn link_kinetic_energy(p: &ArmParams<f64>, q: [f64; 2], q_dot: [f64; 2]) -> f64 {
    let ([m1, m2], [l1, _], [lc1, lc2]) = (p.mass, p.length, p.com);
    let [i1, i2] = p.inertia_or_rod();
    let (a1, a12) = (q[0], q[0] + q[1]);
    let (w1, w12) = (q_dot[0], q_dot[0] + q_dot[1]);
    // d/dt (r [cos a, sin a]) = r ȧ [−sin a, cos a].
    let v_c1 = Vector2::new(-a1.sin(), a1.cos()) * (lc1 * w1);
    let v_c2 = Vector2::new(-a1.sin(), a1.cos()) * (l1 * w1)
        + Vector2::new(-a12.sin(), a12.cos()) * (lc2 * w12);
    0.5 * (m1 * v_c1.norm_squared() + i1 * w1 * w1 + m2 * v_c2.norm_squared() + i2 * w12 * w12)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// ½ q̇ᵀ M(q) q̇ is the kinetic energy of the two links, summed from each link's centre-of-mass
    /// velocity and its spin (docs/model.md §1), and M(q) is positive definite.
    #[test]
    fn mass_matrix_is_the_links_kinetic_energy_and_positive_definite(
        q1 in -10.0..10.0f64, q2 in -10.0..10.0f64, v1 in -5.0..5.0f64, v2 in -5.0..5.0f64,
    ) {
        for arm in [paper_arm(), odd_arm()] {
            let m = arm.mass_matrix(&Vector2::new(q1, q2));
            let energy = link_kinetic_energy(arm.params(), [q1, q2], [v1, v2]);
            let form = 0.5 * Vector2::new(v1, v2).dot(&(m * Vector2::new(v1, v2)));
            prop_assert!((form - energy).abs() <= 1e-12 * (1.0 + energy), "{form} vs {energy}");
            // Sylvester's criterion, with margin: the determinant is bounded away from zero.
            prop_assert!(m.m11 > 0.0);
            prop_assert!(m.determinant() > 1e-3 * m.m11 * m.m22);
        }
    }

    /// Ṁ from a central difference of M along q̇ (independent of C): Ṁ − 2C must be skew.
    #[test]
    fn m_dot_minus_two_c_is_skew_symmetric(
        q1 in -7.0..7.0f64, q2 in -7.0..7.0f64, v1 in -5.0..5.0f64, v2 in -5.0..5.0f64,
    ) {
        for arm in [paper_arm(), odd_arm()] {
            let (q, qd) = (Vector2::new(q1, q2), Vector2::new(v1, v2));
            let h = 1e-6;
            let m_dot = (arm.mass_matrix(&(q + qd * h)) - arm.mass_matrix(&(q - qd * h))) / (2.0 * h);
            let n = m_dot - arm.coriolis(&q, &qd) * 2.0;
            let scale = 1.0 + m_dot.norm();
            prop_assert!((n + n.transpose()).norm() <= 1e-7 * scale, "N + Nᵀ = {}", n + n.transpose());
        }
    }

    /// q̈ solves M q̈ + C q̇ = τ.
    #[test]
    fn acceleration_solves_the_equation_of_motion(
        q2 in -7.0..7.0f64, v1 in -5.0..5.0f64, v2 in -5.0..5.0f64, t1 in -50.0..50.0f64, t2 in -50.0..50.0f64,
    ) {
        let arm = odd_arm();
        let (q, qd, tau) = (Vector2::new(0.4, q2), Vector2::new(v1, v2), Vector2::new(t1, t2));
        let qdd = arm.acceleration(&q, &qd, &tau);
        let lhs = arm.mass_matrix(&q) * qdd + arm.coriolis(&q, &qd) * qd;
        prop_assert!((lhs - tau).norm() <= 1e-10 * (1.0 + tau.norm() + qd.norm_squared()));
    }

    /// J(q) against a central finite difference of Γ(q).
    #[test]
    fn jacobian_is_the_derivative_of_forward_kinematics(q1 in -7.0..7.0f64, q2 in -7.0..7.0f64) {
        for arm in [paper_arm(), odd_arm()] {
            let q = Vector2::new(q1, q2);
            let h = 1e-6;
            let col = |e: Vector2<f64>| (arm.position(&(q + e * h)) - arm.position(&(q - e * h))) / (2.0 * h);
            let fd = Matrix2::from_columns(&[col(Vector2::x()), col(Vector2::y())]);
            prop_assert!((fd - arm.jacobian(&q)).norm() <= 1e-7, "fd {fd} vs J {}", arm.jacobian(&q));
        }
    }

    /// IK then FK returns the point, for both elbows, anywhere in the reachable annulus.
    #[test]
    fn inverse_then_forward_kinematics_returns_the_point(r in 0.45..2.19f64, angle in -std::f64::consts::PI..std::f64::consts::PI) {
        let arm = odd_arm(); // reach 0.4 m .. 2.2 m
        let p = Vector2::new(r * angle.cos(), r * angle.sin());
        for (elbow, sign) in [(Elbow::Positive, 1.0), (Elbow::Negative, -1.0)] {
            let q = arm.inverse_kinematics(&p, elbow).unwrap();
            prop_assert!(q.y * sign >= 0.0);
            prop_assert!((arm.position(&q) - p).norm() <= 1e-9);
        }
    }
}

#[test]
fn unreachable_points_are_reported_not_nan() {
    let arm = odd_arm();
    let far = arm
        .inverse_kinematics(&Vector2::new(2.0, 1.0), Elbow::Positive)
        .unwrap_err();
    assert_relative_eq!(far.distance, 5.0_f64.sqrt());
    assert_relative_eq!(far.max_reach, 2.2);
    let near = arm
        .inverse_kinematics(&Vector2::new(0.1, 0.0), Elbow::Negative)
        .unwrap_err();
    assert_relative_eq!(near.min_reach, 0.4, epsilon = 1e-12);
    assert!(
        arm.inverse_kinematics(&Vector2::new(f64::NAN, 0.0), Elbow::Positive)
            .is_err()
    );
    // The paper's 14 m square has corners at 9.9 m: beyond the 9 m reach.
    let e = paper_arm()
        .inverse_kinematics(&Vector2::new(7.0, 7.0), Elbow::Positive)
        .unwrap_err();
    assert!(e.to_string().contains("unreachable"), "{e}");
}

/// With zero torque and no gravity the arm's kinetic energy is a constant of motion. Classic RK4
/// at 1 ms drifts by O(dt⁴) per unit time: over 100 s of fast motion (both joints spinning) the
/// relative drift stays below 1e-9.
#[test]
fn rk4_conserves_kinetic_energy_with_zero_torque() {
    for arm in [paper_arm(), odd_arm()] {
        let mut s = ArmState {
            q: Vector2::new(0.3, 1.0),
            q_dot: Vector2::new(1.5, -2.5),
        };
        let e0 = arm.kinetic_energy(&s);
        let mut worst = 0.0_f64;
        for _ in 0..100_000 {
            s = arm.rk4_step(&s, &Vector2::zeros(), 1e-3);
            worst = worst.max((arm.kinetic_energy(&s) - e0).abs() / e0);
        }
        assert!(worst < 1e-9, "relative energy drift {worst:e}");
        // And the arm really moved through many configurations.
        assert!(s.q.y.abs() > 1.0 || s.q.x.abs() > 10.0);
    }
}

/// A torque applied from rest accelerates the arm as M⁻¹ τ predicts (RK4 against the first terms
/// of its Taylor expansion).
#[test]
fn rk4_step_from_rest_follows_m_inverse_tau() {
    let arm = paper_arm();
    let q = Vector2::new(0.2, 0.9);
    let tau = Vector2::new(3.0, -1.0);
    let dt = 1e-4;
    let s = arm.rk4_step(&ArmState::at_rest(q), &tau, dt);
    let qdd = arm.mass_matrix(&q).try_inverse().unwrap() * tau;
    assert_relative_eq!(s.q_dot, qdd * dt, max_relative = 1e-6);
    assert_relative_eq!(s.q - q, qdd * (dt * dt / 2.0), max_relative = 1e-6);
}

#[test]
fn f32_and_f64_kinematics_agree() {
    let a32 = TwoLinkArm::new(ArmParams::<f32>::paper()).unwrap();
    let a64 = paper_arm();
    for i in 0..1000 {
        let q1 = -3.0 + 6.0 * f64::from(i) / 1000.0;
        let q2 = 0.3 + 2.0 * f64::from(i % 37) / 37.0;
        let y32 = a32.output(
            &Vector2::new(q1 as f32, q2 as f32),
            &Vector2::new(0.5, -0.25),
        );
        let y64 = a64.output(
            &Vector2::new(f64::from(q1 as f32), f64::from(q2 as f32)),
            &Vector2::new(0.5, -0.25),
        );
        for (a, b) in y32.iter().zip(y64.iter()) {
            assert!((f64::from(*a) - b).abs() < 1e-5, "{a} vs {b}");
        }
    }
}

#[test]
fn invalid_parameters_are_named() {
    let ok = ArmParams::<f64>::paper();
    let cases: [(ArmParams<f64>, ParamError); 6] = [
        (
            ArmParams {
                mass: [0.0, 1.0],
                ..ok
            },
            ParamError::NonPositive("mass"),
        ),
        (
            ArmParams {
                mass: [1.0, f64::NAN],
                ..ok
            },
            ParamError::NonFinite("mass"),
        ),
        (
            ArmParams {
                length: [-4.5, 4.5],
                ..ok
            },
            ParamError::NonPositive("length"),
        ),
        (
            ArmParams {
                com: [-0.1, 2.25],
                ..ok
            },
            ParamError::Negative("com"),
        ),
        (
            ArmParams {
                com: [2.25, 5.0],
                ..ok
            },
            ParamError::OutOfRange("com"),
        ),
        (
            ArmParams {
                inertia: Some([1.0, f64::INFINITY]),
                ..ok
            },
            ParamError::NonFinite("inertia"),
        ),
    ];
    for (params, err) in cases {
        assert_eq!(TwoLinkArm::new(params), Err(err));
    }
    assert_relative_eq!(ok.inertia_or_rod()[0], 1.5075 * 4.5 * 4.5 / 12.0);
}

/// The closed-form planar arm of N links is the paper's arm for N = 2 (Γ and J of eqs. 9–10 as
/// `TwoLinkArm` writes them), and its Jacobian is the derivative of its position for N = 3.
#[test]
fn planar_arm_is_the_paper_arm_and_its_jacobian_differentiates_its_position() {
    use nalgebra::Vector3;
    use sac_plant::PlanarArm;
    let two = TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap();
    let planar2 = PlanarArm::new([4.5, 4.5]).unwrap();
    let three = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let h = 1e-6;
    for i in 0..200 {
        let t = f64::from(i) * 0.37;
        let q = Vector2::new(t.sin() * 3.0, (1.3 * t).cos() * 3.0);
        let (p, j) = two.position_jacobian(&q);
        let (pp, jp) = planar2.position_jacobian(&q);
        assert!((p - pp).amax() < 1e-12 && (j - jp).amax() < 1e-12);
        let q3 = Vector3::new(t.sin(), (0.7 * t).cos() * 2.0, (1.9 * t).sin() * 2.5);
        let j3 = three.jacobian(&q3);
        for k in 0..3 {
            let mut dq = Vector3::zeros();
            dq[k] = h;
            let fd = (three.position(&(q3 + dq)) - three.position(&(q3 - dq))) / (2.0 * h);
            assert!(
                (fd - j3.column(k)).amax() < 1e-8,
                "column {k}: {fd} vs {}",
                j3.column(k)
            );
        }
    }
    assert_eq!(
        PlanarArm::new([1.0, 0.0, 0.5]).err(),
        Some(sac_plant::ParamError::NonPositive("length"))
    );
}
