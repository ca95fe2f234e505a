//! Monte Carlo campaigns: many runs of a scenario, each with its uncertain quantities drawn from
//! the `[campaign]` section's distributions, in parallel, sharded and merged reproducibly.
//!
//! * Run `i` of a campaign with seed `S` has the seed [`run_seed`]`(S, i)`; everything random in
//!   that run (the plant draw and the measurement noise) comes from a ChaCha8 generator seeded
//!   with it, so a run depends on (scenario, S, i) only — not on the thread, the job count or
//!   the shard that computed it. [`CampaignSpec::draw`] documents the order of the draws.
//! * `--shard K/N` (0 ≤ K < N) runs the indices i with i mod N = K and writes
//!   `shard-K-of-N.json`; [`merge`] checks that a set of shard files covers every index exactly
//!   once and writes the `campaign.json` an unsharded campaign writes, byte for byte.
//! * A run of a controller *stayed bounded* when its joint state and torque stayed finite and its
//!   largest position error max |p − p_d| stayed ≤ `bound_m` (default [`DEFAULT_BOUND_M`]).
//! * Percentiles are nearest-rank: P_p of n sorted values is the value of rank ⌈p n / 100⌉. A
//!   run whose metric is not finite ranks above every finite one; such a percentile is `null`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt, SeedableRng};
use rayon::prelude::*;
use sac_plant::{ArmParams, ParamError};
use serde::{Deserialize, Serialize};

use crate::faults::FaultPlan;
use crate::output::write_dir_atomically;
use crate::run::{ControllerName, Run, run_all_with};
use crate::scenario::{LoadedScenario, Prepared};

/// The default of `[campaign] bound_m` \[m\].
pub const DEFAULT_BOUND_M: f64 = 1.0;

/// The validated `[campaign]` section: uniform ranges `[low, high]`; `None` does not vary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CampaignSpec {
    /// The largest max |p − p_d| of a run that stayed bounded \[m\].
    pub bound_m: f64,
    /// Factor on each link mass of the simulated plant (one draw per link).
    pub mass_scale: Option<[f64; 2]>,
    /// Factor on each link's centre-of-mass distance (one draw per link).
    pub com_scale: Option<[f64; 2]>,
    /// Factor on each link's inertia (one draw per link); `None`: the link's mass factor.
    pub inertia_scale: Option<[f64; 2]>,
    /// Payload mass \[kg\].
    pub payload_mass: Option<[f64; 2]>,
    /// Payload time \[s\].
    pub payload_time: Option<[f64; 2]>,
    /// Factor on every `[faults] noise_std`.
    pub noise_scale: Option<[f64; 2]>,
}

/// SplitMix64's output function: a bijective mix of 64 bits.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of run `index` of a campaign with seed `seed`: `splitmix64(splitmix64(seed) ^ index)`
/// (distinct for distinct indices of one campaign, since splitmix64 is a bijection).
pub fn run_seed(seed: u64, index: u64) -> u64 {
    splitmix64(splitmix64(seed) ^ index)
}

