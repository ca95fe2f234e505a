//! The fuzzy system of docs/model.md §6 case 2 / §8.5 (exact and table) and the controller of
//! eq. 30.
// Test code: a failed index or unwrap is a failed test (clippy.toml allows them in #[test] fns;
// this extends that to the helpers).
#![allow(clippy::indexing_slicing, clippy::unwrap_used)]

use nalgebra::Vector2;
use sac_adapt::{
    Channels, Controller, Evaluation, FuzzyParams, FuzzyTable, Kinematics, PaperFls, ParamError,
    TABLE_INTERVALS, channels,
};
use sac_plant::{ArmParams, ArmState, TwoLinkArm};

/// docs/model.md §8.5: every MF's standard deviation, 0.25 / (2 √(2 ln 2)).
fn model_sigma() -> f64 {
    0.25 / (2.0 * (2.0 * std::f64::consts::LN_2).sqrt())
}

/// erf by its Maclaurin series (|z| ≤ 4: the terms peak near 1e5, so ~1e-11 absolute).
fn erf(z: f64) -> f64 {
    let mut term = z; // z^(2n+1) (−1)^n / n!
    let mut sum = z;
    for n in 1..200 {
        term *= -z * z / n as f64;
        sum += term / (2 * n + 1) as f64;
    }
    sum * 2.0 / std::f64::consts::PI.sqrt()
}

/// A hand-derived case: φ(1), the input at the right end of the universe.
///
/// With σ = 0.25/(2√(2 ln 2)), a Gaussian at distance d from its centre is 2^{−(d/0.125)²}: 1/2 at
/// 0.125, 1/16 at 0.25, 2^{−16} at 0.5. At x = 1 the input MFs (centres −1 + j/4) fire
/// μ₈ = 1, μ₇ = 1/16, μ₆ = 2^{−16}, μ₅ = 2^{−36}, μ₄ = 2^{−64} (less for j < 4); rules
/// j → |j − 4| give α₄ = 1, α₃ = 1/16, α₂ = 2^{−16}, α₁ = 2^{−36}, α₀ = 2^{−64}. The aggregated set
/// max_k min(α_k, ν_k(y)) on [0, 1] is then, piece by piece (ν_k centred at k/4):
///
/// * y ∈ [0.75, 1]:  ν₄(y) (≥ 1/16 since |y − 1| ≤ 0.25; it beats the 1/16 level of rule 3);
/// * y ∈ [0.5, 0.75]: 1/16 (ν₃ ≥ 1/16 there as |y − 0.75| ≤ 0.25, and ν₄ < 1/16);
/// * y ∈ [0.25, 0.5]: ν₃(y) (between 2^{−16} and 1/16; ν₄ ≤ 2^{−16} and α₂ = 2^{−16});
/// * y ∈ [0, 0.25]:  2^{−16} (ν₂ ≥ 2^{−16} on all of [0, 1]; ν₃ < 2^{−16} there; α₁, α₀ smaller).
///
/// With S = σ√(π/2), E₁ = erf(0.25/(σ√2)) = erf(2√ln 2), E₂ = erf(4√ln 2), and
/// ∫ y e^{−(y−d)²/2σ²} = d ∫ e^{…} + σ² [e^{…}(a) − e^{…}(b)]:
///
/// ```text
/// A₁ = 0.25 · 2^-16               M₁ = 2^-16 · 0.25²/2
/// A₂ = S (E₂ − E₁)                M₂ = 0.75 A₂ + σ² (2^-16 − 1/16)
/// A₃ = 0.25/16                    M₃ = (0.75² − 0.5²) / 32
/// A₄ = S E₁                       M₄ = A₄ + σ² (1/16 − 1)
/// φ(1) = ΣM / ΣA
/// ```
fn hand_derived_phi_at_one() -> (f64, f64) {
    let s = model_sigma();
    let big_s = s * (std::f64::consts::PI / 2.0).sqrt();
    let ln2 = std::f64::consts::LN_2;
    let (e1, e2) = (erf(2.0 * ln2.sqrt()), erf(4.0 * ln2.sqrt()));
    let tiny = 2.0_f64.powi(-16);
    let a = [0.25 * tiny, big_s * (e2 - e1), 0.25 / 16.0, big_s * e1];
    let m = [
        tiny * 0.25 * 0.25 / 2.0,
        0.75 * a[1] + s * s * (tiny - 1.0 / 16.0),
        (0.75 * 0.75 - 0.5 * 0.5) / 32.0,
        a[3] + s * s * (1.0 / 16.0 - 1.0),
    ];
    let area: f64 = a.iter().sum();
    (m.iter().sum::<f64>() / area, area)
}

