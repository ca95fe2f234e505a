//! Fault injection: what a scenario's `[faults]` section does to a closed-loop run.
//!
//! A [`FaultPlan`] is validated once (by [`LoadedScenario::prepare`](crate::scenario::LoadedScenario::prepare)
//! or a campaign draw) and then applied step by step through the hooks of
//! [`ClosedLoop::step_with`](sac_scenario::ClosedLoop::step_with):
//!
//! * the **sensor** ([`Sensor`]): the true joint state, plus Gaussian noise (seeded), frozen at the
//!   last sample during a dropout, NaN during a NaN burst — in that order;
//! * the **actuator** ([`Actuator`]): the commanded torque delayed by `delay_steps` samples (zero
//!   torque until the first command arrives), clamped to the torque limit, plus the joint torque
//!   disturbance;
//! * the **plant**: its own parameters (`[faults.plant]`), and from `payload_time` on the same arm
//!   carrying a point mass at the tip ([`with_payload`]).
//!
//! The same plan and seed give bit-identical runs.

use std::collections::VecDeque;

use nalgebra::Vector2;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use sac_plant::{ArmParams, ArmState, ParamError, TwoLinkArm};

/// Everything `[faults]` asks for, validated. Times are in seconds of simulated time.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultPlan {
    /// Seed of the measurement noise.
    pub seed: u64,
    /// Standard deviations of the noise added to q1, q2 \[rad\], q̇1, q̇2 \[rad/s\].
    pub noise_std: [f64; 4],
    /// Intervals `[start, end)` in which the measurement is frozen at its last value.
    pub dropouts: Vec<[f64; 2]>,
    /// Intervals `[start, end)` in which every measured value is NaN.
    pub nan_bursts: Vec<[f64; 2]>,
    /// The simulated plant until `payload_time`.
    pub plant: TwoLinkArm<f64>,
    /// Point mass at the tip from `payload_time` on \[kg\] (0: none).
    pub payload_mass: f64,
    /// When the payload is picked up \[s\].
    pub payload_time: f64,
    /// The simulated plant from `payload_time` on (`plant` with the payload).
    pub loaded_plant: TwoLinkArm<f64>,
    /// Constant joint torque disturbance \[N·m\].
    pub disturbance_constant: [f64; 2],
    /// Amplitude of the sinusoidal joint torque disturbance \[N·m\].
    pub disturbance_amplitude: [f64; 2],
    /// Its frequency per joint \[Hz\].
    pub disturbance_frequency: [f64; 2],
    /// Actuator delay in samples.
    pub delay_steps: u32,
    /// Per-joint |τ| limit of the actuator \[N·m\] (also the controllers' `limits.torque`).
    pub torque_limit: Option<[f64; 2]>,
}

/// The arm `params` carrying a point mass `mass` \[kg\] at the tip of link 2: link 2's mass, centre
/// of mass and inertia about it change (parallel-axis theorem), link 1 is untouched.
///
/// With m₂' = m₂ + m_p, lc₂' = (m₂ lc₂ + m_p l₂) / m₂' and
/// I₂' = I₂ + m₂ (lc₂ − lc₂')² + m_p (l₂ − lc₂')², the combined link has the same mass, first and
/// second moments about joint 2 as the link and the point mass together.
pub fn with_payload(params: &ArmParams<f64>, mass: f64) -> ArmParams<f64> {
    if mass == 0.0 {
        return *params;
    }
    let [m1, m2] = params.mass;
    let [_, l2] = params.length;
    let [lc1, lc2] = params.com;
    let [i1, i2] = params.inertia_or_rod();
    let m = m2 + mass;
    let lc = (m2 * lc2 + mass * l2) / m;
    let i = i2 + m2 * (lc2 - lc).powi(2) + mass * (l2 - lc).powi(2);
    ArmParams {
        mass: [m1, m],
        length: params.length,
        com: [lc1, lc],
        inertia: Some([i1, i]),
    }
}

/// `t` in any of the `[start, end)` intervals.
fn inside(intervals: &[[f64; 2]], t: f64) -> bool {
    intervals.iter().any(|&[a, b]| t >= a && t < b)
}

impl FaultPlan {
    /// A plan that injects nothing on the plant `plant`.
    pub fn none(plant: TwoLinkArm<f64>) -> Self {
        Self {
            seed: 0,
            noise_std: [0.0; 4],
            dropouts: Vec::new(),
            nan_bursts: Vec::new(),
            plant,
            payload_mass: 0.0,
            payload_time: 0.0,
            loaded_plant: plant,
            disturbance_constant: [0.0; 2],
            disturbance_amplitude: [0.0; 2],
            disturbance_frequency: [0.0; 2],
            delay_steps: 0,
            torque_limit: None,
        }
    }

    /// Sets the simulated plant and the payload (validated: the loaded arm must be a valid arm).
    pub fn with_plant(
        mut self,
        plant: ArmParams<f64>,
        payload_mass: f64,
        payload_time: f64,
    ) -> Result<Self, ParamError> {
        self.plant = TwoLinkArm::new(plant)?;
        self.loaded_plant = TwoLinkArm::new(with_payload(&plant, payload_mass))?;
        self.payload_mass = payload_mass;
        self.payload_time = payload_time;
        Ok(self)
    }

    /// The joint torque disturbance at time `t`.
    pub fn disturbance(&self, t: f64) -> Vector2<f64> {
        let d = |c: f64, a: f64, f: f64| {
            if a == 0.0 {
                c
            } else {
                c + a * (std::f64::consts::TAU * f * t).sin()
            }
        };
        let [c0, c1] = self.disturbance_constant;
        let [a0, a1] = self.disturbance_amplitude;
        let [f0, f1] = self.disturbance_frequency;
        Vector2::new(d(c0, a0, f0), d(c1, a1, f1))
    }

