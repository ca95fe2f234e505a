//! `[reference_model]` and the controller sections `[dsac]`, `[dmsac]`, `[fuzzy]`, built into the
//! controllers of `sac-adapt`.

use sac_adapt::{
    Dmsac, DmsacParams, Dsac, DsacParams, Evaluation, Fuzzy, FuzzyParams, Limits, TrackingParams,
};
use sac_plant::ParamError;
use serde::Deserialize;

use super::faults::FaultsSection;
use super::{Bounds, ScenarioError, Source, param_error};
use crate::arm::SimArm;
use crate::limits::{MAX_INPUT_RANGE, MAX_OMEGA_N, MAX_OMEGA_N_DT, MAX_SIGMA, MAX_WEIGHT, ZETA};
use crate::source::Upto;

/// A gain array of a controller section: 2P numbers, `[positions..., velocities...]`.
pub type GainArray = Upto<{ 2 * crate::log::MAX_AXES }>;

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
    pub gamma_pe: GainArray,
    pub gamma_ie: GainArray,
    pub sigma_e: GainArray,
    pub gamma_px: GainArray,
    pub gamma_ix: GainArray,
    pub sigma_x: GainArray,
    pub gamma_pu: GainArray,
    pub gamma_iu: GainArray,
    pub sigma_u: GainArray,
    /// Optional: add the arm model's gravity torque g(q) to τ (default false).
    pub gravity_feedforward: Option<bool>,
    /// Optional: k ≥ 0, damping of a redundant arm's self-motion (default 0: none).
    pub nullspace_damping: Option<f64>,
}

/// `[dmsac]`: the diagonals of the DMSAC law's matrices (docs/model.md §6, case 1).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct DmsacSection {
    pub gamma_pe: GainArray,
    pub gamma_ie: GainArray,
    pub sigma_e: GainArray,
    /// Optional: add the arm model's gravity torque g(q) to τ (default false).
    pub gravity_feedforward: Option<bool>,
    /// Optional: k ≥ 0, damping of a redundant arm's self-motion (default 0: none).
    pub nullspace_damping: Option<f64>,
}

/// `[fuzzy]`: the paper's case 2 (eq. 30).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FuzzySection {
    /// Half widths of the input universes (m, m, m/s, m/s): g_i = 1 / input_range_i.
    pub input_range: GainArray,
    /// The output scaling gains h_i.
    pub output_scale: GainArray,
    /// Optional: `"exact"` or `"table"` (default).
    pub evaluation: Option<Evaluation>,
    /// Optional: add the arm model's gravity torque g(q) to τ (default false).
    pub gravity_feedforward: Option<bool>,
    /// Optional: k ≥ 0, damping of a redundant arm's self-motion (default 0: none).
    pub nullspace_damping: Option<f64>,
}

/// What every controller shares, validated once: the sample time, the reference model and the
/// limits (`[faults] torque_limit`, `gain_limit`), for an arm of N joints.
#[derive(Clone, Copy, Debug)]
pub struct TrackingContext<'a, const N: usize = 2> {
    src: &'a Source,
    tracking: TrackingParams<f64, N>,
}

impl<'a, const N: usize> TrackingContext<'a, N> {
    /// Checks the reference model (ω_n, ζ and ω_n · dt) and gathers the limits: the plan's
    /// per-joint `torque_limit`, `[faults] gain_limit`.
    pub fn new(
        src: &'a Source,
        dt: f64,
        model: &ReferenceModelSection,
        faults: Option<&FaultsSection>,
        torque_limit: Option<[f64; N]>,
    ) -> Result<Self, ScenarioError> {
        let sec = "reference_model";
        Bounds::positive(MAX_OMEGA_N, "rad/s").check(src, sec, "omega_n", &[model.omega_n])?;
        Bounds::closed(ZETA.0, ZETA.1, "").check(src, sec, "zeta", &[model.zeta])?;
        if model.omega_n * dt > MAX_OMEGA_N_DT {
            return Err(src.error(
                sec,
                "omega_n",
                format!(
                    "omega_n × [sim] dt = {:.3e} is more than {MAX_OMEGA_N_DT}: the model would be sampled far slower than it moves ({})",
                    model.omega_n * dt,
                    src.key_line("sim", "dt")
                ),
            ));
        }
        let limits = Limits {
            torque: torque_limit.unwrap_or(Limits::none().torque),
            gain: faults.and_then(|f| f.gain_limit).unwrap_or(f64::INFINITY),
        };
        let tracking = TrackingParams {
            dt,
            omega_n: model.omega_n,
            zeta: model.zeta,
            limits,
            ..TrackingParams::paper()
        };
        Ok(Self { src, tracking })
    }

    /// The tracking frame of the controller in `section`, with its options.
    fn params(
        &self,
        section: &str,
        gravity_feedforward: Option<bool>,
        nullspace_damping: Option<f64>,
    ) -> Result<TrackingParams<f64, N>, ScenarioError> {
        let damping = nullspace_damping.unwrap_or(0.0);
        Bounds::non_negative(MAX_WEIGHT, "N·m·s").check(
            self.src,
            section,
            "nullspace_damping",
            &[damping],
        )?;
        Ok(TrackingParams {
            gravity_feedforward: gravity_feedforward.unwrap_or(false),
            nullspace_damping: damping,
            ..self.tracking
        })
    }

