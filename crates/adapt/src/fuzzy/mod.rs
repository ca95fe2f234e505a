//! The decentralized fuzzy-logic direct adaptive controller (docs/model.md §6 case 2, eq. 30; the
//! paper's ref. \[11\]).
//!
//! * [`MamdaniFls`]: one normalized single-input Mamdani system, evaluated exactly;
//! * [`FuzzyTable`]: its table form for the firmware;
//! * [`Fuzzy`]: the controller of eq. 30, four such systems (built from [`FuzzyParams`]).

mod mamdani;
mod table;

pub use mamdani::{MamdaniFls, PaperFls};
pub use table::{FuzzyTable, TABLE_INTERVALS};

use nalgebra::{Vector2, Vector4};
use sac_plant::Kinematics;
use sac_refmodel::ReferenceModel;
use sac_scalar::{ParamError, Real, check_each, check_positive};

use crate::guard::Limits;
use crate::tracking::{StepOutput, Tracker};

/// How the controller evaluates its fuzzy systems. With the `serde` feature: `"exact"` /
/// `"table"`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Evaluation {
    /// [`MamdaniFls::exact`]: the centroid by piecewise quadrature (≈ 500 `exp` per system and
    /// step; for verification and tuning on the host).
    Exact,
    /// [`FuzzyTable::eval`]: the interpolated table (the firmware's choice; within 2.53e-4 of
    /// exact, measured).
    #[default]
    Table,
}

/// The parameters of the fuzzy controller: the builder ([`build`](Self::build) validates them
/// and names the first bad field). Arrays are in channel order `[x, y, ẋ, ẏ]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyParams<T> {
    /// Sample time T \[s\].
    pub dt: T,
    /// Reference model natural frequency ωn \[rad/s\].
    pub omega_n: T,
    /// Reference model damping ratio ζ.
    pub zeta: T,
    /// The half widths of the input universes (m, m, m/s, m/s), finite and > 0: the input scaling
    /// gains are g_i = 1 / `input_range[i]` (docs/model.md §8.5), so that the outer input MFs peak
    /// at e_i = ±`input_range[i]`.
    pub input_range: [T; 4],
    /// The output scaling gains h_i (eq. 30), finite and > 0 \[N/m, N/m, N·s/m, N·s/m\].
    pub output_scale: [T; 4],
    /// Exact or table evaluation of the fuzzy systems.
    pub evaluation: Evaluation,
    /// Optional torque and gain limits ([`Limits::none`] in the preset; see [`guard`](crate::guard)).
    pub limits: Limits<T>,
}

impl<T: Real> FuzzyParams<T> {
    /// The paper's case 2 (docs/model.md §6, §8.5): universes ±2 m, ±2 m, ±10 m/s, ±10 m/s;
    /// ωn = 10 rad/s, ζ = 0.9; T = 1 ms; table evaluation.
    ///
    /// The paper does not give h_i; h = [12800, 12800, 380, 380] were tuned on the paper
    /// scenario (`SquarePath::paper()`, T = 1 ms, 60 s, positive elbow, `ArmParams::paper()`)
    /// with `cargo run --release --example fuzzy_sweep`. With h₁ = h₂ = h_p and h₃ = h₄ = h_v
    /// (the task's x/y symmetry), a corner overshoot of 0.100 m holds along a whole curve of
    /// (h_p, h_v); the sweep traces that curve (for each h_p on a √2 grid, bisection on h_v until
    /// the mean overshoot of the three corners is 0.100 m) and takes its point of lowest RMS
    /// position error, rounded: the strongest fuzzy controller consistent with the paper.
    /// Result (overshoot as docs/model.md §8.4 defines it): overshoots 0.100, 0.100, 0.100 m at
    /// corners 1–3, RMS error 0.012 m against the desired path — between DSAC (0.066 m,
    /// 0.0067 m) and DMSAC (0.29 m, 0.078 m), the paper's ranking.
    pub fn paper() -> Self {
        let d = |a: f64, b: f64| [T::of(a), T::of(a), T::of(b), T::of(b)];
        Self {
            dt: T::of(1e-3),
            omega_n: T::of(10.0),
            zeta: T::of(0.9),
            input_range: d(2.0, 10.0),
            output_scale: d(12800.0, 380.0),
            evaluation: Evaluation::Table,
            limits: Limits::none(),
        }
    }

    /// Validates the parameters (the reference model's `omega_n`, `zeta`, `dt`, then
    /// `input_range`, `output_scale`), builds the fuzzy system and its table, and returns the
    /// controller for the arm `kinematics`.
    pub fn build<K: Kinematics<T>>(self, kinematics: K) -> Result<Fuzzy<T, K>, ParamError> {
        let tracker = Tracker::new(kinematics, self.omega_n, self.zeta, self.dt, &self.limits)?;
        let range = check_each("input_range", self.input_range, check_positive)?;
        let scale = check_each("output_scale", self.output_scale, check_positive)?;
        let g = range.map(|r| T::one() / r);
        if !g.iter().all(|g| g.finite()) {
            return Err(ParamError::OutOfRange("input_range"));
        }
        let fls = PaperFls::paper();
        let table = FuzzyTable::new(&fls);
        Ok(Fuzzy {
            params: self,
            tracker,
            g: Vector4::from(g),
            h: Vector4::from(scale),
            fls,
            table,
        })
    }
}

