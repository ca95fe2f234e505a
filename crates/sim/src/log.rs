//! The log of a run: one [`Row`] per step, as the CSV files hold them.
//!
//! A row holds the joint state and torques of an arm of N joints (at most
//! [`MAX_JOINTS`]) and the task signals along its P task axes (at most [`MAX_AXES`]), so that one
//! type serves the paper's arm and any robot. The CSV header ([`Layout::header`]) names the
//! columns: `t`, `q1..qN`, `q1_dot..qN_dot`, the task axes by name (`x,y[,z]`), their velocities
//! (`x_dot,…`), the reference model (`xm,…`, `xm_dot,…`), the desired path (`xd,…`,
//! `xd_dot,…`) and `tau1..tauN` — for the paper's arm exactly
//! `t,q1,q2,q1_dot,q2_dot,x,y,x_dot,y_dot,xm,ym,xm_dot,ym_dot,xd,yd,xd_dot,yd_dot,tau1,tau2`.

use std::io::Write;

use serde::ser::{Serialize, SerializeSeq, Serializer};

/// The most joints a row holds.
pub const MAX_JOINTS: usize = 7;
/// The most task axes a row holds.
pub const MAX_AXES: usize = 3;

/// Up to `CAP` values (one per joint, or one per task axis), inline and `Copy`. Serialises as a
/// sequence of its values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Values<const CAP: usize> {
    len: usize,
    values: [f64; CAP],
}

impl<const CAP: usize> Values<CAP> {
    /// The values of `v` (at most `CAP` of them are kept).
    pub fn from_slice(v: &[f64]) -> Self {
        let mut values = [0.0; CAP];
        for (d, s) in values.iter_mut().zip(v) {
            *d = *s;
        }
        Self {
            len: v.len().min(CAP),
            values,
        }
    }

    /// `len` zeros (at most `CAP`).
    pub fn zeros(len: usize) -> Self {
        Self {
            len: len.min(CAP),
            values: [0.0; CAP],
        }
    }

