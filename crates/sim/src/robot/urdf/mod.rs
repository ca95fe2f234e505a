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
//!
//! The code follows the steps: a scan of the text (its bounds, and the line of every element
//! for the errors: `lines.rs`), the parse that picks the chain and merges its fixed joints
//! (`parse.rs`), and the validation that checks it as a [`SerialChain`] and names the URDF
//! element of each fault (`validate.rs`).
//!
//! [`SerialChain`]: sac_plant::SerialChain
//! [`SerialChain::new`]: sac_plant::SerialChain::new
//! [`SerialChain::TRIANGLE_TOLERANCE`]: sac_plant::SerialChain::TRIANGLE_TOLERANCE
//! [`Link`]: sac_plant::Link
//! [`Origin`]: sac_plant::Origin

mod lines;
mod parse;
mod validate;

use std::fmt;

use crate::source::escaped;

use sac_plant::Joint;

pub use self::lines::{
    MAX_ATTRIBUTE_BYTES, MAX_NAME_BYTES, MAX_XML_DEPTH, MAX_XML_ELEMENTS, NUMERIC_ATTRIBUTES,
};

/// The most moving joints a robot may have: the harness runs chains of 1 to 7 joints.
pub const MAX_DOF: usize = 7;

/// The robots shipped in the crate's `robots/` directory, by name: `planar3` (a redundant
/// three-link planar arm), `puma560` (the first three joints of the PUMA 560) and `panda` (the
/// 7-joint Franka Emika Panda). Each file cites its source at its top.
pub const SHIPPED: [(&str, &str); 3] = [
    ("planar3", include_str!("../../../robots/planar3.urdf")),
    ("puma560", include_str!("../../../robots/puma560.urdf")),
    ("panda", include_str!("../../../robots/panda.urdf")),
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
    /// The joints, ready for [`ChainSpec`](sac_plant::ChainSpec): origins composed through fixed
    /// joints, inertials merged.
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
        // A name in the key or the message is the file's own text: a raw newline or other
        // control character in it is shown escaped, so the message stays one line.
        let (key, message) = (escaped(&self.key), escaped(&self.message));
        match self.line {
            Some(line) => write!(f, "line {line}, `{key}`: {message}"),
            None => write!(f, "`{key}`: {message}"),
        }
    }
}

impl std::error::Error for UrdfError {}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]

    #[test]
    fn an_error_naming_a_link_with_a_newline_is_one_line() {
        let e = super::UrdfError {
            line: Some(76),
            key: "link[panda_link2\n  ].inertial.inertia".to_owned(),
            message: "attribute `ixy` is \"\0\", which is not a number".to_owned(),
        };
        let text = e.to_string();
        assert!(!text.contains('\n') && !text.contains('\0'), "{text}");
        assert!(text.contains("link[panda_link2\\n  ]"), "{text}");
    }

    use sac_plant::Origin;

    use super::lines::Lines;
    use super::parse::{parser_line, rpy_of};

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
