//! Group `step`: the cost of one controller step (reference model, kinematics, adaptation,
//! torque) and of one plant RK4 step, on a ring of realistic inputs recorded from the paper's
//! closed-loop run, every input and output `black_box`ed. `step/dsac_c` is the same DSAC step in
//! plain C (crates/c-baseline), on the same inputs.
//!
//! Each controller keeps its state from step to step, as in a real loop; the inputs change every
//! step. The fuzzy controllers run on a ring from their own (table) run; `fuzzy_exact_f64` is the
//! centroid by quadrature. What is kept of the output is τ (the C step returns only τ; the Rust
//! step's other fields are copies of intermediate values a caller may read or ignore).
//!
//! `dsac_n3_f64` and `dsac_n7_f64` are DSAC on URDF robots as the harness builds them (the
//! generic chain's kinematics): the shipped `planar3.toml` (N = 3, P = 2, null-space damping)
//! and `panda.toml` (N = 7, P = 3, gravity feed-forward and null-space damping).
#![allow(clippy::expect_used, clippy::indexing_slicing, clippy::panic)] // benchmark set-up on known-good fixtures

mod common;

use common::{Input, RING, arm_f32, arm_f64, record};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{SVector, Vector2};
use sac_adapt::{Channels, Controller, DmsacParams, DsacParams, Evaluation, FuzzyParams};
use sac_c_baseline::{CDsac, channel_array};
use sac_closed_loop::ClosedLoop;
use sac_plant::ArmState;
use sac_sim::arm::SimArm;
use sac_sim::scenario::chains::ChainPrepared;
use sac_sim::scenario::{AnyPrepared, LoadedScenario, Prepared};
use std::hint::black_box;

/// The ring in f32 (each value rounded once).
struct Input32 {
    q: Vector2<f32>,
    q_dot: Vector2<f32>,
    u_m: Channels<f32>,
}

fn to_f32(ring: &[Input]) -> Vec<Input32> {
    ring.iter()
        .map(|i| Input32 {
            q: i.q.cast(),
            q_dot: i.q_dot.cast(),
            u_m: i.u_m.cast(),
        })
        .collect()
}

/// Benchmarks `ctrl.step` over the ring, the state carried from step to step.
fn bench_controller<T, C, const N: usize, const P: usize>(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    id: &str,
    ctrl: &C,
    ring: &[(SVector<T, N>, SVector<T, N>, Channels<T, P>)],
) where
    T: sac_adapt::Real,
    C: Controller<T, N, P>,
{
    let first = ring.first().expect("a non-empty ring");
    let mut state = ctrl.initial_state(&first.0);
    let mut i = 0usize;
    c.bench_function(id, |b| {
        b.iter(|| {
            let (q, q_dot, u_m) = &ring[i & (RING - 1)];
            i = i.wrapping_add(1);
            let out = ctrl.step(&mut state, black_box(q), black_box(q_dot), black_box(u_m));
            black_box(out.tau)
        })
    });
}

