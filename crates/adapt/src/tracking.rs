//! The frame every controller of this crate shares: the tracking configuration, the plant output
//! and tracking error at the start of a step, the torque at its end, the step's output record —
//! and the [`Controller`] trait, implemented once, for every [`Law`].

use core::fmt::Debug;

use nalgebra::{SMatrix, SVector};
use sac_kinematics::{Channels, Kinematics};
use sac_refmodel::ReferenceModel;
use sac_scalar::{ParamError, Real, check_non_negative};

use crate::guard::{ActiveLimits, Fault, Limits, all_finite, input_flag};

/// What every controller shares, whatever its law: the sample time, the reference model
/// (docs/model.md §3), the limits, and the two terms a real arm may need on top of the paper's
/// law (docs/model.md §8.8). Error messages name these fields as `tracking.dt`,
/// `tracking.omega_n`, … — the path from a controller's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(bound(
        serialize = "T: serde::Serialize, [T; N]: serde::Serialize",
        deserialize = "T: serde::Deserialize<'de>, [T; N]: serde::Deserialize<'de>"
    ))
)]
pub struct TrackingParams<T, const N: usize = 2> {
    /// Sample time T \[s\] (controller and reference model), > 0.
    pub dt: T,
    /// Reference model natural frequency ωn \[rad/s\], > 0.
    pub omega_n: T,
    /// Reference model damping ratio ζ, > 0.
    pub zeta: T,
    /// Optional torque and gain limits ([`Limits::none`] in the presets; see
    /// [`guard`](crate::guard)).
    pub limits: Limits<T, N>,
    /// Adds the model's gravity torque g(q) ([`Kinematics::gravity_torque`]) to τ. `false` in
    /// the presets: the paper's arm moves in a horizontal plane.
    pub gravity_feedforward: bool,
    /// k ≥ 0: adds −k (I − Jᵀ(J Jᵀ)⁻¹ J) q̇ to τ, damping the self-motion of a redundant arm
    /// (N > P) that a Jᵀ law leaves free. 0 (the presets) adds nothing and costs nothing.
    pub nullspace_damping: T,
}

impl<T: Real, const N: usize> TrackingParams<T, N> {
    /// The paper's tracking frame: T = 1 ms (docs/model.md §8.1), ωn = 10 rad/s, ζ = 0.9, no
    /// limits, no gravity feed-forward, no null-space damping.
    pub fn paper() -> Self {
        Self {
            dt: T::of(1e-3),
            omega_n: T::of(10.0),
            zeta: T::of(0.9),
            limits: Limits::none(),
            gravity_feedforward: false,
            nullspace_damping: T::zero(),
        }
    }
}

impl<T: Real, const N: usize> Default for TrackingParams<T, N> {
    fn default() -> Self {
        Self::paper()
    }
}

/// What a controller step returns: the torque to apply and what a user wants to see and log.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StepOutput<T: Real, G, const N: usize = 2, const P: usize = 2> {
    /// Joint torques τ\[n\] \[N·m\], to hold over the next sample.
    pub tau: SVector<T, N>,
    /// The task-space force F \[N\] with τ = Jᵀ(q) F (before feed-forward and damping terms).
    pub force: SVector<T, P>,
    /// The tracking error e_y = y_m − y (eq. 17), `[positions..., velocities...]`.
    pub e_y: Channels<T, P>,
    /// The reference model output y_m\[n\] the error was taken against.
    pub y_m: Channels<T, P>,
    /// The controller's gains at this step.
    pub gains: G,
    /// `Some` when the step was ignored (τ = 0, state untouched; see [`guard`](crate::guard)).
    pub fault: Option<Fault>,
    /// `true` when a torque limit clipped τ (integral gains were then not allowed to grow).
    pub saturated: bool,
}

impl<T: Real, G: Default, const N: usize, const P: usize> StepOutput<T, G, N, P> {
    /// The output of an ignored step: zero torque and force, zero error, the unchanged model
    /// output, zero gains, and the reason.
    fn ignored(y_m: Channels<T, P>, fault: Fault) -> Self {
        Self {
            tau: SVector::zeros(),
            force: SVector::zeros(),
            e_y: Channels::zeros(),
            y_m,
            gains: G::default(),
            fault: Some(fault),
            saturated: false,
        }
    }
}

