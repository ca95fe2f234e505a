//! The sac controllers as a firmware engineer runs them: an RTIC 2 application on QEMU
//! `mps2-an386`. Run it with `cargo xtask fw` (from the workspace root), which checks what it
//! prints; docs/firmware.md, "The RTIC template", explains its output.
//!
//! * `control` (priority 2, the highest): bound to the CMSDK timer TIMER0, released at 1 kHz
//!   (the scenario's T = 1 ms). Reads the (simulated) sensors — the arm's angles rounded to
//!   encoder counts, q̇ from them by `sac_io::VelocityEstimator` —, steps the controller (DSAC, or
//!   DMSAC / fuzzy with the `dmsac` / `fuzzy` feature), writes τ, advances the simulated arm (the
//!   host's RK4 plant), compares the sample bit for bit with the host's, and queues a telemetry
//!   record every 10 samples. It never waits: a full queue drops the record and counts it.
//! * `print` (priority 1): empties the queue to the host, one `telemetry …` line a record; once
//!   the run is over, prints the summary and ends QEMU (exit code 1 when a sample differs from the
//!   host's).
//! * `idle`: spins between interrupts (see its doc for why not `wfi` under QEMU).
//!
//! Printed at the end:
//!
//! ```text
//! rtic_controller dsac_f32
//! rtic_encoder_counts_per_rev 1048576 / rtic_velocity_cutoff_hz 20   what the controller senses
//! rtic_board_clock_hz 25000000        the clock the load is stated at (one instruction a cycle)
//! rtic_period_insns 25000             measured interval between releases
//! rtic_deadline_misses 0
//! rtic_control_insns_max N            the longest control task, instructions
//! rtic_control_insns_mean N
//! rtic_control_load_pct X             insns_max / period, percent
//! telemetry_queued N / telemetry_dropped N / telemetry_printed N
//! max_abs_diff_vs_host dsac_f32 0 / state_fingerprint_vs_host dsac_f32 ok
//! result pass | result FAIL: …
//! ```
#![no_std]
#![no_main]

mod control;
mod telemetry;

use cortex_m_semihosting::hprintln;
use panic_semihosting as _;
use sac_firmware::check::Verdict;
use sac_firmware::shared::{self, STEPS};

use control::{BOARD_HZ, NAME, PERIOD_INSNS, STATE_FINGERPRINT, Summary};
use telemetry::Printer;

/// Prints the summary and ends QEMU: exit code 0 when every sample matched the host's.
fn finish(summary: &Summary, printer: &Printer) -> ! {
    let s = &summary.stats;
    let mut verdict = Verdict::default();
    hprintln!("rtic_controller {}", NAME);
    hprintln!("rtic_encoder_counts_per_rev {}", shared::COUNTS_PER_REV);
    hprintln!("rtic_velocity_cutoff_hz {}", shared::VELOCITY_CUTOFF_HZ);
    hprintln!("rtic_samples {}", s.samples);
    hprintln!("rtic_board_clock_hz {}", BOARD_HZ);
    hprintln!("rtic_period_insns {}", s.period_insns());
    hprintln!("rtic_deadline_misses {}", s.deadline_misses);
    hprintln!("rtic_control_insns_max {}", s.insns_max);
    hprintln!(
        "rtic_control_insns_mean {}",
        s.insns_total / u64::from(s.samples.max(1))
    );
    let load_x100 = s.insns_max * 10_000 / u64::from(PERIOD_INSNS);
    hprintln!(
        "rtic_control_load_pct {}.{:02}",
        load_x100 / 100,
        load_x100 % 100
    );
    hprintln!("telemetry_queued {}", s.queued);
    hprintln!("telemetry_dropped {}", s.dropped);
    hprintln!("telemetry_printed {}", printer.printed);
    if s.samples != STEPS {
        verdict.fail(format_args!("{} samples, not {STEPS}", s.samples));
    }
    if printer.failed > 0 {
        verdict.fail(format_args!(
            "{} telemetry records could not be printed",
            printer.failed
        ));
    }
    summary
        .comparison
        .report(NAME, &summary.state, STATE_FINGERPRINT, &mut verdict);
    verdict.exit()
}

