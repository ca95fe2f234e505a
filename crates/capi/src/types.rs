//! The C types: arms, parameters and step information, generic over the precision `T` (`f32`
//! or `f64`) and exported to C as `…F32` and `…F64`; the encoders and the velocity estimator of
//! `sac-io` in `f32`. Every field is a number, an array of numbers or a pointer, so that any
//! bytes a C caller writes are a valid value.
#![forbid(unsafe_code)]

use core::ffi::c_void;

use sac_adapt::{DmsacParams, DsacParams, Evaluation, FuzzyParams, Limits, Real, TrackingParams};
use sac_io::{Axis, Encoder, ParamError, VelocityEstimator};

use crate::status::SacStatus;

/// The most joints an arm may have.
pub const SAC_MAX_JOINTS: usize = 7;
/// The most task axes an arm may have (callback arms; the built-in arms have 2).
pub const SAC_MAX_AXES: usize = 3;
/// The channels of a task-space signal of `SAC_MAX_AXES` axes: positions, then velocities.
pub const SAC_MAX_CHANNELS: usize = 6;
/// The alignment, in bytes, that controller storage must have.
pub const SAC_STORAGE_ALIGN: usize = 8;

/// `SacArm.kind`: the paper's two-link planar arm, closed-form kinematics (`lengths[0..2]`).
pub const SAC_ARM_TWO_LINK: u32 = 1;
/// `SacArm.kind`: a planar arm of `joints` = 2…7 revolute joints (`lengths[0..joints]`), P = 2.
pub const SAC_ARM_PLANAR: u32 = 2;
/// `SacArm.kind`: any arm, its kinematics supplied by the caller's functions.
pub const SAC_ARM_CALLBACKS: u32 = 3;

/// `SacFuzzyParams.evaluation`: the interpolated table (the default; the firmware's).
pub const SAC_EVALUATION_TABLE: u32 = 0;
/// `SacFuzzyParams.evaluation`: the exact centroid (slow; for verification).
pub const SAC_EVALUATION_EXACT: u32 = 1;

/// The arm a controller drives: which kinematics, and their data.
///
/// * `SAC_ARM_TWO_LINK`: `joints` = `axes` = 2, `lengths[0..2]` (`sac_arm_paper_*` fills the
///   paper's arm).
/// * `SAC_ARM_PLANAR`: `joints` = 2…7, `axes` = 2, `lengths[0..joints]`.
/// * `SAC_ARM_CALLBACKS`: `joints` = 2…7, `axes` = 2 or 3 (≤ `joints`); `position_jacobian`
///   writes Γ(q) (`axes` values) and J(q) (`axes` × `joints`, row-major: `jacobian[i * joints +
///   j]` = ∂Γᵢ/∂q_j) for the `joints` values at `q`; `gravity_torque` (may be NULL: zero) writes
///   g(q) (`joints` values), used only with `tracking.gravity_feedforward`. Both receive `user`.
///   They are called from the step, on the caller's thread, and must not unwind.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct SacArm<T> {
    /// `SAC_ARM_TWO_LINK`, `SAC_ARM_PLANAR` or `SAC_ARM_CALLBACKS`.
    pub kind: u32,
    /// Number of joints N.
    pub joints: u32,
    /// Number of task axes P.
    pub axes: u32,
    /// Link lengths \[m\] of the built-in arms.
    pub lengths: [T; SAC_MAX_JOINTS],
    /// Passed to the callbacks.
    pub user: *mut c_void,
    /// Γ(q) and J(q) of a callback arm.
    pub position_jacobian: Option<
        unsafe extern "C" fn(user: *mut c_void, q: *const T, position: *mut T, jacobian: *mut T),
    >,
    /// g(q) of a callback arm, or NULL for zero.
    pub gravity_torque: Option<unsafe extern "C" fn(user: *mut c_void, q: *const T, tau: *mut T)>,
}

/// What every controller shares: sample time, reference model, limits, options. Arrays per
/// channel are `[positions, velocities][axis]`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct SacTracking<T> {
    /// Sample time T \[s\].
    pub dt: T,
    /// Reference model natural frequency ωn \[rad/s\].
    pub omega_n: T,
    /// Reference model damping ratio ζ.
    pub zeta: T,
    /// Largest |τ_i| per joint \[N·m\] (the first `joints` are used), `INFINITY` for none.
    pub torque_limit: [T; SAC_MAX_JOINTS],
    /// Largest |element| of every adaptive gain, `INFINITY` for none.
    pub gain_limit: T,
    /// k ≥ 0: damping of a redundant arm's self-motion \[N·m·s\]; 0 for none.
    pub nullspace_damping: T,
    /// 1: add the arm's gravity torque g(q) to τ; 0: do not.
    pub gravity_feedforward: u8,
}

