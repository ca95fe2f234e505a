//! The boundary: checked reads and writes through the caller's pointers, and the controller in
//! the caller's storage. The only module besides `exports.rs` that may use `unsafe`; each
//! block is one read, write or call, after the checks that make it sound.
#![allow(unsafe_code)]

use core::ffi::c_void;
use core::mem::{align_of, size_of};

use nalgebra::{SMatrix, SVector};
use sac_adapt::{
    Channels, Controller, DmsacLaw, DsacLaw, Fault, FuzzyLaw, Kinematics, Real, Tracker,
};
use sac_plant::{ArmParams, PlanarArm, TwoLinkArm};

use crate::status::SacStatus;
use crate::types::{
    SacArm, SacDmsacParams, SacDsacParams, SacFuzzyParams, SacStepInfo, SAC_ARM_CALLBACKS,
    SAC_ARM_PLANAR, SAC_ARM_TWO_LINK, SAC_MAX_AXES, SAC_MAX_CHANNELS, SAC_STORAGE_ALIGN,
};

/// `Err(null)` when `p` is NULL, `Err(misaligned)` when it is not aligned for `U`.
#[inline(always)]
pub(crate) fn check<U>(
    p: *const U,
    null: SacStatus,
    misaligned: SacStatus,
) -> Result<(), SacStatus> {
    if p.is_null() {
        Err(null)
    } else if (p as usize) % align_of::<U>() != 0 {
        Err(misaligned)
    } else {
        Ok(())
    }
}

/// The `N` values at `p`.
///
/// # Safety
/// `p` is non-null, aligned (checked with [`check`]) and points to `N` readable values.
#[inline(always)]
pub(crate) unsafe fn read_array<T: Copy, const N: usize>(p: *const T) -> [T; N] {
    // SAFETY: the caller's contract; `[T; N]` has `T`'s alignment.
    unsafe { p.cast::<[T; N]>().read() }
}

/// Writes the `N` values of `v` to `p`.
///
/// # Safety
/// `p` is non-null, aligned (checked with [`check`]) and points to `N` writable values.
#[inline(always)]
pub(crate) unsafe fn write_array<T: Copy, const N: usize>(p: *mut T, v: [T; N]) {
    // SAFETY: the caller's contract.
    unsafe { p.cast::<[T; N]>().write(v) }
}

/// The kinematics of an arm supplied by the caller's functions.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CallbackArm<T> {
    user: *mut c_void,
    position_jacobian: unsafe extern "C" fn(*mut c_void, *const T, *mut T, *mut T),
    gravity_torque: Option<unsafe extern "C" fn(*mut c_void, *const T, *mut T)>,
}

impl<T: Real, const N: usize, const P: usize> Kinematics<T, N, P> for CallbackArm<T> {
    fn position_jacobian(&self, q: &SVector<T, N>) -> (SVector<T, P>, SMatrix<T, P, N>) {
        let q: [T; N] = (*q).into();
        let mut position = [T::zero(); P];
        // Row-major P × N: row i is ∂Γᵢ/∂q.
        let mut jacobian = [[T::zero(); N]; P];
        // SAFETY: the function was given as `position_jacobian` of a callback arm, whose
        // contract is to read `N` values and write `P` and `P·N`; the arrays have those sizes.
        unsafe {
            (self.position_jacobian)(
                self.user,
                q.as_ptr(),
                position.as_mut_ptr(),
                jacobian.as_mut_ptr().cast::<T>(),
            );
        }
        // `[[T; N]; P]` is read as P columns of N: Jᵀ; transposed, J.
        (
            SVector::from(position),
            SMatrix::<T, N, P>::from(jacobian).transpose(),
        )
    }

    fn gravity_torque(&self, q: &SVector<T, N>) -> SVector<T, N> {
        let mut tau = [T::zero(); N];
        if let Some(g) = self.gravity_torque {
            let q: [T; N] = (*q).into();
            // SAFETY: as above: reads `N` values, writes `N`.
            unsafe { g(self.user, q.as_ptr(), tau.as_mut_ptr()) };
        }
        SVector::from(tau)
    }
}

