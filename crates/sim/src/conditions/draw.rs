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

use crate::conditions::{FaultPlan, Payload};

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
    /// `[sensor] delay_steps` \[samples\], a whole number drawn uniformly from `[low, high]`.
    pub sensor_delay_steps: Option<[u32; 2]>,
    /// `[sim] jitter_s` \[s\].
    pub jitter_s: Option<[f64; 2]>,
    /// One factor on every joint's `[actuator] bandwidth_hz`.
    pub bandwidth_scale: Option<[f64; 2]>,
    /// `[sensor] counts_per_rev` of every joint: one draw, log-uniform, rounded.
    pub counts_per_rev: Option<[u32; 2]>,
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
    /// The sensor delay \[samples\] (`None`: the scenario's).
    pub sensor_delay_steps: Option<u32>,
    /// The jitter's half-width \[s\] (`None`: the scenario's).
    pub jitter_s: Option<f64>,
    /// Factor on every joint's bandwidth.
    pub bandwidth: f64,
    /// Encoder counts per revolution of every joint (`None`: the scenario's).
    pub counts_per_rev: Option<u32>,
    /// The seed of the run's jitter stream.
    pub jitter_seed: u64,
}

/// An arm whose links a campaign draws.
pub trait Drawable<const N: usize>: Payload + Clone {
    /// The same arm with link i's mass times `mass[i]`, its centre of mass times `com[i]` (moved
    /// along the line from its joint, the inertia about it kept) and its inertia about the
    /// centre of mass times `inertia[i]`; the error says why the result is not a valid arm.
    fn scaled(
        &self,
        mass: &[f64; N],
        com: &[f64; N],
        inertia: &[f64; N],
    ) -> Result<Self, crate::Error>;
}

impl Drawable<2> for TwoLinkArm<f64> {
    /// `[plant] mass`, `com` and `inertia` (eq. 7's rod when absent) of each link scaled.
    fn scaled(
        &self,
        mass: &[f64; 2],
        com: &[f64; 2],
        inertia: &[f64; 2],
    ) -> Result<Self, crate::Error> {
        let p = self.params();
        let i = p.inertia_or_rod();
        TwoLinkArm::new(ArmParams {
            mass: [p.mass[0] * mass[0], p.mass[1] * mass[1]],
            length: p.length,
            com: [p.com[0] * com[0], p.com[1] * com[1]],
            inertia: Some([i[0] * inertia[0], i[1] * inertia[1]]),
        })
        .map_err(|e| crate::Error::Plant(e.to_string()))
    }
}

impl<const N: usize, const P: usize> Drawable<N> for ChainTask<f64, N, P> {
    /// Each link's `<inertial>`: its mass, its centre of mass `xyz` (in the link frame, whose
    /// origin is on the joint) and every entry of its inertia, scaled. With a centre-of-mass
    /// factor of 1 and the inertia factor equal to the mass factor this is
    /// [`SerialChain::with_mass_scale`] (`[faults.plant] mass_scale`).
    fn scaled(
        &self,
        mass: &[f64; N],
        com: &[f64; N],
        inertia: &[f64; N],
    ) -> Result<Self, crate::Error> {
        let spec = scaled_spec(self.chain().spec(), mass, com, inertia);
        let chain = SerialChain::new(spec).map_err(|e| crate::Error::Plant(e.to_string()))?;
        ChainTask::new(chain, self.axes()).map_err(|e| crate::Error::Plant(e.to_string()))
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
    ///    armature factor of joint 1, …, N;
    /// 7. the board: the sensor delay (uniform over the whole numbers `low ..= high`:
    ///    `low + ⌊u (high − low + 1)⌋`), the jitter, the bandwidth factor, the encoder counts
    ///    (log-uniform: `round(low (high / low)^u)`);
    /// 8. one 64-bit word: the seed of the run's jitter stream.
    ///
    /// For the paper's two-link arm (N = 2) steps 1 to 5 are the draws of every campaign before
    /// the joint terms existed, in the same places: steps 6 to 8 come after all of them, so
    /// those campaigns draw the same plants and noise as they always did.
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
        // One uniform each, whether or not the key is present.
        let [u_delay, u_jitter, u_bandwidth, u_counts]: [f64; 4] =
            core::array::from_fn(|_| rng.random());
        let sensor_delay_steps = whole_uniform(self.sensor_delay_steps, u_delay);
        let jitter_s = self.jitter_s.map(|[lo, hi]| lo + (hi - lo) * u_jitter);
        let bandwidth = self
            .bandwidth_scale
            .map_or(1.0, |[lo, hi]| lo + (hi - lo) * u_bandwidth);
        let counts_per_rev = log_uniform(self.counts_per_rev, u_counts);
        let jitter_seed = rng.next_u64();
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
            sensor_delay_steps,
            jitter_s,
            bandwidth,
            counts_per_rev,
            jitter_seed,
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
    ) -> Result<FaultPlan<A, N>, crate::Error> {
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
        let board = &mut plan.board;
        if let Some(delay) = d.sensor_delay_steps {
            board.delay_steps = delay;
        }
        if let Some(j) = d.jitter_s {
            board.jitter_s = j;
        }
        if board.jitter_s > 0.0 {
            board.jitter_seed = d.jitter_seed;
        }
        if self.bandwidth_scale.is_some() {
            board.bandwidth_hz = board.bandwidth_hz.map(|b| b.map(|f| f * d.bandwidth));
        }
        if let Some(c) = d.counts_per_rev {
            board.counts_per_rev = Some([c; N]);
        }
        Ok(plan)
    }

