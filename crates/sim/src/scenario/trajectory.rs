//! `[trajectory]`: the square path.

use nalgebra::Vector3;
use sac_closed_loop::{CirclePath, Corner, Direction, OutOfReach, SquarePath};
use sac_plant::TwoLinkArm;
use serde::Deserialize;

use super::{Bounds, ScenarioError, Source, param_error};
use crate::limits::{MAX_DURATION_S, MAX_LENGTH_M};
use crate::path::{self, Plane, TaskPath};
use crate::source::{Fixed, Upto};

/// The path shapes the harness knows.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Shape {
    /// A square tracked at constant speed (keys `side`, `start_corner`).
    Square,
    /// A circle tracked at constant speed (keys `radius`, optional `start_angle`).
    Circle,
}

impl Shape {
    /// The name in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Square => "square",
            Shape::Circle => "circle",
        }
    }
}

/// `[trajectory]`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySection {
    /// The path's shape: `"square"` or `"circle"`.
    pub shape: Shape,
    /// A square's side length \[m\].
    pub side: Option<f64>,
    /// A circle's radius \[m\].
    pub radius: Option<f64>,
    /// Centre \[m\]: one number per task axis.
    pub center: Upto<3>,
    /// Optional, three task axes only: the plane of the path, `[u, v]` (orthonormal; "right" is
    /// u, "up" is v). Default: the x–y plane.
    pub plane: Option<Fixed<2, Fixed<3>>>,
    /// One lap \[s\].
    pub period: f64,
    /// Direction round the path: `"ccw"` or `"cw"` (seen with u to the right and v up).
    pub direction: Direction,
    /// A square's start (and the arm's): `"lower-right"`, `"upper-right"`, `"upper-left"`
    /// or `"lower-left"`.
    pub start_corner: Option<Corner>,
    /// Optional: a circle's start angle from u \[rad\] (default 0).
    pub start_angle: Option<f64>,
    /// Optional number of laps (default 1); then the path rests on its start.
    pub laps: Option<u32>,
}

/// How far apart u and v may be from orthonormal.
const PLANE_TOLERANCE: f64 = 1e-9;

impl TrajectorySection {
    /// The path along `axes` task axes (2 or 3).
    pub fn validate(&self, src: &Source, axes: usize) -> Result<TaskPath, ScenarioError> {
        let sec = "trajectory";
        let center = self.center.as_slice();
        if center.len() != axes {
            return Err(src.error(
                sec,
                "center",
                format!(
                    "has {} numbers; the task space has {axes} axes, so the centre needs {axes}",
                    center.len()
                ),
            ));
        }
        Bounds::closed(-MAX_LENGTH_M, MAX_LENGTH_M, "m").check(src, sec, "center", center)?;
        Bounds::closed(1e-3, MAX_DURATION_S, "s").check(src, sec, "period", &[self.period])?;
        let required = |key: &str, v: Option<f64>| {
            v.ok_or_else(|| {
                src.error(
                    sec,
                    "shape",
                    format!("a {} path needs `{key}`", self.shape.name()),
                )
            })
        };
        let refuse = |key: &str, present: bool| {
            if present {
                Err(src.error(
                    sec,
                    key,
                    format!("`{key}` does not apply to a {} path", self.shape.name()),
                ))
            } else {
                Ok(())
            }
        };
        // In plane coordinates, the shape is drawn about (0, 0) when a plane places it.
        let shape_center = if axes == 2 {
            [
                center.first().copied().unwrap_or(0.0),
                center.get(1).copied().unwrap_or(0.0),
            ]
        } else {
            [0.0, 0.0]
        };
        let laps = self.laps.unwrap_or(1);
        let shape = match self.shape {
            Shape::Square => {
                refuse("radius", self.radius.is_some())?;
                refuse("start_angle", self.start_angle.is_some())?;
                let side = required("side", self.side)?;
                Bounds::positive(MAX_LENGTH_M, "m").check(src, sec, "side", &[side])?;
                let start = self
                    .start_corner
                    .ok_or_else(|| src.error(sec, "shape", "a square path needs `start_corner`"))?;
                path::Shape::Square(
                    SquarePath::new(shape_center, side, self.period, self.direction, start, laps)
                        .map_err(|e| param_error(src, sec, e))?,
                )
            }
            Shape::Circle => {
                refuse("side", self.side.is_some())?;
                refuse("start_corner", self.start_corner.is_some())?;
                let radius = required("radius", self.radius)?;
                Bounds::positive(MAX_LENGTH_M, "m").check(src, sec, "radius", &[radius])?;
                let start = self.start_angle.unwrap_or(0.0);
                Bounds::closed(-1e3, 1e3, "rad").check(src, sec, "start_angle", &[start])?;
                path::Shape::Circle(
                    CirclePath::new(
                        shape_center,
                        radius,
                        start,
                        self.period,
                        self.direction,
                        laps,
                    )
                    .map_err(|e| param_error(src, sec, e))?,
                )
            }
        };
        if axes == 2 {
            refuse_plane(src, self.plane.is_some())?;
            return Ok(TaskPath::planar(shape));
        }
        let [u, v] = self
            .plane
            .map_or([Vector3::x(), Vector3::y()], |Fixed([u, v])| {
                [Vector3::from(u.0), Vector3::from(v.0)]
            });
        for (key, w) in [("plane", u), ("plane", v)] {
            Bounds::closed(-1.0 - PLANE_TOLERANCE, 1.0 + PLANE_TOLERANCE, "").check(
                src,
                sec,
                key,
                w.as_slice(),
            )?;
        }
        if (u.norm() - 1.0).abs() > PLANE_TOLERANCE
            || (v.norm() - 1.0).abs() > PLANE_TOLERANCE
            || u.dot(&v).abs() > PLANE_TOLERANCE
        {
            return Err(src.error(
                sec,
                "plane",
                format!(
                    "u = {:?} and v = {:?} must be orthonormal (|u| = |v| = 1, u · v = 0, within {PLANE_TOLERANCE:e})",
                    u.as_slice(),
                    v.as_slice()
                ),
            ));
        }
        let c = Vector3::new(
            center.first().copied().unwrap_or(0.0),
            center.get(1).copied().unwrap_or(0.0),
            center.get(2).copied().unwrap_or(0.0),
        );
        Ok(TaskPath::in_plane(shape, Plane { center: c, u, v }))
    }

