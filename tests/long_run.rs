//! One simulated hour: the paper scenario repeated for 60 laps (3.6 M steps per controller).
//! Every gain must stay bounded — the σ-modification at work — and the tracking error must not
//! grow lap over lap.
//!
//! Tolerances: the largest |gain element| over the last 10 laps may exceed the largest over laps
//! 1–10 by at most 2 %, and the mean per-lap RMS position error of the last 5 laps may exceed that
//! of laps 2–6 by at most 2 % (lap 1 starts from zero gains and is left out).
#![allow(clippy::indexing_slicing)] // per-lap tables of known length
#![allow(clippy::unwrap_used)]

use sac_adapt::Controller;
use sac_closed_loop::ClosedLoop;
use sac_plant::Kinematics;
use sac_sim::run::GainSize;
use sac_sim::scenario::{LoadedScenario, PAPER_TOML, Prepared};

const LAPS: usize = 60;

fn hour_long() -> Prepared {
    let toml = PAPER_TOML
        .replacen("duration = 60.0", "duration = 3600.0", 1)
        .replacen("# laps = 1 ", "laps = 60 ", 1);
    assert!(toml.contains("laps = 60") && toml.contains("duration = 3600.0"));
    let p = LoadedScenario::parse("hour.toml", "hour", &toml)
        .unwrap()
        .prepare()
        .unwrap();
    assert_eq!(p.steps, 3_600_001);
    assert_eq!(p.path.square().unwrap().laps(), 60);
    p
}

/// Per lap: the RMS of |p − p_d| and the largest |gain element|.
fn laps<C>(controller: &C, p: &Prepared) -> (Vec<f64>, Vec<f64>)
where
    C: Controller<f64>,
    C::Gains: GainSize,
{
    let square = p.path.square().unwrap();
    let per_lap = (square.period() / p.dt).round() as u32;
    let mut sim = ClosedLoop::start(controller, &p.arm, square, p.dt, p.start).unwrap();
    let (mut rms, mut gain) = (vec![0.0; LAPS], vec![0.0_f64; LAPS]);
    for lap in 0..LAPS {
        let mut sq = 0.0;
        let mut elements = vec![0.0_f64; C::Gains::ELEMENTS];
        for _ in 0..per_lap {
            let s = sim.step();
            let e = (p.arm.position(&s.arm.q) - s.u_m.column(0)).norm();
            assert!(e.is_finite(), "lap {lap}: non-finite state");
            sq += e * e;
            s.out.gains.raise_max(&mut elements);
        }
        gain[lap] = elements.iter().copied().fold(0.0, f64::max);
        rms[lap] = (sq / f64::from(per_lap)).sqrt();
    }
    (rms, gain)
}

fn check(name: &str, rms: &[f64], gain: &[f64]) {
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let early = mean(&rms[1..6]);
    let late = mean(&rms[LAPS - 5..]);
    let gain_early = gain[..10].iter().copied().fold(0.0, f64::max);
    let gain_late = gain[LAPS - 10..].iter().copied().fold(0.0, f64::max);
    eprintln!(
        "{name}: per-lap RMS error lap 1 {:.6} m, laps 2-6 {early:.6} m, laps 56-60 {late:.6} m; \
         max |gain| laps 1-10 {gain_early:.4}, laps 51-60 {gain_late:.4}",
        rms[0]
    );
    assert!(gain.iter().all(|g| g.is_finite()), "{name}: {gain:?}");
    assert!(
        gain_late <= 1.02 * gain_early,
        "{name}: gains grow: {gain_early} -> {gain_late}"
    );
    assert!(
        late <= 1.02 * early,
        "{name}: the error grows lap over lap: {early} -> {late} ({rms:?})"
    );
}

#[test]
fn dsac_an_hour_long() {
    let p = hour_long();
    let (rms, gain) = laps(p.dsac.as_ref().unwrap(), &p);
    check("DSAC", &rms, &gain);
}

#[test]
fn dmsac_an_hour_long() {
    let p = hour_long();
    let (rms, gain) = laps(p.dmsac.as_ref().unwrap(), &p);
    check("DMSAC", &rms, &gain);
}

#[test]
fn fuzzy_an_hour_long() {
    let p = hour_long();
    let (rms, gain) = laps(p.fuzzy.as_ref().unwrap(), &p);
    check("Fuzzy", &rms, &gain);
}
