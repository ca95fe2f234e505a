//! `[tune]`: what `sac-sim tune` searches — which keys of the tuned controller's section move, how
//! far, and the objective that scores a run — validated into a [`TuneSpec`].
//!
//! Every key is optional; without the section the tuner moves the controller's adaptation
//! weights (its γ, or the fuzzy h_i) over the default range, scoring the RMS position error.
//! `sac-sim` without `tune` accepts the section and ignores it.
//!
//! A parameter is searched in log space, as a factor on the file's values: the start (factor 1)
//! is the file itself. With `tie_axes` (the default) one factor scales every position channel of
//! a key and one every velocity channel, keeping the file's ratios between axes; without it each
//! of the 2P channels has its own factor.

use serde::{Deserialize, Serialize};

use super::controllers::ControllerSection;
use super::{Bounds, ScenarioError, Source};
use crate::limits::{MAX_FACTOR, MAX_ROBUST_RUNS, MAX_TUNE_BUDGET};
use crate::source::Fixed;

/// The default of `[tune] range`: a factor of 100 either way.
pub const DEFAULT_RANGE: [f64; 2] = [1e-2, 1e2];
/// The default of `[tune] budget`.
pub const DEFAULT_BUDGET: u32 = 400;

/// `[tune]`
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TuneSection {
    /// Keys of the controller's section that move (default: its adaptation weights).
    pub parameters: Option<Vec<String>>,
    /// One factor per group of like channels (positions / velocities) of a key (default true).
    pub tie_axes: Option<bool>,
    /// `[low, high]` factors around the file's values, 0 < low ≤ 1 ≤ high, low < high.
    pub range: Option<Fixed<2>>,
    /// The weights of the score (default `{ rms_error = 1.0 }`).
    pub objective: Option<ObjectiveSection>,
    /// > 0: score each candidate on that many `[campaign]` draws (default 0).
    pub robust_runs: Option<u32>,
    /// Candidates evaluated, the file's own values first (default 400).
    pub budget: Option<u32>,
    /// Particles of the swarm (default: 2 per dimension plus 8, within 10 to 40, at most the
    /// budget).
    pub particles: Option<u32>,
}

/// `[tune] objective`: the weights of a weighted sum of a run's metrics (each ≥ 0, not all 0).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSection {
    /// RMS of |p − p_d| \[m\].
    pub rms_error: Option<f64>,
    /// max |p − p_d| \[m\].
    pub max_error: Option<f64>,
    /// RMS of |p − p_m|, the error against the reference model \[m\].
    pub rms_model_error: Option<f64>,
    /// RMS over the first three corners of (overshoot − target) \[m\] (a square path only).
    pub overshoot: Option<f64>,
    /// The corner overshoot aimed at: one value for all three corners or one per corner \[m\]
    /// (default 0).
    pub overshoot_target: Option<Target>,
    /// The largest |τ_i| of any joint \[N·m\].
    pub peak_torque: Option<f64>,
}

/// A target overshoot: one for every corner, or one per corner.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Target {
    /// The same at all three corners.
    All(f64),
    /// Corners 1, 2, 3.
    Each(Fixed<3>),
}

/// The validated objective: score = Σ weight · term (docs/model.md §7–8 define the metrics);
/// `tune.json` writes it with the keys of `[tune] objective`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Objective {
    /// Weight of the RMS position error.
    pub rms_error: f64,
    /// Weight of the largest position error.
    pub max_error: f64,
    /// Weight of the RMS error against the reference model.
    pub rms_model_error: f64,
    /// Weight of the overshoot term.
    pub overshoot: f64,
    /// The overshoot aimed at, per corner \[m\].
    pub overshoot_target: [f64; 3],
    /// Weight of the peak torque.
    pub peak_torque: f64,
}

/// Which values of a key one searched factor scales.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Elements {
    /// Every value (a key of one number).
    All,
    /// The position channels, `0..P`.
    Positions,
    /// The velocity channels, `P..2P`.
    Velocities,
    /// One channel.
    One(usize),
}

/// One dimension of the search: a factor on some values of one key.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// The key in the controller's section.
    pub key: &'static str,
    /// The values of the key it scales.
    pub elements: Elements,
}

