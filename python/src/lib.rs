//! The Python extension module `sac._sac`: scenario files, the controllers of their sections
//! stepped one sample at a time, and the harness's closed-loop runs, with numpy arrays in and
//! out. The package `sac` (python/sac/) re-exports it and shapes the logs into structured
//! arrays; python/sac/_sac.pyi holds the signatures and the README's Python section the usage.
//!
//! Nothing here panics across the boundary: every bad input (a scenario error, a wrong array
//! length, an unknown controller) is a Python exception.

use std::path::Path;
use std::sync::Arc;

use nalgebra::SVector;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLikeDyn, PyArrayMethods};
use pyo3::exceptions::{PyKeyError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use sac_adapt::{Channels, DsacGains, Fault, FuzzyGains, GainElements};
use sac_sim::arm::SimArm;
use sac_sim::log::{Layout, Row};
use sac_sim::metrics::MetricsAccumulator;
use sac_sim::path::TaskPath;
use sac_sim::run::{ControllerName, RowSink, Run, RunOptions, configured, simulate_named};
use sac_sim::scenario::{AnyPrepared, LoadedScenario, Prepared, Visit};

pyo3::create_exception!(
    _sac,
    ScenarioError,
    pyo3::exceptions::PyException,
    "A scenario that cannot be read, parsed or validated; the message is the command line's: \
     `scenario FILE, line N: [section] key: what is wrong`. Attributes: `file`, `line` (None when \
     unknown), `message`."
);

/// The Python exception of a scenario error, with its parts as attributes.
fn scenario_error(py: Python<'_>, e: &sac_sim::scenario::ScenarioError) -> PyErr {
    let err = ScenarioError::new_err(e.to_string());
    let value = err.value(py);
    // Setting attributes on a fresh exception instance does not fail; if it did, the message
    // alone still says everything.
    let _ = value.setattr("file", e.file.clone());
    let _ = value.setattr("line", e.line);
    let _ = value.setattr("message", e.message.clone());
    err
}

/// A Python exception with the message of a `ScenarioError` that has no file behind it (a run's
/// own error message, such as a start out of reach).
fn run_error(message: String) -> PyErr {
    PyRuntimeError::new_err(message)
}

// ---------------------------------------------------------------------------------------------
// Controllers behind one object-safe interface: the arm's N and P become slice lengths.

/// What one step returned, kept for `Controller.last`.
#[derive(Clone, Debug, Default)]
struct Last {
    e_y: Vec<f64>,
    y_m: Vec<f64>,
    force: Vec<f64>,
    gains: Vec<f64>,
    fault: Option<&'static str>,
    saturated: bool,
}

/// A controller of any arm with its state: what `sac.Controller` wraps.
trait DynController: Send + Sync {
    /// N.
    fn joints(&self) -> usize;
    /// P.
    fn axes(&self) -> usize;
    /// The state at rest at `q` (N values).
    fn reset(&mut self, q: &[f64]);
    /// One step; `u_m` holds the P positions then the P velocities; τ into `tau` (N values).
    fn step(&mut self, q: &[f64], q_dot: &[f64], u_m: &[f64], tau: &mut [f64]);
    /// The last step's outputs.
    fn last(&self) -> Option<&Last>;
}

/// The gains a controller reports, as one flat list of signed values in the order of the
/// harness's `GainSize` (P part then I part of each gain; DSAC: K_e, K_x, K_u).
trait FlatGains {
    fn flatten(&self, out: &mut Vec<f64>);
}

impl<const P: usize> FlatGains for GainElements<f64, P> {
    fn flatten(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self.p.as_slice());
        out.extend_from_slice(self.i.as_slice());
    }
}

impl<const P: usize> FlatGains for DsacGains<f64, P> {
    fn flatten(&self, out: &mut Vec<f64>) {
        self.e.flatten(out);
        self.x.flatten(out);
        self.u.flatten(out);
    }
}

impl<const P: usize> FlatGains for FuzzyGains<f64, P> {
    fn flatten(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(self.gain.as_slice());
    }
}

