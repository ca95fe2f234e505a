//! Figures in the spirit of the paper's Figs. 1–6, drawn on any plotters backend: [`files`]
//! writes them as PNG and SVG with a bundled font (no system font or library needed); the
//! browser playground (crates/web) draws the same figures on HTML canvases.

#[cfg(feature = "host")]
pub mod files;
pub mod stroke;

use plotters::chart::SeriesAnno;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use sac_adapt::FuzzyLaw;

use crate::log::Row;
use crate::path::TaskPath;
use crate::run::{ControllerName, Run};

#[cfg(feature = "host")]
pub use self::files::{
    ERRORS_FIGURE_SIZE, PATH_FIGURE_SIZE, PngBackend, register_font, write_campaign_figure,
    write_figures, write_membership_figure, write_tune_figures,
};
pub use self::stroke::SolidStrokes;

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

/// What drawing a figure gives: nothing, or [`Error::Draw`](crate::Error::Draw) with the
/// backend's error in words.
pub type DrawResult = Result<(), crate::Error>;

fn err<E: std::fmt::Display>(e: E) -> crate::Error {
    crate::Error::Draw(e.to_string())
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

/// The pieces of the polyline `points` inside the rectangle `x` × `y` (edges included): the line
/// is split where it leaves the rectangle, each crossing interpolated onto the edge, so that two
/// stretches inside are never joined by a chord the line did not travel. A point that is not
/// finite splits the line too. Points inside are kept as they are; pieces of one point are dropped.
pub fn clip(points: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let mut pieces = Vec::new();
    let mut piece: Vec<(f64, f64)> = Vec::new();
    let mut close = |piece: &mut Vec<(f64, f64)>| {
        if piece.len() > 1 {
            pieces.push(std::mem::take(piece));
        }
        piece.clear();
    };
    for pair in points.windows(2) {
        let &[a, b] = pair else { continue };
        let span = if finite(&a) && finite(&b) {
            within_segment(a, b, x, y)
        } else {
            None
        };
        let Some((t0, t1)) = span else {
            close(&mut piece);
            continue;
        };
        let at = |t: f64| match t {
            0.0 => a,
            1.0 => b,
            _ => (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)),
        };
        if piece.last() != Some(&at(t0)) {
            // A piece starts (where the segment enters, or at its first point).
            close(&mut piece);
            piece.push(at(t0));
        }
        if at(t1) != at(t0) {
            piece.push(at(t1));
        }
        if t1 < 1.0 {
            close(&mut piece);
        }
    }
    close(&mut piece);
    pieces
}

