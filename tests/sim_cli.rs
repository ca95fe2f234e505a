//! Bad scenarios fail with a message naming the problem, exit code 2 and no output directory;
//! campaigns, shards and merges give the same results however they are split.
#![allow(clippy::unwrap_used, clippy::panic)] // test helpers fail loudly on known-good fixtures

mod common;

use common::{line_of, rejected, temp_dir};

use sac_sim::cli::main_with;
use sac_sim::scenario::PAPER_TOML;

/// The paper file with one line replaced (the line must exist).
fn variant(from: &str, to: &str) -> String {
    assert!(PAPER_TOML.contains(from), "{from}");
    PAPER_TOML.replacen(from, to, 1)
}

#[test]
fn a_bad_value_names_the_key_and_line() {
    let toml = variant("mass = [1.5075, 1.5075]", "mass = [-1.0, 1.5075]");
    let m = rejected("value", &toml, &[]);
    assert!(
        m.contains("[plant] mass") && m.contains("(0, 1e6] kg") && m.contains("element 1 is -1"),
        "{m}"
    );
    assert!(
        m.contains(&format!("line {}", line_of(&toml, "mass = [-1.0"))),
        "{m}"
    );
}

#[test]
fn an_unknown_key_names_the_key_and_line() {
    let toml = variant("gamma_pe = [120.0", "gama_pe = [120.0");
    let m = rejected("unknown", &toml, &[]);
    assert!(m.contains("gama_pe"), "{m}");
    assert!(
        m.contains(&format!("line {}", line_of(&toml, "gama_pe"))),
        "{m}"
    );
}

#[test]
fn a_wrong_type_names_the_key() {
    let toml = variant("zeta = 0.9", "zeta = \"high\"");
    let m = rejected("type", &toml, &[]);
    assert!(
        m.contains("[reference_model] zeta")
            && m.contains(&format!("line {}", line_of(&toml, "zeta = \"high\""))),
        "{m}"
    );
}

#[test]
fn an_unreachable_corner_is_reported() {
    let toml = variant("side = 12.6", "side = 14.0");
    let m = rejected("reach", &toml, &[]);
    assert!(
        m.contains("[trajectory] side") && m.contains("beyond the arm's reach"),
        "{m}"
    );
    assert!(
        m.contains(&format!("line {}", line_of(&toml, "side = 14.0"))),
        "{m}"
    );
}

#[test]
fn a_non_positive_or_non_finite_dt_is_reported() {
    for bad in ["dt = 0.0", "dt = -0.001", "dt = nan", "dt = inf"] {
        let toml = variant("dt = 0.001", bad);
        let m = rejected("dt", &toml, &[]);
        let line = format!("line {}", line_of(&toml, bad));
        assert!(m.contains("[sim] dt") && m.contains(&line), "{bad}: {m}");
    }
}

