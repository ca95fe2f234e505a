//! A prepared scenario whatever its arm: [`AnyPrepared`], and what its consumers (the command
//! line, the Python package, the browser playground) ask of it without naming the arm's N and P.
//!
//! [`Prepared`] is generic over the arm `A` of N joints tracked along P task axes. The
//! questions that do not depend on N or P (the layout, the path, the warnings, the joint terms
//! as lists), the runs, the campaigns, the tuning and the controllers stepped one sample at a
//! time are the methods of the object-safe [`DynPrepared`], implemented once for every
//! `Prepared<A, N, P>`. [`AnyPrepared`] dereferences to it; the one place where the (N, P)
//! pairs become types again is the [`chains`] macro's list (code that needs the typed
//! [`Prepared`] itself, as the benches do, matches on the variants).

use std::ops::Deref;

use nalgebra::SVector;
use sac_adapt::{Channels, DsacGains, Fault, FuzzyGains, GainElements};

use super::{LoadedScenario, Prepared, ScenarioError};
use crate::Error;
use crate::arm::SimArm;
use crate::conditions::draw::CampaignSpec;
use crate::log::{Layout, RowSink};
use crate::path::TaskPath;
use crate::run::{ControllerName, Run, RunOptions, configured, run_all, simulate_named};

#[cfg(feature = "host")]
use crate::campaign::{CampaignOptions, RunRecord};
#[cfg(feature = "host")]
use crate::scenario::controllers::ControllerSection;
#[cfg(feature = "host")]
use crate::scenario::tune::TuneSpec;
#[cfg(feature = "host")]
use crate::tune::search::{Evaluation, Swarm};
#[cfg(feature = "host")]
use crate::tune::{Assessment, Tuning};

/// A prepared scenario of any arm.
#[derive(Debug)]
pub enum AnyPrepared {
    /// The paper's two-link arm.
    Paper(Box<Prepared>),
    /// A URDF robot.
    Chain(chains::ChainPrepared),
}

impl AnyPrepared {
    /// The prepared scenario behind its arm-independent methods.
    pub fn erased(&self) -> &(dyn DynPrepared + 'static) {
        match self {
            AnyPrepared::Paper(p) => p.as_ref(),
            AnyPrepared::Chain(c) => c.erased(),
        }
    }
}

impl Deref for AnyPrepared {
    type Target = dyn DynPrepared;

    fn deref(&self) -> &Self::Target {
        self.erased()
    }
}

/// A simulated plant's joint terms, one value per joint (`[plant]` `damping`, `friction`,
/// `friction_velocity`, `armature`, and the stops of a URDF robot's position limits).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointLists {
    /// Viscous damping b_i \[N·m·s/rad\].
    pub damping: Vec<f64>,
    /// Coulomb friction f_i \[N·m\].
    pub friction: Vec<f64>,
    /// The Coulomb term's smoothing speed v_s,i \[rad/s\].
    pub friction_velocity: Vec<f64>,
    /// Armature J_i \[kg·m²\].
    pub armature: Vec<f64>,
    /// The lower stop \[rad\] (−∞: none).
    pub lower: Vec<f64>,
    /// The upper stop \[rad\] (+∞: none).
    pub upper: Vec<f64>,
}

impl JointLists {
    /// `true` when some joint has a stop.
    pub fn has_stops(&self) -> bool {
        self.lower.iter().chain(&self.upper).any(|l| l.is_finite())
    }
}

/// A view of the arm in the path's plane: the x range, then the y range.
pub type View = ((f64, f64), (f64, f64));