/// A controller's state: the reference model's and the law's adaptation state.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct State<T: Real, A, const P: usize = 2> {
    /// The reference model state x_m\[n\] = y_m\[n\], `[positions..., velocities...]`.
    pub x_m: Channels<T, P>,
    /// What the law adapts (integral gains and their regressor memory; `()` for none).
    pub adaptation: A,
}

impl<T: Real, A: Default, const P: usize> State<T, A, P> {
    /// The reference model at rest at the point `p`; the adaptation state at its start (zero
    /// integral gains and regressors).
    pub fn at_rest(p: &SVector<T, P>) -> Self {
        Self {
            x_m: ReferenceModel::at_rest(p),
            adaptation: A::default(),
        }
    }
}

/// A control law of the tracking frame: what DSAC, DMSAC and the fuzzy controller do not share.
///
/// The frame ([`Tracker`]) measures y and e_y, asks the law for the per-channel control signals
/// v, and turns them into τ = Jᵀ(q) W v (W = [I_P I_P], eq. 24). A law is built from its
/// parameters, which hold the shared [`TrackingParams`].
pub trait Law<T: Real, const N: usize, const P: usize>: Sized {
    /// The law's parameters (its builder), holding the shared tracking frame.
    type Params: Copy + Debug + PartialEq;
    /// What the law adapts from step to step; `Default` is its start.
    type Adaptation: Copy + Debug + PartialEq + Default;
    /// The gains it reports at each step; `Default` is what an ignored step reports (zeros).
    type Gains: Copy + Debug + PartialEq + Default;

    /// Validates the law's own parameters (naming the field) and precomputes.
    fn new(params: &Self::Params) -> Result<Self, ParamError>;

    /// The parameters the law was built with.
    fn params(&self) -> &Self::Params;

    /// The tracking frame in `params`.
    fn tracking(params: &Self::Params) -> &TrackingParams<T, N>;

    /// The control signals v (one per channel) of a step with error `e_y`, model state `x_m`
    /// and command `u_m`, the gains that gave them, and the adaptation state to keep if the step
    /// goes through. `gain_bound` is the bound every gain element must keep, if any.
    fn signals(
        &self,
        adaptation: &Self::Adaptation,
        e_y: &Channels<T, P>,
        x_m: &Channels<T, P>,
        u_m: &Channels<T, P>,
        gain_bound: Option<T>,
    ) -> (Channels<T, P>, Self::Gains, Self::Adaptation);

    /// Keeps `next` as the adaptation state; when `saturated` (a torque limit clipped τ), no
    /// integral gain element may grow in magnitude (anti-windup, see [`guard`](crate::guard)).
    fn commit(adaptation: &mut Self::Adaptation, next: Self::Adaptation, saturated: bool);
}

/// A tracking controller: an arm's kinematics `K` (N joints, P task axes), the discretised
/// reference model, the limits and options of [`TrackingParams`], and a [`Law`] `L`.
/// Immutable once built; one controller can drive any number of [`State`]s. [`Dsac`](crate::Dsac),
/// [`Dmsac`](crate::Dmsac) and [`Fuzzy`](crate::Fuzzy) are this type with their laws; every
/// method is here or in its [`Controller`] implementation.
#[derive(Clone, Copy, Debug)]
pub struct Tracker<T: Real, K, L, const N: usize = 2, const P: usize = 2> {
    kinematics: K,
    model: ReferenceModel<T>,
    limits: ActiveLimits<T, N>,
    /// The options beyond the paper's law, `None` when neither is on.
    extras: Option<Extras<T>>,
    /// Which copy of the step runs (the tests it needs).
    variant: Variant,
    law: L,
}

