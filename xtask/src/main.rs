//! `cargo xtask <command>`: the project's automation (the xtask pattern; no dependencies).
//!
//! * `sim [ARGS]` — run the simulation harness, optimised (`sac-sim`'s own `--help` lists ARGS).
//! * `ci` — the full gate CI runs: install what is missing, format, lint, test, cross-build,
//!   the firmware in QEMU, the playground in headless Chromium, compile the benches, and fuzz.
//! * `fw [--no-run]` — the firmware on an emulated Cortex-M4F (see `fw.rs`).
//! * `capi [--bless]` — the C ABI from C and C++, on the desktop and in C firmware (see `capi.rs`).
//! * `cluster-test` — a Slurm job-array campaign on a single-node cluster (see `cluster.rs`).
//! * `bench [--quick] [--peers] [--write]` — the criterion benches, one table per group, and
//!   `docs/performance.md` (see `bench.rs`).
//! * `campaign ARGS`, `campaign-merge DIR...` — Monte Carlo campaigns of the harness.
//! * `tune ARGS` — tune a controller's gains (the scenario's `[tune]` section).
//! * `fuzz [--seconds N]` — run each cargo-fuzz target for N seconds (nightly; `ci` runs each
//!   for 25 s, or skips them where no nightly toolchain can be had).
//! * `py [--wheel]` — the Python package as an abi3 wheel in `target/wheels/`, and (without
//!   `--wheel`) its pytest suite on that wheel in a fresh environment with no Rust (see `py.rs`).
//! * `web [--port N | --build | --test]` — the browser playground: build, serve, or test it in
//!   headless Chromium (see `web.rs`).

mod bench;
mod capi;
mod cluster;
mod fuzz;
mod fw;
mod harness;
mod py;
mod web;

use std::env;
use std::path::PathBuf;
use std::process::{Command, ExitCode};
use std::sync::OnceLock;
use std::time::SystemTime;

/// The no_std crates that must cross-build for the microcontroller without `alloc`.
const NO_STD_CRATES: [&str; 7] = [
    "sac-scalar",
    "sac-io",
    "sac-plant",
    "sac-refmodel",
    "sac-adapt",
    "sac-closed-loop",
    "sac-capi",
];
const EMBEDDED_TARGET: &str = "thumbv7em-none-eabihf";
/// The no_std crates' `defmt` features (firmware logging), on in the `no_std` stage's one
/// cross-build: the firmware stage builds the same crates without them, so both ways are built.
const NO_STD_DEFMT: &str =
    "sac-scalar/defmt,sac-plant/defmt,sac-refmodel/defmt,sac-adapt/defmt,sac-closed-loop/defmt";

fn main() -> ExitCode {
    let args: Vec<String> = env::args().skip(1).collect();
    let (cmd, rest) = match args.split_first() {
        Some((c, r)) => (c.as_str(), r),
        None => ("help", &[][..]),
    };
    let result = match cmd {
        "sim" => sim(rest),
        "ci" => ci(),
        "fw" => fw::run(rest),
        "capi" => capi::run(rest),
        "cluster-test" => cluster::run(rest),
        "bench" => bench::run(rest),
        "campaign" => harness::campaign(rest),
        "campaign-merge" => harness::merge(rest),
        "tune" => harness::tune(rest),
        "fuzz" => fuzz::run(rest),
        "py" => py::run_py(rest),
        "web" => web::run(rest),
        "help" | "--help" | "-h" => {
            println!(
                "usage: cargo xtask <command>\n\
                 \n  sim [--scenario FILE] [--controller NAME]... [--out DIR]   reproduce the paper (or your scenario)\
                 \n  ci                                                      the full test gate (what CI runs)\
                 \n  fw [--no-run]                                           the controllers on an emulated Cortex-M4F\
                 \n  capi [--bless]                                          the C ABI: header, C/C++ tests, C firmware in QEMU\
                 \n  cluster-test                                            a Slurm array campaign on a local single-node cluster\
                 \n  bench [--quick] [--peers] [--write]                     criterion benches, peers, docs/performance.md\
                 \n  campaign --scenario FILE --runs N --seed S [--jobs J] [--shard K/N] [--out DIR]\
                 \n  campaign-merge DIR...                                   combine campaign shards\
                 \n  tune --scenario FILE [--controller NAME] [--budget N] [--seed S] [--jobs J] [--out DIR]\
                 \n                                                          tune a controller's gains ([tune])\
                 \n  fuzz [--seconds N]                                      each fuzz target N s (default 60; nightly);\
                 \n                                                          ci: 25 s each, skipped without nightly\
                 \n  py [--wheel]                                            the Python package: lint, abi3 wheel, pytest on it\
                 \n                                                          in a venv without Rust; --wheel: build target/wheels/\
                 \n  web [--port N | --build | --test]                       the browser playground: serve on :8000, build, or test"
            );
            Ok(())
        }
        other => Err(format!(
            "unknown xtask command `{other}` (try `cargo xtask help`)"
        )),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::from(2)
        }
    }
}