/// DSAC (case 3) parameters. Each array is `[positions, velocities][axis]`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct SacDsacParams<T> {
    /// The tracking frame.
    pub tracking: SacTracking<T>,
    /// Γ_Pe.
    pub gamma_pe: [[T; SAC_MAX_AXES]; 2],
    /// Γ_Ie.
    pub gamma_ie: [[T; SAC_MAX_AXES]; 2],
    /// σ_e.
    pub sigma_e: [[T; SAC_MAX_AXES]; 2],
    /// Γ_Px.
    pub gamma_px: [[T; SAC_MAX_AXES]; 2],
    /// Γ_Ix.
    pub gamma_ix: [[T; SAC_MAX_AXES]; 2],
    /// σ_x.
    pub sigma_x: [[T; SAC_MAX_AXES]; 2],
    /// Γ_Pu.
    pub gamma_pu: [[T; SAC_MAX_AXES]; 2],
    /// Γ_Iu.
    pub gamma_iu: [[T; SAC_MAX_AXES]; 2],
    /// σ_u.
    pub sigma_u: [[T; SAC_MAX_AXES]; 2],
}

/// DMSAC (case 1) parameters. Each array is `[positions, velocities][axis]`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct SacDmsacParams<T> {
    /// The tracking frame.
    pub tracking: SacTracking<T>,
    /// Γ_Pe.
    pub gamma_pe: [[T; SAC_MAX_AXES]; 2],
    /// Γ_Ie.
    pub gamma_ie: [[T; SAC_MAX_AXES]; 2],
    /// σ_e.
    pub sigma_e: [[T; SAC_MAX_AXES]; 2],
}

/// Fuzzy controller (case 2) parameters. Each array is `[positions, velocities][axis]`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct SacFuzzyParams<T> {
    /// The tracking frame.
    pub tracking: SacTracking<T>,
    /// Half widths of the input universes (m, m/s).
    pub input_range: [[T; SAC_MAX_AXES]; 2],
    /// Output scaling gains h_i.
    pub output_scale: [[T; SAC_MAX_AXES]; 2],
    /// `SAC_EVALUATION_TABLE` or `SAC_EVALUATION_EXACT`.
    pub evaluation: u32,
}

/// What a step saw besides τ. Channel arrays hold `axes` positions then `axes` velocities
/// (for P = 2: `[x, y, ẋ, ẏ]`); the step writes only those (`axes` forces, `2 axes` channels)
/// and leaves the elements after them as they were.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct SacStepInfo<T> {
    /// The task-space force F with τ = Jᵀ F (before feed-forward and damping terms).
    pub force: [T; SAC_MAX_AXES],
    /// The tracking error e_y = y_m − y.
    pub e_y: [T; SAC_MAX_CHANNELS],
    /// The reference model output y_m\[n\] the error was taken against.
    pub y_m: [T; SAC_MAX_CHANNELS],
    /// 1 when a torque limit clipped τ.
    pub saturated: u8,
}

/// `SacArm` in single precision.
pub type SacArmF32 = SacArm<f32>;
/// `SacArm` in double precision.
pub type SacArmF64 = SacArm<f64>;
/// `SacDsacParams` in single precision.
pub type SacDsacParamsF32 = SacDsacParams<f32>;
/// `SacDsacParams` in double precision.
pub type SacDsacParamsF64 = SacDsacParams<f64>;
/// `SacDmsacParams` in single precision.
pub type SacDmsacParamsF32 = SacDmsacParams<f32>;
/// `SacDmsacParams` in double precision.
pub type SacDmsacParamsF64 = SacDmsacParams<f64>;
/// `SacFuzzyParams` in single precision.
pub type SacFuzzyParamsF32 = SacFuzzyParams<f32>;
/// `SacFuzzyParams` in double precision.
pub type SacFuzzyParamsF64 = SacFuzzyParams<f64>;
/// `SacStepInfo` in single precision.
pub type SacStepInfoF32 = SacStepInfo<f32>;
/// `SacStepInfo` in double precision.
pub type SacStepInfoF64 = SacStepInfo<f64>;

