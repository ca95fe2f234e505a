//! Bad scenarios fail with a message naming the problem, exit code 2 and no output directory.
#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

use sac_sim::cli::main_with;
use sac_sim::scenario::{LoadedScenario, PAPER_TOML};

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sac-sim-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The paper file with one line replaced (the line must exist).
fn variant(from: &str, to: &str) -> String {
    assert!(PAPER_TOML.contains(from), "{from}");
    PAPER_TOML.replacen(from, to, 1)
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

/// Runs the CLI on `toml`; asserts exit 2 and that no output directory appeared; returns the
/// library's message for the same file.
fn rejected(tag: &str, toml: &str) -> String {
    let dir = temp_dir(tag);
    let file = dir.join("bad.toml");
    std::fs::write(&file, toml).unwrap();
    let out = dir.join("out");
    let code = main_with([
        "sac-sim",
        "--scenario",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{tag}");
    assert!(!out.exists(), "{tag}: output directory must not exist");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "{tag}: nothing but the scenario"
    );
    let message = match LoadedScenario::read(&file).and_then(|s| s.prepare().map(|_| ())) {
        Err(e) => e.to_string(),
        Ok(()) => panic!("{tag}: the library accepted it"),
    };
    std::fs::remove_dir_all(&dir).unwrap();
    message
}

#[test]
fn a_bad_value_names_the_key_and_line() {
    let toml = variant("mass = [1.5075, 1.5075]", "mass = [-1.0, 1.5075]");
    let m = rejected("value", &toml);
    assert!(
        m.contains("[plant] mass") && m.contains("greater than zero"),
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
    let m = rejected("unknown", &toml);
    assert!(m.contains("gama_pe"), "{m}");
    assert!(
        m.contains(&format!("line {}", line_of(&toml, "gama_pe"))),
        "{m}"
    );
}

#[test]
fn a_wrong_type_names_the_key() {
    let m = rejected("type", &variant("zeta = 0.9", "zeta = \"high\""));
    assert!(
        m.contains("[reference_model] zeta") && m.contains("line 18"),
        "{m}"
    );
}

#[test]
fn an_unreachable_corner_is_reported() {
    let toml = variant("side = 12.6", "side = 14.0");
    let m = rejected("reach", &toml);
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
        let m = rejected("dt", &toml);
        assert!(m.contains("[sim] dt") && m.contains("line 6"), "{bad}: {m}");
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