#[test]
fn non_finite_gains_and_unknown_controllers_are_reported() {
    let m = rejected(
        "nan",
        &variant(
            "sigma_x = [0.5, 0.5, 0.5, 0.5]",
            "sigma_x = [0.5, nan, 0.5, 0.5]",
        ),
        &[],
    );
    assert!(m.contains("[dsac] sigma_x") && m.contains("finite"), "{m}");
    let dir = temp_dir("controller");
    let out = dir.join("out");
    assert_eq!(
        main_with([
            "sac-sim",
            "--controller",
            "pid",
            "--out",
            out.to_str().unwrap()
        ]),
        2
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_fuzzy_run_writes_its_curves_and_membership_figure() {
    let dir = temp_dir("fuzzy");
    let out = dir.join("out");
    assert_eq!(
        main_with([
            "sac-sim",
            "--controller",
            "fuzzy",
            "--out",
            out.to_str().unwrap()
        ]),
        0
    );
    for f in [
        "fuzzy.csv",
        "fuzzy-membership.png",
        "fuzzy-membership.svg",
        "fuzzy-path.png",
        "comparison.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let curves = std::fs::read_to_string(out.join("fuzzy-curves.csv")).unwrap();
    let mut lines = curves.lines();
    assert_eq!(lines.next(), Some("input,exact,table"));
    let rows: Vec<[f64; 3]> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    assert!(rows.len() >= 501);
    assert_eq!(rows.first().unwrap()[0], -1.25);
    assert_eq!(rows.last().unwrap()[0], 1.25);
    let step = rows[1][0] - rows[0][0];
    assert!(
        rows.windows(2)
            .all(|w| ((w[1][0] - w[0][0]) - step).abs() < 1e-12),
        "evenly spaced"
    );
    // The table is within its documented 1e-3 of the exact system everywhere on the curve.
    assert!(rows.iter().all(|r| (r[1] - r[2]).abs() <= 1e-3));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_good_run_writes_every_output() {
    let dir = temp_dir("good");
    let out = dir.join("out");
    assert_eq!(
        main_with([
            "sac-sim",
            "--controller",
            "dmsac",
            "--out",
            out.to_str().unwrap()
        ]),
        0
    );
    for f in [
        "dmsac.csv",
        "metrics.json",
        "report.md",
        "dmsac-path.png",
        "dmsac-path.svg",
        "dmsac-errors.png",
        "dmsac-errors.svg",
        "comparison.png",
        "comparison.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    assert!(
        !out.join("dsac.csv").exists(),
        "only the selected controller runs"
    );
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["dmsac"]["steps"], 60_001);
    assert_eq!(metrics["dmsac"]["overshoot_m"].as_array().unwrap().len(), 3);
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---- [faults], [campaign] and the campaign commands -------------------------------------------

use sac_sim::scenario::FAULTS_TOML;

/// The faults file with one piece replaced (it must be there).
fn faults_variant(from: &str, to: &str) -> String {
    assert!(FAULTS_TOML.contains(from), "{from}");
    FAULTS_TOML.replacen(from, to, 1)
}

/// Asserts that `m` names `key` and the line of `needle` in `toml`.
fn names_key_and_line(m: &str, key: &str, toml: &str, needle: &str) {
    assert!(m.contains(key), "{key}: {m}");
    assert!(
        m.contains(&format!("line {}", line_of(toml, needle))),
        "line of {needle}: {m}"
    );
    assert_eq!(m.lines().count(), 1, "one paragraph: {m}");
}

#[test]
fn bad_faults_and_campaign_values_name_the_key_and_line() {
    let cases = [
        (
            "noise_std = [2e-4",
            "noise_std = [-2e-4",
            "[faults] noise_std",
            "noise_std =",
        ),
        (
            "noise_std = [2e-4",
            "noise_std = [nan",
            "[faults] noise_std",
            "noise_std =",
        ),
        (
            "dropouts = [[20.0, 20.05]]",
            "dropouts = [[20.0, 19.0]]",
            "[faults] dropouts",
            "dropouts =",
        ),
        (
            "nan_bursts = [[40.0, 40.01]]",
            "nan_bursts = [[inf, 40.01]]",
            "[faults] nan_bursts",
            "nan_bursts =",
        ),
        (
            "payload_mass = 1.0",
            "payload_mass = -1.0",
            "[faults] payload_mass",
            "payload_mass = -1.0",
        ),
        (
            "delay_steps = 1",
            "delay_steps = 100000",
            "[faults] delay_steps",
            "delay_steps =",
        ),
        (
            "delay_steps = 1",
            "delay_steps = -1",
            "[faults] delay_steps",
            "delay_steps =",
        ),
        (
            "torque_limit = [1000.0, 200.0]",
            "torque_limit = [1000.0, 0.0]",
            "[faults] torque_limit",
            "torque_limit =",
        ),
        (
            "# gain_limit = 10000.0",
            "gain_limit = -1.0",
            "[faults] gain_limit",
            "gain_limit =",
        ),
        (
            "disturbance_frequency = [0.5, 1.5]",
            "disturbance_frequency = [0.5, -inf]",
            "[faults] disturbance_frequency",
            "disturbance_frequency =",
        ),
        ("seed = 7 ", "sed = 7 ", "[faults] sed", "sed = 7"),
        (
            "mass = [1.6, 1.4]",
            "mass = [0.0, 1.4]",
            "[faults.plant] mass",
            "mass = [0.0",
        ),
        ("mass = [1.6, 1.4]", "mas = [1.6, 1.4]", "mas", "mas = [1.6"),
        (
            "mass_scale = [0.7, 1.3]",
            "mass_scale = [1.3, 0.7]",
            "[campaign] mass_scale",
            "mass_scale =",
        ),
        (
            "mass_scale = [0.7, 1.3]",
            "mass_scale = [0.0, 1.3]",
            "[campaign] mass_scale",
            "mass_scale =",
        ),
        (
            "# com_scale = [0.9, 1.1]",
            "com_scale = [0.9, 2.5]",
            "[campaign] com_scale",
            "com_scale =",
        ),
        (
            "bound_m = 1.0",
            "bound_m = nan",
            "[campaign] bound_m",
            "bound_m =",
        ),
        (
            "noise_scale = [0.0, 2.0]",
            "noise_scale = [0.0, \"x\"]",
            "[campaign] noise_scale",
            "noise_scale =",
        ),
    ];
    for (k, (from, to, key, needle)) in cases.into_iter().enumerate() {
        let toml = faults_variant(from, to);
        let m = rejected(&format!("faults{k}"), &toml, &[]);
        names_key_and_line(&m, key, &toml, needle);
    }
    // A simulated arm too short for the path.
    let toml = faults_variant("mass = [1.6, 1.4]", "length = [4.0, 4.0]");
    let m = rejected("faults-reach", &toml, &[]);
    names_key_and_line(&m, "[faults.plant] length", &toml, "length = [4.0");
}

/// Runs the CLI; returns its exit code.
fn cli(args: &[&str]) -> i32 {
    let mut all = vec!["sac-sim"];
    all.extend_from_slice(args);
    main_with(all)
}

/// The faults scenario, 8 s long (campaign tests stay quick), in `dir`.
fn short_faults(dir: &std::path::Path) -> String {
    let file = dir.join("faults.toml");
    let toml = faults_variant("duration = 60.0", "duration = 8.0")
        .replace("nan_bursts = [[40.0, 40.01]]", "nan_bursts = [[4.0, 4.01]]");
    std::fs::write(&file, toml).unwrap();
    file.to_str().unwrap().to_string()
}

#[test]
fn bad_campaign_command_lines_fail_with_2_and_write_nothing() {
    let dir = temp_dir("campaign-bad");
    let scenario = short_faults(&dir);
    let paper = dir.join("paper.toml");
    std::fs::write(&paper, PAPER_TOML).unwrap();
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, "").unwrap();
    let under_file = file.join("out");
    let cases: Vec<Vec<&str>> = vec![
        vec!["--runs", "2", "--shard", "2/2"],
        vec!["--runs", "2", "--shard", "1"],
        vec!["--runs", "2", "--shard", "0/0"],
        vec!["--runs", "0"],
        vec!["--runs", "-3"],
        vec!["--runs", "2", "--controller", "pid"],
        vec!["--runs", "2", "--jobs", "0"],
        vec!["--runs", "2", "--seed", "x"],
    ];
    for extra in &cases {
        let mut args = vec![
            "campaign",
            "--scenario",
            &scenario,
            "--seed",
            "1",
            "--out",
            o,
        ];
        args.extend_from_slice(extra);
        assert_eq!(cli(&args), 2, "{extra:?}");
        assert!(!out.exists(), "{extra:?}");
    }
    // No [campaign] section; a missing file; a malformed file; an output under a regular file.
    let broken = dir.join("broken.toml");
    std::fs::write(&broken, "[sim\ndt = 1").unwrap();
    for s in [
        paper.to_str().unwrap(),
        "/nonexistent/x.toml",
        broken.to_str().unwrap(),
    ] {
        assert_eq!(
            cli(&[
                "campaign",
                "--scenario",
                s,
                "--runs",
                "2",
                "--seed",
                "1",
                "--out",
                o
            ]),
            2,
            "{s}"
        );
        assert!(!out.exists());
    }
    let u = under_file.to_str().unwrap();
    assert_eq!(
        cli(&[
            "campaign",
            "--scenario",
            &scenario,
            "--runs",
            "1",
            "--seed",
            "1",
            "--out",
            u
        ]),
        2
    );
    assert!(!under_file.exists());
    // --replay-seed needs a [campaign] section too.
    assert_eq!(
        cli(&[
            "--scenario",
            paper.to_str().unwrap(),
            "--replay-seed",
            "3",
            "--out",
            o
        ]),
        2
    );
    // Merging nothing, or an incomplete set of shards.
    let empty = dir.join("empty");
    std::fs::create_dir(&empty).unwrap();
    assert_eq!(
        cli(&["campaign-merge", empty.to_str().unwrap(), "--out", o]),
        2
    );
    let shard0 = dir.join("s0");
    assert_eq!(
        cli(&[
            "campaign",
            "--scenario",
            &scenario,
            "--runs",
            "3",
            "--seed",
            "1",
            "--shard",
            "0/2",
            "--jobs",
            "1",
            "--out",
            shard0.to_str().unwrap()
        ]),
        0
    );
    assert_eq!(
        cli(&["campaign-merge", shard0.to_str().unwrap(), "--out", o]),
        2
    );
    assert_eq!(
        cli(&[
            "campaign-merge",
            shard0.to_str().unwrap(),
            shard0.to_str().unwrap(),
            "--out",
            o
        ]),
        2
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_two_shard_merge_equals_the_unsharded_campaign_byte_for_byte() {
    let dir = temp_dir("campaign-merge");
    let scenario = short_faults(&dir);
    let path = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let base = [
        "campaign",
        "--scenario",
        &scenario,
        "--runs",
        "5",
        "--seed",
        "11",
    ];
    let with = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        cli(&a)
    };
    let (whole, one_job, s0, s1, merged) = (
        path("whole"),
        path("one-job"),
        path("s0"),
        path("s1"),
        path("merged"),
    );
    assert_eq!(with(&["--jobs", "2", "--out", &whole]), 0);
    assert_eq!(with(&["--jobs", "1", "--out", &one_job]), 0);
    assert_eq!(with(&["--shard", "1/2", "--out", &s1]), 0);
    assert_eq!(with(&["--shard", "0/2", "--out", &s0]), 0);
    assert!(
        std::path::Path::new(&s0)
            .join("shard-0-of-2.jsonl")
            .is_file()
    );
    assert!(!std::path::Path::new(&s0).join("campaign.json").exists());
    assert_eq!(cli(&["campaign-merge", &s1, &s0, "--out", &merged]), 0);
    for f in [
        "campaign.json",
        "runs.csv",
        "campaign-errors.svg",
        "campaign-errors.png",
    ] {
        let a = std::fs::read(dir.join("whole").join(f)).unwrap();
        assert_eq!(
            a,
            std::fs::read(dir.join("merged").join(f)).unwrap(),
            "{f}: merge"
        );
        assert_eq!(
            a,
            std::fs::read(dir.join("one-job").join(f)).unwrap(),
            "{f}: --jobs"
        );
    }
    let c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("whole/campaign.json")).unwrap())
            .unwrap();
    assert_eq!(c["runs"], 5);
    for name in ["dsac", "dmsac", "fuzzy"] {
        let r = &c["results"][name];
        assert_eq!(r["runs"], 5, "{name}");
        let (p50, p95, max) = (
            r["rms_error_m"]["p50"].as_f64().unwrap(),
            r["rms_error_m"]["p95"].as_f64().unwrap(),
            r["rms_error_m"]["max"].as_f64().unwrap(),
        );
        assert!(0.0 < p50 && p50 <= p95 && p95 <= max, "{name}: {r}");
        assert_eq!(r["worst"]["rms_error_m"].as_f64().unwrap(), max);
    }
    // The worst run replays exactly: the plain harness on that seed gives the same RMS error.
    let worst = c["results"]["dmsac"]["worst"]["seed"]
        .as_u64()
        .unwrap()
        .to_string();
    let replay = path("replay");
    assert_eq!(
        cli(&[
            "--scenario",
            &scenario,
            "--replay-seed",
            &worst,
            "--controller",
            "dmsac",
            "--out",
            &replay
        ]),
        0
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("replay/metrics.json")).unwrap())
            .unwrap();
    assert_eq!(
        m["dmsac"]["rms_error_m"],
        c["results"]["dmsac"]["rms_error_m"]["max"]
    );
    assert_eq!(m["dmsac"]["fault_steps"], 10, "the 10-sample NaN burst");
    // Another seed, another campaign.
    let other = path("other");
    let mut a = base.to_vec();
    a[6] = "12";
    a.extend_from_slice(&["--out", &other]);
    assert_eq!(cli(&a), 0);
    assert_ne!(
        std::fs::read(dir.join("whole/runs.csv")).unwrap(),
        std::fs::read(dir.join("other/runs.csv")).unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_faulted_run_is_reproducible_and_counts_its_fault_steps() {
    let dir = temp_dir("faulted");
    let scenario = dir.join("faults.toml");
    // 45 s: past the NaN burst at 40 s.
    std::fs::write(
        &scenario,
        faults_variant("duration = 60.0", "duration = 45.0"),
    )
    .unwrap();
    let s = scenario.to_str().unwrap();
    let (a, b) = (dir.join("a"), dir.join("b"));
    for out in [&a, &b] {
        assert_eq!(cli(&["--scenario", s, "--out", out.to_str().unwrap()]), 0);
    }
    for f in ["dsac.csv", "fuzzy.csv", "dmsac.csv", "metrics.json"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("metrics.json")).unwrap()).unwrap();
    for name in ["dsac", "dmsac", "fuzzy"] {
        assert_eq!(m[name]["fault_steps"], 10, "{name}");
        assert!(
            m[name]["rms_error_m"].as_f64().unwrap() < 0.2,
            "{name}: {}",
            m[name]
        );
        // The actuator clamp holds the logged (commanded) torque within the limit too.
        let peak = &m[name]["peak_torque_nm"];
        assert!(peak[0].as_f64().unwrap() <= 1000.0 && peak[1].as_f64().unwrap() <= 200.0);
    }
    // The paper's metrics.json has no fault_steps key.
    let plain = dir.join("plain");
    assert_eq!(
        cli(&["--controller", "dmsac", "--out", plain.to_str().unwrap()]),
        0
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(plain.join("metrics.json")).unwrap())
            .unwrap();
    assert!(m["dmsac"].get("fault_steps").is_none());
    std::fs::remove_dir_all(&dir).unwrap();
}