impl Parameter {
    /// The indices into the key's values that this factor scales, for 2P channels (`len` values).
    pub fn indices(&self, len: usize) -> core::ops::Range<usize> {
        let p = len / 2;
        match self.elements {
            Elements::All => 0..len,
            Elements::Positions => 0..p,
            Elements::Velocities => p..len,
            Elements::One(i) => i..(i + 1).min(len),
        }
    }

    /// Its name in outputs: `gamma_pe`, `gamma_pe.positions`, `gamma_pe[3]` (1-based channel).
    pub fn label(&self) -> String {
        match self.elements {
            Elements::All => self.key.to_string(),
            Elements::Positions => format!("{}.positions", self.key),
            Elements::Velocities => format!("{}.velocities", self.key),
            Elements::One(i) => format!("{}[{}]", self.key, i + 1),
        }
    }
}

/// The validated `[tune]` section for one controller.
#[derive(Clone, Debug, PartialEq)]
pub struct TuneSpec {
    /// The dimensions of the search, in order.
    pub parameters: Vec<Parameter>,
    /// The factors `[low, high]` around the file's values.
    pub range: [f64; 2],
    /// The score of a run.
    pub objective: Objective,
    /// `[campaign]` draws per candidate (0: the scenario's own run).
    pub robust_runs: u32,
    /// Candidates to evaluate.
    pub budget: u32,
    /// Particles of the swarm.
    pub particles: u32,
}

impl TuneSection {
    /// The spec for tuning `section` of a scenario whose path has (or has not) corners and which
    /// has (or has not) a `[campaign]`, with `budget` (the command line's) in place of the
    /// file's if given; errors name the `[tune]` key.
    pub fn validate(
        &self,
        src: &Source,
        section: &ControllerSection,
        has_corners: bool,
        has_campaign: bool,
        budget: Option<u32>,
    ) -> Result<TuneSpec, ScenarioError> {
        let sec = "tune";
        let name = section.name();
        let keys: Vec<&'static str> = match &self.parameters {
            None => section.weight_keys().to_vec(),
            Some(list) => {
                if list.is_empty() {
                    return Err(src.error(sec, "parameters", "is empty: name at least one key"));
                }
                let mut keys: Vec<&'static str> = Vec::with_capacity(list.len());
                for p in list {
                    let key = section
                        .numeric_keys()
                        .iter()
                        .find(|k| **k == p.as_str())
                        .ok_or_else(|| {
                            src.error(
                                sec,
                                "parameters",
                                format!(
                                    "`{p}` is not a number key of [{name}] (tunable: {})",
                                    section.numeric_keys().join(", ")
                                ),
                            )
                        })?;
                    if keys.contains(key) {
                        return Err(src.error(sec, "parameters", format!("`{p}` is listed twice")));
                    }
                    keys.push(key);
                }
                keys
            }
        };
        let tie = self.tie_axes.unwrap_or(true);
        let mut parameters = Vec::new();
        for key in keys {
            let values = section.values(key).unwrap_or_default();
            let groups: Vec<Elements> = if values.len() == 1 {
                vec![Elements::All]
            } else if tie {
                vec![Elements::Positions, Elements::Velocities]
            } else {
                (0..values.len()).map(Elements::One).collect()
            };
            for elements in groups {
                let parameter = Parameter { key, elements };
                let moved = values.get(parameter.indices(values.len())).unwrap_or(&[]);
                if moved.iter().all(|v| *v == 0.0) {
                    return Err(src.error(
                        sec,
                        "parameters",
                        format!(
                            "[{name}] {} is 0 (or absent): a factor cannot move it; give it a starting value",
                            parameter.label()
                        ),
                    ));
                }
                parameters.push(parameter);
            }
        }

        let [lo, hi] = self.range.map_or(DEFAULT_RANGE, |r| r.0);
        Bounds::closed(1.0 / MAX_FACTOR, MAX_FACTOR, "").check(src, sec, "range", &[lo, hi])?;
        if !(lo < hi && lo <= 1.0 && hi >= 1.0) {
            return Err(src.error(
                sec,
                "range",
                format!(
                    "must be factors [low, high] around the file's values with low ≤ 1 ≤ high and low < high (got [{lo}, {hi}])"
                ),
            ));
        }

        let objective = self
            .objective
            .unwrap_or_default()
            .validate(src, has_corners)?;

