//! The paper scenario end to end, through the harness: the paper's qualitative findings hold,
//! gains stay within what σ-modification allows, and runs are byte-for-byte reproducible.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)] // test helpers on known-good fixtures

use sac_sim::output::write_csv;
use sac_sim::run::{CSV_HEADER, ControllerName, Row, Run, run_all};
use sac_sim::scenario::{LoadedScenario, Prepared};

fn paper_runs() -> (Prepared, Vec<Run>) {
    let prepared = LoadedScenario::paper().prepare().unwrap();
    let runs = run_all(&prepared, &[ControllerName::Dsac, ControllerName::Dmsac]);
    (prepared, runs)
}

#[test]
fn dsac_beats_dmsac_and_dmsac_improves_corner_by_corner() {
    let (_, runs) = paper_runs();
    let (dsac, dmsac) = (&runs[0].metrics, &runs[1].metrics);
    assert_eq!(dsac.steps, 60_001);
    for k in 0..3 {
        assert!(
            dsac.overshoot_m[k] < dmsac.overshoot_m[k],
            "corner {}: {dsac:?} vs {dmsac:?}",
            k + 1
        );
    }
    // The paper: DMSAC's overshoot decreases at each change of direction as its gains grow.
    assert!(
        dmsac.overshoot_m[0] > dmsac.overshoot_m[1] && dmsac.overshoot_m[1] > dmsac.overshoot_m[2],
        "{dmsac:?}"
    );
    assert!(dsac.rms_error_m < dmsac.rms_error_m);
    assert!(dsac.max_error_m < dmsac.max_error_m);
}

/// The largest |regressor| of channel `i` with the signal `signal(row)` the gain multiplies.
fn max_regressor(rows: &[Row], i: usize, signal: fn(&Row) -> [f64; 4]) -> f64 {
    rows.iter()
        .map(|r| {
            let e = [
                r.xm - r.x,
                r.ym - r.y,
                r.xm_dot - r.x_dot,
                r.ym_dot - r.y_dot,
            ];
            (e[i] * signal(r)[i]).abs()
        })
        .fold(0.0, f64::max)
}

/// σ-modification bounds each gain element: |k_P| ≤ γ_P max|r| and, the Tustin element being a
/// stable filter of DC gain γ_I/σ, |k_I| ≤ γ_I max|r| / σ. Every logged gain must respect it.
#[test]
fn every_gain_stays_within_its_sigma_modification_bound() {
    let (p, runs) = paper_runs();
    let dsac = p.dsac.unwrap();
    let d = dsac.params();
    let e: fn(&Row) -> [f64; 4] = |r| {
        [
            r.xm - r.x,
            r.ym - r.y,
            r.xm_dot - r.x_dot,
            r.ym_dot - r.y_dot,
        ]
    };
    let x_m: fn(&Row) -> [f64; 4] = |r| [r.xm, r.ym, r.xm_dot, r.ym_dot];
    let u_m: fn(&Row) -> [f64; 4] = |r| [r.xd, r.yd, r.xd_dot, r.yd_dot];
    let groups = [
        (d.gamma_pe, d.gamma_ie, d.sigma_e, e),
        (d.gamma_px, d.gamma_ix, d.sigma_x, x_m),
        (d.gamma_pu, d.gamma_iu, d.sigma_u, u_m),
    ];
    let mut bound = 0.0_f64;
    for (gp, gi, sigma, signal) in groups {
        for i in 0..4 {
            let r = max_regressor(&runs[0].rows, i, signal);
            bound = bound.max(gp[i] * r).max(gi[i] * r / sigma[i]);
        }
    }
    let g = runs[0].max_abs_gain;
    assert!(
        g.is_finite() && g > 0.0 && g <= bound,
        "DSAC max |gain| {g} vs bound {bound}"
    );
    let m = p.dmsac.unwrap();
    let m = m.params();
    let mut bound = 0.0_f64;
    for i in 0..4 {
        let r = max_regressor(&runs[1].rows, i, e);
        bound = bound
            .max(m.gamma_pe[i] * r)
            .max(m.gamma_ie[i] * r / m.sigma_e[i]);
    }
    let g = runs[1].max_abs_gain;
    assert!(
        g.is_finite() && g > 0.0 && g <= bound,
        "DMSAC max |gain| {g} vs bound {bound}"
    );
}

/// The paper's ranking: DSAC best, fuzzy second, DMSAC third — by RMS error and at every corner;
/// and the tuned h_i give the fuzzy controller the paper's 0.100 m overshoot.
#[test]
fn the_paper_ranking_holds_with_the_fuzzy_controller() {
    let prepared = LoadedScenario::paper().prepare().unwrap();
    let runs = run_all(
        &prepared,
        &[
            ControllerName::Dsac,
            ControllerName::Fuzzy,
            ControllerName::Dmsac,
        ],
    );
    let [dsac, fuzzy, dmsac] = [&runs[0].metrics, &runs[1].metrics, &runs[2].metrics];
    assert!(dsac.rms_error_m < fuzzy.rms_error_m && fuzzy.rms_error_m < dmsac.rms_error_m);
    for k in 0..3 {
        assert!(
            dsac.overshoot_m[k] < fuzzy.overshoot_m[k]
                && fuzzy.overshoot_m[k] < dmsac.overshoot_m[k]
        );
        assert!(
            (fuzzy.overshoot_m[k] - 0.100).abs() < 0.005,
            "fuzzy corner {}: {}",
            k + 1,
            fuzzy.overshoot_m[k]
        );
    }
    assert!(runs[1].max_abs_gain.is_finite());
}

#[test]
fn the_same_scenario_gives_byte_identical_csv() {
    let dir = std::env::temp_dir().join(format!("sac-sim-determinism-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (_, first) = paper_runs();
    let (_, second) = paper_runs();
    for (a, b) in first.iter().zip(&second) {
        let (pa, pb) = (dir.join("a.csv"), dir.join("b.csv"));
        write_csv(&pa, a).unwrap();
        write_csv(&pb, b).unwrap();
        let (ta, tb) = (std::fs::read(&pa).unwrap(), std::fs::read(&pb).unwrap());
        assert!(ta == tb, "{} CSV differs between runs", a.controller);
        let text = String::from_utf8(ta).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(CSV_HEADER));
        assert_eq!(lines.count(), 60_001);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
