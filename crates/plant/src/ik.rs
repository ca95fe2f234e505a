//! Inverse kinematics for any [`Kinematics`] by damped least squares with adaptive damping
//! (Levenberg–Marquardt).

use crate::{Kinematics, Real};
use core::fmt;
use nalgebra::{Cholesky, SMatrix, SVector};

/// Why [`inverse_kinematics`] found no joint position.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum IkError {
    /// The target, the seed or the tip position at the seed is NaN or infinite.
    NonFinite,
    /// The tip did not come within the tolerance of the target: the target is out of reach, or
    /// the iterations ran out (or the damping grew past any useful step: a local minimum).
    NoConvergence {
        /// The smallest distance from the tip to the target that was reached \[m\].
        residual: f64,
        /// Iterations done.
        iterations: u32,
    },
}

impl fmt::Display for IkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite => write!(f, "inverse kinematics: non-finite target or seed"),
            Self::NoConvergence {
                residual,
                iterations,
            } => write!(
                f,
                "inverse kinematics did not converge: the tip stays {residual:.3e} m from the target after {iterations} iterations (unreachable?)"
            ),
        }
    }
}

impl core::error::Error for IkError {}

/// Stopping rules of [`inverse_kinematics_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct IkOptions {
    /// Converged when the tip is within this distance of the target \[m\].
    pub tolerance: f64,
    /// The seed is returned unchanged (bit for bit) when its tip is already within this
    /// distance of the target \[m\].
    pub seed_tolerance: f64,
    /// At most this many iterations (each one evaluation of the kinematics).
    pub max_iterations: u32,
}

impl IkOptions {
    /// The defaults for the scalar `T` and a target at distance `target_norm` \[m\] from the base
    /// origin: `tolerance` = max(1e-10, 64 ε (1 + |target|)) with ε the machine epsilon of `T`,
    /// `seed_tolerance` = 10 × `tolerance`, 200 iterations.
    ///
    /// For `f64` that is 1e-10 m (and 1e-9 m for the seed) for any target within 7 km; for
    /// `f32` (ε = 1.19e-7) it is 7.6e-6 m × (1 + |target|), about 64 rounding steps of the target
    /// coordinates: `f32` forward kinematics cannot resolve 1e-10 m, and this bound is what its
    /// rounding lets Gauss–Newton reach reliably.
    pub fn default_for<T: Real>(target_norm: f64) -> Self {
        let eps = T::default_epsilon().as_f64();
        let tolerance = f64::max(1e-10, 64.0 * eps * (1.0 + target_norm.abs()));
        Self {
            tolerance,
            seed_tolerance: 10.0 * tolerance,
            max_iterations: 200,
        }
    }
}

/// Joint positions that put the end-effector of `k` at `target`, from the seed `q0`, with the
/// default [`IkOptions`] for `T` (within 1e-10 m for `f64`; the seed itself when its tip is
/// already within 1e-9 m).
///
/// See [`inverse_kinematics_with`] for the method.
///
/// ```
/// use nalgebra::Vector2;
/// use sac_plant::{ArmParams, Kinematics, TwoLinkArm, inverse_kinematics};
/// let arm = TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap();
/// let target = Vector2::new(6.3, -6.3);
/// let q = inverse_kinematics(&arm, &target, &Vector2::new(0.0, 1.0)).unwrap();
/// assert!((arm.position(&q) - target).norm() <= 1e-10);
/// assert!(inverse_kinematics(&arm, &Vector2::new(9.5, 0.0), &Vector2::new(0.0, 1.0)).is_err());
/// ```
pub fn inverse_kinematics<T: Real, const N: usize, const P: usize, K: Kinematics<T, N, P>>(
    k: &K,
    target: &SVector<T, P>,
    q0: &SVector<T, N>,
) -> Result<SVector<T, N>, IkError> {
    let options = IkOptions::default_for::<T>(target.norm().as_f64());
    inverse_kinematics_with(k, target, q0, &options)
}

