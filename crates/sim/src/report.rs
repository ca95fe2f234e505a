//! The results table (terminal and Markdown) and `report.md`.

use std::fmt::Write as _;

use crate::run::Run;
use crate::scenario::LoadedScenario;

/// The paper's reported overshoots as a table cell, or "—" where the scenario is not the paper's.
fn paper_cell(run: &Run, is_paper: bool) -> String {
    if !is_paper {
        return "—".into();
    }
    let o = run.controller.paper_overshoot();
    if o == [0.0; 3] {
        "none reported".into()
    } else {
        format!("{:.3} / {:.3} / {:.3}", o[0], o[1], o[2])
    }
}

/// The results as a Markdown table (also printed to the terminal).
pub fn table(runs: &[Run], is_paper: bool) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| controller | overshoot c1 / c2 / c3 [m] | paper's overshoot [m] | RMS error [m] | max error [m] | RMS vs model [m] | peak {} [N·m] |",
        torque_columns(runs)
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for r in runs {
        let m = &r.metrics;
        let _ = writeln!(
            s,
            "| {}{} | {} | {} | {:.4} | {:.4} | {:.4} | {} |",
            r.controller.label(),
            r.metrics
                .diverged_at_s
                .map_or(String::new(), |t| format!(" (diverged at {t} s)")),
            m.overshoot_m.map_or("—".to_string(), |o| format!(
                "{:.3} / {:.3} / {:.3}",
                o[0], o[1], o[2]
            )),
            paper_cell(r, is_paper),
            m.rms_error_m,
            m.max_error_m,
            m.rms_model_error_m,
            joined(m.peak_torque_nm.as_slice(), 1),
        );
    }
    for r in runs {
        if let Some(t) = r.metrics.diverged_at_s {
            let _ = writeln!(
                s,
                "\n**{} diverged at t = {t} s** and stopped there: its metrics cover the {} steps before (0 to {t} s), not the whole run.",
                r.controller.label(),
                r.metrics.steps
            );
        }
    }
    s
}

/// `report.md`: the table, the figures, the scenario that produced them.
pub fn report(scenario: &LoadedScenario, runs: &[Run], steps: u32) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Simulation report: `{}`\n", scenario.file());
    let _ = writeln!(
        s,
        "{} step(s) per run at dt = {} s. Overshoot: the largest distance the end-effector goes past a \
         corner along the incoming direction, over the following side. Errors: |p − p_d| against the \
         desired point; \"vs model\": against the reference model.\n",
        steps, scenario.scenario.sim.dt
    );
    s.push_str(&table(runs, scenario.is_paper()));
    for r in runs {
        let c = r.controller.as_str();
        let _ = writeln!(s, "\n## {}\n", r.controller.label());
        let _ = writeln!(s, "![{} path]({c}-path.png)\n", r.controller.label());
        let _ = writeln!(s, "![{} errors]({c}-errors.png)", r.controller.label());
    }
    let _ = writeln!(s, "\n## All controllers\n\n![comparison](comparison.png)\n");
    let _ = writeln!(
        s,
        "## Scenario\n\n```toml\n{}\n```",
        scenario.source.text.trim_end()
    );
    s
}

/// `values` with `digits` decimals, separated by " / ".
pub fn joined(values: &[f64], digits: usize) -> String {
    values
        .iter()
        .map(|v| format!("{v:.digits$}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// "τ1 / τ2 / …", one per joint of the runs' arm.
fn torque_columns(runs: &[Run]) -> String {
    let joints = runs.first().map_or(2, |r| r.metrics.peak_torque_nm.len());
    (1..=joints)
        .map(|i| format!("τ{i}"))
        .collect::<Vec<_>>()
        .join(" / ")
}
