//! Figures of merit of a run (the definitions of SPEC §8 and issue 3).

use nalgebra::Vector2;
use sac_scenario::SquarePath;
use serde::Serialize;

use crate::run::Row;

/// What `metrics.json` holds per controller.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Overshoot at the first three corners \[m\]: max over the following side's time of
    /// (p(t) − c_k) · d_in, clipped at 0 (SPEC §8); d_in the incoming side's direction.
    pub overshoot_m: [f64; 3],
    /// RMS over all steps of |p − p_d|, end-effector against the desired point \[m\].
    pub rms_error_m: f64,
    /// Largest |p − p_d| \[m\].
    pub max_error_m: f64,
    /// RMS over all steps of |p − p_m|, end-effector against the reference model \[m\].
    pub rms_model_error_m: f64,
    /// Largest |τ_i| per joint \[N·m\].
    pub peak_torque_nm: [f64; 2],
    /// Rows in the CSV.
    pub steps: usize,
}

/// Computes the metrics of `rows` on `path`.
pub fn metrics(rows: &[Row], path: &SquarePath<f64>) -> Metrics {
    let mut overshoot = [0.0_f64; 3];
    let (mut sq, mut sq_model, mut max_error) = (0.0, 0.0, 0.0_f64);
    let mut peak = [0.0_f64; 2];
    let side = path.side_time();
    for r in rows {
        let p = Vector2::new(r.x, r.y);
        let e = (p - Vector2::new(r.xd, r.yd)).norm();
        sq += e * e;
        max_error = max_error.max(e);
        sq_model += (p - Vector2::new(r.xm, r.ym)).norm_squared();
        peak = [peak[0].max(r.tau1.abs()), peak[1].max(r.tau2.abs())];
        for (k, o) in (1..=3).zip(overshoot.iter_mut()) {
            let start = side * f64::from(k);
            if r.t >= start && r.t < start + side {
                let d_in = path.side_velocity(k as usize - 1).normalize();
                *o = o.max((p - path.corner(k as usize)).dot(&d_in));
            }
        }
    }
    let n = rows.len().max(1) as f64;
    Metrics {
        overshoot_m: overshoot,
        rms_error_m: (sq / n).sqrt(),
        max_error_m: max_error,
        rms_model_error_m: (sq_model / n).sqrt(),
        peak_torque_nm: peak,
        steps: rows.len(),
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
        assert!((m.max_error_m - e[1]).abs() < 1e-12);
        assert_eq!(m.rms_model_error_m, 0.0);
        assert_eq!(m.peak_torque_nm, [46.0, 23.0]);
        assert_eq!(m.steps, 4);
    }
}
