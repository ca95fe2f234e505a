//! The no-panic proof: the controllers' step functions and the board signals' updates (the
//! velocity estimator, the actuator model), and nothing that formats or prints.
//!
//! Every input goes through `black_box`, so the optimiser cannot see values it could use to drop
//! a bounds check or a division guard, and every output goes out through `black_box`, so no
//! step is dropped. The panic handler below is the only code that would reference the panic
//! machinery: if no step can panic, the linker's `--gc-sections` removes it and every
//! `core::panicking` function. `cargo xtask fw` then reads the optimised ELF's symbol table and
//! fails if any panic symbol (`rust_begin_unwind`, `core::panicking::*`, `panic_bounds_check`,
//! `unwrap_failed`, …) is left. The `panic-canary` feature adds one bounds-checked index, to show
//! that the check finds a panic path when there is one.
//!
//! The builders are in the same ELF, so the check covers them too (they return errors instead).
//!
//! Each step sits in its own `#[inline(never)]` function (`sac_fw_step_<controller>`, and
//! `sac_fw_step_velocity_f32`, `sac_fw_step_actuator_f32`), so its code size can be read from the
//! symbol table too.
#![no_std]
#![no_main]

use core::hint::black_box;
use core::panic::PanicInfo;

use cortex_m_rt::entry;
use nalgebra::Vector2;
use nalgebra::Vector3;
use sac_adapt::TrackingParams;
use sac_adapt::{
    Channels, Controller, Dmsac, DmsacParams, DmsacState, Dsac, DsacGains, DsacParams, DsacState,
    Fuzzy, FuzzyGains, FuzzyParams, FuzzyState, GainElements, StepOutput,
};
use sac_io::{ActuatorModel, ActuatorState, Axis, Encoder, EstimatorState, VelocityEstimator};
use sac_plant::{ArmParams, PlanarArm, TwoLinkArm};

type Arm = TwoLinkArm<f32>;

/// One DSAC step.
#[inline(never)]
fn sac_fw_step_dsac_f32(
    c: &Dsac<f32, Arm>,
    s: &mut DsacState<f32>,
    q: &Vector2<f32>,
    q_dot: &Vector2<f32>,
    u_m: &Channels<f32>,
) -> StepOutput<f32, DsacGains<f32>> {
    c.step(s, q, q_dot, u_m)
}

/// One DMSAC step.
#[inline(never)]
fn sac_fw_step_dmsac_f32(
    c: &Dmsac<f32, Arm>,
    s: &mut DmsacState<f32>,
    q: &Vector2<f32>,
    q_dot: &Vector2<f32>,
    u_m: &Channels<f32>,
) -> StepOutput<f32, GainElements<f32>> {
    c.step(s, q, q_dot, u_m)
}

/// One fuzzy step (table evaluation, as configured by `FuzzyParams::paper()`).
#[inline(never)]
fn sac_fw_step_fuzzy_f32(
    c: &Fuzzy<f32, Arm>,
    s: &mut FuzzyState<f32>,
    q: &Vector2<f32>,
    q_dot: &Vector2<f32>,
    u_m: &Channels<f32>,
) -> StepOutput<f32, FuzzyGains<f32>> {
    c.step(s, q, q_dot, u_m)
}

/// One DSAC step of a redundant three-link planar arm with null-space damping (N = 3, P = 2).
#[inline(never)]
fn sac_fw_step_dsac_n3_f32(
    c: &Dsac<f32, PlanarArm<f32, 3>, 3, 2>,
    s: &mut DsacState<f32>,
    q: &Vector3<f32>,
    q_dot: &Vector3<f32>,
    u_m: &Channels<f32>,
) -> StepOutput<f32, DsacGains<f32>, 3, 2> {
    c.step(s, q, q_dot, u_m)
}

/// One velocity estimator update of two joints, from the encoders' counts.
#[inline(never)]
fn sac_fw_step_velocity_f32(
    encoder: &Encoder<f32, 2>,
    e: &VelocityEstimator<f32, 2>,
    s: &mut EstimatorState<f32, 2>,
    counts: &[i32; 2],
) -> Vector2<f32> {
    e.update(s, &encoder.angles(counts))
}

