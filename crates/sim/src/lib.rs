//! The desktop harness of the sac controllers.
//!
//! Its modules import downwards only:
//!
//! * [`limits`], [`source`], [`error`] — every bound the harness enforces; scenario text, its
//!   errors and their lines; the crate's [`Error`];
//! * [`log`] — the rows of a run (N joints, P task axes) and their CSV header;
//! * [`conditions`], [`inject`] — the conditions of a run (injected faults, the board, campaign
//!   draws) and their sensor and actuator;
//! * [`path`], [`arm`], [`robot`] — the desired path in its plane; the arms the harness simulates
//!   (the paper's two-link arm, URDF chains); URDF files and the robots we ship;
//! * [`scenario`] — the file schema, each section validated beside its type, into
//!   [`scenario::Prepared`] (any arm: [`scenario::AnyPrepared`]);
//! * [`metrics`] — a run's figures of merit;
//! * [`run`] — closed-loop runs, streamed;
//! * [`campaign`] — Monte Carlo campaigns, their shards and summaries;
//! * [`tune`] — gain tuning: a particle swarm over a controller's keys;
//! * [`plot`], [`report`], [`output`] — figures, the report, files and safe output directories;
//! * [`cli`] — the command line.
//!
//! The feature `host` (on by default) is the desktop around the core: [`campaign`], [`tune`],
//! [`report`], [`output`], [`cli`], the PNG/SVG files of [`plot`] and the `sac-sim` binary.
//! Without it the crate builds for `wasm32-unknown-unknown`: the browser playground
//! (crates/web) runs scenarios, metrics, CSV rows and the figures on canvases with the same code.
//!
//! ```
//! use sac_sim::run::{ControllerName, run_all};
//! use sac_sim::scenario::LoadedScenario;
//!
//! let prepared = LoadedScenario::paper().prepare().unwrap();
//! let runs = run_all(&prepared, &[ControllerName::Dsac]).unwrap();
//! assert_eq!(runs[0].metrics.steps, 60_001);
//! assert_eq!(runs[0].metrics.diverged_at_s, None);
//! assert!(runs[0].metrics.rms_error_m < 0.05);
//! ```
#![deny(missing_docs)]

pub mod arm;
#[cfg(feature = "host")]
pub mod campaign;
#[cfg(feature = "host")]
pub mod cli;
pub mod conditions;
pub mod error;
pub mod inject;
pub mod limits;
pub mod log;
pub mod metrics;
#[cfg(feature = "host")]
pub mod output;
pub mod path;
pub mod plot;
#[cfg(feature = "host")]
pub mod report;
pub mod robot;
pub mod run;
pub mod scenario;
pub mod source;
#[cfg(feature = "host")]
pub mod tune;

pub use error::{Error, Result};
