//! A serial chain of `N` one-degree-of-freedom joints described as URDF describes a robot, and
//! its rigid-body dynamics.
//!
//! * [`ChainSpec`] is the description: for each [`Joint`] its kind, its [`Origin`] in the parent
//!   link's frame, its axis and the [`Link`] it moves (mass, centre-of-mass [`Origin`] and
//!   [`Inertia`] about the centre of mass), plus a tip point, a tip payload and the gravity
//!   vector. [`SerialChain::new`] validates it, naming the joint and the field of every fault
//!   ([`ChainError`]).
//! * [`SerialChain`] computes the tip's forward kinematics and position Jacobian, the mass
//!   matrix M(q) by the composite-rigid-body algorithm, the bias b(q, q̇) = C(q, q̇) q̇ + g(q) and the
//!   inverse dynamics by recursive Newton–Euler, the forward dynamics q̈ = M⁻¹ (τ − b) by the
//!   articulated-body algorithm (with the joints' armature, if any), and (through
//!   [`Dynamics`](crate::Dynamics)) the classic RK4 step (Featherstone, *Rigid Body Dynamics
//!   Algorithms*, Springer 2008, ch. 5 for RNEA, ch. 6 for CRBA, ch. 7 for ABA). All three run in
//!   joint-aligned link frames, where each joint moves along its link's z axis; the tests check
//!   ABA against CRBA + RNEA + Cholesky.
//! * [`ChainTask`] selects `P` of the tip's three base-frame coordinates and implements
//!   [`Kinematics<T, N, P>`](crate::Kinematics): the arm as a controller of `sac-adapt` sees it.
//!
//! The conventions (URDF's) and the numerical promises are on [`SerialChain`].

mod algorithms;
mod spatial;
mod task;

pub use task::ChainTask;

use crate::rigid::MassProperties;
use crate::{ArmParams, ParamError, ParamErrorKind, Real};
use core::fmt;
use nalgebra::{Matrix3, Vector3};

/// The pose of a frame in its parent frame, as URDF's `<origin xyz=".." rpy=".."/>`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Origin<T> {
    /// Translation \[m\] of the frame's origin, in the parent frame.
    pub xyz: [T; 3],
    /// Fixed-axis roll, pitch, yaw \[rad\]: the rotation is R = Rz(yaw) Ry(pitch) Rx(roll).
    pub rpy: [T; 3],
}

impl<T: Real> Origin<T> {
    /// The pose with translation `xyz` and roll-pitch-yaw `rpy`.
    pub fn new(xyz: [T; 3], rpy: [T; 3]) -> Self {
        Self { xyz, rpy }
    }

    /// A pure translation.
    pub fn translation(xyz: [T; 3]) -> Self {
        Self::new(xyz, [T::zero(); 3])
    }

    /// The rotation R = Rz(yaw) Ry(pitch) Rx(roll): its columns are the frame's axes in the
    /// parent frame.
    pub fn rotation(&self) -> Matrix3<T> {
        let [roll, pitch, yaw] = self.rpy;
        let (sr, cr) = roll.sincos();
        let (sp, cp) = pitch.sincos();
        let (sy, cy) = yaw.sincos();
        Matrix3::new(
            cy * cp,
            cy * sp * sr - sy * cr,
            cy * sp * cr + sy * sr,
            sy * cp,
            sy * sp * sr + cy * cr,
            sy * sp * cr - cy * sr,
            -sp,
            cp * sr,
            cp * cr,
        )
    }
}

/// A rigid body's inertia tensor about its centre of mass \[kg m²\], in the centre-of-mass frame:
/// URDF's `<inertia ixx ixy ixz iyy iyz izz/>`, the six independent entries of the symmetric
/// matrix `[[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Inertia<T> {
    /// I_xx.
    pub ixx: T,
    /// I_xy.
    pub ixy: T,
    /// I_xz.
    pub ixz: T,
    /// I_yy.
    pub iyy: T,
    /// I_yz.
    pub iyz: T,
    /// I_zz.
    pub izz: T,
}

