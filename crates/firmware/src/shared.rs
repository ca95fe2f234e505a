//! The closed loop the firmware runs, shared word for word by the firmware (`src/main.rs`, on the
//! chip) and by `build.rs` (on the host, to compute the reference the chip must match bit for bit).
//!
//! Both sides compile this same file against the same crates (`sac-closed-loop`'s [`ClosedLoop`] in
//! `f32`, nalgebra with `libm-force`); the control and plant steps use only `+ − × ÷` and
//! `sac_scalar::sincos_f32`, so IEEE-754 single precision gives the same bits everywhere.
//!
//! The board's signals (`sac-io`, [`Io`]) are here too: the encoders and the velocity estimator
//! the chip runs over the DSAC run's angles ([`run_velocity`]), the actuator model it runs over
//! that run's torques ([`run_actuator`]), and the closed loop that senses the arm through both
//! ([`run_sensed`], the RTIC application's). Their maths is `+ − × ÷`, comparisons and libm's
//! `roundf`, the same bits on both sides too.

use core::fmt::{self, Debug, Write};

use nalgebra::{Vector2, Vector3};
use sac_adapt::{Channels, StepOutput, TrackingParams};
use sac_adapt::{
    Controller, Dmsac, DmsacParams, Dsac, DsacGains, DsacParams, DsacState, Fuzzy, FuzzyParams,
    ParamError,
};
use sac_closed_loop::{ClosedLoop, Corner, Direction, Sample, SquarePath};
use sac_io::{ActuatorModel, ActuatorState, Axis, Encoder, EstimatorState, VelocityEstimator};
use sac_plant::{ArmParams, ArmState, Elbow, PlanarArm, TwoLinkArm, Unreachable};
use sac_scalar::{FNV1A64_OFFSET_BASIS, fnv1a64_update};

/// Controller and plant sample time T \[s\] (docs/model.md §8).
pub const DT: f32 = 1e-3;
/// Closed-loop steps per controller: 10 s of simulated time.
pub const STEPS: u32 = 10_000;
/// `f32` values recorded per step: τ\[n\] (2), y_m\[n\] (4), then the arm's q, q̇ after the step (4).
pub const RECORD: usize = 10;
/// Bytes of one controller's reference: `STEPS` records of `RECORD` little-endian `f32`s.
pub const REFERENCE_BYTES: usize = STEPS as usize * RECORD * 4;

/// The arm type every controller here is built for.
pub type Arm = TwoLinkArm<f32>;

/// The paper scenario in `f32`: the arm, the square path and the controllers.
pub struct Setup {
    /// The paper's arm (plant and kinematics).
    pub arm: Arm,
    /// The paper's square path.
    pub path: SquarePath<f32>,
    /// Case 3, DSAC with the paper's gains.
    pub dsac: Dsac<f32, Arm>,
    /// Case 1, DMSAC with the paper's gains.
    pub dmsac: Dmsac<f32, Arm>,
    /// Case 2, the fuzzy controller with the project's h_i, table evaluation.
    pub fuzzy: Fuzzy<f32, Arm>,
    /// The board's encoders, velocity estimator and actuator.
    pub io: Io,
}

/// Why the scenario could not be set up.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub enum SetupError {
    /// A parameter failed validation.
    Param(ParamError),
    /// The path's start is out of the arm's reach.
    Unreachable(Unreachable),
}

impl From<ParamError> for SetupError {
    fn from(e: ParamError) -> Self {
        Self::Param(e)
    }
}

impl From<Unreachable> for SetupError {
    fn from(e: Unreachable) -> Self {
        Self::Unreachable(e)
    }
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Param(e) => write!(f, "invalid parameter: {e}"),
            Self::Unreachable(e) => write!(f, "{e}"),
        }
    }
}

/// Builds the paper scenario (docs/model.md §6–8) in `f32`.
pub fn setup() -> Result<Setup, SetupError> {
    let arm = TwoLinkArm::new(ArmParams::<f32>::paper())?;
    Ok(Setup {
        arm,
        path: SquarePath::paper(),
        dsac: DsacParams::paper().build(arm)?,
        dmsac: DmsacParams::paper().build(arm)?,
        fuzzy: FuzzyParams::paper().build(arm)?,
        io: Io::new()?,
    })
}

/// What is compared with the host at step n: τ\[n\], y_m\[n\], and the arm state after the step.
pub fn record<G>(sample: &Sample<f32, G>, next: &ArmState<f32>) -> [f32; RECORD] {
    let tau = sample.out.tau;
    let [[x, y], [x_dot, y_dot]]: [[f32; 2]; 2] = sample.out.y_m.into();
    [
        tau.x,
        tau.y,
        x,
        y,
        x_dot,
        y_dot,
        next.q.x,
        next.q.y,
        next.q_dot.x,
        next.q_dot.y,
    ]
}

