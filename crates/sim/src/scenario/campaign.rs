//! `[campaign]`: the distributions a Monte Carlo campaign draws each run from, validated so that
//! every possible draw is a valid run (no campaign fails half-way on a bad draw).

use sac_plant::{ArmParams, TwoLinkArm};
use serde::Deserialize;

use super::{Bounds, ScenarioError, Source};
use crate::limits::{
    MAX_EVENT_TIME_S, MAX_INERTIA, MAX_LENGTH_M, MAX_MASS_KG, MAX_NOISE_STD, MAX_SCALE,
};
use crate::plan::draw::{CampaignSpec, DEFAULT_BOUND_M};
use crate::plan::{FaultPlan, with_payload};
use crate::source::Fixed;

/// `[campaign]`: every range is `[low, high]`, drawn uniformly; an absent key does not vary.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CampaignSection {
    /// A run stayed bounded when its state stayed finite and max |p − p_d| ≤ `bound_m` (default 1 m).
    pub bound_m: Option<f64>,
    /// Factor on each link's mass (drawn per link).
    pub mass_scale: Option<Fixed<2>>,
    /// Factor on each link's centre-of-mass distance (drawn per link).
    pub com_scale: Option<Fixed<2>>,
    /// Factor on each link's inertia (drawn per link); default: the link's mass factor.
    pub inertia_scale: Option<Fixed<2>>,
    /// Payload mass \[kg\] (replaces `[faults] payload_mass`).
    pub payload_mass: Option<Fixed<2>>,
    /// Payload time \[s\] (replaces `[faults] payload_time`).
    pub payload_time: Option<Fixed<2>>,
    /// Factor on all four `[faults] noise_std`.
    pub noise_scale: Option<Fixed<2>>,
}

impl CampaignSection {
    /// The spec: every range `[low, high]` with low ≤ high inside its bounds, and the extreme
    /// draws around `base` (the scenario's faults on the simulated plant) valid arms. The arm's
    /// validity conditions (each value in range, det M(q) > 0, a polynomial with non-negative
    /// coefficients in the masses, squared distances and inertias) are monotone in every factor,
    /// so the all-low and all-high draws stand for every draw between them.
    pub fn validate(&self, src: &Source, base: &FaultPlan) -> Result<CampaignSpec, ScenarioError> {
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
        let p = base.plant.params();
        for (end, high) in [("low", false), ("high", true)] {
            let at = |r: Option<[f64; 2]>, nominal: f64| {
                r.map_or(nominal, |[lo, hi]| if high { hi } else { lo })
            };
            let mass_f = at(spec.mass_scale, 1.0);
            let com_f = at(spec.com_scale, 1.0);
            let inertia_f = at(spec.inertia_scale, mass_f);
            let inertia = p.inertia_or_rod();
            let drawn = ArmParams {
                mass: p.mass.map(|m| m * mass_f),
                length: p.length,
                com: p.com.map(|c| c * com_f),
                inertia: Some(inertia.map(|i| i * inertia_f)),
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
                    return Err(src.error(
                        sec,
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
                    return Err(src.error(
                        sec,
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
            let payload = at(spec.payload_mass, base.payload_mass);
            TwoLinkArm::new(drawn).map_err(|e| {
                src.error(
                    sec,
                    key_of(e.field()),
                    format!("the {end} end of the range gives an invalid arm: {e}"),
                )
            })?;
            TwoLinkArm::new(with_payload(&drawn, payload)).map_err(|e| {
                src.error(
                    sec,
                    "payload_mass",
                    format!("the {end} end of the range gives an invalid loaded arm: {e}"),
                )
            })?;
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
