//! Validation: the loaded chain checked as a [`SerialChain`], each fault reported against the
//! URDF element it comes from (`joint[name]`, `link[name].inertial.…`) and its line.

use sac_plant::{ChainError, ChainErrorKind, ChainSpec, Joint, SerialChain};

use crate::source::shown;

use super::lines::Lines;
use super::{MAX_DOF, UrdfError, UrdfRobot};

impl UrdfRobot {
    /// The number of moving joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The validated chain of `N` = [`dof`](Self::dof) joints in the gravity field `gravity`
    /// \[m/s², base frame\], no tip payload. Another `N` is a `dof` error.
    pub fn chain<const N: usize>(
        &self,
        gravity: [f64; 3],
    ) -> Result<SerialChain<f64, N>, UrdfError> {
        self.chain_located(gravity, None)
    }

    fn chain_located<const N: usize>(
        &self,
        gravity: [f64; 3],
        lines: Option<&Lines>,
    ) -> Result<SerialChain<f64, N>, UrdfError> {
        let joints =
            <[Joint<f64>; N]>::try_from(self.joints.as_slice()).map_err(|_| UrdfError {
                line: None,
                key: "dof".into(),
                message: format!(
                    "robot `{}` has {} moving joints, not {N}",
                    shown(&self.name),
                    self.dof()
                ),
            })?;
        let spec = ChainSpec {
            gravity,
            ..ChainSpec::new(joints, self.tip)
        };
        SerialChain::new(spec).map_err(|e| self.chain_error(&e, lines))
    }

    /// Builds the chain for the robot's own number of joints (the harness's range).
    pub(super) fn validate(&self, lines: Option<&Lines>) -> Result<(), UrdfError> {
        let g = [0.0; 3];
        match self.dof() {
            1 => self.chain_located::<1>(g, lines).map(drop),
            2 => self.chain_located::<2>(g, lines).map(drop),
            3 => self.chain_located::<3>(g, lines).map(drop),
            4 => self.chain_located::<4>(g, lines).map(drop),
            5 => self.chain_located::<5>(g, lines).map(drop),
            6 => self.chain_located::<6>(g, lines).map(drop),
            7 => self.chain_located::<7>(g, lines).map(drop),
            n => Err(UrdfError {
                line: None,
                key: "dof".into(),
                message: format!(
                    "{n} moving joints: robots of 1 to {MAX_DOF} moving joints can be loaded"
                ),
            }),
        }
    }

    /// A [`ChainError`] named by the URDF element it comes from.
    fn chain_error(&self, e: &ChainError, lines: Option<&Lines>) -> UrdfError {
        use ChainErrorKind::{NotPositiveDefinite, Param, TriangleInequality, ZeroAxis};
        use sac_scalar::ParamErrorKind::{Negative, NonFinite, NonPositive};
        let (key, subject) = match e.joint {
            Some(i) => {
                let joint = self.joint_names.get(i).map_or("?", String::as_str);
                let link = self.link_names.get(i).map_or("?", String::as_str);
                let key = match e.field {
                    "origin.xyz" | "origin.rpy" | "axis" => format!("joint[{joint}].{}", e.field),
                    "link.mass" => format!("link[{link}].inertial.mass"),
                    "link.com.xyz" => format!("link[{link}].inertial.origin.xyz"),
                    "link.com.rpy" => format!("link[{link}].inertial.origin.rpy"),
                    "link.inertia" => format!("link[{link}].inertial.inertia"),
                    _ => format!("joint[{joint}]"),
                };
                let merged = self
                    .merged_links
                    .get(i)
                    .filter(|m| !m.is_empty() && e.field.starts_with("link"))
                    .map(|m| {
                        let names: Vec<String> = m.iter().map(|n| format!("`{n}`")).collect();
                        format!(" (after merging the fixed link(s) {})", names.join(", "))
                    })
                    .unwrap_or_default();
                let mass = self.joints.get(i).map_or(f64::NAN, |j| j.link.mass);
                (key, Some((mass, merged)))
            }
            None => {
                let key = match e.field {
                    "tip" => "tip_offset",
                    other => other,
                };
                (key.to_string(), None)
            }
        };
        let what = match e.kind {
            Param(NonFinite) => "must be finite (got NaN or infinity)".to_string(),
            Param(NonPositive) => match &subject {
                Some((mass, _)) if e.field == "link.mass" => format!(
                    "the mass must be greater than zero (got {mass}; a link without `<inertial>` has mass 0)"
                ),
                _ => "must be greater than zero".to_string(),
            },
            Param(Negative) => "must not be negative".to_string(),
            ZeroAxis => "the axis must be a non-zero vector".to_string(),
            NotPositiveDefinite => "the inertia matrix is not positive definite".to_string(),
            TriangleInequality => "the principal moments of inertia violate the triangle inequality: one exceeds the sum of the other two".to_string(),
            _ => e.to_string(),
        };
        let merged = subject.map(|(_, m)| m).unwrap_or_default();
        UrdfError {
            line: lines.and_then(|l| l.of(&key)),
            key,
            message: format!("{what}{merged}"),
        }
    }
}