/// [`inverse_kinematics`] with explicit stopping rules.
///
/// Damped least squares (Levenberg–Marquardt): with e = target − Γ(q) and J = J(q), the step is
/// Δq = Jᵀ (J Jᵀ + λ E)⁻¹ e — the least-norm step for a redundant arm (N > P), well defined at
/// singular J. A step that brings the tip closer is taken and λ shrinks tenfold (towards
/// Gauss–Newton, quadratic convergence); one that does not is refused and λ grows tenfold
/// (towards a short gradient step). λ is relative to the largest diagonal entry of J Jᵀ, so the
/// damping does not depend on the arm's units. Near a singularity the damping keeps the steps
/// bounded; for an unreachable target the tip approaches the nearest reachable point and the
/// residual stops falling, and the iteration ends with [`IkError::NoConvergence`] (when the
/// iterations run out, or when λ has grown past 1e12 of the scale: no step helps any more).
///
/// A seed at a stationary point of the distance that is not a solution — the arm stretched
/// along the line to a nearer target, where J is singular and Jᵀ e = 0 so that no joint
/// motion shortens the distance to first order — gets no step at all. When λ grows past its
/// cap the solver therefore kicks q by 0.05 (rad or m) per joint, with alternating signs, and
/// starts again, at most four times; only then does it report [`IkError::NoConvergence`] with
/// the smallest residual it saw. At a true closest approach (an unreachable target) the kicks
/// lead back to it.
pub fn inverse_kinematics_with<T: Real, const N: usize, const P: usize, K: Kinematics<T, N, P>>(
    k: &K,
    target: &SVector<T, P>,
    q0: &SVector<T, N>,
    options: &IkOptions,
) -> Result<SVector<T, N>, IkError> {
    let all_finite = |v: &[T]| v.iter().all(|x| x.finite());
    if !(all_finite(target.as_slice()) && all_finite(q0.as_slice())) {
        return Err(IkError::NonFinite);
    }
    let (p, mut j) = k.position_jacobian(q0);
    let mut e = target - p;
    let mut r = e.norm();
    if !r.finite() {
        return Err(IkError::NonFinite);
    }
    if r.as_f64() <= options.seed_tolerance {
        return Ok(*q0);
    }
    let mut q = *q0;
    let (mu_min, mu_max) = (1e-12, 1e12);
    let mut mu = MU_START;
    let mut iterations = 0;
    let mut kicks = 0;
    let mut best = r;
    while iterations < options.max_iterations {
        if r.as_f64() <= options.tolerance {
            return Ok(q);
        }
        iterations += 1;
        let jjt: SMatrix<T, P, P> = j * j.transpose();
        let scale = jjt.diagonal().max();
        let scale = if scale > T::zero() { scale } else { T::one() };
        let lambda = scale * T::of(mu);
        let step = Cholesky::new(jjt + SMatrix::<T, P, P>::from_diagonal_element(lambda))
            .map(|c| j.transpose() * c.solve(&e));
        let trial = step
            .map(|dq| q + dq)
            .map(|q_new| (q_new, k.position_jacobian(&q_new)));
        match trial {
            Some((q_new, (p_new, j_new))) if (target - p_new).norm() < r => {
                q = q_new;
                j = j_new;
                e = target - p_new;
                r = e.norm();
                mu = f64::max(mu / 10.0, mu_min);
            }
            _ => {
                mu *= 10.0;
                if mu > mu_max {
                    // No step helps: a stationary point of the distance. Kick, or give up.
                    if kicks == KICKS {
                        break;
                    }
                    q += kick::<T, N>(kicks);
                    kicks += 1;
                    let (p_new, j_new) = k.position_jacobian(&q);
                    j = j_new;
                    e = target - p_new;
                    r = e.norm();
                    mu = MU_START;
                }
            }
        }
        best = if r < best { r } else { best };
    }
    if r.as_f64() <= options.tolerance {
        return Ok(q);
    }
    Err(IkError::NoConvergence {
        residual: best.as_f64(),
        iterations,
    })
}

/// The initial relative damping.
const MU_START: f64 = 1e-3;

/// How many times a stalled iteration is kicked off a stationary point before giving up.
const KICKS: u32 = 4;

/// Kick `n`: every joint moved by 0.05 (rad or m), signs alternating along the chain and from one
/// kick to the next, so that the arm leaves a symmetric configuration whatever its geometry.
fn kick<T: Real, const N: usize>(n: u32) -> SVector<T, N> {
    let d = T::of(0.05);
    SVector::from_fn(|i, _| if (i ^ n as usize) & 1 == 0 { d } else { -d })
}
