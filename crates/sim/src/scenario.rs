//! Scenario files: the TOML schema, parsing with errors that name the key and the line, and
//! validation into the objects a run needs.

use std::fmt;
use std::path::Path;

use nalgebra::Vector2;
use sac_adapt::{Dmsac, DmsacParams, Dsac, DsacParams, Evaluation, Fuzzy, FuzzyParams, Limits};
use sac_plant::{ArmParams, Elbow, ParamError, TwoLinkArm};
use sac_scenario::{Corner, Direction, SquarePath};
use serde::Deserialize;

use crate::campaign::{CampaignSpec, DEFAULT_BOUND_M};
use crate::faults::FaultPlan;

/// The paper's scenario, as shipped in `crates/sim/scenarios/paper.toml`.
pub const PAPER_TOML: &str = include_str!("../scenarios/paper.toml");

/// The faults-and-uncertainty scenario, as shipped in `crates/sim/scenarios/faults.toml`.
pub const FAULTS_TOML: &str = include_str!("../scenarios/faults.toml");

/// A scenario file's contents. Every section and key is required unless documented optional.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// `[sim]`
    pub sim: SimSection,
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
    /// `[faults]`: optional fault injection (see `scenarios/faults.toml`).
    pub faults: Option<FaultsSection>,
    /// `[campaign]`: optional Monte Carlo distributions for `sac-sim campaign`.
    pub campaign: Option<CampaignSection>,
}

/// `[faults]`: every key optional; absent means "no such fault". Documented key by key in
/// `crates/sim/scenarios/faults.toml`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FaultsSection {
    /// Seed of the measurement noise (default 0).
    pub seed: Option<u64>,
    /// Noise standard deviations of q1, q2 \[rad\], q̇1, q̇2 \[rad/s\].
    pub noise_std: Option<[f64; 4]>,
    /// `[start, end)` intervals \[s\] in which the measurement is frozen.
    pub dropouts: Option<Vec<[f64; 2]>>,
    /// `[start, end)` intervals \[s\] in which the measurement is NaN.
    pub nan_bursts: Option<Vec<[f64; 2]>>,
    /// Point mass at the tip \[kg\].
    pub payload_mass: Option<f64>,
    /// When the payload is picked up \[s\] (default 0).
    pub payload_time: Option<f64>,
    /// Constant joint torque disturbance \[N·m\].
    pub disturbance_constant: Option<[f64; 2]>,
    /// Sinusoidal joint torque disturbance amplitude \[N·m\].
    pub disturbance_amplitude: Option<[f64; 2]>,
    /// Its frequency \[Hz\].
    pub disturbance_frequency: Option<[f64; 2]>,
    /// Actuator delay in samples.
    pub delay_steps: Option<u32>,
    /// Per-joint torque limit \[N·m\]: the controllers' `limits.torque` and the actuator's clamp.
    pub torque_limit: Option<[f64; 2]>,
    /// Bound on every adaptive gain element (P and I parts, and the fuzzy h_i φ_i): the
    /// controllers' `limits.gain` (> 0; default unbounded).
    pub gain_limit: Option<f64>,
    /// `[faults.plant]`: the simulated plant's parameters where they differ from `[plant]`.
    pub plant: Option<FaultsPlantSection>,
}

/// `[faults.plant]`: overrides of `[plant]` for the simulated arm only (the controllers keep
/// `[plant]`). Every key optional.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FaultsPlantSection {
    /// Link masses \[kg\].
    pub mass: Option<[f64; 2]>,
    /// Link lengths \[m\].
    pub length: Option<[f64; 2]>,
    /// Joint-to-centre-of-mass distances \[m\].
    pub com: Option<[f64; 2]>,
    /// Link inertias about their centres of mass \[kg m²\].
    pub inertia: Option<[f64; 2]>,
}

