#![doc = include_str!("../README.md")]
#![no_std]
#![deny(missing_docs)]

mod dmsac;
mod dsac;
mod fuzzy;
mod gain;
pub mod guard;
mod tracking;
mod tustin;

pub use dmsac::{Dmsac, DmsacParams, DmsacState};
pub use dsac::{Dsac, DsacGains, DsacParams, DsacState};
pub use fuzzy::{
    Evaluation, Fuzzy, FuzzyGains, FuzzyParams, FuzzyState, FuzzyTable, MamdaniFls, PaperFls,
    TABLE_INTERVALS,
};
pub use gain::{AdaptiveGain, GainElements};
pub use guard::{Fault, Limits};
pub use sac_plant::Kinematics;
pub use sac_scalar::{ParamError, Real};
pub use tracking::{Controller, StepOutput};
pub use tustin::{Tustin, TustinState};
