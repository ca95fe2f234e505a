//! URDF robots in the harness: the shipped scenarios run bounded and track within stated
//! fractions of their paths, the CSV and metrics have one column per joint and task axis, the
//! paper's law on a gravity-loaded arm needs its feed-forward, and every bad robot key is refused
//! with its key and line, nothing written.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test fixtures

mod common;

use common::{line_of, rejected, temp_dir};

use std::path::{Path, PathBuf};

use sac_sim::run::{ControllerName, Run};
use sac_sim::scenario::LoadedScenario;

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/sim/scenarios")
}

/// Every controller of a prepared scenario, run; the CSV header and the joints.
fn run_file(path: &Path) -> (Vec<Run>, String, usize) {
    let p = LoadedScenario::read(path).unwrap().prepare_any().unwrap();
    (
        p.run_all(&ControllerName::ALL).unwrap(),
        p.layout().header(),
        p.joints(),
    )
}

fn by_name(runs: &[Run], name: ControllerName) -> &Run {
    runs.iter().find(|r| r.controller == name).unwrap()
}

/// Each controller's RMS error, as a fraction of the path's size, is below `limits` (DSAC,
/// fuzzy, DMSAC); no run diverged.
fn within(runs: &[Run], size: f64, limits: [f64; 3]) {
    for (name, limit) in [
        ControllerName::Dsac,
        ControllerName::Fuzzy,
        ControllerName::Dmsac,
    ]
    .into_iter()
    .zip(limits)
    {
        let m = &by_name(runs, name).metrics;
        assert!(m.diverged_at_s.is_none(), "{name}: {m:?}");
        assert!(
            m.rms_error_m < limit * size,
            "{name}: RMS {} m, more than {limit} of {size} m",
            m.rms_error_m
        );
    }
}

/// The robot table of docs/robots.md as it prints it: per scenario file, DSAC's, the fuzzy
/// controller's and DMSAC's RMS and largest error |p − p_d| \[mm\] (`cargo xtask sim --scenario
/// crates/sim/scenarios/NAME.toml`). A value holds to half a unit of its last printed digit: within
/// it, the table still prints what it prints. Changing one means changing the page with it:
/// [`docs_print_the_robot_table_this_test_holds`] compares the two.
const ROBOT_TABLE: [(&str, [[&str; 2]; 3]); 5] = [
    (
        "planar3.toml",
        [["3.6", "45"], ["2.7", "34"], ["53", "227"]],
    ),
    (
        "puma560.toml",
        [["2.1", "9.0"], ["1.6", "8.7"], ["6.5", "21"]],
    ),
    (
        "puma560-circle.toml",
        [["1.6", "5.4"], ["0.37", "3.9"], ["5.7", "17"]],
    ),
    (
        "panda.toml",
        [["1.2", "5.4"], ["0.66", "4.3"], ["4.7", "15"]],
    ),
    (
        "panda-friction.toml",
        [["1.6", "5.2"], ["0.70", "4.3"], ["6.1", "17"]],
    ),
];

/// The controllers in the order of the table's columns.
const TABLE_COLUMNS: [ControllerName; 3] = [
    ControllerName::Dsac,
    ControllerName::Fuzzy,
    ControllerName::Dmsac,
];

/// Asserts `actual_mm` is the printed `printed` [mm] to its printed precision, naming the number.
fn holds_printed(file: &str, what: &str, printed: &str, actual_mm: f64) {
    let value: f64 = printed.parse().unwrap();
    let decimals = printed.split_once('.').map_or(0, |(_, d)| d.len());
    let tol = 0.5 * 10f64.powi(-i32::try_from(decimals).unwrap());
    assert!(
        (actual_mm - value).abs() <= tol,
        "{file}: {what} is {actual_mm} mm, off docs/robots.md's {printed} ± {tol} mm"
    );
}

