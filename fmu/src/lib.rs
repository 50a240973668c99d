//! # isolator-fmu: the friction isolator as an FMI 2.0 and FMI 3.0 co-simulation FMU
//!
//! A small model surface ([`isolator_core::Simulator`], f64) behind one generic, defensive FMI
//! layer in the style of the Modelica Reference-FMUs:
//!
//! - [`variables`] and [`model_description`] (re-exported from `isolator-fmu-description`,
//!   which needs no FMI headers): the one variable table and both `modelDescription.xml`s;
//! - [`instance`]: the instance with its explicit state machine, value access, the exact
//!   communication step (with early return at stick-slip transitions for FMI 3.0) and FMU state
//!   snapshots (serde + postcard, versioned, token-checked), for both versions;
//! - [`ffi`]: what the two C layers share: the guarded call path (state check, catch_unwind, one
//!   logging path), pointer and array checks, snapshots, the bodies both versions run and the
//!   `guarded_fns!` / `not_applicable_fns!` macros each export is written with (its C name and
//!   signature, allowed states, body);
//! - [`fmi2`]: the 44 `fmi2*` C exports, [`fmi3`]: the 75 `fmi3*` C exports, side by side in
//!   one binary on the `fmi-sys` bindgen types.
//!
//! No global mutable state: any number of instances can live at once, on different threads.
//! `cargo xtask fmu` packages the cdylib as `target/fmu/FrictionIsolator.fmu` (FMI 2.0) and
//! `target/fmu/FrictionIsolator-fmi3.fmu` (FMI 3.0).

pub mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub use fmu_description::{model_description, variables};
