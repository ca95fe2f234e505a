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

use nalgebra::{Vector2, Vector4};
use sac_scalar::{ParamError, Real};

use crate::tustin::TustinState;

/// Optional output and gain limits of a controller. [`Limits::none`] (the presets' default)
/// leaves both unbounded and costs nothing per step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits<T> {
    /// The largest |τ_i| per joint \[N·m\]: > 0, `+∞` for none.
    pub torque: [T; 2],
    /// The largest |element| of every adaptive gain (P and I parts): > 0, `+∞` for none.
    pub gain: T,
}

impl<T: Real> Limits<T> {
    /// No limits.
    pub fn none() -> Self {
        let inf = T::of(f64::INFINITY);
        Self {
            torque: [inf; 2],
            gain: inf,
        }
    }

    /// Validates (every limit > 0, `+∞` allowed; errors name `torque_limit` or `gain_limit`)
    /// and prepares the limits for the step.
    pub(crate) fn activate(&self) -> Result<ActiveLimits<T>, ParamError> {
        let check = |field: &'static str, v: T| {
            if v.partial_cmp(&v).is_none() {
                Err(ParamError::NonFinite(field)) // NaN; +∞ means "no limit"
            } else if v > T::zero() {
                Ok(())
            } else {
                Err(ParamError::NonPositive(field))
            }
        };
        check("torque_limit", self.torque[0])?;
        check("torque_limit", self.torque[1])?;
        check("gain_limit", self.gain)?;
        let [t1, t2] = self.torque;
        Ok(ActiveLimits {
            torque: (t1.finite() || t2.finite()).then_some(self.torque),
            gain: self.gain.finite().then_some(self.gain),
        })
    }
}

/// [`Limits`] as a step uses them: `None` where nothing is limited, so that an unlimited
/// controller pays one branch per check and nothing else.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ActiveLimits<T> {
    torque: Option<[T; 2]>,
    /// The gain bound, if gains are bounded.
    pub(crate) gain: Option<T>,
}

impl<T: Real> ActiveLimits<T> {
    /// τ clipped to ±`torque`, and whether any joint was clipped. NaN passes through unclipped
    /// (callers have rejected non-finite τ before).
    #[inline(always)]
    pub(crate) fn saturate(&self, tau: &Vector2<T>) -> (Vector2<T>, bool) {
        match self.torque {
            None => (*tau, false),
            Some([l1, l2]) => {
                let (x, sx) = clip(tau.x, l1);
                let (y, sy) = clip(tau.y, l2);
                (Vector2::new(x, y), sx | sy)
            }
        }
    }

    /// Every element of `v` within the gain bound, if there is one (see [`clip_gains`]).
    #[inline(always)]
    pub(crate) fn bound_gains(&self, v: Vector4<T>) -> Vector4<T> {
        match self.gain {
            None => v,
            Some(bound) => clip_gains(v, bound),
        }
    }
}

/// Every element of `v` clipped to ±`bound`. A non-finite element becomes NaN, never a bound: it
/// must still reach τ, where the step's result check catches it (a clipped infinity would hide an
/// overflowed regressor in the state).
#[inline(always)]
pub(crate) fn clip_gains<T: Real>(v: Vector4<T>, bound: T) -> Vector4<T> {
    let nan = T::zero() / T::zero();
    v.map(|e| if e.finite() { clip(e, bound).0 } else { nan })
}

impl<T: Real> Default for Limits<T> {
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
pub(crate) fn inputs_finite<T: Real>(q: &Vector2<T>, q_dot: &Vector2<T>, u_m: &Vector4<T>) -> bool {
    let (a, b, c) = (zeros_or_nan(q), zeros_or_nan(q_dot), zeros_or_nan(u_m));
    ((a.x + a.y) + (b.x + b.y)) + ((c.x + c.y) + (c.z + c.w)) == T::zero()
}

/// `true` when τ and the next reference state are finite. A non-finite gain or regressor
/// always reaches τ (0 · NaN and 0 · ∞ are NaN), so these six values vouch for the whole state.
#[inline(always)]
pub(crate) fn results_finite<T: Real>(tau: &Vector2<T>, x_m_next: &Vector4<T>) -> bool {
    let (a, c) = (zeros_or_nan(tau), zeros_or_nan(x_m_next));
    (a.x + a.y) + ((c.x + c.y) + (c.z + c.w)) == T::zero()
}

/// v − v element by element: 0 for a finite v, NaN for NaN or ±∞. A sum of such terms is NaN
/// exactly when one of them is (it cannot overflow), so the finiteness checks above need no
/// branch per value — the same answer as `all(finite)`, about half the instructions on a
/// Cortex-M4F; the sums are written as trees to keep the dependency chains short on the host.
#[inline(always)]
#[allow(
    clippy::eq_op,
    reason = "v - v is the point: 0 when finite, NaN otherwise"
)]
fn zeros_or_nan<T: Real, const N: usize>(v: &nalgebra::SVector<T, N>) -> nalgebra::SVector<T, N> {
    v - v
}

/// Anti-windup: while the output saturates, an integral element keeps its previous value where
/// the update would grow it in magnitude. The regressor memory always advances.
#[inline(always)]
pub(crate) fn hold_growth<T: Real>(
    saturated: bool,
    old: &TustinState<T, 4>,
    new: TustinState<T, 4>,
) -> TustinState<T, 4> {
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
