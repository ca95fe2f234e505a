//! The `sac-sim` command line (`cargo xtask sim` and `cargo xtask campaign` run it, optimised).
//!
//! * `sac-sim [--scenario FILE] [--controller NAME]... [--out DIR] [--replay-seed SEED]`: one
//!   run of each controller, every output file (see the README);
//! * `sac-sim campaign --scenario FILE --runs N --seed S [--jobs J] [--shard K/N] [--out DIR]`:
//!   a Monte Carlo campaign ([`crate::campaign`]);
//! * `sac-sim campaign-merge DIR... [--out DIR]`: combines shard outputs into `campaign.json`.
//!
//! Every failure is one paragraph on stderr and exit code 2, with nothing written.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};

use crate::campaign::{
    CampaignOptions, CampaignSpec, Shard, ShardFile, draw_plan, merge, meta, run_campaign,
    shard_file_name, table as campaign_table, write_campaign, write_shard,
};
use crate::output::{write_csv, write_dir_atomically, write_fuzzy_curves, write_metrics};
use crate::plot::{write_figures, write_membership_figure};
use crate::report::{report, table};
use crate::run::{ControllerName, run_all, run_all_with};
use crate::scenario::{LoadedScenario, Prepared};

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
    /// Output directory. Default: target/sim/<scenario file stem>/ (with --replay-seed:
    /// target/sim/<stem>-seed-<SEED>/).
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
    /// Run only the indices i with i mod N = K (0 ≤ K < N) and write shard-K-of-N.json.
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
    /// Directories holding shard-K-of-N.json files (all shards of one campaign).
    #[arg(value_name = "DIR", required = true)]
    dirs: Vec<PathBuf>,
    /// Output directory. Default: target/sim/<stem>-campaign/.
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
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

/// The controllers to run: `requested` (checked against the scenario), or every configured one.
fn select(
    scenario: &LoadedScenario,
    prepared: &Prepared,
    requested: &[String],
) -> Result<Vec<ControllerName>, String> {
    let configured: Vec<ControllerName> = ControllerName::ALL
        .into_iter()
        .filter(|c| match c {
            ControllerName::Dsac => prepared.dsac.is_some(),
            ControllerName::Dmsac => prepared.dmsac.is_some(),
            ControllerName::Fuzzy => prepared.fuzzy.is_some(),
        })
        .collect();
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
            "scenario {} has no controller section ([dsac], [dmsac] or [fuzzy])",
            scenario.file
        ));
    }
    Ok(names)
}

/// Reads and validates a scenario (the built-in paper one when `path` is `None`).
fn load(path: Option<&Path>) -> Result<(LoadedScenario, Prepared), String> {
    let scenario = match path {
        Some(path) => LoadedScenario::read(path),
        None => Ok(LoadedScenario::paper()),
    }
    .map_err(|e| e.to_string())?;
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
            scenario.file
        )
    })
}

fn run(args: RunArgs) -> Result<(), String> {
    let (scenario, prepared) = load(args.scenario.as_deref())?;
    let names = select(&scenario, &prepared, &args.controllers)?;
    let (runs, stem) = match args.replay_seed {
        None => (run_all(&prepared, &names), scenario.stem.clone()),
        Some(seed) => {
            let spec = campaign_spec(&scenario, &prepared, "--replay-seed")?;
            let plan = draw_plan(&prepared, spec, seed)?;
            (
                run_all_with(&prepared, &names, Some(&plan), true),
                format!("{}-seed-{seed}", scenario.stem),
            )
        }
    };
    let faulted = prepared.faults.is_some() || args.replay_seed.is_some();
    let out = args.out.clone().unwrap_or_else(|| default_out_dir(&stem));
    write_dir_atomically(&out, |dir| {
        let io = |e: std::io::Error| format!("cannot write into {}: {e}", out.display());
        for r in &runs {
            write_csv(&dir.join(format!("{}.csv", r.controller.as_str())), r)
                .map_err(|e| e.to_string())?;
        }
        write_metrics(&dir.join("metrics.json"), &runs, faulted).map_err(io)?;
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
    println!("wrote {}", out.display());
    Ok(())
}

fn campaign(args: CampaignArgs) -> Result<(), String> {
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
        default_out_dir(&if sharded {
            format!(
                "{}-campaign-shard-{}-of-{}",
                scenario.stem, shard.index, shard.count
            )
        } else {
            format!("{}-campaign", scenario.stem)
        })
    });
    // Fail on an unwritable output before hours of simulation, not after.
    check_writable(&out)?;
    let started = std::time::Instant::now();
    let records = run_campaign(&prepared, spec, &names, &options)?;
    let elapsed = started.elapsed().as_secs_f64();
    if sharded {
        write_shard(
            &out,
            &ShardFile {
                meta,
                shard,
                records,
            },
        )?;
        println!(
            "shard {}/{}: {} runs in {elapsed:.1} s on {jobs} threads",
            shard.index,
            shard.count,
            shard.indices(args.runs).count()
        );
        println!("wrote {}", out.join(shard_file_name(shard)).display());
    } else {
        let summary = write_campaign(&out, &meta, &records)?;
        println!("{}", campaign_table(&summary));
        println!("{} runs in {elapsed:.1} s on {jobs} threads", args.runs);
        println!("wrote {}", out.display());
    }
    Ok(())
}

/// An error now if `out`'s parent cannot hold a new directory (a probe directory beside it is
/// created and removed).
fn check_writable(out: &Path) -> Result<(), String> {
    let name = out
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let probe = out.with_file_name(format!(".{name}.probe"));
    let result = write_dir_atomically(&probe, |_| Ok(()));
    let _ = std::fs::remove_dir_all(&probe);
    result.map_err(|e| format!("--out {}: {e}", out.display()))
}

fn campaign_merge(args: MergeArgs) -> Result<(), String> {
    let (meta, records) = merge(&args.dirs)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(&format!("{}-campaign", meta.scenario)));
    let summary = write_campaign(&out, &meta, &records)?;
    println!("{}", campaign_table(&summary));
    println!(
        "merged {} runs from {} directories",
        records.len(),
        args.dirs.len()
    );
    println!("wrote {}", out.display());
    Ok(())
}
