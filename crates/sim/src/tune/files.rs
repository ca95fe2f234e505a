//! What `sac-sim tune` writes: `tune.json` (the search and its result), `tuned.toml` (the
//! scenario with the tuned values written in) and, through [`crate::plot`], its two figures.

use std::path::Path;

use serde::Serialize;
use toml_edit::{Item, Value};

use crate::metrics::Metrics;
use crate::scenario::LoadedScenario;
use crate::scenario::controllers::ControllerSection;
use crate::scenario::edit::ScenarioEdit;
use crate::scenario::tune::{Objective, TuneSpec};

use super::search::Swarm;

/// `tune.json`. It holds no timing or thread count: the same scenario and seed give the same
/// file, byte for byte.
#[derive(Clone, Debug, Serialize)]
pub struct TuneReport {
    /// The scenario's file stem.
    pub scenario: String,
    /// FNV-1a 64 of the scenario file's text, as 16 hex digits.
    pub scenario_hash: String,
    /// The tuned controller.
    pub controller: String,
    /// The tuning seed.
    pub seed: u64,
    /// How the search ran.
    pub search: SearchReport,
    /// The weights of the score.
    pub objective: Objective,
    /// Each searched factor, its values at the start and at the best.
    pub parameters: Vec<ParameterReport>,
    /// The file's own values (evaluation 0).
    pub start: CandidateReport,
    /// The lowest score found.
    pub best: CandidateReport,
    /// Every evaluation's score in order (`null`: +∞, a failed candidate).
    pub scores: Vec<Option<f64>>,
}

/// How the search ran.
#[derive(Clone, Debug, Serialize)]
pub struct SearchReport {
    /// The optimiser.
    pub method: &'static str,
    /// Particles of the swarm.
    pub particles: usize,
    /// Generations of the swarm (the first holds the start).
    pub generations: usize,
    /// The most evaluations left for the Nelder–Mead polish (0: none).
    pub polish: usize,
    /// Candidates evaluated, at most the budget (the polish stops early on a flat simplex).
    pub evaluations: usize,
    /// The budget asked for.
    pub budget: usize,
    /// The factors `[low, high]` searched around the file's values.
    pub range: [f64; 2],
    /// Campaign draws each candidate ran on (0: the scenario's own run).
    pub robust_runs: u32,
}

/// One searched factor.
#[derive(Clone, Debug, Serialize)]
pub struct ParameterReport {
    /// `key`, `key.positions`, `key.velocities` or `key[i]`.
    pub name: String,
    /// The factor on the file's values at the best.
    pub factor: f64,
    /// The values it scales, as the file has them.
    pub start: Vec<f64>,
    /// The same values at the best.
    pub best: Vec<f64>,
}

/// A candidate's result.
#[derive(Clone, Debug, Serialize)]
pub struct CandidateReport {
    /// Its evaluation index.
    pub evaluation: usize,
    /// Its score (`null`: +∞).
    pub score: Option<f64>,
    /// Its metrics in the scenario's own run: what `sac-sim --scenario tuned.toml` writes in
    /// `metrics.json`.
    pub metrics: Metrics,
    /// With `robust_runs`: the P95 of the RMS error over the draws (`null`: a draw failed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robust_p95_rms_error_m: Option<Option<f64>>,
}

impl TuneReport {
    /// The search part of the report, for a search that made `evaluations`.
    pub fn search(swarm: &Swarm, spec: &TuneSpec, evaluations: usize) -> SearchReport {
        SearchReport {
            method: "particle swarm, then Nelder-Mead from its best (argmin 0.11), in log10 of the factors",
            particles: swarm.particles,
            generations: swarm.generations(),
            polish: swarm.polish(),
            evaluations,
            budget: swarm.budget,
            range: spec.range,
            robust_runs: spec.robust_runs,
        }
    }

    /// The JSON text, ending in a newline.
    pub fn to_json(&self) -> Result<String, crate::Error> {
        let mut text =
            serde_json::to_string_pretty(self).map_err(|e| crate::Error::write("tune.json", e))?;
        text.push('\n');
        Ok(text)
    }
}

/// The parameters' reports: each factor with the values it scales in `start` and in `best`.
pub fn parameter_reports(
    spec: &TuneSpec,
    point: &[f64],
    start: &ControllerSection,
    best: &ControllerSection,
) -> Vec<ParameterReport> {
    spec.parameters
        .iter()
        .zip(point)
        .map(|(p, x)| {
            let pick = |s: &ControllerSection| {
                let v = s.values(p.key).unwrap_or_default();
                v.get(p.indices(v.len())).unwrap_or(&[]).to_vec()
            };
            ParameterReport {
                name: p.label(),
                factor: 10f64.powf(*x),
                start: pick(start),
                best: pick(best),
            }
        })
        .collect()
}

/// The scenario's text with `section`'s `keys` set to its values — comments, order and layout
/// kept, each value's trailing comment too — a relative `[plant] urdf` made absolute (the file
/// is written elsewhere), and `note` as comment lines on top.
pub fn tuned_toml(
    scenario: &LoadedScenario,
    section: &ControllerSection,
    keys: &[&str],
    note: &str,
) -> Result<String, crate::Error> {
    let file = scenario.file();
    let mut edit = ScenarioEdit::new(&scenario.source)?;
    edit.set_section(section, keys)?;
    let urdf = edit
        .doc_mut()
        .get_mut("plant")
        .and_then(|p| p.get_mut("urdf"))
        .and_then(Item::as_value_mut);
    let relative = |u: &Value| {
        u.as_str()
            .filter(|p| Path::new(p).is_relative())
            .map(String::from)
    };
    if let Some((urdf, path)) = urdf.and_then(|u| relative(u).map(|p| (u, p))) {
        let beside = Path::new(file).parent().unwrap_or(Path::new("")).join(path);
        let absolute = std::path::absolute(&beside)
            .map_err(|e| crate::Error::io("cannot resolve", &beside, e))?;
        let mut new = Value::from(absolute.display().to_string());
        *new.decor_mut() = urdf.decor().clone();
        *urdf = new;
    }
    let header: String = note.lines().map(|l| format!("# {l}\n")).collect();
    Ok(format!("{header}{}", edit.text()))
}