impl<T: Real, K: Kinematics<T, N, P>, L: Law<T, N, P>, const N: usize, const P: usize>
    Tracker<T, K, L, N, P>
{
    /// Validates `params` — the tracking frame first (`tracking.omega_n`, `tracking.zeta`,
    /// `tracking.dt`, `tracking.limits.torque`, `tracking.limits.gain`,
    /// `tracking.nullspace_damping`), then the law's own fields — and builds the controller for
    /// the arm `kinematics`.
    pub fn new(kinematics: K, params: &L::Params) -> Result<Self, ParamError> {
        let tracking = L::tracking(params);
        let model = ReferenceModel::new(tracking.omega_n, tracking.zeta, tracking.dt).map_err(
            |e| match e.field() {
                "omega_n" => e.renamed("tracking.omega_n"),
                "zeta" => e.renamed("tracking.zeta"),
                _ => e.renamed("tracking.dt"),
            },
        )?;
        let limits = tracking.limits.activate()?;
        let damping = check_non_negative("tracking.nullspace_damping", tracking.nullspace_damping)?;
        let extras = (tracking.gravity_feedforward || damping > T::zero()).then_some(Extras {
            gravity_feedforward: tracking.gravity_feedforward,
            nullspace_damping: (damping > T::zero()).then_some(damping),
        });
        Ok(Self {
            kinematics,
            model,
            variant: match (limits.is_none(), extras.is_some()) {
                (true, false) => Variant::Plain,
                (true, true) => Variant::Extras,
                (false, _) => Variant::General,
            },
            limits,
            extras,
            law: L::new(params)?,
        })
    }

    /// The validated parameters.
    pub fn params(&self) -> &L::Params {
        self.law.params()
    }

    /// The law, with what it precomputed.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The arm's kinematics the controller uses.
    pub fn kinematics(&self) -> &K {
        &self.kinematics
    }

    /// The discretised reference model.
    pub fn reference_model(&self) -> &ReferenceModel<T> {
        &self.model
    }
}

/// The copies of the step ([`Tracker::step_as`]): what a controller's step must test.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Variant {
    /// No limits, no extras (the presets): nothing to test.
    Plain,
    /// No limits, extras: tests the extras only.
    Extras,
    /// Limits: tests the limits and the extras.
    General,
}

/// The terms of [`TrackingParams`] beyond the paper's law, as a step applies them.
#[derive(Clone, Copy, Debug)]
struct Extras<T> {
    gravity_feedforward: bool,
    nullspace_damping: Option<T>,
}

/// The velocity of the self-motion, (I − Jᵀ(J Jᵀ)⁻¹ J) q̇ = q̇ − Jᵀ (J Jᵀ)⁻¹ (J q̇), given J and
/// J q̇. Zero where J Jᵀ is singular (the arm at a singularity: the projector is not defined
/// there, and no damping is added for that step).
#[inline]
fn self_motion<T: Real, const N: usize, const P: usize>(
    jacobian: &SMatrix<T, P, N>,
    q_dot: &SVector<T, N>,
    tip_velocity: &SVector<T, P>,
) -> SVector<T, N> {
    match (jacobian * jacobian.transpose()).try_inverse() {
        Some(inverse) => q_dot - jacobian.tr_mul(&(inverse * tip_velocity)),
        None => SVector::zeros(),
    }
}

