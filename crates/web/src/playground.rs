//! The playground's model, free of the browser: the scenarios and robots it embeds, the controls
//! a scenario offers (a slider per gain, ω_n, ζ and dt; a switch per kind of fault), the
//! scenario text those controls describe, and its runs.
//!
//! Every change goes through the scenario file: the controls edit the loaded text in place
//! ([`ScenarioEdit`]) and the edited text is parsed, validated and run like any file given to
//! `sac-sim` — so the page's numbers are the command line's for the TOML it offers for download,
//! and a value out of bounds is the command line's located error.

use std::collections::BTreeMap;
use std::path::Path;

use sac_sim::log::{CsvRows, Layout};
use sac_sim::path::TaskPath;
use sac_sim::run::{ControllerName, Run, metrics_json};
use sac_sim::scenario::any::View;
use sac_sim::scenario::edit::{FAULT_SWITCHES, ScenarioEdit};
use sac_sim::scenario::{
    AnyPrepared, DynPrepared, FAULTS_TOML, LoadedScenario, Scenario, ScenarioError, Source,
};
use serde::{Deserialize, Serialize};

/// The shipped scenarios, by stem, the paper's first.
pub const SCENARIOS: [(&str, &str); 8] = [
    ("paper", include_str!("../../sim/scenarios/paper.toml")),
    ("faults", include_str!("../../sim/scenarios/faults.toml")),
    ("planar3", include_str!("../../sim/scenarios/planar3.toml")),
    ("puma560", include_str!("../../sim/scenarios/puma560.toml")),
    (
        "puma560-circle",
        include_str!("../../sim/scenarios/puma560-circle.toml"),
    ),
    ("panda", include_str!("../../sim/scenarios/panda.toml")),
    (
        "tune-dmsac",
        include_str!("../../sim/scenarios/tune-dmsac.toml"),
    ),
    (
        "tune-fuzzy",
        include_str!("../../sim/scenarios/tune-fuzzy.toml"),
    ),
];

/// The shipped robots, by file name: what a scenario's `[plant] urdf` may name here.
pub const ROBOTS: [(&str, &str); 3] = [
    ("panda.urdf", include_str!("../../sim/robots/panda.urdf")),
    (
        "planar3.urdf",
        include_str!("../../sim/robots/planar3.urdf"),
    ),
    (
        "puma560.urdf",
        include_str!("../../sim/robots/puma560.urdf"),
    ),
];

/// Rows each run keeps for the figures and the animation (every 5th step of the paper's 60 001).
pub const FIGURE_ROWS: usize = 12_001;

/// A URDF file by name among [`ROBOTS`] (the browser has no files).
pub fn read_robot(path: &Path) -> Result<Source, ScenarioError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    match ROBOTS.iter().find(|(file, _)| *file == name) {
        Some((file, text)) => Ok(Source {
            file: (*file).into(),
            text: (*text).into(),
        }),
        None => Err(ScenarioError {
            kind: sac_sim::source::FileKind::Robot,
            file: path.display().to_string(),
            line: None,
            key: None,
            message: format!(
                "the playground has only the shipped robots ({}); run other URDF files with `cargo xtask sim`",
                ROBOTS.map(|(f, _)| f).join(", ")
            ),
        }),
    }
}

/// A slider: a factor, on a logarithmic scale, on one key's values as the loaded file has them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Slider {
    /// `table.key`, e.g. `dsac.gamma_pe` or `reference_model.omega_n`.
    pub id: String,
    /// The heading it is shown under (`DSAC`, `reference model`, `simulation`).
    pub group: String,
    /// The key.
    pub key: String,
    /// The lowest and highest factor.
    pub min: f64,
    /// See `min`.
    pub max: f64,
    /// The values at factor 1.
    pub base: Vec<f64>,
}

/// A fault switch: one kind of `[faults]` fault on or off.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Switch {
    /// Its name ([`FAULT_SWITCHES`]).
    pub name: &'static str,
    /// On in the loaded file.
    pub on: bool,
}