/// Steps the controller in `slot`: the monomorphic part of `sac_*_step`.
/// The exported step's own signature and calling convention, so that the exported function can
/// end in a plain jump to it (no second call frame).
type StepFn<T> = unsafe extern "C" fn(
    *mut c_void,
    *const T,
    *const T,
    *const T,
    *mut T,
    *mut SacStepInfo<T>,
) -> SacStatus;
/// `reset_adaptation` of the controller in `slot`.
type ResetFn = unsafe fn(*mut u8);
/// `reseed` of the controller in `slot`.
type ReseedFn<T> = unsafe fn(*mut u8, *const T, *const T);

/// The start of every controller's storage: which controller is there, and its operations.
#[repr(C)]
struct Header<T> {
    /// [`Family::TAG`] of the controller; anything else means "not initialised".
    tag: u32,
    step: StepFn<T>,
    reset: ResetFn,
    reseed: ReseedFn<T>,
}

/// A controller and its state, as they lie in the caller's storage.
#[repr(C)]
struct Slot<T, C: Controller<T, N, P>, const N: usize, const P: usize>
where
    T: Real,
{
    header: Header<T>,
    controller: C,
    state: C::State,
}

/// A controller kind in one precision: how the C parameters become a Rust controller.
pub(crate) trait Family<T: Real>: Sized {
    /// The C parameters.
    type Params: Copy;
    /// The storage tag (distinct for every kind and precision).
    const TAG: u32;
    /// The storage, in bytes, that the largest arm needs (the header's constant).
    const STORAGE_BYTES: usize;
    /// The paper's parameters.
    fn paper() -> Self::Params;
    /// Builds the controller for the arm `kinematics` and writes it, with its initial state at
    /// `q0`, to `storage`, which `init` checked.
    ///
    /// # Safety
    /// As [`place`].
    unsafe fn build<K: Kinematics<T, N, P>, const N: usize, const P: usize>(
        storage: *mut u8,
        size: usize,
        kinematics: K,
        params: &Self::Params,
        q0: *const T,
    ) -> Result<(), SacStatus>;
    /// The storage the controller needs for `K`.
    fn size_for<K: Kinematics<T, N, P>, const N: usize, const P: usize>() -> usize;
}

/// DSAC.
pub(crate) struct DsacFamily;
/// DMSAC.
pub(crate) struct DmsacFamily;
/// The fuzzy controller.
pub(crate) struct FuzzyFamily;

/// The storage tags' common part ("SAC" and a format version).
const TAG_BASE: u32 = 0x5341_4300;

/// A precision's bit of the storage tag and its storage bytes per kind.
pub(crate) trait Precision: Real {
    /// 0 for `f32`, 0x10 for `f64`.
    const TAG_BIT: u32;
    /// Storage bytes of DSAC, DMSAC, fuzzy.
    const BYTES: [usize; 3];
}

impl Precision for f32 {
    const TAG_BIT: u32 = 0;
    const BYTES: [usize; 3] = crate::STORAGE_BYTES_F32;
}

impl Precision for f64 {
    const TAG_BIT: u32 = 0x10;
    const BYTES: [usize; 3] = crate::STORAGE_BYTES_F64;
}

macro_rules! family {
    ($family:ty, $law:ident, $params:ident, $index:expr) => {
        impl<T: Precision> Family<T> for $family {
            type Params = $params<T>;
            const TAG: u32 = TAG_BASE | T::TAG_BIT | ($index + 1);
            const STORAGE_BYTES: usize = T::BYTES[$index];
            fn paper() -> Self::Params {
                $params::paper()
            }
            unsafe fn build<K: Kinematics<T, N, P>, const N: usize, const P: usize>(
                storage: *mut u8,
                size: usize,
                kinematics: K,
                params: &Self::Params,
                q0: *const T,
            ) -> Result<(), SacStatus> {
                let params = params.rust::<N, P>()?;
                let controller = Tracker::<T, K, $law<T, N, P>, N, P>::new(kinematics, &params)
                    .map_err(SacStatus::of_param)?;
                // SAFETY: the caller's contract (`place`'s).
                unsafe {
                    place::<T, _, N, P>(
                        storage,
                        size,
                        <Self as Family<T>>::TAG,
                        <Self as Family<T>>::STORAGE_BYTES,
                        controller,
                        q0,
                    )
                }
            }
            fn size_for<K: Kinematics<T, N, P>, const N: usize, const P: usize>() -> usize {
                size_of::<Slot<T, Tracker<T, K, $law<T, N, P>, N, P>, N, P>>()
            }
        }
    };
}

