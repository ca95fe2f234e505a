//! [`ChainTask`]: a serial chain seen through `P` of its tip's base-frame coordinates.

use super::{ChainError, ChainErrorKind, SerialChain};
use crate::{ArmState, Dynamics, Kinematics, ParamErrorKind, Real};
use nalgebra::{SMatrix, SVector};

/// A [`SerialChain`] whose end-effector is measured along `P` selected base-frame axes
/// (0 = x, 1 = y, 2 = z; distinct): the [`Kinematics<T, N, P>`] a controller drives. Its gravity
/// torque is the chain's g(q); its [`Dynamics`] are the chain's.
///
/// ```
/// use sac_plant::{ArmParams, ChainTask, Kinematics, SerialChain};
/// let chain = SerialChain::planar_two_link(&ArmParams::<f64>::paper()).unwrap();
/// let task = ChainTask::new(chain, [0, 1]).unwrap(); // the paper's planar (x, y) output
/// let q = nalgebra::Vector2::new(0.0, 0.0);
/// assert_eq!(task.position(&q), nalgebra::Vector2::new(9.0, 0.0));
/// assert!(ChainTask::new(chain, [0, 0]).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainTask<T: Real, const N: usize, const P: usize> {
    chain: SerialChain<T, N>,
    axes: [usize; P],
}

impl<T: Real, const N: usize, const P: usize> ChainTask<T, N, P> {
    /// The task of `chain` along `axes` (rows of the tip position in this order). An axis ≥ 3
    /// is `OutOfRange`, an axis given twice `Repeated` (both on field `axes`).
    pub fn new(chain: SerialChain<T, N>, axes: [usize; P]) -> Result<Self, ChainError> {
        for (k, &a) in axes.iter().enumerate() {
            if a >= 3 {
                return Err(ChainError::chain("axes", ParamErrorKind::OutOfRange));
            }
            if axes.iter().take(k).any(|&b| b == a) {
                return Err(ChainError::chain("axes", ChainErrorKind::Repeated));
            }
        }
        Ok(Self { chain, axes })
    }

    /// The chain.
    pub fn chain(&self) -> &SerialChain<T, N> {
        &self.chain
    }

    /// The selected base-frame axes.
    pub fn axes(&self) -> [usize; P] {
        self.axes
    }
}

impl<T: Real, const N: usize, const P: usize> Kinematics<T, N, P> for ChainTask<T, N, P> {
    /// The selected rows of the tip position and of its Jacobian.
    fn position_jacobian(&self, q: &SVector<T, N>) -> (SVector<T, P>, SMatrix<T, P, N>) {
        let (p, j) = self.chain.tip_position_jacobian(q);
        // The axes were validated (< 3), so every lookup succeeds; the fallback is unreachable.
        let row = |r: usize| self.axes.get(r).copied().unwrap_or(0);
        let pos = SVector::from_fn(|r, _| p.get(row(r)).copied().unwrap_or_else(T::zero));
        let jac = SMatrix::from_fn(|r, c| j.get((row(r), c)).copied().unwrap_or_else(T::zero));
        (pos, jac)
    }

    fn gravity_torque(&self, q: &SVector<T, N>) -> SVector<T, N> {
        self.chain.gravity_torque(q)
    }
}

impl<T: Real, const N: usize, const P: usize> Dynamics<T, N> for ChainTask<T, N, P> {
    #[inline]
    fn acceleration(
        &self,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> SVector<T, N> {
        self.chain.acceleration(q, q_dot, tau)
    }

    #[inline]
    fn rk4_step(&self, s: &ArmState<T, N>, tau: &SVector<T, N>, dt: T) -> ArmState<T, N> {
        self.chain.rk4_step(s, tau, dt)
    }
}

/// The chain's M(q) and b(q, q̇).
impl<T: Real, const N: usize, const P: usize> crate::RigidBody<T, N> for ChainTask<T, N, P> {
    fn mass_matrix(&self, q: &SVector<T, N>) -> nalgebra::SMatrix<T, N, N> {
        self.chain.mass_matrix(q)
    }

    fn bias(&self, q: &SVector<T, N>, q_dot: &SVector<T, N>) -> SVector<T, N> {
        self.chain.bias(q, q_dot)
    }

    fn acceleration_with_armature(
        &self,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        tau: &SVector<T, N>,
        armature: &[T; N],
    ) -> SVector<T, N> {
        self.chain
            .acceleration_with_armature(q, q_dot, tau, armature)
    }
}
