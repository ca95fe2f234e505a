//! The articulated-body algorithm (Featherstone 2008, §7.3, table 7.1) for a planar chain:
//! every joint revolute and every constant rotation C_i a turn about z, so that all the joint
//! axes are parallel to the base's z (the paper's arm, docs/model.md §1). The links then move in
//! planes z = const: ω is along z and every body point's velocity in the plane, and a joint's
//! torque (the moment about its z axis) sees only the planar parts of the links' inertias (I_zz
//! about the frame origin, m, and the in-plane first moment h_x, h_y) and of gravity. Spatial
//! vectors shrink to three components (ω, v_x, v_y) and forces to (n_z, f_x, f_y), and a link's
//! transform to a 2-D rotation and offset: the same recursion as `super::aba`, in about a
//! quarter of its operations.

use super::Local;
use crate::Real;
use nalgebra::{SVector, Vector3};

/// A planar spatial vector: a motion (ω, v_x, v_y) or a force (n, f_x, f_y).
#[derive(Clone, Copy, Debug, Default)]
struct V3<T> {
    w: T,
    x: T,
    y: T,
}

impl<T: Real> V3<T> {
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self {
            w: self.w + o.w,
            x: self.x + o.x,
            y: self.y + o.y,
        }
    }

    #[inline(always)]
    fn dot(self, o: Self) -> T {
        self.w * o.w + self.x * o.x + self.y * o.y
    }

    #[inline(always)]
    fn scaled(self, k: T) -> Self {
        Self {
            w: self.w * k,
            x: self.x * k,
            y: self.y * k,
        }
    }
}

/// A symmetric planar spatial inertia [[a, b_x, b_y], [b_x, c_xx, c_xy], [b_y, c_xy, c_yy]].
#[derive(Clone, Copy, Debug, Default)]
struct Inertia3<T> {
    a: T,
    bx: T,
    by: T,
    cxx: T,
    cxy: T,
    cyy: T,
}

impl<T: Real> Inertia3<T> {
    /// A rigid link about its frame origin: n = I_zz ω + h_x v_y − h_y v_x, f = m v − h × ω.
    #[inline(always)]
    fn rigid(l: &Local<T>) -> Self {
        Self {
            a: l.inertia.zz,
            bx: -l.h.y,
            by: l.h.x,
            cxx: l.mass,
            cxy: T::zero(),
            cyy: l.mass,
        }
    }

    #[inline(always)]
    fn times(&self, m: V3<T>) -> V3<T> {
        V3 {
            w: self.a * m.w + self.bx * m.x + self.by * m.y,
            x: self.bx * m.w + self.cxx * m.x + self.cxy * m.y,
            y: self.by * m.w + self.cxy * m.x + self.cyy * m.y,
        }
    }

    #[inline(always)]
    fn add(&self, o: &Self) -> Self {
        Self {
            a: self.a + o.a,
            bx: self.bx + o.bx,
            by: self.by + o.by,
            cxx: self.cxx + o.cxx,
            cxy: self.cxy + o.cxy,
            cyy: self.cyy + o.cyy,
        }
    }

    /// I − k u uᵀ.
    #[inline(always)]
    fn minus_outer(&self, u: V3<T>, k: T) -> Self {
        let (kw, kx, ky) = (u.w * k, u.x * k, u.y * k);
        Self {
            a: self.a - kw * u.w,
            bx: self.bx - kw * u.x,
            by: self.by - kw * u.y,
            cxx: self.cxx - kx * u.x,
            cxy: self.cxy - kx * u.y,
            cyy: self.cyy - ky * u.y,
        }
    }
}

/// A link's planar transform from its parent: the rotation (cos θ, sin θ) of its frame, θ = the
/// constant turn of C_i plus q_i, and its origin (p_x, p_y) in the parent's frame.
#[derive(Clone, Copy, Debug, Default)]
struct Xf2<T> {
    c: T,
    s: T,
    px: T,
    py: T,
}

impl<T: Real> Xf2<T> {
    /// R = C_i Rz(q_i): its first column is C_i's first two columns mixed by (cos q, sin q).
    #[inline(always)]
    fn of(l: &Local<T>, q: T) -> Self {
        let (s, c) = q.sincos();
        Self {
            c: l.c.x.x * c + l.c.y.x * s,
            s: l.c.x.y * c + l.c.y.y * s,
            px: l.p.x,
            py: l.p.y,
        }
    }

    /// A motion of the parent's frame in this link's: (ω, Rᵀ (v + ω × p)).
    #[inline(always)]
    fn motion_in(&self, m: V3<T>) -> V3<T> {
        let (vx, vy) = (m.x - m.w * self.py, m.y + m.w * self.px);
        V3 {
            w: m.w,
            x: self.c * vx + self.s * vy,
            y: self.c * vy - self.s * vx,
        }
    }

    /// A force of this link's frame in the parent's: (n + p × R f, R f).
    #[inline(always)]
    fn force_out(&self, f: V3<T>) -> V3<T> {
        let (fx, fy) = (self.c * f.x - self.s * f.y, self.s * f.x + self.c * f.y);
        V3 {
            w: f.w + self.px * fy - self.py * fx,
            x: fx,
            y: fy,
        }
    }

