//! Fault injection at run time: the faulty sensor and actuator of a [`FaultPlan`], applied through
//! the hooks of [`ClosedLoop::step_with`](sac_scenario::ClosedLoop::step_with):
//!
//! * the **sensor** ([`Sensor`]): the true joint state, plus Gaussian noise (seeded), frozen at the
//!   last sample during a dropout, NaN during a NaN burst — in that order;
//! * the **actuator** ([`Actuator`]): the commanded torque delayed by `delay_steps` samples (zero
//!   torque until the first command arrives), clamped to the torque limit, plus the joint torque
//!   disturbance;
//! * the **plant**: its own parameters (`[faults.plant]`), and from `payload_time` on the same arm
//!   carrying a point mass at the tip ([`with_payload`](crate::plan::with_payload)).
//!
//! The same plan and seed give bit-identical runs.

use std::collections::VecDeque;

use nalgebra::SVector;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use sac_plant::ArmState;

use crate::plan::{FaultPlan, Payload};

/// `t` in any of the `[start, end)` intervals.
fn inside(intervals: &[[f64; 2]], t: f64) -> bool {
    intervals.iter().any(|&[a, b]| t >= a && t < b)
}

/// The faulty sensor of a run: noise, dropouts and NaN bursts on the true joint state.
#[derive(Debug)]
pub struct Sensor<'a, A, const N: usize = 2> {
    plan: &'a FaultPlan<A, N>,
    rng: ChaCha8Rng,
    noisy: bool,
    held: Option<ArmState<f64, N>>,
}

impl<'a, A: Payload + Clone, const N: usize> Sensor<'a, A, N> {
    /// The sensor of `plan`, its noise seeded with `plan.seed`.
    pub fn new(plan: &'a FaultPlan<A, N>) -> Self {
        Self {
            plan,
            rng: ChaCha8Rng::seed_from_u64(plan.seed),
            noisy: plan.noise_std.iter().any(|&s| s > 0.0),
            held: None,
        }
    }

    /// What the controller measures at time `t` when the arm is at `arm`. Noise is drawn at every
    /// step (2N normals: q, then q̇), dropout or not, so the noise sequence does not depend on the
    /// intervals. A dropout holds the last measurement taken before it (the current one if it
    /// starts at the first step); a NaN burst replaces every value with NaN.
    pub fn measure(&mut self, t: f64, arm: &ArmState<f64, N>) -> ArmState<f64, N> {
        let mut m = *arm;
        if self.noisy {
            let (q_std, q_dot_std) = self
                .plan
                .noise_std
                .split_at(N.min(self.plan.noise_std.len()));
            for (v, s) in
                m.q.iter_mut()
                    .zip(q_std)
                    .chain(m.q_dot.iter_mut().zip(q_dot_std))
            {
                let z: f64 = StandardNormal.sample(&mut self.rng);
                *v += z * s;
            }
        }
        if inside(&self.plan.dropouts, t) {
            m = *self.held.get_or_insert(m);
        } else {
            self.held = Some(m);
        }
        if inside(&self.plan.nan_bursts, t) {
            m = ArmState {
                q: SVector::repeat(f64::NAN),
                q_dot: SVector::repeat(f64::NAN),
            };
        }
        m
    }
}

/// Each joint's torque within ±`limit` (NaN passes through: the run's divergence check sees it).
pub fn clamp<const N: usize>(tau: &SVector<f64, N>, limit: &[f64; N]) -> SVector<f64, N> {
    SVector::from_fn(|i, _| {
        let (v, l) = (
            tau.get(i).copied().unwrap_or(0.0),
            limit.get(i).copied().unwrap_or(f64::INFINITY),
        );
        if v > l {
            l
        } else if v < -l {
            -l
        } else {
            v
        }
    })
}

/// The faulty actuator of a run: delay, saturation, disturbance.
#[derive(Clone, Debug)]
pub struct Actuator<'a, A, const N: usize = 2> {
    plan: &'a FaultPlan<A, N>,
    queue: VecDeque<SVector<f64, N>>,
}

impl<'a, A: Payload + Clone, const N: usize> Actuator<'a, A, N> {
    /// The actuator of `plan`.
    pub fn new(plan: &'a FaultPlan<A, N>) -> Self {
        Self {
            plan,
            queue: VecDeque::with_capacity(plan.delay_steps as usize + 1),
        }
    }

