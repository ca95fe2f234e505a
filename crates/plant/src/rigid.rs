//! The mass properties of rigid bodies and how they combine: the one place where a payload
//! joins a link, or a fixed link the moving link it is welded to.
//!
//! A body of mass m with its centre of mass at c and inertia I_c about c (in some frame's axes)
//! has, about a point o, the inertia I_c + m (|d|² E − d dᵀ) with d = c − o (the parallel-axis
//! theorem, [`parallel_axis`]). Bodies welded together ([`MassProperties::merge_all`]) keep the
//! total mass and first moment, m = Σ m_b and c = Σ m_b c_b / m, and their second moments add
//! about the common centre of mass: I = Σ_b [I_b + m_b (|d_b|² E − d_b d_bᵀ)], d_b = c_b − c.
//! The bodies must be given in the same frame's axes (a body in rotated axes R has R I Rᵀ).

use nalgebra::{Matrix3, Vector3};

use crate::Real;

/// A rigid body's mass properties in one frame's axes: its mass, its centre of mass and its
/// inertia tensor about that centre of mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties<T: Real> {
    /// Mass \[kg\].
    pub mass: T,
    /// Centre of mass \[m\].
    pub com: Vector3<T>,
    /// Inertia about the centre of mass \[kg m²\].
    pub inertia: Matrix3<T>,
}

/// The inertia about a point o of a point mass `mass` at offset `d` from o: m (|d|² E − d dᵀ),
/// what the parallel-axis theorem adds to a body's inertia about its centre of mass.
pub fn parallel_axis<T: Real>(mass: T, d: &Vector3<T>) -> Matrix3<T> {
    (Matrix3::from_diagonal_element(d.norm_squared()) - d * d.transpose()) * mass
}

impl<T: Real> MassProperties<T> {
    /// A body of mass `mass` with its centre of mass at `com` and inertia `inertia` about it.
    pub fn new(mass: T, com: Vector3<T>, inertia: Matrix3<T>) -> Self {
        Self { mass, com, inertia }
    }

    /// A point mass `mass` at `at`.
    pub fn point(mass: T, at: Vector3<T>) -> Self {
        Self::new(mass, at, Matrix3::zeros())
    }

    /// The inertia about `point` (the parallel-axis theorem).
    pub fn inertia_about(&self, point: &Vector3<T>) -> Matrix3<T> {
        self.inertia + parallel_axis(self.mass, &(self.com - point))
    }

    /// The same body in other axes: its frame moved by rotation `rot` and then translation
    /// `pos` (a point x of this frame is rot x + pos in the new one).
    pub fn transform(&self, rot: &Matrix3<T>, pos: &Vector3<T>) -> Self {
        Self::new(
            self.mass,
            rot * self.com + pos,
            rot * self.inertia * rot.transpose(),
        )
    }

    /// `self` and `other` welded into one body ([`merge_all`](Self::merge_all)).
    pub fn merge(&self, other: &Self) -> Self {
        Self::merge_all(&[*self, *other]).unwrap_or(*self)
    }

