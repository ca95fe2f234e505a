//! The chain's dynamics in link coordinates, with spatial vectors unpacked into (angular,
//! linear) 3-vector pairs (Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008, ch. 2
//! for the notation): recursive Newton–Euler (§5.3, table 5.1), composite rigid bodies (§6.2,
//! table 6.2) and the articulated-body algorithm (§7.3, table 7.1).
//!
//! Each link gets a *joint-aligned* frame: link i's URDF frame turned by a constant rotation A_i
//! with A_i e_z = the joint's unit axis. In it every joint moves about (or along) its own z axis,
//! so the motion subspace is S = (e_z, 0) for a revolute joint and (0, e_z) for a prismatic one:
//! a product with S picks one entry, U = I S is a column of I, and the joint's transform is a
//! constant rotation C_i times Rz(q_i) (two columns mixed by one `sincos`). Link inertias are
//! constant in these frames; nothing is rotated into the base frame.
//!
//! Spatial vectors here: a motion (ω, v) is an angular velocity and the velocity of the body
//! point at the frame origin; a force (n, f) is a moment about the frame origin and a force. The
//! transform of link i, [`Xf`], holds the rotation R (its columns: link i's aligned axes in its
//! parent's aligned frame) and r (link i's origin in the parent's frame), so a motion goes
//! parent → child as (Rᵀ ω, Rᵀ (v + ω × r)) and a force child → parent as (R n + r × R f, R f).
//!
//! A planar chain (every joint revolute, every C_i a turn about z alone) takes the same
//! articulated-body algorithm with planar spatial vectors (`plane`); RNEA and CRBA stay 3-D.

mod plane;

use super::{Body, JointKind};
use crate::Real;
use nalgebra::{Matrix3, SVector, Vector3};

/// A 3×3 matrix by its columns (a rotation, or an inertia block).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Mat3<T: Real> {
    x: Vector3<T>,
    y: Vector3<T>,
    z: Vector3<T>,
}

impl<T: Real> Mat3<T> {
    fn from_matrix(m: &Matrix3<T>) -> Self {
        Self {
            x: Vector3::new(m.m11, m.m21, m.m31),
            y: Vector3::new(m.m12, m.m22, m.m32),
            z: Vector3::new(m.m13, m.m23, m.m33),
        }
    }

    fn zero() -> Self {
        Self {
            x: Vector3::zeros(),
            y: Vector3::zeros(),
            z: Vector3::zeros(),
        }
    }

    /// M v.
    #[inline(always)]
    fn apply(&self, v: &Vector3<T>) -> Vector3<T> {
        self.x * v.x + self.y * v.y + self.z * v.z
    }

    /// Mᵀ v.
    #[inline(always)]
    fn apply_t(&self, v: &Vector3<T>) -> Vector3<T> {
        Vector3::new(self.x.dot(v), self.y.dot(v), self.z.dot(v))
    }

    #[inline(always)]
    fn transpose(&self) -> Self {
        Self {
            x: Vector3::new(self.x.x, self.y.x, self.z.x),
            y: Vector3::new(self.x.y, self.y.y, self.z.y),
            z: Vector3::new(self.x.z, self.y.z, self.z.z),
        }
    }

    /// M N.
    #[inline(always)]
    fn mul(&self, n: &Self) -> Self {
        Self {
            x: self.apply(&n.x),
            y: self.apply(&n.y),
            z: self.apply(&n.z),
        }
    }
}

/// A symmetric 3×3 matrix by its six independent entries.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct Sym3<T> {
    xx: T,
    yy: T,
    zz: T,
    xy: T,
    xz: T,
    yz: T,
}

impl<T: Real> Sym3<T> {
    fn from_matrix(m: &Matrix3<T>) -> Self {
        Self {
            xx: m.m11,
            yy: m.m22,
            zz: m.m33,
            xy: m.m12,
            xz: m.m13,
            yz: m.m23,
        }
    }

