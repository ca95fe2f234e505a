//! The board's signals for C: encoder counts to angles and the velocity estimator of `sac-io`,
//! their configurations and the estimator's state in the caller's structs. Every pointer is
//! checked with `ffi.rs`'s `check` (the per-sample calls test all of theirs at once first, as
//! the controllers' step does) and read or written whole with its `read_array` and
//! `write_array`, a configuration's `joints` alone first to pick the joint count; each unsafe
//! block is one of those, after its check.
#![allow(unsafe_code)]

use core::mem::align_of;

use crate::ffi::{check, read_array, write_array};
use crate::status::SacStatus;
use crate::types::{SacEncoderF32, SacEstimatorStateF32, SacVelocityEstimatorF32};

/// Runs `$f::<N>($args)` for `N` = `$joints` in 2…7; otherwise `$otherwise`
/// (`Err(InvalidJoints)` when not given).
macro_rules! by_joints {
    ($joints:expr, $f:ident($($arg:expr),*)) => {
        by_joints!($joints, $f($($arg),*), Err(SacStatus::InvalidJoints))
    };
    ($joints:expr, $f:ident($($arg:expr),*), $otherwise:expr) => {
        match $joints {
            2 => $f::<2>($($arg),*),
            3 => $f::<3>($($arg),*),
            4 => $f::<4>($($arg),*),
            5 => $f::<5>($($arg),*),
            6 => $f::<6>($($arg),*),
            7 => $f::<7>($($arg),*),
            _ => $otherwise,
        }
    };
}

/// The alignment of every pointer the per-sample calls take: their structs hold 4-byte numbers
/// only, like their arrays (checked below), so one test covers them all.
const ALIGN: usize = align_of::<f32>();
const _: () = assert!(
    align_of::<SacEncoderF32>() == ALIGN
        && align_of::<SacVelocityEstimatorF32>() == ALIGN
        && align_of::<SacEstimatorStateF32>() == ALIGN
        && align_of::<i32>() == ALIGN
);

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
#[inline(always)]
pub(crate) unsafe fn encoder_angles(
    encoder: *const SacEncoderF32,
    counts: *const i32,
    q_out: *mut f32,
) -> SacStatus {
    /// # Safety
    /// Every pointer is checked; `counts` and `q_out` hold `N` values.
    #[inline(never)]
    unsafe fn angles<const N: usize>(
        encoder: *const SacEncoderF32,
        counts: *const i32,
        q_out: *mut f32,
    ) -> SacStatus {
        // SAFETY (the two reads and the write): the caller's contract; any bits are a
        // `SacEncoderF32` (numbers).
        let [e] = unsafe { read_array::<SacEncoderF32, 1>(encoder) };
        let q = e.angles::<N>(unsafe { read_array::<i32, N>(counts) });
        unsafe { write_array::<f32, N>(q_out, q) };
        SacStatus::Ok
    }
    // The fast path tests the three pointers at once, as the controllers' step does; only a
    // call that fails it is diagnosed, argument by argument.
    let bits = encoder as usize | counts as usize | q_out as usize;
    let all_fine = !encoder.is_null() & !counts.is_null() & !q_out.is_null() & (bits % ALIGN == 0);
    if !all_fine {
        return angles_argument_error(encoder, counts, q_out);
    }
    // SAFETY: checked; `joints` is the first field of the `repr(C)` struct, a `u32`.
    let [joints] = unsafe { read_array::<u32, 1>(encoder.cast::<u32>()) };
    // SAFETY: every pointer checked; `joints` values each by the caller's contract.
    unsafe {
        by_joints!(
            joints,
            angles(encoder, counts, q_out),
            SacStatus::InvalidJoints
        )
    }
}

/// What is wrong with the arguments of an angles call that failed the fast check.
#[cold]
#[inline(never)]
fn angles_argument_error(
    encoder: *const SacEncoderF32,
    counts: *const i32,
    q_out: *mut f32,
) -> SacStatus {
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
        )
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
    #[inline(never)]
    unsafe fn update<const N: usize>(
        estimator: *const SacVelocityEstimatorF32,
        state: *mut SacEstimatorStateF32,
        q: *const f32,
        q_dot_out: *mut f32,
    ) -> SacStatus {
        // SAFETY (the three reads and the two writes): the caller's contract; any bits are a
        // `SacVelocityEstimatorF32` or a `SacEstimatorStateF32` (numbers).
        let [e] = unsafe { read_array::<SacVelocityEstimatorF32, 1>(estimator) };
        let [mut s] = unsafe { read_array::<SacEstimatorStateF32, 1>(state) };
        let v = e.update::<N>(&mut s, unsafe { read_array::<f32, N>(q) });
        unsafe { write_array::<SacEstimatorStateF32, 1>(state, [s]) };
        unsafe { write_array::<f32, N>(q_dot_out, v) };
        SacStatus::Ok
    }
    // The fast path tests the four pointers at once, as the controllers' step does; only a
    // call that fails it is diagnosed, argument by argument.
    let bits = estimator as usize | state as usize | q as usize | q_dot_out as usize;
    let all_fine = !estimator.is_null()
        & !state.is_null()
        & !q.is_null()
        & !q_dot_out.is_null()
        & (bits % ALIGN == 0);
    if !all_fine {
        return update_argument_error(estimator, state, q, q_dot_out);
    }
    // SAFETY: checked; `joints` is the first field of the `repr(C)` struct, a `u32`.
    let [joints] = unsafe { read_array::<u32, 1>(estimator.cast::<u32>()) };
    // SAFETY: every pointer checked; `joints` values each by the caller's contract.
    unsafe {
        by_joints!(
            joints,
            update(estimator, state, q, q_dot_out),
            SacStatus::InvalidJoints
        )
    }
}

/// What is wrong with the arguments of an update that failed the fast check.
#[cold]
#[inline(never)]
fn update_argument_error(
    estimator: *const SacVelocityEstimatorF32,
    state: *mut SacEstimatorStateF32,
    q: *const f32,
    q_dot_out: *mut f32,
) -> SacStatus {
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
        )
    })())
}
