//! The `sac-sim` command line (`cargo xtask sim` and `cargo xtask campaign` run it, optimised).
//!
//! * `sac-sim [--scenario FILE] [--controller NAME]... [--out DIR] [--replay-seed SEED]`: one
//!   run of each controller, every output file (docs/scenarios.md lists them);
//! * `sac-sim campaign --scenario FILE --runs N --seed S [--jobs J] [--shard K/N] [--out DIR]`:
//!   a Monte Carlo campaign ([`crate::campaign`]);
//! * `sac-sim campaign-merge DIR... [--out DIR]`: combines shard outputs into `campaign.json`;
//! * `sac-sim tune --scenario FILE [--controller NAME] [--budget N] [--seed S] [--jobs J]
//!   [--out DIR]`: tunes a controller's gains ([`crate::tune`]).
//!
//! Exit codes: 0 success; 2 an error — one paragraph on stderr naming the problem, and nothing
//! written or changed; [`EXIT_DIVERGED`] (3) a run that diverged — every output is written and
//! says where it stopped; 130, 143, 129 stopped by SIGINT, SIGTERM, SIGHUP — one line on stderr,
//! nothing changed ([`crate::output::interrupt`]). Output directories follow the rules of
//! [`crate::output::dir`]: a new or empty directory, or one this tool wrote before; nothing else
//! is ever replaced.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};

use crate::Error;
use crate::campaign::shard::{ShardSet, ShardWriter, shard_file_name};
use crate::campaign::summary::table as campaign_table;
use crate::campaign::{CampaignOptions, CampaignSpec, Shard, meta, progress_bar};
use crate::limits::{FIGURE_ROWS, MAX_TUNE_BUDGET};
use crate::output::dir::{OutputDir, default_root};
use crate::output::interrupt;
use crate::output::{CampaignFiles, CsvLog, write_metrics};
use crate::plot::{write_figures, write_tune_figures};
use crate::report::{report, table};
use crate::run::{ControllerName, Run};
use crate::scenario::tune::TuneSpec;
use crate::scenario::{DynPrepared, LoadedScenario};
use crate::tune::files::{CandidateReport, TuneReport, parameter_reports, tuned_toml};
use crate::tune::search::best;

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
    /// Tune a controller's gains as the scenario's [tune] section says: tune.json, tuned.toml,
    /// tune-convergence.png/.svg and tune-comparison.png/.svg.
    Tune(TuneArgs),
}

#[derive(Debug, Args)]
struct TuneArgs {
    /// Scenario file (TOML); its optional [tune] section says what moves and the objective.
    #[arg(long, value_name = "FILE")]
    scenario: PathBuf,
    /// The controller to tune (dsac, dmsac, fuzzy). Default: the scenario's only controller.
    #[arg(long, value_name = "NAME")]
    controller: Option<String>,
    /// Candidates to evaluate, the file's own values first (replaces [tune] budget).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_TUNE_BUDGET)))]
    budget: Option<u32>,
    /// The seed of the search (and of the robust_runs draws): the same seed, the same tune.json.
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// Worker threads. Default: the number of cores. The result does not depend on it.
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u64).range(1..=1024))]
    jobs: Option<u64>,
    /// Output directory. Default: target/sim/<stem>-tune/.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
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
/// [`EXIT_DIVERGED`] when a run diverged, 128 + the signal's number when a signal caught by
/// [`interrupt::catch`] stopped the command (one line on stderr; nothing changed).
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
        Some(Command::Tune(a)) => tune(a),
    };
    match (result, interrupt::caught()) {
        (Ok(code), _) => code,
        // Stopped by a signal (or failed as one came): the staging is removed, nothing changed.
        (Err(_), Some(signal)) => {
            eprintln!("{}", signal.message());
            signal.exit_code()
        }
        (Err(e), None) => {
            eprintln!("error: {e}");
            2
        }
    }
}

/// The controllers to run: `requested` (checked against the scenario), or every configured one.
fn select(
    scenario: &LoadedScenario,
    prepared: &dyn DynPrepared,
    requested: &[String],
) -> Result<Vec<ControllerName>, Error> {
    let configured = prepared.configured(&ControllerName::ALL);
    let names = if requested.is_empty() {
        configured.clone()
    } else {
        let mut names = Vec::new();
        for n in requested {
            let known: Vec<&str> = ControllerName::ALL.iter().map(|c| c.as_str()).collect();
            let c = ControllerName::parse(n).ok_or_else(|| {
                Error::Usage(format!(
                    "--controller {n}: unknown controller (known: {})",
                    known.join(", ")
                ))
            })?;
            if !configured.contains(&c) {
                return Err(Error::Usage(format!(
                    "--controller {n}: scenario {} has no [{n}] section",
                    scenario.file()
                )));
            }
            if !names.contains(&c) {
                names.push(c);
            }
        }
        names
    };
    if names.is_empty() {
        return Err(Error::Usage(format!(
            "scenario {} has no controller section ([dsac], [dmsac] or [fuzzy])",
            scenario.file()
        )));
    }
    Ok(names)
}

