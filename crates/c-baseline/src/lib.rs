//! **Bench-only.** A plain scalar C99 implementation of the DSAC step and of the paper's
//! closed-loop simulation (`c/sac_baseline.c`, compiled with `-O2` by the `cc` crate), behind a
//! safe Rust wrapper. It is the baseline of the workspace benchmarks (`step/dsac_c`,
//! `sim/paper_dsac_c`): what a user would otherwise hand-write in C.
//!
//! The C code uses the same equations, the same order of operations and the same precomputed
//! coefficients as `sac-plant`, `sac-refmodel`, `sac-adapt` and `sac-closed-loop`; the wrappers take
//! their configuration from the Rust objects so both sides run the same problem, and the root
//! package's `tests/c_baseline.rs` checks that both compute the same trajectory. Sine and cosine
//! come from the C library (`sin`, `cos` of `<math.h>`), as a C programmer would write it.
//!
//! ```
//! use sac_adapt::DsacParams;
//! use sac_c_baseline::{CClosedLoop, CDsac};
//! use sac_plant::{ArmParams, Elbow, TwoLinkArm};
//! use sac_closed_loop::SquarePath;
//!
//! let arm = TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap();
//! let dsac = DsacParams::paper().build(arm).unwrap();
//! let c = CDsac::from_rust(&dsac);
//! let mut s = c.initial_state(&[-1.5, 0.28]);
//! let tau = c.step(&mut s, &[-1.5, 0.28], &[0.0, 0.0], &[6.3, -6.3, 0.0, 0.84]);
//! assert!(tau.iter().all(|t| t.is_finite()));
//!
//! let mut sim = CClosedLoop::start(&dsac, &arm, &SquarePath::paper(), 1e-3, Elbow::Positive).unwrap();
//! sim.run(1000);
//! assert_eq!(sim.n(), 1000);
//! ```
#![deny(missing_docs)]

mod ffi;

use sac_adapt::{Channels, Dsac, DsacParams, channels};
use sac_closed_loop::SquarePath;
use sac_plant::{Elbow, TwoLinkArm, Unreachable};

/// A task signal of the paper's arm as the C code takes it: `[x, y, ẋ, ẏ]`.
pub fn channel_array(c: &Channels<f64>) -> [f64; 4] {
    let [[x, y], [x_dot, y_dot]]: [[f64; 2]; 2] = (*c).into();
    [x, y, x_dot, y_dot]
}

/// The C DSAC controller's configuration (`sac_c_dsac`).
#[derive(Clone, Copy, Debug)]
pub struct CDsac {
    cfg: ffi::Dsac,
}

/// The C DSAC controller's state (`sac_c_dsac_state`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CDsacState {
    raw: ffi::DsacState,
}

impl CDsacState {
    /// The reference model state x_m\[n\], `[x, y, ẋ, ẏ]`.
    pub fn x_m(&self) -> [f64; 4] {
        self.raw.x_m
    }

    /// The integral gains k_I\[n−1\] of K_e, K_x, K_u (in that order), per channel.
    pub fn k_i(&self) -> [[f64; 4]; 3] {
        self.raw.k
    }
}

