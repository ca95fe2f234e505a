//! The RTIC application (`crates/firmware/rtic`) and the elementary-function measurements
//! (`sac-firmware-math`) in QEMU, and what `cargo xtask fw` requires of their output.
//!
//! The application is built and run once per controller (DSAC, DMSAC, fuzzy), then once
//! overloaded (the `overload` feature burns 1.2 periods in each of 400 control tasks). Each run
//! must end with `result pass` (every sample bit-identical to the host's, the final state's
//! fingerprint equal) and:
//! * normal builds: `rtic_deadline_misses 0`, `telemetry_dropped 0`, releases every 25,000
//!   instructions (`rtic_period_insns`), the control task under 100 % of the period;
//! * the overloaded build: misses and drops both reported (> 0): the checks can fail;
//! * all builds: the `telemetry …` records counted here, on the host side of QEMU's output, as
//!   many as the firmware says it queued and printed, each a well-formed line.
//!
//! The no-panic proof covers the control task: every function reachable through direct calls
//! from its interrupt handler (`TIMER0`) in the optimised ELF must be free of panic symbols,
//! and the overloaded build, which adds one bounds-checked index (`panic-canary`), must not be.

use std::collections::BTreeMap;
use std::path::Path;

use super::{Elf, PANIC_SYMBOLS, build, elf_path, run_firmware};

/// The board example, built (not run) by `cargo xtask fw`.
pub const BOARD_BIN: &str = "sac-board-f407";
/// What a telemetry record's line starts with.
pub const TELEMETRY_PREFIX: &str = "telemetry ";
const RTIC_PACKAGE: &str = "sac-firmware-rtic";
/// The interrupt handler RTIC exports for the control task.
const CONTROL_HANDLER: &str = "TIMER0";
/// Instructions per period: 1 ms at the board's stated 25 MHz.
const PERIOD_INSNS: u64 = 25_000;

/// One build of the application.
#[derive(Clone, Copy, Debug)]
struct Variant {
    features: &'static str,
    controller: &'static str,
    overloaded: bool,
}

const VARIANTS: [Variant; 4] = [
    Variant {
        features: "",
        controller: "dsac_f32",
        overloaded: false,
    },
    Variant {
        features: "dmsac",
        controller: "dmsac_f32",
        overloaded: false,
    },
    Variant {
        features: "fuzzy",
        controller: "fuzzy_f32",
        overloaded: false,
    },
    Variant {
        features: "overload,panic-canary",
        controller: "dsac_f32",
        overloaded: true,
    },
];

/// Builds, proves and runs every variant.
pub fn run(qemu: &str, dir: &Path, target_dir: &Path) -> Result<(), String> {
    for v in VARIANTS {
        let mut args = vec!["-p", RTIC_PACKAGE];
        if !v.features.is_empty() {
            args.extend(["--features", v.features]);
        }
        build(dir, target_dir, "build", &args)?;
        let path = elf_path(target_dir, RTIC_PACKAGE);
        let label = format!("{RTIC_PACKAGE}[{}]", v.features);
        let (reached, panics) = control_task_panics(&Elf::read(&path)?)?;
        match (v.overloaded, panics.is_empty()) {
            (false, true) => println!(
                "no_panic_symbols {label} control task ok ({reached} functions reached from \
                 {CONTROL_HANDLER})"
            ),
            (false, false) => {
                return Err(format!(
                    "fw: {label}: the control task has a panic path: it reaches {}",
                    panics.join(", ")
                ));
            }
            (true, false) => println!(
                "no_panic_symbols {label}: the canary's panic path is found ({})",
                panics.join(", ")
            ),
            (true, true) => {
                return Err(format!(
                    "fw: the control task's no-panic walk is blind: {label} reaches no panic symbol"
                ));
            }
        }
        let output = run_firmware(qemu, &path)?;
        check_rtic_output(&output, v).map_err(|e| format!("fw: {label}: {e}"))?;
        println!("rtic {label} ok");
    }
    Ok(())
}

/// How many functions the control task's interrupt handler reaches, and the panic symbols among
/// them.
fn control_task_panics(elf: &Elf) -> Result<(usize, Vec<String>), String> {
    let handler = elf
        .symbols
        .iter()
        .find(|s| s.is_function && s.name == CONTROL_HANDLER)
        .ok_or_else(|| format!("fw: {RTIC_PACKAGE} has no `{CONTROL_HANDLER}` handler"))?;
    let reached = elf.reachable(handler);
    let count = reached.len();
    let mut found: Vec<String> = reached
        .into_iter()
        .filter(|s| PANIC_SYMBOLS.iter().any(|p| s.name.contains(p)))
        .map(|s| s.name)
        .collect();
    found.sort();
    found.dedup();
    Ok((count, found))
}

