//! A serial robot loaded from URDF text: the chain of joints from a base link to a tip link, as a
//! [`SerialChain`] of `sac-plant`.
//!
//! The text is parsed by the `urdf-rs` crate; [`UrdfRobot::parse`] then picks the chain, merges
//! its fixed joints, validates it and names the URDF element of every fault ([`UrdfError`]).
//!
//! # What is read
//!
//! * The **chain**: the unique path of joints from the root to [`UrdfOptions::tip_link`]. The
//!   root is [`UrdfOptions::base_link`] when given, otherwise the URDF's root link (the one link
//!   that is no joint's child). Links and joints off that path — other branches of the tree, and
//!   links beyond the tip link — are ignored, their masses included.
//! * **Joints** on the path: `revolute` and `continuous` become revolute joints, `prismatic`
//!   prismatic ones, each with its `<origin xyz rpy>` and `<axis xyz>` (URDF's default axis
//!   (1, 0, 0) when absent). `fixed` joints are merged away (below). `floating`, `planar` and
//!   `spherical` joints on the path are errors. At least 1 and at most [`MAX_DOF`] moving joints.
//! * **Inertials** of the moving links: `<mass>`, `<inertia>` (about the centre of mass, in the
//!   frame of `<inertial><origin rpy>`) and the centre of mass `<inertial><origin xyz>`, passed to
//!   [`Link`] as they are (its centre-of-mass [`Origin`] has the same convention). A link without
//!   `<inertial>` has URDF's default mass 0, which is an error unless fixed links give it mass.
//!   The links before the first moving joint (the root among them) are part of the base: their
//!   inertials are not used.
//!
//! * **Limits and dynamics** of the moving joints: `<limit lower upper effort velocity>` and
//!   `<dynamics damping friction>`, as [`JointSpec`] says (the scenario decides what applies).
//!
//! # Fixed joints
//!
//! A fixed joint's child link is rigidly attached to the nearest moving link before it (or to
//! the base). Its transform composes into the origin of the next moving joint, or into the tip
//! point when it comes after the last moving joint; fixed joints before the first moving joint
//! compose into that joint's origin. Its inertial merges into the moving link it is attached to:
//! the masses add, the centre of mass is the mass-weighted mean, and the inertias, rotated into
//! the moving link's axes, add about the common centre of mass by the parallel-axis theorem
//! I = Σ_b [R_b I_b R_bᵀ + m_b (|d_b|² E − d_b d_bᵀ)], d_b = c_b − c (a merged link's inertia is
//! then given in the link's own axes, `com.rpy` = 0). The tip point is
//! [`UrdfOptions::tip_offset`] in the tip link's frame, carried through those fixed joints into
//! the last moving link's frame.
//!
//! # Validation
//!
//! After merging, the chain is validated by [`SerialChain::new`] — every number finite, each
//! axis non-zero, each moving link's mass > 0, each inertia positive definite with principal
//! moments satisfying the triangle inequality (to [`SerialChain::TRIANGLE_TOLERANCE`]) — and its
//! faults are reported against the URDF: joint `i` becomes `joint[name]`, its link's fields
//! `link[name].inertial.…`. Before that, each URDF value used is checked finite and within the
//! harness's bounds ([`crate::limits`]: lengths, masses, inertias), fixed links' masses ≥ 0, the
//! link and joint names unique, every joint's parent and child existing and no link the child of
//! two joints (URDF is a tree: a closed loop cannot be written).
//!
//! # Bounds
//!
//! A robot file is read like a scenario file (a regular file of at most 1 MiB of UTF-8) and
//! scanned before it is parsed: at most [`MAX_XML_DEPTH`] levels of nesting,
//! [`MAX_XML_ELEMENTS`] elements, [`MAX_ATTRIBUTE_BYTES`] bytes an attribute value and
//! [`MAX_NAME_BYTES`] a name; one `<robot>` root and no `<!DOCTYPE>`; every numeric attribute
//! `urdf-rs` reads exactly its count of numbers. The scan's time and memory are linear in the
//! file and its stack depth constant, so `urdf-rs`'s tree (whose recursion follows the nesting)
//! is only ever built for a bounded document. Measured with the release `sac-sim` on the 2-core
//! development machine (`/usr/bin/time`, a 1 ms run of planar3 with 1 MiB files of the largest
//! accepted shapes): 19 995 elements, 0.06 s and 30 MB peak memory in all (11.7 MB for the
//! shipped planar3); 19 987 elements nested 31 deep, the same; 250 attributes of 4 096 bytes,
//! 0.03 s and 12 MB. A file of 60 000 nested elements, which once overflowed the stack, is
//! refused in under 10 ms at the line where the nesting passes the limit.
//!
//! # What is ignored
//!
//! Visual and collision geometry, materials, a `<limit>`'s `acceleration`, `deceleration` and
//! `jerk`, `<calibration>`,
//! `<mimic>` (each joint is independent), `<safety_controller>`, `<transmission>`, `<gazebo>`
//! and any other extension, and branches off the path.
//!
//! ```
//! use sac_sim::robot::urdf::{UrdfOptions, UrdfRobot};
//!
//! let text = r#"<robot name="pendulum">
//!   <link name="base"/>
//!   <link name="rod">
//!     <inertial>
//!       <origin xyz="0.5 0 0"/>
//!       <mass value="1"/>
//!       <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0834" iyz="0" izz="0.0834"/>
//!     </inertial>
//!   </link>
//!   <joint name="hinge" type="continuous">
//!     <parent link="base"/> <child link="rod"/> <axis xyz="0 1 0"/>
//!   </joint>
//! </robot>"#;
//! let options = UrdfOptions { tip_offset: [1.0, 0.0, 0.0], ..UrdfOptions::new("rod") };
//! let robot = UrdfRobot::parse(text, &options).unwrap();
//! assert_eq!(robot.joint_names, ["hinge"]);
//! let chain = robot.chain::<1>([0.0, 0.0, -9.81]).unwrap();
//! let q = nalgebra::SVector::<f64, 1>::new(0.0);
//! assert!((chain.gravity_torque(&q).x + 9.81 * 0.5).abs() < 1e-12);
//!
//! // A fault names the URDF element and its line.
//! let err = UrdfRobot::parse(&text.replace(r#"value="1""#, r#"value="-1""#), &options).unwrap_err();
//! assert_eq!((err.key.as_str(), err.line), ("link[rod].inertial.mass", Some(6)));
//! ```

