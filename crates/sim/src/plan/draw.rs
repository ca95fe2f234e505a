//! What a Monte Carlo campaign draws: the distributions of `[campaign]` ([`CampaignSpec`]) and the
//! seed of each run ([`run_seed`]).
//!
//! Run `i` of a campaign with seed `S` has the seed [`run_seed`]`(S, i)`; everything random in
//! that run (the plant draw and the measurement noise) comes from a ChaCha8 generator seeded with
//! it, so a run depends on (scenario, S, i) only — not on the thread, the job count or the shard
//! that computed it. [`CampaignSpec::factors`] documents the order of the draws; an arm takes its
//! drawn factors through [`Drawable`] (the paper's two-link arm and URDF robots alike).

use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt, SeedableRng};
use sac_plant::{ArmParams, ChainSpec, ChainTask, SerialChain, TwoLinkArm};

use crate::plan::{FaultPlan, Payload};

/// The default of `[campaign] bound_m` \[m\].
pub const DEFAULT_BOUND_M: f64 = 1.0;

/// The validated `[campaign]` section: uniform ranges `[low, high]`; `None` does not vary. A
/// per-link or per-joint range applies to every link or joint, each drawing its own factor.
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
    /// Factor on each joint's viscous damping (one draw per joint).
    pub damping_scale: Option<[f64; 2]>,
    /// Factor on each joint's Coulomb friction (one draw per joint).
    pub friction_scale: Option<[f64; 2]>,
    /// Factor on each joint's armature (one draw per joint).
    pub armature_scale: Option<[f64; 2]>,
}

/// What one run of a campaign draws for an arm of N links and joints, in the order of
/// [`CampaignSpec::factors`]. A key that is absent gives its nominal value (factor 1, the
/// scenario's payload, the link's mass factor for its inertia).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Draw<const N: usize> {
    /// Factor on each link's mass.
    pub mass: [f64; N],
    /// Factor on each link's centre of mass (its distance from the joint).
    pub com: [f64; N],
    /// Factor on each link's inertia about its centre of mass.
    pub inertia: [f64; N],
    /// Payload mass \[kg\].
    pub payload_mass: f64,
    /// Payload time \[s\].
    pub payload_time: f64,
    /// Factor on every measurement noise standard deviation.
    pub noise: f64,
    /// The seed of the run's measurement noise.
    pub noise_seed: u64,
    /// Factor on each joint's viscous damping.
    pub damping: [f64; N],
    /// Factor on each joint's Coulomb friction.
    pub friction: [f64; N],
    /// Factor on each joint's armature.
    pub armature: [f64; N],
}

/// An arm whose links a campaign draws.
pub trait Drawable<const N: usize>: Payload + Clone {
    /// The same arm with link i's mass times `mass[i]`, its centre of mass times `com[i]` (moved
    /// along the line from its joint, the inertia about it kept) and its inertia about the
    /// centre of mass times `inertia[i]`; the error says why the result is not a valid arm.
    fn scaled(&self, mass: &[f64; N], com: &[f64; N], inertia: &[f64; N]) -> Result<Self, String>;
}

impl Drawable<2> for TwoLinkArm<f64> {
    /// `[plant] mass`, `com` and `inertia` (eq. 7's rod when absent) of each link scaled.
    fn scaled(&self, mass: &[f64; 2], com: &[f64; 2], inertia: &[f64; 2]) -> Result<Self, String> {
        let p = self.params();
        let i = p.inertia_or_rod();
        TwoLinkArm::new(ArmParams {
            mass: [p.mass[0] * mass[0], p.mass[1] * mass[1]],
            length: p.length,
            com: [p.com[0] * com[0], p.com[1] * com[1]],
            inertia: Some([i[0] * inertia[0], i[1] * inertia[1]]),
        })
        .map_err(|e| e.to_string())
    }
}

impl<const N: usize, const P: usize> Drawable<N> for ChainTask<f64, N, P> {
    /// Each link's `<inertial>`: its mass, its centre of mass `xyz` (in the link frame, whose
    /// origin is on the joint) and every entry of its inertia, scaled. With a centre-of-mass
    /// factor of 1 and the inertia factor equal to the mass factor this is
    /// [`SerialChain::with_mass_scale`] (`[faults.plant] mass_scale`).
    fn scaled(&self, mass: &[f64; N], com: &[f64; N], inertia: &[f64; N]) -> Result<Self, String> {
        let spec = scaled_spec(self.chain().spec(), mass, com, inertia);
        let chain = SerialChain::new(spec).map_err(|e| e.to_string())?;
        ChainTask::new(chain, self.axes()).map_err(|e| e.to_string())
    }
}

