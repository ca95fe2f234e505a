//! `[plant]`: the paper's two-link arm.

use std::path::{Path, PathBuf};

use sac_plant::{ArmParams, Elbow, TwoLinkArm};
use serde::Deserialize;

use super::{Bounds, ScenarioError, Source, param_error};
use crate::limits::{MAX_GRAVITY, MAX_INERTIA, MAX_LENGTH_M, MAX_MASS_KG};
use crate::log::{MAX_AXES, MAX_JOINTS};
use crate::robot::urdf::{UrdfError, UrdfOptions, UrdfRobot};
use crate::source::{FileKind, Fixed, ReadFile, Upto, read_robot_file, shown};

/// A base-frame position axis of a URDF robot's tip: `"x"`, `"y"` or `"z"`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum TaskAxis {
    /// The base frame's x.
    X,
    /// The base frame's y.
    Y,
    /// The base frame's z.
    Z,
}

impl TaskAxis {
    /// The coordinate's index (x 0, y 1, z 2).
    pub fn index(self) -> usize {
        self as usize
    }

    /// The name in files and CSV headers.
    pub fn name(self) -> &'static str {
        match self {
            TaskAxis::X => "x",
            TaskAxis::Y => "y",
            TaskAxis::Z => "z",
        }
    }
}

/// `[plant]`: either the paper's two-link arm (`mass`, `length`, `com`, optional `inertia`,
/// `elbow`) or a URDF robot (`urdf`, `tip_link`, `task_axes`, optional `base_link`,
/// `tip_offset`, `gravity`, `q0`). The keys of one form are errors in the other.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantSection {
    /// Link masses \[kg\].
    pub mass: Option<Fixed<2>>,
    /// Link lengths \[m\].
    pub length: Option<Fixed<2>>,
    /// Joint-to-centre-of-mass distances \[m\].
    pub com: Option<Fixed<2>>,
    /// Optional link inertias \[kg m²\]; default m l² / 12.
    pub inertia: Option<Fixed<2>>,
    /// The elbow sign at the start: `"positive"` or `"negative"`.
    pub elbow: Option<Elbow>,
    /// A URDF file, relative to the scenario file.
    pub urdf: Option<String>,
    /// Optional: the URDF link the chain starts from (default: the URDF's root link).
    pub base_link: Option<String>,
    /// The end-effector's link.
    pub tip_link: Option<String>,
    /// Optional: the end-effector point in `tip_link`'s frame \[m\] (default zeros).
    pub tip_offset: Option<Fixed<3>>,
    /// The base-frame position axes that form the task space (2 or 3 of "x", "y", "z").
    pub task_axes: Option<Vec<TaskAxis>>,
    /// Optional: gravity in the base frame \[m/s²\] (default zeros).
    pub gravity: Option<Fixed<3>>,
    /// Optional: the start configuration, or the seed of the solver that puts the tip on the
    /// path's start (one value per joint; default zeros).
    pub q0: Option<Upto<MAX_JOINTS>>,
    /// Optional, either form: viscous damping per joint \[N·m·s/rad\] (a URDF robot's default:
    /// its `<dynamics damping>`; else 0).
    pub damping: Option<Upto<MAX_JOINTS>>,
    /// Optional, either form: Coulomb friction per joint \[N·m\] (a URDF robot's default: its
    /// `<dynamics friction>`; else 0).
    pub friction: Option<Upto<MAX_JOINTS>>,
    /// Optional, either form: the Coulomb term's smoothing speed v_s per joint \[rad/s\]
    /// (default [`super::joints::DEFAULT_FRICTION_VELOCITY`]).
    pub friction_velocity: Option<Upto<MAX_JOINTS>>,
    /// Optional, either form: rotor inertia through the gears per joint \[kg·m²\] (default 0).
    pub armature: Option<Upto<MAX_JOINTS>>,
    /// Optional, a URDF robot: `"urdf"` (default: the URDF's `<limit>` position ranges, effort
    /// and velocity limits apply) or `"off"` (none of them).
    pub joint_limits: Option<JointLimits>,
}

/// `[plant] joint_limits`: whether a URDF robot's `<limit>`s apply.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum JointLimits {
    /// The URDF's position ranges (as stops), effort limits (the actuator's clamp and the
    /// controllers' torque limit) and velocity limits (counted).
    #[default]
    Urdf,
    /// None of them.
    Off,
}

/// A URDF robot as `[plant]` describes it, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfPlant {
    /// The URDF file as resolved.
    pub file: PathBuf,
    /// The chain it holds.
    pub robot: UrdfRobot,
    /// The task axes (indices of the tip's base-frame coordinates) and their names.
    pub axes: Vec<TaskAxis>,
    /// Gravity in the base frame \[m/s²\].
    pub gravity: [f64; 3],
    /// The start configuration or the solver's seed, one per joint.
    pub q0: Vec<f64>,
}

/// Checks arm parameters against the harness's bounds, naming `section`'s keys (`[plant]`).
pub fn check_arm(src: &Source, section: &str, p: &ArmParams<f64>) -> Result<(), ScenarioError> {
    check_arm_from(src, &|_| section, p)
}

