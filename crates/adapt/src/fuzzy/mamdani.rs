//! The single-input Mamdani fuzzy logic system of docs/model.md §6 case 2 and §8.5, evaluated
//! exactly.

use sac_scalar::Real;

/// Most breakpoints an exact evaluation can need: the uniform grid (2(O − 1) + 1 points) and
/// d_m ± r_k for every output centre m and rule strength k (2 O² points). Fits O ≤ 7.
const MAX_BREAKS: usize = 128;

/// Gauss–Legendre 8-point rule on [−1, 1]: the positive nodes and their weights (the rule is
/// symmetric).
const GL8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// `x` clipped to [−1, 1]. NaN stays NaN (it is never turned into a bound); ±∞ become ±1.
#[inline]
pub(crate) fn clip_unit<T: Real>(x: T) -> T {
    if x > T::one() {
        T::one()
    } else if x < -T::one() {
        -T::one()
    } else {
        x
    }
}

/// `true` for NaN (the one value not ordered with itself).
#[inline]
pub(crate) fn is_nan<T: Real>(x: T) -> bool {
    x.partial_cmp(&x).is_none()
}

/// A normalized single-input Mamdani fuzzy logic system with Gaussian membership functions,
/// `I` on the input and `O` on the output (docs/model.md §6 case 2, §8.5). The paper's is
/// [`PaperFls`] (9 in, 5 out); build it with [`MamdaniFls::paper`] or, for any odd
/// `I = 2 O − 1`, [`MamdaniFls::uniform`].
///
/// With x ∈ [−1, 1] (the input is clipped to it) and y ∈ [0, 1]:
///
/// ```text
/// μ_j(x) = exp(−(x − c_j)² / 2σ_in²),   c_j = −1 + 2j/(I − 1),   j = 0..I      input MFs
/// ν_k(y) = exp(−(y − d_k)² / 2σ_out²),  d_k = k/(O − 1),        k = 0..O      output MFs
/// rule j:  IF x is μ_j THEN φ is ν_{|j − (I−1)/2|}
/// α_k = max over the rules j → k of μ_j(x)                      (firing strength of output k)
/// μ_agg(y) = max_k min(α_k, ν_k(y))                   (min implication, max aggregation)
/// φ(x) = ∫₀¹ y μ_agg(y) dy / ∫₀¹ μ_agg(y) dy                          (centroid)
/// ```
///
/// and σ = spacing / (2 √(2 ln 2)) on each side, so that neighbouring MFs cross at 1/2 (for the
/// paper, σ_in = σ_out = 0.25 / (2 √(2 ln 2)) ≈ 0.10617). Zero input fires the smallest output
/// MF, the largest error of either sign the largest: φ is even and grows with |x| from
/// φ(0) ≈ 0.1194 to φ(±1) ≈ 0.8806.
///
/// # Exact evaluation ([`exact`](Self::exact))
///
/// The centroid is integrated piecewise: [0, 1] is cut at every point where μ_agg can have a
/// kink, so that on each piece μ_agg is one smooth function — a constant α_k or one Gaussian
/// ν_k — and each piece is integrated with 8-point Gauss–Legendre. The cut points are the
/// uniform grid y = i / (2(O − 1)), which holds every crossing ν_k = ν_m of two output Gaussians
/// (equal σ: the midpoints of their centres) and bounds every piece's length by 1/(2(O − 1)), and
/// the points d_m ± σ_out √(−2 ln α_k) where a Gaussian ν_m meets a level α_k (the kinks of the
/// clipped MFs and their crossings with other clipped levels). Everything is done in the log
/// domain, ln μ_agg(y) = max_k min(ln α_k, −(y − d_k)²/2σ_out²), so one evaluation of μ_agg costs
/// one `exp` (and ln α_k is a quadratic in x: no `ln` at all). The pieces are visited in order
/// by repeated minimum search over the breakpoints, not by a sort (core's sort has a panic path).
///
/// **Error bound.** On a piece of length h, Gauss–Legendre with n = 8 errs by at most
/// h^{2n+1} (n!)⁴ / ((2n+1) ((2n)!)³) · max|f^{(2n)}|, and for a Gaussian
/// |d^m/dy^m e^{−u²/2}| ≤ 1.0865 √(m!) σ^{−m} (Cramér's inequality on Hermite functions). For
/// the paper (h ≤ 1/8, σ = 0.10617) that is ≤ 1.5e-16 for ∫ν and ≤ 2.1e-16 for ∫y ν per piece
/// (constant pieces are exact). With at most 59 pieces and ∫μ_agg ≥ 0.1486 (its minimum, at
/// x = 0 and x = ±1; checked in the tests), the truncation error of φ is below 2e-13. What
/// remains is rounding: ~1e-15 in `f64`, ~1e-6 in `f32`. An independent dense-sampling Mamdani
/// implementation (in the tests) agrees to 5e-10, its own sampling error.
///
/// Cost: ≈ 60 pieces × 8 nodes, one `exp` each, plus ≈ 60 × 59 comparisons: for the host, the
/// table build, tuning and verification. The firmware's per-sample path is
/// [`FuzzyTable::eval`](crate::FuzzyTable::eval).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MamdaniFls<T: Real, const I: usize, const O: usize> {
    input_centres: [T; I],
    output_centres: [T; O],
    input_sigma: T,
    output_sigma: T,
    rules: [usize; I],
    /// 1 / (2 σ_in²)
    in_curv: T,
    /// 1 / (2 σ_out²)
    out_curv: T,
    /// [`GL8`] in `T`, converted once (no `f64` in the evaluation).
    gauss_legendre: [(T, T); 4],
}

