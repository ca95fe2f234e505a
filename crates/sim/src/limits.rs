//! Every bound the harness enforces, in one place: what a scenario value may be, how large a run
//! and its outputs may grow, and when a run counts as diverged.
//!
//! A value outside these bounds is not a tuning choice but a typo or a unit error (a mass of
//! 1e308 kg, a period of 1e-300 s): it is rejected before anything runs, with its key and line.
//! The bounds are generous — a factor of 10⁶ or more beyond any manipulator — so that no real
//! arm is refused; the scenario schema in [`crate::scenario`] lists which key each one checks.

/// Largest scenario file read \[bytes\]. Scenario files are a few kilobytes.
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// Sample time bounds \[s\]: 0.1 µs to 1 s.
pub const DT: (f64, f64) = (1e-7, 1.0);

/// Largest simulated duration \[s\] (a little over 115 days).
pub const MAX_DURATION_S: f64 = 1e7;

/// Largest number of steps in a run, round(duration / dt) + 1.
pub const MAX_STEPS: f64 = 1e8;

/// Largest link mass and payload \[kg\].
pub const MAX_MASS_KG: f64 = 1e6;

/// Largest link length, path side and |path centre| \[m\].
pub const MAX_LENGTH_M: f64 = 1e3;

/// Largest link inertia about its centre of mass \[kg m²\].
pub const MAX_INERTIA: f64 = 1e9;

/// Largest |gravity| component of a URDF robot's `[plant] gravity` \[m/s²\] (a hundred g).
pub const MAX_GRAVITY: f64 = 1e3;

/// Largest natural frequency ω_n of the reference model \[rad/s\].
pub const MAX_OMEGA_N: f64 = 1e4;

/// Largest ω_n T: a model sampled slower than this is no longer a continuous-time model.
pub const MAX_OMEGA_N_DT: f64 = 100.0;

/// Damping ratio bounds ζ.
pub const ZETA: (f64, f64) = (1e-6, 1e3);

/// Largest adaptation weight (every γ and the fuzzy h_i).
pub const MAX_WEIGHT: f64 = 1e12;

/// Largest σ-modification coefficient \[1/s\].
pub const MAX_SIGMA: f64 = 1e6;

/// Largest fuzzy input range \[m or m/s\] (its smallest is any positive number).
pub const MAX_INPUT_RANGE: f64 = 1e6;

/// Largest torque: torque limits and disturbances \[N·m\].
pub const MAX_TORQUE_NM: f64 = 1e9;

/// Largest joint speed a limit may name \[rad/s or m/s\].
pub const MAX_SPEED: f64 = 1e6;

/// Largest gain bound `[faults] gain_limit`.
pub const MAX_GAIN_LIMIT: f64 = 1e15;

/// Largest disturbance frequency \[Hz\].
pub const MAX_FREQUENCY_HZ: f64 = 1e6;

/// Largest measurement noise standard deviation \[rad or rad/s\].
pub const MAX_NOISE_STD: f64 = 1e3;

/// Largest time of an event (payload pick-up, dropout or burst bounds) \[s\].
pub const MAX_EVENT_TIME_S: f64 = 1e9;

/// Largest `[tune] budget` and `particles` (candidates evaluated; particles of the swarm).
pub const MAX_TUNE_BUDGET: u32 = 1_000_000;

/// Largest `[tune] robust_runs` (campaign draws each candidate is scored on).
pub const MAX_ROBUST_RUNS: u32 = 10_000;

/// The most extreme factor of `[tune] range`, 10⁻¹² to 10¹², and the largest objective weight.
pub const MAX_FACTOR: f64 = 1e12;

/// Largest `[sensor] delay_steps` (and `[campaign] sensor_delay_steps`) \[samples\]: the delay
/// line holds this many measurements at most.
pub const MAX_SENSOR_DELAY_STEPS: u32 = 100_000;

/// Largest `[sensor] bias` \[rad or m\].
pub const MAX_BIAS: f64 = 1e3;

/// Largest `[actuator] slew_rate` \[N·m/s\].
pub const MAX_SLEW_RATE: f64 = 1e15;

/// Largest campaign factor (mass, com, inertia, noise scales).
pub const MAX_SCALE: f64 = 1e6;

/// A run has *diverged* at the first step whose joint angle, joint velocity or commanded torque
/// is not finite or exceeds these magnitudes \[rad, rad/s, N·m\]: no arm turns a million radians
/// per second, and beyond them the plant's integration has no meaning. The run stops there.
pub const DIVERGED_Q_RAD: f64 = 1e6;
/// See [`DIVERGED_Q_RAD`].
pub const DIVERGED_Q_DOT_RAD_S: f64 = 1e6;
/// See [`DIVERGED_Q_RAD`].
pub const DIVERGED_TORQUE_NM: f64 = 1e12;

/// Largest total size of a run's CSV logs \[bytes\] (2 GiB); a larger run must decimate its logs
/// with `[output] every = k`.
pub const MAX_CSV_BYTES: u64 = 2 << 30;

/// Rows of a run kept in memory for its figures; longer runs keep every k-th row.
pub const FIGURE_ROWS: usize = 100_000;

/// Points of a campaign figure's curve (the distribution is sampled at this many ranks).
pub const CAMPAIGN_FIGURE_POINTS: usize = 2_000;

/// Runs of a campaign computed between two writes of its streamed outputs.
pub const CAMPAIGN_CHUNK: usize = 4_096;

/// Largest line of a shard file \[bytes\].
pub const MAX_SHARD_LINE_BYTES: usize = 1 << 16;
