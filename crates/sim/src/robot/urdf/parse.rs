//! Parsing: the URDF text through `urdf-rs`, then the chain from the base link to the tip link
//! picked from its tree, fixed joints merged into the moving links ([`MassProperties`]) and every
//! value used checked finite and within the harness's bounds.

use std::collections::HashMap;

use nalgebra::{Matrix3, Vector3};
use sac_plant::rigid::MassProperties;
use sac_plant::{Inertia, Joint, Link, Origin};
use urdf_rs::JointType;

use crate::limits::{MAX_INERTIA, MAX_LENGTH_M, MAX_MASS_KG, MAX_SPEED, MAX_TORQUE_NM};
use crate::source::shown;

use super::lines::Lines;
use super::{JointSpec, MAX_DOF, UrdfError, UrdfOptions, UrdfRobot};

impl UrdfRobot {
    /// Reads the chain `options` selects from the URDF `text`, merges its fixed joints and
    /// validates it (see the [module](super)); every fault is located ([`UrdfError`]).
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
}

/// The line a parser message of the form `... Line: N, ...` names.
pub(super) fn parser_line(message: &str) -> Option<usize> {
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
pub(super) fn rpy_of(r: &Matrix3<f64>) -> [f64; 3] {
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
