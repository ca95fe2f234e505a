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
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(bound(
        serialize = "T: serde::Serialize, [T; N]: serde::Serialize",
        deserialize = "T: serde::Deserialize<'de>, [T; N]: serde::Deserialize<'de>"
    ))
)]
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
    /// `true` when neither torque nor gains are limited.
    pub(crate) fn is_none(&self) -> bool {
        self.torque.is_none() && self.gain.is_none()
    }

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
#[non_exhaustive]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Fault {
    /// q, q̇ or u_m held a NaN or an infinity.
    NonFiniteInput,
    /// The step's arithmetic overflowed (τ or the next reference state was not finite).
    NonFiniteResult,
}

/// ±0 when every measured and commanded value is finite, NaN otherwise: the step tests it
/// with its results ([`all_finite`]).
#[inline(always)]
pub(crate) fn input_flag<T: Real, const N: usize, const P: usize>(
    q: &SVector<T, N>,
    q_dot: &SVector<T, N>,
    u_m: &SMatrix<T, P, 2>,
) -> T {
    nan_sum([q.as_slice(), q_dot.as_slice(), u_m.as_slice()])
}

/// `true` when τ, the next reference state and the inputs (their [`input_flag`]) are finite. A
/// non-finite gain or regressor always reaches τ (0 · NaN and 0 · ∞ are NaN), so these values
/// vouch for the whole state.
#[inline(always)]
pub(crate) fn all_finite<T: Real, const N: usize, const P: usize>(
    tau: &SVector<T, N>,
    x_m_next: &SMatrix<T, P, 2>,
    input_flag: T,
) -> bool {
    nan_sum([tau.as_slice(), x_m_next.as_slice()]) + input_flag == T::zero()
}

/// The sum of 0 · v over every value of `parts`: ±0 when every value is finite, NaN when one is
/// NaN or ±∞ (0 · v is ±0 or NaN, and a sum of zeros cannot overflow). So the finiteness checks
/// above need no branch per value — the same answer as `all(finite)`. The values go in turn to
/// two running sums `s + v · 0`, which a Cortex-M4F does in one multiply-accumulate each (VMLA,
/// not fused: the same result as the two operations), so one instruction per value; two sums,
/// not one, halve the dependency chain on the host.
#[inline(always)]
fn nan_sum<T: Real, const K: usize>(parts: [&[T]; K]) -> T {
    let zero = T::zero();
    let (mut even, mut odd): (Option<T>, Option<T>) = (None, None);
    for part in parts {
        for &v in part {
            let product = v * zero;
            even = Some(match even {
                None => product,
                Some(sum) => sum + product,
            });
            core::mem::swap(&mut even, &mut odd);
        }
    }
    match (even, odd) {
        (Some(a), Some(b)) => a + b,
        (Some(a), None) | (None, Some(a)) => a,
        (None, None) => zero,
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
