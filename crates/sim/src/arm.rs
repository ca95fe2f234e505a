//! The arms the harness simulates, behind one trait: the paper's closed-form two-link arm, and a
//! serial chain loaded from a URDF file, tracked along P of its tip's base-frame axes.
//!
//! An arm is both the controllers' model (its [`Kinematics`]) and the simulated plant (its
//! [`Dynamics`]); [`SimArm::start`] finds the joint angles that put its tip on the path's start,
//! and [`SimArm::Faults`] is what `[faults]` can do to it.

use std::fmt::Debug;

use nalgebra::SVector;
use sac_plant::{ArmState, ChainTask, Dynamics, Elbow, IkError, Kinematics, TwoLinkArm};

use crate::inject::{Actuator, Sensor};
use crate::plan::FaultPlan;

/// A faulty sensor: what the controller measures.
pub trait Measure<const N: usize> {
    /// What the controller measures at `t` when the arm is at `arm`.
    fn measure(&mut self, t: f64, arm: &ArmState<f64, N>) -> ArmState<f64, N>;
}

/// A faulty actuator: what the plant receives.
pub trait Apply<const N: usize> {
    /// The torque the plant receives at `t` when the controller commands `tau`.
    fn apply(&mut self, t: f64, tau: &SVector<f64, N>) -> SVector<f64, N>;
}

/// The sensor and actuator of a fault plan.
pub type Hooks<'a, const N: usize> = (Box<dyn Measure<N> + 'a>, Box<dyn Apply<N> + 'a>);

/// An arm the harness can simulate for N joints and P task axes.
pub trait SimArm<const N: usize, const P: usize>:
    Kinematics<f64, N, P> + Dynamics<f64, N> + Clone + Debug
{
    /// How the start configuration is chosen (the paper's elbow, or a seed for the solver).
    type Start: Clone + Debug;
    /// What `[faults]` can apply to this arm.
    type Faults: Clone + Debug;

    /// Joint angles that put the tip at `target`.
    fn start(&self, target: &SVector<f64, P>, how: &Self::Start)
    -> Result<SVector<f64, N>, String>;

    /// The step hooks of a fault plan: its sensor and its actuator.
    fn hooks(faults: &Self::Faults) -> Hooks<'_, N>;

    /// The simulated plant of a fault plan at time `t` \[s\] (a faulted plant may differ from
    /// the model, and pick up a payload during the run).
    fn plant_at(faults: &Self::Faults, t: f64) -> &Self;
}

impl Measure<2> for Sensor<'_> {
    fn measure(&mut self, t: f64, arm: &ArmState<f64>) -> ArmState<f64> {
        Sensor::measure(self, t, arm)
    }
}

impl Apply<2> for Actuator<'_> {
    fn apply(&mut self, t: f64, tau: &SVector<f64, 2>) -> SVector<f64, 2> {
        Actuator::apply(self, t, tau)
    }
}

impl SimArm<2, 2> for TwoLinkArm<f64> {
    type Start = Elbow;
    type Faults = FaultPlan;

    /// The closed-form inverse kinematics with the elbow as configured.
    fn start(&self, target: &SVector<f64, 2>, elbow: &Elbow) -> Result<SVector<f64, 2>, String> {
        self.inverse_kinematics(target, *elbow)
            .map_err(|e| e.to_string())
    }

    fn hooks(plan: &FaultPlan) -> Hooks<'_, 2> {
        (Box::new(Sensor::new(plan)), Box::new(Actuator::new(plan)))
    }

    fn plant_at(plan: &FaultPlan, t: f64) -> &Self {
        plan.plant_at(t)
    }
}

/// No faults can be configured for this arm (yet): the type has no value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoFaults {}

impl<const N: usize, const P: usize> SimArm<N, P> for ChainTask<f64, N, P> {
    /// The seed of the damped least-squares solver (`[plant] q0`).
    type Start = SVector<f64, N>;
    type Faults = NoFaults;

    /// Damped least squares from the seed until the tip is within 1e-10 m of the target; the
    /// seed itself when the tip is already within 1e-9 m.
    fn start(
        &self,
        target: &SVector<f64, P>,
        seed: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, String> {
        sac_plant::inverse_kinematics(self, target, seed).map_err(|e| match e {
            IkError::NoConvergence { residual, .. } => format!(
                "the tip cannot reach the path's start {:?} from q0: the solver stopped {residual:.3e} m away (out of reach, or a q0 too far from a solution)",
                target.as_slice()
            ),
            e => format!("the start cannot be solved for: {e}"),
        })
    }

    fn hooks(faults: &NoFaults) -> Hooks<'_, N> {
        match *faults {}
    }

    fn plant_at(faults: &NoFaults, _: f64) -> &Self {
        match *faults {}
    }
}