use std::collections::HashMap;
use std::fmt;

use nalgebra::{Matrix3, Vector3};
use sac_plant::rigid::MassProperties;
use sac_plant::{ChainError, ChainErrorKind, ChainSpec, Inertia, Joint, Link, Origin, SerialChain};
use urdf_rs::JointType;

use crate::limits::{MAX_INERTIA, MAX_LENGTH_M, MAX_MASS_KG, MAX_SPEED, MAX_TORQUE_NM};
use crate::source::shown;

/// The most moving joints a robot may have: the harness runs chains of 1 to 7 joints.
pub const MAX_DOF: usize = 7;

/// The robots shipped in the crate's `robots/` directory, by name: `planar3` (a redundant
/// three-link planar arm), `puma560` (the first three joints of the PUMA 560) and `panda` (the
/// 7-joint Franka Emika Panda). Each file cites its source at its top.
pub const SHIPPED: [(&str, &str); 3] = [
    ("planar3", include_str!("../../robots/planar3.urdf")),
    ("puma560", include_str!("../../robots/puma560.urdf")),
    ("panda", include_str!("../../robots/panda.urdf")),
];

/// The URDF text of the shipped robot `name` (see [`SHIPPED`]).
pub fn shipped(name: &str) -> Option<&'static str> {
    SHIPPED
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

/// Which chain of a URDF tree to load.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfOptions {
    /// The link the chain starts from (its frame is the base frame); `None`: the URDF's root
    /// link.
    pub base_link: Option<String>,
    /// The link whose point [`tip_offset`](Self::tip_offset) is the end-effector.
    pub tip_link: String,
    /// The end-effector in the tip link's frame \[m\].
    pub tip_offset: [f64; 3],
}

impl UrdfOptions {
    /// The chain from the URDF's root link to `tip_link`, with the tip at the tip link's origin.
    pub fn new(tip_link: impl Into<String>) -> Self {
        Self {
            base_link: None,
            tip_link: tip_link.into(),
            tip_offset: [0.0; 3],
        }
    }
}

/// A serial chain read from URDF: its moving joints, fixed joints merged (see the
/// [module](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfRobot {
    /// The `<robot name>`.
    pub name: String,
    /// The base link: the chain's base frame.
    pub base_link: String,
    /// The moving joints' names, from the base outwards.
    pub joint_names: Vec<String>,
    /// The moving links, one per joint: joint i's child link.
    pub link_names: Vec<String>,
    /// For each moving link, the links rigidly attached to it by fixed joints on the path and
    /// merged into it, in path order (mostly empty).
    pub merged_links: Vec<Vec<String>>,
    /// The joints, ready for [`ChainSpec`]: origins composed through fixed joints, inertials
    /// merged.
    pub joints: Vec<Joint<f64>>,
    /// The tip point in the last moving link's frame \[m\].
    pub tip: [f64; 3],
    /// Each moving joint's `<limit>` and `<dynamics>` (see [`JointSpec`]).
    pub specs: Vec<JointSpec>,
}

/// What a moving joint's `<limit>` and `<dynamics>` say, as the harness uses them: a position
/// range only for a `revolute` or `prismatic` joint whose `lower < upper` (URDF's defaults of 0
/// for both would lock the joint: a joint that does not move is `fixed`); an effort or velocity
/// limit only where it is > 0; damping and friction 0 where `<dynamics>` is absent. In the
/// joint's units (rad or m, N·m or N, rad/s or m/s, N·m·s/rad or N·s/m).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointSpec {
    /// `[lower, upper]`, if the joint has a range.
    pub range: Option<[f64; 2]>,
    /// The effort limit, if any.
    pub effort: Option<f64>,
    /// The velocity limit, if any.
    pub velocity: Option<f64>,
    /// `<dynamics damping>`.
    pub damping: f64,
    /// `<dynamics friction>` (Coulomb).
    pub friction: f64,
}

/// A URDF that cannot be loaded: which element, attribute or option is wrong, where, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UrdfError {
    /// The 1-based line of the offending element in the URDF text, when it is in the text.
    pub line: Option<usize>,
    /// What is wrong, spelled as a path: `link[NAME].inertial.mass`,
    /// `link[NAME].inertial.inertia`, `link[NAME].inertial.origin.xyz`, `joint[NAME].origin.rpy`,
    /// `joint[NAME].axis`, `joint[NAME].type`, `joint[NAME].child`, `link[NAME]`, `robot` (the
    /// document: malformed XML, a missing required element), an option (`base_link`,
    /// `tip_link`, `tip_offset`), or an argument of [`UrdfRobot::chain`] (`dof`, `gravity`).
    pub key: String,
    /// What is wrong with it.
    pub message: String,
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "line {line}, `{}`: {}", self.key, self.message),
            None => write!(f, "`{}`: {}", self.key, self.message),
        }
    }
}

