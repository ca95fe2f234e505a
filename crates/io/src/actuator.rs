//! What a motor drive does to a commanded torque (docs/sensors.md, "Actuator").

use nalgebra::{ComplexField, SVector};
use sac_scalar::{ParamError, Real, check_positive};

use crate::{check_cutoff, check_dt, low_pass_gain};

/// The drive of N joints between the controller's torque `c_k` and the joint, sampled every `dt`,
/// as three stages in this order, each optional and per joint:
///
/// ```text
/// slew:        s_k = s_{k−1} + clamp(c_k − s_{k−1}, ±slew_rate·dt),   s_{−1} = 0
/// resolution:  r_k = res·round(s_k / res)
/// bandwidth:   τ_k = τ_{k−1} + (1 − e^{−2π f_a dt}) (r_k − τ_{k−1}),  τ_{−1} = 0
/// ```
///
/// An absent stage passes its input through; `τ_k` is the torque held on the joint over the
/// sample. A command that is not finite (or an update that would not be) leaves the state as it
/// was and the drive keeps its last torque.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorModel<T: Real, const N: usize> {
    /// `slew_rate·dt` per joint: the most the torque changes in one sample.
    slew_step: Option<SVector<T, N>>,
    /// The torque resolution per joint.
    resolution: Option<SVector<T, N>>,
    /// The lag's gain `1 − e^{−2π f_a dt}` per joint.
    lag_gain: Option<SVector<T, N>>,
}

/// The state of an [`ActuatorModel`]: the slew stage's output `s` and the torque `τ` on the joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorState<T: Real, const N: usize> {
    /// `s_{k−1}`, the slew-limited torque.
    pub slewed: SVector<T, N>,
    /// `τ_{k−1}`, the torque on the joint.
    pub torque: SVector<T, N>,
}

impl<T: Real, const N: usize> ActuatorModel<T, N> {
    /// A drive with no stage: the command reaches the joint unchanged.
    pub fn ideal() -> Self {
        Self {
            slew_step: None,
            resolution: None,
            lag_gain: None,
        }
    }

    /// A drive with the stages given: `slew_rate` \[N·m/s\] and `resolution` \[N·m\] > 0,
    /// `bandwidth_hz` in (0, 1/(2 dt)), sampled every `dt` \[s\] (> 0). Errors name the key.
    pub fn new(
        slew_rate: Option<[f64; N]>,
        resolution: Option<[f64; N]>,
        bandwidth_hz: Option<[f64; N]>,
        dt: f64,
    ) -> Result<Self, ParamError> {
        let dt = check_dt(dt)?;
        let each = |values: [f64; N], f: &dyn Fn(f64) -> Result<f64, ParamError>| {
            let mut out = SVector::<T, N>::zeros();
            for (o, v) in out.iter_mut().zip(values) {
                *o = T::of(f(v)?);
            }
            Ok::<_, ParamError>(out)
        };
        Ok(Self {
            slew_step: slew_rate
                .map(|s| each(s, &|v| Ok(check_positive("slew_rate", v)? * dt)))
                .transpose()?,
            resolution: resolution
                .map(|r| each(r, &|v| check_positive("resolution", v)))
                .transpose()?,
            lag_gain: bandwidth_hz
                .map(|b| {
                    each(b, &|f| {
                        Ok(low_pass_gain(check_cutoff("bandwidth_hz", f, dt)?, dt))
                    })
                })
                .transpose()?,
        })
    }

    /// `true` when no stage changes the command.
    pub fn is_ideal(&self) -> bool {
        self.slew_step.is_none() && self.resolution.is_none() && self.lag_gain.is_none()
    }

    /// The state before the first sample: no torque.
    pub fn at_rest(&self) -> ActuatorState<T, N> {
        ActuatorState {
            slewed: SVector::zeros(),
            torque: SVector::zeros(),
        }
    }

