//! `cargo xtask fuzz [--seconds N]`: every libFuzzer target of `fuzz/` for N seconds each
//! (default 60), with the nightly toolchain; `cargo xtask ci` runs the same for
//! [`CI_SECONDS`] each.
//!
//! 1. Nightly: `cargo +nightly` through rustup, or else `rustup toolchain install nightly
//!    --profile minimal` bounded by [`INSTALL_TIMEOUT_S`] (a machine may reach no toolchain
//!    server). Without it `cargo xtask fuzz` fails and `cargo xtask ci` prints "nightly not
//!    available: fuzz stage skipped" and goes on.
//! 2. One `cargo +nightly build` of all the targets with cargo-fuzz's instrumentation
//!    ([`RUSTFLAGS`]: libFuzzer's coverage counters, AddressSanitizer, `cfg(fuzzing)`, debug
//!    assertions), into `fuzz/target/<host>/release/` where `cargo fuzz` puts them too; cargo-fuzz
//!    itself is not needed (`cargo fuzz run TARGET` by hand still works on the same directory).
//! 3. Each target for N seconds on `fuzz/corpus/<target>/` (new inputs, not in git) and
//!    `fuzz/seeds/<target>/` (in git: the shipped scenarios and robots), one input at most
//!    [`INPUT_TIMEOUT_S`] long. A crash, a sanitizer report, a leak or a slow input fails with the
//!    artefact libFuzzer wrote under `fuzz/artifacts/<target>/` named, and the line that
//!    replays it.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::SystemTime;

use super::run as run_cmd;

/// The targets in `fuzz/fuzz_targets/`.
const TARGETS: [&str; 3] = ["scenario_parse", "controller_step", "urdf_parse"];

/// Seconds per target in `cargo xtask ci`: enough for the shipped seeds and a few hundred
/// thousand mutations of each, within the CI budget (three targets, about 75 s of fuzzing).
pub const CI_SECONDS: u64 = 25;

/// libFuzzer's seed in `cargo xtask ci`: the same mutations on every run, so the gate is
/// reproducible (a machine only explores further or less far along the same sequence); new
/// ground is for `cargo xtask fuzz`, which draws a fresh seed each time.
pub const CI_SEED: u64 = 1;

/// The longest a nightly install may take before the stage gives up on it.
const INSTALL_TIMEOUT_S: u32 = 90;

/// The longest one input may run before libFuzzer reports it as a hang (a step or a parse is
/// microseconds to milliseconds; the default, 20 minutes, would outlast the whole run).
const INPUT_TIMEOUT_S: u32 = 10;

/// cargo-fuzz's default instrumentation (`cargo fuzz build`, Linux, AddressSanitizer), so the
/// targets build without cargo-fuzz installed: libFuzzer's coverage passes, `cfg(fuzzing)`,
/// dead code kept for the coverage table, and debug assertions (overflow checks) on.
const RUSTFLAGS: &str = "-Cpasses=sancov-module \
     -Cllvm-args=-sanitizer-coverage-level=4 \
     -Cllvm-args=-sanitizer-coverage-inline-8bit-counters \
     -Cllvm-args=-sanitizer-coverage-pc-table \
     -Cllvm-args=-sanitizer-coverage-trace-compares \
     -Cllvm-args=-simplifycfg-branch-fold-threshold=0 \
     -Cllvm-args=-sanitizer-coverage-stack-depth \
     --cfg fuzzing -Clink-dead-code -Cdebug-assertions -Zsanitizer=address";

/// `cargo +nightly ...` through the rustup proxy, without the variables of the cargo that runs
/// xtask (they would pin the stable toolchain).
fn nightly(tool: &str) -> Command {
    let mut c = Command::new(tool);
    c.arg("+nightly")
        .env_remove("CARGO")
        .env_remove("RUSTC")
        .env_remove("RUSTDOC")
        .env_remove("RUSTUP_TOOLCHAIN")
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CARGO_TARGET_DIR");
    c
}

