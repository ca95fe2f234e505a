//! Closed-loop runs of the controllers a scenario names, logged step by step.

use std::fmt;

use sac_adapt::{Controller, DsacGains, FuzzyGains, GainElements};
use sac_plant::Kinematics;
use sac_scenario::ClosedLoop;
use serde::Serialize;

use crate::metrics::{Metrics, metrics};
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

/// Runs one controller over the prepared scenario.
pub fn simulate<C>(controller: &C, p: &Prepared, name: ControllerName) -> Run
where
    C: Controller<f64>,
    C::Gains: GainSize,
{
    // The path's start is checked reachable when the scenario is prepared.
    let mut sim = match ClosedLoop::start(controller, &p.arm, &p.path, p.dt, p.elbow) {
        Ok(s) => s,
        Err(e) => unreachable!("start corner checked reachable: {e}"),
    };
    let mut rows = Vec::with_capacity(p.steps as usize);
    let mut max_abs_gain = 0.0_f64;
    for _ in 0..p.steps {
        let s = sim.step();
        let y = p.arm.output(&s.arm.q, &s.arm.q_dot);
        max_abs_gain = max_abs_gain.max(s.out.gains.max_abs());
        rows.push(Row {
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
        });
    }
    let metrics = metrics(&rows, &p.path);
    Run {
        controller: name,
        rows,
        max_abs_gain,
        metrics,
    }
}

/// Runs the named controllers the scenario configures, in the order given.
pub fn run_all(p: &Prepared, names: &[ControllerName]) -> Vec<Run> {
    names
        .iter()
        .filter_map(|&name| match name {
            ControllerName::Dsac => p.dsac.as_ref().map(|c| simulate(c, p, name)),
            ControllerName::Dmsac => p.dmsac.as_ref().map(|c| simulate(c, p, name)),
            ControllerName::Fuzzy => p.fuzzy.as_ref().map(|c| simulate(c, p, name)),
        })
        .collect()
}
