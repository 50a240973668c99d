//! # isolator-firmware
//!
//! The friction isolator of `isolator-core` as a device: base acceleration in (or the internal
//! versed-sine pulse), isolated-mass motion out, over the `isolator-link` protocol on a UART,
//! optionally paced by a timer in real time. Two builds from this one source:
//!
//! | feature | CPU | stepper | board module |
//! |---|---|---|---|
//! | `m4f` | Cortex-M4F | `f32` | [`board::mps2_an386`] |
//! | `m7` | Cortex-M7 (`-C target-cpu=cortex-m7`, DP FPU) | `f64` | [`board::mps2_an500`] |
#![no_std]

pub mod app;
pub mod board;
// SysTick: ARM only. The request handler sees it as a `timer::Timer`, so that it also builds
// for the host, where fuzz/ drives it with a clock of its own.
#[cfg(target_arch = "arm")]
pub mod clock;
// Stack painting reads the linker's stack symbols and the stack pointer: ARM only. On the host
// (the request handler under the fuzzer) a stand-in reports that nothing was measured.
#[cfg_attr(not(target_arch = "arm"), path = "stack_host.rs")]
pub mod stack;
pub mod timer;

use isolator_core::Real as _;
pub use isolator_firmware_stepper::Scalar;
use isolator_link::builds::{same, Build};

/// This build, from the table the host shares ([`isolator_link::builds`]).
#[cfg(feature = "m4f")]
pub const THIS: Build = Build::M4F;
#[cfg(feature = "m7")]
pub const THIS: Build = Build::M7;
/// This build's name, as in the Hello message and the ELF name.
pub const BUILD: &str = THIS.name;

// The board module and the stepper's scalar are the ones the table names for this build.
const _: () = assert!(same(board::active::NAME, THIS.machine) && same(Scalar::NAME, THIS.scalar));
// The work limit (`Build::work_limit`) is sized by the table's clock: the board's.
const _: () = assert!(board::active::CLOCK_HZ == THIS.clock_hz);

// The Sample message carries every core output.
const _: () = assert!(isolator_core::OUTPUTS.len() == isolator_link::OUTPUT_COUNT);