/// Runs [`STEPS`] steps of the paper's closed loop with `controller`. `step` takes one step (the
/// host passes [`ClosedLoop::step`]; the firmware the same call between two SysTick reads);
/// `visit(n, record)` sees every step's [`record`]. Returns the controller's final state.
pub fn run<'a, C: Controller<f32>>(
    controller: &'a C,
    s: &'a Setup,
    mut step: impl FnMut(&mut ClosedLoop<'a, f32, C>) -> Sample<f32, C::Gains>,
    mut visit: impl FnMut(u32, &[f32; RECORD]),
) -> Result<C::State, SetupError> {
    let mut sim = ClosedLoop::start(controller, &s.arm, &s.path, DT, Elbow::Positive)?;
    for _ in 0..STEPS {
        let sample = step(&mut sim);
        visit(sample.n, &record(&sample, &sim.arm));
    }
    Ok(sim.state)
}

/// Encoder counts per joint revolution: the board example's 2,048-line encoder in ×4 quadrature
/// behind a 128:1 gear, 2²⁰ (Δ = 6.0 µrad, 27 µm at the end of a 4.5 m link). Direct drive (the
/// board's 8,192 counts, 3.5 mm there) makes the paper's DSAC chatter: the estimate's ripple
/// reaches τ through its velocity gains.
pub const COUNTS_PER_REV: u32 = 4 * 2_048 * 128;
/// The velocity estimator's cut-off \[Hz\], the board example's: far below the loop's Nyquist
/// frequency (500 Hz), and 12 times the reference model's ωn = 10 rad/s (1.6 Hz), where its lag
/// is 4.5°.
pub const VELOCITY_CUTOFF_HZ: f64 = 20.0;
/// The actuator the chip times: a slew limit of 5 000 N·m/s, a resolution of 0.05 N·m and a
/// 200 Hz current loop on both joints (every stage on).
pub const ACTUATOR: ([f64; 2], [f64; 2], [f64; 2]) = ([5_000.0; 2], [0.05; 2], [200.0; 2]);

/// The board's signals in `f32` (`sac-io`), built once like the controllers.
#[derive(Clone, Copy, Debug)]
pub struct Io {
    /// Two revolute joints' encoders of [`COUNTS_PER_REV`].
    pub encoder: Encoder<f32, 2>,
    /// The velocity estimator at [`VELOCITY_CUTOFF_HZ`], sampled every [`DT`].
    pub estimator: VelocityEstimator<f32, 2>,
    /// The drive of [`ACTUATOR`].
    pub actuator: ActuatorModel<f32, 2>,
}

impl Io {
    /// Builds the encoders, the estimator and the actuator.
    pub fn new() -> Result<Self, ParamError> {
        let dt = f64::from(DT);
        let (slew, resolution, bandwidth) = ACTUATOR;
        Ok(Self {
            encoder: Encoder::new([COUNTS_PER_REV; 2], [Axis::Revolute; 2])?,
            estimator: VelocityEstimator::new([VELOCITY_CUTOFF_HZ; 2], dt)?,
            actuator: ActuatorModel::new(Some(slew), Some(resolution), Some(bandwidth), dt)?,
        })
    }

    /// The counters of encoders at angles `q`: `round(q/Δ)` per joint (what a quadrature
    /// counter holds, counted from q = 0).
    pub fn counts(&self, q: &Vector2<f32>) -> [i32; 2] {
        let step = self.encoder.step();
        // `as` saturates (NaN → 0): a sample the counter cannot hold never panics.
        [
            libm::roundf(q.x / step.x) as i32,
            libm::roundf(q.y / step.y) as i32,
        ]
    }

    /// What a sensed controller measures of the simulated `arm`: the encoders' angles
    /// ([`Encoder::quantise`]) and the estimator's velocity from them.
    pub fn sense(&self, state: &mut EstimatorState<f32, 2>, arm: &ArmState<f32>) -> ArmState<f32> {
        let q = self.encoder.quantise(&arm.q);
        ArmState {
            q,
            q_dot: self.estimator.update(state, &q),
        }
    }
}

/// The values of each record of a reference (little-endian `f32`s, [`RECORD`] a record).
pub fn records(reference: &[u8]) -> impl Iterator<Item = [f32; RECORD]> + '_ {
    reference.chunks_exact(RECORD * 4).map(|bytes| {
        let mut rec = [f32::NAN; RECORD];
        for (r, b) in rec.iter_mut().zip(bytes.chunks_exact(4)) {
            if let [a, b, c, d] = *b {
                *r = f32::from_le_bytes([a, b, c, d]);
            }
        }
        rec
    })
}

