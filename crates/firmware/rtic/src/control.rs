//! The control task's work, one call per timer release ([`Control::tick`]): read the sensors (the
//! encoders' angles and the velocity estimator's q̇ from them, `sac-io`), step the controller,
//! write τ, advance the simulated arm; compare the sample with the host's,
//! hand a decimated telemetry record to the printer without blocking, and account for the
//! task's own timing (instructions, deadline misses).
//!
//! Nothing here formats, prints or allocates, and no path of `tick` can panic: `cargo xtask fw`
//! walks the calls reachable from the timer's interrupt handler in the optimised ELF and fails on
//! any panic symbol (docs/firmware.md, "The bench").
// The crate denies `unsafe_code` and allows it for RTIC's `#[app]` module only; this module
// holds none and forbids it.
#![forbid(unsafe_code)]

use cortex_m::peripheral::SYST;
use heapless::spsc::Producer;
use sac_closed_loop::ClosedLoop;
use sac_firmware::check::Comparison;
use sac_firmware::shared::{self, DT, Io, RECORD, STEPS, SensedState, Setup};
use sac_firmware::timing::{INSNS_PER_TICK, elapsed};
use sac_io::EstimatorState;
use sac_mps2::{SYSCLK_HZ, Timer};
use sac_plant::{Elbow, Unreachable};

use crate::telemetry::{self, DECIMATION, Record};

#[cfg(all(feature = "dmsac", feature = "fuzzy"))]
compile_error!("choose one controller: the feature `dmsac` or `fuzzy` (DSAC with neither)");

/// The controller the build runs, its name and the host's reference for it: the closed loop
/// sensing the arm through the encoders and the estimator (`shared::run_sensed`).
mod chosen {
    use sac_adapt::Controller;
    use sac_firmware::host;
    use sac_firmware::shared::{REFERENCE_BYTES, Setup};

    /// Declares the chosen controller: its type, its `Setup` field, its name and reference.
    macro_rules! chosen {
        ($doc:literal, $law:ident, $field:ident, $name:literal, $reference:ident, $state:ident) => {
            #[doc = $doc]
            pub type Law = sac_adapt::$law<f32, sac_firmware::shared::Arm>;
            /// Its name in the output.
            pub const NAME: &str = $name;
            /// The host's per-step records for it, sensing the arm through the encoders and
            /// the velocity estimator.
            pub static REFERENCE: &[u8; REFERENCE_BYTES] = host::$reference;
            /// The host's fingerprint of its final state and the estimator's.
            pub const STATE_FINGERPRINT: u64 = host::$state;
            /// It, in the scenario.
            pub fn law(s: &Setup) -> &Law {
                &s.$field
            }
        };
    }

    #[cfg(not(any(feature = "dmsac", feature = "fuzzy")))]
    chosen!(
        "Case 3 of the paper, DSAC.",
        Dsac,
        dsac,
        "dsac_f32",
        DSAC_SENSED_F32_REF,
        DSAC_SENSED_F32_STATE
    );
    #[cfg(feature = "dmsac")]
    chosen!(
        "Case 1 of the paper, DMSAC.",
        Dmsac,
        dmsac,
        "dmsac_f32",
        DMSAC_SENSED_F32_REF,
        DMSAC_SENSED_F32_STATE
    );
    #[cfg(all(feature = "fuzzy", not(feature = "dmsac")))]
    chosen!(
        "Case 2 of the paper, the fuzzy controller (table evaluation).",
        Fuzzy,
        fuzzy,
        "fuzzy_f32",
        FUZZY_SENSED_F32_REF,
        FUZZY_SENSED_F32_STATE
    );

    /// The chosen controller's state.
    pub type State = <Law as Controller<f32>>::State;
}

pub use chosen::{Law, NAME, STATE_FINGERPRINT, State};

/// The control rate \[Hz\]: the scenario's T = 1 ms.
pub const RATE_HZ: u32 = 1_000;

/// The board clock the load is stated at: the AN386's 25 MHz system clock, taken as one
/// instruction per cycle.
pub const BOARD_HZ: u32 = SYSCLK_HZ;

/// Instructions the board executes in one period (1 ms at 25 MHz): the budget of the task.
pub const PERIOD_INSNS: u32 = BOARD_HZ / RATE_HZ;

/// The timer's period in its own ticks, as QEMU runs it. Under `-icount shift=0` QEMU's core
/// executes one instruction per nanosecond of virtual time (a 1 GHz core) while the timer keeps
/// the board's 25 MHz, so one timer tick is [`INSNS_PER_TICK`] = 40 instructions, and 625 ticks
/// give the core the 25,000 instructions of the board's millisecond. (On the FPGA board itself the
/// period is `PERIOD_INSNS` ticks; the firmware measures the period it gets, in instructions, and
/// prints it as `rtic_period_insns`.)
pub const PERIOD_TIMER_TICKS: u32 = PERIOD_INSNS / INSNS_PER_TICK as u32;

/// The overloaded build's burst: from this sample on ...
#[cfg(feature = "overload")]
const BURST_START: u32 = 5_000;
/// ... for this many samples, each control task burns 1.2 periods.
#[cfg(feature = "overload")]
const BURST_SAMPLES: u32 = 400;

