//! Decentralized simple adaptive control, DSAC (docs/model.md §5, eqs. 18–28): the paper's
//! contribution.

use sac_kinematics::{Channels, Kinematics};
use sac_scalar::{ParamError, Real};

use crate::gain::{AdaptiveGain, GainElements, GainRates};
use crate::guard::hold_growth;
use crate::tracking::{Law, State, Tracker, TrackingParams};
use crate::tustin::TustinState;

/// The parameters of a DSAC controller for `N` joints and `P` task axes: the builder. Every
/// field is public; [`build`](Self::build) validates them all and names the first bad one.
///
/// Each `[[T; P]; 2]` is the diagonal of one of the 2P×2P matrices of docs/model.md §5, as
/// `[positions, velocities]` — for the paper's arm `[[x, y], [ẋ, ẏ]]`. Rates γ and leakages σ
/// must be finite and ≥ 0.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(bound(
        serialize = "T: serde::Serialize, [T; N]: serde::Serialize, [[T; P]; 2]: serde::Serialize",
        deserialize = "T: serde::Deserialize<'de>, [T; N]: serde::Deserialize<'de>, [[T; P]; 2]: serde::Deserialize<'de>"
    ))
)]
pub struct DsacParams<T, const N: usize = 2, const P: usize = 2> {
    /// Sample time, reference model, limits and options shared by every controller.
    pub tracking: TrackingParams<T, N>,
    /// Γ_Pe: proportional rate of the error gain K_e (eq. 22).
    pub gamma_pe: [[T; P]; 2],
    /// Γ_Ie: integral rate of K_e (eq. 23).
    pub gamma_ie: [[T; P]; 2],
    /// σ_e: leakage of K_Ie (eq. 23).
    pub sigma_e: [[T; P]; 2],
    /// Γ_Px: proportional rate of the state gain K_x (eq. 25).
    pub gamma_px: [[T; P]; 2],
    /// Γ_Ix: integral rate of K_x (eq. 26).
    pub gamma_ix: [[T; P]; 2],
    /// σ_x: leakage of K_Ix (eq. 26).
    pub sigma_x: [[T; P]; 2],
    /// Γ_Pu: proportional rate of the input gain K_u (eq. 27).
    pub gamma_pu: [[T; P]; 2],
    /// Γ_Iu: integral rate of K_u (eq. 28).
    pub gamma_iu: [[T; P]; 2],
    /// σ_u: leakage of K_Iu (eq. 28).
    pub sigma_u: [[T; P]; 2],
}

impl<T: Real, const N: usize, const P: usize> DsacParams<T, N, P> {
    /// The paper's case 3 (docs/model.md §6) on every task axis: Γ_Pe = Γ_Ie = 1500 on
    /// positions, 125 on velocities, σ_e = 0.018, Γ_Px = Γ_Ix = Γ_Pu = Γ_Iu = 100,
    /// σ_x = σ_u = 0.5; the paper's [`TrackingParams`] (T = 1 ms, ωn = 10 rad/s, ζ = 0.9).
    pub fn paper() -> Self {
        let c = |v: f64| [[T::of(v); P]; 2];
        let e = [[T::of(1500.0); P], [T::of(125.0); P]];
        Self {
            tracking: TrackingParams::paper(),
            gamma_pe: e,
            gamma_ie: e,
            sigma_e: c(0.018),
            gamma_px: c(100.0),
            gamma_ix: c(100.0),
            sigma_x: c(0.5),
            gamma_pu: c(100.0),
            gamma_iu: c(100.0),
            sigma_u: c(0.5),
        }
    }

    /// Validates the parameters and builds the controller for the arm `kinematics`.
    pub fn build<K: Kinematics<T, N, P>>(
        self,
        kinematics: K,
    ) -> Result<Dsac<T, K, N, P>, ParamError> {
        Tracker::new(kinematics, &self)
    }
}

/// A DSAC controller ([`Tracker`] with [`DsacLaw`]), immutable once built (see
/// [`DsacParams::build`]):
///
/// ```text
/// τ = Jᵀ(q) W [ k_e ∘ e_y + k_x ∘ x_m + k_u ∘ u_m ]        (eq. 18, element form)
/// ```
pub type Dsac<T, K, const N: usize = 2, const P: usize = 2> = Tracker<T, K, DsacLaw<T, N, P>, N, P>;

/// Everything a DSAC controller changes from step to step: 14P scalars (112 bytes in `f32` for
/// the paper's P = 2).
pub type DsacState<T, const P: usize = 2> = State<T, DsacAdaptation<T, P>, P>;

