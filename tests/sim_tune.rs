//! The gain tuner (`sac-sim tune`): it finds the optimum of a problem scanned exhaustively, its
//! result depends on the seed only, its `tuned.toml` runs to the metrics it reports, a diverging
//! candidate scores +∞, and every bad `[tune]` value is refused with its key and line, nothing
//! written.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test fixtures

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::{cli, line_of, refused, temp_dir};
use indicatif::ProgressBar;
use sac_sim::run::ControllerName;
use sac_sim::scenario::tune::TuneSpec;
use sac_sim::scenario::{LoadedScenario, PAPER_TOML, Prepared};
use sac_sim::tune::Tuning;
use sac_sim::tune::search::best;
use serde_json::Value;

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/sim/scenarios")
}

/// The paper's scenario, `duration` seconds long, with `tune` appended (a `[tune]` section).
fn paper(duration: f64, tune: &str) -> String {
    let text = PAPER_TOML.replace("duration = 60.0", &format!("duration = {duration:?}"));
    assert_ne!(text, PAPER_TOML);
    format!("{text}\n{tune}\n")
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(path).unwrap()).unwrap()
}

/// The paper-arm scenario `text`, prepared, and its `[tune]` for `name`, validated.
fn problem(text: &str, name: ControllerName) -> (LoadedScenario, Prepared, TuneSpec) {
    let scenario = LoadedScenario::parse("t.toml", "t", text).unwrap();
    let prepared = scenario.prepare().unwrap();
    let section = scenario.section(name.as_str()).unwrap();
    let spec = scenario
        .scenario
        .tune
        .clone()
        .unwrap()
        .validate(&scenario.source, &section, true, false, None)
        .unwrap();
    (scenario, prepared, spec)
}

fn tune(scenario: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "tune",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    assert_eq!(cli(&args), 0, "{args:?}");
}

#[test]
fn the_tuner_finds_the_optimum_of_a_problem_scanned_exhaustively() {
    // The fuzzy controller's two output scales (positions, velocities) on the first 20 s of the
    // paper's square, trading the RMS error against the peak torque: stiffer and better damped
    // tracks closer but pushes harder. The scan puts the optimum inside the box, near factors
    // (10^0.35, 10^0.99).
    let text = paper(
        20.0,
        r#"[tune]
parameters = ["output_scale"]
range = [0.1, 10.0]
objective = { rms_error = 1.0, peak_torque = 2e-5 }
budget = 300
"#,
    );
    let (scenario, prepared, spec) = problem(&text, ControllerName::Fuzzy);
    let tuning = Tuning::new(
        &scenario,
        &prepared,
        ControllerName::Fuzzy,
        spec,
        vec![None],
    )
    .unwrap();
    // The exhaustive scan: a 41 × 41 grid over the box, log10 factors from −1 to 1.
    let steps = 41;
    let at = |i: usize| -1.0 + 2.0 * i as f64 / (steps - 1) as f64;
    let mut grid_best = (f64::INFINITY, [0.0, 0.0]);
    for i in 0..steps {
        for j in 0..steps {
            let x = [at(i), at(j)];
            let s = tuning.assess(&tuning.section_at(&x)).score;
            if s < grid_best.0 {
                grid_best = (s, x);
            }
        }
    }
    assert!(grid_best.0.is_finite());
    let found = tuning.search(1, 2, &ProgressBar::hidden()).unwrap();
    let b = &found[best(&found).unwrap()];
    // The search's best is at least as good as the grid's (to 1e-4), and within one grid cell
    // of it (0.05 decade).
    assert!(
        b.score <= grid_best.0 * (1.0 + 1e-4),
        "swarm {} at {:?}, grid {} at {:?}",
        b.score,
        b.point,
        grid_best.0,
        grid_best.1
    );
    for (x, g) in b.point.iter().zip(grid_best.1) {
        assert!((x - g).abs() <= 0.05, "{:?} vs {:?}", b.point, grid_best.1);
    }
    // And the start (the file's values) is no better than either.
    assert!(found[0].score > b.score);
}

