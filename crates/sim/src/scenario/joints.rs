//! `[plant]`'s joint terms — `damping`, `friction`, `friction_velocity`, `armature`, a URDF
//! robot's `joint_limits` — and `[sim] plant_substeps`, validated into the simulated plant's
//! [`JointTerms`] and limits.
//!
//! * Each array has one value per joint (for a prismatic joint in its own units: N·s/m, N, m/s,
//!   kg). A URDF robot's `<dynamics damping friction>` are the defaults of `damping` and
//!   `friction`; the other defaults are 0, and [`DEFAULT_FRICTION_VELOCITY`] for v_s.
//! * With `joint_limits = "urdf"` (the default), a URDF joint's position range becomes a stop,
//!   its effort limit the actuator's clamp and the controllers' torque limit (the smaller of it
//!   and `[faults] torque_limit` where both are set), and its velocity limit is counted, not
//!   enforced.
//! * A stop is a spring–damper of natural frequency ω = [`STOP_RATE`] / h on the joint's inertia
//!   at the start, I = M_ii(q0) + J_i (h = dt / plant_substeps): k = I ω², c = 2 I ω (critically
//!   damped). RK4 resolves it at any step we accept (ω h = 0.5, far inside RK4's stability limit
//!   of 2.78), and a joint pushed into it by its effort limit τ stops within τ / k.
//! * Friction makes the equations stiff near rest: the smooth Coulomb term acts there as a damper
//!   of f / v_s. RK4 stays stable while h (b + f / v_s) / I ≤ [`STIFFNESS_LIMIT`] on every joint;
//!   a scenario beyond it is refused with the smallest `plant_substeps` that would do.

use sac_plant::JointTerms;

use super::plant::{JointLimits, PlantSection};
use super::sim::Timing;
use super::{Bounds, ScenarioError, Source, per_joint};
use crate::conditions::FaultPlan;
use crate::limits::{MAX_INERTIA, MAX_SPEED, MAX_TORQUE_NM};
use crate::robot::urdf::JointSpec;

/// The default smoothing speed v_s of the Coulomb term \[rad/s or m/s\]: friction reaches 76 %
/// of its level at 0.05 rad/s and 96 % at 0.1 rad/s.
pub const DEFAULT_FRICTION_VELOCITY: f64 = 0.05;

/// A stop's natural frequency times the plant step h.
pub const STOP_RATE: f64 = 0.5;

/// The largest h λ a joint's damping (viscous and the Coulomb term near rest) may have, λ =
/// (b + f / v_s) / I: RK4's stability limit on the real axis is 2.78; this keeps a margin.
pub const STIFFNESS_LIMIT: f64 = 2.5;

/// The validated joint side of the simulated plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSetup<const N: usize> {
    /// Friction, armature and stops.
    pub terms: JointTerms<f64, N>,
    /// Effort limits (the URDF's), if any.
    pub effort: Option<[f64; N]>,
    /// Velocity limits (the URDF's), if any: counted, not enforced. A joint without a limit of its
    /// own (among joints that have one) has the bound [`MAX_TORQUE_NM`] or [`MAX_SPEED`].
    pub velocity: Option<[f64; N]>,
}

