//! The sac controllers on a Cortex-M4F (QEMU `mps2-an386`): the paper's closed loop in `f32` for
//! each controller, checked bit for bit against the host, timed, and sized. Run it with
//! `cargo xtask fw` (from the workspace root), which also checks what it prints.
//!
//! Printed, one fact a line (semihosting stdout):
//!
//! ```text
//! insns_per_systick_tick 40.00            SysTick counts instructions (-icount shift=0)
//! insns_per_step dsac_f32 N               controller step, averaged over the run
//! insns_budget dsac_f32 600               its budget (the constants below: the only copy)
//! within_budget dsac_f32 ok               ok | over, the verdict `cargo xtask fw` reads
//! max_abs_diff_vs_host dsac_f32 0         largest |chip − host| over τ, y_m, q, q̇, every step
//! state_fingerprint_vs_host dsac_f32 ok   the whole final controller state, bit for bit
//! insns_per_step rk4_f32 N                the plant's RK4 step (the simulator; no budget)
//! insns_per_step velocity_f32 N           the velocity estimator's update of two joints, with
//! insns_per_joint velocity_f32 N          its budget, verdict, max_abs_diff_vs_host and
//!                                         state_fingerprint_vs_host lines as a controller's
//! insns_per_call encoder_angles_f32 N     two encoders' counts to angles
//! insns_per_step actuator_f32 N           the actuator model's update, every stage on (no
//! outputs_vs_host actuator_f32 ok         budget), its outputs' digest and final state
//! insns_per_call sincos_f32 N
//! size_of DsacState<f32> 112              ...
//! result pass | result FAIL: <reasons>
//! ```
//!
//! A mismatch, an over-budget count or a panic ends QEMU with exit code 1.
#![no_std]
#![no_main]

use core::f32::consts::TAU;
use core::mem::size_of;

use cortex_m::peripheral::Peripherals;
use cortex_m_rt::entry;
use cortex_m_semihosting::hprintln;
use nalgebra::Vector2;
use nalgebra::Vector3;
use panic_semihosting as _;
use sac_adapt::{
    Channels, Controller, Dmsac, DmsacParams, DmsacState, Dsac, DsacParams, DsacState, Fuzzy,
    FuzzyParams, FuzzyState, FuzzyTable, StepOutput, TABLE_INTERVALS,
};
use sac_closed_loop::ClosedLoop;
use sac_io::{ActuatorModel, ActuatorState, Encoder, EstimatorState, VelocityEstimator};
use sac_plant::{ArmState, Elbow};

use sac_firmware::check::{Comparison, Verdict, host_array};
use sac_firmware::host::VELOCITY_F32_REF;
use sac_firmware::host::{self, DMSAC_F32_REF, DSAC_F32_REF, DSAC_N3_F32_REF, FUZZY_F32_REF};
use sac_firmware::shared::VELOCITY_RECORD;
use sac_firmware::shared::{self, Arm, DT, Digest, RECORD, REFERENCE_BYTES, STEPS, Setup};
use sac_firmware::timing::{INSNS_PER_TICK, Ticks, empty_window, timed};

// Instruction budgets per controller step, reference model, kinematics and adaptation included.
// This is the only place they are written: the firmware checks each measured count against its
// budget, prints `insns_budget <name> <budget>` and the verdict `within_budget <name> ok|over`,
// and fails on `over`; `cargo xtask fw` only reads that verdict. Each is the measured count plus
// 5 %, rounded up (measured: DSAC 452, DMSAC 264, fuzzy 318, three-link DSAC 600).
/// Budget of the DSAC step \[instructions\].
const DSAC_BUDGET: u32 = 475;
/// Budget of the DMSAC step \[instructions\].
const DMSAC_BUDGET: u32 = 278;
/// Budget of the fuzzy controller's step (table evaluation) \[instructions\].
const FUZZY_BUDGET: u32 = 334;
/// Budget of the DSAC step of a redundant three-link planar arm with null-space damping
/// \[instructions\].
const DSAC_N3_BUDGET: u32 = 630;
/// Budget of the velocity estimator (`sac_io::VelocityEstimator::update`) per joint and sample
/// \[instructions\]: its update of the paper's two joints is checked against twice this.
const VELOCITY_BUDGET_PER_JOINT: u32 = 28;