#[test]
fn the_same_seed_gives_the_same_tune_json_on_one_and_two_threads() {
    let dir = temp_dir("seed");
    let file = write(
        &dir,
        "short.toml",
        &paper(
            6.0,
            "[tune]\nparameters = [\"gamma_pe\", \"sigma_e\"]\nbudget = 40\n",
        ),
    );
    let out = |tag: &str| dir.join(tag);
    tune(
        &file,
        &out("one"),
        &["--controller", "dmsac", "--seed", "4", "--jobs", "1"],
    );
    tune(
        &file,
        &out("two"),
        &["--controller", "dmsac", "--seed", "4", "--jobs", "2"],
    );
    tune(
        &file,
        &out("other"),
        &["--controller", "dmsac", "--seed", "5", "--jobs", "2"],
    );
    let read = |tag: &str| fs::read(out(tag).join("tune.json")).unwrap();
    assert_eq!(
        read("one"),
        read("two"),
        "the thread count changed tune.json"
    );
    assert_ne!(
        read("one"),
        read("other"),
        "the seed did not change the search"
    );
    let report = json(&out("one").join("tune.json"));
    // Four dimensions: 16 particles, one generation of the swarm in 3/4 of 40 (30), and the 24
    // evaluations left for the simplex.
    assert_eq!(report["search"]["particles"], 16);
    assert_eq!(report["search"]["generations"], 1);
    assert_eq!(report["search"]["polish"], 24);
    let n = report["scores"].as_array().unwrap().len();
    assert!(n > 16 + 5 && n <= 40, "{n}");
    assert_eq!(report["search"]["evaluations"], n);
    for name in ["tuned.toml", "tune-convergence.png", "tune-convergence.svg"] {
        assert!(out("one").join(name).is_file(), "{name}");
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// `metrics.json`'s entry for `controller`, without the fault count (tune.json has none).
fn sim_metrics(dir: &Path, controller: &str) -> Value {
    let mut m = json(&dir.join("metrics.json"))[controller].clone();
    m.as_object_mut().unwrap().remove("fault_steps");
    m
}

#[test]
fn tuned_toml_runs_to_the_best_metrics_and_keeps_the_comments() {
    // A URDF robot under faults: the tuned file lives elsewhere, so its relative URDF path must
    // be rewritten, and its run must replay the faults as the search saw them.
    let dir = temp_dir("tuned");
    let urdf = fs::read_to_string(scenarios().join("../robots/planar3.urdf")).unwrap();
    fs::create_dir_all(dir.join("robots")).unwrap();
    fs::write(dir.join("robots/planar3.urdf"), urdf).unwrap();
    let shipped = fs::read_to_string(scenarios().join("planar3.toml")).unwrap();
    // Its own [tune] replaced by the one below.
    let text = shipped
        .split("\n[tune]")
        .next()
        .unwrap()
        .replace("duration = 60.0", "duration = 8.0")
        .replace("../robots/planar3.urdf", "robots/planar3.urdf");
    let text = format!(
        "{text}\n[faults]\nseed = 3\nnoise_std = [1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3]\n\n[tune]\nparameters = [\"gamma_pe\", \"nullspace_damping\"]\nbudget = 20\n"
    );
    let file = write(&dir, "arm.toml", &text);
    let out = dir.join("tuned");
    tune(&file, &out, &["--controller", "dsac", "--seed", "2"]);
    let tuned = fs::read_to_string(out.join("tuned.toml")).unwrap();
    assert!(tuned.contains("# the end-effector's link"), "comments kept");
    assert!(tuned.contains("# Tuned by `sac-sim tune"));
    let report = json(&out.join("tune.json"));
    let factor = report["parameters"][0]["factor"].as_f64().unwrap();
    assert_ne!(factor, 1.0, "the search moved gamma_pe");
    let ran = dir.join("ran");
    assert_eq!(
        cli(&[
            "--scenario",
            out.join("tuned.toml").to_str().unwrap(),
            "--controller",
            "dsac",
            "--out",
            ran.to_str().unwrap()
        ]),
        0
    );
    assert_eq!(sim_metrics(&ran, "dsac"), report["best"]["metrics"]);
    // The start's metrics are the original file's run.
    let original = dir.join("original");
    assert_eq!(
        cli(&[
            "--scenario",
            file.to_str().unwrap(),
            "--controller",
            "dsac",
            "--out",
            original.to_str().unwrap()
        ]),
        0
    );
    assert_eq!(sim_metrics(&original, "dsac"), report["start"]["metrics"]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_diverging_candidate_scores_infinity_and_the_search_goes_on() {
    let text = paper(
        5.0,
        "[tune]\nparameters = [\"gamma_pe\", \"gamma_ie\"]\nrange = [1e-3, 1e8]\nbudget = 48\n",
    );
    let (scenario, prepared, spec) = problem(&text, ControllerName::Dsac);
    let tuning = Tuning::new(&scenario, &prepared, ControllerName::Dsac, spec, vec![None]).unwrap();
    // Every γ_Pe and γ_Ie eight decades up: the closed loop blows up.
    let huge = tuning.section_at(&[8.0; 4]);
    let run = tuning.run(&huge, None, 0).unwrap();
    assert!(run.diverged(), "{:?}", run.metrics);
    assert_eq!(tuning.assess(&huge).score, f64::INFINITY);
    // In a search over that range some candidates diverge; the others are scored.
    let dir = temp_dir("diverge");
    let file = write(&dir, "div.toml", &text);
    tune(&file, &dir.join("out"), &["--controller", "dsac"]);
    let report = json(&dir.join("out/tune.json"));
    let scores = report["scores"].as_array().unwrap();
    assert!(scores.iter().any(Value::is_null), "no candidate diverged");
    assert!(scores.iter().filter(|s| s.is_f64()).count() > 1);
    assert!(
        report["best"]["score"].as_f64().unwrap() <= report["start"]["score"].as_f64().unwrap()
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_scenario_with_a_tune_section_still_runs() {
    let dir = temp_dir("ignored");
    let file = write(&dir, "t.toml", &paper(2.0, "[tune]\nbudget = 5\n"));
    let out = dir.join("out");
    assert_eq!(
        cli(&[
            "--scenario",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap()
        ]),
        0
    );
    assert!(out.join("metrics.json").is_file());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_tune_values_name_the_key_and_line_and_write_nothing() {
    let faults = fs::read_to_string(scenarios().join("faults.toml")).unwrap();
    let no_campaign = match faults.find("\n[campaign]") {
        Some(i) => faults[..i].to_string(),
        None => panic!("faults.toml has a [campaign]"),
    };
    let cases: Vec<(&str, String, &str, &str)> = vec![
        (
            "unknown",
            paper(2.0, "[tune]\nparameters = [\"gamma_pe\", \"gamma_zz\"]"),
            "`gamma_zz` is not a number key of [dsac]",
            "parameters",
        ),
        (
            "twice",
            paper(2.0, "[tune]\nparameters = [\"sigma_e\", \"sigma_e\"]"),
            "listed twice",
            "parameters",
        ),
        (
            "empty list",
            paper(2.0, "[tune]\nparameters = []"),
            "is empty",
            "parameters",
        ),
        (
            "zero value",
            paper(2.0, "[tune]\nparameters = [\"nullspace_damping\"]"),
            "nullspace_damping is 0",
            "parameters",
        ),
        (
            "empty range",
            paper(2.0, "[tune]\nrange = [1.0, 1.0]"),
            "low < high",
            "range",
        ),
        (
            "inverted range",
            paper(2.0, "[tune]\nrange = [10.0, 0.1]"),
            "low ≤ 1 ≤ high",
            "range",
        ),
        (
            "zero range",
            paper(2.0, "[tune]\nrange = [0.0, 10.0]"),
            "must be finite and in",
            "range",
        ),
        (
            "budget 0",
            paper(2.0, "[tune]\nbudget = 0"),
            "from 1 to",
            "budget",
        ),
        (
            "negative weight",
            paper(2.0, "[tune]\nobjective = { rms_error = -1.0 }"),
            "rms_error = -1",
            "objective",
        ),
        (
            "zero weights",
            paper(
                2.0,
                "[tune]\nobjective = { rms_error = 0.0, overshoot = 0.0 }",
            ),
            "every weight is 0",
            "objective",
        ),
        (
            "target without weight",
            paper(
                2.0,
                "[tune]\nobjective = { rms_error = 1.0, overshoot_target = 0.1 }",
            ),
            "overshoot weight is 0",
            "objective",
        ),
        (
            "robust without campaign",
            format!("{no_campaign}\n[tune]\nrobust_runs = 5\n"),
            "needs a [campaign] section",
            "robust_runs",
        ),
    ];
    let dir = temp_dir("bad-tune");
    for (tag, text, message, key) in &cases {
        let file = write(&dir, "bad.toml", text);
        let out = dir.join("out");
        refused(
            &dir,
            &[
                "tune",
                "--scenario",
                file.to_str().unwrap(),
                "--controller",
                "dsac",
                "--out",
                out.to_str().unwrap(),
            ],
        );
        let s = LoadedScenario::parse("bad.toml", "bad", text).unwrap();
        let e = s
            .scenario
            .tune
            .clone()
            .unwrap_or_default()
            .validate(
                &s.source,
                &s.section("dsac").unwrap(),
                true,
                s.scenario.campaign.is_some(),
                None,
            )
            .unwrap_err();
        let m = e.to_string();
        assert!(m.contains(message), "{tag}: {m}");
        assert!(m.contains(&format!("[tune] {key}:")), "{tag}: {m}");
        assert_eq!(e.key, Some(format!("tune.{key}")), "{tag}: {m}");
        // The key's line in [tune], the last section (`range =` is also in `input_range =`).
        let tune_at = line_of(text, "[tune]");
        let line = tune_at
            + line_of(
                &text.lines().skip(tune_at).collect::<Vec<_>>().join("\n"),
                &format!("{key} ="),
            );
        assert!(
            m.starts_with(&format!("scenario bad.toml, line {line}:")),
            "{tag}: {m}"
        );
    }
    // A path without corners has no overshoot to aim at.
    let s = LoadedScenario::parse(
        "c.toml",
        "c",
        &paper(2.0, "[tune]\nobjective = { overshoot = 1.0 }"),
    )
    .unwrap();
    let e = s
        .scenario
        .tune
        .clone()
        .unwrap()
        .validate(&s.source, &s.section("dsac").unwrap(), false, false, None)
        .unwrap_err();
    assert!(e.to_string().contains("this path has none"), "{e}");
    // Several controllers and none chosen: the command says which to choose from.
    let file = write(&dir, "two.toml", &paper(2.0, ""));
    refused(&dir, &["tune", "--scenario", file.to_str().unwrap()]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_shipped_tune_sections_validate_for_their_controllers() {
    for (file, controller) in [
        ("tune-fuzzy.toml", "fuzzy"),
        ("tune-dmsac.toml", "dmsac"),
        ("planar3.toml", "dsac"),
        ("faults.toml", "dsac"),
    ] {
        let s = LoadedScenario::read(&scenarios().join(file)).unwrap();
        let section = s.section(controller).unwrap();
        let tune = s.scenario.tune.clone().unwrap();
        let spec = tune
            .validate(
                &s.source,
                &section,
                true,
                s.scenario.campaign.is_some(),
                None,
            )
            .unwrap();
        assert!(spec.budget >= 240, "{file}");
        assert!(s.prepare_any().is_ok(), "{file} runs");
    }
}
