//! One decentralized adaptive gain K = K_P + K_I = W diag(k_P + k_I) (docs/model.md §5,
//! eqs. 19–28).

use sac_kinematics::Channels;
use sac_scalar::{ParamError, Real, check_all, check_non_negative};

use crate::guard::clip_gains;
use crate::tustin::{Tustin, TustinState};

/// The adaptation law of one gain matrix, element form (docs/model.md §5, "How we read
/// eqs. 22–28"):
///
/// ```text
/// k_P,i = γ_P,i r_i          k̇_I,i = γ_I,i r_i − σ_i k_I,i        i = 1..2P
/// ```
///
/// where the regressor r_i = e_i s_i is the tracking error times the signal the gain multiplies
/// (s = e_y for K_e, x_m for K_x, u_m for K_u). Each element sees only its own channel: that is
/// what makes the controller decentralized. The integral part is a [`Tustin`] element per
/// channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct AdaptiveGain<T: Real, const P: usize> {
    gamma_p: Channels<T, P>,
    integral: Tustin<T, P, 2>,
}

/// The values of one adaptive gain at a step, one element per channel (`[positions...,
/// velocities...]`): its proportional and integral parts.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct GainElements<T: Real, const P: usize = 2> {
    /// k_P,i = γ_P,i r_i.
    pub p: Channels<T, P>,
    /// k_I,i, the Tustin integral of γ_I,i r_i − σ_i k_I,i.
    pub i: Channels<T, P>,
}

impl<T: Real, const P: usize> Default for GainElements<T, P> {
    /// Zero gains.
    fn default() -> Self {
        Self {
            p: Channels::zeros(),
            i: Channels::zeros(),
        }
    }
}

impl<T: Real, const P: usize> GainElements<T, P> {
    /// The total gain elements k_P,i + k_I,i.
    #[inline(always)]
    pub fn total(&self) -> Channels<T, P> {
        self.p + self.i
    }
}

/// One gain's rates and leakage as its parameters hold them (`[positions, velocities]`), with
/// the field names an error reports.
pub(crate) struct GainRates<T, const P: usize> {
    pub gamma_p: (&'static str, [[T; P]; 2]),
    pub gamma_i: (&'static str, [[T; P]; 2]),
    pub sigma: (&'static str, [[T; P]; 2]),
}

impl<T: Real, const P: usize> AdaptiveGain<T, P> {
    /// Validates γ_P ≥ 0, γ_I ≥ 0, σ ≥ 0 (all finite), naming the failing field.
    pub(crate) fn new(rates: GainRates<T, P>, dt: T) -> Result<Self, ParamError> {
        let channels = |(name, v): (&'static str, [[T; P]; 2])| {
            let v = Channels::from(v);
            check_all(name, &v, check_non_negative).map(|()| v)
        };
        let gamma_p = channels(rates.gamma_p)?;
        let gamma_i = channels(rates.gamma_i)?;
        let sigma = channels(rates.sigma)?;
        let integral = Tustin::new(gamma_i, sigma, dt)?;
        Ok(Self { gamma_p, integral })
    }

    /// Adapts from `regressor` (e_i s_i): this step's elements and the integral state to keep
    /// if the step goes through. With a gain bound, both parts are clipped to ±`bound` (the
    /// integral state too, so it cannot wind beyond the bound).
    #[inline(always)]
    pub(crate) fn next(
        &self,
        state: &TustinState<T, P, 2>,
        regressor: &Channels<T, P>,
        bound: Option<T>,
    ) -> (GainElements<T, P>, TustinState<T, P, 2>) {
        let mut integral = self.integral.next(state, regressor);
        let mut p = self.gamma_p.component_mul(regressor);
        // One test of the bound per gain; the unbounded presets pay nothing else.
        if let Some(bound) = bound {
            integral.k = clip_gains(integral.k, bound);
            p = clip_gains(p, bound);
        }
        (GainElements { p, i: integral.k }, integral)
    }
}
