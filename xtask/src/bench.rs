//! `cargo xtask bench [--quick]`: runs the criterion benches of the root package (`benches/`) and
//! prints the cost per step of every benchmark id, with its ratio to the C baseline.
//!
//! * full: every group (`step`, `sim`, `scaling`) with the benches' own sample settings;
//! * `--quick`: the `step` and `sim` groups only, in criterion's `--quick` mode (each id measured
//!   until its estimate is within criterion's significance level, at most its measurement time).
//!
//! Results are read from `<criterion dir>/<group>/<id>/new/estimates.json` (the directory
//! criterion itself picks: `$CRITERION_HOME`, else `$CARGO_TARGET_DIR/criterion`, else the target
//! directory `cargo metadata` reports). Only files written by this run are used: an id that did
//! not run shows as "not run" rather than as an old number. The JSON is parsed by hand (xtask has
//! no dependencies): just enough of it to take `slope` (criterion's estimate for linear sampling)
//! or else `mean`, each with its 95 % confidence interval.

use std::env;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// Steps of one paper simulation (60 s at 1 ms, both ends).
const PAPER_STEPS: f64 = 60_001.0;

/// The ids of group `step`, one controller (or plant) step each.
const STEP_IDS: [&str; 9] = [
    "dsac_f64",
    "dsac_f32",
    "dsac_c",
    "dmsac_f64",
    "dmsac_f32",
    "fuzzy_table_f64",
    "fuzzy_table_f32",
    "fuzzy_exact_f64",
    "plant_rk4_f64",
];

/// The ids of group `sim`, one whole paper run each.
const SIM_IDS: [&str; 4] = ["paper_dsac", "paper_dsac_c", "paper_dmsac", "paper_fuzzy"];

/// The run lengths of group `scaling` (`scaling/paper_dsac/<steps>`).
const SCALING_STEPS: [u32; 4] = [1_000, 4_000, 15_000, 60_001];

/// `cargo xtask bench [--quick]`.
pub fn run(args: &[String]) -> Result<(), String> {
    let mut quick = false;
    for a in args {
        match a.as_str() {
            "--quick" => quick = true,
            "-h" | "--help" => {
                println!(
                    "usage: cargo xtask bench [--quick]\n\n\
                     Runs the criterion benches (benches/) and prints ns per step for each id\n\
                     with its ratio to the C baseline. --quick: groups step and sim only, in\n\
                     criterion's quick mode."
                );
                return Ok(());
            }
            other => {
                return Err(format!(
                    "unknown argument `{other}` to `cargo xtask bench` (expected --quick)"
                ));
            }
        }
    }
    let root = workspace_root();
    let started = SystemTime::now();
    let mut c = super::cargo_with(&["bench", "-p", "sac", "--bench", "step", "--bench", "sim"]);
    c.current_dir(&root);
    if quick {
        c.args(["--", "--quick", "^(step|sim)/"]);
    }
    super::run(c)?;

    let dir = criterion_dir(&root);
    let table = report(&dir, started, quick)?;
    println!("{table}");
    Ok(())
}

/// The workspace root: the parent of this crate's directory.
fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent().unwrap_or(here).to_path_buf()
}

/// Where criterion writes its results, found the way criterion finds it.
fn criterion_dir(root: &Path) -> PathBuf {
    if let Some(home) = env::var_os("CRITERION_HOME") {
        return PathBuf::from(home);
    }
    if let Some(target) = env::var_os("CARGO_TARGET_DIR") {
        return PathBuf::from(target).join("criterion");
    }
    let metadata = super::cargo()
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .current_dir(root)
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|json| {
            let fields = object_fields(&json)?;
            string_value(field(&fields, "target_directory")?)
        });
    match metadata {
        Some(t) => PathBuf::from(t).join("criterion"),
        None => root.join("target").join("criterion"),
    }
}

/// One benchmark's result: the estimate and its 95 % confidence interval, ns per iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Estimate {
    point: f64,
    lower: f64,
    upper: f64,
}

impl Estimate {
    fn scaled(self, by: f64) -> Self {
        Self {
            point: self.point / by,
            lower: self.lower / by,
            upper: self.upper / by,
        }
    }
}

