//! What a Monte Carlo campaign draws: the distributions of `[campaign]` ([`CampaignSpec`]) and the
//! seed of each run ([`run_seed`]).
//!
//! Run `i` of a campaign with seed `S` has the seed [`run_seed`]`(S, i)`; everything random in
//! that run (the plant draw and the measurement noise) comes from a ChaCha8 generator seeded with
//! it, so a run depends on (scenario, S, i) only — not on the thread, the job count or the shard
//! that computed it. [`CampaignSpec::draw`] documents the order of the draws.

use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt, SeedableRng};
use sac_plant::{ArmParams, ParamError};

use crate::plan::FaultPlan;

/// The default of `[campaign] bound_m` \[m\].
pub const DEFAULT_BOUND_M: f64 = 1.0;

/// The validated `[campaign]` section: uniform ranges `[low, high]`; `None` does not vary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CampaignSpec {
    /// The largest max |p − p_d| of a run that stayed bounded \[m\].
    pub bound_m: f64,
    /// Factor on each link mass of the simulated plant (one draw per link).
    pub mass_scale: Option<[f64; 2]>,
    /// Factor on each link's centre-of-mass distance (one draw per link).
    pub com_scale: Option<[f64; 2]>,
    /// Factor on each link's inertia (one draw per link); `None`: the link's mass factor.
    pub inertia_scale: Option<[f64; 2]>,
    /// Payload mass \[kg\].
    pub payload_mass: Option<[f64; 2]>,
    /// Payload time \[s\].
    pub payload_time: Option<[f64; 2]>,
    /// Factor on every `[faults] noise_std`.
    pub noise_scale: Option<[f64; 2]>,
}

/// SplitMix64's output function: a bijective mix of 64 bits.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of run `index` of a campaign with seed `seed`: `splitmix64(splitmix64(seed) ^ index)`
/// (distinct for distinct indices of one campaign, since splitmix64 is a bijection).
pub fn run_seed(seed: u64, index: u64) -> u64 {
    splitmix64(splitmix64(seed) ^ index)
}

impl CampaignSpec {
    /// The plan of the run with seed `seed`, drawn around `base` (the scenario's `[faults]`, or no
    /// faults on the nominal plant). From a ChaCha8 generator seeded with `seed`, in this order,
    /// one uniform draw each whether or not the key is present: mass factor of link 1, of link 2,
    /// com factor of link 1, of link 2, inertia factor of link 1, of link 2, payload mass,
    /// payload time, noise factor; then one 64-bit word, the seed of the run's measurement noise.
    pub fn draw(&self, base: &FaultPlan, seed: u64) -> Result<FaultPlan, ParamError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut uniform = |range: Option<[f64; 2]>, nominal: f64| {
            let u: f64 = rng.random();
            range.map_or(nominal, |[lo, hi]| lo + (hi - lo) * u)
        };
        let p = base.plant.params();
        let inertia = p.inertia_or_rod();
        let mass_f = [uniform(self.mass_scale, 1.0), uniform(self.mass_scale, 1.0)];
        let com_f = [uniform(self.com_scale, 1.0), uniform(self.com_scale, 1.0)];
        let inertia_f = [
            uniform(self.inertia_scale, mass_f[0]),
            uniform(self.inertia_scale, mass_f[1]),
        ];
        let payload_mass = uniform(self.payload_mass, base.payload_mass);
        let payload_time = uniform(self.payload_time, base.payload_time);
        let noise_f = uniform(self.noise_scale, 1.0);
        let noise_seed = rng.next_u64();
        let plant = ArmParams {
            mass: [p.mass[0] * mass_f[0], p.mass[1] * mass_f[1]],
            length: p.length,
            com: [p.com[0] * com_f[0], p.com[1] * com_f[1]],
            inertia: Some([inertia[0] * inertia_f[0], inertia[1] * inertia_f[1]]),
        };
        let mut plan = base.clone().with_plant(plant, payload_mass, payload_time)?;
        plan.noise_std = base.noise_std.iter().map(|s| s * noise_f).collect();
        plan.seed = noise_seed;
        Ok(plan)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_seeds_are_distinct_and_depend_on_both_inputs() {
        let seeds: std::collections::HashSet<u64> = (0..10_000).map(|i| run_seed(1, i)).collect();
        assert_eq!(seeds.len(), 10_000);
        assert_ne!(run_seed(1, 0), run_seed(2, 0));
        // SplitMix64's published first output for the state 0.
        assert_eq!(splitmix64(0), 0xe220_a839_7b1d_cdaf);
    }
}
