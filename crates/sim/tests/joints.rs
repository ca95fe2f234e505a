//! `[plant]`'s joint terms and `[sim] plant_substeps` through the scenario file: what they do to
//! a run, what a URDF robot's `<limit>` and `<dynamics>` give, and every refusal at its line.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test fixtures

use sac_sim::run::{ControllerName, Run, RunOptions, simulate_named};
use sac_sim::scenario::{AnyPrepared, LoadedScenario, PAPER_TOML};

/// The paper's scenario, `duration` seconds, with `plant` keys added to `[plant]` and `sim` to
/// `[sim]`.
fn paper(duration: f64, plant: &str, sim: &str) -> String {
    PAPER_TOML
        .replacen(
            "duration = 60.0",
            &format!("duration = {duration}\n{sim}"),
            1,
        )
        .replacen("[plant]\n", &format!("[plant]\n{plant}\n"), 1)
}

fn dsac(toml: &str) -> Run {
    let s = LoadedScenario::parse("joints.toml", "joints", toml).unwrap();
    let p = s.prepare().unwrap();
    simulate_named(
        &p,
        ControllerName::Dsac,
        RunOptions {
            faults: p.faults.as_ref(),
            figure_rows: 0,
        },
        None,
    )
    .unwrap()
    .unwrap()
}

