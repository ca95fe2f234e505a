//! The parts every controller of this crate shares: the plant output and tracking error at the
//! start of a step, the torque at its end, and the step's output record.

use nalgebra::{Matrix2, Vector2, Vector4};
use sac_plant::Kinematics;
use sac_refmodel::ReferenceModel;
use sac_scalar::{ParamError, Real};

use crate::guard::{ActiveLimits, Fault, Limits, inputs_finite, results_finite};

/// The plant output y = [Γ(q); J(q) q̇] (eq. 8) and the Jacobian it came from.
#[inline]
pub(crate) fn measure<T: Real, K: Kinematics<T>>(
    kinematics: &K,
    q: &Vector2<T>,
    q_dot: &Vector2<T>,
) -> (Vector4<T>, Matrix2<T>) {
    let (p, j) = kinematics.position_jacobian(q);
    let v = j * q_dot;
    (Vector4::new(p.x, p.y, v.x, v.y), j)
}

/// The Cartesian force F = W v = [v₁ + v₃; v₂ + v₄] (W = [I₂ I₂], eq. 24) and the joint torque
/// τ = Jᵀ(q) F (eq. 18), from the per-channel control signals v.
#[inline]
pub(crate) fn torque<T: Real>(jacobian: &Matrix2<T>, v: &Vector4<T>) -> (Vector2<T>, Vector2<T>) {
    let force = Vector2::new(v.x + v.z, v.y + v.w);
    (force, jacobian.tr_mul(&force))
}

/// What a controller step returns: the torque to apply and what a user wants to see and log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutput<T: Real, G> {
    /// Joint torques τ\[n\] \[N·m\], to hold over the next sample.
    pub tau: Vector2<T>,
    /// The Cartesian force F \[N\] with τ = Jᵀ(q) F.
    pub force: Vector2<T>,
    /// The tracking error e_y = y_m − y (eq. 17), `[x, y, ẋ, ẏ]`.
    pub e_y: Vector4<T>,
    /// The reference model output y_m\[n\] the error was taken against.
    pub y_m: Vector4<T>,
    /// The controller's gains at this step.
    pub gains: G,
    /// `Some` when the step was ignored (τ = 0, state untouched; see [`guard`](crate::guard)).
    pub fault: Option<Fault>,
    /// `true` when a torque limit clipped τ (integral gains were then not allowed to grow).
    pub saturated: bool,
}

impl<T: Real, G: Default> StepOutput<T, G> {
    /// The output of an ignored step: zero torque and force, zero error, the unchanged model
    /// output, zero gains, and the reason.
    pub(crate) fn ignored(y_m: Vector4<T>, fault: Fault) -> Self {
        Self {
            tau: Vector2::zeros(),
            force: Vector2::zeros(),
            e_y: Vector4::zeros(),
            y_m,
            gains: G::default(),
            fault: Some(fault),
            saturated: false,
        }
    }
}

/// What every controller of this crate is built around: the arm's kinematics, the discretised
/// reference model and the prepared limits — and the frame of every step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tracker<T: Real, K> {
    pub(crate) kinematics: K,
    pub(crate) model: ReferenceModel<T>,
    pub(crate) limits: ActiveLimits<T>,
}

impl<T: Real, K: Kinematics<T>> Tracker<T, K> {
    /// Validates the reference model's `omega_n`, `zeta`, `dt`, then the `limits`.
    pub(crate) fn new(
        kinematics: K,
        omega_n: T,
        zeta: T,
        dt: T,
        limits: &Limits<T>,
    ) -> Result<Self, ParamError> {
        let model = ReferenceModel::new(omega_n, zeta, dt)?;
        Ok(Self {
            kinematics,
            model,
            limits: limits.activate()?,
        })
    }

    /// The measured output y = [Γ(q); J(q) q̇], for re-seeding the reference model.
    pub(crate) fn output(&self, q: &Vector2<T>, q_dot: &Vector2<T>) -> Vector4<T> {
        measure(&self.kinematics, q, q_dot).0
    }

    /// The frame of every step, in the order of docs/model.md §8.2 and guarded as
    /// [`guard`](crate::guard) describes: check the inputs; y, J(q) and e_y = y_m − y; the
    /// controller's `law(e_y, x_m)` gives the per-channel signals v, the gains to report and the
    /// tentative adaptation state; F, τ = Jᵀ F and x_m\[n+1\]; the result check; the torque limits.
    /// `x_m` advances only when the step goes through; the adaptation state to commit is returned
    /// (`None` for an ignored step).
    #[inline(always)]
    pub(crate) fn step<G: Default, A>(
        &self,
        x_m: &mut Vector4<T>,
        q: &Vector2<T>,
        q_dot: &Vector2<T>,
        u_m: &Vector4<T>,
        law: impl FnOnce(&Vector4<T>, &Vector4<T>) -> (Vector4<T>, G, A),
    ) -> (StepOutput<T, G>, Option<A>) {
        let y_m = *x_m;
        if !inputs_finite(q, q_dot, u_m) {
            return (StepOutput::ignored(y_m, Fault::NonFiniteInput), None);
        }
        let (y, jacobian) = measure(&self.kinematics, q, q_dot);
        let e_y = y_m - y;
        let (v, gains, adaptation) = law(&e_y, &y_m);
        let x_m_next = self.model.step(&y_m, u_m);
        let (force, tau) = torque(&jacobian, &v);
        if !results_finite(&tau, &x_m_next) {
            return (StepOutput::ignored(y_m, Fault::NonFiniteResult), None);
        }
        let (tau, saturated) = self.limits.saturate(&tau);
        *x_m = x_m_next;
        let out = StepOutput {
            tau,
            force,
            e_y,
            y_m,
            gains,
            fault: None,
            saturated,
        };
        (out, Some(adaptation))
    }
}

/// What the simulation harness, the firmware and the benchmarks need of any controller here:
/// an initial state for an arm at rest and the step. Each controller also has the same two
/// functions as inherent methods, so firmware code needs no trait import.
pub trait Controller<T: Real> {
    /// The controller's mutable state.
    type State: Copy;
    /// The gains it reports at each step.
    type Gains: Copy;
    /// The initial state of docs/model.md §8.3 for an arm at rest at `q`.
    fn initial_state(&self, q: &Vector2<T>) -> Self::State;
    /// One control step (see [`Dsac::step`](crate::Dsac::step)).
    fn step(
        &self,
        state: &mut Self::State,
        q: &Vector2<T>,
        q_dot: &Vector2<T>,
        u_m: &Vector4<T>,
    ) -> StepOutput<T, Self::Gains>;
}

/// Implements [`Controller`] by forwarding to a controller's inherent methods.
macro_rules! impl_controller {
    ($ty:ident, $state:ident, $gains:ty) => {
        impl<T: Real, K: sac_plant::Kinematics<T>> $crate::Controller<T> for $ty<T, K> {
            type State = $state<T>;
            type Gains = $gains;
            #[inline]
            fn initial_state(&self, q: &Vector2<T>) -> Self::State {
                $ty::initial_state(self, q)
            }
            #[inline]
            fn step(
                &self,
                state: &mut Self::State,
                q: &Vector2<T>,
                q_dot: &Vector2<T>,
                u_m: &Vector4<T>,
            ) -> $crate::StepOutput<T, Self::Gains> {
                $ty::step(self, state, q, q_dot, u_m)
            }
        }
    };
}
pub(crate) use impl_controller;
