//! `cargo xtask fw`: build the firmware (crates/firmware, its own workspace: the bench, the
//! maths measurements, the RTIC application and the board example), prove its step functions and
//! the RTIC control task panic-free, run them in QEMU (installed with apt when missing) and check
//! what they print.
//!
//! Checks, each failing the command with a message that says what went wrong (the RTIC and
//! maths checks are in `fw/rtic.rs`):
//! * the no-panic bin's optimised ELF holds no panic machinery symbol, and the same bin built
//!   with `panic-canary` (one bounds-checked index added) does: the check can fail;
//! * QEMU exits 0 (the firmware exits 1 on a mismatch, an over-budget count or a panic);
//! * every controller prints `max_abs_diff_vs_host <name> 0`, `state_fingerprint_vs_host <name> ok`,
//!   `insns_per_step <name> N` and `within_budget <name> ok`; `size_of DsacState<f32>` ≤ 256 bytes;
//! * so does the velocity estimator (`velocity_f32`: `sac_io::VelocityEstimator` over the DSAC
//!   run's encoder angles, its budget per joint and sample in the firmware); the actuator model
//!   (`actuator_f32`, no budget) prints its count, `outputs_vs_host actuator_f32 ok` and
//!   `state_fingerprint_vs_host actuator_f32 ok`;
//! * the board example (`sac-board-f407`) builds;
//! * the maths measurements print every row, and our sin/cos stay accurate;
//! * the RTIC application, per controller and overloaded (see `fw/rtic.rs`).
//!
//! The instruction budgets are the firmware's (`crates/firmware/src/main.rs`, the only place they
//! are written): the firmware compares its counts with them and prints the verdict, which is all
//! this reads.
//!
//! Options: `--no-run` (build and check the ELFs only).

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use std::{env, fs, thread};

use super::{EMBEDDED_TARGET, cargo, ensure_target};

mod rtic;

/// Controllers (and the velocity estimator) the firmware must report. Every one it reports (these
/// or more) must also report its budget verdict `within_budget <name> ok`: one without a budget
/// fails.
const REQUIRED: [&str; 4] = ["dsac_f32", "dmsac_f32", "fuzzy_f32", "velocity_f32"];
/// What the firmware times without a budget: the plant (the simulator) and the actuator model.
const UNBUDGETED: [&str; 2] = ["rk4_f32", "actuator_f32"];
const DSAC_STATE_BUDGET: u64 = 256;
const QEMU_TIMEOUT: Duration = Duration::from_secs(600);

/// Substrings of symbol names that only the panic machinery has.
pub(super) const PANIC_SYMBOLS: [&str; 8] = [
    "panic",
    "rust_begin_unwind",
    "unwrap_failed",
    "expect_failed",
    "index_len_fail",
    "index_order_fail",
    "slice_index_fail",
    "len_mismatch_fail",
];

