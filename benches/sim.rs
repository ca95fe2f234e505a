//! Group `sim`: the whole paper scenario, 60 s at 1 ms = 60,001 closed-loop steps (controller,
//! square path and RK4 plant), no output; `sim/paper_dsac_c` is the same loop in plain C.
//! `sim/simulate_paper_dsac` is the paper scenario's DSAC run by the harness
//! (`sac_sim::run::simulate`) as the tuner and the campaigns run it on every evaluation: the
//! metrics, the gains' peaks and the divergence check over the same 60,001 steps, no rows kept and
//! no file written; its time over `sim/paper_dsac`'s is the harness's cost per step.
//! Group `scaling`: the DSAC loop over 1,000 to 60,001 steps, to show the cost per step does not
//! grow with the length of the run (the cost is linear in the number of steps).
//! Group `tune`: the tuner's evaluations per second on 1 and 2 threads — one evaluation is one
//! 60 s closed loop of the paper scenario's DSAC without file output, at a candidate's gains;
//! a batch of 8 candidates per iteration, as one generation of the swarm.
//! Group `playground`: what the browser playground does on a slider move, natively — the paper
//! scenario's text edited, parsed, validated and run, keeping the figures' rows: `paper_run`
//! moves ω_n (the three controllers run), `dsac_gain_move` a DSAC gain (DSAC runs, the other two
//! keep their runs). The page times the same call in WebAssembly.
#![allow(clippy::expect_used, clippy::indexing_slicing)] // benchmark set-up on known-good fixtures

#[allow(dead_code)] // the ring recorder is for the step benches
mod common;

use common::{DT, PAPER_STEPS, arm_f64};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use sac_adapt::{Controller, DmsacParams, DsacParams, FuzzyParams};
use sac_c_baseline::CClosedLoop;
use sac_closed_loop::{ClosedLoop, SquarePath};
use sac_plant::{Elbow, TwoLinkArm};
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
    // The paper scenario as the tuner runs it: prepared once, run with metrics and no files.
    let scenario = sac_sim::scenario::LoadedScenario::paper();
    let prepared = scenario.prepare().expect("the paper scenario is valid");
    let paper_dsac = prepared.dsac.as_ref().expect("the paper has [dsac]");
    let options = sac_sim::run::RunOptions {
        faults: prepared.faults.as_ref(),
        figure_rows: 0,
    };
    g.bench_function("simulate_paper_dsac", |b| {
        b.iter(|| {
            let run = sac_sim::run::simulate(
                black_box(paper_dsac),
                &prepared,
                sac_sim::run::ControllerName::Dsac,
                options,
                Some(&mut sac_sim::output::interrupt::Watch),
            )
            .expect("the paper's DSAC runs");
            assert_eq!(run.metrics.steps, PAPER_STEPS as usize);
            run.metrics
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

fn tune(c: &mut Criterion) {
    use criterion::Throughput;
    use sac_sim::run::ControllerName;
    use sac_sim::scenario::LoadedScenario;
    use sac_sim::tune::{Tuning, thread_pool};

    let scenario = LoadedScenario::paper();
    let prepared = scenario.prepare().expect("the paper scenario is valid");
    let section = scenario.section("dsac").expect("the paper has [dsac]");
    let spec = sac_sim::scenario::tune::TuneSection::default()
        .validate(&scenario.source, &section, true, false, None)
        .expect("the default [tune] is valid");
    let tuning = Tuning::new(&scenario, &prepared, ControllerName::Dsac, spec, vec![None])
        .expect("the paper's DSAC tunes");
    // Eight candidates within a factor of 2 of the paper's gains (all stable).
    let points: Vec<Vec<f64>> = (0..8)
        .map(|i| {
            (0..12)
                .map(|d| 0.3 * (((i * 7 + d * 3) % 5) as f64 / 4.0 - 0.5))
                .collect()
        })
        .collect();
    let bar = indicatif::ProgressBar::hidden();
    let mut g = c.benchmark_group("tune");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(10))
        .throughput(Throughput::Elements(points.len() as u64));
    for jobs in [1usize, 2] {
        let pool = thread_pool(jobs).expect("threads start");
        g.bench_with_input(
            BenchmarkId::new("paper_dsac_evaluations", jobs),
            &jobs,
            |b, _| b.iter(|| tuning.evaluate(black_box(&points), &pool, &bar)),
        );
    }
    g.finish();
}

fn playground(c: &mut Criterion) {
    use sac_web::playground::{Playground, SCENARIOS, Settings};

    let (_, text) = SCENARIOS[0];
    let mut p = Playground::load("paper.toml", text).expect("the paper scenario loads");
    // Each iteration moves one slider between two positions, so that every iteration runs: ω_n
    // (all three controllers run), or DSAC's Γ_Pe (DSAC runs, the other two keep their runs).
    let moves = |id: &str| -> [Settings; 2] {
        [1.25, 0.8].map(|f| Settings {
            factors: [(id.to_string(), f)].into_iter().collect(),
            faults: Default::default(),
        })
    };
    let mut g = c.benchmark_group("playground");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    for (name, id) in [
        ("paper_run", "reference_model.omega_n"),
        ("dsac_gain_move", "dsac.gamma_pe"),
    ] {
        let settings = moves(id);
        let mut k = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                k += 1;
                p.run(black_box(&settings[k % 2]))
                    .map(|r| r.runs.len() - r.reused.len())
                    .expect("the edited scenario runs")
            })
        });
    }
    g.finish();
}

criterion_group!(benches, sim, tune, playground);
criterion_main!(benches);
