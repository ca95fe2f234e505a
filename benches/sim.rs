//! Group `sim`: the whole paper scenario, 60 s at 1 ms = 60,001 closed-loop steps (controller,
//! square path and RK4 plant), no output; `sim/paper_dsac_c` is the same loop in plain C.
//! Group `scaling`: the DSAC loop over 1,000 to 60,001 steps, to show the cost per step does not
//! grow with the length of the run (the cost is linear in the number of steps).
#![allow(clippy::expect_used, clippy::indexing_slicing)] // benchmark set-up on known-good fixtures

#[allow(dead_code)] // the ring recorder is for the step benches
mod common;

use common::{DT, PAPER_STEPS, arm_f64};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use sac_adapt::{Controller, DmsacParams, DsacParams, FuzzyParams};
use sac_c_baseline::CClosedLoop;
use sac_plant::{Elbow, TwoLinkArm};
use sac_scenario::{ClosedLoop, SquarePath};
use std::hint::black_box;
use std::time::Duration;

/// Runs `steps` closed-loop steps from the paper's start; returns the final arm state so that
/// nothing can be optimised away.
fn run<C: Controller<f64>>(
    ctrl: &C,
    arm: &TwoLinkArm<f64>,
    path: &SquarePath<f64>,
    steps: u32,
) -> sac_plant::ArmState<f64> {
    let mut sim = ClosedLoop::start(ctrl, arm, path, DT, Elbow::Positive)
        .expect("the paper's start corner is reachable");
    for _ in 0..steps {
        sim.step();
    }
    black_box(sim.state);
    sim.arm
}

fn sim(c: &mut Criterion) {
    let arm = arm_f64();
    let path = SquarePath::paper();
    let dsac = DsacParams::paper()
        .build(arm)
        .expect("paper gains are valid");
    let dmsac = DmsacParams::paper()
        .build(arm)
        .expect("paper gains are valid");
    // The paper's fuzzy controller, table evaluation (its default, and the firmware's).
    let fuzzy = FuzzyParams::paper()
        .build(arm)
        .expect("paper fuzzy is valid");

    let mut g = c.benchmark_group("sim");
    g.sample_size(20).measurement_time(Duration::from_secs(8));
    g.bench_function("paper_dsac", |b| {
        b.iter(|| run(black_box(&dsac), &arm, &path, black_box(PAPER_STEPS)))
    });
    g.bench_function("paper_dsac_c", |b| {
        b.iter(|| {
            let mut sim = CClosedLoop::start(black_box(&dsac), &arm, &path, DT, Elbow::Positive)
                .expect("the paper's start corner is reachable");
            sim.run(black_box(PAPER_STEPS));
            (sim.q(), sim.q_dot())
        })
    });
    g.bench_function("paper_dmsac", |b| {
        b.iter(|| run(black_box(&dmsac), &arm, &path, black_box(PAPER_STEPS)))
    });
    g.bench_function("paper_fuzzy", |b| {
        b.iter(|| run(black_box(&fuzzy), &arm, &path, black_box(PAPER_STEPS)))
    });
    g.finish();

    let mut g = c.benchmark_group("scaling");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    for steps in [1_000u32, 4_000, 15_000, PAPER_STEPS] {
        g.bench_with_input(BenchmarkId::new("paper_dsac", steps), &steps, |b, &n| {
            b.iter(|| run(black_box(&dsac), &arm, &path, black_box(n)))
        });
    }
    g.finish();
}

criterion_group!(benches, sim);
criterion_main!(benches);
