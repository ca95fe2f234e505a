//! The URDF loader against hand calculations: rotated joints, fixed-joint merging, the shipped
//! robots, and every rejected URDF with its key and line.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{Matrix3, SVector, Vector3};
use sac_sim::robot::urdf::{SHIPPED, UrdfError, UrdfOptions, UrdfRobot, shipped};

// ---------------------------------------------------------------------------------------------
// Hand-written rotations (independent of the loader and of sac-plant).

fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// URDF's fixed-axis roll, pitch, yaw.
fn rpy(r: f64, p: f64, y: f64) -> Matrix3<f64> {
    rz(y) * ry(p) * rx(r)
}

/// Rotation by `angle` about the unit axis `u` (Rodrigues: E + sin θ K + (1 − cos θ) K²).
fn about(u: Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let k = Matrix3::new(0.0, -u.z, u.y, u.z, 0.0, -u.x, -u.y, u.x, 0.0);
    Matrix3::identity() + k * angle.sin() + k * k * (1.0 - angle.cos())
}

/// Inertia of a point mass at offset d about the origin, per unit mass: |d|² E − d dᵀ.
fn shift(d: Vector3<f64>) -> Matrix3<f64> {
    Matrix3::from_diagonal_element(d.norm_squared()) - d * d.transpose()
}

/// The 1-based line on which `needle` first occurs in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("`{needle}` is not in the text"));
    text[..at].matches('\n').count() + 1
}

fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "`{from}` is not in the text");
    text.replacen(from, to, 1)
}

fn max_abs<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> f64 {
    m.abs().max()
}

// ---------------------------------------------------------------------------------------------
// Kinematics of rotated joints.

const ROTATED: &str = r#"<robot name="rotated">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/> <child link="l1"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.5 0.7"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.2 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <joint name="j2" type="continuous">
    <parent link="l1"/> <child link="l2"/>
    <origin xyz="0.5 0.1 -0.2" rpy="-0.4 0.2 1.1"/>
    <axis xyz="1 1 0"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.1 0.1 0" rpy="0.1 0.2 0.3"/><mass value="0.7"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.012" iyz="0" izz="0.015"/></inertial>
  </link>
  <joint name="j3" type="prismatic">
    <parent link="l2"/> <child link="l3"/>
    <origin xyz='0 0.3 0.25' rpy='1.2 0 -0.6'/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="l3">
    <inertial><mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
</robot>"#;

