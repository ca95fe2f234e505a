//! The run's signal path at run time: what stands between the true arm and the controller, and
//! between the controller and the joints — the faults of a [`FaultPlan`] and its board
//! ([`BoardSpec`]: `[sensor]`, `[actuator]`, `[sim] jitter_s`), applied through the hooks of
//! [`ClosedLoop::step_over`](sac_closed_loop::ClosedLoop::step_over). Each sample, in this order
//! (docs/sensors.md):
//!
//! 1. the **sensor** ([`Sensor`]): the true joint state, plus `[faults]` Gaussian noise (seeded;
//!    on the velocity only when it is measured exactly), quantised by the encoders, plus the bias,
//!    frozen at the last sample during a dropout, NaN during a NaN burst, delayed by
//!    `[sensor] delay_steps` samples; then the velocity estimated from those angles when
//!    `[sensor] velocity = "estimated"`;
//! 2. the controller's step;
//! 3. the **actuator** ([`Actuator`]): the commanded torque through the drive's slew limit,
//!    resolution and bandwidth ([`sac_io::ActuatorModel`]), then delayed by `[faults]
//!    delay_steps` samples (zero torque until the first command arrives), clamped to the torque
//!    limit, plus the joint torque disturbance;
//! 4. the **plant**: its own parameters (`[faults.plant]`), and from `payload_time` on the same arm
//!    carrying a point mass at the tip ([`with_payload`](crate::conditions::with_payload)), integrated
//!    over the control period — dt, or dt plus the period's [`Jitter`].
//!
//! The same plan and seeds give bit-identical runs; a stage that is absent changes nothing.

use std::collections::VecDeque;

use nalgebra::SVector;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use sac_io::{ActuatorModel, ActuatorState, Encoder, EstimatorState, VelocityEstimator};
use sac_plant::ArmState;

use crate::conditions::{BoardSpec, FaultPlan, Payload};

/// `t` in any of the `[start, end)` intervals.
fn inside(intervals: &[[f64; 2]], t: f64) -> bool {
    intervals.iter().any(|&[a, b]| t >= a && t < b)
}

/// The sensor of a run: the faults' noise, dropouts and NaN bursts and the board's encoders,
/// bias, delay and velocity estimate, on the true joint state.
#[derive(Debug)]
pub struct Sensor<'a, A, const N: usize = 2> {
    plan: &'a FaultPlan<A, N>,
    rng: ChaCha8Rng,
    noisy: bool,
    held: Option<ArmState<f64, N>>,
    encoder: Option<Encoder<f64, N>>,
    bias: Option<SVector<f64, N>>,
    delayed: VecDeque<ArmState<f64, N>>,
    estimator: Option<(VelocityEstimator<f64, N>, EstimatorState<f64, N>)>,
}

impl<'a, A: Payload + Clone, const N: usize> Sensor<'a, A, N> {
    /// The sensor of `plan` sampled every `dt`, its noise seeded with `plan.seed` (the error
    /// names a board value the models refuse; a validated scenario has none).
    pub fn new(plan: &'a FaultPlan<A, N>, dt: f64) -> Result<Self, crate::Error> {
        let board = &plan.board;
        let estimator = board
            .estimator(dt)
            .map_err(|e| crate::Error::Run(format!("[sensor]: {e}")))?
            .map(|e| (e, e.at_rest()));
        Ok(Self {
            plan,
            rng: ChaCha8Rng::seed_from_u64(plan.seed),
            noisy: plan.noise_std.iter().any(|&s| s > 0.0),
            held: None,
            encoder: board
                .encoder()
                .map_err(|e| crate::Error::Run(format!("[sensor]: {e}")))?,
            bias: board.bias.map(SVector::from),
            delayed: VecDeque::with_capacity(board.delay_steps as usize + 1),
            estimator,
        })
    }