impl<T: Real> Inertia<T> {
    /// Principal moments along the frame's axes (no products of inertia).
    pub fn diagonal(ixx: T, iyy: T, izz: T) -> Self {
        let z = T::zero();
        Self {
            ixx,
            ixy: z,
            ixz: z,
            iyy,
            iyz: z,
            izz,
        }
    }

    /// The symmetric 3×3 matrix.
    pub fn matrix(&self) -> Matrix3<T> {
        Matrix3::new(
            self.ixx, self.ixy, self.ixz, self.ixy, self.iyy, self.iyz, self.ixz, self.iyz,
            self.izz,
        )
    }

    /// Every entry times `factor`.
    pub fn scaled(&self, factor: T) -> Self {
        Self {
            ixx: self.ixx * factor,
            ixy: self.ixy * factor,
            ixz: self.ixz * factor,
            iyy: self.iyy * factor,
            iyz: self.iyz * factor,
            izz: self.izz * factor,
        }
    }

    fn entries(&self) -> [T; 6] {
        [self.ixx, self.ixy, self.ixz, self.iyy, self.iyz, self.izz]
    }
}

/// The rigid body a joint moves: URDF's `<inertial>`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Link<T> {
    /// Mass \[kg\], > 0.
    pub mass: T,
    /// Pose of the centre-of-mass frame in the link frame: `xyz` is the centre of mass, `rpy`
    /// orients the frame in which [`inertia`](Self::inertia) is given.
    pub com: Origin<T>,
    /// Inertia about the centre of mass, in the centre-of-mass frame: symmetric positive
    /// definite, and its principal moments satisfy the triangle inequality (each at most the sum
    /// of the other two, to a relative tolerance of [`SerialChain::TRIANGLE_TOLERANCE`]) — the
    /// condition for a real mass distribution to have it.
    pub inertia: Inertia<T>,
}

impl<T: Real> Link<T> {
    /// A link of mass `mass` with its centre of mass at `com_xyz` and inertia `inertia` in axes
    /// parallel to the link frame's.
    pub fn new(mass: T, com_xyz: [T; 3], inertia: Inertia<T>) -> Self {
        Self {
            mass,
            com: Origin::translation(com_xyz),
            inertia,
        }
    }
}

/// How a joint moves its link.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum JointKind {
    /// Rotation by q \[rad\] about the axis.
    #[default]
    Revolute,
    /// Translation by q \[m\] along the axis.
    Prismatic,
}

/// One joint of the chain and the link it moves: URDF's `<joint>` with its child `<link>`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Joint<T> {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Pose of the joint frame in the parent link's frame.
    pub origin: Origin<T>,
    /// The joint axis in the joint frame; any finite non-zero vector (it is normalised).
    pub axis: [T; 3],
    /// The child link.
    pub link: Link<T>,
}

impl<T: Real> Joint<T> {
    /// A revolute joint.
    pub fn revolute(origin: Origin<T>, axis: [T; 3], link: Link<T>) -> Self {
        Self {
            kind: JointKind::Revolute,
            origin,
            axis,
            link,
        }
    }

    /// A prismatic joint.
    pub fn prismatic(origin: Origin<T>, axis: [T; 3], link: Link<T>) -> Self {
        Self {
            kind: JointKind::Prismatic,
            origin,
            axis,
            link,
        }
    }
}

/// The description of a serial chain of `N` joints (validated by [`SerialChain::new`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(bound(
        serialize = "T: serde::Serialize, [Joint<T>; N]: serde::Serialize",
        deserialize = "T: serde::Deserialize<'de>, [Joint<T>; N]: serde::Deserialize<'de>"
    ))
)]
pub struct ChainSpec<T, const N: usize> {
    /// The joints from the base outwards; joint 0's origin is given in the base frame.
    pub joints: [Joint<T>; N],
    /// The tip point (the end-effector) in the last link's frame \[m\].
    pub tip: [T; 3],
    /// A point mass carried at the tip \[kg\], ≥ 0 (0: none).
    pub tip_payload: T,
    /// The gravity acceleration in the base frame \[m/s²\], e.g. `[0, 0, -9.81]` for a base whose z
    /// axis points up; zero for an arm in a horizontal plane.
    pub gravity: [T; 3],
}