/// A controller of N joints and P task axes with its state.
struct Stateful<C: sac_adapt::Controller<f64, N, P>, const N: usize, const P: usize> {
    controller: C,
    state: C::State,
    last: Option<Last>,
}

impl<C, const N: usize, const P: usize> DynController for Stateful<C, N, P>
where
    C: sac_adapt::Controller<f64, N, P> + Send + Sync,
    C::State: Send + Sync,
    C::Gains: FlatGains,
{
    fn joints(&self) -> usize {
        N
    }

    fn axes(&self) -> usize {
        P
    }

    fn reset(&mut self, q: &[f64]) {
        let q = SVector::<f64, N>::from_fn(|i, _| q.get(i).copied().unwrap_or(f64::NAN));
        self.state = self.controller.initial_state(&q);
        self.last = None;
    }

    fn step(&mut self, q: &[f64], q_dot: &[f64], u_m: &[f64], tau: &mut [f64]) {
        let at = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(f64::NAN);
        let q = SVector::<f64, N>::from_fn(|i, _| at(q, i));
        let q_dot = SVector::<f64, N>::from_fn(|i, _| at(q_dot, i));
        // Channels are P × 2, column 0 the positions and column 1 the velocities.
        let u_m = Channels::<f64, P>::from_fn(|i, j| at(u_m, j * P + i));
        let out = self.controller.step(&mut self.state, &q, &q_dot, &u_m);
        for (d, s) in tau.iter_mut().zip(out.tau.iter()) {
            *d = *s;
        }
        let mut gains = Vec::new();
        out.gains.flatten(&mut gains);
        self.last = Some(Last {
            e_y: out.e_y.as_slice().to_vec(),
            y_m: out.y_m.as_slice().to_vec(),
            force: out.force.as_slice().to_vec(),
            gains,
            fault: out.fault.map(|f| match f {
                Fault::NonFiniteInput => "non_finite_input",
                Fault::NonFiniteResult => "non_finite_result",
            }),
            saturated: out.saturated,
        });
    }

    fn last(&self) -> Option<&Last> {
        self.last.as_ref()
    }
}

/// A boxed controller of `c` at rest at `q0`.
fn bound<C, const N: usize, const P: usize>(c: &C, q0: &SVector<f64, N>) -> Box<dyn DynController>
where
    C: sac_adapt::Controller<f64, N, P> + Clone + Send + Sync + 'static,
    C::State: Send + Sync,
    C::Gains: FlatGains,
{
    Box::new(Stateful {
        controller: c.clone(),
        state: c.initial_state(q0),
        last: None,
    })
}

// ---------------------------------------------------------------------------------------------
// Visits of the prepared scenario.

/// The start configuration the command line's runs use.
struct StartJoints;

impl Visit for StartJoints {
    type Output = Result<Vec<f64>, String>;
    fn visit<A: SimArm<N, P>, const N: usize, const P: usize>(
        self,
        p: &Prepared<A, N, P>,
    ) -> Self::Output {
        let plant = p.faults.as_ref().map_or(&p.arm, |f| f.plant_at(0.0));
        plant
            .start(&p.path.start_point::<P>(), &p.start)
            .map(|q| q.as_slice().to_vec())
    }
}

/// The simulated plant's joint side, per joint: what a plant of one's own needs to be ours.
#[derive(Clone, Debug, Default)]
struct JointSide {
    damping: Vec<f64>,
    friction: Vec<f64>,
    friction_velocity: Vec<f64>,
    armature: Vec<f64>,
    /// The stops' lower and upper positions, when any joint has one (±∞ for the others).
    stops: Option<(Vec<f64>, Vec<f64>)>,
    /// The actuator's clamp per joint, when there is one.
    torque_limit: Option<Vec<f64>>,
    substeps: u32,
    /// Whether the board (`[sensor]`, `[actuator]`, `[sim] jitter_s`) is other than ideal.
    board: bool,
}