#[test]
fn centroid_matches_the_hand_derived_case() {
    let fls = PaperFls::<f64>::paper();
    let (phi_1, area) = hand_derived_phi_at_one();
    assert!((0.85..0.9).contains(&phi_1), "derivation sanity: {phi_1}");
    assert!(
        (fls.exact(1.0) - phi_1).abs() < 1e-12,
        "{} vs {phi_1}",
        fls.exact(1.0)
    );
    // x = 0 fires the mirror image (α_k at x = 0 equals α_{4−k} at x = 1), so the aggregated set
    // is the mirror about y = 1/2 and φ(0) = 1 − φ(1).
    assert!((fls.exact(0.0) - (1.0 - phi_1)).abs() < 1e-12);
    // x = ±1/2 fires α = (2^-16, 2^-4, 1, 2^-4, 2^-16), symmetric about output 2: φ = 1/2.
    assert!((fls.exact(0.5) - 0.5).abs() < 1e-14);
    assert!((fls.exact(-0.5) - 0.5).abs() < 1e-14);
    // The pieces of the derivation are the aggregated set the code sees.
    let s2 = 2.0 * model_sigma() * model_sigma();
    let gauss = |y: f64, d: f64| (-(y - d) * (y - d) / s2).exp();
    for i in 0..=1000 {
        let y = f64::from(i) / 1000.0;
        let piece = if y >= 0.75 {
            gauss(y, 1.0)
        } else if y >= 0.5 {
            1.0 / 16.0
        } else if y >= 0.25 {
            gauss(y, 0.75)
        } else {
            2.0_f64.powi(-16)
        };
        assert!((fls.aggregated(1.0, y) - piece).abs() < 1e-12, "y = {y}");
    }
    // The documented smallest denominator of the error bound is this area.
    assert!((area - 0.14869).abs() < 1e-5, "{area}");
}

/// A straightforward Mamdani implementation written from docs/model.md §8.5 alone: dense midpoint
/// sampling of the aggregated set. Returns the centroid and the area of the aggregated set.
fn reference_mamdani(x: f64, samples: u32) -> (f64, f64) {
    let x = x.clamp(-1.0, 1.0);
    let s2 = 2.0 * model_sigma() * model_sigma();
    let mut alpha = [0.0_f64; 5];
    for j in 0..9_i32 {
        let c = -1.0 + f64::from(j) / 4.0;
        let mu = (-(x - c) * (x - c) / s2).exp();
        let k = (j - 4).unsigned_abs() as usize;
        alpha[k] = alpha[k].max(mu);
    }
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..samples {
        let y = (f64::from(i) + 0.5) / f64::from(samples);
        let mut agg = 0.0_f64;
        for (k, a) in alpha.iter().enumerate() {
            let d = k as f64 / 4.0;
            agg = agg.max(a.min((-(y - d) * (y - d) / s2).exp()));
        }
        num += y * agg;
        den += agg;
    }
    (num / den, den / f64::from(samples))
}

