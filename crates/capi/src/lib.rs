//! The sac controllers from C and C++: DSAC, DMSAC and the fuzzy controller (table or exact
//! evaluation), in `f32` and `f64`, for the paper's two-link arm, a planar arm of 2…7 joints,
//! or any arm whose kinematics the caller supplies as functions. The header `include/sac.h` is
//! generated from this crate by cbindgen; `include/sac.hpp` wraps it for C++17.
//!
//! * **Caller-owned storage.** A controller lives in bytes the caller provides (static, on the
//!   stack, anywhere): `sac_*_storage_size(arm)` bytes (at most `SAC_*_STORAGE_BYTES`), aligned to
//!   `SAC_STORAGE_ALIGN`. No allocation anywhere.
//! * **Status codes.** Every function that can fail returns a `SacStatus` naming what is wrong —
//!   the argument (NULL, misaligned, short storage) or the parameter (`tracking.dt`,
//!   `gamma_pe`, …); `sac_status_str` gives a sentence. Pointers are checked before use.
//! * **The board's signals.** The encoders' counts to joint angles and the velocity estimator of
//!   `sac-io` (the Rust firmware's), in `f32` for 2…7 joints: their configurations and the
//!   estimator's state are plain `#[repr(C)]` structs the caller keeps.
//! * **No panic, no unwind.** No exported function has a panic path: `cargo xtask capi` links
//!   every one of them into a Cortex-M4F image and finds no panic machinery there (the linker
//!   drops the panic handler below when nothing refers to it). On a hosted target the crate
//!   links `std` only for its panic runtime, and an `extern "C"` function aborts rather than
//!   unwinds.
//!
//! The arithmetic is the Rust crates' own, so a C program gets the bits a Rust program gets
//! (`cargo xtask capi` checks it for all three controllers, on the desktop and on the chip).
#![no_std]
#![deny(unsafe_code)]

// A hosted target: `std`'s panic handler and unwinding runtime (never used: nothing here
// panics). A bare-metal target gets the handler below.
#[cfg(not(target_os = "none"))]
extern crate std;

mod exports;
mod ffi;
mod io;
mod paper;
mod status;
mod types;

#[cfg(test)]
mod tests;

pub use exports::*;
pub use status::SacStatus;
pub use types::*;

/// Storage bytes of DSAC in single precision for any arm (the largest: 7 joints, 3 axes).
pub const SAC_DSAC_F32_STORAGE_BYTES: usize = 1024;
/// Storage bytes of DMSAC in single precision for any arm.
pub const SAC_DMSAC_F32_STORAGE_BYTES: usize = 512;
/// Storage bytes of the fuzzy controller in single precision for any arm.
pub const SAC_FUZZY_F32_STORAGE_BYTES: usize = 1280;
/// Storage bytes of DSAC in double precision for any arm.
pub const SAC_DSAC_F64_STORAGE_BYTES: usize = 2048;
/// Storage bytes of DMSAC in double precision for any arm.
pub const SAC_DMSAC_F64_STORAGE_BYTES: usize = 1024;
/// Storage bytes of the fuzzy controller in double precision for any arm.
pub const SAC_FUZZY_F64_STORAGE_BYTES: usize = 2304;

const STORAGE_BYTES_F32: [usize; 3] = [
    SAC_DSAC_F32_STORAGE_BYTES,
    SAC_DMSAC_F32_STORAGE_BYTES,
    SAC_FUZZY_F32_STORAGE_BYTES,
];
const STORAGE_BYTES_F64: [usize; 3] = [
    SAC_DSAC_F64_STORAGE_BYTES,
    SAC_DMSAC_F64_STORAGE_BYTES,
    SAC_FUZZY_F64_STORAGE_BYTES,
];

/// On bare metal: the panic handler a `no_std` library needs. Nothing calls it — no exported
/// function can panic, which `cargo xtask capi` checks on the linked image — so the linker
/// removes it.
#[cfg(all(target_os = "none", not(test)))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
