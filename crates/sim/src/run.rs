//! Closed-loop runs of the controllers a scenario names, logged step by step.
//!
//! A run streams its rows: the CSV log ([`RowSink`]) gets every `every`-th step as it is
//! computed, the metrics see every step, and only a bounded number of rows
//! ([`crate::limits::FIGURE_ROWS`]) stays in memory for the figures — so a run's memory does not
//! grow with its length. A run stops at its first *diverged* step (a joint angle, joint velocity
//! or commanded torque that is not finite or beyond [`crate::limits::DIVERGED_Q_RAD`] and its
//! siblings) and says so in its metrics.

use std::cell::Cell;
use std::fmt;

use nalgebra::SVector;
use sac_adapt::{Channels, Controller, DsacGains, FuzzyGains, GainElements};
use sac_closed_loop::{ClosedLoop, Sample};
use sac_plant::{JointPlant, JointTerms};

use crate::arm::SimArm;
use crate::conditions::FaultPlan;
use crate::limits::{DIVERGED_Q_DOT_RAD_S, DIVERGED_Q_RAD, DIVERGED_TORQUE_NM};
use crate::log::{Axes, Joints, POLL_STEPS, Row};
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::scenario::Prepared;

/// The controllers the harness runs, by the names scenario sections and `--controller` use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ControllerName {
    /// DSAC, the paper's case 3.
    Dsac,
    /// DMSAC, the paper's case 1.
    Dmsac,
    /// The decentralized fuzzy controller, the paper's case 2.
    Fuzzy,
}

impl ControllerName {
    /// Every controller, in the order runs and tables list them.
    pub const ALL: [ControllerName; 3] = [
        ControllerName::Dsac,
        ControllerName::Fuzzy,
        ControllerName::Dmsac,
    ];

    /// The name in files and on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            ControllerName::Dsac => "dsac",
            ControllerName::Dmsac => "dmsac",
            ControllerName::Fuzzy => "fuzzy",
        }
    }

    /// The name in figures and tables.
    pub fn label(self) -> &'static str {
        match self {
            ControllerName::Dsac => "DSAC",
            ControllerName::Dmsac => "DMSAC",
            ControllerName::Fuzzy => "Fuzzy",
        }
    }

    /// Parses a command-line name.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.as_str() == name)
    }

    /// The corner overshoots the paper reports for this controller \[m\] (docs/model.md §7).
    pub fn paper_overshoot(self) -> [f64; 3] {
        match self {
            // "with no overshoots"
            ControllerName::Dsac => [0.0; 3],
            ControllerName::Dmsac => [0.151, 0.129, 0.104],
            // "0.100 m at each direction change"
            ControllerName::Fuzzy => [0.100; 3],
        }
    }
}

impl fmt::Display for ControllerName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct Run {
    /// Which controller.
    pub controller: ControllerName,
    /// The rows kept for figures: the steps n with n mod `figure_stride` = 0.
    pub rows: Vec<Row>,
    /// The step between two kept rows (1: every step).
    pub figure_stride: u32,
    /// The adaptive gains at the kept rows: per row, each group of [`GainSize::GROUPS`] as its
    /// 2P channels' total gains (positions, then velocities), `rows.len()` × groups × 2P values.
    pub gains: Vec<f64>,
    /// The names of the gain groups (`K_e`, `K_x`, `K_u` for DSAC).
    pub gain_groups: &'static [&'static str],
    /// The largest |gain element| seen over the run, per element (the order of [`GainSize`]).
    pub max_abs_gains: Vec<f64>,
    /// The figures of merit (over the steps before divergence, if it diverged).
    pub metrics: Metrics,
    /// Steps at which the controller reported a fault (and ignored its input).
    pub fault_steps: u64,
    /// Steps at which a torque limit clipped the controller's output.
    pub saturated_steps: u64,
    /// Per joint, the steps at which it was beyond a position limit (when the robot has one).
    pub limit_steps: Option<Vec<u64>>,
    /// Per joint, the steps at which its speed exceeded its velocity limit (when it has one).
    pub velocity_limit_steps: Option<Vec<u64>>,
}

