//! The firmware form of a fuzzy system: a fixed-size, linearly interpolated table of φ(|x|).

use sac_scalar::Real;

use super::mamdani::{MamdaniFls, clip_unit};

/// The number of table intervals the fuzzy controller uses: 64 segments on |x| ∈ [0, 1]
/// (512 bytes in `f32`), measured worst-case error 2.53e-4 against [`MamdaniFls::exact`] (see
/// [`FuzzyTable`]).
pub const TABLE_INTERVALS: usize = 64;

/// A fuzzy system's input–output curve as a lookup table of `N` linear segments on |x| ∈ [0, 1],
/// built once from the exact system ([`FuzzyTable::new`]) and evaluated with only `+ − ×`, one
/// comparison pair for the clip, one `min` on the index and one float-to-integer conversion
/// ([`FuzzyTable::eval`]).
///
/// The systems of eq. 30 are even, φ(x) = φ(−x) (mirror-symmetric MFs and rules), so the table
/// holds |x| only: knots x_i = i/N, i = 0..=N, at which it equals the exact system (up to
/// rounding); between them it interpolates linearly. Each segment stores (φ(x_i), φ(x_{i+1}) −
/// φ(x_i)), so a lookup reads one pair: 2 N scalars, **8 N bytes in `f32`** (512 B for the
/// controller's N = [`TABLE_INTERVALS`] = 64).
///
/// **Error.** Linear interpolation errs by ≤ h²/8 · max|φ''| with h = 1/N. Measured against the
/// `f64` exact system on 200 001 evenly spaced points of [−1.25, 1.25] (test `table_error_bound`
/// in `crates/adapt/tests/fuzzy.rs`, which prints the figures with `-- --nocapture`): worst case
/// 2.53e-4 for N = 64, in `f64` (2.534e-4) and in `f32` (2.533e-4); N = 32 gives 9.6e-4,
/// N = 128 gives 6.4e-5.
///
/// **Determinism.** The evaluation is the same sequence of IEEE operations on every target, so a
/// given table gives bit-identical results on the host and on a Cortex-M4F (no `exp`, no libm).
/// The table itself is built with the exact system at start-up (in `T`; ≈ 65 exact evaluations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyTable<T: Real, const N: usize> {
    /// Segment i: (φ(i/N), φ((i+1)/N) − φ(i/N)).
    segments: [[T; 2]; N],
}

impl<T: Real, const N: usize> FuzzyTable<T, N> {
    /// Tabulates the (even) fuzzy system `fls` at |x| = i/N, i = 0..=N. `N` ≥ 1 and < 2²⁴ are
    /// checked at compile time.
    pub fn new<const I: usize, const O: usize>(fls: &MamdaniFls<T, I, O>) -> Self {
        const {
            assert!(N >= 1 && N < (1 << 24), "1 <= N < 2^24 table intervals");
        }
        let n = T::of_u32(N as u32);
        let mut segments = [[T::zero(); 2]; N];
        let mut left = fls.exact(T::zero());
        for (i, seg) in segments.iter_mut().enumerate() {
            let right = fls.exact(T::of_u32(i as u32 + 1) / n);
            *seg = [left, right - left];
            left = right;
        }
        Self { segments }
    }

    /// The segments: (value at the left knot, increment to the right knot), i = 0..N.
    pub fn segments(&self) -> &[[T; 2]; N] {
        &self.segments
    }

    /// φ(x) from the table: |x| clipped to 1 (NaN gives NaN), then linear interpolation. About 20
    /// instructions in `f32` on a Cortex-M4F (19 per lookup in the firmware's fuzzy step, which
    /// interleaves its four); no allocation, no panic.
    #[inline]
    pub fn eval(&self, x: T) -> T {
        let a = clip_unit(x.abs());
        let t = a * T::of_u32(N as u32);
        // `as` saturates (NaN → 0); for `f32` the conversion is the identity followed by one
        // float-to-integer instruction. `min` keeps |x| = 1 on the last segment (frac = 1).
        let i = (nalgebra::convert_unchecked::<T, f32>(t) as u32).min(N as u32 - 1);
        let frac = t - T::of_u32(i);
        match self.segments.get(i as usize) {
            Some(&[value, step]) => value + step * frac,
            None => a, // unreachable: i < N
        }
    }
}
