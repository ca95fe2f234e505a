//! Wide lines that a pixel backend draws solid.
//!
//! plotters draws a path wider than one pixel, on a backend that has no stroke of its own (the
//! bitmap), as one polygon: the outline of the whole path, offset by half the width on either
//! side and rounded to whole pixels, filled by a scanline that flips inside/outside at every
//! crossing (the even–odd rule). Where that outline crosses itself, the rule empties the overlap:
//! two laps of a path that run within a line width of each other cancel (the line is drawn
//! hollow), and a path of thousands of sub-pixel steps, whose rounded offset points zigzag across
//! each other, opens holes along its length (the line is drawn broken). Vector backends (SVG, an
//! HTML canvas) stroke the path themselves and have neither defect.
//!
//! [`SolidStrokes`] wraps such a backend: a wide path whose outline is simple is filled exactly as
//! plotters fills it (the same pixels); one whose outline crosses itself is drawn as the union of
//! its segments, each a simple four-cornered polygon, with a disc at every joint, so that no
//! overlap can cancel and no joint can open.

use std::collections::HashMap;

use plotters::prelude::DrawingBackend;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

/// Pairs of outline edges [`simple`] tests at most; an outline that needs more counts as
/// crossing itself (it is then drawn segment by segment, which is always solid).
const MAX_PAIR_TESTS: usize = 20_000_000;

/// Side of the square cells [`simple`] sorts the outline's edges into \[px\].
const CELL: i32 = 8;

/// A pixel backend whose wide paths are drawn solid (see the module's text); everything else is
/// passed to the backend it wraps unchanged.
pub struct SolidStrokes<DB>(pub DB);

impl<DB: DrawingBackend> DrawingBackend for SolidStrokes<DB> {
    type ErrorType = DB::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let width = style.stroke_width();
        if width <= 1 || style.color().alpha == 0.0 {
            return self.0.draw_path(path, style);
        }
        let mut points: Vec<BackendCoord> = path.into_iter().collect();
        let whole = outline(&points, width);
        if simple(&whole) {
            // What plotters itself does with a wide path: the same polygon, the same pixels.
            return self.0.fill_polygon(whole, &style.color());
        }
        // Reduced to the pixel grid: consecutive points on one pixel are one point.
        points.dedup();
        for pair in points.windows(2) {
            self.0.fill_polygon(outline(pair, width), &style.color())?;
        }
        let radius = width.div_ceil(2);
        for &joint in points.iter().skip(1).take(points.len().saturating_sub(2)) {
            self.0.draw_circle(joint, radius, &style.color(), true)?;
        }
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_text(text, style, pos)
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.0.estimate_text_size(text, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.blit_bitmap(pos, size, src)
    }
}

/// The polygon plotters fills for `path` drawn `width` pixels wide.
fn outline(path: &[BackendCoord], width: u32) -> Vec<BackendCoord> {
    plotters_backend::rasterizer::polygonize(path, width)
}

/// Twice the signed area of the triangle a, b, c (> 0: counter-clockwise in these axes).
fn cross(a: BackendCoord, b: BackendCoord, c: BackendCoord) -> i64 {
    let (bx, by) = (i64::from(b.0 - a.0), i64::from(b.1 - a.1));
    let (cx, cy) = (i64::from(c.0 - a.0), i64::from(c.1 - a.1));
    bx * cy - by * cx
}

/// `true` when `p`, known to be on the line through a and b, lies within the segment a–b.
fn within(a: BackendCoord, b: BackendCoord, p: BackendCoord) -> bool {
    a.0.min(b.0) <= p.0 && p.0 <= a.0.max(b.0) && a.1.min(b.1) <= p.1 && p.1 <= a.1.max(b.1)
}