fn cargo() -> Command {
    Command::new(env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

/// Runs `cmd`, echoing it; an error names the command and its exit status.
fn run(mut cmd: Command) -> Result<(), String> {
    let shown = format!("{cmd:?}").replace('"', "");
    eprintln!("$ {shown}");
    let status = cmd
        .status()
        .map_err(|e| format!("could not start {shown}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{shown} failed ({status})"))
    }
}

fn cargo_with(args: &[&str]) -> Command {
    let mut c = cargo();
    c.args(args);
    c
}

/// The harness's command line as `ci`'s test stage left it: `cargo test --workspace` builds
/// `sac-sim`'s binary for its integration tests into `<target>/debug/`. Set by [`ci`] once that
/// stage has passed and the file is newer than the stage's start.
static TESTED_SIM: OnceLock<PathBuf> = OnceLock::new();

/// The debug build of the harness's command line, which the cluster, Python and playground checks
/// run. Inside `ci`, the test stage's binary ([`TESTED_SIM`]): `cargo build -p sac-sim` resolves
/// sac-sim's features alone rather than the workspace's test features, so it would compile every
/// dependency a second time (minutes on 2 cores). Elsewhere it is built here.
fn sim_debug_binary() -> Result<PathBuf, String> {
    if let Some(sim) = TESTED_SIM.get() {
        return Ok(sim.clone());
    }
    let mut build = cargo_with(&["build", "-p", "sac-sim", "--bin", "sac-sim"]);
    build.current_dir(workspace_root());
    run(build)?;
    Ok(target_dir().join("debug").join("sac-sim"))
}

/// The target directory cargo builds into: `CARGO_TARGET_DIR` (relative to the workspace root
/// when it is relative) or the workspace's `target/`.
fn target_dir() -> std::path::PathBuf {
    let root = workspace_root();
    env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), |t| root.join(t))
}

/// Prints a one-line notice before a long first build: when `profile_dir` of the target
/// directory (`release`, `debug`, `wasm32-unknown-unknown/release`) holds no build yet, it says
/// how many crates `cargo tree TREE_ARGS` (e.g. `-p sac-sim`) lists, so that a fresh clone's
/// silent minutes are expected. Cargo's own progress follows: every xtask command lets cargo
/// print it (no `--quiet`, stderr not captured), a bar on a terminal and its `Compiling …`
/// lines elsewhere (CI).
fn first_build_notice(profile_dir: &str, tree_args: &[&std::ffi::OsStr]) {
    let fingerprints = target_dir().join(profile_dir).join(".fingerprint");
    let built = std::fs::read_dir(&fingerprints).is_ok_and(|mut d| d.next().is_some());
    if built {
        return;
    }
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let mut tree = cargo_with(&["tree", "--quiet", "--prefix", "none", "-e", "normal,build"]);
    tree.args(tree_args)
        .current_dir(workspace_root())
        .stderr(std::process::Stdio::null());
    let crates = tree
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| crate_count(&String::from_utf8_lossy(&o.stdout)))
        .filter(|&n| n > 0);
    let what = crates.map_or_else(String::new, |n| format!("compiling {n} crates, "));
    eprintln!(
        "xtask: first build ({profile_dir} profile): {what}this takes a few minutes on {cores} core{}",
        if cores == 1 { "" } else { "s" }
    );
}

