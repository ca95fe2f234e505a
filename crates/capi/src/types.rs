//! The C types: arms, parameters and step information, generic over the precision `T` (`f32`
//! or `f64`) and exported to C as `…F32` and `…F64`. Every field is a number, an array of
//! numbers or a pointer, so that any bytes a C caller writes are a valid value.
#![forbid(unsafe_code)]

use core::ffi::c_void;

use sac_adapt::{DmsacParams, DsacParams, Evaluation, FuzzyParams, Limits, Real, TrackingParams};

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