/// The entry point of `cargo xtask fw [--no-run]`.
pub fn run(args: &[String]) -> Result<(), String> {
    let mut run_qemu = true;
    for a in args {
        match a.as_str() {
            "--no-run" => run_qemu = false,
            other => return Err(format!("fw: unknown option `{other}` (options: --no-run)")),
        }
    }
    ensure_target(EMBEDDED_TARGET)?;
    let dir = firmware_dir();
    let target_dir = dir.join("target");

    // The firmware is its own workspace: the host workspace's fmt and clippy do not see it.
    // Clippy does not link, so one run sees every member (each member's own features unify
    // harmlessly here); the builds below are per package.
    let mut fmt = cargo();
    fmt.current_dir(&dir).args(["fmt", "--all", "--check"]);
    super::run(fmt)?;
    build(
        &dir,
        &target_dir,
        "clippy",
        &["--workspace", "--lib", "--bins", "--", "-D", "warnings"],
    )?;

    // The canary first (its own target dir, so the real build below stays cached): the check
    // must see the panic path that one bounds-checked index adds.
    let canary_dir = target_dir.join("canary");
    build(
        &dir,
        &canary_dir,
        "build",
        &[
            "-p",
            FIRMWARE_PACKAGE,
            "--bin",
            NOPANIC_BIN,
            "--features",
            "panic-canary",
        ],
    )?;
    let canary = Elf::read(&elf_path(&canary_dir, NOPANIC_BIN))?;
    if panic_symbols(&canary).is_empty() {
        return Err(
            "fw: the no-panic check is blind: the panic-canary build has no panic symbol".into(),
        );
    }

    build(
        &dir,
        &target_dir,
        "build",
        &["-p", FIRMWARE_PACKAGE, "--bins"],
    )?;
    let nopanic = Elf::read(&elf_path(&target_dir, NOPANIC_BIN))?;
    let found = panic_symbols(&nopanic);
    if !found.is_empty() {
        return Err(format!(
            "fw: the controllers' step functions have a panic path: {NOPANIC_BIN} links {}",
            found.join(", ")
        ));
    }
    println!(
        "no_panic_symbols {NOPANIC_BIN} ok (its panic-canary build links: {})",
        panic_symbols(&canary).join(", ")
    );
    let firmware_elf = elf_path(&target_dir, FIRMWARE_BIN);
    report_flash(&nopanic, &Elf::read(&firmware_elf)?)?;

    // The board example: compile-only (no hardware here).
    build(&dir, &target_dir, "build", &["-p", rtic::BOARD_BIN])?;
    let board = Elf::read(&elf_path(&target_dir, rtic::BOARD_BIN))?;
    report_sections(rtic::BOARD_BIN, &board);

    if !run_qemu {
        return Ok(());
    }
    let qemu = ensure_qemu()?;
    let output = run_firmware(&qemu, &firmware_elf)?;
    // Kept for `cargo xtask capi`, which compares the C firmware with these counts.
    save_output(&target_dir, &output)?;
    check_output(&output)?;
    let math = run_firmware(&qemu, &elf_path(&target_dir, MATH_BIN))?;
    rtic::check_math(&math)?;
    rtic::run(&qemu, &dir, &target_dir)?;
    eprintln!("xtask fw: all checks passed");
    Ok(())
}

pub(super) const FIRMWARE_PACKAGE: &str = "sac-firmware";
pub(super) const FIRMWARE_BIN: &str = "sac-firmware";
const NOPANIC_BIN: &str = "sac-firmware-steps";
const MATH_BIN: &str = "sac-firmware-math";

pub(super) fn firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap_or(Path::new(".."))
        .join("crates")
        .join("firmware")
}

pub(super) fn elf_path(target_dir: &Path, bin: &str) -> PathBuf {
    target_dir.join(EMBEDDED_TARGET).join("release").join(bin)
}

/// `cargo <cmd> --release` of the firmware crate, run from its own folder so that its
/// `.cargo/config.toml` applies.
pub(super) fn build(dir: &Path, target_dir: &Path, cmd: &str, args: &[&str]) -> Result<(), String> {
    let mut c = cargo();
    c.current_dir(dir)
        .args([
            cmd,
            "--release",
            "--target",
            EMBEDDED_TARGET,
            "--target-dir",
        ])
        .arg(target_dir)
        .args(args);
    super::run(c)
}

/// Where `run` keeps what the firmware (`FIRMWARE_BIN`) printed, beside its ELF.
pub(super) fn saved_output_path(target_dir: &Path) -> PathBuf {
    elf_path(target_dir, FIRMWARE_BIN).with_extension("out")
}

fn save_output(target_dir: &Path, output: &str) -> Result<(), String> {
    let path = saved_output_path(target_dir);
    fs::write(&path, output).map_err(|e| format!("fw: cannot write {}: {e}", path.display()))
}

/// Names of the symbols in `elf` that belong to the panic machinery.
fn panic_symbols(elf: &Elf) -> Vec<String> {
    let mut v: Vec<String> = elf
        .symbols
        .iter()
        .filter(|s| PANIC_SYMBOLS.iter().any(|p| s.name.contains(p)))
        .map(|s| s.name.clone())
        .collect();
    v.sort();
    v.dedup();
    v
}

/// Prints the flash the controllers take. Each step is one `#[inline(never)]` function of the
/// no-panic bin (`sac_fw_step_<name>`); its footprint is that function plus every function it
/// reaches through direct calls (`BL`/`B.W`, e.g. the outlined kinematics or `memcpy`), found by
/// walking the Thumb-2 code. Code shared by several steps counts in each. Also prints the
/// sections of both ELFs.
fn report_flash(nopanic: &Elf, firmware: &Elf) -> Result<(), String> {
    let mut steps = 0;
    for root in &nopanic.symbols {
        let Some(name) = root
            .short_name()
            .strip_prefix("sac_fw_step_")
            .map(String::from)
        else {
            continue;
        };
        let reached = nopanic.reachable(root);
        let total: u64 = reached.iter().map(|s| s.size).sum();
        let parts: Vec<String> = reached
            .iter()
            .map(|s| format!("{} {}", s.short_name(), s.size))
            .collect();
        println!("flash_bytes step_{name} {total}  ({})", parts.join(" + "));
        steps += 1;
    }
    if steps == 0 {
        return Err(format!(
            "fw: {NOPANIC_BIN} has no `sac_fw_step_*` function: were the step functions inlined?"
        ));
    }
    for (bin, elf) in [(NOPANIC_BIN, nopanic), (FIRMWARE_BIN, firmware)] {
        report_sections(bin, elf);
    }
    Ok(())
}

