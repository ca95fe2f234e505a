//! The [`Dynamics`] trait: forward dynamics of an arm of `N` joints and its classic RK4 step.

use crate::{ArmState, Real, TwoLinkArm};
use nalgebra::{SVector, Vector2};

/// The forward dynamics of an arm of `N` joints (the paper's two by default): what a simulation
/// needs to integrate it.
///
/// Implemented by [`TwoLinkArm`] (closed form, docs/model.md §1) and by
/// [`SerialChain`](crate::SerialChain) (recursive algorithms).
pub trait Dynamics<T: Real, const N: usize = 2> {
    /// The joint accelerations q̈ the torques `tau` produce at the state (q, q̇): the solution of
    /// M(q) q̈ + C(q, q̇) q̇ + g(q) = τ.
    fn acceleration(
        &self,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> SVector<T, N>;

    /// One classic fourth-order Runge–Kutta step of length `dt` with `tau` held constant over the
    /// step (zero-order hold, docs/model.md §8.1).
    fn rk4_step(&self, s: &ArmState<T, N>, tau: &SVector<T, N>, dt: T) -> ArmState<T, N> {
        rk4(s, dt, |q, qd| self.acceleration(q, qd, tau))
    }
}

/// Classic RK4 on (q, q̇) with q̈ = `accel(q, q̇)`. The one implementation of the step, shared by
/// [`TwoLinkArm::rk4_step`] and [`Dynamics::rk4_step`]; its floating-point operation order is the
/// one the harness's byte-for-byte checks were recorded with.
#[inline]
pub(crate) fn rk4<T: Real, const N: usize>(
    s: &ArmState<T, N>,
    dt: T,
    accel: impl Fn(&SVector<T, N>, &SVector<T, N>) -> SVector<T, N>,
) -> ArmState<T, N> {
    let half = T::of(0.5) * dt;
    let f = |q: &SVector<T, N>, qd: &SVector<T, N>| (*qd, accel(q, qd));
    let (k1q, k1v) = f(&s.q, &s.q_dot);
    let (k2q, k2v) = f(&(s.q + k1q * half), &(s.q_dot + k1v * half));
    let (k3q, k3v) = f(&(s.q + k2q * half), &(s.q_dot + k2v * half));
    let (k4q, k4v) = f(&(s.q + k3q * dt), &(s.q_dot + k3v * dt));
    let sixth = dt / T::of(6.0);
    let two = T::of(2.0);
    ArmState {
        q: s.q + (k1q + k2q * two + k3q * two + k4q) * sixth,
        q_dot: s.q_dot + (k1v + k2v * two + k3v * two + k4v) * sixth,
    }
}

/// Forwards to the closed-form inherent methods ([`TwoLinkArm::acceleration`],
/// [`TwoLinkArm::rk4_step`]): the same bits.
impl<T: Real> Dynamics<T> for TwoLinkArm<T> {
    #[inline]
    fn acceleration(&self, q: &Vector2<T>, q_dot: &Vector2<T>, tau: &Vector2<T>) -> Vector2<T> {
        TwoLinkArm::acceleration(self, q, q_dot, tau)
    }

    #[inline]
    fn rk4_step(&self, s: &ArmState<T>, tau: &Vector2<T>, dt: T) -> ArmState<T> {
        TwoLinkArm::rk4_step(self, s, tau, dt)
    }
}

/// The closed form's M(q) (eq. 5) and b = C(q, q̇) q̇ (eq. 6; no gravity).
impl<T: Real> crate::RigidBody<T, 2> for TwoLinkArm<T> {
    fn mass_matrix(&self, q: &Vector2<T>) -> nalgebra::Matrix2<T> {
        TwoLinkArm::mass_matrix(self, q)
    }

    fn bias(&self, q: &Vector2<T>, q_dot: &Vector2<T>) -> Vector2<T> {
        self.coriolis(q, q_dot) * q_dot
    }
}