/// The steps each joint spends beyond its position limits and above its velocity limit.
struct LimitCounts<'a, const N: usize> {
    terms: &'a JointTerms<f64, N>,
    speeds: Option<&'a [f64; N]>,
    position: Option<Vec<u64>>,
    velocity: Option<Vec<u64>>,
}

impl<'a, const N: usize> LimitCounts<'a, N> {
    fn new(terms: &'a JointTerms<f64, N>, speeds: Option<&'a [f64; N]>) -> Self {
        let stops = terms
            .lower
            .iter()
            .chain(&terms.upper)
            .any(|l| l.is_finite());
        Self {
            terms,
            speeds,
            position: stops.then(|| vec![0; N]),
            velocity: speeds.map(|_| vec![0; N]),
        }
    }

    fn count(&mut self, q: &SVector<f64, N>, q_dot: &SVector<f64, N>) {
        if let Some(counts) = &mut self.position {
            for ((i, c), qi) in counts.iter_mut().enumerate().zip(q.iter()) {
                *c += u64::from(self.terms.beyond_stop(i, *qi));
            }
        }
        if let (Some(counts), Some(limits)) = (&mut self.velocity, self.speeds) {
            for ((c, v), l) in counts.iter_mut().zip(q_dot.iter()).zip(limits) {
                *c += u64::from(v.abs() > *l);
            }
        }
    }
}

/// The squared velocity-estimation errors (estimate − true) summed per joint over the steps of a
/// run.
struct VelocityErrors<const N: usize> {
    sum: [f64; N],
    steps: u64,
}

impl<const N: usize> Default for VelocityErrors<N> {
    fn default() -> Self {
        Self {
            sum: [0.0; N],
            steps: 0,
        }
    }
}

impl<const N: usize> VelocityErrors<N> {
    fn push(&mut self, estimate: &SVector<f64, N>, truth: &SVector<f64, N>) {
        for ((s, e), t) in self.sum.iter_mut().zip(estimate.iter()).zip(truth.iter()) {
            *s += (e - t) * (e - t);
        }
        self.steps += 1;
    }

    /// The RMS error per joint.
    fn rms(&self) -> Joints {
        let n = self.steps.max(1) as f64;
        let rms: Vec<f64> = self.sum.iter().map(|s| (s / n).sqrt()).collect();
        Joints::from_slice(&rms)
    }
}

impl Run {
    /// The largest |gain element| of any gain (NaN if one was NaN).
    pub fn max_abs_gain(&self) -> f64 {
        self.max_abs_gains.iter().fold(0.0, |m, &g| {
            if g.is_nan() || m.is_nan() {
                f64::NAN
            } else {
                m.max(g)
            }
        })
    }

    /// `true` when the run diverged (and stopped).
    pub fn diverged(&self) -> bool {
        self.metrics.diverged_at_s.is_some()
    }
}

/// The elements of a controller's gains, to follow each one over a run.
pub trait GainSize {
    /// How many elements.
    const ELEMENTS: usize;
    /// Raises `max[i]` to |element i| where it is larger, keeping NaN (`max` has
    /// [`ELEMENTS`](Self::ELEMENTS) entries).
    fn raise_max(&self, max: &mut [f64]);
    /// The names of the controller's gains, as figures show them.
    const GROUPS: &'static [&'static str];
    /// Appends each gain of [`GROUPS`](Self::GROUPS) as the total (proportional plus integral)
    /// of each of its 2P channels.
    fn push_totals(&self, out: &mut Vec<f64>);
}