/// Holds the runs of `file` to its row of [`ROBOT_TABLE`].
fn holds_robot_row(file: &str, runs: &[Run]) {
    let (_, row) = ROBOT_TABLE.iter().find(|(f, _)| *f == file).unwrap();
    for (name, [rms, max]) in TABLE_COLUMNS.into_iter().zip(row) {
        let m = &by_name(runs, name).metrics;
        holds_printed(file, &format!("{name} RMS error"), rms, m.rms_error_m * 1e3);
        holds_printed(file, &format!("{name} max error"), max, m.max_error_m * 1e3);
    }
}

/// docs/robots.md prints exactly the values [`ROBOT_TABLE`] holds, in the row of each scenario.
#[test]
fn docs_print_the_robot_table_this_test_holds() {
    let page =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/robots.md")).unwrap();
    for (file, row) in ROBOT_TABLE {
        let stem = file.trim_end_matches(".toml");
        let cells = row.map(|[rms, max]| format!("{rms} / {max}")).join(" | ");
        let line = page
            .lines()
            .find(|l| l.starts_with(&format!("| `{stem}` |")))
            .unwrap_or_else(|| panic!("docs/robots.md has no table row for `{stem}`"));
        assert!(
            line.trim_end().ends_with(&format!("| {cells} |")),
            "docs/robots.md's `{stem}` row does not end with the values the test holds, | {cells} |:\n{line}"
        );
    }
}

/// The Panda with its identified joint friction, effort limits and ranges tracks as the robot
/// table says, its stops never touched.
#[test]
fn panda_friction_holds_its_table_row() {
    let (runs, _, joints) = run_file(&scenarios().join("panda-friction.toml"));
    assert_eq!(joints, 7);
    holds_robot_row("panda-friction.toml", &runs);
    for r in &runs {
        assert_eq!(r.limit_steps, Some(vec![0; 7]), "{}", r.controller);
    }
}

/// The redundant three-link planar arm tracks its 6 m square: DSAC and the fuzzy controller
/// within 1 % of the side (RMS), DMSAC within 5 %; its rows name three joints and two axes.
#[test]
fn planar3_tracks_its_square() {
    let (runs, header, joints) = run_file(&scenarios().join("planar3.toml"));
    assert_eq!(joints, 3);
    assert_eq!(
        header,
        "t,q1,q2,q3,q1_dot,q2_dot,q3_dot,x,y,x_dot,y_dot,xm,ym,xm_dot,ym_dot,xd,yd,xd_dot,yd_dot,tau1,tau2,tau3"
    );
    within(&runs, 6.0, [0.01, 0.01, 0.05]);
    holds_robot_row("planar3.toml", &runs);
    for r in &runs {
        assert_eq!(r.metrics.peak_torque_nm.len(), 3);
        assert!(r.metrics.overshoot_m.is_some());
        assert_eq!(r.rows[0].q.len(), 3);
        assert_eq!(r.rows[0].p.len(), 2);
    }
}

/// The PUMA 560's wrist centre tracks a 0.3 m square in a tilted plane and a circle in it, and
/// the Panda's flange a 0.2 m square, all with gravity fed forward: DSAC and the fuzzy
/// controller within 2 % of the size (RMS), DMSAC within 5 %. A circle has no corners: its
/// overshoot is `None` (`null` in metrics.json).
#[test]
fn the_spatial_robots_track_their_paths() {
    for (file, size, joints) in [
        ("puma560.toml", 0.3, 3),
        ("puma560-circle.toml", 0.3, 3),
        ("panda.toml", 0.2, 7),
    ] {
        let (runs, header, n) = run_file(&scenarios().join(file));
        assert_eq!(n, joints, "{file}");
        assert!(
            header.contains(",x,y,z,x_dot,y_dot,z_dot,xm,ym,zm,"),
            "{file}: {header}"
        );
        within(&runs, size, [0.02, 0.02, 0.05]);
        holds_robot_row(file, &runs);
        let circle = file.contains("circle");
        for r in &runs {
            assert_eq!(r.metrics.overshoot_m.is_none(), circle, "{file}");
            assert_eq!(r.metrics.peak_torque_nm.len(), joints);
        }
    }
}

