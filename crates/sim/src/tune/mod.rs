//! Gain tuning (`sac-sim tune`): a controller's keys searched for the lowest score of the
//! scenario's closed loop.
//!
//! SAC leaves its many weights to the designer (docs/model.md §5–6 has nine 2P-element diagonals
//! for DSAC). The tuner searches them as factors on the scenario file's values, in log space
//! ([`crate::scenario::tune`] says which keys and how far), with a particle swarm ([`search`]);
//! each candidate is one closed-loop run of the whole scenario — or, with `robust_runs`, one run
//! on each of that many `[campaign]` draws, scored by the P95 — and a candidate that fails
//! (diverges, or cannot be built or run) scores +∞ while the search goes on.
//!
//! Candidates of a generation run in parallel on `jobs` threads; the result depends on the seed
//! only ([`search`]). [`files`] writes what it found.

pub mod files;
pub mod search;

use indicatif::ProgressBar;
use rayon::prelude::*;

use crate::arm::SimArm;
use crate::campaign::summary::Distribution;
use crate::conditions::FaultPlan;
use crate::metrics::Metrics;
use crate::output::interrupt::{self, Watch};
use crate::run::{ControllerName, Run, RunOptions, simulate};
use crate::scenario::controllers::{ControllerSection, TrackingContext};
use crate::scenario::tune::{Objective, TuneSpec};
use crate::scenario::{LoadedScenario, Prepared};

use self::search::{Evaluation, Swarm};

/// The score of one run's metrics: Σ weight · term, +∞ for a run that diverged or has a
/// non-finite term. The overshoot term is the RMS over the first three corners of
/// (overshoot − target).
pub fn score(objective: &Objective, m: &Metrics) -> f64 {
    if m.diverged_at_s.is_some() {
        return f64::INFINITY;
    }
    let overshoot = match (objective.overshoot > 0.0, m.overshoot_m) {
        (false, _) => 0.0,
        (true, None) => f64::INFINITY,
        (true, Some(o)) => {
            let sq: f64 = o
                .iter()
                .zip(objective.overshoot_target)
                .map(|(o, t)| (o - t) * (o - t))
                .sum();
            (sq / 3.0).sqrt()
        }
    };
    let peak = m.max_peak_torque_nm();
    let terms = [
        (objective.rms_error, m.rms_error_m),
        (objective.max_error, m.max_error_m),
        (objective.rms_model_error, m.rms_model_error_m),
        (objective.overshoot, overshoot),
        (objective.peak_torque, peak),
    ];
    let total: f64 = terms
        .iter()
        .filter(|(w, _)| *w > 0.0)
        .map(|(w, v)| w * v)
        .sum();
    if total.is_finite() {
        total
    } else {
        f64::INFINITY
    }
}

/// The score of a candidate over several conditions: +∞ if any run failed, else the P95
/// (nearest rank) of the runs' scores; the one score when there is one condition.
pub fn aggregate(scores: &[f64]) -> f64 {
    if scores.iter().any(|s| !s.is_finite()) {
        return f64::INFINITY;
    }
    Distribution::of(&scores.iter().map(|s| Some(*s)).collect::<Vec<_>>())
        .p95
        .unwrap_or(f64::INFINITY)
}

/// A tuning problem: one controller of a prepared scenario, the search space and the
/// conditions every candidate runs under.
pub struct Tuning<'a, A: SimArm<N, P>, const N: usize, const P: usize> {
    prepared: &'a Prepared<A, N, P>,
    context: TrackingContext<'a, N>,
    name: ControllerName,
    start: ControllerSection,
    spec: TuneSpec,
    conditions: Vec<Option<FaultPlan<A, N>>>,
}

/// What a candidate gives under every condition.
#[derive(Clone, Debug)]
pub struct Assessment {
    /// The candidate's score ([`aggregate`] of the runs').
    pub score: f64,
    /// Each condition's metrics (`None`: the run could not be built or run).
    pub metrics: Vec<Option<Metrics>>,
}

