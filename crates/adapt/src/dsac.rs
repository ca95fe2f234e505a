//! Decentralized simple adaptive control, DSAC (docs/model.md §5, eqs. 18–28): the paper's
//! contribution.

use nalgebra::{Vector2, Vector4};
use sac_plant::Kinematics;
use sac_refmodel::ReferenceModel;
use sac_scalar::{ParamError, Real};

use crate::gain::{AdaptiveGain, GainElements, GainFields};
use crate::guard::{Limits, hold_growth};
use crate::tracking::{StepOutput, Tracker};
use crate::tustin::TustinState;

/// The parameters of a DSAC controller: the builder. Every field is public; [`build`](Self::build)
/// validates them all and names the first bad one.
///
/// Each `[T; 4]` is the diagonal of one of the 4×4 matrices of docs/model.md §5, in channel order
/// `[x, y, ẋ, ẏ]`. Rates γ and leakages σ must be finite and ≥ 0; `dt`, `omega_n`, `zeta` > 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DsacParams<T> {
    /// Sample time T \[s\] (controller and reference model).
    pub dt: T,
    /// Reference model natural frequency ωn \[rad/s\].
    pub omega_n: T,
    /// Reference model damping ratio ζ.
    pub zeta: T,
    /// Γ_Pe: proportional rate of the error gain K_e (eq. 22).
    pub gamma_pe: [T; 4],
    /// Γ_Ie: integral rate of K_e (eq. 23).
    pub gamma_ie: [T; 4],
    /// σ_e: leakage of K_Ie (eq. 23).
    pub sigma_e: [T; 4],
    /// Γ_Px: proportional rate of the state gain K_x (eq. 25).
    pub gamma_px: [T; 4],
    /// Γ_Ix: integral rate of K_x (eq. 26).
    pub gamma_ix: [T; 4],
    /// σ_x: leakage of K_Ix (eq. 26).
    pub sigma_x: [T; 4],
    /// Γ_Pu: proportional rate of the input gain K_u (eq. 27).
    pub gamma_pu: [T; 4],
    /// Γ_Iu: integral rate of K_u (eq. 28).
    pub gamma_iu: [T; 4],
    /// σ_u: leakage of K_Iu (eq. 28).
    pub sigma_u: [T; 4],
    /// Optional torque and gain limits ([`Limits::none`] in the preset; see [`guard`](crate::guard)).
    pub limits: Limits<T>,
}

impl<T: Real> DsacParams<T> {
    /// The paper's case 3 (docs/model.md §6): Γ_Pe = Γ_Ie = diag(1500, 1500, 125, 125),
    /// σ_e = 0.018, Γ_Px = Γ_Ix = Γ_Pu = Γ_Iu = 100, σ_x = σ_u = 0.5; ωn = 10 rad/s, ζ = 0.9;
    /// T = 1 ms (docs/model.md §8.1).
    pub fn paper() -> Self {
        let c = |v: f64| [T::of(v); 4];
        let e = [T::of(1500.0), T::of(1500.0), T::of(125.0), T::of(125.0)];
        Self {
            dt: T::of(1e-3),
            omega_n: T::of(10.0),
            zeta: T::of(0.9),
            gamma_pe: e,
            gamma_ie: e,
            sigma_e: c(0.018),
            gamma_px: c(100.0),
            gamma_ix: c(100.0),
            sigma_x: c(0.5),
            gamma_pu: c(100.0),
            gamma_iu: c(100.0),
            sigma_u: c(0.5),
            limits: Limits::none(),
        }
    }

    /// Validates the parameters and builds the controller for the arm `kinematics`.
    pub fn build<K: Kinematics<T>>(self, kinematics: K) -> Result<Dsac<T, K>, ParamError> {
        let tracker = Tracker::new(kinematics, self.omega_n, self.zeta, self.dt, &self.limits)?;
        let fields = |gamma_p, gamma_i, sigma| GainFields {
            gamma_p,
            gamma_i,
            sigma,
        };
        let k_e = AdaptiveGain::new(
            &fields("gamma_pe", "gamma_ie", "sigma_e"),
            self.gamma_pe,
            self.gamma_ie,
            self.sigma_e,
            self.dt,
        )?;
        let k_x = AdaptiveGain::new(
            &fields("gamma_px", "gamma_ix", "sigma_x"),
            self.gamma_px,
            self.gamma_ix,
            self.sigma_x,
            self.dt,
        )?;
        let k_u = AdaptiveGain::new(
            &fields("gamma_pu", "gamma_iu", "sigma_u"),
            self.gamma_pu,
            self.gamma_iu,
            self.sigma_u,
            self.dt,
        )?;
        Ok(Dsac {
            params: self,
            tracker,
            k_e,
            k_x,
            k_u,
        })
    }
}

/// A DSAC controller's configuration: immutable once built (see [`DsacParams::build`]).
///
/// ```text
/// τ = Jᵀ(q) W [ k_e ∘ e_y + k_x ∘ x_m + k_u ∘ u_m ]        (eq. 18, element form)
/// ```
///
/// One configuration can drive any number of [`DsacState`]s.
#[derive(Clone, Copy, Debug)]
pub struct Dsac<T: Real, K> {
    params: DsacParams<T>,
    tracker: Tracker<T, K>,
    k_e: AdaptiveGain<T>,
    k_x: AdaptiveGain<T>,
    k_u: AdaptiveGain<T>,
}