    /// What the controller measures at time `t` when the arm is at `arm`, in the order of the
    /// module docs. Noise is drawn at every step (2N normals: q, then q̇), dropout or not, and
    /// whether or not the velocity is measured, so the noise sequence depends on neither. A
    /// dropout holds the last measurement taken before it (the current one if it starts at the
    /// first step); a NaN burst replaces every value with NaN; the delay gives the first
    /// measurement until `delay_steps` samples have passed. The estimator reads the delayed
    /// angles (a NaN sample leaves it as it was: its last estimate stands).
    pub fn measure(&mut self, t: f64, arm: &ArmState<f64, N>) -> ArmState<f64, N> {
        let mut m = *arm;
        if self.noisy {
            let velocity_measured = self.estimator.is_none();
            let (q_std, q_dot_std) = self
                .plan
                .noise_std
                .split_at(N.min(self.plan.noise_std.len()));
            for (v, s) in m.q.iter_mut().zip(q_std) {
                let z: f64 = StandardNormal.sample(&mut self.rng);
                *v += z * s;
            }
            for (v, s) in m.q_dot.iter_mut().zip(q_dot_std) {
                let z: f64 = StandardNormal.sample(&mut self.rng);
                if velocity_measured {
                    *v += z * s;
                }
            }
        }
        if let Some(e) = &self.encoder {
            m.q = e.quantise(&m.q);
        }
        if let Some(b) = &self.bias {
            m.q += b;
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
        let delay = self.plan.board.delay_steps as usize;
        if delay > 0 {
            self.delayed.push_back(m);
            if self.delayed.len() > delay + 1 {
                self.delayed.pop_front();
            }
            m = self.delayed.front().copied().unwrap_or(m);
        }
        if let Some((estimator, state)) = &mut self.estimator {
            m.q_dot = estimator.update(state, &m.q);
        }
        m
    }

    /// The velocity estimate of the last measurement, when the velocity is estimated.
    pub fn estimate(&self) -> Option<&SVector<f64, N>> {
        self.estimator.as_ref().map(|(_, s)| &s.velocity)
    }
}

/// The jitter of a run's control period: each period lasts dt + U(−j, j), drawn from a stream
/// of its own (seeded with `[sim] jitter_seed`, or in a campaign from the run's seed), so adding
/// jitter changes no other draw of the run.
#[derive(Debug)]
pub struct Jitter {
    dt: f64,
    half_width: f64,
    rng: ChaCha8Rng,
}

impl Jitter {
    /// The periods of `board` around `dt`.
    pub fn new<const N: usize>(board: &BoardSpec<N>, dt: f64) -> Self {
        Self {
            dt,
            half_width: board.jitter_s,
            rng: ChaCha8Rng::seed_from_u64(board.jitter_seed),
        }
    }

    /// The true length of the next period: dt + j (2u − 1), u uniform in [0, 1) (dt itself, and
    /// no draw, without jitter).
    pub fn next_period(&mut self) -> f64 {
        if self.half_width == 0.0 {
            return self.dt;
        }
        let u: f64 = self.rng.random();
        self.dt + self.half_width * (2.0 * u - 1.0)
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

/// The actuator of a run: the board's drive (slew, resolution, bandwidth), then the faults'
/// delay, saturation and disturbance.
#[derive(Clone, Debug)]
pub struct Actuator<'a, A, const N: usize = 2> {
    plan: &'a FaultPlan<A, N>,
    queue: VecDeque<SVector<f64, N>>,
    drive: Option<(ActuatorModel<f64, N>, ActuatorState<f64, N>)>,
}

impl<'a, A: Payload + Clone, const N: usize> Actuator<'a, A, N> {
    /// The actuator of `plan` sampled every `dt` (the error names a board value the drive model
    /// refuses; a validated scenario has none).
    pub fn new(plan: &'a FaultPlan<A, N>, dt: f64) -> Result<Self, crate::Error> {
        let drive = plan
            .board
            .actuator(dt)
            .map_err(|e| crate::Error::Run(format!("[actuator]: {e}")))?;
        Ok(Self {
            plan,
            queue: VecDeque::with_capacity(plan.delay_steps as usize + 1),
            drive: (!drive.is_ideal()).then(|| (drive, drive.at_rest())),
        })
    }

    /// The joint torque the plant receives at time `t` when the controller commands `tau`: the
    /// drive's torque (the command itself without a drive stage), as it was `delay_steps`
    /// samples ago (zero before the first one arrives), each joint clamped to ±limit (a NaN
    /// command stays NaN: the plant shows what it would do), plus the disturbance (not limited:
    /// it is an external torque).
    pub fn apply(&mut self, t: f64, tau: &SVector<f64, N>) -> SVector<f64, N> {
        let driven = match &mut self.drive {
            Some((model, state)) => model.update(state, tau),
            None => *tau,
        };
        let delayed = if self.plan.delay_steps == 0 {
            driven
        } else {
            self.queue.push_back(driven);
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
        let mut a = Sensor::new(&plan, 1e-3).unwrap();
        let mut b = Sensor::new(&plan, 1e-3).unwrap();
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
        assert_ne!(
            Sensor::new(&plan, 1e-3).unwrap().measure(0.5, &arm(1.0)),
            before
        );
    }

    #[test]
    fn the_actuator_delays_clamps_and_disturbs() {
        let mut plan = FaultPlan::none(paper_arm());
        plan.delay_steps = 2;
        plan.torque_limit = Some([10.0, 1.0]);
        plan.disturbance_constant = [0.5, 0.0];
        plan.disturbance_amplitude = [0.0, 2.0];
        plan.disturbance_frequency = [0.0, 0.25];
        let mut a = Actuator::new(&plan, 1e-3).unwrap();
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
        let nan = Actuator::new(&FaultPlan::none(paper_arm()), 1e-3)
            .unwrap()
            .apply(0.0, &Vector2::repeat(f64::NAN));
        assert!(nan.x.is_nan());
    }
}