family!(DsacFamily, DsacLaw, SacDsacParams, 0);
family!(DmsacFamily, DmsacLaw, SacDmsacParams, 1);
family!(FuzzyFamily, FuzzyLaw, SacFuzzyParams, 2);

/// Writes `controller`, its initial state at `q0` and its header to `storage`.
///
/// # Safety
/// `storage` is non-null, `SAC_STORAGE_ALIGN`-aligned and `size` bytes writable; `q0` is
/// non-null, aligned and `N` values readable.
unsafe fn place<T: Real, C: Controller<T, N, P>, const N: usize, const P: usize>(
    storage: *mut u8,
    size: usize,
    tag: u32,
    bytes: usize,
    controller: C,
    q0: *const T,
) -> Result<(), SacStatus> {
    // The header's constants cover every arm and alignment (a test checks each arm); these
    // compile-time comparisons fold away.
    let needed = size_of::<Slot<T, C, N, P>>();
    if size < needed || needed > bytes || align_of::<Slot<T, C, N, P>>() > SAC_STORAGE_ALIGN {
        return Err(SacStatus::StorageTooSmall);
    }
    // SAFETY: the caller's contract.
    let q0 = SVector::from(unsafe { read_array::<T, N>(q0) });
    let state = controller.initial_state(&q0);
    let slot = Slot::<T, C, N, P> {
        header: Header {
            tag,
            step: step::<T, C, N, P>,
            reset: reset::<T, C, N, P>,
            reseed: reseed::<T, C, N, P>,
        },
        controller,
        state,
    };
    // SAFETY: `storage` is aligned for the slot and has `size` ≥ its size writable bytes.
    unsafe { storage.cast::<Slot<T, C, N, P>>().write(slot) };
    Ok(())
}

/// Builds the `F` controller for the arm `arm` in `storage` (checked by the caller).
///
/// # Safety
/// As [`place`].
pub(crate) unsafe fn init<T: Precision, F: Family<T>>(
    storage: *mut u8,
    size: usize,
    arm: &SacArm<T>,
    params: &F::Params,
    q0: *const T,
) -> Result<(), SacStatus> {
    // SAFETY (each arm below): the caller's contract, passed on.
    macro_rules! planar {
        ($($n:literal)*) => {
            match arm.joints {
                $($n => {
                    let lengths = core::array::from_fn(|i| arm.lengths.get(i).copied().unwrap_or_else(T::zero));
                    let k = PlanarArm::<T, $n>::new(lengths).map_err(|_| SacStatus::InvalidArmLengths)?;
                    unsafe { F::build::<_, $n, 2>(storage, size, k, params, q0) }
                })*
                _ => Err(SacStatus::InvalidArmJoints),
            }
        };
    }
    macro_rules! callbacks {
        ($k:ident; $(($n:literal, $p:literal))*) => {
            match (arm.joints, arm.axes) {
                $(($n, $p) => unsafe { F::build::<_, $n, $p>(storage, size, $k, params, q0) },)*
                (2..=7, _) => Err(SacStatus::InvalidArmAxes),
                _ => Err(SacStatus::InvalidArmJoints),
            }
        };
    }
    match arm.kind {
        SAC_ARM_TWO_LINK => {
            if arm.joints != 2 {
                return Err(SacStatus::InvalidArmJoints);
            }
            if arm.axes != 2 {
                return Err(SacStatus::InvalidArmAxes);
            }
            let k = two_link(arm)?;
            unsafe { F::build::<_, 2, 2>(storage, size, k, params, q0) }
        }
        SAC_ARM_PLANAR => {
            if arm.axes != 2 {
                return Err(SacStatus::InvalidArmAxes);
            }
            planar!(2 3 4 5 6 7)
        }
        SAC_ARM_CALLBACKS => {
            let k = callback_arm(arm)?;
            callbacks!(k; (2, 2) (3, 2) (3, 3) (4, 2) (4, 3) (5, 2) (5, 3) (6, 2) (6, 3) (7, 2) (7, 3))
        }
        _ => Err(SacStatus::InvalidArmKind),
    }
}

