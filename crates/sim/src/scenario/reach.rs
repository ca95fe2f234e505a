//! Can a robot's tip follow the path? The task-space check of a URDF robot, at prepare time.
//!
//! The paper's two-link arm has its reach in closed form (an annulus, checked by
//! [`super::trajectory::out_of_reach`]); a chain read from a URDF has not, so its task space is
//! sampled:
//!
//! 1. **Directions the arm cannot move in.** The task Jacobian J(q) (P × N) is evaluated at
//!    [`PROBES`] configurations spread over joint space. If at every one of them its smallest
//!    singular value is below [`RANK_TOLERANCE`] of its largest, the arm cannot move its tip
//!    along some task direction in any configuration — a planar arm asked to track z, a robot
//!    whose joints all turn about one axis — and the task axes are refused, the direction named.
//! 2. **The start.** The solver of [`SimArm::start`] from `[plant] q0`; if it fails, other seeds
//!    tell an unreachable start (the path's fault) from a seed too far from any solution (the
//!    seed's fault, with a seed that works in the message).
//! 3. **The whole path.** One lap (the path repeats it) is sampled at [`SAMPLES`] instants,
//!    corners included, and each point solved from the last solution (other seeds when that
//!    fails). The first point no seed reaches is refused with its time and coordinates; a path
//!    along which J is rank-deficient at every sample is refused like (1); a point where J's
//!    smallest singular value falls below [`NEAR_SINGULAR`] of its largest is a warning naming
//!    the time and the point — the run goes ahead, but its torques may be large there.

use nalgebra::{Matrix3, SMatrix, SVector};
use sac_plant::{IkOptions, inverse_kinematics_with};

use crate::arm::SimArm;
use crate::path::TaskPath;

/// Configurations at which the task Jacobian's rank is probed.
pub const PROBES: usize = 16;

/// Path points solved for along one lap.
pub const SAMPLES: usize = 512;

/// J is rank-deficient where σ_min / σ_max is below this.
pub const RANK_TOLERANCE: f64 = 1e-9;

/// A point of the path where σ_min / σ_max is below this is near a singularity (a warning).
pub const NEAR_SINGULAR: f64 = 1e-3;

/// Why the tip cannot follow the path. Its `Display` says so in task coordinates; the scenario's
/// error ([`LoadedScenario::prepare_any`](crate::scenario::LoadedScenario::prepare_any)) names
/// the robot, the axes and the key to change.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ReachError {
    /// The tip cannot move along `direction` (task coordinates) anywhere it was probed — in any
    /// configuration (`along_path` false) or at any point of the path (`along_path` true).
    Immobile {
        /// The direction, a unit vector of the task axes.
        direction: Vec<f64>,
        /// Probed along the path rather than over joint space.
        along_path: bool,
    },
    /// The solver does not reach the start from the seed, but from `solution`'s seed it does.
    Seed {
        /// The path's start.
        point: Vec<f64>,
        /// How near the seed's solve came \[m\].
        residual: f64,
        /// A configuration with the tip on the start.
        solution: Vec<f64>,
    },
    /// No seed puts the tip on the path at time `t`.
    Unreachable {
        /// The time \[s\] of the first point out of reach (0: the start).
        t: f64,
        /// That point.
        point: Vec<f64>,
        /// The nearest the tip came \[m\].
        residual: f64,
    },
}

impl std::fmt::Display for ReachError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReachError::Immobile {
                direction,
                along_path,
            } => {
                let wherever = if *along_path {
                    "anywhere along the path"
                } else {
                    "in any configuration"
                };
                write!(
                    f,
                    "the tip cannot move along the direction {direction:.3?} {wherever}"
                )
            }
            ReachError::Seed {
                point,
                residual,
                solution,
            } => write!(
                f,
                "from the seed the solver stops {residual:.3e} m from the path's start {}, which it reaches from q0 = {solution:.3?}",
                coordinates(point)
            ),
            ReachError::Unreachable { t, point, residual } => write!(
                f,
                "the path's point {} at t = {t} s is out of reach: the tip comes no nearer than {residual:.3e} m",
                coordinates(point)
            ),
        }
    }
}

impl std::error::Error for ReachError {}

/// What the check found for a path the robot can follow.
#[derive(Clone, Debug, PartialEq)]
pub struct Reach<const N: usize> {
    /// The start configuration (what [`SimArm::start`] gives from the seed).
    pub q0: SVector<f64, N>,
    /// The worst conditioning along the path: (σ_min / σ_max, time, point).
    pub worst: (f64, f64, Vec<f64>),
}

