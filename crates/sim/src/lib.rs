//! The desktop harness of the sac controllers: scenario files ([`scenario`]), closed-loop runs
//! ([`run`]), figures of merit ([`metrics`]), CSV / JSON outputs written atomically ([`output`]),
//! figures ([`plot`]), the report ([`report`]), fault injection ([`faults`]), Monte Carlo
//! campaigns ([`campaign`]) and the command line ([`cli`]).
//!
//! ```
//! use sac_sim::run::{ControllerName, run_all};
//! use sac_sim::scenario::LoadedScenario;
//!
//! let prepared = LoadedScenario::paper().prepare().unwrap();
//! let runs = run_all(&prepared, &[ControllerName::Dsac]);
//! assert_eq!(runs[0].rows.len(), 60_001);
//! assert!(runs[0].metrics.rms_error_m < 0.05);
//! ```
#![deny(missing_docs)]

pub mod campaign;
pub mod cli;
pub mod faults;
pub mod metrics;
pub mod output;
pub mod plot;
pub mod report;
pub mod run;
pub mod scenario;