/// `key value` and `key name value` lines of `out`, by `key` and by `key name`.
fn facts(out: &str) -> BTreeMap<String, String> {
    let mut f = BTreeMap::new();
    for line in out.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            [k, v] => {
                f.insert((*k).to_string(), (*v).to_string());
            }
            [k, n, v] => {
                f.insert(format!("{k} {n}"), (*v).to_string());
            }
            _ => {}
        }
    }
    f
}

/// Checks one run of the application (see the module docs).
fn check_rtic_output(out: &str, v: Variant) -> Result<(), String> {
    let f = facts(out);
    let num = |key: &str| -> Result<f64, String> {
        f.get(key)
            .and_then(|s| s.parse::<f64>().ok())
            .ok_or_else(|| format!("no readable `{key}` line"))
    };
    let mut problems = Vec::new();
    if !out.lines().any(|l| l.trim() == "result pass") {
        problems.push("the application did not print `result pass`".to_string());
    }
    if f.get("rtic_controller").map(String::as_str) != Some(v.controller) {
        problems.push(format!("it does not say it ran {}", v.controller));
    }
    match f
        .get(&format!("max_abs_diff_vs_host {}", v.controller))
        .map(String::as_str)
    {
        Some("0") => {}
        other => problems.push(format!("max_abs_diff_vs_host is {other:?}, not 0")),
    }
    if f.get(&format!("state_fingerprint_vs_host {}", v.controller))
        .map(String::as_str)
        != Some("ok")
    {
        problems.push("the final state does not match the host's".into());
    }
    let records: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with(TELEMETRY_PREFIX))
        .collect();
    let malformed = records
        .iter()
        .filter(|l| {
            let w: Vec<&str> = l.split_whitespace().skip(1).collect();
            w.len() != 6 || w.iter().any(|x| x.parse::<f64>().is_err())
        })
        .count();
    if malformed > 0 {
        problems.push(format!("{malformed} malformed telemetry lines"));
    }
    let verdict = |key: &str, ok: &dyn Fn(f64) -> bool, what: &str| match num(key) {
        Ok(x) if ok(x) => None,
        Ok(x) => Some(format!("{key} is {x}: {what}")),
        Err(e) => Some(e),
    };
    let mut require = |key: &str, ok: &dyn Fn(f64) -> bool, what: &str| {
        problems.extend(verdict(key, ok, what));
    };
    if v.overloaded {
        require(
            "rtic_deadline_misses",
            &|x| x > 0.0,
            "the overloaded build must miss deadlines",
        );
        require(
            "telemetry_dropped",
            &|x| x > 0.0,
            "the overloaded build must drop telemetry",
        );
    } else {
        require("rtic_deadline_misses", &|x| x == 0.0, "must be 0");
        require("telemetry_dropped", &|x| x == 0.0, "must be 0");
        require(
            "rtic_period_insns",
            &|x| x == PERIOD_INSNS as f64,
            "releases must come every 25,000 instructions (1 ms at 25 MHz)",
        );
        require("rtic_control_load_pct", &|x| x < 100.0, "must be < 100");
    }
    require("rtic_control_insns_max", &|x| x > 0.0, "must be > 0");
    let received = records.len() as f64;
    println!("telemetry_received {}", records.len());
    require(
        "telemetry_queued",
        &|x| x == received,
        "not the records received",
    );
    require(
        "telemetry_printed",
        &|x| x == received,
        "not the records received",
    );
    require("telemetry_queued", &|x| x > 0.0, "no telemetry at all");
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems.join("; "))
    }
}

/// The rows `sac-firmware-math` must print: function/implementation.
const MATH_ROWS: [&str; 12] = [
    "sin/sincos_f32",
    "sin/libm",
    "sin/micromath",
    "cos/sincos_f32",
    "cos/libm",
    "cos/micromath",
    "atan2/libm",
    "atan2/micromath",
    "sqrt/libm",
    "sqrt/micromath",
    "exp/libm",
    "exp/micromath",
];
/// The accuracy the controllers' own sin and cos must keep (docs/firmware.md, "Elementary
/// functions on the chip"): about 1 ulp of an angle's sine near 1.
const SINCOS_MAX_ERR: f64 = 2e-7;

