//! `[reference_model]` and the controller sections `[dsac]`, `[dmsac]`, `[fuzzy]`, built into the
//! controllers of `sac-adapt`.

use sac_adapt::{Dmsac, DmsacParams, Dsac, DsacParams, Evaluation, Fuzzy, FuzzyParams, Limits};
use sac_plant::{ParamError, TwoLinkArm};
use serde::Deserialize;

use super::faults::FaultsSection;
use super::{Bounds, ScenarioError, Source, param_error};
use crate::limits::{MAX_INPUT_RANGE, MAX_OMEGA_N, MAX_OMEGA_N_DT, MAX_SIGMA, MAX_WEIGHT, ZETA};
use crate::plan::FaultPlan;
use crate::source::Fixed;

/// `[reference_model]`
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReferenceModelSection {
    /// Natural frequency \[rad/s\].
    pub omega_n: f64,
    /// Damping ratio.
    pub zeta: f64,
}

/// `[dsac]`: the diagonals of the DSAC law's weighting matrices (docs/model.md §5).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct DsacSection {
    pub gamma_pe: Fixed<4>,
    pub gamma_ie: Fixed<4>,
    pub sigma_e: Fixed<4>,
    pub gamma_px: Fixed<4>,
    pub gamma_ix: Fixed<4>,
    pub sigma_x: Fixed<4>,
    pub gamma_pu: Fixed<4>,
    pub gamma_iu: Fixed<4>,
    pub sigma_u: Fixed<4>,
}

/// `[dmsac]`: the diagonals of the DMSAC law's matrices (docs/model.md §6, case 1).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct DmsacSection {
    pub gamma_pe: Fixed<4>,
    pub gamma_ie: Fixed<4>,
    pub sigma_e: Fixed<4>,
}

/// `[fuzzy]`: the paper's case 2 (eq. 30).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FuzzySection {
    /// Half widths of the input universes (m, m, m/s, m/s): g_i = 1 / input_range_i.
    pub input_range: Fixed<4>,
    /// The output scaling gains h_i.
    pub output_scale: Fixed<4>,
    /// Optional: `"exact"` or `"table"` (default).
    pub evaluation: Option<Evaluation>,
}

/// What every controller shares, validated once: the sample time, the reference model and the
/// limits (`[faults] torque_limit`, `gain_limit`).
#[derive(Clone, Copy, Debug)]
pub struct TrackingContext<'a> {
    src: &'a Source,
    dt: f64,
    omega_n: f64,
    zeta: f64,
    limits: Limits<f64>,
}

impl<'a> TrackingContext<'a> {
    /// Checks the reference model (ω_n, ζ and ω_n · dt) and gathers the limits.
    pub fn new(
        src: &'a Source,
        dt: f64,
        model: &ReferenceModelSection,
        faults: Option<&FaultsSection>,
        plan: Option<&FaultPlan>,
    ) -> Result<Self, ScenarioError> {
        let sec = "reference_model";
        Bounds::positive(MAX_OMEGA_N, "rad/s").check(src, sec, "omega_n", &[model.omega_n])?;
        Bounds::closed(ZETA.0, ZETA.1, "").check(src, sec, "zeta", &[model.zeta])?;
        if model.omega_n * dt > MAX_OMEGA_N_DT {
            return Err(src.error(
                sec,
                "omega_n",
                format!(
                    "omega_n × [sim] dt = {:.3e} is more than {MAX_OMEGA_N_DT}: the model would be sampled far slower than it moves",
                    model.omega_n * dt
                ),
            ));
        }
        let limits = Limits {
            torque: plan
                .and_then(|p| p.torque_limit)
                .unwrap_or(Limits::none().torque),
            gain: faults.and_then(|f| f.gain_limit).unwrap_or(f64::INFINITY),
        };
        Ok(Self {
            src,
            dt,
            omega_n: model.omega_n,
            zeta: model.zeta,
            limits,
        })
    }

    /// A builder's error in `section`: the shared fields belong to their own sections.
    fn error(&self, section: &str, e: ParamError) -> ScenarioError {
        let section = match e.field() {
            "dt" => "sim",
            "omega_n" | "zeta" => "reference_model",
            "torque_limit" | "gain_limit" => "faults",
            _ => section,
        };
        param_error(self.src, section, e)
    }

