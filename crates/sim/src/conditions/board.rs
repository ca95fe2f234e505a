//! The controller board of a run: its encoders, its velocity estimate, its sensor delay and bias,
//! its motor drives and the jitter of its control period (`[sensor]`, `[actuator]`, `[sim]
//! jitter_s`; docs/sensors.md). Plain data, validated by [`crate::scenario::board`], applied step
//! by step by [`crate::inject`] with the no_std models of `sac-io`, the same code a firmware runs.

use sac_io::{ActuatorModel, Axis, Encoder, ParamError, VelocityEstimator};

/// Where the controller's joint velocity comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VelocitySource {
    /// The true velocity (with `[faults]` noise): a tachometer, or today's ideal sensor.
    #[default]
    Exact,
    /// Estimated from the measured angles ([`VelocityEstimator`]).
    Estimated,
}

/// The board of a run of N joints. [`BoardSpec::ideal`] is the board of every run without these
/// sections: exact, immediate signals and a period of exactly dt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoardSpec<const N: usize> {
    /// Encoder counts per revolution (per metre for a prismatic joint), per joint; `None`: exact
    /// positions.
    pub counts_per_rev: Option<[u32; N]>,
    /// What each joint's encoder measures (an angle, or a displacement).
    pub axes: [Axis; N],
    /// Where the joint velocity comes from.
    pub velocity: VelocitySource,
    /// The estimator's low-pass cut-off per joint \[Hz\]; `None`: the unfiltered backward
    /// difference.
    pub velocity_cutoff_hz: Option<[f64; N]>,
    /// The controller sees the measurement of this many samples ago.
    pub delay_steps: u32,
    /// A constant offset added to each measured angle \[rad or m\].
    pub bias: Option<[f64; N]>,
    /// The drive's slew-rate limit per joint \[N·m/s\].
    pub slew_rate: Option<[f64; N]>,
    /// The drive's torque resolution per joint \[N·m\].
    pub resolution: Option<[f64; N]>,
    /// The drive's bandwidth per joint \[Hz\] (a first-order lag).
    pub bandwidth_hz: Option<[f64; N]>,
    /// Half-width of the uniform jitter of the control period \[s\] (0: none).
    pub jitter_s: f64,
    /// The seed of the jitter's own random stream.
    pub jitter_seed: u64,
}

impl<const N: usize> BoardSpec<N> {
    /// The ideal board: exact positions and velocities, no delay, no drive, no jitter.
    pub fn ideal() -> Self {
        Self {
            counts_per_rev: None,
            axes: [Axis::Revolute; N],
            velocity: VelocitySource::Exact,
            velocity_cutoff_hz: None,
            delay_steps: 0,
            bias: None,
            slew_rate: None,
            resolution: None,
            bandwidth_hz: None,
            jitter_s: 0.0,
            jitter_seed: 0,
        }
    }

    /// `true` when the sensor changes the true state: an encoder, an estimated velocity, a
    /// delay or a bias.
    pub fn has_sensor_stage(&self) -> bool {
        self.counts_per_rev.is_some()
            || self.velocity == VelocitySource::Estimated
            || self.delay_steps > 0
            || self.bias.is_some()
    }

    /// `true` when a drive stage stands between the controller's torque and the joint.
    pub fn has_actuator_stage(&self) -> bool {
        self.slew_rate.is_some() || self.resolution.is_some() || self.bandwidth_hz.is_some()
    }

    /// `true` when the board is the ideal one (a run needs none of its stages).
    pub fn is_ideal(&self) -> bool {
        !self.has_sensor_stage() && !self.has_actuator_stage() && self.jitter_s == 0.0
    }

    /// The encoders, if any.
    pub fn encoder(&self) -> Result<Option<Encoder<f64, N>>, ParamError> {
        self.counts_per_rev
            .map(|c| Encoder::new(c, self.axes))
            .transpose()
    }

    /// The velocity estimator sampled every `dt`, when the velocity is estimated.
    pub fn estimator(&self, dt: f64) -> Result<Option<VelocityEstimator<f64, N>>, ParamError> {
        if self.velocity == VelocitySource::Exact {
            return Ok(None);
        }
        match self.velocity_cutoff_hz {
            Some(f) => VelocityEstimator::new(f, dt),
            None => VelocityEstimator::unfiltered(dt),
        }
        .map(Some)
    }

    /// The motor drives sampled every `dt`.
    pub fn actuator(&self, dt: f64) -> Result<ActuatorModel<f64, N>, ParamError> {
        ActuatorModel::new(self.slew_rate, self.resolution, self.bandwidth_hz, dt)
    }
}
