//! The device-interrupt part of the vector table. Without a device crate cortex-m-rt would emit
//! all 240 possible vectors (960 bytes of flash); the firmware enables no device interrupt, so
//! 32 entries (the mps2 boards' UART, timer and dual-timer lines), all to `DefaultHandler`, do.

extern "C" {
    fn DefaultHandler();
}

/// Device interrupt vectors; cortex-m-rt's `device` feature places them after the exceptions.
#[link_section = ".vector_table.interrupts"]
#[no_mangle]
pub static __INTERRUPTS: [unsafe extern "C" fn(); 32] = [DefaultHandler; 32];