/// What a prepared scenario answers and runs without naming its arm's N and P: implemented for
/// every [`Prepared`], reached from an [`AnyPrepared`] by dereference.
pub trait DynPrepared: Send + Sync {
    /// N, the arm's joints.
    fn joints(&self) -> usize;
    /// P, the task axes tracked.
    fn task_axes(&self) -> usize;
    /// The shape of the CSV rows.
    fn layout(&self) -> &Layout;
    /// The desired path.
    fn path(&self) -> &TaskPath;
    /// Controller and plant sample time \[s\].
    fn dt(&self) -> f64;
    /// Steps of a run.
    fn steps(&self) -> u32;
    /// The CSV logs keep every `every`-th step.
    fn every(&self) -> u32;
    /// Rows each CSV log will hold.
    fn logged_rows(&self) -> u64;
    /// Plant RK4 steps per sample (`[sim] plant_substeps`).
    fn substeps(&self) -> u32;
    /// What the run may suffer from but does not stop it, for the user to read first.
    fn warnings(&self) -> &[String];
    /// `true` when the runs inject `[faults]` (or a campaign draw, after [`replay`](Self::replay)).
    fn has_faults(&self) -> bool;
    /// `[campaign]`, if present.
    fn campaign(&self) -> Option<&CampaignSpec>;
    /// `true` when the controller's board (`[sensor]`, `[actuator]`, `[sim] jitter_s`) is ideal.
    fn board_is_ideal(&self) -> bool;
    /// The simulated plant's joint terms, per joint.
    fn joint_terms(&self) -> JointLists;
    /// The actuator's per-joint torque limit, if any.
    fn torque_limit(&self) -> Option<Vec<f64>>;
    /// The robot's velocity limits, if any.
    fn velocity_limit(&self) -> Option<Vec<f64>>;
    /// The controllers `names` that the scenario configures, in the order given.
    fn configured(&self, names: &[ControllerName]) -> Vec<ControllerName>;
    /// The start configuration the runs use: the joint angles of the (first, if faulted) plant
    /// that put the tip on the path's start (N values).
    fn start_joints(&self) -> Result<Vec<f64>, Error>;
    /// [`LoadedScenario::check_output_size`] of a run of `controllers` controllers.
    fn check_output_size(
        &self,
        scenario: &LoadedScenario,
        controllers: usize,
    ) -> Result<(), ScenarioError>;
    /// Runs controller `name` under the scenario's `[faults]`, keeping up to `figure_rows` rows;
    /// `log` receives the logged rows. `None` when the scenario does not configure it.
    fn run(
        &self,
        name: ControllerName,
        figure_rows: usize,
        log: Option<&mut dyn RowSink>,
    ) -> Option<Result<Run, Error>>;
    /// [`run_all`]: the configured controllers among `names`, with the scenario's `[faults]`.
    fn run_all(&self, names: &[ControllerName]) -> Result<Vec<Run>, Error>;
    /// Controller `name` built from its section, at rest at `q0` (N values, a missing one NaN);
    /// `None` when the scenario does not configure it.
    fn controller(&self, name: ControllerName, q0: &[f64]) -> Option<Box<dyn DynController>>;
    /// The arm's skeleton (base, joints, tip) at the joint angles `q` (N values, a missing one
    /// 0), in the path's plane.
    fn skeleton(&self, q: &[f64]) -> Vec<(f64, f64)>;
    /// A square view holding the path and the arm at a hundred instants of each of `runs`.
    fn view(&self, runs: &[Run]) -> View;
    /// The same scenario with its runs under the `[campaign]` draw `spec` of run seed `seed`
    /// (drawn around its faults, or around the plant as it is) in place of its `[faults]`.
    #[cfg(feature = "host")]
    fn replay(&self, spec: &CampaignSpec, seed: u64) -> Result<Box<dyn DynPrepared>, Error>;
    /// [`crate::campaign::run_campaign`] of `spec` over this scenario.
    #[cfg(feature = "host")]
    fn run_campaign(
        &self,
        spec: &CampaignSpec,
        names: &[ControllerName],
        options: &CampaignOptions,
        sink: &mut dyn FnMut(&RunRecord) -> Result<(), Error>,
    ) -> Result<(), Error>;
    /// The tuning of controller `name` of `scenario` (this prepared scenario) as `spec` says:
    /// every candidate run under the scenario's `[faults]` or, when `spec.robust_runs` > 0 and
    /// there is a `[campaign]`, under its runs 0 to robust_runs − 1 of seed `seed`.
    #[cfg(feature = "host")]
    fn tuning<'a>(
        &'a self,
        scenario: &'a LoadedScenario,
        name: ControllerName,
        spec: TuneSpec,
        seed: u64,
    ) -> Result<Box<dyn DynTuning + 'a>, Error>;
    /// Writes the fuzzy controller's `fuzzy-curves.csv` (its write errors through `io`) and its
    /// membership figure into `dir`; `None` when there is no `[fuzzy]`.
    #[cfg(feature = "host")]
    fn write_fuzzy_files(
        &self,
        dir: &std::path::Path,
        io: &dyn Fn(std::io::Error) -> Error,
    ) -> Option<Result<(), Error>>;
}

/// The joint angles of `q` as N values, `missing` where `q` is short.
fn joints_of<const N: usize>(q: &[f64], missing: f64) -> SVector<f64, N> {
    SVector::from_fn(|i, _| q.get(i).copied().unwrap_or(missing))
}

