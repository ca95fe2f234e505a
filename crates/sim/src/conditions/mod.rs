//! The conditions of a run: what `[faults]` injects ([`FaultPlan`]) and what a Monte Carlo
//! campaign draws ([`draw`]). Plain data, validated when a scenario is prepared
//! ([`crate::scenario`]) and applied step by step by [`crate::inject`].

pub mod board;
pub mod draw;

use nalgebra::{Matrix3, SVector, Vector3};
use sac_plant::rigid::MassProperties;
use sac_plant::{ArmParams, ChainTask, JointTerms, ParamError, TwoLinkArm};

pub use self::board::{BoardSpec, VelocitySource};

/// An arm that can carry a payload: a point mass at its tip.
pub trait Payload: Sized {
    /// The same arm with a point mass of `mass` kg at the tip (0: the arm itself).
    fn with_payload(&self, mass: f64) -> Result<Self, crate::Error>;
}

impl Payload for TwoLinkArm<f64> {
    fn with_payload(&self, mass: f64) -> Result<Self, crate::Error> {
        TwoLinkArm::new(with_payload(self.params(), mass))
            .map_err(|e| crate::Error::Plant(e.to_string()))
    }
}

impl<const N: usize, const P: usize> Payload for ChainTask<f64, N, P> {
    fn with_payload(&self, mass: f64) -> Result<Self, crate::Error> {
        let chain = self
            .chain()
            .with_tip_payload(mass)
            .map_err(|e| crate::Error::Plant(e.to_string()))?;
        ChainTask::new(chain, self.axes()).map_err(|e| crate::Error::Plant(e.to_string()))
    }
}

/// Everything `[faults]` asks for, validated, for an arm `A` of N joints (by default the
/// paper's). Times are in seconds of simulated time.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultPlan<A = TwoLinkArm<f64>, const N: usize = 2> {
    /// Seed of the measurement noise.
    pub seed: u64,
    /// Standard deviations of the noise added to q \[rad\] (N values), then to q̇ \[rad/s\]
    /// (N values).
    pub noise_std: Vec<f64>,
    /// `[start, end)` intervals in which the measurement is frozen at its last value.
    pub dropouts: Vec<[f64; 2]>,
    /// `[start, end)` intervals in which the measurement is NaN.
    pub nan_bursts: Vec<[f64; 2]>,
    /// The simulated arm (the controllers keep `[plant]`).
    pub plant: A,
    /// The point mass picked up at the tip \[kg\] (0: none).
    pub payload_mass: f64,
    /// When it is picked up.
    pub payload_time: f64,
    /// The simulated arm carrying the payload.
    pub loaded_plant: A,
    /// Constant joint torque disturbance \[N·m\], per joint.
    pub disturbance_constant: [f64; N],
    /// Sinusoidal joint torque disturbance amplitude \[N·m\], per joint.
    pub disturbance_amplitude: [f64; N],
    /// Its frequency \[Hz\], per joint.
    pub disturbance_frequency: [f64; N],
    /// Actuator delay in samples.
    pub delay_steps: u32,
    /// Per-joint torque limit \[N·m\], if any: `[faults] torque_limit`, or the robot's effort
    /// limits where they are smaller.
    pub torque_limit: Option<[f64; N]>,
    /// The simulated arm's joint terms (friction, armature, stops): `[plant]`'s, scaled by a
    /// campaign's draws.
    pub joints: JointTerms<f64, N>,
    /// The controller's board (`[sensor]`, `[actuator]`, `[sim] jitter_s`), as a campaign's
    /// draws change it.
    pub board: BoardSpec<N>,
}

