//! The forward kinematics of a planar arm of N revolute joints, in closed form: what a
//! controller needs of a planar robot, at the cost of N `sincos` and a few products.

use nalgebra::{SMatrix, SVector, Vector2};
use sac_kinematics::Kinematics;
use sac_scalar::{ParamError, Real, check_all, check_positive};

/// A planar arm of `N` revolute joints about parallel axes, link i of length l_i, joint angles
/// measured from the previous link (the first from the base x axis). With a_i = q₁ + … + q_i:
///
/// ```text
/// Γ(q) = Σ_i l_i (cos a_i, sin a_i)         ∂Γ/∂q_k = Σ_{i ≥ k} l_i (−sin a_i, cos a_i)
/// ```
///
/// The paper's two-link arm is `PlanarArm::new([4.5, 4.5])` (its Γ and J, eqs. 9–10). Gravity
/// is zero (the arm moves in a horizontal plane); for dynamics and gravity use a serial chain.
///
/// ```
/// use nalgebra::Vector3;
/// use sac_plant::{Kinematics, PlanarArm};
///
/// let arm = PlanarArm::new([1.0_f64, 0.8, 0.6]).unwrap();
/// let p = arm.position(&Vector3::new(0.0, core::f64::consts::FRAC_PI_2, 0.0));
/// assert!((p.x - 1.0).abs() < 1e-15 && (p.y - 1.4).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarArm<T, const N: usize> {
    lengths: [T; N],
}

impl<T: Real, const N: usize> PlanarArm<T, N> {
    /// The arm with link lengths `lengths` \[m\], each finite and > 0 (an error names `length`).
    pub fn new(lengths: [T; N]) -> Result<Self, ParamError> {
        check_all("length", &lengths, check_positive)?;
        Ok(Self { lengths })
    }

    /// The link lengths \[m\].
    pub fn lengths(&self) -> &[T; N] {
        &self.lengths
    }
}

impl<T: Real, const N: usize> Kinematics<T, N, 2> for PlanarArm<T, N> {
    /// Γ(q) and J(q) from one `sincos` per joint, accumulated from the tip inwards.
    #[inline(always)]
    fn position_jacobian(&self, q: &SVector<T, N>) -> (Vector2<T>, SMatrix<T, 2, N>) {
        // Each link's tip offset l_i (cos a_i, sin a_i).
        let mut offsets = [Vector2::zeros(); N];
        let mut angle = T::zero();
        for ((offset, &q_i), &l_i) in offsets.iter_mut().zip(q.iter()).zip(&self.lengths) {
            angle += q_i;
            let (s, c) = angle.sincos();
            *offset = Vector2::new(l_i * c, l_i * s);
        }
        // Column k: the tip's offset from joint k, turned by 90°.
        let mut jacobian = SMatrix::<T, 2, N>::zeros();
        let mut from_joint = Vector2::zeros();
        for (offset, mut column) in offsets.iter().rev().zip(jacobian.column_iter_mut().rev()) {
            from_joint += offset;
            column.copy_from(&Vector2::new(-from_joint.y, from_joint.x));
        }
        (from_joint, jacobian)
    }
}
