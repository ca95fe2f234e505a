//! Monte Carlo campaigns: many runs of a scenario, each with its uncertain quantities drawn from
//! the `[campaign]` section's distributions ([`crate::conditions::draw`]), in parallel, sharded and
//! merged reproducibly.
//!
//! * Runs are computed in chunks of [`CAMPAIGN_CHUNK`] indices on the worker threads and handed
//!   on in index order, one [`RunRecord`] at a time, whatever the thread count: the outputs
//!   (`runs.csv`, a shard file) are streamed and the summary ([`summary`]) keeps three numbers
//!   per run and controller, so a campaign's memory is 24 bytes per run and controller, not its
//!   records.
//! * `--shard K/N` (0 ≤ K < N) runs the indices i with i mod N = K and writes
//!   `shard-K-of-N.jsonl` ([`shard`]); merging a complete set of shards hands the same records in
//!   the same order to the same summary, so the merged `campaign.json` and `runs.csv` equal the
//!   unsharded campaign's byte for byte.
//! * A run of a controller *stayed bounded* when it did not diverge and its largest position
//!   error max |p − p_d| stayed ≤ `bound_m` (default [`DEFAULT_BOUND_M`]).

pub mod shard;
pub mod summary;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::Error;
use crate::arm::SimArm;
use crate::conditions::FaultPlan;
pub use crate::conditions::draw::{CampaignSpec, DEFAULT_BOUND_M, run_seed};
use crate::limits::CAMPAIGN_CHUNK;
use crate::output::interrupt::{self, Watch};
use crate::run::{ControllerName, Run, RunOptions, configured, simulate_named};
use crate::scenario::{LoadedScenario, Prepared};

/// A shard of a campaign: the run indices i with i mod `count` = `index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// K, 0 ≤ K < N.
    pub index: u64,
    /// N ≥ 1.
    pub count: u64,
}

impl Shard {
    /// The whole campaign.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `K/N` (0 ≤ K < N); the error says what is wrong.
    pub fn parse(text: &str) -> Result<Self, Error> {
        let bad = |why: &str| {
            Error::Campaign(format!(
                "--shard {text}: {why} (expected K/N with 0 ≤ K < N, e.g. 0/4)"
            ))
        };
        let (k, n) = text.split_once('/').ok_or_else(|| bad("no `/`"))?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| bad("K is not a whole number"))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a whole number"))?;
        if n == 0 {
            return Err(bad("N must be at least 1"));
        }
        if k >= n {
            return Err(bad("K must be less than N: shards are numbered 0 to N − 1"));
        }
        Ok(Self { index: k, count: n })
    }

    /// The run indices of this shard among `runs`.
    pub fn indices(self, runs: u64) -> impl Iterator<Item = u64> {
        (self.index..runs).step_by(self.count.max(1) as usize)
    }
}

/// What identifies a campaign: shards of one campaign agree on all of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignMeta {
    /// The scenario's file stem.
    pub scenario: String,
    /// FNV-1a 64 of the scenario file's text, as 16 hex digits (identifies the text, not a secret).
    pub scenario_hash: String,
    /// The campaign seed S.
    pub seed: u64,
    /// The number of runs of the whole campaign.
    pub runs: u64,
    /// The controllers run, in order.
    pub controllers: Vec<String>,
    /// `[campaign] bound_m` \[m\].
    pub bound_m: f64,
    /// The board's draws the campaign makes, by name ([`CampaignSpec::board_columns`]): the
    /// extra columns of `runs.csv` (absent from the JSON when there are none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub board_columns: Vec<String>,
}

impl CampaignMeta {
    /// The campaign's digest: FNV-1a 64 of its canonical JSON, as 16 hex digits. Shards of one
    /// campaign carry it; an edit of any field changes it.
    pub fn digest(&self) -> String {
        let text = serde_json::to_string(self).unwrap_or_default();
        format!("{:016x}", sac_scalar::fnv1a64(text.as_bytes()))
    }
}

