//! Kinematics and dynamics of a [`SerialChain`]: forward kinematics, recursive Newton–Euler
//! (Featherstone 2008, ch. 5), composite rigid bodies (ch. 6), forward dynamics by the
//! articulated-body algorithm (ch. 7); the dynamics themselves are in `spatial`, in link
//! coordinates.
//!
//! Everything is written with 3-D vectors in the base frame — the spatial algorithms with their
//! spatial vectors unpacked into (angular, linear) pairs — with moments taken about the base
//! frame's origin, so a force transmitted from a link to its parent needs no transformation:
//! only the point a joint's torque is taken about changes.

use super::{JointKind, SerialChain, spatial};
use crate::{ArmState, Dynamics, Kinematics, Real};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Where link i is at q, in the base frame.
#[derive(Clone, Copy, Debug)]
struct Pose<T: Real> {
    kind: JointKind,
    /// Orientation of the link frame (columns: its axes in the base frame).
    rot: Matrix3<T>,
    /// Origin of the link frame: for a revolute joint a point of its axis.
    origin: Vector3<T>,
    /// The joint's unit axis in the base frame.
    axis: Vector3<T>,
}

impl<T: Real> Default for Pose<T> {
    fn default() -> Self {
        Self {
            kind: JointKind::Revolute,
            rot: Matrix3::identity(),
            origin: Vector3::zeros(),
            axis: Vector3::z(),
        }
    }
}

/// Link i's inertial parameters in the base frame.
#[derive(Clone, Copy, Debug, Default)]
struct Inertial<T: Real> {
    mass: T,
    /// Centre of mass.
    com: Vector3<T>,
    /// Inertia about the centre of mass, in base-frame axes.
    inertia: Matrix3<T>,
}

/// The rotation by `angle` about the unit vector `a` (Rodrigues):
/// R = cos θ E + sin θ \[a\]× + (1 − cos θ) a aᵀ.
#[inline]
fn axis_rotation<T: Real>(a: &Vector3<T>, angle: T) -> Matrix3<T> {
    let (s, c) = angle.sincos();
    let k = T::one() - c;
    let (x, y, z) = (a.x, a.y, a.z);
    Matrix3::new(
        c + k * x * x,
        k * x * y - s * z,
        k * x * z + s * y,
        k * y * x + s * z,
        c + k * y * y,
        k * y * z - s * x,
        k * z * x - s * y,
        k * z * y + s * x,
        c + k * z * z,
    )
}

/// The inertia about the origin of a point mass `m` at `d`: m (|d|² E − d dᵀ).
#[cfg(test)]
#[inline]
fn point_inertia<T: Real>(m: T, d: &Vector3<T>) -> Matrix3<T> {
    (Matrix3::from_diagonal_element(d.norm_squared()) - d * d.transpose()) * m
}

/// The torque a joint at `pose` transmits of the wrench (force `f`, moment `n0` about the base
/// origin): the moment about the joint's axis, or the force along it for a prismatic joint.
#[inline]
fn joint_torque<T: Real>(pose: &Pose<T>, f: &Vector3<T>, n0: &Vector3<T>) -> T {
    match pose.kind {
        JointKind::Revolute => pose.axis.dot(&(n0 - pose.origin.cross(f))),
        JointKind::Prismatic => pose.axis.dot(f),
    }
}

impl<T: Real, const N: usize> SerialChain<T, N> {
    /// Every link frame at q, from the base outwards.
    fn poses(&self, q: &SVector<T, N>) -> [Pose<T>; N] {
        let mut poses = [Pose::default(); N];
        let mut rot = Matrix3::identity();
        let mut origin = Vector3::zeros();
        for (pose, (body, &qi)) in poses.iter_mut().zip(self.bodies.iter().zip(q.iter())) {
            // The joint frame, before the joint moves.
            let joint_rot = rot * body.rot;
            let joint_origin = origin + rot * body.pos;
            let axis = joint_rot * body.axis;
            match body.kind {
                JointKind::Revolute => {
                    rot = joint_rot * axis_rotation(&body.axis, qi);
                    origin = joint_origin;
                }
                JointKind::Prismatic => {
                    rot = joint_rot;
                    origin = joint_origin + axis * qi;
                }
            }
            *pose = Pose {
                kind: body.kind,
                rot,
                origin,
                axis,
            };
        }
        poses
    }

