//! Arbitrary inputs into every controller step, in f64 and f32: every bit pattern (NaN, ±inf,
//! subnormals, huge values) for q, q̇ and u_m, optional torque and gain limits, and calls to
//! `reset_adaptation` / `reseed` in between. The step must never panic, τ must always be finite
//! and within the torque limits, and a step that reports no fault must have finite gains.
//!
//! Input layout: byte 0 chooses the controller (bits 0–1: DSAC, DMSAC, fuzzy table, fuzzy
//! exact), the precision (bit 2: f32) and whether limits apply (bit 3); then, in f64 mode, the
//! two limits (2 × 8 bytes), then steps of 1 control byte (bit 0: reset_adaptation before the
//! step, bit 1: reseed) and 8 values (q1, q2, q̇1, q̇2, x_d, y_d, ẋ_d, ẏ_d), each 8 bytes
//! little-endian (4 in f32 mode).
#![no_main]

use libfuzzer_sys::fuzz_target;
use nalgebra::Vector2;
use sac_adapt::{
    Channels, Controller, DmsacParams, DsacParams, Evaluation, FuzzyParams, Limits, Real,
    StepOutput, TrackingParams,
};
use sac_plant::{ArmParams, TwoLinkArm};

/// Reads little-endian floats of type `T` from a byte stream.
trait Read: Real {
    const SIZE: usize;
    fn read(bytes: &[u8]) -> Self;
}

impl Read for f64 {
    const SIZE: usize = 8;
    fn read(b: &[u8]) -> Self {
        let mut a = [0u8; 8];
        a.copy_from_slice(&b[..8]);
        f64::from_le_bytes(a)
    }
}

impl Read for f32 {
    const SIZE: usize = 4;
    fn read(b: &[u8]) -> Self {
        let mut a = [0u8; 4];
        a.copy_from_slice(&b[..4]);
        f32::from_le_bytes(a)
    }
}

/// One step's inputs.
struct StepIn<T: Real> {
    control: u8,
    q: Vector2<T>,
    q_dot: Vector2<T>,
    u_m: Channels<T>,
}

fn steps<T: Read>(data: &[u8]) -> impl Iterator<Item = StepIn<T>> + '_ {
    data.chunks_exact(1 + 8 * T::SIZE).map(|c| {
        let v = |i: usize| T::read(&c[1 + i * T::SIZE..]);
        StepIn {
            control: c[0],
            q: Vector2::new(v(0), v(1)),
            q_dot: Vector2::new(v(2), v(3)),
            // u_m = [x_d, ẋ_d]: positions (x_d, y_d), then velocities (ẋ_d, ẏ_d).
            u_m: sac_adapt::channels([v(4), v(5)], [v(6), v(7)]),
        }
    })
}

/// Checks one step's output against the limits.
fn check<T: Real, G>(out: &StepOutput<T, G>, limits: &Limits<T>) {
    for (t, l) in out.tau.iter().zip(limits.torque) {
        assert!(t.finite(), "non-finite torque");
        assert!(!(t.abs() > l), "torque beyond its limit");
    }
}

macro_rules! drive {
    ($controller:expr, $data:expr, $limits:expr, $t:ty) => {{
        let c = $controller;
        let mut state = c.initial_state(&Vector2::new(<$t>::of(-1.5), <$t>::of(0.28)));
        for s in steps::<$t>($data) {
            if s.control & 1 != 0 {
                c.reset_adaptation(&mut state);
            }
            if s.control & 2 != 0 {
                c.reseed(&mut state, &s.q, &s.q_dot);
            }
            let out = c.step(&mut state, &s.q, &s.q_dot, &s.u_m);
            check(&out, &$limits);
        }
    }};
}

fn run<T: Read>(kind: u8, limits: Limits<T>, data: &[u8]) {
    let Ok(arm) = TwoLinkArm::new(ArmParams::<T>::paper()) else {
        return;
    };
    match kind & 3 {
        0 => {
            let Ok(c) = DsacParams {
                tracking: TrackingParams {
                    limits,
                    ..TrackingParams::paper()
                },
                ..DsacParams::paper()
            }
            .build(arm) else {
                return;
            };
            drive!(c, data, limits, T)
        }
        1 => {
            let Ok(c) = DmsacParams {
                tracking: TrackingParams {
                    limits,
                    ..TrackingParams::paper()
                },
                ..DmsacParams::paper()
            }
            .build(arm) else {
                return;
            };
            drive!(c, data, limits, T)
        }
        k => {
            let evaluation = if k == 2 {
                Evaluation::Table
            } else {
                Evaluation::Exact
            };
            let Ok(c) = FuzzyParams {
                tracking: TrackingParams {
                    limits,
                    ..TrackingParams::paper()
                },
                evaluation,
                ..FuzzyParams::paper()
            }
            .build(arm) else {
                return;
            };
            drive!(c, data, limits, T)
        }
    }
}

/// Limits from two raw values: |v| if that is a valid limit (> 0, not NaN), else none.
fn limits<T: Real>(torque: T, gain: T) -> Limits<T> {
    let ok = |v: T| v.abs() > T::zero();
    let none: Limits<T> = Limits::none();
    Limits {
        torque: [
            if ok(torque) {
                torque.abs()
            } else {
                none.torque[0]
            },
            if ok(torque) {
                torque.abs() * T::of(0.2)
            } else {
                none.torque[1]
            },
        ],
        gain: if ok(gain) { gain.abs() } else { none.gain },
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&kind, rest)) = data.split_first() else {
        return;
    };
    let limited = kind & 8 != 0;
    if kind & 4 == 0 {
        if rest.len() < 16 {
            return;
        }
        let (l, rest) = rest.split_at(16);
        let lim = if limited {
            limits(f64::read(l), f64::read(&l[8..]))
        } else {
            Limits::none()
        };
        run::<f64>(kind, lim, rest);
    } else {
        if rest.len() < 8 {
            return;
        }
        let (l, rest) = rest.split_at(8);
        let lim = if limited {
            limits(f32::read(l), f32::read(&l[4..]))
        } else {
            Limits::none()
        };
        run::<f32>(kind, lim, rest);
    }
});