/// Reads a scenario (the built-in paper one when `path` is `None`).
fn read(path: Option<&Path>) -> Result<LoadedScenario, Error> {
    match path {
        Some(path) => Ok(LoadedScenario::read(path)?),
        None => Ok(LoadedScenario::paper()),
    }
}

/// The scenario's `[campaign]`, or an error saying that `what` needs one.
fn campaign_spec<'a>(
    scenario: &LoadedScenario,
    prepared: &'a dyn DynPrepared,
    what: &str,
) -> Result<&'a CampaignSpec, Error> {
    prepared.campaign().ok_or_else(|| {
        Error::Usage(format!(
            "scenario {}: {what} needs a [campaign] section (the distributions to draw runs from; see crates/sim/scenarios/faults.toml)",
            scenario.file()
        ))
    })
}

/// Prints a prepared scenario's warnings, one line each, before its results.
fn warn(scenario: &LoadedScenario, warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: scenario {}: {w}", scenario.file());
    }
}

/// Claims `out` for a command that reads `scenario`: the output may hold none of the files a
/// run of it reads (the scenario, its robot file).
fn claim_for(out: &Path, scenario: &LoadedScenario) -> Result<OutputDir, Error> {
    let inputs = scenario.inputs();
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    Ok(OutputDir::claim(out, &inputs)?)
}

/// One run of each selected controller: with the scenario's `[faults]`, or with
/// `--replay-seed` the `[campaign]` draw of that run seed.
fn run(args: RunArgs) -> Result<i32, Error> {
    let scenario = read(args.scenario.as_deref())?;
    let prepared = scenario.prepare_any()?;
    match args.replay_seed {
        None => run_prepared(&args, &scenario, &*prepared, &scenario.stem),
        Some(seed) => {
            let spec = campaign_spec(&scenario, &*prepared, "--replay-seed")?;
            let replayed = prepared.replay(spec, seed)?;
            let stem = format!("{}-seed-{seed}", scenario.stem);
            run_prepared(&args, &scenario, replayed.as_ref(), &stem)
        }
    }
}

