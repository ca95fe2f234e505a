//! Joint velocity from encoder angles (docs/sensors.md, "Velocity estimation").

use nalgebra::SVector;
use sac_scalar::{ParamError, Real};

use crate::{check_cutoff, check_dt, low_pass_gain};

/// The velocity estimator of N joints sampled every `dt`: a backward difference of the measured
/// angles, filtered by a first-order low-pass of cut-off `f_c` per joint, discretised exactly
/// (zero-order hold):
///
/// ```text
/// x_k = (q_k − q_{k−1}) / dt
/// v_k = v_{k−1} + (1 − e^{−2π f_c dt}) (x_k − v_{k−1})
/// ```
///
/// starting at rest: the first finite sample is its own predecessor (`q_{−1} = q_0`) and
/// `v_{−1} = 0`. A joint whose sample is not finite (or whose update would not be) keeps its state
/// and reports its last estimate, so no NaN ever enters the state; its next finite sample is
/// differenced against the last finite one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityEstimator<T: Real, const N: usize> {
    /// The low-pass gain `1 − e^{−2π f_c dt}` of each joint (1: no filter).
    gain: SVector<T, N>,
    dt: T,
}

/// The state of a [`VelocityEstimator`]: per joint, the last finite angle and the estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorState<T: Real, const N: usize> {
    /// The last finite angle of each joint (meaningful once `started`).
    pub previous: SVector<T, N>,
    /// The estimate of each joint's velocity.
    pub velocity: SVector<T, N>,
    /// Whether each joint has had its first finite sample.
    pub started: [bool; N],
}

impl<T: Real, const N: usize> VelocityEstimator<T, N> {
    /// The estimator with cut-offs `cutoff_hz` (one per joint, each in (0, 1/(2 dt))) at sample
    /// time `dt` \[s\] (> 0). Errors name `dt` or `velocity_cutoff_hz`.
    pub fn new(cutoff_hz: [f64; N], dt: f64) -> Result<Self, ParamError> {
        let dt = check_dt(dt)?;
        let mut gain = SVector::<T, N>::zeros();
        for (g, f) in gain.iter_mut().zip(cutoff_hz) {
            *g = T::of(low_pass_gain(
                check_cutoff("velocity_cutoff_hz", f, dt)?,
                dt,
            ));
        }
        Ok(Self {
            gain,
            dt: T::of(dt),
        })
    }

    /// The plain backward difference, unfiltered: `v_k = x_k`.
    pub fn unfiltered(dt: f64) -> Result<Self, ParamError> {
        Ok(Self {
            gain: SVector::repeat(T::one()),
            dt: T::of(check_dt(dt)?),
        })
    }

    /// The low-pass gain of each joint.
    pub fn gain(&self) -> &SVector<T, N> {
        &self.gain
    }

    /// The state before the first sample.
    pub fn at_rest(&self) -> EstimatorState<T, N> {
        EstimatorState {
            previous: SVector::zeros(),
            velocity: SVector::zeros(),
            started: [false; N],
        }
    }

