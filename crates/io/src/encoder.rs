//! Encoder quantisation.

use nalgebra::{ComplexField, SVector};
use sac_scalar::{ParamError, Real};

/// What a joint's encoder measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// An angle: `counts` per revolution, `Δ = 2π / counts` rad.
    Revolute,
    /// A displacement: `counts` per metre, `Δ = 1 / counts` m.
    Prismatic,
}

/// N joint encoders: each joint's angle (or displacement) rounded to its encoder's step Δ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoder<T: Real, const N: usize> {
    step: SVector<T, N>,
}

impl<T: Real, const N: usize> Encoder<T, N> {
    /// Encoders of `counts[i]` counts per revolution (per metre for a prismatic joint), each ≥ 1
    /// (the error names `counts_per_rev`).
    pub fn new(counts: [u32; N], axes: [Axis; N]) -> Result<Self, ParamError> {
        let mut step = SVector::<T, N>::zeros();
        for ((s, c), a) in step.iter_mut().zip(counts).zip(axes) {
            if c == 0 {
                return Err(ParamError::NonPositive("counts_per_rev"));
            }
            let per_count = match a {
                Axis::Revolute => core::f64::consts::TAU,
                Axis::Prismatic => 1.0,
            };
            *s = T::of(per_count / f64::from(c));
        }
        Ok(Self { step })
    }

    /// The step Δ of each joint's encoder \[rad or m\].
    pub fn step(&self) -> &SVector<T, N> {
        &self.step
    }

    /// The angles an encoder reports for the true angles `q`: `Δ·round(q/Δ)` per joint (rounding
    /// half away from zero; a non-finite angle stays non-finite).
    pub fn quantise(&self, q: &SVector<T, N>) -> SVector<T, N> {
        q.zip_map(&self.step, |q, d| ComplexField::round(q / d) * d)
    }

    /// The angles of the encoders' counts, `counts·Δ` per joint: what firmware computes from its
    /// counters (equal to [`quantise`](Self::quantise) of any angle those counts round from).
    pub fn angles(&self, counts: &[i32; N]) -> SVector<T, N> {
        SVector::from_iterator(
            counts
                .iter()
                .zip(self.step.iter())
                .map(|(&c, &d)| T::of(f64::from(c)) * d),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn angles_round_to_the_nearest_count() {
        let e = Encoder::<f64, 2>::new([4, 1000], [Axis::Revolute, Axis::Prismatic]).unwrap();
        // Δ = π/2 rad and 1 mm.
        assert_eq!(e.step().x, core::f64::consts::FRAC_PI_2);
        assert_eq!(e.step().y, 1e-3);
        let q = e.quantise(&Vector2::new(0.8, -0.0126));
        assert_eq!(q.x, core::f64::consts::FRAC_PI_2); // 0.8 / (π/2) = 0.509 → 1 count
        assert!((q.y + 0.013).abs() < 1e-15); // −12.6 counts → −13
        assert_eq!(e.quantise(&Vector2::new(0.7, 0.0)).x, 0.0); // 0.446 → 0 counts
        assert!(e.quantise(&Vector2::new(f64::NAN, 0.0)).x.is_nan());
        assert_eq!(
            e.angles(&[3, -13]),
            Vector2::new(3.0 * e.step().x, -13.0 * e.step().y)
        );
    }

    #[test]
    fn zero_counts_are_refused() {
        assert_eq!(
            Encoder::<f32, 2>::new([4096, 0], [Axis::Revolute; 2]),
            Err(ParamError::NonPositive("counts_per_rev"))
        );
    }
}