    fn diagonal(d: T) -> Self {
        let z = T::zero();
        Self {
            xx: d,
            yy: d,
            zz: d,
            xy: z,
            xz: z,
            yz: z,
        }
    }

    #[inline(always)]
    fn col_x(&self) -> Vector3<T> {
        Vector3::new(self.xx, self.xy, self.xz)
    }

    #[inline(always)]
    fn col_y(&self) -> Vector3<T> {
        Vector3::new(self.xy, self.yy, self.yz)
    }

    #[inline(always)]
    fn col_z(&self) -> Vector3<T> {
        Vector3::new(self.xz, self.yz, self.zz)
    }

    /// S v.
    #[inline(always)]
    fn apply(&self, v: &Vector3<T>) -> Vector3<T> {
        Vector3::new(
            self.xx * v.x + self.xy * v.y + self.xz * v.z,
            self.xy * v.x + self.yy * v.y + self.yz * v.z,
            self.xz * v.x + self.yz * v.y + self.zz * v.z,
        )
    }

    #[inline(always)]
    fn add(&self, o: &Self) -> Self {
        Self {
            xx: self.xx + o.xx,
            yy: self.yy + o.yy,
            zz: self.zz + o.zz,
            xy: self.xy + o.xy,
            xz: self.xz + o.xz,
            yz: self.yz + o.yz,
        }
    }

    /// S − k u uᵀ.
    #[inline(always)]
    fn minus_outer(&self, u: &Vector3<T>, k: T) -> Self {
        let (kx, ky, kz) = (u.x * k, u.y * k, u.z * k);
        Self {
            xx: self.xx - kx * u.x,
            yy: self.yy - ky * u.y,
            zz: self.zz - kz * u.z,
            xy: self.xy - kx * u.y,
            xz: self.xz - kx * u.z,
            yz: self.yz - ky * u.z,
        }
    }

    /// R S Rᵀ, with `rt` = Rᵀ (its columns are R's rows).
    #[inline(always)]
    fn rotated(&self, r: &Mat3<T>, rt: &Mat3<T>) -> Self {
        // T = R S; (T Rᵀ)_ij = row_i(T) · row_j(R).
        let t = Mat3 {
            x: r.apply(&self.col_x()),
            y: r.apply(&self.col_y()),
            z: r.apply(&self.col_z()),
        }
        .transpose();
        Self {
            xx: t.x.dot(&rt.x),
            yy: t.y.dot(&rt.y),
            zz: t.z.dot(&rt.z),
            xy: t.x.dot(&rt.y),
            xz: t.x.dot(&rt.z),
            yz: t.y.dot(&rt.z),
        }
    }
}

/// A link's constants in its joint-aligned frame, and its joint's fixed transform from the
/// parent's joint-aligned frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Local<T: Real> {
    kind: JointKind,
    /// C_i = A_{i−1}ᵀ R_origin A_i: the joint frame at q = 0, in the parent's aligned frame.
    c: Mat3<T>,
    /// The joint frame's origin in the parent's aligned frame.
    p: Vector3<T>,
    /// Mass \[kg\].
    mass: T,
    /// First moment of mass m c about the frame origin.
    h: Vector3<T>,
    /// Rotational inertia about the frame origin, I_c + m (|c|² E − c cᵀ).
    inertia: Sym3<T>,
    /// A revolute joint whose C_i turns about z alone (exactly): when every link's is, the
    /// chain is planar and the forward dynamics takes the planar algorithm (`plane`).
    planar: bool,
}

impl<T: Real> Default for Local<T> {
    fn default() -> Self {
        Self {
            kind: JointKind::Revolute,
            c: Mat3::from_matrix(&Matrix3::identity()),
            p: Vector3::zeros(),
            mass: T::zero(),
            h: Vector3::zeros(),
            inertia: Sym3::default(),
            planar: false,
        }
    }
}

