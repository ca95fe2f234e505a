//! The RTIC template on a real board: an STM32F407 (e.g. STM32F4DISCOVERY, 8 MHz crystal) runs
//! DSAC (the paper's case 3 gains) at 1 kHz between two quadrature encoders and two PWM motor
//! drivers. `cargo xtask fw` builds it (there is no hardware here); docs/firmware.md, "A real
//! board", says how to flash it.
//!
//! | signal                     | peripheral          | pins           |
//! |----------------------------|---------------------|----------------|
//! | 1 kHz control release      | TIM5 update IRQ     | –              |
//! | joint 1 encoder (A, B)     | TIM2, encoder mode  | PA0, PA1       |
//! | joint 2 encoder (A, B)     | TIM3, encoder mode  | PA6, PA7       |
//! | joint 1 / 2 PWM, 20 kHz    | TIM1 CH1 / CH2      | PA8, PA9       |
//! | joint 1 / 2 direction      | GPIO                | PB0, PB1       |
//!
//! The drivers are sign–magnitude (a PWM duty and a direction pin each) with a torque constant
//! folded into [`TAU_FULL_SCALE`]. The arm must be at the path's start pose at power-up (the
//! encoders count from there): homing is the application's business.
#![no_std]
#![no_main]

mod joints;

use core::panic::PanicInfo;

/// A panic parks the core (the steps cannot panic: `cargo xtask fw` proves it for the QEMU
/// build of the same controllers). A product would also cut the drivers' enable line here.
#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    loop {
        cortex_m::asm::nop();
    }
}

/// Encoder counts per joint revolution: a 2,048-line encoder in ×4 quadrature, direct drive.
pub const COUNTS_PER_REV: u32 = 4 * 2_048;
/// The cut-off of the low-pass that filters the encoders' backward difference into q̇ \[Hz\]
/// (`sac_io::VelocityEstimator`). Choose it below the loop's Nyquist frequency (`RATE_HZ` / 2 =
/// 500 Hz; the estimator refuses more) and high enough that its phase lag, atan(f / f_c), stays
/// small at the arm's bandwidth (the reference model's ωn = 10 rad/s, 1.6 Hz: 4.5° at 20 Hz).
/// The lower it is, the less quantisation ripple reaches τ: one count is Δ·`RATE_HZ` = 0.77 rad/s
/// of raw difference here. On the paper's 4.5 m arm 8,192 counts direct drive are coarse
/// (simulated, DSAC's τ chatters at 20 Hz and the loop goes unstable at 50 Hz); behind a 128:1
/// gear (2²⁰ counts, as the QEMU application senses) 20 Hz is clean.
pub const VELOCITY_CUTOFF_HZ: f64 = 20.0;
/// The torque of a 100 % duty cycle, per joint \[N·m\].
pub const TAU_FULL_SCALE: [f32; 2] = [150.0, 80.0];
/// Control rate \[Hz\]: the scenario's T = 1 ms.
pub const RATE_HZ: u32 = 1_000;

/// The RTIC glue: resources and the control task, a call into [`joints`] and the controller.
#[rtic::app(device = stm32f4xx_hal::pac, peripherals = true)]
// RTIC's expansion of this module is `unsafe` code (the interrupt handler it exports, the
// resource cells): allowed in this module only.
#[allow(unsafe_code)]
mod app {
    use sac_adapt::{Controller, Dsac, DsacParams, DsacState};
    use sac_closed_loop::SquarePath;
    use sac_plant::{ArmParams, Elbow, TwoLinkArm};
    use stm32f4xx_hal::pac::TIM5;
    use stm32f4xx_hal::prelude::*;
    use stm32f4xx_hal::qei::Qei;
    use stm32f4xx_hal::rcc::Config;
    use stm32f4xx_hal::timer::{CounterHz, Event, Flag};

    use crate::joints::{Drives, Encoders};

    type Arm = TwoLinkArm<f32>;

    /// The controller and the command path, built once.
    pub struct Plan {
        law: Dsac<f32, Arm>,
        path: SquarePath<f32>,
    }

    #[shared]
    struct Shared {}

    #[local]
    struct Local {
        release: CounterHz<TIM5>,
        encoders: Encoders,
        drives: Drives,
        plan: &'static Plan,
        state: DsacState<f32>,
        n: u32,
    }

    #[init(local = [built: Option<Plan> = None])]
    fn init(cx: init::Context) -> (Shared, Local) {
        let dp = cx.device;
        let mut rcc = dp.RCC.freeze(Config::hse(8.MHz()).sysclk(168.MHz()));
        let gpioa = dp.GPIOA.split(&mut rcc);
        let gpiob = dp.GPIOB.split(&mut rcc);

        let (_, (ch1, ch2, ..)) = dp.TIM1.pwm_hz(20.kHz(), &mut rcc);
        let drives = Drives::new(
            ch1.with(gpioa.pa8),
            ch2.with(gpioa.pa9),
            gpiob.pb0.into_push_pull_output(),
            gpiob.pb1.into_push_pull_output(),
        );

        // The paper's arm, gains and path; the arm starts at rest on the path's start corner.
        let mut drives = drives;
        let path = SquarePath::paper();
        let Ok(arm) = TwoLinkArm::new(ArmParams::<f32>::paper()) else {
            crate::joints::halt(&mut drives)
        };
        let Ok(law) = DsacParams::paper().build(arm) else {
            crate::joints::halt(&mut drives)
        };
        let Ok(q0) = arm.inverse_kinematics(&path.corner(0), Elbow::Positive) else {
            crate::joints::halt(&mut drives)
        };
        let Ok(encoders) = Encoders::new(
            Qei::new(dp.TIM2, (gpioa.pa0, gpioa.pa1), &mut rcc),
            Qei::new(dp.TIM3, (gpioa.pa6, gpioa.pa7), &mut rcc),
            q0,
        ) else {
            crate::joints::halt(&mut drives)
        };
        let plan: &'static Plan = cx.local.built.insert(Plan { law, path });
        let state = plan.law.initial_state(&q0);

        let mut release = dp.TIM5.counter_hz(&mut rcc);
        if release.start(crate::RATE_HZ.Hz()).is_err() {
            crate::joints::halt(&mut drives)
        }
        release.listen(Event::Update);
        (
            Shared {},
            Local {
                release,
                encoders,
                drives,
                plan,
                state,
                n: 0,
            },
        )
    }

    /// The control task: sensors, controller, τ. The highest (and only) priority.
    #[task(binds = TIM5, priority = 2, local = [release, encoders, drives, plan, state, n])]
    fn control(cx: control::Context) {
        let l = cx.local;
        l.release.clear_flags(Flag::Update);
        let (q, q_dot) = l.encoders.read();
        let u_m = l.plan.path.sample(*l.n as f32 * 1e-3);
        let out = l.plan.law.step(l.state, &q, &q_dot, &u_m);
        l.drives.write(&out.tau);
        *l.n = l.n.wrapping_add(1);
    }
}
