//! `[faults]` and `[faults.plant]`, validated into a [`FaultPlan`].

use sac_plant::{ArmParams, TwoLinkArm};
use serde::Deserialize;

use super::plant::build_arm;
use super::trajectory::out_of_reach;
use super::{Bounds, ScenarioError, Source};
use crate::limits::{
    MAX_EVENT_TIME_S, MAX_FREQUENCY_HZ, MAX_GAIN_LIMIT, MAX_MASS_KG, MAX_NOISE_STD, MAX_TORQUE_NM,
};
use crate::path::TaskPath;
use crate::plan::FaultPlan;
use crate::source::Fixed;

/// `[faults]`: every key optional; absent means "no such fault". Documented key by key in
/// `crates/sim/scenarios/faults.toml`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FaultsSection {
    /// Seed of the measurement noise (default 0).
    pub seed: Option<u64>,
    /// Noise standard deviations of q1, q2 \[rad\], q̇1, q̇2 \[rad/s\].
    pub noise_std: Option<Fixed<4>>,
    /// `[start, end)` intervals \[s\] in which the measurement is frozen.
    pub dropouts: Option<Vec<Fixed<2>>>,
    /// `[start, end)` intervals \[s\] in which the measurement is NaN.
    pub nan_bursts: Option<Vec<Fixed<2>>>,
    /// Point mass at the tip \[kg\].
    pub payload_mass: Option<f64>,
    /// When the payload is picked up \[s\] (default 0).
    pub payload_time: Option<f64>,
    /// Constant joint torque disturbance \[N·m\].
    pub disturbance_constant: Option<Fixed<2>>,
    /// Sinusoidal joint torque disturbance amplitude \[N·m\].
    pub disturbance_amplitude: Option<Fixed<2>>,
    /// Its frequency \[Hz\].
    pub disturbance_frequency: Option<Fixed<2>>,
    /// Actuator delay in samples.
    pub delay_steps: Option<u32>,
    /// Per-joint torque limit \[N·m\]: the controllers' `limits.torque` and the actuator's clamp.
    pub torque_limit: Option<Fixed<2>>,
    /// Bound on every adaptive gain element (P and I parts, and the fuzzy h_i φ_i): the
    /// controllers' `limits.gain` (> 0; default unbounded).
    pub gain_limit: Option<f64>,
    /// `[faults.plant]`: the simulated plant's parameters where they differ from `[plant]`.
    pub plant: Option<FaultsPlantSection>,
}

/// `[faults.plant]`: overrides of `[plant]` for the simulated arm only (the controllers keep
/// `[plant]`). Every key optional.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FaultsPlantSection {
    /// Link masses \[kg\].
    pub mass: Option<Fixed<2>>,
    /// Link lengths \[m\].
    pub length: Option<Fixed<2>>,
    /// Joint-to-centre-of-mass distances \[m\].
    pub com: Option<Fixed<2>>,
    /// Link inertias about their centres of mass \[kg m²\].
    pub inertia: Option<Fixed<2>>,
}

impl FaultsPlantSection {
    /// `nominal` with these overrides.
    pub fn apply(&self, nominal: &ArmParams<f64>) -> ArmParams<f64> {
        ArmParams {
            mass: self.mass.map_or(nominal.mass, |v| v.0),
            length: self.length.map_or(nominal.length, |v| v.0),
            com: self.com.map_or(nominal.com, |v| v.0),
            inertia: self.inertia.map(|v| v.0).or(nominal.inertia),
        }
    }
}

impl FaultsSection {
    /// The plan: every value finite and within bounds, the simulated plant a valid arm that
    /// reaches the path, with and without the payload.
    pub fn validate(
        &self,
        src: &Source,
        arm: &TwoLinkArm<f64>,
        path: &TaskPath,
        steps: u32,
    ) -> Result<FaultPlan, ScenarioError> {
        let sec = "faults";
        let torque = Bounds::closed(-MAX_TORQUE_NM, MAX_TORQUE_NM, "N·m");
        let mut plan = FaultPlan::none(*arm);
        plan.seed = self.seed.unwrap_or(0);
        if let Some(n) = self.noise_std {
            Bounds::non_negative(MAX_NOISE_STD, "").check(src, sec, "noise_std", &n.0)?;
            plan.noise_std = n.0;
        }
        let time = Bounds::non_negative(MAX_EVENT_TIME_S, "s");
        for (key, intervals) in [
            ("dropouts", &self.dropouts),
            ("nan_bursts", &self.nan_bursts),
        ] {
            for (k, &Fixed([a, b])) in intervals.iter().flatten().enumerate() {
                if !(time.contains(a) && time.contains(b) && a <= b) {
                    return Err(src.error(
                        sec,
                        key,
                        format!(
                            "interval {} is [{a}, {b}]: it must be [start, end] in seconds with 0 ≤ start ≤ end ≤ {MAX_EVENT_TIME_S:e}",
                            k + 1
                        ),
                    ));
                }
                let target = if key == "dropouts" {
                    &mut plan.dropouts
                } else {
                    &mut plan.nan_bursts
                };
                target.push([a, b]);
            }
        }
        let payload_mass = self.payload_mass.unwrap_or(0.0);
        Bounds::non_negative(MAX_MASS_KG, "kg").check(src, sec, "payload_mass", &[payload_mass])?;
        let payload_time = self.payload_time.unwrap_or(0.0);
        time.check(src, sec, "payload_time", &[payload_time])?;
        if let Some(d) = self.disturbance_constant {
            torque.check(src, sec, "disturbance_constant", &d.0)?;
            plan.disturbance_constant = d.0;
        }
        if let Some(d) = self.disturbance_amplitude {
            torque.check(src, sec, "disturbance_amplitude", &d.0)?;
            plan.disturbance_amplitude = d.0;
        }
        if let Some(d) = self.disturbance_frequency {
            Bounds::non_negative(MAX_FREQUENCY_HZ, "Hz").check(
                src,
                sec,
                "disturbance_frequency",
                &d.0,
            )?;
            plan.disturbance_frequency = d.0;
        }
        if let Some(d) = self.delay_steps {
            if d > steps {
                return Err(src.error(
                    sec,
                    "delay_steps",
                    format!("{d} samples is longer than the run ({steps} steps)"),
                ));
            }
            plan.delay_steps = d;
        }
        if let Some(l) = self.torque_limit {
            Bounds::positive(MAX_TORQUE_NM, "N·m").check(src, sec, "torque_limit", &l.0)?;
            plan.torque_limit = Some(l.0);
        }
        if let Some(g) = self.gain_limit {
            Bounds::positive(MAX_GAIN_LIMIT, "").check(src, sec, "gain_limit", &[g])?;
        }
        let overrides = self.plant.unwrap_or(FaultsPlantSection {
            mass: None,
            length: None,
            com: None,
            inertia: None,
        });
        let simulated = overrides.apply(arm.params());
        let plant = build_arm(src, "faults.plant", simulated)?;
        if let Some((_, problem)) = out_of_reach(path, &plant) {
            return Err(src.error(
                "faults.plant",
                "length",
                format!("the simulated arm cannot follow the path: {problem}"),
            ));
        }
        // The payload keeps every parameter in range (its centre of mass stays on the link); a
        // failure here can only be the payload's own.
        plan.with_plant(simulated, payload_mass, payload_time)
            .map_err(|e| {
                src.error(
                    sec,
                    "payload_mass",
                    format!("the loaded arm is invalid: {e}"),
                )
            })
    }
}
