//! The search: argmin's particle swarm over a box in log space, then argmin's Nelder–Mead from
//! the swarm's best; every evaluation recorded in the order the optimisers asked for it.
//!
//! * The swarm gets three quarters of the budget, in whole generations. Its first generation is
//!   the start (the scenario file's own values, the origin of the box) and `particles − 1`
//!   points drawn uniformly in the box; each later generation moves every particle by argmin's
//!   standard update (inertia 1 / (2 ln 2), cognitive and social factors 0.5 + ln 2, positions
//!   clipped to the box). A generation is scored as one batch, so the caller may evaluate it in
//!   parallel.
//! * The rest of the budget polishes the swarm's best with Nelder–Mead (a simplex of the best
//!   and one step of 5 % of the box along each axis), one point at a time: the swarm finds the
//!   valley, the simplex follows it down, which a swarm does slowly. Its points are clipped to
//!   the box.
//!
//! Everything random comes from one Xoshiro256++ generator seeded with the tuning seed, so the
//! evaluations — and the best — depend on the seed alone.

use std::cell::RefCell;

use argmin::core::{CostFunction, Error, Executor, PopulationState, State, SyncAlias};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::{Particle, ParticleSwarm};
use argmin_math::ArgminRandom;
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;

use crate::output::interrupt;

/// What to search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Swarm {
    /// Dimensions of the box.
    pub dims: usize,
    /// Its bounds in every dimension, `[low, high]`, with `low ≤ 0 ≤ high` (the start is 0).
    pub bounds: [f64; 2],
    /// Particles of the swarm (≥ 1).
    pub particles: usize,
    /// Evaluations allowed: whole generations of `particles`, at least one.
    pub budget: usize,
    /// The seed of everything random.
    pub seed: u64,
}

impl Swarm {
    /// Generations of the swarm: three quarters of the budget, at least one.
    pub fn generations(&self) -> usize {
        (self.budget * 3 / 4 / self.particles.max(1)).max(1)
    }

    /// Evaluations left for the Nelder–Mead polish: the rest of the budget when it can hold a
    /// simplex and a few steps (dims + 3), else none.
    pub fn polish(&self) -> usize {
        let rest = self
            .budget
            .saturating_sub(self.generations() * self.particles.max(1));
        if rest >= self.dims + 3 { rest } else { 0 }
    }

    /// The most evaluations the search makes (the polish may stop early on a flat simplex).
    pub fn evaluations(&self) -> usize {
        self.generations() * self.particles.max(1) + self.polish()
    }
}

/// One scored point.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// Where (one coordinate per dimension).
    pub point: Vec<f64>,
    /// Its score: lower is better; +∞ for a point that failed.
    pub score: f64,
}

/// The lowest score of `evaluations` (the first of equal ones); `None` if every score is +∞.
pub fn best(evaluations: &[Evaluation]) -> Option<usize> {
    evaluations
        .iter()
        .enumerate()
        .filter(|(_, e)| e.score.is_finite())
        .fold(None, |best: Option<(usize, f64)>, (i, e)| match best {
            Some((_, s)) if s <= e.score => best,
            _ => Some((i, e.score)),
        })
        .map(|(i, _)| i)
}

/// The cost function argmin sees: each batch goes to the caller's scorer and into the record.
/// Points beyond `limit` evaluations score +∞ unseen and unrecorded (the polish's last step).
struct Recorder<'b, F> {
    score: &'b RefCell<F>,
    record: &'b RefCell<Vec<Evaluation>>,
    bounds: [f64; 2],
    limit: usize,
}

impl<F> Clone for Recorder<'_, F> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<F> Copy for Recorder<'_, F> {}

