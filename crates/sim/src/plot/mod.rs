//! Figures in the spirit of the paper's Figs. 1–6, drawn on any plotters backend: [`files`]
//! writes them as PNG and SVG with a bundled font (no system font or library needed); the
//! browser playground (crates/web) draws the same figures on HTML canvases.

#[cfg(feature = "host")]
pub mod files;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use sac_adapt::FuzzyLaw;

use crate::log::Row;
use crate::path::TaskPath;
use crate::run::{ControllerName, Run};

#[cfg(feature = "host")]
pub use self::files::{
    register_font, write_campaign_figure, write_figures, write_membership_figure,
    write_tune_figures,
};

/// The font family of every text: the bundled DejaVu Sans in files, the browser's sans-serif
/// on a canvas.
const FAMILY: &str = "sans-serif";

/// Line colour of each controller.
pub fn color(c: ControllerName) -> RGBColor {
    match c {
        ControllerName::Dsac => RGBColor(31, 119, 180),
        ControllerName::Dmsac => RGBColor(214, 39, 40),
        ControllerName::Fuzzy => RGBColor(44, 160, 44),
    }
}

/// Every `k`-th row and the last, so that a line has at most about `max_points` points.
fn decimate(rows: &[Row], max_points: usize) -> impl Iterator<Item = &Row> {
    let k = rows.len().div_ceil(max_points.max(1)).max(1);
    let last = rows.last().filter(|_| !(rows.len() - 1).is_multiple_of(k));
    rows.iter().step_by(k).chain(last)
}

/// What drawing a figure gives: nothing, or the backend's error in words.
pub type DrawResult = Result<(), String>;

fn err<E: std::fmt::Display>(e: E) -> String {
    format!("drawing failed: {e}")
}

/// A series of one chart.
struct Line<'a> {
    label: &'a str,
    color: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

struct Chart<'a> {
    title: &'a str,
    x_desc: &'a str,
    y_desc: &'a str,
    x: (f64, f64),
    y: (f64, f64),
    lines: Vec<Line<'a>>,
    marks: Vec<(f64, f64)>,
    /// Small grey points (e.g. every evaluation of a search), under the lines.
    dots: Vec<(f64, f64)>,
    legend: SeriesLabelPosition,
}

/// A tick label as plotters prints it, but never `-0.0` (a tick at a tiny negative rounding of 0).
fn tick(v: &f64) -> String {
    let text = plotters::data::float::FloatPrettyPrinter {
        allow_scientific: false,
        min_decimal: 1,
        max_decimal: 5,
    }
    .print(*v);
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let span = (hi - lo).abs().max(1e-6);
    (lo - 0.05 * span, hi + 0.05 * span)
}

fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    if lo.is_finite() {
        padded(lo, hi)
    } else {
        (-1.0, 1.0)
    }
}

/// The axes of a chart in `area`: its title, axis names, ranges and light grid.
fn framed<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    x: (f64, f64),
    y: (f64, f64),
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, String>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FAMILY, 26))
        .margin(18)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style((FAMILY, 17))
        .axis_desc_style((FAMILY, 20))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

fn draw_chart<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: &Chart) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let mut chart = framed(area, c.title, (c.x_desc, c.y_desc), c.x, c.y)?;
    if !c.dots.is_empty() {
        let grey = RGBColor(150, 150, 150).filled();
        chart
            .draw_series(c.dots.iter().map(|&p| Circle::new(p, 2, grey)))
            .map_err(err)?;
    }
    for l in &c.lines {
        let style = l.color.stroke_width(2);
        let anno = if l.dashed {
            chart
                .draw_series(DashedLineSeries::new(
                    l.points.iter().copied(),
                    10,
                    7,
                    style,
                ))
                .map_err(err)?
        } else {
            chart
                .draw_series(LineSeries::new(l.points.iter().copied(), style))
                .map_err(err)?
        };
        if !l.label.is_empty() {
            let color = l.color;
            anno.label(l.label).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
            });
        }
    }
    if !c.marks.is_empty() {
        chart
            .draw_series(
                c.marks
                    .iter()
                    .map(|&p| Cross::new(p, 7, BLACK.stroke_width(2))),
            )
            .map_err(err)?;
    }
    if c.lines.iter().all(|l| l.label.is_empty()) {
        return Ok(());
    }
    chart
        .configure_series_labels()
        .label_font((FAMILY, 18))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(c.legend.clone())
        .draw()
        .map_err(err)?;
    Ok(())
}

