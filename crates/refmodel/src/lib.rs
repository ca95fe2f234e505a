//! The reference model of simple adaptive control (docs/model.md §3, eqs. 11–16).
//!
//! ```text
//! ẋ_m = A_m x_m + B_m u_m,   y_m = x_m = [x_rm; ẋ_rm] ∈ R^2P,   u_m = [x_rd; ẋ_rd] ∈ R^2P
//! per axis:  ẍ_rm = ωn² (x_rd − x_rm) + 2ζωn (ẋ_rd − ẋ_rm)
//! ```
//!
//! P decoupled second-order models with the same ωn and ζ, one per task axis (the paper has
//! P = 2). Signals are [`Channels<T, P>`](Channels): positions first, then velocities — for the
//! paper, `[x, y, ẋ, ẏ]`.
//!
//! **Discretisation: exact zero-order hold**, computed once at construction. With u_m held over
//! a sample, the model's state at the next sample is exactly `x[n+1] = A_d x[n] + B_d u[n]` with
//! `A_d = e^{A T}` and `B_d = ∫₀ᵀ e^{A s} ds B`. We take both from one matrix exponential of the
//! augmented 4×4 matrix `[[A, B], [0, 0]] T` per axis (scaling and squaring with a Taylor series,
//! in `f64`; nalgebra's `exp` needs `std`), rounded once to the working type. Why not RK4: a step
//! of RK4 on a linear system is also a fixed 2×2 + 2×2 linear map, so it costs the same per step,
//! but it is only an approximation of the map ZOH gives exactly (they agree to ~1e-10 at T = 1 ms,
//! docs/model.md §8.1, and drift apart at larger T). Every axis shares the same 2×2 blocks, so a
//! step is 8 multiplications and 6 additions per axis.
//!
//! ```
//! use nalgebra::Vector2;
//! use sac_kinematics::channels;
//! use sac_refmodel::ReferenceModel;
//!
//! let model = ReferenceModel::<f32>::new(10.0, 0.9, 1e-3).unwrap();
//! let mut x_m = ReferenceModel::at_rest(&Vector2::new(1.0, 2.0));
//! let u_m = channels([1.5, 2.0], [0.0, 0.0]); // move 0.5 m in x
//! for _ in 0..2000 {
//!     x_m = model.step(&x_m, &u_m);
//! }
//! assert!((x_m[0] - 1.5).abs() < 1e-4 && (x_m[1] - 2.0).abs() < 1e-6);
//! ```
//!
//! # Features
//!
//! * `serde`: `Serialize` and `Deserialize` on [`ReferenceModel`], as its parameters
//!   `{"omega_n": …, "zeta": …, "dt": …}` (unknown fields rejected): reading one validates them
//!   and discretises again, as [`ReferenceModel::new`] does, so a bad value is the same
//!   [`ParamError`] message. It also turns on the `serde` features of `sac-scalar` and
//!   `sac-kinematics` (so [`Channels`], the model's state, serializes).
//! * `defmt`: no impl of this crate's own: the `defmt` features of `sac-scalar` ([`ParamError`])
//!   and `sac-kinematics` ([`Channels`]).
#![no_std]
#![deny(missing_docs)]

use nalgebra::{Matrix2, Matrix4, SVector};
pub use sac_kinematics::Channels;
use sac_scalar::check_positive;
pub use sac_scalar::{ParamError, Real};

/// The discretised second-order reference model of one task axis; every axis shares it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceModel<T: Real> {
    omega_n: T,
    zeta: T,
    dt: T,
    /// `e^{A T}` on one axis's (position, velocity).
    ad: Matrix2<T>,
    /// `∫₀ᵀ e^{A s} ds B` on one axis's (desired position, desired velocity).
    bd: Matrix2<T>,
}

impl<T: Real> ReferenceModel<T> {
    /// The model with natural frequency `omega_n` \[rad/s\], damping ratio `zeta` and sample time
    /// `dt` \[s\], all finite and > 0 (errors name `omega_n`, `zeta` or `dt`).
    pub fn new(omega_n: T, zeta: T, dt: T) -> Result<Self, ParamError> {
        check_positive("omega_n", omega_n)?;
        check_positive("zeta", zeta)?;
        check_positive("dt", dt)?;
        let (w, z, t) = (omega_n.as_f64(), zeta.as_f64(), dt.as_f64());
        let (k_p, k_d) = (w * w, 2.0 * z * w);
        // [[A, B], [0, 0]] T for one axis: state (p, v), input (p_d, v_d).
        #[rustfmt::skip]
        let augmented = Matrix4::new(
            0.0,       t,          0.0,      0.0,
            -k_p * t,  -k_d * t,   k_p * t,  k_d * t,
            0.0,       0.0,        0.0,      0.0,
            0.0,       0.0,        0.0,      0.0,
        );
        let e = expm(augmented);
        if !e.iter().all(|v| v.is_finite()) {
            return Err(ParamError::OutOfRange("dt"));
        }
        let ad = Matrix2::new(e.m11, e.m12, e.m21, e.m22).map(T::of);
        let bd = Matrix2::new(e.m13, e.m14, e.m23, e.m24).map(T::of);
        Ok(Self {
            omega_n,
            zeta,
            dt,
            ad,
            bd,
        })
    }

