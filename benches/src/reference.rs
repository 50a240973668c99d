//! The four Table 1 reference cases of `host_tests/reference` (an independent event-driven
//! DOP853 solution of the exact model) and the error of a method against them.

use isolator_cli::paper::published::U;
use isolator_core::Params;

/// The ids of the Table 1 reference cases: k̂ = 0.4, 2.5, 10, 250 at the published F̂_opt (F̂ = 4
/// for k̂ = 250, where the paper gives none), μ = 0.1.
pub const TABLE1_CASES: [&str; 4] = ["tdof_k0.4_F0.6", "tdof_k2.5_F3.1", "tdof_k10_F5.3", "tdof_k250_F4"];

/// A reference trajectory: output times (s), absolute x1, x2 (m), and the exact peak of |x1| (m).
pub struct Reference {
    pub id: &'static str,
    pub params: Params,
    pub time: Vec<f64>,
    pub x1: Vec<f64>,
    pub x2: Vec<f64>,
    pub peak_x1: f64,
}

impl Reference {
    /// Reads case `id` (its parameters, trajectory and summary).
    pub fn load(id: &'static str) -> Reference {
        let case = host_tests::case(id);
        let r = case.reference();
        Reference {
            id,
            params: case.params(),
            time: r.time,
            x1: r.x1,
            x2: r.x2,
            peak_x1: case.summary().peak_x1,
        }
    }

    /// The error of `samples` (absolute (x1, x2) at [`Reference::time`], m) and of `peak_x1`
    /// (m) against this reference, both normalised by U.
    pub fn errors(&self, samples: &[(f64, f64)], peak_x1: f64) -> Errors {
        let e = self
            .x1
            .iter()
            .zip(&self.x2)
            .zip(samples)
            .map(|((a, b), (x1, x2))| (x1 - a).abs().max((x2 - b).abs()))
            .fold(0.0, f64::max);
        Errors {
            trajectory: e / U,
            peak: (peak_x1 - self.peak_x1).abs() / U,
        }
    }
}

/// Errors against a reference, /U.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Errors {
    /// max |x1 − ref| and |x2 − ref| over the reference grid.
    pub trajectory: f64,
    /// |peak of |x1| − the reference's|.
    pub peak: f64,
}

impl Errors {
    /// The larger of each error.
    pub fn max(self, other: Errors) -> Errors {
        Errors {
            trajectory: self.trajectory.max(other.trajectory),
            peak: self.peak.max(other.peak),
        }
    }
}