/// The axis names of a path's plane: the task axes for two of them, (u, v) in a plane of three.
fn plane_axes(path: &TaskPath) -> [&'static str; 2] {
    if path.axes() == 2 {
        ["x", "y"]
    } else {
        ["u", "v"]
    }
}

/// `<controller>-path`: the end-effector path against the dashed desired path, in the path's
/// plane, and a second panel magnifying the first corner of a square (the start of a circle) so
/// that an overshoot of a few centimetres is visible.
pub fn path_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    run: &Run,
    path: &TaskPath,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let (left, right) = root.split_horizontally(root.dim_in_pixel().0 / 2);
    let name = run.controller.label();
    let [a, b] = plane_axes(path);
    let (a_desc, b_desc) = (format!("{a} [m]"), format!("{b} [m]"));
    let in_plane = |r: &Row| {
        let p = path.to_plane(r.p.as_slice());
        (p.x, p.y)
    };
    let actual: Vec<(f64, f64)> = decimate(&run.rows, 6000).map(in_plane).collect();
    let desired = path.outline();
    // Equal scales on both axes: one span for both.
    let (x0, x1) = bounds(desired.iter().chain(&actual).map(|p| p.0));
    let (y0, y1) = bounds(desired.iter().chain(&actual).map(|p| p.1));
    let span = (x1 - x0).max(y1 - y0) / 2.0;
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let title = format!("{name}: end-effector path");
    draw_chart(
        &left,
        &Chart {
            title: &title,
            x_desc: &a_desc,
            y_desc: &b_desc,
            x: (cx - span, cx + span),
            y: (cy - span, cy + span),
            lines: vec![
                Line {
                    label: "desired",
                    color: BLACK,
                    dashed: true,
                    points: desired.clone(),
                },
                Line {
                    label: name,
                    color: color(run.controller),
                    dashed: false,
                    points: actual,
                },
            ],
            marks: vec![],
            dots: vec![],
            legend: SeriesLabelPosition::MiddleMiddle,
        },
    )?;
    // The zoom: the first corner, wide enough for the largest overshoot or error seen there.
    let (c, what) = match path.corners() {
        Some(corners) => (corners.corner(1), "corner"),
        None => (path.to_plane(path.start().as_slice()), "start"),
    };
    let o = run.metrics.overshoot_m.unwrap_or([0.0; 3]);
    // Zoom limits in proportion to the path: 5 cm to 2 m for the paper's 12.6 m square.
    let size = (x1 - x0).max(y1 - y0);
    let (lo, hi) = ((size / 250.0).min(0.05), (size / 6.0).min(2.0));
    let half = (2.0 * o[0].max(o[1]).max(o[2])).clamp(lo, hi);
    let near: Vec<(f64, f64)> = run
        .rows
        .iter()
        .map(in_plane)
        .filter(|p| (p.0 - c.x).abs() < 1.5 * half && (p.1 - c.y).abs() < 1.5 * half)
        .collect();
    let digits = if size >= 10.0 { 1 } else { 3 };
    let title = format!("{what} ({:.digits$}, {:.digits$}) magnified", c.x, c.y);
    draw_chart(
        &right,
        &Chart {
            title: &title,
            x_desc: &a_desc,
            y_desc: &b_desc,
            x: (c.x - half, c.x + half),
            y: (c.y - half, c.y + half),
            lines: vec![
                Line {
                    label: "desired",
                    color: BLACK,
                    dashed: true,
                    points: desired,
                },
                Line {
                    label: name,
                    color: color(run.controller),
                    dashed: false,
                    points: near,
                },
            ],
            marks: vec![(c.x, c.y)],
            dots: vec![],
            legend: SeriesLabelPosition::LowerRight,
        },
    )
}

