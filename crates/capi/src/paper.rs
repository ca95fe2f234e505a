//! The paper's scenario for C programs: its arm, start, command and simulated plant, so that a
//! C test or firmware can run the very closed loop the Rust tests run.
#![allow(unsafe_code)]

use nalgebra::Vector2;
use sac_adapt::Real;
use sac_closed_loop::SquarePath;
use sac_plant::{ArmParams, ArmState, Elbow, TwoLinkArm};

use crate::ffi::{check, read_array, write_array};
use crate::status::SacStatus;
use crate::types::{SacArm, SAC_ARM_TWO_LINK, SAC_MAX_JOINTS};

/// The paper's arm as a C arm description.
pub(crate) fn arm<T: Real>() -> SacArm<T> {
    let [l1, l2] = ArmParams::<T>::paper().length;
    let mut lengths = [T::zero(); SAC_MAX_JOINTS];
    let [a, b, ..] = &mut lengths;
    *a = l1;
    *b = l2;
    SacArm {
        kind: SAC_ARM_TWO_LINK,
        joints: 2,
        axes: 2,
        lengths,
        user: core::ptr::null_mut(),
        position_jacobian: None,
        gravity_torque: None,
    }
}

fn paper_arm<T: Real>() -> Result<TwoLinkArm<T>, SacStatus> {
    TwoLinkArm::new(ArmParams::paper()).map_err(SacStatus::of_param)
}

fn status(r: Result<(), SacStatus>) -> SacStatus {
    match r {
        Ok(()) => SacStatus::Ok,
        Err(e) => e,
    }
}

/// `sac_paper_start_*`.
///
/// # Safety
/// `q0` is NULL or 2 writable values.
pub(crate) unsafe fn start<T: Real>(q0: *mut T) -> SacStatus {
    status((|| {
        check(
            q0.cast_const(),
            SacStatus::NullOutput,
            SacStatus::MisalignedOutput,
        )?;
        let q = paper_arm::<T>()?
            .inverse_kinematics(&SquarePath::<T>::paper().corner(0), Elbow::Positive)
            .map_err(|_| SacStatus::Unreachable)?;
        // SAFETY: checked; 2 values by the caller's contract.
        unsafe { write_array::<T, 2>(q0, q.into()) };
        Ok(())
    })())
}

/// `sac_paper_command_*`.
///
/// # Safety
/// `u_m` is NULL or 4 writable values.
pub(crate) unsafe fn command<T: Real>(t: T, u_m: *mut T) -> SacStatus {
    status((|| {
        check(
            u_m.cast_const(),
            SacStatus::NullOutput,
            SacStatus::MisalignedOutput,
        )?;
        let c = SquarePath::<T>::paper().sample(t);
        let [[x, y], [x_dot, y_dot]]: [[T; 2]; 2] = c.into();
        // SAFETY: checked; 4 values by the caller's contract.
        unsafe { write_array::<T, 4>(u_m, [x, y, x_dot, y_dot]) };
        Ok(())
    })())
}

/// `sac_paper_plant_step_*`.
///
/// # Safety
/// `q`, `q_dot` NULL or 2 read-writable values each, `tau` NULL or 2 readable values.
pub(crate) unsafe fn plant_step<T: Real>(
    q: *mut T,
    q_dot: *mut T,
    tau: *const T,
    dt: T,
) -> SacStatus {
    status((|| {
        check(q.cast_const(), SacStatus::NullQ, SacStatus::MisalignedQ)?;
        check(
            q_dot.cast_const(),
            SacStatus::NullQDot,
            SacStatus::MisalignedQDot,
        )?;
        check(tau, SacStatus::NullTau, SacStatus::MisalignedTau)?;
        // SAFETY (the three reads): checked; 2 values each by the caller's contract.
        let s = ArmState {
            q: Vector2::from(unsafe { read_array::<T, 2>(q) }),
            q_dot: Vector2::from(unsafe { read_array::<T, 2>(q_dot) }),
        };
        let tau = Vector2::from(unsafe { read_array::<T, 2>(tau) });
        let next = paper_arm::<T>()?.rk4_step(&s, &tau, dt);
        // SAFETY (both writes): checked; 2 values each.
        unsafe { write_array::<T, 2>(q, next.q.into()) };
        unsafe { write_array::<T, 2>(q_dot, next.q_dot.into()) };
        Ok(())
    })())
}
