//! The paper scenario end to end, through the harness: the paper's qualitative findings hold,
//! gains stay within what σ-modification allows, and runs are byte-for-byte reproducible.
#![allow(clippy::unwrap_used, clippy::indexing_slicing)] // test helpers on known-good fixtures

use sac_sim::log::{CSV_HEADER, Row};
use sac_sim::output::CsvLog;
use sac_sim::run::{ControllerName, Run, RunOptions, run_all, simulate_named};
use sac_sim::scenario::{LoadedScenario, Prepared};

fn paper_runs() -> (Prepared, Vec<Run>) {
    let prepared = LoadedScenario::paper().prepare().unwrap();
    let runs = run_all(&prepared, &[ControllerName::Dsac, ControllerName::Dmsac]).unwrap();
    // Every step is kept for the figures of a run this short: the bound below sees them all.
    assert!(
        runs.iter()
            .all(|r| r.rows.len() == 60_001 && r.figure_stride == 1)
    );
    (prepared, runs)
}

#[test]
fn dsac_beats_dmsac_and_dmsac_improves_corner_by_corner() {
    let (_, runs) = paper_runs();
    let (dsac, dmsac) = (&runs[0].metrics, &runs[1].metrics);
    assert_eq!(dsac.steps, 60_001);
    for k in 0..3 {
        assert!(
            dsac.overshoot()[k] < dmsac.overshoot()[k],
            "corner {}: {dsac:?} vs {dmsac:?}",
            k + 1
        );
    }
    // The paper: DMSAC's overshoot decreases at each change of direction as its gains grow.
    assert!(
        dmsac.overshoot()[0] > dmsac.overshoot()[1] && dmsac.overshoot()[1] > dmsac.overshoot()[2],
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
                r.pm.at(0) - r.p.at(0),
                r.pm.at(1) - r.p.at(1),
                r.pm_dot.at(0) - r.p_dot.at(0),
                r.pm_dot.at(1) - r.p_dot.at(1),
            ];
            (e[i] * signal(r)[i]).abs()
        })
        .fold(0.0, f64::max)
}

/// σ-modification bounds each gain element: |k_P,i| ≤ γ_P,i max|r_i| and, the Tustin element
/// being a stable filter of DC gain γ_I,i/σ_i, |k_I,i| ≤ γ_I,i max|r_i| / σ_i, where r_i is the
/// element's regressor e_i × signal_i (docs/model.md §5). Each element's largest value over the
/// run must respect its own bound.
/// One adaptive gain: its γ_P, γ_I, σ and the signal its regressor multiplies the error with.
/// The rates are `[positions, velocities]`: channel i of `[x, y, ẋ, ẏ]` is `[i / 2][i % 2]`.
type GainGroup = (
    [[f64; 2]; 2],
    [[f64; 2]; 2],
    [[f64; 2]; 2],
    fn(&Row) -> [f64; 4],
);

fn check_bounds(run: &Run, groups: &[GainGroup]) {
    assert_eq!(run.max_abs_gains.len(), 8 * groups.len());
    for (g, (gp, gi, sigma, signal)) in groups.iter().enumerate() {
        for i in 0..4 {
            let r = max_regressor(&run.rows, i, *signal);
            let (kp, ki) = (
                run.max_abs_gains[8 * g + i],
                run.max_abs_gains[8 * g + 4 + i],
            );
            let (c, a) = (i / 2, i % 2);
            let (bp, bi) = (gp[c][a] * r, gi[c][a] * r / sigma[c][a]);
            assert!(
                kp.is_finite() && kp <= bp * (1.0 + 1e-12),
                "{} group {g} channel {i}: |k_P| {kp} > {bp}",
                run.controller
            );
            assert!(
                ki.is_finite() && ki <= bi * (1.0 + 1e-12),
                "{} group {g} channel {i}: |k_I| {ki} > {bi}",
                run.controller
            );
        }
    }
}