/// One control step, not inlined: what a firmware's sample interrupt would call.
#[inline(never)]
fn control_step<C: Controller<f32>>(
    c: &C,
    state: &mut C::State,
    q: &Vector2<f32>,
    q_dot: &Vector2<f32>,
    u_m: &Channels<f32>,
) -> StepOutput<f32, C::Gains> {
    c.step(state, q, q_dot, u_m)
}

/// One plant step, not inlined.
#[inline(never)]
fn plant_step(arm: &Arm, s: &ArmState<f32>, tau: &Vector2<f32>) -> ArmState<f32> {
    arm.rk4_step(s, tau, DT)
}

/// One velocity estimator update of two joints, not inlined: what a sample interrupt calls.
#[inline(never)]
fn velocity_step(
    e: &VelocityEstimator<f32, 2>,
    state: &mut EstimatorState<f32, 2>,
    q: &Vector2<f32>,
) -> Vector2<f32> {
    e.update(state, q)
}

/// Two encoders' counts to angles, not inlined.
#[inline(never)]
fn encoder_angles(e: &Encoder<f32, 2>, counts: &[i32; 2]) -> Vector2<f32> {
    e.angles(counts)
}

/// One actuator update of two joints, not inlined.
#[inline(never)]
fn actuator_step(
    a: &ActuatorModel<f32, 2>,
    state: &mut ActuatorState<f32, 2>,
    command: &Vector2<f32>,
) -> Vector2<f32> {
    a.update(state, command)
}

/// One `sincos_f32`, not inlined.
#[inline(never)]
fn sincos_call(x: f32) -> (f32, f32) {
    sac_scalar::sincos_f32(x)
}

/// Runs the closed loop with `controller` (`ClosedLoop::step`, exactly as the host did), compares
/// every step with the host's `reference` and the final state with `state_fingerprint`; then
/// times the controller's steps on the same trajectory ([`time_controller`]). Prints the figures
/// and checks the `budget`.
fn check_controller<C: Controller<f32>>(
    name: &str,
    controller: &C,
    s: &Setup,
    reference: &[u8; REFERENCE_BYTES],
    state_fingerprint: u64,
    budget: u32,
    verdict: &mut Verdict,
) where
    C::State: core::fmt::Debug,
{
    let mut records = reference.chunks_exact(RECORD * 4);
    let mut comparison = Comparison::default();
    let result = shared::run(
        controller,
        s,
        |sim: &mut ClosedLoop<'_, f32, C>| sim.step(),
        |n, rec| comparison.record(n, rec, records.next().unwrap_or(&[])),
    );
    let state = match result {
        Ok(state) => state,
        Err(e) => {
            verdict.fail(format_args!("{name}: the closed loop does not start: {e}"));
            return;
        }
    };
    let insns = match time_controller(controller, s, reference) {
        Ok((ticks, 0)) => ticks.per_call(u64::from(STEPS)),
        Ok((_, differ)) => {
            verdict.fail(format_args!(
                "{name}: {differ} replayed steps differ from the run"
            ));
            u64::MAX
        }
        Err(e) => {
            verdict.fail(format_args!("{name}: {e}"));
            u64::MAX
        }
    };
    hprintln!("insns_per_step {} {}", name, insns);
    comparison.report(name, &state, state_fingerprint, verdict);
    check_budget(name, insns, budget, verdict);
}

/// Prints `name`'s budget and the verdict `cargo xtask fw` reads, and fails when `insns` is over
/// it. Not inlined, so that this reporting leaves the code around the timed calls as it was.
#[inline(never)]
fn check_budget(name: &str, insns: u64, budget: u32, verdict: &mut Verdict) {
    hprintln!("insns_budget {} {}", name, budget);
    verdict.check(
        insns <= u64::from(budget),
        "within_budget",
        name,
        ["ok", "over"],
        format_args!("{name}: {insns} instructions per step, over the budget of {budget}"),
    );
}