impl<const N: usize> Reach<N> {
    /// A warning when the path passes near a singularity.
    pub fn warning(&self) -> Option<String> {
        let (ratio, t, point) = &self.worst;
        (*ratio < NEAR_SINGULAR).then(|| {
            format!(
                "the path passes near a singularity at t = {t:.3} s, at {}: there the task Jacobian's smallest singular value is {ratio:.1e} of its largest (below {NEAR_SINGULAR:e}), so tracking may need large joint speeds and torques",
                coordinates(point)
            )
        })
    }
}

/// A point as `(x, y, z) m` to a tenth of a millimetre (no `-0.0000`).
pub fn coordinates(p: &[f64]) -> String {
    let parts: Vec<String> = p
        .iter()
        .map(|v| if v.abs() < 5e-5 { 0.0 } else { *v })
        .map(|v| format!("{v:.4}"))
        .collect();
    format!("({}) m", parts.join(", "))
}

/// A direction in words: an axis name when it is one (`z`), else its components.
pub fn direction_in_words(direction: &[f64], axes: &[&str]) -> String {
    if let Some(i) = direction.iter().position(|d| d.abs() > 1.0 - 1e-6) {
        return axes
            .get(i)
            .map_or_else(|| format!("axis {i}"), |a| (*a).to_string());
    }
    let parts: Vec<String> = direction.iter().map(|v| format!("{v:.3}")).collect();
    format!("the direction ({}) of the task axes", parts.join(", "))
}

/// σ_min / σ_max of J (0 when J is zero or not finite) and the unit task direction of σ_min.
///
/// The eigenvalues of J Jᵀ (P × P, P ≤ 3) are those of the 3 × 3 block diagonal
/// diag(J Jᵀ, c E) less the padding's, c = trace(J Jᵀ) being at least its largest: the P
/// smallest of the three.
fn conditioning<const N: usize, const P: usize>(j: &SMatrix<f64, P, N>) -> (f64, SVector<f64, P>) {
    let jjt: SMatrix<f64, P, P> = j * j.transpose();
    if P > 3 || !jjt.iter().all(|v| v.is_finite()) {
        return (0.0, SVector::zeros());
    }
    let c = jjt.trace();
    let padded = Matrix3::from_fn(|r, k| match (r < P, k < P) {
        (true, true) => jjt.get((r, k)).copied().unwrap_or(0.0),
        (false, false) if r == k => c,
        _ => 0.0,
    });
    let eigen = padded.symmetric_eigen();
    let value = |i: usize| eigen.eigenvalues.get(i).copied().unwrap_or(f64::NAN);
    let mut order = [0, 1, 2];
    order.sort_by(|a, b| value(*a).total_cmp(&value(*b)));
    let [imin, ..] = order;
    let lmin = value(imin);
    let lmax = order.get(P.saturating_sub(1)).map_or(0.0, |&i| value(i));
    let direction =
        SVector::from_fn(|i, _| eigen.eigenvectors.get((i, imin)).copied().unwrap_or(0.0));
    let ratio = if lmax > 0.0 {
        (lmin.max(0.0) / lmax).sqrt()
    } else {
        0.0
    };
    (ratio, direction)
}

/// Seeds spread over joint space, the same every time: each joint in (−π, π) along an additive
/// recurrence of its own irrational step.
fn spread<const N: usize>(k: usize) -> SVector<f64, N> {
    SVector::from_fn(|i, _| {
        let step = (2.0_f64 + i as f64).sqrt().fract();
        let x = ((k as f64 + 0.5) * step + 0.5 * i as f64).fract();
        std::f64::consts::PI * (2.0 * x - 1.0)
    })
}

/// The options of the path's solves: within 1 µm (the start itself is solved to 1e-10 m by
/// [`SimArm::start`]), so that a point on the boundary of the reach, where the solver slows,
/// still counts as reached.
fn options(target: &[f64]) -> IkOptions {
    let norm = target.iter().map(|v| v * v).sum::<f64>().sqrt();
    IkOptions {
        tolerance: 1e-6 * (1.0 + norm),
        seed_tolerance: 1e-6 * (1.0 + norm),
        max_iterations: 200,
    }
}

