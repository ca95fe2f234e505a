//! The C ABI called from Rust: storage sizes, the status of every wrong argument, and a step.
#![allow(unsafe_code)] // calling the exported functions is what this tests
#![allow(clippy::unwrap_used, clippy::indexing_slicing)]

use core::ffi::{c_void, CStr};
use core::ptr::{null, null_mut};

use std::vec::Vec;
use std::{println, vec};

use crate::*;

#[repr(C, align(8))]
struct Storage([u8; 8192]);

fn arms_f64() -> Vec<SacArmF64> {
    unsafe extern "C" fn pj(_: *mut c_void, _: *const f64, _: *mut f64, _: *mut f64) {}
    let mut v = vec![sac_arm_paper_f64()];
    for n in 2..=7 {
        let mut a = sac_arm_paper_f64();
        a.kind = SAC_ARM_PLANAR;
        a.joints = n;
        a.lengths = [1.0; SAC_MAX_JOINTS];
        v.push(a);
        for p in 2..=3u32.min(n) {
            let mut c = a;
            c.kind = SAC_ARM_CALLBACKS;
            c.axes = p;
            c.position_jacobian = Some(pj);
            v.push(c);
        }
    }
    v
}

fn arms_f32() -> Vec<SacArmF32> {
    unsafe extern "C" fn pj(_: *mut c_void, _: *const f32, _: *mut f32, _: *mut f32) {}
    arms_f64()
        .iter()
        .map(|a| SacArmF32 {
            kind: a.kind,
            joints: a.joints,
            axes: a.axes,
            lengths: a.lengths.map(|l| l as f32),
            user: null_mut(),
            position_jacobian: a.position_jacobian.map(|_| pj as _),
            gravity_torque: None,
        })
        .collect()
}

/// Every arm fits the header's constants, and init succeeds in exactly its size.
#[test]
fn every_arm_fits_its_storage_constant() {
    let mut s = Storage([0; 8192]);
    let st = s.0.as_mut_ptr().cast::<c_void>();
    let q0 = [0.3; SAC_MAX_JOINTS];
    let mut largest = [0usize; 6];
    unsafe {
        for a in arms_f32() {
            let sizes = [
                sac_dsac_f32_storage_size(&a),
                sac_dmsac_f32_storage_size(&a),
                sac_fuzzy_f32_storage_size(&a),
            ];
            for (k, n) in sizes.iter().enumerate() {
                assert!(*n > 0, "{a:?}");
                largest[k] = largest[k].max(*n);
            }
            let (d, m, f) = (
                sac_dsac_f32_params_paper(),
                sac_dmsac_f32_params_paper(),
                sac_fuzzy_f32_params_paper(),
            );
            assert_eq!(
                sac_dsac_f32_init(st, sizes[0], &a, &d, q0.as_ptr()),
                SacStatus::Ok
            );
            assert_eq!(
                sac_dsac_f32_init(st, sizes[0] - 1, &a, &d, q0.as_ptr()),
                SacStatus::StorageTooSmall
            );
            assert_eq!(
                sac_dmsac_f32_init(st, sizes[1], &a, &m, q0.as_ptr()),
                SacStatus::Ok
            );
            assert_eq!(
                sac_fuzzy_f32_init(st, sizes[2], &a, &f, q0.as_ptr()),
                SacStatus::Ok
            );
        }
        for a in arms_f64() {
            let sizes = [
                sac_dsac_f64_storage_size(&a),
                sac_dmsac_f64_storage_size(&a),
                sac_fuzzy_f64_storage_size(&a),
            ];
            for (k, n) in sizes.iter().enumerate() {
                assert!(*n > 0, "{a:?}");
                largest[3 + k] = largest[3 + k].max(*n);
            }
            let q0 = [0.3f64; SAC_MAX_JOINTS];
            let (d, m, f) = (
                sac_dsac_f64_params_paper(),
                sac_dmsac_f64_params_paper(),
                sac_fuzzy_f64_params_paper(),
            );
            assert_eq!(
                sac_dsac_f64_init(st, sizes[0], &a, &d, q0.as_ptr()),
                SacStatus::Ok
            );
            assert_eq!(
                sac_dmsac_f64_init(st, sizes[1], &a, &m, q0.as_ptr()),
                SacStatus::Ok
            );
            assert_eq!(
                sac_fuzzy_f64_init(st, sizes[2], &a, &f, q0.as_ptr()),
                SacStatus::Ok
            );
        }
        println!("largest storage (dsac, dmsac, fuzzy in f32, then f64): {largest:?}");
        let consts = [
            SAC_DSAC_F32_STORAGE_BYTES,
            SAC_DMSAC_F32_STORAGE_BYTES,
            SAC_FUZZY_F32_STORAGE_BYTES,
            SAC_DSAC_F64_STORAGE_BYTES,
            SAC_DMSAC_F64_STORAGE_BYTES,
            SAC_FUZZY_F64_STORAGE_BYTES,
        ];
        for (l, c) in largest.iter().zip(consts) {
            assert!(l <= &c, "{largest:?} against {consts:?}");
        }
        assert_eq!(
            sac_dsac_f32_storage_size(null()),
            SAC_DSAC_F32_STORAGE_BYTES
        );
    }
}

