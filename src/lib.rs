//! The workspace root package: the workspace-level integration tests (`tests/`) and criterion
//! benches (`benches/`). Its documentation is the README, whose Rust example is a doctest.
#![doc = include_str!("../README.md")]
// The README is prose for GitHub: "[m]" is a unit, not an intra-doc link.
#![allow(rustdoc::broken_intra_doc_links)]

// The pages under docs/ are doctested too (`cargo test -p sac --doc`): each is the documentation
// of an empty module that exists only when rustdoc collects doctests, so its Rust examples compile
// and run like the README's, and `cargo doc` never sees them.
macro_rules! doc_page {
    ($name:ident, $file:literal) => {
        #[cfg(doctest)]
        #[doc = include_str!($file)]
        mod $name {}
    };
}
doc_page!(architecture_page, "../docs/architecture.md");
doc_page!(scenarios_page, "../docs/scenarios.md");
doc_page!(paper_page, "../docs/paper.md");
doc_page!(robots_page, "../docs/robots.md");
doc_page!(physics_page, "../docs/physics.md");
doc_page!(sensors_page, "../docs/sensors.md");
doc_page!(faults_page, "../docs/faults.md");
doc_page!(cluster_page, "../docs/cluster.md");
doc_page!(tuning_page, "../docs/tuning.md");
doc_page!(embedding_page, "../docs/embedding.md");
doc_page!(firmware_page, "../docs/firmware.md");
doc_page!(c_abi_page, "../docs/c-abi.md");
doc_page!(python_page, "../docs/python.md");
doc_page!(web_page, "../docs/web.md");
doc_page!(performance_guide_page, "../docs/performance-guide.md");
doc_page!(model_page, "../docs/model.md");