impl CampaignSpec {
    /// The plan of the run with seed `seed`, drawn around `base` (the scenario's `[faults]`, or no
    /// faults on the nominal plant). From a ChaCha8 generator seeded with `seed`, in this order,
    /// one uniform draw each whether or not the key is present: mass factor of link 1, of link 2,
    /// com factor of link 1, of link 2, inertia factor of link 1, of link 2, payload mass,
    /// payload time, noise factor; then one 64-bit word, the seed of the run's measurement noise.
    pub fn draw(&self, base: &FaultPlan, seed: u64) -> Result<FaultPlan, ParamError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut uniform = |range: Option<[f64; 2]>, nominal: f64| {
            let u: f64 = rng.random();
            range.map_or(nominal, |[lo, hi]| lo + (hi - lo) * u)
        };
        let p = base.plant.params();
        let inertia = p.inertia_or_rod();
        let mass_f = [uniform(self.mass_scale, 1.0), uniform(self.mass_scale, 1.0)];
        let com_f = [uniform(self.com_scale, 1.0), uniform(self.com_scale, 1.0)];
        let inertia_f = [
            uniform(self.inertia_scale, mass_f[0]),
            uniform(self.inertia_scale, mass_f[1]),
        ];
        let payload_mass = uniform(self.payload_mass, base.payload_mass);
        let payload_time = uniform(self.payload_time, base.payload_time);
        let noise_f = uniform(self.noise_scale, 1.0);
        let noise_seed = rng.next_u64();
        let plant = ArmParams {
            mass: [p.mass[0] * mass_f[0], p.mass[1] * mass_f[1]],
            length: p.length,
            com: [p.com[0] * com_f[0], p.com[1] * com_f[1]],
            inertia: Some([inertia[0] * inertia_f[0], inertia[1] * inertia_f[1]]),
        };
        let mut plan = base.clone().with_plant(plant, payload_mass, payload_time)?;
        plan.noise_std = base.noise_std.map(|s| s * noise_f);
        plan.seed = noise_seed;
        Ok(plan)
    }
}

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
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad =
            |why: &str| format!("--shard {text}: {why} (expected K/N with 0 ≤ K < N, e.g. 0/4)");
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
    /// FNV-1a 64 of the scenario file's text, as 16 hex digits.
    pub scenario_hash: String,
    /// The campaign seed S.
    pub seed: u64,
    /// The number of runs of the whole campaign.
    pub runs: u64,
    /// The controllers run, in order.
    pub controllers: Vec<String>,
    /// `[campaign] bound_m` \[m\].
    pub bound_m: f64,
}

/// One controller's result in one run. Non-finite metrics are `None` (`null` in JSON).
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
    /// Finite state and max |p − p_d| ≤ bound.
    pub bounded: bool,
    /// Steps at which the controller reported a fault.
    pub fault_steps: u64,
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
}

/// A shard's output file, `shard-K-of-N.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardFile {
    /// The campaign.
    pub meta: CampaignMeta,
    /// Which shard.
    pub shard: Shard,
    /// Its runs, by index.
    pub records: Vec<RunRecord>,
}

/// FNV-1a, 64 bits.
fn fnv1a(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3);
    }
    format!("{h:016x}")
}

/// A finite value, or `None`.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// The result of `run` against the bound `bound_m`.
pub fn result_of(run: &Run, bound_m: f64) -> ControllerResult {
    let m = &run.metrics;
    let overshoot = m.overshoot_m.iter().copied().fold(0.0, f64::max);
    let all_finite = run.finite
        && m.rms_error_m.is_finite()
        && m.max_error_m.is_finite()
        && m.overshoot_m.iter().all(|o| o.is_finite());
    ControllerResult {
        controller: run.controller.as_str().to_string(),
        rms_error_m: finite(m.rms_error_m).filter(|_| all_finite),
        max_overshoot_m: finite(overshoot).filter(|_| all_finite),
        max_error_m: finite(m.max_error_m).filter(|_| all_finite),
        bounded: all_finite && m.max_error_m <= bound_m,
        fault_steps: run.fault_steps,
    }
}

/// Runs the controllers `names` of run `seed`: the plan drawn from `spec` around the scenario's
/// faults. Rows are not kept.
pub fn simulate_seed(
    prepared: &Prepared,
    spec: &CampaignSpec,
    names: &[ControllerName],
    seed: u64,
) -> Result<Vec<Run>, String> {
    let plan = draw_plan(prepared, spec, seed)?;
    Ok(run_all_with(prepared, names, Some(&plan), false))
}

/// The fault plan of the run with seed `seed`.
pub fn draw_plan(prepared: &Prepared, spec: &CampaignSpec, seed: u64) -> Result<FaultPlan, String> {
    let base = prepared
        .faults
        .clone()
        .unwrap_or_else(|| FaultPlan::none(prepared.arm));
    spec.draw(&base, seed)
        .map_err(|e| format!("run seed {seed}: the drawn plant is invalid: {e}"))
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
        scenario_hash: fnv1a(&scenario.source),
        seed: options.seed,
        runs: options.runs,
        controllers: names.iter().map(|c| c.as_str().to_string()).collect(),
        bound_m: spec.bound_m,
    }
}

