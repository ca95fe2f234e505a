//! `cargo xtask capi`: the C ABI (`crates/capi`, `sac-capi`) from C and C++, on the desktop and
//! in C firmware on the emulated Cortex-M4F.
//!
//! 1. The header: `include/sac.h` regenerated with cbindgen (Debian's package, installed with
//!    apt when missing) must equal the committed one (`--bless` rewrites it instead).
//! 2. The library for the host (release) and the Rust reference runs (`examples/reference.rs`).
//! 3. The host C program (`tests/c/host.c`, the system `cc`) runs the paper's closed loop for
//!    DSAC, DMSAC and fuzzy in f64 and f32: its files must equal the Rust ones byte for byte.
//! 4. The callback form (`tests/c/callbacks.c`): the two-link arm in C equals the built-in one
//!    to round-off (the program checks), and a spatial three-joint arm equals the Rust
//!    `ChainTask` controller to 1e-9 of its peak torque.
//! 5. The C++ program through `include/sac.hpp` (`c++ -std=c++17 -fno-exceptions`): the same
//!    files as the Rust run, byte for byte.
//!
//!    Both programs also run the board's signals: the encoders' counts to angles and the
//!    velocity estimator over the f32 DSAC run's angles with lost (NaN) samples, every estimate
//!    equal to the Rust `sac_io` run's (`velocity-f32`); and the C program the f32 DSAC loop
//!    sensing the arm through them, equal to the Rust run (`sensed-dsac-f32`).
//! 6. C firmware (`tests/fw/main.c`, Debian's `gcc-arm-none-eabi` and newlib, installed with apt
//!    when missing) linked with the library built for thumbv7em-none-eabihf, every exported
//!    function kept (`-u`): its ELF must hold every `sac_*` symbol and no panic machinery (the
//!    symbol names `cargo xtask fw` looks for). In QEMU, its trajectory digest per controller
//!    must equal the FNV-1a 64 of the Rust f32 run (which the Rust firmware matches bit for bit),
//!    and its instructions per step must be within 10 % of the Rust firmware's, or within the
//!    call's fixed overhead of 64 instructions when that is more (`cargo xtask
//!    fw`'s output, kept beside the firmware ELF, or the firmware run here when missing). The
//!    velocity estimator's digest must equal the Rust run's too; its instructions and the
//!    encoders' conversion's are printed beside the Rust firmware's.
//!
//! Ends with the line `c api: dsac dmsac fuzzy and the velocity estimator bit-identical to Rust
//! (host C, host C++, Cortex-M4F C firmware)`, or an error saying what differs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::{env, fs};

use super::{EMBEDDED_TARGET, apt_install, cargo_with, ensure_target, fw, has_tool};

const CONTROLLERS: [&str; 3] = ["dsac", "dmsac", "fuzzy"];
/// The board runs the C program writes besides the paper's, with their record bytes: the
/// velocity estimates (2 `f32`) and the sensed DSAC loop (the paper runs' 10 `f32`).
const BOARD_RUNS: [(&str, usize); 2] = [("velocity-f32", 8), ("sensed-dsac-f32", 40)];
/// The C firmware's instructions per step may differ from the Rust firmware's by this share, or
/// by [`CALL_OVERHEAD_INSNS`], whichever is larger.
const INSNS_TOLERANCE: f64 = 0.10;
/// The C ABI's fixed cost of one step call, in instructions: the exported function's checks, the
/// jump through the stored `init` pointer, the stack arguments and `SacStepInfoF32` written field
/// by field (27 to 37 for every controller), and the difference between the library's copy of
/// the step and the firmware's, each compiled (and register-allocated) on its own: ±25 since the
/// step was shortened (C firmware against Rust firmware: DSAC +14, DMSAC +60, fuzzy +43). A bound
/// of 10 % alone would fail a short step on layout noise.
const CALL_OVERHEAD_INSNS: f64 = 64.0;
/// Steps of the Rust f32 run the firmware digest covers (all of it: the firmware's 10 000).
const RECORD_F32_BYTES: usize = 10 * 4;

