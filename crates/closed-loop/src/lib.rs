//! The closed loop of the paper's benchmark (docs/model.md §7–8), `#![no_std]`, so that the
//! desktop harness, the benchmarks and the firmware all run the very same loop:
//!
//! * [`SquarePath`]: the desired end-effector path u_m(t) = [x_d; ẋ_d], a square tracked at constant
//!   speed, lap after lap; [`CirclePath`], a circle; [`Path`], what any path gives;
//! * [`ClosedLoop`]: controller and plant stepped together in the order of docs/model.md §8.2 —
//!   read q, q̇, u_m(t); controller step; τ held over \[t, t + T\] while the plant takes one RK4
//!   step. It is generic over the plant (any `sac_plant::Dynamics`), the path and the arm's N
//!   joints and P task axes; its defaults are the paper's two-link arm on a square.
//!
//! ```
//! use sac_adapt::DsacParams;
//! use sac_plant::{ArmParams, Elbow, TwoLinkArm};
//! use sac_closed_loop::{ClosedLoop, SquarePath};
//!
//! let arm = TwoLinkArm::new(ArmParams::<f64>::paper()).unwrap();
//! let dsac = DsacParams::paper().build(arm).unwrap();
//! let path = SquarePath::paper();
//! let mut sim = ClosedLoop::start(&dsac, &arm, &path, 1e-3, Elbow::Positive).unwrap();
//! for _ in 0..1000 {
//!     let sample = sim.step();
//!     // Position error against the reference model, |(x_rm − x_r, y_rm − y_r)|.
//!     assert!(sample.out.e_y.column(0).norm() < 0.02);
//! }
//! ```
//!
//! # Features
//!
//! * `serde`: `Serialize` and `Deserialize` on [`Direction`] and [`Corner`] (kebab-case:
//!   `"ccw"`, `"lower-right"`) and on [`Sample`], a step's record (with the `serde` features of
//!   `sac-plant` and `sac-adapt`, for its [`ArmState`] and
//!   [`StepOutput`]). Not on the paths themselves: [`SquarePath`] and [`CirclePath`] hold
//!   derived values, built from their arguments by `new`.
//! * `defmt`: `defmt::Format` on [`Sample`] and [`OutOfReach`], and the `defmt` features of
//!   `sac-scalar`, `sac-plant` and `sac-adapt`.
#![no_std]
#![deny(missing_docs)]

use nalgebra::{SVector, Vector2};
use sac_adapt::{Channels, Controller, StepOutput};
use sac_plant::{ArmState, Dynamics, Elbow, TwoLinkArm, Unreachable};
use sac_scalar::{ParamError, Real, check_finite, check_positive};

/// The way round the square. With the `serde` feature: `"ccw"` / `"cw"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Direction {
    /// Counter-clockwise (the paper's).
    Ccw,
    /// Clockwise.
    Cw,
}

/// A corner of the square. With the `serde` feature: `"lower-right"`, `"upper-right"`,
/// `"upper-left"`, `"lower-left"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Corner {
    /// (+x, −y): the paper's start.
    LowerRight,
    /// (+x, +y).
    UpperRight,
    /// (−x, +y).
    UpperLeft,
    /// (−x, −y).
    LowerLeft,
}

impl Corner {
    /// Counter-clockwise order starting at the lower right.
    const CCW: [Corner; 4] = [
        Corner::LowerRight,
        Corner::UpperRight,
        Corner::UpperLeft,
        Corner::LowerLeft,
    ];

    fn signs(self) -> (f64, f64) {
        match self {
            Corner::LowerRight => (1.0, -1.0),
            Corner::UpperRight => (1.0, 1.0),
            Corner::UpperLeft => (-1.0, 1.0),
            Corner::LowerLeft => (-1.0, -1.0),
        }
    }
}

