//! The controller board through the scenario file — `[sensor]`, `[actuator]`, `[sim] jitter_s`
//! and their `[campaign]` draws: each stage recomputed here from its formula in
//! docs/sensors.md and held against a run, the order of the stages, the jitter's own stream, the
//! metrics, and every refusal at its line.
#![allow(clippy::unwrap_used, clippy::panic, clippy::indexing_slicing)] // test fixtures

use std::f64::consts::TAU;
use std::fs;

use nalgebra::{SVector, Vector2};
use sac_adapt::{Controller, channels};
use sac_plant::{ArmState, Dynamics, JointPlant};
use sac_sim::log::Row;
use sac_sim::run::{ControllerName, Run, RunOptions, simulate_named};
use sac_sim::scenario::{LoadedScenario, PAPER_TOML, Prepared};

#[path = "../../../tests/common/mod.rs"]
mod common;
use common::{cli, line_of, temp_dir};

/// The paper's scenario, `duration` seconds, with `sim` added to `[sim]` and `extra` appended.
fn paper(duration: f64, sim: &str, extra: &str) -> String {
    let text = PAPER_TOML.replacen(
        "duration = 60.0",
        &format!("duration = {duration}\n{sim}"),
        1,
    );
    format!("{text}\n{extra}\n")
}

fn prepared(toml: &str) -> Prepared {
    LoadedScenario::parse("board.toml", "board", toml)
        .unwrap()
        .prepare()
        .unwrap()
}

/// Every step of controller `name`, its rows kept.
fn run(p: &Prepared, name: ControllerName) -> Run {
    simulate_named(
        p,
        name,
        RunOptions {
            faults: p.faults.as_ref(),
            figure_rows: p.steps as usize,
        },
        None,
    )
    .unwrap()
    .unwrap()
}

fn refused(toml: &str) -> String {
    match LoadedScenario::parse("board.toml", "board", toml).and_then(|s| s.prepare_any()) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted:\n{toml}"),
    }
}

fn joints(row_values: &sac_sim::log::Joints) -> Vector2<f64> {
    Vector2::new(row_values.at(0), row_values.at(1))
}

/// `1 − e^{−2π f dt}`, written out.
fn lag_gain(f: f64, dt: f64) -> f64 {
    1.0 - (-TAU * f * dt).exp()
}

/// The sensor of docs/sensors.md on recorded true angles, written out: quantise, bias, delay,
/// then the filtered backward difference; what the controller saw at each step.
fn measured(
    rows: &[Row],
    counts: f64,
    bias: [f64; 2],
    delay: usize,
    cutoff: f64,
    dt: f64,
) -> Vec<[Vector2<f64>; 2]> {
    let step = TAU / counts;
    let g = lag_gain(cutoff, dt);
    let sensed: Vec<Vector2<f64>> = rows
        .iter()
        .map(|r| {
            let q = joints(&r.q);
            Vector2::new(
                (q.x / step).round() * step + bias[0],
                (q.y / step).round() * step + bias[1],
            )
        })
        .collect();
    let mut out = Vec::new();
    let (mut previous, mut v) = (None::<Vector2<f64>>, Vector2::zeros());
    for n in 0..rows.len() {
        let q = sensed[n.saturating_sub(delay)];
        let p = previous.unwrap_or(q);
        v += g * ((q - p) / dt - v);
        previous = Some(q);
        out.push([q, v]);
    }
    out
}

/// The drive of docs/sensors.md on recorded commands, written out: slew, resolution, lag.
fn driven(
    rows: &[Row],
    slew: [f64; 2],
    res: [f64; 2],
    bandwidth: [f64; 2],
    dt: f64,
) -> Vec<Vector2<f64>> {
    let (mut s, mut tau) = (Vector2::<f64>::zeros(), Vector2::<f64>::zeros());
    rows.iter()
        .map(|r| {
            let c = joints(&r.tau);
            for i in 0..2 {
                let step = slew[i] * dt;
                s[i] += (c[i] - s[i]).clamp(-step, step);
                let resolved = (s[i] / res[i]).round() * res[i];
                tau[i] += lag_gain(bandwidth[i], dt) * (resolved - tau[i]);
            }
            tau
        })
        .collect()
}