/// The task's own accounting.
#[derive(Clone, Copy, Debug, Default)]
pub struct Stats {
    /// Releases whose task was still running when the next release came.
    pub deadline_misses: u32,
    /// The most instructions one task took (SysTick, 40-instruction resolution).
    pub insns_max: u64,
    /// Instructions of all tasks.
    pub insns_total: u64,
    /// Samples taken.
    pub samples: u32,
    /// Telemetry records queued.
    pub queued: u32,
    /// Telemetry records dropped because the queue was full.
    pub dropped: u32,
    /// SysTick at the first release and at the last.
    pub first_release: u32,
    /// See `first_release`.
    pub last_release: u32,
}

impl Stats {
    /// The mean interval between releases \[instructions\] (0 before the second release).
    pub fn period_insns(&self) -> u64 {
        let releases = u64::from(self.samples.saturating_sub(1)).max(1);
        elapsed(self.first_release, self.last_release) * INSNS_PER_TICK / releases
    }
}

/// What is left when the run is over: the checks and the figures.
#[derive(Clone, Copy, Debug)]
pub struct Summary {
    /// The samples against the host's.
    pub comparison: Comparison,
    /// The controller's and the velocity estimator's final states (their fingerprint is the
    /// printer's job: formatting).
    pub state: SensedState<State>,
    /// The task's accounting.
    pub stats: Stats,
}

/// The closed loop the control task runs, and its accounting.
pub struct Control {
    sim: ClosedLoop<'static, f32, Law>,
    io: &'static Io,
    estimator: EstimatorState<f32, 2>,
    timer: Timer,
    reference: core::slice::ChunksExact<'static, u8>,
    comparison: Comparison,
    stats: Stats,
}

/// What a tick left for the lower-priority tasks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tick {
    /// A sample was taken; `true` when a telemetry record was queued.
    Sampled(bool),
    /// The run was complete already.
    Done,
}

impl Control {
    /// The paper's initial condition, the timer started at [`RATE_HZ`].
    pub fn start(setup: &'static Setup, mut timer: Timer) -> Result<Self, Unreachable> {
        let sim = ClosedLoop::start(
            chosen::law(setup),
            &setup.arm,
            &setup.path,
            DT,
            Elbow::Positive,
        )?;
        timer.start_periodic(PERIOD_TIMER_TICKS);
        Ok(Self {
            sim,
            io: &setup.io,
            estimator: setup.io.estimator.at_rest(),
            timer,
            reference: chosen::REFERENCE.chunks_exact(RECORD * 4),
            comparison: Comparison::default(),
            stats: Stats::default(),
        })
    }

    /// The control task's body, once per timer release.
    #[inline(never)]
    pub fn tick(&mut self, telemetry: &mut Producer<'static, Record>) -> Tick {
        let t0 = SYST::get_current();
        self.timer.clear_interrupt();
        if self.stats.samples >= STEPS {
            return Tick::Done;
        }
        // Sensors, controller, τ, plant: on a board the arm is real, `step_with`'s sense and
        // actuate hooks read the encoders and write the PWM; here the sense hook rounds the
        // simulated angles to encoder counts and estimates q̇ from them as a board would, and
        // the loop is the host's, sample for sample.
        let (io, estimator) = (self.io, &mut self.estimator);
        let sample = self
            .sim
            .step_with(|arm| io.sense(estimator, arm), |tau| *tau);
        let record = shared::record(&sample, &self.sim.arm);
        self.comparison
            .record(sample.n, &record, self.reference.next().unwrap_or(&[]));
        let queued = sample.n % DECIMATION == 0 && {
            let [[ex, ey], _]: [[f32; 2]; 2] = sample.out.e_y.into();
            let r = Record {
                t: sample.t,
                e_y: [ex, ey],
                tau: sample.out.tau.into(),
                flags: telemetry::flags(sample.out.fault, sample.out.saturated),
            };
            // Never waits: a full queue drops the record and counts it.
            let ok = telemetry.enqueue(r).is_ok();
            self.stats.queued += u32::from(ok);
            self.stats.dropped += u32::from(!ok);
            ok
        };
        #[cfg(feature = "overload")]
        if (BURST_START..BURST_START + BURST_SAMPLES).contains(&sample.n) {
            cortex_m::asm::delay(PERIOD_INSNS * 6 / 10);
        }
        #[cfg(feature = "panic-canary")]
        {
            // A bounds-checked index the run never reaches (the index is out of range only in
            // the optimiser's view): the no-panic walk must find its panic path.
            let table = [1_u8, 2, 3];
            let i = core::hint::black_box(0_usize);
            #[allow(
                clippy::indexing_slicing,
                reason = "the canary: a deliberate bounds check"
            )]
            core::hint::black_box(table[i]);
        }
        // The next release came while this one ran: its deadline (the next release) is missed.
        if self.timer.is_pending() {
            self.stats.deadline_misses += 1;
        }
        let insns = elapsed(t0, SYST::get_current()) * INSNS_PER_TICK;
        let s = &mut self.stats;
        s.insns_max = s.insns_max.max(insns);
        s.insns_total += insns;
        if s.samples == 0 {
            s.first_release = t0;
        }
        s.last_release = t0;
        s.samples += 1;
        Tick::Sampled(queued)
    }

    /// The checks and figures, once the run is complete.
    pub fn summary(&self) -> Option<Summary> {
        (self.stats.samples >= STEPS).then_some(Summary {
            comparison: self.comparison,
            state: (self.sim.state, self.estimator),
            stats: self.stats,
        })
    }
}