impl<F: FnMut(&[Vec<f64>]) -> Vec<f64>> Recorder<'_, F> {
    fn batch(&self, points: Vec<Vec<f64>>) -> Vec<f64> {
        let room = self.limit.saturating_sub(self.record.borrow().len());
        let [lo, hi] = self.bounds;
        let points: Vec<Vec<f64>> = points
            .into_iter()
            .take(room)
            .map(|p| p.into_iter().map(|x| x.clamp(lo, hi)).collect())
            .collect();
        let scores = (self.score.borrow_mut())(&points);
        // A NaN never reaches the swarm (it would compare as equal to everything).
        let scores: Vec<f64> = points
            .iter()
            .enumerate()
            .map(|(i, _)| {
                scores
                    .get(i)
                    .copied()
                    .filter(|s| !s.is_nan())
                    .unwrap_or(f64::INFINITY)
            })
            .collect();
        self.record.borrow_mut().extend(
            points
                .into_iter()
                .zip(&scores)
                .map(|(point, &score)| Evaluation { point, score }),
        );
        scores
    }

    fn cost_of(&self, point: &[f64], count: usize) -> Vec<f64> {
        let mut scores = self.batch(vec![point.to_vec(); count.min(1)]);
        scores.resize(count, f64::INFINITY);
        scores
    }
}

impl<F: FnMut(&[Vec<f64>]) -> Vec<f64>> CostFunction for Recorder<'_, F> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, point: &Vec<f64>) -> Result<f64, Error> {
        stop_if_caught()?;
        Ok(self
            .cost_of(point, 1)
            .first()
            .copied()
            .unwrap_or(f64::INFINITY))
    }

    fn bulk_cost<P>(&self, points: &[P]) -> Result<Vec<f64>, Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + SyncAlias,
        f64: argmin::core::SendAlias,
        Self: SyncAlias,
    {
        stop_if_caught()?;
        let mut scores = self.batch(points.iter().map(|p| p.borrow().clone()).collect());
        scores.resize(points.len(), f64::INFINITY);
        Ok(scores)
    }
}

/// Ends the optimiser's loop once a signal is caught ([`interrupt`]): its remaining
/// iterations would only score points unrun.
fn stop_if_caught() -> Result<(), Error> {
    interrupt::check().map_err(Error::msg)
}

