//! `[faults]` and `[faults.plant]`, validated into a [`FaultPlan`].

use sac_plant::{ArmParams, ChainTask, TwoLinkArm};
use serde::Deserialize;

use super::plant::build_arm_from;
use super::trajectory::out_of_reach;
use super::{Bounds, ScenarioError, Source};
use crate::arm::SimArm;
use crate::conditions::FaultPlan;
use crate::limits::{
    MAX_EVENT_TIME_S, MAX_FREQUENCY_HZ, MAX_GAIN_LIMIT, MAX_MASS_KG, MAX_NOISE_STD, MAX_TORQUE_NM,
};
use crate::log::MAX_JOINTS;
use crate::path::TaskPath;
use crate::source::{Fixed, Upto};

/// `[faults]`: every key optional; absent means "no such fault". Documented key by key in
/// `crates/sim/scenarios/faults.toml`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FaultsSection {
    /// Seed of the measurement noise (default 0).
    pub seed: Option<u64>,
    /// Noise standard deviations of q1..qN \[rad\], then q̇1..q̇N \[rad/s\] (2N values).
    pub noise_std: Option<Upto<{ 2 * MAX_JOINTS }>>,
    /// `[start, end)` intervals \[s\] in which the measurement is frozen.
    pub dropouts: Option<Vec<Fixed<2>>>,
    /// `[start, end)` intervals \[s\] in which the measurement is NaN.
    pub nan_bursts: Option<Vec<Fixed<2>>>,
    /// Point mass at the tip \[kg\].
    pub payload_mass: Option<f64>,
    /// When the payload is picked up \[s\] (default 0).
    pub payload_time: Option<f64>,
    /// Constant joint torque disturbance \[N·m\], one per joint.
    pub disturbance_constant: Option<Upto<MAX_JOINTS>>,
    /// Sinusoidal joint torque disturbance amplitude \[N·m\], one per joint.
    pub disturbance_amplitude: Option<Upto<MAX_JOINTS>>,
    /// Its frequency \[Hz\], one per joint.
    pub disturbance_frequency: Option<Upto<MAX_JOINTS>>,
    /// Actuator delay in samples.
    pub delay_steps: Option<u32>,
    /// Per-joint torque limit \[N·m\]: the controllers' `limits.torque` and the actuator's clamp.
    pub torque_limit: Option<Upto<MAX_JOINTS>>,
    /// Bound on every adaptive gain element (P and I parts, and the fuzzy h_i φ_i): the
    /// controllers' `limits.gain` (> 0; default unbounded).
    pub gain_limit: Option<f64>,
    /// `[faults.plant]`: the simulated plant's parameters where they differ from `[plant]`.
    pub plant: Option<FaultsPlantSection>,
}

/// `[faults.plant]`: overrides of `[plant]` for the simulated arm only (the controllers keep
/// `[plant]`). Every key optional: `mass`, `length`, `com`, `inertia` for the paper's arm,
/// `mass_scale` for a URDF robot.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FaultsPlantSection {
    /// A URDF robot's links' masses and inertias scaled, one factor per link (> 0).
    pub mass_scale: Option<Upto<MAX_JOINTS>>,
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
    /// `true` when the paper arm's `key` (`mass`, `length`, `com`, `inertia`) is overridden.
    pub fn written(&self, key: &str) -> bool {
        match key {
            "mass" => self.mass.is_some(),
            "length" => self.length.is_some(),
            "com" => self.com.is_some(),
            "inertia" => self.inertia.is_some(),
            _ => false,
        }
    }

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
    pub fn validate<A: Faultable<N, P>, const N: usize, const P: usize>(
        &self,
        src: &Source,
        arm: &A,
        path: &TaskPath,
        steps: u32,
    ) -> Result<FaultPlan<A, N>, ScenarioError> {
        let sec = "faults";
        let torque = Bounds::closed(-MAX_TORQUE_NM, MAX_TORQUE_NM, "N·m");
        let mut plan = FaultPlan::none(arm.clone());
        plan.seed = self.seed.unwrap_or(0);
        if let Some(n) = self.noise_std {
            let n = per_joint(src, "noise_std", n.as_slice(), 2 * N, "2N: q, then q̇")?;
            Bounds::non_negative(MAX_NOISE_STD, "").check(src, sec, "noise_std", &n)?;
            plan.noise_std = n;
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
        let joints = |key: &str, v: &Upto<MAX_JOINTS>| -> Result<[f64; N], ScenarioError> {
            let v = per_joint(src, key, v.as_slice(), N, "one per joint")?;
            Ok(core::array::from_fn(|i| v.get(i).copied().unwrap_or(0.0)))
        };
        if let Some(d) = self.disturbance_constant {
            let d = joints("disturbance_constant", &d)?;
            torque.check(src, sec, "disturbance_constant", &d)?;
            plan.disturbance_constant = d;
        }
        if let Some(d) = self.disturbance_amplitude {
            let d = joints("disturbance_amplitude", &d)?;
            torque.check(src, sec, "disturbance_amplitude", &d)?;
            plan.disturbance_amplitude = d;
        }
        if let Some(d) = self.disturbance_frequency {
            let d = joints("disturbance_frequency", &d)?;
            Bounds::non_negative(MAX_FREQUENCY_HZ, "Hz").check(
                src,
                sec,
                "disturbance_frequency",
                &d,
            )?;
            plan.disturbance_frequency = d;
        }
        if let Some(d) = self.delay_steps {
            if d > steps {
                return Err(src.error(
                    sec,
                    "delay_steps",
                    format!(
                        "{d} samples is longer than the run ({steps} steps: {} over {})",
                        src.key_line("sim", "duration"),
                        src.key_line("sim", "dt")
                    ),
                ));
            }
            plan.delay_steps = d;
        }
        if let Some(l) = self.torque_limit {
            let l = joints("torque_limit", &l)?;
            Bounds::positive(MAX_TORQUE_NM, "N·m").check(src, sec, "torque_limit", &l)?;
            plan.torque_limit = Some(l);
        }
        if let Some(g) = self.gain_limit {
            Bounds::positive(MAX_GAIN_LIMIT, "").check(src, sec, "gain_limit", &[g])?;
        }
        let overrides = self.plant.unwrap_or_default();
        let simulated = arm.overridden(src, &overrides, path)?;
        // The payload keeps every parameter in range (its centre of mass stays on the link); a
        // failure here can only be the payload's own.
        plan.with_arm(simulated, payload_mass, payload_time)
            .map_err(|e| {
                src.error(
                    sec,
                    "payload_mass",
                    format!("the loaded arm is invalid: {e}"),
                )
            })
    }
}