#[test]
fn every_gain_stays_within_its_sigma_modification_bound() {
    let (p, runs) = paper_runs();
    let dsac = p.dsac.unwrap();
    let d = dsac.params();
    let e: fn(&Row) -> [f64; 4] = |r| {
        [
            r.pm.at(0) - r.p.at(0),
            r.pm.at(1) - r.p.at(1),
            r.pm_dot.at(0) - r.p_dot.at(0),
            r.pm_dot.at(1) - r.p_dot.at(1),
        ]
    };
    let x_m: fn(&Row) -> [f64; 4] = |r| [r.pm.at(0), r.pm.at(1), r.pm_dot.at(0), r.pm_dot.at(1)];
    let u_m: fn(&Row) -> [f64; 4] = |r| [r.pd.at(0), r.pd.at(1), r.pd_dot.at(0), r.pd_dot.at(1)];
    check_bounds(
        &runs[0],
        &[
            (d.gamma_pe, d.gamma_ie, d.sigma_e, e),
            (d.gamma_px, d.gamma_ix, d.sigma_x, x_m),
            (d.gamma_pu, d.gamma_iu, d.sigma_u, u_m),
        ],
    );
    let m = p.dmsac.unwrap();
    let m = m.params();
    check_bounds(&runs[1], &[(m.gamma_pe, m.gamma_ie, m.sigma_e, e)]);
    // The bound is not vacuous: the gains move well away from zero.
    assert!(runs.iter().all(|r| r.max_abs_gain() > 1.0));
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
    )
    .unwrap();
    let [dsac, fuzzy, dmsac] = [&runs[0].metrics, &runs[1].metrics, &runs[2].metrics];
    assert!(dsac.rms_error_m < fuzzy.rms_error_m && fuzzy.rms_error_m < dmsac.rms_error_m);
    for k in 0..3 {
        assert!(
            dsac.overshoot()[k] < fuzzy.overshoot()[k]
                && fuzzy.overshoot()[k] < dmsac.overshoot()[k]
        );
        assert!(
            (fuzzy.overshoot()[k] - 0.100).abs() < 0.005,
            "fuzzy corner {}: {}",
            k + 1,
            fuzzy.overshoot()[k]
        );
    }
    assert!(runs[1].max_abs_gain().is_finite());
}

#[test]
fn the_same_scenario_gives_byte_identical_csv() {
    let dir = std::env::temp_dir().join(format!("sac-sim-determinism-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = LoadedScenario::paper().prepare().unwrap();
    let options = RunOptions {
        faults: None,
        figure_rows: 0,
    };
    for name in [ControllerName::Dsac, ControllerName::Dmsac] {
        let texts: Vec<Vec<u8>> = ["a.csv", "b.csv"]
            .iter()
            .map(|f| {
                let path = dir.join(f);
                let mut log = CsvLog::create(&path, &p.layout).unwrap();
                simulate_named(&p, name, options, Some(&mut log))
                    .unwrap()
                    .unwrap();
                log.finish().unwrap();
                std::fs::read(&path).unwrap()
            })
            .collect();
        assert!(texts[0] == texts[1], "{name} CSV differs between runs");
        let text = String::from_utf8(texts[0].clone()).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(CSV_HEADER));
        assert_eq!(lines.count(), 60_001);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The paper case is pinned to the bit: the CSV logs and `metrics.json` of the paper scenario
/// hash (FNV-1a 64, `sac_scalar::fnv1a64`) to the digests of the files the harness wrote before
/// the controllers were made generic over joints and task axes (commit 2ddf1f0, two-link types
/// throughout). Generalising the core must not move a single bit of the paper's study; a change
/// that does (an operation reordered in the reference model, the gains or the torque) fails here.
#[test]
fn the_paper_case_writes_the_bytes_it_wrote_before_the_generic_core() {
    let dir = std::env::temp_dir().join(format!("sac-sim-pinned-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let p = LoadedScenario::paper().prepare().unwrap();
    let options = RunOptions {
        faults: None,
        figure_rows: 0,
    };
    let pinned = [
        (
            ControllerName::Dsac,
            0x926c_0994_baf0_60df_u64,
            18_580_659_usize,
        ),
        (ControllerName::Dmsac, 0x257a_c5d2_bc96_6e3c, 18_577_251),
        (ControllerName::Fuzzy, 0xafbf_1969_874a_d71d, 18_653_471),
    ];
    let mut runs = Vec::new();
    for (name, digest, bytes) in pinned {
        let path = dir.join(format!("{name}.csv"));
        let mut log = CsvLog::create(&path, &p.layout).unwrap();
        runs.push(
            simulate_named(&p, name, options, Some(&mut log))
                .unwrap()
                .unwrap(),
        );
        log.finish().unwrap();
        let text = std::fs::read(&path).unwrap();
        assert_eq!(text.len(), bytes, "{name}.csv length");
        assert_eq!(sac_scalar::fnv1a64(&text), digest, "{name}.csv digest");
    }
    let metrics = dir.join("metrics.json");
    sac_sim::output::write_metrics(&metrics, &runs, false).unwrap();
    let text = std::fs::read(&metrics).unwrap();
    assert_eq!(
        sac_scalar::fnv1a64(&text),
        0xadc9_a27b_3f46_0890,
        "metrics.json digest"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
