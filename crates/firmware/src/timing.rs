//! SysTick as an instruction counter: under `-icount shift=0` QEMU runs one instruction per
//! nanosecond of virtual time, and SysTick, clocked by the 25 MHz core clock of mps2-an386, ticks
//! once every 40 instructions.

use core::hint::black_box;

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;

/// Starts SysTick as a free-running 24-bit down-counter on the core clock.
pub fn start(syst: &mut SYST) {
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.clear_current();
    syst.enable_counter();
}

/// Under `-icount shift=0` one instruction takes 1 ns of virtual time; SysTick runs on the 25 MHz
/// core clock of mps2-an386, so one tick is 40 instructions.
pub const INSNS_PER_TICK: u64 = 40;

/// SysTick is a 24-bit down-counter.
pub fn elapsed(t0: u32, t1: u32) -> u64 {
    u64::from(t0.wrapping_sub(t1) & 0x00FF_FFFF)
}

/// Runs `f(args)` between two SysTick reads and returns its value and the ticks taken.
///
/// `args` passes through `black_box` after the first read and the output's address before the
/// second, so the compiler can move none of `f`'s work out of the window. `f` should call an
/// `#[inline(never)]` function, as a firmware calls its control step from an interrupt handler:
/// the count then includes the call, the argument set-up and the return of the output.
#[inline(always)]
pub fn timed<A, O>(args: A, f: impl FnOnce(A) -> O) -> (O, u64) {
    let t0 = SYST::get_current();
    let out = f(black_box(args));
    black_box(&out);
    let t1 = SYST::get_current();
    (out, elapsed(t0, t1))
}

/// The same window as [`timed`] with the same kind of `args` and nothing in it: its own cost,
/// subtracted from the timed calls (summed over a run, the 40-instruction quantisation of each
/// window averages out).
#[inline(always)]
pub fn empty_window<A>(args: A) -> u64 {
    let t0 = SYST::get_current();
    black_box(black_box(args));
    black_box(&());
    let t1 = SYST::get_current();
    elapsed(t0, t1)
}

/// Ticks of timed calls: the windows with the call, and the same windows empty.
#[derive(Clone, Copy, Default)]
pub struct Ticks {
    /// Ticks of the windows with the call.
    pub gross: u64,
    /// Ticks of the same windows, empty.
    pub window: u64,
}

impl core::ops::Add for Ticks {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            gross: self.gross + o.gross,
            window: self.window + o.window,
        }
    }
}

impl core::iter::Sum for Ticks {
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::default(), |a, b| a + b)
    }
}

impl Ticks {
    /// Net instructions per call over `calls` calls: `(gross − window) · 40 / calls`, rounded.
    pub fn per_call(self, calls: u64) -> u64 {
        (self.gross.saturating_sub(self.window) * INSNS_PER_TICK + calls / 2) / calls.max(1)
    }
}