    /// A builder's error in `section`, under the key the scenario file spells: the tracking
    /// frame's fields belong to their own sections.
    fn error(&self, section: &str, e: ParamError) -> ScenarioError {
        let (section, key) = match e.field() {
            "tracking.dt" => ("sim", "dt"),
            "tracking.omega_n" => ("reference_model", "omega_n"),
            "tracking.zeta" => ("reference_model", "zeta"),
            "tracking.limits.torque" => ("faults", "torque_limit"),
            "tracking.limits.gain" => ("faults", "gain_limit"),
            "tracking.nullspace_damping" => (section, "nullspace_damping"),
            field => (section, field),
        };
        param_error(self.src, section, e.renamed(key))
    }

    /// Checks the weights γ and the σ of `section`.
    fn check_weights(
        &self,
        section: &str,
        gammas: &[(&str, &GainArray)],
        sigmas: &[(&str, &GainArray)],
    ) -> Result<(), ScenarioError> {
        for (key, v) in gammas {
            Bounds::non_negative(MAX_WEIGHT, "").check(self.src, section, key, v.as_slice())?;
        }
        for (key, v) in sigmas {
            Bounds::non_negative(MAX_SIGMA, "1/s").check(self.src, section, key, v.as_slice())?;
        }
        Ok(())
    }

    /// `section`'s `key`, 2P channel values `[positions..., velocities...]`, as the controllers'
    /// parameters hold them, `[positions, velocities]`.
    fn channels<const P: usize>(
        &self,
        section: &str,
        key: &str,
        v: &GainArray,
    ) -> Result<[[f64; P]; 2], ScenarioError> {
        let v = v.as_slice();
        if v.len() != 2 * P {
            return Err(self.src.error(
                section,
                key,
                format!(
                    "has {} values; with {P} task axes every channel array has {} \
                     ([positions..., velocities...])",
                    v.len(),
                    2 * P
                ),
            ));
        }
        let c = |i: usize| v.get(i).copied().unwrap_or(f64::NAN);
        Ok([core::array::from_fn(c), core::array::from_fn(|i| c(P + i))])
    }
}

impl DsacSection {
    /// DSAC on `arm`'s kinematics.
    pub fn build<A: SimArm<N, P>, const N: usize, const P: usize>(
        &self,
        ctx: &TrackingContext<N>,
        arm: A,
    ) -> Result<Dsac<f64, A, N, P>, ScenarioError> {
        let sec = "dsac";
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
            tracking: ctx.params(sec, self.gravity_feedforward, self.nullspace_damping)?,
            gamma_pe: ctx.channels(sec, "gamma_pe", &self.gamma_pe)?,
            gamma_ie: ctx.channels(sec, "gamma_ie", &self.gamma_ie)?,
            sigma_e: ctx.channels(sec, "sigma_e", &self.sigma_e)?,
            gamma_px: ctx.channels(sec, "gamma_px", &self.gamma_px)?,
            gamma_ix: ctx.channels(sec, "gamma_ix", &self.gamma_ix)?,
            sigma_x: ctx.channels(sec, "sigma_x", &self.sigma_x)?,
            gamma_pu: ctx.channels(sec, "gamma_pu", &self.gamma_pu)?,
            gamma_iu: ctx.channels(sec, "gamma_iu", &self.gamma_iu)?,
            sigma_u: ctx.channels(sec, "sigma_u", &self.sigma_u)?,
        }
        .build(arm)
        .map_err(|e| ctx.error("dsac", e))
    }
}

impl DmsacSection {
    /// DMSAC on `arm`'s kinematics.
    pub fn build<A: SimArm<N, P>, const N: usize, const P: usize>(
        &self,
        ctx: &TrackingContext<N>,
        arm: A,
    ) -> Result<Dmsac<f64, A, N, P>, ScenarioError> {
        let sec = "dmsac";
        ctx.check_weights(
            "dmsac",
            &[("gamma_pe", &self.gamma_pe), ("gamma_ie", &self.gamma_ie)],
            &[("sigma_e", &self.sigma_e)],
        )?;
        DmsacParams {
            tracking: ctx.params(sec, self.gravity_feedforward, self.nullspace_damping)?,
            gamma_pe: ctx.channels(sec, "gamma_pe", &self.gamma_pe)?,
            gamma_ie: ctx.channels(sec, "gamma_ie", &self.gamma_ie)?,
            sigma_e: ctx.channels(sec, "sigma_e", &self.sigma_e)?,
        }
        .build(arm)
        .map_err(|e| ctx.error("dmsac", e))
    }
}