    /// Checks the weights γ and the σ of `section`.
    fn check_weights(
        &self,
        section: &str,
        gammas: &[(&str, &Fixed<4>)],
        sigmas: &[(&str, &Fixed<4>)],
    ) -> Result<(), ScenarioError> {
        for (key, v) in gammas {
            Bounds::non_negative(MAX_WEIGHT, "").check(self.src, section, key, &v.0)?;
        }
        for (key, v) in sigmas {
            Bounds::non_negative(MAX_SIGMA, "1/s").check(self.src, section, key, &v.0)?;
        }
        Ok(())
    }
}

impl DsacSection {
    /// DSAC on `arm`'s kinematics.
    pub fn build(
        &self,
        ctx: &TrackingContext,
        arm: TwoLinkArm<f64>,
    ) -> Result<Dsac<f64, TwoLinkArm<f64>>, ScenarioError> {
        ctx.check_weights(
            "dsac",
            &[
                ("gamma_pe", &self.gamma_pe),
                ("gamma_ie", &self.gamma_ie),
                ("gamma_px", &self.gamma_px),
                ("gamma_ix", &self.gamma_ix),
                ("gamma_pu", &self.gamma_pu),
                ("gamma_iu", &self.gamma_iu),
            ],
            &[
                ("sigma_e", &self.sigma_e),
                ("sigma_x", &self.sigma_x),
                ("sigma_u", &self.sigma_u),
            ],
        )?;
        DsacParams {
            dt: ctx.dt,
            omega_n: ctx.omega_n,
            zeta: ctx.zeta,
            gamma_pe: self.gamma_pe.0,
            gamma_ie: self.gamma_ie.0,
            sigma_e: self.sigma_e.0,
            gamma_px: self.gamma_px.0,
            gamma_ix: self.gamma_ix.0,
            sigma_x: self.sigma_x.0,
            gamma_pu: self.gamma_pu.0,
            gamma_iu: self.gamma_iu.0,
            sigma_u: self.sigma_u.0,
            limits: ctx.limits,
        }
        .build(arm)
        .map_err(|e| ctx.error("dsac", e))
    }
}

impl DmsacSection {
    /// DMSAC on `arm`'s kinematics.
    pub fn build(
        &self,
        ctx: &TrackingContext,
        arm: TwoLinkArm<f64>,
    ) -> Result<Dmsac<f64, TwoLinkArm<f64>>, ScenarioError> {
        ctx.check_weights(
            "dmsac",
            &[("gamma_pe", &self.gamma_pe), ("gamma_ie", &self.gamma_ie)],
            &[("sigma_e", &self.sigma_e)],
        )?;
        DmsacParams {
            dt: ctx.dt,
            omega_n: ctx.omega_n,
            zeta: ctx.zeta,
            gamma_pe: self.gamma_pe.0,
            gamma_ie: self.gamma_ie.0,
            sigma_e: self.sigma_e.0,
            limits: ctx.limits,
        }
        .build(arm)
        .map_err(|e| ctx.error("dmsac", e))
    }
}

impl FuzzySection {
    /// The fuzzy controller on `arm`'s kinematics.
    pub fn build(
        &self,
        ctx: &TrackingContext,
        arm: TwoLinkArm<f64>,
    ) -> Result<Fuzzy<f64, TwoLinkArm<f64>>, ScenarioError> {
        let sec = "fuzzy";
        Bounds::positive(MAX_INPUT_RANGE, "").check(
            ctx.src,
            sec,
            "input_range",
            &self.input_range.0,
        )?;
        Bounds::non_negative(MAX_WEIGHT, "").check(
            ctx.src,
            sec,
            "output_scale",
            &self.output_scale.0,
        )?;
        FuzzyParams {
            dt: ctx.dt,
            omega_n: ctx.omega_n,
            zeta: ctx.zeta,
            input_range: self.input_range.0,
            output_scale: self.output_scale.0,
            evaluation: self.evaluation.unwrap_or_default(),
            limits: ctx.limits,
        }
        .build(arm)
        .map_err(|e| ctx.error(sec, e))
    }
}
