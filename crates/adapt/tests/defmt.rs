//! The `defmt` feature: what a firmware logs implements `defmt::Format`, for the concrete types
//! a firmware steps (a compile-time check: the host has no defmt logger, so nothing is logged).
#![cfg(feature = "defmt")]

use sac_adapt::{DsacGains, Fault, FuzzyGains, GainElements, ParamError, StepOutput};

fn is_format<T: defmt::Format>() {}

#[test]
fn step_records_faults_and_errors_are_format() {
    is_format::<StepOutput<f32, DsacGains<f32>>>();
    is_format::<StepOutput<f32, GainElements<f32>>>();
    is_format::<StepOutput<f32, FuzzyGains<f32>, 3, 2>>();
    is_format::<Fault>();
    is_format::<ParamError>();
}