/// `values` of `[faults] key` when there are `expected` of them (`what` says which).
fn per_joint(
    src: &Source,
    key: &str,
    values: &[f64],
    expected: usize,
    what: &str,
) -> Result<Vec<f64>, ScenarioError> {
    if values.len() == expected {
        Ok(values.to_vec())
    } else {
        Err(src.error(
            "faults",
            key,
            format!(
                "has {} values; this arm needs {expected} ({what})",
                values.len()
            ),
        ))
    }
}

/// An arm `[faults.plant]` can change: the simulated arm differs from the controllers' model.
pub trait Faultable<const N: usize, const P: usize>: SimArm<N, P> {
    /// This arm with `overrides`, checked to still follow `path` where that can be told.
    fn overridden(
        &self,
        src: &Source,
        overrides: &FaultsPlantSection,
        path: &TaskPath,
    ) -> Result<Self, ScenarioError>;
}

impl Faultable<2, 2> for TwoLinkArm<f64> {
    /// The two-link arm's `mass`, `length`, `com`, `inertia` replaced; every corner of the path
    /// still within its reach.
    fn overridden(
        &self,
        src: &Source,
        overrides: &FaultsPlantSection,
        path: &TaskPath,
    ) -> Result<Self, ScenarioError> {
        if overrides.mass_scale.is_some() {
            return Err(src.error(
                "faults.plant",
                "mass_scale",
                "is for a URDF robot; the two-link arm takes `mass`, `length`, `com`, `inertia`",
            ));
        }
        // A key not overridden has `[plant]`'s value: an error about two keys names both.
        let origin = |key: &str| {
            if overrides.written(key) {
                "faults.plant"
            } else {
                "plant"
            }
        };
        let plant = build_arm_from(src, &origin, overrides.apply(self.params()))?;
        if let Some((key, problem)) = out_of_reach(path, &plant) {
            return Err(src.error(
                "faults.plant",
                "length",
                format!(
                    "the simulated arm cannot follow the path ({}): {problem}",
                    src.key_line("trajectory", key)
                ),
            ));
        }
        Ok(plant)
    }
}

impl<const N: usize, const P: usize> Faultable<N, P> for ChainTask<f64, N, P> {
    /// A URDF robot's link masses and inertias scaled by `mass_scale`, one factor per link.
    fn overridden(
        &self,
        src: &Source,
        overrides: &FaultsPlantSection,
        _: &TaskPath,
    ) -> Result<Self, ScenarioError> {
        let sec = "faults.plant";
        for (key, present) in [
            ("mass", overrides.mass.is_some()),
            ("length", overrides.length.is_some()),
            ("com", overrides.com.is_some()),
            ("inertia", overrides.inertia.is_some()),
        ] {
            if present {
                return Err(src.error(
                    sec,
                    key,
                    "is for the paper's two-link arm; a URDF robot takes `mass_scale`, one factor per link",
                ));
            }
        }
        let Some(scale) = overrides.mass_scale else {
            return Ok(*self);
        };
        let scale = scale.as_slice();
        if scale.len() != N {
            return Err(src.error(
                sec,
                "mass_scale",
                format!("has {} values; this robot has {N} links", scale.len()),
            ));
        }
        Bounds::positive(1e6, "").check(src, sec, "mass_scale", scale)?;
        let mut chain = *self.chain();
        for (link, &factor) in scale.iter().enumerate() {
            chain = chain
                .with_mass_scale(link, factor)
                .map_err(|e| src.error(sec, "mass_scale", e))?;
        }
        ChainTask::new(chain, self.axes()).map_err(|e| src.error(sec, "mass_scale", e))
    }
}