/// Prints the sizes of `elf`'s sections.
fn report_sections(bin: &str, elf: &Elf) {
    for sec in [".vector_table", ".text", ".rodata", ".data", ".bss"] {
        if let Some(s) = elf.sections.iter().find(|s| s.name == sec) {
            println!("section_bytes {bin} {sec} {}", s.size);
        }
    }
}

/// Finds `qemu-system-arm` with the mps2-an386 machine, installing it with apt when missing.
pub(super) fn ensure_qemu() -> Result<String, String> {
    let qemu = env::var("QEMU_SYSTEM_ARM").unwrap_or_else(|_| "qemu-system-arm".into());
    if !has_mps2_an386(&qemu) {
        if env::var_os("QEMU_SYSTEM_ARM").is_some() {
            return Err(format!(
                "fw: QEMU_SYSTEM_ARM={qemu} does not run or lacks the mps2-an386 machine"
            ));
        }
        install_qemu()?;
        if !has_mps2_an386(&qemu) {
            return Err(
                "fw: qemu-system-arm was installed but lacks the mps2-an386 machine (QEMU ≥ 6.1 \
                 needed)"
                    .into(),
            );
        }
    }
    Ok(qemu)
}

fn has_mps2_an386(qemu: &str) -> bool {
    Command::new(qemu)
        .args(["-machine", "help"])
        .output()
        .is_ok_and(|o| {
            o.status.success() && String::from_utf8_lossy(&o.stdout).contains("mps2-an386")
        })
}

fn install_qemu() -> Result<(), String> {
    super::apt_install(
        "fw",
        "qemu-system-arm (with the mps2-an386 machine, QEMU ≥ 6.1)",
        &["qemu-system-arm"],
    )
    .map_err(|e| {
        format!(
            "{e}\nOn another system install it with its package manager (Fedora: `dnf install \
                 qemu-system-arm`, Arch: `pacman -S qemu-system-arm`, macOS: `brew install qemu`), \
                 or set QEMU_SYSTEM_ARM to its path, then re-run `cargo xtask fw`"
        )
    })
}

/// Runs the firmware in QEMU with instruction counting, echoing and returning what it prints.
pub(super) fn run_firmware(qemu: &str, elf: &Path) -> Result<String, String> {
    let mut c = Command::new(qemu);
    c.args([
        "-cpu",
        "cortex-m4",
        "-machine",
        "mps2-an386",
        "-nographic",
        "-monitor",
        "none",
        "-serial",
        "none",
        "-icount",
        "shift=0",
        "-semihosting-config",
        "enable=on,target=native",
        "-kernel",
    ])
    .arg(elf)
    .stdin(Stdio::null())
    .stdout(Stdio::piped());
    eprintln!("$ {}", format!("{c:?}").replace('"', ""));
    let mut child = c
        .spawn()
        .map_err(|e| format!("fw: could not start {qemu}: {e}"))?;
    let stdout = child.stdout.take().ok_or("fw: no stdout from QEMU")?;
    let reader = thread::spawn(move || {
        let mut all = String::new();
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            // The RTIC application's telemetry records are counted, not echoed.
            if !line.starts_with(rtic::TELEMETRY_PREFIX) {
                println!("{line}");
            }
            all.push_str(&line);
            all.push('\n');
        }
        all
    });
    let start = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if start.elapsed() > QEMU_TIMEOUT => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!(
                    "fw: the firmware did not finish within {} s (QEMU killed)",
                    QEMU_TIMEOUT.as_secs()
                ));
            }
            Ok(None) => thread::sleep(Duration::from_millis(20)),
            Err(e) => return Err(format!("fw: waiting for QEMU: {e}")),
        }
    };
    let output = reader
        .join()
        .map_err(|_| "fw: the QEMU output reader failed")?;
    if !status.success() {
        return Err(format!(
            "fw: the firmware failed in QEMU ({status}): see its FAIL lines above"
        ));
    }
    Ok(output)
}

