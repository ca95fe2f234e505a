//! The C baseline of the benchmarks (crates/c-baseline) computes what the Rust crates compute, so
//! that `step/dsac_c` and `sim/paper_dsac_c` are an honest comparison: the same path, the same
//! plant step, the same DSAC step, and the same whole paper trajectory, to 1e-9 in f64.
//!
//! Each quantity's difference is measured against its own peak over the run (the torque at a
//! corner is hundreds of N·m, mid-side below 1 N·m). The two sides are not bit-identical: the C
//! code takes sin/cos from the C library, the Rust code from `libm`, and a 1-ulp difference in the
//! end-effector position (1e-15 m) reaches the torque multiplied by γ_Px x_m² |J| ≈ 4e4. Measured
//! here: about 3e-12 of the peak, so 1e-9 has a wide margin and still catches any real mismatch
//! (see `a_different_gain_is_detected`).
#![allow(clippy::unwrap_used)] // test helpers unwrap known-good fixtures

use nalgebra::Vector2;
use sac_adapt::{Dsac, DsacParams, DsacState};
use sac_c_baseline::{CArm, CClosedLoop, CDsac, CDsacState, CPath, channel_array};
use sac_closed_loop::{ClosedLoop, SquarePath};
use sac_plant::{ArmParams, ArmState, Elbow, TwoLinkArm};

const DT: f64 = 1e-3;
const PAPER_STEPS: u32 = 60_001;
/// Agreement asked of C and Rust, relative to each quantity's peak over the run.
const TOL: f64 = 1e-9;

fn arm() -> TwoLinkArm<f64> {
    TwoLinkArm::new(ArmParams::paper()).unwrap()
}

fn paper_dsac() -> Dsac<f64, TwoLinkArm<f64>> {
    DsacParams::paper().build(arm()).unwrap()
}

/// The largest difference and the largest Rust value seen for each named quantity.
#[derive(Default)]
struct Worst {
    rows: Vec<(&'static str, f64, f64)>,
}

impl Worst {
    fn add(&mut self, name: &'static str, c: &[f64], rust: &[f64]) {
        assert_eq!(c.len(), rust.len());
        let diff = c
            .iter()
            .zip(rust)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let peak = rust.iter().map(|b| b.abs()).fold(0.0, f64::max);
        match self.rows.iter_mut().find(|r| r.0 == name) {
            Some(r) => {
                r.1 = r.1.max(diff);
                r.2 = r.2.max(peak);
            }
            None => self.rows.push((name, diff, peak)),
        }
    }

    /// The worst difference relative to its quantity's peak, and that quantity's name.
    fn relative(&self) -> (f64, &'static str) {
        self.rows
            .iter()
            .map(|&(n, d, p)| (if p > 0.0 { d / p } else { d }, n))
            .fold((0.0, "-"), |a, b| if b.0 > a.0 { b } else { a })
    }

