//! Scenario loading: `sac.load_scenario(path)` and the `Scenario` it gives, whatever its arm
//! (the questions that do not depend on N or P are `DynPrepared`'s methods).

use std::path::Path;
use std::sync::Arc;

use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLikeDyn, PyArrayMethods};
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sac_sim::metrics::MetricsAccumulator;
use sac_sim::run::ControllerName;
use sac_sim::scenario::{AnyPrepared, LoadedScenario};

use crate::controller::Controller;
use crate::convert::{metrics_dict, row_of, run_error, scenario_error};

/// A loaded scenario and its validation.
pub(crate) struct Loaded {
    pub(crate) scenario: LoadedScenario,
    pub(crate) prepared: AnyPrepared,
    /// The configured controllers, in the order runs list them.
    pub(crate) names: Vec<ControllerName>,
}

impl Loaded {
    pub(crate) fn read(py: Python<'_>, path: &str) -> PyResult<Arc<Self>> {
        let (scenario, prepared) = py
            .detach(|| {
                let scenario = LoadedScenario::read(Path::new(path))?;
                let prepared = scenario.prepare_any()?;
                Ok((scenario, prepared))
            })
            .map_err(|e| scenario_error(py, &e))?;
        let names = prepared.configured(&ControllerName::ALL);
        Ok(Arc::new(Self {
            scenario,
            prepared,
            names,
        }))
    }

    pub(crate) fn name(&self, name: &str) -> PyResult<ControllerName> {
        let known = || {
            self.names
                .iter()
                .map(|n| n.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let c = ControllerName::parse(name).ok_or_else(|| {
            PyKeyError::new_err(format!(
                "{name}: unknown controller (known: dsac, dmsac, fuzzy)"
            ))
        })?;
        if !self.names.contains(&c) {
            return Err(PyKeyError::new_err(format!(
                "scenario {} has no [{name}] section (it has: {})",
                self.scenario.file(),
                known()
            )));
        }
        Ok(c)
    }
}

/// A scenario file, read and validated: `sac.load_scenario(path)`.
#[pyclass(frozen, module = "sac")]
pub(crate) struct Scenario {
    inner: Arc<Loaded>,
}

#[pymethods]
impl Scenario {
    /// The file's name as given.
    #[getter]
    fn file(&self) -> String {
        self.inner.scenario.file().to_string()
    }

    /// `[sim] dt`: the controller sample time [s] (the plant's step is dt / `plant_substeps`).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.prepared.dt()
    }

    /// `[sim] duration` [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.scenario.scenario.sim.duration
    }

    /// The steps of a run: round(duration / dt) + 1.
    #[getter]
    fn steps(&self) -> u32 {
        self.inner.prepared.steps()
    }

