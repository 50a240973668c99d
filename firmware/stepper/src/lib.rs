//! The firmware's per-step path. Cargo's per-package `opt-level` applies where generic code is
//! instantiated, so the stepper of this build's scalar type is instantiated here, in a crate
//! built for speed (see the firmware's Cargo.toml), while set-up, link and board code stay
//! built for size.
#![no_std]
#![forbid(unsafe_code)]

use isolator_core::{Simulator, StepError};

/// The stepper's scalar type in this build.
#[cfg(feature = "m4f")]
pub type Scalar = f32;
#[cfg(feature = "m7")]
pub type Scalar = f64;

/// [`Simulator::advance`]: `dt` s with the base acceleration linear from `a_start` to `a_end` (m/s²).
#[inline(never)]
pub fn advance(sim: &mut Simulator<Scalar>, dt: Scalar, a_start: Scalar, a_end: Scalar) -> Result<(), StepError> {
    sim.advance(dt, a_start, a_end)
}

/// [`Simulator::step`]: one internal step of the pulse or of a held input.
#[inline(never)]
pub fn step(sim: &mut Simulator<Scalar>) -> Result<(), StepError> {
    sim.step()
}
