//! The serial chain checked against physics and hand calculations, not against itself: energy,
//! the skew property, finite differences, the closed-form two-link arm, rotations written out by
//! hand, and every validation naming its field.
#![allow(clippy::unwrap_used)] // test helpers unwrap known-good fixtures

use approx::assert_relative_eq;
use nalgebra::{Matrix3, SMatrix, SVector, Vector2, Vector3};
use proptest::prelude::*;
use sac_plant::{
    ArmParams, ArmState, ChainError, ChainErrorKind, ChainSpec, ChainTask, Dynamics, IkError,
    Inertia, Joint, Kinematics, Link, Origin, Real, SerialChain, TwoLinkArm, inverse_kinematics,
};
use std::f64::consts::{FRAC_PI_2, PI};

const G: f64 = 9.81;

// ---------------------------------------------------------------------------------------------
// Fixtures
// ---------------------------------------------------------------------------------------------

fn odd_params() -> ArmParams<f64> {
    ArmParams {
        mass: [2.0, 0.7],
        length: [1.3, 0.9],
        com: [0.5, 0.6],
        inertia: Some([0.3, 0.05]),
    }
}

fn full_inertia<T: Real>(i: [f64; 6]) -> Inertia<T> {
    let t = T::of;
    Inertia {
        ixx: t(i[0]),
        ixy: t(i[1]),
        ixz: t(i[2]),
        iyy: t(i[3]),
        iyz: t(i[4]),
        izz: t(i[5]),
    }
}

fn v3<T: Real>(v: [f64; 3]) -> [T; 3] {
    v.map(T::of)
}

/// A spatial 3-joint arm: a base joint about z, a shoulder whose frame is rolled by π/2 (its
/// axis given as (0, 0, 2), normalised), a wrist with all three of roll, pitch and yaw and a
/// skew axis; links with products of inertia and rotated centre-of-mass frames.
fn spatial_spec<T: Real>(gravity: [f64; 3]) -> ChainSpec<T, 3> {
    let j0 = Joint::revolute(
        Origin::new(v3([0.0, 0.0, 0.3]), v3([0.0; 3])),
        v3([0.0, 0.0, 1.0]),
        Link {
            mass: T::of(3.0),
            com: Origin::new(v3([0.01, -0.02, 0.1]), v3([0.1, 0.2, -0.3])),
            inertia: full_inertia([0.05, 0.002, -0.001, 0.04, 0.003, 0.03]),
        },
    );
    let j1 = Joint::revolute(
        Origin::new(v3([0.05, 0.0, 0.2]), v3([FRAC_PI_2, 0.0, 0.0])),
        v3([0.0, 0.0, 2.0]),
        Link {
            mass: T::of(2.0),
            com: Origin::new(v3([0.2, 0.01, 0.0]), v3([0.0, 0.0, 0.4])),
            inertia: full_inertia([0.01, 0.001, 0.0, 0.05, 0.0, 0.048]),
        },
    );
    let j2 = Joint::revolute(
        Origin::new(v3([0.4, 0.0, 0.05]), v3([0.3, -0.4, 0.5])),
        v3([1.0, 1.0, 0.5]),
        Link::new(
            T::of(1.0),
            v3([0.15, 0.0, 0.02]),
            Inertia::diagonal(T::of(0.002), T::of(0.02), T::of(0.021)),
        ),
    );
    ChainSpec {
        joints: [j0, j1, j2],
        tip: v3([0.3, 0.05, 0.0]),
        tip_payload: T::zero(),
        gravity: v3(gravity),
    }
}

fn spatial(gravity: [f64; 3]) -> SerialChain<f64, 3> {
    SerialChain::new(spatial_spec(gravity)).unwrap()
}

/// Four joints, one of them prismatic (a slide along its tilted local x), so that the sliding
/// terms (Coriolis 2 ω × v, the force projection) are exercised too.
fn with_prismatic(gravity: [f64; 3]) -> SerialChain<f64, 4> {
    let joints = [
        Joint::revolute(
            Origin::default(),
            [0.0, 0.0, 1.0],
            Link::new(2.0, [0.0, 0.05, 0.1], Inertia::diagonal(0.02, 0.02, 0.01)),
        ),
        Joint::prismatic(
            Origin::new([0.0, 0.0, 0.2], [0.0, 0.3, 0.0]),
            [1.0, 0.0, 0.0],
            Link {
                mass: 1.5,
                com: Origin::new([0.1, 0.0, 0.0], [0.2, 0.0, 0.1]),
                inertia: full_inertia([0.004, 0.0005, 0.0, 0.03, 0.0, 0.03]),
            },
        ),
        Joint::revolute(
            Origin::new([0.2, 0.0, 0.0], [0.2, 0.0, 0.0]),
            [0.0, 1.0, 0.0],
            Link::new(1.0, [0.15, 0.0, 0.0], Inertia::diagonal(0.001, 0.01, 0.01)),
        ),
        Joint::revolute(
            Origin::translation([0.3, 0.0, 0.0]),
            [1.0, 0.0, 1.0],
            Link::new(
                0.5,
                [0.05, 0.02, 0.0],
                Inertia::diagonal(0.002, 0.003, 0.004),
            ),
        ),
    ];
    let mut spec = ChainSpec::new(joints, [0.1, 0.0, 0.05]);
    spec.gravity = gravity;
    SerialChain::new(spec).unwrap()
}

/// A redundant planar arm: three revolute z joints, links of 1.0, 0.8 and 0.6 m along x
/// (reach 2.4 m, and every point nearer than that).
fn planar3_spec<T: Real>(gravity: [f64; 3]) -> ChainSpec<T, 3> {
    let rod = |m: f64, l: f64| {
        let iz = m * l * l / 12.0;
        Link::new(
            T::of(m),
            v3([l / 2.0, 0.0, 0.0]),
            Inertia::diagonal(T::of(iz / 100.0), T::of(iz), T::of(iz)),
        )
    };
    let z = v3([0.0, 0.0, 1.0]);
    let mut spec = ChainSpec::new(
        [
            Joint::revolute(Origin::default(), z, rod(1.0, 1.0)),
            Joint::revolute(Origin::translation(v3([1.0, 0.0, 0.0])), z, rod(0.8, 0.8)),
            Joint::revolute(Origin::translation(v3([0.8, 0.0, 0.0])), z, rod(0.6, 0.6)),
        ],
        v3([0.6, 0.0, 0.0]),
    );
    spec.gravity = v3(gravity);
    spec
}