impl std::error::Error for UrdfError {}

impl UrdfRobot {
    /// Reads the chain `options` selects from the URDF `text`, merges its fixed joints and
    /// validates it (see the [module](self)); every fault is located ([`UrdfError`]).
    pub fn parse(text: &str, options: &UrdfOptions) -> Result<UrdfRobot, UrdfError> {
        let lines = Lines::scan(text)?;
        let document = urdf_rs::read_from_string(text).map_err(|e| {
            let message = e.to_string();
            UrdfError {
                line: parser_line(&message),
                key: "robot".into(),
                message: format!("not a valid URDF document: {message}"),
            }
        })?;
        let robot = Loader {
            lines: &lines,
            document: &document,
        }
        .load(options)?;
        robot.validate(Some(&lines))?;
        Ok(robot)
    }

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
    fn validate(&self, lines: Option<&Lines>) -> Result<(), UrdfError> {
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
        use ChainErrorKind::*;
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
            NonFinite => "must be finite (got NaN or infinity)".to_string(),
            NonPositive => match &subject {
                Some((mass, _)) if e.field == "link.mass" => format!(
                    "the mass must be greater than zero (got {mass}; a link without `<inertial>` has mass 0)"
                ),
                _ => "must be greater than zero".to_string(),
            },
            Negative => "must not be negative".to_string(),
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

/// The line a parser message of the form `... Line: N, ...` names.
fn parser_line(message: &str) -> Option<usize> {
    let (_, after) = message.split_once("Line: ")?;
    let digits: String = after.chars().take_while(char::is_ascii_digit).collect();
    digits.parse().ok()
}

/// A rigid transform: a frame's rotation and origin in its parent frame.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pose {
    rot: Matrix3<f64>,
    pos: Vector3<f64>,
}

impl Pose {
    fn identity() -> Self {
        Self {
            rot: Matrix3::identity(),
            pos: Vector3::zeros(),
        }
    }

    fn of(origin: &urdf_rs::Pose) -> Self {
        Self {
            rot: Origin::new(*origin.xyz, *origin.rpy).rotation(),
            pos: Vector3::from(*origin.xyz),
        }
    }

    /// This pose followed by `child` (a pose given in this pose's frame).
    fn then(&self, child: &Pose) -> Self {
        Self {
            rot: self.rot * child.rot,
            pos: self.pos + self.rot * child.pos,
        }
    }

