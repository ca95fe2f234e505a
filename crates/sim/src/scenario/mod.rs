//! Scenario files: the TOML schema, parsing with errors that name the key and the line, and
//! validation into the objects a run needs ([`Prepared`]).
//!
//! Each section lives in its own module with its validation beside it: [`sim`] (`[sim]`,
//! `[output]`), [`plant`], [`trajectory`], [`controllers`] (`[reference_model]`, `[dsac]`,
//! `[dmsac]`, `[fuzzy]`), [`faults`], [`campaign`] and [`tune`]; [`edit`] changes a file's values
//! in place. Every key is required unless marked
//! optional; arrays have exactly the length shown; unknown keys are errors.
//!
//! Values must be finite and within the bounds of [`crate::limits`] — far beyond any real arm, so
//! that only typos and unit errors are refused, before anything runs:
//!
//! | key | allowed |
//! |---|---|
//! | `[sim] dt` | 1e-7 … 1 s, and ω_n · dt ≤ 100 |
//! | `[sim] duration` | > 0 … 1e7 s, at most 1e8 steps of dt |
//! | `[output] every` (optional, default 1) | 1 … steps: the CSV logs keep every k-th step; the logs of a run may take at most 2 GiB, counted at their worst (25 bytes a column a row: [`Layout::max_row_bytes`]) |
//! | `[plant] urdf` … `q0` (a URDF robot instead of the two-link arm's keys) | 2 to 7 joints, at least one per task axis; `task_axes` 2 or 3 distinct of x, y, z, each one the tip can move along; `tip_offset` within ±1e3 m; `gravity` within ±1e3 m/s²; `q0` one value per joint within ±1e3; the robot file within the bounds of [`crate::robot::urdf`] (1 MiB, 32 levels, 20 000 elements); the whole path within reach ([`reach`]) |
//! | `[plant] damping`, `friction`, `friction_velocity`, `armature` (optional, either form) | one per joint: [0, 1e9] N·m·s/rad, [0, 1e9] N·m, (0, 1e6] rad/s, [0, 1e9] kg·m²; (b + f / v_s) / I ≤ 2.5 / h on every joint ([`joints`]) |
//! | `[plant] joint_limits` (optional, URDF robots) | `"urdf"` (default) or `"off"`; with `"urdf"` the start inside every joint's range |
//! | `[sim] plant_substeps` (optional, default 1) | 1 … 1000 |
//! | `[sim] jitter_s` (optional, default 0), `jitter_seed` | [0, dt / 2) s; any 64-bit unsigned integer ([`board`]'s table) |
//! | `[sensor] counts_per_rev`, `velocity`, `velocity_cutoff_hz`, `delay_steps`, `bias` (optional) | [`board`]'s table |
//! | `[actuator] slew_rate`, `resolution`, `bandwidth_hz` (optional) | [`board`]'s table |
//! | `[plant] mass`, `[faults] payload_mass` | (0, 1e6] kg (payload from 0) |
//! | `[plant] length`, `[trajectory] side` | (0, 1e3] m |
//! | `[plant] com` | [0, length] |
//! | `[plant] inertia` (optional) | [0, 1e9] kg m², M(q) positive definite |
//! | `[trajectory] center` | one per task axis, each within ±1e3 m |
//! | `[trajectory] radius` (circle) | (0, 1e3] m |
//! | `[trajectory] plane` (three task axes) | exactly two vectors u, v, orthonormal within 1e-9 |
//! | every channel array (γ, σ, `input_range`, `output_scale`) | 2P values |
//! | `nullspace_damping` (each controller, optional) | [0, 1e12] |
//! | `[trajectory] period` | 1e-3 … 1e7 s |
//! | `[reference_model] omega_n` | (0, 1e4] rad/s |
//! | `[reference_model] zeta` | 1e-6 … 1e3 |
//! | every γ, `[fuzzy] output_scale` | [0, 1e12] |
//! | every σ | [0, 1e6] |
//! | `[fuzzy] input_range` | (0, 1e6] |
//! | `[faults] noise_std` | [0, 1e3] |
//! | `[faults]` times (dropouts, bursts, payload) | [0, 1e9] s |
//! | `[faults] disturbance_*` | ±1e9 N·m; frequency [0, 1e6] Hz |
//! | `[faults] torque_limit` | (0, 1e9] N·m |
//! | `[faults] gain_limit` | (0, 1e15] |
//! | `[campaign]` ranges | `[low, high]`, low ≤ high, factors in [0, 1e6] (`mass_scale` > 0), `payload_mass` [0, 1e6] kg, `payload_time` [0, 1e9] s; the all-low and all-high draws a valid arm with and without the payload (two-link arm: `[plant]` bounds, com ≤ length, M(q) positive definite; URDF robot: a valid chain, each link's mass ≤ 1e6 kg, centre-of-mass coordinates within ±1e3 m, inertia entries within ±1e9), noise std ≤ 1e3 |
//! | `[campaign] mass_scale`, `com_scale`, `inertia_scale` | one range for every link, one draw per link: mass (centre of mass kept), centre-of-mass distance from the joint (a URDF link's `<inertial> xyz`), inertia about the centre of mass (default: the link's mass factor) |
//! | `[campaign] damping_scale`, `friction_scale`, `armature_scale` | one range for every joint, one draw per joint (drawn after the noise seed): factors on `[plant]`'s `damping`, `friction`, `armature`, the high ends within their bounds and the stiffest draw resolved by RK4 at dt / `plant_substeps` |