    /// Takes the command `c_k` and returns the torque `τ_k` on each joint.
    #[inline]
    pub fn update(
        &self,
        state: &mut ActuatorState<T, N>,
        command: &SVector<T, N>,
    ) -> SVector<T, N> {
        for i in 0..N {
            let (Some(&c), Some(s), Some(tau)) = (
                command.get(i),
                state.slewed.get_mut(i),
                state.torque.get_mut(i),
            ) else {
                continue;
            };
            if !c.finite() {
                continue;
            }
            let at = |v: &Option<SVector<T, N>>| v.as_ref().and_then(|v| v.get(i).copied());
            let slewed = match at(&self.slew_step) {
                Some(step) => *s + (c - *s).max(-step).min(step),
                None => c,
            };
            let resolved = match at(&self.resolution) {
                Some(res) => ComplexField::round(slewed / res) * res,
                None => slewed,
            };
            let lagged = match at(&self.lag_gain) {
                Some(g) => *tau + g * (resolved - *tau),
                None => resolved,
            };
            if slewed.finite() && lagged.finite() {
                *s = slewed;
                *tau = lagged;
            }
        }
        state.torque
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn the_stages_act_in_order() {
        let dt = 1e-3;
        // 1000 N·m/s: 1 N·m a sample on joint 1; 0.25 N·m steps; a 50 Hz lag on both.
        let a = ActuatorModel::<f64, 2>::new(
            Some([1000.0, 1e6]),
            Some([0.25, 0.25]),
            Some([50.0, 50.0]),
            dt,
        )
        .unwrap();
        let g = 1.0 - (-2.0 * core::f64::consts::PI * 50.0 * dt).exp();
        let mut s = a.at_rest();
        let tau = a.update(&mut s, &Vector2::new(3.0, 3.1));
        // Joint 1: slewed to 1, resolved to 1, lagged to g·1. Joint 2: 3.1 → 3.0 → g·3.
        assert!((s.slewed.x - 1.0).abs() < 1e-15 && (s.slewed.y - 3.1).abs() < 1e-15);
        assert!(
            (tau.x - g).abs() < 1e-15 && (tau.y - 3.0 * g).abs() < 1e-15,
            "{tau}"
        );
        let tau2 = a.update(&mut s, &Vector2::new(3.0, 3.1)).x;
        assert!((tau2 - (g + g * (2.0 - g))).abs() < 1e-15);
        // A NaN command holds the drive.
        let kept = s;
        assert_eq!(
            a.update(&mut s, &Vector2::new(f64::NAN, f64::INFINITY)),
            kept.torque
        );
        assert_eq!(s, kept);
    }

    #[test]
    fn the_slew_limit_is_symmetric_and_an_ideal_drive_passes_through() {
        let a = ActuatorModel::<f32, 1>::new(Some([10.0]), None, None, 0.1).unwrap();
        let mut s = a.at_rest();
        assert_eq!(a.update(&mut s, &nalgebra::Vector1::new(-5.0)).x, -1.0);
        assert_eq!(a.update(&mut s, &nalgebra::Vector1::new(-1.5)).x, -1.5);
        let ideal = ActuatorModel::<f32, 1>::ideal();
        assert!(ideal.is_ideal());
        let mut s = ideal.at_rest();
        assert_eq!(ideal.update(&mut s, &nalgebra::Vector1::new(7.25)).x, 7.25);
    }

    #[test]
    fn keys_are_validated() {
        let e = |s, r, b| ActuatorModel::<f64, 1>::new(s, r, b, 1e-3).err();
        assert_eq!(
            e(Some([0.0]), None, None),
            Some(ParamError::NonPositive("slew_rate"))
        );
        assert_eq!(
            e(None, Some([-1.0]), None),
            Some(ParamError::NonPositive("resolution"))
        );
        assert_eq!(
            e(None, None, Some([600.0])),
            Some(ParamError::OutOfRange("bandwidth_hz"))
        );
        assert_eq!(
            e(None, None, Some([f64::NAN])),
            Some(ParamError::NonFinite("bandwidth_hz"))
        );
    }
}