impl<T: Real, const N: usize> ChainSpec<T, N> {
    /// The chain of `joints` with its tip at `tip`, no payload and no gravity.
    pub fn new(joints: [Joint<T>; N], tip: [T; 3]) -> Self {
        Self {
            joints,
            tip,
            tip_payload: T::zero(),
            gravity: [T::zero(); 3],
        }
    }
}

/// What is wrong with a [`ChainSpec`] or a [`ChainTask`]'s axes: one of the kinds every
/// parameter error shares ([`ParamErrorKind`]: not finite, not positive, negative, out of
/// range), or a fault only a chain has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ChainErrorKind {
    /// A fault any parameter may have; `OutOfRange` is an index (a link, a task axis) out of
    /// range.
    Param(ParamErrorKind),
    /// The joint axis is zero (or too small to normalise).
    ZeroAxis,
    /// The inertia matrix is not positive definite.
    NotPositiveDefinite,
    /// A principal moment of inertia exceeds the sum of the other two.
    TriangleInequality,
    /// A task axis is selected twice.
    Repeated,
}

impl From<ParamErrorKind> for ChainErrorKind {
    fn from(kind: ParamErrorKind) -> Self {
        Self::Param(kind)
    }
}

/// A chain parameter that failed validation: which joint (and its link), which field, and why.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ChainError {
    /// The joint (0-based) whose field, or whose link's field, is wrong; `None` for the chain's
    /// own fields (`tip`, `tip_payload`, `gravity`, `axes`).
    pub joint: Option<usize>,
    /// The field, spelled as in [`ChainSpec`]: `origin.xyz`, `origin.rpy`, `axis`, `link.mass`,
    /// `link.com.xyz`, `link.com.rpy`, `link.inertia`, `mass_scale`, `link`, `tip`,
    /// `tip_payload`, `gravity`, `axes`.
    pub field: &'static str,
    /// What is wrong with it.
    pub kind: ChainErrorKind,
}

impl ChainError {
    fn joint(joint: usize, field: &'static str, kind: impl Into<ChainErrorKind>) -> Self {
        Self {
            joint: Some(joint),
            field,
            kind: kind.into(),
        }
    }

    fn chain(field: &'static str, kind: impl Into<ChainErrorKind>) -> Self {
        Self {
            joint: None,
            field,
            kind: kind.into(),
        }
    }
}

impl fmt::Display for ChainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(j) = self.joint {
            write!(f, "joint {j}: ")?;
        }
        let n = self.field;
        match self.kind {
            // The same words as a `ParamError` about the field.
            ChainErrorKind::Param(kind) => write!(f, "{}", ParamError::new(kind, n)),
            ChainErrorKind::ZeroAxis => write!(f, "`{n}` must be a non-zero vector"),
            ChainErrorKind::NotPositiveDefinite => write!(f, "`{n}` is not positive definite"),
            ChainErrorKind::TriangleInequality => write!(
                f,
                "`{n}` violates the triangle inequality: a principal moment exceeds the sum of the other two"
            ),
            ChainErrorKind::Repeated => write!(f, "`{n}` selects the same axis twice"),
        }
    }
}

impl core::error::Error for ChainError {}

/// A link as the algorithms use it: validated, in the link frame, the payload merged into the
/// last one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Body<T: Real> {
    pub(crate) kind: JointKind,
    /// Rotation of the joint frame in the parent frame (the origin's rpy).
    pub(crate) rot: Matrix3<T>,
    /// Translation of the joint frame in the parent frame (the origin's xyz).
    pub(crate) pos: Vector3<T>,
    /// Unit joint axis in the joint frame.
    pub(crate) axis: Vector3<T>,
    /// Mass \[kg\].
    pub(crate) mass: T,
    /// Centre of mass in the link frame.
    pub(crate) com: Vector3<T>,
    /// Inertia about the centre of mass, in the link frame's axes.
    pub(crate) inertia: Matrix3<T>,
}