/// A rotation A with A e_z = `a` (a unit vector): the identity when `a` is e_z.
fn aligning<T: Real>(a: &Vector3<T>) -> Matrix3<T> {
    let (zero, one) = (T::zero(), T::one());
    if a.x == zero && a.y == zero && a.z == one {
        return Matrix3::identity();
    }
    let helper = if a.x.abs() < T::of(0.9) {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let x = (helper - a * helper.dot(a)).normalize();
    let y = a.cross(&x);
    Matrix3::from_columns(&[x, y, *a])
}

/// The joint-aligned constants of `bodies` (validated, the payload merged).
pub(crate) fn locals<T: Real, const N: usize>(bodies: &[Body<T>; N]) -> [Local<T>; N] {
    let mut out = [Local::default(); N];
    let mut parent_align_t = Matrix3::identity();
    for (o, b) in out.iter_mut().zip(bodies.iter()) {
        let a = aligning(&b.axis);
        let at = a.transpose();
        let com = at * b.com;
        let ic = at * b.inertia * a;
        let about_origin = ic
            + (Matrix3::from_diagonal_element(com.norm_squared()) - com * com.transpose()) * b.mass;
        let c: Matrix3<T> = parent_align_t * b.rot * a;
        let (zero, one) = (T::zero(), T::one());
        let about_z =
            c.m13 == zero && c.m23 == zero && c.m31 == zero && c.m32 == zero && c.m33 == one;
        *o = Local {
            kind: b.kind,
            planar: b.kind == JointKind::Revolute && about_z,
            c: Mat3::from_matrix(&c),
            p: parent_align_t * b.pos,
            mass: b.mass,
            h: com * b.mass,
            inertia: Sym3::from_matrix(&about_origin),
        };
        parent_align_t = at;
    }
    out
}

/// Link i's transform from its parent at q_i: R = C_i Rz(q_i) and r = p_i (revolute), or
/// R = C_i and r = p_i + C_i e_z q_i (prismatic).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Xf<T: Real> {
    r: Mat3<T>,
    p: Vector3<T>,
}

impl<T: Real> Default for Xf<T> {
    fn default() -> Self {
        Self {
            r: Mat3::zero(),
            p: Vector3::zeros(),
        }
    }
}

impl<T: Real> Xf<T> {
    #[inline(always)]
    fn of(l: &Local<T>, q: T) -> Self {
        match l.kind {
            JointKind::Revolute => {
                let (s, c) = q.sincos();
                Self {
                    r: Mat3 {
                        x: l.c.x * c + l.c.y * s,
                        y: l.c.y * c - l.c.x * s,
                        z: l.c.z,
                    },
                    p: l.p,
                }
            }
            JointKind::Prismatic => Self {
                r: l.c,
                p: l.p + l.c.z * q,
            },
        }
    }

    /// A motion (ω, v) of the parent's frame in this link's frame.
    #[inline(always)]
    fn motion_in(&self, w: &Vector3<T>, v: &Vector3<T>) -> (Vector3<T>, Vector3<T>) {
        (self.r.apply_t(w), self.r.apply_t(&(v + w.cross(&self.p))))
    }

    /// A force (n, f) of this link's frame in the parent's frame.
    #[inline(always)]
    fn force_out(&self, n: &Vector3<T>, f: &Vector3<T>) -> (Vector3<T>, Vector3<T>) {
        let fp = self.r.apply(f);
        (self.r.apply(n) + self.p.cross(&fp), fp)
    }
}

/// The joint transforms at q, each written once into the result (no zeroed array first).
#[inline]
pub(crate) fn transforms<T: Real, const N: usize>(
    locals: &[Local<T>; N],
    q: &SVector<T, N>,
) -> [Xf<T>; N] {
    core::array::from_fn(|i| match (locals.get(i), q.get(i)) {
        (Some(l), Some(&qi)) => Xf::of(l, qi),
        _ => Xf::default(),
    })
}

/// A rigid body's spatial inertia times the motion (ω, v): (I ω + h × v, m v − h × ω).
#[inline(always)]
fn rigid_times<T: Real>(l: &Local<T>, w: &Vector3<T>, v: &Vector3<T>) -> (Vector3<T>, Vector3<T>) {
    (l.inertia.apply(w) + l.h.cross(v), v * l.mass - l.h.cross(w))
}