/// The storage the `F` controller needs for `arm`, or 0 when the arm is invalid.
pub(crate) fn storage_size<T: Precision, F: Family<T>>(arm: &SacArm<T>) -> usize {
    macro_rules! sizes {
        ($k:ty; $(($n:literal, $p:literal))*) => {
            match (arm.joints, arm.axes) {
                $(($n, $p) => F::size_for::<$k, $n, $p>(),)*
                _ => 0,
            }
        };
    }
    match arm.kind {
        SAC_ARM_TWO_LINK => sizes!(TwoLinkArm<T>; (2, 2)),
        SAC_ARM_PLANAR => planar_size::<T, F>(arm.joints, arm.axes),
        SAC_ARM_CALLBACKS => {
            sizes!(CallbackArm<T>; (2, 2) (3, 2) (3, 3) (4, 2) (4, 3) (5, 2) (5, 3) (6, 2) (6, 3) (7, 2) (7, 3))
        }
        _ => 0,
    }
}

/// The storage of a planar arm of `joints` (P = 2), or 0 when out of range.
fn planar_size<T: Precision, F: Family<T>>(joints: u32, axes: u32) -> usize {
    if axes != 2 {
        return 0;
    }
    match joints {
        2 => F::size_for::<PlanarArm<T, 2>, 2, 2>(),
        3 => F::size_for::<PlanarArm<T, 3>, 3, 2>(),
        4 => F::size_for::<PlanarArm<T, 4>, 4, 2>(),
        5 => F::size_for::<PlanarArm<T, 5>, 5, 2>(),
        6 => F::size_for::<PlanarArm<T, 6>, 6, 2>(),
        7 => F::size_for::<PlanarArm<T, 7>, 7, 2>(),
        _ => 0,
    }
}

/// The closed-form two-link arm with `arm.lengths[0..2]` (the rest of the paper's parameters
/// do not enter the kinematics).
fn two_link<T: Real>(arm: &SacArm<T>) -> Result<TwoLinkArm<T>, SacStatus> {
    let [l1, l2] = match arm.lengths {
        [a, b, ..] => [a, b],
    };
    let half = T::of(0.5);
    TwoLinkArm::new(ArmParams {
        length: [l1, l2],
        com: [l1 * half, l2 * half],
        ..ArmParams::paper()
    })
    .map_err(|_| SacStatus::InvalidArmLengths)
}

fn callback_arm<T>(arm: &SacArm<T>) -> Result<CallbackArm<T>, SacStatus> {
    Ok(CallbackArm {
        user: arm.user,
        position_jacobian: arm.position_jacobian.ok_or(SacStatus::NullArmCallback)?,
        gravity_torque: arm.gravity_torque,
    })
}

/// The `F` controller's header in `storage` (checked by the caller), if its tag is `F`'s.
///
/// # Safety
/// `storage` is non-null, `SAC_STORAGE_ALIGN`-aligned and holds at least a header's bytes
/// that `init` wrote, or bytes whose tag then differs.
unsafe fn header<T: Precision, F: Family<T>>(
    storage: *mut u8,
) -> Result<(StepFn<T>, ResetFn, ReseedFn<T>), SacStatus> {
    // SAFETY: the tag is the first field, a `u32` (any bits are a value); it is read alone, so
    // that storage no `init` wrote is not read as a header.
    let tag = unsafe { storage.cast::<u32>().read() };
    if tag != F::TAG {
        return Err(SacStatus::StorageNotInitialised);
    }
    // SAFETY: the tag says `init` of `F` wrote a header here.
    let h = unsafe { &*storage.cast::<Header<T>>() };
    Ok((h.step, h.reset, h.reseed))
}