/// The entry point of `cargo xtask capi [--bless]`.
pub fn run(args: &[String]) -> Result<(), String> {
    let mut bless = false;
    for a in args {
        match a.as_str() {
            "--bless" => bless = true,
            other => return Err(format!("capi: unknown option `{other}` (options: --bless)")),
        }
    }
    let root = super::workspace_root();
    let crate_dir = root.join("crates").join("capi");
    let target = env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let out = target.join("capi");
    fs::create_dir_all(&out).map_err(|e| format!("capi: cannot create {}: {e}", out.display()))?;

    check_header(&crate_dir, &out, bless)?;

    // The host library and the Rust reference runs, one build.
    let mut b = cargo_with(&[
        "build",
        "--release",
        "-p",
        "sac-capi",
        "--lib",
        "--example",
        "reference",
    ]);
    b.current_dir(&root);
    super::run(b)?;
    let host_lib = target.join("release").join("libsac_capi.a");
    let mut reference = Command::new(target.join("release").join("examples").join("reference"));
    reference.arg(&out);
    super::run(reference)?;

    let include = crate_dir.join("include");
    let tests = crate_dir.join("tests");
    let host_libs = ["-lm", "-lpthread", "-ldl"];
    let cc = env::var("CC").unwrap_or_else(|_| "cc".into());
    let cxx = env::var("CXX").unwrap_or_else(|_| "c++".into());
    let compile = |compiler: &str, std: &str, src: &Path, exe: &Path, extra: &[&str]| {
        let mut c = Command::new(compiler);
        c.args([
            std,
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-ffp-contract=off",
        ])
        .args(extra)
        .arg("-I")
        .arg(&include)
        .arg(src)
        .arg(&host_lib)
        .args(host_libs)
        .arg("-o")
        .arg(exe);
        super::run(c)
    };
    let exec = |exe: &Path| {
        let mut c = Command::new(exe);
        c.arg(&out);
        super::run(c)
    };

    // Host C.
    let host_c = out.join("host-c");
    compile(
        &cc,
        "-std=c11",
        &tests.join("c").join("host.c"),
        &host_c,
        &[],
    )?;
    exec(&host_c)?;
    let mut differ = Vec::new();
    differ.extend(compare_runs(&out, "c", "host C")?);
    differ.extend(compare_board_runs(&out, "c", "host C", &BOARD_RUNS)?);

    // Callbacks.
    let callbacks = out.join("callbacks-c");
    compile(
        &cc,
        "-std=c11",
        &tests.join("c").join("callbacks.c"),
        &callbacks,
        &[],
    )?;
    exec(&callbacks)?;
    let (diff, peak) = max_diff(
        &out.join("rust-chain3-f64.bin"),
        &out.join("c-chain3-f64.bin"),
    )?;
    println!(
        "callbacks spatial3 dsac: max |diff| {diff:.3e} of peak {peak:.1} over tau and y_m ({:.2e}) \
         against the Rust ChainTask controller",
        diff / peak
    );
    if !(diff <= 1e-9 * peak) {
        differ.push(format!(
            "the spatial three-joint arm through callbacks differs from ChainTask by {diff:e} \
             (peak {peak:e})"
        ));
    }

    // Host C++.
    let host_cpp = out.join("host-cpp");
    compile(
        &cxx,
        "-std=c++17",
        &tests.join("c").join("host.cpp"),
        &host_cpp,
        &["-fno-exceptions"],
    )?;
    exec(&host_cpp)?;
    differ.extend(compare_runs(&out, "cpp", "host C++")?);
    differ.extend(compare_board_runs(
        &out,
        "cpp",
        "host C++",
        &BOARD_RUNS[..1],
    )?);

    // C firmware on the emulated Cortex-M4F.
    differ.extend(firmware(&root, &crate_dir, &target, &out)?);

    if differ.is_empty() {
        println!(
            "c api: dsac dmsac fuzzy and the velocity estimator bit-identical to Rust (host C, \
             host C++, Cortex-M4F C firmware)"
        );
        Ok(())
    } else {
        Err(format!("capi: {}", differ.join("; ")))
    }
}