    /// The paper's model (ωn = 10 rad/s, ζ = 0.9) at sample time `dt`.
    pub fn paper(dt: T) -> Result<Self, ParamError> {
        Self::new(T::of(10.0), T::of(0.9), dt)
    }

    /// Natural frequency ωn \[rad/s\].
    pub fn omega_n(&self) -> T {
        self.omega_n
    }

    /// Damping ratio ζ.
    pub fn zeta(&self) -> T {
        self.zeta
    }

    /// Sample time T \[s\].
    pub fn dt(&self) -> T {
        self.dt
    }

    /// The state of a model at rest at the point `p`: positions `p`, velocities zero.
    pub fn at_rest<const P: usize>(p: &SVector<T, P>) -> Channels<T, P> {
        Channels::from_columns(&[*p, SVector::zeros()])
    }

    /// x_m\[n+1\] from x_m\[n\] with u_m held over the sample (exact for a held input).
    #[inline]
    pub fn step<const P: usize>(
        &self,
        x_m: &Channels<T, P>,
        u_m: &Channels<T, P>,
    ) -> Channels<T, P> {
        // Per axis [p'; v'] = A_d [p; v] + B_d [p_d; v_d]: every axis at once, column by column.
        let (p, v) = (x_m.column(0), x_m.column(1));
        let (pd, vd) = (u_m.column(0), u_m.column(1));
        let (a, b) = (&self.ad, &self.bd);
        let position = (p * a.m11 + v * a.m12) + (pd * b.m11 + vd * b.m12);
        let velocity = (p * a.m21 + v * a.m22) + (pd * b.m21 + vd * b.m22);
        Channels::from_columns(&[position, velocity])
    }

    /// The continuous-time derivative ẋ_m = A_m x_m + B_m u_m (eq. 11).
    pub fn derivative<const P: usize>(
        &self,
        x_m: &Channels<T, P>,
        u_m: &Channels<T, P>,
    ) -> Channels<T, P> {
        let k_p = self.omega_n * self.omega_n;
        let k_d = T::of(2.0) * self.zeta * self.omega_n;
        let (p, v) = (x_m.column(0), x_m.column(1));
        let (pd, vd) = (u_m.column(0), u_m.column(1));
        let acc = (pd - p) * k_p + (vd - v) * k_d;
        Channels::from_columns(&[v.into_owned(), acc])
    }
}

/// The matrix exponential by scaling and squaring: halve until the entry-wise 1-norm is ≤ 1/2,
/// sum the Taylor series to 20 terms (truncation < 1e-25 relative), square back. Runs at
/// construction only.
fn expm(m: Matrix4<f64>) -> Matrix4<f64> {
    let mut scaled = m;
    let mut squarings = 0;
    while scaled.lp_norm(1) > 0.5 && squarings < 1100 {
        scaled /= 2.0;
        squarings += 1;
    }
    let mut term = Matrix4::identity();
    let mut sum = Matrix4::identity();
    for k in 1..=20 {
        term = term * scaled / f64::from(k);
        sum += term;
    }
    for _ in 0..squarings {
        sum = sum * sum;
    }
    sum
}

/// `ReferenceModel` as its three parameters: the discretisation is derived, never stored.
#[cfg(feature = "serde")]
mod serde_impl {
    use super::{Real, ReferenceModel};

    #[derive(serde::Serialize, serde::Deserialize)]
    #[serde(rename = "ReferenceModel", deny_unknown_fields)]
    struct Parameters<T> {
        omega_n: T,
        zeta: T,
        dt: T,
    }

