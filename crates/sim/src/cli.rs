//! The `sac-sim` command line (`cargo xtask sim` and `cargo xtask campaign` run it, optimised).
//!
//! * `sac-sim [--scenario FILE] [--controller NAME]... [--out DIR] [--replay-seed SEED]`: one
//!   run of each controller, every output file (see the README);
//! * `sac-sim campaign --scenario FILE --runs N --seed S [--jobs J] [--shard K/N] [--out DIR]`:
//!   a Monte Carlo campaign ([`crate::campaign`]);
//! * `sac-sim campaign-merge DIR... [--out DIR]`: combines shard outputs into `campaign.json`.
//!
//! Exit codes: 0 success; 2 an error — one paragraph on stderr naming the problem, and nothing
//! written or changed; [`EXIT_DIVERGED`] (3) a run that diverged — every output is written and
//! says where it stopped. Output directories follow the rules of [`crate::output::dir`]: a new or
//! empty directory, or one this tool wrote before; nothing else is ever replaced.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};

use crate::arm::SimArm;
use crate::campaign::shard::{ShardSet, ShardWriter, shard_file_name};
use crate::campaign::summary::table as campaign_table;
use crate::campaign::{CampaignOptions, CampaignSpec, Shard, draw_plan, meta, run_campaign};
use crate::limits::FIGURE_ROWS;
use crate::output::dir::{OutputDir, default_root};
use crate::output::{CampaignFiles, CsvLog, write_fuzzy_curves, write_metrics};
use crate::plan::FaultPlan;
use crate::plot::{write_figures, write_membership_figure};
use crate::report::{report, table};
use crate::run::{ControllerName, Run, RunOptions, configured, simulate_named};
use crate::scenario::{AnyPrepared, LoadedScenario, Prepared, Visit};

/// The exit code of a command whose run diverged (its outputs are written).
pub const EXIT_DIVERGED: i32 = 3;

/// Simulate the controllers of a scenario file; write CSV logs, metrics, figures and a report.
#[derive(Debug, Parser)]
#[command(name = "sac-sim", version, args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(flatten)]
    run: RunArgs,
    #[command(subcommand)]
    command: Option<Command>,
}

/// The plain run (no subcommand).
#[derive(Debug, Args)]
struct RunArgs {
    /// Scenario file (TOML). Default: the paper's, crates/sim/scenarios/paper.toml.
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Run only this controller (dsac, dmsac, fuzzy); repeat for several. Default: every controller
    /// section in the scenario.
    #[arg(long = "controller", value_name = "NAME")]
    controllers: Vec<String>,
    /// Output directory: new, empty, or written by sac-sim before. Default:
    /// target/sim/<scenario file stem>/ of the workspace around the current directory (with
    /// --replay-seed: target/sim/<stem>-seed-<SEED>/).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Replay one run of a campaign: the scenario's [campaign] draw with this run seed (the
    /// `seed` of a run in runs.csv, or `worst.seed` in campaign.json), with every output.
    #[arg(long, value_name = "SEED")]
    replay_seed: Option<u64>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Monte Carlo campaign over the scenario's [campaign] distributions: campaign.json, runs.csv
    /// and campaign-errors.png/.svg (or, with --shard, one shard file).
    Campaign(CampaignArgs),
    /// Merge the shard files in DIR... into the campaign.json of the whole campaign.
    CampaignMerge(MergeArgs),
}

#[derive(Debug, Args)]
struct CampaignArgs {
    /// Scenario file (TOML) with a [campaign] section.
    #[arg(long, value_name = "FILE")]
    scenario: PathBuf,
    /// Runs of the whole campaign (over all shards).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    runs: u64,
    /// Campaign seed: run i has the seed splitmix64(splitmix64(S) ^ i).
    #[arg(long, value_name = "S")]
    seed: u64,
    /// Worker threads. Default: the number of cores.
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u64).range(1..=1024))]
    jobs: Option<u64>,
    /// Run only the indices i with i mod N = K (0 ≤ K < N) and write shard-K-of-N.jsonl.
    #[arg(long, value_name = "K/N", value_parser = Shard::parse)]
    shard: Option<Shard>,
    /// Run only this controller; repeat for several. Default: every controller section.
    #[arg(long = "controller", value_name = "NAME")]
    controllers: Vec<String>,
    /// Output directory. Default: target/sim/<stem>-campaign/ (a shard:
    /// target/sim/<stem>-campaign-shard-K-of-N/).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct MergeArgs {
    /// Directories holding shard-K-of-N.jsonl files (all shards of one campaign).
    #[arg(value_name = "DIR", required = true)]
    dirs: Vec<PathBuf>,
    /// Output directory. Default: target/sim/<stem>-campaign/.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// Runs the command line `args` (the first is the program name); returns the exit code:
