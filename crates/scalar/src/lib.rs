//! The one scalar abstraction of the sac crates, a fast and accurate `f32` sine/cosine, and the
//! parameter validation every builder shares.
//!
//! * [`Real`] is implemented for `f32` (firmware) and `f64` (desktop). Controllers, the reference
//!   model and the plant are generic over it.
//! * [`Real::sincos`] is the only transcendental function a control step calls. For `f32` it is
//!   [`sincos_f32`]: pure single-precision arithmetic (no `f64`, so no soft-double on a Cortex-M4F),
//!   accurate to 2e-7 absolute for |x| ≤ 1000 rad, and bit-identical on every target because it uses
//!   only `+ − ×` and integer conversions — the same code gives the same bits on the host and on the
//!   chip. For `f64` it is `libm::sincos`.
//! * [`ParamError`] names the field that failed validation and what is wrong with it (a
//!   [`ParamErrorKind`], the variant set every validation error of the sac crates shares); the
//!   `check_*` helpers build it.
//! * [`fnv1a64`] (and [`fnv1a64_update`] for data that arrives in pieces) is the one 64-bit
//!   FNV-1a hash of the workspace: fingerprints of scenario files and of controller states.
//!
//! ```
//! use sac_scalar::Real;
//! let (s, c) = 0.5_f32.sincos();
//! assert!((s - 0.5_f64.sin() as f32).abs() <= 2e-7);
//! assert!((c - 0.5_f64.cos() as f32).abs() <= 2e-7);
//! ```
//!
//! # Features
//!
//! * `serde`: `Serialize` and `Deserialize` on [`ParamErrorKind`], and `Serialize` alone on
//!   [`ParamError`] (kebab-case names: `{"non-positive":"dt"}`); nothing else. A `ParamError`
//!   names its field by a `&'static str`, which cannot be read back from a file.
//! * `defmt`: `defmt::Format` on [`ParamErrorKind`] and [`ParamError`], for logging on a
//!   microcontroller (docs/firmware.md).
#![no_std]
#![deny(missing_docs)]

use core::fmt;

/// A real scalar: `f32` or `f64`.
///
/// It extends nalgebra's [`RealField`](nalgebra::RealField) (so nalgebra's small fixed-size
/// vectors and matrices work with it) with the few operations a control step needs to behave the
/// same on every target.
pub trait Real: nalgebra::RealField + Copy + Default {
    /// Converts an `f64` constant or parameter (rounding to nearest for `f32`).
    fn of(x: f64) -> Self;
    /// Widens to `f64` (exact).
    fn as_f64(self) -> f64;
    /// Converts a step count (exact below 2²⁴ for `f32`), without going through `f64`.
    fn of_u32(n: u32) -> Self;
    /// Sine and cosine of `self` (radians) in one call; see the crate docs for accuracy.
    fn sincos(self) -> (Self, Self);
    /// `true` when the value is neither NaN nor infinite.
    fn finite(self) -> bool;
}

impl Real for f32 {
    #[inline]
    fn of(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn as_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline]
    fn of_u32(n: u32) -> Self {
        n as f32
    }
    #[inline]
    fn sincos(self) -> (Self, Self) {
        sincos_f32(self)
    }
    #[inline]
    fn finite(self) -> bool {
        self.is_finite()
    }
}

impl Real for f64 {
    #[inline]
    fn of(x: f64) -> Self {
        x
    }
    #[inline]
    fn as_f64(self) -> f64 {
        self
    }
    #[inline]
    fn of_u32(n: u32) -> Self {
        f64::from(n)
    }
    #[inline]
    fn sincos(self) -> (Self, Self) {
        libm::sincos(self)
    }
    #[inline]
    fn finite(self) -> bool {
        self.is_finite()
    }
}

