//! Figures of merit of a run (the definitions of docs/model.md §7–8).
//!
//! No metric skips a non-finite value: a NaN makes its maximum and its RMS NaN. A run stops at
//! its first diverged step ([`crate::limits::DIVERGED_Q_RAD`]), so its metrics cover the steps
//! before it, and [`Metrics::diverged_at_s`] says so.

use nalgebra::Vector2;
use sac_scenario::SquarePath;
use serde::Serialize;

use crate::log::Row;

/// What `metrics.json` holds per controller.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Overshoot at the first three corners \[m\]: max over the following side's time of
    /// (p(t) − c_k) · d_in, clipped at 0 (docs/model.md §8.4); d_in the incoming side's direction.
    pub overshoot_m: [f64; 3],
    /// RMS over all steps of |p − p_d|, end-effector against the desired point \[m\].
    pub rms_error_m: f64,
    /// Largest |p − p_d| \[m\].
    pub max_error_m: f64,
    /// RMS over all steps of |p − p_m|, end-effector against the reference model \[m\].
    pub rms_model_error_m: f64,
    /// Largest |τ_i| per joint \[N·m\].
    pub peak_torque_nm: [f64; 2],
    /// Steps the metrics cover (every step of the run, or those before it diverged).
    pub steps: usize,
    /// The time of the step at which the run diverged and stopped \[s\]; `None` (`null`) when it
    /// ran to the end.
    pub diverged_at_s: Option<f64>,
}

/// `max(a, b)` that keeps a NaN of either (`f64::max` drops it).
fn max_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// Computes the metrics of `rows` on `path`.
pub fn metrics(rows: &[Row], path: &SquarePath<f64>) -> Metrics {
    let mut acc = MetricsAccumulator::new(path);
    for r in rows {
        acc.push(r);
    }
    acc.finish(None)
}

/// The metrics computed row by row, for runs too long to keep their rows (campaigns, long runs):
/// pushing every row and finishing gives exactly [`metrics`] of those rows.
#[derive(Clone, Debug)]
pub struct MetricsAccumulator<'a> {
    path: &'a SquarePath<f64>,
    overshoot: [f64; 3],
    sq: f64,
    sq_model: f64,
    max_error: f64,
    peak: [f64; 2],
    steps: usize,
}

impl<'a> MetricsAccumulator<'a> {
    /// No rows yet.
    pub fn new(path: &'a SquarePath<f64>) -> Self {
        Self {
            path,
            overshoot: [0.0; 3],
            sq: 0.0,
            sq_model: 0.0,
            max_error: 0.0,
            peak: [0.0; 2],
            steps: 0,
        }
    }

    /// Adds one row.
    pub fn push(&mut self, r: &Row) {
        let p = Vector2::new(r.x, r.y);
        let e = (p - Vector2::new(r.xd, r.yd)).norm();
        self.sq += e * e;
        self.max_error = max_nan(self.max_error, e);
        self.sq_model += (p - Vector2::new(r.xm, r.ym)).norm_squared();
        self.peak = [
            max_nan(self.peak[0], r.tau1.abs()),
            max_nan(self.peak[1], r.tau2.abs()),
        ];
        let side = self.path.side_time();
        for (k, o) in (1..=3).zip(self.overshoot.iter_mut()) {
            let start = side * f64::from(k);
            if r.t >= start && r.t < start + side {
                let d_in = self.path.side_velocity(k as usize - 1).normalize();
                *o = max_nan(*o, (p - self.path.corner(k as usize)).dot(&d_in));
            }
        }
        self.steps += 1;
    }

    /// The metrics of every row pushed, for a run that diverged at `diverged_at_s` (or not).
    pub fn finish(&self, diverged_at_s: Option<f64>) -> Metrics {
        let n = self.steps.max(1) as f64;
        Metrics {
            overshoot_m: self.overshoot,
            rms_error_m: (self.sq / n).sqrt(),
            max_error_m: self.max_error,
            rms_model_error_m: (self.sq_model / n).sqrt(),
            peak_torque_nm: self.peak,
            steps: self.steps,
            diverged_at_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t: f64, x: f64, y: f64, xd: f64, yd: f64) -> Row {
        Row {
            t,
            q1: 0.0,
            q2: 0.0,
            q1_dot: 0.0,
            q2_dot: 0.0,
            x,
            y,
            x_dot: 0.0,
            y_dot: 0.0,
            xm: x,
            ym: y,
            xm_dot: 0.0,
            ym_dot: 0.0,
            xd,
            yd,
            xd_dot: 0.0,
            yd_dot: 0.0,
            tau1: -t,
            tau2: t / 2.0,
        }
    }

    /// Hand-made rows on the paper path: at t = 16 s the tip is 0.2 m past the first corner
    /// (6.3, 6.3) in +y (the incoming direction) and 0.05 m inside in x; at 31 s it is 0.1 m past
    /// the second corner in −x; it never passes the third.
    #[test]
    fn overshoot_and_errors_follow_their_definitions() {
        let path = SquarePath::paper();
        let rows = [
            row(0.0, 6.3, -6.3, 6.3, -6.3),
            row(16.0, 6.25, 6.5, 5.46, 6.3),
            row(31.0, -6.4, 6.3, -6.3, 5.46),
            row(46.0, -6.3, -6.2, -5.46, -6.3),
        ];
        let m = metrics(&rows, &path);
        assert!((m.overshoot_m[0] - 0.2).abs() < 1e-12);
        assert!((m.overshoot_m[1] - 0.1).abs() < 1e-12);
        assert_eq!(m.overshoot_m[2], 0.0);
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
        assert_eq!(m.peak_torque_nm, [46.0, 23.0]);
        assert_eq!(m.steps, 4);
        assert_eq!(m.diverged_at_s, None);
    }

    /// A NaN row is never skipped: the largest error, the RMS and the peak torque become NaN.
    #[test]
    fn a_nan_row_poisons_the_maxima_instead_of_vanishing() {
        let path = SquarePath::paper();
        let mut bad = row(1.0, f64::NAN, 0.0, 6.3, -6.3);
        bad.tau1 = f64::NAN;
        let m = metrics(&[row(0.0, 6.3, -6.3, 6.3, -6.2), bad], &path);
        assert!(m.max_error_m.is_nan() && m.rms_error_m.is_nan(), "{m:?}");
        assert!(m.peak_torque_nm[0].is_nan());
        assert_eq!(max_nan(1.0, 2.0), 2.0);
        assert!(max_nan(f64::NAN, 2.0).is_nan() && max_nan(2.0, f64::NAN).is_nan());
    }
}