impl Assessment {
    /// The P95 (nearest rank) of the conditions' RMS errors; `None` when one is not finite.
    pub fn p95_rms_error_m(&self) -> Option<f64> {
        let rms: Vec<Option<f64>> = self
            .metrics
            .iter()
            .map(|m| {
                m.filter(|m| m.diverged_at_s.is_none())
                    .map(|m| m.rms_error_m)
            })
            .collect();
        Distribution::of(&rms).p95
    }
}

impl<'a, A: SimArm<N, P>, const N: usize, const P: usize> Tuning<'a, A, N, P> {
    /// Tuning controller `name` of `scenario` (prepared as `prepared`) as `spec` says, every
    /// candidate run under each of `conditions` (the scenario's own `[faults]`, or campaign
    /// draws).
    pub fn new(
        scenario: &'a LoadedScenario,
        prepared: &'a Prepared<A, N, P>,
        name: ControllerName,
        spec: TuneSpec,
        conditions: Vec<Option<FaultPlan<A, N>>>,
    ) -> Result<Self, crate::Error> {
        let start = scenario.section(name.as_str()).ok_or_else(|| {
            crate::Error::Tune(format!(
                "scenario {} has no [{name}] section",
                scenario.file()
            ))
        })?;
        let context = scenario.tracking_context(
            prepared.dt,
            prepared.faults.as_ref().and_then(|f| f.torque_limit),
        )?;
        Ok(Self {
            prepared,
            context,
            name,
            start,
            spec,
            conditions,
        })
    }

    /// The search space.
    pub fn spec(&self) -> &TuneSpec {
        &self.spec
    }

    /// The controller's section as the file has it.
    pub fn start(&self) -> &ControllerSection {
        &self.start
    }

    /// The section at `point`: each parameter's values times 10^coordinate.
    pub fn section_at(&self, point: &[f64]) -> ControllerSection {
        let mut section = self.start;
        for (parameter, x) in self.spec.parameters.iter().zip(point) {
            if let Some(values) = section.values_mut(parameter.key) {
                let len = values.len();
                let factor = 10f64.powf(*x);
                for v in values.get_mut(parameter.indices(len)).unwrap_or(&mut []) {
                    *v *= factor;
                }
            }
        }
        section
    }

    /// Runs the controller of `section` under `plan`, keeping up to `figure_rows` rows; a caught
    /// signal stops it ([`Watch`]).
    pub fn run(
        &self,
        section: &ControllerSection,
        plan: Option<&FaultPlan<A, N>>,
        figure_rows: usize,
    ) -> Result<Run, crate::Error> {
        let options = RunOptions {
            faults: plan,
            figure_rows,
        };
        let (p, arm) = (self.prepared, self.prepared.arm.clone());
        match section {
            ControllerSection::Dsac(s) => {
                let c = s.build(&self.context, arm)?;
                simulate(&c, p, self.name, options, Some(&mut Watch))
            }
            ControllerSection::Dmsac(s) => {
                let c = s.build(&self.context, arm)?;
                simulate(&c, p, self.name, options, Some(&mut Watch))
            }
            ControllerSection::Fuzzy(s) => {
                let c = s.build(&self.context, arm)?;
                simulate(&c, p, self.name, options, Some(&mut Watch))
            }
        }
    }

    /// Runs `section` under every condition and scores it.
    pub fn assess(&self, section: &ControllerSection) -> Assessment {
        let metrics: Vec<Option<Metrics>> = self
            .conditions
            .iter()
            .map(|plan| self.run(section, plan.as_ref(), 0).ok().map(|r| r.metrics))
            .collect();
        let scores: Vec<f64> = metrics
            .iter()
            .map(|m| {
                m.as_ref()
                    .map_or(f64::INFINITY, |m| score(&self.spec.objective, m))
            })
            .collect();
        Assessment {
            score: aggregate(&scores),
            metrics,
        }
    }

    /// The swarm of this problem for `seed`.
    pub fn swarm(&self, seed: u64) -> Swarm {
        let [lo, hi] = self.spec.range;
        Swarm {
            dims: self.spec.parameters.len(),
            bounds: [lo.log10(), hi.log10()],
            particles: self.spec.particles as usize,
            budget: self.spec.budget as usize,
            seed,
        }
    }

