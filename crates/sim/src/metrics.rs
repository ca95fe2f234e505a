//! Figures of merit of a run (the definitions of docs/model.md §7–8).
//!
//! No metric skips a non-finite value: a NaN makes its maximum and its RMS NaN. A run stops at
//! its first diverged step ([`crate::limits::DIVERGED_Q_RAD`]), so its metrics cover the steps
//! before it, and [`Metrics::diverged_at_s`] says so.

use nalgebra::{SVector, Vector2, Vector3};
use serde::Serialize;

use crate::log::{Axes, Joints, Row};
use crate::path::TaskPath;

/// What `metrics.json` holds per controller.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Overshoot at the first three corners of a square path \[m\]: max over the following
    /// side's time of (p(t) − c_k) · d_in, clipped at 0 (docs/model.md §8.4); d_in the incoming
    /// side's direction, both in the path's plane. `None` (`null`) for a circle.
    pub overshoot_m: Option<[f64; 3]>,
    /// RMS over all steps of |p − p_d|, end-effector against the desired point \[m\].
    pub rms_error_m: f64,
    /// Largest |p − p_d| \[m\].
    pub max_error_m: f64,
    /// RMS over all steps of |p − p_m|, end-effector against the reference model \[m\].
    pub rms_model_error_m: f64,
    /// Largest |τ_i| per joint \[N·m\], one entry per joint.
    pub peak_torque_nm: Joints,
    /// Steps the metrics cover (every step of the run, or those before it diverged).
    pub steps: usize,
    /// The time of the step at which the run diverged and stopped \[s\]; `None` (`null`) when it
    /// ran to the end.
    pub diverged_at_s: Option<f64>,
    /// With `[sensor] velocity = "estimated"`: per joint, the RMS over the run's steps of the
    /// velocity estimate the controller used minus the true joint velocity \[rad/s, or m/s for a
    /// prismatic joint\]. Absent from `metrics.json` otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_velocity_error: Option<Joints>,
}

impl Metrics {
    /// The corner overshoots, NaN for a path without corners (for tables).
    pub fn overshoot(&self) -> [f64; 3] {
        self.overshoot_m.unwrap_or([f64::NAN; 3])
    }

    /// The largest peak torque of any joint \[N·m\] (NaN if one was NaN).
    pub fn max_peak_torque_nm(&self) -> f64 {
        self.peak_torque_nm
            .as_slice()
            .iter()
            .fold(0.0, |a, &t| max_nan(a, t))
    }
}

/// `max(a, b)` that keeps a NaN of either (`f64::max` drops it).
fn max_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// |a − b|² over the task axes (2 or 3).
fn distance_squared(a: &Axes, b: &Axes) -> f64 {
    match a.len() {
        2 => (Vector2::new(a.at(0), a.at(1)) - Vector2::new(b.at(0), b.at(1))).norm_squared(),
        _ => (Vector3::new(a.at(0), a.at(1), a.at(2)) - Vector3::new(b.at(0), b.at(1), b.at(2)))
            .norm_squared(),
    }
}

/// |a − b| over the task axes (2 or 3): nalgebra's `norm`, the root of `norm_squared`.
fn distance(a: &Axes, b: &Axes) -> f64 {
    distance_squared(a, b).sqrt()
}

/// Computes the metrics of `rows` on `path`.
pub fn metrics(rows: &[Row], path: &TaskPath) -> Metrics {
    let mut acc = MetricsAccumulator::new(path);
    for r in rows {
        acc.push(r);
    }
    acc.finish(None)
}

/// The metrics computed row by row, for runs too long to keep their rows (campaigns, long runs):
/// pushing every row and finishing gives exactly [`metrics`] of those rows. A run pushes its
/// steps' own vectors instead ([`push_step`](Self::push_step)), the same sums in the same order
/// without building a [`Row`].
#[derive(Clone, Debug)]
pub struct MetricsAccumulator<'a> {
    path: &'a TaskPath,
    /// The overshoot windows of a square path (the sides after corners 1, 2, 3), worked out once.
    windows: Option<[Window; 3]>,
    overshoot: [f64; 3],
    sq: f64,
    sq_model: f64,
    max_error: f64,
    peak: Joints,
    steps: usize,
}

