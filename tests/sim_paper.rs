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

/// One number of the paper result table (README.md, "The paper's result"): which quantity, the
/// value the table prints and its printed decimals. The tolerance is half a unit of the last
/// printed digit, so a value within it prints as the table does and one outside it does not.
struct Printed {
    quantity: &'static str,
    value: f64,
    decimals: usize,
}

impl Printed {
    const fn new(quantity: &'static str, value: f64, decimals: usize) -> Self {
        Self {
            quantity,
            value,
            decimals,
        }
    }

    fn tolerance(&self) -> f64 {
        0.5 * 10f64.powi(-i32::try_from(self.decimals).unwrap())
    }

    /// Asserts `actual` is the printed value to the printed precision, naming the number.
    fn check(&self, controller: &str, actual: f64, source: &str) {
        let tol = self.tolerance();
        assert!(
            (actual - self.value).abs() <= tol,
            "{controller} {}: {actual} moved off {:.*} ± {tol} ({source})",
            self.quantity,
            self.decimals,
            self.value
        );
    }
}

/// Where the table's reproduction values come from: the documented reproduction itself.
const REPRODUCTION: &str = "README.md's paper result table, our reproduction";

/// One row of the result table: the controller's name there, the paper's overshoot column as
/// printed, and its numbers.
struct TableRow {
    name: &'static str,
    controller: ControllerName,
    paper_overshoot: &'static str,
    overshoot: [Printed; 3],
    rms_error: Printed,
    rms_model_error: Printed,
    max_error: Printed,
    peak_torque: [Printed; 2],
}

/// The paper result table as the README prints it (`cargo xtask sim` on
/// `crates/sim/scenarios/paper.toml`). Changing a value here means changing the README's table
/// with it: [`the_docs_print_the_paper_table_this_test_computes`] compares the two.
const PAPER_TABLE: [TableRow; 3] = [
    TableRow {
        name: "DSAC",
        controller: ControllerName::Dsac,
        paper_overshoot: "\"no overshoots\"",
        overshoot: [
            Printed::new("overshoot at corner 1 [m]", 0.066, 3),
            Printed::new("overshoot at corner 2 [m]", 0.066, 3),
            Printed::new("overshoot at corner 3 [m]", 0.065, 3),
        ],
        rms_error: Printed::new("RMS error |p − p_d| [m]", 0.0067, 4),
        rms_model_error: Printed::new("RMS error against the model |p − p_m| [m]", 0.0031, 4),
        max_error: Printed::new("max error |p − p_d| [m]", 0.085, 3),
        peak_torque: [
            Printed::new("peak |τ1| [N·m]", 646.0, 0),
            Printed::new("peak |τ2| [N·m]", 108.0, 0),
        ],
    },
    TableRow {
        name: "Fuzzy (table)",
        controller: ControllerName::Fuzzy,
        paper_overshoot: "0.100 at each corner",
        overshoot: [
            Printed::new("overshoot at corner 1 [m]", 0.100, 3),
            Printed::new("overshoot at corner 2 [m]", 0.100, 3),
            Printed::new("overshoot at corner 3 [m]", 0.100, 3),
        ],
        rms_error: Printed::new("RMS error |p − p_d| [m]", 0.0120, 4),
        rms_model_error: Printed::new("RMS error against the model |p − p_m| [m]", 0.0083, 4),
        max_error: Printed::new("max error |p − p_d| [m]", 0.128, 3),
        peak_torque: [
            Printed::new("peak |τ1| [N·m]", 291.0, 0),
            Printed::new("peak |τ2| [N·m]", 44.0, 0),
        ],
    },
    TableRow {
        name: "DMSAC",
        controller: ControllerName::Dmsac,
        paper_overshoot: "0.151 / 0.129 / 0.104",
        overshoot: [
            Printed::new("overshoot at corner 1 [m]", 0.292, 3),
            Printed::new("overshoot at corner 2 [m]", 0.285, 3),
            Printed::new("overshoot at corner 3 [m]", 0.269, 3),
        ],
        rms_error: Printed::new("RMS error |p − p_d| [m]", 0.0780, 4),
        rms_model_error: Printed::new("RMS error against the model |p − p_m| [m]", 0.0773, 4),
        max_error: Printed::new("max error |p − p_d| [m]", 0.359, 3),
        peak_torque: [
            Printed::new("peak |τ1| [N·m]", 34.0, 0),
            Printed::new("peak |τ2| [N·m]", 11.0, 0),
        ],
    },
];