/// 0 success, 2 for any error (printed to stderr as one paragraph naming the problem),
/// [`EXIT_DIVERGED`] when a run diverged.
pub fn main_with<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(a) => a,
        Err(e) if !e.use_stderr() => {
            // --help, --version
            let _ = e.print();
            return 0;
        }
        Err(e) => {
            // One paragraph: clap's first (the error), without the usage that follows.
            let text = e.render().to_string();
            let first = text.split("\n\n").next().unwrap_or(&text).trim_end();
            eprintln!("{} (see sac-sim --help)", first.replace('\n', " "));
            return 2;
        }
    };
    let result = match cli.command {
        None => run(cli.run),
        Some(Command::Campaign(a)) => campaign(a),
        Some(Command::CampaignMerge(a)) => campaign_merge(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

/// The controllers to run: `requested` (checked against the scenario), or every configured one.
fn select<A: SimArm<N, P>, const N: usize, const P: usize>(
    scenario: &LoadedScenario,
    prepared: &Prepared<A, N, P>,
    requested: &[String],
) -> Result<Vec<ControllerName>, String> {
    let configured = configured(prepared, &ControllerName::ALL);
    let names = if requested.is_empty() {
        configured.clone()
    } else {
        let mut names = Vec::new();
        for n in requested {
            let known: Vec<&str> = ControllerName::ALL.iter().map(|c| c.as_str()).collect();
            let c = ControllerName::parse(n).ok_or_else(|| {
                format!(
                    "--controller {n}: unknown controller (known: {})",
                    known.join(", ")
                )
            })?;
            if !configured.contains(&c) {
                return Err(format!(
                    "--controller {n}: scenario {} has no [{n}] section",
                    scenario.file()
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
            "scenario {} has no controller section ([dsac], [dmsac] or [fuzzy])",
            scenario.file()
        ));
    }
    Ok(names)
}

/// Reads a scenario (the built-in paper one when `path` is `None`).
fn read(path: Option<&Path>) -> Result<LoadedScenario, String> {
    match path {
        Some(path) => LoadedScenario::read(path),
        None => Ok(LoadedScenario::paper()),
    }
    .map_err(|e| e.to_string())
}

/// Reads and validates a scenario of the paper's arm (the built-in paper one when `path` is
/// `None`).
fn load(path: Option<&Path>) -> Result<(LoadedScenario, Prepared), String> {
    let scenario = read(path)?;
    let prepared = scenario.prepare().map_err(|e| e.to_string())?;
    Ok((scenario, prepared))
}

/// The scenario's `[campaign]`, or an error saying that `what` needs one.
fn campaign_spec<'a>(
    scenario: &LoadedScenario,
    prepared: &'a Prepared,
    what: &str,
) -> Result<&'a CampaignSpec, String> {
    prepared.campaign.as_ref().ok_or_else(|| {
        format!(
            "scenario {}: {what} needs a [campaign] section (the distributions to draw runs from; see crates/sim/scenarios/faults.toml)",
            scenario.file()
        )
    })
}

/// The files a command reads, which its output must not contain.
fn inputs(path: Option<&Path>) -> Vec<&Path> {
    path.into_iter().collect()
}

fn run(args: RunArgs) -> Result<i32, String> {
    let scenario = read(args.scenario.as_deref())?;
    let prepared = match scenario.prepare_any().map_err(|e| e.to_string())? {
        AnyPrepared::Paper(p) => p,
        chain @ AnyPrepared::Chain(_) => {
            if args.replay_seed.is_some() {
                return Err(format!(
                    "--replay-seed: scenario {} has no [campaign] (campaigns apply to the paper's two-link arm)",
                    scenario.file()
                ));
            }
            return chain.visit(RunChain {
                args: &args,
                scenario: &scenario,
            });
        }
    };
    let (plan, stem) = match args.replay_seed {
        None => (prepared.faults.clone(), scenario.stem.clone()),
        Some(seed) => {
            let spec = campaign_spec(&scenario, &prepared, "--replay-seed")?;
            (
                Some(draw_plan(&prepared, spec, seed)?),
                format!("{}-seed-{seed}", scenario.stem),
            )
        }
    };
    run_prepared(&args, &scenario, prepared.as_ref(), plan.as_ref(), &stem)
}

/// `run` for a URDF robot, with its `[faults]`.
struct RunChain<'a> {
    args: &'a RunArgs,
    scenario: &'a LoadedScenario,
}

impl Visit for RunChain<'_> {
    type Output = Result<i32, String>;
    fn visit<A: SimArm<N, P>, const N: usize, const P: usize>(
        self,
        prepared: &Prepared<A, N, P>,
    ) -> Self::Output {
        run_prepared(
            self.args,
            self.scenario,
            prepared,
            prepared.faults.as_ref(),
            &self.scenario.stem,
        )
    }
}

