//! Robots described in files: serial chains loaded from URDF ([`urdf`]).

pub mod urdf;