    /// For the paper's arm: every point of the path inside the arm's annulus of reach; the
    /// error names the key to change.
    pub fn check_reach(
        &self,
        src: &Source,
        path: &TaskPath,
        arm: &TwoLinkArm<f64>,
    ) -> Result<(), ScenarioError> {
        match out_of_reach(path, arm) {
            None => Ok(()),
            Some((key, message)) => Err(src.error("trajectory", key, message)),
        }
    }
}

/// Why `path` leaves the annulus the paper's `arm` reaches, and the `[trajectory]` key to blame:
/// a corner (or a circle) too far is the size's fault, a side too near the shoulder the centre's.
pub fn out_of_reach(path: &TaskPath, arm: &TwoLinkArm<f64>) -> Option<(&'static str, String)> {
    let [l1, l2] = arm.params().length;
    let (min, max) = ((l1 - l2).abs(), l1 + l2);
    match path.shape() {
        path::Shape::Square(square) => square.check_reach([l1, l2]).err().map(|e| {
            let key = match e {
                OutOfReach::Corner { .. } => "side",
                OutOfReach::Inside { .. } => "center",
                // `OutOfReach` is non-exhaustive; a reason added later still has its message.
                _ => "center",
            };
            (key, e.to_string())
        }),
        path::Shape::Circle(circle) => {
            let (d, r) = (circle.center().norm(), circle.radius());
            if !(d + r <= max) {
                Some((
                    "radius",
                    format!(
                        "the circle reaches {:.3} m from the shoulder, beyond the arm's reach of {max:.3} m",
                        d + r
                    ),
                ))
            } else if !((d - r).abs() >= min) {
                Some((
                    "center",
                    format!(
                        "the circle passes {:.3} m from the shoulder, inside the arm's inner reach of {min:.3} m",
                        (d - r).abs()
                    ),
                ))
            } else {
                None
            }
        }
    }
}

/// A plane is for three task axes only.
fn refuse_plane(src: &Source, present: bool) -> Result<(), ScenarioError> {
    if present {
        Err(src.error(
            "trajectory",
            "plane",
            "a path in two task axes lies in their plane: `plane` is for three task axes",
        ))
    } else {
        Ok(())
    }
}
