//! Puts `device.x` (the weak default handlers of this machine's interrupts) where cortex-m-rt's
//! `link.x` includes it from.

use std::env;
use std::fs;
use std::path::PathBuf;

fn main() -> Result<(), String> {
    let out = PathBuf::from(env::var_os("OUT_DIR").ok_or("cargo did not set OUT_DIR")?);
    fs::copy("device.x", out.join("device.x"))
        .map_err(|e| format!("cannot copy device.x to {}: {e}", out.display()))?;
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=device.x");
    println!("cargo:rerun-if-changed=build.rs");
    Ok(())
}
