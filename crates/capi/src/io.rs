//! The board's signals for C: encoder counts to angles and the velocity estimator of `sac-io`,
//! their configurations and the estimator's state in the caller's structs. Every pointer is
//! checked with `ffi.rs`'s `check` and read or written whole with its `read_array` and
//! `write_array`; each unsafe block is one of those, after its check.
#![allow(unsafe_code)]

use crate::ffi::{check, read_array, write_array};
use crate::status::SacStatus;
use crate::types::{SacEncoderF32, SacEstimatorStateF32, SacVelocityEstimatorF32};

/// Runs `$f::<N>($args)` for `N` = `$joints` in 2…7, or fails with `InvalidJoints`.
macro_rules! by_joints {
    ($joints:expr, $f:ident($($arg:expr),*)) => {
        match $joints {
            2 => $f::<2>($($arg),*),
            3 => $f::<3>($($arg),*),
            4 => $f::<4>($($arg),*),
            5 => $f::<5>($($arg),*),
            6 => $f::<6>($($arg),*),
            7 => $f::<7>($($arg),*),
            _ => Err(SacStatus::InvalidJoints),
        }
    };
}

fn status(r: Result<(), SacStatus>) -> SacStatus {
    match r {
        Ok(()) => SacStatus::Ok,
        Err(e) => e,
    }
}

/// `sac_encoder_f32_init`: on failure `out` (when valid) gets the refused, zero-filled encoder.
///
/// # Safety
/// `counts_per_rev` is NULL or `joints` readable values; `out` NULL or writable.
pub(crate) unsafe fn encoder_init(
    joints: u32,
    counts_per_rev: *const u32,
    out: *mut SacEncoderF32,
) -> SacStatus {
    /// # Safety
    /// `counts_per_rev` is checked and holds `N` values.
    unsafe fn build<const N: usize>(
        counts_per_rev: *const u32,
    ) -> Result<SacEncoderF32, SacStatus> {
        // SAFETY: the caller's contract.
        SacEncoderF32::new::<N>(unsafe { read_array::<u32, N>(counts_per_rev) })
    }
    if let Err(e) = check(
        out.cast_const(),
        SacStatus::NullEncoder,
        SacStatus::MisalignedEncoder,
    ) {
        return e;
    }
    let result = check(
        counts_per_rev,
        SacStatus::NullCountsPerRev,
        SacStatus::MisalignedCountsPerRev,
    )
    // SAFETY: checked; `joints` values by the caller's contract.
    .and_then(|()| unsafe { by_joints!(joints, build(counts_per_rev)) });
    let encoder = *result.as_ref().unwrap_or(&SacEncoderF32::NONE);
    // SAFETY: checked above.
    unsafe { write_array::<SacEncoderF32, 1>(out, [encoder]) };
    status(result.map(|_| ()))
}

/// `sac_encoder_f32_angles`.
///
/// # Safety
/// `encoder` is NULL or readable; `counts` NULL or `encoder.joints` readable values; `q_out` NULL
/// or `encoder.joints` writable values.
pub(crate) unsafe fn encoder_angles(
    encoder: *const SacEncoderF32,
    counts: *const i32,
    q_out: *mut f32,
) -> SacStatus {
    /// # Safety
    /// `counts` and `q_out` are checked and hold `N` values.
    unsafe fn angles<const N: usize>(
        encoder: &SacEncoderF32,
        counts: *const i32,
        q_out: *mut f32,
    ) -> Result<(), SacStatus> {
        // SAFETY (both): the caller's contract.
        let q = encoder.angles::<N>(unsafe { read_array::<i32, N>(counts) });
        unsafe { write_array::<f32, N>(q_out, q) };
        Ok(())
    }
    status((|| {
        check(
            encoder,
            SacStatus::NullEncoder,
            SacStatus::MisalignedEncoder,
        )?;
        check(counts, SacStatus::NullCounts, SacStatus::MisalignedCounts)?;
        check(
            q_out.cast_const(),
            SacStatus::NullOutput,
            SacStatus::MisalignedOutput,
        )?;
        // SAFETY: checked; any bits are a `SacEncoderF32` (numbers).
        let [e] = unsafe { read_array::<SacEncoderF32, 1>(encoder) };
        // SAFETY: checked; `joints` values each by the caller's contract.
        unsafe { by_joints!(e.joints, angles(&e, counts, q_out)) }
    })())
}