/// Regenerates the header and compares it with the committed one (or writes it with `bless`).
fn check_header(crate_dir: &Path, out: &Path, bless: bool) -> Result<(), String> {
    if !has_tool("cbindgen") {
        apt_install("capi", "cbindgen (the C header generator)", &["cbindgen"])?;
    }
    let fresh = out.join("sac.h");
    let mut c = Command::new("cbindgen");
    c.current_dir(crate_dir)
        .args([
            "--quiet",
            "--config",
            "cbindgen.toml",
            "--crate",
            "sac-capi",
            "--output",
        ])
        .arg(&fresh)
        .arg(".");
    super::run(c)?;
    let committed_path = crate_dir.join("include").join("sac.h");
    let new = fs::read_to_string(&fresh).map_err(|e| format!("capi: {}: {e}", fresh.display()))?;
    let old = fs::read_to_string(&committed_path).unwrap_or_default();
    if new == old {
        println!("header crates/capi/include/sac.h up to date");
        return Ok(());
    }
    if bless {
        fs::write(&committed_path, new)
            .map_err(|e| format!("capi: cannot write {}: {e}", committed_path.display()))?;
        println!("header crates/capi/include/sac.h rewritten");
        return Ok(());
    }
    let version = Command::new("cbindgen")
        .arg("--version")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    let first = new
        .lines()
        .zip(old.lines())
        .position(|(a, b)| a != b)
        .map_or(new.lines().count().min(old.lines().count()), |i| i)
        + 1;
    Err(format!(
        "capi: crates/capi/include/sac.h is stale: {version} generates a different header from \
         the crate (first difference at line {first}; the fresh one is {}). Run `cargo xtask capi \
         --bless` and commit the header (it is generated with Debian's cbindgen 0.24.3)",
        fresh.display()
    ))
}

/// Compares `<prefix>-<controller>-<precision>.bin` with the Rust run; the differences found.
fn compare_runs(out: &Path, prefix: &str, what: &str) -> Result<Vec<String>, String> {
    let mut differ = Vec::new();
    for c in CONTROLLERS {
        for p in ["f64", "f32"] {
            let rust = read(&out.join(format!("rust-{c}-{p}.bin")))?;
            let other = read(&out.join(format!("{prefix}-{c}-{p}.bin")))?;
            if rust == other {
                println!(
                    "{what} {c} {p}: {} steps bit-identical to Rust",
                    rust.len() / record_bytes(p)
                );
            } else {
                let size = record_bytes(p);
                let step = rust
                    .chunks(size)
                    .zip(other.chunks(size))
                    .position(|(a, b)| a != b)
                    .unwrap_or(rust.len().min(other.len()) / size);
                differ.push(format!("{what} {c} {p} differs from Rust from step {step}"));
            }
        }
    }
    Ok(differ)
}

/// Compares `<prefix>-<name>.bin` with `rust-<name>.bin` for each board run `(name, record
/// bytes)`; the differences found.
fn compare_board_runs(
    out: &Path,
    prefix: &str,
    what: &str,
    runs: &[(&str, usize)],
) -> Result<Vec<String>, String> {
    let mut differ = Vec::new();
    for &(name, size) in runs {
        let rust = read(&out.join(format!("rust-{name}.bin")))?;
        let other = read(&out.join(format!("{prefix}-{name}.bin")))?;
        if rust == other {
            println!(
                "{what} {name}: {} samples bit-identical to Rust",
                rust.len() / size
            );
        } else {
            let step = rust
                .chunks(size)
                .zip(other.chunks(size))
                .position(|(a, b)| a != b)
                .unwrap_or(rust.len().min(other.len()) / size);
            differ.push(format!(
                "{what} {name} differs from Rust from sample {step}"
            ));
        }
    }
    Ok(differ)
}

