//! Status codes: what every function of the C ABI returns, each naming what is wrong.
#![forbid(unsafe_code)]

use sac_scalar::ParamError;

/// What a call did. `SAC_STATUS_OK` is 0; the two faults (1, 2) are steps the controller ignored
/// (τ = 0 written, its state untouched, as the Rust `Controller` does); everything else is a
/// call that did nothing because an argument was wrong, and the name says which.
/// `sac_status_str` gives a sentence for each.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SacStatus {
    /// Done.
    Ok = 0,
    /// The step was ignored: q, q̇ or u_m held a NaN or an infinity (τ = 0 written).
    FaultNonFiniteInput = 1,
    /// The step was ignored: its arithmetic overflowed (τ = 0 written).
    FaultNonFiniteResult = 2,
    /// `storage` is NULL.
    NullStorage = 10,
    /// `storage` is not aligned to `SAC_STORAGE_ALIGN` bytes.
    MisalignedStorage = 11,
    /// `storage_size` is smaller than the controller needs for this arm (`sac_*_storage_size`).
    StorageTooSmall = 12,
    /// `storage` does not hold a controller of this kind and precision (not initialised by this
    /// controller's `sac_*_init`, or initialisation failed).
    StorageNotInitialised = 13,
    /// `arm` is NULL.
    NullArm = 14,
    /// `arm` is not aligned for its type.
    MisalignedArm = 15,
    /// `params` is NULL.
    NullParams = 16,
    /// `params` is not aligned for its type.
    MisalignedParams = 17,
    /// `q0` is NULL.
    NullQ0 = 18,
    /// `q0` is not aligned for its element type.
    MisalignedQ0 = 19,
    /// `q` is NULL.
    NullQ = 20,
    /// `q` is not aligned for its element type.
    MisalignedQ = 21,
    /// `q_dot` is NULL.
    NullQDot = 22,
    /// `q_dot` is not aligned for its element type.
    MisalignedQDot = 23,
    /// `u_m` is NULL.
    NullUM = 24,
    /// `u_m` is not aligned for its element type.
    MisalignedUM = 25,
    /// `tau_out` is NULL.
    NullTau = 26,
    /// `tau_out` is not aligned for its element type.
    MisalignedTau = 27,
    /// `info_out` is not NULL and not aligned for its type.
    MisalignedInfo = 28,
    /// An output array of a helper (`u_m_out`, `q`, `q_dot`) is NULL.
    NullOutput = 29,
    /// An array of a helper is not aligned for its element type.
    MisalignedOutput = 30,
    /// `arm.kind` is none of `SAC_ARM_TWO_LINK`, `SAC_ARM_PLANAR`, `SAC_ARM_CALLBACKS`.
    InvalidArmKind = 40,
    /// `arm.joints` is out of range (2 for the two-link arm, 2…7 otherwise).
    InvalidArmJoints = 41,
    /// `arm.axes` is out of range (2 for the built-in arms; 2 or 3, and at most `joints`, for
    /// callbacks).
    InvalidArmAxes = 42,
    /// A link length in `arm.lengths` is not finite and > 0.
    InvalidArmLengths = 43,
    /// `arm.position_jacobian` is NULL for a `SAC_ARM_CALLBACKS` arm.
    NullArmCallback = 44,
    /// `tracking.dt` is not finite and > 0 (or too large for the reference model).
    InvalidTrackingDt = 60,
    /// `tracking.omega_n` is not finite and > 0.
    InvalidTrackingOmegaN = 61,
    /// `tracking.zeta` is not finite and > 0.
    InvalidTrackingZeta = 62,
    /// An element of `tracking.torque_limit` (the first `joints`) is not > 0 (+∞ for none).
    InvalidTrackingTorqueLimit = 63,
    /// `tracking.gain_limit` is not > 0 (+∞ for none).
    InvalidTrackingGainLimit = 64,
    /// `tracking.nullspace_damping` is not finite and ≥ 0.
    InvalidTrackingNullspaceDamping = 65,
    /// `tracking.gravity_feedforward` is neither 0 nor 1.
    InvalidTrackingGravityFeedforward = 66,
    /// An element of `gamma_pe` is invalid.
    InvalidGammaPe = 70,
    /// An element of `gamma_ie` is invalid.
    InvalidGammaIe = 71,
    /// An element of `sigma_e` is invalid.
    InvalidSigmaE = 72,
    /// An element of `gamma_px` is invalid.
    InvalidGammaPx = 73,
    /// An element of `gamma_ix` is invalid.
    InvalidGammaIx = 74,
    /// An element of `sigma_x` is invalid.
    InvalidSigmaX = 75,
    /// An element of `gamma_pu` is invalid.
    InvalidGammaPu = 76,
    /// An element of `gamma_iu` is invalid.
    InvalidGammaIu = 77,
    /// An element of `sigma_u` is invalid.
    InvalidSigmaU = 78,
    /// An element of `input_range` is not finite and > 0.
    InvalidInputRange = 79,
    /// An element of `output_scale` is not finite and > 0.
    InvalidOutputScale = 80,
    /// `evaluation` is neither `SAC_EVALUATION_TABLE` nor `SAC_EVALUATION_EXACT`.
    InvalidEvaluation = 81,
    /// A parameter is invalid (one this version of the header has no code for).
    InvalidParameter = 82,
    /// The paper's start corner is out of the arm's reach.
    Unreachable = 90,
    /// `estimator` (or `estimator_out`) is NULL.
    NullEstimator = 100,
    /// `estimator` (or `estimator_out`) is not aligned for its type.
    MisalignedEstimator = 101,
    /// `state` is NULL.
    NullEstimatorState = 102,
    /// `state` is not aligned for its type.
    MisalignedEstimatorState = 103,
    /// `cutoff_hz` is NULL.
    NullCutoffHz = 104,
    /// `cutoff_hz` is not aligned for its element type.
    MisalignedCutoffHz = 105,
    /// `encoder` (or `encoder_out`) is NULL.
    NullEncoder = 106,
    /// `encoder` (or `encoder_out`) is not aligned for its type.
    MisalignedEncoder = 107,
    /// `counts_per_rev` is NULL.
    NullCountsPerRev = 108,
    /// `counts_per_rev` is not aligned for its element type.
    MisalignedCountsPerRev = 109,
    /// `counts` is NULL.
    NullCounts = 110,
    /// `counts` is not aligned for its element type.
    MisalignedCounts = 111,
    /// `joints` of an encoder or a velocity estimator is out of range (2…`SAC_MAX_JOINTS`; 0 in
    /// one whose init failed).
    InvalidJoints = 120,
    /// The estimator's `dt` is not finite and > 0.
    InvalidEstimatorDt = 121,
    /// An element of `cutoff_hz` (the first `joints`) is not finite, > 0 and below the Nyquist
    /// frequency 1/(2 dt).
    InvalidCutoffHz = 122,
    /// An element of `counts_per_rev` (the first `joints`) is 0.
    InvalidCountsPerRev = 123,
}