pub mod any;
pub mod board;
pub mod campaign;
pub mod controllers;
pub mod edit;
pub mod faults;
pub mod joints;
pub mod plant;
pub mod reach;
pub mod sim;
pub mod trajectory;
pub mod tune;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::SVector;
use sac_adapt::{Dmsac, Dsac, Fuzzy};
use sac_plant::{ChainTask, JointTerms, ParamError, TwoLinkArm};
use serde::Deserialize;

use crate::arm::SimArm;
use crate::log::Layout;
use crate::path::TaskPath;

use crate::conditions::draw::CampaignSpec;
use crate::conditions::{BoardSpec, FaultPlan};
use crate::limits::MAX_CSV_BYTES;
use crate::source::ReadFile;
pub use crate::source::{ScenarioError, Source};

pub use self::any::{AnyPrepared, DynPrepared, chains};

use self::board::{ActuatorSection, SensorSection};
use self::campaign::{CampaignSection, PlantStep};
use self::controllers::{
    ControllerSection, DmsacSection, DsacSection, FuzzySection, ReferenceModelSection,
    TrackingContext,
};
use self::faults::FaultsSection;
use self::plant::{PlantSection, UrdfPlant};
use self::sim::{OutputSection, SimSection, Timing};
use self::trajectory::TrajectorySection;
use self::tune::TuneSection;

/// The paper's scenario, as shipped in `crates/sim/scenarios/paper.toml`.
pub const PAPER_TOML: &str = include_str!("../../scenarios/paper.toml");

/// The faults-and-uncertainty scenario, as shipped in `crates/sim/scenarios/faults.toml`.
pub const FAULTS_TOML: &str = include_str!("../../scenarios/faults.toml");

/// A scenario file's contents. Every section and key is required unless documented optional.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// `[sim]`
    pub sim: SimSection,
    /// `[output]`: optional; how much of each run the logs keep.
    pub output: Option<OutputSection>,
    /// `[plant]`
    pub plant: PlantSection,
    /// `[reference_model]`
    pub reference_model: ReferenceModelSection,
    /// `[trajectory]`
    pub trajectory: TrajectorySection,
    /// `[dsac]`: present means "run DSAC".
    pub dsac: Option<DsacSection>,
    /// `[dmsac]`: present means "run DMSAC".
    pub dmsac: Option<DmsacSection>,
    /// `[fuzzy]`: present means "run the fuzzy controller".
    pub fuzzy: Option<FuzzySection>,
    /// `[sensor]`: optional, the board's encoders, velocity estimate, delay and bias
    /// (docs/sensors.md).
    pub sensor: Option<SensorSection>,
    /// `[actuator]`: optional, the board's motor drives (docs/sensors.md).
    pub actuator: Option<ActuatorSection>,
    /// `[faults]`: optional fault injection (see `scenarios/faults.toml`).
    pub faults: Option<FaultsSection>,
    /// `[campaign]`: optional Monte Carlo distributions for `sac-sim campaign`.
    pub campaign: Option<CampaignSection>,
    /// `[tune]`: optional, what `sac-sim tune` searches; a run ignores it.
    pub tune: Option<TuneSection>,
}

