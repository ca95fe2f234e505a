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

use sac_kinematics::{Channels, Kinematics};
use sac_scalar::{ParamError, Real, check_all, check_positive};

use crate::tracking::{Law, State, Tracker, TrackingParams};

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
/// and names the first bad field). Arrays as `[positions, velocities]`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(bound(
        serialize = "T: serde::Serialize, [T; N]: serde::Serialize, [[T; P]; 2]: serde::Serialize",
        deserialize = "T: serde::Deserialize<'de>, [T; N]: serde::Deserialize<'de>, [[T; P]; 2]: serde::Deserialize<'de>"
    ))
)]
pub struct FuzzyParams<T, const N: usize = 2, const P: usize = 2> {
    /// Sample time, reference model, limits and options shared by every controller.
    pub tracking: TrackingParams<T, N>,
    /// The half widths of the input universes (m on positions, m/s on velocities), finite and
    /// positive: the input scaling gains are g_i = 1 / `input_range[i]` (docs/model.md §8.5), so that
    /// the outer input MFs peak at e_i = ±`input_range[i]`.
    pub input_range: [[T; P]; 2],
    /// The output scaling gains h_i (eq. 30), finite and > 0 \[N/m on positions, N·s/m on
    /// velocities\].
    pub output_scale: [[T; P]; 2],
    /// Exact or table evaluation of the fuzzy systems.
    pub evaluation: Evaluation,
}

impl<T: Real, const N: usize, const P: usize> FuzzyParams<T, N, P> {
    /// The paper's case 2 (docs/model.md §6, §8.5) on every task axis: universes ±2 m and
    /// ±10 m/s; the paper's [`TrackingParams`]; table evaluation.
    ///
    /// The paper does not give h_i; h = 12800 on positions and 380 on velocities were tuned on
    /// the paper scenario (`SquarePath::paper()`, T = 1 ms, 60 s, positive elbow,
    /// `ArmParams::paper()`). With h₁ = h₂ = h_p and h₃ = h₄ = h_v (the task's x/y symmetry), a
    /// corner overshoot of 0.100 m holds along a whole curve of (h_p, h_v); a sweep traced that
    /// curve (for each h_p on a √2 grid, bisection on h_v until the mean overshoot of the three
    /// corners is 0.100 m; the harness's tuner, `cargo xtask tune`, now repeats the search) and
    /// took its point of lowest RMS position error, rounded: the strongest fuzzy controller consistent
    /// with the paper. Result (overshoot as docs/model.md §8.4 defines it): overshoots 0.100,
    /// 0.100, 0.100 m at corners 1–3, RMS error 0.012 m against the desired path — between DSAC
    /// (0.066 m, 0.0067 m) and DMSAC (0.29 m, 0.078 m), the paper's ranking.
    pub fn paper() -> Self {
        let d = |a: f64, b: f64| [[T::of(a); P], [T::of(b); P]];
        Self {
            tracking: TrackingParams::paper(),
            input_range: d(2.0, 10.0),
            output_scale: d(12800.0, 380.0),
            evaluation: Evaluation::Table,
        }
    }

    /// Validates the parameters (the tracking frame, then `input_range`, `output_scale`), builds
    /// the fuzzy system and its table, and returns the controller for the arm `kinematics`.
    pub fn build<K: Kinematics<T, N, P>>(
        self,
        kinematics: K,
    ) -> Result<Fuzzy<T, K, N, P>, ParamError> {
        Tracker::new(kinematics, &self)
    }
}

/// The fuzzy controller ([`Tracker`] with [`FuzzyLaw`]), immutable once built (see
/// [`FuzzyParams::build`]):
///
/// ```text
/// τ = Jᵀ(q) [ h₁φ₁  0    h₃φ₃  0   ] e_y,     φ_i = FLS(g_i e_i)            (eq. 30)
///           [ 0    h₂φ₂  0    h₄φ₄ ]
///   = Jᵀ(q) W (h ∘ φ ∘ e_y)
/// ```
///
/// The 2P systems of eq. 30 are the same normalized system ([`PaperFls`]) behind different
/// input and output scalings, so one system and one table serve every channel. Each φ_i
/// sees only its own channel's error: the controller is decentralized. It has no adaptive
/// integrators: its state is the reference model alone ([`FuzzyState`]).
///
/// ```
/// use nalgebra::Vector2;
/// use sac_adapt::{Controller, FuzzyParams, channels};
/// use sac_plant::{ArmParams, TwoLinkArm};
///
/// let arm = TwoLinkArm::new(ArmParams::<f32>::paper()).unwrap();
/// let fuzzy = FuzzyParams::<f32>::paper().build(arm).unwrap();
/// let q = Vector2::new(-1.5, 0.28);
/// let mut state = fuzzy.initial_state(&q);
/// let out = fuzzy.step(&mut state, &q, &Vector2::zeros(), &channels([6.3, -6.3], [0.0, 0.84]));
/// assert!(out.tau.iter().all(|t| t.is_finite()));
/// // At zero error every system gives its smallest output.
/// assert!((out.gains.phi[0] - fuzzy.law().table().eval(0.0)).abs() < 1e-6);
/// ```
pub type Fuzzy<T, K, const N: usize = 2, const P: usize = 2> =
    Tracker<T, K, FuzzyLaw<T, N, P>, N, P>;

