//! The closed-loop step allocates nothing: a counting global allocator (the `allocation-counter`
//! crate, which counts per thread, so other tests running in parallel do not interfere) sees
//! zero allocations over a whole paper run once the loop is set up, for each controller and both
//! precisions (the fuzzy controller in both evaluations). The first test shows the counter does see allocations in this binary.
#![allow(clippy::unwrap_used)] // test helpers unwrap known-good fixtures

use allocation_counter::measure;
use sac_adapt::{Controller, DmsacParams, DsacParams, Evaluation, FuzzyParams, Real};
use sac_closed_loop::{ClosedLoop, SquarePath};
use sac_plant::{ArmParams, Elbow, TwoLinkArm};
use std::hint::black_box;

const PAPER_STEPS: u32 = 60_001;

#[test]
fn the_counter_sees_an_allocation() {
    let info = measure(|| {
        let v: Vec<f64> = black_box(vec![1.0; 16]);
        black_box(&v);
    });
    assert_eq!(info.count_total, 1);
    assert_eq!(info.bytes_total, 16 * 8);
}

/// Sets up the paper's loop for `ctrl` (outside the measurement), then counts the allocations
/// of all 60,001 steps. Returns the count and the number of steps run.
fn allocations_of_a_run<T: Real, C: Controller<T>>(ctrl: &C) -> (u64, u32) {
    let arm = TwoLinkArm::new(ArmParams::<T>::paper()).unwrap();
    let path = SquarePath::<T>::paper();
    let mut sim = ClosedLoop::start(ctrl, &arm, &path, T::of(1e-3), Elbow::Positive).unwrap();
    let info = measure(|| {
        for _ in 0..PAPER_STEPS {
            black_box(sim.step());
        }
    });
    (info.count_total, sim.n())
}

#[test]
fn a_whole_dsac_run_allocates_nothing() {
    let a64 = TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap();
    let a32 = TwoLinkArm::new(ArmParams::<f32>::paper()).unwrap();
    let (count, n) = allocations_of_a_run(&DsacParams::<f64>::paper().build(a64).unwrap());
    assert_eq!(
        (count, n),
        (0, PAPER_STEPS),
        "DSAC f64 allocated {count} times"
    );
    let (count, n) = allocations_of_a_run(&DsacParams::<f32>::paper().build(a32).unwrap());
    assert_eq!(
        (count, n),
        (0, PAPER_STEPS),
        "DSAC f32 allocated {count} times"
    );
}

#[test]
fn a_whole_dmsac_run_allocates_nothing() {
    let a64 = TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap();
    let a32 = TwoLinkArm::new(ArmParams::<f32>::paper()).unwrap();
    let (count, n) = allocations_of_a_run(&DmsacParams::<f64>::paper().build(a64).unwrap());
    assert_eq!(
        (count, n),
        (0, PAPER_STEPS),
        "DMSAC f64 allocated {count} times"
    );
    let (count, n) = allocations_of_a_run(&DmsacParams::<f32>::paper().build(a32).unwrap());
    assert_eq!(
        (count, n),
        (0, PAPER_STEPS),
        "DMSAC f32 allocated {count} times"
    );
}

#[test]
fn a_whole_fuzzy_run_allocates_nothing() {
    let a64 = TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap();
    let a32 = TwoLinkArm::new(ArmParams::<f32>::paper()).unwrap();
    let (count, n) = allocations_of_a_run(&FuzzyParams::<f64>::paper().build(a64).unwrap());
    assert_eq!(
        (count, n),
        (0, PAPER_STEPS),
        "fuzzy table f64 allocated {count} times"
    );
    let (count, n) = allocations_of_a_run(&FuzzyParams::<f32>::paper().build(a32).unwrap());
    assert_eq!(
        (count, n),
        (0, PAPER_STEPS),
        "fuzzy table f32 allocated {count} times"
    );
    let exact = FuzzyParams::<f64> {
        evaluation: Evaluation::Exact,
        ..FuzzyParams::paper()
    };
    let (count, n) = allocations_of_a_run(&exact.build(a64).unwrap());
    assert_eq!(
        (count, n),
        (0, PAPER_STEPS),
        "fuzzy exact f64 allocated {count} times"
    );
}