impl SacStatus {
    /// The code of a parameter error, by the field it names.
    pub(crate) fn of_param(e: ParamError) -> Self {
        match e.field() {
            "tracking.dt" => Self::InvalidTrackingDt,
            "tracking.omega_n" => Self::InvalidTrackingOmegaN,
            "tracking.zeta" => Self::InvalidTrackingZeta,
            "tracking.limits.torque" => Self::InvalidTrackingTorqueLimit,
            "tracking.limits.gain" => Self::InvalidTrackingGainLimit,
            "tracking.nullspace_damping" => Self::InvalidTrackingNullspaceDamping,
            "gamma_pe" => Self::InvalidGammaPe,
            "gamma_ie" => Self::InvalidGammaIe,
            "sigma_e" => Self::InvalidSigmaE,
            "gamma_px" => Self::InvalidGammaPx,
            "gamma_ix" => Self::InvalidGammaIx,
            "sigma_x" => Self::InvalidSigmaX,
            "gamma_pu" => Self::InvalidGammaPu,
            "gamma_iu" => Self::InvalidGammaIu,
            "sigma_u" => Self::InvalidSigmaU,
            "input_range" => Self::InvalidInputRange,
            "output_scale" => Self::InvalidOutputScale,
            "length" | "com" => Self::InvalidArmLengths,
            _ => Self::InvalidParameter,
        }
    }