/// `sac_estimator_f32_init` (`cutoff_hz` given) and `sac_estimator_f32_init_unfiltered` (not):
/// on failure `out` (when valid) gets the refused, zero-filled estimator.
///
/// # Safety
/// `cutoff_hz`, when given, is NULL or `joints` readable values; `out` NULL or writable.
pub(crate) unsafe fn estimator_init(
    joints: u32,
    cutoff_hz: Option<*const f32>,
    dt: f32,
    out: *mut SacVelocityEstimatorF32,
) -> SacStatus {
    /// # Safety
    /// `cutoff_hz`, when given, is checked and holds `N` values.
    unsafe fn build<const N: usize>(
        cutoff_hz: Option<*const f32>,
        dt: f32,
    ) -> Result<SacVelocityEstimatorF32, SacStatus> {
        // SAFETY: the caller's contract.
        let f = cutoff_hz.map(|p| unsafe { read_array::<f32, N>(p) });
        SacVelocityEstimatorF32::new::<N>(f, dt)
    }
    if let Err(e) = check(
        out.cast_const(),
        SacStatus::NullEstimator,
        SacStatus::MisalignedEstimator,
    ) {
        return e;
    }
    let result = match cutoff_hz {
        Some(p) => check(p, SacStatus::NullCutoffHz, SacStatus::MisalignedCutoffHz),
        None => Ok(()),
    }
    // SAFETY: checked; `joints` values by the caller's contract.
    .and_then(|()| unsafe { by_joints!(joints, build(cutoff_hz, dt)) });
    let estimator = *result.as_ref().unwrap_or(&SacVelocityEstimatorF32::NONE);
    // SAFETY: checked above.
    unsafe { write_array::<SacVelocityEstimatorF32, 1>(out, [estimator]) };
    status(result.map(|_| ()))
}

/// `sac_estimator_f32_reset`.
///
/// # Safety
/// `state` is NULL or writable.
pub(crate) unsafe fn estimator_reset(state: *mut SacEstimatorStateF32) -> SacStatus {
    status(
        check(
            state.cast_const(),
            SacStatus::NullEstimatorState,
            SacStatus::MisalignedEstimatorState,
        )
        // SAFETY: checked.
        .map(|()| unsafe {
            write_array::<SacEstimatorStateF32, 1>(state, [SacEstimatorStateF32::AT_REST])
        }),
    )
}

/// `sac_estimator_f32_update`.
///
/// # Safety
/// `estimator` is NULL or readable, `state` NULL or read-writable; `q` NULL or
/// `estimator.joints` readable values, `q_dot_out` NULL or `estimator.joints` writable values.
#[inline(always)]
pub(crate) unsafe fn estimator_update(
    estimator: *const SacVelocityEstimatorF32,
    state: *mut SacEstimatorStateF32,
    q: *const f32,
    q_dot_out: *mut f32,
) -> SacStatus {
    /// # Safety
    /// Every pointer is checked; `q` and `q_dot_out` hold `N` values.
    #[inline(always)]
    unsafe fn update<const N: usize>(
        e: &SacVelocityEstimatorF32,
        state: *mut SacEstimatorStateF32,
        q: *const f32,
        q_dot_out: *mut f32,
    ) -> Result<(), SacStatus> {
        // SAFETY (the two reads and the two writes): the caller's contract; any bits are a
        // `SacEstimatorStateF32` (numbers).
        let [mut s] = unsafe { read_array::<SacEstimatorStateF32, 1>(state) };
        let v = e.update::<N>(&mut s, unsafe { read_array::<f32, N>(q) });
        unsafe { write_array::<SacEstimatorStateF32, 1>(state, [s]) };
        unsafe { write_array::<f32, N>(q_dot_out, v) };
        Ok(())
    }
    status((|| {
        check(
            estimator,
            SacStatus::NullEstimator,
            SacStatus::MisalignedEstimator,
        )?;
        check(
            state.cast_const(),
            SacStatus::NullEstimatorState,
            SacStatus::MisalignedEstimatorState,
        )?;
        check(q, SacStatus::NullQ, SacStatus::MisalignedQ)?;
        check(
            q_dot_out.cast_const(),
            SacStatus::NullOutput,
            SacStatus::MisalignedOutput,
        )?;
        // SAFETY: checked; any bits are a `SacVelocityEstimatorF32` (numbers).
        let [e] = unsafe { read_array::<SacVelocityEstimatorF32, 1>(estimator) };
        // SAFETY: checked; `joints` values each by the caller's contract.
        unsafe { by_joints!(e.joints, update(&e, state, q, q_dot_out)) }
    })())
}