fn step(c: &mut Criterion) {
    let arm = arm_f64();
    let arm32 = arm_f32();
    let dsac = DsacParams::paper()
        .build(arm)
        .expect("paper gains are valid");
    let dsac32 = DsacParams::<f32>::paper()
        .build(arm32)
        .expect("paper gains are valid");
    let dmsac = DmsacParams::paper()
        .build(arm)
        .expect("paper gains are valid");
    let dmsac32 = DmsacParams::<f32>::paper()
        .build(arm32)
        .expect("paper gains are valid");

    let fuzzy_table = FuzzyParams::paper()
        .build(arm)
        .expect("paper fuzzy is valid");
    let fuzzy_table32 = FuzzyParams::<f32>::paper()
        .build(arm32)
        .expect("paper fuzzy is valid");
    let fuzzy_exact = FuzzyParams {
        evaluation: Evaluation::Exact,
        ..FuzzyParams::paper()
    }
    .build(arm)
    .expect("paper fuzzy is valid");

    let dsac_ring = record(&dsac);
    let dmsac_ring = record(&dmsac);
    let fuzzy_ring = record(&fuzzy_table);
    let f64_ring = |r: &[Input]| -> Vec<_> { r.iter().map(|i| (i.q, i.q_dot, i.u_m)).collect() };
    let f32_ring = |r: &[Input]| -> Vec<_> {
        to_f32(r)
            .into_iter()
            .map(|i| (i.q, i.q_dot, i.u_m))
            .collect()
    };

    let mut g = c.benchmark_group("step");
    bench_controller(&mut g, "dsac_f64", &dsac, &f64_ring(&dsac_ring));
    bench_controller(&mut g, "dsac_f32", &dsac32, &f32_ring(&dsac_ring));
    bench_controller(&mut g, "dmsac_f64", &dmsac, &f64_ring(&dmsac_ring));
    bench_controller(&mut g, "dmsac_f32", &dmsac32, &f32_ring(&dmsac_ring));
    bench_controller(
        &mut g,
        "fuzzy_table_f64",
        &fuzzy_table,
        &f64_ring(&fuzzy_ring),
    );
    bench_controller(
        &mut g,
        "fuzzy_table_f32",
        &fuzzy_table32,
        &f32_ring(&fuzzy_ring),
    );
    bench_controller(
        &mut g,
        "fuzzy_exact_f64",
        &fuzzy_exact,
        &f64_ring(&fuzzy_ring),
    );

    // The C baseline on the same inputs, as plain arrays (no conversion inside the loop).
    {
        let cdsac = CDsac::from_rust(&dsac);
        let c_ring: Vec<([f64; 2], [f64; 2], [f64; 4])> = dsac_ring
            .iter()
            .map(|i| (i.q.into(), i.q_dot.into(), channel_array(&i.u_m)))
            .collect();
        let mut state = cdsac.initial_state(&c_ring[0].0);
        let mut i = 0usize;
        g.bench_function("dsac_c", |b| {
            b.iter(|| {
                let (q, q_dot, u_m) = &c_ring[i & (RING - 1)];
                i = i.wrapping_add(1);
                black_box(cdsac.step(&mut state, black_box(q), black_box(q_dot), black_box(u_m)))
            })
        });
    }

    // The plant alone: one RK4 step (four forward dynamics) from recorded states and torques.
    {
        let plant_ring: Vec<(ArmState<f64>, Vector2<f64>)> = dsac_ring
            .iter()
            .map(|i| {
                (
                    ArmState {
                        q: i.q,
                        q_dot: i.q_dot,
                    },
                    i.tau,
                )
            })
            .collect();
        let mut i = 0usize;
        g.bench_function("plant_rk4_f64", |b| {
            b.iter(|| {
                let (s, tau) = &plant_ring[i & (RING - 1)];
                i = i.wrapping_add(1);
                black_box(arm.rk4_step(black_box(s), black_box(tau), black_box(common::DT)))
            })
        });
    }
    // URDF robots, as the harness runs them (chain kinematics): the redundant planar arm with
    // null-space damping (N = 3, P = 2) and the Panda with gravity feed-forward and null-space
    // damping (N = 7, P = 3), on inputs recorded from their shipped scenarios.
    {
        let AnyPrepared::Chain(ChainPrepared::N3P2(p3)) = shipped("planar3.toml") else {
            panic!("planar3 is a three-joint, two-axis robot")
        };
        let dsac3 = p3.dsac.as_ref().expect("planar3.toml has [dsac]");
        bench_controller(&mut g, "dsac_n3_f64", dsac3, &record_robot(dsac3, &p3));
        let AnyPrepared::Chain(ChainPrepared::N7P3(p7)) = shipped("panda.toml") else {
            panic!("the Panda is a seven-joint, three-axis robot")
        };
        let dsac7 = p7.dsac.as_ref().expect("panda.toml has [dsac]");
        bench_controller(&mut g, "dsac_n7_f64", dsac7, &record_robot(dsac7, &p7));
    }
    g.finish();
}

/// A shipped scenario of `crates/sim/scenarios`, prepared.
fn shipped(file: &str) -> AnyPrepared {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("crates/sim/scenarios")
        .join(file);
    LoadedScenario::read(&path)
        .and_then(|s| s.prepare_any())
        .expect("the shipped scenarios are valid")
}

/// [`RING`] inputs spread over a whole run of `ctrl` on the prepared robot scenario `p`.
fn record_robot<C, A, const N: usize, const P: usize>(
    ctrl: &C,
    p: &Prepared<A, N, P>,
) -> Vec<(SVector<f64, N>, SVector<f64, N>, Channels<f64, P>)>
where
    C: Controller<f64, N, P>,
    A: SimArm<N, P>,
{
    let start = p.path.start_point::<P>();
    let q0 = p
        .arm
        .start(&start, &p.start)
        .expect("the start is reachable");
    let mut sim = ClosedLoop::at_rest(ctrl, &p.arm, &p.path, p.dt, q0);
    let stride = (p.steps as usize / RING).max(1);
    (0..p.steps as usize)
        .map(|_| sim.step())
        .step_by(stride)
        .take(RING)
        .map(|s| (s.arm.q, s.arm.q_dot, s.u_m))
        .collect()
}

criterion_group!(benches, step);
criterion_main!(benches);
