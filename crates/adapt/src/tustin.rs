//! The Tustin (bilinear) first-order element that integrates every adaptive integral gain.

use nalgebra::SMatrix;
use sac_scalar::{ParamError, Real, check_all, check_non_negative, check_positive};

/// Coefficients of `R × C` independent first-order elements (a vector when `C` = 1, the default;
/// the controllers use one element per task channel, `R` = P axes by `C` = 2) k̇ = γ u − σ k (transfer function
/// γ/(s + σ)), discretised with the bilinear transform at sample time T (docs/model.md §5):
///
/// ```text
/// k[n] = ( (1 − σT/2) k[n−1] + γ (T/2) (u[n] + u[n−1]) ) / (1 + σT/2),   k[−1] = u[−1] = 0
/// ```
///
/// Both quotients are precomputed at construction, so a step is two multiplications and two
/// additions per element. With σ = 0 the element is the trapezoidal integral of γ u. With σ > 0
/// (the σ-modification of eqs. 23, 26, 28) it is a stable low-pass filter: a bounded regressor
/// gives a bounded gain, |k| ≤ γ max|u| / σ.
///
/// ```
/// use nalgebra::Vector1;
/// use sac_adapt::{Tustin, TustinState};
/// let t = Tustin::<f64, 1>::new([2.0], [0.0], 0.1).unwrap();
/// let mut s = TustinState::default();
/// t.step(&mut s, &Vector1::new(1.0)); // k = 2 · 0.05 · (1 + 0) = 0.1
/// let k = t.step(&mut s, &Vector1::new(1.0)); // k = 0.1 + 2 · 0.05 · (1 + 1) = 0.3
/// assert!((k.x - 0.3).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tustin<T: Real, const R: usize, const C: usize = 1> {
    /// (1 − σT/2) / (1 + σT/2)
    pole: SMatrix<T, R, C>,
    /// γ (T/2) / (1 + σT/2)
    gain: SMatrix<T, R, C>,
}

/// The state of a [`Tustin`] bank: the last output k\[n−1\] and the last input u\[n−1\].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TustinState<T: Real, const R: usize, const C: usize = 1> {
    /// k\[n−1\]: the integral gains as last computed.
    pub k: SMatrix<T, R, C>,
    /// u\[n−1\]: the regressors of the previous step.
    pub u_prev: SMatrix<T, R, C>,
}

impl<T: Real, const R: usize, const C: usize> Default for TustinState<T, R, C> {
    /// k\[−1\] = u\[−1\] = 0.
    fn default() -> Self {
        Self {
            k: SMatrix::zeros(),
            u_prev: SMatrix::zeros(),
        }
    }
}

impl<T: Real, const R: usize, const C: usize> Tustin<T, R, C> {
    /// Elements with adaptation rates `gamma` (≥ 0), leakage `sigma` (≥ 0) and sample time `dt`
    /// (> 0); `gamma` and `sigma` are arrays (`[T; R]`, or `[[T; R]; C]` column by column) or
    /// matrices. Errors name `gamma`, `sigma` or `dt`; builders check their own field names
    /// first.
    pub fn new(
        gamma: impl Into<SMatrix<T, R, C>>,
        sigma: impl Into<SMatrix<T, R, C>>,
        dt: T,
    ) -> Result<Self, ParamError> {
        let (gamma, sigma) = (gamma.into(), sigma.into());
        check_all("gamma", &gamma, check_non_negative)?;
        check_all("sigma", &sigma, check_non_negative)?;
        check_positive("dt", dt)?;
        let half = dt * T::of(0.5);
        let den = sigma.map(|s| T::one() + s * half);
        let pole = sigma.map(|s| T::one() - s * half).component_div(&den);
        let gain = gamma.map(|g| g * half).component_div(&den);
        Ok(Self { pole, gain })
    }

    /// The state after one sample with input `u` = u\[n\]; its `k` is k\[n\]. Pure: the caller
    /// decides whether to keep it (the controllers' guards may not).
    #[inline(always)]
    pub fn next(&self, state: &TustinState<T, R, C>, u: &SMatrix<T, R, C>) -> TustinState<T, R, C> {
        let k = self.pole.component_mul(&state.k) + self.gain.component_mul(&(u + state.u_prev));
        TustinState { k, u_prev: *u }
    }

    /// Advances every element by one sample with input `u` = u\[n\]; returns k\[n\].
    #[inline(always)]
    pub fn step(&self, state: &mut TustinState<T, R, C>, u: &SMatrix<T, R, C>) -> SMatrix<T, R, C> {
        *state = self.next(state, u);
        state.k
    }
}
