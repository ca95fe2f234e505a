//! Conversions between the harness's values and Python's: the exception of a scenario error,
//! JSON as Python objects, log rows as float64 arrays and back.

use numpy::{AllowTypeChange, PyArrayLike1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use sac_sim::log::{Layout, Row};

pyo3::create_exception!(
    _sac,
    ScenarioError,
    pyo3::exceptions::PyException,
    "A scenario that cannot be read, parsed or validated; the message is the command line's: \
     `scenario FILE, line N: [section] key: what is wrong`. Attributes: `file`, `line` (None when \
     unknown), `key` (the dotted key, `section.key`, or None), `message`."
);

/// The Python exception of a scenario error, with its parts as attributes.
pub(crate) fn scenario_error(py: Python<'_>, e: &sac_sim::scenario::ScenarioError) -> PyErr {
    let err = ScenarioError::new_err(e.to_string());
    let value = err.value(py);
    // Setting attributes on a fresh exception instance does not fail; if it did, the message
    // alone still says everything.
    let _ = value.setattr("file", e.file.clone());
    let _ = value.setattr("line", e.line);
    let _ = value.setattr("key", e.key.clone());
    let _ = value.setattr("message", e.message.clone());
    err
}

/// The `RuntimeError` of a run that could not start or go on (a start out of reach, an output
/// too large for a run of the file): the command line's message of the harness's error.
pub(crate) fn run_error(e: sac_sim::Error) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// A JSON value as the Python object `json.loads` would give.
pub(crate) fn json_to_py<'py>(
    py: Python<'py>,
    v: &serde_json::Value,
) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
            (Some(u), _, _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, None, Some(f)) => f.into_pyobject(py)?.into_any(),
            (None, None, None) => py.None().into_bound(py),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// The metrics as `metrics.json` holds them, with a run's `extra` keys (`fault_steps`,
/// `limit_steps`, `velocity_limit_steps`) added.
pub(crate) fn metrics_dict<'py>(
    py: Python<'py>,
    metrics: &sac_sim::metrics::Metrics,
    extra: Vec<(&str, serde_json::Value)>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut v = serde_json::to_value(metrics).map_err(|e| PyValueError::new_err(e.to_string()))?;
    if let Some(o) = v.as_object_mut() {
        for (key, value) in extra {
            o.insert(key.into(), value);
        }
    }
    json_to_py(py, &v)
}

/// The values of a row in the CSV's column order.
pub(crate) fn row_values(r: &Row, out: &mut Vec<f64>) {
    out.push(r.t);
    for v in [&r.q, &r.q_dot] {
        out.extend_from_slice(v.as_slice());
    }
    for v in [&r.p, &r.p_dot, &r.pm, &r.pm_dot, &r.pd, &r.pd_dot] {
        out.extend_from_slice(v.as_slice());
    }
    out.extend_from_slice(r.tau.as_slice());
    out.extend_from_slice(r.tau_applied.as_slice());
}

/// The row of `values` (the CSV's column order) for `layout`.
pub(crate) fn row_of(values: &[f64], layout: &Layout) -> Row {
    let (n, p) = (layout.joints, layout.axes.len());
    let mut at = 0;
    let mut take = |len: usize| {
        let s = values.get(at..at + len).unwrap_or(&[]);
        at += len;
        s
    };
    let t = take(1).first().copied().unwrap_or(f64::NAN);
    let (q, q_dot) = (take(n), take(n));
    let (x, x_dot, xm, xm_dot, xd, xd_dot) = (take(p), take(p), take(p), take(p), take(p), take(p));
    Row {
        t,
        q: sac_sim::log::Joints::from_slice(q),
        q_dot: sac_sim::log::Joints::from_slice(q_dot),
        p: sac_sim::log::Axes::from_slice(x),
        p_dot: sac_sim::log::Axes::from_slice(x_dot),
        pm: sac_sim::log::Axes::from_slice(xm),
        pm_dot: sac_sim::log::Axes::from_slice(xm_dot),
        pd: sac_sim::log::Axes::from_slice(xd),
        pd_dot: sac_sim::log::Axes::from_slice(xd_dot),
        tau: sac_sim::log::Joints::from_slice(take(n)),
        tau_applied: sac_sim::log::Joints::from_slice(if layout.applied { take(n) } else { &[] }),
    }
}

/// The values of a 1-D array-like of exactly `len` float64 values (`what` names it in errors).
pub(crate) fn values_of(
    a: &PyArrayLike1<'_, f64, AllowTypeChange>,
    len: usize,
    what: &str,
) -> PyResult<Vec<f64>> {
    let view = a.as_array();
    if view.len() != len {
        return Err(PyValueError::new_err(format!(
            "{what}: expected {len} values, got {}",
            view.len()
        )));
    }
    Ok(view.iter().copied().collect())
}
