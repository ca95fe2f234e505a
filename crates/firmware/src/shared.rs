//! The closed loop the firmware runs, shared word for word by the firmware (`src/main.rs`, on the
//! chip) and by `build.rs` (on the host, to compute the reference the chip must match bit for bit).
//!
//! Both sides compile this same file against the same crates (`sac-scenario`'s [`ClosedLoop`] in
//! `f32`, nalgebra with `libm-force`); the control and plant steps use only `+ − × ÷` and
//! `sac_scalar::sincos_f32`, so IEEE-754 single precision gives the same bits everywhere.

use core::fmt::{self, Debug, Write};

use nalgebra::Vector3;
use sac_adapt::{Channels, StepOutput, TrackingParams};
use sac_adapt::{
    Controller, Dmsac, DmsacParams, Dsac, DsacGains, DsacParams, DsacState, Fuzzy, FuzzyParams,
    ParamError,
};
use sac_plant::{ArmParams, ArmState, Elbow, PlanarArm, TwoLinkArm, Unreachable};
use sac_scalar::{FNV1A64_OFFSET_BASIS, fnv1a64_update};
use sac_scenario::{ClosedLoop, Corner, Direction, Sample, SquarePath};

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
}

/// Why the scenario could not be set up.
#[derive(Clone, Copy, Debug)]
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
