//! The plant of the paper: a two-link planar arm moving in the horizontal plane (docs/model.md
//! §1–2).
//!
//! ```text
//! M(q) q̈ + C(q, q̇) q̇ = τ                                   (eq. 1; gravity neglected)
//! y = [Γ(q); J(q) q̇] ∈ R⁴                                    (eqs. 8–10)
//! ```
//!
//! * [`TwoLinkArm`] holds validated [`ArmParams`] and gives [`M(q)`](TwoLinkArm::mass_matrix),
//!   [`C(q, q̇)`](TwoLinkArm::coriolis), the closed-form [forward dynamics](TwoLinkArm::acceleration),
//!   [inverse kinematics](TwoLinkArm::inverse_kinematics) and one classic
//!   [RK4 step](TwoLinkArm::rk4_step) with the torque held over the step.
//! * It implements [`Kinematics`] (from `sac-kinematics`, re-exported here), the trait the
//!   controllers use: Γ(q) and J(q), and [`Dynamics`], the trait a simulation integrates.
//! * [`SerialChain<T, N>`](SerialChain) generalises it to any serial chain of `N` revolute or
//!   prismatic joints described as URDF describes one ([`ChainSpec`]): forward kinematics, the
//!   mass matrix by composite rigid bodies, the bias and the inverse dynamics by recursive
//!   Newton–Euler, the gravity torque, the forward dynamics and the RK4 step.
//!   [`SerialChain::planar_two_link`] is the paper's arm as such a chain. [`ChainTask`] picks `P`
//!   of the tip's base-frame coordinates and implements [`Kinematics<T, N, P>`](Kinematics).
//! * [`inverse_kinematics`] solves Γ(q) = target for any [`Kinematics`] by damped least squares
//!   from a seed; [`TwoLinkArm::inverse_kinematics`] is the closed form with an elbow choice.
//! * [`ArmState<T, N>`](ArmState) is the joint state of any of them (two joints by default).
//! * [`PlanarArm`] is the closed-form kinematics of a planar arm of any number of joints (a
//!   redundant three-link arm, for instance): cheaper than a chain where only kinematics is
//!   needed, as on a microcontroller.
//!
//! `#![no_std]`, no allocation, no panics. All trigonometry in the step functions goes through
//! [`Real::sincos`], so `f32` results are bit-identical on the host and on a Cortex-M4F.
//!
//! ```
//! use nalgebra::Vector2;
//! use sac_plant::{ArmParams, ArmState, Channels, Elbow, Kinematics, TwoLinkArm};
//!
//! let arm = TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap();
//! let q = arm.inverse_kinematics(&Vector2::new(6.3, -6.3), Elbow::Positive).unwrap();
//! assert!((arm.position(&q) - Vector2::new(6.3, -6.3)).norm() < 1e-12);
//!
//! // Push the shoulder for 1 ms from rest.
//! let s = arm.rk4_step(&ArmState::at_rest(q), &Vector2::new(1.0, 0.0), 1e-3);
//! assert!(s.q_dot.x > 0.0);
//! let y: Channels<f64> = arm.output(&s.q, &s.q_dot); // [x, y, ẋ, ẏ]
//! assert!(y.column(1).norm() > 0.0); // the tip moves
//! ```
//!
//! # Features
//!
//! * `serde`: `Serialize` and `Deserialize` on the arm descriptions and options a user writes
//!   in a file — [`ArmParams`], [`Elbow`] (`"positive"` / `"negative"`), [`ChainSpec`] with its
//!   [`Joint`], [`JointKind`] (`"revolute"` / `"prismatic"`), [`Link`], [`Origin`] and
//!   [`Inertia`], [`JointTerms`] and [`IkOptions`] — and on [`ArmState`], a snapshot of the joint
//!   state. Not on the built models ([`TwoLinkArm`], [`SerialChain`], [`PlanarArm`]): build one
//!   from its description, which validates it. It turns on nalgebra's `serde-serialize-no-std`
//!   and the `serde` features of `sac-scalar` and `sac-kinematics`.
//! * `defmt`: `defmt::Format` on the errors — [`ChainError`], [`ChainErrorKind`], [`IkError`],
//!   [`Unreachable`], and `sac-scalar`'s [`ParamError`] — and on [`ArmState`], with nalgebra's
//!   `defmt`.
#![no_std]
#![deny(missing_docs)]

use core::fmt;
mod chain;
mod dynamics;
mod ik;
pub mod joints;
mod planar;
pub mod rigid;

pub use chain::{
    ChainError, ChainErrorKind, ChainSpec, ChainTask, Inertia, Joint, JointKind, Link, Origin,
    SerialChain,
};
pub use dynamics::Dynamics;
pub use ik::{IkError, IkOptions, inverse_kinematics, inverse_kinematics_with};
pub use joints::{JointPlant, JointTerms, RigidBody};
use nalgebra::{Matrix2, SVector, Vector2};
pub use planar::PlanarArm;
pub use sac_kinematics::{Channels, Kinematics};
pub use sac_scalar::{ParamError, ParamErrorKind, Real};
use sac_scalar::{check_each, check_non_negative, check_positive};

