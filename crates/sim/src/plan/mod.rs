//! The conditions of a run: what `[faults]` injects ([`FaultPlan`]) and what a Monte Carlo
//! campaign draws ([`draw`]). Plain data, validated when a scenario is prepared
//! ([`crate::scenario`]) and applied step by step by [`crate::inject`].

pub mod draw;

use nalgebra::Vector2;
use sac_plant::{ArmParams, ParamError, TwoLinkArm};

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
    fn the_payload_switches_the_plant_at_its_time() {
        let plan = FaultPlan::none(paper_arm())
            .with_plant(ArmParams::paper(), 2.0, 10.0)
            .unwrap();
        assert_eq!(plan.plant_at(9.999), &paper_arm());
        let m = plan.plant_at(10.0).params().mass;
        assert!(m[0] == 1.5075 && (m[1] - 3.5075).abs() < 1e-12, "{m:?}");
    }
}