/// Sine and cosine of an `f32` angle, in single precision only.
///
/// Cody–Waite reduction by π/4 with a three-part constant, then the Cephes minimax polynomials on
/// [−π/4, π/4] (degree 7 for sine, 8 for cosine). Absolute error ≤ 2e-7 for |x| ≤ 1000 rad (checked
/// against `f64` over a dense grid in this crate's tests); beyond ~8000 rad the reduction loses
/// accuracy. NaN or ±∞ give NaN. About 30 floating-point operations and no branch on the data
/// other than the quadrant select.
#[inline]
pub fn sincos_f32(x: f32) -> (f32, f32) {
    const FOUR_OVER_PI: f32 = 1.273_239_5;
    // π/4 split into three parts whose products with small integers are exact.
    const DP1: f32 = 0.785_156_25;
    const DP2: f32 = 2.418_756_5e-4;
    const DP3: f32 = 3.774_895e-8;
    let ax = x.abs();
    // `as` saturates (NaN → 0): no panic, no undefined behaviour.
    let mut octant = (ax * FOUR_OVER_PI) as u32;
    // Round the octant up to even, so that z ∈ [−π/4, π/4]. Wrapping: for ±∞ the octant is
    // u32::MAX and wraps to 0 (the result is NaN either way); a plain `+=` would panic there in
    // builds with overflow checks.
    octant = octant.wrapping_add(octant & 1);
    let y = octant as f32;
    let z = ((ax - y * DP1) - y * DP2) - y * DP3;
    let zz = z * z;
    let s = ((-1.951_529_6e-4 * zz + 8.332_161e-3) * zz - 1.666_665_5e-1) * zz * z + z;
    let c =
        ((2.443_315_7e-5 * zz - 1.388_731_6e-3) * zz + 4.166_664_6e-2) * zz * zz - 0.5 * zz + 1.0;
    // The quadrant of |x| picks the polynomials and their signs; sin(x) = −sin(|x|) for a
    // negative x (its sign bit: −0 too) is folded into the same choice, so that one jump does
    // both.
    match ((octant >> 1) & 3, x.is_sign_negative()) {
        (0, false) => (s, c),
        (1, false) => (c, -s),
        (2, false) => (-s, -c),
        (_, false) => (-c, s),
        (0, true) => (-s, c),
        (1, true) => (-c, -s),
        (2, true) => (s, -c),
        (_, true) => (c, s),
    }
}

/// The FNV-1a 64 offset basis: the hash of no bytes.
pub const FNV1A64_OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;

/// The FNV-1a 64 prime, 2⁴⁰ + 2⁸ + 0xb3.
pub const FNV1A64_PRIME: u64 = 0x0000_0100_0000_01b3;

/// The 64-bit FNV-1a hash of `bytes` (Fowler–Noll–Vo, variant 1a: for each byte, XOR it into the
/// hash, then multiply by [`FNV1A64_PRIME`] modulo 2⁶⁴, starting from [`FNV1A64_OFFSET_BASIS`]).
///
/// A fingerprint, not a cryptographic hash: cheap, `no_std`, no allocation, the same value on
/// every target. The sac crates use it to fingerprint a scenario file's text and a controller's
/// final state. To hash data that arrives in pieces, chain [`fnv1a64_update`].
///
/// ```
/// use sac_scalar::fnv1a64;
/// // Published FNV-1a 64 test vectors.
/// assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
/// assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
/// assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
/// ```
#[inline]
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    fnv1a64_update(FNV1A64_OFFSET_BASIS, bytes)
}

/// Continues an FNV-1a 64 hash `hash` with `bytes`: hashing in pieces gives the hash of the
/// whole, `fnv1a64_update(fnv1a64(a), b) == fnv1a64(a ++ b)`.
///
/// ```
/// use sac_scalar::{FNV1A64_OFFSET_BASIS, fnv1a64, fnv1a64_update};
/// let pieces = [b"foo".as_slice(), b"", b"bar"];
/// let h = pieces.iter().fold(FNV1A64_OFFSET_BASIS, |h, p| fnv1a64_update(h, p));
/// assert_eq!(h, fnv1a64(b"foobar"));
/// ```
#[inline]
pub fn fnv1a64_update(hash: u64, bytes: &[u8]) -> u64 {
    bytes
        .iter()
        .fold(hash, |h, &b| (h ^ u64::from(b)).wrapping_mul(FNV1A64_PRIME))
}