/// Replays `controller`'s steps along the host's trajectory in `reference` — step n sees the arm
/// state the host recorded after step n − 1 and u_m(nT), as in the closed loop — and times each
/// call. Returns the ticks and the number of steps whose τ is not the recorded one bit for bit
/// (none, when the closed loop matched: the replay computes the same thing).
fn time_controller<C: Controller<f32>>(
    controller: &C,
    s: &Setup,
    reference: &[u8; REFERENCE_BYTES],
) -> Result<(Ticks, u32), sac_plant::Unreachable> {
    let mut arm = ClosedLoop::start(controller, &s.arm, &s.path, DT, Elbow::Positive)?.arm;
    let mut state = controller.initial_state(&arm.q);
    let (mut ticks, mut differ) = (Ticks::default(), 0_u32);
    for (n, rec) in (0_u32..).zip(reference.chunks_exact(RECORD * 4)) {
        let [t1, t2, _, _, _, _, q1, q2, qd1, qd2] = host_array(rec);
        // As `ClosedLoop::step`: t = n·T, computed as a product.
        let u_m = s.path.sample(n as f32 * DT);
        let args = (controller, &mut state, &arm.q, &arm.q_dot, &u_m);
        let window = empty_window((args.0, &mut *args.1, args.2, args.3, args.4));
        let (out, gross) = timed(args, |(c, st, q, qd, um)| control_step(c, st, q, qd, um));
        ticks = ticks + Ticks { gross, window };
        if out.tau.x.to_bits() != t1.to_bits() || out.tau.y.to_bits() != t2.to_bits() {
            differ += 1;
        }
        arm = ArmState {
            q: Vector2::new(q1, q2),
            q_dot: Vector2::new(qd1, qd2),
        };
    }
    Ok((ticks, differ))
}

/// Replays the plant's RK4 steps along the host's DSAC trajectory (its arm states and torques),
/// timing each and checking it lands on the host's next state bit for bit.
fn check_rk4(s: &Setup, verdict: &mut Verdict) {
    let start = match ClosedLoop::start(&s.dsac, &s.arm, &s.path, DT, Elbow::Positive) {
        Ok(sim) => sim.arm,
        Err(e) => return verdict.fail(format_args!("rk4: {e}")),
    };
    let mut arm: ArmState<f32> = start;
    let (mut ticks, mut mismatches) = (Ticks::default(), 0_u32);
    for rec in DSAC_F32_REF.chunks_exact(RECORD * 4) {
        let [t1, t2, _, _, _, _, q1, q2, qd1, qd2] = host_array(rec);
        let tau = Vector2::new(t1, t2);
        let window = empty_window((&s.arm, &arm, &tau));
        let (next, gross) = timed((&s.arm, &arm, &tau), |(p, a, tau)| plant_step(p, a, tau));
        ticks = ticks + Ticks { gross, window };
        let host = [q1, q2, qd1, qd2];
        let chip = [next.q.x, next.q.y, next.q_dot.x, next.q_dot.y];
        if chip
            .iter()
            .zip(host)
            .any(|(c, h)| c.to_bits() != h.to_bits())
        {
            mismatches += 1;
        }
        arm = next;
    }
    hprintln!(
        "insns_per_step rk4_f32 {}",
        ticks.per_call(u64::from(STEPS))
    );
    if mismatches > 0 {
        verdict.fail(format_args!(
            "rk4: {mismatches} of {STEPS} steps differ from the host"
        ));
    }
}

/// One DSAC step of a three-link planar arm (N = 3, P = 2), not inlined.
#[inline(never)]
fn control_step_n3(
    c: &Dsac<f32, shared::Planar3, 3, 2>,
    state: &mut DsacState<f32>,
    q: &Vector3<f32>,
    q_dot: &Vector3<f32>,
    u_m: &Channels<f32>,
) -> StepOutput<f32, sac_adapt::DsacGains<f32>, 3, 2> {
    c.step(state, q, q_dot, u_m)
}

/// The three-link case of [`shared::n3_setup`] (a redundant planar arm, N = 3, P = 2, null-space
/// damping on): every step's τ and y_m compared with the host bit for bit, the final state's
/// fingerprint, and the step's cost against its budget.
fn check_dsac_n3(verdict: &mut Verdict) {
    let name = "dsac_n3_f32";
    let s = match shared::n3_setup() {
        Ok(s) => s,
        Err(e) => return verdict.fail(format_args!("{name}: does not build: {e}")),
    };
    let mut records = DSAC_N3_F32_REF.chunks_exact(shared::N3_RECORD * 4);
    let (mut ticks, mut comparison) = (Ticks::default(), Comparison::default());
    let state = shared::run_n3(
        &s,
        |st, q, qd, um| {
            let args = (&s.dsac, &mut *st, q, qd, um);
            let window = empty_window((args.0, &mut *args.1, args.2, args.3, args.4));
            let (out, gross) = timed(args, |(c, st, q, qd, um)| control_step_n3(c, st, q, qd, um));
            ticks = ticks + Ticks { gross, window };
            out
        },
        |n, rec| comparison.record(n, rec, records.next().unwrap_or(&[])),
    );
    let insns = ticks.per_call(u64::from(STEPS));
    hprintln!("insns_per_step {} {}", name, insns);
    comparison.report(name, &state, host::DSAC_N3_F32_STATE, verdict);
    check_budget(name, insns, DSAC_N3_BUDGET, verdict);
}