/// `[campaign]`: the distributions a Monte Carlo campaign draws each run from. Every range is
/// `[low, high]`, drawn uniformly; an absent key does not vary.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CampaignSection {
    /// A run stayed bounded when its state stayed finite and max |p − p_d| ≤ `bound_m` (default 1 m).
    pub bound_m: Option<f64>,
    /// Factor on each link's mass (drawn per link).
    pub mass_scale: Option<[f64; 2]>,
    /// Factor on each link's centre-of-mass distance (drawn per link).
    pub com_scale: Option<[f64; 2]>,
    /// Factor on each link's inertia (drawn per link); default: the link's mass factor.
    pub inertia_scale: Option<[f64; 2]>,
    /// Payload mass \[kg\] (replaces `[faults] payload_mass`).
    pub payload_mass: Option<[f64; 2]>,
    /// Payload time \[s\] (replaces `[faults] payload_time`).
    pub payload_time: Option<[f64; 2]>,
    /// Factor on all four `[faults] noise_std`.
    pub noise_scale: Option<[f64; 2]>,
}

/// `[sim]`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimSection {
    /// Controller sample time and plant RK4 step \[s\].
    pub dt: f64,
    /// Simulated time \[s\].
    pub duration: f64,
}

/// The elbow sign, as the file spells it.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ElbowName {
    /// q2 ≥ 0.
    Positive,
    /// q2 ≤ 0.
    Negative,
}

/// `[plant]`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantSection {
    /// Link masses \[kg\].
    pub mass: [f64; 2],
    /// Link lengths \[m\].
    pub length: [f64; 2],
    /// Joint-to-centre-of-mass distances \[m\].
    pub com: [f64; 2],
    /// Optional link inertias \[kg m²\]; default m l² / 12.
    pub inertia: Option<[f64; 2]>,
    /// The elbow sign at the start.
    pub elbow: ElbowName,
}

/// `[reference_model]`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReferenceModelSection {
    /// Natural frequency \[rad/s\].
    pub omega_n: f64,
    /// Damping ratio.
    pub zeta: f64,
}

/// The path shapes the harness knows.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Shape {
    /// A square tracked at constant speed.
    Square,
}

/// The direction round the path, as the file spells it.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum DirectionName {
    /// Counter-clockwise.
    Ccw,
    /// Clockwise.
    Cw,
}

/// The start corner, as the file spells it.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum CornerName {
    /// (+x, −y)
    LowerRight,
    /// (+x, +y)
    UpperRight,
    /// (−x, +y)
    UpperLeft,
    /// (−x, −y)
    LowerLeft,
}

/// `[trajectory]`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySection {
    /// The path's shape.
    pub shape: Shape,
    /// Side length \[m\].
    pub side: f64,
    /// Centre \[m\].
    pub center: [f64; 2],
    /// One lap \[s\].
    pub period: f64,
    /// Direction round the square.
    pub direction: DirectionName,
    /// Where the path (and the arm) starts.
    pub start_corner: CornerName,
    /// Optional number of laps (default 1); then the path rests on the start corner.
    pub laps: Option<u32>,
}

/// `[dsac]`: the diagonals of SPEC §5's matrices.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct DsacSection {
    pub gamma_pe: [f64; 4],
    pub gamma_ie: [f64; 4],
    pub sigma_e: [f64; 4],
    pub gamma_px: [f64; 4],
    pub gamma_ix: [f64; 4],
    pub sigma_x: [f64; 4],
    pub gamma_pu: [f64; 4],
    pub gamma_iu: [f64; 4],
    pub sigma_u: [f64; 4],
}

/// `[dmsac]`: the diagonals of SPEC §6 case 1's matrices.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct DmsacSection {
    pub gamma_pe: [f64; 4],
    pub gamma_ie: [f64; 4],
    pub sigma_e: [f64; 4],
}

/// How the fuzzy systems are evaluated, as the file spells it.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum EvaluationName {
    /// The centroid computed by quadrature.
    Exact,
    /// The interpolated table (the firmware's choice).
    #[default]
    Table,
}