const BOARD: &str = "[sensor]
counts_per_rev = [1048576, 1048576]
velocity = \"estimated\"
velocity_cutoff_hz = [150.0, 150.0]
delay_steps = 1
bias = [1e-3, -5e-4]

[actuator]
slew_rate = [100000.0, 80000.0]
resolution = [0.01, 0.02]
bandwidth_hz = [300.0, 250.0]
";

#[test]
fn each_stage_is_its_formula_in_the_documented_order() {
    let p = prepared(&paper(4.0, "", BOARD));
    let dt = p.dt;
    let r = run(&p, ControllerName::Dsac);
    assert!(!r.diverged());
    assert_eq!(r.rows.len(), p.steps as usize);
    // The controller, stepped here on the measurements written out above from the true angles,
    // commands the torque the run logged.
    let seen = measured(&r.rows, 1048576.0, [1e-3, -5e-4], 1, 150.0, dt);
    let dsac = p.dsac.as_ref().unwrap();
    let mut state = dsac.initial_state(&joints(&r.rows[0].q));
    let mut worst = 0.0_f64;
    for (row, [q, q_dot]) in r.rows.iter().zip(&seen) {
        let u_m = channels(
            [row.pd.at(0), row.pd.at(1)],
            [row.pd_dot.at(0), row.pd_dot.at(1)],
        );
        let tau = dsac.step(&mut state, q, q_dot, &u_m).tau;
        let logged = joints(&row.tau);
        worst = worst.max((tau - logged).amax() / logged.amax().max(1.0));
    }
    assert!(worst < 1e-9, "commanded torque off by {worst:e} (relative)");
    // The torque on the joints is the drive's, from the commanded torque.
    let drive = driven(
        &r.rows,
        [100000.0, 80000.0],
        [0.01, 0.02],
        [300.0, 250.0],
        dt,
    );
    for (n, (row, tau)) in r.rows.iter().zip(&drive).enumerate() {
        let applied = joints(&row.tau_applied);
        assert!(
            (applied - tau).amax() <= 1e-9 * tau.amax().max(1.0),
            "step {n}: {applied} vs {tau}"
        );
    }
    // The metrics are of the true arm; the velocity estimate's error is the estimate the
    // controller used against the true velocity.
    let rms = r.metrics.rms_velocity_error.unwrap();
    for i in 0..2 {
        let sq: f64 = r
            .rows
            .iter()
            .zip(&seen)
            .map(|(row, m)| (m[1][i] - row.q_dot.at(i)).powi(2))
            .sum();
        let expected = (sq / r.rows.len() as f64).sqrt();
        assert!(
            (rms.at(i) - expected).abs() <= 1e-9 * expected,
            "joint {i}: {} vs {expected}",
            rms.at(i)
        );
        assert!(expected > 0.0);
    }
}

#[test]
fn the_stages_cost_tracking_in_the_order_of_their_severity() {
    let plain = run(&prepared(&paper(20.0, "", "")), ControllerName::Dsac);
    let board = run(&prepared(&paper(20.0, "", BOARD)), ControllerName::Dsac);
    assert!(plain.metrics.rms_velocity_error.is_none());
    assert!(!board.diverged());
    assert!(board.metrics.rms_error_m > plain.metrics.rms_error_m);
    // Without any stage the run is the plain one, bit for bit (the ideal board takes the plain
    // loop): exact velocity, no delay, no drive.
    let neutral = run(
        &prepared(&paper(
            20.0,
            "jitter_s = 0.0",
            "[sensor]\nvelocity = \"exact\"\ndelay_steps = 0\n\n[actuator]\n",
        )),
        ControllerName::Dsac,
    );
    assert_eq!(neutral.rows, plain.rows);
    assert_eq!(neutral.metrics, plain.metrics);
}