/// Each wrong argument gets the status that names it, and no call touches it.
#[test]
fn wrong_arguments_are_named() {
    let mut s = Storage([0; 8192]);
    let st = s.0.as_mut_ptr().cast::<c_void>();
    let arm = sac_arm_paper_f32();
    let p = sac_dsac_f32_params_paper();
    let q = [0.1f32, 0.2];
    let um = [0.0f32; 4];
    let mut tau = [9.0f32; 2];
    let n = SAC_DSAC_F32_STORAGE_BYTES;
    unsafe {
        let mis = st.cast::<u8>().add(4).cast::<c_void>();
        assert_eq!(
            sac_dsac_f32_step(
                st,
                q.as_ptr(),
                q.as_ptr(),
                um.as_ptr(),
                tau.as_mut_ptr(),
                null_mut()
            ),
            SacStatus::StorageNotInitialised
        );
        assert_eq!(
            sac_dsac_f32_init(null_mut(), n, &arm, &p, q.as_ptr()),
            SacStatus::NullStorage
        );
        assert_eq!(
            sac_dsac_f32_init(mis, n, &arm, &p, q.as_ptr()),
            SacStatus::MisalignedStorage
        );
        assert_eq!(
            sac_dsac_f32_init(st, 3, &arm, &p, q.as_ptr()),
            SacStatus::StorageTooSmall
        );
        assert_eq!(
            sac_dsac_f32_init(st, n, null(), &p, q.as_ptr()),
            SacStatus::NullArm
        );
        assert_eq!(
            sac_dsac_f32_init(st, n, &arm, null(), q.as_ptr()),
            SacStatus::NullParams
        );
        assert_eq!(
            sac_dsac_f32_init(st, n, &arm, &p, null()),
            SacStatus::NullQ0
        );
        let bytes = [0u8; 16];
        let odd = bytes
            .as_ptr()
            .wrapping_add(1 + (bytes.as_ptr() as usize & 1))
            .cast::<f32>();
        assert_eq!(
            sac_dsac_f32_init(st, n, &arm, &p, odd),
            SacStatus::MisalignedQ0
        );
        let mut bad = p;
        bad.tracking.dt = -1.0;
        assert_eq!(
            sac_dsac_f32_init(st, n, &arm, &bad, q.as_ptr()),
            SacStatus::InvalidTrackingDt
        );
        let mut bad = p;
        bad.gamma_ix[1][0] = f32::NAN;
        assert_eq!(
            sac_dsac_f32_init(st, n, &arm, &bad, q.as_ptr()),
            SacStatus::InvalidGammaIx
        );
        let mut bad = p;
        bad.tracking.gravity_feedforward = 2;
        assert_eq!(
            sac_dsac_f32_init(st, n, &arm, &bad, q.as_ptr()),
            SacStatus::InvalidTrackingGravityFeedforward
        );
        let mut f = sac_fuzzy_f32_params_paper();
        f.evaluation = 7;
        assert_eq!(
            sac_fuzzy_f32_init(st, n, &arm, &f, q.as_ptr()),
            SacStatus::InvalidEvaluation
        );
        f = sac_fuzzy_f32_params_paper();
        f.output_scale[0][1] = 0.0;
        assert_eq!(
            sac_fuzzy_f32_init(st, n, &arm, &f, q.as_ptr()),
            SacStatus::InvalidOutputScale
        );
        let mut a = arm;
        a.kind = 9;
        assert_eq!(
            sac_dsac_f32_init(st, n, &a, &p, q.as_ptr()),
            SacStatus::InvalidArmKind
        );
        a = arm;
        a.kind = SAC_ARM_PLANAR;
        a.joints = 8;
        assert_eq!(
            sac_dsac_f32_init(st, n, &a, &p, q.as_ptr()),
            SacStatus::InvalidArmJoints
        );
        a.joints = 3;
        a.lengths[2] = 0.0;
        assert_eq!(
            sac_dsac_f32_init(st, n, &a, &p, q.as_ptr()),
            SacStatus::InvalidArmLengths
        );
        a.kind = SAC_ARM_CALLBACKS;
        assert_eq!(
            sac_dsac_f32_init(st, n, &a, &p, q.as_ptr()),
            SacStatus::NullArmCallback
        );

        // A good init, then each wrong step argument.
        assert_eq!(
            sac_dsac_f32_init(st, n, &arm, &p, q.as_ptr()),
            SacStatus::Ok
        );
        let t = tau.as_mut_ptr();
        assert_eq!(
            sac_dsac_f32_step(st, null(), q.as_ptr(), um.as_ptr(), t, null_mut()),
            SacStatus::NullQ
        );
        assert_eq!(
            sac_dsac_f32_step(st, q.as_ptr(), null(), um.as_ptr(), t, null_mut()),
            SacStatus::NullQDot
        );
        assert_eq!(
            sac_dsac_f32_step(st, q.as_ptr(), q.as_ptr(), null(), t, null_mut()),
            SacStatus::NullUM
        );
        assert_eq!(
            sac_dsac_f32_step(
                st,
                q.as_ptr(),
                q.as_ptr(),
                um.as_ptr(),
                null_mut(),
                null_mut()
            ),
            SacStatus::NullTau
        );
        assert_eq!(
            sac_dsac_f32_step(
                st,
                q.as_ptr(),
                q.as_ptr(),
                um.as_ptr(),
                odd.cast_mut(),
                null_mut()
            ),
            SacStatus::MisalignedTau
        );
        assert_eq!(
            sac_dsac_f32_step(
                st,
                q.as_ptr(),
                q.as_ptr(),
                um.as_ptr(),
                t,
                odd.cast_mut().cast()
            ),
            SacStatus::MisalignedInfo
        );
        assert_eq!(tau, [9.0; 2], "no output on a wrong argument");
        // Another controller's storage is refused.
        assert_eq!(
            sac_dmsac_f32_step(st, q.as_ptr(), q.as_ptr(), um.as_ptr(), t, null_mut()),
            SacStatus::StorageNotInitialised
        );
        assert_eq!(
            sac_dsac_f64_reset_adaptation(st),
            SacStatus::StorageNotInitialised
        );
        let nan = [f32::NAN, 0.0];
        assert_eq!(
            sac_dsac_f32_step(st, nan.as_ptr(), q.as_ptr(), um.as_ptr(), t, null_mut()),
            SacStatus::FaultNonFiniteInput
        );
        assert_eq!(tau, [0.0; 2]);
        assert_eq!(sac_dsac_f32_reset_adaptation(st), SacStatus::Ok);
        assert_eq!(
            sac_dsac_f32_reseed(st, q.as_ptr(), q.as_ptr()),
            SacStatus::Ok
        );
        // A failed init leaves no controller.
        assert_eq!(
            sac_dsac_f32_init(st, n, &arm, &bad_dt(p), q.as_ptr()),
            SacStatus::InvalidTrackingDt
        );
        assert_eq!(
            sac_dsac_f32_reset_adaptation(st),
            SacStatus::StorageNotInitialised
        );

        for code in [0, 1, 12, 60, 70, 81, 90, 12345, -1] {
            let s = CStr::from_ptr(sac_status_str(code)).to_str().unwrap();
            assert!(!s.is_empty());
        }
        let s = CStr::from_ptr(sac_status_str(SacStatus::InvalidGammaIx as i32))
            .to_str()
            .unwrap();
        assert!(s.starts_with("gamma_ix"), "{s}");
        assert_eq!(sac_storage_align(), SAC_STORAGE_ALIGN);
    }
}