/// The stretch t0..t1 (0 ≤ t0 ≤ t1 ≤ 1) of the segment a + t (b − a) inside `x` × `y`, if any
/// (Liang–Barsky).
fn within_segment(
    a: (f64, f64),
    b: (f64, f64),
    x: (f64, f64),
    y: (f64, f64),
) -> Option<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    // Each edge as p t ≤ q: the segment is inside that edge's half-plane for those t.
    for (p, q) in [
        (-dx, a.0 - x.0),
        (dx, x.1 - a.0),
        (-dy, a.1 - y.0),
        (dy, y.1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else if p < 0.0 {
            t0 = t0.max(q / p);
        } else {
            t1 = t1.min(q / p);
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// The axes of a chart in `area`: its title, axis names, ranges and light grid.
fn framed<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    x: (f64, f64),
    y: (f64, f64),
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, crate::Error>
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

/// The legend entry of `line` on its series.
fn legend<DB: DrawingBackend>(anno: &mut SeriesAnno<'_, DB>, line: &Line) {
    let color = line.color;
    anno.label(line.label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3)));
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
        // Only what lies in the chart's ranges, piece by piece (plotters would pull a point
        // outside onto the frame, and one line would join the pieces across the gap).
        let pieces = clip(&l.points, c.x, c.y);
        // The legend entry goes with the first piece (or with nothing drawn, if none).
        let mut label = !l.label.is_empty();
        for piece in pieces {
            let anno = if l.dashed {
                chart
                    .draw_series(DashedLineSeries::new(piece, 10, 7, style))
                    .map_err(err)?
            } else {
                chart
                    .draw_series(LineSeries::new(piece, style))
                    .map_err(err)?
            };
            if std::mem::take(&mut label) {
                legend(anno, l);
            }
        }
        if label {
            let none = std::iter::empty::<PathElement<(f64, f64)>>();
            legend(chart.draw_series(none).map_err(err)?, l);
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
    // Every row: the chart keeps what lies in the window, a piece for each visit.
    let actual: Vec<(f64, f64)> = run.rows.iter().map(in_plane).collect();
    let digits = if size >= 10.0 { 1 } else { 3 };
    let title = format!("{what} ({:.digits$}, {:.digits$}) magnified", c.x, c.y);
    magnified(
        &right,
        &title,
        (&a_desc, &b_desc),
        ((c.x, c.y), half),
        desired,
        Line {
            label: name,
            color: color(run.controller),
            dashed: false,
            points: actual,
        },
    )
}

/// The zoom panel of a path figure: the window of half-width `half` around `centre`, the
/// desired path dashed, the `actual` path (both clipped to the window), and a cross at `centre`.
fn magnified<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    (x_desc, y_desc): (&str, &str),
    (centre, half): ((f64, f64), f64),
    desired: Vec<(f64, f64)>,
    actual: Line,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    draw_chart(
        area,
        &Chart {
            title,
            x_desc,
            y_desc,
            x: (centre.0 - half, centre.0 + half),
            y: (centre.1 - half, centre.1 + half),
            lines: vec![
                Line {
                    label: "desired",
                    color: BLACK,
                    dashed: true,
                    points: desired,
                },
                actual,
            ],
            marks: vec![centre],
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
    let (x, y) = frame.view;
    for piece in clip(&path.outline(), x, y) {
        chart
            .draw_series(DashedLineSeries::new(piece, 10, 7, BLACK.stroke_width(2)))
            .map_err(err)?;
    }
    for piece in clip(&frame.trail, x, y) {
        chart
            .draw_series(LineSeries::new(piece, frame.color.stroke_width(2)))
            .map_err(err)?;
    }
    for piece in clip(frame.skeleton, x, y) {
        chart
            .draw_series(LineSeries::new(piece, links.stroke_width(7)))
            .map_err(err)?;
    }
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
        return Err(crate::Error::Draw("cannot split the figure".into()));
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
#[allow(clippy::indexing_slicing, clippy::unwrap_used)]
mod tests {
    use super::*;
    use plotters_backend::{
        BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
    };
    use std::cell::RefCell;
    use std::convert::Infallible;
    use std::rc::Rc;

    #[test]
    fn ticks_never_print_negative_zero() {
        assert_eq!(tick(&-0.0), "0.0");
        assert_eq!(tick(&-1e-12), "0.0");
        assert_eq!(tick(&-0.5), "-0.5");
        assert_eq!(tick(&2.0), "2.0");
    }

    #[test]
    fn clipping_splits_a_line_at_the_window_edges() {
        let w = ((0.0, 1.0), (0.0, 1.0));
        // Inside, out through the right edge, back in through it, out through the top.
        let line = [(0.5, 0.5), (1.5, 0.5), (1.5, 0.25), (0.5, 0.25), (0.5, 2.5)];
        assert_eq!(
            clip(&line, w.0, w.1),
            [
                vec![(0.5, 0.5), (1.0, 0.5)],
                vec![(1.0, 0.25), (0.5, 0.25), (0.5, 1.0)]
            ]
        );
        // A line wholly inside is kept as it is; one crossing the window is cut to it.
        let inside = [(0.1, 0.1), (0.9, 0.2), (0.3, 0.3)];
        assert_eq!(clip(&inside, w.0, w.1), [inside.to_vec()]);
        assert_eq!(
            clip(&[(-1.0, 0.5), (2.0, 0.5)], w.0, w.1),
            [vec![(0.0, 0.5), (1.0, 0.5)]]
        );
        // Outside, a corner touched, a point that is not finite: nothing drawn, or a split.
        assert!(clip(&[(2.0, 2.0), (3.0, 0.5)], w.0, w.1).is_empty());
        assert!(clip(&[(1.0, 2.0), (2.0, 1.0)], w.0, w.1).is_empty());
        let nan = [
            (0.1, 0.1),
            (0.2, 0.2),
            (f64::NAN, 0.5),
            (0.3, 0.3),
            (0.4, 0.4),
        ];
        assert_eq!(clip(&nan, w.0, w.1).len(), 2);
    }

    /// A backend that keeps the paths drawn (their colour, width and pixels), and nothing else.
    #[derive(Default)]
    struct Recorder {
        paths: Rc<RefCell<Vec<Drawn>>>,
    }

    /// A path's colour, width and pixels.
    type Drawn = ((u8, u8, u8), u32, Vec<BackendCoord>);

    impl DrawingBackend for Recorder {
        type ErrorType = Infallible;

        fn get_size(&self) -> (u32, u32) {
            (800, 800)
        }

        fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Infallible>> {
            Ok(())
        }

        fn present(&mut self) -> Result<(), DrawingErrorKind<Infallible>> {
            Ok(())
        }

        fn draw_pixel(
            &mut self,
            _: BackendCoord,
            _: BackendColor,
        ) -> Result<(), DrawingErrorKind<Infallible>> {
            Ok(())
        }

        fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
            &mut self,
            path: I,
            style: &S,
        ) -> Result<(), DrawingErrorKind<Infallible>> {
            let c = style.color().rgb;
            let points = path.into_iter().collect();
            self.paths
                .borrow_mut()
                .push((c, style.stroke_width(), points));
            Ok(())
        }

        fn draw_text<T: BackendTextStyle>(
            &mut self,
            _: &str,
            _: &T,
            _: BackendCoord,
        ) -> Result<(), DrawingErrorKind<Infallible>> {
            Ok(())
        }

        fn estimate_text_size<T: BackendTextStyle>(
            &self,
            text: &str,
            _: &T,
        ) -> Result<(u32, u32), DrawingErrorKind<Infallible>> {
            Ok((8 * text.len() as u32, 16))
        }
    }

    #[cfg(feature = "host")]
    #[test]
    fn a_path_that_leaves_and_re_enters_the_zoom_window_draws_two_pieces() {
        // In the window of half-width 1 around the origin: right along v = 0.5, out through the
        // right edge, down outside it to v = −0.5, back in and left (in steps of 0.004).
        let steps = |from: (f64, f64), to: (f64, f64)| {
            (0..500).map(move |k| {
                let s = f64::from(k) / 500.0;
                (from.0 + s * (to.0 - from.0), from.1 + s * (to.1 - from.1))
            })
        };
        let actual: Vec<(f64, f64)> = steps((-0.5, 0.5), (1.6, 0.5))
            .chain(steps((1.6, 0.5), (1.6, -0.5)))
            .chain(steps((1.6, -0.5), (-0.5, -0.5)))
            .collect();
        let color = RGBColor(31, 119, 180);
        register_font();
        let recorder = Recorder::default();
        let paths = Rc::clone(&recorder.paths);
        {
            let area = recorder.into_drawing_area();
            let line = Line {
                label: "test",
                color,
                dashed: false,
                points: actual,
            };
            let square = vec![
                (-0.5, 0.5),
                (0.5, 0.5),
                (0.5, -0.5),
                (-0.5, -0.5),
                (-0.5, 0.5),
            ];
            magnified(&area, "zoom", ("u", "v"), ((0.0, 0.0), 1.0), square, line).unwrap();
        }
        let paths = paths.borrow();
        let pieces: Vec<&Vec<BackendCoord>> = paths
            .iter()
            .filter(|(c, w, _)| *c == (color.0, color.1, color.2) && *w == 2)
            .map(|(_, _, p)| p)
            .collect();
        assert_eq!(pieces.len(), 2, "{pieces:?}");
        // Each piece moves a few pixels at a time (one step is under 2 px): no chord.
        for piece in &pieces {
            for s in piece.windows(2) {
                let d = f64::from((s[1].0 - s[0].0).pow(2) + (s[1].1 - s[0].1).pow(2)).sqrt();
                assert!(d < 3.0, "a segment of {d:.0} px: {:?} to {:?}", s[0], s[1]);
            }
        }
        // The first leaves and the second enters on the window's right edge, a distance apart.
        let (out, back) = (*pieces[0].last().unwrap(), pieces[1][0]);
        let right = pieces.iter().flat_map(|p| p.iter()).map(|p| p.0).max();
        assert_eq!((Some(out.0), Some(back.0)), (right, right));
        assert!(back.1 - out.1 > 100, "{out:?} {back:?}");
    }
}
