//! Board support: one module per board, each giving its name, CPU, timer clock and a
//! [`Serial`] for the host link. A real board (an STM32F4 or F7 HAL) is one more module here
//! and one more feature in Cargo.toml.

pub mod cmsdk_uart;
pub mod mps2_an386;
pub mod mps2_an500;
// Names cortex-m-rt's `DefaultHandler`: only in an ARM image.
#[cfg(target_arch = "arm")]
pub mod vectors;

/// A byte link to the host.
pub trait Serial {
    /// A received byte, if one is waiting (never blocks).
    fn read(&mut self) -> Option<u8>;
    /// Sends a byte, waiting while the transmitter is full.
    fn write(&mut self, byte: u8);
    /// Sends bytes in order.
    fn write_all(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write(b);
        }
    }
}

/// The board of this build.
#[cfg(feature = "m4f")]
pub use mps2_an386 as active;
#[cfg(feature = "m7")]
pub use mps2_an500 as active;
