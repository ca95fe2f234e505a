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

pub use dmsac::{Dmsac, DmsacAdaptation, DmsacLaw, DmsacParams, DmsacState};
pub use dsac::{Dsac, DsacAdaptation, DsacGains, DsacLaw, DsacParams, DsacState};
pub use fuzzy::{
    Evaluation, Fuzzy, FuzzyGains, FuzzyLaw, FuzzyParams, FuzzyState, FuzzyTable, MamdaniFls,
    PaperFls, TABLE_INTERVALS,
};
pub use gain::GainElements;
pub use guard::{Fault, Limits};
pub use sac_kinematics::{Channels, Kinematics, channels};
pub use sac_scalar::{ParamError, Real};
pub use tracking::{Controller, Law, State, StepOutput, Tracker, TrackingParams};
pub use tustin::{Tustin, TustinState};
