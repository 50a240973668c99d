//! What the device ([`crate::app::App`]) needs of its time base. On target it is SysTick
//! (`clock::Clock`, ARM only); the host fuzzer drives the same handler with a clock of its own.

/// Largest SysTick reload value (24 bits).
pub const MAX_RELOAD: u32 = 0x00FF_FFFF;

/// A periodic timer that also counts within its period.
pub trait Timer {
    /// Restarts the timer with a period of `reload + 1` counts (1 ≤ reload ≤ [`MAX_RELOAD`]),
    /// counting periods from 0.
    fn start(&mut self, reload: u32);
    /// Periods elapsed since the last start.
    fn ticks(&self) -> u32;
    /// Counts since the last start.
    fn now(&self) -> u64;
}