    /// The names of the board's draws this campaign makes, as `runs.csv` heads their columns:
    /// `sensor_delay_steps`, `jitter_s`, `bandwidth_scale`, `counts_per_rev`, those present.
    pub fn board_columns(&self) -> Vec<String> {
        [
            ("sensor_delay_steps", self.sensor_delay_steps.is_some()),
            ("jitter_s", self.jitter_s.is_some()),
            ("bandwidth_scale", self.bandwidth_scale.is_some()),
            ("counts_per_rev", self.counts_per_rev.is_some()),
        ]
        .into_iter()
        .filter(|(_, present)| *present)
        .map(|(name, _)| name.to_string())
        .collect()
    }

    /// The values of [`board_columns`](Self::board_columns) that the run with seed `seed` draws.
    pub fn board_values<const N: usize>(&self, seed: u64) -> Vec<f64> {
        let d = self.factors::<N>([0.0, 0.0], seed);
        let mut v = Vec::new();
        v.extend(d.sensor_delay_steps.map(f64::from));
        v.extend(d.jitter_s);
        v.extend(self.bandwidth_scale.map(|_| d.bandwidth));
        v.extend(d.counts_per_rev.map(f64::from));
        v
    }
}

/// A whole number drawn uniformly from `low ..= high` with the uniform `u` ∈ [0, 1).
fn whole_uniform(range: Option<[u32; 2]>, u: f64) -> Option<u32> {
    range.map(|[lo, hi]| {
        let span = f64::from(hi - lo.min(hi)) + 1.0;
        (lo + (u * span) as u32).min(hi)
    })
}