/// The side after corner k of a square, for its overshoot (docs/model.md §8.4): the times
/// [k·side, k·side + side), the corner and the incoming side's direction (plane coordinates).
#[derive(Clone, Copy, Debug)]
struct Window {
    start: f64,
    end: f64,
    corner: Vector2<f64>,
    incoming: Vector2<f64>,
}

impl<'a> MetricsAccumulator<'a> {
    /// No rows yet.
    pub fn new(path: &'a TaskPath) -> Self {
        let windows = path.corners().map(|corners| {
            let side = corners.side_time();
            [1_u8, 2, 3].map(|k| {
                let start = side * f64::from(k);
                Window {
                    start,
                    end: start + side,
                    corner: corners.corner(usize::from(k)),
                    incoming: corners.incoming(usize::from(k)),
                }
            })
        });
        Self {
            path,
            windows,
            overshoot: [0.0; 3],
            sq: 0.0,
            sq_model: 0.0,
            max_error: 0.0,
            peak: Joints::zeros(0),
            steps: 0,
        }
    }

    /// Adds one row.
    pub fn push(&mut self, r: &Row) {
        self.add(
            r.t,
            distance(&r.p, &r.pd),
            distance_squared(&r.p, &r.pm),
            r.p.as_slice(),
            r.tau.as_slice(),
        );
    }

    /// Adds one step of a run from its vectors: the time `t`, the end-effector `p`, the desired
    /// point `pd`, the reference model's `pm` (P task axes) and the commanded torques `tau`
    /// (N joints) — exactly what [`push`](Self::push) adds for the row of those values.
    #[inline]
    pub fn push_step<const N: usize, const P: usize>(
        &mut self,
        t: f64,
        p: &SVector<f64, P>,
        pd: &SVector<f64, P>,
        pm: &SVector<f64, P>,
        tau: &SVector<f64, N>,
    ) {
        self.add(
            t,
            (p - pd).norm_squared().sqrt(),
            (p - pm).norm_squared(),
            p.as_slice(),
            tau.as_slice(),
        );
    }

    /// One step's error `e` = |p − p_d|, its squared model error, its end-effector `p` and its
    /// torques.
    #[inline]
    fn add(&mut self, t: f64, e: f64, model_sq: f64, p: &[f64], tau: &[f64]) {
        self.sq += e * e;
        self.max_error = max_nan(self.max_error, e);
        self.sq_model += model_sq;
        if self.peak.len() != tau.len() {
            self.peak = Joints::zeros(tau.len());
        }
        for (m, t) in self.peak.as_mut_slice().iter_mut().zip(tau) {
            *m = max_nan(*m, t.abs());
        }
        if let Some(windows) = &self.windows {
            for (w, o) in windows.iter().zip(self.overshoot.iter_mut()) {
                if t >= w.start && t < w.end {
                    let p = self.path.to_plane(p);
                    *o = max_nan(*o, (p - w.corner).dot(&w.incoming));
                }
            }
        }
        self.steps += 1;
    }