/// A square path tracked at constant speed (docs/model.md §7): `laps` laps of `period` seconds
/// each, then at rest on the start corner. At a corner time the velocity is the new side's
/// (docs/model.md §8.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SquarePath<T: Real> {
    /// The four corners in the order they are visited, the start first.
    corners: [Vector2<T>; 4],
    /// The velocity along side k (from corner k to corner k + 1).
    velocities: [Vector2<T>; 4],
    side_time: T,
    period: T,
    laps: u32,
}

impl<T: Real> SquarePath<T> {
    /// A square of side `side` \[m\] centred on `center`, one lap every `period` seconds, `laps`
    /// times. `side`, `period` > 0 and `center` finite (errors name the field); `laps` may be 0
    /// (the path then stays on the start corner).
    pub fn new(
        center: [T; 2],
        side: T,
        period: T,
        direction: Direction,
        start: Corner,
        laps: u32,
    ) -> Result<Self, ParamError> {
        check_finite("center", center[0])?;
        check_finite("center", center[1])?;
        check_positive("side", side)?;
        check_positive("period", period)?;
        let half = side * T::of(0.5);
        let offset = Corner::CCW.iter().position(|c| *c == start).unwrap_or(0);
        let corner_at = |k: usize| {
            let i = match direction {
                Direction::Ccw => (offset + k) % 4,
                Direction::Cw => (offset + 4 - k % 4) % 4,
            };
            let (sx, sy) = Corner::CCW.get(i).copied().unwrap_or(start).signs();
            Vector2::new(center[0] + half * T::of(sx), center[1] + half * T::of(sy))
        };
        let corners = [corner_at(0), corner_at(1), corner_at(2), corner_at(3)];
        let side_time = period * T::of(0.25);
        let speed = side / side_time;
        let velocity = |a: Vector2<T>, b: Vector2<T>| (b - a) / side * speed;
        let [c0, c1, c2, c3] = corners;
        let velocities = [
            velocity(c0, c1),
            velocity(c1, c2),
            velocity(c2, c3),
            velocity(c3, c0),
        ];
        Ok(Self {
            corners,
            velocities,
            side_time,
            period,
            laps,
        })
    }

    /// The paper's path: a 12.6 m square centred on the base, 60 s a lap, counter-clockwise from
    /// the lower-right corner, one lap.
    pub fn paper() -> Self {
        Self {
            corners: [
                Vector2::new(T::of(6.3), T::of(-6.3)),
                Vector2::new(T::of(6.3), T::of(6.3)),
                Vector2::new(T::of(-6.3), T::of(6.3)),
                Vector2::new(T::of(-6.3), T::of(-6.3)),
            ],
            velocities: [
                Vector2::new(T::zero(), T::of(0.84)),
                Vector2::new(T::of(-0.84), T::zero()),
                Vector2::new(T::zero(), T::of(-0.84)),
                Vector2::new(T::of(0.84), T::zero()),
            ],
            side_time: T::of(15.0),
            period: T::of(60.0),
            laps: 1,
        }
    }

    /// Corner `k` of the lap, k = 0 the start (indices wrap).
    pub fn corner(&self, k: usize) -> Vector2<T> {
        self.corners
            .get(k % 4)
            .copied()
            .unwrap_or_else(Vector2::zeros)
    }

    /// The velocity along side `k` (from corner k to corner k + 1; indices wrap).
    pub fn side_velocity(&self, k: usize) -> Vector2<T> {
        self.velocities
            .get(k % 4)
            .copied()
            .unwrap_or_else(Vector2::zeros)
    }

    /// The time to run one side \[s\].
    pub fn side_time(&self) -> T {
        self.side_time
    }

    /// The time of one lap \[s\].
    pub fn period(&self) -> T {
        self.period
    }

    /// The number of laps.
    pub fn laps(&self) -> u32 {
        self.laps
    }