/// A parsed scenario with its source text (kept for error locations and the report).
#[derive(Clone, Debug)]
pub struct LoadedScenario {
    /// The parsed contents.
    pub scenario: Scenario,
    /// The file's name and text.
    pub source: Source,
    /// The stem of the file name (`paper` for the built-in scenario).
    pub stem: String,
    /// The file as it was read, when it was (the built-in scenario and parsed text have none):
    /// the files it names (`[plant] urdf`) are found beside it.
    pub path: Option<PathBuf>,
}

/// Everything a run needs, validated: the plant, the path, the controllers.
/// A scenario validated into what its runs need, for an arm `A` of N joints tracked along P
/// task axes (by default the paper's two-link arm).
#[derive(Clone, Debug)]
pub struct Prepared<A: SimArm<N, P> = TwoLinkArm<f64>, const N: usize = 2, const P: usize = 2> {
    /// The arm: the controllers' model, and the simulated plant unless `[faults]` changes it.
    pub arm: A,
    /// How the start configuration is found (the paper's elbow; a URDF robot's `q0`).
    pub start: A::Start,
    /// The desired path.
    pub path: TaskPath,
    /// The shape of the CSV rows (joints, task axes).
    pub layout: Layout,
    /// Controller and plant sample time \[s\].
    pub dt: f64,
    /// Steps of a run.
    pub steps: u32,
    /// The CSV logs keep every `every`-th step.
    pub every: u32,
    /// `[dsac]`, if present.
    pub dsac: Option<Dsac<f64, A, N, P>>,
    /// `[dmsac]`, if present.
    pub dmsac: Option<Dmsac<f64, A, N, P>>,
    /// `[fuzzy]`, if present.
    pub fuzzy: Option<Fuzzy<f64, A, N, P>>,
    /// `[faults]`, if present.
    pub faults: Option<FaultPlan<A, N>>,
    /// `[campaign]`, if present.
    pub campaign: Option<CampaignSpec>,
    /// What the run may suffer from but does not stop it (a path near a singularity), for the
    /// user to read before the results.
    pub warnings: Vec<String>,
    /// The simulated plant's joint terms (`[plant]` `damping`, `friction`, `armature`, the
    /// stops of a URDF robot's position limits); a fault plan carries its own copy.
    pub joints: JointTerms<f64, N>,
    /// Plant RK4 steps per sample (`[sim] plant_substeps`).
    pub substeps: u32,
    /// The actuator's per-joint torque limit, if any: the robot's effort limits and
    /// `[faults] torque_limit`, the smaller of each; the controllers' torque limit too.
    pub torque_limit: Option<[f64; N]>,
    /// The robot's velocity limits, if any (counted in the metrics, not enforced).
    pub velocity_limit: Option<[f64; N]>,
    /// The controller's board (`[sensor]`, `[actuator]`, `[sim] jitter_s`); a fault plan
    /// carries its own copy.
    pub board: BoardSpec<N>,
}

impl<A: SimArm<N, P>, const N: usize, const P: usize> Prepared<A, N, P> {
    /// The conditions of a run with the board but no `[faults]`: the nominal plant with its
    /// joint terms and torque limit, and the board's stages.
    pub fn board_plan(&self) -> FaultPlan<A, N> {
        let mut plan = FaultPlan::none(self.arm.clone());
        plan.joints = self.joints;
        plan.torque_limit = self.torque_limit;
        plan.board = self.board;
        plan
    }

    /// Rows each CSV log will hold.
    pub fn logged_rows(&self) -> u64 {
        u64::from(self.steps).div_ceil(u64::from(self.every.max(1)))
    }
}

impl LoadedScenario {
    /// The built-in paper scenario.
    pub fn paper() -> Self {
        match Self::parse("paper.toml", "paper", PAPER_TOML) {
            Ok(s) => s,
            // The shipped file is tested to parse; a broken build shows it at once.
            Err(e) => unreachable!("the built-in paper.toml is valid: {e}"),
        }
    }