    /// The metrics of every row pushed, for a run that diverged at `diverged_at_s` (or not).
    pub fn finish(&self, diverged_at_s: Option<f64>) -> Metrics {
        let n = self.steps.max(1) as f64;
        Metrics {
            overshoot_m: self.path.corners().map(|_| self.overshoot),
            rms_error_m: (self.sq / n).sqrt(),
            max_error_m: self.max_error,
            rms_model_error_m: (self.sq_model / n).sqrt(),
            peak_torque_nm: self.peak,
            steps: self.steps,
            diverged_at_s,
            rms_velocity_error: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::path::Shape;
    use sac_closed_loop::SquarePath;

    fn row(t: f64, x: f64, y: f64, xd: f64, yd: f64) -> Row {
        let zero = Axes::from_slice(&[0.0, 0.0]);
        Row {
            t,
            q: Joints::from_slice(&[0.0, 0.0]),
            q_dot: Joints::from_slice(&[0.0, 0.0]),
            p: Axes::from_slice(&[x, y]),
            p_dot: zero,
            pm: Axes::from_slice(&[x, y]),
            pm_dot: zero,
            pd: Axes::from_slice(&[xd, yd]),
            pd_dot: zero,
            tau: Joints::from_slice(&[-t, t / 2.0]),
            tau_applied: Joints::zeros(0),
        }
    }

    fn paper_path() -> TaskPath {
        TaskPath::planar(Shape::Square(SquarePath::paper()))
    }

    /// Hand-made rows on the paper path: at t = 16 s the tip is 0.2 m past the first corner
    /// (6.3, 6.3) in +y (the incoming direction) and 0.05 m inside in x; at 31 s it is 0.1 m past
    /// the second corner in −x; it never passes the third.
    #[test]
    fn overshoot_and_errors_follow_their_definitions() {
        let path = paper_path();
        let rows = [
            row(0.0, 6.3, -6.3, 6.3, -6.3),
            row(16.0, 6.25, 6.5, 5.46, 6.3),
            row(31.0, -6.4, 6.3, -6.3, 5.46),
            row(46.0, -6.3, -6.2, -5.46, -6.3),
        ];
        let m = metrics(&rows, &path);
        let o = m.overshoot_m.unwrap();
        assert!((o[0] - 0.2).abs() < 1e-12);
        assert!((o[1] - 0.1).abs() < 1e-12);
        assert_eq!(o[2], 0.0);
        let e = [
            0.0,
            (0.79_f64.powi(2) + 0.2_f64.powi(2)).sqrt(),
            (0.1_f64.powi(2) + 0.84_f64.powi(2)).sqrt(),
            (0.84_f64.powi(2) + 0.1_f64.powi(2)).sqrt(),
        ];
        let rms = (e.iter().map(|v| v * v).sum::<f64>() / 4.0).sqrt();
        assert!((m.rms_error_m - rms).abs() < 1e-12);
        // The largest error is at 31 s (and again at 46 s): |(0.1, 0.84)|.
        assert!((m.max_error_m - e[2]).abs() < 1e-12);
        assert!(e[2] > e[1]);
        assert_eq!(m.rms_model_error_m, 0.0);
        assert_eq!(m.peak_torque_nm.as_slice(), &[46.0, 23.0]);
        assert_eq!(m.steps, 4);
        assert_eq!(m.diverged_at_s, None);
    }

    /// A NaN row is never skipped: the largest error, the RMS and the peak torque become NaN.
    #[test]
    fn a_nan_row_poisons_the_maxima_instead_of_vanishing() {
        let path = paper_path();
        let mut bad = row(1.0, f64::NAN, 0.0, 6.3, -6.3);
        bad.tau = Joints::from_slice(&[f64::NAN, 0.0]);
        let m = metrics(&[row(0.0, 6.3, -6.3, 6.3, -6.2), bad], &path);
        assert!(m.max_error_m.is_nan() && m.rms_error_m.is_nan(), "{m:?}");
        assert!(m.peak_torque_nm.at(0).is_nan());
        assert_eq!(max_nan(1.0, 2.0), 2.0);
        assert!(max_nan(f64::NAN, 2.0).is_nan() && max_nan(2.0, f64::NAN).is_nan());
    }

    /// A run's [`MetricsAccumulator::push_step`] adds what `push` adds for the row of the same
    /// values, bit for bit: 4 000 steps over the whole paper square (every overshoot window,
    /// which the wobble around the desired point overshoots) and past its end.
    #[test]
    fn push_step_adds_what_push_adds_for_the_same_row() {
        let path = paper_path();
        let mut by_rows = MetricsAccumulator::new(&path);
        let mut by_steps = MetricsAccumulator::new(&path);
        for i in 0..4000_u32 {
            let t = f64::from(i) * 0.0157;
            let pd = path.sample_axes(t).0;
            let pd = Vector2::new(pd.at(0), pd.at(1));
            let p = pd + Vector2::new(0.05 * (7.0 * t).sin(), 0.04 * (5.0 * t).cos());
            let pm = pd + Vector2::new(0.01 * (3.0 * t).cos(), -0.02 * t.sin());
            let tau = Vector2::new(40.0 * (0.7 * t).sin(), -25.0 * (1.3 * t).cos());
            let mut r = row(t, p.x, p.y, pd.x, pd.y);
            r.pm = Axes::from_slice(pm.as_slice());
            r.tau = Joints::from_slice(tau.as_slice());
            by_rows.push(&r);
            by_steps.push_step(t, &p, &pd, &pm, &tau);
        }
        let (a, b) = (by_rows.finish(None), by_steps.finish(None));
        assert!(a.overshoot().iter().all(|o| *o > 0.0), "{a:?}");
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
        assert_eq!(a.rms_error_m.to_bits(), b.rms_error_m.to_bits());
    }
}
