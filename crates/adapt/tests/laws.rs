//! The adaptation laws of DSAC and DMSAC checked element by element against the formulas of
//! docs/model.md §5.
#![allow(
    clippy::unwrap_used,
    clippy::indexing_slicing,
    clippy::needless_range_loop
)] // hand-written reference formulas

use nalgebra::{Matrix2, Vector2};
use sac_adapt::{
    Channels, Controller, Dmsac, DmsacParams, DsacParams, GainElements, Kinematics, ParamError,
    TrackingParams, channels,
};
use sac_plant::{ArmParams, ArmState, Elbow, TwoLinkArm};
use sac_refmodel::ReferenceModel;

/// A "Cartesian" arm: Γ(q) = q, J = I. Then y = [q; q̇] and τ = F, so each step's numbers can be
/// computed by hand from the element-form laws.
#[derive(Clone, Copy)]
struct Cartesian;

impl Kinematics<f64> for Cartesian {
    fn position_jacobian(&self, q: &Vector2<f64>) -> (Vector2<f64>, Matrix2<f64>) {
        (*q, Matrix2::identity())
    }
}

fn test_params() -> DsacParams<f64> {
    DsacParams {
        tracking: TrackingParams {
            dt: 0.01,
            omega_n: 4.0,
            zeta: 0.7,
            ..TrackingParams::paper()
        },
        gamma_pe: [[1.0, 2.0], [3.0, 4.0]],
        gamma_ie: [[5.0, 6.0], [7.0, 8.0]],
        sigma_e: [[0.1, 0.2], [0.3, 0.4]],
        gamma_px: [[0.5, 1.5], [2.5, 3.5]],
        gamma_ix: [[4.5, 5.5], [6.5, 7.5]],
        sigma_x: [[1.0, 2.0], [3.0, 4.0]],
        gamma_pu: [[9.0, 8.0], [7.0, 6.0]],
        gamma_iu: [[1.25, 2.25], [3.25, 4.25]],
        sigma_u: [[0.0, 0.5], [1.5, 2.5]],
    }
}

/// The element form of docs/model.md §5, written out with scalars: k_P = γ_P r, Tustin for k_I,
/// v_i, F, τ = F.
struct HandDsac {
    p: DsacParams<f64>,
    k_i: [[f64; 4]; 3],
    r_prev: [[f64; 4]; 3],
}

impl HandDsac {
    fn step(&mut self, e: [f64; 4], x_m: [f64; 4], u_m: [f64; 4]) -> ([f64; 2], [[f64; 4]; 6]) {
        let t = self.p.tracking.dt;
        let gp = [self.p.gamma_pe, self.p.gamma_px, self.p.gamma_pu].map(flat);
        let gi = [self.p.gamma_ie, self.p.gamma_ix, self.p.gamma_iu].map(flat);
        let sg = [self.p.sigma_e, self.p.sigma_x, self.p.sigma_u].map(flat);
        let signal = [e, x_m, u_m];
        let mut gains = [[0.0; 4]; 6];
        let mut v = [0.0; 4];
        for g in 0..3 {
            for i in 0..4 {
                let r = e[i] * signal[g][i];
                let kp = gp[g][i] * r;
                let ki = ((1.0 - sg[g][i] * t / 2.0) * self.k_i[g][i]
                    + gi[g][i] * (t / 2.0) * (r + self.r_prev[g][i]))
                    / (1.0 + sg[g][i] * t / 2.0);
                self.k_i[g][i] = ki;
                self.r_prev[g][i] = r;
                gains[2 * g][i] = kp;
                gains[2 * g + 1][i] = ki;
                v[i] += (kp + ki) * signal[g][i];
            }
        }
        ([v[0] + v[2], v[1] + v[3]], gains)
    }
}