impl<T: Real, K: Kinematics<T, N, P>, L: Law<T, N, P>, const N: usize, const P: usize>
    Tracker<T, K, L, N, P>
{
    /// [`Controller::step`], testing the limits only if `LIMITS` and the extras only if
    /// `EXTRAS` (each `false` only for a controller without them). Without a branch from the
    /// start to the finiteness test, the step of the presets is one block of arithmetic that the
    /// compiler schedules as a whole (a branch would split it, and spill more of it).
    ///
    /// `measured` receives the plant output y = [Γ(q); J(q) q̇] the step measured (eq. 8), as
    /// soon as it is computed. [`Controller::step`] passes a closure that does nothing, so that
    /// its code is what it was without it (a returned pair cost the Cortex-M4F about 15
    /// instructions a step, measured, although the second value was dead).
    #[inline(always)]
    fn step_as<const LIMITS: bool, const EXTRAS: bool>(
        &self,
        state: &mut State<T, L::Adaptation, P>,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        u_m: &Channels<T, P>,
        measured: impl FnOnce(&Channels<T, P>),
    ) -> StepOutput<T, L::Gains, N, P> {
        let y_m = state.x_m;
        // ±0 when q, q̇ and u_m are finite, NaN otherwise: tested with the results below, so
        // that one branch does for both (the step's arithmetic cannot fail, and nothing is kept
        // before the test).
        let inputs = input_flag(q, q_dot, u_m);
        let x_m_next = self.model.step(&y_m, u_m);
        let (position, jacobian) = self.kinematics.position_jacobian(q);
        let tip_velocity = jacobian * q_dot;
        let y = Channels::from_columns(&[position, tip_velocity]);
        measured(&y);
        let e_y = y_m - y;
        // One test of the gain bound per step: each arm is the law with its bound known, so the
        // unbounded presets run it without a branch.
        let bound = if LIMITS { self.limits.gain } else { None };
        let (v, gains, adaptation) = match bound {
            None => self.law.signals(&state.adaptation, &e_y, &y_m, u_m, None),
            Some(bound) => self
                .law
                .signals(&state.adaptation, &e_y, &y_m, u_m, Some(bound)),
        };
        // F = W v (W = [I_P I_P], eq. 24), τ = Jᵀ(q) F (eq. 18).
        let force = v.column(0) + v.column(1);
        let mut tau = jacobian.tr_mul(&force);
        if let (true, Some(extras)) = (EXTRAS, &self.extras) {
            if extras.gravity_feedforward {
                tau += self.kinematics.gravity_torque(q);
            }
            if let Some(k) = extras.nullspace_damping {
                tau -= self_motion(&jacobian, q_dot, &tip_velocity) * k;
            }
        }
        let finite = all_finite(&tau, &x_m_next, inputs);
        let fault = if inputs == T::zero() {
            Fault::NonFiniteResult
        } else {
            Fault::NonFiniteInput
        };
        let (tau_out, saturated) = if LIMITS {
            self.limits.saturate(&tau)
        } else {
            (tau, false)
        };
        let output = || StepOutput {
            tau: tau_out,
            force,
            e_y,
            y_m,
            gains,
            fault: None,
            saturated,
        };
        if EXTRAS {
            // With the extras, the output is written before the test and overwritten when the
            // step is ignored: fewer instructions on a Cortex-M4F (measured), the compiler storing
            // each value as it is computed rather than holding them all until the test. Without
            // them, the other way round is shorter.
            let mut out = output();
            state.x_m = x_m_next;
            if finite {
                L::commit(&mut state.adaptation, adaptation, saturated);
            } else {
                state.x_m = y_m;
                out = StepOutput::ignored(y_m, fault);
            }
            out
        } else {
            if !finite {
                return StepOutput::ignored(y_m, fault);
            }
            state.x_m = x_m_next;
            L::commit(&mut state.adaptation, adaptation, saturated);
            output()
        }
    }
}

/// What the simulation harness, the firmware and the benchmarks need of any controller here,
/// for an arm of `N` joints tracked along `P` task axes.
pub trait Controller<T: Real, const N: usize = 2, const P: usize = 2> {
    /// The controller's mutable state.
    type State: Copy;
    /// The gains it reports at each step.
    type Gains: Copy;

    /// The sample time T \[s\] the controller was built for.
    fn dt(&self) -> T;

    /// The initial state of docs/model.md §8.3 for an arm at rest at `q`: the reference model at
    /// rest at the end-effector's position Γ(q), adaptation at its start.
    fn initial_state(&self, q: &SVector<T, N>) -> Self::State;

