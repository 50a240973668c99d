//! ARM MPS2 with the AN386 image (Cortex-M4 with the single-precision FPU), as QEMU's `mps2-an386` models it:
//! code at 0x0000_0000, RAM at 0x2000_0000 (see memory.x), UART0 at 0x4000_4000, a 25 MHz
//! core clock that drives SysTick.

use super::cmsdk_uart::CmsdkUart;
use isolator_link::builds::Build;

/// Board name, as in the Hello message: the QEMU machine of the m4f build.
pub const NAME: &str = Build::M4F.machine;
/// Core (and SysTick) clock, Hz.
pub const CLOCK_HZ: u32 = 25_000_000;
/// UART0, wired to QEMU's first `-serial`.
pub const UART0: usize = 0x4000_4000;

/// The host link: UART0 enabled at the fastest divider (QEMU does not pace it).
pub fn serial() -> CmsdkUart {
    // SAFETY: UART0 is used only through this value (and by the panic handler, which takes
    // over from everything else).
    let mut u = unsafe { CmsdkUart::new(UART0) };
    u.enable(16);
    u
}
