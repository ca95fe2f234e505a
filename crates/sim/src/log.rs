//! The log of a run: one [`Row`] per step, as the CSV files hold them.

use serde::Serialize;

/// One CSV row: one controller step, SI units. Field order and names are the CSV header.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[allow(missing_docs)]
pub struct Row {
    pub t: f64,
    pub q1: f64,
    pub q2: f64,
    pub q1_dot: f64,
    pub q2_dot: f64,
    pub x: f64,
    pub y: f64,
    pub x_dot: f64,
    pub y_dot: f64,
    pub xm: f64,
    pub ym: f64,
    pub xm_dot: f64,
    pub ym_dot: f64,
    pub xd: f64,
    pub yd: f64,
    pub xd_dot: f64,
    pub yd_dot: f64,
    pub tau1: f64,
    pub tau2: f64,
}

/// The CSV header, exactly as the rows serialise.
pub const CSV_HEADER: &str =
    "t,q1,q2,q1_dot,q2_dot,x,y,x_dot,y_dot,xm,ym,xm_dot,ym_dot,xd,yd,xd_dot,yd_dot,tau1,tau2";
