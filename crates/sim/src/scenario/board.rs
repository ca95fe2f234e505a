//! `[sensor]`, `[actuator]` and `[sim] jitter_s`: the controller's board, validated into a
//! [`BoardSpec`] (docs/sensors.md).
//!
//! | key | allowed |
//! |---|---|
//! | `[sensor] counts_per_rev` | one whole number per joint, 1 … 4 294 967 295 (per metre for a prismatic joint) |
//! | `[sensor] velocity` | `"exact"` (default) or `"estimated"` |
//! | `[sensor] velocity_cutoff_hz` | with `"estimated"` only; one per joint, in (0, 1 / (2 dt)) Hz; absent: the unfiltered backward difference |
//! | `[sensor] delay_steps` | 0 … 100 000 samples, and at most the run's steps |
//! | `[sensor] bias` | one per joint, within ±1e3 rad (m) |
//! | `[actuator] slew_rate` | one per joint, (0, 1e15] N·m/s |
//! | `[actuator] resolution` | one per joint, (0, 1e9] N·m |
//! | `[actuator] bandwidth_hz` | one per joint, in (0, 1 / (2 dt)) Hz |
//! | `[sim] jitter_s` | [0, dt / 2) s |
//! | `[sim] jitter_seed` | any 64-bit unsigned integer (default 0) |

use sac_io::Axis;
use serde::Deserialize;

use super::sim::Timing;
use super::{Bounds, ScenarioError, Source, per_joint};
use crate::conditions::{BoardSpec, VelocitySource};
use crate::limits::{
    MAX_BIAS, MAX_FREQUENCY_HZ, MAX_SENSOR_DELAY_STEPS, MAX_SLEW_RATE, MAX_TORQUE_NM,
};
use crate::log::MAX_JOINTS;
use crate::source::Upto;

/// `[sensor]`: what the controller measures. Every key optional.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorSection {
    /// Encoder counts per revolution (per metre for a prismatic joint), one per joint; absent:
    /// exact positions.
    pub counts_per_rev: Option<Upto<MAX_JOINTS>>,
    /// `"exact"` (default) or `"estimated"` from the measured angles.
    pub velocity: Option<VelocitySource>,
    /// The estimator's low-pass cut-off \[Hz\], one per joint.
    pub velocity_cutoff_hz: Option<Upto<MAX_JOINTS>>,
    /// The controller sees the measurement of this many samples ago (default 0).
    pub delay_steps: Option<u32>,
    /// A constant offset on each measured angle \[rad or m\], one per joint.
    pub bias: Option<Upto<MAX_JOINTS>>,
}

/// `[actuator]`: the motor drives between the controller's torque and the joints, one value per
/// joint each; an absent key skips its stage.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSection {
    /// The most the torque changes per second \[N·m/s\].
    pub slew_rate: Option<Upto<MAX_JOINTS>>,
    /// The drive's torque step \[N·m\].
    pub resolution: Option<Upto<MAX_JOINTS>>,
    /// The current loop's bandwidth \[Hz\]: a first-order lag.
    pub bandwidth_hz: Option<Upto<MAX_JOINTS>>,
}

/// The largest encoder count per revolution.
pub const MAX_COUNTS: f64 = u32::MAX as f64;

/// A cut-off of `[section] key` below the Nyquist frequency of `dt`, one per joint.
fn cutoffs<const N: usize>(
    src: &Source,
    section: &str,
    key: &str,
    values: Option<Upto<MAX_JOINTS>>,
    dt: f64,
) -> Result<Option<[f64; N]>, ScenarioError> {
    let nyquist = 0.5 / dt;
    let f = per_joint::<N>(
        src,
        section,
        key,
        values,
        Bounds::positive(MAX_FREQUENCY_HZ, "Hz"),
    )?;
    if let Some((i, v)) = f
        .iter()
        .flatten()
        .enumerate()
        .find(|(_, v)| !(**v < nyquist))
    {
        return Err(src.error(
            section,
            key,
            format!(
                "joint {}'s {v} Hz is not below the Nyquist frequency 1 / (2 dt) = {nyquist} Hz of the control period ({})",
                i + 1,
                src.key_line("sim", "dt")
            ),
        ));
    }
    Ok(f)
}

/// The board of a scenario for an arm of N joints whose encoders measure `axes`: `[sensor]`,
/// `[actuator]` and the jitter of `timing`. Absent sections give the ideal board.
pub fn validate<const N: usize>(
    src: &Source,
    sensor: Option<&SensorSection>,
    actuator: Option<&ActuatorSection>,
    timing: &Timing,
    axes: [Axis; N],
) -> Result<BoardSpec<N>, ScenarioError> {
    let mut board = BoardSpec {
        axes,
        jitter_s: timing.jitter_s,
        jitter_seed: timing.jitter_seed,
        ..BoardSpec::ideal()
    };
    let dt = timing.dt;
    if let Some(s) = sensor {
        let sec = "sensor";
        let counts = per_joint::<N>(
            src,
            sec,
            "counts_per_rev",
            s.counts_per_rev,
            Bounds::closed(1.0, MAX_COUNTS, "counts"),
        )?;
        if let Some(c) = counts {
            if let Some((i, v)) = c.iter().enumerate().find(|(_, v)| v.fract() != 0.0) {
                return Err(src.error(
                    sec,
                    "counts_per_rev",
                    format!("joint {}'s {v} is not a whole number of counts", i + 1),
                ));
            }
            board.counts_per_rev = Some(c.map(|v| v as u32));
        }
        board.velocity = s.velocity.unwrap_or_default();
        board.velocity_cutoff_hz =
            cutoffs::<N>(src, sec, "velocity_cutoff_hz", s.velocity_cutoff_hz, dt)?;
        if board.velocity_cutoff_hz.is_some() && board.velocity == VelocitySource::Exact {
            return Err(src.error(
                sec,
                "velocity_cutoff_hz",
                "filters the estimated velocity, but the velocity is measured exactly: set `velocity = \"estimated\"` in [sensor], or remove this key",
            ));
        }
        let delay = s.delay_steps.unwrap_or(0);
        if delay > MAX_SENSOR_DELAY_STEPS || delay > timing.steps {
            return Err(src.error(
                sec,
                "delay_steps",
                format!(
                    "must be a whole number from 0 to {} samples, the smaller of {MAX_SENSOR_DELAY_STEPS} and the run's steps (got {delay})",
                    MAX_SENSOR_DELAY_STEPS.min(timing.steps)
                ),
            ));
        }
        board.delay_steps = delay;
        board.bias = per_joint::<N>(
            src,
            sec,
            "bias",
            s.bias,
            Bounds::closed(-MAX_BIAS, MAX_BIAS, "rad"),
        )?;
    }
    if let Some(a) = actuator {
        let sec = "actuator";
        board.slew_rate = per_joint::<N>(
            src,
            sec,
            "slew_rate",
            a.slew_rate,
            Bounds::positive(MAX_SLEW_RATE, "N·m/s"),
        )?;
        board.resolution = per_joint::<N>(
            src,
            sec,
            "resolution",
            a.resolution,
            Bounds::positive(MAX_TORQUE_NM, "N·m"),
        )?;
        board.bandwidth_hz = cutoffs::<N>(src, sec, "bandwidth_hz", a.bandwidth_hz, dt)?;
    }
    Ok(board)
}
