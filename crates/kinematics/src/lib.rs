//! The contract between an arm and the controllers that drive it (docs/model.md §2): how a
//! task-space signal is laid out, and what a controller needs to know of the arm.
//!
//! * [`Channels<T, P>`] is a task-space signal of `P` axes: `P` positions, then `P` velocities —
//!   the 2P channels of a controller, in the order `[positions..., velocities...]`. It is a
//!   `P × 2` matrix (column 0 positions, column 1 velocities), whose column-major storage is that
//!   very order: for the paper's arm (P = 2) it is `[x, y, ẋ, ẏ]`, the layout of eq. 8.
//! * [`Kinematics<T, N, P>`] is what a controller needs of an arm of `N` joints whose end-effector
//!   is measured along `P` task axes: the tip position Γ(q) and its Jacobian J(q) = ∂Γ/∂q, and,
//!   for gravity feed-forward, the gravity torque g(q) of the arm's model.
//!
//! The two const parameters default to the paper's arm (N = P = 2), so `Kinematics<T>` is the
//! paper's contract. This crate is `no_std` and holds no arm: the plant crate implements the
//! trait for its arms, the controller crate uses it, and neither depends on the other.
//!
//! ```
//! use nalgebra::{SMatrix, SVector, Vector2};
//! use sac_kinematics::{Channels, Kinematics, channels};
//!
//! /// A one-joint arm of length 2 m whose tip is measured along x only (N = 1, P = 1).
//! struct Pendulum;
//! impl Kinematics<f64, 1, 1> for Pendulum {
//!     fn position_jacobian(&self, q: &SVector<f64, 1>) -> (SVector<f64, 1>, SMatrix<f64, 1, 1>) {
//!         (SVector::from([2.0 * q.x.cos()]), SMatrix::from([[-2.0 * q.x.sin()]]))
//!     }
//! }
//! let y: Channels<f64, 1> = Pendulum.output(&SVector::from([0.0]), &SVector::from([1.0]));
//! assert_eq!(y, channels([2.0], [0.0]));
//! // The paper's layout: positions in column 0, velocities in column 1, stored [x, y, ẋ, ẏ].
//! let c = channels([1.0, 2.0], [3.0, 4.0]);
//! assert_eq!(c.as_slice(), &[1.0, 2.0, 3.0, 4.0]);
//! assert_eq!(c.column(0), Vector2::new(1.0, 2.0));
//! ```
//!
//! # Features
//!
//! This crate defines no data type of its own; its features reach [`Channels`] (a nalgebra
//! matrix) and `sac-scalar`:
//!
//! * `serde`: nalgebra's `serde-serialize-no-std`, so [`Channels`] serializes (its storage in
//!   channel order, `[1.0, 2.0, 3.0, 4.0]` for the example above), and `sac-scalar/serde`.
//! * `defmt`: nalgebra's `defmt`, so [`Channels`] is `defmt::Format`, and `sac-scalar/defmt`.
#![no_std]
#![deny(missing_docs)]

use nalgebra::{SMatrix, SVector};
pub use sac_scalar::Real;

/// A task-space signal of `P` axes: column 0 the positions, column 1 the velocities. Stored in
/// channel order `[positions..., velocities...]` (for P = 2, `[x, y, ẋ, ẏ]`).
pub type Channels<T, const P: usize = 2> = SMatrix<T, P, 2>;

/// The channels with these positions and velocities.
#[inline]
pub fn channels<T: Real, const P: usize>(positions: [T; P], velocities: [T; P]) -> Channels<T, P> {
    Channels::from([positions, velocities])
}

/// The forward kinematics of an arm with `N` joints whose end-effector is measured along `P` task
/// axes: what the controllers of `sac-adapt` need (docs/model.md §2, eqs. 8–10).
pub trait Kinematics<T: Real, const N: usize = 2, const P: usize = 2> {
    /// The end-effector position Γ(q) ∈ R^P and the Jacobian J(q) = ∂Γ/∂q ∈ R^{P×N} together
    /// (eqs. 9–10), so that an implementation can share its trigonometry.
    fn position_jacobian(&self, q: &SVector<T, N>) -> (SVector<T, P>, SMatrix<T, P, N>);

    /// The end-effector position Γ(q) (eq. 9).
    fn position(&self, q: &SVector<T, N>) -> SVector<T, P> {
        self.position_jacobian(q).0
    }

    /// The Jacobian J(q) (eq. 10).
    fn jacobian(&self, q: &SVector<T, N>) -> SMatrix<T, P, N> {
        self.position_jacobian(q).1
    }

    /// The plant output y = [Γ(q); J(q) q̇] (eq. 8): positions, then velocities of the
    /// end-effector.
    fn output(&self, q: &SVector<T, N>, q_dot: &SVector<T, N>) -> Channels<T, P> {
        let (p, j) = self.position_jacobian(q);
        Channels::from_columns(&[p, j * q_dot])
    }

    /// The gravity torque g(q) of the arm's model \[N·m\]: the torque that holds the arm still at
    /// q. Only a controller built with gravity feed-forward calls it. The default, zero, is right
    /// for an arm that moves in a horizontal plane (the paper's) or whose model has no gravity.
    fn gravity_torque(&self, q: &SVector<T, N>) -> SVector<T, N> {
        let _ = q;
        SVector::zeros()
    }
}

impl<T: Real, const N: usize, const P: usize, K: Kinematics<T, N, P>> Kinematics<T, N, P> for &K {
    #[inline]
    fn position_jacobian(&self, q: &SVector<T, N>) -> (SVector<T, P>, SMatrix<T, P, N>) {
        (**self).position_jacobian(q)
    }
    #[inline]
    fn gravity_torque(&self, q: &SVector<T, N>) -> SVector<T, N> {
        (**self).gravity_torque(q)
    }
}