    /// The command u_m(t) = [x_d; ẋ_d] at time `t` \[s\]. Before 0 and after the last lap the path
    /// is at rest on the start corner; a non-finite `t` also gives that rest point.
    pub fn sample(&self, t: T) -> Channels<T> {
        let at_rest = Channels::from_columns(&[self.corner(0), Vector2::zeros()]);
        let end = self.period * T::of_u32(self.laps);
        // NaN takes this branch too.
        if !(t >= T::zero() && t < end) {
            return at_rest;
        }
        let lap_time = t - (t / self.period).floor() * self.period;
        // `as` saturates; the `min` keeps rounding at the lap's end on the last side.
        let k = ((lap_time / self.side_time).floor().as_f64() as usize).min(3);
        let s = lap_time - self.side_time * T::of_u32(k as u32);
        let p = self.corner(k) + self.side_velocity(k) * s;
        Channels::from_columns(&[p, self.side_velocity(k)])
    }
}

/// Why a path leaves an arm's workspace, the annulus |l1 − l2| ≤ |p| ≤ l1 + l2 around the
/// shoulder (see [`SquarePath::check_reach`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum OutOfReach {
    /// A corner, the square's farthest points from the shoulder, lies beyond the outer radius.
    Corner {
        /// The corner \[m\].
        corner: [f64; 2],
        /// Its distance from the shoulder \[m\].
        distance: f64,
        /// The arm's reach l1 + l2 \[m\].
        max_reach: f64,
    },
    /// A side passes inside the inner radius.
    Inside {
        /// The side's nearest distance to the shoulder \[m\].
        distance: f64,
        /// The inner radius |l1 − l2| \[m\].
        min_reach: f64,
    },
}

impl core::fmt::Display for OutOfReach {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            Self::Corner {
                corner: [x, y],
                distance,
                max_reach,
            } => write!(
                f,
                "corner ({x:.3}, {y:.3}) m is {distance:.3} m from the shoulder, beyond the arm's reach of {max_reach:.3} m"
            ),
            Self::Inside {
                distance,
                min_reach,
            } => write!(
                f,
                "the path passes {distance:.3} m from the shoulder, inside the arm's inner reach of {min_reach:.3} m"
            ),
        }
    }
}

impl SquarePath<f64> {
    /// Checks that every point of the square lies in the workspace of a two-link arm with link
    /// lengths `length`: the corners are its farthest points from the shoulder, and each side's
    /// nearest point must lie outside the inner radius |l1 − l2|. Non-finite geometry fails.
    pub fn check_reach(&self, length: [f64; 2]) -> Result<(), OutOfReach> {
        let [l1, l2] = length;
        let (min_reach, max_reach) = ((l1 - l2).abs(), l1 + l2);
        for k in 0..4 {
            let c = self.corner(k);
            let distance = c.norm();
            if !(distance <= max_reach) {
                return Err(OutOfReach::Corner {
                    corner: [c.x, c.y],
                    distance,
                    max_reach,
                });
            }
            let distance = distance_to_segment(&c, &self.corner(k + 1));
            if !(distance >= min_reach) {
                return Err(OutOfReach::Inside {
                    distance,
                    min_reach,
                });
            }
        }
        Ok(())
    }
}

/// Distance from the origin to the segment a–b.
fn distance_to_segment(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 {
        (-a.dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t).norm()
}

/// A desired end-effector path along `P` task axes: the command u_m(t) = [x_d; ẋ_d].
pub trait Path<T: Real, const P: usize = 2> {
    /// The command at time `t` \[s\].
    fn sample(&self, t: T) -> Channels<T, P>;
}

impl<T: Real> Path<T> for SquarePath<T> {
    #[inline]
    fn sample(&self, t: T) -> Channels<T> {
        SquarePath::sample(self, t)
    }
}

impl<T: Real> Path<T> for CirclePath<T> {
    #[inline]
    fn sample(&self, t: T) -> Channels<T> {
        CirclePath::sample(self, t)
    }
}

/// A circle tracked at constant speed, lap after lap: the other shape of the harness's paths.
///
/// It starts at the angle `start` \[rad\] from the centre's +x direction and runs `laps` laps of
/// `period` seconds each, counter-clockwise or clockwise; before 0 and after the last lap the
/// command is the start point at rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CirclePath<T: Real> {
    center: Vector2<T>,
    radius: T,
    start: T,
    /// Signed angular speed \[rad/s\]: positive counter-clockwise.
    omega: T,
    period: T,
    laps: u32,
}