/// Checks the firmware's printed facts (see the module docs).
fn check_output(out: &str) -> Result<(), String> {
    let mut facts: BTreeMap<(String, String), String> = BTreeMap::new();
    for line in out.lines() {
        let mut w = line.split_whitespace();
        if let (Some(key), Some(name), Some(value), None) = (w.next(), w.next(), w.next(), w.next())
        {
            facts.insert((key.into(), name.into()), value.into());
        }
    }
    let get = |key: &str, name: &str| facts.get(&(key.to_string(), name.to_string()));
    let mut problems = Vec::new();
    if !out.lines().any(|l| l.trim() == "result pass") {
        problems.push("the firmware did not print `result pass`".to_string());
    }
    let controllers: Vec<&String> = facts
        .keys()
        .filter(|(k, n)| k == "insns_per_step" && !UNBUDGETED.contains(&n.as_str()))
        .map(|(_, n)| n)
        .collect();
    for r in REQUIRED {
        if !controllers.iter().any(|c| c.as_str() == r) {
            problems.push(format!("no `insns_per_step {r}` line"));
        }
    }
    for c in &controllers {
        if get("insns_per_step", c)
            .and_then(|v| v.parse::<u64>().ok())
            .is_none()
        {
            problems.push(format!("{c}: unreadable instruction count"));
        }
        let budget = get("insns_budget", c).map_or("?", String::as_str);
        match get("within_budget", c).map(String::as_str) {
            Some("ok") => {}
            Some(v) => problems.push(format!(
                "{c}: instruction count over its budget of {budget} (within_budget {v})"
            )),
            None => problems.push(format!(
                "{c}: no `within_budget` verdict (every controller needs a budget in \
                 crates/firmware/src/main.rs)"
            )),
        }
        match get("max_abs_diff_vs_host", c).map(String::as_str) {
            Some("0") => {}
            Some(d) => problems.push(format!("{c}: max_abs_diff_vs_host is {d}, not 0")),
            None => problems.push(format!("{c}: no max_abs_diff_vs_host line")),
        }
        if get("state_fingerprint_vs_host", c).map(String::as_str) != Some("ok") {
            problems.push(format!("{c}: the final state does not match the host's"));
        }
    }
    let actuator = "actuator_f32";
    if get("insns_per_step", actuator)
        .and_then(|v| v.parse::<u64>().ok())
        .is_none()
    {
        problems.push(format!("no readable `insns_per_step {actuator}` line"));
    }
    for key in ["outputs_vs_host", "state_fingerprint_vs_host"] {
        if get(key, actuator).map(String::as_str) != Some("ok") {
            problems.push(format!("{actuator}: no `{key} {actuator} ok` line"));
        }
    }
    match get("size_of", "DsacState<f32>").and_then(|v| v.parse::<u64>().ok()) {
        Some(n) if n <= DSAC_STATE_BUDGET => {}
        Some(n) => problems.push(format!("DsacState<f32> is {n} bytes > {DSAC_STATE_BUDGET}")),
        None => problems.push("no `size_of DsacState<f32>` line".into()),
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!("fw: {}", problems.join("; ")))
    }
}

/// The little of an ELF32 (little-endian) file this needs: sections, function symbols, code.
struct Elf {
    bytes: Vec<u8>,
    sections: Vec<Section>,
    symbols: Vec<Symbol>,
}

struct Section {
    name: String,
    addr: u64,
    offset: u64,
    size: u64,
    /// SHT_NOBITS (.bss): no bytes in the file.
    nobits: bool,
}

#[derive(Clone)]
struct Symbol {
    name: String,
    /// Address, with the Thumb bit cleared.
    addr: u64,
    size: u64,
    is_function: bool,
}

impl Symbol {
    /// The last path component of a legacy-mangled Rust name (`_ZN…<len><ident>17h<hash>E`),
    /// else the name itself.
    fn short_name(&self) -> &str {
        let Some(mut rest) = self.name.strip_prefix("_ZN") else {
            return &self.name;
        };
        let mut last = self.name.as_str();
        while let Some(len_digits) = rest.find(|c: char| !c.is_ascii_digit()) {
            let Some(Ok(len)) = rest.get(..len_digits).map(str::parse::<usize>) else {
                break;
            };
            let Some(ident) = rest.get(len_digits..len_digits + len) else {
                break;
            };
            let is_hash = ident.len() == 17 && ident.starts_with('h');
            if !is_hash {
                last = ident;
            }
            rest = rest.get(len_digits + len..).unwrap_or("");
        }
        last
    }
}

