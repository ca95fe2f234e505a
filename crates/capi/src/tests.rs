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