    impl<T: Real + serde::Serialize> serde::Serialize for ReferenceModel<T> {
        fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
            let p = Parameters {
                omega_n: self.omega_n,
                zeta: self.zeta,
                dt: self.dt,
            };
            serde::Serialize::serialize(&p, serializer)
        }
    }

    impl<'de, T: Real + serde::Deserialize<'de>> serde::Deserialize<'de> for ReferenceModel<T> {
        fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
            let p: Parameters<T> = serde::Deserialize::deserialize(deserializer)?;
            ReferenceModel::new(p.omega_n, p.zeta, p.dt).map_err(serde::de::Error::custom)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use sac_kinematics::channels;

    const W: f64 = 10.0;
    const Z: f64 = 0.9;

    /// Unit step response of ẍ + 2ζω ẋ + ω² x = ω² (underdamped), from rest at 0.
    fn step_response(t: f64) -> (f64, f64) {
        let wd = W * (1.0 - Z * Z).sqrt();
        let decay = (-Z * W * t).exp();
        let k = Z / (1.0 - Z * Z).sqrt();
        let x = 1.0 - decay * ((wd * t).cos() + k * (wd * t).sin());
        let v = decay * (W * W / wd) * (wd * t).sin();
        (x, v)
    }

    #[test]
    fn step_response_matches_the_analytic_solution() {
        let dt = 1e-3;
        let m = ReferenceModel::<f64>::new(W, Z, dt).unwrap();
        let mut x = ReferenceModel::at_rest(&nalgebra::Vector2::new(0.0, 0.0));
        // Unit step in x; in y a step of −2 (same shape, scaled): the axes are independent.
        let u = channels([1.0, -2.0], [0.0, 0.0]);
        for n in 1..=3000 {
            x = m.step(&x, &u);
            let (p, v) = step_response(n as f64 * dt);
            assert_abs_diff_eq!(x[0], p, epsilon = 1e-10);
            assert_abs_diff_eq!(x[2], v, epsilon = 1e-9);
            assert_abs_diff_eq!(x[1], -2.0 * p, epsilon = 2e-10);
            assert_abs_diff_eq!(x[3], -2.0 * v, epsilon = 2e-9);
        }
    }

    /// A ramp x_d = v t with ẋ_d = v, from rest at 0: the error e = x_d − x obeys
    /// ë + 2ζω ė + ω² e = 0 with e(0) = 0, ė(0) = v, so e = (v/ω_d) e^{−ζωt} sin ω_d t.
    /// The model sees the ramp sampled and held, which lags it by at most v·T (here 1e-3 m).
    #[test]
    fn ramp_response_matches_the_analytic_solution() {
        let (dt, v) = (1e-3, 1.0);
        let m = ReferenceModel::<f64>::new(W, Z, dt).unwrap();
        let wd = W * (1.0 - Z * Z).sqrt();
        let mut x = ReferenceModel::at_rest(&nalgebra::Vector2::new(0.0, 0.0));
        let mut worst = 0.0_f64;
        for n in 0..3000 {
            let t = n as f64 * dt;
            x = m.step(&x, &channels([v * t, 0.0], [v, 0.0]));
            let t1 = t + dt;
            let e = v / wd * (-Z * W * t1).exp() * (wd * t1).sin();
            worst = worst.max((x[0] - (v * t1 - e)).abs());
            assert_abs_diff_eq!(x[1], 0.0);
        }
        assert!(worst < v * dt, "ramp error {worst}");
        // After the transient the velocity is v up to the hold's sawtooth: its mean effect is
        // ωn² v T² / 12 = 8.3e-6 m/s here.
        assert_abs_diff_eq!(x[2], v - W * W * v * dt * dt / 12.0, epsilon = 1e-7);
    }

    #[test]
    fn zoh_agrees_with_a_fine_rk4_of_the_continuous_model() {
        let dt = 1e-3;
        let m = ReferenceModel::<f64>::new(W, Z, dt).unwrap();
        let x0 = channels([0.3, -0.2], [1.0, -0.5]);
        let u = channels([1.0, 2.0], [0.1, -0.3]);
        let exact = m.step(&x0, &u);
        let mut x = x0;
        let h = dt / 100.0;
        for _ in 0..100 {
            let k1 = m.derivative(&x, &u);
            let k2 = m.derivative(&(x + k1 * (h / 2.0)), &u);
            let k3 = m.derivative(&(x + k2 * (h / 2.0)), &u);
            let k4 = m.derivative(&(x + k3 * h), &u);
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        assert_abs_diff_eq!(exact, x, epsilon = 1e-13);
    }

    #[test]
    fn invalid_parameters_are_named() {
        assert_eq!(
            ReferenceModel::<f64>::new(0.0, 0.9, 1e-3),
            Err(ParamError::NonPositive("omega_n"))
        );
        assert_eq!(
            ReferenceModel::<f64>::new(10.0, -0.1, 1e-3),
            Err(ParamError::NonPositive("zeta"))
        );
        assert_eq!(
            ReferenceModel::<f32>::new(10.0, 0.9, f32::NAN),
            Err(ParamError::NonFinite("dt"))
        );
        assert_eq!(
            ReferenceModel::<f32>::new(10.0, 0.9, 0.0),
            Err(ParamError::NonPositive("dt"))
        );
    }
}