/// The first `P` elements of each row.
fn channels<T: Real, const P: usize>(a: &[[T; SAC_MAX_AXES]; 2]) -> [[T; P]; 2] {
    let [pos, vel] = a;
    [
        core::array::from_fn(|i| pos.get(i).copied().unwrap_or_else(T::zero)),
        core::array::from_fn(|i| vel.get(i).copied().unwrap_or_else(T::zero)),
    ]
}

/// Every channel array set to `[positions; velocities]` on all `SAC_MAX_AXES` axes.
fn all_axes<T: Copy>(a: [[T; 2]; 2]) -> [[T; SAC_MAX_AXES]; 2] {
    let [[p, _], [v, _]] = a;
    [[p; SAC_MAX_AXES], [v; SAC_MAX_AXES]]
}

impl<T: Real> SacTracking<T> {
    /// The paper's frame.
    pub(crate) fn paper() -> Self {
        let t = TrackingParams::<T, 2>::paper();
        Self {
            dt: t.dt,
            omega_n: t.omega_n,
            zeta: t.zeta,
            torque_limit: [T::of(f64::INFINITY); SAC_MAX_JOINTS],
            gain_limit: T::of(f64::INFINITY),
            nullspace_damping: t.nullspace_damping,
            gravity_feedforward: u8::from(t.gravity_feedforward),
        }
    }

    /// The Rust frame for `N` joints.
    pub(crate) fn rust<const N: usize>(&self) -> Result<TrackingParams<T, N>, SacStatus> {
        let gravity_feedforward = match self.gravity_feedforward {
            0 => false,
            1 => true,
            _ => return Err(SacStatus::InvalidTrackingGravityFeedforward),
        };
        let torque = core::array::from_fn(|i| {
            self.torque_limit
                .get(i)
                .copied()
                .unwrap_or_else(|| T::of(f64::INFINITY))
        });
        Ok(TrackingParams {
            dt: self.dt,
            omega_n: self.omega_n,
            zeta: self.zeta,
            limits: Limits {
                torque,
                gain: self.gain_limit,
            },
            gravity_feedforward,
            nullspace_damping: self.nullspace_damping,
        })
    }
}

impl<T: Real> SacDsacParams<T> {
    /// The paper's DSAC on every axis.
    pub(crate) fn paper() -> Self {
        let p = DsacParams::<T, 2, 2>::paper();
        Self {
            tracking: SacTracking::paper(),
            gamma_pe: all_axes(p.gamma_pe),
            gamma_ie: all_axes(p.gamma_ie),
            sigma_e: all_axes(p.sigma_e),
            gamma_px: all_axes(p.gamma_px),
            gamma_ix: all_axes(p.gamma_ix),
            sigma_x: all_axes(p.sigma_x),
            gamma_pu: all_axes(p.gamma_pu),
            gamma_iu: all_axes(p.gamma_iu),
            sigma_u: all_axes(p.sigma_u),
        }
    }

    /// The Rust parameters for N joints and P axes.
    pub(crate) fn rust<const N: usize, const P: usize>(
        &self,
    ) -> Result<DsacParams<T, N, P>, SacStatus> {
        Ok(DsacParams {
            tracking: self.tracking.rust()?,
            gamma_pe: channels(&self.gamma_pe),
            gamma_ie: channels(&self.gamma_ie),
            sigma_e: channels(&self.sigma_e),
            gamma_px: channels(&self.gamma_px),
            gamma_ix: channels(&self.gamma_ix),
            sigma_x: channels(&self.sigma_x),
            gamma_pu: channels(&self.gamma_pu),
            gamma_iu: channels(&self.gamma_iu),
            sigma_u: channels(&self.sigma_u),
        })
    }
}

impl<T: Real> SacDmsacParams<T> {
    /// The paper's DMSAC on every axis.
    pub(crate) fn paper() -> Self {
        let p = DmsacParams::<T, 2, 2>::paper();
        Self {
            tracking: SacTracking::paper(),
            gamma_pe: all_axes(p.gamma_pe),
            gamma_ie: all_axes(p.gamma_ie),
            sigma_e: all_axes(p.sigma_e),
        }
    }

