//! Figures in the spirit of the paper's Figs. 1–6, as PNG and SVG, with a bundled font (no
//! system font or library needed).

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use sac_adapt::FuzzyLaw;

use crate::campaign::CampaignMeta;
use crate::campaign::summary::SortedMetric;
use crate::limits::CAMPAIGN_FIGURE_POINTS;
use crate::log::Row;
use crate::path::TaskPath;
use crate::run::{ControllerName, Run};

/// DejaVu Sans (free licence, `assets/DejaVuSans-LICENSE.txt`), registered as "sans-serif".
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bundled font is known-good; a failure would show as missing text, not a crash.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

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

type DrawResult = Result<(), String>;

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

fn draw_chart<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: &Chart) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .caption(c.title, (FAMILY, 26))
        .margin(18)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(c.x.0..c.x.1, c.y.0..c.y.1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(c.x_desc)
        .y_desc(c.y_desc)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style((FAMILY, 17))
        .axis_desc_style((FAMILY, 20))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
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
fn path_figure<DB: DrawingBackend>(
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

/// `<controller>-errors`: the position errors in the path's plane (x_d − x and y_d − y for two
/// task axes; along u and v for three, and a third panel with the end-effector's distance from
/// the plane) against time.
/// A run as a figure draws it: its legend entry and colour.
#[derive(Clone, Copy)]
struct Trace<'a> {
    run: &'a Run,
    label: &'a str,
    color: RGBColor,
    dashed: bool,
}

impl<'a> Trace<'a> {
    /// The run in its controller's name and colour.
    fn of(run: &'a Run) -> Self {
        Self {
            run,
            label: run.controller.label(),
            color: color(run.controller),
            dashed: false,
        }
    }
}

fn errors_figure<DB: DrawingBackend>(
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
    let panels: Vec<DrawingArea<DB, Shift>> = if path.axes() == 2 {
        let (top, bottom) = root.split_vertically(root.dim_in_pixel().1 / 2);
        vec![top, bottom]
    } else {
        root.split_evenly((3, 1))
    };
    let t_end = traces
        .iter()
        .filter_map(|t| t.run.rows.last())
        .map(|r| r.t)
        .fold(0.0, f64::max);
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
        let y = bounds(lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)));
        draw_chart(
            area,
            &Chart {
                title: t,
                x_desc: "t [s]",
                y_desc: desc,
                x: (0.0, t_end.max(1e-3)),
                y,
                lines,
                marks: vec![],
                dots: vec![],
                legend: SeriesLabelPosition::UpperRight,
            },
        )?;
    }
    Ok(())
}

/// Draws `$figure` twice, to `<dir>/<name>.png` and `<dir>/<name>.svg`.
macro_rules! render {
    ($dir:expr, $name:expr, $size:expr, $figure:ident ( $($arg:expr),* )) => {{
        let png = $dir.join(format!("{}.png", $name));
        let root = BitMapBackend::new(&png, $size).into_drawing_area();
        $figure(&root, $($arg),*)?;
        root.present().map_err(err)?;
        let svg = $dir.join(format!("{}.svg", $name));
        let root = SVGBackend::new(&svg, $size).into_drawing_area();
        $figure(&root, $($arg),*)?;
        root.present().map_err(err)?;
    }};
}

/// Writes every figure of `runs` into `dir`: `<c>-path`, `<c>-errors` and `comparison`.
pub fn write_figures(dir: &Path, runs: &[Run], path: &TaskPath) -> DrawResult {
    register_font();
    for run in runs {
        let c = run.controller.as_str();
        render!(
            dir,
            format!("{c}-path"),
            (1600, 800),
            path_figure(run, path)
        );
        render!(
            dir,
            format!("{c}-errors"),
            (1400, 900),
            errors_figure(&[Trace::of(run)], run.controller.label(), path)
        );
    }
    let all: Vec<Trace> = runs.iter().map(Trace::of).collect();
    render!(
        dir,
        "comparison",
        (1400, 900),
        errors_figure(&all, "All controllers", path)
    );
    Ok(())
}

