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
pub mod clock;
pub mod stack;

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

// The Sample message carries every core output.
const _: () = assert!(isolator_core::OUTPUTS.len() == isolator_link::OUTPUT_COUNT);
