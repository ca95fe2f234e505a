//! The desired path of a scenario along its P task axes (P = 2 or 3): a square or a circle
//! (`sac-closed-loop`'s [`SquarePath`] and [`CirclePath`]) drawn in a plane of the task space.
//!
//! For P = 2 the plane is the task space itself and the shape is used as it is, so the paper's
//! commands are `SquarePath::sample`'s, bit for bit. For P = 3 the shape is drawn about the
//! origin of its plane's coordinates (a, b) and placed at `center + a u + b v`, with u ("right")
//! and v ("up") orthonormal.

use nalgebra::{SVector, Vector2, Vector3};
use sac_adapt::Channels;
use sac_closed_loop::{CirclePath, Path, SquarePath};

use crate::log::Axes;

/// The shape of a path, in its plane's coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A square tracked at constant speed (the paper's).
    Square(SquarePath<f64>),
    /// A circle tracked at constant speed.
    Circle(CirclePath<f64>),
}

impl Shape {
    #[inline(always)]
    fn sample(&self, t: f64) -> Channels<f64> {
        match self {
            Shape::Square(s) => s.sample(t),
            Shape::Circle(c) => c.sample(t),
        }
    }
}

/// A plane of a three-axis task space: its origin and two orthonormal directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Where the shape's origin goes \[m\].
    pub center: Vector3<f64>,
    /// The plane's "right" \[unit\].
    pub u: Vector3<f64>,
    /// The plane's "up" \[unit, ⟂ u\].
    pub v: Vector3<f64>,
}

/// A desired path along P task axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskPath {
    shape: Shape,
    /// `None` for P = 2 (the shape is in the task coordinates), the plane for P = 3.
    plane: Option<Plane>,
}

/// The corners of a square path for the overshoot metric: in plane coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corners<'a> {
    square: &'a SquarePath<f64>,
}

impl Corners<'_> {
    /// The time on each side \[s\].
    pub fn side_time(&self) -> f64 {
        self.square.side_time()
    }

    /// Corner k (plane coordinates).
    pub fn corner(&self, k: usize) -> Vector2<f64> {
        self.square.corner(k)
    }

    /// The direction of the side that arrives at corner k (unit, plane coordinates).
    pub fn incoming(&self, k: usize) -> Vector2<f64> {
        self.square.side_velocity(k + 3).normalize()
    }
}

impl TaskPath {
    /// A path in the two task axes themselves.
    pub fn planar(shape: Shape) -> Self {
        Self { shape, plane: None }
    }

    /// A path in `plane` of a three-axis task space (the shape drawn about (0, 0)).
    pub fn in_plane(shape: Shape, plane: Plane) -> Self {
        Self {
            shape,
            plane: Some(plane),
        }
    }

    /// The number of task axes, P.
    pub fn axes(&self) -> usize {
        if self.plane.is_some() { 3 } else { 2 }
    }

    /// The shape.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The square, when the shape is one.
    pub fn square(&self) -> Option<&SquarePath<f64>> {
        match &self.shape {
            Shape::Square(s) => Some(s),
            Shape::Circle(_) => None,
        }
    }

    /// The square's corners, when the shape is a square.
    pub fn corners(&self) -> Option<Corners<'_>> {
        match &self.shape {
            Shape::Square(square) => Some(Corners { square }),
            Shape::Circle(_) => None,
        }
    }

    /// The command at `t`: positions and velocities along the task axes.
    pub fn sample_axes(&self, t: f64) -> (Axes, Axes) {
        let s = self.shape.sample(t);
        match &self.plane {
            None => (
                Axes::from_slice(s.column(0).as_slice()),
                Axes::from_slice(s.column(1).as_slice()),
            ),
            Some(plane) => {
                let (p, v) = (
                    plane.place(&s.column(0).into_owned()),
                    plane.turn(&s.column(1).into_owned()),
                );
                (
                    Axes::from_slice(p.as_slice()),
                    Axes::from_slice(v.as_slice()),
                )
            }
        }
    }

    /// The start point (the command at t = 0).
    pub fn start(&self) -> Axes {
        self.sample_axes(0.0).0
    }

    /// The start point as a vector of the P task axes, where the arm starts.
    pub fn start_point<const P: usize>(&self) -> SVector<f64, P> {
        let start = self.start();
        SVector::from_fn(|i, _| start.at(i))
    }

    /// A task-space point in the plane's coordinates (a, b): for P = 2 the point itself.
    pub fn to_plane(&self, p: &[f64]) -> Vector2<f64> {
        let at = |i: usize| p.get(i).copied().unwrap_or(f64::NAN);
        match &self.plane {
            None => Vector2::new(at(0), at(1)),
            Some(plane) => {
                let d = Vector3::new(at(0), at(1), at(2)) - plane.center;
                Vector2::new(d.dot(&plane.u), d.dot(&plane.v))
            }
        }
    }

    /// A task-space point's signed distance from the plane along u × v \[m\] (0 for P = 2).
    pub fn out_of_plane(&self, p: &[f64]) -> f64 {
        let at = |i: usize| p.get(i).copied().unwrap_or(f64::NAN);
        match &self.plane {
            None => 0.0,
            Some(plane) => {
                (Vector3::new(at(0), at(1), at(2)) - plane.center).dot(&plane.u.cross(&plane.v))
            }
        }
    }

    /// The desired shape as a closed polyline in plane coordinates.
    pub fn outline(&self) -> Vec<(f64, f64)> {
        match &self.shape {
            Shape::Square(s) => (0..=4).map(|k| s.corner(k)).map(|c| (c.x, c.y)).collect(),
            Shape::Circle(c) => (0..=360)
                .map(|i| {
                    let a = f64::from(i).to_radians();
                    let p = c.center() + Vector2::new(a.cos(), a.sin()) * c.radius();
                    (p.x, p.y)
                })
                .collect(),
        }
    }
}