/// The two-link arm's parameters with a point mass `mass` at the tip of link 2: link 2's mass,
/// centre of mass and inertia about it change (parallel-axis theorem).
pub fn with_payload(params: &ArmParams<f64>, mass: f64) -> ArmParams<f64> {
    if mass == 0.0 {
        return *params;
    }
    let [m1, m2] = params.mass;
    let [_, l2] = params.length;
    let [lc1, lc2] = params.com;
    let [i1, i2] = params.inertia_or_rod();
    // Link 2 along x in the plane, turning about z: only the inertia about z matters.
    let link = MassProperties::new(
        m2,
        Vector3::new(lc2, 0.0, 0.0),
        Matrix3::from_diagonal(&Vector3::new(0.0, 0.0, i2)),
    );
    let loaded = link.merge(&MassProperties::point(mass, Vector3::new(l2, 0.0, 0.0)));
    ArmParams {
        mass: [m1, loaded.mass],
        length: params.length,
        com: [lc1, loaded.com.x],
        inertia: Some([i1, loaded.inertia.m33]),
    }
}

impl<A: Payload + Clone, const N: usize> FaultPlan<A, N> {
    /// No fault at all, on `plant`.
    pub fn none(plant: A) -> Self {
        Self {
            seed: 0,
            noise_std: vec![0.0; 2 * N],
            dropouts: Vec::new(),
            nan_bursts: Vec::new(),
            loaded_plant: plant.clone(),
            plant,
            payload_mass: 0.0,
            payload_time: 0.0,
            disturbance_constant: [0.0; N],
            disturbance_amplitude: [0.0; N],
            disturbance_frequency: [0.0; N],
            delay_steps: 0,
            torque_limit: None,
            joints: JointTerms::none(),
            board: BoardSpec::ideal(),
        }
    }

    /// Sets the simulated arm and the payload (the loaded arm must be valid: the error says why
    /// it is not).
    pub fn with_arm(
        mut self,
        plant: A,
        payload_mass: f64,
        payload_time: f64,
    ) -> Result<Self, crate::Error> {
        self.loaded_plant = plant.with_payload(payload_mass)?;
        self.plant = plant;
        self.payload_mass = payload_mass;
        self.payload_time = payload_time;
        Ok(self)
    }

    /// The joint torque disturbance at time `t`.
    pub fn disturbance(&self, t: f64) -> SVector<f64, N> {
        let d = |c: f64, a: f64, f: f64| {
            if a == 0.0 {
                c
            } else {
                c + a * (std::f64::consts::TAU * f * t).sin()
            }
        };
        SVector::from_fn(|i, _| {
            let at = |v: &[f64; N]| v.get(i).copied().unwrap_or(0.0);
            d(
                at(&self.disturbance_constant),
                at(&self.disturbance_amplitude),
                at(&self.disturbance_frequency),
            )
        })
    }

    /// The simulated arm in use at time `t`.
    pub fn plant_at(&self, t: f64) -> &A {
        if self.loaded_at(t) {
            &self.loaded_plant
        } else {
            &self.plant
        }
    }

    /// `true` when the actuator changes the controller's torque: a limit, a delay, a
    /// disturbance or a stage of the board's drive.
    pub fn has_actuator_stage(&self) -> bool {
        let any = |v: &[f64; N]| v.iter().any(|x| *x != 0.0);
        self.board.has_actuator_stage()
            || self.torque_limit.is_some()
            || self.delay_steps > 0
            || any(&self.disturbance_constant)
            || any(&self.disturbance_amplitude)
    }

    /// `true` once the payload is on (at and after its time).
    pub fn loaded_at(&self, t: f64) -> bool {
        self.payload_mass > 0.0 && t >= self.payload_time
    }
}

impl FaultPlan {
    /// Sets the simulated two-link arm from its parameters and the payload (validated: the
    /// loaded arm must be a valid arm).
    pub fn with_plant(
        self,
        plant: ArmParams<f64>,
        payload_mass: f64,
        payload_time: f64,
    ) -> Result<Self, ParamError> {
        let mut plan = self;
        plan.plant = TwoLinkArm::new(plant)?;
        plan.loaded_plant = TwoLinkArm::new(with_payload(&plant, payload_mass))?;
        plan.payload_mass = payload_mass;
        plan.payload_time = payload_time;
        Ok(plan)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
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