fn record_bytes(precision: &str) -> usize {
    if precision == "f64" {
        80
    } else {
        RECORD_F32_BYTES
    }
}

fn read(path: &Path) -> Result<Vec<u8>, String> {
    fs::read(path).map_err(|e| format!("capi: cannot read {}: {e}", path.display()))
}

/// The largest |a − b| and |a| over two files of little-endian f64s.
fn max_diff(a: &Path, b: &Path) -> Result<(f64, f64), String> {
    let (a, b) = (read(a)?, read(b)?);
    if a.len() != b.len() || a.is_empty() {
        return Err(format!(
            "capi: {} and {} differ in length",
            a.len(),
            b.len()
        ));
    }
    let f = |c: &[u8]| f64::from_le_bytes(c.try_into().unwrap_or([0; 8]));
    let (mut diff, mut peak) = (0.0_f64, 0.0_f64);
    for (x, y) in a.chunks_exact(8).zip(b.chunks_exact(8)) {
        let (x, y) = (f(x), f(y));
        diff = diff.max((x - y).abs());
        peak = peak.max(x.abs());
        if x.is_nan() || y.is_nan() {
            diff = f64::INFINITY;
        }
    }
    Ok((diff, peak))
}

/// FNV-1a 64 of `bytes` (as `sac_scalar::fnv1a64` and the C firmware compute it).
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Finds `arm-none-eabi-gcc` with newlib, installing both with apt when missing.
fn ensure_arm_gcc() -> Result<(), String> {
    let has_newlib = || {
        Command::new("arm-none-eabi-gcc")
            .arg("-print-file-name=nano.specs")
            .output()
            .is_ok_and(|o| {
                o.status.success() && Path::new(String::from_utf8_lossy(&o.stdout).trim()).is_file()
            })
    };
    if has_tool("arm-none-eabi-gcc") && has_newlib() {
        return Ok(());
    }
    apt_install(
        "capi",
        "the Arm bare-metal C toolchain (arm-none-eabi-gcc, newlib)",
        &["gcc-arm-none-eabi", "libnewlib-arm-none-eabi"],
    )
}

/// Names of the defined global functions of `file` starting with `prefix` (`arm-none-eabi-nm`),
/// and of every symbol when `prefix` is empty.
fn symbols(file: &Path, defined_functions_only: bool) -> Result<Vec<String>, String> {
    let mut c = Command::new("arm-none-eabi-nm");
    if defined_functions_only {
        c.args(["-g", "--defined-only"]);
    }
    let o = c
        .arg(file)
        .output()
        .map_err(|e| format!("capi: could not run arm-none-eabi-nm: {e}"))?;
    if !o.status.success() {
        return Err(format!("capi: arm-none-eabi-nm {} failed", file.display()));
    }
    Ok(String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter_map(|l| {
            let mut w = l.split_whitespace().rev();
            let name = w.next()?;
            let kind = w.next()?;
            (!defined_functions_only || kind == "T").then(|| name.to_string())
        })
        .collect())
}