/// Runs the selected controllers of a prepared scenario under its fault plan and writes every
/// output into `target/sim/<stem>` (or `--out`).
fn run_prepared(
    args: &RunArgs,
    scenario: &LoadedScenario,
    prepared: &dyn DynPrepared,
    stem: &str,
) -> Result<i32, Error> {
    let names = select(scenario, prepared, &args.controllers)?;
    warn(scenario, prepared.warnings());
    prepared.check_output_size(scenario, names.len())?;
    let faulted = prepared.has_faults();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_root().join(stem));
    let out = claim_for(&out, scenario)?;
    let staging = out.stage()?;
    let dir = staging.path();
    let io = |e: std::io::Error| Error::io("cannot write into", out.path(), e);
    let mut runs: Vec<Run> = Vec::new();
    for &name in &names {
        let mut log = CsvLog::create(
            &dir.join(format!("{}.csv", name.as_str())),
            prepared.layout(),
        )?;
        let run = prepared
            .run(name, FIGURE_ROWS, Some(&mut log))
            .ok_or_else(|| {
                Error::Usage(format!(
                    "scenario {} has no [{name}] section",
                    scenario.file()
                ))
            })??;
        log.finish()?;
        runs.push(run);
    }
    write_metrics(&dir.join("metrics.json"), &runs, faulted).map_err(io)?;
    write_figures(dir, &runs, prepared.path())?;
    if names.contains(&ControllerName::Fuzzy) {
        prepared.write_fuzzy_files(dir, &io).transpose()?;
    }
    std::fs::write(
        dir.join("report.md"),
        report(scenario, &runs, prepared.steps()),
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

fn campaign(args: CampaignArgs) -> Result<i32, Error> {
    let scenario = read(Some(&args.scenario))?;
    let prepared = scenario.prepare_any()?;
    run_campaign_job(&args, &scenario, &*prepared)
}

/// Runs the campaign (or its shard) of `args` over `prepared` and writes its outputs.
fn run_campaign_job(
    args: &CampaignArgs,
    scenario: &LoadedScenario,
    prepared: &dyn DynPrepared,
) -> Result<i32, Error> {
    warn(scenario, prepared.warnings());
    let names = select(scenario, prepared, &args.controllers)?;
    let spec = campaign_spec(scenario, prepared, "a campaign")?;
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
    let meta = meta(scenario, spec, &names, &options);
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
    let out = claim_for(&out, scenario)?;
    let staging = out.stage()?;
    let started = std::time::Instant::now();
    if sharded {
        let path = staging.path().join(shard_file_name(shard));
        let file = std::fs::File::create(&path).map_err(|e| Error::io("cannot write", &path, e))?;
        let mut writer = ShardWriter::new(
            std::io::BufWriter::with_capacity(1 << 16, file),
            &meta,
            shard,
        )?;
        prepared.run_campaign(spec, &names, &options, &mut |r| writer.push(r))?;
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
        prepared.run_campaign(spec, &names, &options, &mut |r| files.push(r))?;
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

/// The jobs of `--jobs`, or the number of cores.
fn jobs_or_cores(jobs: Option<u64>) -> usize {
    match jobs {
        Some(j) => j as usize,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    }
}

fn tune(args: TuneArgs) -> Result<i32, Error> {
    let scenario = read(Some(&args.scenario))?;
    let prepared = scenario.prepare_any()?;
    warn(&scenario, prepared.warnings());
    // The one controller asked for, or the scenario's only one.
    let requested: Vec<String> = args.controller.iter().cloned().collect();
    let names = select(&scenario, &*prepared, &requested)?;
    let name = match names.as_slice() {
        [one] => *one,
        many => {
            let names: Vec<&str> = many.iter().map(|c| c.as_str()).collect();
            return Err(Error::Usage(format!(
                "scenario {} has several controllers ({}): choose one with --controller NAME",
                scenario.file(),
                names.join(", ")
            )));
        }
    };
    let section = scenario.section(name.as_str()).ok_or_else(|| {
        Error::Usage(format!(
            "scenario {} has no [{name}] section",
            scenario.file()
        ))
    })?;
    let has_corners = prepared.path().corners().is_some();
    let has_campaign = prepared.campaign().is_some();
    let spec = scenario
        .scenario
        .tune
        .clone()
        .unwrap_or_default()
        .validate(
            &scenario.source,
            &section,
            has_corners,
            has_campaign,
            args.budget,
        )?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_root().join(format!("{}-tune", scenario.stem)));
    // Refuse an output that must not be replaced before the search, not after.
    let out = claim_for(&out, &scenario)?;
    let job = TuneJob {
        args: &args,
        scenario: &scenario,
        name,
        out: &out,
    };
    job.run(&*prepared, spec)
}

/// A tuning to run and write out, whatever the arm.
struct TuneJob<'a> {
    args: &'a TuneArgs,
    scenario: &'a LoadedScenario,
    name: ControllerName,
    out: &'a OutputDir,
}

impl TuneJob<'_> {
    /// Searches (under the scenario's `[faults]`, or in robust mode the campaign's runs 0 to
    /// robust_runs − 1 of the tuning's seed), runs the start and the best once more for their
    /// metrics and figures, and writes every output.
    fn run(self, prepared: &dyn DynPrepared, spec: TuneSpec) -> Result<i32, Error> {
        let (scenario, name, seed) = (self.scenario, self.name, self.args.seed);
        let jobs = jobs_or_cores(self.args.jobs);
        let robust = spec.robust_runs > 0;
        let tuning = prepared.tuning(scenario, name, spec, seed)?;
        let staging = self.out.stage()?;
        let started = std::time::Instant::now();
        let bar = progress_bar(0, "candidates");
        let evaluations = tuning.search(seed, jobs, &bar);
        bar.finish_and_clear();
        let evaluations = evaluations?;
        let seconds = started.elapsed().as_secs_f64();
        let best_index = best(&evaluations).ok_or_else(|| {
            Error::Tune(format!(
                "every one of the {} candidates failed (diverged or could not run), the file's own values too: nothing to report",
                evaluations.len()
            ))
        })?;
        let point = evaluations
            .get(best_index)
            .map(|e| e.point.clone())
            .unwrap_or_default();
        let start = *tuning.start();
        let tuned = tuning.section_at(&point);
        let start_run = tuning.run(&start, FIGURE_ROWS)?;
        let best_run = tuning.run(&tuned, FIGURE_ROWS)?;
        let robust_p95 = |s| robust.then(|| tuning.assess(s).p95_rms_error_m());
        let scores: Vec<f64> = evaluations.iter().map(|e| e.score).collect();
        let finite = |s: f64| s.is_finite().then_some(s);
        let spec = tuning.spec();
        let swarm = tuning.swarm(seed);
        let report = TuneReport {
            scenario: scenario.stem.clone(),
            scenario_hash: format!(
                "{:016x}",
                sac_scalar::fnv1a64(scenario.source.text.as_bytes())
            ),
            controller: name.as_str().into(),
            seed,
            search: TuneReport::search(&swarm, spec, evaluations.len()),
            objective: spec.objective,
            parameters: parameter_reports(spec, &point, &start, &tuned),
            start: CandidateReport {
                evaluation: 0,
                score: scores.first().copied().and_then(finite),
                metrics: start_run.metrics,
                robust_p95_rms_error_m: robust_p95(&start),
            },
            best: CandidateReport {
                evaluation: best_index,
                score: scores.get(best_index).copied().and_then(finite),
                metrics: best_run.metrics,
                robust_p95_rms_error_m: robust_p95(&tuned),
            },
            scores: scores.iter().copied().map(finite).collect(),
        };
        let dir = staging.path();
        let io = |e: std::io::Error| Error::io("cannot write into", self.out.path(), e);
        std::fs::write(dir.join("tune.json"), report.to_json()?).map_err(io)?;
        let keys: Vec<&str> = {
            let mut keys: Vec<&str> = spec.parameters.iter().map(|p| p.key).collect();
            keys.dedup();
            keys
        };
        let note = format!(
            "Tuned by `sac-sim tune --scenario {file} --controller {name} --seed {seed}`\n\
             ({} candidates): the [{name}] keys {} hold the best found (see tune.json);\n\
             everything else is {file} as written.\n",
            evaluations.len(),
            keys.join(", "),
            file = scenario.file(),
        );
        let toml = tuned_toml(scenario, &tuned, &keys, &note)?;
        std::fs::write(dir.join("tuned.toml"), toml).map_err(io)?;
        write_tune_figures(dir, &scores, &start_run, &best_run, prepared.path())?;
        staging.commit()?;
        println!("{}", tune_table(&report));
        println!(
            "{} candidates in {seconds:.1} s on {jobs} threads ({:.1} per second)",
            evaluations.len(),
            evaluations.len() as f64 / seconds.max(1e-9)
        );
        println!("wrote {}", self.out.path().display());
        Ok(0)
    }
}

