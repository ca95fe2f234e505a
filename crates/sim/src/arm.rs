//! The arms the harness simulates, behind one trait: the paper's closed-form two-link arm, and a
//! serial chain loaded from a URDF file, tracked along P of its tip's base-frame axes.
//!
//! An arm is both the controllers' model (its [`Kinematics`]) and the simulated plant (its
//! [`Dynamics`](sac_plant::Dynamics)); [`SimArm::start`] finds the joint angles that put its tip on the path's start,
//! and a [`FaultPlan`] of it is what `[faults]` does to a run ([`hooks`]).

use std::fmt::Debug;

use nalgebra::SVector;
use sac_plant::{ChainTask, Elbow, IkError, Kinematics, RigidBody, TwoLinkArm};

use crate::conditions::draw::Drawable;
use crate::conditions::{FaultPlan, Payload};
use crate::inject::{Actuator, Sensor};

/// An arm the harness can simulate for N joints and P task axes: the controllers' model (its
/// kinematics), the simulated plant (its dynamics), and what `[faults]` does to it (a payload at
/// its tip; [`FaultPlan`]), and what a campaign draws of it ([`Drawable`]). Arms are plain, owned
/// data (`'static`), shared by the threads of campaigns and tuning and held by the Python
/// package's controllers.
pub trait SimArm<const N: usize, const P: usize>:
    Kinematics<f64, N, P>
    + RigidBody<f64, N>
    + Payload
    + Drawable<N>
    + Clone
    + Debug
    + Send
    + Sync
    + 'static
{
    /// How the start configuration is chosen (the paper's elbow, or a seed for the solver).
    type Start: Clone + Debug + Send + Sync;

    /// Joint angles that put the tip at `target`.
    fn start(
        &self,
        target: &SVector<f64, P>,
        how: &Self::Start,
    ) -> Result<SVector<f64, N>, crate::Error>;

    /// What each joint's encoder measures: an angle (revolute), or a displacement (prismatic).
    fn encoder_axes(&self) -> [sac_io::Axis; N] {
        [sac_io::Axis::Revolute; N]
    }

    /// The arm drawn as a line at `q`: the base, each joint's origin and the tip (N + 2 points),
    /// in task coordinates (the P task axes of each point) — what an animation of the arm joins.
    fn skeleton(&self, q: &SVector<f64, N>) -> Vec<SVector<f64, P>>;
}

/// The sensor and actuator of a fault plan sampled every `dt`, to hook into a closed loop.
#[allow(clippy::type_complexity)]
pub fn hooks<A: SimArm<N, P>, const N: usize, const P: usize>(
    plan: &FaultPlan<A, N>,
    dt: f64,
) -> Result<(Sensor<'_, A, N>, Actuator<'_, A, N>), crate::Error> {
    Ok((Sensor::new(plan, dt)?, Actuator::new(plan, dt)?))
}

impl SimArm<2, 2> for TwoLinkArm<f64> {
    type Start = Elbow;

    /// The closed-form inverse kinematics with the elbow as configured.
    fn start(
        &self,
        target: &SVector<f64, 2>,
        elbow: &Elbow,
    ) -> Result<SVector<f64, 2>, crate::Error> {
        self.inverse_kinematics(target, *elbow)
            .map_err(|e| crate::Error::Plant(e.to_string()))
    }

    /// The base, the shoulder (both at the origin), the elbow, the tip.
    fn skeleton(&self, q: &SVector<f64, 2>) -> Vec<SVector<f64, 2>> {
        let l = self.params().length;
        let elbow = SVector::<f64, 2>::new(l[0] * q[0].cos(), l[0] * q[0].sin());
        vec![SVector::zeros(), SVector::zeros(), elbow, self.position(q)]
    }
}

impl<const N: usize, const P: usize> SimArm<N, P> for ChainTask<f64, N, P> {
    /// The seed of the damped least-squares solver (`[plant] q0`).
    type Start = SVector<f64, N>;

    /// Damped least squares from the seed until the tip is within 1e-10 m of the target; the
    /// seed itself when the tip is already within 1e-9 m.
    fn start(
        &self,
        target: &SVector<f64, P>,
        seed: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, crate::Error> {
        sac_plant::inverse_kinematics(self, target, seed).map_err(|e| {
            crate::Error::Plant(match e {
                IkError::NoConvergence { residual, .. } => format!(
                    "the tip cannot reach the path's start {:?} from q0: the solver stopped {residual:.3e} m away (out of reach, or a q0 too far from a solution)",
                    target.as_slice()
                ),
                e => format!("the start cannot be solved for: {e}"),
            })
        })
    }

    /// Each URDF joint's kind.
    fn encoder_axes(&self) -> [sac_io::Axis; N] {
        let joints = &self.chain().spec().joints;
        core::array::from_fn(|i| match joints.get(i).map(|j| j.kind) {
            Some(sac_plant::JointKind::Prismatic) => sac_io::Axis::Prismatic,
            _ => sac_io::Axis::Revolute,
        })
    }

    /// The base origin, every joint's origin, the tip, each on the task axes.
    fn skeleton(&self, q: &SVector<f64, N>) -> Vec<SVector<f64, P>> {
        let chain = self.chain();
        let on_axes = |v: &nalgebra::Vector3<f64>| {
            SVector::<f64, P>::from_fn(|i, _| self.axes().get(i).map_or(0.0, |&a| v[a.min(2)]))
        };
        core::iter::once(nalgebra::Vector3::zeros())
            .chain(chain.joint_origins(q))
            .chain(core::iter::once(chain.tip_position(q)))
            .map(|v| on_axes(&v))
            .collect()
    }
}
