//! What keeps every controller of this crate working on bad input: input guards, torque limits
//! with anti-windup, gain bounds — shared by DSAC, DMSAC and the fuzzy controller.
//!
//! **Guard policy.** A step whose q, q̇ or u_m holds a NaN or an infinity is *ignored*: the state
//! (reference model, integral gains, previous regressors) stays bit-identical, and the step
//! returns zero torque with [`Fault::NonFiniteInput`]. Zero, not the last torque: with its
//! feedback gone the controller cannot know whether the last torque still helps, and on this
//! gravity-free arm zero torque lets the arm coast instead of pushing it on blindly (firmware on
//! a gravity-loaded arm should substitute its own holding torque when it sees the flag). A step
//! whose arithmetic overflows (finite but absurd inputs such as 1e30 m) is ignored the same way,
//! with [`Fault::NonFiniteResult`]. Because faulty samples leave no trace, the first step after
//! the input recovers is exactly the step the controller would have taken had the faulty
//! samples never arrived: no jump beyond what the change in the measurement itself causes (and,
//! with torque limits, never more than the limits). With [`Limits`], τ is clipped per joint to
//! ±`torque`; while any joint is clipped, no integral gain element may grow in magnitude
//! (conditional integration: leakage still acts), and every gain element is kept within
//! ±`gain`. All comparisons are written so that NaN can never become a bound.

use nalgebra::{SMatrix, SVector};
use sac_scalar::{ParamError, Real};

use crate::tustin::TustinState;

/// Optional output and gain limits of a controller of `N` joints. [`Limits::none`] (the presets'
/// default) leaves both unbounded and costs nothing per step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits<T, const N: usize = 2> {
    /// The largest |τ_i| per joint \[N·m\]: > 0, `+∞` for none.
    pub torque: [T; N],
    /// The largest |element| of every adaptive gain (P and I parts): > 0, `+∞` for none.
    pub gain: T,
}

impl<T: Real, const N: usize> Limits<T, N> {
    /// No limits.
    pub fn none() -> Self {
        let inf = T::of(f64::INFINITY);
        Self {
            torque: [inf; N],
            gain: inf,
        }
    }

    /// Validates (every limit > 0, `+∞` allowed; errors name `tracking.limits.torque` or
    /// `tracking.limits.gain`) and prepares the limits for the step.
    pub(crate) fn activate(&self) -> Result<ActiveLimits<T, N>, ParamError> {
        let check = |field: &'static str, v: T| {
            if v.partial_cmp(&v).is_none() {
                Err(ParamError::NonFinite(field)) // NaN; +∞ means "no limit"
            } else if v > T::zero() {
                Ok(())
            } else {
                Err(ParamError::NonPositive(field))
            }
        };
        for t in self.torque {
            check("tracking.limits.torque", t)?;
        }
        check("tracking.limits.gain", self.gain)?;
        Ok(ActiveLimits {
            torque: self
                .torque
                .iter()
                .any(|t| t.finite())
                .then_some(self.torque),
            gain: self.gain.finite().then_some(self.gain),
        })
    }
}

/// [`Limits`] as a step uses them: `None` where nothing is limited, so that an unlimited
/// controller pays one branch per check and nothing else.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ActiveLimits<T, const N: usize> {
    torque: Option<[T; N]>,
    /// The gain bound, if gains are bounded.
    pub(crate) gain: Option<T>,
}

impl<T: Real, const N: usize> ActiveLimits<T, N> {
    /// τ clipped to ±`torque`, and whether any joint was clipped. NaN passes through unclipped
    /// (callers have rejected non-finite τ before).
    #[inline(always)]
    pub(crate) fn saturate(&self, tau: &SVector<T, N>) -> (SVector<T, N>, bool) {
        match self.torque {
            None => (*tau, false),
            Some(limit) => {
                let mut clipped = *tau;
                let mut saturated = false;
                for (t, l) in clipped.iter_mut().zip(limit) {
                    let (c, s) = clip(*t, l);
                    *t = c;
                    saturated |= s;
                }
                (clipped, saturated)
            }
        }
    }
}