/// `[fuzzy]`: the paper's case 2 (eq. 30).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FuzzySection {
    /// Half widths of the input universes (m, m, m/s, m/s): g_i = 1 / input_range_i.
    pub input_range: [f64; 4],
    /// The output scaling gains h_i.
    pub output_scale: [f64; 4],
    /// Optional: "exact" or "table" (default).
    pub evaluation: Option<EvaluationName>,
}

/// A scenario that could not be read, parsed or validated. The message names the file, the
/// key and (where the key is in the file) the line.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioError {
    /// The scenario's name (its path, or `paper.toml` for the built-in one).
    pub file: String,
    /// The 1-based line of the offending key, when known.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "scenario {}, line {l}: {}", self.file, self.message),
            None => write!(f, "scenario {}: {}", self.file, self.message),
        }
    }
}

impl std::error::Error for ScenarioError {}

/// A parsed scenario with its source text (kept for error locations and the report).
#[derive(Clone, Debug)]
pub struct LoadedScenario {
    /// The parsed contents.
    pub scenario: Scenario,
    /// The file's name for messages, and its stem for the default output directory.
    pub file: String,
    /// The stem of the file name (`paper` for the built-in scenario).
    pub stem: String,
    /// The TOML text.
    pub source: String,
}

/// Everything a run needs, validated: the plant, the path, the controllers.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The simulated arm (the controllers use the same kinematics).
    pub arm: TwoLinkArm<f64>,
    /// The elbow sign.
    pub elbow: Elbow,
    /// The desired path.
    pub path: SquarePath<f64>,
    /// Sample time \[s\].
    pub dt: f64,
    /// Steps in a run: round(duration / dt) + 1.
    pub steps: u32,
    /// DSAC, if the scenario has `[dsac]`.
    pub dsac: Option<Dsac<f64, TwoLinkArm<f64>>>,
    /// DMSAC, if the scenario has `[dmsac]`.
    pub dmsac: Option<Dmsac<f64, TwoLinkArm<f64>>>,
    /// The fuzzy controller, if the scenario has `[fuzzy]`.
    pub fuzzy: Option<Fuzzy<f64, TwoLinkArm<f64>>>,
    /// The faults to inject, if the scenario has `[faults]`.
    pub faults: Option<FaultPlan>,
    /// The campaign's distributions, if the scenario has `[campaign]`.
    pub campaign: Option<CampaignSpec>,
}

impl LoadedScenario {
    /// The built-in paper scenario.
    pub fn paper() -> Self {
        // The shipped file is tested to parse.
        Self::parse("paper.toml", "paper", PAPER_TOML)
            .unwrap_or_else(|e| unreachable!("the built-in paper.toml is valid: {e}"))
    }

