//! Peak stack by stack painting: cortex-m-rt (feature `paint-stack`) fills the RAM between the
//! end of the static data and the top of the stack with 0xCCCC_CCCC at reset; the lowest word
//! that no longer holds the paint marks the deepest the stack has been.

extern "C" {
    static _stack_start: u32;
    static _stack_end: u32;
}

const PAINT: u32 = 0xCCCC_CCCC;

/// Bytes of stack used at the deepest point since reset.
pub fn peak() -> u32 {
    // SAFETY: both symbols come from cortex-m-rt's link.x; the words between them are RAM
    // that only the stack uses, read here as plain words.
    unsafe {
        let top = core::ptr::addr_of!(_stack_start) as usize;
        let mut p = core::ptr::addr_of!(_stack_end) as usize;
        p = (p + 3) & !3;
        while p < top && core::ptr::read_volatile(p as *const u32) == PAINT {
            p += 4;
        }
        (top - p) as u32
    }
}

/// Deepest use seen before the last [`repaint`], bytes.
static EARLIER: core::sync::atomic::AtomicU32 = core::sync::atomic::AtomicU32::new(0);

/// Bytes of stack used at the deepest point since reset, across repaints.
pub fn peak_since_reset() -> u32 {
    peak().max(EARLIER.load(core::sync::atomic::Ordering::Relaxed))
}

/// Paints the free stack below the caller again, so that [`peak`] then measures from here
/// on (a run's stepping, after its set-up); the deepest use so far is kept for
/// [`peak_since_reset`].
#[inline(never)]
pub fn repaint() {
    EARLIER.fetch_max(peak(), core::sync::atomic::Ordering::Relaxed);
    // Leave room below the stack pointer for this function and an interrupt frame.
    let sp = cortex_m::register::msp::read() as usize;
    let limit = sp.saturating_sub(256) & !3;
    // SAFETY: the words between the end of the static data and `limit` are unused stack
    // below every live frame; an interrupt that uses them in between is done with them
    // before this loop resumes.
    unsafe {
        let mut p = (core::ptr::addr_of!(_stack_end) as usize + 3) & !3;
        while p < limit {
            core::ptr::write_volatile(p as *mut u32, PAINT);
            p += 4;
        }
    }
}