impl<T: Real> CirclePath<T> {
    /// The circle of `radius` (> 0) about `center`, from the angle `start`, one lap per
    /// `period` (> 0) seconds. Errors name `center`, `radius`, `start` or `period`.
    pub fn new(
        center: [T; 2],
        radius: T,
        start: T,
        period: T,
        direction: Direction,
        laps: u32,
    ) -> Result<Self, ParamError> {
        check_finite("center", center[0])?;
        check_finite("center", center[1])?;
        check_positive("radius", radius)?;
        check_finite("start", start)?;
        check_positive("period", period)?;
        let speed = T::two_pi() / period;
        Ok(Self {
            center: Vector2::new(center[0], center[1]),
            radius,
            start,
            omega: match direction {
                Direction::Ccw => speed,
                Direction::Cw => -speed,
            },
            period,
            laps,
        })
    }

    /// The point at angle `a` from the start, and the velocity there.
    fn at(&self, a: T) -> (Vector2<T>, Vector2<T>) {
        let (s, c) = (self.start + a).sincos();
        let p = self.center + Vector2::new(c, s) * self.radius;
        (p, Vector2::new(-s, c) * (self.radius * self.omega))
    }

    /// The radius \[m\].
    pub fn radius(&self) -> T {
        self.radius
    }

    /// The centre \[m\].
    pub fn center(&self) -> Vector2<T> {
        self.center
    }

    /// The command u_m(t) = [x_d; ẋ_d] at time `t` \[s\].
    pub fn sample(&self, t: T) -> Channels<T> {
        let end = self.period * T::of_u32(self.laps);
        // NaN takes this branch too.
        if !(t >= T::zero() && t < end) {
            let (p, _) = self.at(T::zero());
            return Channels::from_columns(&[p, Vector2::zeros()]);
        }
        let (p, v) = self.at(self.omega * t);
        Channels::from_columns(&[p, v])
    }
}

/// What one closed-loop step saw and did.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Sample<T: Real, G, const N: usize = 2, const P: usize = 2> {
    /// The step index n.
    pub n: u32,
    /// Its time t = n T \[s\].
    pub t: T,
    /// The arm's state at t, before the torque was applied (what the controller measured, unless
    /// [`ClosedLoop::step_with`]'s `sense` hook changed that).
    pub arm: ArmState<T, N>,
    /// The state the controller measured: `arm` itself, or what the `sense` hook made of it.
    pub measured: ArmState<T, N>,
    /// The plant output y = [Γ(q); J(q) q̇] (eq. 8) of `measured`, by the controller's kinematics,
    /// as the controller's step computed it ([`Controller::step_measured`]). Where `measured` is
    /// `arm` bit for bit and the simulated arm has the controller's kinematics, it is the true
    /// end-effector's position and velocity.
    pub y: Channels<T, P>,
    /// The command u_m(t).
    pub u_m: Channels<T, P>,
    /// The controller's output at this step.
    pub out: StepOutput<T, G, N, P>,
}

/// A controller and a simulated arm `D` (N joints) in closed loop on a path `S` (P task axes);
/// by default the paper's: the two-link arm on a [`SquarePath`].
#[derive(Clone, Debug)]
pub struct ClosedLoop<
    'a,
    T: Real,
    C: Controller<T, N, P>,
    D = TwoLinkArm<T>,
    S = SquarePath<T>,
    const N: usize = 2,
    const P: usize = 2,
