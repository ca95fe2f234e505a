//! `cargo xtask bench [--quick] [--peers] [--write] [--no-fw]`: runs the criterion benches of the
//! root package (`benches/`) and prints one table per group — `step`, `sim`, `scaling`, `plant`
//! (with its ratios to the peers and their targets), `joint_terms`, `playground` and `tune` —
//! every number from this one run.
//!
//! * full: every bench binary and group, with the benches' own sample settings;
//! * `--quick`: the `step`, `sim` and `plant` groups only, in criterion's `--quick` mode (each id
//!   measured until its estimate is within criterion's significance level, at most its
//!   measurement time);
//! * `--peers`: Pinocchio (C++) beside our chain (see `bench/peers.rs`), and the same benches
//!   built again with `RUSTFLAGS="-C target-cpu=native"` in `<target>/native`: the native
//!   columns. Not part of `cargo xtask ci`;
//! * `--write`: the page `docs/performance.md`, each table stamped with the commit, the machine,
//!   the date and the command; it also runs `cargo xtask fw` for the firmware's instruction
//!   counts, unless `--no-fw`.
//!
//! Timing targets are printed beside their ratios and are informative: nothing fails on timing.
//! How criterion's results are read back: `bench/report.rs`.

mod json;
mod peers;
mod report;

use report::{Firmware, Input, Stamp};
use std::env;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

/// The criterion filter of `--quick` (criterion matches it against the full ids).
const QUICK_FILTER: &str = "^(step|sim|plant)/";

/// `cargo xtask bench ...`.
pub fn run(args: &[String]) -> Result<(), String> {
    let (mut quick, mut peers, mut write, mut fw) = (false, false, false, true);
    for a in args {
        match a.as_str() {
            "--quick" => quick = true,
            "--peers" => peers = true,
            "--write" => write = true,
            "--no-fw" => fw = false,
            "-h" | "--help" => {
                println!(
                    "usage: cargo xtask bench [--quick] [--peers] [--write] [--no-fw]\n\n\
                     Runs every criterion bench (benches/) and prints one table per group (step,\n\
                     sim, scaling, plant and its ratios against their targets, joint_terms,\n\
                     playground, tune).\n  \
                     --quick  groups step, sim and plant only, in criterion's quick mode\n  \
                     --peers  Pinocchio's RNEA, CRBA and ABA beside ours (pip and a C++ compiler),\n           \
                     and native columns (-C target-cpu=native, -march=native)\n  \
                     --write  write docs/performance.md (runs `cargo xtask fw` for its counts)\n  \
                     --no-fw  with --write: leave the firmware's counts out"
                );
                return Ok(());
            }
            other => {
                return Err(format!(
                    "unknown argument `{other}` to `cargo xtask bench` (expected --quick, \
                     --peers, --write or --no-fw)"
                ));
            }
        }
    }
    let root = workspace_root();
    let target = target_dir(&root);
    let started = SystemTime::now();
    let command = std::iter::once("cargo xtask bench".to_string())
        .chain(args.iter().cloned())
        .collect::<Vec<_>>()
        .join(" ");
    let stamp = stamp(&root, started, command);
    let mut notes = Vec::new();

    // The firmware first: its build is over before any timing starts.
    let firmware = if !write {
        Firmware::Missing("not asked (`--write` runs `cargo xtask fw`)".into())
    } else if !fw {
        Firmware::Missing("left out (`--no-fw`)".into())
    } else {
        firmware()
    };

    let peer_run = if peers {
        peers::pinocchio(&root, &target)
    } else {
        peers::PeerRun::default()
    };
    notes.extend(peer_run.notes.iter().cloned());
    for t in [&peer_run.portable, &peer_run.native].into_iter().flatten() {
        notes.push(format!(
            "{}: the median of 7 passes of 32 768 calls over the ring, ns per call \
             (benches/peers/pinocchio/timer.cpp).",
            t.label
        ));
    }

    // Pinocchio's check values, which the `plant` set-up compares with our chain (benches/chain.rs).
    let check = peer_run
        .portable
        .as_ref()
        .map(|_| target.join("peers").join("pinocchio.json"));
    let check = check.as_deref();
    let dir = criterion_dir(&target);
    bench(&root, quick, None, check)?;
    let results = report::collect(&dir, started)?;
    let native = if peers {
        let native_target = target.join("native");
        let native_dir = native_target.join("criterion");
        bench(&root, quick, Some((&native_target, &native_dir)), check)?;
        Some(report::collect(&native_dir, started)?)
    } else {
        None
    };

    let input = Input {
        results: &results,
        native: native.as_ref(),
        peers,
        pinocchio: peer_run.portable.as_ref(),
        pinocchio_native: peer_run.native.as_ref(),
        firmware: &firmware,
        stamp: &stamp,
        notes: &notes,
        quick,
    };
    let page = report::page(&input);
    println!("\n{page}");
    if write {
        let path = root.join("docs").join("performance.md");
        std::fs::write(&path, &page)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        eprintln!("xtask bench: wrote {}", path.display());
    }
    Ok(())
}