/// What is wrong with a parameter: the one variant set of the sac crates' validation errors.
///
/// [`ParamError`] pairs it with the field's name (its variants are these kinds, each carrying the
/// field); `sac-plant`'s `ChainErrorKind::Param` carries it for a chain's fields, next to the
/// faults only a chain has. Its [`Display`](fmt::Display) is the predicate of the message, without
/// the field: "must be greater than zero".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ParamErrorKind {
    /// The value is NaN or infinite.
    NonFinite,
    /// The value must be strictly positive.
    NonPositive,
    /// The value must not be negative.
    Negative,
    /// The value is outside the range the field allows (the doc of the field says which), or an
    /// index is out of range.
    OutOfRange,
}

impl fmt::Display for ParamErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NonFinite => "must be finite (got NaN or infinity)",
            Self::NonPositive => "must be greater than zero",
            Self::Negative => "must not be negative",
            Self::OutOfRange => "is out of its allowed range",
        })
    }
}

/// A parameter that failed validation, naming the field.
///
/// Builders in the sac crates return it (wrapped in their own error where they have more cases).
/// The name is the field's name as the builder method and the scenario files spell it. Each
/// variant is one [`ParamErrorKind`] (see [`kind`](Self::kind)); the message is the field in
/// backticks, then the kind's: "`dt` must be greater than zero".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize),
    serde(rename_all = "kebab-case")
)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ParamError {
    /// The value is NaN or infinite.
    NonFinite(&'static str),
    /// The value must be strictly positive.
    NonPositive(&'static str),
    /// The value must not be negative.
    Negative(&'static str),
    /// The value is outside the range the field allows (the doc of the field says which).
    OutOfRange(&'static str),
}

impl ParamError {
    /// The error of kind `kind` about the field `field`.
    pub const fn new(kind: ParamErrorKind, field: &'static str) -> Self {
        match kind {
            ParamErrorKind::NonFinite => Self::NonFinite(field),
            ParamErrorKind::NonPositive => Self::NonPositive(field),
            ParamErrorKind::Negative => Self::Negative(field),
            ParamErrorKind::OutOfRange => Self::OutOfRange(field),
        }
    }

    /// What is wrong with the field.
    pub const fn kind(&self) -> ParamErrorKind {
        match *self {
            Self::NonFinite(_) => ParamErrorKind::NonFinite,
            Self::NonPositive(_) => ParamErrorKind::NonPositive,
            Self::Negative(_) => ParamErrorKind::Negative,
            Self::OutOfRange(_) => ParamErrorKind::OutOfRange,
        }
    }

    /// The name of the offending field.
    pub const fn field(&self) -> &'static str {
        match *self {
            Self::NonFinite(f) | Self::NonPositive(f) | Self::Negative(f) | Self::OutOfRange(f) => {
                f
            }
        }
    }

    /// The same error about the field `field` (a caller that knows the field by a longer path,
    /// e.g. `tracking.dt` for a model's `dt`).
    pub const fn renamed(self, field: &'static str) -> Self {
        Self::new(self.kind(), field)
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}` {}", self.field(), self.kind())
    }
}

impl core::error::Error for ParamError {}

/// Checks that `value` is finite.
pub fn check_finite<T: Real>(field: &'static str, value: T) -> Result<T, ParamError> {
    if value.finite() {
        Ok(value)
    } else {
        Err(ParamError::NonFinite(field))
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn check_positive<T: Real>(field: &'static str, value: T) -> Result<T, ParamError> {
    if check_finite(field, value)? > T::zero() {
        Ok(value)
    } else {
        Err(ParamError::NonPositive(field))
    }
}

/// Checks that `value` is finite and not negative.
pub fn check_non_negative<T: Real>(field: &'static str, value: T) -> Result<T, ParamError> {
    if check_finite(field, value)? >= T::zero() {
        Ok(value)
    } else {
        Err(ParamError::Negative(field))
    }
}

/// Checks every value with `check`, naming `field` on the first failure (for vectors and
/// matrices: `check_all("gamma", &m, check_non_negative)`).
pub fn check_all<'a, T: Real>(
    field: &'static str,
    values: impl IntoIterator<Item = &'a T>,
    check: fn(&'static str, T) -> Result<T, ParamError>,
) -> Result<(), ParamError> {
    for v in values {
        check(field, *v)?;
    }
    Ok(())
}

/// Applies `check` to every element of `values`, naming `field` on the first failure.
pub fn check_each<T: Real, const N: usize>(
    field: &'static str,
    values: [T; N],
    check: fn(&'static str, T) -> Result<T, ParamError>,
) -> Result<[T; N], ParamError> {
    for v in values {
        check(field, v)?;
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dense grid over the arm's angle range and well beyond it: |sin − sin_f64| and
    /// |cos − cos_f64| both ≤ 2e-7 (the accuracy the crate docs promise), measured against f64 of
    /// the same f32 input.
    #[test]
    fn sincos_f32_is_accurate_to_2e_7_on_a_dense_grid() {
        let n = 2_000_000;
        let (lo, hi) = (-1000.0_f64, 1000.0_f64);
        let mut worst = 0.0_f64;
        for i in 0..=n {
            let x = (lo + (hi - lo) * f64::from(i) / f64::from(n)) as f32;
            let (s, c) = sincos_f32(x);
            let xd = f64::from(x);
            worst = worst
                .max((f64::from(s) - xd.sin()).abs())
                .max((f64::from(c) - xd.cos()).abs());
        }
        assert!(worst <= 2e-7, "worst abs error {worst:e}");
        // Finer near the arm's working range, where most samples land.
        for i in 0..=n {
            let x = (-7.0 + 14.0 * f64::from(i) / f64::from(n)) as f32;
            let (s, c) = sincos_f32(x);
            let xd = f64::from(x);
            assert!((f64::from(s) - xd.sin()).abs() <= 2e-7, "sin({x})");
            assert!((f64::from(c) - xd.cos()).abs() <= 2e-7, "cos({x})");
        }
    }

    #[test]
    fn sincos_f32_handles_special_values() {
        assert_eq!(sincos_f32(0.0), (0.0, 1.0));
        let (s, c) = sincos_f32(f32::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sincos_f32(f32::INFINITY);
        assert!(s.is_nan() && c.is_nan());
        // Odd and even symmetry hold exactly.
        for x in [0.3_f32, 1.7, 2.9, 4.4, 100.25] {
            let (sp, cp) = sincos_f32(x);
            let (sn, cn) = sincos_f32(-x);
            assert_eq!(sp, -sn);
            assert_eq!(cp, cn);
        }
    }

    #[test]
    fn validation_names_the_field() {
        assert_eq!(
            check_positive("dt", 0.0_f64),
            Err(ParamError::NonPositive("dt"))
        );
        assert_eq!(
            check_positive("dt", f64::NAN),
            Err(ParamError::NonFinite("dt"))
        );
        assert_eq!(
            check_non_negative("sigma_e", -1e-9_f32),
            Err(ParamError::Negative("sigma_e"))
        );
        assert_eq!(check_non_negative("sigma_e", 0.0_f32), Ok(0.0));
        assert_eq!(
            check_each("gamma", [1.0_f64, f64::INFINITY], check_non_negative),
            Err(ParamError::NonFinite("gamma"))
        );
        assert_eq!(ParamError::Negative("x").field(), "x");
        assert_eq!(ParamError::Negative("x").kind(), ParamErrorKind::Negative);
        assert_eq!(
            ParamError::OutOfRange("com").renamed("arm.com"),
            ParamError::OutOfRange("arm.com")
        );
        for kind in [
            ParamErrorKind::NonFinite,
            ParamErrorKind::NonPositive,
            ParamErrorKind::Negative,
            ParamErrorKind::OutOfRange,
        ] {
            let e = ParamError::new(kind, "f");
            assert_eq!((e.kind(), e.field()), (kind, "f"));
        }
        extern crate std;
        use std::string::ToString;
        // The messages the builders' callers (and their tests) see, word for word.
        let messages = [
            (
                ParamError::NonFinite("dt"),
                "`dt` must be finite (got NaN or infinity)",
            ),
            (
                ParamError::NonPositive("omega_n"),
                "`omega_n` must be greater than zero",
            ),
            (
                ParamError::Negative("sigma_e"),
                "`sigma_e` must not be negative",
            ),
            (
                ParamError::OutOfRange("com"),
                "`com` is out of its allowed range",
            ),
        ];
        for (e, message) in messages {
            assert_eq!(e.to_string(), message);
        }
    }
}