/// `sac_*_reset_adaptation` once its pointer is checked.
///
/// # Safety
/// As [`header`].
pub(crate) unsafe fn dispatch_reset<T: Precision, F: Family<T>>(storage: *mut u8) -> SacStatus {
    // SAFETY: the caller's contract; `reset` is the one `init` stored for this slot.
    match unsafe { header::<T, F>(storage) } {
        Ok((_, reset, _)) => {
            unsafe { reset(storage) };
            SacStatus::Ok
        }
        Err(e) => e,
    }
}

/// `sac_*_reseed` once its pointers are checked.
///
/// # Safety
/// As [`dispatch_step`] for `q` and `q_dot`.
pub(crate) unsafe fn dispatch_reseed<T: Precision, F: Family<T>>(
    storage: *mut u8,
    q: *const T,
    q_dot: *const T,
) -> SacStatus {
    // SAFETY: the caller's contract; `reseed` is the one `init` stored for this slot.
    match unsafe { header::<T, F>(storage) } {
        Ok((_, _, reseed)) => {
            unsafe { reseed(storage, q, q_dot) };
            SacStatus::Ok
        }
        Err(e) => e,
    }
}

/// One step of the controller in `slot`.
///
/// # Safety
/// `slot` holds a `Slot<T, C, N, P>` that `place` wrote; the arrays as [`dispatch_step`] says.
unsafe extern "C" fn step<T: Real, C: Controller<T, N, P>, const N: usize, const P: usize>(
    slot: *mut c_void,
    q: *const T,
    q_dot: *const T,
    u_m: *const T,
    tau: *mut T,
    info: *mut SacStepInfo<T>,
) -> SacStatus {
    // The fast path tests every array pointer at once (a few instructions, one branch); only a
    // call that fails it is diagnosed, argument by argument.
    // `SacStepInfo<T>` has `T`'s alignment (numbers of `T` and a byte), and NULL is aligned:
    // one test covers the four arrays and the optional info.
    let bits = q as usize | q_dot as usize | u_m as usize | tau as usize | info as usize;
    let all_fine = !q.is_null()
        & !q_dot.is_null()
        & !u_m.is_null()
        & !tau.is_null()
        & (bits % align_of::<T>() == 0)
        & (align_of::<SacStepInfo<T>>() == align_of::<T>());
    if !all_fine {
        return step_argument_error(q, q_dot, u_m, tau);
    }
    // SAFETY: the caller's contract.
    let slot = unsafe { &mut *slot.cast::<Slot<T, C, N, P>>() };
    // SAFETY (the three reads): non-null, aligned, N, N and 2P values.
    let q = SVector::from(unsafe { read_array::<T, N>(q) });
    let q_dot = SVector::from(unsafe { read_array::<T, N>(q_dot) });
    let u_m = Channels::<T, P>::from(unsafe { read_array::<[T; P], 2>(u_m.cast::<[T; P]>()) });
    let out = slot.controller.step(&mut slot.state, &q, &q_dot, &u_m);
    // SAFETY: non-null, aligned, N values.
    unsafe { write_array::<T, N>(tau, out.tau.into()) };
    if !info.is_null() {
        // Written straight into the caller's struct: the `P` forces and the `2P` channels of
        // e_y and y_m (the elements after them are left as they were).
        let info = info.cast::<T>();
        let force: [T; P] = out.force.into();
        let e_y: [[T; P]; 2] = out.e_y.into();
        let y_m: [[T; P]; 2] = out.y_m.into();
        // SAFETY (the three writes): `SacStepInfo<T>` is `repr(C)`: `force` (`SAC_MAX_AXES` ≥ P
        // values), `e_y` and `y_m` (`SAC_MAX_CHANNELS` ≥ 2P each) are its first values of `T`,
        // contiguous; `info` is non-null and aligned.
        unsafe {
            write_array(info, force);
            write_array(info.add(SAC_MAX_AXES).cast::<[T; P]>(), e_y);
            write_array(
                info.add(SAC_MAX_AXES + SAC_MAX_CHANNELS).cast::<[T; P]>(),
                y_m,
            );
        }
        // SAFETY: as above; `saturated` follows the arrays.
        unsafe {
            core::ptr::addr_of_mut!((*info.cast::<SacStepInfo<T>>()).saturated)
                .write(u8::from(out.saturated))
        };
    }
    match out.fault {
        None => SacStatus::Ok,
        Some(Fault::NonFiniteInput) => SacStatus::FaultNonFiniteInput,
        Some(Fault::NonFiniteResult) => SacStatus::FaultNonFiniteResult,
        // `Fault` is non-exhaustive: a reason this API has no status for yet is still an ignored
        // step (τ = 0 written), reported as the one of the step's own arithmetic.
        Some(_) => SacStatus::FaultNonFiniteResult,
    }
}