#[test]
fn an_independent_mamdani_implementation_agrees() {
    let fls = PaperFls::<f64>::paper();
    let (mut worst, mut min_area) = (0.0_f64, f64::INFINITY);
    for i in 0..=250 {
        let x = -1.25 + 2.5 * f64::from(i) / 250.0;
        let (phi, area) = reference_mamdani(x, 20_000);
        worst = worst.max((fls.exact(x) - phi).abs());
        min_area = min_area.min(area);
    }
    println!("worst |exact − reference| {worst:e}, smallest area {min_area}");
    // Agreement to 1e-3 would already show the two implement the same system; the midpoint
    // rule at 20 000 samples is good to ~1e-9, so the check is held far tighter.
    assert!(worst < 1e-8, "worst difference {worst:e}");
    // The exact evaluation's error bound uses ∫μ_agg ≥ 0.148 (the minimum is at x = 0, ±1).
    assert!(min_area > 0.1486 && min_area < 0.1488, "{min_area}");
}

#[test]
fn the_system_is_configured_as_the_model_fixes_it() {
    let fls = PaperFls::<f64>::paper();
    for (j, c) in fls.input_centres().iter().enumerate() {
        assert!((c - (-1.0 + 0.25 * j as f64)).abs() < 1e-15);
    }
    assert_eq!(*fls.output_centres(), [0.0, 0.25, 0.5, 0.75, 1.0]);
    assert!((fls.input_sigma() - 0.10617).abs() < 1e-5);
    assert!((fls.output_sigma() - 0.10617).abs() < 1e-5);
    assert_eq!(*fls.rules(), [4, 3, 2, 1, 0, 1, 2, 3, 4]);
    // Neighbours cross at 1/2; each MF peaks at 1 on its centre.
    let mu = fls.input_memberships(-0.875);
    assert!((mu[0] - 0.5).abs() < 1e-12 && (mu[1] - 0.5).abs() < 1e-12);
    let nu = fls.output_memberships(0.75);
    assert!((nu[3] - 1.0).abs() < 1e-15 && (nu[2] - 1.0 / 16.0).abs() < 1e-12);
    // Firing strengths at x = 0.5 (see the hand-derived cases).
    let alpha = fls.firing_strengths(0.5);
    let expected = [
        2.0_f64.powi(-16),
        1.0 / 16.0,
        1.0,
        1.0 / 16.0,
        2.0_f64.powi(-16),
    ];
    for (a, e) in alpha.iter().zip(expected) {
        assert!((a - e).abs() < 1e-12 * e.max(1e-3), "{a} vs {e}");
    }
}

#[test]
fn symmetric_and_monotone_in_abs_x() {
    let fls = PaperFls::<f64>::paper();
    let table = FuzzyTable::<f64, TABLE_INTERVALS>::new(&fls);
    let (mut prev_exact, mut prev_table) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for i in 0..=20_000 {
        let x = 1.25 * f64::from(i) / 20_000.0;
        let (e, t) = (fls.exact(x), table.eval(x));
        assert!((e - fls.exact(-x)).abs() < 1e-15, "exact φ({x}) ≠ φ(−{x})");
        assert_eq!(t, table.eval(-x), "table φ({x}) ≠ φ(−{x})");
        assert!(e >= prev_exact - 1e-15, "exact not monotone at {x}");
        assert!(t >= prev_table, "table not monotone at {x}");
        (prev_exact, prev_table) = (e, t);
    }
    // Strictly increasing overall: smallest gain at zero error, largest at the universe's edge.
    assert!(fls.exact(1.0) - fls.exact(0.0) > 0.7);
}

#[test]
fn clipping_is_nan_safe() {
    let fls = PaperFls::<f64>::paper();
    let table = FuzzyTable::<f64, TABLE_INTERVALS>::new(&fls);
    assert!(fls.exact(f64::NAN).is_nan());
    assert!(table.eval(f64::NAN).is_nan());
    assert!(fls.firing_strengths(f64::NAN).iter().all(|a| a.is_nan()));
    assert_eq!(fls.exact(f64::INFINITY), fls.exact(1.0));
    assert_eq!(fls.exact(-1.7), fls.exact(-1.0));
    assert_eq!(table.eval(f64::NEG_INFINITY), table.eval(1.0));
    assert_eq!(table.eval(3.0), table.eval(1.0));
    let t32 = FuzzyTable::<f32, TABLE_INTERVALS>::new(&PaperFls::paper());
    assert!(t32.eval(f32::NAN).is_nan());
    assert_eq!(t32.eval(f32::INFINITY), t32.eval(1.0));
}