#[test]
fn a_jittered_period_is_integrated_by_the_plant_and_draws_from_its_own_stream() {
    let j = 2e-4;
    let p = prepared(&paper(0.5, &format!("jitter_s = {j}\njitter_seed = 5"), ""));
    let dt = p.dt;
    let r = run(&p, ControllerName::Dsac);
    // The logs keep the nominal clock.
    for (n, row) in r.rows.iter().enumerate() {
        assert_eq!(row.t, n as f64 * dt);
    }
    // Each step's true period, found from the recorded states: the interval h for which the
    // plant, from the state of step n under its torque, lands on the state of step n + 1.
    let plant = JointPlant::new(&p.arm, &p.joints, p.substeps);
    let mut periods = Vec::new();
    for w in r.rows.windows(2).skip(50) {
        let x = ArmState {
            q: joints(&w[0].q),
            q_dot: joints(&w[0].q_dot),
        };
        let tau: SVector<f64, 2> = joints(&w[0].tau);
        let target = joints(&w[1].q_dot);
        let miss = |h: f64| (plant.rk4_step(&x, &tau, h).q_dot - target).x;
        let (mut a, mut b) = (dt - 1.5 * j, dt + 1.5 * j);
        for _ in 0..80 {
            let m = 0.5 * (a + b);
            if miss(a) * miss(m) <= 0.0 {
                b = m
            } else {
                a = m
            }
        }
        let h = 0.5 * (a + b);
        let next = plant.rk4_step(&x, &tau, h);
        assert!(
            (next.q - joints(&w[1].q)).amax() < 1e-12,
            "one interval explains the whole state"
        );
        periods.push(h);
    }
    assert!(
        periods.iter().all(|h| (h - dt).abs() <= j * (1.0 + 1e-6)),
        "every period in dt ± j"
    );
    let mean = periods.iter().sum::<f64>() / periods.len() as f64;
    let var = periods.iter().map(|h| (h - mean).powi(2)).sum::<f64>() / periods.len() as f64;
    // U(−j, j): mean 0, variance j²/3 (450 periods: within 15 % of it).
    assert!((mean - dt).abs() < 0.1 * j, "{mean}");
    assert!((var / (j * j / 3.0) - 1.0).abs() < 0.15, "{var:e}");
    // Another seed, other periods.
    let other = run(
        &prepared(&paper(0.5, &format!("jitter_s = {j}\njitter_seed = 6"), "")),
        ControllerName::Dsac,
    );
    assert_ne!(other.rows[100].q, r.rows[100].q);
    // Jitter draws from its own stream: with measurement noise, a jitter a thousand times too
    // small to matter leaves the noise (and so the run) as it was — a shared stream would have
    // shifted every noise draw.
    let noise = "[faults]\nseed = 3\nnoise_std = [1e-3, 1e-3, 1e-2, 1e-2]\n";
    let a = run(&prepared(&paper(3.0, "", noise)), ControllerName::Dsac).metrics;
    let b = run(
        &prepared(&paper(3.0, "jitter_s = 1e-13", noise)),
        ControllerName::Dsac,
    )
    .metrics;
    let c = run(
        &prepared(&paper(3.0, "", &noise.replace("seed = 3", "seed = 4"))),
        ControllerName::Dsac,
    )
    .metrics;
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-6 * x.abs();
    assert!(
        close(a.rms_error_m, b.rms_error_m),
        "{} vs {}",
        a.rms_error_m,
        b.rms_error_m
    );
    assert!(
        !close(a.rms_error_m, c.rms_error_m),
        "another noise seed moves the run"
    );
}

