//! The signals between a controller and its arm as a controller board has them (docs/sensors.md):
//!
//! * [`Encoder`]: a joint angle as an incremental encoder reports it, `q_meas = Δ·round(q/Δ)`,
//!   `Δ = 2π / counts_per_rev` for a revolute joint (`1 / counts_per_metre` for a prismatic one);
//! * [`VelocityEstimator`]: the joint velocity estimated from those angles, a backward difference
//!   filtered by a first-order low-pass discretised exactly (zero-order hold);
//! * [`ActuatorModel`]: what a motor drive does to a commanded torque, a slew-rate limit, the
//!   drive's torque resolution and its current loop's bandwidth (a first-order lag, exact ZOH).
//!
//! Every type is generic over [`Real`] (`f32` on the chip, `f64` in the harness), holds its state
//! in fixed-size arrays, never allocates and never panics. Each splits into a configuration
//! (validated once, `Copy`, shared) and a state that a step updates, as the controllers of
//! `sac-adapt` do. Their constants (`e^{−2π f dt}`, `2π/counts`) are computed once in `f64` and
//! rounded to the working type, so the same configuration gives the same bits on every target.
//! On a Cortex-M4F (QEMU `mps2-an386`, `cargo xtask fw`) the estimator's update of two joints is
//! 51 instructions (25.5 per joint and sample), bit-identical to the host; `Encoder::angles` 16,
//! the actuator's update with all three stages about 185.
//!
//! A non-finite input never enters a state: the estimator and the actuator hold their last
//! output for a sample that is NaN or infinite, so one bad sample cannot poison the rest of a run.
//!
//! ```
//! use nalgebra::Vector2;
//! use sac_io::{Axis, Encoder, VelocityEstimator};
//!
//! let dt = 1e-3;
//! // 16-bit encoders (Δ = 96 µrad), a 20 Hz low-pass.
//! let encoder = Encoder::<f32, 2>::new([65_536; 2], [Axis::Revolute; 2]).unwrap();
//! let estimator = VelocityEstimator::<f32, 2>::new([20.0; 2], dt).unwrap();
//! let mut state = estimator.at_rest();
//! let mut v = Vector2::zeros();
//! for k in 0..3000 {
//!     let t = k as f32 * dt as f32;
//!     let q = Vector2::new(0.5 * t, -0.25 * t); // constant velocities
//!     v = estimator.update(&mut state, &encoder.quantise(&q));
//! }
//! // Within 0.01 rad/s of the true velocities, quantisation ripple included.
//! assert!((v.x - 0.5).abs() < 0.01 && (v.y + 0.25).abs() < 0.01);
//! ```
#![no_std]
#![deny(missing_docs)]

mod actuator;
mod encoder;
mod velocity;

pub use actuator::{ActuatorModel, ActuatorState};
pub use encoder::{Axis, Encoder};
pub use sac_scalar::{ParamError, Real};
pub use velocity::{EstimatorState, VelocityEstimator};

/// The gain `1 − e^{−2π f dt}` of a first-order low-pass of cut-off `f` \[Hz\] sampled every
/// `dt` \[s\] and discretised exactly with a zero-order hold: `y_k = y_{k−1} + g (x_k − y_{k−1})`.
/// Computed as `−expm1(−2π f dt)`, which keeps its digits when `f dt` is small.
pub fn low_pass_gain(f_hz: f64, dt: f64) -> f64 {
    -libm::expm1(-core::f64::consts::TAU * f_hz * dt)
}

/// Checks a cut-off `f` \[Hz\] against a sample time `dt`: finite and in (0, 1/(2 dt)), below the
/// Nyquist frequency.
fn check_cutoff(field: &'static str, f_hz: f64, dt: f64) -> Result<f64, ParamError> {
    let f = sac_scalar::check_positive(field, f_hz)?;
    if f < 0.5 / dt {
        Ok(f)
    } else {
        Err(ParamError::OutOfRange(field))
    }
}

/// Checks a sample time: finite and > 0.
fn check_dt(dt: f64) -> Result<f64, ParamError> {
    sac_scalar::check_positive("dt", dt)
}