/// `tune-convergence`: the best score so far against the evaluations, the start's score, and
/// every evaluation's score as a grey point.
fn convergence_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    scores: &[f64],
    controller: ControllerName,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let mut best = f64::INFINITY;
    let points: Vec<(f64, f64)> = scores
        .iter()
        .enumerate()
        .filter_map(|(i, &s)| {
            best = best.min(s);
            best.is_finite().then_some((i as f64, best))
        })
        .collect();
    let n = scores.len().max(2) as f64 - 1.0;
    let mut lines = vec![Line {
        label: "best so far",
        color: color(controller),
        dashed: false,
        points,
    }];
    if let Some(&start) = scores.first().filter(|s| s.is_finite()) {
        lines.push(Line {
            label: "start (the file's values)",
            color: RGBColor(120, 120, 120),
            dashed: true,
            points: vec![(0.0, start), (n, start)],
        });
    }
    let y = bounds(lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)));
    // Every finite evaluation, up to twice the top of the best-so-far line (the rest is off
    // the chart; failed candidates have no score to draw).
    let top = 2.0 * y.1;
    let dots: Vec<(f64, f64)> = scores
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_finite() && **s <= top)
        .map(|(i, &s)| (i as f64, s))
        .collect();
    let y = (y.0, dots.iter().map(|d| d.1).fold(y.1, f64::max));
    let title = format!(
        "{}: tuning, best score against evaluations ({} evaluations)",
        controller.label(),
        scores.len()
    );
    draw_chart(
        root,
        &Chart {
            title: &title,
            x_desc: "evaluation",
            y_desc: "score",
            x: (0.0, n),
            y: (y.0.min(0.0), y.1),
            lines,
            marks: vec![],
            dots,
            legend: SeriesLabelPosition::UpperRight,
        },
    )
}

/// Writes the tuner's figures into `dir`: `tune-convergence` (best score against evaluations)
/// and `tune-comparison` (the position errors of the start and of the best).
pub fn write_tune_figures(
    dir: &Path,
    scores: &[f64],
    start: &Run,
    best: &Run,
    path: &TaskPath,
) -> DrawResult {
    register_font();
    let c = start.controller;
    render!(
        dir,
        "tune-convergence",
        (1400, 700),
        convergence_figure(scores, c)
    );
    let label = format!("{} tuned", c.label());
    let start_label = format!("{} start", c.label());
    let traces = [
        Trace {
            label: &start_label,
            color: RGBColor(120, 120, 120),
            dashed: true,
            ..Trace::of(start)
        },
        Trace {
            label: &label,
            ..Trace::of(best)
        },
    ];
    let title = format!("{}: before and after tuning", c.label());
    render!(
        dir,
        "tune-comparison",
        (1400, 900),
        errors_figure(&traces, &title, path)
    );
    Ok(())
}

/// The normalized fuzzy system as fuzzy-logic tools show it: the 9 input and 5 output membership
/// functions, and the input–output curve (exact and table).
fn membership_figure<DB: DrawingBackend, const N: usize, const P: usize>(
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

/// Writes `fuzzy-membership.png` and `.svg` into `dir`.
pub fn write_membership_figure<const N: usize, const P: usize>(
    dir: &Path,
    fuzzy: &FuzzyLaw<f64, N, P>,
) -> DrawResult {
    register_font();
    render!(
        dir,
        "fuzzy-membership",
        (1800, 600),
        membership_figure(fuzzy)
    );
    Ok(())
}

/// One campaign curve: the controller, sampled (value, rank) points, and the number of runs.
type CdfCurve = (ControllerName, Vec<(f64, usize)>, usize);

/// A campaign's sorted-CDF panel: for each controller, the fraction of runs whose metric is at
/// most x, against x on a logarithmic axis. Runs whose metric is not finite never count, so a
/// curve that stops below 1 shows the unbounded runs.
fn cdf_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    curves: &[CdfCurve],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    // Values below 0.1 mm are drawn at 0.1 mm (a log axis has no zero).
    const FLOOR: f64 = 1e-4;
    let (lo, hi) = curves
        .iter()
        .flat_map(|(_, v, _)| v.iter().map(|p| p.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v.max(FLOOR)), h.max(v.max(FLOOR)))
        });
    let (lo, hi) = if lo.is_finite() {
        (lo / 1.25, hi * 1.25)
    } else {
        (FLOOR, 1.0)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FAMILY, 26))
        .margin(18)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d((lo..hi).log_scale(), 0.0..1.02)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .x_labels(20)
        .x_label_formatter(&|v| {
            // Three significant digits, no float noise (0.30000000000000004).
            let digits = (2 - v.abs().log10().floor() as i32).clamp(0, 8) as usize;
            let text = format!("{v:.digits$}");
            if text.contains('.') {
                text.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                text
            }
        })
        .y_desc("fraction of runs ≤ x")
        .label_style((FAMILY, 17))
        .axis_desc_style((FAMILY, 20))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    for (name, values, total) in curves {
        let n = (*total).max(1) as f64;
        let mut points = Vec::with_capacity(2 * values.len());
        let mut below = 0;
        for &(v, rank) in values {
            let x = v.max(FLOOR);
            points.push((x, below as f64 / n));
            points.push((x, rank as f64 / n));
            below = rank;
        }
        let color = color(*name);
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))
            .map_err(err)?
            .label(name.label())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
            });
    }
    chart
        .configure_series_labels()
        .label_font((FAMILY, 18))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(err)?;
    Ok(())
}