/// A run as a figure draws it: its legend entry and colour.
#[derive(Clone, Copy)]
pub struct Trace<'a> {
    /// The run.
    pub run: &'a Run,
    /// Its legend entry.
    pub label: &'a str,
    /// Its colour.
    pub color: RGBColor,
    /// Dashed instead of solid.
    pub dashed: bool,
}

impl<'a> Trace<'a> {
    /// The run in its controller's name and colour.
    pub fn of(run: &'a Run) -> Self {
        Self {
            run,
            label: run.controller.label(),
            color: color(run.controller),
            dashed: false,
        }
    }
}

/// `<controller>-errors`: the position errors in the path's plane (x_d − x and y_d − y for two
/// task axes; along u and v for three, and a third panel with the end-effector's distance from
/// the plane) against time.
pub fn errors_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    traces: &[Trace],
    title: &str,
    path: &TaskPath,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let [a, b] = plane_axes(path);
    // One panel per plane axis, and the distance from the plane for three task axes.
    let panels = grid(root, path.axes());
    let t_end = t_end(traces);
    // Errors in plane coordinates; for two task axes exactly x_d − x and y_d − y.
    let error = |r: &Row, panel: usize| match (path.axes(), panel) {
        (2, 0) => r.pd.at(0) - r.p.at(0),
        (2, _) => r.pd.at(1) - r.p.at(1),
        (_, 2) => path.out_of_plane(r.p.as_slice()),
        (_, k) => {
            let (d, p) = (
                path.to_plane(r.pd.as_slice()),
                path.to_plane(r.p.as_slice()),
            );
            if k == 0 { d.x - p.x } else { d.y - p.y }
        }
    };
    let names = [
        (
            format!("{a}_d − {a} [m]"),
            format!("{title}: {a} position error"),
        ),
        (
            format!("{b}_d − {b} [m]"),
            format!("{title}: {b} position error"),
        ),
        (
            "distance [m]".to_string(),
            format!("{title}: distance from the path's plane (along u × v)"),
        ),
    ];
    for (panel, (area, (desc, t))) in panels.iter().zip(&names).enumerate() {
        let lines: Vec<Line> = traces
            .iter()
            .map(|t| Line {
                label: t.label,
                color: t.color,
                dashed: t.dashed,
                points: decimate(&t.run.rows, 6000)
                    .map(|r| (r.t, error(r, panel)))
                    .collect(),
            })
            .collect();
        time_panel(area, t, desc, t_end, lines)?;
    }
    Ok(())
}

/// A figure of several panels in a grid: one column up to three panels, else two.
fn grid<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: usize,
) -> Vec<DrawingArea<DB, Shift>> {
    let cols = if panels <= 3 { 1 } else { 2 };
    let rows = panels.div_ceil(cols).max(1);
    root.split_evenly((rows, cols))
}

/// The last time of any trace \[s\].
fn t_end(traces: &[Trace]) -> f64 {
    traces
        .iter()
        .filter_map(|t| t.run.rows.last())
        .map(|r| r.t)
        .fold(0.0, f64::max)
        .max(1e-3)
}

/// A panel of `lines` against time from 0 to `t_end`, the y range fitted to their finite values.
fn time_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_desc: &str,
    t_end: f64,
    lines: Vec<Line>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let y = bounds(
        lines
            .iter()
            .flat_map(|l| l.points.iter().map(|p| p.1))
            .filter(|v| v.is_finite()),
    );
    draw_chart(
        area,
        &Chart {
            title,
            x_desc: "t [s]",
            y_desc,
            x: (0.0, t_end),
            y,
            lines,
            marks: vec![],
            dots: vec![],
            legend: SeriesLabelPosition::UpperRight,
        },
    )
}