impl<T: Real> Default for Body<T> {
    fn default() -> Self {
        Self {
            kind: JointKind::Revolute,
            rot: Matrix3::identity(),
            pos: Vector3::zeros(),
            axis: Vector3::z(),
            mass: T::zero(),
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }
}

/// A validated serial chain of `N` one-degree-of-freedom joints, with the algorithms of
/// Featherstone, *Rigid Body Dynamics Algorithms* (Springer 2008): recursive Newton–Euler
/// (ch. 5) for the inverse dynamics, the bias and the gravity torque, composite rigid bodies
/// (ch. 6) for the mass matrix, written with 3-D vectors in the base frame.
///
/// Conventions (URDF's): frame i is the frame of link i, the child of joint i (frame "−1" is the
/// base). Joint i's [`Origin`] gives the pose of its joint frame in the parent link's frame with
/// R = Rz(yaw) Ry(pitch) Rx(roll); the joint then rotates about (revolute) or slides along
/// (prismatic) its unit axis, expressed in the joint frame, by q_i, and link i's frame is the
/// joint frame so moved. Link i's centre-of-mass [`Origin`] gives the pose of its inertia frame
/// in link i's frame. The tip is a point of the last link's frame; gravity is a base-frame
/// vector. `no_std`, no allocation, no panics: per-link quantities live in fixed arrays on the
/// stack, and the only trigonometry per evaluation is one [`Real::sincos`] per revolute joint,
/// so `f32` results are bit-identical on the host and on a Cortex-M4F.
///
/// ```
/// use nalgebra::Vector3;
/// use sac_plant::{ArmState, ChainSpec, Dynamics, Inertia, Joint, Link, Origin, SerialChain};
///
/// // A pendulum: one revolute joint about y, a 1 kg link with its centre of mass 0.5 m down x.
/// let link = Link::new(1.0, [0.5, 0.0, 0.0], Inertia::diagonal(1e-3, 0.02, 0.02));
/// let mut spec = ChainSpec::new([Joint::revolute(Origin::default(), [0.0, 1.0, 0.0], link)], [1.0, 0.0, 0.0]);
/// spec.gravity = [0.0, 0.0, -9.81];
/// let chain = SerialChain::new(spec).unwrap();
/// let q = nalgebra::SVector::<f64, 1>::new(0.0);
/// // Holding the link horizontal takes m g lc; about +y the weight (along −z) at +x pulls q up
/// // (a rotation about +y takes +x towards −z), so the holding torque is −m g lc.
/// assert!((chain.gravity_torque(&q).x + 9.81 * 0.5).abs() < 1e-12);
/// assert_eq!(chain.tip_position(&q), Vector3::new(1.0, 0.0, 0.0));
/// let s = chain.rk4_step(&ArmState::at_rest(q), &nalgebra::SVector::<f64, 1>::zeros(), 1e-3);
/// assert!(s.q_dot.x > 0.0); // it falls: x down towards −z is a positive rotation about +y
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SerialChain<T: Real, const N: usize> {
    spec: ChainSpec<T, N>,
    bodies: [Body<T>; N],
    /// The links in joint-aligned frames, for the dynamics (see `spatial`).
    locals: [spatial::Local<T>; N],
    tip: Vector3<T>,
    gravity: Vector3<T>,
}

fn finite_all<T: Real>(values: &[T]) -> bool {
    values.iter().all(|v| v.finite())
}

/// Positive definiteness of a symmetric 3×3 matrix by Sylvester's criterion (leading minors);
/// NaN fails.
fn positive_definite<T: Real>(m: &Matrix3<T>) -> bool {
    let minor2 = m.m11 * m.m22 - m.m12 * m.m21;
    m.m11 > T::zero() && minor2 > T::zero() && m.determinant() > T::zero()
}

impl<T: Real, const N: usize> SerialChain<T, N> {
    /// Relative tolerance of the triangle inequality of the principal moments: a moment may
    /// exceed the sum of the other two by this fraction of the trace, so that a body on the
    /// boundary (a thin plate, whose normal moment is exactly the sum of the other two) passes
    /// despite rounding.
    pub const TRIANGLE_TOLERANCE: f64 = 1e-9;

