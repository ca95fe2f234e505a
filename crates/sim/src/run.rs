//! Closed-loop runs of the controllers a scenario names, logged step by step.

use std::fmt;

use sac_adapt::{Controller, DsacGains, FuzzyGains, GainElements};
use sac_plant::Kinematics;
use sac_scenario::ClosedLoop;
use serde::Serialize;

use crate::faults::{Actuator, FaultPlan, Sensor};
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

    /// The corner overshoots the paper reports for this controller \[m\] (SPEC §7).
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

/// One CSV row: one controller step, SI units. Field order and names are the CSV header.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[allow(missing_docs)]
pub struct Row {
    pub t: f64,
    pub q1: f64,
    pub q2: f64,
    pub q1_dot: f64,
    pub q2_dot: f64,
    pub x: f64,
    pub y: f64,
    pub x_dot: f64,
    pub y_dot: f64,
    pub xm: f64,
    pub ym: f64,
    pub xm_dot: f64,
    pub ym_dot: f64,
    pub xd: f64,
    pub yd: f64,
    pub xd_dot: f64,
    pub yd_dot: f64,
    pub tau1: f64,
    pub tau2: f64,
}

/// The CSV header, exactly as the rows serialise.
pub const CSV_HEADER: &str =
    "t,q1,q2,q1_dot,q2_dot,x,y,x_dot,y_dot,xm,ym,xm_dot,ym_dot,xd,yd,xd_dot,yd_dot,tau1,tau2";

/// A finished run.
#[derive(Clone, Debug)]
pub struct Run {
    /// Which controller.
    pub controller: ControllerName,
    /// Every step.
    pub rows: Vec<Row>,
    /// The largest |gain element| (P or I part) seen over the run.
    pub max_abs_gain: f64,
    /// The figures of merit.
    pub metrics: Metrics,
    /// Steps at which the controller reported a fault (and ignored its input).
    pub fault_steps: u64,
    /// Steps at which a torque limit clipped the controller's output.
    pub saturated_steps: u64,
    /// `true` when every logged joint state and torque stayed finite.
    pub finite: bool,
}

/// The size of a controller's gains, to check they stay bounded.
pub trait GainSize {
    /// The largest absolute gain element.
    fn max_abs(&self) -> f64;
}

impl GainSize for GainElements<f64> {
    fn max_abs(&self) -> f64 {
        self.p.amax().max(self.i.amax())
    }
}

impl GainSize for FuzzyGains<f64> {
    fn max_abs(&self) -> f64 {
        self.gain.amax()
    }
}

impl GainSize for DsacGains<f64> {
    fn max_abs(&self) -> f64 {
        self.e.max_abs().max(self.x.max_abs()).max(self.u.max_abs())
    }
}

/// Runs one controller over the prepared scenario, with the scenario's `[faults]` if it has any.
pub fn simulate<C>(controller: &C, p: &Prepared, name: ControllerName) -> Run
where
    C: Controller<f64>,
    C::Gains: GainSize,
{
    simulate_with(controller, p, name, p.faults.as_ref(), true)
}

/// Runs one controller over the prepared scenario with the faults `faults` (`None`: the plain
/// closed loop of [`ClosedLoop::step`]); `keep_rows = false` computes the metrics on the fly and
/// returns no rows (for campaigns and long runs).
pub fn simulate_with<C>(
    controller: &C,
    p: &Prepared,
    name: ControllerName,
    faults: Option<&FaultPlan>,
    keep_rows: bool,
) -> Run
where
    C: Controller<f64>,
    C::Gains: GainSize,
{
    let plant = faults.map_or(&p.arm, |f| &f.plant);
    // The path's start is checked reachable (by the simulated plant too) when the scenario is
    // prepared; campaign draws do not change link lengths.
    let mut sim = match ClosedLoop::start(controller, plant, &p.path, p.dt, p.elbow) {
        Ok(s) => s,
        Err(e) => unreachable!("start corner checked reachable: {e}"),
    };
    let mut hooks = faults.map(|f| (f, Sensor::new(f), Actuator::new(f)));
    let mut rows = Vec::with_capacity(if keep_rows { p.steps as usize } else { 0 });
    let mut acc = MetricsAccumulator::new(&p.path);
    let mut max_abs_gain = 0.0_f64;
    let (mut fault_steps, mut saturated_steps, mut finite) = (0_u64, 0_u64, true);
    for _ in 0..p.steps {
        let s = match &mut hooks {
            None => sim.step(),
            Some((plan, sensor, actuator)) => {
                let t = f64::from(sim.n()) * p.dt;
                sim.set_plant(plan.plant_at(t));
                sim.step_with(|a| sensor.measure(t, a), |tau| actuator.apply(t, tau))
            }
        };
        // The true end-effector, by the simulated arm's own kinematics.
        let y = sim.plant().output(&s.arm.q, &s.arm.q_dot);
        max_abs_gain = max_abs_gain.max(s.out.gains.max_abs());
        fault_steps += u64::from(s.out.fault.is_some());
        saturated_steps += u64::from(s.out.saturated);
        finite &= s
            .arm
            .q
            .iter()
            .chain(s.arm.q_dot.iter())
            .chain(s.out.tau.iter())
            .all(|v| v.is_finite());
        let row = Row {
            t: f64::from(s.n) * p.dt,
            q1: s.arm.q.x,
            q2: s.arm.q.y,
            q1_dot: s.arm.q_dot.x,
            q2_dot: s.arm.q_dot.y,
            x: y.x,
            y: y.y,
            x_dot: y.z,
            y_dot: y.w,
            xm: s.out.y_m.x,
            ym: s.out.y_m.y,
            xm_dot: s.out.y_m.z,
            ym_dot: s.out.y_m.w,
            xd: s.u_m.x,
            yd: s.u_m.y,
            xd_dot: s.u_m.z,
            yd_dot: s.u_m.w,
            tau1: s.out.tau.x,
            tau2: s.out.tau.y,
        };
        acc.push(&row);
        if keep_rows {
            rows.push(row);
        }
    }
    Run {
        controller: name,
        rows,
        max_abs_gain,
        metrics: acc.finish(),
        fault_steps,
        saturated_steps,
        finite,
    }
}

/// Runs the named controllers the scenario configures, in the order given.
pub fn run_all(p: &Prepared, names: &[ControllerName]) -> Vec<Run> {
    run_all_with(p, names, p.faults.as_ref(), true)
}

/// [`run_all`] with the faults `faults` and the choice to keep the rows.
pub fn run_all_with(
    p: &Prepared,
    names: &[ControllerName],
    faults: Option<&FaultPlan>,
    keep_rows: bool,
) -> Vec<Run> {
    names
        .iter()
        .filter_map(|&name| match name {
            ControllerName::Dsac => p
                .dsac
                .as_ref()
                .map(|c| simulate_with(c, p, name, faults, keep_rows)),
            ControllerName::Dmsac => p
                .dmsac
                .as_ref()
                .map(|c| simulate_with(c, p, name, faults, keep_rows)),
            ControllerName::Fuzzy => p
                .fuzzy
                .as_ref()
                .map(|c| simulate_with(c, p, name, faults, keep_rows)),
        })
        .collect()
}