/// Everything a DSAC controller changes from step to step: 28 scalars (112 bytes in `f32`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DsacState<T: Real> {
    /// The reference model state x_m\[n\] = y_m\[n\], `[x, y, ẋ, ẏ]`.
    pub x_m: Vector4<T>,
    /// Integral part of K_e and its previous regressor.
    pub k_ie: TustinState<T, 4>,
    /// Integral part of K_x and its previous regressor.
    pub k_ix: TustinState<T, 4>,
    /// Integral part of K_u and its previous regressor.
    pub k_iu: TustinState<T, 4>,
}

impl<T: Real> DsacState<T> {
    /// The reference model at rest at the point (x, y); all integral gains and regressors zero.
    pub fn at_rest(x: T, y: T) -> Self {
        Self {
            x_m: ReferenceModel::at_rest(x, y),
            k_ie: TustinState::default(),
            k_ix: TustinState::default(),
            k_iu: TustinState::default(),
        }
    }
}

/// DSAC's gains at one step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DsacGains<T: Real> {
    /// K_e = K_Pe + K_Ie (eqs. 19, 22–23).
    pub e: GainElements<T>,
    /// K_x = K_Px + K_Ix (eqs. 20, 25–26).
    pub x: GainElements<T>,
    /// K_u = K_Pu + K_Iu (eqs. 21, 27–28).
    pub u: GainElements<T>,
}

impl<T: Real, K: Kinematics<T>> Dsac<T, K> {
    /// The validated parameters.
    pub fn params(&self) -> &DsacParams<T> {
        &self.params
    }

    /// The arm's kinematics the controller uses.
    pub fn kinematics(&self) -> &K {
        &self.tracker.kinematics
    }

    /// The discretised reference model.
    pub fn reference_model(&self) -> &ReferenceModel<T> {
        &self.tracker.model
    }

    /// The initial state of docs/model.md §8.3 for an arm at rest at `q`: the reference model at
    /// rest at the end-effector's position Γ(q), all integral gains zero.
    pub fn initial_state(&self, q: &Vector2<T>) -> DsacState<T> {
        let p = self.tracker.kinematics.position(q);
        DsacState::at_rest(p.x, p.y)
    }

    /// One control step at t = nT, guarded as [`guard`](crate::guard) describes, in the order of
    /// docs/model.md §8.2: output y and error e_y = y_m\[n\] − y; regressors e_i e_i, e_i x_mi,
    /// e_i u_mi; P gains and Tustin I gains (eqs. 22–23, 25–28); τ\[n\] = Jᵀ F (eq. 18); then
    /// the reference model advances to x_m\[n+1\] with `u_m` held.
    ///
    /// `q`, `q_dot` are the measured joint positions and velocities, `u_m = [x_d; ẋ_d]` the
    /// command. No allocation, no panic.
    #[inline]
    pub fn step(
        &self,
        state: &mut DsacState<T>,
        q: &Vector2<T>,
        q_dot: &Vector2<T>,
        u_m: &Vector4<T>,
    ) -> StepOutput<T, DsacGains<T>> {
        let limits = &self.tracker.limits;
        let (out, adapted) = self
            .tracker
            .step(&mut state.x_m, q, q_dot, u_m, |e_y, x_m| {
                let (e, k_ie) = self.k_e.next(&state.k_ie, &e_y.component_mul(e_y), limits);
                let (x, k_ix) = self.k_x.next(&state.k_ix, &e_y.component_mul(x_m), limits);
                let (u, k_iu) = self.k_u.next(&state.k_iu, &e_y.component_mul(u_m), limits);
                let v = e.total().component_mul(e_y)
                    + x.total().component_mul(x_m)
                    + u.total().component_mul(u_m);
                (v, DsacGains { e, x, u }, (k_ie, k_ix, k_iu))
            });
        if let Some((k_ie, k_ix, k_iu)) = adapted {
            state.k_ie = hold_growth(out.saturated, &state.k_ie, k_ie);
            state.k_ix = hold_growth(out.saturated, &state.k_ix, k_ix);
            state.k_iu = hold_growth(out.saturated, &state.k_iu, k_iu);
        }
        out
    }

    /// Restarts adaptation: integral gains and remembered regressors to zero (x_m kept).
    pub fn reset_adaptation(&self, state: &mut DsacState<T>) {
        state.k_ie = TustinState::default();
        state.k_ix = TustinState::default();
        state.k_iu = TustinState::default();
    }

    /// Re-seeds the reference model at the measured output [Γ(q); J(q) q̇] (bumpless start).
    pub fn reseed(&self, state: &mut DsacState<T>, q: &Vector2<T>, q_dot: &Vector2<T>) {
        state.x_m = self.tracker.output(q, q_dot);
    }
}

crate::tracking::impl_controller!(Dsac, DsacState, DsacGains<T>);