/// Runs the shard `options.shard` of the campaign on `options.jobs` threads; the records come
/// back in index order whatever the thread count.
pub fn run_campaign(
    prepared: &Prepared,
    spec: &CampaignSpec,
    names: &[ControllerName],
    options: &CampaignOptions,
) -> Result<Vec<RunRecord>, String> {
    let indices: Vec<u64> = options.shard.indices(options.runs).collect();
    let bar = if options.progress {
        ProgressBar::with_draw_target(Some(indices.len() as u64), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ETA {eta}")
    {
        bar.set_style(style);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| format!("cannot start {} worker threads: {e}", options.jobs))?;
    let records = pool.install(|| {
        indices
            .par_iter()
            .map(|&index| {
                let seed = run_seed(options.seed, index);
                let runs = simulate_seed(prepared, spec, names, seed)?;
                bar.inc(1);
                Ok(RunRecord {
                    index,
                    seed,
                    results: runs.iter().map(|r| result_of(r, spec.bound_m)).collect(),
                })
            })
            .collect::<Result<Vec<_>, String>>()
    });
    bar.finish_and_clear();
    records
}

/// Nearest-rank percentiles, the maximum, and how many were not finite.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Distribution {
    /// P50 (`null` when it falls on a non-finite run).
    pub p50: Option<f64>,
    /// P95.
    pub p95: Option<f64>,
    /// The largest value.
    pub max: Option<f64>,
}

impl Distribution {
    /// Of `values` (`None` = not finite, ranked above every finite value).
    pub fn of(values: &[Option<f64>]) -> Self {
        let mut sorted: Vec<f64> = values.iter().map(|v| v.unwrap_or(f64::INFINITY)).collect();
        sorted.sort_by(f64::total_cmp);
        let rank = |p: f64| {
            let n = sorted.len();
            if n == 0 {
                return None;
            }
            let r = ((p * n as f64 / 100.0).ceil() as usize).clamp(1, n);
            sorted.get(r - 1).copied().and_then(finite)
        };
        Self {
            p50: rank(50.0),
            p95: rank(95.0),
            max: rank(100.0),
        }
    }
}

/// The worst run of a controller (largest RMS error; non-finite worst; ties: the lowest index).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Worst {
    /// Its index.
    pub run: u64,
    /// Its seed: `sac-sim --scenario FILE --replay-seed SEED` replays it with every output.
    pub seed: u64,
    /// Its RMS error (`null`: not finite).
    pub rms_error_m: Option<f64>,
}

/// One controller's line of `campaign.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControllerSummary {
    /// Runs.
    pub runs: u64,
    /// Runs that stayed bounded.
    pub bounded: u64,
    /// RMS of |p − p_d| over each run \[m\].
    pub rms_error_m: Distribution,
    /// The largest corner overshoot of each run \[m\].
    pub max_overshoot_m: Distribution,
    /// max |p − p_d| of each run \[m\].
    pub max_error_m: Distribution,
    /// Runs in which the controller reported at least one fault.
    pub runs_with_faults: u64,
    /// The worst run.
    pub worst: Worst,
}

/// `campaign.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CampaignSummary {
    /// The campaign.
    #[serde(flatten)]
    pub meta: CampaignMeta,
    /// How to replay one run.
    pub replay: String,
    /// Per controller, by name.
    pub results: BTreeMap<String, ControllerSummary>,
}

/// The summary of a whole campaign's records (in index order).
pub fn summarize(meta: &CampaignMeta, records: &[RunRecord]) -> CampaignSummary {
    let mut controllers = BTreeMap::new();
    for (k, name) in meta.controllers.iter().enumerate() {
        let of = |r: &RunRecord| r.results.get(k).cloned();
        let results: Vec<(u64, u64, ControllerResult)> = records
            .iter()
            .filter_map(|r| of(r).map(|c| (r.index, r.seed, c)))
            .collect();
        let column = |f: fn(&ControllerResult) -> Option<f64>| {
            results.iter().map(|(_, _, c)| f(c)).collect::<Vec<_>>()
        };
        let key = |c: &ControllerResult| c.rms_error_m.unwrap_or(f64::INFINITY);
        let worst = results
            .iter()
            .fold(None::<&(u64, u64, ControllerResult)>, |w, r| match w {
                Some(w) if key(&w.2).total_cmp(&key(&r.2)).is_ge() => Some(w),
                _ => Some(r),
            })
            .map_or(
                Worst {
                    run: 0,
                    seed: 0,
                    rms_error_m: None,
                },
                |(i, s, c)| Worst {
                    run: *i,
                    seed: *s,
                    rms_error_m: c.rms_error_m,
                },
            );
        controllers.insert(
            name.clone(),
            ControllerSummary {
                runs: results.len() as u64,
                bounded: results.iter().filter(|(_, _, c)| c.bounded).count() as u64,
                rms_error_m: Distribution::of(&column(|c| c.rms_error_m)),
                max_overshoot_m: Distribution::of(&column(|c| c.max_overshoot_m)),
                max_error_m: Distribution::of(&column(|c| c.max_error_m)),
                runs_with_faults: results.iter().filter(|(_, _, c)| c.fault_steps > 0).count()
                    as u64,
                worst,
            },
        );
    }
    CampaignSummary {
        meta: meta.clone(),
        replay: format!(
            "sac-sim --scenario <{}.toml> --replay-seed <worst.seed>",
            meta.scenario
        ),
        results: controllers,
    }
}