fn planar3() -> SerialChain<f64, 3> {
    SerialChain::new(planar3_spec([0.0; 3])).unwrap()
}

/// Rotations written out (right-handed, angle θ about the named base axis).
fn rx(t: f64) -> Matrix3<f64> {
    let (s, c) = t.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
fn ry(t: f64) -> Matrix3<f64> {
    let (s, c) = t.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
fn rz(t: f64) -> Matrix3<f64> {
    let (s, c) = t.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}
/// URDF's rpy: fixed-axis roll about x, then pitch about y, then yaw about z.
fn rpy(r: f64, p: f64, y: f64) -> Matrix3<f64> {
    rz(y) * ry(p) * rx(r)
}
/// Rotation by θ about the unit vector u: into a right-handed basis (u, v, w), Rx(θ) there,
/// and back.
fn about(u: Vector3<f64>, t: f64) -> Matrix3<f64> {
    let u = u.normalize();
    let v = u.cross(&Vector3::z()).normalize();
    let w = u.cross(&v);
    let b = Matrix3::from_columns(&[u, v, w]);
    b * rx(t) * b.transpose()
}

fn assert_close<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
    tol: f64,
    what: &str,
) {
    let scale = 1.0 + b.amax();
    assert!((a - b).amax() <= tol * scale, "{what}: {a} vs {b}");
}

// ---------------------------------------------------------------------------------------------
// Mass matrix, skew property, inverse and forward dynamics, Jacobian
// ---------------------------------------------------------------------------------------------

fn vec_n<const N: usize>(lo: f64, hi: f64) -> impl Strategy<Value = SVector<f64, N>> {
    prop::array::uniform::<_, N>(lo..hi).prop_map(SVector::from)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// M(q) is exactly symmetric, positive definite (its smallest eigenvalue is positive), and
    /// ½ q̇ᵀ M q̇ is the kinetic energy summed over the links from their own velocities.
    #[test]
    fn mass_matrix_is_symmetric_positive_definite_and_the_kinetic_energy(
        q3 in vec_n::<3>(-7.0, 7.0), v3 in vec_n::<3>(-5.0, 5.0),
        q4 in vec_n::<4>(-3.0, 3.0), v4 in vec_n::<4>(-5.0, 5.0),
    ) {
        fn check<const N: usize>(c: &SerialChain<f64, N>, q: &SVector<f64, N>, v: &SVector<f64, N>) -> Result<(), TestCaseError> {
            let m = c.mass_matrix(q);
            prop_assert_eq!(m, m.transpose());
            // Positive definite: Cholesky succeeds, with every pivot well away from zero.
            let l = nalgebra::Cholesky::new(m).unwrap().unpack();
            let pivot = l.diagonal().map(|d| d * d).min();
            prop_assert!(pivot > 1e-6 * m.diagonal().max(), "pivot {} of M {}", pivot, m);
            let form = 0.5 * v.dot(&(m * v));
            let e = c.kinetic_energy(&ArmState { q: *q, q_dot: *v });
            prop_assert!((form - e).abs() <= 1e-12 * (1.0 + e), "{} vs {}", form, e);
            Ok(())
        }
        check(&spatial([0.0; 3]), &q3, &v3)?;
        check(&planar3(), &q3, &v3)?;
        check(&with_prismatic([0.0; 3]), &q4, &v4)?;
    }

    /// q̇ᵀ (Ṁ − 2C) q̇ = 0 for the bias b = C q̇ (no gravity): q̇ᵀ Ṁ q̇ = 2 q̇ᵀ b, with Ṁ a central
    /// difference of M along q̇ (so independent of how b is computed). The difference's error
    /// is O(h²) ≈ 1e-10 relative with h = 1e-5.
    #[test]
    fn m_dot_minus_two_c_is_skew_along_q_dot(
        q3 in vec_n::<3>(-7.0, 7.0), v3 in vec_n::<3>(-5.0, 5.0),
        q4 in vec_n::<4>(-3.0, 3.0), v4 in vec_n::<4>(-5.0, 5.0),
    ) {
        fn check<const N: usize>(c: &SerialChain<f64, N>, q: &SVector<f64, N>, v: &SVector<f64, N>) -> Result<(), TestCaseError> {
            let h = 1e-5;
            let m_dot = (c.mass_matrix(&(q + v * h)) - c.mass_matrix(&(q - v * h))) / (2.0 * h);
            let lhs = v.dot(&(m_dot * v));
            let rhs = 2.0 * v.dot(&c.bias(q, v));
            let scale = 1.0 + v.dot(&(c.mass_matrix(q) * v)) * (1.0 + v.amax());
            prop_assert!((lhs - rhs).abs() <= 1e-7 * scale, "{} vs {}", lhs, rhs);
            Ok(())
        }
        check(&spatial([0.0; 3]), &q3, &v3)?;
        check(&planar3(), &q3, &v3)?;
        check(&with_prismatic([0.0; 3]), &q4, &v4)?;
    }

    /// RNEA with the forward dynamics' q̈ gives back the torque, with and without gravity.
    #[test]
    fn inverse_dynamics_of_the_forward_dynamics_is_the_torque(
        q3 in vec_n::<3>(-7.0, 7.0), v3 in vec_n::<3>(-5.0, 5.0), t3 in vec_n::<3>(-20.0, 20.0),
        q4 in vec_n::<4>(-3.0, 3.0), v4 in vec_n::<4>(-5.0, 5.0), t4 in vec_n::<4>(-20.0, 20.0),
    ) {
        fn check<const N: usize>(c: &SerialChain<f64, N>, q: &SVector<f64, N>, v: &SVector<f64, N>, tau: &SVector<f64, N>) -> Result<(), TestCaseError> {
            let a = c.acceleration(q, v, tau);
            let back = c.inverse_dynamics(q, v, &a);
            let scale = 1.0 + tau.amax() + c.bias(q, v).amax();
            prop_assert!((back - tau).amax() <= 1e-10 * scale, "{} vs {}", back, tau);
            // And M q̈ + b = τ, with M and b from their own algorithms.
            let lhs = c.mass_matrix(q) * a + c.bias(q, v);
            prop_assert!((lhs - tau).amax() <= 1e-10 * scale);
            Ok(())
        }
        for g in [[0.0; 3], [0.0, 0.0, -G], [1.0, -2.0, -9.0]] {
            check(&spatial(g), &q3, &v3, &t3)?;
            check(&with_prismatic(g), &q4, &v4, &t4)?;
        }
    }

    /// The tip Jacobian against a central difference of the tip position.
    #[test]
    fn jacobian_is_the_derivative_of_the_tip_position(q3 in vec_n::<3>(-7.0, 7.0), q4 in vec_n::<4>(-3.0, 3.0)) {
        fn check<const N: usize>(c: &SerialChain<f64, N>, q: &SVector<f64, N>) -> Result<(), TestCaseError> {
            let h = 1e-6;
            let (_, j) = c.tip_position_jacobian(q);
            for (k, col) in j.column_iter().enumerate() {
                let mut e = SVector::<f64, N>::zeros();
                e[k] = h;
                let fd = (c.tip_position(&(q + e)) - c.tip_position(&(q - e))) / (2.0 * h);
                prop_assert!((fd - col).amax() <= 1e-8, "column {}: {} vs {}", k, fd, col);
            }
            Ok(())
        }
        check(&spatial([0.0; 3]), &q3)?;
        check(&with_prismatic([0.0; 3]), &q4)?;
    }

    /// The paper's arm built as a chain is the closed-form TwoLinkArm: M, the bias C q̇, Γ, J
    /// and one RK4 step, for the paper's parameters and an unequal set.
    #[test]
    fn the_planar_two_link_chain_is_the_closed_form_arm(
        q in vec_n::<2>(-7.0, 7.0), v in vec_n::<2>(-5.0, 5.0), tau in vec_n::<2>(-50.0, 50.0),
    ) {
        for params in [ArmParams::paper(), odd_params()] {
            let arm = TwoLinkArm::new(params).unwrap();
            let chain = SerialChain::planar_two_link(&params).unwrap();
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
            let m = chain.mass_matrix(&q);
            prop_assert!(m.iter().zip(arm.mass_matrix(&q).iter()).all(|(a, b)| close(*a, *b)), "M {}", m);
            let b = chain.bias(&q, &v);
            prop_assert!(b.iter().zip((arm.coriolis(&q, &v) * v).iter()).all(|(a, b)| close(*a, *b)), "b {}", b);
            let (p, j) = chain.tip_position_jacobian(&q);
            let (p2, j2) = arm.position_jacobian(&q);
            prop_assert!(close(p.x, p2.x) && close(p.y, p2.y) && p.z == 0.0);
            prop_assert!(j.fixed_rows::<2>(0).iter().zip(j2.iter()).all(|(a, b)| close(*a, *b)));
            let s = ArmState { q, q_dot: v };
            let (a, b) = (chain.rk4_step(&s, &tau, 1e-3), arm.rk4_step(&s, &tau, 1e-3));
            prop_assert!(a.q.iter().chain(a.q_dot.iter()).zip(b.q.iter().chain(b.q_dot.iter())).all(|(x, y)| close(*x, *y)),
                "{:?} vs {:?}", a, b);
        }
    }

    /// The gravity torque is the gradient of the potential energy (central differences), equals
    /// RNEA at rest, and the bias at rest.
    #[test]
    fn gravity_torque_is_the_gradient_of_the_potential(q3 in vec_n::<3>(-7.0, 7.0), q4 in vec_n::<4>(-3.0, 3.0)) {
        fn check<const N: usize>(c: &SerialChain<f64, N>, q: &SVector<f64, N>) -> Result<(), TestCaseError> {
            let h = 1e-6;
            let g = c.gravity_torque(q);
            for k in 0..N {
                let mut e = SVector::<f64, N>::zeros();
                e[k] = h;
                let fd = (c.potential_energy(&(q + e)) - c.potential_energy(&(q - e))) / (2.0 * h);
                prop_assert!((fd - g[k]).abs() <= 1e-7 * (1.0 + g.amax()), "joint {}: {} vs {}", k, fd, g[k]);
            }
            let z = SVector::zeros();
            prop_assert!((c.inverse_dynamics(q, &z, &z) - g).amax() <= 1e-12 * (1.0 + g.amax()));
            prop_assert!((c.bias(q, &z) - g).amax() <= 1e-12 * (1.0 + g.amax()));
            Ok(())
        }
        check(&spatial([0.0, 0.0, -G]), &q3)?;
        check(&spatial([3.0, -1.0, -8.0]), &q3)?;
        check(&with_prismatic([0.0, 0.0, -G]), &q4)?;
    }
}

// ---------------------------------------------------------------------------------------------
// Hand calculations
// ---------------------------------------------------------------------------------------------

/// A rotated-joint robot whose tip is found by hand: joint 0 about z at the base; joint 1 at
/// (0, 0, 0.5) with rpy (π/2, 0, 0), turning about its local z (the base's −y); joint 2 at
/// (0.4, 0.1, 0) in link 1 with rpy (0, −π/2, 0), turning about its local x; the tip at
/// (0.3, 0.2, 0) in link 2.
#[test]
fn rotated_joints_put_the_tip_where_the_hand_calculation_does() {
    let link = Link::new(1.0, [0.1, 0.0, 0.0], Inertia::diagonal(0.01, 0.01, 0.01));
    let chain = SerialChain::new(ChainSpec::new(
        [
            Joint::revolute(Origin::default(), [0.0, 0.0, 1.0], link),
            Joint::revolute(
                Origin::new([0.0, 0.0, 0.5], [FRAC_PI_2, 0.0, 0.0]),
                [0.0, 0.0, 1.0],
                link,
            ),
            Joint::revolute(
                Origin::new([0.4, 0.1, 0.0], [0.0, -FRAC_PI_2, 0.0]),
                [1.0, 0.0, 0.0],
                link,
            ),
        ],
        [0.3, 0.2, 0.0],
    ))
    .unwrap();
    let tip = |q: [f64; 3]| chain.tip_position(&SVector::from(q));
    // q = 0. Rx(π/2) takes y to z and z to −y, so joint 2 sits at (0, 0, 0.5) + (0.4, 0, 0.1).
    // Ry(−π/2) takes x to z and keeps y; then Rx(π/2) takes that z to −y and y to z: link 2's
    // x axis is −y and its y axis is +z, and the tip is (0.4, 0, 0.6) + 0.3 (−y) + 0.2 (+z).
    assert_relative_eq!(tip([0.0; 3]), Vector3::new(0.4, -0.3, 0.8), epsilon = 1e-15);
    // q0 = π/2 turns everything about z: (x, y, z) → (−y, x, z).
    assert_relative_eq!(
        tip([FRAC_PI_2, 0.0, 0.0]),
        Vector3::new(0.3, 0.4, 0.8),
        epsilon = 1e-15
    );
    // q1 = π/2 turns about the base's −y through (0, 0, 0.5), i.e. by −π/2 about +y:
    // (x, y, z) → (−z, y, x) for the offset (0.4, −0.3, 0.3) of the tip from that point.
    assert_relative_eq!(
        tip([0.0, FRAC_PI_2, 0.0]),
        Vector3::new(-0.3, -0.3, 0.9),
        epsilon = 1e-15
    );
    // q2 = π/2 turns about link 2's x: its y axis goes to its z axis, which is Rx(π/2) Ry(−π/2)
    // z = Rx(π/2) (−x) = −x: the tip is (0.4, 0, 0.6) + 0.3 (−y) + 0.2 (−x).
    assert_relative_eq!(
        tip([0.0, 0.0, FRAC_PI_2]),
        Vector3::new(0.2, -0.3, 0.6),
        epsilon = 1e-15
    );
    // Any q: the product of the homogeneous transforms, with the rotations written out.
    for q in [[0.3, -1.2, 2.0], [-2.5, 0.7, -0.4], [1.0, 2.0, 3.0]] {
        let r1 = rz(q[0]);
        let o2 = r1 * Vector3::new(0.0, 0.0, 0.5);
        let r2 = r1 * rx(FRAC_PI_2) * rz(q[1]);
        let o3 = o2 + r2 * Vector3::new(0.4, 0.1, 0.0);
        let r3 = r2 * ry(-FRAC_PI_2) * rx(q[2]);
        let expected = o3 + r3 * Vector3::new(0.3, 0.2, 0.0);
        assert_relative_eq!(tip(q), expected, epsilon = 1e-14);
    }
}

/// The spatial fixture's tip, with every rpy and the skew axis, against the transform product
/// written here (rpy as Rz Ry Rx, the joint as a rotation about its normalised axis).
#[test]
fn spatial_forward_kinematics_is_the_product_of_the_urdf_transforms() {
    let chain = spatial([0.0; 3]);
    for q in [[0.0, 0.0, 0.0], [0.4, -1.1, 2.2], [-3.0, 2.5, -0.7]] {
        let r1 = rz(q[0]);
        let o1 = Vector3::new(0.0, 0.0, 0.3);
        let r2 = r1 * rpy(FRAC_PI_2, 0.0, 0.0) * rz(q[1]);
        let o2 = o1 + r1 * Vector3::new(0.05, 0.0, 0.2);
        let r3 = r2 * rpy(0.3, -0.4, 0.5) * about(Vector3::new(1.0, 1.0, 0.5), q[2]);
        let o3 = o2 + r2 * Vector3::new(0.4, 0.0, 0.05);
        let expected = o3 + r3 * Vector3::new(0.3, 0.05, 0.0);
        assert_relative_eq!(
            chain.tip_position(&SVector::from(q)),
            expected,
            epsilon = 1e-14
        );
    }
}

/// A single link hinged at the origin, its centre of mass lc along its x axis: holding it
/// against gravity takes m g lc cos q when it swings in a vertical plane about z with gravity
/// along −y, and −m g lc cos q about y with gravity along −z (a positive turn about y lowers x).
/// The payload at the tip adds m_p g l cos q; a slide along a vertical axis needs m g.
#[test]
fn pendulum_gravity_torque_by_hand() {
    let (m, lc, l) = (1.3, 0.4, 0.9);
    let link = Link::new(m, [lc, 0.0, 0.0], Inertia::diagonal(1e-3, 0.02, 0.02));
    let pendulum = |axis: [f64; 3], gravity: [f64; 3]| {
        let mut spec = ChainSpec::new(
            [Joint::revolute(Origin::default(), axis, link)],
            [l, 0.0, 0.0],
        );
        spec.gravity = gravity;
        SerialChain::new(spec).unwrap()
    };
    let about_z = pendulum([0.0, 0.0, 1.0], [0.0, -G, 0.0]);
    let about_y = pendulum([0.0, 1.0, 0.0], [0.0, 0.0, -G]);
    let loaded = about_z.with_tip_payload(0.25).unwrap();
    for q in [0.0, 0.3, 1.2, -2.0, PI] {
        let q1 = SVector::<f64, 1>::new(q);
        assert_relative_eq!(
            about_z.gravity_torque(&q1).x,
            m * G * lc * q.cos(),
            epsilon = 1e-13
        );
        assert_relative_eq!(
            about_y.gravity_torque(&q1).x,
            -m * G * lc * q.cos(),
            epsilon = 1e-13
        );
        assert_relative_eq!(
            loaded.gravity_torque(&q1).x,
            (m * lc + 0.25 * l) * G * q.cos(),
            epsilon = 1e-13
        );
        // Potential m g h with h = lc sin q the height of the centre of mass.
        assert_relative_eq!(
            about_z.potential_energy(&q1),
            m * G * lc * q.sin(),
            epsilon = 1e-13
        );
    }
    // About its pivot the link's inertia is I_zz + m lc² (parallel axes); with the payload,
    // + m_p l².
    let q0 = SVector::<f64, 1>::new(0.7);
    assert_relative_eq!(
        about_z.mass_matrix(&q0).x,
        0.02 + m * lc * lc,
        epsilon = 1e-15
    );
    assert_relative_eq!(
        loaded.mass_matrix(&q0).x,
        0.02 + m * lc * lc + 0.25 * l * l,
        epsilon = 1e-14
    );
    // A vertical slide: M = m, g = m g whatever q, and pushing with 2 m g lifts at g.
    let mut spec = ChainSpec::new(
        [Joint::prismatic(Origin::default(), [0.0, 0.0, 3.0], link)],
        [0.0; 3],
    );
    spec.gravity = [0.0, 0.0, -G];
    let slide = SerialChain::new(spec).unwrap();
    for q in [-1.0, 0.0, 2.5] {
        let q1 = SVector::<f64, 1>::new(q);
        assert_relative_eq!(slide.gravity_torque(&q1).x, m * G, epsilon = 1e-13);
        assert_relative_eq!(slide.mass_matrix(&q1).x, m, epsilon = 1e-15);
        let a = slide.acceleration(&q1, &SVector::zeros(), &SVector::from([2.0 * m * G]));
        assert_relative_eq!(a.x, G, epsilon = 1e-13);
    }
}

/// A payload m_p at the tip adds its kinetic energy ½ m_p |J q̇|² to the arm's: M gains
/// m_p Jᵀ J (J the tip's 3 × N Jacobian). Scaling a link's mass and inertia makes M affine in the
/// factor: M(3) − M(2) = M(2) − M(1).
#[test]
fn payload_and_mass_scaling_change_the_mass_matrix_as_physics_says() {
    let chain = spatial([0.0, 0.0, -G]);
    let loaded = chain.with_tip_payload(0.8).unwrap();
    assert_eq!(loaded.spec().tip_payload, 0.8);
    for q in [[0.3, -0.7, 1.9], [2.0, 1.0, -2.5]] {
        let q = SVector::from(q);
        let j = chain.tip_position_jacobian(&q).1;
        assert_close(
            &loaded.mass_matrix(&q),
            &(chain.mass_matrix(&q) + j.transpose() * j * 0.8),
            1e-13,
            "payload M",
        );
        // Its weight adds Jᵀ (−m_p g) to the gravity torque.
        let extra = j.transpose() * (Vector3::new(0.0, 0.0, G) * 0.8);
        assert_close(
            &loaded.gravity_torque(&q),
            &(chain.gravity_torque(&q) + extra),
            1e-13,
            "payload g",
        );
        for link in 0..3 {
            let m = |f: f64| chain.with_mass_scale(link, f).unwrap().mass_matrix(&q);
            assert_close(&(m(3.0) - m(2.0)), &(m(2.0) - m(1.0)), 1e-13, "scale");
            assert_eq!(m(1.0), chain.mass_matrix(&q));
        }
    }
    // Replacing the payload by zero gives back the unloaded chain, bit for bit.
    assert_eq!(loaded.with_tip_payload(0.0).unwrap(), chain);
    let heavier = chain.with_mass_scale(1, 2.5).unwrap();
    assert_eq!(heavier.spec().joints[1].link.mass, 5.0);
    assert_relative_eq!(
        heavier.spec().joints[1].link.inertia.iyy,
        0.125,
        max_relative = 1e-15
    );
}

// ---------------------------------------------------------------------------------------------
// Integration
// ---------------------------------------------------------------------------------------------

/// With zero torque and no gravity the kinetic energy is a constant of motion; with gravity
/// kinetic plus potential is. Classic RK4 at 1 ms has an energy error per step of order
/// (ω dt)⁵ relative: over 20 s of fast motion through many configurations (20 000 steps at rates
/// up to a few rad/s) that is well below 1e-9 of the kinetic energy without gravity. With
/// gravity the arms fall freely — the triple pendulum is chaotic and whips its last link, the
/// slide falls without end — and the rates are much higher, so the bound is 1e-6 of the largest
/// kinetic energy (measured: 9e-11 free, 3.4e-7 for the triple pendulum). A wrong term in the
/// dynamics (a missing Coriolis term, an inertia in the wrong frame) drifts by order one.
#[test]
fn rk4_conserves_energy() {
    fn run<const N: usize>(c: &SerialChain<f64, N>, q0: [f64; N], v0: [f64; N]) -> (f64, f64) {
        let energy = |s: &ArmState<f64, N>| c.kinetic_energy(s) + c.potential_energy(&s.q);
        let mut s = ArmState {
            q: SVector::from(q0),
            q_dot: SVector::from(v0),
        };
        let e0 = energy(&s);
        let (mut worst, mut ke_max) = (0.0_f64, 0.0_f64);
        for _ in 0..20_000 {
            s = c.rk4_step(&s, &SVector::zeros(), 1e-3);
            worst = worst.max((energy(&s) - e0).abs());
            ke_max = ke_max.max(c.kinetic_energy(&s));
        }
        assert!(s.q.iter().all(|x| x.is_finite()));
        (worst, ke_max)
    }
    let free = [
        run(&spatial([0.0; 3]), [0.3, -0.5, 1.0], [1.5, -2.0, 3.0]),
        run(&planar3(), [0.3, -0.5, 1.0], [1.5, -2.0, 3.0]),
        run(
            &with_prismatic([0.0; 3]),
            [0.3, 0.1, -0.5, 1.0],
            [1.5, 0.2, -2.0, 3.0],
        ),
    ];
    for (worst, ke) in free {
        assert!(worst <= 1e-9 * ke, "free: drift {worst:e} of {ke:e}");
    }
    let heavy = [
        run(&spatial([0.0, 0.0, -G]), [0.3, -0.5, 1.0], [0.0; 3]),
        run(
            &SerialChain::new(planar3_spec([0.0, -G, 0.0])).unwrap(),
            [0.3, -0.5, 1.0],
            [0.0; 3],
        ),
        run(
            &with_prismatic([0.0, 0.0, -G]),
            [0.3, 0.1, -0.5, 1.0],
            [1.0, 0.0, 0.0, 0.0],
        ),
    ];
    for (worst, ke) in heavy {
        assert!(ke > 0.1, "it swings");
        assert!(worst <= 1e-6 * ke, "gravity: drift {worst:e} of {ke:e}");
    }
}

/// The same 3-link chain in f32 and f64 over 20 RK4 steps of 1 ms. Rounding of f32 (ε = 1.2e-7)
/// through one forward dynamics (M's condition number here is below 1e3) leaves q̈ good to about
/// 1e-4 relative; over 20 ms that moves q̇ by under 1e-5 rad/s and q by far less. We allow 1e-6
/// rad and 1e-4 rad/s (with |q̇| ≤ 3 rad/s).
#[test]
fn f32_and_f64_agree() {
    let c64 = SerialChain::<f64, 3>::new(spatial_spec([0.0, 0.0, -G])).unwrap();
    let c32 = SerialChain::<f32, 3>::new(spatial_spec([0.0, 0.0, -G])).unwrap();
    let mut s64 = ArmState {
        q: SVector::from([0.3, -0.5, 1.0]),
        q_dot: SVector::from([1.5, -2.0, 3.0]),
    };
    let mut s32 = ArmState {
        q: s64.q.cast::<f32>(),
        q_dot: s64.q_dot.cast::<f32>(),
    };
    let tau = SVector::<f64, 3>::from([2.0, -1.0, 0.5]);
    let cond = {
        let e = c64.mass_matrix(&s64.q).symmetric_eigenvalues();
        e.max() / e.min()
    };
    assert!(cond < 1e3, "condition {cond}");
    for _ in 0..20 {
        s64 = c64.rk4_step(&s64, &tau, 1e-3);
        s32 = c32.rk4_step(&s32, &tau.cast(), 1e-3);
    }
    let dq = (s32.q.cast::<f64>() - s64.q).amax();
    let dv = (s32.q_dot.cast::<f64>() - s64.q_dot).amax();
    assert!(dq <= 1e-6 && dv <= 1e-4, "dq {dq:e}, dv {dv:e}");
    // f32 FK, M and g stay close too.
    let m = (c32.mass_matrix(&s32.q).cast::<f64>() - c64.mass_matrix(&s32.q.cast())).amax();
    assert!(m <= 1e-5, "M {m:e}");
}

/// The chain's Dynamics is the closed-form arm's: TwoLinkArm through the trait gives the same
/// bits as its inherent methods.
#[test]
fn dynamics_trait_forwards_to_the_closed_form() {
    let arm = TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap();
    let s = ArmState {
        q: Vector2::new(0.3, 1.1),
        q_dot: Vector2::new(-0.4, 2.0),
    };
    let tau = Vector2::new(1.5, -0.5);
    let via_trait = <TwoLinkArm<f64> as Dynamics<f64>>::rk4_step(&arm, &s, &tau, 1e-3);
    assert_eq!(via_trait, arm.rk4_step(&s, &tau, 1e-3));
    assert_eq!(
        Dynamics::acceleration(&arm, &s.q, &s.q_dot, &tau),
        arm.acceleration(&s.q, &s.q_dot, &tau)
    );
    assert_eq!(
        ArmState::<f64>::default(),
        ArmState::at_rest(Vector2::zeros())
    );
}

// ---------------------------------------------------------------------------------------------
// Task space and inverse kinematics
// ---------------------------------------------------------------------------------------------

#[test]
fn task_selects_rows_and_carries_gravity() {
    let chain = spatial([0.0, 0.0, -G]);
    let task = ChainTask::new(chain, [2, 0]).unwrap();
    let q = SVector::from([0.4, -0.3, 1.2]);
    let (p, j) = chain.tip_position_jacobian(&q);
    let (tp, tj) = task.position_jacobian(&q);
    assert_eq!(tp, Vector2::new(p.z, p.x));
    assert_eq!(tj.row(0), j.row(2));
    assert_eq!(tj.row(1), j.row(0));
    assert_eq!(
        Kinematics::gravity_torque(&task, &q),
        chain.gravity_torque(&q)
    );
    assert_eq!(task.axes(), [2, 0]);
    let v = SVector::from([0.1, 0.2, -0.3]);
    assert_eq!(task.output(&q, &v).column(1), tj * v);
}

#[test]
fn ik_reaches_targets_of_a_redundant_planar_arm() {
    let task = ChainTask::new(planar3(), [0, 1]).unwrap();
    let seeds = [
        SVector::from([0.1, 0.5, 0.5]),
        SVector::zeros(), // stretched: singular
        SVector::from([3.0, -2.0, 1.0]),
    ];
    let mut n = 0;
    for r in [0.2, 0.9, 1.7, 2.3, 2.4 - 1e-6] {
        for k in 0..12 {
            let a = f64::from(k) * PI / 6.0 - PI;
            let target = Vector2::new(r * a.cos(), r * a.sin());
            for q0 in &seeds {
                let q = inverse_kinematics(&task, &target, q0).unwrap();
                let err = (task.position(&q) - target).norm();
                assert!(err <= 1e-10, "r {r}, angle {a}: {err:e}");
                n += 1;
            }
        }
    }
    assert_eq!(n, 5 * 12 * 3);
}

#[test]
fn ik_reaches_targets_of_a_spatial_arm() {
    let chain = spatial([0.0, 0.0, -G]);
    let task = ChainTask::new(chain, [0, 1, 2]).unwrap();
    for q_star in [
        [0.3, -0.8, 1.4],
        [-2.0, 0.5, -1.0],
        [1.0, 1.5, 0.2],
        [2.8, -2.0, 2.5],
    ] {
        let q_star = SVector::from(q_star);
        let target = chain.tip_position(&q_star);
        for dq in [[0.3, -0.3, 0.3], [-0.5, 0.4, 0.2]] {
            let q = inverse_kinematics(&task, &target, &(q_star + SVector::from(dq))).unwrap();
            let err = (chain.tip_position(&q) - target).norm();
            assert!(err <= 1e-10, "{err:e}");
        }
    }
    // The full chain is a Kinematics<T, N, 3> itself.
    let target = Vector3::new(0.3, 0.4, 0.6);
    let q = inverse_kinematics(&chain, &target, &SVector::from([0.5, -0.5, 0.5])).unwrap();
    assert!((chain.tip_position(&q) - target).norm() <= 1e-10);
}

#[test]
fn ik_returns_the_seed_bit_for_bit_when_it_is_already_there() {
    let task = ChainTask::new(planar3(), [0, 1]).unwrap();
    let q0 = SVector::from([0.1 + 0.2, -0.7_f64.sqrt(), 1.0 / 3.0]);
    let p = task.position(&q0);
    // 5e-10 m away: inside the 1e-9 m of the seed rule, outside the 1e-10 m of convergence.
    let target = p + Vector2::new(3e-10, -4e-10);
    let q = inverse_kinematics(&task, &target, &q0).unwrap();
    assert_eq!(q.map(f64::to_bits), q0.map(f64::to_bits));
    // 2e-9 m away, it iterates: a different q, within 1e-10 m.
    let target = p + Vector2::new(2e-9, 0.0);
    let q = inverse_kinematics(&task, &target, &q0).unwrap();
    assert_ne!(q, q0);
    assert!((task.position(&q) - target).norm() <= 1e-10);
}

#[test]
fn ik_reports_unreachable_targets() {
    let task = ChainTask::new(planar3(), [0, 1]).unwrap();
    // 3 m away with a 2.4 m reach: the nearest the tip gets is 0.6 m short.
    match inverse_kinematics(
        &task,
        &Vector2::new(0.0, 3.0),
        &SVector::from([0.1, 0.5, 0.5]),
    ) {
        Err(IkError::NoConvergence { residual, .. }) => {
            assert!((residual - 0.6).abs() < 1e-3, "residual {residual}")
        }
        other => panic!("expected NoConvergence, got {other:?}"),
    }
    let chain = spatial([0.0; 3]);
    let far = inverse_kinematics(&chain, &Vector3::new(5.0, 0.0, 0.0), &SVector::zeros());
    assert!(matches!(far, Err(IkError::NoConvergence { .. })), "{far:?}");
    assert!(far.unwrap_err().to_string().contains("did not converge"));
    let nan = inverse_kinematics(&task, &Vector2::new(f64::NAN, 0.0), &SVector::zeros());
    assert_eq!(nan, Err(IkError::NonFinite));
}

/// The generic solver on the closed-form arm agrees with the closed-form inverse kinematics
/// when seeded on the same elbow.
#[test]
fn ik_on_the_two_link_arm_matches_the_closed_form() {
    let arm = TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap();
    for target in [
        Vector2::new(6.3, -6.3),
        Vector2::new(-2.0, 5.0),
        Vector2::new(8.9, 0.1),
    ] {
        let exact = arm
            .inverse_kinematics(&target, sac_plant::Elbow::Positive)
            .unwrap();
        let q = inverse_kinematics(&arm, &target, &Vector2::new(exact.x + 0.2, 0.5)).unwrap();
        assert!((arm.position(&q) - target).norm() <= 1e-10);
        let wrap = |x: f64| (x + PI).rem_euclid(2.0 * PI) - PI;
        assert!(
            wrap(q.x - exact.x).abs() < 1e-8 && (q.y - exact.y).abs() < 1e-8,
            "{q} vs {exact}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Validation
// ---------------------------------------------------------------------------------------------

#[test]
fn bad_parameters_are_rejected_naming_the_joint_and_field() {
    use ChainErrorKind::{NotPositiveDefinite, Repeated, TriangleInequality, ZeroAxis};
    // The kinds a chain's fields share with every parameter error.
    use sac_plant::ParamErrorKind::{Negative, NonFinite, NonPositive, OutOfRange};
    fn err(
        joint: Option<usize>,
        field: &'static str,
        kind: impl Into<ChainErrorKind>,
    ) -> ChainError {
        let kind = kind.into();
        ChainError { joint, field, kind }
    }
    fn e(
        joint: Option<usize>,
        field: &'static str,
        kind: impl Into<ChainErrorKind>,
    ) -> Result<(), ChainError> {
        Err(err(joint, field, kind))
    }
    let ok = spatial_spec::<f64>([0.0; 3]);
    assert!(SerialChain::new(ok).is_ok());
    let mut cases: Vec<(ChainSpec<f64, 3>, Result<(), ChainError>)> = Vec::new();
    let mut case = |edit: &dyn Fn(&mut ChainSpec<f64, 3>), expected| {
        let mut s = ok;
        edit(&mut s);
        cases.push((s, expected));
    };
    case(
        &|s| s.joints[1].link.mass = 0.0,
        e(Some(1), "link.mass", NonPositive),
    );
    case(
        &|s| s.joints[0].link.mass = -2.0,
        e(Some(0), "link.mass", NonPositive),
    );
    case(
        &|s| s.joints[2].link.mass = f64::NAN,
        e(Some(2), "link.mass", NonFinite),
    );
    case(
        &|s| s.joints[2].link.inertia.ixx = -0.002,
        e(Some(2), "link.inertia", NotPositiveDefinite),
    );
    // Products of inertia too large for the moments: det < 0.
    case(
        &|s| s.joints[1].link.inertia.ixy = 0.05,
        e(Some(1), "link.inertia", NotPositiveDefinite),
    );
    // Positive definite, but izz = 0.05 > ixx + iyy = 0.002 + 0.02: no mass distribution.
    case(
        &|s| s.joints[2].link.inertia.izz = 0.05,
        e(Some(2), "link.inertia", TriangleInequality),
    );
    case(
        &|s| s.joints[1].link.inertia.iyz = f64::INFINITY,
        e(Some(1), "link.inertia", NonFinite),
    );
    case(
        &|s| s.joints[0].axis = [0.0; 3],
        e(Some(0), "axis", ZeroAxis),
    );
    case(
        &|s| s.joints[2].axis = [1.0, f64::NAN, 0.0],
        e(Some(2), "axis", NonFinite),
    );
    case(
        &|s| s.joints[1].origin.xyz[2] = f64::INFINITY,
        e(Some(1), "origin.xyz", NonFinite),
    );
    case(
        &|s| s.joints[2].origin.rpy[0] = f64::NAN,
        e(Some(2), "origin.rpy", NonFinite),
    );
    case(
        &|s| s.joints[0].link.com.xyz[1] = f64::NAN,
        e(Some(0), "link.com.xyz", NonFinite),
    );
    case(
        &|s| s.joints[0].link.com.rpy[2] = f64::NEG_INFINITY,
        e(Some(0), "link.com.rpy", NonFinite),
    );
    case(&|s| s.tip = [0.0, f64::NAN, 0.0], e(None, "tip", NonFinite));
    case(
        &|s| s.gravity = [0.0, 0.0, f64::INFINITY],
        e(None, "gravity", NonFinite),
    );
    case(&|s| s.tip_payload = -0.1, e(None, "tip_payload", Negative));
    case(
        &|s| s.tip_payload = f64::NAN,
        e(None, "tip_payload", NonFinite),
    );
    for (spec, expected) in cases {
        assert_eq!(SerialChain::new(spec).map(|_| ()), expected);
    }
    // The triangle inequality's boundary (a thin plate: izz = ixx + iyy) passes.
    let mut plate = ok;
    plate.joints[2].link.inertia = Inertia::diagonal(0.01, 0.02, 0.03);
    assert!(SerialChain::new(plate).is_ok());
    // A point-mass link (zero inertia) is not positive definite; the paper arm with Iz = 0 neither.
    let zero = ArmParams {
        inertia: Some([0.3, 0.0]),
        ..odd_params()
    };
    assert_eq!(
        SerialChain::planar_two_link(&zero).unwrap_err(),
        ChainError {
            joint: Some(1),
            field: "link.inertia",
            kind: NotPositiveDefinite
        }
    );

    let chain = SerialChain::new(ok).unwrap();
    assert_eq!(
        chain.with_tip_payload(-1.0).unwrap_err(),
        err(None, "tip_payload", Negative)
    );
    assert_eq!(
        chain.with_mass_scale(3, 2.0).unwrap_err(),
        err(Some(3), "link", OutOfRange)
    );
    assert_eq!(
        chain.with_mass_scale(1, 0.0).unwrap_err(),
        err(Some(1), "mass_scale", NonPositive)
    );
    assert_eq!(
        chain.with_mass_scale(1, f64::INFINITY).unwrap_err(),
        err(Some(1), "mass_scale", NonFinite)
    );
    assert_eq!(
        chain.with_gravity([f64::NAN, 0.0, 0.0]).unwrap_err(),
        err(None, "gravity", NonFinite)
    );
    assert_eq!(
        ChainTask::new(chain, [0, 0]).unwrap_err(),
        err(None, "axes", Repeated)
    );
    assert_eq!(
        ChainTask::new(chain, [1, 2, 1]).unwrap_err(),
        err(None, "axes", Repeated)
    );
    assert_eq!(
        ChainTask::new(chain, [0, 3]).unwrap_err(),
        err(None, "axes", OutOfRange)
    );

    let msg = err(Some(2), "link.inertia", TriangleInequality).to_string();
    assert!(msg.starts_with("joint 2: `link.inertia`"), "{msg}");
    assert!(msg.contains("triangle inequality"), "{msg}");
    assert_eq!(
        err(None, "tip_payload", Negative).to_string(),
        "`tip_payload` must not be negative"
    );
    // The shared kinds read as a `ParamError` on the field does, after the joint.
    for (error, message) in [
        (
            err(Some(1), "axis", NonFinite),
            "joint 1: `axis` must be finite (got NaN or infinity)",
        ),
        (
            err(Some(0), "link.mass", NonPositive),
            "joint 0: `link.mass` must be greater than zero",
        ),
        (
            err(Some(3), "link", OutOfRange),
            "joint 3: `link` is out of its allowed range",
        ),
        (
            err(None, "axes", Repeated),
            "`axes` selects the same axis twice",
        ),
        (
            err(Some(0), "axis", ZeroAxis),
            "joint 0: `axis` must be a non-zero vector",
        ),
    ] {
        assert_eq!(error.to_string(), message);
    }
}

/// A non-positive-definite M (unreachable for a validated chain) or a NaN state gives NaN
/// accelerations, not a panic.
#[test]
fn non_finite_state_gives_nan_acceleration() {
    let chain = spatial([0.0, 0.0, -G]);
    let a = chain.acceleration(
        &SVector::from([f64::NAN, 0.0, 0.0]),
        &SVector::zeros(),
        &SVector::zeros(),
    );
    assert!(a.iter().all(|x| x.is_nan()));
}