/// `spec` with link i's mass times `mass[i]`, its centre of mass `xyz` times `com[i]` and its
/// inertia times `inertia[i]` (not validated: [`SerialChain::new`] does).
pub fn scaled_spec<const N: usize>(
    spec: &ChainSpec<f64, N>,
    mass: &[f64; N],
    com: &[f64; N],
    inertia: &[f64; N],
) -> ChainSpec<f64, N> {
    let mut spec = *spec;
    for (i, joint) in spec.joints.iter_mut().enumerate() {
        let at = |f: &[f64; N]| f.get(i).copied().unwrap_or(1.0);
        let link = &mut joint.link;
        link.mass *= at(mass);
        link.com.xyz = link.com.xyz.map(|x| x * at(com));
        link.inertia = link.inertia.scaled(at(inertia));
    }
    spec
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
    /// What the run with seed `seed` draws for an arm of N links (`payload` is the scenario's
    /// payload mass and time, the nominal values). From a ChaCha8 generator seeded with `seed`,
    /// in this order, one uniform draw each whether or not the key is present:
    ///
    /// 1. the mass factor of link 1, 2, …, N;
    /// 2. the centre-of-mass factor of link 1, …, N;
    /// 3. the inertia factor of link 1, …, N;
    /// 4. the payload mass, the payload time, the noise factor;
    /// 5. one 64-bit word: the seed of the run's measurement noise;
    /// 6. the damping factor of joint 1, …, N, the friction factor of joint 1, …, N, the
    ///    armature factor of joint 1, …, N.
    ///
    /// For the paper's two-link arm (N = 2) steps 1 to 5 are the draws of every campaign before
    /// the joint terms existed, in the same places: step 6 comes after all of them, so those
    /// campaigns draw the same plants and noise as they always did.
    pub fn factors<const N: usize>(&self, payload: [f64; 2], seed: u64) -> Draw<N> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut uniform = |range: Option<[f64; 2]>, nominal: f64| {
            let u: f64 = rng.random();
            range.map_or(nominal, |[lo, hi]| lo + (hi - lo) * u)
        };
        let mass: [f64; N] = core::array::from_fn(|_| uniform(self.mass_scale, 1.0));
        let com: [f64; N] = core::array::from_fn(|_| uniform(self.com_scale, 1.0));
        let inertia: [f64; N] = core::array::from_fn(|i| {
            uniform(self.inertia_scale, mass.get(i).copied().unwrap_or(1.0))
        });
        let payload_mass = uniform(self.payload_mass, payload[0]);
        let payload_time = uniform(self.payload_time, payload[1]);
        let noise = uniform(self.noise_scale, 1.0);
        let noise_seed = rng.next_u64();
        let mut uniform = |range: Option<[f64; 2]>| {
            let u: f64 = rng.random();
            range.map_or(1.0, |[lo, hi]| lo + (hi - lo) * u)
        };
        let damping: [f64; N] = core::array::from_fn(|_| uniform(self.damping_scale));
        let friction: [f64; N] = core::array::from_fn(|_| uniform(self.friction_scale));
        let armature: [f64; N] = core::array::from_fn(|_| uniform(self.armature_scale));
        Draw {
            mass,
            com,
            inertia,
            payload_mass,
            payload_time,
            noise,
            noise_seed,
            damping,
            friction,
            armature,
        }
    }

    /// The plan of the run with seed `seed`, drawn around `base` (the scenario's `[faults]`, or no
    /// faults on the nominal plant) with [`factors`](Self::factors): the simulated arm's links
    /// scaled ([`Drawable::scaled`]), the payload, every noise standard deviation times the
    /// noise factor, the noise seed, and each joint's damping, friction and armature scaled (its
    /// stops as they are: sized on the nominal plant, they hold at any draw the scenario accepts).
    pub fn draw<A: Drawable<N>, const N: usize>(
        &self,
        base: &FaultPlan<A, N>,
        seed: u64,
    ) -> Result<FaultPlan<A, N>, String> {
        let d = self.factors::<N>([base.payload_mass, base.payload_time], seed);
        let plant = base.plant.scaled(&d.mass, &d.com, &d.inertia)?;
        let mut plan = base
            .clone()
            .with_arm(plant, d.payload_mass, d.payload_time)?;
        plan.noise_std = base.noise_std.iter().map(|s| s * d.noise).collect();
        plan.seed = d.noise_seed;
        // The stops keep their stiffness, sized on the nominal plant.
        let scale = |v: &mut [f64; N], f: &[f64; N]| v.iter_mut().zip(f).for_each(|(v, f)| *v *= f);
        scale(&mut plan.joints.damping, &d.damping);
        scale(&mut plan.joints.friction, &d.friction);
        scale(&mut plan.joints.armature, &d.armature);
        Ok(plan)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every range `[0, 1]`: each drawn value is the generator's uniform itself.
    fn unit_spec() -> CampaignSpec {
        let r = Some([0.0, 1.0]);
        CampaignSpec {
            bound_m: DEFAULT_BOUND_M,
            mass_scale: r,
            com_scale: r,
            inertia_scale: r,
            payload_mass: r,
            payload_time: r,
            noise_scale: r,
            damping_scale: r,
            friction_scale: r,
            armature_scale: r,
        }
    }

    /// The documented order, for N links: N masses, N centres of mass, N inertias, payload mass
    /// and time, noise, the noise seed, then N dampings, N frictions, N armatures.
    fn in_order<const N: usize>(seed: u64) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut u = |n: usize| -> Vec<f64> { (0..n).map(|_| rng.random()).collect() };
        let links = u(3 * N);
        let scalars = u(3);
        let noise_seed = rng.next_u64();
        let mut u = |n: usize| -> Vec<f64> { (0..n).map(|_| rng.random()).collect() };
        let joints = u(3 * N);
        let d = unit_spec().factors::<N>([0.0, 0.0], seed);
        let cat = |a: &[[f64; N]]| a.iter().flatten().copied().collect::<Vec<_>>();
        assert_eq!(cat(&[d.mass, d.com, d.inertia]), links);
        assert_eq!([d.payload_mass, d.payload_time, d.noise], scalars[..]);
        assert_eq!(d.noise_seed, noise_seed);
        assert_eq!(cat(&[d.damping, d.friction, d.armature]), joints);
    }

    #[test]
    fn per_link_draws_come_in_the_documented_order() {
        for seed in [0, 1, 0xdead_beef] {
            in_order::<2>(seed);
            in_order::<3>(seed);
            in_order::<7>(seed);
        }
    }

    /// The paper arm's draw as it was written before per-link draws were generic and the joint
    /// terms existed: a campaign's plants and noise must not move.
    fn paper_draw_as_before(spec: &CampaignSpec, base: &FaultPlan, seed: u64) -> FaultPlan {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut uniform = |range: Option<[f64; 2]>, nominal: f64| {
            let u: f64 = rng.random();
            range.map_or(nominal, |[lo, hi]| lo + (hi - lo) * u)
        };
        let p = base.plant.params();
        let inertia = p.inertia_or_rod();
        let mass_f = [uniform(spec.mass_scale, 1.0), uniform(spec.mass_scale, 1.0)];
        let com_f = [uniform(spec.com_scale, 1.0), uniform(spec.com_scale, 1.0)];
        let inertia_f = [
            uniform(spec.inertia_scale, mass_f[0]),
            uniform(spec.inertia_scale, mass_f[1]),
        ];
        let payload_mass = uniform(spec.payload_mass, base.payload_mass);
        let payload_time = uniform(spec.payload_time, base.payload_time);
        let noise_f = uniform(spec.noise_scale, 1.0);
        let noise_seed = rng.next_u64();
        let plant = ArmParams {
            mass: [p.mass[0] * mass_f[0], p.mass[1] * mass_f[1]],
            length: p.length,
            com: [p.com[0] * com_f[0], p.com[1] * com_f[1]],
            inertia: Some([inertia[0] * inertia_f[0], inertia[1] * inertia_f[1]]),
        };
        let mut plan = base
            .clone()
            .with_plant(plant, payload_mass, payload_time)
            .unwrap();
        plan.noise_std = base.noise_std.iter().map(|s| s * noise_f).collect();
        plan.seed = noise_seed;
        plan
    }

    #[test]
    fn the_paper_arm_draws_what_it_always_drew() {
        let arm = TwoLinkArm::new(ArmParams::paper()).unwrap();
        let mut base = FaultPlan::none(arm)
            .with_plant(ArmParams::paper(), 1.0, 30.0)
            .unwrap();
        base.noise_std = vec![2e-4, 2e-4, 2e-3, 2e-3];
        let faults = CampaignSpec {
            bound_m: 1.0,
            mass_scale: Some([0.7, 1.3]),
            com_scale: None,
            inertia_scale: None,
            payload_mass: Some([0.0, 2.0]),
            payload_time: Some([10.0, 50.0]),
            noise_scale: Some([0.0, 2.0]),
            damping_scale: Some([0.5, 1.5]),
            friction_scale: None,
            armature_scale: Some([0.0, 2.0]),
        };
        let every = CampaignSpec {
            com_scale: Some([0.8, 1.0]),
            inertia_scale: Some([0.5, 2.0]),
            ..faults
        };
        for spec in [faults, every] {
            for i in 0..50 {
                let seed = run_seed(1, i);
                assert_eq!(
                    spec.draw(&base, seed).unwrap(),
                    paper_draw_as_before(&spec, &base, seed),
                    "run {i}"
                );
            }
        }
    }

    #[test]
    fn each_joint_term_is_scaled_by_its_own_draw() {
        let arm = TwoLinkArm::new(ArmParams::paper()).unwrap();
        let mut base = FaultPlan::none(arm);
        base.joints.damping = [1.0, 2.0];
        base.joints.friction = [3.0, 4.0];
        base.joints.armature = [0.5, 0.25];
        let spec = unit_spec();
        let plan = spec.draw(&base, 42).unwrap();
        let d = spec.factors::<2>([0.0, 0.0], 42);
        for i in 0..2 {
            assert_eq!(
                plan.joints.damping[i],
                base.joints.damping[i] * d.damping[i]
            );
            assert_eq!(
                plan.joints.friction[i],
                base.joints.friction[i] * d.friction[i]
            );
            assert_eq!(
                plan.joints.armature[i],
                base.joints.armature[i] * d.armature[i]
            );
        }
        assert_eq!(plan.joints.lower, base.joints.lower);
        // Absent keys leave every term as it is, bit for bit.
        let none = CampaignSpec {
            damping_scale: None,
            friction_scale: None,
            armature_scale: None,
            ..spec
        };
        assert_eq!(none.draw(&base, 42).unwrap().joints, base.joints);
    }

    #[test]
    fn a_chain_scaled_by_mass_alone_is_the_mass_scaled_chain() {
        let arm = TwoLinkArm::new(ArmParams::paper()).unwrap();
        let chain = SerialChain::planar_two_link(arm.params()).unwrap();
        let task = ChainTask::new(chain, [0, 1]).unwrap();
        let f = [0.8, 1.25];
        let scaled = task.scaled(&f, &[1.0; 2], &f).unwrap();
        let expected = chain
            .with_mass_scale(0, f[0])
            .and_then(|c| c.with_mass_scale(1, f[1]))
            .unwrap();
        assert_eq!(scaled.chain(), &expected);
        // The centre of mass moves along the link, the inertia about it kept.
        let moved = task.scaled(&[1.0; 2], &[0.5, 2.0], &[1.0; 2]).unwrap();
        let (a, b) = (chain.spec().joints, moved.chain().spec().joints);
        assert_eq!(b[0].link.com.xyz, a[0].link.com.xyz.map(|x| x * 0.5));
        assert_eq!(b[1].link.com.xyz, a[1].link.com.xyz.map(|x| x * 2.0));
        assert_eq!(b[1].link.inertia, a[1].link.inertia);
    }

    #[test]
    fn run_seeds_are_distinct_and_depend_on_both_inputs() {
        let seeds: std::collections::HashSet<u64> = (0..10_000).map(|i| run_seed(1, i)).collect();
        assert_eq!(seeds.len(), 10_000);
        assert_ne!(run_seed(1, 0), run_seed(2, 0));
        // SplitMix64's published first output for the state 0.
        assert_eq!(splitmix64(0), 0xe220_a839_7b1d_cdaf);
    }
}