/// One controller's result in one run. Metrics of a diverged run are `None` (`null` in JSON).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerResult {
    /// The controller's name.
    pub controller: String,
    /// RMS of |p − p_d| \[m\].
    pub rms_error_m: Option<f64>,
    /// The largest of the three corner overshoots \[m\].
    pub max_overshoot_m: Option<f64>,
    /// max |p − p_d| \[m\].
    pub max_error_m: Option<f64>,
    /// Did not diverge and max |p − p_d| ≤ bound.
    pub bounded: bool,
    /// Steps at which the controller reported a fault.
    pub fault_steps: u64,
    /// When the run diverged and stopped \[s\] (`None`: it did not).
    pub diverged_at_s: Option<f64>,
}

/// One run of a campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    /// The run index i.
    pub index: u64,
    /// Its seed, [`run_seed`]`(S, i)`: `sac-sim --scenario FILE --replay-seed SEED` replays it.
    pub seed: u64,
    /// Each controller's result, in the campaign's controller order.
    pub results: Vec<ControllerResult>,
    /// The values of the meta's `board_columns` this run drew.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub board: Vec<f64>,
}

/// A finite value, or `None`.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// The result of `run` against the bound `bound_m`.
pub fn result_of(run: &Run, bound_m: f64) -> ControllerResult {
    let m = &run.metrics;
    let overshoots = m.overshoot_m.iter().flatten();
    let overshoot = overshoots.clone().copied().fold(0.0, f64::max);
    let all_finite = !run.diverged()
        && m.rms_error_m.is_finite()
        && m.max_error_m.is_finite()
        && overshoots.clone().all(|o| o.is_finite());
    ControllerResult {
        controller: run.controller.as_str().to_string(),
        rms_error_m: finite(m.rms_error_m).filter(|_| all_finite),
        max_overshoot_m: finite(overshoot).filter(|_| all_finite),
        max_error_m: finite(m.max_error_m).filter(|_| all_finite),
        bounded: all_finite && m.max_error_m <= bound_m,
        fault_steps: run.fault_steps,
        diverged_at_s: m.diverged_at_s,
    }
}

/// The fault plan of the run with seed `seed`, for any arm: drawn around the scenario's faults,
/// or around the plant as it is (its joint terms, effort limits and board) when it has none.
pub fn draw_plan<A: SimArm<N, P>, const N: usize, const P: usize>(
    prepared: &Prepared<A, N, P>,
    spec: &CampaignSpec,
    seed: u64,
) -> Result<FaultPlan<A, N>, Error> {
    let base = prepared
        .faults
        .clone()
        .unwrap_or_else(|| prepared.board_plan());
    spec.draw(&base, seed)
        .map_err(|e| e.in_run(format_args!("run seed {seed}: the drawn plant is invalid")))
}

/// Runs the controllers `names` of run `seed`: the plan drawn from `spec` around the scenario's
/// faults. No rows are kept; a caught signal stops the run ([`Watch`]).
pub fn simulate_seed<A: SimArm<N, P>, const N: usize, const P: usize>(
    prepared: &Prepared<A, N, P>,
    spec: &CampaignSpec,
    names: &[ControllerName],
    seed: u64,
) -> Result<Vec<Run>, Error> {
    let plan = draw_plan(prepared, spec, seed)?;
    let options = RunOptions {
        faults: Some(&plan),
        figure_rows: 0,
    };
    configured(prepared, names)
        .into_iter()
        .filter_map(|name| simulate_named(prepared, name, options, Some(&mut Watch)))
        .collect()
}

/// How to run a campaign.
#[derive(Clone, Copy, Debug)]
pub struct CampaignOptions {
    /// Runs of the whole campaign.
    pub runs: u64,
    /// The campaign seed S.
    pub seed: u64,
    /// Which slice of the runs to compute.
    pub shard: Shard,
    /// Worker threads (≥ 1).
    pub jobs: usize,
    /// Show a progress bar on stderr (it stays hidden when stderr is not a terminal).
    pub progress: bool,
}