/// The summary as a Markdown table.
pub fn table(summary: &CampaignSummary) -> String {
    let cell = |v: Option<f64>| v.map_or("unbounded".to_string(), |v| format!("{v:.4}"));
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| controller | bounded / runs | RMS error P50 / P95 / max [m] | max overshoot P50 / P95 / max [m] | worst seed |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    for name in &summary.meta.controllers {
        let Some(c) = summary.results.get(name) else {
            continue;
        };
        let label = ControllerName::parse(name).map_or(name.as_str(), |n| n.label());
        let _ = writeln!(
            s,
            "| {label} | {} / {} | {} / {} / {} | {} / {} / {} | {} |",
            c.bounded,
            c.runs,
            cell(c.rms_error_m.p50),
            cell(c.rms_error_m.p95),
            cell(c.rms_error_m.max),
            cell(c.max_overshoot_m.p50),
            cell(c.max_overshoot_m.p95),
            cell(c.max_overshoot_m.max),
            c.worst.seed
        );
    }
    s
}

fn json<T: Serialize>(value: &T) -> Result<String, String> {
    let mut text = serde_json::to_string_pretty(value).map_err(|e| e.to_string())?;
    text.push('\n');
    Ok(text)
}

/// `runs.csv`: one line per run and controller.
fn runs_csv(meta: &CampaignMeta, records: &[RunRecord]) -> String {
    let cell = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    let mut s = String::from(
        "run,seed,controller,rms_error_m,max_overshoot_m,max_error_m,bounded,fault_steps\n",
    );
    for r in records {
        for (c, name) in r.results.iter().zip(&meta.controllers) {
            let _ = writeln!(
                s,
                "{},{},{name},{},{},{},{},{}",
                r.index,
                r.seed,
                cell(c.rms_error_m),
                cell(c.max_overshoot_m),
                cell(c.max_error_m),
                c.bounded,
                c.fault_steps
            );
        }
    }
    s
}

/// Writes a whole campaign into `out`, atomically: `campaign.json`, `runs.csv` and the figure
/// `campaign-errors.png/.svg`. Returns the summary.
pub fn write_campaign(
    out: &Path,
    meta: &CampaignMeta,
    records: &[RunRecord],
) -> Result<CampaignSummary, String> {
    let summary = summarize(meta, records);
    let text = json(&summary)?;
    write_dir_atomically(out, |dir| {
        let io = |e: std::io::Error| format!("cannot write into {}: {e}", out.display());
        fs::write(dir.join("campaign.json"), &text).map_err(io)?;
        fs::write(dir.join("runs.csv"), runs_csv(meta, records)).map_err(io)?;
        crate::plot::write_campaign_figure(dir, meta, records)
    })?;
    Ok(summary)
}

/// The file name of shard `shard`.
pub fn shard_file_name(shard: Shard) -> String {
    format!("shard-{}-of-{}.json", shard.index, shard.count)
}

/// Writes a shard's records into `out`, atomically, as [`shard_file_name`].
pub fn write_shard(out: &Path, file: &ShardFile) -> Result<(), String> {
    let text = json(file)?;
    write_dir_atomically(out, |dir| {
        fs::write(dir.join(shard_file_name(file.shard)), &text)
            .map_err(|e| format!("cannot write into {}: {e}", out.display()))
    })
}

