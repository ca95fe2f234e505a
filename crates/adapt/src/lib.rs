#![doc = include_str!("../README.md")]
//!
//! ## Features
//!
//! * `serde`: `Serialize` and `Deserialize` on the configuration a user writes in a file —
//!   [`DsacParams`], [`DmsacParams`], [`FuzzyParams`] (rates, σ-modification leakages, fuzzy
//!   scalings), [`Evaluation`] (`"exact"` / `"table"`), [`TrackingParams`] and [`Limits`] (torque
//!   and gain limits; `+∞`, "no limit", needs a format with infinities: JSON writes `null`) —,
//!   on a step's record [`StepOutput`] with [`Fault`] (`"non-finite-input"`, …),
//!   [`GainElements`], [`DsacGains`], [`FuzzyGains`], and on what a controller's state can be
//!   saved and restored from: [`State`], [`DsacAdaptation`], [`DmsacAdaptation`],
//!   [`TustinState`]. Not on the built controllers ([`Tracker`], the laws, [`FuzzyTable`]):
//!   rebuild one from its parameters, which validates them. It turns on nalgebra's
//!   `serde-serialize-no-std` and the `serde` features of `sac-scalar`, `sac-kinematics` and
//!   `sac-refmodel`.
//! * `defmt`: `defmt::Format` on what a firmware logs — [`StepOutput`], [`Fault`],
//!   [`GainElements`], [`DsacGains`], [`FuzzyGains`] — with nalgebra's `defmt` and the `defmt`
//!   features of `sac-scalar` ([`ParamError`]), `sac-kinematics` and `sac-refmodel`
//!   (docs/firmware.md has an example).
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
