//! `[sim]` (timing) and `[output]` (how much the logs keep).

use serde::Deserialize;

use super::{Bounds, ScenarioError, Source};
use crate::limits::{DT, MAX_DURATION_S, MAX_STEPS};

/// `[sim]`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimSection {
    /// Controller sample time and plant RK4 step \[s\].
    pub dt: f64,
    /// Simulated time \[s\].
    pub duration: f64,
    /// Optional: RK4 steps of the plant per controller sample, each `dt / plant_substeps` with
    /// the torque held (default 1): stiff friction and stops stay accurate at the controller's
    /// period.
    pub plant_substeps: Option<u32>,
    /// Optional: the half-width j of the jitter of the control period \[s\], in [0, dt/2): each
    /// period lasts dt + U(−j, j), integrated by the plant; the controller, the path, the logs'
    /// `t` and `[faults]` times keep the nominal clock n·dt (default 0).
    pub jitter_s: Option<f64>,
    /// Optional: the seed of the jitter's own random stream (default 0).
    pub jitter_seed: Option<u64>,
}

/// The most plant sub-steps per sample.
pub const MAX_SUBSTEPS: u32 = 1_000;

/// `[output]`: optional.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Optional: the CSV logs keep the steps n with n mod `every` = 0 (default 1, every step).
    /// Metrics and figures still see every step.
    pub every: Option<u32>,
}

/// The validated timing of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Sample time \[s\].
    pub dt: f64,
    /// round(duration / dt) + 1.
    pub steps: u32,
    /// The CSV decimation.
    pub every: u32,
    /// Plant RK4 steps per sample.
    pub substeps: u32,
    /// The jitter's half-width \[s\] (0: none).
    pub jitter_s: f64,
    /// The jitter's seed.
    pub jitter_seed: u64,
}

impl Timing {
    /// The longest control period the plant may integrate: dt + the jitter's half-width \[s\].
    pub fn longest_period(&self) -> f64 {
        self.dt + self.jitter_s
    }
}

impl SimSection {
    /// `dt` and `duration` within their bounds, the run at most 1e8 steps, `every` in 1…steps.
    pub fn validate(
        &self,
        src: &Source,
        output: Option<&OutputSection>,
    ) -> Result<Timing, ScenarioError> {
        Bounds::closed(DT.0, DT.1, "s").check(src, "sim", "dt", &[self.dt])?;
        Bounds::positive(MAX_DURATION_S, "s").check(src, "sim", "duration", &[self.duration])?;
        let steps = (self.duration / self.dt).round() + 1.0;
        if steps > MAX_STEPS {
            return Err(src.error(
                "sim",
                "duration",
                format!(
                    "duration / dt = {steps:.3e} steps is more than the harness's limit of {MAX_STEPS:e} ({})",
                    src.key_line("sim", "dt")
                ),
            ));
        }
        let steps = steps as u32;
        let every = output.and_then(|o| o.every).unwrap_or(1);
        if every == 0 || every > steps {
            return Err(src.error(
                "output",
                "every",
                format!(
                    "must be a whole number from 1 to the run's {steps} steps (got {every}; the steps are {} over {})",
                    src.key_line("sim", "duration"),
                    src.key_line("sim", "dt")
                ),
            ));
        }
        let substeps = self.plant_substeps.unwrap_or(1);
        if !(1..=MAX_SUBSTEPS).contains(&substeps) {
            return Err(src.error(
                "sim",
                "plant_substeps",
                format!("must be a whole number from 1 to {MAX_SUBSTEPS} (got {substeps})"),
            ));
        }
        let jitter_s = self.jitter_s.unwrap_or(0.0);
        if !(jitter_s >= 0.0 && jitter_s < 0.5 * self.dt) {
            return Err(src.error(
                "sim",
                "jitter_s",
                format!(
                    "must be at least 0 and less than dt / 2 = {:e} s, so that every period stays longer than dt / 2 (got {jitter_s:e}; {})",
                    0.5 * self.dt,
                    src.key_line("sim", "dt")
                ),
            ));
        }
        Ok(Timing {
            dt: self.dt,
            steps,
            every,
            substeps,
            jitter_s,
            jitter_seed: self.jitter_seed.unwrap_or(0),
        })
    }
}
