//! The playground's model on the desktop: what the page shows is what `sac-sim` computes for
//! the scenario text the page offers, and each control changes only what it names.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test fixtures

use sac_sim::log::{Axes, Joints, Row};
use sac_sim::metrics::metrics;
use sac_sim::run::{ControllerName, run_all};
use sac_sim::scenario::LoadedScenario;
use sac_web::playground::{Playground, SCENARIOS, Settings};

fn paper() -> Playground {
    let (_, text) = SCENARIOS[0];
    Playground::load("paper.toml", text).unwrap()
}

fn settings(factors: &[(&str, f64)], faults: &[(&str, bool)]) -> Settings {
    Settings {
        factors: factors.iter().map(|(k, v)| ((*k).into(), *v)).collect(),
        faults: faults.iter().map(|(k, v)| ((*k).into(), *v)).collect(),
    }
}

#[test]
fn untouched_controls_run_the_file_as_the_command_line_does() {
    let mut p = paper();
    let r = p.run(&Settings::default()).unwrap();
    assert_eq!(
        r.text, SCENARIOS[0].1,
        "no control moved: the text is the file's"
    );
    assert!(r.is_paper);
    // The command line's path: prepare() and run_all, independent of the playground's visit.
    let prepared = LoadedScenario::paper().prepare().unwrap();
    let native = run_all(&prepared, &ControllerName::ALL).unwrap();
    assert_eq!(r.runs.len(), 3);
    for (web, cli) in r.runs.iter().zip(&native) {
        assert_eq!(web.controller, cli.controller);
        assert_eq!(web.metrics, cli.metrics, "{}", web.controller);
    }
}

#[test]
fn the_csv_log_holds_every_step_and_gives_the_same_metrics() {
    let mut p = paper();
    let r = p.run(&Settings::default()).unwrap();
    let text = r.csv(ControllerName::Dsac).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "t,q1,q2,q1_dot,q2_dot,x,y,x_dot,y_dot,xm,ym,xm_dot,ym_dot,xd,yd,xd_dot,yd_dot,tau1,tau2"
        )
    );
    let rows: Vec<Row> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            let joints = |a: usize| Joints::from_slice(&v[a..a + 2]);
            let axes = |a: usize| Axes::from_slice(&v[a..a + 2]);
            Row {
                t: v[0],
                q: joints(1),
                q_dot: joints(3),
                p: axes(5),
                p_dot: axes(7),
                pm: axes(9),
                pm_dot: axes(11),
                pd: axes(13),
                pd_dot: axes(15),
                tau: joints(17),
                tau_applied: Joints::zeros(0),
            }
        })
        .collect();
    assert_eq!(rows.len(), 60_001);
    let dsac = r.run_of(ControllerName::Dsac).unwrap();
    // The figures keep every fifth row; the log every row, and its rows give the run's metrics.
    assert!(dsac.rows.len() < rows.len() / 2);
    assert_eq!(metrics(&rows, &r.path), dsac.metrics);
}

#[test]
fn a_slider_scales_its_key_and_changes_only_its_controller() {
    let mut p = paper();
    let base = p.run(&Settings::default()).unwrap().runs.clone();
    let r = p.run(&settings(&[("dsac.sigma_x", 4.0)], &[])).unwrap();
    let s = LoadedScenario::parse("t.toml", "t", &r.text)
        .unwrap()
        .scenario;
    assert_eq!(s.dsac.unwrap().sigma_x.as_slice(), [2.0; 4], "0.5 × 4");
    let changed = SCENARIOS[0]
        .1
        .lines()
        .zip(r.text.lines())
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(changed, 1, "one line edited:\n{}", r.text);
    assert!(!r.is_paper, "the paper's numbers no longer apply");
    for (before, after) in base.iter().zip(&r.runs) {
        let same = before.metrics == after.metrics;
        assert_eq!(
            same,
            after.controller != ControllerName::Dsac,
            "{}",
            after.controller
        );
    }
}

