//! The playground's figures on any plotters backend (the page's canvases): the harness's own
//! figures of [`sac_sim::plot`], drawn from a [`Results`].

use plotters::coord::Shift;
use plotters::prelude::*;
use sac_sim::plot::{
    ArmFrame, Trace, arm_figure, color, errors_figure, gains_figure, path_figure, torques_figure,
};
use sac_sim::run::ControllerName;

use crate::playground::Results;

/// The figures by name: `path:<controller>` (its path and the magnified corner), `errors` (the
/// position errors of every controller), `torques`, `gains`; the error in words (a name that is
/// no figure, or the drawing's [`sac_sim::Error`]).
pub fn figure<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    results: &Results,
    name: &str,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let traces: Vec<Trace> = results.runs.iter().map(Trace::of).collect();
    let drawn = match name.split_once(':') {
        Some(("path", c)) => path_figure(area, run(results, c)?, &results.path),
        None if name == "errors" => errors_figure(area, &traces, "All controllers", &results.path),
        None if name == "torques" => torques_figure(area, &traces, results.layout.joints),
        None if name == "gains" => gains_figure(area, &traces, &results.layout.axes),
        _ => {
            return Err(format!(
                "no figure `{name}`: path:<controller>, errors, torques or gains"
            ));
        }
    };
    drawn.map_err(|e| e.to_string())
}

/// The run of the controller named `c`.
fn run<'a>(results: &'a Results, c: &str) -> Result<&'a sac_sim::run::Run, String> {
    ControllerName::parse(c)
        .and_then(|c| results.run_of(c))
        .ok_or_else(|| format!("no run of `{c}` in this scenario"))
}

/// Points of the tip's trail an animation frame draws at most.
const TRAIL_POINTS: usize = 2_000;

/// The arm of controller `c`'s run at `fraction` (0 to 1) of its kept rows, with the tip's trail
/// so far; the time shown is the row's.
pub fn arm<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    results: &Results,
    c: &str,
    fraction: f64,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let run = run(results, c)?;
    let last = run.rows.len().saturating_sub(1);
    let index = ((fraction.clamp(0.0, 1.0) * last as f64).round() as usize).min(last);
    let skeleton = results.skeleton(run, index);
    let stride = (index + 1).div_ceil(TRAIL_POINTS).max(1);
    let trail = run
        .rows
        .iter()
        .take(index + 1)
        .step_by(stride)
        .chain(run.rows.get(index))
        .map(|r| {
            let p = results.path.to_plane(r.p.as_slice());
            (p.x, p.y)
        })
        .collect();
    let t = run.rows.get(index).map_or(0.0, |r| r.t);
    let title = format!("{}: t = {t:.2} s", run.controller.label());
    arm_figure(
        area,
        &results.path,
        &ArmFrame {
            title: &title,
            view: results.view,
            skeleton: &skeleton,
            trail,
            color: color(run.controller),
        },
    )
    .map_err(|e| e.to_string())
}