> {
    controller: &'a C,
    plant: &'a D,
    path: &'a S,
    dt: T,
    n: u32,
    /// The simulated arm's state at the next step's time.
    pub arm: ArmState<T, N>,
    /// The controller's state.
    pub state: C::State,
}

impl<'a, T: Real, C: Controller<T>> ClosedLoop<'a, T, C> {
    /// The initial condition of docs/model.md §8.3: the arm at rest on the path's start corner with
    /// the given elbow, the controller's reference model at rest there, integral gains zero.
    pub fn start(
        controller: &'a C,
        plant: &'a TwoLinkArm<T>,
        path: &'a SquarePath<T>,
        dt: T,
        elbow: Elbow,
    ) -> Result<Self, Unreachable> {
        let q = plant.inverse_kinematics(&path.corner(0), elbow)?;
        Ok(Self::at_rest(controller, plant, path, dt, q))
    }
}

impl<'a, T, C, D, S, const N: usize, const P: usize> ClosedLoop<'a, T, C, D, S, N, P>
where
    T: Real,
    C: Controller<T, N, P>,
    D: Dynamics<T, N>,
    S: Path<T, P>,
{
    /// Any arm and path: the arm at rest at `q`, the controller's reference model at rest at
    /// its tip, integral gains zero.
    pub fn at_rest(controller: &'a C, plant: &'a D, path: &'a S, dt: T, q: SVector<T, N>) -> Self {
        Self {
            controller,
            plant,
            path,
            dt,
            n: 0,
            arm: ArmState::at_rest(q),
            state: controller.initial_state(&q),
        }
    }

    /// The index of the next step.
    pub fn n(&self) -> u32 {
        self.n
    }

    /// Replaces the simulated plant from the next step on (e.g. a payload picked up mid-run). The
    /// controller keeps the kinematics it was built with; only the simulated dynamics change.
    pub fn set_plant(&mut self, plant: &'a D) {
        self.plant = plant;
    }

    /// The simulated plant in use.
    pub fn plant(&self) -> &'a D {
        self.plant
    }

    /// One step at t = nT: u_m(t), the controller's step on the measured arm, then one RK4 step
    /// of the plant with τ held. Returns what the step saw and did.
    ///
    /// The same as [`step_with`](Self::step_with) with identity hooks.
    #[inline]
    pub fn step(&mut self) -> Sample<T, C::Gains, N, P> {
        self.step_with(|arm| *arm, |tau| *tau)
    }

    /// One step with fault-injection hooks: the controller sees `sense(arm)` instead of the arm's
    /// true state (noise, dropouts, NaN bursts), and the plant is driven by `actuate(τ)` instead of
    /// the controller's torque τ (saturation, delay, disturbance). The returned [`Sample`] holds the
    /// arm's *true* state and the controller's *commanded* torque (`out.tau`).
    #[inline]
    pub fn step_with(
        &mut self,
        sense: impl FnOnce(&ArmState<T, N>) -> ArmState<T, N>,
        actuate: impl FnOnce(&SVector<T, N>) -> SVector<T, N>,
    ) -> Sample<T, C::Gains, N, P> {
        self.step_over(self.dt, sense, actuate)
    }

    /// [`step_with`](Self::step_with) over a control period of `interval` instead of T: the
    /// plant integrates `interval` (a jittered period: the true time between two samples),
    /// while the controller, the path and the step's time keep the nominal clock t = nT.
    #[inline]
    pub fn step_over(
        &mut self,
        interval: T,
        sense: impl FnOnce(&ArmState<T, N>) -> ArmState<T, N>,
        actuate: impl FnOnce(&SVector<T, N>) -> SVector<T, N>,
    ) -> Sample<T, C::Gains, N, P> {
        self.step_observed(interval, sense, actuate, |sample| *sample)
    }

    /// [`step_over`](Self::step_over) that hands the step's [`Sample`] to `observe` before the
    /// plant integrates, and returns what `observe` returns. The same step, value for value: the
    /// plant's step does not depend on `observe`, which only reads the sample. A caller that
    /// works through every sample (the harness's metrics and logs) does its work while the
    /// sample is still in registers, instead of keeping the whole sample across the plant's
    /// integration.
    #[inline]
    pub fn step_observed<R>(
        &mut self,
        interval: T,
        sense: impl FnOnce(&ArmState<T, N>) -> ArmState<T, N>,
        actuate: impl FnOnce(&SVector<T, N>) -> SVector<T, N>,
        observe: impl FnOnce(&Sample<T, C::Gains, N, P>) -> R,
    ) -> R {
        let t = T::of_u32(self.n) * self.dt;
        let u_m = self.path.sample(t);
        let arm = self.arm;
        let measured = sense(&arm);
        let (out, y) =
            self.controller
                .step_measured(&mut self.state, &measured.q, &measured.q_dot, &u_m);
        let applied = actuate(&out.tau);
        // The sample is whole before the plant's step, so that it is built once where the
        // caller takes it rather than kept in pieces across the integration and copied after.
        let observed = observe(&Sample {
            n: self.n,
            t,
            arm,
            measured,
            y,
            u_m,
            out,
        });
        self.arm = self.plant.rk4_step(&arm, &applied, interval);
        self.n = self.n.saturating_add(1);
        observed
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use sac_adapt::Kinematics;
    use sac_adapt::channels;

    #[test]
    fn paper_preset_equals_the_general_constructor() {
        let general = SquarePath::<f64>::new(
            [0.0, 0.0],
            12.6,
            60.0,
            Direction::Ccw,
            Corner::LowerRight,
            1,
        )
        .unwrap();
        let paper = SquarePath::<f64>::paper();
        for k in 0..4 {
            assert_abs_diff_eq!(general.corner(k), paper.corner(k), epsilon = 1e-12);
            assert_abs_diff_eq!(
                general.side_velocity(k),
                paper.side_velocity(k),
                epsilon = 1e-12
            );
        }
    }

    #[test]
    fn the_paper_path_visits_its_corners_at_constant_speed() {
        let p = SquarePath::<f64>::paper();
        assert_eq!(p.sample(0.0), channels([6.3, -6.3], [0.0, 0.84]));
        assert_abs_diff_eq!(
            p.sample(7.5),
            channels([6.3, 0.0], [0.0, 0.84]),
            epsilon = 1e-12
        );
        // At a corner time the velocity is the new side's.
        assert_abs_diff_eq!(
            p.sample(15.0),
            channels([6.3, 6.3], [-0.84, 0.0]),
            epsilon = 1e-12
        );
        assert_abs_diff_eq!(
            p.sample(30.0),
            channels([-6.3, 6.3], [0.0, -0.84]),
            epsilon = 1e-12
        );
        assert_abs_diff_eq!(
            p.sample(45.0),
            channels([-6.3, -6.3], [0.84, 0.0]),
            epsilon = 1e-12
        );
        assert_abs_diff_eq!(
            p.sample(59.999),
            channels([6.3 - 0.00084, -6.3], [0.84, 0.0]),
            epsilon = 1e-9
        );
        // After the last lap: at rest on the start.
        assert_eq!(p.sample(60.0), channels([6.3, -6.3], [0.0, 0.0]));
        assert_eq!(p.sample(f64::NAN), channels([6.3, -6.3], [0.0, 0.0]));
    }

    #[test]
    fn clockwise_from_another_corner() {
        let p = SquarePath::<f64>::new([1.0, 2.0], 2.0, 8.0, Direction::Cw, Corner::UpperLeft, 2)
            .unwrap();
        assert_eq!(p.corner(0), Vector2::new(0.0, 3.0));
        assert_eq!(p.corner(1), Vector2::new(2.0, 3.0)); // clockwise from upper-left: right
        assert_eq!(p.corner(2), Vector2::new(2.0, 1.0));
        assert_abs_diff_eq!(
            p.sample(1.0),
            channels([1.0, 3.0], [1.0, 0.0]),
            epsilon = 1e-12
        );
        // Second lap repeats the first; the end is at rest.
        assert_abs_diff_eq!(p.sample(9.0), p.sample(1.0), epsilon = 1e-12);
        assert_eq!(p.sample(16.0), channels([0.0, 3.0], [0.0, 0.0]));
    }

    #[test]
    fn reach_is_checked_at_the_corners_and_along_the_sides() {
        let paper = SquarePath::<f64>::paper();
        // The corners are 6.3√2 = 8.91 m out; the arm reaches 9 m.
        assert_eq!(paper.check_reach([4.5, 4.5]), Ok(()));
        match paper.check_reach([4.4, 4.4]) {
            Err(OutOfReach::Corner { distance, .. }) => {
                assert!((distance - 6.3 * 2.0_f64.sqrt()).abs() < 1e-12)
            }
            other => panic!("{other:?}"),
        }
        // Sides pass 6.3 m from the shoulder at their midpoints: an inner radius of 7 m is hit
        // there, not at a corner.
        match paper.check_reach([8.0, 1.0]) {
            Err(OutOfReach::Inside {
                distance,
                min_reach,
            }) => {
                assert!((distance - 6.3).abs() < 1e-12 && min_reach == 7.0)
            }
            other => panic!("{other:?}"),
        }
        assert!(paper.check_reach([f64::NAN, 4.5]).is_err());
    }

    #[test]
    fn invalid_paths_are_named() {
        let bad = |c, s, t| SquarePath::<f64>::new(c, s, t, Direction::Ccw, Corner::LowerRight, 1);
        assert_eq!(
            bad([0.0, 0.0], 0.0, 60.0),
            Err(ParamError::NonPositive("side"))
        );
        assert_eq!(
            bad([0.0, 0.0], 1.0, f64::NAN),
            Err(ParamError::NonFinite("period"))
        );
        assert_eq!(
            bad([f64::INFINITY, 0.0], 1.0, 1.0),
            Err(ParamError::NonFinite("center"))
        );
    }

    /// A step follows docs/model.md §8.2, checked against the loop written out by hand: u_m(nT)
    /// from the path, the controller's step on the arm's state, then one RK4 step of the plant
    /// with that τ held. Then each hook, against the plant and controller stepped by hand.
    #[test]
    fn a_step_is_the_controller_then_rk4_with_tau_held_and_the_hooks_act_where_they_say() {
        const DT: f64 = 1e-3;
        let arm = TwoLinkArm::new(sac_plant::ArmParams::<f64>::paper()).unwrap();
        let dsac = sac_adapt::DsacParams::paper().build(arm).unwrap();
        let path = SquarePath::paper();
        let mut a = ClosedLoop::start(&dsac, &arm, &path, DT, Elbow::Positive).unwrap();
        let mut state = dsac.initial_state(&a.arm.q);
        let mut x = a.arm;
        for n in 0..500u32 {
            let t = f64::from(n) * DT;
            let u_m = path.sample(t);
            let out = dsac.step(&mut state, &x.q, &x.q_dot, &u_m);
            let s = a.step();
            assert_eq!((s.n, s.t, s.arm, s.u_m), (n, t, x, u_m), "step {n}");
            assert_eq!(s.out, out, "step {n}");
            // Without a sense hook the controller measured the true state, and y is the arm's
            // own output there.
            assert_eq!(
                (s.measured, s.y),
                (x, arm.output(&x.q, &x.q_dot)),
                "step {n}"
            );
            x = arm.rk4_step(&x, &out.tau, DT);
            assert_eq!(a.arm, x, "step {n}");
            assert_eq!(a.state, state, "step {n}");
        }
        let t = f64::from(a.n()) * DT;
        // The controller's step at the next sample, as `step` will compute it.
        let commanded = |q: Vector2<f64>| {
            let mut st = a.state;
            dsac.step(&mut st, &q, &a.arm.q_dot, &path.sample(t))
        };
        let driven = arm.rk4_step(&a.arm, &commanded(a.arm.q).tau, DT);
        // A disturbance added to τ: the plant moves under τ + d, the sample reports τ.
        let d = Vector2::new(25.0, -10.0);
        let mut b = a.clone();
        let s = b.step_with(|s| *s, |tau| tau + d);
        assert_eq!(s.out, commanded(a.arm.q));
        assert_eq!(b.arm, arm.rk4_step(&a.arm, &(s.out.tau + d), DT));
        assert_ne!(b.arm, driven);
        // A dead actuator: the plant coasts under zero torque; the controller still commands one.
        let mut c = a.clone();
        let s = c.step_with(|s| *s, |_| Vector2::zeros());
        assert!(s.out.tau.norm() > 0.0);
        assert_eq!(c.arm, arm.rk4_step(&a.arm, &Vector2::zeros(), DT));
        assert_ne!(c.arm, driven);
        // A sensor offset changes what the controller sees, not the true state: the sample holds
        // the true state, and the plant steps from it under the torque computed on the offset one.
        let offset = Vector2::new(0.01, 0.0);
        let mut e = a.clone();
        let s = e.step_with(
            |s| ArmState {
                q: s.q + offset,
                q_dot: s.q_dot,
            },
            |t| *t,
        );
        assert_eq!(s.arm, a.arm);
        assert_eq!(s.measured.q, a.arm.q + offset);
        assert_eq!(s.y, arm.output(&(a.arm.q + offset), &a.arm.q_dot));
        assert_eq!(s.out, commanded(a.arm.q + offset));
        assert_ne!(s.out.tau, commanded(a.arm.q).tau);
        assert_eq!(e.arm, arm.rk4_step(&a.arm, &s.out.tau, DT));
        // A heavier plant: the same command, integrated with the heavier arm's dynamics.
        let heavy = TwoLinkArm::new(sac_plant::ArmParams {
            mass: [3.0, 3.0],
            ..sac_plant::ArmParams::paper()
        })
        .unwrap();
        let mut f = a.clone();
        f.set_plant(&heavy);
        assert_eq!(f.plant(), &heavy);
        let s = f.step();
        assert_eq!(s.out, commanded(a.arm.q));
        assert_eq!(f.arm, heavy.rk4_step(&a.arm, &s.out.tau, DT));
        assert!((f.arm.q_dot - a.arm.q_dot).norm() < (driven.q_dot - a.arm.q_dot).norm());
        // A longer control period: the plant integrates it, the controller and the clock do not.
        let mut g = a.clone();
        let s = g.step_over(1.3 * DT, |s| *s, |t| *t);
        assert_eq!((s.t, s.out), (t, commanded(a.arm.q)));
        assert_eq!(g.arm, arm.rk4_step(&a.arm, &s.out.tau, 1.3 * DT));
        assert_eq!(g.n(), a.n() + 1);
        assert_eq!(
            g.step().t,
            f64::from(a.n() + 1) * DT,
            "the next step keeps the nominal clock"
        );
        // `step_observed` sees the sample `step_over` returns, and the plant steps as there.
        let mut h = a.clone();
        let mut observed = None;
        let r = h.step_observed(
            1.3 * DT,
            |s| *s,
            |t| t + d,
            |s| {
                observed = Some(*s);
                s.n + 7
            },
        );
        let mut i = a.clone();
        let s = i.step_over(1.3 * DT, |s| *s, |t| t + d);
        assert_eq!((observed, r), (Some(s), a.n() + 7));
        assert_eq!((h.arm, h.n(), h.state), (i.arm, i.n(), i.state));
    }
}
