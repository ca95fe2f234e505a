//! The Tustin element against the analytic responses of γ/(s + σ).
#![allow(clippy::unwrap_used)] // test helpers unwrap known-good fixtures

use nalgebra::{Vector1, Vector4};
use sac_adapt::{ParamError, Tustin, TustinState};

/// Unit step: k(t) = γ/σ (1 − e^{−σt}). Tustin's trapezoid at n = 0 averages u[−1] = 0 and
/// u[0] = 1, so it sees the step half a sample early: compare with the analytic response at
/// (n + ½)T. The bilinear map is second-order accurate; with σT = 2e-3 the error stays below
/// γ/σ · (σT)² = 1.2e-5 (we assert a tenth of that's order, 2e-6).
#[test]
fn step_response_matches_gamma_over_s_plus_sigma() {
    let (gamma, sigma, dt) = (3.0, 2.0, 1e-3);
    let t = Tustin::<f64, 1>::new([gamma], [sigma], dt).unwrap();
    let mut s = TustinState::default();
    let mut worst = 0.0_f64;
    for n in 0..5000 {
        let k = t.step(&mut s, &Vector1::new(1.0)).x;
        let tc = (n as f64 + 0.5) * dt;
        worst = worst.max((k - gamma / sigma * (1.0 - (-sigma * tc).exp())).abs());
    }
    assert!(worst < 2e-6, "worst {worst:e}");
    // And the steady state is γ/σ exactly (the bilinear map keeps the DC gain).
    for _ in 0..200_000 {
        t.step(&mut s, &Vector1::new(1.0));
    }
    assert!((s.k.x - gamma / sigma).abs() < 1e-12);
}

/// u = sin ωt from t = 0: k(t) = γ/(σ² + ω²) (σ sin ωt − ω cos ωt + ω e^{−σt}).
#[test]
fn sine_response_matches_gamma_over_s_plus_sigma() {
    let (gamma, sigma, omega, dt) = (5.0, 0.5, 3.0, 1e-3);
    let t = Tustin::<f64, 1>::new([gamma], [sigma], dt).unwrap();
    let mut s = TustinState::default();
    let mut worst = 0.0_f64;
    for n in 0..20_000 {
        let tn = n as f64 * dt;
        let k = t.step(&mut s, &Vector1::new((omega * tn).sin())).x;
        let exact = gamma / (sigma * sigma + omega * omega)
            * (sigma * (omega * tn).sin() - omega * (omega * tn).cos()
                + omega * (-sigma * tn).exp());
        worst = worst.max((k - exact).abs());
    }
    // Amplitude γ/√(σ²+ω²) ≈ 1.64; second-order error ~ amplitude · (ωT)² ≈ 1.5e-5.
    assert!(worst < 1.5e-5, "worst {worst:e}");
}

/// With σ = 0 the element is the trapezoidal integral of γ u, element by element.
#[test]
fn zero_sigma_is_the_trapezoidal_integral() {
    let gamma = [1.0, 2.0, 0.5, 10.0];
    let dt = 0.01;
    let t = Tustin::<f64, 4>::new(gamma, [0.0; 4], dt).unwrap();
    let mut s = TustinState::default();
    let mut sum = [0.0_f64; 4];
    let mut prev = [0.0_f64; 4];
    for n in 0..1000 {
        let x = n as f64 * 0.37;
        let u = [x.sin(), x.cos() * 2.0, 1.0, (0.1 * x).sin() - 0.3];
        let k = t.step(&mut s, &Vector4::from(u));
        for i in 0..4 {
            sum[i] += gamma[i] * dt * (u[i] + prev[i]) / 2.0;
            assert!(
                (k[i] - sum[i]).abs() <= 1e-12 * (1.0 + sum[i].abs()),
                "n {n} i {i}"
            );
        }
        prev = u;
    }
}

#[test]
fn invalid_parameters_are_named() {
    assert_eq!(
        Tustin::<f64, 1>::new([-1.0], [0.0], 1e-3),
        Err(ParamError::Negative("gamma"))
    );
    assert_eq!(
        Tustin::<f64, 1>::new([1.0], [f64::NAN], 1e-3),
        Err(ParamError::NonFinite("sigma"))
    );
    assert_eq!(
        Tustin::<f32, 1>::new([1.0], [0.0], 0.0),
        Err(ParamError::NonPositive("dt"))
    );
    assert_eq!(
        Tustin::<f32, 1>::new([1.0], [0.0], -1.0),
        Err(ParamError::NonPositive("dt"))
    );
}