/// Runs the selected controllers of a prepared scenario under the fault plan `plan` and writes
/// every output into `target/sim/<stem>` (or `--out`).
fn run_prepared<A: SimArm<N, P>, const N: usize, const P: usize>(
    args: &RunArgs,
    scenario: &LoadedScenario,
    prepared: &Prepared<A, N, P>,
    plan: Option<&FaultPlan<A, N>>,
    stem: &str,
) -> Result<i32, String> {
    let names = select(scenario, prepared, &args.controllers)?;
    scenario
        .check_output_size(prepared, names.len())
        .map_err(|e| e.to_string())?;
    let faulted = plan.is_some();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_root().join(stem));
    let out = OutputDir::claim(&out, &inputs(args.scenario.as_deref()))?;
    let staging = out.stage()?;
    let dir = staging.path();
    let io = |e: std::io::Error| format!("cannot write into {}: {e}", out.path().display());
    let options = RunOptions {
        faults: plan,
        figure_rows: FIGURE_ROWS,
    };
    let mut runs: Vec<Run> = Vec::new();
    for &name in &names {
        let mut log = CsvLog::create(
            &dir.join(format!("{}.csv", name.as_str())),
            &prepared.layout,
        )?;
        let run = simulate_named(prepared, name, options, Some(&mut log))
            .ok_or_else(|| format!("scenario {} has no [{name}] section", scenario.file()))??;
        log.finish()?;
        runs.push(run);
    }
    write_metrics(&dir.join("metrics.json"), &runs, faulted).map_err(io)?;
    write_figures(dir, &runs, &prepared.path)?;
    if let Some(fuzzy) = prepared
        .fuzzy
        .as_ref()
        .filter(|_| names.contains(&ControllerName::Fuzzy))
    {
        write_fuzzy_curves(&dir.join("fuzzy-curves.csv"), fuzzy.law()).map_err(io)?;
        write_membership_figure(dir, fuzzy.law())?;
    }
    std::fs::write(
        dir.join("report.md"),
        report(scenario, &runs, prepared.steps),
    )
    .map_err(io)?;
    staging.commit()?;
    println!("{}", table(&runs, scenario.is_paper()));
    if faulted {
        for r in &runs {
            println!(
                "{}: {} fault steps, {} saturated steps",
                r.controller.label(),
                r.fault_steps,
                r.saturated_steps
            );
        }
    }
    println!("wrote {}", out.path().display());
    let diverged: Vec<&Run> = runs.iter().filter(|r| r.diverged()).collect();
    for r in &diverged {
        eprintln!(
            "warning: {} diverged at t = {} s and stopped; its outputs cover the steps before",
            r.controller.label(),
            r.metrics.diverged_at_s.unwrap_or_default()
        );
    }
    Ok(if diverged.is_empty() {
        0
    } else {
        EXIT_DIVERGED
    })
}

