//! A time base from SysTick: free-running for timing steps, or periodic for real-time runs.
//! Counts are core clock cycles on hardware; under QEMU `-icount shift=0` one instruction
//! takes 1 ns, so at 25 MHz one count is 40 instructions.

use crate::timer::Timer;
use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::{syst::SystClkSource, SCB, SYST};
use cortex_m_rt::exception;

/// SysTick periods elapsed since [`Clock::start`].
static TICKS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    TICKS.fetch_add(1, Ordering::Relaxed);
}

pub use crate::timer::MAX_RELOAD;

/// SysTick, owned.
pub struct Clock {
    syst: SYST,
    reload: u32,
}

impl Clock {
    /// Starts SysTick free-running (a wrap every 2^24 counts).
    pub fn new(syst: SYST) -> Self {
        let mut c = Clock { syst, reload: 0 };
        c.start(MAX_RELOAD);
        c
    }

    /// Restarts SysTick with a period of `reload + 1` counts (1 ≤ reload ≤ [`MAX_RELOAD`]),
    /// its interrupt counting periods from 0.
    pub fn start(&mut self, reload: u32) {
        let reload = reload.clamp(1, MAX_RELOAD);
        self.syst.disable_counter();
        self.syst.disable_interrupt();
        self.syst.set_clock_source(SystClkSource::Core);
        self.syst.set_reload(reload);
        self.syst.clear_current();
        SCB::clear_pendst();
        TICKS.store(0, Ordering::Relaxed);
        self.reload = reload;
        self.syst.enable_interrupt();
        self.syst.enable_counter();
    }

    /// Periods elapsed since the last start.
    pub fn ticks(&self) -> u32 {
        TICKS.load(Ordering::Relaxed)
    }

    /// Counts since the last start (a wrap that is pending but not yet counted is included).
    pub fn now(&self) -> u64 {
        cortex_m::interrupt::free(|_| {
            let mut t = TICKS.load(Ordering::Relaxed);
            let mut v = SYST::get_current();
            if SCB::is_pendst_pending() {
                t = t.wrapping_add(1);
                v = SYST::get_current();
            }
            t as u64 * (self.reload as u64 + 1) + (self.reload - v.min(self.reload)) as u64
        })
    }
}

/// The firmware's only [`Timer`]: the generic request handler is instantiated for it alone.
impl Timer for Clock {
    fn start(&mut self, reload: u32) {
        Clock::start(self, reload)
    }

    fn ticks(&self) -> u32 {
        Clock::ticks(self)
    }

    fn now(&self) -> u64 {
        Clock::now(self)
    }
}