/// The arm's skeleton in the path's plane at the joint angles `q`.
fn plane_points<A: SimArm<N, P>, const N: usize, const P: usize>(
    p: &Prepared<A, N, P>,
    q: &[f64],
) -> Vec<(f64, f64)> {
    p.arm
        .skeleton(&joints_of::<N>(q, 0.0))
        .iter()
        .map(|v| {
            let v = p.path.to_plane(v.as_slice());
            (v.x, v.y)
        })
        .collect()
}

impl<A: SimArm<N, P>, const N: usize, const P: usize> DynPrepared for Prepared<A, N, P> {
    fn joints(&self) -> usize {
        N
    }

    fn task_axes(&self) -> usize {
        P
    }

    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn path(&self) -> &TaskPath {
        &self.path
    }

    fn dt(&self) -> f64 {
        self.dt
    }

    fn steps(&self) -> u32 {
        self.steps
    }

    fn every(&self) -> u32 {
        self.every
    }

    fn logged_rows(&self) -> u64 {
        Prepared::logged_rows(self)
    }

    fn substeps(&self) -> u32 {
        self.substeps
    }

    fn warnings(&self) -> &[String] {
        &self.warnings
    }

    fn has_faults(&self) -> bool {
        self.faults.is_some()
    }

    fn campaign(&self) -> Option<&CampaignSpec> {
        self.campaign.as_ref()
    }

    fn board_is_ideal(&self) -> bool {
        self.board.is_ideal()
    }

    fn joint_terms(&self) -> JointLists {
        let j = &self.joints;
        JointLists {
            damping: j.damping.to_vec(),
            friction: j.friction.to_vec(),
            friction_velocity: j.friction_velocity.to_vec(),
            armature: j.armature.to_vec(),
            lower: j.lower.to_vec(),
            upper: j.upper.to_vec(),
        }
    }

    fn torque_limit(&self) -> Option<Vec<f64>> {
        self.torque_limit.map(|l| l.to_vec())
    }

    fn velocity_limit(&self) -> Option<Vec<f64>> {
        self.velocity_limit.map(|l| l.to_vec())
    }

    fn configured(&self, names: &[ControllerName]) -> Vec<ControllerName> {
        configured(self, names)
    }

    fn start_joints(&self) -> Result<Vec<f64>, Error> {
        let plant = self.faults.as_ref().map_or(&self.arm, |f| f.plant_at(0.0));
        plant
            .start(&self.path.start_point::<P>(), &self.start)
            .map(|q| q.as_slice().to_vec())
    }

    fn check_output_size(
        &self,
        scenario: &LoadedScenario,
        controllers: usize,
    ) -> Result<(), ScenarioError> {
        scenario.check_output_size(self, controllers)
    }

    fn run(
        &self,
        name: ControllerName,
        figure_rows: usize,
        log: Option<&mut dyn RowSink>,
    ) -> Option<Result<Run, Error>> {
        let options = RunOptions {
            faults: self.faults.as_ref(),
            figure_rows,
        };
        simulate_named(self, name, options, log)
    }

    fn run_all(&self, names: &[ControllerName]) -> Result<Vec<Run>, Error> {
        run_all(self, names)
    }

    fn controller(&self, name: ControllerName, q0: &[f64]) -> Option<Box<dyn DynController>> {
        let q0 = joints_of::<N>(q0, f64::NAN);
        match name {
            ControllerName::Dsac => self.dsac.as_ref().map(|c| bound(c, &q0)),
            ControllerName::Dmsac => self.dmsac.as_ref().map(|c| bound(c, &q0)),
            ControllerName::Fuzzy => self.fuzzy.as_ref().map(|c| bound(c, &q0)),
        }
    }

    fn skeleton(&self, q: &[f64]) -> Vec<(f64, f64)> {
        plane_points(self, q)
    }

    fn view(&self, runs: &[Run]) -> View {
        let poses = runs.iter().flat_map(|run| {
            let stride = run.rows.len().div_ceil(100).max(1);
            run.rows
                .iter()
                .step_by(stride)
                .flat_map(|row| plane_points(self, row.q.as_slice()))
        });
        crate::plot::square_view(self.path.outline().into_iter().chain(poses))
    }

    #[cfg(feature = "host")]
    fn replay(&self, spec: &CampaignSpec, seed: u64) -> Result<Box<dyn DynPrepared>, Error> {
        let plan = crate::campaign::draw_plan(self, spec, seed)?;
        let mut replayed = self.clone();
        replayed.faults = Some(plan);
        Ok(Box::new(replayed))
    }