/// The paper's fuzzy system (docs/model.md §8.5): 9 input MFs, 5 output MFs.
pub type PaperFls<T> = MamdaniFls<T, 9, 5>;

impl<T: Real> MamdaniFls<T, 9, 5> {
    /// The paper's system exactly as docs/model.md §8.5 fixes it: input centres −1 + j/4
    /// (j = 0..8), output centres 0, 0.25, 0.5, 0.75, 1, every σ = 0.25 / (2 √(2 ln 2)),
    /// rules j → |j − 4|.
    pub fn paper() -> Self {
        Self::uniform()
    }
}

impl<T: Real, const I: usize, const O: usize> MamdaniFls<T, I, O> {
    /// The normalized system with `I = 2 O − 1` evenly spaced input MFs on [−1, 1], `O` evenly
    /// spaced output MFs on [0, 1], σ = spacing / (2 √(2 ln 2)) on each side (neighbours cross at
    /// 1/2), and the rules j → |j − (I − 1)/2|. The shape is checked at compile time
    /// (2 ≤ O ≤ 7).
    pub fn uniform() -> Self {
        const {
            assert!(O >= 2, "at least two output MFs");
            assert!(I == 2 * O - 1, "I = 2 O - 1 input MFs");
            assert!(2 * O * O + 2 * (O - 1) < MAX_BREAKS, "O <= 7");
        }
        let fwhm = 2.0 * <f64 as nalgebra::ComplexField>::sqrt(2.0 * core::f64::consts::LN_2);
        let in_step = 2.0 / (I - 1) as f64;
        let out_step = 1.0 / (O - 1) as f64;
        let half = (I - 1) / 2;
        let input_sigma = T::of(in_step / fwhm);
        let output_sigma = T::of(out_step / fwhm);
        let two = T::of(2.0);
        Self {
            input_centres: core::array::from_fn(|j| T::of(-1.0 + in_step * j as f64)),
            output_centres: core::array::from_fn(|k| T::of(out_step * k as f64)),
            input_sigma,
            output_sigma,
            rules: core::array::from_fn(|j| j.abs_diff(half)),
            in_curv: T::one() / (two * input_sigma * input_sigma),
            out_curv: T::one() / (two * output_sigma * output_sigma),
            gauss_legendre: GL8.map(|(node, weight)| (T::of(node), T::of(weight))),
        }
    }

    /// The input MF centres c_j on the normalized universe.
    pub fn input_centres(&self) -> &[T; I] {
        &self.input_centres
    }

    /// The output MF centres d_k on [0, 1].
    pub fn output_centres(&self) -> &[T; O] {
        &self.output_centres
    }

    /// The standard deviation σ_in shared by the input MFs.
    pub fn input_sigma(&self) -> T {
        self.input_sigma
    }

    /// The standard deviation σ_out shared by the output MFs.
    pub fn output_sigma(&self) -> T {
        self.output_sigma
    }

    /// The rule base: input MF j fires output MF `rules()[j]`.
    pub fn rules(&self) -> &[usize; I] {
        &self.rules
    }

    /// Every input MF μ_j at `x` (not clipped: for plotting the universe and beyond).
    pub fn input_memberships(&self, x: T) -> [T; I] {
        self.input_centres
            .map(|c| (-(x - c) * (x - c) * self.in_curv).exp())
    }

