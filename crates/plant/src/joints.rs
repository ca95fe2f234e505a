//! The joint side of a real arm, added to any rigid-body model: viscous and Coulomb friction,
//! rotor inertia reflected through the gears (armature), and mechanical stops — and the plant
//! integrated in sub-steps.
//!
//! With the rigid-body model M(q) q̈ + b(q, q̇) = τ (b = C q̇ + g), the joint terms make it
//!
//! ```text
//! (M(q) + diag(J)) q̈ + b(q, q̇) = τ − B q̇ − F tanh(q̇ / v_s) + τ_stop(q, q̇)
//! ```
//!
//! per joint i: damping `b_i q̇_i`, a smooth Coulomb friction `f_i tanh(q̇_i / v_s,i)` (near rest
//! it acts as a damper of `f_i / v_s,i`; from |q̇_i| = 2 v_s,i on it is within 4 % of `f_i`), the
//! armature `J_i` on M's diagonal, and a stop beyond `[lower_i, upper_i]`: a spring–damper that
//! only pushes, `τ_stop,i = −max(0, k_i (q_i − upper_i) + c_i q̇_i)` above the upper limit and
//! `+max(0, k_i (lower_i − q_i) − c_i q̇_i)` below the lower one (a stop never pulls the joint
//! back in, as a contact does not). A prismatic joint takes the same terms in its own units
//! (N·s/m, N, m/s, kg, N/m).
//!
//! [`JointPlant`] is such an arm for any [`RigidBody`] model, integrated by classic RK4 in
//! `substeps` equal steps of `dt / substeps` between two controller samples, the torque held.
//! With every term zero and one sub-step it *is* the model: its [`Dynamics`] forwards to the
//! model's own methods, bit for bit and at no cost.

use nalgebra::{Cholesky, SMatrix, SVector};

use crate::dynamics::rk4;
use crate::{ArmState, Dynamics, Real};

/// A rigid-body model whose mass matrix and bias are known apart (the armature adds to the
/// former): M(q) q̈ + b(q, q̇) = τ.
pub trait RigidBody<T: Real, const N: usize>: Dynamics<T, N> {
    /// The joint-space mass matrix M(q).
    fn mass_matrix(&self, q: &SVector<T, N>) -> SMatrix<T, N, N>;
    /// The bias b(q, q̇) = C(q, q̇) q̇ + g(q).
    fn bias(&self, q: &SVector<T, N>, q_dot: &SVector<T, N>) -> SVector<T, N>;

    /// q̈ = (M(q) + diag J)⁻¹ (τ − b(q, q̇)): the forward dynamics with an armature J_i added to
    /// each joint's inertia. By default M + diag J is factorised by Cholesky (every element NaN,
    /// never a panic, if that fails on non-finite input); [`SerialChain`](crate::SerialChain)
    /// puts J into its articulated-body algorithm instead, with the same failure contract.
    fn acceleration_with_armature(
        &self,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        tau: &SVector<T, N>,
        armature: &[T; N],
    ) -> SVector<T, N> {
        let mut m = self.mass_matrix(q);
        for (d, j) in m.iter_mut().step_by(N + 1).zip(armature) {
            *d += *j;
        }
        match Cholesky::new(m) {
            Some(chol) => chol.solve(&(tau - self.bias(q, q_dot))),
            None => SVector::from_element(T::of(f64::NAN)),
        }
    }
}

/// The joint terms of an arm of N joints, one value per joint: damping, smooth Coulomb friction,
/// armature and push-only stops (their torque is [`torque`](Self::torque); [`JointPlant`] adds
/// them to a rigid-body model).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(bound(
        serialize = "[T; N]: serde::Serialize",
        deserialize = "[T; N]: serde::Deserialize<'de>"
    ))
)]
pub struct JointTerms<T, const N: usize> {
    /// Viscous damping b_i ≥ 0 \[N·m·s/rad\].
    pub damping: [T; N],
    /// Coulomb friction f_i ≥ 0 \[N·m\].
    pub friction: [T; N],
    /// The Coulomb term's smoothing speed v_s,i > 0 \[rad/s\].
    pub friction_velocity: [T; N],
    /// Armature J_i ≥ 0 \[kg·m²\], added to M(q)'s diagonal.
    pub armature: [T; N],
    /// The lower stop \[rad\] (−∞: none).
    pub lower: [T; N],
    /// The upper stop \[rad\] (+∞: none).
    pub upper: [T; N],
    /// The stops' stiffness k_i ≥ 0 \[N·m/rad\].
    pub stop_stiffness: [T; N],
    /// The stops' damping c_i ≥ 0 \[N·m·s/rad\].
    pub stop_damping: [T; N],
}

impl<T: Real, const N: usize> Default for JointTerms<T, N> {
    fn default() -> Self {
        Self::none()
    }
}