    /// The values, to change them.
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        self.values.get_mut(..self.len).unwrap_or(&mut [])
    }

    /// The values.
    pub fn as_slice(&self) -> &[f64] {
        self.values.get(..self.len).unwrap_or(&[])
    }

    /// Value `i`, or NaN past the end.
    pub fn at(&self, i: usize) -> f64 {
        self.as_slice().get(i).copied().unwrap_or(f64::NAN)
    }

    /// How many values.
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` when there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl<const CAP: usize> Serialize for Values<CAP> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.len))?;
        for v in self.as_slice() {
            seq.serialize_element(v)?;
        }
        seq.end()
    }
}

/// One value per joint.
pub type Joints = Values<MAX_JOINTS>;
/// One value per task axis.
pub type Axes = Values<MAX_AXES>;

/// One CSV row: one controller step, SI units, in the column order of [`Layout::header`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// t \[s\].
    pub t: f64,
    /// Joint positions q \[rad, or m for a prismatic joint\].
    pub q: Joints,
    /// Joint velocities q̇.
    pub q_dot: Joints,
    /// The end-effector position along the task axes \[m\] (the simulated arm's own kinematics).
    pub p: Axes,
    /// The end-effector velocity \[m/s\].
    pub p_dot: Axes,
    /// The reference model's position y_m \[m\].
    pub pm: Axes,
    /// The reference model's velocity \[m/s\].
    pub pm_dot: Axes,
    /// The desired position x_d \[m\].
    pub pd: Axes,
    /// The desired velocity ẋ_d \[m/s\].
    pub pd_dot: Axes,
    /// The commanded joint torques τ \[N·m, or N\].
    pub tau: Joints,
    /// The torques that reached the joints after the actuator (its clamp, delay and
    /// disturbance): logged only when the run has an actuator stage ([`Layout::applied`]), else
    /// empty.
    pub tau_applied: Joints,
}

impl Serialize for Row {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let columns = 1 + 3 * self.q.len() + 6 * self.p.len() + self.tau_applied.len();
        let mut seq = s.serialize_seq(Some(columns))?;
        seq.serialize_element(&self.t)?;
        for v in [&self.q, &self.q_dot] {
            for x in v.as_slice() {
                seq.serialize_element(x)?;
            }
        }
        for v in [
            &self.p,
            &self.p_dot,
            &self.pm,
            &self.pm_dot,
            &self.pd,
            &self.pd_dot,
        ] {
            for x in v.as_slice() {
                seq.serialize_element(x)?;
            }
        }
        for x in self
            .tau
            .as_slice()
            .iter()
            .chain(self.tau_applied.as_slice())
        {
            seq.serialize_element(x)?;
        }
        seq.end()
    }
}

/// The shape of a run's rows: how many joints, and the names of the task axes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// N, the number of joints.
    pub joints: usize,
    /// The task axes by name, in order (`["x", "y"]` for the paper).
    pub axes: Vec<&'static str>,
    /// Whether the rows end with `tau_applied1..N`: the run has a torque limit or a faulty
    /// actuator between the controller and the joints.
    pub applied: bool,
}

impl Layout {
    /// The paper's arm: two joints, axes x and y.
    pub fn paper() -> Self {
        Self {
            joints: 2,
            axes: vec!["x", "y"],
            applied: false,
        }
    }

    /// The number of CSV columns: `t`, q, q̇ and τ per joint (and the applied τ when
    /// logged), six per task axis.
    pub fn columns(&self) -> usize {
        1 + (3 + usize::from(self.applied)) * self.joints + 6 * self.axes.len()
    }

    /// The most bytes one CSV row can take: every column a number of the longest form the CSV
    /// writer prints ([`MAX_NUMBER_BYTES`]), with its comma or newline.
    pub fn max_row_bytes(&self) -> u64 {
        self.columns() as u64 * (MAX_NUMBER_BYTES + 1)
    }

    /// The most bytes a CSV log of `rows` rows can take, header included.
    pub fn max_log_bytes(&self, rows: u64) -> u64 {
        (self.header().len() as u64 + 1).saturating_add(rows.saturating_mul(self.max_row_bytes()))
    }

    /// The CSV header, in the order rows serialise.
    pub fn header(&self) -> String {
        let n = 1..=self.joints;
        let mut cols = vec!["t".to_string()];
        cols.extend(n.clone().map(|i| format!("q{i}")));
        cols.extend(n.clone().map(|i| format!("q{i}_dot")));
        for suffix in ["", "m", "d"] {
            cols.extend(self.axes.iter().map(|a| format!("{a}{suffix}")));
            cols.extend(self.axes.iter().map(|a| format!("{a}{suffix}_dot")));
        }
        cols.extend(n.clone().map(|i| format!("tau{i}")));
        if self.applied {
            cols.extend(n.map(|i| format!("tau_applied{i}")));
        }
        cols.join(",")
    }
}

/// The longest number the CSV writer prints \[bytes\]: it writes each `f64` in the shortest form
/// that reads back to the same value (the `ryu` algorithm), at most 24 characters —
/// `-2.2250738585072014e-308`; non-finite values are `NaN`, `inf` and `-inf`.
pub const MAX_NUMBER_BYTES: u64 = 24;

/// The paper's CSV header (two joints, axes x and y), exactly as its rows serialise.
pub const CSV_HEADER: &str =
    "t,q1,q2,q1_dot,q2_dot,x,y,x_dot,y_dot,xm,ym,xm_dot,ym_dot,xd,yd,xd_dot,yd_dot,tau1,tau2";

/// The steps between two [`RowSink::poll`]s of a run: a run asked to stop ends within this
/// many steps (a few hundred microseconds of computing).
pub const POLL_STEPS: u32 = 1 << 10;

/// Where a run's CSV rows go as they are computed.
pub trait RowSink {
    /// Takes one row.
    fn push(&mut self, row: &Row) -> Result<(), crate::Error>;

    /// Asked at the steps n with n mod [`POLL_STEPS`] = 0, whatever the log's stride: an error
    /// ends the run with it (a sink whose reader wants the run stopped). By default the run
    /// goes on.
    fn poll(&mut self) -> Result<(), crate::Error> {
        Ok(())
    }

    /// Whether the sink reads the rows [`push`](Self::push) gives it. A sink that only
    /// [polls](Self::poll) says `false`, and a run then neither builds nor pushes a row for it
    /// (it is still polled). By default `true`.
    fn wants_rows(&self) -> bool {
        true
    }
}

/// A CSV log of rows shaped as a [`Layout`], written to `W` as the rows come (the header first):
/// a file on the desktop, a string in the browser.
#[derive(Debug)]
pub struct CsvRows<W: Write> {
    w: csv::Writer<W>,
    name: String,
}

impl<W: Write> CsvRows<W> {
    /// Writes the header of `layout` to `w`; `name` names the log in errors.
    pub fn new(w: W, layout: &Layout, name: &str) -> Result<Self, crate::Error> {
        let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(w);
        w.write_record(layout.header().split(','))
            .map_err(|e| crate::Error::write(name, e))?;
        Ok(Self {
            w,
            name: name.into(),
        })
    }

    /// Flushes everything and gives the writer back.
    pub fn finish(self) -> Result<W, crate::Error> {
        let name = self.name;
        self.w
            .into_inner()
            .map_err(|e| crate::Error::write(name, e.into_error()))
    }
}

impl<W: Write> RowSink for CsvRows<W> {
    fn push(&mut self, row: &Row) -> Result<(), crate::Error> {
        self.w
            .serialize(row)
            .map_err(|e| crate::Error::write(&*self.name, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_layout_is_the_paper_header_and_a_spatial_one_names_every_axis() {
        assert_eq!(Layout::paper().header(), CSV_HEADER);
        let spatial = Layout {
            joints: 3,
            axes: vec!["x", "y", "z"],
            applied: false,
        };
        assert_eq!(
            spatial.header(),
            "t,q1,q2,q3,q1_dot,q2_dot,q3_dot,x,y,z,x_dot,y_dot,z_dot,xm,ym,zm,xm_dot,ym_dot,zm_dot,\
             xd,yd,zd,xd_dot,yd_dot,zd_dot,tau1,tau2,tau3"
        );
    }
}