impl TableRow {
    /// The row as the README's markdown table prints it.
    fn markdown(&self) -> String {
        let f = |p: &Printed| format!("{:.*}", p.decimals, p.value);
        let [o1, o2, o3] = &self.overshoot;
        let [t1, t2] = &self.peak_torque;
        format!(
            "| {} | {} / {} / {} | {} | {} | {} | {} | {} / {} |",
            self.name,
            f(o1),
            f(o2),
            f(o3),
            self.paper_overshoot,
            f(&self.rms_error),
            f(&self.rms_model_error),
            f(&self.max_error),
            f(t1),
            f(t2)
        )
    }
}

fn paper_runs_all() -> Vec<Run> {
    let prepared = LoadedScenario::paper().prepare().unwrap();
    run_all(&prepared, &PAPER_TABLE.map(|r| r.controller)).unwrap()
}

/// Every number of the paper result table, each to its printed precision, with the quantity
/// named when one moves. These values are the documented reproduction (what the README
/// publishes); the digests of [`the_paper_case_writes_the_bytes_it_wrote_before_the_generic_core`]
/// are the second, bit-level check of the same runs.
#[test]
fn the_paper_table_holds_to_its_printed_digits() {
    let runs = paper_runs_all();
    for (row, run) in PAPER_TABLE.iter().zip(&runs) {
        assert_eq!(run.controller, row.controller);
        let m = &run.metrics;
        assert!(m.diverged_at_s.is_none(), "{}: diverged: {m:?}", row.name);
        for (p, actual) in row.overshoot.iter().zip(m.overshoot()) {
            p.check(row.name, actual, REPRODUCTION);
        }
        row.rms_error.check(row.name, m.rms_error_m, REPRODUCTION);
        row.rms_model_error
            .check(row.name, m.rms_model_error_m, REPRODUCTION);
        row.max_error.check(row.name, m.max_error_m, REPRODUCTION);
        let peaks = m.peak_torque_nm.as_slice();
        assert_eq!(peaks.len(), 2, "{}: peak torques {peaks:?}", row.name);
        for (p, &actual) in row.peak_torque.iter().zip(peaks) {
            p.check(row.name, actual, REPRODUCTION);
        }
    }
}

/// The one number of the table that the paper itself gives and that we reproduce: the fuzzy
/// controller's 0.100 m overshoot at each change of direction (the paper's figures of case 2
/// and their text). Our h_i were fitted to it (docs/paper.md), so this holds the fit, to the
/// paper's printed three decimals. The paper's DMSAC overshoots (0.151 / 0.129 / 0.104 m) are
/// not reproduced (docs/paper.md says why); only their order is, in
/// [`dsac_beats_dmsac_and_dmsac_improves_corner_by_corner`].
#[test]
fn the_fuzzy_overshoot_is_the_papers_to_its_printed_digits() {
    let prepared = LoadedScenario::paper().prepare().unwrap();
    let runs = run_all(&prepared, &[ControllerName::Fuzzy]).unwrap();
    let paper = "the paper: fuzzy 0.100 m at each direction change (case 2 figures)";
    for (printed, actual) in PAPER_TABLE[1]
        .overshoot
        .iter()
        .zip(runs[0].metrics.overshoot())
    {
        Printed::new(printed.quantity, 0.100, 3).check("fuzzy", actual, paper);
    }
}

/// The README and docs/paper.md print exactly the rows [`PAPER_TABLE`] holds, so the published
/// table cannot drift from the values the test above checks.
#[test]
fn the_docs_print_the_paper_table_this_test_computes() {
    for page in ["README.md", "docs/paper.md"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(page);
        let text = std::fs::read_to_string(path).unwrap();
        for row in &PAPER_TABLE {
            let line = row.markdown();
            assert!(
                text.lines().any(|l| l.trim() == line),
                "{page} lacks the paper table's {} row, which the test holds as\n{line}",
                row.name
            );
        }
    }
}

/// The paper's figures in docs/ are what `cargo xtask sim` writes today, byte for byte: the
/// command line runs the paper scenario into a fresh directory, and each copy in `docs/figures/`
/// must equal its output (PNG rendering is deterministic: a bundled font, no system library).
#[test]
fn the_paper_figures_in_docs_are_the_harness_output() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("sac-sim-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("paper");
    let scenario = root.join("crates/sim/scenarios/paper.toml");
    let code = sac_sim::cli::main_with([
        "sac-sim",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "sac-sim on paper.toml");
    for name in [
        "dsac-path.png",
        "fuzzy-path.png",
        "dmsac-path.png",
        "comparison.png",
        "fuzzy-membership.png",
    ] {
        let written = std::fs::read(out.join(name)).unwrap();
        let copy = std::fs::read(root.join("docs/figures").join(name)).unwrap();
        assert!(
            written == copy,
            "docs/figures/{name} is not what `cargo xtask sim` writes now: copy \
             target/sim/paper/{name} over it"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
