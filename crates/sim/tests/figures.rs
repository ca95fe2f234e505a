//! The PNG figures show what the runs did: for every shipped scenario and controller, the path
//! figure (and the errors figure) drawn as the files are, on SVG and on the PNG bitmap; every
//! point of the run's line in the SVG must have a pixel of the run's colour within 2 px in the
//! PNG, and no line may jump (a chord between two visits of the zoom window).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

use plotters::prelude::*;
use sac_sim::plot::{
    ERRORS_FIGURE_SIZE, PATH_FIGURE_SIZE, PngBackend, Trace, errors_figure, path_figure,
    register_font,
};
use sac_sim::run::ControllerName;
use sac_sim::scenario::LoadedScenario;

/// The points of every polyline of `svg` stroked in `color`, `width` px wide.
fn polylines(svg: &str, color: RGBColor, width: u32) -> Vec<Vec<(i32, i32)>> {
    let stroke = format!(
        "stroke=\"#{:02X}{:02X}{:02X}\" stroke-width=\"{width}\"",
        color.0, color.1, color.2
    );
    svg.split("<polyline")
        .skip(1)
        .filter(|el| el.contains(&stroke))
        .map(|el| {
            let points = el.split("points=\"").nth(1).unwrap();
            let points = points.split('"').next().unwrap();
            points
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect()
        })
        .collect()
}

/// The centres of the black crosses of `svg` (a zoom's corner, drawn over the path): each is two
/// `<line>`s 2 px wide, their midpoint the centre.
fn marks(svg: &str) -> Vec<(i32, i32)> {
    svg.split("<line")
        .skip(1)
        .filter(|el| el.contains("stroke=\"#000000\" stroke-width=\"2\""))
        .map(|el| {
            let at = |k: &str| -> i32 {
                let v = el.split(&format!(" {k}=\"")).nth(1).unwrap();
                v.split('"').next().unwrap().parse().unwrap()
            };
            ((at("x1") + at("x2")) / 2, (at("y1") + at("y2")) / 2)
        })
        .collect()
}

/// A figure drawn twice, as SVG text and as the PNG's pixels (RGB).
fn drawn(
    size: (u32, u32),
    figure: impl Fn(&DrawingArea<SVGBackend, plotters::coord::Shift>),
    bitmap: impl Fn(&DrawingArea<PngBackend, plotters::coord::Shift>),
) -> (String, Vec<u8>) {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        figure(&root);
        root.present().unwrap();
    }
    let mut rgb = vec![0u8; 3 * (size.0 * size.1) as usize];
    {
        let root = PngBackend::with_buffer(&mut rgb, size).into_drawing_area();
        bitmap(&root);
        root.present().unwrap();
    }
    (svg, rgb)
}

/// The points of `lines` with no pixel of `color` within 2 px in `rgb` (a pixel under a legend's
/// white box, drawn after the lines, counts in the box's blend of the colour; points under a
/// cross of `marks`, also drawn after them, are not counted).
fn bare(
    lines: &[Vec<(i32, i32)>],
    marks: &[(i32, i32)],
    rgb: &[u8],
    size: (u32, u32),
    color: RGBColor,
) -> usize {
    let (w, h) = (size.0 as i32, size.1 as i32);
    let c = [color.0, color.1, color.2].map(f64::from);
    let under_legend = c.map(|v| 0.15 * v + 0.85 * 255.0);
    let is = |x: i32, y: i32, want: [f64; 3]| {
        (0..w).contains(&x) && (0..h).contains(&y) && {
            let i = 3 * (y * w + x) as usize;
            (0..3).all(|k| (f64::from(rgb[i + k]) - want[k]).abs() <= 8.0)
        }
    };
    lines
        .iter()
        .flatten()
        .filter(|p| {
            !marks
                .iter()
                .any(|m| (p.0 - m.0).abs() <= 7 && (p.1 - m.1).abs() <= 7)
        })
        .filter(|&&(x, y)| {
            !(-2..=2).any(|dy| {
                (-2..=2).any(|dx| is(x + dx, y + dy, c) || is(x + dx, y + dy, under_legend))
            })
        })
        .count()
}

/// The longest segment of `lines` [px].
fn longest(lines: &[Vec<(i32, i32)>]) -> f64 {
    lines
        .iter()
        .flat_map(|l| l.windows(2))
        .map(|s| f64::from((s[1].0 - s[0].0).pow(2) + (s[1].1 - s[0].1).pow(2)).sqrt())
        .fold(0.0, f64::max)
}

#[test]
fn every_shipped_scenario_s_png_figures_show_the_whole_path() {
    register_font();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 6, "{files:?}");
    let mut failures = Vec::new();
    for file in &files {
        let scenario = LoadedScenario::read(file).unwrap();
        let prepared = scenario.prepare_any().unwrap();
        let (runs, path) = (
            prepared.run_all(&ControllerName::ALL).unwrap(),
            *prepared.path(),
        );
        let stem = file.file_stem().unwrap().to_string_lossy();
        for run in &runs {
            let trace = Trace::of(run);
            let (svg, rgb) = drawn(
                PATH_FIGURE_SIZE,
                |a| path_figure(a, run, &path).unwrap(),
                |a| path_figure(a, run, &path).unwrap(),
            );
            let path_lines = polylines(&svg, trace.color, 2);
            let path_marks = marks(&svg);
            let (svg, rgb_errors) = drawn(
                ERRORS_FIGURE_SIZE,
                |a| errors_figure(a, &[trace], trace.label, &path).unwrap(),
                |a| errors_figure(a, &[trace], trace.label, &path).unwrap(),
            );
            let error_lines = polylines(&svg, trace.color, 2);
            for (figure, lines, marks, rgb, size) in [
                ("path", &path_lines, &path_marks, &rgb, PATH_FIGURE_SIZE),
                (
                    "errors",
                    &error_lines,
                    &vec![],
                    &rgb_errors,
                    ERRORS_FIGURE_SIZE,
                ),
            ] {
                let points: usize = lines.iter().map(Vec::len).sum();
                assert!(points > 100, "{stem} {}: {points} points", run.controller);
                let bare = bare(lines, marks, rgb, size, trace.color);
                let jump = longest(lines);
                eprintln!(
                    "{stem} {}-{figure}: {points} points, {bare} without a pixel within 2 px, \
                     longest segment {jump:.1} px",
                    run.controller
                );
                // A path moves a few pixels a row; an error curve may jump (a fault's step).
                if bare > 0 || (figure == "path" && jump > 60.0) {
                    failures.push(format!(
                        "{stem} {}-{figure}: {bare} of {points} points bare, a {jump:.0} px jump",
                        run.controller
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