#[test]
fn rotated_joints_tip_matches_hand_computed_transforms() {
    let options = UrdfOptions {
        tip_offset: [0.2, 0.3, -0.1],
        ..UrdfOptions::new("l3")
    };
    let robot = UrdfRobot::parse(ROTATED, &options).unwrap();
    assert_eq!(robot.name, "rotated");
    assert_eq!(robot.base_link, "base");
    assert_eq!(robot.joint_names, ["j1", "j2", "j3"]);
    assert_eq!(robot.link_names, ["l1", "l2", "l3"]);
    let chain = robot.chain::<3>([0.0, 0.0, -9.81]).unwrap();

    let tip = Vector3::new(0.2, 0.3, -0.1);
    let u2 = Vector3::new(1.0, 1.0, 0.0) / 2f64.sqrt();
    let u3 = Vector3::new(0.0, 0.6, 0.8);
    for q in [
        [0.0, 0.0, 0.0],
        [0.4, -1.1, 0.35],
        [-2.5, 2.0, -0.2],
        [PI, -PI / 3.0, 1.0],
    ] {
        // Base ← l1: joint origin, then a turn about y by q1.
        let r1 = rpy(0.3, -0.5, 0.7) * ry(q[0]);
        let p1 = Vector3::new(0.1, -0.2, 0.3);
        // l1 ← l2: origin, then a turn about (1, 1, 0)/√2 by q2.
        let r2 = rpy(-0.4, 0.2, 1.1) * about(u2, q[1]);
        let p2 = Vector3::new(0.5, 0.1, -0.2);
        // l2 ← l3: origin, then a slide by q3 along (0, 0.6, 0.8) of the joint frame.
        let r3 = rpy(1.2, 0.0, -0.6);
        let p3 = Vector3::new(0.0, 0.3, 0.25) + r3 * (u3 * q[2]);
        let expected = p1 + r1 * (p2 + r2 * (p3 + r3 * tip));
        let got = chain.tip_position(&SVector::from(q));
        assert!(
            (got - expected).norm() < 1e-12,
            "q = {q:?}: {got:?} vs {expected:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Fixed joints: before, between and after the moving joints, a massive fixed link.

const WITH_FIXED: &str = r#"<robot name="fixed">
  <link name="base"/>
  <joint name="f0" type="fixed">
    <parent link="base"/> <child link="mount"/>
    <origin xyz="0 0 0.4" rpy="0 0 0.3"/>
  </joint>
  <link name="mount">
    <inertial><mass value="50"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="mount"/> <child link="l1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.25 0 0"/><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <joint name="f1" type="fixed">
    <parent link="l1"/> <child link="l1b"/>
    <origin xyz="0.5 0 0" rpy="0.2 0 0"/>
  </joint>
  <link name="l1b">
    <inertial><origin xyz="0.1 0.05 0" rpy="0 0.4 0"/><mass value="2.0"/>
      <inertia ixx="0.004" ixy="0.001" ixz="0" iyy="0.006" iyz="0" izz="0.008"/></inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1b"/> <child link="l2"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.2 0 0.1"/><mass value="1.5"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.025"/></inertial>
  </link>
  <joint name="f2" type="fixed">
    <parent link="l2"/> <child link="tool"/>
    <origin xyz="0.4 0 0" rpy="0 0 0.5"/>
  </joint>
  <link name="tool">
    <inertial><origin xyz="0.05 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
  </link>
</robot>"#;

/// A rigid body: mass, centre of mass, inertia about it (all in one frame's axes).
struct Body {
    m: f64,
    c: Vector3<f64>,
    i: Matrix3<f64>,
}

/// Two bodies as one: masses add, the centre of mass is the weighted mean, inertias add about
/// it (parallel axes).
fn combine(a: &Body, b: &Body) -> Body {
    let m = a.m + b.m;
    let c = (a.c * a.m + b.c * b.m) / m;
    let i = a.i + shift(a.c - c) * a.m + b.i + shift(b.c - c) * b.m;
    Body { m, c, i }
}

fn inertial(b: &Body) -> String {
    let i = &b.i;
    format!(
        r#"<inertial><origin xyz="{} {} {}"/><mass value="{}"/>
      <inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial>"#,
        b.c.x, b.c.y, b.c.z, b.m, i.m11, i.m12, i.m13, i.m22, i.m23, i.m33
    )
}

/// The same robot with its fixed joints removed by hand: j1's origin is f0's, j2's origin is f1
/// followed by j2's own, l1 carries l1b, l2 carries the tool, and the tip is (0.1, 0, 0) of the
/// tool frame carried into l2's.
fn without_fixed() -> (String, [f64; 3]) {
    let l1 = Body {
        m: 1.0,
        c: Vector3::new(0.25, 0.0, 0.0),
        i: Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.02)),
    };
    // l1b's frame in l1: Rx(0.2) at (0.5, 0, 0); its inertia frame: Ry(0.4) at (0.1, 0.05, 0).
    let l1b_local = Matrix3::new(0.004, 0.001, 0.0, 0.001, 0.006, 0.0, 0.0, 0.0, 0.008);
    let r = rx(0.2) * ry(0.4);
    let l1b = Body {
        m: 2.0,
        c: Vector3::new(0.5, 0.0, 0.0) + rx(0.2) * Vector3::new(0.1, 0.05, 0.0),
        i: r * l1b_local * r.transpose(),
    };
    let link1 = combine(&l1, &l1b);
    let l2 = Body {
        m: 1.5,
        c: Vector3::new(0.2, 0.0, 0.1),
        i: Matrix3::from_diagonal(&Vector3::new(0.03, 0.01, 0.025)),
    };
    // The tool's frame in l2: Rz(0.5) at (0.4, 0, 0).
    let tool_local = Matrix3::from_diagonal(&Vector3::new(0.001, 0.002, 0.002));
    let tool = Body {
        m: 0.5,
        c: Vector3::new(0.4, 0.0, 0.0) + rz(0.5) * Vector3::new(0.05, 0.0, 0.0),
        i: rz(0.5) * tool_local * rz(0.5).transpose(),
    };
    let link2 = combine(&l2, &tool);
    // j2's origin: (0.5, 0, 0) + Rx(0.2) (0.3, 0, 0) = (0.8, 0, 0), rotation Rx(0.2).
    let text = format!(
        r#"<robot name="plain">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/> <child link="l1"/>
    <origin xyz="0 0 0.4" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="l1">{}</link>
  <joint name="j2" type="revolute">
    <parent link="l1"/> <child link="l2"/>
    <origin xyz="0.8 0 0" rpy="0.2 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="l2">{}</link>
</robot>"#,
        inertial(&link1),
        inertial(&link2)
    );
    let tip = Vector3::new(0.4, 0.0, 0.0) + rz(0.5) * Vector3::new(0.1, 0.0, 0.0);
    (text, tip.into())
}

#[test]
fn fixed_joints_merge_into_the_same_dynamics_as_the_hand_merged_robot() {
    let options = UrdfOptions {
        tip_offset: [0.1, 0.0, 0.0],
        ..UrdfOptions::new("tool")
    };
    let merged = UrdfRobot::parse(WITH_FIXED, &options).unwrap();
    assert_eq!(merged.joint_names, ["j1", "j2"]);
    assert_eq!(merged.link_names, ["l1", "l2"]);
    assert_eq!(
        merged.merged_links,
        [vec!["l1b".to_string()], vec!["tool".to_string()]]
    );
    let (text, tip) = without_fixed();
    let options = UrdfOptions {
        tip_offset: tip,
        ..UrdfOptions::new("l2")
    };
    let plain = UrdfRobot::parse(&text, &options).unwrap();
    assert!(plain.merged_links.iter().all(Vec::is_empty));
    let tip_err = (Vector3::from(merged.tip) - Vector3::from(tip)).norm();
    assert!(tip_err < 1e-15, "tip {:?} vs {tip:?}", merged.tip);

    let g = [0.0, 0.0, -9.81];
    let a = merged.chain::<2>(g).unwrap();
    let b = plain.chain::<2>(g).unwrap();
    for q in [[0.0, 0.0], [0.7, -0.4], [-2.0, 1.3], [3.0, 2.5]] {
        let q = SVector::<f64, 2>::from(q);
        let tip = (a.tip_position(&q) - b.tip_position(&q)).norm();
        let m = max_abs(&(a.mass_matrix(&q) - b.mass_matrix(&q)));
        let g = max_abs(&(a.gravity_torque(&q) - b.gravity_torque(&q)));
        assert!(
            tip < 1e-12 && m < 1e-12 && g < 1e-12,
            "q = {q:?}: {tip:e} {m:e} {g:e}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// The shipped robots.

#[test]
fn every_shipped_robot_builds_its_chain() {
    let tips = [
        ("planar3", "tool", 3),
        ("puma560", "link6", 3),
        ("panda", "panda_link8", 7),
    ];
    assert_eq!(SHIPPED.len(), tips.len());
    for (name, tip, dof) in tips {
        let text = shipped(name).unwrap();
        let on_disk =
            std::fs::read_to_string(format!("{}/robots/{name}.urdf", env!("CARGO_MANIFEST_DIR")))
                .unwrap();
        assert_eq!(text, on_disk);
        let robot = UrdfRobot::parse(text, &UrdfOptions::new(tip)).unwrap();
        assert_eq!(robot.name, name);
        assert_eq!(robot.dof(), dof, "{name}");
        let g = [0.0, 0.0, -9.81];
        match dof {
            3 => drop(robot.chain::<3>(g).unwrap()),
            7 => drop(robot.chain::<7>(g).unwrap()),
            _ => unreachable!(),
        }
    }
    assert_eq!(shipped("nonesuch"), None);
}

#[test]
fn planar3_is_the_closed_form_three_link_arm() {
    let robot = UrdfRobot::parse(shipped("planar3").unwrap(), &UrdfOptions::new("tool")).unwrap();
    assert_eq!(robot.joint_names, ["joint1", "joint2", "joint3"]);
    assert_eq!(robot.merged_links[2], ["tool"]);
    assert_eq!(robot.tip, [3.0, 0.0, 0.0]);
    // Vertical joint axes: gravity along z loads no joint.
    let chain = robot.chain::<3>([0.0, 0.0, -9.81]).unwrap();
    let l = 3.0;
    for q in [
        [0.0, 0.0, 0.0],
        [0.3, -0.8, 1.9],
        [-2.2, 0.5, -3.0],
        [PI, FRAC_PI_2, -FRAC_PI_2],
    ] {
        let (a1, a2, a3) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
        let x = l * (a1.cos() + a2.cos() + a3.cos());
        let y = l * (a1.sin() + a2.sin() + a3.sin());
        let q = SVector::<f64, 3>::from(q);
        let tip = chain.tip_position(&q);
        assert!((tip - Vector3::new(x, y, 0.0)).norm() < 1e-12, "{tip:?}");
        assert!(chain.gravity_torque(&q).norm() < 1e-12);
    }
    // Stretched along x: each link a rod of m = 1.005 kg, I = m l²/12 = 0.75375 kg m² about its
    // centre, the centres at 1.5, 4.5, 7.5 m from joint 1.
    let m = 1.005;
    let i = m * l * l / 12.0;
    let mm = chain.mass_matrix(&SVector::zeros());
    let m11 = 3.0 * i + m * (1.5f64.powi(2) + 4.5f64.powi(2) + 7.5f64.powi(2));
    let m13 = i + m * 7.5 * 1.5;
    let m33 = i + m * 1.5 * 1.5;
    assert!((mm[(0, 0)] - m11).abs() < 1e-12 && (m11 - 81.405).abs() < 1e-12);
    assert!((mm[(0, 2)] - m13).abs() < 1e-12 && (m13 - 12.06).abs() < 1e-12);
    assert!((mm[(2, 2)] - m33).abs() < 1e-12 && (m33 - 3.015).abs() < 1e-12);
}

#[test]
fn puma560_gravity_at_zero_is_the_hand_estimate() {
    let robot = UrdfRobot::parse(shipped("puma560").unwrap(), &UrdfOptions::new("link6")).unwrap();
    assert_eq!(robot.joint_names, ["joint1", "joint2", "joint3"]);
    assert_eq!(robot.merged_links[2], ["link4", "link5", "link6"]);
    let chain = robot.chain::<3>([0.0, 0.0, -9.81]).unwrap();
    let q = SVector::<f64, 3>::zeros();
    // q = 0, standard DH: upper arm along +x, forearm up. Joint axes 2 and 3 point along −y.
    // Centres of mass in the base frame (x, the horizontal distance that matters):
    //   link 2: (0.4318 − 0.3638, −0.2275, 0.006)           x = 0.068
    //   link 3: (0.4318 + 0.0203 − 0.0203, −0.16415, 0.070)   x = 0.4318
    //   wrist (links 4-6, 1.25 kg): on the forearm axis       x = 0.4318 + 0.0203 = 0.4521
    // Holding torque about −y: τ = g Σ m_i (x_i − x_axis); joint 3's axis is at x = 0.4318.
    let g = 9.81;
    let wrist = 0.82 + 0.34 + 0.09;
    let tau2 = g * (17.4 * 0.068 + 4.8 * 0.4318 + wrist * 0.4521);
    let tau3 = g * (4.8 * 0.0 + wrist * 0.0203);
    let got = chain.gravity_torque(&q);
    assert!(got.x.abs() < 1e-12, "{got:?}");
    assert!((got.y - tau2).abs() < 1e-9, "{} vs {tau2}", got.y);
    assert!((got.z - tau3).abs() < 1e-9, "{} vs {tau3}", got.z);
    assert!((tau2 - 37.4837).abs() < 1e-4 && (tau3 - 0.2489).abs() < 1e-4);
    // The tip is the wrist centre: (a2 + a3, −d3, d4).
    let tip = chain.tip_position(&q);
    assert!(
        (tip - Vector3::new(0.4521, -0.15005, 0.4318)).norm() < 1e-12,
        "{tip:?}"
    );
    // Ready pose (q2 = π/2, q3 = −π/2): the upper arm and the forearm straight up. Link 2's
    // centre of mass is then at x = −0.006 (its r_y along −x), link 3's at x = a3 − 0.0203 = 0,
    // the wrist's at x = a3 = 0.0203; joint 3's axis is at x = 0.
    let ready = SVector::<f64, 3>::new(0.0, FRAC_PI_2, -FRAC_PI_2);
    let tip = chain.tip_position(&ready);
    assert!(
        (tip - Vector3::new(0.0203, -0.15005, 0.4318 + 0.4318)).norm() < 1e-12,
        "{tip:?}"
    );
    let tau2 = g * (17.4 * -0.006 + 4.8 * 0.0 + wrist * 0.0203);
    let tau3 = g * (wrist * 0.0203);
    let got = chain.gravity_torque(&ready);
    assert!((got.y - tau2).abs() < 1e-9, "{} vs {tau2}", got.y);
    assert!((got.z - tau3).abs() < 1e-9, "{} vs {tau3}", got.z);
}

#[test]
fn panda_flange_at_zero_is_where_franka_puts_it() {
    let robot =
        UrdfRobot::parse(shipped("panda").unwrap(), &UrdfOptions::new("panda_link8")).unwrap();
    assert_eq!(robot.dof(), 7);
    assert_eq!(robot.merged_links[6], ["panda_link8"]);
    let chain = robot.chain::<7>([0.0, 0.0, -9.81]).unwrap();
    // q = 0: the arm stands up; x = a4 + a5 + a7 = 0.0825 − 0.0825 + 0.088, z = d1 + d3 + d5 −
    // d_flange (the flange points down after joint 7's two quarter turns about x).
    let tip = chain.tip_position(&SVector::zeros());
    let expected = Vector3::new(0.088, 0.0, 0.333 + 0.316 + 0.384 - 0.107);
    assert!((tip - expected).norm() < 1e-12, "{tip:?}");
    // Joint 1 turns about the vertical: no gravity torque on it, anywhere.
    let q = SVector::<f64, 7>::from([0.1, -0.5, 0.3, -2.0, 0.4, 1.6, -0.7]);
    assert!(chain.gravity_torque(&q)[0].abs() < 1e-12);

    // g(0) by hand. At q = 0 every link frame is the base frame turned about x only, so a centre
    // of mass's base x is the link origin's x plus its own c_x: origins at x = 0 except link 4
    // (a4 = 0.0825) and link 7 (a4 + a5 + a7 = 0.088). Joint 2's axis is +y (holding torque
    // −g Σ m x), joints 4 and 6 turn about −y through x = 0.0825 and x = 0 (+g Σ m (x − x_axis)).
    let m = [
        4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522,
    ];
    let x = [
        3.875e-3,
        -3.141e-3,
        2.7518e-2,
        0.0825 - 5.317e-2,
        -1.1953e-2,
        6.0149e-2,
        0.088 + 1.0517e-2,
    ];
    let g = 9.81;
    let moment = |from: usize, axis_x: f64| (from..7).map(|i| m[i] * (x[i] - axis_x)).sum::<f64>();
    let got = chain.gravity_torque(&SVector::zeros());
    for (joint, expected) in [
        (1, -g * moment(1, 0.0)),
        (3, g * moment(3, 0.0825)),
        (5, g * moment(5, 0.0)),
    ] {
        assert!(
            (got[joint] - expected).abs() < 1e-9,
            "joint {}: {} vs {expected}",
            joint + 1,
            got[joint]
        );
    }
    for joint in [0, 2, 4, 6] {
        assert!(
            got[joint].abs() < 1e-12,
            "joint {}: {}",
            joint + 1,
            got[joint]
        );
    }

    // Gaz et al. also published their model as closed-form code; its g(q) at three poses
    // [N·m] is below. Its constants are not exactly those the tables give (at q = 0 its joint 2
    // holds 3.4819 N·m, the tables' parameters 3.4344 by hand above), so ours agree to 0.1 N·m,
    // where a wrong axis, sign or frame would be off by newtons.
    let published = [
        (
            [0.0; 7],
            [0.0, -3.481913, 0.0, -3.206071, 0.0, 1.685878, 0.0],
        ),
        (
            [0.1, -0.5, 0.3, -2.0, 0.4, 1.6, -0.7],
            [
                0.0, -8.145254, -4.150493, 18.090767, 0.902826, 1.660797, -0.007689,
            ],
        ),
        (
            [1.2, 0.7, -0.9, -1.1, 2.0, 0.3, 0.5],
            [
                0.0, -37.826115, -8.916691, 14.491004, 1.767968, -0.031656, -0.053176,
            ],
        ),
    ];
    for (q, tau) in published {
        let got = chain.gravity_torque(&SVector::from(q));
        let worst = (got - SVector::<f64, 7>::from(tau)).abs().max();
        assert!(worst < 0.1, "q = {q:?}: {got:?} vs {tau:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// Rejected URDFs: key and line.

const BASE: &str = r#"<?xml version="1.0"?>
<robot name="two">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/>
    </inertial>
  </link>
  <joint name="j2" type="continuous">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/>
    </inertial>
  </link>
</robot>"#;

fn parse(text: &str) -> Result<UrdfRobot, UrdfError> {
    UrdfRobot::parse(text, &UrdfOptions::new("l2"))
}

#[track_caller]
fn rejected(result: Result<UrdfRobot, UrdfError>, key: &str, line: Option<usize>) -> UrdfError {
    let err = result.expect_err("accepted");
    assert_eq!(err.key, key, "{err}");
    assert_eq!(err.line, line, "{err}");
    assert!(!err.message.is_empty());
    err
}

#[test]
fn the_base_robot_is_valid() {
    let robot = parse(BASE).unwrap();
    assert_eq!(robot.dof(), 2);
    robot.chain::<2>([0.0, 0.0, -9.81]).unwrap();
}

#[test]
fn missing_tip_and_base_links() {
    let options = UrdfOptions::new("l9");
    rejected(UrdfRobot::parse(BASE, &options), "tip_link", None);
    let options = UrdfOptions {
        base_link: Some("nowhere".into()),
        ..UrdfOptions::new("l2")
    };
    rejected(UrdfRobot::parse(BASE, &options), "base_link", None);
}

#[test]
fn tip_not_downstream_of_the_base() {
    let options = UrdfOptions {
        base_link: Some("l2".into()),
        ..UrdfOptions::new("l1")
    };
    let err = rejected(
        UrdfRobot::parse(BASE, &options),
        "tip_link",
        Some(line_of(BASE, r#"<link name="l1">"#)),
    );
    assert!(err.message.contains("not downstream"), "{err}");
    // A base link in the middle of the chain is fine: the chain is then j2 alone.
    let options = UrdfOptions {
        base_link: Some("l1".into()),
        ..UrdfOptions::new("l2")
    };
    let robot = UrdfRobot::parse(BASE, &options).unwrap();
    assert_eq!(robot.joint_names, ["j2"]);
}

#[test]
fn floating_planar_and_spherical_joints_on_the_path() {
    for kind in ["floating", "planar", "spherical"] {
        let text = edit(
            BASE,
            r#"name="j2" type="continuous""#,
            &format!(r#"name="j2" type="{kind}""#),
        );
        let err = rejected(
            parse(&text),
            "joint[j2].type",
            Some(line_of(&text, r#"<joint name="j2""#)),
        );
        assert!(err.message.contains(kind), "{err}");
    }
    // Off the path, a floating joint is ignored.
    let text = edit(
        BASE,
        "</robot>",
        r#"<link name="free"/><joint name="jf" type="floating"><parent link="l1"/><child link="free"/></joint></robot>"#,
    );
    assert_eq!(parse(&text).unwrap().dof(), 2);
}

#[test]
fn non_positive_and_missing_masses() {
    let text = edit(BASE, r#"<mass value="0.5"/>"#, r#"<mass value="0"/>"#);
    rejected(
        parse(&text),
        "link[l2].inertial.mass",
        Some(line_of(&text, r#"<mass value="0"/>"#)),
    );
    let text = edit(BASE, r#"<mass value="0.5"/>"#, r#"<mass value="-0.5"/>"#);
    let err = rejected(
        parse(&text),
        "link[l2].inertial.mass",
        Some(line_of(&text, r#"<mass value="-0.5"/>"#)),
    );
    assert!(err.message.contains("negative"), "{err}");
    // No <inertial> at all: URDF's mass 0, located at the link.
    let start = BASE.find(r#"<link name="l2">"#).unwrap();
    let text = format!("{}<link name=\"l2\"/>\n</robot>", &BASE[..start]);
    let err = rejected(
        parse(&text),
        "link[l2].inertial.mass",
        Some(line_of(&text, r#"<link name="l2"/>"#)),
    );
    assert!(err.message.contains("without `<inertial>`"), "{err}");
    // A massless moving link with a massless fixed child: still no mass.
    let text = format!(
        "{}<link name=\"l2\"/><joint name=\"f\" type=\"fixed\"><parent link=\"l2\"/><child link=\"t\"/></joint><link name=\"t\"/>\n</robot>",
        &BASE[..start]
    );
    let err = rejected(
        UrdfRobot::parse(&text, &UrdfOptions::new("t")),
        "link[l2].inertial.mass",
        Some(line_of(&text, r#"<link name="l2"/>"#)),
    );
    assert!(err.message.contains("`t`"), "{err}");
    // ...but a fixed child with mass gives the moving link its mass.
    let text = format!(
        "{}<link name=\"l2\"/><joint name=\"f\" type=\"fixed\"><parent link=\"l2\"/><child link=\"t\"/></joint>\
         <link name=\"t\"><inertial><mass value=\"2\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n</robot>",
        &BASE[..start]
    );
    let robot = UrdfRobot::parse(&text, &UrdfOptions::new("t")).unwrap();
    assert_eq!(robot.joints[1].link.mass, 2.0);
}

#[test]
fn inertia_not_positive_definite_or_breaking_the_triangle_inequality() {
    let bad_inertias = [
        // A negative principal moment.
        r#"<inertia ixx="-0.001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/>"#,
        // Products too large: det < 0.
        r#"<inertia ixx="0.001" ixy="0.05" ixz="0" iyy="0.08" iyz="0" izz="0.08"/>"#,
    ];
    for inertia in bad_inertias {
        let text = edit(
            BASE,
            r#"<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/>"#,
            inertia,
        );
        let err = rejected(
            parse(&text),
            "link[l1].inertial.inertia",
            Some(line_of(&text, inertia)),
        );
        assert!(err.message.contains("positive definite"), "{err}");
    }
    let broken = r#"<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.09"/>"#;
    let text = edit(
        BASE,
        r#"<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/>"#,
        broken,
    );
    let err = rejected(
        parse(&text),
        "link[l1].inertial.inertia",
        Some(line_of(&text, broken)),
    );
    assert!(err.message.contains("triangle"), "{err}");
}

#[test]
fn zero_axis_and_non_finite_numbers() {
    let text = edit(BASE, r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#);
    rejected(
        parse(&text),
        "joint[j2].axis",
        Some(line_of(&text, r#"<axis xyz="0 0 0"/>"#)),
    );
    let cases = [
        (
            r#"<origin xyz="1 0 0" rpy="0 0 0"/>"#,
            r#"<origin xyz="1 NaN 0" rpy="0 0 0"/>"#,
            "joint[j2].origin.xyz",
        ),
        (
            r#"<origin xyz="1 0 0" rpy="0 0 0"/>"#,
            r#"<origin xyz="1 0 0" rpy="0 inf 0"/>"#,
            "joint[j2].origin.rpy",
        ),
        (
            r#"<axis xyz="0 1 0"/>"#,
            r#"<axis xyz="0 -inf 0"/>"#,
            "joint[j2].axis",
        ),
        (
            r#"<mass value="0.5"/>"#,
            r#"<mass value="nan"/>"#,
            "link[l2].inertial.mass",
        ),
        (
            r#"<origin xyz="0.4 0 0" rpy="0 0 0"/>"#,
            r#"<origin xyz="0.4 0 infinity" rpy="0 0 0"/>"#,
            "link[l2].inertial.origin.xyz",
        ),
        (
            r#"<inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/>"#,
            r#"<inertia ixx="0.0005" ixy="NaN" ixz="0" iyy="0.03" iyz="0" izz="0.03"/>"#,
            "link[l2].inertial.inertia",
        ),
    ];
    for (from, to, key) in cases {
        let text = edit(BASE, from, to);
        let err = rejected(parse(&text), key, Some(line_of(&text, to)));
        assert!(err.message.contains("finite"), "{err}");
    }
    // urdf-rs drops tokens that are no number ("1 x 0 0" would be (1, 0, 0)): refused here.
    for (from, to, key) in [
        (
            r#"<origin xyz="1 0 0" rpy="0 0 0"/>"#,
            r#"<origin xyz="1 x 0 0" rpy="0 0 0"/>"#,
            "joint[j2].origin.xyz",
        ),
        (
            r#"<axis xyz="0 1 0"/>"#,
            r#"<axis xyz="0 1 0 zero"/>"#,
            "joint[j2].axis",
        ),
        (
            r#"<origin xyz="0.4 0 0" rpy="0 0 0"/>"#,
            r#"<origin xyz="0.4 0 0" rpy="0 0 0 y"/>"#,
            "link[l2].inertial.origin.rpy",
        ),
    ] {
        let text = edit(BASE, from, to);
        rejected(parse(&text), key, Some(line_of(&text, to)));
    }
    let options = UrdfOptions {
        tip_offset: [0.0, f64::NAN, 0.0],
        ..UrdfOptions::new("l2")
    };
    rejected(UrdfRobot::parse(BASE, &options), "tip_offset", None);
    let robot = parse(BASE).unwrap();
    let err = robot.chain::<2>([0.0, f64::INFINITY, 0.0]).unwrap_err();
    assert_eq!((err.key.as_str(), err.line), ("gravity", None));
}

#[test]
fn out_of_bounds_values() {
    let text = edit(
        BASE,
        r#"<origin xyz="1 0 0" rpy="0 0 0"/>"#,
        r#"<origin xyz="1e9 0 0" rpy="0 0 0"/>"#,
    );
    rejected(
        parse(&text),
        "joint[j2].origin.xyz",
        Some(line_of(&text, "1e9")),
    );
    let text = edit(BASE, r#"<mass value="0.5"/>"#, r#"<mass value="1e12"/>"#);
    rejected(
        parse(&text),
        "link[l2].inertial.mass",
        Some(line_of(&text, "1e12")),
    );
}

/// A chain of `n` revolute joints j1..jn from `base` to `l{n}`.
fn chain_of(n: usize) -> String {
    let mut text = String::from("<robot name=\"long\">\n<link name=\"l0\"/>\n");
    for i in 1..=n {
        text += &format!(
            "<joint name=\"j{i}\" type=\"continuous\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"0.1 0 0\"/><axis xyz=\"0 0 1\"/></joint>\n\
             <link name=\"l{i}\"><inertial><origin xyz=\"0.05 0 0\"/><mass value=\"1\"/>\
             <inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.001\"/></inertial></link>\n",
            i - 1
        );
    }
    text + "</robot>"
}

#[test]
fn at_most_seven_and_at_least_one_moving_joint() {
    let seven = chain_of(7);
    let robot = UrdfRobot::parse(&seven, &UrdfOptions::new("l7")).unwrap();
    assert_eq!(robot.dof(), 7);
    robot.chain::<7>([0.0; 3]).unwrap();
    let err = robot.chain::<6>([0.0; 3]).unwrap_err();
    assert_eq!((err.key.as_str(), err.line), ("dof", None));

    let eight = chain_of(8);
    let err = rejected(
        UrdfRobot::parse(&eight, &UrdfOptions::new("l8")),
        "tip_link",
        Some(line_of(&eight, r#"<link name="l8">"#)),
    );
    assert!(
        err.message.contains("8 moving joints")
            && err.message.contains("more than 7 are not supported"),
        "{err}"
    );
    // The root as its own tip: no joint at all.
    let err = rejected(
        UrdfRobot::parse(&eight, &UrdfOptions::new("l0")),
        "tip_link",
        Some(line_of(&eight, r#"<link name="l0"/>"#)),
    );
    assert!(
        err.message
            .contains("no moving joint: a robot needs at least one"),
        "{err}"
    );
}

#[test]
fn a_link_with_two_parents_and_other_broken_trees() {
    let extra = r#"<joint name="loop" type="fixed">
    <parent link="base"/>
    <child link="l2"/>
  </joint>
</robot>"#;
    let text = edit(BASE, "</robot>", extra);
    let err = rejected(
        parse(&text),
        "joint[loop].child",
        Some(line_of(
            &text,
            r#"<child link="l2"/>
  </joint>
</robot>"#,
        )),
    );
    assert!(
        err.message.contains("already the child of joint `j2`"),
        "{err}"
    );
    // A joint naming a link that does not exist.
    let text = edit(BASE, r#"<child link="l2"/>"#, r#"<child link="l3"/>"#);
    rejected(
        parse(&text),
        "joint[j2].child",
        Some(line_of(&text, r#"<child link="l3"/>"#)),
    );
    // Two links of one name: located at the second.
    let text = edit(BASE, "</robot>", "<link name=\"l1\"/>\n</robot>");
    rejected(
        parse(&text),
        "link[l1]",
        Some(line_of(&text, "<link name=\"l1\"/>\n</robot>")),
    );
    // Two roots and no base_link.
    let text = edit(BASE, "</robot>", "<link name=\"stray\"/>\n</robot>");
    let err = rejected(parse(&text), "robot", Some(line_of(&text, "<robot")));
    assert!(err.message.contains("`stray`"), "{err}");
    let options = UrdfOptions {
        base_link: Some("base".into()),
        ..UrdfOptions::new("l2")
    };
    assert_eq!(UrdfRobot::parse(&text, &options).unwrap().dof(), 2);
}

#[test]
fn malformed_xml_is_located() {
    // An unquoted attribute value on line 14 (the mass of l1).
    let text = edit(BASE, r#"<mass value="1.0"/>"#, r#"<mass value=1.0/>"#);
    let line = line_of(&text, "<mass value=1.0/>");
    assert_eq!(line, 14);
    let err = rejected(parse(&text), "robot", Some(line));
    assert!(err.message.contains("not a valid URDF"), "{err}");
    // Well-formed XML that is no URDF: an <inertial> without <mass>.
    let text = edit(BASE, r#"<mass value="1.0"/>"#, "");
    let err = parse(&text).unwrap_err();
    assert_eq!(err.key, "robot");
    // Not XML at all.
    rejected(parse("robot"), "robot", None);
}

#[test]
fn error_display_names_line_and_key() {
    let text = edit(BASE, r#"<mass value="0.5"/>"#, r#"<mass value="0"/>"#);
    let err = parse(&text).unwrap_err();
    let shown = err.to_string();
    assert!(
        shown.starts_with("line 27, `link[l2].inertial.mass`: "),
        "{shown}"
    );
    let err = UrdfRobot::parse(BASE, &UrdfOptions::new("l9")).unwrap_err();
    assert!(err.to_string().starts_with("`tip_link`: "), "{err}");
}
