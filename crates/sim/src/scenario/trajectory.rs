//! `[trajectory]`: the square path.

use sac_plant::TwoLinkArm;
use sac_scenario::{Corner, Direction, OutOfReach, SquarePath};
use serde::Deserialize;

use super::{Bounds, ScenarioError, Source, param_error};
use crate::limits::{MAX_DURATION_S, MAX_LENGTH_M};
use crate::source::Fixed;

/// The path shapes the harness knows.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Shape {
    /// A square tracked at constant speed.
    Square,
}

/// `[trajectory]`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySection {
    /// The path's shape: `"square"`.
    pub shape: Shape,
    /// Side length \[m\].
    pub side: f64,
    /// Centre \[m\].
    pub center: Fixed<2>,
    /// One lap \[s\].
    pub period: f64,
    /// Direction round the square: `"ccw"` or `"cw"`.
    pub direction: Direction,
    /// Where the path (and the arm) starts: `"lower-right"`, `"upper-right"`, `"upper-left"`
    /// or `"lower-left"`.
    pub start_corner: Corner,
    /// Optional number of laps (default 1); then the path rests on the start corner.
    pub laps: Option<u32>,
}

impl TrajectorySection {
    /// The path, checked to lie inside `arm`'s workspace.
    pub fn validate(
        &self,
        src: &Source,
        arm: &TwoLinkArm<f64>,
    ) -> Result<SquarePath<f64>, ScenarioError> {
        let sec = "trajectory";
        Bounds::positive(MAX_LENGTH_M, "m").check(src, sec, "side", &[self.side])?;
        Bounds::closed(-MAX_LENGTH_M, MAX_LENGTH_M, "m").check(
            src,
            sec,
            "center",
            &self.center.0,
        )?;
        Bounds::closed(1e-3, MAX_DURATION_S, "s").check(src, sec, "period", &[self.period])?;
        let path = SquarePath::new(
            self.center.0,
            self.side,
            self.period,
            self.direction,
            self.start_corner,
            self.laps.unwrap_or(1),
        )
        .map_err(|e| param_error(src, sec, e))?;
        path.check_reach(arm.params().length)
            .map_err(|e| reach_error(src, sec, e))?;
        Ok(path)
    }
}

/// The error of a path out of reach: a corner too far is the side's fault, a side too near the
/// shoulder the centre's.
pub fn reach_error(src: &Source, section: &str, e: OutOfReach) -> ScenarioError {
    let key = match e {
        OutOfReach::Corner { .. } => "side",
        OutOfReach::Inside { .. } => "center",
    };
    src.error(section, key, e)
}