impl Visit for JointSide {
    type Output = Self;
    fn visit<A: SimArm<N, P>, const N: usize, const P: usize>(
        self,
        p: &Prepared<A, N, P>,
    ) -> Self::Output {
        let j = &p.joints;
        let stops = j.lower.iter().chain(&j.upper).any(|l| l.is_finite());
        Self {
            damping: j.damping.to_vec(),
            friction: j.friction.to_vec(),
            friction_velocity: j.friction_velocity.to_vec(),
            armature: j.armature.to_vec(),
            stops: stops.then(|| (j.lower.to_vec(), j.upper.to_vec())),
            torque_limit: p.torque_limit.map(|l| l.to_vec()),
            substeps: p.substeps,
            board: !p.board.is_ideal(),
        }
    }
}

/// What every method needs, taken once at load.
struct Common;

/// The configured controllers, the path and the layout.
type CommonParts = (Vec<ControllerName>, TaskPath, Layout, f64, u32, bool);

impl Visit for Common {
    type Output = CommonParts;
    fn visit<A: SimArm<N, P>, const N: usize, const P: usize>(
        self,
        p: &Prepared<A, N, P>,
    ) -> Self::Output {
        (
            configured(p, &ControllerName::ALL),
            p.path,
            p.layout.clone(),
            p.dt,
            p.steps,
            p.faults.is_some(),
        )
    }
}

/// Controller `name` at rest at `q0`.
struct MakeController<'a> {
    name: ControllerName,
    q0: &'a [f64],
}

impl Visit for MakeController<'_> {
    type Output = Option<Box<dyn DynController>>;
    fn visit<A: SimArm<N, P>, const N: usize, const P: usize>(
        self,
        p: &Prepared<A, N, P>,
    ) -> Self::Output {
        let q0 = SVector::<f64, N>::from_fn(|i, _| self.q0.get(i).copied().unwrap_or(f64::NAN));
        match self.name {
            ControllerName::Dsac => p.dsac.as_ref().map(|c| bound(c, &q0)),
            ControllerName::Dmsac => p.dmsac.as_ref().map(|c| bound(c, &q0)),
            ControllerName::Fuzzy => p.fuzzy.as_ref().map(|c| bound(c, &q0)),
        }
    }
}

/// Every row of a run, as the CSV log keeps them.
struct Rows(Vec<Row>);

impl RowSink for Rows {
    fn push(&mut self, row: &Row) -> Result<(), String> {
        self.0.push(*row);
        Ok(())
    }
}

/// The runs of the command line's `sac-sim --scenario FILE`, with the rows its CSV logs hold.
struct Simulate<'a> {
    names: &'a [ControllerName],
    scenario: &'a LoadedScenario,
}

impl Visit for Simulate<'_> {
    type Output = Result<Vec<(Run, Vec<Row>)>, String>;
    fn visit<A: SimArm<N, P>, const N: usize, const P: usize>(
        self,
        p: &Prepared<A, N, P>,
    ) -> Self::Output {
        self.scenario
            .check_output_size(p, self.names.len())
            .map_err(|e| e.to_string())?;
        let options = RunOptions {
            faults: p.faults.as_ref(),
            figure_rows: 0,
        };
        self.names
            .iter()
            .map(|&name| {
                let mut rows = Rows(Vec::with_capacity(p.logged_rows() as usize));
                let run =
                    simulate_named(p, name, options, Some(&mut rows)).ok_or_else(|| {
                        format!("scenario {} has no [{name}] section", self.scenario.file())
                    })??;
                Ok((run, rows.0))
            })
            .collect()
    }
}

// ---------------------------------------------------------------------------------------------
// Python values.

/// A JSON value as the Python object `json.loads` would give.
fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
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
fn metrics_dict<'py>(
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

