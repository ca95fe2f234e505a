//! Interrupted commands change nothing.
//!
//! A command that writes may be interrupted: SIGINT (Ctrl-C), SIGTERM (`kill`, or a batch
//! scheduler at a job's time limit — Slurm sends it first, then SIGKILL after a grace period),
//! SIGHUP (the terminal closed). [`catch`], which the `sac-sim` binary calls first, replaces the
//! default action of these signals — to end the process wherever it is, leaving its staging
//! directory behind — by setting a flag, which the work polls:
//!
//! * a run, every [`POLL_STEPS`](crate::log::POLL_STEPS) steps (through its
//!   [`RowSink`]: the CSV log of a plain run, [`Watch`] in a campaign's or the tuner's runs);
//! * a campaign, before each run; the tuner, before each evaluation; a merge, before each
//!   record;
//! * [`Staging::commit`](super::dir::Staging::commit), just before the swap.
//!
//! Work that sees the flag stops with an error; the staging directory is removed on the way
//! out (a [`Staging`](super::dir::Staging) dropped uncommitted removes itself), and the command
//! line prints one line ([`Signal::message`]) and exits with 128 + the signal's number — 130,
//! 143, 129 — as shells do. A signal that comes once the swap has begun no longer stops it: the
//! swap finishes and the command ends as it would have, its new output in place. At every
//! instant the output is the old one or the new one, whole.
//!
//! Later signals only set the flag again: a second Ctrl-C while the staging directory is
//! being removed does not end the process half-way through it. (SIGKILL cannot be caught: what
//! it leaves, the next command that writes the same directory removes.)

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::Error;
use crate::log::{Row, RowSink};

/// The number of the last signal caught, 0 for none.
static CAUGHT: AtomicUsize = AtomicUsize::new(0);

/// The signals caught, with their names.
#[cfg(unix)]
const SIGNALS: [(i32, &str); 3] = [
    (signal_hook::consts::SIGINT, "SIGINT"),
    (signal_hook::consts::SIGTERM, "SIGTERM"),
    (signal_hook::consts::SIGHUP, "SIGHUP"),
];

/// The signals caught, with their names.
#[cfg(not(unix))]
const SIGNALS: [(i32, &str); 2] = [
    (signal_hook::consts::SIGINT, "SIGINT"),
    (signal_hook::consts::SIGTERM, "SIGTERM"),
];

/// Catches SIGINT, SIGTERM and SIGHUP for the rest of the process: each only sets the flag
/// that [`caught`] reads. A signal the process was started with ignored stays ignored
/// (`nohup` ignores SIGHUP, a shell's background job SIGINT): the caller asked for the run to
/// outlive it. Call it once, before any work.
pub fn catch() -> Result<(), Error> {
    let ignored = ignored_at_start();
    for (number, name) in SIGNALS {
        if (1..=64).contains(&number) && ignored >> (number - 1) & 1 == 1 {
            continue;
        }
        let value = usize::try_from(number).unwrap_or(usize::MAX);
        signal_hook::flag::register_usize(number, &CAUGHT, value).map_err(|source| {
            Error::Signal {
                signal: name,
                source,
            }
        })?;
    }
    Ok(())
}

/// The signals ignored now, before [`catch`] (bit n − 1 for signal n): the `SigIgn` mask of
/// /proc/self/status on Linux; none elsewhere.
fn ignored_at_start() -> u64 {
    #[cfg(target_os = "linux")]
    {
        std::fs::read_to_string("/proc/self/status")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find_map(|l| l.strip_prefix("SigIgn:"))
                    .and_then(|mask| u64::from_str_radix(mask.trim(), 16).ok())
            })
            .unwrap_or(0)
    }
    #[cfg(not(target_os = "linux"))]
    {
        0
    }
}

/// A caught signal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Signal(i32);

impl Signal {
    /// Its name (`SIGINT`), or its number for one not caught here.
    pub fn name(self) -> String {
        SIGNALS.iter().find(|(n, _)| *n == self.0).map_or_else(
            || format!("signal {}", self.0),
            |(_, name)| name.to_string(),
        )
    }

    /// The exit code of a command it stopped: 128 + its number (130 SIGINT, 143 SIGTERM, 129
    /// SIGHUP).
    pub fn exit_code(self) -> i32 {
        128 + self.0
    }

    /// The one line a command it stopped prints.
    pub fn message(self) -> String {
        format!(
            "interrupted by {}: stopped and removed the unfinished output; nothing was changed",
            self.name()
        )
    }
}

/// The signal caught since [`catch`] (the last one if several), if any.
pub fn caught() -> Option<Signal> {
    match CAUGHT.load(Ordering::SeqCst) {
        0 => None,
        n => Some(Signal(i32::try_from(n).unwrap_or(i32::MAX))),
    }
}

/// [`Error::Interrupted`] once a signal is caught: the work stops (the command line prints
/// [`Signal::message`] instead of the error).
pub fn check() -> Result<(), Error> {
    match caught() {
        None => Ok(()),
        Some(_) => Err(Error::Interrupted),
    }
}

/// The sink of a run that keeps no rows but stops when a signal is caught.
#[derive(Clone, Copy, Debug, Default)]
pub struct Watch;

impl RowSink for Watch {
    fn push(&mut self, _: &Row) -> Result<(), Error> {
        Ok(())
    }

    fn poll(&mut self) -> Result<(), Error> {
        check()
    }

    /// It keeps no rows, so the run builds none for it.
    fn wants_rows(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn exit_codes_are_128_plus_the_signal_and_nothing_is_caught_unasked() {
        let codes: Vec<(String, i32)> = SIGNALS
            .iter()
            .map(|&(n, _)| (Signal(n).name(), Signal(n).exit_code()))
            .collect();
        assert_eq!(
            codes,
            [
                ("SIGINT".to_string(), 130),
                ("SIGTERM".to_string(), 143),
                ("SIGHUP".to_string(), 129)
            ]
        );
        assert!(Signal(2).message().contains("nothing was changed"));
        // The test harness ignores none of them.
        let ignored = ignored_at_start();
        assert!(SIGNALS.iter().all(|&(n, _)| ignored >> (n - 1) & 1 == 0));
        // The test process never called `catch`: no run of it is ever stopped.
        assert_eq!(caught(), None);
        assert!(Watch.poll().is_ok());
    }
}