/// Checks the measurements' output: every row, readable, and our sin/cos accurate.
pub fn check_math(out: &str) -> Result<(), String> {
    let f = facts(out);
    let mut problems = Vec::new();
    for row in MATH_ROWS {
        let insns = f
            .get(&format!("math_insns {row}"))
            .and_then(|v| v.parse::<u64>().ok());
        let err = f
            .get(&format!("math_max_err {row}"))
            .and_then(|v| v.parse::<f64>().ok());
        match (insns, err) {
            (Some(_), Some(e)) if row.ends_with("sincos_f32") && !(e <= SINCOS_MAX_ERR) => {
                problems.push(format!("{row}: worst error {e:e} > {SINCOS_MAX_ERR:e}"));
            }
            (Some(_), Some(_)) => {}
            _ => problems.push(format!("{row}: no readable count and error")),
        }
    }
    if !out.lines().any(|l| l.trim() == "result pass") {
        problems.push("sac-firmware-math did not print `result pass`".into());
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!("fw: {}", problems.join("; ")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What a run prints, with `misses` deadline misses and `dropped` drops, and three records.
    fn output(misses: u32, dropped: u32, printed: u32) -> String {
        format!(
            "telemetry 0.000 0e0 0e0 0e0 0e0 0\ntelemetry 0.010 1e-4 2e-4 5e1 3e1 0\n\
             telemetry 0.020 1e-4 2e-4 5e1 3e1 4\nrtic_controller dsac_f32\n\
             rtic_period_insns 25000\nrtic_deadline_misses {misses}\n\
             rtic_control_insns_max 1240\nrtic_control_load_pct 4.96\ntelemetry_queued 3\n\
             telemetry_dropped {dropped}\ntelemetry_printed {printed}\n\
             max_abs_diff_vs_host dsac_f32 0\nstate_fingerprint_vs_host dsac_f32 ok\nresult pass\n"
        )
    }

    const NORMAL: Variant = VARIANTS[0];
    const OVERLOADED: Variant = VARIANTS[3];

    #[test]
    fn a_normal_run_must_meet_every_deadline() {
        assert_eq!(check_rtic_output(&output(0, 0, 3), NORMAL), Ok(()));
        let missed = check_rtic_output(&output(2, 0, 3), NORMAL).unwrap_err();
        assert!(missed.contains("rtic_deadline_misses is 2"), "{missed}");
        let dropped = check_rtic_output(&output(0, 1, 3), NORMAL).unwrap_err();
        assert!(dropped.contains("telemetry_dropped is 1"), "{dropped}");
    }

    #[test]
    fn the_overloaded_run_must_report_misses_and_drops() {
        assert_eq!(check_rtic_output(&output(400, 26, 3), OVERLOADED), Ok(()));
        let blind = check_rtic_output(&output(0, 26, 3), OVERLOADED).unwrap_err();
        assert!(blind.contains("must miss deadlines"), "{blind}");
    }

    #[test]
    fn telemetry_is_counted_on_the_host_side() {
        // The firmware says it printed 4 records, the host received 3.
        let lost = check_rtic_output(&output(0, 0, 4), NORMAL).unwrap_err();
        assert!(lost.contains("telemetry_printed is 4"), "{lost}");
        let garbled = output(0, 0, 3).replace("telemetry 0.010 1e-4", "telemetry 0.010 x");
        assert!(
            check_rtic_output(&garbled, NORMAL)
                .unwrap_err()
                .contains("malformed")
        );
    }

    #[test]
    fn a_bit_difference_fails() {
        let differs = output(0, 0, 3).replace(
            "max_abs_diff_vs_host dsac_f32 0",
            "max_abs_diff_vs_host dsac_f32 1e-7",
        );
        assert!(check_rtic_output(&differs, NORMAL).is_err());
    }

    #[test]
    fn the_maths_table_must_be_complete_and_ours_accurate() {
        let mut out = String::new();
        for row in MATH_ROWS {
            out.push_str(&format!("math_insns {row} 50\nmath_max_err {row} 6e-8\n"));
        }
        out.push_str("result pass\n");
        assert_eq!(check_math(&out), Ok(()));
        let coarse = out.replace(
            "math_max_err sin/sincos_f32 6e-8",
            "math_max_err sin/sincos_f32 1e-3",
        );
        assert!(check_math(&coarse).unwrap_err().contains("sin/sincos_f32"));
        let missing = out.replace("math_insns exp/libm 50\n", "");
        assert!(check_math(&missing).unwrap_err().contains("exp/libm"));
    }
}