/// The worst |table − exact| on 200 001 points of [−1.25, 1.25], against the `f64` exact curve.
fn table_error<const N: usize>() -> (f64, f64) {
    let exact = PaperFls::<f64>::paper();
    let t64 = FuzzyTable::<f64, N>::new(&exact);
    let t32 = FuzzyTable::<f32, N>::new(&PaperFls::<f32>::paper());
    let (mut w64, mut w32) = (0.0_f64, 0.0_f64);
    for i in 0..=200_000 {
        let x = -1.25 + 2.5 * f64::from(i) / 200_000.0;
        let e = exact.exact(x);
        w64 = w64.max((t64.eval(x) - e).abs());
        w32 = w32.max((f64::from(t32.eval(x as f32)) - e).abs());
    }
    (w64, w32)
}

/// max |φ''| of the exact curve inside the table's range |x| ∈ (0, 1), by central second
/// differences of step d = 1e-3 on 20 001 points of [d, 1 − d]. (The table interpolates φ(|x|),
/// so what φ does across 0, and the clip at 1, do not enter.)
fn max_second_derivative() -> f64 {
    let fls = PaperFls::<f64>::paper();
    let d = 1e-3;
    (0..=20_000)
        .map(|i| {
            let x = d + (1.0 - 2.0 * d) * f64::from(i) / 20_000.0;
            ((fls.exact(x + d) - 2.0 * fls.exact(x) + fls.exact(x - d)) / (d * d)).abs()
        })
        .fold(0.0, f64::max)
}

/// The table's error against the bound of linear interpolation, h²/8 · max|φ''| with h = 1/N:
/// within it (1 % for the finite-difference estimate of φ'', 1e-6 for rounding in `f32`), and
/// within 15 % of it, for N = 32, 64 and 128 — so the error is the interpolation's, and halving h
/// quarters it.
#[test]
fn table_error_bound() {
    let curvature = max_second_derivative();
    let bound = |n: usize| curvature / (8.0 * (n * n) as f64);
    // The controller's table: 64 segments, 512 bytes in f32.
    let (w64, w32) = table_error::<TABLE_INTERVALS>();
    println!(
        "N = 64: worst |table − exact| {w64:.3e} (f64), {w32:.3e} (f32); h²/8 max|φ''| {:.3e}",
        bound(TABLE_INTERVALS)
    );
    assert_eq!(TABLE_INTERVALS, 64);
    assert_eq!(
        core::mem::size_of::<FuzzyTable<f32, TABLE_INTERVALS>>(),
        512
    );
    let (w32_intervals, _) = table_error::<32>();
    let (w128, _) = table_error::<128>();
    println!("N = 32: {w32_intervals:.3e}, N = 128: {w128:.3e} (f64)");
    for (n, w, rounding) in [
        (TABLE_INTERVALS, w64, 1e-12),
        (TABLE_INTERVALS, w32, 1e-6),
        (32, w32_intervals, 1e-12),
        (128, w128, 1e-12),
    ] {
        let b = bound(n);
        assert!(
            w <= 1.01 * b + rounding,
            "N = {n}: {w:e} above h²/8 max|φ''| = {b:e}"
        );
        assert!(
            w >= 0.85 * b,
            "N = {n}: {w:e} far below h²/8 max|φ''| = {b:e}"
        );
    }
}