/// Every element of `v` clipped to ±`bound`. A non-finite element becomes NaN, never a bound: it
/// must still reach τ, where the step's result check catches it (a clipped infinity would hide an
/// overflowed regressor in the state).
#[inline(always)]
pub(crate) fn clip_gains<T: Real, const R: usize, const C: usize>(
    v: SMatrix<T, R, C>,
    bound: T,
) -> SMatrix<T, R, C> {
    let nan = T::zero() / T::zero();
    v.map(|e| if e.finite() { clip(e, bound).0 } else { nan })
}

impl<T: Real, const N: usize> Default for Limits<T, N> {
    fn default() -> Self {
        Self::none()
    }
}

/// `x` clipped to [−limit, limit] and whether it was; NaN in, NaN out, never a bound.
#[inline(always)]
fn clip<T: Real>(x: T, limit: T) -> (T, bool) {
    if x > limit {
        (limit, true)
    } else if x < -limit {
        (-limit, true)
    } else {
        (x, false)
    }
}

/// Why a step was ignored (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// q, q̇ or u_m held a NaN or an infinity.
    NonFiniteInput,
    /// The step's arithmetic overflowed (τ or the next reference state was not finite).
    NonFiniteResult,
}

/// `true` when every measured and commanded value is finite.
#[inline(always)]
pub(crate) fn inputs_finite<T: Real, const N: usize, const P: usize>(
    q: &SVector<T, N>,
    q_dot: &SVector<T, N>,
    u_m: &SMatrix<T, P, 2>,
) -> bool {
    (nan_sum(q) + nan_sum(q_dot)) + nan_sum(u_m) == T::zero()
}

/// `true` when τ and the next reference state are finite. A non-finite gain or regressor
/// always reaches τ (0 · NaN and 0 · ∞ are NaN), so these values vouch for the whole state.
#[inline(always)]
pub(crate) fn results_finite<T: Real, const N: usize, const P: usize>(
    tau: &SVector<T, N>,
    x_m_next: &SMatrix<T, P, 2>,
) -> bool {
    nan_sum(tau) + nan_sum(x_m_next) == T::zero()
}

/// The sum of v − v over the elements: 0 when every element is finite, NaN when one is NaN or
/// ±∞ (v − v is 0 or NaN, and a sum of zeros cannot overflow). So the finiteness checks above
/// need no branch per value — the same answer as `all(finite)`, about half the instructions on a
/// Cortex-M4F. The common sizes are summed as trees, to keep the dependency chains short on the
/// host (floating-point addition is not reassociated by the compiler).
#[inline(always)]
#[allow(
    clippy::eq_op,
    reason = "v - v is the point: 0 when finite, NaN otherwise"
)]
fn nan_sum<T: Real, const R: usize, const C: usize>(v: &SMatrix<T, R, C>) -> T {
    let z = |a: T| a - a;
    match v.as_slice() {
        [a, b] => z(*a) + z(*b),
        [a, b, c] => (z(*a) + z(*b)) + z(*c),
        [a, b, c, d] => (z(*a) + z(*b)) + (z(*c) + z(*d)),
        [a, b, c, d, e, f] => ((z(*a) + z(*b)) + (z(*c) + z(*d))) + (z(*e) + z(*f)),
        other => other.iter().fold(T::zero(), |sum, &a| sum + z(a)),
    }
}

/// Anti-windup: while the output saturates, an integral element keeps its previous value where
/// the update would grow it in magnitude. The regressor memory always advances.
#[inline(always)]
pub(crate) fn hold_growth<T: Real, const R: usize, const C: usize>(
    saturated: bool,
    old: &TustinState<T, R, C>,
    new: TustinState<T, R, C>,
) -> TustinState<T, R, C> {
    if !saturated {
        return new;
    }
    let k = new
        .k
        .zip_map(&old.k, |n, o| if n.abs() > o.abs() { o } else { n });
    TustinState {
        k,
        u_prev: new.u_prev,
    }
}
