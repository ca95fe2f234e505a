//! The figures as files: each drawn twice, to `<name>.png` and `<name>.svg`, with the bundled
//! font; and the figures only files have (the tuner's convergence, a campaign's distributions).

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use sac_adapt::FuzzyLaw;

use super::{
    Chart, DrawResult, FAMILY, Line, SolidStrokes, Trace, bounds, color, draw_chart, err,
    errors_figure, membership_figure, path_figure,
};
use crate::campaign::CampaignMeta;
use crate::campaign::summary::SortedMetric;
use crate::limits::CAMPAIGN_FIGURE_POINTS;
use crate::path::TaskPath;
use crate::run::{ControllerName, Run};

/// DejaVu Sans (free licence, `assets/DejaVuSans-LICENSE.txt`), registered as "sans-serif".
const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Registers the bundled font as "sans-serif" for the file backends (once; every `write_*`
/// function does it, and so must code that draws the figures on its own backend here).
pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bundled font is known-good; a failure would show as missing text, not a crash.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// Size of a `<controller>-path` figure \[px\].
pub const PATH_FIGURE_SIZE: (u32, u32) = (1600, 800);

/// Size of a `<controller>-errors` and of the `comparison` figure \[px\].
pub const ERRORS_FIGURE_SIZE: (u32, u32) = (1400, 900);

/// The backend of the PNG figures: plotters' bitmap, its wide lines drawn solid.
pub type PngBackend<'a> = SolidStrokes<BitMapBackend<'a>>;

impl<'a> PngBackend<'a> {
    /// A PNG file of `size` pixels at `path`, written when the drawing is presented.
    pub fn new(path: &'a Path, size: (u32, u32)) -> Self {
        SolidStrokes(BitMapBackend::new(path, size))
    }

    /// The same drawing into `buf`, `size` pixels of 3 bytes (RGB), row by row.
    pub fn with_buffer(buf: &'a mut [u8], size: (u32, u32)) -> Self {
        SolidStrokes(BitMapBackend::with_buffer(buf, size))
    }
}

/// Draws `$figure` twice, to `<dir>/<name>.png` and `<dir>/<name>.svg`.
macro_rules! render {
    ($dir:expr, $name:expr, $size:expr, $figure:ident ( $($arg:expr),* )) => {{
        let png = $dir.join(format!("{}.png", $name));
        let root = PngBackend::new(&png, $size).into_drawing_area();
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
            PATH_FIGURE_SIZE,
            path_figure(run, path)
        );
        render!(
            dir,
            format!("{c}-errors"),
            ERRORS_FIGURE_SIZE,
            errors_figure(&[Trace::of(run)], run.controller.label(), path)
        );
    }
    let all: Vec<Trace> = runs.iter().map(Trace::of).collect();
    render!(
        dir,
        "comparison",
        ERRORS_FIGURE_SIZE,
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