impl Elf {
    fn read(path: &Path) -> Result<Self, String> {
        let bytes =
            fs::read(path).map_err(|e| format!("fw: cannot read {}: {e}", path.display()))?;
        Self::parse(bytes)
            .ok_or_else(|| format!("fw: {} is not a readable ELF32 file", path.display()))
    }

    fn parse(b: Vec<u8>) -> Option<Self> {
        let u16_at = |o: usize| Some(u16::from_le_bytes(b.get(o..o + 2)?.try_into().ok()?));
        let u32_at = |o: usize| Some(u32::from_le_bytes(b.get(o..o + 4)?.try_into().ok()?));
        // Magic, 32-bit, little-endian.
        if b.get(0..6)? != b"\x7fELF\x01\x01" {
            return None;
        }
        let shoff = u32_at(0x20)? as usize;
        let shentsize = usize::from(u16_at(0x2e)?);
        let shnum = usize::from(u16_at(0x30)?);
        let shstrndx = usize::from(u16_at(0x32)?);
        // (name, type, addr, offset, size, link) of section header i.
        let sh = |i: usize| -> Option<[usize; 6]> {
            let o = shoff + i * shentsize;
            let f = |k: usize| u32_at(o + k).map(|v| v as usize);
            Some([f(0)?, f(4)?, f(12)?, f(16)?, f(20)?, f(24)?])
        };
        let cstr = |o: usize| -> Option<String> {
            let tail = b.get(o..)?;
            let end = tail.iter().position(|&c| c == 0)?;
            Some(String::from_utf8_lossy(tail.get(..end)?).into_owned())
        };
        let [_, _, _, shstr_off, _, _] = sh(shstrndx)?;
        let mut sections = Vec::new();
        let mut symbols = Vec::new();
        for i in 0..shnum {
            let [name, kind, addr, offset, size, link] = sh(i)?;
            sections.push(Section {
                name: cstr(shstr_off + name)?,
                addr: addr as u64,
                offset: offset as u64,
                size: size as u64,
                nobits: kind == 8,
            });
            if kind == 2 {
                // SHT_SYMTAB: 16-byte entries, names in the linked string table.
                let [_, _, _, str_off, _, _] = sh(link)?;
                for e in (offset..offset + size).step_by(16) {
                    let name = cstr(str_off + u32_at(e)? as usize)?;
                    let value = u64::from(u32_at(e + 4)?);
                    let size = u64::from(u32_at(e + 8)?);
                    let is_function = b.get(e + 12)? & 0xf == 2;
                    if !name.is_empty() {
                        let addr = if is_function { value & !1 } else { value };
                        symbols.push(Symbol {
                            name,
                            addr,
                            size,
                            is_function,
                        });
                    }
                }
            }
        }
        Some(Self {
            bytes: b,
            sections,
            symbols,
        })
    }

    /// The bytes of `sym`'s code, if they are in the file.
    fn code(&self, sym: &Symbol) -> Option<&[u8]> {
        let sec = self
            .sections
            .iter()
            .find(|s| !s.nobits && s.addr <= sym.addr && sym.addr + sym.size <= s.addr + s.size)?;
        let start = usize::try_from(sec.offset + (sym.addr - sec.addr)).ok()?;
        self.bytes
            .get(start..start + usize::try_from(sym.size).ok()?)
    }

    /// The function at `addr`.
    fn function_at(&self, addr: u64) -> Option<&Symbol> {
        self.symbols
            .iter()
            .find(|s| s.is_function && s.size > 0 && s.addr == addr)
    }

    /// `root` and every function it reaches through direct `BL` / `B.W` calls, `root` first.
    fn reachable(&self, root: &Symbol) -> Vec<Symbol> {
        let mut found = vec![root.clone()];
        let mut i = 0;
        while let Some(f) = found.get(i).cloned() {
            i += 1;
            let targets = self
                .code(&f)
                .map(|c| thumb_branch_targets(f.addr, c))
                .unwrap_or_default();
            for callee in targets.into_iter().filter_map(|t| self.function_at(t)) {
                if !found.iter().any(|s| s.addr == callee.addr) {
                    found.push(callee.clone());
                }
            }
        }
        found
    }
}