/// `max[i]` raised to |values[i]| where that is larger or NaN (one compare per element, no
/// branch: the loop vectorises). Written `m > v ? m : v`, the operand order of the processor's
/// `max` instruction (its second operand when either is NaN), which is `v ≤ m ? m : v` for
/// every value here: the two differ only between +0 and −0, and neither a magnitude |v| nor a
/// maximum of magnitudes is ever −0.
fn raise(max: &mut [f64], values: &[f64]) {
    for (m, v) in max.iter_mut().zip(values) {
        let v = v.abs();
        *m = if *m > v { *m } else { v };
    }
}

impl<const P: usize> GainSize for GainElements<f64, P> {
    /// P part of the 2P channels, then I part.
    const ELEMENTS: usize = 4 * P;
    fn raise_max(&self, max: &mut [f64]) {
        let (p, i) = max.split_at_mut((2 * P).min(max.len()));
        raise(p, self.p.as_slice());
        raise(i, self.i.as_slice());
    }
    const GROUPS: &'static [&'static str] = &["K_e"];
    fn push_totals(&self, out: &mut Vec<f64>) {
        out.extend(self.total().iter());
    }
}

impl<const P: usize> GainSize for FuzzyGains<f64, P> {
    /// h_i φ_i of the 2P channels.
    const ELEMENTS: usize = 2 * P;
    fn raise_max(&self, max: &mut [f64]) {
        raise(max, self.gain.as_slice());
    }
    const GROUPS: &'static [&'static str] = &["h φ"];
    fn push_totals(&self, out: &mut Vec<f64>) {
        out.extend(self.gain.iter());
    }
}

impl<const P: usize> GainSize for DsacGains<f64, P> {
    /// K_e (P, I), then K_x (P, I), then K_u (P, I): 12P elements.
    const ELEMENTS: usize = 12 * P;
    fn raise_max(&self, max: &mut [f64]) {
        let per_gain = 4 * P;
        let (e, rest) = max.split_at_mut(per_gain.min(max.len()));
        let (x, u) = rest.split_at_mut(per_gain.min(rest.len()));
        self.e.raise_max(e);
        self.x.raise_max(x);
        self.u.raise_max(u);
    }
    const GROUPS: &'static [&'static str] = &["K_e", "K_x", "K_u"];
    fn push_totals(&self, out: &mut Vec<f64>) {
        for g in [&self.e, &self.x, &self.u] {
            g.push_totals(out);
        }
    }
}

pub use crate::log::RowSink;

/// `metrics.json`'s text: `{ "<controller>": { …Metrics } }` with a final newline; with
/// `faulted`, each controller's object also has `fault_steps` (the steps at which the controller
/// reported a fault).
pub fn metrics_json(runs: &[Run], faulted: bool) -> serde_json::Result<String> {
    let map: serde_json::Map<String, serde_json::Value> = runs
        .iter()
        .map(|r| {
            let mut v = serde_json::to_value(r.metrics)?;
            if let Some(o) = v.as_object_mut() {
                if faulted {
                    o.insert("fault_steps".into(), r.fault_steps.into());
                }
                if let Some(steps) = &r.limit_steps {
                    o.insert("limit_steps".into(), steps.clone().into());
                }
                if let Some(steps) = &r.velocity_limit_steps {
                    o.insert("velocity_limit_steps".into(), steps.clone().into());
                }
            }
            Ok::<_, serde_json::Error>((r.controller.as_str().to_string(), v))
        })
        .collect::<Result<_, _>>()?;
    let mut text = serde_json::to_string_pretty(&map)?;
    text.push('\n');
    Ok(text)
}

/// How to run, for an arm `A` of N joints.
#[derive(Debug)]
pub struct RunOptions<'a, A = sac_plant::TwoLinkArm<f64>, const N: usize = 2> {
    /// The faults to inject (`None`: the plain closed loop of [`ClosedLoop::step`]).
    pub faults: Option<&'a FaultPlan<A, N>>,
    /// The most rows to keep in memory for figures (0: none).
    pub figure_rows: usize,
}

impl<A, const N: usize> Clone for RunOptions<'_, A, N> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<A, const N: usize> Copy for RunOptions<'_, A, N> {}

