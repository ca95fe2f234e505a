//! Decentralized modified simple adaptive control, DMSAC (docs/model.md §6 case 1, eq. 29; the
//! paper's ref. \[9\]).

use sac_kinematics::{Channels, Kinematics};
use sac_scalar::{ParamError, Real};

use crate::gain::{AdaptiveGain, GainElements, GainRates};
use crate::guard::hold_growth;
use crate::tracking::{Law, State, Tracker, TrackingParams};
use crate::tustin::TustinState;

/// The parameters of a DMSAC controller: the builder ([`build`](Self::build) validates and names
/// the first bad field). Diagonals as `[positions, velocities]`, as in
/// [`DsacParams`](crate::DsacParams).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(bound(
        serialize = "T: serde::Serialize, [T; N]: serde::Serialize, [[T; P]; 2]: serde::Serialize",
        deserialize = "T: serde::Deserialize<'de>, [T; N]: serde::Deserialize<'de>, [[T; P]; 2]: serde::Deserialize<'de>"
    ))
)]
pub struct DmsacParams<T, const N: usize = 2, const P: usize = 2> {
    /// Sample time, reference model, limits and options shared by every controller.
    pub tracking: TrackingParams<T, N>,
    /// Γ_Pe: proportional rate of K_e (eq. 22).
    pub gamma_pe: [[T; P]; 2],
    /// Γ_Ie: integral rate of K_e (eq. 23).
    pub gamma_ie: [[T; P]; 2],
    /// σ_e: leakage of K_Ie (eq. 23).
    pub sigma_e: [[T; P]; 2],
}

impl<T: Real, const N: usize, const P: usize> DmsacParams<T, N, P> {
    /// The paper's case 1 (docs/model.md §6) on every task axis: Γ_Pe = 120 on positions, 15 on
    /// velocities, Γ_Ie = 180 and 30, σ_e = 0.018; the paper's [`TrackingParams`].
    pub fn paper() -> Self {
        let d = |a: f64, b: f64| [[T::of(a); P], [T::of(b); P]];
        Self {
            tracking: TrackingParams::paper(),
            gamma_pe: d(120.0, 15.0),
            gamma_ie: d(180.0, 30.0),
            sigma_e: d(0.018, 0.018),
        }
    }

    /// Validates the parameters and builds the controller for the arm `kinematics`.
    pub fn build<K: Kinematics<T, N, P>>(
        self,
        kinematics: K,
    ) -> Result<Dmsac<T, K, N, P>, ParamError> {
        Tracker::new(kinematics, &self)
    }
}

/// A DMSAC controller ([`Tracker`] with [`DmsacLaw`]): `τ = Jᵀ(q) W (k_e ∘ e_y)` (eq. 29), K_e
/// adapted by eqs. 22–23.
pub type Dmsac<T, K, const N: usize = 2, const P: usize = 2> =
    Tracker<T, K, DmsacLaw<T, N, P>, N, P>;

/// Everything a DMSAC controller changes from step to step: 6P scalars (48 bytes in `f32` for
/// P = 2).
pub type DmsacState<T, const P: usize = 2> = State<T, DmsacAdaptation<T, P>, P>;

/// What DMSAC adapts: the integral part of K_e and its previous regressor.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DmsacAdaptation<T: Real, const P: usize = 2> {
    /// Integral part of K_e and its previous regressor.
    pub k_ie: TustinState<T, P, 2>,
}

/// The DMSAC law (eq. 29): one adaptive gain, on the error.
#[derive(Clone, Copy, Debug)]
pub struct DmsacLaw<T: Real, const N: usize = 2, const P: usize = 2> {
    params: DmsacParams<T, N, P>,
    k_e: AdaptiveGain<T, P>,
}

impl<T: Real, const N: usize, const P: usize> Law<T, N, P> for DmsacLaw<T, N, P> {
    type Params = DmsacParams<T, N, P>;
    type Adaptation = DmsacAdaptation<T, P>;
    type Gains = GainElements<T, P>;

    fn new(p: &DmsacParams<T, N, P>) -> Result<Self, ParamError> {
        let rates = GainRates {
            gamma_p: ("gamma_pe", p.gamma_pe),
            gamma_i: ("gamma_ie", p.gamma_ie),
            sigma: ("sigma_e", p.sigma_e),
        };
        Ok(Self {
            params: *p,
            k_e: AdaptiveGain::new(rates, p.tracking.dt)?,
        })
    }

    fn params(&self) -> &DmsacParams<T, N, P> {
        &self.params
    }

    fn tracking(params: &DmsacParams<T, N, P>) -> &TrackingParams<T, N> {
        &params.tracking
    }

    /// Regressor e_i e_i; P gain and Tustin I gain (eqs. 22–23); v = k_e ∘ e_y.
    #[inline(always)]
    fn signals(
        &self,
        a: &DmsacAdaptation<T, P>,
        e_y: &Channels<T, P>,
        _x_m: &Channels<T, P>,
        _u_m: &Channels<T, P>,
        bound: Option<T>,
    ) -> (Channels<T, P>, GainElements<T, P>, DmsacAdaptation<T, P>) {
        let (gains, k_ie) = self.k_e.next(&a.k_ie, &e_y.component_mul(e_y), bound);
        (
            gains.total().component_mul(e_y),
            gains,
            DmsacAdaptation { k_ie },
        )
    }

    #[inline(always)]
    fn commit(a: &mut DmsacAdaptation<T, P>, next: DmsacAdaptation<T, P>, saturated: bool) {
        a.k_ie = hold_growth(saturated, &a.k_ie, next.k_ie);
    }
}
