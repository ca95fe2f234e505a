//! Links with cortex-m-rt's `link.x`, which includes this board's `memory.x` (STM32F407VG:
//! 1 MiB flash, 128 KiB SRAM) from the link path: this package's folder.

fn main() {
    println!("cargo:rustc-link-search={}", env!("CARGO_MANIFEST_DIR"));
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
}
