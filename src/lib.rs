//! The workspace root package: the workspace-level integration tests (`tests/`) and criterion
//! benches (`benches/`). Its documentation is the README, whose Rust example is a doctest.
#![doc = include_str!("../README.md")]
// The README is prose for GitHub: "[m]" is a unit, not an intra-doc link.
#![allow(rustdoc::broken_intra_doc_links)]
