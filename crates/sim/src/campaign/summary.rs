//! A campaign's summary, computed as its records stream past: nearest-rank percentiles, counts
//! and the worst run of each controller, for `campaign.json`, the table and the figure.
//!
//! Percentiles are nearest-rank: P_p of n sorted values is the value of rank ⌈p n / 100⌉. A
//! run whose metric is not finite (a diverged run) ranks above every finite one; such a
//! percentile is `null`.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

use super::{CampaignMeta, RunRecord, finite};
use crate::run::ControllerName;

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
        Self::of_sorted(&sorted)
    }

    /// Of values already sorted by `total_cmp`, non-finite ones as +∞.
    pub fn of_sorted(sorted: &[f64]) -> Self {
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

/// One controller's running tally.
#[derive(Clone, Debug, Default)]
struct Tally {
    runs: u64,
    bounded: u64,
    runs_with_faults: u64,
    rms: Vec<f64>,
    overshoot: Vec<f64>,
    max_error: Vec<f64>,
    worst: Option<(u64, u64, f64)>,
}

/// The summary of a campaign, fed one record at a time in index order.
#[derive(Clone, Debug)]
pub struct SummaryBuilder {
    meta: CampaignMeta,
    tallies: Vec<Tally>,
}

/// The sorted values of one metric of one controller (non-finite as +∞), for figures.
#[derive(Clone, Debug)]
pub struct SortedMetric {
    /// The controller.
    pub controller: String,
    /// Its values, sorted.
    pub values: Vec<f64>,
}

impl SummaryBuilder {
    /// No records yet.
    pub fn new(meta: &CampaignMeta) -> Self {
        Self {
            meta: meta.clone(),
            tallies: vec![Tally::default(); meta.controllers.len()],
        }
    }

    /// Adds one run (its results in the campaign's controller order).
    pub fn push(&mut self, record: &RunRecord) {
        let none = f64::INFINITY;
        for (t, c) in self.tallies.iter_mut().zip(&record.results) {
            t.runs += 1;
            t.bounded += u64::from(c.bounded);
            t.runs_with_faults += u64::from(c.fault_steps > 0);
            t.rms.push(c.rms_error_m.unwrap_or(none));
            t.overshoot.push(c.max_overshoot_m.unwrap_or(none));
            t.max_error.push(c.max_error_m.unwrap_or(none));
            // The worst: the largest RMS error, a non-finite one the worst; ties keep the first.
            let key = c.rms_error_m.unwrap_or(none);
            if t.worst.is_none_or(|(_, _, w)| key.total_cmp(&w).is_gt()) {
                t.worst = Some((record.index, record.seed, key));
            }
        }
    }

    /// Sorts the values and computes the summary; also returns the sorted RMS errors and largest
    /// overshoots of each controller (for the figure).
    pub fn finish(mut self) -> (CampaignSummary, [Vec<SortedMetric>; 2]) {
        let mut results = BTreeMap::new();
        let mut rms_curves = Vec::new();
        let mut overshoot_curves = Vec::new();
        for (name, t) in self.meta.controllers.iter().zip(&mut self.tallies) {
            for v in [&mut t.rms, &mut t.overshoot, &mut t.max_error] {
                v.sort_by(f64::total_cmp);
            }
            let worst = t.worst.map_or(
                Worst {
                    run: 0,
                    seed: 0,
                    rms_error_m: None,
                },
                |(run, seed, rms)| Worst {
                    run,
                    seed,
                    rms_error_m: finite(rms),
                },
            );
            results.insert(
                name.clone(),
                ControllerSummary {
                    runs: t.runs,
                    bounded: t.bounded,
                    rms_error_m: Distribution::of_sorted(&t.rms),
                    max_overshoot_m: Distribution::of_sorted(&t.overshoot),
                    max_error_m: Distribution::of_sorted(&t.max_error),
                    runs_with_faults: t.runs_with_faults,
                    worst,
                },
            );
            rms_curves.push(SortedMetric {
                controller: name.clone(),
                values: std::mem::take(&mut t.rms),
            });
            overshoot_curves.push(SortedMetric {
                controller: name.clone(),
                values: std::mem::take(&mut t.overshoot),
            });
        }
        let summary = CampaignSummary {
            replay: format!(
                "sac-sim --scenario <{}.toml> --replay-seed <worst.seed>",
                self.meta.scenario
            ),
            meta: self.meta,
            results,
        };
        (summary, [rms_curves, overshoot_curves])
    }
}

/// The summary of `records` (in index order) at once.
pub fn summarize(meta: &CampaignMeta, records: &[RunRecord]) -> CampaignSummary {
    let mut b = SummaryBuilder::new(meta);
    for r in records {
        b.push(r);
    }
    b.finish().0
}

/// The columns of `runs.csv` every campaign has.
pub const RUNS_CSV_HEADER: &str =
    "run,seed,controller,rms_error_m,max_overshoot_m,max_error_m,bounded,fault_steps,diverged_at_s";

/// The header of `runs.csv`: [`RUNS_CSV_HEADER`], then one column per board draw of the
/// campaign.
pub fn runs_csv_header(meta: &CampaignMeta) -> String {
    let mut s = RUNS_CSV_HEADER.to_string();
    for c in &meta.board_columns {
        s.push(',');
        s.push_str(c);
    }
    s
}

/// The lines of `runs.csv` for one record (one per controller, each ending in a newline).
pub fn runs_csv_lines(meta: &CampaignMeta, r: &RunRecord) -> String {
    let cell = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    let board: String = r.board.iter().map(|v| format!(",{v}")).collect();
    let mut s = String::new();
    for (c, name) in r.results.iter().zip(&meta.controllers) {
        let _ = writeln!(
            s,
            "{},{},{name},{},{},{},{},{},{}{board}",
            r.index,
            r.seed,
            cell(c.rms_error_m),
            cell(c.max_overshoot_m),
            cell(c.max_error_m),
            c.bounded,
            c.fault_steps,
            cell(c.diverged_at_s)
        );
    }
    s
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

#[cfg(test)]
mod tests {
    use super::*;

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