/// The joint torques τ_i against time, one panel per joint, one line per trace.
pub fn torques_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    traces: &[Trace],
    joints: usize,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let t_end = t_end(traces);
    for (i, area) in grid(root, joints).iter().enumerate().take(joints) {
        let lines: Vec<Line> = traces
            .iter()
            .map(|t| Line {
                label: t.label,
                color: t.color,
                dashed: t.dashed,
                points: decimate(&t.run.rows, 6000)
                    .map(|r| (r.t, r.tau.as_slice().get(i).copied().unwrap_or(f64::NAN)))
                    .collect(),
            })
            .collect();
        let (title, desc) = (
            format!("joint {} torque", i + 1),
            format!("τ{} [N·m]", i + 1),
        );
        time_panel(area, &title, &desc, t_end, lines)?;
    }
    Ok(())
}

/// Colours of the 2P channels of a gain (positions, then velocities), beyond the controllers'.
const CHANNEL_COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// The adaptive gains against time (docs/model.md §5–6): one panel per gain of each trace's
/// controller (DSAC's K_e, K_x, K_u; DMSAC's K_e; the fuzzy h_i φ_i), one line per channel — the
/// total k_P + k_I of each task axis's position and velocity channel. `axes` names the task axes.
pub fn gains_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    traces: &[Trace],
    axes: &[&str],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let t_end = t_end(traces);
    let channels: Vec<String> = axes
        .iter()
        .map(|a| a.to_string())
        .chain(axes.iter().map(|a| format!("{a}_dot")))
        .collect();
    let panels: Vec<(&Trace, usize, &str)> = traces
        .iter()
        .flat_map(|t| {
            t.run
                .gain_groups
                .iter()
                .enumerate()
                .map(move |(g, name)| (t, g, *name))
        })
        .collect();
    for (area, (trace, g, group)) in grid(root, panels.len()).iter().zip(&panels) {
        let run = trace.run;
        let per_row = run.gain_groups.len() * channels.len();
        let stride = run.rows.len().div_ceil(3000).max(1);
        let lines: Vec<Line> = channels
            .iter()
            .zip(CHANNEL_COLORS.iter().cycle())
            .enumerate()
            .map(|(c, (name, color))| Line {
                label: name,
                color: *color,
                dashed: false,
                points: run
                    .rows
                    .iter()
                    .enumerate()
                    .step_by(stride)
                    .filter_map(|(k, r)| {
                        let v = run.gains.get(k * per_row + g * channels.len() + c)?;
                        Some((r.t, *v))
                    })
                    .collect(),
            })
            .collect();
        let title = format!("{}: {group}", trace.label);
        time_panel(area, &title, "gain", t_end, lines)?;
    }
    Ok(())
}

/// A square view `(x, y)` ranges around `points` with equal scales, padded.
pub fn square_view(points: impl Iterator<Item = (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let points: Vec<(f64, f64)> = points
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    let (x0, x1) = bounds(points.iter().map(|p| p.0));
    let (y0, y1) = bounds(points.iter().map(|p| p.1));
    let span = (x1 - x0).max(y1 - y0) / 2.0;
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    ((cx - span, cx + span), (cy - span, cy + span))
}

/// One frame of an arm moving along its path, in the path's plane: the desired path dashed, the
/// end-effector's trail so far, and the arm's links (`skeleton`: base, joints, tip) in `view`.
pub struct ArmFrame<'a> {
    /// The title (controller and time).
    pub title: &'a str,
    /// The plot ranges, fixed over an animation.
    pub view: ((f64, f64), (f64, f64)),
    /// The arm's points in the plane: base, each joint, the tip.
    pub skeleton: &'a [(f64, f64)],
    /// The tip's path so far.
    pub trail: Vec<(f64, f64)>,
    /// The controller's colour.
    pub color: RGBColor,
}