/// `true` when the closed segments a–b and c–d share a point.
fn meet(a: BackendCoord, b: BackendCoord, c: BackendCoord, d: BackendCoord) -> bool {
    let (d1, d2) = (cross(a, b, c), cross(a, b, d));
    let (d3, d4) = (cross(c, d, a), cross(c, d, b));
    if d1.signum() * d2.signum() < 0 && d3.signum() * d4.signum() < 0 {
        return true;
    }
    (d1 == 0 && within(a, b, c))
        || (d2 == 0 && within(a, b, d))
        || (d3 == 0 && within(c, d, a))
        || (d4 == 0 && within(c, d, b))
}

/// `true` when the closed polygon `vertices` (consecutive repeats ignored) never touches or
/// crosses itself: no two edges but neighbours share a point, and no edge folds back onto the
/// one before it. A polygon of fewer than three distinct vertices is simple (it fills as a line).
fn simple(vertices: &[BackendCoord]) -> bool {
    let mut v: Vec<BackendCoord> = vertices.to_vec();
    v.dedup();
    while v.len() > 1 && v.first() == v.last() {
        v.pop();
    }
    let n = v.len();
    if n < 3 {
        return true;
    }
    // Edge i runs from vertex i to vertex i + 1 (the last back to the first).
    let edges: Vec<(BackendCoord, BackendCoord)> = v
        .iter()
        .copied()
        .zip(v.iter().copied().cycle().skip(1))
        .collect();
    // Neighbours share a vertex; they may not fold back along each other.
    for (&(a, b), &(_, c)) in edges.iter().zip(edges.iter().cycle().skip(1)) {
        let (u, w) = ((b.0 - a.0, b.1 - a.1), (c.0 - b.0, c.1 - b.1));
        let dot = i64::from(u.0) * i64::from(w.0) + i64::from(u.1) * i64::from(w.1);
        if cross(a, b, c) == 0 && dot < 0 {
            return false;
        }
    }
    // Every other pair of edges that can meet: those with a cell in common.
    let mut cells: HashMap<(i32, i32), Vec<usize>> = HashMap::new();
    for (i, &(a, b)) in edges.iter().enumerate() {
        for cx in a.0.min(b.0).div_euclid(CELL)..=a.0.max(b.0).div_euclid(CELL) {
            for cy in a.1.min(b.1).div_euclid(CELL)..=a.1.max(b.1).div_euclid(CELL) {
                cells.entry((cx, cy)).or_default().push(i);
            }
        }
    }
    let mut tests = 0usize;
    for in_cell in cells.values() {
        for (k, &i) in in_cell.iter().enumerate() {
            for &j in in_cell.iter().skip(k + 1) {
                let gap = i.abs_diff(j);
                if gap == 1 || gap == n - 1 {
                    continue;
                }
                tests += 1;
                if tests > MAX_PAIR_TESTS {
                    return false;
                }
                let (Some(&(a, b)), Some(&(c, d))) = (edges.get(i), edges.get(j)) else {
                    continue;
                };
                if meet(a, b, c, d) {
                    return false;
                }
            }
        }
    }
    true
}

#[cfg(test)]
#[allow(clippy::indexing_slicing)]
mod tests {
    use super::*;
    use plotters::prelude::*;
    use std::convert::Infallible;

    /// A backend that only counts the pixels drawn, for tests of the fill.
    pub(super) struct Pixels {
        pub(super) size: (u32, u32),
        pub(super) on: std::collections::HashSet<BackendCoord>,
    }

    impl DrawingBackend for Pixels {
        type ErrorType = Infallible;

        fn get_size(&self) -> (u32, u32) {
            self.size
        }

        fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Infallible>> {
            Ok(())
        }

        fn present(&mut self) -> Result<(), DrawingErrorKind<Infallible>> {
            Ok(())
        }

        fn draw_pixel(
            &mut self,
            point: BackendCoord,
            color: BackendColor,
        ) -> Result<(), DrawingErrorKind<Infallible>> {
            if color.alpha > 0.0 {
                self.on.insert(point);
            }
            Ok(())
        }
    }

