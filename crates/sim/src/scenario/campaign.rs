//! `[campaign]`: the distributions a Monte Carlo campaign draws each run from, validated so that
//! every possible draw is a valid run (no campaign fails half-way on a bad draw), for the paper's
//! two-link arm and for URDF robots alike ([`CampaignArm`]).

use sac_plant::{ArmParams, ChainSpec, ChainTask, SerialChain, TwoLinkArm};
use serde::Deserialize;

use super::{Bounds, ScenarioError, Source};
use crate::limits::{
    MAX_EVENT_TIME_S, MAX_INERTIA, MAX_LENGTH_M, MAX_MASS_KG, MAX_NOISE_STD, MAX_SCALE,
};
use crate::plan::draw::{CampaignSpec, DEFAULT_BOUND_M, Drawable, scaled_spec};
use crate::plan::{FaultPlan, with_payload};
use crate::source::Fixed;

/// `[campaign]`: every range is `[low, high]`, drawn uniformly; an absent key does not vary. A
/// per-link range applies to every link, each drawing its own factor.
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
pub trait CampaignArm<const N: usize>: Drawable<N> {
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
        };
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
        Ok(spec)
    }
}
