//! Monte Carlo campaigns of URDF robots: the same campaign whatever the job count and the
//! sharding, each run replayed exactly from its seed, and every extreme draw checked before a
//! run starts.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test fixtures

use std::fs;
use std::path::{Path, PathBuf};

use sac_sim::scenario::{AnyPrepared, LoadedScenario};

// The workspace's test helpers: scratch directories, the CLI in-process, the line of a needle.
#[path = "../../../tests/common/mod.rs"]
mod common;
use common::{cli, line_of, temp_dir};

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The shipped scenario `name`, `duration` seconds long, its robot files found where they are
/// shipped, with `extra` appended.
fn shipped(name: &str, duration: f64, extra: &str) -> String {
    let text = fs::read_to_string(crate_dir().join(format!("scenarios/{name}.toml"))).unwrap();
    let robots = crate_dir().join("robots");
    let text = text
        .replace("../robots/", &format!("{}/", robots.display()))
        .replacen("duration = 60.0", &format!("duration = {duration}"), 1);
    format!("{text}\n{extra}")
}

/// planar3's uncertainty: every key of `[campaign]` that draws a robot, noise to vary.
const PLANAR3_CAMPAIGN: &str = "[faults]
noise_std = [1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3]

[campaign]
mass_scale = [0.8, 1.2]
com_scale = [0.9, 1.1]
inertia_scale = [0.7, 1.3]
payload_mass = [0.0, 2.0]
payload_time = [0.5, 1.5]
noise_scale = [0.0, 2.0]
";

fn write(dir: &Path, name: &str, text: &str) -> String {
    let file = dir.join(name);
    fs::write(&file, text).unwrap();
    file.to_str().unwrap().to_string()
}

#[test]
fn a_urdf_campaign_is_the_same_for_any_jobs_and_shards_and_replays_each_run() {
    let dir = temp_dir("urdf-campaign");
    let scenario = write(
        &dir,
        "planar3.toml",
        &shipped("planar3", 2.0, PLANAR3_CAMPAIGN),
    );
    let path = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let campaign = |extra: &[&str]| {
        let mut a = vec![
            "campaign",
            "--scenario",
            &scenario,
            "--runs",
            "6",
            "--seed",
            "5",
        ];
        a.extend_from_slice(extra);
        cli(&a)
    };
    let (two, one, s0, s1, merged) = (
        path("two"),
        path("one"),
        path("s0"),
        path("s1"),
        path("merged"),
    );
    assert_eq!(campaign(&["--jobs", "2", "--out", &two]), 0);
    assert_eq!(campaign(&["--jobs", "1", "--out", &one]), 0);
    assert_eq!(
        campaign(&["--shard", "0/2", "--jobs", "2", "--out", &s0]),
        0
    );
    assert_eq!(
        campaign(&["--shard", "1/2", "--jobs", "1", "--out", &s1]),
        0
    );
    assert_eq!(cli(&["campaign-merge", &s0, &s1, "--out", &merged]), 0);
    for f in ["campaign.json", "runs.csv"] {
        let a = fs::read(dir.join("two").join(f)).unwrap();
        assert_eq!(a, fs::read(dir.join("one").join(f)).unwrap(), "{f}: --jobs");
        assert_eq!(
            a,
            fs::read(dir.join("merged").join(f)).unwrap(),
            "{f}: merge"
        );
    }
    // Every run of every controller stayed bounded, and the draws differ from run to run.
    let csv = fs::read_to_string(dir.join("two/runs.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 6 * 3);
    assert!(rows.iter().all(|r| r[6] == "true"), "{csv}");
    let dsac: Vec<&str> = rows
        .iter()
        .filter(|r| r[2] == "dsac")
        .map(|r| r[3])
        .collect();
    assert!(dsac.windows(2).all(|w| w[0] != w[1]), "{dsac:?}");
    // Run 4 replayed from its seed: its row, metric for metric.
    let row = rows.iter().find(|r| r[0] == "4" && r[2] == "dsac").unwrap();
    let replay = path("replay");
    assert_eq!(
        cli(&[
            "--scenario",
            &scenario,
            "--replay-seed",
            row[1],
            "--controller",
            "dsac",
            "--out",
            &replay
        ]),
        0
    );
    let m: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("replay/metrics.json")).unwrap())
            .unwrap();
    for (column, key) in [(3, "rms_error_m"), (5, "max_error_m")] {
        assert_eq!(
            m["dsac"][key].as_f64().unwrap().to_string(),
            row[column],
            "{key}"
        );
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_puma560_campaign_runs_in_three_task_axes() {
    let dir = temp_dir("puma-campaign");
    let scenario = write(
        &dir,
        "puma560.toml",
        &shipped(
            "puma560",
            1.0,
            "[campaign]\nmass_scale = [0.9, 1.1]\npayload_mass = [0.0, 1.0]\n",
        ),
    );
    let out = dir.join("c");
    let args = [
        "campaign",
        "--scenario",
        &scenario,
        "--runs",
        "2",
        "--seed",
        "1",
        "--controller",
        "dsac",
        "--out",
        out.to_str().unwrap(),
    ];
    assert_eq!(cli(&args), 0);
    let c: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("campaign.json")).unwrap()).unwrap();
    assert_eq!(c["results"]["dsac"]["runs"], 2, "{c}");
    fs::remove_dir_all(&dir).unwrap();
}