/// [`check_arm`] for parameters written in more than one section: `origin(key)` is the section
/// whose value of `key` (`mass`, `length`, `com`, `inertia`) `p` holds — `[faults.plant]` where
/// it overrides `[plant]`. An error about two keys is on the line of the one the simulated arm
/// changes and names the other's line.
pub fn check_arm_from<'s>(
    src: &Source,
    origin: &dyn Fn(&str) -> &'s str,
    p: &ArmParams<f64>,
) -> Result<(), ScenarioError> {
    Bounds::positive(MAX_MASS_KG, "kg").check(src, origin("mass"), "mass", &p.mass)?;
    Bounds::positive(MAX_LENGTH_M, "m").check(src, origin("length"), "length", &p.length)?;
    Bounds::non_negative(MAX_LENGTH_M, "m").check(src, origin("com"), "com", &p.com)?;
    for (i, (c, l)) in p.com.iter().zip(p.length).enumerate() {
        if *c > l {
            let (com, length) = (origin("com"), origin("length"));
            let message = format!(
                "link {}'s centre of mass at {c} m ({}) is beyond its length of {l} m ({})",
                i + 1,
                src.key_line(com, "com"),
                src.key_line(length, "length"),
            );
            // A `[faults.plant]` length over `[plant]`'s com is the override's fault.
            return Err(if com == length || com == "faults.plant" {
                src.error(com, "com", message)
            } else {
                src.error(length, "length", message)
            });
        }
    }
    if let Some(i) = p.inertia {
        Bounds::non_negative(MAX_INERTIA, "kg m²").check(src, origin("inertia"), "inertia", &i)?;
    }
    Ok(())
}

/// Builds a validated arm from `p`, errors naming `section`'s keys.
pub fn build_arm(
    src: &Source,
    section: &str,
    p: ArmParams<f64>,
) -> Result<TwoLinkArm<f64>, ScenarioError> {
    build_arm_from(src, &|_| section, p)
}

/// [`build_arm`] for parameters written in more than one section ([`check_arm_from`]).
pub fn build_arm_from<'s>(
    src: &Source,
    origin: &dyn Fn(&str) -> &'s str,
    p: ArmParams<f64>,
) -> Result<TwoLinkArm<f64>, ScenarioError> {
    check_arm_from(src, origin, &p)?;
    TwoLinkArm::new(p).map_err(|e| param_error(src, origin(e.field()), e))
}

impl PlantSection {
    /// `true` for a URDF robot.
    pub fn is_urdf(&self) -> bool {
        self.urdf.is_some()
    }