/// Targets of the `BL` and `B.W` (T4) instructions in Thumb-2 `code` that starts at `addr`,
/// decoding it linearly (a 32-bit instruction starts with 0b11101, 0b11110 or 0b11111). Constant
/// pools decode as junk, but a junk target is only used if it is exactly a function's start.
fn thumb_branch_targets(addr: u64, code: &[u8]) -> Vec<u64> {
    let half = |o: usize| {
        let h: [u8; 2] = code.get(o..o + 2)?.try_into().ok()?;
        Some(u32::from(u16::from_le_bytes(h)))
    };
    let mut targets = Vec::new();
    let mut o = 0;
    while let Some(h1) = half(o) {
        if h1 >> 11 < 0b11101 {
            o += 2;
            continue;
        }
        let Some(h2) = half(o + 2) else { break };
        // BL: 11110 S imm10 | 11 J1 1 J2 imm11; B.W (T4): 11110 S imm10 | 10 J1 1 J2 imm11.
        if h1 >> 11 == 0b11110 && (h2 & 0xd000 == 0xd000 || h2 & 0xd000 == 0x9000) {
            let s = (h1 >> 10) & 1;
            let (j1, j2) = ((h2 >> 13) & 1, (h2 >> 11) & 1);
            let (i1, i2) = (!(j1 ^ s) & 1, !(j2 ^ s) & 1);
            let imm =
                (s << 24) | (i1 << 23) | (i2 << 22) | ((h1 & 0x3ff) << 12) | ((h2 & 0x7ff) << 1);
            // Sign-extend the 25-bit offset; the PC reads 4 bytes ahead.
            let offset = i64::from(((imm << 7) as i32) >> 7);
            let pc = addr as i64 + o as i64 + 4;
            targets.push((pc + offset) as u64);
        }
        o += 4;
    }
    targets
}

#[cfg(test)]
mod tests {
    use super::check_output;

    /// What a passing firmware prints, except that DMSAC's budget verdict is `dmsac_verdict`.
    fn output(dmsac_verdict: &str) -> String {
        let mut out = String::from("insns_per_systick_tick 40.00\n");
        for c in ["dsac_f32", "dmsac_f32", "fuzzy_f32", "velocity_f32"] {
            out.push_str(&format!(
                "insns_per_step {c} 500\nmax_abs_diff_vs_host {c} 0\n\
                 state_fingerprint_vs_host {c} ok\ninsns_budget {c} 600\n"
            ));
            let v = if c == "dmsac_f32" {
                dmsac_verdict
            } else {
                "ok"
            };
            out.push_str(&format!("within_budget {c} {v}\n"));
        }
        out.push_str(
            "insns_per_step rk4_f32 400\ninsns_per_step actuator_f32 186\n\
             outputs_vs_host actuator_f32 ok\nstate_fingerprint_vs_host actuator_f32 ok\n\
             size_of DsacState<f32> 112\nresult pass\n",
        );
        out
    }

    #[test]
    fn the_budget_verdict_is_the_firmwares() {
        assert_eq!(check_output(&output("ok")), Ok(()));
        let over = check_output(&output("over")).unwrap_err();
        assert!(
            over.contains("dmsac_f32") && over.contains("budget of 600"),
            "{over}"
        );
        // A controller that reports no verdict has no budget: that fails too.
        let without = output("ok").replace("within_budget dmsac_f32 ok\n", "");
        let missing = check_output(&without).unwrap_err();
        assert!(
            missing.contains("dmsac_f32: no `within_budget`"),
            "{missing}"
        );
        // A new controller the firmware reports must bring its own verdict.
        let extra = format!("{}insns_per_step new_f32 100\n", output("ok"));
        assert!(check_output(&extra).unwrap_err().contains("new_f32"));
        // The velocity estimator is required; the actuator's outputs must match the host's.
        let no_velocity = output("ok").replace("insns_per_step velocity_f32 500\n", "");
        assert!(
            check_output(&no_velocity)
                .unwrap_err()
                .contains("no `insns_per_step velocity_f32` line")
        );
        let differ = output("ok").replace(
            "outputs_vs_host actuator_f32 ok",
            "outputs_vs_host actuator_f32 differ",
        );
        assert!(check_output(&differ).unwrap_err().contains("actuator_f32"));
    }
}