/// The arm's angles q of a closed-loop reference, one a step (after the step).
pub fn recorded_q(reference: &[u8]) -> impl Iterator<Item = Vector2<f32>> + '_ {
    records(reference).map(|[_, _, _, _, _, _, q1, q2, _, _]| Vector2::new(q1, q2))
}

/// The controller's torques τ of a closed-loop reference, one a step.
pub fn recorded_tau(reference: &[u8]) -> impl Iterator<Item = Vector2<f32>> + '_ {
    records(reference).map(|[t1, t2, ..]| Vector2::new(t1, t2))
}

/// Samples at which a joint's angle is lost, `(step, joint)`: the estimator gets NaN there (a
/// failed read) and must hold its estimate. One joint alone, then both in the same sample.
pub const DROPOUTS: [(u32, usize); 3] = [(2_500, 0), (6_000, 0), (6_000, 1)];

/// `f32` values recorded per sample of the velocity estimator: its estimate of q̇ (2).
pub const VELOCITY_RECORD: usize = 2;
/// Bytes of the velocity estimator's reference.
pub const VELOCITY_REFERENCE_BYTES: usize = STEPS as usize * VELOCITY_RECORD * 4;

/// The estimator's input at sample `n` for the arm at `q`: the encoders' counts turned into
/// angles ([`Encoder::angles`]), as a firmware does, NaN at the [`DROPOUTS`].
pub fn velocity_input(io: &Io, n: u32, q: &Vector2<f32>) -> Vector2<f32> {
    let mut angles = io.encoder.angles(&io.counts(q));
    for (i, a) in angles.iter_mut().enumerate() {
        if DROPOUTS.contains(&(n, i)) {
            *a = f32::NAN;
        }
    }
    angles
}

/// Runs the velocity estimator over the angles `q` of a run (one per sample, [`STEPS`] at most,
/// through [`velocity_input`]); `update` takes one estimator step (the host passes
/// [`VelocityEstimator::update`], the firmware the same call between two SysTick reads),
/// `visit(n, estimate)` sees each estimate. Returns the estimator's final state.
pub fn run_velocity(
    io: &Io,
    q: impl IntoIterator<Item = Vector2<f32>>,
    mut update: impl FnMut(&mut EstimatorState<f32, 2>, &Vector2<f32>) -> Vector2<f32>,
    mut visit: impl FnMut(u32, &[f32; VELOCITY_RECORD]),
) -> EstimatorState<f32, 2> {
    let mut state = io.estimator.at_rest();
    for (n, q) in (0..STEPS).zip(q) {
        let v = update(&mut state, &velocity_input(io, n, &q));
        visit(n, &[v.x, v.y]);
    }
    state
}

/// Runs the actuator model over the torques `tau` of a run; `update` takes one actuator step,
/// `visit(n, τ on the joint)` sees each output. Returns the final state.
pub fn run_actuator(
    io: &Io,
    tau: impl IntoIterator<Item = Vector2<f32>>,
    mut update: impl FnMut(&mut ActuatorState<f32, 2>, &Vector2<f32>) -> Vector2<f32>,
    mut visit: impl FnMut(u32, &Vector2<f32>),
) -> ActuatorState<f32, 2> {
    let mut state = io.actuator.at_rest();
    for (n, tau) in (0..STEPS).zip(tau) {
        visit(n, &update(&mut state, &tau));
    }
    state
}

/// The final state of a sensed run: the controller's and the velocity estimator's.
pub type SensedState<S> = (S, EstimatorState<f32, 2>);

/// [`run`] with the controller sensing the arm through the board's signals ([`Io::sense`]):
/// encoder angles and estimated velocities instead of the true state. What the RTIC application
/// runs; `visit(n, record)` sees every step's [`record`] (of the true arm).
pub fn run_sensed<C: Controller<f32>>(
    controller: &C,
    s: &Setup,
    mut visit: impl FnMut(u32, &[f32; RECORD]),
) -> Result<SensedState<C::State>, SetupError> {
    let mut sim = ClosedLoop::start(controller, &s.arm, &s.path, DT, Elbow::Positive)?;
    let mut estimator = s.io.estimator.at_rest();
    for _ in 0..STEPS {
        let sample = sim.step_with(|arm| s.io.sense(&mut estimator, arm), |tau| *tau);
        visit(sample.n, &record(&sample, &sim.arm));
    }
    Ok((sim.state, estimator))
}

