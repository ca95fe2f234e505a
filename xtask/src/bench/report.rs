//! The report of `cargo xtask bench`: criterion's results of one run read back, one table per
//! group, the plant's ratios against their targets, the firmware's instruction counts, and the
//! page (`docs/performance.md`) that holds them, each table stamped with the run it comes from.
//!
//! Results are read from `<criterion dir>/**/new/{benchmark,estimates}.json`: `benchmark.json`
//! names the id (`full_id`) and its throughput, `estimates.json` holds criterion's estimates.
//! Only files written by this run are used: an id that did not run shows as "not run" rather
//! than as an old number. The typical value is criterion's own choice: `slope` (its estimate for
//! linear sampling) or else `mean`, each with its 95 % confidence interval.

use super::json::{field, number, object_fields, string_value};
use super::peers::PeerTimes;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;
use std::time::SystemTime;

/// Steps of one paper simulation (60 s at 1 ms, both ends).
pub(super) const PAPER_STEPS: f64 = 60_001.0;

/// One benchmark's result: the estimate and its 95 % confidence interval, ns per iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Estimate {
    pub(super) point: f64,
    pub(super) lower: f64,
    pub(super) upper: f64,
}

impl Estimate {
    fn scaled(self, by: f64) -> Self {
        Self {
            point: self.point / by,
            lower: self.lower / by,
            upper: self.upper / by,
        }
    }
}

/// One id's result: its estimate and the elements one iteration processes (criterion's
/// `Throughput::Elements`), if declared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Measured {
    pub(super) estimate: Estimate,
    pub(super) elements: Option<f64>,
}

/// The results of one run, by full id (`group/id`).
pub(super) type Results = BTreeMap<String, Measured>;

/// Criterion's own choice of typical value: the slope of a linear fit when it sampled linearly
/// (the field is `null` otherwise), else the mean.
pub(super) fn parse_estimates(json: &str) -> Result<Estimate, String> {
    let fields = object_fields(json).ok_or("not a JSON object")?;
    let pick = |name: &str| -> Option<Estimate> {
        let inner = object_fields(field(&fields, name)?)?;
        let ci = object_fields(field(&inner, "confidence_interval")?)?;
        Some(Estimate {
            point: number(field(&inner, "point_estimate")?)?,
            lower: number(field(&ci, "lower_bound")?)?,
            upper: number(field(&ci, "upper_bound")?)?,
        })
    };
    pick("slope")
        .or_else(|| pick("mean"))
        .ok_or_else(|| "no `slope` or `mean` estimate with a confidence interval".to_string())
}

/// `benchmark.json`: the full id and the elements per iteration, if any.
pub(super) fn parse_benchmark(json: &str) -> Result<(String, Option<f64>), String> {
    let fields = object_fields(json).ok_or("not a JSON object")?;
    let id = field(&fields, "full_id")
        .and_then(string_value)
        .ok_or("no `full_id` string")?;
    let elements = field(&fields, "throughput")
        .and_then(object_fields)
        .and_then(|t| field(&t, "Elements").and_then(number));
    Ok((id, elements))
}

/// Every id whose `new/estimates.json` under `dir` was written at or after `since`.
pub(super) fn collect(dir: &Path, since: SystemTime) -> Result<Results, String> {
    let mut out = Results::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if !path.is_dir() {
                continue;
            }
            if path.file_name().is_some_and(|n| n == "new") {
                if let Some((id, m)) = load_new(&path, since)? {
                    out.insert(id, m);
                }
            } else {
                stack.push(path);
            }
        }
    }
    Ok(out)
}

/// One `new/` directory: `Ok(None)` when its estimates are missing or older than `since`, an
/// error when they exist but cannot be read.
fn load_new(new: &Path, since: SystemTime) -> Result<Option<(String, Measured)>, String> {
    let estimates = new.join("estimates.json");
    let Ok(meta) = std::fs::metadata(&estimates) else {
        return Ok(None);
    };
    if meta.modified().is_ok_and(|m| m < since) {
        return Ok(None);
    }
    let read = |p: &Path| {
        std::fs::read_to_string(p).map_err(|e| format!("cannot read {}: {e}", p.display()))
    };
    let estimate =
        parse_estimates(&read(&estimates)?).map_err(|e| format!("{}: {e}", estimates.display()))?;
    let bench = new.join("benchmark.json");
    let (id, elements) =
        parse_benchmark(&read(&bench)?).map_err(|e| format!("{}: {e}", bench.display()))?;
    Ok(Some((id, Measured { estimate, elements })))
}

/// Where a run's numbers come from: stamped on every table.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Stamp {
    /// `git rev-parse --short HEAD`, with " + local changes" when the tree is dirty.
    pub(super) commit: String,
    /// lscpu's model name and CPU count.
    pub(super) machine: String,
    /// When the run started, UTC.
    pub(super) date: String,
    /// The exact command.
    pub(super) command: String,
    /// `rustc -V`.
    pub(super) rustc: String,
}

impl Stamp {
    fn line(&self) -> String {
        format!(
            "_commit {} · {} · {} · `{}`_",
            self.commit, self.machine, self.date, self.command
        )
    }
}

/// The firmware's part of the run.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Firmware {
    /// What the firmware printed in QEMU (`cargo xtask fw`, this run).
    Output(String),
    /// Why there are no counts.
    Missing(String),
}