    /// The simulated plant in use at time `t`.
    pub fn plant_at(&self, t: f64) -> &TwoLinkArm<f64> {
        if self.payload_mass > 0.0 && t >= self.payload_time {
            &self.loaded_plant
        } else {
            &self.plant
        }
    }
}

/// The faulty sensor of a run: noise, dropouts and NaN bursts on the true joint state.
#[derive(Debug)]
pub struct Sensor<'a> {
    plan: &'a FaultPlan,
    rng: ChaCha8Rng,
    noisy: bool,
    held: Option<ArmState<f64>>,
}

impl<'a> Sensor<'a> {
    /// The sensor of `plan`, its noise seeded with `plan.seed`.
    pub fn new(plan: &'a FaultPlan) -> Self {
        Self {
            plan,
            rng: ChaCha8Rng::seed_from_u64(plan.seed),
            noisy: plan.noise_std.iter().any(|&s| s > 0.0),
            held: None,
        }
    }

    /// What the controller measures at time `t` when the arm is at `arm`. Noise is drawn at every
    /// step (four normals), dropout or not, so the noise sequence does not depend on the intervals.
    /// A dropout holds the last measurement taken before it (the current one if it starts at the
    /// first step); a NaN burst replaces all four values with NaN.
    pub fn measure(&mut self, t: f64, arm: &ArmState<f64>) -> ArmState<f64> {
        let mut m = *arm;
        if self.noisy {
            let mut n = [0.0; 4];
            for (v, s) in n.iter_mut().zip(self.plan.noise_std) {
                let z: f64 = StandardNormal.sample(&mut self.rng);
                *v = z * s;
            }
            m.q += Vector2::new(n[0], n[1]);
            m.q_dot += Vector2::new(n[2], n[3]);
        }
        if inside(&self.plan.dropouts, t) {
            m = *self.held.get_or_insert(m);
        } else {
            self.held = Some(m);
        }
        if inside(&self.plan.nan_bursts, t) {
            m = ArmState {
                q: Vector2::repeat(f64::NAN),
                q_dot: Vector2::repeat(f64::NAN),
            };
        }
        m
    }
}

/// The faulty actuator of a run: delay, saturation, disturbance.
#[derive(Clone, Debug)]
pub struct Actuator<'a> {
    plan: &'a FaultPlan,
    queue: VecDeque<Vector2<f64>>,
}

impl<'a> Actuator<'a> {
    /// The actuator of `plan`.
    pub fn new(plan: &'a FaultPlan) -> Self {
        Self {
            plan,
            queue: VecDeque::with_capacity(plan.delay_steps as usize + 1),
        }
    }

    /// The joint torque the plant receives at time `t` when the controller commands `tau`:
    /// the command of `delay_steps` samples ago (zero before the first one arrives), each joint
    /// clamped to ±limit (a NaN command stays NaN: the plant shows what it would do), plus the
    /// disturbance (not limited: it is an external torque).
    pub fn apply(&mut self, t: f64, tau: &Vector2<f64>) -> Vector2<f64> {
        let delayed = if self.plan.delay_steps == 0 {
            *tau
        } else {
            self.queue.push_back(*tau);
            if self.queue.len() > self.plan.delay_steps as usize {
                self.queue.pop_front().unwrap_or_else(Vector2::zeros)
            } else {
                Vector2::zeros()
            }
        };
        let limited = match self.plan.torque_limit {
            None => delayed,
            Some(l) => {
                let clamp = |v: f64, l: f64| {
                    if v > l {
                        l
                    } else if v < -l {
                        -l
                    } else {
                        v
                    }
                };
                Vector2::new(clamp(delayed.x, l[0]), clamp(delayed.y, l[1]))
            }
        };
        limited + self.plan.disturbance(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sac_plant::Kinematics;

    fn paper_arm() -> TwoLinkArm<f64> {
        TwoLinkArm::new(ArmParams::paper()).unwrap()
    }

    /// The loaded arm's M(q) equals the link's plus a point mass m_p at the tip, whose kinetic
    /// energy ½ m_p |J q̇|² adds m_p Jᵀ J to M.
    #[test]
    fn the_payload_adds_a_point_mass_at_the_tip() {
        let arm = paper_arm();
        let mp = 1.7;
        let loaded = TwoLinkArm::new(with_payload(arm.params(), mp)).unwrap();
        for q in [
            Vector2::new(0.3, 0.2),
            Vector2::new(-1.5, 2.8),
            Vector2::new(2.0, -1.0),
        ] {
            let j = arm.jacobian(&q);
            let expected = arm.mass_matrix(&q) + j.transpose() * j * mp;
            let got = loaded.mass_matrix(&q);
            assert!((got - expected).amax() < 1e-9, "{got} vs {expected}");
        }
        assert_eq!(with_payload(arm.params(), 0.0), *arm.params());
    }

    #[test]
    fn the_sensor_adds_seeded_noise_freezes_and_bursts() {
        let mut plan = FaultPlan::none(paper_arm());
        plan.noise_std = [0.1, 0.0, 0.0, 0.2];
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

    #[test]
    fn the_payload_switches_the_plant_at_its_time() {
        let plan = FaultPlan::none(paper_arm())
            .with_plant(ArmParams::paper(), 2.0, 10.0)
            .unwrap();
        assert_eq!(plan.plant_at(9.999), &paper_arm());
        let m = plan.plant_at(10.0).params().mass;
        assert!(m[0] == 1.5075 && (m[1] - 3.5075).abs() < 1e-12, "{m:?}");
    }
}