fn bad_dt(mut p: SacDsacParamsF32) -> SacDsacParamsF32 {
    p.tracking.dt = 0.0;
    p
}

/// The measured angle of joint `i` at sample `k`: a ramp with a wobble, and samples no encoder
/// should give — NaN (the first three of joint 0 among them), ±∞, and `f32::MAX`, finite but
/// its difference over dt is not.
fn hostile_sample(k: usize, i: usize) -> f32 {
    let t = k as f32 * 1e-3;
    match (k * 7 + i * 3) % 41 {
        _ if i == 0 && k < 3 => f32::NAN,
        0 => f32::NAN,
        5 => f32::INFINITY,
        9 if k % 2 == 0 => f32::NEG_INFINITY,
        13 if k > 200 => f32::MAX,
        r => 0.3 + (i as f32 + 1.0) * t + 1e-4 * r as f32,
    }
}

/// `sac_estimator_f32_*` against `sac_io::VelocityEstimator<f32, N>` on [`hostile_sample`]s:
/// the same constants, and every estimate and the whole state bit for bit.
fn estimator_matches_sac_io<const N: usize>(cutoff_hz: Option<[f32; N]>, dt: f32) {
    use nalgebra::SVector;
    let rust = match cutoff_hz {
        Some(f) => sac_io::VelocityEstimator::<f32, N>::new(f.map(f64::from), f64::from(dt)),
        None => sac_io::VelocityEstimator::<f32, N>::unfiltered(f64::from(dt)),
    }
    .unwrap();
    let mut est = SacVelocityEstimatorF32 {
        joints: 99,
        dt: 5.0,
        gain: [5.0; SAC_MAX_JOINTS],
    };
    let joints = N as u32;
    unsafe {
        let s = match cutoff_hz {
            Some(f) => sac_estimator_f32_init(joints, f.as_ptr(), dt, &mut est),
            None => sac_estimator_f32_init_unfiltered(joints, dt, &mut est),
        };
        assert_eq!(s, SacStatus::Ok);
    }
    assert_eq!(est.joints, joints);
    assert_eq!(est.dt.to_bits(), dt.to_bits());
    for (i, g) in est.gain.iter().enumerate() {
        let want = rust.gain().get(i).copied().unwrap_or(0.0);
        assert_eq!(g.to_bits(), want.to_bits(), "gain {i}");
    }
    let mut state = SacEstimatorStateF32 {
        previous: [7.0; SAC_MAX_JOINTS],
        velocity: [7.0; SAC_MAX_JOINTS],
        started: [1; SAC_MAX_JOINTS],
    };
    unsafe { assert_eq!(sac_estimator_f32_reset(&mut state), SacStatus::Ok) };
    let bytes = |s: &SacEstimatorStateF32| {
        let mut b = Vec::new();
        for v in s.previous.iter().chain(s.velocity.iter()) {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend_from_slice(&s.started);
        b
    };
    assert!(
        bytes(&state).iter().all(|b| *b == 0),
        "at rest is all zeros"
    );
    let mut rs = rust.at_rest();
    let (mut held, mut nan) = (0, 0);
    for k in 0..3000 {
        let q: [f32; N] = core::array::from_fn(|i| hostile_sample(k, i));
        nan += q.iter().filter(|q| !q.is_finite()).count();
        let mut v = [f32::NAN; N];
        let before = state;
        let s = unsafe { sac_estimator_f32_update(&est, &mut state, q.as_ptr(), v.as_mut_ptr()) };
        assert_eq!(s, SacStatus::Ok);
        let want = rust.update(&mut rs, &SVector::from(q));
        for i in 0..N {
            assert_eq!(v[i].to_bits(), want[i].to_bits(), "estimate {i} at {k}");
            assert_eq!(state.velocity[i].to_bits(), rs.velocity[i].to_bits());
            assert_eq!(state.previous[i].to_bits(), rs.previous[i].to_bits());
            assert_eq!(state.started[i] != 0, rs.started[i], "started {i} at {k}");
            assert!(state.previous[i].is_finite() && v[i].is_finite());
            held += usize::from(state.velocity[i] == before.velocity[i] && !q[i].is_finite());
        }
        // The joints after the N-th are never touched.
        assert_eq!(&bytes(&state)[4 * N..28], &bytes(&before)[4 * N..28]);
    }
    assert!(
        nan > 100 && held > 100,
        "{nan} hostile samples, {held} held"
    );
}

/// The estimator through the C ABI is `sac_io`'s, bit for bit, on a sequence with NaN samples:
/// the paper's two joints (the firmware's 20 Hz, and two cut-offs), every other joint count, and
/// the unfiltered difference.
#[test]
fn the_estimator_is_sac_io_s_bit_for_bit() {
    estimator_matches_sac_io::<2>(Some([20.0, 20.0]), 1e-3);
    estimator_matches_sac_io::<2>(Some([3.5, 499.0]), 1e-3);
    estimator_matches_sac_io::<3>(Some([40.0, 80.0, 120.0]), 5e-4);
    estimator_matches_sac_io::<4>(Some([20.0; 4]), 1e-3);
    estimator_matches_sac_io::<5>(Some([1.0, 2.0, 3.0, 4.0, 5.0]), 2e-3);
    estimator_matches_sac_io::<6>(Some([20.0; 6]), 1e-3);
    estimator_matches_sac_io::<7>(Some([10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0]), 1e-3);
    estimator_matches_sac_io::<2>(None, 1e-3);
    estimator_matches_sac_io::<7>(None, 1e-2);
}

/// `sac_encoder_f32_*` is `sac_io::Encoder`: the same steps, the same angles of any count.
#[test]
fn the_encoder_is_sac_io_s_bit_for_bit() {
    use sac_io::{Axis, Encoder};
    let cpr: [u32; 7] = [1, 3, 4_096, 1 << 20, 4 * 2_048 * 128, 65_537, u32::MAX];
    let rust = Encoder::<f32, 7>::new(cpr, [Axis::Revolute; 7]).unwrap();
    let mut e = SacEncoderF32 {
        joints: 0,
        step: [0.0; SAC_MAX_JOINTS],
    };
    unsafe { assert_eq!(sac_encoder_f32_init(7, cpr.as_ptr(), &mut e), SacStatus::Ok) };
    for (s, r) in e.step.iter().zip(rust.step().iter()) {
        assert_eq!(s.to_bits(), r.to_bits());
    }
    let mut x = 0x2545_f491_u32;
    for k in 0..2000 {
        let counts: [i32; 7] = core::array::from_fn(|i| match (k + i) % 9 {
            0 => i32::MIN,
            1 => i32::MAX,
            2 => 0,
            3 => -1,
            _ => {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                x as i32
            }
        });
        let mut q = [f32::NAN; 7];
        unsafe {
            assert_eq!(
                sac_encoder_f32_angles(&e, counts.as_ptr(), q.as_mut_ptr()),
                SacStatus::Ok
            )
        };
        let want = rust.angles(&counts);
        for i in 0..7 {
            assert_eq!(q[i].to_bits(), want[i].to_bits(), "{counts:?}");
        }
    }
    // Two joints read two counts and write two angles.
    let mut e2 = e;
    unsafe {
        assert_eq!(
            sac_encoder_f32_init(2, cpr.as_ptr(), &mut e2),
            SacStatus::Ok
        )
    };
    assert_eq!(e2.step[2], 0.0);
    let mut q = [9.0f32; 3];
    unsafe {
        assert_eq!(
            sac_encoder_f32_angles(&e2, [1, -2].as_ptr(), q.as_mut_ptr()),
            SacStatus::Ok
        )
    };
    assert_eq!(q, [e.step[0], -2.0 * e.step[1], 9.0]);
}

/// The sizes C sees (`sizeof` in `tests/c/host.c` asserts the same), and every wrong argument
/// or parameter of the encoder and the estimator gets the status that names it.
#[test]
fn wrong_estimator_arguments_are_named() {
    use core::mem::{align_of, size_of};
    assert_eq!(size_of::<SacEncoderF32>(), 32);
    assert_eq!(size_of::<SacVelocityEstimatorF32>(), 36);
    assert_eq!(size_of::<SacEstimatorStateF32>(), 64);
    assert_eq!(align_of::<SacEncoderF32>(), 4);
    assert_eq!(align_of::<SacVelocityEstimatorF32>(), 4);
    assert_eq!(align_of::<SacEstimatorStateF32>(), 4);

    let f = [20.0f32; SAC_MAX_JOINTS];
    let mut est = SacVelocityEstimatorF32 {
        joints: 0,
        dt: 0.0,
        gain: [0.0; SAC_MAX_JOINTS],
    };
    let mut state = SacEstimatorStateF32 {
        previous: [0.0; SAC_MAX_JOINTS],
        velocity: [0.0; SAC_MAX_JOINTS],
        started: [0; SAC_MAX_JOINTS],
    };
    #[repr(C, align(8))]
    struct Bytes([u8; 128]);
    let bytes = Bytes([0; 128]);
    let odd = bytes.0.as_ptr().wrapping_add(2);
    unsafe {
        let init = |joints: u32, f: *const f32, dt: f32, out: *mut SacVelocityEstimatorF32| {
            sac_estimator_f32_init(joints, f, dt, out)
        };
        let e = &mut est as *mut SacVelocityEstimatorF32;
        for (dt, s) in [
            (1e-3, SacStatus::Ok),
            (0.0, SacStatus::InvalidEstimatorDt),
            (-1e-3, SacStatus::InvalidEstimatorDt),
            (f32::NAN, SacStatus::InvalidEstimatorDt),
            (f32::INFINITY, SacStatus::InvalidEstimatorDt),
        ] {
            assert_eq!(init(2, f.as_ptr(), dt, e), s, "dt {dt}");
            assert_eq!(sac_estimator_f32_init_unfiltered(2, dt, e), s, "dt {dt}");
        }
        for (cutoff, s) in [
            (499.9, SacStatus::Ok),
            (500.0, SacStatus::InvalidCutoffHz),
            (1e9, SacStatus::InvalidCutoffHz),
            (0.0, SacStatus::InvalidCutoffHz),
            (-20.0, SacStatus::InvalidCutoffHz),
            (f32::NAN, SacStatus::InvalidCutoffHz),
            (f32::INFINITY, SacStatus::InvalidCutoffHz),
        ] {
            // The second of three joints; a bad value after the first `joints` is not read.
            let mut c = f;
            c[1] = cutoff;
            assert_eq!(init(3, c.as_ptr(), 1e-3, e), s, "cut-off {cutoff}");
            assert_eq!(
                init(1 + 1, [20.0, 20.0, cutoff].as_ptr(), 1e-3, e),
                SacStatus::Ok
            );
        }
        for joints in [0, 1, 8, u32::MAX] {
            assert_eq!(init(joints, f.as_ptr(), 1e-3, e), SacStatus::InvalidJoints);
            assert_eq!(
                sac_estimator_f32_init_unfiltered(joints, 1e-3, e),
                SacStatus::InvalidJoints
            );
        }
        assert_eq!(init(2, null(), 1e-3, e), SacStatus::NullCutoffHz);
        assert_eq!(init(2, odd.cast(), 1e-3, e), SacStatus::MisalignedCutoffHz);
        assert_eq!(
            init(2, f.as_ptr(), 1e-3, null_mut()),
            SacStatus::NullEstimator
        );
        assert_eq!(
            init(2, f.as_ptr(), 1e-3, odd.cast_mut().cast()),
            SacStatus::MisalignedEstimator
        );
        assert_eq!(
            bytes.0, [0; 128],
            "nothing written through a misaligned pointer"
        );

        // A failed init leaves an estimator every update refuses, and the outputs untouched.
        assert_eq!(init(2, f.as_ptr(), -1.0, e), SacStatus::InvalidEstimatorDt);
        assert_eq!(est.joints, 0);
        let q = [0.1f32, 0.2];
        let mut v = [9.0f32; 2];
        let up = |e: *const SacVelocityEstimatorF32,
                  s: *mut SacEstimatorStateF32,
                  q: *const f32,
                  v: *mut f32| sac_estimator_f32_update(e, s, q, v);
        let st = &mut state as *mut SacEstimatorStateF32;
        assert_eq!(
            up(&est, st, q.as_ptr(), v.as_mut_ptr()),
            SacStatus::InvalidJoints
        );
        assert_eq!(init(2, f.as_ptr(), 1e-3, e), SacStatus::Ok);
        assert_eq!(
            up(null(), st, q.as_ptr(), v.as_mut_ptr()),
            SacStatus::NullEstimator
        );
        assert_eq!(
            up(odd.cast(), st, q.as_ptr(), v.as_mut_ptr()),
            SacStatus::MisalignedEstimator
        );
        assert_eq!(
            up(&est, null_mut(), q.as_ptr(), v.as_mut_ptr()),
            SacStatus::NullEstimatorState
        );
        assert_eq!(
            up(&est, odd.cast_mut().cast(), q.as_ptr(), v.as_mut_ptr()),
            SacStatus::MisalignedEstimatorState
        );
        assert_eq!(up(&est, st, null(), v.as_mut_ptr()), SacStatus::NullQ);
        assert_eq!(
            up(&est, st, odd.cast(), v.as_mut_ptr()),
            SacStatus::MisalignedQ
        );
        assert_eq!(up(&est, st, q.as_ptr(), null_mut()), SacStatus::NullOutput);
        assert_eq!(
            up(&est, st, q.as_ptr(), odd.cast_mut().cast()),
            SacStatus::MisalignedOutput
        );
        assert_eq!(v, [9.0; 2], "no output on a wrong argument");
        assert_eq!(state.started, [0; SAC_MAX_JOINTS], "no state change either");
        assert_eq!(up(&est, st, q.as_ptr(), v.as_mut_ptr()), SacStatus::Ok);
        assert_eq!(v, [0.0; 2]);
        assert_eq!(state.started, [1, 1, 0, 0, 0, 0, 0]);
        assert_eq!(
            sac_estimator_f32_reset(null_mut()),
            SacStatus::NullEstimatorState
        );
        assert_eq!(
            sac_estimator_f32_reset(odd.cast_mut().cast()),
            SacStatus::MisalignedEstimatorState
        );
        assert_eq!(sac_estimator_f32_reset(st), SacStatus::Ok);
        assert_eq!(state.started, [0; SAC_MAX_JOINTS]);

        // A state C filled with anything is still no undefined behaviour (any bits are a value).
        let mut junk = SacEstimatorStateF32 {
            previous: [f32::NAN; SAC_MAX_JOINTS],
            velocity: [f32::INFINITY; SAC_MAX_JOINTS],
            started: [0xa5; SAC_MAX_JOINTS],
        };
        assert_eq!(
            up(&est, &mut junk, q.as_ptr(), v.as_mut_ptr()),
            SacStatus::Ok
        );

        // The encoder.
        let cpr = [4096u32, 0, 4096];
        let mut enc = SacEncoderF32 {
            joints: 5,
            step: [1.0; SAC_MAX_JOINTS],
        };
        let en = &mut enc as *mut SacEncoderF32;
        assert_eq!(
            sac_encoder_f32_init(2, cpr.as_ptr(), en),
            SacStatus::InvalidCountsPerRev
        );
        assert_eq!(enc, SacEncoderF32::NONE, "a failed init leaves no encoder");
        assert_eq!(
            sac_encoder_f32_init(8, cpr.as_ptr(), en),
            SacStatus::InvalidJoints
        );
        assert_eq!(
            sac_encoder_f32_init(1, cpr.as_ptr(), en),
            SacStatus::InvalidJoints
        );
        assert_eq!(
            sac_encoder_f32_init(2, null(), en),
            SacStatus::NullCountsPerRev
        );
        assert_eq!(
            sac_encoder_f32_init(2, odd.cast(), en),
            SacStatus::MisalignedCountsPerRev
        );
        assert_eq!(
            sac_encoder_f32_init(2, cpr.as_ptr(), null_mut()),
            SacStatus::NullEncoder
        );
        assert_eq!(
            sac_encoder_f32_init(2, cpr.as_ptr(), odd.cast_mut().cast()),
            SacStatus::MisalignedEncoder
        );
        let counts = [3i32, -3];
        let mut a = [9.0f32; 2];
        assert_eq!(
            sac_encoder_f32_angles(&enc, counts.as_ptr(), a.as_mut_ptr()),
            SacStatus::InvalidJoints
        );
        assert_eq!(
            sac_encoder_f32_init(1 + 1, [4096u32, 4096].as_ptr(), en),
            SacStatus::Ok
        );
        assert_eq!(
            sac_encoder_f32_angles(null(), counts.as_ptr(), a.as_mut_ptr()),
            SacStatus::NullEncoder
        );
        assert_eq!(
            sac_encoder_f32_angles(odd.cast(), counts.as_ptr(), a.as_mut_ptr()),
            SacStatus::MisalignedEncoder
        );
        assert_eq!(
            sac_encoder_f32_angles(&enc, null(), a.as_mut_ptr()),
            SacStatus::NullCounts
        );
        assert_eq!(
            sac_encoder_f32_angles(&enc, odd.cast(), a.as_mut_ptr()),
            SacStatus::MisalignedCounts
        );
        assert_eq!(
            sac_encoder_f32_angles(&enc, counts.as_ptr(), null_mut()),
            SacStatus::NullOutput
        );
        assert_eq!(
            sac_encoder_f32_angles(&enc, counts.as_ptr(), odd.cast_mut().cast()),
            SacStatus::MisalignedOutput
        );
        assert_eq!(a, [9.0; 2], "no output on a wrong argument");
        assert_eq!(
            bytes.0, [0; 128],
            "nothing written through a misaligned pointer"
        );
        assert_eq!(
            sac_encoder_f32_angles(&enc, counts.as_ptr(), a.as_mut_ptr()),
            SacStatus::Ok
        );
        assert_eq!(a, [3.0 * enc.step[0], -3.0 * enc.step[0]]);

        // Each code's sentence names its argument or parameter.
        for (s, name) in [
            (SacStatus::NullEstimator, "estimator"),
            (SacStatus::MisalignedEstimatorState, "state"),
            (SacStatus::NullCutoffHz, "cutoff_hz"),
            (SacStatus::MisalignedEncoder, "encoder"),
            (SacStatus::NullCountsPerRev, "counts_per_rev"),
            (SacStatus::MisalignedCounts, "counts"),
            (SacStatus::InvalidJoints, "joints"),
            (SacStatus::InvalidEstimatorDt, "dt"),
            (SacStatus::InvalidCutoffHz, "cutoff_hz"),
            (SacStatus::InvalidCountsPerRev, "counts_per_rev"),
        ] {
            let text = CStr::from_ptr(sac_status_str(s as i32)).to_str().unwrap();
            assert!(text.starts_with(name), "{s:?}: {text}");
        }
    }
}
