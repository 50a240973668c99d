//! One `simulate` interface over several implementations of the same core.

use crate::scenario::Scenario;
use crate::trajectory::Trajectory;
use anyhow::Result;

pub mod native;

/// Something that can run a [`Scenario`] and return the outputs at its output times.
pub trait Backend {
    fn name(&self) -> &str;
    fn run(&mut self, scenario: &Scenario) -> Result<Trajectory>;
}

/// The backends `--backend` accepts.
pub const BACKENDS: &[(&str, &str)] = &[("native", "the core linked into this program (f64)")];

/// Creates a backend by its `--backend` name.
pub fn create(name: &str) -> Result<Box<dyn Backend>> {
    match name {
        "native" => Ok(Box::new(native::Native)),
        other => {
            let known: Vec<&str> = BACKENDS.iter().map(|b| b.0).collect();
            anyhow::bail!("unknown backend `{other}`; available: {}", known.join(", "))
        }
    }
}