    /// Xᵀ I X: the inertia in the parent's frame. The 2-D blocks turned first (b' = R b,
    /// C' = R C Rᵀ), then moved by k = (−p_y, p_x), with v_child = R (v + ω k):
    /// a_p = a + 2 b'ᵀ k + kᵀ C' k, b_p = b' + C' k, C_p = C'.
    #[inline(always)]
    fn inertia_out(&self, i: &Inertia3<T>) -> Inertia3<T> {
        let (c, s) = (self.c, self.s);
        let (bx, by) = (c * i.bx - s * i.by, s * i.bx + c * i.by);
        // R C Rᵀ by the double angle.
        let (c2, s2) = (c * c - s * s, T::of(2.0) * c * s);
        let half = T::of(0.5);
        let (m, d) = ((i.cxx + i.cyy) * half, (i.cxx - i.cyy) * half);
        let t = d * c2 - i.cxy * s2;
        let (cxx, cyy, cxy) = (m + t, m - t, d * s2 + i.cxy * c2);
        let (kx, ky) = (-self.py, self.px);
        let (ckx, cky) = (cxx * kx + cxy * ky, cxy * kx + cyy * ky);
        Inertia3 {
            a: i.a + T::of(2.0) * (bx * kx + by * ky) + (kx * ckx + ky * cky),
            bx: bx + ckx,
            by: by + cky,
            cxx,
            cxy,
            cyy,
        }
    }
}

/// The planar articulated-body algorithm: `super::aba`'s contract (q̈ for `tau` at (q, q̇),
/// `armature` added to each D_i, NaN everywhere on failure), for a chain whose every `locals`
/// entry is planar (`Local::planar`). Only the in-plane part of `gravity` acts on the joints.
pub(super) fn aba<T: Real, const N: usize>(
    locals: &[Local<T>; N],
    q: &SVector<T, N>,
    q_dot: &SVector<T, N>,
    tau: &SVector<T, N>,
    armature: Option<&[T; N]>,
    gravity: &Vector3<T>,
) -> SVector<T, N> {
    let nan = SVector::from_element(T::of(f64::NAN));
    let zero = T::zero();
    // Pass 1: velocities, velocity-product accelerations c_i = v ×  S q̇ and bias forces
    // p_i = v ×* I v.
    let mut x2 = [Xf2::default(); N];
    let mut c = [V3::default(); N];
    let mut p = [V3::default(); N];
    let mut v = V3::default();
    for ((((l, &qi), &qd), (xi, ci)), pi) in locals
        .iter()
        .zip(q.iter())
        .zip(q_dot.iter())
        .zip(x2.iter_mut().zip(c.iter_mut()))
        .zip(p.iter_mut())
    {
        *xi = Xf2::of(l, qi);
        v = xi.motion_in(v);
        // ω × e_z q̇ = 0 for ω along z; v × e_z q̇ = q̇ (v_y, −v_x).
        *ci = V3 {
            w: zero,
            x: v.y * qd,
            y: -(v.x * qd),
        };
        v.w += qd;
        let f = Inertia3::rigid(l).times(v);
        // (v ×* f): n = v_x f_y − v_y f_x, f = ω e_z × f.
        *pi = V3 {
            w: v.x * f.y - v.y * f.x,
            x: -(v.w * f.y),
            y: v.w * f.x,
        };
    }
    // Pass 2: articulated inertias and bias forces from the tip inwards; what link i hands its
    // parent is carried to the next (inner) link.
    let mut u_vec = [V3::default(); N];
    let mut d_inv = [zero; N];
    let mut u_s = [zero; N];
    let mut carry: Option<(Inertia3<T>, V3<T>)> = None;
    let none = [zero; N];
    let armature = armature.unwrap_or(&none);
    // By index: a reversed zip of this many iterators does not inline.
    for i in (0..N).rev() {
        let (Some(l), Some(xi), Some(&ci), Some(&pi), Some(&t), Some(&j)) = (
            locals.get(i),
            x2.get(i),
            c.get(i),
            p.get(i),
            tau.get(i),
            armature.get(i),
        ) else {
            return nan;
        };
        let (ia, pa) = match carry {
            Some((ic, pc)) => (Inertia3::rigid(l).add(&ic), pi.add(pc)),
            None => (Inertia3::rigid(l), pi),
        };
        let un = V3 {
            w: ia.a,
            x: ia.bx,
            y: ia.by,
        };
        let d = ia.a + j;
        if !(d > zero) {
            return nan;
        }
        let di = T::one() / d;
        let u = t - pa.w;
        if let (Some(uv), Some(dv), Some(us)) = (u_vec.get_mut(i), d_inv.get_mut(i), u_s.get_mut(i))
        {
            (*uv, *dv, *us) = (un, di, u);
        }
        if i == 0 {
            break;
        }
        let small = ia.minus_outer(un, di);
        let pn = pa.add(small.times(ci)).add(un.scaled(u * di));
        carry = Some((xi.inertia_out(&small), xi.force_out(pn)));
    }
    // Pass 3: accelerations from the base outwards, the base accelerating at −g.
    let mut qdd = [zero; N];
    let mut a = V3 {
        w: zero,
        x: -gravity.x,
        y: -gravity.y,
    };
    for ((((xi, &ci), out), &un), (&di, &u)) in x2
        .iter()
        .zip(c.iter())
        .zip(qdd.iter_mut())
        .zip(u_vec.iter())
        .zip(d_inv.iter().zip(u_s.iter()))
    {
        a = xi.motion_in(a).add(ci);
        let acc = (u - un.dot(a)) * di;
        a.w += acc;
        *out = acc;
    }
    if qdd.iter().all(|a| a.finite()) {
        SVector::from(qdd)
    } else {
        nan
    }
}
