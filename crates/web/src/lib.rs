//! The sac browser playground: the harness's simulation core compiled to WebAssembly, driven
//! by the static page in `www/` (`cargo xtask web` builds and serves it).
//!
//! [`playground`] is the model (scenarios, controls, runs; no browser in it, so it is tested on
//! the desktop), [`draw`] its figures on any plotters backend, and this module the page's
//! interface: a [`Session`] whose methods take and give JSON text, and draw on canvases by id.

pub mod draw;
pub mod playground;

use plotters::prelude::*;
use plotters_canvas::CanvasBackend;
use sac_sim::run::ControllerName;
use serde::Serialize;
use wasm_bindgen::prelude::*;

use crate::playground::{Controls, Failure, Playground, Results, SCENARIOS, Settings};

/// The shipped scenarios as JSON: `[{ "name": stem, "text": TOML }, …]`, the paper's first.
#[wasm_bindgen]
pub fn scenarios() -> String {
    #[derive(Serialize)]
    struct Entry {
        name: &'static str,
        text: &'static str,
    }
    let list: Vec<Entry> = SCENARIOS
        .iter()
        .map(|&(name, text)| Entry { name, text })
        .collect();
    json(&list)
}

/// What [`Session::load`] and [`Session::run`] answer: `{ "ok": true, … }` or
/// `{ "ok": false, "error": { "text", "line" } }`.
#[derive(Serialize)]
#[serde(untagged)]
enum Answer<T> {
    Ok { ok: bool, value: T },
    Err { ok: bool, error: Failure },
}

fn answer<T: Serialize>(r: Result<T, Failure>) -> String {
    json(&match r {
        Ok(value) => Answer::Ok { ok: true, value },
        Err(error) => Answer::Err { ok: false, error },
    })
}

/// JSON text of a value whose serialisation cannot fail (plain structs, finite or null numbers).
fn json<T: Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_else(|e| {
        format!(r#"{{"ok":false,"error":{{"text":"internal: {e}","line":null}}}}"#)
    })
}

/// One run as the page lists it.
#[derive(Serialize)]
struct RunSummary {
    controller: &'static str,
    label: &'static str,
    /// The corner overshoots the paper reports for it (with `is_paper`).
    paper_overshoot_m: [f64; 3],
    fault_steps: u64,
    saturated_steps: u64,
    /// The controller's gains (the gains figure's panels).
    gain_groups: usize,
    rows: usize,
    t_end_s: f64,
}

/// What a run answers: the metrics (`metrics.json`'s object), the text that ran, the runs.
#[derive(Serialize)]
struct RunAnswer {
    metrics: serde_json::Value,
    text: String,
    is_paper: bool,
    /// The arm's joints.
    joints: usize,
    runs: Vec<RunSummary>,
    /// The controllers whose runs were kept (nothing they depend on changed).
    reused: Vec<&'static str>,
}

impl RunAnswer {
    fn of(r: &Results) -> Result<Self, Failure> {
        Ok(Self {
            metrics: serde_json::from_str(&r.metrics_json).map_err(|e| e.to_string())?,
            text: r.text.clone(),
            is_paper: r.is_paper,
            joints: r.layout.joints,
            reused: r.reused.iter().map(|c| c.as_str()).collect(),
            runs: r
                .runs
                .iter()
                .map(|run| RunSummary {
                    controller: run.controller.as_str(),
                    label: run.controller.label(),
                    paper_overshoot_m: run.controller.paper_overshoot(),
                    fault_steps: run.fault_steps,
                    saturated_steps: run.saturated_steps,
                    gain_groups: run.gain_groups.len(),
                    rows: run.rows.len(),
                    t_end_s: run.rows.last().map_or(0.0, |row| row.t),
                })
                .collect(),
        })
    }
}

/// The page's session: the loaded scenario and its last runs.
#[wasm_bindgen]
#[derive(Default)]
pub struct Session {
    playground: Option<Playground>,
}

#[wasm_bindgen]
impl Session {
    /// A session with nothing loaded.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Session {
        Session::default()
    }

    /// Loads scenario text named `file`; answers its controls (sliders, switches) or the
    /// located error. A failed load keeps the scenario loaded before.
    pub fn load(&mut self, file: &str, text: &str) -> String {
        answer(Playground::load(file, text).map(|p| {
            let controls: Controls = p.controls().clone();
            self.playground = Some(p);
            controls
        }))
    }

    /// Runs the loaded scenario with `settings` (`{ "factors": { id: f }, "faults": { name:
    /// on } }`); answers the metrics, the text that ran and the runs, or the located error.
    pub fn run(&mut self, settings: &str) -> String {
        let mut run = || {
            let settings: Settings = serde_json::from_str(settings)
                .map_err(|e| Failure::from(format!("bad settings: {e}")))?;
            let p = self
                .playground
                .as_mut()
                .ok_or_else(|| Failure::from("no scenario loaded".to_string()))?;
            RunAnswer::of(p.run(&settings)?)
        };
        answer(run())
    }

    /// Draws figure `name` ([`draw::figure`]) of the last runs on the canvas `canvas_id`.
    pub fn draw(&self, name: &str, canvas_id: &str) -> Result<(), JsError> {
        let results = self.results()?;
        let area = canvas(canvas_id)?.into_drawing_area();
        draw::figure(&area, results, name).map_err(|e| JsError::new(&e))?;
        area.present().map_err(|e| JsError::new(&e.to_string()))
    }

    /// Draws the arm of `controller`'s run at `fraction` (0 to 1) of it on `canvas_id`.
    pub fn draw_arm(
        &self,
        canvas_id: &str,
        controller: &str,
        fraction: f64,
    ) -> Result<(), JsError> {
        let results = self.results()?;
        let area = canvas(canvas_id)?.into_drawing_area();
        draw::arm(&area, results, controller, fraction).map_err(|e| JsError::new(&e))?;
        area.present().map_err(|e| JsError::new(&e.to_string()))
    }

    /// `controller`'s CSV log of the last run's scenario, as `sac-sim` writes it.
    pub fn csv(&self, controller: &str) -> Result<String, JsError> {
        let c = ControllerName::parse(controller)
            .ok_or_else(|| JsError::new(&format!("no controller `{controller}`")))?;
        self.results()?.csv(c).map_err(|e| JsError::new(&e.text))
    }
}

impl Session {
    fn results(&self) -> Result<&Results, JsError> {
        self.playground
            .as_ref()
            .and_then(Playground::results)
            .ok_or_else(|| JsError::new("nothing has run yet"))
    }
}

/// The plotters backend of the canvas `id`.
fn canvas(id: &str) -> Result<CanvasBackend, JsError> {
    CanvasBackend::new(id).ok_or_else(|| JsError::new(&format!("no canvas #{id} on the page")))
}