/// ω × e_z q̇ = q̇ (ω_y, −ω_x, 0).
#[inline(always)]
fn cross_z<T: Real>(w: &Vector3<T>, qd: T) -> Vector3<T> {
    Vector3::new(w.y * qd, -(w.x * qd), T::zero())
}

/// Recursive Newton–Euler (table 5.1): τ for q̈ at q̇, the base accelerating at `base_accel`
/// (−g puts gravity in).
pub(crate) fn rnea<T: Real, const N: usize>(
    locals: &[Local<T>; N],
    xf: &[Xf<T>; N],
    q_dot: &SVector<T, N>,
    q_ddot: &SVector<T, N>,
    base_accel: Vector3<T>,
) -> SVector<T, N> {
    let (mut w, mut v) = (Vector3::zeros(), Vector3::zeros());
    let (mut aw, mut av) = (Vector3::zeros(), base_accel);
    let mut forces = [(Vector3::zeros(), Vector3::zeros()); N];
    let rates = q_dot.iter().zip(q_ddot.iter());
    for (((l, x), (&qd, &qdd)), force) in locals
        .iter()
        .zip(xf.iter())
        .zip(rates)
        .zip(forces.iter_mut())
    {
        (w, v) = x.motion_in(&w, &v);
        (aw, av) = x.motion_in(&aw, &av);
        match l.kind {
            JointKind::Revolute => {
                aw += cross_z(&w, qd);
                aw.z += qdd;
                av += cross_z(&v, qd);
                w.z += qd;
            }
            JointKind::Prismatic => {
                av += cross_z(&w, qd);
                av.z += qdd;
                v.z += qd;
            }
        }
        let (n_a, f_a) = rigid_times(l, &aw, &av);
        let (n_v, f_v) = rigid_times(l, &w, &v);
        *force = (n_a + w.cross(&n_v) + v.cross(&f_v), f_a + w.cross(&f_v));
    }
    let mut tau = [T::zero(); N];
    let (mut n, mut f) = (Vector3::zeros(), Vector3::zeros());
    let mut child: Option<&Xf<T>> = None;
    for ((t, (l, x)), (ni, fi)) in tau
        .iter_mut()
        .zip(locals.iter().zip(xf.iter()))
        .zip(forces)
        .rev()
    {
        (n, f) = match child {
            Some(c) => {
                let (np, fp) = c.force_out(&n, &f);
                (np + ni, fp + fi)
            }
            None => (ni, fi),
        };
        *t = match l.kind {
            JointKind::Revolute => n.z,
            JointKind::Prismatic => f.z,
        };
        child = Some(x);
    }
    SVector::from(tau)
}

/// A rigid body's inertia (mass, first moment, rotational inertia about the origin).
#[derive(Clone, Copy, Debug, Default)]
struct Rigid<T: Real> {
    mass: T,
    h: Vector3<T>,
    inertia: Sym3<T>,
}

impl<T: Real> Rigid<T> {
    /// The same body in the parent's frame (`rt` = Rᵀ): m, R h + m r, and
    /// R I Rᵀ + 2 (s · r) E − (s rᵀ + r sᵀ) with s = R h + (m / 2) r (the parallel-axis theorem
    /// between the two origins).
    #[inline(always)]
    fn in_parent(&self, x: &Xf<T>, rt: &Mat3<T>) -> Self {
        let hr = x.r.apply(&self.h);
        let r = x.p;
        let s = hr + r * (T::of(0.5) * self.mass);
        let d = (s.dot(&r)) * T::of(2.0);
        let i = self.inertia.rotated(&x.r, rt);
        Self {
            mass: self.mass,
            h: hr + r * self.mass,
            inertia: Sym3 {
                xx: i.xx + d - (s.x * r.x + s.x * r.x),
                yy: i.yy + d - (s.y * r.y + s.y * r.y),
                zz: i.zz + d - (s.z * r.z + s.z * r.z),
                xy: i.xy - (s.x * r.y + r.x * s.y),
                xz: i.xz - (s.x * r.z + r.x * s.z),
                yz: i.yz - (s.y * r.z + r.y * s.z),
            },
        }
    }
}