/// What the paper's law does on a gravity-loaded arm without feed-forward: the adaptive gains
/// must hold the arm up from the tracking error, and the σ-leakage keeps that error from
/// vanishing. On the PUMA 560, DSAC's RMS error is then more than five times larger than with
/// the feed-forward.
#[test]
fn without_gravity_feedforward_the_paper_law_sags() {
    let text = std::fs::read_to_string(scenarios().join("puma560.toml")).unwrap();
    assert!(text.contains("gravity_feedforward = true"));
    let dir = temp_dir("sag");
    let robots = scenarios().join("../robots");
    let without = text
        .replace("gravity_feedforward = true", "gravity_feedforward = false")
        .replace("../robots/", &format!("{}/", robots.display()));
    let file = dir.join("sag.toml");
    std::fs::write(&file, without).unwrap();
    let (with_ff, _, _) = run_file(&scenarios().join("puma560.toml"));
    let (sagging, _, _) = run_file(&file);
    let (a, b) = (
        by_name(&with_ff, ControllerName::Dsac).metrics.rms_error_m,
        by_name(&sagging, ControllerName::Dsac).metrics.rms_error_m,
    );
    assert!(b > 5.0 * a, "with {a} m, without {b} m");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `[faults]` on a URDF robot: the Panda under measurement noise, a dropout, a 1 kg payload
/// picked up at 10 s, a sinusoidal disturbance and links 10 % heavier than the controllers'
/// model. Each fault acts (each changes the run; the first two make the controller see other
/// inputs, the others move the plant); together, and with Franka's torque limits, the run stays
/// bounded within 5 % of the square's side, and the same plan and seed give the same run; a
/// torque limit below what holds the arm up saturates and the arm sags.
#[test]
fn faults_apply_to_a_urdf_robot() {
    let text = std::fs::read_to_string(scenarios().join("panda.toml")).unwrap();
    let robots = scenarios().join("../robots");
    let base = text.replace("../robots/", &format!("{}/", robots.display()));
    let faults = [
        "noise_std = [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3]",
        "dropouts = [[5.0, 5.05]]",
        "payload_mass = 1.0\npayload_time = 10.0",
        "disturbance_amplitude = [0.0, 2.0, 0.0, 1.0, 0.0, 0.0, 0.0]\ndisturbance_frequency = [0.0, 0.5, 0.0, 0.5, 0.0, 0.0, 0.0]",
        "[faults.plant]\nmass_scale = [1.1, 1.1, 1.1, 1.1, 1.1, 1.1, 1.1]",
    ];
    let dir = temp_dir("panda-faults");
    let run = |extra: &str, tag: &str| {
        let file = dir.join(format!("{tag}.toml"));
        std::fs::write(&file, format!("{base}\n[faults]\nseed = 3\n{extra}\n")).unwrap();
        let (runs, _, _) = run_file(&file);
        by_name(&runs, ControllerName::Dsac).clone()
    };
    let nominal = by_name(
        &run_file(&scenarios().join("panda.toml")).0,
        ControllerName::Dsac,
    )
    .clone();
    for (k, f) in faults.iter().enumerate() {
        let faulted = run(f, &format!("f{k}"));
        assert!(faulted.metrics.diverged_at_s.is_none(), "{f}");
        assert_ne!(
            faulted.metrics.rms_error_m, nominal.metrics.rms_error_m,
            "{f} did nothing"
        );
    }
    // Franka's own torque limits do not bind on this path: with them, every fault together.
    let all = format!(
        "torque_limit = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]\n{}",
        faults.join("\n")
    );
    let (a, b) = (run(&all, "all-a"), run(&all, "all-b"));
    assert_eq!(a.metrics, b.metrics);
    assert!(
        a.metrics.diverged_at_s.is_none() && a.metrics.rms_error_m < 0.05 * 0.2,
        "{:?}",
        a.metrics
    );
    // A 10 N·m limit on joint 2 (which holds the arm up with about 20 N·m) saturates, and the
    // arm sags — without the URDF's joint limits far from the path; with them (the default) until
    // joint 2 rests on its stop at 1.7628 rad.
    let weak = "torque_limit = [87.0, 10.0, 87.0, 87.0, 12.0, 12.0, 12.0]";
    let free = {
        let file = dir.join("free.toml");
        let text = base.replacen("[plant]\n", "[plant]\njoint_limits = \"off\"\n", 1);
        std::fs::write(&file, format!("{text}\n[faults]\nseed = 3\n{weak}\n")).unwrap();
        by_name(&run_file(&file).0, ControllerName::Dsac).clone()
    };
    assert!(
        free.saturated_steps > 0 && free.metrics.rms_error_m > 10.0 * nominal.metrics.rms_error_m,
        "{:?}",
        free.metrics
    );
    assert_eq!(free.limit_steps, None);
    let stopped = run(weak, "limit");
    let on_stop = stopped.limit_steps.as_ref().unwrap()[1];
    assert!(
        stopped.saturated_steps > 0
            && on_stop > 1000
            && stopped.metrics.rms_error_m > 2.0 * nominal.metrics.rms_error_m
            && stopped.metrics.rms_error_m < free.metrics.rms_error_m,
        "{on_stop} steps on the stop, {:?}",
        stopped.metrics
    );
    assert_eq!(nominal.limit_steps, Some(vec![0; 7]));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The planar3 scenario with one line replaced (it must exist) and the URDF path made absolute.
fn planar3_variant(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(scenarios().join("planar3.toml")).unwrap();
    assert!(text.contains(from), "{from}");
    let robots = scenarios().join("../robots");
    text.replacen(from, to, 1)
        .replace("../robots/", &format!("{}/", robots.display()))
}

#[test]
fn bad_robot_keys_are_refused_with_key_and_line() {
    let cases = [
        (
            "q0 = [-0.9, 1.2, 0.8]",
            "q0 = [-0.9, 1.2]",
            "[plant] q0",
            "has 2 values; robot `planar3` has 3 joints",
        ),
        (
            "task_axes = [\"x\", \"y\"]",
            "task_axes = [\"x\", \"x\"]",
            "[plant] task_axes",
            "\"x\" is repeated",
        ),
        (
            "task_axes = [\"x\", \"y\"]",
            "task_axes = [\"x\", \"y\", \"z\", \"x\"]",
            "[plant] task_axes",
            "has 4 axes",
        ),
        (
            "tip_link = \"tool\"",
            "tip_link = \"gripper\"",
            "[plant] tip_link",
            "gripper",
        ),
        (
            "gamma_pe = [120.0, 120.0, 15.0, 15.0]",
            "gamma_pe = [120.0, 120.0, 120.0, 15.0, 15.0, 15.0]",
            "[dmsac] gamma_pe",
            "has 6 values; with 2 task axes every channel array has 4",
        ),
        (
            "center = [4.0, 1.0]",
            "center = [4.0, 1.0, 0.0]",
            "[trajectory] center",
            "has 3 numbers; the task space has 2 axes",
        ),
        (
            "nullspace_damping = 5.0",
            "nullspace_damping = -5.0",
            "[dsac] nullspace_damping",
            "[0, 1e12]",
        ),
        (
            "q0 = [-0.9, 1.2, 0.8]",
            "q0 = [-0.9, 1.2, 0.8]\nmass = [1.0, 1.0]",
            "[plant] mass",
            "is a key of the paper's two-link arm",
        ),
    ];
    for (k, (from, to, key, what)) in cases.into_iter().enumerate() {
        let toml = planar3_variant(from, to);
        let m = rejected(&format!("key{k}"), &toml, &[]);
        assert!(m.contains(key) && m.contains(what), "{to}: {m}");
        let needle = to.lines().last().unwrap();
        assert!(
            m.contains(&format!("line {}", line_of(&toml, needle))),
            "{to}: {m}"
        );
    }
    // A path the robot cannot reach: the start is out of reach from every seed, the path's
    // fault, named at its centre.
    let toml = planar3_variant("center = [4.0, 1.0]", "center = [40.0, 1.0]");
    let m = rejected("reach", &toml, &[]);
    assert!(
        m.contains("[trajectory] center")
            && m.contains("the path's start (43.0000, -2.0000) m (t = 0 s) is out of reach")
            && m.contains(&format!("line {}", line_of(&toml, "center ="))),
        "{m}"
    );
    // A task axis that is no axis is a parse error at its line.
    let toml = planar3_variant("task_axes = [\"x\", \"y\"]", "task_axes = [\"x\", \"w\"]");
    let m = rejected("axis", &toml, &[]);
    assert!(
        m.contains("task_axes") && m.contains(&format!("line {}", line_of(&toml, "\"w\""))),
        "{m}"
    );
    // [campaign] draws a URDF robot's links: an extreme draw that is no valid robot is refused
    // at its key's line (a zero inertia is not positive definite).
    let toml = format!(
        "{}\n[campaign]\ninertia_scale = [0.0, 1.0]\n",
        planar3_variant("", "")
    );
    let m = rejected("campaign", &toml, &[]);
    assert!(
        m.contains("[campaign] inertia_scale")
            && m.contains("the low end of the range gives an invalid robot")
            && m.contains(&format!("line {}", line_of(&toml, "inertia_scale ="))),
        "{m}"
    );
    // [faults] has one number per joint (2N for the noise) and scales a URDF robot's links.
    let base = planar3_variant("", "");
    for (faults, key, what) in [
        (
            "noise_std = [1e-4, 1e-4, 1e-3, 1e-3]",
            "[faults] noise_std",
            "has 4 values; this arm needs 6",
        ),
        (
            "torque_limit = [100.0, 100.0]",
            "[faults] torque_limit",
            "has 2 values; this arm needs 3",
        ),
        (
            "[faults.plant]\nmass_scale = [1.0, 1.0]",
            "[faults.plant] mass_scale",
            "has 2 values; this robot has 3 links",
        ),
        (
            "[faults.plant]\nmass = [1.0, 1.0]",
            "[faults.plant] mass",
            "a URDF robot takes `mass_scale`",
        ),
        (
            "[faults.plant]\nmass_scale = [1.0, 0.0, 1.0]",
            "[faults.plant] mass_scale",
            "(0, 1e6]",
        ),
    ] {
        let toml = format!("{base}\n[faults]\n{faults}\n");
        let m = rejected("faults", &toml, &[]);
        assert!(m.contains(key) && m.contains(what), "{faults}: {m}");
    }
}

/// A fault in the URDF file is named in that file, at its line.
#[test]
fn a_bad_urdf_is_refused_at_its_line() {
    let urdf = sac_sim::robot::urdf::shipped("planar3").unwrap();
    let needle = "<mass value=\"1.005\"/>";
    assert!(urdf.contains(needle));
    let bad = urdf.replacen(needle, "<mass value=\"-1.0\"/>", 1);
    let toml = planar3_variant("", "").replace(
        &format!("{}/planar3.urdf", scenarios().join("../robots").display()),
        "robot.urdf",
    );
    assert!(toml.contains("urdf = \"robot.urdf\""));
    let m = rejected("urdf", &toml, &[("robot.urdf", &bad)]);
    assert!(
        m.contains("robot.urdf")
            && m.contains("mass")
            && m.contains(&format!("line {}", line_of(&bad, "<mass value=\"-1.0\""))),
        "{m}"
    );
    // A missing file is named too.
    let m = rejected("nofile", &toml, &[]);
    assert!(
        m.contains("robot.urdf") && m.contains("[plant] urdf"),
        "{m}"
    );
}