/// `campaign-errors`: the distributions of RMS error and of the largest corner overshoot over a
/// campaign's runs, one sorted-CDF curve per controller, each sampled at no more than
/// [`CAMPAIGN_FIGURE_POINTS`] ranks (so the figure's size does not grow with the runs).
fn campaign_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    meta: &CampaignMeta,
    curves: &[Vec<SortedMetric>; 2],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let (left, right) = root.split_horizontally(root.dim_in_pixel().0 / 2);
    let panels = [
        (
            &left,
            "RMS position error over each run",
            "RMS |p − p_d| [m]",
            &curves[0],
        ),
        (
            &right,
            "largest corner overshoot of each run",
            "max overshoot [m]",
            &curves[1],
        ),
    ];
    for (area, title, x_desc, metric) in panels {
        let curves: Vec<CdfCurve> = metric
            .iter()
            .filter_map(|m| {
                let c = ControllerName::parse(&m.controller)?;
                let n = m.values.len();
                let finite: Vec<f64> = m.values.iter().copied().filter(|v| v.is_finite()).collect();
                Some((c, sample_ranks(&finite, CAMPAIGN_FIGURE_POINTS), n))
            })
            .collect();
        let title = format!("{title} ({} runs, seed {})", meta.runs, meta.seed);
        cdf_panel(area, &title, x_desc, &curves)?;
    }
    Ok(())
}

/// Up to `points` values of `sorted` at evenly spaced ranks, the last always included, each with
/// its rank (1-based: how many values are at or below it).
fn sample_ranks(sorted: &[f64], points: usize) -> Vec<(f64, usize)> {
    let n = sorted.len();
    let k = n.div_ceil(points.max(1)).max(1);
    let mut out: Vec<(f64, usize)> = (k..=n)
        .step_by(k)
        .filter_map(|r| sorted.get(r - 1).map(|&v| (v, r)))
        .collect();
    if !n.is_multiple_of(k) {
        out.extend(sorted.last().map(|&v| (v, n)));
    }
    out
}

/// Writes `campaign-errors.png` and `.svg` into `dir`.
pub fn write_campaign_figure(
    dir: &Path,
    meta: &CampaignMeta,
    curves: &[Vec<SortedMetric>; 2],
) -> DrawResult {
    register_font();
    render!(
        dir,
        "campaign-errors",
        (1600, 700),
        campaign_figure(meta, curves)
    );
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

    #[test]
    fn campaign_curves_keep_their_true_ranks() {
        let v: Vec<f64> = (1..=10_000).map(f64::from).collect();
        let s = sample_ranks(&v, 2_000);
        assert!(s.len() <= 2_001, "{}", s.len());
        assert!(s.iter().all(|&(v, r)| v == r as f64), "rank = value here");
        assert_eq!(s.last(), Some(&(10_000.0, 10_000)));
        assert_eq!(sample_ranks(&[3.0, 4.0], 2_000), [(3.0, 1), (4.0, 2)]);
        assert!(sample_ranks(&[], 10).is_empty());
    }
}