/// The values of a row in the CSV's column order.
fn row_values(r: &Row, out: &mut Vec<f64>) {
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
fn row_of(values: &[f64], layout: &Layout) -> Row {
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
fn values_of(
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

// ---------------------------------------------------------------------------------------------
// The classes.

/// A loaded scenario and its validation.
struct Loaded {
    scenario: LoadedScenario,
    prepared: AnyPrepared,
    names: Vec<ControllerName>,
    path: TaskPath,
    layout: Layout,
    dt: f64,
    steps: u32,
    faulted: bool,
    joint_side: JointSide,
}

impl Loaded {
    fn read(py: Python<'_>, path: &str) -> PyResult<Arc<Self>> {
        let (scenario, prepared) = py
            .detach(|| {
                let scenario = LoadedScenario::read(Path::new(path))?;
                let prepared = scenario.prepare_any()?;
                Ok((scenario, prepared))
            })
            .map_err(|e| scenario_error(py, &e))?;
        let (names, path, layout, dt, steps, faulted) = prepared.visit(Common);
        let joint_side = prepared.visit(JointSide::default());
        Ok(Arc::new(Self {
            scenario,
            prepared,
            names,
            path,
            layout,
            dt,
            steps,
            faulted,
            joint_side,
        }))
    }

    fn name(&self, name: &str) -> PyResult<ControllerName> {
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
struct Scenario {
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
        self.inner.dt
    }

    /// `[sim] duration` [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.scenario.scenario.sim.duration
    }

    /// The steps of a run: round(duration / dt) + 1.
    #[getter]
    fn steps(&self) -> u32 {
        self.inner.steps
    }

    /// The controller sections present in the file, in the order runs list them.
    #[getter]
    fn controllers(&self) -> Vec<&'static str> {
        self.inner.names.iter().map(|n| n.as_str()).collect()
    }

    /// N, the arm's joints.
    #[getter]
    fn joints(&self) -> usize {
        self.inner.layout.joints
    }

    /// The task axes by name (`["x", "y"]` for the paper's arm).
    #[getter]
    fn axes(&self) -> Vec<&'static str> {
        self.inner.layout.axes.clone()
    }

    /// The CSV log's columns, in order.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.inner
            .layout
            .header()
            .split(',')
            .map(str::to_string)
            .collect()
    }

    /// `True` when the file has a `[faults]` section (which `simulate` applies and a
    /// step-by-step loop of one's own does not).
    #[getter]
    fn has_faults(&self) -> bool {
        self.inner.faulted
    }

    /// `True` when the file's board is not ideal: `[sensor]` (encoders, an estimated velocity,
    /// a delay, a bias), `[actuator]` (a drive's slew, resolution, bandwidth) or `[sim]
    /// jitter_s` (docs/sensors.md), which `simulate` applies and a loop of one's own does not.
    #[getter]
    fn has_board(&self) -> bool {
        self.inner.joint_side.board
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
        self.inner.joint_side.substeps
    }

    /// The simulated plant's viscous damping b_i per joint [N·m·s/rad] (`[plant] damping`, a
    /// URDF robot's `<dynamics damping>` by default, else zeros).
    #[getter]
    fn damping(&self) -> Vec<f64> {
        self.inner.joint_side.damping.clone()
    }

    /// The simulated plant's Coulomb friction f_i per joint [N·m], acting as f tanh(q̇ / v_s)
    /// (`[plant] friction`, a URDF robot's `<dynamics friction>` by default, else zeros).
    #[getter]
    fn friction(&self) -> Vec<f64> {
        self.inner.joint_side.friction.clone()
    }

    /// The Coulomb term's smoothing speed v_s per joint [rad/s] (`[plant] friction_velocity`).
    #[getter]
    fn friction_velocity(&self) -> Vec<f64> {
        self.inner.joint_side.friction_velocity.clone()
    }

    /// The simulated plant's armature J_i per joint [kg·m²], added to M(q)'s diagonal
    /// (`[plant] armature`, else zeros).
    #[getter]
    fn armature(&self) -> Vec<f64> {
        self.inner.joint_side.armature.clone()
    }

    /// The simulated plant's stops: (lower, upper) per joint [rad] (±inf for a joint without),
    /// or None when no joint has one (the paper's arm; a URDF robot without position limits or
    /// with `joint_limits = "off"`).
    #[getter]
    fn stops(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        self.inner.joint_side.stops.clone()
    }

    /// The actuator's clamp per joint [N·m], |τ_i| ≤ limit_i, the controllers' torque limit too
    /// (a URDF robot's effort limits under `joint_limits = "urdf"`, `[faults] torque_limit`, the
    /// smaller of each); None when the torque is not clamped.
    #[getter]
    fn torque_limit(&self) -> Option<Vec<f64>> {
        self.inner.joint_side.torque_limit.clone()
    }

    /// Controller `name` ("dsac", "dmsac" or "fuzzy") built from the file's section, at rest at
    /// `start_joints()`. Raises KeyError for a controller the file does not configure.
    fn controller(&self, name: &str) -> PyResult<Controller> {
        let c = self.inner.name(name)?;
        let q0 = self.inner.prepared.visit(StartJoints).map_err(run_error)?;
        let inner = self
            .inner
            .prepared
            .visit(MakeController { name: c, q0: &q0 })
            .ok_or_else(|| PyKeyError::new_err(format!("no [{name}] section")))?;
        Ok(Controller {
            name: c.as_str(),
            inner,
        })
    }

    /// The desired path at `t` [s]: a float64 array of shape (2, P), row 0 the positions and
    /// row 1 the velocities along the task axes — the `u_m` that `Controller.step` takes.
    fn desired<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (p, v) = self.inner.path.sample_axes(t);
        let values = [p.as_slice(), v.as_slice()].concat();
        PyArray1::from_vec(py, values).reshape([2, p.len()])
    }

    /// The start configuration the command line's runs use (the joint angles that put the tip
    /// on the path's start): a float64 array of N values.
    fn start_joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.inner.prepared.visit(StartJoints).map_err(run_error)?;
        Ok(PyArray1::from_vec(py, q))
    }

    /// The metrics (the dict of `metrics.json`, without `fault_steps` and the limit counts) of a
    /// log of one's own: a float64 array of shape (rows, columns) in the order of `columns`, or
    /// the structured array `Run.log` has. The figures are the harness's own definitions
    /// (README, Metrics).
    fn metrics<'py>(
        &self,
        py: Python<'py>,
        log: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let cols = self.inner.layout.header().split(',').count();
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
        let layout = &self.inner.layout;
        let mut acc = MetricsAccumulator::new(&self.inner.path);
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

