//! The host's stand-in for stack.rs (stack painting), which needs the ARM image's
//! linker symbols, so on the host (the request handler under the fuzzer) nothing is painted
//! and every peak reads 0 bytes, which a Done message then reports.

/// Bytes of stack used at the deepest point since reset: not measured on the host.
pub fn peak() -> u32 {
    0
}

/// Bytes of stack used at the deepest point since reset, across repaints: not measured.
pub fn peak_since_reset() -> u32 {
    0
}

/// Nothing to repaint on the host.
pub fn repaint() {}
