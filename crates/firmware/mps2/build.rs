//! Puts this package's folder, which holds `device.x` (the weak default handlers of this
//! machine's interrupts), on the link path, where cortex-m-rt's `link.x` includes it from.

fn main() {
    println!("cargo:rustc-link-search={}", env!("CARGO_MANIFEST_DIR"));
    println!("cargo:rerun-if-changed=device.x");
    println!("cargo:rerun-if-changed=build.rs");
}