/// The message of a scenario `text` refused when prepared.
fn refusal(text: &str) -> String {
    match LoadedScenario::parse("s.toml", "s", text).and_then(|s| s.prepare_any()) {
        Err(e) => e.to_string(),
        Ok(AnyPrepared::Paper(_) | AnyPrepared::Chain(_)) => panic!("accepted: {text}"),
    }
}

#[test]
fn every_extreme_draw_of_a_urdf_robot_is_checked_at_its_key() {
    for (campaign, key, what) in [
        (
            "inertia_scale = [0.0, 1.0]",
            "inertia_scale",
            "the low end of the range gives an invalid robot: joint 0: `link.inertia` is not positive definite",
        ),
        (
            "mass_scale = [0.5, 1e6]",
            "mass_scale",
            "the high end of the range gives link 1 a mass of",
        ),
        (
            "com_scale = [1.0, 1e6]",
            "com_scale",
            "the high end of the range gives link 1 a centre-of-mass coordinate of",
        ),
        (
            "inertia_scale = [1.0, 1e6]\nmass_scale = [1.0, 1e6]",
            "mass_scale",
            "a mass of",
        ),
        (
            "payload_mass = [0.0, 2e6]",
            "payload_mass",
            "must be finite and in [0, 1e6] kg",
        ),
        ("mass_scale = [1.2, 0.8]", "mass_scale", "low ≤ high"),
        (
            "damping_scale = [-1.0, 1.0]",
            "damping_scale",
            "must be finite and in [0, 1e6]",
        ),
        (
            "friction_scale = [1.0, 0.5]",
            "friction_scale",
            "low ≤ high",
        ),
        (
            "armature_scale = [0.0, 1e7]",
            "armature_scale",
            "must be finite and in [0, 1e6]",
        ),
    ] {
        let text = shipped("planar3", 1.0, &format!("[campaign]\n{campaign}\n"));
        let m = refusal(&text);
        let needle = format!("{key} =");
        assert!(
            m.contains(&format!("[campaign] {key}"))
                && m.contains(what)
                && m.contains(&format!("line {}", line_of(&text, &needle))),
            "{campaign}: {m}"
        );
    }
    // A valid section is accepted, whatever its keys.
    let text = shipped(
        "planar3",
        1.0,
        "[campaign]\nmass_scale = [0.5, 2.0]\ncom_scale = [0.0, 1.5]\ninertia_scale = [0.1, 3.0]\npayload_mass = [0.0, 5.0]\ndamping_scale = [0.0, 2.0]\nfriction_scale = [0.0, 2.0]\narmature_scale = [0.0, 2.0]\n",
    );
    let prepared = LoadedScenario::parse("s.toml", "s", &text)
        .and_then(|s| s.prepare_any())
        .unwrap();
    assert!(matches!(prepared, AnyPrepared::Chain(_)));
}