/// Composite rigid bodies (table 6.2): M(q). Column i is the force the composite body of links
/// i.. needs for a unit acceleration of joint i, carried inwards and projected on each joint.
pub(crate) fn crba<T: Real, const N: usize>(
    locals: &[Local<T>; N],
    xf: &[Xf<T>; N],
) -> nalgebra::SMatrix<T, N, N> {
    let mut m = nalgebra::SMatrix::<T, N, N>::zeros();
    let mut composite = [Rigid::default(); N];
    for (c, l) in composite.iter_mut().zip(locals.iter()) {
        *c = Rigid {
            mass: l.mass,
            h: l.h,
            inertia: l.inertia,
        };
    }
    // Composite inertias, from the tip inwards.
    for i in (1..N).rev() {
        let (Some(x), Some(&body)) = (xf.get(i), composite.get(i)) else {
            continue;
        };
        let moved = body.in_parent(x, &x.r.transpose());
        if let Some(parent) = composite.get_mut(i - 1) {
            parent.mass += moved.mass;
            parent.h += moved.h;
            parent.inertia = parent.inertia.add(&moved.inertia);
        }
    }
    for (i, (c, l)) in composite.iter().zip(locals.iter()).enumerate() {
        // F = I_c S.
        let (mut n, mut f) = match l.kind {
            JointKind::Revolute => (c.inertia.col_z(), Vector3::new(-c.h.y, c.h.x, T::zero())),
            JointKind::Prismatic => (
                Vector3::new(c.h.y, -c.h.x, T::zero()),
                Vector3::new(T::zero(), T::zero(), c.mass),
            ),
        };
        let project = |kind: JointKind, n: &Vector3<T>, f: &Vector3<T>| match kind {
            JointKind::Revolute => n.z,
            JointKind::Prismatic => f.z,
        };
        if let Some(d) = m.get_mut((i, i)) {
            *d = project(l.kind, &n, &f);
        }
        for j in (0..i).rev() {
            let (Some(x), Some(lj)) = (xf.get(j + 1), locals.get(j)) else {
                continue;
            };
            (n, f) = x.force_out(&n, &f);
            let v = project(lj.kind, &n, &f);
            if let Some(e) = m.get_mut((i, j)) {
                *e = v;
            }
            if let Some(e) = m.get_mut((j, i)) {
                *e = v;
            }
        }
    }
    m
}

/// An articulated-body inertia [[A, B], [Bᵀ, C]]: (n, f) = (A ω + B v, Bᵀ ω + C v).
#[derive(Clone, Copy, Debug)]
struct Articulated<T: Real> {
    a: Sym3<T>,
    b: Mat3<T>,
    c: Sym3<T>,
}

impl<T: Real> Articulated<T> {
    fn rigid(l: &Local<T>) -> Self {
        let h = l.h;
        let z = T::zero();
        // B = [h]×, by columns.
        Self {
            a: l.inertia,
            b: Mat3 {
                x: Vector3::new(z, h.z, -h.y),
                y: Vector3::new(-h.z, z, h.x),
                z: Vector3::new(h.y, -h.x, z),
            },
            c: Sym3::diagonal(l.mass),
        }
    }

    #[inline(always)]
    fn times(&self, w: &Vector3<T>, v: &Vector3<T>) -> (Vector3<T>, Vector3<T>) {
        (
            self.a.apply(w) + self.b.apply(v),
            self.b.apply_t(w) + self.c.apply(v),
        )
    }

    #[inline(always)]
    fn add(&mut self, o: &Self) {
        self.a = self.a.add(&o.a);
        self.b.x += o.b.x;
        self.b.y += o.b.y;
        self.b.z += o.b.z;
        self.c = self.c.add(&o.c);
    }