/// The fingerprint of a stream of `f32`s: [`sac_scalar::fnv1a64`] of their little-endian bytes.
#[derive(Clone, Copy, Debug)]
pub struct Digest(pub u64);

impl Default for Digest {
    fn default() -> Self {
        Self(FNV1A64_OFFSET_BASIS)
    }
}

impl Digest {
    /// Feeds `values`.
    pub fn feed(&mut self, values: &[f32]) {
        for v in values {
            self.0 = fnv1a64_update(self.0, &v.to_le_bytes());
        }
    }
}

/// [`sac_scalar::fnv1a64`] over formatted text, fed piece by piece as `write!` produces it (no
/// buffer): the fingerprint of a controller's final state (every field, through its `Debug` form,
/// which prints each `f32` in the shortest form that reads back to its bits).
#[derive(Clone, Copy, Debug)]
pub struct Fnv1a(pub u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self(FNV1A64_OFFSET_BASIS)
    }
}

impl Write for Fnv1a {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        self.0 = fnv1a64_update(self.0, s.as_bytes());
        Ok(())
    }
}

/// The fingerprint of `state`: `sac_scalar::fnv1a64` of its `Debug` text (see [`Fnv1a`]).
pub fn fingerprint<S: Debug>(state: &S) -> u64 {
    let mut h = Fnv1a::default();
    // Writing into `Fnv1a` never fails.
    let _ = write!(h, "{state:?}");
    h.0
}

/// `f32` values recorded per step of the three-link case: τ\[n\] (3), then y_m\[n\] (4).
pub const N3_RECORD: usize = 7;
/// Bytes of the three-link case's reference.
pub const N3_REFERENCE_BYTES: usize = STEPS as usize * N3_RECORD * 4;

/// A redundant three-link planar arm (N = 3 joints, P = 2 task axes).
pub type Planar3 = PlanarArm<f32, 3>;

/// DSAC for [`Planar3`] and the square it is commanded along.
pub struct N3Setup {
    /// The paper's gains on both axes, with null-space damping 2 N·m·s.
    pub dsac: Dsac<f32, Planar3, 3, 2>,
    /// A 0.8 m square centred at (1.2, 0.6) m, 8 s per lap.
    pub path: SquarePath<f32>,
}

/// The three-link case: links of 1.0, 0.8 and 0.6 m.
pub fn n3_setup() -> Result<N3Setup, SetupError> {
    let params = DsacParams::<f32, 3, 2> {
        tracking: TrackingParams {
            nullspace_damping: 2.0,
            ..TrackingParams::paper()
        },
        ..DsacParams::paper()
    };
    Ok(N3Setup {
        dsac: params.build(PlanarArm::new([1.0, 0.8, 0.6])?)?,
        path: SquarePath::new([1.2, 0.6], 0.8, 8.0, Direction::Ccw, Corner::LowerRight, 2)?,
    })
}

/// The inputs of step n of the three-link case: a joint trajectory that sweeps the arm (there
/// is no plant: the case measures the controller's step) and the square's command at t = nT.
pub fn n3_inputs(s: &N3Setup, n: u32) -> (Vector3<f32>, Vector3<f32>, Channels<f32>) {
    let t = n as f32 * DT;
    let (sin, cos) = sac_scalar::sincos_f32(0.7 * t);
    (
        Vector3::new(0.3 + 0.2 * sin, 0.6 + 0.3 * cos, 0.4 - 0.2 * sin),
        Vector3::new(0.14 * cos, -0.21 * sin, -0.14 * cos),
        s.path.sample(t),
    )
}

/// Runs [`STEPS`] steps of the three-link case; `step` takes one controller step, `visit(n,
/// record)` sees τ and y_m of every step. Returns the final state.
pub fn run_n3(
    s: &N3Setup,
    mut step: impl FnMut(
        &mut DsacState<f32>,
        &Vector3<f32>,
        &Vector3<f32>,
        &Channels<f32>,
    ) -> StepOutput<f32, DsacGains<f32>, 3, 2>,
    mut visit: impl FnMut(u32, &[f32; N3_RECORD]),
) -> DsacState<f32> {
    let mut state = s.dsac.initial_state(&n3_inputs(s, 0).0);
    for n in 0..STEPS {
        let (q, q_dot, u_m) = n3_inputs(s, n);
        let out = step(&mut state, &q, &q_dot, &u_m);
        let [t1, t2, t3]: [f32; 3] = out.tau.into();
        let [[x, y], [x_dot, y_dot]]: [[f32; 2]; 2] = out.y_m.into();
        visit(n, &[t1, t2, t3, x, y, x_dot, y_dot]);
    }
    state
}