/// Reads `<dir>/<group>/<id>/new/estimates.json`; `Ok(None)` when it is missing or older than
/// `since` (the id did not run this time), an error when it exists but cannot be read.
fn load(dir: &Path, group: &str, id: &str, since: SystemTime) -> Result<Option<Estimate>, String> {
    let path = dir.join(group).join(id).join("new").join("estimates.json");
    let Ok(meta) = std::fs::metadata(&path) else {
        return Ok(None);
    };
    if meta.modified().is_ok_and(|m| m < since) {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    parse_estimates(&text)
        .map(Some)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Criterion's own choice of typical value: the slope of a linear fit when it sampled linearly
/// (the field is `null` otherwise), else the mean.
fn parse_estimates(json: &str) -> Result<Estimate, String> {
    let fields = object_fields(json).ok_or("not a JSON object")?;
    let pick = |name: &str| -> Option<Estimate> {
        let inner = object_fields(field(&fields, name)?)?;
        let ci = object_fields(field(&inner, "confidence_interval")?)?;
        Some(Estimate {
            point: number(field(&inner, "point_estimate")?)?,
            lower: number(field(&ci, "lower_bound")?)?,
            upper: number(field(&ci, "upper_bound")?)?,
        })
    };
    pick("slope")
        .or_else(|| pick("mean"))
        .ok_or_else(|| "no `slope` or `mean` estimate with a confidence interval".to_string())
}

/// The `(key, raw value)` pairs of a JSON object, values as unparsed text; `None` if `json` is not
/// an object. Strings (with escapes) and nesting are skipped correctly; nothing else is checked.
fn object_fields(json: &str) -> Option<Vec<(String, &str)>> {
    let s = json.trim();
    let body = s.strip_prefix('{')?.strip_suffix('}')?;
    let mut fields = Vec::new();
    let mut rest = body.trim_start();
    while !rest.is_empty() {
        let (key, after) = split_string(rest)?;
        let after = after.trim_start().strip_prefix(':')?.trim_start();
        let end = value_end(after)?;
        let (value, tail) = after.split_at(end);
        fields.push((key, value.trim()));
        rest = tail.trim_start();
        rest = rest.strip_prefix(',').unwrap_or(rest).trim_start();
    }
    Some(fields)
}

fn field<'a>(fields: &[(String, &'a str)], name: &str) -> Option<&'a str> {
    fields.iter().find(|(k, _)| k == name).map(|(_, v)| *v)
}

/// A JSON string at the start of `s` (unescaping `\"` and `\\` only): (contents, rest).
fn split_string(s: &str) -> Option<(String, &str)> {
    let body = s.strip_prefix('"')?;
    let mut out = String::new();
    let mut escaped = false;
    for (i, ch) in body.char_indices() {
        match (escaped, ch) {
            (true, c) => {
                out.push(c);
                escaped = false;
            }
            (false, '\\') => escaped = true,
            (false, '"') => return Some((out, body.get(i + 1..)?)),
            (false, c) => out.push(c),
        }
    }
    None
}

fn string_value(raw: &str) -> Option<String> {
    split_string(raw.trim()).map(|(s, _)| s)
}

/// The byte length of the JSON value at the start of `s` (up to the `,` or end that follows it).
fn value_end(s: &str) -> Option<usize> {
    let mut depth = 0usize;
    let mut in_string = false;
    let mut escaped = false;
    for (i, ch) in s.char_indices() {
        if in_string {
            match (escaped, ch) {
                (true, _) => escaped = false,
                (false, '\\') => escaped = true,
                (false, '"') => in_string = false,
                _ => {}
            }
            continue;
        }
        match ch {
            '"' => in_string = true,
            '{' | '[' => depth += 1,
            '}' | ']' => depth = depth.checked_sub(1)?,
            ',' if depth == 0 => return Some(i),
            _ => {}
        }
    }
    (depth == 0 && !in_string).then_some(s.len())
}