    /// The links' masses, centres of mass and inertias at `poses`, in the base frame.
    fn inertials(&self, poses: &[Pose<T>; N]) -> [Inertial<T>; N] {
        let mut out = [Inertial::default(); N];
        for (o, (pose, body)) in out.iter_mut().zip(poses.iter().zip(self.bodies.iter())) {
            *o = Inertial {
                mass: body.mass,
                com: pose.origin + pose.rot * body.com,
                inertia: pose.rot * body.inertia * pose.rot.transpose(),
            };
        }
        out
    }

    fn tip_of(&self, poses: &[Pose<T>; N]) -> Vector3<T> {
        match poses.last() {
            Some(p) => p.origin + p.rot * self.tip,
            None => self.tip,
        }
    }

    /// Each joint's origin in the base frame at `q` \[m\], from the base outwards (with
    /// [`tip_position`](Self::tip_position), the points a drawing of the arm joins).
    pub fn joint_origins(&self, q: &SVector<T, N>) -> [Vector3<T>; N] {
        self.poses(q).map(|p| p.origin)
    }

    /// The tip point's position in the base frame \[m\].
    pub fn tip_position(&self, q: &SVector<T, N>) -> Vector3<T> {
        self.tip_of(&self.poses(q))
    }

    /// The tip point's position p(q) and its Jacobian ∂p/∂q (3 × N): column i is
    /// z_i × (p − o_i) for a revolute joint (axis z_i through o_i), z_i for a prismatic one.
    pub fn tip_position_jacobian(&self, q: &SVector<T, N>) -> (Vector3<T>, SMatrix<T, 3, N>) {
        let poses = self.poses(q);
        let p = self.tip_of(&poses);
        let mut j = SMatrix::<T, 3, N>::zeros();
        for (mut col, pose) in j.column_iter_mut().zip(poses.iter()) {
            col.copy_from(&match pose.kind {
                JointKind::Revolute => pose.axis.cross(&(p - pose.origin)),
                JointKind::Prismatic => pose.axis,
            });
        }
        (p, j)
    }

    /// Recursive Newton–Euler (Featherstone 2008, §5.3): the torques that give the accelerations
    /// `q_ddot` at the velocities `q_dot`, with the base accelerating at `base_accel` (−g puts
    /// gravity in: the fictitious upward acceleration of the base is equivalent to gravity).
    ///
    /// Forward pass: each link's angular velocity ω and acceleration ω̇, and the acceleration of
    /// its frame origin and of its centre of mass. Backward pass: the inertial wrench
    /// (m a_c, I ω̇ + ω × I ω) of each link, summed from the tip inwards (moments about the base
    /// origin), projected on each joint's axis.
    ///
    /// The reference the link-coordinate algorithms (`spatial`) are tested against.
    #[cfg(test)]
    fn rnea_base_frame(
        &self,
        poses: &[Pose<T>; N],
        inertials: &[Inertial<T>; N],
        q_dot: &SVector<T, N>,
        q_ddot: &SVector<T, N>,
        base_accel: Vector3<T>,
    ) -> SVector<T, N> {
        let two = T::of(2.0);
        let (mut w, mut w_dot) = (Vector3::zeros(), Vector3::<T>::zeros());
        // Acceleration of the previous link's frame origin, and that origin.
        let (mut a, mut o_prev) = (base_accel, Vector3::zeros());
        let mut wrenches = [(Vector3::zeros(), Vector3::zeros()); N];
        let rates = q_dot.iter().zip(q_ddot.iter());
        for (((pose, body), (&qd, &qdd)), wrench) in poses
            .iter()
            .zip(inertials.iter())
            .zip(rates)
            .zip(wrenches.iter_mut())
        {
            let z = pose.axis;
            let r = pose.origin - o_prev;
            // The point of the parent link where this frame's origin is.
            a += w_dot.cross(&r) + w.cross(&w.cross(&r));
            match pose.kind {
                JointKind::Revolute => {
                    w_dot += z * qdd + w.cross(&z) * qd;
                    w += z * qd;
                }
                JointKind::Prismatic => a += w.cross(&z) * (two * qd) + z * qdd,
            }
            let d = body.com - pose.origin;
            let a_com = a + w_dot.cross(&d) + w.cross(&w.cross(&d));
            let f = a_com * body.mass;
            let n = body.inertia * w_dot + w.cross(&(body.inertia * w));
            *wrench = (f, n + body.com.cross(&f));
            o_prev = pose.origin;
        }
        let mut tau = [T::zero(); N];
        let (mut f, mut n0) = (Vector3::zeros(), Vector3::zeros());
        for ((t, pose), (fi, ni)) in tau.iter_mut().zip(poses.iter()).zip(wrenches).rev() {
            f += fi;
            n0 += ni;
            *t = joint_torque(pose, &f, &n0);
        }
        SVector::from(tau)
    }

