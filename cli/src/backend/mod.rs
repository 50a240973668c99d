//! One `simulate` interface over several implementations of the same core.

use crate::scenario::Scenario;
use crate::trajectory::Trajectory;
use anyhow::Result;

mod fmi_common;
pub mod fmu;
pub mod fmu3;
pub mod native;
pub mod qemu;

/// Something that can run a [`Scenario`] and return the outputs at its output times.
pub trait Backend {
    fn name(&self) -> &str;
    fn run(&mut self, scenario: &Scenario) -> Result<Trajectory>;
}

/// The backends `--backend` accepts.
pub const BACKENDS: &[(&str, &str)] = &[
    ("native", "the core linked into this program (f64)"),
    (
        "fmu",
        "the FMI 2.0 FMU target/fmu/FrictionIsolator.fmu or $ISOLATOR_FMU (f64)",
    ),
    (
        "fmu3",
        "the FMI 3.0 FMU target/fmu/FrictionIsolator-fmi3.fmu or $ISOLATOR_FMU3 (f64; a_in held over each interval)",
    ),
    ("qemu-m4f", "the firmware on a Cortex-M4F under QEMU mps2-an386 (f32)"),
    ("qemu-m7", "the firmware on a Cortex-M7 under QEMU mps2-an500 (f64)"),
];

/// Creates a backend by its `--backend` name.
pub fn create(name: &str) -> Result<Box<dyn Backend>> {
    match name {
        "native" => Ok(Box::new(native::Native)),
        "fmu" => Ok(Box::new(fmu::Fmu)),
        "fmu3" => Ok(Box::new(fmu3::Fmu3)),
        "qemu-m4f" => Ok(Box::new(qemu::Qemu::new(qemu::Build::M4F))),
        "qemu-m7" => Ok(Box::new(qemu::Qemu::new(qemu::Build::M7))),
        other => {
            let known: Vec<&str> = BACKENDS.iter().map(|b| b.0).collect();
            anyhow::bail!("unknown backend `{other}`; available: {}", known.join(", "))
        }
    }
}