    /// The sentence `sac_status_str` returns, NUL-terminated.
    pub(crate) fn message(code: i32) -> &'static [u8] {
        const ALL: [SacStatus; 66] = {
            use SacStatus::*;
            [
                Ok,
                FaultNonFiniteInput,
                FaultNonFiniteResult,
                NullStorage,
                MisalignedStorage,
                StorageTooSmall,
                StorageNotInitialised,
                NullArm,
                MisalignedArm,
                NullParams,
                MisalignedParams,
                NullQ0,
                MisalignedQ0,
                NullQ,
                MisalignedQ,
                NullQDot,
                MisalignedQDot,
                NullUM,
                MisalignedUM,
                NullTau,
                MisalignedTau,
                MisalignedInfo,
                NullOutput,
                MisalignedOutput,
                InvalidArmKind,
                InvalidArmJoints,
                InvalidArmAxes,
                InvalidArmLengths,
                NullArmCallback,
                InvalidTrackingDt,
                InvalidTrackingOmegaN,
                InvalidTrackingZeta,
                InvalidTrackingTorqueLimit,
                InvalidTrackingGainLimit,
                InvalidTrackingNullspaceDamping,
                InvalidTrackingGravityFeedforward,
                InvalidGammaPe,
                InvalidGammaIe,
                InvalidSigmaE,
                InvalidGammaPx,
                InvalidGammaIx,
                InvalidSigmaX,
                InvalidGammaPu,
                InvalidGammaIu,
                InvalidSigmaU,
                InvalidInputRange,
                InvalidOutputScale,
                InvalidEvaluation,
                InvalidParameter,
                Unreachable,
                NullEstimator,
                MisalignedEstimator,
                NullEstimatorState,
                MisalignedEstimatorState,
                NullCutoffHz,
                MisalignedCutoffHz,
                NullEncoder,
                MisalignedEncoder,
                NullCountsPerRev,
                MisalignedCountsPerRev,
                NullCounts,
                MisalignedCounts,
                InvalidJoints,
                InvalidEstimatorDt,
                InvalidCutoffHz,
                InvalidCountsPerRev,
            ]
        };
        match ALL.iter().find(|s| **s as i32 == code) {
            Some(s) => s.text(),
            None => b"unknown status code\0",
        }
    }

    fn text(self) -> &'static [u8] {
        use SacStatus::*;
        match self {
            Ok => b"ok\0",
            FaultNonFiniteInput => b"step ignored: q, q_dot or u_m held a NaN or an infinity (tau = 0)\0",
            FaultNonFiniteResult => b"step ignored: its arithmetic overflowed (tau = 0)\0",
            NullStorage => b"storage is NULL\0",
            MisalignedStorage => b"storage is not aligned to SAC_STORAGE_ALIGN bytes\0",
            StorageTooSmall => b"storage_size is smaller than sac_*_storage_size() for this arm\0",
            StorageNotInitialised => b"storage does not hold a controller of this kind and precision (call its sac_*_init first)\0",
            NullArm => b"arm is NULL\0",
            MisalignedArm => b"arm is not aligned for its type\0",
            NullParams => b"params is NULL\0",
            MisalignedParams => b"params is not aligned for its type\0",
            NullQ0 => b"q0 is NULL\0",
            MisalignedQ0 => b"q0 is not aligned for its element type\0",
            NullQ => b"q is NULL\0",
            MisalignedQ => b"q is not aligned for its element type\0",
            NullQDot => b"q_dot is NULL\0",
            MisalignedQDot => b"q_dot is not aligned for its element type\0",
            NullUM => b"u_m is NULL\0",
            MisalignedUM => b"u_m is not aligned for its element type\0",
            NullTau => b"tau_out is NULL\0",
            MisalignedTau => b"tau_out is not aligned for its element type\0",
            MisalignedInfo => b"info_out is not aligned for its type\0",
            NullOutput => b"an array argument of the helper is NULL\0",
            MisalignedOutput => b"an array argument of the helper is not aligned for its element type\0",
            InvalidArmKind => b"arm.kind is not SAC_ARM_TWO_LINK, SAC_ARM_PLANAR or SAC_ARM_CALLBACKS\0",
            InvalidArmJoints => b"arm.joints is out of range (2 for the two-link arm, 2..7 otherwise)\0",
            InvalidArmAxes => b"arm.axes is out of range (2 for the built-in arms; 2 or 3 and at most joints for callbacks)\0",
            InvalidArmLengths => b"a link length in arm.lengths is not finite and > 0\0",
            NullArmCallback => b"arm.position_jacobian is NULL\0",
            InvalidTrackingDt => b"tracking.dt must be finite and > 0\0",
            InvalidTrackingOmegaN => b"tracking.omega_n must be finite and > 0\0",
            InvalidTrackingZeta => b"tracking.zeta must be finite and > 0\0",
            InvalidTrackingTorqueLimit => b"tracking.torque_limit: each of the first `joints` elements must be > 0 (INFINITY for none)\0",
            InvalidTrackingGainLimit => b"tracking.gain_limit must be > 0 (INFINITY for none)\0",
            InvalidTrackingNullspaceDamping => b"tracking.nullspace_damping must be finite and >= 0\0",
            InvalidTrackingGravityFeedforward => b"tracking.gravity_feedforward must be 0 or 1\0",
            InvalidGammaPe => b"gamma_pe: each element must be finite and >= 0\0",
            InvalidGammaIe => b"gamma_ie: each element must be finite and >= 0\0",
            InvalidSigmaE => b"sigma_e: each element must be finite and >= 0\0",
            InvalidGammaPx => b"gamma_px: each element must be finite and >= 0\0",
            InvalidGammaIx => b"gamma_ix: each element must be finite and >= 0\0",
            InvalidSigmaX => b"sigma_x: each element must be finite and >= 0\0",
            InvalidGammaPu => b"gamma_pu: each element must be finite and >= 0\0",
            InvalidGammaIu => b"gamma_iu: each element must be finite and >= 0\0",
            InvalidSigmaU => b"sigma_u: each element must be finite and >= 0\0",
            InvalidInputRange => b"input_range: each element must be finite and > 0\0",
            InvalidOutputScale => b"output_scale: each element must be finite and > 0\0",
            InvalidEvaluation => b"evaluation must be SAC_EVALUATION_TABLE or SAC_EVALUATION_EXACT\0",
            InvalidParameter => b"a parameter is invalid\0",
            Unreachable => b"the paper's start corner is out of the arm's reach\0",
            NullEstimator => b"estimator is NULL\0",
            MisalignedEstimator => b"estimator is not aligned for its type\0",
            NullEstimatorState => b"state is NULL\0",
            MisalignedEstimatorState => b"state is not aligned for its type\0",
            NullCutoffHz => b"cutoff_hz is NULL\0",
            MisalignedCutoffHz => b"cutoff_hz is not aligned for its element type\0",
            NullEncoder => b"encoder is NULL\0",
            MisalignedEncoder => b"encoder is not aligned for its type\0",
            NullCountsPerRev => b"counts_per_rev is NULL\0",
            MisalignedCountsPerRev => b"counts_per_rev is not aligned for its element type\0",
            NullCounts => b"counts is NULL\0",
            MisalignedCounts => b"counts is not aligned for its element type\0",
            InvalidJoints => b"joints is out of range (2..SAC_MAX_JOINTS; 0 after a failed init)\0",
            InvalidEstimatorDt => b"dt must be finite and > 0\0",
            InvalidCutoffHz => b"cutoff_hz: each of the first `joints` elements must be finite, > 0 and below the Nyquist frequency 1/(2 dt)\0",
            InvalidCountsPerRev => b"counts_per_rev: each of the first `joints` elements must be >= 1\0",
        }
    }
}
