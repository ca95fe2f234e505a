//! One decentralized adaptive gain K = K_P + K_I = W diag(k_P + k_I) (docs/model.md §5,
//! eqs. 19–28).

use nalgebra::Vector4;
use sac_scalar::{ParamError, Real, check_each, check_non_negative};

use crate::guard::{ActiveLimits, clip_gains};
use crate::tustin::{Tustin, TustinState};

/// The adaptation law of one gain matrix, element form (docs/model.md §5, "How we read
/// eqs. 22–28"):
///
/// ```text
/// k_P,i = γ_P,i r_i          k̇_I,i = γ_I,i r_i − σ_i k_I,i        i = 1..4
/// ```
///
/// where the regressor r_i = e_i s_i is the tracking error times the signal the gain multiplies
/// (s = e_y for K_e, x_m for K_x, u_m for K_u). Each element sees only its own channel: that is
/// what makes the controller decentralized. The integral part is a [`Tustin`] element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveGain<T: Real> {
    gamma_p: Vector4<T>,
    integral: Tustin<T, 4>,
}

/// The values of one adaptive gain at a step: its proportional and integral elements.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct GainElements<T: Real> {
    /// k_P,i = γ_P,i r_i.
    pub p: Vector4<T>,
    /// k_I,i, the Tustin integral of γ_I,i r_i − σ_i k_I,i.
    pub i: Vector4<T>,
}

impl<T: Real> GainElements<T> {
    /// The total gain elements k_P,i + k_I,i.
    #[inline(always)]
    pub fn total(&self) -> Vector4<T> {
        self.p + self.i
    }
}

/// The field names of one gain's parameters, as builders and scenario files spell them.
pub(crate) struct GainFields {
    pub gamma_p: &'static str,
    pub gamma_i: &'static str,
    pub sigma: &'static str,
}

impl<T: Real> AdaptiveGain<T> {
    /// Validates γ_P ≥ 0, γ_I ≥ 0, σ ≥ 0 (all finite), naming the failing field.
    pub(crate) fn new(
        names: &GainFields,
        gamma_p: [T; 4],
        gamma_i: [T; 4],
        sigma: [T; 4],
        dt: T,
    ) -> Result<Self, ParamError> {
        check_each(names.gamma_p, gamma_p, check_non_negative)?;
        check_each(names.gamma_i, gamma_i, check_non_negative)?;
        check_each(names.sigma, sigma, check_non_negative)?;
        let integral = Tustin::new(gamma_i, sigma, dt)?;
        Ok(Self {
            gamma_p: Vector4::from(gamma_p),
            integral,
        })
    }

    /// Adapts from `regressor` (e_i s_i): this step's elements and the integral state to keep
    /// if the step goes through. With bounded gains, both parts are clipped to ±`limits.gain`
    /// (the integral state too, so it cannot wind beyond the bound).
    #[inline(always)]
    pub(crate) fn next(
        &self,
        state: &TustinState<T, 4>,
        regressor: &Vector4<T>,
        limits: &ActiveLimits<T>,
    ) -> (GainElements<T>, TustinState<T, 4>) {
        let mut integral = self.integral.next(state, regressor);
        let mut p = self.gamma_p.component_mul(regressor);
        // One test of the bound per gain; the unbounded presets pay nothing else.
        if let Some(bound) = limits.gain {
            integral.k = clip_gains(integral.k, bound);
            p = clip_gains(p, bound);
        }
        (GainElements { p, i: integral.k }, integral)
    }
}