/// The fuzzy controller's configuration: immutable once built (see [`FuzzyParams::build`]).
///
/// ```text
/// τ = Jᵀ(q) [ h₁φ₁  0    h₃φ₃  0   ] e_y,     φ_i = FLS(g_i e_i)            (eq. 30)
///           [ 0    h₂φ₂  0    h₄φ₄ ]
///   = Jᵀ(q) W (h ∘ φ ∘ e_y)
/// ```
///
/// The four systems of eq. 30 are the same normalized system ([`PaperFls`]) behind different
/// input and output scalings, so one system and one table serve all four channels. Each φ_i
/// sees only its own channel's error: the controller is decentralized. It has no adaptive
/// integrators: its state is the reference model alone ([`FuzzyState`]).
///
/// ```
/// use nalgebra::{Vector2, Vector4};
/// use sac_adapt::FuzzyParams;
/// use sac_plant::{ArmParams, TwoLinkArm};
///
/// let arm = TwoLinkArm::new(ArmParams::<f32>::paper()).unwrap();
/// let fuzzy = FuzzyParams::<f32>::paper().build(arm).unwrap();
/// let q = Vector2::new(-1.5, 0.28);
/// let mut state = fuzzy.initial_state(&q);
/// let out = fuzzy.step(&mut state, &q, &Vector2::zeros(), &Vector4::new(6.3, -6.3, 0.0, 0.84));
/// assert!(out.tau.iter().all(|t| t.is_finite()));
/// // At zero error every system gives its smallest output.
/// assert!((out.gains.phi.x - fuzzy.table().eval(0.0)).abs() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Fuzzy<T: Real, K> {
    params: FuzzyParams<T>,
    tracker: Tracker<T, K>,
    g: Vector4<T>,
    h: Vector4<T>,
    fls: PaperFls<T>,
    table: FuzzyTable<T, TABLE_INTERVALS>,
}

/// Everything the fuzzy controller changes from step to step: the reference model's state, 4
/// scalars (16 bytes in `f32`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyState<T: Real> {
    /// The reference model state x_m\[n\] = y_m\[n\], `[x, y, ẋ, ẏ]`.
    pub x_m: Vector4<T>,
}

impl<T: Real> FuzzyState<T> {
    /// The reference model at rest at the point (x, y).
    pub fn at_rest(x: T, y: T) -> Self {
        Self {
            x_m: ReferenceModel::at_rest(x, y),
        }
    }
}

/// The fuzzy controller's gains at one step, channel order `[x, y, ẋ, ẏ]`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FuzzyGains<T: Real> {
    /// φ_i = FLS(g_i e_i) ∈ [0, 1], the fuzzy systems' outputs.
    pub phi: Vector4<T>,
    /// h_i φ_i: the gains that multiply e_i in eq. 30.
    pub gain: Vector4<T>,
}

impl<T: Real, K: Kinematics<T>> Fuzzy<T, K> {
    /// The validated parameters.
    pub fn params(&self) -> &FuzzyParams<T> {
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

    /// The normalized fuzzy system shared by the four channels (exact evaluation, MFs, rules).
    pub fn fls(&self) -> &PaperFls<T> {
        &self.fls
    }

    /// The table built from [`fls`](Self::fls).
    pub fn table(&self) -> &FuzzyTable<T, TABLE_INTERVALS> {
        &self.table
    }

    /// The input scaling gains g_i = 1 / `input_range[i]`.
    pub fn input_gains(&self) -> &Vector4<T> {
        &self.g
    }

    /// The normalized system's output φ at the normalized input `x`, with the configured
    /// [`Evaluation`] (clipped to [−1, 1]; NaN gives NaN).
    #[inline]
    pub fn phi(&self, x: T) -> T {
        match self.params.evaluation {
            Evaluation::Exact => self.fls.exact(x),
            Evaluation::Table => self.table.eval(x),
        }
    }

    /// The initial state of docs/model.md §8.3 for an arm at rest at `q`: the reference model at
    /// rest at Γ(q).
    pub fn initial_state(&self, q: &Vector2<T>) -> FuzzyState<T> {
        let p = self.tracker.kinematics.position(q);
        FuzzyState::at_rest(p.x, p.y)
    }

    /// One control step at t = nT, in the order of docs/model.md §8.2: output y and error
    /// e_y = y_m\[n\] − y; φ_i = FLS(g_i e_i); τ\[n\] = Jᵀ(q) W (h ∘ φ ∘ e_y) (eq. 30); then the
    /// reference model advances to x_m\[n+1\] with `u_m` held. No allocation, no panic.
    #[inline]
    pub fn step(
        &self,
        state: &mut FuzzyState<T>,
        q: &Vector2<T>,
        q_dot: &Vector2<T>,
        u_m: &Vector4<T>,
    ) -> StepOutput<T, FuzzyGains<T>> {
        let limits = &self.tracker.limits;
        let (out, _) = self.tracker.step(&mut state.x_m, q, q_dot, u_m, |e_y, _| {
            let phi = self.g.component_mul(e_y).map(|z| self.phi(z));
            let gain = limits.bound_gains(self.h.component_mul(&phi));
            (gain.component_mul(e_y), FuzzyGains { phi, gain }, ())
        });
        out
    }

    /// The fuzzy controller's gains are memoryless: there is no adaptation state to reset.
    pub fn reset_adaptation(&self, _state: &mut FuzzyState<T>) {}

    /// Re-seeds the reference model at the measured output [Γ(q); J(q) q̇] (bumpless start).
    pub fn reseed(&self, state: &mut FuzzyState<T>, q: &Vector2<T>, q_dot: &Vector2<T>) {
        state.x_m = self.tracker.output(q, q_dot);
    }
}

crate::tracking::impl_controller!(Fuzzy, FuzzyState, FuzzyGains<T>);