    /// The controller sections present in the file, in the order runs list them.
    #[getter]
    fn controllers(&self) -> Vec<&'static str> {
        self.inner.names.iter().map(|n| n.as_str()).collect()
    }

    /// N, the arm's joints.
    #[getter]
    fn joints(&self) -> usize {
        self.inner.prepared.joints()
    }

    /// The task axes by name (`["x", "y"]` for the paper's arm).
    #[getter]
    fn axes(&self) -> Vec<&'static str> {
        self.inner.prepared.layout().axes.clone()
    }

    /// The CSV log's columns, in order.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.inner
            .prepared
            .layout()
            .header()
            .split(',')
            .map(str::to_string)
            .collect()
    }

    /// `True` when the file has a `[faults]` section (which `simulate` applies and a
    /// step-by-step loop of one's own does not).
    #[getter]
    fn has_faults(&self) -> bool {
        self.inner.prepared.has_faults()
    }

    /// `True` when the file's board is not ideal: `[sensor]` (encoders, an estimated velocity,
    /// a delay, a bias), `[actuator]` (a drive's slew, resolution, bandwidth) or `[sim]
    /// jitter_s` (docs/sensors.md), which `simulate` applies and a loop of one's own does not.
    #[getter]
    fn has_board(&self) -> bool {
        !self.inner.prepared.board_is_ideal()
    }

    /// The paper's two-link arm as `[plant]` gives it: a dict of `mass`, `length`, `com` and
    /// `inertia` (about each link's centre of mass, the default m l² / 12 filled in), each a
    /// list of two floats; `None` for a URDF robot.
    #[getter]
    fn two_link<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let AnyPrepared::Paper(p) = &self.inner.prepared else {
            return Ok(None);
        };
        let params = p.arm.params();
        let d = PyDict::new(py);
        d.set_item("mass", params.mass.to_vec())?;
        d.set_item("length", params.length.to_vec())?;
        d.set_item("com", params.com.to_vec())?;
        d.set_item("inertia", params.inertia_or_rod().to_vec())?;
        Ok(Some(d))
    }

    /// A URDF robot as `[plant]` gives it: a dict of `file` (the URDF's path as resolved),
    /// `base_link` (None: the URDF's root), `tip_link`, `tip_offset` (3 floats, in the tip
    /// link's frame), `gravity` (3 floats, base frame) and `task_axes` (indices 0-2 of x, y, z);
    /// `None` for the paper's two-link arm.
    #[getter]
    fn urdf<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let s = &self.inner.scenario;
        let plant = &s.scenario.plant;
        if !plant.is_urdf() {
            return Ok(None);
        }
        let urdf = plant
            .validate_urdf(&s.source, &s.location())
            .map_err(|e| scenario_error(py, &e))?;
        let d = PyDict::new(py);
        d.set_item("file", urdf.file.display().to_string())?;
        d.set_item("base_link", plant.base_link.clone())?;
        d.set_item("tip_link", plant.tip_link.clone())?;
        let offset: [f64; 3] = plant.tip_offset.map_or([0.0; 3], Into::into);
        d.set_item("tip_offset", offset.to_vec())?;
        d.set_item("gravity", urdf.gravity.to_vec())?;
        let axes: Vec<usize> = urdf.axes.iter().map(|a| a.index()).collect();
        d.set_item("task_axes", axes)?;
        Ok(Some(d))
    }

    /// `[sim] plant_substeps`: the plant's RK4 steps per sample, each of dt / plant_substeps with
    /// the torque held (1 when not set).
    #[getter]
    fn plant_substeps(&self) -> u32 {
        self.inner.prepared.substeps()
    }

    /// The simulated plant's viscous damping b_i per joint [N·m·s/rad] (`[plant] damping`, a
    /// URDF robot's `<dynamics damping>` by default, else zeros).
    #[getter]
    fn damping(&self) -> Vec<f64> {
        self.inner.prepared.joint_terms().damping
    }

    /// The simulated plant's Coulomb friction f_i per joint [N·m], acting as f tanh(q̇ / v_s)
    /// (`[plant] friction`, a URDF robot's `<dynamics friction>` by default, else zeros).
    #[getter]
    fn friction(&self) -> Vec<f64> {
        self.inner.prepared.joint_terms().friction
    }

    /// The Coulomb term's smoothing speed v_s per joint [rad/s] (`[plant] friction_velocity`).
    #[getter]
    fn friction_velocity(&self) -> Vec<f64> {
        self.inner.prepared.joint_terms().friction_velocity
    }

    /// The simulated plant's armature J_i per joint [kg·m²], added to M(q)'s diagonal
    /// (`[plant] armature`, else zeros).
    #[getter]
    fn armature(&self) -> Vec<f64> {
        self.inner.prepared.joint_terms().armature
    }

    /// The simulated plant's stops: (lower, upper) per joint [rad] (±inf for a joint without),
    /// or None when no joint has one (the paper's arm; a URDF robot without position limits or
    /// with `joint_limits = "off"`).
    #[getter]
    fn stops(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let j = self.inner.prepared.joint_terms();
        j.has_stops().then_some((j.lower, j.upper))
    }

    /// The actuator's clamp per joint [N·m], |τ_i| ≤ limit_i, the controllers' torque limit too
    /// (a URDF robot's effort limits under `joint_limits = "urdf"`, `[faults] torque_limit`, the
    /// smaller of each); None when the torque is not clamped.
    #[getter]
    fn torque_limit(&self) -> Option<Vec<f64>> {
        self.inner.prepared.torque_limit()
    }

    /// Controller `name` ("dsac", "dmsac" or "fuzzy") built from the file's section, at rest at
    /// `start_joints()`. Raises KeyError for a controller the file does not configure.
    fn controller(&self, name: &str) -> PyResult<Controller> {
        let c = self.inner.name(name)?;
        let prepared = &self.inner.prepared;
        let q0 = prepared.start_joints().map_err(run_error)?;
        let inner = prepared
            .controller(c, &q0)
            .ok_or_else(|| PyKeyError::new_err(format!("no [{name}] section")))?;
        Ok(Controller::new(c.as_str(), inner))
    }

    /// The desired path at `t` [s]: a float64 array of shape (2, P), row 0 the positions and
    /// row 1 the velocities along the task axes — the `u_m` that `Controller.step` takes.
    fn desired<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (p, v) = self.inner.prepared.path().sample_axes(t);
        let values = [p.as_slice(), v.as_slice()].concat();
        PyArray1::from_vec(py, values).reshape([2, p.len()])
    }

    /// The start configuration the command line's runs use (the joint angles that put the tip
    /// on the path's start): a float64 array of N values.
    fn start_joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.inner.prepared.start_joints().map_err(run_error)?;
        Ok(PyArray1::from_vec(py, q))
    }

    /// The metrics (the dict of `metrics.json`, without `fault_steps` and the limit counts) of a
    /// log of one's own: a float64 array of shape (rows, columns) in the order of `columns`, or
    /// the structured array `Run.log` has. The figures are the harness's own definitions
    /// (docs/scenarios.md, `metrics.json`).
    fn metrics<'py>(
        &self,
        py: Python<'py>,
        log: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let layout = self.inner.prepared.layout();
        let cols = layout.header().split(',').count();
        let np = py.import("numpy")?;
        let plain = np.getattr("ascontiguousarray")?.call1((log,))?;
        let plain = if plain.getattr("dtype")?.getattr("names")?.is_none() {
            plain
        } else {
            py.import("numpy.lib.recfunctions")?
                .getattr("structured_to_unstructured")?
                .call1((plain,))?
        };
        let plain = np
            .getattr("asarray")?
            .call1((plain, "float64"))?
            .call_method1("reshape", ((-1_i64, cols),))?;
        let a: PyArrayLikeDyn<'py, f64, AllowTypeChange> = plain.extract()?;
        let view = a.as_array();
        let mut acc = MetricsAccumulator::new(self.inner.prepared.path());
        let values: Vec<f64> = view.iter().copied().collect();
        for chunk in values.chunks_exact(cols) {
            acc.push(&row_of(chunk, layout));
        }
        metrics_dict(py, &acc.finish(None), Vec::new())
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, dt={}, duration={}, controllers={:?})",
            self.file(),
            self.dt(),
            self.duration(),
            self.controllers()
        )
    }
}

/// Reads and validates a scenario file. Raises `sac.ScenarioError` with the command line's
/// message (file, line, key).
#[pyfunction]
pub(crate) fn load_scenario(py: Python<'_>, path: &str) -> PyResult<Scenario> {
    Ok(Scenario {
        inner: Loaded::read(py, path)?,
    })
}
