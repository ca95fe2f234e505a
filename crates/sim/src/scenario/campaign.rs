//! `[campaign]`: the distributions a Monte Carlo campaign draws each run from, validated so that
//! every possible draw is a valid run (no campaign fails half-way on a bad draw), for the paper's
//! two-link arm and for URDF robots alike ([`CampaignArm`]).

use nalgebra::SVector;
use sac_plant::{ArmParams, ChainSpec, ChainTask, RigidBody, SerialChain, TwoLinkArm};
use serde::Deserialize;

use super::board::MAX_COUNTS;
use super::joints::STIFFNESS_LIMIT;
use super::{Bounds, ScenarioError, Source};
use crate::conditions::draw::{CampaignSpec, DEFAULT_BOUND_M, Drawable, scaled_spec};
use crate::conditions::{FaultPlan, with_payload};
use crate::limits::{
    MAX_EVENT_TIME_S, MAX_INERTIA, MAX_LENGTH_M, MAX_MASS_KG, MAX_NOISE_STD, MAX_SCALE,
    MAX_SENSOR_DELAY_STEPS, MAX_TORQUE_NM,
};
use crate::source::Fixed;

/// `[campaign]`: every range is `[low, high]`, drawn uniformly; an absent key does not vary. A
/// per-link (per-joint) range applies to every link (joint), each drawing its own factor.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CampaignSection {
    /// A run stayed bounded when its state stayed finite and max |p − p_d| ≤ `bound_m` (default 1 m).
    pub bound_m: Option<f64>,
    /// Factor on each link's mass (drawn per link), its centre of mass kept.
    pub mass_scale: Option<Fixed<2>>,
    /// Factor on each link's centre-of-mass distance from its joint (drawn per link).
    pub com_scale: Option<Fixed<2>>,
    /// Factor on each link's inertia (drawn per link); default: the link's mass factor.
    pub inertia_scale: Option<Fixed<2>>,
    /// Payload mass \[kg\] at the tip (replaces `[faults] payload_mass`).
    pub payload_mass: Option<Fixed<2>>,
    /// Payload time \[s\] (replaces `[faults] payload_time`).
    pub payload_time: Option<Fixed<2>>,
    /// Factor on every `[faults] noise_std`.
    pub noise_scale: Option<Fixed<2>>,
    /// Factor on each joint's viscous damping (drawn per joint).
    pub damping_scale: Option<Fixed<2>>,
    /// Factor on each joint's Coulomb friction (drawn per joint).
    pub friction_scale: Option<Fixed<2>>,
    /// Factor on each joint's armature (drawn per joint).
    pub armature_scale: Option<Fixed<2>>,
    /// `[sensor] delay_steps` \[samples\], whole numbers drawn uniformly.
    pub sensor_delay_steps: Option<Fixed<2>>,
    /// `[sim] jitter_s` \[s\].
    pub jitter_s: Option<Fixed<2>>,
    /// One factor on every joint's `[actuator] bandwidth_hz`.
    pub bandwidth_scale: Option<Fixed<2>>,
    /// `[sensor] counts_per_rev` of every joint, one draw, log-uniform and rounded.
    pub counts_per_rev: Option<Fixed<2>>,
}

/// One end of the ranges: every link drawn at that end (the nominal value where a key is
/// absent).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extreme {
    /// `low` or `high`.
    pub end: &'static str,
    /// The mass factor.
    pub mass: f64,
    /// The centre-of-mass factor.
    pub com: f64,
    /// The inertia factor.
    pub inertia: f64,
    /// The payload mass \[kg\].
    pub payload_mass: f64,
}

/// An arm a campaign can draw, whose extreme draws can be checked before any run.
pub trait CampaignArm<const N: usize>: Drawable<N> + RigidBody<f64, N> {
    /// `Ok` when the arm drawn at `extreme` is valid within the bounds of [`crate::limits`],
    /// with and without its payload; the error names the `[campaign]` key responsible.
    fn check_extreme(&self, src: &Source, extreme: &Extreme) -> Result<(), ScenarioError>;
}

/// `message` about the `[campaign]` key `key`.
fn campaign_error(src: &Source, key: &str, message: String) -> ScenarioError {
    src.error("campaign", key, message)
}