    /// Xᵀ I X: the inertia in the parent's frame. With the blocks rotated, A' = R A Rᵀ etc., and
    /// [r]× the cross-product matrix: C_p = C', B_p = B' + [r]× C',
    /// A_p = A' − (B' [r]×)ᵀ − B_p [r]×.
    #[inline(always)]
    fn in_parent(&self, x: &Xf<T>) -> Self {
        let (r, rt) = (&x.r, x.r.transpose());
        let a = self.a.rotated(r, &rt);
        let c = self.c.rotated(r, &rt);
        let b = r.mul(&self.b).mul(&rt);
        let p = x.p;
        let bp = Mat3 {
            x: b.x + p.cross(&c.col_x()),
            y: b.y + p.cross(&c.col_y()),
            z: b.z + p.cross(&c.col_z()),
        };
        // Row i of M [r]× is row_i(M) × r; with Mᵀ's columns as M's rows.
        let (bt, bpt) = (b.transpose(), bp.transpose());
        let k = Mat3 {
            x: bt.x.cross(&p),
            y: bt.y.cross(&p),
            z: bt.z.cross(&p),
        }; // k.x is row 0 of B' [r]×, …
        let l = Mat3 {
            x: bpt.x.cross(&p),
            y: bpt.y.cross(&p),
            z: bpt.z.cross(&p),
        };
        // A_p,ij = A'_ij − (B'[r]×)_ji − (B_p[r]×)_ij = A'_ij − k_j[i] − l_i[j].
        Self {
            a: Sym3 {
                xx: a.xx - k.x.x - l.x.x,
                yy: a.yy - k.y.y - l.y.y,
                zz: a.zz - k.z.z - l.z.z,
                xy: a.xy - k.y.x - l.x.y,
                xz: a.xz - k.z.x - l.x.z,
                yz: a.yz - k.z.y - l.y.z,
            },
            b: bp,
            c,
        }
    }
}

/// Forward dynamics by the articulated-body algorithm: the planar one (`plane`) when every link
/// is planar, else `aba` on the joint transforms at q.
pub(crate) fn forward_dynamics<T: Real, const N: usize>(
    locals: &[Local<T>; N],
    q: &SVector<T, N>,
    q_dot: &SVector<T, N>,
    tau: &SVector<T, N>,
    armature: Option<&[T; N]>,
    gravity: &Vector3<T>,
) -> SVector<T, N> {
    if locals.iter().all(|l| l.planar) {
        plane::aba(locals, q, q_dot, tau, armature, gravity)
    } else {
        aba(
            locals,
            &transforms(locals, q),
            q_dot,
            tau,
            armature,
            gravity,
        )
    }
}