#[test]
fn a_urdf_robot_runs_with_a_board() {
    let crate_dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let text = fs::read_to_string(crate_dir.join("scenarios/planar3.toml")).unwrap();
    let robots = crate_dir.join("robots");
    let text = text
        .replace("../robots/", &format!("{}/", robots.display()))
        .replacen("duration = 60.0", "duration = 3.0", 1);
    let board = "[sensor]\ncounts_per_rev = [1048576, 1048576, 1048576]\nvelocity = \"estimated\"\nvelocity_cutoff_hz = [150.0, 150.0, 150.0]\ndelay_steps = 1\n\n[actuator]\nbandwidth_hz = [100.0, 100.0, 100.0]\n";
    let dir = temp_dir("board-urdf");
    let file = dir.join("planar3-board.toml");
    fs::write(&file, format!("{text}\n{board}")).unwrap();
    let out = dir.join("out");
    assert_eq!(
        cli(&[
            "--scenario",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap()
        ]),
        0
    );
    let metrics: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let dsac = &metrics["dsac"];
    assert!(dsac["diverged_at_s"].is_null());
    assert_eq!(dsac["rms_velocity_error"].as_array().unwrap().len(), 3);
    let csv = fs::read_to_string(out.join("dsac.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.contains("tau_applied3"), "{header}");
    // A count wrong for the robot is refused at its line.
    let bad = format!(
        "{text}\n{}",
        board.replace("[1048576, 1048576, 1048576]", "[4096, 4096]")
    );
    fs::write(&file, &bad).unwrap();
    let e = match LoadedScenario::read(&file).unwrap().prepare_any() {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted"),
    };
    assert!(
        e.contains(&format!("line {}", line_of(&bad, "counts_per_rev"))) && e.contains("3 joints"),
        "{e}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_key_is_validated_at_its_line() {
    let cases: [(&str, &str, &str, &str); 13] = [
        (
            "",
            "[sensor]\ncounts_per_rev = [0, 4096]",
            "counts_per_rev",
            "[1, ",
        ),
        (
            "",
            "[sensor]\ncounts_per_rev = [4096.5, 4096]",
            "counts_per_rev",
            "whole number",
        ),
        (
            "",
            "[sensor]\nvelocity = \"estimated\"\nvelocity_cutoff_hz = [500.0, 20.0]",
            "velocity_cutoff_hz",
            "Nyquist",
        ),
        (
            "",
            "[sensor]\nvelocity_cutoff_hz = [20.0, 20.0]",
            "velocity_cutoff_hz",
            "estimated",
        ),
        ("", "[sensor]\nvelocity = \"guessed\"", "velocity", "exact"),
        (
            "",
            "[sensor]\ndelay_steps = 1000000",
            "delay_steps",
            "100000",
        ),
        ("", "[sensor]\nbias = [0.0, nan]", "bias", "element 2"),
        ("", "[sensor]\nlag = 3", "lag", "unknown field"),
        (
            "",
            "[actuator]\nslew_rate = [0.0, 1.0]",
            "slew_rate",
            "(0, ",
        ),
        (
            "",
            "[actuator]\nbandwidth_hz = [100.0, 600.0]",
            "bandwidth_hz",
            "Nyquist",
        ),
        ("jitter_s = 5e-4", "", "jitter_s", "dt / 2"),
        (
            "",
            "[campaign]\nbandwidth_scale = [0.5, 2.0]",
            "bandwidth_scale",
            "does not set",
        ),
        (
            "",
            "[actuator]\nbandwidth_hz = [100.0, 100.0]\n\n[campaign]\njitter_s = [0.0, 6e-4]",
            "jitter_s = [",
            "dt / 2",
        ),
    ];
    for (sim, extra, key, says) in cases {
        let text = paper(1.0, sim, extra);
        let e = refused(&text);
        let line = line_of(&text, key);
        assert!(
            e.contains(&format!("line {line}")) && e.contains(says),
            "{key}: {e}"
        );
    }
    // Beyond the Nyquist frequency only by the campaign's high end.
    let text = paper(
        1.0,
        "",
        "[actuator]\nbandwidth_hz = [100.0, 100.0]\n\n[campaign]\nbandwidth_scale = [0.5, 6.0]",
    );
    let e = refused(&text);
    assert!(
        e.contains(&format!("line {}", line_of(&text, "bandwidth_scale"))) && e.contains("Nyquist"),
        "{e}"
    );
    let text = paper(1.0, "", "[campaign]\nsensor_delay_steps = [0.5, 2.0]");
    assert!(refused(&text).contains("whole numbers"));
}

#[test]
fn a_board_campaign_adds_its_columns_and_is_the_same_sharded() {
    let dir = temp_dir("board-campaign");
    let file = dir.join("board.toml");
    let campaign = "[actuator]\nbandwidth_hz = [100.0, 100.0]\n\n[sensor]\nvelocity = \"estimated\"\nvelocity_cutoff_hz = [50.0, 50.0]\n\n[campaign]\nsensor_delay_steps = [0, 3]\njitter_s = [0.0, 2e-4]\nbandwidth_scale = [0.5, 2.0]\ncounts_per_rev = [1024, 65536]\n";
    fs::write(&file, paper(2.0, "", campaign)).unwrap();
    let path = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let scenario = path("board.toml");
    let go = |extra: &[&str]| {
        let mut a = vec![
            "campaign",
            "--scenario",
            &scenario,
            "--runs",
            "6",
            "--seed",
            "2",
        ];
        a.extend_from_slice(extra);
        cli(&a)
    };
    let (all, s0, s1, merged) = (path("all"), path("s0"), path("s1"), path("merged"));
    assert_eq!(go(&["--jobs", "2", "--out", &all]), 0);
    assert_eq!(go(&["--shard", "0/2", "--out", &s0]), 0);
    assert_eq!(go(&["--shard", "1/2", "--out", &s1]), 0);
    assert_eq!(cli(&["campaign-merge", &s0, &s1, "--out", &merged]), 0);
    for f in ["campaign.json", "runs.csv"] {
        assert_eq!(
            fs::read(dir.join("all").join(f)).unwrap(),
            fs::read(dir.join("merged").join(f)).unwrap(),
            "{f}"
        );
    }
    // Each run's board is the scenario's with the drawn keys changed (a scenario without
    // `[faults]` too): the estimate and its cut-off kept, the bandwidth scaled.
    let p = prepared(&paper(2.0, "", campaign));
    let spec = p.campaign.unwrap();
    for seed in [1, 2, 3] {
        let board = sac_sim::campaign::draw_plan(&p, &spec, seed).unwrap().board;
        let d = spec.factors::<2>([0.0, 0.0], seed);
        assert_eq!(board.velocity, p.board.velocity);
        assert_eq!(board.velocity_cutoff_hz, Some([50.0, 50.0]));
        assert_eq!(board.bandwidth_hz, Some([100.0 * d.bandwidth; 2]));
        assert_eq!(board.delay_steps, d.sensor_delay_steps.unwrap());
    }
    let csv = fs::read_to_string(dir.join("all/runs.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(
        header
            .ends_with(",diverged_at_s,sensor_delay_steps,jitter_s,bandwidth_scale,counts_per_rev"),
        "{header}"
    );
    let mut delays = std::collections::BTreeSet::new();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let v = |k: usize| cells[cells.len() - 4 + k].parse::<f64>().unwrap();
        let (delay, jitter, scale, counts) = (v(0), v(1), v(2), v(3));
        assert!(
            delay.fract() == 0.0 && (0.0..=3.0).contains(&delay),
            "{line}"
        );
        assert!(
            (0.0..2e-4).contains(&jitter) && (0.5..2.0).contains(&scale),
            "{line}"
        );
        assert!(
            counts.fract() == 0.0 && (1024.0..=65536.0).contains(&counts),
            "{line}"
        );
        delays.insert(delay as u32);
    }
    assert!(delays.len() > 1, "the delay varies across runs");
    // Without the board's draws the columns are the ones every campaign had.
    fs::write(
        &file,
        paper(2.0, "", "[campaign]\nmass_scale = [0.9, 1.1]\n"),
    )
    .unwrap();
    let plain = path("plain");
    assert_eq!(go(&["--out", &plain]), 0);
    let header = fs::read_to_string(dir.join("plain/runs.csv")).unwrap();
    assert!(header.lines().next().unwrap().ends_with(",diverged_at_s"));
    fs::remove_dir_all(&dir).unwrap();
}
