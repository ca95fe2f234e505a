//! Tunes the fuzzy controller's output scaling gains h_i (eq. 30), which the paper does not
//! give, to its reported corner overshoot of 0.100 m (docs/model.md §7–8).
//!
//! ```sh
//! cargo run --release --example fuzzy_sweep            # target 0.100 m
//! cargo run --release --example fuzzy_sweep -- 0.12    # another target overshoot [m]
//! ```
//!
//! The scenario is the paper's: `SquarePath::paper()`, T = 1 ms, 60 s (60 001 steps), positive
//! elbow, `ArmParams::paper()`, the universes of `FuzzyParams::paper()`, table evaluation. By the
//! x/y symmetry of the task h₁ = h₂ =: h_p (position channels) and h₃ = h₄ =: h_v (velocity
//! channels).
//!
//! The overshoot alone does not fix both: it is ≈ 0.100 m along a whole curve in the
//! (h_p, h_v) plane (stiff and lightly damped to soft and well damped). So the sweep walks that
//! curve — for each h_p of a logarithmic grid it bisects h_v (in log scale) until the mean of the
//! three overshoots equals the target — and picks the point of the curve with the lowest RMS
//! position error: the strongest fuzzy controller consistent with the paper's report, so that
//! the comparison with DSAC does not handicap it. It prints the curve, the choice (table and
//! exact evaluation) and DSAC and DMSAC for the paper's ranking.
//!
//! Every run goes through the harness's own closed loop and metrics (`sac_sim::run::simulate`):
//! overshoot at corners 1..3 and RMS error as docs/model.md §8 defines them. A run that diverges
//! gets an infinite RMS.

use std::error::Error;

use sac_adapt::{Controller, DmsacParams, DsacParams, Evaluation, FuzzyParams};
use sac_plant::{ArmParams, TwoLinkArm};
use sac_sim::run::{ControllerName, GainSize, RunOptions, simulate};
use sac_sim::scenario::{LoadedScenario, Prepared};

/// What a run of the paper scenario gives.
struct Metrics {
    /// Overshoot at corners 1, 2, 3 \[m\].
    overshoot: [f64; 3],
    /// RMS of the distance to the desired path point \[m\]; infinite if the run diverged.
    rms: f64,
}

impl Metrics {
    fn mean_overshoot(&self) -> f64 {
        self.overshoot.iter().sum::<f64>() / 3.0
    }

    fn print(&self, name: &str) {
        let [a, b, c] = self.overshoot;
        println!(
            "{name:<46} overshoot {a:.4} {b:.4} {c:.4} m   RMS {:.5} m",
            self.rms
        );
    }
}

/// Runs `controller` on the paper scenario and measures it.
fn run<C>(controller: &C, paper: &Prepared) -> Result<Metrics, Box<dyn Error>>
where
    C: Controller<f64>,
    C::Gains: GainSize,
{
    let options = RunOptions {
        faults: None,
        figure_rows: 0,
    };
    let r = simulate(controller, paper, ControllerName::Fuzzy, options, None)?;
    let rms = r.metrics.rms_error_m;
    Ok(Metrics {
        overshoot: r.metrics.overshoot(),
        rms: if rms.is_finite() && !r.diverged() {
            rms
        } else {
            f64::INFINITY
        },
    })
}

/// The fuzzy controller with h = [h_p, h_p, h_v, h_v] on the paper scenario.
fn fuzzy(h: [f64; 2], evaluation: Evaluation, paper: &Prepared) -> Result<Metrics, Box<dyn Error>> {
    let params = FuzzyParams {
        output_scale: [[h[0]; 2], [h[1]; 2]],
        evaluation,
        ..FuzzyParams::paper()
    };
    run(&params.build(paper.arm)?, paper)
}

/// The h_v ∈ [lo, hi] at which the mean overshoot equals `target` for this h_p (it falls as h_v
/// grows), by bisection in log scale; `None` if [lo, hi] does not bracket it.
fn solve_h_v(h_p: f64, target: f64, paper: &Prepared) -> Result<Option<f64>, Box<dyn Error>> {
    let (mut lo, mut hi) = (4.0_f64, 4000.0_f64);
    let above = |h_v: f64| -> Result<bool, Box<dyn Error>> {
        let m = fuzzy([h_p, h_v], Evaluation::Table, paper)?;
        Ok(m.rms.is_finite() && m.mean_overshoot() > target)
    };
    if !above(lo)? || above(hi)? {
        return Ok(None);
    }
    for _ in 0..14 {
        let mid = (lo * hi).sqrt();
        if above(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Some((lo * hi).sqrt()))
}

fn main() -> Result<(), Box<dyn Error>> {
    let target: f64 = match std::env::args().nth(1) {
        Some(s) => s.parse()?,
        None => 0.1,
    };
    let arm = TwoLinkArm::new(ArmParams::paper())?;
    let prepared = LoadedScenario::paper().prepare()?;
    println!("the curve mean overshoot = {target} m:");
    let mut best: Option<([f64; 2], f64)> = None;
    for i in 0..=20 {
        let h_p = 50.0 * 2.0_f64.powf(f64::from(i) / 2.0);
        let Some(h_v) = solve_h_v(h_p, target, &prepared)? else {
            println!("  h_p {h_p:8.1}: no h_v in [4, 4000] reaches it");
            continue;
        };
        let m = fuzzy([h_p, h_v], Evaluation::Table, &prepared)?;
        m.print(&format!("  h_p {h_p:8.1}  h_v {h_v:7.1}"));
        if best.is_none_or(|(_, rms)| m.rms < rms) {
            best = Some(([h_p, h_v], m.rms));
        }
    }
    let Some((h, _)) = best else {
        return Err("no (h_p, h_v) reaches the target".into());
    };
    println!(
        "\nlowest RMS on the curve: h = [{0:.0}, {0:.0}, {1:.1}, {1:.1}]",
        h[0], h[1]
    );
    fuzzy(h, Evaluation::Table, &prepared)?.print("fuzzy, table");
    fuzzy(h, Evaluation::Exact, &prepared)?.print("fuzzy, exact");
    let paper = FuzzyParams::<f64>::paper();
    run(&paper.build(arm)?, &prepared)?.print(&format!("fuzzy, paper() {:?}", paper.output_scale));
    run(&DsacParams::paper().build(arm)?, &prepared)?.print("DSAC, paper()");
    run(&DmsacParams::paper().build(arm)?, &prepared)?.print("DMSAC, paper()");
    Ok(())
}