/// A whole number drawn log-uniformly from `[low, high]` with the uniform `u` ∈ [0, 1), rounded
/// to the nearest.
fn log_uniform(range: Option<[u32; 2]>, u: f64) -> Option<u32> {
    range.map(|[lo, hi]| {
        let (l, h) = (f64::from(lo.max(1)), f64::from(hi.max(1)));
        ((l * (h / l).powf(u)).round() as u32).clamp(lo, hi)
    })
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
            sensor_delay_steps: Some([0, 1]),
            jitter_s: r,
            bandwidth_scale: r,
            counts_per_rev: Some([1, 2]),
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
        let board = u(4);
        let jitter_seed = rng.next_u64();
        let d = unit_spec().factors::<N>([0.0, 0.0], seed);
        let cat = |a: &[[f64; N]]| a.iter().flatten().copied().collect::<Vec<_>>();
        assert_eq!(cat(&[d.mass, d.com, d.inertia]), links);
        assert_eq!([d.payload_mass, d.payload_time, d.noise], scalars[..]);
        assert_eq!(d.noise_seed, noise_seed);
        assert_eq!(cat(&[d.damping, d.friction, d.armature]), joints);
        // The board: a delay in {0, 1} (u < 1/2 gives 0), the jitter and bandwidth factors
        // themselves, counts in [1, 2] log-uniform (2^u rounded: 2 from u ≥ log2(1.5)).
        assert_eq!(d.sensor_delay_steps, Some(u32::from(board[0] >= 0.5)));
        assert_eq!((d.jitter_s, d.bandwidth), (Some(board[1]), board[2]));
        assert_eq!(
            d.counts_per_rev,
            Some(1 + u32::from(board[3] >= 1.5_f64.log2()))
        );
        assert_eq!(d.jitter_seed, jitter_seed);
    }

    #[test]
    fn whole_and_log_uniform_draws_cover_their_ranges_and_stay_inside() {
        // Each of 3..=7 gets its fifth of [0, 1).
        let got: Vec<u32> = [0.0, 0.199, 0.2, 0.5, 0.999_999]
            .iter()
            .map(|&u| whole_uniform(Some([3, 7]), u).unwrap())
            .collect();
        assert_eq!(got, [3, 3, 4, 5, 7]);
        assert_eq!(whole_uniform(Some([5, 5]), 0.9), Some(5));
        // Log-uniform: the geometric midpoint at u = 1/2, the ends at 0 and (nearly) 1.
        assert_eq!(log_uniform(Some([1024, 16_384]), 0.5), Some(4096));
        assert_eq!(log_uniform(Some([1024, 16_384]), 0.0), Some(1024));
        assert_eq!(log_uniform(Some([1024, 16_384]), 0.999_999_9), Some(16_384));
        assert_eq!(
            log_uniform(Some([1, u32::MAX]), 1.0 - f64::EPSILON),
            Some(u32::MAX)
        );
        assert_eq!(log_uniform(None, 0.3), None);
    }

    #[test]
    fn the_board_draws_change_the_board_and_nothing_else() {
        use crate::conditions::board::VelocitySource;
        let arm = TwoLinkArm::new(ArmParams::paper()).unwrap();
        let mut base = FaultPlan::none(arm);
        base.board.bandwidth_hz = Some([100.0, 50.0]);
        base.board.velocity = VelocitySource::Estimated;
        let plain = CampaignSpec {
            sensor_delay_steps: None,
            jitter_s: None,
            bandwidth_scale: None,
            counts_per_rev: None,
            ..unit_spec()
        };
        let board = CampaignSpec {
            sensor_delay_steps: Some([1, 3]),
            jitter_s: Some([0.0, 1e-4]),
            bandwidth_scale: Some([0.5, 2.0]),
            counts_per_rev: Some([1024, 16_384]),
            ..plain
        };
        for seed in [3, 4, 5] {
            let a = plain.draw(&base, seed).unwrap();
            let b = board.draw(&base, seed).unwrap();
            let d = board.factors::<2>([0.0, 0.0], seed);
            // Everything a run drew before is drawn the same.
            assert_eq!(
                FaultPlan {
                    board: a.board,
                    ..b.clone()
                },
                a
            );
            assert_eq!(a.board, base.board, "absent keys keep the scenario's board");
            let f = d.bandwidth;
            assert!((0.5..2.0).contains(&f));
            assert_eq!(b.board.bandwidth_hz, Some([100.0 * f, 50.0 * f]));
            assert_eq!(b.board.delay_steps, d.sensor_delay_steps.unwrap());
            assert_eq!(b.board.counts_per_rev, Some([d.counts_per_rev.unwrap(); 2]));
            assert_eq!(b.board.jitter_s, d.jitter_s.unwrap());
            assert_eq!(b.board.jitter_seed, d.jitter_seed);
            assert_eq!(b.board.velocity, VelocitySource::Estimated);
            let values = board.board_values::<2>(seed);
            assert_eq!(
                values,
                [
                    f64::from(b.board.delay_steps),
                    b.board.jitter_s,
                    f,
                    f64::from(d.counts_per_rev.unwrap())
                ]
            );
        }
        // Each board key draws whether or not the others are present: adding one changes no
        // other draw.
        let only_counts = CampaignSpec {
            counts_per_rev: Some([1024, 16_384]),
            ..plain
        };
        for seed in [3, 4, 5] {
            let (a, b) = (
                only_counts.factors::<2>([0.0, 0.0], seed),
                board.factors::<2>([0.0, 0.0], seed),
            );
            assert_eq!(
                (a.counts_per_rev, a.jitter_seed),
                (b.counts_per_rev, b.jitter_seed)
            );
        }
        assert_eq!(
            board.board_columns(),
            [
                "sensor_delay_steps",
                "jitter_s",
                "bandwidth_scale",
                "counts_per_rev"
            ]
        );
        assert!(plain.board_columns().is_empty());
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
            sensor_delay_steps: None,
            jitter_s: None,
            bandwidth_scale: None,
            counts_per_rev: None,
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