/// Builds, checks and runs the C firmware; the differences from the Rust firmware found.
fn firmware(
    root: &Path,
    crate_dir: &Path,
    target: &Path,
    out: &Path,
) -> Result<Vec<String>, String> {
    ensure_target(EMBEDDED_TARGET)?;
    // The same command as `cargo xtask ci`'s cross build selects this crate with: one build.
    let mut b = cargo_with(&[
        "build",
        "--release",
        "--target",
        EMBEDDED_TARGET,
        "-p",
        "sac-capi",
    ]);
    b.current_dir(root);
    super::run(b)?;
    ensure_arm_gcc()?;
    let lib = target
        .join(EMBEDDED_TARGET)
        .join("release")
        .join("libsac_capi.a");
    let exports: Vec<String> = symbols(&lib, true)?
        .into_iter()
        .filter(|s| s.starts_with("sac_"))
        .collect();
    if exports.len() < 40 {
        return Err(format!(
            "capi: {} exports only {} sac_* functions: is it machine code?",
            lib.display(),
            exports.len()
        ));
    }
    let elf = out.join("sac-capi-fw.elf");
    let fw_dir = crate_dir.join("tests").join("fw");
    let mut gcc = Command::new("arm-none-eabi-gcc");
    gcc.args([
        "-mcpu=cortex-m4",
        "-mthumb",
        "-mfloat-abi=hard",
        "-mfpu=fpv4-sp-d16",
        "-O2",
        "-std=c11",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-ffp-contract=off",
        "-ffunction-sections",
        "-fdata-sections",
        "-nostartfiles",
        "-Wl,--gc-sections",
        "-Wl,--no-warn-execstack",
        "--specs=nano.specs",
        "--specs=nosys.specs",
    ])
    .arg("-I")
    .arg(crate_dir.join("include"))
    .arg("-T")
    .arg(fw_dir.join("link.ld"))
    // Every exported function stays in the image, so the panic check covers them all.
    .args(exports.iter().map(|s| format!("-Wl,-u,{s}")))
    .arg(fw_dir.join("main.c"))
    .arg(&lib)
    .arg("-lm")
    .arg("-o")
    .arg(&elf);
    super::run(gcc)?;

    // No panic path: every export linked, no panic machinery symbol.
    let linked = symbols(&elf, false)?;
    let missing: Vec<&String> = exports.iter().filter(|e| !linked.contains(e)).collect();
    if !missing.is_empty() {
        return Err(format!(
            "capi: the firmware image lacks exported functions (the no-panic check would be \
             blind to them): {missing:?}"
        ));
    }
    let panics: Vec<&String> = linked
        .iter()
        .filter(|s| fw::PANIC_SYMBOLS.iter().any(|p| s.contains(p)))
        .collect();
    if !panics.is_empty() {
        return Err(format!(
            "capi: an exported function has a panic path: the C firmware links {panics:?}"
        ));
    }
    println!(
        "no_panic_symbols sac-capi-fw ok ({} exported functions linked, none reaches the panic \
         machinery)",
        exports.len()
    );

    let qemu = fw::ensure_qemu()?;
    let c_out = fw::run_firmware(&qemu, &elf)?;
    let c_facts = facts(&c_out);
    let rust_out = rust_firmware_output(&qemu)?;
    let rust_facts = facts(&rust_out);

    let mut differ = Vec::new();
    if !c_out.lines().any(|l| l.trim() == "result pass") {
        differ.push("the C firmware did not print `result pass`".to_string());
    }
    println!(
        "controller   digest (C firmware = Rust f32 run)   insns/step C   Rust   C-ABI overhead"
    );
    for c in CONTROLLERS {
        let name = format!("{c}_f32");
        let want = fnv1a64(&read(&out.join(format!("rust-{c}-f32.bin")))?);
        let got = c_facts
            .get(&("digest".into(), name.clone()))
            .cloned()
            .unwrap_or_default();
        let want_hex = format!("0x{want:016x}");
        if got != want_hex {
            differ.push(format!(
                "C firmware {name}: trajectory digest {got} differs from the Rust run's {want_hex}"
            ));
        }
        let count = |f: &BTreeMap<(String, String), String>| {
            f.get(&("insns_per_step".into(), name.clone()))
                .and_then(|v| v.parse::<u64>().ok())
        };
        match (count(&c_facts), count(&rust_facts)) {
            (Some(cn), Some(rn)) => {
                let over = cn as f64 - rn as f64;
                println!(
                    "{name:<12} {got:<36} {cn:>12} {rn:>6}   {over:+.0} ({:+.1} %)",
                    100.0 * over / rn as f64
                );
                let bound = (INSNS_TOLERANCE * rn as f64).max(CALL_OVERHEAD_INSNS);
                if !(over.abs() <= bound) {
                    differ.push(format!(
                        "C firmware {name}: {cn} instructions per step, more than {bound:.0} \
                         (10 % or the call's fixed {CALL_OVERHEAD_INSNS} instructions) from the \
                         Rust firmware's {rn}"
                    ));
                }
            }
            _ => differ.push(format!(
                "no instruction count for {name} (C or Rust firmware)"
            )),
        }
    }
    // The velocity estimator: its digest is the Rust run's; its cost and the encoders'
    // conversion's beside the Rust firmware's (no bound: the C ABI's checks and whole-struct
    // copies are a larger share of so short a call).
    let want = format!(
        "0x{:016x}",
        fnv1a64(&read(&out.join("rust-velocity-f32.bin"))?)
    );
    let got = c_facts
        .get(&("digest".into(), "velocity_f32".into()))
        .cloned()
        .unwrap_or_default();
    if got != want {
        differ.push(format!(
            "C firmware velocity_f32: estimate digest {got} differs from the Rust run's {want}"
        ));
    }
    println!("{:<12} {got:<36}", "velocity_f32");
    println!("board call (f32, 2 joints)        insns C   Rust   C-ABI overhead");
    for (key, name) in [
        ("insns_per_step", "velocity_f32"),
        ("insns_per_call", "encoder_angles_f32"),
    ] {
        let count = |f: &BTreeMap<(String, String), String>| {
            f.get(&(key.into(), name.into()))
                .and_then(|v| v.parse::<u64>().ok())
        };
        match (count(&c_facts), count(&rust_facts)) {
            (Some(cn), Some(rn)) => {
                let over = cn as f64 - rn as f64;
                println!(
                    "{name:<33} {cn:>7} {rn:>6}   {over:+.0} ({:+.1} %)",
                    100.0 * over / rn as f64
                );
            }
            (Some(cn), None) => println!("{name:<33} {cn:>7}      -"),
            _ => differ.push(format!("no `{key} {name}` line from the C firmware")),
        }
    }
    Ok(differ)
}