/// `[positions, velocities]` as the four channels `[x, y, ẋ, ẏ]`.
fn flat([p, v]: [[f64; 2]; 2]) -> [f64; 4] {
    [p[0], p[1], v[0], v[1]]
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

#[test]
fn every_gain_element_follows_its_formula() {
    let params = test_params();
    let dsac = params.build(Cartesian).unwrap();
    let t = params.tracking;
    let model = ReferenceModel::new(t.omega_n, t.zeta, t.dt).unwrap();
    let mut state = dsac.initial_state(&Vector2::new(0.5, -0.25));
    state.x_m = channels([0.5, -0.25], [0.1, 0.2]);
    let mut hand = HandDsac {
        p: params,
        k_i: [[0.0; 4]; 3],
        r_prev: [[0.0; 4]; 3],
    };
    let inputs = [
        ([0.3, -0.1], [0.05, 0.4], [1.0, 2.0, 3.0, 4.0]),
        ([0.35, -0.2], [-0.3, 0.1], [1.1, 1.9, -0.5, 0.25]),
        ([0.1, 0.0], [0.0, -0.6], [0.0, -1.0, 2.0, 0.7]),
        ([-0.4, 0.9], [1.2, 0.3], [0.2, 0.1, 0.0, -2.0]),
    ];
    for (q, qd, u) in inputs {
        let x_m = state.x_m;
        let e = [x_m[0] - q[0], x_m[1] - q[1], x_m[2] - qd[0], x_m[3] - qd[1]];
        let (f, g) = hand.step(e, flat(x_m.into()), u);
        let out = dsac.step(
            &mut state,
            &Vector2::from(q),
            &Vector2::from(qd),
            &Channels::from_column_slice(&u),
        );
        let got = [
            out.gains.e.p,
            out.gains.e.i,
            out.gains.x.p,
            out.gains.x.i,
            out.gains.u.p,
            out.gains.u.i,
        ];
        for (want, got) in g.iter().zip(got) {
            for i in 0..4 {
                assert!(
                    close(got[i], want[i]),
                    "gain element {i}: {} vs {}",
                    got[i],
                    want[i]
                );
            }
        }
        for i in 0..4 {
            assert!(close(out.e_y[i], e[i]));
        }
        assert_eq!(out.y_m, x_m);
        assert!(close(out.force.x, f[0]) && close(out.force.y, f[1]));
        assert_eq!(out.tau, out.force); // J = I
        assert_eq!(
            state.x_m,
            model.step(&x_m, &Channels::from_column_slice(&u))
        );
    }
}

/// If the arm is exactly where the model is, nothing adapts and no torque is applied, however the
/// command moves.
#[test]
fn zero_error_means_no_adaptation() {
    let dsac = test_params().build(Cartesian).unwrap();
    let dmsac = DmsacParams {
        tracking: TrackingParams {
            dt: 0.01,
            ..TrackingParams::paper()
        },
        ..DmsacParams::paper()
    }
    .build(Cartesian)
    .unwrap();
    let mut s = dsac.initial_state(&Vector2::new(0.2, 0.1));
    let mut m = dmsac.initial_state(&Vector2::new(0.2, 0.1));
    for n in 0..500 {
        let u = channels([(n as f64 * 0.01).sin(), 1.0], [0.3, -0.2]);
        let (q, qd) = (
            Vector2::new(s.x_m[0], s.x_m[1]),
            Vector2::new(s.x_m[2], s.x_m[3]),
        );
        let out = dsac.step(&mut s, &q, &qd, &u);
        assert_eq!(out.e_y, Channels::<f64>::zeros());
        assert_eq!(out.tau, Vector2::zeros());
        for g in [out.gains.e, out.gains.x, out.gains.u] {
            assert_eq!(g.total(), Channels::<f64>::zeros());
        }
        let (q, qd) = (
            Vector2::new(m.x_m[0], m.x_m[1]),
            Vector2::new(m.x_m[2], m.x_m[3]),
        );
        let out = dmsac.step(&mut m, &q, &qd, &u);
        assert_eq!(out.gains.total(), Channels::<f64>::zeros());
        assert_eq!(out.tau, Vector2::zeros());
    }
    assert_ne!(s.x_m[0], 0.2, "the model moved");
}

/// Decentralization: perturbing one channel's measurement changes that channel's gains only.
#[test]
fn each_channel_adapts_from_its_own_channel_only() {
    let dsac = test_params().build(Cartesian).unwrap();
    for channel in 0..4 {
        let mut a = dsac.initial_state(&Vector2::new(0.0, 0.0));
        let mut b = a;
        for n in 0..200 {
            let x = n as f64 * 0.05;
            let q = Vector2::new(0.1 * x.sin(), -0.05 * x.cos());
            let qd = Vector2::new(0.2 * x.cos(), 0.3 * x.sin());
            let u = channels([x.sin(), x.cos()], [0.5, -0.5]);
            let (mut qb, mut qdb) = (q, qd);
            let bump = 0.01 * (1.0 + x.sin());
            match channel {
                0 => qb.x += bump,
                1 => qb.y += bump,
                2 => qdb.x += bump,
                _ => qdb.y += bump,
            }
            let oa = dsac.step(&mut a, &q, &qd, &u);
            let ob = dsac.step(&mut b, &qb, &qdb, &u);
            let pairs = [
                (oa.gains.e.p, ob.gains.e.p),
                (oa.gains.e.i, ob.gains.e.i),
                (oa.gains.x.p, ob.gains.x.p),
                (oa.gains.x.i, ob.gains.x.i),
                (oa.gains.u.p, ob.gains.u.p),
                (oa.gains.u.i, ob.gains.u.i),
            ];
            assert_ne!(
                oa.gains.e.p[channel], ob.gains.e.p[channel],
                "channel {channel} must react to its own error"
            );
            for (ga, gb) in pairs {
                for i in 0..4 {
                    if i != channel {
                        assert_eq!(ga[i], gb[i], "channel {i} reacted to channel {channel}");
                    }
                }
            }
        }
    }
}

/// One gain's rates or leakages, `[positions, velocities]`.
type Rates = [[f64; 2]; 2];

/// Checks one gain's elements against their own σ-modification bounds (docs/model.md §5): with
/// R_i the largest |r_i| so far, |k_P,i| ≤ γ_P,i R_i and, the Tustin element being a stable
/// filter of DC gain γ_I,i/σ_i started at zero, |k_I,i| ≤ γ_I,i R_i / σ_i. Element by element:
/// a σ or γ applied to the wrong channel breaks the bound of one element even when the largest
/// element stays below the largest bound.
fn within_own_bounds(
    what: &str,
    g: &GainElements<f64>,
    (gamma_p, gamma_i, sigma): (Rates, Rates, Rates),
    r_max: [f64; 4],
) {
    let slack = 1.0 + 1e-12;
    let (gamma_p, gamma_i, sigma) = (flat(gamma_p), flat(gamma_i), flat(sigma));
    for i in 0..4 {
        let (p_bound, i_bound) = (gamma_p[i] * r_max[i], gamma_i[i] * r_max[i] / sigma[i]);
        assert!(
            g.p[i].abs() <= p_bound * slack,
            "{what} k_P,{i} = {} > {p_bound}",
            g.p[i]
        );
        assert!(
            g.i[i].abs() <= i_bound * slack,
            "{what} k_I,{i} = {} > {i_bound}",
            g.i[i]
        );
    }
}

/// Every integral gain element stays within its own σ-modification bound γ_I,i R_i / σ_i, and
/// with a constant regressor reaches it (the Tustin element keeps the DC gain γ/σ exactly), so
/// the bound is the element's own and not a neighbour's. The leakages differ by 32× or more
/// across the elements of each gain; the regressors are held constant by setting x_m before each
/// step and measuring y = x_m − e (Cartesian arm: y = [q; q̇]).
#[test]
fn each_gain_element_stays_within_its_own_sigma_modification_bound() {
    let params = DsacParams {
        tracking: TrackingParams {
            dt: 0.01,
            omega_n: 4.0,
            zeta: 0.7,
            ..TrackingParams::paper()
        },
        gamma_pe: [[1.0, 2.0], [3.0, 4.0]],
        gamma_ie: [[5.0, 6.0], [7.0, 8.0]],
        sigma_e: [[0.5, 2.0], [8.0, 32.0]],
        gamma_px: [[0.5, 1.5], [2.5, 3.5]],
        gamma_ix: [[4.5, 5.5], [6.5, 7.5]],
        sigma_x: [[32.0, 8.0], [2.0, 0.5]],
        gamma_pu: [[9.0, 8.0], [7.0, 6.0]],
        gamma_iu: [[1.25, 2.25], [3.25, 4.25]],
        sigma_u: [[2.0, 0.5], [32.0, 8.0]],
    };
    let dsac = params.build(Cartesian).unwrap();
    let dmsac = DmsacParams {
        tracking: params.tracking,
        gamma_pe: params.gamma_pe,
        gamma_ie: params.gamma_ie,
        sigma_e: [[16.0, 1.0], [0.5, 4.0]],
    }
    .build(Cartesian)
    .unwrap();
    let m = dmsac.params();
    let rates = [
        (params.gamma_pe, params.gamma_ie, params.sigma_e),
        (params.gamma_px, params.gamma_ix, params.sigma_x),
        (params.gamma_pu, params.gamma_iu, params.sigma_u),
        (m.gamma_pe, m.gamma_ie, m.sigma_e),
    ];
    let x_m = channels([1.5, -0.75], [0.2, 0.6]);
    let u_m = channels([2.0, -1.0], [0.84, -0.3]);
    let (q, q_dot) = (Vector2::new(1.2, -0.55), Vector2::new(-0.3, 1.0));
    let e = x_m - channels([q.x, q.y], [q_dot.x, q_dot.y]); // (0.3, −0.2, 0.5, −0.4)
    // |r| = |e ∘ s| for s = e_y, x_m, u_m; the DMSAC K_e sees e ∘ e too.
    let r: [[f64; 4]; 4] = [
        e.component_mul(&e),
        e.component_mul(&x_m),
        e.component_mul(&u_m),
        e.component_mul(&e),
    ]
    .map(|v| flat(v.abs().into()));
    let names = ["DSAC K_e", "DSAC K_x", "DSAC K_u", "DMSAC K_e"];
    let mut s = dsac.initial_state(&q);
    let mut sm = dmsac.initial_state(&q);
    // 60 s: the slowest element (σ = 0.5) is within e^{-30} of its steady state.
    let mut last = [GainElements::default(); 4];
    for _ in 0..6000 {
        (s.x_m, sm.x_m) = (x_m, x_m);
        let out = dsac.step(&mut s, &q, &q_dot, &u_m);
        let out_m = dmsac.step(&mut sm, &q, &q_dot, &u_m);
        assert_eq!(out.e_y, e);
        last = [out.gains.e, out.gains.x, out.gains.u, out_m.gains];
        for k in 0..4 {
            within_own_bounds(names[k], &last[k], rates[k], r[k]);
        }
    }
    for k in 0..4 {
        let (_, gamma_i, sigma) = rates[k];
        let (gamma_i, sigma) = (flat(gamma_i), flat(sigma));
        for i in 0..4 {
            let bound = gamma_i[i] * r[k][i] / sigma[i];
            assert!(
                (last[k].i[i].abs() - bound).abs() <= 1e-9 * bound,
                "{} k_I,{i} = {} did not reach its bound {bound}",
                names[k],
                last[k].i[i]
            );
        }
    }
}

fn paper_arm() -> TwoLinkArm<f64> {
    TwoLinkArm::new(ArmParams::paper()).unwrap()
}

/// DMSAC is DSAC with K_x = K_u = 0: the same closed loop gives the same torques, bit for bit.
#[test]
fn dmsac_equals_dsac_without_state_and_input_gains() {
    let arm = paper_arm();
    let dm = DmsacParams::<f64>::paper();
    let dsac = DsacParams {
        gamma_pe: dm.gamma_pe,
        gamma_ie: dm.gamma_ie,
        sigma_e: dm.sigma_e,
        gamma_px: [[0.0; 2]; 2],
        gamma_ix: [[0.0; 2]; 2],
        gamma_pu: [[0.0; 2]; 2],
        gamma_iu: [[0.0; 2]; 2],
        ..DsacParams::paper()
    }
    .build(arm)
    .unwrap();
    let dmsac: Dmsac<f64, _> = dm.build(arm).unwrap();
    let q0 = arm
        .inverse_kinematics(&Vector2::new(6.3, -6.3), Elbow::Positive)
        .unwrap();
    let (mut sa, mut sb) = (dsac.initial_state(&q0), dmsac.initial_state(&q0));
    let (mut arm_a, mut arm_b) = (ArmState::at_rest(q0), ArmState::at_rest(q0));
    for n in 0..3000 {
        let t = n as f64 * 1e-3;
        let u = channels([6.3, -6.3 + 0.84 * t], [0.0, 0.84]);
        let oa = dsac.step(&mut sa, &arm_a.q, &arm_a.q_dot, &u);
        let ob = dmsac.step(&mut sb, &arm_b.q, &arm_b.q_dot, &u);
        assert_eq!(oa.tau, ob.tau, "step {n}");
        assert_eq!(oa.gains.e, ob.gains);
        arm_a = arm.rk4_step(&arm_a, &oa.tau, 1e-3);
        arm_b = arm.rk4_step(&arm_b, &ob.tau, 1e-3);
    }
    assert!(arm_a.q_dot.norm() > 0.01, "the arm moved");
}

#[test]
fn every_invalid_parameter_is_named() {
    type Field = fn(&mut DsacParams<f64>) -> &mut [[f64; 2]; 2];
    let fields: [(&str, Field); 9] = [
        ("gamma_pe", |p| &mut p.gamma_pe),
        ("gamma_ie", |p| &mut p.gamma_ie),
        ("sigma_e", |p| &mut p.sigma_e),
        ("gamma_px", |p| &mut p.gamma_px),
        ("gamma_ix", |p| &mut p.gamma_ix),
        ("sigma_x", |p| &mut p.sigma_x),
        ("gamma_pu", |p| &mut p.gamma_pu),
        ("gamma_iu", |p| &mut p.gamma_iu),
        ("sigma_u", |p| &mut p.sigma_u),
    ];
    for (name, field) in fields {
        for (bad, err) in [
            (f64::NAN, ParamError::NonFinite(name)),
            (f64::INFINITY, ParamError::NonFinite(name)),
            (-1.0, ParamError::Negative(name)),
        ] {
            let mut p = DsacParams::paper();
            field(&mut p)[1][0] = bad; // ẋ
            assert_eq!(p.build(Cartesian).err(), Some(err));
        }
    }
    type Scalar = fn(&mut DsacParams<f64>) -> &mut f64;
    let scalars: [(&str, Scalar); 3] = [
        ("tracking.dt", |p| &mut p.tracking.dt),
        ("tracking.omega_n", |p| &mut p.tracking.omega_n),
        ("tracking.zeta", |p| &mut p.tracking.zeta),
    ];
    for (name, field) in scalars {
        for (bad, err) in [
            (0.0, ParamError::NonPositive(name)),
            (-1e-3, ParamError::NonPositive(name)),
            (f64::NAN, ParamError::NonFinite(name)),
        ] {
            let mut p = DsacParams::paper();
            *field(&mut p) = bad;
            assert_eq!(p.build(Cartesian).err(), Some(err));
        }
    }
    let bad = DmsacParams {
        sigma_e: [[0.0, -0.5], [0.0, 0.0]],
        ..DmsacParams::<f32>::paper()
    };
    let arm32 = TwoLinkArm::new(ArmParams::<f32>::paper()).unwrap();
    assert_eq!(
        bad.build(arm32).err(),
        Some(ParamError::Negative("sigma_e"))
    );
    let bad = DmsacParams {
        tracking: TrackingParams {
            dt: 0.0,
            ..TrackingParams::paper()
        },
        ..DmsacParams::<f32>::paper()
    };
    assert_eq!(
        bad.build(arm32).err(),
        Some(ParamError::NonPositive("tracking.dt"))
    );
    let bad = DmsacParams {
        gamma_ie: [[f32::NAN; 2]; 2],
        ..DmsacParams::<f32>::paper()
    };
    assert_eq!(
        bad.build(arm32).err(),
        Some(ParamError::NonFinite("gamma_ie"))
    );
}
