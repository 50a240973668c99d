//! The ARM CMSDK APB UART of the mps2 boards (QEMU `cmsdk-apb-uart`).

use super::Serial;
use core::ptr::{read_volatile, write_volatile};

const DATA: usize = 0x00;
const STATE: usize = 0x04;
const CTRL: usize = 0x08;
const BAUDDIV: usize = 0x10;
const STATE_TXFULL: u32 = 1 << 0;
const STATE_RXFULL: u32 = 1 << 1;
const CTRL_TXEN: u32 = 1 << 0;
const CTRL_RXEN: u32 = 1 << 1;

/// One CMSDK UART at a fixed address.
pub struct CmsdkUart {
    base: usize,
}

impl CmsdkUart {
    /// # Safety
    /// `base` must be the address of a CMSDK UART that nothing else drives.
    pub const unsafe fn new(base: usize) -> Self {
        CmsdkUart { base }
    }

    fn reg(&self, off: usize) -> *mut u32 {
        (self.base + off) as *mut u32
    }

    /// Sets the baud divider (≥ 16; the bit rate is the APB clock / `bauddiv`) and enables
    /// the transmitter and receiver, which are off at reset.
    pub fn enable(&mut self, bauddiv: u32) {
        // SAFETY: registers of the UART this value owns (see `new`).
        unsafe {
            write_volatile(self.reg(BAUDDIV), bauddiv.max(16));
            write_volatile(self.reg(CTRL), CTRL_TXEN | CTRL_RXEN);
        }
    }
}

impl Serial for CmsdkUart {
    fn read(&mut self) -> Option<u8> {
        // SAFETY: as in `enable`.
        unsafe {
            if read_volatile(self.reg(STATE)) & STATE_RXFULL != 0 {
                Some(read_volatile(self.reg(DATA)) as u8)
            } else {
                None
            }
        }
    }

    fn write(&mut self, byte: u8) {
        // SAFETY: as in `enable`.
        unsafe {
            while read_volatile(self.reg(STATE)) & STATE_TXFULL != 0 {}
            write_volatile(self.reg(DATA), byte as u32);
        }
    }
}
