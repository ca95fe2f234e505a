//! The `sac-sim` command line (`cargo xtask sim` runs it, optimised).

use std::ffi::OsString;
use std::path::PathBuf;

use clap::Parser;

use crate::output::{write_csv, write_dir_atomically, write_fuzzy_curves, write_metrics};
use crate::plot::{write_figures, write_membership_figure};
use crate::report::{report, table};
use crate::run::{ControllerName, run_all};
use crate::scenario::LoadedScenario;

/// Simulate the controllers of a scenario file; write CSV logs, metrics, figures and a report.
#[derive(Debug, Parser)]
#[command(name = "sac-sim", version)]
struct Args {
    /// Scenario file (TOML). Default: the paper's, crates/sim/scenarios/paper.toml.
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Run only this controller (dsac, dmsac, fuzzy); repeat for several. Default: every controller
    /// section in the scenario.
    #[arg(long = "controller", value_name = "NAME")]
    controllers: Vec<String>,
    /// Output directory. Default: target/sim/<scenario file stem>/.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// Where results go by default: `<target dir>/sim/<stem>`.
pub fn default_out_dir(stem: &str) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            // crates/sim → the workspace root.
            let manifest = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
            manifest
                .ancestors()
                .nth(2)
                .unwrap_or(manifest)
                .join("target")
        });
    target.join("sim").join(stem)
}

/// Runs the command line `args` (the first is the program name); returns the exit code:
/// 0 success, 2 for any error (printed to stderr as one paragraph naming the problem).
pub fn main_with<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let args = match Args::try_parse_from(args) {
        Ok(a) => a,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    match run(args) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

fn run(args: Args) -> Result<(), String> {
    let scenario = match &args.scenario {
        Some(path) => LoadedScenario::read(path),
        None => Ok(LoadedScenario::paper()),
    }
    .map_err(|e| e.to_string())?;
    let prepared = scenario.prepare().map_err(|e| e.to_string())?;
    let configured: Vec<ControllerName> = ControllerName::ALL
        .into_iter()
        .filter(|c| match c {
            ControllerName::Dsac => prepared.dsac.is_some(),
            ControllerName::Dmsac => prepared.dmsac.is_some(),
            ControllerName::Fuzzy => prepared.fuzzy.is_some(),
        })
        .collect();
    let names = if args.controllers.is_empty() {
        configured.clone()
    } else {
        let mut names = Vec::new();
        for n in &args.controllers {
            let known: Vec<&str> = ControllerName::ALL.iter().map(|c| c.as_str()).collect();
            let c = ControllerName::parse(n)
                .ok_or_else(|| format!("unknown controller `{n}` (known: {})", known.join(", ")))?;
            if !configured.contains(&c) {
                return Err(format!(
                    "controller `{n}` has no [{n}] section in scenario {}",
                    scenario.file
                ));
            }
            if !names.contains(&c) {
                names.push(c);
            }
        }
        names
    };
    if names.is_empty() {
        return Err(format!(
            "scenario {} has no controller section ([dsac] or [dmsac])",
            scenario.file
        ));
    }
    let runs = run_all(&prepared, &names);
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(&scenario.stem));
    write_dir_atomically(&out, |dir| {
        let io = |e: std::io::Error| format!("cannot write into {}: {e}", out.display());
        for r in &runs {
            write_csv(&dir.join(format!("{}.csv", r.controller.as_str())), r)
                .map_err(|e| e.to_string())?;
        }
        write_metrics(&dir.join("metrics.json"), &runs).map_err(io)?;
        write_figures(dir, &runs, &prepared.path)?;
        if let Some(fuzzy) = prepared
            .fuzzy
            .as_ref()
            .filter(|_| names.contains(&ControllerName::Fuzzy))
        {
            write_fuzzy_curves(&dir.join("fuzzy-curves.csv"), fuzzy).map_err(io)?;
            write_membership_figure(dir, fuzzy)?;
        }
        std::fs::write(dir.join("report.md"), report(&scenario, &runs)).map_err(io)?;
        Ok(())
    })?;
    println!("{}", table(&runs, scenario.is_paper()));
    println!("wrote {}", out.display());
    Ok(())
}