fn campaign(args: CampaignArgs) -> Result<i32, String> {
    let (scenario, prepared) = load(Some(&args.scenario))?;
    let names = select(&scenario, &prepared, &args.controllers)?;
    let spec = campaign_spec(&scenario, &prepared, "a campaign")?;
    let jobs = match args.jobs {
        Some(j) => j as usize,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let shard = args.shard.unwrap_or(Shard::ALL);
    let options = CampaignOptions {
        runs: args.runs,
        seed: args.seed,
        shard,
        jobs,
        progress: true,
    };
    let meta = meta(&scenario, spec, &names, &options);
    let sharded = args.shard.is_some();
    let out = args.out.clone().unwrap_or_else(|| {
        default_root().join(if sharded {
            format!(
                "{}-campaign-shard-{}-of-{}",
                scenario.stem, shard.index, shard.count
            )
        } else {
            format!("{}-campaign", scenario.stem)
        })
    });
    // Refuse an output that must not be replaced before hours of simulation, not after.
    let out = OutputDir::claim(&out, &[args.scenario.as_path()])?;
    let staging = out.stage()?;
    let started = std::time::Instant::now();
    if sharded {
        let path = staging.path().join(shard_file_name(shard));
        let file = std::fs::File::create(&path)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        let mut writer = ShardWriter::new(
            std::io::BufWriter::with_capacity(1 << 16, file),
            &meta,
            shard,
        )?;
        run_campaign(&prepared, spec, &names, &options, &mut |r| writer.push(r))?;
        writer.finish()?;
        staging.commit()?;
        println!(
            "shard {}/{}: {} runs in {:.1} s on {jobs} threads",
            shard.index,
            shard.count,
            shard.indices(args.runs).count(),
            started.elapsed().as_secs_f64()
        );
        println!(
            "wrote {}",
            out.path().join(shard_file_name(shard)).display()
        );
    } else {
        let mut files = CampaignFiles::create(staging.path(), &meta)?;
        run_campaign(&prepared, spec, &names, &options, &mut |r| files.push(r))?;
        let summary = files.finish(staging.path())?;
        staging.commit()?;
        println!("{}", campaign_table(&summary));
        println!(
            "{} runs in {:.1} s on {jobs} threads",
            args.runs,
            started.elapsed().as_secs_f64()
        );
        println!("wrote {}", out.path().display());
    }
    Ok(0)
}

/// `name` as one plain path component: not empty, no separator, not `.` or `..`, no leading
/// dot, no control character.
fn plain_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 200
        && !name.starts_with('.')
        && !name
            .chars()
            .any(|c| c == '/' || c == '\\' || c.is_control())
}

fn campaign_merge(args: MergeArgs) -> Result<i32, String> {
    let set = ShardSet::open(&args.dirs)?;
    let meta = set.meta().clone();
    let out = match args.out.clone() {
        Some(out) => out,
        None if plain_name(&meta.scenario) => {
            default_root().join(format!("{}-campaign", meta.scenario))
        }
        None => {
            return Err(format!(
                "the shards name their scenario {:?}, which is not a plain file name; give --out DIR",
                meta.scenario
            ));
        }
    };
    let inputs: Vec<&Path> = args.dirs.iter().map(PathBuf::as_path).collect();
    let out = OutputDir::claim(&out, &inputs)?;
    let staging = out.stage()?;
    let mut files = CampaignFiles::create(staging.path(), &meta)?;
    set.records(&mut |r| files.push(r))?;
    let summary = files.finish(staging.path())?;
    staging.commit()?;
    println!("{}", campaign_table(&summary));
    println!(
        "merged {} runs from {} directories",
        meta.runs,
        args.dirs.len()
    );
    println!("wrote {}", out.path().display());
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_names_have_no_separators_or_dots() {
        assert!(plain_name("faults") && plain_name("my scenario-2"));
        for bad in ["", "..", ".", "../x", "a/b", "a\\b", ".hidden", "a\nb"] {
            assert!(!plain_name(bad), "{bad:?}");
        }
    }
}