    /// Validates `spec` (naming the joint and field of the first fault, [`ChainError`]) and
    /// prepares it for the algorithms.
    ///
    /// Checked, joint by joint, then the chain's own fields: every value finite; each axis
    /// non-zero (it is normalised); each link's mass > 0; each inertia positive definite and
    /// satisfying the triangle inequality of its principal moments; `tip_payload` ≥ 0. The
    /// triangle inequality is checked as positive semi-definiteness of the body's second moment
    /// of mass Σ = ½ tr(I) E − I (whose eigenvalues are ½ (λ_b + λ_c − λ_a)): Σ + ε tr(I) E must
    /// be positive definite, ε = [`TRIANGLE_TOLERANCE`](Self::TRIANGLE_TOLERANCE).
    pub fn new(spec: ChainSpec<T, N>) -> Result<Self, ChainError> {
        use ChainErrorKind::{NotPositiveDefinite, TriangleInequality, ZeroAxis};
        use ParamErrorKind::{Negative, NonFinite, NonPositive};
        let mut bodies = [Body::default(); N];
        for (i, (joint, body)) in spec.joints.iter().zip(bodies.iter_mut()).enumerate() {
            let err = |field, kind: ChainErrorKind| ChainError::joint(i, field, kind);
            let check_finite = |field, values: &[T]| {
                if finite_all(values) {
                    Ok(())
                } else {
                    Err(err(field, NonFinite.into()))
                }
            };
            check_finite("origin.xyz", &joint.origin.xyz)?;
            check_finite("origin.rpy", &joint.origin.rpy)?;
            check_finite("axis", &joint.axis)?;
            let link = &joint.link;
            check_finite("link.mass", &[link.mass])?;
            check_finite("link.com.xyz", &link.com.xyz)?;
            check_finite("link.com.rpy", &link.com.rpy)?;
            check_finite("link.inertia", &link.inertia.entries())?;
            let axis = Vector3::from(joint.axis);
            let norm = axis.norm();
            if !(norm > T::zero() && norm.finite()) {
                return Err(err("axis", ZeroAxis));
            }
            if !(link.mass > T::zero()) {
                return Err(err("link.mass", NonPositive.into()));
            }
            let inertia = link.inertia.matrix();
            if !positive_definite(&inertia) {
                return Err(err("link.inertia", NotPositiveDefinite));
            }
            let trace = inertia.trace();
            let second_moment = Matrix3::from_diagonal_element(
                T::of(0.5) * trace + T::of(Self::TRIANGLE_TOLERANCE) * trace,
            ) - inertia;
            if !positive_definite(&second_moment) {
                return Err(err("link.inertia", TriangleInequality));
            }
            let com_rot = link.com.rotation();
            *body = Body {
                kind: joint.kind,
                rot: joint.origin.rotation(),
                pos: Vector3::from(joint.origin.xyz),
                axis: axis / norm,
                mass: link.mass,
                com: Vector3::from(link.com.xyz),
                inertia: com_rot * inertia * com_rot.transpose(),
            };
        }
        if !finite_all(&spec.tip) {
            return Err(ChainError::chain("tip", NonFinite));
        }
        if !finite_all(&spec.gravity) {
            return Err(ChainError::chain("gravity", NonFinite));
        }
        if !spec.tip_payload.finite() {
            return Err(ChainError::chain("tip_payload", NonFinite));
        }
        if spec.tip_payload < T::zero() {
            return Err(ChainError::chain("tip_payload", Negative));
        }
        let tip = Vector3::from(spec.tip);
        // A zero payload leaves the last link's bits untouched.
        if let Some(last) = bodies.last_mut().filter(|_| spec.tip_payload > T::zero()) {
            let own = MassProperties::new(last.mass, last.com, last.inertia);
            let merged = own.merge(&MassProperties::point(spec.tip_payload, tip));
            *last = Body {
                mass: merged.mass,
                com: merged.com,
                inertia: merged.inertia,
                ..*last
            };
        }
        Ok(Self {
            spec,
            locals: spatial::locals(&bodies),
            bodies,
            tip,
            gravity: Vector3::from(spec.gravity),
        })
    }