    /// Composite rigid bodies (Featherstone 2008, §6.2): column i of M(q) is the wrench that
    /// gives the subtree of links i..N (one rigid body while the joints beyond i stay still) a
    /// unit acceleration of joint i from rest, projected on the axes of joints 0..=i.
    ///
    /// The subtree is kept as mass M, first moment h = Σ m c and rotational inertia about the
    /// base origin J = Σ (I_c + m (|c|² E − c cᵀ)). Joint i revolute: angular acceleration z_i
    /// about the axis through o_i, so the body point at the base origin accelerates with
    /// a₀ = o_i × z_i; prismatic: no rotation, a₀ = z_i. Then the force is M a₀ + α × h and the
    /// moment about the base origin h × a₀ + J α.
    ///
    /// The reference the link-coordinate algorithms (`spatial`) are tested against.
    #[cfg(test)]
    fn crba_base_frame(
        &self,
        poses: &[Pose<T>; N],
        inertials: &[Inertial<T>; N],
    ) -> SMatrix<T, N, N> {
        let mut m = SMatrix::<T, N, N>::zeros();
        let (mut mass, mut h, mut j) = (T::zero(), Vector3::zeros(), Matrix3::zeros());
        for (i, (pose, body)) in poses.iter().zip(inertials.iter()).enumerate().rev() {
            mass += body.mass;
            h += body.com * body.mass;
            j += body.inertia + point_inertia(body.mass, &body.com);
            let z = pose.axis;
            let (f, n0) = match pose.kind {
                JointKind::Revolute => {
                    let a0 = pose.origin.cross(&z);
                    (a0 * mass + z.cross(&h), h.cross(&a0) + j * z)
                }
                JointKind::Prismatic => (z * mass, h.cross(&z)),
            };
            for (k, pk) in poses.iter().enumerate().take(i + 1) {
                let v = joint_torque(pk, &f, &n0);
                if let Some(x) = m.get_mut((k, i)) {
                    *x = v;
                }
                if let Some(x) = m.get_mut((i, k)) {
                    *x = v;
                }
            }
        }
        m
    }

    /// The joint-space mass matrix M(q) (N × N, symmetric positive definite), by the
    /// composite-rigid-body algorithm in link coordinates.
    pub fn mass_matrix(&self, q: &SVector<T, N>) -> SMatrix<T, N, N> {
        spatial::crba(&self.locals, &spatial::transforms(&self.locals, q))
    }

    /// The inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + g(q), by recursive Newton–Euler in link
    /// coordinates with the configured gravity.
    pub fn inverse_dynamics(
        &self,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        q_ddot: &SVector<T, N>,
    ) -> SVector<T, N> {
        let xf = spatial::transforms(&self.locals, q);
        spatial::rnea(&self.locals, &xf, q_dot, q_ddot, -self.gravity)
    }

    /// The bias b(q, q̇) = C(q, q̇) q̇ + g(q): the inverse dynamics with q̈ = 0.
    pub fn bias(&self, q: &SVector<T, N>, q_dot: &SVector<T, N>) -> SVector<T, N> {
        self.inverse_dynamics(q, q_dot, &SVector::zeros())
    }

