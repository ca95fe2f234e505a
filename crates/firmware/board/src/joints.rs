//! The arm's two joints as the controller sees them: encoder counts in, torque out.
// The crate denies `unsafe_code` and allows it for RTIC's `#[app]` module only; this module
// holds none and forbids it.
#![forbid(unsafe_code)]

use nalgebra::Vector2;
use sac_io::{Axis, Encoder, EstimatorState, ParamError, VelocityEstimator};
use stm32f4xx_hal::gpio::{Output, PB0, PB1};
use stm32f4xx_hal::pac::{TIM1, TIM2, TIM3};
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::qei::Qei;
use stm32f4xx_hal::timer::PwmChannel;

use crate::{COUNTS_PER_REV, RATE_HZ, TAU_FULL_SCALE, VELOCITY_CUTOFF_HZ};

/// The two quadrature encoders (timers in encoder mode) and what is needed to turn their
/// counters into q and q̇: `sac_io`'s encoder (counts → angles) and velocity estimator.
pub struct Encoders {
    joint1: Qei<TIM2>,
    joint2: Qei<TIM3>,
    /// The counters at the last read (TIM2 is 32-bit, TIM3 16-bit: both wrap).
    last: [u32; 2],
    /// Counts since power-up, unwrapped.
    counts: [i32; 2],
    /// The joint angles at power-up \[rad\].
    q0: Vector2<f32>,
    /// Counts to angles, `Δ = 2π / COUNTS_PER_REV`.
    encoder: Encoder<f32, 2>,
    /// q̇ from the angles: the backward difference, low-passed at `VELOCITY_CUTOFF_HZ`.
    estimator: VelocityEstimator<f32, 2>,
    /// The estimator's state: the last angles and the estimate.
    velocity: EstimatorState<f32, 2>,
}

impl Encoders {
    /// Starts counting from `q0`, the pose the arm is in now; fails if `COUNTS_PER_REV`,
    /// `VELOCITY_CUTOFF_HZ` or `RATE_HZ` is out of range.
    pub fn new(joint1: Qei<TIM2>, joint2: Qei<TIM3>, q0: Vector2<f32>) -> Result<Self, ParamError> {
        let encoder = Encoder::new([COUNTS_PER_REV; 2], [Axis::Revolute; 2])?;
        let estimator = VelocityEstimator::new([VELOCITY_CUTOFF_HZ; 2], 1.0 / f64::from(RATE_HZ))?;
        let last = [joint1.count(), u32::from(joint2.count())];
        Ok(Self {
            joint1,
            joint2,
            last,
            counts: [0; 2],
            q0,
            encoder,
            velocity: estimator.at_rest(),
            estimator,
        })
    }

    /// q \[rad\] and q̇ \[rad/s\]: the counts' angles (`Encoder::angles`) from the power-up pose,
    /// and the estimator's filtered backward difference of them (its update of both joints: 51
    /// instructions on the QEMU Cortex-M4F, `cargo xtask fw`).
    pub fn read(&mut self) -> (Vector2<f32>, Vector2<f32>) {
        let now = [self.joint1.count(), u32::from(self.joint2.count())];
        // Signed change since the last read, at each counter's width.
        let d1 = now[0].wrapping_sub(self.last[0]) as i32;
        let d2 = i32::from(now[1].wrapping_sub(self.last[1]) as u16 as i16);
        self.last = now;
        self.counts = [
            self.counts[0].wrapping_add(d1),
            self.counts[1].wrapping_add(d2),
        ];
        let q = self.q0 + self.encoder.angles(&self.counts);
        let q_dot = self.estimator.update(&mut self.velocity, &q);
        (q, q_dot)
    }
}

/// The two sign–magnitude motor drivers: a PWM duty and a direction pin each.
pub struct Drives {
    pwm1: PwmChannel<TIM1, 0>,
    pwm2: PwmChannel<TIM1, 1>,
    dir1: PB0<Output>,
    dir2: PB1<Output>,
}

impl Drives {
    /// Enables both channels at zero duty.
    pub fn new(
        mut pwm1: PwmChannel<TIM1, 0>,
        mut pwm2: PwmChannel<TIM1, 1>,
        dir1: PB0<Output>,
        dir2: PB1<Output>,
    ) -> Self {
        pwm1.set_duty(0);
        pwm2.set_duty(0);
        pwm1.enable();
        pwm2.enable();
        Self {
            pwm1,
            pwm2,
            dir1,
            dir2,
        }
    }

    /// Applies τ \[N·m\], clipped to the drivers' full scale; a NaN gives zero duty.
    pub fn write(&mut self, tau: &Vector2<f32>) {
        let max = self.pwm1.get_max_duty();
        let (d1, fwd1) = duty(tau.x, TAU_FULL_SCALE[0], max);
        let (d2, fwd2) = duty(tau.y, TAU_FULL_SCALE[1], max);
        self.dir1.set_state(fwd1.into());
        self.dir2.set_state(fwd2.into());
        self.pwm1.set_duty(d1);
        self.pwm2.set_duty(d2);
    }
}

/// The duty for torque `tau` with `full_scale` at `max` duty, and the direction (`true`:
/// positive).
fn duty(tau: f32, full_scale: f32, max: u16) -> (u16, bool) {
    let share = tau.abs() / full_scale;
    // `as` saturates and maps NaN to 0: no panic, no wrap.
    let d = (share.min(1.0) * f32::from(max)) as u16;
    (d, tau >= 0.0)
}

/// Zero torque, then parks the core: what init does when the controller cannot be built.
pub fn halt(drives: &mut Drives) -> ! {
    drives.write(&Vector2::zeros());
    loop {
        cortex_m::asm::nop();
    }
}