    fn report(&self, what: &str) {
        for (n, d, p) in &self.rows {
            println!("{what}: {n:>6}  |C − Rust| ≤ {d:.2e}  peak {p:.3e}");
        }
    }
}

fn k_of(s: &DsacState<f64>) -> [[f64; 4]; 3] {
    let a = &s.adaptation;
    [
        channel_array(&a.k_ie.k),
        channel_array(&a.k_ix.k),
        channel_array(&a.k_iu.k),
    ]
}

/// Runs the Rust and the C closed loop side by side for `steps` steps, comparing arm state,
/// torque and controller state after every step.
fn trajectory_difference(
    rust_ctrl: &Dsac<f64, TwoLinkArm<f64>>,
    c_ctrl: &Dsac<f64, TwoLinkArm<f64>>,
    steps: u32,
) -> Worst {
    let (plant, path) = (arm(), SquarePath::paper());
    let mut rust = ClosedLoop::start(rust_ctrl, &plant, &path, DT, Elbow::Positive).unwrap();
    let mut c = CClosedLoop::start(c_ctrl, &plant, &path, DT, Elbow::Positive).unwrap();
    let mut w = Worst::default();
    w.add("q", &c.q(), rust.arm.q.as_slice());
    for _ in 0..steps {
        let out = rust.step();
        c.run(1);
        w.add("tau", &c.tau(), out.out.tau.as_slice());
        w.add("q", &c.q(), rust.arm.q.as_slice());
        w.add("q_dot", &c.q_dot(), rust.arm.q_dot.as_slice());
        w.add("x_m", &c.controller().x_m(), rust.state.x_m.as_slice());
        let (ck, rk) = (c.controller().k_i(), k_of(&rust.state));
        w.add("k_Ie", &ck[0], &rk[0]);
        w.add("k_Ix", &ck[1], &rk[1]);
        w.add("k_Iu", &ck[2], &rk[2]);
    }
    assert_eq!(c.n(), rust.n());
    w
}

#[test]
fn the_whole_paper_trajectory_agrees_to_1e_9() {
    let dsac = paper_dsac();
    let w = trajectory_difference(&dsac, &dsac, PAPER_STEPS);
    w.report("paper run");
    let (worst, name) = w.relative();
    assert!(
        worst <= TOL,
        "C and Rust differ in {name} by {worst:e} of its peak"
    );
}

/// The comparison can fail: a C controller with one gain changed by 1 % is far outside the
/// tolerance within 2 s.
#[test]
fn a_different_gain_is_detected() {
    let rust = paper_dsac();
    let mut p = DsacParams::paper();
    p.gamma_ix[0][0] *= 1.01;
    let other = p.build(arm()).unwrap();
    let (worst, _) = trajectory_difference(&rust, &other, 2000).relative();
    assert!(
        worst > 1e3 * TOL,
        "a 1 % gain change went unnoticed ({worst:e})"
    );
}

/// A C controller state equal to the Rust one.
fn c_state_of(c: &CDsac, r: &DsacState<f64>) -> CDsacState {
    c.state_from(
        channel_array(&r.x_m),
        k_of(r),
        [
            channel_array(&r.adaptation.k_ie.u_prev),
            channel_array(&r.adaptation.k_ix.u_prev),
            channel_array(&r.adaptation.k_iu.u_prev),
        ],
    )
}

/// Step by step on the Rust loop's own inputs, each C step started from the Rust state (so a
/// mismatch shows in the step where it is, before the closed loop carries it on): the C DSAC
/// step, RK4 step and path agree with the Rust ones.
#[test]
fn each_step_agrees_on_the_rust_loops_inputs() {
    let (plant, path, dsac) = (arm(), SquarePath::paper(), paper_dsac());
    let (c_dsac, c_arm, c_path) = (
        CDsac::from_rust(&dsac),
        CArm::from_rust(&plant),
        CPath::from_rust(&path),
    );
    let mut rust = ClosedLoop::start(&dsac, &plant, &path, DT, Elbow::Positive).unwrap();
    let q0: [f64; 2] = rust.arm.q.into();
    let x_m0 = c_dsac.initial_state(&q0).x_m();
    for (a, b) in x_m0.iter().zip(rust.state.x_m.iter()) {
        assert!((a - b).abs() <= 1e-14, "initial x_m: {a} vs {b}");
    }
    let (mut step, mut rk4, mut sample) = (Worst::default(), Worst::default(), Worst::default());
    for _ in 0..PAPER_STEPS {
        let mut c_state = c_state_of(&c_dsac, &rust.state);
        let s = rust.step();
        let (q, q_dot, u_m): ([f64; 2], [f64; 2], [f64; 4]) =
            (s.arm.q.into(), s.arm.q_dot.into(), channel_array(&s.u_m));
        sample.add("u_m", &c_path.sample(s.t), &u_m);
        let tau = c_dsac.step(&mut c_state, &q, &q_dot, &u_m);
        step.add("tau", &tau, s.out.tau.as_slice());
        step.add("x_m", &c_state.x_m(), rust.state.x_m.as_slice());
        let (ck, rk) = (c_state.k_i(), k_of(&rust.state));
        step.add("k_Ie", &ck[0], &rk[0]);
        step.add("k_Ix", &ck[1], &rk[1]);
        step.add("k_Iu", &ck[2], &rk[2]);
        let (cq, cqd) = c_arm.rk4_step(&q, &q_dot, &s.out.tau.into(), DT);
        rk4.add("q", &cq, rust.arm.q.as_slice());
        rk4.add("q_dot", &cqd, rust.arm.q_dot.as_slice());
    }
    step.report("DSAC step");
    rk4.report("RK4 step");
    for (what, w) in [("DSAC step", &step), ("RK4 step", &rk4), ("path", &sample)] {
        let (worst, name) = w.relative();
        assert!(
            worst <= TOL,
            "{what}: {name} differs by {worst:e} of its peak"
        );
    }
}

#[test]
fn the_c_path_and_plant_agree_at_corners_and_ends() {
    let (plant, path) = (arm(), SquarePath::paper());
    let c_path = CPath::from_rust(&path);
    for t in [
        -1.0,
        0.0,
        7.5,
        14.999,
        15.0,
        30.0,
        45.0,
        59.999,
        60.0,
        1e9,
        f64::NAN,
    ] {
        let u: [f64; 4] = channel_array(&path.sample(t));
        assert_eq!(c_path.sample(t), u, "t = {t}");
    }
    let c_arm = CArm::from_rust(&plant);
    let s = ArmState {
        q: Vector2::new(-0.3, 1.2),
        q_dot: Vector2::new(0.5, -0.7),
    };
    let tau = Vector2::new(120.0, -40.0);
    let r = plant.rk4_step(&s, &tau, DT);
    let (q, qd) = c_arm.rk4_step(&s.q.into(), &s.q_dot.into(), &tau.into(), DT);
    for (a, b) in q.iter().chain(&qd).zip(r.q.iter().chain(r.q_dot.iter())) {
        assert!((a - b).abs() <= 1e-14 * b.abs().max(1.0), "{a} vs {b}");
    }
}