/// What a loaded scenario offers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Controls {
    /// The sliders: each controller's gains, then ω_n, ζ and dt.
    pub sliders: Vec<Slider>,
    /// The fault switches that apply (those the file has, and those the shipped `faults.toml`'s
    /// values fit).
    pub switches: Vec<Switch>,
}

/// The controls' state: a factor per slider (1 where absent), each switch on or off (as loaded
/// where absent).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// Slider id → factor.
    #[serde(default)]
    pub factors: BTreeMap<String, f64>,
    /// Switch name → on.
    #[serde(default)]
    pub faults: BTreeMap<String, bool>,
}

/// Why a run could not be shown: the text of the error and, for a scenario error, its line.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Failure {
    /// The message, as the command line prints it.
    pub text: String,
    /// The scenario line it points at.
    pub line: Option<usize>,
}

impl From<ScenarioError> for Failure {
    fn from(e: ScenarioError) -> Self {
        Self {
            text: e.to_string(),
            line: e.line,
        }
    }
}

impl From<sac_sim::Error> for Failure {
    fn from(e: sac_sim::Error) -> Self {
        match e {
            sac_sim::Error::Scenario(e) => e.into(),
            e => e.to_string().into(),
        }
    }
}

impl From<String> for Failure {
    fn from(text: String) -> Self {
        Self { text, line: None }
    }
}

/// The runs of one edited scenario and what the figures need of it.
#[derive(Debug)]
pub struct Results {
    /// The scenario text that ran.
    pub text: String,
    /// Its runs, in [`ControllerName::ALL`]'s order.
    pub runs: Vec<Run>,
    /// The controllers whose runs were kept from the last run (nothing they depend on changed).
    pub reused: Vec<ControllerName>,
    /// `metrics.json` of the runs, as the command line writes it.
    pub metrics_json: String,
    /// The physics, path and timing are the paper's: its reported numbers apply.
    pub is_paper: bool,
    /// The desired path.
    pub path: TaskPath,
    /// The rows' shape.
    pub layout: Layout,
    /// The arm's view for the animation: fixed ranges holding the path and every drawn pose.
    pub view: View,
    prepared: AnyPrepared,
    scenario: LoadedScenario,
}

/// A loaded scenario: its text, its controls, and the runs of its last edit.
#[derive(Debug)]
pub struct Playground {
    base: LoadedScenario,
    controls: Controls,
    results: Option<Results>,
}

impl Playground {
    /// Loads scenario text named `file` (a shipped stem's `<stem>.toml`, or what the user pasted):
    /// parsed and validated, with its controls. Nothing runs yet.
    pub fn load(file: &str, text: &str) -> Result<Self, Failure> {
        let stem = file.strip_suffix(".toml").unwrap_or(file);
        let base = LoadedScenario::parse(file, stem, text)?;
        base.prepare_any_with(&read_robot)?;
        let controls = controls(&base)?;
        Ok(Self {
            base,
            controls,
            results: None,
        })
    }

    /// The controls of the loaded scenario.
    pub fn controls(&self) -> &Controls {
        &self.controls
    }

    /// The loaded text with `settings` applied: each slider's key set to its factor times the
    /// loaded values, each switch's keys removed or copied from the shipped `faults.toml`.
    pub fn edited(&self, settings: &Settings) -> Result<String, Failure> {
        let mut edit = ScenarioEdit::new(&self.base.source)?;
        for (id, factor) in &settings.factors {
            let slider = self
                .controls
                .sliders
                .iter()
                .find(|s| &s.id == id)
                .ok_or_else(|| format!("no slider `{id}` in this scenario"))?;
            if !(factor.is_finite() && *factor > 0.0) {
                return Err(
                    format!("slider `{id}`: the factor {factor} is not a positive number").into(),
                );
            }
            let (table, key) = id.split_once('.').unwrap_or((id, ""));
            let values: Vec<f64> = slider.base.iter().map(|v| v * factor).collect();
            let scalar = ControllerName::parse(table).is_none() || key == "nullspace_damping";
            edit.set(table, key, &values, scalar)?;
        }
        let defaults = ScenarioEdit::new(&faults_source())?;
        for (name, on) in &settings.faults {
            let (_, keys) = FAULT_SWITCHES
                .iter()
                .find(|(n, _)| n == name)
                .ok_or_else(|| format!("no fault switch `{name}`"))?;
            set_switch(&mut edit, &defaults, keys, *on);
        }
        Ok(edit.text())
    }