/// The campaign's identity for `scenario` and `names`.
pub fn meta(
    scenario: &LoadedScenario,
    spec: &CampaignSpec,
    names: &[ControllerName],
    options: &CampaignOptions,
) -> CampaignMeta {
    CampaignMeta {
        scenario: scenario.stem.clone(),
        scenario_hash: format!(
            "{:016x}",
            sac_scalar::fnv1a64(scenario.source.text.as_bytes())
        ),
        seed: options.seed,
        runs: options.runs,
        controllers: names.iter().map(|c| c.as_str().to_string()).collect(),
        bound_m: spec.bound_m,
        board_columns: spec.board_columns(),
    }
}

/// A progress bar on stderr of `len` `unit`s (hidden when stderr is not a terminal).
pub fn progress_bar(len: u64, unit: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    let template = format!("{{bar:40}} {{pos}}/{{len}} {unit}, {{elapsed}} elapsed, ETA {{eta}}");
    if let Ok(style) = ProgressStyle::with_template(&template) {
        bar.set_style(style);
    }
    bar
}

/// Runs the shard `options.shard` of the campaign on `options.jobs` threads and hands every
/// record to `sink` in index order, chunk by chunk. A caught signal stops it: no run starts
/// after it, and the runs under way stop within [`POLL_STEPS`](crate::log::POLL_STEPS) steps.
pub fn run_campaign<A: SimArm<N, P>, const N: usize, const P: usize>(
    prepared: &Prepared<A, N, P>,
    spec: &CampaignSpec,
    names: &[ControllerName],
    options: &CampaignOptions,
    sink: &mut dyn FnMut(&RunRecord) -> Result<(), Error>,
) -> Result<(), Error> {
    let total = options.shard.indices(options.runs).count() as u64;
    let bar = if options.progress {
        progress_bar(total, "runs")
    } else {
        ProgressBar::hidden()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| Error::Threads {
            jobs: options.jobs,
            message: e.to_string(),
        })?;
    let result = run_chunks(prepared, spec, names, options, sink, &bar, &pool);
    bar.finish_and_clear();
    result
}

/// [`run_campaign`]'s chunks.
fn run_chunks<A: SimArm<N, P>, const N: usize, const P: usize>(
    prepared: &Prepared<A, N, P>,
    spec: &CampaignSpec,
    names: &[ControllerName],
    options: &CampaignOptions,
    sink: &mut dyn FnMut(&RunRecord) -> Result<(), Error>,
    bar: &ProgressBar,
    pool: &rayon::ThreadPool,
) -> Result<(), Error> {
    let mut indices = options.shard.indices(options.runs).peekable();
    let mut chunk = Vec::with_capacity(CAMPAIGN_CHUNK);
    while indices.peek().is_some() {
        chunk.clear();
        chunk.extend(indices.by_ref().take(CAMPAIGN_CHUNK));
        let records = pool.install(|| {
            chunk
                .par_iter()
                .map(|&index| {
                    interrupt::check()?;
                    let seed = run_seed(options.seed, index);
                    let runs = simulate_seed(prepared, spec, names, seed)?;
                    bar.inc(1);
                    Ok(RunRecord {
                        index,
                        seed,
                        results: runs.iter().map(|r| result_of(r, spec.bound_m)).collect(),
                        board: spec.board_values::<N>(seed),
                    })
                })
                .collect::<Result<Vec<_>, Error>>()
        })?;
        for r in &records {
            sink(r)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_partition_the_runs() {
        assert_eq!(Shard::parse("1/3").ok(), Some(Shard { index: 1, count: 3 }));
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2", "1/x"] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(matches!(e, Error::Campaign(_)), "{e:?}");
            assert!(e.to_string().starts_with(&format!("--shard {bad}:")), "{e}");
        }
        let mut all: Vec<u64> = (0..3)
            .flat_map(|k| Shard { index: k, count: 3 }.indices(10))
            .collect();
        all.sort_unstable();
        assert_eq!(all, (0..10).collect::<Vec<_>>());
        assert_eq!(Shard::ALL.indices(4).collect::<Vec<_>>(), [0, 1, 2, 3]);
    }
}