/// A controller of a scenario with its state: `Scenario.controller(name)`.
#[pyclass(module = "sac")]
struct Controller {
    name: &'static str,
    inner: Box<dyn DynController>,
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
        d.set_item("fault", l.fault)?;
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

/// Reads and validates a scenario file. Raises `sac.ScenarioError` with the command line's
/// message (file, line, key).
#[pyfunction]
fn load_scenario(py: Python<'_>, path: &str) -> PyResult<Scenario> {
    Ok(Scenario {
        inner: Loaded::read(py, path)?,
    })
}

/// One run for Python: the controller's name, its metrics dict, its log.
type NamedRun<'py> = (String, Bound<'py, PyAny>, Bound<'py, PyArray2<f64>>);

/// Runs the scenario's controllers (all configured ones, or the names given) as
/// `sac-sim --scenario PATH` does, `[faults]` included, without writing files. Returns a list
/// of (name, metrics dict, log array of shape (rows, columns), columns). The GIL is released
/// while the runs compute.
#[pyfunction]
#[pyo3(signature = (path, controllers=None))]
fn _simulate<'py>(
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
    let cols = loaded.layout.header().split(',').count();
    let runs = py
        .detach(|| {
            let runs = loaded.prepared.visit(Simulate {
                names: &names,
                scenario: &loaded.scenario,
            })?;
            Ok::<_, String>(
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
            let metrics = metrics_dict(py, &run.metrics, run_extra(&run, loaded.faulted))?;
            let log = PyArray1::from_vec(py, values).reshape([n, cols])?;
            Ok((run.controller.as_str().to_string(), metrics, log))
        })
        .collect()
}

/// The Rust half of the Python package `sac`.
#[pymodule]
fn _sac(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add_class::<Scenario>()?;
    m.add_class::<Controller>()?;
    m.add_function(wrap_pyfunction!(load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(_simulate, m)?)?;
    Ok(())
}
