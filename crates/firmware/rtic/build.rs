//! Links the application with cortex-m-rt's `link.x` (which includes `memory.x`, put on the link
//! path by the `sac-firmware` library's build script, and `device.x`, by `sac-mps2`'s).

fn main() {
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
    println!("cargo:rerun-if-changed=build.rs");
}
