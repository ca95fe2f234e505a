//! `cargo xtask fuzz [--seconds N]`: runs each cargo-fuzz target of `fuzz/` for N seconds
//! (default 60) with the nightly toolchain, installing cargo-fuzz first when it is missing.
//! Not part of `cargo xtask ci`: fuzzing is open-ended; CI only needs the gate to stay fast.

use std::process::Command;

use super::run as run_cmd;

/// The targets in `fuzz/fuzz_targets/`.
const TARGETS: [&str; 3] = ["scenario_parse", "controller_step", "urdf_parse"];

/// `cargo +nightly ...` through the rustup proxy, without the variables of the cargo that runs
/// xtask (they would pin the stable toolchain).
fn nightly_cargo() -> Command {
    let mut c = Command::new("cargo");
    c.arg("+nightly")
        .env_remove("CARGO")
        .env_remove("RUSTC")
        .env_remove("RUSTUP_TOOLCHAIN")
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_TARGET_DIR");
    c
}

fn ensure_cargo_fuzz() -> Result<(), String> {
    let installed = nightly_cargo()
        .args(["fuzz", "--version"])
        .output()
        .is_ok_and(|o| o.status.success());
    if installed {
        return Ok(());
    }
    let mut c = super::cargo();
    c.args(["install", "cargo-fuzz"]);
    run_cmd(c)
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

/// Runs every target for `--seconds N`; a crash stops with cargo-fuzz's report (and the input
/// under `fuzz/artifacts/`).
pub fn run(args: &[String]) -> Result<(), String> {
    let secs = seconds(args)?;
    ensure_cargo_fuzz()?;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .ok_or("xtask has no parent directory")?
        .to_path_buf();
    for target in TARGETS {
        // New inputs go to fuzz/corpus/<target> (not in git); fuzz/seeds/<target> (in git, the
        // shipped scenarios for the parser) is read as well.
        let corpus = root.join("fuzz").join("corpus").join(target);
        std::fs::create_dir_all(&corpus)
            .map_err(|e| format!("cannot create {}: {e}", corpus.display()))?;
        let mut c = nightly_cargo();
        c.current_dir(&root)
            .args(["fuzz", "run", target])
            .arg(&corpus);
        let seeds = root.join("fuzz").join("seeds").join(target);
        if seeds.is_dir() {
            c.arg(&seeds);
        }
        c.args(["--", &format!("-max_total_time={secs}")]);
        run_cmd(c)?;
    }
    eprintln!(
        "xtask fuzz: {} targets ran {secs} s each without a failure",
        TARGETS.len()
    );
    Ok(())
}