impl CDsac {
    /// The C controller configured exactly as `dsac`: the same parameters, the same arm lengths,
    /// and the reference model's own exact-ZOH coefficients, read off it (one step from each unit
    /// state and input, which is exact: every other product is by zero). The C code precomputes
    /// the Tustin coefficients with the same formula as `sac-adapt`.
    pub fn from_rust(dsac: &Dsac<f64, TwoLinkArm<f64>>) -> Self {
        let p: &DsacParams<f64> = dsac.params();
        let [l1, l2] = dsac.kinematics().params().length;
        let model = dsac.reference_model();
        let zero = Channels::zeros();
        let a_p = model.step(&channels([1.0, 0.0], [0.0, 0.0]), &zero);
        let a_v = model.step(&channels([0.0, 0.0], [1.0, 0.0]), &zero);
        let b_p = model.step(&zero, &channels([1.0, 0.0], [0.0, 0.0]));
        let b_v = model.step(&zero, &channels([0.0, 0.0], [1.0, 0.0]));
        // Row-major one-axis blocks: row 0 → position (x), row 1 → velocity (ẋ).
        let ([ap_x, _, ap_v, _], [av_x, _, av_v, _]) = (channel_array(&a_p), channel_array(&a_v));
        let ([bp_x, _, bp_v, _], [bv_x, _, bv_v, _]) = (channel_array(&b_p), channel_array(&b_v));
        let ad = [ap_x, av_x, ap_v, av_v];
        let bd = [bp_x, bv_x, bp_v, bv_v];
        // Gain order K_e, K_x, K_u, each in channel order [x, y, ẋ, ẏ].
        let cat = |a: [[f64; 2]; 2], b: [[f64; 2]; 2], c: [[f64; 2]; 2]| {
            let mut out = [0.0; 12];
            for (o, v) in out
                .iter_mut()
                .zip([a, b, c].into_iter().flatten().flatten())
            {
                *o = v;
            }
            out
        };
        let mut cfg = ffi::Dsac::default();
        ffi::sac_c_dsac_init(
            &mut cfg,
            l1,
            l2,
            &ad,
            &bd,
            &cat(p.gamma_pe, p.gamma_px, p.gamma_pu),
            &cat(p.gamma_ie, p.gamma_ix, p.gamma_iu),
            &cat(p.sigma_e, p.sigma_x, p.sigma_u),
            p.tracking.dt,
        );
        Self { cfg }
    }

    /// The initial state for an arm at rest at `q` (as `Dsac::initial_state`).
    pub fn initial_state(&self, q: &[f64; 2]) -> CDsacState {
        let mut raw = ffi::DsacState::default();
        ffi::sac_c_dsac_initial_state(&self.cfg, &mut raw, q);
        CDsacState { raw }
    }

    /// A state with the given reference model state, integral gains k_I\[n−1\] and regressors
    /// u\[n−1\] (gain order K_e, K_x, K_u), e.g. to start the C step from a Rust state.
    pub fn state_from(
        &self,
        x_m: [f64; 4],
        k_i: [[f64; 4]; 3],
        u_prev: [[f64; 4]; 3],
    ) -> CDsacState {
        CDsacState {
            raw: ffi::DsacState {
                x_m,
                k: k_i,
                u_prev,
            },
        }
    }

    /// One DSAC step in C; returns τ\[n\].
    #[inline]
    pub fn step(
        &self,
        state: &mut CDsacState,
        q: &[f64; 2],
        q_dot: &[f64; 2],
        u_m: &[f64; 4],
    ) -> [f64; 2] {
        let mut tau = [0.0; 2];
        ffi::sac_c_dsac_step(&self.cfg, &mut state.raw, q, q_dot, u_m, &mut tau);
        tau
    }
}

/// The C two-link arm (`sac_c_arm`).
#[derive(Clone, Copy, Debug)]
pub struct CArm {
    raw: ffi::Arm,
}

impl CArm {
    /// The arm with `arm`'s parameters (rod inertias when none are given).
    pub fn from_rust(arm: &TwoLinkArm<f64>) -> Self {
        let p = arm.params();
        let mut raw = ffi::Arm::default();
        ffi::sac_c_arm_init(&mut raw, &p.mass, &p.length, &p.com, &p.inertia_or_rod());
        Self { raw }
    }

    /// One RK4 step of length `dt` with `tau` held; returns (q, q̇) at the end of the step.
    pub fn rk4_step(
        &self,
        q: &[f64; 2],
        q_dot: &[f64; 2],
        tau: &[f64; 2],
        dt: f64,
    ) -> ([f64; 2], [f64; 2]) {
        let (mut q_out, mut q_dot_out) = ([0.0; 2], [0.0; 2]);
        ffi::sac_c_arm_rk4(&self.raw, q, q_dot, tau, dt, &mut q_out, &mut q_dot_out);
        (q_out, q_dot_out)
    }
}