/// What the Rust firmware (`cargo xtask fw`'s) printed: kept beside its ELF by `cargo xtask fw`
/// when that ran on the current ELF, else built (cached when `fw` just built it) and run here.
fn rust_firmware_output(qemu: &str) -> Result<String, String> {
    let dir = fw::firmware_dir();
    let target_dir = dir.join("target");
    fw::build(
        &dir,
        &target_dir,
        "build",
        &["-p", fw::FIRMWARE_PACKAGE, "--bins"],
    )?;
    let elf = fw::elf_path(&target_dir, fw::FIRMWARE_BIN);
    let saved = fw::saved_output_path(&target_dir);
    let modified = |p: &Path| fs::metadata(p).and_then(|m| m.modified()).ok();
    let fresh = matches!((modified(&elf), modified(&saved)), (Some(e), Some(s)) if s >= e);
    let saved_text = if fresh {
        fs::read_to_string(&saved).ok()
    } else {
        None
    };
    if let Some(text) = saved_text {
        println!(
            "(the Rust firmware's counts: {}, from `cargo xtask fw`)",
            saved.display()
        );
        return Ok(text);
    }
    let text = fw::run_firmware(qemu, &elf)?;
    let _ = fs::write(&saved, &text);
    Ok(text)
}

/// `key name value` lines.
fn facts(out: &str) -> BTreeMap<(String, String), String> {
    let mut m = BTreeMap::new();
    for line in out.lines() {
        let mut w = line.split_whitespace();
        if let (Some(k), Some(n), Some(v), None) = (w.next(), w.next(), w.next(), w.next()) {
            m.insert((k.to_string(), n.to_string()), v.to_string());
        }
    }
    m
}
