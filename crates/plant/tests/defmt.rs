//! The `defmt` feature: the errors and the joint state implement `defmt::Format` (a compile-time
//! check: the host has no defmt logger, so nothing is logged).
#![cfg(feature = "defmt")]

use sac_plant::{ArmState, ChainError, ChainErrorKind, IkError, ParamError, Unreachable};

fn is_format<T: defmt::Format>() {}

#[test]
fn errors_and_the_joint_state_are_format() {
    is_format::<ChainError>();
    is_format::<ChainErrorKind>();
    is_format::<IkError>();
    is_format::<Unreachable>();
    is_format::<ParamError>();
    is_format::<ArmState<f32>>();
    is_format::<ArmState<f32, 6>>();
}