    /// Reads and parses a scenario file (a regular file of at most 1 MiB, see [`Source::read`]).
    pub fn read(path: &Path) -> Result<Self, ScenarioError> {
        let source = Source::read(path)?;
        let stem = path
            .file_stem()
            .map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned());
        let mut loaded = Self::from_source(source, &stem)?;
        loaded.path = Some(path.to_path_buf());
        Ok(loaded)
    }

    /// The scenario's path for finding the files it names: as read, or (for parsed text) its
    /// name.
    pub fn location(&self) -> PathBuf {
        self.path
            .clone()
            .unwrap_or_else(|| PathBuf::from(&self.source.file))
    }

    /// Every file a run of this scenario reads: the scenario itself (when it was read from a
    /// file) and the robot file `[plant] urdf` names. An output directory must hold none of them.
    pub fn inputs(&self) -> Vec<PathBuf> {
        let mut files: Vec<PathBuf> = self.path.iter().cloned().collect();
        if self.path.is_some() {
            files.extend(self.scenario.plant.urdf_path(&self.location()));
        }
        files
    }

    /// Parses TOML text; unknown keys, missing keys, wrong types and arrays of the wrong length
    /// are errors with the line.
    pub fn parse(file: &str, stem: &str, text: &str) -> Result<Self, ScenarioError> {
        Self::from_source(
            Source {
                file: file.into(),
                text: text.into(),
            },
            stem,
        )
    }

    fn from_source(source: Source, stem: &str) -> Result<Self, ScenarioError> {
        let scenario: Scenario =
            toml::from_str(&source.text).map_err(|e| source.parse_error(&e))?;
        Ok(Self {
            scenario,
            source,
            stem: stem.into(),
            path: None,
        })
    }

    /// The file's name in messages.
    pub fn file(&self) -> &str {
        &self.source.file
    }

    /// The section of the controller named `name` (`dsac`, `dmsac`, `fuzzy`), if the file has it.
    pub fn section(&self, name: &str) -> Option<ControllerSection> {
        let s = &self.scenario;
        match name {
            "dsac" => s.dsac.map(ControllerSection::Dsac),
            "dmsac" => s.dmsac.map(ControllerSection::Dmsac),
            "fuzzy" => s.fuzzy.map(ControllerSection::Fuzzy),
            _ => None,
        }
    }

    /// `true` when the physics, path and timing are the paper's (controllers may be a subset),
    /// so the paper's reported numbers apply.
    pub fn is_paper(&self) -> bool {
        let paper = Self::paper().scenario;
        let s = &self.scenario;
        s.sim == paper.sim
            && s.output.is_none_or(|o| o.every.is_none_or(|k| k == 1))
            && s.plant == paper.plant
            && s.reference_model == paper.reference_model
            && s.trajectory == paper.trajectory
            && s.dsac.is_none_or(|d| Some(d) == paper.dsac)
            && s.dmsac.is_none_or(|d| Some(d) == paper.dmsac)
            && s.fuzzy.is_none_or(|d| Some(d) == paper.fuzzy)
            && s.faults.is_none()
            && s.sensor.is_none()
            && s.actuator.is_none()
    }

    /// Validates every value and builds the plant, the path and the controllers.
    pub fn prepare(&self) -> Result<Prepared, ScenarioError> {
        let src = &self.source;
        let s = &self.scenario;
        let timing = s.sim.validate(src, s.output.as_ref())?;
        let (arm, elbow) = s.plant.validate(src)?;
        let path = s.trajectory.validate(src, 2)?;
        s.trajectory.check_reach(src, &path, &arm)?;
        let q0 = arm
            .start(&path.start_point::<2>(), &elbow)
            .unwrap_or_default();
        let (side, faults, campaign) = self.plant_side(&arm, None, &path, &q0, &timing)?;
        self.assemble(
            timing,
            Parts {
                arm,
                start: elbow,
                path,
                layout: Layout::paper(),
                faults,
                campaign,
                warnings: Vec::new(),
                side,
            },
        )
    }

    /// What a scenario does to the simulated plant of `arm` started at `q0`: its joint terms
    /// ([`joints`](Self::joints)), its `[faults]` on that plant, and its `[campaign]` drawn around
    /// them.
    #[allow(clippy::type_complexity)]
    fn plant_side<A, const N: usize, const P: usize>(
        &self,
        arm: &A,
        specs: Option<&[crate::robot::urdf::JointSpec]>,
        path: &TaskPath,
        q0: &SVector<f64, N>,
        timing: &Timing,
    ) -> Result<(PlantSide<N>, Option<FaultPlan<A, N>>, Option<CampaignSpec>), ScenarioError>
    where
        A: faults::Faultable<N, P> + campaign::CampaignArm<N>,
    {
        let (src, s) = (&self.source, &self.scenario);
        let joints = self.joints(arm, specs, q0, timing)?;
        let board = board::validate(
            src,
            s.sensor.as_ref(),
            s.actuator.as_ref(),
            timing,
            arm.encoder_axes(),
        )?;
        let on_plant = |plan: FaultPlan<A, N>| {
            let mut plan = joints.onto(plan);
            plan.board = board;
            plan
        };
        let faults = s
            .faults
            .as_ref()
            .map(|f| f.validate(src, arm, path, timing.steps))
            .transpose()?
            .map(on_plant);
        let campaign = s
            .campaign
            .as_ref()
            .map(|c| {
                let base = on_plant(FaultPlan::none(arm.clone()));
                let step = PlantStep {
                    q0: *q0,
                    dt: timing.dt,
                    substeps: timing.substeps,
                    steps: timing.steps,
                };
                c.validate(src, faults.as_ref().unwrap_or(&base), &step)
            })
            .transpose()?;
        Ok((PlantSide { joints, board }, faults, campaign))
    }

    /// The joint terms of `[plant]` for `arm` (its URDF joints' `specs`, if any), the stops sized
    /// on its inertia at the start `q0` ([`joints::validate`]).
    fn joints<A: SimArm<N, P>, const N: usize, const P: usize>(
        &self,
        arm: &A,
        specs: Option<&[crate::robot::urdf::JointSpec]>,
        q0: &SVector<f64, N>,
        timing: &Timing,
    ) -> Result<joints::JointSetup<N>, ScenarioError> {
        let m = sac_plant::RigidBody::mass_matrix(arm, q0);
        let inertia = core::array::from_fn(|i| m.get((i, i)).copied().unwrap_or(0.0));
        joints::validate(
            &self.source,
            &self.scenario.plant,
            specs,
            (*q0).into(),
            inertia,
            timing,
        )
    }

    /// The prepared scenario of `parts`: the controllers of the scenario's sections built for
    /// its arm on the shared tracking frame (the reference model, and the limits of `[faults]`).
    fn assemble<A: SimArm<N, P>, const N: usize, const P: usize>(
        &self,
        timing: Timing,
        parts: Parts<A, N, P>,
    ) -> Result<Prepared<A, N, P>, ScenarioError> {
        let s = &self.scenario;
        // The plan's limit already holds the robot's effort limits ([`JointSetup::onto`]).
        let torque_limit = match &parts.faults {
            Some(f) => f.torque_limit,
            None => parts.side.joints.effort,
        };
        let context = self.tracking_context(timing.dt, torque_limit)?;
        let arm = parts.arm;
        Ok(Prepared {
            dsac: s
                .dsac
                .as_ref()
                .map(|d| d.build(&context, arm.clone()))
                .transpose()?,
            dmsac: s
                .dmsac
                .as_ref()
                .map(|d| d.build(&context, arm.clone()))
                .transpose()?,
            fuzzy: s
                .fuzzy
                .as_ref()
                .map(|d| d.build(&context, arm.clone()))
                .transpose()?,
            arm,
            start: parts.start,
            path: parts.path,
            // The applied torque is logged where something stands between controller and joint.
            layout: Layout {
                applied: torque_limit.is_some()
                    || parts.side.board.has_actuator_stage()
                    || parts
                        .faults
                        .as_ref()
                        .is_some_and(FaultPlan::has_actuator_stage),
                ..parts.layout
            },
            dt: timing.dt,
            steps: timing.steps,
            every: timing.every,
            faults: parts.faults,
            campaign: parts.campaign,
            warnings: parts.warnings,
            joints: parts.side.joints.terms,
            substeps: timing.substeps,
            torque_limit,
            velocity_limit: parts.side.joints.velocity,
            board: parts.side.board,
        })
    }

    /// What every controller of the scenario shares: the sample time `dt`, the reference model
    /// and the limits of `[faults]` (`torque_limit` is the fault plan's, per joint).
    pub fn tracking_context<const N: usize>(
        &self,
        dt: f64,
        torque_limit: Option<[f64; N]>,
    ) -> Result<TrackingContext<'_, N>, ScenarioError> {
        let s = &self.scenario;
        TrackingContext::new(
            &self.source,
            dt,
            &s.reference_model,
            s.faults.as_ref(),
            torque_limit,
        )
    }

    /// Validates every value and prepares whichever arm `[plant]` describes: the paper's
    /// two-link arm, or a URDF robot of 2 to 7 joints tracked along 2 or 3 task axes.
    pub fn prepare_any(&self) -> Result<AnyPrepared, ScenarioError> {
        self.prepare_any_with(&crate::source::read_robot_file)
    }

    /// [`prepare_any`](Self::prepare_any) with a URDF file read by `read`.
    pub fn prepare_any_with(&self, read: ReadFile) -> Result<AnyPrepared, ScenarioError> {
        if !self.scenario.plant.is_urdf() {
            return self.prepare().map(|p| AnyPrepared::Paper(Box::new(p)));
        }
        let src = &self.source;
        let s = &self.scenario;
        let plant = s.plant.validate_urdf_with(src, &self.location(), read)?;
        let chain = chains::prepare(self, &plant)?;
        Ok(AnyPrepared::Chain(chain))
    }

    /// Prepares a URDF robot of N joints tracked along P task axes.
    fn prepare_chain<const N: usize, const P: usize>(
        &self,
        plant: &UrdfPlant,
    ) -> Result<Prepared<ChainTask<f64, N, P>, N, P>, ScenarioError> {
        let src = &self.source;
        let s = &self.scenario;
        let timing = s.sim.validate(src, s.output.as_ref())?;
        let chain = plant
            .robot
            .chain::<N>(plant.gravity)
            .map_err(|e| plant::urdf_error(src, &plant.file.display().to_string(), e))?;
        let axes: [usize; P] = core::array::from_fn(|i| plant.axes.get(i).map_or(0, |a| a.index()));
        let arm = ChainTask::new(chain, axes).map_err(|e| src.error("plant", "task_axes", e))?;
        let path = s.trajectory.validate(src, P)?;
        // The start and the whole path, solved now so that a path the robot cannot follow is a
        // located error (the run solves the start again from this solution, which it returns as
        // it is).
        let seed = SVector::from_fn(|i, _| plant.q0.get(i).copied().unwrap_or(0.0));
        let axes_names: Vec<&str> = plant.axes.iter().map(|a| a.name()).collect();
        let robot = crate::source::shown(&plant.robot.name).into_owned();
        let found = reach::check(&arm, &path, s.trajectory.period, &seed).map_err(|e| {
            use reach::{ReachError, coordinates, direction_in_words};
            match e {
                ReachError::Immobile {
                    direction,
                    along_path,
                } => {
                    let dir = direction_in_words(&direction, &axes_names);
                    let wherever = if along_path {
                        "anywhere along the path (the task Jacobian is rank-deficient at every sampled point)".to_string()
                    } else {
                        format!(
                            "in any configuration (the task Jacobian is rank-deficient at all {} probed configurations)",
                            reach::PROBES + 1
                        )
                    };
                    src.error(
                        "plant",
                        "task_axes",
                        format!(
                            "robot `{robot}` cannot move its tip along {dir} {wherever}: track only axes it can move along"
                        ),
                    )
                }
                ReachError::Seed {
                    point,
                    residual,
                    solution,
                } => {
                    let q: Vec<String> = solution.iter().map(|v| format!("{v:.3}")).collect();
                    src.error(
                        "plant",
                        "q0",
                        format!(
                            "from this seed the solver does not put the tip on the path's start {} (it stops {residual:.3e} m away), but the start is within reach: a seed near a solution, e.g. q0 = [{}], starts there",
                            coordinates(&point),
                            q.join(", ")
                        ),
                    )
                }
                ReachError::Unreachable { t, point, residual } => {
                    let when = if t == 0.0 {
                        format!("the path's start {} (t = 0 s)", coordinates(&point))
                    } else {
                        format!(
                            "the path leaves the robot's reach at t = {t:.3} s, at {} (of {} points sampled a lap); that point",
                            coordinates(&point),
                            reach::SAMPLES
                        )
                    };
                    src.error(
                        "trajectory",
                        "center",
                        format!(
                            "{when} is out of reach of robot `{robot}`: its tip comes no nearer than {residual:.3e} m; move `center` or make the path smaller"
                        ),
                    )
                }
            }
        })?;
        let q0 = found.q0;
        let (side, faults, campaign) =
            self.plant_side(&arm, Some(&plant.robot.specs), &path, &q0, &timing)?;
        let warnings = found.warning().into_iter().collect();
        self.assemble(
            timing,
            Parts {
                arm,
                start: q0,
                path,
                layout: Layout {
                    joints: N,
                    axes: plant.axes.iter().map(|a| a.name()).collect(),
                    applied: false,
                },
                faults,
                campaign,
                warnings,
                side,
            },
        )
    }

    /// Refuses a run of `controllers` controllers whose CSV logs would exceed
    /// [`MAX_CSV_BYTES`], with the bound and the `[output] every` that would fit. The bound is
    /// the run's own layout at its worst ([`Layout::max_log_bytes`]: every number the longest
    /// the writer prints), so no accepted run writes more.
    pub fn check_output_size<A: SimArm<N, P>, const N: usize, const P: usize>(
        &self,
        prepared: &Prepared<A, N, P>,
        controllers: usize,
    ) -> Result<(), ScenarioError> {
        let layout = &prepared.layout;
        let bytes = layout
            .max_log_bytes(prepared.logged_rows())
            .saturating_mul(controllers as u64);
        if bytes <= MAX_CSV_BYTES {
            return Ok(());
        }
        let per_row = layout.max_row_bytes();
        let all_steps = u64::from(prepared.steps)
            .saturating_mul(controllers as u64)
            .saturating_mul(per_row);
        let every = all_steps.div_ceil(MAX_CSV_BYTES).max(2);
        let mut message = format!(
            "the CSV logs of {controllers} controller(s) could take up to {:.1} GB ({} rows each of {} columns, at most {per_row} bytes a row), more than the limit of {:.1} GB",
            bytes as f64 / 1e9,
            prepared.logged_rows(),
            layout.columns(),
            MAX_CSV_BYTES as f64 / 1e9
        );
        let _ = write!(
            message,
            "; keep every k-th step with `[output] every = {every}` (or more), or shorten the run"
        );
        let key = if self.scenario.output.and_then(|o| o.every).is_some() {
            ("output", "every")
        } else {
            ("sim", "duration")
        };
        Err(self.source.error(key.0, key.1, message))
    }
}

