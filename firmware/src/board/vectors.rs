//! The device-interrupt part of the vector table. Without a device crate cortex-m-rt would emit
//! all 240 possible vectors (960 bytes of flash); the firmware enables no device interrupt, so
//! 32 entries (the mps2 boards' UART, timer and dual-timer lines), all to `DefaultHandler`, do.

/// One vector-table entry.
#[repr(C)]
pub union Vector {
    handler: unsafe extern "C" fn(),
    reserved: usize,
}

extern "C" {
    fn DefaultHandler();
}

/// Device interrupt vectors; cortex-m-rt's `device` feature places them after the exceptions.
#[link_section = ".vector_table.interrupts"]
#[no_mangle]
pub static __INTERRUPTS: [Vector; 32] = [const {
    Vector {
        handler: DefaultHandler,
    }
}; 32];

/// Keeps a `reserved` entry constructible (for boards with holes in their table).
pub const RESERVED: Vector = Vector { reserved: 0 };