/// The joint terms of `[plant]` for an arm of N joints whose URDF joints (if any) say `specs`,
/// starting at `start` with inertia `inertia` (M_ii there) seen by each joint, integrated in
/// `timing.substeps` steps of `dt / substeps` a sample (the friction's stiffness judged at the
/// longest period a jittered sample may last). A start outside a joint's range is refused.
pub fn validate<const N: usize>(
    src: &Source,
    plant: &PlantSection,
    specs: Option<&[JointSpec]>,
    start: [f64; N],
    inertia: [f64; N],
    timing: &Timing,
) -> Result<JointSetup<N>, ScenarioError> {
    let (dt, substeps) = (timing.dt, timing.substeps);
    let sec = "plant";
    let spec = |i: usize| specs.and_then(|s| s.get(i)).copied().unwrap_or_default();
    let array = |key: &str,
                 v: Option<crate::source::Upto<{ crate::log::MAX_JOINTS }>>,
                 default: &dyn Fn(usize) -> f64,
                 bounds: Bounds|
     -> Result<[f64; N], ScenarioError> {
        Ok(per_joint::<N>(src, sec, key, v, bounds)?
            .unwrap_or_else(|| core::array::from_fn(default)))
    };
    let damping = array(
        "damping",
        plant.damping,
        &|i| spec(i).damping,
        Bounds::non_negative(MAX_TORQUE_NM, "N·m·s/rad"),
    )?;
    let friction = array(
        "friction",
        plant.friction,
        &|i| spec(i).friction,
        Bounds::non_negative(MAX_TORQUE_NM, "N·m"),
    )?;
    let friction_velocity = array(
        "friction_velocity",
        plant.friction_velocity,
        &|_| DEFAULT_FRICTION_VELOCITY,
        Bounds::positive(MAX_SPEED, "rad/s"),
    )?;
    let armature = array(
        "armature",
        plant.armature,
        &|_| 0.0,
        Bounds::non_negative(MAX_INERTIA, "kg·m²"),
    )?;
    let limits = specs.is_some() && plant.joint_limits.unwrap_or_default() == JointLimits::Urdf;
    let h = dt / f64::from(substeps.max(1));
    let h_longest = timing.longest_period() / f64::from(substeps.max(1));
    let mut terms = JointTerms {
        damping,
        friction,
        friction_velocity,
        armature,
        ..JointTerms::none()
    };
    let omega = STOP_RATE / h;
    for i in 0..N {
        let seen = inertia.get(i).copied().unwrap_or(0.0) + armature.get(i).copied().unwrap_or(0.0);
        // The stiffness near rest, and the sub-steps that resolve it.
        let viscous = damping.get(i).copied().unwrap_or(0.0);
        let coulomb = friction.get(i).copied().unwrap_or(0.0)
            / friction_velocity.get(i).copied().unwrap_or(1.0);
        let rate = (viscous + coulomb) / seen;
        if !(h_longest * rate <= STIFFNESS_LIMIT) {
            let needed = (timing.longest_period() * rate / STIFFNESS_LIMIT).ceil();
            let key = if coulomb >= viscous {
                "friction"
            } else {
                "damping"
            };
            return Err(src.error(
                sec,
                key,
                format!(
                    "joint {}'s friction acts near rest as a damper of (b + f / v_s) / I = {rate:.4e} /s on its inertia of {seen:.4e} kg·m², too stiff for RK4 at a plant step of {h_longest:e} s; integrate with `[sim] plant_substeps = {needed}` or more (or raise `friction_velocity`)",
                    i + 1
                ),
            ));
        }
        if let (true, Some([lower, upper])) = (limits, spec(i).range) {
            let (Some(lo), Some(hi), Some(k), Some(c)) = (
                terms.lower.get_mut(i),
                terms.upper.get_mut(i),
                terms.stop_stiffness.get_mut(i),
                terms.stop_damping.get_mut(i),
            ) else {
                continue;
            };
            let q = start.get(i).copied().unwrap_or(0.0);
            if !(lower <= q && q <= upper) {
                return Err(src.error(
                    sec,
                    "q0",
                    format!(
                        "the start puts joint {} at {q:.4} rad, outside its range [{lower}, {upper}] in the robot file: choose a `q0` that starts inside it (or `joint_limits = \"off\"`)",
                        i + 1
                    ),
                ));
            }
            (*lo, *hi) = (lower, upper);
            *k = seen * omega * omega;
            *c = 2.0 * seen * omega;
        }
    }
    // Limits of the joints that have one, the bound for the others.
    let all = |f: &dyn Fn(&JointSpec) -> Option<f64>, bound: f64| -> Option<[f64; N]> {
        let v: [Option<f64>; N] = core::array::from_fn(|i| f(&spec(i)));
        (limits && v.iter().any(Option::is_some))
            .then(|| core::array::from_fn(|i| v.get(i).copied().flatten().unwrap_or(bound)))
    };
    Ok(JointSetup {
        terms,
        effort: all(&|s| s.effort, MAX_TORQUE_NM),
        velocity: all(&|s| s.velocity, MAX_SPEED),
    })
}

impl<const N: usize> JointSetup<N> {
    /// `plan` on this plant: its joint terms these, its torque limit the smaller of its own and
    /// the effort limits.
    pub fn onto<A>(&self, mut plan: FaultPlan<A, N>) -> FaultPlan<A, N> {
        plan.joints = self.terms;
        plan.torque_limit = smaller(plan.torque_limit, self.effort);
        plan
    }
}

/// The smaller of two per-joint torque limits, either absent.
pub fn smaller<const N: usize>(a: Option<[f64; N]>, b: Option<[f64; N]>) -> Option<[f64; N]> {
    match (a, b) {
        (Some(a), Some(b)) => Some(core::array::from_fn(|i| {
            let (x, y) = (a.get(i).copied(), b.get(i).copied());
            x.unwrap_or(MAX_TORQUE_NM).min(y.unwrap_or(MAX_TORQUE_NM))
        })),
        (a, None) => a,
        (None, b) => b,
    }
}