/// The velocity estimator over the DSAC run's angles, as a firmware feeds it (encoder counts →
/// `Encoder::angles`, a lost sample or two as NaN: [`shared::run_velocity`]): every estimate
/// compared with the host's bit for bit, the final state's fingerprint, and the update's cost
/// against its budget. Then the cost of the counts-to-angles conversion.
fn check_velocity(s: &Setup, verdict: &mut Verdict) {
    let name = "velocity_f32";
    let estimator = &s.io.estimator;
    let mut records = VELOCITY_F32_REF.chunks_exact(VELOCITY_RECORD * 4);
    let (mut ticks, mut comparison) = (Ticks::default(), Comparison::default());
    let state = shared::run_velocity(
        &s.io,
        shared::recorded_q(DSAC_F32_REF),
        |st, q| {
            let args = (estimator, &mut *st, q);
            let window = empty_window((args.0, &mut *args.1, args.2));
            let (v, gross) = timed(args, |(e, st, q)| velocity_step(e, st, q));
            ticks = ticks + Ticks { gross, window };
            v
        },
        |n, v| comparison.record(n, v, records.next().unwrap_or(&[])),
    );
    let insns = ticks.per_call(u64::from(STEPS));
    hprintln!("insns_per_step {} {}", name, insns);
    hprintln!("insns_per_joint {} {}.{}", name, insns / 2, insns % 2 * 5);
    comparison.report(name, &state, host::VELOCITY_F32_STATE, verdict);
    check_budget(name, insns, 2 * VELOCITY_BUDGET_PER_JOINT, verdict);

    let ticks: Ticks = shared::recorded_q(DSAC_F32_REF)
        .map(|q| {
            let counts = s.io.counts(&q);
            Ticks {
                window: empty_window((&s.io.encoder, &counts)),
                gross: timed((&s.io.encoder, &counts), |(e, c)| encoder_angles(e, c)).1,
            }
        })
        .sum();
    hprintln!(
        "insns_per_call encoder_angles_f32 {}",
        ticks.per_call(u64::from(STEPS))
    );
}

/// The actuator model with every stage on ([`shared::ACTUATOR`]) over the DSAC run's torques:
/// its cost (no budget), a digest of every output and its final state against the host's.
fn check_actuator(s: &Setup, verdict: &mut Verdict) {
    let name = "actuator_f32";
    let actuator = &s.io.actuator;
    let (mut ticks, mut digest) = (Ticks::default(), Digest::default());
    let state = shared::run_actuator(
        &s.io,
        shared::recorded_tau(DSAC_F32_REF),
        |st, c| {
            let args = (actuator, &mut *st, c);
            let window = empty_window((args.0, &mut *args.1, args.2));
            let (tau, gross) = timed(args, |(a, st, c)| actuator_step(a, st, c));
            ticks = ticks + Ticks { gross, window };
            tau
        },
        |_, tau| digest.feed(&[tau.x, tau.y]),
    );
    hprintln!(
        "insns_per_step {} {}",
        name,
        ticks.per_call(u64::from(STEPS))
    );
    verdict.check(
        digest.0 == host::ACTUATOR_F32_DIGEST,
        "outputs_vs_host",
        name,
        ["ok", "differ"],
        format_args!(
            "{name}: outputs digest {:#018x}, host {:#018x}",
            digest.0,
            host::ACTUATOR_F32_DIGEST
        ),
    );
    let fingerprint = shared::fingerprint(&state);
    verdict.check(
        fingerprint == host::ACTUATOR_F32_STATE,
        "state_fingerprint_vs_host",
        name,
        ["ok", "differs"],
        format_args!(
            "{name}: final state fingerprint {fingerprint:#018x}, host {:#018x}",
            host::ACTUATOR_F32_STATE
        ),
    );
}