/// Everything one page is built from.
pub(super) struct Input<'a> {
    /// This run's criterion results.
    pub(super) results: &'a Results,
    /// The same benches built with `-C target-cpu=native` (`--peers`).
    pub(super) native: Option<&'a Results>,
    /// Whether `--peers` was asked for (the Pinocchio rows and the native columns).
    pub(super) peers: bool,
    /// Pinocchio's times, portable and `-march=native` builds.
    pub(super) pinocchio: Option<&'a PeerTimes>,
    pub(super) pinocchio_native: Option<&'a PeerTimes>,
    pub(super) firmware: &'a Firmware,
    pub(super) stamp: &'a Stamp,
    /// Lines about what could not be done (a missing compiler, a failed pip install, ...).
    pub(super) notes: &'a [String],
    pub(super) quick: bool,
}

impl Input<'_> {
    /// The estimate of full id `id` (criterion's, or a peer's `plant/pinocchio_*`).
    fn estimate(&self, id: &str, native: bool) -> Option<Estimate> {
        if let Some(rest) = id.strip_prefix("plant/pinocchio_") {
            let p = if native {
                self.pinocchio_native
            } else {
                self.pinocchio
            }?;
            let ns = match rest {
                "rnea_n7" => p.rnea,
                "crba_n7" => p.crba,
                "fd_n7" => p.fd,
                _ => None,
            }?;
            return Some(Estimate {
                point: ns,
                lower: ns,
                upper: ns,
            });
        }
        let r = if native { self.native? } else { self.results };
        r.get(id).map(|m| m.estimate)
    }

    fn measured(&self, id: &str, native: bool) -> Option<Measured> {
        let r = if native { self.native? } else { self.results };
        r.get(id).copied()
    }

    /// The ids of `group` that ran but are not in `expected`, sorted.
    fn extra(&self, group: &str, expected: &[String]) -> Vec<String> {
        let prefix = format!("{group}/");
        let mut v: Vec<String> = self
            .results
            .keys()
            .chain(self.native.iter().flat_map(|n| n.keys()))
            .filter_map(|k| k.strip_prefix(&prefix))
            .filter(|k| !expected.iter().any(|e| e == k))
            .map(str::to_string)
            .collect();
        v.sort();
        v.dedup();
        v
    }
}

/// A Markdown table under its heading.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Table {
    pub(super) heading: String,
    pub(super) about: String,
    pub(super) header: Vec<String>,
    pub(super) rows: Vec<Vec<String>>,
}

impl Table {
    /// The heading, the stamp, what the table shows, and the table; the first column is
    /// left-aligned, the others right-aligned.
    fn render(&self, stamp: &Stamp) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "## {}\n\n{}\n", self.heading, stamp.line());
        if !self.about.is_empty() {
            let _ = writeln!(out, "{}\n", self.about);
        }
        let _ = writeln!(out, "| {} |", self.header.join(" | "));
        let align: Vec<&str> = (0..self.header.len())
            .map(|i| if i == 0 { "---" } else { "---:" })
            .collect();
        let _ = writeln!(out, "|{}|", align.join("|"));
        for r in &self.rows {
            let mut cells = r.clone();
            cells.resize(self.header.len(), String::new());
            let _ = writeln!(out, "| {} |", cells.join(" | "));
        }
        out
    }
}

/// The full id an id's ratio is taken against.
type BaseFn<'a> = &'a dyn Fn(&str) -> Option<String>;

/// How one group's table is laid out.
struct Spec<'a> {
    group: &'a str,
    heading: &'a str,
    about: &'a str,
    ids: Vec<String>,
    unit: &'a str,
    /// Iterations → the unit (e.g. ns per run → ns per step): the divisor for an id.
    per: &'a dyn Fn(&str) -> f64,
    /// The full id each id's ratio is taken against, and the ratio column's header.
    base: Option<(BaseFn<'a>, &'a str)>,
    /// A column of ms per iteration.
    ms: bool,
}

fn group_table(input: &Input<'_>, spec: &Spec<'_>) -> Table {
    let mut ids = spec.ids.clone();
    ids.extend(input.extra(spec.group, &spec.ids));
    let mut header = vec![
        "id".to_string(),
        spec.unit.to_string(),
        "95 % CI".to_string(),
    ];
    if let Some((_, h)) = spec.base {
        header.push(h.to_string());
    }
    if spec.ms {
        header.push("ms per run".to_string());
    }
    if input.peers {
        header.push(format!("native: {}", spec.unit));
        if let Some((_, h)) = spec.base {
            header.push(format!("native: {h}"));
        }
    }
    let value = |id: &str, native: bool| -> Option<Estimate> {
        let full = format!("{}/{id}", spec.group);
        let per = (spec.per)(id);
        input.estimate(&full, native).map(|e| e.scaled(per))
    };
    let ratio = |id: &str, native: bool| -> String {
        let Some((base, _)) = spec.base else {
            return String::new();
        };
        let b = base(id).and_then(|b| {
            let short = b.strip_prefix(&format!("{}/", spec.group))?.to_string();
            value(&short, native)
        });
        match (value(id, native), b) {
            (Some(e), Some(b)) => format!("{:.2}", e.point / b.point),
            (Some(_), None) => "—".to_string(),
            _ => String::new(),
        }
    };
    let mut rows = Vec::new();
    for id in &ids {
        let mut row = vec![format!("{}/{id}", spec.group)];
        match value(id, false) {
            Some(e) => {
                row.push(fmt_ns(e.point));
                row.push(if e.lower == e.upper {
                    "—".to_string()
                } else {
                    format!("{}–{}", fmt_ns(e.lower), fmt_ns(e.upper))
                });
            }
            None => {
                row.push("not run".to_string());
                row.push(String::new());
            }
        }
        if spec.base.is_some() {
            row.push(ratio(id, false));
        }
        if spec.ms {
            let full = format!("{}/{id}", spec.group);
            row.push(
                input
                    .estimate(&full, false)
                    .map_or_else(String::new, |e| format!("{:.2}", e.point / 1e6)),
            );
        }
        if input.peers {
            row.push(value(id, true).map_or_else(|| "not run".to_string(), |e| fmt_ns(e.point)));
            if spec.base.is_some() {
                row.push(ratio(id, true));
            }
        }
        rows.push(row);
    }
    Table {
        heading: spec.heading.to_string(),
        about: spec.about.to_string(),
        header,
        rows,
    }
}