/// Everything the fuzzy controller changes from step to step: the reference model's state, 2P
/// scalars (16 bytes in `f32` for P = 2).
pub type FuzzyState<T, const P: usize = 2> = State<T, (), P>;

/// The fuzzy controller's gains at one step, per channel.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FuzzyGains<T: Real, const P: usize = 2> {
    /// φ_i = FLS(g_i e_i) ∈ [0, 1], the fuzzy systems' outputs.
    pub phi: Channels<T, P>,
    /// h_i φ_i: the gains that multiply e_i in eq. 30.
    pub gain: Channels<T, P>,
}

impl<T: Real, const P: usize> Default for FuzzyGains<T, P> {
    /// Zero outputs and gains.
    fn default() -> Self {
        Self {
            phi: Channels::zeros(),
            gain: Channels::zeros(),
        }
    }
}

/// The fuzzy law of eq. 30: the scalings, the normalized system and its table.
#[derive(Clone, Copy, Debug)]
pub struct FuzzyLaw<T: Real, const N: usize = 2, const P: usize = 2> {
    params: FuzzyParams<T, N, P>,
    g: Channels<T, P>,
    h: Channels<T, P>,
    fls: PaperFls<T>,
    table: FuzzyTable<T, TABLE_INTERVALS>,
}

impl<T: Real, const N: usize, const P: usize> FuzzyLaw<T, N, P> {
    /// The normalized fuzzy system shared by every channel (exact evaluation, MFs, rules).
    pub fn fls(&self) -> &PaperFls<T> {
        &self.fls
    }

    /// The table built from [`fls`](Self::fls).
    pub fn table(&self) -> &FuzzyTable<T, TABLE_INTERVALS> {
        &self.table
    }

    /// The input scaling gains g_i = 1 / `input_range[i]`.
    pub fn input_gains(&self) -> &Channels<T, P> {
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
}

impl<T: Real, const N: usize, const P: usize> Law<T, N, P> for FuzzyLaw<T, N, P> {
    type Params = FuzzyParams<T, N, P>;
    type Adaptation = ();
    type Gains = FuzzyGains<T, P>;

    fn new(p: &FuzzyParams<T, N, P>) -> Result<Self, ParamError> {
        let range = Channels::<T, P>::from(p.input_range);
        let scale = Channels::<T, P>::from(p.output_scale);
        check_all("input_range", &range, check_positive)?;
        check_all("output_scale", &scale, check_positive)?;
        let g = range.map(|r| T::one() / r);
        if !g.iter().all(|g| g.finite()) {
            return Err(ParamError::OutOfRange("input_range"));
        }
        let fls = PaperFls::paper();
        let table = FuzzyTable::new(&fls);
        Ok(Self {
            params: *p,
            g,
            h: scale,
            fls,
            table,
        })
    }

    fn params(&self) -> &FuzzyParams<T, N, P> {
        &self.params
    }

    fn tracking(params: &FuzzyParams<T, N, P>) -> &TrackingParams<T, N> {
        &params.tracking
    }

    /// φ_i = FLS(g_i e_i); v = h ∘ φ ∘ e_y (eq. 30), the gains h ∘ φ within the gain bound.
    #[inline(always)]
    fn signals(
        &self,
        _: &(),
        e_y: &Channels<T, P>,
        _x_m: &Channels<T, P>,
        _u_m: &Channels<T, P>,
        bound: Option<T>,
    ) -> (Channels<T, P>, FuzzyGains<T, P>, ()) {
        // One test of the evaluation per step, not one per channel: the table's arm inlines.
        let x = self.g.component_mul(e_y);
        let phi = match self.params.evaluation {
            Evaluation::Table => x.map(|z| self.table.eval(z)),
            Evaluation::Exact => x.map(|z| self.fls.exact(z)),
        };
        let mut gain = self.h.component_mul(&phi);
        if let Some(bound) = bound {
            gain = crate::guard::clip_gains(gain, bound);
        }
        (gain.component_mul(e_y), FuzzyGains { phi, gain }, ())
    }

    #[inline(always)]
    fn commit(_: &mut (), _: (), _: bool) {}
}