    /// Two laps of a square 400 px wide in steps of a third of a pixel (as a run's rows fall
    /// on a figure), the second a quarter of a pixel inside the first: rounded to pixels, the
    /// laps are one track, as a run's laps are where it tracks well.
    fn two_laps() -> Vec<(f64, f64)> {
        let mut points = Vec::new();
        for inset in [0.0, 0.25] {
            let (lo, hi) = (50.0 + inset, 450.0 - inset);
            let corners = [(lo, lo), (hi, lo), (hi, hi), (lo, hi), (lo, lo)];
            for side in corners.windows(2) {
                let ((x0, y0), (x1, y1)) = (side[0], side[1]);
                for k in 0..1200 {
                    let s = f64::from(k) / 1200.0;
                    points.push((x0 + s * (x1 - x0), y0 + s * (y1 - y0)));
                }
            }
        }
        points
    }

    /// Pixels of `path` drawn 2 px wide on a pixel backend, plain or through [`SolidStrokes`].
    fn drawn(path: &[(f64, f64)], solid: bool) -> std::collections::HashSet<BackendCoord> {
        let points: Vec<BackendCoord> = path
            .iter()
            .map(|p| (p.0.round() as i32, p.1.round() as i32))
            .collect();
        let style = Color::stroke_width(&BLUE, 2);
        let mut pixels = Pixels {
            size: (500, 500),
            on: Default::default(),
        };
        if solid {
            let mut b = SolidStrokes(pixels);
            b.draw_path(points, &style).unwrap();
            pixels = b.0;
        } else {
            pixels.draw_path(points, &style).unwrap();
        }
        pixels.on
    }

    /// Points of `path` with no drawn pixel within `r` px.
    fn bare(path: &[(f64, f64)], on: &std::collections::HashSet<BackendCoord>, r: i32) -> usize {
        path.iter()
            .filter(|p| {
                let (x, y) = (p.0.round() as i32, p.1.round() as i32);
                !(-r..=r).any(|dx| (-r..=r).any(|dy| on.contains(&(x + dx, y + dy))))
            })
            .count()
    }

    #[test]
    fn overlapping_laps_of_sub_pixel_steps_are_drawn_solid() {
        let path = two_laps();
        // plotters' own fill leaves the line hollow and broken here (the defect this fixes) …
        // (the even-odd fill cancels the laps: about half the points have no pixel near) …
        let plain = drawn(&path, false);
        assert!(
            bare(&path, &plain, 2) > path.len() / 4,
            "{}",
            bare(&path, &plain, 2)
        );
        // … the solid strokes cover every point, with the pixel itself drawn.
        let solid = drawn(&path, true);
        assert_eq!(bare(&path, &solid, 0), 0);
    }

    #[test]
    fn a_simple_wide_path_is_filled_as_plotters_fills_it() {
        let path = [(10.0, 10.0), (200.0, 40.0), (220.0, 300.0), (30.0, 250.0)];
        assert_eq!(drawn(&path, true), drawn(&path, false));
        assert!(simple(&outline(&[(10, 10), (200, 40), (220, 300)], 2)));
    }

    #[test]
    fn outlines_that_touch_or_fold_back_are_not_simple() {
        // A bow tie: its two diagonals cross.
        assert!(!simple(&[(0, 0), (10, 10), (10, 0), (0, 10)]));
        // A spike: the third edge runs back along the second.
        assert!(!simple(&[(0, 0), (10, 0), (20, 0), (15, 0), (0, 10)]));
        // A square, its repeated vertices and closing vertex ignored.
        assert!(simple(&[
            (0, 0),
            (10, 0),
            (10, 0),
            (10, 10),
            (0, 10),
            (0, 0)
        ]));
        assert!(meet((0, 0), (10, 0), (5, 0), (5, 5)), "touching counts");
        assert!(!meet((0, 0), (10, 0), (0, 1), (10, 1)));
    }
}