/// The articulated-body algorithm (table 7.1): q̈ for the joint forces `tau` at (q, q̇), with
/// `armature` J_i added to each joint's D_i = S_iᵀ I^A_i S_i (the rotor inertia a joint adds to
/// M's diagonal, reflected through its gears). Every element is NaN when a D_i is not positive
/// or the result is not finite (non-finite input), as the Cholesky path reports a failed
/// factorisation.
fn aba<T: Real, const N: usize>(
    locals: &[Local<T>; N],
    xf: &[Xf<T>; N],
    q_dot: &SVector<T, N>,
    tau: &SVector<T, N>,
    armature: Option<&[T; N]>,
    gravity: &Vector3<T>,
) -> SVector<T, N> {
    let nan = SVector::from_element(T::of(f64::NAN));
    // Pass 1: velocities, velocity-product accelerations c_i, and the bias forces p_i.
    let zero = (Vector3::zeros(), Vector3::zeros());
    let mut c = [zero; N];
    let mut p = [zero; N];
    let (mut w, mut v) = (Vector3::zeros(), Vector3::zeros());
    for (((l, x), &qd), (ci, pi)) in locals
        .iter()
        .zip(xf.iter())
        .zip(q_dot.iter())
        .zip(c.iter_mut().zip(p.iter_mut()))
    {
        (w, v) = x.motion_in(&w, &v);
        match l.kind {
            JointKind::Revolute => {
                *ci = (cross_z(&w, qd), cross_z(&v, qd));
                w.z += qd;
            }
            JointKind::Prismatic => {
                *ci = (Vector3::zeros(), cross_z(&w, qd));
                v.z += qd;
            }
        }
        let (n_v, f_v) = rigid_times(l, &w, &v);
        *pi = (w.cross(&n_v) + v.cross(&f_v), w.cross(&f_v));
    }
    // Pass 2: articulated inertias and bias forces, from the tip inwards; what link i hands its
    // parent is carried to the next (inner) link.
    let mut u_vec = [(Vector3::zeros(), Vector3::zeros()); N];
    let mut d_inv = [T::zero(); N];
    let mut u_s = [T::zero(); N];
    let none = [T::zero(); N];
    let armature = armature.unwrap_or(&none);
    let mut carry = (
        Articulated {
            a: Sym3::default(),
            b: Mat3::zero(),
            c: Sym3::default(),
        },
        (Vector3::zeros(), Vector3::zeros()),
    );
    // By index: a reversed zip of this many iterators does not inline.
    for i in (0..N).rev() {
        let (Some(l), Some(x), Some(&(cw, cv)), Some(&pi), Some(&t), Some(&j)) = (
            locals.get(i),
            xf.get(i),
            c.get(i),
            p.get(i),
            tau.get(i),
            armature.get(i),
        ) else {
            return nan;
        };
        let mut ia = Articulated::rigid(l);
        ia.add(&carry.0);
        let pa = (pi.0 + carry.1.0, pi.1 + carry.1.1);
        let (un, uf, d, u) = match l.kind {
            JointKind::Revolute => (
                ia.a.col_z(),
                Vector3::new(ia.b.x.z, ia.b.y.z, ia.b.z.z),
                ia.a.zz + j,
                t - pa.0.z,
            ),
            JointKind::Prismatic => (ia.b.z, ia.c.col_z(), ia.c.zz + j, t - pa.1.z),
        };
        if !(d > T::zero()) {
            return nan;
        }
        let di = T::one() / d;
        if let (Some(uv), Some(dv), Some(us)) = (u_vec.get_mut(i), d_inv.get_mut(i), u_s.get_mut(i))
        {
            (*uv, *dv, *us) = ((un, uf), di, u);
        }
        if i == 0 {
            break;
        }
        let ud = u * di;
        // B −= U_n U_fᵀ / D: column j of U_n U_fᵀ is U_n U_f,j.
        let b = Mat3 {
            x: ia.b.x - un * (uf.x * di),
            y: ia.b.y - un * (uf.y * di),
            z: ia.b.z - un * (uf.z * di),
        };
        let small = Articulated {
            a: ia.a.minus_outer(&un, di),
            b,
            c: ia.c.minus_outer(&uf, di),
        };
        let (icn, icf) = small.times(&cw, &cv);
        let (pn, pf) = (pa.0 + icn + un * ud, pa.1 + icf + uf * ud);
        carry = (small.in_parent(x), x.force_out(&pn, &pf));
    }
    // Pass 3: accelerations, from the base outwards.
    let mut qdd = [T::zero(); N];
    let (mut aw, mut av) = (Vector3::zeros(), -gravity);
    for ((((l, x), out), &(cw, cv)), ((&(un, uf), &di), &u)) in locals
        .iter()
        .zip(xf.iter())
        .zip(qdd.iter_mut())
        .zip(c.iter())
        .zip(u_vec.iter().zip(d_inv.iter()).zip(u_s.iter()))
    {
        (aw, av) = x.motion_in(&aw, &av);
        aw += cw;
        av += cv;
        let a = (u - (un.dot(&aw) + uf.dot(&av))) * di;
        match l.kind {
            JointKind::Revolute => aw.z += a,
            JointKind::Prismatic => av.z += a,
        }
        *out = a;
    }
    if qdd.iter().all(|a| a.finite()) {
        SVector::from(qdd)
    } else {
        nan
    }
}