    /// `bodies` welded into one body, or `None` when there is none: the total mass, the centre
    /// of mass of the total first moment, and the inertias summed about it (in `bodies`' order,
    /// so the sums round alike wherever a merge is made). A total mass of zero gives a centre
    /// of mass that is not finite, for the caller to refuse.
    pub fn merge_all(bodies: &[Self]) -> Option<Self> {
        let (first, rest) = bodies.split_first()?;
        let mass = rest.iter().fold(first.mass, |m, b| m + b.mass);
        let com = rest
            .iter()
            .fold(first.com * first.mass, |acc, b| acc + b.com * b.mass)
            / mass;
        let about = |b: &Self| parallel_axis(b.mass, &(b.com - com));
        let inertia = rest.iter().fold(first.inertia + about(first), |acc, b| {
            acc + b.inertia + about(b)
        });
        Some(Self::new(mass, com, inertia))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;

    fn close(a: &Matrix3<f64>, b: &Matrix3<f64>, tol: f64) -> bool {
        (a - b).abs().max() <= tol
    }

    /// Two point masses of 1 kg and 3 kg at x = 0 and x = 4 m: the centre of mass at x = 3 m,
    /// the inertia about it 1·3² + 3·1² = 12 kg m² about y and z and none about x.
    #[test]
    fn two_point_masses_merge_as_computed_by_hand() {
        let a = MassProperties::<f64>::point(1.0, Vector3::new(0.0, 0.0, 0.0));
        let b = MassProperties::point(3.0, Vector3::new(4.0, 0.0, 0.0));
        let m = a.merge(&b);
        assert_eq!(m.mass, 4.0);
        assert_eq!(m.com, Vector3::new(3.0, 0.0, 0.0));
        let expected = Matrix3::from_diagonal(&Vector3::new(0.0, 12.0, 12.0));
        assert!(close(&m.inertia, &expected, 1e-12), "{}", m.inertia);
    }

    /// A rod of 2 kg and 1 m along x (m l² / 12 = 1/6 kg m² about its centre, about y and z)
    /// with a 1 kg point at its end: the centre of mass at x = 2/3 m, 1/6 m from the rod's centre
    /// and 1/3 m from the point, so about it 1/6 + 2 (1/6)² + (1/3)² = 1/3 kg m².
    #[test]
    fn a_rod_with_a_point_at_its_end_follows_the_parallel_axis_theorem() {
        let rod = MassProperties::<f64>::new(
            2.0,
            Vector3::new(0.5, 0.0, 0.0),
            Matrix3::from_diagonal(&Vector3::new(0.0, 2.0 / 12.0, 2.0 / 12.0)),
        );
        let tip = MassProperties::point(1.0, Vector3::new(1.0, 0.0, 0.0));
        let m = rod.merge(&tip);
        assert!((m.com.x - 2.0 / 3.0).abs() < 1e-15);
        // About the new centre: the rod's centre is 1/6 m away, the point 1/3 m.
        let about: f64 = 1.0 / 3.0;
        assert!((m.inertia[(2, 2)] - about).abs() < 1e-15);
        assert!((m.inertia[(1, 1)] - about).abs() < 1e-15);
        assert!(m.inertia[(0, 0)].abs() < 1e-15);
        // The same inertia about the rod's base, computed both ways.
        let base = Vector3::zeros();
        let direct = rod.inertia_about(&base) + tip.inertia_about(&base);
        assert!(close(&m.inertia_about(&base), &direct, 1e-14));
    }

    /// Bodies of general shape, in general places and axes: merging them and then taking one
    /// part back out (its mass, its first moment and its second moment about any point
    /// subtracted) recovers the other part.
    #[test]
    fn merging_then_splitting_recovers_the_parts() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200 {
            let mut body = || {
                let l = Matrix3::from_fn(|_, _| next() - 0.5);
                let inertia = l * l.transpose() + Matrix3::identity() * 0.01;
                let rot = nalgebra::Rotation3::from_euler_angles(
                    6.0 * next(),
                    6.0 * next(),
                    6.0 * next(),
                );
                MassProperties::new(
                    0.1 + 5.0 * next(),
                    Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 4.0,
                    inertia,
                )
                .transform(rot.matrix(), &Vector3::new(next(), next(), next()))
            };
            let (a, b, c) = (body(), body(), body());
            let all = MassProperties::merge_all(&[a, b, c]).unwrap();
            // Merged at once or in two steps: the same body, within rounding.
            let stepwise = a.merge(&b).merge(&c);
            assert!((stepwise.mass - all.mass).abs() < 1e-12);
            assert!((stepwise.com - all.com).norm() < 1e-12);
            assert!(close(&stepwise.inertia, &all.inertia, 1e-10));
            // Split c back out of the whole: what is left is a and b welded.
            let ab = a.merge(&b);
            let mass = all.mass - c.mass;
            assert!((mass - ab.mass).abs() < 1e-12);
            let com = (all.com * all.mass - c.com * c.mass) / mass;
            assert!((com - ab.com).norm() < 1e-12);
            let o = Vector3::new(next(), next(), next());
            let left = all.inertia_about(&o) - c.inertia_about(&o);
            let inertia = left - parallel_axis(mass, &(com - o));
            assert!(
                close(&inertia, &ab.inertia, 1e-10),
                "{inertia} vs {}",
                ab.inertia
            );
        }
    }

    #[test]
    fn no_bodies_merge_into_none_and_a_zero_payload_changes_nothing() {
        assert_eq!(MassProperties::<f64>::merge_all(&[]), None);
        let a = MassProperties::new(
            2.0,
            Vector3::new(0.1, 0.2, 0.3),
            Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 2.5)),
        );
        let same = a.merge(&MassProperties::point(0.0, Vector3::new(1.0, 1.0, 1.0)));
        assert_eq!(same, a);
    }
}