    fn origin(&self) -> Origin<f64> {
        Origin::new(self.pos.into(), rpy_of(&self.rot))
    }
}

/// Roll, pitch, yaw of a rotation R = Rz(yaw) Ry(pitch) Rx(roll). Yaw comes from R's first
/// column; pitch and roll from Rz(yaw)ᵀ R = Ry(pitch) Rx(roll), whose second row is
/// (0, cos roll, −sin roll) and whose first column is (cos pitch, 0, −sin pitch). Near pitch =
/// ±90° yaw is ill-conditioned, but the roll computed after it absorbs its error, so the
/// rotation is reproduced to rounding everywhere.
fn rpy_of(r: &Matrix3<f64>) -> [f64; 3] {
    let yaw = r.m21.atan2(r.m11);
    let (sy, cy) = yaw.sin_cos();
    let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
    let rest = rz.transpose() * r;
    let pitch = (-rest.m31).atan2(rest.m11);
    let roll = (-rest.m23).atan2(rest.m22);
    [roll, pitch, yaw]
}

/// A rigid body in a moving link's frame: mass, centre of mass, inertia about the centre of mass
/// in the link's axes.
type Body = MassProperties<f64>;

/// The bodies rigidly attached to one moving link: its own inertial and its fixed children's.
struct Attached {
    link: String,
    own: urdf_rs::Inertial,
    merged: Vec<String>,
    bodies: Vec<Body>,
}

impl Attached {
    /// The link for [`Joint`]: the URDF inertial as it is, or the merged body.
    fn link(&self) -> Result<Link<f64>, String> {
        let own = &self.own;
        let i = &own.inertia;
        if self.merged.is_empty() {
            return Ok(Link {
                mass: own.mass.value,
                com: Origin::new(*own.origin.xyz, *own.origin.rpy),
                inertia: Inertia {
                    ixx: i.ixx,
                    ixy: i.ixy,
                    ixz: i.ixz,
                    iyy: i.iyy,
                    iyz: i.iyz,
                    izz: i.izz,
                },
            });
        }
        let merged = MassProperties::merge_all(&self.bodies);
        let mass = merged.map_or(0.0, |m| m.mass);
        let Some(merged) = merged.filter(|_| mass > 0.0) else {
            return Err(format!(
                "the mass must be greater than zero (got {mass} after merging the fixed link(s) {}; a link without `<inertial>` has mass 0)",
                self.merged
                    .iter()
                    .map(|n| format!("`{n}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        };
        // Symmetric up to rounding: take the mean of the two triangles.
        let s = (merged.inertia + merged.inertia.transpose()) * 0.5;
        Ok(Link {
            mass,
            com: Origin::translation(merged.com.into()),
            inertia: Inertia {
                ixx: s.m11,
                ixy: s.m12,
                ixz: s.m13,
                iyy: s.m22,
                iyz: s.m23,
                izz: s.m33,
            },
        })
    }
}

/// The parsed document and the lines of its elements: what [`UrdfRobot::parse`] works on.
struct Loader<'a> {
    lines: &'a Lines,
    document: &'a urdf_rs::Robot,
}

impl Loader<'_> {
    fn error(&self, key: String, message: String) -> UrdfError {
        UrdfError {
            line: self.lines.of(&key),
            key,
            message,
        }
    }

    fn load(&self, options: &UrdfOptions) -> Result<UrdfRobot, UrdfError> {
        let doc = self.document;
        let mut links: HashMap<&str, &urdf_rs::Link> = HashMap::new();
        for link in &doc.links {
            if links.insert(link.name.as_str(), link).is_some() {
                let key = format!("link[{}]", link.name);
                return Err(UrdfError {
                    line: self.lines.nth(&key, 1),
                    message: format!(
                        "a second link named `{}`: link names must be unique",
                        link.name
                    ),
                    key,
                });
            }
        }
        let mut joint_names: HashMap<&str, ()> = HashMap::new();
        let mut parent_of: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
        for joint in &doc.joints {
            let name = joint.name.as_str();
            let key = format!("joint[{name}]");
            if joint_names.insert(name, ()).is_some() {
                return Err(UrdfError {
                    line: self.lines.nth(&key, 1),
                    message: format!("a second joint named `{name}`: joint names must be unique"),
                    key,
                });
            }
            for (end, link) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
                if !links.contains_key(link.as_str()) {
                    return Err(self.error(
                        format!("{key}.{end}"),
                        format!("no link named `{}`", shown(link)),
                    ));
                }
            }
            let child = joint.child.link.as_str();
            if child == joint.parent.link {
                return Err(self.error(
                    format!("{key}.child"),
                    format!(
                        "link `{}` is both the parent and the child of joint `{}`",
                        shown(child),
                        shown(name)
                    ),
                ));
            }
            if let Some(first) = parent_of.insert(child, joint) {
                return Err(self.error(
                    format!("{key}.child"),
                    format!(
                        "link `{}` is already the child of joint `{}`: a link has one parent (closed loops are not supported)",
                        shown(child),
                        shown(&first.name)
                    ),
                ));
            }
        }

        let root = match &options.base_link {
            Some(base) => {
                if !links.contains_key(base.as_str()) {
                    return Err(UrdfError {
                        line: None,
                        key: "base_link".into(),
                        message: format!(
                            "no link named `{}` in robot `{}`",
                            shown(base),
                            shown(&doc.name)
                        ),
                    });
                }
                base.clone()
            }
            None => {
                let roots: Vec<&str> = doc
                    .links
                    .iter()
                    .map(|l| l.name.as_str())
                    .filter(|n| !parent_of.contains_key(n))
                    .collect();
                match roots.as_slice() {
                    [one] => (*one).to_string(),
                    [] => {
                        return Err(self.error(
                            "robot".into(),
                            "no root link: every link is some joint's child".into(),
                        ));
                    }
                    many => {
                        return Err(self.error(
                            "robot".into(),
                            format!(
                                "{} root links ({}): name the chain's base with `base_link`",
                                many.len(),
                                many.iter()
                                    .map(|n| format!("`{n}`"))
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        ));
                    }
                }
            }
        };

        let tip = options.tip_link.as_str();
        if !links.contains_key(tip) {
            return Err(UrdfError {
                line: None,
                key: "tip_link".into(),
                message: format!(
                    "no link named `{}` in robot `{}`",
                    shown(tip),
                    shown(&doc.name)
                ),
            });
        }
        // The path, walked up from the tip: each link has at most one parent joint.
        let mut path: Vec<&urdf_rs::Joint> = Vec::new();
        let mut at = tip;
        while at != root {
            let Some(joint) = parent_of.get(at) else {
                return Err(UrdfError {
                    line: self.lines.of(&format!("link[{tip}]")),
                    key: "tip_link".into(),
                    message: format!(
                        "link `{}` is not downstream of the base link `{}`",
                        shown(tip),
                        shown(&root)
                    ),
                });
            };
            if path.len() >= doc.joints.len() {
                let key = format!("joint[{}].child", joint.name);
                return Err(self.error(
                    key,
                    format!("the joints above link `{tip}` form a closed loop"),
                ));
            }
            path.push(joint);
            at = joint.parent.link.as_str();
        }
        path.reverse();

        for joint in &path {
            let kind = match joint.joint_type {
                JointType::Floating => "floating",
                JointType::Planar => "planar",
                JointType::Spherical => "spherical",
                _ => continue,
            };
            return Err(self.error(
                format!("joint[{}].type", joint.name),
                format!(
                    "a `{kind}` joint on the chain from `{root}` to `{tip}`: only revolute, continuous, prismatic and fixed joints are supported"
                ),
            ));
        }
        let moving: Vec<&str> = path
            .iter()
            .filter(|j| j.joint_type != JointType::Fixed)
            .map(|j| j.name.as_str())
            .collect();
        if moving.is_empty() || moving.len() > MAX_DOF {
            return Err(UrdfError {
                line: self.lines.of(&format!("link[{tip}]")),
                key: "tip_link".into(),
                message: if moving.is_empty() {
                    format!(
                        "the chain from `{}` to `{}` has no moving joint: a robot needs at least one (revolute, continuous or prismatic)",
                        shown(&root),
                        shown(tip)
                    )
                } else {
                    format!(
                        "the chain from `{}` to `{}` has {} moving joints ({}): robots of more than {MAX_DOF} are not supported",
                        shown(&root),
                        shown(tip),
                        moving.len(),
                        shown(&moving.join(", "))
                    )
                },
            });
        }
        self.check_vector("tip_offset", &options.tip_offset, MAX_LENGTH_M)?;

        let mut robot = UrdfRobot {
            name: doc.name.clone(),
            base_link: root.clone(),
            joint_names: Vec::new(),
            link_names: Vec::new(),
            merged_links: Vec::new(),
            joints: Vec::new(),
            tip: options.tip_offset,
            specs: Vec::new(),
        };
        // The pose of the current link in the frame of the last moving link (or the base);
        // `None` while it is that frame itself.
        let mut since_moving: Option<Pose> = None;
        let mut attached: Option<(Attached, &urdf_rs::Joint)> = None;
        for joint in &path {
            let key = format!("joint[{}]", joint.name);
            self.check_vector(
                &format!("{key}.origin.xyz"),
                &joint.origin.xyz.0,
                MAX_LENGTH_M,
            )?;
            self.check_vector(
                &format!("{key}.origin.rpy"),
                &joint.origin.rpy.0,
                f64::INFINITY,
            )?;
            let child = links
                .get(joint.child.link.as_str())
                .copied()
                .ok_or_else(|| self.error(format!("{key}.child"), "no such link".into()))?;
            let pose = Pose::of(&joint.origin);
            if joint.joint_type == JointType::Fixed {
                let at = since_moving.map_or(pose, |p| p.then(&pose));
                since_moving = Some(at);
                if let Some((a, _)) = attached.as_mut() {
                    a.bodies.push(self.body(child, &at)?);
                    a.merged.push(child.name.clone());
                }
                continue;
            }
            self.check_vector(&format!("{key}.axis"), &joint.axis.xyz.0, f64::INFINITY)?;
            if let Some((a, j)) = attached.take() {
                self.finish(&mut robot, a, j)?;
            }
            let origin = match since_moving.take() {
                None => Origin::new(*joint.origin.xyz, *joint.origin.rpy),
                Some(p) => p.then(&pose).origin(),
            };
            let own = self.body(child, &Pose::identity())?;
            attached = Some((
                Attached {
                    link: child.name.clone(),
                    own: child.inertial.clone(),
                    merged: Vec::new(),
                    bodies: vec![own],
                },
                joint,
            ));
            let axis = *joint.axis.xyz;
            robot.joints.push(match joint.joint_type {
                JointType::Prismatic => Joint::prismatic(origin, axis, Link::default()),
                _ => Joint::revolute(origin, axis, Link::default()),
            });
        }
        if let Some((a, j)) = attached.take() {
            self.finish(&mut robot, a, j)?;
        }
        if let Some(p) = since_moving {
            robot.tip = (p.rot * Vector3::from(options.tip_offset) + p.pos).into();
        }
        Ok(robot)
    }

    /// Closes the moving link `a` of joint `joint`: its merged inertial into the last joint.
    fn finish(
        &self,
        robot: &mut UrdfRobot,
        a: Attached,
        joint: &urdf_rs::Joint,
    ) -> Result<(), UrdfError> {
        let link = a
            .link()
            .map_err(|m| self.error(format!("link[{}].inertial.mass", a.link), m))?;
        let key = format!("link[{}].inertial.mass", a.link);
        if !(link.mass <= MAX_MASS_KG) {
            return Err(self.error(
                key,
                format!(
                    "the mass {} kg exceeds the bound {MAX_MASS_KG} kg",
                    link.mass
                ),
            ));
        }
        if let Some(last) = robot.joints.last_mut() {
            last.link = link;
        }
        robot.joint_names.push(joint.name.clone());
        robot.link_names.push(a.link);
        robot.merged_links.push(a.merged);
        robot.specs.push(self.spec(joint)?);
        Ok(())
    }

    /// A moving joint's [`JointSpec`], each number finite and within the harness's bounds.
    fn spec(&self, joint: &urdf_rs::Joint) -> Result<JointSpec, UrdfError> {
        let key = format!("joint[{}]", joint.name);
        let l = &joint.limit;
        let limit = format!("{key}.limit");
        self.check_vector(&limit, &[l.lower, l.upper], MAX_LENGTH_M)?;
        self.check_vector(&limit, &[l.effort], MAX_TORQUE_NM)?;
        self.check_vector(&limit, &[l.velocity], MAX_SPEED)?;
        let ranged = matches!(joint.joint_type, JointType::Revolute | JointType::Prismatic);
        if ranged && l.lower > l.upper {
            return Err(self.error(
                limit,
                format!(
                    "lower = {} is above upper = {}: the range is empty",
                    l.lower, l.upper
                ),
            ));
        }
        let (damping, friction) = joint
            .dynamics
            .as_ref()
            .map_or((0.0, 0.0), |d| (d.damping, d.friction));
        let dynamics = format!("{key}.dynamics");
        self.check_vector(&dynamics, &[damping, friction], MAX_TORQUE_NM)?;
        if damping < 0.0 || friction < 0.0 {
            return Err(self.error(
                dynamics,
                format!("damping = {damping} and friction = {friction} must not be negative"),
            ));
        }
        let positive = |v: f64| (v > 0.0).then_some(v);
        Ok(JointSpec {
            range: (ranged && l.lower < l.upper).then_some([l.lower, l.upper]),
            effort: positive(l.effort),
            velocity: positive(l.velocity),
            damping,
            friction,
        })
    }

    /// `link`'s inertial as a body in the frame of the moving link it is attached to, `at`
    /// being `link`'s pose in that frame; its numbers checked finite and within bounds, its mass
    /// not negative.
    fn body(&self, link: &urdf_rs::Link, at: &Pose) -> Result<Body, UrdfError> {
        let key = format!("link[{}].inertial", link.name);
        let inertial = &link.inertial;
        let mass = inertial.mass.value;
        self.check_vector(&format!("{key}.mass"), &[mass], MAX_MASS_KG)?;
        if mass < 0.0 {
            return Err(self.error(
                format!("{key}.mass"),
                format!("the mass must not be negative (got {mass})"),
            ));
        }
        self.check_vector(
            &format!("{key}.origin.xyz"),
            &inertial.origin.xyz.0,
            MAX_LENGTH_M,
        )?;
        self.check_vector(
            &format!("{key}.origin.rpy"),
            &inertial.origin.rpy.0,
            f64::INFINITY,
        )?;
        let i = &inertial.inertia;
        let entries = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
        self.check_vector(&format!("{key}.inertia"), &entries, MAX_INERTIA)?;
        let local = Pose::of(&inertial.origin);
        let frame = at.then(&local);
        let matrix = Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        Ok(Body::new(
            mass,
            frame.pos,
            frame.rot * matrix * frame.rot.transpose(),
        ))
    }

    /// Every value finite and of magnitude at most `bound` (that each is a number the scan
    /// of the text has checked).
    fn check_vector(&self, key: &str, values: &[f64], bound: f64) -> Result<(), UrdfError> {
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(self.error(key.into(), format!("must be finite (got {v})")));
        }
        if let Some(v) = values.iter().find(|v| !(v.abs() <= bound)) {
            return Err(self.error(
                key.into(),
                format!("{v} exceeds the bound {bound} in magnitude"),
            ));
        }
        Ok(())
    }
}

/// The lines of the URDF's elements by key: `robot`, `link[NAME]`, `joint[NAME]`,
/// `material[NAME]`, and their descendants `link[NAME].inertial.mass`, `joint[NAME].origin`, …
/// (every occurrence, in order).
///
/// `urdf-rs` keeps no positions, so the text is scanned here: tags are read with their
/// attributes (either quote style, any whitespace), comments, CDATA and processing instructions
/// are skipped, and only the `<link>`, `<joint>` and `<material>` elements that are children of
/// `<robot>` are keyed (a `<transmission>`'s `<joint>` is not).
///
/// The scan is also the robot file's gate, before `urdf-rs` builds its tree (whose depth its
/// recursion follows): it keeps a stack of open elements only, so its time and memory are linear
/// in the text and its own stack depth is constant, and it refuses
///
/// * elements nested deeper than [`MAX_XML_DEPTH`], more than [`MAX_XML_ELEMENTS`] elements, an
///   attribute value longer than [`MAX_ATTRIBUTE_BYTES`], an element or attribute name longer
///   than [`MAX_NAME_BYTES`];
/// * a root element other than `<robot>`, a second root element, a `<!DOCTYPE>` (or any other
///   `<!…>` declaration: entities are never expanded);
/// * a numeric attribute `urdf-rs` reads (see [`NUMERIC_ATTRIBUTES`]) that is not exactly its
///   count of numbers, anywhere in a keyed element — with its element, attribute and line.
#[derive(Debug, Default)]
struct Lines {
    by_key: HashMap<String, Vec<usize>>,
}

/// The deepest nesting of XML elements a robot file may have (a URDF needs 5: robot, link,
/// visual, geometry, mesh; extensions such as `<gazebo>` a few more).
pub const MAX_XML_DEPTH: usize = 32;

/// The most XML elements a robot file may have (the shipped Panda has 180).
pub const MAX_XML_ELEMENTS: usize = 20_000;

/// The longest attribute value of a robot file \[bytes\] (mesh paths are the long ones).
pub const MAX_ATTRIBUTE_BYTES: usize = 4_096;

/// The longest element or attribute name of a robot file, and the longest `name` attribute of a
/// link, joint or material \[bytes\].
pub const MAX_NAME_BYTES: usize = 256;

/// Elements deeper than this are not keyed (no URDF value `urdf-rs` reads is deeper), so that a
/// key's length does not grow with the nesting.
const KEYED_DEPTH: usize = 6;

/// The attributes `urdf-rs` reads as numbers, by element: (element, attribute, how many numbers).
pub const NUMERIC_ATTRIBUTES: [(&str, &str, usize); 32] = [
    ("origin", "xyz", 3),
    ("origin", "rpy", 3),
    ("axis", "xyz", 3),
    ("mass", "value", 1),
    ("inertia", "ixx", 1),
    ("inertia", "ixy", 1),
    ("inertia", "ixz", 1),
    ("inertia", "iyy", 1),
    ("inertia", "iyz", 1),
    ("inertia", "izz", 1),
    ("limit", "lower", 1),
    ("limit", "upper", 1),
    ("limit", "effort", 1),
    ("limit", "velocity", 1),
    ("dynamics", "damping", 1),
    ("dynamics", "friction", 1),
    ("box", "size", 3),
    ("cylinder", "radius", 1),
    ("cylinder", "length", 1),
    ("capsule", "radius", 1),
    ("capsule", "length", 1),
    ("sphere", "radius", 1),
    ("mesh", "scale", 3),
    ("color", "rgba", 4),
    ("calibration", "rising", 1),
    ("calibration", "falling", 1),
    ("mimic", "multiplier", 1),
    ("mimic", "offset", 1),
    ("safety_controller", "soft_lower_limit", 1),
    ("safety_controller", "soft_upper_limit", 1),
    ("safety_controller", "k_position", 1),
    ("safety_controller", "k_velocity", 1),
];

impl Lines {
    fn scan(text: &str) -> Result<Self, UrdfError> {
        const SKIPPED: [(&str, &str); 3] = [("<!--", "-->"), ("<![CDATA[", "]]>"), ("<?", "?>")];
        let fail = |line: usize, key: &str, message: String| UrdfError {
            line: Some(line),
            key: key.into(),
            message,
        };
        let mut by_key: HashMap<String, Vec<usize>> = HashMap::new();
        // The key of each open element (`None`: not keyed).
        let mut open: Vec<Option<String>> = Vec::new();
        let mut elements = 0_usize;
        let mut root_done = false;
        let mut line = 1;
        let mut rest = text;
        while let Some(lt) = rest.find('<') {
            let Some((before, tag_on)) = rest.split_at_checked(lt) else {
                break;
            };
            line += newlines(before);
            rest = tag_on;
            if let Some((_, close)) = SKIPPED.iter().find(|(o, _)| rest.starts_with(o)) {
                let Some((skipped, after)) = rest
                    .find(close)
                    .and_then(|end| rest.split_at_checked(end + close.len()))
                else {
                    break;
                };
                line += newlines(skipped);
                rest = after;
                continue;
            }
            if rest.starts_with("<!") {
                return Err(fail(
                    line,
                    "robot",
                    "a `<!…>` declaration (such as `<!DOCTYPE>`): robot files have none, and entities are not expanded".into(),
                ));
            }
            let Some((tag, after)) = tag_end(rest).and_then(|end| rest.split_at_checked(end + 1))
            else {
                break;
            };
            let start = line;
            line += newlines(tag);
            rest = after;
            let inner = tag
                .strip_prefix('<')
                .and_then(|t| t.strip_suffix('>'))
                .unwrap_or_default();
            if inner.starts_with('/') {
                open.pop();
                root_done |= open.is_empty();
                continue;
            }
            let (body, self_closing) = match inner.strip_suffix('/') {
                Some(b) => (b, true),
                None => (inner, false),
            };
            let name_end = body.find(char::is_whitespace).unwrap_or(body.len());
            let (name, attributes) = body.split_at_checked(name_end).unwrap_or((body, ""));
            elements += 1;
            if elements > MAX_XML_ELEMENTS {
                return Err(fail(
                    start,
                    "robot",
                    format!(
                        "more than {MAX_XML_ELEMENTS} XML elements: a robot file may have at most {MAX_XML_ELEMENTS}"
                    ),
                ));
            }
            if open.len() >= MAX_XML_DEPTH {
                return Err(fail(
                    start,
                    "robot",
                    format!(
                        "elements nested more than {MAX_XML_DEPTH} deep: a robot file may nest at most {MAX_XML_DEPTH}"
                    ),
                ));
            }
            if name.len() > MAX_NAME_BYTES {
                return Err(fail(
                    start,
                    "robot",
                    format!(
                        "an element name of {} bytes (`{}`): at most {MAX_NAME_BYTES} are allowed",
                        name.len(),
                        shown(name)
                    ),
                ));
            }
            if open.is_empty() {
                if root_done {
                    return Err(fail(
                        start,
                        "robot",
                        format!(
                            "a second root element `<{}>` after `</robot>`: a robot file holds one `<robot>` element",
                            shown(name)
                        ),
                    ));
                }
                if name != "robot" {
                    return Err(fail(
                        start,
                        "robot",
                        format!(
                            "the root element is `<{}>`: a robot file's root element must be `<robot>`",
                            shown(name)
                        ),
                    ));
                }
            }
            let mut pairs = Attributes(attributes);
            let mut element_name = None;
            for (attr, value) in pairs.by_ref() {
                if attr.len() > MAX_NAME_BYTES || value.len() > MAX_ATTRIBUTE_BYTES {
                    return Err(fail(
                        start,
                        "robot",
                        format!(
                            "attribute `{}` of `<{}>` is {} bytes long: at most {} are allowed",
                            shown(attr),
                            shown(name),
                            attr.len().max(value.len()),
                            if attr.len() > MAX_NAME_BYTES {
                                MAX_NAME_BYTES
                            } else {
                                MAX_ATTRIBUTE_BYTES
                            }
                        ),
                    ));
                }
                if attr == "name" {
                    let n = unescape(value);
                    if n.len() > MAX_NAME_BYTES {
                        return Err(fail(
                            start,
                            "robot",
                            format!(
                                "the name of a `<{}>` is {} bytes long (`{}`): names may have at most {MAX_NAME_BYTES}",
                                shown(name),
                                n.len(),
                                shown(&n)
                            ),
                        ));
                    }
                    element_name = Some(n);
                }
            }
            let key = match open.as_slice() {
                [] => Some("robot".to_string()),
                [_] => match name {
                    "link" | "joint" | "material" => element_name.map(|n| format!("{name}[{n}]")),
                    _ => None,
                },
                _ if open.len() >= KEYED_DEPTH => None,
                [.., Some(parent)] => Some(format!("{parent}.{name}")),
                [.., None] => None,
            };
            if let Some(k) = &key {
                by_key.entry(k.clone()).or_default().push(start);
                check_numbers(k, name, attributes).map_err(|(key, message)| UrdfError {
                    line: Some(start),
                    key,
                    message,
                })?;
            }
            if !self_closing {
                open.push(key);
            }
        }
        Ok(Self { by_key })
    }

    /// The line of `key`'s element, or of its nearest keyed ancestor (`link[a].inertial.mass`
    /// falls back to `link[a].inertial`, then `link[a]`): `None` when none is in the text.
    fn of(&self, key: &str) -> Option<usize> {
        let mut k = key;
        loop {
            if let Some(line) = self.by_key.get(k).and_then(|l| l.first()) {
                return Some(*line);
            }
            let bracket = k.rfind(']').unwrap_or(0);
            let dot = k.rfind('.').filter(|d| *d > bracket)?;
            k = k.get(..dot)?;
        }
    }

    /// The line of the `n`-th (0-based) element keyed `key`.
    fn nth(&self, key: &str, n: usize) -> Option<usize> {
        self.by_key.get(key).and_then(|l| l.get(n)).copied()
    }
}

fn newlines(s: &str) -> usize {
    s.bytes().filter(|b| *b == b'\n').count()
}

/// The byte index of the `>` closing the tag `s` starts with (outside quoted values).
fn tag_end(s: &str) -> Option<usize> {
    let mut quote = None;
    for (i, c) in s.char_indices() {
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if c == '"' || c == '\'' => quote = Some(c),
            None if c == '>' => return Some(i),
            None => {}
        }
    }
    None
}

/// The `name="value"` pairs of a tag's attribute text (`a="1" b = '2'`), values as written
/// (not unescaped); it stops at the first pair it cannot read.
struct Attributes<'a>(&'a str);

impl<'a> Iterator for Attributes<'a> {
    type Item = (&'a str, &'a str);