    /// The gravity torque g(q) \[N·m or N\]: the torque that holds the chain still at q, the
    /// gradient of [`potential_energy`](Self::potential_energy). Zero without gravity.
    pub fn gravity_torque(&self, q: &SVector<T, N>) -> SVector<T, N> {
        let poses = self.poses(q);
        let mut tau = [T::zero(); N];
        let (mut f, mut n0) = (Vector3::zeros(), Vector3::zeros());
        for ((t, pose), body) in tau
            .iter_mut()
            .zip(poses.iter())
            .zip(self.bodies.iter())
            .rev()
        {
            // Holding a link against gravity takes the force −m g at its centre of mass.
            let fi = self.gravity * -body.mass;
            f += fi;
            n0 += (pose.origin + pose.rot * body.com).cross(&fi);
            *t = joint_torque(pose, &f, &n0);
        }
        SVector::from(tau)
    }

    /// Forward dynamics q̈ = M(q)⁻¹ (τ − b(q, q̇)), by the articulated-body algorithm
    /// (Featherstone 2008, §7.3) in link coordinates: O(N), no mass matrix, no factorisation.
    /// It agrees with M by CRBA and b by RNEA solved by Cholesky to rounding.
    ///
    /// M is positive definite for a validated chain at every finite q, so the algorithm only
    /// fails on non-finite input (or an M so ill-conditioned that rounding makes an articulated
    /// inertia non-positive); then every element of the result is NaN rather than a panic, and a
    /// caller's finiteness check catches it. A non-finite result is reported the same way.
    pub fn acceleration(
        &self,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> SVector<T, N> {
        spatial::forward_dynamics(&self.locals, q, q_dot, tau, None, &self.gravity)
    }

    /// Forward dynamics with an armature J_i added to each joint's inertia:
    /// q̈ = (M(q) + diag J)⁻¹ (τ − b(q, q̇)), by the same articulated-body algorithm (J_i adds
    /// to the joint's D_i), with the failure contract of [`acceleration`](Self::acceleration).
    pub fn acceleration_with_armature(
        &self,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        tau: &SVector<T, N>,
        armature: &[T; N],
    ) -> SVector<T, N> {
        spatial::forward_dynamics(&self.locals, q, q_dot, tau, Some(armature), &self.gravity)
    }

    /// Kinetic energy Σ ½ (m |v_c|² + ωᵀ I ω) \[J\], from each link's velocity (a recursion of its
    /// own, independent of M).
    pub fn kinetic_energy(&self, s: &ArmState<T, N>) -> T {
        let poses = self.poses(&s.q);
        let inertials = self.inertials(&poses);
        let half = T::of(0.5);
        let (mut w, mut v, mut o_prev) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
        let mut energy = T::zero();
        for ((pose, body), &qd) in poses.iter().zip(inertials.iter()).zip(s.q_dot.iter()) {
            v += w.cross(&(pose.origin - o_prev));
            match pose.kind {
                JointKind::Revolute => w += pose.axis * qd,
                JointKind::Prismatic => v += pose.axis * qd,
            }
            let v_com = v + w.cross(&(body.com - pose.origin));
            energy += half * (body.mass * v_com.norm_squared() + w.dot(&(body.inertia * w)));
            o_prev = pose.origin;
        }
        energy
    }

    /// Potential energy of gravity −Σ m g · c \[J\] (zero at the base origin).
    pub fn potential_energy(&self, q: &SVector<T, N>) -> T {
        let poses = self.poses(q);
        poses
            .iter()
            .zip(self.bodies.iter())
            .fold(T::zero(), |e, (pose, body)| {
                e - self.gravity.dot(&(pose.origin + pose.rot * body.com)) * body.mass
            })
    }
}

/// Forwards to the inherent [`SerialChain::acceleration`]; the RK4 step is the trait's.
impl<T: Real, const N: usize> Dynamics<T, N> for SerialChain<T, N> {
    #[inline]
    fn acceleration(
        &self,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> SVector<T, N> {
        SerialChain::acceleration(self, q, q_dot, tau)
    }
}

/// M(q) by CRBA and b(q, q̇) by RNEA, as [`SerialChain::acceleration`] combines them.
impl<T: Real, const N: usize> crate::RigidBody<T, N> for SerialChain<T, N> {
    fn mass_matrix(&self, q: &SVector<T, N>) -> SMatrix<T, N, N> {
        SerialChain::mass_matrix(self, q)
    }