/// The nightly compiler's host triple, when a nightly toolchain runs.
fn nightly_host() -> Option<String> {
    let out = nightly("rustc")
        .arg("-vV")
        .stderr(Stdio::null())
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("host: "))
        .map(str::to_string)
}

/// The host triple of a nightly toolchain, installed first (minimal profile, bounded time) when
/// there is none; `Err` says why there is none.
fn ensure_nightly() -> Result<String, String> {
    if let Some(host) = nightly_host() {
        return Ok(host);
    }
    if !super::has_tool("rustup") {
        return Err("there is no nightly toolchain and no rustup to install one".into());
    }
    eprintln!(
        "xtask fuzz: no nightly toolchain; trying `rustup toolchain install nightly --profile minimal` ({INSTALL_TIMEOUT_S} s at most)"
    );
    let mut c = Command::new("timeout");
    c.arg(INSTALL_TIMEOUT_S.to_string()).args([
        "rustup",
        "toolchain",
        "install",
        "nightly",
        "--profile",
        "minimal",
    ]);
    let installed = c.status().is_ok_and(|s| s.success());
    match nightly_host() {
        Some(host) if installed => Ok(host),
        _ => Err(format!(
            "`rustup toolchain install nightly --profile minimal` failed or took over {INSTALL_TIMEOUT_S} s"
        )),
    }
}

/// Parses `--seconds N`.
fn seconds(args: &[String]) -> Result<u64, String> {
    match args {
        [] => Ok(60),
        [flag, n] if flag == "--seconds" => match n.parse::<u64>() {
            Ok(s) if s > 0 => Ok(s),
            _ => Err(format!(
                "--seconds {n}: expected a whole number of seconds > 0"
            )),
        },
        _ => Err(format!(
            "usage: cargo xtask fuzz [--seconds N] (got `{}`)",
            args.join(" ")
        )),
    }
}

/// `cargo xtask fuzz [--seconds N]`: fails when nightly cannot be had.
pub fn run(args: &[String]) -> Result<(), String> {
    let secs = seconds(args)?;
    let host = ensure_nightly().map_err(|e| format!("fuzz: nightly not available: {e}"))?;
    fuzz_all(&host, secs, None)
}

/// The `fuzz` stage of `cargo xtask ci`: [`CI_SECONDS`] per target, or a plain skip (not a
/// failure) where no nightly toolchain can be had.
pub fn ci() -> Result<(), String> {
    match ensure_nightly() {
        Ok(host) => fuzz_all(&host, CI_SECONDS, Some(CI_SEED)),
        Err(e) => {
            eprintln!("xtask ci: nightly not available: fuzz stage skipped ({e})");
            Ok(())
        }
    }
}

/// Step 2 then step 3 for every target.
fn fuzz_all(host: &str, secs: u64, seed: Option<u64>) -> Result<(), String> {
    let root = super::workspace_root();
    let fuzz = root.join("fuzz");
    let exes = build(&fuzz, host)?;
    for (target, exe) in TARGETS.iter().zip(&exes) {
        fuzz_one(&fuzz, target, exe, secs, seed)?;
    }
    eprintln!(
        "xtask fuzz: {} targets ran {secs} s each without a failure",
        TARGETS.len()
    );
    Ok(())
}

/// Step 2: all the targets in one build; returns their executables in [`TARGETS`]' order.
fn build(fuzz: &Path, host: &str) -> Result<Vec<PathBuf>, String> {
    let mut c = nightly("cargo");
    c.current_dir(fuzz)
        // Line tables (file:line in a crash's backtrace) rather than cargo-fuzz's full debug
        // information: the same report, a shorter build and link.
        .args([
            "build",
            "--release",
            "--config",
            "profile.release.debug=\"line-tables-only\"",
        ])
        .args(["--manifest-path", "Cargo.toml", "--target", host])
        .env("RUSTFLAGS", RUSTFLAGS);
    for target in TARGETS {
        c.args(["--bin", target]);
    }
    run_cmd(c).map_err(|e| format!("fuzz: the targets did not build: {e}"))?;
    let dir = fuzz.join("target").join(host).join("release");
    TARGETS
        .iter()
        .map(|t| {
            let exe = dir.join(t);
            if exe.is_file() {
                Ok(exe)
            } else {
                Err(format!(
                    "fuzz: cargo built the targets but {} is missing",
                    exe.display()
                ))
            }
        })
        .collect()
}