fn refused(toml: &str) -> String {
    let s = LoadedScenario::parse("joints.toml", "joints", toml).unwrap();
    match s.prepare_any() {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted"),
    }
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn zero_terms_change_no_bit_and_friction_costs_tracking() {
    let plain = dsac(&paper(3.0, "", ""));
    let zero = dsac(&paper(
        3.0,
        "damping = [0.0, 0.0]\nfriction = [0.0, 0.0]\narmature = [0.0, 0.0]",
        "",
    ));
    assert_eq!(plain.metrics, zero.metrics);
    assert_eq!(plain.rows, zero.rows);
    // Friction and armature the controller does not know: it still tracks, with more error.
    let rough = dsac(&paper(
        3.0,
        "damping = [2.0, 1.0]\nfriction = [5.0, 2.0]\narmature = [0.5, 0.2]",
        "plant_substeps = 2",
    ));
    assert!(rough.metrics.diverged_at_s.is_none());
    assert!(
        rough.metrics.rms_error_m > plain.metrics.rms_error_m,
        "{} vs {}",
        rough.metrics.rms_error_m,
        plain.metrics.rms_error_m
    );
    assert_eq!(rough.limit_steps, None);
}

#[test]
fn sub_steps_converge_to_the_fine_solution() {
    // Stiff friction near rest: the error of the run against a finely sub-stepped one falls as
    // the sub-steps grow.
    let terms = "friction = [20.0, 8.0]\nfriction_velocity = [0.01, 0.01]";
    let run = |k: u32| dsac(&paper(2.0, terms, &format!("plant_substeps = {k}")));
    let fine = run(64);
    let (coarse, finer) = (run(4), run(16));
    assert!(
        (coarse.metrics.rms_error_m - fine.metrics.rms_error_m).abs()
            >= (finer.metrics.rms_error_m - fine.metrics.rms_error_m).abs(),
        "{} {} {}",
        coarse.metrics.rms_error_m,
        finer.metrics.rms_error_m,
        fine.metrics.rms_error_m
    );
}

#[test]
fn joint_keys_are_refused_at_their_lines() {
    for (plant, sim, key, wanted) in [
        (
            "damping = [1.0]",
            "",
            "[plant] damping",
            "has 1 values; this arm has 2 joints",
        ),
        ("friction = [-1.0, 0.0]", "", "[plant] friction", "[0, 1e9]"),
        (
            "friction_velocity = [0.0, 0.1]",
            "",
            "[plant] friction_velocity",
            "(0, 1e6]",
        ),
        (
            "joint_limits = \"off\"",
            "",
            "[plant] joint_limits",
            "is a key of a URDF robot",
        ),
        (
            "",
            "plant_substeps = 0",
            "[sim] plant_substeps",
            "from 1 to 1000",
        ),
        // f / v_s = 1e5 N·m·s/rad on joint 2's inertia of about 10 kg·m²: too stiff for 1 ms
        // steps.
        (
            "friction = [0.0, 100.0]\nfriction_velocity = [0.05, 0.001]",
            "",
            "[plant] friction",
            "integrate with `[sim] plant_substeps = ",
        ),
    ] {
        let toml = paper(1.0, plant, sim);
        let m = refused(&toml);
        let needle = if plant.is_empty() {
            sim
        } else {
            plant.lines().next().unwrap()
        };
        assert!(
            m.contains(key)
                && m.contains(wanted)
                && m.contains(&format!("line {}", line_of(&toml, needle))),
            "{plant} {sim}: {m}"
        );
    }
    // The sub-steps the refusal names are enough.
    let stiff = "friction = [0.0, 100.0]\nfriction_velocity = [0.05, 0.001]";
    let m = refused(&paper(1.0, stiff, ""));
    let k: u32 = m
        .split("plant_substeps = ")
        .nth(1)
        .unwrap()
        .split('`')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let enough = paper(1.0, stiff, &format!("plant_substeps = {k}"));
    assert!(
        LoadedScenario::parse("j.toml", "j", &enough)
            .unwrap()
            .prepare()
            .is_ok()
    );
    let short = paper(1.0, stiff, &format!("plant_substeps = {}", k - 1));
    assert!(
        LoadedScenario::parse("j.toml", "j", &short)
            .unwrap()
            .prepare()
            .is_err()
    );
}

/// The joint terms and limits of a prepared scenario.
type Setup = (Vec<[f64; 4]>, Option<Vec<f64>>, Option<Vec<f64>>);

/// The [`Setup`] of `p`.
fn setup(p: &AnyPrepared) -> Setup {
    let j = p.joint_terms();
    (
        (0..p.joints())
            .map(|i| [j.damping[i], j.friction[i], j.lower[i], j.upper[i]])
            .collect(),
        p.torque_limit(),
        p.velocity_limit(),
    )
}

#[test]
fn a_urdf_robot_s_limits_and_dynamics_are_its_defaults() {
    let dir = std::env::temp_dir().join(format!("sac-joints-urdf-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = sac_sim::robot::urdf::shipped("planar3")
        .unwrap()
        .replacen(
            "<axis xyz=\"0 0 1\"/>",
            "<axis xyz=\"0 0 1\"/>\n    <dynamics damping=\"0.7\" friction=\"1.5\"/>",
            1,
        )
        .replacen("type=\"continuous\"", "type=\"revolute\"", 2)
        .replacen(
            "<axis xyz=\"0 0 1\"/>\n    <dynamics",
            "<axis xyz=\"0 0 1\"/>\n    <limit lower=\"-2\" upper=\"2\" effort=\"300\" velocity=\"3\"/>\n    <dynamics",
            1,
        );
    std::fs::write(dir.join("robot.urdf"), &urdf).unwrap();
    let base = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/planar3.toml"),
    )
    .unwrap()
    .replace("\"../robots/planar3.urdf\"", "\"robot.urdf\"")
    .replace("duration = 60.0", "duration = 0.5");
    let prepare = |toml: &str| {
        let file = dir.join("s.toml");
        std::fs::write(&file, toml).unwrap();
        LoadedScenario::read(&file).unwrap().prepare_any()
    };
    let (terms, effort, velocity) = setup(&prepare(&base).unwrap());
    // Joint 1: <dynamics>, <limit>; joint 2 revolute without <limit> (no range); joint 3
    // continuous.
    assert_eq!(terms[0], [0.7, 1.5, -2.0, 2.0]);
    assert_eq!(terms[1][..2], [0.0, 0.0]);
    assert!(terms[1][2].is_infinite() && terms[2][3].is_infinite());
    assert_eq!(effort, Some(vec![300.0, 1e9, 1e9]));
    assert_eq!(velocity, Some(vec![3.0, 1e6, 1e6]));
    // Scenario keys override <dynamics>; "off" drops the limits.
    let over = base.replacen(
        "[plant]\n",
        "[plant]\ndamping = [0.1, 0.2, 0.3]\njoint_limits = \"off\"\n",
        1,
    );
    let (terms, effort, velocity) = setup(&prepare(&over).unwrap());
    assert_eq!(terms[0][..2], [0.1, 1.5]);
    assert!(terms[0][2].is_infinite());
    assert_eq!((effort, velocity), (None, None));
    // A start outside a range is refused at q0 (the start's joint 1 is near −0.9 rad).
    std::fs::write(
        dir.join("robot.urdf"),
        urdf.replace("lower=\"-2\" upper=\"2\"", "lower=\"-0.5\" upper=\"0.5\""),
    )
    .unwrap();
    let m = match prepare(&base) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a start outside the range was accepted"),
    };
    assert!(
        m.contains("[plant] q0") && m.contains("outside its range [-0.5, 0.5]"),
        "{m}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