    /// The keys present of one form, to refuse them in the other.
    fn paper_keys(&self) -> [(&'static str, bool); 5] {
        [
            ("mass", self.mass.is_some()),
            ("length", self.length.is_some()),
            ("com", self.com.is_some()),
            ("inertia", self.inertia.is_some()),
            ("elbow", self.elbow.is_some()),
        ]
    }

    fn urdf_keys(&self) -> [(&'static str, bool); 8] {
        [
            ("urdf", self.urdf.is_some()),
            ("joint_limits", self.joint_limits.is_some()),
            ("base_link", self.base_link.is_some()),
            ("tip_link", self.tip_link.is_some()),
            ("tip_offset", self.tip_offset.is_some()),
            ("task_axes", self.task_axes.is_some()),
            ("gravity", self.gravity.is_some()),
            ("q0", self.q0.is_some()),
        ]
    }

    /// The arm's parameters as written (zeros for keys not given: [`validate`](Self::validate)
    /// refuses those first).
    pub fn params(&self) -> ArmParams<f64> {
        let or_zero = |v: Option<Fixed<2>>| v.map_or([0.0; 2], |v| v.0);
        ArmParams {
            mass: or_zero(self.mass),
            length: or_zero(self.length),
            com: or_zero(self.com),
            inertia: self.inertia.map(|i| i.0),
        }
    }

    /// The validated paper arm and its elbow.
    pub fn validate(&self, src: &Source) -> Result<(TwoLinkArm<f64>, Elbow), ScenarioError> {
        let sec = "plant";
        if let Some((key, _)) = self.urdf_keys().into_iter().find(|(_, present)| *present) {
            return Err(src.error(
                sec,
                key,
                "is a key of a URDF robot; with `mass`, `length`, `com` and `elbow` the plant is the paper's two-link arm",
            ));
        }
        for (key, present) in self.paper_keys() {
            if !present && key != "inertia" {
                return Err(src.error(
                    sec,
                    key,
                    format!("missing: the two-link arm needs `{key}` (or give a `urdf` robot)"),
                ));
            }
        }
        let elbow = self.elbow.unwrap_or(Elbow::Positive);
        Ok((build_arm(src, sec, self.params())?, elbow))
    }

    /// The validated URDF robot: its file (relative to the scenario file `scenario`) read and
    /// parsed, its chain from `base_link` to `tip_link`, the task axes, gravity and `q0`.
    pub fn validate_urdf(&self, src: &Source, scenario: &Path) -> Result<UrdfPlant, ScenarioError> {
        self.validate_urdf_with(src, scenario, &read_robot_file)
    }

    /// The robot file `urdf` names, found beside the scenario file `scenario` (path components
    /// joined as they are: a directory whose name is not UTF-8 works).
    pub fn urdf_path(&self, scenario: &Path) -> Option<PathBuf> {
        let name = self.urdf.as_ref()?;
        Some(scenario.parent().unwrap_or(Path::new("")).join(name))
    }

    /// [`validate_urdf`](Self::validate_urdf) with the URDF file read by `read` (the browser,
    /// which has no files, reads the robots it embeds).
    pub fn validate_urdf_with(
        &self,
        src: &Source,
        scenario: &Path,
        read: ReadFile,
    ) -> Result<UrdfPlant, ScenarioError> {
        let sec = "plant";
        if let Some((key, _)) = self.paper_keys().into_iter().find(|(_, present)| *present) {
            return Err(src.error(
                sec,
                key,
                "is a key of the paper's two-link arm; a `urdf` robot has its masses and lengths in its URDF file",
            ));
        }
        let name = self.urdf.clone().unwrap_or_default();
        let file = self.urdf_path(scenario).unwrap_or_default();
        let tip_link = self.tip_link.clone().ok_or_else(|| {
            src.error(
                sec,
                "urdf",
                "a URDF robot needs `tip_link`, the end-effector's link",
            )
        })?;
        let axes = self.task_axes.clone().ok_or_else(|| {
            src.error(
                sec,
                "urdf",
                "a URDF robot needs `task_axes`, e.g. [\"x\", \"y\"]",
            )
        })?;
        if !(2..=MAX_AXES).contains(&axes.len()) {
            return Err(src.error(
                sec,
                "task_axes",
                format!(
                    "has {} axes; a path needs 2 or 3 of \"x\", \"y\", \"z\"",
                    axes.len()
                ),
            ));
        }
        for (i, a) in axes.iter().enumerate() {
            if axes.iter().skip(i + 1).any(|b| b == a) {
                return Err(src.error(sec, "task_axes", format!("\"{}\" is repeated", a.name())));
            }
        }
        let tip_offset = self.tip_offset.map_or([0.0; 3], |t| t.0);
        Bounds::closed(-MAX_LENGTH_M, MAX_LENGTH_M, "m").check(
            src,
            sec,
            "tip_offset",
            &tip_offset,
        )?;
        let gravity = self.gravity.map_or([0.0; 3], |g| g.0);
        Bounds::closed(-MAX_GRAVITY, MAX_GRAVITY, "m/s²").check(src, sec, "gravity", &gravity)?;
        let urdf = read(&file).map_err(|mut e| {
            e.kind = FileKind::Robot;
            e.message = format!(
                "{} (the robot file of `[plant] urdf = {:?}`, {})",
                e.message,
                shown(&name),
                src.place(sec, "urdf")
            );
            e
        })?;
        let options = UrdfOptions {
            base_link: self.base_link.clone(),
            tip_link,
            tip_offset,
        };
        let robot =
            UrdfRobot::parse(&urdf.text, &options).map_err(|e| urdf_error(src, &urdf.file, e))?;
        if robot.dof() < axes.len() {
            return Err(src.error(
                sec,
                "task_axes",
                format!(
                    "robot `{}` has {} moving joint(s) and cannot track {} task axes: a tip moves along at most as many independent directions as it has joints",
                    shown(&robot.name),
                    robot.dof(),
                    axes.len()
                ),
            ));
        }
        let q0 = self
            .q0
            .map_or_else(|| vec![0.0; robot.dof()], |q| q.as_slice().to_vec());
        if q0.len() != robot.dof() {
            return Err(src.error(
                sec,
                "q0",
                format!(
                    "has {} values; robot `{}` has {} joints",
                    q0.len(),
                    shown(&robot.name),
                    robot.dof()
                ),
            ));
        }
        Bounds::closed(-1e3, 1e3, "rad").check(src, sec, "q0", &q0)?;
        Ok(UrdfPlant {
            file,
            robot,
            axes,
            gravity,
            q0,
        })
    }
}

/// A URDF fault: an option's is the scenario's `[plant]` key, anything else the robot file's,
/// at its line, with the scenario line that names the file.
pub fn urdf_error(src: &Source, urdf_file: &str, e: UrdfError) -> ScenarioError {
    match e.key.as_str() {
        "base_link" | "tip_link" | "tip_offset" => src.error("plant", &e.key, e.message),
        "gravity" => src.error("plant", "gravity", e.message),
        _ => ScenarioError {
            kind: FileKind::Robot,
            file: urdf_file.to_string(),
            line: e.line,
            key: Some(e.key.clone()),
            message: format!(
                "`{}`: {} (the robot of `[plant] urdf`, {})",
                shown(&e.key),
                e.message,
                src.place("plant", "urdf")
            ),
        },
    }
}