/// Minimises over `swarm`'s box: `score` gets each generation's points (the first generation
/// starts with the origin) and returns one score per point, in order. Returns every evaluation
/// in order; a caught signal ends the search with an error.
pub fn minimise<F: FnMut(&[Vec<f64>]) -> Vec<f64>>(
    swarm: &Swarm,
    score: F,
) -> Result<Vec<Evaluation>, crate::Error> {
    let n = swarm.particles.max(1);
    let [lo, hi] = swarm.bounds;
    let (min, max) = (vec![lo; swarm.dims], vec![hi; swarm.dims]);
    let span: Vec<f64> = vec![hi - lo; swarm.dims];
    let neg_span: Vec<f64> = span.iter().map(|s| -s).collect();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(swarm.seed);
    let mut positions = vec![vec![0.0; swarm.dims]];
    positions.extend((1..n).map(|_| Vec::<f64>::rand_from_range(&min, &max, &mut rng)));
    let velocities: Vec<Vec<f64>> = (0..n)
        .map(|_| Vec::<f64>::rand_from_range(&neg_span, &span, &mut rng))
        .collect();
    let record = RefCell::new(Vec::with_capacity(swarm.evaluations()));
    let scorer = RefCell::new(score);
    let score = Recorder {
        score: &scorer,
        record: &record,
        bounds: swarm.bounds,
        limit: swarm.evaluations(),
    };
    let costs = score.batch(positions.clone());
    let particles: Vec<Particle<Vec<f64>, f64>> = positions
        .into_iter()
        .zip(velocities)
        .zip(costs)
        .map(|((p, v), c)| Particle::new(p, c, v))
        .collect();
    let generations = swarm.generations();
    if generations > 1 {
        let solver = ParticleSwarm::new((min, max), n).with_rng_generator(rng);
        let state = PopulationState::new()
            .population(particles)
            .max_iters(generations as u64 - 1);
        Executor::new(score, solver)
            .configure(|_| state)
            .run()
            .map_err(|e| crate::Error::Tune(format!("the particle swarm stopped: {e}")))?;
    }
    let polish = swarm.polish();
    let best_point =
        best(&record.borrow()).and_then(|i| record.borrow().get(i).map(|e| e.point.clone()));
    if let (true, Some(from)) = (polish > 0, best_point) {
        let step = 0.05 * (hi - lo);
        let mut simplex = vec![from.clone()];
        for d in 0..swarm.dims {
            let mut p = from.clone();
            if let Some(x) = p.get_mut(d) {
                // Along the axis, into the box.
                *x = if *x + step <= hi {
                    *x + step
                } else {
                    *x - step
                };
            }
            simplex.push(p);
        }
        let solver = NelderMead::new(simplex)
            .with_sd_tolerance(1e-12)
            .map_err(|e| crate::Error::Tune(format!("the simplex could not start: {e}")))?;
        Executor::new(score, solver)
            .configure(|state| state.max_iters(polish as u64))
            .run()
            .map_err(|e| crate::Error::Tune(format!("the simplex stopped: {e}")))?;
    }
    Ok(record.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quadratic bowl in log space with its minimum at `at` (off the start and off-centre).
    fn bowl(at: &[f64]) -> impl Fn(&[Vec<f64>]) -> Vec<f64> + '_ {
        move |points| {
            points
                .iter()
                .map(|x| x.iter().zip(at).map(|(a, b)| (a - b) * (a - b)).sum())
                .collect()
        }
    }

    #[test]
    fn finds_the_minimum_of_a_bowl_within_a_hundredth_of_a_decade() {
        let at = [0.7, -1.3, 0.25, 1.6];
        let swarm = Swarm {
            dims: 4,
            bounds: [-2.0, 2.0],
            particles: 16,
            budget: 400,
            seed: 3,
        };
        let e = minimise(&swarm, &mut bowl(&at)).unwrap();
        assert!(e.len() <= 400);
        assert_eq!(e[0].point, vec![0.0; 4], "the start is evaluated first");
        let b = &e[best(&e).unwrap()];
        for (x, a) in b.point.iter().zip(at) {
            assert!((x - a).abs() < 1e-2, "{:?} vs {at:?}", b.point);
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_evaluations_and_another_seed_others() {
        let swarm = Swarm {
            dims: 3,
            bounds: [-1.0, 2.0],
            particles: 7,
            budget: 50,
            seed: 11,
        };
        let at = [0.3, 0.3, 1.1];
        let a = minimise(&swarm, &mut bowl(&at)).unwrap();
        // Five generations of 7 in 3/4 of the budget, then at most 15 steps of the simplex.
        assert_eq!((swarm.generations(), swarm.polish()), (5, 15));
        assert!(a.len() > 35 && a.len() <= 50, "{}", a.len());
        assert_eq!(a, minimise(&swarm, &mut bowl(&at)).unwrap());
        let other = Swarm { seed: 12, ..swarm };
        assert_ne!(a, minimise(&other, &mut bowl(&at)).unwrap());
        assert!(
            a.iter()
                .all(|e| e.point.iter().all(|x| (-1.0..=2.0).contains(x)))
        );
    }

    #[test]
    fn failed_points_score_infinity_and_the_search_goes_on() {
        // Everything beyond x = 1 "diverges"; NaN is taken as a failure too.
        let mut score = |points: &[Vec<f64>]| -> Vec<f64> {
            points
                .iter()
                .map(|x| match x[0] {
                    v if v > 1.0 => f64::INFINITY,
                    v if v < -1.5 => f64::NAN,
                    v => (v - 0.5).powi(2),
                })
                .collect()
        };
        let swarm = Swarm {
            dims: 1,
            bounds: [-2.0, 2.0],
            particles: 10,
            budget: 200,
            seed: 5,
        };
        let e = minimise(&swarm, &mut score).unwrap();
        assert!(e.len() > 150 && e.len() <= 200, "{}", e.len());
        assert!(e.iter().all(|e| !e.score.is_nan()));
        assert!(e.iter().any(|e| e.score.is_infinite()));
        let b = &e[best(&e).unwrap()];
        assert!((b.point[0] - 0.5).abs() < 1e-3, "{b:?}");
        assert_eq!(
            best(&[Evaluation {
                point: vec![],
                score: f64::INFINITY
            }]),
            None
        );
    }
}