impl CampaignArm<2> for TwoLinkArm<f64> {
    /// The arm's validity conditions (each value in range, det M(q) > 0, a polynomial with
    /// non-negative coefficients in the masses, squared distances and inertias) are monotone in
    /// every factor, so the all-low and all-high draws stand for every draw between them.
    fn check_extreme(&self, src: &Source, x: &Extreme) -> Result<(), ScenarioError> {
        let end = x.end;
        let p = self.params();
        let inertia = p.inertia_or_rod();
        let drawn = ArmParams {
            mass: p.mass.map(|m| m * x.mass),
            length: p.length,
            com: p.com.map(|c| c * x.com),
            inertia: Some(inertia.map(|i| i * x.inertia)),
        };
        let key_of = |field: &str| match field {
            "mass" => "mass_scale",
            "com" => "com_scale",
            _ => "inertia_scale",
        };
        for (field, values, max) in [
            ("mass", drawn.mass, MAX_MASS_KG),
            ("inertia", drawn.inertia.unwrap_or_default(), MAX_INERTIA),
        ] {
            if let Some(v) = values.iter().find(|v| !(**v <= max)) {
                return Err(campaign_error(
                    src,
                    key_of(field),
                    format!(
                        "the {end} end of the range gives a link {field} of {v:e}, more than {max:e}"
                    ),
                ));
            }
        }
        for (i, (c, l)) in drawn.com.into_iter().zip(drawn.length).enumerate() {
            if c > l {
                // The simulated arm's value: `[faults.plant]`'s where it is written there.
                let written = |key: &str| {
                    let over = crate::source::locate(&src.text, "faults.plant", key).is_some();
                    src.key_line(if over { "faults.plant" } else { "plant" }, key)
                };
                return Err(campaign_error(
                    src,
                    "com_scale",
                    format!(
                        "the {end} end of the range puts link {}'s centre of mass ({}) at {c:.3} m, beyond its length of {l:.3} m ({})",
                        i + 1,
                        written("com"),
                        written("length")
                    ),
                ));
            }
        }
        TwoLinkArm::new(drawn).map_err(|e| {
            campaign_error(
                src,
                key_of(e.field()),
                format!("the {end} end of the range gives an invalid arm: {e}"),
            )
        })?;
        TwoLinkArm::new(with_payload(&drawn, x.payload_mass)).map_err(|e| {
            campaign_error(
                src,
                "payload_mass",
                format!("the {end} end of the range gives an invalid loaded arm: {e}"),
            )
        })?;
        Ok(())
    }
}

impl<const N: usize, const P: usize> CampaignArm<N> for ChainTask<f64, N, P> {
    /// A chain is valid when every link's mass is positive and its inertia positive definite
    /// and within the triangle inequality ([`SerialChain::new`]): positive factors keep all of
    /// it (the inequality is homogeneous), so the all-low and all-high draws stand for every
    /// draw between them; each drawn link is also held to the robot file's bounds (mass, every
    /// centre-of-mass coordinate and inertia entry).
    fn check_extreme(&self, src: &Source, x: &Extreme) -> Result<(), ScenarioError> {
        let end = x.end;
        let spec: ChainSpec<f64, N> = scaled_spec(
            self.chain().spec(),
            &[x.mass; N],
            &[x.com; N],
            &[x.inertia; N],
        );
        for (n, joint) in spec.joints.iter().enumerate() {
            let link = &joint.link;
            let m = &link.inertia;
            let entries = [m.ixx, m.ixy, m.ixz, m.iyy, m.iyz, m.izz];
            for (key, what, values, max) in [
                ("mass_scale", "mass", &[link.mass][..], MAX_MASS_KG),
                (
                    "com_scale",
                    "centre-of-mass coordinate",
                    &link.com.xyz[..],
                    MAX_LENGTH_M,
                ),
                ("inertia_scale", "inertia entry", &entries[..], MAX_INERTIA),
            ] {
                if let Some(v) = values.iter().find(|v| !(v.abs() <= max)) {
                    return Err(campaign_error(
                        src,
                        key,
                        format!(
                            "the {end} end of the range gives link {} a {what} of {v:e}, beyond ±{max:e}",
                            n + 1
                        ),
                    ));
                }
            }
        }
        let key_of = |field: &str| match field {
            "link.mass" => "mass_scale",
            "link.com.xyz" => "com_scale",
            _ => "inertia_scale",
        };
        let chain = SerialChain::new(spec).map_err(|e| {
            campaign_error(
                src,
                key_of(e.field),
                format!("the {end} end of the range gives an invalid robot: {e}"),
            )
        })?;
        chain.with_tip_payload(x.payload_mass).map_err(|e| {
            campaign_error(
                src,
                "payload_mass",
                format!("the {end} end of the range gives an invalid loaded robot: {e}"),
            )
        })?;
        Ok(())
    }
}