fn strings(ids: &[&str]) -> Vec<String> {
    ids.iter().map(|s| (*s).to_string()).collect()
}

/// The ids of group `step`, one controller (or plant) step each.
const STEP_IDS: [&str; 11] = [
    "dsac_f64",
    "dsac_f32",
    "dsac_c",
    "dmsac_f64",
    "dmsac_f32",
    "fuzzy_table_f64",
    "fuzzy_table_f32",
    "fuzzy_exact_f64",
    "plant_rk4_f64",
    "dsac_n3_f64",
    "dsac_n7_f64",
];

/// The ids of group `sim`, one whole paper run each.
const SIM_IDS: [&str; 5] = [
    "paper_dsac",
    "paper_dsac_c",
    "paper_dmsac",
    "paper_fuzzy",
    "simulate_paper_dsac",
];

/// The run lengths of group `scaling` (`scaling/paper_dsac/<steps>`).
const SCALING_STEPS: [u32; 4] = [1_000, 4_000, 15_000, 60_001];

/// The ids of group `plant` (benches/chain.rs).
const PLANT_IDS: [&str; 10] = [
    "two_link_rk4",
    "chain_rk4_n2",
    "chain_rk4_n3",
    "chain_rk4_n7",
    "chain_rnea_n7",
    "chain_crba_n7",
    "chain_fd_n7",
    "dynibo_rnea_n7",
    "dynibo_crba_n7",
    "dynibo_fd_n7",
];

/// The algorithms timed against the peers: our `chain_X_n7` over `dynibo_X_n7` and
/// `pinocchio_X_n7`.
const PEER_ALGORITHMS: [&str; 3] = ["rnea", "crba", "fd"];

/// Our time over the best peer's, at most.
const PEER_TARGET: f64 = 0.5;

/// `(numerator, denominator, target)`: the plant's and the harness's own ratios.
const OWN_TARGETS: [(&str, &str, f64); 3] = [
    ("plant/chain_rk4_n7", "plant/two_link_rk4", 25.0),
    ("plant/chain_rk4_n2", "plant/two_link_rk4", 4.0),
    ("sim/simulate_paper_dsac", "sim/paper_dsac", 1.2),
];

/// The ids of group `joint_terms`: each arm with each variant.
fn joint_terms_ids() -> Vec<String> {
    let mut v = Vec::new();
    for arm in ["two_link", "chain_n7"] {
        for t in ["none", "friction", "armature", "stops", "substeps2"] {
            v.push(format!("{arm}_{t}"));
        }
    }
    v
}

/// One ratio row: `num / den` in both builds against `target` (`None`: no target).
fn ratio_row(
    input: &Input<'_>,
    label: &str,
    ratio: &dyn Fn(bool) -> Option<f64>,
    target: Option<f64>,
) -> Vec<String> {
    let cell = |native: bool| -> [String; 2] {
        let Some(r) = ratio(native) else {
            return ["not run".to_string(), String::new()];
        };
        let verdict = match target {
            Some(t) if r <= t => "met",
            Some(_) => "not met",
            None => "",
        };
        [format!("{r:.2}×"), verdict.to_string()]
    };
    let mut row = vec![label.to_string()];
    row.extend(cell(false));
    row.push(target.map_or_else(String::new, |t| format!("≤ {t}×")));
    if input.peers {
        row.extend(cell(true));
    }
    row
}