/// Prints why the application cannot start and ends QEMU with exit code 1.
fn abort(why: core::fmt::Arguments) -> ! {
    let mut verdict = Verdict::default();
    verdict.fail(why);
    verdict.exit()
}

/// The RTIC glue: resources and the three contexts, each a call into the modules above.
#[rtic::app(device = sac_mps2, peripherals = false, dispatchers = [UART2RX])]
// RTIC's expansion of this module is `unsafe` code (the interrupt handlers it exports, the
// resource cells it hands out): allowed here, in this module only, which holds nothing else.
#[allow(unsafe_code)]
mod app {
    use cortex_m_semihosting::hio;
    use heapless::spsc::{Consumer, Producer, Queue};
    use sac_firmware::shared::{self, Setup};
    use sac_mps2::{Timer, TimerId};

    use crate::control::{Control, Summary, Tick};
    use crate::telemetry::{Printer, QUEUE, Record};

    #[shared]
    struct Shared {
        /// Set by `control` when the run is complete.
        summary: Option<Summary>,
    }

    #[local]
    struct Local {
        control: Control,
        producer: Producer<'static, Record>,
        consumer: Consumer<'static, Record>,
        printer: Printer,
    }

    #[init(local = [queue: Queue<Record, QUEUE> = Queue::new(), setup: Option<Setup> = None])]
    fn init(cx: init::Context) -> (Shared, Local) {
        let mut core = cx.core;
        sac_firmware::timing::start(&mut core.SYST);
        let setup = match shared::setup() {
            Ok(s) => &*cx.local.setup.insert(s),
            Err(e) => crate::abort(format_args!("the paper scenario does not build: {e}")),
        };
        let Some(timer) = Timer::take(TimerId::Timer0) else {
            crate::abort(format_args!("TIMER0 is taken"))
        };
        let Ok(out) = hio::hstdout() else {
            crate::abort(format_args!("no semihosting stdout"))
        };
        let control = match Control::start(setup, timer) {
            Ok(c) => c,
            Err(e) => crate::abort(format_args!("the closed loop does not start: {e}")),
        };
        let (producer, consumer) = cx.local.queue.split();
        (
            Shared { summary: None },
            Local {
                control,
                producer,
                consumer,
                printer: Printer::new(out),
            },
        )
    }

    /// Spins rather than sleeping. Under `-icount`, a `wfi` lets QEMU warp its virtual time to
    /// the next timer event, and the releases then no longer come every 25,000 instructions (the
    /// firmware measured every 50,000 with `sleep=off`, and a host-dependent figure without); a
    /// spinning core keeps virtual time and instructions in lockstep. A board sleeps here.
    #[idle]
    fn idle(_: idle::Context) -> ! {
        loop {
            cortex_m::asm::nop();
        }
    }

    #[task(binds = TIMER0, priority = 2, local = [control, producer], shared = [summary])]
    fn control(mut cx: control::Context) {
        let spawn = match cx.local.control.tick(cx.local.producer) {
            Tick::Sampled(queued) => queued,
            Tick::Done => {
                let summary = cx.local.control.summary();
                cx.shared.summary.lock(|s| *s = summary);
                true
            }
        };
        // Already pending or running: it will find the record anyway.
        if spawn {
            let _ = print::spawn();
        }
    }

    #[task(priority = 1, local = [consumer, printer], shared = [summary])]
    async fn print(mut cx: print::Context) {
        while let Some(r) = cx.local.consumer.dequeue() {
            cx.local.printer.print(&r);
        }
        if let Some(summary) = cx.shared.summary.lock(|s| *s) {
            crate::finish(&summary, cx.local.printer);
        }
    }
}