/// One actuator update of two joints, every stage on.
#[inline(never)]
fn sac_fw_step_actuator_f32(
    a: &ActuatorModel<f32, 2>,
    s: &mut ActuatorState<f32, 2>,
    command: &Vector2<f32>,
) -> Vector2<f32> {
    a.update(s, command)
}

/// Builds the controllers; the builders return errors instead of panicking, and an error here
/// just parks the core (a real firmware would report it).
#[entry]
fn main() -> ! {
    let Ok(arm) = TwoLinkArm::new(black_box(ArmParams::<f32>::paper())) else {
        park()
    };
    let (Ok(dsac), Ok(dmsac), Ok(fuzzy)) = (
        black_box(DsacParams::<f32>::paper()).build(arm),
        black_box(DmsacParams::<f32>::paper()).build(arm),
        black_box(FuzzyParams::<f32>::paper()).build(arm),
    ) else {
        park()
    };
    let Ok(planar3) = PlanarArm::new(black_box([1.0_f32, 0.8, 0.6])) else {
        park()
    };
    let n3 = DsacParams::<f32, 3, 2> {
        tracking: TrackingParams {
            nullspace_damping: 2.0,
            ..TrackingParams::paper()
        },
        ..DsacParams::paper()
    };
    let Ok(dsac_n3) = black_box(n3).build(planar3) else {
        park()
    };
    let (Ok(encoder), Ok(estimator), Ok(actuator)) = (
        Encoder::<f32, 2>::new(black_box([1 << 20; 2]), [Axis::Revolute; 2]),
        VelocityEstimator::<f32, 2>::new(black_box([20.0; 2]), black_box(1e-3)),
        ActuatorModel::<f32, 2>::new(
            black_box(Some([5_000.0; 2])),
            black_box(Some([0.05; 2])),
            black_box(Some([200.0; 2])),
            black_box(1e-3),
        ),
    ) else {
        park()
    };
    let mut estimator_state = estimator.at_rest();
    let mut actuator_state = actuator.at_rest();
    let q3 = black_box(Vector3::new(0.3_f32, 0.6, 0.4));
    let mut n3_state = dsac_n3.initial_state(&q3);
    let q0 = black_box(Vector2::new(-1.5_f32, 0.28));
    let mut dsac_state = dsac.initial_state(&q0);
    let mut dmsac_state = dmsac.initial_state(&q0);
    let mut fuzzy_state = fuzzy.initial_state(&q0);
    loop {
        let (q, q_dot, u_m) = black_box((q0, Vector2::zeros(), Channels::zeros()));
        black_box(sac_fw_step_dsac_f32(
            black_box(&dsac),
            &mut dsac_state,
            &q,
            &q_dot,
            &u_m,
        ));
        black_box(sac_fw_step_dmsac_f32(
            black_box(&dmsac),
            &mut dmsac_state,
            &q,
            &q_dot,
            &u_m,
        ));
        black_box(sac_fw_step_fuzzy_f32(
            black_box(&fuzzy),
            &mut fuzzy_state,
            &q,
            &q_dot,
            &u_m,
        ));
        let (q3, q3_dot) = black_box((q3, Vector3::zeros()));
        black_box(sac_fw_step_dsac_n3_f32(
            black_box(&dsac_n3),
            &mut n3_state,
            &q3,
            &q3_dot,
            &u_m,
        ));
        black_box(sac_fw_step_velocity_f32(
            black_box(&encoder),
            black_box(&estimator),
            &mut estimator_state,
            &black_box([-250_000, 46_000]),
        ));
        black_box(sac_fw_step_actuator_f32(
            black_box(&actuator),
            &mut actuator_state,
            &black_box(Vector2::new(120.0, -35.0)),
        ));
        #[cfg(feature = "panic-canary")]
        #[allow(
            clippy::indexing_slicing,
            reason = "the canary: a deliberate bounds check"
        )]
        {
            let table = [1_u8, 2, 3];
            black_box(table[black_box(7_usize)]);
        }
    }
}

fn park() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

/// Reached only through a panic; with no panic path in the program, the linker drops it.
#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    park()
}
