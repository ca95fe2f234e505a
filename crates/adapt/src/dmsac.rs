//! Decentralized modified simple adaptive control, DMSAC (docs/model.md §6 case 1, eq. 29; the
//! paper's ref. \[9\]).

use nalgebra::{Vector2, Vector4};
use sac_plant::Kinematics;
use sac_refmodel::ReferenceModel;
use sac_scalar::{ParamError, Real};

use crate::gain::{AdaptiveGain, GainElements, GainFields};
use crate::guard::{Limits, hold_growth};
use crate::tracking::{StepOutput, Tracker};
use crate::tustin::TustinState;

/// The parameters of a DMSAC controller: the builder ([`build`](Self::build) validates and names
/// the first bad field). Diagonals in channel order `[x, y, ẋ, ẏ]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DmsacParams<T> {
    /// Sample time T \[s\].
    pub dt: T,
    /// Reference model natural frequency ωn \[rad/s\].
    pub omega_n: T,
    /// Reference model damping ratio ζ.
    pub zeta: T,
    /// Γ_Pe: proportional rate of K_e (eq. 22).
    pub gamma_pe: [T; 4],
    /// Γ_Ie: integral rate of K_e (eq. 23).
    pub gamma_ie: [T; 4],
    /// σ_e: leakage of K_Ie (eq. 23).
    pub sigma_e: [T; 4],
    /// Optional torque and gain limits ([`Limits::none`] in the preset; see [`guard`](crate::guard)).
    pub limits: Limits<T>,
}

impl<T: Real> DmsacParams<T> {
    /// The paper's case 1 (docs/model.md §6): Γ_Pe = diag(120, 120, 15, 15),
    /// Γ_Ie = diag(180, 180, 30, 30), σ_e = 0.018; ωn = 10 rad/s, ζ = 0.9; T = 1 ms
    /// (docs/model.md §8.1).
    pub fn paper() -> Self {
        let d = |a: f64, b: f64| [T::of(a), T::of(a), T::of(b), T::of(b)];
        Self {
            dt: T::of(1e-3),
            omega_n: T::of(10.0),
            zeta: T::of(0.9),
            gamma_pe: d(120.0, 15.0),
            gamma_ie: d(180.0, 30.0),
            sigma_e: [T::of(0.018); 4],
            limits: Limits::none(),
        }
    }

    /// Validates the parameters and builds the controller for the arm `kinematics`.
    pub fn build<K: Kinematics<T>>(self, kinematics: K) -> Result<Dmsac<T, K>, ParamError> {
        let tracker = Tracker::new(kinematics, self.omega_n, self.zeta, self.dt, &self.limits)?;
        let k_e = AdaptiveGain::new(
            &GainFields {
                gamma_p: "gamma_pe",
                gamma_i: "gamma_ie",
                sigma: "sigma_e",
            },
            self.gamma_pe,
            self.gamma_ie,
            self.sigma_e,
            self.dt,
        )?;
        Ok(Dmsac {
            params: self,
            tracker,
            k_e,
        })
    }
}

/// A DMSAC controller's configuration: `τ = Jᵀ(q) W (k_e ∘ e_y)` (eq. 29), K_e adapted by eqs. 22–23.
#[derive(Clone, Copy, Debug)]
pub struct Dmsac<T: Real, K> {
    params: DmsacParams<T>,
    tracker: Tracker<T, K>,
    k_e: AdaptiveGain<T>,
}

/// Everything a DMSAC controller changes from step to step: 12 scalars (48 bytes in `f32`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DmsacState<T: Real> {
    /// The reference model state x_m\[n\] = y_m\[n\].
    pub x_m: Vector4<T>,
    /// Integral part of K_e and its previous regressor.
    pub k_ie: TustinState<T, 4>,
}

impl<T: Real> DmsacState<T> {
    /// The reference model at rest at the point (x, y); integral gains zero.
    pub fn at_rest(x: T, y: T) -> Self {
        Self {
            x_m: ReferenceModel::at_rest(x, y),
            k_ie: TustinState::default(),
        }
    }
}

impl<T: Real, K: Kinematics<T>> Dmsac<T, K> {
    /// The validated parameters.
    pub fn params(&self) -> &DmsacParams<T> {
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

    /// The initial state of docs/model.md §8.3 for an arm at rest at `q`.
    pub fn initial_state(&self, q: &Vector2<T>) -> DmsacState<T> {
        let p = self.tracker.kinematics.position(q);
        DmsacState::at_rest(p.x, p.y)
    }

    /// One control step, guarded and ordered as [`Dsac::step`](crate::Dsac::step).
    #[inline]
    pub fn step(
        &self,
        state: &mut DmsacState<T>,
        q: &Vector2<T>,
        q_dot: &Vector2<T>,
        u_m: &Vector4<T>,
    ) -> StepOutput<T, GainElements<T>> {
        let limits = &self.tracker.limits;
        let (out, adapted) = self.tracker.step(&mut state.x_m, q, q_dot, u_m, |e_y, _| {
            let (gains, k_ie) = self.k_e.next(&state.k_ie, &e_y.component_mul(e_y), limits);
            (gains.total().component_mul(e_y), gains, k_ie)
        });
        if let Some(k_ie) = adapted {
            state.k_ie = hold_growth(out.saturated, &state.k_ie, k_ie);
        }
        out
    }

    /// Restarts adaptation: integral gains and remembered regressors to zero (x_m kept).
    pub fn reset_adaptation(&self, state: &mut DmsacState<T>) {
        state.k_ie = TustinState::default();
    }

    /// Re-seeds the reference model at the measured output [Γ(q); J(q) q̇] (bumpless start).
    pub fn reseed(&self, state: &mut DmsacState<T>, q: &Vector2<T>, q_dot: &Vector2<T>) {
        state.x_m = self.tracker.output(q, q_dot);
    }
}

crate::tracking::impl_controller!(Dmsac, DmsacState, GainElements<T>);