/// `reset_adaptation` of the controller in `slot`.
///
/// # Safety
/// As [`step`].
unsafe fn reset<T: Real, C: Controller<T, N, P>, const N: usize, const P: usize>(slot: *mut u8) {
    // SAFETY: the caller's contract.
    let slot = unsafe { &mut *slot.cast::<Slot<T, C, N, P>>() };
    slot.controller.reset_adaptation(&mut slot.state);
}

/// `reseed` of the controller in `slot`.
///
/// # Safety
/// As [`step`].
unsafe fn reseed<T: Real, C: Controller<T, N, P>, const N: usize, const P: usize>(
    slot: *mut u8,
    q: *const T,
    q_dot: *const T,
) {
    // SAFETY: the caller's contract.
    let slot = unsafe { &mut *slot.cast::<Slot<T, C, N, P>>() };
    // SAFETY: non-null, aligned, N values each.
    let q = SVector::from(unsafe { read_array::<T, N>(q) });
    let q_dot = SVector::from(unsafe { read_array::<T, N>(q_dot) });
    slot.controller.reseed(&mut slot.state, &q, &q_dot);
}

/// A status as the result of a check.
fn status(r: Result<(), SacStatus>) -> SacStatus {
    match r {
        Ok(()) => SacStatus::Ok,
        Err(e) => e,
    }
}

/// `Err` when `storage` is NULL or not `SAC_STORAGE_ALIGN`-aligned.
#[inline(always)]
fn check_storage(storage: *mut c_void) -> Result<*mut u8, SacStatus> {
    if storage.is_null() {
        Err(SacStatus::NullStorage)
    } else if (storage as usize) % SAC_STORAGE_ALIGN != 0 {
        Err(SacStatus::MisalignedStorage)
    } else {
        Ok(storage.cast::<u8>())
    }
}

/// `sac_*_init`.
///
/// # Safety
/// As the exported function says: `storage` is `storage_size` writable bytes, `q0` holds
/// `arm.joints` values.
pub(crate) unsafe fn init_c<T: Precision, F: Family<T>>(
    storage: *mut c_void,
    storage_size: usize,
    arm: *const SacArm<T>,
    params: *const F::Params,
    q0: *const T,
) -> SacStatus {
    let storage = match check_storage(storage) {
        Ok(s) => s,
        Err(e) => return e,
    };
    let result = (|| {
        if storage_size < size_of::<u32>() {
            return Err(SacStatus::StorageTooSmall);
        }
        check(arm, SacStatus::NullArm, SacStatus::MisalignedArm)?;
        check(params, SacStatus::NullParams, SacStatus::MisalignedParams)?;
        check(q0, SacStatus::NullQ0, SacStatus::MisalignedQ0)?;
        // SAFETY: non-null and aligned (checked); every field of these C structs takes any
        // bits (numbers, pointers, nullable function pointers).
        let (arm, params) = unsafe { (arm.read(), params.read()) };
        // SAFETY: storage and q0 checked above; their sizes are the caller's contract.
        unsafe { init::<T, F>(storage, storage_size, &arm, &params, q0) }
    })();
    if result.is_err() && storage_size >= size_of::<u32>() {
        // A failed init leaves no controller behind (a previous one included).
        // SAFETY: non-null, aligned, at least 4 writable bytes.
        unsafe { storage.cast::<u32>().write(0) };
    }
    status(result)
}