    /// Runs the loaded scenario with `settings`: every controller it configures, with its
    /// `[faults]`, keeping [`FIGURE_ROWS`] rows each for the figures. A controller whose run
    /// cannot have changed since the last one — its section and everything it runs under (the
    /// arm, path, timing, reference model and faults) equal — keeps its run: a run depends on
    /// nothing else, so it would be the same, bit for bit.
    pub fn run(&mut self, settings: &Settings) -> Result<&Results, Failure> {
        let text = self.edited(settings)?;
        let scenario = LoadedScenario::parse(self.base.file(), &self.base.stem, &text)?;
        let prepared = scenario.prepare_any_with(&read_robot)?;
        let unchanged = |c: ControllerName| {
            let last = self.results.as_ref()?;
            let same = same_conditions(&last.scenario, &scenario)
                && last.scenario.section(c.as_str()) == scenario.section(c.as_str());
            last.run_of(c).filter(|_| same).cloned()
        };
        let kept: Vec<Run> = ControllerName::ALL
            .into_iter()
            .filter_map(unchanged)
            .collect();
        let reused: Vec<ControllerName> = kept.iter().map(|r| r.controller).collect();
        let fresh = run_all(&*prepared, &reused)?;
        let mut runs: Vec<Run> = kept.into_iter().chain(fresh).collect();
        runs.sort_by_key(|r| ControllerName::ALL.iter().position(|c| *c == r.controller));
        // The animation's view holds the path and the arm at a hundred instants of every run.
        let (path, layout, view) = (
            *prepared.path(),
            prepared.layout().clone(),
            prepared.view(&runs),
        );
        let metrics_json =
            metrics_json(&runs, scenario.scenario.faults.is_some()).map_err(|e| e.to_string())?;
        Ok(self.results.insert(Results {
            text,
            metrics_json,
            is_paper: scenario.is_paper(),
            runs,
            reused,
            path,
            layout,
            view,
            prepared,
            scenario,
        }))
    }

    /// The last run's results.
    pub fn results(&self) -> Option<&Results> {
        self.results.as_ref()
    }
}

impl Results {
    /// The run of `controller`, if it ran.
    pub fn run_of(&self, controller: ControllerName) -> Option<&Run> {
        self.runs.iter().find(|r| r.controller == controller)
    }

    /// The CSV log `sac-sim` writes for `controller` (`<controller>.csv`), by running it again
    /// with the log on: the figures keep only some rows.
    pub fn csv(&self, controller: ControllerName) -> Result<String, Failure> {
        let bytes = csv(&*self.prepared, controller)?;
        String::from_utf8(bytes).map_err(|e| Failure::from(e.to_string()))
    }

    /// The arm at the kept row `index` of `run`, in the path's plane: base, joints, tip.
    pub fn skeleton(&self, run: &Run, index: usize) -> Vec<(f64, f64)> {
        run.rows
            .get(index)
            .map_or_else(Vec::new, |row| self.prepared.skeleton(row.q.as_slice()))
    }

    /// The scenario that ran.
    pub fn scenario(&self) -> &LoadedScenario {
        &self.scenario
    }
}

/// The shipped `faults.toml`, whose values a switch turns on.
fn faults_source() -> Source {
    Source {
        file: "faults.toml".into(),
        text: FAULTS_TOML.into(),
    }
}

