//! Closed-loop runs: `sac._sac._simulate`, the command line's runs of a scenario without its
//! files.

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use sac_sim::log::{Row, RowSink};
use sac_sim::run::{ControllerName, Run};
use sac_sim::scenario::{DynPrepared, LoadedScenario};

use crate::convert::{ScenarioError, metrics_dict, row_values, run_error};
use crate::scenario::Loaded;

/// Every row of a run, as the CSV log keeps them.
struct Rows(Vec<Row>);

impl RowSink for Rows {
    fn push(&mut self, row: &Row) -> Result<(), sac_sim::Error> {
        self.0.push(*row);
        Ok(())
    }
}

/// The keys `metrics.json` adds to a run's metrics: `fault_steps` when the scenario injects
/// faults, `limit_steps` and `velocity_limit_steps` (per joint) when the robot has such limits.
fn run_extra(run: &Run, faulted: bool) -> Vec<(&'static str, serde_json::Value)> {
    let mut extra = Vec::new();
    if faulted {
        extra.push(("fault_steps", run.fault_steps.into()));
    }
    if let Some(steps) = &run.limit_steps {
        extra.push(("limit_steps", steps.clone().into()));
    }
    if let Some(steps) = &run.velocity_limit_steps {
        extra.push(("velocity_limit_steps", steps.clone().into()));
    }
    extra
}

/// One run for Python: the controller's name, its metrics dict, its log.
type NamedRun<'py> = (String, Bound<'py, PyAny>, Bound<'py, PyArray2<f64>>);

/// Runs the scenario's controllers (all configured ones, or the names given) as
/// `sac-sim --scenario PATH` does, `[faults]` included, without writing files. Returns a list
/// of (name, metrics dict, log array of shape (rows, columns), columns). The GIL is released
/// while the runs compute.
#[pyfunction]
#[pyo3(signature = (path, controllers=None))]
pub(crate) fn _simulate<'py>(
    py: Python<'py>,
    path: &str,
    controllers: Option<Vec<String>>,
) -> PyResult<Vec<NamedRun<'py>>> {
    let loaded = Loaded::read(py, path)?;
    let names = match controllers {
        None => loaded.names.clone(),
        Some(list) => {
            let mut names = Vec::new();
            for n in &list {
                let c = loaded.name(n)?;
                if !names.contains(&c) {
                    names.push(c);
                }
            }
            names
        }
    };
    if names.is_empty() {
        return Err(ScenarioError::new_err(format!(
            "scenario {} has no controller section ([dsac], [dmsac] or [fuzzy])",
            loaded.scenario.file()
        )));
    }
    let prepared = &loaded.prepared;
    let faulted = prepared.has_faults();
    let cols = prepared.layout().header().split(',').count();
    let runs = py
        .detach(|| {
            let runs = simulate(prepared.erased(), &loaded.scenario, &names)?;
            Ok::<_, sac_sim::Error>(
                runs.into_iter()
                    .map(|(run, rows)| {
                        let mut values = Vec::with_capacity(rows.len() * cols);
                        for r in &rows {
                            row_values(r, &mut values);
                        }
                        (run, rows.len(), values)
                    })
                    .collect::<Vec<_>>(),
            )
        })
        .map_err(run_error)?;
    runs.into_iter()
        .map(|(run, n, values)| {
            let metrics = metrics_dict(py, &run.metrics, run_extra(&run, faulted))?;
            let log = PyArray1::from_vec(py, values).reshape([n, cols])?;
            Ok((run.controller.as_str().to_string(), metrics, log))
        })
        .collect()
}

/// The runs of the command line's `sac-sim --scenario FILE` of controllers `names`, with the rows
/// its CSV logs hold.
fn simulate(
    p: &dyn DynPrepared,
    scenario: &LoadedScenario,
    names: &[ControllerName],
) -> Result<Vec<(Run, Vec<Row>)>, sac_sim::Error> {
    p.check_output_size(scenario, names.len())?;
    names
        .iter()
        .map(|&name| {
            let mut rows = Rows(Vec::with_capacity(p.logged_rows() as usize));
            let run = p.run(name, 0, Some(&mut rows)).ok_or_else(|| {
                sac_sim::Error::Usage(format!(
                    "scenario {} has no [{name}] section",
                    scenario.file()
                ))
            })??;
            Ok((run, rows.0))
        })
        .collect()
}