#[test]
fn a_controller_whose_run_cannot_change_keeps_it_and_the_results_are_a_fresh_runs() {
    let mut p = paper();
    assert!(
        p.run(&Settings::default()).unwrap().reused.is_empty(),
        "nothing ran before"
    );
    let dsac = settings(&[("dsac.gamma_px", 0.5)], &[]);
    let r = p.run(&dsac).unwrap();
    assert_eq!(r.reused, [ControllerName::Fuzzy, ControllerName::Dmsac]);
    let order: Vec<ControllerName> = r.runs.iter().map(|r| r.controller).collect();
    assert_eq!(order, ControllerName::ALL, "the table's order is kept");
    let kept = r.metrics_json.clone();
    let fresh = paper().run(&dsac).unwrap().metrics_json.clone();
    assert_eq!(kept, fresh, "kept runs give what a fresh session computes");
    // The same settings again: every run kept. A shared condition changed: none.
    assert_eq!(p.run(&dsac).unwrap().reused.len(), 3);
    let omega = settings(
        &[("dsac.gamma_px", 0.5), ("reference_model.omega_n", 1.5)],
        &[],
    );
    assert!(p.run(&omega).unwrap().reused.is_empty());
    let noise = settings(
        &[("reference_model.omega_n", 1.5)],
        &[("sensor noise", true)],
    );
    assert!(p.run(&noise).unwrap().reused.is_empty());
}

#[test]
fn dt_omega_n_and_zeta_are_sliders_too() {
    let mut p = paper();
    let ids: Vec<&str> = p.controls().sliders.iter().map(|s| s.id.as_str()).collect();
    for id in ["reference_model.omega_n", "reference_model.zeta", "sim.dt"] {
        assert!(ids.contains(&id), "{ids:?}");
    }
    // Every non-zero key of the three controllers: DSAC 9, fuzzy 2, DMSAC 3.
    assert_eq!(ids.iter().filter(|i| i.starts_with("dsac.")).count(), 9);
    assert_eq!(ids.iter().filter(|i| i.starts_with("fuzzy.")).count(), 2);
    assert_eq!(ids.iter().filter(|i| i.starts_with("dmsac.")).count(), 3);
    let r = p.run(&settings(&[("sim.dt", 2.0)], &[])).unwrap();
    let dsac = r.run_of(ControllerName::Dsac).unwrap();
    assert_eq!(dsac.metrics.steps, 30_001, "60 s at 2 ms");
    // Out of bounds: the command line's located error.
    let e = p.run(&settings(&[("sim.dt", 1e9)], &[])).unwrap_err();
    assert!(e.text.contains("[sim] dt"), "{}", e.text);
    assert_eq!(e.line, Some(6));
    let e = p.run(&settings(&[("dsac.nowhere", 2.0)], &[])).unwrap_err();
    assert!(e.text.contains("no slider `dsac.nowhere`"), "{}", e.text);
    let e = p
        .run(&settings(&[("dsac.gamma_pe", -1.0)], &[]))
        .unwrap_err();
    assert!(e.text.contains("not a positive number"), "{}", e.text);
}

#[test]
fn fault_switches_add_the_shipped_faults_or_remove_the_files() {
    let mut p = paper();
    let names: Vec<&str> = p.controls().switches.iter().map(|s| s.name).collect();
    assert_eq!(
        names.len(),
        8,
        "every kind of fault fits the paper's arm: {names:?}"
    );
    assert!(p.controls().switches.iter().all(|s| !s.on));
    let clean = p.run(&Settings::default()).unwrap().runs.clone();
    let r = p.run(&settings(&[], &[("payload", true)])).unwrap();
    let s = LoadedScenario::parse("t.toml", "t", &r.text)
        .unwrap()
        .scenario;
    let f = s.faults.unwrap();
    assert_eq!((f.payload_mass, f.payload_time), (Some(1.0), Some(30.0)));
    assert!(f.noise_std.is_none());
    for (a, b) in clean.iter().zip(&r.runs) {
        assert_ne!(
            a.metrics, b.metrics,
            "{}: the payload changes every run",
            b.controller
        );
    }

    let (_, faults) = SCENARIOS[1];
    let mut p = Playground::load("faults.toml", faults).unwrap();
    assert!(
        p.controls().switches.iter().all(|s| s.on),
        "faults.toml has every kind"
    );
    let r = p.run(&settings(&[], &[("NaN bursts", false)])).unwrap();
    let s = LoadedScenario::parse("t.toml", "t", &r.text)
        .unwrap()
        .scenario;
    let f = s.faults.unwrap();
    assert!(f.nan_bursts.is_none() && f.noise_std.is_some());
    assert!(p.run(&settings(&[], &[("gremlins", true)])).is_err());
}

#[test]
fn a_switch_whose_values_do_not_fit_the_robot_is_not_offered() {
    let (_, text) = SCENARIOS.iter().find(|(n, _)| *n == "planar3").unwrap();
    let p = Playground::load("planar3.toml", text).unwrap();
    let names: Vec<&str> = p.controls().switches.iter().map(|s| s.name).collect();
    // faults.toml's noise has 4 values and its torque limit 2: a 3-joint robot needs 6 and 3.
    assert!(!names.contains(&"sensor noise"), "{names:?}");
    assert!(!names.contains(&"torque limit"), "{names:?}");
    assert!(
        names.contains(&"dropouts") && names.contains(&"actuator delay"),
        "{names:?}"
    );
}

