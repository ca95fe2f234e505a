//! Telemetry: what the control task hands to the printer through a `heapless::spsc::Queue`, and
//! the printer, which formats each record into a `heapless::String` and writes it to the host
//! (semihosting stdout) without a critical section, so the control task can preempt it at any
//! point.
// The crate denies `unsafe_code` and allows it for RTIC's `#[app]` module only; this module
// holds none and forbids it.
#![forbid(unsafe_code)]

use core::fmt::Write as _;

use cortex_m_semihosting::hio::HostStream;
use heapless::String;
use sac_adapt::Fault;

/// Capacity of the queue's storage: it holds one record less (heapless's SPSC design).
pub const QUEUE: usize = 16;
/// One record every `DECIMATION` samples (every 10 ms at 1 kHz).
pub const DECIMATION: u32 = 10;

/// `flags` bit: the controller ignored the step, its input was not finite.
pub const FLAG_NON_FINITE_INPUT: u8 = 1 << 0;
/// `flags` bit: the controller ignored the step, its result was not finite.
pub const FLAG_NON_FINITE_RESULT: u8 = 1 << 1;
/// `flags` bit: a torque limit clipped τ.
pub const FLAG_SATURATED: u8 = 1 << 2;

/// One telemetry record: the time, the position part of the tracking error e_y = y_m − y
/// (eq. 17), the torque τ and the fault flags.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record {
    /// t = nT \[s\].
    pub t: f32,
    /// e_y's position components (x, y) \[m\].
    pub e_y: [f32; 2],
    /// τ \[N·m\].
    pub tau: [f32; 2],
    /// `FLAG_*` bits.
    pub flags: u8,
}

/// The fault flags of a step.
pub fn flags(fault: Option<Fault>, saturated: bool) -> u8 {
    let fault = match fault {
        None => 0,
        Some(Fault::NonFiniteInput) => FLAG_NON_FINITE_INPUT,
        Some(Fault::NonFiniteResult) => FLAG_NON_FINITE_RESULT,
        // `Fault` is non-exhaustive: a reason added later is still an ignored step, flagged as
        // one of the step's own arithmetic.
        Some(_) => FLAG_NON_FINITE_RESULT,
    };
    fault | if saturated { FLAG_SATURATED } else { 0 }
}

/// Writes records to the host, one line each: `telemetry <t> <e_x> <e_y> <tau1> <tau2> <flags>`.
pub struct Printer {
    out: HostStream,
    /// Records printed.
    pub printed: u32,
    /// Records that did not fit the line buffer or could not be written.
    pub failed: u32,
}

impl Printer {
    /// A printer on the host's stdout.
    pub fn new(out: HostStream) -> Self {
        Self {
            out,
            printed: 0,
            failed: 0,
        }
    }

    /// Prints one record.
    pub fn print(&mut self, r: &Record) {
        let mut line: String<96> = String::new();
        let formatted = writeln!(
            line,
            "telemetry {:.3} {:e} {:e} {:e} {:e} {}",
            r.t, r.e_y[0], r.e_y[1], r.tau[0], r.tau[1], r.flags
        );
        match formatted.map(|()| self.out.write_all(line.as_bytes())) {
            Ok(Ok(())) => self.printed += 1,
            _ => self.failed += 1,
        }
    }
}