/// The tuning's summary: each factor, then the start and the best side by side.
fn tune_table(r: &TuneReport) -> String {
    use std::fmt::Write as _;
    let cell = |v: Option<f64>| v.map_or_else(|| "∞".to_string(), |v| format!("{v:.6}"));
    let mut t = String::from("| parameter | factor | start | tuned |\n|---|---|---|---|\n");
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.4e}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    for p in &r.parameters {
        let _ = writeln!(
            t,
            "| {} | {:.4} | {} | {} |",
            p.name,
            p.factor,
            list(&p.start),
            list(&p.best)
        );
    }
    let overshoot = |m: &crate::metrics::Metrics| {
        m.overshoot_m.map_or_else(
            || "-".to_string(),
            |o| format!("{:.4} / {:.4} / {:.4}", o[0], o[1], o[2]),
        )
    };
    let _ = write!(
        t,
        "\n| | score | RMS error [m] | overshoot 1 / 2 / 3 [m] | peak torque [N·m] |\n|---|---|---|---|---|\n"
    );
    for (label, c) in [("start", &r.start), ("tuned", &r.best)] {
        let _ = writeln!(
            t,
            "| {label} (evaluation {}) | {} | {:.6} | {} | {:.1} |",
            c.evaluation,
            cell(c.score),
            c.metrics.rms_error_m,
            overshoot(&c.metrics),
            c.metrics.max_peak_torque_nm()
        );
    }
    if let (Some(a), Some(b)) = (
        &r.start.robust_p95_rms_error_m,
        &r.best.robust_p95_rms_error_m,
    ) {
        let _ = write!(
            t,
            "\nP95 RMS error over the {} draws: start {}, tuned {} m",
            r.search.robust_runs,
            cell(*a),
            cell(*b)
        );
    }
    t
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

fn campaign_merge(args: MergeArgs) -> Result<i32, Error> {
    let set = ShardSet::open(&args.dirs)?;
    let meta = set.meta().clone();
    let out = match args.out.clone() {
        Some(out) => out,
        None if plain_name(&meta.scenario) => {
            default_root().join(format!("{}-campaign", meta.scenario))
        }
        None => {
            return Err(Error::Usage(format!(
                "the shards name their scenario {:?}, which is not a plain file name; give --out DIR",
                meta.scenario
            )));
        }
    };
    let inputs: Vec<&Path> = args.dirs.iter().map(PathBuf::as_path).collect();
    let out = OutputDir::claim(&out, &inputs)?;
    let staging = out.stage()?;
    let mut files = CampaignFiles::create(staging.path(), &meta)?;
    set.records(&mut |r| {
        interrupt::check()?;
        files.push(r)
    })?;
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