    /// The Rust parameters for N joints and P axes.
    pub(crate) fn rust<const N: usize, const P: usize>(
        &self,
    ) -> Result<DmsacParams<T, N, P>, SacStatus> {
        Ok(DmsacParams {
            tracking: self.tracking.rust()?,
            gamma_pe: channels(&self.gamma_pe),
            gamma_ie: channels(&self.gamma_ie),
            sigma_e: channels(&self.sigma_e),
        })
    }
}

impl<T: Real> SacFuzzyParams<T> {
    /// The project's fuzzy controller (table evaluation) on every axis.
    pub(crate) fn paper() -> Self {
        let p = FuzzyParams::<T, 2, 2>::paper();
        Self {
            tracking: SacTracking::paper(),
            input_range: all_axes(p.input_range),
            output_scale: all_axes(p.output_scale),
            evaluation: match p.evaluation {
                Evaluation::Exact => SAC_EVALUATION_EXACT,
                Evaluation::Table => SAC_EVALUATION_TABLE,
            },
        }
    }

    /// The Rust parameters for N joints and P axes.
    pub(crate) fn rust<const N: usize, const P: usize>(
        &self,
    ) -> Result<FuzzyParams<T, N, P>, SacStatus> {
        let evaluation = match self.evaluation {
            SAC_EVALUATION_TABLE => Evaluation::Table,
            SAC_EVALUATION_EXACT => Evaluation::Exact,
            _ => return Err(SacStatus::InvalidEvaluation),
        };
        Ok(FuzzyParams {
            tracking: self.tracking.rust()?,
            input_range: channels(&self.input_range),
            output_scale: channels(&self.output_scale),
            evaluation,
        })
    }
}

/// The encoders of `joints` revolute joints (single precision): what `sac_encoder_f32_init`
/// writes from the counts per revolution, the steps of `sac_io::Encoder`. A zero-filled one
/// (`joints` = 0, what a failed init writes) is refused by `sac_encoder_f32_angles`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SacEncoderF32 {
    /// Number of joints N, 2…`SAC_MAX_JOINTS`.
    pub joints: u32,
    /// The step Δ = 2π / counts_per_rev of each joint's encoder \[rad\] (the first `joints`; the
    /// rest are 0).
    pub step: [f32; SAC_MAX_JOINTS],
}

/// The velocity estimator of `joints` joints (single precision): what `sac_estimator_f32_init`
/// writes from the cut-offs and the sample time, the constants of `sac_io::VelocityEstimator`.
/// Each sample, v = v + gain (x − v) with x = (q − q_previous) / dt the backward difference
/// (v = x where gain is 1). A zero-filled one (`joints` = 0, what a failed init writes) is
/// refused by `sac_estimator_f32_update`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SacVelocityEstimatorF32 {
    /// Number of joints N, 2…`SAC_MAX_JOINTS`.
    pub joints: u32,
    /// Sample time T \[s\].
    pub dt: f32,
    /// The low-pass gain 1 − e^(−2π f_c T) of each joint, 1 for the plain backward difference
    /// (the first `joints`; the rest are 0).
    pub gain: [f32; SAC_MAX_JOINTS],
}

/// The state of a velocity estimator (single precision), per joint (the first `joints` are
/// used). All zeros is the state at rest, before the first sample (`sac_estimator_f32_reset`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SacEstimatorStateF32 {
    /// The last finite angle \[rad\] (meaningful once `started`).
    pub previous: [f32; SAC_MAX_JOINTS],
    /// The estimate of the joint's velocity \[rad/s\].
    pub velocity: [f32; SAC_MAX_JOINTS],
    /// Not 0 once the joint has had its first finite sample.
    pub started: [u8; SAC_MAX_JOINTS],
}

/// The first `N` values of `a`, the rest of `SAC_MAX_JOINTS` zero.
fn padded<const N: usize>(a: impl IntoIterator<Item = f32>) -> [f32; SAC_MAX_JOINTS] {
    let mut out = [0.0; SAC_MAX_JOINTS];
    for (o, v) in out.iter_mut().zip(a.into_iter().take(N)) {
        *o = v;
    }
    out
}

/// The status of a parameter of the encoders or the estimator, by the field `sac-io` names.
fn io_status(e: ParamError) -> SacStatus {
    match e.field() {
        "dt" => SacStatus::InvalidEstimatorDt,
        "velocity_cutoff_hz" => SacStatus::InvalidCutoffHz,
        "counts_per_rev" => SacStatus::InvalidCountsPerRev,
        _ => SacStatus::InvalidParameter,
    }
}

