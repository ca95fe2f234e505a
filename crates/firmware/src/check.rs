//! Checks against the host: every step's record bit for bit, the final state's fingerprint, and
//! the verdict that makes QEMU's exit code.

use cortex_m_semihosting::{debug, hprintln};

use crate::shared::{self, RECORD};

/// The running verdict: every failed check is printed at once and makes the exit code 1.
#[derive(Debug, Default)]
pub struct Verdict {
    /// Checks failed so far.
    pub failures: u32,
}

impl Verdict {
    /// Prints `FAIL <what>` and counts the failure.
    pub fn fail(&mut self, what: core::fmt::Arguments) {
        hprintln!("FAIL {}", what);
        self.failures += 1;
    }

    /// Prints the verdict line `<key> <name> <yes|no>` (`words`: what to print for either) that
    /// `cargo xtask fw` reads, and fails with `why` when `ok` is false.
    pub fn check(
        &mut self,
        ok: bool,
        key: &str,
        name: &str,
        words: [&str; 2],
        why: core::fmt::Arguments,
    ) {
        let [yes, no] = words;
        hprintln!("{} {} {}", key, name, if ok { yes } else { no });
        if !ok {
            self.fail(why);
        }
    }

    /// Prints `result pass` (no failure) or `result FAIL: …` and ends QEMU with exit code 0 or 1.
    pub fn exit(&self) -> ! {
        if self.failures == 0 {
            hprintln!("result pass");
            debug::exit(debug::EXIT_SUCCESS);
        } else {
            hprintln!("result FAIL: {} check(s) failed", self.failures);
            debug::exit(debug::EXIT_FAILURE);
        }
        // Only without a debugger to exit to.
        loop {
            cortex_m::asm::wfi();
        }
    }
}

/// The `f32` values of one host record.
pub fn host_record(bytes: &[u8]) -> impl Iterator<Item = f32> + '_ {
    bytes.chunks_exact(4).map(|b| match *b {
        [a, b, c, d] => f32::from_le_bytes([a, b, c, d]),
        _ => f32::NAN,
    })
}

/// One host record as an array.
pub fn host_array(bytes: &[u8]) -> [f32; RECORD] {
    let mut v = [f32::NAN; RECORD];
    for (d, h) in v.iter_mut().zip(host_record(bytes)) {
        *d = h;
    }
    v
}

/// Chip values against the host's, bit for bit, record by record.
#[derive(Clone, Copy, Debug, Default)]
pub struct Comparison {
    /// Values that differ.
    pub mismatches: u32,
    /// The largest difference (NaN when a NaN differed).
    pub max_diff: f32,
    /// The first step with a difference.
    pub first_mismatch: Option<u32>,
}

impl Comparison {
    /// Compares step `n`'s `chip` record with the `host` bytes.
    pub fn record(&mut self, n: u32, chip: &[f32], host: &[u8]) {
        let mut values = host_record(host);
        for v in chip {
            let h = values.next().unwrap_or(f32::NAN);
            let d = (v - h).abs();
            // NaN never compares greater: count it (and any bit difference) as a mismatch.
            if v.to_bits() != h.to_bits() {
                self.mismatches += 1;
                self.first_mismatch.get_or_insert(n);
                self.max_diff = if d > self.max_diff || d.is_nan() {
                    d
                } else {
                    self.max_diff
                };
            }
        }
    }

    /// Prints the largest difference and the final state's verdict, and fails on any mismatch.
    pub fn report<S: core::fmt::Debug>(
        &self,
        name: &str,
        state: &S,
        host_fingerprint: u64,
        verdict: &mut Verdict,
    ) {
        hprintln!("max_abs_diff_vs_host {} {}", name, self.max_diff);
        if self.mismatches > 0 {
            verdict.fail(format_args!(
                "{name}: {} values differ from the host, the first at step {}",
                self.mismatches,
                self.first_mismatch.unwrap_or(0)
            ));
        }
        let fingerprint = shared::fingerprint(state);
        verdict.check(
            fingerprint == host_fingerprint,
            "state_fingerprint_vs_host",
            name,
            ["ok", "differs"],
            format_args!(
                "{name}: final state fingerprint {fingerprint:#018x}, host {host_fingerprint:#018x}"
            ),
        );
    }
}