        let robust_runs = self.robust_runs.unwrap_or(0);
        if robust_runs > MAX_ROBUST_RUNS {
            return Err(src.error(
                sec,
                "robust_runs",
                format!("must be at most {MAX_ROBUST_RUNS} (got {robust_runs})"),
            ));
        }
        if robust_runs > 0 && !has_campaign {
            return Err(src.error(
                sec,
                "robust_runs",
                "needs a [campaign] section: the draws each candidate is scored on come from it",
            ));
        }
        let budget = match budget {
            Some(b) => b,
            None => {
                let b = self.budget.unwrap_or(DEFAULT_BUDGET);
                check_count(src, "budget", b)?;
                b
            }
        };
        let dims = parameters.len() as u32;
        let particles = match self.particles {
            Some(n) => {
                check_count(src, "particles", n)?;
                n
            }
            None => (2 * dims + 8).clamp(10, 40),
        };
        Ok(TuneSpec {
            parameters,
            range: [lo, hi],
            objective,
            robust_runs,
            budget,
            particles: particles.min(budget),
        })
    }
}

/// A count of at least 1 and at most [`MAX_TUNE_BUDGET`].
fn check_count(src: &Source, key: &str, n: u32) -> Result<(), ScenarioError> {
    if (1..=MAX_TUNE_BUDGET).contains(&n) {
        Ok(())
    } else {
        Err(src.error(
            "tune",
            key,
            format!("must be a whole number from 1 to {MAX_TUNE_BUDGET} (got {n})"),
        ))
    }
}

impl ObjectiveSection {
    fn validate(&self, src: &Source, has_corners: bool) -> Result<Objective, ScenarioError> {
        let bad = |message: String| src.error("tune", "objective", message);
        let named = [
            ("rms_error", self.rms_error),
            ("max_error", self.max_error),
            ("rms_model_error", self.rms_model_error),
            ("overshoot", self.overshoot),
            ("peak_torque", self.peak_torque),
        ];
        for (name, w) in named {
            if let Some(w) = w.filter(|w| !(w.is_finite() && *w >= 0.0 && *w <= MAX_FACTOR)) {
                return Err(bad(format!(
                    "{name} = {w}: a weight must be finite and in [0, {MAX_FACTOR:e}]"
                )));
            }
        }
        let weight = |w: Option<f64>| w.unwrap_or(0.0);
        let objective = if named.iter().all(|(_, w)| w.is_none()) {
            Objective {
                rms_error: 1.0,
                ..Objective::zero()
            }
        } else {
            Objective {
                rms_error: weight(self.rms_error),
                max_error: weight(self.max_error),
                rms_model_error: weight(self.rms_model_error),
                overshoot: weight(self.overshoot),
                overshoot_target: [0.0; 3],
                peak_torque: weight(self.peak_torque),
            }
        };
        if objective.weights().iter().all(|w| *w == 0.0) {
            return Err(bad(
                "every weight is 0: give at least one metric a positive weight".into(),
            ));
        }
        let target = match self.overshoot_target {
            None => [0.0; 3],
            Some(Target::All(t)) => [t; 3],
            Some(Target::Each(Fixed(t))) => t,
        };
        if let Some(t) = target
            .iter()
            .find(|t| !(t.is_finite() && **t >= 0.0 && **t <= 1e3))
        {
            return Err(bad(format!(
                "overshoot_target {t}: an overshoot must be finite and in [0, 1000] m"
            )));
        }
        if self.overshoot_target.is_some() && objective.overshoot == 0.0 {
            return Err(bad(
                "overshoot_target is given but the overshoot weight is 0: give `overshoot` a weight"
                    .into(),
            ));
        }
        if objective.overshoot > 0.0 && !has_corners {
            return Err(bad(
                "overshoot is measured at the corners of a square path; this path has none".into(),
            ));
        }
        Ok(Objective {
            overshoot_target: target,
            ..objective
        })
    }
}

impl Objective {
    fn zero() -> Self {
        Objective {
            rms_error: 0.0,
            max_error: 0.0,
            rms_model_error: 0.0,
            overshoot: 0.0,
            overshoot_target: [0.0; 3],
            peak_torque: 0.0,
        }
    }

    /// The weights in the order of [`ObjectiveSection`]'s keys.
    pub fn weights(&self) -> [f64; 5] {
        [
            self.rms_error,
            self.max_error,
            self.rms_model_error,
            self.overshoot,
            self.peak_torque,
        ]
    }
}