    fn next(&mut self) -> Option<Self::Item> {
        let (name, after) = self.0.split_once('=')?;
        let after = after.trim_start();
        let quote = after.chars().next().filter(|c| *c == '"' || *c == '\'')?;
        let (value, after) = after.get(1..)?.split_once(quote)?;
        self.0 = after;
        Some((name.trim(), value))
    }
}

/// An attribute value with XML's five named entities replaced.
fn unescape(value: &str) -> String {
    value
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Checks the numeric attributes ([`NUMERIC_ATTRIBUTES`]) of the element `name` keyed `key`:
/// each exactly its count of numbers (as Rust's `f64` reads them; `urdf-rs` reads the same, but
/// silently drops a token that is no number from a vector). The error's key is
/// `KEY.ATTRIBUTE` for origins (`joint[j].origin.xyz`), the element's own key otherwise
/// (`joint[j].axis`, `link[l].inertial.mass`).
fn check_numbers(key: &str, name: &str, attributes: &str) -> Result<(), (String, String)> {
    for (attr, value) in Attributes(attributes) {
        let Some((_, _, count)) = NUMERIC_ATTRIBUTES
            .iter()
            .find(|(e, a, _)| *e == name && *a == attr)
        else {
            continue;
        };
        let value = unescape(value);
        let numbers = value.split_whitespace();
        let ok = if *count == 1 {
            value.trim().parse::<f64>().is_ok()
        } else {
            numbers.clone().count() == *count && numbers.clone().all(|t| t.parse::<f64>().is_ok())
        };
        if !ok {
            let at = if name == "origin" {
                format!("{key}.{attr}")
            } else {
                key.to_string()
            };
            let wanted = match count {
                1 => "a number".to_string(),
                3 => "three numbers".to_string(),
                n => format!("{n} numbers"),
            };
            return Err((
                at,
                format!(
                    "attribute `{attr}` of `<{name}>` is \"{}\", which is not {wanted}",
                    shown(&value)
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]

    use super::*;

    #[test]
    fn lines_of_elements_by_key() {
        let text = "<?xml version=\"1.0\"?>\n\
            <!-- <link name=\"commented\"/> -->\n\
            <robot name='r'>\n\
              <link\n   name = 'a'>\n\
                <inertial><mass value=\"1\"/></inertial>\n\
              </link>\n\
              <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n\
              <link name=\"b\"/>\n\
              <transmission name=\"t\"><joint name=\"j\"/></transmission>\n\
              <link type=\"x\" name=\"a&amp;b\"/>\n\
              <link name=\"b\"/>\n\
            </robot>\n";
        let lines = Lines::scan(text).unwrap();
        assert_eq!(lines.of("robot"), Some(3));
        assert_eq!(lines.of("link[commented]"), None);
        assert_eq!(lines.of("link[a]"), Some(4));
        assert_eq!(lines.of("link[a].inertial"), Some(6));
        assert_eq!(lines.of("link[a].inertial.mass"), Some(6));
        assert_eq!(lines.of("link[a].inertial.inertia"), Some(6)); // falls back to its parent
        assert_eq!(lines.of("link[a].inertial.origin.xyz"), Some(6));
        assert_eq!(lines.of("joint[j]"), Some(8));
        assert_eq!(lines.by_key["joint[j]"], [8]); // not the transmission's
        assert_eq!(lines.of("joint[j].child"), Some(8));
        assert_eq!(lines.of("link[a&b]"), Some(11));
        assert_eq!(lines.nth("link[b]", 1), Some(12));
        assert_eq!(lines.of("tip_link"), None);
        assert_eq!(lines.of("link[missing].inertial"), None);
    }

    #[test]
    fn rpy_round_trip_including_gimbal_lock() {
        let cases = [
            [0.3, -0.7, 2.9],
            [-3.0, 1.2, -0.4],
            [0.5, std::f64::consts::FRAC_PI_2, 0.2],
            [0.5, -std::f64::consts::FRAC_PI_2, 0.2],
            [1.0, std::f64::consts::FRAC_PI_2 - 1e-9, -2.0],
            [0.0, 0.0, 0.0],
        ];
        for rpy in cases {
            let r = Origin::new([0.0; 3], rpy).rotation();
            let back = Origin::new([0.0; 3], rpy_of(&r)).rotation();
            assert!(
                (r - back).abs().max() < 1e-15,
                "{rpy:?}: {}",
                (r - back).abs().max()
            );
        }
    }

    #[test]
    fn parser_line_of_a_rustyxml_message() {
        assert_eq!(
            parser_line("Parse error; Line: 12, Column: 3, Reason: bad"),
            Some(12)
        );
        assert_eq!(parser_line("missing field `mass`"), None);
    }
}
