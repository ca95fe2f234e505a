//! The C declarations, mirrored from `c/sac_baseline.h`.
//!
//! This is the only module of the workspace that allows `unsafe_code`, and only for one reason:
//! Rust requires foreign functions to be declared in an `unsafe extern` block (and the workspace's
//! `forbid(unsafe_code)` rejects that block itself). Every function is declared `safe`, so no call
//! site needs `unsafe`. That promise holds because each C function only reads and writes the
//! objects its arguments point to, within their declared sizes: the structs are `#[repr(C)]` with
//! the header's layout, and every array parameter is a Rust reference to an array of exactly the
//! length the header documents (references are never null and always valid for that length).
#![allow(unsafe_code)]

/// `sac_c_dsac`: the DSAC configuration.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Dsac {
    pub l1: f64,
    pub l2: f64,
    pub ad: [[f64; 2]; 2],
    pub bd: [[f64; 2]; 2],
    pub gamma_p: [[f64; 4]; 3],
    pub pole: [[f64; 4]; 3],
    pub gain: [[f64; 4]; 3],
}

/// `sac_c_dsac_state`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct DsacState {
    pub x_m: [f64; 4],
    pub k: [[f64; 4]; 3],
    pub u_prev: [[f64; 4]; 3],
}

/// `sac_c_arm`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Arm {
    pub a: f64,
    pub b: f64,
    pub d: f64,
    pub l1: f64,
    pub l2: f64,
}

/// `sac_c_path`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Path {
    pub corner: [[f64; 2]; 4],
    pub velocity: [[f64; 2]; 4],
    pub side_time: f64,
    pub period: f64,
    pub laps: u32,
}

/// `sac_c_sim`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Sim {
    pub q: [f64; 2],
    pub q_dot: [f64; 2],
    pub tau: [f64; 2],
    pub ctrl: DsacState,
    pub n: u32,
}

unsafe extern "C" {
    #[allow(clippy::too_many_arguments)]
    pub(crate) safe fn sac_c_dsac_init(
        c: &mut Dsac,
        l1: f64,
        l2: f64,
        ad: &[f64; 4],
        bd: &[f64; 4],
        gamma_p: &[f64; 12],
        gamma_i: &[f64; 12],
        sigma: &[f64; 12],
        dt: f64,
    );
    pub(crate) safe fn sac_c_dsac_initial_state(c: &Dsac, s: &mut DsacState, q: &[f64; 2]);
    pub(crate) safe fn sac_c_dsac_step(
        c: &Dsac,
        s: &mut DsacState,
        q: &[f64; 2],
        q_dot: &[f64; 2],
        u_m: &[f64; 4],
        tau: &mut [f64; 2],
    );
    pub(crate) safe fn sac_c_arm_init(
        arm: &mut Arm,
        mass: &[f64; 2],
        length: &[f64; 2],
        com: &[f64; 2],
        inertia: &[f64; 2],
    );
    pub(crate) safe fn sac_c_arm_rk4(
        arm: &Arm,
        q: &[f64; 2],
        q_dot: &[f64; 2],
        tau: &[f64; 2],
        dt: f64,
        q_out: &mut [f64; 2],
        q_dot_out: &mut [f64; 2],
    );
    pub(crate) safe fn sac_c_path_sample(p: &Path, t: f64, u_m: &mut [f64; 4]);
    pub(crate) safe fn sac_c_sim_start(
        sim: &mut Sim,
        c: &Dsac,
        arm: &Arm,
        p: &Path,
        elbow_positive: i32,
    ) -> i32;
    pub(crate) safe fn sac_c_sim_run(
        sim: &mut Sim,
        c: &Dsac,
        arm: &Arm,
        p: &Path,
        dt: f64,
        steps: u32,
    );
}