/// A JSON number (`null` and anything else give `None`).
fn number(raw: &str) -> Option<f64> {
    raw.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

/// The results table (Markdown, so it can go into the README as it is).
fn report(dir: &Path, since: SystemTime, quick: bool) -> Result<String, String> {
    let mut out = String::new();
    let mode = if quick { " (--quick)" } else { "" };
    let _ = writeln!(out, "\nResults{mode}, from {}:\n", dir.display());

    let steps: Vec<(&str, Option<Estimate>)> = STEP_IDS
        .iter()
        .map(|id| Ok((*id, load(dir, "step", id, since)?)))
        .collect::<Result<_, String>>()?;
    let step_c = steps
        .iter()
        .find(|(id, _)| *id == "dsac_c")
        .and_then(|r| r.1);
    let _ = writeln!(out, "| id | ns per step | 95 % CI | × C (step/dsac_c) |");
    let _ = writeln!(out, "|---|---:|---:|---:|");
    for (id, e) in &steps {
        row(&mut out, &format!("step/{id}"), *e, step_c, None);
    }

    let sims: Vec<(&str, Option<Estimate>)> = SIM_IDS
        .iter()
        .map(|id| Ok((*id, load(dir, "sim", id, since)?)))
        .collect::<Result<_, String>>()?;
    let per_step = |e: Option<Estimate>| e.map(|e| e.scaled(PAPER_STEPS));
    let sim_c = per_step(
        sims.iter()
            .find(|(id, _)| *id == "paper_dsac_c")
            .and_then(|r| r.1),
    );
    let _ = writeln!(
        out,
        "\n| id (60,001 steps) | ns per step | 95 % CI | × C (sim/paper_dsac_c) | ms per run |"
    );
    let _ = writeln!(out, "|---|---:|---:|---:|---:|");
    for (id, e) in &sims {
        row(
            &mut out,
            &format!("sim/{id}"),
            per_step(*e),
            sim_c,
            e.map(|e| e.point / 1e6),
        );
    }

    let scaling: Vec<(u32, Option<Estimate>)> = SCALING_STEPS
        .iter()
        .map(|n| Ok((*n, load(dir, "scaling", &format!("paper_dsac/{n}"), since)?)))
        .collect::<Result<_, String>>()?;
    if scaling.iter().any(|(_, e)| e.is_some()) {
        let longest = scaling
            .iter()
            .rev()
            .find_map(|(n, e)| e.map(|e| e.scaled(f64::from(*n))));
        let _ = writeln!(
            out,
            "\n| scaling: DSAC run of N steps | ns per step | 95 % CI | × longest run | ms per run |"
        );
        let _ = writeln!(out, "|---|---:|---:|---:|---:|");
        for (n, e) in &scaling {
            row(
                &mut out,
                &format!("scaling/paper_dsac/{n}"),
                e.map(|e| e.scaled(f64::from(*n))),
                longest,
                e.map(|e| e.point / 1e6),
            );
        }
    }

    let _ = writeln!(out);
    target(
        &mut out,
        "step/dsac_f64",
        steps.first().and_then(|r| r.1),
        step_c,
    );
    target(
        &mut out,
        "sim/paper_dsac",
        per_step(sims.first().and_then(|r| r.1)),
        sim_c,
    );
    Ok(out)
}

fn row(out: &mut String, id: &str, e: Option<Estimate>, base: Option<Estimate>, ms: Option<f64>) {
    let Some(e) = e else {
        let _ = writeln!(
            out,
            "| {id} | not run | | |{}",
            if ms.is_some() { " |" } else { "" }
        );
        return;
    };
    let ratio = base.map_or_else(|| "—".to_string(), |b| format!("{:.2}", e.point / b.point));
    let ms = ms.map_or_else(String::new, |m| format!(" {m:.2} |"));
    let _ = writeln!(
        out,
        "| {id} | {} | {}–{} | {ratio} |{ms}",
        fmt_ns(e.point),
        fmt_ns(e.lower),
        fmt_ns(e.upper)
    );
}

fn target(out: &mut String, id: &str, e: Option<Estimate>, c: Option<Estimate>) {
    match (e, c) {
        (Some(e), Some(c)) => {
            let r = e.point / c.point;
            let verdict = if r <= 1.0 { "met" } else { "NOT MET" };
            let _ = writeln!(out, "target {id} ≤ 1.0× C: {verdict} ({r:.2}×)");
        }
        _ => {
            let _ = writeln!(out, "target {id} ≤ 1.0× C: not measured in this run");
        }
    }
}

fn fmt_ns(ns: f64) -> String {
    if ns >= 100.0 {
        format!("{ns:.0}")
    } else {
        format!("{ns:.1}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = r#"{"mean":{"confidence_interval":{"confidence_level":0.95,"lower_bound":56.4,"upper_bound":63.1},"point_estimate":59.65,"standard_error":1.7},"median":{"confidence_interval":{"confidence_level":0.95,"lower_bound":55.0,"upper_bound":60.0},"point_estimate":57.0,"standard_error":1.2},"median_abs_dev":{"confidence_interval":{"confidence_level":0.95,"lower_bound":1.0,"upper_bound":2.0},"point_estimate":1.5,"standard_error":0.2},"slope":{"confidence_interval":{"confidence_level":0.95,"lower_bound":5.6e1,"upper_bound":6.3E1},"point_estimate":5.9e1,"standard_error":1.0},"std_dev":{"confidence_interval":{"confidence_level":0.95,"lower_bound":9.0,"upper_bound":12.0},"point_estimate":10.0,"standard_error":0.5}}"#;

    #[test]
    fn takes_the_slope_when_there_is_one() {
        let e = parse_estimates(SAMPLE).unwrap();
        assert_eq!(
            e,
            Estimate {
                point: 59.0,
                lower: 56.0,
                upper: 63.0
            }
        );
    }

    #[test]
    fn falls_back_to_the_mean_when_the_slope_is_null() {
        let flat = SAMPLE.replace(
            r#""slope":{"confidence_interval":{"confidence_level":0.95,"lower_bound":5.6e1,"upper_bound":6.3E1},"point_estimate":5.9e1,"standard_error":1.0}"#,
            r#""slope" : null"#,
        );
        assert!(flat.contains("null"));
        let e = parse_estimates(&format!("\n  {flat}\n")).unwrap();
        assert_eq!(e.point, 59.65);
        assert_eq!((e.lower, e.upper), (56.4, 63.1));
    }

    #[test]
    fn rejects_what_is_not_an_estimate() {
        assert!(parse_estimates("[1, 2]").is_err());
        assert!(parse_estimates(r#"{"mean": {"point_estimate": 1.0}}"#).is_err());
        assert!(parse_estimates(r#"{"mean": "fast"}"#).is_err());
    }

    #[test]
    fn objects_with_strings_and_nesting_split_into_fields() {
        let f = object_fields(r#"{"a": "x,\"}y", "b": [1, {"c": 2}], "target_directory":"/t d"}"#)
            .unwrap();
        assert_eq!(f.len(), 3);
        assert_eq!(string_value(field(&f, "a").unwrap()).unwrap(), "x,\"}y");
        assert_eq!(field(&f, "b").unwrap(), r#"[1, {"c": 2}]"#);
        assert_eq!(
            string_value(field(&f, "target_directory").unwrap()).unwrap(),
            "/t d"
        );
    }

    #[test]
    fn a_missing_or_stale_file_is_not_run() {
        let dir = env::temp_dir().join(format!("xtask-bench-test-{}", std::process::id()));
        let new = dir.join("step").join("dsac_c").join("new");
        std::fs::create_dir_all(&new).unwrap();
        std::fs::write(new.join("estimates.json"), SAMPLE).unwrap();
        let past = SystemTime::UNIX_EPOCH;
        assert!(load(&dir, "step", "dsac_c", past).unwrap().is_some());
        assert!(load(&dir, "step", "dsac_f64", past).unwrap().is_none());
        let future = SystemTime::now() + std::time::Duration::from_secs(3600);
        assert!(load(&dir, "step", "dsac_c", future).unwrap().is_none());
        std::fs::write(new.join("estimates.json"), "{garbage").unwrap();
        assert!(load(&dir, "step", "dsac_c", past).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
