//! `[plant]`: the paper's two-link arm.

use sac_plant::{ArmParams, Elbow, TwoLinkArm};
use serde::Deserialize;

use super::{Bounds, ScenarioError, Source, param_error};
use crate::limits::{MAX_INERTIA, MAX_LENGTH_M, MAX_MASS_KG};
use crate::source::Fixed;

/// `[plant]`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantSection {
    /// Link masses \[kg\].
    pub mass: Fixed<2>,
    /// Link lengths \[m\].
    pub length: Fixed<2>,
    /// Joint-to-centre-of-mass distances \[m\].
    pub com: Fixed<2>,
    /// Optional link inertias \[kg m²\]; default m l² / 12.
    pub inertia: Option<Fixed<2>>,
    /// The elbow sign at the start: `"positive"` or `"negative"`.
    pub elbow: Elbow,
}

/// Checks arm parameters against the harness's bounds, naming `section`'s keys (`[plant]`, or
/// `[faults.plant]` for the simulated arm's overrides).
pub fn check_arm(src: &Source, section: &str, p: &ArmParams<f64>) -> Result<(), ScenarioError> {
    Bounds::positive(MAX_MASS_KG, "kg").check(src, section, "mass", &p.mass)?;
    Bounds::positive(MAX_LENGTH_M, "m").check(src, section, "length", &p.length)?;
    Bounds::non_negative(MAX_LENGTH_M, "m").check(src, section, "com", &p.com)?;
    for (i, (c, l)) in p.com.iter().zip(p.length).enumerate() {
        if *c > l {
            return Err(src.error(
                section,
                "com",
                format!(
                    "link {}'s centre of mass at {c} m is beyond its length of {l} m",
                    i + 1
                ),
            ));
        }
    }
    if let Some(i) = p.inertia {
        Bounds::non_negative(MAX_INERTIA, "kg m²").check(src, section, "inertia", &i)?;
    }
    Ok(())
}

/// Builds a validated arm from `p`, errors naming `section`'s keys.
pub fn build_arm(
    src: &Source,
    section: &str,
    p: ArmParams<f64>,
) -> Result<TwoLinkArm<f64>, ScenarioError> {
    check_arm(src, section, &p)?;
    TwoLinkArm::new(p).map_err(|e| param_error(src, section, e))
}

impl PlantSection {
    /// The arm's parameters as written.
    pub fn params(&self) -> ArmParams<f64> {
        ArmParams {
            mass: self.mass.0,
            length: self.length.0,
            com: self.com.0,
            inertia: self.inertia.map(|i| i.0),
        }
    }

    /// The validated arm and its elbow.
    pub fn validate(&self, src: &Source) -> Result<(TwoLinkArm<f64>, Elbow), ScenarioError> {
        Ok((build_arm(src, "plant", self.params())?, self.elbow))
    }
}