    /// The joint torque the plant receives at time `t` when the controller commands `tau`:
    /// the command of `delay_steps` samples ago (zero before the first one arrives), each joint
    /// clamped to ±limit (a NaN command stays NaN: the plant shows what it would do), plus the
    /// disturbance (not limited: it is an external torque).
    pub fn apply(&mut self, t: f64, tau: &SVector<f64, N>) -> SVector<f64, N> {
        let delayed = if self.plan.delay_steps == 0 {
            *tau
        } else {
            self.queue.push_back(*tau);
            if self.queue.len() > self.plan.delay_steps as usize {
                self.queue.pop_front().unwrap_or_else(SVector::zeros)
            } else {
                SVector::zeros()
            }
        };
        let limited = match &self.plan.torque_limit {
            None => delayed,
            Some(l) => clamp(&delayed, l),
        };
        limited + self.plan.disturbance(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use sac_plant::{ArmParams, TwoLinkArm};

    fn paper_arm() -> TwoLinkArm<f64> {
        TwoLinkArm::new(ArmParams::paper()).unwrap()
    }

    #[test]
    fn the_sensor_adds_seeded_noise_freezes_and_bursts() {
        let mut plan = FaultPlan::none(paper_arm());
        plan.noise_std = vec![0.1, 0.0, 0.0, 0.2];
        plan.dropouts = vec![[1.0, 2.0]];
        plan.nan_bursts = vec![[3.0, 3.5]];
        plan.seed = 9;
        let arm = |v: f64| ArmState {
            q: Vector2::new(v, v),
            q_dot: Vector2::new(v, v),
        };
        let mut a = Sensor::new(&plan);
        let mut b = Sensor::new(&plan);
        let before = a.measure(0.5, &arm(1.0));
        assert_eq!(before, b.measure(0.5, &arm(1.0)), "same seed, same noise");
        assert_ne!(before.q.x, 1.0);
        assert_eq!(before.q.y, 1.0, "zero std leaves a signal exact");
        // During the dropout the measurement is frozen at the last one before it.
        assert_eq!(a.measure(1.0, &arm(5.0)), before);
        assert_eq!(a.measure(1.999, &arm(6.0)), before);
        let after = a.measure(2.0, &arm(7.0));
        assert!((after.q.y - 7.0).abs() < 1e-15);
        let burst = a.measure(3.2, &arm(7.0));
        assert!(burst.q.iter().chain(burst.q_dot.iter()).all(|v| v.is_nan()));
        assert!(a.measure(3.5, &arm(7.0)).q.x.is_finite());
        // Another seed, other noise.
        plan.seed = 10;
        assert_ne!(Sensor::new(&plan).measure(0.5, &arm(1.0)), before);
    }

    #[test]
    fn the_actuator_delays_clamps_and_disturbs() {
        let mut plan = FaultPlan::none(paper_arm());
        plan.delay_steps = 2;
        plan.torque_limit = Some([10.0, 1.0]);
        plan.disturbance_constant = [0.5, 0.0];
        plan.disturbance_amplitude = [0.0, 2.0];
        plan.disturbance_frequency = [0.0, 0.25];
        let mut a = Actuator::new(&plan);
        let d1 = 2.0 * (std::f64::consts::TAU * 0.25 * 1.0).sin();
        assert_eq!(
            a.apply(0.0, &Vector2::new(100.0, -0.5)),
            Vector2::new(0.5, 0.0)
        );
        assert_eq!(a.apply(1.0, &Vector2::new(3.0, 3.0)), Vector2::new(0.5, d1));
        // The first command arrives two samples late, clamped per joint.
        let got = a.apply(2.0, &Vector2::new(0.0, 0.0));
        let d2 = 2.0 * (std::f64::consts::TAU * 0.5).sin();
        assert!(
            (got - Vector2::new(10.5, -0.5 + d2)).norm() < 1e-12,
            "{got}"
        );
        assert_eq!(a.apply(3.0, &Vector2::zeros()).x, 3.5);
        let nan =
            Actuator::new(&FaultPlan::none(paper_arm())).apply(0.0, &Vector2::repeat(f64::NAN));
        assert!(nan.x.is_nan());
    }
}