/// The plant's ratios: ours over each peer's and over the best peer's, the chain over the closed
/// form, the harness's run over the bare loop.
fn targets_table(input: &Input<'_>) -> Table {
    let ns = |id: &str, native: bool| input.estimate(id, native).map(|e| e.point);
    let mut rows = Vec::new();
    for x in PEER_ALGORITHMS {
        let ours = format!("plant/chain_{x}_n7");
        let mut peers = vec![format!("plant/dynibo_{x}_n7")];
        if input.peers {
            peers.push(format!("plant/pinocchio_{x}_n7"));
        }
        for p in &peers {
            let short = p.trim_start_matches("plant/");
            rows.push(ratio_row(
                input,
                &format!("{ours} / {short}"),
                &|n| Some(ns(&ours, n)? / ns(p, n)?),
                None,
            ));
        }
        let best = |n: bool| peers.iter().filter_map(|p| ns(p, n)).min_by(f64::total_cmp);
        rows.push(ratio_row(
            input,
            &format!("{ours} / best peer"),
            &|n| Some(ns(&ours, n)? / best(n)?),
            Some(PEER_TARGET),
        ));
    }
    for (num, den, t) in OWN_TARGETS {
        rows.push(ratio_row(
            input,
            &format!("{num} / {den}"),
            &|n| Some(ns(num, n)? / ns(den, n)?),
            Some(t),
        ));
    }
    let mut header = strings(&["ratio", "ours / theirs", "verdict", "target"]);
    if input.peers {
        header.extend(strings(&["native", "native verdict"]));
    }
    Table {
        heading: "plant: ratios and targets".to_string(),
        about: format!(
            "Ratios of ns per call from the tables above (the same run). The targets are \
             informative: nothing fails on timing. Peers: `dynibo` (a Rust crate, in the same \
             bench binary){}.",
            if input.peers {
                ", Pinocchio (C++, its own timer: median of 7 passes over the same ring)"
            } else {
                "; Pinocchio with `--peers`"
            }
        ),
        header,
        rows,
    }
}

/// Group `tune`: evaluations per second from the throughput criterion was given.
fn tune_table(input: &Input<'_>) -> Table {
    let expected = strings(&["paper_dsac_evaluations/1", "paper_dsac_evaluations/2"]);
    let mut ids = expected.clone();
    ids.extend(input.extra("tune", &expected));
    let mut header = strings(&[
        "id",
        "ms per batch",
        "evaluations per second",
        "95 % CI",
        "per thread",
    ]);
    if input.peers {
        header.push("native: evaluations per second".to_string());
    }
    let per_second = |m: Measured| {
        let n = m.elements.unwrap_or(1.0) * 1e9;
        (
            n / m.estimate.point,
            n / m.estimate.upper,
            n / m.estimate.lower,
        )
    };
    let mut rows = Vec::new();
    for id in &ids {
        let full = format!("tune/{id}");
        let jobs: f64 = id
            .rsplit('/')
            .next()
            .and_then(|j| j.parse().ok())
            .unwrap_or(1.0);
        let mut row = vec![full.clone()];
        match input.measured(&full, false) {
            Some(m) => {
                let (e, lo, hi) = per_second(m);
                row.push(format!("{:.1}", m.estimate.point / 1e6));
                row.push(format!("{e:.0}"));
                row.push(format!("{lo:.0}–{hi:.0}"));
                row.push(format!("{:.0}", e / jobs));
            }
            None => row.extend(strings(&["not run", "", "", ""])),
        }
        if input.peers {
            row.push(input.measured(&full, true).map_or_else(
                || "not run".to_string(),
                |m| format!("{:.0}", per_second(m).0),
            ));
        }
        rows.push(row);
    }
    Table {
        heading: "tune".to_string(),
        about: "One evaluation is one 60 s paper run of DSAC at a candidate's gains through the \
                harness (built, run, scored; no file); a batch is 8 candidates, one swarm \
                generation, on 1 or 2 threads."
            .to_string(),
        header,
        rows,
    }
}

/// The firmware's instruction counts (QEMU `-icount`, Cortex-M4F) from what it printed.
fn firmware_table(fw: &Firmware) -> Result<Table, String> {
    let out = match fw {
        Firmware::Output(o) => o,
        Firmware::Missing(why) => return Err(why.clone()),
    };
    let mut budgets = BTreeMap::new();
    let mut counts: Vec<(String, String, String)> = Vec::new();
    for line in out.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["insns_budget", name, n] => {
                budgets.insert((*name).to_string(), (*n).to_string());
            }
            [key, name, n] if key.starts_with("insns_per_") => {
                let per = key.trim_start_matches("insns_per_").replace('_', " ");
                counts.push(((*name).to_string(), per, (*n).to_string()));
            }
            [key, n] if key.starts_with("insns_per_") => {
                let per = key.trim_start_matches("insns_per_").replace('_', " ");
                counts.push((String::new(), per, (*n).to_string()));
            }
            _ => {}
        }
    }
    if counts.is_empty() {
        return Err("the firmware's output has no `insns_per_*` line".to_string());
    }
    let rows = counts
        .into_iter()
        .map(|(name, per, n)| {
            let budget = if per == "step" {
                budgets.get(&name).cloned().unwrap_or_default()
            } else {
                String::new()
            };
            vec![name, per, n, budget]
        })
        .collect();
    Ok(Table {
        heading: "firmware: instructions on the Cortex-M4F".to_string(),
        about: "Instructions counted by QEMU (`-icount`, mps2-an386) in `cargo xtask fw`, run as \
                part of this command; the budgets are the firmware's own \
                (crates/firmware/src/main.rs). Instructions, not cycles."
            .to_string(),
        header: strings(&["what", "per", "instructions", "budget"]),
        rows,
    })
}