    #[cfg(feature = "host")]
    fn run_campaign(
        &self,
        spec: &CampaignSpec,
        names: &[ControllerName],
        options: &CampaignOptions,
        sink: &mut dyn FnMut(&RunRecord) -> Result<(), Error>,
    ) -> Result<(), Error> {
        crate::campaign::run_campaign(self, spec, names, options, sink)
    }

    #[cfg(feature = "host")]
    fn tuning<'a>(
        &'a self,
        scenario: &'a LoadedScenario,
        name: ControllerName,
        spec: TuneSpec,
        seed: u64,
    ) -> Result<Box<dyn DynTuning + 'a>, Error> {
        use crate::campaign::{draw_plan, run_seed};
        // Robust mode: the campaign's runs 0 to robust_runs − 1 of the tuning's seed.
        let conditions = match (&self.campaign, spec.robust_runs) {
            (Some(c), runs) if runs > 0 => (0..u64::from(runs))
                .map(|i| draw_plan(self, c, run_seed(seed, i)).map(Some))
                .collect::<Result<Vec<_>, Error>>()?,
            _ => vec![self.faults.clone()],
        };
        let tuning = Tuning::new(scenario, self, name, spec, conditions)?;
        Ok(Box::new(TuningOf {
            tuning,
            faults: self.faults.as_ref(),
        }))
    }

    #[cfg(feature = "host")]
    fn write_fuzzy_files(
        &self,
        dir: &std::path::Path,
        io: &dyn Fn(std::io::Error) -> Error,
    ) -> Option<Result<(), Error>> {
        let fuzzy = self.fuzzy.as_ref()?;
        Some(
            crate::output::write_fuzzy_curves(&dir.join("fuzzy-curves.csv"), fuzzy.law())
                .map_err(io)
                .and_then(|()| crate::plot::write_membership_figure(dir, fuzzy.law())),
        )
    }
}

/// A tuning problem whatever the arm: [`Tuning`]'s methods, a run under the scenario's own
/// `[faults]`.
#[cfg(feature = "host")]
pub trait DynTuning: Send + Sync {
    /// [`Tuning::spec`].
    fn spec(&self) -> &TuneSpec;
    /// [`Tuning::start`].
    fn start(&self) -> &ControllerSection;
    /// [`Tuning::section_at`].
    fn section_at(&self, point: &[f64]) -> ControllerSection;
    /// [`Tuning::search`].
    fn search(
        &self,
        seed: u64,
        jobs: usize,
        bar: &indicatif::ProgressBar,
    ) -> Result<Vec<Evaluation>, Error>;
    /// [`Tuning::run`] under the scenario's `[faults]`.
    fn run(&self, section: &ControllerSection, figure_rows: usize) -> Result<Run, Error>;
    /// [`Tuning::assess`].
    fn assess(&self, section: &ControllerSection) -> Assessment;
    /// [`Tuning::swarm`].
    fn swarm(&self, seed: u64) -> Swarm;
}

/// A [`Tuning`] with the scenario's own fault plan.
#[cfg(feature = "host")]
struct TuningOf<'a, A: SimArm<N, P>, const N: usize, const P: usize> {
    tuning: Tuning<'a, A, N, P>,
    faults: Option<&'a crate::conditions::FaultPlan<A, N>>,
}

#[cfg(feature = "host")]
impl<A: SimArm<N, P>, const N: usize, const P: usize> DynTuning for TuningOf<'_, A, N, P> {
    fn spec(&self) -> &TuneSpec {
        self.tuning.spec()
    }

    fn start(&self) -> &ControllerSection {
        self.tuning.start()
    }

    fn section_at(&self, point: &[f64]) -> ControllerSection {
        self.tuning.section_at(point)
    }

    fn search(
        &self,
        seed: u64,
        jobs: usize,
        bar: &indicatif::ProgressBar,
    ) -> Result<Vec<Evaluation>, Error> {
        self.tuning.search(seed, jobs, bar)
    }

    fn run(&self, section: &ControllerSection, figure_rows: usize) -> Result<Run, Error> {
        self.tuning.run(section, self.faults, figure_rows)
    }

    fn assess(&self, section: &ControllerSection) -> Assessment {
        self.tuning.assess(section)
    }

    fn swarm(&self, seed: u64) -> Swarm {
        self.tuning.swarm(seed)
    }
}

/// What one step of a [`DynController`] returned.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepOutput {
    /// The tracking error e_y, 2P values: the P positions, then the P velocities.
    pub e_y: Vec<f64>,
    /// The reference model's output y_m, as `e_y`.
    pub y_m: Vec<f64>,
    /// The task-space force, P values.
    pub force: Vec<f64>,
    /// The gain elements, signed, in the order of [`crate::run::GainSize`] (P part then I part
    /// of each gain; DSAC: K_e, K_x, K_u).
    pub gains: Vec<f64>,
    /// Why the step was ignored, if it was.
    pub fault: Option<Fault>,
    /// A torque limit clipped the output.
    pub saturated: bool,
}