#[test]
fn f32_exact_follows_f64() {
    let (f, d) = (PaperFls::<f32>::paper(), PaperFls::<f64>::paper());
    for i in 0..=1000 {
        let x = -1.0 + 2.0 * f64::from(i) / 1000.0;
        let diff = (f64::from(f.exact(x as f32)) - d.exact(x)).abs();
        assert!(diff < 2e-6, "x = {x}: {diff:e}");
    }
}

// ---- the controller of eq. 30 ----

fn arm() -> TwoLinkArm<f64> {
    TwoLinkArm::new(ArmParams::paper()).unwrap()
}

#[test]
fn paper_preset() {
    let p = FuzzyParams::<f64>::paper();
    assert_eq!(p.input_range, [[2.0, 2.0], [10.0, 10.0]]);
    assert_eq!(p.evaluation, Evaluation::Table);
    assert_eq!(p.tracking, sac_adapt::TrackingParams::paper());
    assert!(p.output_scale.iter().flatten().all(|h| *h > 0.0));
    let c = p.build(arm()).unwrap();
    assert_eq!(*c.law().input_gains(), channels([0.5, 0.5], [0.1, 0.1]));
}

/// Eq. 30 written out: F = [h₁φ(g₁e₁)e₁ + h₃φ(g₃e₃)e₃; h₂φ(g₂e₂)e₂ + h₄φ(g₄e₄)e₄], τ = Jᵀ F.
#[test]
fn the_step_is_eq_30_and_each_channel_sees_only_its_own_error() {
    let arm = arm();
    for evaluation in [Evaluation::Table, Evaluation::Exact] {
        let params = FuzzyParams {
            output_scale: [[300.0, 700.0], [40.0, 90.0]],
            input_range: [[2.0, 1.5], [10.0, 8.0]],
            evaluation,
            ..FuzzyParams::paper()
        };
        let c = params.build(arm).unwrap();
        let phi = |x: f64| match evaluation {
            Evaluation::Exact => c.law().fls().exact(x),
            Evaluation::Table => c.law().table().eval(x),
        };
        let q = Vector2::new(-0.9, 1.1);
        let q_dot = Vector2::new(0.3, -0.2);
        let y = arm.output(&q, &q_dot);
        let base = channels([0.05, -0.3], [0.7, -2.5]);
        let u_m = channels([6.3, -6.3], [0.0, 0.84]);
        let step = |e: Channels<f64>| {
            let mut s = c.initial_state(&q);
            s.x_m = y + e;
            let out = c.step(&mut s, &q, &q_dot, &u_m);
            assert_eq!(s.x_m, c.reference_model().step(&(y + e), &u_m));
            out
        };
        let out = step(base);
        assert!((out.e_y - base).norm() < 1e-12);
        let g = [0.5, 1.0 / 1.5, 0.1, 0.125];
        let h = Channels::<f64>::from(params.output_scale);
        let v: Vec<f64> = (0..4)
            .map(|i| h[i] * phi(g[i] * base[i]) * base[i])
            .collect();
        let force = Vector2::new(v[0] + v[2], v[1] + v[3]);
        assert!((out.force - force).norm() < 1e-9 * force.norm());
        let tau = arm.jacobian(&q).transpose() * force;
        assert!((out.tau - tau).norm() < 1e-9 * tau.norm());
        for i in 0..4 {
            assert!((out.gains.phi[i] - phi(g[i] * base[i])).abs() < 1e-15);
            assert!((out.gains.gain[i] - h[i] * out.gains.phi[i]).abs() < 1e-12);
        }
        // Changing one channel's error changes that channel's gain only.
        for j in 0..4 {
            let mut e = base;
            e[j] += 0.4;
            let other = step(e);
            for i in 0..4 {
                if i == j {
                    assert_ne!(other.gains.phi[i], out.gains.phi[i], "channel {j}");
                } else {
                    assert_eq!(other.gains.phi[i], out.gains.phi[i], "{j} moved {i}");
                }
            }
        }
    }
}