/// Physical parameters of the two-link arm (SI units). Index 0 is link 1 (shoulder), 1 is link 2.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ArmParams<T> {
    /// Link masses m_i \[kg\], > 0.
    pub mass: [T; 2],
    /// Link lengths l_i \[m\], > 0.
    pub length: [T; 2],
    /// Distance from joint i to link i's centre of mass, lc_i \[m\], in [0, l_i].
    pub com: [T; 2],
    /// Link inertias about their centres of mass Iz_i \[kg m²\], ≥ 0. `None` means uniform rods:
    /// m_i l_i² / 12 (eq. 7, docs/model.md §1).
    pub inertia: Option<[T; 2]>,
}

impl<T: Real> ArmParams<T> {
    /// The paper's arm: m = 1.5075 kg, l = 4.5 m, lc = 2.25 m for both links, rod inertias.
    pub fn paper() -> Self {
        let m = T::of(1.5075);
        let l = T::of(4.5);
        let lc = T::of(2.25);
        Self {
            mass: [m, m],
            length: [l, l],
            com: [lc, lc],
            inertia: None,
        }
    }

    /// The inertias in use: the given ones, or m_i l_i² / 12.
    pub fn inertia_or_rod(&self) -> [T; 2] {
        let [m1, m2] = self.mass;
        let [l1, l2] = self.length;
        let twelve = T::of(12.0);
        self.inertia
            .unwrap_or([m1 * l1 * l1 / twelve, m2 * l2 * l2 / twelve])
    }

    fn validate(&self) -> Result<(), ParamError> {
        check_each("mass", self.mass, check_positive)?;
        check_each("length", self.length, check_positive)?;
        check_each("com", self.com, check_non_negative)?;
        if let Some(i) = self.inertia {
            check_each("inertia", i, check_non_negative)?;
        }
        for (c, l) in self.com.into_iter().zip(self.length) {
            if c > l {
                return Err(ParamError::OutOfRange("com"));
            }
        }
        Ok(())
    }
}

/// Which way the elbow bends: the sign of q2. With the `serde` feature it reads and writes as
/// `"positive"` / `"negative"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Elbow {
    /// q2 ≥ 0.
    Positive,
    /// q2 ≤ 0.
    Negative,
}

/// Joint positions and velocities of an arm of `N` joints (the paper's two by default, so
/// `ArmState<T>` is the two-link arm's state).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ArmState<T: Real, const N: usize = 2> {
    /// Joint positions q: angles \[rad\] for revolute joints, displacements \[m\] for prismatic.
    pub q: SVector<T, N>,
    /// Joint velocities q̇ \[rad/s\] or \[m/s\].
    pub q_dot: SVector<T, N>,
}

/// At rest at q = 0.
impl<T: Real, const N: usize> Default for ArmState<T, N> {
    fn default() -> Self {
        Self::at_rest(SVector::zeros())
    }
}

impl<T: Real, const N: usize> ArmState<T, N> {
    /// The arm at rest at `q`.
    pub fn at_rest(q: SVector<T, N>) -> Self {
        Self {
            q,
            q_dot: SVector::zeros(),
        }
    }
}

/// A Cartesian point the arm cannot reach.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Unreachable {
    /// Distance of the point from the shoulder \[m\].
    pub distance: f64,
    /// Smallest reachable distance |l1 − l2| \[m\].
    pub min_reach: f64,
    /// Largest reachable distance l1 + l2 \[m\].
    pub max_reach: f64,
}

impl fmt::Display for Unreachable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "point at {:.4} m from the shoulder is unreachable: the arm reaches {:.4} m to {:.4} m",
            self.distance, self.min_reach, self.max_reach
        )
    }
}

impl core::error::Error for Unreachable {}

/// The two-link planar arm of docs/model.md §1, with validated parameters.
///
/// The mass matrix is written with three constants computed once:
/// `M11 = a + 2b cos q2`, `M12 = d + b cos q2`, `M22 = d`, with
/// `a = m1 lc1² + m2 (l1² + lc2²) + Iz1 + Iz2`, `b = m2 l1 lc2`, `d = m2 lc2² + Iz2` (eqs. 2–5, 7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLinkArm<T: Real> {
    params: ArmParams<T>,
    a: T,
    b: T,
    d: T,
}