/// Draws an [`ArmFrame`].
pub fn arm_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    path: &TaskPath,
    frame: &ArmFrame,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let [a, b] = plane_axes(path);
    let (a_desc, b_desc) = (format!("{a} [m]"), format!("{b} [m]"));
    let links = RGBColor(60, 60, 60);
    let mut chart = framed(
        root,
        frame.title,
        (&a_desc, &b_desc),
        frame.view.0,
        frame.view.1,
    )?;
    chart
        .draw_series(DashedLineSeries::new(
            path.outline(),
            10,
            7,
            BLACK.stroke_width(2),
        ))
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            frame.trail.iter().copied(),
            frame.color.stroke_width(2),
        ))
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            frame.skeleton.iter().copied(),
            links.stroke_width(7),
        ))
        .map_err(err)?;
    chart
        .draw_series(
            frame
                .skeleton
                .iter()
                .map(|&p| Circle::new(p, 7, links.filled())),
        )
        .map_err(err)?;
    if let Some(&tip) = frame.skeleton.last() {
        chart
            .draw_series(std::iter::once(Circle::new(tip, 8, frame.color.filled())))
            .map_err(err)?;
    }
    Ok(())
}

/// The normalized fuzzy system as fuzzy-logic tools show it: the 9 input and 5 output membership
/// functions, and the input–output curve (exact and table).
pub fn membership_figure<DB: DrawingBackend, const N: usize, const P: usize>(
    root: &DrawingArea<DB, Shift>,
    fuzzy: &FuzzyLaw<f64, N, P>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let panels = root.split_evenly((1, 3));
    let fls = fuzzy.fls();
    let grid = |lo: f64, hi: f64| (0..=500).map(move |i| lo + (hi - lo) * f64::from(i) / 500.0);
    let palette = |j: usize| Palette99::pick(j).to_rgba();
    let rgb = |c: RGBAColor| RGBColor(c.0, c.1, c.2);
    let inputs: Vec<Line> = (0..9)
        .map(|j| Line {
            label: "",
            color: rgb(palette(j)),
            dashed: false,
            points: grid(-1.25, 1.25)
                .map(|x| (x, fls.input_memberships(x).get(j).copied().unwrap_or(0.0)))
                .collect(),
        })
        .collect();
    let outputs: Vec<Line> = (0..5)
        .map(|j| Line {
            label: "",
            color: rgb(palette(j)),
            dashed: false,
            points: grid(0.0, 1.0)
                .map(|y| (y, fls.output_memberships(y).get(j).copied().unwrap_or(0.0)))
                .collect(),
        })
        .collect();
    let curve = vec![
        Line {
            label: "exact",
            color: BLACK,
            dashed: false,
            points: grid(-1.25, 1.25).map(|x| (x, fls.exact(x))).collect(),
        },
        Line {
            label: "table",
            color: RGBColor(255, 127, 14),
            dashed: true,
            points: grid(-1.25, 1.25)
                .map(|x| (x, fuzzy.table().eval(x)))
                .collect(),
        },
    ];
    let [a, b, c] = [panels.first(), panels.get(1), panels.get(2)];
    let (Some(a), Some(b), Some(c)) = (a, b, c) else {
        return Err("cannot split the figure".into());
    };
    let charts = [
        (
            a,
            "9 input MFs (normalized error)",
            "g_i e_i",
            "membership",
            (-1.25, 1.25),
            inputs,
        ),
        (
            b,
            "5 output MFs (normalized gain)",
            "φ",
            "membership",
            (0.0, 1.0),
            outputs,
        ),
        (
            c,
            "input–output curve",
            "g_i e_i",
            "φ(g_i e_i)",
            (-1.25, 1.25),
            curve,
        ),
    ];
    for (area, title, x_desc, y_desc, x, lines) in charts {
        draw_chart(
            area,
            &Chart {
                title,
                x_desc,
                y_desc,
                x,
                y: (-0.02, 1.05),
                lines,
                marks: vec![],
                dots: vec![],
                legend: SeriesLabelPosition::LowerRight,
            },
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_never_print_negative_zero() {
        assert_eq!(tick(&-0.0), "0.0");
        assert_eq!(tick(&-1e-12), "0.0");
        assert_eq!(tick(&-0.5), "-0.5");
        assert_eq!(tick(&2.0), "2.0");
    }
}