/// Turns one kind of fault on (its keys copied from `defaults` where the file lacks them) or off
/// (its keys removed).
fn set_switch(edit: &mut ScenarioEdit, defaults: &ScenarioEdit, keys: &[&str], on: bool) {
    for key in keys {
        if !on {
            edit.remove("faults", key);
        } else if !edit.has("faults", key) {
            edit.copy_from(defaults, "faults", key);
        }
    }
}

/// The controls of `base`: a slider per non-zero key of each controller section (factors 10⁻²
/// to 10²), ω_n and ζ (10⁻¹ to 10), dt (¼ to 4); a switch per kind of fault the file has, or
/// whose shipped values give a scenario that validates.
fn controls(base: &LoadedScenario) -> Result<Controls, Failure> {
    let mut sliders = Vec::new();
    for controller in ControllerName::ALL {
        let name = controller.as_str();
        let Some(section) = base.section(name) else {
            continue;
        };
        let group = controller.label();
        for key in section.numeric_keys() {
            let values = section.values(key).unwrap_or_default();
            if values.iter().all(|v| *v == 0.0) {
                continue;
            }
            sliders.push(Slider {
                id: format!("{name}.{key}"),
                group: group.into(),
                key: (*key).into(),
                min: 1e-2,
                max: 1e2,
                base: values,
            });
        }
    }
    let s = &base.scenario;
    for (id, group, value, (min, max)) in [
        (
            "reference_model.omega_n",
            "reference model",
            s.reference_model.omega_n,
            (0.1, 10.0),
        ),
        (
            "reference_model.zeta",
            "reference model",
            s.reference_model.zeta,
            (0.1, 10.0),
        ),
        ("sim.dt", "simulation", s.sim.dt, (0.25, 4.0)),
    ] {
        let key = id.split_once('.').map_or(id, |(_, k)| k);
        sliders.push(Slider {
            id: id.into(),
            group: group.into(),
            key: key.into(),
            min,
            max,
            base: vec![value],
        });
    }
    let edit = ScenarioEdit::new(&base.source)?;
    let defaults = ScenarioEdit::new(&faults_source())?;
    let switches = FAULT_SWITCHES
        .iter()
        .filter_map(|(name, keys)| {
            let on = keys.iter().any(|k| edit.has("faults", k));
            let fits = || {
                let mut e = edit.clone();
                set_switch(&mut e, &defaults, keys, true);
                LoadedScenario::parse(base.file(), &base.stem, &e.text())
                    .and_then(|s| s.prepare_any_with(&read_robot))
                    .is_ok()
            };
            (on || fits()).then_some(Switch { name, on })
        })
        .collect();
    Ok(Controls { sliders, switches })
}

/// `true` when two scenarios run every controller under the same conditions: equal but for
/// their controller sections (and `[tune]`, which no run reads).
fn same_conditions(a: &LoadedScenario, b: &LoadedScenario) -> bool {
    let conditions = |s: &Scenario| Scenario {
        dsac: None,
        dmsac: None,
        fuzzy: None,
        tune: None,
        ..s.clone()
    };
    conditions(&a.scenario) == conditions(&b.scenario)
}

/// Every configured controller but those in `skip`, run with the scenario's faults.
fn run_all(p: &dyn DynPrepared, skip: &[ControllerName]) -> Result<Vec<Run>, sac_sim::Error> {
    p.configured(&ControllerName::ALL)
        .into_iter()
        .filter(|name| !skip.contains(name))
        .filter_map(|name| p.run(name, FIGURE_ROWS, None))
        .collect()
}

/// One controller run again with its CSV log written to memory.
fn csv(p: &dyn DynPrepared, controller: ControllerName) -> Result<Vec<u8>, Failure> {
    let name = format!("{controller}.csv");
    let mut log = CsvRows::new(Vec::new(), p.layout(), &name)?;
    p.run(controller, 0, Some(&mut log))
        .ok_or_else(|| format!("the scenario has no [{controller}] section"))??;
    Ok(log.finish()?)
}