/// The C square path (`sac_c_path`).
#[derive(Clone, Copy, Debug)]
pub struct CPath {
    raw: ffi::Path,
}

impl CPath {
    /// The same square as `path`.
    pub fn from_rust(path: &SquarePath<f64>) -> Self {
        let mut raw = ffi::Path {
            side_time: path.side_time(),
            period: path.period(),
            laps: path.laps(),
            ..ffi::Path::default()
        };
        for (k, (c, v)) in raw
            .corner
            .iter_mut()
            .zip(raw.velocity.iter_mut())
            .enumerate()
        {
            let (pc, pv) = (path.corner(k), path.side_velocity(k));
            *c = [pc.x, pc.y];
            *v = [pv.x, pv.y];
        }
        Self { raw }
    }

    /// u_m(t) = `[x_d, y_d, ẋ_d, ẏ_d]`.
    pub fn sample(&self, t: f64) -> [f64; 4] {
        let mut u_m = [0.0; 4];
        ffi::sac_c_path_sample(&self.raw, t, &mut u_m);
        u_m
    }
}

/// The C closed loop of DSAC and the arm on the square path (`sac_c_sim`), as
/// `sac_closed_loop::ClosedLoop` runs it.
#[derive(Clone, Copy, Debug)]
pub struct CClosedLoop {
    dsac: CDsac,
    arm: CArm,
    path: CPath,
    dt: f64,
    sim: ffi::Sim,
}

impl CClosedLoop {
    /// The C loop with the same controller, plant, path and sample time as
    /// `ClosedLoop::start(dsac, plant, path, dt, elbow)`; the arm starts at rest on the first
    /// corner (the C code solves the inverse kinematics itself).
    pub fn start(
        dsac: &Dsac<f64, TwoLinkArm<f64>>,
        plant: &TwoLinkArm<f64>,
        path: &SquarePath<f64>,
        dt: f64,
        elbow: Elbow,
    ) -> Result<Self, Unreachable> {
        // The Rust solver gives the error its details; the C one must then succeed too.
        plant.inverse_kinematics(&path.corner(0), elbow)?;
        let mut this = Self {
            dsac: CDsac::from_rust(dsac),
            arm: CArm::from_rust(plant),
            path: CPath::from_rust(path),
            dt,
            sim: ffi::Sim::default(),
        };
        let rc = ffi::sac_c_sim_start(
            &mut this.sim,
            &this.dsac.cfg,
            &this.arm.raw,
            &this.path.raw,
            i32::from(elbow == Elbow::Positive),
        );
        if rc != 0 {
            let [l1, l2] = plant.params().length;
            return Err(Unreachable {
                distance: path.corner(0).norm(),
                min_reach: (l1 - l2).abs(),
                max_reach: l1 + l2,
            });
        }
        Ok(this)
    }

    /// Runs `steps` closed-loop steps in C (one call, no per-step crossing into Rust).
    pub fn run(&mut self, steps: u32) {
        ffi::sac_c_sim_run(
            &mut self.sim,
            &self.dsac.cfg,
            &self.arm.raw,
            &self.path.raw,
            self.dt,
            steps,
        );
    }

    /// The index of the next step.
    pub fn n(&self) -> u32 {
        self.sim.n
    }

    /// The arm's joint angles at the next step.
    pub fn q(&self) -> [f64; 2] {
        self.sim.q
    }

    /// The arm's joint velocities at the next step.
    pub fn q_dot(&self) -> [f64; 2] {
        self.sim.q_dot
    }

    /// The torque of the last step.
    pub fn tau(&self) -> [f64; 2] {
        self.sim.tau
    }

    /// The controller's state (x_m and integral gains for the next step).
    pub fn controller(&self) -> CDsacState {
        CDsacState { raw: self.sim.ctrl }
    }
}
