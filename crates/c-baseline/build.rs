//! Compiles the C baseline with the C compiler `cc` finds, as plain C99 at -O2 (whatever the
//! Cargo profile's opt-level), with warnings as errors.

fn main() {
    println!("cargo:rerun-if-changed=c/sac_baseline.c");
    println!("cargo:rerun-if-changed=c/sac_baseline.h");
    cc::Build::new()
        .file("c/sac_baseline.c")
        .include("c")
        .std("c99")
        .opt_level(2)
        .warnings(true)
        .extra_warnings(true)
        .warnings_into_errors(true)
        .compile("sac_baseline");
    // sin, cos, acos, atan2, floor: the C maths library.
    println!("cargo:rustc-link-lib=m");
}
