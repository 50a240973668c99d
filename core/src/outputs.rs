//! The model's outputs: one table of names and units shared by the CLI's CSV columns, the
//! FMU's output variables and the firmware's Sample message.

use serde::{Deserialize, Serialize};

/// One row of the output table.
#[derive(Clone, Copy, Debug)]
pub struct OutputInfo {
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
}

const fn o(name: &'static str, unit: &'static str, description: &'static str) -> OutputInfo {
    OutputInfo {
        name,
        unit,
        description,
    }
}

/// Output table, in the order of [`Outputs::to_array`].
pub const OUTPUTS: [OutputInfo; 16] = [
    o("x_base", "m", "absolute base displacement"),
    o("v_base", "m/s", "absolute base velocity"),
    o("a_base", "m/s2", "absolute base acceleration"),
    o("x1", "m", "absolute displacement of mass 1"),
    o("v1", "m/s", "absolute velocity of mass 1"),
    o("a1", "m/s2", "absolute acceleration of mass 1"),
    o("x2", "m", "absolute displacement of mass 2 (0 in configuration 1)"),
    o("v2", "m/s", "absolute velocity of mass 2 (0 in configuration 1)"),
    o("a2", "m/s2", "absolute acceleration of mass 2 (0 in configuration 1)"),
    o(
        "friction_force",
        "N",
        "force of the friction interface on the friction mass",
    ),
    o("stuck", "", "1 while the friction mass sticks to the base, else 0"),
    o(
        "peak_x1",
        "m",
        "largest |x1| since t = 0 (exact in co-simulation; under Model Exchange the largest at the solver's accepted points and events)",
    ),
    o(
        "peak_x2",
        "m",
        "largest |x2| since t = 0 (exact in co-simulation; under Model Exchange the largest at the solver's accepted points and events)",
    ),
    o("dissipated_energy", "J", "work done by friction since t = 0"),
    o("events", "", "number of stick/slip transitions since t = 0"),
    o(
        "base_force",
        "N",
        "force the isolator exerts on its base: k1*(x1 - x_base) + c1*(v1 - v_base) - friction_force, \
         equal to -(m1*a1 + m2*a2) by momentum balance (the reaction a structure model takes)",
    ),
];

/// Index of an output in [`OUTPUTS`].
pub fn output_index(name: &str) -> Option<usize> {
    OUTPUTS.iter().position(|o| o.name == name)
}

/// Values of every output at one instant (units as in [`OUTPUTS`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Outputs<T> {
    pub x_base: T,
    pub v_base: T,
    pub a_base: T,
    pub x1: T,
    pub v1: T,
    pub a1: T,
    pub x2: T,
    pub v2: T,
    pub a2: T,
    pub friction_force: T,
    pub stuck: bool,
    pub peak_x1: T,
    pub peak_x2: T,
    pub dissipated_energy: T,
    pub events: u32,
    pub base_force: T,
}

impl<T: crate::Real> Outputs<T> {
    /// All outputs as numbers, in table order.
    pub fn to_array(&self) -> [T; OUTPUTS.len()] {
        let flag = if self.stuck { T::one() } else { T::zero() };
        [
            self.x_base,
            self.v_base,
            self.a_base,
            self.x1,
            self.v1,
            self.a1,
            self.x2,
            self.v2,
            self.a2,
            self.friction_force,
            flag,
            self.peak_x1,
            self.peak_x2,
            self.dissipated_energy,
            T::of(self.events as f64),
            self.base_force,
        ]
    }
}