    /// The scores of `points`, evaluated in parallel on `pool`, in order; each evaluation counts
    /// one on `bar`.
    pub fn evaluate(
        &self,
        points: &[Vec<f64>],
        pool: &rayon::ThreadPool,
        bar: &ProgressBar,
    ) -> Vec<f64> {
        pool.install(|| {
            points
                .par_iter()
                .map(|x| {
                    // After a caught signal, the rest score +∞ unrun: the search ends at once.
                    if interrupt::caught().is_some() {
                        return f64::INFINITY;
                    }
                    let s = self.assess(&self.section_at(x)).score;
                    bar.inc(1);
                    s
                })
                .collect()
        })
    }

    /// Searches with `seed` on `jobs` threads, counting evaluations on `bar`: every evaluation
    /// in order (the first is the start). A caught signal ends it with an error.
    pub fn search(
        &self,
        seed: u64,
        jobs: usize,
        bar: &ProgressBar,
    ) -> Result<Vec<Evaluation>, crate::Error> {
        let pool = thread_pool(jobs)?;
        let swarm = self.swarm(seed);
        bar.set_length(swarm.evaluations() as u64);
        let evaluations = search::minimise(&swarm, |points: &[Vec<f64>]| {
            self.evaluate(points, &pool, bar)
        });
        interrupt::check()?;
        evaluations
    }
}

/// A pool of `jobs` worker threads (at least one).
pub fn thread_pool(jobs: usize) -> Result<rayon::ThreadPool, crate::Error> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| crate::Error::Threads {
            jobs,
            message: e.to_string(),
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::Joints;

    fn metrics(rms: f64, overshoot: [f64; 3], peak: [f64; 2]) -> Metrics {
        Metrics {
            overshoot_m: Some(overshoot),
            rms_error_m: rms,
            max_error_m: 2.0 * rms,
            rms_model_error_m: 0.5 * rms,
            peak_torque_nm: Joints::from_slice(&peak),
            steps: 10,
            diverged_at_s: None,
            rms_velocity_error: None,
        }
    }

    fn objective() -> Objective {
        Objective {
            rms_error: 1.0,
            max_error: 0.0,
            rms_model_error: 0.0,
            overshoot: 2.0,
            overshoot_target: [0.1, 0.1, 0.1],
            peak_torque: 1e-3,
        }
    }

    #[test]
    fn the_score_is_the_weighted_sum_of_the_terms() {
        let m = metrics(0.02, [0.1, 0.13, 0.07], [300.0, 40.0]);
        // RMS of (0, 0.03, −0.03) over three corners = 0.03·√(2/3).
        let expected = 0.02 + 2.0 * 0.03 * (2.0_f64 / 3.0).sqrt() + 1e-3 * 300.0;
        assert!((score(&objective(), &m) - expected).abs() < 1e-15);
    }

    #[test]
    fn a_failed_run_scores_infinity() {
        let mut m = metrics(0.02, [0.1; 3], [1.0, 1.0]);
        m.diverged_at_s = Some(3.0);
        assert_eq!(score(&objective(), &m), f64::INFINITY);
        let nan = metrics(f64::NAN, [0.1; 3], [1.0, 1.0]);
        assert_eq!(score(&objective(), &nan), f64::INFINITY);
        let mut circle = metrics(0.02, [0.0; 3], [1.0, 1.0]);
        circle.overshoot_m = None;
        assert_eq!(score(&objective(), &circle), f64::INFINITY);
        assert_eq!(aggregate(&[1.0, f64::INFINITY, 2.0]), f64::INFINITY);
    }

    #[test]
    fn many_conditions_score_their_p95() {
        let scores: Vec<f64> = (1..=40).map(f64::from).collect();
        // Nearest rank: ⌈0.95 · 40⌉ = 38.
        assert_eq!(aggregate(&scores), 38.0);
        assert_eq!(aggregate(&[0.25]), 0.25);
    }
}