impl CampaignSection {
    /// The spec: every range `[low, high]` with low ≤ high inside its bounds, and the extreme
    /// draws around `base` (the scenario's faults on the simulated plant) valid arms
    /// ([`CampaignArm::check_extreme`]: the validity conditions are monotone in every factor,
    /// so the all-low and all-high draws stand for every draw between them) with valid noise.
    pub fn validate<A: CampaignArm<N>, const N: usize>(
        &self,
        src: &Source,
        base: &FaultPlan<A, N>,
        step: &PlantStep<N>,
    ) -> Result<CampaignSpec, ScenarioError> {
        let sec = "campaign";
        let bound_m = self.bound_m.unwrap_or(DEFAULT_BOUND_M);
        Bounds::positive(10.0 * MAX_LENGTH_M, "m").check(src, sec, "bound_m", &[bound_m])?;
        let range = |key: &str, r: Option<Fixed<2>>, bounds: Bounds| match r {
            None => Ok(None),
            Some(Fixed([lo, hi])) => {
                bounds.check(src, sec, key, &[lo, hi])?;
                if lo <= hi {
                    Ok(Some([lo, hi]))
                } else {
                    Err(src.error(
                        sec,
                        key,
                        format!("must be a range [low, high] with low ≤ high (got [{lo}, {hi}])"),
                    ))
                }
            }
        };
        let spec = CampaignSpec {
            bound_m,
            mass_scale: range(
                "mass_scale",
                self.mass_scale,
                Bounds::positive(MAX_SCALE, ""),
            )?,
            com_scale: range(
                "com_scale",
                self.com_scale,
                Bounds::non_negative(MAX_SCALE, ""),
            )?,
            inertia_scale: range(
                "inertia_scale",
                self.inertia_scale,
                Bounds::non_negative(MAX_SCALE, ""),
            )?,
            payload_mass: range(
                "payload_mass",
                self.payload_mass,
                Bounds::non_negative(MAX_MASS_KG, "kg"),
            )?,
            payload_time: range(
                "payload_time",
                self.payload_time,
                Bounds::non_negative(MAX_EVENT_TIME_S, "s"),
            )?,
            noise_scale: range(
                "noise_scale",
                self.noise_scale,
                Bounds::non_negative(MAX_SCALE, ""),
            )?,
            damping_scale: range(
                "damping_scale",
                self.damping_scale,
                Bounds::non_negative(MAX_SCALE, ""),
            )?,
            friction_scale: range(
                "friction_scale",
                self.friction_scale,
                Bounds::non_negative(MAX_SCALE, ""),
            )?,
            armature_scale: range(
                "armature_scale",
                self.armature_scale,
                Bounds::non_negative(MAX_SCALE, ""),
            )?,
            sensor_delay_steps: None,
            jitter_s: None,
            bandwidth_scale: None,
            counts_per_rev: None,
        };
        let spec = self.board_draws(src, spec, base, step, &range)?;
        for (end, high) in [("low", false), ("high", true)] {
            let at = |r: Option<[f64; 2]>, nominal: f64| {
                r.map_or(nominal, |[lo, hi]| if high { hi } else { lo })
            };
            let mass = at(spec.mass_scale, 1.0);
            let extreme = Extreme {
                end,
                mass,
                com: at(spec.com_scale, 1.0),
                inertia: at(spec.inertia_scale, mass),
                payload_mass: at(spec.payload_mass, base.payload_mass),
            };
            base.plant.check_extreme(src, &extreme)?;
            let noise_f = at(spec.noise_scale, 1.0);
            if let Some(v) = base
                .noise_std
                .iter()
                .map(|s| s * noise_f)
                .find(|v| !(*v <= MAX_NOISE_STD))
            {
                return Err(src.error(
                    sec,
                    "noise_scale",
                    format!(
                        "the {end} end of the range gives a noise standard deviation of {v:e}, more than {MAX_NOISE_STD:e}"
                    ),
                ));
            }
        }
        check_joint_terms(src, &spec, base, step)?;
        Ok(spec)
    }