impl FuzzySection {
    /// The fuzzy controller on `arm`'s kinematics.
    pub fn build<A: SimArm<N, P>, const N: usize, const P: usize>(
        &self,
        ctx: &TrackingContext<N>,
        arm: A,
    ) -> Result<Fuzzy<f64, A, N, P>, ScenarioError> {
        let sec = "fuzzy";
        Bounds::positive(MAX_INPUT_RANGE, "").check(
            ctx.src,
            sec,
            "input_range",
            self.input_range.as_slice(),
        )?;
        Bounds::non_negative(MAX_WEIGHT, "").check(
            ctx.src,
            sec,
            "output_scale",
            self.output_scale.as_slice(),
        )?;
        FuzzyParams {
            tracking: ctx.params(sec, self.gravity_feedforward, self.nullspace_damping)?,
            input_range: ctx.channels(sec, "input_range", &self.input_range)?,
            output_scale: ctx.channels(sec, "output_scale", &self.output_scale)?,
            evaluation: self.evaluation.unwrap_or_default(),
        }
        .build(arm)
        .map_err(|e| ctx.error(sec, e))
    }
}

/// One controller's section, for code that treats the three alike: the tuner reads and scales
/// the numbers of its keys by name.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // plain numbers, copied once per candidate: no box needed
pub enum ControllerSection {
    /// `[dsac]`
    Dsac(DsacSection),
    /// `[dmsac]`
    Dmsac(DmsacSection),
    /// `[fuzzy]`
    Fuzzy(FuzzySection),
}

impl ControllerSection {
    /// The section's name: `dsac`, `dmsac` or `fuzzy`.
    pub fn name(&self) -> &'static str {
        match self {
            ControllerSection::Dsac(_) => "dsac",
            ControllerSection::Dmsac(_) => "dmsac",
            ControllerSection::Fuzzy(_) => "fuzzy",
        }
    }

    /// The keys that hold numbers: the channel arrays in the section's order, then
    /// `nullspace_damping` (one number).
    pub fn numeric_keys(&self) -> &'static [&'static str] {
        match self {
            ControllerSection::Dsac(_) => &[
                "gamma_pe",
                "gamma_ie",
                "sigma_e",
                "gamma_px",
                "gamma_ix",
                "sigma_x",
                "gamma_pu",
                "gamma_iu",
                "sigma_u",
                "nullspace_damping",
            ],
            ControllerSection::Dmsac(_) => {
                &["gamma_pe", "gamma_ie", "sigma_e", "nullspace_damping"]
            }
            ControllerSection::Fuzzy(_) => &["input_range", "output_scale", "nullspace_damping"],
        }
    }

    /// The adaptation weights: what a tuner moves unless told otherwise.
    pub fn weight_keys(&self) -> &'static [&'static str] {
        match self {
            ControllerSection::Dsac(_) => &[
                "gamma_pe", "gamma_ie", "gamma_px", "gamma_ix", "gamma_pu", "gamma_iu",
            ],
            ControllerSection::Dmsac(_) => &["gamma_pe", "gamma_ie"],
            ControllerSection::Fuzzy(_) => &["output_scale"],
        }
    }

    /// The numbers of `key` (a scalar key absent from the file: its default, 0), to change in
    /// place; `None` for a key the section does not have.
    pub fn values_mut(&mut self, key: &str) -> Option<&mut [f64]> {
        fn scalar(v: &mut Option<f64>) -> Option<&mut [f64]> {
            Some(core::slice::from_mut(v.get_or_insert(0.0)))
        }
        match self {
            ControllerSection::Dsac(s) => match key {
                "gamma_pe" => Some(s.gamma_pe.as_mut_slice()),
                "gamma_ie" => Some(s.gamma_ie.as_mut_slice()),
                "sigma_e" => Some(s.sigma_e.as_mut_slice()),
                "gamma_px" => Some(s.gamma_px.as_mut_slice()),
                "gamma_ix" => Some(s.gamma_ix.as_mut_slice()),
                "sigma_x" => Some(s.sigma_x.as_mut_slice()),
                "gamma_pu" => Some(s.gamma_pu.as_mut_slice()),
                "gamma_iu" => Some(s.gamma_iu.as_mut_slice()),
                "sigma_u" => Some(s.sigma_u.as_mut_slice()),
                "nullspace_damping" => scalar(&mut s.nullspace_damping),
                _ => None,
            },
            ControllerSection::Dmsac(s) => match key {
                "gamma_pe" => Some(s.gamma_pe.as_mut_slice()),
                "gamma_ie" => Some(s.gamma_ie.as_mut_slice()),
                "sigma_e" => Some(s.sigma_e.as_mut_slice()),
                "nullspace_damping" => scalar(&mut s.nullspace_damping),
                _ => None,
            },
            ControllerSection::Fuzzy(s) => match key {
                "input_range" => Some(s.input_range.as_mut_slice()),
                "output_scale" => Some(s.output_scale.as_mut_slice()),
                "nullspace_damping" => scalar(&mut s.nullspace_damping),
                _ => None,
            },
        }
    }

    /// The numbers of `key` as the file gives them (a scalar key absent from the file: 0).
    pub fn values(&self, key: &str) -> Option<Vec<f64>> {
        let mut copy = *self;
        copy.values_mut(key).map(|v| v.to_vec())
    }
}