/// planar3 with joint friction, damping and armature, and a campaign over all of them.
fn planar3_with_friction(campaign: &str) -> String {
    let text = shipped(
        "planar3",
        2.0,
        &format!(
            "[faults]\nnoise_std = [1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3]\n\n[campaign]\n{campaign}\n"
        ),
    );
    text.replacen(
        "[plant]\n",
        "[plant]\ndamping = [0.5, 0.4, 0.2]\nfriction = [1.0, 0.8, 0.3]\narmature = [0.05, 0.04, 0.02]\n",
        1,
    )
}

#[test]
fn a_urdf_campaign_with_friction_is_reproducible_and_draws_the_joint_terms() {
    let dir = temp_dir("friction-campaign");
    let scenario = write(
        &dir,
        "friction.toml",
        &planar3_with_friction(
            "mass_scale = [0.8, 1.2]\npayload_mass = [0.0, 1.0]\npayload_time = [0.5, 1.5]\ndamping_scale = [0.5, 1.5]\nfriction_scale = [0.7, 1.3]\narmature_scale = [0.5, 2.0]",
        ),
    );
    let path = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let campaign = |extra: &[&str]| {
        let mut a = vec![
            "campaign",
            "--scenario",
            &scenario,
            "--runs",
            "4",
            "--seed",
            "9",
        ];
        a.extend_from_slice(extra);
        cli(&a)
    };
    let (two, s0, s1, merged) = (path("two"), path("s0"), path("s1"), path("merged"));
    assert_eq!(campaign(&["--jobs", "2", "--out", &two]), 0);
    assert_eq!(
        campaign(&["--shard", "0/2", "--jobs", "1", "--out", &s0]),
        0
    );
    assert_eq!(
        campaign(&["--shard", "1/2", "--jobs", "1", "--out", &s1]),
        0
    );
    assert_eq!(cli(&["campaign-merge", &s1, &s0, "--out", &merged]), 0);
    for f in ["campaign.json", "runs.csv"] {
        assert_eq!(
            fs::read(dir.join("two").join(f)).unwrap(),
            fs::read(dir.join("merged").join(f)).unwrap(),
            "{f}"
        );
    }
    // The joint factors change the runs: the same campaign without them differs.
    let plain = write(
        &dir,
        "plain.toml",
        &planar3_with_friction(
            "mass_scale = [0.8, 1.2]\npayload_mass = [0.0, 1.0]\npayload_time = [0.5, 1.5]",
        ),
    );
    let other = path("plain");
    assert_eq!(
        cli(&[
            "campaign",
            "--scenario",
            &plain,
            "--runs",
            "4",
            "--seed",
            "9",
            "--out",
            &other
        ]),
        0
    );
    assert_ne!(
        fs::read(dir.join("two/runs.csv")).unwrap(),
        fs::read(dir.join("plain/runs.csv")).unwrap()
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_joint_factors_are_held_to_the_plants_bounds_and_step() {
    // Friction near rest is a damper of f / v_s: ten thousand times the friction is too stiff
    // for one plant step of 1 ms on the wrist's inertia.
    let text = planar3_with_friction("friction_scale = [1.0, 1e4]");
    let m = refusal(&text);
    assert!(
        m.contains("[campaign] friction_scale")
            && m.contains("too stiff for RK4")
            && m.contains("plant_substeps =")
            && m.contains(&format!("line {}", line_of(&text, "friction_scale ="))),
        "{m}"
    );
    let text = planar3_with_friction("damping_scale = [1.0, 1e6]");
    let m = refusal(&text);
    assert!(m.contains("[campaign] damping_scale"), "{m}");
    let text = planar3_with_friction("armature_scale = [0.0, 1e6]").replacen(
        "armature = [0.05, 0.04, 0.02]",
        "armature = [2000.0, 0.04, 0.02]",
        1,
    );
    let m = refusal(&text);
    assert!(
        m.contains("[campaign] armature_scale")
            && m.contains("the high end of the range gives joint 1 an armature of"),
        "{m}"
    );
    // Within one plant step, the same ranges pass.
    let text = planar3_with_friction(
        "friction_scale = [0.0, 10.0]\ndamping_scale = [0.0, 10.0]\narmature_scale = [0.0, 10.0]\nmass_scale = [0.5, 1.5]",
    );
    LoadedScenario::parse("s.toml", "s", &text)
        .and_then(|s| s.prepare_any())
        .unwrap();
}
