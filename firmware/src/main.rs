//! The isolator firmware: serves the host link on UART0 forever.
#![no_std]
#![no_main]

use core::mem::MaybeUninit;
use cortex_m_rt::entry;
use isolator_firmware::app::App;
use isolator_firmware::board::{active as board, Serial};
use isolator_firmware::clock::Clock;

/// The device state (too large for the 4 KiB stack budget).
static mut APP: MaybeUninit<App> = MaybeUninit::uninit();

/// Bytes taken from the UART before the next step is looked at (keeps runs responsive to Reset
/// and keeps a stream of bytes from starving the steps).
const BYTES_PER_POLL: usize = 64;

#[entry]
fn main() -> ! {
    // SAFETY: the only reference to APP, taken once before anything else runs.
    let app = App::init_in(unsafe { &mut *core::ptr::addr_of_mut!(APP) });
    let Some(core) = cortex_m::Peripherals::take() else {
        cortex_m::peripheral::SCB::sys_reset()
    };
    let mut clock = Clock::new(core.SYST);
    let mut serial = board::serial();
    loop {
        for _ in 0..BYTES_PER_POLL {
            match serial.read() {
                Some(b) => app.on_byte(b, &mut serial, &mut clock),
                None => break,
            }
        }
        app.poll(&mut serial, &mut clock);
    }
}

/// Never reached from input (the ELF's panic sites are audited); should it happen, the host
/// hears an Error { code: Panic } frame and the device resets.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    let mut serial = board::serial();
    let mut raw = [0u8; 48];
    let mut wire = [0u8; 64];
    let msg = isolator_link::Response::Error(isolator_link::ErrorInfo::new(isolator_link::ErrorCode::Panic, 0));
    if let Some(n) = isolator_link::encode_frame(&msg, &mut raw, &mut wire) {
        serial.write_all(wire.get(..n).unwrap_or(&[]));
    }
    cortex_m::peripheral::SCB::sys_reset()
}