/// What DSAC adapts: the three integral gains and their previous regressors.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DsacAdaptation<T: Real, const P: usize = 2> {
    /// Integral part of K_e and its previous regressor.
    pub k_ie: TustinState<T, P, 2>,
    /// Integral part of K_x and its previous regressor.
    pub k_ix: TustinState<T, P, 2>,
    /// Integral part of K_u and its previous regressor.
    pub k_iu: TustinState<T, P, 2>,
}

/// DSAC's gains at one step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct DsacGains<T: Real, const P: usize = 2> {
    /// K_e = K_Pe + K_Ie (eqs. 19, 22–23).
    pub e: GainElements<T, P>,
    /// K_x = K_Px + K_Ix (eqs. 20, 25–26).
    pub x: GainElements<T, P>,
    /// K_u = K_Pu + K_Iu (eqs. 21, 27–28).
    pub u: GainElements<T, P>,
}

/// The DSAC law (eqs. 18–28): three adaptive gains, on the error, the model state and the
/// command.
#[derive(Clone, Copy, Debug)]
pub struct DsacLaw<T: Real, const N: usize = 2, const P: usize = 2> {
    params: DsacParams<T, N, P>,
    k_e: AdaptiveGain<T, P>,
    k_x: AdaptiveGain<T, P>,
    k_u: AdaptiveGain<T, P>,
}

impl<T: Real, const N: usize, const P: usize> Law<T, N, P> for DsacLaw<T, N, P> {
    type Params = DsacParams<T, N, P>;
    type Adaptation = DsacAdaptation<T, P>;
    type Gains = DsacGains<T, P>;

    fn new(p: &DsacParams<T, N, P>) -> Result<Self, ParamError> {
        let dt = p.tracking.dt;
        let gain = |gamma_p, gamma_i, sigma| {
            AdaptiveGain::new(
                GainRates {
                    gamma_p,
                    gamma_i,
                    sigma,
                },
                dt,
            )
        };
        Ok(Self {
            params: *p,
            k_e: gain(
                ("gamma_pe", p.gamma_pe),
                ("gamma_ie", p.gamma_ie),
                ("sigma_e", p.sigma_e),
            )?,
            k_x: gain(
                ("gamma_px", p.gamma_px),
                ("gamma_ix", p.gamma_ix),
                ("sigma_x", p.sigma_x),
            )?,
            k_u: gain(
                ("gamma_pu", p.gamma_pu),
                ("gamma_iu", p.gamma_iu),
                ("sigma_u", p.sigma_u),
            )?,
        })
    }

    fn params(&self) -> &DsacParams<T, N, P> {
        &self.params
    }

    fn tracking(params: &DsacParams<T, N, P>) -> &TrackingParams<T, N> {
        &params.tracking
    }

    /// Regressors e_i e_i, e_i x_mi, e_i u_mi; P gains and Tustin I gains (eqs. 22–23, 25–28);
    /// v = k_e ∘ e_y + k_x ∘ x_m + k_u ∘ u_m.
    #[inline(always)]
    fn signals(
        &self,
        a: &DsacAdaptation<T, P>,
        e_y: &Channels<T, P>,
        x_m: &Channels<T, P>,
        u_m: &Channels<T, P>,
        bound: Option<T>,
    ) -> (Channels<T, P>, DsacGains<T, P>, DsacAdaptation<T, P>) {
        let (e, k_ie) = self.k_e.next(&a.k_ie, &e_y.component_mul(e_y), bound);
        let (x, k_ix) = self.k_x.next(&a.k_ix, &e_y.component_mul(x_m), bound);
        let (u, k_iu) = self.k_u.next(&a.k_iu, &e_y.component_mul(u_m), bound);
        let v = e.total().component_mul(e_y)
            + x.total().component_mul(x_m)
            + u.total().component_mul(u_m);
        (
            v,
            DsacGains { e, x, u },
            DsacAdaptation { k_ie, k_ix, k_iu },
        )
    }

    #[inline(always)]
    fn commit(a: &mut DsacAdaptation<T, P>, next: DsacAdaptation<T, P>, saturated: bool) {
        a.k_ie = hold_growth(saturated, &a.k_ie, next.k_ie);
        a.k_ix = hold_growth(saturated, &a.k_ix, next.k_ix);
        a.k_iu = hold_growth(saturated, &a.k_iu, next.k_iu);
    }
}