impl<T: Real> TwoLinkArm<T> {
    /// Validates the parameters (every field named on error) and precomputes the constants.
    ///
    /// M(q) must be positive definite at every q: with M22 = d and
    /// det M = d (a − d) − b² cos² q2, that is d > 0 and d (a − d) > b². It fails only when
    /// inertias and centre-of-mass distances are zero together (a massless link's worth of
    /// inertia), and names `inertia`.
    pub fn new(params: ArmParams<T>) -> Result<Self, ParamError> {
        params.validate()?;
        let [m1, m2] = params.mass;
        let [l1, _] = params.length;
        let [lc1, lc2] = params.com;
        let [i1, i2] = params.inertia_or_rod();
        let arm = Self {
            params,
            a: m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2) + i1 + i2,
            b: m2 * l1 * lc2,
            d: m2 * lc2 * lc2 + i2,
        };
        // Written so that NaN (an overflowed product) fails too.
        if !(arm.d > T::zero() && arm.d * (arm.a - arm.d) > arm.b * arm.b) {
            return Err(ParamError::OutOfRange("inertia"));
        }
        Ok(arm)
    }

    /// The parameters the arm was built with.
    pub fn params(&self) -> &ArmParams<T> {
        &self.params
    }

    /// The mass matrix M(q) (eqs. 2–5); it depends on q2 only.
    pub fn mass_matrix(&self, q: &Vector2<T>) -> Matrix2<T> {
        let (_, c2) = q.y.sincos();
        self.mass_matrix_cos(c2)
    }

    fn mass_matrix_cos(&self, c2: T) -> Matrix2<T> {
        let two = T::of(2.0);
        let m12 = self.d + self.b * c2;
        Matrix2::new(self.a + two * self.b * c2, m12, m12, self.d)
    }

    /// The Coriolis and centrifugal matrix C(q, q̇) (eq. 6), the factorisation for which
    /// Ṁ − 2C is skew-symmetric.
    pub fn coriolis(&self, q: &Vector2<T>, q_dot: &Vector2<T>) -> Matrix2<T> {
        let (s2, _) = q.y.sincos();
        Self::coriolis_sin(self.b * s2, q_dot)
    }

    fn coriolis_sin(h: T, q_dot: &Vector2<T>) -> Matrix2<T> {
        Matrix2::new(
            -h * q_dot.y,
            -h * (q_dot.x + q_dot.y),
            h * q_dot.x,
            T::zero(),
        )
    }

    /// Forward dynamics q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇), with the closed-form 2×2 inverse.
    ///
    /// M is positive definite for valid parameters, so its determinant never vanishes.
    pub fn acceleration(&self, q: &Vector2<T>, q_dot: &Vector2<T>, tau: &Vector2<T>) -> Vector2<T> {
        let (s2, c2) = q.y.sincos();
        let m = self.mass_matrix_cos(c2);
        let rhs = tau - Self::coriolis_sin(self.b * s2, q_dot) * q_dot;
        let det = m.m11 * m.m22 - m.m12 * m.m21;
        Vector2::new(m.m22 * rhs.x - m.m12 * rhs.y, m.m11 * rhs.y - m.m21 * rhs.x) / det
    }

    /// Kinetic energy ½ q̇ᵀ M(q) q̇ \[J\] (the arm moves in the horizontal plane: no potential).
    pub fn kinetic_energy(&self, s: &ArmState<T>) -> T {
        T::of(0.5) * s.q_dot.dot(&(self.mass_matrix(&s.q) * s.q_dot))
    }

    /// One classic fourth-order Runge–Kutta step of length `dt` with `tau` held constant.
    pub fn rk4_step(&self, s: &ArmState<T>, tau: &Vector2<T>, dt: T) -> ArmState<T> {
        dynamics::rk4(s, dt, |q, qd| self.acceleration(q, qd, tau))
    }

    /// Joint angles that put the end-effector at `p`, with the elbow bent as `elbow` says.
    ///
    /// A point outside the annulus |l1 − l2| ≤ |p| ≤ l1 + l2 is an [`Unreachable`] error.
    pub fn inverse_kinematics(
        &self,
        p: &Vector2<T>,
        elbow: Elbow,
    ) -> Result<Vector2<T>, Unreachable> {
        let [l1, l2] = self.params.length;
        let r2 = p.norm_squared();
        let cos_q2 = (r2 - l1 * l1 - l2 * l2) / (T::of(2.0) * l1 * l2);
        let unreachable = || Unreachable {
            distance: r2.sqrt().as_f64(),
            min_reach: (l1 - l2).abs().as_f64(),
            max_reach: (l1 + l2).as_f64(),
        };
        // Written so that NaN (a non-finite point) is unreachable too.
        if !(cos_q2.abs() <= T::one()) {
            return Err(unreachable());
        }
        let mut q2 = cos_q2.acos();
        if elbow == Elbow::Negative {
            q2 = -q2;
        }
        let (s2, c2) = q2.sincos();
        let q1 = p.y.atan2(p.x) - (l2 * s2).atan2(l1 + l2 * c2);
        Ok(Vector2::new(q1, q2))
    }
}

impl<T: Real> Kinematics<T> for TwoLinkArm<T> {
    /// Γ(q) and J(q) from one `sincos` of q1 and one of q1 + q2.
    #[inline(always)]
    fn position_jacobian(&self, q: &Vector2<T>) -> (Vector2<T>, Matrix2<T>) {
        let [l1, l2] = self.params.length;
        let (s1, c1) = q.x.sincos();
        let (s12, c12) = (q.x + q.y).sincos();
        let (x2, y2) = (l2 * c12, l2 * s12);
        let (x, y) = (l1 * c1 + x2, l1 * s1 + y2);
        (Vector2::new(x, y), Matrix2::new(-y, -y2, x, x2))
    }
}
