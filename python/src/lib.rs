//! The Python extension module `sac._sac`: scenario files, the controllers of their sections
//! stepped one sample at a time, and the harness's closed-loop runs, with numpy arrays in and
//! out. The package `sac` (python/sac/) re-exports it and shapes the logs into structured
//! arrays; python/sac/_sac.pyi holds the signatures and docs/python.md the usage.
//!
//! Nothing here panics across the boundary: every bad input (a scenario error, a wrong array
//! length, an unknown controller) is a Python exception.
//!
//! By job: [`scenario`] loads a file into a `Scenario`, [`controller`] steps one of its
//! controllers, [`simulate`] runs them as the command line does, and [`convert`] turns the
//! harness's values into Python's. Whatever the arm, each asks sac-sim's `DynPrepared`.

mod controller;
mod convert;
mod scenario;
mod simulate;

use pyo3::prelude::*;

/// The Rust half of the Python package `sac`.
#[pymodule]
fn _sac(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<convert::ScenarioError>())?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<controller::Controller>()?;
    m.add_function(wrap_pyfunction!(scenario::load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::_simulate, m)?)?;
    Ok(())
}