/// The distinct packages (name and version) in `cargo tree --prefix none` output.
fn crate_count(tree: &str) -> usize {
    let mut seen: Vec<(&str, &str)> = tree
        .lines()
        .filter_map(|l| {
            let mut words = l.split_whitespace();
            Some((words.next()?, words.next()?))
        })
        .collect();
    seen.sort_unstable();
    seen.dedup();
    seen.len()
}

fn sim(args: &[String]) -> Result<(), String> {
    first_build_notice("release", &["-p".as_ref(), "sac-sim".as_ref()]);
    // No `--quiet`: cargo's progress shows while the harness builds (minutes on a fresh clone),
    // then `Running …` and the harness's own output.
    let mut c = cargo_with(&["run", "--release", "-p", "sac-sim", "--"]);
    c.args(args);
    let status = c
        .status()
        .map_err(|e| format!("could not start cargo: {e}"))?;
    match status.code() {
        Some(0) => Ok(()),
        // The harness has already printed its own message.
        Some(code) => std::process::exit(code),
        None => Err(format!("the simulation was stopped ({status})")),
    }
}

/// The workspace's root directory (the parent of `xtask/`).
fn workspace_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap_or(std::path::Path::new(".."))
        .to_path_buf()
}

/// `true` when `tool` is on PATH.
fn has_tool(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .stdout(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Installs Debian `packages` (providing `what`) with apt-get, as root or through `sudo -n`; the
/// error says what is missing and how to install it by hand. `who` prefixes the messages.
fn apt_install(who: &str, what: &str, packages: &[&str]) -> Result<(), String> {
    let by_hand = format!("apt-get install {}", packages.join(" "));
    if !has_tool("apt-get") {
        return Err(format!(
            "{who}: {what} is not installed and apt-get is not available to install it (`{by_hand}` on Debian)"
        ));
    }
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    let apt = |args: &[&str]| {
        let mut c = if root {
            Command::new("apt-get")
        } else {
            let mut c = Command::new("sudo");
            c.args(["-n", "apt-get"]);
            c
        };
        c.args(args).env("DEBIAN_FRONTEND", "noninteractive");
        c
    };
    eprintln!("xtask {who}: {what} is missing; installing it with apt-get");
    let mut install = vec!["install", "-y", "--no-install-recommends"];
    install.extend_from_slice(packages);
    // The package lists are read once per xtask run: `ci` installs up to seven packages.
    static UPDATED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    let update = || {
        if UPDATED.load(std::sync::atomic::Ordering::Relaxed) {
            return Ok(());
        }
        run(apt(&["update"]))?;
        UPDATED.store(true, std::sync::atomic::Ordering::Relaxed);
        Ok(())
    };
    update()
        .and_then(|()| run(apt(&install)))
        .map_err(|e| {
            format!(
                "{e}\n{who}: could not install {what} with apt-get{}; install it (`{by_hand}`) and re-run",
                if root { "" } else { " (not root, and `sudo -n` failed)" }
            )
        })
}

/// Installs the embedded target when rustup does not list it.
fn ensure_target(target: &str) -> Result<(), String> {
    let out = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map_err(|e| format!("rustup is needed to install the {target} target: {e}"))?;
    if String::from_utf8_lossy(&out.stdout)
        .lines()
        .any(|l| l.trim() == target)
    {
        return Ok(());
    }
    let mut c = Command::new("rustup");
    c.args(["target", "add", target]);
    run(c)
}

fn ensure_component(component: &str) -> Result<(), String> {
    let out = Command::new("rustup")
        .args(["component", "list", "--installed"])
        .output()
        .map_err(|e| format!("rustup is needed to install {component}: {e}"))?;
    if String::from_utf8_lossy(&out.stdout)
        .lines()
        .any(|l| l.starts_with(component))
    {
        return Ok(());
    }
    let mut c = Command::new("rustup");
    c.args(["component", "add", component]);
    run(c)
}

/// The stages of `cargo xtask ci`, timed: a summary of each stage's wall time is printed at the
/// end (and when a stage fails), so a slow stage is seen in the CI log itself.
struct Stages {
    started: std::time::Instant,
    times: Vec<(&'static str, std::time::Duration)>,
}

impl Stages {
    fn new() -> Self {
        Self {
            started: std::time::Instant::now(),
            times: Vec::new(),
        }
    }

    /// Runs stage `name`, recording its wall time.
    fn run(
        &mut self,
        name: &'static str,
        stage: impl FnOnce() -> Result<(), String>,
    ) -> Result<(), String> {
        let t0 = std::time::Instant::now();
        let result = stage();
        self.times.push((name, t0.elapsed()));
        if result.is_err() {
            self.summary();
        }
        result
    }

    fn summary(&self) {
        eprintln!("xtask ci: wall time per stage");
        for (name, d) in &self.times {
            eprintln!("  {name:<12} {:>7.1} s", d.as_secs_f64());
        }
        eprintln!(
            "  {:<12} {:>7.1} s",
            "total",
            self.started.elapsed().as_secs_f64()
        );
    }
}

fn ci() -> Result<(), String> {
    let mut stages = Stages::new();
    stages.run("toolchain", || {
        ensure_target(EMBEDDED_TARGET)?;
        ensure_component("rustfmt")?;
        ensure_component("clippy")
    })?;
    stages.run("fmt", || run(cargo_with(&["fmt", "--all", "--check"])))?;
    stages.run("clippy", || {
        run(cargo_with(&[
            "clippy",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ]))
    })?;
    let test_start = SystemTime::now();
    stages.run("test", || run(cargo_with(&["test", "--workspace"])))?;
    let tested = target_dir().join("debug").join("sac-sim");
    let fresh = std::fs::metadata(&tested)
        .and_then(|m| m.modified())
        .is_ok_and(|t| t >= test_start);
    if fresh {
        let _ = TESTED_SIM.set(tested);
    }
    // Every public item is documented (`missing_docs`); its links must resolve too.
    stages.run("doc", || {
        let mut doc = cargo_with(&["doc", "--workspace", "--no-deps"]);
        doc.env("RUSTDOCFLAGS", "-D warnings");
        run(doc)
    })?;
    stages.run("no_std", || {
        let mut cross = cargo_with(&["build", "--release", "--target", EMBEDDED_TARGET]);
        for p in NO_STD_CRATES {
            cross.args(["-p", p]);
        }
        cross.args(["--features", NO_STD_DEFMT]);
        run(cross)
    })?;
    stages.run("fw", || fw::run(&[]))?;
    stages.run("capi", || capi::run(&[]))?;
    stages.run("cluster", || cluster::run(&[]))?;
    stages.run("py", || py::run_py(&[]))?;
    stages.run("web", || web::run(&["--test".into()]))?;
    // Each criterion bench once (criterion's test mode): the benches build, set up and run. The
    // criterion-only `--warm-up-time` keeps `cargo bench -- <criterion flags>` working: libtest
    // rejects it, so this fails if any member's lib or bin target loses `bench = false` (libtest
    // alone would accept `--test` and pass). The test profile, not the bench profile's fat LTO:
    // this checks that the benches build and run, not how fast, and reuses what the test stage
    // compiled (a release build shares nothing with it: the workspace's features differ);
    // `cargo xtask bench` times them with the bench profile.
    stages.run("bench", || {
        run(cargo_with(&[
            "bench",
            "--workspace",
            "--profile",
            "test",
            "--",
            "--test",
            "--warm-up-time",
            "1",
        ]))
    })?;
    // Each fuzz target for a bounded time (`fuzz.rs`), or "nightly not available: fuzz stage
    // skipped" where no nightly toolchain can be had: libFuzzer needs nightly's sanitizer flags.
    stages.run("fuzz", fuzz::ci)?;
    stages.summary();
    eprintln!("xtask ci: all checks passed");
    Ok(())
}