#[test]
fn every_shipped_scenario_loads_runs_and_draws_its_arm_to_its_tip() {
    for (name, text) in SCENARIOS {
        let mut p = Playground::load(&format!("{name}.toml"), text).unwrap();
        let r = p.run(&Settings::default()).unwrap();
        assert!(!r.runs.is_empty(), "{name}");
        for run in &r.runs {
            let last = run.rows.len() - 1;
            for k in [0, last / 2, last] {
                let skeleton = r.skeleton(run, k);
                assert_eq!(
                    skeleton.len(),
                    r.layout.joints + 2,
                    "{name}: base, joints, tip"
                );
                let tip = skeleton[skeleton.len() - 1];
                let p = r.path.to_plane(run.rows[k].p.as_slice());
                assert!(
                    (tip.0 - p.x).abs() < 1e-9 && (tip.1 - p.y).abs() < 1e-9,
                    "{name} {} row {k}: the drawn tip {tip:?} is not the end-effector {p:?}",
                    run.controller
                );
                let ((x0, x1), (y0, y1)) = r.view;
                assert!(
                    skeleton
                        .iter()
                        .all(|q| (x0..=x1).contains(&q.0) && (y0..=y1).contains(&q.1))
                        || run.diverged(),
                    "{name}: the arm leaves the view"
                );
            }
        }
    }
}

#[test]
fn bad_text_is_a_located_error_and_keeps_nothing_half_loaded() {
    let bad = SCENARIOS[0].1.replace("zeta = 0.9", "zeta = \"high\"");
    let e = Playground::load("pasted.toml", &bad).unwrap_err();
    assert!(
        e.text.starts_with("scenario pasted.toml, line 18:"),
        "{}",
        e.text
    );
    assert_eq!(e.line, Some(18));
    let robot = SCENARIOS[5].1.replace("panda.urdf", "mine.urdf");
    let e = Playground::load("pasted.toml", &robot).unwrap_err();
    assert!(e.text.contains("only the shipped robots"), "{}", e.text);
}

#[test]
fn every_figure_draws_for_every_shipped_scenario() {
    use plotters::prelude::{IntoDrawingArea, SVGBackend};
    use sac_web::draw;

    sac_sim::plot::register_font();
    for (name, text) in SCENARIOS {
        let mut p = Playground::load(&format!("{name}.toml"), text).unwrap();
        let r = p.run(&Settings::default()).unwrap();
        let mut figures: Vec<String> = ["errors", "torques", "gains"].map(String::from).to_vec();
        figures.extend(r.runs.iter().map(|run| format!("path:{}", run.controller)));
        for figure in &figures {
            let mut svg = String::new();
            {
                let area = SVGBackend::with_string(&mut svg, (1400, 900)).into_drawing_area();
                draw::figure(&area, r, figure).unwrap_or_else(|e| panic!("{name} {figure}: {e}"));
                area.present().unwrap();
            }
            assert!(
                svg.contains("<polyline") || svg.contains("<path"),
                "{name} {figure}: no line drawn"
            );
        }
        // One torque panel per joint, one gain panel per gain of each controller.
        let mut svg = String::new();
        {
            let area = SVGBackend::with_string(&mut svg, (1400, 900)).into_drawing_area();
            draw::figure(&area, r, "torques").unwrap();
        }
        let joints = r.layout.joints;
        assert!(svg.contains(&format!("joint {joints} torque")), "{name}");
        assert!(
            !svg.contains(&format!("joint {} torque", joints + 1)),
            "{name}"
        );
        for run in &r.runs {
            for fraction in [0.0, 0.5, 1.0] {
                let mut svg = String::new();
                let area = SVGBackend::with_string(&mut svg, (900, 900)).into_drawing_area();
                draw::arm(&area, r, run.controller.as_str(), fraction)
                    .unwrap_or_else(|e| panic!("{name} arm {fraction}: {e}"));
            }
        }
        let mut svg = String::new();
        let area = SVGBackend::with_string(&mut svg, (900, 900)).into_drawing_area();
        assert!(draw::figure(&area, r, "nothing").is_err());
        assert!(draw::arm(&area, r, "pid", 0.5).is_err());
    }
}
