//! Workspace-level integration tests and benchmarks of the sac crates live in `tests/` and `benches/`.