impl SacEncoderF32 {
    /// Not initialised: refused by every call.
    pub(crate) const NONE: Self = Self {
        joints: 0,
        step: [0.0; SAC_MAX_JOINTS],
    };

    /// `N` revolute joints' encoders of `counts_per_rev` (each ≥ 1): `sac_io::Encoder`'s steps.
    pub(crate) fn new<const N: usize>(counts_per_rev: [u32; N]) -> Result<Self, SacStatus> {
        let e = Encoder::<f32, N>::new(counts_per_rev, [Axis::Revolute; N]).map_err(io_status)?;
        Ok(Self {
            joints: joints::<N>(),
            step: padded::<N>(e.step().iter().copied()),
        })
    }

    /// The angles of the counters `counts`: `sac_io::Encoder::angles`, counts·Δ per joint (the
    /// count rounded to `f32` through its exact `f64`, as `Real::of` does).
    pub(crate) fn angles<const N: usize>(&self, counts: [i32; N]) -> [f32; N] {
        let mut q = [0.0; N];
        for ((q, c), d) in q.iter_mut().zip(counts).zip(self.step) {
            *q = f32::of(f64::from(c)) * d;
        }
        q
    }
}

impl SacVelocityEstimatorF32 {
    /// Not initialised: refused by every call.
    pub(crate) const NONE: Self = Self {
        joints: 0,
        dt: 0.0,
        gain: [0.0; SAC_MAX_JOINTS],
    };

    /// The estimator of `N` joints with cut-offs `cutoff_hz` \[Hz\] (each in (0, 1/(2 dt))) at
    /// sample time `dt` \[s\] (> 0), or unfiltered for `None`: `sac_io::VelocityEstimator`'s
    /// constants, computed by it in `f64` from the `f32` values.
    pub(crate) fn new<const N: usize>(
        cutoff_hz: Option<[f32; N]>,
        dt: f32,
    ) -> Result<Self, SacStatus> {
        let e = match cutoff_hz {
            Some(f) => VelocityEstimator::<f32, N>::new(f.map(f64::from), f64::from(dt)),
            None => VelocityEstimator::<f32, N>::unfiltered(f64::from(dt)),
        }
        .map_err(io_status)?;
        Ok(Self {
            joints: joints::<N>(),
            // `sac_io` keeps `dt` as `T::of(dt)`: the `f32` it came from.
            dt,
            gain: padded::<N>(e.gain().iter().copied()),
        })
    }

    /// Takes the measured angles `q` of a sample and returns the velocity estimate: the
    /// recursion of `sac_io::VelocityEstimator::update`, operation for operation (the tests
    /// check the bits), on the first `N` joints of `state`. A joint whose sample is not finite
    /// (or whose update would not be) keeps its state and reports its last estimate.
    #[inline(always)]
    pub(crate) fn update<const N: usize>(
        &self,
        state: &mut SacEstimatorStateF32,
        q: [f32; N],
    ) -> [f32; N] {
        let joints = state
            .previous
            .iter_mut()
            .zip(state.velocity.iter_mut())
            .zip(state.started.iter_mut())
            .zip(q.iter().zip(self.gain.iter()));
        for (((previous, v), started), (&q, &g)) in joints {
            if *started == 0 {
                if !q.is_finite() {
                    continue;
                }
                *previous = q;
                *started = 1;
            }
            let x = (q - *previous) / self.dt;
            let next = if g == 1.0 { x } else { *v + g * (x - *v) };
            if next.is_finite() {
                *previous = q;
                *v = next;
            }
        }
        let mut v = [0.0; N];
        for (o, s) in v.iter_mut().zip(state.velocity) {
            *o = s;
        }
        v
    }
}

impl SacEstimatorStateF32 {
    /// The state before the first sample.
    pub(crate) const AT_REST: Self = Self {
        previous: [0.0; SAC_MAX_JOINTS],
        velocity: [0.0; SAC_MAX_JOINTS],
        started: [0; SAC_MAX_JOINTS],
    };
}

/// `N` as a C joint count (`N` ≤ `SAC_MAX_JOINTS`).
fn joints<const N: usize>() -> u32 {
    u32::try_from(N).unwrap_or(0)
}