    /// `spec` with the board's draws: `sensor_delay_steps` and `counts_per_rev` whole numbers
    /// within `[sensor]`'s bounds, `jitter_s` below dt / 2, `bandwidth_scale` > 0 on a scenario
    /// with `[actuator] bandwidth_hz` whose highest draw stays below the Nyquist frequency.
    fn board_draws<A, const N: usize>(
        &self,
        src: &Source,
        mut spec: CampaignSpec,
        base: &FaultPlan<A, N>,
        step: &PlantStep<N>,
        range: &RangeCheck<'_>,
    ) -> Result<CampaignSpec, ScenarioError> {
        let sec = "campaign";
        let whole = |key: &str, r: Option<[f64; 2]>| -> Result<Option<[u32; 2]>, ScenarioError> {
            match r {
                Some([lo, hi]) if lo.fract() != 0.0 || hi.fract() != 0.0 => Err(src.error(
                    sec,
                    key,
                    format!("must be a range of whole numbers (got [{lo}, {hi}])"),
                )),
                r => Ok(r.map(|r| r.map(|v| v as u32))),
            }
        };
        let delay_max = f64::from(MAX_SENSOR_DELAY_STEPS.min(step.steps));
        spec.sensor_delay_steps = whole(
            "sensor_delay_steps",
            range(
                "sensor_delay_steps",
                self.sensor_delay_steps,
                Bounds::closed(0.0, delay_max, "samples"),
            )?,
        )?;
        spec.counts_per_rev = whole(
            "counts_per_rev",
            range(
                "counts_per_rev",
                self.counts_per_rev,
                Bounds::closed(1.0, MAX_COUNTS, "counts"),
            )?,
        )?;
        spec.jitter_s = range(
            "jitter_s",
            self.jitter_s,
            Bounds::non_negative(MAX_EVENT_TIME_S, "s"),
        )?;
        if let Some([_, hi]) = spec.jitter_s
            && !(hi < 0.5 * step.dt)
        {
            return Err(src.error(
                sec,
                "jitter_s",
                format!(
                    "the high end {hi:e} s is not less than dt / 2 = {:e} s ({})",
                    0.5 * step.dt,
                    src.key_line("sim", "dt")
                ),
            ));
        }
        spec.bandwidth_scale = range(
            "bandwidth_scale",
            self.bandwidth_scale,
            Bounds::positive(MAX_SCALE, ""),
        )?;
        if let Some([_, hi]) = spec.bandwidth_scale {
            let Some(bandwidth) = base.board.bandwidth_hz else {
                return Err(src.error(
                    sec,
                    "bandwidth_scale",
                    "scales `[actuator] bandwidth_hz`, which the scenario does not set",
                ));
            };
            let nyquist = 0.5 / step.dt;
            if let Some((i, f)) = bandwidth
                .iter()
                .map(|f| f * hi)
                .enumerate()
                .find(|(_, f)| !(*f < nyquist))
            {
                return Err(src.error(
                    sec,
                    "bandwidth_scale",
                    format!(
                        "the high end gives joint {} a bandwidth of {f} Hz, not below the Nyquist frequency {nyquist} Hz ({})",
                        i + 1,
                        src.key_line("actuator", "bandwidth_hz")
                    ),
                ));
            }
        }
        Ok(spec)
    }
}

/// The check of one `[campaign]` range: its key, its value, its bounds.
type RangeCheck<'a> =
    dyn Fn(&str, Option<Fixed<2>>, Bounds) -> Result<Option<[f64; 2]>, ScenarioError> + 'a;

/// Where the stiffness of a drawn plant is judged: its start configuration and the plant's step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantStep<const N: usize> {
    /// The joint angles at the start (where the stops and friction were sized, [`super::joints`]).
    pub q0: SVector<f64, N>,
    /// The controller's sample time \[s\].
    pub dt: f64,
    /// Plant RK4 steps per sample.
    pub substeps: u32,
    /// Steps of a run.
    pub steps: u32,
}