    /// Every output MF ν_k at `y` (not clipped).
    pub fn output_memberships(&self, y: T) -> [T; O] {
        self.output_centres
            .map(|d| (-(y - d) * (y - d) * self.out_curv).exp())
    }

    /// The natural logarithms ln α_k of the output MFs' firing strengths for the (clipped,
    /// non-NaN) input `x`: ln α_k = max over the rules j → k of −(x − c_j)²/2σ_in².
    fn log_strengths(&self, x: T) -> [T; O] {
        // −∞ would do, but the most negative finite value keeps the arithmetic NaN-free.
        let mut l = [-T::max_value().unwrap_or(T::of(1e30)); O];
        for (c, &k) in self.input_centres.iter().zip(self.rules.iter()) {
            if let Some(lk) = l.get_mut(k) {
                let v = -(x - *c) * (x - *c) * self.in_curv;
                if v > *lk {
                    *lk = v;
                }
            }
        }
        l
    }

    /// The firing strengths α_k of the output MFs for input `x` (clipped to [−1, 1]; NaN gives
    /// NaN): the max over the rules that fire output k of their input MF's membership.
    pub fn firing_strengths(&self, x: T) -> [T; O] {
        let x = clip_unit(x);
        if is_nan(x) {
            return [x; O];
        }
        self.log_strengths(x).map(|l| l.exp())
    }

    /// ln μ_agg(y) from the log strengths.
    #[inline]
    fn log_aggregate(&self, l: &[T; O], y: T) -> T {
        let mut best = -T::max_value().unwrap_or(T::of(1e30));
        for (lk, d) in l.iter().zip(self.output_centres.iter()) {
            let g = -(y - *d) * (y - *d) * self.out_curv;
            let v = if g < *lk { g } else { *lk };
            if v > best {
                best = v;
            }
        }
        best
    }

    /// The aggregated output set μ_agg(y) = max_k min(α_k, ν_k(y)) for input `x` (clipped; NaN
    /// gives NaN), y anywhere (the centroid uses y ∈ [0, 1]).
    pub fn aggregated(&self, x: T, y: T) -> T {
        let x = clip_unit(x);
        if is_nan(x) {
            return x;
        }
        self.log_aggregate(&self.log_strengths(x), y).exp()
    }

    /// The exact output φ(x) ∈ [0, 1]: the centroid of the aggregated set, by piecewise
    /// Gauss–Legendre quadrature between its kinks (see the type's docs for the error bound).
    /// The input is clipped to [−1, 1]; NaN gives NaN. No allocation, no panic.
    pub fn exact(&self, x: T) -> T {
        let x = clip_unit(x);
        if is_nan(x) {
            return x; // NaN in, NaN out
        }
        let l = self.log_strengths(x);
        let mut breaks = [T::zero(); MAX_BREAKS];
        let mut n = 0;
        let mut push = |p: T| {
            if let Some(slot) = breaks.get_mut(n) {
                *slot = p;
                n += 1;
            }
        };
        let cells = 2 * (O - 1);
        for i in 0..=cells {
            push(T::of_u32(i as u32) / T::of_u32(cells as u32));
        }
        for lk in l.iter() {
            let r = self.output_sigma * (-T::of(2.0) * *lk).sqrt();
            for d in self.output_centres.iter() {
                for p in [*d - r, *d + r] {
                    if p > T::zero() && p < T::one() {
                        push(p);
                    }
                }
            }
        }
        let Some(breaks) = breaks.get(..n) else {
            return T::zero(); // unreachable: n ≤ MAX_BREAKS
        };
        // Walk the pieces in order: each step goes from `a` to the smallest breakpoint above it
        // (the grid includes 1). No sort (core's may panic on an inconsistent order), no NaN
        // (every breakpoint was checked to lie in [0, 1]); at most n steps.
        let (mut area, mut moment) = (T::zero(), T::zero());
        let mut a = T::zero();
        for _ in 0..n {
            let mut b = T::one();
            for &p in breaks {
                if p > a && p < b {
                    b = p;
                }
            }
            let (half, mid) = ((b - a) * T::of(0.5), (a + b) * T::of(0.5));
            for &(node, weight) in &self.gauss_legendre {
                let (node, weight) = (node * half, weight * half);
                for y in [mid - node, mid + node] {
                    let f = self.log_aggregate(&l, y).exp() * weight;
                    area += f;
                    moment += f * y;
                }
            }
            if b >= T::one() {
                break;
            }
            a = b;
        }
        if area > T::zero() {
            moment / area
        } else {
            T::zero() // unreachable for these systems: the strongest rule fires at ≥ 1/2
        }
    }
}