/// `cargo bench -p sac --benches`, all of it or the quick subset; `native`: the target and
/// criterion directories of the `-C target-cpu=native` build; `check`: Pinocchio's JSON, whose
/// check values the `plant` group's set-up compares with our chain (`SAC_PINOCCHIO_CHECK`,
/// benches/chain.rs), failing the run when they differ.
fn bench(
    root: &Path,
    quick: bool,
    native: Option<(&Path, &Path)>,
    check: Option<&Path>,
) -> Result<(), String> {
    let mut c = super::cargo_with(&["bench", "-p", "sac", "--benches"]);
    c.current_dir(root);
    if let Some(json) = check {
        c.env("SAC_PINOCCHIO_CHECK", json);
    }
    if let Some((target, criterion)) = native {
        let flags = env::var("RUSTFLAGS").unwrap_or_default();
        c.env("RUSTFLAGS", format!("{flags} -C target-cpu=native").trim())
            .env("CARGO_TARGET_DIR", target)
            .env("CRITERION_HOME", criterion);
    }
    if quick {
        c.args(["--", "--quick", QUICK_FILTER]);
    }
    super::run(c)
}

/// `cargo xtask fw`, then what the firmware printed (it keeps it beside its ELF).
fn firmware() -> Firmware {
    if let Err(e) = super::fw::run(&[]) {
        return Firmware::Missing(format!("`cargo xtask fw` failed: {e}"));
    }
    let dir = super::fw::firmware_dir().join("target");
    let path = super::fw::saved_output_path(&dir);
    match std::fs::read_to_string(&path) {
        Ok(out) => Firmware::Output(out),
        Err(e) => Firmware::Missing(format!("cannot read {}: {e}", path.display())),
    }
}

/// Prints a command as `super::run` does.
fn show(c: &Command) {
    eprintln!("$ {}", format!("{c:?}").replace('"', ""));
}

/// The workspace root: the parent of this crate's directory.
fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent().unwrap_or(here).to_path_buf()
}

/// The target directory: `$CARGO_TARGET_DIR`, else the one `cargo metadata` reports.
fn target_dir(root: &Path) -> PathBuf {
    if let Some(target) = env::var_os("CARGO_TARGET_DIR") {
        return PathBuf::from(target);
    }
    let metadata = super::cargo()
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .current_dir(root)
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|json| {
            let fields = json::object_fields(&json)?;
            json::string_value(json::field(&fields, "target_directory")?)
        });
    metadata.map_or_else(|| root.join("target"), PathBuf::from)
}

/// Where criterion writes its results, found the way criterion finds it.
fn criterion_dir(target: &Path) -> PathBuf {
    env::var_os("CRITERION_HOME").map_or_else(|| target.join("criterion"), PathBuf::from)
}

/// The commit, machine, date and command of this run.
fn stamp(root: &Path, started: SystemTime, command: String) -> Stamp {
    let output = |program: &str, args: &[&str]| -> Option<String> {
        let o = Command::new(program)
            .args(args)
            .current_dir(root)
            .output()
            .ok()?;
        o.status
            .success()
            .then(|| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = output("git", &["rev-parse", "--short", "HEAD"]).map_or_else(
        || "unknown (no git)".to_string(),
        |c| {
            let dirty = output("git", &["status", "--porcelain"]).is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{c} + local changes")
            } else {
                c
            }
        },
    );
    let machine = output("lscpu", &[])
        .and_then(|l| report::machine(&l))
        .unwrap_or_else(|| "unknown (no lscpu)".to_string());
    let secs = started
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let rustc = output("rustc", &["-V"]).unwrap_or_else(|| "rustc: unknown".to_string());
    Stamp {
        commit,
        machine,
        date: report::utc(secs),
        command,
        rustc,
    }
}