    /// Takes the measured angles `q` of sample k and returns the velocity estimate `v_k`.
    #[inline]
    pub fn update(&self, state: &mut EstimatorState<T, N>, q: &SVector<T, N>) -> SVector<T, N> {
        let joints = state
            .previous
            .iter_mut()
            .zip(state.velocity.iter_mut())
            .zip(state.started.iter_mut())
            .zip(q.iter().zip(self.gain.iter()));
        for (((previous, v), started), (&q, &g)) in joints {
            if !*started {
                if !q.finite() {
                    continue;
                }
                *previous = q;
                *started = true;
            }
            let x = (q - *previous) / self.dt;
            let next = if g == T::one() { x } else { *v + g * (x - *v) };
            if next.finite() {
                *previous = q;
                *v = next;
            }
        }
        state.velocity
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use proptest::prelude::*;

    #[test]
    fn the_recursion_is_the_documented_one() {
        let dt = 1e-3;
        let est = VelocityEstimator::<f64, 2>::new([20.0, 100.0], dt).unwrap();
        let g = |f: f64| 1.0 - (-2.0 * core::f64::consts::PI * f * dt).exp();
        assert!((est.gain().x - g(20.0)).abs() < 1e-16);
        assert!((est.gain().y - g(100.0)).abs() < 1e-16);
        let mut s = est.at_rest();
        let angles = [0.3, 0.301, 0.303, 0.303, 0.2995];
        // The first sample is its own predecessor: no velocity from a start away from zero.
        assert_eq!(
            est.update(&mut s, &Vector2::new(angles[0], 0.0)),
            Vector2::zeros()
        );
        let (mut prev, mut v) = (angles[0], 0.0);
        for &q in &angles[1..] {
            let got = est.update(&mut s, &Vector2::new(q, 0.0)).x;
            v += g(20.0) * ((q - prev) / dt - v);
            prev = q;
            assert!((got - v).abs() < 1e-12 * v.abs().max(1.0), "{got} vs {v}");
        }
    }

    #[test]
    fn a_non_finite_sample_leaves_the_state_as_it_was() {
        let est = VelocityEstimator::<f32, 2>::new([30.0, 30.0], 1e-3).unwrap();
        let mut s = est.at_rest();
        // A NaN before the first sample does not start the estimator.
        est.update(&mut s, &Vector2::new(f32::NAN, 0.0));
        assert_eq!(s.started, [false, true]);
        est.update(&mut s, &Vector2::new(1.0, 0.0));
        let before = est.update(&mut s, &Vector2::new(1.002, 0.001));
        let kept = s;
        for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, f32::MAX] {
            // f32::MAX is finite, but its difference over dt is not: held as well.
            let v = est.update(&mut s, &Vector2::new(bad, bad));
            assert_eq!(s, kept, "{bad}");
            assert_eq!(v, before);
        }
    }

    #[test]
    fn unfiltered_is_the_backward_difference() {
        let est = VelocityEstimator::<f64, 1>::unfiltered(0.01).unwrap();
        let mut s = est.at_rest();
        est.update(&mut s, &nalgebra::Vector1::new(1.0));
        assert_eq!(
            est.update(&mut s, &nalgebra::Vector1::new(1.5)).x,
            0.5 / 0.01
        );
    }

    #[test]
    fn cut_offs_must_be_below_nyquist() {
        let e = |f: f64| VelocityEstimator::<f64, 1>::new([f], 1e-3).err();
        assert_eq!(e(500.0), Some(ParamError::OutOfRange("velocity_cutoff_hz")));
        assert_eq!(e(0.0), Some(ParamError::NonPositive("velocity_cutoff_hz")));
        assert_eq!(
            e(f64::NAN),
            Some(ParamError::NonFinite("velocity_cutoff_hz"))
        );
        assert!(e(499.0).is_none());
        assert_eq!(
            VelocityEstimator::<f64, 1>::new([1.0], 0.0).err(),
            Some(ParamError::NonPositive("dt"))
        );
    }

    proptest! {
        /// The estimate of a ramp converges to its slope, whatever the cut-off: the steady state
        /// of the low-pass is its input (a gain of exactly 1 at DC).
        #[test]
        fn a_ramp_converges_to_its_slope(slope in -10.0_f64..10.0, f in 1.0_f64..400.0) {
            let dt = 1e-3;
            let est = VelocityEstimator::<f64, 1>::new([f], dt).unwrap();
            let mut s = est.at_rest();
            let mut v = 0.0;
            for k in 0..20_000 {
                v = est.update(&mut s, &nalgebra::Vector1::new(slope * f64::from(k) * dt)).x;
            }
            prop_assert!((v - slope).abs() < 1e-9 * slope.abs().max(1.0), "{v} vs {slope}");
        }

        /// Any sequence of samples, however hostile, leaves a finite state.
        #[test]
        fn the_state_stays_finite(samples in proptest::collection::vec(
            prop_oneof![any::<f32>(), Just(f32::NAN), Just(f32::INFINITY), -1e3_f32..1e3], 1..64)) {
            let est = VelocityEstimator::<f32, 1>::new([40.0], 1e-3).unwrap();
            let mut s = est.at_rest();
            for q in samples {
                let v = est.update(&mut s, &nalgebra::Vector1::new(q));
                prop_assert!(v.x.is_finite() && s.previous.x.is_finite());
            }
        }
    }
}