/// What [`LoadedScenario::assemble`] puts together with the controllers.
struct Parts<A: SimArm<N, P>, const N: usize, const P: usize> {
    arm: A,
    start: A::Start,
    path: TaskPath,
    layout: Layout,
    faults: Option<FaultPlan<A, N>>,
    campaign: Option<CampaignSpec>,
    warnings: Vec<String>,
    side: PlantSide<N>,
}

/// The simulated plant's side of a scenario that every run shares: its joint terms and its
/// board.
struct PlantSide<const N: usize> {
    joints: joints::JointSetup<N>,
    board: BoardSpec<N>,
}

/// A bound on a scenario value: `lo` to `hi` (each end open or closed) in `unit`.
#[derive(Clone, Copy, Debug)]
pub struct Bounds {
    lo: f64,
    lo_open: bool,
    hi: f64,
    unit: &'static str,
}

impl Bounds {
    /// (0, hi].
    pub const fn positive(hi: f64, unit: &'static str) -> Self {
        Self {
            lo: 0.0,
            lo_open: true,
            hi,
            unit,
        }
    }

    /// [0, hi].
    pub const fn non_negative(hi: f64, unit: &'static str) -> Self {
        Self::closed(0.0, hi, unit)
    }

    /// [lo, hi].
    pub const fn closed(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            lo_open: false,
            hi,
            unit,
        }
    }

    /// `true` when `x` is finite and inside (NaN is not).
    pub fn contains(&self, x: f64) -> bool {
        let above = if self.lo_open {
            x > self.lo
        } else {
            x >= self.lo
        };
        x.is_finite() && above && x <= self.hi
    }

    fn describe(&self) -> String {
        let open = if self.lo_open { "(" } else { "[" };
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!("{open}{}, {}]{unit}", number(self.lo), number(self.hi))
    }

    /// Checks every value of `key` in `[section]`; the error gives the bounds and the first value
    /// outside them.
    pub fn check(
        &self,
        src: &Source,
        section: &str,
        key: &str,
        values: &[f64],
    ) -> Result<(), ScenarioError> {
        match values.iter().enumerate().find(|(_, v)| !self.contains(**v)) {
            None => Ok(()),
            Some((i, &v)) => {
                let which = if values.len() > 1 {
                    format!("element {} is {}", i + 1, number_or_raw(v))
                } else {
                    format!("got {}", number_or_raw(v))
                };
                Err(src.error(
                    section,
                    key,
                    format!("must be finite and in {} ({which})", self.describe()),
                ))
            }
        }
    }
}