impl Plane {
    /// The task-space point of plane coordinates (a, b).
    fn place(&self, ab: &Vector2<f64>) -> Vector3<f64> {
        self.center + self.u * ab.x + self.v * ab.y
    }

    /// The task-space direction of a plane vector.
    fn turn(&self, ab: &Vector2<f64>) -> Vector3<f64> {
        self.u * ab.x + self.v * ab.y
    }
}

impl<const P: usize> Path<f64, P> for TaskPath {
    /// For P = 2 without a plane, the shape's own command (bit for bit); otherwise the command
    /// placed in the plane. (A `TaskPath` is only ever built for its own P.) The same values as
    /// [`sample_axes`](TaskPath::sample_axes), NaN on an axis it does not have, without going
    /// through [`Axes`]: the closed loop asks for one every step (inlined there, so that the
    /// harness's loop pays no call for it).
    #[inline(always)]
    fn sample(&self, t: f64) -> Channels<f64, P> {
        let s = self.shape.sample(t);
        let on_axes = |p: &[f64], v: &[f64]| {
            Channels::from_fn(|i, j| {
                let column = if j == 0 { p } else { v };
                column.get(i).copied().unwrap_or(f64::NAN)
            })
        };
        match &self.plane {
            None => on_axes(s.column(0).as_slice(), s.column(1).as_slice()),
            Some(plane) => {
                let (p, v) = (
                    plane.place(&s.column(0).into_owned()),
                    plane.turn(&s.column(1).into_owned()),
                );
                on_axes(p.as_slice(), v.as_slice())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use sac_closed_loop::{Corner, Direction};

    /// `Path::sample`, which the closed loop calls every step, gives `sample_axes`'s values bit
    /// for bit — squares and circles, in the task plane and placed in a tilted plane of three
    /// axes — at times on the sides, at corners, past the end and at NaN.
    #[test]
    fn the_loops_sample_is_sample_axes_bit_for_bit() {
        let square = Shape::Square(
            SquarePath::new([0.3, -0.2], 1.7, 9.0, Direction::Cw, Corner::UpperLeft, 2).unwrap(),
        );
        let circle =
            Shape::Circle(CirclePath::new([0.1, 0.4], 0.6, 0.7, 5.0, Direction::Ccw, 1).unwrap());
        let s = 0.5_f64.sqrt();
        let plane = Plane {
            center: Vector3::new(0.4, -0.1, 0.9),
            u: Vector3::new(s, s, 0.0),
            v: Vector3::new(0.0, 0.0, 1.0),
        };
        let times = [
            0.0,
            1e-3,
            2.25,
            4.5,
            6.75,
            7.1234,
            9.0,
            17.999,
            18.0,
            40.0,
            f64::NAN,
        ];
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for shape in [square, circle] {
            let planar = TaskPath::planar(shape);
            let spatial = TaskPath::in_plane(shape, plane);
            for t in times {
                let (p, v) = planar.sample_axes(t);
                let c: Channels<f64, 2> = Path::<f64, 2>::sample(&planar, t);
                assert_eq!(
                    bits(c.column(0).as_slice()),
                    bits(p.as_slice()),
                    "{shape:?} {t}"
                );
                assert_eq!(
                    bits(c.column(1).as_slice()),
                    bits(v.as_slice()),
                    "{shape:?} {t}"
                );
                let (p, v) = spatial.sample_axes(t);
                let c: Channels<f64, 3> = Path::<f64, 3>::sample(&spatial, t);
                assert_eq!(
                    bits(c.column(0).as_slice()),
                    bits(p.as_slice()),
                    "{shape:?} {t}"
                );
                assert_eq!(
                    bits(c.column(1).as_slice()),
                    bits(v.as_slice()),
                    "{shape:?} {t}"
                );
            }
        }
    }
}