/// Why a step counts as diverged: a value not finite or beyond the divergence bounds. Every
/// value is tested, without a branch between the tests (`&`, not `&&`): the compiler then tests
/// them two at a time.
#[inline(always)]
fn diverged<G, const N: usize, const P: usize>(s: &Sample<f64, G, N, P>) -> bool {
    let within = |values: &SVector<f64, N>, bound: f64| {
        values.iter().fold(true, |ok, v| ok & (v.abs() <= bound))
    };
    !(within(&s.arm.q, DIVERGED_Q_RAD)
        & within(&s.arm.q_dot, DIVERGED_Q_DOT_RAD_S)
        & within(&s.out.tau, DIVERGED_TORQUE_NM))
}

/// The values of one column of task channels (positions or velocities).
fn axes<const P: usize>(c: &Channels<f64, P>, column: usize) -> Axes {
    Axes::from_slice(c.column(column).as_slice())
}

/// Runs one controller over the prepared scenario: `log` (if any) receives the steps n with
/// n mod `p.every` = 0, and is [polled](RowSink::poll) every [`POLL_STEPS`] steps. The run stops
/// at its first diverged step. An error is the log's (a write that failed, or a poll that asked
/// the run to stop), or a start the simulated arm cannot reach.
pub fn simulate<C, A, const N: usize, const P: usize>(
    controller: &C,
    p: &Prepared<A, N, P>,
    name: ControllerName,
    options: RunOptions<A, N>,
    mut log: Option<&mut dyn RowSink>,
) -> Result<Run, crate::Error>
where
    C: Controller<f64, N, P>,
    C::Gains: GainSize,
    A: SimArm<N, P>,
{
    // The conditions of the run: its fault plan, or (a board without faults) the plan of no
    // fault on the nominal plant with the board's stages.
    let board_only;
    let faults = match options.faults {
        Some(f) => Some(f),
        None if !p.board.is_ideal() => {
            board_only = p.board_plan();
            Some(&board_only)
        }
        None => None,
    };
    // The simulated plant: the arm (before and after a payload) with its joint terms.
    let terms = faults.map_or(&p.joints, |f| &f.joints);
    let unloaded = JointPlant::new(faults.map_or(&p.arm, |f| &f.plant), terms, p.substeps);
    let loaded = faults.map(|f| JointPlant::new(&f.loaded_plant, terms, p.substeps));
    let plant_at = |t: f64| match (faults, &loaded) {
        (Some(f), Some(l)) if f.loaded_at(t) => l,
        _ => &unloaded,
    };
    let start = p.path.start_point::<P>();
    let q0 = plant_at(0.0).model.start(&start, &p.start).map_err(|e| {
        e.in_run(format_args!(
            "{name}: the path's start is out of the simulated arm's reach"
        ))
    })?;
    let mut sim = ClosedLoop::at_rest(controller, plant_at(0.0), &p.path, p.dt, q0);
    let mut hooks = faults
        .map(|f| crate::arm::hooks::<A, N, P>(f, p.dt))
        .transpose()
        .map_err(|e| e.in_run(name))?;
    let mut jitter = faults.map(|f| crate::inject::Jitter::new(&f.board, p.dt));
    let figure_stride = if options.figure_rows == 0 {
        u32::MAX
    } else {
        u32::try_from((p.steps as usize).div_ceil(options.figure_rows))
            .unwrap_or(u32::MAX)
            .max(1)
    };
    let mut rows = Vec::with_capacity(options.figure_rows.min(p.steps as usize));
    let mut gains = Vec::new();
    let mut acc = MetricsAccumulator::new(&p.path);
    let mut max_abs_gains = vec![0.0_f64; C::Gains::ELEMENTS];
    let (mut fault_steps, mut saturated_steps) = (0_u64, 0_u64);
    let mut limits = LimitCounts::new(terms, p.velocity_limit.as_ref());
    let mut velocity_errors = VelocityErrors::<N>::default();
    let logs_applied = p.layout.applied;
    let mut diverged_at = None;
    let every = p.every.max(1);
    // Rows are built only at the steps a log or the figures take.
    let log_rows = log.as_deref().is_some_and(|l| l.wants_rows());
    let keeps_figures = options.figure_rows > 0;
    // The true end-effector is the controller's measured y (eq. 8), bit for bit, where the
    // simulated arm is the controllers' model (no fault plan: the nominal `[plant]`, which the
    // controllers are built on) and the controller measured the true joint angles (and, for a
    // row's velocities, the true joint velocities) bit for bit. Otherwise the simulated arm's
    // own kinematics give it.
    let model_is_controllers = faults.is_none();
    let same = |a: &SVector<f64, N>, b: &SVector<f64, N>| {
        a.iter()
            .zip(b.iter())
            .all(|(x, y)| x.to_bits() == y.to_bits())
    };
    // What the hooks saw at this step, for the observer (which runs inside the step, between
    // the controller's and the plant's).
    let applied = Cell::new(SVector::<f64, N>::zeros());
    let estimate = Cell::new(None::<SVector<f64, N>>);
    // One step's work on its sample, done before the plant integrates (while the sample is in
    // registers): `Ok(Some(t))` when the step at t diverged, and the run stops there.
    let mut observe = |s: &Sample<f64, C::Gains, N, P>| {
        // The step's time t = nT, as the closed loop took it.
        let t = s.t;
        if diverged(s) {
            return Ok(Some(t));
        }
        limits.count(&s.arm.q, &s.arm.q_dot);
        if let Some(v) = &estimate.get() {
            velocity_errors.push(v, &s.arm.q_dot);
        }
        s.out.gains.raise_max(&mut max_abs_gains);
        fault_steps += u64::from(s.out.fault.is_some());
        saturated_steps += u64::from(s.out.saturated);
        let true_q = model_is_controllers && same(&s.measured.q, &s.arm.q);
        let logged = log_rows && s.n % every == 0;
        let figured = keeps_figures && s.n % figure_stride == 0 && rows.len() < options.figure_rows;
        // The true end-effector: its velocity only for a row (the position of `output` is that
        // of `position_jacobian`, bit for bit).
        let y = if logged || figured {
            Some(if true_q && same(&s.measured.q_dot, &s.arm.q_dot) {
                s.y
            } else {
                plant_at(t).model.output(&s.arm.q, &s.arm.q_dot)
            })
        } else {
            None
        };
        let position = match &y {
            Some(y) => y.column(0).into_owned(),
            None if true_q => s.y.column(0).into_owned(),
            None => plant_at(t).model.position_jacobian(&s.arm.q).0,
        };
        acc.push_step(
            t,
            &position,
            &s.u_m.column(0).into_owned(),
            &s.out.y_m.column(0).into_owned(),
            &s.out.tau,
        );
        if let Some(y) = &y {
            let row = Row {
                t,
                q: Joints::from_slice(s.arm.q.as_slice()),
                q_dot: Joints::from_slice(s.arm.q_dot.as_slice()),
                p: axes(y, 0),
                p_dot: axes(y, 1),
                pm: axes(&s.out.y_m, 0),
                pm_dot: axes(&s.out.y_m, 1),
                pd: axes(&s.u_m, 0),
                pd_dot: axes(&s.u_m, 1),
                tau: Joints::from_slice(s.out.tau.as_slice()),
                tau_applied: if logs_applied {
                    Joints::from_slice(applied.get().as_slice())
                } else {
                    Joints::zeros(0)
                },
            };
            if let (true, Some(log)) = (logged, log.as_deref_mut())
                && let Err(e) = log.push(&row)
            {
                return Err(e);
            }
            if figured {
                rows.push(row);
                // From a copy: a reference into the sample, taken by a call that is not
                // inlined, would keep the whole sample in memory at every step.
                let step_gains = s.out.gains;
                step_gains.push_totals(&mut gains);
            }
        }
        if s.n % POLL_STEPS == 0
            && let Some(log) = log.as_deref_mut()
            && let Err(e) = log.poll()
        {
            return Err(e);
        }
        Ok(None)
    };
    // The hooks, apart, for the one call of the step below (so that `observe`, called once, is
    // compiled into the loop).
    let (mut sensor, mut actuator) = match &mut hooks {
        Some((sensor, actuator)) => (Some(sensor), Some(actuator)),
        None => (None, None),
    };
    for _ in 0..p.steps {
        applied.set(SVector::zeros());
        let t = f64::from(sim.n()) * p.dt;
        let interval = match &mut jitter {
            Some(jitter) => {
                sim.set_plant(plant_at(t));
                jitter.next_period()
            }
            None => p.dt,
        };
        let stop = sim.step_observed(
            interval,
            |a| match sensor.as_deref_mut() {
                Some(sensor) => {
                    let measured = sensor.measure(t, a);
                    estimate.set(sensor.estimate().copied());
                    measured
                }
                None => *a,
            },
            |tau| match (actuator.as_deref_mut(), &p.torque_limit) {
                (Some(actuator), _) => {
                    applied.set(actuator.apply(t, tau));
                    applied.get()
                }
                (None, Some(limit)) => {
                    applied.set(crate::inject::clamp(tau, limit));
                    applied.get()
                }
                (None, None) => *tau,
            },
            &mut observe,
        );
        if let Some(t) = stop? {
            diverged_at = Some(t);
            break;
        }
    }
    let mut metrics = acc.finish(diverged_at);
    if hooks
        .as_ref()
        .is_some_and(|(sensor, _)| sensor.estimate().is_some())
    {
        metrics.rms_velocity_error = Some(velocity_errors.rms());
    }
    Ok(Run {
        controller: name,
        rows,
        figure_stride,
        gains,
        gain_groups: C::Gains::GROUPS,
        max_abs_gains,
        metrics,
        fault_steps,
        saturated_steps,
        limit_steps: limits.position,
        velocity_limit_steps: limits.velocity,
    })
}