/// A bound as people write it: `0`, `1000`, `1e6`, `1e-7`.
fn number(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e4 || v.abs() < 1e-2 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// A value as the user wrote it (`nan`, `inf`, `1e308`).
fn number_or_raw(v: f64) -> String {
    if v.is_finite() {
        number(v)
    } else {
        format!("{v}")
    }
}

/// One value per joint of `[section] key` (`None` when the key is absent), each within
/// `bounds`; the error names the count or the first value out of bounds.
pub fn per_joint<const N: usize>(
    src: &Source,
    section: &str,
    key: &str,
    values: Option<crate::source::Upto<{ crate::log::MAX_JOINTS }>>,
    bounds: Bounds,
) -> Result<Option<[f64; N]>, ScenarioError> {
    let Some(v) = values else {
        return Ok(None);
    };
    let v = v.as_slice();
    if v.len() != N {
        return Err(src.error(
            section,
            key,
            format!("has {} values; this arm has {N} joints", v.len()),
        ));
    }
    bounds.check(src, section, key, v)?;
    Ok(Some(core::array::from_fn(|i| {
        v.get(i).copied().unwrap_or(0.0)
    })))
}

/// The error of a builder `ParamError` in `section`.
pub fn param_error(src: &Source, section: &str, e: ParamError) -> ScenarioError {
    src.error(section, e.field(), e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sac_adapt::{DmsacParams, DsacParams, FuzzyParams};

    #[test]
    fn the_shipped_paper_scenario_parses_and_is_the_paper() {
        let s = LoadedScenario::paper();
        assert!(s.is_paper());
        let p = s.prepare().unwrap();
        assert_eq!(p.steps, 60_001);
        assert_eq!(p.every, 1);
        assert_eq!(p.dsac.unwrap().params(), &DsacParams::paper());
        assert_eq!(p.dmsac.unwrap().params(), &DmsacParams::paper());
        assert_eq!(p.fuzzy.unwrap().params(), &FuzzyParams::paper());
    }

    #[test]
    fn the_shipped_faults_scenario_sets_every_fault() {
        let s = LoadedScenario::parse("faults.toml", "faults", FAULTS_TOML).unwrap();
        assert!(!s.is_paper());
        let p = s.prepare().unwrap();
        let f = p.faults.unwrap();
        assert_eq!(f.seed, 7);
        assert!(f.noise_std.iter().all(|&v| v > 0.0));
        assert_eq!((f.dropouts.len(), f.nan_bursts.len()), (1, 1));
        assert_eq!(
            (f.payload_mass, f.payload_time, f.delay_steps),
            (1.0, 30.0, 1)
        );
        assert_eq!(f.plant.params().mass, [1.6, 1.4]);
        assert_eq!(
            p.arm.params().mass,
            [1.5075, 1.5075],
            "the controllers keep [plant]"
        );
        assert_eq!(f.torque_limit, Some([1000.0, 200.0]));
        assert_eq!(
            p.dsac.unwrap().params().tracking.limits.torque,
            [1000.0, 200.0]
        );
        assert_eq!(
            p.fuzzy.unwrap().params().tracking.limits.torque,
            [1000.0, 200.0]
        );
        let c = p.campaign.unwrap();
        assert_eq!(c.mass_scale, Some([0.7, 1.3]));
        assert_eq!(c.payload_mass, Some([0.0, 2.0]));
        assert_eq!(c.bound_m, 1.0);
    }

    #[test]
    fn bounds_describe_themselves_and_reject_nan() {
        let b = Bounds::positive(1e6, "kg");
        assert_eq!(b.describe(), "(0, 1e6] kg");
        assert!(b.contains(1e6) && !b.contains(0.0) && !b.contains(f64::NAN));
        assert!(!b.contains(1e308));
        assert_eq!(Bounds::closed(1e-7, 1.0, "s").describe(), "[1e-7, 1] s");
    }
}