/// A controller of any arm with its state, stepped one sample at a time with slices: N joint
/// values, 2P task channel values.
pub trait DynController: Send + Sync {
    /// N.
    fn joints(&self) -> usize;
    /// P.
    fn axes(&self) -> usize;
    /// The state at rest at `q` (N values, a missing one NaN).
    fn reset(&mut self, q: &[f64]);
    /// One step; `u_m` holds the P positions then the P velocities; τ into `tau` (N values).
    fn step(&mut self, q: &[f64], q_dot: &[f64], u_m: &[f64], tau: &mut [f64]);
    /// The last step's outputs (`None` before a step and after a reset).
    fn last(&self) -> Option<&StepOutput>;
}

/// The gains a controller reports, as one flat list of signed values in the order of
/// [`crate::run::GainSize`].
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
    last: Option<StepOutput>,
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
        self.state = self.controller.initial_state(&joints_of::<N>(q, f64::NAN));
        self.last = None;
    }

    fn step(&mut self, q: &[f64], q_dot: &[f64], u_m: &[f64], tau: &mut [f64]) {
        let at = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(f64::NAN);
        let q = joints_of::<N>(q, f64::NAN);
        let q_dot = joints_of::<N>(q_dot, f64::NAN);
        // Channels are P × 2, column 0 the positions and column 1 the velocities.
        let u_m = Channels::<f64, P>::from_fn(|i, j| at(u_m, j * P + i));
        let out = self.controller.step(&mut self.state, &q, &q_dot, &u_m);
        for (d, s) in tau.iter_mut().zip(out.tau.iter()) {
            *d = *s;
        }
        let mut gains = Vec::new();
        out.gains.flatten(&mut gains);
        self.last = Some(StepOutput {
            e_y: out.e_y.as_slice().to_vec(),
            y_m: out.y_m.as_slice().to_vec(),
            force: out.force.as_slice().to_vec(),
            gains,
            fault: out.fault,
            saturated: out.saturated,
        });
    }

    fn last(&self) -> Option<&StepOutput> {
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

/// The URDF robots the harness runs, one variant per (joints, task axes): 2 to 7 joints, 2 or 3
/// axes.
pub mod chains {
    use sac_plant::ChainTask;

    use super::DynPrepared;
    use crate::scenario::plant::UrdfPlant;
    use crate::scenario::{LoadedScenario, Prepared, ScenarioError};

    macro_rules! chains {
        ($($variant:ident = ($n:literal, $p:literal)),* $(,)?) => {
            /// A prepared URDF robot of N joints and P task axes.
            #[derive(Debug)]
            #[allow(missing_docs)]
            pub enum ChainPrepared {
                $($variant(Box<Prepared<ChainTask<f64, $n, $p>, $n, $p>>)),*
            }

            impl ChainPrepared {
                /// The prepared scenario behind its arm-independent methods.
                pub fn erased(&self) -> &(dyn DynPrepared + 'static) {
                    match self {
                        $(ChainPrepared::$variant(p) => p.as_ref()),*
                    }
                }
            }

            /// Prepares `plant` with the N and P it has.
            pub(in crate::scenario) fn prepare(
                scenario: &LoadedScenario,
                plant: &UrdfPlant,
            ) -> Result<ChainPrepared, ScenarioError> {
                match (plant.robot.dof(), plant.axes.len()) {
                    $(($n, $p) => Ok(ChainPrepared::$variant(Box::new(
                        scenario.prepare_chain::<$n, $p>(plant)?,
                    ))),)*
                    (n, p) => Err(scenario.source.error(
                        "plant",
                        "urdf",
                        format!("a robot of {n} moving joints tracked along {p} task axes is not supported: the harness runs 2 to 7 joints and 2 or 3 axes"),
                    )),
                }
            }
        };
    }

    chains!(
        N2P2 = (2, 2),
        N3P2 = (3, 2),
        N4P2 = (4, 2),
        N5P2 = (5, 2),
        N6P2 = (6, 2),
        N7P2 = (7, 2),
        N2P3 = (2, 3),
        N3P3 = (3, 3),
        N4P3 = (4, 3),
        N5P3 = (5, 3),
        N6P3 = (6, 3),
        N7P3 = (7, 3),
    );
}