/// `sac_*_step`.
///
/// # Safety
/// As the exported function says.
#[inline(always)]
pub(crate) unsafe fn step_c<T: Precision, F: Family<T>>(
    storage: *mut c_void,
    q: *const T,
    q_dot: *const T,
    u_m: *const T,
    tau_out: *mut T,
    info_out: *mut SacStepInfo<T>,
) -> SacStatus {
    let storage_fine = !storage.is_null() & ((storage as usize) % SAC_STORAGE_ALIGN == 0);
    if !storage_fine {
        return status(check_storage(storage).map(|_| ()));
    }
    // SAFETY: checked; what it holds is the tag's to say.
    match unsafe { header::<T, F>(storage.cast::<u8>()) } {
        // SAFETY: `step` is the one `init` stored for this slot; it checks the arrays.
        Ok((step, _, _)) => unsafe { step(storage, q, q_dot, u_m, tau_out, info_out) },
        Err(e) => e,
    }
}

/// What is wrong with the array arguments of a step that failed the fast check.
#[cold]
#[inline(never)]
fn step_argument_error<T>(q: *const T, q_dot: *const T, u_m: *const T, tau: *mut T) -> SacStatus {
    status((|| {
        check(q, SacStatus::NullQ, SacStatus::MisalignedQ)?;
        check(q_dot, SacStatus::NullQDot, SacStatus::MisalignedQDot)?;
        check(u_m, SacStatus::NullUM, SacStatus::MisalignedUM)?;
        check(
            tau.cast_const(),
            SacStatus::NullTau,
            SacStatus::MisalignedTau,
        )?;
        Err(SacStatus::MisalignedInfo)
    })())
}

/// `sac_*_reset_adaptation`.
///
/// # Safety
/// As the exported function says.
pub(crate) unsafe fn reset_c<T: Precision, F: Family<T>>(storage: *mut c_void) -> SacStatus {
    match check_storage(storage) {
        // SAFETY: checked; what it holds is the tag's to say.
        Ok(storage) => unsafe { dispatch_reset::<T, F>(storage) },
        Err(e) => e,
    }
}

/// `sac_*_reseed`.
///
/// # Safety
/// As the exported function says.
pub(crate) unsafe fn reseed_c<T: Precision, F: Family<T>>(
    storage: *mut c_void,
    q: *const T,
    q_dot: *const T,
) -> SacStatus {
    let checked = (|| {
        let storage = check_storage(storage)?;
        check(q, SacStatus::NullQ, SacStatus::MisalignedQ)?;
        check(q_dot, SacStatus::NullQDot, SacStatus::MisalignedQDot)?;
        Ok(storage)
    })();
    match checked {
        // SAFETY: every pointer checked; array lengths are the caller's contract.
        Ok(storage) => unsafe { dispatch_reseed::<T, F>(storage, q, q_dot) },
        Err(e) => e,
    }
}

/// `sac_*_storage_size`: the bytes for `arm`, the largest arm's for NULL, 0 for an invalid arm.
///
/// # Safety
/// `arm` is NULL or points to a readable `SacArm` (alignment checked).
pub(crate) unsafe fn storage_size_c<T: Precision, F: Family<T>>(arm: *const SacArm<T>) -> usize {
    if arm.is_null() {
        return F::STORAGE_BYTES;
    }
    if (arm as usize) % align_of::<SacArm<T>>() != 0 {
        return 0;
    }
    // SAFETY: non-null, aligned; any bits are a `SacArm`.
    storage_size::<T, F>(&unsafe { arm.read() })
}