#[test]
fn exact_and_table_controllers_agree_in_closed_loop() {
    // Two seconds up the first side of the square, the arm integrated with RK4 at 1 ms.
    let arm = arm();
    let run = |evaluation| {
        let c = FuzzyParams {
            evaluation,
            ..FuzzyParams::paper()
        }
        .build(arm)
        .unwrap();
        let q0 = arm
            .inverse_kinematics(&Vector2::new(6.3, -6.3), sac_plant::Elbow::Positive)
            .unwrap();
        let mut s = ArmState::at_rest(q0);
        let mut state = Controller::initial_state(&c, &q0);
        let mut worst = 0.0_f64;
        for n in 0..2000 {
            let t = f64::from(n) * 1e-3;
            let u_m = channels([6.3, -6.3 + 0.84 * t], [0.0, 0.84]);
            let out = Controller::step(&c, &mut state, &s.q, &s.q_dot, &u_m);
            s = arm.rk4_step(&s, &out.tau, 1e-3);
            worst = worst.max((arm.position(&s.q) - u_m.column(0)).norm());
        }
        (arm.position(&s.q), worst)
    };
    let (p_table, worst_table) = run(Evaluation::Table);
    let (p_exact, worst_exact) = run(Evaluation::Exact);
    assert!(
        worst_table < 0.1 && worst_exact < 0.1,
        "{worst_table} {worst_exact}"
    );
    assert!(
        (p_table - p_exact).norm() < 1e-4,
        "{}",
        (p_table - p_exact).norm()
    );
    // It tracks: 2 s along, the end-effector is near the desired (6.3, −4.62).
    assert!((p_table - Vector2::new(6.3, -6.3 + 1.68)).norm() < 0.05);
}

#[test]
fn bad_configuration_is_rejected_naming_the_field() {
    let arm = arm();
    let with = |f: &dyn Fn(&mut FuzzyParams<f64>)| {
        let mut p = FuzzyParams::paper();
        f(&mut p);
        p.build(arm).err()
    };
    use ParamError::*;
    assert_eq!(
        with(&|p| p.input_range[1][0] = f64::NAN),
        Some(NonFinite("input_range"))
    );
    assert_eq!(
        with(&|p| p.input_range[0][0] = 0.0),
        Some(NonPositive("input_range"))
    );
    assert_eq!(
        with(&|p| p.input_range[1][1] = -10.0),
        Some(NonPositive("input_range"))
    );
    assert_eq!(
        with(&|p| p.output_scale[0][1] = f64::INFINITY),
        Some(NonFinite("output_scale"))
    );
    assert_eq!(
        with(&|p| p.output_scale[1][1] = 0.0),
        Some(NonPositive("output_scale"))
    );
    assert_eq!(
        with(&|p| p.output_scale[0][0] = -5.0),
        Some(NonPositive("output_scale"))
    );
    assert_eq!(
        with(&|p| p.tracking.dt = 0.0),
        Some(NonPositive("tracking.dt"))
    );
    assert_eq!(
        with(&|p| p.tracking.dt = f64::NAN),
        Some(NonFinite("tracking.dt"))
    );
    assert_eq!(
        with(&|p| p.tracking.omega_n = -1.0),
        Some(NonPositive("tracking.omega_n"))
    );
    assert_eq!(
        with(&|p| p.tracking.zeta = f64::INFINITY),
        Some(NonFinite("tracking.zeta"))
    );
    assert_eq!(
        with(&|p| p.tracking.nullspace_damping = -1.0),
        Some(Negative("tracking.nullspace_damping"))
    );
    assert_eq!(with(&|_| ()), None);
    // A range so small that g = 1/range overflows f32.
    let mut p = FuzzyParams::<f32>::paper();
    p.input_range[0][1] = 1e-40;
    let arm32 = TwoLinkArm::new(ArmParams::<f32>::paper()).unwrap();
    assert_eq!(p.build(arm32).err(), Some(OutOfRange("input_range")));
}