    /// One control step at t = nT, guarded as [`guard`](crate::guard) describes, in the order of
    /// docs/model.md §8.2: output y and error e_y = y_m\[n\] − y; the law's signals v (for DSAC:
    /// regressors, P gains and Tustin I gains, eqs. 22–28); τ\[n\] = Jᵀ(q) W v (eq. 18), plus the
    /// optional feed-forward and damping terms; then the reference model advances to x_m\[n+1\]
    /// with `u_m` held.
    ///
    /// `q`, `q_dot` are the measured joint positions and velocities, `u_m = [x_d, ẋ_d]` the
    /// command. No allocation, no panic.
    fn step(
        &self,
        state: &mut Self::State,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        u_m: &Channels<T, P>,
    ) -> StepOutput<T, Self::Gains, N, P>;

    /// [`step`](Self::step), returning with its output the plant output y = [Γ(q); J(q) q̇]
    /// (eq. 8) the step measured from `q`, `q_dot` by the controller's kinematics — the y of
    /// e_y = y_m − y, also at an ignored step (non-finite where the input was). A harness that
    /// needs the end-effector of the measured state takes it from here instead of computing
    /// Γ(q) again; the step itself is the same, value for value.
    fn step_measured(
        &self,
        state: &mut Self::State,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        u_m: &Channels<T, P>,
    ) -> (StepOutput<T, Self::Gains, N, P>, Channels<T, P>);

    /// Restarts adaptation: integral gains and remembered regressors to zero (x_m kept).
    fn reset_adaptation(&self, state: &mut Self::State);

    /// Re-seeds the reference model at the measured output [Γ(q); J(q) q̇] (bumpless start).
    fn reseed(&self, state: &mut Self::State, q: &SVector<T, N>, q_dot: &SVector<T, N>);
}

impl<T: Real, K: Kinematics<T, N, P>, L: Law<T, N, P>, const N: usize, const P: usize>
    Controller<T, N, P> for Tracker<T, K, L, N, P>
{
    type State = State<T, L::Adaptation, P>;
    type Gains = L::Gains;

    #[inline]
    fn dt(&self) -> T {
        self.model.dt()
    }

    fn initial_state(&self, q: &SVector<T, N>) -> Self::State {
        State::at_rest(&self.kinematics.position(q))
    }

    /// The step measures y, J(q) and e_y = y_m − y; asks the law for the signals v, the gains
    /// to report and the tentative adaptation state; forms F = W v, τ = Jᵀ F (+ g(q), − k ×
    /// self-motion) and x_m\[n+1\]; checks the inputs and the results at once (a non-finite
    /// input is reported as such); applies the torque limits. `x_m` and the adaptation advance
    /// only when the step goes through. A controller without limits, or without extras, runs
    /// a copy of the step without their tests.
    #[inline(always)]
    fn step(
        &self,
        state: &mut Self::State,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        u_m: &Channels<T, P>,
    ) -> StepOutput<T, L::Gains, N, P> {
        let ignore = |_: &Channels<T, P>| {};
        match self.variant {
            Variant::Plain => self.step_as::<false, false>(state, q, q_dot, u_m, ignore),
            Variant::Extras => self.step_as::<false, true>(state, q, q_dot, u_m, ignore),
            Variant::General => self.step_as::<true, true>(state, q, q_dot, u_m, ignore),
        }
    }

    #[inline(always)]
    fn step_measured(
        &self,
        state: &mut Self::State,
        q: &SVector<T, N>,
        q_dot: &SVector<T, N>,
        u_m: &Channels<T, P>,
    ) -> (StepOutput<T, L::Gains, N, P>, Channels<T, P>) {
        let mut y = Channels::zeros();
        let keep = |measured: &Channels<T, P>| y = *measured;
        let out = match self.variant {
            Variant::Plain => self.step_as::<false, false>(state, q, q_dot, u_m, keep),
            Variant::Extras => self.step_as::<false, true>(state, q, q_dot, u_m, keep),
            Variant::General => self.step_as::<true, true>(state, q, q_dot, u_m, keep),
        };
        (out, y)
    }

    fn reset_adaptation(&self, state: &mut Self::State) {
        state.adaptation = L::Adaptation::default();
    }

    fn reseed(&self, state: &mut Self::State, q: &SVector<T, N>, q_dot: &SVector<T, N>) {
        state.x_m = self.kinematics.output(q, q_dot);
    }
}