/// The controllers `names` that the scenario configures, in the order given.
pub fn configured<A: SimArm<N, P>, const N: usize, const P: usize>(
    p: &Prepared<A, N, P>,
    names: &[ControllerName],
) -> Vec<ControllerName> {
    names
        .iter()
        .copied()
        .filter(|c| match c {
            ControllerName::Dsac => p.dsac.is_some(),
            ControllerName::Dmsac => p.dmsac.is_some(),
            ControllerName::Fuzzy => p.fuzzy.is_some(),
        })
        .collect()
}

/// Runs controller `name` if the scenario configures it (`None` otherwise).
pub fn simulate_named<A: SimArm<N, P>, const N: usize, const P: usize>(
    p: &Prepared<A, N, P>,
    name: ControllerName,
    options: RunOptions<A, N>,
    log: Option<&mut dyn RowSink>,
) -> Option<Result<Run, crate::Error>> {
    match name {
        ControllerName::Dsac => p.dsac.as_ref().map(|c| simulate(c, p, name, options, log)),
        ControllerName::Dmsac => p.dmsac.as_ref().map(|c| simulate(c, p, name, options, log)),
        ControllerName::Fuzzy => p.fuzzy.as_ref().map(|c| simulate(c, p, name, options, log)),
    }
}

/// Runs the named controllers the scenario configures, in the order given, with its `[faults]`,
/// keeping up to [`FIGURE_ROWS`](crate::limits::FIGURE_ROWS) rows each and writing no log.
pub fn run_all<A: SimArm<N, P>, const N: usize, const P: usize>(
    p: &Prepared<A, N, P>,
    names: &[ControllerName],
) -> Result<Vec<Run>, crate::Error> {
    let options = RunOptions {
        faults: p.faults.as_ref(),
        figure_rows: crate::limits::FIGURE_ROWS,
    };
    configured(p, names)
        .into_iter()
        .filter_map(|name| simulate_named(p, name, options, None))
        .collect()
}
