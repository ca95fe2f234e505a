//! Elementary functions on the chip: our `sac_scalar::sincos_f32`, libm (what nalgebra's
//! `libm-force` uses) and micromath, for each function the step or the fuzzy table could use.
//! Run by `cargo xtask fw`; docs/firmware.md, "Elementary functions on the chip", has the table.
//!
//! For each function and implementation it prints, one fact a line:
//!
//! ```text
//! math_insns sin/micromath N       instructions per call (SysTick under -icount shift=0), the
//!                                  call through a function pointer included
//! math_max_err sin/micromath E     worst error over a dense grid against libm's f64 on the chip:
//!                                  absolute for sin, cos, atan2; relative for sqrt, exp
//! ```
//!
//! The grid is `GRID` evenly spaced points of each function's range (±2π for sin and cos, the
//! unit circle for atan2, by the angle, 0–100 for sqrt, ±10 for exp); the count uses every 8th
//! of them. The arguments are made before the timed call.
#![no_std]
#![no_main]

use core::f64::consts::PI;
use core::hint::black_box;

use cortex_m::peripheral::Peripherals;
use cortex_m_rt::entry;
use cortex_m_semihosting::hprintln;
use micromath::F32Ext;
use panic_semihosting as _;
use sac_firmware::check::Verdict;
use sac_firmware::timing::{self, Ticks, empty_window, timed};

/// Points of each grid.
const GRID: u32 = 20_001;
/// Every how many grid points one is timed.
const TIME_EVERY: u32 = 8;

/// One implementation of one function.
struct Candidate {
    /// `function/implementation`.
    name: &'static str,
    /// The call, on the point's arguments (the second is unused but by atan2).
    f: fn([f32; 2]) -> f32,
}

/// A function: its grid, its arguments at a grid point, its exact value (f64) and how its error
/// is measured.
struct Function {
    lo: f64,
    hi: f64,
    /// The arguments at grid value `x`, made before the timed call.
    args: fn(f32) -> [f32; 2],
    exact: fn([f64; 2]) -> f64,
    relative: bool,
    candidates: &'static [Candidate],
}

/// A function of one argument: `x` itself.
fn one(x: f32) -> [f32; 2] {
    [x, 0.0]
}

/// atan2's arguments (y, x) = (sin θ, cos θ): the unit circle, by the angle.
fn circle(theta: f32) -> [f32; 2] {
    let (s, c) = sac_scalar::sincos_f32(theta);
    [s, c]
}

const FUNCTIONS: [Function; 5] = [
    Function {
        lo: -2.0 * PI,
        hi: 2.0 * PI,
        args: one,
        exact: |[x, _]| libm::sin(x),
        relative: false,
        candidates: &[
            Candidate {
                name: "sin/sincos_f32",
                f: |[x, _]| sac_scalar::sincos_f32(x).0,
            },
            Candidate {
                name: "sin/libm",
                f: |[x, _]| libm::sinf(x),
            },
            Candidate {
                name: "sin/micromath",
                f: |[x, _]| F32Ext::sin(x),
            },
        ],
    },
    Function {
        lo: -2.0 * PI,
        hi: 2.0 * PI,
        args: one,
        exact: |[x, _]| libm::cos(x),
        relative: false,
        candidates: &[
            Candidate {
                name: "cos/sincos_f32",
                f: |[x, _]| sac_scalar::sincos_f32(x).1,
            },
            Candidate {
                name: "cos/libm",
                f: |[x, _]| libm::cosf(x),
            },
            Candidate {
                name: "cos/micromath",
                f: |[x, _]| F32Ext::cos(x),
            },
        ],
    },
    Function {
        lo: -PI * 0.999,
        hi: PI * 0.999,
        args: circle,
        exact: |[y, x]| libm::atan2(y, x),
        relative: false,
        candidates: &[
            Candidate {
                name: "atan2/libm",
                f: |[y, x]| libm::atan2f(y, x),
            },
            Candidate {
                name: "atan2/micromath",
                f: |[y, x]| F32Ext::atan2(y, x),
            },
        ],
    },
    Function {
        lo: 0.0,
        hi: 100.0,
        args: one,
        exact: |[x, _]| libm::sqrt(x),
        relative: true,
        candidates: &[
            Candidate {
                name: "sqrt/libm",
                f: |[x, _]| libm::sqrtf(x),
            },
            Candidate {
                name: "sqrt/micromath",
                f: |[x, _]| F32Ext::sqrt(x),
            },
        ],
    },
    Function {
        lo: -10.0,
        hi: 10.0,
        args: one,
        exact: |[x, _]| libm::exp(x),
        relative: true,
        candidates: &[
            Candidate {
                name: "exp/libm",
                f: |[x, _]| libm::expf(x),
            },
            Candidate {
                name: "exp/micromath",
                f: |[x, _]| F32Ext::exp(x),
            },
        ],
    },
];

/// The arguments at grid point `i` of `[lo, hi]` (in f32: what every implementation gets).
fn point(f: &Function, i: u32) -> [f32; 2] {
    (f.args)((f.lo + (f.hi - f.lo) * f64::from(i) / f64::from(GRID - 1)) as f32)
}

/// Worst error of `c` over the grid, and its instructions per call.
fn measure(f: &Function, c: &Candidate) -> (f64, u64) {
    let mut worst = 0.0_f64;
    let mut ticks = Ticks::default();
    let mut timed_calls = 0_u64;
    let call = black_box(c.f);
    for i in 0..GRID {
        let args = point(f, i);
        let exact = (f.exact)(args.map(f64::from));
        let got = f64::from(call(args));
        let err = libm::fabs(got - exact);
        let err = if f.relative && exact != 0.0 {
            err / libm::fabs(exact)
        } else {
            err
        };
        // NaN is the worst error.
        if err > worst || err.is_nan() {
            worst = err;
        }
        if i % TIME_EVERY == 0 {
            let window = empty_window(args);
            let (_, gross) = timed(args, call);
            ticks = ticks + Ticks { gross, window };
            timed_calls += 1;
        }
    }
    (worst, ticks.per_call(timed_calls))
}

#[entry]
fn main() -> ! {
    let mut verdict = Verdict::default();
    let Some(mut p) = Peripherals::take() else {
        verdict.fail(format_args!("the core peripherals are already taken"));
        verdict.exit()
    };
    timing::start(&mut p.SYST);
    for f in &FUNCTIONS {
        for c in f.candidates {
            let (err, insns) = measure(f, c);
            hprintln!("math_insns {} {}", c.name, insns);
            hprintln!("math_max_err {} {:e}", c.name, err);
        }
    }
    verdict.exit()
}