/// Step 3 for one target.
fn fuzz_one(
    fuzz: &Path,
    target: &str,
    exe: &Path,
    secs: u64,
    seed: Option<u64>,
) -> Result<(), String> {
    let corpus = fuzz.join("corpus").join(target);
    let artifacts = fuzz.join("artifacts").join(target);
    for dir in [&corpus, &artifacts] {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("fuzz: cannot create {}: {e}", dir.display()))?;
    }
    let started = SystemTime::now();
    let mut c = Command::new(exe);
    c.current_dir(fuzz).arg(&corpus);
    let seeds = fuzz.join("seeds").join(target);
    if seeds.is_dir() {
        c.arg(&seeds);
    }
    let mut prefix = std::ffi::OsString::from("-artifact_prefix=");
    prefix.push(&artifacts);
    prefix.push("/");
    c.arg(prefix)
        .arg(format!("-max_total_time={secs}"))
        .arg(format!("-timeout={INPUT_TIMEOUT_S}"))
        .arg("-print_final_stats=1")
        .env("ASAN_OPTIONS", asan_options());
    if let Some(seed) = seed {
        c.arg(format!("-seed={seed}"));
    }
    eprintln!("xtask fuzz: {target} for {secs} s");
    match run_cmd(c) {
        Ok(()) => Ok(()),
        Err(e) => {
            let found = new_files(&artifacts, started);
            let named = if found.is_empty() {
                format!("no new file in {}", artifacts.display())
            } else {
                found
                    .iter()
                    .map(|f| f.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let replay = found.first().map_or_else(String::new, |f| {
                format!("\nfuzz: replay it with `{} {}`", exe.display(), f.display())
            });
            Err(format!(
                "fuzz: {target} failed, its input: {named} (libFuzzer's report is above)\n{e}{replay}"
            ))
        }
    }
}

/// cargo-fuzz's ASAN_OPTIONS default (`detect_odr_violation=0`) after the caller's own.
fn asan_options() -> String {
    match std::env::var("ASAN_OPTIONS") {
        Ok(o) if !o.is_empty() => format!("{o}:detect_odr_violation=0"),
        _ => "detect_odr_violation=0".into(),
    }
}

/// The files of `dir` modified at or after `since`, sorted.
fn new_files(dir: &Path, since: SystemTime) -> Vec<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| {
            e.metadata()
                .and_then(|m| m.modified())
                .is_ok_and(|t| t >= since)
        })
        .map(|e| e.path())
        .collect();
    found.sort();
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_seconds() {
        let args = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(seconds(&[]), Ok(60));
        assert_eq!(seconds(&args(&["--seconds", "25"])), Ok(25));
        assert!(
            seconds(&args(&["--seconds", "0"]))
                .unwrap_err()
                .contains("> 0")
        );
        assert!(seconds(&args(&["--seconds", "x"])).is_err());
        assert!(
            seconds(&args(&["--minutes", "1"]))
                .unwrap_err()
                .contains("usage")
        );
    }

    #[test]
    fn finds_only_the_new_artefacts() {
        let dir = std::env::temp_dir().join(format!("xtask-fuzz-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("crash-old"), b"x").unwrap();
        let since = SystemTime::now() + std::time::Duration::from_secs(3600);
        assert!(new_files(&dir, since).is_empty());
        let before = SystemTime::now() - std::time::Duration::from_secs(3600);
        assert_eq!(new_files(&dir, before), vec![dir.join("crash-old")]);
        assert!(new_files(&dir.join("missing"), before).is_empty());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