/// Solves for `target` from `first`, then from zero and the spread seeds: the solution, or the
/// smallest residual seen.
fn solve<A: SimArm<N, P>, const N: usize, const P: usize>(
    arm: &A,
    target: &SVector<f64, P>,
    first: &SVector<f64, N>,
) -> Result<SVector<f64, N>, f64> {
    let options = options(target.as_slice());
    let mut best = f64::INFINITY;
    let seeds = core::iter::once(*first)
        .chain(core::iter::once(SVector::zeros()))
        .chain((0..PROBES).map(spread::<N>));
    for seed in seeds {
        match inverse_kinematics_with(arm, target, &seed, &options) {
            Ok(q) => return Ok(q),
            Err(sac_plant::IkError::NoConvergence { residual, .. }) => best = best.min(residual),
            Err(_) => {}
        }
    }
    Err(best)
}

/// Checks that `arm` can follow `path` (one lap of `period` seconds) from the seed `seed` (see
/// the [module](self)).
pub fn check<A: SimArm<N, P, Start = SVector<f64, N>>, const N: usize, const P: usize>(
    arm: &A,
    path: &TaskPath,
    period: f64,
    seed: &SVector<f64, N>,
) -> Result<Reach<N>, ReachError> {
    // 1. Directions the arm cannot move in, in any configuration.
    let probes = core::iter::once(*seed).chain((0..PROBES).map(spread::<N>));
    let mut immobile = None;
    for q in probes {
        let (ratio, direction) = conditioning(&arm.jacobian(&q));
        if ratio >= RANK_TOLERANCE {
            immobile = None;
            break;
        }
        immobile.get_or_insert(direction);
    }
    if let Some(direction) = immobile {
        return Err(ReachError::Immobile {
            direction: direction.as_slice().to_vec(),
            along_path: false,
        });
    }
    // 2. The start.
    let start = path.start_point::<P>();
    let q0 = match arm.start(&start, seed) {
        Ok(q0) => q0,
        Err(_) => {
            // How near the start's own solve came, and whether looser solves get there.
            let residual = match sac_plant::inverse_kinematics(arm, &start, seed) {
                Err(sac_plant::IkError::NoConvergence { residual, .. }) => residual,
                _ => f64::NAN,
            };
            let from_seed = inverse_kinematics_with(arm, &start, seed, &options(start.as_slice()));
            let point = start.as_slice().to_vec();
            return Err(match (from_seed, solve(arm, &start, &SVector::zeros())) {
                (Err(_), Ok(solution)) => ReachError::Seed {
                    point,
                    residual,
                    solution: solution.as_slice().to_vec(),
                },
                (_, Err(best)) => ReachError::Unreachable {
                    t: 0.0,
                    point,
                    residual: best.min(residual),
                },
                // Within a micrometre but not within the start's tolerance: the edge of reach.
                (Ok(_), Ok(_)) => ReachError::Unreachable {
                    t: 0.0,
                    point,
                    residual,
                },
            });
        }
    };
    // 3. One lap of the path, each point from the last solution.
    let (ratio0, direction0) = conditioning(&arm.jacobian(&q0));
    let mut worst = (ratio0, 0.0, start.as_slice().to_vec());
    let mut rank_deficient = ratio0 < RANK_TOLERANCE;
    let mut q = q0;
    for k in 1..=SAMPLES {
        let t = period * k as f64 / SAMPLES as f64;
        let target = SVector::<f64, P>::from_fn(|i, _| path.sample_axes(t).0.at(i));
        q = solve(arm, &target, &q).map_err(|residual| ReachError::Unreachable {
            t,
            point: target.as_slice().to_vec(),
            residual,
        })?;
        let (ratio, _) = conditioning(&arm.jacobian(&q));
        rank_deficient &= ratio < RANK_TOLERANCE;
        if ratio < worst.0 {
            worst = (ratio, t, target.as_slice().to_vec());
        }
    }
    if rank_deficient {
        return Err(ReachError::Immobile {
            direction: direction0.as_slice().to_vec(),
            along_path: true,
        });
    }
    Ok(Reach { q0, worst })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reach_error_says_what_in_task_coordinates() {
        let e = ReachError::Unreachable {
            t: 0.5,
            point: vec![1.0, -2.0],
            residual: 0.01,
        };
        assert_eq!(
            e.to_string(),
            "the path's point (1.0000, -2.0000) m at t = 0.5 s is out of reach: the tip comes no nearer than 1.000e-2 m"
        );
        let e = ReachError::Immobile {
            direction: vec![0.0, 1.0],
            along_path: true,
        };
        assert_eq!(
            e.to_string(),
            "the tip cannot move along the direction [0.000, 1.000] anywhere along the path"
        );
    }
}