impl<T: Real, const N: usize> JointTerms<T, N> {
    /// No friction, no armature, no stops: the rigid-body model alone.
    pub fn none() -> Self {
        Self {
            damping: [T::zero(); N],
            friction: [T::zero(); N],
            friction_velocity: [T::one(); N],
            armature: [T::zero(); N],
            lower: [T::of(f64::NEG_INFINITY); N],
            upper: [T::of(f64::INFINITY); N],
            stop_stiffness: [T::zero(); N],
            stop_damping: [T::zero(); N],
        }
    }

    /// `true` when no term acts: no damping, friction or armature, and no finite stop.
    pub fn is_none(&self) -> bool {
        let zero = |v: &[T; N]| v.iter().all(|x| *x == T::zero());
        zero(&self.damping)
            && zero(&self.friction)
            && zero(&self.armature)
            && self.lower.iter().all(|l| !l.finite())
            && self.upper.iter().all(|u| !u.finite())
    }

    /// `true` when joint i's position is beyond a stop.
    pub fn beyond_stop(&self, i: usize, q: T) -> bool {
        let (lo, hi) = (self.lower.get(i), self.upper.get(i));
        lo.is_some_and(|l| q < *l) || hi.is_some_and(|u| q > *u)
    }

    /// The torque of the joint terms other than the armature, at (q, q̇): −B q̇ − F tanh(q̇ / v_s)
    /// + τ_stop.
    pub fn torque(&self, q: &SVector<T, N>, q_dot: &SVector<T, N>) -> SVector<T, N> {
        SVector::from_fn(|i, _| {
            let at = |v: &[T; N]| v.get(i).copied().unwrap_or_else(T::zero);
            let (qi, vi) = (
                q.get(i).copied().unwrap_or_else(T::zero),
                q_dot.get(i).copied().unwrap_or_else(T::zero),
            );
            let mut tau = -at(&self.damping) * vi;
            let f = at(&self.friction);
            if f != T::zero() {
                tau -= f * (vi / at(&self.friction_velocity)).tanh();
            }
            let (k, c) = (at(&self.stop_stiffness), at(&self.stop_damping));
            let (lower, upper) = (at(&self.lower), at(&self.upper));
            if qi > upper {
                let push = k * (qi - upper) + c * vi;
                if push > T::zero() {
                    tau -= push;
                }
            } else if qi < lower {
                let push = k * (lower - qi) - c * vi;
                if push > T::zero() {
                    tau += push;
                }
            }
            tau
        })
    }
}

/// A rigid-body model `D` with joint terms, integrated in `substeps` RK4 steps per sample (see
/// [`JointTerms`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointPlant<'a, D, T, const N: usize> {
    /// The rigid-body model.
    pub model: &'a D,
    /// Its joint terms.
    pub terms: &'a JointTerms<T, N>,
    /// RK4 steps per [`rk4_step`](Dynamics::rk4_step) (≥ 1; 0 counts as 1).
    pub substeps: u32,
    /// `terms.is_none()`, computed once.
    none: bool,
}

impl<'a, D, T, const N: usize> JointPlant<'a, D, T, N>
where
    T: Real,
    D: RigidBody<T, N>,
{
    /// `model` with `terms`, `substeps` RK4 steps a sample.
    pub fn new(model: &'a D, terms: &'a JointTerms<T, N>, substeps: u32) -> Self {
        Self {
            model,
            terms,
            substeps,
            none: terms.is_none(),
        }
    }
}

impl<D, T, const N: usize> Dynamics<T, N> for JointPlant<'_, D, T, N>
where
    T: Real,
    D: RigidBody<T, N>,
{
    /// q̈ of the model with the joint terms: the model's own forward dynamics with their torque
    /// added when there is no armature; (M + diag J)⁻¹ (τ + τ_joint − b) by the model's
    /// [`RigidBody::acceleration_with_armature`] otherwise (NaN, never a panic, on non-finite
    /// input). The damping −B q̇ is a joint torque: it enters with τ_joint, as the joint force of
    /// each joint in the articulated-body recursion.
    fn acceleration(
        &self,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> SVector<T, N> {
        if self.none {
            return self.model.acceleration(q, q_dot, tau);
        }
        let applied = tau + self.terms.torque(q, q_dot);
        if self.terms.armature.iter().all(|j| *j == T::zero()) {
            return self.model.acceleration(q, q_dot, &applied);
        }
        self.model
            .acceleration_with_armature(q, q_dot, &applied, &self.terms.armature)
    }

    /// `substeps` RK4 steps of `dt / substeps`, `tau` held; with no joint terms and one step,
    /// the model's own step.
    fn rk4_step(&self, s: &ArmState<T, N>, tau: &SVector<T, N>, dt: T) -> ArmState<T, N> {
        let k = self.substeps.max(1);
        if k == 1 && self.none {
            return self.model.rk4_step(s, tau, dt);
        }
        let h = dt / T::of_u32(k);
        let mut state = *s;
        for _ in 0..k {
            state = rk4(&state, h, |q, qd| self.acceleration(q, qd, tau));
        }
        state
    }
}