    /// The description the chain was built from.
    pub fn spec(&self) -> &ChainSpec<T, N> {
        &self.spec
    }

    /// The tip point in the last link's frame \[m\].
    pub fn tip(&self) -> Vector3<T> {
        self.tip
    }

    /// The gravity acceleration in the base frame \[m/s²\].
    pub fn gravity(&self) -> Vector3<T> {
        self.gravity
    }

    /// The same chain carrying a point mass `mass` \[kg\] at its tip point (replacing any payload
    /// it carried; 0 removes it). The algorithms merge it into the last link (mass, centre of
    /// mass, and inertia about the new centre of mass by the parallel-axis theorem).
    pub fn with_tip_payload(&self, mass: T) -> Result<Self, ChainError> {
        Self::new(ChainSpec {
            tip_payload: mass,
            ..self.spec
        })
    }

    /// The same chain with link `link`'s mass and inertia multiplied by `factor` (> 0): the same
    /// shape and centre of mass, `factor` times as dense. A `link` ≥ N is an `OutOfRange` error
    /// on `link`; a bad factor names `mass_scale`. The tip payload is not scaled.
    pub fn with_mass_scale(&self, link: usize, factor: T) -> Result<Self, ChainError> {
        if !factor.finite() {
            return Err(ChainError::joint(
                link,
                "mass_scale",
                ParamErrorKind::NonFinite,
            ));
        }
        if !(factor > T::zero()) {
            return Err(ChainError::joint(
                link,
                "mass_scale",
                ParamErrorKind::NonPositive,
            ));
        }
        let mut spec = self.spec;
        let joint = spec.joints.get_mut(link).ok_or(ChainError::joint(
            link,
            "link",
            ParamErrorKind::OutOfRange,
        ))?;
        joint.link.mass *= factor;
        joint.link.inertia = joint.link.inertia.scaled(factor);
        Self::new(spec)
    }

    /// The same chain in a different gravity field \[m/s², base frame\].
    pub fn with_gravity(&self, gravity: [T; 3]) -> Result<Self, ChainError> {
        Self::new(ChainSpec {
            gravity,
            ..self.spec
        })
    }
}

impl<T: Real> SerialChain<T, 2> {
    /// The paper's two-link planar arm ([`TwoLinkArm`](crate::TwoLinkArm), docs/model.md §1) as
    /// a chain: two revolute joints about z, joint 2 at (l1, 0, 0) in link 1's frame, link i's
    /// centre of mass at (lc_i, 0, 0), the tip at (l2, 0, 0), no gravity (the arm moves in the
    /// horizontal plane).
    ///
    /// Link i's inertia is that of a thin rod along x: izz = Iz_i (eq. 7 or the given value),
    /// iyy = izz and ixx = izz / 1000 (any ixx > 0 with iyy = izz satisfies the triangle
    /// inequality; motion about z alone sees only izz). `Iz_i = 0`, which the closed form accepts,
    /// is not a positive-definite inertia: it is rejected (`link.inertia`). The closed form's own
    /// checks (lc_i ≤ l_i) are not applied.
    pub fn planar_two_link(params: &ArmParams<T>) -> Result<Self, ChainError> {
        let [l1, l2] = params.length;
        let [m1, m2] = params.mass;
        let [lc1, lc2] = params.com;
        let [iz1, iz2] = params.inertia_or_rod();
        let z = T::zero();
        let link = |m: T, lc: T, iz: T| {
            Link::new(m, [lc, z, z], Inertia::diagonal(iz / T::of(1000.0), iz, iz))
        };
        let axis = [z, z, T::one()];
        Self::new(ChainSpec::new(
            [
                Joint::revolute(Origin::default(), axis, link(m1, lc1, iz1)),
                Joint::revolute(Origin::translation([l1, z, z]), axis, link(m2, lc2, iz2)),
            ],
            [l2, z, z],
        ))
    }
}