/// Every table of the run, in page order (the firmware's is separate: it may be missing).
pub(super) fn tables(input: &Input<'_>) -> Vec<Table> {
    let one = |_: &str| 1.0;
    let paper = |_: &str| PAPER_STEPS;
    let scaling_per = |id: &str| {
        id.rsplit('/')
            .next()
            .and_then(|n| n.parse::<f64>().ok())
            .unwrap_or(1.0)
    };
    let ms = |_: &str| 1e6;
    let step_base = |_: &str| Some("step/dsac_c".to_string());
    let sim_base = |_: &str| Some("sim/paper_dsac_c".to_string());
    let longest = |_: &str| Some("scaling/paper_dsac/60001".to_string());
    let no_terms = |id: &str| {
        let (arm, _) = id.rsplit_once('_')?;
        Some(format!("joint_terms/{arm}_none"))
    };
    let mut plant_ids = strings(&PLANT_IDS);
    if input.peers {
        plant_ids.extend(PEER_ALGORITHMS.map(|x| format!("pinocchio_{x}_n7")));
    }
    let specs = [
        Spec {
            group: "step",
            heading: "step",
            about: "One controller (or plant) step on a ring of 1 024 inputs recorded from the \
                    controller's own run; ratio to the plain C99 DSAC step (`step/dsac_c`).",
            ids: strings(&STEP_IDS),
            unit: "ns per step",
            per: &one,
            base: Some((&step_base, "× C")),
            ms: false,
        },
        Spec {
            group: "sim",
            heading: "sim",
            about: "The whole 60 s paper scenario, 60 001 closed-loop steps, no output \
                    (`simulate_paper_dsac`: the harness's `run::simulate`); ratio to the plain C \
                    loop (`sim/paper_dsac_c`).",
            ids: strings(&SIM_IDS),
            unit: "ns per step",
            per: &paper,
            base: Some((&sim_base, "× C")),
            ms: true,
        },
        Spec {
            group: "scaling",
            heading: "scaling",
            about: "The DSAC loop over N steps: a flat ns-per-step column means the cost is \
                    linear in the number of steps.",
            ids: SCALING_STEPS
                .iter()
                .map(|n| format!("paper_dsac/{n}"))
                .collect(),
            unit: "ns per step",
            per: &scaling_per,
            base: Some((&longest, "× longest run")),
            ms: true,
        },
        Spec {
            group: "plant",
            heading: "plant",
            about: "The generic serial chain (`chain_*`: CRBA, RNEA, forward dynamics, RK4) on \
                    the 7-joint Panda (`n7`), a spatial 3-joint arm and the paper's arm, the \
                    closed-form `two_link_rk4`, and the peers on the same Panda and ring of 1 024 \
                    states: ns per call.",
            ids: plant_ids,
            unit: "ns per call",
            per: &one,
            base: None,
            ms: false,
        },
        Spec {
            group: "joint_terms",
            heading: "joint_terms",
            about: "One RK4 step through `JointPlant` with each joint term; ratio to the same \
                    arm with none.",
            ids: joint_terms_ids(),
            unit: "ns per step",
            per: &one,
            base: Some((&no_terms, "× no terms")),
            ms: false,
        },
        Spec {
            group: "playground",
            heading: "playground",
            about: "What the browser playground does on a slider move, natively: the scenario \
                    edited, validated and run (`paper_run`: the three controllers; \
                    `dsac_gain_move`: DSAC only).",
            ids: strings(&["paper_run", "dsac_gain_move"]),
            unit: "ms per move",
            per: &ms,
            base: None,
            ms: false,
        },
    ];
    let mut out = Vec::new();
    for s in &specs {
        out.push(group_table(input, s));
        if s.group == "plant" {
            out.push(targets_table(input));
        }
    }
    out.push(tune_table(input));
    out
}

/// The whole page: the run's stamp, every table, the firmware's counts, the profiles' place.
pub(super) fn page(input: &Input<'_>) -> String {
    let s = input.stamp;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Performance\n\n\
         Generated by `cargo xtask bench --write` (xtask/src/bench.rs); do not edit by hand. \
         Every number on this page comes from one run:\n\n\
         - commit: {}\n- machine: {}\n- date: {}\n- command: `{}`\n- {}\n",
        s.commit, s.machine, s.date, s.command, s.rustc
    );
    let _ = writeln!(
        out,
        "Wall-clock times from criterion ({}), its slope or mean with the 95 % confidence \
         interval; ratios are taken within this run. `not run`: the id did not run in this run \
         (not in this mode, or not in this commit).{}\n",
        if input.quick {
            "`--quick`: a subset of the groups, criterion's quick mode"
        } else {
            "every group, the benches' own sample settings"
        },
        if input.peers {
            " The `native` columns: the same benches built with `RUSTFLAGS=\"-C \
             target-cpu=native\"` (and Pinocchio with `-march=native`)."
        } else {
            ""
        }
    );
    for n in input.notes {
        let _ = writeln!(out, "> {n}\n");
    }
    for t in tables(input) {
        let _ = writeln!(out, "{}", t.render(s));
    }
    match firmware_table(input.firmware) {
        Ok(t) => {
            let _ = writeln!(out, "{}", t.render(s));
        }
        Err(why) => {
            let _ = writeln!(
                out,
                "## firmware: instructions on the Cortex-M4F\n\n{}\n\nNo counts in this run: {why}\n",
                s.line()
            );
        }
    }
    let _ = writeln!(
        out,
        "## Profiles\n\n\
         Hand-maintained in [docs/profile.md](profile.md) (where the time goes, per function); \
         not regenerated by this command."
    );
    out
}

fn fmt_ns(ns: f64) -> String {
    if ns >= 100.0 {
        format!("{ns:.0}")
    } else {
        format!("{ns:.1}")
    }
}

