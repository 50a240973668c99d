//! # isolator-fmu-description: what the FMU says about itself
//!
//! - [`variables`]: the one variable table (value references, names, units, defaults), built at
//!   compile time from the core's `PARAMETERS` and `OUTPUTS`;
//! - [`model_description`]: both `modelDescription.xml`s and their guid / instantiationToken;
//! - [`paths`]: where the packaged FMUs are (written by `cargo xtask fmu`, read by the CLI and
//!   the tests).
//!
//! It is its own crate, apart from the FMI exports (`isolator-fmu`), because the exports need
//! `fmi-sys`, whose bindgen build script needs libclang: `xtask` packages the FMU from this
//! crate and must build on a machine where nothing is installed yet.

pub mod model_description;
pub mod paths;
pub mod variables;