/// Reads every `shard-*.json` in `dirs`, checks that they are shards of one campaign covering each
/// run exactly once, and returns the campaign and its records in index order.
pub fn merge(dirs: &[PathBuf]) -> Result<(CampaignMeta, Vec<RunRecord>), String> {
    let mut files = Vec::new();
    for dir in dirs {
        let entries = fs::read_dir(dir)
            .map_err(|e| format!("cannot read shard directory {}: {e}", dir.display()))?;
        let mut names: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("shard-") && n.ends_with(".json"))
            })
            .collect();
        if names.is_empty() {
            return Err(format!(
                "{} holds no shard file (shard-K-of-N.json, written by `sac-sim campaign --shard K/N`)",
                dir.display()
            ));
        }
        names.sort();
        files.extend(names);
    }
    let mut meta: Option<(CampaignMeta, u64, PathBuf)> = None;
    let mut records: Vec<RunRecord> = Vec::new();
    let mut seen_shards = Vec::new();
    for path in &files {
        let text = fs::read_to_string(path)
            .map_err(|e| format!("cannot read shard file {}: {e}", path.display()))?;
        let shard: ShardFile = serde_json::from_str(&text).map_err(|e| {
            format!(
                "shard file {}, line {}: not a shard file of sac-sim campaign: {e}",
                path.display(),
                e.line()
            )
        })?;
        match &meta {
            None => meta = Some((shard.meta.clone(), shard.shard.count, path.clone())),
            Some((m, count, first)) => {
                if *m != shard.meta || *count != shard.shard.count {
                    return Err(format!(
                        "shard file {} is not from the same campaign as {} (scenario, its text, seed, runs, controllers, bound and shard count must agree)",
                        path.display(),
                        first.display()
                    ));
                }
            }
        }
        if seen_shards.contains(&shard.shard.index) {
            return Err(format!(
                "shard {}/{} appears twice (again in {})",
                shard.shard.index,
                shard.shard.count,
                path.display()
            ));
        }
        let expected: Vec<u64> = shard.shard.indices(shard.meta.runs).collect();
        let got: Vec<u64> = shard.records.iter().map(|r| r.index).collect();
        if expected != got {
            return Err(format!(
                "shard file {} does not hold exactly the runs of shard {}/{}",
                path.display(),
                shard.shard.index,
                shard.shard.count
            ));
        }
        seen_shards.push(shard.shard.index);
        records.extend(shard.records);
    }
    let Some((meta, count, _)) = meta else {
        return Err("campaign-merge needs at least one shard directory".into());
    };
    let missing: Vec<String> = (0..count)
        .filter(|k| !seen_shards.contains(k))
        .map(|k| format!("{k}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "missing shard(s) {} of the campaign (seed {}, {} runs)",
            missing.join(", "),
            meta.seed,
            meta.runs
        ));
    }
    records.sort_by_key(|r| r.index);
    Ok((meta, records))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_partition_the_runs() {
        assert_eq!(Shard::parse("1/3"), Ok(Shard { index: 1, count: 3 }));
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2", "1/x"] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.starts_with(&format!("--shard {bad}:")), "{e}");
        }
        let mut all: Vec<u64> = (0..3)
            .flat_map(|k| Shard { index: k, count: 3 }.indices(10))
            .collect();
        all.sort_unstable();
        assert_eq!(all, (0..10).collect::<Vec<_>>());
        assert_eq!(Shard::ALL.indices(4).collect::<Vec<_>>(), [0, 1, 2, 3]);
    }

    #[test]
    fn run_seeds_are_distinct_and_depend_on_both_inputs() {
        let seeds: std::collections::HashSet<u64> = (0..10_000).map(|i| run_seed(1, i)).collect();
        assert_eq!(seeds.len(), 10_000);
        assert_ne!(run_seed(1, 0), run_seed(2, 0));
        assert_eq!(run_seed(7, 3), run_seed(7, 3));
    }

    #[test]
    fn nearest_rank_percentiles() {
        let v: Vec<Option<f64>> = (1..=20).rev().map(|i| Some(f64::from(i))).collect();
        let d = Distribution::of(&v);
        assert_eq!((d.p50, d.p95, d.max), (Some(10.0), Some(19.0), Some(20.0)));
        // A non-finite run ranks last.
        let mut w = v.clone();
        w[3] = None;
        let d = Distribution::of(&w);
        assert_eq!((d.p95, d.max), (Some(20.0), None));
        assert_eq!(Distribution::of(&[]).p50, None);
    }
}