/// `secs` since the Unix epoch as `YYYY-MM-DD HH:MM UTC` (the proleptic Gregorian calendar).
pub(super) fn utc(secs: u64) -> String {
    let days = secs / 86_400;
    let rem = secs % 86_400;
    // Howard Hinnant's days-to-civil, for days since 1970-01-01.
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1_460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02} UTC",
        rem / 3_600,
        rem % 3_600 / 60
    )
}

/// The machine from `lscpu`'s output: its model name and CPU count.
pub(super) fn machine(lscpu: &str) -> Option<String> {
    let value = |key: &str| {
        lscpu.lines().find_map(|l| {
            let (k, v) = l.split_once(':')?;
            (k.trim() == key).then(|| v.trim().to_string())
        })
    };
    let model = value("Model name")?;
    let cpus = value("CPU(s)")?;
    let mut s = format!("{model}, {cpus} CPUs");
    if let (Some(cores), Some(sockets), Some(threads)) = (
        value("Core(s) per socket"),
        value("Socket(s)"),
        value("Thread(s) per core"),
    ) {
        let _ = write!(
            s,
            " ({cores} cores per socket × {sockets} socket(s), {threads} thread(s) per core)"
        );
    }
    Some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An estimates.json as criterion 0.8 writes it (fields sorted, slope present).
    fn estimates(slope: Option<(f64, f64, f64)>, mean: (f64, f64, f64)) -> String {
        let est = |(p, l, u): (f64, f64, f64)| {
            format!(
                r#"{{"confidence_interval":{{"confidence_level":0.95,"lower_bound":{l},"upper_bound":{u}}},"point_estimate":{p},"standard_error":1.0}}"#
            )
        };
        let slope = slope.map_or_else(|| "null".to_string(), est);
        format!(
            r#"{{"mean":{},"median":{},"median_abs_dev":{},"slope":{slope},"std_dev":{}}}"#,
            est(mean),
            est((1.0, 0.5, 1.5)),
            est((0.1, 0.05, 0.15)),
            est((2.0, 1.0, 3.0))
        )
    }

    fn benchmark(full_id: &str, throughput: &str) -> String {
        let (group, function) = full_id.split_once('/').unwrap();
        format!(
            r#"{{"group_id":"{group}","function_id":"{function}","value_str":null,"throughput":{throughput},"full_id":"{full_id}","directory_name":"{full_id}","title":"{full_id}"}}"#
        )
    }

    #[test]
    fn takes_the_slope_when_there_is_one_else_the_mean() {
        let e = parse_estimates(&estimates(Some((5.9e1, 56.0, 63.0)), (60.0, 50.0, 70.0))).unwrap();
        assert_eq!(
            e,
            Estimate {
                point: 59.0,
                lower: 56.0,
                upper: 63.0
            }
        );
        let e = parse_estimates(&format!("\n {}\n", estimates(None, (59.65, 56.4, 63.1)))).unwrap();
        assert_eq!((e.point, e.lower, e.upper), (59.65, 56.4, 63.1));
    }

    #[test]
    fn rejects_what_is_not_an_estimate() {
        assert!(parse_estimates("[1, 2]").is_err());
        assert!(parse_estimates(r#"{"mean": {"point_estimate": 1.0}}"#).is_err());
        assert!(parse_estimates(r#"{"mean": "fast"}"#).is_err());
        assert!(parse_benchmark(r#"{"group_id": "step"}"#).is_err());
    }

    #[test]
    fn benchmark_json_gives_the_id_and_its_elements() {
        assert_eq!(
            parse_benchmark(&benchmark("step/dsac_c", "null")).unwrap(),
            ("step/dsac_c".to_string(), None)
        );
        assert_eq!(
            parse_benchmark(&benchmark(
                "tune/paper_dsac_evaluations/2",
                r#"{"Elements":8}"#
            ))
            .unwrap(),
            ("tune/paper_dsac_evaluations/2".to_string(), Some(8.0))
        );
    }

    /// A criterion directory with `ids` (full id, ns) written now.
    fn fixture(name: &str, ids: &[(&str, f64, &str)]) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("xtask-bench-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for (id, ns, throughput) in ids {
            let new = dir.join(id).join("new");
            std::fs::create_dir_all(&new).unwrap();
            std::fs::write(
                new.join("estimates.json"),
                estimates(Some((*ns, ns * 0.9, ns * 1.1)), (ns * 1.05, *ns, ns * 1.1)),
            )
            .unwrap();
            std::fs::write(new.join("benchmark.json"), benchmark(id, throughput)).unwrap();
        }
        dir
    }

    #[test]
    fn collects_only_what_this_run_wrote() {
        let dir = fixture(
            "collect",
            &[
                ("step/dsac_c", 66.0, "null"),
                ("scaling/paper_dsac/1000", 114_000.0, "null"),
            ],
        );
        let past = SystemTime::UNIX_EPOCH;
        let r = collect(&dir, past).unwrap();
        assert_eq!(r.len(), 2);
        assert_eq!(r["scaling/paper_dsac/1000"].estimate.point, 114_000.0);
        let future = SystemTime::now() + std::time::Duration::from_secs(3600);
        assert!(collect(&dir, future).unwrap().is_empty());
        std::fs::write(dir.join("step/dsac_c/new/estimates.json"), "{garbage").unwrap();
        let err = collect(&dir, past).unwrap_err();
        assert!(err.contains("dsac_c"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn stamp() -> Stamp {
        Stamp {
            commit: "abc1234 + local changes".into(),
            machine: "Test CPU, 2 CPUs".into(),
            date: "2026-12-18 00:00 UTC".into(),
            command: "cargo xtask bench --write".into(),
            rustc: "rustc 1.95.0".into(),
        }
    }

    fn results(ids: &[(&str, f64)]) -> Results {
        ids.iter()
            .map(|(id, ns)| {
                (
                    (*id).to_string(),
                    Measured {
                        estimate: Estimate {
                            point: *ns,
                            lower: ns * 0.9,
                            upper: ns * 1.1,
                        },
                        elements: id.starts_with("tune/").then_some(8.0),
                    },
                )
            })
            .collect()
    }

    fn table<'a>(tables: &'a [Table], heading: &str) -> &'a Table {
        tables.iter().find(|t| t.heading == heading).unwrap()
    }

    fn row<'a>(t: &'a Table, first: &str) -> &'a [String] {
        t.rows.iter().find(|r| r[0] == first).unwrap()
    }

    #[test]
    fn ratios_are_ours_over_theirs_in_the_same_run() {
        let r = results(&[
            ("step/dsac_f64", 33.0),
            ("step/dsac_c", 66.0),
            // 60 001 steps at 100 and 200 ns per step.
            ("sim/paper_dsac", 6_000_100.0),
            ("sim/paper_dsac_c", 12_000_200.0),
            ("sim/simulate_paper_dsac", 6_900_115.0),
            ("plant/two_link_rk4", 50.0),
            ("plant/chain_rk4_n2", 250.0),
            ("plant/chain_rk4_n7", 1_300.0),
            ("plant/chain_rnea_n7", 300.0),
            ("plant/dynibo_rnea_n7", 500.0),
            ("plant/chain_crba_n7", 300.0),
            ("plant/dynibo_crba_n7", 500.0),
            ("joint_terms/chain_n7_none", 1_000.0),
            ("joint_terms/chain_n7_stops", 1_250.0),
            ("tune/paper_dsac_evaluations/2", 40e6),
            ("playground/paper_run", 25e6),
        ]);
        let pin = PeerTimes {
            rnea: Some(200.0),
            crba: Some(1_000.0),
            fd: None,
            label: "pinocchio".into(),
        };
        let input = Input {
            results: &r,
            native: None,
            peers: true,
            pinocchio: Some(&pin),
            pinocchio_native: None,
            firmware: &Firmware::Missing("not asked".into()),
            stamp: &stamp(),
            notes: &[],
            quick: false,
        };
        let t = tables(&input);
        let step = table(&t, "step");
        assert_eq!(step.header[3], "× C");
        assert_eq!(
            row(step, "step/dsac_f64")[1..4],
            ["33.0", "29.7–36.3", "0.50"]
        );
        assert_eq!(row(step, "step/dmsac_f64")[1], "not run");
        // --peers adds the native columns, empty here.
        assert_eq!(row(step, "step/dsac_f64")[4..], ["not run", ""]);

        let sim = table(&t, "sim");
        assert_eq!(
            row(sim, "sim/paper_dsac")[1..5],
            ["100", "90.0–110", "0.50", "6.00"]
        );

        let plant = table(&t, "plant");
        assert_eq!(row(plant, "plant/pinocchio_rnea_n7")[1..3], ["200", "—"]);
        assert_eq!(row(plant, "plant/pinocchio_fd_n7")[1], "not run");

        let targets = table(&t, "plant: ratios and targets");
        assert_eq!(
            row(targets, "plant/chain_rnea_n7 / dynibo_rnea_n7")[1..4],
            ["0.60×", "", ""]
        );
        assert_eq!(
            row(targets, "plant/chain_rnea_n7 / pinocchio_rnea_n7")[1],
            "1.50×"
        );
        // The best peer of RNEA is Pinocchio (200 ns): 300 / 200 misses 0.5×.
        assert_eq!(
            row(targets, "plant/chain_rnea_n7 / best peer")[1..4],
            ["1.50×", "not met", "≤ 0.5×"]
        );
        // CRBA's best peer is dynibo (500 ns): 300 / 500 = 0.6, still over 0.5.
        assert_eq!(row(targets, "plant/chain_crba_n7 / best peer")[1], "0.60×");
        assert_eq!(row(targets, "plant/chain_fd_n7 / best peer")[1], "not run");
        assert_eq!(
            row(targets, "plant/chain_rk4_n7 / plant/two_link_rk4")[1..4],
            ["26.00×", "not met", "≤ 25×"]
        );
        assert_eq!(
            row(targets, "plant/chain_rk4_n2 / plant/two_link_rk4")[1..4],
            ["5.00×", "not met", "≤ 4×"]
        );
        assert_eq!(
            row(targets, "sim/simulate_paper_dsac / sim/paper_dsac")[1..4],
            ["1.15×", "met", "≤ 1.2×"]
        );

        let jt = table(&t, "joint_terms");
        assert_eq!(row(jt, "joint_terms/chain_n7_stops")[3], "1.25");
        assert_eq!(row(jt, "joint_terms/two_link_stops")[1], "not run");

        // 8 evaluations in 40 ms: 200 per second, 100 per thread on 2 threads.
        let tune = table(&t, "tune");
        assert_eq!(
            row(tune, "tune/paper_dsac_evaluations/2")[1..5],
            ["40.0", "200", "182–222", "100"]
        );
        assert_eq!(
            row(table(&t, "playground"), "playground/paper_run")[1],
            "25.0"
        );
    }

    #[test]
    fn without_peers_there_are_no_native_columns_and_ids_that_ran_are_added() {
        let r = results(&[
            ("plant/chain_rk4_n7", 1_300.0),
            ("plant/chain_aba_n7", 400.0),
        ]);
        let input = Input {
            results: &r,
            native: None,
            peers: false,
            pinocchio: None,
            pinocchio_native: None,
            firmware: &Firmware::Missing("not asked".into()),
            stamp: &stamp(),
            notes: &[],
            quick: true,
        };
        let t = tables(&input);
        let plant = table(&t, "plant");
        assert_eq!(plant.header, ["id", "ns per call", "95 % CI"]);
        assert!(plant.rows.iter().all(|r| !r[0].contains("pinocchio")));
        assert_eq!(plant.rows.last().unwrap()[0], "plant/chain_aba_n7");
        let targets = table(&t, "plant: ratios and targets");
        assert_eq!(targets.header.len(), 4);
        assert!(targets.rows.iter().all(|r| !r[0].contains("pinocchio")));
    }

    #[test]
    fn native_ratios_are_taken_within_the_native_run() {
        let r = results(&[("step/dsac_f64", 60.0), ("step/dsac_c", 60.0)]);
        let n = results(&[("step/dsac_f64", 30.0), ("step/dsac_c", 40.0)]);
        let input = Input {
            results: &r,
            native: Some(&n),
            peers: true,
            pinocchio: None,
            pinocchio_native: None,
            firmware: &Firmware::Missing("not asked".into()),
            stamp: &stamp(),
            notes: &[],
            quick: false,
        };
        let t = tables(&input);
        let step = table(&t, "step");
        assert_eq!(row(step, "step/dsac_f64")[3..], ["1.00", "30.0", "0.75"]);
    }

    #[test]
    fn the_page_stamps_every_table_and_keeps_the_profiles_place() {
        let r = results(&[("step/dsac_c", 66.0)]);
        let fw = Firmware::Output(
            "insns_per_systick_tick 40.00\ninsns_per_step dsac_f32 565\ninsns_budget dsac_f32 600\n\
             within_budget dsac_f32 ok\ninsns_per_step rk4_f32 414\ninsns_per_call sincos_f32 52\n"
                .into(),
        );
        let s = stamp();
        let input = Input {
            results: &r,
            native: None,
            peers: false,
            pinocchio: None,
            pinocchio_native: None,
            firmware: &fw,
            stamp: &s,
            notes: &["pip is not available: no Pinocchio column".to_string()],
            quick: false,
        };
        let page = page(&input);
        let headings = page.lines().filter(|l| l.starts_with("## ")).count();
        // Every table's heading but the hand-maintained profiles' is followed by the stamp.
        assert_eq!(page.matches(&s.line()).count(), headings - 1);
        assert!(page.contains("## Profiles\n\nHand-maintained in [docs/profile.md](profile.md)"));
        assert!(page.contains("> pip is not available"));
        assert!(page.contains("| dsac_f32 | step | 565 | 600 |"));
        assert!(page.contains("| rk4_f32 | step | 414 |  |"));
        assert!(page.contains("| sincos_f32 | call | 52 |  |"));
        assert!(page.contains("|  | systick tick | 40.00 |  |"));
        assert!(page.contains("| step/dsac_c | 66.0 | 59.4–72.6 | 1.00 |"));
        assert!(page.contains("|---|---:|---:|---:|\n"));

        let missing = Input {
            firmware: &Firmware::Missing("cargo xtask fw failed".into()),
            ..input
        };
        assert!(page_has(
            &missing,
            "No counts in this run: cargo xtask fw failed"
        ));
    }

    fn page_has(input: &Input<'_>, s: &str) -> bool {
        page(input).contains(s)
    }

    #[test]
    fn dates_are_utc_civil_dates() {
        assert_eq!(utc(0), "1970-01-01 00:00 UTC");
        // `date -u -d @951782400`: the leap day of 2000.
        assert_eq!(utc(951_782_400), "2000-02-29 00:00 UTC");
        assert_eq!(utc(1_797_552_000 + 3_599), "2026-12-18 00:59 UTC");
    }

    #[test]
    fn the_machine_is_lscpus_model_and_cpus() {
        let lscpu = "Architecture:            x86_64\n\
                     CPU(s):                  2\n\
                     On-line CPU(s) list:     0,1\n\
                     Vendor ID:               GenuineIntel\n\
                     Model name:            Intel(R) Xeon(R) Processor\n\
                     Thread(s) per core:  1\n\
                     Core(s) per socket:  2\n\
                     Socket(s):           1\n\
                     NUMA node0 CPU(s):   0,1\n";
        assert_eq!(
            machine(lscpu).unwrap(),
            "Intel(R) Xeon(R) Processor, 2 CPUs (2 cores per socket × 1 socket(s), 1 thread(s) \
             per core)"
        );
        assert_eq!(machine("CPU(s): 4\n"), None);
    }
}
