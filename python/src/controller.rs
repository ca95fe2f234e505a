//! Controllers stepped one sample at a time: `Scenario.controller(name)` gives a `Controller`,
//! sac-sim's `DynController` of the scenario's arm with its state.

use numpy::{AllowTypeChange, PyArray1, PyArrayLike1, PyArrayLikeDyn, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sac_adapt::Fault;
use sac_sim::scenario::any::DynController;

use crate::convert::values_of;

/// A controller of a scenario with its state: `Scenario.controller(name)`.
#[pyclass(module = "sac")]
pub(crate) struct Controller {
    name: &'static str,
    inner: Box<dyn DynController>,
}

impl Controller {
    /// Controller `inner`, called `name`.
    pub(crate) fn new(name: &'static str, inner: Box<dyn DynController>) -> Self {
        Self { name, inner }
    }
}

#[pymethods]
impl Controller {
    /// "dsac", "dmsac" or "fuzzy".
    #[getter]
    fn name(&self) -> &'static str {
        self.name
    }

    /// N, the joints.
    #[getter]
    fn joints(&self) -> usize {
        self.inner.joints()
    }

    /// Restarts at rest at joint angles `q0` (N values): the reference model at rest at the
    /// end-effector's position, the adaptation at its start (docs/model.md §8.3).
    fn reset(&mut self, q0: PyArrayLike1<'_, f64, AllowTypeChange>) -> PyResult<()> {
        let q0 = values_of(&q0, self.inner.joints(), "q0")?;
        self.inner.reset(&q0);
        Ok(())
    }

    /// One control step (docs/model.md §8.2) on the measured joint positions `q` and velocities
    /// `q_dot` (N values each) and the command `u_m` (shape (2, P): positions, velocities; or
    /// the 2P values in that order, as `Scenario.desired` gives them). Returns the N joint
    /// torques to hold over the next sample. A NaN or infinite input is not an error: the step
    /// is ignored, the torque is zero and `last["fault"]` says why.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
        q_dot: PyArrayLike1<'py, f64, AllowTypeChange>,
        u_m: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (n, p) = (self.inner.joints(), self.inner.axes());
        let (qa, qda, ua) = (q.as_array(), q_dot.as_array(), u_m.as_array());
        if qa.len() != n || qda.len() != n {
            return Err(PyValueError::new_err(format!(
                "q and q_dot: expected {n} values each, got {} and {}",
                qa.len(),
                qda.len()
            )));
        }
        let shape_ok = ua.shape() == [2, p] || ua.shape() == [2 * p];
        if !shape_ok {
            return Err(PyValueError::new_err(format!(
                "u_m: expected shape (2, {p}) (positions, velocities) or ({}), got {:?}",
                2 * p,
                ua.shape()
            )));
        }
        let mut buf = [0.0_f64; 2 * 7 + 2 * 3];
        let (qs, rest) = buf.split_at_mut(n);
        let (qds, rest) = rest.split_at_mut(n);
        let (us, _) = rest.split_at_mut(2 * p);
        for (d, s) in qs.iter_mut().zip(qa.iter()) {
            *d = *s;
        }
        for (d, s) in qds.iter_mut().zip(qda.iter()) {
            *d = *s;
        }
        for (d, s) in us.iter_mut().zip(ua.iter()) {
            *d = *s;
        }
        let mut tau = [0.0_f64; 7];
        let tau = tau.get_mut(..n).unwrap_or(&mut []);
        self.inner.step(qs, qds, us, tau);
        Ok(PyArray1::from_slice(py, tau))
    }

    /// What the last step returned: a dict of `e_y` and `y_m` (shape (2, P): positions,
    /// velocities), `force` (P), `gains` (the gain elements, in the harness's order), `fault`
    /// (None, "non_finite_input" or "non_finite_result") and `saturated`; None before a step.
    #[getter]
    fn last<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(l) = self.inner.last() else {
            return Ok(None);
        };
        let p = self.inner.axes();
        let d = PyDict::new(py);
        // The channels are stored column-major (positions, then velocities): as (2, P) rows.
        d.set_item("e_y", PyArray1::from_slice(py, &l.e_y).reshape([2, p])?)?;
        d.set_item("y_m", PyArray1::from_slice(py, &l.y_m).reshape([2, p])?)?;
        d.set_item("force", PyArray1::from_slice(py, &l.force))?;
        d.set_item("gains", PyArray1::from_slice(py, &l.gains))?;
        d.set_item(
            "fault",
            l.fault.map(|f| match f {
                Fault::NonFiniteInput => "non_finite_input",
                Fault::NonFiniteResult => "non_finite_result",
                // `Fault` is non-exhaustive: a reason added later is still an ignored step.
                _ => "other",
            }),
        )?;
        d.set_item("saturated", l.saturated)?;
        Ok(Some(d))
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller({:?}, joints={})",
            self.name,
            self.inner.joints()
        )
    }
}