/// The cost of `sincos_f32` on angles spread over the arm's range (−2π..2π).
fn check_sincos() {
    const CALLS: u32 = 4096;
    let angle = |i: u32| (i as f32) * (2.0 * TAU / CALLS as f32) - TAU;
    let ticks: Ticks = (0..CALLS)
        .map(|i| Ticks {
            window: empty_window(angle(i)),
            gross: timed(angle(i), sincos_call).1,
        })
        .sum();
    hprintln!(
        "insns_per_call sincos_f32 {}",
        ticks.per_call(u64::from(CALLS))
    );
}

/// Checks that SysTick counts instructions: `asm::delay(n)` runs exactly 2(n + 1) instructions.
fn check_clock(verdict: &mut Verdict) {
    const N: u32 = 1_000_000;
    let (_, ticks) = timed(N, cortex_m::asm::delay);
    let per_tick_x100 = (2 * u64::from(N + 1) * 100 + ticks / 2) / ticks.max(1);
    hprintln!(
        "insns_per_systick_tick {}.{:02}",
        per_tick_x100 / 100,
        per_tick_x100 % 100
    );
    if per_tick_x100.abs_diff(INSNS_PER_TICK * 100) > 40 {
        verdict.fail(format_args!(
            "SysTick does not tick once per {INSNS_PER_TICK} instructions: run QEMU with \
             `-icount shift=0` on mps2-an386 (as `cargo xtask fw` does)"
        ));
    }
}

fn print_sizes() {
    hprintln!("size_of DsacState<f32> {}", size_of::<DsacState<f32>>());
    hprintln!("size_of Dsac<f32> {}", size_of::<Dsac<f32, Arm>>());
    hprintln!("size_of DsacParams<f32> {}", size_of::<DsacParams<f32>>());
    hprintln!("size_of DmsacState<f32> {}", size_of::<DmsacState<f32>>());
    hprintln!("size_of Dmsac<f32> {}", size_of::<Dmsac<f32, Arm>>());
    hprintln!("size_of DmsacParams<f32> {}", size_of::<DmsacParams<f32>>());
    hprintln!("size_of FuzzyState<f32> {}", size_of::<FuzzyState<f32>>());
    hprintln!("size_of Fuzzy<f32> {}", size_of::<Fuzzy<f32, Arm>>());
    hprintln!("size_of FuzzyParams<f32> {}", size_of::<FuzzyParams<f32>>());
    hprintln!(
        "size_of FuzzyTable<f32> {}",
        size_of::<FuzzyTable<f32, TABLE_INTERVALS>>()
    );
    hprintln!(
        "size_of EstimatorState<f32,2> {}",
        size_of::<EstimatorState<f32, 2>>()
    );
    hprintln!(
        "size_of VelocityEstimator<f32,2> {}",
        size_of::<VelocityEstimator<f32, 2>>()
    );
    hprintln!(
        "size_of ActuatorState<f32,2> {}",
        size_of::<ActuatorState<f32, 2>>()
    );
    hprintln!(
        "size_of ActuatorModel<f32,2> {}",
        size_of::<ActuatorModel<f32, 2>>()
    );
}

#[entry]
fn main() -> ! {
    let mut verdict = Verdict::default();
    match Peripherals::take() {
        Some(mut p) => sac_firmware::timing::start(&mut p.SYST),
        None => verdict.fail(format_args!("the core peripherals are already taken")),
    }
    check_clock(&mut verdict);
    hprintln!(
        "steps {} dt {} simulated_s {}",
        STEPS,
        DT,
        STEPS as f32 * DT
    );
    match shared::setup() {
        Ok(s) => {
            check_controller(
                "dsac_f32",
                &s.dsac,
                &s,
                DSAC_F32_REF,
                host::DSAC_F32_STATE,
                DSAC_BUDGET,
                &mut verdict,
            );
            check_controller(
                "dmsac_f32",
                &s.dmsac,
                &s,
                DMSAC_F32_REF,
                host::DMSAC_F32_STATE,
                DMSAC_BUDGET,
                &mut verdict,
            );
            check_controller(
                "fuzzy_f32",
                &s.fuzzy,
                &s,
                FUZZY_F32_REF,
                host::FUZZY_F32_STATE,
                FUZZY_BUDGET,
                &mut verdict,
            );
            check_rk4(&s, &mut verdict);
            check_dsac_n3(&mut verdict);
            check_velocity(&s, &mut verdict);
            check_actuator(&s, &mut verdict);
        }
        Err(e) => verdict.fail(format_args!("the paper scenario does not build: {e}")),
    }
    check_sincos();
    print_sizes();
    verdict.exit()
}
