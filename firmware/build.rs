//! Puts memory.x where cortex-m-rt's link.x finds it, and checks that exactly one build is chosen.
use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::write(out.join("memory.x"), include_bytes!("memory.x")).expect("cannot write memory.x to OUT_DIR");
    // cortex-m-rt's `device` feature includes device.x (device interrupt handler names); the
    // vector table's device part is src/board/vectors.rs, whose entries all name DefaultHandler.
    std::fs::write(out.join("device.x"), "/* no device interrupt handlers */\n").expect("cannot write device.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    let m4f = std::env::var_os("CARGO_FEATURE_M4F").is_some();
    let m7 = std::env::var_os("CARGO_FEATURE_M7").is_some();
    if m4f == m7 {
        panic!("choose exactly one build: --features m4f (Cortex-M4F, f32) or --features m7 (Cortex-M7, f64)");
    }
}