    /// Reads and parses a scenario file.
    pub fn read(path: &Path) -> Result<Self, ScenarioError> {
        let file = path.display().to_string();
        let source = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            file: file.clone(),
            line: None,
            message: format!("cannot read the file: {e}"),
        })?;
        let stem = path
            .file_stem()
            .map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned());
        Self::parse(&file, &stem, &source)
    }

    /// Parses TOML text; unknown keys, missing keys and wrong types are errors with the line.
    pub fn parse(file: &str, stem: &str, source: &str) -> Result<Self, ScenarioError> {
        let scenario: Scenario = toml::from_str(source).map_err(|e| {
            let line = e.span().map(|s| line_of(source, s.start));
            let message = e.message().trim();
            let message = match line.and_then(|l| key_at(source, l)) {
                Some(key) if !message.contains(&key) => format!("{key}: {message}"),
                _ => message.to_string(),
            };
            ScenarioError {
                file: file.into(),
                line,
                message,
            }
        })?;
        Ok(Self {
            scenario,
            file: file.into(),
            stem: stem.into(),
            source: source.into(),
        })
    }

    /// `true` when the physics, path and timing are the paper's (controllers may be a subset),
    /// so the paper's reported numbers apply.
    pub fn is_paper(&self) -> bool {
        let paper = Self::paper().scenario;
        let s = &self.scenario;
        s.sim == paper.sim
            && s.plant == paper.plant
            && s.reference_model == paper.reference_model
            && s.trajectory == paper.trajectory
            && s.dsac.is_none_or(|d| Some(d) == paper.dsac)
            && s.dmsac.is_none_or(|d| Some(d) == paper.dmsac)
            && s.fuzzy.is_none_or(|d| Some(d) == paper.fuzzy)
            && s.faults.is_none()
    }

    fn error(&self, section: &str, key: &str, message: String) -> ScenarioError {
        ScenarioError {
            file: self.file.clone(),
            line: locate(&self.source, section, key),
            message: format!("[{section}] {key}: {message}"),
        }
    }

    fn param_error(&self, section: &str, e: ParamError) -> ScenarioError {
        self.error(section, e.field(), e.to_string())
    }

    /// Validates every value and builds the plant, the path and the controllers.
    pub fn prepare(&self) -> Result<Prepared, ScenarioError> {
        let s = &self.scenario;
        let dt = s.sim.dt;
        if !dt.is_finite() || dt <= 0.0 {
            return Err(self.error(
                "sim",
                "dt",
                format!("must be a finite number > 0 (got {dt})"),
            ));
        }
        let duration = s.sim.duration;
        if !duration.is_finite() || duration <= 0.0 {
            return Err(self.error(
                "sim",
                "duration",
                format!("must be a finite number > 0 (got {duration})"),
            ));
        }
        let steps = (duration / dt).round() + 1.0;
        if steps > 1e8 {
            return Err(self.error(
                "sim",
                "duration",
                format!(
                    "duration / dt = {steps:.3e} steps is more than the harness's limit of 1e8"
                ),
            ));
        }
        let arm = TwoLinkArm::new(ArmParams {
            mass: s.plant.mass,
            length: s.plant.length,
            com: s.plant.com,
            inertia: s.plant.inertia,
        })
        .map_err(|e| self.param_error("plant", e))?;
        let elbow = match s.plant.elbow {
            ElbowName::Positive => Elbow::Positive,
            ElbowName::Negative => Elbow::Negative,
        };
        let t = &s.trajectory;
        let direction = match t.direction {
            DirectionName::Ccw => Direction::Ccw,
            DirectionName::Cw => Direction::Cw,
        };
        let start = match t.start_corner {
            CornerName::LowerRight => Corner::LowerRight,
            CornerName::UpperRight => Corner::UpperRight,
            CornerName::UpperLeft => Corner::UpperLeft,
            CornerName::LowerLeft => Corner::LowerLeft,
        };
        let path = SquarePath::new(
            t.center,
            t.side,
            t.period,
            direction,
            start,
            t.laps.unwrap_or(1),
        )
        .map_err(|e| self.param_error("trajectory", e))?;
        self.check_reachable(&arm, &path)
            .map_err(|m| self.error("trajectory", m.0, m.1))?;
        let faults = s
            .faults
            .as_ref()
            .map(|f| self.prepare_faults(f, &arm, &path, steps as u32))
            .transpose()?;
        let limits = Limits {
            torque: faults
                .as_ref()
                .and_then(|f| f.torque_limit)
                .unwrap_or(Limits::none().torque),
            gain: s
                .faults
                .as_ref()
                .and_then(|f| f.gain_limit)
                .unwrap_or(f64::INFINITY),
        };
        let campaign = s
            .campaign
            .map(|c| {
                let base = faults.as_ref().map_or(*arm.params(), |f| *f.plant.params());
                self.prepare_campaign(&c, &base)
            })
            .transpose()?;
        let with_model = |section: &str, e: ParamError| {
            // dt, omega_n and zeta live in [sim] and [reference_model], the torque limit in
            // [faults], not in the controller's section.
            match e.field() {
                "dt" => self.param_error("sim", e),
                "omega_n" | "zeta" => self.param_error("reference_model", e),
                "torque_limit" | "gain_limit" => self.param_error("faults", e),
                _ => self.param_error(section, e),
            }
        };
        let rm = s.reference_model;
        let dsac = s
            .dsac
            .map(|d| {
                DsacParams {
                    dt,
                    omega_n: rm.omega_n,
                    zeta: rm.zeta,
                    gamma_pe: d.gamma_pe,
                    gamma_ie: d.gamma_ie,
                    sigma_e: d.sigma_e,
                    gamma_px: d.gamma_px,
                    gamma_ix: d.gamma_ix,
                    sigma_x: d.sigma_x,
                    gamma_pu: d.gamma_pu,
                    gamma_iu: d.gamma_iu,
                    sigma_u: d.sigma_u,
                    limits,
                }
                .build(arm)
                .map_err(|e| with_model("dsac", e))
            })
            .transpose()?;
        let dmsac = s
            .dmsac
            .map(|d| {
                DmsacParams {
                    dt,
                    omega_n: rm.omega_n,
                    zeta: rm.zeta,
                    gamma_pe: d.gamma_pe,
                    gamma_ie: d.gamma_ie,
                    sigma_e: d.sigma_e,
                    limits,
                }
                .build(arm)
                .map_err(|e| with_model("dmsac", e))
            })
            .transpose()?;
        let fuzzy = s
            .fuzzy
            .map(|f| {
                FuzzyParams {
                    dt,
                    omega_n: rm.omega_n,
                    zeta: rm.zeta,
                    input_range: f.input_range,
                    output_scale: f.output_scale,
                    evaluation: match f.evaluation.unwrap_or_default() {
                        EvaluationName::Exact => Evaluation::Exact,
                        EvaluationName::Table => Evaluation::Table,
                    },
                    limits,
                }
                .build(arm)
                .map_err(|e| with_model("fuzzy", e))
            })
            .transpose()?;
        Ok(Prepared {
            arm,
            elbow,
            path,
            dt,
            steps: steps as u32,
            dsac,
            dmsac,
            fuzzy,
            faults,
            campaign,
        })
    }

    /// `[faults]` validated into a plan: every value finite and in range, the simulated plant a
    /// valid arm that reaches the path, with and without the payload.
    fn prepare_faults(
        &self,
        f: &FaultsSection,
        arm: &TwoLinkArm<f64>,
        path: &SquarePath<f64>,
        steps: u32,
    ) -> Result<FaultPlan, ScenarioError> {
        let sec = "faults";
        let each = |key: &str, v: &[f64], ok: fn(f64) -> bool, what: &str| match v
            .iter()
            .find(|x| !ok(**x))
        {
            Some(bad) => Err(self.error(sec, key, format!("must be {what} (got {bad})"))),
            None => Ok(()),
        };
        let non_negative = |x: f64| x.is_finite() && x >= 0.0;
        let mut plan = FaultPlan::none(*arm);
        plan.seed = f.seed.unwrap_or(0);
        if let Some(n) = f.noise_std {
            each("noise_std", &n, non_negative, "finite numbers ≥ 0")?;
            plan.noise_std = n;
        }
        for (key, intervals, target) in [
            ("dropouts", &f.dropouts, &mut plan.dropouts),
            ("nan_bursts", &f.nan_bursts, &mut plan.nan_bursts),
        ] {
            for (k, &[a, b]) in intervals.iter().flatten().enumerate() {
                if !(non_negative(a) && non_negative(b) && a <= b) {
                    return Err(self.error(
                        sec,
                        key,
                        format!(
                            "interval {} is [{a}, {b}]: it must be [start, end] in seconds with 0 ≤ start ≤ end, both finite",
                            k + 1
                        ),
                    ));
                }
                target.push([a, b]);
            }
        }
        let payload_mass = f.payload_mass.unwrap_or(0.0);
        each(
            "payload_mass",
            &[payload_mass],
            non_negative,
            "a finite number ≥ 0 [kg]",
        )?;
        let payload_time = f.payload_time.unwrap_or(0.0);
        each(
            "payload_time",
            &[payload_time],
            non_negative,
            "a finite number ≥ 0 [s]",
        )?;
        if let Some(d) = f.disturbance_constant {
            each(
                "disturbance_constant",
                &d,
                f64::is_finite,
                "finite numbers [N·m]",
            )?;
            plan.disturbance_constant = d;
        }
        if let Some(d) = f.disturbance_amplitude {
            each(
                "disturbance_amplitude",
                &d,
                f64::is_finite,
                "finite numbers [N·m]",
            )?;
            plan.disturbance_amplitude = d;
        }
        if let Some(d) = f.disturbance_frequency {
            each(
                "disturbance_frequency",
                &d,
                non_negative,
                "finite numbers ≥ 0 [Hz]",
            )?;
            plan.disturbance_frequency = d;
        }
        if let Some(d) = f.delay_steps {
            if d > steps {
                return Err(self.error(
                    sec,
                    "delay_steps",
                    format!("{d} samples is longer than the run ({steps} steps)"),
                ));
            }
            plan.delay_steps = d;
        }
        if let Some(l) = f.torque_limit {
            each(
                "torque_limit",
                &l,
                |x| x.is_finite() && x > 0.0,
                "finite numbers > 0 [N·m]",
            )?;
            plan.torque_limit = Some(l);
        }
        let nominal = arm.params();
        let o = f.plant.unwrap_or(FaultsPlantSection {
            mass: None,
            length: None,
            com: None,
            inertia: None,
        });
        let simulated = ArmParams {
            mass: o.mass.unwrap_or(nominal.mass),
            length: o.length.unwrap_or(nominal.length),
            com: o.com.unwrap_or(nominal.com),
            inertia: o.inertia.or(nominal.inertia),
        };
        let plan = plan
            .with_plant(simulated, payload_mass, payload_time)
            .map_err(|e| self.param_error("faults.plant", e))?;
        self.check_reachable(&plan.plant, path).map_err(|(_, m)| {
            self.error(
                "faults.plant",
                "length",
                format!("the simulated arm cannot follow the path: {m}"),
            )
        })?;
        Ok(plan)
    }

    /// `[campaign]` validated: every range `[low, high]` finite with low ≤ high and within what
    /// keeps every drawn arm valid (`base`: the simulated plant's parameters).
    fn prepare_campaign(
        &self,
        c: &CampaignSection,
        base: &ArmParams<f64>,
    ) -> Result<CampaignSpec, ScenarioError> {
        let sec = "campaign";
        let bound_m = c.bound_m.unwrap_or(DEFAULT_BOUND_M);
        if !(bound_m.is_finite() && bound_m > 0.0) {
            return Err(self.error(
                sec,
                "bound_m",
                format!("must be a finite number > 0 [m] (got {bound_m})"),
            ));
        }
        let range = |key: &str, r: Option<[f64; 2]>, strict: bool| match r {
            None => Ok(None),
            Some([lo, hi]) => {
                let lo_ok = if strict { lo > 0.0 } else { lo >= 0.0 };
                if lo.is_finite() && hi.is_finite() && lo_ok && lo <= hi {
                    Ok(Some([lo, hi]))
                } else {
                    let low = if strict { "0 < low" } else { "0 ≤ low" };
                    Err(self.error(
                        sec,
                        key,
                        format!("must be a range [low, high] with {low} ≤ high, both finite (got [{lo}, {hi}])"),
                    ))
                }
            }
        };
        let com_scale = range("com_scale", c.com_scale, false)?;
        if let Some([_, hi]) = com_scale {
            for (i, (com, l)) in base.com.into_iter().zip(base.length).enumerate() {
                let com = com * hi;
                if com > l {
                    return Err(self.error(
                        sec,
                        "com_scale",
                        format!(
                            "a factor of {hi} puts link {}'s centre of mass at {com:.3} m, beyond its length of {l:.3} m",
                            i + 1
                        ),
                    ));
                }
            }
        }
        Ok(CampaignSpec {
            bound_m,
            mass_scale: range("mass_scale", c.mass_scale, true)?,
            com_scale,
            inertia_scale: range("inertia_scale", c.inertia_scale, false)?,
            payload_mass: range("payload_mass", c.payload_mass, false)?,
            payload_time: range("payload_time", c.payload_time, false)?,
            noise_scale: range("noise_scale", c.noise_scale, false)?,
        })
    }

    /// Every point of the square must be reachable: the corners are its farthest points from the
    /// shoulder, and its sides' nearest points must lie outside the inner radius |l1 − l2|.
    fn check_reachable(
        &self,
        arm: &TwoLinkArm<f64>,
        path: &SquarePath<f64>,
    ) -> Result<(), (&'static str, String)> {
        let [l1, l2] = arm.params().length;
        let (min_reach, max_reach) = ((l1 - l2).abs(), l1 + l2);
        for k in 0..4 {
            let c = path.corner(k);
            if c.norm() > max_reach {
                return Err((
                    "side",
                    format!(
                        "corner ({:.3}, {:.3}) m is {:.3} m from the shoulder, beyond the arm's reach of {max_reach:.3} m",
                        c.x,
                        c.y,
                        c.norm()
                    ),
                ));
            }
            let d = distance_to_segment(&c, &path.corner(k + 1));
            if d < min_reach {
                return Err((
                    "center",
                    format!(
                        "the path passes {d:.3} m from the shoulder, inside the arm's inner reach of {min_reach:.3} m"
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Distance from the origin to the segment a–b.
fn distance_to_segment(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 {
        (-a.dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t).norm()
}

/// The 1-based line of byte offset `offset`.
fn line_of(source: &str, offset: usize) -> usize {
    source.get(..offset).map_or(0, |s| s.matches('\n').count()) + 1
}

/// `[section] key` for a `key = value` on 1-based line `line`.
fn key_at(source: &str, line: usize) -> Option<String> {
    let text = source.lines().nth(line.checked_sub(1)?)?;
    let (key, _) = text.split_once('=')?;
    let section = source
        .lines()
        .take(line)
        .filter_map(|l| {
            l.split('#')
                .next()?
                .trim()
                .strip_prefix('[')?
                .strip_suffix(']')
                .map(str::to_string)
        })
        .last();
    let key = key.trim();
    Some(match section {
        Some(s) => format!("[{}] {key}", s.trim()),
        None => key.to_string(),
    })
}

/// The line on which `key` is set inside `[section]`, if it is written there.
fn locate(source: &str, section: &str, key: &str) -> Option<usize> {
    let mut in_section = false;
    for (i, line) in source.lines().enumerate() {
        let l = line.trim();
        if l.starts_with('[') {
            let header = l.split('#').next().unwrap_or_default().trim();
            in_section = header.trim_start_matches('[').trim_end_matches(']').trim() == section;
            continue;
        }
        if in_section && l.split('=').next().is_some_and(|k| k.trim() == key) && l.contains('=') {
            return Some(i + 1);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_paper_scenario_parses_and_is_the_paper() {
        let s = LoadedScenario::paper();
        assert!(s.is_paper());
        let p = s.prepare().unwrap();
        assert_eq!(p.steps, 60_001);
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
        assert_eq!(p.dsac.unwrap().params().limits.torque, [1000.0, 200.0]);
        assert_eq!(p.fuzzy.unwrap().params().limits.torque, [1000.0, 200.0]);
        let c = p.campaign.unwrap();
        assert_eq!(c.mass_scale, Some([0.7, 1.3]));
        assert_eq!(c.payload_mass, Some([0.0, 2.0]));
        assert_eq!(c.bound_m, 1.0);
    }

    #[test]
    fn locate_finds_keys_in_their_section() {
        let src = "[a]\nx = 1\n[b] # comment\ny = 2\nx = 3\n";
        assert_eq!(locate(src, "a", "x"), Some(2));
        assert_eq!(locate(src, "b", "x"), Some(5));
        assert_eq!(locate(src, "b", "z"), None);
        assert_eq!(line_of(src, 0), 1);
        assert_eq!(line_of(src, 4), 2);
    }
}