    fn bias(&self, q: &SVector<T, N>, q_dot: &SVector<T, N>) -> SVector<T, N> {
        SerialChain::bias(self, q, q_dot)
    }

    fn acceleration_with_armature(
        &self,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        tau: &SVector<T, N>,
        armature: &[T; N],
    ) -> SVector<T, N> {
        SerialChain::acceleration_with_armature(self, q, q_dot, tau, armature)
    }
}

/// The tip's full base-frame position (P = 3) and the chain's gravity torque; [`ChainTask`]
/// selects fewer axes.
///
/// [`ChainTask`]: super::ChainTask
impl<T: Real, const N: usize> Kinematics<T, N, 3> for SerialChain<T, N> {
    #[inline]
    fn position_jacobian(&self, q: &SVector<T, N>) -> (Vector3<T>, SMatrix<T, 3, N>) {
        self.tip_position_jacobian(q)
    }

    #[inline]
    fn gravity_torque(&self, q: &SVector<T, N>) -> SVector<T, N> {
        SerialChain::gravity_torque(self, q)
    }
}

/// The link-coordinate RNEA and CRBA (`spatial`) against the base-frame formulation above: two
/// derivations of the same quantities, on random chains with both joint kinds.
#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;
    use crate::{ChainSpec, Inertia, Joint, Link, Origin};

    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (*state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    fn chain<const N: usize>(s: &mut u64) -> SerialChain<f64, N> {
        let mut v = |k: f64| [k * lcg(s), k * lcg(s), k * lcg(s)];
        let joints = core::array::from_fn(|i| {
            let link = Link {
                mass: 1.5,
                com: Origin::new(v(0.2), v(3.0)),
                inertia: Inertia::diagonal(0.05, 0.06, 0.07),
            };
            let axis = if i % 2 == 0 { [0.0, 0.0, 1.0] } else { v(1.0) };
            let kind = if i % 3 == 1 {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            Joint {
                kind,
                origin: Origin::new(v(0.3), v(3.0)),
                axis,
                link,
            }
        });
        let mut spec = ChainSpec::new(joints, [0.1, 0.0, 0.05]);
        spec.gravity = [0.3, -0.2, -9.81];
        SerialChain::new(spec).unwrap()
    }

    fn check<const N: usize>(seed: u64) {
        let mut s = seed;
        for _ in 0..10 {
            let c = chain::<N>(&mut s);
            let q = SVector::from_fn(|_, _| 3.0 * lcg(&mut s));
            let qd = SVector::from_fn(|_, _| 2.0 * lcg(&mut s));
            let qdd = SVector::from_fn(|_, _| 4.0 * lcg(&mut s));
            let poses = c.poses(&q);
            let inertials = c.inertials(&poses);
            let m_ref = c.crba_base_frame(&poses, &inertials);
            let tau_ref = c.rnea_base_frame(&poses, &inertials, &qd, &qdd, -c.gravity);
            let m = c.mass_matrix(&q);
            let tau = c.inverse_dynamics(&q, &qd, &qdd);
            assert!((m - m_ref).norm() <= 1e-12 * m_ref.norm(), "{m} vs {m_ref}");
            assert!(
                (tau - tau_ref).norm() <= 1e-12 * tau_ref.norm(),
                "{tau} vs {tau_ref}"
            );
        }
    }

    #[test]
    fn link_coordinates_agree_with_the_base_frame_algorithms() {
        check::<1>(1);
        check::<2>(2);
        check::<3>(3);
        check::<5>(5);
        check::<7>(7);
    }
}