/// The joint terms of every draw within their bounds, and resolved by RK4 at the plant's step.
///
/// Each factor only scales: the high ends of `damping_scale`, `friction_scale` and
/// `armature_scale` hold the largest values. The stiffest draw near rest is the one with the
/// most damping and friction on the least inertia: `damping_scale` and `friction_scale` at their
/// high ends, `armature_scale`, `mass_scale` and `inertia_scale` at their low ends (M(q)'s
/// diagonal grows with every mass and inertia), the centre of mass at each end of `com_scale`.
/// There every joint must keep h (b + f / v_s + c) / I ≤ [`STIFFNESS_LIMIT`] (c: its stop's
/// damping, I = M_ii(q0) + J_i) and its stop h √(k / I) ≤ [`STIFFNESS_LIMIT`] — the conditions
/// the nominal plant was held to ([`super::joints`]); the stops keep their nominal stiffness.
fn check_joint_terms<A: CampaignArm<N>, const N: usize>(
    src: &Source,
    spec: &CampaignSpec,
    base: &FaultPlan<A, N>,
    step: &PlantStep<N>,
) -> Result<(), ScenarioError> {
    let high = |r: Option<[f64; 2]>| r.map_or(1.0, |[_, hi]| hi);
    let low = |r: Option<[f64; 2]>, nominal: f64| r.map_or(nominal, |[lo, _]| lo);
    let j = &base.joints;
    for (key, what, values, factor, max) in [
        (
            "damping_scale",
            "a damping",
            &j.damping,
            high(spec.damping_scale),
            MAX_TORQUE_NM,
        ),
        (
            "friction_scale",
            "a friction",
            &j.friction,
            high(spec.friction_scale),
            MAX_TORQUE_NM,
        ),
        (
            "armature_scale",
            "an armature",
            &j.armature,
            high(spec.armature_scale),
            MAX_INERTIA,
        ),
    ] {
        if let Some((i, v)) = values
            .iter()
            .map(|v| v * factor)
            .enumerate()
            .find(|(_, v)| !(*v <= max))
        {
            return Err(campaign_error(
                src,
                key,
                format!(
                    "the high end of the range gives joint {} {what} of {v:e}, more than {max:e}",
                    i + 1
                ),
            ));
        }
    }
    if j.is_none() {
        return Ok(());
    }
    // The longest period a sample may last: dt plus the widest jitter of `[sim]` or of the draws.
    let longest = step.dt
        + base
            .board
            .jitter_s
            .max(spec.jitter_s.map_or(0.0, |[_, hi]| hi));
    let h = longest / f64::from(step.substeps.max(1));
    let (d_hi, f_hi) = (high(spec.damping_scale), high(spec.friction_scale));
    let a_lo = low(spec.armature_scale, 1.0);
    let m_lo = low(spec.mass_scale, 1.0);
    let i_lo = low(spec.inertia_scale, m_lo);
    let coms = match spec.com_scale {
        Some([lo, hi]) => vec![lo, hi],
        None => vec![1.0],
    };
    for com in coms {
        let Ok(light) = base.plant.scaled(&[m_lo; N], &[com; N], &[i_lo; N]) else {
            // An invalid arm is the link checks' to name.
            continue;
        };
        let m = RigidBody::mass_matrix(&light, &step.q0);
        for i in 0..N {
            let at = |v: &[f64; N]| v.get(i).copied().unwrap_or(0.0);
            let seen = m.get((i, i)).copied().unwrap_or(0.0) + at(&j.armature) * a_lo;
            let viscous = at(&j.damping) * d_hi;
            let coulomb =
                at(&j.friction) * f_hi / j.friction_velocity.get(i).copied().unwrap_or(1.0);
            let rate = (viscous + coulomb + at(&j.stop_damping)) / seen;
            let spring = (at(&j.stop_stiffness) / seen).sqrt();
            let worst = rate.max(spring);
            if !(h * worst <= STIFFNESS_LIMIT) {
                let needed = (longest * worst / STIFFNESS_LIMIT).ceil();
                let key = if spring > rate || (viscous == 0.0 && coulomb == 0.0) {
                    if spec.mass_scale.is_some() {
                        "mass_scale"
                    } else {
                        "armature_scale"
                    }
                } else if coulomb >= viscous && spec.friction_scale.is_some() {
                    "friction_scale"
                } else if spec.damping_scale.is_some() {
                    "damping_scale"
                } else {
                    "mass_scale"
                };
                return Err(campaign_error(
                    src,
                    key,
                    format!(
                        "the campaign's stiffest draw (damping and friction at their highest, masses, inertias and armature at their lowest) gives joint {} a rate of {worst:.4e} /s on an inertia of {seen:.4e} kg·m², too stiff for RK4 at a plant step of {h:e} s; integrate with `[sim] plant_substeps = {needed}` or more, or narrow the ranges",
                        i + 1
                    ),
                ));
            }
        }
    }
    Ok(())
}
